//! One flight condition end to end: trim, linearization at `N_psi` azimuths, Floquet analysis,
//! and mode labels from the participation of the named states.

use super::linearize::{JacobianScratch, ResidualDerivatives, derivatives, state_matrix_from};
use super::trim::{TrimCache, TrimError, TrimSettings, TrimSolution, trim_with_cache};
use crate::model::layout::{Coordinate, CoordinateId, CoordinateKind, StateLayout};
use crate::model::system::{FlightCondition, Model, ModelError};
use crate::model::wing::WingMotion;
use crate::stability::floquet::{FloquetOptions, FloquetWorkspace, FrequencyResolution, analyze};
use crate::stability::mbc::MbcHarmonic;
use crate::stability::periodic::{
    DEFAULT_EXPONENT_TOLERANCE_PER_S, DEFAULT_LEAST_DAMPED_BELOW_PER_S,
};
use crate::stability::{
    Integrator, MonodromyOptions, MonodromyWorkspace, SampledPeriodicSystem, StabilityError,
    StepControl,
};
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// First azimuth-sample count of a point (and the fixed count's usual value).
pub const DEFAULT_AZIMUTH_SAMPLES: usize = 24;
/// Cap on the azimuth samples the accuracy-driven doubling may reach (24 x 2^5).
pub const DEFAULT_MAX_AZIMUTH_SAMPLES: usize = 768;

/// Settings of the stability analysis of one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointSettings {
    /// Trim solver settings.
    pub trim: TrimSettings,
    /// Azimuths at which A(psi) is sampled over one period (Fourier-interpolated between): the
    /// count, or with [`PointSettings::max_azimuth_samples`] the first count of the doubling.
    pub azimuth_samples: usize,
    /// `Some(cap)` (the default, [`DEFAULT_MAX_AZIMUTH_SAMPLES`]): the sample count is chosen
    /// by accuracy, doubled from `azimuth_samples` until the least-damped exponents of N and
    /// 2N samples agree to the step control's tolerance (the N-sample result is kept, its
    /// error estimated by the change); `None`: `azimuth_samples` exactly (a sweep's
    /// `run.azimuth_samples`).
    pub max_azimuth_samples: Option<usize>,
    /// Monodromy integrator.
    pub integrator: Integrator,
    /// Integration steps over one period: `Some(n)` a fixed count (a sweep's
    /// `run.integrator_steps`), `None` (the default) chosen by accuracy
    /// ([`StepControl::default_accuracy`]: doubling until the exponents with damping below
    /// 20 1/s agree to 1e-6 1/s).
    pub steps: Option<usize>,
}

impl PointSettings {
    /// The monodromy's step control for a rotor at `omega_rad_s` (the system is in azimuth).
    #[must_use]
    pub fn step_control(&self, omega_rad_s: f64) -> StepControl {
        self.steps.map_or_else(
            || StepControl::default_accuracy(omega_rad_s),
            StepControl::Fixed,
        )
    }

    /// Defaults for `model`: its trim settings, azimuth samples from 24 and 6th-order Magnus
    /// steps, both chosen by accuracy.
    #[must_use]
    pub fn for_model(model: &Model) -> Self {
        Self {
            trim: TrimSettings::from_model(model),
            azimuth_samples: DEFAULT_AZIMUTH_SAMPLES,
            max_azimuth_samples: Some(DEFAULT_MAX_AZIMUTH_SAMPLES),
            integrator: Integrator::Magnus6,
            steps: None,
        }
    }
}

/// Why a point failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// Trim failed.
    #[error("trim: {0}")]
    Trim(#[from] TrimError),
    /// Linearization failed.
    #[error("linearization: {0}")]
    Model(#[from] ModelError),
    /// Floquet analysis failed.
    #[error("floquet: {0}")]
    Stability(#[from] StabilityError),
    /// With a free drive train the rotor's azimuth is neutral, so one Floquet multiplier is 1;
    /// no real multiplier of a mode mostly in `psi_s` lay within
    /// [`NEUTRAL_MULTIPLIER_TOLERANCE`] of it.
    #[error(
        "floquet: the free drive train's neutral multiplier 1 was not found (the nearest real \
         multiplier of a mode mostly in psi_s lies {distance:.3e} from it, more than \
         {NEUTRAL_MULTIPLIER_TOLERANCE:e})"
    )]
    NeutralMultiplier {
        /// `|Lambda - 1|` of the nearest multiplier.
        distance: f64,
    },
}

/// How close to 1 the neutral multiplier of a free drive train's rotor azimuth must come
/// (`|Lambda - 1|`). Where A(psi) is smooth it is 1 to 1e-10 or better (the step and sample
/// controls' exponent tolerance times the period is 4e-8); with reversed flow at tilt 0 its
/// distance is the error the non-smooth A(psi) leaves (measured on the baseline with the wake
/// bent: 1e-7 at V/(Omega R) 0.2, 2e-6 at 0.3, 4e-5 at 0.5; docs/MODEL.md). The tolerance
/// sits above that and far below the `|Lambda - 1|` of the rotor's speed mode
/// (`1 - exp(-sigma T)`, a few percent).
pub const NEUTRAL_MULTIPLIER_TOLERANCE: f64 = 1e-3;

