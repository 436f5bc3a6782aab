//! The two-sphere collision: restitution and contact-time errors against the time step and the
//! wall time, for each integrator and the resolved contact, clipped and unclipped, with LAMMPS
//! beside them where `lmp` and the deck are given.

use super::Options;
use super::deck::{self as collision, Deck, Method, Outcome};
use super::measure::{self, Csv, e, median_time};
use crate::chart::{self, COLORS, Panel, Series, Style};
use sinterdem::reference::convergence_order;
use std::path::Path;

/// Steps per unclipped contact time swept by the collision study.
const STEPS_PER_CONTACT: [f64; 7] = [20.0, 37.0, 74.0, 148.0, 296.0, 592.0, 1184.0];
/// The peers' step: t_c/74.
const PEER_STEPS: f64 = 74.0;

/// Phase-averaged errors of one method at one step.
#[derive(Debug, Clone, Copy, Default)]
struct CollisionPoint {
    dt: f64,
    /// Mean relative restitution error over the onset phases.
    e_mean: f64,
    /// Largest |relative restitution error| over the phases.
    e_max: f64,
    /// Mean relative contact-time error.
    tc_mean: f64,
    /// Largest |relative contact-time error|.
    tc_max: f64,
    /// Median wall time per collision in s, one collision at a time (NaN for LAMMPS).
    wall: f64,
    /// Median wall time per collision in s, 256 collisions side by side (NaN for LAMMPS).
    wall_batch: f64,
    /// Steps per collision (mean over phases).
    steps: f64,
}

fn summarise(deck: &Deck, clipped: bool, dt: f64, outcomes: &[Outcome]) -> CollisionPoint {
    let (e_ref, tc_ref) = deck.reference(clipped);
    let n = outcomes.len() as f64;
    let de: Vec<f64> = outcomes.iter().map(|o| o.restitution / e_ref - 1.0).collect();
    let dtc: Vec<f64> = outcomes.iter().map(|o| o.contact_time / tc_ref - 1.0).collect();
    CollisionPoint {
        dt,
        e_mean: de.iter().sum::<f64>() / n,
        e_max: de.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        tc_mean: dtc.iter().sum::<f64>() / n,
        tc_max: dtc.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        wall: f64::NAN,
        wall_batch: f64::NAN,
        steps: 0.0,
    }
}

/// Onset phases within a step: `(j + 1/2)/n`, never on a step.
fn phases(n: usize) -> Vec<f64> {
    (0..n).map(|j| (j as f64 + 0.5) / n as f64).collect()
}

