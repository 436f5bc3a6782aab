//! Temperature and load histories: a constant or a piecewise-linear table in time.
//!
//! A [`ScheduleSpec`] is what a user writes (serde: a number, or a list of `[time, value]`
//! pairs); [`Schedule`] is the validated history the rest of the crate reads. Between two points
//! of a table the value is linear in time; before the first point it equals the first value and
//! after the last point the last value:
//!
//! ```text
//! value(t) = v_0                                            t <= t_0
//!          = v_i + (v_{i+1} - v_i) (t - t_i)/(t_{i+1} - t_i)  t_i <= t <= t_{i+1}
//!          = v_n                                            t >= t_n
//! ```
//!
//! Times are in s. The unit of the values is the caller's (K for a temperature, N for a load).
//!
//! For the sintering reference the schedule also integrates a function of its value over time,
//! `theta = int_{t0}^{t1} f(value(t)) dt` (with `f = D_eff`, `theta` in m^5/N), and inverts that
//! integral. Constant parts are integrated exactly; each linear segment with an adaptive
//! 20-point Gauss-Legendre rule (see [`Schedule::integral`] for the accuracy measured).
//!
//! ```
//! use sinterdem::schedule::Schedule;
//! // 1273 K at t = 0, ramped to 1573 K at t = 1800 s, held after.
//! let t = Schedule::temperature(vec![(0.0, 1273.0), (1800.0, 1573.0)])?;
//! assert_eq!(t.value(-5.0), 1273.0);
//! assert_eq!(t.value(900.0), 1423.0);
//! assert_eq!(t.value(1e4), 1573.0);
//! # Ok::<(), sinterdem::ParameterError>(())
//! ```

use crate::error::ParameterError;
use crate::law::Sintering;

/// A history as the user writes it: a constant or a table of `(time s, value)` points.
///
/// With serde it is untagged in a human-readable format: a number is a constant, a list of
/// `[time, value]` pairs is a table (`temperature = 1573.0` or
/// `temperature = [[0.0, 1273.0], [1800.0, 1573.0]]` in TOML). A binary format (bincode,
/// postcard: a solver checkpoint) cannot tell the two apart by their shape, so there it is an
/// ordinary tagged enum.
/// It becomes usable through [`Schedule::new`] (or [`Schedule::temperature`]), which
/// validates it.
#[derive(Debug, Clone, PartialEq)]
pub enum ScheduleSpec {
    /// The same value at every time (K, N, ... as the caller's quantity).
    Constant(f64),
    /// `(time s, value)` points, times strictly increasing: linear between points, constant
    /// before the first and after the last.
    Table(Vec<(f64, f64)>),
}

/// Serde of [`ScheduleSpec`]: untagged where the format reads by shape, tagged elsewhere.
#[cfg(feature = "serde")]
mod spec_serde {
    use super::ScheduleSpec;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Untagged {
        Constant(f64),
        Table(Vec<(f64, f64)>),
    }

    #[derive(Serialize, Deserialize)]
    enum Tagged {
        Constant(f64),
        Table(Vec<(f64, f64)>),
    }

    impl Serialize for ScheduleSpec {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            match (self.clone(), s.is_human_readable()) {
                (ScheduleSpec::Constant(v), true) => Untagged::Constant(v).serialize(s),
                (ScheduleSpec::Table(t), true) => Untagged::Table(t).serialize(s),
                (ScheduleSpec::Constant(v), false) => Tagged::Constant(v).serialize(s),
                (ScheduleSpec::Table(t), false) => Tagged::Table(t).serialize(s),
            }
        }
    }

    impl<'de> Deserialize<'de> for ScheduleSpec {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            Ok(if d.is_human_readable() {
                match Untagged::deserialize(d)? {
                    Untagged::Constant(v) => Self::Constant(v),
                    Untagged::Table(t) => Self::Table(t),
                }
            } else {
                match Tagged::deserialize(d)? {
                    Tagged::Constant(v) => Self::Constant(v),
                    Tagged::Table(t) => Self::Table(t),
                }
            })
        }
    }
}

