//! Periodic linear systems `x' = A(t) x` and their monodromy matrix Phi(T).
//!
//! Paper eq. 36: the linearized tiltrotor is `Y' = A(psi) Y` with A periodic; Floquet theory
//! needs the transition matrix over one period, Phi(T), obtained by integrating all n columns
//! of `Phi' = A(t) Phi`, `Phi(0) = I` at once, so every step is a few n x n x n matrix
//! products (faer `matmul`).
//!
//! Integrators ([`Integrator`]):
//! - classical Runge-Kutta (order 4; the paper's method): 4 products per step;
//! - Magnus, order 4 (two Gauss points) and order 6 (three Gauss points, the commutator form of
//!   Blanes, Casas and Ros, BIT 40, 2000): `Phi_{k+1} = exp(Omega_k) Phi_k`. The exponential of
//!   an element of the Lie algebra keeps the group structure (det exactly exp of the
//!   Gauss-quadrature integral of trace A; symplectic for Hamiltonian A), and A is sampled only
//!   at interior Gauss points, so a piecewise-constant A with a jump on a step boundary is
//!   integrated exactly.
//!
//! The step count is the caller's ([`StepControl::Fixed`]) or chosen by step doubling with a
//! Richardson error estimate ([`StepControl::Tolerance`]) under a cap on steps.

use faer::reborrow::ReborrowMut;
use faer::{Accum, Mat, MatMut, MatRef, Par, linalg::matmul::matmul};

use super::elementwise::{self, Lanes, Square};
use super::error::StabilityError;
use super::expm::{ExpmInfo, ExpmWorkspace, expm_square};

/// A linear system `x' = A(t) x` whose state matrix has period T.
///
/// The time unit is the system's own (seconds, or azimuth psi = Omega t in radians); the
/// Floquet analysis is told which ([`super::floquet::TimeUnit`]).
pub trait PeriodicSystem: Sync {
    /// Number of states n.
    fn dim(&self) -> usize;
    /// The period T (in the system's time unit).
    fn period(&self) -> f64;
    /// Writes A(t) into the caller-owned n x n matrix `a`, overwriting every entry, without
    /// allocating.
    fn state_matrix(&self, t: f64, a: MatMut<'_, f64>);
    /// Writes the left limit A(t-) into `a`. Only systems with jumps (see
    /// [`PeriodicSystem::is_continuous`]) need to override it; the default is
    /// [`PeriodicSystem::state_matrix`].
    fn state_matrix_left(&self, t: f64, a: MatMut<'_, f64>) {
        self.state_matrix(t, a);
    }
    /// Is A(t) continuous? If not, integrators that sample A at step ends use the left limit
    /// at the end of each step and the right limit at its start.
    fn is_continuous(&self) -> bool {
        true
    }
    /// Writes A(t_j) for every `times[j]` into `out[j n^2 .. (j + 1) n^2]` (column-major), the
    /// batch the Magnus integrators ask for (all Gauss points of a run of steps at once). The
    /// default calls [`PeriodicSystem::state_matrix`] per time; a system that is a linear map
    /// of stored data overrides it with one matrix product.
    fn state_matrices(&self, times: &[f64], out: &mut [f64]) {
        let n = self.dim();
        let n2 = n * n;
        for (&t, a) in times.iter().zip(out.chunks_exact_mut(n2.max(1))) {
            self.state_matrix(t, MatMut::from_column_major_slice_mut(a, n, n));
        }
    }
    /// Floating-point operations of one [`PeriodicSystem::state_matrices`] call for `count`
    /// times, where the system knows them (a linear map of stored data); 0 otherwise.
    fn state_matrices_flops(&self, count: usize) -> f64 {
        let _ = count;
        0.0
    }
    /// Writes the period average A_0 = (1/T) int_0^T A dt into `out` (the state matrix of the
    /// constant-coefficient approximation). The default is the mean of
    /// [`AVERAGE_POINTS`] equally spaced values (exact for trigonometric polynomials of lower
    /// degree).
    fn period_average(&self, out: MatMut<'_, f64>) {
        average_of(self, out, false);
    }
    /// Writes the period average of |A| (entry by entry) into `out`: what the balancing of the
    /// Magnus exponentials is computed from. Default as [`PeriodicSystem::period_average`].
    fn period_average_magnitude(&self, out: MatMut<'_, f64>) {
        average_of(self, out, true);
    }
}

/// Number of equally spaced values the default period averages take.
pub const AVERAGE_POINTS: usize = 128;

/// Mean of A (or |A|) over [`AVERAGE_POINTS`] equally spaced times.
fn average_of<S: PeriodicSystem + ?Sized>(system: &S, mut out: MatMut<'_, f64>, magnitude: bool) {
    let n = system.dim();
    let period = system.period();
    let mut a = Mat::<f64>::zeros(n, n);
    out.fill(0.0);
    let weight = 1.0 / AVERAGE_POINTS as f64;
    for k in 0..AVERAGE_POINTS {
        system.state_matrix(period * k as f64 * weight, a.as_mut());
        faer::zip!(out.rb_mut(), a.as_ref()).for_each(|faer::unzip!(o, a)| {
            *o += weight * if magnitude { a.abs() } else { *a };
        });
    }
}

/// A constant state matrix viewed as a periodic system of a chosen period (useful for tests
/// and for the constant-coefficient approximation): Phi(T) = exp(A T).
#[derive(Debug, Clone)]
pub struct ConstantSystem {
    matrix: Mat<f64>,
    period: f64,
}

impl ConstantSystem {
    /// `x' = A x` with the given nominal period.
    ///
    /// # Errors
    /// If `a` is not square or the period is not positive and finite.
    pub fn new(a: MatRef<'_, f64>, period: f64) -> Result<Self, StabilityError> {
        check_square("constant state matrix", a)?;
        check_period(period)?;
        Ok(Self {
            matrix: a.to_owned(),
            period,
        })
    }

    /// The constant state matrix.
    #[must_use]
    pub fn matrix(&self) -> MatRef<'_, f64> {
        self.matrix.as_ref()
    }
}

