//! Drivers that run a law of the crate on the reference problems of
//! [`sinterdem::reference`], shared by the test files: a test compares what a driver measured
//! with the problem's closed form.
//!
//! - Maxwell element: the contacts the drivers evaluate ([`kin`], [`step`], [`maxwell`]), the
//!   displacement driver [`drive`] along a [`MaxwellSolution`]'s overlap, the force-controlled
//!   driver [`creep`], and [`assert_follows`].
//! - Kelvin-Voigt two-body collision: the integrator [`collide`] and the pair
//!   [`touching_pair`], against [`sinterdem::reference::KelvinVoigtCollision`].
#![allow(dead_code)] // every test file uses its own part of this module

use glam::DVec3;
use sinterdem::geometry::{PairGeometry, Sphere, sphere_sphere};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::reference::{MaxwellSolution, illustrative_pair};
use sinterdem::{ContactForce, ContactModel, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Step};

// ------------------------------------------------------------------------------------------
// Maxwell element
// ------------------------------------------------------------------------------------------

/// Kinematics of a contact of the two particles of [`illustrative_pair`] (R = 10 um,
/// rho = 5900 kg/m^3) at overlap `u` (m) approaching at `v` (m/s). The geometry only matters
/// to laws whose coefficients depend on it.
#[must_use]
pub fn kin(u: f64, v: f64) -> Kinematics {
    illustrative_pair().kinematics(u, v)
}

/// A step of `dt` ending at `time` at the temperature of [`illustrative_pair`] (1673 K).
#[must_use]
pub fn step(dt: f64, time: f64) -> Step {
    illustrative_pair().step(dt, time).expect("valid step")
}

/// The constant-viscosity Maxwell law with a constant spring `k` (N/m), viscosity `eta`
/// (N s/m) and no elastic-rate dashpot.
#[must_use]
pub fn maxwell(k: f64, eta: f64, scheme: MaxwellScheme) -> Maxwell {
    Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(k),
        viscosity: eta,
        scheme,
        elastic_damping: Damping::None,
    })
    .expect("valid Maxwell parameters")
}

/// Asserts that at every sample the law's total force and the state's viscous displacement
/// match `model` to `max_relative`.
pub fn assert_follows(history: &[Sample<MaxwellState>], model: &impl MaxwellSolution, max_relative: f64) {
    for x in history {
        approx::assert_relative_eq!(x.force.total, model.force(x.t), max_relative = max_relative);
        approx::assert_relative_eq!(
            x.state.viscous_displacement,
            model.viscous_displacement(x.t),
            max_relative = max_relative
        );
    }
}

/// One step of a driven contact: time, overlap, the force and the state at the end of the step.
#[derive(Debug, Clone, Copy)]
pub struct Sample<S> {
    /// Time at the end of the step, s.
    pub t: f64,
    /// Overlap at the end of the step, m.
    pub u: f64,
    /// The law's force at the end of the step.
    pub force: ContactForce,
    /// The contact state at the end of the step.
    pub state: S,
}

/// Drives `law` along `path` from `state`, `steps` steps of `dt` from `t = 0`. Each step is
/// evaluated at the end-of-step overlap with [`MaxwellSolution::step_velocity`]. Returns the
/// samples at `t_n`, `n = 1..=steps`; `state` is left at the end.
pub fn drive<L: ContactModel>(
    law: &L,
    state: &mut L::State,
    path: &impl MaxwellSolution,
    dt: f64,
    steps: usize,
) -> Vec<Sample<L::State>> {
    (1..=steps)
        .map(|n| {
            let (t0, t) = ((n - 1) as f64 * dt, n as f64 * dt);
            let u = path.overlap(t);
            let force = law.evaluate(&kin(u, path.step_velocity(t0, t)), state, &step(dt, t));
            Sample {
                t,
                u,
                force,
                state: *state,
            }
        })
        .collect()
}

/// Largest `|F_n - exact(t_n)|` over a history from [`drive`].
pub fn max_force_error<S>(history: &[Sample<S>], exact: impl Fn(f64) -> f64) -> f64 {
    history
        .iter()
        .map(|s| (s.force.total - exact(s.t)).abs())
        .fold(0.0, f64::max)
}

