//! Particle integrators, generic over the caller's storage.
//!
//! A step is split around the force evaluation, as in LAMMPS' `initial_integrate` /
//! `final_integrate`, so any pair loop fits in between:
//!
//! ```text
//! integrator.begin_step(dt, x, v, f, inv_mass, v_force);   // move the particles
//! f = forces(x, v_force);                                  // the caller's pair loop
//! integrator.end_step(dt, v, f, inv_mass);                 // finish the velocities
//! ```
//!
//! `v_force` is the velocity the pair loop must use for velocity-dependent forces (dashpots,
//! the Maxwell rate); the schemes differ exactly there. The slice forms suit parallel arrays;
//! a code that keeps its particles as structs calls the per-particle forms
//! [`Integrator::begin_particle`] and [`Integrator::end_particle`] (the slice forms call them,
//! so both give the same bits). The vector type is generic: `f64` for
//! one-dimensional problems such as a particle pair, `glam::DVec3` for packings. An inverse
//! mass of 0 holds a particle fixed. Only translational degrees of freedom exist.

use core::ops::{Add, Mul};

/// A vector the integrators can move: `f64` or `glam::DVec3`.
pub trait Vector: Copy + Add<Output = Self> + Mul<f64, Output = Self> {}
impl<T: Copy + Add<Output = T> + Mul<f64, Output = T>> Vector for T {}

/// The particle integrators of the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Integrator {
    /// Symplectic (semi-implicit) Euler: `v_{n+1} = v_n + dt a_n`, `x_{n+1} = x_n + dt v_{n+1}`;
    /// forces then see `(x_{n+1}, v_{n+1})`. First order.
    SymplecticEuler,
    /// Velocity Verlet in LAMMPS' ordering (`fix nve`): half kick, drift, forces from the
    /// half-step velocity `v_{n+1/2}`, half kick. Second order for position-only forces, first
    /// order once a dashpot sees the lagging velocity.
    VelocityVerlet,
    /// Velocity Verlet whose forces see the second-order velocity estimate
    /// `v_{n+1} ~ v_{n+1/2} + dt/2 a_n` instead of `v_{n+1/2}`. Same cost, second order with
    /// dashpots. The default.
    #[default]
    PredictedVerlet,
}

impl Integrator {
    /// Every integrator, for sweeps.
    pub const ALL: [Self; 3] = [Self::SymplecticEuler, Self::VelocityVerlet, Self::PredictedVerlet];

