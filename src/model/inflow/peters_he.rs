//! The Peters-He generalized dynamic wake (paper eq. 19-24) for any truncation: `M_max + 1`
//! harmonics `m = 0..=M_max` with `S` radial shape functions each.
//!
//! Induced inflow (paper eq. 19), positive down through the disk:
//!
//! ```text
//! lambda_w(rbar, psi) = sum_m sum_j phi_j^m(rbar) [alpha_j^m cos(m psi) + beta_j^m sin(m psi)],
//! j = m + 1, m + 3, ..., m + 2 S - 1.
//! ```
//!
//! State equations (paper eq. 21, 25, with the `1/2` of Peters and He restored):
//!
//! ```text
//! M a' + V L'^-1 a = tau / 2
//! ```
//!
//! - `M = diag(2 H_j^m / pi)` (paper eq. 22);
//! - `L'` the gain matrix of the wake skew `X = tan(chi / 2)` (paper eq. 23, 24) plus the
//!   wake-bending coupling (paper eq. 26, [`super::wake_bending`]);
//! - `V = diag(V_T, V, V, ...)`: the `(0,1)` row has `V_T = sqrt(mu^2 + lambda^2)`, every other
//!   row `V = (mu^2 + lambda (lambda + lambda_0)) / V_T`, where `lambda_0` is the mean *induced*
//!   inflow ([`PetersHe::mean_inflow`]) and `lambda = lambda_0 + mu_z` the *total* flow through
//!   the disk (the paper's `lambda_0 + V_c`);
//! - `tau` the load projections ([`PetersHe::accumulate_load`]).
//!
//! Where the `1/2` comes from: in axial flow the linearized momentum equation integrated along a
//! streamline from far upstream gives the normal velocity at the disk `w = Phi(0-) / V`, and the
//! pressure potential on the upstream face is half the pressure jump, `Phi(0-) = Delta p / 2`.
//! Galerkin projection of `w = Delta p / (2 V)` with `Delta p = sum_n tau_n Pbar_n(nu)` onto the
//! pressure functions gives `V L^-1 a = tau / 2`, with `L_jn = int_0^1 Pbar_j Pbar_n nu d nu`;
//! that integral is the `X = 0` value of Peters and He's `Gamma` (tested). See `docs/inflow.md`.
//!
//! The state vector holds all cosine states (harmonic by harmonic, `j` ascending) and then all
//! sine states, so `L_c` and `L_s` are its two diagonal blocks.

use super::wake_bending::{WakeBending, wake_curvature};
use super::{InflowError, MIN_MASS_FLOW};
use crate::model::dense::{lu_factor, lu_solve, solve_by_value_factors};
use crate::model::scalar::Real;
use std::f64::consts::PI;

/// Largest harmonic and shape-function count accepted (the double factorials stay far inside
/// `f64` range; the paper uses 2 harmonics x 3 shape functions).
const MAX_TRUNCATION: usize = 12;

/// Iteration cap of the mean-inflow consistency solve in [`PetersHe::flow_from_states`].
const MAX_FLOW_ITERATIONS: usize = 60;

/// Cosine (`alpha`) or sine (`beta`) inflow state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateKind {
    /// `alpha_j^m`, multiplies `cos(m psi)`.
    Cosine,
    /// `beta_j^m`, multiplies `sin(m psi)`.
    Sine,
}

/// One inflow state `alpha_j^m` or `beta_j^m`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InflowState {
    /// Harmonic `m` (the paper's `k` or `r`).
    pub harmonic: usize,
    /// Radial index `j = m + 1, m + 3, ...`.
    pub index: usize,
    /// Cosine or sine.
    pub kind: StateKind,
}

impl InflowState {
    /// The state's name, e.g. `inflow.alpha_1^0`, `inflow.beta_2^1`.
    #[must_use]
    pub fn name(&self) -> String {
        let letter = match self.kind {
            StateKind::Cosine => "alpha",
            StateKind::Sine => "beta",
        };
        format!("inflow.{letter}_{}^{}", self.index, self.harmonic)
    }
}

/// One entry of `L` as `gamma (X^low + sign X^high)` (paper eq. 23).
#[derive(Clone, Copy, Debug, PartialEq)]
struct GainEntry {
    gamma: f64,
    low_power: usize,
    high_power: usize,
    sign: f64,
}

/// Flight condition the inflow sees, before the mean inflow is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowConditions<T> {
    /// In-plane advance ratio `mu` (per `Omega R`).
    pub advance_ratio: T,
    /// Axial free stream through the disk `mu_z` (the paper's `V_c`; climb positive).
    pub axial_ratio: T,
    /// Wake-bending switch and `K_R`.
    pub wake_bending: WakeBending,
    /// Shaft pitch rate `q_h / Omega` (pylon tilting plus wing-tip rotation), per rev.
    pub shaft_pitch_rate: T,
    /// Shaft roll rate `p_h / Omega`, per rev.
    pub shaft_roll_rate: T,
    /// Tip-path-plane rate `d beta_1c / d psi`.
    pub flap_1c_rate: T,
    /// Tip-path-plane rate `d beta_1s / d psi`.
    pub flap_1s_rate: T,
}

impl<T: Real> FlowConditions<T> {
    /// A flight condition without wake bending.
    pub fn new(advance_ratio: T, axial_ratio: T) -> Self {
        Self {
            advance_ratio,
            axial_ratio,
            wake_bending: WakeBending::OFF,
            shaft_pitch_rate: T::zero(),
            shaft_roll_rate: T::zero(),
            flap_1c_rate: T::zero(),
            flap_1s_rate: T::zero(),
        }
    }

