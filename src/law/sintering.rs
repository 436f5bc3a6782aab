//! Sintering: a Maxwell element in parallel with the sintering driving force (`docs/model.md`,
//! *The sintering law*).
//!
//! The equations of the two-particle sintering models live here and nowhere else: the driving
//! force `F_s(a)`, the grain-boundary viscosity `eta(a, T)`, the Arrhenius `D_eff(T)`, the neck
//! law `a(u)` and the equilibrium neck `a_eq`.

use super::maxwell::MaxwellScheme;
use super::maxwell::{MaxwellState, advance_to, branch_force, exponential_factors, state_carrying};
use super::{ContactForce, ContactModel, Step};
use crate::error::ParameterError;
use crate::geometry::Kinematics;
use crate::material::{Damping, SinteringParams, SinteringRadius, Stiffness};
use core::f64::consts::PI;

/// Boltzmann constant `k_B` in J/K.
pub const BOLTZMANN: f64 = 1.380649e-23;
/// Molar gas constant `R_g` in J/(mol K).
pub const GAS_CONSTANT: f64 = 8.314462618;

/// The sintering contact law.
///
/// ```text
/// F      = F_M - F_s                                  (N, compression-positive)
/// dF_M/dt = k_n (v - F_M/eta)                          Maxwell branch, state F_M and u_v
/// F_s    = pi gamma_s [4 R_s (1 - cos(psi/2)) + a sin(psi/2)]     driving force, >= 0
/// eta    = pi a^4 / (8 D_eff)                          N s/m
/// D_eff  = s_t delta_b D_0b Omega exp(-Q/(R_g T)) / (k_B T)      m^5/(N s), s_t the time scale
/// a^2    = kappa u                                     kappa = 4 R* (Coble) or 2 R* (geometric)
/// ```
///
/// Once the neck reaches `a_eq = R_s sin(psi/2)` the driving force is off and the dashpot is
/// frozen (`eta = infinity`): the contact holds its viscous displacement elastically.
///
/// ```
/// use sinterdem::{ContactModel, Kinematics, MaxwellState, Sintering, SinteringParams, Step};
/// let law = Sintering::new(SinteringParams::default())?; // the illustrative parameter set
/// let r = 10e-6;
/// let u = 1e-8;
/// let kin = Kinematics::new(u, 0.0, r, r, 1e-11, 1e-11);
/// let step = Step::new(1e-3, 0.0, 1673.0)?;
/// let a = law.neck_radius(&kin);
/// assert!((a * a - 2.0 * r * u).abs() < 1e-24); // Coble, equal spheres: a^2 = 2 R u
/// let mut state = MaxwellState::default();
/// let f = law.evaluate(&kin, &mut state, &step);
/// assert_eq!(f.driving, law.driving_force(a, r));
/// assert!(f.total < 0.0); // the driving force pulls the particles together
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "SinteringParams", into = "SinteringParams")
)]
pub struct Sintering {
    params: SinteringParams,
    /// `sin(psi/2)`.
    sin_half: f64,
    /// `4 (1 - cos(psi/2))`, so that `A = 4 R_s (1 - cos(psi/2))` is one product (the factor 4
    /// is exact, so the product is the same number).
    four_one_minus_cos_half: f64,
    /// `pi gamma_s` in J/m^2, the factor of the driving force.
    pi_gamma: f64,
    /// `kappa/R*` of the neck law, resolved once: `kappa = kappa_per_radius R*`.
    kappa_per_radius: f64,
    /// `s_t delta_b D_0b Omega / k_B`, so that `D_eff = prefactor exp(-Q/(R_g T))/T`.
    prefactor: f64,
    /// `Q/R_g` in K.
    activation_temperature: f64,
    /// What the last [`ContactModel::prepare`] computed from its step; NaN before the first.
    prepared: Prepared,
    /// The parameters' form, matched once per contact instead of the stiffness, the dashpot,
    /// the sintering radius and the scheme in turn.
    form: Form,
}

