//! Blades given as distributions over r/R: mass per length and flap and lag bending stiffness.
//!
//! The rigid-blade model of the residual needs three things from a real blade:
//! - its mass moments about the hinge (`int m ds`, `int m s ds`, `int m s^2 ds`, with them the
//!   flap inertia `I_b` and first moment `S_b`), by quadrature of the table. The table is
//!   linear between stations and the integrands are polynomials of degree <= 3 there, so a
//!   2-point Gauss-Legendre rule per table segment is exact;
//! - the rotating frequencies of the blade's first flap and lag bending modes, from a
//!   finite-element model of the rotating beam (below);
//! - the hinge springs that make the rigid blade, with the model's hinge offset and the
//!   table's mass moments, rotate at those frequencies (the *equivalent hinge springs*).
//!
//! # Rotating beam (Euler-Bernoulli, Hermite cubic elements)
//! Bending deflection `w(x)` of a blade along `x` (distance from the rotation axis), root at the
//! first table station, free at the tip `R`. Energies per unit length: kinetic `m w_t^2 / 2`,
//! strain `EI w''^2 / 2`, and the centrifugal tension `T(x) = Omega^2 int_x^R m(s) s ds` doing
//! work `T w'^2 / 2` (the stiffening term). In the lag (in-plane) direction the centrifugal
//! force also has a component `-m Omega^2 v` along the deflection, which softens by
//! `Omega^2 int m v^2`: `K_lag = K_EI + K_T - Omega^2 M`. For a uniform blade with equal flap
//! and lag stiffness this gives `omega_lag^2 = omega_flap^2 - Omega^2` exactly.
//!
//! Each table segment is divided into `elements_per_segment` equal elements (so properties are
//! linear inside every element). Element matrices with the Hermite cubics
//! `N = [1 - 3 xi^2 + 2 xi^3, h (xi - 2 xi^2 + xi^3), 3 xi^2 - 2 xi^3, h (xi^3 - xi^2)]`,
//! integrated by 4-point Gauss-Legendre, which is exact for these integrands (degree <= 7:
//! `m N N^T` is linear times sextic, `T N' N'^T` cubic times quartic). Consistent mass.
//! Root conditions: clamped (`w = w' = 0`, a hingeless or gimballed blade's flexure) or hinged
//! with a rotational spring (`w = 0`). The generalized eigenproblem `K x = omega^2 M x` is
//! solved by Cholesky reduction and nalgebra's symmetric eigensolver.
//!
//! Convergence: the frequency error of Hermite consistent-mass elements falls as `h^4` (an
//! upper bound by Rayleigh-Ritz); `tests/blade_distribution.rs` measures it.
//!
//! # Equivalent hinge springs
//! A rigid blade on a hinge at `e` (m) with mass moments `S`, `I` about the hinge and a hinge
//! spring `K` has, rotating at `Omega`:
//! - flap: `I beta'' + (Omega^2 (I + e S) + K) beta = 0`, `nu_beta^2 = 1 + e S / I + K / (I Omega^2)`;
//! - lag: `I xi'' + (Omega^2 e S + K) xi = 0`, `nu_xi^2 = e S / I + K / (I Omega^2)`.
//!
//! So the spring that reproduces a rotating frequency `nu` (per rev) is
//! `K_beta = I Omega^2 (nu^2 - 1) - e S Omega^2` and `K_xi = I Omega^2 nu^2 - e S Omega^2`.

use crate::model::piecewise;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::input::Validator;
use super::quadrature::{gauss_legendre_unit, hermite};
use super::units::DeckUnits;

/// `[rotor.blade_table]`: blade properties at stations over r/R, in the table's `units`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeTableSpec {
    /// Units of the values: `"si"` (kg/m, N m^2) or `"ft_slug_lb"` (slug/ft, lb ft^2).
    #[serde(default)]
    pub units: DeckUnits,
    /// Stations r/R, strictly increasing, the last one 1. The first is the blade root (the
    /// clamp of the bending model).
    pub r_over_r: Vec<f64>,
    /// Mass per unit length at the stations (kg/m or slug/ft).
    pub mass_per_length: Vec<f64>,
    /// Flapwise (out-of-plane) bending stiffness EI at the stations (N m^2 or lb ft^2).
    pub flap_stiffness: Vec<f64>,
    /// Chordwise (in-plane, lag) bending stiffness EI at the stations (N m^2 or lb ft^2).
    pub lag_stiffness: Vec<f64>,
    /// Elements per table segment of the rotating-beam model (default 2).
    #[serde(default = "default_elements_per_segment")]
    pub elements_per_segment: usize,
    /// Blade pitch at the collective reference station (deg) at which the structural modes
    /// are computed (default 0): outboard of the pitch bearing the sections are pitched by
    /// this plus the rotor's linear twist, which couples flap and lag bending
    /// ([`BladeDistribution::coupled_modes`]). Airplane-mode collectives are 40-55 deg.
    #[serde(default)]
    pub structural_collective_deg: f64,
    /// Factor on the flap (flapwise) stiffness of every station (default 1): a study knob, e.g.
    /// a nearly rigid blade for a build-up.
    #[serde(default = "default_scale")]
    pub flap_stiffness_scale: f64,
    /// Factor on the lag (chordwise) stiffness of every station (default 1).
    #[serde(default = "default_scale")]
    pub lag_stiffness_scale: f64,
    /// Pitch bearing station r/R (default: the first station); inboard of it (the yoke) the
    /// sections do not pitch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_bearing_r_over_r: Option<f64>,
    /// Evaluate the equivalent springs in the residual at the blade's commanded pitch (the
    /// trimmed collective plus cyclic at the collective reference station) instead of once at
    /// `structural_collective_deg` (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub springs_at_blade_pitch: bool,
    /// Elastic flap-lag coupling: the rigid blade gets the full 2 x 2 hinge-spring matrix
    /// (with the flap-lag cross stiffness) whose two rotating modes are the cantilever's first
    /// two coupled modes, frequencies and flap-lag mix, instead of two diagonal springs that
    /// reproduce the frequencies only (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub flap_lag_coupling: bool,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_false(b: &bool) -> bool {
    !*b
}