    /// The same condition with wake bending: coefficient and the rates of paper eq. 27.
    #[must_use]
    pub fn with_wake_bending(
        self,
        wake_bending: WakeBending,
        shaft_pitch_rate: T,
        shaft_roll_rate: T,
        flap_1c_rate: T,
        flap_1s_rate: T,
    ) -> Self {
        Self {
            wake_bending,
            shaft_pitch_rate,
            shaft_roll_rate,
            flap_1c_rate,
            flap_1s_rate,
            ..self
        }
    }

    /// The values with derivatives dropped.
    pub fn re(&self) -> FlowConditions<f64> {
        FlowConditions {
            advance_ratio: self.advance_ratio.re(),
            axial_ratio: self.axial_ratio.re(),
            wake_bending: self.wake_bending,
            shaft_pitch_rate: self.shaft_pitch_rate.re(),
            shaft_roll_rate: self.shaft_roll_rate.re(),
            flap_1c_rate: self.flap_1c_rate.re(),
            flap_1s_rate: self.flap_1s_rate.re(),
        }
    }

    /// The flow parameters for a given mean induced inflow `lambda_0`: mass flows, wake skew
    /// (paper eq. 24) and wake curvature (paper eq. 27, over the transport velocity of
    /// [`WakeBending::transport`]).
    pub fn flow_at(&self, mean_induced_inflow: T) -> FlowParams<T> {
        let mu = self.advance_ratio;
        let total = mean_induced_inflow + self.axial_ratio;
        let v_t = (mu.sq() + total.sq() + MIN_MASS_FLOW * MIN_MASS_FLOW).sqrt();
        let mass_flow = (mu.sq() + total * (total + mean_induced_inflow)) / v_t;
        // Paper eq. 24: tan(chi) = mu / lambda; X = tan(|chi| / 2) = |mu| / (V_T + |lambda|)
        // (the half-angle formula, smooth through hover; with flow up through the disk the
        // skew is measured from the wake's own axis).
        let skew_parameter = mu.abs() / (v_t + total.abs());
        let (curvature_c, curvature_s) = if self.wake_bending.enabled {
            wake_curvature(
                self.shaft_pitch_rate,
                self.shaft_roll_rate,
                self.flap_1c_rate,
                self.flap_1s_rate,
                self.wake_bending
                    .transport
                    .velocity(mean_induced_inflow, self.axial_ratio, v_t),
            )
        } else {
            (T::zero(), T::zero())
        };
        FlowParams {
            advance_ratio: mu,
            axial_ratio: self.axial_ratio,
            mean_induced_inflow,
            mean_mass_flow: v_t,
            mass_flow,
            skew_parameter,
            curvature_c,
            curvature_s,
            bending_coupling: self.wake_bending.coupling(),
        }
    }
}

/// The parameters of the Peters-He equations at one instant.
///
/// Normally built by [`PetersHe::flow_from_states`] (or [`FlowConditions::flow_at`] for a known
/// mean inflow); the fields are public so a study can set them directly, e.g. the linear
/// axial-flow problem `mean_mass_flow = mass_flow`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams<T> {
    /// In-plane advance ratio `mu`.
    pub advance_ratio: T,
    /// Axial free stream `mu_z`.
    pub axial_ratio: T,
    /// Mean induced inflow `lambda_0` (the paper's `lambda_0`, Peters-He `lambda_m`).
    pub mean_induced_inflow: T,
    /// `V_T = sqrt(mu^2 + (lambda_0 + mu_z)^2)`, the mass flow of the `(0,1)` row.
    pub mean_mass_flow: T,
    /// `V = (mu^2 + lambda (lambda + lambda_0)) / V_T`, the mass flow of all other rows.
    pub mass_flow: T,
    /// Wake skew parameter `X = tan(chi / 2)`.
    pub skew_parameter: T,
    /// Longitudinal wake curvature `kappa_c` (paper eq. 27).
    pub curvature_c: T,
    /// Lateral wake curvature `kappa_s` (paper eq. 27).
    pub curvature_s: T,
    /// Entry `C` of the wake-bending coupling `C_pk` (zero when off).
    pub bending_coupling: f64,
}

/// Caller-owned scratch memory for the Peters-He gain matrices (no allocation per call).
#[derive(Clone, Debug)]
pub struct InflowScratch<T> {
    cosine_gain: Vec<T>,
    sine_gain: Vec<T>,
    cosine_pivots: Vec<usize>,
    sine_pivots: Vec<usize>,
    cosine_factors: Vec<f64>,
    sine_factors: Vec<f64>,
    values_re: Vec<f64>,
    work: Vec<T>,
    powers: Vec<T>,
    cosine_gain_re: Vec<f64>,
    cosine_pivots_re: Vec<usize>,
    work_re: Vec<f64>,
    powers_re: Vec<f64>,
    states_re: Vec<f64>,
    /// The last `f64` mean-inflow solve: its inputs (bit patterns) and result, kept only
    /// between [`InflowScratch::share_solves`] and the next such call. The dual evaluations of
    /// one Jacobian share the states' and conditions' values, so all but the first reuse it.
    last_solve: Option<MeanInflowSolve>,
    /// Whether solves are kept for reuse (set by [`InflowScratch::share_solves`]).
    share_solves: bool,
}

impl<T> InflowScratch<T> {
    /// From now on, keep the `f64` mean-inflow solve of [`PetersHe::flow_from_states`] and
    /// reuse it when a later call has bit-identical states and conditions (and forget any kept
    /// before). For the evaluations of one Jacobian, which see one model and one condition and
    /// differ only in their dual directions; the scratch must not be used with another model
    /// until this is called again.
    pub fn share_solves(&mut self) {
        self.last_solve = None;
        self.share_solves = true;
    }
}

