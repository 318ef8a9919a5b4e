//! The outer-loop design of Khorrami & Zheng (Eqs. 39-47): linearise plant + inner loop about
//! the final configuration, then find a stationary point of the output-feedback LQ cost
//! `J = 1/2 int z'Qz + w'Rw dt` over static gains `w = K y`.

use fmu_plant::arm::{Arm, ArmParams, Workspace};
use nalgebra::{DMatrix, DVector};

/// `z' = A z + B w`, `y = C z` with `z = (q - q_f, q')`.
#[derive(Clone, Debug)]
pub struct Linearised {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

/// How the inner loop scales joint 1's torque (Khorrami Eq. 22; docs/controllers.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scaling {
    /// `u = D v + h` in SI, as Eqs. 24 and 26 require.
    Consistent,
    /// Eq. 22 as printed: joint 1's torque multiplied by `rho_2 / rho_1`.
    Printed,
}

/// What the outer loop measures (the printed `C_1` of Eq. 38 is garbled): the last link's tip
/// velocity `alpha'(L_N)` relative to its base frame, plus joint-rate terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// `alpha'(L_N)`.
    Relative,
    /// `L_N theta_N' + alpha'(L_N)`: the tip velocity relative to the previous link.
    JointPlusDeflection,
    /// `L_N (theta_1' + ... + theta_N') + alpha'(L_N)`.
    LinkPlusDeflection,
    /// The absolute tip velocity normal to the last link at `theta_f`:
    /// `sum_i (sum_{k>=i} L_k cos(theta_f,i+1 + ... + theta_f,k)) theta_i' + alpha'(L_N)`.
    AbsoluteTipVelocity,
}

impl Output {
    /// The weights of the joint rates in y, for the arm `plant` linearised at `theta_f`.
    pub fn rate_weights(self, plant: &ArmParams, theta_f: &[f64]) -> Vec<f64> {
        let n = plant.links.len();
        let len: Vec<f64> = plant.links.iter().map(|l| l.length).collect();
        match self {
            Output::Relative => vec![0.0; n],
            Output::JointPlusDeflection => {
                let mut w = vec![0.0; n];
                w[n - 1] = len[n - 1];
                w
            }
            Output::LinkPlusDeflection => vec![len[n - 1]; n],
            Output::AbsoluteTipVelocity => (0..n)
                .map(|i| {
                    // Joint i moves link k's far end by L_k, projected on the last link's
                    // normal through the relative angle between link k and the last link.
                    (i..n)
                        .map(|k| {
                            let rel: f64 = theta_f[k + 1..].iter().sum();
                            len[k] * rel.cos()
                        })
                        .sum()
                })
                .collect(),
        }
    }
}

/// Linearises the plant `plant` under the inner loop (computed torque of `nominal`, the rigid
/// nominal arm, gains `k1`, `k2`, joint 1's torque scaled per `scaling`) about rest at
/// `theta_f` with no deflection (Eqs. 39-43). The output is the last link's tip velocity
/// relative to its base frame plus `rate_weights[i]` times joint i's rate (Eq. 38).
pub fn linearise(
    plant: &ArmParams,
    nominal: &ArmParams,
    k1: &[f64],
    k2: &[f64],
    theta_f: &[f64],
    scaling: Scaling,
    rate_weights: &[f64],
) -> Result<Linearised, String> {
    let arm = Arm::new(plant)?;
    let rigid = Arm::new(nominal)?;
    let (nj, n) = (arm.joints(), arm.ndof());
    if rigid.ndof() != nj
        || k1.len() != nj
        || k2.len() != nj
        || theta_f.len() != nj
        || rate_weights.len() != nj
    {
        return Err(format!(
            "the design needs {nj} joints everywhere (nominal arm rigid, gains, final angles)"
        ));
    }
    let mut q = DVector::zeros(n);
    q.rows_mut(0, nj).copy_from_slice(theta_f);
    let zero = DVector::zeros(n);
    let mut ws = Workspace::new(&arm);
    arm.mass_and_bias(q.as_slice(), zero.as_slice(), &mut ws);
    let m = ws.mass_matrix().expect("just evaluated").clone();
    let chol = m.cholesky().ok_or("B(q_f) is not positive definite")?;
    let (k, d) = arm.stiffness_and_damping();
    // Inner-loop inertia D(theta_f) of the rigid nominal model.
    let mut rws = Workspace::new(&rigid);
    let qr = DVector::from_column_slice(theta_f);
    rigid.mass_and_bias(qr.as_slice(), DVector::zeros(nj).as_slice(), &mut rws);
    let mut dn = rws.mass_matrix().expect("just evaluated").clone();
    if scaling == Scaling::Printed {
        if nj != 2 {
            return Err("the printed scaling of Eq. 22 is defined for two links only".into());
        }
        // The applied torque is S D v with S = diag(rho_2 / rho_1, 1), as InnerLoop applies it.
        let rho = nominal.links[1].mass_per_length / nominal.links[0].mass_per_length;
        for c in 0..nj {
            dn[(0, c)] *= rho;
        }
    }
    // [I; 0] D K1 and [I; 0] D K2 as n x n blocks acting on (theta - theta_f) and theta'.
    let mut bdk1 = DMatrix::zeros(n, n);
    let mut bdk2 = DMatrix::zeros(n, n);
    bdk1.view_mut((0, 0), (nj, nj))
        .copy_from(&(&dn * DMatrix::from_diagonal(&DVector::from_column_slice(k1))));
    bdk2.view_mut((0, 0), (nj, nj))
        .copy_from(&(&dn * DMatrix::from_diagonal(&DVector::from_column_slice(k2))));
    let mut bd = DMatrix::zeros(n, nj);
    bd.view_mut((0, 0), (nj, nj)).copy_from(&dn);
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-chol.solve(&(k + bdk1))));
    a.view_mut((n, n), (n, n))
        .copy_from(&(-chol.solve(&(d + bdk2))));
    let mut b = DMatrix::zeros(2 * n, nj);
    b.view_mut((n, 0), (n, nj)).copy_from(&chol.solve(&bd));
    let mut c = DMatrix::zeros(1, 2 * n);
    let last = arm.links.last().expect("an arm has links");
    if let Some(md) = &last.modes {
        for (j, phi) in md.tip.iter().enumerate() {
            c[(0, n + last.offset + j)] = *phi;
        }
    }
    for (i, w) in rate_weights.iter().enumerate() {
        c[(0, n + i)] += w;
    }
    Ok(Linearised { a, b, c })
}

