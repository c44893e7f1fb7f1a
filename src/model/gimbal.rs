//! The gimballed hub as multi-blade hinge springs and pitch-flap couplings: closed forms.
//!
//! A gimballed rotor tilts as a whole about a universal joint at the shaft (the gimbal), with a
//! spring `K_g` (N m/rad) restraining the tilt; the blades cone by bending of the yoke and
//! blade (no coning hinge). With `N_b >= 3` blades the tilt of the gimbal is exactly the
//! cyclic flap `beta_1c`, `beta_1s` of `N_b` blades hinged at the shaft (the rotor's inertia
//! about any diameter is `(N_b / 2) I_b`, independent of azimuth), and the blade's flap angle is
//! `beta_i = beta_0 + beta_1c cos psi_i + beta_1s sin psi_i + ...` (Johnson, *Rotorcraft
//! Aeromechanics*, ch. 16, gimballed and teetering rotors). So the gimballed rotor is the
//! zero-offset articulated rotor of the residual with a flap spring that differs between the
//! multi-blade coordinates:
//! - collective (coning) `beta_0`: the equivalent spring `K_0` of the blade's bending
//!   (`blade.rs`), a per-blade spring;
//! - cyclic `beta_nc`, `beta_ns` with `n = 1`: the gimbal. A moment `K_g` per rad of tilt is
//!   shared by the blades: in blade `i`'s equation the spring moment is
//!   `(2 K_g / N_b)(beta_1c cos psi_i + beta_1s sin psi_i)`, since the Coleman projection of
//!   the cyclic rows carries the weight `2 / N_b` (so the cyclic row reads
//!   `K_g beta_1c / (N_b / 2)` per unit of the rotor inertia `(N_b / 2) I_b`);
//! - the cyclic coordinates with `n >= 2` and, for even `N_b`, the differential `beta_d`: blade
//!   bending again (they deform the yoke, not the gimbal), so the coning spring `K_0`.
//!
//! Rotating frequency of the gimbal (cyclic) modes of blades hinged at the shaft:
//! `nu_g = sqrt(1 + K_g / ((N_b / 2) I_b Omega^2))` per rev; XV-15 (`K_g = 12,587 ft lb/rad`,
//! `I_b = 139 kg m^2`, `Omega = 458 rpm`): 1.018/rev. Coning:
//! `nu_0 = sqrt(1 + K_0 / (I_b Omega^2))`. In the non-rotating frame the gimbal's flap modes
//! sit at `nu_g - 1` (regressing, 0.018/rev: nearly a free gyroscope) and `nu_g + 1`.
//!
//! The pitch-flap coupling of a gimbal (delta-3 of the pitch horns on the gimbal tilt):
//! blade `i`'s pitch changes by `-tan(delta_3)(beta_1c cos psi_i + beta_1s sin psi_i)`; coning
//! has its own coupling (the horn geometry against the yoke's bending), in general different.
//! Per blade: `theta_i = ... - K_p0 beta_0 - K_pg (beta_1c cos psi_i + beta_1s sin psi_i)`.
//!
//! **Cyclic blade bending** (`rotor.cyclic_blade_bending`). The blades are cantilevered on the
//! yoke, which sits on the gimbal: a blade's flap angle `beta_i` (the rigid blade's, about the
//! shaft) is the gimbal's tilt `g` seen at its azimuth plus the flexure's bending
//! `f_i = beta_i - (g_c cos psi_i + g_s sin psi_i)`. Both rotate the rigid blade about the same
//! point (the gimbal sits at the shaft, the blade flaps at zero offset), so the split carries
//! no inertia of its own: the gimbal is massless and its tilt follows from its moment balance,
//! the gimbal spring against the flexures' root moments,
//! `K_g g = sum_i m_i (cos psi_i, sin psi_i)` with `m_i = K_bb,i (f_i - beta_p) + K_bx,i xi_i`,
//! a 2 x 2 linear system solved at every evaluation of the residual. The flap coordinates are
//! then the blades' total flap (gimbal plus bending) and every one of them, the cyclic pair
//! included, carries the flexure's spring matrix with its flap-lag coupling. For uniform
//! springs the cyclic spring matrix per blade is the gimbal's per-blade spring
//! `k_g = 2 K_g / N_b` in series with the flexure:
//! `[k_g K_bb, k_g K_bx; k_g K_bx, K_xx (K_bb + k_g) - K_bx^2] / (K_bb + k_g)`. A locked gimbal
//! (`K_g -> inf`) gives the articulated blade on the flexure's springs; a stiff flexure gives
//! the rigid gimbal above. The pitch changes by `-K_p0 f_i - K_pg (g_c cos psi_i + g_s sin psi_i)`.
//!
//! The teetering rotor (`N_b = 2`) is not a gimbal: its rotor inertia about a diameter varies
//! with azimuth and its one flap coordinate is `beta_d`; it is not modelled here.

use serde::{Deserialize, Serialize};

/// How the blades are attached to the shaft (`rotor.hub`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HubKind {
    /// Each blade on its own flap and lag hinges with springs (the default).
    #[default]
    Articulated,
    /// A gimballed hub: cyclic flap about the gimbal with its spring, coning by bending.
    Gimballed,
}

/// Kind of a multi-blade coordinate, for the hub's spring and coupling per coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MultiBladeKind {
    /// `beta_0`.
    Collective,
    /// `beta_nc`, `beta_ns` with harmonic `n`.
    Cyclic(u32),
    /// `beta_d` (even `N_b`).
    Differential,
}