/// The azimuthal harmonics `(cos(m psi), sin(m psi))`, `m = 1..=count`, of one azimuth
/// ([`PetersHe::azimuth_harmonics`]): `f64` for a blade's nominal azimuth, or the model's
/// scalar when the azimuth depends on the states (the rotor-speed degree of freedom,
/// [`PetersHe::azimuth_harmonics_of`]).
#[derive(Clone, Copy, Debug)]
pub struct AzimuthHarmonics<C = f64> {
    cos_sin: [(C, C); MAX_TRUNCATION],
    count: usize,
}

/// Inputs (bit patterns of the states' values and of the flow conditions) and result
/// (root, slope) of one [`PetersHe::solve_mean_inflow`].
#[derive(Clone, Debug)]
struct MeanInflowSolve {
    states: Vec<u64>,
    conditions: [u64; 6],
    wake_bending: WakeBending,
    result: (f64, f64),
}

impl MeanInflowSolve {
    fn conditions_bits(c: &FlowConditions<f64>) -> [u64; 6] {
        [
            c.advance_ratio.to_bits(),
            c.axial_ratio.to_bits(),
            c.shaft_pitch_rate.to_bits(),
            c.shaft_roll_rate.to_bits(),
            c.flap_1c_rate.to_bits(),
            c.flap_1s_rate.to_bits(),
        ]
    }

    /// Were these exactly the inputs?
    fn matches(&self, states: &[f64], c: &FlowConditions<f64>) -> bool {
        self.wake_bending == c.wake_bending
            && self.conditions == Self::conditions_bits(c)
            && self.states.len() == states.len()
            && self
                .states
                .iter()
                .zip(states)
                .all(|(a, b)| *a == b.to_bits())
    }
}

/// The Peters-He inflow model for one truncation and one set of blade quadrature radii.
#[derive(Clone, Debug)]
pub struct PetersHe {
    max_harmonic: usize,
    shapes_per_harmonic: usize,
    states: Vec<InflowState>,
    cosine_count: usize,
    radii: Vec<f64>,
    /// `phi_j^m(r_i)` at `[i * shape_count + m * S + k]`, `j = m + 2k + 1`.
    shape_values: Vec<f64>,
    mass: Vec<f64>,
    cosine_entries: Vec<GainEntry>,
    sine_entries: Vec<GainEntry>,
}

/// Double factorial `n!!` with `0!! = (-1)!! = 1`.
fn double_factorial(n: i64) -> f64 {
    let mut product = 1.0;
    let mut k = n;
    while k > 1 {
        product *= k as f64;
        k -= 2;
    }
    product
}

impl PetersHe {
    /// A model with harmonics `0..=max_harmonic` and `shapes_per_harmonic` radial shape
    /// functions each, with the shape functions evaluated once at the blade quadrature radii
    /// `quadrature_radii` (`rbar` in `[0, 1]`) that [`Self::inflow_at`] and
    /// [`Self::accumulate_load`] are later called with.
    pub fn new(
        max_harmonic: usize,
        shapes_per_harmonic: usize,
        quadrature_radii: &[f64],
    ) -> Result<Self, InflowError> {
        if max_harmonic > MAX_TRUNCATION {
            return Err(InflowError::InvalidInput {
                name: "max_harmonic",
                value: max_harmonic.to_string(),
                reason: "must be at most 12",
            });
        }
        if shapes_per_harmonic == 0 || shapes_per_harmonic > MAX_TRUNCATION {
            return Err(InflowError::InvalidInput {
                name: "shapes_per_harmonic",
                value: shapes_per_harmonic.to_string(),
                reason: "must be between 1 and 12",
            });
        }
        if let Some(bad) = quadrature_radii
            .iter()
            .find(|r| !(r.is_finite() && (0.0..=1.0).contains(*r)))
        {
            return Err(InflowError::InvalidInput {
                name: "quadrature_radii",
                value: bad.to_string(),
                reason: "every radius must lie in [0, 1] (fraction of the rotor radius)",
            });
        }
        let s = shapes_per_harmonic;
        let mut states = Vec::with_capacity(s * (2 * max_harmonic + 1));
        // Per harmonic m the `s` shape functions of index m + 1, m + 3, ...
        let mut push = |kind: StateKind, harmonics: std::ops::RangeInclusive<usize>| {
            for m in harmonics {
                for k in 0..s {
                    states.push(InflowState {
                        harmonic: m,
                        index: m + 2 * k + 1,
                        kind,
                    });
                }
            }
        };
        push(StateKind::Cosine, 0..=max_harmonic);
        push(StateKind::Sine, 1..=max_harmonic);
        let cosine_count = s * (max_harmonic + 1);
        let shape_count = (max_harmonic + 1) * s;
        let mut shape_values = Vec::with_capacity(quadrature_radii.len() * shape_count);
        for &r in quadrature_radii {
            for m in 0..=max_harmonic {
                for k in 0..s {
                    shape_values.push(Self::shape_function(m, m + 2 * k + 1, r));
                }
            }
        }
        let mass = states
            .iter()
            .map(|st| 2.0 * Self::h_coefficient(st.harmonic, st.index) / PI)
            .collect();
        let entries = |rows: &[InflowState], sine: bool| -> Vec<GainEntry> {
            let mut out = Vec::with_capacity(rows.len() * rows.len());
            for row in rows {
                for col in rows {
                    out.push(Self::gain_entry(
                        row.harmonic,
                        row.index,
                        col.harmonic,
                        col.index,
                        sine,
                    ));
                }
            }
            out
        };
        let cosine_entries = entries(&states[..cosine_count], false);
        let sine_entries = entries(&states[cosine_count..], true);
        Ok(Self {
            max_harmonic,
            shapes_per_harmonic,
            states,
            cosine_count,
            radii: quadrature_radii.to_vec(),
            shape_values,
            mass,
            cosine_entries,
            sine_entries,
        })
    }