fn default_elements_per_segment() -> usize {
    2
}

fn default_scale() -> f64 {
    1.0
}

impl BladeTableSpec {
    /// Validates the table; issues name `prefix.<key>`.
    pub fn validate(&self, v: &mut Validator, prefix: &str) {
        let n = self.r_over_r.len();
        if n < 2 {
            v.issue(
                &format!("{prefix}.r_over_r"),
                format!("{:?}", self.r_over_r),
                "needs at least two stations",
            );
            return;
        }
        for (i, r) in self.r_over_r.iter().enumerate() {
            v.in_range(&format!("{prefix}.r_over_r[{i}]"), *r, 0.0, 1.0);
        }
        if let Some(i) = self.r_over_r.windows(2).position(|w| w[1] <= w[0]) {
            v.issue(
                &format!("{prefix}.r_over_r[{}]", i + 1),
                self.r_over_r[i + 1],
                format!(
                    "stations must increase strictly (previous {})",
                    self.r_over_r[i]
                ),
            );
        }
        let last = self.r_over_r[n - 1];
        if (last - 1.0).abs() > 1e-9 {
            v.issue(
                &format!("{prefix}.r_over_r[{}]", n - 1),
                last,
                "the last station must be the tip, 1.0",
            );
        }
        for (key, values, positive) in [
            ("mass_per_length", &self.mass_per_length, false),
            ("flap_stiffness", &self.flap_stiffness, true),
            ("lag_stiffness", &self.lag_stiffness, true),
        ] {
            if values.len() != n {
                v.issue(
                    &format!("{prefix}.{key}"),
                    format!("{} values", values.len()),
                    format!("needs one value per station ({n} stations in r_over_r)"),
                );
                continue;
            }
            for (i, x) in values.iter().enumerate() {
                let k = format!("{prefix}.{key}[{i}]");
                if positive {
                    v.positive(&k, *x);
                } else {
                    v.non_negative(&k, *x);
                }
            }
        }
        if self.mass_per_length.iter().all(|m| *m == 0.0) {
            v.issue(
                &format!("{prefix}.mass_per_length"),
                "all zero",
                "the blade needs mass",
            );
        }
        v.in_range(
            &format!("{prefix}.structural_collective_deg"),
            self.structural_collective_deg,
            -90.0,
            90.0,
        );
        v.in_range(
            &format!("{prefix}.flap_stiffness_scale"),
            self.flap_stiffness_scale,
            1e-3,
            1e3,
        );
        v.in_range(
            &format!("{prefix}.lag_stiffness_scale"),
            self.lag_stiffness_scale,
            1e-3,
            1e3,
        );
        if let Some(b) = self.pitch_bearing_r_over_r {
            v.in_range(&format!("{prefix}.pitch_bearing_r_over_r"), b, 0.0, 1.0);
        }
        if !(1..=50).contains(&self.elements_per_segment) {
            v.issue(
                &format!("{prefix}.elements_per_segment"),
                self.elements_per_segment,
                "must be between 1 and 50",
            );
        }
    }

    /// Does the residual take its springs from [`PitchedSprings`] (pitch-dependent or coupled)?
    #[must_use]
    pub fn uses_pitched_springs(&self) -> bool {
        self.springs_at_blade_pitch || self.flap_lag_coupling
    }

    /// The springs of this table's blade as a function of the collective
    /// ([`BladeDistribution::pitched_springs`]); arguments as for [`Self::equivalent_hinges`].
    pub fn pitched_springs(
        &self,
        radius_m: f64,
        omega_rad_s: f64,
        twist_deg: f64,
        reference_r_over_r: f64,
        flap_hinge_m: f64,
        lag_hinge_m: f64,
    ) -> Result<PitchedSprings, BladeError> {
        let blade = self.to_distribution(radius_m);
        let bearing = self.pitch_bearing_m(radius_m);
        blade.pitched_springs(omega_rad_s, flap_hinge_m, lag_hinge_m, bearing, |x| {
            (twist_deg * (x / radius_m - reference_r_over_r)).to_radians()
        })
    }

    /// The pitch bearing's radius (m): `pitch_bearing_r_over_r`, else the table's first station.
    fn pitch_bearing_m(&self, radius_m: f64) -> f64 {
        self.pitch_bearing_r_over_r.unwrap_or(self.r_over_r[0]) * radius_m
    }

    /// The distribution in SI units for a rotor of radius `radius_m` (the table must be valid).
    #[must_use]
    pub fn to_distribution(&self, radius_m: f64) -> BladeDistribution {
        let u = self.units;
        BladeDistribution {
            stations_m: self.r_over_r.iter().map(|r| r * radius_m).collect(),
            mass_per_length_kg_m: self
                .mass_per_length
                .iter()
                .map(|m| m * u.mass_per_length())
                .collect(),
            flap_stiffness_n_m2: self
                .flap_stiffness
                .iter()
                .map(|e| e * u.bending_stiffness() * self.flap_stiffness_scale)
                .collect(),
            lag_stiffness_n_m2: self
                .lag_stiffness
                .iter()
                .map(|e| e * u.bending_stiffness() * self.lag_stiffness_scale)
                .collect(),
            elements_per_segment: self.elements_per_segment,
        }
    }

    /// The equivalent hinges of this table's blade for a rotor of radius `radius_m` at
    /// `omega_rad_s` with linear twist `twist_deg` (root to tip) about the collective reference
    /// station `reference_r_over_r`, hinges at `flap_hinge_m`, `lag_hinge_m`.
    pub fn equivalent_hinges(
        &self,
        radius_m: f64,
        omega_rad_s: f64,
        twist_deg: f64,
        reference_r_over_r: f64,
        flap_hinge_m: f64,
        lag_hinge_m: f64,
    ) -> Result<EquivalentHinges, BladeError> {
        let blade = self.to_distribution(radius_m);
        let bearing = self.pitch_bearing_m(radius_m);
        let collective = self.structural_collective_deg;
        blade.equivalent_hinges(omega_rad_s, flap_hinge_m, lag_hinge_m, bearing, |x| {
            (collective + twist_deg * (x / radius_m - reference_r_over_r)).to_radians()
        })
    }
}

