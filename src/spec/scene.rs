//! A whole scene file ([`SceneSpec`]) and the validated scene it builds ([`Scene`]).

use super::ILLUSTRATIVE_DENSITY;
use super::error::{SpecError, check, check_numerics};
use super::law::LawSpec;
use super::packing::{PackingSource, PackingTable};
use super::walls::{BoxTable, WallLaw, WallsTable};
use crate::integrate::Integrator;
use crate::law::{Law, Ramp};
use crate::network::NetworkParams;
use crate::schedule::{Schedule, ScheduleSpec};
use crate::solver::packing::Face;
use crate::solver::{BoxServo, SolverParams, TimeStep, WallMotion};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A scene file as written: every table of `docs/scenes.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// `name`: the scene's name and output directory; the file name by default.
    pub name: Option<String>,
    /// `[packing]`, required.
    pub packing: PackingTable,
    /// `[material]`.
    #[serde(default)]
    pub material: MaterialTable,
    /// `[box]`.
    #[serde(default, rename = "box")]
    pub domain: BoxTable,
    /// `[walls.<face>]`.
    #[serde(default)]
    pub walls: WallsTable,
    /// `[law]`, required.
    pub law: LawSpec,
    /// `[process]`, required.
    pub process: ProcessTable,
    /// `[numerics]`.
    #[serde(default)]
    pub numerics: NumericsTable,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputTable,
}

/// `[material]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialTable {
    /// `density`: solid density, kg/m^3; the illustrative 5900 when absent (an error with
    /// `[packing] data`, whose file gives the densities).
    pub density: Option<f64>,
}

/// `[process]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessTable {
    /// `end_time`, s, required.
    pub end_time: f64,
    /// `temperature`, K; the solver's default temperature when absent.
    pub temperature: Option<ScheduleSpec>,
}

/// `[numerics]`. A key not given takes its default: the dynamic solver's from
/// [`SolverParams::default`], the quasi-static solver's from [`NetworkParams::default`].
/// The dynamic keys are errors in a scene that runs quasi-statically from the start, the
/// quasi-static ones under `model = "dynamic"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NumericsTable {
    /// `model`: the dynamic or the quasi-static solver; dynamic when absent.
    pub model: Option<ModelKind>,
    /// `integrator`, by name (an unknown name is an error listing the known ones).
    pub integrator: Option<String>,
    /// `time_step`: a fixed step in s, 0 for the automatic step (the default).
    pub time_step: Option<f64>,
    /// `safety_factor` of the automatic step.
    pub safety_factor: Option<f64>,
    /// `max_time_step` of the automatic step, s.
    pub max_time_step: Option<f64>,
    /// `mass_scaling`: factor on every mass; 1 when absent.
    pub mass_scaling: Option<f64>,
    /// `skin` of the neighbour list, m; `0.2 r_max` when absent.
    pub skin: Option<f64>,
    /// `energy_drift_limit`: the drift of the energy books, as a fraction of the run's energy
    /// scale, that stops the run as a slow blow-up; 0 switches the check off;
    /// [`DriftMonitor::DEFAULT_LIMIT`](crate::stability::DriftMonitor::DEFAULT_LIMIT) when
    /// absent.
    pub energy_drift_limit: Option<f64>,
    /// `tolerance` of the quasi-static step control ([`NetworkParams::tolerance`]).
    pub tolerance: Option<f64>,
    /// `initial_step` of the quasi-static solver, s ([`NetworkParams::initial_step`]).
    pub initial_step: Option<f64>,
    /// `max_step` of the quasi-static solver, s ([`NetworkParams::max_step`]).
    pub max_step: Option<f64>,
    /// `newton_tolerance` ([`NetworkParams::newton_tolerance`]).
    pub newton_tolerance: Option<f64>,
    /// `max_newton_iterations` ([`NetworkParams::max_newton_iterations`]).
    pub max_newton_iterations: Option<u32>,
    /// `linear_tolerance` ([`NetworkParams::linear_tolerance`]).
    pub linear_tolerance: Option<f64>,
    /// `max_linear_iterations` ([`NetworkParams::max_linear_iterations`]).
    pub max_linear_iterations: Option<u32>,
    /// `drag_ratio` ([`NetworkParams::drag_ratio`]).
    pub drag_ratio: Option<f64>,
    /// `smallest_overlap` ([`NetworkParams::smallest_overlap`]).
    pub smallest_overlap: Option<f64>,
}

