//! The finite-element beam wing: Euler-Bernoulli bending in two planes with Hermite cubic
//! elements, torsion and extension with linear elements, consistent mass, clamped root,
//! optional tip mass and inertia, optional modal reduction.
//!
//! Coordinates per free node `k = 1..=elements` (node 0 is the clamped root), in this order:
//! `w` (vertical, m), `w'` (= `theta_x`, rad), `v` (chordwise, aft +, m), `v'` (= `-theta_z`),
//! `phi` (torsion, nose-up +, rad), `u` (spanwise extension, m).
//!
//! Energies per unit length (paper eq. 11-12 with our signs; the centre of gravity lies
//! `x_cg` aft of the elastic axis, so a nose-up twist lowers it by `x_cg phi`):
//! `T = 1/2 [m (v'^2 + u'^2 + (w' - x_cg phi')^2) + I_cg phi'^2]` (dots: time rates),
//! `U = 1/2 [EI_v w''^2 + EI_c v''^2 + GJ phi'^2 + EA u'^2]` (primes: span derivatives).
//! The elastic axis is taken as the tension and shear-centre axis, so the stiffness does not
//! couple the four motions; only the CG offset couples heave and torsion, through the mass.

use crate::model::piecewise;
use nalgebra::{DMatrix, DVector};

use crate::model::quadrature::hermite;

use super::aero::StripAero;
use super::{
    BeamDampingSpec, BeamSectionSpec, BeamWingSpec, SpanShapes, WingError, WingMotion,
    WingStructure, gauss_legendre, numbered_names,
};

/// Coordinates per free node.
pub(crate) const DOFS_PER_NODE: usize = 6;
const W: usize = 0;
const W_SLOPE: usize = 1;
const V: usize = 2;
const V_SLOPE: usize = 3;
const PHI: usize = 4;
const U: usize = 5;

/// Gauss points per element for the matrices: exact for the cubic-cubic mass integrand with
/// linearly varying properties (degree 7).
const MATRIX_GAUSS_POINTS: usize = 4;

/// Sectional properties at one point, interpolated.
#[derive(Clone, Copy, Debug)]
struct Section {
    mass: f64,
    ei_vertical: f64,
    ei_chordwise: f64,
    gj: f64,
    ea: f64,
    inertia_cg: f64,
    cg_aft: f64,
}

impl From<&BeamSectionSpec> for Section {
    fn from(s: &BeamSectionSpec) -> Self {
        Self {
            mass: s.mass_per_length_kg_m,
            ei_vertical: s.ei_vertical_n_m2,
            ei_chordwise: s.ei_chordwise_n_m2,
            gj: s.gj_n_m2,
            ea: s.ea_n,
            inertia_cg: s.torsional_inertia_kg_m,
            cg_aft: s.cg_aft_of_elastic_axis_m,
        }
    }
}

/// Properties at `y`: uniform, or linear between table stations.
fn section_at(spec: &BeamWingSpec, y: f64) -> Section {
    if let Some(p) = &spec.properties {
        return Section::from(p);
    }
    let table = spec.property_table.as_deref().unwrap_or(&[]);
    let i = piecewise::segment_by(table.len(), |k| table[k].station_m, y);
    let (a, b) = (&table[i], &table[i + 1]);
    let t = piecewise::fraction(a.station_m, b.station_m, y).clamp(0.0, 1.0);
    let (sa, sb) = (Section::from(&a.section), Section::from(&b.section));
    Section {
        mass: piecewise::lerp(sa.mass, sb.mass, t),
        ei_vertical: piecewise::lerp(sa.ei_vertical, sb.ei_vertical, t),
        ei_chordwise: piecewise::lerp(sa.ei_chordwise, sb.ei_chordwise, t),
        gj: piecewise::lerp(sa.gj, sb.gj, t),
        ea: piecewise::lerp(sa.ea, sb.ea, t),
        inertia_cg: piecewise::lerp(sa.inertia_cg, sb.inertia_cg, t),
        cg_aft: piecewise::lerp(sa.cg_aft, sb.cg_aft, t),
    }
}

/// Global index of coordinate `local` (0..6) at node `node`, or `None` at the clamped root.
fn global(node: usize, local: usize) -> Option<usize> {
    (node > 0).then(|| DOFS_PER_NODE * (node - 1) + local)
}

