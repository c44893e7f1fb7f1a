//! One blade: its flap and lag motion from the multi-blade coordinates, the inertial loads of
//! the rigid blade, the blade-element aerodynamic loads (paper eq. 13-15), the hinge
//! generalized forces projected on the multi-blade coordinates, and its loads at the hub.

use super::HubLoads;
use super::frames::Frames;
use super::inflow::InducedFlow;
use crate::model::kinematics::{Motion, Vec3};
use crate::model::scalar::Real;
use crate::model::system::{Controls, Model, ModelError};
use crate::stability::mbc::MultiBlade;
use std::f64::consts::PI;

/// What every blade of one evaluation shares.
pub(super) struct BladeInputs<'a, T> {
    /// Reference azimuth psi (blade 0).
    pub psi: f64,
    /// Second-order coordinates `q`, their psi-rates `v` and accelerations `acc`.
    pub q: &'a [T],
    /// psi-rates of `q`.
    pub v: &'a [T],
    /// psi-accelerations of `q`.
    pub acc: &'a [T],
    /// Blade pitch controls.
    pub controls: &'a Controls<T>,
    /// The frames.
    pub frames: &'a Frames<T>,
    /// The induced flow.
    pub flow: &'a InducedFlow<'a, T>,
    /// Free stream (m/s), inertial.
    pub free_stream: Vec3<T>,
    /// Uniform induced velocity (m/s), inertial (used without a dynamic wake).
    pub induced: Vec3<T>,
    /// Scale of the Peters-He load projections, `1 / (rho Omega^2 R^3)`.
    pub load_scale: f64,
    /// The gimbal's tilt from its moment balance, when the blades bend relative to it in the
    /// cyclic modes (`rotor.cyclic_blade_bending`; [`gimbal_tilt`]).
    pub gimbal: Option<GimbalTilt<T>>,
    /// With the rotor-speed degree of freedom: the rotor's azimuth perturbation `psi_s` (rad)
    /// and its first two psi-derivatives. Every blade then sits at `psi_i + psi_s` and turns at
    /// `Omega (1 + psi_s')`; the multi-blade coordinates keep the nominal azimuths `psi_i`.
    pub rotor_azimuth: Option<[T; 3]>,
}

/// A blade's azimuth as the swashplate and the wake see it, with its time rate and
/// acceleration: the nominal `psi_i` at `Omega` (plain numbers), or `psi_i + psi_s` on the
/// drive train (the model's scalar).
#[derive(Clone, Copy)]
enum BladeAzimuth<T> {
    /// `(sin psi_i, cos psi_i)` at the rotor speed.
    Nominal(f64, f64),
    /// The azimuth `psi_i + psi_s` (rad), its `(sin, cos)`, its time rate (rad/s) and
    /// acceleration (rad/s^2).
    Perturbed {
        angle: T,
        sin: T,
        cos: T,
        rate: T,
        accel: T,
    },
}

impl<T: Real> BladeAzimuth<T> {
    /// Blade `psi_i`'s azimuth with the rotor's azimuth perturbation `rotor_azimuth`, if any.
    #[inline(always)]
    fn new(psi_i: f64, omega: f64, rotor_azimuth: Option<[T; 3]>) -> Self {
        match rotor_azimuth {
            None => {
                let (sin, cos) = psi_i.sin_cos();
                Self::Nominal(sin, cos)
            }
            Some([angle, rate, accel]) => {
                let angle = angle + psi_i;
                let (sin, cos) = angle.sin_cos();
                Self::Perturbed {
                    angle,
                    sin,
                    cos,
                    rate: (rate + 1.0) * omega,
                    accel: accel * (omega * omega),
                }
            }
        }
    }

    /// The blade's azimuth as a rotation of the hub frame: angle (rad), rate (rad/s) and
    /// acceleration (rad/s^2); `psi_i` and `omega` are the nominal azimuth and rotor speed.
    #[inline(always)]
    fn motion(&self, psi_i: f64, omega: f64) -> Motion<T> {
        match *self {
            Self::Nominal(..) => Motion::new(T::cst(psi_i), T::cst(omega), T::zero()),
            Self::Perturbed {
                angle, rate, accel, ..
            } => Motion::new(angle, rate, accel),
        }
    }

    /// The commanded pitch of the swashplate `theta_0 + theta_1c cos + theta_1s sin` at this
    /// azimuth (rad), its time rate (rad/s) and the cyclic part's time acceleration (rad/s^2).
    #[inline(always)]
    fn commanded_pitch(&self, controls: &Controls<T>, omega: f64) -> [T; 3] {
        match *self {
            Self::Nominal(sin_psi, cos_psi) => {
                let (theta, rate) = controls_pitch(controls, sin_psi, cos_psi, omega);
                let accel = -((controls.cyclic_cos * cos_psi + controls.cyclic_sin * sin_psi)
                    * (omega * omega));
                [theta, rate, accel]
            }
            Self::Perturbed {
                sin,
                cos,
                rate,
                accel,
                ..
            } => {
                let cyclic = controls.cyclic_cos * cos + controls.cyclic_sin * sin;
                let cyclic_slope = controls.cyclic_sin * cos - controls.cyclic_cos * sin;
                [
                    controls.collective + cyclic,
                    cyclic_slope * rate,
                    cyclic_slope * accel - cyclic * (rate * rate),
                ]
            }
        }
    }
}

/// The tilt `(g_c, g_s)` of a massless gimbal (rad; blade `i` sees
/// `g_c cos psi_i + g_s sin psi_i`) and its psi-rate.
#[derive(Clone, Copy)]
pub(super) struct GimbalTilt<T> {
    /// Tilt `(g_c, g_s)` (rad).
    tilt: [T; 2],
    /// Its psi-rate (rad per rad of azimuth).
    rate: [T; 2],
}