/// The parameters of [`Sintering`] as they fix its evaluation: the illustrative set's choices
/// (a constant stiffness, no elastic-rate dashpot, `R_s = 2 R*`, the exponential scheme)
/// resolved at construction, anything else read from the parameters per contact (the same
/// expressions, so both give the same bits).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    /// `k_n` constant, `c_e = 0`, `R_s = 2 R*`, [`MaxwellScheme::Exponential`].
    Plain {
        /// `k_n` in N/m.
        k: f64,
    },
    /// Any other combination.
    General,
}

impl Form {
    fn of(params: &SinteringParams) -> Self {
        match params {
            SinteringParams {
                stiffness: Stiffness::Constant(k),
                elastic_damping: Damping::None,
                sintering_radius: SinteringRadius::TwiceEffective,
                scheme: MaxwellScheme::Exponential,
                ..
            } => Self::Plain { k: *k },
            _ => Self::General,
        }
    }
}

/// The step's constants of the sintering law, computed once per step by
/// [`ContactModel::prepare`] so that a contact's evaluation has one division (`r = dt/tau`)
/// and one `sqrt` (the neck radius) besides the `exp` of its Maxwell update.
#[derive(Debug, Clone, Copy)]
struct Prepared {
    /// Temperature `T` in K the constants are for.
    temperature: f64,
    /// `D_eff(T)` in m^5/(N s).
    diffusivity: f64,
    /// Step `dt` in s the constants below are for; NaN when the stiffness is not constant
    /// (they then depend on the contact).
    dt: f64,
    /// `pi/(8 D_eff k_n)` in s/m^4, so that `tau = eta/k_n = a^4 pi/(8 D_eff k_n)` is one
    /// product.
    tau_per_a4: f64,
    /// `1/dt` in 1/s.
    inv_dt: f64,
    /// `1/(k_n dt)` in 1/N.
    inv_k_dt: f64,
}

impl Prepared {
    /// Nothing prepared yet.
    const NONE: Self = Self {
        temperature: f64::NAN,
        diffusivity: f64::NAN,
        dt: f64::NAN,
        tau_per_a4: f64::NAN,
        inv_dt: f64::NAN,
        inv_k_dt: f64::NAN,
    };

    /// The constants of step `dt` at diffusivity `d_eff` for stiffness `k`.
    #[inline]
    fn new(temperature: f64, d_eff: f64, dt: f64, k: f64) -> Self {
        Self {
            temperature,
            diffusivity: d_eff,
            dt,
            tau_per_a4: PI / (8.0 * d_eff * k),
            inv_dt: dt.recip(),
            inv_k_dt: (k * dt).recip(),
        }
    }
}

/// Two laws are equal when their parameters are: the prepared `D_eff` is a cache.
impl PartialEq for Sintering {
    fn eq(&self, other: &Self) -> bool {
        self.params == other.params
    }
}

impl Sintering {
    /// Validates `params` into the law.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first parameter out of range.
    pub fn new(params: SinteringParams) -> Result<Self, ParameterError> {
        params.validate()?;
        let half = 0.5 * params.dihedral_angle.to_radians();
        Ok(Self {
            params,
            sin_half: half.sin(),
            four_one_minus_cos_half: 4.0 * (1.0 - half.cos()),
            pi_gamma: PI * params.surface_energy,
            kappa_per_radius: params.neck_law.kappa(1.0),
            prefactor: params.time_scale * params.boundary_diffusion * params.atomic_volume / BOLTZMANN,
            activation_temperature: params.activation_energy / GAS_CONSTANT,
            prepared: Prepared::NONE,
            form: Form::of(&params),
        })
    }

    /// The validated parameters.
    #[must_use]
    pub fn params(&self) -> &SinteringParams {
        &self.params
    }

    /// `(A, B)` with `F_s = pi gamma_s (A + B a)`: `A = 4 R_s (1 - cos(psi/2))` in m,
    /// `B = sin(psi/2)`, for the sintering radius `r_s` in m.
    #[must_use]
    #[inline]
    pub fn driving_coefficients(&self, r_s: f64) -> (f64, f64) {
        (r_s * self.four_one_minus_cos_half, self.sin_half)
    }

