//! Controllers and reference trajectories of the two papers, each served as its own FMU (FMI
//! 2.0 and 3.0, Co-Simulation and Model Exchange) by one shared library, and the outer-loop
//! output-feedback LQ design.
//!
//! - [`trajectory`]: `JointTrajectory` (De Luca Eq. 38, Khorrami's quintic);
//! - [`pd`](crate::pd): `JointPD`;
//! - [`inner_loop`]: `InnerLoop` (Khorrami Eqs. 34-37);
//! - [`tip_feedback`]: `TipVelocityFeedback` (Khorrami Eqs. 38-48);
//! - [`inversion`]: `InversionFeedback` (De Luca Eqs. 19, 22) and `InversionFeedforward`
//!   (Eqs. 33-37, 43);
//! - [`lq`]: the outer-loop design (Khorrami Eqs. 39-47).
//!
//! Model-based laws evaluate their nominal arm through `fmu_plant::arm`: the equations exist
//! once, shared with the plant.

#![forbid(unsafe_code)]

pub mod config;
pub mod inner_loop;
pub mod inversion;
pub mod lq;
pub mod pd;
pub mod sampling;
pub mod signals;
pub mod tip_feedback;
pub mod trajectory;

use config::ControllerConfig;
use fmu_export::derivatives::DualValues;
use fmu_export::{FmuModel, InstantiateContext, Values};
use fmu_plant::config::ArmConfig;
use model_description::ModelDescription;

