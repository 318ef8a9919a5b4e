//! The FMI contract of [`Instance`], without a C importer: the state machines of both
//! interfaces and versions, what a set admits, and how failures of the model and of the
//! caller are reported.

use super::*;
use crate::log::Logger;
use crate::{FmuModel, InstantiateContext, ModelDescription, Values};

crate::variables! {
    struct Vars {
        u = real("u", "Input").input(0.0),
        t = real("T", "Time constant").fixed(0.5).unit("s").positive(),
        k = real("k", "Gain").tunable(2.0),
        y = real("y", "The state").state_output(1.0),
        z = real("z", "k u, direct feedthrough").output(vec![u]),
        dy = real("der(y)", "Its derivative").derivative_of(y, vec![u, y]),
    }
}

/// `T y' = u - y`; a step with `u > 100` is Discarded (a limit), with `u = 50` fails.
struct Lag {
    md: ModelDescription,
    v: Vars,
    steps: usize,
}

impl FmuModel for Lag {
    fn instantiate(_ctx: &InstantiateContext) -> crate::Result<Self> {
        let mut md = ModelDescription::new("Lag", "Lag", "A first-order lag");
        let v = Vars::declare(&mut md);
        Ok(Lag { md, v, steps: 0 })
    }
    fn description(&self) -> &ModelDescription {
        &self.md
    }
    fn initialize(&mut self, x: &mut Values, _time: f64) -> crate::Result {
        x.set_real(self.v.z, x.real(self.v.k) * x.real(self.v.u));
        Ok(())
    }
    fn update_outputs(&mut self, x: &mut Values, t: f64, _: &[u32]) -> crate::Result<bool> {
        self.initialize(x, t)?;
        Ok(true)
    }
    fn derivatives(&mut self, x: &mut Values, _time: f64) -> crate::Result {
        let (u, t, y) = (x.real(self.v.u), x.real(self.v.t), x.real(self.v.y));
        x.set_real(self.v.dy, (u - y) / t);
        Ok(())
    }
    fn do_step(&mut self, x: &mut Values, _time: f64, h: f64) -> crate::Result {
        let (u, t, y) = (x.real(self.v.u), x.real(self.v.t), x.real(self.v.y));
        if u > 100.0 {
            return Err(Error::discard("u is above the limit of 100"));
        }
        if u == 50.0 {
            return Err("the model fails at u = 50".into());
        }
        self.steps += 1;
        x.set_real(self.v.y, u + (y - u) * (-h / t).exp());
        Ok(())
    }
    fn restore(&mut self, _values: &Values, _internal: &[f64]) -> crate::Result {
        Ok(())
    }
}

fn instance(interface: Interface, version: FmiVersion) -> Instance<Lag> {
    let guid = Lag::describe(None).unwrap().guid();
    let ctx = InstantiateContext {
        instance_name: "test".into(),
        guid,
        resource_dir: None,
        interface,
    };
    Instance::new(ctx, interface, version, Logger::silent("test"))
        .map_err(|(_, e)| e)
        .unwrap()
}

fn initialized(interface: Interface, version: FmiVersion) -> Instance<Lag> {
    let mut i = instance(interface, version);
    match version {
        FmiVersion::Fmi2 => {
            i.setup_experiment(0.0, Some(10.0)).unwrap();
            i.enter_initialization_mode().unwrap();
        }
        FmiVersion::Fmi3 => i.enter_initialization_mode_at(0.0, Some(10.0)).unwrap(),
    }
    i.exit_initialization_mode().unwrap();
    i
}

fn real(i: &mut Instance<Lag>, vr: u32) -> Outcome<f64> {
    let mut out = [0.0];
    i.get_reals(&[vr], &mut out)?;
    Ok(out[0])
}

#[test]
fn a_wrong_guid_is_refused_at_instantiation() {
    let ctx = InstantiateContext {
        instance_name: "test".into(),
        guid: "{not-this-fmu}".into(),
        resource_dir: None,
        interface: Interface::CoSimulation,
    };
    let Err((_, e)) = Instance::<Lag>::new(
        ctx,
        Interface::CoSimulation,
        FmiVersion::Fmi2,
        Logger::silent("x"),
    ) else {
        panic!("a foreign GUID was accepted");
    };
    assert!(e.contains("GUID mismatch"), "{e}");
}

