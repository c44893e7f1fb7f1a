//! A synthetic airfoil: section coefficients over the full circle of angle of attack from a
//! documented engineering model, used to build C81 tables where no public table can be had.
//!
//! The model, for angle of attack `alpha` (wrapped into [-180, 180) deg) and Mach number `M`
//! (a symmetric section, so `C_l` is odd and `C_d` even in alpha):
//!
//! - **Attached flow** (`|alpha| <= alpha_s(M)`): `C_l = a(M) alpha` with the Prandtl-Glauert
//!   lift slope `a(M) = a_0 / sqrt(1 - M^2)`, `M` capped at
//!   [`SyntheticAirfoil::compressibility_mach_limit`] (beyond it the rule over-predicts the
//!   slope); `C_d = c_d0 + d_2 alpha^2`; `C_m = c_m0`.
//! - **Stall** at `alpha_s(M) = max(alpha_s0 + (d alpha_s / dM) M, alpha_s,min)`, blended into
//!   the separated model over [`SyntheticAirfoil::stall_transition_deg`] by the C1 smoothstep
//!   `s = 3x^2 - 2x^3`, `x = (|alpha| - alpha_s) / transition` clipped to [0, 1]: every
//!   coefficient is `(1 - s) attached + s separated`. The lift peaks just past `alpha_s`.
//! - **Separated flow** (flat plate, Hoerner's *Fluid-Dynamic Drag* and *Fluid-Dynamic Lift*
//!   for the 2-D plate normal to the flow, C_D ~ 2): `C_l = A sin 2 alpha`,
//!   `C_d = c_d,base(alpha) + C_D90 sin^2 alpha`, with the base drag rising smoothly from `c_d0`
//!   at 0 deg to the reversed-flow value at 180 deg,
//!   `c_d,base = c_d0 + (c_d180 - c_d0)(1 - cos alpha) / 2`; the centre of pressure moves from
//!   the quarter chord at 0 deg through mid-chord at 90 deg to the three-quarter chord at 180
//!   deg, `x_cp / c = 0.5 - 0.25 cos alpha`, so `C_m = -(x_cp/c - 1/4) C_N` with the normal
//!   force of the section's final lift and drag, `C_N = C_l cos alpha + C_d sin alpha`.
//! - **Reversed flow** (near +-180 deg, a thin airfoil flying backwards): the separated model
//!   holds there, so `C_l(180 deg + delta) = A sin 2 delta`: the lift slope at 180 deg has the
//!   same sign as at 0 deg and the flat plate's magnitude `2A` per rad, and the moment about the
//!   quarter chord is set by the load at the three-quarter chord.
//! - **Compressibility drag**: Korn's equation for the drag-divergence Mach number,
//!   `M_dd = kappa_A - t/c - |C_l| / 10`, and Lock's fourth-power law above the critical Mach
//!   number, `Delta C_d = 20 (M - M_cr)^4` with `M_cr = M_dd - (0.1 / 80)^(1/3)`, so that
//!   `dC_d/dM = 0.1` at `M_dd` (the definition of drag divergence). Both as given in W. H.
//!   Mason's *Transonic Aerodynamics of Airfoils and Wings* notes (Virginia Tech).
//!
//! The separated and reversed-flow coefficients do not depend on Mach number.

use crate::model::input::{InputError, Validator};

use super::SectionCoefficients;
use super::c81::{C81Data, C81Table, CoefficientGrid};

