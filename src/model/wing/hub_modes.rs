//! A modal wing given as another code's deck gives it: hub modes (`model = "hub_modes"`).
//!
//! Per mode: natural frequency (Hz), generalized mass, damping (a ratio `zeta` or a structural
//! damping coefficient `g = 2 zeta`, said by `damping_kind`), and the hub's displacement and
//! rotation per unit modal coordinate, in the deck's units (`units`) and axes (`deck_axes`).
//! CAMRAD II's airframe modes of NASA/TP-2004-212262 are of this kind (coordinate scaled to
//! 1 ft of hub motion, mass in slug, rotation in rad per ft).
//!
//! # Conversion to the modal wing of `modal.rs`
//! The deck's coordinate `q_d` is in the deck's length unit `L` (m per unit); the model's
//! coordinate is `q = L q_d` in metres, so that per unit `q`:
//! - hub displacement `d / L * L = d` (the numbers are unchanged, now m per m),
//! - hub rotation `r / L` (rad per m),
//! - generalized mass `M = m_d * (kg per mass unit)`: the kinetic energy `M_d q_d'^2 / 2` is
//!   `M q'^2 / 2` with `q = L q_d` and `M_d` in mass units times `L^2` per `L^2`,
//! - stiffness `K = M (2 pi f)^2`,
//! - viscous damping `C = 2 zeta M omega` with `zeta` given, or `zeta = g / 2` for a structural
//!   damping `g` (equal energy loss per cycle at resonance).
//!
//! The model's wing tip is the pylon pivot, and the hub sits `pylon.length_m` along the shaft;
//! hub modes put the hub at the tip: use `pylon.length_m = 0` and a massless pylon (the deck's
//! modes already contain the pylon, nacelle and wing masses). `tiltsweep check` warns about
//! neither; `docs/wing.md` says so.
//!
//! # Axes
//! Ours: `x` aft, `y` along the right wing (outboard), `z` up; rotations about those axes.
//! `deck_axes` names the deck's:
//! - `"x_aft_y_right_z_up"`: ours; copied as is.
//! - `"x_forward_y_right_z_down"`: aircraft body axes (CAMRAD's airframe frame), a right wing.
//!   A proper rotation by 180 deg about `y`: `u = (-X, Y, -Z)`, `theta = (-theta_X, theta_Y,
//!   -theta_Z)` (rotations are vectors under proper rotations).
//! - `"x_forward_y_left_z_up"`: a left wing in axes that are body axes turned upside down.
//!   Mirrored into our right wing (reflection `y -> -y`): displacements `(-X, Y, Z)`; rotations
//!   are pseudo-vectors, which a reflection maps with an extra sign:
//!   `theta = (theta_X, -theta_Y, -theta_Z)`. Only valid for the mirror-image rotor too.

use serde::{Deserialize, Serialize};

use super::{ModalWingSpec, WingAeroSpec, WingModeSpec};
use crate::model::input::Validator;
use crate::model::units::DeckUnits;

/// How the deck gives damping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingKind {
    /// Fraction of critical viscous damping `zeta`.
    Ratio,
    /// Structural damping coefficient `g = 2 zeta`.
    Structural,
}

/// The deck's axes (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeckAxes {
    /// `x` aft, `y` right (outboard), `z` up: ours.
    XAftYRightZUp,
    /// Body axes of a right wing: `x` forward, `y` right, `z` down.
    XForwardYRightZDown,
    /// A left wing: `x` forward, `y` left (outboard), `z` up; mirrored into our right wing.
    XForwardYLeftZUp,
}

impl DeckAxes {
    /// Displacement sign per component, deck to ours.
    #[must_use]
    pub fn displacement_signs(self) -> [f64; 3] {
        match self {
            Self::XAftYRightZUp => [1.0, 1.0, 1.0],
            Self::XForwardYRightZDown => [-1.0, 1.0, -1.0],
            Self::XForwardYLeftZUp => [-1.0, 1.0, 1.0],
        }
    }
    /// Rotation sign per component, deck to ours.
    #[must_use]
    pub fn rotation_signs(self) -> [f64; 3] {
        match self {
            Self::XAftYRightZUp => [1.0, 1.0, 1.0],
            Self::XForwardYRightZDown => [-1.0, 1.0, -1.0],
            Self::XForwardYLeftZUp => [1.0, -1.0, -1.0],
        }
    }
}

super::wing_spec_with_strip_aero! {
/// `[wing]` with `model = "hub_modes"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubModeWingSpec {
    /// Units of masses, displacements and rotations.
    pub units: DeckUnits,
    /// Whether `damping` is a ratio or a structural coefficient.
    pub damping_kind: DampingKind,
    /// The deck's axes.
    pub deck_axes: DeckAxes,
    /// Wing length from root to the pylon pivot (m, always SI): spanwise shapes of the strip
    /// aerodynamics.
    pub span_m: f64,
    /// The modes, in the order of the generalized coordinates.
    pub modes: Vec<HubModeSpec>,
}
}

