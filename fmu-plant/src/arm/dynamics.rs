//! The arm's dynamics: `B(q)` and `h(q, q')` (one walk down the chain, `walk.rs`), the
//! elastic forces, the accelerations, the inversion torque of the model-based controllers,
//! joint friction and the first-order right-hand side every integration evaluates.

use super::walk::{Elastic, Frame, Walk};
use super::*;

impl Arm {
    pub(super) fn mass_and_bias_in<T: Real, S: Shape>(
        &self,
        s: S,
        q: &[T],
        qd: &[T],
        ws: &mut Workspace<T>,
    ) {
        if let Some(fs) = &self.foreshortening {
            fs.mass_and_bias(self, q, qd, ws);
            return;
        }
        let n = s.n();
        let (q, qd) = (&q[..n], &qd[..n]);
        let Workspace {
            b,
            h,
            tip,
            a,
            jo0,
            jo1,
            mdel,
            everything,
            ..
        } = ws;
        let everything = *everything;
        // Sliced to the size, so that the compiler sees every index in range.
        let f = Frame {
            b: &mut b.as_mut_slice()[..n * n], // column-major; the lower triangle until the end
            h: &mut h.as_mut_slice()[..n],
            a: &mut a.as_mut_slice()[..n],
            jo0: &mut jo0.as_mut_slice()[..n],
            jo1: &mut jo1.as_mut_slice()[..n],
            n,
            al0: T::from_f64(0.0),
            al1: T::from_f64(0.0),
        };
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        f.b.fill(zero);
        f.h.fill(zero);
        // a: gradient of the current frame's absolute angle with respect to q (constant).
        f.a.fill(zero);
        f.a[0] = one;
        // Jacobian rows of the frame origin, and its velocity-product acceleration, both
        // expressed in the current frame.
        f.jo0.fill(zero);
        f.jo1.fill(zero);
        let mut walk = Walk {
            arm: self,
            s,
            f,
            tip,
            mdel: mdel.as_mut_slice(),
            q,
            qd,
            everything,
        };
        s.each_link(&mut walk);
        if !everything {
            return;
        }
        // B is symmetric: mirror the lower triangle.
        let b = walk.f.b;
        for c in 0..n {
            for r in c + 1..n {
                b[r * n + c] = b[c * n + r];
            }
        }
    }

    /// Elastic plus damping generalised forces `[0; K delta + D delta']`.
    pub fn elastic_forces(&self, q: &DVector<f64>, qd: &DVector<f64>, out: &mut DVector<f64>) {
        self.elastic_into(q.as_slice(), qd.as_slice(), out.as_mut_slice());
    }

    pub(super) fn elastic_in<T: Real, S: Shape>(&self, s: S, q: &[T], qd: &[T], out: &mut [T]) {
        let out = &mut out[..s.n()];
        out.fill(T::from_f64(0.0));
        s.each_link(&mut Elastic {
            arm: self,
            s,
            q,
            qd,
            out,
        });
    }

    pub(super) fn accelerations_in<T: Real, S: Shape>(
        &self,
        s: S,
        q: &[T],
        qd: &[T],
        u: &[T],
        ws: &mut Workspace<T>,
        out: &mut [T],
    ) -> Result<(), String> {
        let n = s.n();
        self.mass_and_bias_in(s, q, qd, ws);
        self.elastic_in(s, q, qd, out);
        let (out, h) = (&mut out[..n], &ws.h.as_slice()[..n]);
        for k in 0..n {
            out[k] = u.get(k).copied().unwrap_or(T::from_f64(0.0)) - (out[k] + h[k]);
        }
        if ws.everything {
            ws.l.as_mut_slice()[..n * n].copy_from_slice(&ws.b.as_slice()[..n * n]);
        } else {
            // A step reads B no more: it is factored where it stands (the buffers trade places).
            std::mem::swap(&mut ws.l, &mut ws.b);
        }
        let l = &mut ws.l.as_mut_slice()[..n * n];
        if !ldlt_in_place(l, n) {
            let q: Vec<f64> = q.iter().map(|x| x.re()).collect();
            return Err(format!(
                "the inertia matrix B(q) is not positive definite at q = {q:?}"
            ));
        }
        ldlt_solve(l, n, out);
        Ok(())
    }

    /// Solves `B x = rhs` in place with the factors of B that the last
    /// [`Arm::accelerations`] on `ws` left (at the same `q`).
    pub fn solve_factored<T: Real>(&self, ws: &Workspace<T>, rhs: &mut [T]) {
        ldlt_solve(ws.l.as_slice(), self.ndof, rhs);
    }