    /// The name used on command lines and in configs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::SymplecticEuler => "symplectic-euler",
            Self::VelocityVerlet => "velocity-verlet",
            Self::PredictedVerlet => "predicted-verlet",
        }
    }

    /// The integrator called `name` (see [`Integrator::name`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Moves positions `x` and velocities `v` with the forces `f` of the previous evaluation
    /// and writes into `v_force` the velocity the next force evaluation must use: the slice
    /// form of [`begin_particle`](Self::begin_particle), for structure-of-arrays storage.
    ///
    /// All slices have the same length; `inv_mass` holds `1/m` (0 for a fixed particle).
    ///
    /// ```
    /// use sinterdem::integrate::Integrator;
    /// // A free particle under constant force 2 N, mass 1 kg, from rest.
    /// let (mut x, mut v, mut f, mut vf) = ([0.0], [0.0], [2.0], [0.0]);
    /// let dt = 0.1;
    /// for _ in 0..10 {
    ///     Integrator::VelocityVerlet.begin_step(dt, &mut x, &mut v, &f, &[1.0], &mut vf);
    ///     f = [2.0];
    ///     Integrator::VelocityVerlet.end_step(dt, &mut v, &f, &[1.0]);
    /// }
    /// assert!((x[0] - 1.0).abs() < 1e-12); // x = t^2 exactly
    /// assert!((v[0] - 2.0).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn begin_step<T: Vector>(
        self,
        dt: f64,
        x: &mut [T],
        v: &mut [T],
        f: &[T],
        inv_mass: &[f64],
        v_force: &mut [T],
    ) {
        let n = x.len();
        let (v, f, inv_mass, v_force) = (&mut v[..n], &f[..n], &inv_mass[..n], &mut v_force[..n]);
        for i in 0..n {
            v_force[i] = self.begin_particle(dt, &mut x[i], &mut v[i], f[i], inv_mass[i]);
        }
    }

    /// Finishes the step with the new forces `f`: the slice form of
    /// [`end_particle`](Self::end_particle).
    #[inline]
    pub fn end_step<T: Vector>(self, dt: f64, v: &mut [T], f: &[T], inv_mass: &[f64]) {
        if self == Self::SymplecticEuler {
            return;
        }
        let n = v.len();
        let (f, inv_mass) = (&f[..n], &inv_mass[..n]);
        for i in 0..n {
            self.end_particle(dt, &mut v[i], f[i], inv_mass[i]);
        }
    }

    /// The first half of a step of `dt` (s) for one particle, for a caller that keeps its
    /// particles as structs: moves its position `x` (m) and velocity `v` (m/s) with the force
    /// `f` (N) of the previous evaluation and its inverse mass `inv_mass` (1/kg, 0 for a fixed
    /// particle), and returns the velocity (m/s) the next force evaluation must use for it.
    /// Every scheme's equations live here; [`begin_step`](Self::begin_step) calls this per
    /// particle, so both forms give the same bits.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::integrate::Integrator;
    /// struct Grain { x: DVec3, v: DVec3, f: DVec3, v_force: DVec3, inv_mass: f64 }
    /// let mut grains = vec![Grain { x: DVec3::ZERO, v: DVec3::ZERO, f: DVec3::X, v_force: DVec3::ZERO, inv_mass: 0.5 }];
    /// let (scheme, dt) = (Integrator::PredictedVerlet, 1e-3);
    /// for _ in 0..1000 {
    ///     for g in &mut grains {
    ///         g.v_force = scheme.begin_particle(dt, &mut g.x, &mut g.v, g.f, g.inv_mass);
    ///     }
    ///     // ... the caller's pair loop sets g.f from g.x and g.v_force (constant here) ...
    ///     for g in &mut grains {
    ///         scheme.end_particle(dt, &mut g.v, g.f, g.inv_mass);
    ///     }
    /// }
    /// // a = 0.5 m/s^2 for 1 s: v = 0.5 m/s, x = 0.25 m.
    /// assert!((grains[0].v.x - 0.5).abs() < 1e-12 && (grains[0].x.x - 0.25).abs() < 1e-12);
    /// ```
    #[must_use]
    #[inline]
    pub fn begin_particle<T: Vector>(self, dt: f64, x: &mut T, v: &mut T, f: T, inv_mass: f64) -> T {
        match self {
            Self::SymplecticEuler => {
                *v = *v + f * (dt * inv_mass);
                *x = *x + *v * dt;
                *v
            }
            Self::VelocityVerlet => {
                *v = *v + f * (0.5 * dt * inv_mass);
                *x = *x + *v * dt;
                *v
            }
            Self::PredictedVerlet => {
                let kick = f * (0.5 * dt * inv_mass);
                *v = *v + kick;
                *x = *x + *v * dt;
                *v + kick
            }
        }
    }

    /// The second half of a step of `dt` (s) for one particle: finishes its velocity `v`
    /// (m/s) with the new force `f` (N) and its inverse mass `inv_mass` (1/kg). Nothing for
    /// [`SymplecticEuler`](Self::SymplecticEuler). See
    /// [`begin_particle`](Self::begin_particle).
    #[inline]
    pub fn end_particle<T: Vector>(self, dt: f64, v: &mut T, f: T, inv_mass: f64) {
        match self {
            Self::SymplecticEuler => {}
            Self::VelocityVerlet | Self::PredictedVerlet => *v = *v + f * (0.5 * dt * inv_mass),
        }
    }
}

