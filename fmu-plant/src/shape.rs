//! Where each link's coordinates sit in `q = (theta_1..theta_N, delta_1.., ..delta_N..)`, as
//! the right-hand side's loops read it: as constants for the papers' arms, so that the
//! compiler instantiates the one generic `mass_and_bias` with every loop bound and index
//! known (unrolled, no index checks), and as the arm's own data for any other arm. The
//! physics is written once, over a [`Shape`]; this file only says which sizes are constants.

use std::ops::Range;

/// The layout of an arm's coordinates.
pub(crate) trait Shape: Copy {
    /// Number of coordinates.
    fn n(self) -> usize;
    /// Number of links (= joints).
    fn links(self) -> usize;
    /// Number of modes of link `i`.
    fn modes(self, i: usize) -> usize;
    /// Index in q of link `i`'s first modal coordinate.
    fn offset(self, i: usize) -> usize;
    /// Visits every link, proximal first; for a constant shape each visit is inlined with
    /// its index a constant (a closure this size would not be).
    fn each_link(self, v: &mut impl LinkVisitor);

    /// Where link `i`'s frame Jacobian `G = (jo0, jo1, a)` can be nonzero: the joints up to
    /// `i` and the modes of the links before it (the frame moves with nothing distal).
    #[inline(always)]
    fn support(self, i: usize) -> Support {
        Support {
            joints: 0..i + 1,
            modes: self.links()..self.offset(i),
        }
    }
}

/// What runs once per link (the per-link pass of the right-hand side).
pub(crate) trait LinkVisitor {
    fn link(&mut self, i: usize);
}

/// A link's support: two ascending runs of coordinates, the joints then the modes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Support {
    pub joints: Range<usize>,
    pub modes: Range<usize>,
}

/// `for_support!(s, c => { body })` runs the body for every coordinate `c` of the support
/// `s`, ascending: two plain loops (a closure per coordinate is not reliably inlined, and then
/// no loop bound is a constant).
macro_rules! for_support {
    ($s:expr, $c:ident => $body:block) => {{
        let s: &$crate::shape::Support = &$s;
        for $c in s.joints.clone() $body
        for $c in s.modes.clone() $body
    }};
}
pub(crate) use for_support;

impl Support {
    /// The coordinates of the support at or after its coordinate `c`.
    #[inline(always)]
    pub fn from(&self, c: usize) -> Support {
        let (j, m) = (&self.joints, &self.modes);
        Support {
            joints: c.max(j.start).min(j.end)..j.end,
            modes: c.max(m.start).min(m.end)..m.end,
        }
    }
}

/// Any arm: the sizes read from the arm's links.
#[derive(Clone, Copy)]
pub(crate) struct Dynamic<'a> {
    pub n: usize,
    /// `(offset, modes)` per link.
    pub links: &'a [(usize, usize)],
}

impl Shape for Dynamic<'_> {
    #[inline(always)]
    fn n(self) -> usize {
        self.n
    }
    #[inline(always)]
    fn links(self) -> usize {
        self.links.len()
    }
    #[inline(always)]
    fn modes(self, i: usize) -> usize {
        self.links[i].1
    }
    #[inline(always)]
    fn offset(self, i: usize) -> usize {
        self.links[i].0
    }
    #[inline(always)]
    fn each_link(self, v: &mut impl LinkVisitor) {
        for i in 0..self.links.len() {
            v.link(i);
        }
    }
}

/// A two-link arm with `M0` and `M1` modes: the papers' arms (De Luca & Siciliano's 2 + 2,
/// Khorrami & Zheng's 0 + 2 and, with four forearm modes, 0 + 4; the rigid nominal arm 0 + 0).
#[derive(Clone, Copy)]
pub(crate) struct TwoLinks<const M0: usize, const M1: usize>;

