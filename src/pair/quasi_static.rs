//! The quasi-static two-particle model: no masses, the contact force balances the load.

use super::{PairError, PairSetup, Sample, Summary};
use crate::error::{ParameterError, positive};
use crate::geometry::Kinematics;
use crate::law::{ContactForce, ContactModel, Step};
use crate::step_control::StepController;

/// Step control of the quasi-static model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStaticOptions {
    /// Tolerance on the local error per step relative to the overlap, in `(0, 0.1]` (the
    /// second-order estimate of [`quasi_static`]); the neck's global error is below it.
    pub tolerance: f64,
    /// First step in s; `None` takes `1e-9` of the end time and lets the control grow it.
    pub initial_step: Option<f64>,
}

impl Default for QuasiStaticOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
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

/// One balanced step of the quasi-static model: the overlap, state, force and kinematics at
/// its end, the step and the load there.
struct Balanced<S> {
    overlap: f64,
    state: S,
    force: ContactForce,
    kin: Kinematics,
    step: Step,
    load: f64,
}

/// The steps of `dt/n` of the extrapolation levels: 1, 2 and 4 steps per step.
const LEVELS: [usize; 3] = [1, 2, 4];

/// The values `table[j]` of the levels `LEVELS[j]`, extrapolated in place along Neville's
/// table for an error expansion in powers of the substep `dt/n`,
/// `T[j][k] = T[j][k-1] + (T[j][k-1] - T[j-1][k-1])/(n_j/n_{j-k} - 1)`. Returns the top
/// `T[2][2]`, free of the terms in `dt/n` and `(dt/n)^2`, and `T[2][1]`, free of the first.
fn extrapolate(mut table: [f64; 3]) -> (f64, f64) {
    let mut below = table[2];
    for k in 1..LEVELS.len() {
        if k == LEVELS.len() - 1 {
            below = table[2];
        }
        for j in (k..LEVELS.len()).rev() {
            let ratio = (LEVELS[j] / LEVELS[j - k]) as f64 - 1.0;
            table[j] += (table[j] - table[j - 1]) / ratio;
        }
    }
    (table[2], below)
}

/// A step of the quasi-static model over `dt` from `(u0, state)` at `t0`, not yet judged.
struct Trial<S> {
    /// The last substep of the finest level (4 steps of `dt/4`).
    finest: Balanced<S>,
    /// Energy dissipated over the step by the finest level, J.
    finest_dissipated: f64,
    /// The extrapolated end of the step, where the law carries the load there: kinematics,
    /// rebuilt state, force and dissipated energy (J).
    extrapolated: Option<(Kinematics, S, ContactForce, f64)>,
    /// Error estimate over the tolerance of what the step keeps, and the order of that
    /// estimate (its local error grows as `dt^(order + 1)`).
    error: f64,
    order: u32,
}

/// The trial step of [`quasi_static`] (see there): the three levels, their extrapolation, the
/// state rebuilt at it and the error estimate.
fn trial<L: ContactModel>(
    law: &L,
    setup: &PairSetup,
    u0: f64,
    state: &L::State,
    t0: f64,
    dt: f64,
    tolerance: f64,
) -> Result<Trial<L::State>, PairError> {
    let masses = setup.masses(1.0);
    let solve = |u: f64, s: &L::State, t: f64, h: f64| -> Result<Balanced<L::State>, PairError> {
        let t1 = t + h;
        let step = Step::new(h, t1, setup.temperature.value(t1))?;
        let load = setup.external_force.value(t1);
        let (overlap, state, force, kin) =
            balance(law, setup, u, s, &step, load).ok_or(PairError::NoEquilibrium {
                time: t1,
                reason: "no overlap balances the load",
            })?;
        Ok(Balanced {
            overlap,
            state,
            force,
            kin,
            step,
            load,
        })
    };
    // Per level: the end overlap, the rate of its last substep, the dissipated energy.
    let (mut overlaps, mut rates, mut energies) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    let mut finest = None;
    for (j, &n) in LEVELS.iter().enumerate() {
        let h = dt / n as f64;
        let (mut u, mut s, mut e) = (u0, *state, 0.0);
        for i in 0..n {
            let b = solve(u, &s, t0 + i as f64 * h, h)?;
            e += h * b.force.dissipation + b.force.dissipated_work;
            rates[j] = (b.overlap - u) / h;
            (u, s) = (b.overlap, b.state);
            finest = Some(b);
        }
        (overlaps[j], energies[j]) = (u, e);
    }
    let finest = finest.expect("every level takes a step");
    let scale = tolerance * finest.overlap.abs().max(f64::MIN_POSITIVE);
    let (u_top, u_below) = extrapolate(overlaps);
    let r_min = setup.radii[0].min(setup.radii[1]);
    let extrapolated = (u_top > 0.0 && u_top < r_min)
        .then(|| {
            let kin = setup.kinematics(u_top, extrapolate(rates).0, masses);
            let (s, f) = law.activate(&kin, &finest.step, finest.load);
            let carried = (f.total - finest.load).abs() <= tolerance * force_scale(&f, finest.load);
            carried.then(|| (kin, s, f, extrapolate(energies).0))
        })
        .flatten();
    let (error, order) = if extrapolated.is_some() {
        ((u_top - u_below).abs() / scale, 2)
    } else {
        // The finest level kept as it is: its own first-order error, `u_{dt/4} - u_{dt/2}`.
        ((overlaps[2] - overlaps[1]).abs() / scale, 1)
    };
    Ok(Trial {
        finest,
        finest_dissipated: energies[2],
        extrapolated,
        error,
        order,
    })
}