impl From<f64> for ScheduleSpec {
    fn from(value: f64) -> Self {
        Self::Constant(value)
    }
}

impl From<Vec<(f64, f64)>> for ScheduleSpec {
    fn from(points: Vec<(f64, f64)>) -> Self {
        Self::Table(points)
    }
}

impl From<&[(f64, f64)]> for ScheduleSpec {
    fn from(points: &[(f64, f64)]) -> Self {
        Self::Table(points.to_vec())
    }
}

/// A validated history `value(t)`: a constant, or piecewise linear in time `t` (s) between
/// table points and constant outside them.
///
/// Built by [`Schedule::new`] (the parameter name for errors and a [`Sign`]) or
/// [`Schedule::temperature`] from a [`ScheduleSpec`] (or anything that converts into one: an
/// `f64` for a constant, a `Vec<(f64, f64)>` for a table). With serde, a `Schedule` reads and
/// writes as its [`ScheduleSpec`] and is validated on reading (finite values, parameter name
/// `"schedule"`, the [`TryFrom`] conversion); a configuration that wants the key name and a
/// sign check in its errors reads a [`ScheduleSpec`] and validates it itself.
///
/// ```
/// use sinterdem::schedule::{Schedule, Sign};
/// let load = Schedule::new("external_force", vec![(0.0, 0.0), (10.0, 1e-3)], Sign::NonNegative)?;
/// assert_eq!(load.value(5.0), 5e-4); // N
/// let err = Schedule::new("external_force", vec![(0.0, 0.0), (0.0, 1e-3)], Sign::Any).unwrap_err();
/// assert_eq!(err.parameter, "external_force"); // times must increase strictly
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "ScheduleSpec", into = "ScheduleSpec"))]
pub struct Schedule {
    spec: ScheduleSpec,
}

/// Which values a [`Schedule`] accepts at its points (every value must be finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sign {
    /// Any finite value (a stress of either sign, an offset).
    Any,
    /// Values `>= 0` (a compressive load in N, a target stress that never pulls).
    NonNegative,
    /// Values `> 0` (a temperature in K, a positive scale).
    Positive,
}

/// Relative tolerance of the adaptive Gauss-Legendre rule on one linear segment.
const QUADRATURE_TOLERANCE: f64 = 1e-14;
/// Maximum bisection depth of the adaptive rule on one segment.
const QUADRATURE_DEPTH: u32 = 40;
/// Maximum number of bisections of the adaptive rule on one segment.
const QUADRATURE_BISECTIONS: u32 = 4096;
/// Maximum iterations of [`bracketed_newton`].
const INVERSE_ITERATIONS: usize = 200;

/// Positive nodes and weights of the 20-point Gauss-Legendre rule on `[-1, 1]` (the rule is
/// symmetric), computed with 40-digit arithmetic and rounded to the nearest f64; exact for polynomials of degree <= 39.
const GAUSS_LEGENDRE_20: [(f64, f64); 10] = [
    (0.076_526_521_133_497_34, 0.152_753_387_130_725_84),
    (0.227_785_851_141_645_07, 0.149_172_986_472_603_74),
    (0.373_706_088_715_419_55, 0.142_096_109_318_382_04),
    (0.510_867_001_950_827_1, 0.131_688_638_449_176_64),
    (0.636_053_680_726_515, 0.118_194_531_961_518_41),
    (0.746_331_906_460_150_8, 0.101_930_119_817_240_44),
    (0.839_116_971_822_218_8, 0.083_276_741_576_704_75),
    (0.912_234_428_251_326, 0.062_672_048_334_109_07),
    (0.963_971_927_277_913_8, 0.040_601_429_800_386_94),
    (0.993_128_599_185_094_9, 0.017_614_007_139_152_118),
];

