//! The structure's coupled modes in vacuum: rotor spinning at Omega on the tilted pylon at the
//! elastic wing tip, no aerodynamics at all (no air loads on blades or wing, no inflow states).
//!
//! The model is the aircraft's own residual ([`Model::residual`]) with the air density set to
//! zero and the inflow model replaced by a fixed zero inflow, so every blade-element and strip
//! load vanishes identically (not a small density: the air-load terms are multiplied by an exact
//! zero). In multi-blade coordinates a rotor of three or more identical blades on a moving hub
//! without air loads is a time-invariant system, so the modes are the eigenvalues of the state
//! matrix `A = -(dG/dx')^-1 dG/dx` at one azimuth; the computation checks that `A` is the same
//! at other azimuths and refuses otherwise (a two-bladed rotor needs Floquet theory).
//!
//! The equilibrium is the vacuum static state: zero unless a flap or lag spring holds the blades
//! at a precone against centrifugal force, then found by Newton's method.
//!
//! Generalized masses of the wing coordinates are the diagonal of the coupled mass matrix
//! `dG/dq''` in SI units, split into the wing's own (the structure's matrix), what the pylon adds
//! (the same model with the pylon's mass and inertias set to zero, subtracted) and what the rotor
//! adds (the rest: blades carried by the hub). Both additions reach the wing through its tip
//! shapes (paper eq. 29): for a rigid body of mass matrix `M_b` (6 x 6 about the pivot, root
//! axes) the addition to a mode of tip shape `t` is `t^T M_b t`.

use crate::analysis::linearize::{JacobianScratch, jacobians, state_matrix};
use crate::analysis::modes::{coordinate_participation, mode_label, participation_coordinates};
use crate::model::aircraft::{AircraftSpec, InflowModelKind};
use crate::model::input::InputError;
use crate::model::system::{Controls, FlightCondition, Model, ModelError};
use crate::stability::StabilityError;
use crate::stability::floquet::FloquetWorkspace;
use faer::Mat;
use faer::linalg::solvers::Solve;
use std::path::Path;

/// Relative tolerance on the variation of the state matrix over the azimuth (a rotor of three
/// or more blades in vacuum is time-invariant to round-off).
pub const TIME_INVARIANCE_TOLERANCE: f64 = 1e-9;

/// The rotor of a vacuum mode computation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum RotorCondition {
    /// Spinning at the aircraft's rotor speed Omega (gyroscopic and centrifugal terms in).
    #[default]
    Spinning,
    /// Not turning: the non-rotating set, the limit Omega -> 0, evaluated at
    /// [`LOCKED_SPEED_FRACTION`] of Omega (module documentation).
    Locked,
}

impl RotorCondition {
    /// `spinning` or `locked`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Spinning => "spinning",
            Self::Locked => "locked",
        }
    }
}

/// The locked rotor is evaluated at this fraction of the rotor speed: the terms that vanish
/// with Omega (gyroscopic and multi-blade-transformation terms ~ Omega, centrifugal ~ Omega^2)
/// are then 1e-6 and 1e-12 of their spinning values, below the digits the tables show, while
/// the state matrix (time in rotor revolutions) stays well conditioned in double precision.
pub const LOCKED_SPEED_FRACTION: f64 = 1e-6;

/// Eigenvalues smaller than this (per rev of the aircraft's rotor speed) are free rigid
/// motions (a flap hinge without spring on a locked rotor): zero up to round-off, which for
/// such a double root is of order the square root of the machine precision.
pub const RIGID_MOTION_PER_REV: f64 = 1e-7;

/// Errors of the vacuum mode computation.
#[derive(Debug, thiserror::Error)]
pub enum VacuumModesError {
    /// The aircraft could not be built in vacuum.
    #[error("{0}")]
    Input(#[from] InputError),
    /// The residual failed.
    #[error("{0}")]
    Model(#[from] ModelError),
    /// The eigen-analysis failed.
    #[error("{0}")]
    Stability(#[from] StabilityError),
    /// The system is periodic in the azimuth (two-bladed rotor): the constant-coefficient modes
    /// do not exist.
    #[error(
        "the vacuum system varies with the azimuth (relative change {variation:.2e} of the state \
         matrix): a {blades}-bladed rotor needs Floquet theory; vacuum modes need 3 or more blades"
    )]
    Periodic {
        /// Number of blades.
        blades: usize,
        /// Largest relative change of the state matrix over the azimuth.
        variation: f64,
    },
    /// No static equilibrium was found.
    #[error("no static equilibrium in vacuum: Newton's method left a residual of {residual:.2e}")]
    NoEquilibrium {
        /// Largest remaining residual.
        residual: f64,
    },
}

/// What the structure adds to one wing coordinate's generalized mass (SI: kg for translations,
/// kg m^2 for rotations, per unit of the coordinate's tip motion).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WingCoordinateMass {
    /// State name (`wing.q1`).
    pub name: String,
    /// The wing's own generalized mass (the structure's mass matrix).
    pub own: f64,
    /// Added by the pylon (rigid body at the tip) through the tip shape.
    pub pylon: f64,
    /// Added by the rotor (blades carried by the hub) through the tip shape.
    pub rotor: f64,
    /// The total: the diagonal entry of the coupled mass matrix.
    pub total: f64,
    /// The coordinate's stiffness (SI).
    pub stiffness: f64,
    /// The coordinate's structural damping (SI).
    pub damping: f64,
}