impl<T: Real> GimbalTilt<T> {
    /// The tilt seen by a blade at azimuth `psi_i` and its psi-rate.
    #[inline(always)]
    fn at_blade(&self, sin_psi: f64, cos_psi: f64) -> (T, T) {
        let [g_c, g_s] = self.tilt;
        let [r_c, r_s] = self.rate;
        (
            g_c * cos_psi + g_s * sin_psi,
            r_c * cos_psi + r_s * sin_psi + (g_s * cos_psi - g_c * sin_psi),
        )
    }
}

/// The spring matrix `[K_bb, K_bx, K_xx]` (N m/rad) of the blade's flexure at the commanded
/// pitch `theta`: the elastic springs' matrix, or the diagonal bending and lag springs.
#[inline(always)]
fn flexure_matrix<T: Real>(model: &Model, theta: T) -> [T; 3] {
    let rot = &model.rotor;
    match &rot.elastic {
        Some(elastic) => elastic.matrix(theta),
        None => [
            T::cst(rot.hub.bending_spring_n_m_per_rad),
            T::zero(),
            T::cst(rot.lag_spring),
        ],
    }
}

/// The commanded pitch of a blade at azimuth `psi_i` (rad) and its time rate (rad/s).
#[inline(always)]
fn controls_pitch<T: Real>(
    controls: &Controls<T>,
    sin_psi: f64,
    cos_psi: f64,
    omega: f64,
) -> (T, T) {
    (
        controls.collective + controls.cyclic_cos * cos_psi + controls.cyclic_sin * sin_psi,
        (controls.cyclic_sin * cos_psi - controls.cyclic_cos * sin_psi) * omega,
    )
}

/// The tilt of a massless gimbal on which the blades bend (`rotor.cyclic_blade_bending`,
/// `model::gimbal`): the gimbal spring `K_g` balances the flexures' root moments,
/// `K_g g = sum_i m_i c_i`, `c_i = (cos psi_i, sin psi_i)`,
/// `m_i = K_bb,i (beta_i - g . c_i - beta_p) + K_bx,i xi_i`, so
/// `(K_g 1 + sum_i K_bb,i c_i c_i^T) g = sum_i (K_bb,i (beta_i - beta_p) + K_bx,i xi_i) c_i`.
/// The psi-rate differentiates that system with the blade azimuths and the coordinates'
/// rates, the springs held at their values (their change with the cyclic pitch's rate only
/// enters the unsteady pitch-rate terms through the pitch-flap coupling; it is neglected).
#[inline(always)]
pub(super) fn gimbal_tilt<T: Real>(
    model: &Model,
    inputs: &BladeInputs<'_, T>,
    gimbal_spring_n_m_per_rad: f64,
) -> Result<GimbalTilt<T>, ModelError> {
    let rot = &model.rotor;
    let nb = rot.blades;
    let k_g = T::cst(gimbal_spring_n_m_per_rad);
    // Symmetric 2 x 2 matrices as [a_cc, a_cs, a_ss], with their psi-derivatives.
    let (mut a, mut a_rate) = ([k_g, T::zero(), k_g], [T::zero(); 3]);
    let (mut b, mut b_rate) = ([T::zero(); 2], [T::zero(); 2]);
    for blade in 0..nb {
        let psi_i = inputs.psi + 2.0 * PI * blade as f64 / nb as f64;
        let (sn, cs) = psi_i.sin_cos();
        let basis = BladeBasis::new(model, blade, inputs.psi);
        let beta = blade_motion(model.layout.flap, &basis, inputs);
        let xi = blade_motion(model.layout.lag, &basis, inputs);
        let [theta, _, _] = BladeAzimuth::new(psi_i, rot.omega_rad_s, inputs.rotor_azimuth)
            .commanded_pitch(inputs.controls, rot.omega_rad_s);
        let [k_bb, k_bx, _] = flexure_matrix(model, theta);
        let moment = k_bb * (beta[0] - rot.precone_rad) + k_bx * xi[0];
        let moment_rate = k_bb * beta[1] + k_bx * xi[1];
        a[0] += k_bb * (cs * cs);
        a[1] += k_bb * (cs * sn);
        a[2] += k_bb * (sn * sn);
        a_rate[0] += k_bb * (-2.0 * cs * sn);
        a_rate[1] += k_bb * (cs * cs - sn * sn);
        a_rate[2] += k_bb * (2.0 * cs * sn);
        b[0] += moment * cs;
        b[1] += moment * sn;
        b_rate[0] += moment_rate * cs - moment * sn;
        b_rate[1] += moment_rate * sn + moment * cs;
    }
    let det = a[0] * a[2] - a[1] * a[1];
    if !(det.is_finite() && det.re() > 0.0) {
        return Err(ModelError::NonFinite {
            quantity: "gimbal moment balance",
            location: format!(
                "psi = {:.1} deg (gimbal and blade bending springs both zero?)",
                inputs.psi.to_degrees()
            ),
        });
    }
    let solve = |r: [T; 2]| {
        [
            (a[2] * r[0] - a[1] * r[1]) / det,
            (a[0] * r[1] - a[1] * r[0]) / det,
        ]
    };
    let tilt = solve(b);
    let rate = solve([
        b_rate[0] - (a_rate[0] * tilt[0] + a_rate[1] * tilt[1]),
        b_rate[1] - (a_rate[1] * tilt[0] + a_rate[2] * tilt[1]),
    ]);
    Ok(GimbalTilt { tilt, rate })
}

