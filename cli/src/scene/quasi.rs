//! The run of a scene under `[numerics] model = "quasi-static"`: the quasi-static packing
//! solver from the start, or for a blend law the dynamic solver to the end of its ramp and the
//! quasi-static solver from there (`NetworkSolver::from_dynamic`). The outputs are those of a
//! dynamic run, and the series ends with the quasi-static columns (`NETWORK_SERIES`: the
//! residual and iterations of the step before each row; empty in the rows of the dynamic
//! solver before a hand-over); the series rows fall exactly on the output times. Checkpoints
//! are written as in a dynamic run (every `checkpoint_interval`, on SIGINT/SIGTERM and at the
//! end), of the dynamic solver before a hand-over and of the quasi-static one after it, after
//! the step that passes each checkpoint time (no step is shortened for them); `--resume`
//! continues from either, taking the same steps as the run that did not stop.

use super::checkpoint::Saved;
use super::{
    Meter, Outputs, Run, Stop, Summary, advance_past, announce, check_fits, dynamic_loop, finish_outputs,
    initial_state, new_outputs, read_checkpoint, refused_state, resume_outputs, show_progress, start,
    wrong_solver,
};
use crate::failure::Failure;
use sinterdem::ContactModel;
use sinterdem::network::NetworkSolver;
use sinterdem::solver::Solver;
use sinterdem::solver::output::{NetworkRecord, write_vtu_frame};
use sinterdem::spec::QuasiStatic;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// What the quasi-static solver did over the run (kept in the checkpoint, so a resumed run
/// reports the whole run's).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct Totals {
    /// When it took over, s.
    pub from: f64,
    /// Its accepted steps.
    pub steps: u64,
    /// Steps it refused and retried shorter.
    pub rejected: u64,
    /// Newton iterations, summed.
    pub newton_iterations: u64,
    /// Linear-solver iterations, summed.
    pub linear_iterations: u64,
    /// The largest force-balance residual of an accepted step (relative).
    pub max_residual: f64,
}

/// The VTU bytes of the network's particles now.
fn vtu<L: ContactModel, W: ContactModel>(net: &NetworkSolver<L, W>) -> std::io::Result<Vec<u8>> {
    let (z, neck) = net.per_particle_contacts();
    let mut bytes = Vec::new();
    write_vtu_frame(&mut bytes, &net.frame(&z, &neck))?;
    Ok(bytes)
}

/// The solver a quasi-static scene goes on with: the dynamic one before a hand-over.
enum Stage<L: ContactModel, W: ContactModel> {
    Dynamic(Box<Solver<L, W>>),
    QuasiStatic(Box<NetworkSolver<L, W>>),
}

/// The solver and outputs a quasi-static scene starts (or, resumed, goes on) from, with the
/// first row, snapshot and checkpoint of a new run written.
fn begin<'a, L: ContactModel, W: ContactModel>(
    ctx: &Run<'a>,
    law: L,
    wall_law: W,
    q: &QuasiStatic,
) -> Result<(Stage<L, W>, Outputs<'a>), Failure> {
    let scene = ctx.scene;
    if ctx.resume {
        let (progress, saved) = read_checkpoint::<L::State, W::State>(ctx)?;
        let stage = match saved {
            Saved::Dynamic(saved) if q.from > 0.0 => {
                let solver =
                    Solver::restore_with_wall_law(law, wall_law, saved).map_err(|e| refused_state(ctx, e))?;
                check_fits(ctx, solver.particles().len(), solver.walls().len())?;
                let before = format!("dynamic solver (before the hand-over at t = {:.6e} s)", q.from);
                announce(ctx, solver.time(), solver.steps(), &before);
                Stage::Dynamic(Box::new(solver))
            }
            Saved::Dynamic(_) => return Err(wrong_solver(ctx, "dynamic", "quasi-static")),
            Saved::QuasiStatic(saved) => {
                let net = NetworkSolver::restore(law, wall_law, saved).map_err(|e| refused_state(ctx, e))?;
                check_fits(ctx, net.particles().len(), net.walls().len())?;
                announce(ctx, net.time(), net.steps(), "quasi-static solver");
                Stage::QuasiStatic(Box::new(net))
            }
        };
        return Ok((stage, resume_outputs(ctx, progress)?));
    }
    if q.from > 0.0 {
        let (solver, out) = start(ctx, law, wall_law)?;
        return Ok((Stage::Dynamic(Box::new(solver)), out));
    }
    let (particles, domain, walls) = initial_state(ctx)?;
    let net = NetworkSolver::new(law, wall_law, particles, domain, walls, q.params.clone())
        .map_err(anyhow::Error::new)?;
    let mut out = new_outputs(ctx)?;
    out.record_step(net.series_record(), Some(NetworkRecord::of(net.report())))?;
    if scene.snapshot_interval > 0.0 {
        out.snapshot_bytes(net.time(), &vtu(&net).map_err(out.io())?)?;
    }
    if scene.checkpoint_interval > 0.0 {
        out.checkpoint_network(&net, false)?;
    }
    Ok((Stage::QuasiStatic(Box::new(net)), out))
}

