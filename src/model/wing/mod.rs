//! The elastic wing: a modal wing (paper Table 1) or a finite-element beam (paper section 2.2),
//! with quasi-steady strip aerodynamics.
//!
//! # Frames and conventions
//! Wing-root (inertial) frame: `x` aft (the free stream blows along `+x`), `y` along the right
//! wing's span (root at `y = 0`, tip at `y = span`), `z` up. The wing tip's six small motions are
//! `[u_x, u_y, u_z, theta_x, theta_y, theta_z]` (m, rad) at the elastic axis, rotations about the
//! root-frame axes. For a beam along `y`:
//! - vertical bending `w(y) = u_z`: `theta_x = +dw/dy` (the tangent turns from `y` to `z`);
//! - chordwise bending `v(y) = u_x`: `theta_z = -dv/dy` (a positive `theta_z` turns `y` to `-x`);
//! - torsion `phi(y) = theta_y`: positive nose-up (the leading edge, at `-x`, goes up);
//! - extension `u(y) = u_y`.
//!
//! The pylon and rotor are not part of this structure: the residual adds their inertia through
//! exact kinematics and applies their loads at the tip through [`WingStructure::tip_motion_matrix`]
//! (paper eq. 29 maps the beam's tip DOFs to the tip motions; here that map is `T`).
//!
//! See `docs/wing.md` for the input keys and the derivations.

mod aero;
mod beam;
pub mod hub_modes;
mod modal;

pub use crate::model::quadrature::gauss_legendre_unit as gauss_legendre;
pub use aero::{SectionMotion, WingAeroLoads};
pub use modal::{cantilever_first_mode, cantilever_first_root};

use faer::MatRef;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::model::input::{InputError, InputIssue, Validator};

use aero::StripAero;

/// Numerical failures while building or analysing a wing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WingError {
    /// A matrix that must be symmetric positive definite is not.
    #[error("wing {matrix} matrix is not symmetric positive definite")]
    NotPositiveDefinite {
        /// Which matrix (`mass`, `stiffness`).
        matrix: &'static str,
    },
    /// The symmetric eigensolver did not converge.
    #[error("wing eigenproblem failed: {0}")]
    Eigen(String),
    /// The spec was built without passing validation.
    #[error("invalid wing spec: {0}")]
    Unvalidated(String),
    /// A Gauss-Legendre rule could not be computed.
    #[error(transparent)]
    Quadrature(#[from] crate::model::quadrature::QuadratureError),
}

/// The `[wing]` table of the aircraft file: a modal wing or a finite-element beam wing.
///
/// Internally tagged by `model = "modal"` or `model = "beam"`. Deserialization reads the
/// table, takes `model`, then reads the rest as the chosen variant, so that an unknown key is
/// reported with its name and table path (serde's buffered internally tagged enums lose both).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum WingSpec {
    /// Generalized coordinates given directly (paper Table 1: q1, q2, p).
    Modal(ModalWingSpec),
    /// Euler-Bernoulli finite-element beam, optionally reduced to its first modes.
    Beam(BeamWingSpec),
    /// Hub modes as another code's deck gives them (frequency, modal mass, damping ratio or
    /// structural coefficient, hub displacement and rotation, deck units and axes), converted
    /// to a modal wing (`hub_modes.rs`).
    HubModes(hub_modes::HubModeWingSpec),
}

/// Declares a wing specification struct with the strip-aerodynamics switch and section that
/// every wing model has, as its last two fields (`aerodynamics`, `aero`), and the methods that
/// read and check them. A macro rather than a shared struct under `#[serde(flatten)]`, which
/// would lose `deny_unknown_fields`: the derived serde code, its field order and its error
/// messages stay those of a plain struct.
macro_rules! wing_spec_with_strip_aero {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
            /// Strip aerodynamics on the wing (needs `[wing.aero]`).
            #[serde(default)]
            pub aerodynamics: bool,
            /// The aerodynamic section (SI), used when `aerodynamics = true`.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub aero: Option<WingAeroSpec>,
        }

        impl $name {
            /// The aerodynamic section when strip aerodynamics is on.
            #[must_use]
            pub fn strip_aero(&self) -> Option<&WingAeroSpec> {
                self.aero.as_ref().filter(|_| self.aerodynamics)
            }

            /// Checks the switch and the section: `aerodynamics = true` needs `[wing.aero]`; a
            /// given section is checked even when the switch is off.
            fn validate_strip_aero(&self, v: &mut Validator, prefix: &str) {
                match (self.aerodynamics, &self.aero) {
                    (true, None) => v.issue(
                        &format!("{prefix}.aerodynamics"),
                        true,
                        "needs the aerodynamic section table [wing.aero]",
                    ),
                    (_, Some(a)) => a.validate(v, &format!("{prefix}.aero")),
                    (false, None) => {}
                }
            }
        }
    };
}
pub(crate) use wing_spec_with_strip_aero;

