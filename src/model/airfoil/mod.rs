//! Airfoil section aerodynamics: the analytic airfoil, C81 tables, and the synthetic model the
//! shipped tables were built from (MODEL.md section 3).
//!
//! The rotor asks an [`Airfoil`] for [`SectionCoefficients`] at an angle of attack (rad, any
//! value: the full circle is covered, reversed flow included) and a Mach number. The aircraft
//! file chooses the airfoil with an [`AirfoilSpec`].

pub mod c81;
pub mod synthetic;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::model::input::{InputError, Validator};
use crate::model::scalar::Real;

pub use c81::{C81Data, C81Table, Coefficient, CoefficientGrid, CoefficientTable};
pub use synthetic::SyntheticAirfoil;

/// Section lift, drag and quarter-chord moment coefficients.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionCoefficients<T> {
    /// Lift coefficient C_l, normal to the local flow.
    pub lift: T,
    /// Drag coefficient C_d, along the local flow.
    pub drag: T,
    /// Pitching-moment coefficient C_m about the quarter chord, nose up positive.
    pub moment: T,
}

/// The airfoil of a blade section.
#[derive(Clone, Debug, PartialEq)]
pub enum Airfoil {
    /// The analytic airfoil of MODEL.md section 3, valid over +-180 deg:
    /// `C_l = (a/2) sin 2 alpha`, `C_d = c_d0`, `C_m = c_m0`, independent of Mach number.
    /// Its small-angle lift slope is `a`.
    Analytic {
        /// Lift-curve slope a at small angles, per rad.
        lift_slope_per_rad: f64,
        /// Constant drag coefficient c_d0.
        drag_coefficient: f64,
        /// Constant quarter-chord moment coefficient c_m0.
        moment_coefficient: f64,
    },
    /// A C81 table, interpolated bilinearly in alpha and Mach.
    Table(Arc<C81Table>),
}

impl Airfoil {
    /// Section coefficients at angle of attack `alpha_rad` and Mach number `mach`; derivatives
    /// with respect to both come through `T` (for a table: those of the bilinear patch
    /// containing the point).
    #[inline(always)]
    pub fn coefficients<T: Real>(&self, alpha_rad: T, mach: T) -> SectionCoefficients<T> {
        self.coefficients_with(alpha_rad, mach, T::sin_values)
    }

    /// [`Self::coefficients`], with the library values of the analytic model's `sin(2 alpha)`
    /// from `sin_values` (which must return [`Real::sin_values`] of its argument, e.g. from a
    /// cache of earlier calls).
    #[inline(always)]
    pub fn coefficients_with<T: Real>(
        &self,
        alpha_rad: T,
        mach: T,
        sin_values: impl FnOnce(f64) -> (f64, f64),
    ) -> SectionCoefficients<T> {
        match self {
            Self::Analytic {
                lift_slope_per_rad,
                drag_coefficient,
                moment_coefficient,
            } => SectionCoefficients {
                lift: {
                    let double = alpha_rad * 2.0;
                    let (s, c) = sin_values(double.re());
                    double.sin_with(s, c) * (lift_slope_per_rad / 2.0)
                },
                drag: T::cst(*drag_coefficient),
                moment: T::cst(*moment_coefficient),
            },
            Self::Table(table) => table.coefficients(alpha_rad, mach),
        }
    }
}

/// The airfoil entry of an aircraft file:
/// `{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.01 }` (optional
/// `moment_coefficient`, default 0) or `{ model = "c81", file = "NAME.c81" }` with the path
/// relative to the aircraft file's directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum AirfoilSpec {
    /// [`Airfoil::Analytic`].
    Analytic {
        /// Lift-curve slope a at small angles, per rad.
        lift_slope_per_rad: f64,
        /// Constant drag coefficient c_d0.
        drag_coefficient: f64,
        /// Constant quarter-chord moment coefficient c_m0.
        #[serde(default)]
        moment_coefficient: f64,
    },
    /// A C81 file.
    C81 {
        /// Path of the C81 file, relative to the aircraft file's directory (or absolute).
        file: PathBuf,
    },
}