impl PeriodicSystem for ConstantSystem {
    fn dim(&self) -> usize {
        self.matrix.nrows()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn state_matrix(&self, _t: f64, mut a: MatMut<'_, f64>) {
        a.copy_from(self.matrix.as_ref());
    }
}

/// A periodic system known at N equally spaced samples A(t_k), t_k = k T / N, k = 0..N-1 (what
/// the linearization produces at N azimuths), evaluated anywhere by trigonometric
/// interpolation:
///
/// A(t) = A_0 + sum_{h=1}^{H} (C_h cos(h w t) + S_h sin(h w t)) [+ D cos(N/2 w t), N even],
/// w = 2 pi / T, H = floor((N - 1) / 2),
///
/// with A_0 = (1/N) sum_k A_k, C_h = (2/N) sum_k A_k cos(h w t_k), S_h = (2/N) sum_k A_k
/// sin(h w t_k), D = (1/N) sum_k (-1)^k A_k. The interpolant passes through every sample and
/// is exact for A with harmonics below N/2.
///
/// The interpolant is linear in the samples: A(t) = sum_k w_k(t) A_k with the interpolation
/// weights w_k(t) = (1/N) [1 + 2 sum_{h=1}^{H} cos(h w (t - t_k)) (+ cos(N/2 w (t - t_k)), N
/// even)]. The samples are stored as the columns of one n^2 x N matrix, so the values at any
/// set of times (all Gauss points of a run of Magnus steps) are ONE matrix product with the
/// N x (times) weight matrix ([`PeriodicSystem::state_matrices`]); nothing per harmonic is
/// stored or formed.
#[derive(Debug, Clone)]
pub struct SampledPeriodicSystem {
    dim: usize,
    period: f64,
    /// Column k is A_k, column-major (n^2 x N).
    stacked: Mat<f64>,
    mean: Mat<f64>,
    mean_magnitude: Mat<f64>,
    /// The roots of unity of the interpolation weights, built once with the samples.
    roots: RootTable,
    /// The vector instruction set of the weights' passes.
    lanes: Lanes,
}

impl SampledPeriodicSystem {
    /// Builds the interpolant from `samples[k] = A(k T / N)`.
    ///
    /// # Errors
    /// If there are no samples, they are not all square of one size, a sample is not finite,
    /// or the period is not positive and finite.
    pub fn from_samples(period: f64, samples: &[Mat<f64>]) -> Result<Self, StabilityError> {
        check_period(period)?;
        let Some(first) = samples.first() else {
            return Err(StabilityError::DimensionMismatch {
                what: "number of samples",
                expected: 1,
                found: 0,
            });
        };
        let n = first.nrows();
        for s in samples {
            check_square("sampled state matrix", s.as_ref())?;
            if s.nrows() != n {
                return Err(StabilityError::DimensionMismatch {
                    what: "sampled state matrix",
                    expected: n,
                    found: s.nrows(),
                });
            }
            if !s.as_ref().is_all_finite() {
                return Err(StabilityError::NonFinite("sampled state matrix"));
            }
        }
        let count = samples.len();
        let inv = 1.0 / count as f64;
        let mut stacked = Mat::<f64>::zeros(n * n, count);
        let mut mean = Mat::<f64>::zeros(n, n);
        let mut mean_magnitude = Mat::<f64>::zeros(n, n);
        for (k, s) in samples.iter().enumerate() {
            let col = stacked.col_as_slice_mut(k);
            for j in 0..n {
                for i in 0..n {
                    let v = s[(i, j)];
                    col[j * n + i] = v;
                    mean[(i, j)] += inv * v;
                    mean_magnitude[(i, j)] += inv * v.abs();
                }
            }
        }
        Ok(Self {
            dim: n,
            period,
            stacked,
            mean,
            mean_magnitude,
            roots: RootTable::new(count),
            lanes: Lanes::detect(),
        })
    }

    /// Samples a system at N equally spaced times over its period and interpolates them.
    ///
    /// # Errors
    /// As [`SampledPeriodicSystem::from_samples`]; also if `sample_count` is zero.
    pub fn sample<S: PeriodicSystem + ?Sized>(
        system: &S,
        sample_count: usize,
    ) -> Result<Self, StabilityError> {
        let n = system.dim();
        let period = system.period();
        let samples: Vec<Mat<f64>> = (0..sample_count)
            .map(|k| {
                let mut a = Mat::zeros(n, n);
                system.state_matrix(period * k as f64 / sample_count as f64, a.as_mut());
                a
            })
            .collect();
        Self::from_samples(period, &samples)
    }

    /// Number of samples N.
    #[must_use]
    pub fn sample_count(&self) -> usize {
        self.stacked.ncols()
    }

    /// The period average A_0 = (1/T) int_0^T A dt (exact for the interpolant): the state matrix
    /// of the constant-coefficient approximation.
    #[must_use]
    pub fn average(&self) -> MatRef<'_, f64> {
        self.mean.as_ref()
    }

