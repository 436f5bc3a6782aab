//! The two-particle study ([`PairSpec`]) and the validated study it builds ([`PairStudy`]).

use super::ILLUSTRATIVE_DENSITY;
use super::error::{SpecError, check, check_numerics};
use super::law::with_material;
use crate::integrate::Integrator;
use crate::law::{Blend, KelvinVoigt, Law, MaxwellScheme, Ramp, Sintering};
use crate::material::{
    DEFAULT_DAMPING_RATIO, Damping, KelvinVoigtParams, NeckLaw, SinteringParams, SinteringRadius, Stiffness,
};
use crate::pair::{DynamicOptions, Model, PairSetup, QuasiStaticOptions};
use crate::schedule::{Schedule, ScheduleSpec, Sign};
use serde::{Deserialize, Serialize};

/// The study's spring, N/m: stiff enough that the elastic overlap `F/k_n` stays far below the
/// viscous displacement of the sintering stage.
pub const PAIR_STIFFNESS: f64 = 1.0e6;

/// A two-particle study as written: `[particles]`, `[contact]`, `[process]`, `[numerics]`
/// (`docs/pair.md`). Every key is optional; the default of every key together is the built-in
/// study, hot pressing of the illustrative pair of `docs/model.md`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairSpec {
    /// `[particles]`.
    pub particles: PairParticles,
    /// `[contact]`.
    pub contact: PairContact,
    /// `[process]`.
    pub process: PairProcess,
    /// `[numerics]`.
    pub numerics: PairNumerics,
}

/// `[particles]` of a pair study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairParticles {
    /// `radii`, m.
    pub radii: [f64; 2],
    /// `density`, kg/m^3.
    pub density: f64,
    /// `initial_overlap`, m.
    pub initial_overlap: f64,
}

impl Default for PairParticles {
    /// Two spheres of 10 um, the illustrative density, 1 nm of overlap.
    fn default() -> Self {
        Self {
            radii: [10e-6, 10e-6],
            density: ILLUSTRATIVE_DENSITY,
            initial_overlap: 1e-9,
        }
    }
}

/// `[contact]` of a pair study: one spring and one damping ratio for both laws (the
/// Kelvin-Voigt dashpot and the sintering law's elastic dashpot), and the sintering material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairContact {
    /// `stiffness`: `k_n` of both springs, N/m.
    pub stiffness: f64,
    /// `damping_ratio` of both dashpots.
    pub damping_ratio: f64,
    /// `surface_energy`: `gamma_s`, J/m^2.
    pub surface_energy: f64,
    /// `dihedral_angle`: `psi`, degrees.
    pub dihedral_angle: f64,
    /// `atomic_volume`: `Omega`, m^3.
    pub atomic_volume: f64,
    /// `boundary_diffusion`: `delta_b D_0b`, m^3/s.
    pub boundary_diffusion: f64,
    /// `activation_energy`: `Q`, J/mol.
    pub activation_energy: f64,
    /// `neck_law`: the neck radius from the overlap.
    pub neck_law: NeckLaw,
    /// `sintering_radius`: `R_s` of the driving force.
    pub sintering_radius: SinteringRadius,
    /// `time_scale`: factor on `D_eff`.
    pub time_scale: f64,
}

impl Default for PairContact {
    /// [`SinteringParams::default`]'s material, the spring [`PAIR_STIFFNESS`] and the
    /// Kelvin-Voigt default damping ratio.
    fn default() -> Self {
        with_material!(SinteringParams::default() => Self {
            stiffness: PAIR_STIFFNESS,
            damping_ratio: DEFAULT_DAMPING_RATIO,
        })
    }
}

/// `[process]` of a pair study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairProcess {
    /// `temperature`, K.
    pub temperature: ScheduleSpec,
    /// `external_force`: compressive load, N.
    pub external_force: ScheduleSpec,
    /// `end_time`, s.
    pub end_time: f64,
    /// `sintering_start`: when the blend into sintering begins, s.
    pub sintering_start: f64,
    /// `transition_time`: the blend's length, s.
    pub transition_time: f64,
}

