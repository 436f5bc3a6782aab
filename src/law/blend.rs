//! The transition from compaction to sintering: a smooth blend of two laws (`docs/model.md`,
//! *The transition*).

use super::{ContactForce, ContactModel, Step};
use crate::error::{ParameterError, non_negative};
use crate::geometry::Kinematics;

/// The C^1 ramp `w = 3 s^2 - 2 s^3` of `s` clamped to `[0, 1]`.
///
/// ```
/// use sinterdem::smoothstep;
/// assert_eq!(smoothstep(-1.0), 0.0);
/// assert_eq!(smoothstep(0.5), 0.5);
/// assert_eq!(smoothstep(2.0), 1.0);
/// ```
#[must_use]
#[inline]
pub fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// When the second law of a [`Blend`] takes over: a ramp in time or in temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case", deny_unknown_fields))]
pub enum Ramp {
    /// `s = (t - start)/duration`, times in s; `duration = 0` is the sharp switch at `start`.
    Time {
        /// Time `t_0` in s at which the second law is activated.
        start: f64,
        /// Ramp length `t_tr` in s, `>= 0`.
        duration: f64,
    },
    /// `s = (T - start)/span`, temperatures in K; `span = 0` is the sharp switch at `start`.
    Temperature {
        /// Temperature `T_0` in K at which the second law is activated.
        start: f64,
        /// Ramp width in K, `>= 0`.
        span: f64,
    },
}

impl Ramp {
    /// Checks the fields.
    ///
    /// # Errors
    /// A [`ParameterError`] naming `start`, `duration` or `span`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let (start, width, name) = match *self {
            Self::Time { start, duration } => (start, duration, "duration"),
            Self::Temperature { start, span } => (start, span, "span"),
        };
        if !start.is_finite() {
            return Err(ParameterError::new("start", start, "a finite value"));
        }
        non_negative(name, width, "a finite value >= 0").map(drop)
    }

    /// `(x - x_0, width)` of the ramp variable at `step`.
    #[inline]
    fn offset(&self, step: &Step) -> (f64, f64) {
        match *self {
            Self::Time { start, duration } => (step.time() - start, duration),
            Self::Temperature { start, span } => (step.temperature() - start, span),
        }
    }

    /// True once the ramp variable has reached its start.
    #[must_use]
    #[inline]
    pub fn started(&self, step: &Step) -> bool {
        self.offset(step).0 >= 0.0
    }

    /// Weight `w` of the second law at `step`: 0 before the start, 1 after the ramp.
    #[must_use]
    #[inline]
    pub fn weight(&self, step: &Step) -> f64 {
        let (x, width) = self.offset(step);
        if x < 0.0 {
            0.0
        } else if x >= width {
            1.0
        } else {
            smoothstep(x / width)
        }
    }
}

/// Per-contact state of a [`Blend`]: both laws' states and whether the second has started.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BlendState<SA, SB> {
    /// State of the first (outgoing) law.
    pub first: SA,
    /// State of the second (incoming) law; meaningful once `active`.
    pub second: SB,
    /// True once the second law has been activated on this contact.
    pub active: bool,
}

/// A law that hands a contact over from `first` to `second` along a [`Ramp`].
///
/// ```text
/// F = (1 - w) F_first + w F_second,   w = 3 s^2 - 2 s^3,   s = clamp((t - t_0)/t_tr, 0, 1)
/// ```
///
/// Every part of the [`ContactForce`] is blended the same way (the relaxation time is the
/// smaller of the two). The second law starts, on the first step with `s >= 0`, from the state
/// that carries the first law's force ([`ContactModel::activate`]), and is advanced on every
/// step from then on, also while `w` is still near 0, so the force is continuous in time
/// across the activation and, for `t_tr = 0`, across the sharp switch too.
///
/// ```
/// use sinterdem::{Blend, BlendState, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics};
/// use sinterdem::{Ramp, Sintering, SinteringParams, Step};
/// let law = Blend::new(
///     KelvinVoigt::new(KelvinVoigtParams::default())?,
///     Sintering::new(SinteringParams::default())?,
///     Ramp::Time { start: 1.0, duration: 0.0 }, // sharp switch at t = 1 s
/// )?;
/// let kin = Kinematics::new(1e-8, 0.0, 10e-6, 10e-6, 1e-11, 1e-11);
/// let mut state = BlendState::default();
/// let before = law.evaluate(&kin, &mut state, &Step::new(1e-9, 1.0 - 1e-9, 1673.0)?);
/// let after = law.evaluate(&kin, &mut state, &Step::new(1e-9, 1.0, 1673.0)?);
/// assert!(state.active);
/// assert!((after.total - before.total).abs() < 1e-15); // continuous through the switch
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        try_from = "BlendParts<A, B>",
        into = "BlendParts<A, B>",
        bound(
            serialize = "A: Clone + serde::Serialize, B: Clone + serde::Serialize",
            deserialize = "A: ContactModel + serde::Deserialize<'de>, B: ContactModel + serde::Deserialize<'de>"
        )
    )
)]
pub struct Blend<A, B> {
    first: A,
    second: B,
    ramp: Ramp,
    /// The weight of the last [`ContactModel::prepare`]'s step.
    prepared: PreparedWeight,
}

