//! Geometric stiffening (docs/model-notes.md, "Geometric stiffening"): the bent link's points
//! move towards its base by the foreshortening `u(x) = -1/2 delta' S(x) delta`,
//! `S_jk(x) = int_0^x phi_j' phi_k'`, and that axial displacement enters the *positions*: a
//! point at abscissa x of a stiffened link is at `(x + u(x), w(x))` in its frame, and the next
//! frame sits at `(L + u(L), w(L))`. `B = sum int J' J dm` and `h = sum int J' (J q')_dot dm`
//! are then taken exactly, by quadrature over each link (the integrands are quartic in the
//! deflection: no closed form of a few modal integrals, as the papers' model has). B stays
//! positive definite and the energy is conserved exactly, at any deflection.
//!
//! Every link of an arm with a stiffened link runs this path (an unstiffened one with `u = 0`,
//! which is then the closed form's model by quadrature: tested to 1e-12); an arm without
//! stiffening never reaches it, so the papers' model is untouched.

use super::{tip_load, Arm, Link, Workspace};
use crate::dense::{dot, dot_c};
use crate::modes::{quadrature, LinkModes};
use crate::scalar::Real;

/// The quadrature of every link of an arm with stiffening.
#[derive(Clone, Debug)]
pub(super) struct Foreshortening {
    links: Vec<LinkPoints>,
    /// The largest `3 + modes` of a link: the size of a link's local basis.
    dim: usize,
}

/// One link's quadrature points and what the kinematics read at them.
#[derive(Clone, Debug)]
struct LinkPoints {
    /// `(x, rho w)`: abscissa and mass of each point.
    points: Vec<(f64, f64)>,
    /// `phi_j(x)` at each point, `modes` per point.
    phi: Vec<f64>,
    /// `S(x)` at each point, `modes x modes` per point; empty for a link without stiffening
    /// (`u = 0`).
    s: Vec<f64>,
    /// `S(L)`, empty without stiffening.
    s_tip: Vec<f64>,
    /// `EI w` at each point and `phi_j'(x)`, `phi_j''(x)` (`2 modes` per point; empty without
    /// stiffening): the curvature's second-order term.
    ei_w: Vec<f64>,
    slopes: Vec<f64>,
}

/// `S_jk(x) = int_0^x phi_j'(s) phi_k'(s) ds` (row-major, `modes x modes`).
fn foreshortening_matrix(md: &LinkModes, x: f64) -> Vec<f64> {
    let mu = md.shapes.len();
    let mut s = vec![0.0; mu * mu];
    if x > 0.0 {
        for (xi, w) in quadrature(x, 2 + mu) {
            let d: Vec<f64> = md.shapes.iter().map(|m| m.eval(xi).1).collect();
            for j in 0..mu {
                for k in 0..mu {
                    s[j * mu + k] += w * d[j] * d[k];
                }
            }
        }
    }
    s
}

impl Foreshortening {
    /// The points of every link of `arm`; `stiffened[i]` says whether link i foreshortens.
    pub(super) fn new(arm: &Arm, stiffened: &[bool]) -> Foreshortening {
        let links = arm
            .links
            .iter()
            .zip(stiffened)
            .map(|(link, &on)| {
                let (l, rho, mu) = (
                    link.params.length,
                    link.params.mass_per_length,
                    link.mode_count(),
                );
                let quad = quadrature(l, panels(mu));
                let points: Vec<(f64, f64)> = quad.iter().map(|&(x, w)| (x, rho * w)).collect();
                let (mut phi, mut s, mut s_tip) = (Vec::new(), Vec::new(), Vec::new());
                let (mut ei_w, mut slopes) = (Vec::new(), Vec::new());
                if let Some(md) = &link.modes {
                    for &(x, _) in &quad {
                        let at: Vec<(f64, f64, f64)> =
                            md.shapes.iter().map(|m| m.eval(x)).collect();
                        phi.extend(at.iter().map(|v| v.0));
                        if on {
                            s.extend(foreshortening_matrix(md, x));
                            slopes.extend(at.iter().map(|v| v.1));
                            slopes.extend(at.iter().map(|v| v.2));
                        }
                    }
                    if on {
                        ei_w = quad.iter().map(|&(_, w)| link.params.ei * w).collect();
                        s_tip = foreshortening_matrix(md, l);
                    }
                }
                LinkPoints {
                    points,
                    phi,
                    s,
                    s_tip,
                    ei_w,
                    slopes,
                }
            })
            .collect();
        let dim = 3 + arm.links.iter().map(|l| l.mode_count()).max().unwrap_or(0);
        Foreshortening { links, dim }
    }

