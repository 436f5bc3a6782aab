//! Adaptive step-size control shared by the quasi-static solvers.
//!
//! A solver takes a step of length `dt`, estimates its local error and divides it by the
//! tolerance: `err <= 1` accepts the step. [`StepController::next`] turns that ratio into the
//! next step, for an error estimate whose leading term grows as `dt^(order + 1)`.
//!
//! `order` is the order of the *estimate*, not necessarily of the solution a solver keeps:
//! [`pair::quasi_static`](crate::pair::quasi_static) estimates the error of a second-order
//! value (`order = 2`) and keeps a third-order one (local extrapolation), so its error is
//! below what the tolerance allows.

/// The step-size rule of an adaptive solver: accept when `err <= 1`, and scale the next step
/// by `safety err^(-1/(order + 1))`, clamped to `[min_factor, max_factor]` after an accepted
/// step and to `[min_factor, 1]` after a rejected one. An error that is not a number (a failed
/// estimate) rejects the step and shrinks it by `min_factor`.
///
/// The factor is the elementary (integral) controller: with `err` the estimate over the
/// tolerance and `p = order + 1`, `safety err^(-1/p)` times the step would have met
/// `err = safety^p`. Plain data: a solver keeps one per run, or builds one per step when the
/// order of its estimate changes from step to step.
///
/// ```
/// use sinterdem::step_control::StepController;
/// let c = StepController::new(1);
/// let (accepted, dt) = c.next(0.25, 1.0);
/// assert!(accepted && dt > 1.0);
/// let (accepted, dt) = c.next(4.0, 1.0);
/// assert!(!accepted && dt < 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepController {
    /// Order of the error estimate: the local error grows as `dt^(order + 1)`.
    pub order: u32,
    /// Factor below the step the estimate predicts, in `(0, 1)`.
    pub safety: f64,
    /// Smallest factor applied to a rejected step.
    pub min_factor: f64,
    /// Largest factor applied to an accepted step.
    pub max_factor: f64,
}

impl StepController {
    /// The default rule for an estimate of the given order: safety 0.9, factors in `[0.1, 4]`.
    #[must_use]
    pub fn new(order: u32) -> Self {
        Self {
            order,
            safety: 0.9,
            min_factor: 0.1,
            max_factor: 4.0,
        }
    }

    /// Whether a step of `dt` (s) whose error over tolerance is `err` is accepted, and the next
    /// step in s (the retry when rejected).
    #[must_use]
    pub fn next(&self, err: f64, dt: f64) -> (bool, f64) {
        if err.is_nan() {
            return (false, dt * self.min_factor);
        }
        let accepted = err <= 1.0;
        let factor = if err > 0.0 {
            self.safety * err.powf(-1.0 / f64::from(self.order + 1))
        } else {
            self.max_factor
        };
        let factor = if accepted {
            factor.clamp(self.min_factor, self.max_factor)
        } else {
            factor.clamp(self.min_factor, 1.0)
        };
        (accepted, dt * factor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_up_to_one_and_scales_by_the_order() {
        for order in 1..=3 {
            let c = StepController::new(order);
            let exponent = -1.0 / f64::from(order + 1);
            // Within the clamps the factor is safety err^(-1/(order + 1)).
            for err in [0.3, 0.7, 1.0] {
                let (accepted, dt) = c.next(err, 2.0);
                assert!(accepted, "order {order}, err {err}");
                assert!((dt - 2.0 * 0.9 * f64::powf(err, exponent)).abs() < 1e-15, "{dt}");
            }
            for err in [1.0 + 1e-12, 2.0, 30.0] {
                let (accepted, dt) = c.next(err, 2.0);
                assert!(!accepted, "order {order}, err {err}");
                assert!((dt - 2.0 * 0.9 * f64::powf(err, exponent)).abs() < 1e-15, "{dt}");
            }
        }
        // An estimate of order 2 halves its error when the step shrinks by 2^(1/3).
        let (_, dt) = StepController::new(2).next(8.0, 1.0);
        assert!((dt - 0.45).abs() < 1e-15, "{dt}");
    }

    #[test]
    fn factors_are_clamped() {
        let c = StepController::new(1);
        // A tiny or zero error grows the step by max_factor at most.
        assert_eq!(c.next(1e-12, 1.0), (true, 4.0));
        assert_eq!(c.next(0.0, 1.0), (true, 4.0));
        // A huge error shrinks it by min_factor at most.
        assert_eq!(c.next(1e6, 1.0), (false, 0.1));
        assert_eq!(c.next(f64::INFINITY, 1.0), (false, 0.1));
        // A rejected step never grows, whatever the safety factor.
        let loose = StepController { safety: 1.5, ..c };
        assert_eq!(loose.next(1.1, 1.0), (false, 1.0));
        // A failed estimate rejects and shrinks.
        assert_eq!(c.next(f64::NAN, 1.0), (false, 0.1));
    }
}