wing_spec_with_strip_aero! {
/// A wing described by its modes: per mode a generalized mass, stiffness, damping and shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalWingSpec {
    /// Wing length from root to the pylon pivot (m); Table 1: 5.09.
    pub span_m: f64,
    /// The modes, in the order of the generalized coordinates.
    pub modes: Vec<WingModeSpec>,
    /// Pylon tilt (deg) at which the modes given by target (`frequency_per_rev`,
    /// `damping_ratio`) are met in vacuum; default [`DEFAULT_CALIBRATION_TILT_DEG`]. Only with
    /// such targets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration_tilt_deg: Option<f64>,
}
}

/// The pylon tilt (deg) at which mode targets are met unless `wing.calibration_tilt_deg` says
/// otherwise: airplane mode.
pub const DEFAULT_CALIBRATION_TILT_DEG: f64 = 90.0;

impl ModalWingSpec {
    /// Whether any mode is given by a target (`frequency_per_rev` or `damping_ratio`) that the
    /// calibration (`analysis::calibration`) must resolve into a mass or a damping.
    #[must_use]
    pub fn has_targets(&self) -> bool {
        self.modes
            .iter()
            .any(|m| m.frequency_per_rev.is_some() || m.damping_ratio.is_some())
    }

    /// The tilt (deg) at which the targets are met.
    #[must_use]
    pub fn calibration_tilt(&self) -> f64 {
        self.calibration_tilt_deg
            .unwrap_or(DEFAULT_CALIBRATION_TILT_DEG)
    }
}

/// One wing mode of a modal wing.
///
/// Units are SI per unit tip motion of the shape: a bending shape normalized to 1 m of tip
/// motion gives mass in kg, stiffness in N/m, damping in N s/m; a torsion shape normalized to
/// 1 rad gives kg m^2, N m/rad, N m s/rad.
///
/// A mode is given either by its mass (and damping) or by target: `frequency_per_rev` in place
/// of `mass` and `damping_ratio` in place of `damping`, met by the coupled structure in vacuum
/// (rotor spinning, no aerodynamics) at `wing.calibration_tilt_deg`; the calibration
/// (`analysis::calibration`) finds the mass and damping and writes them here.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WingModeSpec {
    /// Name of the coordinate, e.g. `q1`; the state is called `wing.<name>`.
    pub name: String,
    /// Generalized mass (kg or kg m^2); exclusive with `frequency_per_rev`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Generalized stiffness (N/m or N m/rad).
    pub stiffness: f64,
    /// Generalized viscous damping (N s/m or N m s/rad); none if absent; exclusive with
    /// `damping_ratio`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Target: the coupled vacuum mode's damped frequency (per rev) at the calibration tilt;
    /// the calibration finds `mass`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_per_rev: Option<f64>,
    /// Target: the coupled vacuum mode's damping ratio at the calibration tilt; the
    /// calibration finds `damping`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// A named shape (gives tip motion and spanwise distribution); exclusive with `tip_shape`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<WingShapeKind>,
    /// Explicit tip motion `[u_x, u_y, u_z, theta_x, theta_y, theta_z]` per unit coordinate;
    /// exclusive with `shape`. Along the span, `u_z` and `u_x` follow the cantilever's first
    /// bending mode and `theta_y` its first torsion mode (normalized to the tip values).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_shape: Option<[f64; 6]>,
}

/// Named mode shapes of a modal wing, each normalized to unit tip motion.
///
/// With `s = y / span`: the cantilever's first bending mode
/// `f_b(s) = [cosh(bs) - cos(bs) - k (sinh(bs) - sin(bs))] / f_b(1)`, `b = 1.8751...`
/// (root of `1 + cos b cosh b = 0`), `k = (cosh b + cos b) / (sinh b + sin b)`, whose tip slope
/// is `f_b'(1) / span = 1.3765... / span`; the first torsion mode `f_t(s) = sin(pi s / 2)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WingShapeKind {
    /// `u_z = f_b(s)`; tip `u_z = 1`, `theta_x = f_b'(1) / span`.
    VerticalBending,
    /// `u_x = f_b(s)`; tip `u_x = 1`, `theta_z = -f_b'(1) / span`.
    ChordwiseBending,
    /// `theta_y = f_t(s)`; tip `theta_y = 1`.
    Torsion,
    /// Rigid wing rotating about a root hinge along `x`: `u_z = s`; tip `theta_x = 1 / span`.
    RigidFlap,
    /// Rigid wing rotating about a root hinge along `z`: `u_x = s`; tip `theta_z = -1 / span`.
    RigidLag,
    /// Rigid wing pitching about its elastic axis: `theta_y = 1` everywhere.
    RigidPitch,
}

