//! Small dense kernels on slices for the arm's vectors and matrices (4 to a few dozen
//! entries, column-major). nalgebra's dynamically sized routines spend more instructions on
//! dimension bookkeeping than on the arithmetic at these sizes (docs/performance.md, callgrind):
//! the right-hand side, evaluated millions of times, uses these instead. Generic over the
//! scalar ([`Real`]): `f64`, or dual numbers for exact derivatives.

use crate::scalar::Real;

/// `x . y` over the common length. The lengths of a link's modal vectors (1 to 4 in the
/// papers) take a straight-line path: the loop's control cost more than its arithmetic
/// (callgrind). The same sum from the left, so the same bits.
#[inline]
pub fn dot<T: Real>(x: &[T], y: &[T]) -> T {
    dot_by(x, y, |a, b| a * b)
}

/// `c . y` of constants `c` (the model's integrals) and numbers `y`: [`dot`]'s sum, term by
/// term `y_i c_i` (the same bits as `c_i y_i` for `f64`).
#[inline]
pub fn dot_c<T: Real>(c: &[f64], y: &[T]) -> T {
    dot_by(c, y, |a, b| b * a)
}

/// The sum of `term(x_i, y_i)` over the common length, from the left, short lengths unrolled.
#[inline(always)]
fn dot_by<A: Copy, T: Real>(x: &[A], y: &[T], term: impl Fn(A, T) -> T) -> T {
    match (x, y) {
        ([a], [b, ..]) | ([a, ..], [b]) => term(*a, *b),
        ([a0, a1], [b0, b1, ..]) | ([a0, a1, ..], [b0, b1]) => term(*a0, *b0) + term(*a1, *b1),
        _ => x.iter().zip(y).map(|(a, b)| term(*a, *b)).sum(),
    }
}

/// Overwrites the lower triangle of the `n x n` column-major `l` (holding a symmetric
/// matrix's lower triangle) with its factorisation `L D L'`: `L` unit lower triangular below
/// the diagonal, `D` on it. `false` if the matrix is not positive definite (or not finite);
/// `l` is then garbage. `L D L'` rather than Cholesky's `L L'`: at these sizes the time is
/// the serial chain of square roots and divisions from one column to the next (perf), and
/// this has no square root and one division per column.
pub fn ldlt_in_place<T: Real>(l: &mut [T], n: usize) -> bool {
    // The sizes of the papers' arms (6 and 4 coordinates, 2 for a rigid nominal model).
    match n {
        2 => ldlt_fixed::<_, 2>(l),
        4 => ldlt_fixed::<_, 4>(l),
        6 => ldlt_fixed::<_, 6>(l),
        _ => ldlt_n(l, n),
    }
}

/// The sizes the arms have, on arrays: every index is in range by its type, so the
/// compiler unrolls and vectorises the loops (callgrind at 6x6: about 270 instructions
/// against 1,450 for the slice loops with `n` a constant).
// Indices, as in the formulas: both operands of each update are indexed.
#[allow(clippy::needless_range_loop)]
#[inline(never)]
fn ldlt_fixed<T: Real, const N: usize>(l: &mut [T]) -> bool {
    let (cols, _) = l[..N * N].as_chunks_mut::<N>();
    let a: &mut [[T; N]; N] = cols.try_into().expect("N columns");
    let mut ok = true;
    for j in 0..N {
        for k in 0..j {
            let w = a[k][j] * a[k][k];
            for i in j..N {
                let x = a[k][i] * w;
                a[j][i] -= x;
            }
        }
        let d = a[j][j];
        // No early return: a branch per column costs more than finishing on garbage.
        ok &= d.re() > 0.0 && d.re() < f64::INFINITY;
        let inv = T::from_f64(1.0) / d;
        for i in j + 1..N {
            a[j][i] *= inv;
        }
    }
    ok
}

/// Any size (the same arithmetic in the same order as [`ldlt_fixed`]).
fn ldlt_n<T: Real>(l: &mut [T], n: usize) -> bool {
    let l = &mut l[..n * n];
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let col = &mut rest[..n];
        // col[i] -= sum_k<j L_ik D_k L_jk, for i >= j
        for k in 0..j {
            let lk = &done[k * n..(k + 1) * n];
            let w = lk[j] * lk[k];
            for (x, y) in col[j..].iter_mut().zip(&lk[j..]) {
                *x -= *y * w;
            }
        }
        let d = col[j];
        if !(d.re() > 0.0 && d.re().is_finite()) {
            return false;
        }
        let inv = T::from_f64(1.0) / d;
        for x in &mut col[j + 1..] {
            *x *= inv;
        }
    }
    true
}

