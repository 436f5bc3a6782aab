//! `[box]` and `[walls.<face>]`: the scene's boundaries.

use super::error::{SpecError, check};
use super::law::{KelvinVoigtTable, LawSpec};
use crate::KelvinVoigt;
use crate::schedule::{Schedule, ScheduleSpec, Sign};
use crate::solver::packing::Face;
use crate::solver::{BoxServo, WallMotion};
use serde::{Deserialize, Serialize};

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

/// `[walls] law`: the law of the particle-wall contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallLawKind {
    /// `"kelvin-voigt"` (the default): a non-cohesive Kelvin-Voigt contact, parameters from
    /// `[walls.kelvin_voigt]`, so that a die does not sinter to the powder.
    #[default]
    KelvinVoigt,
    /// `"scene"`: the walls touch the spheres through the scene's `[law]`, as a sphere of
    /// infinite radius and mass (under sintering they adhere).
    Scene,
}

impl WallLawKind {
    /// The kind as the file spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::KelvinVoigt => "kelvin-voigt",
            Self::Scene => "scene",
        }
    }
}

/// `[walls.kelvin_voigt]`: the Kelvin-Voigt wall contact. A key not given takes the value
/// of the scene's law: for `kind = "kelvin-voigt"` and `"blend"` every key of
/// `[law.kelvin_voigt]` (so a compaction scene's walls are its own law), else the stiffness
/// of `[law.sintering]` or `[law.maxwell]` and the default damping ratio.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WallKelvinVoigtTable {
    /// `stiffness`: `k_n`, N/m.
    pub stiffness: Option<f64>,
    /// `damping_ratio`: `xi`, `c_n = 2 xi sqrt(m k_n)` (`m` the sphere's mass).
    pub damping_ratio: Option<f64>,
    /// `damping_rate`: the dashpot per unit mass, 1/s, `c_n = m gamma_n`.
    pub damping_rate: Option<f64>,
}

impl WallKelvinVoigtTable {
    /// The key path of the table.
    pub const PATH: &'static str = "walls.kelvin_voigt";
}

/// The validated law of the particle-wall contacts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum WallLaw {
    /// The scene's law.
    Scene,
    /// A non-cohesive Kelvin-Voigt contact.
    KelvinVoigt(KelvinVoigt),
}

/// `[walls]`: the wall law and a table per face.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsTable {
    /// `law` of the particle-wall contacts; `"kelvin-voigt"` when absent.
    pub law: Option<WallLawKind>,
    /// `[walls.kelvin_voigt]`, with `law = "kelvin-voigt"`.
    pub kelvin_voigt: Option<WallKelvinVoigtTable>,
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

impl BoxTable {
    /// The target mean stress, when `stress` is given, checked as for the box servo.
    pub(super) fn stress_schedule(&self) -> Result<Option<Schedule>, SpecError> {
        let Some(stress) = self.stress.clone() else {
            return Ok(None);
        };
        if self.periodic != [true; 3] {
            return Err(SpecError::inconsistent(
                "box",
                format!(
                    "stress needs periodic = [true, true, true] (a stress-controlled box rescales a \
                     fully periodic box), got periodic = {:?}",
                    self.periodic
                ),
            ));
        }
        Schedule::new("stress", stress, Sign::Any)
            .map(Some)
            .map_err(|e| SpecError::parameter("box", e))
    }

    /// The box servo of the dynamic solver, when `stress` is given; `dynamic` false for a
    /// scene the quasi-static solver runs from the start, where the box holds its stress
    /// exactly and `gain` and `max_strain_per_step` are errors.
    pub(super) fn box_servo(&self, dynamic: bool) -> Result<Option<BoxServo>, SpecError> {
        let t = "box";
        if !dynamic {
            let why = "with [numerics] model = \"quasi-static\" from the start (the box is in \
                       balance with its stress at every step: no servo)";
            if self.gain.is_some() {
                return Err(SpecError::unused(t, Some("gain"), why));
            }
            if self.max_strain_per_step.is_some() {
                return Err(SpecError::unused(t, Some("max_strain_per_step"), why));
            }
            self.stress_schedule()?;
            return Ok(None);
        }
        let Some(stress) = self.stress_schedule()? else {
            let why = "without stress (no box servo)";
            if self.gain.is_some() {
                return Err(SpecError::unused(t, Some("gain"), why));
            }
            if self.max_strain_per_step.is_some() {
                return Err(SpecError::unused(t, Some("max_strain_per_step"), why));
            }
            return Ok(None);
        };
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
    /// The law of the wall contacts, `scene_law` the scene's `[law]` (which the Kelvin-Voigt
    /// keys not given default to); `has_walls` whether the scene has any wall at all.
    pub(super) fn wall_law(&self, scene_law: &LawSpec, has_walls: bool) -> Result<WallLaw, SpecError> {
        let kind = self.law.unwrap_or_default();
        if !has_walls {
            if self.law.is_some() {
                return Err(SpecError::unused("walls", Some("law"), "without walls"));
            }
            if self.kelvin_voigt.is_some() {
                return Err(SpecError::unused(
                    WallKelvinVoigtTable::PATH,
                    None,
                    "without walls",
                ));
            }
            return Ok(WallLaw::Scene);
        }
        if kind == WallLawKind::Scene {
            if self.kelvin_voigt.is_some() {
                return Err(SpecError::unused(
                    WallKelvinVoigtTable::PATH,
                    None,
                    "with law = \"scene\"",
                ));
            }
            return Ok(WallLaw::Scene);
        }
        let base = scene_law.contact_spring();
        let w = self.kelvin_voigt.clone().unwrap_or_default();
        let (damping_ratio, damping_rate) = if w.damping_ratio.is_some() || w.damping_rate.is_some() {
            (w.damping_ratio, w.damping_rate)
        } else {
            (base.damping_ratio, base.damping_rate)
        };
        let table = KelvinVoigtTable {
            stiffness: w.stiffness.unwrap_or(base.stiffness),
            damping_ratio,
            damping_rate,
        };
        Ok(WallLaw::KelvinVoigt(table.build_in(WallKelvinVoigtTable::PATH)?))
    }

    /// The walls of the non-periodic axes, in face order; `dynamic` false for a scene the
    /// quasi-static solver runs from the start (a servo needs only its `pressure` there).
    pub(super) fn build(
        &self,
        periodic: [bool; 3],
        dynamic: bool,
    ) -> Result<Vec<(Face, WallMotion)>, SpecError> {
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
                Some(spec) => spec.motion(&table, dynamic)?,
            };
            out.extend(motion.map(|m| (face, m)));
        }
        Ok(out)
    }
}

impl WallTable {
    /// The wall's motion, `None` for `motion = "none"` (no wall).
    fn motion(&self, table: &str, dynamic: bool) -> Result<Option<WallMotion>, SpecError> {
        let why = format!("with motion = {:?}", self.motion.name());
        let why_static = "with motion = \"servo\" under [numerics] model = \"quasi-static\" from the \
                          start (the wall is in balance with its pressure at every step)";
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
                let pressure =
                    Schedule::new("pressure", p, Sign::Any).map_err(|e| SpecError::parameter(table, e))?;
                if !dynamic {
                    if let Some((key, _)) = [gain, max_speed].iter().find(|(_, given)| *given) {
                        return Err(SpecError::unused(table, Some(key), why_static));
                    }
                    return Ok(Some(WallMotion::Servo {
                        pressure,
                        gain: 1.0,
                        max_speed: f64::MAX,
                    }));
                }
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
