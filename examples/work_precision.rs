//! Speed against accuracy, and where the methods fail (issue 4).
//!
//! ```sh
//! cargo run --release --example work_precision [-- --quick]
//! ```
//!
//! Writes CSV tables and SVG charts into `docs/charts/`:
//!
//! 1. `collision.{csv,svg}`, `collision_cost.svg`: the Kelvin-Voigt two-sphere collision of the
//!    LAMMPS peer deck (`../shared/peers/lammps/in.collision`): restitution and contact-time
//!    errors against the time step and against the wall time per collision, for each crate
//!    integrator and the resolved contact, clipped and unclipped, averaged over the phase of the
//!    contact onset within a step; with LAMMPS (`gran/hooke`, with and without `limit_damping`)
//!    at the same steps where `lmp` is installed.
//! 2. `maxwell.{csv,svg}`: the Maxwell element under constant and sinusoidal velocity, error
//!    against cost for the four update schemes.
//! 3. `sintering.{csv,svg}`: two-particle free sintering to `a/R = 0.5`, error in the time to
//!    reach it against wall time, dynamic model (several steps and mass scalings) and
//!    quasi-static model (several tolerances), against `pair::exact`.
//! 4. `stability_map.{csv,svg}`: measured stable and unstable points in the plane
//!    (`omega dt`, `dt/tau`) for every particle integrator and Maxwell scheme, with the
//!    predicted boundaries.
//!
//! Timings are medians of repeated runs with the results passed through `black_box`.
//! `--quick` uses fewer points and repetitions (a smoke run; its charts are not for committing),
//! `--out DIR` writes elsewhere, `--only collision|maxwell|sintering|map` runs one study.

#[path = "support/chart.rs"]
mod chart;
#[path = "support/collision.rs"]
mod collision;
#[path = "support/measure.rs"]
mod measure;

