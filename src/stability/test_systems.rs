//! Canonical periodic systems with known answers, shared by tests, benchmarks and docs.
//!
//! | system | equation | known answer |
//! |---|---|---|
//! | [`Mathieu`] | x'' + c x' + (a - 2 q cos 2t) x = 0 | transition curves a_n(q), b_n(q): trace Phi(pi) = +-2 |
//! | [`Meissner`] | x'' + c x' + k(t) x = 0, k a square wave | Phi(T) = product of two 2x2 exponentials |
//! | [`FlapBlade`] | rigid flapping blade in forward flight with reversed flow | hover: -gamma/16 +- i sqrt(nu^2 - (gamma/16)^2) per rev |
//! | [`RotatingConjugation`] | A(t) = R(t) B R(t)^T | exponents eig(B - Omega J) |
//! | [`GroundResonance`] | rotor on an isotropic hub (Coleman) | constant coefficients in MBC; instability where regressing lag meets hub |
//! | [`RandomPeriodicSystem`] | dense A0 + A1 cos t + B1 sin t | sizes of real models, for benchmarks |

use faer::{Mat, MatMut, MatRef, c64};

use super::error::StabilityError;
use super::periodic::PeriodicSystem;

/// exp of a 2x2 real matrix in closed form: with tau = tr/2, N = M - tau I and
/// delta^2 = -det N, exp(M) = e^tau (cosh(delta) I + sinh(delta)/delta N) (delta^2 > 0),
/// e^tau (cos(w) I + sin(w)/w N) with w^2 = -delta^2 (delta^2 < 0); Taylor series near 0.
#[must_use]
pub fn exp_2x2(m: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let tau = 0.5 * (m[0][0] + m[1][1]);
    let n = [[m[0][0] - tau, m[0][1]], [m[1][0], m[1][1] - tau]];
    let delta2 = n[0][0] * n[0][0] + n[0][1] * n[1][0];
    let (c, s) = if delta2.abs() < 1e-8 {
        // cosh(d) = 1 + d^2/2 + d^4/24 + ..., sinh(d)/d = 1 + d^2/6 + d^4/120 + ...
        (
            1.0 + delta2 / 2.0 + delta2 * delta2 / 24.0,
            1.0 + delta2 / 6.0 + delta2 * delta2 / 120.0,
        )
    } else if delta2 > 0.0 {
        let d = delta2.sqrt();
        (d.cosh(), d.sinh() / d)
    } else {
        let w = (-delta2).sqrt();
        (w.cos(), w.sin() / w)
    };
    let e = tau.exp();
    [
        [e * (c + s * n[0][0]), e * s * n[0][1]],
        [e * s * n[1][0], e * (c + s * n[1][1])],
    ]
}

/// 2x2 product a b.
#[must_use]
pub fn mul_2x2(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// Writes the first-order form [[0, 1], [-k, -c]] of x'' + c x' + k x = 0.
fn oscillator(mut a: MatMut<'_, f64>, stiffness: f64, damping: f64) {
    a[(0, 0)] = 0.0;
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -stiffness;
    a[(1, 1)] = -damping;
}

/// The damped Mathieu equation x'' + c x' + (a - 2 q cos 2t) x = 0, state (x, x'), period pi.
///
/// With c = 0 the boundaries of the instability tongues are the characteristic values:
/// a = a_{2n}(q) (pi-periodic ce, multipliers +1, trace Phi(pi) = 2), a = b_{2n+2}(q) (pi-periodic
/// se, trace 2), a = a_{2n+1}(q), b_{2n+1}(q) (2 pi-periodic, trace -2). Liouville:
/// det Phi(pi) = exp(-c pi).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mathieu {
    /// Parameter a.
    pub a: f64,
    /// Parameter q.
    pub q: f64,
    /// Damping c.
    pub damping: f64,
}

impl PeriodicSystem for Mathieu {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        std::f64::consts::PI
    }
    fn state_matrix(&self, t: f64, a: MatMut<'_, f64>) {
        oscillator(a, self.a - 2.0 * self.q * (2.0 * t).cos(), self.damping);
    }
}