impl Schedule {
    /// Validates `spec` into a schedule: at least one point, finite times strictly increasing
    /// (s), and values of the given [`Sign`] at every point. A linear interpolation keeps the
    /// sign of its points, so `value(t)` has it for every `t` too.
    ///
    /// # Errors
    /// A [`ParameterError`] naming `parameter` (the config key, e.g. `"external_force"`), with
    /// the offending time or value (or `0`, the number of points, for an empty table).
    ///
    /// ```
    /// use sinterdem::schedule::{Schedule, Sign};
    /// assert!(Schedule::new("stress", -2.0e6, Sign::Any).is_ok());
    /// assert!(Schedule::new("external_force", 2.0e-3, Sign::NonNegative).is_ok());
    /// assert!(Schedule::new("external_force", -1.0, Sign::NonNegative).is_err());
    /// assert!(Schedule::new("external_force", f64::NAN, Sign::Any).is_err());
    /// assert!(Schedule::new("external_force", Vec::<(f64, f64)>::new(), Sign::Any).is_err());
    /// ```
    pub fn new(
        parameter: &'static str,
        spec: impl Into<ScheduleSpec>,
        sign: Sign,
    ) -> Result<Self, ParameterError> {
        let spec = spec.into();
        let check_value = |v: f64| -> Result<(), ParameterError> {
            let (ok, expected) = match sign {
                Sign::Any => (v.is_finite(), "finite values at every point"),
                Sign::NonNegative => (v.is_finite() && v >= 0.0, "finite values >= 0 at every point"),
                Sign::Positive => (v.is_finite() && v > 0.0, "finite values > 0 at every point"),
            };
            if ok {
                Ok(())
            } else {
                Err(ParameterError::new(parameter, v, expected))
            }
        };
        match &spec {
            ScheduleSpec::Constant(v) => check_value(*v)?,
            ScheduleSpec::Table(points) => {
                if points.is_empty() {
                    return Err(ParameterError::new(
                        parameter,
                        0.0,
                        "a constant or a table of at least one (time s, value) point",
                    ));
                }
                let mut previous = f64::NEG_INFINITY;
                for &(t, v) in points {
                    if !t.is_finite() || t <= previous {
                        return Err(ParameterError::new(
                            parameter,
                            t,
                            "finite, strictly increasing table times in s",
                        ));
                    }
                    previous = t;
                    check_value(v)?;
                }
            }
        }
        Ok(Self { spec })
    }

    /// A temperature history in K: [`Schedule::new`] with the parameter name `"temperature"`
    /// and [`Sign::Positive`]. A constant temperature is `Schedule::temperature(1673.0)`.
    ///
    /// # Errors
    /// A [`ParameterError`] naming `temperature`, as for [`Schedule::new`].
    ///
    /// ```
    /// use sinterdem::schedule::Schedule;
    /// assert_eq!(Schedule::temperature(1673.0)?.value(1e3), 1673.0);
    /// let err = Schedule::temperature(vec![(0.0, 1273.0), (60.0, -1.0)]).unwrap_err();
    /// assert_eq!((err.parameter, err.value), ("temperature", -1.0));
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    pub fn temperature(spec: impl Into<ScheduleSpec>) -> Result<Self, ParameterError> {
        Self::new("temperature", spec, Sign::Positive)
    }

    /// The validated specification.
    #[must_use]
    pub fn spec(&self) -> &ScheduleSpec {
        &self.spec
    }

    /// True for a constant schedule (a table of one point is constant too).
    #[must_use]
    pub fn is_constant(&self) -> bool {
        self.breakpoints().len() <= 1
    }

    /// The table points `(time s, value)`, times strictly increasing; empty for a constant.
    #[must_use]
    pub fn breakpoints(&self) -> &[(f64, f64)] {
        match &self.spec {
            ScheduleSpec::Constant(_) => &[],
            ScheduleSpec::Table(points) => points,
        }
    }

    /// The value at time `t` (s): linear between table points, constant outside them. NaN for a
    /// NaN `t`.
    #[must_use]
    pub fn value(&self, t: f64) -> f64 {
        let points = match &self.spec {
            ScheduleSpec::Constant(v) => return *v,
            ScheduleSpec::Table(points) => points.as_slice(),
        };
        if t.is_nan() {
            return f64::NAN;
        }
        let first = points[0];
        let last = points[points.len() - 1];
        if t <= first.0 {
            return first.1;
        }
        if t >= last.0 {
            return last.1;
        }
        // first.0 < t < last.0: the segment [t_i, t_{i+1}] with t_i < t <= t_{i+1}.
        let i = points.partition_point(|p| p.0 < t) - 1;
        interpolate(points[i], points[i + 1], t)
    }