/// `[numerics] model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// `"dynamic"`: the bundled explicit DEM solver, inertia and all.
    #[default]
    Dynamic,
    /// `"quasi-static"`: the quasi-static packing solver, every particle, servo wall and box
    /// in force balance at the end of every step (a blend scene: from the end of its ramp).
    QuasiStatic,
}

impl ModelKind {
    /// The model as the file spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Dynamic => "dynamic",
            Self::QuasiStatic => "quasi-static",
        }
    }
}

/// How a validated scene runs.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Model {
    /// The dynamic solver from start to end.
    Dynamic,
    /// The quasi-static solver, from [`QuasiStatic::from`] on (the dynamic solver before).
    QuasiStatic(QuasiStatic),
}

/// The quasi-static model's settings, validated.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct QuasiStatic {
    /// When the quasi-static solver takes over, s: 0 (from the start), or for a blend law the
    /// end of its ramp (the dynamic solver runs the compaction and the blend).
    pub from: f64,
    /// The solver's settings: the `[numerics]` keys, the temperature, the skin and the box's
    /// target stress (`[box] stress`) filled in.
    pub params: NetworkParams,
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputTable {
    /// `directory` of the scene's output directory; `results` when absent.
    pub directory: Option<PathBuf>,
    /// `series_interval`, s; `end_time / 500` when absent.
    pub series_interval: Option<f64>,
    /// `snapshot_interval`, s (0: none); `end_time / 10` when absent.
    pub snapshot_interval: Option<f64>,
    /// `checkpoint_interval`, s of simulated time (0: none); `end_time / 20` when absent.
    pub checkpoint_interval: Option<f64>,
    /// `chart_x` column; `time` when absent.
    pub chart_x: Option<String>,
    /// `chart_y` columns; `["relative_density"]` when absent.
    pub chart_y: Option<Vec<String>>,
    /// `chart_log_x`: a logarithmic x axis.
    #[serde(default)]
    pub chart_log_x: bool,
    /// `chart_log_y`: a logarithmic y axis.
    #[serde(default)]
    pub chart_log_y: bool,
    /// `chart_title`; the scene name when absent.
    pub chart_title: Option<String>,
}

/// The chart drawn at the end of a run: columns of the CSV series.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ChartSpec {
    /// The x column.
    pub x: String,
    /// The y columns, one curve each.
    pub y: Vec<String>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The title, trimmed.
    pub title: String,
}

/// A validated scene, ready to run: every key checked, every default filled in.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Scene {
    /// The scene's name (a directory name).
    pub name: String,
    /// The initial packing: generated, or read from a data file.
    pub packing: PackingSource,
    /// Solid density of a generated packing, kg/m^3 (a data file gives its own masses).
    pub density: f64,
    /// Gravitational acceleration, m/s^2.
    pub gravity: DVec3,
    /// The walls to build, in face order.
    pub walls: Vec<(Face, WallMotion)>,
    /// The stress-controlled periodic box, if any.
    pub box_control: Option<BoxServo>,
    /// The contact law.
    pub law: Law,
    /// The law of the particle-wall contacts (`[walls] law`).
    pub wall_law: WallLaw,
    /// The solver that runs the scene (`[numerics] model`). Under a quasi-static model from
    /// the start, the dynamic settings below are their defaults, unused, [`Scene::box_control`]
    /// is `None` (the box target is the `box_stress` of [`QuasiStatic::params`]), and a servo wall's `gain`
    /// and `max_speed` are unused (1 and `f64::MAX`): the wall is in force balance.
    pub model: Model,
    /// Temperature history, K.
    pub temperature: Schedule,
    /// Simulated time to run, s.
    pub end_time: f64,
    /// The particle integrator.
    pub integrator: Integrator,
    /// The time step.
    pub time_step: TimeStep,
    /// Factor on every mass.
    pub mass_scaling: f64,
    /// The energy drift that stops the run ([`SolverParams::energy_drift_limit`]).
    pub energy_drift_limit: Option<f64>,
    /// Neighbour-list skin, m.
    pub skin: f64,
    /// Where the scene's directory goes.
    pub directory: PathBuf,
    /// Simulated time between series rows, s.
    pub series_interval: f64,
    /// Simulated time between snapshots, s; 0 for none.
    pub snapshot_interval: f64,
    /// Simulated time between checkpoints, s; 0 for none.
    pub checkpoint_interval: f64,
    /// The chart of the run.
    pub chart: ChartSpec,
}

