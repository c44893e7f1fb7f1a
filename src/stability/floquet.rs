//! Floquet analysis of the monodromy matrix: multipliers, exponents, damping, frequency (resolved
//! from the harmonic content of the periodic eigenvector), participation, and the
//! constant-coefficient approximation.
//!
//! Paper section 6.3: the eigenvalues Lambda of Phi(T) are the characteristic multipliers; the
//! characteristic exponents are eta = ln(Lambda) / T (principal logarithm). **Sign convention,
//! stated once for the whole program: `damping_per_s = -Re(eta)` in 1/s, positive = stable**
//! (the paper's "negative real parts of the eigenvalues are the modal damping").
//!
//! Im(eta) is known only modulo 2 pi / T. A mode's response is
//! Phi(t) v = exp(eta t) p(t) with p periodic; writing p(t) = sum_m P_m exp(i m 2 pi t / T),
//! harmonic m of p oscillates at Im(eta) + m 2 pi / T. The harmonic that carries the most
//! energy sum_i |P_m,i|^2 is the mode's own frequency (MODEL.md section 4); this is exact when
//! a single harmonic dominates and reduces to the principal value when m = 0 dominates.
//!
//! Eigen-decompositions use faer's real nonsymmetric EVD (Hessenberg + multishift QR with an
//! iteration cap; it returns an error instead of hanging), never nalgebra's unbounded Schur.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, evd_real, evd_scratch};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, c64};
use serde::{Deserialize, Serialize};

use super::error::StabilityError;
use super::periodic::{
    MonodromyOptions, MonodromyReport, MonodromyWorkspace, PeriodicSystem, monodromy,
};

/// The time variable of a periodic system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Time in seconds.
    Seconds,
    /// Rotor azimuth psi = Omega t in radians (the rotor dynamicist's nondimensional time).
    Azimuth,
}

/// Options of the Floquet analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetOptions {
    /// Rotor speed Omega [rad/s]: converts azimuth time to seconds, and frequencies to per rev.
    pub rotor_speed_rad_s: f64,
    /// The time unit of the periodic system.
    pub time_unit: TimeUnit,
    /// Harmonics |m| <= `max_harmonic` of the periodic eigenvector are examined (also limited to
    /// |m| < N/2 for N recorded steps). Cost per recorded step: (2 M + 1) n^2 complex
    /// multiply-adds.
    pub max_harmonic: usize,
}

impl FloquetOptions {
    /// Options for a system in azimuth time at rotor speed `rotor_speed_rad_s`.
    #[must_use]
    pub fn azimuth(rotor_speed_rad_s: f64) -> Self {
        Self {
            rotor_speed_rad_s,
            time_unit: TimeUnit::Azimuth,
            max_harmonic: 12,
        }
    }

    /// Options for a system in seconds; `rotor_speed_rad_s` only sets the per-rev scale.
    #[must_use]
    pub fn seconds(rotor_speed_rad_s: f64) -> Self {
        Self {
            rotor_speed_rad_s,
            time_unit: TimeUnit::Seconds,
            max_harmonic: 12,
        }
    }

    /// d(system time)/d(seconds): Omega for azimuth time, 1 for seconds.
    #[must_use]
    pub fn time_rate(&self) -> f64 {
        match self.time_unit {
            TimeUnit::Seconds => 1.0,
            TimeUnit::Azimuth => self.rotor_speed_rad_s,
        }
    }

    fn validate(&self) -> Result<(), StabilityError> {
        if self.rotor_speed_rad_s.is_finite() && self.rotor_speed_rad_s > 0.0 {
            Ok(())
        } else {
            Err(StabilityError::InvalidParameter {
                name: "rotor_speed_rad_s",
                value: self.rotor_speed_rad_s,
                reason: "must be positive and finite",
            })
        }
    }
}

/// A complex number as stored in results (`{ "re": .., "im": .. }`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ComplexValue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl From<c64> for ComplexValue {
    fn from(z: c64) -> Self {
        Self { re: z.re, im: z.im }
    }
}

