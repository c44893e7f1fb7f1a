//! Square matrices in one contiguous column-major buffer, and the element-wise passes of the
//! Magnus steps and the exponential over them, compiled for the widest vector instructions the
//! processor offers.
//!
//! faer picks its matrix-product kernels at run time (AVX-512 or AVX2 where present); the
//! passes between the products (the Gauss-point combinations of a Magnus step, the Padé sums of
//! the exponential, the balancing) are plain loops, which the compiler vectorizes only for the
//! instruction set the binary targets, SSE2 on a generic x86-64 build. [`Lanes::run`] runs such
//! a loop through `pulp`'s run-time dispatch, inside a function compiled with the detected
//! instruction set, so the loop is vectorized for it.
//!
//! Every pass performs the same floating-point operations, in the same order, as the scalar
//! loop it replaces: element-wise operations have no order to change, and no pass contracts a
//! product and a sum into one fused operation (Rust never does so implicitly). The results are
//! therefore bit-identical on every processor; only the speed differs.
//!
//! Flat storage matters as much: a faer `Mat` may pad its columns, so a pass over it runs
//! column by column; a [`Square`] is one slice of n^2 values, one loop.

use faer::{MatMut, MatRef};

/// The instruction set detected at run time, for [`Lanes::run`].
#[derive(Clone, Copy, Debug)]
pub struct Lanes(pulp::Arch);

impl Default for Lanes {
    fn default() -> Self {
        Self::detect()
    }
}

impl Lanes {
    /// Detects the widest vector instruction set of this processor that `pulp` supports.
    #[must_use]
    pub fn detect() -> Self {
        Self(pulp::Arch::new())
    }

    /// Runs `pass` inside a function compiled for the detected instruction set, so that its
    /// loops (inlined there) are vectorized for it. Every pass is written as
    /// `lanes.run(#[inline(always)] || ...)`: a closure that is not inlined into the dispatched
    /// function keeps the binary's baseline instruction set.
    // Inlined so that the dispatch adds no call of its own between a pass and its loop.
    #[inline(always)]
    pub fn run<R>(self, pass: impl FnOnce() -> R) -> R {
        self.0.dispatch(pass)
    }

    /// Runs `pass` inside a function compiled for AVX2 and FMA if the processor has them and
    /// returns its result; returns `None` without running it otherwise, so that the caller
    /// runs its baseline code. Unlike [`Self::run`] it compiles no baseline copy of `pass`:
    /// for a large pass (the residual of the exact Jacobian, `analysis::linearize`) whose
    /// baseline version exists anyway, that halves its compile time.
    #[inline(always)]
    pub fn run_wide<R>(self, pass: impl FnOnce() -> R) -> Option<R> {
        match self.0 {
            #[cfg(target_arch = "x86_64")]
            pulp::Arch::V3(simd) => Some(pulp::Simd::vectorize(simd, pass)),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }
}

/// An n x n matrix of `f64` in one contiguous column-major buffer of n^2 values.
#[derive(Clone, Debug, PartialEq)]
pub struct Square {
    n: usize,
    values: Vec<f64>,
}

impl Square {
    /// The n x n zero matrix.
    #[must_use]
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            values: vec![0.0; n * n],
        }
    }

    /// The n x n matrix with every entry `value`.
    #[must_use]
    pub fn filled(n: usize, value: f64) -> Self {
        Self {
            n,
            values: vec![value; n * n],
        }
    }

    /// The number of rows (and columns).
    #[must_use]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// A faer view of the matrix.
    #[must_use]
    pub fn mat(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.values, self.n, self.n)
    }

    /// A mutable faer view of the matrix.
    pub fn mat_mut(&mut self) -> MatMut<'_, f64> {
        MatMut::from_column_major_slice_mut(&mut self.values, self.n, self.n)
    }

    /// The n^2 values, column after column.
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The n^2 values, column after column, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Sets the matrix to the identity.
    pub fn set_identity(&mut self) {
        self.values.fill(0.0);
        for i in 0..self.n {
            self.values[i * self.n + i] = 1.0;
        }
    }

    /// Copies `src` (of the same size) into this matrix.
    pub fn copy_from(&mut self, src: &Self) {
        self.values.copy_from_slice(&src.values);
    }

    /// Copies a faer matrix of the same size into this one.
    pub fn copy_from_mat(&mut self, src: MatRef<'_, f64>) {
        self.mat_mut().copy_from(src);
    }

    /// True when every entry is finite.
    #[must_use]
    pub fn is_all_finite(&self) -> bool {
        self.values.iter().all(|v| v.is_finite())
    }

    /// The 1-norm (largest column sum of magnitudes), each column summed from the first row
    /// down; NaN if an entry is NaN.
    #[must_use]
    pub fn norm_one(&self) -> f64 {
        let mut best = 0.0_f64;
        if self.n == 0 {
            return best;
        }
        for column in self.values.chunks_exact(self.n) {
            let mut s = 0.0;
            for v in column {
                s += v.abs();
            }
            // NaN propagates through `max` only if tested explicitly.
            if s.is_nan() {
                return f64::NAN;
            }
            best = best.max(s);
        }
        best
    }
}