    /// Scratch the evaluation needs in the workspace: the local inertia and force, two
    /// coefficient rows, `S delta`, `S delta'`, and the local basis times the inertia.
    pub(super) fn scratch(&self, n: usize) -> usize {
        let d = self.dim;
        d * d + d + 2 * d + 2 * d + d * n
    }

    /// The axial displacement of link `i`'s tip, `u(L) = -1/2 delta' S(L) delta` (zero for a
    /// link without stiffening).
    pub(super) fn tip_shortening<T: Real>(&self, i: usize, d: &[T]) -> T {
        quadratic(&self.links[i].s_tip, d) * -0.5
    }

    /// `u(x)` of link `i` at any abscissa (the drawing of its centre line), in f64.
    pub(super) fn shortening_at(&self, link: &Link, i: usize, x: f64, d: &[f64]) -> f64 {
        match &link.modes {
            Some(md) if !self.links[i].s_tip.is_empty() => {
                quadratic(&foreshortening_matrix(md, x), d) * -0.5
            }
            _ => 0.0,
        }
    }

    /// The strain energy of link `i` beyond `delta' K delta / 2`: the curvature's
    /// second-order term, `1/2 int EI w''^2 w'^2 dx` (zero without stiffening).
    pub(super) fn curvature_energy<T: Real>(&self, i: usize, d: &[T]) -> T {
        let (lp, mu) = (&self.links[i], d.len());
        lp.ei_w
            .iter()
            .enumerate()
            .map(|(k, &ew)| {
                let (d1, d2) = lp.slopes[2 * k * mu..2 * (k + 1) * mu].split_at(mu);
                let c = dot_c(d1, d) * dot_c(d2, d);
                c * c * (0.5 * ew)
            })
            .sum()
    }

    /// `int rho u dx` of link `i`: the first moment its foreshortening takes from the link.
    pub(super) fn mass_shortening<T: Real>(&self, i: usize, d: &[T]) -> T {
        let lp = &self.links[i];
        let mu = d.len();
        if lp.s.is_empty() {
            return T::from_f64(0.0);
        }
        lp.points
            .iter()
            .enumerate()
            .map(|(k, &(_, dm))| quadratic(&lp.s[k * mu * mu..(k + 1) * mu * mu], d) * (-0.5 * dm))
            .sum()
    }