/// One mode of the linearized periodic system at one point, as reported in tables and stored
/// by sweeps (`sweep::running::record::ModeReport` is this type).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// The mode's name: the dominant coordinate (`beta_1c`, `xi_1s`, `wing.q2`,
    /// `inflow.lambda_0`). In a sweep's `points.jsonl` this is the point-local label; the
    /// tracked label across the grid is in `modes.csv`.
    pub label: String,
    /// Damped frequency in Hz (resolved from the periodic eigenvector's harmonic content).
    pub frequency_hz: f64,
    /// Damped frequency per rotor revolution.
    pub frequency_per_rev: f64,
    /// Damping in 1/s, `-Re(eta)`: positive means stable.
    pub damping_per_s: f64,
    /// Damping ratio `-Re(eta) / |eta|` (positive means stable); null when the frequency is
    /// `unresolved` (a ratio from the principal value would mean nothing; the damping in 1/s
    /// stays).
    pub damping_ratio: Option<f64>,
    /// The coordinates with the largest kinetic-energy participation (name, share), largest
    /// first.
    pub dominant_states: Vec<(String, f64)>,
    /// The participation share of the group the label names (a coordinate, or a cyclic pair
    /// `n c` + `n s`): how clean the mode is (the tracker seeds labels where it is dominant).
    #[serde(default)]
    pub label_share: f64,
    /// The complex eigenvector `[re, im]` over the position and inflow states (unit norm), used
    /// for the modal assurance criterion between neighbouring points.
    pub shape: Vec<[f64; 2]>,
    /// How the frequency was resolved: `harmonic_content`, `averaged_system`, or `unresolved`
    /// (then `frequency_hz` is the principal value, below half the harmonic spacing).
    #[serde(default)]
    pub frequency_resolution: FrequencyResolution,
    /// The Floquet multiplier is at or near round-off (a heavily damped mode whose damping the
    /// monodromy does not determine, above or below, and whose frequency and shape are
    /// noise): not a physical mode.
    #[serde(default)]
    pub multiplier_at_roundoff: bool,
    /// A real multiplier that may be one of a complex pair split onto the real axis by
    /// round-off (its real neighbour within their error bounds): frequency unknown. Written
    /// only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub split_complex_pair: bool,
    /// Kinetic-energy participation summed per coordinate group ([`participation_groups`]),
    /// each with what the group is: stored `[group, share, kind]`, largest first, shares of at
    /// least 0.5 %. Tracked branches are named from these shares summed along the branch.
    /// Empty in records written before it existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub participation_groups: Vec<ParticipationGroup>,
    /// The physical family of the group the label names, from the coordinates' typed
    /// identities. Absent (`None`) in records written before it existed; read it with
    /// [`ModeReport::family`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<ModeFamily>,
}

impl ModeReport {
    /// The physical family of the mode (of the group its label names): the stored
    /// [`ModeReport::family`]; for a record written before the family was stored, read back
    /// from its label ([`ModeFamily::of_legacy_label`]).
    #[must_use]
    pub fn family(&self) -> ModeFamily {
        self.family
            .unwrap_or_else(|| ModeFamily::of_legacy_label(&self.label))
    }
}

/// Timings of one point (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointTimings {
    /// Trim.
    pub trim_s: f64,
    /// Linearization (A(psi) samples).
    pub linearize_s: f64,
    /// Monodromy and eigen-analysis.
    pub floquet_s: f64,
}

/// What the Floquet stage of one point did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FloquetSummary {
    /// Magnus steps per period of the accepted monodromy.
    pub steps: usize,
    /// With the accuracy-driven step control: the largest change [1/s] of a least-damped
    /// exponent between the last two step counts (None for a fixed count).
    pub exponent_change_per_s: Option<f64>,
    /// Integrations run (1 for a fixed count).
    pub integrations: u32,
    /// Azimuth samples of A(psi) the accepted result used. Absent in records written before
    /// the count was chosen by accuracy (then 24).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub azimuth_samples: Option<usize>,
    /// With the samples chosen by accuracy: the largest change [1/s] of a least-damped
    /// exponent between the accepted count and twice it (None for a fixed count).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_change_per_s: Option<f64>,
    /// The sample doubling reached its cap ([`DEFAULT_MAX_AZIMUTH_SAMPLES`]) before two counts
    /// agreed to the tolerance: `azimuth_samples` is the cap's count and
    /// `sample_change_per_s` (above the tolerance) its last change, an estimate of the error
    /// that remains (A(psi) is not smooth where reversed flow crosses the quadrature points).
    /// Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub samples_at_cap: bool,
    /// With a free drive train: `|Lambda - 1|` of the multiplier removed from the modes as the
    /// rotor azimuth's neutral one (the free rotor makes the system autonomous, so its periodic
    /// orbit has the multiplier 1 exactly). Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutral_multiplier_distance: Option<f64>,
}

/// The result of one point.
#[derive(Clone, Debug)]
pub struct PointAnalysis {
    /// The trimmed orbit.
    pub trim: TrimSolution,
    /// Modes sorted by frequency.
    pub modes: Vec<ModeReport>,
    /// Timings.
    pub timings: PointTimings,
    /// Steps and accuracy of the monodromy.
    pub floquet: FloquetSummary,
}

