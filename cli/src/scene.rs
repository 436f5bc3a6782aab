//! `sinterdem scene FILE.toml`: runs a scene of the bundled solver from a TOML file: a seeded
//! packing in a periodic box and/or between walls, one contact law, a temperature history,
//! moving or servo-controlled punches.
//!
//! Writes under `results/<scene name>/` (the directory is configurable): `series.csv` (one
//! row per `series_interval` of simulated time, the columns of
//! `sinterdem::solver::output::SeriesWriter`), `snapshot_NNNNN.vtu` every
//! `snapshot_interval` plus `snapshots.pvd` (open it in ParaView for the time series),
//! `chart.svg` (the scene's key curve, chosen by `chart_x` / `chart_y`) and `checkpoint.bin`
//! every `checkpoint_interval`, which `--resume` continues from, byte for byte as if the run
//! had not stopped (`docs/reliability.md`, "Restart and outputs": the order of the writes that makes every
//! kill point recoverable). Every key of a scene file is documented in `docs/scenes.md`. Exit
//! status 2 on bad input (a missing file, an unknown key, a value out of range, a packing that
//! cannot be generated, a directory held by a live run or by an earlier run's outputs, a
//! checkpoint of another run), 1 when the run itself fails (what was written so far stays),
//! 130 or 143 after SIGINT or SIGTERM (a checkpoint written).

mod checkpoint;
pub(crate) mod files;
mod quasi;

use crate::chart;
use crate::failure::{Failure, input};
use crate::input::read_toml;
use crate::progress::Progress as Meter;
use anyhow::{Context as _, anyhow};
use checkpoint::{Identity, Progress, Saved};
use files::{Lock, write_atomic};
use sinterdem::ContactModel;
use sinterdem::neighbour::Domain;
use sinterdem::network::NetworkSolver;
use sinterdem::solver::Solver;
use sinterdem::solver::output::{NetworkRecord, SeriesRecord, SeriesWriter, write_pvd, write_vtu};
use sinterdem::solver::packing::Packing;
use sinterdem::solver::{Particles, Wall};
use sinterdem::spec::{LawVisitor, Model, PackingSource, Scene, SceneSpec, WallLaw};
use std::fs::File;
use std::io::{BufWriter, Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Options of `sinterdem scene`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (every key: docs/scenes.md; examples in examples/scenes/).
    #[arg(value_name = "FILE.toml")]
    file: PathBuf,
    /// Continue the scene from its last checkpoint (`checkpoint.bin` in its output
    /// directory), with the same scene file: the outputs come out as an uninterrupted run's.
    #[arg(long, conflicts_with = "overwrite")]
    resume: bool,
    /// Replace the outputs of an earlier run of the scene (without it such a directory is
    /// refused).
    #[arg(long)]
    overwrite: bool,
}

/// How the run ended.
enum Stop {
    /// At `end_time`, every output written.
    Finished,
    /// The solver failed; what was written so far stays.
    Failed(anyhow::Error),
    /// By this signal, after a checkpoint.
    Interrupted(usize),
}

/// What the run reports at the end.
struct Summary {
    steps: u64,
    wall_seconds: f64,
    dt_range: (f64, f64),
    records: Vec<SeriesRecord>,
    snapshots: usize,
    /// The quasi-static solver's totals, for a quasi-static run.
    quasi_static: Option<quasi::Totals>,
    stop: Stop,
}

/// The scene file at `path`, named after it when it gives no name.
fn load(path: &Path) -> anyhow::Result<Scene> {
    let stem = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy());
    let base = path.parent().unwrap_or(Path::new(""));
    read_toml::<SceneSpec>(path, "scene file")?
        .build_in(&stem, base)
        .map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The run of a scene, handed the scene's law.
struct Run<'a> {
    scene: &'a Scene,
    packing: &'a Packing,
    dir: &'a Path,
    identity: &'a Identity,
    resume: bool,
    /// The number of the signal that asks the run to stop (0: none yet).
    signal: &'a AtomicUsize,
}

impl LawVisitor for Run<'_> {
    type Output = Result<Summary, Failure>;

    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        match &self.scene.wall_law {
            WallLaw::KelvinVoigt(wall_law) => run(&self, law, *wall_law),
            _ => run(&self, law.clone(), law),
        }
    }
}

