//! The [`ContactModel`] trait and the normal contact laws.
//!
//! | law | equation | state |
//! |---|---|---|
//! | [`KelvinVoigt`] | `F = k_n u + c_n v`, no tension by default | none (`()`) |
//! | [`Maxwell`] | `dF_M/dt = k_n (v - F_M/eta)`, constant `eta` | [`MaxwellState`] |
//! | [`Sintering`] | `F = F_M - F_s`, `eta(a, T)` from grain-boundary diffusion | [`MaxwellState`] |
//! | [`Blend`] | `F = (1 - w) F_A + w F_B`, smooth `w` in time or temperature | both states |
//!
//! [`Law`] holds any one of them chosen at run time and hands it to generic code as its own
//! type ([`LawVisitor`]).

pub mod blend;
pub mod dispatch;
pub mod kelvin_voigt;
pub mod maxwell;
pub mod sintering;

pub use blend::{Blend, BlendState, Ramp, smoothstep};
pub use dispatch::{Law, LawVisitor};
pub use kelvin_voigt::KelvinVoigt;
pub use maxwell::{Maxwell, MaxwellScheme, MaxwellState};
pub use sintering::Sintering;

use crate::error::{ParameterError, positive};
use crate::geometry::Kinematics;

/// Where and when a contact is evaluated: the time step, the time and the temperature.
///
/// Built through [`Step::new`], which rejects non-physical values, so a law never sees a zero
/// step or a non-positive temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Step {
    dt: f64,
    time: f64,
    temperature: f64,
}

impl Step {
    /// A step of length `dt` (s, finite and > 0) ending at `time` (s, finite) at
    /// `temperature` (K, finite and > 0).
    ///
    /// # Errors
    /// A [`ParameterError`] naming `dt`, `time` or `temperature`.
    ///
    /// ```
    /// use sinterdem::Step;
    /// assert!(Step::new(1e-6, 0.0, 1673.0).is_ok());
    /// assert!(Step::new(0.0, 0.0, 1673.0).is_err());
    /// ```
    pub fn new(dt: f64, time: f64, temperature: f64) -> Result<Self, ParameterError> {
        positive("dt", dt, "a finite value > 0 s")?;
        if !time.is_finite() {
            return Err(ParameterError::new("time", time, "a finite value in s"));
        }
        positive("temperature", temperature, "a finite value > 0 K")?;
        Ok(Self {
            dt,
            time,
            temperature,
        })
    }

    /// Time step `dt` in s.
    #[must_use]
    #[inline]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Time in s at which the contact is evaluated (the end of the step).
    #[must_use]
    #[inline]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Temperature in K.
    #[must_use]
    #[inline]
    pub fn temperature(&self) -> f64 {
        self.temperature
    }
}

/// The normal force of one contact, decomposed, plus what a stability estimate needs.
///
/// All forces in N, compression-positive (MODEL.md §1): the caller applies `+total n` to
/// particle j and `-total n` to particle i. The parts always add up:
/// `total = elastic + viscous + damping - driving`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactForce {
    /// The force applied to the particles.
    pub total: f64,
    /// Force of a spring in parallel (Kelvin-Voigt `k_n u`).
    pub elastic: f64,
    /// Force through the Maxwell branch, `F_M`: the same force passes its spring and its
    /// dashpot.
    pub viscous: f64,
    /// Force of a dashpot on a rate (Kelvin-Voigt `c_n v`, limited by the no-tension clip, or
    /// the Maxwell elastic-rate dashpot).
    pub damping: f64,
    /// Sintering driving force `F_s >= 0` (attractive, subtracted from the total).
    pub driving: f64,
    /// Current tangent stiffness `dF/du` of the elastic parts in N/m.
    pub stiffness: f64,
    /// Current dashpot coefficient in N s/m.
    pub damping_coefficient: f64,
    /// Relaxation time `tau = eta/k_n` of a Maxwell branch in s, `f64::INFINITY` without one.
    pub relaxation_time: f64,
    /// Power dissipated in the contact's dashpots in W over the step just taken: `damping v`
    /// for a Kelvin-Voigt dashpot (`>= 0`); for a Maxwell branch the mean force of the step
    /// times the viscous rate, `(F_n + F_{n+1})/2 du_v/dt`, plus `damping v_e`. That choice
    /// makes work in = stored + dissipated exact over every step; it equals `F^2/eta >= 0` for
    /// the trapezoidal scheme, but the other schemes can give a slightly negative value over a
    /// step in which the force changes sign (a discretisation effect of order `dt`). An energy
    /// balance integrates it over time.
    pub dissipation: f64,
}

