//! A whole scene file ([`SceneSpec`]) and the validated scene it builds ([`Scene`]).

use super::ILLUSTRATIVE_DENSITY;
use super::error::{SpecError, check, check_numerics};
use super::law::LawSpec;
use crate::integrate::Integrator;
use crate::law::Law;
use crate::schedule::{Schedule, ScheduleSpec};
use crate::solver::packing::{Face, PackingSpec, SizeDistribution};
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

/// `sizes` of `[packing]`: the size distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizesKind {
    /// `"monodisperse"`: one `radius`.
    #[default]
    Monodisperse,
    /// `"uniform"`: uniform in `[min_radius, max_radius]`.
    Uniform,
    /// `"log-normal"`: `mean_radius` and `sigma`, truncated to `[min_radius, max_radius]`.
    LogNormal,
}

impl SizesKind {
    /// The kind as the file spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Monodisperse => "monodisperse",
            Self::Uniform => "uniform",
            Self::LogNormal => "log-normal",
        }
    }
}

/// `[packing]`: the generated initial packing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingTable {
    /// `count`: number of spheres.
    pub count: usize,
    /// `fraction`: packing fraction.
    pub fraction: f64,
    /// `sizes`: the size distribution.
    #[serde(default)]
    pub sizes: SizesKind,
    /// `radius`, m (monodisperse).
    pub radius: Option<f64>,
    /// `min_radius`, m (uniform, log-normal).
    pub min_radius: Option<f64>,
    /// `max_radius`, m (uniform, log-normal).
    pub max_radius: Option<f64>,
    /// `mean_radius`, m (log-normal).
    pub mean_radius: Option<f64>,
    /// `sigma` of `ln r` (log-normal).
    pub sigma: Option<f64>,
    /// `aspect`: relative edge lengths of the box.
    pub aspect: Option<[f64; 3]>,
    /// `seed` of the generator.
    pub seed: Option<u64>,
    /// `tolerance`: largest relative overlap left.
    pub tolerance: Option<f64>,
    /// `max_sweeps` of the overlap removal.
    pub max_sweeps: Option<usize>,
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

/// `[box]`: periodic axes, gravity and the box servo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoxTable {
    /// `periodic` axes x, y, z.
    pub periodic: [bool; 3],
    /// `gravity`, m/s^2.
    pub gravity: [f64; 3],
    /// `stress`: target mean stress of the box servo, Pa; the servo is on when given.
    pub stress: Option<ScheduleSpec>,
    /// `gain` of the box servo, 1/(Pa s).
    pub gain: Option<f64>,
    /// `max_strain_per_step` of the box servo.
    pub max_strain_per_step: Option<f64>,
}

impl Default for BoxTable {
    fn default() -> Self {
        Self {
            periodic: [true; 3],
            gravity: [0.0; 3],
            stress: None,
            gain: None,
            max_strain_per_step: None,
        }
    }
}

/// `motion` of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionKind {
    /// `"fixed"`: at rest.
    Fixed,
    /// `"velocity"`: at `speed`.
    Velocity,
    /// `"servo"`: to a `pressure`.
    Servo,
    /// `"none"`: no wall on this face.
    None,
}

impl MotionKind {
    /// The motion as the file spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Velocity => "velocity",
            Self::Servo => "servo",
            Self::None => "none",
        }
    }
}

/// `[walls.<face>]`: one wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallTable {
    /// `motion`, required.
    pub motion: MotionKind,
    /// `speed` along the inward normal, m/s (velocity).
    pub speed: Option<f64>,
    /// `pressure` target, Pa (servo).
    pub pressure: Option<ScheduleSpec>,
    /// `gain`, m/(s Pa) (servo).
    pub gain: Option<f64>,
    /// `max_speed`, m/s (servo).
    pub max_speed: Option<f64>,
}

/// `[walls]`: a table per face.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsTable {
    /// `[walls.x_min]`.
    pub x_min: Option<WallTable>,
    /// `[walls.x_max]`.
    pub x_max: Option<WallTable>,
    /// `[walls.y_min]`.
    pub y_min: Option<WallTable>,
    /// `[walls.y_max]`.
    pub y_max: Option<WallTable>,
    /// `[walls.z_min]`.
    pub z_min: Option<WallTable>,
    /// `[walls.z_max]`.
    pub z_max: Option<WallTable>,
}

