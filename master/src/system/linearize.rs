//! A whole system linearised (`flexarm linearize SYSTEM.ssd`): every FMU's Jacobians at the
//! coupled operating point, composed through the connections. With each FMU's
//! `x_i' = A_i x_i + B_i u_i`, `y_i = C_i x_i + D_i u_i` stacked (block diagonal A, B, C, D),
//! the connections `u = L y + E w` (w the system's inputs) and the selected outputs `z = S y`:
//! `y = M (C x + D E w)` with `M = (I - D L)^-1` (invertible: the build refuses algebraic
//! loops), so `A_sys = A + B L M C`, `B_sys = B (I + L M D) E`, `C_sys = S M C`, `D_sys = S M D E`.

use super::{Coupling, RunOptions, System};
use crate::error::Result;
use crate::linearize::{jacobian, Linearization, Method};
use model_description::read::Variable;
use model_description::{BaseType, Causality, Variability};
use nalgebra::DMatrix;

/// One component's part: its states, inputs and outputs by value reference, and its
/// Jacobian `[[A_i, B_i], [C_i, D_i]]` at the operating point.
struct Part {
    states: Vec<u32>,
    derivatives: Vec<u32>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    jacobian: DMatrix<f64>,
    method: Method,
    /// The states' values and `instance.variable` names.
    x0: Vec<f64>,
    state_names: Vec<String>,
}

/// The value references that links write (`inputs`) and read (`outputs`), per component.
struct Connected {
    inputs: Vec<Vec<u32>>,
    outputs: Vec<Vec<u32>>,
}

/// A null recorder: reaching the operating point records nothing.
struct Nothing;
impl super::Recorder for Nothing {
    fn begin(&mut self, _: &[String]) -> Result<()> {
        Ok(())
    }
    fn row(&mut self, _: &[f64]) -> Result<()> {
        Ok(())
    }
}

fn is_real(v: &Variable) -> bool {
    v.base_type == Some(BaseType::Real)
}

/// A variable of the system: its component, value reference and `instance.variable` name.
type Named = (usize, u32, String);

impl System {
    /// The variables `names` (each checked by `allowed`), or every one `default` takes.
    fn pick(
        &self,
        names: Option<&[String]>,
        what: &str,
        default: impl Fn(usize, &Variable) -> bool,
        allowed: impl Fn(usize, &Variable) -> bool,
    ) -> Result<Vec<Named>> {
        match names {
            Some(names) => names
                .iter()
                .map(|n| {
                    let (c, v) = self.resolve(n)?;
                    if !allowed(c, v) {
                        return Err(format!("{n} is not {what} of the system").into());
                    }
                    Ok((c, v.value_reference, n.clone()))
                })
                .collect(),
            None => Ok(self
                .components
                .iter()
                .enumerate()
                .flat_map(|(c, comp)| {
                    let default = &default;
                    comp.fmu
                        .info
                        .variables
                        .iter()
                        .filter(move |v| default(c, v))
                        .map(move |v| (c, v.value_reference, format!("{}.{}", comp.name, v.name)))
                })
                .collect()),
        }
    }

