//! Forward-mode dual numbers: a value and `N` directional derivatives, propagated together.
//!
//! This is the one dual-number implementation of the crate. A Jacobian of `m` columns costs
//! `ceil(m / N)` evaluations of the residual: the value computations (the kinematic chain, the
//! trigonometric and square-root calls of the blade-element loads) run once per evaluation and
//! the `N` derivatives ride along. [`Dual`] is the width-1 case (`DualVec<1>`), one directional
//! derivative, for tests and one-off derivatives. Each derivative component sees exactly the
//! operations a width-1 dual with the same seed sees, so a Jacobian column does not depend on the
//! width nor on which lane it was seeded in (test
//! `model_jacobian_time::multi_direction_jacobian_equals_single_direction_duals_exactly`).

use super::scalar::Real;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// `re + sum_k eps[k] d_k` with `d_j d_k = 0`: a value and `N` directional derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualVec<const N: usize> {
    /// The value.
    pub re: f64,
    /// The directional derivatives.
    pub eps: [f64; N],
}

impl<const N: usize> Default for DualVec<N> {
    #[inline(always)]
    fn default() -> Self {
        Self {
            re: 0.0,
            eps: [0.0; N],
        }
    }
}

impl<const N: usize> DualVec<N> {
    /// A constant (all derivatives zero).
    #[must_use]
    #[inline(always)]
    pub const fn constant(re: f64) -> Self {
        Self { re, eps: [0.0; N] }
    }

    /// The value `re` seeded in direction `k` (derivative 1 there, 0 elsewhere).
    #[must_use]
    #[inline(always)]
    pub fn seeded(re: f64, k: usize) -> Self {
        let mut eps = [0.0; N];
        eps[k] = 1.0;
        Self { re, eps }
    }

    /// The derivatives of `atan2(self, x)` (its value left zero).
    #[inline(always)]
    fn atan2_slopes(self, x: Self) -> Self {
        let r2 = self.re * self.re + x.re * x.re;
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps).zip(x.eps) {
            *e = (x.re * a - self.re * b) / r2;
        }
        Self { re: 0.0, eps }
    }

    /// `f(re)` with derivative `f'(re) * eps` (chain rule).
    #[inline(always)]
    fn chain(self, value: f64, slope: f64) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e *= slope;
        }
        Self { re: value, eps }
    }
}

/// A dual number with one directional derivative: `re + eps d`, `d^2 = 0`.
pub type Dual = DualVec<1>;

impl DualVec<1> {
    /// A width-1 dual with the given value and derivative.
    #[must_use]
    #[inline(always)]
    pub const fn new(re: f64, derivative: f64) -> Self {
        Self {
            re,
            eps: [derivative],
        }
    }
    /// The variable of differentiation: value `re`, derivative 1.
    #[must_use]
    #[inline(always)]
    pub const fn var(re: f64) -> Self {
        Self::new(re, 1.0)
    }
    /// The one directional derivative.
    #[must_use]
    #[inline(always)]
    pub const fn derivative(self) -> f64 {
        self.eps[0]
    }
}

impl<const N: usize> PartialOrd for DualVec<N> {
    #[inline(always)]
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&other.re)
    }
}

impl<const N: usize> Add for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.re += o.re;
        for (a, b) in self.eps.iter_mut().zip(o.eps) {
            *a += b;
        }
        self
    }
}
impl<const N: usize> Sub for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.re -= o.re;
        for (a, b) in self.eps.iter_mut().zip(o.eps) {
            *a -= b;
        }
        self
    }
}
impl<const N: usize> Mul for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps).zip(o.eps) {
            *e = a * o.re + self.re * b;
        }
        Self {
            re: self.re * o.re,
            eps,
        }
    }
}
impl<const N: usize> Div for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let q = self.re / o.re;
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps).zip(o.eps) {
            *e = (a - q * b) / o.re;
        }
        Self { re: q, eps }
    }
}
impl<const N: usize> Neg for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        for e in &mut self.eps {
            *e = -*e;
        }
        self
    }
}
impl<const N: usize> Add<f64> for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: f64) -> Self {
        self.re += o;
        self
    }
}
impl<const N: usize> Sub<f64> for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: f64) -> Self {
        self.re -= o;
        self
    }
}
impl<const N: usize> Mul<f64> for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, o: f64) -> Self {
        self.re *= o;
        for e in &mut self.eps {
            *e *= o;
        }
        self
    }
}
impl<const N: usize> Div<f64> for DualVec<N> {
    type Output = Self;
    #[inline(always)]
    fn div(mut self, o: f64) -> Self {
        self.re /= o;
        for e in &mut self.eps {
            *e /= o;
        }
        self
    }
}
impl<const N: usize> AddAssign for DualVec<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const N: usize> SubAssign for DualVec<N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<const N: usize> MulAssign for DualVec<N> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<const N: usize> DivAssign for DualVec<N> {
    #[inline(always)]
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}

