//! The Maxwell element: a spring in series with a dashpot (`docs/model.md`, *The Maxwell
//! branch*), its four update
//! schemes, and a constant-viscosity law built from it.

use super::{ContactForce, ContactModel, Step};
use crate::error::ParameterError;
use crate::geometry::Kinematics;
use crate::material::MaxwellParams;

/// How the Maxwell force is advanced over a step.
///
/// The rate law is `dF_M/dt = k_n (v - F_M/eta)`, relaxation time `tau = eta/k_n`; with
/// `r = dt/tau` the schemes are
///
/// | scheme | `F_{n+1}` | amplification | stability |
/// |---|---|---|---|
/// | `ForwardEuler` | `F_n (1 - r) + k_n v dt` | `1 - r` | `dt <= 2 tau` |
/// | `Trapezoidal` | `(F_n (1 - r/2) + k_n v dt)/(1 + r/2)` | `(1 - r/2)/(1 + r/2)` | A-stable, sign oscillation for `dt > 2 tau` |
/// | `BackwardEuler` | `(F_n + k_n v dt)/(1 + r)` | `1/(1 + r)` | L-stable |
/// | `Exponential` | `F_n e^{-r} + k_n v dt (1 - e^{-r})/r` | `e^{-r}` | exact for constant `v`, `k_n`, `eta` |
///
/// `v` is the normal relative velocity over the step. The trapezoidal and exponential schemes
/// are second order when it is the step mean `(u_{n+1} - u_n)/dt`, which is what velocity
/// Verlet's half-step velocity and the quasi-static model pass; fed an end-of-step velocity
/// (symplectic Euler, predicted Verlet) they are first order on a varying velocity (measured:
/// slopes 0.998 and 0.997 against 2.000 with the step mean).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum MaxwellScheme {
    /// Explicit Euler, first order.
    ForwardEuler,
    /// Crank-Nicolson, second order (the scheme of the authors' public implementation).
    Trapezoidal,
    /// Implicit Euler, first order.
    BackwardEuler,
    /// Exponential integrator, exact for constant coefficients (default).
    #[default]
    Exponential,
}

impl MaxwellScheme {
    /// All four schemes, for sweeps.
    pub const ALL: [Self; 4] = [
        Self::ForwardEuler,
        Self::Trapezoidal,
        Self::BackwardEuler,
        Self::Exponential,
    ];