    /// Writes the interpolation weights w_k(t), k = 0..N, into `w`:
    /// w_k = (2/N) [1/2 + sum_{h=1}^{H} Re(z^h r^(-h k)) (+ Re(z^(N/2) r^(-N k/2)) / 2, N even)]
    /// with z = exp(i w t) and r = exp(2 pi i / N): one sin_cos per time, the powers of z by
    /// multiplication, r^(-h k) from [`RootTable`] (row h, contiguous in k, so that the sum over
    /// k is one vectorized pass per harmonic).
    fn weights(&self, t: f64, w: &mut [f64]) {
        let (roots, lanes) = (&self.roots, self.lanes);
        let count = self.stacked.ncols();
        let inv = 1.0 / count as f64;
        let harmonics = (count - 1) / 2;
        let (s1, c1) = (std::f64::consts::TAU * t / self.period).sin_cos();
        w.fill(0.5);
        let (mut c, mut s) = (1.0, 0.0);
        for h in 1..=count / 2 {
            (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            let half = if h > harmonics { 0.5 } else { 1.0 };
            let (rc, rs) = roots.row(h);
            lanes.run(
                #[inline(always)]
                || {
                    let len = w.len();
                    let (rc, rs) = (&rc[..len], &rs[..len]);
                    for k in 0..len {
                        // Re(z^h conj(r^(h k))).
                        w[k] += half * (c * rc[k] + s * rs[k]);
                    }
                },
            );
        }
        for wk in w.iter_mut() {
            *wk *= 2.0 * inv;
        }
    }
}

/// cos and sin of 2 pi (h k mod N) / N for h = 0..=N/2 and k = 0..N, row h contiguous: the
/// factors r^(-h k) of [`SampledPeriodicSystem`]'s interpolation weights, each the value of
/// one of the N roots of unity.
#[derive(Debug, Clone)]
struct RootTable {
    count: usize,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl RootTable {
    fn new(count: usize) -> Self {
        let roots: Vec<(f64, f64)> = (0..count)
            .map(|j| {
                let (s, c) = (std::f64::consts::TAU * j as f64 / count as f64).sin_cos();
                (c, s)
            })
            .collect();
        let rows = count / 2 + 1;
        let mut cos = Vec::with_capacity(rows * count);
        let mut sin = Vec::with_capacity(rows * count);
        for h in 0..rows {
            for k in 0..count {
                let (c, s) = roots[(h * k) % count];
                cos.push(c);
                sin.push(s);
            }
        }
        Self { count, cos, sin }
    }

    /// cos and sin of 2 pi h k / N for k = 0..N.
    fn row(&self, h: usize) -> (&[f64], &[f64]) {
        let range = h * self.count..(h + 1) * self.count;
        (&self.cos[range.clone()], &self.sin[range])
    }
}

impl PeriodicSystem for SampledPeriodicSystem {
    fn dim(&self) -> usize {
        self.dim
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn state_matrix(&self, t: f64, a: MatMut<'_, f64>) {
        let n = self.dim;
        let mut w = vec![0.0; self.stacked.ncols()];
        self.weights(t, &mut w);
        let mut a = a;
        a.fill(0.0);
        for (k, &wk) in w.iter().enumerate() {
            let sample = MatRef::from_column_major_slice(self.stacked.col_as_slice(k), n, n);
            faer::zip!(a.rb_mut(), sample).for_each(|faer::unzip!(a, s)| *a += wk * *s);
        }
    }
    fn state_matrices(&self, times: &[f64], out: &mut [f64]) {
        let n2 = self.dim * self.dim;
        let count = self.stacked.ncols();
        let mut weights = Mat::<f64>::zeros(count, times.len());
        for (j, &t) in times.iter().enumerate() {
            self.weights(t, weights.col_as_slice_mut(j));
        }
        let out =
            MatMut::from_column_major_slice_mut(&mut out[..n2 * times.len()], n2, times.len());
        matmul(
            out,
            Accum::Replace,
            self.stacked.as_ref(),
            weights.as_ref(),
            1.0,
            Par::Seq,
        );
    }
    /// The interpolation product: 2 n^2 N flops per time.
    fn state_matrices_flops(&self, count: usize) -> f64 {
        2.0 * (self.dim * self.dim) as f64 * self.stacked.ncols() as f64 * count as f64
    }
    fn period_average(&self, mut out: MatMut<'_, f64>) {
        out.copy_from(self.mean.as_ref());
    }
    fn period_average_magnitude(&self, mut out: MatMut<'_, f64>) {
        out.copy_from(self.mean_magnitude.as_ref());
    }
}

fn check_square(what: &'static str, a: MatRef<'_, f64>) -> Result<(), StabilityError> {
    if a.nrows() == a.ncols() {
        Ok(())
    } else {
        Err(StabilityError::DimensionMismatch {
            what,
            expected: a.nrows(),
            found: a.ncols(),
        })
    }
}

fn check_period(period: f64) -> Result<(), StabilityError> {
    if period.is_finite() && period > 0.0 {
        Ok(())
    } else {
        Err(StabilityError::InvalidParameter {
            name: "period",
            value: period,
            reason: "must be positive and finite",
        })
    }
}

/// The scheme that integrates `Phi' = A(t) Phi` over one period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Classical fourth-order Runge-Kutta (the paper's method), 4 matrix products per step.
    Rk4,
    /// Fourth-order Magnus with two Gauss-Legendre points:
    /// Omega = h/2 (A1 + A2) + (sqrt 3 / 12) h^2 [A2, A1].
    Magnus4,
    /// Sixth-order Magnus with three Gauss-Legendre points (Blanes-Casas-Ros).
    Magnus6,
}

impl Integrator {
    /// Order of accuracy p: the global error of Phi(T) falls like h^p.
    #[must_use]
    pub fn order(self) -> u32 {
        match self {
            Self::Rk4 | Self::Magnus4 => 4,
            Self::Magnus6 => 6,
        }
    }
}

/// How many steps to take over the period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// Exactly this many equal steps.
    Fixed(usize),
    /// Step doubling from `initial_steps` until the Richardson estimate
    /// ||Phi_2N - Phi_N||_F / ((2^p - 1) ||Phi_2N||_F) is at most `relative_tolerance`; the
    /// finer result is kept. Fails with [`StabilityError::AccuracyNotMet`] rather than exceed
    /// `max_steps`.
    Tolerance {
        /// Target relative error of Phi(T) in the Frobenius norm.
        relative_tolerance: f64,
        /// Steps of the first (coarse) integration.
        initial_steps: usize,
        /// Cap on the steps of any integration.
        max_steps: usize,
    },
    /// Step doubling from `initial_steps` until the least-damped characteristic exponents of two
    /// successive integrations (N and 2N steps) agree: for every multiplier Lambda of Phi_2N
    /// with damping -ln|Lambda| / T at most `least_damped_below` (and always the least-damped
    /// one), the nearest multiplier Lambda' of Phi_N has |ln(Lambda' / Lambda)| / T <=
    /// `exponent_tolerance` (both in 1 / the system's time unit). The finer result is kept;
    /// its error is then about the tolerance / (2^p - 1). Fails with
    /// [`StabilityError::AccuracyNotMet`] rather than exceed `max_steps`.
    Exponents {
        /// Largest accepted change of a least-damped exponent between N and 2N steps.
        exponent_tolerance: f64,
        /// Exponents with damping at most this are compared.
        least_damped_below: f64,
        /// Steps of the first (coarse) integration.
        initial_steps: usize,
        /// Cap on the steps of any integration.
        max_steps: usize,
    },
}

/// Default tolerance on the least-damped exponents between N and 2N steps [1/s].
pub const DEFAULT_EXPONENT_TOLERANCE_PER_S: f64 = 1e-6;
/// Default damping [1/s] up to which exponents count as least damped for the step control.
pub const DEFAULT_LEAST_DAMPED_BELOW_PER_S: f64 = 20.0;
/// Default first step count of the step doubling.
pub const DEFAULT_INITIAL_STEPS: usize = 24;
/// Default cap on the steps of the step doubling.
pub const DEFAULT_MAX_STEPS: usize = 3072;

impl StepControl {
    /// The default accuracy-driven control: step doubling from [`DEFAULT_INITIAL_STEPS`] until
    /// the exponents with damping below [`DEFAULT_LEAST_DAMPED_BELOW_PER_S`] change by at most
    /// [`DEFAULT_EXPONENT_TOLERANCE_PER_S`], for a system whose time runs at `time_rate` units
    /// per second (Omega for azimuth time, 1 for seconds).
    #[must_use]
    pub fn default_accuracy(time_rate: f64) -> Self {
        Self::Exponents {
            exponent_tolerance: DEFAULT_EXPONENT_TOLERANCE_PER_S / time_rate,
            least_damped_below: DEFAULT_LEAST_DAMPED_BELOW_PER_S / time_rate,
            initial_steps: DEFAULT_INITIAL_STEPS,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

/// Options of [`monodromy`].
#[derive(Debug, Clone, Copy)]
pub struct MonodromyOptions {
    /// The integration scheme.
    pub integrator: Integrator,
    /// Step count or accuracy target.
    pub steps: StepControl,
    /// Keep Phi(t_k) at every step point t_k = k T / N (needed for the harmonic content of the
    /// periodic eigenvectors).
    pub record_trajectory: bool,
    /// Parallelism of each matrix product (`Par::Seq` when workers already run in parallel).
    pub parallelism: Par,
}

impl Default for MonodromyOptions {
    fn default() -> Self {
        Self {
            integrator: Integrator::Magnus6,
            steps: StepControl::Fixed(64),
            record_trajectory: true,
            parallelism: Par::Seq,
        }
    }
}

/// What a monodromy computation did.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MonodromyReport {
    /// Steps of the accepted integration.
    pub steps: usize,
    /// Step doubling only: the Richardson estimate of the relative error of Phi
    /// ([`StepControl::Tolerance`]), or the largest change of a least-damped exponent between
    /// the last two integrations, in 1 / the system's time unit ([`StepControl::Exponents`]).
    pub error_estimate: Option<f64>,
    /// n x n x n matrix products over all integrations (exponentials included).
    pub matrix_products: u64,
    /// Floating-point operations over all integrations, counting 2 n^3 per product and, per
    /// exponential, 2/3 n^3 (LU) + 2 n^3 (solves); element-wise work not counted, nor the
    /// evaluation of A (in [`MonodromyReport::state_matrix_flops`]).
    pub flops: f64,
    /// Floating-point operations of the evaluations of A(t) over all integrations, where the
    /// system counts them ([`PeriodicSystem::state_matrices_flops`]: for a
    /// [`SampledPeriodicSystem`], the interpolation product, 2 n^2 N per Gauss point).
    pub state_matrix_flops: f64,
    /// Evaluations of A(t).
    pub state_matrix_evaluations: u64,
    /// Integrations run (1 for fixed steps; for step doubling, each attempt).
    pub integrations: u32,
    /// Largest Padé degree used by any exponential (Magnus only).
    pub max_pade_degree: usize,
    /// Largest number of squarings in any exponential (Magnus only).
    pub max_squarings: u32,
}

/// Every buffer a worker needs for [`monodromy`], reused across calls.
pub struct MonodromyWorkspace {
    dim: usize,
    lanes: Lanes,
    phi: Square,
    coarse: Square,
    next: Square,
    a1: Square,
    a2: Square,
    a3: Square,
    stage: Square,
    sum: Square,
    omega: Square,
    comm: Square,
    comm2: Square,
    exponential: Square,
    expm: ExpmWorkspace,
    trajectory: Vec<Square>,
    recorded: usize,
    period: f64,
    /// Gauss-point values A(t_g) of a run of steps, column-major n x n blocks.
    gauss_values: Vec<f64>,
    gauss_times: Vec<f64>,
    /// Balancing D = diag(d) (powers of two); ratio(i, j) = d_j / d_i, so that the balanced
    /// matrix is D^-1 A D = ratio .* A.
    balance: Vec<f64>,
    ratio: Square,
    /// unratio(i, j) = d_i / d_j = 1 / ratio(i, j) exactly (powers of two), so that unbalancing
    /// multiplies; `unratio_exact` is false if some quotient left the normal range, and then
    /// unbalancing divides by `ratio`.
    unratio: Square,
    unratio_exact: bool,
    magnitude: Mat<f64>,
    eigen: Option<EigenvalueBuffers>,
}

/// Buffers of the eigenvalue-only decomposition of the exponent step control.
struct EigenvalueBuffers {
    re: faer::diag::Diag<f64>,
    im: faer::diag::Diag<f64>,
    stack: faer::dyn_stack::MemBuffer,
    coarse: Vec<faer::c64>,
    fine: Vec<faer::c64>,
}

impl std::fmt::Debug for MonodromyWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MonodromyWorkspace")
            .field("dim", &self.dim)
            .field("recorded", &self.recorded)
            .field("period", &self.period)
            .finish_non_exhaustive()
    }
}

impl MonodromyWorkspace {
    /// Buffers for systems of `dim` states. The trajectory buffers grow on first use with a
    /// given step count and are reused afterwards.
    #[must_use]
    pub fn new(dim: usize) -> Self {
        let z = || Square::zeros(dim);
        Self {
            dim,
            lanes: Lanes::detect(),
            phi: z(),
            coarse: z(),
            next: z(),
            a1: z(),
            a2: z(),
            a3: z(),
            stage: z(),
            sum: z(),
            omega: z(),
            comm: z(),
            comm2: z(),
            exponential: z(),
            expm: ExpmWorkspace::new(dim),
            trajectory: Vec::new(),
            recorded: 0,
            period: 0.0,
            gauss_values: Vec::new(),
            gauss_times: Vec::new(),
            balance: vec![1.0; dim],
            ratio: Square::filled(dim, 1.0),
            unratio: Square::filled(dim, 1.0),
            unratio_exact: true,
            magnitude: Mat::zeros(dim, dim),
            eigen: None,
        }
    }

