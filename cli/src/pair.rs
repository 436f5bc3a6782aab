//! `sinterdem pair`, the main job: a unit-level study of two particles, from compaction into
//! sintering, with the simulated neck growth and shrinkage beside the exact solution.
//!
//! Without options it runs the built-in default (the illustrative material of docs/model.md
//! under a constant compressive load: one second of Kelvin-Voigt compaction, a ten-second blend
//! into sintering, then four hours of sintering) and writes `results/sinter_pair.csv` and
//! `results/sinter_pair.svg`. Exit status 2 on bad input (nothing is written), 1 when the run
//! itself fails (the rows so far are written).

use crate::chart;
use crate::failure::{Failure, input};
use crate::input::read_toml;
use crate::paths;
use crate::progress::Progress;
use anyhow::{Context as _, anyhow};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{self, Model, PairError, Sample, Summary};
use sinterdem::spec::{LawVisitor, PairSpec, PairStudy};
use sinterdem::{ContactModel, Sintering};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `sinterdem pair`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The study's TOML configuration (every key optional, see docs/pair.md); without it the
    /// built-in default run.
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// The CSV of the samples, spaced evenly in log(time).
    #[arg(long, value_name = "FILE.csv", default_value = "results/sinter_pair.csv")]
    out: PathBuf,
    /// The SVG chart of neck growth and shrinkage.
    #[arg(long, value_name = "FILE.svg", default_value = "results/sinter_pair.svg")]
    chart: PathBuf,
    /// The two-particle model, overriding the configuration's [numerics] model.
    #[arg(long, value_name = "dynamic|quasi-static", value_parser = parse_model)]
    model: Option<Model>,
}

fn parse_model(name: &str) -> Result<Model, String> {
    Model::from_name(name).ok_or_else(|| format!("expected \"dynamic\" or \"quasi-static\", not {name:?}"))
}

/// Runs the study: bad input (exit status 2) before anything is written, then the run, the
/// outputs and the summary.
pub fn main(args: &Args) -> Result<(), Failure> {
    let inputs: Vec<(&str, &Path)> = args
        .config
        .iter()
        .map(|c| ("configuration", c.as_path()))
        .collect();
    paths::check_outputs(&inputs, &[("--out", &args.out), ("--chart", &args.chart)]).map_err(input)?;
    let cfg = load(args.config.as_deref()).map_err(input)?;
    let model = args.model.unwrap_or(cfg.model());
    let (_, sintering, _) = cfg.laws();
    if model == Model::Dynamic {
        check_dynamic_cost(&cfg).map_err(|e| input(anyhow!(e)))?;
    }

    let end_time = cfg.end_time();
    let mut sampler = LogSampler::new(cfg.first_output_time(), end_time, 3000);
    let mut progress = Progress::new(1.0, 0.2);
    let floor = cfg.first_output_time();
    let started = Instant::now();
    let observe = |s: &Sample| {
        sampler.push(s, floor);
        // Log-time progress: a sintering run spends most steps early.
        let t = s.time;
        let frac = if t > 0.0 {
            (t / end_time).log10() / 9.0 + 1.0
        } else {
            0.0
        };
        progress.show(frac, |elapsed| format!("t = {t:.3e} s  {elapsed:.1} s"));
    };
    let result = cfg.law().visit(Run {
        cfg: &cfg,
        model,
        observe,
    });
    let wall = started.elapsed().as_secs_f64();
    progress.done();
    let rows = sampler.finish();

    let reference = Reference::new(&cfg, &sintering, &rows);
    write_outputs(args, &cfg, &rows, &reference)?;
    let summary = result.with_context(|| {
        format!(
            "the run failed ({} rows written so far to {})",
            rows.len(),
            args.out.display()
        )
    })?;
    print_summary(&cfg, model, &summary, &reference, &rows, wall, args);
    Ok(())
}

/// Keeps the CSV a few thousand rows however many steps a run takes: rows spaced evenly in
/// log(time), the first and the last always kept.
struct LogSampler {
    next: f64,
    factor: f64,
    rows: Vec<Sample>,
    last: Option<Sample>,
}

impl LogSampler {
    fn new(first_time: f64, end_time: f64, rows: usize) -> Self {
        let first_time = first_time.max(end_time * 1e-12);
        Self {
            next: 0.0,
            factor: (end_time / first_time).powf(1.0 / rows as f64),
            rows: Vec::with_capacity(rows + 2),
            last: None,
        }
    }

    fn push(&mut self, s: &Sample, floor: f64) {
        if s.time >= self.next {
            self.rows.push(*s);
            self.next = (s.time.max(floor) * self.factor).max(self.next);
            self.last = None;
        } else {
            self.last = Some(*s);
        }
    }

