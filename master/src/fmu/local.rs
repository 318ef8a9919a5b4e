//! An instance of an FMU whose library is loaded into this process: each call is the C
//! function of the instance's FMI version, its status checked.

use super::{log_tail, Binding, EventInfo, Fmu, Step, Sweep};
use crate::error::{Error, Result, Status};
use fmi_sys::fmi2 as sys;
use model_description::FmiVersion;
use std::ffi::{c_void, CString};
use std::sync::Arc;

/// An FMU instance in this process: its C handle and the binding that made it.
pub(crate) struct Local {
    c: *mut c_void,
    pub name: String,
    _name: CString,
    binding: Arc<Binding>,
    /// FMI 2.0's callbacks, which must live as long as the instance.
    _callbacks: Option<Box<sys::fmi2CallbackFunctions>>,
    /// Start and stop time: FMI 3.0 takes them at fmi3EnterInitializationMode.
    experiment: (f64, Option<f64>),
    /// FMI 3.0's `bool` values of a Boolean get or set (FMI 2.0 passes `i32`s as they are),
    /// kept so that a call allocates only when it passes more values than any before.
    booleans: Vec<bool>,
}

// SAFETY: an FMI instance may be used from any thread as long as calls are not concurrent
// (the standard's rule); `Local` is only ever used through `&mut`.
unsafe impl Send for Local {}

impl Local {
    /// A new instance of `fmu` (whose library is `binding`), `model_exchange` or Co-Simulation.
    pub(super) fn instantiate(
        fmu: &Fmu,
        binding: &Arc<Binding>,
        name: &str,
        logging_on: bool,
        model_exchange: bool,
    ) -> Result<Local> {
        let cname =
            CString::new(name).map_err(|_| format!("instance name '{name}' contains NUL"))?;
        let guid =
            CString::new(fmu.info.guid.as_str()).map_err(|_| "GUID contains NUL".to_string())?;
        let mut callbacks = None;
        let c = match &**binding {
            Binding::Fmi2(b) => {
                let cb = Box::new(sys::fmi2CallbackFunctions {
                    logger: Some(crate::logger::fmi2),
                    allocateMemory: Some(alloc),
                    freeMemory: Some(free),
                    stepFinished: None,
                    // The logger's environment is the instance name (kept in the instance):
                    // messages are filed under the name this master gave, whatever name the
                    // FMU passes.
                    componentEnvironment: cname.as_ptr() as *mut c_void,
                });
                let res = CString::new(fmu.resource_uri())
                    .map_err(|_| "resource path contains NUL".to_string())?;
                // SAFETY: all pointers are valid NUL-terminated strings and a callback struct
                // that lives as long as the instance (it is moved into it).
                let c = unsafe {
                    b.fmi2Instantiate(
                        cname.as_ptr(),
                        if model_exchange {
                            sys::fmi2Type_fmi2ModelExchange
                        } else {
                            sys::fmi2Type_fmi2CoSimulation
                        },
                        guid.as_ptr(),
                        res.as_ptr(),
                        &*cb,
                        0,
                        i32::from(logging_on),
                    )
                };
                callbacks = Some(cb);
                c
            }
            Binding::Fmi3(b) => {
                let res = CString::new(fmu.resource_path())
                    .map_err(|_| "resource path contains NUL".to_string())?;
                // The logger's environment is the instance name (kept in the instance).
                let env = cname.as_ptr() as *mut c_void;
                // SAFETY: valid NUL-terminated strings that outlive the call, the name for
                // as long as the instance; no intermediate variables.
                unsafe {
                    if model_exchange {
                        b.fmi3InstantiateModelExchange(
                            cname.as_ptr(),
                            guid.as_ptr(),
                            res.as_ptr(),
                            false,
                            logging_on,
                            env,
                            Some(crate::logger::fmi3),
                        )
                    } else {
                        b.fmi3InstantiateCoSimulation(
                            cname.as_ptr(),
                            guid.as_ptr(),
                            res.as_ptr(),
                            false,
                            logging_on,
                            false,
                            false,
                            std::ptr::null(),
                            0,
                            env,
                            Some(crate::logger::fmi3),
                            None,
                        )
                    }
                }
            }
        };
        if c.is_null() {
            let func = match (&**binding, model_exchange) {
                (Binding::Fmi2(_), _) => "fmi2Instantiate",
                (Binding::Fmi3(_), false) => "fmi3InstantiateCoSimulation",
                (Binding::Fmi3(_), true) => "fmi3InstantiateModelExchange",
            };
            return Err(format!(
                "{func} of {name} ({}) failed{}",
                fmu.path.display(),
                log_tail(name)
            )
            .into());
        }
        Ok(Local {
            c,
            name: name.to_string(),
            _name: cname,
            binding: binding.clone(),
            _callbacks: callbacks,
            experiment: (0.0, None),
            booleans: Vec::new(),
        })
    }
}