/// A linear spring-dashpot contact (the [`KelvinVoigt`](crate::KelvinVoigt) law) evaluated
/// for the [`Integrator::PredictedVerlet`] scheme with two treatments that keep it accurate to
/// second order where the plain law evaluation is not:
///
/// 1. **Contact onset and end inside a step.** The force a Verlet kick needs at `t_{n+1}` is
///    the mean of the force over the step-centred window `[t_{n+1} - dt/2, t_{n+1} + dt/2]`
///    (the kicks `v_{n+1/2} -> v_{n+3/2}` integrate it exactly). Where the contact begins or
///    ends inside that window, or the no-tension clip switches on inside it, the point value
///    `k u + c v` is replaced by that mean along the straight path `u + v s`: the fraction of
///    the window in contact (and unclipped) times the force at the middle of that part. Away
///    from the edges (`|u| >= |v| dt/2`, clip inactive) the mean is the point value, so the
///    law is unchanged there. The dashpot force jumps by `c v` at onset (and, unclipped, at
///    the end); without this a first-order error of `+-gamma dt/2` in the restitution is
///    left that depends on where in the step the contact began.
/// 2. **Own dashpot implicit.** The dashpot sees the end-of-step relative velocity with this
///    contact's own force change solved for, `v_end = v_force - dt/2 (F_{n+1} - F_n)/m*`
///    (`v_force` the predicted velocity, which holds the forces of step `n`): in the bulk
///    `F_{n+1} = (k u + c v_force + g F_n)/(1 + g)`, `g = c dt/(2 m*)`. For an isolated pair
///    this is exactly the velocity Verlet scheme with an implicit dashpot, whose critical step
///    `2/omega` does not shrink with damping
///    ([`resolved_critical_step`](crate::stability::resolved_critical_step)); the forces of
///    other contacts enter through the prediction as in plain predicted Verlet.
///
/// The caller keeps one number per contact, the force this function returned at the previous
/// step (0 for a new contact), and must evaluate every pair whose overlap exceeds
/// `-`[`reach`](Self::reach), not only the touching ones: the window of a contact that begins
/// in the next half step already holds force. Forces in N, compression-positive; `u` the
/// overlap (m), `v` the approach-positive normal velocity (m/s).
///
/// Measured on the two-sphere collision of the LAMMPS reference deck (`docs/accuracy.md`): the
/// restitution error at `dt = t_c/74` (mean over 4096 onset phases) falls from -0.377 % (velocity
/// Verlet, LAMMPS ordering) and -0.082 % (predicted Verlet) to +0.015 % (+0.007 % with the
/// clip), second order, and the worst onset phase from 1.1 % to 0.024 %.
///
/// ```
/// use sinterdem::integrate::ResolvedSpringDashpot;
/// let c = ResolvedSpringDashpot { stiffness: 1e4, damping: 0.1, effective_mass: 5e-6, no_tension: true };
/// let dt = 1e-6;
/// // Deep in contact, first step (no previous force): k u + c v with the dashpot implicit.
/// let f = c.force(1e-5, 0.1, 0.0, dt);
/// let g = 0.1 * dt / (2.0 * 5e-6);
/// assert!((f - (1e4 * 1e-5 + 0.1 * 0.1) / (1.0 + g)).abs() < 1e-15);
/// // Approaching, a quarter step before touching: a quarter of the window is in contact.
/// let f = c.force(-0.25 * 0.1 * dt, 0.1, 0.0, dt);
/// assert!(f > 0.0 && f < 0.3 * 0.1 * 0.1);
/// // Out of reach: no force.
/// assert_eq!(c.force(-0.6 * 0.1 * dt, 0.1, 0.0, dt), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedSpringDashpot {
    /// Spring `k_n` in N/m.
    pub stiffness: f64,
    /// Dashpot `c_n` in N s/m.
    pub damping: f64,
    /// Effective mass `m*` of the contact in kg.
    pub effective_mass: f64,
    /// No tension: `F = max(0, k u + c v)` (the default of the Kelvin-Voigt law).
    pub no_tension: bool,
}

impl ResolvedSpringDashpot {
    /// The contact `kin` under the Kelvin-Voigt law `law` (its `k_n`, `c_n`, clip and `m*`).
    #[must_use]
    #[inline]
    pub fn new(law: &crate::KelvinVoigt, kin: &crate::Kinematics) -> Self {
        let (stiffness, damping) = law.coefficients(kin);
        Self {
            stiffness,
            damping,
            effective_mass: kin.effective_mass,
            no_tension: law.params().no_tension,
        }
    }

    /// How far (m) outside contact a pair approaching or leaving at `v` (m/s) still holds
    /// force in a step of `dt` (s): `|v| dt/2`. Pairs with overlap `<= -reach` have none.
    #[must_use]
    #[inline]
    pub fn reach(v: f64, dt: f64) -> f64 {
        0.5 * v.abs() * dt
    }

    /// The contact prepared for steps of `dt` (s): the coefficients of the implicit dashpot
    /// (one division) computed once. A caller whose contact keeps its `k_n`, `c_n`, `m*` and
    /// step can keep this per contact instead of calling [`force`](Self::force), which
    /// prepares anew on every call; the forces are the same to the bit.
    #[must_use]
    #[inline]
    pub fn prepare(&self, dt: f64) -> PreparedSpringDashpot {
        let (k, c, m) = (self.stiffness, self.damping, self.effective_mass);
        let h = 0.5 * dt;
        // In momentum units (times m*), so that the bulk costs one division: m v_end = p0 - h F,
        // where p0 = m v_force + h F_n is the prediction without this contact's own force, and
        // in the bulk F = (k u m + c p0)/(m + c h).
        let inv = 1.0 / (m + c * h);
        PreparedSpringDashpot {
            contact: *self,
            dt,
            a_u: k * m * inv,
            a_v: c * m * inv,
            a_p: c * h * inv,
        }
    }