    /// `B(q)` and `h(q, q')` (gravity forces included) into `ws.b` (whole) and `ws.h`, and the
    /// last tip's Jacobian: [`Arm::mass_and_bias`] with the foreshortening in the positions.
    ///
    /// Each link walks its points in its frame's basis `G = (jo0, jo1, a, E)` (the frame
    /// origin's tangential and normal Jacobian rows, the frame angle's gradient, unit rows for
    /// the link's own modal coordinates): a point at `(x + u, w)` has the Jacobian rows
    /// `c0' G`, `c1' G` with `c0 = (1, 0, -w, -S(x) delta)`, `c1 = (0, 1, x + u, phi(x))`, and
    /// the velocity-product acceleration (at q'' = 0, with `al` the origin's)
    /// `(al0 + u'' - 2 Om w' - Om^2 (x + u), al1 + 2 Om u' - Om^2 w)`, where `Om = a . q'`,
    /// `u' = -(S delta) . delta'` and `u'' = -delta' . S delta'` (`delta'` the modal rates). The link's
    /// local inertia `M = sum dm (c0 c0' + c1 c1')` and force `f = sum dm (c0 (acc0 - g0) +
    /// c1 (acc1 - g1))` (gravity `g` in the frame) enter B and h as `G' M G` and `G' f`.
    pub(super) fn mass_and_bias<T: Real>(
        &self,
        arm: &Arm,
        q: &[T],
        qd: &[T],
        ws: &mut Workspace<T>,
    ) {
        let n = arm.ndof;
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        let Workspace {
            b,
            h,
            tip,
            a,
            jo0,
            jo1,
            local,
            ..
        } = ws;
        let (b, h) = (&mut b.as_mut_slice()[..n * n], &mut h.as_mut_slice()[..n]);
        let (a, jo0, jo1) = (
            &mut a.as_mut_slice()[..n],
            &mut jo0.as_mut_slice()[..n],
            &mut jo1.as_mut_slice()[..n],
        );
        b.fill(zero);
        h.fill(zero);
        a.fill(zero);
        a[0] = one;
        jo0.fill(zero);
        jo1.fill(zero);
        let (mut al0, mut al1) = (zero, zero);
        let dmax = self.dim;
        let (m, rest) = local.split_at_mut(dmax * dmax);
        let (f, rest) = rest.split_at_mut(dmax);
        let (c0, rest) = rest.split_at_mut(dmax);
        let (c1, rest) = rest.split_at_mut(dmax);
        let (sd, rest) = rest.split_at_mut(dmax);
        let (sdd, rest) = rest.split_at_mut(dmax);
        let p = &mut rest[..dmax * n];
        let last = arm.links.len() - 1;
        for (i, (link, lp)) in arm.links.iter().zip(&self.links).enumerate() {
            let (off, mu, l) = (link.offset, link.mode_count(), link.params.length);
            let dim = 3 + mu;
            let (d, dd) = (&q[off..off + mu], &qd[off..off + mu]);
            let om = dot(a, qd);
            let om2 = om * om;
            let (g0, g1) = match arm.gravity {
                Some(g) => {
                    let (s, c) = dot(a, q).sincos();
                    (c * g[0] + s * g[1], c * g[1] - s * g[0])
                }
                None => (zero, zero),
            };
            let (m, f) = (&mut m[..dim * dim], &mut f[..dim]);
            m.fill(zero);
            f.fill(zero);
            // A point of mass dm at abscissa x with mode values phi and foreshortening matrix
            // s_x: its kinematics, then its share of M and f. Returns the point's local
            // Jacobian coefficients' (w, x + u, S delta) and acceleration.
            let mut point =
                |x: f64, dm: f64, phi: &[f64], s_x: &[f64], m: &mut [T], f: &mut [T]| {
                    let (w, wd) = (dot_c(phi, d), dot_c(phi, dd));
                    let (mut u, mut ud, mut udd) = (zero, zero, zero);
                    if !s_x.is_empty() {
                        for j in 0..mu {
                            let row = &s_x[j * mu..(j + 1) * mu];
                            sd[j] = dot_c(row, d);
                            sdd[j] = dot_c(row, dd);
                        }
                        u = dot(&sd[..mu], d) * -0.5;
                        ud = -dot(&sd[..mu], dd);
                        udd = -dot(&sdd[..mu], dd);
                    } else {
                        sd[..mu].fill(zero);
                    }
                    let r0 = u + x;
                    let acc0 = al0 + udd - om * 2.0 * wd - om2 * r0;
                    let acc1 = al1 + om * 2.0 * ud - om2 * w;
                    let (e0, e1) = (acc0 - g0, acc1 - g1);
                    c0[..3].copy_from_slice(&[one, zero, -w]);
                    c1[..3].copy_from_slice(&[zero, one, r0]);
                    for j in 0..mu {
                        c0[3 + j] = -sd[j];
                        c1[3 + j] = T::from_f64(phi[j]);
                    }
                    let (c0, c1) = (&c0[..dim], &c1[..dim]);
                    for (r, (row, fr)) in m.chunks_exact_mut(dim).zip(f.iter_mut()).enumerate() {
                        let (x0, x1) = (c0[r] * dm, c1[r] * dm);
                        // The upper triangle: columns r.. of row r.
                        for ((x, a), b) in row[r..].iter_mut().zip(&c0[r..]).zip(&c1[r..]) {
                            *x += x0 * *a + x1 * *b;
                        }
                        *fr += x0 * e0 + x1 * e1;
                    }
                    (w, r0, acc0, acc1)
                };
            let empty: &[f64] = &[];
            for (k, &(x, dm)) in lp.points.iter().enumerate() {
                let phi = &lp.phi[k * mu..(k + 1) * mu];
                let s_x = if lp.s.is_empty() {
                    empty
                } else {
                    &lp.s[k * mu * mu..(k + 1) * mu * mu]
                };
                point(x, dm, phi, s_x, m, f);
            }
            // The tip: the mass it carries, then its kinematics for the next frame.
            let (tm, ip) = tip_load(&arm.hubs, arm.payload, i, last);
            let (phi_l, dphi_l): (&[f64], &[f64]) = match &link.modes {
                Some(md) => (md.tip.as_slice(), md.tip_slope.as_slice()),
                None => (empty, empty),
            };
            let (wl, rl, at0, at1) = point(l, tm, phi_l, &lp.s_tip, m, f);
            rotors(m, (arm.hubs[i].inertia, ip), dphi_l);
            scatter((b, h), (m, f), (jo0, jo1, a), off, &mut p[..dim * n]);
            curvature_force(lp, d, &mut h[off..off + mu]);
            // The tip's Jacobian rows in frame i: (jo0 - w a - (S(L) delta)' E, jo1 + (L + u) a
            // + phi(L)' E); `sd` holds S(L) delta from the tip's point.
            for k in 0..n {
                jo0[k] -= wl * a[k];
                jo1[k] += rl * a[k];
            }
            for j in 0..mu {
                jo0[off + j] -= sd[j];
                jo1[off + j] = jo1[off + j] + phi_l[j];
            }
            let slope = dot_c(dphi_l, d);
            if i == last {
                tip.j0.as_mut_slice()[..n].copy_from_slice(jo0);
                tip.j1.as_mut_slice()[..n].copy_from_slice(jo1);
                (tip.a0, tip.a1, tip.slope, tip.g) = (at0, at1, slope, (g0, g1));
                break;
            }
            // Into frame i+1, rotated by theta_{i+1} + w'(L).
            let (sn, c) = (q[i + 1] + slope).sincos();
            for k in 0..n {
                let (t0, t1) = (jo0[k], jo1[k]);
                jo0[k] = c * t0 + sn * t1;
                jo1[k] = c * t1 - sn * t0;
            }
            for j in 0..mu {
                a[off + j] = a[off + j] + dphi_l[j];
            }
            a[i + 1] += one;
            (al0, al1) = (c * at0 + sn * at1, c * at1 - sn * at0);
        }
    }
}

