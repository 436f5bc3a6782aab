//! The quasi-static two-particle model: no masses, the contact force balances the load.

use super::{PairError, PairSetup, Sample, Summary};
use crate::error::{ParameterError, positive};
use crate::geometry::Kinematics;
use crate::law::{ContactForce, ContactModel, Step};

/// Step control of the quasi-static model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticOptions {
    /// Relative tolerance on the overlap per step, estimated by step doubling, in `(0, 0.1]`.
    pub tolerance: f64,
    /// First step in s; `None` takes `1e-9` of the end time and lets the control grow it.
    pub initial_step: Option<f64>,
}

impl Default for QuasiStaticOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-7,
            initial_step: None,
        }
    }
}

impl QuasiStaticOptions {
    fn validate(&self) -> Result<(), ParameterError> {
        if !(self.tolerance > 0.0 && self.tolerance <= 0.1) {
            return Err(ParameterError::new(
                "tolerance",
                self.tolerance,
                "a value in (0, 0.1]",
            ));
        }
        if let Some(dt) = self.initial_step {
            positive("initial_step", dt, "a finite value > 0 s")?;
        }
        Ok(())
    }
}

/// One implicit step: the overlap `u1` at the end of the step at which the law, advanced from
/// `state` with the rate `(u1 - u0)/dt`, carries exactly the load. Returns the new overlap,
/// state and force, or `None` when no balance was found.
fn balance<L: ContactModel>(
    law: &L,
    setup: &PairSetup,
    u0: f64,
    state: &L::State,
    step: &Step,
    load: f64,
) -> Option<(f64, L::State, ContactForce, Kinematics)> {
    // Inertia is neglected, but the masses still set a damping ratio's dashpot.
    let masses = setup.masses(1.0);
    let dt = step.dt();
    let eval = |u1: f64| {
        let kin = setup.kinematics(u1, (u1 - u0) / dt, masses);
        let mut s = *state;
        let f = law.evaluate(&kin, &mut s, step);
        (f.total - load, s, f, kin)
    };
    let residual = |u1: f64| eval(u1).0;
    // Bracket the balance: the force grows with the overlap reached in a step.
    let r_min = setup.radii[0].min(setup.radii[1]);
    let g0 = residual(u0);
    if g0 == 0.0 {
        let (_, s, f, kin) = eval(u0);
        return Some((u0, s, f, kin));
    }
    let direction = if g0 < 0.0 { 1.0 } else { -1.0 };
    let mut width = (1e-6 * u0).max(1e-3 * f64::EPSILON * r_min);
    let (mut a, mut ga) = (u0, g0);
    let (mut b, mut gb);
    loop {
        b = (u0 + direction * width).clamp(0.0, r_min);
        gb = residual(b);
        if gb.signum() != ga.signum() || gb == 0.0 {
            break;
        }
        if b <= 0.0 || b >= r_min {
            return None;
        }
        (a, ga) = (b, gb);
        width *= 4.0;
    }
    // Illinois regula falsi: superlinear, and never leaves the bracket.
    let mut side = 0;
    for _ in 0..200 {
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c.is_finite() && c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let gc = residual(c);
        if gc == 0.0 || (b - a).abs() <= 4.0 * f64::EPSILON * c.abs() {
            let (_, s, f, kin) = eval(c);
            return Some((c, s, f, kin));
        }
        if gc.signum() == gb.signum() {
            (b, gb) = (c, gc);
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            (a, ga) = (c, gc);
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    let c = 0.5 * (a + b);
    let (_, s, f, kin) = eval(c);
    Some((c, s, f, kin))
}

/// Runs the pair quasi-statically from `t = 0` to `end_time` (s), calling `observe` after every
/// accepted step (and once for the initial state).
///
/// The particles have no mass: at every instant the contact force equals the load `P(t)`. Each
/// step is implicit in the overlap (the law's own Maxwell scheme advances its state with the
/// rate `(u_{n+1} - u_n)/dt`, and `u_{n+1}` is found by a bracketing root search), so a step
/// can be far longer than any relaxation time. The step is controlled by step doubling: one
/// step of `dt` against two of `dt/2`, accepted when they agree to `tolerance` relative to the
/// overlap, the two half steps kept. The contact starts from the state that carries `P(0)`
/// ([`ContactModel::activate`]).
///
/// # Errors
/// [`PairError::Parameter`] for invalid inputs, [`PairError::NoEquilibrium`] when no balance
/// exists (e.g. a tensile load that separates the particles) or the step underflows.
///
/// ```
/// use sinterdem::pair::{quasi_static, PairSetup, QuasiStaticOptions};
/// use sinterdem::schedule::{Schedule, Sign};
/// use sinterdem::{Sintering, SinteringParams};
/// let setup = PairSetup {
///     radii: [10e-6, 10e-6],
///     density: 5900.0,
///     initial_overlap: 1e-9,
///     temperature: Schedule::temperature(1673.0)?,
///     external_force: Schedule::new("external_force", 0.0, Sign::NonNegative)?,
/// };
/// let law = Sintering::new(SinteringParams::default())?; // the illustrative parameter set
/// let s = quasi_static(&setup, &law, &QuasiStaticOptions::default(), 3600.0, |_| {})?;
/// assert!(s.last.neck_radius > 1e-7); // the neck grew
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn quasi_static<L: ContactModel>(
    setup: &PairSetup,
    law: &L,
    options: &QuasiStaticOptions,
    end_time: f64,
    mut observe: impl FnMut(&Sample),
) -> Result<Summary, PairError> {
    setup.check_run(options.validate(), end_time)?;
    let tol = options.tolerance;
    let mut dt = options.initial_step.unwrap_or(1e-9 * end_time).min(end_time);

    let kin = setup.kinematics(setup.initial_overlap, 0.0, setup.masses(1.0));
    let (mut state, _, mut sample) = setup.start(law, &kin, dt, &mut observe)?;

    let mut u = setup.initial_overlap;
    let (mut t, mut steps, mut rejected, mut dissipated) = (0.0, 0u64, 0u64, 0.0);
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0_f64);
    let fail = |time: f64, reason: &'static str| PairError::NoEquilibrium { time, reason };
    let solve = |u0: f64, state: &L::State, t0: f64, h: f64| -> Result<_, PairError> {
        let t1 = t0 + h;
        let step = Step::new(h, t1, setup.temperature.value(t1))?;
        let load = setup.external_force.value(t1);
        let (u1, s1, f1, k1) = balance(law, setup, u0, state, &step, load)
            .ok_or_else(|| fail(t1, "no overlap balances the load"))?;
        Ok((u1, s1, f1, k1, step, load))
    };
    while t < end_time {
        if t + dt > end_time {
            dt = end_time - t;
        }
        if dt <= 4.0 * f64::EPSILON * t.max(f64::MIN_POSITIVE) {
            return Err(fail(t, "the step fell below the round-off of the time"));
        }
        let (u_big, ..) = solve(u, &state, t, dt)?;
        let (u_half, s_half, f_half, _, _, _) = solve(u, &state, t, 0.5 * dt)?;
        let (u_two, s_two, f_two, k_two, step, load) = solve(u_half, &s_half, t + 0.5 * dt, 0.5 * dt)?;
        let err = (u_two - u_big).abs() / (tol * u_two.abs().max(f64::MIN_POSITIVE));
        if err > 1.0 {
            rejected += 1;
            dt *= (0.9 / err.sqrt()).max(0.1);
            continue;
        }
        dissipated += 0.5 * dt * (f_half.dissipation + f_two.dissipation)
            + (f_half.dissipated_work + f_two.dissipated_work);
        t += dt;
        u = u_two;
        state = s_two;
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        sample = Sample::new(law, &k_two, &state, f_two, &step, load);
        sample.dissipated = dissipated;
        observe(&sample);
        // First-order error per step: grow as 1/sqrt(err), at most 4x.
        dt *= if err > 0.0 {
            (0.9 / err.sqrt()).min(4.0)
        } else {
            4.0
        };
    }
    Ok(Summary {
        steps,
        rejected,
        step_range: (dt_min, dt_max),
        last: sample,
        max_kinetic_ratio: 0.0,
    })
}