/// Parameters of the synthetic airfoil model (see the module documentation for the formulas).
#[derive(Clone, Debug, PartialEq)]
pub struct SyntheticAirfoil {
    /// Name written into the C81 header (at most 30 characters).
    pub name: String,
    /// Thickness ratio t/c (enters the drag-divergence Mach number).
    pub thickness_ratio: f64,
    /// Korn's technology factor kappa_A: 0.87 for conventional (NACA 6-series-like) sections,
    /// 0.95 for supercritical ones.
    pub korn_factor: f64,
    /// Incompressible lift-curve slope a_0, per rad.
    pub lift_slope_per_rad: f64,
    /// Mach number above which the Prandtl-Glauert factor is held constant.
    pub compressibility_mach_limit: f64,
    /// Stall angle at Mach 0, deg.
    pub stall_alpha_deg: f64,
    /// Change of the stall angle per unit Mach number, deg (negative: earlier stall).
    pub stall_alpha_per_mach_deg: f64,
    /// Smallest stall angle at any Mach number, deg.
    pub min_stall_alpha_deg: f64,
    /// Width of the blend from attached to separated flow, deg.
    pub stall_transition_deg: f64,
    /// Zero-lift profile drag coefficient c_d0.
    pub drag_coefficient: f64,
    /// Quadratic profile drag rise in attached flow d_2, per rad^2.
    pub drag_quadratic_per_rad2: f64,
    /// Profile drag coefficient at 180 deg (reversed flow, sharp edge leading).
    pub reversed_drag_coefficient: f64,
    /// Flat-plate lift amplitude A in `C_l = A sin 2 alpha`.
    pub flat_plate_lift_amplitude: f64,
    /// Drag coefficient of the plate normal to the flow, C_D90 (Hoerner: about 2 in 2-D flow).
    pub flat_plate_normal_drag: f64,
    /// Quarter-chord moment coefficient in attached flow c_m0.
    pub moment_coefficient: f64,
}

impl SyntheticAirfoil {
    /// The baseline rotor section: a thin symmetric 12 % section (NACA 0012-like values).
    ///
    /// Values: a_0 = 5.73 per rad (0.1 per deg); stall at 14 deg at Mach 0, 10 deg earlier per
    /// unit Mach, never below 4 deg, over a 4 deg transition; c_d0 = 0.008, d_2 = 0.4 per rad^2
    /// (attached-flow polar of rotor-analysis practice), 0.02 at 180 deg; flat plate A = 1.1,
    /// C_D90 = 2.0; kappa_A = 0.87, giving M_dd = 0.75 at zero lift; Prandtl-Glauert up to
    /// Mach 0.8. All are assumed, not measured.
    #[must_use]
    pub fn thin_symmetric_12() -> Self {
        Self {
            name: "SYNTHETIC THIN 12% PG+PLATE".to_string(),
            thickness_ratio: 0.12,
            korn_factor: 0.87,
            lift_slope_per_rad: 5.73,
            compressibility_mach_limit: 0.8,
            stall_alpha_deg: 14.0,
            stall_alpha_per_mach_deg: -10.0,
            min_stall_alpha_deg: 4.0,
            stall_transition_deg: 4.0,
            drag_coefficient: 0.008,
            drag_quadratic_per_rad2: 0.4,
            reversed_drag_coefficient: 0.02,
            flat_plate_lift_amplitude: 1.1,
            flat_plate_normal_drag: 2.0,
            moment_coefficient: 0.0,
        }
    }

    /// The same section without Mach dependence, for studies that isolate compressibility:
    /// Prandtl-Glauert off (limit Mach 0), stall angle independent of Mach, Korn factor 1.0
    /// (drag rise only above helical Mach 0.77 at zero lift). All else as
    /// [`Self::thin_symmetric_12`].
    #[must_use]
    pub fn thin_symmetric_12_incompressible() -> Self {
        Self {
            name: "SYNTHETIC THIN 12% NO MACH".to_string(),
            korn_factor: 1.0,
            compressibility_mach_limit: 0.0,
            stall_alpha_per_mach_deg: 0.0,
            ..Self::thin_symmetric_12()
        }
    }