/// The rotors' inertia in a link's local `m` (upper triangle): the hub's turns with the frame,
/// the tip's with the tip's tangent (`a + E' phi'(L)`, `dphi_l` the mode slopes at the tip):
/// pure rotations, linear in q, without velocity products.
fn rotors<T: Real>(m: &mut [T], (hub, tip): (f64, f64), dphi_l: &[f64]) {
    let mu = dphi_l.len();
    let dim = 3 + mu;
    m[2 * dim + 2] = m[2 * dim + 2] + (hub + tip);
    for j in 0..mu {
        m[2 * dim + 3 + j] = m[2 * dim + 3 + j] + dphi_l[j] * tip;
        for k in j..mu {
            let e = (3 + j) * dim + 3 + k;
            m[e] = m[e] + (dphi_l[j] * dphi_l[k]) * tip;
        }
    }
}

/// `B += G' M G` and `h += G' f` for a link's local inertia `m` and force `f` (`dim x dim` and
/// `dim`, the upper triangle of `m` filled), `G`'s rows `jo0`, `jo1`, `a`, then the unit rows
/// of the link's modal coordinates from `off`; `p` (`dim x n`) is scratch for `M G`.
fn scatter<T: Real>(
    (b, h): (&mut [T], &mut [T]),
    (m, f): (&mut [T], &[T]),
    (jo0, jo1, a): (&[T], &[T], &[T]),
    off: usize,
    p: &mut [T],
) {
    let (n, dim) = (h.len(), f.len());
    let mu = dim - 3;
    for r in 0..dim {
        for c in 0..r {
            m[r * dim + c] = m[c * dim + r];
        }
    }
    for beta in 0..dim {
        let row = &m[beta * dim..(beta + 1) * dim]; // M symmetric: row = column
        let pb = &mut p[beta * n..(beta + 1) * n];
        for k in 0..n {
            pb[k] = row[0] * jo0[k] + row[1] * jo1[k] + row[2] * a[k];
        }
        for j in 0..mu {
            pb[off + j] += row[3 + j];
        }
    }
    for c in 0..n {
        let (g0c, g1c, g2c) = (jo0[c], jo1[c], a[c]);
        let col = &mut b[c * n..(c + 1) * n];
        for r in 0..n {
            col[r] += p[r] * g0c + p[n + r] * g1c + p[2 * n + r] * g2c;
        }
    }
    for j in 0..mu {
        let pj = &p[(3 + j) * n..(4 + j) * n];
        let col = &mut b[(off + j) * n..(off + j + 1) * n];
        for r in 0..n {
            col[r] += pj[r];
        }
    }
    for k in 0..n {
        h[k] += f[0] * jo0[k] + f[1] * jo1[k] + f[2] * a[k];
    }
    for j in 0..mu {
        h[off + j] += f[3 + j];
    }
}