unsafe extern "C" fn alloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc is the allocator FMI 2.0 expects behind allocateMemory.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut std::ffi::c_void) {
    // SAFETY: p comes from alloc above (calloc) or is NULL.
    unsafe { libc_free(p) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut std::ffi::c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut std::ffi::c_void);
}

/// Calls the FMI 2.0 or the FMI 3.0 function of the instance's binding and checks the
/// status. Both arms are unsafe C calls with the instance's live pointer and arguments that
/// satisfy the function's contract (slices passed with their own lengths).
macro_rules! call {
    ($self:ident, $name2:expr => |$b2:ident| $e2:expr, $name3:expr => |$b3:ident| $e3:expr) => {{
        match &*$self.binding {
            // SAFETY: see the macro's documentation.
            Binding::Fmi2($b2) => {
                let s = unsafe { $e2 };
                $self.check($name2, s)
            }
            // SAFETY: see the macro's documentation.
            Binding::Fmi3($b3) => {
                let s = unsafe { $e3 };
                $self.check($name3, s)
            }
        }
    }};
}

/// A typed getter and setter whose FMI 2.0 and 3.0 functions differ only in 3.0's trailing
/// value count (Booleans differ in type as well and are written out).
macro_rules! typed_io {
    ($($get:ident, $set:ident: $t:ty => $g2:ident, $s2:ident, $g3:ident, $s3:ident;)*) => {$(
        pub fn $set(&mut self, vrs: &[u32], values: &[$t]) -> Result<()> {
            let n = vrs.len().min(values.len());
            call!(self,
                stringify!($s2) => |b| b.$s2(self.c, vrs.as_ptr(), n, values.as_ptr()),
                stringify!($s3) => |b| b.$s3(self.c, vrs.as_ptr(), n, values.as_ptr(), n))
        }

        pub fn $get(&mut self, vrs: &[u32], out: &mut [$t]) -> Result<()> {
            let n = vrs.len().min(out.len());
            call!(self,
                stringify!($g2) => |b| b.$g2(self.c, vrs.as_ptr(), n, out.as_mut_ptr()),
                stringify!($g3) => |b| b.$g3(self.c, vrs.as_ptr(), n, out.as_mut_ptr(), n))
        }
    )*};
}

