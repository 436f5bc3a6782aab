//! Speed against accuracy at the packing level: what time and mass scaling cost the dynamic
//! solver in relative density, against the quasi-static solver (`sinterdem::network`) at a
//! tight tolerance, for the shipped hot-pressing and free-sintering scenes. Writes
//! `packing_precision.csv` and `packing_precision.svg` into the directory given (default
//! `docs/charts`).
//!
//! ```text
//! cargo run --release --example packing_precision -- docs/charts    # ~31 min on 2 shared cores
//! cargo run --release --example packing_precision -- /tmp/out --scenes hot_pressing \
//!     --count 100 --time-scales 1,4 --mass-scalings 1e5 --tolerances 1e-3 --reference 1e-4
//! ```
//!
//! Each scene is read from `examples/scenes/<name>.toml` and built through `sinterdem::spec`
//! (its packing, walls or box, law and process). What is compared is the **sintering stage
//! after the blend**: one dynamic run (the scene's time scale, the smallest mass scaling of
//! the grid) carries the packing through the compaction and the blend ramp to the ramp's end
//! `t_h` (the hand-over of a quasi-static scene). From that one state, checkpointed:
//!
//! - the quasi-static solver (`NetworkSolver::from_dynamic`) runs the scene's sintering stage
//!   at each `--tolerances` value and at `--reference` (the reference curve);
//! - the dynamic solver (restored from the checkpoint with the law at `time_scale = f s0`,
//!   `s0` the scene's, and every mass multiplied to the grid's mass scaling) runs the same
//!   *real* sintering time, `(end_time - t_h) s0`, in `(end_time - t_h) / f` of simulated time.
//!
//! Both record the relative density at `--points` equally spaced real times; the error of a
//! run is its largest difference from the reference over those times, and at the end. Wall
//! time is that of the sintering stage alone (the shared hand-over run is not counted). The
//! walls', the box's servo gains and all other settings are the scene's. A dynamic run that
//! fails (a blow-up) is written with its status and no error. When the reference does not run
//! through, the reference is the dynamic run with the smallest time and mass scaling, and the
//! chart's title says so.
//!
//! The table has one row per run: its solver and settings, status, wall time, steps, final
//! density, the two errors (empty for the reference and for a run that did not run through),
//! whether it is the reference, and `density_curve`, the relative density at the output
//! times, space-separated (all of them for a run that ran through).
//!
//! Options (`--name value`): `--scenes` (comma-separated scene names, default
//! `hot_pressing,free_sintering`), `--count` (spheres; default the scene's), `--time-scales`
//! (factors `f` on the scene's time scale, default `0.25,1,4,16`), `--mass-scalings`
//! (default `1e4,1e5,1e6,1e7`), `--tolerances` (quasi-static, default `1e-2,1e-3,1e-4`),
//! `--reference` (default `1e-5`), `--points` (default `30`), `--stage` (fraction of the
//! scene's sintering stage to run, in (0, 1], default 1), `--only dynamic|quasi-static|none`
//! with `--reuse FILE` (make only that solver's runs, or none, and take the others from an
//! earlier table of the same scenes, sizes and points: to redo the quasi-static side alone,
//! or to redraw the chart from a table that runs were appended to), `--handover-mass` (mass
//! scaling of the hand-over run, at most the grid's smallest; default the smallest), `--fresh`
//! (the quasi-static runs from fresh contact states with the blend's sintering law alone,
//! the servo pressure and box stress held at their hand-over values, instead of
//! `from_dynamic`).

use sinterdem::ContactModel;
use sinterdem::law::Law;
use sinterdem::network::{NetworkParams, NetworkSolver};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::WallMotion;
use sinterdem::solver::{Solver, SolverCheckpoint};
use sinterdem::spec::{Model, ModelKind, Scene, SceneSpec, WallLaw};
use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Sintering};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

type Error = Box<dyn std::error::Error>;
type BlendLaw = Blend<KelvinVoigt, Sintering>;

