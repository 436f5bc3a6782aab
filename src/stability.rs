//! Critical time steps of the laws under the crate's particle integrators (`docs/model.md`,
//! *Time integration and stability*).
//!
//! Two limits apply to a contact: the particle integrator's on the contact's spring-dashpot
//! oscillation ([`oscillator_critical_step`]) and the law's own on its state update
//! ([`ContactModel::state_step_limit`], `2 tau` for a forward-Euler Maxwell branch). In a
//! packing the contacts of a particle act together: [`gershgorin_rates`] bounds the packing's
//! highest frequency and dashpot rate from above, [`power_rates`] estimates them from below,
//! and [`linear_system_critical_step`] turns them into the integrator's step. A scene's limit
//! is the smaller of the packing's and the contacts' own, times a safety factor.

use crate::geometry::Kinematics;
use crate::integrate::Integrator;
use crate::law::{ContactForce, ContactModel};
use thiserror::Error;

/// Largest stable step in s of `integrator` on the oscillator `m x'' = -k x - c x'` with
/// stiffness `k` (N/m), dashpot `c` (N s/m) and mass `m` (kg, the contact's `m*`).
///
/// Symplectic Euler and velocity Verlet (whose dashpot sees the half-step velocity) share the
/// amplification matrix of the central difference with a lagging damper, whose limit is
/// `(2/omega)(sqrt(1 + xi^2) - xi)`, `omega = sqrt(k/m)`, `xi = c/(2 sqrt(k m))`.
///
/// The predicted Verlet scheme has a three-dimensional amplification matrix. In the scaled
/// state `(X, V, A) = (x, dt v, dt^2 a)` one step is `X' = X + V + A/2`,
/// `A' = -W^2 X' - 2 xi W (V + A)`, `V' = V + A/2 + A'/2` with `W = omega dt`; its characteristic
/// polynomial is `l^3 + (W^2 + 3 xi W - 2) l^2 + (1 - 4 xi W) l + xi W`. The stability boundary
/// is the real root crossing `l = -1`, `W^2 + 8 xi W - 4 = 0` (checked against the spectral
/// radius for xi in [0, 2]), so the limit is `(2/omega)(sqrt(1 + 4 xi^2) - 2 xi)`: the
/// extrapolated velocity acts like twice the damping. Zero stiffness gives infinity.
///
/// ```
/// use sinterdem::integrate::Integrator;
/// use sinterdem::stability::oscillator_critical_step;
/// let dt = oscillator_critical_step(Integrator::VelocityVerlet, 4.0, 0.0, 1.0);
/// assert!((dt - 1.0).abs() < 1e-15); // 2/omega with omega = 2
/// ```
#[must_use]
pub fn oscillator_critical_step(integrator: Integrator, k: f64, c: f64, m: f64) -> f64 {
    if k.is_nan() || k <= 0.0 {
        return f64::INFINITY;
    }
    let omega = (k / m).sqrt();
    let xi = c / (2.0 * (k * m).sqrt());
    let lagging = 2.0 * ((1.0 + xi * xi).sqrt() - xi) / omega;
    match integrator {
        Integrator::SymplecticEuler | Integrator::VelocityVerlet => lagging,
        Integrator::PredictedVerlet => 2.0 * ((1.0 + 4.0 * xi * xi).sqrt() - 2.0 * xi) / omega,
    }
}

/// Largest stable step in s of the predicted Verlet integrator with a contact evaluated by
/// [`ResolvedSpringDashpot`](crate::integrate::ResolvedSpringDashpot), on an isolated contact of
/// stiffness `k` (N/m) and effective mass `m` (kg): `2/omega` whatever the damping.
///
/// There the scheme is velocity Verlet with the dashpot implicit in the end-of-step velocity;
/// in the scaled state `(X, V, A)` its characteristic polynomial is
/// `(1 + xi W) l^2 + (W^2 - 2) l + (1 - xi W)` (times `l`), `W = omega dt`: the complex pair
/// has `|l|^2 = (1 - xi W)/(1 + xi W) < 1` and a real root crosses `l = -1` at `W^2 = 4`,
/// independent of `xi`. Zero stiffness gives infinity.
///
/// ```
/// use sinterdem::stability::resolved_critical_step;
/// assert!((resolved_critical_step(4.0, 1.0) - 1.0).abs() < 1e-15);
/// ```
#[must_use]
pub fn resolved_critical_step(k: f64, m: f64) -> f64 {
    if k.is_nan() || k <= 0.0 {
        return f64::INFINITY;
    }
    2.0 / (k / m).sqrt()
}