    /// Stiffness and damping matrices over all of q (zero rows and columns for the joints).
    pub fn stiffness_and_damping(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.ndof;
        let mut k = DMatrix::zeros(n, n);
        let mut d = DMatrix::zeros(n, n);
        for link in &self.links {
            if let Some(md) = &link.modes {
                let (o, mu) = (link.offset, link.mode_count());
                k.view_mut((o, o), (mu, mu)).copy_from(&md.stiffness);
                d.view_mut((o, o), (mu, mu)).set_diagonal(&link.damping);
            }
        }
        (k, d)
    }

    pub(super) fn inversion_torque_in<T: Real, S: Shape>(
        &self,
        s: S,
        q: &[T],
        qd: &[T],
        a: &[T],
        ws: &mut Workspace<T>,
        u: &mut [T],
    ) -> Result<(), String> {
        let (n, nj) = (s.n(), s.links());
        let m = n - nj;
        let a = &a[..nj];
        self.mass_and_bias_in(s, q, qd, ws);
        let b = &ws.b.as_slice()[..n * n]; // column-major: B[r, c] = b[c n + r]
        let h = &ws.h.as_slice()[..n];
        let z = &mut ws.z.as_mut_slice()[..n];
        self.elastic_in(s, q, qd, z);
        for r in nj..n {
            z[r] += h[r] + (0..nj).map(|k| b[k * n + r] * a[k]).sum::<T>();
        }
        let y = &mut z[nj..];
        if m > 0 {
            let l = &mut ws.l.as_mut_slice()[..m * m];
            for c in 0..m {
                l[c * m..(c + 1) * m].copy_from_slice(&b[(nj + c) * n + nj..(nj + c + 1) * n]);
            }
            if !ldlt_in_place(l, m) {
                let q: Vec<f64> = q.iter().map(|x| x.re()).collect();
                return Err(format!("B_dd is not positive definite at q = {q:?}"));
            }
            ldlt_solve(l, m, y);
        }
        // B's lower triangle only (what a step fills): B[i, k] = b[min n + max].
        for (i, ui) in u.iter_mut().enumerate().take(nj) {
            let btt_a: T = (0..nj).map(|k| b[k.min(i) * n + k.max(i)] * a[k]).sum();
            let btd_y: T = y
                .iter()
                .enumerate()
                .map(|(r, yr)| b[i * n + nj + r] * *yr)
                .sum();
            *ui = btt_a + h[i] - btd_y;
        }
        Ok(())
    }

    /// The Schur complement `B_tt - B_td B_dd^-1 B_td'` (joints x joints, column-major) at the
    /// state of the last [`Arm::inversion_torque`] on `ws`, from the factors it left there:
    /// the inertia the joints feel through the flexible links (De Luca Eqs. 35-36).
    pub fn schur_factored<T: Real>(&self, ws: &Workspace<T>) -> Vec<T> {
        let (n, nj) = (self.ndof, self.joints());
        let m = n - nj;
        // B's lower triangle only, as the inversion leaves it: B[r, c] = b[min n + max].
        let b = ws.b.as_slice();
        let lower = |r: usize, c: usize| b[r.min(c) * n + r.max(c)];
        let mut s: Vec<T> = (0..nj * nj).map(|k| lower(k % nj, k / nj)).collect();
        if m == 0 {
            return s;
        }
        let l = &ws.l.as_slice()[..m * m];
        for c in 0..nj {
            // x = B_dd^-1 (B_td')[:, c]: rows nj.. of column c of B.
            let mut x: Vec<T> = b[c * n + nj..(c + 1) * n].to_vec();
            ldlt_solve(l, m, &mut x);
            for i in 0..nj {
                let btd_x: T = x
                    .iter()
                    .enumerate()
                    .map(|(r, xr)| lower(i, nj + r) * *xr)
                    .sum();
                s[c * nj + i] -= btd_x;
            }
        }
        s
    }

    /// Joint-space inversion (De Luca & Siciliano Eq. 19, clamped case): the torque that gives
    /// joint accelerations `a` at state `(q, q')`,
    /// `u = (B_tt - B_td B_dd^-1 B_td') a + h_t - B_td B_dd^-1 (h_d + K delta + D delta')`,
    /// and the matrix `B_tt - B_td B_dd^-1 B_td'` (the Schur complement, Eqs. 35-36).
    /// For a rigid arm this is the computed torque `B a + h`.
    pub fn inversion(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        a: &[f64],
        ws: &mut Workspace,
    ) -> Result<(DVector<f64>, DMatrix<f64>), String> {
        let nj = self.joints();
        let m = self.ndof - nj;
        self.mass_and_bias(q.as_slice(), qd.as_slice(), ws);
        let a = DVector::from_column_slice(a);
        let b = &ws.b;
        let btt = b.view((0, 0), (nj, nj)).into_owned();
        let h_t = ws.h.rows(0, nj).into_owned();
        if m == 0 {
            return Ok((&btt * a + h_t, btt));
        }
        let mut n_d = DVector::zeros(self.ndof);
        self.elastic_forces(q, qd, &mut n_d);
        let n_d = n_d.rows(nj, m) + ws.h.rows(nj, m);
        let btd = b.view((0, nj), (nj, m)).into_owned();
        let chol = b
            .view((nj, nj), (m, m))
            .into_owned()
            .cholesky()
            .ok_or_else(|| format!("B_dd is not positive definite at q = {:?}", q.as_slice()))?;
        let x = chol.solve(&btd.transpose());
        let y = chol.solve(&n_d);
        let schur = btt - &btd * x;
        let u = &schur * a + h_t - btd * y;
        Ok((u, schur))
    }
}

