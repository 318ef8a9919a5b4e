//! Assumed modes of one Euler-Bernoulli link clamped at its base, with a lumped mass and
//! rotary inertia at its tip (clamped-mass boundary conditions; clamped-free is the case of
//! no tip load).
//!
//! The shape is written as `phi(x) = A e^(beta x - lambda) + B e^(-beta x) + C cos(beta x)
//! + D sin(beta x)` with `lambda = beta L`. Both exponentials stay in `[e^-lambda, 1]`, so
//! neither the frequency equation nor the shapes suffer the cancellation of the textbook
//! `cosh - cos - xi (sinh - sin)` form at high mode numbers.

use crate::math::{cos, exp, sin};
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};

/// What the tip of the link carries while its modes are computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipLoad {
    pub mass: f64,
    pub inertia: f64,
}

/// One mode shape, normalised so that its generalised mass
/// `rho int phi^2 dx + M phi(L)^2 + J phi'(L)^2` equals the link mass, and signed so that the
/// curvature at the clamp is positive (as Khorrami & Zheng's Eq. 19).
#[derive(Clone, Debug, PartialEq)]
pub struct ModeShape {
    /// Wave number beta [1/m].
    pub beta: f64,
    /// Natural frequency \[Hz\] of the clamped link with its tip load.
    pub frequency: f64,
    lambda: f64,
    coef: Vector4<f64>,
}

impl ModeShape {
    /// `(phi, phi', phi'')` at abscissa `x`.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let z = self.beta * x;
        let (e1, e2) = (exp(z - self.lambda), exp(-z));
        let (c, s) = (cos(z), sin(z));
        let [a, b, cc, d] = [self.coef[0], self.coef[1], self.coef[2], self.coef[3]];
        let p = a * e1 + b * e2 + cc * c + d * s;
        let p1 = self.beta * (a * e1 - b * e2 - cc * s + d * c);
        let p2 = self.beta * self.beta * (a * e1 + b * e2 - cc * c - d * s);
        (p, p1, p2)
    }
}

/// The boundary-condition matrix at `lambda`, rows scaled to be O(1); its determinant is the
/// frequency equation. `m_hat = M / (rho L)`, `j_hat = J / (rho L^3)`.
fn bc_matrix(lambda: f64, m_hat: f64, j_hat: f64) -> Matrix4<f64> {
    let e = exp(-lambda);
    let (cl, sl) = (cos(lambda), sin(lambda));
    let phi = [1.0, e, cl, sl];
    let d1 = [1.0, -e, -sl, cl];
    let d2 = [1.0, e, -cl, -sl];
    let d3 = [1.0, -e, sl, -cl];
    let jl = j_hat * lambda.powi(3);
    let ml = m_hat * lambda;
    let mut m = Matrix4::zeros();
    for k in 0..4 {
        m[(0, k)] = [e, 1.0, 1.0, 0.0][k];
        m[(1, k)] = [e, -1.0, 0.0, 1.0][k];
        // EI phi''(L) = J w^2 phi'(L)
        m[(2, k)] = (d2[k] - jl * d1[k]) / (1.0 + jl);
        // EI phi'''(L) = -M w^2 phi(L)
        m[(3, k)] = (d3[k] + ml * phi[k]) / (1.0 + ml);
    }
    m
}

fn frequency_function(lambda: f64, m_hat: f64, j_hat: f64) -> f64 {
    bc_matrix(lambda, m_hat, j_hat).determinant()
}

/// The first `count` roots of the frequency equation, by scanning for sign changes on a
/// grid and bisecting each bracket to machine precision.
pub fn frequency_roots(count: usize, m_hat: f64, j_hat: f64) -> Result<Vec<f64>, String> {
    frequency_roots_scanned(count, m_hat, j_hat, scan_step(m_hat, j_hat)?)
}