/// Visits every physical coordinate that moves the section at `y` with its section shape
/// `[heave, chordwise, torsion, extension]` per unit coordinate.
pub(crate) fn for_each_active_dof(
    elements: usize,
    span_m: f64,
    y: f64,
    mut visit: impl FnMut(usize, [f64; 4]),
) {
    let h = span_m / elements as f64;
    let e = ((y / h).floor() as usize).min(elements - 1);
    let xi = ((y - e as f64 * h) / h).clamp(0.0, 1.0);
    let (hv, _, _) = hermite(xi, h);
    let lin = [1.0 - xi, xi];
    for (side, node) in [e, e + 1].into_iter().enumerate() {
        let (value, slope) = (hv[2 * side], hv[2 * side + 1]);
        let entries = [
            (W, [value, 0.0, 0.0, 0.0]),
            (W_SLOPE, [slope, 0.0, 0.0, 0.0]),
            (V, [0.0, value, 0.0, 0.0]),
            (V_SLOPE, [0.0, slope, 0.0, 0.0]),
            (PHI, [0.0, 0.0, lin[side], 0.0]),
            (U, [0.0, 0.0, 0.0, lin[side]]),
        ];
        for (local, shape) in entries {
            if let Some(g) = global(node, local) {
                visit(g, shape);
            }
        }
    }
}

/// Section shape of one physical coordinate at `y`.
pub(crate) fn physical_dof_shape(elements: usize, span_m: f64, dof: usize, y: f64) -> [f64; 4] {
    let mut out = [0.0; 4];
    for_each_active_dof(elements, span_m, y, |g, shape| {
        if g == dof {
            out = shape;
        }
    });
    out
}

fn motion_of_local(local: usize) -> WingMotion {
    match local {
        W | W_SLOPE => WingMotion::Vertical,
        V | V_SLOPE => WingMotion::Chordwise,
        PHI => WingMotion::Torsion,
        _ => WingMotion::Extension,
    }
}

/// Assembles the consistent mass and stiffness of the clamped beam, without tip body.
fn assemble(spec: &BeamWingSpec) -> Result<(DMatrix<f64>, DMatrix<f64>), WingError> {
    let elements = spec.elements;
    let n = DOFS_PER_NODE * elements;
    let h = spec.span_m / elements as f64;
    let (gx, gw) = gauss_legendre(MATRIX_GAUSS_POINTS)?;
    let mut mass = DMatrix::zeros(n, n);
    let mut stiffness = DMatrix::zeros(n, n);
    // Element-local interpolation rows over the 12 element coordinates (node a then node b).
    let mut heave = [0.0; 12];
    let mut curv_w = [0.0; 12];
    let mut chord = [0.0; 12];
    let mut curv_v = [0.0; 12];
    let mut twist = [0.0; 12];
    let mut twist_rate = [0.0; 12];
    let mut ext = [0.0; 12];
    let mut ext_rate = [0.0; 12];
    let mut map = [None; 12];
    for e in 0..elements {
        for side in 0..2 {
            for local in 0..DOFS_PER_NODE {
                map[side * DOFS_PER_NODE + local] = global(e + side, local);
            }
        }
        for (x, wq) in gx.iter().zip(&gw) {
            let xi = 0.5 * (x + 1.0);
            let weight = 0.5 * wq * h;
            let sec = section_at(spec, (e as f64 + xi) * h);
            let (hv, _, hc) = hermite(xi, h);
            let lin = [1.0 - xi, xi];
            for side in 0..2 {
                let o = side * DOFS_PER_NODE;
                heave[o + W] = hv[2 * side];
                heave[o + W_SLOPE] = hv[2 * side + 1];
                curv_w[o + W] = hc[2 * side];
                curv_w[o + W_SLOPE] = hc[2 * side + 1];
                chord[o + V] = hv[2 * side];
                chord[o + V_SLOPE] = hv[2 * side + 1];
                curv_v[o + V] = hc[2 * side];
                curv_v[o + V_SLOPE] = hc[2 * side + 1];
                twist[o + PHI] = lin[side];
                twist_rate[o + PHI] = if side == 0 { -1.0 / h } else { 1.0 / h };
                ext[o + U] = lin[side];
                ext_rate[o + U] = if side == 0 { -1.0 / h } else { 1.0 / h };
            }
            let inertia_ea = sec.inertia_cg + sec.mass * sec.cg_aft * sec.cg_aft;
            for i in 0..12 {
                let Some(gi) = map[i] else { continue };
                for j in 0..12 {
                    let Some(gj) = map[j] else { continue };
                    let m = sec.mass
                        * (heave[i] * heave[j] + chord[i] * chord[j] + ext[i] * ext[j])
                        + inertia_ea * twist[i] * twist[j]
                        - sec.mass * sec.cg_aft * (heave[i] * twist[j] + twist[i] * heave[j]);
                    let k = sec.ei_vertical * curv_w[i] * curv_w[j]
                        + sec.ei_chordwise * curv_v[i] * curv_v[j]
                        + sec.gj * twist_rate[i] * twist_rate[j]
                        + sec.ea * ext_rate[i] * ext_rate[j];
                    mass[(gi, gj)] += weight * m;
                    stiffness[(gi, gj)] += weight * k;
                }
            }
        }
    }
    Ok((mass, stiffness))
}