/// The wing's aerodynamic section for quasi-steady strip theory (uniform along the span).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WingAeroSpec {
    /// Chord (m).
    pub chord_m: f64,
    /// Lift-curve slope (1/rad).
    pub lift_slope_per_rad: f64,
    /// Incidence of the chord line to the free stream at zero deflection (deg, nose-up +).
    #[serde(default)]
    pub incidence_deg: f64,
    /// Elastic axis aft of the quarter-chord aerodynamic centre (m); positive when the lift
    /// acts ahead of the elastic axis (lift then twists the wing nose-up).
    #[serde(default)]
    pub elastic_axis_aft_of_quarter_chord_m: f64,
    /// Profile drag coefficient (constant).
    #[serde(default)]
    pub drag_coefficient: f64,
    /// Pitching-moment coefficient about the aerodynamic centre (nose-up +).
    #[serde(default)]
    pub moment_coefficient: f64,
    /// Include the pitch-rate term: angle of attack taken at the 3/4-chord point.
    #[serde(default = "default_true")]
    pub pitch_rate_term: bool,
}

fn default_true() -> bool {
    true
}

wing_spec_with_strip_aero! {
/// A wing modelled as a finite-element cantilever beam.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamWingSpec {
    /// Wing length from root to the pylon pivot (m).
    pub span_m: f64,
    /// Number of equal elements (the paper's 6 nodes are 5 elements).
    pub elements: usize,
    /// Uniform sectional properties; exclusive with `property_table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub properties: Option<BeamSectionSpec>,
    /// Sectional properties at stations along the span, interpolated linearly; the first at
    /// `station_m = 0`, the last at `station_m = span_m`; exclusive with `properties`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub property_table: Option<Vec<BeamStationSpec>>,
    /// Structural damping (none if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<BeamDampingSpec>,
    /// Concentrated mass at the tip's elastic axis (kg), e.g. a pylon studied without the rotor.
    #[serde(default)]
    pub tip_mass_kg: f64,
    /// Moments of inertia of the tip body about root-frame axes through the tip's elastic axis,
    /// `[I_xx, I_yy, I_zz]` (kg m^2).
    #[serde(default)]
    pub tip_inertia_kg_m2: [f64; 3],
    /// Keep only the first N modes (generalized coordinates `wing.vertical_1`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reduce_to_modes: Option<usize>,
}
}

/// Sectional properties of the beam wing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSectionSpec {
    /// Mass per unit length (kg/m).
    pub mass_per_length_kg_m: f64,
    /// Bending stiffness for vertical (flapwise, out-of-plane) bending (N m^2).
    pub ei_vertical_n_m2: f64,
    /// Bending stiffness for chordwise (in-plane) bending (N m^2).
    pub ei_chordwise_n_m2: f64,
    /// Torsional stiffness (N m^2).
    pub gj_n_m2: f64,
    /// Axial stiffness (N).
    pub ea_n: f64,
    /// Torsional (polar) mass moment of inertia per unit length about the section's centre of
    /// gravity (kg m).
    pub torsional_inertia_kg_m: f64,
    /// Centre of gravity aft of the elastic axis (m).
    #[serde(default)]
    pub cg_aft_of_elastic_axis_m: f64,
}

/// Sectional properties at one spanwise station.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamStationSpec {
    /// Distance from the root (m).
    pub station_m: f64,
    /// The properties at this station.
    #[serde(flatten)]
    pub section: BeamSectionSpec,
}

/// Structural damping of the beam wing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BeamDampingSpec {
    /// The same viscous damping ratio in every mode: `C = M Phi diag(2 zeta omega) Phi^T M`.
    Modal {
        /// Damping ratio zeta (-).
        ratio: f64,
    },
    /// Rayleigh damping `C = a M + b K`.
    Rayleigh {
        /// `a` (1/s).
        mass_coefficient_per_s: f64,
        /// `b` (s).
        stiffness_coefficient_s: f64,
    },
}

/// The dominant motion of a wing coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WingMotion {
    /// Vertical (out-of-plane) bending.
    Vertical,
    /// Chordwise (in-plane) bending.
    Chordwise,
    /// Torsion about the elastic axis.
    Torsion,
    /// Spanwise extension.
    Extension,
}

impl WingMotion {
    /// Every motion, in declaration order.
    pub const ALL: [Self; 4] = [
        Self::Vertical,
        Self::Chordwise,
        Self::Torsion,
        Self::Extension,
    ];

    /// Lower-case name used in coordinate names (`vertical`, `chordwise`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Vertical => "vertical",
            Self::Chordwise => "chordwise",
            Self::Torsion => "torsion",
            Self::Extension => "extension",
        }
    }
}