/// dst = x + c y.
pub fn axpy(lanes: Lanes, dst: &mut [f64], x: &[f64], c: f64, y: &[f64]) {
    lanes.run(
        #[inline(always)]
        || {
            let len = dst.len();
            let (x, y) = (&x[..len], &y[..len]);
            for i in 0..len {
                dst[i] = x[i] + c * y[i];
            }
        },
    );
}

/// dst = scale src.
pub fn scale(lanes: Lanes, dst: &mut [f64], src: &[f64], factor: f64) {
    lanes.run(
        #[inline(always)]
        || {
            let len = dst.len();
            let src = &src[..len];
            for i in 0..len {
                dst[i] = factor * src[i];
            }
        },
    );
}

/// x *= factor, in place.
pub fn scale_in_place(lanes: Lanes, x: &mut [f64], factor: f64) {
    lanes.run(
        #[inline(always)]
        || {
            for v in x.iter_mut() {
                *v *= factor;
            }
        },
    );
}

/// dst = x * factor entry by entry (`factor` a matrix of the same size).
pub fn multiply(lanes: Lanes, dst: &mut [f64], x: &[f64], factor: &[f64]) {
    lanes.run(
        #[inline(always)]
        || {
            let len = dst.len();
            let (x, factor) = (&x[..len], &factor[..len]);
            for i in 0..len {
                dst[i] = x[i] * factor[i];
            }
        },
    );
}

/// dst = x / divisor entry by entry.
pub fn divide(lanes: Lanes, dst: &mut [f64], x: &[f64], divisor: &[f64]) {
    lanes.run(
        #[inline(always)]
        || {
            let len = dst.len();
            let (x, divisor) = (&x[..len], &divisor[..len]);
            for i in 0..len {
                dst[i] = x[i] / divisor[i];
            }
        },
    );
}

/// The Magnus-6 combinations of the Gauss-point values g1, g2, g3 (balanced entry by entry by
/// `ratio` first): alpha1 = h v2, alpha2 = c2 (v3 - v1), alpha3 = c3 (v3 - 2 v2 + v1), with
/// v_k = ratio * g_k.
#[allow(clippy::too_many_arguments)]
pub fn magnus6_alphas(
    lanes: Lanes,
    gauss: [&[f64]; 3],
    ratio: &[f64],
    (h, c2, c3): (f64, f64, f64),
    alpha1: &mut [f64],
    alpha2: &mut [f64],
    alpha3: &mut [f64],
) {
    lanes.run(
        #[inline(always)]
        || {
            let len = alpha1.len();
            let (g1, g2, g3, r) = (
                &gauss[0][..len],
                &gauss[1][..len],
                &gauss[2][..len],
                &ratio[..len],
            );
            let (alpha2, alpha3) = (&mut alpha2[..len], &mut alpha3[..len]);
            for i in 0..len {
                let (v1, v2, v3) = (r[i] * g1[i], r[i] * g2[i], r[i] * g3[i]);
                alpha2[i] = c2 * (v3 - v1);
                alpha3[i] = c3 * (v3 - 2.0 * v2 + v1);
                alpha1[i] = h * v2;
            }
        },
    );
}