/// The files of a run and where they stand.
struct Outputs<'a> {
    dir: &'a Path,
    identity: &'a Identity,
    series: SeriesWriter<BufWriter<File>>,
    progress: Progress,
}

impl Outputs<'_> {
    fn io(&self) -> impl Fn(std::io::Error) -> anyhow::Error + use<> {
        let dir = self.dir.display().to_string();
        move |e| anyhow::Error::new(e).context(format!("writing under {dir}"))
    }

    /// Appends a row of the dynamic solver, flushed whole to the file.
    fn record<L: ContactModel, W: ContactModel>(&mut self, solver: &Solver<L, W>) -> anyhow::Result<()> {
        self.record_row(SeriesRecord::of(solver))
    }

    /// Appends the row `r`, flushed whole to the file.
    fn record_row(&mut self, r: SeriesRecord) -> anyhow::Result<()> {
        self.record_step(r, None)
    }

    /// Appends the row `r` with the quasi-static figures `step` (for a row of the dynamic
    /// solver `None`: in a quasi-static series its quasi-static cells stay empty), flushed
    /// whole to the file.
    fn record_step(&mut self, r: SeriesRecord, step: Option<NetworkRecord>) -> anyhow::Result<()> {
        let io = self.io();
        match &step {
            Some(n) => self.series.write_network(&r, n),
            None => self.series.write(&r),
        }
        .map_err(&io)?;
        self.series.flush().map_err(&io)?;
        self.progress.records.push(r);
        if self.series.has_network_columns() {
            self.progress.network.push(step);
        }
        Ok(())
    }

    /// Writes the next snapshot, then the PVD that lists it.
    fn snapshot<L: ContactModel, W: ContactModel>(&mut self, solver: &Solver<L, W>) -> anyhow::Result<()> {
        let io = self.io();
        let mut bytes = Vec::new();
        write_vtu(&mut bytes, solver).map_err(io)?;
        self.snapshot_bytes(solver.time(), &bytes)
    }

    /// Writes the next snapshot, the VTU `bytes` of time `t`, then the PVD that lists it.
    fn snapshot_bytes(&mut self, t: f64, bytes: &[u8]) -> anyhow::Result<()> {
        let file = files::snapshot_name(self.progress.snapshots.len());
        write_atomic(self.dir, &file, bytes)?;
        self.progress.snapshots.push((t, file));
        write_pvd_file(self.dir, &self.progress.snapshots)
    }

    /// Writes the checkpoint of this moment of the dynamic solver.
    fn checkpoint<L: ContactModel, W: ContactModel>(
        &mut self,
        solver: &Solver<L, W>,
        finished: bool,
    ) -> anyhow::Result<()> {
        self.write_checkpoint(&Saved::Dynamic(solver.checkpoint()), finished)
    }

    /// Writes the checkpoint of this moment of the quasi-static solver.
    fn checkpoint_network<L: ContactModel, W: ContactModel>(
        &mut self,
        net: &NetworkSolver<L, W>,
        finished: bool,
    ) -> anyhow::Result<()> {
        self.write_checkpoint(&Saved::QuasiStatic(net.checkpoint()), finished)
    }

    /// Writes the checkpoint `saved` of this moment: the series synced to disk first, so the
    /// checkpoint never counts a byte the file could lose.
    fn write_checkpoint<S: serde::Serialize, WS: serde::Serialize>(
        &mut self,
        saved: &Saved<S, WS>,
        finished: bool,
    ) -> anyhow::Result<()> {
        let io = self.io();
        let out = self.series.get_mut();
        out.flush().map_err(&io)?;
        out.get_ref().sync_data().map_err(&io)?;
        self.progress.series_bytes = out.stream_position().map_err(io)?;
        self.progress.finished = finished;
        let bytes = checkpoint::encode(self.identity, &self.progress, saved)?;
        write_atomic(self.dir, checkpoint::FILE, &bytes)
    }
}

/// The PVD of `snapshots` (none while there are none).
fn write_pvd_file(dir: &Path, snapshots: &[(f64, String)]) -> anyhow::Result<()> {
    if snapshots.is_empty() {
        return Ok(());
    }
    let mut bytes = Vec::new();
    write_pvd(&mut bytes, snapshots)?;
    write_atomic(dir, files::PVD, &bytes)
}