/// How section motion varies along the span (for strip aerodynamics and diagnostics).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SpanShapes {
    /// One analytic shape per modal coordinate.
    Modal(Vec<modal::ModeSpanShape>),
    /// Hermite/linear interpolation of beam nodes, optionally through a modal basis
    /// (`n_physical x n_modes`).
    Beam {
        elements: usize,
        reduction: Option<DMatrix<f64>>,
    },
}

/// The wing's structural model as the residual consumes it: SI matrices in the wing's
/// generalized coordinates `q`, the tip map and the strip aerodynamics.
///
/// Equations of motion of the wing alone: `M q'' + C q' + K q = Q_aero + T^T F_tip`, with
/// `F_tip = [F_x, F_y, F_z, M_x, M_y, M_z]` the loads applied at the tip in root axes.
///
/// The matrices are built in nalgebra inside `model::wing`; outside they are read through
/// methods that return faer views ([`MatRef`]), the crate's one matrix type at module
/// boundaries (the conversion edge is `model::wing::faer_view`).
#[derive(Clone, Debug)]
pub struct WingStructure {
    dof_names: Vec<String>,
    dof_motion: Vec<WingMotion>,
    dof_is_rotation: Vec<bool>,
    dofs_are_beam_nodes: bool,
    pub(in crate::model) mass: DMatrix<f64>,
    pub(in crate::model) damping: DMatrix<f64>,
    pub(in crate::model) stiffness: DMatrix<f64>,
    pub(in crate::model) tip_motion_matrix: DMatrix<f64>,
    span_m: f64,
    shapes: SpanShapes,
    aero: Option<StripAero>,
}

/// Natural modes of a wing: undamped frequencies and mass-normalized shapes.
#[derive(Clone, Debug)]
pub struct WingModes {
    /// Natural frequencies (rad/s), ascending.
    pub frequencies_rad_s: Vec<f64>,
    shapes: DMatrix<f64>,
    /// Dominant motion of each mode (largest share of strain energy for a beam).
    pub motion: Vec<WingMotion>,
    /// Names `vertical_1`, `chordwise_1`, `torsion_1`, `vertical_2`, ... in frequency order.
    pub names: Vec<String>,
}

/// Conversion edge (nalgebra to faer, no copy): a faer view of an nalgebra matrix's
/// column-major storage. The wing and the model's wing dynamics build their matrices in
/// nalgebra and hand them out of `model` only through this view.
pub(crate) fn faer_view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

impl WingModes {
    /// Mass-normalized shapes as columns (`Phi^T M Phi = I`), sign fixed so the tip motion of
    /// the dominant kind is positive (`n_dofs x n_modes`).
    #[must_use]
    pub fn shapes(&self) -> MatRef<'_, f64> {
        faer_view(&self.shapes)
    }
}

impl WingStructure {
    /// Number of generalized coordinates.
    #[must_use]
    pub fn n_dofs(&self) -> usize {
        self.dof_names.len()
    }

    /// Names of the coordinates (`wing.q1`, `wing.n3.w`, `wing.n3.w'`, `wing.vertical_1`, ...).
    #[must_use]
    pub fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    /// Dominant motion of each coordinate.
    #[must_use]
    pub fn dof_motion(&self) -> &[WingMotion] {
        &self.dof_motion
    }

    /// True when the DOFs are a beam's node displacements and rotations (a wing mode spreads
    /// over many of them), false when they are modal coordinates (each a mode).
    #[must_use]
    pub fn dofs_are_beam_nodes(&self) -> bool {
        self.dofs_are_beam_nodes
    }

    /// Whether each coordinate is an angle (rad: slopes, twist, torsion modes) rather than a
    /// displacement (m).
    #[must_use]
    pub fn dof_is_rotation(&self) -> &[bool] {
        &self.dof_is_rotation
    }

