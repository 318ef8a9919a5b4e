//! Sequences of FMI calls with arguments from the fuzzer's bytes, against the FMI 2.0 and 3.0
//! functions that `export_fmu!` defined in this binary (the same code as the packaged FMU's):
//! Co-Simulation and Model Exchange, any order of calls (so the whole state machine), value
//! references in and out of range, NULL arrays, counts that do not match, non-finite values,
//! FMU states taken, restored, serialised, damaged and freed. No call may crash or hang, every
//! status must be one of the standard's, and every error returned for a live instance must
//! come with a message through the logger callback.
//!
//! Arguments are NULL or valid buffers of the length passed: a dangling pointer would test the
//! importer, not the FMU.

use fmi_sys::{fmi2 as f2, fmi3 as f3};
use std::ffi::{c_char, c_void, CString};
use std::path::PathBuf;
use std::sync::OnceLock;

extern "C" {
    static fuzz_logged: std::ffi::c_ulong;
    fn fuzz_fmi2_logger(
        env: f2::fmi2ComponentEnvironment,
        name: f2::fmi2String,
        status: f2::fmi2Status,
        category: f2::fmi2String,
        message: f2::fmi2String,
        ...
    );
}

// c_ulong is u64 here, u32 on other platforms.
#[allow(clippy::useless_conversion)]
fn logged() -> u64 {
    // SAFETY: a counter the logger bumps in this thread's calls only (one thread).
    u64::from(unsafe { std::ptr::read_volatile(&raw const fuzz_logged) })
}

static LOGGED3: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

unsafe extern "C" fn logger3(
    _env: *mut c_void,
    _status: f3::fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    for s in [category, message] {
        if !s.is_null() {
            // SAFETY: the FMU passes NUL-terminated strings (read to the end, as a logger does).
            let _ = unsafe { std::ffi::CStr::from_ptr(s) }.to_bytes().len();
        }
    }
    LOGGED3.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// One model of this binary, as its packaged archives describe it.
pub struct Model {
    guid2: CString,
    token3: CString,
    resource_uri: CString,
    resource_path: CString,
    max_vr: u32,
}

/// The models `names`, read from the packaged archives (`FLEXARM_FMUS`, default the
/// workspace's target/fmus): their GUIDs, instantiation tokens and unpacked resources.
pub fn models(names: &[&str]) -> &'static [Model] {
    static MODELS: OnceLock<Vec<Model>> = OnceLock::new();
    MODELS.get_or_init(|| {
        let dir = std::env::var_os("FLEXARM_FMUS")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmus"));
        // Kept for the process's lifetime: the instances read their resources from here.
        let unpacked = Box::leak(Box::new(tempfile::tempdir().expect("a temporary folder")));
        names
            .iter()
            .map(|name| {
                let info = |p: PathBuf| {
                    let file = std::fs::File::open(&p)
                        .unwrap_or_else(|e| panic!("{}: {e} (run `flexarm package`)", p.display()));
                    let mut zip = zip::ZipArchive::new(file).expect("an archive");
                    let mut xml = String::new();
                    std::io::Read::read_to_string(
                        &mut zip
                            .by_name("modelDescription.xml")
                            .expect("its model description"),
                        &mut xml,
                    )
                    .expect("read");
                    (
                        model_description::read::ModelInfo::parse(&xml).expect("it reads"),
                        zip,
                    )
                };
                let (md2, mut zip) = info(dir.join(format!("{name}.fmu")));
                let (md3, _) = info(dir.join("fmi3").join(format!("{name}.fmu")));
                let res = unpacked.path().join(name);
                zip.extract(&res).expect("unpacked");
                let res = res.join("resources");
                let path = format!("{}/", res.display());
                Model {
                    guid2: CString::new(md2.guid.clone()).expect("no NUL"),
                    token3: CString::new(md3.guid.clone()).expect("no NUL"),
                    resource_uri: CString::new(format!("file://{}", res.display()))
                        .expect("no NUL"),
                    resource_path: CString::new(path).expect("no NUL"),
                    max_vr: md2
                        .variables
                        .iter()
                        .map(|v| v.value_reference)
                        .max()
                        .unwrap_or(0),
                }
            })
            .collect()
    })
}