    fn finish(mut self) -> Vec<Sample> {
        if let Some(s) = self.last {
            self.rows.push(s);
        }
        self.rows
    }
}

/// The study at `path`, or the built-in default.
fn load(path: Option<&Path>) -> anyhow::Result<PairStudy> {
    match path {
        None => PairSpec::default()
            .build()
            .map_err(|e| anyhow!("built-in default: {e}")),
        Some(path) => read_toml::<PairSpec>(path, "config")?
            .build()
            .map_err(|e| anyhow!("{}: {e}", path.display())),
    }
}

/// The run of the study's law (the blend, or the sintering law alone), monomorphised for it.
struct Run<'a, F> {
    cfg: &'a PairStudy,
    model: Model,
    observe: F,
}

impl<F: FnMut(&Sample)> LawVisitor for Run<'_, F> {
    type Output = Result<Summary, PairError>;

    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        let Self { cfg, model, observe } = self;
        let setup = cfg.setup();
        match model {
            Model::QuasiStatic => {
                pair::quasi_static(&setup, &law, &cfg.quasi_static_options(), cfg.end_time(), observe)
            }
            Model::Dynamic => pair::dynamic(&setup, &law, &cfg.dynamic_options(), cfg.end_time(), observe),
        }
    }
}

/// Most steps a dynamic run may take before it is refused as a configuration mistake.
const MAX_DYNAMIC_STEPS: f64 = 2.0e8;

/// Refuses a dynamic run whose elastic time step would need more than [`MAX_DYNAMIC_STEPS`]
/// steps, and says which mass scaling would fit (dt grows as its square root).
fn check_dynamic_cost(cfg: &PairStudy) -> Result<(), String> {
    let n = &cfg.spec().numerics;
    let dt = if n.time_step > 0.0 {
        n.time_step
    } else {
        let setup = cfg.setup();
        let [m1, m2] = setup.masses(n.mass_scaling);
        let m_eff = m1 * m2 / (m1 + m2);
        let k = cfg.spec().contact.stiffness;
        let c = 2.0 * cfg.spec().contact.damping_ratio * (k * m_eff).sqrt();
        n.safety_factor * sinterdem::stability::oscillator_critical_step(n.integrator, k, c, m_eff)
    };
    let steps = cfg.end_time() / dt;
    if steps > MAX_DYNAMIC_STEPS {
        let scaling = n.mass_scaling * (steps / MAX_DYNAMIC_STEPS).powi(2);
        return Err(format!(
            "the dynamic model would take {steps:.2e} steps of dt = {dt:.3e} s to reach end_time = {:.3e} s \
             (at most {MAX_DYNAMIC_STEPS:.0e} allowed): set [numerics] mass_scaling >= {scaling:.2e}, \
             a larger time_step, or a time_scale on D_eff",
            cfg.end_time()
        ));
    }
    Ok(())
}

/// The exact neck growth from the start of sintering on, where it applies: a constant load and
/// the sintering law alone (after the blend).
struct Reference {
    exact: Option<(ExactNeck, f64)>,
    /// Why there is none, for the summary.
    why_not: &'static str,
}

impl Reference {
    fn new(cfg: &PairStudy, sintering: &Sintering, rows: &[Sample]) -> Self {
        let none = |why_not| Self { exact: None, why_not };
        let Some(load) = cfg.constant_load() else {
            return none("the load or the law is outside the exact solution");
        };
        // The exact solution is that of the sintering law alone: start it where the blend has
        // ended, from the model's overlap there.
        let t0 = cfg.sintering_start() + cfg.transition_time();
        let Some(start) = rows.iter().rev().find(|s| s.time <= t0).or(rows.first()) else {
            return none("no rows");
        };
        // Started on the last row, it would only be compared with itself (a deviation of +0).
        if rows.last().is_none_or(|last| last.time <= start.time) {
            return none("the run ends before the sintering law acts alone");
        }
        let kin = cfg.setup().kinematics(start.overlap, 0.0, [1.0, 1.0]);
        let exact = ExactNeck::new(sintering, &kin, load)
            .and_then(|e| e.with_start_time(start.time))
            .ok();
        Self {
            exact: exact.map(|e| (e, start.time)),
            why_not: "the exact solution does not apply to this start",
        }
    }

    fn neck_at(&self, cfg: &PairStudy, t: f64) -> Option<f64> {
        let (exact, t0) = self.exact.as_ref()?;
        if t < *t0 {
            return None;
        }
        Some(exact.neck_at(t, &cfg.temperature()))
    }
}