/// Largest stable step in s of `integrator` on a mass `m` (kg) held by a rate-form spring of
/// stiffness `k` (N/m), `F_{n+1} = F_n + k v_force dt`: the Maxwell branch of
/// [`Maxwell`](crate::Maxwell) and [`Sintering`](crate::Sintering) in the limit `tau >> dt`.
///
/// Symplectic Euler and velocity Verlet hand the force evaluation the drift velocity, whose
/// increment `v_force dt` is exactly the overlap increment: the spring is the position spring,
/// `2/omega`. Predicted Verlet hands it `v_{n+1/2} + dt/2 a_n`, so the spring also integrates
/// `dt^2/2 a_n`; the characteristic polynomial of the scaled state becomes
/// `(l - 1)(2 l^2 + (3 W^2 - 4) l + 2 - W^2)` (times `l`), whose real root crosses `l = -1` at
/// `W^2 = 2`: the limit is `sqrt(2)/omega`, 29 % below the position spring's. This is the
/// elastic limit of a sintering contact under the default integrator, and
/// [`contact_critical_step`] takes it for every contact with a Maxwell branch (measured in
/// `docs/accuracy.md`). Zero stiffness gives infinity.
///
/// ```
/// use sinterdem::integrate::Integrator;
/// use sinterdem::stability::rate_spring_critical_step;
/// assert!((rate_spring_critical_step(Integrator::VelocityVerlet, 4.0, 1.0) - 1.0).abs() < 1e-15);
/// let pv = rate_spring_critical_step(Integrator::PredictedVerlet, 4.0, 1.0);
/// assert!((pv - 0.5 * 2f64.sqrt()).abs() < 1e-15);
/// ```
#[must_use]
pub fn rate_spring_critical_step(integrator: Integrator, k: f64, m: f64) -> f64 {
    if k.is_nan() || k <= 0.0 {
        return f64::INFINITY;
    }
    let omega = (k / m).sqrt();
    match integrator {
        Integrator::SymplecticEuler | Integrator::VelocityVerlet => 2.0 / omega,
        Integrator::PredictedVerlet => core::f64::consts::SQRT_2 / omega,
    }
}

/// Critical step in s of one contact: the smaller of the integrator's limit on the contact's
/// current stiffness, dashpot and `m*` (for a contact with a Maxwell branch, a finite
/// relaxation time, also the rate-form spring's limit [`rate_spring_critical_step`]), and the
/// law's own state-update limit.
#[must_use]
#[inline]
pub fn contact_critical_step<L: ContactModel>(
    law: &L,
    integrator: Integrator,
    kin: &Kinematics,
    force: &ContactForce,
) -> f64 {
    let elastic = oscillator_critical_step(
        integrator,
        force.stiffness,
        force.damping_coefficient,
        kin.effective_mass,
    );
    let elastic = if force.relaxation_time.is_finite() {
        elastic.min(rate_spring_critical_step(
            integrator,
            force.stiffness,
            kin.effective_mass,
        ))
    } else {
        elastic
    };
    elastic.min(law.state_step_limit(force))
}