/// One coupled mode of the structure in vacuum.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VacuumMode {
    /// Label: the coordinate (group) with the largest share of the mode's kinetic energy
    /// (`wing.q1`, `beta_1reg`, `xi_0`, ...), as in the Floquet mode tables.
    pub label: String,
    /// Eigenvalue real part (1/rev).
    pub eigenvalue_real_per_rev: f64,
    /// Eigenvalue imaginary part (1/rev), >= 0 (one of each conjugate pair is listed).
    pub eigenvalue_imag_per_rev: f64,
    /// Damped frequency (per rev).
    pub frequency_per_rev: f64,
    /// Damped frequency (Hz).
    pub frequency_hz: f64,
    /// Damping ratio `-Re(s) / |s|`; `None` for a zero eigenvalue (a free rigid motion,
    /// `|s|` below [`RIGID_MOTION_PER_REV`]).
    pub damping_ratio: Option<f64>,
    /// The coordinates with the largest kinetic-energy shares, largest first (share >= 1%).
    pub leading: Vec<(String, f64)>,
}

/// The vacuum modes at one pylon tilt.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VacuumModes {
    /// Pylon tilt (deg).
    pub tilt_deg: f64,
    /// Rotor speed Omega (rad/s) of the aircraft; frequencies per rev are per rev of it, also
    /// for a locked rotor.
    pub rotor_speed_rad_s: f64,
    /// Spinning or locked.
    pub rotor: RotorCondition,
    /// Modes, ascending in frequency (one per conjugate pair, real modes once).
    pub modes: Vec<VacuumMode>,
    /// Generalized masses of the wing coordinates with the pylon's and rotor's additions.
    pub wing_masses: Vec<WingCoordinateMass>,
    /// Largest relative change of the state matrix over the azimuth (round-off).
    pub time_variation: f64,
}

/// The aircraft in vacuum: the same structure with zero air density and a fixed zero inflow
/// (no inflow states, no wake bending).
pub fn vacuum_model(spec: &AircraftSpec, base_dir: &Path) -> Result<Model, InputError> {
    vacuum_model_with(spec, base_dir, RotorCondition::Spinning)
}

/// [`vacuum_model`] with the rotor spinning or locked (rotor speed times
/// [`LOCKED_SPEED_FRACTION`]).
pub fn vacuum_model_with(
    spec: &AircraftSpec,
    base_dir: &Path,
    rotor: RotorCondition,
) -> Result<Model, InputError> {
    let mut spec = spec.clone();
    spec.inflow.model = InflowModelKind::Uniform;
    spec.inflow.wake_bending = 0.0;
    if rotor == RotorCondition::Locked {
        spec.rotor.rotor_speed_rad_s *= LOCKED_SPEED_FRACTION;
    }
    let mut model = Model::new(&spec, base_dir)?;
    model.density = 0.0;
    Ok(model)
}

/// The coupled mass matrix `dG/dq''` (model units) at state `x` and azimuth 0.
fn mass_diagonal(model: &Model, cond: &FlightCondition, x: &[f64]) -> Result<Vec<f64>, ModelError> {
    let n = model.n_states();
    let n2 = model.layout.n_second();
    let mut scratch = JacobianScratch::default();
    let jac = jacobians(
        model,
        cond,
        &Controls::default(),
        0.0,
        x,
        &vec![0.0; n],
        false,
        &mut scratch,
    )?;
    Ok((0..n2).map(|i| jac.d_rate[(n2 + i, n2 + i)]).collect())
}