/// Per-worker buffers of a point analysis.
pub struct PointWorkspace {
    trim: TrimCache,
    jac: JacobianScratch,
    mono: MonodromyWorkspace,
    floquet: FloquetWorkspace,
}

impl PointWorkspace {
    /// Buffers for `model`.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        let n = model.n_states();
        Self {
            trim: TrimCache::default(),
            jac: JacobianScratch::default(),
            mono: MonodromyWorkspace::new(n),
            floquet: FloquetWorkspace::new(n),
        }
    }
}

/// Samples `A(psi)` at `count` equally spaced azimuths over the orbit's period.
pub fn sample_state_matrices(
    model: &Model,
    sol: &TrimSolution,
    count: usize,
    scratch: &mut JacobianScratch,
) -> Result<Vec<Mat<f64>>, ModelError> {
    sample_with_energy_weights(model, sol, count, scratch).map(|(samples, _)| samples)
}

/// [`sample_state_matrices`] and [`energy_weights`] together: the weights come from the mass
/// matrix of the first sample (psi = 0, the state [`energy_weights`] evaluates), so they cost
/// no Jacobian of their own. With `count = 0`, no samples and the weights evaluated alone.
fn sample_with_energy_weights(
    model: &Model,
    sol: &TrimSolution,
    count: usize,
    scratch: &mut JacobianScratch,
) -> Result<(Vec<Mat<f64>>, Vec<f64>), ModelError> {
    if count == 0 {
        return Ok((Vec::new(), energy_weights(model, sol, scratch)?));
    }
    let mut weights = Vec::new();
    let samples = (0..count)
        .map(|k| {
            let psi = sol.period * k as f64 / count as f64;
            let jac = derivatives_on_orbit(model, sol, psi, scratch)?;
            if k == 0 {
                weights = weights_from_mass_matrix(model, &jac.d_rate);
            }
            state_matrix_from(jac, scratch)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((samples, weights))
}

/// Trims, linearizes and analyses one flight condition.
pub fn analyze_point(
    model: &Model,
    cond: &FlightCondition,
    target_ct: f64,
    settings: &PointSettings,
    warm: Option<&TrimSolution>,
    ws: &mut PointWorkspace,
) -> Result<PointAnalysis, PointError> {
    let t0 = Instant::now();
    let sol = trim_with_cache(model, cond, target_ct, &settings.trim, warm, &mut ws.trim)?;
    let t1 = Instant::now();
    let (mut samples, weights) =
        sample_with_energy_weights(model, &sol, settings.azimuth_samples, &mut ws.jac)?;
    let mut system = SampledPeriodicSystem::from_samples(sol.period, &samples)?;
    let t2 = Instant::now();
    let mut linearize_s = (t2 - t1).as_secs_f64();
    let mono_opts = MonodromyOptions {
        integrator: settings.integrator,
        steps: settings.step_control(model.rotor.omega_rad_s),
        record_trajectory: true,
        parallelism: faer::Par::Seq,
    };
    let options = FloquetOptions::azimuth(model.rotor.omega_rad_s);
    let mut result = analyze(&system, &mono_opts, &options, &mut ws.mono, &mut ws.floquet)?;
    let mut sample_change_per_s = None;
    let mut samples_at_cap = false;
    if let Some(max_samples) = settings.max_azimuth_samples {
        let tolerance_per_s = DEFAULT_EXPONENT_TOLERANCE_PER_S;
        loop {
            let t_lin = Instant::now();
            let finer = refine_samples(model, &sol, &samples, &mut ws.jac)?;
            let finer_system = SampledPeriodicSystem::from_samples(sol.period, &finer)?;
            linearize_s += t_lin.elapsed().as_secs_f64();
            // The check integrates the finer samples with the steps the accepted result's
            // step control chose (one integration, not a second step doubling): the two
            // differ only in their samples. A count that fails the check is analysed again
            // with the step control before it becomes the result.
            let check_opts = MonodromyOptions {
                steps: StepControl::Fixed(result.monodromy.steps),
                ..mono_opts
            };
            let check = analyze(
                &finer_system,
                &check_opts,
                &options,
                &mut ws.mono,
                &mut ws.floquet,
            )?;
            let change = least_damped_change(&result.modes, &check.modes, result.period_s);
            if change <= tolerance_per_s {
                sample_change_per_s = Some(change);
                break;
            }
            let fine = analyze(
                &finer_system,
                &mono_opts,
                &options,
                &mut ws.mono,
                &mut ws.floquet,
            )?;
            samples = finer;
            system = finer_system;
            result = fine;
            if 2 * samples.len() > max_samples {
                // At the cap the finest count is kept, and the record says that its
                // least-damped exponents still moved by `change` at the last doubling
                // (`samples_at_cap`): the point is not failed, its accuracy is reported.
                sample_change_per_s = Some(change);
                samples_at_cap = true;
                break;
            }
        }
        // The accepted count's modes are the ones `result` holds (below the cap the coarser
        // of the last two counts); `ws.mono` may hold the finer check, so nothing below
        // reads it.
    }
    drop(system);
    let neutral_multiplier_distance = if model.rotor.drive.is_some_and(|d| d.azimuth_is_neutral()) {
        let k = neutral_azimuth_mode(model, &result.modes, &weights)?;
        let m = result.modes.remove(k);
        Some((m.multiplier.re - 1.0).abs())
    } else {
        None
    };
    let t3 = Instant::now();
    let modes = result
        .modes
        .iter()
        .map(|m| {
            let participation = coordinate_participation(&model.layout, &m.participation, &weights);
            let names = coordinate_names(&model.layout);
            let coordinates = participation_coordinates(&model.layout);
            let mut order: Vec<usize> = (0..participation.len()).collect();
            order.sort_by(|&a, &b| participation[b].total_cmp(&participation[a]));
            let dominant_states: Vec<(String, f64)> = order
                .iter()
                .take(3)
                .filter(|&&i| participation[i] > 0.02)
                .map(|&i| (names[i].clone(), participation[i]))
                .collect();
            let ModeLabel {
                name: label,
                share: label_share,
                family,
            } = mode_label(&coordinates, &participation, m.frequency_per_rev);
            let groups = participation_groups(&coordinates, &participation, m.frequency_per_rev);
            let n2 = model.layout.n_second();
            let n1 = model.layout.n_first();
            let shape = m
                .eigenvector
                .iter()
                .take(n2)
                .chain(m.eigenvector.iter().skip(2 * n2).take(n1))
                .map(|z| [z.re, z.im])
                .collect();
            ModeReport {
                label,
                frequency_hz: m.frequency_hz,
                frequency_per_rev: m.frequency_per_rev,
                damping_per_s: m.damping_per_s,
                damping_ratio: m.damping_ratio,
                dominant_states,
                label_share,
                shape,
                frequency_resolution: m.frequency_resolution,
                multiplier_at_roundoff: m.multiplier_at_roundoff,
                split_complex_pair: m.split_complex_pair,
                participation_groups: groups,
                family: Some(family),
            }
        })
        .collect();
    Ok(PointAnalysis {
        trim: sol,
        modes,
        timings: PointTimings {
            trim_s: (t1 - t0).as_secs_f64(),
            linearize_s,
            floquet_s: (t3 - t1).as_secs_f64() - linearize_s,
        },
        floquet: FloquetSummary {
            steps: result.monodromy.steps,
            exponent_change_per_s: match mono_opts.steps {
                StepControl::Exponents { .. } => result
                    .monodromy
                    .error_estimate
                    .map(|e| e * options.time_rate()),
                _ => None,
            },
            integrations: result.monodromy.integrations,
            azimuth_samples: Some(samples.len()),
            sample_change_per_s,
            samples_at_cap,
            neutral_multiplier_distance,
        },
    })
}

/// The free drive train's neutral mode among `modes`: the real multiplier nearest to 1 whose
/// kinetic energy lies mostly in the rotor's azimuth `psi_s` (the orbit's phase shift moves
/// the whole rotor), within [`NEUTRAL_MULTIPLIER_TOLERANCE`] of 1.
fn neutral_azimuth_mode(
    model: &Model,
    modes: &[crate::stability::floquet::FloquetMode],
    weights: &[f64],
) -> Result<usize, PointError> {
    let azimuth = model.layout.rotor_azimuth_index();
    let candidates = modes.iter().enumerate().filter(|(_, m)| {
        let share = coordinate_participation(&model.layout, &m.participation, weights);
        m.multiplier.im == 0.0 && azimuth.is_some_and(|i| share[i] > 0.5)
    });
    let nearest = candidates
        .map(|(k, m)| (k, (m.multiplier.re - 1.0).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match nearest {
        Some((k, distance)) if distance <= NEUTRAL_MULTIPLIER_TOLERANCE => Ok(k),
        _ => Err(PointError::NeutralMultiplier {
            distance: nearest.map_or(f64::INFINITY, |(_, d)| d),
        }),
    }
}

/// Twice the samples: the given ones (at even positions: `psi_2j` of 2N equals `psi_j` of N
/// exactly, the period times an even integer over an even count) and new ones between.
fn refine_samples(
    model: &Model,
    sol: &TrimSolution,
    samples: &[Mat<f64>],
    scratch: &mut JacobianScratch,
) -> Result<Vec<Mat<f64>>, ModelError> {
    let count = 2 * samples.len();
    let mut finer = Vec::with_capacity(count);
    for (j, coarse) in samples.iter().enumerate() {
        finer.push(coarse.clone());
        let k = 2 * j + 1;
        let psi = sol.period * k as f64 / count as f64;
        let jac = derivatives_on_orbit(model, sol, psi, scratch)?;
        finer.push(state_matrix_from(jac, scratch)?);
    }
    Ok(finer)
}

/// The largest change [1/s] of a least-damped exponent between two analyses of one point: for
/// every mode of `fine` with damping at most [`DEFAULT_LEAST_DAMPED_BELOW_PER_S`] (not at
/// round-off), and always the least-damped one, the distance `|ln(Lambda_c / Lambda_f)| / T`
/// to the nearest multiplier of `coarse` (as the step control compares them).
fn least_damped_change(
    coarse: &[crate::stability::FloquetMode],
    fine: &[crate::stability::FloquetMode],
    period_s: f64,
) -> f64 {
    let least = fine
        .iter()
        .map(|m| m.damping_per_s)
        .fold(f64::INFINITY, f64::min);
    let multiplier =
        |m: &crate::stability::FloquetMode| faer::c64::new(m.multiplier.re, m.multiplier.im);
    fine.iter()
        .filter(|m| {
            !m.multiplier_at_roundoff
                && (m.damping_per_s <= DEFAULT_LEAST_DAMPED_BELOW_PER_S || m.damping_per_s == least)
        })
        .map(|f| {
            let lf = multiplier(f);
            coarse
                .iter()
                .map(|c| {
                    // Conjugates are one mode: compare with the nearer member.
                    let lc = multiplier(c);
                    [lc, lc.conj()]
                        .iter()
                        .map(|z| {
                            let r = *z / lf;
                            faer::c64::new(r.norm().ln(), r.im.atan2(r.re)).norm() / period_s
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// A mode's label: the name of its dominant coordinate group, the group's participation share
/// and the group's physical family.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeLabel {
    /// `beta_1reg`, `xi_0`, `wing.q2`, `inflow.lambda_0`, ...
    pub name: String,
    /// The group's share of the participation.
    pub share: f64,
    /// The group's family (from the coordinates' identities).
    pub family: ModeFamily,
}

/// The label of a mode from its coordinate participation (`coordinates` in the order of
/// [`participation_coordinates`]): the coordinate group with the largest share, where the
/// cosine and sine coordinates of one rotor harmonic (`beta_1c`, `beta_1s`) form one group. A
/// cyclic pair in the fixed frame is a whirling mode: `beta_1reg` (regressive: below 1/rev) or
/// `beta_1prog` (progressive: above 1/rev). The inflow states form one group, named by its
/// largest state. Groups come from the coordinates' identities, never from their names.
/// Returns the label, the group's share and its family.
#[must_use]
pub fn mode_label(
    coordinates: &[&Coordinate],
    participation: &[f64],
    frequency_per_rev: f64,
) -> ModeLabel {
    /// A group of coordinates a mode is labelled by.
    #[derive(Clone, Copy, PartialEq)]
    enum Group {
        /// The cosine and sine coordinates of one harmonic of flap, lag or feathering.
        Cyclic { kind: CoordinateKind, harmonic: u32 },
        /// All inflow states.
        Inflow,
        /// One coordinate on its own (by its position).
        Single(usize),
    }
    let group_of = |i: usize, c: &Coordinate| match c.id {
        CoordinateId::Flap(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n))
        | CoordinateId::Lag(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n))
        | CoordinateId::Pitch(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n)) => Group::Cyclic {
            kind: c.kind(),
            harmonic: n,
        },
        // All inflow states form one group (a dynamic-wake mode spreads over many of them).
        CoordinateId::InflowMean | CoordinateId::Inflow(_) => Group::Inflow,
        _ => Group::Single(i),
    };
    let mut groups: Vec<(Group, f64)> = Vec::new();
    for (i, (c, share)) in coordinates.iter().zip(participation).enumerate() {
        let key = group_of(i, c);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1 += share,
            None => groups.push((key, *share)),
        }
    }
    groups
        .into_iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or_else(
            || ModeLabel {
                name: String::new(),
                share: 0.0,
                family: ModeFamily::Wing,
            },
            |(key, share)| match key {
                Group::Inflow => {
                    // Named by its largest inflow state.
                    let top = coordinates
                        .iter()
                        .zip(participation)
                        .filter(|(c, _)| c.kind() == CoordinateKind::Inflow)
                        .max_by(|a, b| a.1.total_cmp(b.1))
                        .map_or_else(|| "inflow".to_string(), |(c, _)| c.name.clone());
                    ModeLabel {
                        name: top,
                        share,
                        family: ModeFamily::Inflow,
                    }
                }
                Group::Cyclic { kind, harmonic } => {
                    let stem = match kind {
                        CoordinateKind::Flap => "beta",
                        CoordinateKind::Pitch => "theta",
                        _ => "xi",
                    };
                    let whirl = if frequency_per_rev < 1.0 {
                        "reg"
                    } else {
                        "prog"
                    };
                    ModeLabel {
                        name: format!("{stem}_{harmonic}{whirl}"),
                        share,
                        family: kind.into(),
                    }
                }
                Group::Single(i) => ModeLabel {
                    name: coordinates[i].name.clone(),
                    share,
                    family: coordinates[i].kind().into(),
                },
            },
        )
}

/// The whirl suffixes [`participation_groups`] and [`mode_label`] give a cyclic pair's group:
/// regressive below 1/rev, progressive from 1/rev on.
const WHIRL_SUFFIXES: [&str; 2] = ["reg", "prog"];

/// The harmonic name of a cyclic pair's group without its whirl (`beta_1` of `beta_1reg` or
/// `beta_1prog`), for a flap or lag group as [`participation_groups`] names it; `None` for
/// any other group. The inverse of the suffix written here, so a tracked branch whose
/// frequency lies on both sides of 1/rev can be named by its harmonic alone.
#[must_use]
pub fn cyclic_stem(group: &ParticipationGroup) -> Option<&str> {
    if !matches!(group.kind, GroupKind::Flap | GroupKind::Lag) {
        return None;
    }
    WHIRL_SUFFIXES.iter().find_map(|suffix| {
        let stem = group.name.strip_suffix(suffix)?;
        stem.ends_with(|c: char| c.is_ascii_digit()).then_some(stem)
    })
}

/// A cyclic pair's group name for a frequency range `[lowest, highest]` per rev: with `reg`
/// when the whole range is below 1/rev, `prog` when it is all at or above, the plain harmonic
/// (`beta_1`) when it spans 1/rev (the docs' definition of the whirl words).
#[must_use]
pub fn whirl_name(stem: &str, lowest_per_rev: f64, highest_per_rev: f64) -> String {
    if highest_per_rev < 1.0 {
        format!("{stem}{}", WHIRL_SUFFIXES[0])
    } else if lowest_per_rev >= 1.0 {
        format!("{stem}{}", WHIRL_SUFFIXES[1])
    } else {
        stem.to_owned()
    }
}

/// Names for the rows of one point's mode table, one per mode and never two alike: a mode
/// keeps its label where no other mode has it, or where it holds the label's group most
/// strongly; another mode of that label is named by its label and its next group
/// (`wing.q2+xi_0`), or, were that taken too, by its label and frequency
/// (`wing.q2@1.47/rev`). `modes` gives each mode's label, its share of the label's group,
/// its participation groups (largest first) and its frequency per rev.
#[must_use]
pub fn distinct_labels(modes: &[(&str, f64, &[ParticipationGroup], f64)]) -> Vec<String> {
    let mut names: Vec<Option<String>> = vec![None; modes.len()];
    let mut taken: std::collections::BTreeSet<String> = std::collections::BTreeSet::new();
    // Best holder of each label first.
    let mut order: Vec<usize> = (0..modes.len()).collect();
    order.sort_by(|&a, &b| {
        modes[a]
            .0
            .cmp(modes[b].0)
            .then(modes[b].1.total_cmp(&modes[a].1))
            .then(a.cmp(&b))
    });
    let mut runners_up = Vec::new();
    for &k in &order {
        let label = modes[k].0;
        if taken.insert(label.to_owned()) {
            names[k] = Some(label.to_owned());
        } else {
            runners_up.push(k);
        }
    }
    for k in runners_up {
        let (label, _, groups, per_rev) = modes[k];
        let second = groups
            .iter()
            .find(|g| g.name != label)
            .map(|g| format!("{label}+{}", g.name));
        let by_frequency = format!("{label}@{per_rev:.3}/rev");
        let name = second
            .filter(|n| !taken.contains(n))
            .or_else(|| (!taken.contains(&by_frequency)).then_some(by_frequency))
            .unwrap_or_else(|| {
                // At most `taken.len()` names can be taken, so one of these is free.
                (2..=taken.len() + 2)
                    .map(|n| format!("{label}@{per_rev:.3}/rev.{n}"))
                    .find(|n| !taken.contains(n))
                    .unwrap_or_default()
            });
        taken.insert(name.clone());
        names[k] = Some(name);
    }
    names.into_iter().map(Option::unwrap_or_default).collect()
}

/// Smallest participation share kept in [`ModeReport::participation_groups`].
pub const GROUP_SHARE_FLOOR: f64 = 0.005;

/// The participation of a mode summed per coordinate group, largest first (shares of at least
/// [`GROUP_SHARE_FLOOR`]). Groups as in [`mode_label`], except that the inflow states are
/// grouped by azimuthal harmonic `m` (`inflow^0` holds the momentum model's `lambda_0` and the
/// Peters-He `alpha_j^0`; `inflow^1` the `alpha_j^1` and `beta_j^1`, ...): one radial shape
/// function or another dominates a dynamic-wake mode by a small margin that moves with the
/// grid, the harmonic does not. A beam wing's node DOFs are grouped by motion
/// (`wing.vertical`, `wing.chordwise`, `wing.torsion`, `wing.extension`): a beam mode spreads
/// over every node. Names: `beta_1reg`, `xi_1prog` (cyclic pairs, whirl from
/// `frequency_per_rev`), `beta_0`, `wing.q2`, `inflow^1`, ...
#[must_use]
pub fn participation_groups(
    coordinates: &[&Coordinate],
    participation: &[f64],
    frequency_per_rev: f64,
) -> Vec<ParticipationGroup> {
    let whirl = if frequency_per_rev < 1.0 {
        "reg"
    } else {
        "prog"
    };
    let mut groups: Vec<ParticipationGroup> = Vec::new();
    for (c, &share) in coordinates.iter().zip(participation) {
        let (name, kind) = match c.id {
            CoordinateId::Flap(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n)) => {
                (format!("beta_{n}{whirl}"), GroupKind::Flap)
            }
            CoordinateId::Lag(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n)) => {
                (format!("xi_{n}{whirl}"), GroupKind::Lag)
            }
            CoordinateId::Pitch(MbcHarmonic::Cos(n) | MbcHarmonic::Sin(n)) => {
                (format!("theta_{n}{whirl}"), GroupKind::Pitch)
            }
            CoordinateId::Flap(_) => (c.name.clone(), GroupKind::Flap),
            CoordinateId::Lag(_) => (c.name.clone(), GroupKind::Lag),
            CoordinateId::Pitch(_) => (c.name.clone(), GroupKind::Pitch),
            CoordinateId::RotorAzimuth => (c.name.clone(), GroupKind::Drive),
            CoordinateId::InflowMean => ("inflow^0".to_string(), GroupKind::Inflow),
            CoordinateId::Inflow(state) => {
                (format!("inflow^{}", state.harmonic), GroupKind::Inflow)
            }
            // A beam node's DOF: a wing mode spreads over every node, so the nodes' DOFs are
            // grouped by their motion (`wing.vertical`, `wing.chordwise`, `wing.torsion`,
            // `wing.extension`). Modal coordinates (`wing.q1`, `wing.vertical_1`) are modes
            // already and keep their names.
            CoordinateId::Wing {
                motion,
                beam_node: true,
                ..
            } => (format!("wing.{}", motion.name()), GroupKind::BeamMotion),
            CoordinateId::Wing {
                beam_node: false, ..
            } => (c.name.clone(), GroupKind::Wing),
        };
        match groups.iter_mut().find(|g| g.name == name) {
            Some(g) => g.share += share,
            None => groups.push(ParticipationGroup { name, share, kind }),
        }
    }
    groups.retain(|g| g.share >= GROUP_SHARE_FLOOR);
    // Stable sort: equal shares keep the layout's order.
    groups.sort_by(|a, b| b.share.total_cmp(&a.share));
    groups
}

/// One coordinate group's share of a mode's kinetic-energy participation
/// ([`participation_groups`]), with what the group is. Stored in records as the array
/// `[name, share, kind]`; a record written before the kind was stored holds `[name, share]`,
/// and the kind is then read back from the name ([`GroupKind::of_legacy_name`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ParticipationGroup {
    /// `beta_1reg`, `xi_0`, `wing.q2`, `wing.torsion`, `inflow^1`, ...
    pub name: String,
    /// The group's share of the participation (0 to 1).
    pub share: f64,
    /// What the group is, from its coordinates' typed identities.
    pub kind: GroupKind,
}

impl Serialize for ParticipationGroup {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        (&self.name, self.share, self.kind).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for ParticipationGroup {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        /// Reads `[name, share, kind]`, or `[name, share]` from an older record.
        struct GroupVisitor;
        impl<'de> serde::de::Visitor<'de> for GroupVisitor {
            type Value = ParticipationGroup;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a participation group [name, share, kind] or [name, share]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                use serde::de::Error;
                let name: String = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(0, &self))?;
                let share: f64 = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(1, &self))?;
                let kind = match seq.next_element::<GroupKind>()? {
                    Some(kind) => kind,
                    None => GroupKind::of_legacy_name(&name),
                };
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(A::Error::invalid_length(4, &self));
                }
                Ok(ParticipationGroup { name, share, kind })
            }
        }
        deserializer.deserialize_seq(GroupVisitor)
    }
}