/// Largest stable step in s of `integrator` on a linear system `M x'' = -K x - C x'` whose
/// mass-normalised stiffness has its eigenvalues at most `kappa` (1/s^2) and whose
/// mass-normalised dashpot has its eigenvalues at most `gamma` (1/s): the root of
/// `a kappa dt^2 + b gamma dt = 1`,
///
/// | integrator | springs | `a` | `b` |
/// |---|---|---|---|
/// | symplectic Euler, velocity Verlet | position or rate-form | 1/4 | 1/2 |
/// | predicted Verlet | position (`k u`) | 1/4 | 1 |
/// | predicted Verlet | rate-form (`F += k v_force dt`, a Maxwell branch) | 1/2 | 1 |
///
/// Each line is the boundary `l = -1` of the integrator's amplification matrix on one mode
/// `(omega^2, 2 xi omega) = (kappa, gamma)`: `(omega dt/2 + xi)^2 = 1 + xi^2` for the lagging
/// dashpot ([`oscillator_critical_step`]), `W^2 + 8 xi W = 4` for predicted Verlet's
/// extrapolated dashpot, and `W^2 + 4 xi W = 2` (`W = omega dt`) for a rate-form spring with
/// an elastic-rate dashpot under predicted Verlet, whose amplification matrix on
/// `(dt v, dt^2 a, dt^2 F_M/m)` has `det(A + 1) = 4 - 2 W^2 - 8 xi W` (its other root is the
/// neutral `l = 1` of the branch's free force; the tests check the spectral radius). The
/// left-hand side grows with both rates, so upper bounds on the two give a step that is
/// stable for every mode when the dashpot is proportional to the stiffness (one damping ratio
/// and one `m*/k_n` for all contacts); otherwise it is an estimate. With `kappa` the pair's
/// `k/m*` and `gamma` its `c/m*` it is the two-body limit.
///
/// ```
/// use sinterdem::integrate::Integrator;
/// use sinterdem::stability::{linear_system_critical_step, oscillator_critical_step};
/// let (k, c, m) = (4.0, 1.2, 1.0);
/// for integrator in Integrator::ALL {
///     let dt = linear_system_critical_step(integrator, false, k / m, c / m);
///     assert!((dt - oscillator_critical_step(integrator, k, c, m)).abs() < 1e-14);
/// }
/// // A Maxwell branch under predicted Verlet, undamped: omega dt = sqrt(2).
/// let dt = linear_system_critical_step(Integrator::PredictedVerlet, true, 4.0, 0.0);
/// assert!((dt - 0.5 * 2f64.sqrt()).abs() < 1e-15);
/// ```
#[must_use]
pub fn linear_system_critical_step(integrator: Integrator, rate_spring: bool, kappa: f64, gamma: f64) -> f64 {
    let kappa = if kappa.is_nan() { 0.0 } else { kappa.max(0.0) };
    let gamma = if gamma.is_nan() { 0.0 } else { gamma.max(0.0) };
    let (a, b) = match (integrator, rate_spring) {
        (Integrator::SymplecticEuler | Integrator::VelocityVerlet, _) => (0.25, 0.5),
        (Integrator::PredictedVerlet, false) => (0.25, 1.0),
        (Integrator::PredictedVerlet, true) => (0.5, 1.0),
    };
    let (bg, ak) = (b * gamma, a * kappa);
    // The positive root of a kappa dt^2 + b gamma dt - 1 = 0, in the form without cancellation.
    let denominator = bg + (bg * bg + 4.0 * ak).sqrt();
    if denominator > 0.0 {
        2.0 / denominator
    } else {
        f64::INFINITY
    }
}

/// One contact of a packing for [`gershgorin_rates`]: the particles it joins, its unit
/// normal, stiffness and dashpot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackingContact {
    /// First particle (index into the inverse masses).
    pub i: u32,
    /// Second particle, or [`PackingContact::WALL`] for a contact with a wall (of infinite
    /// mass).
    pub j: u32,
    /// Unit normal of the contact (either sign: only `|n_c . n_d|` enters).
    pub normal: glam::DVec3,
    /// Tangent stiffness `dF/du` in N/m ([`ContactForce::stiffness`]).
    pub stiffness: f64,
    /// Dashpot coefficient in N s/m ([`ContactForce::damping_coefficient`]).
    pub damping: f64,
}

impl PackingContact {
    /// The `j` of a particle-wall contact.
    pub const WALL: u32 = u32::MAX;
}

/// Upper bounds on the eigenvalues of a packing's mass-normalised stiffness and dashpot
/// operators ([`gershgorin_rates`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PackingRates {
    /// Bound on the largest eigenvalue of `M^-1 K`, 1/s^2: the highest angular frequency of
    /// the packing is at most its square root.
    pub stiffness: f64,
    /// Bound on the largest eigenvalue of `M^-1 C`, 1/s.
    pub damping: f64,
    /// The contact (index into the slice given) whose row set `stiffness`; `usize::MAX`
    /// without contacts.
    pub stiffest: usize,
}