    /// Name as written in configs (`"forward-euler"`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::ForwardEuler => "forward-euler",
            Self::Trapezoidal => "trapezoidal",
            Self::BackwardEuler => "backward-euler",
            Self::Exponential => "exponential",
        }
    }

    /// Largest stable step in s for relaxation time `tau` (s): `2 tau` for forward Euler,
    /// infinity for the others (the trapezoidal scheme is stable but changes sign each step
    /// beyond `2 tau`, see [`MaxwellScheme::oscillation_limit`]).
    #[must_use]
    #[inline]
    pub fn step_limit(self, tau: f64) -> f64 {
        match self {
            Self::ForwardEuler => 2.0 * tau,
            _ => f64::INFINITY,
        }
    }

    /// Step in s beyond which the relaxation of the scheme alternates in sign (its
    /// amplification factor turns negative): `2 tau` for forward Euler and trapezoidal,
    /// infinity for backward Euler and exponential.
    #[must_use]
    #[inline]
    pub fn oscillation_limit(self, tau: f64) -> f64 {
        match self {
            Self::ForwardEuler | Self::Trapezoidal => 2.0 * tau,
            _ => f64::INFINITY,
        }
    }

    /// `F_{n+1}` from `F_n = force` (N) at velocity `v` (m/s), stiffness `k` (N/m), viscosity
    /// `eta` (N s/m, `INFINITY` for a spring) over `dt` (s).
    ///
    /// ```
    /// use sinterdem::MaxwellScheme;
    /// // Relaxation over one tau: the exponential scheme is exact.
    /// let f = MaxwellScheme::Exponential.advance(1.0, 0.0, 1.0, 2.0, 2.0);
    /// assert!((f - (-1.0f64).exp()).abs() < 1e-15);
    /// ```
    #[must_use]
    #[inline]
    pub fn advance(self, force: f64, v: f64, k: f64, eta: f64, dt: f64) -> f64 {
        self.relax(force, k * v * dt, dt * k / eta)
    }

    /// The update of [`MaxwellScheme::advance`] in terms of the load `k_n v dt` (N) and
    /// `r = dt/tau = dt k_n/eta`, for a law that gets `r` more cheaply than through `eta`.
    #[must_use]
    #[inline]
    pub(crate) fn relax(self, force: f64, load: f64, r: f64) -> f64 {
        self.relax_with_inverse(force, load, r, r.recip())
    }

    /// [`relax`](Self::relax) given `1/r` as well (`tau/dt`), for a law that has it without a
    /// division: the exponential scheme's `(1 - e^{-r})/r` is then a product.
    #[must_use]
    #[inline]
    pub(crate) fn relax_with_inverse(self, force: f64, load: f64, r: f64, inv_r: f64) -> f64 {
        match self {
            Self::ForwardEuler => force * (1.0 - r) + load,
            Self::Trapezoidal => {
                if r.is_finite() {
                    (force * (1.0 - 0.5 * r) + load) / (1.0 + 0.5 * r)
                } else {
                    -force
                }
            }
            Self::BackwardEuler => (force + load) / (1.0 + r),
            Self::Exponential => {
                let (decay, minus_phi) =
                    exponential_factors(r, inv_r).unwrap_or_else(|| exponential_factors_far(r, inv_r));
                force * decay - load * minus_phi
            }
        }
    }
}

/// `(e^{-r}, -phi)` of the exponential Maxwell update, `phi = (1 - e^{-r})/r`, given
/// `inv_r = 1/r`; `None` for `r >= 700` or NaN (then [`exponential_factors_far`]), so that a
/// caller can leave that rare case to a path out of line before it changes any state.
///
/// `(1 - e^{-r})/r` cancels for small `r`: below `r = 0.01` its Taylor series (truncation
/// `r^6/5040 < 3e-16`) replaces it, and `e^{-r} = 1 - r phi` follows from it without an exp
/// (within 1 ulp of `f64::exp`: the unit test); above, one exp, and the cancellation costs at
/// most `eps/r = 2e-14` relative. A branch, not a select of both, so that the small-`r` path
/// computes no exp (about 49 instructions); a contact population straddling `r = 0.01` pays
/// mispredicted branches for it instead (counted in instructions, not timed).
///
/// `-phi` rather than `phi`: the series then has its constants as the second operand of each
/// addition (one instruction fewer a term), and `F e^{-r} - L (-phi)` is `F e^{-r} + L phi` bit
/// for bit (negation is exact, and `a - (-b)` rounds as `a + b`).
#[inline(always)]
pub(crate) fn exponential_factors(r: f64, inv_r: f64) -> Option<(f64, f64)> {
    if r < 0.01 {
        let minus_phi = minus_exp_quotient_series(r);
        Some((1.0 + r * minus_phi, minus_phi))
    } else if r < 700.0 {
        let decay = exp_neg_near(r);
        Some((decay, (decay - 1.0) * inv_r))
    } else {
        None
    }
}

/// [`exponential_factors`] for `r >= 700` or NaN, by `f64::exp`, out of line.
#[cold]
#[inline(never)]
fn exponential_factors_far(r: f64, inv_r: f64) -> (f64, f64) {
    let decay = exp_neg_far(r);
    (decay, (decay - 1.0) * inv_r)
}