/// The fuzzer's bytes, read as arguments; zeros once they run out.
struct Bytes<'a> {
    data: &'a [u8],
    at: usize,
}

const REALS: [f64; 16] = [
    0.0,
    1.0,
    -1.0,
    0.5,
    1e-3,
    1e-6,
    0.1,
    10.0,
    1e300,
    -1e300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
    -0.0,
    3.0,
];

impl Bytes<'_> {
    fn more(&self) -> bool {
        self.at < self.data.len()
    }
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    fn flag(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    /// A real: mostly interesting values, sometimes any bits.
    fn real(&mut self) -> f64 {
        let b = self.u8();
        if b < 240 {
            REALS[usize::from(b) % REALS.len()]
        } else {
            let mut bits = [0u8; 8];
            for x in &mut bits {
                *x = self.u8();
            }
            f64::from_le_bytes(bits)
        }
    }
    /// A time step: small and positive mostly (a step of 1e300 s would take for ever by
    /// design), sometimes zero, negative or not finite.
    fn step(&mut self) -> f64 {
        const STEPS: [f64; 12] = [
            1e-3,
            1e-4,
            1e-2,
            1e-5,
            0.0,
            -1e-3,
            f64::NAN,
            f64::INFINITY,
            1e-12,
            2e-3,
            5e-4,
            1e-3,
        ];
        STEPS[usize::from(self.u8()) % STEPS.len()]
    }
    /// A count of at most `max`.
    fn count(&mut self, max: usize) -> usize {
        usize::from(self.u8()) % (max + 1)
    }
    /// `n` value references, mostly of the model's, some beyond.
    fn vrs(&mut self, n: usize, max_vr: u32) -> Vec<u32> {
        (0..n)
            .map(|_| {
                let b = self.u8();
                if b == 255 {
                    u32::MAX
                } else {
                    (u32::from(b) << 8 | u32::from(self.u8())) % (max_vr + 4)
                }
            })
            .collect()
    }
}