/// Meissner's equation x'' + c x' + k(t) x = 0 with the square-wave stiffness
/// k = `stiffness_first_half` on [0, T/2) and `stiffness_second_half` on [T/2, T); state (x, x').
///
/// Closed form: Phi(T) = exp(A_2 T/2) exp(A_1 T/2), A_i = [[0, 1], [-k_i, -c]]
/// ([`Meissner::exact_monodromy`], each factor by [`exp_2x2`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meissner {
    /// Stiffness on the first half period.
    pub stiffness_first_half: f64,
    /// Stiffness on the second half period.
    pub stiffness_second_half: f64,
    /// Damping c.
    pub damping: f64,
    /// Period T.
    pub period: f64,
}

impl Meissner {
    /// The closed-form monodromy matrix.
    #[must_use]
    pub fn exact_monodromy(&self) -> [[f64; 2]; 2] {
        let h = 0.5 * self.period;
        let first = exp_2x2([
            [0.0, h],
            [-self.stiffness_first_half * h, -self.damping * h],
        ]);
        let second = exp_2x2([
            [0.0, h],
            [-self.stiffness_second_half * h, -self.damping * h],
        ]);
        mul_2x2(second, first)
    }

    /// The stiffness at t: right limit, or left limit A(t-) when `left`.
    fn stiffness(&self, t: f64, left: bool) -> f64 {
        let phase = t.rem_euclid(self.period);
        let half = 0.5 * self.period;
        let in_first = if left {
            phase > 0.0 && phase <= half
        } else {
            phase < half
        };
        if in_first {
            self.stiffness_first_half
        } else {
            self.stiffness_second_half
        }
    }
}

impl PeriodicSystem for Meissner {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn state_matrix(&self, t: f64, a: MatMut<'_, f64>) {
        oscillator(a, self.stiffness(t, false), self.damping);
    }
    fn state_matrix_left(&self, t: f64, a: MatMut<'_, f64>) {
        oscillator(a, self.stiffness(t, true), self.damping);
    }
    fn is_continuous(&self) -> bool {
        false
    }
}

/// The centrally hinged rigid blade flapping in forward flight, reversed flow included.
///
/// Rotating flap frequency nu_beta [per rev], Lock number gamma, root cut-out r0, uniform
/// inflow lambda, advance ratio mu, collective theta0, pitch-flap coupling K_p
/// (theta = theta0 - K_p beta). Time psi (rad), radius r over R. Quasi-steady linear lift valid
/// in reversed flow: normal force per unit span ~ |u_T| (theta u_T - u_P), with
/// u_T = r + mu sin psi, u_P = lambda + r beta' + mu beta cos psi. Dividing the flap moment by
/// I_b Omega^2:
///
/// beta'' + C(psi) beta' + K(psi) beta = F(psi),
/// C(psi) = (gamma/2) int_{r0}^1 r^2 |u_T| dr,
/// K(psi) = nu_beta^2 + (gamma/2) mu cos psi int_{r0}^1 r |u_T| dr
///          + (gamma/2) K_p int_{r0}^1 r |u_T| u_T dr,
/// F(psi) = (gamma/2) int_{r0}^1 r |u_T| (theta0 u_T - lambda) dr.
///
/// The integrals are evaluated exactly as piecewise polynomials, split at r = -mu sin psi
/// where u_T = 0 (inside the blade when mu > r0: the reversed-flow region). State
/// (beta, beta'), period 2 pi. In hover with r0 = 0, K_p = 0: C = gamma/8, K = nu_beta^2, and the
/// eigenvalues are -gamma/16 +- i sqrt(nu_beta^2 - (gamma/16)^2) per rev.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlapBlade {
    /// Rotating flap frequency nu_beta [per rev] (1 for a centrally hinged blade without spring).
    pub flap_frequency_per_rev: f64,
    /// Lock number gamma.
    pub lock_number: f64,
    /// Root cut-out r0 (fraction of radius).
    pub root_cutout: f64,
    /// Uniform inflow ratio lambda.
    pub inflow_ratio: f64,
    /// Advance ratio mu.
    pub advance_ratio: f64,
    /// Collective pitch theta0 (rad).
    pub collective_rad: f64,
    /// Pitch-flap coupling K_p = tan(delta_3).
    pub pitch_flap_coupling: f64,
}

