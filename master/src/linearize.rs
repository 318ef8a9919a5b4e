//! Linearising a Model Exchange FMU about an operating point: `x' = A x + B u`, `y = C x +
//! D u` in deviations from the point, from the FMU's own exact directional derivatives
//! (`fmi2GetDirectionalDerivative` / `fmi3GetDirectionalDerivative`), or by central
//! differences of its derivatives and outputs when it provides none. The point is the initial
//! state after the `--set` values, or the state reached at a time `T` with the inputs held.
//! Then what a control engineer reads from it: eigenvalues, modes (frequency, damping) and the
//! frequency response of one input-output pair.

use crate::error::Result;
use crate::fmu::{Fmu, Instance, Sweep};
use crate::ParamValue;
use model_description::read::{ModelInfo, Variable};
use model_description::{BaseType, Causality, Variability};
use nalgebra::{Complex, DMatrix, DVector};
use std::path::Path;

/// What to linearise and where.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Time of the operating point: the state reached at `at` from the initial state with the
    /// inputs held (0: the initial state).
    pub at: f64,
    /// Parameters, start values and inputs by variable name, set before initialisation.
    pub sets: Vec<(String, ParamValue)>,
    /// The inputs `u` (all continuous Real inputs when `None`).
    pub inputs: Option<Vec<String>>,
    /// The outputs `y` (all Real outputs when `None`).
    pub outputs: Option<Vec<String>>,
    /// Central differences even when the FMU provides directional derivatives.
    pub finite_differences: bool,
}

/// How the Jacobians were computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The FMU's directional derivatives (exact, for our FMUs: automatic differentiation).
    Exact,
    /// Central differences of the FMU's derivatives and outputs.
    CentralDifferences,
}

/// A linearisation `x' = A x + B u`, `y = C x + D u` about an operating point.
#[derive(Clone, Debug)]
pub struct Linearization {
    pub time: f64,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// The operating point: states, inputs, outputs.
    pub x0: Vec<f64>,
    pub u0: Vec<f64>,
    pub y0: Vec<f64>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub method: Method,
}