/// A buffer of `n` values, or NULL when the fuzzer says so.
fn ptr<T>(v: &mut [T], null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

fn check2(name: &str, status: f2::fmi2Status, before: u64, live: bool) {
    assert!(status <= 4, "{name} returned {status}, no FMI 2.0 status");
    if live && status >= f2::fmi2Status_fmi2Error {
        assert!(
            logged() > before,
            "{name} returned {status} without a message"
        );
    }
}

fn check3(name: &str, status: f3::fmi3Status, before: u64, live: bool) {
    assert!(status <= 4, "{name} returned {status}, no FMI 3.0 status");
    let now = LOGGED3.load(std::sync::atomic::Ordering::Relaxed);
    if live && status >= f3::fmi3Status_fmi3Error {
        assert!(now > before, "{name} returned {status} without a message");
    }
}

/// Runs the calls `data` describes against one of `models`.
pub fn drive(data: &[u8], models: &[Model]) {
    let mut b = Bytes { data, at: 0 };
    let model = &models[usize::from(b.u8()) % models.len()];
    let how = b.u8();
    if how & 1 == 0 {
        fmi2(&mut b, model, how >> 1);
    } else {
        fmi3(&mut b, model, how >> 1);
    }
}

macro_rules! call2 {
    ($live:expr, $f:ident($($a:expr),*)) => {{
        let before = logged();
        // SAFETY: every pointer passed is NULL or a live buffer of the length passed with it.
        let s = unsafe { crate::__fmi2_exports::$f($($a),*) };
        check2(stringify!($f), s, before, $live);
        s
    }};
}

fn fmi2(b: &mut Bytes, model: &Model, how: u8) {
    use crate::__fmi2_exports::*;
    let me = how & 1 == 1;
    let callbacks = f2::fmi2CallbackFunctions {
        logger: Some(fuzz_fmi2_logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = c"fuzzed";
    let wrong = c"{not-the-guid}";
    let guid = if how & 2 == 0 {
        model.guid2.as_ptr()
    } else {
        wrong.as_ptr()
    };
    let res = if how & 4 == 0 {
        model.resource_uri.as_ptr()
    } else {
        std::ptr::null()
    };
    let ty = if me {
        f2::fmi2Type_fmi2ModelExchange
    } else {
        f2::fmi2Type_fmi2CoSimulation
    };
    // SAFETY: valid strings (or NULL) and callbacks that outlive the instance.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            ty,
            guid,
            res,
            &callbacks,
            0,
            i32::from(how & 8 != 0),
        )
    };
    if c.is_null() {
        return;
    }
    let max_vr = model.max_vr;
    let mut states: Vec<f2::fmi2FMUstate> = Vec::new();
    let mut steps = 0;
    while b.more() {
        let op = b.u8() % 36;
        let null = b.u8() == 0;
        match op {
            0 => {
                let (td, tol, t0, sd, t1) = (b.flag(), b.real(), b.real(), b.flag(), b.real());
                call2!(
                    true,
                    fmi2SetupExperiment(c, i32::from(td), tol, t0, i32::from(sd), t1)
                );
            }
            1 => {
                call2!(true, fmi2EnterInitializationMode(c));
            }
            2 => {
                call2!(true, fmi2ExitInitializationMode(c));
            }
            3 => {
                call2!(true, fmi2Terminate(c));
            }
            4 => {
                call2!(true, fmi2Reset(c));
            }
            5 | 6 => {
                let n = b.count(6);
                let mut vrs = b.vrs(n, max_vr);
                let mut v: Vec<f64> = (0..n).map(|_| b.real()).collect();
                let (vp, xp) = (ptr(&mut vrs, null && n > 0), ptr(&mut v, b.u8() == 0));
                if op == 5 {
                    call2!(true, fmi2GetReal(c, vp, n, xp));
                } else {
                    call2!(true, fmi2SetReal(c, vp, n, xp));
                }
            }
            7..=10 => {
                let n = b.count(6);
                let mut vrs = b.vrs(n, max_vr);
                let mut v: Vec<i32> = (0..n).map(|_| i32::from(b.u8() as i8)).collect();
                let (vp, xp) = (ptr(&mut vrs, null && n > 0), ptr(&mut v, b.u8() == 0));
                match op {
                    7 => call2!(true, fmi2GetInteger(c, vp, n, xp)),
                    8 => call2!(true, fmi2SetInteger(c, vp, n, xp)),
                    9 => call2!(true, fmi2GetBoolean(c, vp, n, xp)),
                    _ => call2!(true, fmi2SetBoolean(c, vp, n, xp)),
                };
            }
            11 | 12 => {
                let n = b.count(3);
                let mut vrs = b.vrs(n, max_vr);
                let text = c"fuzz";
                let mut v: Vec<f2::fmi2String> = (0..n)
                    .map(|_| {
                        if b.flag() {
                            text.as_ptr()
                        } else {
                            std::ptr::null()
                        }
                    })
                    .collect();
                let vp = ptr(&mut vrs, null && n > 0);
                if op == 11 {
                    call2!(true, fmi2GetString(c, vp, n, v.as_mut_ptr()));
                } else {
                    call2!(true, fmi2SetString(c, vp, n, v.as_ptr()));
                }
            }
            13..=15 => {
                // Steps dominate: the state machine's interesting places are after some.
                let t = if b.flag() {
                    f64::from(steps) * 1e-3
                } else {
                    b.real()
                };
                let h = b.step();
                if call2!(true, fmi2DoStep(c, t, h, i32::from(b.flag()))) == 0 {
                    steps += 1;
                }
            }
            16 => {
                call2!(true, fmi2CancelStep(c));
            }
            17 => {
                let kind = u32::from(b.u8() % 6);
                let mut status = 0;
                let mut real = 0.0;
                let mut int = 0;
                let mut s: f2::fmi2String = std::ptr::null();
                match b.u8() % 5 {
                    0 => call2!(
                        true,
                        fmi2GetStatus(c, kind, ptr(std::slice::from_mut(&mut status), null))
                    ),
                    1 => call2!(
                        true,
                        fmi2GetRealStatus(c, kind, ptr(std::slice::from_mut(&mut real), null))
                    ),
                    2 => call2!(
                        true,
                        fmi2GetIntegerStatus(c, kind, ptr(std::slice::from_mut(&mut int), null))
                    ),
                    3 => call2!(
                        true,
                        fmi2GetBooleanStatus(c, kind, ptr(std::slice::from_mut(&mut int), null))
                    ),
                    _ => call2!(
                        true,
                        fmi2GetStringStatus(c, kind, ptr(std::slice::from_mut(&mut s), null))
                    ),
                };
            }
            18 => {
                let mut s: f2::fmi2FMUstate = std::ptr::null_mut();
                // Reusing a state overwrites it in place (the standard's rule).
                let reuse = !states.is_empty() && b.flag();
                if reuse {
                    s = states[usize::from(b.u8()) % states.len()];
                }
                if call2!(true, fmi2GetFMUstate(c, &mut s)) == 0 && !reuse && !s.is_null() {
                    states.push(s);
                }
            }
            19 => {
                let s = if states.is_empty() || null {
                    std::ptr::null_mut()
                } else {
                    states[usize::from(b.u8()) % states.len()]
                };
                call2!(true, fmi2SetFMUstate(c, s));
            }
            20 if !states.is_empty() => {
                let k = usize::from(b.u8()) % states.len();
                let mut s = states.swap_remove(k);
                call2!(true, fmi2FreeFMUstate(c, &mut s));
            }
            21 if !states.is_empty() => {
                let s = states[usize::from(b.u8()) % states.len()];
                let mut size = 0;
                if call2!(true, fmi2SerializedFMUstateSize(c, s, &mut size)) != 0 {
                    continue;
                }
                let size = size.min(1 << 20);
                let mut bytes = vec![0 as c_char; size];
                if call2!(true, fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size)) != 0 {
                    continue;
                }
                // Damage it, or cut it, or not.
                match b.u8() % 3 {
                    0 if size > 0 => {
                        let at = (usize::from(b.u8()) << 8 | usize::from(b.u8())) % size;
                        bytes[at] = b.u8() as c_char;
                    }
                    1 => bytes.truncate(b.count(size)),
                    _ => {}
                }
                let mut back: f2::fmi2FMUstate = std::ptr::null_mut();
                if call2!(
                    true,
                    fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut back)
                ) == 0
                    && !back.is_null()
                {
                    states.push(back);
                }
            }
            22 => {
                let (nu, nk) = (b.count(4), b.count(4));
                let mut u = b.vrs(nu, max_vr);
                let mut k = b.vrs(nk, max_vr);
                let mut seed: Vec<f64> = (0..nk).map(|_| b.real()).collect();
                let mut out = vec![0.0; nu];
                call2!(
                    true,
                    fmi2GetDirectionalDerivative(
                        c,
                        ptr(&mut u, null && nu > 0),
                        nu,
                        ptr(&mut k, b.u8() == 0 && nk > 0),
                        nk,
                        seed.as_mut_ptr(),
                        ptr(&mut out, b.u8() == 0 && nu > 0)
                    )
                );
            }
            23 => {
                let n = b.count(3);
                let cats = [
                    c"logAll".as_ptr(),
                    c"logStatusError".as_ptr(),
                    c"nonsense".as_ptr(),
                    std::ptr::null(),
                ];
                let picked: Vec<f2::fmi2String> = (0..n)
                    .map(|_| cats[usize::from(b.u8()) % cats.len()])
                    .collect();
                call2!(
                    true,
                    fmi2SetDebugLogging(
                        c,
                        i32::from(b.flag()),
                        n,
                        if null {
                            std::ptr::null()
                        } else {
                            picked.as_ptr()
                        }
                    )
                );
            }
            24 => {
                call2!(
                    true,
                    fmi2SetTime(
                        c,
                        if b.flag() {
                            f64::from(steps) * 1e-3
                        } else {
                            b.real()
                        }
                    )
                );
            }
            25..=29 => {
                let n = b.count(24);
                let mut x: Vec<f64> = (0..n).map(|_| b.real()).collect();
                let xp = ptr(&mut x, null && n > 0);
                match op {
                    25 => call2!(true, fmi2SetContinuousStates(c, xp, n)),
                    26 => call2!(true, fmi2GetDerivatives(c, xp, n)),
                    27 => call2!(true, fmi2GetEventIndicators(c, xp, n)),
                    28 => call2!(true, fmi2GetContinuousStates(c, xp, n)),
                    _ => call2!(true, fmi2GetNominalsOfContinuousStates(c, xp, n)),
                };
            }
            30 => {
                call2!(true, fmi2EnterEventMode(c));
            }
            31 => {
                let mut info = f2::fmi2EventInfo {
                    newDiscreteStatesNeeded: 0,
                    terminateSimulation: 0,
                    nominalsOfContinuousStatesChanged: 0,
                    valuesOfContinuousStatesChanged: 0,
                    nextEventTimeDefined: 0,
                    nextEventTime: 0.0,
                };
                call2!(
                    true,
                    fmi2NewDiscreteStates(c, ptr(std::slice::from_mut(&mut info), null))
                );
            }
            32 => {
                call2!(true, fmi2EnterContinuousTimeMode(c));
            }
            33 => {
                let (mut e, mut t) = (0, 0);
                call2!(
                    true,
                    fmi2CompletedIntegratorStep(
                        c,
                        i32::from(b.flag()),
                        ptr(std::slice::from_mut(&mut e), null),
                        ptr(std::slice::from_mut(&mut t), b.u8() == 0)
                    )
                );
            }
            34 => {
                // A NULL instance is refused, with nowhere to log.
                call2!(false, fmi2DoStep(std::ptr::null_mut(), 0.0, 1e-3, 1));
            }
            _ => {
                let n = b.count(3);
                let mut vrs = b.vrs(n, max_vr);
                let mut order: Vec<i32> = (0..n).map(|_| i32::from(b.u8() % 3)).collect();
                let mut v = vec![0.0; n];
                if b.flag() {
                    call2!(
                        true,
                        fmi2GetRealOutputDerivatives(
                            c,
                            vrs.as_mut_ptr(),
                            n,
                            order.as_mut_ptr(),
                            v.as_mut_ptr()
                        )
                    );
                } else {
                    call2!(
                        true,
                        fmi2SetRealInputDerivatives(
                            c,
                            vrs.as_mut_ptr(),
                            n,
                            order.as_mut_ptr(),
                            v.as_mut_ptr()
                        )
                    );
                }
            }
        }
    }
    for mut s in states {
        call2!(true, fmi2FreeFMUstate(c, &mut s));
    }
    // SAFETY: the live instance, freed once.
    unsafe { fmi2FreeInstance(c) };
}