/// Two blends are equal when their laws and ramps are: the prepared weight is a cache.
impl<A: PartialEq, B: PartialEq> PartialEq for Blend<A, B> {
    fn eq(&self, other: &Self) -> bool {
        self.first == other.first && self.second == other.second && self.ramp == other.ramp
    }
}

/// The ramp's weight at the last [`ContactModel::prepare`]'s step, computed once per step
/// instead of once per contact.
#[derive(Debug, Clone, Copy)]
struct PreparedWeight {
    /// The time in s the weight is for; NaN before the first `prepare` (a step's time and
    /// temperature are finite, so it matches none).
    time: f64,
    /// The temperature in K the weight is for; NaN before the first `prepare`.
    temperature: f64,
    /// `w` of [`Ramp::weight`] there.
    weight: f64,
    /// `1 - w`.
    complement: f64,
}

impl PreparedWeight {
    /// Nothing prepared yet.
    const NONE: Self = Self {
        time: f64::NAN,
        temperature: f64::NAN,
        weight: f64::NAN,
        complement: f64::NAN,
    };
}

impl<A: ContactModel, B: ContactModel> Blend<A, B> {
    /// Blends `first` into `second` along `ramp`.
    ///
    /// # Errors
    /// A [`ParameterError`] when the ramp is invalid.
    pub fn new(first: A, second: B, ramp: Ramp) -> Result<Self, ParameterError> {
        ramp.validate()?;
        Ok(Self {
            first,
            second,
            ramp,
            prepared: PreparedWeight::NONE,
        })
    }

    /// The outgoing law.
    #[must_use]
    pub fn first(&self) -> &A {
        &self.first
    }

    /// The incoming law.
    #[must_use]
    pub fn second(&self) -> &B {
        &self.second
    }

    /// The ramp.
    #[must_use]
    pub fn ramp(&self) -> &Ramp {
        &self.ramp
    }
}

/// The second law's sintering part: the law the blend hands over to.
impl<A, B: super::SinteringPart> super::SinteringPart for Blend<A, B> {
    fn sintering(&self) -> &super::Sintering {
        self.second.sintering()
    }
}

/// `(1 - w) x + w y`.
#[inline(always)]
fn lerp(w: f64, x: f64, y: f64) -> f64 {
    lerp_with(1.0 - w, w, x, y)
}

/// [`lerp`] given `1 - w` as `complement`.
#[inline(always)]
fn lerp_with(complement: f64, w: f64, x: f64, y: f64) -> f64 {
    complement * x + w * y
}

/// `(1 - w) a + w b`, part by part.
#[inline]
fn mix(w: f64, a: &ContactForce, b: &ContactForce) -> ContactForce {
    let l = |x: f64, y: f64| lerp(w, x, y);
    ContactForce {
        total: l(a.total, b.total),
        elastic: l(a.elastic, b.elastic),
        viscous: l(a.viscous, b.viscous),
        damping: l(a.damping, b.damping),
        driving: l(a.driving, b.driving),
        stiffness: l(a.stiffness, b.stiffness),
        damping_coefficient: l(a.damping_coefficient, b.damping_coefficient),
        relaxation_time: a.relaxation_time.min(b.relaxation_time),
        dissipation: l(a.dissipation, b.dissipation),
        dissipated_work: l(a.dissipated_work, b.dissipated_work),
    }
}