    /// Number of states served.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Phi(T) of the last successful [`monodromy`] call.
    #[must_use]
    pub fn monodromy(&self) -> MatRef<'_, f64> {
        self.phi.mat()
    }

    /// The period of the last integrated system.
    #[must_use]
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Phi(t_k) at t_k = k T / N, k = 0..=N, of the last call if it recorded (empty otherwise).
    #[must_use]
    pub fn trajectory(&self) -> &[Square] {
        &self.trajectory[..self.recorded]
    }

    /// The diagonal similarity D (powers of two) of the last Magnus integration: the
    /// exponentials were taken of D^-1 Omega D (all ones for RK4).
    #[must_use]
    pub fn balance(&self) -> &[f64] {
        &self.balance
    }
}

/// The diagonal similarity D = diag(d), d_i powers of two, that balances the nonnegative
/// matrix `m` (Parlett and Reinsch's iteration, as LAPACK's dgebal without permutations): the
/// off-diagonal 1-norms of row i and column i of D^-1 m D are made comparable, which lowers
/// the norm of D^-1 m D. Capped at 100 sweeps. Writes d into `d`.
pub fn balancing_scale(m: MatRef<'_, f64>, d: &mut [f64]) {
    const RADIX: f64 = 2.0;
    let n = m.nrows();
    d.fill(1.0);
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs() * d[i] / d[j];
                    r += m[(i, j)].abs() * d[j] / d[i];
                }
            }
            if c == 0.0 || r == 0.0 || !(c.is_finite() && r.is_finite()) {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            // c f^2 compared with r: multiplying column i by f and row i by 1/f.
            while c < g && f < 1e150 {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c >= g && f > 1e-150 {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// Computes the monodromy matrix Phi(T) of `system` into `ws` (read it with
/// [`MonodromyWorkspace::monodromy`]).
///
/// The Magnus integrators work in balanced coordinates: D from [`balancing_scale`] of the
/// period average of |A| ([`PeriodicSystem::period_average_magnitude`]), fixed over the
/// period, so every exponential is of D^-1 Omega D, whose norm (and so the number of
/// squarings) is smaller; Phi = D Phi_balanced D^-1 is exact, D being powers of two.
///
/// # Errors
/// Dimension mismatch between system and workspace, invalid step counts, a non-finite
/// Phi (the system or step is unusable), an exponential failure, or
/// [`StabilityError::AccuracyNotMet`] when step doubling reaches its cap.
pub fn monodromy<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &MonodromyOptions,
    ws: &mut MonodromyWorkspace,
) -> Result<MonodromyReport, StabilityError> {
    monodromy_with(system, options, ws, None)
}

/// A full eigen-decomposition of the finer monodromy of each comparison of the exponent step
/// control ([`StepControl::Exponents`]), kept by its owner: when the control accepts, the last
/// decomposition is that of the returned Phi(T), so the Floquet analysis need not decompose
/// Phi(T) again ([`crate::stability::floquet::analyze`]).
pub trait FineDecomposition {
    /// Decomposes `phi` and writes its eigenvalues into `values`, one per entry of the real
    /// Schur form in its order, `re + i im` from its diagonal (conjugate pairs adjacent).
    ///
    /// # Errors
    /// The decomposition failed.
    fn decompose_fine(
        &mut self,
        phi: MatRef<'_, f64>,
        values: &mut Vec<faer::c64>,
    ) -> Result<(), StabilityError>;
}

/// [`monodromy`], the finer Phi(T) of every comparison of the exponent step control
/// decomposed by `fine` (when given) instead of an eigenvalue-only decomposition. The coarse
/// one of the first comparison stays eigenvalue-only; the fixed step count and the Richardson
/// control decompose nothing.
///
/// # Errors
/// As [`monodromy`], and a failed decomposition of `fine`.
pub fn monodromy_with<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &MonodromyOptions,
    ws: &mut MonodromyWorkspace,
    fine: Option<&mut dyn FineDecomposition>,
) -> Result<MonodromyReport, StabilityError> {
    if system.dim() != ws.dim {
        return Err(StabilityError::DimensionMismatch {
            what: "monodromy workspace",
            expected: system.dim(),
            found: ws.dim,
        });
    }
    check_period(system.period())?;
    ws.period = system.period();
    ws.recorded = 0;
    prepare_balance(system, options.integrator, ws);
    let mut report = MonodromyReport::default();
    let (criterion, initial_steps, max_steps) = match options.steps {
        StepControl::Fixed(steps) => {
            check_steps(steps)?;
            integrate(system, options, steps, ws, &mut report)?;
            report.steps = steps;
            return Ok(report);
        }
        StepControl::Tolerance {
            relative_tolerance,
            initial_steps,
            max_steps,
        } => (
            Doubling::Richardson {
                relative_tolerance,
                richardson: f64::from(2_u32.pow(options.integrator.order()) - 1),
            },
            initial_steps,
            max_steps,
        ),
        StepControl::Exponents {
            exponent_tolerance,
            least_damped_below,
            initial_steps,
            max_steps,
        } => (
            Doubling::Exponents {
                exponent_tolerance,
                least_damped_below,
            },
            initial_steps,
            max_steps,
        ),
    };
    step_doubling(
        system,
        options,
        criterion,
        initial_steps,
        max_steps,
        ws,
        &mut report,
        fine,
    )?;
    Ok(report)
}

/// What step doubling compares between the integrations with N and 2N steps.
#[derive(Clone, Copy)]
enum Doubling {
    /// The Richardson estimate of the relative error of Phi ([`StepControl::Tolerance`]).
    Richardson {
        relative_tolerance: f64,
        /// 2^p - 1.
        richardson: f64,
    },
    /// The change of the least-damped exponents ([`StepControl::Exponents`]).
    Exponents {
        exponent_tolerance: f64,
        least_damped_below: f64,
    },
}

impl Doubling {
    fn tolerance(self) -> f64 {
        match self {
            Self::Richardson {
                relative_tolerance, ..
            } => relative_tolerance,
            Self::Exponents {
                exponent_tolerance, ..
            } => exponent_tolerance,
        }
    }

    /// Keeps what the next comparison needs of the integration just done (`ws.phi`, N steps):
    /// Phi itself (moved to `ws.coarse`) or its eigenvalues (the coarse list).
    fn keep_coarse(self, ws: &mut MonodromyWorkspace) -> Result<(), StabilityError> {
        match self {
            Self::Richardson { .. } => {
                std::mem::swap(&mut ws.phi, &mut ws.coarse);
                Ok(())
            }
            Self::Exponents { .. } => eigenvalues_into(ws, false),
        }
    }

    /// Compares the integration just done (`ws.phi`, 2N steps) with the kept coarse one; the
    /// exponent criterion decomposes it with `fine` when given.
    fn change<'f>(
        self,
        ws: &mut MonodromyWorkspace,
        fine: Option<&mut (dyn FineDecomposition + 'f)>,
    ) -> Result<f64, StabilityError> {
        match self {
            Self::Richardson { richardson, .. } => {
                let mut diff = 0.0;
                let mut norm = 0.0;
                for (f, c) in ws.phi.values().iter().zip(ws.coarse.values()) {
                    diff += (f - c) * (f - c);
                    norm += f * f;
                }
                Ok(diff.sqrt() / (richardson * norm.sqrt()))
            }
            Self::Exponents {
                least_damped_below, ..
            } => {
                match (fine, ws.eigen.as_mut()) {
                    (Some(fine), Some(buffers)) => {
                        fine.decompose_fine(ws.phi.mat(), &mut buffers.fine)?;
                    }
                    _ => eigenvalues_into(ws, true)?,
                }
                Ok(exponent_change(ws, least_damped_below))
            }
        }
    }

    /// The finer integration becomes the coarse one of the next comparison.
    fn fine_to_coarse(self, ws: &mut MonodromyWorkspace) {
        match self {
            Self::Richardson { .. } => std::mem::swap(&mut ws.phi, &mut ws.coarse),
            Self::Exponents { .. } => {
                if let Some(e) = ws.eigen.as_mut() {
                    std::mem::swap(&mut e.coarse, &mut e.fine);
                }
            }
        }
    }
}

/// Step doubling from `initial_steps`: integrates with N and 2N steps until `criterion`'s
/// change between the two is at most its tolerance, keeping the finer result in `ws.phi`;
/// [`StabilityError::AccuracyNotMet`] rather than exceed `max_steps`.
fn step_doubling<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &MonodromyOptions,
    criterion: Doubling,
    initial_steps: usize,
    max_steps: usize,
    ws: &mut MonodromyWorkspace,
    report: &mut MonodromyReport,
    mut fine: Option<&mut dyn FineDecomposition>,
) -> Result<(), StabilityError> {
    let tolerance = criterion.tolerance();
    check_doubling(tolerance, initial_steps, max_steps)?;
    if let Doubling::Exponents {
        least_damped_below, ..
    } = criterion
    {
        if least_damped_below.is_nan() {
            return Err(StabilityError::InvalidParameter {
                name: "least_damped_below",
                value: least_damped_below,
                reason: "must be a number",
            });
        }
    }
    let mut steps = initial_steps;
    integrate(system, options, steps, ws, report)?;
    criterion.keep_coarse(ws)?;
    // Each pass doubles the steps, so the loop ends after log2(max / initial) passes.
    loop {
        steps *= 2;
        integrate(system, options, steps, ws, report)?;
        let change = criterion.change(ws, fine.as_deref_mut())?;
        report.error_estimate = Some(change);
        report.steps = steps;
        if change <= tolerance {
            return Ok(());
        }
        if 2 * steps > max_steps {
            return Err(StabilityError::AccuracyNotMet {
                target: tolerance,
                achieved: change,
                steps,
                max_steps,
            });
        }
        criterion.fine_to_coarse(ws);
    }
}