impl From<crate::stability::mbc::MbcHarmonic> for MultiBladeKind {
    fn from(h: crate::stability::mbc::MbcHarmonic) -> Self {
        use crate::stability::mbc::MbcHarmonic;
        match h {
            MbcHarmonic::Collective => Self::Collective,
            MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n) => Self::Cyclic(n),
            MbcHarmonic::Differential => Self::Differential,
        }
    }
}

/// Per-blade flap spring and pitch-flap coupling of each multi-blade coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HubFlapProperties {
    /// Number of blades.
    pub blades: usize,
    /// Per-blade flap spring of the coning and all bending coordinates (N m/rad): `K_0`.
    pub bending_spring_n_m_per_rad: f64,
    /// Gimbal spring (N m per rad of rotor tilt) `K_g`; `None`: articulated (no gimbal).
    pub gimbal_spring_n_m_per_rad: Option<f64>,
    /// Pitch-flap coupling of the coning and bending coordinates `K_p0`.
    pub bending_pitch_flap: f64,
    /// Pitch-flap coupling of the gimbal tilt `K_pg = tan(delta_3)`.
    pub gimbal_pitch_flap: f64,
    /// The blades bend relative to the gimbal in the cyclic modes too (the gimbal's tilt
    /// follows from its moment balance; see the module documentation).
    pub cyclic_blade_bending: bool,
}

impl HubFlapProperties {
    /// An articulated hub: the same per-blade spring and coupling for every coordinate.
    #[must_use]
    pub fn articulated(blades: usize, spring_n_m_per_rad: f64, pitch_flap: f64) -> Self {
        Self {
            blades,
            bending_spring_n_m_per_rad: spring_n_m_per_rad,
            gimbal_spring_n_m_per_rad: None,
            bending_pitch_flap: pitch_flap,
            gimbal_pitch_flap: pitch_flap,
            cyclic_blade_bending: false,
        }
    }

    /// Whether coordinate `kind` is a gimbal tilt (first cyclic harmonic of a gimballed hub).
    #[must_use]
    pub fn is_gimbal(&self, kind: MultiBladeKind) -> bool {
        self.gimbal_spring_n_m_per_rad.is_some() && kind == MultiBladeKind::Cyclic(1)
    }

    /// The gimbal's tilt follows from its moment balance against the bending blades
    /// (`rotor.cyclic_blade_bending`): `Some(K_g)` (N m per rad of tilt) then, else `None`.
    #[must_use]
    pub fn gimbal_in_series(&self) -> Option<f64> {
        self.gimbal_spring_n_m_per_rad
            .filter(|_| self.cyclic_blade_bending)
    }

    /// The per-blade spring (N m/rad) acting on coordinate `kind`: in blade `i`'s flap equation
    /// the spring moment is `sum_c spring(c) beta_c B_c(psi_i)`.
    #[must_use]
    pub fn per_blade_spring(&self, kind: MultiBladeKind) -> f64 {
        match (self.gimbal_spring_n_m_per_rad, kind) {
            (Some(k_g), MultiBladeKind::Cyclic(1)) => 2.0 * k_g / self.blades as f64,
            _ => self.bending_spring_n_m_per_rad,
        }
    }

    /// The pitch-flap coupling acting on coordinate `kind`: blade pitch changes by
    /// `-sum_c coupling(c) beta_c B_c(psi_i)`.
    #[must_use]
    pub fn pitch_flap(&self, kind: MultiBladeKind) -> f64 {
        if self.is_gimbal(kind) {
            self.gimbal_pitch_flap
        } else {
            self.bending_pitch_flap
        }
    }
}

/// Rotating frequency (per rev) of the gimbal's cyclic flap modes, blades at the shaft:
/// `sqrt(1 + K_g / ((N_b / 2) I_b Omega^2))`.
#[must_use]
pub fn gimbal_frequency_per_rev(
    gimbal_spring_n_m_per_rad: f64,
    blades: usize,
    flap_inertia_kg_m2: f64,
    omega_rad_s: f64,
) -> f64 {
    let rotor_inertia = 0.5 * blades as f64 * flap_inertia_kg_m2;
    (1.0 + gimbal_spring_n_m_per_rad / (rotor_inertia * omega_rad_s * omega_rad_s)).sqrt()
}

/// Rotating coning frequency (per rev) of blades at the shaft with a per-blade spring `K_0`:
/// `sqrt(1 + K_0 / (I_b Omega^2))`.
#[must_use]
pub fn coning_frequency_per_rev(
    coning_spring_n_m_per_rad: f64,
    flap_inertia_kg_m2: f64,
    omega_rad_s: f64,
) -> f64 {
    (1.0 + coning_spring_n_m_per_rad / (flap_inertia_kg_m2 * omega_rad_s * omega_rad_s)).sqrt()
}

/// Per-blade coning spring (N m/rad) that makes blades at the shaft cone at `nu_0` per rev.
#[must_use]
pub fn coning_spring_for_frequency(
    nu_per_rev: f64,
    flap_inertia_kg_m2: f64,
    omega_rad_s: f64,
) -> f64 {
    flap_inertia_kg_m2 * omega_rad_s * omega_rad_s * (nu_per_rev * nu_per_rev - 1.0)
}