impl<A: ContactModel, B: ContactModel> Blend<A, B> {
    /// `(w, 1 - w)` at `step`: those of the last [`ContactModel::prepare`] when its step had
    /// the time and temperature of `step` (the same bits), else computed from the ramp.
    #[inline(always)]
    fn weights(&self, step: &Step) -> (f64, f64) {
        // Both the time and the temperature against those of `prepare`'s step (one test of
        // bits, as the sintering law's), not the ramp's variable alone: no select of which.
        let key = |x: f64, y: f64| x.to_bits() ^ y.to_bits();
        if key(step.time(), self.prepared.time) | key(step.temperature(), self.prepared.temperature) == 0 {
            (self.prepared.weight, self.prepared.complement)
        } else {
            let w = self.ramp.weight(step);
            (w, 1.0 - w)
        }
    }

    /// The total of the step that activates the second law on a contact, out of line: once
    /// per contact.
    #[cold]
    #[inline(never)]
    fn activation_total(
        &self,
        kin: &Kinematics,
        state: &mut BlendState<A::State, B::State>,
        step: &Step,
    ) -> f64 {
        self.evaluate(kin, state, step).total
    }
}

impl<A: ContactModel, B: ContactModel> ContactModel for Blend<A, B> {
    type State = BlendState<A::State, B::State>;

    fn name(&self) -> &'static str {
        "blend"
    }

    #[inline]
    fn evaluate(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> ContactForce {
        if !kin.in_contact() {
            return ContactForce::ZERO;
        }
        if !state.active {
            let fa = self.first.evaluate(kin, &mut state.first, step);
            if !self.ramp.started(step) {
                return fa;
            }
            let (second, fb) = self.second.activate(kin, step, fa.total);
            state.second = second;
            state.active = true;
            return mix(self.ramp.weight(step), &fa, &fb);
        }
        let (w, _) = self.weights(step);
        let fb = self.second.evaluate(kin, &mut state.second, step);
        if w >= 1.0 {
            return fb;
        }
        let fa = self.first.evaluate(kin, &mut state.first, step);
        mix(w, &fa, &fb)
    }

    /// The total of [`evaluate`](ContactModel::evaluate) from the laws' own
    /// [`evaluate_total`](ContactModel::evaluate_total), blended by the same expression; the
    /// step that activates the second law goes through `evaluate` (once per contact).
    /// Inlined into the caller (a pair loop), the laws' totals with it.
    #[inline(always)]
    fn evaluate_total(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> f64 {
        if !kin.in_contact() {
            return ContactForce::ZERO.total;
        }
        if !state.active {
            if !self.ramp.started(step) {
                return self.first.evaluate_total(kin, &mut state.first, step);
            }
            return self.activation_total(kin, state, step);
        }
        // The step's weights as `prepare` found them; past the ramp the second law alone.
        let (w, complement) = self.weights(step);
        let fb = self.second.evaluate_total(kin, &mut state.second, step);
        if w >= 1.0 {
            return fb;
        }
        let fa = self.first.evaluate_total(kin, &mut state.first, step);
        lerp_with(complement, w, fa, fb)
    }

    /// Both laws started carrying `force` (N), as far as each can: before the ramp the first
    /// law alone (its own [`activate`](ContactModel::activate)); on the ramp the first law,
    /// and the second carrying what the first does not, `(force - (1 - w) F_first)/w` (at
    /// `w = 0` the first law's force, as [`evaluate`](ContactModel::evaluate) activates it);
    /// after the ramp the second law alone. The blend then carries `force` wherever its
    /// second law can carry any force (a Maxwell branch can).
    fn activate(&self, kin: &Kinematics, step: &Step, force: f64) -> (Self::State, ContactForce) {
        let (first, fa) = self.first.activate(kin, step, force);
        if !self.ramp.started(step) {
            let state = BlendState {
                first,
                second: B::State::default(),
                active: false,
            };
            return (state, fa);
        }
        let w = self.ramp.weight(step);
        let carried = if w > 0.0 {
            (force - (1.0 - w) * fa.total) / w
        } else {
            fa.total
        };
        let (second, fb) = self.second.activate(kin, step, carried);
        let state = BlendState {
            first,
            second,
            active: true,
        };
        (state, if w >= 1.0 { fb } else { mix(w, &fa, &fb) })
    }

    /// Both laws as the quasi-static solver runs them ([`ContactModel::quasi_static`]), the
    /// ramp unchanged.
    fn quasi_static(&self) -> Self {
        Self {
            first: self.first.quasi_static(),
            second: self.second.quasi_static(),
            ..*self
        }
    }

    fn has_driving(&self) -> bool {
        self.first.has_driving() || self.second.has_driving()
    }

    fn reads_effective_radius(&self) -> bool {
        self.first.reads_effective_radius() || self.second.reads_effective_radius()
    }

    /// Both laws' own `prepare`, and the ramp's weight `w` and `1 - w` at the step, which the
    /// contacts of a step with its time and temperature then read instead of computing it.
    fn prepare(&mut self, step: &Step) {
        self.first.prepare(step);
        self.second.prepare(step);
        let w = self.ramp.weight(step);
        self.prepared = PreparedWeight {
            time: step.time(),
            temperature: step.temperature(),
            weight: w,
            complement: 1.0 - w,
        };
    }

    /// `(1 - w) t_first + w t_second` of the laws' own tangents; on the step that activates
    /// the second law, the finite difference (the activation starts it from the first law's
    /// force, which the laws' tangents do not see).
    fn tangent(&self, kin: &Kinematics, state: &Self::State, step: &Step) -> f64 {
        if !kin.in_contact() {
            return 0.0;
        }
        if !state.active {
            if !self.ramp.started(step) {
                return self.first.tangent(kin, &state.first, step);
            }
            return self.finite_difference_tangent(kin, state, step);
        }
        let w = self.ramp.weight(step);
        let tb = self.second.tangent(kin, &state.second, step);
        if w >= 1.0 {
            return tb;
        }
        (1.0 - w) * self.first.tangent(kin, &state.first, step) + w * tb
    }

    fn state_step_limit(&self, force: &ContactForce) -> f64 {
        self.first
            .state_step_limit(force)
            .min(self.second.state_step_limit(force))
    }

    fn viscous_displacement(&self, state: &Self::State) -> f64 {
        if state.active {
            self.second.viscous_displacement(&state.second)
        } else {
            self.first.viscous_displacement(&state.first)
        }
    }

    /// The first law's before the second is active, the second law's after, each given the
    /// blended `force`: exact outside a ramp, and within one for two laws with the default
    /// (linear-spring) energy, which then is that of the blended force.
    fn stored_energy(&self, kin: &Kinematics, state: &Self::State, force: &ContactForce) -> f64 {
        if state.active {
            self.second.stored_energy(kin, &state.second, force)
        } else {
            self.first.stored_energy(kin, &state.first, force)
        }
    }

    /// The larger of the two laws' necks: the neck follows from the overlap, so it is reported
    /// before the sintering law takes over too.
    fn neck_radius(&self, kin: &Kinematics, state: &Self::State) -> f64 {
        let first = self.first.neck_radius(kin, &state.first);
        first.max(self.second.neck_radius(kin, &state.second))
    }
}

/// A [`Blend`] as serde reads and writes it: its two laws and the ramp, validated on reading.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct BlendParts<A, B> {
    first: A,
    second: B,
    ramp: Ramp,
}

