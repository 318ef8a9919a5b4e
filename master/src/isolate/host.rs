//! The host process's side (`flexarm fmu-host`): it loads one FMU, makes one instance of it and
//! makes the calls the master sends, replying with what each returns and what the FMU logged.
//! It ends when the master closes the connection (or dies: Linux then kills the host).

use super::wire::{receive, In, Op, Out, Reply};
use crate::error::{Error, Result};
use crate::fmu::{Fmu, Instance, Step, Sweep};
use std::path::{Path, PathBuf};

/// The descriptor the master passes its end of the connection on.
pub(super) const FD: i32 = 3;

/// Serves the master that started this process; the process's exit code.
pub fn serve() -> std::process::ExitCode {
    #[cfg(unix)]
    {
        use std::os::fd::FromRawFd;
        // SAFETY: by the protocol the master starts the host with its end of a connected
        // socket on descriptor 3, owned by nobody else in this process. A host started by hand
        // has no such descriptor and fails at the first read below, with a clear message.
        let stream = unsafe { std::os::unix::net::UnixStream::from_raw_fd(FD) };
        match Server::default().run(stream) {
            Ok(()) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("flexarm fmu-host: {e}");
                std::process::ExitCode::FAILURE
            }
        }
    }
    #[cfg(not(unix))]
    {
        eprintln!("flexarm fmu-host: FMU isolation needs a Unix system");
        std::process::ExitCode::FAILURE
    }
}

/// The instance, and scratch reused from call to call.
#[cfg(unix)]
#[derive(Default)]
struct Server {
    fmu: Option<Fmu>,
    instance: Option<Instance>,
    vrs: Vec<u32>,
    knowns: Vec<u32>,
    reals: Vec<f64>,
    more: Vec<f64>,
    ints: Vec<i32>,
}

#[cfg(unix)]
impl Server {
    fn run(&mut self, stream: std::os::unix::net::UnixStream) -> Result<()> {
        crate::log::install();
        crate::log::quiet_warnings();
        let io = |source| Error::Io {
            what: "the connection to the master (flexarm fmu-host is started by `flexarm run \
                   --isolate`, not by hand)"
                .into(),
            source,
        };
        // Buffered reads: the calls posted together arrive in one read.
        let mut reader = std::io::BufReader::new(stream.try_clone().map_err(io)?);
        let mut writer = stream;
        let (mut buf, mut replies, mut payload) = (Vec::new(), Out::default(), Out::default());
        while receive(&mut reader, &mut buf).map_err(io)? {
            payload.clear();
            let mut r = In::new(&buf);
            let (op, wait) = (r.u8()?, r.bool()?);
            if wait {
                // The replies of the calls posted before go first: should this call crash the
                // host, the master reads them and knows the call it died in.
                replies.flush(&mut writer).map_err(io)?;
            }
            let result = self.execute(op, r, &mut payload);
            replies.start();
            // What the FMU logged during the call (an error carries its own log).
            let name = self.instance.as_ref().map(|i| i.name.clone());
            let logged = name.map(|n| crate::log::drain(&n)).unwrap_or_default();
            replies.len(logged.len());
            for m in &logged {
                replies.u8(m.level as u8);
                replies.str(&m.text);
            }
            match result {
                Ok(()) => {
                    replies.u8(Reply::Ok as u8);
                    replies.extend(payload.bytes());
                }
                Err(e) => match e.root() {
                    Error::Call {
                        function,
                        status,
                        log,
                        ..
                    } => {
                        replies.u8(Reply::Call as u8);
                        replies.str(function);
                        replies.u32(status.code());
                        replies.str(log);
                    }
                    _ => {
                        replies.u8(Reply::Other as u8);
                        replies.str(&e.to_string());
                    }
                },
            }
            replies.end().map_err(io)?;
            // The replies of calls the master does not wait for go with the next it does.
            if wait {
                replies.flush(&mut writer).map_err(io)?;
            }
        }
        Ok(())
    }