/// The solver, the outputs and the schedule of a new run, with its first row, snapshot and
/// checkpoint written.
fn start<'a, L: ContactModel, W: ContactModel>(
    ctx: &Run<'a>,
    law: L,
    wall_law: W,
) -> anyhow::Result<(Solver<L, W>, Outputs<'a>)> {
    let (particles, domain, walls) = initial_state(ctx)?;
    let solver = Solver::with_wall_law(law, wall_law, particles, domain, walls, ctx.scene.solver_params())?;
    let mut out = new_outputs(ctx)?;
    out.record(&solver)?;
    if ctx.scene.snapshot_interval > 0.0 {
        out.snapshot(&solver)?;
    }
    if ctx.scene.checkpoint_interval > 0.0 {
        out.checkpoint(&solver, false)?;
    }
    Ok((solver, out))
}

/// The spheres, box and walls the scene starts from.
fn initial_state(ctx: &Run<'_>) -> anyhow::Result<(Particles, Domain, Vec<Wall>)> {
    let (scene, packing) = (ctx.scene, ctx.packing);
    let particles = scene
        .packing
        .particles(packing, scene.density, scene.mass_scaling)?;
    let domain = packing.domain()?;
    let walls = scene
        .walls
        .iter()
        .map(|(face, motion)| packing.face_wall(*face, motion.clone()))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((particles, domain, walls))
}

/// A new `series.csv` (its header written) and the output schedule from the start.
fn new_outputs<'a>(ctx: &Run<'a>) -> anyhow::Result<Outputs<'a>> {
    let scene = ctx.scene;
    let path = ctx.dir.join(files::SERIES);
    let file = File::create(&path).with_context(|| format!("cannot write {}", path.display()))?;
    let series = match scene.model {
        Model::QuasiStatic(_) => {
            SeriesWriter::with_network_columns(BufWriter::new(file), &scene.wall_names())?
        }
        _ => SeriesWriter::with_wall_names(BufWriter::new(file), &scene.wall_names())?,
    };
    Ok(Outputs {
        dir: ctx.dir,
        identity: ctx.identity,
        series,
        progress: Progress {
            series_bytes: 0,
            records: Vec::new(),
            network: Vec::new(),
            quasi_static: None,
            snapshots: Vec::new(),
            next_series: scene.series_interval,
            next_snapshot: scene.snapshot_interval,
            next_checkpoint: scene.checkpoint_interval,
            dt_range: (f64::INFINITY, 0.0),
            finished: false,
        },
    })
}

/// The progress and solver state of the scene's checkpoint. Whatever is wrong with it (a
/// state that does not decode) is bad input: nothing has been written yet.
fn read_checkpoint<S: serde::de::DeserializeOwned, WS: serde::de::DeserializeOwned>(
    ctx: &Run<'_>,
) -> Result<(Progress, Saved<S, WS>), Failure> {
    checkpoint::read(&ctx.dir.join(checkpoint::FILE), ctx.identity).map_err(input)
}

/// A checkpoint's solver state that the solver refused on restore: bad input, nothing
/// written yet.
fn refused_state(ctx: &Run<'_>, e: impl std::error::Error + Send + Sync + 'static) -> Failure {
    let path = ctx.dir.join(checkpoint::FILE);
    input(anyhow::Error::new(e).context(format!("{}: the solver state", path.display())))
}

/// Refuses a restored solver of `particles` particles and `walls` walls that does not fit
/// the scene's packing: bad input, nothing written yet.
fn check_fits(ctx: &Run<'_>, particles: usize, walls: usize) -> Result<(), Failure> {
    let (n, w) = (ctx.packing.radii.len(), ctx.scene.walls.len());
    if (particles, walls) != (n, w) {
        return Err(input(anyhow!(
            "{}: the solver state holds {particles} particles and {walls} walls, the scene {n} and {w}: \
             it is not a checkpoint of this scene's packing",
            ctx.dir.join(checkpoint::FILE).display()
        )));
    }
    Ok(())
}

/// A state of the wrong solver in the checkpoint: bad input.
fn wrong_solver(ctx: &Run<'_>, found: &str, expected: &str) -> Failure {
    input(anyhow!(
        "{}: it holds the {found} solver's state, where this scene continues with the {expected} solver",
        ctx.dir.join(checkpoint::FILE).display()
    ))
}

