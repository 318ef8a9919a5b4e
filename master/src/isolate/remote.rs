//! The master's side: an instance whose FMU runs in a host process, each call a message and
//! its reply. A host that dies (a crash, an abort) or a call that outlasts the call timeout
//! ends in an error naming the instance, the call and the simulated time; the host is then
//! gone and every later call says so.

use super::wire::{receive, In, Op, Out, Reply};
use super::Host;
use crate::error::{Error, Result, Status};
use crate::fmu::{EventInfo, Fmu, Step, Sweep};
use model_description::FmiVersion;
use std::os::unix::net::UnixStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub(crate) struct Remote {
    name: String,
    version: FmiVersion,
    child: Child,
    /// The connection: written whole batches at a time, read through a buffer (the replies
    /// of a batch arrive in one read).
    stream: UnixStream,
    reader: std::io::BufReader<UnixStream>,
    out: Out,
    buf: Vec<u8>,
    /// Where the reply's return values start in `buf`.
    payload: usize,
    /// The simulated time of the last step or `set_time`, and the last step's size, for
    /// messages.
    time: f64,
    step: f64,
    /// Why the host is gone, once it is.
    gone: Option<String>,
    /// Calls sent whose replies are not read yet (sets: their replies are read before the
    /// next call that returns something, so that a step's sets cost no round trip each).
    pending: Vec<Op>,
}

/// At most this many calls in flight: far below what the socket buffers hold, so that
/// neither side blocks on a write while the other does.
const MAX_PENDING: usize = 32;

/// What ended a host process, said for a user.
fn ended(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.signal(), status.code()) {
        (Some(sig), _) => {
            let name = match sig {
                4 => "SIGILL",
                6 => "SIGABRT",
                7 => "SIGBUS",
                8 => "SIGFPE",
                9 => "SIGKILL",
                11 => "SIGSEGV",
                15 => "SIGTERM",
                _ => "a signal",
            };
            format!("its process was killed by {name} (signal {sig})")
        }
        (None, Some(code)) => format!("its process exited with status {code}"),
        (None, None) => "its process ended".to_string(),
    }
}

impl Remote {
    /// Starts a host for an instance `name` of `fmu` and instantiates it there.
    pub(crate) fn instantiate(
        host: &Host,
        fmu: &Fmu,
        name: &str,
        logging_on: bool,
        model_exchange: bool,
    ) -> Result<Remote> {
        let (stream, theirs) = UnixStream::pair().map_err(|source| Error::Io {
            what: "cannot make a connection to an FMU host".into(),
            source,
        })?;
        let mut cmd = Command::new(&host.program);
        cmd.args(&host.args).stdin(Stdio::null());
        super::pass_descriptor(&mut cmd, &theirs);
        let child = cmd.spawn().map_err(|source| Error::Io {
            what: format!("cannot start the FMU host {}", host.program.display()),
            source,
        })?;
        drop(theirs);
        stream
            .set_read_timeout(host.call_timeout)
            .map_err(|source| Error::Io {
                what: "cannot set the call timeout".into(),
                source,
            })?;
        let reader = stream.try_clone().map_err(|source| Error::Io {
            what: "cannot read the connection to an FMU host".into(),
            source,
        })?;
        let mut remote = Remote {
            name: name.to_string(),
            version: fmu.info.fmi_version,
            child,
            reader: std::io::BufReader::new(reader),
            stream,
            out: Out::default(),
            buf: Vec::new(),
            payload: 0,
            time: 0.0,
            step: 0.0,
            gone: None,
            pending: Vec::with_capacity(MAX_PENDING),
        };
        remote.begin(Op::Instantiate);
        remote.out.str(&fmu.dir.to_string_lossy());
        remote.out.str(&fmu.path.to_string_lossy());
        remote.out.str(name);
        remote.out.bool(model_exchange);
        remote.out.bool(logging_on);
        remote.exchange(Op::Instantiate)?;
        Ok(remote)
    }

    pub fn fmi_version(&self) -> FmiVersion {
        self.version
    }

    /// Waits for the calls posted (sets): their first error, or `Ok`.
    pub fn sync(&mut self) -> Result<()> {
        self.settle()
    }

    /// Starts the message of a call (after the calls posted and not sent yet).
    fn begin(&mut self, op: Op) -> &mut Out {
        self.out.start();
        self.out.u8(op as u8);
        self.out.bool(true); // waited for, unless posted
        &mut self.out
    }

    /// The error of a host that is gone: `what` happened during `op`.
    fn fail(&mut self, op: Op, what: String) -> Error {
        let function = op.function(self.version);
        // As an FMU's own error of the call says it (fmu/local.rs).
        let message = match op {
            Op::DoStep => format!(
                "{function}(t = {}, h = {}) of {} (isolated): {what}",
                self.time, self.step, self.name
            ),
            _ => format!(
                "{function} of {} at t = {} (isolated): {what}",
                self.name, self.time
            ),
        };
        self.gone = Some(message.clone());
        message.into()
    }

