//! The automatic step's packing bound: the packing's highest frequency and dashpot rate,
//! estimated by power iterations ([`power_rates`](crate::stability::power_rates)) and bounded
//! by Gershgorin ([`gershgorin_rates`](crate::stability::gershgorin_rates)), under the
//! solver's integrator ([`linear_system_critical_step`]), refreshed in a pass of its own so
//! that the pair loop stays as it is.
//!
//! The pass walks the listed pairs and the wall contacts, asks the law for each touching
//! contact's stiffness, dashpot and relaxation time by evaluating it once more on a copy of
//! its state (the same kinematics and step as the force loop, so the same coefficients), and
//! bounds the packing. It runs after the force evaluation every [`STEP_BOUND_INTERVAL`]
//! steps; in between the last bound is used (contacts that form in between are covered by
//! the safety factor and the per-contact limits the force loop computes every step). With a
//! fixed step it runs once, when the bound is first asked for. Its buffers live for the pass
//! only.

use super::Solver;
use crate::geometry::{Kinematics, sphere_wall};
use crate::law::{ContactModel, Step};
use crate::stability::{GershgorinScratch, PackingContact, PackingRates, linear_system_critical_step};

/// Steps between two refreshes of the [`PackingBound`] of an automatic step: its pass costs
/// about as much as a few steps, so a refresh every step would double the run.
pub const STEP_BOUND_INTERVAL: u64 = 256;

/// Power iterations of each refresh, on the stiffness and on the dashpots.
pub const POWER_ITERATIONS: usize = 20;

/// The packing's critical step as the automatic step last computed it
/// ([`Solver::packing_bound`]).
///
/// `dt` is [`linear_system_critical_step`] of the solver's integrator on the power-iteration
/// estimates of the packing's largest rates (`estimate`), with the rate-form spring's
/// condition where some contact has a Maxwell branch (a finite relaxation time). The
/// estimates are from below (within 5 % on the lattices of the tests), the Gershgorin
/// `rates` from above (1.5 times the top of an FCC lattice); the safety factor covers the
/// estimates' shortfall and the contacts that form before the next refresh. With dashpots the
/// condition on the two largest rates is conservative (measured on an FCC packing: stable to
/// 1.3-1.6 times `dt`, `docs/accuracy.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PackingBound {
    /// Largest stable step of the packing in s (infinite without contacts).
    pub dt: f64,
    /// The Gershgorin bounds on the packing's rates (upper bounds).
    pub rates: PackingRates,
    /// The power-iteration estimates of the largest eigenvalues of `M^-1 K` (1/s^2) and
    /// `M^-1 C` (1/s) that `dt` is computed from (from below, within a few per cent).
    pub estimate: (f64, f64),
    /// Whether some contact had a Maxwell branch (the rate-form spring's condition applies).
    pub rate_spring: bool,
    /// Touching contacts (particle pairs and wall contacts) it covers.
    pub contacts: usize,
    /// The solver's step count when it was computed.
    pub step: u64,
    /// The neighbour list's build count when it was computed (`u64::MAX`: never).
    pub builds: u64,
}

impl PackingBound {
    /// No bound yet: an infinite step, due for a refresh.
    pub const NONE: Self = Self {
        dt: f64::INFINITY,
        rates: PackingRates {
            stiffness: 0.0,
            damping: 0.0,
            stiffest: usize::MAX,
        },
        estimate: (0.0, 0.0),
        rate_spring: false,
        contacts: 0,
        step: 0,
        builds: u64::MAX,
    };
}

impl Default for PackingBound {
    fn default() -> Self {
        Self::NONE
    }
}

/// Buffers of the bound's pass.
#[derive(Debug, Clone, Default)]
struct BoundScratch {
    gershgorin: GershgorinScratch,
    start: Vec<glam::DVec3>,
}