/// int_{r1}^{r2} r^n (r + a)^p dr for p in {1, 2}, by the binomial expansion.
fn span_polynomial(n: i32, p: i32, a: f64, r1: f64, r2: f64) -> f64 {
    let prim = |k: i32, coef: f64| {
        let e = n + k + 1;
        coef * (r2.powi(e) - r1.powi(e)) / f64::from(e)
    };
    match p {
        1 => prim(1, 1.0) + prim(0, a),
        _ => prim(2, 1.0) + prim(1, 2.0 * a) + prim(0, a * a),
    }
}

/// int_{r0}^{1} r^n sgn(u_T) u_T^p dr with u_T = r + a, split where u_T changes sign.
fn signed_span_integral(n: i32, p: i32, a: f64, r0: f64) -> f64 {
    let zero = -a;
    if zero <= r0 {
        span_polynomial(n, p, a, r0, 1.0)
    } else if zero >= 1.0 {
        -span_polynomial(n, p, a, r0, 1.0)
    } else {
        span_polynomial(n, p, a, zero, 1.0) - span_polynomial(n, p, a, r0, zero)
    }
}

impl FlapBlade {
    /// A blade in hover without cut-out or coupling.
    #[must_use]
    pub fn hover(flap_frequency_per_rev: f64, lock_number: f64) -> Self {
        Self {
            flap_frequency_per_rev,
            lock_number,
            root_cutout: 0.0,
            inflow_ratio: 0.0,
            advance_ratio: 0.0,
            collective_rad: 0.0,
            pitch_flap_coupling: 0.0,
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// Negative Lock number, advance ratio or flap frequency, cut-out outside [0, 1).
    pub fn validate(&self) -> Result<(), StabilityError> {
        let checks = [
            ("lock_number", self.lock_number, self.lock_number >= 0.0),
            (
                "advance_ratio",
                self.advance_ratio,
                self.advance_ratio >= 0.0,
            ),
            (
                "flap_frequency_per_rev",
                self.flap_frequency_per_rev,
                self.flap_frequency_per_rev >= 0.0,
            ),
            (
                "root_cutout",
                self.root_cutout,
                (0.0..1.0).contains(&self.root_cutout),
            ),
        ];
        for (name, value, ok) in checks {
            if !ok || !value.is_finite() {
                return Err(StabilityError::InvalidParameter {
                    name,
                    value,
                    reason: "outside its physical range",
                });
            }
        }
        Ok(())
    }

    /// Aerodynamic flap damping C(psi) = (gamma/2) int r^2 |u_T| dr.
    #[must_use]
    pub fn damping(&self, psi: f64) -> f64 {
        let a = self.advance_ratio * psi.sin();
        0.5 * self.lock_number * signed_span_integral(2, 1, a, self.root_cutout)
    }

    /// Flap stiffness K(psi) = nu^2 + (gamma/2) mu cos psi int r |u_T| dr
    /// + (gamma/2) K_p int r |u_T| u_T dr.
    #[must_use]
    pub fn stiffness(&self, psi: f64) -> f64 {
        let (s, c) = psi.sin_cos();
        let a = self.advance_ratio * s;
        let r0 = self.root_cutout;
        self.flap_frequency_per_rev.powi(2)
            + 0.5
                * self.lock_number
                * (self.advance_ratio * c * signed_span_integral(1, 1, a, r0)
                    + self.pitch_flap_coupling * signed_span_integral(1, 2, a, r0))
    }

    /// Flap forcing F(psi) = (gamma/2) int r |u_T| (theta0 u_T - lambda) dr.
    #[must_use]
    pub fn forcing(&self, psi: f64) -> f64 {
        let a = self.advance_ratio * psi.sin();
        let r0 = self.root_cutout;
        0.5 * self.lock_number
            * (self.collective_rad * signed_span_integral(1, 2, a, r0)
                - self.inflow_ratio * signed_span_integral(1, 1, a, r0))
    }

    /// The hover eigenvalue -gamma/16 + i sqrt(nu^2 - (gamma/16)^2) [per rev] (r0 = 0, K_p = 0;
    /// for gamma/16 > nu the square root is real and so are both eigenvalues).
    #[must_use]
    pub fn hover_eigenvalue_per_rev(flap_frequency_per_rev: f64, lock_number: f64) -> c64 {
        let sigma = lock_number / 16.0;
        let disc = flap_frequency_per_rev.powi(2) - sigma * sigma;
        if disc >= 0.0 {
            c64::new(-sigma, disc.sqrt())
        } else {
            c64::new(-sigma + (-disc).sqrt(), 0.0)
        }
    }
}

impl PeriodicSystem for FlapBlade {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        std::f64::consts::TAU
    }
    fn state_matrix(&self, psi: f64, a: MatMut<'_, f64>) {
        oscillator(a, self.stiffness(psi), self.damping(psi));
    }
}

/// A constant system seen in a rotating frame: A(t) = R(t) B R(t)^T with
/// R(t) = exp(Omega J t), J = blockdiag([[0, -1], [1, 0]], ...), dimension 2m.
///
/// Substituting x = R z gives z' = (B - Omega J) z, so Phi(t) = R(t) exp((B - Omega J) t), the
/// multipliers over T = 2 pi / Omega are exp(eig(B - Omega J) T) and the periodic eigenvector is
/// R(t) u (u an eigenvector of B - Omega J): harmonics +1 and -1 of p carry ||P+ u||^2 and
/// ||P- u||^2, P+- = (I -+ i J)/2, at frequencies Im(mu) +- Omega.
#[derive(Debug, Clone)]
pub struct RotatingConjugation {
    b: Mat<f64>,
    rotation_rate: f64,
}

impl RotatingConjugation {
    /// The system for a constant B (even dimension) and rotation rate Omega.
    ///
    /// # Errors
    /// If B is not square of even dimension or Omega is not positive.
    pub fn new(b: MatRef<'_, f64>, rotation_rate: f64) -> Result<Self, StabilityError> {
        if b.nrows() != b.ncols() || b.nrows() % 2 != 0 {
            return Err(StabilityError::DimensionMismatch {
                what: "rotating conjugation B (square, even)",
                expected: b.nrows() + b.nrows() % 2,
                found: b.ncols(),
            });
        }
        if !(rotation_rate.is_finite() && rotation_rate > 0.0) {
            return Err(StabilityError::InvalidParameter {
                name: "rotation_rate",
                value: rotation_rate,
                reason: "must be positive",
            });
        }
        Ok(Self {
            b: b.to_owned(),
            rotation_rate,
        })
    }