impl Local {
    pub fn fmi_version(&self) -> FmiVersion {
        match &*self.binding {
            Binding::Fmi2(_) => FmiVersion::Fmi2,
            Binding::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// OK and Warning pass; anything else is an error with the instance's recent log. The
    /// status numbers are the same in FMI 2.0 and 3.0 (3.0 has no Pending).
    fn check(&self, what: &str, status: u32) -> Result<()> {
        match Status::from_code(status) {
            None => Ok(()),
            Some(status) => Err(Error::Call {
                function: what.to_string(),
                instance: self.name.clone(),
                status,
                prefix: self.fmi_version().prefix(),
                log: log_tail(&self.name),
            }),
        }
    }

    /// `fmi2SetupExperiment`; with FMI 3.0 the times are kept for fmi3EnterInitializationMode.
    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.experiment = (start, stop);
        match &*self.binding {
            Binding::Fmi2(b) => {
                // SAFETY: c is a live component of this binding.
                let s = unsafe {
                    b.fmi2SetupExperiment(
                        self.c,
                        0,
                        0.0,
                        start,
                        i32::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                };
                self.check("fmi2SetupExperiment", s)
            }
            Binding::Fmi3(_) => Ok(()),
        }
    }

    pub fn enter_initialization(&mut self) -> Result<()> {
        let (start, stop) = self.experiment;
        call!(self,
            "fmi2EnterInitializationMode" => |b| b.fmi2EnterInitializationMode(self.c),
            "fmi3EnterInitializationMode" => |b| b.fmi3EnterInitializationMode(
                self.c, false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0)))
    }

    pub fn exit_initialization(&mut self) -> Result<()> {
        call!(self,
            "fmi2ExitInitializationMode" => |b| b.fmi2ExitInitializationMode(self.c),
            "fmi3ExitInitializationMode" => |b| b.fmi3ExitInitializationMode(self.c))
    }

    typed_io! {
        get_real, set_real: f64 => fmi2GetReal, fmi2SetReal, fmi3GetFloat64, fmi3SetFloat64;
        get_integer, set_integer: i32 => fmi2GetInteger, fmi2SetInteger, fmi3GetInt32, fmi3SetInt32;
    }

    /// Booleans as FMI 2.0's `int`s (FMI 3.0's `bool`s converted here).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let n = vrs.len().min(values.len());
        let mut bools = std::mem::take(&mut self.booleans);
        if self.fmi_version() == FmiVersion::Fmi3 {
            bools.clear();
            bools.extend(values[..n].iter().map(|v| *v != 0));
        }
        let r = call!(self,
            "fmi2SetBoolean" => |b| b.fmi2SetBoolean(self.c, vrs.as_ptr(), n, values.as_ptr()),
            "fmi3SetBoolean" => |b| b.fmi3SetBoolean(self.c, vrs.as_ptr(), n, bools.as_ptr(), n));
        self.booleans = bools;
        r
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        let n = vrs.len().min(out.len());
        let mut bools = std::mem::take(&mut self.booleans);
        if self.fmi_version() == FmiVersion::Fmi3 {
            bools.clear();
            bools.resize(n, false);
        }
        let r = call!(self,
            "fmi2GetBoolean" => |b| b.fmi2GetBoolean(self.c, vrs.as_ptr(), n, out.as_mut_ptr()),
            "fmi3GetBoolean" => |b| b.fmi3GetBoolean(self.c, vrs.as_ptr(), n, bools.as_mut_ptr(), n));
        if r.is_ok() && self.fmi_version() == FmiVersion::Fmi3 {
            for (o, b) in out.iter_mut().zip(&bools) {
                *o = i32::from(*b);
            }
        }
        self.booleans = bools;
        r
    }