    /// Mass matrix (SI), `n x n`.
    #[must_use]
    pub fn mass(&self) -> MatRef<'_, f64> {
        faer_view(&self.mass)
    }

    /// Damping matrix (SI), `n x n`.
    #[must_use]
    pub fn damping(&self) -> MatRef<'_, f64> {
        faer_view(&self.damping)
    }

    /// Stiffness matrix (SI), `n x n`.
    #[must_use]
    pub fn stiffness(&self) -> MatRef<'_, f64> {
        faer_view(&self.stiffness)
    }

    /// Tip motion `[u_x, u_y, u_z, theta_x, theta_y, theta_z] = T q` (`6 x n`).
    #[must_use]
    pub fn tip_motion_matrix(&self) -> MatRef<'_, f64> {
        faer_view(&self.tip_motion_matrix)
    }

    /// Wing length (m).
    #[must_use]
    pub fn span_m(&self) -> f64 {
        self.span_m
    }

    /// Is strip aerodynamics active?
    #[must_use]
    pub fn has_aerodynamics(&self) -> bool {
        self.aero.is_some()
    }

    /// Section motion at span station `span_station_m` (clamped to `[0, span]`) for
    /// coordinates `q`: heave, chordwise and extension displacement and torsion at the elastic
    /// axis. Use with `q'` for velocities (the map is linear).
    #[must_use]
    pub fn section_motion<T: crate::model::scalar::Real>(
        &self,
        span_station_m: f64,
        q: &[T],
    ) -> SectionMotion<T> {
        let mut motion = SectionMotion::default();
        for (dof, &qj) in q.iter().enumerate().take(self.n_dofs()) {
            let s = self.dof_section_shape(dof, span_station_m);
            motion.heave_m += qj * s[0];
            motion.chordwise_m += qj * s[1];
            motion.torsion_rad += qj * s[2];
            motion.extension_m += qj * s[3];
        }
        motion
    }

    /// Section motion `[heave, chordwise, torsion, extension]` at `y` per unit coordinate `dof`.
    fn dof_section_shape(&self, dof: usize, span_station_m: f64) -> [f64; 4] {
        let y = span_station_m.clamp(0.0, self.span_m);
        match &self.shapes {
            SpanShapes::Modal(shapes) => shapes[dof].at(y / self.span_m, self.span_m),
            SpanShapes::Beam {
                elements,
                reduction,
            } => match reduction {
                None => beam::physical_dof_shape(*elements, self.span_m, dof, y),
                Some(phi) => {
                    let mut out = [0.0; 4];
                    beam::for_each_active_dof(*elements, self.span_m, y, |phys, shape| {
                        let a = phi[(phys, dof)];
                        for k in 0..4 {
                            out[k] += a * shape[k];
                        }
                    });
                    out
                }
            },
        }
    }

    /// Undamped natural modes of `M q'' + K q = 0` (Cholesky of M, then faer's symmetric
    /// eigensolver on `L^-1 K L^-T`).
    pub fn natural_modes(&self) -> Result<WingModes, WingError> {
        let (omega_sq, shapes) = symmetric_generalized_eigen(&self.mass, &self.stiffness)?;
        let mut frequencies_rad_s = Vec::with_capacity(omega_sq.len());
        for w2 in &omega_sq {
            frequencies_rad_s.push(w2.max(0.0).sqrt());
        }
        let mut shapes = shapes;
        let mut motion = Vec::with_capacity(omega_sq.len());
        for j in 0..shapes.ncols() {
            let kind = self.classify(&shapes.column(j).into_owned());
            let tip = &self.tip_motion_matrix * shapes.column(j);
            let component = match kind {
                WingMotion::Vertical => tip[2],
                WingMotion::Chordwise => tip[0],
                WingMotion::Torsion => tip[4],
                WingMotion::Extension => tip[1],
            };
            let reference = if component.abs() > 1e-12 * tip.amax() {
                component
            } else {
                let col = shapes.column(j);
                col[col.iamax()]
            };
            if reference < 0.0 {
                shapes.column_mut(j).neg_mut();
            }
            motion.push(kind);
        }
        let names = numbered_names(&motion);
        Ok(WingModes {
            frequencies_rad_s,
            shapes,
            motion,
            names,
        })
    }

    /// Dominant motion of a vector of coordinates: the family with the largest strain energy
    /// share (the beam's stiffness does not couple families); for a modal wing, the family of
    /// the coordinate with the largest `|q_j|^2 K_jj`.
    fn classify(&self, shape: &nalgebra::DVector<f64>) -> WingMotion {
        let k_shape = &self.stiffness * shape;
        let mut energy = [0.0_f64; 4];
        for i in 0..shape.len() {
            let family = match self.dof_motion[i] {
                WingMotion::Vertical => 0,
                WingMotion::Chordwise => 1,
                WingMotion::Torsion => 2,
                WingMotion::Extension => 3,
            };
            energy[family] += shape[i] * k_shape[i];
        }
        let kinds = [
            WingMotion::Vertical,
            WingMotion::Chordwise,
            WingMotion::Torsion,
            WingMotion::Extension,
        ];
        let mut best = 0;
        for f in 1..4 {
            if energy[f] > energy[best] {
                best = f;
            }
        }
        kinds[best]
    }
}

/// `vertical_1, chordwise_1, vertical_2, ...`: each motion numbered in order of appearance.
fn numbered_names(motion: &[WingMotion]) -> Vec<String> {
    let mut counts = [0usize; 4];
    motion
        .iter()
        .map(|m| {
            let f = match m {
                WingMotion::Vertical => 0,
                WingMotion::Chordwise => 1,
                WingMotion::Torsion => 2,
                WingMotion::Extension => 3,
            };
            counts[f] += 1;
            format!("{}_{}", m.name(), counts[f])
        })
        .collect()
}