/// The library values of one blade section's two transcendental calls, the inflow angle's
/// `atan2` and the analytic airfoil's `sin(2 alpha)` ([`Real::sin_values`]), with the bit
/// patterns of their arguments. The dual-number evaluations of one Jacobian see the same
/// values, so all but the first take them from here; a call with other arguments computes
/// them and replaces the entry. Either way the result is the library's, bit for bit.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SectionCalls {
    inflow_angle: Option<([u64; 2], f64)>,
    double_alpha: Option<(u64, (f64, f64))>,
}

impl SectionCalls {
    /// `y.atan2(x)`.
    #[inline(always)]
    fn atan2(&mut self, y: f64, x: f64) -> f64 {
        let key = [y.to_bits(), x.to_bits()];
        match self.inflow_angle {
            Some((k, angle)) if k == key => angle,
            _ => {
                let angle = y.atan2(x);
                self.inflow_angle = Some((key, angle));
                angle
            }
        }
    }

    /// `T::sin_values(a)`.
    #[inline(always)]
    fn sin_values<T: Real>(&mut self, a: f64) -> (f64, f64) {
        match self.double_alpha {
            Some((k, values)) if k == a.to_bits() => values,
            _ => {
                let values = T::sin_values(a);
                self.double_alpha = Some((a.to_bits(), values));
                values
            }
        }
    }
}