/// The two middle combinations of a Magnus-6 step: left = -20 alpha1 - alpha3 + c1 and
/// right = alpha2 + c2.
#[allow(clippy::too_many_arguments)]
pub fn magnus6_middle(
    lanes: Lanes,
    alpha1: &[f64],
    alpha2: &[f64],
    alpha3: &[f64],
    c1: &[f64],
    c2: &[f64],
    left: &mut [f64],
    right: &mut [f64],
) {
    lanes.run(
        #[inline(always)]
        || {
            let len = left.len();
            let (a1, a2, a3, c1, c2) = (
                &alpha1[..len],
                &alpha2[..len],
                &alpha3[..len],
                &c1[..len],
                &c2[..len],
            );
            let right = &mut right[..len];
            for i in 0..len {
                left[i] = -20.0 * a1[i] - a3[i] + c1[i];
                right[i] = a2[i] + c2[i];
            }
        },
    );
}

/// omega += alpha1 + alpha3 / 12, the last term of a Magnus-6 step.
pub fn magnus6_finish(lanes: Lanes, omega: &mut [f64], alpha1: &[f64], alpha3: &[f64]) {
    lanes.run(
        #[inline(always)]
        || {
            let len = omega.len();
            let (a1, a3) = (&alpha1[..len], &alpha3[..len]);
            for i in 0..len {
                omega[i] += a1[i] + a3[i] / 12.0;
            }
        },
    );
}

/// The Magnus-4 combinations: alpha1 = ratio * g1, alpha2 = ratio * g2.
pub fn magnus4_balance(
    lanes: Lanes,
    gauss: [&[f64]; 2],
    ratio: &[f64],
    alpha1: &mut [f64],
    alpha2: &mut [f64],
) {
    lanes.run(
        #[inline(always)]
        || {
            let len = alpha1.len();
            let (g1, g2, r) = (&gauss[0][..len], &gauss[1][..len], &ratio[..len]);
            let alpha2 = &mut alpha2[..len];
            for i in 0..len {
                alpha1[i] = r[i] * g1[i];
                alpha2[i] = r[i] * g2[i];
            }
        },
    );
}

/// omega += half (alpha1 + alpha2), the last term of a Magnus-4 step.
pub fn magnus4_finish(lanes: Lanes, omega: &mut [f64], alpha1: &[f64], alpha2: &[f64], half: f64) {
    lanes.run(
        #[inline(always)]
        || {
            let len = omega.len();
            let (a1, a2) = (&alpha1[..len], &alpha2[..len]);
            for i in 0..len {
                omega[i] += half * (a1[i] + a2[i]);
            }
        },
    );
}

