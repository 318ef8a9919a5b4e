//! The plant's exact directional derivatives (forward-mode AD through the Lagrangian
//! right-hand side and the outputs) against central differences of the same FMU, and its
//! declared ModelStructure against the Jacobian's numerical sparsity: every dependency the
//! Jacobian shows is declared, and every declared one shows in some configuration (with
//! gravity and friction on, where the first joint's angle and the rates matter).

use fmu_export::{FmuModel, Values};
use fmu_plant::config::ArmConfig;
use fmu_plant::PlantFmu;
use model_description::{Causality, ModelDescription};

fn arm(name: &str) -> ArmConfig {
    ArmConfig::presets()
        .into_iter()
        .find(|c| c.model_identifier == name)
        .unwrap()
}

/// An instance with its values at a perturbed state, initialised; `extras` sets parameters
/// by name before initialisation.
fn instance(c: &ArmConfig, extras: &[(&str, f64)], seed: u64) -> (PlantFmu, Values) {
    let mut m = PlantFmu::from_config(c.clone());
    let md = m.description().clone();
    let mut v = Values::from_start(&md);
    for (name, x) in extras {
        v.set_real(md.by_name(name).unwrap().value_reference, *x);
    }
    // A deterministic spread of states and torques (no rand dependency needed).
    let mut r = seed;
    let mut next = move || {
        r = r
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((r >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for (s, _) in md.states() {
        let name = &md.variable(s).unwrap().name;
        let scale = if name.contains("mode") { 0.01 } else { 0.7 };
        v.set_real(s, scale * next());
    }
    for u in inputs(&md) {
        v.set_real(u, 2.0 * next());
    }
    m.initialize(&mut v, 0.0).unwrap();
    (m, v)
}

fn inputs(md: &ModelDescription) -> Vec<u32> {
    md.variables()
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.value_reference)
        .collect()
}

/// The knowns (states, then inputs) and the unknowns the model computes (outputs but the
/// state outputs, which the export layer answers itself; then derivatives).
fn knowns_and_unknowns(md: &ModelDescription) -> (Vec<u32>, Vec<u32>) {
    let mut knowns: Vec<u32> = md.states().iter().map(|(s, _)| *s).collect();
    knowns.extend(inputs(md));
    let mut unknowns: Vec<u32> = md
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .filter(|vr| !knowns.contains(vr))
        .collect();
    unknowns.extend(md.states().iter().map(|(_, d)| *d));
    (knowns, unknowns)
}

/// Every unknown at the current values, as `f64` (the FMU's own evaluation).
fn evaluate(m: &mut PlantFmu, v: &mut Values, unknowns: &[u32]) -> Vec<f64> {
    m.invalidate();
    m.update_outputs(v, 0.0, unknowns).unwrap();
    m.derivatives(v, 0.0).unwrap();
    unknowns.iter().map(|u| v.real(*u)).collect()
}

/// The Jacobian `J[i][j] = d unknown_i / d known_j`, exact and by central differences.
fn jacobians(m: &mut PlantFmu, v: &mut Values) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let md = m.description().clone();
    let (knowns, unknowns) = knowns_and_unknowns(&md);
    let mut exact = vec![vec![0.0; knowns.len()]; unknowns.len()];
    let mut central = exact.clone();
    for (j, k) in knowns.iter().enumerate() {
        let mut seed = vec![0.0; knowns.len()];
        seed[j] = 1.0;
        let mut col = vec![0.0; unknowns.len()];
        m.directional_derivative(v, (0.0, false), (&knowns, &seed), (&unknowns, &mut col))
            .unwrap();
        let x = v.real(*k);
        let h = 1e-6 * x.abs().max(1e-2);
        v.set_real(*k, x + h);
        let plus = evaluate(m, v, &unknowns);
        v.set_real(*k, x - h);
        let minus = evaluate(m, v, &unknowns);
        v.set_real(*k, x);
        for i in 0..unknowns.len() {
            exact[i][j] = col[i];
            central[i][j] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    (exact, central)
}

const CONFIGS: &[&[(&str, f64)]] = &[
    &[],
    &[
        ("gravity", 9.81),
        ("gravityDirection", -60.0),
        ("joint[1].viscousFriction", 0.3),
        ("joint[2].coulombFriction", 0.2),
        ("joint[2].frictionVelocity", 0.5),
    ],
];

#[test]
fn exact_derivatives_equal_central_differences() {
    for name in ["DeLucaSicilianoArm", "KhorramiZhengArm"] {
        let c = arm(name);
        for (n, extras) in CONFIGS.iter().enumerate() {
            let (mut m, mut v) = instance(&c, extras, 7 + n as u64);
            let (exact, central) = jacobians(&mut m, &mut v);
            let scale = exact.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            for (i, (e, d)) in exact.iter().zip(&central).enumerate() {
                for (j, (a, b)) in e.iter().zip(d).enumerate() {
                    // Central differences: O(h^2) truncation plus rounding of order
                    // eps |f| / h, relative to the row's size.
                    let row = e
                        .iter()
                        .fold(0.0f64, |m, x| m.max(x.abs()))
                        .max(1e-9 * scale);
                    assert!(
                        (a - b).abs() <= 1e-5 * row,
                        "{name} config {n}: d '{}' / d '{}': exact {a:e} vs central {b:e}",
                        m.description()
                            .variable(knowns_and_unknowns(m.description()).1[i])
                            .unwrap()
                            .name,
                        m.description()
                            .variable(knowns_and_unknowns(m.description()).0[j])
                            .unwrap()
                            .name,
                    );
                }
            }
        }
    }
}

#[test]
fn model_structure_is_the_jacobians_sparsity() {
    for name in ["DeLucaSicilianoArm", "KhorramiZhengArm"] {
        let c = arm(name);
        let md = PlantFmu::from_config(c.clone()).description().clone();
        let (knowns, unknowns) = knowns_and_unknowns(&md);
        let mut seen = vec![vec![false; knowns.len()]; unknowns.len()];
        let mut first: Vec<Vec<Vec<f64>>> = Vec::new();
        for (n, extras) in CONFIGS.iter().enumerate() {
            for point in 0..2 {
                let (mut m, mut v) = instance(&c, extras, 100 * n as u64 + point);
                let (exact, _) = jacobians(&mut m, &mut v);
                for (i, u) in unknowns.iter().enumerate() {
                    let declared = md.dependencies(md.variable(*u).unwrap()).unwrap();
                    for (j, k) in knowns.iter().enumerate() {
                        let dep = declared.iter().find(|(d, _)| d == k);
                        if exact[i][j] != 0.0 {
                            seen[i][j] = true;
                            assert!(
                                dep.is_some(),
                                "{name}: '{}' depends on '{}' (J = {:e}) but does not declare it",
                                md.variable(*u).unwrap().name,
                                md.variable(*k).unwrap().name,
                                exact[i][j]
                            );
                        }
                        // A constant dependency has the same partial derivative everywhere.
                        if let (Some((_, true)), Some(f)) = (dep, first.first()) {
                            assert_eq!(exact[i][j], f[i][j], "constant kind varies");
                        }
                    }
                }
                first.push(exact);
            }
        }
        for (i, u) in unknowns.iter().enumerate() {
            let var = md.variable(*u).unwrap();
            for (k, _) in md.dependencies(var).unwrap() {
                let j = knowns.iter().position(|x| *x == k).unwrap();
                assert!(
                    seen[i][j],
                    "{name}: '{}' declares '{}' but its derivative is 0 everywhere tried",
                    var.name,
                    md.variable(k).unwrap().name
                );
            }
        }
    }
}

#[test]
fn resting_on_a_stop_refuses_derivatives_with_a_discard() {
    let c = arm("DeLucaSicilianoArm");
    let extras: &[(&str, f64)] = &[("joint[1].limit.lower", 0.0)];
    let mut m = PlantFmu::from_config(c);
    let md = m.description().clone();
    let mut v = Values::from_start(&md);
    for (name, x) in extras {
        v.set_real(md.by_name(name).unwrap().value_reference, *x);
    }
    let enabled = md
        .by_name("joint[1].limit.enabled")
        .unwrap()
        .value_reference;
    v.set_boolean(enabled, true);
    // At rest on the lower stop with a torque pushing into it.
    let torque = md.by_name("joint[1].torque").unwrap().value_reference;
    v.set_real(torque, -1.0);
    m.initialize(&mut v, 0.0).unwrap();
    let (knowns, unknowns) = knowns_and_unknowns(&md);
    let mut seed = vec![0.0; knowns.len()];
    seed[0] = 1.0;
    let mut out = vec![0.0; unknowns.len()];
    let e = m
        .directional_derivative(
            &mut v,
            (0.0, false),
            (&knowns, &seed),
            (&unknowns, &mut out),
        )
        .unwrap_err();
    assert_eq!(e.status, fmu_export::Status::Discard, "{e}");
    assert!(e.message.contains("joint 1 rests on its end stop"), "{e}");
}
