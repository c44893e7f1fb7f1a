//! Kinematic pitch couplings from the pitch-horn and pitch-link geometry (docs/MODEL.md,
//! "Pitch-horn geometry").
//!
//! The pitch link is a rigid rod from the swashplate to the pitch horn's end `P`. In the blade
//! frame before flap and lag (x outboard, y toward the leading edge, z up) the horn's end lies
//! at radius `x_h`, `h` ahead of the feathering axis and `z_h` above it when the blade is at
//! zero pitch; feathering by `theta` turns it about the axis to
//! `p = (x_h, h cos theta - z_h sin theta, h sin theta + z_h cos theta)`. The rod's direction
//! `d` (unit, from the swashplate up to the horn) keeps the horn's end on a sphere about its
//! lower end, so to first order `d . dP = 0`: a flap `dbeta` (rotation `-dbeta` about y, about
//! the flap hinge at `e_f`) moves `P` by `(-p_z, 0, x_h - e_f) dbeta`, a lag `dxi` (rotation
//! `-dxi` about z, about the lag hinge at `e_l`) by `(p_y, -(x_h - e_l), 0) dxi`, and a
//! feathering `dtheta` by `(0, -p_z, p_y) dtheta`. With the pitch written
//! `theta = theta_c - K_p beta - K_xi xi`:
//!
//! ```text
//! K_p  = (d_z (x_h - e_f) - d_x p_z) / D,
//! K_xi = (d_x p_y - d_y (x_h - e_l)) / D,     D = d_z p_y - d_y p_z,
//! ```
//!
//! functions of the commanded pitch. For a link along the shaft (`d = z`) and `z_h = 0` this is
//! the familiar `tan delta_3 = (x_h - e_f) / (h cos theta)`: the horn's arm shortens with the
//! collective, and no pitch-lag.

use crate::model::scalar::Real;

/// The pitch horn and link of one blade (m; the link direction as a unit vector in the blade
/// frame before flap and lag: x outboard, y toward the leading edge, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchHorn {
    /// Radius of the horn's end from the rotation axis `x_h` (m).
    pub radial_m: f64,
    /// Distance of the horn's end ahead of the feathering axis at zero pitch `h` (m; negative:
    /// a trailing horn).
    pub chordwise_m: f64,
    /// Height of the horn's end above the feathering axis at zero pitch `z_h` (m).
    pub normal_m: f64,
    /// Unit direction of the pitch link from the swashplate to the horn `d`.
    pub link_direction: [f64; 3],
}

/// The kinematic couplings of a pitch horn at one pitch and their derivatives with the pitch.
#[derive(Clone, Copy, Debug)]
pub struct HornCouplings<T> {
    /// Pitch-flap coupling `K_p` (pitch change `-K_p beta`).
    pub pitch_flap: T,
    /// Pitch-lag coupling `K_xi` (pitch change `-K_xi xi`).
    pub pitch_lag: T,
    /// `dK_p / dtheta` (1/rad).
    pub pitch_flap_slope: T,
    /// `dK_xi / dtheta` (1/rad).
    pub pitch_lag_slope: T,
}

impl PitchHorn {
    /// The horn with its link leaning `lead_deg` toward the leading edge and `outboard_deg`
    /// outboard from the shaft direction (both 0: a link along the shaft):
    /// `d = (tan outboard, tan lead, 1) / |.|`.
    #[must_use]
    pub fn new(
        radial_m: f64,
        chordwise_m: f64,
        normal_m: f64,
        lead_deg: f64,
        outboard_deg: f64,
    ) -> Self {
        let (dx, dy) = (outboard_deg.to_radians().tan(), lead_deg.to_radians().tan());
        let norm = (dx * dx + dy * dy + 1.0).sqrt();
        Self {
            radial_m,
            chordwise_m,
            normal_m,
            link_direction: [dx / norm, dy / norm, 1.0 / norm],
        }
    }

    /// The couplings at pitch `theta` (rad, the feathering angle of the horn: the commanded
    /// pitch at the reference station) for hinges at `flap_hinge_m` and `lag_hinge_m` (m).
    #[must_use]
    pub fn couplings<T: Real>(
        &self,
        theta: T,
        flap_hinge_m: f64,
        lag_hinge_m: f64,
    ) -> HornCouplings<T> {
        let [dx, dy, dz] = self.link_direction;
        let (h, z) = (self.chordwise_m, self.normal_m);
        let (s, c) = theta.sin_cos();
        let p_y = c * h - s * z;
        let p_z = s * h + c * z;
        // d/dtheta: p_y' = -p_z, p_z' = p_y.
        let arm_flap = self.radial_m - flap_hinge_m;
        let arm_lag = self.radial_m - lag_hinge_m;
        let den = p_y * dz - p_z * dy;
        let den_slope = -(p_z * dz) - p_y * dy;
        let flap_num = -(p_z * dx) + dz * arm_flap;
        let flap_num_slope = -(p_y * dx);
        let lag_num = p_y * dx - dy * arm_lag;
        let lag_num_slope = -(p_z * dx);
        let den_sq = den * den;
        HornCouplings {
            pitch_flap: flap_num / den,
            pitch_lag: lag_num / den,
            pitch_flap_slope: (flap_num_slope * den - flap_num * den_slope) / den_sq,
            pitch_lag_slope: (lag_num_slope * den - lag_num * den_slope) / den_sq,
        }
    }
}