#[cfg(feature = "serde")]
impl<A: ContactModel, B: ContactModel> TryFrom<BlendParts<A, B>> for Blend<A, B> {
    type Error = ParameterError;

    fn try_from(p: BlendParts<A, B>) -> Result<Self, ParameterError> {
        Self::new(p.first, p.second, p.ramp)
    }
}

#[cfg(feature = "serde")]
impl<A, B> From<Blend<A, B>> for BlendParts<A, B> {
    fn from(b: Blend<A, B>) -> Self {
        Self {
            first: b.first,
            second: b.second,
            ramp: b.ramp,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Blend, BlendState, Ramp};
    use crate::law::{ContactModel, KelvinVoigt, Sintering, Step};
    use crate::material::{KelvinVoigtParams, SinteringParams};
    use crate::{Kinematics, reference::SplitMix64};

    /// `evaluate_total` gives the bits of `evaluate`'s total and the same state on every step
    /// of a contact: before the ramp, on the step that activates the second law, along the
    /// ramp and past it.
    #[test]
    fn the_total_gives_the_bits_of_evaluate() {
        let ramp = Ramp::Time {
            start: 2e-3,
            duration: 4e-3,
        };
        let mut law = Blend::new(
            KelvinVoigt::new(KelvinVoigtParams::default()).expect("valid"),
            Sintering::new(SinteringParams::default()).expect("valid"),
            ramp,
        )
        .expect("valid ramp");
        let mut rng = SplitMix64::new(0x5eed_0002);
        for _ in 0..500 {
            let (ri, rj) = (rng.range(8e-6, 12e-6), rng.range(8e-6, 12e-6));
            let u = rng.log_uniform(1e-10, 1e-6);
            let (mut a, mut b) = (BlendState::default(), BlendState::default());
            for n in 0..10 {
                let v = rng.range(-1e-2, 1e-2);
                let kin = Kinematics::new(u * (1.0 + 0.1 * f64::from(n)), v, ri, rj, 1e-11, 2e-11);
                let step = Step::new(1e-3, 1e-3 * f64::from(n), 1673.0).expect("valid step");
                law.prepare(&step);
                let f = law.evaluate(&kin, &mut a, &step);
                let total = law.evaluate_total(&kin, &mut b, &step);
                assert_eq!(f.total.to_bits(), total.to_bits(), "step {n}, {kin:?}");
                assert_eq!(a, b, "step {n}");
            }
            assert!(a.active);
        }
        let out = Kinematics::new(-1e-9, 0.0, 1e-5, 1e-5, 1e-11, 1e-11);
        let step = Step::new(1e-3, 0.0, 1673.0).expect("valid step");
        assert_eq!(law.evaluate_total(&out, &mut BlendState::default(), &step), 0.0);
    }

    /// The weight `prepare` caches gives the bits of the weight computed per contact: a blend
    /// prepared for each step, one prepared for the first step only (a stale cache for the
    /// others) and one never prepared give the same forces and states, bit for bit, through
    /// `evaluate` and `evaluate_total`, for a ramp in time and one in temperature.
    #[test]
    fn the_prepared_weight_gives_the_bits_of_the_ramp() {
        let ramps = [
            (
                Ramp::Time {
                    start: 2e-3,
                    duration: 4e-3,
                },
                false,
            ),
            (
                Ramp::Temperature {
                    start: 1600.0,
                    span: 100.0,
                },
                true,
            ),
        ];
        for (ramp, heating) in ramps {
            let fresh = Blend::new(
                KelvinVoigt::new(KelvinVoigtParams::default()).expect("valid"),
                Sintering::new(SinteringParams::default()).expect("valid"),
                ramp,
            )
            .expect("valid ramp");
            let steps: Vec<Step> = (0..12)
                .map(|n| {
                    let t = if heating {
                        1590.0 + 10.0 * f64::from(n)
                    } else {
                        1673.0
                    };
                    Step::new(1e-3, 1e-3 * f64::from(n), t).expect("valid step")
                })
                .collect();
            let (mut each, mut stale) = (fresh, fresh);
            stale.prepare(&steps[0]);
            let mut rng = SplitMix64::new(0x5eed_0003);
            let mut mid_ramp = 0;
            for _ in 0..200 {
                let (ri, rj) = (rng.range(8e-6, 12e-6), rng.range(8e-6, 12e-6));
                let u = rng.log_uniform(1e-10, 1e-6);
                let mut states = [BlendState::default(); 6];
                for (n, step) in steps.iter().enumerate() {
                    let v = rng.range(-1e-2, 1e-2);
                    let kin = Kinematics::new(u * (1.0 + 0.1 * n as f64), v, ri, rj, 1e-11, 2e-11);
                    each.prepare(step);
                    let w = ramp.weight(step);
                    mid_ramp += usize::from(w > 0.0 && w < 1.0);
                    let [s0, s1, s2, s3, s4, s5] = &mut states;
                    let reference = fresh.evaluate(&kin, s0, step);
                    for (law, s) in [(&each, s1), (&stale, s2)] {
                        let f = law.evaluate(&kin, s, step);
                        assert_eq!(format!("{f:?}"), format!("{reference:?}"), "{step:?}");
                    }
                    let total = fresh.evaluate_total(&kin, s3, step);
                    assert_eq!(total.to_bits(), reference.total.to_bits());
                    for (law, s) in [(&each, s4), (&stale, s5)] {
                        assert_eq!(law.evaluate_total(&kin, s, step).to_bits(), total.to_bits());
                    }
                    assert!(states.iter().all(|s| *s == states[0]), "{step:?}");
                }
            }
            assert!(mid_ramp > 200, "{mid_ramp}");
        }
    }
}