/// What a participation group is ([`ParticipationGroup::kind`]), set by
/// [`participation_groups`] from the coordinates' typed identities: the tracker gathers the
/// inflow harmonics and numbers a beam's modes of one motion by it, never by the group's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroupKind {
    /// Blade flap: a multi-blade coordinate or a cyclic pair (`beta_0`, `beta_1reg`, ...).
    Flap,
    /// Blade lag (`xi_0`, `xi_1prog`, ...).
    Lag,
    /// Blade feathering on the control system (`theta_0`, `theta_1reg`, ...).
    Pitch,
    /// The rotor's azimuth on the drive train (`psi_s`).
    Drive,
    /// One wing coordinate that is a mode already (`wing.q2`, `wing.vertical_1`, ...).
    Wing,
    /// A beam wing's node DOFs of one motion (`wing.vertical`, `wing.torsion`, ...): a beam
    /// has several modes of each motion.
    BeamMotion,
    /// The inflow states of one azimuthal harmonic (`inflow^0`, `inflow^1`, ...).
    Inflow,
}

impl GroupKind {
    /// The physical family of a mode this group names.
    #[must_use]
    pub fn family(self) -> ModeFamily {
        match self {
            Self::Flap => ModeFamily::Flap,
            Self::Lag => ModeFamily::Lag,
            Self::Pitch => ModeFamily::Pitch,
            Self::Drive => ModeFamily::Drive,
            Self::Wing | Self::BeamMotion => ModeFamily::Wing,
            Self::Inflow => ModeFamily::Inflow,
        }
    }

