//! The state layout: the one place that says which state is where, with its name and unit.
//!
//! The first-order state of the coupled system is `x = [q, q', lambda]`: the second-order
//! coordinates `q` (rotor multi-blade coordinates, then wing coordinates), their rates with
//! respect to the azimuth `psi = Omega t`, then the first-order inflow states. Every state has
//! a name (`beta_1c`, `wing.q2`, `inflow.alpha_2^1`, `d/dpsi beta_1c`) that mode tables,
//! participation factors and exports use.

use super::inflow::InflowState;
use super::wing::WingMotion;
use crate::stability::mbc::MbcHarmonic;
use serde::{Deserialize, Serialize};

/// What physical group a coordinate belongs to (used to label modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoordinateKind {
    /// Blade flap in multi-blade coordinates (rad).
    Flap,
    /// Blade lag in multi-blade coordinates (rad).
    Lag,
    /// Blade feathering (elastic pitch about the feathering axis, the control system's
    /// deflection) in multi-blade coordinates (rad).
    Pitch,
    /// The rotor's azimuth perturbation on the drive train (rad): the rotor-speed degree of
    /// freedom.
    Drive,
    /// Wing coordinate (translations scaled by the rotor radius, rotations in rad).
    Wing,
    /// Inflow state (nondimensional, by Omega R).
    Inflow,
}

/// What a coordinate is, set where the layout is built: code asks this, never the name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoordinateId {
    /// Blade flap, one multi-blade coordinate (`beta_0`, `beta_1c`, ..., `beta_d`).
    Flap(MbcHarmonic),
    /// Blade lag, one multi-blade coordinate (`xi_0`, `xi_1c`, ..., `xi_d`).
    Lag(MbcHarmonic),
    /// Blade feathering relative to the commanded pitch (the control system's deflection), one
    /// multi-blade coordinate (`theta_0`, `theta_1c`, ..., `theta_d`).
    Pitch(MbcHarmonic),
    /// The rotor's azimuth perturbation `psi_s` from `Omega t` (rad; its psi-rate is the
    /// relative rotor-speed change `dOmega / Omega`), one coordinate for the whole rotor.
    RotorAzimuth,
    /// Wing coordinate `index` of the wing structure (a mode or a beam node's DOF), with its
    /// dominant motion.
    Wing {
        /// Position among the wing's coordinates.
        index: usize,
        /// Dominant motion.
        motion: WingMotion,
        /// True for a beam node's DOF (a wing mode spreads over many of them), false for a
        /// modal coordinate (a mode itself).
        beam_node: bool,
    },
    /// The momentum model's uniform inflow state `inflow.lambda_0`.
    InflowMean,
    /// A Peters-He inflow state `alpha_j^m` or `beta_j^m`.
    Inflow(InflowState),
}

impl CoordinateId {
    /// The physical group.
    #[must_use]
    pub fn kind(self) -> CoordinateKind {
        match self {
            Self::Flap(_) => CoordinateKind::Flap,
            Self::Lag(_) => CoordinateKind::Lag,
            Self::Pitch(_) => CoordinateKind::Pitch,
            Self::RotorAzimuth => CoordinateKind::Drive,
            Self::Wing { .. } => CoordinateKind::Wing,
            Self::InflowMean | Self::Inflow(_) => CoordinateKind::Inflow,
        }
    }

    /// The multi-blade harmonic of a rotor coordinate.
    #[must_use]
    pub fn rotor_harmonic(self) -> Option<MbcHarmonic> {
        match self {
            Self::Flap(h) | Self::Lag(h) | Self::Pitch(h) => Some(h),
            _ => None,
        }
    }
}

/// One coordinate of the layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// State name, e.g. `beta_1c`, `xi_0`, `wing.q1`, `inflow.alpha_1^0` (output only).
    pub name: String,
    /// What the coordinate is.
    pub id: CoordinateId,
    /// SI units per unit of this state (R for wing translations, 1 for angles).
    pub si_per_unit: f64,
    /// Unit of the SI value (`rad`, `m`, `-`).
    pub si_unit: String,
}

impl Coordinate {
    /// A flap coordinate (rad), named `beta_<suffix>` from its harmonic.
    #[must_use]
    pub fn flap(harmonic: MbcHarmonic) -> Self {
        Self::rotor(
            CoordinateId::Flap(harmonic),
            format!("beta_{}", harmonic.suffix()),
        )
    }

