//! Matrix exponential by scaling and squaring with diagonal Padé approximants.
//!
//! The algorithm is Higham's (SIAM J. Matrix Anal. Appl. 26, 2005): the Padé degree
//! m in {3, 5, 7, 9, 13} is the lowest whose bound theta_m on the 1-norm guarantees a backward
//! error below the unit round-off; above theta_13 the matrix is scaled by 2^-s, the degree-13
//! approximant taken, and the result squared s times. The Padé approximant is
//! r_m(A) = q_m(A)^-1 p_m(A) with p_m(x) = sum_j c_j x^j, q_m(x) = p_m(-x) and
//! c_j = (2m - j)! m! / ((2m)! j! (m - j)!); it is evaluated as (V - U)^-1 (V + U) with U the
//! odd and V the even part, one LU factorization (faer, partial pivoting) and one solve.
//!
//! All buffers live in [`ExpmWorkspace`]; nothing allocates per call.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

use super::elementwise::{self, Lanes, Square};
use super::error::StabilityError;

/// Theta_m of Higham (2005), Table 2.3: the largest 1-norm for which the degree-m Padé
/// approximant meets double precision backward error.
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068e0),
    (13, 5.371_920_351_148_152e0),
];

/// The largest number of squarings accepted: 2^1100 exceeds the f64 range, so a larger count
/// means an infinite norm.
const MAX_SQUARINGS: u32 = 1100;

/// What one exponential cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExpmInfo {
    /// Padé degree used (3, 5, 7, 9 or 13).
    pub pade_degree: usize,
    /// Number of squarings s (the matrix was scaled by 2^-s).
    pub squarings: u32,
    /// Number of n x n x n matrix products (squarings included).
    pub matrix_products: u32,
}

impl ExpmInfo {
    /// Floating-point operations of this exponential for an n x n matrix: 2 n^3 per product,
    /// 2/3 n^3 for the LU factorization and 2 n^3 for the two triangular solves with n
    /// right-hand sides.
    #[must_use]
    pub fn flops(&self, n: usize) -> f64 {
        let n3 = (n as f64).powi(3);
        2.0 * n3 * f64::from(self.matrix_products) + (2.0 / 3.0) * n3 + 2.0 * n3
    }
}

/// Buffers for [`expm`], reused across calls.
pub struct ExpmWorkspace {
    dim: usize,
    lanes: Lanes,
    scaled: Square,
    pow2: Square,
    pow4: Square,
    pow6: Square,
    pow8: Square,
    odd: Square,
    even: Square,
    tmp: Square,
    /// The input and output of [`expm`] (any strides) in flat form.
    input: Square,
    output: Square,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    stack: MemBuffer,
}

impl std::fmt::Debug for ExpmWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExpmWorkspace")
            .field("dim", &self.dim)
            .finish_non_exhaustive()
    }
}

impl ExpmWorkspace {
    /// Buffers for exponentials of `dim` x `dim` matrices.
    #[must_use]
    pub fn new(dim: usize) -> Self {
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(dim, dim, Par::Seq, faer::Spec::default()),
            solve::solve_in_place_scratch::<usize, f64>(dim, dim, Par::Seq),
        ]);
        let z = || Square::zeros(dim);
        Self {
            dim,
            lanes: Lanes::detect(),
            scaled: z(),
            pow2: z(),
            pow4: z(),
            pow6: z(),
            pow8: z(),
            odd: z(),
            even: z(),
            tmp: z(),
            input: z(),
            output: z(),
            perm: vec![0; dim],
            perm_inv: vec![0; dim],
            stack: MemBuffer::new(req),
        }
    }

    /// The matrix size these buffers serve.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.dim
    }
}

/// The diagonal Padé coefficients c_0..c_m (c_0 = 1) of exp: c_{j+1} = c_j (m - j) /
/// ((2m - j)(j + 1)).
fn pade_coefficients(m: usize) -> [f64; 14] {
    let mut c = [0.0; 14];
    c[0] = 1.0;
    for j in 0..m {
        c[j + 1] = c[j] * (m - j) as f64 / (((2 * m - j) * (j + 1)) as f64);
    }
    c
}