/// Adds blade `blade`'s hinge generalized forces to `gen_force` (projected on the multi-blade
/// coordinates), its loads at the hub to `hub` and its section loads to the Peters-He
/// projections `load_projections`; `calls` holds the library calls of its sections.
#[inline(always)]
pub(super) fn add_blade_loads<T: Real>(
    model: &Model,
    inputs: &BladeInputs<'_, T>,
    blade: usize,
    gen_force: &mut [T],
    hub_loads: &mut HubLoads<T>,
    load_projections: &mut [T],
    calls: &mut [SectionCalls],
) -> Result<(), ModelError> {
    let BladeInputs {
        psi,
        controls,
        frames,
        flow,
        free_stream,
        induced,
        load_scale,
        ..
    } = *inputs;
    let rot = &model.rotor;
    let layout = &model.layout;
    let omega = rot.omega_rad_s;
    let omega_r = omega * rot.radius_m;
    let nb = rot.blades;
    let (fstart, fcount) = layout.flap;
    let (lstart, lcount) = layout.lag;
    let hub = &frames.hub;
    let rho = model.density;
    let chord = rot.chord_m;
    let [s0, s1, s2] = rot.mass_moments;
    let theta_station = rot.collective_station;
    let psi_i = psi + 2.0 * PI * blade as f64 / nb as f64;
    let (sin_psi, cos_psi) = psi_i.sin_cos();
    // Blade angles and their psi-derivatives from the multi-blade coordinates.
    let basis = BladeBasis::new(model, blade, psi);
    let beta = blade_motion(layout.flap, &basis, inputs);
    let xi = blade_motion(layout.lag, &basis, inputs);
    // With pitch dynamics: the blade's feathering from the commanded pitch (rad) and its
    // psi-derivatives.
    let feathering = rot
        .pitch
        .as_ref()
        .map(|dynamics| (dynamics, blade_motion(layout.pitch, &basis, inputs)));
    let flap = Motion::new(-beta[0], -beta[1] * omega, -beta[2] * (omega * omega));
    let lag = Motion::new(-xi[0], -xi[1] * omega, -xi[2] * (omega * omega));
    let blade_azimuth = BladeAzimuth::new(psi_i, omega, inputs.rotor_azimuth);
    let az_frame = hub.rotate(2, blade_azimuth.motion(psi_i, omega));
    let flap_origin = az_frame.offset(Vec3::cst(rot.flap_hinge_m, 0.0, 0.0));
    let flap_frame = flap_origin.rotate(1, flap);
    let lag_origin = flap_frame.offset(Vec3::cst(rot.lag_hinge_m - rot.flap_hinge_m, 0.0, 0.0));
    let blade_frame = lag_origin.rotate(2, lag);
    let e_span = blade_frame.orientation.col(0);
    let e_lead = blade_frame.orientation.col(1);
    let e_norm = blade_frame.orientation.col(2);
    let w = blade_frame.angular_velocity;
    let b_acc = blade_frame.angular_acceleration.cross(e_span) + w.cross(w.cross(e_span));
    // Inertial loads of the rigid blade (exact: acceleration is linear along the span).
    let a0 = blade_frame.acceleration;
    let mut force = -(a0.scale_f(s0) + b_acc.scale_f(s1));
    let mut moment_lag = -(e_span.cross(a0).scale_f(s1) + e_span.cross(b_acc).scale_f(s2));
    // Pitch (rad) and its time rate (rad/s).
    let [theta_controls, theta_rate_controls, theta_accel_controls] =
        blade_azimuth.commanded_pitch(controls, omega);
    // With cyclic blade bending: the gimbal's tilt at this blade and the flexure's bending
    // `f = beta - g`, with their psi-rates.
    let gimbal_and_bending = inputs.gimbal.map(|tilt| {
        let (g, g_rate) = tilt.at_blade(sin_psi, cos_psi);
        (g, g_rate, beta[0] - g, beta[1] - g_rate)
    });
    // Per multi-blade coordinate: the flap spring moment and the pitch-flap coupling (equal
    // for every coordinate of an articulated hub; a gimbal's cyclic coordinates differ).
    let (spring_moment, pitch_from_flap, pitch_rate_from_flap) = match gimbal_and_bending {
        None => flap_spring_and_coupling(model, layout.flap, &basis, inputs),
        Some((g, g_rate, bent, bent_rate)) => {
            let hub = &rot.hub;
            (
                T::zero(),
                bent * hub.bending_pitch_flap + g * hub.gimbal_pitch_flap,
                bent_rate * hub.bending_pitch_flap + g_rate * hub.gimbal_pitch_flap,
            )
        }
    };
    // The couplings of a pitch-horn geometry at the commanded pitch (the constant couplings are
    // then zero): the pitch follows the blade's total flap and lag, and its rate includes the
    // couplings' change with the cyclic pitch.
    let horn = rot
        .pitch_horn
        .as_ref()
        .map(|geometry| geometry.couplings(theta_controls, rot.flap_hinge_m, rot.lag_hinge_m));
    let (theta_couplings, theta_rate_couplings) = match &horn {
        None => (
            -pitch_from_flap - xi[0] * rot.pitch_lag,
            -(pitch_rate_from_flap * omega) - xi[1] * (rot.pitch_lag * omega),
        ),
        Some(k) => (
            -(k.pitch_flap * beta[0] + k.pitch_lag * xi[0]),
            -((k.pitch_flap * beta[1] + k.pitch_lag * xi[1]) * omega
                + (k.pitch_flap_slope * beta[0] + k.pitch_lag_slope * xi[0]) * theta_rate_controls),
        ),
    };
    // The section loop works in the blade frame's components (span, lead, normal): every
    // vector that varies along the span is affine in the distance `s` from the lag hinge, so
    // its components are per-blade constants plus `s` times per-blade slopes, and a section
    // costs scalar operations only. The section velocity is `v_0 + s (w x e_span)`, its
    // acceleration `a_0 + s b_acc`; the relative wind is `air - velocity`.
    let basis_vectors = [e_span, e_lead, e_norm];
    let uniform_air = match &flow.wake {
        Some(_) => free_stream,
        None => free_stream + induced,
    };
    let rel_base = span_lead_norm(uniform_air - blade_frame.velocity, basis_vectors);
    let rel_slope = span_lead_norm(w.cross(e_span), basis_vectors);
    let shaft_z = span_lead_norm(frames.shaft_z, basis_vectors);
    let normal_acc_base = a0.dot(e_norm);
    let normal_acc_slope = b_acc.dot(e_norm);
    let frame_rate = [w.dot(e_span), w.dot(e_lead)];
    let (half_rho_chord, apparent_mass) = (0.5 * rho * chord, rho * PI * chord * chord / 4.0);
    let mut theta_common = theta_controls + theta_couplings;
    // The dynamic wake and this blade's azimuthal harmonics, shared by its sections.
    let wake_at_blade = flow.wake.as_ref().map(|wake| {
        let harmonics = match blade_azimuth {
            BladeAzimuth::Nominal(..) => {
                WakeHarmonics::Nominal(wake.model.azimuth_harmonics(psi_i))
            }
            BladeAzimuth::Perturbed { angle, .. } => {
                WakeHarmonics::Perturbed(wake.model.azimuth_harmonics_of(angle))
            }
        };
        (wake, harmonics)
    });
    let mut theta_rate = theta_rate_controls + theta_rate_couplings;
    // The feathering arm of the 3/4-chord pitch-rate term: the 3/4-chord point lies half a
    // chord behind the aerodynamic centre, which lies `x_A` behind the feathering axis.
    let mut pitch_rate_arm = 0.5 * chord;
    if let Some((dynamics, theta_e)) = &feathering {
        theta_common += theta_e[0];
        theta_rate += theta_e[1] * omega;
        pitch_rate_arm += dynamics.ac_offset_m;
        // The rigid body of the chordwise offsets and the torsional inertia, pitched by the
        // reference station's pitch (the line mass above does not feel the feathering).
        let theta_accel =
            pitch_acceleration(model, &basis, inputs, horn.as_ref(), theta_accel_controls)
                + theta_e[2] * (omega * omega);
        let (inertial_force, inertial_moment) = feathering_inertial_loads(
            dynamics,
            blade_frame.acceleration,
            [w, blade_frame.angular_acceleration],
            [e_span, e_lead, e_norm],
            [theta_common, theta_rate, theta_accel],
        );
        force = force + inertial_force;
        moment_lag = moment_lag + inertial_moment;
    }
    // Sums over the sections, blade components: the force, its first moment in `s` (the arm
    // is `s e_span`) and the pitching moment about `e_span`.
    let mut force_sum = [T::zero(); 3];
    let mut force_moment_sum = [T::zero(); 3];
    let mut pitch_moment_sum = T::zero();
    // With pitch dynamics: `sum (c_LE x f) ds` over the sections (blade components), whose
    // product with `-x_A` is the moment of the section loads acting at the aerodynamic centre.
    let mut offset_moment_sum = [T::zero(); 3];
    for (k, (&r, &wgt)) in rot.stations.iter().zip(&rot.weights).enumerate() {
        let s = r * rot.radius_m - rot.lag_hinge_m;
        let ds = wgt * rot.radius_m;
        let mut rel = [
            rel_base[0] - rel_slope[0] * s,
            rel_base[1] - rel_slope[1] * s,
            rel_base[2] - rel_slope[2] * s,
        ];
        if let Some((wake, harmonics)) = &wake_at_blade {
            let induced_down = match harmonics {
                WakeHarmonics::Nominal(h) => wake.model.inflow_with(wake.states, k, h),
                WakeHarmonics::Perturbed(h) => wake.model.inflow_with(wake.states, k, h),
            } * omega_r;
            for (c, z) in rel.iter_mut().zip(shaft_z) {
                *c -= z * induced_down;
            }
        }
        let section = Section {
            theta: theta_common + rot.twist_rad * (r - theta_station),
            theta_rate,
            normal_acceleration: normal_acc_base + normal_acc_slope * s,
            frame_rate,
        };
        let (f, m_pitch) = section_loads(
            model,
            &section,
            rel,
            [half_rho_chord, apparent_mass, chord, pitch_rate_arm],
            &mut calls[k],
        );
        if feathering.is_some() {
            let (sin_s, cos_s) = section.theta.sin_cos();
            let element = [cos_s * f[2] - sin_s * f[1], sin_s * f[0], -(cos_s * f[0])];
            for (sum, e) in offset_moment_sum.iter_mut().zip(element) {
                *sum += e * ds;
            }
        }
        if !(f.iter().all(|c| c.is_finite()) && m_pitch.is_finite()) {
            return Err(ModelError::NonFinite {
                quantity: "blade section load",
                location: format!(
                    "blade {blade}, r/R = {r:.3}, psi = {:.1} deg",
                    psi_i.to_degrees()
                ),
            });
        }
        if let Some((wake, harmonics)) = &wake_at_blade {
            let thrust_load = f[0] * shaft_z[0] + f[1] * shaft_z[1] + f[2] * shaft_z[2];
            let load = thrust_load * load_scale;
            match harmonics {
                WakeHarmonics::Nominal(h) => {
                    wake.model
                        .accumulate_load_with(load_projections, k, h, wgt, load);
                }
                WakeHarmonics::Perturbed(h) => {
                    wake.model
                        .accumulate_load_with(load_projections, k, h, wgt, load);
                }
            }
        }
        for c in 0..3 {
            let element = f[c] * ds;
            force_sum[c] += element;
            force_moment_sum[c] += element * s;
        }
        pitch_moment_sum += m_pitch * ds;
    }
    let blade_aero_force = from_components(force_sum, basis_vectors);
    let mut blade_aero_moment = e_span.cross(from_components(force_moment_sum, basis_vectors))
        + e_span.scale(pitch_moment_sum);
    if let Some((dynamics, _)) = &feathering {
        blade_aero_moment = blade_aero_moment
            - from_components(offset_moment_sum, basis_vectors).scale_f(dynamics.ac_offset_m);
    }
    force = force + blade_aero_force;
    moment_lag = moment_lag + blade_aero_moment;
    // Hinge spring moments: flap (before the sign of the generalized force), lag, and with
    // elastic coupling the bending flap moment that acts on the bending coordinates only.
    let (flap_spring_moment, lag_spring_moment, bending_spring_moment) =
        match (&rot.elastic, gimbal_and_bending) {
            (_, Some((_, _, bent, _))) => {
                // Cyclic blade bending: every flap coordinate is the blade's total flap and the
                // flexure's moment (which the gimbal's spring balances) acts on all of them.
                let [k_bb, k_bx, k_xx] = flexure_matrix(model, theta_controls);
                let strain = bent - rot.precone_rad;
                (
                    k_bb * strain + k_bx * xi[0],
                    k_bx * strain + k_xx * xi[0],
                    None,
                )
            }
            (None, None) => (
                spring_moment - rot.hub.bending_spring_n_m_per_rad * rot.precone_rad,
                xi[0] * rot.lag_spring,
                None,
            ),
            (Some(elastic), None) => {
                // The spring matrix at the commanded pitch acts on the bending flap (relaxed at
                // the precone) and the lag: the energy `(1/2) [b, x] K [b, x]^T` of the blade's
                // flexure. A gimbal's cyclic tilt does not strain the flexure, so the bending
                // moment is projected on the bending coordinates only, and the gimbal keeps its
                // own spring.
                let [k_bb, k_bx, k_xx] = elastic.matrix(theta_controls);
                let bending = bending_flap(model, layout.flap, &basis, inputs);
                let bent = bending - rot.precone_rad;
                (
                    spring_moment - bending * rot.hub.bending_spring_n_m_per_rad,
                    k_bx * bent + k_xx * xi[0],
                    Some(k_bb * bent + k_bx * xi[0]),
                )
            }
        };
    // Hinge generalized forces.
    let q_lag = -(lag_origin.orientation.col(2).dot(moment_lag))
        - (lag_spring_moment + xi[1] * (rot.lag_damper * omega));
    let moment_flap = moment_lag + (lag_origin.position - flap_origin.position).cross(force);
    let q_flap = -(flap_origin.orientation.col(1).dot(moment_flap)) - flap_spring_moment;
    for c in 0..fcount {
        let (b, _, _) = basis.at(c);
        let q = match bending_spring_moment {
            Some(m)
                if !rot
                    .hub
                    .is_gimbal(crate::model::gimbal::MultiBladeKind::from(
                        model.basis.coordinate(c),
                    )) =>
            {
                q_flap - m
            }
            _ => q_flap,
        };
        gen_force[fstart + c] += q * (b * model.basis.projection_weight(c));
    }
    for c in 0..lcount {
        let (b, _, _) = basis.at(c);
        gen_force[lstart + c] += q_lag * (b * model.basis.projection_weight(c));
    }
    if let Some((dynamics, theta_e)) = &feathering {
        add_feathering_forces(
            model,
            &basis,
            (dynamics, theta_e),
            horn.as_ref(),
            e_span.dot(moment_lag),
            gen_force,
        );
    }
    let to_hub = flap_origin.position - hub.position;
    hub_loads.force = hub_loads.force + force;
    hub_loads.moment = hub_loads.moment + moment_flap + to_hub.cross(force);
    hub_loads.aero_force = hub_loads.aero_force + blade_aero_force;
    let lag_to_hub = lag_origin.position - hub.position;
    hub_loads.aero_moment =
        hub_loads.aero_moment + blade_aero_moment + lag_to_hub.cross(blade_aero_force);
    Ok(())
}