/// Gershgorin bounds on the highest frequency of a packing of linear normal springs and
/// dashpots: the largest eigenvalue of the mass-normalised stiffness `M^-1 K` is at most
///
/// ```text
/// kappa = max_c [ k_c/m*_c + sum_{p = i_c, j_c} (1/m_p) sum_{d at p, d != c} sqrt(k_c k_d) |n_c . n_d| ]
/// ```
///
/// and that of `M^-1 C` likewise with the dashpots `c_c` for `k_c`. `M^-1 K` has the
/// nonzero eigenvalues of the contact-space matrix `G = k^(1/2) B M^-1 B^T k^(1/2)` (`B` the
/// contact-to-particle incidence with the normals): `G_cc = k_c/m*_c`, and two contacts
/// sharing particle `p` couple by `sqrt(k_c k_d) (n_c . n_d)/m_p`. The bound is its largest
/// absolute row sum. It is exact for a pair (`k/m*`), a wall contact (`k/m`) and a periodic
/// chain (`4 k/m`), and 1.5 times the exact `8 k/m` of a face-centred cubic lattice. A wall
/// and a particle with inverse mass 0 add nothing. `inv_mass[p]` is `1/m_p` in 1/kg.
/// Contacts naming a particle beyond `inv_mass` are ignored. Cost: one pass over the contacts
/// and one over the pairs of contacts at each particle (`Z^2/2` dot products per particle).
///
/// ```
/// use glam::DVec3;
/// use sinterdem::stability::{PackingContact, gershgorin_rates};
/// // Two spheres of 1 kg on one spring of 100 N/m: k/m* = 200 1/s^2.
/// let c = PackingContact { i: 0, j: 1, normal: DVec3::X, stiffness: 100.0, damping: 2.0 };
/// let r = gershgorin_rates(&[c], &[1.0, 1.0]);
/// assert_eq!((r.stiffness, r.damping), (200.0, 4.0));
/// ```
#[must_use]
pub fn gershgorin_rates(contacts: &[PackingContact], inv_mass: &[f64]) -> PackingRates {
    let mut scratch = GershgorinScratch::default();
    scratch.rates(contacts, inv_mass)
}

/// Estimates of the largest eigenvalues of a packing's mass-normalised stiffness `M^-1 K`
/// (1/s^2) and dashpot `M^-1 C` (1/s), by `iterations` power iterations each on
/// `M^-1/2 K M^-1/2` and `M^-1/2 C M^-1/2`, from the start vector `start` (one vector per
/// particle; any nonzero vector, the same for the same result): the Rayleigh quotients of the
/// last iterates.
///
/// A Rayleigh quotient of a symmetric positive semi-definite matrix never exceeds its largest
/// eigenvalue, so these are estimates from below, converging to the top of the spectrum as
/// the iterations grow (measured on packings in `docs/accuracy.md`: within a few per cent in
/// 24 iterations); [`gershgorin_rates`] bounds the same eigenvalues from above. Each iteration
/// is one pass over the contacts. Contacts naming a particle beyond `inv_mass` are ignored.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::stability::{PackingContact, power_rates};
/// // A pair: one mode, found at once.
/// let c = PackingContact { i: 0, j: 1, normal: DVec3::X, stiffness: 100.0, damping: 2.0 };
/// let (k, g) = power_rates(&[c], &[1.0, 1.0], &[DVec3::X, DVec3::Y], 3);
/// assert!((k - 200.0).abs() < 1e-9 && (g - 4.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn power_rates(
    contacts: &[PackingContact],
    inv_mass: &[f64],
    start: &[glam::DVec3],
    iterations: usize,
) -> (f64, f64) {
    let mut scratch = GershgorinScratch::default();
    scratch.power(contacts, inv_mass, start, iterations)
}

/// Reusable buffers of [`gershgorin_rates`] and [`power_rates`], for a caller that bounds a
/// packing often.
#[derive(Debug, Clone, Default)]
pub struct GershgorinScratch {
    offsets: Vec<u32>,
    members: Vec<u32>,
    fill: Vec<u32>,
    rows: Vec<(f64, f64)>,
    x: Vec<glam::DVec3>,
    y: Vec<glam::DVec3>,
}

