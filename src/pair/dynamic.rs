//! The dynamic two-particle model: two masses on a line, moved by a crate integrator.

use super::{PairError, PairSetup, Sample, Summary};
use crate::error::{ParameterError, positive};
use crate::integrate::Integrator;
use crate::law::{ContactModel, Step};
use crate::ledger;
use crate::stability::{DriftMonitor, Instability, Monitor, contact_critical_step};

/// How the dynamic model integrates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicOptions {
    /// The particle integrator.
    pub integrator: Integrator,
    /// A fixed time step in s, or `None` for the automatic step: `safety_factor` times the
    /// contact's critical step, recomputed every step from the law's current stiffness, dashpot
    /// and relaxation time.
    pub time_step: Option<f64>,
    /// Fraction of the critical step used by the automatic step, in `(0, 1]`.
    pub safety_factor: f64,
    /// Factor on both masses (mass scaling), `> 0`.
    pub mass_scaling: f64,
    /// Thinning of the observer: it sees every `observe_every`-th step (counted from the
    /// start), the initial state and the last step; `>= 1` (1: every step, the default).
    /// [`Sample::dissipated`] still integrates every step.
    pub observe_every: u64,
}

impl Default for DynamicOptions {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            time_step: None,
            safety_factor: 0.5,
            mass_scaling: 1.0,
            observe_every: 1,
        }
    }
}

impl DynamicOptions {
    fn validate(&self) -> Result<(), ParameterError> {
        if let Some(dt) = self.time_step {
            positive("time_step", dt, "a finite value > 0 s")?;
        }
        if !(self.safety_factor > 0.0 && self.safety_factor <= 1.0) {
            return Err(ParameterError::new(
                "safety_factor",
                self.safety_factor,
                "a value in (0, 1]",
            ));
        }
        positive("mass_scaling", self.mass_scaling, "a finite value > 0")?;
        if self.observe_every == 0 {
            return Err(ParameterError::new(
                "observe_every",
                0.0,
                "a step count >= 1 (1: every step)",
            ));
        }
        Ok(())
    }
}

