//! `flexarm linearize`'s core on the packaged arm FMUs, FMI 2.0 and 3.0: the eigenvalues of A
//! equal those of an independent linearisation of the papers' model at rest, `A = [0 I;
//! -B(q)^-1 K, -B(q)^-1 D]` (at rest with no torque and no deflection the velocity terms and
//! the derivative of B vanish), built from the arm's mass matrix and modal stiffness and
//! damping, not from the FMU's derivatives; the exact Jacobians equal the FMU's own central
//! differences; FMI 3.0's adjoint derivative is the transpose of its forward one. Needs the
//! packaged FMUs (`flexarm package`).

use flexarm_master::fmu::{Fmu, Sweep};
use flexarm_master::linearize::{linearize_fmu, Options};
use flexarm_master::ParamValue;
use fmu_plant::arm::{Arm, Workspace};
use fmu_plant::config::ArmConfig;
use nalgebra::{Complex, DMatrix};
use std::path::{Path, PathBuf};

fn fmu(name: &str, fmi3: bool) -> PathBuf {
    let dir = if fmi3 {
        "../target/fmus/fmi3"
    } else {
        "../target/fmus"
    };
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("{dir}/{name}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `flexarm package`",
        p.display()
    );
    p
}

fn at_rest(angles: &[f64]) -> Options {
    Options {
        sets: angles
            .iter()
            .enumerate()
            .map(|(i, a)| (format!("joint[{}].angle", i + 1), ParamValue::Real(*a)))
            .collect(),
        ..Options::default()
    }
}

/// The independent linearisation of the arm at rest at joint angles `angles`.
fn independent(name: &str, angles: &[f64]) -> DMatrix<f64> {
    let c = ArmConfig::presets()
        .into_iter()
        .find(|c| c.model_identifier == name)
        .unwrap();
    let arm = Arm::new(&c.params()).unwrap();
    let n = arm.ndof();
    let mut q = vec![0.0; n];
    q[..angles.len()].copy_from_slice(angles);
    let mut ws = Workspace::new(&arm);
    arm.mass_and_bias(&q, &vec![0.0; n], &mut ws);
    let b_inv = ws.mass_matrix().unwrap().clone().try_inverse().unwrap();
    let (k, d) = arm.stiffness_and_damping();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&b_inv * k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&b_inv * d));
    a
}

