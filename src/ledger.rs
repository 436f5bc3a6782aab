//! How the energy ledger books a force under each integrator, so that its balance holds to
//! second order in `omega dt` (`docs/model.md`, *Time integration*, the energy ledger).
//!
//! The kinetic energy of a particle changes over a step by exactly
//! `sum over the evaluations e of the step: dt * weight_e * F_e . w_e`, where `F_e` is the force
//! of evaluation `e` and `w_e` the mean velocity over the part of the step that force kicks:
//!
//! - Verlet (velocity or predicted): the old force `F_n` kicks the first half step, over the
//!   mean `w = v_n + dt/4 a_n`; the new one `F_{n+1}` the second, over
//!   `w = v_{n+1} - dt/4 a_{n+1}`. Weights 1/2 and 1/2.
//! - Symplectic Euler: `F_n` kicks the whole step, over `w = v_n + dt/2 a_n`; weight 1 and 0.
//!
//! A dashpot force `D` reports the power `D . v_force` (the velocity the law saw), but the
//! particles lose `D . w`. The difference, `D . (v_force - w)`, is of order `dt` and of one
//! sign (it holds `gamma dt |v|^2`): booked at `v_force`, the dissipation of velocity Verlet
//! and symplectic Euler runs ahead of the kinetic energy actually lost, a first-order drift.
//! Booking `P + D . (v_force - w)` with the weights above closes the books to second order;
//! position forces (springs, the Maxwell branch driven by the drift velocity) are already
//! booked consistently, their residue telescopes. The walls' and the box's work use the same
//! weights, so the wall-velocity part of a dashpot's power cancels between the two columns.

use crate::integrate::Integrator;
use glam::DVec3;

/// Where in a step one evaluation's force acts, for the books.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Part {
    /// Fraction of the step the force kicks.
    pub weight: f64,
    /// `w = v + offset * dt * a`: the mean velocity of that kick, from the velocity `v` and
    /// acceleration `a` at the evaluation.
    pub offset: f64,
}

/// The parts of a step taken by the evaluation at its start and the one at its end.
#[must_use]
pub(crate) fn parts(integrator: Integrator) -> (Part, Part) {
    match integrator {
        Integrator::SymplecticEuler => (
            Part {
                weight: 1.0,
                offset: 0.5,
            },
            Part {
                weight: 0.0,
                offset: 0.0,
            },
        ),
        Integrator::VelocityVerlet | Integrator::PredictedVerlet => (
            Part {
                weight: 0.5,
                offset: 0.25,
            },
            Part {
                weight: 0.5,
                offset: -0.25,
            },
        ),
    }
}

/// A vector the books can take a dot product of: `f64` or `DVec3`.
pub(crate) trait Dot:
    Copy + core::ops::Add<Output = Self> + core::ops::Sub<Output = Self> + core::ops::Mul<f64, Output = Self>
{
    fn dot(self, o: Self) -> f64;
}

impl Dot for f64 {
    #[inline]
    fn dot(self, o: Self) -> f64 {
        self * o
    }
}

impl Dot for DVec3 {
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec3::dot(self, o)
    }
}

/// `sum_i D_i . (v_force_i - w_i)`: the power (W) by which the dashpot forces `damping` on
/// the particles, booked at `v_force`, overstate what they take from the particles moving at
/// `w = v + offset dt f/m` (`f` the particles' total forces, `inv_mass` 1/m).
#[must_use]
pub(crate) fn dashpot_excess<T: Dot>(
    part: Part,
    dt: f64,
    damping: &[T],
    v_force: &[T],
    v: &[T],
    f: &[T],
    inv_mass: &[f64],
) -> f64 {
    if part.weight == 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..damping.len() {
        sum += damping[i].dot(v_force[i] - kick_velocity(part, dt, v[i], f[i], inv_mass[i]));
    }
    sum
}

/// The mean velocity `w = v + offset dt f/m` (m/s) over the kick of `part`, from a particle's
/// velocity `v`, total force `f` and inverse mass `inv_mass` at the evaluation.
#[must_use]
#[inline]
pub(crate) fn kick_velocity<T: Dot>(part: Part, dt: f64, v: T, f: T, inv_mass: f64) -> T {
    v + f * (part.offset * dt * inv_mass)
}

/// `sum_i G_i . w_i`: the power (W) of the force parts `g` on the particles moving at their
/// kick velocities `w = v + offset dt f/m` (the driving forces' work, booked with no law-side
/// energy of their own).
#[must_use]
pub(crate) fn force_power<T: Dot>(part: Part, dt: f64, g: &[T], v: &[T], f: &[T], inv_mass: &[f64]) -> f64 {
    if part.weight == 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..g.len() {
        sum += g[i].dot(kick_velocity(part, dt, v[i], f[i], inv_mass[i]));
    }
    sum
}