/// A blade's azimuthal harmonics for the dynamic wake: at the nominal azimuth (`f64`) or at
/// the azimuth perturbed by the drive train (the model's scalar).
enum WakeHarmonics<T> {
    Nominal(crate::model::inflow::AzimuthHarmonics),
    Perturbed(crate::model::inflow::AzimuthHarmonics<T>),
}

/// The components of `v` along the blade's `[e_span, e_lead, e_norm]`.
#[inline(always)]
fn span_lead_norm<T: Real>(v: Vec3<T>, [e_span, e_lead, e_norm]: [Vec3<T>; 3]) -> [T; 3] {
    [v.dot(e_span), v.dot(e_lead), v.dot(e_norm)]
}

/// The vector of blade components `c` along `[e_span, e_lead, e_norm]`.
#[inline(always)]
fn from_components<T: Real>(c: [T; 3], [e_span, e_lead, e_norm]: [Vec3<T>; 3]) -> Vec3<T> {
    e_span.scale(c[0]) + e_lead.scale(c[1]) + e_norm.scale(c[2])
}

/// Most multi-blade coordinates of a rotor (one per blade; at most 12 blades, checked when
/// the aircraft is read).
const MAX_BLADE_COORDINATES: usize = 12;

/// One blade's values of the multi-blade basis functions `T_c(psi_i)` and their first two
/// psi-derivatives (`MultiBlade::basis_with_derivatives`), evaluated once per blade and
/// evaluation (the first [`MAX_BLADE_COORDINATES`]; any further one when asked).
struct BladeBasis<'a> {
    values: [(f64, f64, f64); MAX_BLADE_COORDINATES],
    basis: &'a MultiBlade,
    blade: usize,
    psi: f64,
}