impl ContactForce {
    /// No force: what every law returns out of contact.
    pub const ZERO: Self = Self {
        total: 0.0,
        elastic: 0.0,
        viscous: 0.0,
        damping: 0.0,
        driving: 0.0,
        stiffness: 0.0,
        damping_coefficient: 0.0,
        relaxation_time: f64::INFINITY,
        dissipation: 0.0,
    };
}

/// Bounds every per-contact state satisfies: plain data a downstream code can keep in its own
/// arrays, copy, compare and (with the `serde` feature) checkpoint.
#[cfg(feature = "serde")]
pub trait ContactState:
    Copy
    + Default
    + PartialEq
    + core::fmt::Debug
    + Send
    + Sync
    + serde::Serialize
    + serde::de::DeserializeOwned
    + 'static
{
}
#[cfg(feature = "serde")]
impl<T> ContactState for T where
    T: Copy
        + Default
        + PartialEq
        + core::fmt::Debug
        + Send
        + Sync
        + serde::Serialize
        + serde::de::DeserializeOwned
        + 'static
{
}

/// Bounds every per-contact state satisfies: plain data a downstream code can keep in its own
/// arrays, copy and compare.
#[cfg(not(feature = "serde"))]
pub trait ContactState: Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + 'static {}
#[cfg(not(feature = "serde"))]
impl<T> ContactState for T where T: Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + 'static {}

/// A normal contact law.
///
/// A law is a value holding validated parameters (`Clone`, so a run can keep its own copy to
/// [`prepare`](Self::prepare)). [`evaluate`](Self::evaluate) is the one call
/// per contact per step: it advances the contact's state over the step and returns the force at
/// the end of it. The state lives with the caller (a solver's contact list, a downstream code's
/// own arrays), so one law value serves every contact.
///
/// Contract, checked by the property tests:
/// - out of contact (`u <= 0`) the force is [`ContactForce::ZERO`] and the state is untouched;
/// - the result depends on the pair only through [`Kinematics`], which is symmetric in i and j;
/// - for valid parameters and a valid [`Step`], every returned value is finite.
pub trait ContactModel: Clone + Send + Sync {
    /// Per-contact history; `()` for stateless laws.
    type State: ContactState;

    /// Short name used in error messages ("kelvin-voigt", "sintering", ...).
    fn name(&self) -> &'static str;

    /// Advances `state` over `step` and returns the force at the end of the step.
    fn evaluate(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> ContactForce;

    /// Once per step, before the contacts of that step: lets a law precompute what depends on
    /// the step only (the sintering law's Arrhenius `D_eff(T)`). Optional: `evaluate` gives
    /// the same result without it, only slower. The default does nothing.
    fn prepare(&mut self, step: &Step) {
        let _ = step;
    }

    /// Starts this law on a contact that already carries `force` (N) from another law, so that
    /// a switch to it is continuous. Returns the new state and the force now, without advancing
    /// time. The default (for laws whose force is fixed by the kinematics alone) evaluates from
    /// a fresh state.
    fn activate(&self, kin: &Kinematics, step: &Step, force: f64) -> (Self::State, ContactForce) {
        let _ = force;
        let mut state = Self::State::default();
        let f = self.evaluate(kin, &mut state, step);
        (state, f)
    }

    /// Largest time step in s for which this law's own state update stays stable, given the
    /// force it just returned: `2 tau` for a forward-Euler Maxwell branch, infinity for laws
    /// whose update is unconditionally stable. The particle integrator's own limit is
    /// [`crate::stability`]'s business.
    fn state_step_limit(&self, force: &ContactForce) -> f64 {
        let _ = force;
        f64::INFINITY
    }

    /// Accumulated viscous displacement `u_v` in m of a Maxwell branch, 0 for laws without one.
    /// A diagnostic for observers.
    fn viscous_displacement(&self, state: &Self::State) -> f64 {
        let _ = state;
        0.0
    }

    /// Neck radius in m of a sintering contact, 0 for laws without a neck. A diagnostic for
    /// observers; it does not change the state.
    fn neck_radius(&self, kin: &Kinematics, state: &Self::State) -> f64 {
        let _ = (kin, state);
        0.0
    }
}