    /// Sends the message begun, waits for the reply and reads its head (what the FMU logged,
    /// how the call ended): `Ok` when the call returned OK or Warning, its return values then
    /// in [`Remote::reply`]. The replies of the calls posted before are read first (the host
    /// answers in order); an error among them is the result, as the first failed call's.
    fn exchange(&mut self, op: Op) -> Result<()> {
        self.out.wait(true);
        self.send(op)?;
        let posted = self.settle();
        if self.gone.is_some() {
            return posted;
        }
        let own = self.receive(op);
        posted.and(own)
    }

    /// Sends the message begun without waiting for its reply: a set, whose reply (nothing but
    /// a status) is read with the next call's.
    fn post(&mut self, op: Op) -> Result<()> {
        self.alive()?;
        if self.pending.len() + 1 >= MAX_PENDING {
            // Enough in flight: this one is waited for, with those before it.
            return self.exchange(op);
        }
        self.out.wait(false);
        if let Err(e) = self.out.end() {
            return Err(self.unsendable(op, e));
        }
        self.pending.push(op);
        Ok(())
    }

    /// Sends the frame begun (waited for) and every frame posted before it, in one write.
    fn send(&mut self, op: Op) -> Result<()> {
        self.alive()?;
        if let Err(e) = self.out.end() {
            return Err(self.unsendable(op, e));
        }
        self.flush(op)
    }

    /// Writes every frame ended so far, in one write.
    fn flush(&mut self, op: Op) -> Result<()> {
        match self.out.flush(&mut self.stream) {
            Ok(()) => Ok(()),
            // A closed connection: the host died, in this call or in one posted before.
            Err(_) => {
                let op = self.pending.first().copied().unwrap_or(op);
                self.pending.clear();
                Err(self.died(op))
            }
        }
    }

    /// `Ok` while the host is there; once it is gone, what is begun is dropped and every call
    /// says why.
    fn alive(&mut self) -> Result<()> {
        match &self.gone {
            None => Ok(()),
            Some(why) => {
                self.out.clear();
                Err(format!("{}'s host is gone: {why}", self.name).into())
            }
        }
    }

    /// A message that cannot be framed (too long): nothing of it or of the calls posted with
    /// it is sent, so the instance is given up.
    fn unsendable(&mut self, op: Op, e: std::io::Error) -> Error {
        self.out.clear();
        self.pending.clear();
        self.fail(op, e.to_string())
    }

    /// Reads the replies of the calls posted: the first error among them, or `Ok`.
    fn settle(&mut self) -> Result<()> {
        if !self.out.bytes().is_empty() {
            // Posted and not sent (a sync): the last of them now asks for the replies.
            self.out.wait(true);
            self.flush(Op::SetReal)?;
        }
        let mut first = Ok(());
        for k in 0..self.pending.len() {
            let r = self.receive(self.pending[k]);
            if self.gone.is_some() {
                self.pending.clear();
                return first.and(r);
            }
            first = first.and(r);
        }
        self.pending.clear();
        first
    }

