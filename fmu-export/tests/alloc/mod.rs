//! No heap allocation in an FMI call after instantiation (fmu-export's guarantee,
//! docs/performance.md): a counting global allocator, and a driver that makes the calls of a
//! step through the C functions `export_fmu!` defined in the test binary: every input set,
//! a step, every output read (Co-Simulation); time, states, derivatives, event indicators,
//! the step and event functions and directional derivatives (Model Exchange); FMI 2.0 and 3.0.
//! A few calls first let buffers reach their size; then any allocation fails the test, with
//! the backtrace of the first one.

use fmi_sys::{fmi2 as f2, fmi3 as f3};
use fmu_export::{BaseType, FmuModel};
use model_description::Causality;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_void, CString};
use std::sync::Mutex;

pub struct Counting;

thread_local! {
    /// Counting in this thread (the test's calls; not the harness's other threads).
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// Where the first allocation of an armed stretch came from.
static FIRST: Mutex<Option<String>> = Mutex::new(None);

fn note() {
    if ARMED.with(Cell::get) {
        ARMED.with(|a| a.set(false)); // what follows allocates
        COUNT.with(|c| c.set(c.get() + 1));
        let mut first = FIRST.lock().unwrap_or_else(|p| p.into_inner());
        if first.is_none() {
            *first = Some(std::backtrace::Backtrace::force_capture().to_string());
        }
        drop(first);
        ARMED.with(|a| a.set(true));
    }
}

// SAFETY: forwards to the system allocator; counting touches only const thread-locals.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's contract, forwarded.
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(p, l) }
    }
}

/// The allocations `f` makes in this thread, and where the first came from.
pub fn allocations(f: impl FnOnce()) -> (usize, Option<String>) {
    *FIRST.lock().unwrap() = None;
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    (COUNT.with(Cell::get), FIRST.lock().unwrap().take())
}

unsafe extern "C" fn log2(
    _: f2::fmi2ComponentEnvironment,
    _: f2::fmi2String,
    _: f2::fmi2Status,
    _: f2::fmi2String,
    _: f2::fmi2String,
) {
}

/// FMI 2.0's logger is variadic, which stable Rust cannot define: this one takes the fixed
/// arguments only (and reads none of them).
pub fn fmi2_logger() -> f2::fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(
        f2::fmi2ComponentEnvironment,
        f2::fmi2String,
        f2::fmi2Status,
        f2::fmi2String,
        f2::fmi2String,
    );
    type Variadic = unsafe extern "C" fn(
        f2::fmi2ComponentEnvironment,
        f2::fmi2String,
        f2::fmi2Status,
        f2::fmi2String,
        f2::fmi2String,
        ...
    );
    // SAFETY: on the System V x86-64 and AArch64 ABIs these tests run on, a variadic call
    // passes its fixed arguments as a plain call does, and the callee ignores the rest.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(log2 as Fixed) })
}

pub unsafe extern "C" fn log3(
    _: *mut c_void,
    _: f3::fmi3Status,
    _: *const c_char,
    _: *const c_char,
) {
}

/// An FMU to drive: its resources folder, as the packager gives it, and its variables.
pub struct Subject {
    pub name: String,
    pub _dir: tempfile::TempDir,
    pub res_uri: CString,
    pub res_path: CString,
    pub guid: CString,
    pub reals_in: Vec<u32>,
    pub ints_in: Vec<u32>,
    pub bools_in: Vec<u32>,
    pub reals_out: Vec<u32>,
    pub ints_out: Vec<u32>,
    pub bools_out: Vec<u32>,
    pub states: Vec<u32>,
    pub derivatives: Vec<u32>,
    pub indicators: usize,
}

