//! The `sinter_pair` configuration: TOML, SI units, every key optional with the built-in
//! default, unknown keys and out-of-range values rejected with the file, key, value and range.

use serde::Deserialize;
use sinterdem::material::{Damping, NeckLaw, SinteringRadius, Stiffness};
use sinterdem::pair::{DynamicOptions, PairSetup, QuasiStaticOptions};
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::{
    KelvinVoigt, KelvinVoigtParams, MaxwellScheme, ParameterError, Ramp, Sintering, SinteringParams,
};
use std::path::Path;

/// A message for the user, already naming file, key, value and range.
#[derive(Debug)]
pub struct ConfigError(pub String);

/// Which two-particle model solves the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    QuasiStatic,
    Dynamic,
}

impl Model {
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "quasi-static" => Some(Self::QuasiStatic),
            "dynamic" => Some(Self::Dynamic),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::QuasiStatic => "quasi-static",
            Self::Dynamic => "dynamic",
        }
    }
}

/// The load, where it is constant (the exact reference needs that).
fn constant_value(spec: &ScheduleSpec) -> Option<f64> {
    match spec {
        ScheduleSpec::Constant(v) => Some(*v),
        ScheduleSpec::Table(points) => points.windows(2).all(|w| w[0].1 == w[1].1).then(|| points[0].1),
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Particles {
    pub radii: [f64; 2],
    pub density: f64,
    pub initial_overlap: f64,
}

impl Default for Particles {
    fn default() -> Self {
        Self {
            radii: [10e-6, 10e-6],
            density: 5900.0,
            initial_overlap: 1e-9,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Contact {
    pub stiffness: f64,
    pub damping_ratio: f64,
    pub surface_energy: f64,
    pub dihedral_angle: f64,
    pub atomic_volume: f64,
    pub boundary_diffusion: f64,
    pub activation_energy: f64,
    pub neck_law: NeckLaw,
    pub sintering_radius: SinteringRadius,
    pub time_scale: f64,
}

impl Default for Contact {
    /// MODEL.md §7, with a spring stiff enough that `F/k_n` stays far below the viscous
    /// displacement.
    fn default() -> Self {
        let s = SinteringParams::default();
        Self {
            stiffness: 1.0e6,
            damping_ratio: 0.7,
            surface_energy: s.surface_energy,
            dihedral_angle: s.dihedral_angle,
            atomic_volume: s.atomic_volume,
            boundary_diffusion: s.boundary_diffusion,
            activation_energy: s.activation_energy,
            neck_law: s.neck_law,
            sintering_radius: s.sintering_radius,
            time_scale: s.time_scale,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Process {
    pub temperature: ScheduleSpec,
    pub external_force: ScheduleSpec,
    pub end_time: f64,
    pub sintering_start: f64,
    pub transition_time: f64,
}

impl Default for Process {
    /// Hot pressing of the MODEL.md §7 pair: 2 mN on the contact (about 20 MPa over R^2), one
    /// second of compaction, a ten-second blend, four hours in all.
    fn default() -> Self {
        Self {
            temperature: ScheduleSpec::Constant(1673.0),
            external_force: ScheduleSpec::Constant(2.0e-3),
            end_time: 4.0 * 3600.0,
            sintering_start: 1.0,
            transition_time: 10.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Numerics {
    pub model: Model,
    pub maxwell_scheme: MaxwellScheme,
    pub integrator: sinterdem::integrate::Integrator,
    pub time_step: f64,
    pub safety_factor: f64,
    pub mass_scaling: f64,
    pub tolerance: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Self {
            model: Model::QuasiStatic,
            maxwell_scheme: MaxwellScheme::Exponential,
            integrator: sinterdem::integrate::Integrator::default(),
            time_step: 0.0,
            safety_factor: 0.5,
            mass_scaling: 1.0,
            tolerance: 1.0e-7,
        }
    }
}

/// The whole configuration.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub particles: Particles,
    pub contact: Contact,
    pub process: Process,
    pub numerics: Numerics,
    #[serde(skip)]
    source: String,
    #[serde(skip)]
    temperature: Option<Schedule>,
    #[serde(skip)]
    external_force: Option<Schedule>,
}

impl Config {
    /// Reads `path`, or the built-in default without one, and validates every value.
    pub fn load(path: Option<&Path>) -> Result<Self, ConfigError> {
        let mut cfg = match path {
            None => Self {
                source: "built-in default".into(),
                ..Self::default()
            },
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| ConfigError(format!("{}: cannot read the config: {e}", p.display())))?;
                let mut c: Self =
                    toml::from_str(&text).map_err(|e| ConfigError(format!("{}: {e}", p.display())))?;
                c.source = p.display().to_string();
                c
            }
        };
        cfg.validate()?;
        Ok(cfg)
    }

    fn err(&self, section: &str, e: ParameterError) -> ConfigError {
        ConfigError(format!("{}: [{section}] {e}", self.source))
    }

    fn validate(&mut self) -> Result<(), ConfigError> {
        let p = &self.process;
        let temperature = Schedule::temperature(p.temperature.clone()).map_err(|e| self.err("process", e))?;
        let load = Schedule::non_negative("external_force", p.external_force.clone())
            .map_err(|e| self.err("process", e))?;
        check(
            &self.source,
            "process",
            "end_time",
            p.end_time,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        check(
            &self.source,
            "process",
            "sintering_start",
            p.sintering_start,
            |v| v >= 0.0 && v < p.end_time,
            "a value in [0, end_time) s",
        )?;
        check(
            &self.source,
            "process",
            "transition_time",
            p.transition_time,
            |v| v >= 0.0,
            "a finite value >= 0 s",
        )?;
        let n = &self.numerics;
        check(
            &self.source,
            "numerics",
            "time_step",
            n.time_step,
            |v| v >= 0.0,
            "a finite value >= 0 s (0 = automatic)",
        )?;
        check(
            &self.source,
            "numerics",
            "safety_factor",
            n.safety_factor,
            |v| v > 0.0 && v <= 1.0,
            "a value in (0, 1]",
        )?;
        check(
            &self.source,
            "numerics",
            "mass_scaling",
            n.mass_scaling,
            |v| v > 0.0,
            "a finite value > 0",
        )?;
        check(
            &self.source,
            "numerics",
            "tolerance",
            n.tolerance,
            |v| v > 0.0 && v <= 0.1,
            "a value in (0, 0.1]",
        )?;
        self.temperature = Some(temperature);
        self.external_force = Some(load);
        self.setup().validate().map_err(|e| self.err("particles", e))?;
        self.laws()?;
        Ok(())
    }

    /// The compaction law, the sintering law and the ramp between them (`None`: sintering
    /// from the start).
    pub fn laws(&self) -> Result<(KelvinVoigt, Sintering, Option<Ramp>), ConfigError> {
        let c = &self.contact;
        let stiffness = Stiffness::Constant(c.stiffness);
        let damping = Damping::Ratio(c.damping_ratio);
        let kv = KelvinVoigt::new(KelvinVoigtParams {
            stiffness,
            damping,
            no_tension: true,
        })
        .map_err(|e| self.err("contact", e))?;
        let sintering = Sintering::new(SinteringParams {
            stiffness,
            scheme: self.numerics.maxwell_scheme,
            elastic_damping: damping,
            surface_energy: c.surface_energy,
            dihedral_angle: c.dihedral_angle,
            sintering_radius: c.sintering_radius,
            neck_law: c.neck_law,
            atomic_volume: c.atomic_volume,
            boundary_diffusion: c.boundary_diffusion,
            activation_energy: c.activation_energy,
            time_scale: c.time_scale,
        })
        .map_err(|e| self.err("contact", e))?;
        let p = &self.process;
        let ramp = (p.sintering_start > 0.0 || p.transition_time > 0.0).then_some(Ramp::Time {
            start: p.sintering_start,
            duration: p.transition_time,
        });
        Ok((kv, sintering, ramp))
    }

    pub fn setup(&self) -> PairSetup {
        PairSetup {
            radii: self.particles.radii,
            density: self.particles.density,
            initial_overlap: self.particles.initial_overlap,
            temperature: self.temperature(),
            external_force: self.external_force.clone().expect("validated"),
        }
    }

    pub fn temperature(&self) -> Schedule {
        self.temperature.clone().expect("validated")
    }

    pub fn model(&self) -> Model {
        self.numerics.model
    }

    pub fn end_time(&self) -> f64 {
        self.process.end_time
    }

    pub fn sintering_start(&self) -> f64 {
        self.process.sintering_start
    }

    pub fn transition_time(&self) -> f64 {
        self.process.transition_time
    }

    /// The load, where it is constant (the exact reference needs that).
    pub fn constant_load(&self) -> Option<f64> {
        constant_value(&self.process.external_force)
    }

    /// The radius `a/R` is measured with: `R_s`, which is `R` for equal spheres.
    pub fn radius_for_ratio(&self) -> f64 {
        let [r1, r2] = self.particles.radii;
        match self.contact.sintering_radius {
            SinteringRadius::TwiceEffective => 2.0 * r1 * r2 / (r1 + r2),
            SinteringRadius::Smaller => r1.min(r2),
        }
    }

    pub fn contact_distance(&self) -> f64 {
        self.particles.radii[0] + self.particles.radii[1]
    }

    /// Earliest time worth a row of its own in a log-spaced output.
    pub fn first_output_time(&self) -> f64 {
        1e-9 * self.process.end_time
    }

    pub fn quasi_static_options(&self) -> QuasiStaticOptions {
        let dt = self.numerics.time_step;
        QuasiStaticOptions {
            tolerance: self.numerics.tolerance,
            initial_step: (dt > 0.0).then_some(dt),
        }
    }

    pub fn dynamic_options(&self) -> DynamicOptions {
        let n = &self.numerics;
        DynamicOptions {
            integrator: n.integrator,
            time_step: (n.time_step > 0.0).then_some(n.time_step),
            safety_factor: n.safety_factor,
            mass_scaling: n.mass_scaling,
        }
    }
}

fn check(
    source: &str,
    section: &str,
    key: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), ConfigError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(ConfigError(format!(
            "{source}: [{section}] {}",
            ParameterError::new(key, value, expected)
        )))
    }
}