/// The odd and even Padé sums of the exponential at once, from the even powers X^2, X^4, ...:
/// odd = sum_k odd_c_k X^(2k+2) + odd_diagonal I and even = sum_k even_c_k X^(2k+2) +
/// even_diagonal I, each entry summed from zero in the order of the powers and the identity's
/// term added last on the diagonal.
pub fn pade_sums(
    lanes: Lanes,
    n: usize,
    powers: &[&[f64]],
    (odd_c, odd_diagonal): (&[f64], f64),
    (even_c, even_diagonal): (&[f64], f64),
    odd: &mut [f64],
    even: &mut [f64],
) {
    lanes.run(
        #[inline(always)]
        || {
            let len = odd.len();
            let even = &mut even[..len];
            match powers {
                [p2] => {
                    let p2 = &p2[..len];
                    for i in 0..len {
                        odd[i] = 0.0 + odd_c[0] * p2[i];
                        even[i] = 0.0 + even_c[0] * p2[i];
                    }
                }
                [p2, p4] => {
                    let (p2, p4) = (&p2[..len], &p4[..len]);
                    for i in 0..len {
                        odd[i] = 0.0 + odd_c[0] * p2[i] + odd_c[1] * p4[i];
                        even[i] = 0.0 + even_c[0] * p2[i] + even_c[1] * p4[i];
                    }
                }
                [p2, p4, p6] => {
                    let (p2, p4, p6) = (&p2[..len], &p4[..len], &p6[..len]);
                    for i in 0..len {
                        odd[i] = 0.0 + odd_c[0] * p2[i] + odd_c[1] * p4[i] + odd_c[2] * p6[i];
                        even[i] = 0.0 + even_c[0] * p2[i] + even_c[1] * p4[i] + even_c[2] * p6[i];
                    }
                }
                _ => {
                    for i in 0..len {
                        let (mut o, mut e) = (0.0, 0.0);
                        for (k, p) in powers.iter().enumerate() {
                            o += odd_c[k] * p[i];
                            e += even_c[k] * p[i];
                        }
                        odd[i] = o;
                        even[i] = e;
                    }
                }
            }
            for j in 0..n {
                odd[j * n + j] += odd_diagonal;
                even[j * n + j] += even_diagonal;
            }
        },
    );
}

/// dst = sum_k c_k m_k + diagonal I: each entry summed from zero in the order of `terms`, the
/// identity's term added last on the diagonal (also when it is zero, as a scalar loop would).
pub fn combine(lanes: Lanes, n: usize, terms: &[(f64, &[f64])], diagonal: f64, dst: &mut [f64]) {
    lanes.run(
        #[inline(always)]
        || {
            let len = dst.len();
            if let [(c1, m1), (c2, m2), (c3, m3)] = terms {
                let (m1, m2, m3) = (&m1[..len], &m2[..len], &m3[..len]);
                for i in 0..len {
                    dst[i] = 0.0 + c1 * m1[i] + c2 * m2[i] + c3 * m3[i];
                }
            } else {
                dst.fill(0.0);
                for (c, m) in terms {
                    let m = &m[..len];
                    for i in 0..len {
                        dst[i] += c * m[i];
                    }
                }
            }
            for j in 0..n {
                dst[j * n + j] += diagonal;
            }
        },
    );
}

/// The Padé quotient's two sides: denominator = even - odd and numerator = even + odd.
pub fn pade_sides(
    lanes: Lanes,
    odd: &[f64],
    even: &[f64],
    denominator: &mut [f64],
    numerator: &mut [f64],
) {
    lanes.run(
        #[inline(always)]
        || {
            let len = denominator.len();
            let (odd, even, numerator) = (&odd[..len], &even[..len], &mut numerator[..len]);
            for i in 0..len {
                let (u, v) = (odd[i], even[i]);
                denominator[i] = v - u;
                numerator[i] = v + u;
            }
        },
    );
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::float_cmp)]
mod tests {
    use super::*;