/// Solves `K x = lambda M x` for symmetric `K` and symmetric positive-definite `M`:
/// eigenvalues ascending and M-orthonormal eigenvectors as columns.
///
/// `M = L L^T` (Cholesky, a direct method), `A = L^-1 K L^-T` symmetrized, `A y = lambda y` by
/// faer's self-adjoint eigensolver (bounded iterations, error on failure), `x = L^-T y`.
fn symmetric_generalized_eigen(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), WingError> {
    let n = mass.nrows();
    let chol = nalgebra::Cholesky::new(mass.clone())
        .ok_or(WingError::NotPositiveDefinite { matrix: "mass" })?;
    let l = chol.l();
    let x = l
        .solve_lower_triangular(stiffness)
        .ok_or(WingError::NotPositiveDefinite { matrix: "mass" })?;
    let a = l
        .solve_lower_triangular(&x.transpose())
        .ok_or(WingError::NotPositiveDefinite { matrix: "mass" })?;
    // Conversion edge (nalgebra -> faer): the wing keeps nalgebra matrices, the symmetric
    // eigensolver is faer's; the eigenvectors come back as nalgebra below.
    let a_faer = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a_faer
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|e| WingError::Eigen(format!("{e:?}")))?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let values: Vec<f64> = (0..n).map(|i| s[i]).collect();
    let y = DMatrix::<f64>::from_fn(n, n, |i, j| u[(i, j)]);
    let shapes = l
        .transpose()
        .solve_upper_triangular(&y)
        .ok_or(WingError::NotPositiveDefinite { matrix: "mass" })?;
    Ok((values, shapes))
}

impl<'de> Deserialize<'de> for WingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = toml::Table::deserialize(deserializer)?;
        let model = match table.remove("model") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "`model` must be \"modal\", \"beam\" or \"hub_modes\", found {other}"
                )));
            }
            None => {
                return Err(D::Error::custom(
                    "missing `model` (\"modal\", \"beam\" or \"hub_modes\")",
                ));
            }
        };
        let value = toml::Value::Table(table);
        let in_wing =
            |e: toml::de::Error| D::Error::custom(e.to_string().trim().replace('\n', " "));
        match model.as_str() {
            "modal" => value.try_into().map(Self::Modal).map_err(in_wing),
            "beam" => value.try_into().map(Self::Beam).map_err(in_wing),
            "hub_modes" => value.try_into().map(Self::HubModes).map_err(in_wing),
            other => Err(D::Error::custom(format!(
                "unknown wing model \"{other}\": expected \"modal\", \"beam\" or \"hub_modes\""
            ))),
        }
    }
}

impl WingSpec {
    /// Wing length (m).
    #[must_use]
    pub fn span_m(&self) -> f64 {
        match self {
            Self::Modal(m) => m.span_m,
            Self::Beam(b) => b.span_m,
            Self::HubModes(h) => h.span_m,
        }
    }

    /// Checks every value; issues name `key_prefix.<key>` (e.g. `wing.modes[1].mass`).
    pub fn validate(&self, v: &mut Validator, key_prefix: &str) {
        match self {
            Self::Modal(m) => m.validate(v, key_prefix),
            Self::Beam(b) => b.validate(v, key_prefix),
            Self::HubModes(h) => h.validate(v, key_prefix),
        }
    }

    /// Validates (file `<inline>`, prefix `wing`) and builds the structural model.
    pub fn build(&self) -> Result<WingStructure, InputError> {
        self.build_in("<inline>", "wing")
    }

    /// Validates and builds, naming `file` and `key_prefix` in every issue.
    pub fn build_in(&self, file: &str, key_prefix: &str) -> Result<WingStructure, InputError> {
        let mut v = Validator::new(file);
        self.validate(&mut v, key_prefix);
        v.finish()?;
        let numeric = |e: WingError| {
            InputError::single(InputIssue::new(
                file,
                key_prefix,
                "",
                format!("cannot build the wing: {e}"),
            ))
        };
        match self {
            Self::Modal(m) => modal::build(m).map_err(numeric),
            Self::Beam(b) => beam::build(b).map_err(numeric),
            Self::HubModes(h) => modal::build(&h.to_modal()).map_err(numeric),
        }
    }
}