#[test]
fn co_simulation_walks_its_state_machine() {
    let mut i = instance(Interface::CoSimulation, FmiVersion::Fmi2);
    assert_eq!(i.mode(), Mode::Instantiated);
    let e = i.do_step(0.0, 0.1).unwrap_err();
    assert!(
        e.message.contains("not allowed in state Instantiated"),
        "{}",
        e.message
    );
    assert!(i.exit_initialization_mode().is_err());
    i.setup_experiment(0.0, Some(1.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    assert_eq!(i.mode(), Mode::InitializationMode);
    assert!(i.setup_experiment(0.0, None).is_err(), "setup after enter");
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.mode(), Mode::StepComplete);
    i.do_step(0.0, 0.1).unwrap();
    assert_eq!(i.time(), 0.1);
    let e = i.set_time(0.2).unwrap_err();
    assert!(
        e.message.contains("instantiated for CoSimulation"),
        "{}",
        e.message
    );
    i.terminate().unwrap();
    assert_eq!(i.mode(), Mode::Terminated);
    assert!(i.do_step(0.1, 0.1).is_err());
    i.reset().unwrap();
    assert_eq!((i.mode(), i.time()), (Mode::Instantiated, 0.0));
}

#[test]
fn model_exchange_walks_its_state_machine() {
    for version in FmiVersion::ALL {
        let mut i = instance(Interface::ModelExchange, version);
        // FMI 2.0 section 3.2.3: nominals from Instantiated on.
        let mut nominals = [0.0];
        i.get_array(StateArray::Nominals, &mut nominals).unwrap();
        assert_eq!(nominals, [1.0]);
        let mut x = [0.0];
        assert!(i.get_array(StateArray::Derivatives, &mut x).is_err());
        let mut i = initialized(Interface::ModelExchange, version);
        assert_eq!(i.mode(), Mode::EventMode);
        assert_eq!(i.new_discrete_states().unwrap(), EventInfo::default());
        i.enter_continuous_time_mode().unwrap();
        i.set_time(0.5).unwrap();
        i.set_continuous_states(&[3.0]).unwrap();
        i.get_array(StateArray::Derivatives, &mut x).unwrap();
        assert_eq!(x, [(0.0 - 3.0) / 0.5], "{version:?}");
        assert_eq!(i.completed_integrator_step().unwrap(), StepEvent::default());
        assert!(i.do_step(0.0, 0.1).is_err(), "no doStep in Model Exchange");
        let e = i.set_continuous_states(&[1.0, 2.0]).unwrap_err();
        assert!(e.message.contains("2 states passed"), "{}", e.message);
        let e = i.set_continuous_states(&[f64::NAN]).unwrap_err();
        assert!(e.message.contains("not finite"), "{}", e.message);
        assert!(i.get_array(StateArray::EventIndicators, &mut x).is_err());
        i.get_array(StateArray::EventIndicators, &mut []).unwrap();
    }
}

#[test]
fn sets_are_admitted_by_causality_variability_and_range() {
    let mut i = instance(Interface::CoSimulation, FmiVersion::Fmi2);
    let v = Vars::declare(&mut ModelDescription::new("x", "x", ""));
    i.set_reals(&[v.t, v.k, v.u], &[0.25, 3.0, 1.0]).unwrap();
    let e = i.set_reals(&[v.t], &[0.0]).unwrap_err();
    assert!(
        e.message.contains("outside"),
        "T = 0 is not > 0: {}",
        e.message
    );
    let e = i.set_reals(&[v.u], &[f64::NAN]).unwrap_err();
    assert!(e.message.contains("not finite"), "{}", e.message);
    let e = i.set_reals(&[v.u, v.u], &[1.0, 2.0]).unwrap_err();
    assert!(e.message.contains("twice"), "{}", e.message);
    let e = i.set_reals(&[99], &[1.0]).unwrap_err();
    assert!(
        e.message.contains("unknown value reference 99"),
        "{}",
        e.message
    );
    let e = i.set(&[v.u], |_| Value::Integer(1)).unwrap_err();
    assert!(e.message.contains("is Real, not Integer"), "{}", e.message);
    let e = i.set_reals(&[v.z], &[1.0]).unwrap_err();
    assert!(
        e.message.contains("cannot set 'z'"),
        "a calculated output: {}",
        e.message
    );
    // A refused set changes nothing, not even the admissible values before the bad one.
    i.set_reals(&[v.u], &[1.0]).unwrap();
    assert!(i.set_reals(&[v.u, v.t], &[7.0, -1.0]).is_err());
    assert_eq!(i.values().real(v.u), 1.0);
    let mut i = initialized(Interface::CoSimulation, FmiVersion::Fmi2);
    let e = i.set_reals(&[v.t], &[0.25]).unwrap_err();
    assert!(e.message.contains("fixed parameter"), "{}", e.message);
    i.set_reals(&[v.k, v.u], &[4.0, 2.0]).unwrap();
    assert_eq!(
        real(&mut i, v.z).unwrap(),
        8.0,
        "feedthrough recomputed on the next get"
    );
}

#[test]
fn fmi3_time_is_read_but_never_set() {
    let mut i = initialized(Interface::CoSimulation, FmiVersion::Fmi3);
    let v = Vars::declare(&mut ModelDescription::new("x", "x", ""));
    let time = i.description().independent_reference();
    i.do_step(0.0, 0.25).unwrap();
    let mut out = [0.0; 2];
    i.get_reals(&[time, v.y], &mut out).unwrap();
    assert_eq!(out[0], 0.25);
    let e = i.check_not_time(&[time]).unwrap_err();
    assert!(e.message.contains("independent variable"), "{}", e.message);
    let mut i2 = initialized(Interface::CoSimulation, FmiVersion::Fmi2);
    assert!(
        i2.get_reals(&[time], &mut out[..1]).is_err(),
        "FMI 2.0 has no time variable"
    );
}

#[test]
fn steps_are_checked_and_failures_keep_their_status() {
    let mut i = initialized(Interface::CoSimulation, FmiVersion::Fmi2);
    let v = Vars::declare(&mut ModelDescription::new("x", "x", ""));
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(i.do_step(0.0, h).is_err(), "h = {h}");
    }
    assert!(i.do_step(1.0, 0.1).is_err(), "not the FMU's time");
    let e = i.do_step(0.0, 11.0).unwrap_err();
    assert!(e.message.contains("past the stop time"), "{}", e.message);
    assert_eq!(i.model.steps, 0, "no refused step reached the model");
    // A model's Discard: the step is not done, the instance can still be asked and reset.
    i.set_reals(&[v.u], &[200.0]).unwrap();
    let e = i.do_step(0.0, 0.1).unwrap_err();
    assert_eq!(e.status, Status::Discard);
    assert_eq!(i.mode(), Mode::StepFailed);
    assert_eq!(i.time(), 0.0);
    assert_eq!(real(&mut i, v.y).unwrap(), 1.0);
    i.reset().unwrap();
    // A model's error: the error state, where gets still answer and reset leads out.
    let mut i = initialized(Interface::CoSimulation, FmiVersion::Fmi2);
    i.set_reals(&[v.u], &[50.0]).unwrap();
    let e = i.do_step(0.0, 0.1).unwrap_err();
    assert_eq!(e.status, Status::Error);
    assert_eq!(i.mode(), Mode::Error);
    assert!(
        real(&mut i, v.y).is_ok(),
        "get is allowed in the error state"
    );
    assert!(i.set_reals(&[v.u], &[1.0]).is_err());
    i.reset().unwrap();
    assert_eq!(i.mode(), Mode::Instantiated);
}

