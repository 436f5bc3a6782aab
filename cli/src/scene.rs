//! `sinterdem scene FILE.toml`: runs a scene of the bundled solver from a TOML file: a seeded
//! packing in a periodic box and/or between walls, one contact law, a temperature history,
//! moving or servo-controlled punches.
//!
//! Writes under `results/<scene name>/` (the directory is configurable): `series.csv` (one
//! row per `series_interval` of simulated time, the columns of
//! `sinterdem::solver::output::SeriesWriter`), `snapshot_NNNNN.vtu` every
//! `snapshot_interval` plus `snapshots.pvd` (open it in ParaView for the time series), and
//! `chart.svg` (the scene's key curve, chosen by `chart_x` / `chart_y`). Every key of a scene
//! file is documented in `docs/scenes.md`. Exit status 2 on bad input (a missing file, an
//! unknown key, a value out of range, a packing that cannot be generated; nothing is
//! written), 1 when the run itself fails (what was written so far stays).

use crate::chart;
use crate::failure::{Failure, input};
use crate::input::read_toml;
use crate::progress::Progress;
use anyhow::{Context as _, anyhow};
use sinterdem::ContactModel;
use sinterdem::solver::Solver;
use sinterdem::solver::output::{SeriesRecord, SeriesWriter, write_pvd, write_vtu};
use sinterdem::solver::packing::Packing;
use sinterdem::spec::{LawVisitor, Scene, SceneSpec};
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `sinterdem scene`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (every key: docs/scenes.md; examples in examples/scenes/).
    #[arg(value_name = "FILE.toml")]
    file: PathBuf,
}

/// What the run reports at the end.
struct Summary {
    steps: u64,
    wall_seconds: f64,
    dt_range: (f64, f64),
    records: Vec<SeriesRecord>,
    snapshots: usize,
    failure: Option<anyhow::Error>,
}

fn create(path: &Path) -> anyhow::Result<BufWriter<File>> {
    File::create(path)
        .map(BufWriter::new)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The scene file at `path`, named after it when it gives no name.
fn load(path: &Path) -> anyhow::Result<Scene> {
    let stem = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy());
    read_toml::<SceneSpec>(path, "scene file")?
        .build(&stem)
        .map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The run of a scene, handed the scene's law.
struct Run<'a> {
    scene: &'a Scene,
    packing: &'a Packing,
    dir: &'a Path,
}

impl LawVisitor for Run<'_> {
    type Output = anyhow::Result<Summary>;

    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        run(self.scene, law, self.packing, self.dir)
    }
}