impl GershgorinScratch {
    /// [`gershgorin_rates`] with these buffers.
    #[must_use]
    pub fn rates(&mut self, contacts: &[PackingContact], inv_mass: &[f64]) -> PackingRates {
        let n = inv_mass.len();
        let mass_of = |p: u32| inv_mass.get(p as usize).copied();
        // Contacts at each particle (compressed rows).
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        for c in contacts {
            for p in [c.i, c.j] {
                if (p as usize) < n {
                    self.offsets[p as usize + 1] += 1;
                }
            }
        }
        for p in 0..n {
            self.offsets[p + 1] += self.offsets[p];
        }
        self.members.clear();
        self.members.resize(self.offsets[n] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.offsets[..n]);
        for (k, c) in contacts.iter().enumerate() {
            for p in [c.i, c.j] {
                if (p as usize) < n {
                    let slot = &mut self.fill[p as usize];
                    self.members[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
        // Diagonals.
        self.rows.clear();
        self.rows.extend(contacts.iter().map(|c| {
            let w = mass_of(c.i).unwrap_or(0.0) + mass_of(c.j).unwrap_or(0.0);
            (c.stiffness * w, c.damping * w)
        }));
        // Couplings through each shared particle.
        for (p, &w) in inv_mass.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            let at = &self.members[self.offsets[p] as usize..self.offsets[p + 1] as usize];
            for (a, &c) in at.iter().enumerate() {
                let cc = &contacts[c as usize];
                for &d in &at[a + 1..] {
                    let cd = &contacts[d as usize];
                    let cos = cc.normal.dot(cd.normal).abs();
                    let k = w * cos * (cc.stiffness * cd.stiffness).sqrt();
                    let g = w * cos * (cc.damping * cd.damping).sqrt();
                    let (rc, rd) = (self.rows[c as usize], self.rows[d as usize]);
                    self.rows[c as usize] = (rc.0 + k, rc.1 + g);
                    self.rows[d as usize] = (rd.0 + k, rd.1 + g);
                }
            }
        }
        let mut out = PackingRates {
            stiffness: 0.0,
            damping: 0.0,
            stiffest: usize::MAX,
        };
        for (k, &(s, d)) in self.rows.iter().enumerate() {
            if s > out.stiffness {
                out.stiffness = s;
                out.stiffest = k;
            }
            out.damping = out.damping.max(d);
        }
        out
    }

    /// [`power_rates`] with these buffers.
    #[must_use]
    pub fn power(
        &mut self,
        contacts: &[PackingContact],
        inv_mass: &[f64],
        start: &[glam::DVec3],
        iterations: usize,
    ) -> (f64, f64) {
        let n = inv_mass.len().min(start.len());
        let root: Vec<f64> = inv_mass[..n].iter().map(|w| w.max(0.0).sqrt()).collect();
        let top =
            |coef: &dyn Fn(&PackingContact) -> f64, x: &mut Vec<glam::DVec3>, y: &mut Vec<glam::DVec3>| {
                x.clear();
                x.extend_from_slice(&start[..n]);
                let mut quotient = 0.0;
                for _ in 0..iterations.max(1) {
                    let norm: f64 = x.iter().map(|v| v.length_squared()).sum::<f64>().sqrt();
                    if !(norm > 0.0 && norm.is_finite()) {
                        return 0.0;
                    }
                    for v in x.iter_mut() {
                        *v /= norm;
                    }
                    // y = M^-1/2 A M^-1/2 x, A the contacts' sum of coef n n^T on (x_i - x_j).
                    y.clear();
                    y.resize(n, glam::DVec3::ZERO);
                    for c in contacts {
                        let (i, j) = (c.i as usize, c.j as usize);
                        if i >= n || (c.j != PackingContact::WALL && j >= n) {
                            continue;
                        }
                        let uj = if c.j == PackingContact::WALL {
                            0.0
                        } else {
                            root[j] * c.normal.dot(x[j])
                        };
                        let s = coef(c) * (root[i] * c.normal.dot(x[i]) - uj);
                        y[i] += (s * root[i]) * c.normal;
                        if c.j != PackingContact::WALL {
                            y[j] -= (s * root[j]) * c.normal;
                        }
                    }
                    quotient = x.iter().zip(y.iter()).map(|(a, b)| a.dot(*b)).sum::<f64>();
                    core::mem::swap(x, y);
                }
                quotient.max(0.0)
            };
        let (mut x, mut y) = (core::mem::take(&mut self.x), core::mem::take(&mut self.y));
        let kappa = top(&|c| c.stiffness, &mut x, &mut y);
        let gamma = if contacts.iter().any(|c| c.damping != 0.0) {
            top(&|c| c.damping, &mut x, &mut y)
        } else {
            0.0
        };
        (self.x, self.y) = (x, y);
        (kappa, gamma)
    }
}

/// What made a run count as unstable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symptom {
    /// A force, position or state became NaN or infinite.
    NonFinite,
    /// The overlap grew beyond the smaller radius.
    Overlap,
    /// The force grew by more than [`Monitor::GROWTH`] within [`Monitor::WINDOW`] steps.
    ForceGrowth,
}

impl core::fmt::Display for Symptom {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a non-finite force or position",
            Self::Overlap => "an overlap beyond the smaller radius",
            Self::ForceGrowth => "a force growing by orders of magnitude within a few steps",
        })
    }
}

