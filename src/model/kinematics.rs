//! Exact rigid-body kinematics of a chain of frames, generic over [`Real`].
//!
//! A frame carries its origin's position, velocity and acceleration, and its orientation,
//! angular velocity and angular acceleration, all in the inertial (wing-root) frame, in SI
//! units. Joints rotate about a fixed axis of the parent frame or translate along one; their
//! angle and its first two time derivatives are given. This replaces the paper's truncated
//! eq. 5 by the exact kinematics MODEL.md section 2 asks for; eq. 5 is reproduced to first
//! order by it.

use super::scalar::Real;
use std::ops::{Add, Mul, Neg, Sub};

/// A 3-vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

impl<T: Real> Vec3<T> {
    /// A vector from components.
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(T::zero(), T::zero(), T::zero())
    }
    /// A constant vector.
    #[inline(always)]
    pub fn cst(x: f64, y: f64, z: f64) -> Self {
        Self::new(T::cst(x), T::cst(y), T::cst(z))
    }
    /// Unit vector along axis `i` (0 = x, 1 = y, 2 = z).
    #[inline(always)]
    pub fn unit(i: usize) -> Self {
        match i {
            0 => Self::cst(1.0, 0.0, 0.0),
            1 => Self::cst(0.0, 1.0, 0.0),
            _ => Self::cst(0.0, 0.0, 1.0),
        }
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Multiplication by a scalar.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
    /// Multiplication by a constant.
    #[inline(always)]
    pub fn scale_f(self, s: f64) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
    /// Euclidean norm.
    #[inline(always)]
    pub fn norm(self) -> T {
        self.dot(self).sqrt()
    }
    /// Component `i`.
    #[inline(always)]
    pub fn get(self, i: usize) -> T {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
    /// Are all components finite?
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl<T: Real> Add for Vec3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<T: Real> Sub for Vec3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<T: Real> Neg for Vec3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

/// A 3x3 rotation (or general) matrix, row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3<T> {
    /// Rows.
    pub m: [[T; 3]; 3],
}

impl<T: Real> Mat3<T> {
    /// The identity.
    #[inline(always)]
    pub fn identity() -> Self {
        let o = T::one();
        let z = T::zero();
        Self {
            m: [[o, z, z], [z, o, z], [z, z, o]],
        }
    }
    /// Rotation by `angle` about body axis `axis` (0 = x, 1 = y, 2 = z), right-handed.
    #[inline(always)]
    pub fn rotation(axis: usize, angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let o = T::one();
        let z = T::zero();
        match axis {
            0 => Self {
                m: [[o, z, z], [z, c, -s], [z, s, c]],
            },
            1 => Self {
                m: [[c, z, s], [z, o, z], [-s, z, c]],
            },
            _ => Self {
                m: [[c, -s, z], [s, c, z], [z, z, o]],
            },
        }
    }
    /// Column `j`: the image of the `j`-th unit vector.
    #[inline(always)]
    pub fn col(&self, j: usize) -> Vec3<T> {
        Vec3::new(self.m[0][j], self.m[1][j], self.m[2][j])
    }
    /// Matrix-vector product.
    #[inline(always)]
    pub fn apply(&self, v: Vec3<T>) -> Vec3<T> {
        Vec3::new(
            self.m[0][0] * v.x + self.m[0][1] * v.y + self.m[0][2] * v.z,
            self.m[1][0] * v.x + self.m[1][1] * v.y + self.m[1][2] * v.z,
            self.m[2][0] * v.x + self.m[2][1] * v.y + self.m[2][2] * v.z,
        )
    }
    /// `self * Mat3::rotation(axis, angle)` without the products by the rotation's zero and
    /// unit entries: the column along `axis` is kept and the other two mix by the angle's sine
    /// and cosine, in the same order of operations as the full product. The two agree exactly,
    /// except that an entry which is exactly zero may differ in the sign of that zero (the full
    /// product adds `x * 0`).
    #[must_use]
    #[inline(always)]
    pub fn times_rotation(&self, axis: usize, angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let ns = -s;
        let mut m = self.m;
        for (row, out) in self.m.iter().zip(m.iter_mut()) {
            match axis {
                0 => {
                    out[1] = row[1] * c + row[2] * s;
                    out[2] = row[1] * ns + row[2] * c;
                }
                1 => {
                    out[0] = row[0] * c + row[2] * ns;
                    out[2] = row[0] * s + row[2] * c;
                }
                _ => {
                    out[0] = row[0] * c + row[1] * s;
                    out[1] = row[0] * ns + row[1] * c;
                }
            }
        }
        Self { m }
    }
    /// Transposed matrix-vector product (the inverse for a rotation).
    #[inline(always)]
    pub fn apply_t(&self, v: Vec3<T>) -> Vec3<T> {
        Vec3::new(
            self.m[0][0] * v.x + self.m[1][0] * v.y + self.m[2][0] * v.z,
            self.m[0][1] * v.x + self.m[1][1] * v.y + self.m[2][1] * v.z,
            self.m[0][2] * v.x + self.m[1][2] * v.y + self.m[2][2] * v.z,
        )
    }
}

impl<T: Real> Mul for Mat3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut m = [[T::zero(); 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.m[i][0] * o.m[0][j] + self.m[i][1] * o.m[1][j] + self.m[i][2] * o.m[2][j];
            }
        }
        Self { m }
    }
}