#[test]
fn fmu_states_restore_and_refuse_what_is_not_theirs() {
    let mut i = initialized(Interface::CoSimulation, FmiVersion::Fmi2);
    let v = Vars::declare(&mut ModelDescription::new("x", "x", ""));
    i.set_reals(&[v.u], &[2.0]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    let s = i.get_state(None).unwrap().expect("a new state");
    let y1 = real(&mut i, v.y).unwrap();
    i.do_step(0.1, 0.1).unwrap();
    assert_ne!(real(&mut i, v.y).unwrap(), y1);
    i.set_state(&s).unwrap();
    assert_eq!((real(&mut i, v.y).unwrap(), i.time()), (y1, 0.1));
    let bytes = i.serialize(&s).unwrap();
    assert_eq!(i.deserialize(&bytes).unwrap().values, s.values);
    let mut bad = bytes.clone();
    let last = bad.len() - 1;
    bad[last] ^= 1;
    assert!(i.deserialize(&bad).is_err(), "a corrupted state is refused");
    let mut foreign = (*s).clone();
    foreign.guid = "{other}".into();
    assert!(i.set_state(&foreign).is_err());
    let mut nan = (*s).clone();
    nan.values[v.y as usize] = Value::Real(f64::NAN);
    let e = i.set_state(&nan).unwrap_err();
    assert!(e.message.contains("not finite"), "{}", e.message);
}