/// Largest force in N of the parts of `force` and the load: the scale a force balance is
/// judged on (the load alone is 0 in free sintering).
fn force_scale(force: &ContactForce, load: f64) -> f64 {
    [load, force.elastic, force.viscous, force.damping, force.driving]
        .iter()
        .fold(0.0_f64, |m, f| m.max(f.abs()))
}

/// Runs the pair quasi-statically from `t = 0` to `end_time` (s), calling `observe` after every
/// accepted step (and once for the initial state).
///
/// The particles have no mass: at every instant the contact force equals the load `P(t)`. The
/// building block is one implicit step in the overlap: the law's own Maxwell scheme advances
/// its state with the rate `(u_{n+1} - u_n)/dt`, and `u_{n+1}` is found by a bracketing root
/// search, so a step can be far longer than any relaxation time. On its own that step is first
/// order (implicit Euler in the overlap).
///
/// **Third order by local Richardson extrapolation.** Every step of `dt` is taken three times,
/// as 1, 2 and 4 implicit steps of `dt/n`, and the three end overlaps are extrapolated
/// (Neville's table for an error expansion in powers of `dt/n`) to `T33`, whose local error
/// grows as `dt^4`. The error estimate is `|T33 - T32|`, the local error of the second-order
/// value `T32` (`2 u_{dt/4} - u_{dt/2}`), which grows as `dt^3`: the step is accepted when it
/// is within `tolerance` of the overlap, and the next step is set by the shared
/// [`StepController`] for an estimate of order 2. The kept overlap is `T33` (local
/// extrapolation), so the estimate is conservative: measured on the built-in study of
/// `sinterdem pair`, the final neck's global error is 0.15 to 0.65 times the tolerance (from
/// 1e-4 down), and 246 steps at the default 1e-5 (`docs/pair.md`). Steps end on the
/// breakpoints of the temperature and load schedules.
///
/// The law's state at the extrapolated overlap is rebuilt with [`ContactModel::activate`]
/// carrying the load (in the quasi-static pair the contact force is the load), at the
/// extrapolated end-of-step rate. A law whose `activate` does not carry the load there to
/// within the tolerance (a state that the overlap and the force do not determine, e.g. the
/// default `activate` of a law with a history) keeps the finest level instead, four implicit
/// steps of `dt/4`, and that step is controlled by their own first-order estimate
/// `u_{dt/4} - u_{dt/2}`. The contact starts from
/// the state that carries `P(0)`.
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
    let mut dt = options.initial_step.unwrap_or(1e-9 * end_time).min(end_time);

    let kin = setup.kinematics(setup.initial_overlap, 0.0, setup.masses(1.0));
    let (mut state, _, mut sample) = setup.start(law, &kin, dt, &mut observe)?;

    let mut u = setup.initial_overlap;
    let (mut t, mut steps, mut rejected, mut dissipated) = (0.0, 0u64, 0u64, 0.0);
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0_f64);
    // Steps end on the schedules' breakpoints, where the temperature or the load has a kink
    // (the extrapolation assumes a smooth step), and on the end time.
    let mut stops: Vec<f64> = [&setup.temperature, &setup.external_force]
        .iter()
        .flat_map(|s| s.breakpoints().iter().map(|&(time, _)| time))
        .filter(|&time| time > 0.0 && time < end_time)
        .chain([end_time])
        .collect();
    stops.sort_by(f64::total_cmp);
    let mut next_stop = 0;
    while t < end_time {
        while stops[next_stop] <= t {
            next_stop += 1;
        }
        let stop = stops[next_stop];
        if t + dt >= stop {
            dt = stop - t;
        }
        if dt <= 4.0 * f64::EPSILON * t.max(f64::MIN_POSITIVE) {
            return Err(PairError::NoEquilibrium {
                time: t,
                reason: "the step fell below the round-off of the time",
            });
        }
        let step = trial(law, setup, u, &state, t, dt, options.tolerance)?;
        let (accepted, dt_next) = StepController::new(step.order).next(step.error, dt);
        if !accepted {
            rejected += 1;
            dt = dt_next;
            continue;
        }
        let Trial {
            finest,
            finest_dissipated,
            extrapolated,
            ..
        } = step;
        let (kin, force) = match extrapolated {
            Some((kin, s, f, e)) => {
                (u, state) = (kin.overlap, s);
                dissipated += e;
                (kin, f)
            }
            None => {
                (u, state) = (finest.overlap, finest.state);
                dissipated += finest_dissipated;
                (finest.kin, finest.force)
            }
        };
        // Exactly on a stop, not an ulp off it.
        t = if t + dt >= stop { stop } else { t + dt };
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        sample = Sample::new(law, &kin, &state, force, &finest.step, finest.load);
        sample.dissipated = dissipated;
        observe(&sample);
        dt = dt_next;
    }
    Ok(Summary {
        steps,
        rejected,
        step_range: (dt_min, dt_max),
        last: sample,
        max_kinetic_ratio: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sintering;
    use crate::material::{SinteringParams, Stiffness};
    use crate::pair::exact::ExactNeck;
    use crate::reference::convergence_order;
    use crate::schedule::{Schedule, Sign};

    /// Neville's table removes the first two terms of an expansion in the substep exactly.
    #[test]
    fn extrapolation_removes_the_first_and_second_order_terms() {
        let (exact, c1, c2, c3) = (1.0, 0.3, -0.7, 0.11);
        let value = |n: usize| {
            let h = 0.1 / n as f64;
            exact + c1 * h + c2 * h * h + c3 * h * h * h
        };
        let (top, below) = extrapolate(LEVELS.map(value));
        // T32 = 2 u_{h/4} - u_{h/2} keeps -c2 h^2/8 - 3 c3 h^3/32.
        let h = 0.1;
        assert!((below - (exact - c2 * h * h / 8.0 - 3.0 * c3 * h * h * h / 32.0)).abs() < 1e-15);
        // T33 keeps only the h^3 term, c3 h^3/8.
        assert!((top - (exact + c3 * h * h * h / 8.0)).abs() < 1e-15, "{top}");
    }

    /// Two free spheres of 10 um at 1673 K from the neck `a0 = 0.1 R`, the exact neck of
    /// `law` from there, and `R` (m).
    fn free_pair(law: &Sintering) -> (PairSetup, ExactNeck, f64) {
        let r = 10e-6;
        let kin0 = Kinematics::new(0.0, 0.0, r, r, 1.0, 1.0);
        let a0 = 0.1 * law.sintering_radius(&kin0);
        let u0 = a0 * a0 / law.neck_kappa(&kin0);
        let setup = PairSetup {
            radii: [r, r],
            density: 5900.0,
            initial_overlap: u0,
            temperature: Schedule::temperature(1673.0).expect("valid"),
            external_force: Schedule::new("external_force", 0.0, Sign::NonNegative).expect("valid"),
        };
        let exact = ExactNeck::new(law, &setup.kinematics(u0, 0.0, [1.0, 1.0]), 0.0).expect("valid");
        (setup, exact, r)
    }

    /// Fixed steps on a smooth grid (no step control): the extrapolated step converges at
    /// third order against the exact neck (a spring of 1e12 N/m makes the elastic part of the
    /// overlap, which the exact solution does not have, negligible).
    #[test]
    fn fixed_steps_converge_at_third_order() {
        let law = Sintering::new(SinteringParams {
            stiffness: Stiffness::Constant(1e12),
            ..SinteringParams::default()
        })
        .expect("valid law");
        let (setup, exact, r) = free_pair(&law);
        let (u0, temperature) = (setup.initial_overlap, setup.temperature.clone());
        let a0 = exact.neck_of_theta(0.0);
        let mut points = Vec::new();
        let a_end = 0.3 * r;
        for n in [16usize, 32, 64, 128, 256] {
            let kin = setup.kinematics(u0, 0.0, setup.masses(1.0));
            let step = Step::new(1.0, 0.0, 1673.0).expect("valid");
            let (mut state, _) = law.activate(&kin, &step, 0.0);
            let (mut u, mut t) = (u0, 0.0);
            for i in 1..=n {
                // A grid uniform in the exact neck: smooth, and fine where the neck grows fast.
                let t1 = exact.time_at_neck(a0 + (a_end - a0) * i as f64 / n as f64, &temperature);
                let trial = trial(&law, &setup, u, &state, t, t1 - t, 0.1).expect("balanced");
                let (kin, s, ..) = trial.extrapolated.expect("the sintering law carries the load");
                (u, state, t) = (kin.overlap, s, t1);
            }
            let a = law.neck_radius(&setup.kinematics(u, 0.0, [1.0, 1.0]));
            let error = a / a_end - 1.0;
            println!("{n} fixed steps: a/a_exact - 1 = {error:+.3e}");
            points.push((1.0 / n as f64, error));
        }
        // The least-squares order over the three finest grids (the slope still rises towards 3
        // from the coarse grids on).
        let order = convergence_order(&points[2..]);
        println!("order {order:.3} (over 64 to 256 steps)");
        assert!(order > 2.8, "{points:?}: order {order}");
    }

    /// The sintering law without its `activate`: the default starts from a fresh state, which
    /// does not carry the load, so no step can be extrapolated.
    #[derive(Clone)]
    struct Forgetful(Sintering);

    impl ContactModel for Forgetful {
        type State = <Sintering as ContactModel>::State;
        fn name(&self) -> &'static str {
            "forgetful"
        }
        fn evaluate(&self, kin: &Kinematics, state: &mut Self::State, step: &Step) -> ContactForce {
            self.0.evaluate(kin, state, step)
        }
        fn neck_radius(&self, kin: &Kinematics, state: &Self::State) -> f64 {
            ContactModel::neck_radius(&self.0, kin, state)
        }
    }

    /// A law whose state cannot be rebuilt keeps the finest level under its own first-order
    /// estimate: more steps, and still within the tolerance's square root of the converged
    /// model. (The spring is the soft default, 1e4 N/m: with a stiff one the fresh state of the
    /// default `activate` relaxes to the load within the step and would carry it.)
    #[test]
    fn a_law_that_cannot_be_rebuilt_falls_back_to_first_order() {
        let law = Sintering::new(SinteringParams::default()).expect("valid law");
        let (setup, exact, r) = free_pair(&law);
        let temperature = setup.temperature.clone();
        let end = exact.time_at_neck(0.3 * r, &temperature);
        let options = QuasiStaticOptions::default();
        let tight = QuasiStaticOptions {
            tolerance: 1e-9,
            ..options
        };
        let converged = quasi_static(&setup, &law, &tight, end, |_| {}).expect("runs");
        let rebuilt = quasi_static(&setup, &law, &options, end, |_| {}).expect("runs");
        let forgetful = quasi_static(&setup, &Forgetful(law), &options, end, |_| {}).expect("runs");
        let errors = [&rebuilt, &forgetful].map(|s| s.last.neck_radius / converged.last.neck_radius - 1.0);
        println!(
            "tolerance 1e-5: extrapolated {} steps, a/a_converged - 1 = {:+.3e}; fallen back {} \
             steps, {:+.3e}",
            rebuilt.steps, errors[0], forgetful.steps, errors[1]
        );
        assert!(
            forgetful.steps > 2 * rebuilt.steps,
            "{} {}",
            forgetful.steps,
            rebuilt.steps
        );
        assert!(errors[0].abs() <= options.tolerance, "{errors:?}");
        assert!(errors[1].abs() <= options.tolerance.sqrt(), "{errors:?}");
    }
}