/// Position, orientation and their first two time derivatives of a frame, in the inertial frame.
#[derive(Clone, Copy, Debug)]
pub struct Frame<T> {
    /// Origin position (m).
    pub position: Vec3<T>,
    /// Origin velocity (m/s).
    pub velocity: Vec3<T>,
    /// Origin acceleration (m/s^2).
    pub acceleration: Vec3<T>,
    /// Orientation: columns are the frame's axes in inertial components.
    pub orientation: Mat3<T>,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vec3<T>,
    /// Angular acceleration (rad/s^2).
    pub angular_acceleration: Vec3<T>,
}

/// A scalar motion with its first two time derivatives (SI, per second).
#[derive(Clone, Copy, Debug, Default)]
pub struct Motion<T> {
    /// Value (rad or m).
    pub value: T,
    /// First time derivative.
    pub rate: T,
    /// Second time derivative.
    pub accel: T,
}

impl<T: Real> Motion<T> {
    /// A motion from value, rate and acceleration.
    #[inline(always)]
    pub fn new(value: T, rate: T, accel: T) -> Self {
        Self { value, rate, accel }
    }
    /// A motion that does not change in time.
    #[inline(always)]
    pub fn fixed(value: T) -> Self {
        Self::new(value, T::zero(), T::zero())
    }
}

impl<T: Real> Frame<T> {
    /// The inertial frame itself.
    #[inline(always)]
    pub fn inertial() -> Self {
        Self {
            position: Vec3::zero(),
            velocity: Vec3::zero(),
            acceleration: Vec3::zero(),
            orientation: Mat3::identity(),
            angular_velocity: Vec3::zero(),
            angular_acceleration: Vec3::zero(),
        }
    }

    /// Position, velocity and acceleration of a point fixed in this frame at body offset `r`.
    #[inline(always)]
    pub fn point(&self, r_body: Vec3<T>) -> (Vec3<T>, Vec3<T>, Vec3<T>) {
        let r = self.orientation.apply(r_body);
        let w = self.angular_velocity;
        let v = self.velocity + w.cross(r);
        let a = self.acceleration + self.angular_acceleration.cross(r) + w.cross(w.cross(r));
        (self.position + r, v, a)
    }

    /// The child frame whose origin is at body offset `r` (a rigid link, no joint).
    #[must_use]
    #[inline(always)]
    pub fn offset(&self, r_body: Vec3<T>) -> Self {
        let (p, v, a) = self.point(r_body);
        Self {
            position: p,
            velocity: v,
            acceleration: a,
            ..*self
        }
    }

    /// The child frame translated along body axis `axis` by the motion `s`.
    #[must_use]
    #[inline(always)]
    pub fn slide(&self, axis: usize, s: Motion<T>) -> Self {
        let e = self.orientation.col(axis);
        let w = self.angular_velocity;
        let r = e.scale(s.value);
        let rel_v = e.scale(s.rate);
        let rel_a = e.scale(s.accel);
        Self {
            position: self.position + r,
            velocity: self.velocity + w.cross(r) + rel_v,
            acceleration: self.acceleration
                + self.angular_acceleration.cross(r)
                + w.cross(w.cross(r))
                + w.cross(rel_v).scale_f(2.0)
                + rel_a,
            ..*self
        }
    }