impl<'a> BladeBasis<'a> {
    #[inline(always)]
    fn new(model: &'a Model, blade: usize, psi: f64) -> Self {
        let mut values = [(0.0, 0.0, 0.0); MAX_BLADE_COORDINATES];
        let count = model
            .layout
            .flap
            .1
            .max(model.layout.lag.1)
            .max(model.layout.pitch.1);
        for (c, slot) in values.iter_mut().enumerate().take(count) {
            *slot = model.basis.basis_with_derivatives(c, blade, psi);
        }
        Self {
            values,
            basis: &model.basis,
            blade,
            psi,
        }
    }

    /// `(T_c, T_c', T_c'')` of coordinate `c`.
    #[inline(always)]
    fn at(&self, c: usize) -> (f64, f64, f64) {
        match self.values.get(c) {
            Some(&v) => v,
            None => self.basis.basis_with_derivatives(c, self.blade, self.psi),
        }
    }
}

/// One blade's angle and its first two psi-derivatives from the multi-blade coordinates at
/// `(start, count)` of `q` (flap or lag): `beta_i = sum_c b_c T_c(psi_i)`, differentiated.
#[inline(always)]
fn blade_motion<T: Real>(
    (start, count): (usize, usize),
    basis: &BladeBasis,
    inputs: &BladeInputs<'_, T>,
) -> [T; 3] {
    let (q, v, acc) = (inputs.q, inputs.v, inputs.acc);
    let mut angle = [T::zero(); 3];
    for c in 0..count {
        let (b, db, ddb) = basis.at(c);
        let k = start + c;
        angle[0] += q[k] * b;
        angle[1] += v[k] * b + q[k] * db;
        angle[2] += acc[k] * b + v[k] * (2.0 * db) + q[k] * ddb;
    }
    angle
}

/// Blade `blade`'s flap spring moment `sum_c K_c beta_c T_c(psi_i)` (N m, before the
/// precone's preload), its pitch change from flap `sum_c K_pc beta_c T_c` and that change's
/// psi-rate, with the per-blade spring `K_c` and coupling `K_pc` of each coordinate's kind
/// ([`crate::model::gimbal::HubFlapProperties`]).
#[inline(always)]
fn flap_spring_and_coupling<T: Real>(
    model: &Model,
    (start, count): (usize, usize),
    basis: &BladeBasis,
    inputs: &BladeInputs<'_, T>,
) -> (T, T, T) {
    let (q, v) = (inputs.q, inputs.v);
    let hub = &model.rotor.hub;
    let (mut spring, mut pitch, mut pitch_rate) = (T::zero(), T::zero(), T::zero());
    for c in 0..count {
        let (b, db, _) = basis.at(c);
        let kind = crate::model::gimbal::MultiBladeKind::from(model.basis.coordinate(c));
        let k = start + c;
        let kp = hub.pitch_flap(kind);
        spring += q[k] * (b * hub.per_blade_spring(kind));
        pitch += q[k] * (b * kp);
        pitch_rate += (v[k] * b + q[k] * db) * kp;
    }
    (spring, pitch, pitch_rate)
}

/// Blade `blade`'s bending flap angle: `sum_c beta_c T_c(psi_i)` over the flap coordinates
/// that bend the blade (all but a gimbal's cyclic pair).
#[inline(always)]
fn bending_flap<T: Real>(
    model: &Model,
    (start, count): (usize, usize),
    basis: &BladeBasis,
    inputs: &BladeInputs<'_, T>,
) -> T {
    let hub = &model.rotor.hub;
    let mut angle = T::zero();
    for c in 0..count {
        let kind = crate::model::gimbal::MultiBladeKind::from(model.basis.coordinate(c));
        if hub.is_gimbal(kind) {
            continue;
        }
        let (b, _, _) = basis.at(c);
        angle += inputs.q[start + c] * b;
    }
    angle
}

