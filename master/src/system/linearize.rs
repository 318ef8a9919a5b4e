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

/// One component's part: its states, inputs and outputs by value reference.
struct Part {
    states: Vec<u32>,
    derivatives: Vec<u32>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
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

    /// `instance.variable` into (component, variable).
    fn resolve(&self, full: &str) -> Result<(usize, &Variable)> {
        let (inst, var) = full
            .split_once('.')
            .ok_or(format!("'{full}' is not instance.variable"))?;
        let c = self
            .component(inst)
            .ok_or(format!("no component '{inst}' ({full})"))?;
        let v = self.components[c]
            .fmu
            .info
            .variable(var)
            .ok_or(format!("{inst} has no variable '{var}'"))?;
        Ok((c, v))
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
        // Real link destinations and sources, per component.
        let mut connected_in = vec![Vec::new(); self.components.len()];
        let mut connected_out = vec![Vec::new(); self.components.len()];
        for l in self.links.iter().filter(|l| l.ty == BaseType::Real) {
            connected_in[l.dst].extend(&l.dst_vrs);
            connected_out[l.src].extend(&l.src_vrs);
        }
        // The system's inputs: unconnected Real inputs; its outputs: any Real outputs.
        let is_input = |c: usize, v: &Variable| {
            is_real(v)
                && v.causality == Causality::Input
                && !connected_in[c].contains(&v.value_reference)
        };
        let ext = self.pick(
            inputs,
            "an unconnected Real input",
            |c, v| is_input(c, v) && v.variability == Variability::Continuous,
            is_input,
        )?;
        let is_output = |_: usize, v: &Variable| is_real(v) && v.causality == Causality::Output;
        let sel = self.pick(outputs, "a Real output", is_output, is_output)?;

        // The operating point.
        if at > 0.0 {
            let mut ro = o.clone();
            ro.stop = Some(at);
            ro.outputs = Some(Vec::new());
            ro.quiet = true;
            self.run_until_stop(&ro, &mut Nothing)?;
        } else {
            let first = self.components.first().map(|c| &c.fmu.info);
            let mut ro = o.clone();
            ro.stop = Some(ro.stop.unwrap_or(1.0).max(ro.start.unwrap_or(0.0) + 1.0));
            let x = super::experiment::Experiment::resolve(&ro, &self.settings, first)?;
            self.apply_parameters(o)?;
            self.initialize(&x)?;
            self.enter_continuous(x.start)?;
        }

        // Each component's Jacobian at the point.
        let mut parts = Vec::new();
        let mut blocks = Vec::new();
        let mut all_exact = true;
        let mut state_names = Vec::new();
        let mut x0 = Vec::new();
        for (c, comp) in self.components.iter_mut().enumerate() {
            let info = &comp.fmu.info;
            let states: Vec<u32> = info
                .states()
                .iter()
                .map(|p| info.variables[*p].value_reference)
                .collect();
            let derivatives: Vec<u32> = info
                .derivatives
                .iter()
                .map(|u| info.variables[u.variable].value_reference)
                .collect();
            let mut inputs: Vec<u32> = connected_in[c].clone();
            inputs.extend(ext.iter().filter(|e| e.0 == c).map(|e| e.1));
            let mut outputs: Vec<u32> = connected_out[c].clone();
            outputs.extend(sel.iter().filter(|s| s.0 == c).map(|s| s.1));
            outputs.sort_unstable();
            outputs.dedup();
            let exact = !finite_differences
                && info
                    .model_exchange
                    .as_ref()
                    .is_some_and(|m| m.provides_directional_derivative);
            all_exact &= exact;
            let method = if exact {
                Method::Exact
            } else {
                Method::CentralDifferences
            };
            let mut x = vec![0.0; states.len()];
            comp.instance.get_continuous_states(&mut x)?;
            let mut u = vec![0.0; inputs.len()];
            comp.instance.get_real(&inputs, &mut u)?;
            let unknowns: Vec<u32> = derivatives.iter().chain(&outputs).copied().collect();
            let j = jacobian(
                &mut comp.instance,
                (&states, &x),
                (&inputs, &u),
                &unknowns,
                method,
            )
            .map_err(|e| e.context(format!("linearising {}", comp.name)))?;
            for s in &states {
                let name = info
                    .variables
                    .iter()
                    .find(|v| v.value_reference == *s)
                    .map_or("?", |v| v.name.as_str());
                state_names.push(format!("{}.{name}", comp.name));
            }
            x0.extend(x);
            parts.push(Part {
                states,
                derivatives,
                inputs,
                outputs,
            });
            blocks.push(j);
        }

        // Stack and compose.
        let n: usize = parts.iter().map(|p| p.states.len()).sum();
        let m: usize = parts.iter().map(|p| p.inputs.len()).sum();
        let p: usize = parts.iter().map(|p| p.outputs.len()).sum();
        let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, m));
        let (mut c, mut d) = (DMatrix::zeros(p, n), DMatrix::zeros(p, m));
        let (mut xo, mut uo, mut yo) = (0, 0, 0);
        let mut in_at = Vec::new(); // (component, vr) of each stacked input
        let mut out_at = Vec::new();
        for (k, (part, j)) in parts.iter().zip(&blocks).enumerate() {
            let (nx, nu, ny) = (part.states.len(), part.inputs.len(), part.outputs.len());
            debug_assert_eq!(part.derivatives.len(), nx);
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
        let mut l = DMatrix::zeros(m, p);
        for link in self.links.iter().filter(|l| l.ty == BaseType::Real) {
            for (s, t) in link.src_vrs.iter().zip(&link.dst_vrs) {
                let row = in_at
                    .iter()
                    .position(|x| *x == (link.dst, *t))
                    .expect("stacked");
                let col = out_at
                    .iter()
                    .position(|x| *x == (link.src, *s))
                    .expect("stacked");
                l[(row, col)] = 1.0;
            }
        }
        let mut e = DMatrix::zeros(m, ext.len());
        for (k, (comp, vr, _)) in ext.iter().enumerate() {
            let row = in_at
                .iter()
                .position(|x| *x == (*comp, *vr))
                .expect("stacked");
            e[(row, k)] = 1.0;
        }
        let mut s = DMatrix::zeros(sel.len(), p);
        for (k, (comp, vr, _)) in sel.iter().enumerate() {
            let col = out_at
                .iter()
                .position(|x| *x == (*comp, *vr))
                .expect("stacked");
            s[(k, col)] = 1.0;
        }
        let mm = (DMatrix::identity(p, p) - &d * &l)
            .try_inverse()
            .ok_or("I - D L is singular: the connected feedthrough forms an algebraic loop")?;
        let lm = &l * &mm;
        let a_sys = &a + &b * &lm * &c;
        let b_sys = (&b + &b * &lm * &d) * &e;
        let c_sys = &s * &mm * &c;
        let d_sys = &s * &mm * &d * &e;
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
            states: state_names,
            inputs: ext.into_iter().map(|e| e.2).collect(),
            outputs: sel.into_iter().map(|s| s.2).collect(),
            x0,
            u0,
            y0,
            a: a_sys,
            b: b_sys,
            c: c_sys,
            d: d_sys,
            method: if all_exact {
                Method::Exact
            } else {
                Method::CentralDifferences
            },
        })
    }
}