impl Subject {
    /// The FMU of model `M` with `resources` (file name, path from the repository root).
    pub fn new<M: FmuModel>(resources: &[(String, String)]) -> Subject {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let dir = tempfile::tempdir().unwrap();
        let res = dir.path().join("resources");
        std::fs::create_dir(&res).unwrap();
        for (name, from) in resources {
            std::fs::copy(root.join(from), res.join(name)).unwrap();
        }
        let md = M::describe(Some(&res)).expect("the model describes itself");
        let of = |c: Causality, t: BaseType| -> Vec<u32> {
            md.variables()
                .iter()
                .filter(|v| v.causality == c && v.base_type == t)
                .map(|v| v.value_reference)
                .collect()
        };
        let (states, derivatives) = md.states().into_iter().unzip();
        Subject {
            name: md.model_identifier.clone(),
            res_uri: CString::new(format!("file://{}", res.display())).unwrap(),
            res_path: CString::new(format!("{}/", res.display())).unwrap(),
            guid: CString::new(md.guid()).unwrap(),
            reals_in: of(Causality::Input, BaseType::Real),
            ints_in: of(Causality::Input, BaseType::Integer),
            bools_in: of(Causality::Input, BaseType::Boolean),
            reals_out: of(Causality::Output, BaseType::Real),
            ints_out: of(Causality::Output, BaseType::Integer),
            bools_out: of(Causality::Output, BaseType::Boolean),
            states,
            derivatives,
            indicators: md.event_indicators().len(),
            _dir: dir,
        }
    }
}

/// Scratch of the driver, made before counting.
pub struct Buffers {
    pub reals: Vec<f64>,
    pub ints: Vec<i32>,
    pub bools2: Vec<i32>,
    pub bools3: Vec<bool>,
    pub x: Vec<f64>,
    pub dx: Vec<f64>,
    pub z: Vec<f64>,
    pub seed: Vec<f64>,
    pub sens: Vec<f64>,
    /// The outputs' sensitivity to the first Real input.
    pub out_sens: Vec<f64>,
}

impl Buffers {
    pub fn new(s: &Subject) -> Buffers {
        let n = [
            &s.reals_in,
            &s.reals_out,
            &s.ints_in,
            &s.ints_out,
            &s.bools_in,
            &s.bools_out,
        ]
        .iter()
        .map(|v| v.len())
        .max()
        .unwrap_or(0);
        Buffers {
            reals: vec![0.0; n],
            ints: vec![0; n],
            bools2: vec![0; n],
            bools3: vec![false; n],
            x: vec![0.0; s.states.len()],
            dx: vec![0.0; s.states.len()],
            z: vec![0.0; s.indicators],
            seed: vec![1.0; s.states.len().max(1)],
            sens: vec![0.0; s.derivatives.len()],
            out_sens: vec![0.0; s.reals_out.len()],
        }
    }
}

pub fn ok(what: &str, status: u32) {
    assert!(status <= 1, "{what} returned {status}");
}