impl Scene {
    /// Names of the walls, in the order of [`Scene::walls`] (and of the solver's walls).
    #[must_use]
    pub fn wall_names(&self) -> Vec<String> {
        self.walls.iter().map(|(f, _)| f.name().to_owned()).collect()
    }

    /// The CSV columns of this scene's series: those of the dynamic solver, then under
    /// `model = "quasi-static"` the quasi-static solver's
    /// ([`NETWORK_SERIES`](crate::solver::output::NETWORK_SERIES)).
    #[must_use]
    pub fn columns(&self) -> Vec<String> {
        match self.model {
            Model::QuasiStatic(_) => crate::solver::output::network_columns(&self.wall_names()),
            _ => crate::solver::output::columns(&self.wall_names()),
        }
    }

    /// The output directory of the scene: `<directory>/<name>`.
    #[must_use]
    pub fn output_dir(&self) -> PathBuf {
        self.directory.join(&self.name)
    }

    /// The solver settings of the scene.
    #[must_use]
    #[allow(
        clippy::field_reassign_with_default,
        reason = "an option added later keeps its default here"
    )]
    pub fn solver_params(&self) -> SolverParams {
        let mut p = SolverParams::default();
        p.integrator = self.integrator;
        p.time_step = self.time_step;
        p.skin = self.skin;
        p.gravity = self.gravity;
        p.temperature = self.temperature.clone();
        p.box_control = self.box_control.clone();
        p.energy_drift_limit = self.energy_drift_limit;
        p
    }
}

impl SceneSpec {
    /// Checks every key and builds the scene; `default_name` is its name when the file gives
    /// none (the file name without `.toml`, say).
    ///
    /// # Errors
    /// A [`SpecError`] naming the table, key, value and valid range, or keys that do not fit
    /// together (a wall on a periodic axis, a key the chosen variant does not use, a missing
    /// required key).
    pub fn build(self, default_name: &str) -> Result<Scene, SpecError> {
        self.build_in(default_name, Path::new(""))
    }

