//! Adaptive step-size control shared by the quasi-static solvers.
//!
//! A solver takes a step of length `dt`, estimates its local error and divides it by the
//! tolerance: `err <= 1` accepts the step. [`StepController::next`] turns that ratio into the
//! next step, for an error estimate whose leading term grows as `dt^(order + 1)`.

/// The step-size rule of an adaptive solver: accept when `err <= 1`, and scale the next step
/// by `safety err^(-1/(order + 1))`, clamped to `[min_factor, max_factor]`.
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
        let accepted = err <= 1.0;
        let factor = if err > 0.0 {
            self.safety * err.powf(-1.0 / f64::from(self.order + 1))
        } else {
            self.max_factor
        };
        let factor = if accepted {
            factor.min(self.max_factor)
        } else {
            factor.clamp(self.min_factor, 1.0)
        };
        (accepted, dt * factor)
    }
}
