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
    ArmConfig::preset(name).unwrap()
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

/// The right-hand side the Rosenbrock methods see: its exact Jacobian equals central
/// differences, and with it ROS2 and RODAS3 give the results of their finite-difference
/// Jacobians within the tolerance, evaluating `f` 2 (ROS2) and 3 (RODAS3) times per step
/// attempt instead of n + 1 more per step (the columns and df/dt).
#[test]
fn the_rosenbrock_methods_use_the_exact_jacobian() {
    use fmu_plant::arm::{Arm, ArmRhs, JointFriction, Workspace};
    use nalgebra::{DMatrix, DVector};
    use ode::{integrate, Counted, Method, Rhs, Solver};

    let arm = Arm::new(&arm("DeLucaSicilianoArm").params()).unwrap();
    let n = 2 * arm.ndof();
    let friction = [JointFriction {
        viscous: 0.2,
        coulomb: 0.1,
        velocity_scale: 0.3,
    }; 2];
    let u = [0.3, -0.1];
    let y0 = DVector::from_fn(n, |i, _| {
        if i < 2 {
            0.4 - 0.3 * i as f64
        } else {
            0.002 * (i as f64).sin()
        }
    });
    let mut ws = Workspace::new(&arm);
    let mut rhs = ArmRhs {
        friction: &friction,
        ..ArmRhs::new(&arm, &mut ws, &u)
    };
    let mut jac = DMatrix::zeros(n, n);
    rhs.jacobian(0.0, &y0, &mut jac).unwrap().unwrap();
    let (mut fp, mut fm) = (DVector::zeros(n), DVector::zeros(n));
    for j in 0..n {
        let h = 1e-6 * y0[j].abs().max(1e-2);
        let (mut yp, mut ym) = (y0.clone(), y0.clone());
        yp[j] += h;
        ym[j] -= h;
        rhs.eval(0.0, &yp, &mut fp).unwrap();
        rhs.eval(0.0, &ym, &mut fm).unwrap();
        for i in 0..n {
            let d = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (jac[(i, j)] - d).abs() <= 1e-5 * jac.row(i).amax().max(1e-9),
                "J[{i}][{j}]"
            );
        }
    }
    for (method, stages) in [(Method::Rosenbrock, 2), (Method::Rodas3, 3)] {
        let solver = Solver::new(method, 0.1, 1e-7);
        let mut results = Vec::new();
        for exact in [false, true] {
            let mut ws = Workspace::new(&arm);
            let rhs = ArmRhs {
                friction: &friction,
                ..ArmRhs::new(&arm, &mut ws, &u)
            };
            let mut c = Counted::new(rhs, exact);
            let mut y = y0.clone();
            let steps = integrate(&mut c, &mut y, 0.0, 0.5, &solver).unwrap();
            let per_step = c.evals as f64 / steps as f64;
            eprintln!("{method}: exact Jacobian {exact}: {steps} steps, {per_step:.2} evaluations per step");
            // Stage evaluations per attempt, and a few rejected attempts.
            let jacobian = if exact { 0.0 } else { (n + 1) as f64 };
            assert!(
                per_step >= stages as f64 + jacobian && per_step < 1.2 * stages as f64 + jacobian,
                "{method} exact {exact}: {per_step} evaluations per step"
            );
            results.push(y);
        }
        let diff = (&results[0] - &results[1]).amax();
        assert!(
            diff < 1e-5,
            "{method}: exact and difference Jacobians differ by {diff:e}"
        );
    }
}

/// The derived outputs come in two groups (kinematics; accelerometer and energies), each
/// computed when one of its outputs is read: any order of reads gives what reading all of
/// them at once gives, bit for bit, and a read of one group leaves the other stale.
#[test]
fn derived_output_groups_agree_with_one_read_of_all() {
    for name in ["DeLucaSicilianoArm", "KhorramiZhengArm"] {
        let c = arm(name);
        let (mut m, mut v) = instance(&c, &[], 7);
        let md = m.description().clone();
        let vr = |n: &str| md.by_name(n).unwrap().value_reference;
        let kinematics = [
            vr("link[2].tip.deflection"),
            vr("link[2].tip.deflectionRate"),
            vr("link[2].tip.x"),
        ];
        let dynamics = [vr("tip.acceleration.tangential"), vr("energy.kinetic")];
        let all: Vec<u32> = kinematics.iter().chain(&dynamics).copied().collect();
        // (whether every output is up to date afterwards, the values read)
        let read = |m: &mut PlantFmu, v: &mut Values, which: &[u32]| {
            let fresh = m.update_outputs(v, 0.0, which).unwrap();
            (
                fresh,
                which.iter().map(|r| v.real(*r)).collect::<Vec<f64>>(),
            )
        };
        m.invalidate();
        let (fresh, together) = read(&mut m, &mut v, &all);
        assert!(fresh, "{name}");
        // Kinematics first: the dynamics are left for their own read.
        m.invalidate();
        for r in &all {
            v.set_real(*r, f64::NAN);
        }
        let (fresh, k) = read(&mut m, &mut v, &kinematics);
        assert!(!fresh, "{name}: the dynamics should still be stale");
        assert!(
            dynamics.iter().all(|r| v.real(*r).is_nan()),
            "{name}: dynamics computed early"
        );
        let (fresh, d) = read(&mut m, &mut v, &dynamics);
        assert!(fresh, "{name}");
        assert_eq!([k, d].concat(), together, "{name}");
        // Dynamics first.
        m.invalidate();
        let (_, d) = read(&mut m, &mut v, &dynamics);
        let (_, k) = read(&mut m, &mut v, &kinematics);
        assert_eq!([k, d].concat(), together, "{name}");
    }
}
