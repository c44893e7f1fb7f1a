//! The modal wing: diagonal generalized mass, damping and stiffness (paper Table 1), tip map
//! from the named or explicit shapes, and analytic spanwise shapes for strip aerodynamics.

use nalgebra::DMatrix;

use super::aero::StripAero;
use super::{ModalWingSpec, SpanShapes, WingError, WingMotion, WingShapeKind, WingStructure};

/// Spanwise distribution of one component of a mode, as a function of `s = y / span`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SpanFunction {
    /// The cantilever's first bending mode, unit value at the tip.
    CantileverBending,
    /// The cantilever's first torsion mode `sin(pi s / 2)`.
    CantileverTorsion,
    /// `s` (rigid rotation about the root).
    Linear,
    /// `1` (rigid).
    Uniform,
}

impl SpanFunction {
    fn value(self, s: f64) -> f64 {
        match self {
            Self::CantileverBending => cantilever_first_mode(s).0,
            Self::CantileverTorsion => (std::f64::consts::FRAC_PI_2 * s).sin(),
            Self::Linear => s,
            Self::Uniform => 1.0,
        }
    }
}

/// A modal coordinate's section motion: amplitudes (tip values) and their spanwise functions.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ModeSpanShape {
    heave: (f64, SpanFunction),
    chordwise: (f64, SpanFunction),
    torsion: (f64, SpanFunction),
    extension: (f64, SpanFunction),
}

impl ModeSpanShape {
    /// `[heave, chordwise, torsion, extension]` at `s = y / span` per unit coordinate.
    pub(crate) fn at(&self, s: f64, _span_m: f64) -> [f64; 4] {
        [
            self.heave.0 * self.heave.1.value(s),
            self.chordwise.0 * self.chordwise.1.value(s),
            self.torsion.0 * self.torsion.1.value(s),
            self.extension.0 * self.extension.1.value(s),
        ]
    }
}

