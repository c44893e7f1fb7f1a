//! The scalar the model computes with: `f64`, or a forward-mode dual number for exact Jacobians.
//!
//! Every function of the model that enters the residual is generic over [`Real`], so the same
//! code gives values (with `f64`) and exact directional derivatives (with
//! [`super::multidual::DualVec`], the one dual-number type; [`super::multidual::Dual`] is its
//! width-1 case). The linearization differentiates the residual with it; the tests check the
//! result against central differences of the `f64` residual.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number type the model is generic over: `f64` or [`super::multidual::DualVec`].
///
/// Non-smooth operations (`abs`, `signum`, comparisons) act on the value; their derivative is the
/// one-sided derivative of the branch taken, which is what a linearization about a point needs.
pub trait Real:
    Copy
    + Debug
    + Default
    + PartialEq
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(x: f64) -> Self;
    /// The value, derivative dropped.
    fn re(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine together.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Tangent.
    #[inline(always)]
    fn tan(self) -> Self {
        self.sin() / self.cos()
    }
    /// Square root (derivative infinite at 0: callers keep the argument positive).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Sign of the value as a constant: -1, 0 or 1.
    #[inline(always)]
    fn signum(self) -> f64 {
        let v = self.re();
        if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    }
    /// The library values [`Real::sin`] computes for a value `re`: its sine and (where the
    /// type carries derivatives) its cosine, for [`Real::sin_with`].
    fn sin_values(re: f64) -> (f64, f64);
    /// [`Real::sin`] with the values of [`Real::sin_values`] of [`Real::re`] given: the same
    /// result without the library call.
    fn sin_with(self, sin_re: f64, cos_re: f64) -> Self;
    /// [`Real::atan2`] with the values' arctangent given (`angle_re`, what `f64::atan2` returns
    /// for the two values): the same result without the call.
    fn atan2_with(self, x: Self, angle_re: f64) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Arctangent.
    fn atan(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Is the value finite (derivative included)?
    fn is_finite(self) -> bool;
    /// Square.
    #[inline(always)]
    fn sq(self) -> Self {
        self * self
    }
    /// The larger of two values by value.
    #[inline(always)]
    fn max_re(self, other: Self) -> Self {
        if self.re() >= other.re() { self } else { other }
    }
    /// The smaller of two values by value.
    #[inline(always)]
    fn min_re(self, other: Self) -> Self {
        if self.re() <= other.re() { self } else { other }
    }
    /// The zero of the type.
    #[inline(always)]
    fn zero() -> Self {
        Self::cst(0.0)
    }
    /// The one of the type.
    #[inline(always)]
    fn one() -> Self {
        Self::cst(1.0)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn tan(self) -> Self {
        f64::tan(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sin_values(re: f64) -> (f64, f64) {
        (f64::sin(re), 0.0)
    }
    #[inline(always)]
    fn sin_with(self, sin_re: f64, _cos_re: f64) -> Self {
        sin_re
    }
    #[inline(always)]
    fn atan2_with(self, _x: Self, angle_re: f64) -> Self {
        angle_re
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}
