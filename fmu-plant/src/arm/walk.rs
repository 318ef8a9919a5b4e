//! The passes over the chain, one link a visit ([`crate::shape::LinkVisitor`]): the walk
//! that sums `B` and `h` frame by frame, the elastic forces, and the modal sums both read.

use super::*;

/// `elastic_into`'s pass: a link's `K delta + D delta'` into its modal rows.
pub(super) struct Elastic<'a, T: Real, S: Shape> {
    pub(super) arm: &'a Arm,
    pub(super) s: S,
    pub(super) q: &'a [T],
    pub(super) qd: &'a [T],
    pub(super) out: &'a mut [T],
}

impl<T: Real, S: Shape> LinkVisitor for Elastic<'_, T, S> {
    #[inline(always)]
    fn link(&mut self, i: usize) {
        let (link, off, mu) = (&self.arm.links[i], self.s.offset(i), self.s.modes(i));
        if let (Some(md), true) = (&link.modes, mu > 0) {
            let k = &md.stiffness.as_slice()[..mu * mu]; // symmetric: column j = row j
            let (d, dd) = (&self.q[off..off + mu], &self.qd[off..off + mu]);
            let damping = &link.damping.as_slice()[..mu];
            for j in 0..mu {
                self.out[off + j] = dot_c(&k[j * mu..(j + 1) * mu], d) + dd[j] * damping[j];
            }
        }
    }
}

/// The modal sums of one link at `(q, q')` (all zero for a rigid link): `c'd`, `v'd`,
/// `d'Md`, `c'd'`, `(Md)'d'`, the tip deflection `w(L)`, its rate and the tip slope.
#[derive(Clone, Copy)]
pub(super) struct ModalSums<T: Real> {
    pub(super) cd: T,
    pub(super) vd: T,
    pub(super) dmd: T,
    pub(super) cdd: T,
    pub(super) dmdd: T,
    pub(super) wl: T,
    pub(super) wld: T,
    pub(super) sl: T,
}

impl<T: Real> ModalSums<T> {
    fn zero() -> Self {
        let z = T::from_f64(0.0);
        ModalSums {
            cd: z,
            vd: z,
            dmd: z,
            cdd: z,
            dmdd: z,
            wl: z,
            wld: z,
            sl: z,
        }
    }
}

/// A flexible link's modal integrals and `M delta`, as `mass_and_bias` reads them.
pub(super) struct ModalRefs<'a, T: Real> {
    pub(super) c: &'a [f64],
    pub(super) phi: &'a [f64],
    pub(super) dphi: &'a [f64],
    pub(super) mdel: &'a [T],
}

#[inline(always)]
pub(super) fn modal_sums<'a, T: Real>(
    link: &'a Link,
    (off, mu): (usize, usize),
    q: &[T],
    qd: &[T],
    mdel: &'a mut [T],
) -> (ModalSums<T>, Option<ModalRefs<'a, T>>) {
    let (Some(md), true) = (&link.modes, mu > 0) else {
        return (ModalSums::zero(), None);
    };
    let d = &q[off..off + mu];
    let dd = &qd[off..off + mu];
    let mdel = &mut mdel[..mu];
    let mm = &md.mass.as_slice()[..mu * mu];
    for (j, x) in mdel.iter_mut().enumerate() {
        *x = dot_c(&mm[j * mu..(j + 1) * mu], d); // M symmetric: column j = row j
    }
    let (c, v) = (&md.c.as_slice()[..mu], &md.v.as_slice()[..mu]);
    let (phi, dphi) = (&md.tip.as_slice()[..mu], &md.tip_slope.as_slice()[..mu]);
    let sums = ModalSums {
        cd: dot_c(c, d),
        vd: dot_c(v, d),
        dmd: dot(d, mdel),
        cdd: dot_c(c, dd),
        dmdd: dot(mdel, dd),
        wl: dot_c(phi, d),
        wld: dot_c(phi, dd),
        sl: dot_c(dphi, d),
    };
    let refs = ModalRefs {
        c,
        phi,
        dphi,
        mdel: &*mdel,
    };
    (sums, Some(refs))
}

/// `mass_and_bias`'s walk down the chain, one link a visit: the link's inertia, velocity
/// terms, modal rows and stiffening into B and h, then the frame moved to the link's tip.
pub(super) struct Walk<'w, 'a, T: Real, S: Shape> {
    pub(super) arm: &'a Arm,
    pub(super) s: S,
    pub(super) f: Frame<'w, T>,
    pub(super) tip: &'w mut TipJacobian<T>,
    pub(super) mdel: &'w mut [T],
    pub(super) q: &'a [T],
    pub(super) qd: &'a [T],
    /// Whether to fill the tip's Jacobian ([`Workspace`]).
    pub(super) everything: bool,
}

