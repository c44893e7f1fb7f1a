//! Quasi-steady strip aerodynamics of the wing.
//!
//! # Derivation and signs
//! The free stream `V` blows along `+x` (aft). A section at span station `y` has heave
//! `h` (up +), chordwise displacement `v` (aft +) and torsion `theta` (nose-up +) at its elastic
//! axis. The aerodynamic centre (quarter chord) lies `e` ahead of the elastic axis
//! (`e = elastic_axis_aft_of_quarter_chord_m`), the 3/4-chord point `c/2 - e` aft of it. A
//! point `d` aft of the elastic axis moves up at `h' - d theta'`, so the air relative to the
//! section at the 3/4-chord point has components
//! `U_x = V - v'`, `U_z = -(h' - (c/2 - e) theta')` (without the pitch-rate term: `-h'`).
//! Inflow angle `phi = atan2(U_z, U_x)`, angle of attack `alpha = alpha_0 + theta + phi`,
//! dynamic pressure `q = rho (U_x^2 + U_z^2) / 2`. Linearized this is the classical quasi-steady
//! `alpha = alpha_0 + theta - h'/V + (c/2 - e) theta'/V` (Theodorsen's `C(k) = 1`,
//! Bisplinghoff-Ashley-Halfman section 5-6).
//!
//! Lift `L = q c a alpha` acts normal to the relative wind, drag `D = q c c_d0` along it:
//! `F_x = (D U_x - L U_z) / U`, `F_z = (L U_x + D U_z) / U`, both at the aerodynamic centre;
//! the pitching moment about the elastic axis (nose-up +) is `M_y = e F_z + q c^2 c_m0`.
//! The virtual work `dW = integral (F_z dh + F_x dv + M_y dtheta) dy` gives the generalized
//! force on coordinate `j`: `Q_j = integral (F_z h_j + F_x v_j + M_y theta_j) dy`, with
//! `h_j, v_j, theta_j` the section motion per unit `q_j`. The structural kinematics are linear
//! (small motions); the inflow angle and the dynamic pressure are kept exact. Lift is linear in
//! `alpha` (no stall): the wing's angles stay small in the regimes the model is meant for.
//!
//! Spanwise integration by Gauss-Legendre: 10 points over the span for a modal wing (analytic
//! shapes), 4 per element for a beam wing (exact for the cubic shapes times loads that are
//! linear along an element).

use super::{WingAeroSpec, WingError, WingStructure, gauss_legendre};
use crate::model::scalar::Real;

/// Gauss points over the whole span for a modal wing.
const MODAL_STATIONS: usize = 10;
/// Gauss points per element for a beam wing.
const BEAM_STATIONS_PER_ELEMENT: usize = 4;

/// Section motion at one span station (elastic axis): displacements, or rates when evaluated
/// with `q'`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionMotion<T> {
    /// Heave `u_z` (m, up +).
    pub heave_m: T,
    /// Chordwise `u_x` (m, aft +).
    pub chordwise_m: T,
    /// Torsion `theta_y` (rad, nose-up +).
    pub torsion_rad: T,
    /// Spanwise extension `u_y` (m).
    pub extension_m: T,
}

/// Resultant aerodynamic loads on the whole wing in root axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WingAeroLoads<T> {
    /// Total force along `x` (N, aft +: drag-like).
    pub force_x_n: T,
    /// Total force along `z` (N, up +: lift-like).
    pub force_z_n: T,
    /// Total pitching moment about the elastic axis (N m, nose-up +).
    pub pitching_moment_n_m: T,
}

/// Strip-theory data: section constants, stations, weights, and the section motion of every
/// coordinate at every station (`[heave, chordwise, torsion]`, row-major by station).
#[derive(Clone, Debug)]
pub(crate) struct StripAero {
    chord_m: f64,
    lift_slope_per_rad: f64,
    incidence_rad: f64,
    ac_ahead_of_ea_m: f64,
    drag_coefficient: f64,
    moment_coefficient: f64,
    three_quarter_arm_m: f64,
    stations_m: Vec<f64>,
    weights_m: Vec<f64>,
    n_dofs: usize,
    shapes: Vec<[f64; 3]>,
}