    /// Makes the call `op` with the arguments in `r`, writing what it returns to `out`.
    fn execute(&mut self, op: u8, mut r: In, out: &mut Out) -> Result<()> {
        let op = Op::from_u8(op).ok_or("an unknown call (a version mismatch?)")?;
        if op == Op::Instantiate {
            if self.instance.is_some() {
                return Err("a host serves one instance".into());
            }
            let (dir, shown, name) = (r.str()?, r.str()?, r.str()?);
            let (model_exchange, logging_on) = (r.bool()?, r.bool()?);
            let fmu = Fmu::from_dir(Path::new(shown), PathBuf::from(dir), None, None)?;
            let instance = if model_exchange {
                fmu.instantiate_model_exchange(name, logging_on)?
            } else {
                fmu.instantiate(name, logging_on)?
            };
            self.fmu = Some(fmu);
            self.instance = Some(instance);
            return Ok(());
        }
        let i = self.instance.as_mut().ok_or("no instance yet")?;
        match op {
            Op::Instantiate => unreachable!("handled above"),
            Op::Setup => {
                let start = r.f64()?;
                let stop = r.bool()?.then_some(r.f64()?);
                i.setup(start, stop)
            }
            Op::EnterInitialization => i.enter_initialization(),
            Op::ExitInitialization => i.exit_initialization(),
            Op::SetReal => {
                r.u32s(&mut self.vrs)?;
                r.f64s(&mut self.reals)?;
                i.set_real(&self.vrs, &self.reals)
            }
            Op::SetInteger | Op::SetBoolean => {
                r.u32s(&mut self.vrs)?;
                r.i32s(&mut self.ints)?;
                if op == Op::SetInteger {
                    i.set_integer(&self.vrs, &self.ints)
                } else {
                    i.set_boolean(&self.vrs, &self.ints)
                }
            }
            Op::GetReal => {
                r.u32s(&mut self.vrs)?;
                self.reals.clear();
                self.reals.resize(r.len()?, 0.0);
                i.get_real(&self.vrs, &mut self.reals)?;
                out.f64s(&self.reals);
                Ok(())
            }
            Op::GetInteger | Op::GetBoolean => {
                r.u32s(&mut self.vrs)?;
                self.ints.clear();
                self.ints.resize(r.len()?, 0);
                if op == Op::GetInteger {
                    i.get_integer(&self.vrs, &mut self.ints)?;
                } else {
                    i.get_boolean(&self.vrs, &mut self.ints)?;
                }
                out.i32s(&self.ints);
                Ok(())
            }
            Op::DoStep => {
                let (t, h) = (r.f64()?, r.f64()?);
                match i.do_step(t, h)? {
                    Step::Done => out.bool(false),
                    Step::Terminated { at } => {
                        out.bool(true);
                        out.f64(at);
                    }
                }
                Ok(())
            }
            Op::Derivative => {
                let sweep = if r.bool()? {
                    Sweep::Adjoint
                } else {
                    Sweep::Forward
                };
                r.u32s(&mut self.vrs)?;
                r.u32s(&mut self.knowns)?;
                r.f64s(&mut self.more)?;
                self.reals.clear();
                self.reals.resize(r.len()?, 0.0);
                i.derivative(
                    sweep,
                    (&self.vrs, &self.knowns),
                    &self.more,
                    &mut self.reals,
                )?;
                out.f64s(&self.reals);
                Ok(())
            }
            Op::Reset => i.reset(),
            Op::SetTime => i.set_time(r.f64()?),
            Op::SetContinuousStates => {
                r.f64s(&mut self.reals)?;
                i.set_continuous_states(&self.reals)
            }
            Op::GetContinuousStates | Op::GetDerivatives | Op::GetEventIndicators => {
                self.reals.clear();
                self.reals.resize(r.len()?, 0.0);
                match op {
                    Op::GetContinuousStates => i.get_continuous_states(&mut self.reals)?,
                    Op::GetDerivatives => i.get_derivatives(&mut self.reals)?,
                    _ => i.get_event_indicators(&mut self.reals)?,
                }
                out.f64s(&self.reals);
                Ok(())
            }
            Op::NewDiscreteStates => {
                let e = i.new_discrete_states()?;
                out.bool(e.new_discrete_states_needed);
                out.bool(e.terminate_simulation);
                out.bool(e.values_of_continuous_states_changed);
                out.bool(e.next_event_time.is_some());
                out.f64(e.next_event_time.unwrap_or(0.0));
                Ok(())
            }
            Op::EnterEventMode => i.enter_event_mode(),
            Op::EnterContinuousTimeMode => i.enter_continuous_time_mode(),
            Op::CompletedIntegratorStep => {
                let (event, stop) = i.completed_integrator_step()?;
                out.bool(event);
                out.bool(stop);
                Ok(())
            }
            Op::Terminate => i.terminate(),
        }
    }
}