impl From<ComplexValue> for c64 {
    fn from(z: ComplexValue) -> Self {
        c64::new(z.re, z.im)
    }
}

/// One Floquet mode: one member of each complex-conjugate pair of multipliers (the one whose
/// resolved frequency is positive), and every real multiplier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloquetMode {
    /// Characteristic multiplier Lambda, an eigenvalue of Phi(T).
    pub multiplier: ComplexValue,
    /// Principal exponent ln(Lambda) / T in 1/s (imaginary part in (-pi/T, pi/T]).
    pub exponent_principal_per_s: ComplexValue,
    /// Resolved exponent in 1/s: real part -damping, imaginary part the principal one plus
    /// `dominant_harmonic` 2 pi / T.
    pub exponent_per_s: ComplexValue,
    /// Damped frequency |Im(resolved exponent)| [rad/s].
    pub frequency_rad_s: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Frequency per rotor revolution (frequency_rad_s / Omega).
    pub frequency_per_rev: f64,
    /// Damping -Re(eta) [1/s]; positive = stable.
    pub damping_per_s: f64,
    /// Damping per rotor revolution (damping_per_s / Omega).
    pub damping_per_rev: f64,
    /// Damping ratio -Re / |eta| with the resolved frequency (1 for a real decaying mode).
    pub damping_ratio: f64,
    /// The harmonic m of the periodic eigenvector carrying the most energy (None without a
    /// recorded trajectory).
    pub dominant_harmonic: Option<i64>,
    /// Share of the periodic eigenvector's energy (time average of |p|^2) in that harmonic.
    pub harmonic_share: Option<f64>,
    /// Participation of each state: the time average over the period of |p_i(t)|^2 (or
    /// |v_i|^2 without trajectory), normalized to sum 1.
    pub participation: Vec<f64>,
    /// Right eigenvector v of Phi(T) for `multiplier` (unit 2-norm, largest component real).
    pub eigenvector: Vec<ComplexValue>,
    /// Eigenvalue condition number ||w|| ||v|| / |w^H v| (1 for a normal matrix); the
    /// multiplier's absolute error is about condition * eps * ||Phi||.
    pub eigenvalue_condition: f64,
}

/// One mode of the constant-coefficient approximation x' = A_0 x (A_0 the period average).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstantCoefficientMode {
    /// Eigenvalue of A_0 in 1/s.
    pub eigenvalue_per_s: ComplexValue,
    /// |Im| [rad/s].
    pub frequency_rad_s: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Frequency per rotor revolution.
    pub frequency_per_rev: f64,
    /// -Re [1/s]; positive = stable.
    pub damping_per_s: f64,
    /// Damping per rotor revolution.
    pub damping_per_rev: f64,
    /// Damping ratio -Re / |lambda|.
    pub damping_ratio: f64,
    /// |v_i|^2, normalized to sum 1.
    pub participation: Vec<f64>,
    /// Right eigenvector (unit 2-norm, largest component real positive).
    pub eigenvector: Vec<ComplexValue>,
}

/// Floquet modes of one periodic system and what the monodromy cost.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetResult {
    /// The period in seconds.
    pub period_s: f64,
    /// Modes sorted by frequency, then damping.
    pub modes: Vec<FloquetMode>,
    /// The monodromy computation's report.
    pub monodromy: MonodromyReport,
}

/// Buffers of the eigen-analysis and the frequency resolution, reused across calls.
pub struct FloquetWorkspace {
    dim: usize,
    s_re: Diag<f64>,
    s_im: Diag<f64>,
    ur: Mat<f64>,
    ul: Mat<f64>,
    stack: MemBuffer,
    values: Vec<c64>,
    right: Mat<c64>,
    left: Mat<c64>,
    condition: Vec<f64>,
    v_re: Mat<f64>,
    v_im: Mat<f64>,
    y_re: Mat<f64>,
    y_im: Mat<f64>,
    power: Mat<f64>,
    dft_re: Vec<Mat<f64>>,
    dft_im: Vec<Mat<f64>>,
}