use chart::{COLORS, Panel, Series, Style};
use collision::{Deck, Method, Outcome};
use measure::{Csv, e, fit_order, median_time};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{self, DynamicOptions, PairError, PairSetup, QuasiStaticOptions, Sample, Summary};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::stability::{oscillator_critical_step, rate_spring_critical_step};
use sinterdem::{
    ContactModel, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Sintering, SinteringParams, Step,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options from the command line.
struct Options {
    quick: bool,
    out: PathBuf,
    only: Option<String>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut options = Options {
        quick: false,
        out: Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/charts"),
        only: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => options.quick = true,
            "--out" => options.out = args.next().ok_or("--out needs a folder")?.into(),
            "--only" => options.only = Some(args.next().ok_or("--only needs a study name")?),
            other => {
                return Err(format!(
                    "unknown argument {other:?} (expected --quick, --out DIR or --only collision|maxwell|sintering|map)"
                )
                .into());
            }
        }
    }
    std::fs::create_dir_all(&options.out)?;
    let start = Instant::now();
    type Study = fn(&Options) -> Result<(), Box<dyn std::error::Error>>;
    let studies: [(&str, Study); 4] = [
        ("collision", collision_study),
        ("maxwell", maxwell_study),
        ("sintering", sintering_study),
        ("map", stability_map),
    ];
    for (name, study) in studies {
        if options.only.as_deref().is_none_or(|o| o == name) {
            study(&options)?;
            eprintln!("[{:.1} s] {name} done", start.elapsed().as_secs_f64());
        }
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 1. The two-sphere collision
// ------------------------------------------------------------------------------------------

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
fn lammps_points(deck: &Deck, clipped: bool, dts: &[f64], phases: &[f64]) -> Option<Vec<CollisionPoint>> {
    let file = collision::deck_path()?;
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
                let (file, scratch) = (&file, &scratch);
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

fn collision_study(options: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let deck = Deck::PEER;
    let tc = deck.tc_unclipped();
    let n_phases = if options.quick { 8 } else { 32 };
    let reps = if options.quick { 5 } else { 41 };
    let ph = phases(n_phases);
    // LAMMPS at the same onset phases: the error is a sawtooth in the phase (the contact lasts
    // a whole number of steps), so a coarser set of phases would not average to the same mean.
    let lammps_ph = ph.clone();
    let dts: Vec<f64> = STEPS_PER_CONTACT.iter().map(|n| tc / n).collect();
    eprintln!(
        "collision: m* = {:.6e} kg, omega0 = {:.6e} 1/s, xi = {:.6}, t_c = {:.6e} s, e = {:.6} \
         (clipped: t_c = {:.6e} s, e = {:.6}); t_c/74 = {:.6e} s",
        deck.m_eff(),
        deck.omega0(),
        deck.xi(),
        tc,
        deck.e_unclipped(),
        deck.tc_clipped(),
        deck.e_clipped(),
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
                    for &p in &ph {
                        acc += collision::collide(&deck, &law, method, dt, p).0.restitution;
                    }
                    acc
                });
                point.wall = batch / ph.len() as f64;
                // Side by side: every phase repeated to 256 pairs, as many steps for every method.
                let batch_phases: Vec<f64> = (0..256).map(|j| ph[j % ph.len()]).collect();
                let steps = ((deck.gap(dt, 1.0) / deck.v0 + 1.05 * tc) / dt).ceil() as u64;
                let batch = median_time(reps.div_ceil(4), || {
                    collision::collide_batch(&deck, &law, method, dt, &batch_phases, steps)
                });
                point.wall_batch = batch / batch_phases.len() as f64;
                points.push(point);
            }
            all.push((clipped, method.name().to_string(), points));
        }
        if let Some(points) = lammps_points(&deck, clipped, &dts, &lammps_ph) {
            all.push((
                clipped,
                format!("LAMMPS {}", collision::lammps_style(clipped)),
                points,
            ));
        } else {
            eprintln!("lmp or the peer deck not found: LAMMPS points skipped");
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
        "\n## Collision (in.collision), errors at dt = t_c/74 = {:.4e} s",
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
        let order_e = fit_order(&tail.iter().map(|q| (q.dt, q.e_mean)).collect::<Vec<_>>());
        let order_t = fit_order(&tail.iter().map(|q| (q.dt, q.tc_mean)).collect::<Vec<_>>());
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
    std::fs::write(options.out.join("collision.svg"), measure::stack(&rows))?;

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
    std::fs::write(options.out.join("collision_cost.svg"), measure::stack(&rows))?;
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 2. The Maxwell element under prescribed velocity
// ------------------------------------------------------------------------------------------

/// A prescribed overlap history of the Maxwell element and its exact force (`k = eta = 1`,
/// so `tau = 1`).
#[derive(Clone, Copy)]
enum Loading {
    /// `v = 1`, from `F_M = 0`: `F = eta v (1 - e^{-t/tau})`, run to `5 tau`.
    Constant,
    /// `u = sin(w t)`, `w = 1/tau`: `F = k w tau/(1 + (w tau)^2) (cos wt + w tau sin wt - e^{-t/tau})`,
    /// run over two periods.
    Sinusoid,
}

impl Loading {
    fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant velocity",
            Self::Sinusoid => "sinusoidal velocity",
        }
    }
    fn end(self) -> f64 {
        match self {
            Self::Constant => 5.0,
            Self::Sinusoid => 4.0 * std::f64::consts::PI,
        }
    }
    fn overlap(self, t: f64) -> f64 {
        match self {
            Self::Constant => t,
            Self::Sinusoid => t.sin(),
        }
    }
    fn force(self, t: f64) -> f64 {
        match self {
            Self::Constant => 1.0 - (-t).exp(),
            Self::Sinusoid => 0.5 * (t.cos() + t.sin() - (-t).exp()),
        }
    }
}

/// Drives the element through `loading` with step `dt` (the law sees the step-mean velocity
/// `(u_{n+1} - u_n)/dt`, as a Verlet code has it) and returns the largest error of `F_M`
/// relative to the force scale `eta v_max = 1`.
fn drive_maxwell(law: &Maxwell, loading: Loading, dt: f64) -> f64 {
    let n = (loading.end() / dt).round() as usize;
    let mut state = MaxwellState::default();
    let mut worst: f64 = 0.0;
    let mut u_prev = loading.overlap(0.0);
    for i in 1..=n {
        let t = i as f64 * dt;
        let u = loading.overlap(t);
        let kin = Kinematics::new(10.0 + u, (u - u_prev) / dt, 1.0, 1.0, 1.0, 1.0);
        let step = Step::new(dt, t, 293.0).expect("valid step");
        let f = law.evaluate(&kin, &mut state, &step);
        worst = worst.max((f.viscous - loading.force(t)).abs());
        u_prev = u;
    }
    worst
}