    /// Linearises the system (built with continuous coupling) about the state after
    /// initialisation, or with `at > 0` the state its continuous run reaches at `at` (events
    /// on the way handled as in a run). `inputs`: unconnected Real inputs
    /// (`instance.variable`; default every unconnected continuous one); `outputs`: Real
    /// outputs (default every one). The states are every FMU's, in component order.
    pub fn linearize(
        &mut self,
        o: &RunOptions,
        at: f64,
        (inputs, outputs): (Option<&[String]>, Option<&[String]>),
        finite_differences: bool,
    ) -> Result<Linearization> {
        if self.coupling != Coupling::Continuous {
            return Err("a system is linearised under continuous coupling (Model Exchange)".into());
        }
        if !(at.is_finite() && at >= 0.0) {
            return Err(format!("--at must be a time >= 0, got {at}").into());
        }
        let connected = self.connected();
        // The system's inputs: unconnected Real inputs; its outputs: any Real outputs.
        let is_input = |c: usize, v: &Variable| {
            is_real(v)
                && v.causality == Causality::Input
                && !connected.inputs[c].contains(&v.value_reference)
        };
        let ext = self.pick(
            inputs,
            "an unconnected Real input",
            |c, v| is_input(c, v) && v.variability == Variability::Continuous,
            is_input,
        )?;
        let is_output = |_: usize, v: &Variable| is_real(v) && v.causality == Causality::Output;
        let sel = self.pick(outputs, "a Real output", is_output, is_output)?;
        self.operating_point(o, at)?;
        let parts = self.parts(&connected, &ext, &sel, finite_differences)?;
        let [a, b, c, d] = self.compose(&parts, &ext, &sel)?;
        let read = |sys: &mut System, list: &[Named]| -> Result<Vec<f64>> {
            list.iter()
                .map(|(c, vr, _)| {
                    let mut v = [0.0];
                    sys.components[*c].instance.get_real(&[*vr], &mut v)?;
                    Ok(v[0])
                })
                .collect()
        };
        let u0 = read(self, &ext)?;
        let y0 = read(self, &sel)?;
        Ok(Linearization {
            time: at,
            states: parts.iter().flat_map(|p| p.state_names.clone()).collect(),
            inputs: ext.into_iter().map(|e| e.2).collect(),
            outputs: sel.into_iter().map(|s| s.2).collect(),
            x0: parts.iter().flat_map(|p| p.x0.clone()).collect(),
            u0,
            y0,
            a,
            b,
            c,
            d,
            method: if parts.iter().all(|p| p.method == Method::Exact) {
                Method::Exact
            } else {
                Method::CentralDifferences
            },
        })
    }

    /// The Real link destinations and sources of every component.
    fn connected(&self) -> Connected {
        let mut c = Connected {
            inputs: vec![Vec::new(); self.components.len()],
            outputs: vec![Vec::new(); self.components.len()],
        };
        for l in self.links.iter().filter(|l| l.ty == BaseType::Real) {
            c.inputs[l.dst].extend(&l.dst_vrs);
            c.outputs[l.src].extend(&l.src_vrs);
        }
        c
    }

    /// Brings the system to its operating point: after initialisation, or the state its
    /// continuous run reaches at `at`.
    fn operating_point(&mut self, o: &RunOptions, at: f64) -> Result<()> {
        if at > 0.0 {
            let mut ro = o.clone();
            ro.stop = Some(at);
            ro.outputs = Some(Vec::new());
            ro.quiet = true;
            self.run_until_stop(&ro, &mut Nothing)
        } else {
            let first = self.components.first().map(|c| &c.fmu.info);
            let mut ro = o.clone();
            ro.stop = Some(ro.stop.unwrap_or(1.0).max(ro.start.unwrap_or(0.0) + 1.0));
            let x = super::experiment::Experiment::resolve(&ro, &self.settings, first, self.lone)?;
            self.inputs_bound = o.inputs.as_ref().map(|t| self.bind_inputs(t)).transpose()?;
            self.apply_parameters(o)?;
            self.initialize(&x)?;
            self.enter_continuous(x.start)
        }
    }

    /// Each component's part and Jacobian at the operating point.
    fn parts(
        &mut self,
        connected: &Connected,
        ext: &[Named],
        sel: &[Named],
        finite_differences: bool,
    ) -> Result<Vec<Part>> {
        let mut parts = Vec::new();
        for (c, comp) in self.components.iter_mut().enumerate() {
            let info = &comp.fmu.info;
            let vr = |p: usize| info.variables[p].value_reference;
            let states: Vec<u32> = info.states().iter().map(|p| vr(*p)).collect();
            let derivatives: Vec<u32> = info.derivatives.iter().map(|u| vr(u.variable)).collect();
            let mut inputs: Vec<u32> = connected.inputs[c].clone();
            inputs.extend(ext.iter().filter(|e| e.0 == c).map(|e| e.1));
            let mut outputs: Vec<u32> = connected.outputs[c].clone();
            outputs.extend(sel.iter().filter(|s| s.0 == c).map(|s| s.1));
            outputs.sort_unstable();
            outputs.dedup();
            let exact = !finite_differences
                && info
                    .model_exchange
                    .as_ref()
                    .is_some_and(|m| m.provides_directional_derivative);
            let method = if exact {
                Method::Exact
            } else {
                Method::CentralDifferences
            };
            let mut x0 = vec![0.0; states.len()];
            comp.instance.get_continuous_states(&mut x0)?;
            let mut u = vec![0.0; inputs.len()];
            comp.instance.get_real(&inputs, &mut u)?;
            let unknowns: Vec<u32> = derivatives.iter().chain(&outputs).copied().collect();
            let jacobian = jacobian(
                &mut comp.instance,
                (&states, &x0),
                (&inputs, &u),
                &unknowns,
                method,
            )
            .map_err(|e| e.context(format!("linearising {}", comp.name)))?;
            let state_names = states
                .iter()
                .map(|s| {
                    let name = info
                        .variables
                        .iter()
                        .find(|v| v.value_reference == *s)
                        .map_or("?", |v| v.name.as_str());
                    format!("{}.{name}", comp.name)
                })
                .collect();
            parts.push(Part {
                states,
                derivatives,
                inputs,
                outputs,
                jacobian,
                method,
                x0,
                state_names,
            });
        }
        Ok(parts)
    }