    /// Driving force `F_s` in N at neck radius `a` (m) and sintering radius `r_s` (m), before
    /// the equilibrium cut-off.
    #[must_use]
    #[inline]
    pub fn driving_force(&self, a: f64, r_s: f64) -> f64 {
        let (a0, b) = self.driving_coefficients(r_s);
        self.pi_gamma * (a0 + b * a)
    }

    /// Effective grain-boundary diffusivity `D_eff` in m^5/(N s) at temperature `t` (K),
    /// including the time-scaling factor.
    #[must_use]
    #[inline]
    pub fn diffusivity(&self, t: f64) -> f64 {
        self.prefactor * (-self.activation_temperature / t).exp() / t
    }

    /// Normal viscosity `eta = pi a^4/(8 D_eff)` in N s/m at neck radius `a` (m) and
    /// temperature `t` (K).
    #[must_use]
    #[inline]
    pub fn viscosity(&self, a: f64, t: f64) -> f64 {
        let a2 = a * a;
        PI * a2 * a2 / (8.0 * self.prepared_diffusivity(t))
    }

    /// `dt/tau = dt k_n/eta = dt k_n 8 D_eff/(pi a^4)` from `a^2` (m^2), the temperature `t` (K)
    /// and `dt k_n` (m): the viscosity of [`Sintering::viscosity`] substituted into the Maxwell
    /// `r`, so that one division gives it (not one for `eta` and one for `r`, in series).
    #[inline]
    fn step_over_tau(&self, a2: f64, t: f64, dt_k: f64) -> f64 {
        dt_k * (8.0 * self.prepared_diffusivity(t)) / (PI * a2 * a2)
    }

    /// `D_eff(t)`, from the cache of [`ContactModel::prepare`] when `t` is its temperature: the
    /// same number [`Sintering::diffusivity`] computes.
    #[inline]
    fn prepared_diffusivity(&self, t: f64) -> f64 {
        if t == self.prepared.temperature {
            self.prepared.diffusivity
        } else {
            self.diffusivity(t)
        }
    }

    /// Sintering radius `R_s` in m of the contact.
    #[must_use]
    #[inline]
    pub fn sintering_radius(&self, kin: &Kinematics) -> f64 {
        self.params.sintering_radius.at(kin)
    }

    /// `kappa` in m of the neck law `a^2 = kappa u` for the contact.
    #[must_use]
    #[inline]
    pub fn neck_kappa(&self, kin: &Kinematics) -> f64 {
        self.kappa_per_radius * kin.effective_radius
    }

    /// Neck radius `a = sqrt(kappa u)` in m (0 out of contact).
    #[must_use]
    #[inline]
    pub fn neck_radius(&self, kin: &Kinematics) -> f64 {
        self.neck_radius_squared(kin).sqrt()
    }

    /// `a^2 = kappa u` in m^2 (0 out of contact): the neck law.
    #[inline]
    fn neck_radius_squared(&self, kin: &Kinematics) -> f64 {
        self.neck_kappa(kin) * kin.overlap.max(0.0)
    }

    /// Equilibrium neck radius `a_eq = R_s sin(psi/2)` in m, where sintering ends.
    #[must_use]
    #[inline]
    pub fn equilibrium_neck(&self, kin: &Kinematics) -> f64 {
        self.sintering_radius(kin) * self.sin_half
    }

    /// `(F_s, a^2)` of the contact, `None` past the equilibrium neck (no driving force,
    /// `eta = infinity`), with `R_s` of kind `radius` (the law's
    /// [`SinteringParams::sintering_radius`], or the value its form resolved).
    #[inline(always)]
    fn driving_and_neck_squared(&self, kin: &Kinematics, radius: SinteringRadius) -> Option<(f64, f64)> {
        let a2 = self.neck_radius_squared(kin);
        self.driving_given_neck_squared(kin, a2, radius)
            .map(|f_s| (f_s, a2))
    }

    /// `F_s` of the contact at `a^2 = a2` (m^2), `None` past the equilibrium neck, with `R_s`
    /// of kind `radius`.
    #[inline(always)]
    fn driving_given_neck_squared(&self, kin: &Kinematics, a2: f64, radius: SinteringRadius) -> Option<f64> {
        // `eta` takes `a^2` straight from the neck law, so the sqrt is off its path.
        let a = a2.sqrt();
        let r_s = radius.at(kin);
        (a < r_s * self.sin_half).then(|| self.driving_force(a, r_s))
    }