/// A blade's properties along the radius, SI, linear between stations.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeDistribution {
    /// Radial stations from the rotation axis (m), strictly increasing; the last is the tip.
    pub stations_m: Vec<f64>,
    /// Mass per unit length (kg/m).
    pub mass_per_length_kg_m: Vec<f64>,
    /// Flapwise bending stiffness (N m^2).
    pub flap_stiffness_n_m2: Vec<f64>,
    /// Chordwise bending stiffness (N m^2).
    pub lag_stiffness_n_m2: Vec<f64>,
    /// Elements per table segment of the rotating-beam model.
    pub elements_per_segment: usize,
}

/// Bending plane of a rotating-beam mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BendingPlane {
    /// Out of the rotor plane (flap): centrifugal stiffening only.
    Flap,
    /// In the rotor plane (lag): stiffening minus the in-plane softening `Omega^2 M`.
    Lag,
}

/// Root condition of the rotating-beam model, at the first table station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BladeRoot {
    /// Cantilever: deflection and slope held (hingeless blade, gimballed blade's flexure).
    Clamped,
    /// Hinge with a rotational spring (N m/rad): deflection held, slope free.
    Hinged {
        /// Root spring (N m/rad); 0 is a free hinge.
        spring_n_m_per_rad: f64,
    },
}

/// Numerical failures of the rotating-beam model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BladeError {
    /// The shifted stiffness `K + sigma M` is not positive definite (a massless or
    /// stiffness-free segment).
    #[error("blade matrices are not positive definite (is some segment massless?)")]
    MassNotPositiveDefinite,
    /// A mode has a negative squared frequency (the in-plane blade is unstable at this speed).
    #[error("blade {plane:?} mode {mode} has omega^2 = {omega_sq:.4e} rad^2/s^2 < 0")]
    Divergent {
        /// Bending plane.
        plane: BendingPlane,
        /// Mode index (0 = first).
        mode: usize,
        /// The eigenvalue.
        omega_sq: f64,
    },
    /// The Gauss rule could not be built.
    #[error(transparent)]
    Quadrature(#[from] crate::model::quadrature::QuadratureError),
}

const GAUSS_2: [(f64, f64); 2] = [
    (0.211_324_865_405_187_1, 0.5),
    (0.788_675_134_594_812_9, 0.5),
];

impl BladeDistribution {
    /// A uniform blade from `root_m` to `tip_m`.
    #[must_use]
    pub fn uniform(
        root_m: f64,
        tip_m: f64,
        mass_per_length_kg_m: f64,
        flap_stiffness_n_m2: f64,
        lag_stiffness_n_m2: f64,
        elements: usize,
    ) -> Self {
        Self {
            stations_m: vec![root_m, tip_m],
            mass_per_length_kg_m: vec![mass_per_length_kg_m; 2],
            flap_stiffness_n_m2: vec![flap_stiffness_n_m2; 2],
            lag_stiffness_n_m2: vec![lag_stiffness_n_m2; 2],
            elements_per_segment: elements,
        }
    }

    /// Blade tip radius (m).
    #[must_use]
    pub fn tip_m(&self) -> f64 {
        *self.stations_m.last().unwrap_or(&0.0)
    }

    /// Linear interpolation of `values` at `x` inside segment `seg`.
    fn lerp(&self, values: &[f64], seg: usize, x: f64) -> f64 {
        let (a, b) = (self.stations_m[seg], self.stations_m[seg + 1]);
        piecewise::lerp(values[seg], values[seg + 1], piecewise::fraction(a, b, x))
    }

    /// Mass per length (kg/m) at radius `x` (clamped to the table).
    #[must_use]
    pub fn mass_at(&self, x: f64) -> f64 {
        let seg = self.segment_of(x);
        self.lerp(&self.mass_per_length_kg_m, seg, x)
    }

    fn segment_of(&self, x: f64) -> usize {
        piecewise::segment(&self.stations_m, x)
    }

    /// `int_from^R m(s) (s - about)^k ds` (exact for the piecewise-linear table, k <= 2).
    #[must_use]
    pub fn mass_moment(&self, k: i32, about_m: f64, from_m: f64) -> f64 {
        let mut total = 0.0;
        for seg in 0..self.stations_m.len() - 1 {
            let a = self.stations_m[seg].max(from_m);
            let b = self.stations_m[seg + 1];
            if b <= a {
                continue;
            }
            for (xi, w) in GAUSS_2 {
                let x = a + xi * (b - a);
                total += w
                    * (b - a)
                    * self.lerp(&self.mass_per_length_kg_m, seg, x)
                    * (x - about_m).powi(k);
            }
        }
        total
    }