impl WallsTable {
    /// The table of `face`, if given.
    #[must_use]
    pub fn get(&self, face: Face) -> Option<&WallTable> {
        match face {
            Face::XMin => self.x_min.as_ref(),
            Face::XMax => self.x_max.as_ref(),
            Face::YMin => self.y_min.as_ref(),
            Face::YMax => self.y_max.as_ref(),
            Face::ZMin => self.z_min.as_ref(),
            Face::ZMax => self.z_max.as_ref(),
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
    /// Neighbour-list skin, m.
    pub skin: f64,
    /// Where the scene's directory goes.
    pub directory: PathBuf,
    /// Simulated time between series rows, s.
    pub series_interval: f64,
    /// Simulated time between snapshots, s; 0 for none.
    pub snapshot_interval: f64,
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
            skin,
            directory: o.directory.clone().unwrap_or_else(|| PathBuf::from("results")),
            series_interval,
            snapshot_interval,
            chart,
        };
        check_chart(&scene.chart, &scene.columns())?;
        Ok(scene)
    }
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

impl PackingTable {
    /// The packing these keys ask for, on the `periodic` axes of `[box]`.
    fn build(&self, periodic: [bool; 3]) -> Result<PackingSpec, SpecError> {
        let t = "packing";
        let why = format!("with sizes = {:?}", self.sizes.name());
        let need = |key: &str, v: Option<f64>| v.ok_or_else(|| SpecError::missing(t, Some(key), &why));
        let forbid = |keys: &[(&str, Option<f64>)]| match keys.iter().find(|(_, v)| v.is_some()) {
            Some((key, _)) => Err(SpecError::unused(t, Some(key), &why)),
            None => Ok(()),
        };
        let sizes = match self.sizes {
            SizesKind::Monodisperse => {
                forbid(&[
                    ("min_radius", self.min_radius),
                    ("max_radius", self.max_radius),
                    ("mean_radius", self.mean_radius),
                    ("sigma", self.sigma),
                ])?;
                SizeDistribution::Monodisperse {
                    radius: need("radius", self.radius)?,
                }
            }
            SizesKind::Uniform => {
                forbid(&[
                    ("radius", self.radius),
                    ("mean_radius", self.mean_radius),
                    ("sigma", self.sigma),
                ])?;
                SizeDistribution::Uniform {
                    min: need("min_radius", self.min_radius)?,
                    max: need("max_radius", self.max_radius)?,
                }
            }
            SizesKind::LogNormal => {
                forbid(&[("radius", self.radius)])?;
                SizeDistribution::LogNormal {
                    mean: need("mean_radius", self.mean_radius)?,
                    sigma: need("sigma", self.sigma)?,
                    min: need("min_radius", self.min_radius)?,
                    max: need("max_radius", self.max_radius)?,
                }
            }
        };
        let d = PackingSpec::default();
        let spec = PackingSpec {
            count: self.count,
            sizes,
            fraction: self.fraction,
            aspect: self.aspect.map_or(d.aspect, DVec3::from_array),
            periodic,
            seed: self.seed.unwrap_or(d.seed),
            tolerance: self.tolerance.unwrap_or(d.tolerance),
            max_sweeps: self.max_sweeps.unwrap_or(d.max_sweeps),
        };
        spec.validate().map_err(|e| SpecError::parameter(t, e))?;
        Ok(spec)
    }
}

impl BoxTable {
    /// The box servo, when `stress` is given.
    fn box_servo(&self) -> Result<Option<BoxServo>, SpecError> {
        let t = "box";
        let Some(stress) = self.stress.clone() else {
            let why = "without stress (no box servo)";
            if self.gain.is_some() {
                return Err(SpecError::unused(t, Some("gain"), why));
            }
            if self.max_strain_per_step.is_some() {
                return Err(SpecError::unused(t, Some("max_strain_per_step"), why));
            }
            return Ok(None);
        };
        if self.periodic != [true; 3] {
            return Err(SpecError::inconsistent(
                t,
                format!(
                    "stress needs periodic = [true, true, true] (the box servo rescales a fully \
                     periodic box), got periodic = {:?}",
                    self.periodic
                ),
            ));
        }
        let stress = Schedule::new("stress", stress).map_err(|e| SpecError::parameter(t, e))?;
        let why = "with stress (the box servo)";
        let gain = self
            .gain
            .ok_or_else(|| SpecError::missing(t, Some("gain"), why))?;
        let gain = check(t, "gain", gain, |v| v > 0.0, "a finite value > 0 1/(Pa s)")?;
        let max_strain_per_step = check(
            t,
            "max_strain_per_step",
            self.max_strain_per_step.unwrap_or(1e-5),
            |v| v > 0.0 && v <= 0.01,
            "a value in (0, 0.01]",
        )?;
        Ok(Some(BoxServo {
            stress,
            gain,
            max_strain_per_step,
        }))
    }
}

impl WallsTable {
    /// The walls of the non-periodic axes, in face order.
    fn build(&self, periodic: [bool; 3]) -> Result<Vec<(Face, WallMotion)>, SpecError> {
        let mut out = Vec::new();
        for face in Face::ALL {
            let table = format!("walls.{}", face.name());
            let spec = self.get(face);
            if periodic[face.axis()] {
                if spec.is_some() {
                    return Err(SpecError::inconsistent(
                        &table,
                        format!(
                            "is on a periodic axis ([box] periodic = {periodic:?}): remove it or make \
                             the axis non-periodic"
                        ),
                    ));
                }
                continue;
            }
            let motion = match spec {
                None => Some(WallMotion::Fixed),
                Some(spec) => spec.motion(&table)?,
            };
            out.extend(motion.map(|m| (face, m)));
        }
        Ok(out)
    }
}

impl WallTable {
    /// The wall's motion, `None` for `motion = "none"` (no wall).
    fn motion(&self, table: &str) -> Result<Option<WallMotion>, SpecError> {
        let why = format!("with motion = {:?}", self.motion.name());
        let forbid = |keys: &[(&str, bool)]| match keys.iter().find(|(_, given)| *given) {
            Some((key, _)) => Err(SpecError::unused(table, Some(key), &why)),
            None => Ok(()),
        };
        let need = |key: &str, v: Option<f64>| v.ok_or_else(|| SpecError::missing(table, Some(key), &why));
        let speed = ("speed", self.speed.is_some());
        let pressure = ("pressure", self.pressure.is_some());
        let gain = ("gain", self.gain.is_some());
        let max_speed = ("max_speed", self.max_speed.is_some());
        Ok(match self.motion {
            MotionKind::None => {
                forbid(&[speed, pressure, gain, max_speed])?;
                None
            }
            MotionKind::Fixed => {
                forbid(&[speed, pressure, gain, max_speed])?;
                Some(WallMotion::Fixed)
            }
            MotionKind::Velocity => {
                forbid(&[pressure, gain, max_speed])?;
                let v = need("speed", self.speed)?;
                Some(WallMotion::Velocity(check(
                    table,
                    "speed",
                    v,
                    |_| true,
                    "a finite value in m/s",
                )?))
            }
            MotionKind::Servo => {
                forbid(&[speed])?;
                let p = self
                    .pressure
                    .clone()
                    .ok_or_else(|| SpecError::missing(table, Some("pressure"), &why))?;
                let pressure = Schedule::new("pressure", p).map_err(|e| SpecError::parameter(table, e))?;
                let gain = need("gain", self.gain)?;
                let gain = check(table, "gain", gain, |v| v > 0.0, "a finite value > 0 m/(s Pa)")?;
                let max_speed = need("max_speed", self.max_speed)?;
                let max_speed = check(
                    table,
                    "max_speed",
                    max_speed,
                    |v| v > 0.0,
                    "a finite value > 0 m/s",
                )?;
                Some(WallMotion::Servo {
                    pressure,
                    gain,
                    max_speed,
                })
            }
        })
    }
}