    /// Checks every parameter; messages name the parameter as key.
    pub fn validate(&self) -> Result<(), InputError> {
        let mut v = Validator::new("<synthetic airfoil>");
        if self.name.chars().count() > 30 || !self.name.is_ascii() {
            v.issue("name", &self.name, "at most 30 ASCII characters");
        }
        v.in_range("thickness_ratio", self.thickness_ratio, 0.0, 0.5);
        v.in_range("korn_factor", self.korn_factor, 0.5, 1.0);
        v.positive("lift_slope_per_rad", self.lift_slope_per_rad);
        v.in_range(
            "compressibility_mach_limit",
            self.compressibility_mach_limit,
            0.0,
            0.95,
        );
        v.in_range("stall_alpha_deg", self.stall_alpha_deg, 1.0, 45.0);
        v.finite("stall_alpha_per_mach_deg", self.stall_alpha_per_mach_deg);
        v.in_range(
            "min_stall_alpha_deg",
            self.min_stall_alpha_deg,
            0.5,
            self.stall_alpha_deg,
        );
        v.in_range("stall_transition_deg", self.stall_transition_deg, 0.1, 45.0);
        v.non_negative("drag_coefficient", self.drag_coefficient);
        v.non_negative("drag_quadratic_per_rad2", self.drag_quadratic_per_rad2);
        v.non_negative("reversed_drag_coefficient", self.reversed_drag_coefficient);
        v.positive("flat_plate_lift_amplitude", self.flat_plate_lift_amplitude);
        v.positive("flat_plate_normal_drag", self.flat_plate_normal_drag);
        v.finite("moment_coefficient", self.moment_coefficient);
        v.finish()
    }

    /// Prandtl-Glauert lift slope `a_0 / sqrt(1 - M^2)`, per rad, Mach capped at
    /// [`Self::compressibility_mach_limit`].
    #[must_use]
    pub fn lift_slope_at(&self, mach: f64) -> f64 {
        let m = mach.clamp(0.0, self.compressibility_mach_limit);
        self.lift_slope_per_rad / (1.0 - m * m).sqrt()
    }

    /// Stall angle at a Mach number, deg.
    #[must_use]
    pub fn stall_alpha_deg_at(&self, mach: f64) -> f64 {
        (self.stall_alpha_deg + self.stall_alpha_per_mach_deg * mach).max(self.min_stall_alpha_deg)
    }

    /// Korn's drag-divergence Mach number at a lift coefficient.
    #[must_use]
    pub fn drag_divergence_mach(&self, lift: f64) -> f64 {
        self.korn_factor - self.thickness_ratio - lift.abs() / 10.0
    }

    /// Lock's fourth-power compressibility drag increment.
    #[must_use]
    pub fn wave_drag(&self, mach: f64, lift: f64) -> f64 {
        let critical = self.drag_divergence_mach(lift) - (0.1_f64 / 80.0).cbrt();
        if mach > critical {
            20.0 * (mach - critical).powi(4)
        } else {
            0.0
        }
    }

    /// Fraction of separated flow `s` in [0, 1] at an angle of attack (deg, wrapped).
    #[must_use]
    pub fn separation(&self, alpha_deg: f64, mach: f64) -> f64 {
        let x = ((alpha_deg.abs() - self.stall_alpha_deg_at(mach)) / self.stall_transition_deg)
            .clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    }

    /// The model's coefficients at `alpha_deg` (any value; wrapped into [-180, 180)) and Mach.
    #[must_use]
    pub fn coefficients_deg(&self, alpha_deg: f64, mach: f64) -> SectionCoefficients<f64> {
        let alpha_deg = super::c81::wrap_deg(alpha_deg);
        let alpha = alpha_deg.to_radians();
        let (sin_a, cos_a) = alpha.sin_cos();
        let s = self.separation(alpha_deg, mach);

        let base_drag = self.drag_coefficient
            + (self.reversed_drag_coefficient - self.drag_coefficient) * (1.0 - cos_a) / 2.0;
        let plate_lift = self.flat_plate_lift_amplitude * (2.0 * alpha).sin();
        let plate_drag = base_drag + self.flat_plate_normal_drag * sin_a * sin_a;

        let attached_lift = self.lift_slope_at(mach) * alpha;
        let attached_drag = base_drag + self.drag_quadratic_per_rad2 * alpha * alpha;

        let lift = (1.0 - s) * attached_lift + s * plate_lift;
        let drag = (1.0 - s) * attached_drag + s * plate_drag + self.wave_drag(mach, lift);
        // Separated flow: the whole normal force acts at the moving centre of pressure.
        let normal = lift * cos_a + drag * sin_a;
        let plate_moment = -0.25 * (1.0 - cos_a) * normal;
        let moment = (1.0 - s) * self.moment_coefficient + s * plate_moment;
        SectionCoefficients { lift, drag, moment }
    }