fn check_doubling(
    tolerance: f64,
    initial_steps: usize,
    max_steps: usize,
) -> Result<(), StabilityError> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(StabilityError::InvalidParameter {
            name: "tolerance",
            value: tolerance,
            reason: "must be positive and finite",
        });
    }
    check_steps(initial_steps)?;
    if max_steps < 2 * initial_steps {
        return Err(StabilityError::InvalidParameter {
            name: "max_steps",
            value: max_steps as f64,
            reason: "must be at least twice initial_steps",
        });
    }
    Ok(())
}

/// Eigenvalues of `ws.phi` into the coarse (`fine == false`) or fine list.
fn eigenvalues_into(ws: &mut MonodromyWorkspace, fine: bool) -> Result<(), StabilityError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{ComputeEigenvectors, evd_real, evd_scratch};
    let n = ws.dim;
    let buffers = ws.eigen.get_or_insert_with(|| EigenvalueBuffers {
        re: faer::diag::Diag::zeros(n),
        im: faer::diag::Diag::zeros(n),
        stack: MemBuffer::new(evd_scratch::<f64>(
            n,
            ComputeEigenvectors::No,
            ComputeEigenvectors::No,
            Par::Seq,
            faer::Spec::default(),
        )),
        coarse: Vec::with_capacity(n),
        fine: Vec::with_capacity(n),
    });
    evd_real(
        ws.phi.mat(),
        buffers.re.as_mut(),
        buffers.im.as_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut buffers.stack),
        faer::Spec::default(),
    )
    .map_err(|_| StabilityError::EigenNoConvergence)?;
    let list = if fine {
        &mut buffers.fine
    } else {
        &mut buffers.coarse
    };
    list.clear();
    for i in 0..n {
        list.push(faer::c64::new(
            buffers.re.column_vector()[i],
            buffers.im.column_vector()[i],
        ));
    }
    Ok(())
}