/// Says on stderr where a resumed run goes on from: time `t`, step `steps`, with which solver.
fn announce(ctx: &Run<'_>, t: f64, steps: u64, solver: &str) {
    eprintln!(
        "scene {}: resumed from the checkpoint at t = {t:.6e} s, step {steps}, with the {solver}",
        ctx.scene.name
    );
}

/// The outputs of the checkpoint `progress`, the directory rolled back to it.
fn resume_outputs<'a>(ctx: &Run<'a>, progress: Progress) -> anyhow::Result<Outputs<'a>> {
    let file = files::roll_back(ctx.dir, &progress, |s| write_pvd_file(ctx.dir, s))?;
    let (out, names, rows) = (
        BufWriter::new(file),
        ctx.scene.wall_names(),
        progress.records.len(),
    );
    let series = match ctx.scene.model {
        Model::QuasiStatic(_) => SeriesWriter::resume_with_network_columns(out, &names, rows)?,
        _ => SeriesWriter::resume(out, &names, rows)?,
    };
    Ok(Outputs {
        dir: ctx.dir,
        identity: ctx.identity,
        series,
        progress,
    })
}

/// The dynamic solver and outputs of the checkpoint, the directory rolled back to it.
fn resume<'a, L: ContactModel, W: ContactModel>(
    ctx: &Run<'a>,
    law: L,
    wall_law: W,
) -> Result<(Solver<L, W>, Outputs<'a>), Failure> {
    let (progress, saved) = read_checkpoint::<L::State, W::State>(ctx)?;
    let Saved::Dynamic(saved) = saved else {
        return Err(wrong_solver(ctx, "quasi-static", "dynamic"));
    };
    let solver = Solver::restore_with_wall_law(law, wall_law, saved).map_err(|e| refused_state(ctx, e))?;
    check_fits(ctx, solver.particles().len(), solver.walls().len())?;
    announce(ctx, solver.time(), solver.steps(), "dynamic solver");
    Ok((solver, resume_outputs(ctx, progress)?))
}

/// The run, monomorphised for the scene's law and wall law.
fn run<L: ContactModel, W: ContactModel>(ctx: &Run<'_>, law: L, wall_law: W) -> Result<Summary, Failure> {
    if let Model::QuasiStatic(q) = &ctx.scene.model {
        return quasi::run(ctx, law, wall_law, q);
    }
    let (mut solver, mut out) = if ctx.resume {
        resume(ctx, law, wall_law)?
    } else {
        start(ctx, law, wall_law)?
    };
    let mut meter = Meter::new(0.0, 0.25);
    let started = Instant::now();
    let stop = dynamic_loop(ctx, &mut solver, &mut out, &mut meter, None)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    meter.done();
    if !matches!(stop, Stop::Interrupted(_)) {
        finish_outputs(ctx.scene, &mut out, (SeriesRecord::of(&solver), None), || {
            let mut bytes = Vec::new();
            write_vtu(&mut bytes, &solver).map(|()| bytes)
        })?;
        if matches!(stop, Stop::Finished) {
            out.checkpoint(&solver, true)?;
        }
    }
    Ok(Summary {
        steps: solver.steps(),
        wall_seconds,
        dt_range: out.progress.dt_range,
        snapshots: out.progress.snapshots.len(),
        records: out.progress.records,
        quasi_static: None,
        stop,
    })
}

/// The last row and snapshot of a run that was not interrupted, unless the last ones written
/// are of this moment already, and the chart. `last` is the row of now, `vtu` the snapshot's
/// bytes.
fn finish_outputs(
    scene: &Scene,
    out: &mut Outputs<'_>,
    last: (SeriesRecord, Option<NetworkRecord>),
    vtu: impl FnOnce() -> std::io::Result<Vec<u8>>,
) -> anyhow::Result<()> {
    let (last, step_figures) = last;
    let (time, step) = (last.time, last.step);
    if out.progress.records.last().is_none_or(|r| r.step != step) {
        out.record_step(last, step_figures)?;
    }
    let last_snapshot = out.progress.snapshots.last();
    if scene.snapshot_interval > 0.0 && last_snapshot.is_none_or(|s| s.0 != time) {
        let bytes = vtu().map_err(out.io())?;
        out.snapshot_bytes(time, &bytes)?;
    }
    write_chart(scene, &out.progress.records, &out.progress.network, out.dir)
}

