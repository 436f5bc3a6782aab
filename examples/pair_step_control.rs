//! Steps against error of the quasi-static pair model on the main job's pair (the built-in
//! study of `cargo sinterdem pair`: `spec::PairSpec::default()`), over a sweep of tolerances.
//!
//! For every tolerance it prints the accepted and rejected steps, the law evaluations, the steps
//! spent in compaction, in the blend and in sintering, and the final neck's deviation from
//! `pair::exact` (started, as the command does, from the model's overlap at the end of the
//! blend) and from the model's own converged neck (the run at the tightest tolerance), then
//! the convergence order fitted to the error against the step count.
//!
//! `--stiffness K` replaces the study's spring (N/m): the converged model differs from the
//! rigid-spring `pair::exact` by the elastic part of the overlap, +2.5e-6 at the study's
//! 1e6 N/m, so only a stiffer spring shows the method's error against `pair::exact` itself.
//!
//!     cargo run --release --example pair_step_control [-- --quick] [--stiffness K]

use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{QuasiStaticOptions, Sample, quasi_static};
use sinterdem::reference::convergence_order;
use sinterdem::spec::PairSpec;
use sinterdem::{Blend, ContactForce, ContactModel, Kinematics, Step};
use std::sync::atomic::{AtomicU64, Ordering};

/// A law that counts its evaluations (the cost of a quasi-static step is its root searches).
#[derive(Debug)]
struct Counting<L> {
    law: L,
    evaluations: AtomicU64,
}

impl<L: Clone> Clone for Counting<L> {
    fn clone(&self) -> Self {
        Self {
            law: self.law.clone(),
            evaluations: AtomicU64::new(self.evaluations.load(Ordering::Relaxed)),
        }
    }
}

impl<L: ContactModel> ContactModel for Counting<L> {
    type State = L::State;
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn evaluate(&self, kin: &Kinematics, state: &mut L::State, step: &Step) -> ContactForce {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.law.evaluate(kin, state, step)
    }
    fn activate(&self, kin: &Kinematics, step: &Step, force: f64) -> (L::State, ContactForce) {
        self.law.activate(kin, step, force)
    }
    fn viscous_displacement(&self, state: &L::State) -> f64 {
        self.law.viscous_displacement(state)
    }
    fn neck_radius(&self, kin: &Kinematics, state: &L::State) -> f64 {
        self.law.neck_radius(kin, state)
    }
}

/// What one run measured.
struct Run {
    tolerance: f64,
    steps: u64,
    rejected: u64,
    evaluations: u64,
    /// Steps ending in compaction, in the blend, in sintering alone.
    phases: [u64; 3],
    /// Final `a/a_exact - 1`.
    deviation: f64,
    /// Final neck, m.
    neck: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let mut spec = PairSpec::default();
    if let Some(i) = args.iter().position(|a| a == "--stiffness") {
        let k = args.get(i + 1).ok_or("--stiffness needs a value in N/m")?;
        spec.contact.stiffness = k.parse().map_err(|e| format!("--stiffness {k}: {e}"))?;
    }
    let study = spec.clone().build()?;
    let (kv, sintering, ramp) = study.laws();
    let law = Counting {
        law: Blend::new(kv, sintering, ramp.ok_or("the default study has a blend")?)?,
        evaluations: AtomicU64::new(0),
    };
    let setup = study.setup();
    let end = study.end_time();
    let t0 = study.sintering_start() + study.transition_time();
    let load = study.constant_load().ok_or("the default load is constant")?;
    let temperature = study.temperature();

    let run = |tolerance: f64| -> Result<Run, Box<dyn std::error::Error>> {
        let options = QuasiStaticOptions {
            tolerance,
            ..QuasiStaticOptions::default()
        };
        law.evaluations.store(0, Ordering::Relaxed);
        let mut start: Option<Sample> = None;
        let mut phases = [0u64; 3];
        let summary = quasi_static(&setup, &law, &options, end, |s: &Sample| {
            if s.time <= t0 {
                start = Some(*s);
            }
            if s.time > 0.0 {
                let phase = if s.time <= study.sintering_start() {
                    0
                } else if s.time <= t0 {
                    1
                } else {
                    2
                };
                phases[phase] += 1;
            }
        })?;
        let start = start.ok_or("no sample before the end of the blend")?;
        let kin = setup.kinematics(start.overlap, 0.0, [1.0, 1.0]);
        let exact = ExactNeck::new(&sintering, &kin, load)?.with_start_time(start.time)?;
        let a = exact.neck_at(end, &temperature);
        Ok(Run {
            tolerance,
            steps: summary.steps,
            rejected: summary.rejected,
            evaluations: law.evaluations.load(Ordering::Relaxed),
            phases,
            deviation: summary.last.neck_radius / a - 1.0,
            neck: summary.last.neck_radius,
        })
    };

    let tolerances: &[f64] = if quick {
        &[1e-3, 1e-4, 1e-5]
    } else {
        &[1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7]
    };
    let reference = run(if quick { 1e-7 } else { 1e-9 })?;
    println!(
        "main job's pair (PairSpec::default(), k_n = {:.0e} N/m), final a/R; converged model \
         (tolerance {:.0e}, {} steps): deviation from pair::exact {:+.3e}",
        spec.contact.stiffness, reference.tolerance, reference.steps, reference.deviation
    );
    println!(
        "| tolerance | steps | rejected | evaluations | steps in compaction / blend / sintering | \
         a/a_exact - 1 | a/a_converged - 1 |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut points = Vec::new();
    for &tol in tolerances {
        let m = run(tol)?;
        let own = m.neck / reference.neck - 1.0;
        println!(
            "| {:.0e} | {} | {} | {} | {} / {} / {} | {:+.2e} | {:+.2e} |",
            m.tolerance,
            m.steps,
            m.rejected,
            m.evaluations,
            m.phases[0],
            m.phases[1],
            m.phases[2],
            m.deviation,
            own
        );
        if tol <= 1e-4 {
            points.push((1.0 / m.steps as f64, own));
        }
    }
    println!(
        "order (least-squares slope of log|a/a_converged - 1| against log(1/steps), tolerances \
         1e-4 and below): {:.3}",
        convergence_order(&points)
    );
    Ok(())
}