/// One control law behind an FMU.
pub trait Law: Send {
    fn description(&self) -> &ModelDescription;
    /// Checks the parameters, builds nominal models, and computes the outputs at `time`.
    fn initialize(&mut self, v: &mut Values, time: f64) -> Result<(), String>;
    /// The outputs from the current inputs, parameters and internal state at `time`.
    fn outputs(&mut self, v: &mut Values, time: f64) -> Result<(), String>;
    /// Advances the law's internal state over `[t, t + h]` with the inputs held.
    fn advance(&mut self, _v: &mut Values, _t: f64, _h: f64) -> Result<(), String> {
        Ok(())
    }
    /// The derivatives of the law's continuous states at `t` (Model Exchange), written into
    /// its derivative variables; what [`Law::advance`] integrates.
    fn derivatives(&mut self, _v: &mut Values, _t: f64) -> Result<(), String> {
        Ok(())
    }
    /// The outputs and state derivatives over dual numbers, for exact derivatives: the same
    /// generic equations as [`Law::outputs`] and [`Law::derivatives`]. `false`: none (a law
    /// without inputs or states, whose derivatives are never asked for).
    fn dual_equations(&mut self, _v: &mut DualValues, _t: f64) -> Result<bool, String> {
        Ok(false)
    }
    /// Whether the law can run as a digital controller (`samplePeriod`, after its own
    /// variables): every control law; a reference trajectory is not sampled.
    fn sampled(&self) -> bool {
        true
    }
    /// Internal state beyond the variable values, for FMU state get/set/serialize.
    fn internal_state(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Called after an FMU state was restored into `v`, with what [`Law::internal_state`]
    /// returned when the state was taken.
    fn restored(&mut self, _v: &Values, _internal: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

/// `impl Law` for a law written once over any scalar, whose outputs are all it computes:
/// `generic_law!(Type)` for a memoryless `fn law<T: Real>(&self, v: &mut impl Variables<T>)`;
/// `generic_law!(Type, nominal)` for a model-based `fn law<T>(&mut self, v, buffers) ->
/// Result` over its nominal arm (`self.nominal`, rebuilt at initialisation and after a state
/// restore; `fn prepare(&mut self, v)` checks what else it needs then), its f64 buffers kept
/// in `self.buffers` ([`Buffers`], one set per scalar) so that no call allocates.
macro_rules! generic_law {
    ($law:ty) => {
        impl $crate::Law for $law {
            fn description(&self) -> &model_description::ModelDescription {
                &self.md
            }
            fn initialize(&mut self, v: &mut fmu_export::Values, time: f64) -> Result<(), String> {
                self.outputs(v, time)
            }
            fn outputs(&mut self, v: &mut fmu_export::Values, _time: f64) -> Result<(), String> {
                self.law(v);
                Ok(())
            }
            fn dual_equations(
                &mut self,
                v: &mut fmu_export::derivatives::DualValues,
                _t: f64,
            ) -> Result<bool, String> {
                self.law(v);
                Ok(true)
            }
        }
    };
    ($law:ty, nominal) => {
        impl $crate::Law for $law {
            fn description(&self) -> &model_description::ModelDescription {
                &self.md
            }
            fn initialize(&mut self, v: &mut fmu_export::Values, time: f64) -> Result<(), String> {
                self.prepare(v)?;
                self.outputs(v, time)
            }
            fn outputs(&mut self, v: &mut fmu_export::Values, _time: f64) -> Result<(), String> {
                let mut buffers = std::mem::take(&mut self.buffers.real);
                let result = self.law(v, &mut buffers);
                self.buffers.real = buffers;
                result
            }
            fn dual_equations(
                &mut self,
                v: &mut fmu_export::derivatives::DualValues,
                _t: f64,
            ) -> Result<bool, String> {
                let mut buffers = std::mem::take(&mut self.buffers.dual);
                let result = self.law(v, &mut buffers);
                self.buffers.dual = buffers;
                result.map(|()| true)
            }
            fn restored(
                &mut self,
                _v: &fmu_export::Values,
                _internal: &[f64],
            ) -> Result<(), String> {
                self.nominal.invalidate();
                Ok(())
            }
        }
    };
}
pub(crate) use generic_law;

/// A model-based law's `N` scratch vectors in both scalars of its evaluations (`f64` for
/// simulation, dual numbers for derivatives), kept from call to call.
pub(crate) struct Buffers<const N: usize> {
    pub(crate) real: [Vec<f64>; N],
    pub(crate) dual: [Vec<fmu_export::derivatives::Dual64>; N],
}

impl<const N: usize> Default for Buffers<N> {
    fn default() -> Self {
        Buffers {
            real: std::array::from_fn(|_| Vec::new()),
            dual: std::array::from_fn(|_| Vec::new()),
        }
    }
}

/// Every law we ship, once: its `kind` in `controller.json` (also its preset's file,
/// `presets/<kind>.json`), its configuration, and how it is made from the table begun `md`,
/// its configuration `c` and `arm()`, the nominal arm of the model-based laws. `LawConfig`,
/// `PRESETS` and [`build`] come from this list; `flexarm package`, the tests and the
/// catalogue from those (docs/layout.md, "a new control law").
macro_rules! laws {
    ($($kind:ident($config:ty) => |$md:ident, $c:ident, $arm:ident| $new:expr;)*) => {
        /// A law and its configuration (`"kind"` in `controller.json`).
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "kind", deny_unknown_fields)]
        pub enum LawConfig {
            $($kind($config),)*
        }

        /// The controller FMUs shipped, one preset per law; `flexarm package` builds one FMU
        /// per preset.
        pub const PRESETS: &[&str] =
            &[$(include_str!(concat!("../presets/", stringify!($kind), ".json")),)*];

        /// The laws' kinds, in the list's order (each also its preset's file name).
        pub const KINDS: &[&str] = &[$(stringify!($kind),)*];

        fn make<'a>(
            config: &LawConfig,
            md: ModelDescription,
            arm: &dyn Fn() -> Result<&'a ArmConfig, String>,
        ) -> Result<Box<dyn Law>, String> {
            Ok(match config {
                $(LawConfig::$kind($c) => {
                    let ($md, $arm) = (md, arm);
                    Box::new($new)
                })*
            })
        }
    };
}

laws! {
    JointTrajectory(config::TrajectoryConfig) => |md, c, _arm| trajectory::Trajectory::new(md, c)?;
    JointPD(config::PdConfig) => |md, c, _arm| pd::JointPd::new(md, c)?;
    InnerLoop(config::InnerLoopConfig) => |md, c, arm| inner_loop::InnerLoop::new(md, c, arm()?)?;
    TipVelocityFeedback(config::TipFeedbackConfig) =>
        |md, c, _arm| tip_feedback::TipVelocityFeedback::new(md, c)?;
    InversionFeedback(config::InversionConfig) =>
        |md, c, arm| inversion::InversionFeedback::new(md, c, arm()?)?;
    InversionFeedforward(config::FeedforwardConfig) =>
        |md, c, arm| inversion::InversionFeedforward::new(md, c, arm()?)?;
}