/// One blade section's pitch and the normal component of its acceleration.
struct Section<T> {
    /// Pitch (rad).
    theta: T,
    /// Pitch time rate (rad/s).
    theta_rate: T,
    /// Acceleration of the section along the blade normal `e_norm` (m/s^2), for the apparent
    /// mass.
    normal_acceleration: T,
    /// The blade frame's angular velocity about its span and lead axes `[w_s, w_l]` (rad/s):
    /// the apparent mass acts on the rate of the normal velocity seen in the blade frame,
    /// `a_n - (w x V)_n`, not on the inertial acceleration `a_n`.
    frame_rate: [T; 2],
}

/// The aerodynamic force per unit span of one section in blade components (span, lead,
/// normal) and its pitching moment about the span axis, in the relative wind `rel` (air
/// velocity minus section velocity, m/s, blade components); `half_rho_chord` is
/// `rho c / 2`, `apparent_mass` `rho pi c^2 / 4`, `pitch_rate_arm` the distance from the
/// feathering axis to the 3/4-chord point (`c / 2` with rigid pitch: the axis at the
/// aerodynamic centre); `calls` holds the section's library calls.
#[inline(always)]
fn section_loads<T: Real>(
    model: &Model,
    section: &Section<T>,
    rel: [T; 3],
    [half_rho_chord, apparent_mass, chord, pitch_rate_arm]: [f64; 4],
    calls: &mut SectionCalls,
) -> ([T; 3], T) {
    let rot = &model.rotor;
    let Section {
        theta,
        theta_rate,
        normal_acceleration,
        frame_rate: [spin_span, spin_lead],
    } = *section;
    let u_t = -rel[1];
    let u_p = -rel[2];
    let u_sq = u_t * u_t + u_p * u_p;
    let u = u_sq.sqrt();
    let u_p_eff = if rot.unsteady {
        u_p - theta_rate * pitch_rate_arm
    } else {
        u_p
    };
    let phi = u_p_eff.atan2_with(u_t, calls.atan2(u_p_eff.re(), u_t.re()));
    let alpha = wrap_angle(theta - phi);
    let mach = u / model.speed_of_sound;
    let c = rot.airfoil.coefficients_with(
        alpha,
        mach,
        #[inline(always)]
        |a| calls.sin_values::<T>(a),
    );
    let (cl, cd, cm) = (c.lift, c.drag, c.moment);
    let q_dyn = u_sq * half_rho_chord;
    // Lift perpendicular to the section-plane relative wind, along
    // `(u_t e_norm - u_p e_lead) / u`, drag along the full relative wind (paper eq. 13, 15).
    let lift_over_u = q_dyn * cl / u;
    let rel_norm = (rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]).sqrt();
    let drag_over_rel = rel_norm * cd * half_rho_chord;
    let mut f = [
        rel[0] * drag_over_rel,
        -(u_p * lift_over_u) + rel[1] * drag_over_rel,
        u_t * lift_over_u + rel[2] * drag_over_rel,
    ];
    let mut moment = q_dyn * cm * chord;
    if rot.unsteady {
        // Apparent mass (paper eq. 14, Theodorsen's non-circulatory loads):
        // (rho pi c^2 / 4) (U_T theta' - dV_n/dt), with the normal velocity's rate in the
        // blade frame (Kirchhoff's added-mass force): dV_n/dt = a_n - (w x V)_n =
        // a_n - w_s U_T + w_l V_s, V = -rel the section's velocity through the air, so a
        // coned blade turning steadily feels none. The plunge part acts at mid-chord, a
        // quarter chord behind the aerodynamic centre, the pitch-rate part at the 3/4 chord,
        // half a chord behind it: about the aerodynamic centre they give Theodorsen's
        // pitch damping `-pi rho b^3 U_T theta'` and `(c/4)` times the plunge force.
        let frame_rate_n = spin_span * u_t + spin_lead * rel[0];
        let pitch_rate_force = u_t * theta_rate * apparent_mass;
        let plunge_force = (frame_rate_n - normal_acceleration) * apparent_mass;
        f[2] += pitch_rate_force + plunge_force;
        moment -= pitch_rate_force * (0.5 * chord) + plunge_force * (0.25 * chord);
    }
    (f, moment)
}

/// Wraps an angle into [-pi, pi).
#[inline(always)]
fn wrap_angle<T: Real>(a: T) -> T {
    let v = a.re();
    if (-PI..PI).contains(&v) {
        a
    } else {
        let k = ((v + PI) / (2.0 * PI)).floor();
        a - k * 2.0 * PI
    }
}

/// The time acceleration (rad/s^2) of the blade's pitch from the controls and the kinematic
/// couplings: `d^2/dt^2 (theta_c - sum_c K_pc beta_c T_c - K_xi xi)` (the feathering
/// coordinate's own acceleration is added by the caller). With cyclic blade bending the
/// flexure's and the gimbal's couplings are equal (checked when the aircraft is read), so the
/// pitch follows the blade's total flap. A pitch horn's couplings `horn` act on the blade's
/// total flap and lag; their change with the cyclic pitch is left out here (products of the
/// cyclic pitch rate with the flap and lag rates, zero in axial flow).
#[inline(always)]
fn pitch_acceleration<T: Real>(
    model: &Model,
    basis: &BladeBasis,
    inputs: &BladeInputs<'_, T>,
    horn: Option<&crate::model::pitch_horn::HornCouplings<T>>,
    commanded_accel: T,
) -> T {
    let rot = &model.rotor;
    let omega_sq = rot.omega_rad_s * rot.omega_rad_s;
    let (q, v, acc) = (inputs.q, inputs.v, inputs.acc);
    let xi = blade_motion(model.layout.lag, basis, inputs);
    let from_couplings = if let Some(k) = horn {
        let beta = blade_motion(model.layout.flap, basis, inputs);
        k.pitch_flap * beta[2] + k.pitch_lag * xi[2]
    } else {
        let (fstart, fcount) = model.layout.flap;
        let mut from_flap = T::zero();
        for c in 0..fcount {
            let (b, db, ddb) = basis.at(c);
            let kind = crate::model::gimbal::MultiBladeKind::from(model.basis.coordinate(c));
            let k = fstart + c;
            from_flap += (acc[k] * b + v[k] * (2.0 * db) + q[k] * ddb) * rot.hub.pitch_flap(kind);
        }
        from_flap + xi[2] * rot.pitch_lag
    };
    commanded_accel - from_couplings * omega_sq
}