/// The largest |ln(Lambda_coarse / Lambda_fine)| / T over the least-damped fine multipliers
/// (damping at most `least_damped_below`, and always the least-damped one), Lambda_coarse the
/// nearest coarse multiplier.
fn exponent_change(ws: &MonodromyWorkspace, least_damped_below: f64) -> f64 {
    let Some(e) = ws.eigen.as_ref() else {
        return f64::INFINITY;
    };
    let period = ws.period;
    let damping = |z: faer::c64| -z.norm().max(f64::MIN_POSITIVE).ln() / period;
    let least = e
        .fine
        .iter()
        .map(|&z| damping(z))
        .fold(f64::INFINITY, f64::min);
    let mut worst = 0.0_f64;
    for &lambda in &e.fine {
        let d = damping(lambda);
        if d > least_damped_below && d > least {
            continue;
        }
        let nearest = e
            .coarse
            .iter()
            .copied()
            .min_by(|a, b| (a - lambda).norm().total_cmp(&(b - lambda).norm()));
        let Some(nearest) = nearest else {
            return f64::INFINITY;
        };
        let ratio = nearest / lambda;
        let change = c64_ln(ratio).norm() / period;
        worst = worst.max(if change.is_finite() {
            change
        } else {
            f64::INFINITY
        });
    }
    worst
}

fn c64_ln(z: faer::c64) -> faer::c64 {
    faer::c64::new(z.norm().ln(), z.im.atan2(z.re))
}

/// Sets the balancing of the Magnus exponentials from the period average of |A|.
fn prepare_balance<S: PeriodicSystem + ?Sized>(
    system: &S,
    integrator: Integrator,
    ws: &mut MonodromyWorkspace,
) {
    let n = ws.dim;
    if integrator == Integrator::Rk4 {
        ws.balance.fill(1.0);
    } else {
        system.period_average_magnitude(ws.magnitude.as_mut());
        if ws.magnitude.as_ref().is_all_finite() {
            balancing_scale(ws.magnitude.as_ref(), &mut ws.balance);
        } else {
            ws.balance.fill(1.0);
        }
    }
    let mut exact = true;
    for j in 0..n {
        for i in 0..n {
            let ratio = ws.balance[j] / ws.balance[i];
            let unratio = ws.balance[i] / ws.balance[j];
            exact &= ratio * unratio == 1.0 && unratio.is_normal() && ratio.is_normal();
            ws.ratio.values_mut()[j * n + i] = ratio;
            ws.unratio.values_mut()[j * n + i] = unratio;
        }
    }
    ws.unratio_exact = exact;
}