    /// The child frame rotated about body axis `axis` by the angle motion `q`
    /// (right-handed; same origin).
    #[must_use]
    #[inline(always)]
    pub fn rotate(&self, axis: usize, q: Motion<T>) -> Self {
        let e = self.orientation.col(axis);
        let w = self.angular_velocity;
        let rel_w = e.scale(q.rate);
        Self {
            position: self.position,
            velocity: self.velocity,
            acceleration: self.acceleration,
            orientation: self.orientation.times_rotation(axis, q.value),
            angular_velocity: w + rel_w,
            angular_acceleration: self.angular_acceleration + e.scale(q.accel) + w.cross(rel_w),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3<f64>, b: Vec3<f64>, tol: f64) -> bool {
        (a - b).norm() <= tol * (1.0 + b.norm())
    }

    /// A point on a chain of joints moved along a known trajectory: velocity and acceleration
    /// from the recursive formulas equal central differences of the position in time.
    #[test]
    fn recursive_kinematics_match_finite_differences_of_position() {
        let traj = |t: f64| -> [Motion<f64>; 4] {
            [
                Motion::new(0.1 * t.sin(), 0.1 * t.cos(), -0.1 * t.sin()),
                Motion::new(0.3 * t * t, 0.6 * t, 0.6),
                Motion::new(48.0 * t, 48.0, 0.0),
                Motion::new(
                    0.05 * (3.0 * t).cos(),
                    -0.15 * (3.0 * t).sin(),
                    -0.45 * (3.0 * t).cos(),
                ),
            ]
        };
        let frame_at = |t: f64| {
            let j = traj(t);
            Frame::<f64>::inertial()
                .slide(2, j[0])
                .offset(Vec3::cst(0.0, 5.0, 0.0))
                .rotate(1, j[1])
                .offset(Vec3::cst(0.0, 0.0, 1.3))
                .rotate(2, j[2])
                .offset(Vec3::cst(0.2, 0.0, 0.0))
                .rotate(1, j[3])
        };
        let body = Vec3::cst(2.0, 0.1, -0.05);
        let t = 0.37;
        let h = 1e-4;
        let (p0, v0, a0) = frame_at(t).point(body);
        let (pp, ..) = frame_at(t + h).point(body);
        let (pm, ..) = frame_at(t - h).point(body);
        let v_fd = (pp - pm).scale_f(0.5 / h);
        let a_fd = (pp + pm - p0.scale_f(2.0)).scale_f(1.0 / (h * h));
        // Central differences: O(h^2) truncation with ~|d3p/dt3| ~ 48^3 * 2 m, and round-off
        // eps * |p| / h^2 ~ 1e-8 for the second difference.
        assert!(close(v0, v_fd, 1e-5), "{v0:?} vs {v_fd:?}");
        assert!(close(a0, a_fd, 1e-4), "{a0:?} vs {a_fd:?}");
    }

    /// The specialized product by a rotation equals the full product exactly (entries away
    /// from zero, where only the sign of a zero could differ), for dual numbers too.
    #[test]
    fn times_rotation_equals_the_full_product() {
        use crate::model::multidual::DualVec;
        let entry = |i: usize, j: usize| 0.37 + 0.91 * (i as f64) - 0.53 * (j as f64).powi(2);
        let m = Mat3::<f64> {
            m: [0, 1, 2].map(|i| [0, 1, 2].map(|j| entry(i, j))),
        };
        let dual = |x: f64, k: f64| DualVec::<2> {
            re: x,
            eps: [k * x - 0.2, 1.0 / (1.5 + x.abs())],
        };
        let md = Mat3::<DualVec<2>> {
            m: [0, 1, 2].map(|i| [0, 1, 2].map(|j| dual(entry(i, j), 0.3))),
        };
        for axis in 0..3 {
            for angle in [0.3, -1.7, 2.9] {
                assert_eq!(
                    m.times_rotation(axis, angle),
                    m * Mat3::rotation(axis, angle)
                );
                let a = dual(angle, -0.8);
                assert_eq!(md.times_rotation(axis, a), md * Mat3::rotation(axis, a));
            }
        }
    }

    #[test]
    fn rotations_are_right_handed() {
        let rz = Mat3::<f64>::rotation(2, std::f64::consts::FRAC_PI_2);
        assert!(close(rz.apply(Vec3::unit(0)), Vec3::unit(1), 1e-15));
        let ry = Mat3::<f64>::rotation(1, std::f64::consts::FRAC_PI_2);
        assert!(close(ry.apply(Vec3::unit(2)), Vec3::unit(0), 1e-15));
    }
}
