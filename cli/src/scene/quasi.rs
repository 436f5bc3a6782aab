//! The run of a scene under `[numerics] model = "quasi-static"`: the quasi-static packing
//! solver from the start, or for a blend law the dynamic solver to the end of its ramp and the
//! quasi-static solver from there (`NetworkSolver::from_dynamic`). The outputs are those of a
//! dynamic run, and the series ends with the quasi-static columns (`NETWORK_SERIES`: the
//! residual and iterations of the step before each row; empty in the rows of the dynamic
//! solver before a hand-over); the series rows fall exactly on the output times. The quasi-static solver
//! writes no checkpoint: such a run cannot be resumed, and SIGINT/SIGTERM stop it after the
//! step under way, with the outputs written so far and a last row of that moment.

use super::{
    Meter, Outputs, Run, Stop, Summary, advance_past, dynamic_loop, finish_outputs, initial_state,
    new_outputs, show_progress, start,
};
use anyhow::anyhow;
use sinterdem::ContactModel;
use sinterdem::network::NetworkSolver;
use sinterdem::solver::output::{NetworkRecord, write_vtu_frame};
use sinterdem::spec::QuasiStatic;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// What the quasi-static solver did over the run.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Totals {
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

/// Runs the scene with the quasi-static settings `q`.
pub(super) fn run<L: ContactModel, W: ContactModel>(
    ctx: &Run<'_>,
    law: L,
    wall_law: W,
    q: &QuasiStatic,
) -> anyhow::Result<Summary> {
    let scene = ctx.scene;
    if ctx.resume {
        return Err(anyhow!(
            "--resume: a scene with [numerics] model = \"quasi-static\" writes no checkpoint to resume from"
        ));
    }
    let mut meter = Meter::new(0.0, 0.25);
    let started = Instant::now();
    let (mut net, mut out) = if q.from > 0.0 {
        // The dynamic solver through compaction and the blend, to exactly the ramp's end.
        let (mut solver, mut out) = start(ctx, law, wall_law.clone())?;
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
        let net = NetworkSolver::from_dynamic(&solver, wall_law, q.params.clone())?;
        (net, out)
    } else {
        let (particles, domain, walls) = initial_state(ctx)?;
        let net = NetworkSolver::new(law, wall_law, particles, domain, walls, q.params.clone())?;
        let mut out = new_outputs(ctx)?;
        out.record_step(net.series_record(), Some(NetworkRecord::of(net.report())))?;
        if scene.snapshot_interval > 0.0 {
            out.snapshot_bytes(net.time(), &vtu(&net).map_err(out.io())?)?;
        }
        (net, out)
    };
    let mut totals = Totals {
        from: net.time(),
        ..Totals::default()
    };
    let first_step = net.steps();
    let mut stop = Stop::Finished;
    while net.time() < scene.end_time * (1.0 - 1e-12) {
        let p = &out.progress;
        let mut next = scene.end_time.min(p.next_series);
        if scene.snapshot_interval > 0.0 {
            next = next.min(p.next_snapshot);
        }
        if let Err(e) = step_to(&mut net, next, &mut totals, &mut out, ctx.signal) {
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
        let signal = ctx.signal.load(Ordering::Relaxed);
        if signal != 0 {
            stop = Stop::Interrupted(signal);
            break;
        }
        show_progress(&mut meter, t, net.relative_density(), scene.end_time);
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    meter.done();
    totals.steps = net.steps() - first_step;
    // An interrupted quasi-static run has no checkpoint: its outputs are finished as they are.
    finish_outputs(
        scene,
        &mut out,
        (net.series_record(), Some(NetworkRecord::of(net.report()))),
        || vtu(&net),
    )?;
    Ok(Summary {
        steps: net.steps(),
        wall_seconds,
        dt_range: out.progress.dt_range,
        snapshots: out.progress.snapshots.len(),
        records: out.progress.records,
        quasi_static: Some(totals),
        stop,
    })
}

/// Steps the network one accepted step at a time to exactly `t`, adding each step's figures
/// to `totals` and its length to the outputs' step range; returns early, after a step, once
/// `signal` is raised.
fn step_to<L: ContactModel, W: ContactModel>(
    net: &mut NetworkSolver<L, W>,
    t: f64,
    totals: &mut Totals,
    out: &mut Outputs<'_>,
    signal: &std::sync::atomic::AtomicUsize,
) -> Result<(), sinterdem::network::NetworkError> {
    while net.time() < t && signal.load(Ordering::Relaxed) == 0 {
        let (t0, steps) = (net.time(), net.steps());
        net.step_toward(t)?;
        if net.steps() == steps {
            break;
        }
        let dt = net.time() - t0;
        let p = &mut out.progress;
        p.dt_range = (p.dt_range.0.min(dt), p.dt_range.1.max(dt));
        let r = net.report();
        totals.rejected += u64::from(r.rejected);
        totals.newton_iterations += u64::from(r.newton_iterations);
        totals.linear_iterations += r.linear_iterations;
        totals.max_residual = totals.max_residual.max(r.residual);
    }
    Ok(())
}