/// The power iterations' start for particle `id`: a fixed pseudo-random vector with
/// components in `[-1, 1)` (SplitMix64 of the id), the same whatever the particle order.
fn start_vector(id: u32) -> glam::DVec3 {
    let mut z = u64::from(id).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut next = || {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    glam::DVec3::new(next(), next(), next())
}

impl<L: ContactModel, W: ContactModel> Solver<L, W> {
    /// The packing's critical step of the last refresh ([`PackingBound`]): with an automatic
    /// step, from the contacts of at most [`STEP_BOUND_INTERVAL`] steps ago; with a fixed
    /// step, from the contacts of the first call (a pass over the contacts then; asked right
    /// after [`Solver::new`], those of the start). A fixed step uses it only for the stable
    /// step an [`Instability`](crate::stability::Instability) suggests, so a run that never
    /// fails never makes that pass nor holds its buffers.
    #[must_use]
    pub fn packing_bound(&self) -> &PackingBound {
        if matches!(self.params.time_step, super::TimeStep::Auto { .. }) || self.bound.builds != u64::MAX {
            return &self.bound;
        }
        self.fixed_bound.get_or_init(|| {
            Step::new(self.dt, self.time, self.params.temperature.value(self.time))
                .map_or(PackingBound::NONE, |step| self.packing_bound_now(&step))
        })
    }

    /// Refreshes [`packing_bound`](Self::packing_bound) when it is due (always with `force`),
    /// evaluating the law's coefficients for a step `dt` ending now: the step the last force
    /// evaluation took.
    pub(super) fn refresh_packing_bound(&mut self, dt: f64, force: bool) {
        let due = self.bound.builds == u64::MAX
            || self.steps >= self.bound.step.saturating_add(STEP_BOUND_INTERVAL);
        if !(force || due) {
            return;
        }
        let Ok(step) = Step::new(dt, self.time, self.params.temperature.value(self.time)) else {
            return;
        };
        self.bound = self.packing_bound_now(&step);
    }

    /// The [`PackingBound`] of the contacts now, their coefficients evaluated for `step`.
    fn packing_bound_now(&self, step: &Step) -> PackingBound {
        // The buffers live for this pass only (it runs once in `STEP_BOUND_INTERVAL` steps,
        // or once at the start with a fixed step): kept, they would hold some 200 bytes per
        // particle for the rest of the run. The force evaluation just made counted the
        // touching contacts, so the list is allocated once, at its size.
        let mut scratch = BoundScratch::default();
        let mut contacts = Vec::with_capacity(self.stats.contacts + self.stats.wall_contacts);
        let mut rate_spring = false;
        let p = &self.particles;
        let pairs = self.list.pairs();
        for (pair, state) in pairs.iter().zip(&self.states) {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let xb = p.position[b] + self.domain.shift(pair.image);
            let d = xb - p.position[a];
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let dist = d.length();
            // Not touching (a NaN distance neither).
            if dist.is_nan() || dist >= ra + rb {
                continue;
            }
            let n = if dist > 0.0 { d / dist } else { glam::DVec3::X };
            let relative = (p.force_velocity[b] - p.force_velocity[a]) + self.strain_rate * d;
            let kin = Kinematics {
                overlap: ra + rb - dist,
                normal_velocity: -relative.dot(n),
                effective_radius: crate::geometry::effective(ra, rb),
                effective_mass: 1.0 / (p.inv_mass[a] + p.inv_mass[b]),
                min_radius: ra.min(rb),
            };
            let mut probe = *state;
            let f = self.law.evaluate(&kin, &mut probe, step);
            rate_spring |= f.relaxation_time.is_finite();
            contacts.push(PackingContact {
                i: pair.i,
                j: pair.j,
                normal: n,
                stiffness: f.stiffness,
                damping: f.damping_coefficient,
            });
        }
        for (w, states) in self.walls.iter().zip(&self.wall_states) {
            let wall_velocity = w.velocity();
            for (q, state) in states.iter().enumerate() {
                let geo = sphere_wall(&p.force_sphere(q), w.point, w.normal, wall_velocity);
                if !geo.kinematics.in_contact() {
                    continue;
                }
                let mut probe = *state;
                let f = self.wall_law.evaluate(&geo.kinematics, &mut probe, step);
                rate_spring |= f.relaxation_time.is_finite();
                contacts.push(PackingContact {
                    i: q as u32,
                    j: PackingContact::WALL,
                    normal: geo.normal,
                    stiffness: f.stiffness,
                    damping: f.damping_coefficient,
                });
            }
        }
        let rates = scratch.gershgorin.rates(&contacts, &p.inv_mass);
        scratch.start.clear();
        scratch.start.extend(p.id.iter().map(|&id| start_vector(id)));
        let estimate = scratch
            .gershgorin
            .power(&contacts, &p.inv_mass, &scratch.start, POWER_ITERATIONS);
        // A rate that overflows (a dashpot of 1e300) leaves the power iteration nothing finite
        // to estimate: the bound's own infinite rate then sets the step, which is zero.
        let finite = |e: f64, b: f64| if b.is_finite() { e } else { b };
        let (kappa, gamma) = (
            finite(estimate.0, rates.stiffness),
            finite(estimate.1, rates.damping),
        );
        PackingBound {
            dt: linear_system_critical_step(self.params.integrator, rate_spring, kappa, gamma),
            rates,
            estimate,
            rate_spring,
            contacts: contacts.len(),
            step: self.steps,
            builds: self.list.builds(),
        }
    }
}