/// Runs the pair dynamically from `t = 0` to `end_time` (s), calling `observe` once for the
/// initial state, after every [`observe_every`](DynamicOptions::observe_every)-th step and
/// after the last.
///
/// Particle 1 sits at the origin, particle 2 on the +x axis; the load `P(t)` pushes each
/// towards the other. The contact starts from the state that carries `P(0)`
/// ([`ContactModel::activate`]), so a sintering contact starts in equilibrium. Every step is
/// watched by a [`Monitor`]; a blow-up ends the run with [`PairError::Unstable`], after the
/// samples before it were observed.
///
/// # Errors
/// [`PairError::Parameter`] for invalid inputs, [`PairError::Unstable`] on a blow-up.
///
/// ```
/// use sinterdem::pair::{dynamic, DynamicOptions, PairSetup};
/// use sinterdem::schedule::{Schedule, Sign};
/// use sinterdem::{KelvinVoigt, KelvinVoigtParams};
/// let setup = PairSetup {
///     radii: [1e-3, 1e-3],
///     density: 2500.0,
///     initial_overlap: 1e-6,
///     temperature: Schedule::temperature(293.0)?,
///     external_force: Schedule::new("external_force", 0.1, Sign::NonNegative)?,
/// };
/// let law = KelvinVoigt::new(KelvinVoigtParams::default())?;
/// let summary = dynamic(&setup, &law, &DynamicOptions::default(), 0.01, |_| {})?;
/// // Settles where the spring carries the load: u = P/k_n = 1e-5 m.
/// assert!((summary.last.overlap - 1e-5).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn dynamic<L: ContactModel>(
    setup: &PairSetup,
    law: &L,
    options: &DynamicOptions,
    end_time: f64,
    mut observe: impl FnMut(&Sample),
) -> Result<Summary, PairError> {
    setup.check_run(options.validate(), end_time)?;
    // A copy the run may `prepare` each step (it caches what depends on the step only).
    let mut law = law.clone();
    let law = &mut law;
    let masses = setup.masses(options.mass_scaling);
    let inv_mass = masses.map(|m| 1.0 / m);
    let contact_distance = setup.radii[0] + setup.radii[1];
    let integrator = options.integrator;

    let mut x = [0.0, contact_distance - setup.initial_overlap];
    let mut v = [0.0; 2];
    let mut v_force = [0.0; 2];

    // The overlap the positions hold (round-off away from `initial_overlap`), so that the
    // first force belongs to the configuration that is integrated.
    let u_start = contact_distance - (x[1] - x[0]);
    let kin = setup.kinematics(u_start, 0.0, masses);
    let probe_dt = options.time_step.unwrap_or(end_time * 1e-9);
    let (mut state, mut force, mut sample) = setup.start(law, &kin, probe_dt, &mut observe)?;
    let load0 = sample.external_force;
    let mut f = [load0 - force.total, force.total - load0];

    let mut monitor = Monitor::new(force.total.abs().max(load0).max(force.driving).max(1e-300));
    let mut critical = contact_critical_step(law, integrator, &kin, &force);
    let (mut t, mut steps, mut dissipated) = (0.0, 0u64, 0.0);
    // The slow-blow-up check of the books (`DriftMonitor::DEFAULT_LIMIT`), the load's work in
    // them; its power at the kick velocities of `crate::ledger`.
    let mut drift = DriftMonitor::new(DriftMonitor::DEFAULT_LIMIT);
    let _ = drift.check(law.stored_energy(&kin, &state, &force), 0.0, 0.0);
    let (mut load_work, mut load_now) = (0.0, load0);
    let load_power = |part, dt, load: f64, v: &[f64; 2], f: &[f64; 2]| {
        let w = |i: usize| ledger::kick_velocity(part, dt, v[i], f[i], inv_mass[i]);
        load * (w(0) - w(1))
    };
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0_f64);
    let mut max_kinetic_ratio: f64 = 0.0;
    while t < end_time {
        let mut dt = options.time_step.unwrap_or(options.safety_factor * critical);
        if !dt.is_finite() {
            dt = end_time - t;
        }
        // Land on end_time instead of stepping past it.
        if t + dt > end_time {
            dt = end_time - t;
        }
        // The books of `crate::ledger`: each force over the part of the step it kicks, the
        // dashpot at the velocity the kick moves the particles with.
        let (before, after) = ledger::parts(integrator);
        let damping = [-force.damping, force.damping];
        let booked_before =
            force.dissipation + ledger::dashpot_excess(before, dt, &damping, &v_force, &v, &f, &inv_mass);
        // The driving force acts like the load (both pull the particles together).
        let load_before = load_power(before, dt, load_now + force.driving, &v, &f);
        integrator.begin_step(dt, &mut x, &mut v, &f, &inv_mass, &mut v_force);
        t += dt;
        let u = contact_distance - (x[1] - x[0]);
        let kin = setup.kinematics(u, v_force[0] - v_force[1], masses);
        let load = setup.external_force.value(t);
        let step = Step::new(dt, t, setup.temperature.value(t))?;
        law.prepare(&step);
        force = law.evaluate(&kin, &mut state, &step);
        f = [load - force.total, force.total - load];
        integrator.end_step(dt, &mut v, &f, &inv_mass);
        if let Err(symptom) = monitor.check(force.total, u, setup.radii[0].min(setup.radii[1])) {
            return Err(Instability {
                contact: 0,
                wall: None,
                law: law.name(),
                time: t,
                dt,
                // The limit at the last evaluation in contact: the failing step's own force
                // (or a separated one, with no stiffness) says nothing about it.
                stable_dt: critical,
                symptom,
            }
            .into());
        }
        if force.stiffness > 0.0 {
            critical = contact_critical_step(law, integrator, &kin, &force);
        }
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        let damping = [-force.damping, force.damping];
        let booked_after =
            force.dissipation + ledger::dashpot_excess(after, dt, &damping, &v_force, &v, &f, &inv_mass);
        dissipated +=
            dt * (before.weight * booked_before + after.weight * booked_after) + force.dissipated_work;
        load_work += dt
            * (before.weight * load_before
                + after.weight * load_power(after, dt, load + force.driving, &v, &f));
        load_now = load;
        let stored = law.stored_energy(&kin, &state, &force);
        let kinetic = 0.5 * (masses[0] * v[0] * v[0] + masses[1] * v[1] * v[1]);
        let balance = kinetic + stored + dissipated - load_work;
        let magnitude = kinetic + stored + dissipated.abs() + load_work.abs();
        if let Err(d) = drift.check(balance, magnitude, 0.0) {
            return Err(drift.error(d, t, dt).into());
        }
        if t > 0.1 * end_time && stored > 0.0 {
            max_kinetic_ratio = max_kinetic_ratio.max(kinetic / stored);
        }
        sample = Sample::new(law, &kin, &state, force, &step, load);
        sample.dissipated = dissipated;
        sample.kinetic_energy = kinetic;
        if steps % options.observe_every == 0 || t >= end_time {
            observe(&sample);
        }
    }
    Ok(Summary {
        steps,
        rejected: 0,
        step_range: (dt_min, dt_max),
        last: sample,
        max_kinetic_ratio,
    })
}