    /// [`build`](Self::build) for a scene file in the directory `base`: `[packing] data` is
    /// read relative to it (`build` reads it relative to the working directory).
    ///
    /// # Errors
    /// As [`build`](Self::build); a [`SpecError::File`] for a data file that cannot be read,
    /// holds no atoms, or places an atom outside the box on a non-periodic axis.
    pub fn build_in(self, default_name: &str, base: &Path) -> Result<Scene, SpecError> {
        let name = self.name.clone().unwrap_or_else(|| default_name.to_owned());
        if name.is_empty()
            || name == "."
            || name == ".."
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(SpecError::out_of_range(
                "",
                "name",
                format!("{name:?}"),
                "a non-empty directory name of letters, digits, '-', '_' and '.'",
            ));
        }
        let periodic = self.domain.periodic;
        let gravity = DVec3::from_array(self.domain.gravity);
        if !gravity.is_finite() {
            return Err(SpecError::out_of_range(
                "box",
                "gravity",
                format!("{:?}", self.domain.gravity),
                "finite components in m/s^2",
            ));
        }
        let packing = self.packing.build(periodic, base)?;
        let density = match (self.material.density, &packing) {
            (Some(_), PackingSource::Data(_)) => {
                return Err(SpecError::unused(
                    "material",
                    Some("density"),
                    "with [packing] data (the file gives the densities)",
                ));
            }
            (d, _) => check(
                "material",
                "density",
                d.unwrap_or(ILLUSTRATIVE_DENSITY),
                |v| v > 0.0,
                "a finite value > 0 kg/m^3",
            )?,
        };
        let end_time = check(
            "process",
            "end_time",
            self.process.end_time,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        let temperature = match self.process.temperature.clone() {
            Some(t) => Schedule::temperature(t).map_err(|e| SpecError::parameter("process", e))?,
            None => SolverParams::default().temperature,
        };
        let law = self.law.build()?;
        let n = &self.numerics;
        let model_kind = n.model.unwrap_or_default();
        // When the quasi-static solver takes over: at once, or at the end of a blend's ramp.
        let from = match (&law, model_kind) {
            (_, ModelKind::Dynamic) => None,
            (Law::Blend(b), _) => Some(ramp_end(b.ramp(), &temperature, end_time)?),
            _ => Some(0.0),
        };
        let dynamic = from != Some(0.0);
        let walls = self.walls.build(periodic, dynamic)?;
        let wall_law = self.walls.wall_law(&self.law, !walls.is_empty())?;
        let box_control = self.domain.box_servo(dynamic)?;
        if from.is_none() {
            forbid_keys(n.quasi_static_keys(), "with model = \"dynamic\"")?;
        } else if !dynamic {
            forbid_keys(
                n.dynamic_keys(),
                "with model = \"quasi-static\" from the start (a dynamic key: the quasi-static \
                 solver has no inertia and no explicit step)",
            )?;
        }
        let integrator_name = n
            .integrator
            .clone()
            .unwrap_or_else(|| Integrator::default().name().to_owned());
        let integrator = Integrator::from_name(&integrator_name).ok_or_else(|| {
            let names: Vec<_> = Integrator::ALL
                .iter()
                .map(|i| format!("{:?}", i.name()))
                .collect();
            SpecError::out_of_range(
                "numerics",
                "integrator",
                format!("{integrator_name:?}"),
                format!("one of {}", names.join(", ")),
            )
        })?;
        let TimeStep::Auto {
            safety: default_safety,
            max: default_max,
        } = SolverParams::default().time_step
        else {
            unreachable!("the solver's default step is automatic")
        };
        let fixed_step = n.time_step.unwrap_or(0.0);
        let safety_factor = n.safety_factor.unwrap_or(default_safety);
        let mass_scaling = n.mass_scaling.unwrap_or(1.0);
        check_numerics(fixed_step, safety_factor, mass_scaling)?;
        let max = check(
            "numerics",
            "max_time_step",
            n.max_time_step.unwrap_or(default_max),
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        let time_step = if fixed_step > 0.0 {
            TimeStep::Fixed(fixed_step)
        } else {
            TimeStep::Auto {
                safety: safety_factor,
                max,
            }
        };
        let energy_drift_limit = match n.energy_drift_limit {
            None => Some(crate::stability::DriftMonitor::DEFAULT_LIMIT),
            Some(0.0) => None,
            Some(l) => Some(check(
                "numerics",
                "energy_drift_limit",
                l,
                |v| v > 0.0,
                "a finite fraction > 0 of the energy scale (0: no check)",
            )?),
        };
        let r_max = packing.max_radius();
        let skin = match n.skin {
            Some(s) => check(
                "numerics",
                "skin",
                s,
                |v| v > 0.0 && v <= 2.0 * r_max,
                "a value in (0, 2 r_max] m",
            )?,
            None => 0.2 * r_max,
        };
        let model = match from {
            None => Model::Dynamic,
            Some(from) => {
                let params = NetworkParams {
                    temperature: temperature.clone(),
                    skin,
                    box_stress: self.domain.stress_schedule()?,
                    ..NetworkParams::default()
                };
                Model::QuasiStatic(n.quasi_static(from, end_time, params)?)
            }
        };
        let o = &self.output;
        let series_interval = match o.series_interval {
            Some(v) => check(
                "output",
                "series_interval",
                v,
                |v| v > 0.0,
                "a finite value > 0 s",
            )?,
            None => end_time / 500.0,
        };
        let snapshot_interval = match o.snapshot_interval {
            Some(v) => check(
                "output",
                "snapshot_interval",
                v,
                |v| v >= 0.0,
                "a finite value >= 0 s (0 = no snapshots)",
            )?,
            None => end_time / 10.0,
        };
        check_counts(end_time, fixed_step, series_interval, snapshot_interval)?;
        // The automatic step never spans more than one output interval or the whole run, with
        // contacts or without (the solver bounds it further by the contacts and free flight).
        let time_step = match time_step {
            TimeStep::Auto { safety, max } => {
                let outputs = [end_time, series_interval, snapshot_interval];
                let cap = outputs.iter().filter(|v| **v > 0.0).fold(max, |m, v| m.min(*v));
                let fewest = end_time / cap;
                if fewest > MAX_STEPS {
                    return Err(SpecError::out_of_range(
                        "numerics",
                        "max_time_step",
                        max,
                        format!(
                            "a value >= {:.3e} s: the automatic step, at most {cap:.3e} s, would take at least \
                             {fewest:.3e} steps to reach end_time = {end_time:.3e} s, at most {MAX_STEPS:.0e} allowed",
                            end_time / MAX_STEPS
                        ),
                    ));
                }
                TimeStep::Auto { safety, max: cap }
            }
            fixed => fixed,
        };
        let checkpoint_interval = match o.checkpoint_interval {
            Some(v) => check(
                "output",
                "checkpoint_interval",
                v,
                |v| v >= 0.0,
                "a finite value >= 0 s (0 = no checkpoints)",
            )?,
            None => end_time / 20.0,
        };
        let chart = ChartSpec {
            x: o.chart_x.clone().unwrap_or_else(|| "time".into()),
            y: o.chart_y
                .clone()
                .unwrap_or_else(|| vec!["relative_density".into()]),
            log_x: o.chart_log_x,
            log_y: o.chart_log_y,
            title: o.chart_title.as_deref().unwrap_or(&name).trim().to_owned(),
        };
        let scene = Scene {
            name,
            packing,
            density,
            gravity,
            walls,
            box_control,
            law,
            wall_law,
            model,
            temperature,
            end_time,
            integrator,
            time_step,
            mass_scaling,
            energy_drift_limit,
            skin,
            directory: o.directory.clone().unwrap_or_else(|| PathBuf::from("results")),
            series_interval,
            snapshot_interval,
            checkpoint_interval,
            chart,
        };
        check_chart(&scene.chart, &scene.columns())?;
        Ok(scene)
    }
}

/// The first error for a key of `keys` given (`(key, given)`), not used `why`.
fn forbid_keys(keys: Vec<(&'static str, bool)>, why: &str) -> Result<(), SpecError> {
    match keys.into_iter().find(|(_, given)| *given) {
        Some((key, _)) => Err(SpecError::unused("numerics", Some(key), why)),
        None => Ok(()),
    }
}

impl NumericsTable {
    /// The keys of the dynamic solver alone, and whether each is given.
    fn dynamic_keys(&self) -> Vec<(&'static str, bool)> {
        vec![
            ("integrator", self.integrator.is_some()),
            ("time_step", self.time_step.is_some()),
            ("safety_factor", self.safety_factor.is_some()),
            ("max_time_step", self.max_time_step.is_some()),
            ("mass_scaling", self.mass_scaling.is_some()),
            ("energy_drift_limit", self.energy_drift_limit.is_some()),
        ]
    }

    /// The keys of the quasi-static solver alone, and whether each is given.
    fn quasi_static_keys(&self) -> Vec<(&'static str, bool)> {
        vec![
            ("tolerance", self.tolerance.is_some()),
            ("initial_step", self.initial_step.is_some()),
            ("max_step", self.max_step.is_some()),
            ("newton_tolerance", self.newton_tolerance.is_some()),
            ("max_newton_iterations", self.max_newton_iterations.is_some()),
            ("linear_tolerance", self.linear_tolerance.is_some()),
            ("max_linear_iterations", self.max_linear_iterations.is_some()),
            ("drag_ratio", self.drag_ratio.is_some()),
            ("smallest_overlap", self.smallest_overlap.is_some()),
        ]
    }

    /// The quasi-static settings, from `from` s on, for a run to `end_time`, on top of
    /// `params` (the temperature, skin and box stress filled in).
    fn quasi_static(
        &self,
        from: f64,
        end_time: f64,
        mut params: NetworkParams,
    ) -> Result<QuasiStatic, SpecError> {
        let t = "numerics";
        for (key, v) in [("initial_step", self.initial_step), ("max_step", self.max_step)] {
            if let Some(v) = v {
                check(
                    t,
                    key,
                    v,
                    |v| v > 0.0 && v <= end_time,
                    &format!("a value in (0, end_time = {end_time}] s"),
                )?;
            }
        }
        if let (Some(first), Some(max)) = (self.initial_step, self.max_step)
            && first > max
        {
            return Err(SpecError::out_of_range(
                t,
                "initial_step",
                first,
                format!("a value <= max_step = {max} s"),
            ));
        }
        let p = &mut params;
        p.tolerance = self.tolerance.unwrap_or(p.tolerance);
        p.initial_step = self.initial_step.or(p.initial_step);
        p.max_step = self.max_step.or(p.max_step);
        p.newton_tolerance = self.newton_tolerance.unwrap_or(p.newton_tolerance);
        p.max_newton_iterations = self.max_newton_iterations.unwrap_or(p.max_newton_iterations);
        p.linear_tolerance = self.linear_tolerance.unwrap_or(p.linear_tolerance);
        p.max_linear_iterations = self.max_linear_iterations.unwrap_or(p.max_linear_iterations);
        p.drag_ratio = self.drag_ratio.unwrap_or(p.drag_ratio);
        p.smallest_overlap = self.smallest_overlap.unwrap_or(p.smallest_overlap);
        // The library's checks, named by the keys (its settings are called as they are).
        params.validate().map_err(|e| SpecError::parameter(t, e))?;
        Ok(QuasiStatic { from, params })
    }
}

/// When a blend's `ramp` is over, s, for a run to `end_time` at `temperature`: the quasi-static
/// solver takes over there. An error when that is not before the end of the run.
fn ramp_end(ramp: &Ramp, temperature: &Schedule, end_time: f64) -> Result<f64, SpecError> {
    let end = match *ramp {
        Ramp::Time { start, duration } => Some(start + duration),
        Ramp::Temperature { start, span } => first_time_at(temperature, start + span),
    };
    match end {
        Some(t) if t < end_time => Ok(t.max(0.0)),
        _ => Err(SpecError::inconsistent(
            "numerics",
            format!(
                "model = \"quasi-static\" takes over from a blend law at the end of its ramp, \
                 which {}: the run would stay dynamic (use model = \"dynamic\", or end the ramp \
                 earlier)",
                match end {
                    Some(t) => format!("is at t = {t} s, not before end_time = {end_time} s"),
                    None => "the temperature never reaches".to_owned(),
                }
            ),
        )),
    }
}

/// The first time from 0 on at which the piecewise-linear `schedule` reaches `value`.
fn first_time_at(schedule: &Schedule, value: f64) -> Option<f64> {
    let points = schedule.breakpoints();
    if schedule.value(0.0) >= value {
        return Some(0.0);
    }
    points.windows(2).find_map(|w| {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        (t1 > 0.0 && v0 < value && v1 >= value).then(|| (t0 + (value - v0) / (v1 - v0) * (t1 - t0)).max(0.0))
    })
}

/// Most steps a scene with a fixed `time_step` may ask for (`end_time / time_step`).
pub const MAX_STEPS: f64 = 1.0e9;
/// Most rows `series_interval` may ask for (`end_time / series_interval`).
pub const MAX_SERIES_ROWS: f64 = 1.0e6;
/// Most snapshot files `snapshot_interval` may ask for (`end_time / snapshot_interval`).
pub const MAX_SNAPSHOTS: f64 = 1.0e4;

/// Refuses up front a run whose fixed step, series or snapshots would exceed [`MAX_STEPS`],
/// [`MAX_SERIES_ROWS`] or [`MAX_SNAPSHOTS`], with the figure.
fn check_counts(end_time: f64, time_step: f64, series: f64, snapshot: f64) -> Result<(), SpecError> {
    let over = |table: &str, key: &str, value: f64, what: &str, limit: f64| {
        let count = end_time / value;
        if count > limit {
            return Err(SpecError::out_of_range(
                table,
                key,
                value,
                format!(
                    "a value >= {:.3e} s: end_time / {key} = {count:.3e} {what}, at most {limit:.0e} allowed",
                    end_time / limit
                ),
            ));
        }
        Ok(())
    };
    if time_step > 0.0 {
        if time_step > end_time {
            return Err(SpecError::out_of_range(
                "numerics",
                "time_step",
                time_step,
                format!("a value <= end_time = {end_time} s: one step would overshoot the run"),
            ));
        }
        over("numerics", "time_step", time_step, "steps", MAX_STEPS)?;
    }
    over("output", "series_interval", series, "rows", MAX_SERIES_ROWS)?;
    if snapshot > 0.0 {
        over(
            "output",
            "snapshot_interval",
            snapshot,
            "snapshot files",
            MAX_SNAPSHOTS,
        )?;
    }
    Ok(())
}

/// The chart's columns are columns of the series.
fn check_chart(chart: &ChartSpec, columns: &[String]) -> Result<(), SpecError> {
    let expected = format!("one of the series columns: {}", columns.join(", "));
    if !columns.contains(&chart.x) {
        return Err(SpecError::out_of_range(
            "output",
            "chart_x",
            format!("{:?}", chart.x),
            expected,
        ));
    }
    if chart.y.is_empty() {
        return Err(SpecError::out_of_range(
            "output",
            "chart_y",
            "[]",
            "a non-empty list of series columns",
        ));
    }
    if let Some(bad) = chart.y.iter().find(|c| !columns.contains(c)) {
        return Err(SpecError::out_of_range(
            "output",
            "chart_y",
            format!("{bad:?}"),
            expected,
        ));
    }
    Ok(())
}