/// `(calls, allocations, first allocation's backtrace)` after warming up, for each of FMI
/// 2.0 CS, FMI 2.0 ME, FMI 3.0 CS, FMI 3.0 ME: the caller asserts.
macro_rules! no_allocation_tests {
    () => {
        use alloc::Subject;
        use fmi_sys::fmi2 as f2;
        use std::ptr::{null, null_mut};

        /// Asserts that the calls `run(k)` make allocate nothing once warmed up.
        fn assert_none(s: &Subject, what: &str, mut run: impl FnMut(usize)) {
            for k in 0..5 {
                run(k);
            }
            let (n, first) = alloc::allocations(|| {
                for k in 5..25 {
                    run(k);
                }
            });
            assert_eq!(
                n,
                0,
                "{} {what}: {n} allocations in 20 steps; the first:\n{}",
                s.name,
                first.unwrap_or_default()
            );
        }

        pub fn fmi2_cs(s: &Subject) {
            use crate::__fmi2_exports::*;
            let cb = f2::fmi2CallbackFunctions {
                logger: alloc::fmi2_logger(),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: null_mut(),
            };
            let mut b = alloc::Buffers::new(s);
            // SAFETY (all calls): a live instance and buffers of the lengths passed.
            unsafe {
                let c = fmi2Instantiate(
                    c"cs".as_ptr(),
                    f2::fmi2Type_fmi2CoSimulation,
                    s.guid.as_ptr(),
                    s.res_uri.as_ptr(),
                    &cb,
                    0,
                    0,
                );
                assert!(!c.is_null(), "{}: fmi2Instantiate", s.name);
                alloc::ok("setup", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
                alloc::ok("enter", fmi2EnterInitializationMode(c));
                alloc::ok("exit", fmi2ExitInitializationMode(c));
                assert_none(s, "FMI 2.0 Co-Simulation step", |k| {
                    let t = k as f64 * 1e-3;
                    for (i, x) in b.reals.iter_mut().enumerate() {
                        *x = 0.01 * (k + i) as f64;
                    }
                    alloc::ok(
                        "fmi2SetReal",
                        fmi2SetReal(c, s.reals_in.as_ptr(), s.reals_in.len(), b.reals.as_ptr()),
                    );
                    alloc::ok(
                        "fmi2SetInteger",
                        fmi2SetInteger(c, s.ints_in.as_ptr(), s.ints_in.len(), b.ints.as_ptr()),
                    );
                    alloc::ok(
                        "fmi2SetBoolean",
                        fmi2SetBoolean(c, s.bools_in.as_ptr(), s.bools_in.len(), b.bools2.as_ptr()),
                    );
                    alloc::ok("fmi2DoStep", fmi2DoStep(c, t, 1e-3, 1));
                    alloc::ok(
                        "fmi2GetReal",
                        fmi2GetReal(
                            c,
                            s.reals_out.as_ptr(),
                            s.reals_out.len(),
                            b.reals.as_mut_ptr(),
                        ),
                    );
                    alloc::ok(
                        "fmi2GetInteger",
                        fmi2GetInteger(
                            c,
                            s.ints_out.as_ptr(),
                            s.ints_out.len(),
                            b.ints.as_mut_ptr(),
                        ),
                    );
                    alloc::ok(
                        "fmi2GetBoolean",
                        fmi2GetBoolean(
                            c,
                            s.bools_out.as_ptr(),
                            s.bools_out.len(),
                            b.bools2.as_mut_ptr(),
                        ),
                    );
                });
                fmi2FreeInstance(c);
            }
        }

        pub fn fmi2_me(s: &Subject) {
            use crate::__fmi2_exports::*;
            let cb = f2::fmi2CallbackFunctions {
                logger: alloc::fmi2_logger(),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: null_mut(),
            };
            let mut b = alloc::Buffers::new(s);
            let mut info = f2::fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            // SAFETY (all calls): a live instance and buffers of the lengths passed.
            unsafe {
                let c = fmi2Instantiate(
                    c"me".as_ptr(),
                    f2::fmi2Type_fmi2ModelExchange,
                    s.guid.as_ptr(),
                    s.res_uri.as_ptr(),
                    &cb,
                    0,
                    0,
                );
                assert!(!c.is_null(), "{}: fmi2Instantiate", s.name);
                alloc::ok("setup", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
                alloc::ok("enter", fmi2EnterInitializationMode(c));
                alloc::ok("exit", fmi2ExitInitializationMode(c));
                info.newDiscreteStatesNeeded = 1;
                while info.newDiscreteStatesNeeded != 0 {
                    alloc::ok("fmi2NewDiscreteStates", fmi2NewDiscreteStates(c, &mut info));
                }
                alloc::ok("enter ct", fmi2EnterContinuousTimeMode(c));
                let nx = s.states.len();
                alloc::ok("x0", fmi2GetContinuousStates(c, b.x.as_mut_ptr(), nx));
                assert_none(s, "FMI 2.0 Model Exchange step", |k| {
                    let t = k as f64 * 1e-3;
                    alloc::ok("fmi2SetTime", fmi2SetTime(c, t));
                    alloc::ok(
                        "fmi2SetReal",
                        fmi2SetReal(c, s.reals_in.as_ptr(), s.reals_in.len(), b.reals.as_ptr()),
                    );
                    alloc::ok(
                        "fmi2SetContinuousStates",
                        fmi2SetContinuousStates(c, b.x.as_ptr(), nx),
                    );
                    alloc::ok(
                        "fmi2GetDerivatives",
                        fmi2GetDerivatives(c, b.dx.as_mut_ptr(), nx),
                    );
                    alloc::ok(
                        "fmi2GetEventIndicators",
                        fmi2GetEventIndicators(c, b.z.as_mut_ptr(), b.z.len()),
                    );
                    alloc::ok(
                        "fmi2GetReal",
                        fmi2GetReal(
                            c,
                            s.reals_out.as_ptr(),
                            s.reals_out.len(),
                            b.reals.as_mut_ptr(),
                        ),
                    );
                    if nx > 0 {
                        alloc::ok(
                            "fmi2GetDirectionalDerivative",
                            fmi2GetDirectionalDerivative(
                                c,
                                s.derivatives.as_ptr(),
                                s.derivatives.len(),
                                s.states.as_ptr(),
                                1,
                                b.seed.as_ptr(),
                                b.sens.as_mut_ptr(),
                            ),
                        );
                    }
                    if !s.reals_in.is_empty() && !s.reals_out.is_empty() {
                        // The outputs along the first input (every law, stateless ones too).
                        let no = s.reals_out.len();
                        alloc::ok(
                            "fmi2GetDirectionalDerivative (outputs)",
                            fmi2GetDirectionalDerivative(
                                c,
                                s.reals_out.as_ptr(),
                                no,
                                s.reals_in.as_ptr(),
                                1,
                                b.seed.as_ptr(),
                                b.out_sens.as_mut_ptr(),
                            ),
                        );
                    }
                    for (x, d) in b.x.iter_mut().zip(&b.dx) {
                        *x += 1e-3 * d;
                    }
                    let (mut event, mut stop) = (0, 0);
                    alloc::ok(
                        "fmi2CompletedIntegratorStep",
                        fmi2CompletedIntegratorStep(c, 1, &mut event, &mut stop),
                    );
                    if k % 5 == 0 {
                        alloc::ok("fmi2EnterEventMode", fmi2EnterEventMode(c));
                        alloc::ok("fmi2NewDiscreteStates", fmi2NewDiscreteStates(c, &mut info));
                        alloc::ok(
                            "fmi2EnterContinuousTimeMode",
                            fmi2EnterContinuousTimeMode(c),
                        );
                    }
                });
                fmi2FreeInstance(c);
            }
        }

        pub fn fmi3_cs(s: &Subject) {
            use crate::__fmi3_exports::*;
            let mut b = alloc::Buffers::new(s);
            // SAFETY (all calls): a live instance and buffers of the lengths passed.
            unsafe {
                let c = fmi3InstantiateCoSimulation(
                    c"cs3".as_ptr(),
                    s.guid.as_ptr(),
                    s.res_path.as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    null(),
                    0,
                    null_mut(),
                    Some(alloc::log3),
                    None,
                );
                assert!(!c.is_null(), "{}: fmi3InstantiateCoSimulation", s.name);
                alloc::ok(
                    "enter",
                    fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                );
                alloc::ok("exit", fmi3ExitInitializationMode(c));
                assert_none(s, "FMI 3.0 Co-Simulation step", |k| {
                    let t = k as f64 * 1e-3;
                    for (i, x) in b.reals.iter_mut().enumerate() {
                        *x = 0.01 * (k + i) as f64;
                    }
                    let (ri, ii, bi) = (s.reals_in.len(), s.ints_in.len(), s.bools_in.len());
                    alloc::ok(
                        "fmi3SetFloat64",
                        fmi3SetFloat64(c, s.reals_in.as_ptr(), ri, b.reals.as_ptr(), ri),
                    );
                    alloc::ok(
                        "fmi3SetInt32",
                        fmi3SetInt32(c, s.ints_in.as_ptr(), ii, b.ints.as_ptr(), ii),
                    );
                    alloc::ok(
                        "fmi3SetBoolean",
                        fmi3SetBoolean(c, s.bools_in.as_ptr(), bi, b.bools3.as_ptr(), bi),
                    );
                    let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
                    alloc::ok(
                        "fmi3DoStep",
                        fmi3DoStep(c, t, 1e-3, true, &mut e, &mut term, &mut early, &mut last),
                    );
                    let (ro, io, bo) = (s.reals_out.len(), s.ints_out.len(), s.bools_out.len());
                    alloc::ok(
                        "fmi3GetFloat64",
                        fmi3GetFloat64(c, s.reals_out.as_ptr(), ro, b.reals.as_mut_ptr(), ro),
                    );
                    alloc::ok(
                        "fmi3GetInt32",
                        fmi3GetInt32(c, s.ints_out.as_ptr(), io, b.ints.as_mut_ptr(), io),
                    );
                    alloc::ok(
                        "fmi3GetBoolean",
                        fmi3GetBoolean(c, s.bools_out.as_ptr(), bo, b.bools3.as_mut_ptr(), bo),
                    );
                });
                fmi3FreeInstance(c);
            }
        }

        pub fn fmi3_me(s: &Subject) {
            use crate::__fmi3_exports::*;
            let mut b = alloc::Buffers::new(s);
            // SAFETY (all calls): a live instance and buffers of the lengths passed.
            unsafe {
                let c = fmi3InstantiateModelExchange(
                    c"me3".as_ptr(),
                    s.guid.as_ptr(),
                    s.res_path.as_ptr(),
                    false,
                    false,
                    null_mut(),
                    Some(alloc::log3),
                );
                assert!(!c.is_null(), "{}: fmi3InstantiateModelExchange", s.name);
                alloc::ok(
                    "enter",
                    fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                );
                alloc::ok("exit", fmi3ExitInitializationMode(c));
                let mut f = [false; 5];
                let mut next = 0.0;
                f[0] = true;
                while f[0] {
                    let [a, bb, cc, d, e] = &mut f;
                    alloc::ok(
                        "fmi3UpdateDiscreteStates",
                        fmi3UpdateDiscreteStates(c, a, bb, cc, d, e, &mut next),
                    );
                }
                alloc::ok("enter ct", fmi3EnterContinuousTimeMode(c));
                let nx = s.states.len();
                let mut nz = 0;
                alloc::ok("nz", fmi3GetNumberOfEventIndicators(c, &mut nz));
                b.z = vec![0.0; nz];
                alloc::ok("x0", fmi3GetContinuousStates(c, b.x.as_mut_ptr(), nx));
                assert_none(s, "FMI 3.0 Model Exchange step", |k| {
                    let t = k as f64 * 1e-3;
                    let ri = s.reals_in.len();
                    alloc::ok("fmi3SetTime", fmi3SetTime(c, t));
                    alloc::ok(
                        "fmi3SetFloat64",
                        fmi3SetFloat64(c, s.reals_in.as_ptr(), ri, b.reals.as_ptr(), ri),
                    );
                    alloc::ok(
                        "fmi3SetContinuousStates",
                        fmi3SetContinuousStates(c, b.x.as_ptr(), nx),
                    );
                    alloc::ok(
                        "fmi3GetContinuousStateDerivatives",
                        fmi3GetContinuousStateDerivatives(c, b.dx.as_mut_ptr(), nx),
                    );
                    alloc::ok(
                        "fmi3GetEventIndicators",
                        fmi3GetEventIndicators(c, b.z.as_mut_ptr(), b.z.len()),
                    );
                    let ro = s.reals_out.len();
                    alloc::ok(
                        "fmi3GetFloat64",
                        fmi3GetFloat64(c, s.reals_out.as_ptr(), ro, b.reals.as_mut_ptr(), ro),
                    );
                    if nx > 0 {
                        let nd = s.derivatives.len();
                        alloc::ok(
                            "fmi3GetDirectionalDerivative",
                            fmi3GetDirectionalDerivative(
                                c,
                                s.derivatives.as_ptr(),
                                nd,
                                s.states.as_ptr(),
                                1,
                                b.seed.as_ptr(),
                                1,
                                b.sens.as_mut_ptr(),
                                nd,
                            ),
                        );
                    }
                    if !s.reals_in.is_empty() && !s.reals_out.is_empty() {
                        let no = s.reals_out.len();
                        alloc::ok(
                            "fmi3GetDirectionalDerivative (outputs)",
                            fmi3GetDirectionalDerivative(
                                c,
                                s.reals_out.as_ptr(),
                                no,
                                s.reals_in.as_ptr(),
                                1,
                                b.seed.as_ptr(),
                                1,
                                b.out_sens.as_mut_ptr(),
                                no,
                            ),
                        );
                    }
                    for (x, d) in b.x.iter_mut().zip(&b.dx) {
                        *x += 1e-3 * d;
                    }
                    let (mut event, mut stop) = (false, false);
                    alloc::ok(
                        "fmi3CompletedIntegratorStep",
                        fmi3CompletedIntegratorStep(c, true, &mut event, &mut stop),
                    );
                    if k % 5 == 0 {
                        alloc::ok("fmi3EnterEventMode", fmi3EnterEventMode(c));
                        let [a, bb, cc, d, e] = &mut f;
                        alloc::ok(
                            "fmi3UpdateDiscreteStates",
                            fmi3UpdateDiscreteStates(c, a, bb, cc, d, e, &mut next),
                        );
                        alloc::ok(
                            "fmi3EnterContinuousTimeMode",
                            fmi3EnterContinuousTimeMode(c),
                        );
                    }
                });
                fmi3FreeInstance(c);
            }
        }

        /// Every FMU of `fmus` (their resources; at least `least`), in every interface; fails
        /// naming each one that allocated, and where.
        pub fn check_all<M: fmu_export::FmuModel>(fmus: Vec<Vec<(String, String)>>, least: usize) {
            assert!(fmus.len() >= least, "{} FMUs to check", fmus.len());
            let mut failures = Vec::new();
            for resources in fmus {
                let s = Subject::new::<M>(&resources);
                let runs: [(&str, fn(&Subject)); 4] = [
                    ("FMI 2.0 CS", fmi2_cs),
                    ("FMI 2.0 ME", fmi2_me),
                    ("FMI 3.0 CS", fmi3_cs),
                    ("FMI 3.0 ME", fmi3_me),
                ];
                for (what, run) in runs {
                    if let Err(e) =
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&s)))
                    {
                        let msg = e.downcast_ref::<String>().cloned().unwrap_or_default();
                        failures.push(format!("{} {what}: {msg}", s.name));
                    }
                }
            }
            assert!(failures.is_empty(), "{}", failures.join("\n\n"));
        }

        /// Every FMU of `crate_dir` that fmus.json lists, with its resources.
        pub fn shipped(crate_dir: &str) -> Vec<Vec<(String, String)>> {
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            let list: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(root.join("fmus.json")).unwrap())
                    .unwrap();
            list["fmus"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|f| f["crate"] == crate_dir)
                .map(|f| {
                    f["resources"]
                        .as_object()
                        .unwrap()
                        .iter()
                        .map(|(k, v)| (k.clone(), v.as_str().unwrap().to_string()))
                        .collect()
                })
                .collect()
        }
    };
}
pub(crate) use no_allocation_tests;
