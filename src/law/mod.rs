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
pub use sintering::{Sintering, SinteringPart};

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

/// The normal force of one contact, decomposed, plus what a stability estimate and the energy
/// ledger need.
///
/// All forces in N, compression-positive (`docs/model.md`, *Conventions*): the caller applies
/// `+total n` to
/// particle j and `-total n` to particle i. The parts always add up:
/// `total = elastic + viscous + damping - driving`.
///
/// [`ContactForce::ZERO`] and [`ContactForce::default()`] are the same value, the force out of
/// contact (no Maxwell branch: `relaxation_time` infinite), so a law may write only the fields
/// it has and fill the rest with `..ContactForce::ZERO` or `..Default::default()`. Which
/// fields the solver reads is listed under [`ContactModel`] ("What an implementer must fill
/// in").
///
/// ```
/// use sinterdem::ContactForce;
/// let spring = ContactForce { total: 2.0, elastic: 2.0, stiffness: 1e4, ..Default::default() };
/// assert_eq!(spring.relaxation_time, f64::INFINITY); // not taken for a Maxwell branch
/// assert_eq!(ContactForce::default(), ContactForce::ZERO);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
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
    /// balance integrates it over time (trapezoidal rule).
    pub dissipation: f64,
    /// Energy in J dissipated over the step just taken that is not a rate: plastic work, the
    /// work of a friction slip, anything a law computes as an increment rather than a power.
    /// An energy balance adds it as is, on top of the integral of
    /// [`dissipation`](Self::dissipation). 0 for the laws of this crate.
    pub dissipated_work: f64,
}

impl ContactForce {
    /// No force: what every law returns out of contact. Also [`ContactForce::default()`].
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
        dissipated_work: 0.0,
    };

    /// The energy in J stored in the springs of a linear contact carrying this force:
    /// `(elastic^2 + viscous^2)/(2 stiffness)` (0 without stiffness). Exact for a linear
    /// spring in parallel (`elastic = k u`, energy `k u^2/2`) and a linear Maxwell spring
    /// (`viscous = k u_e`); for a nonlinear spring it is `F^2/(2 dF/du)`, not the integral of
    /// the force (Hertz, `F ~ u^(3/2)`: `F u/3` instead of `2 F u/5`). The default of
    /// [`ContactModel::stored_energy`].
    ///
    /// ```
    /// use sinterdem::ContactForce;
    /// let (k, u) = (1e4, 1e-5);
    /// let f = ContactForce { total: k * u, elastic: k * u, stiffness: k, ..ContactForce::ZERO };
    /// assert!((f.linear_spring_energy() - 0.5 * k * u * u).abs() < 1e-20);
    /// ```
    #[must_use]
    #[inline]
    pub fn linear_spring_energy(&self) -> f64 {
        if self.stiffness > 0.0 {
            0.5 * (self.elastic * self.elastic + self.viscous * self.viscous) / self.stiffness
        } else {
            0.0
        }
    }
}

impl Default for ContactForce {
    /// [`ContactForce::ZERO`].
    fn default() -> Self {
        Self::ZERO
    }
}

/// Bounds every per-contact state satisfies: plain data a downstream code can keep in its own
/// arrays, copy, compare and (with the `serde` feature) checkpoint.
pub trait ContactState:
    Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + MaybeSerde + 'static
{
}
impl<T> ContactState for T where
    T: Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + MaybeSerde + 'static
{
}