fn write_outputs(args: &Args, cfg: &PairStudy, rows: &[Sample], reference: &Reference) -> anyhow::Result<()> {
    let mut csv = String::from(
        "time,overlap,viscous_displacement,neck_radius,force_total,force_maxwell,force_driving,force_damping,\
         force_elastic,viscosity,temperature,external_force,dissipated,kinetic_energy,reference_neck_radius\n",
    );
    for s in rows {
        let r = reference
            .neck_at(cfg, s.time)
            .map(|a| format!("{a:.12e}"))
            .unwrap_or_default();
        csv.push_str(&format!(
            "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.6e},{:.6},{:.6e},{:.6e},{:.6e},{r}\n",
            s.time,
            s.overlap,
            s.viscous_displacement,
            s.neck_radius,
            s.force.total,
            s.force.viscous,
            s.force.driving,
            s.force.damping,
            s.force.elastic,
            s.viscosity,
            s.temperature,
            s.external_force,
            s.dissipated,
            s.kinetic_energy,
        ));
    }
    paths::write_atomic(&args.out, csv.as_bytes())?;

    let r = cfg.radius_for_ratio();
    let sim: Vec<(f64, f64)> = rows
        .iter()
        .filter(|s| s.time > 0.0)
        .map(|s| (s.time, s.neck_radius / r))
        .collect();
    let exact: Vec<(f64, f64)> = rows
        .iter()
        .filter(|s| s.time > 0.0)
        .filter_map(|s| Some((s.time, reference.neck_at(cfg, s.time)? / r)))
        .collect();
    let mut neck = chart::Panel {
        title: "Neck growth".into(),
        x_label: "time t [s]".into(),
        y_label: "a/R".into(),
        log_x: true,
        log_y: true,
        series: vec![chart::Series::new(
            "simulated",
            sim,
            chart::Style::Line,
            chart::COLORS[0],
        )],
    };
    if !exact.is_empty() {
        // The early-stage t^(1/6) slope, drawn through the first exact point.
        let (t1, a1) = exact[0];
        let t_end = cfg.end_time();
        let slope = vec![(t1, a1), (t_end, a1 * (t_end / t1).powf(1.0 / 6.0))];
        neck.series.push(chart::Series::new(
            "exact (quasi-static, viscous)",
            exact,
            chart::Style::Dashed,
            chart::COLORS[1],
        ));
        neck.series.push(chart::Series::new(
            "slope t^(1/6)",
            slope,
            chart::Style::Dashed,
            "#888888",
        ));
    }
    let u0 = rows.first().map_or(0.0, |s| s.overlap);
    let shrink: Vec<(f64, f64)> = rows
        .iter()
        .filter(|s| s.time > 0.0)
        .map(|s| (s.time, (s.overlap - u0) / cfg.contact_distance()))
        .collect();
    let shrinkage = chart::Panel {
        title: "Shrinkage".into(),
        x_label: "time t [s]".into(),
        y_label: "(u - u0)/(r1 + r2)".into(),
        log_x: true,
        log_y: false,
        series: vec![chart::Series::new(
            "simulated",
            shrink,
            chart::Style::Line,
            chart::COLORS[0],
        )],
    };
    paths::write_atomic(&args.chart, chart::render(&[neck, shrinkage]).as_bytes())
}

fn print_summary(
    cfg: &PairStudy,
    model: Model,
    s: &Summary,
    reference: &Reference,
    rows: &[Sample],
    wall: f64,
    args: &Args,
) {
    let r = cfg.radius_for_ratio();
    let last = &s.last;
    println!(
        "sinterdem pair: {} model, {} steps ({} rejected), dt in [{:.3e}, {:.3e}] s",
        model.name(),
        s.steps,
        s.rejected,
        s.step_range.0,
        s.step_range.1
    );
    println!(
        "  end time        {:.6e} s, temperature {:.1} K, load {:.3e} N",
        last.time, last.temperature, last.external_force
    );
    println!("  final a/R       {:.6}", last.neck_radius / r);
    println!(
        "  shrinkage       {:.6e} (overlap change over r1 + r2)",
        (last.overlap - rows[0].overlap) / cfg.contact_distance()
    );
    match reference.neck_at(cfg, last.time) {
        Some(a) => println!(
            "  exact a/R       {:.6}  (deviation {:+.3e} relative)",
            a / r,
            last.neck_radius / a - 1.0
        ),
        None => println!("  exact a/R       not applicable ({})", reference.why_not),
    }
    if model == Model::Dynamic {
        println!(
            "  kinetic/elastic {:.3e} (largest after the first tenth of the run)",
            s.max_kinetic_ratio
        );
    }
    println!("  dissipated      {:.6e} J", last.dissipated);
    println!("  wall time       {wall:.3} s");
    println!(
        "  wrote {} ({} rows) and {}",
        args.out.display(),
        rows.len(),
        args.chart.display()
    );
}