    /// Mach numbers of the generated tables: 0 to 0.9 in 11 columns, finer where the drag rises.
    #[must_use]
    pub fn table_mach_numbers() -> Vec<f64> {
        vec![0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9]
    }

    /// Angles of attack of the generated tables, deg: -180 to 180 in 87 rows; 1 deg steps over
    /// +-20 (attached flow and stall), 2 deg to +-30, 10 deg to +-150, 5 deg to +-180 (reversed
    /// flow).
    #[must_use]
    pub fn table_alpha_deg() -> Vec<f64> {
        let mut positive: Vec<f64> = (1..=20).map(f64::from).collect();
        positive.extend((11..=15).map(|k| f64::from(2 * k)));
        positive.extend((4..=15).map(|k| f64::from(10 * k)));
        positive.extend((31..=36).map(|k| f64::from(5 * k)));
        let mut alpha: Vec<f64> = positive.iter().rev().map(|a| -a).collect();
        alpha.push(0.0);
        alpha.extend(positive);
        alpha
    }

    /// The model sampled on the given grid as C81 data (one grid for all three coefficients).
    #[must_use]
    pub fn sample(&self, mach: &[f64], alpha_deg: &[f64]) -> C81Data {
        let grid = |pick: fn(&SectionCoefficients<f64>) -> f64| {
            CoefficientGrid::sample(mach, alpha_deg, |a, m| pick(&self.coefficients_deg(a, m)))
        };
        C81Data {
            name: self.name.clone(),
            lift: grid(|c| c.lift),
            drag: grid(|c| c.drag),
            moment: grid(|c| c.moment),
        }
    }

    /// The C81 table on [`Self::table_mach_numbers`] x [`Self::table_alpha_deg`].
    pub fn table(&self) -> Result<C81Table, InputError> {
        self.validate()?;
        C81Table::new(
            self.sample(&Self::table_mach_numbers(), &Self::table_alpha_deg()),
            &format!("<synthetic airfoil {}>", self.name),
        )
    }

    /// Provenance lines for the comment block after the tables: the model and every parameter.
    #[must_use]
    pub fn provenance(&self) -> Vec<String> {
        vec![
            "SYNTHETIC airfoil table: not measured data. Generated by tiltsweep".to_string(),
            "(src/model/airfoil/synthetic.rs, SyntheticAirfoil; see docs/airfoils.md).".to_string(),
            "Model: attached flow C_l = a0/sqrt(1-M^2) alpha (Prandtl-Glauert),".to_string(),
            "  C_d = cd0 + d2 alpha^2, C_m = cm0; stall at alpha_s(M) with a smoothstep"
                .to_string(),
            "  blend to a flat plate (Hoerner): C_l = A sin 2a, C_d = cd_base + CD90 sin^2 a,"
                .to_string(),
            "  x_cp/c = 0.5 - 0.25 cos a; reversed flow near 180 deg as the flat plate;"
                .to_string(),
            "  drag rise: Korn M_dd = kA - t/c - |C_l|/10, Lock dC_d = 20 (M - M_cr)^4."
                .to_string(),
            format!(
                "Parameters: t/c = {}, kA = {}, a0 = {} /rad, PG Mach limit = {},",
                self.thickness_ratio,
                self.korn_factor,
                self.lift_slope_per_rad,
                self.compressibility_mach_limit
            ),
            format!(
                "  alpha_s = {} deg {:+} deg/Mach (min {} deg), transition {} deg,",
                self.stall_alpha_deg,
                self.stall_alpha_per_mach_deg,
                self.min_stall_alpha_deg,
                self.stall_transition_deg
            ),
            format!(
                "  cd0 = {}, d2 = {} /rad^2, cd(180) = {}, A = {}, CD90 = {}, cm0 = {}.",
                self.drag_coefficient,
                self.drag_quadratic_per_rad2,
                self.reversed_drag_coefficient,
                self.flat_plate_lift_amplitude,
                self.flat_plate_normal_drag,
                self.moment_coefficient
            ),
        ]
    }
}
