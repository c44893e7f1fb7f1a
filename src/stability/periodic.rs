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

use super::error::StabilityError;
use super::expm::{ExpmInfo, ExpmWorkspace, expm};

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
#[derive(Debug, Clone)]
pub struct SampledPeriodicSystem {
    dim: usize,
    period: f64,
    samples: usize,
    mean: Mat<f64>,
    cosine: Vec<Mat<f64>>,
    sine: Vec<Mat<f64>>,
    nyquist: Option<Mat<f64>>,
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
        let mut mean = Mat::zeros(n, n);
        for s in samples {
            mean += s * faer::Scale(inv);
        }
        let harmonics = (count - 1) / 2;
        let mut cosine = Vec::with_capacity(harmonics);
        let mut sine = Vec::with_capacity(harmonics);
        for h in 1..=harmonics {
            let mut c = Mat::zeros(n, n);
            let mut s_h = Mat::zeros(n, n);
            for (k, s) in samples.iter().enumerate() {
                let angle = std::f64::consts::TAU * ((h * k) % count) as f64 * inv;
                let (sn, cs) = angle.sin_cos();
                c += s * faer::Scale(2.0 * inv * cs);
                s_h += s * faer::Scale(2.0 * inv * sn);
            }
            cosine.push(c);
            sine.push(s_h);
        }
        let nyquist = (count % 2 == 0 && count >= 2).then(|| {
            let mut d = Mat::zeros(n, n);
            for (k, s) in samples.iter().enumerate() {
                let sign = if k % 2 == 0 { inv } else { -inv };
                d += s * faer::Scale(sign);
            }
            d
        });
        Ok(Self {
            dim: n,
            period,
            samples: count,
            mean,
            cosine,
            sine,
            nyquist,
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
        self.samples
    }

    /// The period average A_0 = (1/T) int_0^T A dt (exact for the interpolant): the state matrix
    /// of the constant-coefficient approximation.
    #[must_use]
    pub fn average(&self) -> MatRef<'_, f64> {
        self.mean.as_ref()
    }
}