impl std::fmt::Debug for FloquetWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FloquetWorkspace")
            .field("dim", &self.dim)
            .finish_non_exhaustive()
    }
}

impl FloquetWorkspace {
    /// Buffers for `dim` states. The harmonic buffers grow on first use and are then reused.
    #[must_use]
    pub fn new(dim: usize) -> Self {
        let req = evd_scratch::<f64>(
            dim,
            ComputeEigenvectors::Yes,
            ComputeEigenvectors::Yes,
            Par::Seq,
            faer::Spec::default(),
        );
        Self {
            dim,
            s_re: Diag::zeros(dim),
            s_im: Diag::zeros(dim),
            ur: Mat::zeros(dim, dim),
            ul: Mat::zeros(dim, dim),
            stack: MemBuffer::new(req),
            values: vec![c64::new(0.0, 0.0); dim],
            right: Mat::zeros(dim, dim),
            left: Mat::zeros(dim, dim),
            condition: vec![0.0; dim],
            v_re: Mat::zeros(dim, dim),
            v_im: Mat::zeros(dim, dim),
            y_re: Mat::zeros(dim, dim),
            y_im: Mat::zeros(dim, dim),
            power: Mat::zeros(dim, dim),
            dft_re: Vec::new(),
            dft_im: Vec::new(),
        }
    }

    /// Number of states served.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Eigen-decomposition of a general real matrix: afterwards [`Self::eigenvalues`],
    /// [`Self::right_eigenvectors`] (columns v_j, unit 2-norm, largest component real
    /// positive) and [`Self::left_eigenvectors`] (columns w_j with w_j^H M = lambda_j w_j^H,
    /// scaled so that w_j^H v_j = 1) describe it. Complex-conjugate pairs are adjacent.
    ///
    /// # Errors
    /// Wrong size, non-finite entries, or the QR iteration cap reached.
    pub fn eigen(&mut self, matrix: MatRef<'_, f64>) -> Result<(), StabilityError> {
        let n = self.dim;
        if matrix.nrows() != n || matrix.ncols() != n {
            return Err(StabilityError::DimensionMismatch {
                what: "matrix for eigen-analysis",
                expected: n,
                found: if matrix.nrows() == n {
                    matrix.ncols()
                } else {
                    matrix.nrows()
                },
            });
        }
        if !matrix.is_all_finite() {
            return Err(StabilityError::NonFinite("matrix for eigen-analysis"));
        }
        evd_real(
            matrix,
            self.s_re.as_mut(),
            self.s_im.as_mut(),
            Some(self.ul.as_mut()),
            Some(self.ur.as_mut()),
            Par::Seq,
            MemStack::new(&mut self.stack),
            faer::Spec::default(),
        )
        .map_err(|_| StabilityError::EigenNoConvergence)?;
        let s_re = self.s_re.column_vector();
        let s_im = self.s_im.column_vector();
        let mut j = 0;
        while j < n {
            if s_im[j] == 0.0 || j + 1 == n {
                self.values[j] = c64::new(s_re[j], 0.0);
                for i in 0..n {
                    self.right[(i, j)] = c64::new(self.ur[(i, j)], 0.0);
                    self.left[(i, j)] = c64::new(self.ul[(i, j)], 0.0);
                }
                j += 1;
            } else {
                self.values[j] = c64::new(s_re[j], s_im[j]);
                self.values[j + 1] = c64::new(s_re[j], -s_im[j]);
                for i in 0..n {
                    let (vr, vi) = (self.ur[(i, j)], self.ur[(i, j + 1)]);
                    let (wr, wi) = (self.ul[(i, j)], self.ul[(i, j + 1)]);
                    self.right[(i, j)] = c64::new(vr, vi);
                    self.right[(i, j + 1)] = c64::new(vr, -vi);
                    self.left[(i, j)] = c64::new(wr, wi);
                    self.left[(i, j + 1)] = c64::new(wr, -wi);
                }
                j += 2;
            }
        }
        for j in 0..n {
            self.condition[j] = normalize_pair(&mut self.right, &mut self.left, j);
        }
        Ok(())
    }

