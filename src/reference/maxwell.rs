//! The Maxwell element along exactly solvable paths.
//!
//! A spring `k` (N/m) in series with a dashpot `eta` (N s/m) carries one force `F_M` (N,
//! compression-positive) through both: `u = u_e + u_v` with `F_M = k u_e` and
//! `du_v/dt = F_M/eta`, so `dF_M/dt = k (du/dt - F_M/eta)` with relaxation time
//! `tau = eta/k` (s). The overlap `u` (m) is positive in contact and `du/dt` positive while the
//! particles approach; the viscous displacement `u_v` (m) starts at 0. Each path below gives
//! the overlap it prescribes and the force and viscous displacement it produces, as a
//! [`MaxwellSolution`]; a law is checked by driving it along [`MaxwellSolution::overlap`] and
//! comparing.

use crate::error::{ParameterError, positive};

/// A Maxwell path and its exact solution.
pub trait MaxwellSolution {
    /// Overlap `u(t)` in m that the path prescribes at time `t` (s).
    fn overlap(&self, t: f64) -> f64;

    /// Force `F_M(t)` in N.
    fn force(&self, t: f64) -> f64;

    /// Viscous displacement `u_v(t)` in m.
    fn viscous_displacement(&self, t: f64) -> f64;

    /// The velocity in m/s a displacement-driven law sees over the step from `t0` to `t1`:
    /// the step mean `(u(t1) - u(t0))/(t1 - t0)`, as a central-difference (Verlet) code has it.
    fn step_velocity(&self, t0: f64, t1: f64) -> f64 {
        (self.overlap(t1) - self.overlap(t0)) / (t1 - t0)
    }
}

fn element(stiffness: f64, viscosity: f64) -> Result<(), ParameterError> {
    positive("stiffness", stiffness, "a finite value > 0 N/m")?;
    if viscosity.is_nan() || viscosity <= 0.0 {
        return Err(ParameterError::new(
            "viscosity",
            viscosity,
            "a value > 0 N s/m (infinity allowed)",
        ));
    }
    Ok(())
}

fn finite(parameter: &'static str, value: f64, expected: &'static str) -> Result<(), ParameterError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParameterError::new(parameter, value, expected))
    }
}

/// Loading at constant velocity `v` from `F_M = 0`:
///
/// ```text
/// u(t) = u_0 + v t,   F_M(t) = eta v (1 - exp(-t/tau)),   u_v(t) = v t - F_M(t)/k.
/// ```
///
/// ```
/// use sinterdem::reference::{MaxwellLoading, MaxwellSolution};
///
/// let p = MaxwellLoading { stiffness: 1e4, viscosity: 1.0, velocity: 1e-3, initial_overlap: 1e-6 };
/// p.validate()?;
/// // After many tau the dashpot carries the load: F -> eta v.
/// assert!((p.force(50.0 * p.tau()) - 1e-3).abs() < 1e-15);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxwellLoading {
    /// Spring `k` in N/m (finite, > 0).
    pub stiffness: f64,
    /// Dashpot `eta` in N s/m (> 0).
    pub viscosity: f64,
    /// Loading velocity `v` in m/s (finite; > 0 compresses).
    pub velocity: f64,
    /// Overlap `u_0` at `t = 0` in m (> 0 keeps the contact closed from the start).
    pub initial_overlap: f64,
}

impl MaxwellLoading {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        element(self.stiffness, self.viscosity)?;
        finite("velocity", self.velocity, "a finite value in m/s")?;
        finite("initial_overlap", self.initial_overlap, "a finite value in m")
    }

    /// Relaxation time `tau = eta/k` in s.
    #[must_use]
    pub fn tau(&self) -> f64 {
        self.viscosity / self.stiffness
    }
}

impl MaxwellSolution for MaxwellLoading {
    fn overlap(&self, t: f64) -> f64 {
        self.initial_overlap + self.velocity * t
    }

    /// `eta v (1 - exp(-t/tau))`, written with `expm1` so that it stays exact for `t << tau`.
    fn force(&self, t: f64) -> f64 {
        -self.viscosity * self.velocity * (-t / self.tau()).exp_m1()
    }

    fn viscous_displacement(&self, t: f64) -> f64 {
        self.velocity * t - self.force(t) / self.stiffness
    }