impl PeriodicSystem for SampledPeriodicSystem {
    fn dim(&self) -> usize {
        self.dim
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn state_matrix(&self, t: f64, mut a: MatMut<'_, f64>) {
        let w = std::f64::consts::TAU / self.period;
        a.copy_from(self.mean.as_ref());
        for (h, (c, s)) in self.cosine.iter().zip(&self.sine).enumerate() {
            let (sn, cs) = ((h + 1) as f64 * w * t).sin_cos();
            faer::zip!(a.rb_mut(), c.as_ref(), s.as_ref())
                .for_each(|faer::unzip!(a, c, s)| *a += cs * *c + sn * *s);
        }
        if let Some(d) = &self.nyquist {
            let cs = (self.samples as f64 * 0.5 * w * t).cos();
            faer::zip!(a.rb_mut(), d.as_ref()).for_each(|faer::unzip!(a, d)| *a += cs * *d);
        }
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
    /// Richardson estimate of the relative error (step doubling only).
    pub error_estimate: Option<f64>,
    /// n x n x n matrix products over all integrations (exponentials included).
    pub matrix_products: u64,
    /// Floating-point operations over all integrations, counting 2 n^3 per product and, per
    /// exponential, 2/3 n^3 (LU) + 2 n^3 (solves); element-wise work not counted.
    pub flops: f64,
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
#[derive(Debug)]
pub struct MonodromyWorkspace {
    dim: usize,
    phi: Mat<f64>,
    coarse: Mat<f64>,
    next: Mat<f64>,
    a1: Mat<f64>,
    a2: Mat<f64>,
    a3: Mat<f64>,
    stage: Mat<f64>,
    sum: Mat<f64>,
    omega: Mat<f64>,
    comm: Mat<f64>,
    comm2: Mat<f64>,
    exponential: Mat<f64>,
    expm: ExpmWorkspace,
    trajectory: Vec<Mat<f64>>,
    recorded: usize,
    period: f64,
}

impl MonodromyWorkspace {
    /// Buffers for systems of `dim` states. The trajectory buffers grow on first use with a
    /// given step count and are reused afterwards.
    #[must_use]
    pub fn new(dim: usize) -> Self {
        let z = || Mat::zeros(dim, dim);
        Self {
            dim,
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
        self.phi.as_ref()
    }

    /// The period of the last integrated system.
    #[must_use]
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Phi(t_k) at t_k = k T / N, k = 0..=N, of the last call if it recorded (empty otherwise).
    #[must_use]
    pub fn trajectory(&self) -> &[Mat<f64>] {
        &self.trajectory[..self.recorded]
    }
}

/// Computes the monodromy matrix Phi(T) of `system` into `ws` (read it with
/// [`MonodromyWorkspace::monodromy`]).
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
    let mut report = MonodromyReport::default();
    match options.steps {
        StepControl::Fixed(steps) => {
            check_steps(steps)?;
            integrate(system, options, steps, ws, &mut report)?;
            report.steps = steps;
        }
        StepControl::Tolerance {
            relative_tolerance,
            initial_steps,
            max_steps,
        } => {
            if !(relative_tolerance.is_finite() && relative_tolerance > 0.0) {
                return Err(StabilityError::InvalidParameter {
                    name: "relative_tolerance",
                    value: relative_tolerance,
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
            let richardson = f64::from(2_u32.pow(options.integrator.order()) - 1);
            let mut steps = initial_steps;
            integrate(system, options, steps, ws, &mut report)?;
            // Each pass doubles the steps, so the loop ends after log2(max/initial) passes.
            loop {
                std::mem::swap(&mut ws.phi, &mut ws.coarse);
                steps *= 2;
                integrate(system, options, steps, ws, &mut report)?;
                let mut diff = 0.0;
                let mut norm = 0.0;
                faer::zip!(ws.phi.as_ref(), ws.coarse.as_ref()).for_each(|faer::unzip!(f, c)| {
                    diff += (f - c) * (f - c);
                    norm += f * f;
                });
                let estimate = diff.sqrt() / (richardson * norm.sqrt());
                report.error_estimate = Some(estimate);
                report.steps = steps;
                if estimate <= relative_tolerance {
                    break;
                }
                if 2 * steps > max_steps {
                    return Err(StabilityError::AccuracyNotMet {
                        target: relative_tolerance,
                        achieved: estimate,
                        steps,
                        max_steps,
                    });
                }
            }
        }
    }
    Ok(report)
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
    ws.phi.as_mut().fill(0.0);
    ws.phi.as_mut().diagonal_mut().fill(1.0);
    if options.record_trajectory {
        if ws.trajectory.len() < steps + 1 {
            ws.trajectory.resize_with(steps + 1, || Mat::zeros(n, n));
        }
        ws.trajectory[0].as_mut().copy_from(ws.phi.as_ref());
        ws.recorded = steps + 1;
    } else {
        ws.recorded = 0;
    }
    report.integrations += 1;
    let continuous = system.is_continuous();
    if options.integrator == Integrator::Rk4 && continuous {
        system.state_matrix(0.0, ws.a1.as_mut());
        report.state_matrix_evaluations += 1;
    }
    for k in 0..steps {
        let t = period * k as f64 / steps as f64;
        match options.integrator {
            Integrator::Rk4 => {
                rk4_step(system, t, h, continuous, ws, par);
                report.state_matrix_evaluations += if continuous { 2 } else { 3 };
                report.matrix_products += 4;
                report.flops += 8.0 * n3;
            }
            Integrator::Magnus4 => {
                let info = magnus4_step(system, t, h, ws, par)?;
                record_exp(report, info, n, 3);
                report.state_matrix_evaluations += 2;
            }
            Integrator::Magnus6 => {
                let info = magnus6_step(system, t, h, ws, par)?;
                record_exp(report, info, n, 7);
                report.state_matrix_evaluations += 3;
            }
        }
        if options.record_trajectory {
            ws.trajectory[k + 1].as_mut().copy_from(ws.phi.as_ref());
        }
    }
    if !ws.phi.as_ref().is_all_finite() {
        return Err(StabilityError::NonFinite("monodromy matrix"));
    }
    Ok(())
}

fn record_exp(report: &mut MonodromyReport, info: ExpmInfo, n: usize, other_products: u64) {
    let n3 = (n as f64).powi(3);
    report.matrix_products += u64::from(info.matrix_products) + other_products;
    report.flops += info.flops(n) + 2.0 * n3 * other_products as f64;
    report.max_pade_degree = report.max_pade_degree.max(info.pade_degree);
    report.max_squarings = report.max_squarings.max(info.squarings);
}

/// dst = x + c * y.
fn axpy(dst: MatMut<'_, f64>, x: MatRef<'_, f64>, c: f64, y: MatRef<'_, f64>) {
    faer::zip!(dst, x, y).for_each(|faer::unzip!(d, x, y)| *d = *x + c * *y);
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
    if !continuous {
        system.state_matrix(t, ws.a1.as_mut());
    }
    system.state_matrix(t + 0.5 * h, ws.a2.as_mut());
    system.state_matrix_left(t + h, ws.a3.as_mut());
    // k1 = A1 X
    matmul(
        ws.sum.as_mut(),
        Accum::Replace,
        ws.a1.as_ref(),
        ws.phi.as_ref(),
        1.0,
        par,
    );
    // k2 = A2 (X + h/2 k1)
    axpy(ws.stage.as_mut(), ws.phi.as_ref(), 0.5 * h, ws.sum.as_ref());
    matmul(
        ws.next.as_mut(),
        Accum::Replace,
        ws.a2.as_ref(),
        ws.stage.as_ref(),
        1.0,
        par,
    );
    // k3 = A2 (X + h/2 k2); sum = k1 + 2 k2
    axpy(
        ws.stage.as_mut(),
        ws.phi.as_ref(),
        0.5 * h,
        ws.next.as_ref(),
    );
    faer::zip!(ws.sum.as_mut(), ws.next.as_ref()).for_each(|faer::unzip!(s, k)| *s += 2.0 * *k);
    matmul(
        ws.next.as_mut(),
        Accum::Replace,
        ws.a2.as_ref(),
        ws.stage.as_ref(),
        1.0,
        par,
    );
    // k4 = A3 (X + h k3); sum += 2 k3
    axpy(ws.stage.as_mut(), ws.phi.as_ref(), h, ws.next.as_ref());
    faer::zip!(ws.sum.as_mut(), ws.next.as_ref()).for_each(|faer::unzip!(s, k)| *s += 2.0 * *k);
    // sum += k4 (accumulated by the product directly)
    matmul(
        ws.sum.as_mut(),
        Accum::Add,
        ws.a3.as_ref(),
        ws.stage.as_ref(),
        1.0,
        par,
    );
    let c = h / 6.0;
    faer::zip!(ws.phi.as_mut(), ws.sum.as_ref()).for_each(|faer::unzip!(x, s)| *x += c * *s);
    if continuous {
        std::mem::swap(&mut ws.a1, &mut ws.a3);
    }
}

/// dst = alpha (a b - b a).
fn commutator(dst: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64, par: Par) {
    let mut dst = dst;
    matmul(dst.rb_mut(), Accum::Replace, a, b, alpha, par);
    matmul(dst.rb_mut(), Accum::Add, b, a, -alpha, par);
}

/// Phi <- exp(omega) Phi.
fn apply_exponential(ws: &mut MonodromyWorkspace, par: Par) -> Result<ExpmInfo, StabilityError> {
    let info = expm(
        ws.omega.as_ref(),
        ws.exponential.as_mut(),
        &mut ws.expm,
        par,
    )?;
    matmul(
        ws.next.as_mut(),
        Accum::Replace,
        ws.exponential.as_ref(),
        ws.phi.as_ref(),
        1.0,
        par,
    );
    std::mem::swap(&mut ws.phi, &mut ws.next);
    Ok(info)
}

/// Fourth-order Magnus step: Gauss points c = 1/2 -+ sqrt(3)/6,
/// Omega = h/2 (A1 + A2) + (sqrt 3 / 12) h^2 (A2 A1 - A1 A2).
fn magnus4_step<S: PeriodicSystem + ?Sized>(
    system: &S,
    t: f64,
    h: f64,
    ws: &mut MonodromyWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let offset = 3.0_f64.sqrt() / 6.0;
    system.state_matrix(t + (0.5 - offset) * h, ws.a1.as_mut());
    system.state_matrix(t + (0.5 + offset) * h, ws.a2.as_mut());
    commutator(
        ws.omega.as_mut(),
        ws.a2.as_ref(),
        ws.a1.as_ref(),
        3.0_f64.sqrt() / 12.0 * h * h,
        par,
    );
    let half = 0.5 * h;
    faer::zip!(ws.omega.as_mut(), ws.a1.as_ref(), ws.a2.as_ref())
        .for_each(|faer::unzip!(o, a, b)| *o += half * (*a + *b));
    apply_exponential(ws, par)
}

/// Sixth-order Magnus step (Blanes, Casas and Ros 2000): with A1, A2, A3 at the Gauss points
/// c = 1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10,
/// a1 = h A2, a2 = (sqrt 15 / 3) h (A3 - A1), a3 = (10/3) h (A3 - 2 A2 + A1),
/// C1 = [a1, a2], C2 = -(1/60) [a1, 2 a3 + C1],
/// Omega = a1 + a3 / 12 + (1/240) [-20 a1 - a3 + C1, a2 + C2].
fn magnus6_step<S: PeriodicSystem + ?Sized>(
    system: &S,
    t: f64,
    h: f64,
    ws: &mut MonodromyWorkspace,
    par: Par,
) -> Result<ExpmInfo, StabilityError> {
    let offset = 15.0_f64.sqrt() / 10.0;
    system.state_matrix(t + (0.5 - offset) * h, ws.a1.as_mut());
    system.state_matrix(t + 0.5 * h, ws.a2.as_mut());
    system.state_matrix(t + (0.5 + offset) * h, ws.a3.as_mut());
    let c2 = 15.0_f64.sqrt() / 3.0 * h;
    let c3 = 10.0 / 3.0 * h;
    // In place: a1 <- alpha2 (uses A1, A3), a3 <- alpha3 (uses A1, A2, A3), a2 <- alpha1.
    faer::zip!(ws.a1.as_mut(), ws.a2.as_mut(), ws.a3.as_mut()).for_each(
        |faer::unzip!(x1, x2, x3)| {
            let (v1, v2, v3) = (*x1, *x2, *x3);
            *x1 = c2 * (v3 - v1);
            *x3 = c3 * (v3 - 2.0 * v2 + v1);
            *x2 = h * v2;
        },
    );
    let (alpha1, alpha2, alpha3) = (&ws.a2, &ws.a1, &ws.a3);
    // comm = C1 = [alpha1, alpha2]
    commutator(ws.comm.as_mut(), alpha1.as_ref(), alpha2.as_ref(), 1.0, par);
    // stage = 2 alpha3 + C1; comm2 = C2 = -(1/60) [alpha1, stage]
    axpy(ws.stage.as_mut(), ws.comm.as_ref(), 2.0, alpha3.as_ref());
    commutator(
        ws.comm2.as_mut(),
        alpha1.as_ref(),
        ws.stage.as_ref(),
        -1.0 / 60.0,
        par,
    );
    // stage = -20 alpha1 - alpha3 + C1; sum = alpha2 + C2
    faer::zip!(
        ws.stage.as_mut(),
        alpha1.as_ref(),
        alpha3.as_ref(),
        ws.comm.as_ref()
    )
    .for_each(|faer::unzip!(s, a1, a3, c1)| *s = -20.0 * *a1 - *a3 + *c1);
    faer::zip!(ws.sum.as_mut(), alpha2.as_ref(), ws.comm2.as_ref())
        .for_each(|faer::unzip!(s, a2, c2)| *s = *a2 + *c2);
    commutator(
        ws.omega.as_mut(),
        ws.stage.as_ref(),
        ws.sum.as_ref(),
        1.0 / 240.0,
        par,
    );
    faer::zip!(ws.omega.as_mut(), alpha1.as_ref(), alpha3.as_ref())
        .for_each(|faer::unzip!(o, a1, a3)| *o += *a1 + *a3 / 12.0);
    apply_exponential(ws, par)
}