    /// B - Omega J, whose eigenvalues are the Floquet exponents.
    #[must_use]
    pub fn exponent_matrix(&self) -> Mat<f64> {
        let mut m = self.b.clone();
        for k in 0..m.nrows() / 2 {
            m[(2 * k, 2 * k + 1)] += self.rotation_rate;
            m[(2 * k + 1, 2 * k)] -= self.rotation_rate;
        }
        m
    }
}

impl PeriodicSystem for RotatingConjugation {
    fn dim(&self) -> usize {
        self.b.nrows()
    }
    fn period(&self) -> f64 {
        std::f64::consts::TAU / self.rotation_rate
    }
    fn state_matrix(&self, t: f64, mut a: MatMut<'_, f64>) {
        let (s, c) = (self.rotation_rate * t).sin_cos();
        let r = [[c, -s], [s, c]];
        let blocks = self.b.nrows() / 2;
        for bi in 0..blocks {
            for bj in 0..blocks {
                let blk = [
                    [self.b[(2 * bi, 2 * bj)], self.b[(2 * bi, 2 * bj + 1)]],
                    [
                        self.b[(2 * bi + 1, 2 * bj)],
                        self.b[(2 * bi + 1, 2 * bj + 1)],
                    ],
                ];
                let rt = [[r[0][0], r[1][0]], [r[0][1], r[1][1]]];
                let out = mul_2x2(mul_2x2(r, blk), rt);
                for (i, row) in out.iter().enumerate() {
                    for (j, v) in row.iter().enumerate() {
                        a[(2 * bi + i, 2 * bj + j)] = *v;
                    }
                }
            }
        }
    }
}

/// Ground resonance of an N_b-bladed rotor with lag hinges on an isotropic elastic hub
/// (Coleman and Feingold), time in seconds, rotor speed Omega.
///
/// Coordinates q = (x, y, zeta_0 .. zeta_{N-1}): hub displacements in the fixed frame, lag
/// angles (positive against rotation) in the rotating frame, psi_i = Omega t + 2 pi i / N.
/// With hub mass M (blades included), hub stiffness K_h and damping C_h, blade first moment S
/// and inertia I about the hinge, hinge offset e, lag spring K_zeta and damper C_zeta, Lagrange's
/// equations linearized about zero give
///
/// M x'' + C_h x' + K_h x + S sum_i d^2/dt^2 (zeta_i sin psi_i) = 0,
/// M y'' + C_h y' + K_h y - S sum_i d^2/dt^2 (zeta_i cos psi_i) = 0,
/// I zeta_i'' + C_zeta zeta_i' + K* zeta_i + S (x'' sin psi_i - y'' cos psi_i) = 0,
///
/// K* = K_zeta + e S Omega^2 (rotating lag frequency sqrt(K*/I)). In multi-blade coordinates
/// (N >= 3) the hub couples only to zeta_1c, zeta_1s and the equations have constant
/// coefficients ([`GroundResonance::fixed_frame_matrices`]); undamped, the system is unstable
/// where the regressing lag frequency Omega - sqrt(K*/I) is close to the hub frequency
/// sqrt(K_h/M). The complex reduction z = x + i y, w = zeta_1s - i zeta_1c gives the
/// characteristic equation (M s^2 + C_h s + K_h)(I (s - i Omega)^2 + C_zeta (s - i Omega) + K*)
/// - (N S^2 / 2) s^4 = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundResonance {
    /// Number of blades N.
    pub n_blades: usize,
    /// Hub mass including the blades M (kg).
    pub hub_mass_kg: f64,
    /// Hub stiffness K_h [N/m].
    pub hub_stiffness_n_m: f64,
    /// Hub damping C_h [N s/m].
    pub hub_damping_n_s_m: f64,
    /// Blade first moment about the lag hinge S [kg m].
    pub blade_first_moment_kg_m: f64,
    /// Blade inertia about the lag hinge I [kg m^2].
    pub blade_inertia_kg_m2: f64,
    /// Lag hinge offset e (m).
    pub hinge_offset_m: f64,
    /// Lag spring K_zeta [N m/rad].
    pub lag_stiffness_n_m_rad: f64,
    /// Lag damper C_zeta [N m s/rad].
    pub lag_damping_n_m_s_rad: f64,
    /// Rotor speed Omega [rad/s].
    pub rotor_speed_rad_s: f64,
}