impl WingAeroSpec {
    fn validate(&self, v: &mut Validator, prefix: &str) {
        v.positive(&format!("{prefix}.chord_m"), self.chord_m);
        v.positive(
            &format!("{prefix}.lift_slope_per_rad"),
            self.lift_slope_per_rad,
        );
        v.in_range(
            &format!("{prefix}.incidence_deg"),
            self.incidence_deg,
            -30.0,
            30.0,
        );
        let e = self.elastic_axis_aft_of_quarter_chord_m;
        let key = format!("{prefix}.elastic_axis_aft_of_quarter_chord_m");
        if !e.is_finite() || (self.chord_m.is_finite() && e.abs() > self.chord_m) {
            v.issue(
                &key,
                e,
                "must be finite and within one chord of the quarter chord",
            );
        }
        v.non_negative(&format!("{prefix}.drag_coefficient"), self.drag_coefficient);
        v.finite(
            &format!("{prefix}.moment_coefficient"),
            self.moment_coefficient,
        );
    }
}

/// Checks a mode's name (issues under `key`, e.g. `wing.modes[1].name`): a non-empty name of
/// letters, digits and '_' that no `earlier` mode has.
fn validate_mode_name<'a>(
    v: &mut Validator,
    key: &str,
    name: &str,
    mut earlier: impl Iterator<Item = &'a str>,
) {
    let name_ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !name_ok {
        v.issue(
            key,
            format!("{name:?}"),
            "must be a non-empty name of letters, digits and '_'",
        );
    }
    if earlier.any(|m| m == name) {
        v.issue(key, format!("{name:?}"), "names a mode twice");
    }
}

impl ModalWingSpec {
    fn validate(&self, v: &mut Validator, prefix: &str) {
        v.positive(&format!("{prefix}.span_m"), self.span_m);
        if self.modes.is_empty() {
            v.issue(
                &format!("{prefix}.modes"),
                "[]",
                "a modal wing needs at least one mode",
            );
        }
        for (i, mode) in self.modes.iter().enumerate() {
            let key = format!("{prefix}.modes[{i}]");
            let earlier = self.modes[..i].iter().map(|m| m.name.as_str());
            validate_mode_name(v, &format!("{key}.name"), &mode.name, earlier);
            match (mode.mass, mode.frequency_per_rev) {
                (Some(m), None) => v.positive(&format!("{key}.mass"), m),
                (None, Some(f)) => v.positive(&format!("{key}.frequency_per_rev"), f),
                (Some(m), Some(f)) => v.issue(
                    &format!("{key}.frequency_per_rev"),
                    f,
                    format!(
                        "give `mass` ({m}) or `frequency_per_rev` (the calibration finds the \
                         mass), not both"
                    ),
                ),
                (None, None) => v.issue(
                    &format!("{key}.mass"),
                    "",
                    "missing: give `mass`, or `frequency_per_rev` for the calibration to find it",
                ),
            }
            v.positive(&format!("{key}.stiffness"), mode.stiffness);
            match (mode.damping, mode.damping_ratio) {
                (Some(c), None) => v.non_negative(&format!("{key}.damping"), c),
                (None, Some(z)) => {
                    if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                        v.issue(&format!("{key}.damping_ratio"), z, "must lie in [0, 1)");
                    }
                }
                (Some(c), Some(z)) => v.issue(
                    &format!("{key}.damping_ratio"),
                    z,
                    format!(
                        "give `damping` ({c}) or `damping_ratio` (the calibration finds the \
                         damping), not both"
                    ),
                ),
                (None, None) => {}
            }
            match (mode.shape, mode.tip_shape) {
                (Some(_), Some(_)) => v.issue(
                    &format!("{key}.tip_shape"),
                    format!("{:?}", mode.tip_shape.unwrap_or_default()),
                    "give either `shape` or `tip_shape`, not both",
                ),
                (None, None) => v.issue(
                    &format!("{key}.shape"),
                    "",
                    "missing: give `shape` (vertical_bending, chordwise_bending, torsion, \
                     rigid_flap, rigid_lag, rigid_pitch) or `tip_shape` (six numbers)",
                ),
                (None, Some(tip)) => {
                    let text = format!("{tip:?}");
                    if tip.iter().any(|x| !x.is_finite()) {
                        v.issue(
                            &format!("{key}.tip_shape"),
                            text,
                            "must be six finite numbers",
                        );
                    } else if tip.iter().all(|x| *x == 0.0) {
                        v.issue(&format!("{key}.tip_shape"), text, "must not be all zero");
                    }
                }
                (Some(_), None) => {}
            }
        }
        if let Some(tilt) = self.calibration_tilt_deg {
            let key = format!("{prefix}.calibration_tilt_deg");
            let (lo, hi) = crate::model::input::ranges::TILT_DEG;
            if !self.has_targets() {
                v.issue(
                    &key,
                    tilt,
                    "only with modes given by target (frequency_per_rev or damping_ratio)",
                );
            } else if !(tilt.is_finite() && (lo..=hi).contains(&tilt)) {
                v.issue(&key, tilt, format!("must lie in [{lo}, {hi}] deg"));
            }
        }
        self.validate_strip_aero(v, prefix);
    }
}