/// Solves `A X + X A' + Q = 0` (Kronecker form; the systems here have at most a few dozen
/// states).
pub fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let big = eye.kronecker(a) + a.kronecker(&eye);
    let rhs = -DVector::from_column_slice(q.as_slice());
    let x = big
        .lu()
        .solve(&rhs)
        .ok_or("the Lyapunov equation is singular (closed loop not stable?)")?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Ok((&x + x.transpose()) * 0.5)
}

/// Largest real part of the eigenvalues.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Cost, `P`, `L` and the gradient (Eq. 46b) at gain `k`.
pub struct Evaluation {
    pub cost: f64,
    pub p: DMatrix<f64>,
    pub l: DMatrix<f64>,
    pub gradient: DMatrix<f64>,
}

pub struct Problem<'a> {
    pub sys: &'a Linearised,
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
    pub x0: DMatrix<f64>,
}

impl Problem<'_> {
    pub fn closed_loop(&self, k: &DMatrix<f64>) -> DMatrix<f64> {
        &self.sys.a + &self.sys.b * k * &self.sys.c
    }

    /// Eqs. 46-47 at `k`; `None` when the closed loop is not stable (J infinite).
    pub fn evaluate(&self, k: &DMatrix<f64>) -> Option<Evaluation> {
        let ac = self.closed_loop(k);
        if spectral_abscissa(&ac) >= 0.0 {
            return None;
        }
        let c = &self.sys.c;
        let qbar = &self.q + c.transpose() * k.transpose() * &self.r * k * c;
        let p = lyapunov(&ac.transpose(), &qbar).ok()?;
        let l = lyapunov(&ac, &self.x0).ok()?;
        let cost = 0.5 * (&p * &self.x0).trace();
        let clc = c * &l * c.transpose();
        let gradient = self.sys.b.transpose() * &p * &l * c.transpose() + &self.r * k * clc;
        Some(Evaluation {
            cost,
            p,
            l,
            gradient,
        })
    }
}

/// The result of [`design`].
pub struct Design {
    pub k: DMatrix<f64>,
    pub cost: f64,
    pub gradient_norm: f64,
    pub iterations: usize,
    pub eigenvalues: Vec<(f64, f64)>,
    pub converged: bool,
}