/// A run that blew up: which contact, which law, when, with what step, and a step that would
/// have been stable.
///
/// Its message suggests `stable_dt` only when that is finite and smaller than the step that
/// failed: otherwise a smaller step is not known to help, and the message says to look at the
/// inputs instead (a wall driven through a sphere, spheres placed inside one another).
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "{} ({law}) went unstable at t = {time:.6e} s with dt = {dt:.6e} s ({symptom}); {}",
    self.which(),
    self.hint()
)]
pub struct Instability {
    /// Index of the contact in the caller's contact list (0 for a particle pair; the index in
    /// the neighbour list's pairs for the solver), or the particle's index for a wall contact.
    pub contact: usize,
    /// The wall's index for a particle-wall contact, `None` for a particle pair.
    pub wall: Option<usize>,
    /// [`ContactModel::name`] of the law.
    pub law: &'static str,
    /// Time in s of the step that failed.
    pub time: f64,
    /// The time step in s that was used.
    pub dt: f64,
    /// The critical step in s of the contact at its last sound state (the smaller of the
    /// integrator's and the law's limits) or, where smaller, the packing's
    /// ([`PackingBound`](crate::solver::PackingBound)), without a safety factor.
    pub stable_dt: f64,
    /// What was seen.
    pub symptom: Symptom,
}

impl Instability {
    /// The step to suggest: `stable_dt` if it is finite, positive and below the failed `dt`.
    #[must_use]
    pub fn suggested_step(&self) -> Option<f64> {
        (self.stable_dt.is_finite() && self.stable_dt > 0.0 && self.stable_dt < self.dt)
            .then_some(self.stable_dt)
    }

    fn hint(&self) -> String {
        match self.suggested_step() {
            Some(dt) => format!("a stable time step for it is {dt:.6e} s"),
            None => format!(
                "the step was within the contact's stable limit ({:.6e} s), so a smaller step is not \
                 known to help: check the inputs (spheres placed inside one another, a wall driven \
                 through a sphere, a load or speed too large for the stiffness)",
                self.stable_dt
            ),
        }
    }

    /// "contact 12" or "the contact of particle 7 with wall 2".
    fn which(&self) -> String {
        match self.wall {
            None => format!("contact {}", self.contact),
            Some(w) => format!("the contact of particle {} with wall {w}", self.contact),
        }
    }
}

/// Watches one contact's force for the signs of a blow-up.
///
/// Cheap enough for every step: a few comparisons and a short ring of past force magnitudes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monitor {
    recent: [f64; Self::WINDOW],
    next: usize,
    floor: f64,
}

impl Monitor {
    /// Steps over which growth is measured.
    pub const WINDOW: usize = 4;
    /// Factor of force growth within [`Monitor::WINDOW`] steps that counts as a blow-up.
    pub const GROWTH: f64 = 1.0e3;