impl Default for PairProcess {
    /// Hot pressing: 2 mN on the contact (about 20 MPa over R^2) at 1673 K, one second of
    /// compaction, a ten-second blend, four hours in all.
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

/// `[numerics]` of a pair study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairNumerics {
    /// `model`: which pair model.
    pub model: Model,
    /// `maxwell_scheme` of the sintering law.
    pub maxwell_scheme: MaxwellScheme,
    /// `integrator` of the dynamic model.
    pub integrator: Integrator,
    /// `time_step`, s: the fixed step (dynamic) or the first step (quasi-static); 0 for the
    /// automatic one.
    pub time_step: f64,
    /// `safety_factor` of the dynamic automatic step.
    pub safety_factor: f64,
    /// `mass_scaling` of the dynamic model.
    pub mass_scaling: f64,
    /// `tolerance` of the quasi-static step control.
    pub tolerance: f64,
}

impl Default for PairNumerics {
    /// The defaults of [`QuasiStaticOptions`], [`DynamicOptions`] and [`SinteringParams`].
    fn default() -> Self {
        let d = DynamicOptions::default();
        Self {
            model: Model::default(),
            maxwell_scheme: SinteringParams::default().scheme,
            integrator: d.integrator,
            time_step: 0.0,
            safety_factor: d.safety_factor,
            mass_scaling: d.mass_scaling,
            tolerance: QuasiStaticOptions::default().tolerance,
        }
    }
}

/// A validated two-particle study.
#[derive(Debug, Clone, PartialEq)]
pub struct PairStudy {
    spec: PairSpec,
    setup: PairSetup,
    kelvin_voigt: KelvinVoigt,
    sintering: Sintering,
    ramp: Option<Ramp>,
    law: Law,
}

impl PairSpec {
    /// Checks every key and builds the study.
    ///
    /// # Errors
    /// A [`SpecError`] naming the table, the key, the value and the valid range.
    pub fn build(self) -> Result<PairStudy, SpecError> {
        let p = &self.process;
        let temperature =
            Schedule::temperature(p.temperature.clone()).map_err(|e| SpecError::parameter("process", e))?;
        let external_force = Schedule::new("external_force", p.external_force.clone(), Sign::NonNegative)
            .map_err(|e| SpecError::parameter("process", e))?;
        check(
            "process",
            "end_time",
            p.end_time,
            |v| v > 0.0,
            "a finite value > 0 s",
        )?;
        check(
            "process",
            "sintering_start",
            p.sintering_start,
            |v| v >= 0.0 && v < p.end_time,
            "a value in [0, end_time) s",
        )?;
        check(
            "process",
            "transition_time",
            p.transition_time,
            |v| v >= 0.0,
            "a finite value >= 0 s",
        )?;
        let n = &self.numerics;
        check_numerics(n.time_step, n.safety_factor, n.mass_scaling)?;
        check(
            "numerics",
            "tolerance",
            n.tolerance,
            |v| v > 0.0 && v <= 0.1,
            "a value in (0, 0.1]",
        )?;
        let setup = PairSetup {
            radii: self.particles.radii,
            density: self.particles.density,
            initial_overlap: self.particles.initial_overlap,
            temperature,
            external_force,
        };
        setup
            .validate()
            .map_err(|e| SpecError::parameter("particles", e))?;
        let (kelvin_voigt, sintering) = self.contact.laws(n.maxwell_scheme)?;
        let ramp = (p.sintering_start > 0.0 || p.transition_time > 0.0).then_some(Ramp::Time {
            start: p.sintering_start,
            duration: p.transition_time,
        });
        let law = match ramp {
            Some(ramp) => Law::Blend(
                Blend::new(kelvin_voigt, sintering, ramp).map_err(|e| SpecError::parameter("process", e))?,
            ),
            None => Law::Sintering(sintering),
        };
        Ok(PairStudy {
            spec: self,
            setup,
            kelvin_voigt,
            sintering,
            ramp,
            law,
        })
    }
}