    /// Eigenvalues of the last [`Self::eigen`] call.
    #[must_use]
    pub fn eigenvalues(&self) -> &[c64] {
        &self.values
    }

    /// Right eigenvectors (columns) of the last [`Self::eigen`] call.
    #[must_use]
    pub fn right_eigenvectors(&self) -> MatRef<'_, c64> {
        self.right.as_ref()
    }

    /// Left eigenvectors (columns, w_j^H v_j = 1) of the last [`Self::eigen`] call.
    #[must_use]
    pub fn left_eigenvectors(&self) -> MatRef<'_, c64> {
        self.left.as_ref()
    }

    /// Eigenvalue condition numbers of the last [`Self::eigen`] call.
    #[must_use]
    pub fn eigenvalue_conditions(&self) -> &[f64] {
        &self.condition
    }
}

/// Normalizes v_j (unit norm, largest entry real positive) and scales w_j so that w^H v = 1;
/// returns the eigenvalue condition number (`f64::MAX` if w^H v vanishes).
fn normalize_pair(right: &mut Mat<c64>, left: &mut Mat<c64>, j: usize) -> f64 {
    let n = right.nrows();
    let mut norm2 = 0.0;
    let mut largest = 0;
    let mut largest_abs = -1.0;
    for i in 0..n {
        let a = right[(i, j)].norm();
        norm2 += a * a;
        if a > largest_abs {
            largest_abs = a;
            largest = i;
        }
    }
    let norm = norm2.sqrt();
    if norm == 0.0 {
        return f64::MAX;
    }
    let phase = right[(largest, j)].conj() / largest_abs;
    for i in 0..n {
        right[(i, j)] = right[(i, j)] * phase / norm;
    }
    let mut wv = c64::new(0.0, 0.0);
    for i in 0..n {
        wv += left[(i, j)].conj() * right[(i, j)];
    }
    if wv.norm() == 0.0 {
        return f64::MAX;
    }
    let scale = wv.conj().inv();
    let mut wnorm2 = 0.0;
    for i in 0..n {
        left[(i, j)] *= scale;
        wnorm2 += left[(i, j)].norm_sqr();
    }
    wnorm2.sqrt()
}

/// The indices of the eigenvalues reported as modes: Im >= 0 (one of each conjugate pair).
fn selected_modes(values: &[c64]) -> Vec<usize> {
    (0..values.len()).filter(|&j| values[j].im >= 0.0).collect()
}

/// Frequency, damping and their per-rev forms from an exponent per second.
struct Modal {
    frequency_rad_s: f64,
    frequency_hz: f64,
    frequency_per_rev: f64,
    damping_per_s: f64,
    damping_per_rev: f64,
    damping_ratio: f64,
}

fn modal(exponent_per_s: c64, rotor_speed_rad_s: f64) -> Modal {
    let frequency_rad_s = exponent_per_s.im.abs();
    let damping_per_s = -exponent_per_s.re;
    let magnitude = exponent_per_s.norm();
    Modal {
        frequency_rad_s,
        frequency_hz: frequency_rad_s / std::f64::consts::TAU,
        frequency_per_rev: frequency_rad_s / rotor_speed_rad_s,
        damping_per_s,
        damping_per_rev: damping_per_s / rotor_speed_rad_s,
        damping_ratio: if magnitude > 0.0 {
            damping_per_s / magnitude
        } else {
            0.0
        },
    }
}

fn participation_of(v: faer::ColRef<'_, c64>) -> Vec<f64> {
    let total: f64 = v.iter().map(c64::norm_sqr).sum();
    v.iter()
        .map(|z| {
            if total > 0.0 {
                z.norm_sqr() / total
            } else {
                0.0
            }
        })
        .collect()
}

