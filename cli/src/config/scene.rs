//! Scene files of the `scene` example: TOML, SI units, unknown keys rejected; every value is
//! checked on loading and an error names the file, the key, the value and the valid range.
//! Every key is documented in `docs/scenes.md`.

#![allow(dead_code)]

use glam::DVec3;
use serde::Deserialize;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, NeckLaw, SinteringRadius, Stiffness};
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::solver::packing::{Face, PackingSpec, SizeDistribution};
use sinterdem::solver::{BoxServo, TimeStep, WallMotion};
use sinterdem::{
    Blend, KelvinVoigt, KelvinVoigtParams, MaxwellScheme, ParameterError, Ramp, Sintering, SinteringParams,
};
use std::path::{Path, PathBuf};

/// A message for the user, already naming file, key, value and range.
#[derive(Debug)]
pub struct SceneError(pub String);

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

// ---------------------------------------------------------------------------------------------
// The file as written.

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: Option<String>,
    pub packing: PackingSection,
    #[serde(default)]
    pub material: MaterialSection,
    #[serde(default, rename = "box")]
    pub domain: BoxSection,
    #[serde(default)]
    pub walls: WallsSection,
    pub law: LawSection,
    pub process: ProcessSection,
    #[serde(default)]
    pub numerics: NumericsSection,
    #[serde(default)]
    pub output: OutputSection,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SizesKind {
    #[default]
    Monodisperse,
    Uniform,
    LogNormal,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSection {
    pub count: usize,
    pub fraction: f64,
    #[serde(default)]
    pub sizes: SizesKind,
    pub radius: Option<f64>,
    pub min_radius: Option<f64>,
    pub max_radius: Option<f64>,
    pub mean_radius: Option<f64>,
    pub sigma: Option<f64>,
    pub aspect: Option<[f64; 3]>,
    pub seed: Option<u64>,
    pub tolerance: Option<f64>,
    pub max_sweeps: Option<usize>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialSection {
    pub density: f64,
}

impl Default for MaterialSection {
    fn default() -> Self {
        Self { density: 5900.0 }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoxSection {
    pub periodic: [bool; 3],
    pub gravity: [f64; 3],
    /// Target mean stress of the box servo, Pa; the servo is on when given.
    pub stress: Option<ScheduleSpec>,
    pub gain: Option<f64>,
    pub max_strain_per_step: Option<f64>,
}

impl Default for BoxSection {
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionKind {
    Fixed,
    Velocity,
    Servo,
    None,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSection {
    pub motion: MotionKind,
    pub speed: Option<f64>,
    pub pressure: Option<ScheduleSpec>,
    pub gain: Option<f64>,
    pub max_speed: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsSection {
    pub x_min: Option<WallSection>,
    pub x_max: Option<WallSection>,
    pub y_min: Option<WallSection>,
    pub y_max: Option<WallSection>,
    pub z_min: Option<WallSection>,
    pub z_max: Option<WallSection>,
}

impl WallsSection {
    fn get(&self, face: Face) -> Option<&WallSection> {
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    KelvinVoigt,
    Sintering,
    Blend,
}

impl LawKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::KelvinVoigt => "kelvin-voigt",
            Self::Sintering => "sintering",
            Self::Blend => "blend",
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSection {
    pub kind: LawKind,
    pub kelvin_voigt: Option<KelvinVoigtSection>,
    pub sintering: Option<SinteringSection>,
    pub blend: Option<BlendSection>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KelvinVoigtSection {
    pub stiffness: f64,
    pub damping_ratio: f64,
}

impl Default for KelvinVoigtSection {
    fn default() -> Self {
        Self {
            stiffness: 1.0e4,
            damping_ratio: 0.7,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SinteringSection {
    pub stiffness: f64,
    pub elastic_damping_ratio: f64,
    pub scheme: MaxwellScheme,
    pub surface_energy: f64,
    pub dihedral_angle: f64,
    pub atomic_volume: f64,
    pub boundary_diffusion: f64,
    pub activation_energy: f64,
    pub time_scale: f64,
    pub neck_law: NeckLaw,
    pub sintering_radius: SinteringRadius,
}

impl Default for SinteringSection {
    /// MODEL.md §7 with `k_n = 1e4 N/m`, no elastic damping, exponential scheme.
    fn default() -> Self {
        let s = SinteringParams::default();
        Self {
            stiffness: 1.0e4,
            elastic_damping_ratio: 0.0,
            scheme: s.scheme,
            surface_energy: s.surface_energy,
            dihedral_angle: s.dihedral_angle,
            atomic_volume: s.atomic_volume,
            boundary_diffusion: s.boundary_diffusion,
            activation_energy: s.activation_energy,
            time_scale: s.time_scale,
            neck_law: s.neck_law,
            sintering_radius: s.sintering_radius,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RampKind {
    #[default]
    Time,
    Temperature,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSection {
    #[serde(default)]
    pub ramp: RampKind,
    pub start: f64,
    #[serde(default)]
    pub width: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSection {
    pub end_time: f64,
    pub temperature: Option<ScheduleSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NumericsSection {
    pub integrator: String,
    pub time_step: f64,
    pub safety_factor: f64,
    pub max_time_step: f64,
    pub mass_scaling: f64,
    pub skin: Option<f64>,
}

impl Default for NumericsSection {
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

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    pub directory: Option<PathBuf>,
    pub series_interval: Option<f64>,
    pub snapshot_interval: Option<f64>,
    pub chart_x: Option<String>,
    pub chart_y: Option<Vec<String>>,
    #[serde(default)]
    pub chart_log_x: bool,
    #[serde(default)]
    pub chart_log_y: bool,
    pub chart_title: Option<String>,
}

// ---------------------------------------------------------------------------------------------
// The validated scene.

/// The contact law of a scene.
#[derive(Debug, Clone, Copy)]
pub enum SceneLaw {
    KelvinVoigt(KelvinVoigt),
    Sintering(Sintering),
    Blend(Blend<KelvinVoigt, Sintering>),
}

impl SceneLaw {
    pub fn name(&self) -> &'static str {
        match self {
            Self::KelvinVoigt(_) => "kelvin-voigt",
            Self::Sintering(_) => "sintering",
            Self::Blend(_) => "blend",
        }
    }
}

/// The chart drawn at the end of a run: columns of the CSV series.
#[derive(Debug, Clone)]
pub struct ChartSpec {
    pub x: String,
    pub y: Vec<String>,
    pub log_x: bool,
    pub log_y: bool,
    pub title: String,
}

/// A validated scene, ready to run.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Where it was read from (for messages).
    pub source: String,
    pub name: String,
    pub packing: PackingSpec,
    pub density: f64,
    pub gravity: DVec3,
    /// The walls to build, in face order.
    pub walls: Vec<(Face, WallMotion)>,
    /// The stress-controlled periodic box, if any.
    pub box_control: Option<BoxServo>,
    pub law: SceneLaw,
    pub temperature: Schedule,
    pub end_time: f64,
    pub integrator: Integrator,
    pub time_step: TimeStep,
    pub mass_scaling: f64,
    pub skin: f64,
    pub directory: PathBuf,
    pub series_interval: f64,
    pub snapshot_interval: f64,
    pub chart: ChartSpec,
}

impl Scene {
    /// Reads and validates the scene file at `path`.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError(format!("{}: cannot read the scene file: {e}", path.display())))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        Self::parse(&text, &path.display().to_string(), &stem)
    }

    /// Parses and validates scene `text`; `source` names it in messages and `default_name`
    /// is the scene name when the file gives none.
    pub fn parse(text: &str, source: &str, default_name: &str) -> Result<Self, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| SceneError(format!("{source}: {e}")))?;
        Validator { source }.scene(file, default_name)
    }

    /// Names of the walls, in the order of [`Scene::walls`] (and of the solver's walls).
    pub fn wall_names(&self) -> Vec<String> {
        self.walls.iter().map(|(f, _)| f.name().to_owned()).collect()
    }

    /// The CSV columns of this scene's series.
    pub fn columns(&self) -> Vec<String> {
        sinterdem::solver::output::columns(&self.wall_names())
    }

    /// The output directory of the scene: `<directory>/<name>`.
    pub fn output_dir(&self) -> PathBuf {
        self.directory.join(&self.name)
    }
}

struct Validator<'a> {
    source: &'a str,
}

impl Validator<'_> {
    fn fail(&self, section: &str, key: &str, value: impl std::fmt::Display, expected: &str) -> SceneError {
        SceneError(format!(
            "{}: [{section}] {key} = {value} is out of range: expected {expected}",
            self.source
        ))
    }

    fn param(&self, section: &str, e: ParameterError) -> SceneError {
        SceneError(format!("{}: [{section}] {e}", self.source))
    }

    fn check(
        &self,
        section: &str,
        key: &str,
        value: f64,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, SceneError> {
        if value.is_finite() && ok(value) {
            Ok(value)
        } else {
            Err(self.fail(section, key, value, expected))
        }
    }

    fn unused(&self, section: &str, key: &str, why: &str) -> SceneError {
        SceneError(format!(
            "{}: [{section}] {key} is not used {why}: remove it",
            self.source
        ))
    }

    fn required(&self, section: &str, key: &str, why: &str) -> SceneError {
        SceneError(format!(
            "{}: [{section}] {key} is missing: it is required {why}",
            self.source
        ))
    }

    fn scene(&self, f: SceneFile, default_name: &str) -> Result<Scene, SceneError> {
        let name = f.name.clone().unwrap_or_else(|| default_name.to_owned());
        if name.is_empty()
            || name == "."
            || name == ".."
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(SceneError(format!(
                "{}: name = {name:?} is out of range: expected a non-empty directory name of \
                 letters, digits, '-', '_' and '.'",
                self.source
            )));
        }
        let periodic = f.domain.periodic;
        let gravity = DVec3::from_array(f.domain.gravity);
        if !gravity.is_finite() {
            return Err(self.fail(
                "box",
                "gravity",
                format!("{:?}", f.domain.gravity),
                "finite components in m/s^2",
            ));
        }
        let packing = self.packing(&f.packing, periodic)?;
        let density = self.check(
            "material",
            "density",
            f.material.density,
            |v| v > 0.0,
            "a finite value > 0 kg/m^3",
        )?;
        let walls = self.walls(&f.walls, periodic)?;
        let box_control = self.box_servo(&f.domain)?;
        let end_time = self.check(
            "process",
            "end_time",
            f.process.end_time,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        let temperature = Schedule::temperature(
            f.process
                .temperature
                .clone()
                .unwrap_or(ScheduleSpec::Constant(293.15)),
        )
        .map_err(|mut e| {
            e.parameter = "temperature";
            self.param("process", e)
        })?;
        let law = self.law(&f.law)?;
        let n = &f.numerics;
        let integrator = Integrator::from_name(&n.integrator).ok_or_else(|| {
            let names: Vec<_> = Integrator::ALL
                .iter()
                .map(|i| format!("{:?}", i.name()))
                .collect();
            self.fail(
                "numerics",
                "integrator",
                format!("{:?}", n.integrator),
                &format!("one of {}", names.join(", ")),
            )
        })?;
        self.check(
            "numerics",
            "time_step",
            n.time_step,
            |v| v >= 0.0,
            "a finite value >= 0 s (0 = automatic)",
        )?;
        let safety = self.check(
            "numerics",
            "safety_factor",
            n.safety_factor,
            |v| v > 0.0 && v <= 1.0,
            "a value in (0, 1]",
        )?;
        let max = self.check(
            "numerics",
            "max_time_step",
            n.max_time_step,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        let time_step = if n.time_step > 0.0 {
            TimeStep::Fixed(n.time_step)
        } else {
            TimeStep::Auto { safety, max }
        };
        let mass_scaling = self.check(
            "numerics",
            "mass_scaling",
            n.mass_scaling,
            |v| v > 0.0,
            "a finite value > 0",
        )?;
        let r_max = packing.sizes.max_radius();
        let skin = match n.skin {
            Some(s) => self.check(
                "numerics",
                "skin",
                s,
                |v| v > 0.0 && v <= 2.0 * r_max,
                "a value in (0, 2 r_max] m",
            )?,
            None => 0.2 * r_max,
        };
        let o = &f.output;
        let series_interval = match o.series_interval {
            Some(v) => self.check(
                "output",
                "series_interval",
                v,
                |v| v > 0.0,
                "a finite value > 0 s",
            )?,
            None => end_time / 500.0,
        };
        let snapshot_interval = match o.snapshot_interval {
            Some(v) => self.check(
                "output",
                "snapshot_interval",
                v,
                |v| v >= 0.0,
                "a finite value >= 0 s (0 = no snapshots)",
            )?,
            None => end_time / 10.0,
        };
        let mut scene = Scene {
            source: self.source.to_owned(),
            chart: ChartSpec {
                x: o.chart_x.clone().unwrap_or_else(|| "time".into()),
                y: o.chart_y
                    .clone()
                    .unwrap_or_else(|| vec!["relative_density".into()]),
                log_x: o.chart_log_x,
                log_y: o.chart_log_y,
                title: o.chart_title.clone().unwrap_or_else(|| name.clone()),
            },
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
        };
        let columns = scene.columns();
        let known = |c: &String| columns.contains(c);
        let expected = format!("one of the series columns: {}", columns.join(", "));
        if !known(&scene.chart.x) {
            return Err(self.fail("output", "chart_x", format!("{:?}", scene.chart.x), &expected));
        }
        if scene.chart.y.is_empty() {
            return Err(self.fail("output", "chart_y", "[]", "a non-empty list of series columns"));
        }
        if let Some(bad) = scene.chart.y.iter().find(|c| !known(c)) {
            return Err(self.fail("output", "chart_y", format!("{bad:?}"), &expected));
        }
        scene.chart.title = scene.chart.title.trim().to_owned();
        Ok(scene)
    }

    fn packing(&self, p: &PackingSection, periodic: [bool; 3]) -> Result<PackingSpec, SceneError> {
        let s = "packing";
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| self.required(s, key, &format!("with sizes = {:?}", kind_name(p.sizes))))
        };
        let forbid = |key: &str, v: Option<f64>| {
            if v.is_some() {
                Err(self.unused(s, key, &format!("with sizes = {:?}", kind_name(p.sizes))))
            } else {
                Ok(())
            }
        };
        let sizes = match p.sizes {
            SizesKind::Monodisperse => {
                forbid("min_radius", p.min_radius)?;
                forbid("max_radius", p.max_radius)?;
                forbid("mean_radius", p.mean_radius)?;
                forbid("sigma", p.sigma)?;
                SizeDistribution::Monodisperse {
                    radius: need("radius", p.radius)?,
                }
            }
            SizesKind::Uniform => {
                forbid("radius", p.radius)?;
                forbid("mean_radius", p.mean_radius)?;
                forbid("sigma", p.sigma)?;
                SizeDistribution::Uniform {
                    min: need("min_radius", p.min_radius)?,
                    max: need("max_radius", p.max_radius)?,
                }
            }
            SizesKind::LogNormal => {
                forbid("radius", p.radius)?;
                SizeDistribution::LogNormal {
                    mean: need("mean_radius", p.mean_radius)?,
                    sigma: need("sigma", p.sigma)?,
                    min: need("min_radius", p.min_radius)?,
                    max: need("max_radius", p.max_radius)?,
                }
            }
        };
        let d = PackingSpec::default();
        let spec = PackingSpec {
            count: p.count,
            sizes,
            fraction: p.fraction,
            aspect: p.aspect.map_or(d.aspect, DVec3::from_array),
            periodic,
            seed: p.seed.unwrap_or(d.seed),
            tolerance: p.tolerance.unwrap_or(d.tolerance),
            max_sweeps: p.max_sweeps.unwrap_or(d.max_sweeps),
        };
        spec.validate().map_err(|e| self.param(s, e))?;
        Ok(spec)
    }

    fn box_servo(&self, b: &BoxSection) -> Result<Option<BoxServo>, SceneError> {
        let s = "box";
        let Some(stress) = b.stress.clone() else {
            if b.gain.is_some() {
                return Err(self.unused(s, "gain", "without stress (no box servo)"));
            }
            if b.max_strain_per_step.is_some() {
                return Err(self.unused(s, "max_strain_per_step", "without stress (no box servo)"));
            }
            return Ok(None);
        };
        if b.periodic != [true; 3] {
            return Err(SceneError(format!(
                "{}: [box] stress needs periodic = [true, true, true] (the box servo rescales a \
                 fully periodic box), got periodic = {:?}",
                self.source, b.periodic
            )));
        }
        let stress = Schedule::new("stress", stress).map_err(|e| self.param(s, e))?;
        let why = "with stress (the box servo)";
        let gain = b.gain.ok_or_else(|| self.required(s, "gain", why))?;
        let gain = self.check(s, "gain", gain, |v| v > 0.0, "a finite value > 0 1/(Pa s)")?;
        let max_strain_per_step = self.check(
            s,
            "max_strain_per_step",
            b.max_strain_per_step.unwrap_or(1e-5),
            |v| v > 0.0 && v <= 0.01,
            "a value in (0, 0.01]",
        )?;
        Ok(Some(BoxServo {
            stress,
            gain,
            max_strain_per_step,
        }))
    }

    fn walls(&self, w: &WallsSection, periodic: [bool; 3]) -> Result<Vec<(Face, WallMotion)>, SceneError> {
        let mut out = Vec::new();
        for face in Face::ALL {
            let section = format!("walls.{}", face.name());
            let spec = w.get(face);
            if periodic[face.axis()] {
                if spec.is_some() {
                    return Err(SceneError(format!(
                        "{}: [{section}] is on a periodic axis ([box] periodic = {periodic:?}): remove \
                         it or make the axis non-periodic",
                        self.source
                    )));
                }
                continue;
            }
            let Some(spec) = spec else {
                out.push((face, WallMotion::Fixed));
                continue;
            };
            let why = format!("with motion = {:?}", motion_name(spec.motion));
            let forbid = |key: &str, present: bool| {
                if present {
                    Err(self.unused(&section, key, &why))
                } else {
                    Ok(())
                }
            };
            let motion = match spec.motion {
                MotionKind::None => {
                    forbid("speed", spec.speed.is_some())?;
                    forbid("pressure", spec.pressure.is_some())?;
                    forbid("gain", spec.gain.is_some())?;
                    forbid("max_speed", spec.max_speed.is_some())?;
                    continue;
                }
                MotionKind::Fixed => {
                    forbid("speed", spec.speed.is_some())?;
                    forbid("pressure", spec.pressure.is_some())?;
                    forbid("gain", spec.gain.is_some())?;
                    forbid("max_speed", spec.max_speed.is_some())?;
                    WallMotion::Fixed
                }
                MotionKind::Velocity => {
                    forbid("pressure", spec.pressure.is_some())?;
                    forbid("gain", spec.gain.is_some())?;
                    forbid("max_speed", spec.max_speed.is_some())?;
                    let v = spec.speed.ok_or_else(|| self.required(&section, "speed", &why))?;
                    WallMotion::Velocity(self.check(
                        &section,
                        "speed",
                        v,
                        |_| true,
                        "a finite value in m/s",
                    )?)
                }
                MotionKind::Servo => {
                    forbid("speed", spec.speed.is_some())?;
                    let p = spec
                        .pressure
                        .clone()
                        .ok_or_else(|| self.required(&section, "pressure", &why))?;
                    let pressure = Schedule::new("pressure", p).map_err(|e| self.param(&section, e))?;
                    let gain = spec.gain.ok_or_else(|| self.required(&section, "gain", &why))?;
                    let gain =
                        self.check(&section, "gain", gain, |v| v > 0.0, "a finite value > 0 m/(s Pa)")?;
                    let max_speed = spec
                        .max_speed
                        .ok_or_else(|| self.required(&section, "max_speed", &why))?;
                    let max_speed = self.check(
                        &section,
                        "max_speed",
                        max_speed,
                        |v| v > 0.0,
                        "a finite value > 0 m/s",
                    )?;
                    WallMotion::Servo {
                        pressure,
                        gain,
                        max_speed,
                    }
                }
            };
            out.push((face, motion));
        }
        Ok(out)
    }

    fn law(&self, l: &LawSection) -> Result<SceneLaw, SceneError> {
        let why = format!("with kind = {:?}", l.kind.name());
        let uses_kv = matches!(l.kind, LawKind::KelvinVoigt | LawKind::Blend);
        let uses_s = matches!(l.kind, LawKind::Sintering | LawKind::Blend);
        if !uses_kv && l.kelvin_voigt.is_some() {
            return Err(SceneError(format!(
                "{}: [law.kelvin_voigt] is not used {why}: remove it",
                self.source
            )));
        }
        if !uses_s && l.sintering.is_some() {
            return Err(SceneError(format!(
                "{}: [law.sintering] is not used {why}: remove it",
                self.source
            )));
        }
        if l.kind != LawKind::Blend && l.blend.is_some() {
            return Err(SceneError(format!(
                "{}: [law.blend] is not used {why}: remove it",
                self.source
            )));
        }
        let kv = {
            let k = l.kelvin_voigt.clone().unwrap_or_default();
            KelvinVoigt::new(KelvinVoigtParams {
                stiffness: Stiffness::Constant(k.stiffness),
                damping: Damping::Ratio(k.damping_ratio),
                no_tension: true,
            })
            .map_err(|e| self.param("law.kelvin_voigt", e))?
        };
        let sintering = {
            let s = l.sintering.clone().unwrap_or_default();
            Sintering::new(SinteringParams {
                stiffness: Stiffness::Constant(s.stiffness),
                scheme: s.scheme,
                elastic_damping: Damping::Ratio(s.elastic_damping_ratio),
                surface_energy: s.surface_energy,
                dihedral_angle: s.dihedral_angle,
                sintering_radius: s.sintering_radius,
                neck_law: s.neck_law,
                atomic_volume: s.atomic_volume,
                boundary_diffusion: s.boundary_diffusion,
                activation_energy: s.activation_energy,
                time_scale: s.time_scale,
            })
            .map_err(|mut e| {
                if e.parameter == "damping_ratio" {
                    e.parameter = "elastic_damping_ratio";
                }
                self.param("law.sintering", e)
            })?
        };
        Ok(match l.kind {
            LawKind::KelvinVoigt => SceneLaw::KelvinVoigt(kv),
            LawKind::Sintering => SceneLaw::Sintering(sintering),
            LawKind::Blend => {
                let b = l.blend.as_ref().ok_or_else(|| {
                    SceneError(format!(
                        "{}: [law.blend] is missing: it is required {why}",
                        self.source
                    ))
                })?;
                let ramp = match b.ramp {
                    RampKind::Time => Ramp::Time {
                        start: b.start,
                        duration: b.width,
                    },
                    RampKind::Temperature => Ramp::Temperature {
                        start: b.start,
                        span: b.width,
                    },
                };
                let blend = Blend::new(kv, sintering, ramp).map_err(|mut e| {
                    if e.parameter == "duration" || e.parameter == "span" {
                        e.parameter = "width";
                    }
                    self.param("law.blend", e)
                })?;
                SceneLaw::Blend(blend)
            }
        })
    }
}

fn kind_name(k: SizesKind) -> &'static str {
    match k {
        SizesKind::Monodisperse => "monodisperse",
        SizesKind::Uniform => "uniform",
        SizesKind::LogNormal => "log-normal",
    }
}

fn motion_name(m: MotionKind) -> &'static str {
    match m {
        MotionKind::Fixed => "fixed",
        MotionKind::Velocity => "velocity",
        MotionKind::Servo => "servo",
        MotionKind::None => "none",
    }
}