    /// One communication step from `t` by `h`: [`Step::Done`], or [`Step::Terminated`] at the
    /// time the FMU reached when it asks to end the simulation (FMI 2.0: `fmi2Discard` and then
    /// `fmi2Terminated` true; FMI 3.0: `terminateSimulation`, or an early return).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Step> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        let r = call!(self,
            "fmi2DoStep" => |b| b.fmi2DoStep(self.c, t, h, 1),
            "fmi3DoStep" => |b| b.fmi3DoStep(self.c, t, h, true, &mut event, &mut terminate, &mut early, &mut last));
        // The context is formatted only on failure: this runs every step.
        let r = r.map_err(|mut e| {
            if let Error::Call { function, .. } = &mut e {
                function.push_str(&format!("(t = {t}, h = {h})"));
            }
            e
        });
        match self.fmi_version() {
            FmiVersion::Fmi2 => match r {
                Ok(()) => Ok(Step::Done),
                Err(e) if e.status() == Some(Status::Discard) => match self.fmi2_terminated()? {
                    Some(at) => Ok(Step::Terminated { at }),
                    None => Err(e),
                },
                Err(e) => Err(e),
            },
            FmiVersion::Fmi3 => {
                r?;
                if terminate || early {
                    Ok(Step::Terminated { at: last })
                } else {
                    Ok(Step::Done)
                }
            }
        }
    }

    /// After a Discarded FMI 2.0 step: the time reached, if the FMU asks to terminate.
    fn fmi2_terminated(&mut self) -> Result<Option<f64>> {
        let Binding::Fmi2(b) = &*self.binding else {
            return Ok(None);
        };
        let (mut stop, mut last) = (0, 0.0);
        // SAFETY: c is a live component of this binding; the out-pointers are valid.
        let s = unsafe {
            b.fmi2GetBooleanStatus(self.c, sys::fmi2StatusKind_fmi2Terminated, &mut stop)
        };
        if Status::from_code(s).is_some() || stop == 0 {
            return Ok(None);
        }
        // SAFETY: as above.
        let s = unsafe {
            b.fmi2GetRealStatus(
                self.c,
                sys::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut last,
            )
        };
        self.check("fmi2GetRealStatus", s)?;
        Ok(Some(last))
    }

    /// Exact partial derivatives, `J` the Jacobian of `unknowns` over `knowns`: `out = J seed`
    /// ([`Sweep::Forward`], `fmi2GetDirectionalDerivative`, `fmi3GetDirectionalDerivative`) or
    /// `out = J' seed` ([`Sweep::Adjoint`], `fmi3GetAdjointDerivative`; FMI 2.0 has none). An
    /// FMU that does not export the function gets a clear error.
    pub fn derivative(
        &mut self,
        sweep: Sweep,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let (nu, nk) = (unknowns.len(), knowns.len());
        let (want_seed, want_out, function) = match sweep {
            Sweep::Forward => (nk, nu, "directional derivative"),
            Sweep::Adjoint => (nu, nk, "adjoint derivative"),
        };
        if seed.len() != want_seed || out.len() != want_out {
            return Err(
                format!("{function}: {want_seed} seeds and {want_out} results wanted").into(),
            );
        }
        let missing = || Err(format!("{} exports no {function} function", self.name).into());
        let (u, k, s, o) = (
            unknowns.as_ptr(),
            knowns.as_ptr(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        );
        match sweep {
            Sweep::Forward => {
                let present = match &*self.binding {
                    Binding::Fmi2(b) => b.fmi2GetDirectionalDerivative.is_ok(),
                    Binding::Fmi3(b) => b.fmi3GetDirectionalDerivative.is_ok(),
                };
                if !present {
                    return missing();
                }
                call!(self,
                    "fmi2GetDirectionalDerivative" => |b| b.fmi2GetDirectionalDerivative(self.c, u, nu, k, nk, s, o),
                    "fmi3GetDirectionalDerivative" => |b| b.fmi3GetDirectionalDerivative(self.c, u, nu, k, nk, s, nk, o, nu))
            }
            Sweep::Adjoint => {
                let Binding::Fmi3(b) = &*self.binding else {
                    return Err("FMI 2.0 has no adjoint derivatives".into());
                };
                if b.fmi3GetAdjointDerivative.is_err() {
                    return missing();
                }
                // SAFETY: c is a live instance of this binding; the pointers are the slices
                // of the lengths passed.
                let status =
                    unsafe { b.fmi3GetAdjointDerivative(self.c, u, nu, k, nk, s, nu, o, nk) };
                self.check("fmi3GetAdjointDerivative", status)
            }
        }
    }

    pub fn reset(&mut self) -> Result<()> {
        crate::log::clear(&self.name);
        call!(self,
            "fmi2Reset" => |b| b.fmi2Reset(self.c),
            "fmi3Reset" => |b| b.fmi3Reset(self.c))
    }

    // --- Model Exchange ---

    pub fn set_time(&mut self, t: f64) -> Result<()> {
        call!(self,
            "fmi2SetTime" => |b| b.fmi2SetTime(self.c, t),
            "fmi3SetTime" => |b| b.fmi3SetTime(self.c, t))
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        call!(self,
            "fmi2SetContinuousStates" => |b| b.fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()),
            "fmi3SetContinuousStates" => |b| b.fmi3SetContinuousStates(self.c, x.as_ptr(), x.len()))
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetContinuousStates" => |b| b.fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len()),
            "fmi3GetContinuousStates" => |b| b.fmi3GetContinuousStates(self.c, x.as_mut_ptr(), x.len()))
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetDerivatives" => |b| b.fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()),
            "fmi3GetContinuousStateDerivatives" => |b| b.fmi3GetContinuousStateDerivatives(
                self.c, dx.as_mut_ptr(), dx.len()))
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: one round of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo> {
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let mut f3 = [false; 5];
        let [a, b3, d, e, f] = &mut f3;
        let mut next = 0.0;
        call!(self,
            "fmi2NewDiscreteStates" => |b| b.fmi2NewDiscreteStates(self.c, &mut info),
            "fmi3UpdateDiscreteStates" => |b| b.fmi3UpdateDiscreteStates(self.c, a, b3, d, e, f, &mut next))?;
        let (needed, terminate, changed, timed, next) = match self.fmi_version() {
            FmiVersion::Fmi2 => (
                info.newDiscreteStatesNeeded != 0,
                info.terminateSimulation != 0,
                info.valuesOfContinuousStatesChanged != 0,
                info.nextEventTimeDefined != 0,
                info.nextEventTime,
            ),
            FmiVersion::Fmi3 => (f3[0], f3[1], f3[3], f3[4], next),
        };
        if timed && !next.is_finite() {
            return Err(format!("{} asks for a time event at t = {next}", self.name).into());
        }
        Ok(EventInfo {
            new_discrete_states_needed: needed,
            terminate_simulation: terminate,
            values_of_continuous_states_changed: changed,
            next_event_time: timed.then_some(next),
        })
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        call!(self,
            "fmi2EnterEventMode" => |b| b.fmi2EnterEventMode(self.c),
            "fmi3EnterEventMode" => |b| b.fmi3EnterEventMode(self.c))
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        call!(self,
            "fmi2EnterContinuousTimeMode" => |b| b.fmi2EnterContinuousTimeMode(self.c),
            "fmi3EnterContinuousTimeMode" => |b| b.fmi3EnterContinuousTimeMode(self.c))
    }

    /// `fmi2/3GetEventIndicators` into `z` (its length the FMU's number of indicators).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        call!(self,
            "fmi2GetEventIndicators" => |b| b.fmi2GetEventIndicators(self.c, z.as_mut_ptr(), z.len()),
            "fmi3GetEventIndicators" => |b| b.fmi3GetEventIndicators(self.c, z.as_mut_ptr(), z.len()))
    }

    /// `fmi2/3CompletedIntegratorStep`: whether the FMU asks for an event (a step event) and
    /// whether it asks to end the simulation.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool)> {
        let (mut event, mut stop) = (0, 0);
        let (mut event3, mut stop3) = (false, false);
        call!(self,
            "fmi2CompletedIntegratorStep" => |b| b.fmi2CompletedIntegratorStep(self.c, 1, &mut event, &mut stop),
            "fmi3CompletedIntegratorStep" => |b| b.fmi3CompletedIntegratorStep(self.c, true, &mut event3, &mut stop3))?;
        Ok((event != 0 || event3, stop != 0 || stop3))
    }

    pub fn terminate(&mut self) -> Result<()> {
        call!(self,
            "fmi2Terminate" => |b| b.fmi2Terminate(self.c),
            "fmi3Terminate" => |b| b.fmi3Terminate(self.c))
    }
}

impl Drop for Local {
    fn drop(&mut self) {
        // SAFETY: c is live and freed exactly once, here.
        unsafe {
            match &*self.binding {
                Binding::Fmi2(b) => b.fmi2FreeInstance(self.c),
                Binding::Fmi3(b) => b.fmi3FreeInstance(self.c),
            }
        };
    }
}