fn sort_modes_by_frequency<M>(modes: &mut [M], key: impl Fn(&M) -> (f64, f64)) {
    modes.sort_by(|a, b| {
        let (fa, da) = key(a);
        let (fb, db) = key(b);
        fa.total_cmp(&fb).then(da.total_cmp(&db))
    });
}

/// Floquet modes from the monodromy in `mono` (and its recorded trajectory, if any, for the
/// frequency resolution and the participation).
///
/// # Errors
/// Invalid options, size mismatch, or eigen-decomposition failure.
pub fn floquet_modes(
    mono: &MonodromyWorkspace,
    options: &FloquetOptions,
    ws: &mut FloquetWorkspace,
) -> Result<Vec<FloquetMode>, StabilityError> {
    options.validate()?;
    let n = ws.dim;
    if mono.dim() != n {
        return Err(StabilityError::DimensionMismatch {
            what: "Floquet workspace",
            expected: mono.dim(),
            found: n,
        });
    }
    ws.eigen(mono.monodromy())?;
    let period = mono.period();
    let rate = options.time_rate();
    let selected = selected_modes(&ws.values);
    // Principal exponents in the system's time unit. A multiplier below the smallest normal
    // number is clamped there: its damping is then a lower bound.
    let exponents: Vec<c64> = selected
        .iter()
        .map(|&j| {
            let lambda = ws.values[j];
            let modulus = lambda.norm().max(f64::MIN_POSITIVE);
            c64::new(modulus.ln() / period, lambda.im.atan2(lambda.re) / period)
        })
        .collect();
    let resolution = resolve_harmonics(
        mono.trajectory(),
        period,
        &selected,
        &exponents,
        options,
        ws,
    );
    let two_pi_over_t = std::f64::consts::TAU / period;
    let mut modes = Vec::with_capacity(selected.len());
    for (c, &j) in selected.iter().enumerate() {
        let eta = exponents[c];
        let (harmonic, share, participation) = match &resolution {
            Some(r) => (
                r.harmonic[c],
                r.share[c],
                (0..n).map(|i| r.participation[(i, c)]).collect(),
            ),
            None => (None, None, participation_of(ws.right.col(j))),
        };
        let mut eta = eta;
        let mut multiplier = ws.values[j];
        let mut harmonic = harmonic;
        let mut conjugate = false;
        let resolved_im = |eta: c64, m: Option<i64>| eta.im + m.unwrap_or(0) as f64 * two_pi_over_t;
        // Report the member of a conjugate pair whose resolved frequency is positive (for a
        // real multiplier, mirror the harmonic: p is then real and P_-m = conj(P_m)).
        if resolved_im(eta, harmonic) < 0.0 {
            if multiplier.im > 0.0 {
                conjugate = true;
                eta = eta.conj();
                multiplier = multiplier.conj();
                harmonic = harmonic.map(|m| -m);
            } else {
                let shift = (eta.im * period / std::f64::consts::PI).round() as i64;
                harmonic = harmonic.map(|m| -m - shift);
            }
        }
        let resolved = c64::new(eta.re, resolved_im(eta, harmonic));
        let resolved_s = resolved * rate;
        let m = modal(resolved_s, options.rotor_speed_rad_s);
        let eigenvector = ws
            .right
            .col(j)
            .iter()
            .map(|&z| if conjugate { z.conj() } else { z }.into())
            .collect();
        modes.push(FloquetMode {
            multiplier: multiplier.into(),
            exponent_principal_per_s: (eta * rate).into(),
            exponent_per_s: resolved_s.into(),
            frequency_rad_s: m.frequency_rad_s,
            frequency_hz: m.frequency_hz,
            frequency_per_rev: m.frequency_per_rev,
            damping_per_s: m.damping_per_s,
            damping_per_rev: m.damping_per_rev,
            damping_ratio: m.damping_ratio,
            dominant_harmonic: harmonic,
            harmonic_share: share,
            participation,
            eigenvector,
            eigenvalue_condition: ws.condition[j],
        });
    }
    sort_modes_by_frequency(&mut modes, |m| (m.frequency_rad_s, m.damping_per_s));
    Ok(modes)
}