/// The options of a run of the program.
struct Options {
    out: PathBuf,
    scenes: Vec<String>,
    count: Option<usize>,
    time_scales: Vec<f64>,
    mass_scalings: Vec<f64>,
    tolerances: Vec<f64>,
    reference: f64,
    points: usize,
    stage: f64,
    /// Which solver's runs to make (`None`: both); the other's come from `reuse`.
    only: Option<String>,
    /// The quasi-static runs start from the hand-over's contact states (`false`) or, with the
    /// sintering law alone, from fresh ones (`true`, `--fresh`).
    fresh: bool,
    /// Mass scaling of the hand-over run (default: the smallest of `mass_scalings`).
    handover_mass: Option<f64>,
    /// An earlier `packing_precision.csv` to take the other solver's runs from.
    reuse: Option<PathBuf>,
}

fn list(v: &str, name: &str) -> Result<Vec<f64>, Error> {
    v.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or_else(|| format!("--{name} {v:?}: expected comma-separated finite values > 0").into())
        })
        .collect()
}

fn options() -> Result<Options, Error> {
    let mut o = Options {
        out: PathBuf::from("docs/charts"),
        scenes: vec!["hot_pressing".into(), "free_sintering".into()],
        count: None,
        time_scales: vec![0.25, 1.0, 4.0, 16.0],
        mass_scalings: vec![1e4, 1e5, 1e6, 1e7],
        tolerances: vec![1e-2, 1e-3, 1e-4],
        reference: 1e-5,
        points: 30,
        stage: 1.0,
        only: None,
        fresh: false,
        handover_mass: None,
        reuse: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let Some(name) = a.strip_prefix("--") else {
            o.out = PathBuf::from(a);
            continue;
        };
        if name == "fresh" {
            o.fresh = true;
            continue;
        }
        let v = args.next().ok_or_else(|| format!("--{name}: expected a value"))?;
        match name {
            "scenes" => o.scenes = v.split(',').map(|s| s.trim().to_owned()).collect(),
            "count" => {
                o.count = Some(
                    v.parse()
                        .map_err(|_| format!("--count {v:?}: expected a whole number"))?,
                )
            }
            "time-scales" => o.time_scales = list(&v, name)?,
            "mass-scalings" => o.mass_scalings = list(&v, name)?,
            "tolerances" => o.tolerances = list(&v, name)?,
            "reference" => o.reference = list(&v, name)?[0],
            "points" => {
                o.points = v
                    .parse()
                    .ok()
                    .filter(|&k| k >= 1)
                    .ok_or_else(|| format!("--points {v:?}: expected a whole number >= 1"))?;
            }
            "stage" => {
                o.stage = list(&v, name)?[0];
                if o.stage > 1.0 {
                    return Err(format!("--stage {v}: expected a value in (0, 1]").into());
                }
            }
            "only" => {
                if !["dynamic", "quasi-static", "none"].contains(&v.as_str()) {
                    return Err(
                        format!("--only {v:?}: expected \"dynamic\", \"quasi-static\" or \"none\"").into(),
                    );
                }
                o.only = Some(v);
            }
            "reuse" => o.reuse = Some(PathBuf::from(v)),
            "handover-mass" => o.handover_mass = Some(list(&v, name)?[0]),
            _ => return Err(format!("unknown option --{name}").into()),
        }
    }
    if o.only.is_some() != o.reuse.is_some() {
        return Err("--only and --reuse go together: the runs not made come from the earlier file".into());
    }
    Ok(o)
}

/// The fields of a CSV line, `"..."` quoted fields unquoted.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(ch),
        }
    }
    out.push(cur);
    out
}

/// The runs of `solver` for scene `name` with `count` spheres in the earlier table `path`.
fn reused(path: &Path, name: &str, count: usize, solver: &str) -> Result<Vec<Run>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let num = |v: &str| v.parse::<f64>().unwrap_or(0.0);
    let mut runs = Vec::new();
    for line in text.lines().skip(1) {
        let f = fields(line);
        if f.len() < 15 || f[0] != name || f[1] != count.to_string() || f[3] != solver {
            continue;
        }
        runs.push(Run {
            solver: if solver == "dynamic" {
                "dynamic"
            } else {
                "quasi-static"
            },
            time_scale: num(&f[4]),
            mass_scaling: num(&f[5]),
            tolerance: num(&f[6]),
            status: f[7].clone(),
            seconds: num(&f[8]),
            steps: f[9].parse().unwrap_or(0),
            density: f[14].split_whitespace().map(num).collect(),
        });
    }
    if runs.is_empty() {
        return Err(format!(
            "{}: no {solver} runs of {name} with {count} spheres",
            path.display()
        )
        .into());
    }
    Ok(runs)
}