fn maxwell_study(options: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let ratios: &[f64] = if options.quick {
        &[1.0, 0.1, 0.01]
    } else {
        &[1.9, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001]
    };
    let reps = if options.quick { 3 } else { 15 };
    let mut csv = Csv::new("loading,scheme,dt_over_tau,max_error,wall_s");
    let mut panels = Vec::new();
    println!("\n## Maxwell element: observed orders (dt/tau <= 0.1)");
    println!("| loading | scheme | order | error at dt = 0.1 tau | error at dt = 0.01 tau |");
    println!("|---|---|---|---|---|");
    for loading in [Loading::Constant, Loading::Sinusoid] {
        let mut series = Vec::new();
        for (i, scheme) in MaxwellScheme::ALL.into_iter().enumerate() {
            let law = Maxwell::new(MaxwellParams {
                stiffness: Stiffness::Constant(1.0),
                viscosity: 1.0,
                scheme,
                elastic_damping: Damping::None,
            })?;
            let mut pts = Vec::new();
            for &r in ratios {
                let err = drive_maxwell(&law, loading, r);
                let wall = median_time(reps, || drive_maxwell(&law, loading, r));
                csv.row(&[loading.name().into(), scheme.name().into(), e(r), e(err), e(wall)]);
                pts.push((r, err, wall));
            }
            let fit: Vec<(f64, f64)> = pts.iter().filter(|p| p.0 <= 0.1).map(|p| (p.0, p.1)).collect();
            let at = |x: f64| {
                pts.iter()
                    .find(|p| (p.0 - x).abs() < 1e-12)
                    .map_or(f64::NAN, |p| p.1)
            };
            println!(
                "| {} | {} | {:.2} | {:.3e} | {:.3e} |",
                loading.name(),
                scheme.name(),
                fit_order(&fit),
                at(0.1),
                at(0.01)
            );
            // Errors at round-off are drawn at 1e-16 so that the exact scheme stays on the chart.
            let points = pts.iter().map(|p| (p.2, p.1.max(1e-16))).collect();
            series.push(Series::new(scheme.name(), points, Style::LineMarkers, COLORS[i]));
        }
        panels.push(Panel {
            title: format!("Maxwell element, {}", loading.name()),
            x_label: "wall time per run (s)".into(),
            y_label: "max |F_M - exact| / (eta v_max)".into(),
            log_x: true,
            log_y: true,
            series,
        });
    }
    csv.write(&options.out.join("maxwell.csv"))?;
    std::fs::write(options.out.join("maxwell.svg"), chart::render(&panels))?;
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 3. Two-particle free sintering to a/R = 0.5
// ------------------------------------------------------------------------------------------

/// Radius of both particles, m (MODEL.md §7).
const SINTER_RADIUS: f64 = 10e-6;
/// Initial neck `a0/R` and target `a/R`.
const NECK_START: f64 = 0.1;
const NECK_TARGET: f64 = 0.5;
/// Maxwell spring of the sintering study, N/m: stiff, so that the elastic part `F_s/k` of the
/// overlap (which the rigid-spring reference does not have) is 1.5e-5 of it at `a/R = 0.5`.
const SINTER_STIFFNESS: f64 = 1.0e7;

/// First time in s at which the observed neck reaches `target` (m), interpolated linearly
/// between samples; NaN when it never does.
fn crossing(samples: &[(f64, f64)], target: f64) -> f64 {
    samples
        .windows(2)
        .find(|w| w[0].1 < target && w[1].1 >= target)
        .map_or(f64::NAN, |w| {
            let s = (target - w[0].1) / (w[1].1 - w[0].1);
            w[0].0 + s * (w[1].0 - w[0].0)
        })
}

/// Runs `model` (a two-particle run reporting its samples to the observer it is handed) once
/// for its result and `reps` times for its median wall time; returns the summary, the relative
/// error of the time at which the neck reaches `target` (m) against `t_ref` (s; NaN when it
/// never does) and the wall time in s.
fn neck_run(
    reps: usize,
    target: f64,
    t_ref: f64,
    model: impl Fn(&mut dyn FnMut(&Sample)) -> Result<Summary, PairError>,
) -> Result<(Summary, f64, f64), PairError> {
    let run = || {
        let mut samples = Vec::new();
        let summary = model(&mut |x: &Sample| samples.push((x.time, x.neck_radius)));
        (summary, crossing(&samples, target))
    };
    let (summary, t_hit) = run();
    let summary = summary?;
    let wall = median_time(reps, run);
    Ok((summary, t_hit / t_ref - 1.0, wall))
}

fn sintering_study(options: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let temperature = Schedule::temperature(1673.0)?;
    let physical = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(SINTER_STIFFNESS),
        ..SinteringParams::default()
    })?;
    let r = SINTER_RADIUS;
    let u0 = (NECK_START * r).powi(2) / physical.neck_kappa(&Kinematics::new(0.0, 0.0, r, r, 1.0, 1.0));
    let kin0 = Kinematics::new(u0, 0.0, r, r, 1.0, 1.0);
    // Time scaling (exact for this problem): one second of model time to the target neck.
    let t_physical = ExactNeck::new(&physical, &kin0, 0.0)?.time_at_neck(NECK_TARGET * r, &temperature);
    let law = Sintering::new(SinteringParams {
        time_scale: t_physical,
        ..*physical.params()
    })?;
    let exact = ExactNeck::new(&law, &kin0, 0.0)?;
    let t_ref = exact.time_at_neck(NECK_TARGET * r, &temperature);
    eprintln!(
        "sintering: a0/R = {NECK_START}, target a/R = {NECK_TARGET}, physical time {t_physical:.4e} s, \
         time scale {t_physical:.4e} -> reference time {t_ref:.6} s"
    );
    let setup = PairSetup {
        radii: [r, r],
        density: 5900.0,
        initial_overlap: u0,
        temperature: temperature.clone(),
        external_force: Schedule::new("external_force", 0.0, Sign::NonNegative)?,
    };
    let end = 1.2 * t_ref;
    let target = NECK_TARGET * r;
    let reps = if options.quick { 1 } else { 5 };
    let mut csv = Csv::new("model,mass_scaling,dt_s_or_tolerance,steps,time_error,wall_s,max_kinetic_ratio");
    let mut series = Vec::new();
    println!(
        "\n## Two-particle free sintering, a/R = {NECK_START} -> {NECK_TARGET} (reference t = {t_ref:.6} s)"
    );
    println!("| model | mass scaling | dt (s) or tolerance | steps | time error | wall (s) |");
    println!("|---|---|---|---|---|---|");
    let scalings: &[f64] = if options.quick {
        &[1e10]
    } else {
        &[1e8, 1e9, 1e10, 1e11]
    };
    // Safety factors on the elastic step 2/omega, below 1/sqrt(2): predicted Verlet on a
    // rate-form Maxwell spring is stable only to omega dt = sqrt(2) (see the stability map).
    let safeties: &[f64] = if options.quick { &[0.5] } else { &[0.6, 0.3, 0.15] };
    let mut report = |model: &str, scaling: f64, knob: f64, summary: &Summary, err: f64, wall: f64| {
        println!(
            "| {model} | {scaling:.0e} | {knob:.3e} | {} | {err:+.3e} | {wall:.3e} |",
            summary.steps
        );
        csv.row(&[
            model.into(),
            e(scaling),
            e(knob),
            summary.steps.to_string(),
            e(err),
            e(wall),
            e(summary.max_kinetic_ratio),
        ]);
    };
    for (i, &scaling) in scalings.iter().enumerate() {
        let mut pts = Vec::new();
        for &safety in safeties {
            let m = setup.masses(scaling)[0];
            let dt = safety
                * oscillator_critical_step(Integrator::PredictedVerlet, SINTER_STIFFNESS, 0.0, 0.5 * m);
            let opts = DynamicOptions {
                integrator: Integrator::PredictedVerlet,
                time_step: Some(dt),
                safety_factor: 0.5,
                mass_scaling: scaling,
                ..DynamicOptions::default()
            };
            let (summary, err, wall) = neck_run(reps, target, t_ref, |obs| {
                pair::dynamic(&setup, &law, &opts, end, obs)
            })?;
            if err.is_nan() {
                eprintln!(
                    "dynamic, mass x {scaling:.0e}, dt {dt:.3e} s: a/R = {NECK_TARGET} not reached by {end:.2} s \
                     (final overlap {:.3e} m, neck {:.3e} m, kinetic/elastic {:.3e})",
                    summary.last.overlap, summary.last.neck_radius, summary.max_kinetic_ratio
                );
            }
            report("dynamic", scaling, dt, &summary, err, wall);
            pts.push((wall, err.abs()));
        }
        series.push(Series::new(
            format!("dynamic, mass x {scaling:.0e}"),
            pts,
            Style::LineMarkers,
            COLORS[i],
        ));
    }
    let tolerances: &[f64] = if options.quick {
        &[1e-3]
    } else {
        &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]
    };
    let mut pts = Vec::new();
    for &tol in tolerances {
        let opts = QuasiStaticOptions {
            tolerance: tol,
            initial_step: None,
        };
        let (summary, err, wall) = neck_run(reps, target, t_ref, |obs| {
            pair::quasi_static(&setup, &law, &opts, end, obs)
        })?;
        report("quasi-static", 1.0, tol, &summary, err, wall);
        pts.push((wall, err.abs()));
    }
    series.push(Series::new(
        "quasi-static (tolerances)",
        pts,
        Style::LineMarkers,
        COLORS[3],
    ));
    csv.write(&options.out.join("sintering.csv"))?;
    let panel = Panel {
        title: format!("free sintering to a/R = {NECK_TARGET}"),
        x_label: "wall time (s)".into(),
        y_label: "|relative error of the time to reach it|".into(),
        log_x: true,
        log_y: true,
        series,
    };
    std::fs::write(options.out.join("sintering.svg"), chart::render(&[panel]))?;
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 4. Stability map of particle integrator x Maxwell scheme
// ------------------------------------------------------------------------------------------