/// What a [`ContactState`] needs for a checkpoint: `serde::Serialize + DeserializeOwned` with
/// the `serde` feature, nothing without it. Implemented for every type that qualifies.
#[cfg(feature = "serde")]
pub trait MaybeSerde: serde::Serialize + serde::de::DeserializeOwned {}
#[cfg(feature = "serde")]
impl<T: serde::Serialize + serde::de::DeserializeOwned> MaybeSerde for T {}
/// What a [`ContactState`] needs for a checkpoint: `serde::Serialize + DeserializeOwned` with
/// the `serde` feature, nothing without it. Implemented for every type.
#[cfg(not(feature = "serde"))]
pub trait MaybeSerde {}
#[cfg(not(feature = "serde"))]
impl<T> MaybeSerde for T {}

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
///
/// # What an implementer must fill in
///
/// [`name`](Self::name) and [`evaluate`](Self::evaluate) are required; every other method has
/// a default that is right for a stateless, rate-independent spring. Of the [`ContactForce`]
/// that `evaluate` returns, the bundled [`Solver`](crate::solver::Solver) and
/// [`pair::dynamic`](crate::pair::dynamic) read:
///
/// | field | read by | what it must hold |
/// |---|---|---|
/// | `total` | the force loop | the normal force, N, compression-positive |
/// | `stiffness` | the step control ([`crate::stability`]), the default [`stored_energy`](Self::stored_energy) | tangent `dF/du`, N/m (0 if none) |
/// | `damping_coefficient` | the step control | `dF/dv`, N s/m (0 if none) |
/// | `relaxation_time` | the step control, [`state_step_limit`](Self::state_step_limit) | `tau` of a Maxwell branch, s; **`f64::INFINITY` without one** (a finite value adds the rate-spring limit) |
/// | `dissipation` | the energy ledger | dissipated power, W, integrated trapezoidally |
/// | `dissipated_work` | the energy ledger | dissipated energy of this step, J, added as is |
/// | `elastic`, `viscous` | the default [`stored_energy`](Self::stored_energy) | spring forces, N |
/// | `driving` | the blow-up monitor of `pair::dynamic` (scale of the force) | attractive force, N |
///
/// `damping` is for observers only. Start from [`ContactForce::ZERO`] (or `Default`) and set
/// the fields your law has: the rest then say "no such part". A nonlinear spring must
/// override [`stored_energy`](Self::stored_energy) (the default assumes linear springs), and
/// a law with a state must override [`activate`](Self::activate) if its force can carry a
/// given value (a blend switches to it that way).
///
/// ```
/// use sinterdem::{ContactForce, ContactModel, Kinematics, Step};
///
/// /// A Hertz-like spring `F = k u^(3/2)`.
/// #[derive(Clone)]
/// struct Hertz { k: f64 }
///
/// impl ContactModel for Hertz {
///     type State = ();
///     fn name(&self) -> &'static str { "hertz" }
///     fn evaluate(&self, kin: &Kinematics, _: &mut (), _: &Step) -> ContactForce {
///         if !kin.in_contact() {
///             return ContactForce::ZERO;
///         }
///         let f = self.k * kin.overlap.powf(1.5);
///         let stiffness = 1.5 * self.k * kin.overlap.sqrt();
///         ContactForce { total: f, elastic: f, stiffness, ..ContactForce::ZERO }
///     }
///     /// `int F du = 2 F u/5`, not the linear `F^2/(2 dF/du) = F u/3`.
///     fn stored_energy(&self, kin: &Kinematics, _: &(), force: &ContactForce) -> f64 {
///         0.4 * force.total * kin.overlap.max(0.0)
///     }
/// }
///
/// let law = Hertz { k: 1e9 };
/// let kin = Kinematics::new(1e-6, 0.0, 1e-3, 1e-3, 1e-5, 1e-5);
/// let f = law.evaluate(&kin, &mut (), &Step::new(1e-7, 0.0, 293.0)?);
/// assert!((law.stored_energy(&kin, &(), &f) / (1.2 * f.linear_spring_energy()) - 1.0).abs() < 1e-12);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
pub trait ContactModel: Clone + Send + Sync {
    /// Per-contact history; `()` for stateless laws.
    type State: ContactState;

    /// Short name used in error messages ("kelvin-voigt", "sintering", ...).
    fn name(&self) -> &'static str;