    /// A lag coordinate (rad), named `xi_<suffix>` from its harmonic.
    #[must_use]
    pub fn lag(harmonic: MbcHarmonic) -> Self {
        Self::rotor(
            CoordinateId::Lag(harmonic),
            format!("xi_{}", harmonic.suffix()),
        )
    }

    /// A feathering coordinate (rad), named `theta_<suffix>` from its harmonic (the elastic
    /// pitch of the control system; the commanded pitch `theta_0.75` is a control, not a
    /// state).
    #[must_use]
    pub fn pitch(harmonic: MbcHarmonic) -> Self {
        Self::rotor(
            CoordinateId::Pitch(harmonic),
            format!("theta_{}", harmonic.suffix()),
        )
    }

    /// The rotor's azimuth perturbation `psi_s` (rad) on the drive train.
    #[must_use]
    pub fn rotor_azimuth() -> Self {
        Self::rotor(CoordinateId::RotorAzimuth, "psi_s".into())
    }

    fn rotor(id: CoordinateId, name: String) -> Self {
        Self {
            name,
            id,
            si_per_unit: 1.0,
            si_unit: "rad".into(),
        }
    }

    /// The momentum model's inflow state `inflow.lambda_0` (nondimensional).
    #[must_use]
    pub fn inflow_mean() -> Self {
        Self::inflow(CoordinateId::InflowMean, "inflow.lambda_0".into())
    }

    /// A Peters-He inflow state, named by [`InflowState::name`] (nondimensional).
    #[must_use]
    pub fn peters_he(state: InflowState) -> Self {
        Self::inflow(CoordinateId::Inflow(state), state.name())
    }

    fn inflow(id: CoordinateId, name: String) -> Self {
        Self {
            name,
            id,
            si_per_unit: 1.0,
            si_unit: "-".into(),
        }
    }

    /// The physical group.
    #[must_use]
    pub fn kind(&self) -> CoordinateKind {
        self.id.kind()
    }
}

/// Which rotor coordinates a layout has: the blades' flap, lag and feathering multi-blade
/// coordinates, and the rotor's azimuth on the drive train (one switch per degree of freedom,
/// as `[dofs]` has them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(clippy::struct_excessive_bools)]
pub struct RotorCoordinates {
    /// Blade flap.
    pub flap: bool,
    /// Blade lag.
    pub lag: bool,
    /// Blade feathering.
    pub pitch: bool,
    /// The rotor's azimuth perturbation `psi_s`.
    pub rotor_speed: bool,
}

/// The layout of the first-order state `x = [q, q', lambda]`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateLayout {
    /// Second-order coordinates: rotor flap MBC, rotor lag MBC, rotor feathering MBC, the
    /// rotor's azimuth, wing.
    pub second_order: Vec<Coordinate>,
    /// First-order coordinates: inflow.
    pub first_order: Vec<Coordinate>,
    /// Index of the first flap coordinate in `q` and their count.
    pub flap: (usize, usize),
    /// Index of the first lag coordinate in `q` and their count.
    pub lag: (usize, usize),
    /// Index of the first feathering coordinate in `q` and their count (0 with rigid pitch).
    pub pitch: (usize, usize),
    /// Index of the rotor's azimuth perturbation `psi_s` in `q` and its count (0 or 1).
    pub drive: (usize, usize),
    /// Index of the first wing coordinate in `q` and their count.
    pub wing: (usize, usize),
}

impl StateLayout {
    /// Builds the layout from the rotor's multi-blade coordinates (collective, `1c`, `1s`, ...,
    /// `d`), which rotor DOFs are active, the wing's coordinates and the inflow states (rigid
    /// pitch: no feathering coordinates; [`Self::with_pitch`] for them).
    #[must_use]
    pub fn new(
        mbc: &[MbcHarmonic],
        flap_active: bool,
        lag_active: bool,
        wing: Vec<Coordinate>,
        inflow: Vec<Coordinate>,
    ) -> Self {
        Self::with_pitch(mbc, flap_active, lag_active, false, wing, inflow)
    }