impl<const M0: usize, const M1: usize> Shape for TwoLinks<M0, M1> {
    #[inline(always)]
    fn n(self) -> usize {
        2 + M0 + M1
    }
    #[inline(always)]
    fn links(self) -> usize {
        2
    }
    #[inline(always)]
    fn modes(self, i: usize) -> usize {
        if i == 0 {
            M0
        } else {
            M1
        }
    }
    #[inline(always)]
    fn offset(self, i: usize) -> usize {
        if i == 0 {
            2
        } else {
            2 + M0
        }
    }
    #[inline(always)]
    fn each_link(self, v: &mut impl LinkVisitor) {
        v.link(0);
        v.link(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coordinates(s: &Support) -> Vec<usize> {
        let mut v = Vec::new();
        for_support!(s, c => { v.push(c); });
        v
    }

    #[test]
    fn constant_and_dynamic_shapes_agree() {
        let fixed = TwoLinks::<2, 2>;
        let table = [(2, 2), (4, 2)];
        let dynamic = Dynamic {
            n: 6,
            links: &table,
        };
        assert_eq!(fixed.n(), dynamic.n());
        struct Seen(Vec<usize>);
        impl LinkVisitor for Seen {
            fn link(&mut self, i: usize) {
                self.0.push(i);
            }
        }
        let mut seen = Seen(Vec::new());
        fixed.each_link(&mut seen);
        dynamic.each_link(&mut seen);
        assert_eq!(seen.0, [0, 1, 0, 1]);
        for i in 0..2 {
            assert_eq!(fixed.modes(i), dynamic.modes(i));
            assert_eq!(fixed.offset(i), dynamic.offset(i));
            assert_eq!(fixed.support(i), dynamic.support(i));
        }
        // Link 2's frame depends on both joints and link 1's two modes.
        let s = fixed.support(1);
        assert_eq!(coordinates(&s), [0, 1, 2, 3]);
        assert_eq!(coordinates(&s.from(0)), [0, 1, 2, 3]);
        assert_eq!(coordinates(&s.from(1)), [1, 2, 3]);
        assert_eq!(coordinates(&s.from(3)), [3]);
        assert_eq!(coordinates(&fixed.support(0)), [0]);
        assert_eq!(coordinates(&TwoLinks::<0, 2>.support(1)), [0, 1]);
    }

    /// The papers' layouts run copies of the right-hand side with the sizes constant; each
    /// must be the generic code's arithmetic in the generic code's order: the same bits as
    /// the dynamic instantiation, in f64 and in dual numbers, with gravity on and off and
    /// both mode shapes (every branch of the walk; geometric stiffening runs its own
    /// quadrature instead, arm/foreshortening.rs).
    #[test]
    fn constant_shapes_give_the_dynamic_shapes_bits() {
        use crate::arm::{Arm, ModeShapes, Workspace};
        use crate::config::ArmConfig;
        use fmu_export::derivatives::Dual64;

        let mut arms = Vec::new();
        for config in ArmConfig::presets() {
            let p = config.params();
            let rigid = p.rigid();
            let mut other = p.clone();
            other.gravity = [0.3, -9.81];
            for l in &mut other.links {
                if l.modes > 0 {
                    l.shapes = ModeShapes::ClampedFree;
                }
            }
            // Khorrami & Zheng's arm with four forearm modes (the shipped example).
            let mut four = p.clone();
            for l in four.links.iter_mut().filter(|l| l.modes > 0) {
                l.modes = 4;
            }
            if four.links[0].modes == 0 {
                arms.push(four);
            }
            arms.extend([p, rigid, other]);
        }
        let mut random = crate::test_random(0x2545_f491_4f6c_dd1d);
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for p in &arms {
            let fixed = Arm::new(p).expect("arm");
            assert!(fixed.has_constant_shape(), "{:?}", p.links);
            let dynamic = fixed.with_dynamic_shape();
            let n = fixed.ndof();
            for _ in 0..100 {
                let y: Vec<f64> = (0..2 * n).map(|_| random() * 0.4).collect();
                let u = [random(), random()];
                let mut out = [vec![0.0; 2 * n], vec![0.0; 2 * n]];
                let mut ws = [Workspace::new(&fixed), Workspace::new(&dynamic)];
                for (k, arm) in [&fixed, &dynamic].into_iter().enumerate() {
                    arm.first_order(&y, &u, &[], &mut ws[k], &mut out[k])
                        .expect("rhs");
                }
                assert_eq!(bits(&out[0]), bits(&out[1]));
                // What an integration step evaluates: the same derivative.
                let mut step = vec![0.0; 2 * n];
                fixed
                    .step_derivative(&y, &u, &[], &mut Workspace::new(&fixed), &mut step)
                    .expect("rhs");
                assert_eq!(bits(&step), bits(&out[0]));
                assert_eq!(bits(ws[0].b.as_slice()), bits(ws[1].b.as_slice()));
                assert_eq!(bits(ws[0].h.as_slice()), bits(ws[1].h.as_slice()));
                let qdd = nalgebra::DVector::from_column_slice(&out[0][n..]);
                let tips = [&ws[0], &ws[1]].map(|w| fixed.tip_acceleration(&qdd, w));
                assert_eq!(tips[0], tips[1]);

                // Dual numbers, seeded along one state.
                let mut yd: Vec<Dual64> = y.iter().map(|x| Dual64::from_re(*x)).collect();
                yd[n + 1].eps = 1.0;
                let ud = u.map(Dual64::from_re);
                let mut outd = [
                    vec![Dual64::from_re(0.0); 2 * n],
                    vec![Dual64::from_re(0.0); 2 * n],
                ];
                for (k, arm) in [&fixed, &dynamic].into_iter().enumerate() {
                    let mut w = Workspace::<Dual64>::of(arm);
                    arm.first_order(&yd, &ud, &[], &mut w, &mut outd[k])
                        .expect("rhs");
                }
                let parts = |v: &[Dual64]| {
                    v.iter()
                        .flat_map(|d| [d.re.to_bits(), d.eps.to_bits()])
                        .collect::<Vec<_>>()
                };
                assert_eq!(parts(&outd[0]), parts(&outd[1]));
            }
        }
    }
}