impl AirfoilSpec {
    /// Records every unphysical value under key prefix `key` (e.g. `rotor.airfoil`), so that
    /// the aircraft loader reports it with its own file name.
    pub fn check(&self, key: &str, v: &mut Validator) {
        match self {
            Self::Analytic {
                lift_slope_per_rad,
                drag_coefficient,
                moment_coefficient,
            } => {
                v.positive(&format!("{key}.lift_slope_per_rad"), *lift_slope_per_rad);
                v.non_negative(&format!("{key}.drag_coefficient"), *drag_coefficient);
                v.finite(&format!("{key}.moment_coefficient"), *moment_coefficient);
            }
            Self::C81 { file } => {
                if file.as_os_str().is_empty() {
                    v.issue(&format!("{key}.file"), "\"\"", "name a C81 file");
                }
            }
        }
    }

    /// The airfoil; a C81 path is resolved against `base_dir` (the aircraft file's directory)
    /// and read and validated, its errors naming that file. Values of an analytic airfoil are
    /// checked with keys `airfoil.*`; call [`Self::check`] first to report them under the
    /// aircraft file's name and key path.
    pub fn load(&self, base_dir: &Path) -> Result<Airfoil, InputError> {
        let mut v = Validator::new(format!("{}/<aircraft file>", base_dir.display()));
        self.check("airfoil", &mut v);
        v.finish()?;
        match self {
            Self::Analytic {
                lift_slope_per_rad,
                drag_coefficient,
                moment_coefficient,
            } => Ok(Airfoil::Analytic {
                lift_slope_per_rad: *lift_slope_per_rad,
                drag_coefficient: *drag_coefficient,
                moment_coefficient: *moment_coefficient,
            }),
            Self::C81 { file } => {
                let path = base_dir.join(file);
                // The resolved path, so a message names the table the user must open.
                let path = std::path::absolute(&path).unwrap_or(path);
                Ok(Airfoil::Table(Arc::new(C81Table::read(&path)?)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_parses_both_forms_and_rejects_unknown_keys() {
        #[derive(Deserialize)]
        struct Holder {
            airfoil: AirfoilSpec,
        }
        let analytic: Holder = toml::from_str(
            "airfoil = { model = \"analytic\", lift_slope_per_rad = 5.7, drag_coefficient = 0.01 }",
        )
        .expect("analytic");
        assert_eq!(
            analytic.airfoil,
            AirfoilSpec::Analytic {
                lift_slope_per_rad: 5.7,
                drag_coefficient: 0.01,
                moment_coefficient: 0.0
            }
        );
        let table: Holder =
            toml::from_str("airfoil = { model = \"c81\", file = \"assets/airfoils/x.c81\" }")
                .expect("c81");
        assert_eq!(
            table.airfoil,
            AirfoilSpec::C81 {
                file: PathBuf::from("assets/airfoils/x.c81")
            }
        );
        for bad in [
            "airfoil = { model = \"analytic\", lift_slope_per_rad = 5.7, drag_coefficient = 0.01, \
             lift_slop = 1 }",
            "airfoil = { model = \"c81\", file = \"x.c81\", mach = 3 }",
            "airfoil = { model = \"xfoil\", file = \"x.c81\" }",
            "airfoil = { model = \"analytic\", lift_slope_per_rad = 5.7 }",
        ] {
            assert!(toml::from_str::<Holder>(bad).is_err(), "accepted: {bad}");
        }
    }

    #[test]
    fn spec_check_names_key_and_value() {
        let spec = AirfoilSpec::Analytic {
            lift_slope_per_rad: -1.0,
            drag_coefficient: 0.01,
            moment_coefficient: 0.0,
        };
        let mut v = Validator::new("a.toml");
        spec.check("rotor.airfoil", &mut v);
        let err = v.finish().expect_err("negative slope");
        assert_eq!(err.issues[0].key, "rotor.airfoil.lift_slope_per_rad");
        assert_eq!(err.issues[0].value, "-1");
        assert_eq!(err.issues[0].file, "a.toml");
    }
}