fn check_steps(steps: usize) -> Result<(), StabilityError> {
    if steps == 0 {
        Err(StabilityError::InvalidParameter {
            name: "steps",
            value: 0.0,
            reason: "must be at least 1",
        })
    } else {
        Ok(())
    }
}

/// Writes D x D^-1 (x balanced) into `dst` (n^2 values, column-major): entry (i, j) divided by
/// ratio(i, j) = d_j / d_i, i.e. multiplied by d_i / d_j (the same number: both are exact
/// scalings by a power of two).
fn unbalance(
    lanes: Lanes,
    dst: &mut [f64],
    x: &[f64],
    ratio: &Square,
    unratio: &Square,
    exact: bool,
) {
    if exact {
        elementwise::multiply(lanes, dst, x, unratio.values());
    } else {
        elementwise::divide(lanes, dst, x, ratio.values());
    }
}

/// Largest number of f64 values of Gauss-point matrices held at once (4 MB).
const GAUSS_BATCH_VALUES: usize = 1 << 19;

/// One integration over the period with `steps` equal steps, Phi into `ws.phi`.
fn integrate<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &MonodromyOptions,
    steps: usize,
    ws: &mut MonodromyWorkspace,
    report: &mut MonodromyReport,
) -> Result<(), StabilityError> {
    let n = ws.dim;
    let period = system.period();
    let h = period / steps as f64;
    let par = options.parallelism;
    let n3 = (n as f64).powi(3);
    ws.phi.set_identity();
    if options.record_trajectory {
        if ws.trajectory.len() < steps + 1 {
            ws.trajectory.resize_with(steps + 1, || Square::zeros(n));
        }
        ws.trajectory[0].copy_from(&ws.phi);
        ws.recorded = steps + 1;
    } else {
        ws.recorded = 0;
    }
    report.integrations += 1;
    let continuous = system.is_continuous();
    if options.integrator == Integrator::Rk4 {
        if continuous {
            system.state_matrix(0.0, ws.a1.mat_mut());
            report.state_matrix_evaluations += 1;
        }
        for k in 0..steps {
            let t = period * k as f64 / steps as f64;
            rk4_step(system, t, h, continuous, ws, par);
            report.state_matrix_evaluations += if continuous { 2 } else { 3 };
            report.matrix_products += 4;
            report.flops += 8.0 * n3;
            if options.record_trajectory {
                ws.trajectory[k + 1].copy_from(&ws.phi);
            }
        }
    } else {
        let points = if options.integrator == Integrator::Magnus4 {
            2
        } else {
            3
        };
        let mut gauss = std::mem::take(&mut ws.gauss_values);
        let result = magnus_run(system, options, steps, points, &mut gauss, ws, report);
        ws.gauss_values = gauss;
        result?;
        ws.next.copy_from(&ws.phi);
        unbalance(
            ws.lanes,
            ws.phi.values_mut(),
            ws.next.values(),
            &ws.ratio,
            &ws.unratio,
            ws.unratio_exact,
        );
    }
    if !ws.phi.is_all_finite() {
        return Err(StabilityError::NonFinite("monodromy matrix"));
    }
    Ok(())
}

/// The Magnus steps of one integration, the Gauss-point values fetched in batches of steps
/// into `gauss` (one [`PeriodicSystem::state_matrices`] call per batch).
fn magnus_run<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &MonodromyOptions,
    steps: usize,
    points: usize,
    gauss: &mut Vec<f64>,
    ws: &mut MonodromyWorkspace,
    report: &mut MonodromyReport,
) -> Result<(), StabilityError> {
    let n = ws.dim;
    let period = system.period();
    let h = period / steps as f64;
    let par = options.parallelism;
    let n2 = n * n;
    let batch = (GAUSS_BATCH_VALUES / (points * n2).max(1)).clamp(1, steps);
    if gauss.len() < batch * points * n2 {
        gauss.resize(batch * points * n2, 0.0);
    }
    let nodes: &[f64] = if points == 2 {
        &MAGNUS4_NODES
    } else {
        &MAGNUS6_NODES
    };
    let mut first = 0;
    while first < steps {
        let count = batch.min(steps - first);
        ws.gauss_times.clear();
        for k in first..first + count {
            let t = period * k as f64 / steps as f64;
            ws.gauss_times.extend(nodes.iter().map(|c| t + c * h));
        }
        system.state_matrices(&ws.gauss_times, &mut gauss[..count * points * n2]);
        report.state_matrix_evaluations += (count * points) as u64;
        report.state_matrix_flops += system.state_matrices_flops(count * points);
        for s in 0..count {
            let k = first + s;
            let block = &gauss[s * points * n2..(s + 1) * points * n2];
            let info = if points == 2 {
                magnus4_step(block, h, ws, par)?
            } else {
                magnus6_step(block, h, ws, par)?
            };
            record_exp(report, info, n, if points == 2 { 3 } else { 7 });
            if options.record_trajectory {
                unbalance(
                    ws.lanes,
                    ws.trajectory[k + 1].values_mut(),
                    ws.phi.values(),
                    &ws.ratio,
                    &ws.unratio,
                    ws.unratio_exact,
                );
            }
        }
        first += count;
    }
    Ok(())
}

/// Gauss-Legendre nodes on [0, 1]: two points (Magnus 4), three points (Magnus 6).
const MAGNUS4_NODES: [f64; 2] = [
    0.5 - 0.288_675_134_594_812_9, // sqrt(3) / 6
    0.5 + 0.288_675_134_594_812_9,
];
const MAGNUS6_NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7, // sqrt(15) / 10
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];

fn record_exp(report: &mut MonodromyReport, info: ExpmInfo, n: usize, other_products: u64) {
    let n3 = (n as f64).powi(3);
    report.matrix_products += u64::from(info.matrix_products) + other_products;
    report.flops += info.flops(n) + 2.0 * n3 * other_products as f64;
    report.max_pade_degree = report.max_pade_degree.max(info.pade_degree);
    report.max_squarings = report.max_squarings.max(info.squarings);
}

/// sum += 2 k, entry by entry.
fn add_twice(sum: &mut Square, k: &Square) {
    for (s, k) in sum.values_mut().iter_mut().zip(k.values()) {
        *s += 2.0 * *k;
    }
}