/// Moves the next series, snapshot or checkpoint time `next` past `t` by `interval`s.
fn advance_past(next: &mut f64, t: f64, interval: f64) {
    while *next <= t * (1.0 + 1e-12) {
        *next += interval;
    }
}

/// The dynamic solver's loop to the end of the run, or with `handover` to exactly that time
/// (the last step shortened to land on it), writing the outputs as it goes.
fn dynamic_loop<L: ContactModel, W: ContactModel>(
    ctx: &Run<'_>,
    solver: &mut Solver<L, W>,
    out: &mut Outputs<'_>,
    meter: &mut Meter,
    handover: Option<f64>,
) -> anyhow::Result<Stop> {
    let scene = ctx.scene;
    let until = handover.unwrap_or(scene.end_time);
    // Stop within a small fraction of a step of the end time rather than one step past it.
    while solver.time() < until * (1.0 - 1e-12) {
        let dt = solver.dt();
        let p = &mut out.progress;
        p.dt_range = (p.dt_range.0.min(dt), p.dt_range.1.max(dt));
        let stepped = match handover {
            Some(t) => solver.step_until(t).map(drop),
            None => solver.step(),
        };
        if let Err(e) = stepped {
            return Ok(Stop::Failed(e.into()));
        }
        let t = solver.time();
        if t >= out.progress.next_series * (1.0 - 1e-12) {
            out.record(solver)?;
            advance_past(&mut out.progress.next_series, t, scene.series_interval);
        }
        if scene.snapshot_interval > 0.0 && t >= out.progress.next_snapshot * (1.0 - 1e-12) {
            out.snapshot(solver)?;
            advance_past(&mut out.progress.next_snapshot, t, scene.snapshot_interval);
        }
        if scene.checkpoint_interval > 0.0 && t >= out.progress.next_checkpoint * (1.0 - 1e-12) {
            advance_past(&mut out.progress.next_checkpoint, t, scene.checkpoint_interval);
            out.checkpoint(solver, false)?;
        }
        let signal = ctx.signal.load(Ordering::Relaxed);
        if signal != 0 {
            out.checkpoint(solver, false)?;
            return Ok(Stop::Interrupted(signal));
        }
        if solver.steps().is_multiple_of(64) {
            show_progress(meter, t, solver.relative_density(), scene.end_time);
        }
    }
    Ok(Stop::Finished)
}