/// Runs the scene with the quasi-static settings `q`.
pub(super) fn run<L: ContactModel, W: ContactModel>(
    ctx: &Run<'_>,
    law: L,
    wall_law: W,
    q: &QuasiStatic,
) -> Result<Summary, Failure> {
    let scene = ctx.scene;
    let mut meter = Meter::new(0.0, 0.25);
    let started = Instant::now();
    let (stage, mut out) = begin(ctx, law, wall_law.clone(), q)?;
    let mut net = match stage {
        Stage::QuasiStatic(net) => *net,
        Stage::Dynamic(mut solver) => {
            // The dynamic solver through compaction and the blend, to exactly the ramp's end.
            let stop = dynamic_loop(ctx, &mut solver, &mut out, &mut meter, Some(q.from))?;
            if !matches!(stop, Stop::Finished) {
                meter.done();
                if !matches!(stop, Stop::Interrupted(_)) {
                    finish_outputs(
                        scene,
                        &mut out,
                        (sinterdem::solver::output::SeriesRecord::of(&solver), None),
                        || {
                            let mut bytes = Vec::new();
                            sinterdem::solver::output::write_vtu(&mut bytes, &solver).map(|()| bytes)
                        },
                    )?;
                }
                return Ok(Summary {
                    steps: solver.steps(),
                    wall_seconds: started.elapsed().as_secs_f64(),
                    dt_range: out.progress.dt_range,
                    snapshots: out.progress.snapshots.len(),
                    records: out.progress.records,
                    quasi_static: None,
                    stop,
                });
            }
            NetworkSolver::from_dynamic(&solver, wall_law, q.params.clone()).map_err(anyhow::Error::new)?
        }
    };
    let from = net.time();
    out.progress.quasi_static.get_or_insert(Totals {
        from,
        ..Totals::default()
    });
    let mut stop = Stop::Finished;
    while net.time() < scene.end_time * (1.0 - 1e-12) {
        let p = &out.progress;
        let mut next = scene.end_time.min(p.next_series);
        if scene.snapshot_interval > 0.0 {
            next = next.min(p.next_snapshot);
        }
        if let Err(e) = step_to(ctx, &mut net, next, &mut out) {
            stop = Stop::Failed(e.into());
            break;
        }
        let t = net.time();
        if t >= out.progress.next_series * (1.0 - 1e-12) {
            out.record_step(net.series_record(), Some(NetworkRecord::of(net.report())))?;
            advance_past(&mut out.progress.next_series, t, scene.series_interval);
        }
        if scene.snapshot_interval > 0.0 && t >= out.progress.next_snapshot * (1.0 - 1e-12) {
            out.snapshot_bytes(t, &vtu(&net).map_err(out.io())?)?;
            advance_past(&mut out.progress.next_snapshot, t, scene.snapshot_interval);
        }
        if checkpoint_due(ctx, &out, t) {
            advance_past(&mut out.progress.next_checkpoint, t, scene.checkpoint_interval);
            out.checkpoint_network(&net, false)?;
        }
        let signal = ctx.signal.load(Ordering::Relaxed);
        if signal != 0 {
            out.checkpoint_network(&net, false)?;
            stop = Stop::Interrupted(signal);
            break;
        }
        show_progress(&mut meter, t, net.relative_density(), scene.end_time);
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    meter.done();
    if !matches!(stop, Stop::Interrupted(_)) {
        finish_outputs(
            scene,
            &mut out,
            (net.series_record(), Some(NetworkRecord::of(net.report()))),
            || vtu(&net),
        )?;
        if matches!(stop, Stop::Finished) {
            out.checkpoint_network(&net, true)?;
        }
    }
    Ok(Summary {
        steps: net.steps(),
        wall_seconds,
        dt_range: out.progress.dt_range,
        snapshots: out.progress.snapshots.len(),
        quasi_static: out.progress.quasi_static,
        records: out.progress.records,
        stop,
    })
}

/// Whether a step that ended at `t` passed the next checkpoint time.
fn checkpoint_due(ctx: &Run<'_>, out: &Outputs<'_>, t: f64) -> bool {
    let interval = ctx.scene.checkpoint_interval;
    interval > 0.0 && t >= out.progress.next_checkpoint * (1.0 - 1e-12)
}

/// Steps the network one accepted step at a time to exactly `t`, adding each step's figures
/// to the run's totals and its length to the outputs' step range; returns early, after a
/// step, once the run's signal is raised or a checkpoint is due (the caller writes it and
/// calls again: the steps do not depend on where the calls end).
fn step_to<L: ContactModel, W: ContactModel>(
    ctx: &Run<'_>,
    net: &mut NetworkSolver<L, W>,
    t: f64,
    out: &mut Outputs<'_>,
) -> Result<(), sinterdem::network::NetworkError> {
    while net.time() < t && ctx.signal.load(Ordering::Relaxed) == 0 {
        let (t0, steps) = (net.time(), net.steps());
        net.step_toward(t)?;
        if net.steps() == steps {
            break;
        }
        let dt = net.time() - t0;
        let p = &mut out.progress;
        p.dt_range = (p.dt_range.0.min(dt), p.dt_range.1.max(dt));
        let r = net.report();
        let totals = p.quasi_static.get_or_insert_default();
        totals.steps += 1;
        totals.rejected += u64::from(r.rejected);
        totals.newton_iterations += u64::from(r.newton_iterations);
        totals.linear_iterations += r.linear_iterations;
        totals.max_residual = totals.max_residual.max(r.residual);
        if checkpoint_due(ctx, out, net.time()) {
            break;
        }
    }
    Ok(())
}