    /// The time integral `int_{t0}^{t1} f(value(t)) dt`, with `t0`, `t1` in s; the unit is that
    /// of `f` times s. For `t1 < t0` it is minus the integral over `[t1, t0]`.
    ///
    /// Constant parts (a constant schedule, before the first and after the last point) are
    /// exact: `f(v) (t1 - t0)`. On each linear segment the integrand `f(v_i + s (t - t_i))` is
    /// integrated by a 20-point Gauss-Legendre rule, bisected adaptively until the two halves
    /// agree with the whole to 1e-14 of the segment's integral. `f` should be smooth on the
    /// range of the schedule's values (it is for `D_eff(T)` at `T > 0`).
    ///
    /// Accuracy measured against 40-digit quadrature (mpmath) for `f = D_eff` of the
    /// illustrative parameter set (`docs/model.md`):
    /// ramps 1273 -> 1573 K over 1800 s, 293 -> 1673 K over 600 s and 1673 -> 1273 K over
    /// 10 s, whole ramps, partial intervals and intervals past both ends: relative error
    /// below 1.1e-15
    /// (`tests/exact.rs` checks 1e-10 against an independent composite Simpson rule and the
    /// constant case to 1e-13).
    ///
    /// ```
    /// use sinterdem::schedule::Schedule;
    /// let t = Schedule::temperature(vec![(0.0, 1000.0), (10.0, 2000.0)])?;
    /// let mean = t.integral(0.0, 10.0, |temp| temp) / 10.0; // K
    /// assert!((mean - 1500.0).abs() < 1e-10);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[must_use]
    pub fn integral<F: Fn(f64) -> f64>(&self, t0: f64, t1: f64, f: F) -> f64 {
        if t0.is_nan() || t1.is_nan() {
            return f64::NAN;
        }
        if t1 < t0 {
            return -self.integral(t1, t0, f);
        }
        if t1 == t0 {
            return 0.0;
        }
        let points = match &self.spec {
            ScheduleSpec::Constant(v) => return f(*v) * (t1 - t0),
            ScheduleSpec::Table(points) => points.as_slice(),
        };
        let first = points[0];
        let last = points[points.len() - 1];
        let mut total = 0.0;
        if t0 < first.0 {
            total += f(first.1) * (t1.min(first.0) - t0);
        }
        for w in points.windows(2) {
            let (lo, hi) = (t0.max(w[0].0), t1.min(w[1].0));
            if lo < hi {
                total += segment_integral(w[0], w[1], lo, hi, &f);
            }
        }
        if t1 > last.0 {
            total += f(last.1) * (t1 - t0.max(last.0));
        }
        total
    }

    /// The time `t >= t0` (s) at which `int_{t0}^{t} f(value(t')) dt'` reaches `target`: the
    /// inverse of [`Schedule::integral`] for a positive `f`.
    ///
    /// `t0` for `target <= 0`; `f64::INFINITY` if the integral never reaches `target` (when
    /// `f` of the last value is not positive); NaN for NaN input. On constant parts the time
    /// is exact (`t0 + target/f(v)`); inside a linear segment a Newton iteration safeguarded
    /// by bisection converges to a few ulps of the time (the integral at the returned time
    /// matches `target` to ~1e-14 relative).
    ///
    /// ```
    /// use sinterdem::schedule::Schedule;
    /// let t = Schedule::temperature(vec![(0.0, 1000.0), (10.0, 2000.0)])?;
    /// let at = t.time_of_integral(0.0, 7500.0, |temp| temp); // s
    /// assert!((t.integral(0.0, at, |temp| temp) - 7500.0).abs() < 1e-9);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[must_use]
    pub fn time_of_integral<F: Fn(f64) -> f64>(&self, t0: f64, target: f64, f: F) -> f64 {
        if t0.is_nan() || target.is_nan() {
            return f64::NAN;
        }
        if target <= 0.0 {
            return t0;
        }
        let points = match &self.spec {
            ScheduleSpec::Constant(v) => return constant_time(t0, target, f(*v)),
            ScheduleSpec::Table(points) => points.as_slice(),
        };
        let first = points[0];
        let last = points[points.len() - 1];
        let mut start = t0;
        let mut remaining = target;
        if start < first.0 {
            let rate = f(first.1);
            let piece = rate * (first.0 - start);
            if piece >= remaining {
                return constant_time(start, remaining, rate);
            }
            remaining -= piece;
            start = first.0;
        }
        for w in points.windows(2) {
            if w[1].0 <= start {
                continue;
            }
            let lo = start.max(w[0].0);
            let piece = segment_integral(w[0], w[1], lo, w[1].0, &f);
            if piece >= remaining {
                return segment_time(w[0], w[1], lo, remaining, piece, &f);
            }
            remaining -= piece;
            start = w[1].0;
        }
        constant_time(start.max(last.0), remaining, f(last.1))
    }

