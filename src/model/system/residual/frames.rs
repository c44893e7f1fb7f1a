//! Frames of the residual: the wing tip moved by the wing coordinates, the pylon tilted about
//! it, the hub on the shaft.

use crate::model::kinematics::{Frame, Motion, Vec3};
use crate::model::scalar::Real;
use crate::model::system::{FlightCondition, Model};

/// The frames of one evaluation (inertial components).
pub(super) struct Frames<T> {
    /// The moved tip.
    pub tip_frame: Frame<T>,
    /// The axes of the tip's three rotation joints: x of the undeformed tip, y' after the
    /// rotation about x, z'' after the rotation about y'.
    pub tip_joint_axes: [Vec3<T>; 3],
    /// The pylon: the tip rotated by `-alpha_p` about y.
    pub pylon_frame: Frame<T>,
    /// The hub on the shaft.
    pub hub: Frame<T>,
    /// Shaft x (downstream, blade azimuth psi = 0).
    pub shaft_x: Vec3<T>,
    /// Shaft y.
    pub shaft_y: Vec3<T>,
    /// Shaft z (the rotor axis).
    pub shaft_z: Vec3<T>,
}

/// The frames from the wing coordinates `q`, their psi-rates `v` and accelerations `acc`.
#[inline(always)]
pub(super) fn frames<T: Real>(
    model: &Model,
    cond: &FlightCondition,
    q: &[T],
    v: &[T],
    acc: &[T],
) -> Frames<T> {
    let omega = model.rotor.omega_rad_s;
    let (wstart, _) = model.layout.wing;
    let mut tip = [Motion::<T>::default(); 6];
    // A rigid support has no structure and no wing coordinates: the tip stays put.
    if let Some(structure) = &model.wing.structure {
        for (k, coord) in model.wing.coordinates.iter().enumerate() {
            let s = coord.si_per_unit;
            let qv = q[wstart + k] * s;
            let qd = v[wstart + k] * (s * omega);
            let qa = acc[wstart + k] * (s * omega * omega);
            for (j, t) in tip.iter_mut().enumerate() {
                let m = structure.tip_motion_matrix[(j, k)];
                if m != 0.0 {
                    t.value += qv * m;
                    t.rate += qd * m;
                    t.accel += qa * m;
                }
            }
        }
    }
    let tip_base = Frame::<T>::inertial().offset(Vec3::cst(0.0, model.wing.span_m, 0.0));
    let rotated_x = tip_base
        .slide(0, tip[0])
        .slide(1, tip[1])
        .slide(2, tip[2])
        .rotate(0, tip[3]);
    let rotated_xy = rotated_x.rotate(1, tip[4]);
    let tip_frame = rotated_xy.rotate(2, tip[5]);
    // Slides keep the orientation, so these are the joint axes of the rotations above.
    let tip_joint_axes = [
        tip_base.orientation.col(0),
        rotated_x.orientation.col(1),
        rotated_xy.orientation.col(2),
    ];
    let tilt = Motion::new(
        T::cst(-cond.tilt_rad),
        T::cst(-cond.tilt_rate_rad_s),
        T::cst(-cond.tilt_accel_rad_s2),
    );
    let pylon_frame = tip_frame.rotate(1, tilt);
    let hub = pylon_frame.offset(Vec3::cst(0.0, 0.0, model.pylon.length_m));
    let shaft_z = hub.orientation.col(2);
    let shaft_x = hub.orientation.col(0);
    let shaft_y = hub.orientation.col(1);
    Frames {
        tip_frame,
        tip_joint_axes,
        pylon_frame,
        hub,
        shaft_x,
        shaft_y,
        shaft_z,
    }
}