    /// Exactly `v`: the path is linear.
    fn step_velocity(&self, _t0: f64, _t1: f64) -> f64 {
        self.velocity
    }
}

/// Relaxation at a held overlap from `F_M(0) = F_0`:
///
/// ```text
/// u(t) = u,   F_M(t) = F_0 exp(-t/tau),   u_v(t) = u - F_M(t)/k.
/// ```
///
/// `u_v` is measured so that the elastic part is `u - u_v`; the element starts with
/// `u_v(0) = u - F_0/k`.
///
/// ```
/// use sinterdem::reference::{MaxwellRelaxation, MaxwellSolution};
///
/// let p = MaxwellRelaxation { stiffness: 1e4, viscosity: 1.0, initial_force: 2e-3, overlap: 1e-6 };
/// assert!((p.force(p.tau()) - 2e-3 / std::f64::consts::E).abs() < 1e-18);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxwellRelaxation {
    /// Spring `k` in N/m (finite, > 0).
    pub stiffness: f64,
    /// Dashpot `eta` in N s/m (> 0).
    pub viscosity: f64,
    /// Force `F_0` at `t = 0` in N (finite).
    pub initial_force: f64,
    /// The held overlap `u` in m (finite).
    pub overlap: f64,
}

impl MaxwellRelaxation {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        element(self.stiffness, self.viscosity)?;
        finite("initial_force", self.initial_force, "a finite value in N")?;
        finite("overlap", self.overlap, "a finite value in m")
    }

    /// Relaxation time `tau = eta/k` in s.
    #[must_use]
    pub fn tau(&self) -> f64 {
        self.viscosity / self.stiffness
    }
}

impl MaxwellSolution for MaxwellRelaxation {
    fn overlap(&self, _t: f64) -> f64 {
        self.overlap
    }

    fn force(&self, t: f64) -> f64 {
        self.initial_force * (-t / self.tau()).exp()
    }

    fn viscous_displacement(&self, t: f64) -> f64 {
        self.overlap - self.force(t) / self.stiffness
    }

    /// Exactly 0.
    fn step_velocity(&self, _t0: f64, _t1: f64) -> f64 {
        0.0
    }
}

/// Creep under a constant force `F` applied at `t = 0` to the element at rest (`u = 0`,
/// `F_M = 0`): the spring jumps to `F/k`, then the dashpot flows at `F/eta`:
///
/// ```text
/// u(t) = F/k + F t/eta,   F_M(t) = F,   u_v(t) = F t/eta.
/// ```
///
/// ```
/// use sinterdem::reference::{MaxwellCreep, MaxwellSolution};
///
/// let p = MaxwellCreep { stiffness: 1e4, viscosity: 10.0, force: 1e-3 };
/// assert_eq!(p.overlap(0.0), 1e-7); // the elastic jump F/k
/// assert!((p.overlap(2.0) - (1e-7 + 2e-4)).abs() < 1e-18);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxwellCreep {
    /// Spring `k` in N/m (finite, > 0).
    pub stiffness: f64,
    /// Dashpot `eta` in N s/m (> 0; infinity gives the spring alone).
    pub viscosity: f64,
    /// The held force `F` in N (finite; > 0 compresses).
    pub force: f64,
}

impl MaxwellCreep {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        element(self.stiffness, self.viscosity)?;
        finite("force", self.force, "a finite value in N")
    }
}

impl MaxwellSolution for MaxwellCreep {
    fn overlap(&self, t: f64) -> f64 {
        self.force / self.stiffness + self.force * t / self.viscosity
    }

    fn force(&self, _t: f64) -> f64 {
        self.force
    }

    fn viscous_displacement(&self, t: f64) -> f64 {
        self.force * t / self.viscosity
    }
}