impl<T: Real, S: Shape> LinkVisitor for Walk<'_, '_, T, S> {
    #[inline(always)]
    fn link(&mut self, i: usize) {
        let Walk {
            arm,
            s,
            f,
            tip,
            mdel,
            q,
            qd,
            everything,
        } = self;
        let (s, q, qd) = (*s, *q, *qd);
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        let last = s.links() - 1;
        let link = &arm.links[i];
        let (off, mu, sup) = (s.offset(i), s.modes(i), s.support(i));
        let om = dot(f.a, qd);
        let (tm, ip) = tip_load(&arm.hubs, arm.payload, i, last);
        let (sums, modes) = modal_sums(link, (off, mu), q, qd, mdel);
        f.add_inertia(link, &sup, arm.hubs[i].inertia, (tm, ip), &sums);
        let g = arm.gravity.map(|g| {
            let (s, c) = dot(f.a, q).sincos();
            (c * g[0] + s * g[1], c * g[1] - s * g[0])
        });
        let (at0, at1) = f.add_bias(link, &sup, om, tm, &sums, g);
        if let Some(m) = &modes {
            f.add_modal_rows(
                link,
                &sup,
                (off, mu),
                tm,
                om,
                (at1, g.map_or(zero, |g| g.1)),
                m,
            );
        }
        if i == last {
            if *everything {
                f.tip(link, off, tip, sums.wl, modes.as_ref().map(|m| m.phi));
            }
            (tip.a0, tip.a1, tip.slope) = (at0, at1, sums.sl);
            tip.g = g.unwrap_or((zero, zero));
            return;
        }
        f.next_frame(
            link,
            &sup,
            off,
            q[i + 1] + sums.sl,
            &sums,
            modes.as_ref(),
            (at0, at1),
        );
        f.a[i + 1] += one;
    }
}

/// The frame of the current link while `mass_and_bias` walks the chain: `B` and `h` being
/// summed, the frame's Jacobian rows `G = (jo0, jo1, a)` and its velocity-product
/// acceleration `(al0, al1)`, all in the frame's own axes.
pub(super) struct Frame<'w, T: Real> {
    pub(super) b: &'w mut [T],
    pub(super) h: &'w mut [T],
    pub(super) a: &'w mut [T],
    pub(super) jo0: &'w mut [T],
    pub(super) jo1: &'w mut [T],
    pub(super) n: usize,
    pub(super) al0: T,
    pub(super) al1: T,
}