/// SI generalized masses of the wing coordinates from a model-unit mass diagonal: row `k` is
/// `M_SI s_k^2 / I_b` (rows are virtual work over `I_b Omega^2`, time is the azimuth).
pub(crate) fn wing_si_masses(model: &Model, diagonal: &[f64]) -> Vec<f64> {
    let (start, count) = model.layout.wing;
    (0..count)
        .map(|k| {
            let s = model.wing.coordinates[k].si_per_unit;
            diagonal[start + k] * model.rotor.flap_inertia / (s * s)
        })
        .collect()
}

/// The static equilibrium in vacuum (zero rates): zero when the residual vanishes there,
/// otherwise Newton's method from zero.
pub(crate) fn static_equilibrium(
    model: &Model,
    cond: &FlightCondition,
) -> Result<Vec<f64>, VacuumModesError> {
    let n = model.n_states();
    let mut x = vec![0.0; n];
    let xdot = vec![0.0; n];
    let mut scratch = JacobianScratch::default();
    let controls = Controls::default();
    let mut largest = f64::INFINITY;
    for _ in 0..30 {
        let jac = jacobians(model, cond, &controls, 0.0, &x, &xdot, false, &mut scratch)?;
        largest = jac.residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        // Relative to the stiffness scale (model units grow as 1/Omega^2 for a locked rotor).
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .fold(1.0f64, |m, (i, j)| m.max(jac.d_state[(i, j)].abs()));
        if largest <= 1e-13 * scale {
            return Ok(x);
        }
        let mut step = Mat::<f64>::from_fn(n, 1, |i, _| -jac.residual[i]);
        jac.d_state.partial_piv_lu().solve_in_place(&mut step);
        if (0..n).any(|i| !step[(i, 0)].is_finite()) {
            break;
        }
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += step[(i, 0)];
        }
    }
    Err(VacuumModesError::NoEquilibrium { residual: largest })
}

/// The structure's coupled modes in vacuum at pylon tilt `tilt_deg`, rotor spinning at its
/// rotor speed, and the wing coordinates' generalized masses with what the pylon and the rotor
/// add. `spec` and `base_dir` as for [`Model::new`].
pub fn vacuum_modes(
    spec: &AircraftSpec,
    base_dir: &Path,
    tilt_deg: f64,
) -> Result<VacuumModes, VacuumModesError> {
    vacuum_modes_with(spec, base_dir, tilt_deg, RotorCondition::Spinning)
}

/// The state matrix `A` at azimuth `psi` and the model-unit mass diagonal.
fn state_matrix_at(
    model: &Model,
    cond: &FlightCondition,
    x: &[f64],
    psi: f64,
    scratch: &mut JacobianScratch,
) -> Result<(Mat<f64>, Vec<f64>), VacuumModesError> {
    let n = model.n_states();
    let n2 = model.layout.n_second();
    let jac = jacobians(
        model,
        cond,
        &Controls::default(),
        psi,
        x,
        &vec![0.0; n],
        false,
        scratch,
    )?;
    let diagonal: Vec<f64> = (0..n2).map(|i| jac.d_rate[(n2 + i, n2 + i)]).collect();
    Ok((state_matrix(&jac)?, diagonal))
}