/// Runs the oscillator `m u'' = -F_M` of one mass on a Maxwell contact (`omega dt = w` with
/// `omega = sqrt(k/m)`, `dt/tau = r`) for `n` steps from `u' = 1`, `F_M = 0`; true when it stays
/// bounded: finite, never beyond 1e6 times its starting scale, and no larger over the last
/// tenth of the run than 10 times over the first tenth.
fn maxwell_oscillator_stable(
    integrator: Integrator,
    scheme: MaxwellScheme,
    w: f64,
    r: f64,
    n: usize,
) -> bool {
    let (k, m): (f64, f64) = (1.0, 1.0);
    let dt = w / (k / m).sqrt();
    let law = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(k),
        viscosity: k * dt / r,
        scheme,
        elastic_damping: Damping::None,
    })
    .expect("valid Maxwell parameters");
    let (mut x, mut v, mut f, mut vf) = ([0.0], [1.0], [0.0], [1.0]);
    let mut state = MaxwellState::default();
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    let (mut early, mut late): (f64, f64) = (0.0, 0.0);
    // Force and momentum scales of the start: the spring's k v0/omega, the dashpot's eta v0.
    let scale = (k * m).sqrt().max(k * dt / r);
    for i in 0..n {
        integrator.begin_step(dt, &mut x, &mut v, &f, &[1.0 / m], &mut vf);
        // The contact never opens (a fixed positive overlap: the law's stiffness is constant),
        // so a blow-up cannot end itself by separating the particles.
        let kin = Kinematics {
            overlap: 1.0,
            normal_velocity: vf[0],
            effective_radius: 1.0,
            effective_mass: m,
            min_radius: 1.0,
        };
        let force = law.evaluate(&kin, &mut state, &step).total;
        f = [-force];
        integrator.end_step(dt, &mut v, &f, &[1.0 / m]);
        if !force.is_finite() || !x[0].is_finite() {
            return false;
        }
        let size = force.abs() + v[0].abs() * (k * m).sqrt();
        if size > 1e6 * scale {
            return false;
        }
        if i < n / 10 {
            early = early.max(size);
        } else if i >= n - n / 10 {
            late = late.max(size);
        }
    }
    late <= 10.0 * early
}