    /// `(F_s, r = dt k_n/eta)` of the contact at temperature `t` for `dt k_n` (m): `(0, 0)`
    /// (`eta = infinity`) past the equilibrium neck.
    #[inline]
    fn driving_and_step_over_tau(&self, kin: &Kinematics, t: f64, dt_k: f64) -> (f64, f64) {
        self.driving_and_neck_squared(kin, self.params.sintering_radius)
            .map_or((0.0, 0.0), |(f_s, a2)| (f_s, self.step_over_tau(a2, t, dt_k)))
    }

    /// The step's constants: those of the last [`ContactModel::prepare`] when it was for this
    /// step and the stiffness is constant, else computed here for the contact's `k`.
    #[inline]
    fn step_constants(&self, t: f64, dt: f64, k: f64) -> Prepared {
        // `dt == prepared.dt && t == prepared.temperature` in one test: for a step's `dt` and
        // `t` (finite, > 0, so no signed zero or NaN) against a finite value or NaN, `==` is
        // equality of the bits.
        let key = |x: f64, y: f64| x.to_bits() ^ y.to_bits();
        if key(dt, self.prepared.dt) | key(t, self.prepared.temperature) == 0 {
            self.prepared
        } else {
            Prepared::new(t, self.prepared_diffusivity(t), dt, k)
        }
    }
}

impl Sintering {
    /// The evaluation, [`ContactModel::evaluate`] and [`ContactModel::evaluate_total`], always
    /// inlined into their callers.
    ///
    /// Inline is only the path of the illustrative set's form on a prepared step
    /// ([`Sintering::evaluate_plain`]); any other form, an unprepared step and an exponential
    /// update with `r >= 700` go to [`Sintering::evaluate_other`], out of line, so that the
    /// inlined path holds no call (no registers saved around one) and, as `evaluate`, is small
    /// enough for a caller to inline. Both compute the same expressions, so the same bits (the
    /// unit test). `keep` takes what the caller returns of the inlined path's force (for
    /// [`ContactModel::evaluate_total`] the total alone), `slow` is the call out of line
    /// ([`Sintering::evaluate_other`], [`Sintering::evaluate_other_total`]) and `keep_slow`
    /// takes the same of what it returns in memory. So the two paths join on values (the
    /// force's parts in registers), not on the memory of the call's result, which the inlined
    /// path would otherwise store all its parts to (measured: 117.9 instructions per
    /// `evaluate` against 108.9).
    #[inline(always)]
    fn evaluate_inline<S, T>(
        &self,
        kin: &Kinematics,
        state: &mut MaxwellState,
        step: &Step,
        keep: impl Fn(&ContactForce) -> T,
        slow: impl FnOnce(&Self, &Kinematics, &mut MaxwellState, &Step) -> S,
        keep_slow: impl FnOnce(&S) -> T,
    ) -> T {
        if !kin.in_contact() {
            return keep(&ContactForce::ZERO);
        }
        if let Form::Plain { k } = self.form
            && self.prepared_for(step)
            && let Some(f) = self.evaluate_plain(kin, state, step, k)
        {
            return keep(&f);
        }
        keep_slow(&slow(self, kin, state, step))
    }

    /// True when the last [`ContactModel::prepare`] was for the `dt` and the temperature of
    /// `step`, so that its constants hold.
    #[inline(always)]
    fn prepared_for(&self, step: &Step) -> bool {
        // `dt == prepared.dt && t == prepared.temperature` in one test: for a step's `dt` and
        // `t` (finite, > 0, so no signed zero or NaN) against a finite value or NaN, `==` is
        // equality of the bits.
        let key = |x: f64, y: f64| x.to_bits() ^ y.to_bits();
        key(step.dt(), self.prepared.dt) | key(step.temperature(), self.prepared.temperature) == 0
    }