/// `(1 - e^{-r})/r` by its Taylor series to `r^5/720`, for `0 <= r < 0.01` (truncation
/// `r^6/5040 < 3e-16`): `1 - r (1/2 - r (1/6 - r (1/24 - r (1/120 - r/720))))`.
#[cfg(test)]
fn exp_quotient_series(r: f64) -> f64 {
    1.0 - r * (0.5 - r * (1.0 / 6.0 - r * (1.0 / 24.0 - r * (1.0 / 120.0 - r * (1.0 / 720.0)))))
}

/// `-(1 - e^{-r})/r`, the series of [`exp_quotient_series`] with every partial sum negated
/// on every other level, so that each level is `c + r x` (bit for bit the negation of the
/// series' value: `fl(-c + r x) = -fl(c - r x)`; the unit test checks it).
#[inline(always)]
fn minus_exp_quotient_series(r: f64) -> f64 {
    let t4 = -(1.0 / 120.0) + r * (1.0 / 720.0);
    let t3 = 1.0 / 24.0 + r * t4;
    let t2 = -(1.0 / 6.0) + r * t3;
    let t1 = 0.5 + r * t2;
    -1.0 + r * t1
}

/// `e^{-r}` for `r >= 0`, its body ([`exp_neg_near`]) inlined into the exponential Maxwell
/// update (no call into libm, so no registers spilled around one): `e^{-r} = 2^k e^f` with `k = round(-r/ln 2)`, `f = -r - k
/// ln 2` by Cody-Waite's two-part `ln 2` (`|f| <= ln 2/2`), and `e^f = 1 + f + f^2 q(f)`, `q`
/// the Taylor series to `f^11/13!` (truncation below `4e-18`) evaluated by Estrin's scheme for
/// a short dependency chain. Pure arithmetic in a fixed order, so the same bits everywhere;
/// within 1 ulp of `f64::exp` (measured in the unit test). `r` past 700 (also infinity, NaN)
/// goes to `f64::exp`.
#[cfg(test)]
pub(crate) fn exp_neg(r: f64) -> f64 {
    if r >= 700.0 || r.is_nan() {
        return exp_neg_far(r);
    }
    exp_neg_near(r)
}

/// [`exp_neg`] for `0 <= r < 700`.
#[inline(always)]
fn exp_neg_near(r: f64) -> f64 {
    /// `1.5 2^52`: adding it rounds to an integer, held in the low mantissa bits.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    /// High part of `ln 2`, trailing zeros so `k LN2_HI` is exact for `|k| < 2^11`.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    /// `ln 2 - LN2_HI`.
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    let x = -r;
    let shifted = x * core::f64::consts::LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    // k as an integer: the low bits of `shifted` over those of SHIFTER.
    let ki = shifted.to_bits().wrapping_sub(SHIFTER.to_bits()) as i64;
    let f = (x - k * LN2_HI) - k * LN2_LO;
    let f2 = f * f;
    let f4 = f2 * f2;
    let f8 = f4 * f4;
    // q(f) = sum_{n=2}^{13} f^{n-2}/n!, by pairs.
    let p0 = 1.0 / 2.0 + f * (1.0 / 6.0);
    let p1 = 1.0 / 24.0 + f * (1.0 / 120.0);
    let p2 = 1.0 / 720.0 + f * (1.0 / 5_040.0);
    let p3 = 1.0 / 40_320.0 + f * (1.0 / 362_880.0);
    let p4 = 1.0 / 3_628_800.0 + f * (1.0 / 39_916_800.0);
    let p5 = 1.0 / 479_001_600.0 + f * (1.0 / 6_227_020_800.0);
    let q = (p0 + f2 * p1) + f4 * (p2 + f2 * p3) + f8 * (p4 + f2 * p5);
    let e_f = 1.0 + (f + f2 * q);
    // 2^k, a normal number for -r > -700 > -1022 ln 2.
    let scale = f64::from_bits(((ki + 1023) as u64) << 52);
    e_f * scale
}

/// `e^{-r}` by `f64::exp`, out of line: the rare `r >= 700` (or NaN) of [`exp_neg`].
#[cold]
#[inline(never)]
fn exp_neg_far(r: f64) -> f64 {
    (-r).exp()
}