/// Solves `L D L' x = b` in place (`x` holds `b` on entry), from [`ldlt_in_place`]. The
/// divisions by `D` are independent of each other (one pass between the two triangular
/// sweeps), so they overlap instead of forming a chain.
pub fn ldlt_solve<T: Real>(l: &[T], n: usize, x: &mut [T]) {
    match n {
        2 => solve_fixed::<_, 2>(l, x),
        4 => solve_fixed::<_, 4>(l, x),
        6 => solve_fixed::<_, 6>(l, x),
        _ => solve_n(l, n, x),
    }
}

#[allow(clippy::needless_range_loop)]
#[inline(never)]
fn solve_fixed<T: Real, const N: usize>(l: &[T], x: &mut [T]) {
    let (cols, _) = l[..N * N].as_chunks::<N>();
    let a: &[[T; N]; N] = cols.try_into().expect("N columns");
    let x: &mut [T; N] = (&mut x[..N]).try_into().expect("N entries");
    for j in 0..N {
        for i in j + 1..N {
            let y = a[j][i] * x[j];
            x[i] -= y;
        }
    }
    for j in 0..N {
        x[j] = x[j] / a[j][j];
    }
    for j in (0..N).rev() {
        let s: T = (j + 1..N).map(|i| a[j][i] * x[i]).sum();
        x[j] -= s;
    }
}

fn solve_n<T: Real>(l: &[T], n: usize, x: &mut [T]) {
    let (l, x) = (&l[..n * n], &mut x[..n]);
    for j in 0..n {
        let xj = x[j];
        for (xi, lij) in x[j + 1..n].iter_mut().zip(&l[j * n + j + 1..(j + 1) * n]) {
            *xi -= *lij * xj;
        }
    }
    for (j, xj) in x.iter_mut().enumerate() {
        *xj = *xj / l[j * n + j];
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

    /// The fixed-size copies and the any-size loops are one algorithm: same bits.
    #[test]
    fn fixed_sizes_equal_the_general_loops_bit_for_bit() {
        fn check<const N: usize>() {
            let a = DMatrix::from_fn(N, N, |i, j| ((i * 5 + j * 11) % 7) as f64 / 3.0 - 1.0);
            let spd = &a * a.transpose() + DMatrix::identity(N, N) * 0.25;
            let (mut fixed, mut general) = (spd.clone(), spd);
            assert!(ldlt_fixed::<f64, N>(fixed.as_mut_slice()));
            assert!(ldlt_n(general.as_mut_slice(), N));
            let mut x: Vec<f64> = (0..N).map(|i| 0.3 * i as f64 - 0.7).collect();
            let mut y = x.clone();
            solve_fixed::<f64, N>(fixed.as_slice(), &mut x);
            solve_n(general.as_slice(), N, &mut y);
            for j in 0..N {
                for i in j..N {
                    assert_eq!(
                        fixed[(i, j)].to_bits(),
                        general[(i, j)].to_bits(),
                        "{N}: L[{i},{j}]"
                    );
                }
                assert_eq!(x[j].to_bits(), y[j].to_bits(), "{N}: x[{j}]");
            }
        }
        check::<2>();
        check::<4>();
        check::<6>();
    }

    /// The short paths of `dot` are the loop's sum, bit for bit (including the sign of zero).
    #[test]
    fn dot_short_paths_equal_the_loop() {
        let loop_dot = |x: &[f64], y: &[f64]| -> f64 { x.iter().zip(y).map(|(a, b)| a * b).sum() };
        let v = [0.3, -1.7, 2.9e-9, -0.0, 0.0, 1e300, -4.1];
        for i in 0..v.len() {
            for j in 0..v.len() {
                for (x, y) in [
                    (vec![v[i]], vec![v[j], 1.0]),
                    (vec![v[i], v[j]], vec![v[j], v[i]]),
                    (vec![v[i], v[j], 0.5], vec![v[j], v[i]]),
                    (vec![v[j]], vec![v[i]]),
                ] {
                    assert_eq!(
                        dot(&x, &y).to_bits(),
                        loop_dot(&x, &y).to_bits(),
                        "{x:?} . {y:?}"
                    );
                }
            }
        }
        assert_eq!(dot(&[], &[1.0]).to_bits(), loop_dot(&[], &[1.0]).to_bits());
    }

    #[test]
    fn ldlt_refuses_indefinite_and_nan() {
        // Sizes 2 (fixed) and 3 (general).
        let mut m = vec![1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 2.0, 1.0];
        assert!(!ldlt_in_place(&mut m, 3));
        let mut m = vec![f64::INFINITY, 0.0, 0.0, 1.0];
        assert!(!ldlt_in_place(&mut m, 2));
        let mut m = vec![1.0, 2.0, 2.0, 1.0]; // eigenvalues 3, -1
        assert!(!ldlt_in_place(&mut m, 2));
        let mut m = vec![f64::NAN, 0.0, 0.0, 1.0];
        assert!(!ldlt_in_place(&mut m, 2));
        let mut m = vec![1.0, 0.0, 0.0, 0.0];
        assert!(!ldlt_in_place(&mut m, 2));
    }
}