/// One hub mode of the deck.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubModeSpec {
    /// Coordinate name: the state is `wing.<name>`.
    pub name: String,
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Generalized mass (deck mass unit, per unit coordinate of one length unit).
    pub mass: f64,
    /// Damping: `zeta` or `g` as `damping_kind` says.
    #[serde(default)]
    pub damping: f64,
    /// Hub displacement per unit coordinate, deck axes (length unit per length unit).
    pub displacement: [f64; 3],
    /// Hub rotation per unit coordinate, deck axes (rad per length unit).
    pub rotation: [f64; 3],
}

impl HubModeWingSpec {
    /// Checks every value; issues name `prefix.<key>`.
    pub fn validate(&self, v: &mut Validator, prefix: &str) {
        v.positive(&format!("{prefix}.span_m"), self.span_m);
        if self.modes.is_empty() {
            v.issue(
                &format!("{prefix}.modes"),
                "[]",
                "a hub-mode wing needs at least one mode",
            );
        }
        for (i, mode) in self.modes.iter().enumerate() {
            let key = format!("{prefix}.modes[{i}]");
            v.positive(&format!("{key}.frequency_hz"), mode.frequency_hz);
            v.positive(&format!("{key}.mass"), mode.mass);
            let dmax = match self.damping_kind {
                DampingKind::Ratio => 1.0,
                DampingKind::Structural => 2.0,
            };
            v.in_range(&format!("{key}.damping"), mode.damping, 0.0, dmax);
            for (what, values) in [
                ("displacement", mode.displacement),
                ("rotation", mode.rotation),
            ] {
                if values.iter().any(|x| !x.is_finite()) {
                    v.issue(
                        &format!("{key}.{what}"),
                        format!("{values:?}"),
                        "must be three finite numbers",
                    );
                }
            }
            if mode
                .displacement
                .iter()
                .chain(&mode.rotation)
                .all(|x| *x == 0.0)
            {
                v.issue(
                    &format!("{key}.displacement"),
                    format!("{:?}", mode.displacement),
                    "the mode moves the hub neither in displacement nor in rotation",
                );
            }
        }
        for (i, mode) in self.modes.iter().enumerate() {
            let key = format!("{prefix}.modes[{i}].name");
            let earlier = self.modes[..i].iter().map(|m| m.name.as_str());
            super::validate_mode_name(v, &key, &mode.name, earlier);
        }
        self.validate_strip_aero(v, prefix);
    }

    /// The damping ratio `zeta` of a mode.
    #[must_use]
    pub fn damping_ratio(&self, mode: &HubModeSpec) -> f64 {
        match self.damping_kind {
            DampingKind::Ratio => mode.damping,
            DampingKind::Structural => 0.5 * mode.damping,
        }
    }

    /// The equivalent modal wing (SI, our axes; module documentation).
    #[must_use]
    pub fn to_modal(&self) -> ModalWingSpec {
        let length = self.units.length_m();
        let dsign = self.deck_axes.displacement_signs();
        let rsign = self.deck_axes.rotation_signs();
        let modes = self
            .modes
            .iter()
            .map(|m| {
                let mass = m.mass * self.units.mass_kg();
                let omega = 2.0 * std::f64::consts::PI * m.frequency_hz;
                let zeta = self.damping_ratio(m);
                let tip = [
                    dsign[0] * m.displacement[0],
                    dsign[1] * m.displacement[1],
                    dsign[2] * m.displacement[2],
                    rsign[0] * m.rotation[0] / length,
                    rsign[1] * m.rotation[1] / length,
                    rsign[2] * m.rotation[2] / length,
                ];
                WingModeSpec {
                    name: m.name.clone(),
                    mass: Some(mass),
                    stiffness: mass * omega * omega,
                    damping: Some(2.0 * zeta * mass * omega),
                    frequency_per_rev: None,
                    damping_ratio: None,
                    shape: None,
                    tip_shape: Some(tip),
                }
            })
            .collect();
        ModalWingSpec {
            span_m: self.span_m,
            modes,
            aerodynamics: self.aerodynamics,
            aero: self.aero.clone(),
            calibration_tilt_deg: None,
        }
    }
}

/// Index (0 = x, 1 = y, 2 = z) of the largest-magnitude component of a 3-vector.
#[must_use]
pub fn dominant_component(v: [f64; 3]) -> usize {
    let mut best = 0;
    for i in 1..3 {
        if v[i].abs() > v[best].abs() {
            best = i;
        }
    }
    best
}