/// The scene file's spec, with the sphere count, mass scaling and time scale overridden.
fn spec(name: &str, o: &Options) -> Result<SceneSpec, Error> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/scenes/{name}.toml"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut spec: SceneSpec = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(n) = o.count {
        spec.packing.count = Some(n);
    }
    spec.output.checkpoint_interval = Some(0.0);
    spec.output.snapshot_interval = Some(0.0);
    Ok(spec)
}

fn blend(law: &Law) -> Result<BlendLaw, Error> {
    match law {
        Law::Blend(b) => Ok(*b),
        _ => Err("the scene's law is not a blend: the comparison starts at the end of its ramp".into()),
    }
}

/// One run of the sintering stage.
struct Run {
    solver: &'static str,
    time_scale: f64,
    mass_scaling: f64,
    tolerance: f64,
    status: String,
    seconds: f64,
    steps: u64,
    /// Relative density at the output times (as many as reached).
    density: Vec<f64>,
}

/// The dynamic solver from the hand-over state `saved`, the law at time scale `scale`
/// (`law`), every mass multiplied by `mass_factor`, to the real times `real` (s after the
/// hand-over at `t_h`).
fn dynamic(
    saved: &SolverCheckpoint<<BlendLaw as ContactModel>::State, <KelvinVoigt as ContactModel>::State>,
    law: BlendLaw,
    wall_law: KelvinVoigt,
    mass_factor: f64,
    t_h: f64,
    scale: f64,
    real: &[f64],
) -> Result<(String, f64, u64, Vec<f64>), Error> {
    let mut s = Solver::restore_with_wall_law(law, wall_law, saved.clone())?;
    let p = s.particles_mut();
    for (m, w) in p.mass.iter_mut().zip(&mut p.inv_mass) {
        *m *= mass_factor;
        *w /= mass_factor;
    }
    let (steps0, started) = (s.steps(), Instant::now());
    let mut density = vec![s.relative_density()];
    let mut status = "ok".to_owned();
    'outer: for &tau in &real[1..] {
        let t = t_h + tau / scale;
        while s.time() < t {
            if let Err(e) = s.step_until(t) {
                status = format!("failed at {:.3e} s of sintering: {e}", (s.time() - t_h) * scale);
                break 'outer;
            }
        }
        let rho = s.relative_density();
        if !rho.is_finite() {
            status = "non-finite density".into();
            break;
        }
        density.push(rho);
    }
    Ok((
        status,
        started.elapsed().as_secs_f64(),
        s.steps() - steps0,
        density,
    ))
}

/// The quasi-static solver from the hand-over solver `h` (law at the scene's time scale
/// `s0`) with `params`, to the real times `real`.
fn quasi_static(
    h: &Solver<BlendLaw, KelvinVoigt>,
    wall_law: KelvinVoigt,
    params: NetworkParams,
    t_h: f64,
    s0: f64,
    real: &[f64],
) -> Result<(String, f64, u64, Vec<f64>), Error> {
    let started = Instant::now();
    // The dynamic solver wraps its positions into a periodic box only at a neighbour-list
    // rebuild, so a sphere can stand a little outside it, which `from_dynamic` refuses: a
    // copy with the positions wrapped (the pair states are carried over by pair, not by
    // image).
    let mut h = Solver::restore_with_wall_law(*h.law(), wall_law, h.checkpoint())?;
    let domain = *h.domain();
    for x in &mut h.particles_mut().position {
        *x = domain.wrap(*x);
    }
    let mut net = NetworkSolver::from_dynamic(&h, wall_law, params)?;
    run_network(&mut net, started, t_h, s0, real)
}