/// Force-controlled creep: starting at overlap `u0` with `state`, each of `steps` steps of
/// `dt` finds the velocity `v` for which the law's force at the end of the step equals
/// `force`, then takes it (`u += v dt`).
///
/// `v` is found from two trial evaluations on copies of the state, `v = 0` and `v = 1 m/s`,
/// by the secant through them. That is exact for the Maxwell schemes, whose update is affine
/// in `v` at a fixed state, stiffness and viscosity.
pub fn creep<L: ContactModel>(
    law: &L,
    state: &mut L::State,
    u0: f64,
    force: f64,
    dt: f64,
    steps: usize,
) -> Vec<Sample<L::State>> {
    let mut u = u0;
    (1..=steps)
        .map(|n| {
            let t = n as f64 * dt;
            let s = step(dt, t);
            let trial = |v: f64| law.evaluate(&kin(u + v * dt, v), &mut { *state }, &s).total;
            let (g0, g1) = (trial(0.0) - force, trial(1.0) - force);
            let v = -g0 / (g1 - g0);
            u += v * dt;
            Sample {
                t,
                u,
                force: law.evaluate(&kin(u, v), state, &s),
                state: *state,
            }
        })
        .collect()
}

// ------------------------------------------------------------------------------------------
// Kelvin-Voigt two-body collision
// ------------------------------------------------------------------------------------------

/// What [`collide`] measured.
#[derive(Debug, Clone, Copy)]
pub struct CollisionOutcome {
    /// Time from first touch to the end of the contact, s.
    pub contact_time: f64,
    /// `-v_after/v_before` of the normal relative velocity.
    pub restitution: f64,
    /// Steps taken (rejected ones included).
    pub steps: usize,
}

/// Integrates a head-on collision of `pair` (touching, `u = 0`, at `t = 0`) through `law`
/// with the crate's `integrator` and the crate's kinematics ([`sphere_sphere`]; `-F n` on the
/// first sphere, `+F n` on the second), until `ended(geometry, force)` says the contact is
/// over.
///
/// Steps: `dt` in the bulk. The Kelvin-Voigt force jumps at touch (to `c v0`) and, unclipped,
/// at separation (from `c u'` to 0), which a fixed step would smear into a first-order error.
/// So the first step is `dt * 1e-6` and each next one doubles until `dt`, and a step that ends
/// the contact is undone and retried at a tenth of its length until that length is below
/// `dt * 1e-8`; the contact time is then located to `dt * 1e-8` (the midpoint of the last
/// step is taken) and the velocities are those after that last step.
pub fn collide<L: ContactModel>(
    law: &L,
    integrator: Integrator,
    pair: [Sphere; 2],
    dt: f64,
    ended: impl Fn(&PairGeometry, &ContactForce) -> bool,
) -> CollisionOutcome {
    let mut x = [pair[0].position, pair[1].position];
    let mut v = [pair[0].velocity, pair[1].velocity];
    let inv_mass = [1.0 / pair[0].mass, 1.0 / pair[1].mass];
    let mut vf = v;
    let mut f = [DVec3::ZERO; 2]; // u = 0 at t = 0: the law gives no force yet
    let mut state = L::State::default();
    let v0 = sphere_sphere(&pair[0], &pair[1]).kinematics.normal_velocity;
    let (mut t, mut h, h_min) = (0.0, dt * 1e-6, dt * 1e-8);
    let mut refining = false;
    for steps in 1..10_000_000 {
        let saved = (x, v, f, state, t);
        integrator.begin_step(h, &mut x, &mut v, &f, &inv_mass, &mut vf);
        let si = Sphere {
            position: x[0],
            velocity: vf[0],
            ..pair[0]
        };
        let sj = Sphere {
            position: x[1],
            velocity: vf[1],
            ..pair[1]
        };
        let g = sphere_sphere(&si, &sj);
        let force = law.evaluate(
            &g.kinematics,
            &mut state,
            &Step::new(h, t + h, 293.0).expect("step"),
        );
        f = [-force.total * g.normal, force.total * g.normal];
        integrator.end_step(h, &mut v, &f, &inv_mass);
        t += h;
        if ended(&g, &force) {
            if h <= h_min {
                let v_after = -(v[1] - v[0]).dot(g.normal);
                return CollisionOutcome {
                    contact_time: t - 0.5 * h,
                    restitution: -v_after / v0,
                    steps,
                };
            }
            (x, v, f, state, t) = saved;
            h *= 0.1;
            refining = true;
        } else if !refining {
            h = (2.0 * h).min(dt);
        }
    }
    panic!("the collision did not end");
}

/// Two spheres along x, touching at `t = 0` (`u = 0` exactly), the first moving towards the
/// second at `v0` (m/s): radii 1 mm, masses 1 g and 3 g (`m* = 0.75 g`).
#[must_use]
pub fn touching_pair(v0: f64) -> [Sphere; 2] {
    let r = 1e-3;
    [
        Sphere {
            position: DVec3::ZERO,
            velocity: DVec3::new(v0, 0.0, 0.0),
            radius: r,
            mass: 1e-3,
        },
        Sphere {
            position: DVec3::new(2.0 * r, 0.0, 0.0),
            velocity: DVec3::ZERO,
            radius: r,
            mass: 3e-3,
        },
    ]
}