/// The run loop, monomorphised for the scene's law.
fn run<L: ContactModel>(scene: &Scene, law: L, packing: &Packing, dir: &Path) -> anyhow::Result<Summary> {
    let io = |e: std::io::Error| anyhow::Error::new(e).context(format!("writing under {}", dir.display()));
    let particles = packing.particles(scene.density, scene.mass_scaling)?;
    let domain = packing.domain()?;
    let walls = scene
        .walls
        .iter()
        .map(|(face, motion)| packing.face_wall(*face, motion.clone()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut solver = Solver::new(law, particles, domain, walls, scene.solver_params())?;
    let mut series =
        SeriesWriter::with_wall_names(create(&dir.join("series.csv"))?, &scene.wall_names()).map_err(io)?;
    let mut records = Vec::new();
    let mut snapshots: Vec<(f64, String)> = Vec::new();
    let snapshot = |solver: &Solver<L>, snapshots: &mut Vec<(f64, String)>| -> anyhow::Result<()> {
        let file = format!("snapshot_{:05}.vtu", snapshots.len());
        let mut out = create(&dir.join(&file))?;
        write_vtu(&mut out, solver).map_err(io)?;
        out.flush().map_err(io)?;
        snapshots.push((solver.time(), file));
        Ok(())
    };
    let record = |solver: &Solver<L>, series: &mut SeriesWriter<_>, records: &mut Vec<SeriesRecord>| {
        let r = SeriesRecord::of(solver);
        series.write(&r).map_err(io)?;
        records.push(r);
        anyhow::Ok(())
    };
    record(&solver, &mut series, &mut records)?;
    if scene.snapshot_interval > 0.0 {
        snapshot(&solver, &mut snapshots)?;
    }
    let mut next_series = scene.series_interval;
    let mut next_snapshot = scene.snapshot_interval;
    let mut progress = Progress::new(0.0, 0.25);
    let started = Instant::now();
    let mut dt_range = (f64::INFINITY, 0.0f64);
    let mut failure = None;
    // Stop within a small fraction of a step of the end time rather than one step past it.
    while solver.time() < scene.end_time * (1.0 - 1e-12) {
        let dt = solver.dt();
        dt_range = (dt_range.0.min(dt), dt_range.1.max(dt));
        if let Err(e) = solver.step() {
            failure = Some(e.into());
            break;
        }
        let t = solver.time();
        if t >= next_series * (1.0 - 1e-12) {
            record(&solver, &mut series, &mut records)?;
            while next_series <= t * (1.0 + 1e-12) {
                next_series += scene.series_interval;
            }
        }
        if scene.snapshot_interval > 0.0 && t >= next_snapshot * (1.0 - 1e-12) {
            snapshot(&solver, &mut snapshots)?;
            while next_snapshot <= t * (1.0 + 1e-12) {
                next_snapshot += scene.snapshot_interval;
            }
        }
        if solver.steps() % 64 == 0 {
            let density = solver.relative_density();
            let frac = (t / scene.end_time).clamp(0.0, 1.0);
            progress.show(frac, |elapsed| {
                let left = if frac > 0.0 {
                    elapsed * (1.0 - frac) / frac
                } else {
                    0.0
                };
                format!("t = {t:.3e} s  density {density:.4}  {elapsed:.1} s (about {left:.0} s left) ")
            });
        }
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    progress.done();
    if records.last().is_none_or(|r| r.step != solver.steps()) {
        record(&solver, &mut series, &mut records)?;
    }
    if scene.snapshot_interval > 0.0 && snapshots.last().is_none_or(|s| s.0 != solver.time()) {
        snapshot(&solver, &mut snapshots)?;
    }
    series.flush().map_err(io)?;
    if !snapshots.is_empty() {
        let mut pvd = create(&dir.join("snapshots.pvd"))?;
        write_pvd(&mut pvd, &snapshots).map_err(io)?;
        pvd.flush().map_err(io)?;
    }
    Ok(Summary {
        steps: solver.steps(),
        wall_seconds,
        dt_range,
        records,
        snapshots: snapshots.len(),
        failure,
    })
}

/// Unit and scale of a series column on the chart.
fn axis(column: &str) -> (String, f64) {
    let (unit, scale) = if column.ends_with("_pressure") {
        ("MPa", 1e-6)
    } else if column.ends_with("_force") {
        ("N", 1.0)
    } else if column.ends_with("_position") || column == "mean_overlap" || column == "mean_neck_radius" {
        ("um", 1e6)
    } else if column == "time" || column == "dt" {
        ("s", 1.0)
    } else if column.ends_with("_energy") || column == "wall_work" {
        ("J", 1.0)
    } else if column == "temperature" {
        ("K", 1.0)
    } else {
        ("", 1.0)
    };
    let label = if unit.is_empty() {
        column.replace('_', " ")
    } else {
        format!("{} [{unit}]", column.replace('_', " "))
    };
    (label, scale)
}

fn write_chart(scene: &Scene, records: &[SeriesRecord], path: &Path) -> anyhow::Result<()> {
    let names = scene.wall_names();
    let c = &scene.chart;
    let (x_label, x_scale) = axis(&c.x);
    let series =
        c.y.iter()
            .enumerate()
            .map(|(k, y)| {
                let (_, y_scale) = axis(y);
                let points = records
                    .iter()
                    .filter_map(|r| Some((r.value(&c.x, &names)? * x_scale, r.value(y, &names)? * y_scale)))
                    .collect();
                chart::Series::new(
                    y.replace('_', " "),
                    points,
                    chart::Style::Line,
                    chart::COLORS[k % chart::COLORS.len()],
                )
            })
            .collect();
    // One column: its own label; several: their common last word and unit ("pressure [MPa]").
    let y_label = if c.y.len() == 1 {
        axis(&c.y[0]).0
    } else {
        let (label, _) = axis(&c.y[0]);
        let last_word = |col: &str| col.rsplit('_').next().unwrap_or(col).to_owned();
        let word = last_word(&c.y[0]);
        let unit = label.rsplit_once(" [").map(|(_, u)| format!(" [{u}"));
        if c.y.iter().all(|col| last_word(col) == word) {
            format!("{word}{}", unit.unwrap_or_default())
        } else {
            unit.map_or_else(|| "value".to_owned(), |u| format!("value{u}"))
        }
    };
    let panel = chart::Panel {
        title: c.title.clone(),
        x_label,
        y_label,
        log_x: c.log_x,
        log_y: c.log_y,
        series,
    };
    std::fs::write(path, chart::render(&[panel])).with_context(|| format!("cannot write {}", path.display()))
}

fn print_summary(scene: &Scene, packing: &Packing, s: &Summary, dir: &Path) {
    let first = &s.records[0];
    let last = s.records.last().expect("at least the initial record");
    let n = packing.radii.len();
    println!(
        "scene {}: {} law, {n} particles, packing fraction {:.3} ({} sweeps, largest overlap {:.1e} r)",
        scene.name,
        scene.law.name(),
        packing.fraction(),
        packing.sweeps,
        packing.max_overlap
    );
    println!(
        "  {} steps to t = {:.4e} s, dt in [{:.3e}, {:.3e}] s, {:.2} s wall time ({:.3e} particle-steps/s)",
        s.steps,
        last.time,
        s.dt_range.0,
        s.dt_range.1,
        s.wall_seconds,
        s.steps as f64 * n as f64 / s.wall_seconds.max(1e-9)
    );
    println!(
        "  relative density {:.4} -> {:.4}, coordination {:.2} -> {:.2}, mean neck radius {:.4e} -> {:.4e} m",
        first.relative_density,
        last.relative_density,
        first.coordination,
        last.coordination,
        first.mean_neck_radius,
        last.mean_neck_radius
    );
    for (k, name) in scene.wall_names().iter().enumerate() {
        let (lo, hi) = s
            .records
            .iter()
            .map(|r| r.walls[k].pressure)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p), b.max(p))
            });
        println!(
            "  wall {name:<6} pressure in [{:.4e}, {:.4e}] Pa, at the end {:.4e} Pa, moved {:.4e} m",
            lo,
            hi,
            last.walls[k].pressure,
            last.walls[k].position - first.walls[k].position
        );
    }
    if scene.box_control.is_some() {
        // Isotropic: the linear strain of the box follows from the density ratio.
        let strain = (first.relative_density / last.relative_density).cbrt() - 1.0;
        println!(
            "  box servo: linear strain {strain:.4e}, mean stress at the end {:.4e} Pa",
            last.mean_stress
        );
    }
    // The quasi-static monitor of a mass-scaled run: kinetic over elastic energy, where the
    // packing carries load (before it jams the ratio means nothing).
    let ratio = |r: &SeriesRecord| r.kinetic_energy / r.elastic_energy;
    let second_half = s
        .records
        .iter()
        .filter(|r| r.time >= 0.5 * last.time && r.elastic_energy > 0.0)
        .map(ratio)
        .fold(0.0, f64::max);
    println!(
        "  kinetic/elastic energy at most {second_half:.3e} over the second half of the run, {:.3e} at the end",
        if last.elastic_energy > 0.0 {
            ratio(last)
        } else {
            f64::NAN
        }
    );
    println!(
        "  wrote {}/series.csv ({} rows), {} snapshots, chart.svg",
        dir.display(),
        s.records.len(),
        s.snapshots
    );
}

/// Loads, checks and generates the scene (bad input: exit status 2), then runs it.
pub fn main(args: &Args) -> Result<(), Failure> {
    let scene = load(&args.file).map_err(input)?;
    let t0 = Instant::now();
    let packing = scene
        .packing
        .generate()
        .map_err(|e| input(anyhow!("{}: [packing] {e}", args.file.display())))?;
    eprintln!(
        "scene {}: packing of {} spheres at fraction {:.3} in {:.2} s",
        scene.name,
        packing.radii.len(),
        packing.fraction(),
        t0.elapsed().as_secs_f64()
    );
    let dir = scene.output_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // Old snapshots of an earlier run of the same scene would mix with the new ones.
    if let Ok(entries) = std::fs::read_dir(&dir) {
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with("snapshot_") && name.ends_with(".vtu") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    let summary = scene.law.visit(Run {
        scene: &scene,
        packing: &packing,
        dir: &dir,
    })?;
    write_chart(&scene, &summary.records, &dir.join("chart.svg"))?;
    print_summary(&scene, &packing, &summary, &dir);
    match summary.failure {
        None => Ok(()),
        Some(e) => Err(e.context("the run stopped").into()),
    }
}