/// The grid of the scan in beta*L: no two roots may fall in one step. Without a tip load
/// the roots are about pi apart (1.875, 4.694, 7.855); a tip mass M and inertia J bring the
/// first two together, the closer the heavier the load: measured over M/(rho L) and
/// J/(rho L^3) from 0 to 1e6, their distance stays above max(1, M/(rho L), J/(rho L^3))^(-1/4)
/// (0.32 at 100 link masses, 0.032 at 1e6). The step is a quarter of that, at most 0.05.
/// It was 0.005 for every load, and the scan was half of a run's start-up (callgrind); a
/// test checks that this grid and one ten times finer find the same roots. Loads beyond
/// `MAX_TIP_LOAD` are refused rather than scanned for ever finer (or, as the fixed grid
/// did, with two roots in one step, silently missed).
fn scan_step(m_hat: f64, j_hat: f64) -> Result<f64, String> {
    let load = m_hat.max(j_hat);
    if load > MAX_TIP_LOAD {
        return Err(format!(
            "the tip load is {load:e} times the link's mass (or inertia); at most \
             {MAX_TIP_LOAD:e} is supported (its first two modes would be too close to \
             resolve)"
        ));
    }
    Ok((0.25 * load.max(1.0).powf(-0.25)).min(0.05))
}

/// Tip mass over link mass, and tip inertia over `rho L^3`, beyond which the scan's step
/// (then 1.4e-3) would make the start-up slow.
const MAX_TIP_LOAD: f64 = 1e9;

