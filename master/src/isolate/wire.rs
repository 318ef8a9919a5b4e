//! The messages between the master and a host process: a frame is a little-endian `u32`
//! length and that many bytes; inside, numbers little-endian, slices and strings behind a
//! `u32` count. A call is an [`Op`] and its arguments; a reply is the messages the FMU logged
//! during the call, then [`Reply`] and what the call returns.

use crate::error::{Error, Result};
use model_description::FmiVersion;
use std::io::{Read, Write};

/// The largest frame either side accepts (a get of a million values fits many times over).
const MAX_FRAME: usize = 256 << 20;

macro_rules! ops {
    ($($op:ident = $n:literal: $f2:literal, $f3:literal;)*) => {
        /// One call of an instance, by the FMI functions it stands for in each version.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(u8)]
        pub enum Op { $($op = $n,)* }

        impl Op {
            pub fn from_u8(n: u8) -> Option<Op> {
                match n { $($n => Some(Op::$op),)* _ => None }
            }
            /// The FMI function this call makes, for messages.
            pub fn function(self, version: FmiVersion) -> &'static str {
                match (self, version) {
                    $((Op::$op, FmiVersion::Fmi2) => $f2, (Op::$op, FmiVersion::Fmi3) => $f3,)*
                }
            }
        }
    };
}

ops! {
    Instantiate = 1: "fmi2Instantiate", "fmi3Instantiate";
    Setup = 2: "fmi2SetupExperiment", "fmi3EnterInitializationMode";
    EnterInitialization = 3: "fmi2EnterInitializationMode", "fmi3EnterInitializationMode";
    ExitInitialization = 4: "fmi2ExitInitializationMode", "fmi3ExitInitializationMode";
    SetReal = 5: "fmi2SetReal", "fmi3SetFloat64";
    GetReal = 6: "fmi2GetReal", "fmi3GetFloat64";
    SetInteger = 7: "fmi2SetInteger", "fmi3SetInt32";
    GetInteger = 8: "fmi2GetInteger", "fmi3GetInt32";
    SetBoolean = 9: "fmi2SetBoolean", "fmi3SetBoolean";
    GetBoolean = 10: "fmi2GetBoolean", "fmi3GetBoolean";
    DoStep = 11: "fmi2DoStep", "fmi3DoStep";
    Derivative = 12: "fmi2GetDirectionalDerivative", "fmi3GetDirectionalDerivative";
    Reset = 13: "fmi2Reset", "fmi3Reset";
    SetTime = 14: "fmi2SetTime", "fmi3SetTime";
    SetContinuousStates = 15: "fmi2SetContinuousStates", "fmi3SetContinuousStates";
    GetContinuousStates = 16: "fmi2GetContinuousStates", "fmi3GetContinuousStates";
    GetDerivatives = 17: "fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives";
    NewDiscreteStates = 18: "fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates";
    EnterEventMode = 19: "fmi2EnterEventMode", "fmi3EnterEventMode";
    EnterContinuousTimeMode = 20: "fmi2EnterContinuousTimeMode", "fmi3EnterContinuousTimeMode";
    GetEventIndicators = 21: "fmi2GetEventIndicators", "fmi3GetEventIndicators";
    CompletedIntegratorStep = 22: "fmi2CompletedIntegratorStep", "fmi3CompletedIntegratorStep";
    Terminate = 23: "fmi2Terminate", "fmi3Terminate";
}

/// How a call ended, the byte after the reply's messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reply {
    /// What the call returns follows.
    Ok = 0,
    /// The FMU returned a status other than OK and Warning: function, status code, its log.
    Call = 1,
    /// Any other error: its message.
    Other = 2,
}

/// Messages being written: frames appended one after the other and sent together (reused:
/// writing allocates only when it outgrows every earlier batch). A frame's first bytes after
/// its length are its [`Op`] and whether its sender waits for the reply ([`Out::wait`]).
#[derive(Default)]
pub struct Out {
    buf: Vec<u8>,
    /// Where the frame being written starts (its length).
    frame: usize,
}

impl Out {
    /// Starts a new frame after those not sent yet (room for its length).
    pub fn start(&mut self) {
        self.frame = self.buf.len();
        self.buf.extend_from_slice(&[0; 4]);
    }
    /// The bytes written (for a buffer that is no frame: a reply's return values).
    pub fn bytes(&self) -> &[u8] {
        &self.buf
    }
    pub fn clear(&mut self) {
        self.buf.clear();
        self.frame = 0;
    }
    pub fn extend(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }
    /// Marks the frame begun with `op` as one whose reply is waited for (`true`) or read later.
    pub fn wait(&mut self, wait: bool) {
        if let Some(flag) = self.buf.get_mut(self.frame + 5) {
            *flag = u8::from(wait);
        }
    }
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn len(&mut self, n: usize) {
        // Frames are bounded far below u32::MAX; a longer slice fails at send.
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }
    pub fn str(&mut self, s: &str) {
        self.len(s.len());
        self.buf.extend_from_slice(s.as_bytes());
    }
    pub fn u32s(&mut self, v: &[u32]) {
        self.len(v.len());
        for x in v {
            self.u32(*x);
        }
    }
    pub fn i32s(&mut self, v: &[i32]) {
        self.len(v.len());
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.len(v.len());
        for x in v {
            self.f64(*x);
        }
    }
    /// Ends the frame begun: writes its length.
    pub fn end(&mut self) -> std::io::Result<()> {
        let n = self.buf.len() - self.frame - 4;
        if n > MAX_FRAME {
            return Err(std::io::Error::other(format!(
                "a message of {n} bytes is too long"
            )));
        }
        self.buf[self.frame..self.frame + 4].copy_from_slice(&(n as u32).to_le_bytes());
        Ok(())
    }
    /// Writes every frame ended so far to `w`, in one write, and forgets them.
    pub fn flush(&mut self, w: &mut impl Write) -> std::io::Result<()> {
        let r = w.write_all(&self.buf);
        self.clear();
        r
    }
}