/// The coupled modes of `model` (a vacuum model) about the static state `x` at azimuth 0: the
/// eigenvalues of `A` in ascending frequency with their labels and leading coordinates, and
/// the largest relative change of `A` over the azimuth when `check_time_invariance` (refused
/// above [`TIME_INVARIANCE_TOLERANCE`]). `speed_fraction` is the model's rotor speed over the
/// aircraft's (1, or [`LOCKED_SPEED_FRACTION`]): frequencies are per rev of the aircraft's.
pub(crate) fn coupled_modes(
    model: &Model,
    cond: &FlightCondition,
    x: &[f64],
    speed_fraction: f64,
    check_time_invariance: bool,
    scratch: &mut JacobianScratch,
) -> Result<(Vec<VacuumMode>, Vec<f64>, f64), VacuumModesError> {
    let n = model.n_states();
    let (a, diagonal) = state_matrix_at(model, cond, x, 0.0, scratch)?;
    let mut variation = 0.0f64;
    if check_time_invariance {
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(a[(i, j)].abs()));
        let period = model.period();
        for k in 1..4 {
            let psi = period * f64::from(k) / 4.0;
            let (a_k, _) = state_matrix_at(model, cond, x, psi, scratch)?;
            for i in 0..n {
                for j in 0..n {
                    variation = variation.max((a_k[(i, j)] - a[(i, j)]).abs() / scale.max(1e-300));
                }
            }
        }
        if variation > TIME_INVARIANCE_TOLERANCE {
            return Err(VacuumModesError::Periodic {
                blades: model.rotor.blades,
                variation,
            });
        }
    }

    // Kinetic-energy weights: the coupled mass matrix's diagonal.
    let weights: Vec<f64> = diagonal.iter().map(|m| m.abs()).collect();
    let coordinates = participation_coordinates(&model.layout);
    let mut eig = FloquetWorkspace::new(n);
    eig.eigen(a.as_ref())?;
    let values = eig.eigenvalues().to_vec();
    let vectors = eig.right_eigenvectors();
    // Rad/s per unit of the model's eigenvalues (time in revolutions of the model's rotor).
    let omega = model.rotor.omega_rad_s;
    let mut modes = Vec::new();
    for (j, s) in values.iter().enumerate() {
        if s.im < 0.0 {
            continue;
        }
        let state_share: Vec<f64> = (0..n).map(|i| vectors[(i, j)].norm_sqr()).collect();
        let share = coordinate_participation(&model.layout, &state_share, &weights);
        let magnitude = s.re.hypot(s.im);
        let (re, im) = (s.re * speed_fraction, s.im * speed_fraction);
        let label = mode_label(&coordinates, &share, im).name;
        let mut leading: Vec<(String, f64)> = coordinates
            .iter()
            .zip(&share)
            .filter(|(_, p)| **p >= 0.01)
            .map(|(c, p)| (c.name.clone(), *p))
            .collect();
        leading.sort_by(|a, b| b.1.total_cmp(&a.1));
        modes.push(VacuumMode {
            label,
            eigenvalue_real_per_rev: re,
            eigenvalue_imag_per_rev: im,
            frequency_per_rev: im,
            frequency_hz: s.im * omega / (2.0 * std::f64::consts::PI),
            damping_ratio: (magnitude * speed_fraction > RIGID_MOTION_PER_REV)
                .then(|| -s.re / magnitude),
            leading,
        });
    }
    modes.sort_by(|a, b| {
        a.frequency_per_rev.total_cmp(&b.frequency_per_rev).then(
            b.eigenvalue_real_per_rev
                .total_cmp(&a.eigenvalue_real_per_rev),
        )
    });
    Ok((modes, diagonal, variation))
}

/// [`vacuum_modes`] with the rotor spinning or locked.
pub fn vacuum_modes_with(
    spec: &AircraftSpec,
    base_dir: &Path,
    tilt_deg: f64,
    rotor: RotorCondition,
) -> Result<VacuumModes, VacuumModesError> {
    let model = vacuum_model_with(spec, base_dir, rotor)?;
    let speed_fraction = match rotor {
        RotorCondition::Spinning => 1.0,
        RotorCondition::Locked => LOCKED_SPEED_FRACTION,
    };
    let cond = FlightCondition::steady(tilt_deg, 0.0);
    let x = static_equilibrium(&model, &cond)?;
    let mut scratch = JacobianScratch::default();
    let (modes, diagonal, variation) =
        coupled_modes(&model, &cond, &x, speed_fraction, true, &mut scratch)?;

    // Generalized masses of the wing coordinates, with the pylon's addition from the same model
    // without the pylon.
    let total = wing_si_masses(&model, &diagonal);
    let mut bare = spec.clone();
    bare.pylon.mass_kg = 0.0;
    bare.pylon.pitch_inertia_kg_m2 = 0.0;
    bare.pylon.roll_inertia_kg_m2 = 0.0;
    bare.pylon.yaw_inertia_kg_m2 = 0.0;
    let bare_model = vacuum_model_with(&bare, base_dir, rotor)?;
    let without_pylon = wing_si_masses(&bare_model, &mass_diagonal(&bare_model, &cond, &x)?);
    let wing_start = model.layout.wing.0;
    // The wing's own matrices are the structure's (a model without one has no wing coordinates).
    let wing_structures = model.wing.structure().into_iter();
    let wing_masses = wing_structures
        .flat_map(|structure| (0..model.layout.wing.1).map(move |k| (structure, k)))
        .map(|(structure, k)| {
            let own = structure.mass()[(k, k)];
            WingCoordinateMass {
                name: model.layout.second_order[wing_start + k].name.clone(),
                own,
                pylon: total[k] - without_pylon[k],
                rotor: without_pylon[k] - own,
                total: total[k],
                stiffness: structure.stiffness()[(k, k)],
                damping: structure.damping()[(k, k)],
            }
        })
        .collect();
    Ok(VacuumModes {
        tilt_deg,
        rotor_speed_rad_s: spec.rotor.rotor_speed_rad_s,
        rotor,
        modes,
        wing_masses,
        time_variation: variation,
    })
}