    /// The kind of a group or label in a record written before kinds and families were
    /// stored: the only place a name's text is read back, and only for such old records (the
    /// format [`participation_groups`] and [`mode_label`] write: flap names start `beta`, lag
    /// names `xi`, inflow names `inflow`, a beam motion group is `wing.<motion>`, every other
    /// name is a wing coordinate's). New records carry the kind.
    #[must_use]
    pub fn of_legacy_name(name: &str) -> Self {
        if name.starts_with("inflow") {
            Self::Inflow
        } else if name.starts_with("beta") {
            Self::Flap
        } else if name.starts_with("xi") {
            Self::Lag
        } else if WingMotion::ALL
            .iter()
            .any(|m| name.strip_prefix("wing.") == Some(m.name()))
        {
            Self::BeamMotion
        } else {
            Self::Wing
        }
    }
}

/// The physical family of a mode: the family of the coordinate group its label names, set by
/// [`mode_label`] from the coordinates' typed identities and stored with the mode
/// ([`ModeReport::family`]); charts and the workstation group and colour branches by it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeFamily {
    /// Blade flap (`beta_0`, `beta_1reg`, ...).
    Flap,
    /// Blade lag (`xi_0`, `xi_1prog`, ...).
    Lag,
    /// Blade feathering on the control system (`theta_0`, `theta_1prog`, ...).
    Pitch,
    /// The rotor's speed on the drive train (`psi_s`).
    Drive,
    /// A wing coordinate (`wing.q1`, `wing.vertical_1`, ...).
    Wing,
    /// The inflow states (`inflow.lambda_0`, `inflow.alpha_1^0`, ...).
    Inflow,
}

