//! A forward-mode dual number carrying `N` directional derivatives at once.
//!
//! [`super::scalar::Dual`] carries one direction, so a Jacobian of `m` columns costs `m`
//! evaluations of the residual, each repeating every value computation (the kinematic chain,
//! the trigonometric and square-root calls of the blade-element loads). [`DualVec`] evaluates
//! the value once and propagates `N` derivatives through the same operations: one evaluation per
//! `N` columns. The derivative rules are those of [`super::scalar::Dual`] applied to each
//! component, so the Jacobian is the same up to round-off in the order of operations (none: each
//! derivative component sees exactly the operations of the single-direction dual; test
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
    pub const fn constant(re: f64) -> Self {
        Self { re, eps: [0.0; N] }
    }

    /// The value `re` seeded in direction `k` (derivative 1 there, 0 elsewhere).
    #[must_use]
    pub fn seeded(re: f64, k: usize) -> Self {
        let mut eps = [0.0; N];
        eps[k] = 1.0;
        Self { re, eps }
    }

    /// `f(re)` with derivative `f'(re) * eps` (chain rule).
    #[inline]
    fn chain(self, value: f64, slope: f64) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e *= slope;
        }
        Self { re: value, eps }
    }
}

impl<const N: usize> PartialOrd for DualVec<N> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&other.re)
    }
}

impl<const N: usize> Add for DualVec<N> {
    type Output = Self;
    #[inline]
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
    #[inline]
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
    #[inline]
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
    #[inline]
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
    #[inline]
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
    #[inline]
    fn add(mut self, o: f64) -> Self {
        self.re += o;
        self
    }
}
impl<const N: usize> Sub<f64> for DualVec<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: f64) -> Self {
        self.re -= o;
        self
    }
}
impl<const N: usize> Mul<f64> for DualVec<N> {
    type Output = Self;
    #[inline]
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
    #[inline]
    fn div(mut self, o: f64) -> Self {
        self.re /= o;
        for e in &mut self.eps {
            *e /= o;
        }
        self
    }
}
impl<const N: usize> AddAssign for DualVec<N> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const N: usize> SubAssign for DualVec<N> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<const N: usize> MulAssign for DualVec<N> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<const N: usize> DivAssign for DualVec<N> {
    #[inline]
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}

impl<const N: usize> Real for DualVec<N> {
    #[inline]
    fn cst(x: f64) -> Self {
        Self::constant(x)
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline]
    fn tan(self) -> Self {
        let t = self.re.tan();
        self.chain(t, 1.0 + t * t)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        let mut out = self;
        out.re = s;
        for e in &mut out.eps {
            *e /= 2.0 * s;
        }
        out
    }
    #[inline]
    fn abs(self) -> Self {
        if self.re < 0.0 { -self } else { self }
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let r2 = self.re * self.re + x.re * x.re;
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps).zip(x.eps) {
            *e = (x.re * a - self.re * b) / r2;
        }
        Self {
            re: self.re.atan2(x.re),
            eps,
        }
    }
    #[inline]
    fn atan(self) -> Self {
        let mut out = self;
        out.re = self.re.atan();
        for e in &mut out.eps {
            *e /= 1.0 + self.re * self.re;
        }
        out
    }
    #[inline]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline]
    fn ln(self) -> Self {
        let mut out = self;
        out.re = self.re.ln();
        for e in &mut out.eps {
            *e /= self.re;
        }
        out
    }
    #[inline]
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
    #[inline]
    fn is_finite(self) -> bool {
        self.re.is_finite() && self.eps.iter().all(|e| e.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scalar::Dual;

    fn generic_fn<T: Real>(x: T, y: T) -> T {
        let z = T::cst(0.7) - x * 0.3 + y * y;
        (x.sin() * y.cos() + x.sqrt() * z.exp()) / (T::one() + x.sq()) + z.atan2(x) + x.powi(3).ln()
            - y.tan()
            + (x * y).atan()
            - (x - y * 2.0).abs() / 3.0
    }

    /// Each derivative component equals the single-direction dual's, bit for bit: the same
    /// operations in the same order.
    #[test]
    fn every_direction_equals_the_single_direction_dual() {
        for &(x, y) in &[(0.3_f64, 0.2_f64), (0.9, -0.4), (1.4, 0.1)] {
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
            assert_eq!(v.eps[0], dx.eps);
            assert_eq!(v.eps[1], dy.eps);
            assert_eq!(v.eps[2], dm.eps);
        }
    }
}