    /// The evaluation of a contact in contact in the plain form, `k_n = k` (N/m), on the step
    /// [`ContactModel::prepare`] was for; `None` (the state untouched) for an exponential
    /// update with `r >= 700` or a NaN `r`, which [`Sintering::evaluate_other`] takes.
    #[inline(always)]
    fn evaluate_plain(
        &self,
        kin: &Kinematics,
        state: &mut MaxwellState,
        step: &Step,
        k: f64,
    ) -> Option<ContactForce> {
        let c = &self.prepared;
        let terms = self.contact_terms(kin, step, k, SinteringRadius::TwiceEffective, c);
        let (decay, minus_phi) = exponential_factors(terms.r, terms.inv_r)?;
        // `F e^{-r} + L phi` of `MaxwellScheme::relax_with_inverse`, bit for bit.
        let f_new = state.force * decay - terms.load * minus_phi;
        Some(self.finish(kin, state, step, k, 0.0, c, &terms, f_new))
    }

    /// Any other evaluation of a contact in contact: a form other than the plain one, a step
    /// other than the prepared one (its constants computed here), an exponential update with
    /// `r >= 700`. Out of line: see [`Sintering::evaluate_inline`].
    #[inline(never)]
    fn evaluate_other(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> ContactForce {
        self.evaluate_general(kin, state, step)
    }

    /// The total of [`Sintering::evaluate_other`], out of line too, computing no other part.
    #[inline(never)]
    fn evaluate_other_total(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> f64 {
        self.evaluate_general(kin, state, step).total
    }

    /// The body of [`Sintering::evaluate_other`]: the form matched, the step's constants
    /// those of [`ContactModel::prepare`] or computed.
    #[inline(always)]
    fn evaluate_general(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> ContactForce {
        match self.form {
            Form::Plain { k } => self.evaluate_with(
                kin,
                state,
                step,
                k,
                0.0,
                SinteringRadius::TwiceEffective,
                MaxwellScheme::Exponential,
            ),
            Form::General => {
                let k = self.params.stiffness.at(kin);
                let c_e = self.params.elastic_damping.coefficient(k, kin.effective_mass);
                self.evaluate_with(
                    kin,
                    state,
                    step,
                    k,
                    c_e,
                    self.params.sintering_radius,
                    self.params.scheme,
                )
            }
        }
    }

    /// The evaluation of a contact in contact, given its stiffness `k` (N/m), elastic-rate
    /// dashpot `c_e` (N s/m), the sintering radius's kind and the scheme: inlined into each arm
    /// of [`Sintering::evaluate_general`]'s match on the form, so that a resolved form's
    /// constants fold into it.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn evaluate_with(
        &self,
        kin: &Kinematics,
        state: &mut MaxwellState,
        step: &Step,
        k: f64,
        c_e: f64,
        sintering_radius: SinteringRadius,
        scheme: MaxwellScheme,
    ) -> ContactForce {
        let c = self.step_constants(step.temperature(), step.dt(), k);
        let terms = self.contact_terms(kin, step, k, sintering_radius, &c);
        let f_new = scheme.relax_with_inverse(state.force, terms.load, terms.r, terms.inv_r);
        self.finish(kin, state, step, k, c_e, &c, &terms, f_new)
    }

    /// What a contact in contact brings to its Maxwell update, with the step's constants `c`
    /// for stiffness `k` (N/m): `F_s`, `tau = eta/k_n = pi a^4/(8 D_eff k_n)`, `r = dt/tau`
    /// (the one division of the contact), `1/r = tau/dt` and the load `k_n v dt`.
    #[inline(always)]
    fn contact_terms(
        &self,
        kin: &Kinematics,
        step: &Step,
        k: f64,
        sintering_radius: SinteringRadius,
        c: &Prepared,
    ) -> ContactTerms {
        let dt = step.dt();
        // In contact `u > 0`, so the neck law's `max(u, 0)` is `u`.
        let a2 = self.neck_kappa(kin) * kin.overlap;
        let (f_s, tau, r, inv_r) = match self.driving_given_neck_squared(kin, a2, sintering_radius) {
            Some(f_s) => {
                let tau = a2 * a2 * c.tau_per_a4;
                (f_s, tau, dt / tau, tau * c.inv_dt)
            }
            None => (0.0, f64::INFINITY, 0.0, f64::INFINITY),
        };
        ContactTerms {
            driving: f_s,
            tau,
            r,
            inv_r,
            load: k * kin.normal_velocity * dt,
        }
    }

    /// The Maxwell branch moved to `f_new` (N) and the contact's decomposed force, for
    /// stiffness `k` (N/m), elastic-rate dashpot `c_e` (N s/m), the step's constants `c` and
    /// the contact's `terms`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn finish(
        &self,
        kin: &Kinematics,
        state: &mut MaxwellState,
        step: &Step,
        k: f64,
        c_e: f64,
        c: &Prepared,
        terms: &ContactTerms,
        f_new: f64,
    ) -> ContactForce {
        let parts = advance_to(state, f_new, kin.normal_velocity, c_e, step.dt(), c.inv_k_dt);
        branch_force(state, parts, terms.driving, k, c_e, terms.tau)
    }
}

/// What [`Sintering::contact_terms`] computes for a contact's Maxwell update.
#[derive(Debug, Clone, Copy)]
struct ContactTerms {
    /// `F_s` in N (0 past the equilibrium neck).
    driving: f64,
    /// `tau = eta/k_n` in s (infinity past the equilibrium neck).
    tau: f64,
    /// `r = dt/tau`.
    r: f64,
    /// `1/r = tau/dt`.
    inv_r: f64,
    /// `k_n v dt` in N.
    load: f64,
}

/// A law with a [`Sintering`] part: the sintering law itself, or a [`Blend`](super::Blend)
/// that hands over to one. Lets the references built from the sintering law
/// ([`ExactNeck`](crate::pair::exact::ExactNeck)) take the law a run uses as it is.
///
/// ```
/// use sinterdem::law::SinteringPart;
/// use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Ramp, Sintering, SinteringParams};
/// let sintering = Sintering::new(SinteringParams::default())?;
/// let ramp = Ramp::Time { start: 1.0, duration: 0.5 };
/// let blend = Blend::new(KelvinVoigt::new(KelvinVoigtParams::default())?, sintering, ramp)?;
/// assert_eq!(blend.sintering(), &sintering);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
pub trait SinteringPart {
    /// The sintering law.
    fn sintering(&self) -> &Sintering;
}

impl SinteringPart for Sintering {
    fn sintering(&self) -> &Sintering {
        self
    }
}

impl ContactModel for Sintering {
    type State = MaxwellState;