    /// `int_from^R m(x) f(x) dx` for a smooth weight `f` of the radius `x` (m): six
    /// Gauss-Legendre points on every table segment (the mass is linear on each, so the rule
    /// is exact for polynomial `f` up to degree 10; the feathering offsets' twist weights
    /// `cos`, `sin` of a linear twist are integrated to round-off).
    #[must_use]
    pub fn mass_integral(&self, from_m: f64, f: impl Fn(f64) -> f64) -> f64 {
        const NODES: [(f64, f64); 3] = [
            (0.238_619_186_083_196_9, 0.467_913_934_572_691_05),
            (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (0.932_469_514_203_152, 0.171_324_492_379_170_35),
        ];
        let mut total = 0.0;
        for seg in 0..self.stations_m.len() - 1 {
            let a = self.stations_m[seg].max(from_m);
            let b = self.stations_m[seg + 1];
            if b <= a {
                continue;
            }
            let (mid, half) = (a.midpoint(b), (b - a) / 2.0);
            for (node, w) in NODES {
                for x in [mid - half * node, mid + half * node] {
                    total += w * half * self.lerp(&self.mass_per_length_kg_m, seg, x) * f(x);
                }
            }
        }
        total
    }

    /// Mass moments `[int m ds, int m s ds, int m s^2 ds]` of the blade outboard of a hinge at
    /// `hinge_m`, about that hinge: the rigid-blade model's inertia data.
    #[must_use]
    pub fn mass_moments_about(&self, hinge_m: f64) -> [f64; 3] {
        [
            self.mass_moment(0, hinge_m, hinge_m),
            self.mass_moment(1, hinge_m, hinge_m),
            self.mass_moment(2, hinge_m, hinge_m),
        ]
    }

    /// Flap inertia `I_b` about a hinge at `hinge_m` of the blade outboard of it (kg m^2).
    #[must_use]
    pub fn flap_inertia(&self, hinge_m: f64) -> f64 {
        self.mass_moment(2, hinge_m, hinge_m)
    }

    /// First mass moment `S_b` about a hinge at `hinge_m` of the blade outboard of it (kg m).
    #[must_use]
    pub fn first_moment(&self, hinge_m: f64) -> f64 {
        self.mass_moment(1, hinge_m, hinge_m)
    }

    /// Centrifugal tension per `Omega^2` at `x`: `int_x^R m(s) s ds` (kg m).
    fn tension_per_omega_sq(&self, x: f64) -> f64 {
        self.mass_moment(1, 0.0, x)
    }

    /// Squared rotating frequencies (rad^2/s^2) of the first `modes` bending modes, ascending.
    pub fn rotating_eigenvalues(
        &self,
        omega_rad_s: f64,
        plane: BendingPlane,
        root: BladeRoot,
        modes: usize,
    ) -> Result<Vec<f64>, BladeError> {
        let nseg = self.stations_m.len() - 1;
        let per = self.elements_per_segment.max(1);
        let n_el = nseg * per;
        let n_nodes = n_el + 1;
        let ndof = 2 * n_nodes;
        let mut k_mat = DMatrix::<f64>::zeros(ndof, ndof);
        let mut m_mat = DMatrix::<f64>::zeros(ndof, ndof);
        let (gx, gw) = gauss_legendre_unit(4)?;
        let stiffness = match plane {
            BendingPlane::Flap => &self.flap_stiffness_n_m2,
            BendingPlane::Lag => &self.lag_stiffness_n_m2,
        };
        let om2 = omega_rad_s * omega_rad_s;
        for seg in 0..nseg {
            let (a, b) = (self.stations_m[seg], self.stations_m[seg + 1]);
            let h = (b - a) / per as f64;
            for e in 0..per {
                let x0 = a + h * e as f64;
                let first = 2 * (seg * per + e);
                for (&xg, &wg) in gx.iter().zip(&gw) {
                    let xi = 0.5 * (xg + 1.0);
                    let w = 0.5 * wg * h;
                    let x = x0 + xi * h;
                    let m = self.lerp(&self.mass_per_length_kg_m, seg, x);
                    let ei = self.lerp(stiffness, seg, x);
                    let t = om2 * self.tension_per_omega_sq(x);
                    let (n, dn, ddn) = hermite(xi, h);
                    for i in 0..4 {
                        for j in 0..4 {
                            let mut kij = ei * ddn[i] * ddn[j] + t * dn[i] * dn[j];
                            let mij = m * n[i] * n[j];
                            if plane == BendingPlane::Lag {
                                kij -= om2 * mij;
                            }
                            k_mat[(first + i, first + j)] += w * kij;
                            m_mat[(first + i, first + j)] += w * mij;
                        }
                    }
                }
            }
        }
        // Root conditions: dof 0 (w) always held; dof 1 (w') held or sprung.
        let first_free = match root {
            BladeRoot::Clamped => 2,
            BladeRoot::Hinged { spring_n_m_per_rad } => {
                k_mat[(1, 1)] += spring_n_m_per_rad;
                1
            }
        };
        let k_red = k_mat
            .view(
                (first_free, first_free),
                (ndof - first_free, ndof - first_free),
            )
            .clone_owned();
        let m_red = m_mat
            .view(
                (first_free, first_free),
                (ndof - first_free, ndof - first_free),
            )
            .clone_owned();
        // Shifted inverse form: A = K + sigma M is positive definite (K >= -Omega^2 M in lag),
        // and the eigenvalues mu = 1 / (omega^2 + sigma) of L_A^-1 M L_A^-T come out with
        // round-off relative to the largest, i.e. to the lowest modes we want (the direct form
        // loses them against the mesh's highest frequencies, which grow as h^-4).
        let sigma = self.eigen_shift(stiffness, om2);
        let (_, b) = shifted_inverse(&k_red, &m_red, sigma)?;
        let mut eig: Vec<f64> = nalgebra::SymmetricEigen::new(b)
            .eigenvalues
            .iter()
            .filter(|mu| **mu > 0.0)
            .map(|mu| 1.0 / mu - sigma)
            .collect();
        eig.sort_by(f64::total_cmp);
        eig.truncate(modes);
        Ok(eig)
    }

    /// Rotating frequencies (rad/s) of the first `modes` bending modes, ascending; an error if
    /// a mode is divergent (`omega^2 < 0`).
    pub fn rotating_frequencies(
        &self,
        omega_rad_s: f64,
        plane: BendingPlane,
        root: BladeRoot,
        modes: usize,
    ) -> Result<Vec<f64>, BladeError> {
        let eig = self.rotating_eigenvalues(omega_rad_s, plane, root, modes)?;
        eig.iter()
            .enumerate()
            .map(|(mode, &omega_sq)| {
                if omega_sq < 0.0 {
                    Err(BladeError::Divergent {
                        plane,
                        mode,
                        omega_sq,
                    })
                } else {
                    Ok(omega_sq.sqrt())
                }
            })
            .collect()
    }

    /// The blade's first out-of-plane (coning) and in-plane (lag) frequencies (per rev) as a
    /// cantilever at its root, its sections pitched by `pitch_rad(x)` outboard of
    /// `pitch_bearing_m` ([`Self::coupled_modes`]), and the equivalent hinge springs of a
    /// rigid blade with hinges at `flap_hinge_m` and `lag_hinge_m` (the model's offsets). Of
    /// the first two coupled modes, the one with the larger out-of-plane share is the flap
    /// mode. With zero pitch the modes are those of [`Self::rotating_frequencies`].
    pub fn equivalent_hinges(
        &self,
        omega_rad_s: f64,
        flap_hinge_m: f64,
        lag_hinge_m: f64,
        pitch_bearing_m: f64,
        pitch_rad: impl Fn(f64) -> f64,
    ) -> Result<EquivalentHinges, BladeError> {
        let modes = self.coupled_modes(omega_rad_s, pitch_bearing_m, pitch_rad, 2)?;
        let (flap, lag) = if modes[0].1 >= modes[1].1 {
            (modes[0], modes[1])
        } else {
            (modes[1], modes[0])
        };
        let nu_flap = flap.0 / omega_rad_s;
        let nu_lag = lag.0 / omega_rad_s;
        // Flap: inertia and first moment about the flap hinge of the blade outboard of it.
        let i_f = self.flap_inertia(flap_hinge_m);
        let s_f = self.first_moment(flap_hinge_m);
        let i_l = self.flap_inertia(lag_hinge_m);
        let s_l = self.first_moment(lag_hinge_m);
        Ok(EquivalentHinges {
            flap_frequency_per_rev: nu_flap,
            lag_frequency_per_rev: nu_lag,
            flap_out_of_plane_share: flap.1,
            lag_out_of_plane_share: lag.1,
            flap_spring_n_m_per_rad: equivalent_flap_spring(
                nu_flap,
                i_f,
                s_f,
                flap_hinge_m,
                omega_rad_s,
            ),
            lag_spring_n_m_per_rad: equivalent_lag_spring(
                nu_lag,
                i_l,
                s_l,
                lag_hinge_m,
                omega_rad_s,
            ),
        })
    }
    /// Coupled flap-lag modes of the rotating cantilever whose sections are pitched by
    /// `pitch_rad(x)` outboard of the pitch bearing at `pitch_bearing_m` (unpitched inboard:
    /// the yoke). The table's flap and lag stiffnesses are about the section's principal
    /// axes; in rotor-plane axes (out-of-plane `w`, in-plane `v`) a section pitched by
    /// `theta` has `EI_ww = EI_f cos^2 + EI_l sin^2`, `EI_vv = EI_f sin^2 + EI_l cos^2`,
    /// `EI_wv = (EI_l - EI_f) sin cos`: at the high collective of airplane mode the soft flap
    /// stiffness moves into the rotor plane. Tension stiffens both, `-Omega^2 m v^2` softens
    /// in-plane. Returns the first `modes` as (frequency rad/s, out-of-plane share of the
    /// kinetic energy), ascending.
    pub fn coupled_modes(
        &self,
        omega_rad_s: f64,
        pitch_bearing_m: f64,
        pitch_rad: impl Fn(f64) -> f64,
        modes: usize,
    ) -> Result<Vec<(f64, f64)>, BladeError> {
        let (k_red, m_red) = self.coupled_matrices(omega_rad_s, pitch_bearing_m, pitch_rad)?;
        let n = k_red.nrows();
        let eig = self.coupled_eigen(&k_red, &m_red, omega_rad_s)?;
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (omega_sq, x) in &eig {
            let mx = &m_red * x;
            let (mut ew, mut total) = (0.0, 0.0);
            for i in 0..n {
                let e = x[i] * mx[i];
                total += e;
                if (i % 4) < 2 {
                    ew += e;
                }
            }
            out.push((omega_sq.max(0.0).sqrt(), ew / total));
        }
        out.truncate(modes);
        Ok(out)
    }

    /// The componentwise condition numbers of the first `modes` squared frequencies of
    /// [`Self::coupled_modes`]: `kappa = (|x|^T |K| |x| + omega^2 |x|^T |M| |x|) / (omega^2 x^T M x)`
    /// for mode shape `x`. Perturbing every entry of `K` and `M` by at most a relative `u`
    /// moves `omega^2` by at most `u kappa omega^2` (first order), so `epsilon kappa` per
    /// rounding is the round-off scale of the frequencies: the finite-element stiffness has
    /// entries of order `EI / h^3` that cancel over a smooth mode, and `kappa` grows with the
    /// mesh density.
    pub fn coupled_mode_conditioning(
        &self,
        omega_rad_s: f64,
        pitch_bearing_m: f64,
        pitch_rad: impl Fn(f64) -> f64,
        modes: usize,
    ) -> Result<Vec<f64>, BladeError> {
        let (k_red, m_red) = self.coupled_matrices(omega_rad_s, pitch_bearing_m, pitch_rad)?;
        let eig = self.coupled_eigen(&k_red, &m_red, omega_rad_s)?;
        let (k_abs, m_abs) = (k_red.abs(), m_red.abs());
        Ok(eig
            .iter()
            .take(modes)
            .map(|(omega_sq, x)| {
                let x_abs = x.abs();
                let k_part = x_abs.dot(&(&k_abs * &x_abs));
                let m_part = x_abs.dot(&(&m_abs * &x_abs));
                let mass = x.dot(&(&m_red * x));
                (k_part + omega_sq * m_part) / (omega_sq * mass)
            })
            .collect())
    }

    /// Stiffness and mass matrices of the coupled flap-lag rotating cantilever (root node
    /// removed): dofs `[w, w', v, v']` per node from the second, `w` out of plane (up), `v` in
    /// plane (toward the leading edge); sections pitched as in [`Self::coupled_modes`].
    fn coupled_matrices(
        &self,
        omega_rad_s: f64,
        pitch_bearing_m: f64,
        pitch_rad: impl Fn(f64) -> f64,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), BladeError> {
        let nseg = self.stations_m.len() - 1;
        let per = self.elements_per_segment.max(1);
        let n_nodes = nseg * per + 1;
        let ndof = 4 * n_nodes;
        let mut k_mat = DMatrix::<f64>::zeros(ndof, ndof);
        let mut m_mat = DMatrix::<f64>::zeros(ndof, ndof);
        let (gx, gw) = gauss_legendre_unit(4)?;
        let om2 = omega_rad_s * omega_rad_s;
        for seg in 0..nseg {
            let (a, b) = (self.stations_m[seg], self.stations_m[seg + 1]);
            let h = (b - a) / per as f64;
            for e in 0..per {
                let x0 = a + h * e as f64;
                let node = seg * per + e;
                // Element dofs: [w0, w0', w1, w1'] and [v0, v0', v1, v1'].
                let wd = [4 * node, 4 * node + 1, 4 * node + 4, 4 * node + 5];
                let vd = [4 * node + 2, 4 * node + 3, 4 * node + 6, 4 * node + 7];
                for (&xg, &wg) in gx.iter().zip(&gw) {
                    let xi = 0.5 * (xg + 1.0);
                    let w = 0.5 * wg * h;
                    let x = x0 + xi * h;
                    let m = self.lerp(&self.mass_per_length_kg_m, seg, x);
                    let ef = self.lerp(&self.flap_stiffness_n_m2, seg, x);
                    let el = self.lerp(&self.lag_stiffness_n_m2, seg, x);
                    let th = if x >= pitch_bearing_m {
                        pitch_rad(x)
                    } else {
                        0.0
                    };
                    let (sn, cs) = th.sin_cos();
                    let eww = ef * cs * cs + el * sn * sn;
                    let evv = ef * sn * sn + el * cs * cs;
                    let ewv = (el - ef) * sn * cs;
                    let t = om2 * self.tension_per_omega_sq(x);
                    let (n, dn, ddn) = hermite(xi, h);
                    for i in 0..4 {
                        for j in 0..4 {
                            let bb = ddn[i] * ddn[j];
                            let tt = t * dn[i] * dn[j];
                            let mm = m * n[i] * n[j];
                            k_mat[(wd[i], wd[j])] += w * (eww * bb + tt);
                            k_mat[(vd[i], vd[j])] += w * (evv * bb + tt - om2 * mm);
                            k_mat[(wd[i], vd[j])] += w * ewv * bb;
                            k_mat[(vd[i], wd[j])] += w * ewv * bb;
                            m_mat[(wd[i], wd[j])] += w * mm;
                            m_mat[(vd[i], vd[j])] += w * mm;
                        }
                    }
                }
            }
        }
        // Clamped root: the first node's four dofs.
        let n = ndof - 4;
        let k_red = k_mat.view((4, 4), (n, n)).clone_owned();
        let m_red = m_mat.view((4, 4), (n, n)).clone_owned();
        Ok((k_red, m_red))
    }

    /// All modes `(omega^2, shape)` of `k_red x = omega^2 m_red x`, ascending (shifted inverse
    /// form as in [`Self::rotating_eigenvalues`]; positive `mu` only).
    fn coupled_eigen(
        &self,
        k_red: &DMatrix<f64>,
        m_red: &DMatrix<f64>,
        omega_rad_s: f64,
    ) -> Result<Vec<(f64, nalgebra::DVector<f64>)>, BladeError> {
        let om2 = omega_rad_s * omega_rad_s;
        let sigma = self.eigen_shift(&self.flap_stiffness_n_m2, om2);
        let (l, bmat) = shifted_inverse(k_red, m_red, sigma)?;
        let eig = nalgebra::SymmetricEigen::new(bmat);
        let shapes = l
            .transpose()
            .solve_upper_triangular(&eig.eigenvectors)
            .ok_or(BladeError::MassNotPositiveDefinite)?;
        let mut out: Vec<(f64, nalgebra::DVector<f64>)> = Vec::new();
        for (j, mu) in eig.eigenvalues.iter().enumerate() {
            if *mu <= 0.0 {
                continue;
            }
            out.push((1.0 / mu - sigma, shapes.column(j).clone_owned()));
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(out)
    }

    /// The shift `sigma` of the shifted-inverse eigenproblem: `Omega^2` plus the scale
    /// `EI / (m L^4)` of the first bending frequency squared, from the mean section properties
    /// (`stiffness` the plane's bending stiffness by station).
    fn eigen_shift(&self, stiffness: &[f64], om2: f64) -> f64 {
        let length = self.tip_m() - self.stations_m[0];
        let nst = self.stations_m.len() as f64;
        let mean_m = self.mass_per_length_kg_m.iter().sum::<f64>() / nst;
        let mean_ei = stiffness.iter().sum::<f64>() / nst;
        om2 + mean_ei / (mean_m.max(f64::MIN_POSITIVE) * length.powi(4))
    }

    /// The equivalent hinge-spring matrix of the rigid blade as a function of the collective
    /// ([`PitchedSprings`]): the coupled modes of the rotating cantilever whose sections outboard
    /// of `pitch_bearing_m` are pitched by `theta_0 + twist_rad(x)`, at every whole degree of
    /// `theta_0` over a half turn, reduced to the two-degree-of-freedom rigid blade with hinges
    /// at `flap_hinge_m`, `lag_hinge_m`.
    pub fn pitched_springs(
        &self,
        omega_rad_s: f64,
        flap_hinge_m: f64,
        lag_hinge_m: f64,
        pitch_bearing_m: f64,
        twist_rad: impl Fn(f64) -> f64,
    ) -> Result<PitchedSprings, BladeError> {
        use nalgebra::DVector;
        let pitched = |theta0: f64| {
            self.coupled_matrices(omega_rad_s, pitch_bearing_m, |x| theta0 + twist_rad(x))
        };
        // K(theta_0) = A + cos(2 theta_0) B + sin(2 theta_0) C exactly (every entry is linear in
        // cos 2(theta_0 + tau) and sin 2(theta_0 + tau)).
        let (k0, m_red) = pitched(0.0)?;
        let (k45, _) = pitched(std::f64::consts::FRAC_PI_4)?;
        let (k90, _) = pitched(std::f64::consts::FRAC_PI_2)?;
        let a = (&k0 + &k90) * 0.5;
        let b = (&k0 - &k90) * 0.5;
        let c = &k45 - &a;
        // Ritz basis: the first RITZ_MODES modes at theta_0 = 0, 60 and 120 deg, made
        // orthonormal in the mass.
        let mut basis: Vec<DVector<f64>> = Vec::new();
        for deg in [0.0f64, 60.0, 120.0] {
            let (sn, cs) = (2.0 * deg.to_radians()).sin_cos();
            let k = &a + &b * cs + &c * sn;
            for (_, x) in self
                .coupled_eigen(&k, &m_red, omega_rad_s)?
                .into_iter()
                .take(RITZ_MODES)
            {
                let mut v = x;
                let norm0 = v.dot(&(&m_red * &v)).sqrt();
                for _ in 0..2 {
                    for u in &basis {
                        let p = u.dot(&(&m_red * &v));
                        v -= u * p;
                    }
                }
                let norm = v.dot(&(&m_red * &v)).sqrt();
                if norm > 1e-6 * norm0 {
                    basis.push(v / norm);
                }
            }
        }
        let vmat = nalgebra::DMatrix::from_columns(&basis);
        let reduce = |k: &DMatrix<f64>| {
            let r = vmat.transpose() * k * &vmat;
            (&r + r.transpose()) * 0.5
        };
        let (a_r, b_r, c_r) = (reduce(&a), reduce(&b), reduce(&c));
        // Rigid rotations about the hinges (free dofs from the second node): flap `w = x - e_f`,
        // lag back `v = -(x - e_l)`.
        let n = m_red.nrows();
        let nodes = self.node_positions();
        let mut r_flap = DVector::<f64>::zeros(n);
        let mut r_lag = DVector::<f64>::zeros(n);
        for (node, x) in nodes.iter().enumerate().skip(1) {
            let i = 4 * (node - 1);
            r_flap[i] = x - flap_hinge_m;
            r_flap[i + 1] = 1.0;
            r_lag[i + 2] = -(x - lag_hinge_m);
            r_lag[i + 3] = -1.0;
        }
        let p_flap = vmat.transpose() * (&m_red * &r_flap) / r_flap.dot(&(&m_red * &r_flap));
        let p_lag = vmat.transpose() * (&m_red * &r_lag) / r_lag.dot(&(&m_red * &r_lag));
        let i_f = self.flap_inertia(flap_hinge_m);
        let s_f = self.first_moment(flap_hinge_m);
        let i_l = self.flap_inertia(lag_hinge_m);
        let s_l = self.first_moment(lag_hinge_m);
        let om2 = omega_rad_s * omega_rad_s;
        let mut grid = Vec::with_capacity(PITCH_GRID);
        for g in 0..PITCH_GRID {
            let theta0 = std::f64::consts::PI * g as f64 / PITCH_GRID as f64;
            let (sn, cs) = (2.0 * theta0).sin_cos();
            let k = &a_r + &b_r * cs + &c_r * sn;
            let eig = nalgebra::SymmetricEigen::new(k);
            let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
            order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
            let (j1, j2) = (order[0], order[1]);
            let (w1, w2) = (eig.eigenvalues[j1], eig.eigenvalues[j2]);
            let y1 = eig.eigenvectors.column(j1);
            let y2 = eig.eigenvectors.column(j2);
            // The lowest mode's rigid-blade content, scaled by the square roots of the
            // inertias (kinetic-energy coordinates).
            let z_f = i_f.sqrt() * p_flap.dot(&y1);
            let z_l = i_l.sqrt() * p_lag.dot(&y1);
            let zn = (z_f * z_f + z_l * z_l).sqrt();
            let (cu, su) = (z_f / zn, z_l / zn);
            let total = [
                i_f * (w1 * cu * cu + w2 * su * su),
                (i_f * i_l).sqrt() * (w1 - w2) * cu * su,
                i_l * (w1 * su * su + w2 * cu * cu),
            ];
            let coupled = [
                total[0] - om2 * (i_f + flap_hinge_m * s_f),
                total[1],
                total[2] - om2 * lag_hinge_m * s_l,
            ];
            // Frequencies only: the mode with the larger out-of-plane share is the flap mode.
            let share = |y: nalgebra::DVectorView<'_, f64>| {
                let x = &vmat * y;
                let mx = &m_red * &x;
                let (mut ew, mut tot) = (0.0, 0.0);
                for i in 0..n {
                    tot += x[i] * mx[i];
                    if (i % 4) < 2 {
                        ew += x[i] * mx[i];
                    }
                }
                ew / tot
            };
            let (s1, s2) = (share(y1), share(y2));
            let (nu_f, nu_l, sh_f, sh_l) = if s1 >= s2 {
                (w1.max(0.0).sqrt(), w2.max(0.0).sqrt(), s1, s2)
            } else {
                (w2.max(0.0).sqrt(), w1.max(0.0).sqrt(), s2, s1)
            };
            let hinges = EquivalentHinges {
                flap_frequency_per_rev: nu_f / omega_rad_s,
                lag_frequency_per_rev: nu_l / omega_rad_s,
                flap_out_of_plane_share: sh_f,
                lag_out_of_plane_share: sh_l,
                flap_spring_n_m_per_rad: equivalent_flap_spring(
                    nu_f / omega_rad_s,
                    i_f,
                    s_f,
                    flap_hinge_m,
                    omega_rad_s,
                ),
                lag_spring_n_m_per_rad: equivalent_lag_spring(
                    nu_l / omega_rad_s,
                    i_l,
                    s_l,
                    lag_hinge_m,
                    omega_rad_s,
                ),
            };
            grid.push(PitchedSpringPoint { coupled, hinges });
        }
        Ok(PitchedSprings { grid })
    }

    /// Radii of the beam model's nodes (m).
    fn node_positions(&self) -> Vec<f64> {
        let per = self.elements_per_segment.max(1);
        let mut out = vec![self.stations_m[0]];
        for seg in 0..self.stations_m.len() - 1 {
            let (a, b) = (self.stations_m[seg], self.stations_m[seg + 1]);
            let h = (b - a) / per as f64;
            for e in 1..=per {
                out.push(a + h * e as f64);
            }
        }
        out
    }
}

/// Modes per pitch in the Ritz basis of [`BladeDistribution::pitched_springs`].
const RITZ_MODES: usize = 6;
/// Collectives in the half turn of [`PitchedSprings`] (one per degree).
pub const PITCH_GRID: usize = 180;

/// One collective of [`PitchedSprings`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchedSpringPoint {
    /// The rigid blade's structural spring matrix `[K_bb, K_bx, K_xx]` (N m/rad; flap `beta`
    /// up, lag `xi` back) whose two rotating modes are the cantilever's first two coupled
    /// modes: both frequencies and the lower mode's flap-lag mix.
    pub coupled: [f64; 3],
    /// Frequencies only: the diagonal springs of [`BladeDistribution::equivalent_hinges`].
    pub hinges: EquivalentHinges,
}