    /// Paper eq. 20: `H_j^m = (j+m-1)!! (j-m-1)!! / ((j+m)!! (j-m)!!)`.
    #[must_use]
    pub fn h_coefficient(harmonic: usize, index: usize) -> f64 {
        let (m, j) = (harmonic as i64, index as i64);
        double_factorial(j + m - 1) * double_factorial(j - m - 1)
            / (double_factorial(j + m) * double_factorial(j - m))
    }

    /// Paper eq. 20: the radial shape function
    /// `phi_j^m(r) = sqrt((2j+1) H_j^m) sum_{q=m,m+2,..}^{j-1} r^q (-1)^((q-m)/2) (j+q)!! /
    /// ((q-m)!! (q+m)!! (j-q-1)!!)`, for `j - m` odd and positive. It equals
    /// `Pbar_j^m(nu) / nu`, `nu = sqrt(1 - r^2)`, with `Pbar` the associated Legendre function
    /// normalized to `int_0^1 Pbar^2 d nu = 1`, so
    /// `int_0^1 phi_j^m phi_n^m sqrt(1 - r^2) r dr = delta_jn`.
    #[must_use]
    pub fn shape_function(harmonic: usize, index: usize, radius: f64) -> f64 {
        let (m, j) = (harmonic as i64, index as i64);
        let mut sum = 0.0;
        let mut q = m;
        while q < j {
            let sign = if ((q - m) / 2) % 2 == 0 { 1.0 } else { -1.0 };
            sum += radius.powi(q as i32) * sign * double_factorial(j + q)
                / (double_factorial(q - m) * double_factorial(q + m) * double_factorial(j - q - 1));
            q += 2;
        }
        ((2 * j + 1) as f64 * Self::h_coefficient(harmonic, index)).sqrt() * sum
    }

    /// Peters and He's `Gamma_jn^rm` (row state `(r, j)`, column pressure `(m, n)`), with the
    /// square root over `H_n^m H_j^r` only:
    ///
    /// ```text
    /// r + m even:          (-1)^((n+j-2r)/2) 2 sqrt((2n+1)(2j+1))
    ///                      / (sqrt(H_n^m H_j^r) (n+j) (n+j+2) ((n-j)^2 - 1))
    /// r + m odd, |j-n|=1:  pi sgn(r-m) / (2 sqrt(H_n^m H_j^r) sqrt((2n+1)(2j+1)))
    /// otherwise:           0
    /// ```
    ///
    /// The paper's printed eq. 23 puts `(n+j)(n+j+2)((n-j)^2-1)` under the square root too;
    /// that gives `sqrt(3/8)` instead of `3/4` for the hover `(0,1)` gain, which must equal
    /// `int_0^1 Pbar_1^0(nu)^2 nu d nu = 3/4`.
    #[must_use]
    pub fn gamma(r: usize, j: usize, m: usize, n: usize) -> f64 {
        let h = (Self::h_coefficient(m, n) * Self::h_coefficient(r, j)).sqrt();
        let (jf, nf) = (j as f64, n as f64);
        if (r + m) % 2 == 0 {
            let exponent = (n as i64 + j as i64 - 2 * r as i64) / 2;
            let sign = if exponent.rem_euclid(2) == 0 {
                1.0
            } else {
                -1.0
            };
            let d = nf - jf;
            sign * 2.0 * ((2.0 * nf + 1.0) * (2.0 * jf + 1.0)).sqrt()
                / (h * (nf + jf) * (nf + jf + 2.0) * (d * d - 1.0))
        } else if j.abs_diff(n) == 1 {
            let sign = if r > m { 1.0 } else { -1.0 };
            PI * sign / (2.0 * h * ((2.0 * nf + 1.0) * (2.0 * jf + 1.0)).sqrt())
        } else {
            0.0
        }
    }

    /// Paper eq. 23 entry structure for row `(r, j)`, column `(m, n)`.
    fn gain_entry(r: usize, j: usize, m: usize, n: usize, sine: bool) -> GainEntry {
        let gamma = Self::gamma(r, j, m, n);
        if r == 0 {
            // [L_jn^0m]^c = X^m Gamma_jn^0m.
            return GainEntry {
                gamma,
                low_power: m,
                high_power: 0,
                sign: 0.0,
            };
        }
        // [L]^c = [X^|m-r| + (-1)^l X^(m+r)] Gamma, [L]^s with minus, l = min(r, m).
        let parity = if r.min(m) % 2 == 0 { 1.0 } else { -1.0 };
        GainEntry {
            gamma,
            low_power: m.abs_diff(r),
            high_power: m + r,
            sign: if sine { -parity } else { parity },
        }
    }

    /// Largest harmonic `M_max`.
    #[must_use]
    pub fn max_harmonic(&self) -> usize {
        self.max_harmonic
    }

    /// Radial shape functions per harmonic `S`.
    #[must_use]
    pub fn shapes_per_harmonic(&self) -> usize {
        self.shapes_per_harmonic
    }

    /// Number of inflow states, `S (2 M_max + 1)`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Always false: a model has at least the `(0,1)` state.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Number of cosine states (the first ones in the state vector).
    #[must_use]
    pub fn cosine_count(&self) -> usize {
        self.cosine_count
    }

    /// The states in state-vector order: cosines by harmonic, then sines.
    #[must_use]
    pub fn states(&self) -> &[InflowState] {
        &self.states
    }