/// One mode of `A`: an eigenvalue (the one with non-negative imaginary part of a pair).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    pub eigenvalue: Complex<f64>,
    /// Undamped natural frequency `|lambda| / 2 pi` [Hz].
    pub frequency: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`; `None` for `lambda = 0`.
    pub damping: Option<f64>,
}

fn set_named(inst: &mut Instance, info: &ModelInfo, name: &str, v: &ParamValue) -> Result<()> {
    let var = info
        .variable(name)
        .ok_or(format!("the FMU has no variable '{name}'"))?;
    inst.set_value(var, v)
}

fn pick<'a>(
    info: &'a ModelInfo,
    names: &Option<Vec<String>>,
    what: &str,
    default: impl Fn(&Variable) -> bool,
    allowed: impl Fn(&Variable) -> bool,
) -> Result<Vec<&'a Variable>> {
    match names {
        None => Ok(info.variables.iter().filter(|v| default(v)).collect()),
        Some(names) => names
            .iter()
            .map(|n| match info.variable(n) {
                Some(v) if allowed(v) => Ok(v),
                Some(_) => Err(format!("'{n}' is not a Real {what} of the FMU").into()),
                None => Err(format!("the FMU has no variable '{n}' (--{what}s)").into()),
            })
            .collect(),
    }
}

/// Linearises the Model Exchange FMU at `path` (an `.fmu` or an unpacked folder).
pub fn linearize_fmu(path: &Path, opts: &Options) -> Result<Linearization> {
    if !(opts.at.is_finite() && opts.at >= 0.0) {
        return Err(format!("--at must be a time >= 0, got {}", opts.at).into());
    }
    let fmu = Fmu::load(path)?;
    let info = &fmu.info;
    let me = info.model_exchange.as_ref().ok_or(format!(
        "{}: linearize needs Model Exchange (its states and derivatives); it declares \
         Co-Simulation only",
        path.display()
    ))?;
    let is_real = |v: &Variable| v.base_type == Some(BaseType::Real);
    let inputs = pick(
        info,
        &opts.inputs,
        "input",
        |v| {
            is_real(v)
                && v.causality == Causality::Input
                && v.variability == Variability::Continuous
        },
        |v| is_real(v) && v.causality == Causality::Input,
    )?;
    let outputs = pick(
        info,
        &opts.outputs,
        "output",
        |v| is_real(v) && v.causality == Causality::Output,
        |v| is_real(v) && v.causality == Causality::Output,
    )?;
    let states: Vec<&Variable> = info.states().iter().map(|p| &info.variables[*p]).collect();
    let derivatives: Vec<u32> = info
        .derivatives
        .iter()
        .map(|u| info.variables[u.variable].value_reference)
        .collect();

    let mut inst = fmu.instantiate_model_exchange("linearize", false)?;
    inst.setup(0.0, None)?;
    for (name, v) in &opts.sets {
        set_named(&mut inst, info, name, v)?;
    }
    inst.enter_initialization()?;
    inst.exit_initialization()?;
    let next_event = event_iteration(&mut inst)?;
    inst.enter_continuous_time_mode()?;
    let n = states.len();
    let mut x = vec![0.0; n];
    inst.get_continuous_states(&mut x)?;
    if opts.at > 0.0 {
        // A point after events would need the event handling of `flexarm run`; refuse rather
        // than give the point of another trajectory.
        let z0 = indicators(&mut inst, info.event_indicators)?;
        x = advance(&mut inst, x, opts.at)?;
        let z1 = indicators(&mut inst, info.event_indicators)?;
        let crossed = z0.iter().zip(&z1).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        if crossed || next_event.is_some_and(|t| t <= opts.at) {
            return Err(format!(
                "the FMU has an event before --at {}: linearize about the initial state, or \
                 about a state of your own (--set the states)",
                opts.at
            )
            .into());
        }
    }
    let read = |inst: &mut Instance, vars: &[&Variable]| -> Result<Vec<f64>> {
        let vrs: Vec<u32> = vars.iter().map(|v| v.value_reference).collect();
        let mut out = vec![0.0; vrs.len()];
        inst.get_real(&vrs, &mut out)?;
        Ok(out)
    };
    let u0 = read(&mut inst, &inputs)?;
    let y0 = read(&mut inst, &outputs)?;
    let method = if me.provides_directional_derivative && !opts.finite_differences {
        Method::Exact
    } else {
        Method::CentralDifferences
    };
    let unknowns: Vec<u32> = derivatives
        .iter()
        .copied()
        .chain(outputs.iter().map(|v| v.value_reference))
        .collect();
    let (m, p) = (inputs.len(), outputs.len());
    let input_vrs: Vec<u32> = inputs.iter().map(|v| v.value_reference).collect();
    let state_vrs: Vec<u32> = states.iter().map(|v| v.value_reference).collect();
    let jac = jacobian(
        &mut inst,
        (&state_vrs, &x),
        (&input_vrs, &u0),
        &unknowns,
        method,
    )?;
    inst.terminate()?;
    let names = |vars: &[&Variable]| vars.iter().map(|v| v.name.clone()).collect();
    Ok(Linearization {
        time: opts.at,
        states: names(&states),
        inputs: names(&inputs),
        outputs: names(&outputs),
        x0: x,
        u0,
        y0,
        a: jac.view((0, 0), (n, n)).into_owned(),
        b: jac.view((0, n), (n, m)).into_owned(),
        c: jac.view((n, 0), (p, n)).into_owned(),
        d: jac.view((n, n), (p, m)).into_owned(),
        method,
    })
}

/// The event iteration after initialisation; returns the next time event, if any.
fn event_iteration(inst: &mut Instance) -> Result<Option<f64>> {
    for _ in 0..1000 {
        let info = inst.new_discrete_states()?;
        if info.terminate_simulation {
            return Err("the FMU asked to terminate at initialisation".into());
        }
        if !info.new_discrete_states_needed {
            return Ok(info.next_event_time);
        }
    }
    Err("the event iteration at initialisation did not converge in 1000 rounds".into())
}

fn indicators(inst: &mut Instance, nz: usize) -> Result<Vec<f64>> {
    let mut z = vec![0.0; nz];
    if nz > 0 {
        inst.get_event_indicators(&mut z)?;
    }
    Ok(z)
}

/// The FMU's `x' = f(x)` with its inputs held, for the integrator.
struct Held<'a> {
    inst: &'a mut Instance,
}

impl ode::Rhs for Held<'_> {
    type Error = crate::Error;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<()> {
        self.inst.set_time(t)?;
        self.inst.set_continuous_states(y.as_slice())?;
        self.inst.get_derivatives(dy.as_mut_slice())
    }
}

/// Integrates from 0 to `at` (Dormand-Prince, tolerance 1e-10) and leaves the FMU there.
fn advance(inst: &mut Instance, x: Vec<f64>, at: f64) -> Result<Vec<f64>> {
    let mut y = DVector::from_vec(x);
    if !y.is_empty() {
        let solver = ode::Solver::new(ode::Method::Dopri5, at / 10.0, 1e-10);
        ode::integrate(&mut Held { inst }, &mut y, 0.0, at, &solver).map_err(|e| match e {
            ode::Error::Rhs(e) => e,
            e => format!("integrating to --at {at}: {e}").into(),
        })?;
    }
    inst.set_time(at)?;
    inst.set_continuous_states(y.as_slice())?;
    Ok(y.as_slice().to_vec())
}

