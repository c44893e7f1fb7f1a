//! The calibration of wing modes given by target: a `[[wing.modes]]` entry of a modal wing may
//! give `frequency_per_rev` in place of `mass` and `damping_ratio` in place of `damping`; this
//! finds the masses and dampings with which the coupled structure meets every target in vacuum
//! (rotor spinning at Omega, no aerodynamics: [`crate::analysis::vacuum_modes`]) at the pylon
//! tilt `wing.calibration_tilt_deg` (default 90 deg, airplane mode).
//!
//! # The equations
//! The unknowns are the wing's own generalized masses `M_j` (for frequency targets) and
//! dampings `C_j` (for damping-ratio targets). They enter the vacuum equations linearly, as the
//! diagonal entries of the wing's structural matrices, so the static equilibrium (zero rates)
//! does not depend on them and the state matrix is rebuilt exactly for each trial. The target
//! mode of coordinate `wing.<name>` is the oscillatory mode with the largest kinetic-energy
//! share of that coordinate (distinct modes for distinct coordinates, assigned greedily by
//! share). The residuals are the relative frequency error `(f_j - f_j*) / f_j*` (`f` the
//! damped frequency `Im(s) / Omega`, as `tiltsweep modes` prints it) and the damping-ratio
//! error `zeta_j - zeta_j*`; Newton's method on `(ln M_j, C_j / C_ref,j)` with a
//! central-difference Jacobian and step halving drives them below [`TARGET_TOLERANCE`].
//!
//! # What can be reached
//! A frequency falls as the mode's own mass grows, so with everything else fixed the highest
//! frequency is reached with no mass of its own (`M_j = 0`: only what the pylon and the rotor
//! add through the tip shape): a target at or above it is infeasible, reported with the range
//! `(0, f_max)`. A damping ratio grows with the mode's own damping from what the rest of the
//! structure gives at `C_j = 0` (the lag damper, through the coupling): a target below it is
//! infeasible, reported with the range `[zeta_min, 1)`. Both are input errors (exit code 2)
//! naming the key (`wing.modes.NAME.frequency_per_rev`), the target and the range.
//!
//! The computation is sequential and depends only on the aircraft: the same input gives
//! bit-identical masses in any thread, run or shard.

use crate::analysis::linearize::JacobianScratch;
use crate::analysis::vacuum_modes::{
    VacuumMode, VacuumModesError, coupled_modes, static_equilibrium, vacuum_model, wing_si_masses,
};
use crate::model::aircraft::AircraftSpec;
use crate::model::input::{InputError, InputIssue};
use crate::model::system::{FlightCondition, Model};
use crate::model::wing::{ModalWingSpec, WingSpec};
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// Convergence of the calibration: relative frequency error and absolute damping-ratio error.
pub const TARGET_TOLERANCE: f64 = 1e-11;

/// The largest number of Newton iterations.
pub const MAX_ITERATIONS: usize = 60;

/// One mode's resolved values and what the structure gives with them at the calibration tilt.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ResolvedMode {
    /// The mode's name (`q1`).
    pub name: String,
    /// The wing's own generalized mass (kg or kg m^2), given or found.
    pub mass: f64,
    /// The generalized damping (N s/m or N m s/rad), given or found.
    pub damping: f64,
    /// The frequency target (per rev), if the mass was found from it.
    pub frequency_target_per_rev: Option<f64>,
    /// The damping-ratio target, if the damping was found from it.
    pub damping_ratio_target: Option<f64>,
    /// The coupled vacuum mode's damped frequency (per rev) with the resolved values.
    pub frequency_per_rev: f64,
    /// Its damping ratio.
    pub damping_ratio: f64,
    /// The mode's label in the coupled mode table.
    pub label: String,
}

/// The outcome of a calibration.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// The pylon tilt (deg) where the targets are met.
    pub tilt_deg: f64,
    /// The modes given by target, in the file's order.
    pub modes: Vec<ResolvedMode>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Largest remaining residual (relative frequency or damping ratio).
    pub residual: f64,
}

