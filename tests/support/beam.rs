//! A uniform cantilever beam wing without damping or aerodynamics.

use tiltsweep::model::wing::{BeamSectionSpec, BeamWingSpec};

/// Span and section properties of a uniform beam wing (SI units).
#[derive(Clone, Copy, Debug)]
pub struct UniformBeam {
    /// Span (m).
    pub span_m: f64,
    /// Mass per length (kg/m).
    pub mass_kg_m: f64,
    /// Vertical bending stiffness EI (N m^2).
    pub ei_vertical: f64,
    /// Chordwise bending stiffness EI (N m^2).
    pub ei_chordwise: f64,
    /// Torsional stiffness GJ (N m^2).
    pub gj: f64,
    /// Axial stiffness EA (N).
    pub ea: f64,
    /// Torsional inertia per length (kg m).
    pub torsional_inertia: f64,
    /// Centre of gravity aft of the elastic axis (m).
    pub cg_aft_m: f64,
}

impl UniformBeam {
    /// The section properties.
    pub fn section(&self) -> BeamSectionSpec {
        BeamSectionSpec {
            mass_per_length_kg_m: self.mass_kg_m,
            ei_vertical_n_m2: self.ei_vertical,
            ei_chordwise_n_m2: self.ei_chordwise,
            gj_n_m2: self.gj,
            ea_n: self.ea,
            torsional_inertia_kg_m: self.torsional_inertia,
            cg_aft_of_elastic_axis_m: self.cg_aft_m,
        }
    }

    /// The wing with `elements` elements and a tip body, not reduced, no damping, no
    /// aerodynamics.
    pub fn spec(
        &self,
        elements: usize,
        tip_mass_kg: f64,
        tip_inertia_kg_m2: [f64; 3],
    ) -> BeamWingSpec {
        BeamWingSpec {
            span_m: self.span_m,
            elements,
            properties: Some(self.section()),
            property_table: None,
            damping: None,
            tip_mass_kg,
            tip_inertia_kg_m2,
            reduce_to_modes: None,
            aerodynamics: false,
            aero: None,
        }
    }
}