/// Tip map of the physical coordinates: `u_x = v`, `u_y = u`, `u_z = w`, `theta_x = w'`,
/// `theta_y = phi`, `theta_z = -v'` at the tip node.
fn physical_tip_map(elements: usize) -> DMatrix<f64> {
    let n = DOFS_PER_NODE * elements;
    let mut t = DMatrix::zeros(6, n);
    let tip = |local| DOFS_PER_NODE * (elements - 1) + local;
    t[(0, tip(V))] = 1.0;
    t[(1, tip(U))] = 1.0;
    t[(2, tip(W))] = 1.0;
    t[(3, tip(W_SLOPE))] = 1.0;
    t[(4, tip(PHI))] = 1.0;
    t[(5, tip(V_SLOPE))] = -1.0;
    t
}

/// Builds the beam wing (the spec is already validated).
pub(crate) fn build(spec: &BeamWingSpec) -> Result<WingStructure, WingError> {
    let elements = spec.elements;
    let n = DOFS_PER_NODE * elements;
    let (mut mass, stiffness) = assemble(spec)?;
    let tip_motion_matrix = physical_tip_map(elements);
    // Tip body: kinetic energy 1/2 t'^T diag(m, m, m, Ixx, Iyy, Izz) t', t = T q.
    let [ixx, iyy, izz] = spec.tip_inertia_kg_m2;
    let tip_mass = spec.tip_mass_kg;
    let tip_body = DMatrix::from_diagonal(&DVector::from_vec(vec![
        tip_mass, tip_mass, tip_mass, ixx, iyy, izz,
    ]));
    mass += tip_motion_matrix.transpose() * &tip_body * &tip_motion_matrix;

    let mut dof_names = Vec::with_capacity(n);
    let mut dof_motion = Vec::with_capacity(n);
    let mut dof_is_rotation = Vec::with_capacity(n);
    let labels = ["w", "w'", "v", "v'", "phi", "u"];
    for node in 1..=elements {
        for (local, label) in labels.iter().enumerate() {
            dof_names.push(format!("wing.n{node}.{label}"));
            dof_motion.push(motion_of_local(local));
            dof_is_rotation.push(matches!(local, W_SLOPE | V_SLOPE | PHI));
        }
    }
    let mut wing = WingStructure {
        dof_names,
        dof_motion,
        dof_is_rotation,
        dofs_are_beam_nodes: true,
        damping: DMatrix::zeros(n, n),
        mass,
        stiffness,
        tip_motion_matrix,
        span_m: spec.span_m,
        shapes: SpanShapes::Beam {
            elements,
            reduction: None,
        },
        aero: None,
    };
    let needs_modes = spec.reduce_to_modes.is_some()
        || matches!(spec.damping, Some(BeamDampingSpec::Modal { .. }));
    let modes = if needs_modes {
        Some(wing.natural_modes()?)
    } else {
        None
    };
    wing.damping = match (&spec.damping, &modes) {
        (
            Some(BeamDampingSpec::Rayleigh {
                mass_coefficient_per_s,
                stiffness_coefficient_s,
            }),
            _,
        ) => &wing.mass * *mass_coefficient_per_s + &wing.stiffness * *stiffness_coefficient_s,
        (Some(BeamDampingSpec::Modal { ratio }), Some(modes)) => {
            // C = M Phi diag(2 zeta omega) Phi^T M, so that Phi^T C Phi = diag(2 zeta omega).
            let diag =
                DVector::from_iterator(n, modes.frequencies_rad_s.iter().map(|w| 2.0 * ratio * w));
            let m_phi = &wing.mass * &modes.shapes;
            &m_phi * DMatrix::from_diagonal(&diag) * m_phi.transpose()
        }
        // No damping, or (unreachable) modal damping without modes.
        (None | Some(BeamDampingSpec::Modal { .. }), _) => DMatrix::zeros(n, n),
    };
    if let (Some(kept), Some(modes)) = (spec.reduce_to_modes, modes) {
        let phi = modes.shapes.columns(0, kept).into_owned();
        let motion: Vec<WingMotion> = modes.motion[..kept].to_vec();
        let names = numbered_names(&motion);
        wing.mass = phi.transpose() * &wing.mass * &phi;
        wing.stiffness = phi.transpose() * &wing.stiffness * &phi;
        wing.damping = phi.transpose() * &wing.damping * &phi;
        wing.tip_motion_matrix = &wing.tip_motion_matrix * &phi;
        wing.dof_names = names.iter().map(|s| format!("wing.{s}")).collect();
        wing.dof_is_rotation = motion.iter().map(|m| *m == WingMotion::Torsion).collect();
        wing.dof_motion = motion;
        wing.shapes = SpanShapes::Beam {
            elements,
            reduction: Some(phi),
        };
    }
    if let Some(a) = spec.strip_aero() {
        let mut aero = StripAero::new_beam(a, spec.span_m, elements, wing.n_dofs())?;
        aero.tabulate(&wing);
        wing.aero = Some(aero);
    }
    Ok(wing)
}