/// The progress bar at time `t`, density `density`, of a run to `end_time`.
fn show_progress(meter: &mut Meter, t: f64, density: f64, end_time: f64) {
    let frac = (t / end_time).clamp(0.0, 1.0);
    meter.show(frac, |elapsed| {
        let left = if frac > 0.0 {
            elapsed * (1.0 - frac) / frac
        } else {
            0.0
        };
        format!("t = {t:.3e} s  density {density:.4}  {elapsed:.1} s (about {left:.0} s left) ")
    });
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

/// The chart of the rows `records`; `network` holds the quasi-static figures of each row
/// (empty in a dynamic run), for a chart of the quasi-static columns.
fn write_chart(
    scene: &Scene,
    records: &[SeriesRecord],
    network: &[Option<NetworkRecord>],
    dir: &Path,
) -> anyhow::Result<()> {
    let names = scene.wall_names();
    let c = &scene.chart;
    let (x_label, x_scale) = axis(&c.x);
    let value = |k: usize, column: &str| {
        let r = &records[k];
        r.value(column, &names)
            .or_else(|| network.get(k).copied().flatten()?.value(column))
    };
    let series =
        c.y.iter()
            .enumerate()
            .map(|(k, y)| {
                let (_, y_scale) = axis(y);
                let points = (0..records.len())
                    .filter_map(|r| Some((value(r, &c.x)? * x_scale, value(r, y)? * y_scale)))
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
    write_atomic(dir, files::CHART, chart::render(&[panel]).as_bytes())
}

fn print_summary(scene: &Scene, packing: &Packing, s: &Summary, dir: &Path) {
    let first = &s.records[0];
    let last = s.records.last().expect("at least the initial record");
    let n = packing.radii.len();
    let origin = match &scene.packing {
        PackingSource::Data(d) => format!("from {}", d.path.display()),
        _ => format!(
            "{} sweeps, largest overlap {:.1e} r",
            packing.sweeps, packing.max_overlap
        ),
    };
    println!(
        "scene {}: {} law, {n} particles, packing fraction {:.3} ({origin})",
        scene.name,
        scene.law.name(),
        packing.fraction(),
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
    let stress_box = match &scene.model {
        Model::QuasiStatic(q) => q.params.box_stress.is_some(),
        _ => scene.box_control.is_some(),
    };
    if stress_box {
        // Isotropic: the linear strain of the box follows from the density ratio.
        let strain = (first.relative_density / last.relative_density).cbrt() - 1.0;
        println!(
            "  box servo: linear strain {strain:.4e}, mean stress at the end {:.4e} Pa",
            last.mean_stress
        );
    }
    if let Some(q) = &s.quasi_static {
        println!(
            "  quasi-static from t = {:.4e} s: {} steps ({} refused), {} Newton and {} linear iterations, \
             force-balance residual at most {:.3e}",
            q.from, q.steps, q.rejected, q.newton_iterations, q.linear_iterations, q.max_residual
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
    refuse_scene_among_outputs(&args.file, &dir).map_err(input)?;
    let _lock = Lock::take(&dir).map_err(input)?;
    let text = std::fs::read(&args.file).with_context(|| format!("cannot read {}", args.file.display()))?;
    let identity = Identity::of(&scene, &text);
    let saved = dir.join(checkpoint::FILE);
    if args.resume {
        if !saved.is_file() {
            return Err(input(anyhow!(
                "{} holds no checkpoint to resume from (a run writes one every [output] checkpoint_interval, and when interrupted)",
                dir.display()
            )));
        }
        let progress = checkpoint::read_progress(&saved, &identity).map_err(input)?;
        if progress.finished {
            println!(
                "scene {}: the run in {} is finished (t = {:.4e} s); nothing to resume",
                scene.name,
                dir.display(),
                progress.records.last().map_or(0.0, |r| r.time)
            );
            return Ok(());
        }
    } else {
        let earlier = files::earlier_outputs(&dir)?;
        if !earlier.is_empty() && !args.overwrite {
            return Err(input(anyhow!(
                "{} holds the outputs of an earlier run ({}): pass --resume to continue it, or --overwrite to replace it",
                dir.display(),
                earlier.join(", ")
            )));
        }
        files::clear(&dir)?;
    }
    // SIGINT and SIGTERM only raise a flag; the loop finishes its step, checkpoints and stops.
    let signal = Arc::new(AtomicUsize::new(0));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)
            .context("cannot install the signal handlers")?;
    }
    let summary = scene.law.visit(Run {
        scene: &scene,
        packing: &packing,
        dir: &dir,
        identity: &identity,
        resume: args.resume,
        signal: &signal,
    })?;
    print_summary(&scene, &packing, &summary, &dir);
    match summary.stop {
        Stop::Finished => Ok(()),
        Stop::Failed(e) => Err(e.context("the run stopped").into()),
        Stop::Interrupted(sig) => {
            let t = summary.records.last().map_or(0.0, |r| r.time);
            let steps = summary.steps;
            let error = anyhow!(
                "interrupted by signal {sig} at t = {t:.6e} s after step {steps}: checkpoint written to {}; continue with --resume",
                saved.display()
            );
            Err(Failure {
                status: 128 + sig as u8,
                error,
            })
        }
    }
}

/// The scene file must not be one of the files the run writes (through links too).
fn refuse_scene_among_outputs(file: &Path, dir: &Path) -> anyhow::Result<()> {
    let (Ok(file), Ok(dir)) = (file.canonicalize(), dir.canonicalize()) else {
        return Ok(());
    };
    if file.parent() == Some(dir.as_path()) {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let ours = [
            files::SERIES,
            files::PVD,
            files::CHART,
            files::LOCK,
            checkpoint::FILE,
        ];
        if ours.contains(&name.as_str()) || (name.starts_with("snapshot_") && name.ends_with(".vtu")) {
            anyhow::bail!(
                "the scene file {} is one of the outputs the run writes",
                file.display()
            );
        }
    }
    Ok(())
}