/// The Jacobian of `unknowns` over the knowns, the continuous states (value references and
/// values `x` at the point) then the `inputs` (at `u`), of one instance in continuous-time
/// mode: its directional derivatives, or central differences of its unknowns (restored to
/// the point afterwards).
pub(crate) fn jacobian(
    inst: &mut Instance,
    (state_vrs, x): (&[u32], &[f64]),
    (input_vrs, u): (&[u32], &[f64]),
    unknowns: &[u32],
    method: Method,
) -> Result<DMatrix<f64>> {
    let n = x.len();
    let knowns: Vec<u32> = state_vrs.iter().chain(input_vrs).copied().collect();
    let mut jac = DMatrix::zeros(unknowns.len(), knowns.len());
    let mut col = vec![0.0; unknowns.len()];
    let at = |inst: &mut Instance, j: usize, value: f64| -> Result<Vec<f64>> {
        if j < n {
            let mut xs = x.to_vec();
            xs[j] = value;
            inst.set_continuous_states(&xs)?;
        } else {
            inst.set_real(&[input_vrs[j - n]], &[value])?;
        }
        let mut out = vec![0.0; unknowns.len()];
        inst.get_real(unknowns, &mut out)?;
        Ok(out)
    };
    for j in 0..knowns.len() {
        match method {
            Method::Exact => {
                let mut seed = vec![0.0; knowns.len()];
                seed[j] = 1.0;
                inst.derivative(Sweep::Forward, (unknowns, &knowns), &seed, &mut col)?;
            }
            Method::CentralDifferences => {
                let base = if j < n { x[j] } else { u[j - n] };
                let h = 1e-6 * base.abs().max(1.0);
                let plus = at(inst, j, base + h)?;
                let minus = at(inst, j, base - h)?;
                at(inst, j, base)?;
                for (c, (a, b)) in col.iter_mut().zip(plus.iter().zip(&minus)) {
                    *c = (a - b) / (2.0 * h);
                }
            }
        }
        jac.set_column(j, &DVector::from_column_slice(&col));
    }
    Ok(jac)
}

impl Linearization {
    /// The eigenvalues of `A`.
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        if self.a.is_empty() {
            return Vec::new();
        }
        let mut e: Vec<Complex<f64>> = self.a.complex_eigenvalues().iter().copied().collect();
        e.sort_by(|p, q| p.norm().total_cmp(&q.norm()).then(p.im.total_cmp(&q.im)));
        e
    }

    /// The modes of `A`, by frequency: real eigenvalues, and one of each complex pair.
    /// Eigenvalues within rounding of 0 (below 1e-9 of the largest: a free joint's rigid-body
    /// modes) are 0, without a damping ratio.
    pub fn modes(&self) -> Vec<Mode> {
        let eigenvalues = self.eigenvalues();
        let zero = 1e-9 * eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
        eigenvalues
            .into_iter()
            .filter(|l| l.im >= 0.0)
            .map(|l| {
                let r = l.norm();
                let l = if r <= zero { Complex::new(0.0, 0.0) } else { l };
                Mode {
                    eigenvalue: l,
                    frequency: l.norm() / (2.0 * std::f64::consts::PI),
                    damping: (r > zero).then(|| -l.re / r),
                }
            })
            .collect()
    }

    /// The frequency response `G(j w) = C (j w I - A)^-1 B + D` from input `input` to output
    /// `output` (by name) at the angular frequencies `omega` [rad/s].
    pub fn frequency_response(
        &self,
        input: &str,
        output: &str,
        omega: &[f64],
    ) -> Result<Vec<Complex<f64>>> {
        let i = self
            .inputs
            .iter()
            .position(|n| n == input)
            .ok_or(format!("'{input}' is not an input of the linearisation"))?;
        let o = self
            .outputs
            .iter()
            .position(|n| n == output)
            .ok_or(format!("'{output}' is not an output of the linearisation"))?;
        let n = self.a.nrows();
        let to_c = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
        let (a, b) = (to_c(&self.a), to_c(&self.b.columns(i, 1).into_owned()));
        let c = to_c(&self.c.rows(o, 1).into_owned());
        omega
            .iter()
            .map(|w| {
                let jw = DMatrix::from_diagonal_element(n, n, Complex::new(0.0, *w));
                let x = (jw - &a).lu().solve(&b).ok_or(format!(
                    "j w I - A is singular at w = {w} rad/s (a pole on the axis)"
                ))?;
                Ok((&c * x)[(0, 0)] + Complex::new(self.d[(o, i)], 0.0))
            })
            .collect()
    }
}
