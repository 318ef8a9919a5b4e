//! FMU state: what `fmi2GetFMUstate` copies and `fmi2SerializeFMUstate` writes.
//!
//! Serialised form (little endian):
//! `magic "FLXARMST" | u32 format version | u32 guid length | guid | f64 time |
//!  u32 n values | n x (u8 tag, payload) | u32 n internal | n x f64 | u64 FNV-1a of all before`.
//! The GUID ties the bytes to one FMU; the checksum rejects corruption.

use model_description::{ModelDescription, Value};

const MAGIC: &[u8; 8] = b"FLXARMST";
const VERSION: u32 = 1;

/// A copy of everything that makes up an instance's state.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub guid: String,
    pub time: f64,
    pub values: Vec<Value>,
    pub internal: Vec<f64>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Snapshot {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + 9 * self.values.len() + 8 * self.internal.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(self.guid.len() as u32).to_le_bytes());
        b.extend_from_slice(self.guid.as_bytes());
        b.extend_from_slice(&self.time.to_le_bytes());
        b.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for v in &self.values {
            match v {
                Value::Real(x) => {
                    b.push(0);
                    b.extend_from_slice(&x.to_le_bytes());
                }
                Value::Integer(i) => {
                    b.push(1);
                    b.extend_from_slice(&i.to_le_bytes());
                }
                Value::Boolean(x) => {
                    b.push(2);
                    b.push(u8::from(*x));
                }
                Value::String(s) => {
                    b.push(3);
                    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
                    b.extend_from_slice(s.as_bytes());
                }
            }
        }
        b.extend_from_slice(&(self.internal.len() as u32).to_le_bytes());
        for x in &self.internal {
            b.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Parses bytes written by [`Snapshot::to_bytes`] for the FMU `md` with GUID `guid`,
    /// rejecting foreign, truncated or corrupt data and values whose types do not match.
    pub fn from_bytes(bytes: &[u8], guid: &str, md: &ModelDescription) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err("not a serialised flexarm FMU state (bad magic)".into());
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let mut r = Reader {
            b: body,
            at: MAGIC.len(),
        };
        let version = r.u32()?;
        if version != VERSION {
            return Err(format!(
                "serialised state has format version {version}, this FMU reads {VERSION}"
            ));
        }
        let glen = r.u32()? as usize;
        let g = std::str::from_utf8(r.take(glen)?).map_err(|_| "GUID is not UTF-8".to_string())?;
        if g != guid {
            return Err(format!(
                "serialised state belongs to FMU {g}, not to this FMU {guid}"
            ));
        }
        if u64::from_le_bytes(tail.try_into().expect("8 bytes")) != fnv1a(body) {
            return Err("serialised state is corrupt (checksum mismatch)".into());
        }
        let time = r.f64()?;
        let n = r.u32()? as usize;
        if n != md.variables().len() {
            return Err(format!(
                "serialised state has {n} values, this FMU has {}",
                md.variables().len()
            ));
        }
        let mut values = Vec::with_capacity(n);
        for var in md.variables() {
            let v = match r.u8()? {
                0 => Value::Real(r.f64()?),
                1 => Value::Integer(i32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes"))),
                2 => Value::Boolean(r.u8()? != 0),
                3 => {
                    let len = r.u32()? as usize;
                    let s = std::str::from_utf8(r.take(len)?)
                        .map_err(|_| "string value is not UTF-8")?;
                    Value::String(s.to_string())
                }
                t => return Err(format!("unknown value tag {t}")),
            };
            if v.base_type() != var.base_type {
                return Err(format!("value of '{}' has the wrong type", var.name));
            }
            values.push(v);
        }
        let m = r.u32()? as usize;
        if m > r.remaining() / 8 {
            return Err("serialised state is truncated".into());
        }
        let internal = (0..m).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        if r.remaining() != 0 {
            return Err("serialised state has trailing bytes".into());
        }
        Ok(Snapshot {
            guid: g.to_string(),
            time,
            values,
            internal,
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.b.len() - self.at
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if n > self.remaining() {
            return Err("serialised state is truncated".into());
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::ScalarVariable;

    fn md() -> ModelDescription {
        let mut md = ModelDescription::new("T", "T", "test");
        md.add(ScalarVariable::real("x", "").state_output(1.0));
        md.add(ScalarVariable::integer("n", "").fixed(Value::Integer(3)));
        md.add(ScalarVariable::boolean("b", "").fixed(Value::Boolean(true)));
        md
    }

    fn snap() -> Snapshot {
        Snapshot {
            guid: "{g}".into(),
            time: 0.25,
            values: vec![Value::Real(-2.5), Value::Integer(7), Value::Boolean(true)],
            internal: vec![1.0, f64::MIN_POSITIVE],
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = snap();
        assert_eq!(
            Snapshot::from_bytes(&s.to_bytes(), "{g}", &md()).unwrap(),
            s
        );
    }

    #[test]
    fn rejects_foreign_truncated_and_corrupt_bytes() {
        let b = snap().to_bytes();
        assert!(Snapshot::from_bytes(&b, "{other}", &md())
            .unwrap_err()
            .contains("belongs"));
        for n in 0..b.len() {
            assert!(
                Snapshot::from_bytes(&b[..n], "{g}", &md()).is_err(),
                "prefix {n}"
            );
        }
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(
                Snapshot::from_bytes(&c, "{g}", &md()).is_err(),
                "flip at {i}"
            );
        }
        assert!(Snapshot::from_bytes(b"garbage garbage garbage", "{g}", &md()).is_err());
    }
}