/// The quasi-static solver with the blend's sintering law alone, from the hand-over's
/// positions, box and walls with fresh contact states (every touching contact starting at
/// force 0), from t = 0: the servo pressure and box stress held at their hand-over values
/// (both scenes hold them constant after the ramp).
fn quasi_static_fresh(
    h: &Solver<BlendLaw, KelvinVoigt>,
    wall_law: KelvinVoigt,
    mut params: NetworkParams,
    t_h: f64,
    s0: f64,
    real: &[f64],
) -> Result<(String, f64, u64, Vec<f64>), Error> {
    let started = Instant::now();
    let domain = *h.domain();
    let mut particles = h.particles().clone();
    for x in &mut particles.position {
        *x = domain.wrap(*x);
    }
    let held = |s: &Schedule| Schedule::new("held", s.value(t_h), Sign::Any);
    let mut walls = h.walls().to_vec();
    for w in &mut walls {
        if let WallMotion::Servo { pressure, .. } = &mut w.motion {
            *pressure = held(pressure)?;
        }
    }
    params.box_stress = params.box_stress.as_ref().map(held).transpose()?;
    let mut net = NetworkSolver::new(*h.law().second(), wall_law, particles, domain, walls, params)?;
    run_network(&mut net, started, 0.0, s0, real)
}

/// Runs `net` from `t0` to the real times `real` (time scale `s0`).
fn run_network<L: ContactModel>(
    net: &mut NetworkSolver<L, KelvinVoigt>,
    started: Instant,
    t_h: f64,
    s0: f64,
    real: &[f64],
) -> Result<(String, f64, u64, Vec<f64>), Error> {
    let steps0 = net.steps();
    let mut density = vec![net.relative_density()];
    let mut status = "ok".to_owned();
    'outer: for &tau in &real[1..] {
        let t = t_h + tau / s0;
        while net.time() < t * (1.0 - 1e-14) {
            if let Err(e) = net.step_toward(t) {
                status = format!("failed at {:.3e} s of sintering: {e}", (net.time() - t_h) * s0);
                break 'outer;
            }
        }
        density.push(net.relative_density());
    }
    Ok((
        status,
        started.elapsed().as_secs_f64(),
        net.steps() - steps0,
        density,
    ))
}

/// The runs of one scene, and the reference's description.
struct SceneResult {
    name: String,
    count: usize,
    real_seconds: f64,
    reference: String,
    runs: Vec<Run>,
    /// Index of the reference run in `runs`.
    reference_index: Option<usize>,
}