impl GroundResonance {
    /// Number of second-order coordinates N + 2.
    #[must_use]
    pub fn coordinates(&self) -> usize {
        self.n_blades + 2
    }

    /// K* = K_zeta + e S Omega^2.
    #[must_use]
    pub fn lag_stiffness_total(&self) -> f64 {
        self.lag_stiffness_n_m_rad
            + self.hinge_offset_m * self.blade_first_moment_kg_m * self.rotor_speed_rad_s.powi(2)
    }

    fn blade_angle(&self, psi: f64, i: usize) -> (f64, f64) {
        (psi + std::f64::consts::TAU * i as f64 / self.n_blades as f64).sin_cos()
    }

    /// Rotating-frame mass, damping and stiffness at azimuth psi = Omega t, written into
    /// caller-owned (N + 2) x (N + 2) matrices.
    pub fn rotating_matrices(
        &self,
        psi: f64,
        mut m: MatMut<'_, f64>,
        mut c: MatMut<'_, f64>,
        mut k: MatMut<'_, f64>,
    ) {
        let n = self.coordinates();
        for j in 0..n {
            for i in 0..n {
                m[(i, j)] = self.mass_entry(psi, i, j);
                c[(i, j)] = self.damping_entry(psi, i, j);
                k[(i, j)] = self.stiffness_entry(psi, i, j);
            }
        }
    }

    fn mass_entry(&self, psi: f64, i: usize, j: usize) -> f64 {
        let s = self.blade_first_moment_kg_m;
        match (i, j) {
            (0, 0) | (1, 1) => self.hub_mass_kg,
            (0, 1) | (1, 0) => 0.0,
            (0, b) | (b, 0) => s * self.blade_angle(psi, b - 2).0,
            (1, b) | (b, 1) => -s * self.blade_angle(psi, b - 2).1,
            (a, b) if a == b => self.blade_inertia_kg_m2,
            _ => 0.0,
        }
    }