    /// `theta = int_{t0}^{t1} D_eff(T(t)) dt` in m^5/N for this schedule as the temperature
    /// `T` (K), with `D_eff` the law's [`Sintering::diffusivity`] (m^5/(N s), time scaling
    /// included); `t0`, `t1` in s. See [`Schedule::integral`] for the accuracy.
    ///
    /// ```
    /// use sinterdem::{Sintering, SinteringParams};
    /// use sinterdem::schedule::Schedule;
    /// let law = Sintering::new(SinteringParams::default())?;
    /// let t = Schedule::temperature(1673.0)?;
    /// let theta = t.diffusivity_integral(&law, 0.0, 3600.0); // m^5/N
    /// assert!((theta / (law.diffusivity(1673.0) * 3600.0) - 1.0).abs() < 1e-14);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[must_use]
    pub fn diffusivity_integral(&self, law: &Sintering, t0: f64, t1: f64) -> f64 {
        self.integral(t0, t1, |temp| law.diffusivity(temp))
    }

    /// The time `t >= t0` (s) at which [`Schedule::diffusivity_integral`] from `t0` reaches
    /// `theta` (m^5/N); see [`Schedule::time_of_integral`].
    #[must_use]
    pub fn time_of_diffusivity_integral(&self, law: &Sintering, t0: f64, theta: f64) -> f64 {
        self.time_of_integral(t0, theta, |temp| law.diffusivity(temp))
    }
}

impl TryFrom<ScheduleSpec> for Schedule {
    type Error = ParameterError;

    /// [`Schedule::new`] with the parameter name `"schedule"` and [`Sign::Any`].
    fn try_from(spec: ScheduleSpec) -> Result<Self, ParameterError> {
        Self::new("schedule", spec, Sign::Any)
    }
}

impl From<Schedule> for ScheduleSpec {
    fn from(schedule: Schedule) -> Self {
        schedule.spec
    }
}

/// Linear interpolation between the points `p` and `q` at time `t`.
#[inline]
fn interpolate(p: (f64, f64), q: (f64, f64), t: f64) -> f64 {
    p.1 + (q.1 - p.1) * ((t - p.0) / (q.0 - p.0))
}

/// The time at which a constant rate `rate` accumulates `amount` from `start`.
fn constant_time(start: f64, amount: f64, rate: f64) -> f64 {
    if rate > 0.0 {
        start + amount / rate
    } else if rate.is_nan() {
        f64::NAN
    } else {
        f64::INFINITY
    }
}

/// 20-point Gauss-Legendre estimate of `int_a^b g`.
#[inline]
fn gauss_legendre<G: Fn(f64) -> f64>(g: &G, a: f64, b: f64) -> f64 {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let sum: f64 = GAUSS_LEGENDRE_20
        .iter()
        .map(|&(x, w)| w * (g(mid - half * x) + g(mid + half * x)))
        .sum();
    sum * half
}