    /// Deterministic values over many binades, with signed zeros and subnormals.
    fn values(len: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        (0..len)
            .map(|i| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let mantissa = (state >> 11) as f64 / (1_u64 << 53) as f64 - 0.5;
                let exponent = ((state >> 3) % 40) as i32 - 20;
                match i % 17 {
                    0 => -0.0,
                    1 => 0.0,
                    2 => f64::MIN_POSITIVE * mantissa,
                    _ => mantissa * 2.0_f64.powi(exponent),
                }
            })
            .collect()
    }

    fn same_bits(a: &[f64], b: &[f64]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.to_bits(), y.to_bits(), "{x} against {y}");
        }
    }

    #[test]
    fn magnus6_passes_equal_scalar_loops_to_the_bit() {
        let lanes = Lanes::detect();
        let len = 33 * 33;
        let (g1, g2, g3, r) = (
            values(len, 1),
            values(len, 2),
            values(len, 3),
            values(len, 4),
        );
        let (h, c2, c3) = (0.13, 1.29, 3.33);
        let mut alphas = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
        let [a1, a2, a3] = &mut alphas;
        magnus6_alphas(lanes, [&g1, &g2, &g3], &r, (h, c2, c3), a1, a2, a3);
        for i in 0..len {
            let (v1, v2, v3) = (r[i] * g1[i], r[i] * g2[i], r[i] * g3[i]);
            assert_eq!(a1[i].to_bits(), (h * v2).to_bits());
            assert_eq!(a2[i].to_bits(), (c2 * (v3 - v1)).to_bits());
            assert_eq!(a3[i].to_bits(), (c3 * (v3 - 2.0 * v2 + v1)).to_bits());
        }
        let (c1, cc2) = (values(len, 5), values(len, 6));
        let (mut left, mut right) = (vec![0.0; len], vec![0.0; len]);
        magnus6_middle(lanes, a1, a2, a3, &c1, &cc2, &mut left, &mut right);
        let expected_left: Vec<f64> = (0..len).map(|i| -20.0 * a1[i] - a3[i] + c1[i]).collect();
        let expected_right: Vec<f64> = (0..len).map(|i| a2[i] + cc2[i]).collect();
        same_bits(&left, &expected_left);
        same_bits(&right, &expected_right);
        let mut omega = values(len, 7);
        let expected: Vec<f64> = omega
            .iter()
            .enumerate()
            .map(|(i, o)| o + (a1[i] + a3[i] / 12.0))
            .collect();
        magnus6_finish(lanes, &mut omega, a1, a3);
        same_bits(&omega, &expected);
    }

    #[test]
    fn pade_passes_equal_scalar_loops_to_the_bit() {
        let lanes = Lanes::detect();
        let n = 19;
        let len = n * n;
        let powers: Vec<Vec<f64>> = (0..4).map(|k| values(len, 10 + k)).collect();
        let odd_c = [0.5, -0.25, 1.0 / 3.0, 0.125];
        let even_c = [0.75, 1.0 / 7.0, -2.0, 0.0625];
        for count in 1..=4 {
            let refs: Vec<&[f64]> = powers[..count].iter().map(Vec::as_slice).collect();
            let (mut odd, mut even) = (vec![0.0; len], vec![0.0; len]);
            pade_sums(
                lanes,
                n,
                &refs,
                (&odd_c[..count], 0.3),
                (&even_c[..count], 1.0),
                &mut odd,
                &mut even,
            );
            for i in 0..len {
                let (mut o, mut e) = (0.0, 0.0);
                for k in 0..count {
                    o += odd_c[k] * powers[k][i];
                    e += even_c[k] * powers[k][i];
                }
                if i % (n + 1) == 0 {
                    o += 0.3;
                    e += 1.0;
                }
                assert_eq!(odd[i].to_bits(), o.to_bits());
                assert_eq!(even[i].to_bits(), e.to_bits());
            }
            let (mut den, mut num) = (vec![0.0; len], vec![0.0; len]);
            pade_sides(lanes, &odd, &even, &mut den, &mut num);
            for i in 0..len {
                assert_eq!(den[i].to_bits(), (even[i] - odd[i]).to_bits());
                assert_eq!(num[i].to_bits(), (even[i] + odd[i]).to_bits());
            }
        }
    }

    #[test]
    fn square_views_and_norm() {
        let mut s = Square::zeros(3);
        s.set_identity();
        assert_eq!(s.mat(), faer::Mat::<f64>::identity(3, 3));
        s.values_mut()[1] = -4.0; // (1, 0)
        assert_eq!(s.mat()[(1, 0)], -4.0);
        assert_eq!(s.norm_one(), 5.0);
        s.values_mut()[4] = f64::NAN;
        assert!(s.norm_one().is_nan());
        assert!(!s.is_all_finite());
        let (x, d) = (values(9, 20), vec![2.0; 9]);
        let mut q = vec![0.0; 9];
        divide(Lanes::detect(), &mut q, &x, &d);
        let mut p = vec![0.0; 9];
        multiply(Lanes::detect(), &mut p, &x, &[0.5; 9]);
        same_bits(&q, &p);
    }
}