    fn damping_entry(&self, psi: f64, i: usize, j: usize) -> f64 {
        let s = self.blade_first_moment_kg_m;
        let w = self.rotor_speed_rad_s;
        match (i, j) {
            (0, 0) | (1, 1) => self.hub_damping_n_s_m,
            (0, 1) | (1, 0) | (2.., 0 | 1) => 0.0,
            (0, b) => 2.0 * w * s * self.blade_angle(psi, b - 2).1,
            (1, b) => 2.0 * w * s * self.blade_angle(psi, b - 2).0,
            (a, b) if a == b => self.lag_damping_n_m_s_rad,
            _ => 0.0,
        }
    }

    fn stiffness_entry(&self, psi: f64, i: usize, j: usize) -> f64 {
        let s = self.blade_first_moment_kg_m;
        let w2 = self.rotor_speed_rad_s.powi(2);
        match (i, j) {
            (0, 0) | (1, 1) => self.hub_stiffness_n_m,
            (0, 1) | (1, 0) | (2.., 0 | 1) => 0.0,
            (0, b) => -w2 * s * self.blade_angle(psi, b - 2).0,
            (1, b) => w2 * s * self.blade_angle(psi, b - 2).1,
            (a, b) if a == b => self.lag_stiffness_total(),
            _ => 0.0,
        }
    }

    /// Entry (i, j) of the inverse rotating mass matrix, in closed form: with
    /// M = [[M I2, S G^T], [S G, I I_N]], G_i = (sin psi_i, -cos psi_i) and the 2x2 Schur
    /// complement Sc = M I2 - (S^2 / I) G^T G, the inverse is [[Sc^-1, -(S/I) Sc^-1 G^T],
    /// [-(S/I) G Sc^-1, I_N / I + (S/I)^2 G Sc^-1 G^T]].
    fn inverse_mass_entry(&self, psi: f64, schur_inv: [[f64; 2]; 2], i: usize, j: usize) -> f64 {
        let ratio = self.blade_first_moment_kg_m / self.blade_inertia_kg_m2;
        let g = |b: usize| {
            let (s, c) = self.blade_angle(psi, b - 2);
            [s, -c]
        };
        match (i, j) {
            (0 | 1, 0 | 1) => schur_inv[i][j],
            (0 | 1, b) => {
                let gb = g(b);
                -ratio * (schur_inv[i][0] * gb[0] + schur_inv[i][1] * gb[1])
            }
            (a, 0 | 1) => {
                let ga = g(a);
                -ratio * (ga[0] * schur_inv[0][j] + ga[1] * schur_inv[1][j])
            }
            (a, b) => {
                let (ga, gb) = (g(a), g(b));
                let mut v = 0.0;
                for p in 0..2 {
                    for q in 0..2 {
                        v += ga[p] * schur_inv[p][q] * gb[q];
                    }
                }
                ratio * ratio * v
                    + if a == b {
                        1.0 / self.blade_inertia_kg_m2
                    } else {
                        0.0
                    }
            }
        }
    }

    fn schur_inverse(&self, psi: f64) -> [[f64; 2]; 2] {
        let coupling = self.blade_first_moment_kg_m.powi(2) / self.blade_inertia_kg_m2;
        let mut gtg = [[0.0; 2]; 2];
        for b in 0..self.n_blades {
            let (s, c) = self.blade_angle(psi, b);
            let g = [s, -c];
            for p in 0..2 {
                for q in 0..2 {
                    gtg[p][q] += g[p] * g[q];
                }
            }
        }
        let sc = [
            [
                self.hub_mass_kg - coupling * gtg[0][0],
                -coupling * gtg[0][1],
            ],
            [
                -coupling * gtg[1][0],
                self.hub_mass_kg - coupling * gtg[1][1],
            ],
        ];
        let det = sc[0][0] * sc[1][1] - sc[0][1] * sc[1][0];
        [
            [sc[1][1] / det, -sc[0][1] / det],
            [-sc[1][0] / det, sc[0][0] / det],
        ]
    }

    /// The rotating-frame system as a periodic first-order system in seconds, state (q, q'),
    /// period 2 pi / Omega.
    #[must_use]
    pub fn rotating_system(&self) -> GroundResonanceRotating {
        GroundResonanceRotating { rotor: *self }
    }

