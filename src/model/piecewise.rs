//! Piecewise-linear interpolation on ascending stations: one rule for the blade tables
//! (`model::blade`), the beam wing's property table (`model::wing::beam`) and the sweep's
//! thrust schedule (`sweep::input::thrust_schedule`). The C81 airfoil tables interpolate bilinearly in
//! angle of attack and Mach number on dual numbers with a cached segment index
//! (`model::airfoil::c81::table`) and keep their own lookup.

/// The segment of `n >= 2` ascending stations `station(0), ..., station(n - 1)` that holds `x`:
/// the first `k` with `x <= station(k + 1)`, and the last segment, `n - 2`, beyond the table
/// (or for a NaN `x`).
#[must_use]
pub fn segment_by(n: usize, station: impl Fn(usize) -> f64, x: f64) -> usize {
    let last = n.saturating_sub(2);
    (0..n.saturating_sub(1))
        .position(|k| x <= station(k + 1))
        .unwrap_or(last)
}

/// [`segment_by`] on a slice of ascending stations.
#[must_use]
pub fn segment(stations: &[f64], x: f64) -> usize {
    segment_by(stations.len(), |k| stations[k], x)
}

/// The fraction of the way from `a` to `b` at which `x` lies, `(x - a) / (b - a)` (not
/// clamped: outside `[a, b]` it extrapolates).
#[must_use]
pub fn fraction(a: f64, b: f64, x: f64) -> f64 {
    (x - a) / (b - a)
}

/// The value a fraction `t` of the way from `a` to `b`: `a + t (b - a)`.
#[must_use]
pub fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}