impl From<CoordinateKind> for ModeFamily {
    fn from(kind: CoordinateKind) -> Self {
        match kind {
            CoordinateKind::Flap => Self::Flap,
            CoordinateKind::Lag => Self::Lag,
            CoordinateKind::Pitch => Self::Pitch,
            CoordinateKind::Drive => Self::Drive,
            CoordinateKind::Wing => Self::Wing,
            CoordinateKind::Inflow => Self::Inflow,
        }
    }
}

impl ModeFamily {
    /// The family of a mode in a record written before [`ModeReport::family`] was stored, read
    /// back from its label by [`GroupKind::of_legacy_name`] (for such old records only). New
    /// records carry the family.
    #[must_use]
    pub fn of_legacy_label(label: &str) -> Self {
        GroupKind::of_legacy_name(label).family()
    }
}

/// The coordinates participation is summed over: second-order, then inflow.
#[must_use]
pub fn participation_coordinates(layout: &StateLayout) -> Vec<&Coordinate> {
    layout
        .second_order
        .iter()
        .chain(&layout.first_order)
        .collect()
}

/// Names of the coordinates participation is summed over: second-order, then inflow.
#[must_use]
pub fn coordinate_names(layout: &StateLayout) -> Vec<String> {
    layout
        .second_order
        .iter()
        .chain(&layout.first_order)
        .map(|c| c.name.clone())
        .collect()
}