/// The blade's equivalent hinge springs as a function of the collective `theta_0` (the pitch
/// at the collective reference station), tabulated at every degree over the half turn (the
/// springs have period 180 deg) and interpolated by periodic cubic Hermite (Catmull-Rom)
/// polynomials in the residual.
#[derive(Clone, Debug, PartialEq)]
pub struct PitchedSprings {
    /// Grid points at `theta_0 = k` deg, `k = 0 .. PITCH_GRID - 1`.
    pub grid: Vec<PitchedSpringPoint>,
}

impl PitchedSprings {
    /// The grid point nearest `theta0_rad`.
    #[must_use]
    pub fn nearest(&self, theta0_rad: f64) -> &PitchedSpringPoint {
        let n = self.grid.len() as f64;
        let u = theta0_rad / std::f64::consts::PI * n;
        let k = (u.round().rem_euclid(n)) as usize % self.grid.len();
        &self.grid[k]
    }

    /// The spring matrix `[K_bb, K_bx, K_xx]` at collective `theta0` (rad): the coupled matrix,
    /// or with `coupled = false` the diagonal frequency-only springs (cross term zero).
    pub fn at<T: crate::model::scalar::Real>(&self, theta0: T, coupled: bool) -> [T; 3] {
        let n = self.grid.len();
        let h = std::f64::consts::PI / n as f64;
        let u = theta0.re() / h;
        let k0 = u.floor();
        let t = (theta0 - T::cst(k0 * h)) * (1.0 / h);
        let idx = |d: i64| ((k0 as i64 + d).rem_euclid(n as i64)) as usize;
        let value = |p: &PitchedSpringPoint, e: usize| {
            if coupled {
                p.coupled[e]
            } else {
                match e {
                    0 => p.hinges.flap_spring_n_m_per_rad,
                    2 => p.hinges.lag_spring_n_m_per_rad,
                    _ => 0.0,
                }
            }
        };
        let (t2, t3) = (t * t, t * t * t);
        let h00 = t3 * 2.0 - t2 * 3.0 + 1.0;
        let h10 = t3 - t2 * 2.0 + t;
        let h01 = t2 * 3.0 - t3 * 2.0;
        let h11 = t3 - t2;
        let mut out = [T::zero(); 3];
        for (e, o) in out.iter_mut().enumerate() {
            let pm = value(&self.grid[idx(-1)], e);
            let p0 = value(&self.grid[idx(0)], e);
            let p1 = value(&self.grid[idx(1)], e);
            let p2 = value(&self.grid[idx(2)], e);
            let (m0, m1) = (0.5 * (p1 - pm), 0.5 * (p2 - p0));
            *o = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
        }
        out
    }
}