/// The inertial force and moment (about the lag hinge) of the blade's chordwise offsets and
/// torsional inertia ([`crate::model::system::PitchDynamics`]): a rigid body with first moment
/// `u = -(S_c e_c + S_n e_n)` and second moments `J` in the frame pitched by `theta` about
/// `e_s`, moving with the lag hinge's acceleration `a0`, the blade frame's angular velocity
/// and acceleration `[w, alpha]` plus the pitch's `[theta, theta', theta'']` (rad, rad/s,
/// rad/s^2): `F = -(alpha_p x u + w_p x (w_p x u))`,
/// `M = -(u x a0 + I alpha_p + w_p x (I w_p))`, `I = tr(J) 1 - J`,
/// `w_p = w + theta' e_s`, `alpha_p = alpha + theta'' e_s + w x theta' e_s`.
#[inline(always)]
fn feathering_inertial_loads<T: Real>(
    dynamics: &crate::model::system::PitchDynamics,
    a0: Vec3<T>,
    [w, alpha]: [Vec3<T>; 2],
    [e_span, e_lead, e_norm]: [Vec3<T>; 3],
    [theta, theta_rate, theta_accel]: [T; 3],
) -> (Vec3<T>, Vec3<T>) {
    let (sin_t, cos_t) = theta.sin_cos();
    let e_c = e_lead.scale(cos_t) + e_norm.scale(sin_t);
    let e_n = e_norm.scale(cos_t) - e_lead.scale(sin_t);
    let spin = e_span.scale(theta_rate);
    let w_p = w + spin;
    let alpha_p = alpha + e_span.scale(theta_accel) + w.cross(spin);
    let [s_c, s_n] = dynamics.cg_first_moment;
    let [p_c, p_n] = dynamics.cg_product;
    let [j_cc, j_cn, j_nn] = dynamics.chord_inertia;
    let u = -(e_c.scale_f(s_c) + e_n.scale_f(s_n));
    // I v = tr(J) v - J v; J has no span-span part here (the line mass carries it).
    let inertia = |v: Vec3<T>| {
        let (vs, vc, vn) = (v.dot(e_span), v.dot(e_c), v.dot(e_n));
        let j_v = e_span.scale(-(vc * p_c + vn * p_n))
            + e_c.scale(vc * j_cc + vn * j_cn - vs * p_c)
            + e_n.scale(vc * j_cn + vn * j_nn - vs * p_n);
        v.scale_f(dynamics.torsional_inertia) - j_v
    };
    let force = -(alpha_p.cross(u) + w_p.cross(w_p.cross(u)));
    let moment = -(u.cross(a0) + inertia(alpha_p) + w_p.cross(inertia(w_p)));
    (force, moment)
}

/// Adds one blade's feathering generalized forces: on its feathering coordinates the moment
/// about the feathering axis `m_f` (N m, inertial and aerodynamic) less the control system's
/// spring and damper; on the flap and lag coordinates the work of `m_f` through the kinematic
/// couplings (`delta theta = -K_pc T_c delta beta_c - K_xi T_c delta xi_c`: the pitch link's
/// load on the pitch horn).
#[inline(always)]
fn add_feathering_forces<T: Real>(
    model: &Model,
    basis: &BladeBasis,
    (dynamics, theta_e): (&crate::model::system::PitchDynamics, &[T; 3]),
    horn: Option<&crate::model::pitch_horn::HornCouplings<T>>,
    m_f: T,
    gen_force: &mut [T],
) {
    let rot = &model.rotor;
    let q_pitch = m_f
        - theta_e[0] * dynamics.control_stiffness
        - theta_e[1] * (dynamics.control_damping * rot.omega_rad_s);
    let (fstart, fcount) = model.layout.flap;
    let (lstart, lcount) = model.layout.lag;
    let (pstart, pcount) = model.layout.pitch;
    for c in 0..pcount {
        let (b, _, _) = basis.at(c);
        gen_force[pstart + c] += q_pitch * (b * model.basis.projection_weight(c));
    }
    // The feathering moment times the couplings (per blade), then per coordinate.
    let (flap_moment, lag_moment) = match horn {
        Some(k) => (Some(m_f * k.pitch_flap), Some(m_f * k.pitch_lag)),
        None => (None, (rot.pitch_lag != 0.0).then(|| m_f * rot.pitch_lag)),
    };
    for c in 0..fcount {
        let (b, _, _) = basis.at(c);
        let weight = b * model.basis.projection_weight(c);
        gen_force[fstart + c] += if let Some(m) = flap_moment {
            -(m * weight)
        } else {
            let kind = crate::model::gimbal::MultiBladeKind::from(model.basis.coordinate(c));
            -(m_f * (rot.hub.pitch_flap(kind) * weight))
        };
    }
    if let Some(m) = lag_moment {
        for c in 0..lcount {
            let (b, _, _) = basis.at(c);
            gen_force[lstart + c] += -(m * (b * model.basis.projection_weight(c)));
        }
    }
}