    /// The state names (`inflow.alpha_1^0`, ...), in state-vector order.
    #[must_use]
    pub fn state_names(&self) -> Vec<String> {
        self.states.iter().map(InflowState::name).collect()
    }

    /// Position of a state in the state vector, if the truncation has it.
    #[must_use]
    pub fn state_index(&self, harmonic: usize, index: usize, kind: StateKind) -> Option<usize> {
        self.states
            .iter()
            .position(|s| s.harmonic == harmonic && s.index == index && s.kind == kind)
    }

    /// The quadrature radii the shape functions were evaluated at.
    #[must_use]
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Paper eq. 22: the diagonal of the mass matrix, `2 H_j^m / pi`, in state order.
    #[must_use]
    pub fn mass_diagonal(&self) -> &[f64] {
        &self.mass
    }

    /// Scratch memory sized for this model.
    #[must_use]
    pub fn scratch<T: Real>(&self) -> InflowScratch<T> {
        let nc = self.cosine_count;
        let ns = self.states.len() - nc;
        let powers = 2 * self.max_harmonic + 1;
        InflowScratch {
            cosine_gain: vec![T::zero(); nc * nc],
            sine_gain: vec![T::zero(); ns * ns],
            cosine_pivots: vec![0; nc],
            sine_pivots: vec![0; ns],
            cosine_factors: vec![0.0; nc * nc],
            sine_factors: vec![0.0; ns * ns],
            values_re: vec![0.0; nc.max(ns)],
            work: vec![T::zero(); self.states.len()],
            powers: vec![T::zero(); powers],
            cosine_gain_re: vec![0.0; nc * nc],
            cosine_pivots_re: vec![0; nc],
            work_re: vec![0.0; self.states.len()],
            powers_re: vec![0.0; powers],
            states_re: vec![0.0; self.states.len()],
            last_solve: None,
            share_solves: false,
        }
    }

    fn shape_row(&self, radius_index: usize) -> &[f64] {
        let count = (self.max_harmonic + 1) * self.shapes_per_harmonic;
        &self.shape_values[radius_index * count..(radius_index + 1) * count]
    }

    /// The azimuthal harmonics `cos(m psi)`, `sin(m psi)`, `m = 1..=max_harmonic`, by the
    /// angle-addition recurrence from `psi.sin_cos()`: what [`Self::inflow_at`] and
    /// [`Self::accumulate_load`] use, computed once for every station of a blade.
    #[must_use]
    pub fn azimuth_harmonics(&self, psi: f64) -> AzimuthHarmonics {
        self.azimuth_harmonics_of(psi)
    }

    /// [`Self::azimuth_harmonics`] of an azimuth that depends on the states (a blade's nominal
    /// azimuth plus the rotor's azimuth perturbation), by the same recurrence.
    pub fn azimuth_harmonics_of<T: Real>(&self, psi: T) -> AzimuthHarmonics<T> {
        let mut harmonics = AzimuthHarmonics {
            cos_sin: [(T::zero(), T::zero()); MAX_TRUNCATION],
            count: self.max_harmonic,
        };
        let (sin1, cos1) = psi.sin_cos();
        let (mut sin_m, mut cos_m) = (sin1, cos1);
        for slot in harmonics.cos_sin.iter_mut().take(self.max_harmonic) {
            *slot = (cos_m, sin_m);
            let next_cos = cos_m * cos1 - sin_m * sin1;
            sin_m = sin_m * cos1 + cos_m * sin1;
            cos_m = next_cos;
        }
        harmonics
    }

    /// Paper eq. 19: induced inflow `lambda_w` at quadrature radius `radius_index` and azimuth
    /// `psi` (positive down through the disk). The azimuth is a plain number (a blade's azimuth
    /// does not depend on the states), so the harmonics `cos(m psi)`, `sin(m psi)` are `f64`
    /// and only the states carry derivatives.
    pub fn inflow_at<T: Real>(&self, states: &[T], radius_index: usize, psi: f64) -> T {
        self.inflow_with(states, radius_index, &self.azimuth_harmonics(psi))
    }

    /// [`Self::inflow_at`] with the azimuth's harmonics given ([`Self::azimuth_harmonics`]).
    pub fn inflow_with<T, C: Copy>(
        &self,
        states: &[T],
        radius_index: usize,
        harmonics: &AzimuthHarmonics<C>,
    ) -> T
    where
        T: Real + std::ops::Mul<C, Output = T>,
    {
        debug_assert_eq!(states.len(), self.states.len());
        debug_assert_eq!(harmonics.count, self.max_harmonic);
        let s = self.shapes_per_harmonic;
        let phi = self.shape_row(radius_index);
        let nc = self.cosine_count;
        let mut inflow = T::zero();
        for k in 0..s {
            inflow += states[k] * phi[k];
        }
        for m in 1..=self.max_harmonic {
            let (cos_m, sin_m) = harmonics.cos_sin[m - 1];
            let mut cosine_part = T::zero();
            let mut sine_part = T::zero();
            for k in 0..s {
                cosine_part += states[m * s + k] * phi[m * s + k];
                sine_part += states[nc + (m - 1) * s + k] * phi[m * s + k];
            }
            inflow += cosine_part * cos_m + sine_part * sin_m;
        }
        inflow
    }