/// A coordinate's mode: damped frequency (per rev), damping ratio and label.
type Achieved = (f64, f64, String);

/// What the solve varies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Unknown {
    /// The mass of wing coordinate `k`, as `ln M`.
    Mass(usize),
    /// The damping of wing coordinate `k`, as `C / C_ref`.
    Damping(usize),
}

/// The trial structure: the vacuum model at the calibration tilt, its static state and the
/// wing coordinates' targets.
struct Problem {
    model: Model,
    cond: FlightCondition,
    x: Vec<f64>,
    /// Targets per wing coordinate: frequency (per rev) and damping ratio.
    targets: Vec<(Option<f64>, Option<f64>)>,
    /// The coordinates' names (`wing.q1`).
    names: Vec<String>,
    unknowns: Vec<Unknown>,
    /// Damping scale per coordinate (`2 sqrt(K M_total)` of the initial guess).
    damping_ref: Vec<f64>,
}

/// The `InputError` of a calibration problem at `key` (file `<aircraft>`: the command line
/// puts the aircraft file's name there).
fn issue(key: &str, value: impl std::fmt::Display, message: impl Into<String>) -> InputError {
    InputError::single(InputIssue::new("<aircraft>", key, value, message))
}

fn modal(spec: &AircraftSpec) -> Option<&ModalWingSpec> {
    match &spec.wing {
        Some(WingSpec::Modal(w)) => Some(w),
        _ => None,
    }
}

impl Problem {
    /// The wing's own mass and damping of coordinate `k` in the trial model.
    fn set(&mut self, k: usize, mass: f64, damping: f64) {
        self.model.wing.set_own_mass_and_damping(k, mass, damping);
    }

    /// Writes the variables `v` into the trial model.
    fn apply(&mut self, v: &[f64]) {
        for (u, value) in self.unknowns.clone().iter().zip(v) {
            match *u {
                Unknown::Mass(k) => {
                    let c = self.model.wing.own_damping(k);
                    self.set(k, value.exp(), c);
                }
                Unknown::Damping(k) => {
                    let m = self.model.wing.own_mass(k);
                    self.set(k, m, value * self.damping_ref[k]);
                }
            }
        }
    }

    /// The coupled modes of the trial model.
    fn modes(&self, scratch: &mut JacobianScratch) -> Result<Vec<VacuumMode>, VacuumModesError> {
        coupled_modes(&self.model, &self.cond, &self.x, 1.0, false, scratch).map(|m| m.0)
    }