// The model's constants (masses, lengths, modal integrals) are f64 in every evaluation; a
// product of a constant and a number is written `number * constant` (the same bits as the
// other order for f64).
impl<T: Real> Frame<'_, T> {
    /// The link's inertia in the basis G: a point at abscissa x has local Jacobian rows
    /// jo0 - w(x) a (tangential), jo1 + x a + E' phi(x) (normal); the tip mass `tm` sits at
    /// x = L, the rotors turn with a (hub i, inertia `hub`) and with the tip's tangent
    /// a + E' phi'(L) (payload, `ip`). Adds `G' M_i G` over the link's support.
    #[inline(always)]
    fn add_inertia(
        &mut self,
        link: &Link,
        support: &Support,
        hub: f64,
        (tm, ip): (f64, f64),
        s: &ModalSums<T>,
    ) {
        let (m, s1, s2, l) = (link.mass, link.s1, link.s2, link.params.length);
        let m00 = m + tm;
        let m11 = m + tm;
        let m02 = -s.cd - s.wl * tm;
        let m12 = s1 + tm * l;
        let m22 = s.dmd + (hub + s2) + (s.wl * s.wl + l * l) * tm + ip;
        let (g0, g1, g2, n) = (&*self.jo0, &*self.jo1, &*self.a, self.n);
        let b = &mut *self.b;
        for_support!(support, c => {
            let (x0, x1, x2) = (g0[c], g1[c], g2[c]);
            let p0 = x0 * m00 + m02 * x2;
            let p1 = x1 * m11 + x2 * m12;
            let p2 = m02 * x0 + x1 * m12 + m22 * x2;
            let col = &mut b[c * n..(c + 1) * n];
            // The rows at or below c.
            for_support!(support.from(c), r => {
                col[r] += g0[r] * p0 + g1[r] * p1 + g2[r] * p2;
            });
        });
    }

    /// Velocity-product accelerations of the point at x in frame i:
    ///   (al0 - x om^2 - 2 om w'(x), al1 - w(x) om^2)   (w' here the time rate),
    /// and of the tip, which it returns; h = int J' (that) dm, in the same basis. Gravity
    /// `g` = (gx, gy) in frame i: the generalised force is -int J' g dm, with the same first
    /// moments as the inertia.
    #[inline(always)]
    fn add_bias(
        &mut self,
        link: &Link,
        support: &Support,
        om: T,
        tm: f64,
        s: &ModalSums<T>,
        g: Option<(T, T)>,
    ) -> (T, T) {
        let (m, s1, l) = (link.mass, link.s1, link.params.length);
        let om2 = om * om;
        let (al0, al1) = (self.al0, self.al1);
        let at0 = al0 - om2 * l - om * 2.0 * s.wld;
        let at1 = al1 - s.wl * om2;
        let f0 = al0 * m - om2 * s1 - om * 2.0 * s.cdd;
        let f1 = al1 * m - om2 * s.cd;
        let e2 = (al1 * s1 - om2 * s.vd) - (s.cd * al0 - om2 * s.vd - om * 2.0 * s.dmdd);
        let mut h0 = f0 + at0 * tm;
        let mut h1 = f1 + at1 * tm;
        let mut h2 = e2 + (at1 * l - s.wl * at0) * tm;
        if let Some((gx, gy)) = g {
            h0 -= gx * (m + tm);
            h1 -= gy * (m + tm);
            h2 += (s.cd + s.wl * tm) * gx - gy * (s1 + tm * l);
        }
        let (h, jo0, jo1, a) = (&mut *self.h, &*self.jo0, &*self.jo1, &*self.a);
        for_support!(support, k => {
            h[k] += h0 * jo0[k] + h1 * jo1[k] + h2 * a[k];
        });
        (at0, at1)
    }

    /// The link's own modal rows: the modal mass block, and their coupling to G
    /// (coefficients on jo1 and a; the modal rows are disjoint from G's support, which is
    /// every proximal coordinate, so these are below the diagonal). `at1` is the tip's normal
    /// velocity-product acceleration, `gy` gravity's normal component.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the per-link sizes and sums, all read in the loop
    fn add_modal_rows(
        &mut self,
        link: &Link,
        support: &Support,
        (off, mu): (usize, usize),
        tm: f64,
        om: T,
        (at1, gy): (T, T),
        m: &ModalRefs<T>,
    ) {
        let n = self.n;
        let rows = link
            .modal_rows
            .as_ref()
            .expect("a flexible link has its modal rows");
        let (x1s, x2s, block) = (&rows.x1[..mu], &rows.x2[..mu], &rows.block[..mu * mu]);
        let (cs, mdel, phi) = (&m.c[..mu], &m.mdel[..mu], &m.phi[..mu]);
        let om2 = om * om;
        let (b, jo1, a) = (&mut *self.b, &*self.jo1, &*self.a);
        for j in 0..mu {
            let r = off + j;
            let (x1, x2) = (x1s[j], x2s[j]);
            for_support!(support, c => {
                b[c * n + r] += jo1[c] * x1 + a[c] * x2;
            });
            for k in 0..=j {
                let i = (off + k) * n + r;
                b[i] = b[i] + block[k * mu + j];
            }
            self.h[r] += (self.al1 - gy) * cs[j] - om2 * mdel[j] + (at1 - gy) * tm * phi[j];
        }
    }

    /// The last link's tip: its Jacobian rows `(jo0 - w(L) a, jo1 + L a + E' phi(L))`.
    #[inline(always)]
    fn tip(&self, link: &Link, off: usize, tip: &mut TipJacobian<T>, wl: T, phi: Option<&[f64]>) {
        let (n, l) = (self.n, link.params.length);
        let (j0, j1) = (
            &mut tip.j0.as_mut_slice()[..n],
            &mut tip.j1.as_mut_slice()[..n],
        );
        for k in 0..n {
            j0[k] = self.jo0[k] - wl * self.a[k];
            j1[k] = self.jo1[k] + self.a[k] * l;
        }
        if let Some(phi) = phi {
            for (x, p) in j1[off..off + phi.len()].iter_mut().zip(phi) {
                *x = *x + *p;
            }
        }
    }

    /// Into frame i+1, rotated by `angle` = theta_{i+1} + w_i'(L_i) from frame i: the tip's
    /// Jacobian rows (jo0 - w(L) a, jo1 + L a + E' phi(L)) rotated, its angle's gradient, and
    /// its velocity-product acceleration `(at0, at1)`. One argument reduction for both (the
    /// same kernels as `sin` and `cos`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the per-link sizes and sums, all read in the loop
    fn next_frame(
        &mut self,
        link: &Link,
        support: &Support,
        off: usize,
        angle: T,
        s: &ModalSums<T>,
        modes: Option<&ModalRefs<T>>,
        (at0, at1): (T, T),
    ) {
        let (sn, c) = angle.sincos();
        let l = link.params.length;
        let (jo0, jo1, a) = (&mut *self.jo0, &mut *self.jo1, &*self.a);
        for_support!(support, k => {
            let t0 = jo0[k] - s.wl * a[k];
            let t1 = jo1[k] + a[k] * l;
            jo0[k] = c * t0 + sn * t1;
            jo1[k] = c * t1 - sn * t0;
        });
        if let Some(m) = modes {
            for j in 0..m.phi.len() {
                self.jo0[off + j] += sn * m.phi[j];
                self.jo1[off + j] += c * m.phi[j];
                self.a[off + j] = self.a[off + j] + m.dphi[j];
            }
        }
        (self.al0, self.al1) = (c * at0 + sn * at1, c * at1 - sn * at0);
    }
}