/// The curvature's force on a link's modal coordinates `d`, `d/d delta` of
/// `1/2 int EI w''^2 w'^2`, added to `h` (the link's rows).
fn curvature_force<T: Real>(lp: &LinkPoints, d: &[T], h: &mut [T]) {
    let mu = d.len();
    for (k, &ew) in lp.ei_w.iter().enumerate() {
        let (d1, d2) = lp.slopes[2 * k * mu..2 * (k + 1) * mu].split_at(mu);
        let (w1, w2) = (dot_c(d1, d), dot_c(d2, d));
        let (a1, a2) = (w2 * w2 * w1 * ew, w2 * w1 * w1 * ew);
        for j in 0..mu {
            h[j] += a1 * d1[j] + a2 * d2[j];
        }
    }
}

/// `d' S d` of a row-major `S` (zero when `S` is empty: no stiffening).
fn quadratic<T: Real>(s: &[f64], d: &[T]) -> T {
    let mu = d.len();
    if s.is_empty() {
        return T::from_f64(0.0);
    }
    (0..mu)
        .map(|j| dot_c(&s[j * mu..(j + 1) * mu], d) * d[j])
        .sum()
}

/// Panels of the 10-point Gauss-Legendre rule over a link of `mu` modes: one for a rigid link
/// (its integrands are polynomials of degree 2), else `max(mu, 2)`: measured against 10
/// panels on the papers' arms with 2 and 4 modes, every modal coordinate at 0.08, B agrees to
/// 5e-14 and h to 2e-12 relative (one panel fewer: 1e-5 on h with 4 modes; the curvature's
/// force, a product of four mode derivatives, needs the most).
fn panels(mu: usize) -> usize {
    match mu {
        0 => 1,
        _ => mu.max(2),
    }
}

#[cfg(test)]
mod tests {
    use crate::arm::{Arm, Body, LinkParams, ModeShapes, Workspace};
    use crate::config::ArmConfig;