    /// Adds one blade element's normal load into the projections `tau` (state order):
    /// `tau_n^0c += w L phi_n^0 / (2 pi)`, `tau_n^mc += w L phi_n^m cos(m psi) / pi`,
    /// `tau_n^ms += w L phi_n^m sin(m psi) / pi`, where `normal_load` is the element's load per
    /// unit span divided by `rho Omega^2 R^3` (positive in the thrust direction), `weight` its
    /// radial quadrature weight (`dr / R`), and the sum over elements and blades gives Peters
    /// and He's `tau = (1/2pi or 1/pi) sum_q int L_q phi cos/sin(m psi_q) dr`.
    pub fn accumulate_load<T: Real>(
        &self,
        tau: &mut [T],
        radius_index: usize,
        psi: f64,
        weight: f64,
        normal_load: T,
    ) {
        let harmonics = self.azimuth_harmonics(psi);
        self.accumulate_load_with(tau, radius_index, &harmonics, weight, normal_load);
    }

    /// [`Self::accumulate_load`] with the azimuth's harmonics given
    /// ([`Self::azimuth_harmonics`]).
    pub fn accumulate_load_with<T, C: Copy>(
        &self,
        tau: &mut [T],
        radius_index: usize,
        harmonics: &AzimuthHarmonics<C>,
        weight: f64,
        normal_load: T,
    ) where
        T: Real + std::ops::Mul<C, Output = T>,
    {
        debug_assert_eq!(tau.len(), self.states.len());
        debug_assert_eq!(harmonics.count, self.max_harmonic);
        let s = self.shapes_per_harmonic;
        let phi = self.shape_row(radius_index);
        let nc = self.cosine_count;
        let mean_load = normal_load * (weight / (2.0 * PI));
        for k in 0..s {
            tau[k] += mean_load * phi[k];
        }
        let harmonic_load = normal_load * (weight / PI);
        for m in 1..=self.max_harmonic {
            let (cos_m, sin_m) = harmonics.cos_sin[m - 1];
            let cosine_load = harmonic_load * cos_m;
            let sine_load = harmonic_load * sin_m;
            for k in 0..s {
                tau[m * s + k] += cosine_load * phi[m * s + k];
                tau[nc + (m - 1) * s + k] += sine_load * phi[m * s + k];
            }
        }
    }

    /// Paper eq. 23: the cosine and sine gain matrices `L_c(X)`, `L_s(X)` (row-major, rows the
    /// inflow states, columns the pressure states), without wake bending.
    pub fn gain_matrices<T: Real>(
        &self,
        skew_parameter: T,
        cosine: &mut [T],
        sine: &mut [T],
    ) -> Result<(), InflowError> {
        let nc = self.cosine_count;
        let ns = self.states.len() - nc;
        check_len("cosine gain matrix", cosine.len(), nc * nc)?;
        check_len("sine gain matrix", sine.len(), ns * ns)?;
        let mut powers = [T::zero(); 2 * MAX_TRUNCATION + 1];
        let powers = &mut powers[..=2 * self.max_harmonic];
        fill_powers(skew_parameter, powers);
        fill_gains(&self.cosine_entries, powers, cosine);
        fill_gains(&self.sine_entries, powers, sine);
        Ok(())
    }

    /// Row of the `(1,2)` cosine state (`alpha_2^1`) and of the `(1,2)` sine state, if present.
    fn bending_rows(&self) -> Option<(usize, usize)> {
        (self.max_harmonic >= 1).then_some((self.shapes_per_harmonic, 0))
    }

    /// Fills the cosine and sine gain matrices `L` at the flow's skew (paper eq. 23), with the
    /// wake-bending entry of the cosine block (paper eq. 27) when wake bending is on.
    fn fill_gain_matrices<T: Real>(&self, flow: &FlowParams<T>, scratch: &mut InflowScratch<T>) {
        let nc = self.cosine_count;
        fill_powers(flow.skew_parameter, &mut scratch.powers);
        fill_gains(
            &self.cosine_entries,
            &scratch.powers,
            &mut scratch.cosine_gain,
        );
        fill_gains(&self.sine_entries, &scratch.powers, &mut scratch.sine_gain);
        if let Some((row, _)) = self.bending_rows() {
            scratch.cosine_gain[row * nc] += flow.curvature_c * flow.bending_coupling;
        }
    }

    /// `out = L'^-1 a` at `flow`: assembles `L'_c` (with the wake-bending entry) and `L_s` and
    /// solves with `f64` factorizations of their values, the derivatives that `T` carries by
    /// the implicit-function identity ([`solve_by_value_factors`]). The sine states see the
    /// cosine `(0,1)` column through the lateral wake-bending entry (block lower-triangular
    /// `L'`).
    fn solve_gains<T: Real>(
        &self,
        flow: &FlowParams<T>,
        scratch: &mut InflowScratch<T>,
        states: &[T],
        out: &mut [T],
    ) -> Result<(), InflowError> {
        let nc = self.cosine_count;
        let ns = self.states.len() - nc;
        self.fill_gain_matrices(flow, scratch);
        let singular = InflowError::SingularGain {
            skew_parameter: flow.skew_parameter.re(),
        };
        out.copy_from_slice(states);
        let (cosine, sine) = out.split_at_mut(nc);
        if !solve_by_value_factors(
            &scratch.cosine_gain,
            nc,
            &mut scratch.cosine_factors,
            &mut scratch.cosine_pivots,
            &mut scratch.values_re,
            cosine,
        ) {
            return Err(singular);
        }
        if let Some((_, row)) = self.bending_rows() {
            sine[row] -= flow.curvature_s * flow.bending_coupling * cosine[0];
        }
        if !solve_by_value_factors(
            &scratch.sine_gain,
            ns,
            &mut scratch.sine_factors,
            &mut scratch.sine_pivots,
            &mut scratch.values_re,
            sine,
        ) {
            return Err(singular);
        }
        Ok(())
    }