macro_rules! call3 {
    ($live:expr, $f:ident($($a:expr),*)) => {{
        let before = LOGGED3.load(std::sync::atomic::Ordering::Relaxed);
        // SAFETY: every pointer passed is NULL or a live buffer of the length passed with it.
        let s = unsafe { crate::__fmi3_exports::$f($($a),*) };
        check3(stringify!($f), s, before, $live);
        s
    }};
}

fn fmi3(b: &mut Bytes, model: &Model, how: u8) {
    use crate::__fmi3_exports::*;
    let me = how & 1 == 1;
    let name = c"fuzzed";
    let wrong = c"{not-the-token}";
    let token = if how & 2 == 0 {
        model.token3.as_ptr()
    } else {
        wrong.as_ptr()
    };
    let res = if how & 4 == 0 {
        model.resource_path.as_ptr()
    } else {
        std::ptr::null()
    };
    let logging = how & 8 != 0;
    // SAFETY: valid strings (or NULL) and a logger that lives as long as the program.
    let c = unsafe {
        if me {
            fmi3InstantiateModelExchange(
                name.as_ptr(),
                token,
                res,
                false,
                logging,
                std::ptr::null_mut(),
                Some(logger3),
            )
        } else {
            let (event_mode, early) = (how & 16 != 0, how & 32 != 0);
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token,
                res,
                false,
                logging,
                event_mode,
                early,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(logger3),
                None,
            )
        }
    };
    if c.is_null() {
        return;
    }
    let max_vr = model.max_vr;
    let mut states: Vec<f3::fmi3FMUState> = Vec::new();
    let mut steps = 0;
    while b.more() {
        let op = b.u8() % 30;
        let null = b.u8() == 0;
        match op {
            0 => {
                let (td, tol, t0, sd, t1) = (b.flag(), b.real(), b.real(), b.flag(), b.real());
                call3!(true, fmi3EnterInitializationMode(c, td, tol, t0, sd, t1));
            }
            1 => {
                call3!(true, fmi3ExitInitializationMode(c));
            }
            2 => {
                call3!(true, fmi3Terminate(c));
            }
            3 => {
                call3!(true, fmi3Reset(c));
            }
            4 | 5 => {
                let n = b.count(6);
                let mut vrs = b.vrs(n, max_vr);
                let nv = if b.u8() == 0 { b.count(8) } else { n };
                let mut v: Vec<f64> = (0..nv).map(|_| b.real()).collect();
                let (vp, xp) = (ptr(&mut vrs, null && n > 0), ptr(&mut v, b.u8() == 0));
                if op == 4 {
                    call3!(true, fmi3GetFloat64(c, vp, n, xp, nv));
                } else {
                    call3!(true, fmi3SetFloat64(c, vp, n, xp, nv));
                }
            }
            6 | 7 => {
                let n = b.count(6);
                let mut vrs = b.vrs(n, max_vr);
                let mut v: Vec<i32> = (0..n).map(|_| i32::from(b.u8() as i8)).collect();
                let (vp, xp) = (ptr(&mut vrs, null && n > 0), ptr(&mut v, b.u8() == 0));
                if op == 6 {
                    call3!(true, fmi3GetInt32(c, vp, n, xp, n));
                } else {
                    call3!(true, fmi3SetInt32(c, vp, n, xp, n));
                }
            }
            8 | 9 => {
                let n = b.count(6);
                let mut vrs = b.vrs(n, max_vr);
                let mut v: Vec<bool> = (0..n).map(|_| b.flag()).collect();
                let (vp, xp) = (ptr(&mut vrs, null && n > 0), ptr(&mut v, b.u8() == 0));
                if op == 8 {
                    call3!(true, fmi3GetBoolean(c, vp, n, xp, n));
                } else {
                    call3!(true, fmi3SetBoolean(c, vp, n, xp, n));
                }
            }
            10..=12 => {
                let t = if b.flag() {
                    f64::from(steps) * 1e-3
                } else {
                    b.real()
                };
                let h = b.step();
                let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
                let s = call3!(
                    true,
                    fmi3DoStep(
                        c,
                        t,
                        h,
                        b.flag(),
                        ptr(std::slice::from_mut(&mut e), null),
                        &mut term,
                        &mut early,
                        ptr(std::slice::from_mut(&mut last), b.u8() == 0)
                    )
                );
                if s == 0 {
                    steps += 1;
                }
            }
            13 => {
                call3!(true, fmi3EnterStepMode(c));
            }
            14 => {
                call3!(true, fmi3EnterEventMode(c));
            }
            15 => {
                let mut f = [false; 5];
                let mut next = 0.0;
                let [a, bb, cc, d, e] = &mut f;
                call3!(
                    true,
                    fmi3UpdateDiscreteStates(
                        c,
                        ptr(std::slice::from_mut(a), null),
                        bb,
                        cc,
                        d,
                        e,
                        &mut next
                    )
                );
            }
            16 => {
                call3!(true, fmi3EnterContinuousTimeMode(c));
            }
            17 => {
                let (mut e, mut t) = (false, false);
                call3!(
                    true,
                    fmi3CompletedIntegratorStep(
                        c,
                        b.flag(),
                        ptr(std::slice::from_mut(&mut e), null),
                        &mut t
                    )
                );
            }
            18 => {
                call3!(
                    true,
                    fmi3SetTime(
                        c,
                        if b.flag() {
                            f64::from(steps) * 1e-3
                        } else {
                            b.real()
                        }
                    )
                );
            }
            19..=23 => {
                let n = b.count(24);
                let mut x: Vec<f64> = (0..n).map(|_| b.real()).collect();
                let xp = ptr(&mut x, null && n > 0);
                match op {
                    19 => call3!(true, fmi3SetContinuousStates(c, xp, n)),
                    20 => call3!(true, fmi3GetContinuousStateDerivatives(c, xp, n)),
                    21 => call3!(true, fmi3GetEventIndicators(c, xp, n)),
                    22 => call3!(true, fmi3GetContinuousStates(c, xp, n)),
                    _ => call3!(true, fmi3GetNominalsOfContinuousStates(c, xp, n)),
                };
            }
            24 => {
                let mut n = 0usize;
                if b.flag() {
                    call3!(
                        true,
                        fmi3GetNumberOfContinuousStates(c, ptr(std::slice::from_mut(&mut n), null))
                    );
                } else {
                    call3!(
                        true,
                        fmi3GetNumberOfEventIndicators(c, ptr(std::slice::from_mut(&mut n), null))
                    );
                }
            }
            25 => {
                let mut s: f3::fmi3FMUState = std::ptr::null_mut();
                let reuse = !states.is_empty() && b.flag();
                if reuse {
                    s = states[usize::from(b.u8()) % states.len()];
                }
                if call3!(true, fmi3GetFMUState(c, &mut s)) == 0 && !reuse && !s.is_null() {
                    states.push(s);
                }
            }
            26 => {
                let s = if states.is_empty() || null {
                    std::ptr::null_mut()
                } else {
                    states[usize::from(b.u8()) % states.len()]
                };
                call3!(true, fmi3SetFMUState(c, s));
            }
            27 if !states.is_empty() => {
                let k = usize::from(b.u8()) % states.len();
                let mut s = states.swap_remove(k);
                call3!(true, fmi3FreeFMUState(c, &mut s));
            }
            28 if !states.is_empty() => {
                let s = states[usize::from(b.u8()) % states.len()];
                let mut size = 0;
                if call3!(true, fmi3SerializedFMUStateSize(c, s, &mut size)) != 0 {
                    continue;
                }
                let size = size.min(1 << 20);
                let mut bytes = vec![0u8; size];
                if call3!(true, fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size)) != 0 {
                    continue;
                }
                match b.u8() % 3 {
                    0 if size > 0 => {
                        let at = (usize::from(b.u8()) << 8 | usize::from(b.u8())) % size;
                        bytes[at] = b.u8();
                    }
                    1 => bytes.truncate(b.count(size)),
                    _ => {}
                }
                let mut back: f3::fmi3FMUState = std::ptr::null_mut();
                if call3!(
                    true,
                    fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut back)
                ) == 0
                    && !back.is_null()
                {
                    states.push(back);
                }
            }
            _ => {
                let (nu, nk) = (b.count(4), b.count(4));
                let mut u = b.vrs(nu, max_vr);
                let mut k = b.vrs(nk, max_vr);
                let seed: Vec<f64> = (0..nk).map(|_| b.real()).collect();
                let mut out = vec![0.0; nu];
                if b.flag() {
                    call3!(
                        true,
                        fmi3GetDirectionalDerivative(
                            c,
                            ptr(&mut u, null && nu > 0),
                            nu,
                            ptr(&mut k, b.u8() == 0 && nk > 0),
                            nk,
                            seed.as_ptr(),
                            nk,
                            out.as_mut_ptr(),
                            nu
                        )
                    );
                } else {
                    // The adjoint: seeds over the unknowns, results over the knowns.
                    let seed: Vec<f64> = (0..nu).map(|_| b.real()).collect();
                    let mut out = vec![0.0; nk];
                    call3!(
                        true,
                        fmi3GetAdjointDerivative(
                            c,
                            ptr(&mut u, null && nu > 0),
                            nu,
                            ptr(&mut k, b.u8() == 0 && nk > 0),
                            nk,
                            seed.as_ptr(),
                            nu,
                            out.as_mut_ptr(),
                            nk
                        )
                    );
                }
            }
        }
    }
    for mut s in states {
        call3!(true, fmi3FreeFMUState(c, &mut s));
    }
    // SAFETY: the live instance, freed once.
    unsafe { fmi3FreeInstance(c) };
}