impl MaxwellScheme {
    /// The derivatives of [`relax`](Self::relax) `(d/d load, d/dr)` at `(force, load, r)`:
    /// what the consistent tangent of a Maxwell branch is built from.
    #[inline]
    pub(crate) fn relax_derivatives(self, force: f64, load: f64, r: f64) -> (f64, f64) {
        match self {
            Self::ForwardEuler => (1.0, -force),
            Self::Trapezoidal => {
                if r.is_finite() {
                    let q = 1.0 + 0.5 * r;
                    (1.0 / q, (-force - 0.5 * load) / (q * q))
                } else {
                    (0.0, 0.0)
                }
            }
            Self::BackwardEuler => {
                let q = 1.0 + r;
                (1.0 / q, -(force + load) / (q * q))
            }
            Self::Exponential => {
                // phi = (1 - e^{-r})/r and phi' = (e^{-r} (1 + r) - 1)/r^2, by their series
                // below r = 0.01 as in `relax` (phi' truncation r^6/5760 < 2e-16).
                let decay = (-r).exp();
                if r < 0.01 {
                    let phi =
                        1.0 - r * (0.5 - r * (1.0 / 6.0 - r * (1.0 / 24.0 - r * (1.0 / 120.0 - r / 720.0))));
                    let dphi = -0.5
                        + r * (1.0 / 3.0
                            - r * (1.0 / 8.0 - r * (1.0 / 30.0 - r * (1.0 / 144.0 - r / 840.0))));
                    (phi, -force * decay + load * dphi)
                } else if r.is_finite() {
                    let phi = (1.0 - decay) / r;
                    let dphi = (decay * (1.0 + r) - 1.0) / (r * r);
                    (phi, -force * decay + load * dphi)
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }
}

/// Per-contact state of a Maxwell branch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MaxwellState {
    /// Force `F_M` through the series spring and dashpot, N.
    pub force: f64,
    /// Accumulated viscous displacement `u_v` (the sintering shrinkage of the contact), m.
    pub viscous_displacement: f64,
}

/// Advances a Maxwell branch of stiffness `k` over a step `dt` at velocity `v`, `r = dt/tau =
/// dt k/eta`; returns the elastic-rate dashpot force and the dissipated power.
///
/// The viscous displacement takes what the spring did not: `du_v = v dt - dF_M/k`, so
/// `u_e = F_M/k` and `u = u_e + u_v` stay consistent whatever the scheme.
#[inline]
pub(crate) fn advance_branch(
    state: &mut MaxwellState,
    scheme: MaxwellScheme,
    v: f64,
    k: f64,
    r: f64,
    c_e: f64,
    dt: f64,
) -> (f64, f64) {
    let f_new = scheme.relax_with_inverse(state.force, k * v * dt, r, r.recip());
    advance_to(state, f_new, v, c_e, dt, (k * dt).recip())
}

/// The rest of [`advance_branch`] once the scheme gave the new Maxwell force `f_new`
/// (N): the viscous displacement, the state's stores, and the elastic-rate dashpot force and
/// dissipated power it returns, given `1/(k_n dt)` (1/N).
#[inline(always)]
pub(crate) fn advance_to(
    state: &mut MaxwellState,
    f_new: f64,
    v: f64,
    c_e: f64,
    dt: f64,
    inv_k_dt: f64,
) -> (f64, f64) {
    let elastic_rate = (f_new - state.force) * inv_k_dt;
    let viscous_rate = v - elastic_rate;
    // The dashpot carries the mean force of the step while it moves by du_v.
    let power = 0.5 * (f_new + state.force) * viscous_rate + c_e * elastic_rate * elastic_rate;
    state.viscous_displacement += viscous_rate * dt;
    state.force = f_new;
    (c_e * elastic_rate, power)
}

/// A Maxwell element with constant viscosity: the sintering law without the driving force and
/// with `eta` given, for studying the element and its schemes on their own.
///
/// ```text
/// dF_M/dt = k_n (v - F_M/eta),   F = F_M + c_e (v - v_v)
/// ```
///
/// `k_n` in N/m, `eta` in N s/m, `F` in N compression-positive; the state is [`MaxwellState`].
/// `eta = INFINITY` makes it a spring on the accumulated overlap; a very stiff `k_n` makes it a
/// dashpot `F = eta v`.
///
/// ```
/// use sinterdem::{ContactModel, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Step};
/// use sinterdem::material::{Damping, MaxwellParams, Stiffness};
/// let law = Maxwell::new(MaxwellParams {
///     stiffness: Stiffness::Constant(100.0),
///     viscosity: 1.0,
///     scheme: MaxwellScheme::Exponential,
///     elastic_damping: Damping::None,
/// })?;
/// let (tau, v) = (1.0 / 100.0, 1e-3);
/// let mut state = MaxwellState::default();
/// let step = Step::new(tau, tau, 300.0)?;
/// let kin = Kinematics::new(1e-6, v, 1e-3, 1e-3, 1e-6, 1e-6);
/// let f = law.evaluate(&kin, &mut state, &step);
/// // F(t) = eta v (1 - exp(-t/tau)) at t = tau.
/// let exact = 1.0 * v * (1.0 - (-1.0f64).exp());
/// assert!((f.total - exact).abs() < 1e-15);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "MaxwellParams", into = "MaxwellParams")
)]
pub struct Maxwell {
    params: MaxwellParams,
}