    /// A monitor whose growth test ignores forces below `floor` (N): the scale of the scene's
    /// forces (a load, a driving force, `k_n` times a typical overlap), so that a contact
    /// starting from zero force is not mistaken for a blow-up.
    #[must_use]
    pub fn new(floor: f64) -> Self {
        Self {
            recent: [0.0; Self::WINDOW],
            next: 0,
            floor: floor.abs(),
        }
    }

    /// Checks the force `total` (N) and overlap `overlap` (m) of a contact whose smaller radius
    /// is `min_radius` (m), then remembers the force. The growth test compares `|total|` with
    /// the larger of the floor and the force [`Monitor::WINDOW`] steps back.
    ///
    /// # Errors
    /// The [`Symptom`] seen.
    pub fn check(&mut self, total: f64, overlap: f64, min_radius: f64) -> Result<(), Symptom> {
        if !total.is_finite() || !overlap.is_finite() {
            return Err(Symptom::NonFinite);
        }
        if overlap > min_radius {
            return Err(Symptom::Overlap);
        }
        // Against the force WINDOW steps back (the slot about to be overwritten), not the
        // largest recent one: a force growing by a factor 9 per step (forward-Euler Maxwell at
        // dt = 10 tau) never grows 1000-fold over the largest of its last four values, but
        // does over the oldest of them.
        let reference = self.floor.max(self.recent[self.next]);
        if total.abs() > Self::GROWTH * reference {
            return Err(Symptom::ForceGrowth);
        }
        self.recent[self.next] = total.abs();
        self.next = (self.next + 1) % Self::WINDOW;
        Ok(())
    }
}

/// A slow blow-up: the energy ledger's balance drifted beyond its limit.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "the energy balance drifted by {drift:.3e} of the run's energy scale (limit {limit:.3e}) \
     by t = {time:.6e} s with dt = {dt:.6e} s: a slow blow-up or a step too large for the \
     books; a step that would hold the drift to a tenth of the limit is about {hold_dt:.6e} s"
)]
pub struct EnergyDrift {
    /// `|balance - balance at the start|` over the energy scale of the run.
    pub drift: f64,
    /// The limit it passed.
    pub limit: f64,
    /// Time in s of the step that passed it.
    pub time: f64,
    /// The time step in s that was used.
    pub dt: f64,
    /// `dt (limit / (10 drift))^(1/2)` s: the books are second order in the step
    /// (`docs/model.md`, section 5), so at this step the same run would have drifted a tenth
    /// of the limit by now (the drift is checked every step, so `drift` is just past `limit`).
    pub hold_dt: f64,
}

/// Watches the energy ledger's balance for a slow blow-up: a growth too slow for the force
/// [`Monitor`] (a mode amplified by a few per cent per step, an artificial energy source).
///
/// The drift is `|balance - balance at the first check|` over the run's energy scale, the
/// largest `kinetic + stored + |potential change| + |work| + dissipated` seen. The books are
/// second order in `omega dt` under every integrator (`0.2` to `0.4 (omega dt)^2` of a damped
/// collision's energy per collision; a servo under symplectic Euler adds a first-order part,
/// `docs/model.md` section 5.1), so a sound damped collision at the automatic step drifts
/// 0.01 to 0.21 of its energy, below [`DriftMonitor::DEFAULT_LIMIT`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DriftMonitor {
    limit: f64,
    start: Option<(f64, f64)>,
    scale: f64,
    checks: u64,
}

impl DriftMonitor {
    /// The default limit, 0.9: energy from nowhere nine times the books' scale. A drift
    /// relative to the largest energy seen stays below 1 however large the gain, so the limit
    /// must be below 1; a blow-up's energy grows geometrically and passes 0.9 within a few of
    /// its growth times. Measured on the shipped scenes (`examples/scenes`), the largest drift
    /// is between 0.45 and 0.5, in `hot_pressing` during its blend ramp (a
    /// [`Blend`](crate::Blend) ramp mixes two laws in time and books no energy for it), below
    /// 0.15 in `free_sintering` and below 0.02 in `die_compaction`; a sound damped collision
    /// at the automatic step drifts 0.01 to 0.21.
    pub const DEFAULT_LIMIT: f64 = 0.9;