    /// Fixed-frame (multi-blade) mass, damping and stiffness for N >= 3, coordinates
    /// (x, y, zeta_0, zeta_1c, zeta_1s, ..., zeta_nc, zeta_ns[, zeta_d]), written from the
    /// closed-form MBC equations:
    ///
    /// M x'' + C_h x' + K_h x + (N S / 2) zeta_1s'' = 0,
    /// M y'' + C_h y' + K_h y - (N S / 2) zeta_1c'' = 0,
    /// I (zeta_nc'' + 2 n Omega zeta_ns' - n^2 Omega^2 zeta_nc) + C_zeta (zeta_nc' + n Omega zeta_ns)
    ///     + K* zeta_nc [- S y'' if n = 1] = 0,
    /// I (zeta_ns'' - 2 n Omega zeta_nc' - n^2 Omega^2 zeta_ns) + C_zeta (zeta_ns' - n Omega zeta_nc)
    ///     + K* zeta_ns [+ S x'' if n = 1] = 0,
    /// I zeta'' + C_zeta zeta' + K* zeta = 0 for zeta_0 and zeta_d.
    ///
    /// # Errors
    /// For N < 3 (the two-bladed rotor stays periodic in MBC).
    pub fn fixed_frame_matrices(&self) -> Result<[Mat<f64>; 3], StabilityError> {
        let nb = self.n_blades;
        if nb < 3 {
            return Err(StabilityError::InvalidParameter {
                name: "n_blades",
                value: nb as f64,
                reason: "constant-coefficient MBC ground resonance needs N >= 3",
            });
        }
        let n = self.coordinates();
        let (mut m, mut c, mut k) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
        let inertia = self.blade_inertia_kg_m2;
        let lag_c = self.lag_damping_n_m_s_rad;
        let kstar = self.lag_stiffness_total();
        let w = self.rotor_speed_rad_s;
        for hub in 0..2 {
            m[(hub, hub)] = self.hub_mass_kg;
            c[(hub, hub)] = self.hub_damping_n_s_m;
            k[(hub, hub)] = self.hub_stiffness_n_m;
        }
        let half_ns = 0.5 * nb as f64 * self.blade_first_moment_kg_m;
        // zeta_0 at index 2, zeta_1c at 3, zeta_1s at 4.
        m[(0, 4)] = half_ns;
        m[(1, 3)] = -half_ns;
        m[(3, 1)] = -self.blade_first_moment_kg_m;
        m[(4, 0)] = self.blade_first_moment_kg_m;
        for idx in 2..n {
            m[(idx, idx)] = inertia;
            c[(idx, idx)] = lag_c;
            k[(idx, idx)] = kstar;
        }
        let cyclic = (nb - 1) / 2;
        for harmonic in 1..=cyclic {
            let (ic, is) = (1 + 2 * harmonic, 2 + 2 * harmonic);
            let nw = harmonic as f64 * w;
            c[(ic, is)] = 2.0 * inertia * nw;
            c[(is, ic)] = -2.0 * inertia * nw;
            k[(ic, ic)] = kstar - inertia * nw * nw;
            k[(is, is)] = kstar - inertia * nw * nw;
            k[(ic, is)] = lag_c * nw;
            k[(is, ic)] = -lag_c * nw;
        }
        Ok([m, c, k])
    }

    /// First-order state matrix [[0, I], [-M^-1 K, -M^-1 C]] of the fixed-frame equations.
    ///
    /// # Errors
    /// As [`GroundResonance::fixed_frame_matrices`], or a singular mass matrix.
    pub fn fixed_frame_state_matrix(&self) -> Result<Mat<f64>, StabilityError> {
        let [m, c, k] = self.fixed_frame_matrices()?;
        second_order_to_first(m.as_ref(), c.as_ref(), k.as_ref())
    }
}

