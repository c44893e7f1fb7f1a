//! The model's [`PointEvaluator`]: a grid point's aircraft from the sweep specification, then
//! trim, linearization and Floquet analysis ([`crate::analysis::modes::analyze_point`]).

use super::engine::{PointEvaluator, PointFailure, PointSolution, WarmStart};
use crate::analysis::modes::{PointSettings, PointWorkspace, analyze_point};
use crate::analysis::trim::TrimSolution;
use crate::model::aircraft::AircraftSpec;
use crate::model::input::InputError;
use crate::model::system::{Controls, FlightCondition, Model};
use crate::sweep::input::grid::GridPoint;
use crate::sweep::input::spec::{SweepSpec, ThrustQuantity};
use crate::sweep::running::record::{ModeReport, TrimRecord};
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A distinct aircraft of a sweep: the case and the indices of the parameter axes.
type ModelKey = (usize, Vec<usize>);

/// Evaluates grid points of a sweep with the tiltrotor model.
///
/// Models are built once per distinct aircraft (case and parameter-axis values), not per
/// point, and shared by the workers.
pub struct ModelEvaluator<'a> {
    spec: &'a SweepSpec,
    base_dir: PathBuf,
    models: Mutex<HashMap<ModelKey, Arc<Model>>>,
}

/// Per-worker buffers: one point workspace per model size.
#[derive(Default)]
pub struct EvaluatorScratch {
    workspaces: HashMap<usize, PointWorkspace>,
}

impl<'a> ModelEvaluator<'a> {
    /// An evaluator for `spec`; relative files of the aircraft (airfoil tables) resolve
    /// against the aircraft file's directory, as in the aircraft file itself, or against
    /// `base_dir` (the sweep file's) for an inline aircraft.
    #[must_use]
    pub fn new(spec: &'a SweepSpec, base_dir: &Path) -> Self {
        let base_dir = spec
            .aircraft_file
            .as_ref()
            .and_then(|f| f.parent())
            .map_or_else(|| base_dir.to_path_buf(), Path::to_path_buf);
        Self {
            spec,
            base_dir,
            models: Mutex::new(HashMap::new()),
        }
    }

    /// Parses an aircraft value as the model needs it.
    pub fn deserialize(value: &toml::Value) -> Result<AircraftSpec, InputError> {
        AircraftSpec::from_value(value, "<inline>")
    }

    /// Parses an aircraft value and, when wing modes are given by target, resolves them
    /// ([`crate::analysis::calibration::resolve`]; relative files against `base_dir`), so that
    /// an infeasible target is refused before a run.
    pub fn deserialize_resolved(
        value: &toml::Value,
        base_dir: &Path,
    ) -> Result<AircraftSpec, InputError> {
        let spec = Self::deserialize(value)?;
        let (resolved, _) =
            crate::analysis::calibration::resolve(&spec, base_dir).map_err(|mut e| {
                // Attributed to the case's aircraft by the sweep, as parse issues are.
                for issue in &mut e.issues {
                    if issue.file == "<aircraft>" {
                        issue.file = "<inline>".into();
                    }
                }
                e
            })?;
        Ok(resolved)
    }

    /// The directory relative files of the aircraft resolve against.
    #[must_use]
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// The model of a point (built on first use for its case and parameter values).
    fn model_for(&self, point: &GridPoint) -> Result<Arc<Model>, PointFailure> {
        let key = (point.case, point.index.get(2..).unwrap_or(&[]).to_vec());
        if let Some(m) = self.models.lock().ok().and_then(|m| m.get(&key).cloned()) {
            return Ok(m);
        }
        let inputs = self
            .spec
            .point_inputs(point, Self::deserialize)
            .map_err(|e| PointFailure::new("input", e.to_string()))?;
        // Wing modes given by target are resolved here, once per distinct aircraft.
        let model = Arc::new(
            crate::analysis::calibration::build_model(&inputs.aircraft, &self.base_dir)
                .map_err(|e| PointFailure::new("input", e.to_string()))?
                .0,
        );
        if let Ok(mut m) = self.models.lock() {
            m.insert(key, Arc::clone(&model));
        }
        Ok(model)
    }
}

/// Encodes a trim solution as an opaque warm start: controls, count, dimension, states (the
/// conversion edge of the trim orbit, a faer matrix, to the store's flat vector; column `k`, the
/// state at `psi_k`, follows column `k - 1`).
fn encode_warm(sol: &TrimSolution) -> WarmStart {
    let n_pts = sol.states.ncols();
    let n = sol.states.nrows();
    let mut v = vec![
        sol.controls.collective,
        sol.controls.cyclic_cos,
        sol.controls.cyclic_sin,
        n_pts as f64,
        n as f64,
    ];
    for k in 0..n_pts {
        v.extend_from_slice(sol.states.col_as_slice(k));
    }
    // The engine torque of a drive train's trim (the vector of a model without one keeps its
    // layout).
    if sol.controls.drive_torque_n_m != 0.0 {
        v.push(sol.controls.drive_torque_n_m);
    }
    WarmStart(v)
}

