//! `fmi2GetDirectionalDerivative`, `fmi3GetDirectionalDerivative` and
//! `fmi3GetAdjointDerivative`: the arguments checked against the table (unknowns of
//! ModelStructure, knowns that are states or inputs, finite seeds), the model's exact
//! derivatives (`FmuModel::directional_derivative`), the result checked to be finite.

use super::{Instance, Outcome};
use crate::error::Error;
use crate::state_machine::Call;
use crate::state_machine::Mode::InitializationMode;
use crate::FmuModel;
use model_description::{BaseType, Causality};

/// What a derivative call computes into, kept by the instance between calls.
#[derive(Default)]
pub(crate) struct Scratch {
    kinds: Vec<Unknown>,
    computed: Vec<u32>,
    d: Vec<f64>,
    unit: Vec<f64>,
    column: Vec<f64>,
}

/// What an unknown is, for the derivative.
#[derive(Clone, Copy, PartialEq)]
enum Unknown {
    /// An output or a state derivative: the model differentiates it.
    Computed,
    /// A calculated parameter (an initial unknown): computed from parameters only, so its
    /// derivative with respect to states and inputs is 0.
    Parameter,
    /// A state output: the state itself, derivative 1 along itself and 0 along the others.
    State,
}

impl<M: FmuModel> Instance<M> {
    fn derivative_unknown(&self, vr: u32) -> Outcome<Unknown> {
        let var = self.check_vr(vr, BaseType::Real)?;
        if self.states.iter().any(|(s, _)| *s == vr) && var.causality == Causality::Output {
            Ok(Unknown::State)
        } else if var.causality == Causality::Output || var.derivative_of.is_some() {
            Ok(Unknown::Computed)
        } else if var.causality == Causality::CalculatedParameter && self.mode == InitializationMode
        {
            Ok(Unknown::Parameter)
        } else {
            Err(Error::new(format!(
                "'{}' is not an unknown of ModelStructure (an output or a state derivative; a \
                 calculated parameter in initialization mode)",
                var.name
            )))
        }
    }

    fn derivative_known(&self, vr: u32) -> Outcome {
        let var = self.check_vr(vr, BaseType::Real)?;
        let is_state = self.states.iter().any(|(s, _)| *s == vr);
        if var.causality == Causality::Input || is_state {
            Ok(())
        } else {
            Err(Error::new(format!(
                "'{}' is not a known this FMU differentiates with respect to (a continuous \
                 state or an input; derivatives with respect to parameters are not provided)",
                var.name
            )))
        }
    }

    /// The checks every derivative call makes: the capability, the state, the references,
    /// the seed. Writes the kind of each unknown into `kinds`.
    fn check_derivative_call(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        kinds: &mut Vec<Unknown>,
    ) -> Outcome {
        if !self
            .description()
            .capabilities
            .provides_directional_derivatives
        {
            return Err(Error::new("this FMU provides no directional derivatives"));
        }
        self.require(Call::Get)?;
        kinds.clear();
        for u in unknowns {
            kinds.push(self.derivative_unknown(*u)?);
        }
        for k in knowns {
            self.derivative_known(*k)?;
        }
        if let Some(x) = seed.iter().find(|x| !x.is_finite()) {
            return Err(Error::new(format!("the seed holds {x}: not finite")));
        }
        // In initialization mode the knowns are the start values just set: the model
        // computes from them (and builds what it needs) first.
        if self.mode == InitializationMode && self.dirty {
            self.recompute()?;
        }
        Ok(())
    }

    /// `out = J seed`, `J` the Jacobian of `unknowns` over `knowns` at the current point; with
    /// `adjoint`, `out = J' seed` (FMI 3.0's adjoint derivative: `out` over the knowns, `seed`
    /// over the unknowns), one forward column per known: exact, as the forward derivatives are.
    pub(crate) fn derivative(
        &mut self,
        adjoint: bool,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Outcome {
        // The scratch is out of the instance for the call (returned on success; an error
        // costs its buffers).
        let mut s = std::mem::take(&mut self.derivative);
        self.check_derivative_call(unknowns, knowns, seed, &mut s.kinds)?;
        if !adjoint {
            self.forward(&mut s, unknowns, knowns, seed, out)?;
            self.derivative = s;
            return Ok(());
        }
        let (mut unit, mut column) = (std::mem::take(&mut s.unit), std::mem::take(&mut s.column));
        unit.clear();
        unit.resize(knowns.len(), 0.0);
        column.clear();
        column.resize(unknowns.len(), 0.0);
        for (j, o) in out.iter_mut().enumerate() {
            unit.fill(0.0);
            unit[j] = 1.0;
            self.forward(&mut s, unknowns, knowns, &unit, &mut column)?;
            *o = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        (s.unit, s.column) = (unit, column);
        self.derivative = s;
        Ok(())
    }

    fn forward(
        &mut self,
        scratch: &mut Scratch,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Outcome {
        out.fill(0.0);
        let Scratch {
            kinds, computed, d, ..
        } = scratch;
        computed.clear();
        computed.extend(
            unknowns
                .iter()
                .zip(kinds.iter())
                .filter(|(_, k)| **k == Unknown::Computed)
                .map(|(u, _)| *u),
        );
        if !computed.is_empty() && !knowns.is_empty() {
            d.clear();
            d.resize(computed.len(), 0.0);
            self.model.directional_derivative(
                &mut self.values,
                (self.time, self.mode == InitializationMode),
                (knowns, seed),
                (computed, d),
            )?;
            let mut d = d.iter().copied();
            for (o, k) in out.iter_mut().zip(kinds.iter()) {
                if *k == Unknown::Computed {
                    *o = d.next().expect("one per computed unknown");
                }
            }
        }
        for ((o, u), k) in out.iter_mut().zip(unknowns).zip(kinds.iter()) {
            if *k == Unknown::State {
                *o = knowns
                    .iter()
                    .zip(seed)
                    .filter(|(x, _)| *x == u)
                    .map(|(_, s)| s)
                    .sum();
            }
        }
        if let Some((u, x)) = unknowns
            .iter()
            .zip(out.iter())
            .find(|(_, x)| !x.is_finite())
        {
            let name = &self.description().variables()[*u as usize].name;
            return Err(Error::new(format!(
                "the derivative of '{name}' is {x} at t = {}: no valid value to return",
                self.time
            )));
        }
        Ok(())
    }
}