/// The harmonic path `u(t) = u_0 + U sin(w t)` from `F_M(0) = 0`, `u_v(0) = 0`.
///
/// `dF/dt + F/tau = k U w cos(w t)` gives
///
/// ```text
/// F_M(t) = A (cos(w t) - exp(-t/tau)) + B sin(w t),
/// A = k U w tau/(1 + (w tau)^2),   B = w tau A,   u_v(t) = U sin(w t) - F_M(t)/k.
/// ```
///
/// The velocity varies along the path, so a scheme's time-discretisation error is not hidden
/// by a constant forcing.
///
/// ```
/// use sinterdem::reference::{MaxwellSinusoid, MaxwellSolution};
///
/// let p = MaxwellSinusoid {
///     stiffness: 1.0, viscosity: 1.0, mean_overlap: 2.0, amplitude: 1.0, angular_frequency: 1.0,
/// };
/// let t: f64 = 0.3;
/// let expected = 0.5 * (t.cos() + t.sin() - (-t).exp());
/// assert!((p.force(t) - expected).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxwellSinusoid {
    /// Spring `k` in N/m (finite, > 0).
    pub stiffness: f64,
    /// Dashpot `eta` in N s/m (finite, > 0).
    pub viscosity: f64,
    /// Mean overlap `u_0` in m (> amplitude, so that the contact stays closed).
    pub mean_overlap: f64,
    /// Amplitude `U` in m (finite).
    pub amplitude: f64,
    /// Angular frequency `w` in 1/s (finite).
    pub angular_frequency: f64,
}

impl MaxwellSinusoid {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        element(self.stiffness, self.viscosity)?;
        positive("viscosity", self.viscosity, "a finite value > 0 N s/m")?;
        finite("mean_overlap", self.mean_overlap, "a finite value in m")?;
        finite("amplitude", self.amplitude, "a finite value in m")?;
        finite(
            "angular_frequency",
            self.angular_frequency,
            "a finite value in 1/s",
        )
    }
}

impl MaxwellSolution for MaxwellSinusoid {
    fn overlap(&self, t: f64) -> f64 {
        self.mean_overlap + self.amplitude * (self.angular_frequency * t).sin()
    }

    fn force(&self, t: f64) -> f64 {
        let tau = self.viscosity / self.stiffness;
        let w = self.angular_frequency;
        let a = self.stiffness * self.amplitude * w * tau / (1.0 + (w * tau).powi(2));
        let b = w * tau * a;
        a * ((w * t).cos() - (-t / tau).exp()) + b * (w * t).sin()
    }

    fn viscous_displacement(&self, t: f64) -> f64 {
        self.amplitude * (self.angular_frequency * t).sin() - self.force(t) / self.stiffness
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each closed form satisfies `dF/dt = k (du/dt - F/eta)` and `du_v/dt = F/eta`
    /// (central differences, 1e-6 relative).
    #[test]
    fn closed_forms_solve_the_element() {
        let (k, eta) = (2.0, 3.0);
        let paths: [&dyn MaxwellSolution; 4] = [
            &MaxwellLoading {
                stiffness: k,
                viscosity: eta,
                velocity: 0.7,
                initial_overlap: 1.0,
            },
            &MaxwellRelaxation {
                stiffness: k,
                viscosity: eta,
                initial_force: 0.4,
                overlap: 1.0,
            },
            &MaxwellCreep {
                stiffness: k,
                viscosity: eta,
                force: 0.4,
            },
            &MaxwellSinusoid {
                stiffness: k,
                viscosity: eta,
                mean_overlap: 2.0,
                amplitude: 0.5,
                angular_frequency: 1.3,
            },
        ];
        let h = 1e-5;
        for p in paths {
            for t in [0.1, 0.9, 2.5] {
                let d = |f: &dyn Fn(f64) -> f64| (f(t + h) - f(t - h)) / (2.0 * h);
                let f = p.force(t);
                let df = d(&|s| p.force(s));
                let du = d(&|s| p.overlap(s));
                let duv = d(&|s| p.viscous_displacement(s));
                assert!((df - k * (du - f / eta)).abs() <= 1e-6 * (df.abs() + k * du.abs() + 1e-3));
                assert!((duv - f / eta).abs() <= 1e-6 * (f.abs() / eta + 1e-3));
            }
        }
    }

    #[test]
    fn validate_names_the_field() {
        let bad = MaxwellCreep {
            stiffness: -1.0,
            viscosity: 1.0,
            force: 1.0,
        };
        assert_eq!(bad.validate().unwrap_err().parameter, "stiffness");
        let bad = MaxwellLoading {
            stiffness: 1.0,
            viscosity: 0.0,
            velocity: 1.0,
            initial_overlap: 0.0,
        };
        assert_eq!(bad.validate().unwrap_err().parameter, "viscosity");
    }
}