/// Runs the deck in LAMMPS at every step and phase (several processes at a time).
fn lammps_points(
    file: Option<&Path>,
    deck: &Deck,
    clipped: bool,
    dts: &[f64],
    phases: &[f64],
) -> Option<Vec<CollisionPoint>> {
    let file = file.filter(|f| f.is_file())?;
    if !collision::lammps_available() {
        return None;
    }
    let scratch = std::env::temp_dir().join(format!("sinterdem_work_precision_{}", std::process::id()));
    std::fs::create_dir_all(&scratch).ok()?;
    let jobs: Vec<(usize, f64)> = dts
        .iter()
        .enumerate()
        .flat_map(|(i, &dt)| phases.iter().map(move |&p| (i, deck.gap(dt, p))))
        .collect();
    let results: Vec<Result<Outcome, String>> = std::thread::scope(|s| {
        let chunks: Vec<_> = jobs
            .chunks(jobs.len().div_ceil(16))
            .map(|chunk| {
                let (file, scratch) = (file, &scratch);
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(i, gap)| collision::run_lammps(file, deck, clipped, dts[i], gap, scratch))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        chunks
            .into_iter()
            .flat_map(|h| h.join().expect("LAMMPS thread"))
            .collect()
    });
    let _ = std::fs::remove_dir_all(&scratch);
    let mut points = Vec::new();
    for (i, &dt) in dts.iter().enumerate() {
        let outcomes: Vec<Outcome> = jobs
            .iter()
            .zip(&results)
            .filter(|((j, _), _)| *j == i)
            .filter_map(|(_, r)| match r {
                Ok(o) => Some(*o),
                Err(err) => {
                    eprintln!("LAMMPS run failed at dt = {dt:e}: {err}");
                    None
                }
            })
            .collect();
        if !outcomes.is_empty() {
            points.push(summarise(deck, clipped, dt, &outcomes));
        }
    }
    Some(points)
}

/// [`lammps_points`], an error when the deck was given and `lmp` ran but every run failed:
/// the LAMMPS rows asked for would be missing from a study that reports success.
fn lammps_points_checked(
    file: Option<&Path>,
    deck: &Deck,
    clipped: bool,
    dts: &[f64],
    phases: &[f64],
) -> anyhow::Result<Option<Vec<CollisionPoint>>> {
    match lammps_points(file, deck, clipped, dts, phases) {
        Some(points) if points.is_empty() => Err(anyhow::anyhow!(
            "every LAMMPS run of --lammps-deck {} failed (see the messages above)",
            file.map(|f| f.display().to_string()).unwrap_or_default()
        )),
        other => Ok(other),
    }
}

pub fn collision_study(options: &Options) -> anyhow::Result<()> {
    let deck = Deck::PEER;
    let exact = deck.collision();
    let tc = exact.contact_time_unclipped();
    let n_phases = options
        .phases
        .map_or(if options.quick { 8 } else { 32 }, |n| n as usize);
    let reps = if options.quick { 5 } else { 41 };
    let ph = phases(n_phases);
    // The wall time does not depend on the phase count; more phases only sharpen the means.
    let timed = phases(n_phases.min(32));
    // LAMMPS at the same onset phases: the error is a sawtooth in the phase (the contact lasts
    // a whole number of steps), so a coarser set of phases would not average to the same mean.
    let lammps_ph = ph.clone();
    let dts: Vec<f64> = STEPS_PER_CONTACT.iter().map(|n| tc / n).collect();
    eprintln!(
        "collision: m* = {:.6e} kg, omega0 = {:.6e} 1/s, xi = {:.6}, t_c = {:.6e} s, e = {:.6} \
         (clipped: t_c = {:.6e} s, e = {:.6}); t_c/74 = {:.6e} s",
        deck.m_eff(),
        exact.omega0(),
        exact.damping_ratio,
        tc,
        exact.restitution_unclipped(),
        exact.contact_time_clipped(),
        exact.restitution_clipped(),
        tc / PEER_STEPS
    );
    let mut csv = Csv::new(
        "law,method,dt_s,steps_per_tc,e_err_mean,e_err_max_abs,tc_err_mean,tc_err_max_abs,wall_s_per_collision,wall_s_per_collision_batch256,steps_per_collision",
    );
    // (clipped, method name) -> points
    let mut all: Vec<(bool, String, Vec<CollisionPoint>)> = Vec::new();
    for clipped in [false, true] {
        let law = deck.law(clipped);
        for method in Method::ALL {
            let mut points = Vec::new();
            for &dt in &dts {
                let runs: Vec<(Outcome, u64)> = ph
                    .iter()
                    .map(|&p| collision::collide(&deck, &law, method, dt, p))
                    .collect();
                let outcomes: Vec<Outcome> = runs.iter().map(|r| r.0).collect();
                let mut point = summarise(&deck, clipped, dt, &outcomes);
                point.steps = runs.iter().map(|r| r.1 as f64).sum::<f64>() / runs.len() as f64;
                let batch = median_time(reps, || {
                    let mut acc = 0.0;
                    for &p in &timed {
                        acc += collision::collide(&deck, &law, method, dt, p).0.restitution;
                    }
                    acc
                });
                point.wall = batch / timed.len() as f64;
                // Side by side: every phase repeated to 256 pairs, as many steps for every method.
                let batch_phases: Vec<f64> = (0..256).map(|j| timed[j % timed.len()]).collect();
                let steps = ((deck.gap(dt, 1.0) / deck.v0 + 1.05 * tc) / dt).ceil() as u64;
                let batch = median_time(reps.div_ceil(4), || {
                    collision::collide_batch(&deck, &law, method, dt, &batch_phases, steps)
                });
                point.wall_batch = batch / batch_phases.len() as f64;
                points.push(point);
            }
            all.push((clipped, method.name().to_string(), points));
        }
        if let Some(points) =
            lammps_points_checked(options.lammps_deck.as_deref(), &deck, clipped, &dts, &lammps_ph)?
        {
            all.push((
                clipped,
                format!("LAMMPS {}", collision::lammps_style(clipped)),
                points,
            ));
        } else {
            eprintln!("no --lammps-deck FILE or no lmp installed: LAMMPS points skipped");
        }
    }
    for (clipped, name, points) in &all {
        for p in points {
            csv.row(&[
                if *clipped { "clipped" } else { "unclipped" }.into(),
                name.clone(),
                e(p.dt),
                format!("{:.1}", tc / p.dt),
                e(p.e_mean),
                e(p.e_max),
                e(p.tc_mean),
                e(p.tc_max),
                e(p.wall),
                e(p.wall_batch),
                format!("{:.2}", p.steps),
            ]);
        }
    }
    csv.write(&options.out.join("collision.csv"))?;

    // Report: errors at t_c/74, orders over the four smallest steps, cost against VV.
    println!(
        "\n## Collision (in.collision), errors at dt = t_c/74 = {:.4e} s (the unclipped t_c, \
         also for the clipped runs), means over {n_phases} onset phases",
        tc / PEER_STEPS
    );
    println!(
        "| law | method | e error mean | e error max | t_c error mean | t_c error max | order e | order t_c | cost vs VV, one pair | cost vs VV, 256 pairs |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (clipped, name, points) in &all {
        let at = points
            .iter()
            .position(|p| (tc / p.dt - PEER_STEPS).abs() < 0.5)
            .unwrap_or(0);
        let p = points[at];
        let tail = &points[points.len().saturating_sub(4)..];
        let order_e = convergence_order(&tail.iter().map(|q| (q.dt, q.e_mean)).collect::<Vec<_>>());
        let order_t = convergence_order(&tail.iter().map(|q| (q.dt, q.tc_mean)).collect::<Vec<_>>());
        let vv = all
            .iter()
            .find(|(c, n, _)| c == clipped && n == "velocity-verlet")
            .map(|x| x.2[at])
            .unwrap_or_default();
        println!(
            "| {} | {name} | {:+.4} % | {:.4} % | {:+.4} % | {:.4} % | {order_e:.2} | {order_t:.2} | {:.3} | {:.3} |",
            if *clipped { "clipped" } else { "unclipped" },
            100.0 * p.e_mean,
            100.0 * p.e_max,
            100.0 * p.tc_mean,
            100.0 * p.tc_max,
            p.wall / vv.wall,
            p.wall_batch / vv.wall_batch
        );
    }

    // Charts.
    let color = |name: &str| -> &'static str {
        match name {
            "symplectic-euler" => COLORS[2],
            "velocity-verlet" => COLORS[0],
            "predicted-verlet" => COLORS[3],
            "predicted-verlet+resolved" => COLORS[1],
            _ => "#000000",
        }
    };
    let series = |clipped: bool, value: &dyn Fn(&CollisionPoint) -> (f64, f64)| -> Vec<Series> {
        all.iter()
            .filter(|(c, _, _)| *c == clipped)
            .map(|(_, name, pts)| {
                let points: Vec<(f64, f64)> = pts
                    .iter()
                    .map(value)
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                let lammps = name.starts_with("LAMMPS");
                Series::new(
                    name.clone(),
                    points,
                    if lammps {
                        Style::Markers
                    } else {
                        Style::LineMarkers
                    },
                    color(name),
                )
            })
            .filter(|s| !s.points.is_empty())
            .collect()
    };
    let mut panels = Vec::new();
    for (clipped, label) in [(false, "unclipped"), (true, "clipped (no tension)")] {
        panels.push(Panel {
            title: format!("restitution, {label}"),
            x_label: "time step dt (s)".into(),
            y_label: "|mean relative error of e|".into(),
            log_x: true,
            log_y: true,
            series: series(clipped, &|p| (p.dt, p.e_mean.abs())),
        });
    }
    for (clipped, label) in [(false, "unclipped"), (true, "clipped (no tension)")] {
        panels.push(Panel {
            title: format!("contact time, {label}"),
            x_label: "time step dt (s)".into(),
            y_label: "|mean relative error of t_c|".into(),
            log_x: true,
            log_y: true,
            series: series(clipped, &|p| (p.dt, p.tc_mean.abs())),
        });
    }
    let rows = vec![chart::render(&panels[..2]), chart::render(&panels[2..])];
    crate::paths::write_atomic(
        &options.out.join("collision.svg"),
        measure::stack(&rows).as_bytes(),
    )?;

    let mut cost = Vec::new();
    for (clipped, label) in [(false, "unclipped"), (true, "clipped (no tension)")] {
        cost.push(Panel {
            title: format!("restitution error vs cost, {label}"),
            x_label: "wall time per collision, 256 side by side (s)".into(),
            y_label: "|mean relative error of e|".into(),
            log_x: true,
            log_y: true,
            series: series(clipped, &|p| (p.wall_batch, p.e_mean.abs())),
        });
        cost.push(Panel {
            title: format!("worst onset phase, {label}"),
            x_label: "time step dt (s)".into(),
            y_label: "max over phases |relative error of e|".into(),
            log_x: true,
            log_y: true,
            series: series(clipped, &|p| (p.dt, p.e_max)),
        });
    }
    let rows = vec![chart::render(&cost[..2]), chart::render(&cost[2..])];
    crate::paths::write_atomic(
        &options.out.join("collision_cost.svg"),
        measure::stack(&rows).as_bytes(),
    )?;
    Ok(())
}