impl<const N: usize> Real for DualVec<N> {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn tan(self) -> Self {
        let t = self.re.tan();
        self.chain(t, 1.0 + t * t)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        let mut out = self;
        out.re = s;
        for e in &mut out.eps {
            *e /= 2.0 * s;
        }
        out
    }
    #[inline(always)]
    fn abs(self) -> Self {
        if self.re < 0.0 { -self } else { self }
    }
    #[inline(always)]
    fn sin_values(re: f64) -> (f64, f64) {
        re.sin_cos()
    }
    #[inline(always)]
    fn sin_with(self, sin_re: f64, cos_re: f64) -> Self {
        self.chain(sin_re, cos_re)
    }
    #[inline(always)]
    fn atan2_with(self, x: Self, angle_re: f64) -> Self {
        let mut out = self.atan2_slopes(x);
        out.re = angle_re;
        out
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let mut out = self.atan2_slopes(x);
        out.re = self.re.atan2(x.re);
        out
    }
    #[inline(always)]
    fn atan(self) -> Self {
        let mut out = self;
        out.re = self.re.atan();
        for e in &mut out.eps {
            *e /= 1.0 + self.re * self.re;
        }
        out
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        let mut out = self;
        out.re = self.re.ln();
        for e in &mut out.eps {
            *e /= self.re;
        }
        out
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Self::cst(1.0);
        }
        let p = self.re.powi(n - 1);
        let mut out = self;
        out.re = p * self.re;
        for e in &mut out.eps {
            *e = *e * f64::from(n) * p;
        }
        out
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        self.re.is_finite() && self.eps.iter().all(|e| e.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Richardson-extrapolated central difference: truncation O(h^4), round-off ~ eps / h.
    fn central(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-3 * (1.0 + x.abs());
        let d = |h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
        (4.0 * d(h / 2.0) - d(h)) / 3.0
    }

    /// Every operation of [`Real`] in one smooth function of two variables (`abs` away from its
    /// kink at the sample points).
    fn generic_fn<T: Real>(x: T, y: T) -> T {
        let z = T::cst(0.7) - x * 0.3 + y * y;
        (x.sin() * y.cos() + x.sqrt() * z.exp()) / (T::one() + x.sq()) + z.atan2(x) + x.powi(3).ln()
            - y.tan()
            + (x * y).atan()
            - (x - y * 2.0).abs() / 3.0
            + x.tan()
            - (y - 1.0) * (x + 2.0)
    }

    const POINTS: [(f64, f64); 3] = [(0.3, 0.2), (0.9, -0.4), (1.4, 0.1)];

    /// Each lane of a width-3 dual is the directional derivative along its seed, against central
    /// differences of the `f64` function along the same direction.
    #[test]
    fn every_lane_matches_the_central_difference_along_its_direction() {
        let directions = [(1.0, 0.0), (0.0, 1.0), (0.5, -2.0)];
        for &(x, y) in &POINTS {
            let v = generic_fn(
                DualVec::<3> {
                    re: x,
                    eps: directions.map(|d| d.0),
                },
                DualVec::<3> {
                    re: y,
                    eps: directions.map(|d| d.1),
                },
            );
            assert!((v.re - generic_fn(x, y)).abs() < 1e-15);
            for (k, &(dx, dy)) in directions.iter().enumerate() {
                let fd = central(|t| generic_fn(x + t * dx, y + t * dy), 0.0);
                // Extrapolated differences with h ~ 1e-3: h^4 |f^(5)| / 120 ~ 1e-10 even near
                // the tan pole at x = 1.4 (|f^(5)| ~ 1e4 there), round-off 1e-16 / 1e-3 ~ 1e-13.
                assert!(
                    (v.eps[k] - fd).abs() < 1e-8 * (1.0 + fd.abs()),
                    "({x}, {y}) lane {k}: {} vs {fd}",
                    v.eps[k]
                );
            }
        }
    }

    /// The width-1 dual gives the same derivative as the central difference too.
    #[test]
    fn width_one_dual_matches_the_central_difference() {
        for &(x, y) in &POINTS {
            let d = generic_fn(Dual::var(x), Dual::cst(y));
            assert!((d.re - generic_fn(x, y)).abs() < 1e-15);
            let fd = central(|t| generic_fn(t, y), x);
            assert!(
                (d.derivative() - fd).abs() < 1e-8 * (1.0 + fd.abs()),
                "{x}: {} vs {fd}",
                d.derivative()
            );
        }
    }

    /// Lanes do not mix: each lane of a width-3 dual equals, bit for bit, the width-1 dual seeded
    /// with that lane's direction alone (the same operations in the same order).
    #[test]
    fn every_lane_equals_the_width_one_dual_with_its_seed() {
        for &(x, y) in &POINTS {
            let v = generic_fn(
                DualVec::<3> {
                    re: x,
                    eps: [1.0, 0.0, 0.5],
                },
                DualVec::<3> {
                    re: y,
                    eps: [0.0, 1.0, -2.0],
                },
            );
            let dx = generic_fn(Dual::new(x, 1.0), Dual::new(y, 0.0));
            let dy = generic_fn(Dual::new(x, 0.0), Dual::new(y, 1.0));
            let dm = generic_fn(Dual::new(x, 0.5), Dual::new(y, -2.0));
            assert_eq!(v.re, dx.re);
            assert_eq!(v.eps, [dx.derivative(), dy.derivative(), dm.derivative()]);
        }
    }
}
