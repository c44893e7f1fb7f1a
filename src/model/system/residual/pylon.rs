//! The rigid pylon's inertial loads, carried to the hub.

use super::HubLoads;
use super::frames::Frames;
use crate::model::kinematics::Vec3;
use crate::model::scalar::Real;
use crate::model::system::PylonModel;

/// Adds the pylon's inertial force and moment (about the hub) to `hub`.
#[inline(always)]
pub(super) fn add_pylon_loads<T: Real>(
    pylon: &PylonModel,
    frames: &Frames<T>,
    hub: &mut HubLoads<T>,
) {
    if pylon.mass_kg > 0.0 || pylon.inertia.iter().any(|i| *i > 0.0) {
        let cg = frames.pylon_frame.offset(Vec3::cst(0.0, 0.0, pylon.cg_m));
        let force = -cg.acceleration.scale_f(pylon.mass_kg);
        let rot_m = &cg.orientation;
        let w_b = rot_m.apply_t(cg.angular_velocity);
        let a_b = rot_m.apply_t(cg.angular_acceleration);
        let [ix, iy, iz] = pylon.inertia;
        let iw = Vec3::new(w_b.x * ix, w_b.y * iy, w_b.z * iz);
        let ia = Vec3::new(a_b.x * ix, a_b.y * iy, a_b.z * iz);
        let moment = -rot_m.apply(ia + w_b.cross(iw));
        hub.force = hub.force + force;
        hub.moment = hub.moment + moment + (cg.position - frames.hub.position).cross(force);
    }
}