    /// The mean induced inflow `lambda_0 = (2 / sqrt 3) (L'^-1 a)_(0,1)` of states `a` at
    /// `flow` (its skew and curvature).
    ///
    /// Why this combination: the `(0,1)` row of the state equation reads
    /// `M_1 a_1' + V_T (L'^-1 a)_1 = tau_1^0 / 2` with `tau_1^0 = sqrt(3) C_T / 2` for every
    /// loading (`phi_1^0 = sqrt 3`), so in steady flow `lambda_0 = C_T / (2 V_T)`: Glauert's
    /// momentum result, for every truncation and skew. Its linearization reproduces the
    /// Peters-He perturbation mass flow, `d(V_T lambda_0) / d lambda_0 = V`. In the limit of
    /// infinitely many shape functions it is the disk-area average of `lambda_w` (the
    /// `(0,1)` component of `L^-1 a` is `(sqrt 3 / 2)` times that average in axial flow). The
    /// first state alone, `sqrt(3) alpha_1^0`, is the elliptically weighted average instead
    /// and gives `9 C_T / (16 V)` in hover.
    pub fn mean_inflow<T: Real>(
        &self,
        states: &[T],
        flow: &FlowParams<T>,
        scratch: &mut InflowScratch<T>,
    ) -> Result<T, InflowError> {
        check_len("states", states.len(), self.states.len())?;
        let mut work = std::mem::take(&mut scratch.work);
        let solved = self.solve_gains(flow, scratch, states, &mut work);
        let mean = work[0] * (2.0 / 3f64.sqrt());
        scratch.work = work;
        solved.map(|()| mean)
    }

    /// `(2 / sqrt 3) (L'^-1 a)_(0,1)` in `f64` at a trial mean inflow (cosine block only).
    fn mean_inflow_re(
        &self,
        states: &[f64],
        conditions: &FlowConditions<f64>,
        trial: f64,
        scratch: &mut InflowScratch<impl Real>,
    ) -> Result<f64, InflowError> {
        let nc = self.cosine_count;
        let flow = conditions.flow_at(trial);
        fill_powers(flow.skew_parameter, &mut scratch.powers_re);
        fill_gains(
            &self.cosine_entries,
            &scratch.powers_re,
            &mut scratch.cosine_gain_re,
        );
        if let Some((row, _)) = self.bending_rows() {
            scratch.cosine_gain_re[row * nc] += flow.curvature_c * flow.bending_coupling;
        }
        if !lu_factor(
            &mut scratch.cosine_gain_re,
            nc,
            &mut scratch.cosine_pivots_re,
        ) {
            return Err(InflowError::SingularGain {
                skew_parameter: flow.skew_parameter,
            });
        }
        let work = &mut scratch.work_re[..nc];
        work.copy_from_slice(&states[..nc]);
        lu_solve(&scratch.cosine_gain_re, nc, &scratch.cosine_pivots_re, work);
        Ok(work[0] * (2.0 / 3f64.sqrt()))
    }

    /// Secant solve of `lambda_0 = g(lambda_0)`, `g` = [`Self::mean_inflow_re`]; returns the
    /// root and `g'` there (central difference).
    fn solve_mean_inflow(
        &self,
        values: &[f64],
        conditions: &FlowConditions<f64>,
        scratch: &mut InflowScratch<impl Real>,
    ) -> Result<(f64, f64), InflowError> {
        let mut g = |trial: f64| self.mean_inflow_re(values, conditions, trial, scratch);
        let tolerance = |x: f64| 1e-13 * x.abs().max(MIN_MASS_FLOW);
        // Start from the hover one-state relation lambda_0 = (2/sqrt3)(4/3) alpha_1^0.
        let mut x_prev = 8.0 / (3.0 * 3f64.sqrt()) * values[0];
        let mut h_prev = x_prev - g(x_prev)?;
        let mut x = x_prev;
        if h_prev.abs() > tolerance(x_prev) {
            x = x_prev - h_prev;
            let mut iterations = 0;
            loop {
                iterations += 1;
                let h = x - g(x)?;
                if h.abs() <= tolerance(x) {
                    break;
                }
                if iterations >= MAX_FLOW_ITERATIONS {
                    return Err(InflowError::NotConverged {
                        what: "Peters-He mean inflow",
                        iterations,
                        residual: h,
                    });
                }
                let slope = (h - h_prev) / (x - x_prev);
                let next = if slope.is_finite() && slope.abs() > 1e-3 {
                    x - h / slope
                } else {
                    x - h
                };
                x_prev = x;
                h_prev = h;
                x = next;
            }
        }
        let step = 1e-6 * x.abs().max(1e-4);
        let slope = (g(x + step)? - g(x - step)?) / (2.0 * step);
        Ok((x, slope))
    }

