//! Units of input tables copied from other codes' decks: SI, or the English engineering units of
//! CAMRAD decks (ft, slug, lb, s). Conversions are exact by definition of the units
//! (1 ft = 0.3048 m, 1 lb = 0.45359237 kg x 9.80665 m/s^2, 1 slug = 1 lb s^2 / ft).

use serde::{Deserialize, Serialize};

/// Metres per foot (exact).
pub const M_PER_FT: f64 = 0.3048;
/// Newtons per pound-force (exact: 0.45359237 kg x 9.80665 m/s^2).
pub const N_PER_LB: f64 = 0.453_592_37 * 9.806_65;
/// Kilograms per slug (1 lb s^2 / ft).
pub const KG_PER_SLUG: f64 = N_PER_LB / M_PER_FT;

/// The unit system of a deck table (`units = "si"` or `units = "ft_slug_lb"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeckUnits {
    /// Metres, kilograms, newtons, seconds.
    #[default]
    Si,
    /// Feet, slugs, pounds-force, seconds (CAMRAD decks).
    FtSlugLb,
}

impl DeckUnits {
    /// Metres per length unit.
    #[must_use]
    pub fn length_m(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::FtSlugLb => M_PER_FT,
        }
    }
    /// Kilograms per mass unit.
    #[must_use]
    pub fn mass_kg(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::FtSlugLb => KG_PER_SLUG,
        }
    }
    /// Newtons per force unit.
    #[must_use]
    pub fn force_n(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::FtSlugLb => N_PER_LB,
        }
    }
    /// SI value (kg/m) of one mass-per-length unit (slug/ft).
    #[must_use]
    pub fn mass_per_length(self) -> f64 {
        self.mass_kg() / self.length_m()
    }
    /// SI value (N m^2) of one bending-stiffness unit (lb ft^2).
    #[must_use]
    pub fn bending_stiffness(self) -> f64 {
        self.force_n() * self.length_m() * self.length_m()
    }
    /// SI value (N m) of one moment unit (ft lb), also of a rotational spring per rad.
    #[must_use]
    pub fn moment(self) -> f64 {
        self.force_n() * self.length_m()
    }
    /// SI value (kg m^2) of one mass moment of inertia unit (slug ft^2).
    #[must_use]
    pub fn inertia(self) -> f64 {
        self.mass_kg() * self.length_m() * self.length_m()
    }
    /// The name written in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Si => "si",
            Self::FtSlugLb => "ft_slug_lb",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn english_units_match_the_handbook_values() {
        // NIST SP 811 appendix B: 1 slug = 14.593 90 kg, 1 lbf = 4.448 222 N,
        // 1 slug ft^2 = 1.355 818 kg m^2, 1 lbf ft = 1.355 818 N m.
        assert!((KG_PER_SLUG - 14.593_90).abs() < 1e-5);
        assert!((N_PER_LB - 4.448_222).abs() < 1e-6);
        assert!((DeckUnits::FtSlugLb.inertia() - 1.355_818).abs() < 1e-6);
        assert!((DeckUnits::FtSlugLb.moment() - 1.355_818).abs() < 1e-6);
        assert_eq!(DeckUnits::Si.bending_stiffness(), 1.0);
    }
}
