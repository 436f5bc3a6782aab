//! Two-particle studies: one contact between two spheres, from compaction into sintering.
//!
//! A pair is a one-degree-of-freedom problem: the overlap `u` and its rate. The same inputs
//! ([`PairSetup`] and a law) can be solved three ways:
//!
//! - [`dynamic`]: the two (optionally mass-scaled) particles moved by a crate
//!   [`Integrator`](crate::integrate::Integrator), the law evaluated as a DEM code evaluates it;
//! - [`quasi_static`]: no masses; the contact force balances the external load at every
//!   instant, with adaptive steps controlled to a relative tolerance;
//! - [`exact`]: the closed-form neck growth of the purely viscous, quasi-static limit.
//!
//! Both solvers report every step as a [`Sample`] to an observer closure; [`Model`] names the
//! two for a configuration.

pub mod exact;

mod dynamic;
mod model;
mod quasi_static;

pub use dynamic::{DynamicOptions, dynamic};
pub use model::Model;
pub use quasi_static::{QuasiStaticOptions, quasi_static};

use crate::error::{ParameterError, positive};
use crate::geometry::Kinematics;
use crate::law::{ContactForce, ContactModel, Step};
use crate::schedule::Schedule;
use crate::stability::Instability;
use core::f64::consts::PI;
use thiserror::Error;

/// The two particles and what is done to them.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSetup {
    /// Radii `r_1`, `r_2` in m (unequal allowed).
    pub radii: [f64; 2],
    /// Density in kg/m^3 (before mass scaling).
    pub density: f64,
    /// Overlap `u` in m at the start, `> 0`.
    pub initial_overlap: f64,
    /// Temperature history `T(t)` in K.
    pub temperature: Schedule,
    /// External compressive force `P(t)` in N pushing the particles together, `>= 0`.
    pub external_force: Schedule,
}

impl PairSetup {
    /// Checks radii, density and initial overlap.
    ///
    /// # Errors
    /// A [`ParameterError`] naming the field.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("radii[0]", self.radii[0], "a finite value > 0 m")?;
        positive("radii[1]", self.radii[1], "a finite value > 0 m")?;
        positive("density", self.density, "a finite value > 0 kg/m^3")?;
        let r_min = self.radii[0].min(self.radii[1]);
        if !(self.initial_overlap > 0.0 && self.initial_overlap < r_min) {
            return Err(ParameterError::new(
                "initial_overlap",
                self.initial_overlap,
                "a value in (0, min radius) m",
            ));
        }
        Ok(())
    }

    /// Masses in kg, times `mass_scaling`.
    #[must_use]
    pub fn masses(&self, mass_scaling: f64) -> [f64; 2] {
        self.radii
            .map(|r| mass_scaling * self.density * 4.0 / 3.0 * PI * r * r * r)
    }

    /// The checks both models make before a run, in this order: the setup, the model's
    /// `options` (the result of their own check), the end time `end_time` (s).
    fn check_run(&self, options: Result<(), ParameterError>, end_time: f64) -> Result<(), ParameterError> {
        self.validate()?;
        options?;
        positive("end_time", end_time, "a finite value > 0 s")?;
        Ok(())
    }

    /// The start of a run at `t = 0` with kinematics `kin` and a first step `dt` (s): the
    /// contact in the state that carries the load `P(0)` ([`ContactModel::activate`]), its
    /// force, and the initial sample, which is observed.
    fn start<L: ContactModel>(
        &self,
        law: &L,
        kin: &Kinematics,
        dt: f64,
        observe: &mut impl FnMut(&Sample),
    ) -> Result<(L::State, ContactForce, Sample), PairError> {
        let load = self.external_force.value(0.0);
        let step = Step::new(dt, 0.0, self.temperature.value(0.0))?;
        let (state, force) = law.activate(kin, &step, load);
        let sample = Sample::new(law, kin, &state, force, &step, load);
        observe(&sample);
        Ok((state, force, sample))
    }

    /// The contact's kinematics at overlap `u` (m) and approach rate `v` (m/s) for particles of
    /// `masses` (kg).
    #[must_use]
    #[inline]
    pub fn kinematics(&self, u: f64, v: f64, masses: [f64; 2]) -> Kinematics {
        Kinematics::new(u, v, self.radii[0], self.radii[1], masses[0], masses[1])
    }
}

/// The state of the pair after one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time in s.
    pub time: f64,
    /// Overlap `u` in m.
    pub overlap: f64,
    /// Viscous displacement `u_v` in m (0 for laws without a Maxwell branch).
    pub viscous_displacement: f64,
    /// Neck radius `a` in m (0 for laws without a neck).
    pub neck_radius: f64,
    /// The contact force and its parts.
    pub force: ContactForce,
    /// Viscosity `eta = tau k_n` in N s/m (infinite without a Maxwell branch).
    pub viscosity: f64,
    /// Temperature in K.
    pub temperature: f64,
    /// External compressive force in N.
    pub external_force: f64,
    /// Energy dissipated in the contact so far, J.
    pub dissipated: f64,
    /// Kinetic energy in J (0 in the quasi-static model).
    pub kinetic_energy: f64,
}

impl Sample {
    /// The sample of a step under the load `external_force` (N), before any energy is added.
    fn new<L: ContactModel>(
        law: &L,
        kin: &Kinematics,
        state: &L::State,
        force: ContactForce,
        step: &Step,
        external_force: f64,
    ) -> Self {
        Self {
            time: step.time(),
            overlap: kin.overlap,
            viscous_displacement: law.viscous_displacement(state),
            neck_radius: law.neck_radius(kin, state),
            force,
            viscosity: force.relaxation_time * force.stiffness,
            temperature: step.temperature(),
            external_force,
            dissipated: 0.0,
            kinetic_energy: 0.0,
        }
    }
}

/// What a whole run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Steps taken (accepted steps for the quasi-static model).
    pub steps: u64,
    /// Steps rejected by the step control (quasi-static model only).
    pub rejected: u64,
    /// Smallest and largest step used, s.
    pub step_range: (f64, f64),
    /// The last sample.
    pub last: Sample,
    /// Largest ratio of kinetic energy to the contact's elastic energy seen after the first
    /// tenth of the run (dynamic model; 0 for quasi-static): how far from quasi-static it was.
    pub max_kinetic_ratio: f64,
}

/// Why a two-particle run stopped early.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PairError {
    /// An input was out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The dynamic run blew up.
    #[error(transparent)]
    Unstable(#[from] Instability),
    /// The dynamic run's energy books drifted beyond
    /// [`DriftMonitor::DEFAULT_LIMIT`](crate::stability::DriftMonitor::DEFAULT_LIMIT): a slow
    /// blow-up.
    #[error(transparent)]
    Drift(#[from] crate::stability::EnergyDrift),
    /// The quasi-static model found no force balance, or its step fell below the round-off
    /// level of the time.
    #[error("quasi-static model failed at t = {time:e} s: {reason}")]
    NoEquilibrium {
        /// Time in s of the failed step.
        time: f64,
        /// What failed.
        reason: &'static str,
    },
}