/// Energy weights of the coordinates: the diagonal of the (symmetric, model-unit) mass matrix
/// of the second-order rows and of the inflow rows' apparent mass, at `psi = 0` of the orbit.
/// State magnitudes alone mix units (rad, m / R, inflow ratio); weighting by the mass makes the
/// participation a share of kinetic energy.
pub fn energy_weights(
    model: &Model,
    sol: &TrimSolution,
    scratch: &mut JacobianScratch,
) -> Result<Vec<f64>, ModelError> {
    let jac = derivatives_on_orbit(model, sol, 0.0, scratch)?;
    Ok(weights_from_mass_matrix(model, &jac.d_rate))
}

/// The residual's derivatives (without the controls) on the trimmed orbit `sol` at azimuth
/// `psi` (rad): what every sample of `A(psi)` and the energy weights are made from.
fn derivatives_on_orbit(
    model: &Model,
    sol: &TrimSolution,
    psi: f64,
    scratch: &mut JacobianScratch,
) -> Result<ResidualDerivatives, ModelError> {
    let (x, xd) = sol.state_at(psi);
    derivatives(
        model,
        &sol.residual_condition(),
        &sol.controls,
        psi,
        &x,
        &xd,
        false,
        scratch,
    )
}

/// The energy weights from the mass matrix `dG/dx'`: its diagonal at the velocity and inflow
/// states, in absolute value.
fn weights_from_mass_matrix(model: &Model, d_rate: &Mat<f64>) -> Vec<f64> {
    let n2 = model.layout.n_second();
    let n1 = model.layout.n_first();
    (0..n2)
        .map(|i| d_rate[(n2 + i, n2 + i)].abs())
        .chain((0..n1).map(|j| d_rate[(2 * n2 + j, 2 * n2 + j)].abs()))
        .collect()
}

/// Sums state participation per coordinate (a position and its rate together), weighted by
/// the coordinate's energy weight, normalized to sum 1.
#[must_use]
pub fn coordinate_participation(
    layout: &StateLayout,
    state_participation: &[f64],
    weights: &[f64],
) -> Vec<f64> {
    let n2 = layout.n_second();
    let n1 = layout.n_first();
    let mut p = vec![0.0; n2 + n1];
    for (i, share) in state_participation.iter().enumerate() {
        // Positions map to their coordinate, rates (n2..2 n2) to theirs, inflow states follow.
        let c = if i < n2 { i } else { i - n2 };
        if c < p.len() {
            p[c] += share * weights.get(c).copied().unwrap_or(1.0);
        }
    }
    let total: f64 = p.iter().sum();
    if total > 0.0 {
        for v in &mut p {
            *v /= total;
        }
    }
    p
}