    /// For each wing coordinate with a target, the index of its mode in `modes`: the
    /// oscillatory modes with the largest shares of the coordinates, distinct, assigned
    /// greedily from the largest share down.
    fn assign(&self, modes: &[VacuumMode]) -> Vec<Option<usize>> {
        let mut pairs = Vec::new();
        for (k, name) in self.names.iter().enumerate() {
            if self.targets[k] == (None, None) {
                continue;
            }
            for (i, m) in modes.iter().enumerate() {
                if m.frequency_per_rev <= 0.0 || m.damping_ratio.is_none() {
                    continue;
                }
                if let Some((_, share)) = m.leading.iter().find(|(n, _)| n == name) {
                    pairs.push((*share, k, i));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut out = vec![None; self.names.len()];
        let mut taken = vec![false; modes.len()];
        for (_, k, i) in pairs {
            if out[k].is_none() && !taken[i] {
                out[k] = Some(i);
                taken[i] = true;
            }
        }
        out
    }

    /// Per wing coordinate: the frequency (per rev), damping ratio and label of its mode.
    fn achieved(&self, scratch: &mut JacobianScratch) -> Result<Vec<Option<Achieved>>, String> {
        let modes = self.modes(scratch).map_err(|e| e.to_string())?;
        let assigned = self.assign(&modes);
        Ok(assigned
            .iter()
            .map(|a| {
                a.map(|i| {
                    let m = &modes[i];
                    (
                        m.frequency_per_rev,
                        m.damping_ratio.unwrap_or(0.0),
                        m.label.clone(),
                    )
                })
            })
            .collect())
    }

    /// The residuals at the variables `v` (in the order of `unknowns`).
    fn residuals(&mut self, v: &[f64], scratch: &mut JacobianScratch) -> Result<Vec<f64>, String> {
        self.apply(v);
        let achieved = self.achieved(scratch)?;
        self.unknowns
            .iter()
            .map(|u| {
                let k = match *u {
                    Unknown::Mass(k) | Unknown::Damping(k) => k,
                };
                let Some((f, zeta, _)) = &achieved[k] else {
                    return Err(format!(
                        "no oscillatory mode of {} in the coupled structure",
                        self.names[k]
                    ));
                };
                Ok(match *u {
                    Unknown::Mass(_) => {
                        let target = self.targets[k].0.unwrap_or(f64::NAN);
                        (f - target) / target
                    }
                    Unknown::Damping(_) => zeta - self.targets[k].1.unwrap_or(f64::NAN),
                })
            })
            .collect()
    }
}

/// Largest absolute entry.
fn largest(r: &[f64]) -> f64 {
    r.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Newton's method on `problem`'s unknowns from `v0` (central-difference Jacobian, step
/// halving, at most a factor e^2 on a mass per iteration): the variables, the residuals and the
/// iterations taken. Stops at [`TARGET_TOLERANCE`], at [`MAX_ITERATIONS`] or when no step
/// reduces the largest residual.
fn newton(
    problem: &mut Problem,
    v0: Vec<f64>,
    scratch: &mut JacobianScratch,
) -> Result<(Vec<f64>, Vec<f64>, usize), String> {
    let n = v0.len();
    let mut v = v0;
    let mut r = problem.residuals(&v, scratch)?;
    let mut iterations = 0;
    let step = 1e-6;
    while n > 0 && largest(&r) > TARGET_TOLERANCE && iterations < MAX_ITERATIONS {
        iterations += 1;
        let mut jac = DMatrix::<f64>::zeros(n, n);
        let mut failed = None;
        for j in 0..n {
            let mut plus = v.clone();
            let mut minus = v.clone();
            plus[j] += step;
            minus[j] -= step;
            match (
                problem.residuals(&plus, scratch),
                problem.residuals(&minus, scratch),
            ) {
                (Ok(rp), Ok(rm)) => {
                    for i in 0..n {
                        jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * step);
                    }
                }
                (Err(e), _) | (_, Err(e)) => failed = Some(e),
            }
        }
        let Some(delta) = failed
            .is_none()
            .then(|| {
                jac.lu()
                    .solve(&DVector::from_iterator(n, r.iter().map(|x| -x)))
            })
            .flatten()
        else {
            break;
        };
        let scale = delta.iter().fold(1.0f64, |m, d| m.max(d.abs() / 2.0));
        let mut lambda = 1.0 / scale;
        let mut improved = false;
        for _ in 0..30 {
            let trial_v: Vec<f64> = v
                .iter()
                .zip(delta.iter())
                .map(|(a, d)| a + lambda * d)
                .collect();
            if let Ok(r_new) = problem.residuals(&trial_v, scratch)
                && largest(&r_new) < largest(&r)
            {
                v = trial_v;
                r = r_new;
                improved = true;
                break;
            }
            lambda *= 0.5;
        }
        if !improved {
            break;
        }
    }
    problem.apply(&v);
    Ok((v, r, iterations))
}

/// Resolves the modes given by target: returns the aircraft with every `frequency_per_rev`
/// replaced by the `mass` and every `damping_ratio` by the `damping` that meet them (and
/// `wing.calibration_tilt_deg` removed), and what was found; the aircraft unchanged and `None`
/// when nothing is given by target. `spec` must be validated; `base_dir` as for
/// [`Model::new`]. Problems are input errors naming the key, the target and, for an infeasible
/// target, the range that can be reached.
pub fn resolve(
    spec: &AircraftSpec,
    base_dir: &Path,
) -> Result<(AircraftSpec, Option<Calibration>), InputError> {
    let Some(wing) = modal(spec).filter(|w| w.has_targets()) else {
        return Ok((spec.clone(), None));
    };
    if !spec.dofs.wing {
        return Err(issue(
            "dofs.wing",
            false,
            "wing modes given by target (frequency_per_rev, damping_ratio) need the wing's \
             degrees of freedom: set dofs.wing = true or give mass and damping",
        ));
    }
    let tilt_deg = wing.calibration_tilt();
    let omega = spec.rotor.rotor_speed_rad_s;
    let key = |k: usize, what: &str| format!("wing.modes.{}.{what}", wing.modes[k].name);

    // The initial guess: the wing's own mass alone at the target frequency (refined below with
    // what the pylon and the rotor add), no damping of its own.
    let mut trial = spec.clone();
    if let Some(WingSpec::Modal(w)) = trial.wing.as_mut() {
        for mode in &mut w.modes {
            if let Some(f) = mode.frequency_per_rev.take() {
                let w_rad_s = f * omega;
                mode.mass = Some(mode.stiffness / (w_rad_s * w_rad_s));
            }
            if mode.damping_ratio.take().is_some() {
                mode.damping = Some(0.0);
            }
        }
        w.calibration_tilt_deg = None;
    }
    let model = vacuum_model(&trial, base_dir)?;
    let cond = FlightCondition::steady(tilt_deg, 0.0);
    let vacuum_failure = |e: VacuumModesError| {
        issue(
            "wing.calibration_tilt_deg",
            tilt_deg,
            format!("cannot compute the vacuum modes the targets are met in: {e}"),
        )
    };
    let x = static_equilibrium(&model, &cond).map_err(vacuum_failure)?;
    let mut scratch = JacobianScratch::default();
    // Refuses a structure that is not time-invariant (two blades) once.
    let (_, diagonal, _) =
        coupled_modes(&model, &cond, &x, 1.0, true, &mut scratch).map_err(vacuum_failure)?;
    let total = wing_si_masses(&model, &diagonal);
    let n_wing = wing.modes.len();
    let added: Vec<f64> = (0..n_wing)
        .map(|k| total[k] - model.wing.own_mass(k))
        .collect();
    let wing_start = model.layout.wing.0;
    let names: Vec<String> = (0..n_wing)
        .map(|k| model.layout.second_order[wing_start + k].name.clone())
        .collect();
    let targets: Vec<(Option<f64>, Option<f64>)> = wing
        .modes
        .iter()
        .map(|m| (m.frequency_per_rev, m.damping_ratio))
        .collect();
    let mut unknowns = Vec::new();
    let mut v0 = Vec::new();
    let mut damping_ref = vec![1.0; n_wing];
    let mut problem = Problem {
        model,
        cond,
        x,
        targets: targets.clone(),
        names,
        unknowns: Vec::new(),
        damping_ref: Vec::new(),
    };
    for (k, mode) in wing.modes.iter().enumerate() {
        let stiffness = mode.stiffness;
        let own = match targets[k].0 {
            Some(f) => {
                let w_rad_s = f * omega;
                let alone = stiffness / (w_rad_s * w_rad_s);
                // What the coupled structure reaches with no mass of its own.
                let guess = alone - added[k];
                if guess <= 0.0 {
                    // The uncoupled estimate says infeasible; the exact test is below.
                    1e-3 * alone
                } else {
                    guess
                }
            }
            None => problem.model.wing.own_mass(k),
        };
        let c_ref = 2.0 * (stiffness * (own + added[k]).max(f64::MIN_POSITIVE)).sqrt();
        damping_ref[k] = c_ref;
        let c = match targets[k].1 {
            Some(zeta) => zeta * c_ref,
            None => problem.model.wing.own_damping(k),
        };
        problem.set(k, own, c);
        if targets[k].0.is_some() {
            unknowns.push(Unknown::Mass(k));
            v0.push(own.ln());
        }
        if targets[k].1.is_some() {
            unknowns.push(Unknown::Damping(k));
            v0.push(c / c_ref);
        }
    }
    problem.unknowns = unknowns;
    problem.damping_ref = damping_ref;

    // The highest frequency of coordinate k's mode: no mass of its own, the other targets met
    // (Newton on the other unknowns).
    let frequency_limit =
        |problem: &Problem, v: &[f64], k: usize, scratch: &mut JacobianScratch| -> Option<f64> {
            let mut reduced = Problem {
                model: problem.model.clone(),
                cond: problem.cond,
                x: problem.x.clone(),
                targets: problem.targets.clone(),
                names: problem.names.clone(),
                unknowns: Vec::new(),
                damping_ref: problem.damping_ref.clone(),
            };
            let mut full = Problem {
                unknowns: problem.unknowns.clone(),
                ..reduced
            };
            full.apply(v);
            let c = full.model.wing.own_damping(k);
            full.set(k, 0.0, c);
            let keep: Vec<usize> = (0..full.unknowns.len())
                .filter(|&i| full.unknowns[i] != Unknown::Mass(k))
                .collect();
            reduced = Problem {
                unknowns: keep.iter().map(|&i| full.unknowns[i]).collect(),
                ..full
            };
            let v_reduced: Vec<f64> = keep.iter().map(|&i| v[i]).collect();
            // Other targets not met here still give a bound at their last values.
            let _ = newton(&mut reduced, v_reduced, scratch);
            reduced
                .achieved(scratch)
                .ok()
                .and_then(|a| a[k].as_ref().map(|(f, _, _)| *f))
        };
    let infeasible_frequency = |k: usize, target: f64, limit: f64| {
        let unit = if problem_is_rotation(spec, k) {
            "kg m^2"
        } else {
            "kg"
        };
        issue(
            &key(k, "frequency_per_rev"),
            target,
            format!(
                "cannot be met in vacuum at tilt {tilt_deg} deg: with no mass of its own (and \
                 the other targets met) the mode reaches {limit:.6} /rev (the pylon and the rotor add {:.1} {unit} through \
                 its tip shape), so the reachable range is (0, {limit:.6}) /rev; lower the \
                 target or raise the stiffness",
                added[k]
            ),
        )
    };
    for k in 0..n_wing {
        if let Some(target) = targets[k].0
            && added[k] > 0.0
            && let Some(limit) = frequency_limit(&problem, &v0, k, &mut scratch)
            && target >= limit
        {
            return Err(infeasible_frequency(k, target, limit));
        }
    }

    // Newton's method with a central-difference Jacobian and step halving.
    let (v, r, iterations) = newton(&mut problem, v0, &mut scratch)
        .map_err(|e| issue("wing.modes", "", format!("calibration: {e}")))?;
    // Infeasible targets: a frequency above the limit (the mass ran to zero), a damping ratio
    // below what the rest of the structure gives (the damping went negative).
    let converged = largest(&r) <= TARGET_TOLERANCE;
    for (i, u) in problem.unknowns.clone().iter().enumerate() {
        match *u {
            Unknown::Mass(k) if !converged => {
                let target = targets[k].0.unwrap_or(f64::NAN);
                if let Some(limit) = frequency_limit(&problem, &v, k, &mut scratch)
                    && target >= limit
                {
                    return Err(infeasible_frequency(k, target, limit));
                }
            }
            Unknown::Damping(k) if v[i] < 0.0 => {
                let target = targets[k].1.unwrap_or(f64::NAN);
                let m = problem.model.wing.own_mass(k);
                problem.set(k, m, 0.0);
                let floor = problem
                    .achieved(&mut scratch)
                    .ok()
                    .and_then(|a| a[k].as_ref().map(|(_, z, _)| *z))
                    .unwrap_or(f64::NAN);
                return Err(issue(
                    &key(k, "damping_ratio"),
                    target,
                    format!(
                        "cannot be met in vacuum at tilt {tilt_deg} deg: with no damping of its \
                         own the mode already has a damping ratio of {floor:.6} (from the rest \
                         of the structure), so the reachable range is [{floor:.6}, 1)"
                    ),
                ));
            }
            _ => {}
        }
    }
    if !converged {
        let worst = problem
            .unknowns
            .iter()
            .zip(&r)
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or_else(String::new, |(u, _)| match *u {
                Unknown::Mass(k) => key(k, "frequency_per_rev"),
                Unknown::Damping(k) => key(k, "damping_ratio"),
            });
        return Err(issue(
            &worst,
            "",
            format!(
                "the calibration did not meet the targets at tilt {tilt_deg} deg: largest \
                 residual {:.2e} after {iterations} Newton iterations (targets of coupled \
                 modes may contradict each other)",
                largest(&r)
            ),
        ));
    }

    // The resolved aircraft and the report.
    let achieved = problem
        .achieved(&mut scratch)
        .map_err(|e| issue("wing.modes", "", format!("calibration: {e}")))?;
    let mut resolved = spec.clone();
    let mut report = Vec::new();
    if let Some(WingSpec::Modal(w)) = resolved.wing.as_mut() {
        w.calibration_tilt_deg = None;
        for (k, mode) in w.modes.iter_mut().enumerate() {
            if targets[k] == (None, None) {
                continue;
            }
            let mass = problem.model.wing.own_mass(k);
            let damping = problem.model.wing.own_damping(k);
            mode.mass = Some(mass);
            mode.frequency_per_rev = None;
            mode.damping = Some(damping);
            mode.damping_ratio = None;
            let (f, zeta, label) =
                achieved[k]
                    .clone()
                    .unwrap_or((f64::NAN, f64::NAN, String::new()));
            report.push(ResolvedMode {
                name: mode.name.clone(),
                mass,
                damping,
                frequency_target_per_rev: targets[k].0,
                damping_ratio_target: targets[k].1,
                frequency_per_rev: f,
                damping_ratio: zeta,
                label,
            });
        }
    }
    Ok((
        resolved,
        Some(Calibration {
            tilt_deg,
            modes: report,
            iterations,
            residual: largest(&r),
        }),
    ))
}

/// Whether wing mode `k` of the modal wing is a rotation (torsion: kg m^2).
fn problem_is_rotation(spec: &AircraftSpec, k: usize) -> bool {
    modal(spec).and_then(|w| w.modes.get(k)).is_some_and(|m| {
        m.shape == Some(crate::model::wing::WingShapeKind::Torsion)
            || m.shape == Some(crate::model::wing::WingShapeKind::RigidPitch)
            || m.tip_shape
                .is_some_and(|t| t[4].abs() > t[0].abs().max(t[1].abs()).max(t[2].abs()))
    })
}

/// The model of an aircraft whose wing modes may be given by target: [`resolve`], then
/// [`Model::new`] on the resolved aircraft.
pub fn build_model(
    spec: &AircraftSpec,
    base_dir: &Path,
) -> Result<(Model, Option<Calibration>), InputError> {
    let (resolved, calibration) = resolve(spec, base_dir)?;
    Ok((Model::new(&resolved, base_dir)?, calibration))
}

impl Calibration {
    /// The resolved values as text lines (for `check` and `modes`).
    #[must_use]
    pub fn describe(&self) -> String {
        use std::fmt::Write as _;
        let mut s = format!(
            "Calibration: modes given by target, met in vacuum at tilt {} deg ({} Newton iterations, residual {:.1e})\n",
            self.tilt_deg, self.iterations, self.residual
        );
        for m in &self.modes {
            let mut parts = Vec::new();
            match m.frequency_target_per_rev {
                Some(f) => parts.push(format!(
                    "frequency_per_rev = {f} -> mass = {:.6} (met: {:.10} /rev)",
                    m.mass, m.frequency_per_rev
                )),
                None => parts.push(format!("mass = {} (given)", m.mass)),
            }
            match m.damping_ratio_target {
                Some(z) => parts.push(format!(
                    "damping_ratio = {z} -> damping = {:.6} (met: {:.10})",
                    m.damping, m.damping_ratio
                )),
                None => parts.push(format!(
                    "damping = {} (given; damping ratio {:.6})",
                    m.damping, m.damping_ratio
                )),
            }
            let _ = writeln!(
                s,
                "  wing.modes.{} [{}]: {}",
                m.name,
                m.label,
                parts.join(", ")
            );
        }
        s
    }
}