impl Maxwell {
    /// Validates `params` into the law.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first parameter out of range.
    pub fn new(params: MaxwellParams) -> Result<Self, ParameterError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The validated parameters.
    #[must_use]
    pub fn params(&self) -> &MaxwellParams {
        &self.params
    }
}

/// The decomposed response of a Maxwell branch after its update, relaxation time `tau` (s).
#[inline]
pub(crate) fn branch_force(
    state: &MaxwellState,
    (damping, dissipation): (f64, f64),
    driving: f64,
    k: f64,
    c_e: f64,
    tau: f64,
) -> ContactForce {
    ContactForce {
        total: state.force + damping - driving,
        elastic: 0.0,
        viscous: state.force,
        damping,
        driving,
        stiffness: k,
        damping_coefficient: c_e,
        relaxation_time: tau,
        dissipation,
        dissipated_work: 0.0,
    }
}

/// The Maxwell state that carries `force_m` (N) at overlap `u` (m) through a spring `k` (N/m).
#[inline]
pub(crate) fn state_carrying(force_m: f64, u: f64, k: f64) -> MaxwellState {
    MaxwellState {
        force: force_m,
        viscous_displacement: u - force_m / k,
    }
}

impl ContactModel for Maxwell {
    type State = MaxwellState;

    fn name(&self) -> &'static str {
        "maxwell"
    }

    /// Without the elastic-rate dashpot (`elastic_damping = None`): see
    /// [`ContactModel::quasi_static`].
    fn quasi_static(&self) -> Self {
        Self {
            params: MaxwellParams {
                elastic_damping: crate::material::Damping::None,
                ..self.params
            },
        }
    }

    /// No driving force.
    fn has_driving(&self) -> bool {
        false
    }

    /// Only the Hertz-linearised stiffness reads the effective radius.
    fn reads_effective_radius(&self) -> bool {
        matches!(self.params.stiffness, crate::material::Stiffness::Hertz { .. })
    }

    #[inline]
    fn evaluate(&self, kin: &Kinematics, state: &mut MaxwellState, step: &Step) -> ContactForce {
        if !kin.in_contact() {
            return ContactForce::ZERO;
        }
        let p = &self.params;
        let k = p.stiffness.at(kin);
        let c_e = p.elastic_damping.coefficient(k, kin.effective_mass);
        let dt = step.dt();
        let parts = advance_branch(
            state,
            p.scheme,
            kin.normal_velocity,
            k,
            dt * k / p.viscosity,
            c_e,
            dt,
        );
        branch_force(state, parts, 0.0, k, c_e, p.viscosity / k)
    }

    /// `phi(r) (k_n + c_e/dt)`, `phi` the scheme's factor on the load `k_n (u - u_0)`.
    fn tangent(&self, kin: &Kinematics, state: &MaxwellState, step: &Step) -> f64 {
        if !kin.in_contact() {
            return 0.0;
        }
        let p = &self.params;
        let k = p.stiffness.at(kin);
        let c_e = p.elastic_damping.coefficient(k, kin.effective_mass);
        let dt = step.dt();
        let load = k * kin.normal_velocity * dt;
        let (phi, _) = p
            .scheme
            .relax_derivatives(state.force, load, dt * k / p.viscosity);
        phi * (k + c_e / dt)
    }

    fn state_step_limit(&self, force: &ContactForce) -> f64 {
        self.params.scheme.step_limit(force.relaxation_time)
    }

    fn viscous_displacement(&self, state: &MaxwellState) -> f64 {
        state.viscous_displacement
    }

    fn activate(&self, kin: &Kinematics, _step: &Step, force: f64) -> (MaxwellState, ContactForce) {
        let p = &self.params;
        let k = p.stiffness.at(kin);
        let c_e = p.elastic_damping.coefficient(k, kin.effective_mass);
        let state = state_carrying(force, kin.overlap, k);
        (
            state,
            branch_force(&state, (0.0, 0.0), 0.0, k, c_e, p.viscosity / k),
        )
    }
}