impl StripAero {
    fn new(spec: &WingAeroSpec, stations_m: Vec<f64>, weights_m: Vec<f64>, n_dofs: usize) -> Self {
        let e = spec.elastic_axis_aft_of_quarter_chord_m;
        Self {
            chord_m: spec.chord_m,
            lift_slope_per_rad: spec.lift_slope_per_rad,
            incidence_rad: spec.incidence_deg.to_radians(),
            ac_ahead_of_ea_m: e,
            drag_coefficient: spec.drag_coefficient,
            moment_coefficient: spec.moment_coefficient,
            three_quarter_arm_m: if spec.pitch_rate_term {
                0.5 * spec.chord_m - e
            } else {
                0.0
            },
            shapes: vec![[0.0; 3]; stations_m.len() * n_dofs],
            stations_m,
            weights_m,
            n_dofs,
        }
    }

    /// Stations for a modal wing: one Gauss-Legendre rule over the span.
    pub(crate) fn new_modal(
        spec: &WingAeroSpec,
        span_m: f64,
        n_dofs: usize,
    ) -> Result<Self, WingError> {
        let (x, w) = gauss_legendre(MODAL_STATIONS)?;
        let stations = x.iter().map(|x| 0.5 * (x + 1.0) * span_m).collect();
        let weights = w.iter().map(|w| 0.5 * w * span_m).collect();
        Ok(Self::new(spec, stations, weights, n_dofs))
    }

    /// Stations for a beam wing: a Gauss-Legendre rule on each element.
    pub(crate) fn new_beam(
        spec: &WingAeroSpec,
        span_m: f64,
        elements: usize,
        n_dofs: usize,
    ) -> Result<Self, WingError> {
        let (x, w) = gauss_legendre(BEAM_STATIONS_PER_ELEMENT)?;
        let h = span_m / elements as f64;
        let mut stations = Vec::with_capacity(elements * x.len());
        let mut weights = Vec::with_capacity(elements * x.len());
        for e in 0..elements {
            for (x, w) in x.iter().zip(&w) {
                stations.push((e as f64 + 0.5 * (x + 1.0)) * h);
                weights.push(0.5 * w * h);
            }
        }
        Ok(Self::new(spec, stations, weights, n_dofs))
    }

    /// Fills the section motion of every coordinate at every station.
    pub(crate) fn tabulate(&mut self, wing: &WingStructure) {
        for (s, &y) in self.stations_m.iter().enumerate() {
            for j in 0..self.n_dofs {
                let shape = wing.dof_section_shape(j, y);
                self.shapes[s * self.n_dofs + j] = [shape[0], shape[1], shape[2]];
            }
        }
    }

    /// Section loads `(F_x, F_z, M_y)` per unit span from the section's rates and twist.
    #[inline(always)]
    fn section_loads<T: Real>(
        &self,
        heave_rate: T,
        chordwise_rate: T,
        torsion: T,
        torsion_rate: T,
        speed_m_s: T,
        density_kg_m3: f64,
    ) -> Option<(T, T, T)> {
        let u_x = speed_m_s - chordwise_rate;
        let u_z = -(heave_rate - torsion_rate * self.three_quarter_arm_m);
        let u_sq = u_x * u_x + u_z * u_z;
        if u_sq.re() <= f64::MIN_POSITIVE {
            return None;
        }
        let u = u_sq.sqrt();
        let alpha = torsion + u_z.atan2(u_x) + self.incidence_rad;
        let q_c = u_sq * (0.5 * density_kg_m3 * self.chord_m);
        let lift = q_c * alpha * self.lift_slope_per_rad;
        let drag = q_c * self.drag_coefficient;
        let force_x = (drag * u_x - lift * u_z) / u;
        let force_z = (lift * u_x + drag * u_z) / u;
        let moment =
            force_z * self.ac_ahead_of_ea_m + q_c * (self.chord_m * self.moment_coefficient);
        Some((force_x, force_z, moment))
    }