fn stability_map(options: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let (nw, nr, n) = if options.quick {
        (7, 7, 1000)
    } else {
        (13, 16, 3000)
    };
    let ws: Vec<f64> = (0..nw)
        .map(|i| 10f64.powf(-1.0 + 2.0 * i as f64 / (nw - 1) as f64))
        .collect();
    let rs: Vec<f64> = (0..nr)
        .map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / (nr - 1) as f64))
        .collect();
    let mut csv = Csv::new("integrator,scheme,omega_dt,dt_over_tau,stable");
    let mut rows = Vec::new();
    for integrator in Integrator::ALL {
        let mut panels = Vec::new();
        for scheme in MaxwellScheme::ALL {
            let (mut stable, mut unstable) = (Vec::new(), Vec::new());
            for &w in &ws {
                for &r in &rs {
                    let ok = maxwell_oscillator_stable(integrator, scheme, w, r, n);
                    csv.row(&[
                        integrator.name().into(),
                        scheme.name().into(),
                        e(w),
                        e(r),
                        (ok as u8).to_string(),
                    ]);
                    if ok { &mut stable } else { &mut unstable }.push((w, r));
                }
            }
            let (w_lo, w_hi, r_lo, r_hi) = (ws[0], ws[nw - 1], rs[0], rs[nr - 1]);
            // Elastic limit for tau >> dt: the integrator on the rate-form spring, omega dt = 2
            // (sqrt(2) for predicted Verlet, whose predicted velocity feeds the spring).
            let w_el = rate_spring_critical_step(integrator, 1.0, 1.0);
            let mut series = vec![
                Series::new("stable", stable, Style::Markers, COLORS[2]),
                Series::new("unstable", unstable, Style::Markers, COLORS[1]),
                Series::new(
                    format!("omega dt = {w_el:.3} (rate-form spring)"),
                    vec![(w_el, r_lo), (w_el, r_hi)],
                    Style::Dashed,
                    "#000000",
                ),
            ];
            // Viscous limit for dt >> tau (a dashpot eta = k tau seen with the integrator's
            // velocity): gamma dt = W^2/r < 2 (lagging velocity) or < 1 (predicted).
            let c = if integrator == Integrator::PredictedVerlet {
                1.0
            } else {
                2.0
            };
            let visc: Vec<(f64, f64)> = rs
                .iter()
                .map(|&r| ((c * r).sqrt(), r))
                .filter(|&(w, r)| w >= w_el && w <= w_hi && r >= 1.0)
                .collect();
            if matches!(scheme, MaxwellScheme::BackwardEuler | MaxwellScheme::Exponential) && visc.len() > 1 {
                series.push(Series::new(
                    format!("(omega dt)^2 = {c} dt/tau (dashpot)"),
                    visc,
                    Style::Dashed,
                    COLORS[4],
                ));
            }
            if scheme == MaxwellScheme::ForwardEuler {
                series.push(Series::new(
                    "dt/tau = 2 (forward Euler)",
                    vec![(w_lo, 2.0), (w_hi, 2.0)],
                    Style::Dashed,
                    COLORS[0],
                ));
            }
            panels.push(Panel {
                title: format!("{} + {}", integrator.name(), scheme.name()),
                x_label: "omega dt".into(),
                y_label: "dt / tau".into(),
                log_x: true,
                log_y: true,
                series,
            });
        }
        rows.push(chart::render(&panels));
    }
    csv.write(&options.out.join("stability_map.csv"))?;
    std::fs::write(options.out.join("stability_map.svg"), measure::stack(&rows))?;
    Ok(())
}