impl PairContact {
    /// The compaction and the sintering law of these keys, the latter with `scheme`.
    fn laws(&self, scheme: MaxwellScheme) -> Result<(KelvinVoigt, Sintering), SpecError> {
        let stiffness = Stiffness::Constant(self.stiffness);
        // The library's names of the shared spring and dashpot are this table's keys.
        let damping = Damping::Ratio(self.damping_ratio);
        let err = |e| SpecError::parameter("contact", e);
        let kv = KelvinVoigt::new(KelvinVoigtParams {
            stiffness,
            damping,
            no_tension: true,
        })
        .map_err(err)?;
        let sintering = Sintering::new(with_material!(self => SinteringParams {
            stiffness,
            scheme,
            elastic_damping: damping,
        }))
        .map_err(err)?;
        Ok((kv, sintering))
    }
}

impl PairStudy {
    /// The spec the study was built from.
    #[must_use]
    pub fn spec(&self) -> &PairSpec {
        &self.spec
    }

    /// The compaction law, the sintering law and the ramp between them (`None`: sintering
    /// from the start).
    #[must_use]
    pub fn laws(&self) -> (KelvinVoigt, Sintering, Option<Ramp>) {
        (self.kelvin_voigt, self.sintering, self.ramp)
    }

    /// The law of the run: the blend along the ramp, or the sintering law alone without one.
    #[must_use]
    pub fn law(&self) -> Law {
        self.law
    }

    /// The two particles and what is done to them.
    #[must_use]
    pub fn setup(&self) -> PairSetup {
        self.setup.clone()
    }

    /// The temperature history, K.
    #[must_use]
    pub fn temperature(&self) -> Schedule {
        self.setup.temperature.clone()
    }

    /// Which pair model solves the run.
    #[must_use]
    pub fn model(&self) -> Model {
        self.spec.numerics.model
    }

    /// Simulated time to run, s.
    #[must_use]
    pub fn end_time(&self) -> f64 {
        self.spec.process.end_time
    }

    /// When the blend into sintering begins, s.
    #[must_use]
    pub fn sintering_start(&self) -> f64 {
        self.spec.process.sintering_start
    }

    /// The blend's length, s.
    #[must_use]
    pub fn transition_time(&self) -> f64 {
        self.spec.process.transition_time
    }

    /// The load in N, where it is constant (the exact reference needs that).
    #[must_use]
    pub fn constant_load(&self) -> Option<f64> {
        match &self.spec.process.external_force {
            ScheduleSpec::Constant(v) => Some(*v),
            ScheduleSpec::Table(points) => points.windows(2).all(|w| w[0].1 == w[1].1).then(|| points[0].1),
        }
    }

    /// The radius `a/R` is measured with: `R_s`, which is `R` for equal spheres, m.
    #[must_use]
    pub fn radius_for_ratio(&self) -> f64 {
        let [r1, r2] = self.spec.particles.radii;
        match self.spec.contact.sintering_radius {
            SinteringRadius::TwiceEffective => 2.0 * r1 * r2 / (r1 + r2),
            SinteringRadius::Smaller => r1.min(r2),
        }
    }

    /// The distance of the centres at first touch, `r_1 + r_2`, m.
    #[must_use]
    pub fn contact_distance(&self) -> f64 {
        self.spec.particles.radii[0] + self.spec.particles.radii[1]
    }

    /// Earliest time worth a row of its own in a log-spaced output, s.
    #[must_use]
    pub fn first_output_time(&self) -> f64 {
        1e-9 * self.spec.process.end_time
    }

    /// The step control of the quasi-static model.
    #[must_use]
    #[allow(
        clippy::field_reassign_with_default,
        reason = "an option added later keeps its default here"
    )]
    pub fn quasi_static_options(&self) -> QuasiStaticOptions {
        let n = &self.spec.numerics;
        let mut options = QuasiStaticOptions::default();
        options.tolerance = n.tolerance;
        options.initial_step = (n.time_step > 0.0).then_some(n.time_step);
        options
    }

    /// The integration of the dynamic model.
    #[must_use]
    #[allow(
        clippy::field_reassign_with_default,
        reason = "an option added later keeps its default here"
    )]
    pub fn dynamic_options(&self) -> DynamicOptions {
        let n = &self.spec.numerics;
        let mut options = DynamicOptions::default();
        options.integrator = n.integrator;
        options.time_step = (n.time_step > 0.0).then_some(n.time_step);
        options.safety_factor = n.safety_factor;
        options.mass_scaling = n.mass_scaling;
        options
    }
}