/// `b L = 1.8751...`, the first root of `1 + cos x cosh x = 0`, by bisection on `[1.5, 2.5]`
/// (the function changes sign there; 80 halvings reach round-off).
#[must_use]
pub fn cantilever_first_root() -> f64 {
    let f = |x: f64| 1.0 + x.cos() * x.cosh();
    let (mut lo, mut hi) = (1.5_f64, 2.5_f64);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The cantilever's first bending mode normalized to 1 at the tip, and its derivative
/// `d/ds`, at `s = y / span`.
#[must_use]
pub fn cantilever_first_mode(s: f64) -> (f64, f64) {
    let b = cantilever_first_root();
    let k = (b.cosh() + b.cos()) / (b.sinh() + b.sin());
    let raw = |x: f64| {
        (
            x.cosh() - x.cos() - k * (x.sinh() - x.sin()),
            b * (x.sinh() + x.sin() - k * (x.cosh() - x.cos())),
        )
    };
    let tip = raw(b).0;
    let (value, slope) = raw(b * s);
    (value / tip, slope / tip)
}

/// Tip motion `[u_x, u_y, u_z, theta_x, theta_y, theta_z]` of a named shape and its section
/// motion along the span.
fn named_shape(kind: WingShapeKind, span_m: f64) -> ([f64; 6], ModeSpanShape, WingMotion) {
    use SpanFunction::{CantileverBending, CantileverTorsion, Linear, Uniform};
    let bending_tip_slope = cantilever_first_mode(1.0).1 / span_m;
    let zero = (0.0, Uniform);
    match kind {
        WingShapeKind::VerticalBending => (
            [0.0, 0.0, 1.0, bending_tip_slope, 0.0, 0.0],
            ModeSpanShape {
                heave: (1.0, CantileverBending),
                chordwise: zero,
                torsion: zero,
                extension: zero,
            },
            WingMotion::Vertical,
        ),
        WingShapeKind::ChordwiseBending => (
            [1.0, 0.0, 0.0, 0.0, 0.0, -bending_tip_slope],
            ModeSpanShape {
                heave: zero,
                chordwise: (1.0, CantileverBending),
                torsion: zero,
                extension: zero,
            },
            WingMotion::Chordwise,
        ),
        WingShapeKind::Torsion => (
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            ModeSpanShape {
                heave: zero,
                chordwise: zero,
                torsion: (1.0, CantileverTorsion),
                extension: zero,
            },
            WingMotion::Torsion,
        ),
        WingShapeKind::RigidFlap => (
            [0.0, 0.0, 1.0, 1.0 / span_m, 0.0, 0.0],
            ModeSpanShape {
                heave: (1.0, Linear),
                chordwise: zero,
                torsion: zero,
                extension: zero,
            },
            WingMotion::Vertical,
        ),
        WingShapeKind::RigidLag => (
            [1.0, 0.0, 0.0, 0.0, 0.0, -1.0 / span_m],
            ModeSpanShape {
                heave: zero,
                chordwise: (1.0, Linear),
                torsion: zero,
                extension: zero,
            },
            WingMotion::Chordwise,
        ),
        WingShapeKind::RigidPitch => (
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            ModeSpanShape {
                heave: zero,
                chordwise: zero,
                torsion: (1.0, Uniform),
                extension: zero,
            },
            WingMotion::Torsion,
        ),
    }
}

/// Section motion of an explicit tip vector: `u_z` and `u_x` follow the cantilever's first
/// bending mode, `theta_y` its first torsion mode, `u_y` grows linearly (uniform extension).
/// The dominant motion compares `|u_z|`, `|u_x|`, `|u_y|` and `|theta_y| span`.
fn explicit_shape(tip: [f64; 6], span_m: f64) -> (ModeSpanShape, WingMotion) {
    use SpanFunction::{CantileverBending, CantileverTorsion, Linear};
    let shape = ModeSpanShape {
        heave: (tip[2], CantileverBending),
        chordwise: (tip[0], CantileverBending),
        torsion: (tip[4], CantileverTorsion),
        extension: (tip[1], Linear),
    };
    let measures = [
        (tip[2].abs(), WingMotion::Vertical),
        (tip[0].abs(), WingMotion::Chordwise),
        (tip[4].abs() * span_m, WingMotion::Torsion),
        (tip[1].abs(), WingMotion::Extension),
    ];
    let mut best = measures[0];
    for m in &measures[1..] {
        if m.0 > best.0 {
            best = *m;
        }
    }
    (shape, best.1)
}

/// Builds the modal wing (the spec is already validated).
pub(crate) fn build(spec: &ModalWingSpec) -> Result<WingStructure, WingError> {
    let n = spec.modes.len();
    let mut mass = DMatrix::zeros(n, n);
    let mut damping = DMatrix::zeros(n, n);
    let mut stiffness = DMatrix::zeros(n, n);
    let mut tip_motion_matrix = DMatrix::zeros(6, n);
    let mut shapes = Vec::with_capacity(n);
    let mut dof_motion = Vec::with_capacity(n);
    let mut dof_names = Vec::with_capacity(n);
    for (j, mode) in spec.modes.iter().enumerate() {
        mass[(j, j)] = mode.mass.ok_or_else(|| {
            WingError::Unvalidated(format!(
                "mode {} is given by frequency_per_rev: the calibration must find its mass \
                 before the wing is built",
                mode.name
            ))
        })?;
        damping[(j, j)] = match (mode.damping, mode.damping_ratio) {
            (Some(c), _) => c,
            (None, None) => 0.0,
            (None, Some(_)) => {
                return Err(WingError::Unvalidated(format!(
                    "mode {} is given by damping_ratio: the calibration must find its damping \
                     before the wing is built",
                    mode.name
                )));
            }
        };
        stiffness[(j, j)] = mode.stiffness;
        let (tip, span_shape, motion) = match (mode.shape, mode.tip_shape) {
            (Some(kind), _) => named_shape(kind, spec.span_m),
            (None, Some(tip)) => {
                let (s, m) = explicit_shape(tip, spec.span_m);
                (tip, s, m)
            }
            (None, None) => {
                return Err(WingError::Unvalidated(format!(
                    "mode {} has no shape",
                    mode.name
                )));
            }
        };
        for (i, t) in tip.iter().enumerate() {
            tip_motion_matrix[(i, j)] = *t;
        }
        shapes.push(span_shape);
        dof_motion.push(motion);
        dof_names.push(format!("wing.{}", mode.name));
    }
    let shapes = SpanShapes::Modal(shapes);
    let aero = match spec.strip_aero() {
        Some(a) => Some(StripAero::new_modal(a, spec.span_m, n)?),
        None => None,
    };
    let dof_is_rotation = dof_motion
        .iter()
        .map(|m| *m == WingMotion::Torsion)
        .collect();
    let mut wing = WingStructure {
        dof_names,
        dof_motion,
        dof_is_rotation,
        dofs_are_beam_nodes: false,
        mass,
        damping,
        stiffness,
        tip_motion_matrix,
        span_m: spec.span_m,
        shapes,
        aero: None,
    };
    if let Some(mut a) = aero {
        a.tabulate(&wing);
        wing.aero = Some(a);
    }
    Ok(wing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_root_and_tip_slope_match_the_classical_values() {
        // Classical values (e.g. Blevins, Formulas for natural frequency and mode shape).
        assert!((cantilever_first_root() - 1.875_104_068_7).abs() < 1e-9);
        let (tip, slope) = cantilever_first_mode(1.0);
        assert!((tip - 1.0).abs() < 1e-15);
        assert!((slope - 1.376_6).abs() < 1e-3, "{slope}");
        let (root, root_slope) = cantilever_first_mode(0.0);
        assert!(root.abs() < 1e-15 && root_slope.abs() < 1e-15);
    }
}
