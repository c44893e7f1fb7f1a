//! Gauss-Legendre quadrature (nodes and weights), computed once at set-up by Newton's method,
//! and the Hermite cubic shape functions the beam elements integrate with it.

/// A Gauss-Legendre rule could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Gauss-Legendre rule with {points} points: {reason}")]
pub struct QuadratureError {
    /// Number of points asked for.
    pub points: usize,
    /// What went wrong.
    pub reason: String,
}

/// Gauss-Legendre rule with `n` points on `[-1, 1]`: `(nodes, weights)`, nodes ascending.
///
/// Exact for polynomials of degree `2n - 1`. The nodes are the roots of the Legendre
/// polynomial `P_n`, found by Newton's method from Tricomi's initial guess
/// `cos(pi (i - 1/4) / (n + 1/2))`; the weights are `2 / ((1 - x^2) P_n'(x)^2)`.
pub fn gauss_legendre_unit(n: usize) -> Result<(Vec<f64>, Vec<f64>), QuadratureError> {
    const MAX_NEWTON: usize = 100;
    if n == 0 {
        return Err(QuadratureError {
            points: n,
            reason: "a rule needs at least one point".into(),
        });
    }
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut converged = false;
        let mut dp = 0.0;
        for _ in 0..MAX_NEWTON {
            let (p, d) = legendre_and_derivative(n, x);
            dp = d;
            let step = p / d;
            x -= step;
            if step.abs() <= 4.0 * f64::EPSILON {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(QuadratureError {
                points: n,
                reason: format!(
                    "Newton iteration for node {i} did not converge in {MAX_NEWTON} steps"
                ),
            });
        }
        let (_, d) = legendre_and_derivative(n, x);
        dp = if d.is_finite() { d } else { dp };
        // Nodes come out descending; store ascending.
        nodes[n - 1 - i] = x;
        weights[n - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    Ok((nodes, weights))
}

/// `P_n(x)` and `P_n'(x)` by the three-term recurrence.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut p_prev = 1.0;
    let mut p = x;
    for k in 2..=n {
        let kf = k as f64;
        let p_next = ((2.0 * kf - 1.0) * x * p - (kf - 1.0) * p_prev) / kf;
        p_prev = p;
        p = p_next;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let nf = n as f64;
    let d = nf * (x * p - p_prev) / (x * x - 1.0);
    (p, d)
}

/// Gauss-Legendre rule with `n` points on `[a, b]`: [`gauss_legendre_unit`] mapped linearly.
pub fn gauss_legendre(n: usize, a: f64, b: f64) -> Result<(Vec<f64>, Vec<f64>), QuadratureError> {
    let (x, w) = gauss_legendre_unit(n)?;
    let half = 0.5 * (b - a);
    let mid = 0.5 * (b + a);
    Ok((
        x.iter().map(|x| mid + half * x).collect(),
        w.iter().map(|w| half * w).collect(),
    ))
}

/// Hermite cubics on `[0, 1]` for a beam element of length `h` (the wing beam and the elastic
/// blade): values, slopes and curvatures with respect to the spanwise coordinate at `xi`, for
/// the element DOFs `[w_a, w'_a, w_b, w'_b]`.
pub(crate) fn hermite(xi: f64, h: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let value = [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ];
    let slope = [
        (-6.0 * xi + 6.0 * x2) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ];
    let curvature = [
        (-6.0 + 12.0 * xi) / (h * h),
        (-4.0 + 6.0 * xi) / h,
        (6.0 - 12.0 * xi) / (h * h),
        (-2.0 + 6.0 * xi) / h,
    ];
    (value, slope, curvature)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::{gauss_legendre, gauss_legendre_unit};

    #[test]
    fn integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..12 {
            let (x, w) = gauss_legendre(n, 0.2, 1.0).unwrap();
            for deg in 0..(2 * n) {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = (1.0 - 0.2_f64.powi(deg as i32 + 1)) / (deg as f64 + 1.0);
                assert!((q - exact).abs() < 1e-14, "n={n} deg={deg}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn unit_rule_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=12 {
            let (x, w) = gauss_legendre_unit(n).unwrap();
            for degree in 0..(2 * n) {
                let quad: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(x, w)| w * x.powi(degree as i32))
                    .sum();
                let exact = if degree % 2 == 1 {
                    0.0
                } else {
                    2.0 / (degree as f64 + 1.0)
                };
                assert!(
                    (quad - exact).abs() < 1e-14,
                    "n={n} degree={degree}: {quad} vs {exact}"
                );
            }
        }
    }
}