/// Writes exp(a) into `out` (n x n), using `ws`.
///
/// # Errors
/// [`StabilityError::DimensionMismatch`] for wrong sizes, [`StabilityError::NonFinite`] if `a`
/// holds a NaN or infinity, [`StabilityError::Singular`] if the Padé denominator is singular
/// (impossible within theta_m in exact arithmetic; reported rather than propagated as NaN).
pub fn expm(
    a: MatRef<'_, f64>,
    mut out: MatMut<'_, f64>,
    ws: &mut ExpmWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let n = ws.dim;
    for (what, rows, cols) in [
        ("expm input", a.nrows(), a.ncols()),
        ("expm output", out.nrows(), out.ncols()),
    ] {
        if rows != n || cols != n {
            return Err(StabilityError::DimensionMismatch {
                what,
                expected: n,
                found: if rows == n { cols } else { rows },
            });
        }
    }
    let mut input = std::mem::replace(&mut ws.input, Square::zeros(0));
    let mut output = std::mem::replace(&mut ws.output, Square::zeros(0));
    input.copy_from_mat(a);
    let result = expm_square(&input, &mut output, ws, par);
    if result.is_ok() {
        out.copy_from(output.mat());
    }
    ws.input = input;
    ws.output = output;
    result
}

/// [`expm`] on flat matrices of the workspace's size (the Magnus steps' form): exp(a) into
/// `out`.
///
/// # Errors
/// As [`expm`]; sizes are the caller's to get right (a mismatch is a
/// [`StabilityError::DimensionMismatch`]).
pub fn expm_square(
    a: &Square,
    out: &mut Square,
    ws: &mut ExpmWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let n = ws.dim;
    for (what, found) in [("expm input", a.dim()), ("expm output", out.dim())] {
        if found != n {
            return Err(StabilityError::DimensionMismatch {
                what,
                expected: n,
                found,
            });
        }
    }
    let lanes = ws.lanes;
    let norm = a.norm_one();
    if !norm.is_finite() {
        return Err(StabilityError::NonFinite("expm input"));
    }
    let mut degree = 13;
    let mut squarings = 0_u32;
    for &(m, theta) in &THETA {
        if norm <= theta {
            degree = m;
            break;
        }
    }
    if degree == 13 && norm > THETA[4].1 {
        let s = (norm / THETA[4].1).log2().ceil();
        if s > f64::from(MAX_SQUARINGS) {
            return Err(StabilityError::NonFinite("expm scaling"));
        }
        squarings = s as u32;
    }
    // Unscaled, X is `a` itself (1 x = x exactly).
    let scaled = squarings > 0;
    if scaled {
        elementwise::scale(
            lanes,
            ws.scaled.values_mut(),
            a.values(),
            0.5_f64.powi(squarings as i32),
        );
    }
    let c = pade_coefficients(degree);
    let mut products = 0_u32;
    {
        let x = if scaled { ws.scaled.mat() } else { a.mat() };
        matmul(ws.pow2.mat_mut(), Accum::Replace, x, x, 1.0, par);
    }
    products += 1;
    if degree >= 5 {
        matmul(
            ws.pow4.mat_mut(),
            Accum::Replace,
            ws.pow2.mat(),
            ws.pow2.mat(),
            1.0,
            par,
        );
        products += 1;
    }
    if degree >= 7 {
        matmul(
            ws.pow6.mat_mut(),
            Accum::Replace,
            ws.pow4.mat(),
            ws.pow2.mat(),
            1.0,
            par,
        );
        products += 1;
    }
    if degree == 9 {
        matmul(
            ws.pow8.mat_mut(),
            Accum::Replace,
            ws.pow6.mat(),
            ws.pow2.mat(),
            1.0,
            par,
        );
        products += 1;
    }
    if degree == 13 && squarings > 0 {
        // Fewer squarings from the norms of powers (Al-Mohy and Higham, SIAM J. Matrix Anal.
        // Appl. 31, 2009, Algorithm 3.1 without the ell correction): the backward error of the
        // degree-13 approximant is bounded through alpha_p = max(d_2p, d_2p+2), d_k =
        // ||X^k||^(1/k), with d_8 <= d_4 and d_10 <= (||X^4|| ||X^6||)^(1/10) from the powers at
        // hand. For a non-normal X, d_k is far below ||X||_1, the scaling by ||X||_1 alone.
        let n4 = ws.pow4.norm_one();
        let n6 = ws.pow6.norm_one();
        let d4 = n4.powf(0.25);
        let d6 = n6.powf(1.0 / 6.0);
        let d10 = (n4 * n6).powf(0.1);
        let eta = d6.max(d4).min(d4.max(d10));
        if eta.is_finite() && eta > 0.0 {
            let fewer = (-(eta / THETA[4].1).log2().ceil()).max(0.0) as u32;
            let fewer = fewer.min(squarings);
            if fewer > 0 {
                squarings -= fewer;
                let f = 2.0_f64.powi(fewer as i32);
                for (m, power) in [
                    (&mut ws.scaled, 1),
                    (&mut ws.pow2, 2),
                    (&mut ws.pow4, 4),
                    (&mut ws.pow6, 6),
                ] {
                    elementwise::scale_in_place(lanes, m.values_mut(), f.powi(power));
                }
            }
        }
    }
    let x = if scaled { ws.scaled.mat() } else { a.mat() };
    let (p2, p4, p6, p8) = (
        ws.pow2.values(),
        ws.pow4.values(),
        ws.pow6.values(),
        ws.pow8.values(),
    );
    if degree <= 9 {
        // U = X * (sum_{odd j} c_j X^(j-1)), V = sum_{even j} c_j X^j.
        let powers = [p2, p4, p6, p8];
        let half = degree / 2; // number of even powers above X^0
        let mut odd_c = [0.0; 4];
        let mut even_c = [0.0; 4];
        for k in 0..half {
            odd_c[k] = c[2 * k + 3];
            even_c[k] = c[2 * k + 2];
        }
        elementwise::pade_sums(
            lanes,
            n,
            &powers[..half],
            (&odd_c[..half], c[1]),
            (&even_c[..half], c[0]),
            ws.tmp.values_mut(),
            ws.even.values_mut(),
        );
        matmul(ws.odd.mat_mut(), Accum::Replace, x, ws.tmp.mat(), 1.0, par);
        products += 1;
    } else {
        // Degree 13 with three powers: U = X [X6 (c13 X6 + c11 X4 + c9 X2) + c7 X6 + c5 X4 +
        // c3 X2 + c1 I], V = X6 (c12 X6 + c10 X4 + c8 X2) + c6 X6 + c4 X4 + c2 X2 + c0 I.
        elementwise::combine(
            lanes,
            n,
            &[(c[13], p6), (c[11], p4), (c[9], p2)],
            0.0,
            ws.tmp.values_mut(),
        );
        elementwise::combine(
            lanes,
            n,
            &[(c[7], p6), (c[5], p4), (c[3], p2)],
            c[1],
            ws.odd.values_mut(),
        );
        matmul(
            ws.odd.mat_mut(),
            Accum::Add,
            ws.pow6.mat(),
            ws.tmp.mat(),
            1.0,
            par,
        );
        let (p2, p4, p6) = (ws.pow2.values(), ws.pow4.values(), ws.pow6.values());
        elementwise::combine(
            lanes,
            n,
            &[(c[12], p6), (c[10], p4), (c[8], p2)],
            0.0,
            ws.tmp.values_mut(),
        );
        elementwise::combine(
            lanes,
            n,
            &[(c[6], p6), (c[4], p4), (c[2], p2)],
            c[0],
            ws.even.values_mut(),
        );
        matmul(
            ws.even.mat_mut(),
            Accum::Add,
            ws.pow6.mat(),
            ws.tmp.mat(),
            1.0,
            par,
        );
        // tmp <- odd, odd <- X * tmp
        ws.tmp.copy_from(&ws.odd);
        let x = if scaled { ws.scaled.mat() } else { a.mat() };
        matmul(ws.odd.mat_mut(), Accum::Replace, x, ws.tmp.mat(), 1.0, par);
        products += 3;
    }
    // Solve (V - U) R = (V + U): tmp <- V - U (factorized), out <- V + U.
    elementwise::pade_sides(
        lanes,
        ws.odd.values(),
        ws.even.values(),
        ws.tmp.values_mut(),
        out.values_mut(),
    );
    let stack = MemStack::new(&mut ws.stack);
    let (_, perm) = factor::lu_in_place(
        ws.tmp.mat_mut(),
        &mut ws.perm,
        &mut ws.perm_inv,
        par,
        stack,
        faer::Spec::default(),
    );
    for i in 0..n {
        if ws.tmp.values()[i * n + i] == 0.0 {
            return Err(StabilityError::Singular("Padé denominator of expm"));
        }
    }
    solve::solve_in_place(ws.tmp.mat(), ws.tmp.mat(), perm, out.mat_mut(), par, stack);
    for _ in 0..squarings {
        ws.tmp.copy_from(out);
        matmul(
            out.mat_mut(),
            Accum::Replace,
            ws.tmp.mat(),
            ws.tmp.mat(),
            1.0,
            par,
        );
        products += 1;
    }
    Ok(ExpmInfo {
        pade_degree: degree,
        squarings,
        matrix_products: products,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use faer::Mat;
    use faer::linalg::solvers::DenseSolveCore;

    fn norm_one(a: MatRef<'_, f64>) -> f64 {
        let mut s = Square::zeros(a.nrows());
        s.copy_from_mat(a);
        s.norm_one()
    }

    /// exp of a 2x2 rotation generator [[0, -w], [w, 0]] is the rotation by w.
    #[test]
    fn rotation_generator_gives_rotation() {
        let mut ws = ExpmWorkspace::new(2);
        for w in [1e-3, 0.1, 0.9, 2.0, 5.0, 40.0] {
            let a = faer::mat![[0.0, -w], [w, 0.0]];
            let mut e = Mat::zeros(2, 2);
            let info = expm(a.as_ref(), e.as_mut(), &mut ws, Par::Seq).unwrap();
            let (s, c) = f64::sin_cos(w);
            let expected = faer::mat![[c, -s], [s, c]];
            // Backward error ~u per squaring level: forward error grows like 2^s u.
            let tol = 4.0 * f64::EPSILON * (1.0 + f64::from(info.squarings)) * w.max(1.0);
            assert!((&e - &expected).norm_max() < tol, "w = {w}: {info:?}");
        }
    }

    /// exp of a diagonalizable matrix V D V^-1 equals V exp(D) V^-1, for each Padé degree.
    #[test]
    fn diagonalizable_matches_eigen_form() {
        let n = 4;
        let v = faer::mat![
            [1.0, 0.2, -0.3, 0.1],
            [0.0, 1.0, 0.4, -0.2],
            [0.3, -0.1, 1.0, 0.5],
            [0.1, 0.2, 0.0, 1.0]
        ];
        let v_inv = v.as_ref().partial_piv_lu().inverse();
        let mut ws = ExpmWorkspace::new(n);
        let d_unit = [-1.0, 0.5, 2.0, -3.0];
        let diag = |f: &dyn Fn(f64) -> f64| {
            Mat::from_fn(n, n, |i, j| if i == j { f(d_unit[i]) } else { 0.0 })
        };
        let unit_norm = norm_one((&v * diag(&|x| x) * &v_inv).as_ref());
        // 1-norms just below each theta_m select each degree; 40 forces squarings.
        for (target_norm, degree) in [
            (0.014, 3),
            (0.25, 5),
            (0.94, 7),
            (2.0, 9),
            (5.3, 13),
            (40.0, 13),
        ] {
            let scale = target_norm / unit_norm;
            let a = &v * diag(&|x| x * scale) * &v_inv;
            let expected = &v * diag(&|x| (x * scale).exp()) * &v_inv;
            let mut e = Mat::zeros(n, n);
            let info = expm(a.as_ref(), e.as_mut(), &mut ws, Par::Seq).unwrap();
            assert_eq!(info.pade_degree, degree, "norm {target_norm}");
            let rel = (&e - &expected).norm_max() / expected.norm_max();
            // Condition of the eigenvector basis (~2) times the growth over squarings.
            assert!(
                rel < 1e-14 * (1.0 + f64::from(info.squarings)),
                "norm {target_norm}: {rel:e}"
            );
        }
    }

    #[test]
    fn rejects_non_finite_input() {
        let mut ws = ExpmWorkspace::new(2);
        let a = faer::mat![[f64::NAN, 0.0], [0.0, 1.0]];
        let mut e = Mat::zeros(2, 2);
        assert_eq!(
            expm(a.as_ref(), e.as_mut(), &mut ws, Par::Seq),
            Err(StabilityError::NonFinite("expm input"))
        );
    }
}