/// [[0, I], [-M^-1 K, -M^-1 C]] for M q'' + C q' + K q = 0 (allocating; for setup and tests).
///
/// # Errors
/// If the sizes differ or M is singular.
pub fn second_order_to_first(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Mat<f64>, StabilityError> {
    let n = m.nrows();
    for (what, x) in [("mass", m), ("damping", c), ("stiffness", k)] {
        if x.nrows() != n || x.ncols() != n {
            return Err(StabilityError::DimensionMismatch {
                what,
                expected: n,
                found: x.ncols(),
            });
        }
    }
    let lu = m.partial_piv_lu();
    let mut rhs = Mat::zeros(n, 2 * n);
    rhs.as_mut().subcols_mut(0, n).copy_from(k);
    rhs.as_mut().subcols_mut(n, n).copy_from(c);
    let sol = faer::linalg::solvers::Solve::solve(&lu, rhs.as_ref());
    if !sol.as_ref().is_all_finite() {
        return Err(StabilityError::Singular("mass matrix"));
    }
    let mut a = Mat::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..2 * n {
            a[(n + i, j)] = -sol[(i, j)];
        }
    }
    Ok(a)
}

/// The rotating-frame ground-resonance system (see [`GroundResonance`]), state (q, q') with
/// q = (x, y, zeta_0 .. zeta_{N-1}), time in seconds, period 2 pi / Omega. Evaluated without
/// allocation through the closed-form inverse mass matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundResonanceRotating {
    /// The rotor and hub.
    pub rotor: GroundResonance,
}

impl PeriodicSystem for GroundResonanceRotating {
    fn dim(&self) -> usize {
        2 * self.rotor.coordinates()
    }
    fn period(&self) -> f64 {
        std::f64::consts::TAU / self.rotor.rotor_speed_rad_s
    }
    fn state_matrix(&self, t: f64, mut a: MatMut<'_, f64>) {
        let r = &self.rotor;
        let n = r.coordinates();
        let psi = r.rotor_speed_rad_s * t;
        let schur_inv = r.schur_inverse(psi);
        a.fill(0.0);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        for i in 0..n {
            for j in 0..n {
                let mut mk = 0.0;
                let mut mc = 0.0;
                for l in 0..n {
                    let inv = r.inverse_mass_entry(psi, schur_inv, i, l);
                    mk += inv * r.stiffness_entry(psi, l, j);
                    mc += inv * r.damping_entry(psi, l, j);
                }
                a[(n + i, j)] = -mk;
                a[(n + i, n + j)] = -mc;
            }
        }
    }
}

/// A dense random periodic system A(t) = A0 + A1 cos t + B1 sin t, period 2 pi, for benchmarks
/// at the sizes of real models (33 and 87 states). G0, G1, G2 have independent entries of
/// variance 1/n (so their spectra fill roughly the unit disc) from a fixed-seed generator;
/// A0 = G0 - shift I, A1 = G1 / 2, B1 = G2 / 2. A shift of 2 gives a stable system, a shift of
/// 0 an unstable one (spectral abscissa of A0 near +1), for typical seeds.
#[derive(Debug, Clone)]
pub struct RandomPeriodicSystem {
    mean: Mat<f64>,
    cosine: Mat<f64>,
    sine: Mat<f64>,
}

/// SplitMix64 step and a standard normal by Box-Muller.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1_u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

impl RandomPeriodicSystem {
    /// The system of `dim` states from `seed`, with A0 = G0 - shift I.
    #[must_use]
    pub fn new(dim: usize, seed: u64, shift: f64) -> Self {
        let mut rng = Rng(seed);
        let scale = 1.0 / (dim.max(1) as f64).sqrt();
        let mut draw = |factor: f64| Mat::from_fn(dim, dim, |_, _| factor * scale * rng.normal());
        let mut mean = draw(1.0);
        let cosine = draw(0.5);
        let sine = draw(0.5);
        for i in 0..dim {
            mean[(i, i)] -= shift;
        }
        Self { mean, cosine, sine }
    }

    /// The period average A0.
    #[must_use]
    pub fn average(&self) -> MatRef<'_, f64> {
        self.mean.as_ref()
    }
}

impl PeriodicSystem for RandomPeriodicSystem {
    fn dim(&self) -> usize {
        self.mean.nrows()
    }
    fn period(&self) -> f64 {
        std::f64::consts::TAU
    }
    fn state_matrix(&self, t: f64, a: MatMut<'_, f64>) {
        let (s, c) = t.sin_cos();
        faer::zip!(
            a,
            self.mean.as_ref(),
            self.cosine.as_ref(),
            self.sine.as_ref()
        )
        .for_each(|faer::unzip!(a, m, x, y)| *a = *m + c * *x + s * *y);
    }
}