    /// Without foreshortening, the quadrature is the closed form's model: the papers' arms, a
    /// three-link arm and gravity, B, h and the tip's kinematics to 1e-12.
    #[test]
    fn without_foreshortening_the_quadrature_is_the_closed_form() {
        let mut arms: Vec<_> = ArmConfig::presets().iter().map(|c| c.params()).collect();
        let mut three = arms[0].clone();
        three.links.push(LinkParams {
            length: 0.3,
            mass_per_length: 0.4,
            ei: 1.5,
            modes: 3,
            shapes: ModeShapes::ClampedFree,
            damping_factor: 0.0,
            geometric_stiffening: false,
        });
        three.hubs.push(Body {
            mass: 0.2,
            inertia: 0.003,
        });
        three.links[1].modes = 0;
        three.gravity = [2.0, -9.0];
        arms.push(three);
        let mut random = crate::test_random(0x9e37_79b9_7f4a_7c15);
        // The largest difference relative to the largest entry.
        let off = |a: &[f64], b: &[f64]| {
            let scale = a.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
            let d = a
                .iter()
                .zip(b)
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            d / scale
        };
        for p in &arms {
            let closed = Arm::new(p).unwrap();
            let quad = closed.with_quadrature();
            let n = closed.ndof();
            for _ in 0..20 {
                let q: Vec<f64> = (0..n).map(|_| random() * 0.4).collect();
                let qd: Vec<f64> = (0..n).map(|_| random() * 2.0).collect();
                let (mut a, mut b) = (Workspace::new(&closed), Workspace::new(&quad));
                closed.mass_and_bias(&q, &qd, &mut a);
                quad.mass_and_bias(&q, &qd, &mut b);
                let (ta, tb) = (&a.tip, &b.tip);
                let scalars =
                    |t: &super::super::TipJacobian<f64>| [t.a0, t.a1, t.slope, t.g.0, t.g.1];
                for (what, x, y) in [
                    ("B", a.b.as_slice(), b.b.as_slice()),
                    ("h", a.h.as_slice(), b.h.as_slice()),
                    ("tip j0", ta.j0.as_slice(), tb.j0.as_slice()),
                    ("tip j1", ta.j1.as_slice(), tb.j1.as_slice()),
                    ("tip", &scalars(ta)[..], &scalars(tb)[..]),
                ] {
                    assert!(off(x, y) < 1e-12, "{what}: {x:?}\n{y:?}");
                }
            }
        }
    }

    /// The tip's acceleration the accelerometer output reads (Jacobian and velocity products
    /// of the foreshortened kinematics) is the second time derivative of the tip's position
    /// (`Arm::each_tip`, an independent route) along `q(t) = q + q' t + q'' t^2 / 2`.
    #[test]
    fn the_tip_acceleration_is_the_second_derivative_of_the_tip_position() {
        let mut random = crate::test_random(0x51f1_5eed);
        for cfg in ArmConfig::presets() {
            let mut p = cfg.params();
            p.links
                .iter_mut()
                .for_each(|l| l.geometric_stiffening = true);
            let arm = Arm::new(&p).unwrap();
            let n = arm.ndof();
            for _ in 0..10 {
                let y: Vec<f64> = (0..2 * n)
                    .map(|k| random() * if k < arm.joints() || k >= n { 2.0 } else { 0.2 })
                    .collect();
                let (q, qd) = (&y[..n], &y[n..]);
                let mut ws = Workspace::new(&arm);
                let mut dy = vec![0.0; 2 * n];
                arm.first_order(&y, &[0.3, -0.1], &[], &mut ws, &mut dy)
                    .unwrap();
                let qdd = &dy[n..];
                let (at, an) = arm.tip_acceleration_of(qdd, &ws);
                let tip = |t: f64| {
                    let qt: Vec<f64> = (0..n)
                        .map(|k| q[k] + qd[k] * t + 0.5 * qdd[k] * t * t)
                        .collect();
                    let mut last = (0.0, 0.0);
                    arm.each_tip(&qt, &qt, |_, xy, _| last = xy);
                    last
                };
                let e = 3e-5; // the difference's error ~ e^2 (1e-4 leaves 2.5e-5 relative)
                let (p0, pp, pm) = (tip(0.0), tip(e), tip(-e));
                let ax = (pp.0 - 2.0 * p0.0 + pm.0) / (e * e);
                let ay = (pp.1 - 2.0 * p0.1 + pm.1) / (e * e);
                // Into the tip's frame: every joint angle and every link's tip slope.
                let angle: f64 = (0..arm.joints()).map(|k| q[k]).sum::<f64>()
                    + arm
                        .links
                        .iter()
                        .filter_map(|l| {
                            let md = l.modes.as_ref()?;
                            let d = &q[l.offset..l.offset + l.mode_count()];
                            Some(md.tip_slope.iter().zip(d).map(|(a, b)| a * b).sum::<f64>())
                        })
                        .sum::<f64>();
                let (s, c) = angle.sin_cos();
                let (ft, fnorm) = (c * ax + s * ay, c * ay - s * ax);
                let scale = 1.0 + at.abs().max(an.abs());
                assert!(
                    (ft - at).abs() < 1e-5 * scale && (fnorm - an).abs() < 1e-5 * scale,
                    "{}: ({at}, {an}) against ({ft}, {fnorm})",
                    cfg.model_identifier
                );
            }
        }
    }
}