/// With serde a law reads and writes as its parameters, validated on reading (what it
/// derives from them, and caches, is rebuilt by the same expressions).
#[cfg(feature = "serde")]
impl TryFrom<MaxwellParams> for Maxwell {
    type Error = ParameterError;

    fn try_from(params: MaxwellParams) -> Result<Self, ParameterError> {
        Self::new(params)
    }
}

#[cfg(feature = "serde")]
impl From<Maxwell> for MaxwellParams {
    fn from(law: Maxwell) -> Self {
        law.params
    }
}

#[cfg(test)]
mod tests {
    use super::exp_neg;

    /// Distance in ulps between two positive finite numbers.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    /// `exp_neg` against `f64::exp` over `r` from 1e-300 to 700, log-spaced, and at the edges.
    /// The exponential scheme's small-`r` path: `e^{-r} = 1 - r phi` from the series of
    /// `phi = (1 - e^{-r})/r`, against `f64::exp` over `r` from 1e-300 to 0.01, log-spaced and
    /// uniform, and the update it enters against the one from `exp_neg`.
    #[test]
    fn small_r_decay_is_within_one_ulp_of_exp() {
        use super::{MaxwellScheme, exp_quotient_series};
        let (mut worst, mut moved, mut worst_moved) = (0, 0, 0);
        let n = 200_000;
        let mut check = |r: f64| {
            assert!(r < 0.01);
            let decay = 1.0 - r * exp_quotient_series(r);
            worst = worst.max(ulps(decay, (-r).exp()));
            // Against the exp it replaces.
            let d = ulps(decay, exp_neg(r));
            moved += usize::from(d > 0);
            worst_moved = worst_moved.max(d);
            // What the scheme returns for a unit force and no load is that decay.
            assert_eq!(MaxwellScheme::Exponential.relax(1.0, 0.0, r), decay);
        };
        for i in 0..n {
            check(10f64.powf(-300.0 + 298.0 * f64::from(i) / f64::from(n)));
            check(0.01 * f64::from(i) / f64::from(n));
        }
        check(0.01f64.next_down());
        eprintln!(
            "1 - r phi: worst {worst} ulp from f64::exp; differs from exp_neg at {moved} of {} points, by at most {worst_moved} ulp",
            2 * n + 1
        );
        assert!(worst <= 1, "worst {worst} ulp");
        assert_eq!(MaxwellScheme::Exponential.relax(1.0, 0.0, 0.0), 1.0);
        // At and above 0.01 the decay is exp_neg's.
        for r in [0.01, 0.02, 1.0, 30.0] {
            assert_eq!(MaxwellScheme::Exponential.relax(1.0, 0.0, r), exp_neg(r));
        }
    }