    /// [`Self::new`] with the blade feathering coordinates (one per multi-blade coordinate,
    /// after the lag ones) when `pitch_active`.
    #[must_use]
    pub fn with_pitch(
        mbc: &[MbcHarmonic],
        flap_active: bool,
        lag_active: bool,
        pitch_active: bool,
        wing: Vec<Coordinate>,
        inflow: Vec<Coordinate>,
    ) -> Self {
        Self::with_rotor(
            mbc,
            RotorCoordinates {
                flap: flap_active,
                lag: lag_active,
                pitch: pitch_active,
                rotor_speed: false,
            },
            wing,
            inflow,
        )
    }

    /// The layout of the rotor coordinates `rotor` asks for (flap, lag and feathering MBC in
    /// that order, then the rotor's azimuth), the wing's coordinates and the inflow states.
    #[must_use]
    pub fn with_rotor(
        mbc: &[MbcHarmonic],
        rotor: RotorCoordinates,
        wing: Vec<Coordinate>,
        inflow: Vec<Coordinate>,
    ) -> Self {
        let RotorCoordinates {
            flap: flap_active,
            lag: lag_active,
            pitch: pitch_active,
            rotor_speed,
        } = rotor;
        let mut second = Vec::new();
        let flap_start = second.len();
        if flap_active {
            second.extend(mbc.iter().map(|&h| Coordinate::flap(h)));
        }
        let flap = (flap_start, second.len() - flap_start);
        let lag_start = second.len();
        if lag_active {
            second.extend(mbc.iter().map(|&h| Coordinate::lag(h)));
        }
        let lag = (lag_start, second.len() - lag_start);
        let pitch_start = second.len();
        if pitch_active {
            second.extend(mbc.iter().map(|&h| Coordinate::pitch(h)));
        }
        let pitch = (pitch_start, second.len() - pitch_start);
        let drive_start = second.len();
        if rotor_speed {
            second.push(Coordinate::rotor_azimuth());
        }
        let drive = (drive_start, second.len() - drive_start);
        let wing_start = second.len();
        let wing_count = wing.len();
        second.extend(wing);
        Self {
            second_order: second,
            first_order: inflow,
            flap,
            lag,
            pitch,
            drive,
            wing: (wing_start, wing_count),
        }
    }

    /// Number of second-order coordinates `q`.
    #[must_use]
    pub fn n_second(&self) -> usize {
        self.second_order.len()
    }

    /// Number of first-order (inflow) states.
    #[must_use]
    pub fn n_first(&self) -> usize {
        self.first_order.len()
    }

    /// Size of the first-order state `x = [q, q', lambda]`.
    #[must_use]
    pub fn n_states(&self) -> usize {
        2 * self.n_second() + self.n_first()
    }

    /// Index of the rate of second-order coordinate `i` in `x`.
    #[must_use]
    pub fn rate_index(&self, i: usize) -> usize {
        self.n_second() + i
    }

    /// Index of inflow state `j` in `x`.
    #[must_use]
    pub fn inflow_index(&self, j: usize) -> usize {
        2 * self.n_second() + j
    }

    /// Names of all states of `x`, in order.
    #[must_use]
    pub fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.second_order.iter().map(|c| c.name.clone()).collect();
        names.extend(
            self.second_order
                .iter()
                .map(|c| format!("d/dpsi {}", c.name)),
        );
        names.extend(self.first_order.iter().map(|c| c.name.clone()));
        names
    }

    /// The coordinate a state of `x` belongs to (rates map to their coordinate).
    #[must_use]
    pub fn coordinate_of_state(&self, state: usize) -> &Coordinate {
        let n = self.n_second();
        if state < n {
            &self.second_order[state]
        } else if state < 2 * n {
            &self.second_order[state - n]
        } else {
            &self.first_order[state - 2 * n]
        }
    }

    /// Index of the second-order coordinate with identity `id`.
    #[must_use]
    pub fn index_of(&self, id: CoordinateId) -> Option<usize> {
        self.second_order.iter().position(|c| c.id == id)
    }

    /// Index of the rotor's azimuth perturbation `psi_s` in `q` (with the drive train).
    #[must_use]
    pub fn rotor_azimuth_index(&self) -> Option<usize> {
        (self.drive.1 > 0).then_some(self.drive.0)
    }

    /// Index of the flap coordinate of multi-blade harmonic `harmonic` (`beta_0`: collective).
    #[must_use]
    pub fn flap_index(&self, harmonic: MbcHarmonic) -> Option<usize> {
        self.index_of(CoordinateId::Flap(harmonic))
    }
}
