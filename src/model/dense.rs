//! Small dense linear algebra over any [`Real`] scalar (dual numbers included), on row-major
//! slices: LU with partial pivoting and its solve. The Peters-He gain matrices are solved with
//! it inside the residual, where faer (f64 only) cannot go.
//!
//! Matrix types of the crate: faer's `Mat` at module boundaries (Jacobians, the trim orbit,
//! the stability workspaces); inside the model nalgebra matrices (the wing and blade structure)
//! and these row-major slices (inside the residual, generic over the scalar). The conversion
//! edges, each commented where it happens: `analysis::linearize` (residual derivatives into
//! faer matrices), `model::wing::symmetric_generalized_eigen` (nalgebra to faer and back for
//! the eigensolver), and the output files (`cli::linearize`'s JSON, the store's warm start in
//! `sweep::running::evaluator`). See docs/ARCHITECTURE.md.

use super::scalar::Real;

/// In-place LU factorization with partial pivoting (by value) of the `n x n` row-major `a`;
/// false if a pivot is zero or negligible against the largest entry.
pub fn lu_factor<T: Real>(a: &mut [T], n: usize, pivots: &mut [usize]) -> bool {
    let scale = a.iter().fold(0.0_f64, |acc, v| acc.max(v.re().abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return n == 0;
    }
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].re().abs();
        for i in k + 1..n {
            let v = a[i * n + k].re().abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        // Negated so that a NaN pivot also counts as singular.
        if best.partial_cmp(&(1e-14 * scale)) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        pivots[k] = p;
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let factor = a[i * n + k] / pivot;
            a[i * n + k] = factor;
            for c in k + 1..n {
                let upper = a[k * n + c];
                a[i * n + c] -= factor * upper;
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the `f64` factors of [`lu_factor`], for a vector `b` of any
/// [`Real`] (each derivative direction of a dual `b` is solved with the same factors).
pub fn lu_solve<T: Real>(a: &[f64], n: usize, pivots: &[usize], b: &mut [T]) {
    for (k, &p) in pivots.iter().enumerate().take(n) {
        if p != k {
            b.swap(k, p);
        }
    }
    for i in 0..n {
        let mut sum = b[i];
        for k in 0..i {
            sum -= b[k] * a[i * n + k];
        }
        b[i] = sum;
    }
    for i in (0..n).rev() {
        let mut sum = b[i];
        for k in i + 1..n {
            sum -= b[k] * a[i * n + k];
        }
        b[i] = sum / a[i * n + i];
    }
}

/// Solves `A(p) x = b` for a matrix `a` and right side `b` of any [`Real`] (dual numbers: both
/// carry derivatives with respect to parameters `p`) with one `f64` factorization: the value
/// `x_0 = A_0^-1 b_0` and each derivative direction from the implicit-function identity
/// `A_0 dx = db - dA x_0`, all with the factors of `A_0`, the matrix of values. `factors`
/// (`n x n`) and `pivots` receive that factorization; `values` is scratch of length `n`.
/// False if `A_0` is singular ([`lu_factor`]). For `f64` the result is [`lu_solve`]'s.
pub fn solve_by_value_factors<T: Real>(
    a: &[T],
    n: usize,
    factors: &mut [f64],
    pivots: &mut [usize],
    values: &mut [f64],
    b: &mut [T],
) -> bool {
    for (f, v) in factors.iter_mut().zip(a) {
        *f = v.re();
    }
    if !lu_factor(factors, n, pivots) {
        return false;
    }
    lu_solve_into_values(factors, n, pivots, b, values);
    // b - (A - A_0) x_0: the values of b are kept, the derivatives get -dA x_0.
    for (i, bi) in b.iter_mut().enumerate().take(n) {
        let mut correction = T::zero();
        for (aij, &xj) in a[i * n..(i + 1) * n].iter().zip(values.iter()) {
            correction += (*aij - T::cst(aij.re())) * xj;
        }
        *bi -= correction;
    }
    lu_solve(factors, n, pivots, b);
    true
}

/// The values of `b` solved with `f64` factors into `x`.
fn lu_solve_into_values<T: Real>(
    factors: &[f64],
    n: usize,
    pivots: &[usize],
    b: &[T],
    x: &mut [f64],
) {
    for (xi, bi) in x.iter_mut().zip(b) {
        *xi = bi.re();
    }
    lu_solve(factors, n, pivots, &mut x[..n]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        // A needs a row swap at the first step; x = (1, -2, 3).
        let a0 = [0.0, 2.0, 1.0, 4.0, -1.0, 0.5, 2.0, 3.0, -2.0];
        let x = [1.0, -2.0, 3.0];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|k| a0[i * 3 + k] * x[k]).sum();
        }
        let mut a = a0;
        let mut piv = [0; 3];
        assert!(lu_factor(&mut a, 3, &mut piv));
        lu_solve(&a, 3, &piv, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn lu_rejects_a_singular_matrix() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut piv = [0; 2];
        assert!(!lu_factor(&mut a, 2, &mut piv));
    }
}