/// The shifted-inverse form of `K x = omega^2 M x`: the Cholesky factor `L` of the positive
/// definite `A = K + sigma M` and the symmetric `B = L^-1 M L^-T`, whose eigenvalues are
/// `mu = 1 / (omega^2 + sigma)` (eigenvectors `y`, shapes `x = L^-T y`).
fn shifted_inverse(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    sigma: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), BladeError> {
    let chol = nalgebra::Cholesky::new(k + m * sigma).ok_or(BladeError::MassNotPositiveDefinite)?;
    let l = chol.l();
    let y = l
        .solve_lower_triangular(m)
        .ok_or(BladeError::MassNotPositiveDefinite)?;
    let b = l
        .solve_lower_triangular(&y.transpose())
        .ok_or(BladeError::MassNotPositiveDefinite)?;
    let b = (&b + b.transpose()) * 0.5;
    Ok((l, b))
}

/// The cantilevered blade's first rotating frequencies and the rigid blade's equivalent springs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquivalentHinges {
    /// First flap bending frequency (per rev), root clamped.
    pub flap_frequency_per_rev: f64,
    /// First lag bending frequency (per rev), root clamped.
    pub lag_frequency_per_rev: f64,
    /// Out-of-plane share of the flap mode's kinetic energy (1: pure flap).
    pub flap_out_of_plane_share: f64,
    /// Out-of-plane share of the lag mode's kinetic energy (0: pure lag).
    pub lag_out_of_plane_share: f64,
    /// Flap hinge spring reproducing it (N m/rad).
    pub flap_spring_n_m_per_rad: f64,
    /// Lag hinge spring reproducing it (N m/rad).
    pub lag_spring_n_m_per_rad: f64,
}