    /// Loops over stations; calls `visit(station, weight, F_x, F_z, M_y)`.
    #[inline(always)]
    fn integrate<T: Real>(
        &self,
        q: &[T],
        q_dot: &[T],
        speed_m_s: T,
        density_kg_m3: f64,
        mut visit: impl FnMut(usize, f64, T, T, T),
    ) {
        let n = self.n_dofs;
        for (s, &weight) in self.weights_m.iter().enumerate() {
            let row = &self.shapes[s * n..(s + 1) * n];
            let (mut heave_rate, mut chord_rate, mut torsion, mut torsion_rate) =
                (T::zero(), T::zero(), T::zero(), T::zero());
            for (j, shape) in row.iter().enumerate() {
                heave_rate += q_dot[j] * shape[0];
                chord_rate += q_dot[j] * shape[1];
                torsion += q[j] * shape[2];
                torsion_rate += q_dot[j] * shape[2];
            }
            if let Some((fx, fz, my)) = self.section_loads(
                heave_rate,
                chord_rate,
                torsion,
                torsion_rate,
                speed_m_s,
                density_kg_m3,
            ) {
                visit(s, weight, fx, fz, my);
            }
        }
    }
}

impl WingStructure {
    /// Generalized aerodynamic forces on the wing coordinates, written to `out` (overwritten;
    /// zero when aerodynamics is off). Allocation-free.
    ///
    /// `Q_j = integral (F_z h_j + F_x v_j + M_y theta_j) dy` with the quasi-steady section loads
    /// of the module documentation; `speed_m_s` is the free stream along `+x`, `density_kg_m3`
    /// the air density. Generic over [`Real`] so that exact Jacobians come from `Dual`.
    ///
    /// # Panics
    /// If `q`, `q_dot` or `out` do not have [`WingStructure::n_dofs`] entries.
    #[inline(always)]
    pub fn aero_generalized_forces<T: Real>(
        &self,
        q: &[T],
        q_dot: &[T],
        speed_m_s: T,
        density_kg_m3: f64,
        out: &mut [T],
    ) {
        let n = self.n_dofs();
        assert!(
            q.len() == n && q_dot.len() == n && out.len() == n,
            "wing aero: q, q_dot and out need {n} entries"
        );
        out.fill(T::zero());
        let Some(aero) = &self.aero else { return };
        aero.integrate(
            q,
            q_dot,
            speed_m_s,
            density_kg_m3,
            #[inline(always)]
            |s, weight, fx, fz, my| {
                let row = &aero.shapes[s * n..(s + 1) * n];
                for (o, shape) in out.iter_mut().zip(row) {
                    *o += (fz * shape[0] + fx * shape[1] + my * shape[2]) * weight;
                }
            },
        );
    }

    /// Resultant aerodynamic loads on the wing (zero when aerodynamics is off).
    ///
    /// # Panics
    /// If `q` or `q_dot` do not have [`WingStructure::n_dofs`] entries.
    pub fn aero_resultant<T: Real>(
        &self,
        q: &[T],
        q_dot: &[T],
        speed_m_s: T,
        density_kg_m3: f64,
    ) -> WingAeroLoads<T> {
        let n = self.n_dofs();
        assert!(
            q.len() == n && q_dot.len() == n,
            "wing aero: q and q_dot need {n} entries"
        );
        let mut loads = WingAeroLoads::default();
        let Some(aero) = &self.aero else { return loads };
        aero.integrate(
            q,
            q_dot,
            speed_m_s,
            density_kg_m3,
            |_, weight, fx, fz, my| {
                loads.force_x_n += fx * weight;
                loads.force_z_n += fz * weight;
                loads.pitching_moment_n_m += my * weight;
            },
        );
        loads
    }
}