fn scene(name: &str, o: &Options) -> Result<SceneResult, Error> {
    let base = spec(name, o)?;
    let s0 = base
        .law
        .sintering
        .as_ref()
        .ok_or("the scene has no [law.sintering]")?
        .time_scale;
    let m_min = o
        .handover_mass
        .unwrap_or_else(|| o.mass_scalings.iter().copied().fold(f64::INFINITY, f64::min));
    if o.mass_scalings.iter().any(|&m| m < m_min) {
        return Err(format!(
            "--handover-mass {m_min:e}: expected at most the smallest mass scaling of the grid"
        )
        .into());
    }
    let mut hand = base.clone();
    hand.numerics.mass_scaling = Some(m_min);
    let scene: Scene = hand.build(name)?;
    let ramp = base.law.blend.as_ref().ok_or("the scene has no [law.blend]")?;
    let t_h = ramp.start + ramp.width;
    let stage = (scene.end_time - t_h) * o.stage;
    let real_seconds = stage * s0;
    let real: Vec<f64> = (0..=o.points)
        .map(|k| real_seconds * k as f64 / o.points as f64)
        .collect();
    let law = blend(&scene.law)?;
    let wall_law = match scene.wall_law.clone() {
        WallLaw::KelvinVoigt(w) => w,
        // No walls: the wall law is never evaluated.
        _ if scene.walls.is_empty() => KelvinVoigt::new(KelvinVoigtParams::default())?,
        _ => return Err("the scene's wall law is not Kelvin-Voigt".into()),
    };
    let packing = scene.packing.generate()?;
    let count = packing.radii.len();
    let particles = scene
        .packing
        .particles(&packing, scene.density, scene.mass_scaling)?;
    let walls = scene
        .walls
        .iter()
        .map(|(face, motion)| packing.face_wall(*face, motion.clone()))
        .collect::<Result<Vec<_>, _>>()?;
    let started = Instant::now();
    let mut h = Solver::with_wall_law(
        law,
        wall_law,
        particles,
        packing.domain()?,
        walls,
        scene.solver_params(),
    )?;
    // With `--only none` nothing runs from the hand-over: the chart is redrawn from `--reuse`.
    while h.time() < t_h && o.only.as_deref() != Some("none") {
        h.step_until(t_h)?;
    }
    println!(
        "{name}: {count} spheres, hand-over at t = {t_h} s (mass scaling {m_min:e}, time scale {s0:e}) after {} steps, {:.1} s; \
         relative density {:.6}; sintering stage {stage:.4e} s simulated = {real_seconds:.4e} s real",
        h.steps(),
        started.elapsed().as_secs_f64(),
        h.relative_density()
    );
    let saved = h.checkpoint();
    let mut runs = Vec::new();
    // The quasi-static runs, the reference last.
    let mut tolerances = o.tolerances.clone();
    tolerances.push(o.reference);
    let make = |solver: &str| o.only.as_deref().is_none_or(|only| only == solver);
    if !make("quasi-static") {
        tolerances.clear();
        runs.extend(reused(
            o.reuse.as_deref().unwrap_or(Path::new("")),
            name,
            count,
            "quasi-static",
        )?);
    }
    for (k, &tol) in tolerances.iter().enumerate() {
        let mut q = base.clone();
        q.numerics.mass_scaling = Some(m_min);
        q.numerics.model = Some(ModelKind::QuasiStatic);
        q.numerics.tolerance = Some(tol);
        q.output.checkpoint_interval = None;
        let Model::QuasiStatic(qs) = q.build(name)?.model else {
            return Err("expected a quasi-static scene".into());
        };
        let (status, seconds, steps, density) = if o.fresh {
            quasi_static_fresh(&h, wall_law, qs.params, t_h, s0, &real)?
        } else {
            quasi_static(&h, wall_law, qs.params, t_h, s0, &real)?
        };
        let reference = k + 1 == tolerances.len();
        println!(
            "  quasi-static tolerance {tol:e}{}: {status}, {steps} steps, {seconds:.2} s, density {:.6} at {:.3e} s",
            if reference { " (reference)" } else { "" },
            density.last().copied().unwrap_or(f64::NAN),
            real[density.len() - 1]
        );
        runs.push(Run {
            solver: "quasi-static",
            time_scale: s0,
            mass_scaling: 0.0,
            tolerance: tol,
            status,
            seconds,
            steps,
            density,
        });
    }
    if !make("dynamic") {
        runs.extend(reused(
            o.reuse.as_deref().unwrap_or(Path::new("")),
            name,
            count,
            "dynamic",
        )?);
    }
    for &f in o.time_scales.iter().filter(|_| make("dynamic")) {
        let mut spec_f = base.clone();
        if let Some(s) = spec_f.law.sintering.as_mut() {
            s.time_scale = s0 * f;
        }
        let law_f = blend(&spec_f.law.build()?)?;
        for &m in &o.mass_scalings {
            let (status, seconds, steps, density) =
                dynamic(&saved, law_f, wall_law, m / m_min, t_h, s0 * f, &real)?;
            println!(
                "  dynamic time scale {:e}, mass scaling {m:e}: {status}, {steps} steps, {seconds:.2} s, density {:.6}",
                s0 * f,
                density.last().copied().unwrap_or(f64::NAN)
            );
            runs.push(Run {
                solver: "dynamic",
                time_scale: s0 * f,
                mass_scaling: m,
                tolerance: 0.0,
                status,
                seconds,
                steps,
                density,
            });
        }
    }
    // The reference: the quasi-static run of the smallest tolerance that ran through, else the
    // dynamic run of the smallest time and mass scaling that did.
    let full = |r: &Run| r.status == "ok" && r.density.len() == real.len();
    let qs_ref = (0..runs.len())
        .filter(|&k| runs[k].solver == "quasi-static" && full(&runs[k]))
        .min_by(|&a, &b| runs[a].tolerance.total_cmp(&runs[b].tolerance));
    let (reference_index, reference) = if let Some(k) = qs_ref {
        (
            Some(k),
            format!("quasi-static at tolerance {:e}", runs[k].tolerance),
        )
    } else {
        let tight = (0..runs.len())
            .filter(|&k| runs[k].solver == "dynamic" && full(&runs[k]))
            .min_by(|&a, &b| {
                let key = |r: &Run| (r.time_scale, r.mass_scaling);
                key(&runs[a])
                    .partial_cmp(&key(&runs[b]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
        match tight {
            Some(k) => (
                Some(k),
                format!(
                    "the tightest dynamic run (time scale {:e}, mass scaling {:e}): the quasi-static reference did not run through",
                    runs[k].time_scale, runs[k].mass_scaling
                ),
            ),
            None => (None, "none: no run went through".into()),
        }
    };
    println!("  reference: {reference}");
    Ok(SceneResult {
        name: name.to_owned(),
        count,
        real_seconds,
        reference,
        runs,
        reference_index,
    })
}

/// The largest and the final difference of `r`'s density from the reference's, over the
/// times both reached (`None` when `r` did not run through).
fn errors(r: &Run, reference: &Run) -> Option<(f64, f64)> {
    if r.status != "ok" || r.density.len() != reference.density.len() {
        return None;
    }
    let d: Vec<f64> = r
        .density
        .iter()
        .zip(&reference.density)
        .map(|(a, b)| (a - b).abs())
        .collect();
    Some((d.iter().copied().fold(0.0, f64::max), *d.last()?))
}

fn main() -> Result<(), Error> {
    let o = options()?;
    std::fs::create_dir_all(&o.out)?;
    let started = Instant::now();
    let mut results = Vec::new();
    for name in &o.scenes {
        results.push(scene(name, &o)?);
    }
    let mut csv = String::from(
        "scene,spheres,real_seconds,solver,time_scale,mass_scaling,tolerance,status,wall_seconds,steps,final_density,max_error,end_error,reference,density_curve\n",
    );
    for s in &results {
        for (k, r) in s.runs.iter().enumerate() {
            let e = s.reference_index.and_then(|i| errors(r, &s.runs[i]));
            let fmt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.3e}"));
            let _ = writeln!(
                csv,
                "{},{},{:.4e},{},{},{},{},\"{}\",{:.3},{},{},{},{},{},{}",
                s.name,
                s.count,
                s.real_seconds,
                r.solver,
                if r.time_scale > 0.0 {
                    format!("{:e}", r.time_scale)
                } else {
                    String::new()
                },
                if r.mass_scaling > 0.0 {
                    format!("{:e}", r.mass_scaling)
                } else {
                    String::new()
                },
                if r.tolerance > 0.0 {
                    format!("{:e}", r.tolerance)
                } else {
                    String::new()
                },
                r.status.replace('"', "'"),
                r.seconds,
                r.steps,
                r.density.last().map_or_else(String::new, |d| format!("{d:.9}")),
                fmt(e.map(|e| e.0)),
                fmt(e.map(|e| e.1)),
                s.reference_index == Some(k),
                r.density
                    .iter()
                    .map(|d| format!("{d:.9}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            );
        }
    }
    std::fs::write(o.out.join("packing_precision.csv"), csv)?;
    std::fs::write(o.out.join("packing_precision.svg"), svg(&results))?;
    println!(
        "wrote {} in {:.0} s",
        o.out.join("packing_precision.{csv,svg}").display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

const COLORS: [&str; 6] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];

/// Log-log panels, one per scene: the largest density error over time (filled) and at the
/// end (open) against the wall time of the sintering stage; dynamic runs coloured by time
/// scale, marker size by mass scaling, the quasi-static runs black diamonds joined by a line;
/// failed runs as crosses on the top edge.
fn svg(results: &[SceneResult]) -> String {
    let (pw, ph, left, bottom, top, right) = (520.0, 440.0, 70.0, 50.0, 60.0, 20.0);
    let legend = 230.0;
    let w = pw * results.len() as f64 + legend;
    let h = ph;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    for (p, r) in results.iter().enumerate() {
        let ox = pw * p as f64;
        let reference = r.reference_index.map(|i| &r.runs[i]);
        let pts: Vec<(f64, f64, f64, &Run)> = r
            .runs
            .iter()
            .enumerate()
            .filter(|(k, _)| Some(*k) != r.reference_index)
            .filter_map(|(_, run)| {
                let (max, end) = errors(run, reference?)?;
                Some((run.seconds.max(1e-3), max.max(1e-9), end.max(1e-9), run))
            })
            .collect();
        let xs: Vec<f64> = r.runs.iter().map(|run| run.seconds.max(1e-3)).collect();
        let lx0 = xs.iter().copied().fold(f64::INFINITY, f64::min).log10().floor();
        let lx1 = xs
            .iter()
            .copied()
            .fold(0.0, f64::max)
            .log10()
            .ceil()
            .max(lx0 + 1.0);
        let ys: Vec<f64> = pts.iter().flat_map(|q| [q.1, q.2]).collect();
        let ly0 = ys.iter().copied().fold(1e-3, f64::min).log10().floor();
        let ly1 = ys
            .iter()
            .copied()
            .fold(1e-3, f64::max)
            .log10()
            .ceil()
            .max(ly0 + 1.0)
            + 0.5;
        let px = |x: f64| ox + left + (x.log10() - lx0) / (lx1 - lx0) * (pw - left - right);
        let py = |y: f64| h - bottom - (y.log10() - ly0) / (ly1 - ly0) * (h - bottom - top);
        let title = format!(
            "{} ({} spheres, {:.0} s of sintering)",
            r.name.replace('_', " "),
            r.count,
            r.real_seconds
        );
        let mid = ox + (left + pw - right) / 2.0;
        let _ = writeln!(
            s,
            "<text x=\"{mid}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{title}</text>"
        );
        // The reference, wrapped at a colon (the fallback's reason goes on its own line).
        let text = format!("reference: {}", r.reference.replace('&', "and"));
        for (k, part) in text.splitn(2, "): ").enumerate() {
            let part = if k == 0 && text.contains("): ") {
                format!("{part})")
            } else {
                part.to_owned()
            };
            let _ = writeln!(
                s,
                "<text x=\"{mid}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\"{}>{part}</text>",
                34.0 + 13.0 * k as f64,
                if k == 1 { " fill=\"#b00000\"" } else { "" }
            );
        }
        let (x_lo, x_hi, y_lo, y_hi) = (ox + left, ox + pw - right, h - bottom, top);
        let _ = writeln!(
            s,
            "<rect x=\"{x_lo}\" y=\"{y_hi}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            x_hi - x_lo,
            y_lo - y_hi
        );
        let mut e = lx0 as i32;
        while f64::from(e) <= lx1 {
            let x = px(10f64.powi(e));
            let _ = writeln!(
                s,
                "<line x1=\"{x}\" y1=\"{y_hi}\" x2=\"{x}\" y2=\"{y_lo}\" stroke=\"#eeeeee\"/>\
                 <text x=\"{x}\" y=\"{}\" text-anchor=\"middle\">1e{e}</text>",
                y_lo + 16.0
            );
            e += 1;
        }
        let mut e = ly0 as i32;
        while f64::from(e) <= ly1 {
            let y = py(10f64.powi(e));
            let _ = writeln!(
                s,
                "<line x1=\"{x_lo}\" y1=\"{y}\" x2=\"{x_hi}\" y2=\"{y}\" stroke=\"#eeeeee\"/>\
                 <text x=\"{}\" y=\"{}\" text-anchor=\"end\">1e{e}</text>",
                x_lo - 4.0,
                y + 4.0
            );
            e += 1;
        }
        let _ = writeln!(
            s,
            "<line x1=\"{x_lo}\" y1=\"{0}\" x2=\"{x_hi}\" y2=\"{0}\" stroke=\"#888888\" stroke-dasharray=\"5 3\"/>\
             <text x=\"{1}\" y=\"{2}\" text-anchor=\"end\" fill=\"#888888\">1e-3</text>",
            py(1e-3),
            x_hi - 4.0,
            py(1e-3) - 4.0
        );
        let _ = writeln!(
            s,
            "<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\">wall time of the sintering stage [s]</text>\n\
             <text x=\"{2}\" y=\"{3}\" transform=\"rotate(-90 {2} {3})\" text-anchor=\"middle\">relative density error</text>",
            ox + (left + pw - right) / 2.0,
            h - 12.0,
            ox + 16.0,
            (top + h - bottom) / 2.0
        );
        // The quasi-static line.
        let mut qs: Vec<&(f64, f64, f64, &Run)> =
            pts.iter().filter(|q| q.3.solver == "quasi-static").collect();
        qs.sort_by(|a, b| a.0.total_cmp(&b.0));
        if qs.len() > 1 {
            let d: Vec<String> = qs
                .iter()
                .map(|q| format!("{:.1},{:.1}", px(q.0), py(q.1)))
                .collect();
            let _ = writeln!(
                s,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"black\"/>",
                d.join(" ")
            );
        }
        let scales = distinct(
            r.runs
                .iter()
                .filter(|r| r.solver == "dynamic")
                .map(|r| r.time_scale),
        );
        let masses = distinct(
            r.runs
                .iter()
                .filter(|r| r.solver == "dynamic")
                .map(|r| r.mass_scaling),
        );
        for &(x, max, end, run) in &pts {
            let (cx, cy, ce) = (px(x), py(max), py(end));
            if run.solver == "quasi-static" {
                let _ = writeln!(
                    s,
                    "<path d=\"M{cx} {} l5 5 l-5 5 l-5 -5 z\" fill=\"black\"/><path d=\"M{cx} {} l5 5 l-5 5 l-5 -5 z\" fill=\"none\" stroke=\"black\"/>\
                     <text x=\"{}\" y=\"{}\" font-size=\"10\">{:e}</text>",
                    cy - 5.0,
                    ce - 5.0,
                    cx + 7.0,
                    cy - 4.0,
                    run.tolerance
                );
            } else {
                let c = COLORS[scales.iter().position(|&v| v == run.time_scale).unwrap_or(0) % COLORS.len()];
                let size = 3.0 + 1.5 * masses.iter().position(|&v| v == run.mass_scaling).unwrap_or(0) as f64;
                let _ = writeln!(
                    s,
                    "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{size}\" fill=\"{c}\" fill-opacity=\"0.8\"/>\
                     <circle cx=\"{cx}\" cy=\"{ce}\" r=\"{size}\" fill=\"none\" stroke=\"{c}\"/>"
                );
            }
        }
        for run in r.runs.iter().filter(|run| run.status != "ok") {
            let c = if run.solver == "dynamic" {
                COLORS[scales.iter().position(|&v| v == run.time_scale).unwrap_or(0) % COLORS.len()]
            } else {
                "black"
            };
            let (cx, cy) = (px(run.seconds.max(1e-3)), y_hi + 8.0);
            let _ = writeln!(
                s,
                "<path d=\"M{} {} l8 8 m0 -8 l-8 8\" stroke=\"{c}\" stroke-width=\"2\"/>",
                cx - 4.0,
                cy - 4.0
            );
        }
    }
    // The legend: (mark kind, colour or radius, text).
    let lx = w - legend + 10.0;
    let mut entries: Vec<(u8, String, String)> =
        vec![(0, String::new(), "dynamic, colour: time scale".into())];
    if let Some(r) = results.first() {
        let scales = distinct(
            r.runs
                .iter()
                .filter(|r| r.solver == "dynamic")
                .map(|r| r.time_scale),
        );
        let s0 = r
            .runs
            .iter()
            .find(|r| r.solver == "quasi-static")
            .map_or(1.0, |r| r.time_scale);
        for (k, v) in scales.iter().enumerate() {
            entries.push((
                1,
                COLORS[k % COLORS.len()].into(),
                format!("{} x the scene's", v / s0),
            ));
        }
        entries.push((0, String::new(), "size: mass scaling".into()));
        let masses = distinct(
            r.runs
                .iter()
                .filter(|r| r.solver == "dynamic")
                .map(|r| r.mass_scaling),
        );
        for (k, m) in masses.iter().enumerate() {
            entries.push((2, format!("{}", 3.0 + 1.5 * k as f64), format!("{m:e}")));
        }
    }
    entries.push((3, String::new(), "quasi-static (tolerance)".into()));
    for t in [
        "filled: largest error over time",
        "open: error at the end",
        "cross at the top: run failed",
        "dashed: 1e-3",
    ] {
        entries.push((0, String::new(), t.into()));
    }
    for (k, (kind, arg, text)) in entries.iter().enumerate() {
        let y = top + 17.0 * k as f64;
        let mark = match kind {
            1 => format!("<circle cx=\"{}\" cy=\"{y}\" r=\"4\" fill=\"{arg}\"/>", lx + 5.0),
            2 => format!(
                "<circle cx=\"{}\" cy=\"{y}\" r=\"{arg}\" fill=\"#777777\"/>",
                lx + 5.0
            ),
            3 => format!(
                "<path d=\"M{} {} l5 5 l-5 5 l-5 -5 z\" fill=\"black\"/>",
                lx + 5.0,
                y - 5.0
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "{mark}<text x=\"{}\" y=\"{}\">{text}</text>",
            lx + 16.0,
            y + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The distinct values of `v`, ascending.
fn distinct(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut d: Vec<f64> = v.collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}
