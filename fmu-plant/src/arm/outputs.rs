//! What the arm's outputs read from its state: kinematics (tips, deflections, centre lines),
//! the tip's acceleration, energies, the gravitational potential, root bending moments.

use super::*;

impl Arm {
    /// Tip positions and deflections.
    pub fn kinematics(&self, q: &DVector<f64>, qd: &DVector<f64>) -> Kinematics {
        let (tips, deflection) = self.kinematics_of(q.as_slice(), qd.as_slice());
        Kinematics { tips, deflection }
    }

    /// [`Arm::kinematics`] in any scalar: each link's tip in the base frame, and its tip
    /// deflection `w_i(L_i)` with its rate (0 for rigid links).
    #[allow(clippy::type_complexity)]
    pub fn kinematics_of<T: Real>(&self, q: &[T], qd: &[T]) -> (Vec<(T, T)>, Vec<(T, T)>) {
        let mut tips = Vec::with_capacity(self.links.len());
        let mut deflection = Vec::with_capacity(self.links.len());
        self.each_tip(q, qd, |_, tip, w| {
            tips.push(tip);
            deflection.push(w);
        });
        (tips, deflection)
    }

    /// Calls `f(i, tip, (w, w'))` for every link `i`, proximal first, with what
    /// [`Arm::kinematics_of`] gives for it, allocating nothing (an FMU's outputs read this on
    /// every step).
    pub fn each_tip<T: Real>(&self, q: &[T], qd: &[T], mut f: impl FnMut(usize, (T, T), (T, T))) {
        let zero = T::from_f64(0.0);
        let mut phi = zero;
        let (mut x, mut y) = (zero, zero);
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let (mut wl, mut wld, mut sl) = (zero, zero, zero);
            if let Some(md) = &link.modes {
                let d = link.offset..link.offset + link.mode_count();
                wl = dot_c(md.tip.as_slice(), &q[d.clone()]);
                wld = dot_c(md.tip.as_slice(), &qd[d.clone()]);
                sl = dot_c(md.tip_slope.as_slice(), &q[d]);
            }
            let (s, c) = phi.sincos();
            let l = self.tip_abscissa(i, q);
            x += c * l - s * wl;
            y += s * l + c * wl;
            f(i, (x, y), (wl, wld));
            phi += sl;
        }
    }

    /// The abscissa of link `i`'s tip in its frame: its length, less the foreshortening
    /// `-u(L)` with geometric stiffening.
    pub(super) fn tip_abscissa<T: Real>(&self, i: usize, q: &[T]) -> T {
        let link = &self.links[i];
        let l = T::from_f64(link.params.length);
        match &self.foreshortening {
            None => l,
            Some(fs) => fs.tip_shortening(i, &q[link.offset..link.offset + link.mode_count()]) + l,
        }
    }

    /// Points along every link's deformed centre line at configuration `q`, `points + 1` per
    /// link from its base to its tip (base frame): each link's deflection from its mode
    /// shapes, `w(x) = sum_j phi_j(x) delta_j`, scaled by `exaggerate` (1 for the true shape).
    /// The last point of each link is its tip as [`Arm::kinematics`] gives it.
    pub fn centre_lines(
        &self,
        q: &DVector<f64>,
        points: usize,
        exaggerate: f64,
    ) -> Vec<Vec<(f64, f64)>> {
        let mut phi = 0.0;
        let (mut x0, mut y0) = (0.0, 0.0);
        let mut out = Vec::with_capacity(self.links.len());
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let l = link.params.length;
            let (c, s) = (cos(phi), sin(phi));
            let deflection = |x: f64| -> (f64, f64) {
                match &link.modes {
                    Some(md) => md
                        .shapes
                        .iter()
                        .enumerate()
                        .map(|(j, shape)| {
                            let (w, w1, _) = shape.eval(x);
                            (w * q[link.offset + j], w1 * q[link.offset + j])
                        })
                        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1)),
                    None => (0.0, 0.0),
                }
            };
            let d: Vec<f64> = q.as_slice()[link.offset..link.offset + link.mode_count()]
                .iter()
                .map(|x| exaggerate * x)
                .collect();
            let line: Vec<(f64, f64)> = (0..=points)
                .map(|k| {
                    let mut x = l * k as f64 / points.max(1) as f64;
                    let w = exaggerate * deflection(x).0;
                    if let Some(fs) = &self.foreshortening {
                        x += fs.shortening_at(link, i, x, &d);
                    }
                    (x0 + c * x - s * w, y0 + s * x + c * w)
                })
                .collect();
            let (tx, ty) = *line.last().expect("points + 1 >= 1");
            (x0, y0) = (tx, ty);
            phi += exaggerate * deflection(l).1;
            out.push(line);
        }
        out
    }

    /// What an accelerometer at the last tip reads, in the tip's own frame (tangential,
    /// normal): the tip's acceleration less gravity (the specific force; without gravity,
    /// the acceleration). Uses the Jacobian left in
    /// `ws` by the last `mass_and_bias`, so call it after `accelerations` at the same state.
    pub fn tip_acceleration(&self, qdd: &DVector<f64>, ws: &Workspace) -> (f64, f64) {
        self.tip_acceleration_of(qdd.as_slice(), ws)
    }

    /// [`Arm::tip_acceleration`] in any scalar.
    pub fn tip_acceleration_of<T: Real>(&self, qdd: &[T], ws: &Workspace<T>) -> (T, T) {
        let t = &ws.tip;
        let mut a0 = dot(t.j0.as_slice(), qdd) + t.a0;
        let mut a1 = dot(t.j1.as_slice(), qdd) + t.a1;
        if self.gravity.is_some() {
            a0 -= t.g.0;
            a1 -= t.g.1;
        }
        let (s, c) = t.slope.sincos();
        (c * a0 + s * a1, c * a1 - s * a0)
    }

    /// Kinetic energy `q' B q' / 2` (needs [`Workspace::mass_matrix`] at this q) and potential energy: elastic
    /// `delta' K delta / 2` plus [`Arm::gravity_potential`]. Its products go to the
    /// workspace's scratch (an output read allocates nothing); `ws.b` and the tip are kept.
    pub fn energies(&self, q: &DVector<f64>, qd: &DVector<f64>, ws: &mut Workspace) -> (f64, f64) {
        self.energies_of(q.as_slice(), qd.as_slice(), ws)
    }

    /// [`Arm::energies`] in any scalar.
    pub fn energies_of<T: Real>(&self, q: &[T], qd: &[T], ws: &mut Workspace<T>) -> (T, T) {
        let n = self.ndof;
        let zero = T::from_f64(0.0);
        // An output evaluation has just filled B (the caller's contract): a stale one would
        // give a wrong energy silently.
        assert!(
            ws.mass_matrix().is_some(),
            "energies need B at this q: evaluate the arm (first_order, mass_and_bias) first"
        );
        let b = ws.b.as_slice(); // column-major
        let bqd = &mut ws.z.as_mut_slice()[..n];
        for (r, x) in bqd.iter_mut().enumerate() {
            *x = (0..n).map(|c| b[c * n + r] * qd[c]).sum();
        }
        let kinetic = dot(qd, bqd) * 0.5;
        let (f, still) = (
            &mut ws.a.as_mut_slice()[..n],
            &mut ws.jo0.as_mut_slice()[..n],
        );
        still.fill(zero);
        self.elastic_into(q, still, f);
        let mut potential = dot(q, f) * 0.5 + self.gravity_potential_of(q);
        if let Some(fs) = &self.foreshortening {
            for (i, link) in self.links.iter().enumerate() {
                let d = &q[link.offset..link.offset + link.mode_count()];
                potential += fs.curvature_energy(i, d);
            }
        }
        (kinetic, potential)
    }

    /// Gravitational potential energy `-g . sum int p dm`, zero with every mass at the base's
    /// height: link masses with their deflection, hub masses at the joints, the payload.
    pub fn gravity_potential(&self, q: &DVector<f64>) -> f64 {
        self.gravity_potential_of(q.as_slice())
    }

    /// [`Arm::gravity_potential`] in any scalar.
    pub fn gravity_potential_of<T: Real>(&self, q: &[T]) -> T {
        let zero = T::from_f64(0.0);
        let Some(g) = self.gravity else {
            return zero;
        };
        let mut phi = zero;
        let (mut x, mut y) = (zero, zero);
        let mut moment = (zero, zero); // sum of m p over every mass
        for (i, link) in self.links.iter().enumerate() {
            phi += q[i];
            let (mut cd, mut wl, mut sl) = (zero, zero, zero);
            if let Some(md) = &link.modes {
                let d = &q[link.offset..link.offset + link.mode_count()];
                cd = dot_c(md.c.as_slice(), d);
                wl = dot_c(md.tip.as_slice(), d);
                sl = dot_c(md.tip_slope.as_slice(), d);
            }
            let (s, c) = phi.sincos();
            // int p dm = m p_o + R(phi) (s1 + int rho u dx, int rho w dx)
            let s1 = match &self.foreshortening {
                None => T::from_f64(link.s1),
                Some(fs) => {
                    fs.mass_shortening(i, &q[link.offset..link.offset + link.mode_count()])
                        + link.s1
                }
            };
            moment.0 += x * link.mass + c * s1 - s * cd;
            moment.1 += y * link.mass + s * s1 + c * cd;
            let l = self.tip_abscissa(i, q);
            x += c * l - s * wl;
            y += s * l + c * wl;
            let tip_mass = match self.hubs.get(i + 1) {
                Some(hub) => hub.mass,
                None => self.payload.mass,
            };
            moment.0 += x * tip_mass;
            moment.1 += y * tip_mass;
            phi += sl;
        }
        -(moment.0 * g[0] + moment.1 * g[1])
    }

    /// The bending moment at the root (clamp) of every link, `EI w''(0)` [N.m] (0 for a
    /// rigid link): what a strain gauge there measures. Positive when the link bends towards
    /// its frame's +y side.
    pub fn root_moments(&self, q: &DVector<f64>) -> Vec<f64> {
        self.root_moments_of(q.as_slice())
    }

    /// [`Arm::root_moments`] in any scalar.
    pub fn root_moments_of<T: Real>(&self, q: &[T]) -> Vec<T> {
        (0..self.links.len())
            .map(|i| self.root_moment_of(q, i))
            .collect()
    }

    /// Link `i`'s root bending moment ([`Arm::root_moments`]).
    pub fn root_moment_of<T: Real>(&self, q: &[T], i: usize) -> T {
        let link = &self.links[i];
        let d = &q[link.offset..link.offset + link.mode_count()];
        dot_c(link.root_moment.as_slice(), d)
    }
}