    /// Checks before the monitor can stop a run. A run starting from rest (a wall driven
    /// into a packing, a load ramped up) has a vanishing energy scale at first, and the books'
    /// second-order error of a contact beginning inside a step is then of the scale's order;
    /// by this many steps later the scale has grown a thousandfold past it.
    pub const WARM_UP: u64 = 100;

    /// A monitor stopping at a drift of `limit` (a fraction of the energy scale).
    #[must_use]
    pub fn new(limit: f64) -> Self {
        Self {
            limit,
            start: None,
            scale: 0.0,
            checks: 0,
        }
    }

    /// Checks the books after a step: `balance` (J) the ledger's balance, `magnitude` (J) the
    /// energies held and moved (kinetic + stored + |work| + dissipated), `potential` (J) the
    /// potential energy (its change from the first check counts in the scale).
    ///
    /// # Errors
    /// The relative drift, when it exceeds the limit.
    pub fn check(&mut self, balance: f64, magnitude: f64, potential: f64) -> Result<(), f64> {
        let (b0, p0) = *self.start.get_or_insert((balance, potential));
        self.scale = self.scale.max(magnitude + (potential - p0).abs());
        // What round-off alone leaves in a sum of terms this large is not a drift.
        let noise = 1e3 * f64::EPSILON * (b0.abs() + balance.abs() + potential.abs() + p0.abs() + magnitude);
        let drift = ((balance - b0).abs() - noise).max(0.0) / self.scale;
        self.checks += 1;
        // A scale of 0 (nothing moving yet) gives NaN: not a drift.
        if drift > self.limit && self.checks > Self::WARM_UP {
            Err(drift)
        } else {
            Ok(())
        }
    }

    /// The [`EnergyDrift`] for a drift `drift` seen at `time` with step `dt`.
    #[must_use]
    pub fn error(&self, drift: f64, time: f64, dt: f64) -> EnergyDrift {
        EnergyDrift {
            drift,
            limit: self.limit,
            time,
            dt,
            hold_dt: dt * (0.1 * self.limit / drift).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the linear oscillator `x'' = -omega^2 x - 2 xi omega x'` (omega = 1) with the
    /// integrator for `n` steps and returns the largest |x| seen.
    fn run(integrator: Integrator, xi: f64, dt: f64, n: usize) -> f64 {
        let (mut x, mut v, mut f, mut vf) = ([1.0], [0.0], [-1.0], [0.0]);
        let mut peak: f64 = 0.0;
        for _ in 0..n {
            integrator.begin_step(dt, &mut x, &mut v, &f, &[1.0], &mut vf);
            f = [-x[0] - 2.0 * xi * vf[0]];
            integrator.end_step(dt, &mut v, &f, &[1.0]);
            peak = peak.max(x[0].abs());
        }
        peak
    }

    #[test]
    fn monitor_catches_steady_geometric_growth() {
        // A ninefold growth per step with alternating sign: 9^4 > 1000 within the window.
        let mut m = Monitor::new(1.0);
        let mut f = 1.0;
        let mut caught = None;
        for step in 0..10 {
            if let Err(s) = m.check(f, 1e-9, 1.0) {
                caught = Some((step, s));
                break;
            }
            f *= -9.0;
        }
        assert_eq!(caught, Some((4, Symptom::ForceGrowth)));
        // A bounded oscillation at the floor's scale is never flagged.
        let mut m = Monitor::new(1.0);
        for step in 0..1000 {
            let f = 5.0 * (0.3 * step as f64).sin();
            assert!(m.check(f, 1e-9, 1.0).is_ok());
        }
    }

    #[test]
    fn predicted_limits_bracket_the_blow_up() {
        for integrator in Integrator::ALL {
            for xi in [0.0, 0.2, 0.7] {
                let dt = oscillator_critical_step(integrator, 1.0, 2.0 * xi, 1.0);
                // Bounded (growth below 10x over 4000 steps) just below, divergent (1e3x) just above.
                assert!(
                    run(integrator, xi, 0.98 * dt, 4000) < 10.0,
                    "{integrator:?} xi {xi} dt {dt}"
                );
                assert!(
                    run(integrator, xi, 1.02 * dt, 4000) > 1e3,
                    "{integrator:?} xi {xi} dt {dt}"
                );
            }
        }
    }
}