/// Finds a stationary point of J from the stabilising gain `k0`: descent along the
/// Moerder-Calise direction `K* - K`, `K* = -R^-1 B' P L C' (C L C')^-1` (a descent
/// direction: `<grad, K* - K> = -tr(CLC' dK' R dK) < 0`), with backtracking that keeps the
/// closed loop stable and J decreasing. Stops when the gradient (Eq. 46b) vanishes to `tol`
/// relative to its value at `k0`, or when no step decreases J any more (`converged` then
/// says whether the gradient test was met).
pub fn design(
    problem: &Problem,
    k0: DMatrix<f64>,
    tol: f64,
    max_iterations: usize,
) -> Result<Design, String> {
    let mut k = k0;
    let mut ev = problem
        .evaluate(&k)
        .ok_or("the initial gain does not stabilise the loop")?;
    let g0 = ev.gradient.norm().max(f64::MIN_POSITIVE);
    let mut iterations = 0;
    let r_inv = problem.r.clone().try_inverse().ok_or("R is singular")?;
    while ev.gradient.norm() > tol * g0 && iterations < max_iterations {
        iterations += 1;
        let c = &problem.sys.c;
        let clc = c * &ev.l * c.transpose();
        let clc_inv = clc.try_inverse().ok_or("C L C' is singular")?;
        let k_star = -&r_inv * problem.sys.b.transpose() * &ev.p * &ev.l * c.transpose() * clc_inv;
        let dk = k_star - &k;
        let slope = (ev.gradient.transpose() * &dk).trace();
        let mut alpha = 1.0;
        let mut accepted = false;
        while alpha > 1e-12 {
            let trial = &k + &dk * alpha;
            if let Some(e) = problem.evaluate(&trial) {
                // Armijo on J; near the optimum J's decrease falls below its own rounding
                // (1e-12 relative), where a smaller gradient is the only measurable progress.
                let sufficient = e.cost <= ev.cost + 1e-4 * alpha * slope;
                let at_rounding = (ev.cost - e.cost).abs() <= 1e-12 * ev.cost.abs()
                    && e.gradient.norm() < ev.gradient.norm();
                if sufficient || at_rounding {
                    k = trial;
                    ev = e;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            // J no longer decreases measurably: the cost's own rounding is reached.
            break;
        }
    }
    let eigenvalues = problem
        .closed_loop(&k)
        .complex_eigenvalues()
        .iter()
        .map(|e| (e.re, e.im))
        .collect();
    Ok(Design {
        converged: ev.gradient.norm() <= tol * g0,
        gradient_norm: ev.gradient.norm(),
        cost: ev.cost,
        k,
        iterations,
        eigenvalues,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_plant::config::ArmConfig;

    fn khorrami() -> (ArmParams, ArmParams) {
        let plant = ArmConfig::preset("KhorramiZhengArm").unwrap().params();
        let nominal = plant.rigid();
        (plant, nominal)
    }

    #[test]
    fn lyapunov_solution_satisfies_the_equation() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.0, -0.5, -3.0, 1.0, 0.0, 0.2, -0.7]);
        let q = DMatrix::from_row_slice(3, 3, &[2.0, 0.1, 0.0, 0.1, 1.0, 0.3, 0.0, 0.3, 1.5]);
        let x = lyapunov(&a, &q).unwrap();
        assert!((&a * &x + &x * a.transpose() + &q).abs().max() < 1e-12);
    }

    #[test]
    fn design_finds_a_stationary_minimum() {
        let (plant, nominal) = khorrami();
        let th = [30f64.to_radians(); 2];
        let sys = linearise(
            &plant,
            &nominal,
            &[100.0; 2],
            &[20.0; 2],
            &th,
            Scaling::Consistent,
            &[0.0; 2],
        )
        .unwrap();
        let q = DMatrix::from_diagonal(&DVector::from_vec(vec![
            0.1, 0.1, 1.0, 1.0, 0.1, 0.1, 1.0, 1.0,
        ]));
        let r = DMatrix::from_diagonal(&DVector::from_vec(vec![0.01, 0.0001]));
        let problem = Problem {
            sys: &sys,
            q,
            r,
            x0: DMatrix::identity(8, 8),
        };
        // The same iteration cap as the shipped design (scenarios.rs): the descent is slow on
        // this flat cost surface and its iteration count moves with the last bits of the model.
        let d = design(&problem, DMatrix::zeros(2, 1), 1e-6, 2000).unwrap();
        assert!(d.converged, "gradient {}", d.gradient_norm);
        assert!(d.eigenvalues.iter().all(|(re, _)| *re < 0.0));
        // An independent check: J by finite differences is stationary and minimal at K.
        let j = |k: &DMatrix<f64>| problem.evaluate(k).unwrap().cost;
        for i in 0..2 {
            let e = 1e-4 * (1.0 + d.k[(i, 0)].abs());
            let mut kp = d.k.clone();
            kp[(i, 0)] += e;
            let mut km = d.k.clone();
            km[(i, 0)] -= e;
            let (jp, jm) = (j(&kp), j(&km));
            assert!(jp >= d.cost && jm >= d.cost, "not a minimum along K[{i}]");
            assert!(
                ((jp - jm) / (2.0 * e)).abs() < 1e-5 * d.cost,
                "finite-difference gradient {}",
                (jp - jm) / (2.0 * e)
            );
        }
        // ... and the analytic gradient matches finite differences away from the optimum.
        let k = DMatrix::from_column_slice(2, 1, &[-0.01, -1.0]);
        let g = problem.evaluate(&k).unwrap().gradient;
        for i in 0..2 {
            // Central differences: the step balances truncation (~e^2) against the rounding
            // of J, which the stiff closed loop (eigenvalues from -4e3 to -2) amplifies (~1/e).
            let e = 1e-4;
            let mut kp = k.clone();
            kp[(i, 0)] += e;
            let mut km = k.clone();
            km[(i, 0)] -= e;
            let fd = (j(&kp) - j(&km)) / (2.0 * e);
            assert!(
                (fd - g[(i, 0)]).abs() < 1e-5 * (1.0 + fd.abs()),
                "dJ/dK[{i}]: {fd} vs {}",
                g[(i, 0)]
            );
        }
    }
}