    /// Reads the reply of `op`.
    fn receive(&mut self, op: Op) -> Result<()> {
        let started = Instant::now();
        match receive(&mut self.reader, &mut self.buf) {
            Ok(true) => self.head(),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                let _ = self.child.kill();
                let _ = self.child.wait();
                let waited = started.elapsed().as_secs_f64();
                Err(self.fail(
                    op,
                    format!("the call did not return within {waited:.1} s (--call-timeout); its process was killed"),
                ))
            }
            _ => Err(self.died(op)),
        }
    }

    /// The host closed the connection: it died in `op`.
    fn died(&mut self, op: Op) -> Error {
        let what = match self.child.wait() {
            Ok(s) => ended(s),
            Err(e) => format!("its process is gone ({e})"),
        };
        self.fail(op, what)
    }

    /// Reads the reply's log and status.
    fn head(&mut self) -> Result<()> {
        let mut r = In::new(&self.buf);
        for _ in 0..r.len()? {
            let level = match r.u8()? {
                1 => log::Level::Error,
                2 => log::Level::Warn,
                3 => log::Level::Info,
                4 => log::Level::Debug,
                _ => log::Level::Trace,
            };
            crate::log::keep(&self.name, level, r.str()?.to_string());
        }
        let tag = r.u8()?;
        if tag == Reply::Ok as u8 {
            self.payload = self.buf.len() - r.rest();
            return Ok(());
        }
        if tag == Reply::Call as u8 {
            let function = r.str()?.to_string();
            let status = Status::from_code(r.u32()?).unwrap_or(Status::Error);
            let log = r.str()?.to_string();
            return Err(Error::Call {
                function,
                instance: self.name.clone(),
                status,
                prefix: self.version.prefix(),
                log,
            });
        }
        Err(r.str()?.to_string().into())
    }

    /// The return values of the last call.
    fn reply(&self) -> In<'_> {
        In::new(&self.buf[self.payload..])
    }

    fn simple(&mut self, op: Op) -> Result<()> {
        self.begin(op);
        self.exchange(op)
    }

    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.time = start;
        let o = self.begin(Op::Setup);
        o.f64(start);
        o.bool(stop.is_some());
        o.f64(stop.unwrap_or(0.0));
        self.exchange(Op::Setup)
    }

    pub fn enter_initialization(&mut self) -> Result<()> {
        self.simple(Op::EnterInitialization)
    }

    pub fn exit_initialization(&mut self) -> Result<()> {
        self.simple(Op::ExitInitialization)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let n = vrs.len().min(values.len());
        let o = self.begin(Op::SetReal);
        o.u32s(&vrs[..n]);
        o.f64s(&values[..n]);
        self.post(Op::SetReal)
    }

    fn set_ints(&mut self, op: Op, vrs: &[u32], values: &[i32]) -> Result<()> {
        let n = vrs.len().min(values.len());
        let o = self.begin(op);
        o.u32s(&vrs[..n]);
        o.i32s(&values[..n]);
        self.post(op)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.set_ints(Op::SetInteger, vrs, values)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.set_ints(Op::SetBoolean, vrs, values)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        let n = vrs.len().min(out.len());
        let o = self.begin(Op::GetReal);
        o.u32s(&vrs[..n]);
        o.len(n);
        self.exchange(Op::GetReal)?;
        self.reply().f64s_into(&mut out[..n])
    }

    fn get_ints(&mut self, op: Op, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        let n = vrs.len().min(out.len());
        let o = self.begin(op);
        o.u32s(&vrs[..n]);
        o.len(n);
        self.exchange(op)?;
        self.reply().i32s_into(&mut out[..n])
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.get_ints(Op::GetInteger, vrs, out)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.get_ints(Op::GetBoolean, vrs, out)
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Step> {
        (self.time, self.step) = (t, h);
        let o = self.begin(Op::DoStep);
        o.f64(t);
        o.f64(h);
        self.exchange(Op::DoStep)?;
        let mut r = self.reply();
        Ok(if r.bool()? {
            Step::Terminated { at: r.f64()? }
        } else {
            Step::Done
        })
    }

    pub fn derivative(
        &mut self,
        sweep: Sweep,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let o = self.begin(Op::Derivative);
        o.bool(sweep == Sweep::Adjoint);
        o.u32s(unknowns);
        o.u32s(knowns);
        o.f64s(seed);
        o.len(out.len());
        self.exchange(Op::Derivative)?;
        self.reply().f64s_into(out)
    }

    pub fn reset(&mut self) -> Result<()> {
        crate::log::clear(&self.name);
        self.simple(Op::Reset)
    }

    pub fn set_time(&mut self, t: f64) -> Result<()> {
        self.time = t;
        self.begin(Op::SetTime).f64(t);
        self.post(Op::SetTime)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        self.begin(Op::SetContinuousStates).f64s(x);
        self.post(Op::SetContinuousStates)
    }

    fn get_vector(&mut self, op: Op, x: &mut [f64]) -> Result<()> {
        self.begin(op).len(x.len());
        self.exchange(op)?;
        self.reply().f64s_into(x)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        self.get_vector(Op::GetContinuousStates, x)
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        self.get_vector(Op::GetDerivatives, dx)
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        self.get_vector(Op::GetEventIndicators, z)
    }

    pub fn new_discrete_states(&mut self) -> Result<EventInfo> {
        self.simple(Op::NewDiscreteStates)?;
        let mut r = self.reply();
        let (needed, terminate, changed, timed, next) =
            (r.bool()?, r.bool()?, r.bool()?, r.bool()?, r.f64()?);
        Ok(EventInfo {
            new_discrete_states_needed: needed,
            terminate_simulation: terminate,
            values_of_continuous_states_changed: changed,
            next_event_time: timed.then_some(next),
        })
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        self.simple(Op::EnterEventMode)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        self.simple(Op::EnterContinuousTimeMode)
    }

    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool)> {
        self.simple(Op::CompletedIntegratorStep)?;
        let mut r = self.reply();
        Ok((r.bool()?, r.bool()?))
    }

    pub fn terminate(&mut self) -> Result<()> {
        self.simple(Op::Terminate)
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        // Closing the connection ends the host (it frees its instance first); one that does
        // not end soon is killed.
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
        let deadline = Instant::now() + Duration::from_secs(2);
        loop {
            match self.child.try_wait() {
                Ok(Some(_)) | Err(_) => return,
                Ok(None) if Instant::now() >= deadline => {
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    return;
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(1)),
            }
        }
    }
}