    /// The exponential update's factors as the law computes them (`-phi` by the series with
    /// its constants negated level by level, `e^{-r} = 1 + r (-phi)`, above 0.01
    /// `(e^{-r} - 1)/r`) against the plain formula they replace (`phi` by
    /// `exp_quotient_series`, `e^{-r} = 1 - r phi`, above 0.01 `(1 - e^{-r})/r` with `exp_neg`),
    /// and the update `F e^{-r} - L (-phi)` against `F e^{-r} + L phi`: bit for bit, over `r`
    /// from 1e-300 to 1e4 (log-spaced) and 0 to 0.02 (uniform), for forces and loads of either
    /// sign.
    #[test]
    fn exponential_factors_are_the_plain_formula_bit_for_bit() {
        use super::{
            exp_quotient_series, exponential_factors, exponential_factors_far, minus_exp_quotient_series,
        };
        let plain = |r: f64| {
            let inv_r = r.recip();
            if r < 0.01 {
                let phi = exp_quotient_series(r);
                (1.0 - r * phi, phi)
            } else {
                let decay = exp_neg(r);
                (decay, (1.0 - decay) * inv_r)
            }
        };
        let n = 100_000;
        let mut far = 0;
        let mut check = |r: f64| {
            let (decay, phi) = plain(r);
            let (d, m) = exponential_factors(r, r.recip()).unwrap_or_else(|| {
                far += 1;
                exponential_factors_far(r, r.recip())
            });
            assert_eq!(d.to_bits(), decay.to_bits(), "decay at r = {r:e}");
            assert_eq!((-m).to_bits(), phi.to_bits(), "phi at r = {r:e}");
            if r < 0.01 {
                assert_eq!(
                    minus_exp_quotient_series(r).to_bits(),
                    (-phi).to_bits(),
                    "r = {r:e}"
                );
            }
            for (force, load) in [(1.0, 1e-3), (-2.5e-6, 7e-9), (3e-4, -1.1e-3), (-1e2, -3.0)] {
                let old = force * decay + load * phi;
                let new = force * d - load * m;
                assert_eq!(new.to_bits(), old.to_bits(), "update at r = {r:e}");
            }
        };
        for i in 0..=n {
            check(10f64.powf(-300.0 + 304.0 * f64::from(i) / f64::from(n)));
            check(0.02 * f64::from(i) / f64::from(n));
        }
        for r in [0.01f64.next_down(), 0.01, 699.999, 700.0, 745.2, f64::INFINITY] {
            check(r);
        }
        // r >= 700 (and infinity) took the path out of line: 1e4 > r >= 700 on the log grid.
        assert!(far > 100, "{far}");
        assert!(exponential_factors(f64::NAN, f64::NAN).is_none());
    }

    #[test]
    fn exp_neg_is_within_one_ulp_of_exp() {
        let mut worst = 0;
        let n = 200_000;
        for i in 0..=n {
            let r = 10f64.powf(-300.0 + 302.845 * f64::from(i) / f64::from(n));
            let r = r.min(699.999);
            worst = worst.max(ulps(exp_neg(r), (-r).exp()));
        }
        for i in 0..=n {
            let r = 20.0 * f64::from(i) / f64::from(n);
            worst = worst.max(ulps(exp_neg(r), (-r).exp()));
        }
        eprintln!("exp_neg: worst {worst} ulp");
        assert!(worst <= 1, "worst {worst} ulp");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(f64::INFINITY), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
        assert_eq!(exp_neg(800.0), (-800.0f64).exp());
    }
}