/// Flap hinge spring of a rigid blade (inertia `I`, first moment `S` about a hinge at `e` m)
/// that rotates at `nu` per rev: `K = I Omega^2 (nu^2 - 1) - e S Omega^2`.
#[must_use]
pub fn equivalent_flap_spring(
    nu_per_rev: f64,
    inertia_kg_m2: f64,
    first_moment_kg_m: f64,
    hinge_m: f64,
    omega_rad_s: f64,
) -> f64 {
    let om2 = omega_rad_s * omega_rad_s;
    inertia_kg_m2 * om2 * (nu_per_rev * nu_per_rev - 1.0) - hinge_m * first_moment_kg_m * om2
}

/// Lag hinge spring of a rigid blade that rotates at `nu` per rev in lag:
/// `K = I Omega^2 nu^2 - e S Omega^2`.
#[must_use]
pub fn equivalent_lag_spring(
    nu_per_rev: f64,
    inertia_kg_m2: f64,
    first_moment_kg_m: f64,
    hinge_m: f64,
    omega_rad_s: f64,
) -> f64 {
    let om2 = omega_rad_s * omega_rad_s;
    inertia_kg_m2 * om2 * nu_per_rev * nu_per_rev - hinge_m * first_moment_kg_m * om2
}

/// Rotating flap frequency (per rev) of a rigid blade with a hinge spring:
/// `sqrt(1 + e S / I + K / (I Omega^2))`.
#[must_use]
pub fn rigid_flap_frequency_per_rev(
    spring_n_m_per_rad: f64,
    inertia_kg_m2: f64,
    first_moment_kg_m: f64,
    hinge_m: f64,
    omega_rad_s: f64,
) -> f64 {
    (1.0 + hinge_m * first_moment_kg_m / inertia_kg_m2
        + spring_n_m_per_rad / (inertia_kg_m2 * omega_rad_s * omega_rad_s))
        .sqrt()
}
