//! [`convergence_order`], the measured order of a convergence study, and the straight-line
//! fit [`least_squares_slope`] it rests on.

/// Least-squares slope of `ln|err|` against `ln dt` over `points = [(dt, err), ...]`: the
/// observed order `p` of an error that behaves as `C dt^p`.
///
/// Points with `dt <= 0` or an error that is zero or not finite carry no order and are left
/// out; with fewer than two points left the result is NaN. A caller that expects every error
/// to be positive should assert so before fitting.
///
/// ```
/// use sinterdem::reference::convergence_order;
///
/// let points: Vec<(f64, f64)> = [0.1, 0.05, 0.025].iter().map(|&dt| (dt, 3.0 * dt * dt)).collect();
/// assert!((convergence_order(&points) - 2.0).abs() < 1e-12);
/// assert!(convergence_order(&[(0.1, 1.0)]).is_nan());
/// ```
#[must_use]
pub fn convergence_order(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(dt, err)| *dt > 0.0 && err.abs() > 0.0 && err.is_finite())
        .map(|(dt, err)| (dt.ln(), err.abs().ln()))
        .collect();
    least_squares_slope(&logs)
}

/// Least-squares slope of `y` against `x` over `points = [(x, y), ...]`: the `b` of the line
/// `y = a + b x` closest to the points in the squares of `y`. NaN with fewer than two points
/// (or when every `x` is the same).
///
/// ```
/// use sinterdem::reference::least_squares_slope;
///
/// assert_eq!(least_squares_slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]), 2.0);
/// ```
#[must_use]
pub fn least_squares_slope(points: &[(f64, f64)]) -> f64 {
    if points.len() < 2 {
        return f64::NAN;
    }
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in points {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
    }
    sxy / sxx
}