    /// Advances `state` over `step` and returns the force at the end of the step.
    fn evaluate(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> ContactForce;

    /// [`evaluate`](Self::evaluate) for a caller that applies the force and reads nothing
    /// else: advances `state` the same way and returns the same `total` (N), bit for bit. The
    /// bundled [`Solver`](crate::solver::Solver) calls it when it keeps no energy books and
    /// has no automatic step ([`crate::solver::SolverParams::energy_books`]). The default
    /// takes `total` of [`evaluate`](Self::evaluate); a law whose evaluation is too large to
    /// be inlined into a pair loop overrides it with its own evaluation inlined there (the
    /// sintering law and the blend do), so that the parts not read are not computed.
    ///
    /// ```
    /// use sinterdem::{ContactModel, Kinematics, MaxwellState, Sintering, SinteringParams, Step};
    /// let law = Sintering::new(SinteringParams::default())?;
    /// let kin = Kinematics::new(1e-8, 1e-4, 10e-6, 10e-6, 1e-11, 1e-11);
    /// let step = Step::new(1e-3, 0.0, 1673.0)?;
    /// let (mut a, mut b) = (MaxwellState::default(), MaxwellState::default());
    /// assert_eq!(law.evaluate_total(&kin, &mut a, &step), law.evaluate(&kin, &mut b, &step).total);
    /// assert_eq!(a, b);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[inline]
    fn evaluate_total(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> f64 {
        self.evaluate(kin, state, step).total
    }

    /// Once per step, before the contacts of that step: lets a law precompute what depends on
    /// the step only (the sintering law's Arrhenius `D_eff(T)` and its viscosity's constants).
    /// Optional: `evaluate` gives the same result without it, only slower. The default does
    /// nothing.
    fn prepare(&mut self, step: &Step) {
        let _ = step;
    }

    /// The law as a quasi-static solver ([`crate::network`]) runs it: without what only
    /// stabilises inertia. A law with an elastic-rate dashpot (`c_e (v - v_v)` of a Maxwell
    /// branch, [`crate::material::MaxwellParams::elastic_damping`]) returns itself without it:
    /// that dashpot damps the elastic oscillations of a dynamic run, is set by the (scaled)
    /// mass `m*` (`c_e = 2 zeta sqrt(k_n m*)`), and in a run without inertia it only turns the
    /// relaxation of every fresh neck (`eta/k_n ~ 1e-13` s) into an impulse
    /// `c_e dF/(k_n dt)` (`docs/network.md`, *The laws it runs*). The default returns the law
    /// unchanged; [`crate::KelvinVoigt`] (its mass-set dashpot), [`crate::Maxwell`],
    /// [`crate::Sintering`] and [`crate::law::Blend`] (both its laws) override it, and [`crate::law::Law::quasi_static`] dispatches.
    ///
    /// ```
    /// use sinterdem::material::Damping;
    /// use sinterdem::{ContactModel, Sintering, SinteringParams};
    /// let law = Sintering::new(SinteringParams {
    ///     elastic_damping: Damping::Ratio(0.7),
    ///     ..SinteringParams::default()
    /// })?;
    /// assert_eq!(law.quasi_static().params().elastic_damping, Damping::None);
    /// assert_eq!(law.params().elastic_damping, Damping::Ratio(0.7)); // unchanged
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[must_use]
    fn quasi_static(&self) -> Self {
        self.clone()
    }

    /// Whether [`evaluate`](Self::evaluate) can return a nonzero
    /// [`ContactForce::driving`]. A law that returns `false` must always return a zero driving
    /// part: a solver then keeps no per-particle driving forces for its energy books. The
    /// default, `true`, is always correct.
    fn has_driving(&self) -> bool {
        true
    }

    /// Whether [`evaluate`](Self::evaluate) (and [`stored_energy`](Self::stored_energy),
    /// [`neck_radius`](Self::neck_radius), [`state_step_limit`](Self::state_step_limit))
    /// read [`Kinematics::effective_radius`]. A law that returns `false` must give the same
    /// result whatever that field holds: a solver may then skip computing it (three divisions
    /// per contact) and pass NaN instead. The default, `true`, is always correct.
    fn reads_effective_radius(&self) -> bool {
        true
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

    /// The consistent tangent of the update: `dF_total/du` (N/m) at the end of a step, for a
    /// contact advanced from `state` (its state at the start of the step) to the kinematics
    /// `kin`, where the rate is the step mean `v = (u - u_0)/dt`. A change `du` of the
    /// end-of-step overlap changes the rate by `du/dt` too, so the tangent includes the rate
    /// term: for a Kelvin-Voigt contact it is `k_n + c_n/dt`, for a Maxwell branch
    /// `phi(r) (k_n + c_e/dt)` with `phi` the scheme's load factor. What an implicit
    /// (quasi-static) solver's Newton iteration needs ([`crate::network`]).
    ///
    /// The default works for any law: a central finite difference of
    /// [`evaluate`](Self::evaluate), each side from its own copy of `state`, with the overlap
    /// and the rate moved together (a one-sided difference within `h` of `u = 0`, where the
    /// force jumps). Its relative error is of order `1e-8` on smooth laws; the laws of this
    /// crate override it analytically (property tests compare the two).
    ///
    /// ```
    /// use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Step};
    /// use sinterdem::material::{Damping, Stiffness};
    /// let law = KelvinVoigt::new(KelvinVoigtParams {
    ///     stiffness: Stiffness::Constant(1e4),
    ///     damping: Damping::Coefficient(2.0),
    ///     ..KelvinVoigtParams::default()
    /// })?;
    /// let step = Step::new(1e-3, 1e-3, 293.0)?;
    /// let kin = Kinematics::new(1e-6, 1e-4, 1e-3, 1e-3, 1e-6, 1e-6);
    /// // k_n + c_n/dt
    /// assert!((law.tangent(&kin, &(), &step) - (1e4 + 2.0 / 1e-3)).abs() < 1e-9);
    /// assert!((law.finite_difference_tangent(&kin, &(), &step) / 12e3 - 1.0).abs() < 1e-6);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    fn tangent(&self, kin: &Kinematics, state: &Self::State, step: &Step) -> f64 {
        self.finite_difference_tangent(kin, state, step)
    }

    /// The finite-difference tangent that is the default of [`tangent`](Self::tangent), kept
    /// callable so that an analytic override can be checked against it.
    fn finite_difference_tangent(&self, kin: &Kinematics, state: &Self::State, step: &Step) -> f64 {
        let dt = step.dt();
        let u = kin.overlap;
        let h = (1e-6 * u.abs())
            .max(1e-12 * kin.min_radius)
            .max(f64::MIN_POSITIVE);
        let at = |du: f64| {
            let mut s = *state;
            let k = Kinematics {
                overlap: u + du,
                normal_velocity: kin.normal_velocity + du / dt,
                ..*kin
            };
            self.evaluate(&k, &mut s, step).total
        };
        if u - h > 0.0 {
            (at(h) - at(-h)) / (2.0 * h)
        } else {
            (at(h) - at(0.0)) / h
        }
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

    /// The energy in J stored (recoverable) in the contact `kin` with `state`, which just
    /// returned `force`: what the energy ledger books as elastic energy. The default,
    /// [`ContactForce::linear_spring_energy`], `(elastic^2 + viscous^2)/(2 stiffness)`, is
    /// exact for linear springs (every law of this crate); a nonlinear spring overrides it
    /// with the integral of its force (Hertz: `2 F u/5`). Energy that leaves the contact for
    /// good goes into [`ContactForce::dissipation`] (a power) or
    /// [`ContactForce::dissipated_work`] (an increment).
    fn stored_energy(&self, kin: &Kinematics, state: &Self::State, force: &ContactForce) -> f64 {
        let _ = (kin, state);
        force.linear_spring_energy()
    }
}