/// Builds the law a configuration names (with the nominal arm for model-based laws).
pub fn build(config: &ControllerConfig, arm: Option<&ArmConfig>) -> Result<Box<dyn Law>, String> {
    let need_arm = || {
        arm.ok_or_else(|| {
            format!(
                "{} needs a nominal arm (resources/arm.json)",
                config.model_identifier
            )
        })
    };
    let md = ModelDescription::new(
        &config.model_identifier,
        &config.model_identifier,
        &config.description,
    );
    make(&config.law, md, &need_arm)
}

/// The variable table of a controller FMU: its law's, and for a control law (not the
/// trajectory) `samplePeriod` after them.
fn table(law: &dyn Law) -> (ModelDescription, Option<u32>) {
    let mut md = law.description().clone();
    // Every law is written over dual numbers too: exact derivatives (docs/fmi.md).
    md.capabilities.provides_directional_derivatives = true;
    let period = law.sampled().then(|| md.add(sampling::variable()));
    (md, period)
}

/// The variable table of a controller FMU (for `flexarm package` and the tests).
pub fn model_description(
    config: &ControllerConfig,
    arm: Option<&ArmConfig>,
) -> Result<ModelDescription, String> {
    Ok(table(build(config, arm)?.as_ref()).0)
}

/// One instance of a controller FMU.
pub struct ControllerFmu {
    law: Box<dyn Law>,
    md: ModelDescription,
    /// A control law's sampling (None: the trajectory, never sampled).
    sampling: Option<sampling::Sampling>,
    /// Model Exchange: in event mode, where a sampled law is evaluated.
    event_mode: bool,
}

impl FmuModel for ControllerFmu {
    fn instantiate(ctx: &InstantiateContext) -> fmu_export::Result<Self> {
        let (config, arm) = match &ctx.resource_dir {
            Some(dir) => config::read_resources(dir)?,
            None => config::builtin_with_guid(&ctx.guid)?,
        };
        let law = build(&config, arm.as_ref())?;
        let (md, period) = table(law.as_ref());
        Ok(ControllerFmu {
            law,
            md,
            sampling: period.map(|vr| sampling::Sampling::new(vr, ctx.interface)),
            event_mode: false,
        })
    }

    fn description(&self) -> &ModelDescription {
        &self.md
    }

    fn initialize(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        self.law.initialize(v, time).map_err(Into::into)
    }

    fn update_outputs(
        &mut self,
        v: &mut Values,
        time: f64,
        _requested: &[u32],
    ) -> fmu_export::Result<bool> {
        let event_mode = std::mem::take(&mut self.event_mode);
        let now = self
            .sampling
            .as_mut()
            .is_none_or(|s| s.evaluate_now(v, time, event_mode));
        if now {
            self.law.outputs(v, time)?;
        }
        Ok(true)
    }

    fn update_discrete_states(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        self.event_mode = true;
        self.update_outputs(v, time, &[]).map(|_| ())
    }

    fn next_event_time(&self, v: &Values, time: f64) -> Option<f64> {
        self.sampling.as_ref()?.next_instant(v, time)
    }

    /// Advances the law's state only: its outputs at `time + h` depend on the inputs the
    /// importer sets next, so they are computed when read.
    fn do_step(&mut self, v: &mut Values, time: f64, h: f64) -> fmu_export::Result {
        self.law.advance(v, time, h).map_err(Into::into)
    }

    fn derivatives(&mut self, v: &mut Values, time: f64) -> fmu_export::Result {
        self.law.derivatives(v, time).map_err(Into::into)
    }

    fn dual_equations(&mut self, v: &mut DualValues, time: f64) -> fmu_export::Result<bool> {
        use fmu_export::derivatives::Variables;
        if let Some(s) = &self.sampling {
            if s.period(v.values()) > 0.0 {
                return Err(fmu_export::Error::discard(
                    "a sampled law (samplePeriod > 0) holds its outputs between samples: no \
                     derivatives are provided for it",
                ));
            }
        }
        Ok(self.law.dual_equations(v, time)?)
    }

    /// The law's internal state, then (for a control law) the last sample instant taken.
    fn internal_state(&self) -> Vec<f64> {
        let mut s = self.law.internal_state();
        s.extend(self.sampling.as_ref().map(|x| x.state()));
        s
    }

    fn restore(&mut self, v: &Values, internal: &[f64]) -> fmu_export::Result {
        let law = match (&mut self.sampling, internal.split_last()) {
            (Some(s), Some((last, law))) => {
                s.restore(*last);
                law
            }
            _ => internal,
        };
        self.law.restored(v, law).map_err(Into::into)
    }
}