struct Resolution {
    harmonic: Vec<Option<i64>>,
    share: Vec<Option<f64>>,
    participation: Mat<f64>,
}

/// Harmonic content of the periodic eigenvectors p_j(t_k) = exp(-eta_j t_k) Phi(t_k) v_j over
/// the recorded steps: the DFT P_m = sum_k p(t_k) exp(-i m 2 pi k / N) for |m| <= M, the
/// energy sum_i |P_m,i|^2 of each harmonic, and the time-averaged power per state.
fn resolve_harmonics(
    trajectory: &[Mat<f64>],
    period: f64,
    selected: &[usize],
    exponents: &[c64],
    options: &FloquetOptions,
    ws: &mut FloquetWorkspace,
) -> Option<Resolution> {
    if trajectory.len() < 2 {
        return None;
    }
    let n = ws.dim;
    let steps = trajectory.len() - 1;
    let max_m = options.max_harmonic.min((steps - 1) / 2);
    let harmonics = 2 * max_m + 1;
    let modes = selected.len();
    if ws.dft_re.len() < harmonics {
        ws.dft_re.resize_with(harmonics, || Mat::zeros(n, n));
        ws.dft_im.resize_with(harmonics, || Mat::zeros(n, n));
    }
    for (c, &j) in selected.iter().enumerate() {
        for i in 0..n {
            ws.v_re[(i, c)] = ws.right[(i, j)].re;
            ws.v_im[(i, c)] = ws.right[(i, j)].im;
        }
    }
    for m in 0..harmonics {
        ws.dft_re[m].as_mut().fill(0.0);
        ws.dft_im[m].as_mut().fill(0.0);
    }
    ws.power.as_mut().fill(0.0);
    let v_re = ws.v_re.as_ref().subcols(0, modes);
    let v_im = ws.v_im.as_ref().subcols(0, modes);
    for (k, phi) in trajectory[..steps].iter().enumerate() {
        let t = period * k as f64 / steps as f64;
        let mut y_re = ws.y_re.as_mut().subcols_mut(0, modes);
        matmul(
            y_re.as_mut(),
            Accum::Replace,
            phi.as_ref(),
            v_re,
            1.0,
            Par::Seq,
        );
        let mut y_im = ws.y_im.as_mut().subcols_mut(0, modes);
        matmul(
            y_im.as_mut(),
            Accum::Replace,
            phi.as_ref(),
            v_im,
            1.0,
            Par::Seq,
        );
        for (c, eta) in exponents.iter().enumerate() {
            // p = exp(-eta t) y
            let decay = (-eta.re * t).exp();
            let (sn, cs) = (eta.im * t).sin_cos();
            let (fr, fi) = (decay * cs, -decay * sn);
            let yr = ws.y_re.col_as_slice_mut(c);
            let yi = ws.y_im.col_as_slice_mut(c);
            let pw = ws.power.col_as_slice_mut(c);
            for i in 0..n {
                let (a, b) = (yr[i], yi[i]);
                yr[i] = fr * a - fi * b;
                yi[i] = fr * b + fi * a;
                pw[i] += yr[i] * yr[i] + yi[i] * yi[i];
            }
            for h in 0..harmonics {
                let m = h as i64 - max_m as i64;
                let phase = (m * k as i64).rem_euclid(steps as i64) as f64;
                let (s_th, c_th) = (std::f64::consts::TAU * phase / steps as f64).sin_cos();
                let pr = ws.dft_re[h].col_as_slice_mut(c);
                for i in 0..n {
                    pr[i] += c_th * yr[i] + s_th * yi[i];
                }
                let pi = ws.dft_im[h].col_as_slice_mut(c);
                for i in 0..n {
                    pi[i] += c_th * yi[i] - s_th * yr[i];
                }
            }
        }
    }
    let mut harmonic = Vec::with_capacity(modes);
    let mut share = Vec::with_capacity(modes);
    let mut participation = Mat::zeros(n, modes);
    for (c, eta) in exponents.iter().enumerate() {
        let total: f64 = ws.power.col_as_slice(c).iter().sum();
        if !(total.is_finite() && total > 0.0) {
            harmonic.push(None);
            share.push(None);
            let v = ws.right.col(selected[c]);
            for (i, p) in participation_of(v).into_iter().enumerate() {
                participation[(i, c)] = p;
            }
            continue;
        }
        for i in 0..n {
            participation[(i, c)] = ws.power[(i, c)] / total;
        }
        let mut best: Option<(i64, f64)> = None;
        for h in 0..harmonics {
            let m = h as i64 - max_m as i64;
            let re = ws.dft_re[h].col_as_slice(c);
            let im = ws.dft_im[h].col_as_slice(c);
            let energy: f64 = re.iter().zip(im).map(|(a, b)| a * a + b * b).sum();
            let freq = |m: i64| (eta.im + m as f64 * std::f64::consts::TAU / period).abs();
            best = match best {
                None => Some((m, energy)),
                Some((bm, be)) => {
                    // Ties (within round-off) go to the lower frequency.
                    let tie = (energy - be).abs() <= 1e-9 * be.max(energy);
                    if (!tie && energy > be) || (tie && freq(m) < freq(bm)) {
                        Some((m, energy.max(be)))
                    } else {
                        Some((bm, be))
                    }
                }
            };
        }
        let (m, energy) = best.unwrap_or((0, 0.0));
        harmonic.push(Some(m));
        // Parseval: mean |p|^2 = sum_m |P_m / N|^2, and `total` = N mean |p|^2.
        share.push(Some(energy / (steps as f64 * total)));
    }
    Some(Resolution {
        harmonic,
        share,
        participation,
    })
}