/// Reads one frame from `r` into `buf`; `Ok(false)` at the end of the stream before a frame.
pub fn receive(r: &mut impl Read, buf: &mut Vec<u8>) -> std::io::Result<bool> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(false),
        Err(e) => return Err(e),
    }
    let n = u32::from_le_bytes(len) as usize;
    if n > MAX_FRAME {
        return Err(std::io::Error::other(format!(
            "a message of {n} bytes is too long"
        )));
    }
    buf.clear();
    buf.resize(n, 0);
    r.read_exact(buf)?;
    Ok(true)
}

/// A message being read; every read checks that the bytes are there.
pub struct In<'a> {
    buf: &'a [u8],
    pos: usize,
}

fn short() -> Error {
    "a malformed message between the master and an FMU host (a version mismatch?)".into()
}

impl<'a> In<'a> {
    pub fn new(buf: &'a [u8]) -> In<'a> {
        In { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.buf.len());
        let end = end.ok_or_else(short)?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    /// The bytes not read yet.
    pub fn rest(&self) -> usize {
        self.buf.len() - self.pos
    }
    pub fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }
    pub fn bool(&mut self) -> Result<bool> {
        Ok(self.u8()? != 0)
    }
    pub fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    pub fn f64(&mut self) -> Result<f64> {
        let b = self.take(8)?;
        Ok(f64::from_le_bytes(b.try_into().map_err(|_| short())?))
    }
    pub fn len(&mut self) -> Result<usize> {
        Ok(self.u32()? as usize)
    }
    pub fn str(&mut self) -> Result<&'a str> {
        let n = self.len()?;
        std::str::from_utf8(self.take(n)?).map_err(|_| short())
    }
    /// A slice of `u32`s into `out` (cleared first).
    pub fn u32s(&mut self, out: &mut Vec<u32>) -> Result<()> {
        let n = self.len()?;
        let b = self.take(n.checked_mul(4).ok_or_else(short)?)?;
        out.clear();
        out.extend(
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])),
        );
        Ok(())
    }
    pub fn i32s(&mut self, out: &mut Vec<i32>) -> Result<()> {
        let n = self.len()?;
        let b = self.take(n.checked_mul(4).ok_or_else(short)?)?;
        out.clear();
        out.extend(
            b.chunks_exact(4)
                .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]])),
        );
        Ok(())
    }
    pub fn f64s(&mut self, out: &mut Vec<f64>) -> Result<()> {
        let n = self.len()?;
        let b = self.take(n.checked_mul(8).ok_or_else(short)?)?;
        out.clear();
        out.extend(
            b.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]))),
        );
        Ok(())
    }
    /// Exactly `out.len()` values into `out` (what a get asked for).
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<()> {
        if self.len()? != out.len() {
            return Err(short());
        }
        for o in out {
            *o = self.f64()?;
        }
        Ok(())
    }
    pub fn i32s_into(&mut self, out: &mut [i32]) -> Result<()> {
        if self.len()? != out.len() {
            return Err(short());
        }
        for o in out {
            let b = self.take(4)?;
            *o = i32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_reads_back_as_written() {
        let mut out = Out::default();
        out.start();
        out.u8(Op::DoStep as u8);
        out.bool(true);
        out.f64(0.5);
        out.u32s(&[1, 2, 3]);
        out.i32s(&[-1]);
        out.f64s(&[f64::MIN_POSITIVE, -0.0]);
        out.str("joint[1]");
        out.bool(true);
        let mut wire = Vec::new();
        out.end().unwrap();
        out.flush(&mut wire).unwrap();
        let mut buf = Vec::new();
        assert!(receive(&mut wire.as_slice(), &mut buf).unwrap());
        let mut r = In::new(&buf);
        assert_eq!(Op::from_u8(r.u8().unwrap()), Some(Op::DoStep));
        assert!(r.bool().unwrap(), "waits for its reply");
        assert_eq!(r.f64().unwrap(), 0.5);
        let (mut u, mut i, mut f) = (Vec::new(), Vec::new(), Vec::new());
        r.u32s(&mut u).unwrap();
        r.i32s(&mut i).unwrap();
        r.f64s(&mut f).unwrap();
        assert_eq!((u, i), (vec![1, 2, 3], vec![-1]));
        assert_eq!(f[0], f64::MIN_POSITIVE);
        assert!(f[1] == 0.0 && f[1].is_sign_negative());
        assert_eq!(r.str().unwrap(), "joint[1]");
        assert!(r.bool().unwrap());
        assert!(
            r.u8().is_err(),
            "reading past the end is an error, not a panic"
        );
        // The end of the stream before a frame is not an error; inside one it is.
        assert!(!receive(&mut [].as_slice(), &mut buf).unwrap());
        assert!(receive(&mut &wire[..6], &mut buf).is_err());
    }

    #[test]
    fn a_count_beyond_the_bytes_is_refused() {
        let mut out = Out::default();
        out.start();
        out.u32(u32::MAX);
        let mut v = Vec::new();
        assert!(In::new(&out.bytes()[4..]).f64s(&mut v).is_err());
        assert!(In::new(&out.bytes()[4..]).str().is_err());
    }
}