/// Every eigenvalue of `a` has one of `b` within `rtol` of the largest modulus (and of its
/// own, for the nonzero ones), matched one to one.
fn same_spectrum(a: &[Complex<f64>], b: &[Complex<f64>], rtol: f64) {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut free: Vec<Complex<f64>> = b.to_vec();
    for l in a {
        let (k, dist) = free
            .iter()
            .enumerate()
            .map(|(k, m)| (k, (l - m).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        let tol = rtol * l.norm().max(1e-3 * scale);
        assert!(
            dist <= tol,
            "eigenvalue {l} is {dist:e} from the nearest ({}), tolerance {tol:e}",
            free[k]
        );
        free.remove(k);
    }
}

#[test]
fn the_arms_eigenvalues_equal_an_independent_linearisation() {
    for (name, angles) in [
        ("DeLucaSicilianoArm", [0.3, 0.7]),
        ("KhorramiZhengArm", [0.2, -0.4]),
    ] {
        let reference: Vec<Complex<f64>> = independent(name, &angles)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        for fmi3 in [false, true] {
            let lin = linearize_fmu(&fmu(name, fmi3), &at_rest(&angles)).unwrap();
            assert_eq!(lin.a.nrows(), reference.len());
            same_spectrum(&lin.eigenvalues(), &reference, 1e-6);
            // ... and the exact A equals the FMU's own central differences.
            let fd = linearize_fmu(
                &fmu(name, fmi3),
                &Options {
                    finite_differences: true,
                    ..at_rest(&angles)
                },
            )
            .unwrap();
            for (m, f) in [
                (&lin.a, &fd.a),
                (&lin.b, &fd.b),
                (&lin.c, &fd.c),
                (&lin.d, &fd.d),
            ] {
                let scale = m.amax().max(1e-12);
                assert!(
                    (m - f).amax() <= 1e-5 * scale,
                    "{name}: exact vs central {:e}",
                    (m - f).amax() / scale
                );
            }
        }
    }
}

#[test]
fn an_operating_point_later_in_time_is_reached_with_the_inputs_held() {
    // A constant torque from rest: at t = 0.5 the state has moved and A differs.
    let mut o = at_rest(&[0.0, 0.0]);
    o.sets
        .push(("joint[1].torque".into(), ParamValue::Real(0.2)));
    o.at = 0.5;
    let lin = linearize_fmu(&fmu("DeLucaSicilianoArm", false), &o).unwrap();
    assert!(lin.x0[0] > 0.01, "joint 1 moved: {}", lin.x0[0]);
    let rest = linearize_fmu(&fmu("DeLucaSicilianoArm", false), &at_rest(&[0.0, 0.0])).unwrap();
    assert!((&lin.a - &rest.a).amax() > 1e-3);
}

#[test]
fn fmi3_adjoint_derivatives_are_the_transpose_of_forward_ones() {
    let f = Fmu::load(&fmu("DeLucaSicilianoArm", true)).unwrap();
    let info = &f.info;
    let mut inst = f.instantiate_model_exchange("adjoint", false).unwrap();
    inst.setup(0.0, None).unwrap();
    let vr = |n: &str| info.variable(n).unwrap().value_reference;
    inst.set_real(
        &[
            vr("joint[1].angle"),
            vr("joint[2].rate"),
            vr("joint[1].torque"),
        ],
        &[0.4, -0.3, 0.7],
    )
    .unwrap();
    inst.enter_initialization().unwrap();
    inst.exit_initialization().unwrap();
    let knowns: Vec<u32> = info
        .states()
        .iter()
        .map(|p| info.variables[*p].value_reference)
        .chain([vr("joint[1].torque"), vr("joint[2].torque")])
        .collect();
    let unknowns: Vec<u32> = info
        .derivatives
        .iter()
        .chain(&info.outputs)
        .map(|u| info.variables[u.variable].value_reference)
        .collect();
    let (nu, nk) = (unknowns.len(), knowns.len());
    let mut product = |sweep, seed: &[f64]| {
        let mut out = vec![0.0; if sweep == Sweep::Forward { nu } else { nk }];
        inst.derivative(sweep, (&unknowns, &knowns), seed, &mut out)
            .unwrap();
        out
    };
    let unit = |n: usize, j: usize| {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        e
    };
    let mut jac = DMatrix::zeros(nu, nk);
    for j in 0..nk {
        let col = product(Sweep::Forward, &unit(nk, j));
        jac.set_column(j, &nalgebra::DVector::from_vec(col));
    }
    for i in 0..nu {
        let row = product(Sweep::Adjoint, &unit(nu, i));
        for j in 0..nk {
            assert_eq!(row[j], jac[(i, j)], "J'[{j}][{i}]");
        }
    }
    // A weighted seed: v' J.
    let v: Vec<f64> = (0..nu).map(|i| (i as f64 * 0.37).sin()).collect();
    let out = product(Sweep::Adjoint, &v);
    let want = jac.transpose() * nalgebra::DVector::from_vec(v);
    for j in 0..nk {
        assert!((out[j] - want[j]).abs() <= 1e-12 * want.amax().max(1.0));
    }
}

/// The Khorrami loop (arm + InnerLoop + reference, `scenarios/khorrami-fig3-inner.ssd`)
/// linearised as a system through its connections, at rest at the final configuration, from
/// the outer-loop input w to the relative tip velocity: the outer-loop design's own analytic
/// linearisation (`fmu_controller::lq::linearise`, Eqs. 39-43) to 1e-8.
#[test]
fn the_khorrami_loop_linearised_through_its_connections_is_the_designs() {
    use flexarm_master::system::Coupling;
    use flexarm_master::{RunOptions, System};
    use fmu_controller::lq::{linearise, Scaling};

    let theta_f = [30f64.to_radians(), 30f64.to_radians()];
    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/khorrami-fig3-inner.ssd");
    let mut sys = System::from_file_coupled(&ssd, Coupling::Continuous).unwrap();
    let mut overrides = Vec::new();
    for (i, t) in theta_f.iter().enumerate() {
        overrides.push((format!("arm.joint[{}].angle", i + 1), ParamValue::Real(*t)));
        overrides.push((
            format!("reference.joint[{}].start", i + 1),
            ParamValue::Real(*t),
        ));
    }
    let run = RunOptions {
        overrides,
        quiet: true,
        ..RunOptions::default()
    };
    let inputs = [
        "controller.joint[1].w".to_string(),
        "controller.joint[2].w".to_string(),
    ];
    let outputs = ["arm.link[2].tip.deflectionRate".to_string()];
    let lin = sys
        .linearize(&run, 0.0, (Some(&inputs), Some(&outputs)), false)
        .unwrap();

    let plant = ArmConfig::preset("KhorramiZhengArm").unwrap().params();
    let nominal = plant.rigid();
    let design = linearise(
        &plant,
        &nominal,
        &[100.0, 100.0],
        &[20.0, 20.0],
        &theta_f,
        Scaling::Consistent,
        &[0.0, 0.0],
    )
    .unwrap();
    for (name, ours, theirs) in [
        ("A", &lin.a, &design.a),
        ("B", &lin.b, &design.b),
        ("C", &lin.c, &design.c),
    ] {
        assert_eq!(ours.shape(), theirs.shape(), "{name}");
        let rel = (ours - theirs).amax() / theirs.amax();
        assert!(
            rel <= 1e-8,
            "{name}: the system's and the design's linearisations differ by {rel:e}"
        );
    }
    assert!(
        lin.d.amax() == 0.0,
        "no feedthrough from w to the tip velocity"
    );
}
