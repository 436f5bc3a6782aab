//! A whole scene file ([`SceneSpec`]) and the validated scene it builds ([`Scene`]).

use super::ILLUSTRATIVE_DENSITY;
use super::error::{SpecError, check, check_numerics};
use super::law::LawSpec;
use super::packing::PackingTable;
use super::walls::{BoxTable, WallsTable};
use crate::integrate::Integrator;
use crate::law::Law;
use crate::schedule::{Schedule, ScheduleSpec};
use crate::solver::packing::{Face, PackingSpec};
use crate::solver::{BoxServo, SolverParams, TimeStep, WallMotion};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialTable {
    /// `density`: solid density, kg/m^3.
    pub density: f64,
}

impl Default for MaterialTable {
    fn default() -> Self {
        Self {
            density: ILLUSTRATIVE_DENSITY,
        }
    }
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

/// `[numerics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NumericsTable {
    /// `integrator`, by name (an unknown name is an error listing the known ones).
    pub integrator: String,
    /// `time_step`: a fixed step in s, 0 for the automatic step.
    pub time_step: f64,
    /// `safety_factor` of the automatic step.
    pub safety_factor: f64,
    /// `max_time_step` of the automatic step, s.
    pub max_time_step: f64,
    /// `mass_scaling`: factor on every mass.
    pub mass_scaling: f64,
    /// `skin` of the neighbour list, m; `0.2 r_max` when absent.
    pub skin: Option<f64>,
    /// `energy_drift_limit`: the drift of the energy books, as a fraction of the run's energy
    /// scale, that stops the run as a slow blow-up; 0 switches the check off;
    /// [`DriftMonitor::DEFAULT_LIMIT`](crate::stability::DriftMonitor::DEFAULT_LIMIT) when
    /// absent.
    pub energy_drift_limit: Option<f64>,
}

impl Default for NumericsTable {
    /// The default integrator and the automatic step of [`SolverParams::default`].
    fn default() -> Self {
        Self {
            integrator: Integrator::default().name().to_owned(),
            time_step: 0.0,
            safety_factor: 0.5,
            max_time_step: 1.0,
            mass_scaling: 1.0,
            skin: None,
            energy_drift_limit: None,
        }
    }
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
    /// The packing to generate.
    pub packing: PackingSpec,
    /// Solid density, kg/m^3.
    pub density: f64,
    /// Gravitational acceleration, m/s^2.
    pub gravity: DVec3,
    /// The walls to build, in face order.
    pub walls: Vec<(Face, WallMotion)>,
    /// The stress-controlled periodic box, if any.
    pub box_control: Option<BoxServo>,
    /// The contact law.
    pub law: Law,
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

    /// The CSV columns of this scene's series.
    #[must_use]
    pub fn columns(&self) -> Vec<String> {
        crate::solver::output::columns(&self.wall_names())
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
        let packing = self.packing.build(periodic)?;
        let density = check(
            "material",
            "density",
            self.material.density,
            |v| v > 0.0,
            "a finite value > 0 kg/m^3",
        )?;
        let walls = self.walls.build(periodic)?;
        let box_control = self.domain.box_servo()?;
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
        let integrator = Integrator::from_name(&n.integrator).ok_or_else(|| {
            let names: Vec<_> = Integrator::ALL
                .iter()
                .map(|i| format!("{:?}", i.name()))
                .collect();
            SpecError::out_of_range(
                "numerics",
                "integrator",
                format!("{:?}", n.integrator),
                format!("one of {}", names.join(", ")),
            )
        })?;
        check_numerics(n.time_step, n.safety_factor, n.mass_scaling)?;
        let max = check(
            "numerics",
            "max_time_step",
            n.max_time_step,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        let time_step = if n.time_step > 0.0 {
            TimeStep::Fixed(n.time_step)
        } else {
            TimeStep::Auto {
                safety: n.safety_factor,
                max,
            }
        };
        let mass_scaling = n.mass_scaling;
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
        let r_max = packing.sizes.max_radius();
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
        check_counts(end_time, n.time_step, series_interval, snapshot_interval)?;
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