    /// The force in N at the end of a step of `dt` (s): overlap `overlap` (m) at the end of
    /// the step, `v_force` (m/s) the approach-positive normal velocity from the predicted
    /// Verlet integrator's `v_force`, `previous` (N) what this function returned for the
    /// contact at the previous step (0 for a new contact). Same as
    /// [`prepare`](Self::prepare)`(dt).force(overlap, v_force, previous)`.
    #[must_use]
    #[inline]
    pub fn force(&self, overlap: f64, v_force: f64, previous: f64, dt: f64) -> f64 {
        self.prepare(dt).force(overlap, v_force, previous)
    }
}

/// A [`ResolvedSpringDashpot`] prepared for one step size by
/// [`ResolvedSpringDashpot::prepare`]: its forces without the per-call division.
///
/// ```
/// use sinterdem::integrate::ResolvedSpringDashpot;
/// let c = ResolvedSpringDashpot { stiffness: 1e4, damping: 0.1, effective_mass: 5e-6, no_tension: true };
/// let (dt, p) = (1e-6, c.prepare(1e-6));
/// for (u, v, previous) in [(1e-5, 0.1, 0.0), (-0.25e-7, 0.1, 0.0), (2e-8, -0.1, 0.3)] {
///     assert_eq!(p.force(u, v, previous).to_bits(), c.force(u, v, previous, dt).to_bits());
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedSpringDashpot {
    contact: ResolvedSpringDashpot,
    dt: f64,
    /// The bulk force `a_u u + a_v v_force + a_p F_n`.
    a_u: f64,
    a_v: f64,
    a_p: f64,
}

impl PreparedSpringDashpot {
    /// Fixed-point iterations used where the window is only partly in contact.
    const EDGE_ITERATIONS: usize = 1;

    /// The contact this was prepared from.
    #[must_use]
    #[inline]
    pub fn contact(&self) -> ResolvedSpringDashpot {
        self.contact
    }

    /// The step size (s) this was prepared for.
    #[must_use]
    #[inline]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Mean force over the window `[-dt/2, dt/2]` along `u + v s` at dashpot velocity `v`.
    #[inline]
    fn window_mean(&self, u: f64, v: f64, dt: f64) -> f64 {
        let c = &self.contact;
        let (k, c, no_tension) = (c.stiffness, c.damping, c.no_tension);
        let h = 0.5 * dt;
        if v == 0.0 {
            let g0 = k * u;
            return if u > 0.0 && (g0 > 0.0 || !no_tension) {
                g0
            } else {
                0.0
            };
        }
        // In contact for s on the approaching side of s_u = -u/v; unclipped on the same side
        // of s_g = -(k u + c v)/(k v) = s_u - c/k.
        let s_u = -u / v;
        let (mut lo, mut hi) = (-h, h);
        if v > 0.0 {
            lo = lo.max(s_u);
            if no_tension {
                lo = lo.max(s_u - c / k);
            }
        } else {
            hi = hi.min(s_u);
            if no_tension {
                hi = hi.min(s_u - c / k);
            }
        }
        if hi <= lo {
            return 0.0;
        }
        (hi - lo) * (k * u + c * v + k * v * 0.5 * (lo + hi)) / dt
    }

    /// The force in N at the end of a step: as [`ResolvedSpringDashpot::force`] with the `dt`
    /// this was prepared for.
    #[must_use]
    #[inline]
    pub fn force(&self, overlap: f64, v_force: f64, previous: f64) -> f64 {
        let ResolvedSpringDashpot {
            stiffness: k,
            damping: c,
            effective_mass: m,
            no_tension,
        } = self.contact;
        let dt = self.dt;
        let h = 0.5 * dt;
        let p0 = m * v_force + h * previous;
        let mut f = self.a_u * overlap + (self.a_v * v_force + self.a_p * previous);
        if no_tension {
            f = f.max(0.0);
        }
        // The bulk: the window in contact (u >= |v_end| dt/2) and, clipped, unclipped over it
        // (k u + c v_end - k |v_end| dt/2 > 0, which times m* is F m* > k m* |v_end| dt/2).
        let reach = (p0 - h * f).abs() * h;
        if overlap * m >= reach && (!no_tension || f * m > k * reach) {
            return f;
        }
        if overlap * m + p0.abs() * h <= 0.0 {
            // Out of reach with zero force, and any force would only shorten the reach.
            return 0.0;
        }
        if no_tension && k * overlap * m + c * p0 + k * p0.abs() * h <= 0.0 {
            // Clipped over the whole window at zero force (and a force would not unclip it).
            return 0.0;
        }
        let h_m = h / m;
        let v0 = p0 * (1.0 / m);
        for _ in 0..Self::EDGE_ITERATIONS {
            f = self.window_mean(overlap, v0 - h_m * f, dt);
        }
        f
    }
}