/// Decodes a warm start for a model with `n` states and `n_pts` collocation points (None when
/// it does not fit).
fn decode_warm(
    warm: &WarmStart,
    n_pts: usize,
    n: usize,
    cond: &FlightCondition,
    period: f64,
) -> Option<TrimSolution> {
    let v = &warm.0;
    let len = 5 + n_pts * n;
    if !(v.len() == len || v.len() == len + 1) || v[3] as usize != n_pts || v[4] as usize != n {
        return None;
    }
    let states = faer::Mat::from_fn(n, n_pts, |i, k| v[5 + k * n + i]);
    Some(TrimSolution {
        condition: *cond,
        uniform_inflow: f64::NAN,
        controls: Controls {
            collective: v[0],
            cyclic_cos: v[1],
            cyclic_sin: v[2],
            drive_torque_n_m: v.get(len).copied().unwrap_or(0.0),
        },
        period,
        states,
        outputs: Vec::new(),
        iterations: 0,
        jacobian_evaluations: 0,
        residual_norm: f64::NAN,
        target_thrust_coefficient: f64::NAN,
    })
}

impl PointEvaluator for ModelEvaluator<'_> {
    type Scratch = EvaluatorScratch;

    fn new_scratch(&self) -> Self::Scratch {
        EvaluatorScratch::default()
    }

    fn evaluate(
        &self,
        point: &GridPoint,
        warm_start: Option<&WarmStart>,
        scratch: &mut Self::Scratch,
    ) -> Result<PointSolution, PointFailure> {
        let model = self.model_for(point)?;
        let radius = model.rotor.radius_m;
        let omega = model.rotor.omega_rad_s;
        let cond = FlightCondition::steady(point.tilt_deg, point.speed.speed_ratio(omega, radius));
        // A speed in m/s or knots with this point's tip speed (a parameter axis may vary it).
        if let Some(m) = crate::model::input::ranges::outside(
            cond.speed_ratio,
            crate::model::input::ranges::SPEED_RATIO,
            "",
        ) {
            return Err(PointFailure::new(
                "input",
                format!(
                    "{} = {} is V/(Omega R) = {:.4} at Omega R = {:.1} m/s: V/(Omega R) {m}",
                    point.speed.unit.axis_name(),
                    point.speed.value,
                    cond.speed_ratio,
                    omega * radius
                ),
            ));
        }
        let mut settings = PointSettings::for_model(&model);
        if let Some(steps) = self.spec.run.integrator_steps {
            settings.steps = Some(steps);
        }
        if let Some(samples) = self.spec.run.azimuth_samples {
            settings.azimuth_samples = samples;
            settings.max_azimuth_samples = None;
        }
        let warm = warm_start.and_then(|w| {
            decode_warm(
                w,
                settings.trim.points,
                model.n_states(),
                &cond,
                model.period(),
            )
        });
        // The trim target: a thrust coefficient from the schedule, or a physical thrust
        // demand (level flight with a torque limit, a thrust table) resolved by trimming.
        let (target_ct, searched) = match &self.spec.trim.thrust {
            None => {
                let target = self.spec.trim.target_at(point.tilt_deg);
                let ct = match target.quantity {
                    ThrustQuantity::ThrustCoefficient => target.value,
                    ThrustQuantity::ThrustOverSolidity => target.value * model.spec.solidity(),
                };
                (ct, None)
            }
            Some(schedule) => {
                let speed_m_s = cond.speed_ratio * omega * radius;
                let axis_value = match schedule {
                    crate::sweep::input::thrust_schedule::ThrustSchedule::Table {
                        axis, ..
                    } => point.coords().get(axis).copied().unwrap_or(f64::NAN),
                    _ => 0.0,
                };
                let demand = schedule.demand(speed_m_s, axis_value);
                crate::sweep::input::thrust_schedule::resolve_thrust_coefficient(
                    &model,
                    &cond,
                    demand,
                    &settings.trim,
                    warm.as_ref(),
                )
                .map_err(|e| PointFailure::new("trim", e))?
            }
        };
        let warm = searched.or(warm);
        let ws = scratch
            .workspaces
            .entry(model.n_states())
            .or_insert_with(|| PointWorkspace::new(&model));
        let result = analyze_point(&model, &cond, target_ct, &settings, warm.as_ref(), ws)
            .map_err(|e| {
                let stage = match e {
                    crate::analysis::modes::PointError::Trim(_) => "trim",
                    crate::analysis::modes::PointError::Model(_) => "linearization",
                    crate::analysis::modes::PointError::Stability(_)
                    | crate::analysis::modes::PointError::NeutralMultiplier { .. } => "floquet",
                };
                PointFailure::new(stage, e.to_string())
            })?;
        let trim = TrimRecord {
            extras: BTreeMap::from([
                ("advance_ratio".to_string(), cond.advance_ratio()),
                ("axial_ratio".to_string(), cond.axial_ratio()),
                (
                    "jacobian_evaluations".to_string(),
                    result.trim.jacobian_evaluations as f64,
                ),
            ]),
            ..TrimRecord::of_solution(&model, &result.trim)
        };
        let modes: Vec<ModeReport> = result.modes;
        // Cold and warm trims are also timed apart, so the summary shows what continuation saves.
        let trim_kind = if warm.is_some() {
            "trim_warm"
        } else {
            "trim_cold"
        };
        let timings_s = BTreeMap::from([
            ("trim".to_string(), result.timings.trim_s),
            (trim_kind.to_string(), result.timings.trim_s),
            ("linearization".to_string(), result.timings.linearize_s),
            ("floquet".to_string(), result.timings.floquet_s),
        ]);
        Ok(PointSolution {
            trim,
            modes,
            warm: encode_warm(&result.trim),
            timings_s,
            floquet: Some(result.floquet),
        })
    }
}
