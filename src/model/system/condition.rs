//! The flight condition, the blade pitch controls and the rotor outputs of one evaluation.

use crate::model::scalar::Real;

/// The flight condition of one point: pylon tilt (with its rates) and flight speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightCondition {
    /// Pylon tilt alpha_p (rad): 0 helicopter mode, pi/2 airplane mode.
    pub tilt_rad: f64,
    /// Tilt rate d(alpha_p)/dt (rad/s).
    pub tilt_rate_rad_s: f64,
    /// Tilt acceleration (rad/s^2).
    pub tilt_accel_rad_s2: f64,
    /// Flight speed ratio V / (Omega R) (the paper's "forward speed"), not the advance ratio.
    pub speed_ratio: f64,
    /// Uniform inflow ratio (positive down through the disk) for the `uniform` model.
    pub uniform_inflow: f64,
}

impl FlightCondition {
    /// A steady condition (no tilting) at `tilt_deg` and `speed_ratio` = V / (Omega R).
    #[must_use]
    pub fn steady(tilt_deg: f64, speed_ratio: f64) -> Self {
        Self {
            tilt_rad: tilt_deg.to_radians(),
            tilt_rate_rad_s: 0.0,
            tilt_accel_rad_s2: 0.0,
            speed_ratio,
            uniform_inflow: 0.0,
        }
    }
    /// The same condition with the prescribed uniform inflow ratio `lambda` (the `uniform`
    /// model's inflow, positive down through the disk).
    #[must_use]
    pub fn with_uniform_inflow(self, lambda: f64) -> Self {
        Self {
            uniform_inflow: lambda,
            ..self
        }
    }
    /// In-plane advance ratio mu = V cos(alpha_p) / (Omega R).
    #[must_use]
    pub fn advance_ratio(&self) -> f64 {
        self.speed_ratio * self.tilt_rad.cos()
    }
    /// Axial free-stream ratio through the disk (climb positive) V sin(alpha_p) / (Omega R).
    #[must_use]
    pub fn axial_ratio(&self) -> f64 {
        self.speed_ratio * self.tilt_rad.sin()
    }
}

/// Blade pitch controls (rad): `theta = theta_0 + theta_1c cos psi + theta_1s sin psi + ...`.
///
/// With `psi = 0` aft (Johnson's convention), `theta_1c` is the lateral cyclic and `theta_1s`
/// the longitudinal cyclic; the fields are named by the harmonic they multiply.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls<T> {
    /// Collective theta_0 at the reference station (rad).
    pub collective: T,
    /// Cosine cyclic theta_1c (rad): lateral cyclic.
    pub cyclic_cos: T,
    /// Sine cyclic theta_1s (rad): longitudinal cyclic.
    pub cyclic_sin: T,
    /// The engine's torque on the rotor about the shaft (N m, in the direction of rotation),
    /// with the rotor-speed degree of freedom: the trim sets it to balance the rotor's mean
    /// torque. Without the drive train it acts on nothing.
    pub drive_torque_n_m: T,
}

impl Controls<f64> {
    /// Lifts the controls to another scalar type (as constants).
    #[must_use]
    pub fn lift<T: Real>(&self) -> Controls<T> {
        Controls {
            collective: T::cst(self.collective),
            cyclic_cos: T::cst(self.cyclic_cos),
            cyclic_sin: T::cst(self.cyclic_sin),
            drive_torque_n_m: T::cst(self.drive_torque_n_m),
        }
    }
}

/// Rotor loads and other outputs of one residual evaluation (instantaneous, shaft axes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorOutputs<T> {
    /// Aerodynamic thrust coefficient C_T = T / (rho pi R^2 (Omega R)^2) along the shaft.
    pub thrust_coefficient: T,
    /// In-plane aerodynamic force coefficient along shaft x (the H force, aft in helicopter mode).
    pub h_force_coefficient: T,
    /// In-plane aerodynamic force coefficient along shaft y (side force).
    pub y_force_coefficient: T,
    /// Aerodynamic moment coefficient about the shaft axis, positive along the rotation: negative
    /// when the rotor absorbs power (the shaft torque is its negative).
    pub torque_coefficient: T,
    /// Aerodynamic hub roll moment coefficient (about shaft x).
    pub roll_moment_coefficient: T,
    /// Aerodynamic hub pitch moment coefficient (about shaft y).
    pub pitch_moment_coefficient: T,
    /// Mean inflow ratio used (uniform part), positive down.
    pub inflow_mean: T,
}