    /// The flow parameters consistent with the states: solves
    /// `lambda_0 = mean_inflow(a, flow(lambda_0))` (the skew and the curvature depend on
    /// `lambda_0`) by a secant iteration in `f64` with an iteration cap, then carries the
    /// derivative of `T` by one implicit-function step,
    /// `lambda_0 = lambda* + (g(lambda*) - lambda*) / (1 - g'(lambda*))` with `g` evaluated in
    /// `T` (so a [`crate::model::multidual::Dual`] gets the exact implicit derivative; `g'` is a
    /// central difference, relative accuracy about `1e-9`).
    pub fn flow_from_states<T: Real>(
        &self,
        states: &[T],
        conditions: &FlowConditions<T>,
        scratch: &mut InflowScratch<T>,
    ) -> Result<FlowParams<T>, InflowError> {
        check_len("states", states.len(), self.states.len())?;
        let conditions_re = conditions.re();
        let mut values = std::mem::take(&mut scratch.states_re);
        for (dst, src) in values.iter_mut().zip(states) {
            *dst = src.re();
        }
        // The solve is a function of the values alone (bit for bit), so an identical solve
        // of the previous call is reused.
        let cached = scratch
            .last_solve
            .as_ref()
            .filter(|last| scratch.share_solves && last.matches(&values, &conditions_re))
            .map(|last| last.result);
        let solved = if let Some(result) = cached {
            Ok(result)
        } else {
            let solved = self.solve_mean_inflow(&values, &conditions_re, scratch);
            if scratch.share_solves {
                scratch.last_solve = solved.as_ref().ok().map(|&result| MeanInflowSolve {
                    states: values.iter().map(|v| v.to_bits()).collect(),
                    conditions: MeanInflowSolve::conditions_bits(&conditions_re),
                    wake_bending: conditions_re.wake_bending,
                    result,
                });
            }
            solved
        };
        scratch.states_re = values;
        let (x, slope) = solved?;
        // Implicit-function step carried in T.
        let trial = conditions.flow_at(T::cst(x));
        let mean = self.mean_inflow(states, &trial, scratch)?;
        let lambda_0 = T::cst(x) + (mean - T::cst(x)) / (1.0 - slope);
        Ok(conditions.flow_at(lambda_0))
    }

    /// Paper eq. 25: the state rates `a' = M^-1 (tau / 2 - V L'^-1 a)`. The residual form the
    /// coupled model needs is `M (a'_model - a')`, or equivalently `M a' + V L'^-1 a - tau/2`.
    pub fn state_derivative<T: Real>(
        &self,
        states: &[T],
        tau: &[T],
        flow: &FlowParams<T>,
        scratch: &mut InflowScratch<T>,
        out: &mut [T],
    ) -> Result<(), InflowError> {
        let n = self.states.len();
        check_len("states", states.len(), n)?;
        check_len("tau", tau.len(), n)?;
        check_len("out", out.len(), n)?;
        self.solve_gains(flow, scratch, states, out)?;
        for (i, rate) in out.iter_mut().enumerate() {
            let mass_flow = if i == 0 {
                flow.mean_mass_flow
            } else {
                flow.mass_flow
            };
            *rate = (tau[i] * 0.5 - mass_flow * *rate) / self.mass[i];
        }
        Ok(())
    }

    /// Steady states for loads `tau` at `flow`: `a = L' V^-1 tau / 2`.
    pub fn steady_states<T: Real>(
        &self,
        tau: &[T],
        flow: &FlowParams<T>,
        scratch: &mut InflowScratch<T>,
        out: &mut [T],
    ) -> Result<(), InflowError> {
        let n = self.states.len();
        let nc = self.cosine_count;
        let ns = n - nc;
        check_len("tau", tau.len(), n)?;
        check_len("out", out.len(), n)?;
        self.fill_gain_matrices(flow, scratch);
        let bending = self.bending_rows();
        let forcing = &mut scratch.work;
        for (i, f) in forcing.iter_mut().enumerate() {
            let mass_flow = if i == 0 {
                flow.mean_mass_flow
            } else {
                flow.mass_flow
            };
            *f = tau[i] * 0.5 / mass_flow;
        }
        let (forcing_c, forcing_s) = forcing.split_at(nc);
        let (out_c, out_s) = out.split_at_mut(nc);
        for (slot, gains) in out_c.iter_mut().zip(scratch.cosine_gain.chunks_exact(nc)) {
            *slot = dot(gains, forcing_c);
        }
        if ns > 0 {
            for (slot, gains) in out_s.iter_mut().zip(scratch.sine_gain.chunks_exact(ns)) {
                *slot = dot(gains, forcing_s);
            }
        }
        if let Some((_, row)) = bending {
            out[nc + row] += flow.curvature_s * flow.bending_coupling * forcing[0];
        }
        Ok(())
    }
}

fn check_len(name: &'static str, actual: usize, expected: usize) -> Result<(), InflowError> {
    if actual == expected {
        Ok(())
    } else {
        Err(InflowError::LengthMismatch {
            name,
            actual,
            expected,
        })
    }
}

fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |acc, (&x, &y)| acc + x * y)
}

/// `powers[k] = X^k`.
fn fill_powers<T: Real>(x: T, powers: &mut [T]) {
    let mut p = T::one();
    for slot in powers.iter_mut() {
        *slot = p;
        p *= x;
    }
}

fn fill_gains<T: Real>(entries: &[GainEntry], powers: &[T], out: &mut [T]) {
    for (slot, e) in out.iter_mut().zip(entries) {
        *slot = if e.gamma == 0.0 {
            T::zero()
        } else if e.sign == 0.0 {
            powers[e.low_power] * e.gamma
        } else {
            (powers[e.low_power] + powers[e.high_power] * e.sign) * e.gamma
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_names_follow_the_layout() {
        let model = PetersHe::new(2, 3, &[0.5]).expect("valid truncation");
        assert_eq!(model.len(), 15);
        let names = model.state_names();
        assert_eq!(names[0], "inflow.alpha_1^0");
        assert_eq!(names[2], "inflow.alpha_5^0");
        assert_eq!(names[3], "inflow.alpha_2^1");
        assert_eq!(names[6], "inflow.alpha_3^2");
        assert_eq!(names[9], "inflow.beta_2^1");
        assert_eq!(names[14], "inflow.beta_7^2");
    }

    #[test]
    fn invalid_truncations_are_errors() {
        assert!(PetersHe::new(1, 0, &[0.5]).is_err());
        assert!(PetersHe::new(13, 1, &[0.5]).is_err());
        assert!(PetersHe::new(1, 1, &[1.5]).is_err());
    }
}