fn frequency_roots_scanned(
    count: usize,
    m_hat: f64,
    j_hat: f64,
    step: f64,
) -> Result<Vec<f64>, String> {
    // lambda -> 0 is a spurious root of this basis (the four functions become dependent), so
    // the scan starts above it; a first root below 0.02 would need a tip mass ~1e7 link masses.
    let start = 0.02;
    let limit = 10.0 + 4.0 * std::f64::consts::PI * count as f64;
    let mut roots = Vec::with_capacity(count);
    let mut a = start;
    let mut fa = frequency_function(a, m_hat, j_hat);
    while roots.len() < count {
        let b = a + step;
        if b > limit {
            return Err(format!(
                "found only {} of {count} roots of the frequency equation below beta*L = {limit:.1}",
                roots.len()
            ));
        }
        let fb = frequency_function(b, m_hat, j_hat);
        if !fb.is_finite() {
            return Err(format!(
                "the frequency equation is not finite at beta*L = {b}"
            ));
        }
        if fa == 0.0 || fa.signum() != fb.signum() {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let fm = frequency_function(mid, m_hat, j_hat);
                if fm.signum() == flo.signum() && fm != 0.0 {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        a = b;
        fa = fb;
    }
    Ok(roots)
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = cos(std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5));
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Composite Gauss-Legendre rule on [0, L]: `(x, w)` pairs.
pub fn quadrature(length: f64, panels: usize) -> Vec<(f64, f64)> {
    let gl = gauss_legendre(10);
    let h = length / panels as f64;
    (0..panels)
        .flat_map(|p| {
            let x0 = p as f64 * h;
            gl.iter()
                .map(move |(t, w)| (x0 + 0.5 * h * (t + 1.0), 0.5 * h * w))
        })
        .collect()
}

/// The modes of one link and the modal integrals the dynamics need.
#[derive(Clone, Debug)]
pub struct LinkModes {
    pub shapes: Vec<ModeShape>,
    /// `int rho phi_j dx`
    pub c: DVector<f64>,
    /// `int rho x phi_j dx`
    pub v: DVector<f64>,
    /// `int rho phi_j phi_k dx`
    pub mass: DMatrix<f64>,
    /// `EI int phi_j'' phi_k'' dx`
    pub stiffness: DMatrix<f64>,
    /// `phi_j(L)`
    pub tip: DVector<f64>,
    /// `phi_j'(L)`
    pub tip_slope: DVector<f64>,
}

/// Computes `count` modes of a link of length `l`, density `rho` and rigidity `ei` carrying
/// `tip` at its end, and their integrals by quadrature (once, at instantiation).
pub fn link_modes(
    count: usize,
    l: f64,
    rho: f64,
    ei: f64,
    tip: TipLoad,
) -> Result<LinkModes, String> {
    let m_hat = tip.mass / (rho * l);
    let j_hat = tip.inertia / (rho * l.powi(3));
    let omega_scale = (ei / rho).sqrt() / (l * l);
    if ![m_hat, j_hat, omega_scale]
        .iter()
        .all(|x| x.is_finite() && *x >= 0.0)
    {
        return Err(format!(
            "the link's parameters give no finite frequency equation (tip mass ratio {m_hat}, \
             tip inertia ratio {j_hat}, frequency scale {omega_scale} 1/s)"
        ));
    }
    let roots = frequency_roots(count, m_hat, j_hat)?;
    let quad = quadrature(l, 16 + 8 * count);
    let mut shapes = Vec::with_capacity(count);
    for lambda in roots {
        // try_svd with an iteration bound: nalgebra's plain svd never returns on NaN input.
        let svd = bc_matrix(lambda, m_hat, j_hat)
            .try_svd(false, true, f64::EPSILON, 1000)
            .ok_or_else(|| format!("the mode shape at beta*L = {lambda} could not be computed"))?;
        let v_t = svd.v_t.ok_or("SVD failed")?;
        let k = svd.singular_values.imin();
        let coef: Vector4<f64> = v_t.row(k).transpose();
        let beta = lambda / l;
        let omega = beta * beta * (ei / rho).sqrt();
        let mut shape = ModeShape {
            beta,
            frequency: omega / (2.0 * std::f64::consts::PI),
            lambda,
            coef,
        };
        let gen_mass: f64 = quad
            .iter()
            .map(|(x, w)| w * rho * shape.eval(*x).0.powi(2))
            .sum::<f64>()
            + tip.mass * shape.eval(l).0.powi(2)
            + tip.inertia * shape.eval(l).1.powi(2);
        let curvature0 = shape.eval(0.0).2;
        let scale = (rho * l / gen_mass).sqrt() * curvature0.signum();
        shape.coef *= scale;
        shapes.push(shape);
    }
    let mut c = DVector::zeros(count);
    let mut v = DVector::zeros(count);
    let mut mass = DMatrix::zeros(count, count);
    let mut stiffness = DMatrix::zeros(count, count);
    for (x, w) in &quad {
        let vals: Vec<_> = shapes.iter().map(|s| s.eval(*x)).collect();
        for j in 0..count {
            c[j] += w * rho * vals[j].0;
            v[j] += w * rho * x * vals[j].0;
            for k in 0..count {
                mass[(j, k)] += w * rho * vals[j].0 * vals[k].0;
                stiffness[(j, k)] += w * ei * vals[j].2 * vals[k].2;
            }
        }
    }
    let tip_vals: Vec<_> = shapes.iter().map(|s| s.eval(l)).collect();
    Ok(LinkModes {
        c,
        v,
        mass,
        stiffness,
        tip: DVector::from_iterator(count, tip_vals.iter().map(|t| t.0)),
        tip_slope: DVector::from_iterator(count, tip_vals.iter().map(|t| t.1)),
        shapes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cosh, sinh};

    const FREE: TipLoad = TipLoad {
        mass: 0.0,
        inertia: 0.0,
    };

    #[test]
    fn clamped_free_roots_are_the_textbook_ones() {
        // cos(l) cosh(l) = -1 (Khorrami & Zheng Eq. 19c), solved independently here by
        // bisection on that textbook form.
        let textbook = |lo: f64, hi: f64| {
            let f = |l: f64| cos(l) * cosh(l) + 1.0;
            let (mut a, mut b) = (lo, hi);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if f(a).signum() == f(m).signum() {
                    a = m
                } else {
                    b = m
                }
            }
            0.5 * (a + b)
        };
        let roots = frequency_roots(5, 0.0, 0.0).unwrap();
        for (k, r) in roots.iter().enumerate() {
            let lo = (k as f64 + 0.5) * std::f64::consts::PI - 1.4;
            let expected = textbook(lo.max(0.1), lo + 2.0);
            assert!((r - expected).abs() < 1e-10, "root {k}: {r} vs {expected}");
        }
    }

    /// The scan's grid finds the same roots (to the rounding of the determinant near a root;
    /// neighbours are 0.03 apart at least) as a grid ten times finer and the previous
    /// fixed grid of 0.005, from no tip load to tip masses and inertias far beyond the
    /// papers' (ratios below 3), through the loads that bring the first two roots closest
    /// (J/(rho L^3) about 0.6 M/(rho L)).
    #[test]
    fn the_scan_finds_the_roots_of_a_finer_one() {
        for m_hat in [0.0, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6] {
            for j_hat in [0.0, 0.01, 1.0, 0.6 * m_hat, m_hat, 100.0, 1e4, 1e6] {
                let step = scan_step(m_hat, j_hat).unwrap();
                let roots = frequency_roots(4, m_hat, j_hat).unwrap();
                for fine_step in [step / 10.0, 0.005] {
                    let fine = frequency_roots_scanned(4, m_hat, j_hat, fine_step).unwrap();
                    for (k, (c, f)) in roots.iter().zip(&fine).enumerate() {
                        assert!(
                            (c - f).abs() <= 1e-12 * f,
                            "M/(rho L) = {m_hat}, J/(rho L^3) = {j_hat}, root {k}: {c} vs {f}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn absurd_tip_loads_are_refused_not_scanned_for_ever() {
        assert!(frequency_roots(2, 2.0 * MAX_TIP_LOAD, 0.0).is_err());
        assert!(frequency_roots(2, 0.0, 1e300).is_err());
        assert!(frequency_roots(2, MAX_TIP_LOAD, MAX_TIP_LOAD).is_ok());
    }

    #[test]
    fn clamped_free_shapes_match_eq_19() {
        let modes = link_modes(3, 1.0, 0.15, 1.0, FREE).unwrap();
        for s in &modes.shapes {
            let g = s.beta;
            let xi = (cosh(g) + cos(g)) / (sinh(g) + sin(g));
            for x in [0.1, 0.5, 0.9, 1.0] {
                let eq19 = cosh(g * x) - cos(g * x) - xi * (sinh(g * x) - sin(g * x));
                assert!(
                    (s.eval(x).0 - eq19).abs() < 1e-9,
                    "x={x}: {} vs {eq19}",
                    s.eval(x).0
                );
            }
        }
        // <Phi_i, Phi_k> = L delta_ik (Remark 2), i.e. rho int phi^2 = m.
        for j in 0..3 {
            for k in 0..3 {
                let expected = if j == k { 0.15 } else { 0.0 };
                assert!((modes.mass[(j, k)] - expected).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn clamped_mass_modes_are_orthogonal_and_stiffness_is_diagonal() {
        let tip = TipLoad {
            mass: 1.2,
            inertia: 0.1338,
        };
        let (rho, l, ei) = (0.2, 0.5, 1.0);
        let m = link_modes(4, l, rho, ei, tip).unwrap();
        for j in 0..4 {
            for k in 0..4 {
                let gen = m.mass[(j, k)]
                    + tip.mass * m.tip[j] * m.tip[k]
                    + tip.inertia * m.tip_slope[j] * m.tip_slope[k];
                let w2 = (2.0 * std::f64::consts::PI * m.shapes[j].frequency).powi(2);
                if j == k {
                    assert!((gen - rho * l).abs() < 1e-10, "generalised mass {gen}");
                    assert!((m.stiffness[(j, j)] / (w2 * rho * l) - 1.0).abs() < 1e-8);
                } else {
                    assert!(gen.abs() < 1e-10, "modes {j},{k} not orthogonal: {gen}");
                    assert!(m.stiffness[(j, k)].abs() < 1e-6 * m.stiffness[(k, k)]);
                }
            }
        }
    }

    #[test]
    fn high_modes_stay_accurate() {
        let m = link_modes(8, 1.0, 1.0, 1.0, FREE).unwrap();
        for s in &m.shapes {
            let (p, p1, _) = s.eval(0.0);
            assert!(p.abs() < 1e-12 && p1.abs() < 1e-9);
            let (_, _, p2l) = s.eval(1.0);
            assert!(p2l.abs() < 1e-7 * s.beta * s.beta, "free end moment {p2l}");
        }
    }
}