/// Integrates the monodromy of `system` and analyses it: the whole Floquet step of one point.
///
/// # Errors
/// Any error of [`monodromy`] or [`floquet_modes`].
pub fn analyze<S: PeriodicSystem + ?Sized>(
    system: &S,
    monodromy_options: &MonodromyOptions,
    options: &FloquetOptions,
    mono: &mut MonodromyWorkspace,
    ws: &mut FloquetWorkspace,
) -> Result<FloquetResult, StabilityError> {
    options.validate()?;
    let report = monodromy(system, monodromy_options, mono)?;
    let modes = floquet_modes(mono, options, ws)?;
    Ok(FloquetResult {
        period_s: system.period() / options.time_rate(),
        modes,
        monodromy: report,
    })
}

/// The constant-coefficient approximation: modes of x' = A_0 x with A_0 the period-averaged
/// state matrix (exact when A is constant, e.g. the MBC rotor in axial flow).
///
/// # Errors
/// Invalid options, size mismatch, or eigen-decomposition failure.
pub fn constant_coefficient_modes(
    average: MatRef<'_, f64>,
    options: &FloquetOptions,
    ws: &mut FloquetWorkspace,
) -> Result<Vec<ConstantCoefficientMode>, StabilityError> {
    options.validate()?;
    ws.eigen(average)?;
    let rate = options.time_rate();
    let mut modes: Vec<ConstantCoefficientMode> = selected_modes(&ws.values)
        .into_iter()
        .map(|j| {
            let lambda = ws.values[j] * rate;
            let m = modal(lambda, options.rotor_speed_rad_s);
            ConstantCoefficientMode {
                eigenvalue_per_s: lambda.into(),
                frequency_rad_s: m.frequency_rad_s,
                frequency_hz: m.frequency_hz,
                frequency_per_rev: m.frequency_per_rev,
                damping_per_s: m.damping_per_s,
                damping_per_rev: m.damping_per_rev,
                damping_ratio: m.damping_ratio,
                participation: participation_of(ws.right.col(j)),
                eigenvector: ws.right.col(j).iter().map(|&z| z.into()).collect(),
            }
        })
        .collect();
    sort_modes_by_frequency(&mut modes, |m| (m.frequency_rad_s, m.damping_per_s));
    Ok(modes)
}