    fn name(&self) -> &'static str {
        "sintering"
    }

    /// Without the elastic-rate dashpot (`elastic_damping = None`): see
    /// [`ContactModel::quasi_static`].
    fn quasi_static(&self) -> Self {
        let params = SinteringParams {
            elastic_damping: Damping::None,
            ..self.params
        };
        Self {
            params,
            form: Form::of(&params),
            ..*self
        }
    }

    /// Always inlined: the inlined part is the plain form's prepared path (about 80
    /// instructions); any other form, an unprepared step and `r >= 700` are a call out of line.
    #[inline(always)]
    fn evaluate(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> ContactForce {
        self.evaluate_inline(kin, state, step, |f| *f, Self::evaluate_other, |f| *f)
    }

    /// [`Sintering`]'s evaluation inlined into the caller, which then computes the total and
    /// the state only.
    #[inline(always)]
    fn evaluate_total(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> f64 {
        self.evaluate_inline(kin, state, step, |f| f.total, Self::evaluate_other_total, |t| *t)
    }

    /// The Maxwell branch starts carrying `force + F_s`, so the total equals `force`.
    fn activate(&self, kin: &Kinematics, step: &Step, force: f64) -> (MaxwellState, ContactForce) {
        let k = self.params.stiffness.at(kin);
        let c_e = self.params.elastic_damping.coefficient(k, kin.effective_mass);
        let dt = step.dt();
        let (f_s, r) = self.driving_and_step_over_tau(kin, step.temperature(), dt * k);
        let state = state_carrying(force + f_s, kin.overlap, k);
        (state, branch_force(&state, (0.0, 0.0), f_s, k, c_e, dt / r))
    }

    /// `(1 + c_e/(k_n dt)) (phi k_n + (dF_M/dr) (dr/du)) - dF_s/du`: the Maxwell load factor,
    /// the viscosity's `r ~ u^-2` through the neck law, and the driving force's `B dF_s/da`.
    fn tangent(&self, kin: &Kinematics, state: &MaxwellState, step: &Step) -> f64 {
        if !kin.in_contact() {
            return 0.0;
        }
        let k = self.params.stiffness.at(kin);
        let c_e = self.params.elastic_damping.coefficient(k, kin.effective_mass);
        let dt = step.dt();
        let (_, r) = self.driving_and_step_over_tau(kin, step.temperature(), dt * k);
        let load = k * kin.normal_velocity * dt;
        let (d_load, d_r) = self.params.scheme.relax_derivatives(state.force, load, r);
        let rate = 1.0 + c_e / (k * dt);
        if r == 0.0 {
            // Past the equilibrium neck: no driving force, frozen dashpot.
            return rate * d_load * k;
        }
        let u = kin.overlap;
        let a = self.neck_radius(kin);
        let d_driving = self.pi_gamma * self.sin_half * self.neck_kappa(kin) / (2.0 * a);
        rate * (d_load * k - d_r * 2.0 * r / u) - d_driving
    }

    /// Computes `D_eff(T)` and, for a constant stiffness, `pi/(8 D_eff k_n)`, `1/dt` and
    /// `1/(k_n dt)` of the step.
    fn prepare(&mut self, step: &Step) {
        let (t, dt) = (step.temperature(), step.dt());
        let d_eff = self.prepared_diffusivity(t);
        self.prepared = match self.params.stiffness {
            Stiffness::Constant(k) => Prepared::new(t, d_eff, dt, k),
            Stiffness::Hertz { .. } => Prepared {
                temperature: t,
                diffusivity: d_eff,
                ..Prepared::NONE
            },
        };
    }

    fn state_step_limit(&self, force: &ContactForce) -> f64 {
        self.params.scheme.step_limit(force.relaxation_time)
    }

    fn viscous_displacement(&self, state: &MaxwellState) -> f64 {
        state.viscous_displacement
    }

    fn neck_radius(&self, kin: &Kinematics, _state: &MaxwellState) -> f64 {
        Sintering::neck_radius(self, kin)
    }
}

/// With serde a law reads and writes as its parameters, validated on reading (what it
/// derives from them, and caches, is rebuilt by the same expressions).
#[cfg(feature = "serde")]
impl TryFrom<SinteringParams> for Sintering {
    type Error = ParameterError;

    fn try_from(params: SinteringParams) -> Result<Self, ParameterError> {
        Self::new(params)
    }
}

#[cfg(feature = "serde")]
impl From<Sintering> for SinteringParams {
    fn from(law: Sintering) -> Self {
        law.params
    }
}

#[cfg(test)]
mod tests {
    use super::{Form, Sintering};
    use crate::law::{ContactModel, MaxwellScheme, MaxwellState, Step};
    use crate::material::{Damping, SinteringParams, SinteringRadius, Stiffness};
    use crate::{Kinematics, reference::SplitMix64};

    /// Contacts of radii 8-12 um, overlaps 1e-10..1e-5 m (past the equilibrium neck for the
    /// largest), velocities of either sign, and a step whose `r = dt/tau` spans both sides of
    /// the exponential update's 0.01.
    fn contacts() -> Vec<Kinematics> {
        let mut rng = SplitMix64::new(0x5eed_0001);
        (0..2000)
            .map(|_| {
                let (ri, rj) = (rng.range(8e-6, 12e-6), rng.range(8e-6, 12e-6));
                let u = rng.log_uniform(1e-10, 1e-5);
                let v = rng.range(-1e-2, 1e-2);
                Kinematics::new(u, v, ri, rj, 1e-11, 2e-11)
            })
            .collect()
    }

    /// Five steps of every contact, through `evaluate` of `law` and of `other`, and through
    /// `evaluate_total` of `law`: the same bits.
    fn same_bits(law: &Sintering, other: &Sintering, steps: &[Step]) {
        for kin in contacts() {
            let (mut a, mut b, mut c) = (
                MaxwellState::default(),
                MaxwellState::default(),
                MaxwellState::default(),
            );
            for step in steps {
                let fa = law.evaluate(&kin, &mut a, step);
                let fb = other.evaluate(&kin, &mut b, step);
                let total = law.evaluate_total(&kin, &mut c, step);
                assert_eq!(format!("{fa:?}"), format!("{fb:?}"), "{kin:?}");
                assert_eq!(fa.total.to_bits(), total.to_bits(), "{kin:?}");
                assert_eq!(a, b);
                assert_eq!(a, c);
            }
        }
    }

    /// The form resolved at construction gives the bits of the general path, prepared or
    /// not, and `evaluate_total` the bits of `evaluate`'s total, for the default parameters
    /// and for others that take the general path.
    #[test]
    fn the_resolved_form_and_the_total_give_the_same_bits() {
        let t = 1673.0;
        let steps: Vec<Step> = [1e-3, 1e-3, 2e-3, 1e-1, 1e-3]
            .iter()
            .scan(0.0, |time, &dt| {
                *time += dt;
                Some(Step::new(dt, *time, t).expect("valid step"))
            })
            .collect();
        let plain = Sintering::new(SinteringParams::default()).expect("valid");
        assert_eq!(plain.form, Form::Plain { k: 1e4 });
        let general = Sintering {
            form: Form::General,
            ..plain
        };
        same_bits(&plain, &general, &steps);
        let (mut prepared, mut general_prepared) = (plain, general);
        prepared.prepare(&steps[0]);
        general_prepared.prepare(&steps[0]);
        same_bits(&prepared, &general, &steps);
        same_bits(&prepared, &general_prepared, &steps);
        // A diffusivity scaled so that `r = dt/tau` spans 5e-6..2e4 over the contacts: the
        // prepared plain path hands `r >= 700` to the path out of line, with the same bits.
        let scaled = Sintering::new(SinteringParams {
            time_scale: 1e3,
            ..SinteringParams::default()
        })
        .expect("valid");
        let r: Vec<f64> = contacts()
            .iter()
            .map(|kin| {
                let f = scaled.evaluate(kin, &mut MaxwellState::default(), &steps[0]);
                steps[0].dt() / f.relaxation_time
            })
            .collect();
        let count = |p: &dyn Fn(f64) -> bool| r.iter().filter(|&&r| p(r)).count();
        assert!(count(&|r| r >= 700.0) > 100, "{}", count(&|r| r >= 700.0));
        assert!(
            count(&|r| r > 0.0 && r < 0.01) > 100,
            "{}",
            count(&|r| r > 0.0 && r < 0.01)
        );
        assert!(count(&|r| (0.01..700.0).contains(&r)) > 100);
        let mut scaled_prepared = scaled;
        scaled_prepared.prepare(&steps[0]);
        let scaled_general = Sintering {
            form: Form::General,
            ..scaled
        };
        same_bits(&scaled_prepared, &scaled_general, &steps);
        // Each choice out of the plain form.
        let others = [
            SinteringParams {
                elastic_damping: Damping::Ratio(0.5),
                ..SinteringParams::default()
            },
            SinteringParams {
                sintering_radius: SinteringRadius::Smaller,
                ..SinteringParams::default()
            },
            SinteringParams {
                stiffness: Stiffness::Hertz {
                    youngs_modulus: 1e9,
                    poisson_ratio: 0.3,
                    reference_overlap: 1e-8,
                },
                ..SinteringParams::default()
            },
        ];
        for params in others
            .into_iter()
            .chain(MaxwellScheme::ALL.map(|scheme| SinteringParams {
                scheme,
                ..SinteringParams::default()
            }))
        {
            let mut law = Sintering::new(params).expect("valid");
            let expected = if params == SinteringParams::default() {
                Form::Plain { k: 1e4 }
            } else {
                Form::General
            };
            assert_eq!(law.form, expected, "{params:?}");
            same_bits(&law, &law, &steps);
            law.prepare(&steps[1]);
            same_bits(&law, &law, &steps);
        }
        // The quasi-static law resolves its own form.
        let damped = Sintering::new(others[0]).expect("valid");
        assert_eq!(damped.quasi_static().form, Form::Plain { k: 1e4 });
    }
}