/// One classical RK4 step from t; on entry `ws.a1` holds A(t) when the system is continuous
/// (and on exit A(t + h)).
fn rk4_step<S: PeriodicSystem + ?Sized>(
    system: &S,
    t: f64,
    h: f64,
    continuous: bool,
    ws: &mut MonodromyWorkspace,
    par: Par,
) {
    let lanes = ws.lanes;
    if !continuous {
        system.state_matrix(t, ws.a1.mat_mut());
    }
    system.state_matrix(t + 0.5 * h, ws.a2.mat_mut());
    system.state_matrix_left(t + h, ws.a3.mat_mut());
    // k1 = A1 X
    matmul(
        ws.sum.mat_mut(),
        Accum::Replace,
        ws.a1.mat(),
        ws.phi.mat(),
        1.0,
        par,
    );
    // k2 = A2 (X + h/2 k1)
    elementwise::axpy(
        lanes,
        ws.stage.values_mut(),
        ws.phi.values(),
        0.5 * h,
        ws.sum.values(),
    );
    matmul(
        ws.next.mat_mut(),
        Accum::Replace,
        ws.a2.mat(),
        ws.stage.mat(),
        1.0,
        par,
    );
    // k3 = A2 (X + h/2 k2); sum = k1 + 2 k2
    elementwise::axpy(
        lanes,
        ws.stage.values_mut(),
        ws.phi.values(),
        0.5 * h,
        ws.next.values(),
    );
    add_twice(&mut ws.sum, &ws.next);
    matmul(
        ws.next.mat_mut(),
        Accum::Replace,
        ws.a2.mat(),
        ws.stage.mat(),
        1.0,
        par,
    );
    // k4 = A3 (X + h k3); sum += 2 k3
    elementwise::axpy(
        lanes,
        ws.stage.values_mut(),
        ws.phi.values(),
        h,
        ws.next.values(),
    );
    add_twice(&mut ws.sum, &ws.next);
    // sum += k4 (accumulated by the product directly)
    matmul(
        ws.sum.mat_mut(),
        Accum::Add,
        ws.a3.mat(),
        ws.stage.mat(),
        1.0,
        par,
    );
    let c = h / 6.0;
    for (x, s) in ws.phi.values_mut().iter_mut().zip(ws.sum.values()) {
        *x += c * *s;
    }
    if continuous {
        std::mem::swap(&mut ws.a1, &mut ws.a3);
    }
}

/// dst = alpha (a b - b a).
fn commutator(dst: &mut Square, a: &Square, b: &Square, alpha: f64, par: Par) {
    matmul(dst.mat_mut(), Accum::Replace, a.mat(), b.mat(), alpha, par);
    matmul(dst.mat_mut(), Accum::Add, b.mat(), a.mat(), -alpha, par);
}

/// Phi <- exp(omega) Phi.
fn apply_exponential(ws: &mut MonodromyWorkspace, par: Par) -> Result<ExpmInfo, StabilityError> {
    let info = expm_square(&ws.omega, &mut ws.exponential, &mut ws.expm, par)?;
    matmul(
        ws.next.mat_mut(),
        Accum::Replace,
        ws.exponential.mat(),
        ws.phi.mat(),
        1.0,
        par,
    );
    std::mem::swap(&mut ws.phi, &mut ws.next);
    Ok(info)
}

/// Fourth-order Magnus step: with A1, A2 (balanced) at the Gauss points
/// c = 1/2 -+ sqrt(3)/6 (the column-major blocks of `gauss`),
/// Omega = h/2 (A1 + A2) + (sqrt 3 / 12) h^2 (A2 A1 - A1 A2).
fn magnus4_step(
    gauss: &[f64],
    h: f64,
    ws: &mut MonodromyWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let n2 = ws.dim * ws.dim;
    elementwise::magnus4_balance(
        ws.lanes,
        [&gauss[..n2], &gauss[n2..2 * n2]],
        ws.ratio.values(),
        ws.a1.values_mut(),
        ws.a2.values_mut(),
    );
    commutator(
        &mut ws.omega,
        &ws.a2,
        &ws.a1,
        3.0_f64.sqrt() / 12.0 * h * h,
        par,
    );
    elementwise::magnus4_finish(
        ws.lanes,
        ws.omega.values_mut(),
        ws.a1.values(),
        ws.a2.values(),
        0.5 * h,
    );
    apply_exponential(ws, par)
}

/// Sixth-order Magnus step (Blanes, Casas and Ros 2000): with A1, A2, A3 (balanced) at the
/// Gauss points c = 1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10 (the column-major blocks of
/// `gauss`),
/// a1 = h A2, a2 = (sqrt 15 / 3) h (A3 - A1), a3 = (10/3) h (A3 - 2 A2 + A1),
/// C1 = [a1, a2], C2 = -(1/60) [a1, 2 a3 + C1],
/// Omega = a1 + a3 / 12 + (1/240) [-20 a1 - a3 + C1, a2 + C2].
fn magnus6_step(
    gauss: &[f64],
    h: f64,
    ws: &mut MonodromyWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let n2 = ws.dim * ws.dim;
    let lanes = ws.lanes;
    let c2 = 15.0_f64.sqrt() / 3.0 * h;
    let c3 = 10.0 / 3.0 * h;
    // alpha1 in a1, alpha2 in a2, alpha3 in a3, balanced.
    elementwise::magnus6_alphas(
        lanes,
        [&gauss[..n2], &gauss[n2..2 * n2], &gauss[2 * n2..3 * n2]],
        ws.ratio.values(),
        (h, c2, c3),
        ws.a1.values_mut(),
        ws.a2.values_mut(),
        ws.a3.values_mut(),
    );
    // comm = C1 = [alpha1, alpha2]
    commutator(&mut ws.comm, &ws.a1, &ws.a2, 1.0, par);
    // stage = 2 alpha3 + C1; comm2 = C2 = -(1/60) [alpha1, stage]
    elementwise::axpy(
        lanes,
        ws.stage.values_mut(),
        ws.comm.values(),
        2.0,
        ws.a3.values(),
    );
    commutator(&mut ws.comm2, &ws.a1, &ws.stage, -1.0 / 60.0, par);
    // stage = -20 alpha1 - alpha3 + C1; sum = alpha2 + C2
    elementwise::magnus6_middle(
        lanes,
        ws.a1.values(),
        ws.a2.values(),
        ws.a3.values(),
        ws.comm.values(),
        ws.comm2.values(),
        ws.stage.values_mut(),
        ws.sum.values_mut(),
    );
    commutator(&mut ws.omega, &ws.stage, &ws.sum, 1.0 / 240.0, par);
    elementwise::magnus6_finish(lanes, ws.omega.values_mut(), ws.a1.values(), ws.a3.values());
    apply_exponential(ws, par)
}