/// Adaptive bisection: accepts the two halves of `[a, b]` once they agree with `whole` (the
/// rule on all of `[a, b]`) to the absolute tolerance `tol`. `budget` caps the number of
/// bisections over the whole recursion, so a non-smooth `g` cannot make it run away.
fn adaptive<G: Fn(f64) -> f64>(
    g: &G,
    a: f64,
    b: f64,
    whole: f64,
    tol: f64,
    depth: u32,
    budget: &mut u32,
) -> f64 {
    let mid = 0.5 * (a + b);
    let left = gauss_legendre(g, a, mid);
    let right = gauss_legendre(g, mid, b);
    let refined = left + right;
    if depth == 0 || *budget == 0 || (refined - whole).abs() <= tol || !(mid > a && mid < b) {
        return refined;
    }
    *budget -= 1;
    adaptive(g, a, mid, left, tol, depth - 1, budget) + adaptive(g, mid, b, right, tol, depth - 1, budget)
}

/// `int_lo^hi f(value(t)) dt` with `[lo, hi]` inside the segment from `p` to `q`.
fn segment_integral<F: Fn(f64) -> f64>(p: (f64, f64), q: (f64, f64), lo: f64, hi: f64, f: &F) -> f64 {
    let g = |t: f64| f(interpolate(p, q, t));
    let whole = gauss_legendre(&g, lo, hi);
    let tol = QUADRATURE_TOLERANCE * whole.abs();
    let mut budget = QUADRATURE_BISECTIONS;
    adaptive(&g, lo, hi, whole, tol, QUADRATURE_DEPTH, &mut budget)
}

/// The time in `[lo, q.0]` at which `int_lo^t f(value)` reaches `amount`, knowing that the
/// whole piece integrates to `piece >= amount`.
fn segment_time<F: Fn(f64) -> f64>(
    p: (f64, f64),
    q: (f64, f64),
    lo: f64,
    amount: f64,
    piece: f64,
    f: &F,
) -> f64 {
    let guess = lo + (q.0 - lo) * (amount / piece);
    let tolerance = Tolerance {
        relative: 2.0 * f64::EPSILON,
        floor: q.0 - lo,
    };
    bracketed_newton(lo, q.0, guess, tolerance, |t| {
        let residual = segment_integral(p, q, lo, t, f) - amount;
        (residual, t - residual / f(interpolate(p, q, t)))
    })
}

/// When [`bracketed_newton`] stops: once a step moves the iterate `x` by at most
/// `relative * max(|x|, floor)`, or the bracket is that narrow.
#[derive(Clone, Copy)]
pub(crate) struct Tolerance {
    /// Relative step size.
    pub(crate) relative: f64,
    /// Absolute scale below which `|x|` does not shrink the tolerance.
    pub(crate) floor: f64,
}

/// The root in `[lo, hi]` of an increasing function by Newton steps safeguarded with
/// bisection, starting from `x0`. `newton(x)` returns the residual at `x` (negative below the
/// root) and the Newton iterate from `x`; an iterate outside the current bracket is replaced
/// by the bracket's midpoint. At most 200 iterations.
pub(crate) fn bracketed_newton(
    mut lo: f64,
    mut hi: f64,
    x0: f64,
    tolerance: Tolerance,
    mut newton: impl FnMut(f64) -> (f64, f64),
) -> f64 {
    let mut x = x0;
    for _ in 0..INVERSE_ITERATIONS {
        let (residual, proposal) = newton(x);
        if residual == 0.0 {
            return x;
        }
        if residual < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let next = if proposal > lo && proposal < hi {
            proposal
        } else {
            0.5 * (lo + hi)
        };
        let step = (next - x).abs();
        x = next;
        let scale = tolerance.relative * x.abs().max(tolerance.floor);
        if step <= scale || hi - lo <= scale {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 20-point rule integrates `x^k` on `[-1, 1]` exactly (to rounding) up to `k = 39`.
    #[test]
    fn gauss_legendre_table_is_exact_to_degree_39() {
        for k in 0..40 {
            let integral = gauss_legendre(&|x: f64| x.powi(k), -1.0, 1.0);
            let exact = if k % 2 == 0 { 2.0 / f64::from(k + 1) } else { 0.0 };
            assert!((integral - exact).abs() < 4e-16, "x^{k}: {integral} vs {exact}");
        }
    }
}