/// Friction at one joint: viscous `b theta'` and Coulomb `F_c tanh(theta' / v_s)`, the sign
/// function smoothed over the velocity scale `v_s` so that the right-hand side stays smooth
/// (explicit and implicit integrators, Model Exchange solvers) where a joint reverses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointFriction {
    pub viscous: f64,
    pub coulomb: f64,
    pub velocity_scale: f64,
}

impl JointFriction {
    /// The friction torque at joint rate `rate`, opposing it.
    pub fn torque<T: Real>(&self, rate: T) -> T {
        let mut t = rate * self.viscous;
        if self.coulomb != 0.0 {
            t += (rate / self.velocity_scale).tanh() * self.coulomb;
        }
        t
    }
}

impl Arm {
    pub(super) fn first_order_in<T: Real, S: Shape>(
        &self,
        s: S,
        y: &[T],
        u: &[T],
        friction: &[JointFriction],
        ws: &mut Workspace<T>,
        dy: &mut [T],
    ) -> Result<(), String> {
        let n = s.n();
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let (dq, dqd) = dy[..2 * n].split_at_mut(n);
        dq.copy_from_slice(qd);
        let mut torque = std::mem::take(&mut ws.torque);
        let u: &[T] = if friction.is_empty() {
            u
        } else {
            for (k, (t, f)) in torque.iter_mut().zip(friction).enumerate() {
                *t = u[k] - f.torque(qd[k]);
            }
            &torque
        };
        let result = self.accelerations_in(s, q, qd, u, ws, dqd);
        ws.torque = torque;
        result
    }
}

/// The arm's equations of motion as a first-order system in `y = (q, q')` with the joint
/// torques held: what every integration of the arm uses (plant FMU, tests, benchmarks).
///
/// `y' = f(y)` of the arm under the joint torques `u`, less joint friction (none when
/// `friction` is empty). Its evaluations are [`Arm::step_derivative`]'s: after one, `ws` holds
/// h and B's factors, but not B itself nor the tip's Jacobian (call [`Arm::mass_and_bias`] or
/// [`Arm::first_order`] for those).
pub struct ArmRhs<'a> {
    pub arm: &'a Arm,
    pub ws: &'a mut Workspace,
    pub u: &'a [f64],
    pub friction: &'a [JointFriction],
}

impl<'a> ArmRhs<'a> {
    /// The arm driven by the joint torques `u`, without joint friction.
    pub fn new(arm: &'a Arm, ws: &'a mut Workspace, u: &'a [f64]) -> Self {
        ArmRhs {
            arm,
            ws,
            u,
            friction: &[],
        }
    }
}

impl ode::Rhs for ArmRhs<'_> {
    type Error = String;
    fn eval(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) -> Result<(), String> {
        let (y, dy) = (y.as_slice(), dy.as_mut_slice());
        self.arm
            .step_derivative(y, self.u, self.friction, self.ws, dy)
            .map_err(|e| format!("at t = {t}: {e}"))
    }

    /// The exact Jacobian for the Rosenbrock methods: one evaluation over dual numbers per
    /// state, seeded along it (forward-mode automatic differentiation).
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Option<Result<(), String>> {
        let m = y.len();
        let mut ws = Workspace::<Dual64>::of(self.arm);
        let u: Vec<Dual64> = self.u.iter().map(|x| Dual64::from_re(*x)).collect();
        let mut yd: Vec<Dual64> = y.iter().map(|x| Dual64::from_re(*x)).collect();
        let mut dy = vec![Dual64::from_re(0.0); m];
        for j in 0..m {
            yd[j].eps = 1.0;
            let r = self
                .arm
                .first_order(&yd, &u, self.friction, &mut ws, &mut dy);
            if let Err(e) = r {
                return Some(Err(format!("at t = {t}: {e}")));
            }
            yd[j].eps = 0.0;
            for (i, d) in dy.iter().enumerate() {
                jac[(i, j)] = d.eps;
            }
        }
        Some(Ok(()))
    }

    /// The torques are held: `f` does not depend on time.
    fn autonomous(&self) -> bool {
        true
    }
}
