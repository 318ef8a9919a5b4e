//! Small dense kernels on slices for the arm's vectors and matrices (4 to a few dozen
//! entries, column-major). nalgebra's dynamically sized routines spend more instructions on
//! dimension bookkeeping than on the arithmetic at these sizes (docs/performance.md, callgrind):
//! the right-hand side, evaluated millions of times, uses these instead.

/// `x . y` over the common length.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Overwrites the lower triangle of the `n x n` column-major `l` (holding a symmetric
/// matrix's lower triangle) with its factorisation `L D L'`: `L` unit lower triangular below
/// the diagonal, `D` on it. `false` if the matrix is not positive definite (or not finite);
/// `l` is then garbage. `L D L'` rather than Cholesky's `L L'`: at these sizes the time is
/// the serial chain of square roots and divisions from one column to the next (perf), and
/// this has no square root and one division per column.
pub fn ldlt_in_place(l: &mut [f64], n: usize) -> bool {
    // Sizes the arms have run a copy with `n` a constant, which the compiler unrolls.
    match n {
        2 => ldlt_n(l, 2),
        4 => ldlt_n(l, 4),
        6 => ldlt_n(l, 6),
        _ => ldlt_n(l, n),
    }
}

#[inline(always)]
fn ldlt_n(l: &mut [f64], n: usize) -> bool {
    let l = &mut l[..n * n];
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let col = &mut rest[..n];
        // col[i] -= sum_k<j L_ik D_k L_jk, for i >= j
        for k in 0..j {
            let lk = &done[k * n..(k + 1) * n];
            let w = lk[j] * lk[k];
            for (x, y) in col[j..].iter_mut().zip(&lk[j..]) {
                *x -= y * w;
            }
        }
        let d = col[j];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d;
        for x in &mut col[j + 1..] {
            *x *= inv;
        }
    }
    true
}

/// Solves `L D L' x = b` in place (`x` holds `b` on entry), from [`ldlt_in_place`]. The
/// divisions by `D` are independent of each other (one pass between the two triangular
/// sweeps), so they overlap instead of forming a chain.
pub fn ldlt_solve(l: &[f64], n: usize, x: &mut [f64]) {
    match n {
        2 => solve_n(l, 2, x),
        4 => solve_n(l, 4, x),
        6 => solve_n(l, 6, x),
        _ => solve_n(l, n, x),
    }
}

#[inline(always)]
fn solve_n(l: &[f64], n: usize, x: &mut [f64]) {
    let (l, x) = (&l[..n * n], &mut x[..n]);
    for j in 0..n {
        let xj = x[j];
        for (xi, lij) in x[j + 1..n].iter_mut().zip(&l[j * n + j + 1..(j + 1) * n]) {
            *xi -= lij * xj;
        }
    }
    for (j, xj) in x.iter_mut().enumerate() {
        *xj /= l[j * n + j];
    }
    for j in (0..n).rev() {
        x[j] -= dot(&l[j * n + j + 1..(j + 1) * n], &x[j + 1..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Against nalgebra's Cholesky on a random SPD matrix: `L sqrt(D)` is its factor, and the
    /// solutions agree.
    #[test]
    fn ldlt_agrees_with_nalgebra_cholesky() {
        for n in [1, 2, 4, 6, 11] {
            let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
            let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.5;
            let b: Vec<f64> = (0..n).map(|i| i as f64 - 1.5).collect();
            let mut l = spd.clone();
            assert!(ldlt_in_place(l.as_mut_slice(), n));
            let reference = spd.clone().cholesky().unwrap();
            let lr = reference.l();
            for j in 0..n {
                let root = l[(j, j)].sqrt();
                assert!((root - lr[(j, j)]).abs() < 1e-12, "sqrt D[{j}]");
                for i in j + 1..n {
                    assert!((l[(i, j)] * root - lr[(i, j)]).abs() < 1e-12, "L[{i},{j}]");
                }
            }
            let mut x = b.clone();
            ldlt_solve(l.as_slice(), n, &mut x);
            let xr = reference.solve(&nalgebra::DVector::from_vec(b));
            for i in 0..n {
                assert!((x[i] - xr[i]).abs() < 1e-10 * xr.amax().max(1.0));
            }
        }
    }

    #[test]
    fn ldlt_refuses_indefinite_and_nan() {
        let mut m = vec![1.0, 2.0, 2.0, 1.0]; // eigenvalues 3, -1
        assert!(!ldlt_in_place(&mut m, 2));
        let mut m = vec![f64::NAN, 0.0, 0.0, 1.0];
        assert!(!ldlt_in_place(&mut m, 2));
        let mut m = vec![1.0, 0.0, 0.0, 0.0];
        assert!(!ldlt_in_place(&mut m, 2));
    }
}