impl BeamSectionSpec {
    fn validate(&self, v: &mut Validator, prefix: &str) {
        v.positive(
            &format!("{prefix}.mass_per_length_kg_m"),
            self.mass_per_length_kg_m,
        );
        v.positive(&format!("{prefix}.ei_vertical_n_m2"), self.ei_vertical_n_m2);
        v.positive(
            &format!("{prefix}.ei_chordwise_n_m2"),
            self.ei_chordwise_n_m2,
        );
        v.positive(&format!("{prefix}.gj_n_m2"), self.gj_n_m2);
        v.positive(&format!("{prefix}.ea_n"), self.ea_n);
        v.positive(
            &format!("{prefix}.torsional_inertia_kg_m"),
            self.torsional_inertia_kg_m,
        );
        v.finite(
            &format!("{prefix}.cg_aft_of_elastic_axis_m"),
            self.cg_aft_of_elastic_axis_m,
        );
    }
}

/// Largest number of beam elements accepted (the matrices are dense).
pub const MAX_BEAM_ELEMENTS: usize = 200;

impl BeamWingSpec {
    fn validate(&self, v: &mut Validator, prefix: &str) {
        v.positive(&format!("{prefix}.span_m"), self.span_m);
        if !(1..=MAX_BEAM_ELEMENTS).contains(&self.elements) {
            v.issue(
                &format!("{prefix}.elements"),
                self.elements,
                format!("must lie in [1, {MAX_BEAM_ELEMENTS}]"),
            );
        }
        match (&self.properties, &self.property_table) {
            (Some(_), Some(_)) => v.issue(
                &format!("{prefix}.property_table"),
                "",
                "give either `properties` (uniform) or `property_table`, not both",
            ),
            (None, None) => v.issue(
                &format!("{prefix}.properties"),
                "",
                "missing: give `properties` (uniform) or `property_table`",
            ),
            (Some(p), None) => p.validate(v, &format!("{prefix}.properties")),
            (None, Some(table)) => self.validate_table(v, prefix, table),
        }
        if let Some(damping) = &self.damping {
            let key = format!("{prefix}.damping");
            match damping {
                BeamDampingSpec::Modal { ratio } => {
                    if !(ratio.is_finite() && *ratio >= 0.0 && *ratio < 1.0) {
                        v.issue(&format!("{key}.ratio"), ratio, "must lie in [0, 1)");
                    }
                }
                BeamDampingSpec::Rayleigh {
                    mass_coefficient_per_s,
                    stiffness_coefficient_s,
                } => {
                    v.non_negative(
                        &format!("{key}.mass_coefficient_per_s"),
                        *mass_coefficient_per_s,
                    );
                    v.non_negative(
                        &format!("{key}.stiffness_coefficient_s"),
                        *stiffness_coefficient_s,
                    );
                }
            }
        }
        v.non_negative(&format!("{prefix}.tip_mass_kg"), self.tip_mass_kg);
        for (i, inertia) in self.tip_inertia_kg_m2.iter().enumerate() {
            v.non_negative(&format!("{prefix}.tip_inertia_kg_m2[{i}]"), *inertia);
        }
        if let Some(n) = self.reduce_to_modes {
            let total = beam::DOFS_PER_NODE * self.elements;
            if n == 0 || n > total {
                v.issue(
                    &format!("{prefix}.reduce_to_modes"),
                    n,
                    format!("must lie in [1, {total}] (6 coordinates per free node)"),
                );
            }
        }
        self.validate_strip_aero(v, prefix);
    }

    fn validate_table(&self, v: &mut Validator, prefix: &str, table: &[BeamStationSpec]) {
        let key = format!("{prefix}.property_table");
        if table.len() < 2 {
            v.issue(
                &key,
                table.len(),
                "needs at least two stations (root and tip)",
            );
            return;
        }
        for (i, station) in table.iter().enumerate() {
            let skey = format!("{key}[{i}]");
            station.section.validate(v, &skey);
            let y = station.station_m;
            if i == 0 && y != 0.0 {
                v.issue(
                    &format!("{skey}.station_m"),
                    y,
                    "the first station must be the root, 0",
                );
            }
            let increasing = i == 0
                || y.partial_cmp(&table[i - 1].station_m) == Some(std::cmp::Ordering::Greater);
            if !increasing {
                v.issue(
                    &format!("{skey}.station_m"),
                    y,
                    "stations must increase strictly",
                );
            }
            if i == table.len() - 1
                && self.span_m.is_finite()
                && (y - self.span_m).abs() > 1e-9 * self.span_m.abs().max(1.0)
            {
                v.issue(
                    &format!("{skey}.station_m"),
                    y,
                    format!("the last station must be the tip, span_m = {}", self.span_m),
                );
            }
        }
    }
}