    /// The system's `[A, B, C, D]` from the parts' Jacobians stacked block-diagonally and
    /// composed through the connections (the module's formula).
    fn compose(&self, parts: &[Part], ext: &[Named], sel: &[Named]) -> Result<[DMatrix<f64>; 4]> {
        let n: usize = parts.iter().map(|p| p.states.len()).sum();
        let m: usize = parts.iter().map(|p| p.inputs.len()).sum();
        let p: usize = parts.iter().map(|p| p.outputs.len()).sum();
        let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, m));
        let (mut c, mut d) = (DMatrix::zeros(p, n), DMatrix::zeros(p, m));
        let (mut xo, mut uo, mut yo) = (0, 0, 0);
        let mut in_at = Vec::new(); // (component, vr) of each stacked input
        let mut out_at = Vec::new();
        for (k, part) in parts.iter().enumerate() {
            let (nx, nu, ny) = (part.states.len(), part.inputs.len(), part.outputs.len());
            debug_assert_eq!(part.derivatives.len(), nx);
            let j = &part.jacobian;
            a.view_mut((xo, xo), (nx, nx))
                .copy_from(&j.view((0, 0), (nx, nx)));
            b.view_mut((xo, uo), (nx, nu))
                .copy_from(&j.view((0, nx), (nx, nu)));
            c.view_mut((yo, xo), (ny, nx))
                .copy_from(&j.view((nx, 0), (ny, nx)));
            d.view_mut((yo, uo), (ny, nu))
                .copy_from(&j.view((nx, nx), (ny, nu)));
            in_at.extend(part.inputs.iter().map(|v| (k, *v)));
            out_at.extend(part.outputs.iter().map(|v| (k, *v)));
            (xo, uo, yo) = (xo + nx, uo + nu, yo + ny);
        }
        let index = |list: &[(usize, u32)], at: (usize, u32)| {
            list.iter().position(|x| *x == at).expect("stacked")
        };
        let mut l = DMatrix::zeros(m, p);
        for link in self.links.iter().filter(|l| l.ty == BaseType::Real) {
            for (s, t) in link.src_vrs.iter().zip(&link.dst_vrs) {
                l[(
                    index(&in_at, (link.dst, *t)),
                    index(&out_at, (link.src, *s)),
                )] = 1.0;
            }
        }
        let mut e = DMatrix::zeros(m, ext.len());
        for (k, (comp, vr, _)) in ext.iter().enumerate() {
            e[(index(&in_at, (*comp, *vr)), k)] = 1.0;
        }
        let mut s = DMatrix::zeros(sel.len(), p);
        for (k, (comp, vr, _)) in sel.iter().enumerate() {
            s[(k, index(&out_at, (*comp, *vr)))] = 1.0;
        }
        let mm = (DMatrix::identity(p, p) - &d * &l)
            .try_inverse()
            .ok_or("I - D L is singular: the connected feedthrough forms an algebraic loop")?;
        let lm = &l * &mm;
        Ok([
            &a + &b * &lm * &c,
            (&b + &b * &lm * &d) * &e,
            &s * &mm * &c,
            &s * &mm * &d * &e,
        ])
    }
}
