//! The wing rows: the loads at the tip projected on the tip joints, then on the wing
//! coordinates by the tip mode shapes (paper eq. 29), plus strip aerodynamics and the
//! structural terms.

use super::HubLoads;
use super::frames::Frames;
use crate::model::kinematics::Vec3;
use crate::model::scalar::Real;
use crate::model::system::{FlightCondition, Model};

/// Writes the wing's generalized forces (SI virtual work) into `gen_force`.
#[inline(always)]
pub(super) fn wing_forces<T: Real>(
    model: &Model,
    cond: &FlightCondition,
    q: &[T],
    v: &[T],
    acc: &[T],
    frames: &Frames<T>,
    hub: &HubLoads<T>,
    gen_force: &mut [T],
) {
    // A rigid support has no structure and no wing coordinates: no wing rows.
    let Some(structure) = &model.wing.structure else {
        return;
    };
    let (wstart, wcount) = model.layout.wing;
    let omega = model.rotor.omega_rad_s;
    let omega_r = omega * model.rotor.radius_m;
    let rho = model.density;
    let m_tip = hub.moment + (frames.hub.position - frames.tip_frame.position).cross(hub.force);
    // Joint axes of the tip chain: slides along the root axes, then x, y', z''.
    let [axis_x, axis_y, axis_z] = frames.tip_joint_axes;
    let axes = [
        (true, Vec3::unit(0)),
        (true, Vec3::unit(1)),
        (true, Vec3::unit(2)),
        (false, axis_x),
        (false, axis_y),
        (false, axis_z),
    ];
    let mut q_tip = [T::zero(); 6];
    for (j, (is_slide, axis)) in axes.iter().enumerate() {
        q_tip[j] = if *is_slide {
            axis.dot(hub.force)
        } else {
            axis.dot(m_tip)
        };
    }
    // Quasi-steady strip aerodynamics of the wing (airplane mode matters).
    let mut wing_aero = [T::zero(); 64];
    if structure.has_aerodynamics() {
        let mut q_si = [T::zero(); 64];
        let mut qd_si = [T::zero(); 64];
        for k in 0..wcount {
            let s = model.wing.coordinates[k].si_per_unit;
            q_si[k] = q[wstart + k] * s;
            qd_si[k] = v[wstart + k] * (s * omega);
        }
        structure.aero_generalized_forces(
            &q_si[..wcount],
            &qd_si[..wcount],
            T::cst(cond.speed_ratio * omega_r),
            rho,
            &mut wing_aero[..wcount],
        );
    }
    for k in 0..wcount {
        let mut qk = wing_aero[k];
        for (j, qt) in q_tip.iter().enumerate() {
            let m = structure.tip_motion_matrix[(j, k)];
            if m != 0.0 {
                qk += *qt * m;
            }
        }
        // Structural terms (SI).
        let mut structural = T::zero();
        for l in 0..wcount {
            let sl = model.wing.coordinates[l].si_per_unit;
            let (mm, cc, kk) = (
                structure.mass[(k, l)],
                structure.damping[(k, l)],
                structure.stiffness[(k, l)],
            );
            if mm != 0.0 {
                structural += acc[wstart + l] * (mm * sl * omega * omega);
            }
            if cc != 0.0 {
                structural += v[wstart + l] * (cc * sl * omega);
            }
            if kk != 0.0 {
                structural += q[wstart + l] * (kk * sl);
            }
        }
        gen_force[wstart + k] = (qk - structural) * model.wing.coordinates[k].si_per_unit;
    }
}
