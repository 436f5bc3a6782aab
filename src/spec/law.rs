//! The `[law]` table: which law, and its parameters as TOML keys.

use super::error::{SpecError, check};
use crate::law::{Blend, KelvinVoigt, Law, Maxwell, MaxwellScheme, Ramp, Sintering};
use crate::material::{
    DEFAULT_DAMPING_RATIO, DEFAULT_STIFFNESS, Damping, KelvinVoigtParams, MaxwellParams, NeckLaw,
    SinteringParams, SinteringRadius, Stiffness,
};
use serde::{Deserialize, Serialize};

/// Which law a `[law]` table builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// `"kelvin-voigt"`: [`KelvinVoigt`] from `[law.kelvin_voigt]`.
    KelvinVoigt,
    /// `"maxwell"`: [`Maxwell`] from `[law.maxwell]`.
    Maxwell,
    /// `"sintering"`: [`Sintering`] from `[law.sintering]`.
    Sintering,
    /// `"blend"`: `Blend<KelvinVoigt, Sintering>` from `[law.kelvin_voigt]`,
    /// `[law.sintering]` and `[law.blend]`.
    Blend,
}

impl LawKind {
    /// The kind as the file spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::KelvinVoigt => "kelvin-voigt",
            Self::Maxwell => "maxwell",
            Self::Sintering => "sintering",
            Self::Blend => "blend",
        }
    }
}

/// The `[law]` table: a `kind` and the sub-tables that kind reads; a sub-table the kind does
/// not read is an error, a missing one takes its defaults (`[law.blend]` and the Maxwell
/// viscosity have none).
///
/// ```
/// use sinterdem::spec::{LawKind, LawSpec, MaxwellTable};
/// assert_eq!(LawSpec::new(LawKind::Sintering).build()?.name(), "sintering");
/// let mut maxwell = LawSpec::new(LawKind::Maxwell);
/// let err = maxwell.build().unwrap_err();
/// assert_eq!(err.to_string(), "[law.maxwell] viscosity is missing: it is required with kind = \"maxwell\"");
/// maxwell.maxwell = Some(MaxwellTable { viscosity: Some(1e3), ..MaxwellTable::default() });
/// assert_eq!(maxwell.build()?.name(), "maxwell");
/// # Ok::<(), sinterdem::spec::SpecError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSpec {
    /// Which law.
    pub kind: LawKind,
    /// `[law.kelvin_voigt]`, kinds `kelvin-voigt` and `blend`.
    pub kelvin_voigt: Option<KelvinVoigtTable>,
    /// `[law.maxwell]`, kind `maxwell`.
    pub maxwell: Option<MaxwellTable>,
    /// `[law.sintering]`, kinds `sintering` and `blend`.
    pub sintering: Option<SinteringTable>,
    /// `[law.blend]`, kind `blend` (required there).
    pub blend: Option<BlendTable>,
}

impl LawSpec {
    /// A spec of `kind` with every sub-table at its defaults.
    #[must_use]
    pub fn new(kind: LawKind) -> Self {
        Self {
            kind,
            kelvin_voigt: None,
            maxwell: None,
            sintering: None,
            blend: None,
        }
    }

    /// Checks every key the kind reads and builds the law.
    ///
    /// # Errors
    /// A [`SpecError`] naming `[law.<table>]`, the key, the value and the valid range; or a
    /// sub-table the kind does not use; or a missing `[law.blend]` or Maxwell viscosity.
    pub fn build(&self) -> Result<Law, SpecError> {
        let why = format!("with kind = {:?}", self.kind.name());
        let uses = |kinds: &[LawKind]| kinds.contains(&self.kind);
        let tables = [
            (
                KelvinVoigtTable::PATH,
                self.kelvin_voigt.is_some(),
                uses(&[LawKind::KelvinVoigt, LawKind::Blend]),
            ),
            (
                MaxwellTable::PATH,
                self.maxwell.is_some(),
                uses(&[LawKind::Maxwell]),
            ),
            (
                SinteringTable::PATH,
                self.sintering.is_some(),
                uses(&[LawKind::Sintering, LawKind::Blend]),
            ),
            (BlendTable::PATH, self.blend.is_some(), uses(&[LawKind::Blend])),
        ];
        if let Some((table, ..)) = tables.iter().find(|(_, given, used)| *given && !used) {
            return Err(SpecError::unused(table, None, why));
        }
        let kelvin_voigt = || self.kelvin_voigt.clone().unwrap_or_default().build();
        let sintering = || self.sintering.clone().unwrap_or_default().build();
        Ok(match self.kind {
            LawKind::KelvinVoigt => Law::KelvinVoigt(kelvin_voigt()?),
            LawKind::Maxwell => Law::Maxwell(self.maxwell.clone().unwrap_or_default().build()?),
            LawKind::Sintering => Law::Sintering(sintering()?),
            LawKind::Blend => {
                let (first, second) = (kelvin_voigt()?, sintering()?);
                let blend = self
                    .blend
                    .as_ref()
                    .ok_or_else(|| SpecError::missing(BlendTable::PATH, None, why))?;
                Law::Blend(blend.build(first, second)?)
            }
        })
    }
}

impl LawSpec {
    /// The Kelvin-Voigt keys this law's contacts stand for, the defaults of a Kelvin-Voigt
    /// wall (`[walls.kelvin_voigt]`): the `[law.kelvin_voigt]` table of kinds `kelvin-voigt`
    /// and `blend`, else the law's spring stiffness with the default damping.
    pub(super) fn contact_spring(&self) -> KelvinVoigtTable {
        let stiffness = match self.kind {
            LawKind::KelvinVoigt | LawKind::Blend => return self.kelvin_voigt.clone().unwrap_or_default(),
            LawKind::Sintering => self.sintering.clone().unwrap_or_default().stiffness,
            LawKind::Maxwell => self.maxwell.clone().unwrap_or_default().stiffness,
        };
        KelvinVoigtTable {
            stiffness,
            ..KelvinVoigtTable::default()
        }
    }
}

/// `[law.kelvin_voigt]`: the compaction law, without tension.
///
/// The dashpot is given by `damping_ratio` or by `damping_rate`, not both; neither is the
/// default ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KelvinVoigtTable {
    /// `stiffness`: `k_n`, N/m.
    pub stiffness: f64,
    /// `damping_ratio`: `xi`, so that `c_n = 2 xi sqrt(m* k_n)`; [`DEFAULT_DAMPING_RATIO`]
    /// when neither it nor `damping_rate` is given.
    pub damping_ratio: Option<f64>,
    /// `damping_rate`: the dashpot per unit effective mass `gamma_n`, 1/s, so that
    /// `c_n = m* gamma_n` (LAMMPS `gran/hooke`'s `gamma_n`).
    pub damping_rate: Option<f64>,
}

impl Default for KelvinVoigtTable {
    /// [`KelvinVoigtParams::default`]'s values.
    fn default() -> Self {
        Self {
            stiffness: DEFAULT_STIFFNESS,
            damping_ratio: None,
            damping_rate: None,
        }
    }
}

impl KelvinVoigtTable {
    /// The key path of the table.
    pub const PATH: &'static str = "law.kelvin_voigt";

    /// The library parameters these keys set.
    ///
    /// # Errors
    /// A [`SpecError`] when both `damping_ratio` and `damping_rate` are given.
    pub fn params(&self) -> Result<KelvinVoigtParams, SpecError> {
        self.params_in(Self::PATH)
    }

    /// [`params`](Self::params), its errors naming the table at `path`.
    fn params_in(&self, path: &str) -> Result<KelvinVoigtParams, SpecError> {
        Ok(KelvinVoigtParams {
            stiffness: Stiffness::Constant(self.stiffness),
            damping: dashpot(
                path,
                "",
                (self.damping_ratio, self.damping_rate),
                DEFAULT_DAMPING_RATIO,
            )?,
            no_tension: true,
        })
    }

    /// Checks the keys and builds the law.
    ///
    /// # Errors
    /// A [`SpecError`] naming `[law.kelvin_voigt]` and the key.
    pub fn build(&self) -> Result<KelvinVoigt, SpecError> {
        self.build_in(Self::PATH)
    }

    /// [`build`](Self::build), its errors naming the table at `path` (the same keys serve
    /// `[walls.kelvin_voigt]`).
    pub(super) fn build_in(&self, path: &str) -> Result<KelvinVoigt, SpecError> {
        let params = self.params_in(path)?;
        params
            .stiffness
            .validate()
            .map_err(|e| SpecError::parameter(path, e))?;
        check_dashpot(path, "", params.damping)?;
        KelvinVoigt::new(params).map_err(|e| SpecError::parameter(path, e))
    }
}

/// `[law.maxwell]`: a spring in series with a dashpot of constant viscosity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaxwellTable {
    /// `stiffness`: `k_n` of the series spring, N/m.
    pub stiffness: f64,
    /// `viscosity`: `eta` of the dashpot, N s/m (`inf` for a spring); required.
    pub viscosity: Option<f64>,
    /// `scheme`: the update of the Maxwell state.
    pub scheme: MaxwellScheme,
    /// `elastic_damping_ratio`: damping ratio of the dashpot on the elastic rate; 0 (no
    /// dashpot) when neither it nor `elastic_damping_rate` is given.
    pub elastic_damping_ratio: Option<f64>,
    /// `elastic_damping_rate`: that dashpot per unit effective mass, 1/s (`c_e = m* rate`).
    pub elastic_damping_rate: Option<f64>,
}

impl Default for MaxwellTable {
    /// The defaults of [`SinteringTable`] for the keys the two share; no viscosity.
    fn default() -> Self {
        let s = SinteringTable::default();
        Self {
            stiffness: s.stiffness,
            viscosity: None,
            scheme: s.scheme,
            elastic_damping_ratio: s.elastic_damping_ratio,
            elastic_damping_rate: s.elastic_damping_rate,
        }
    }
}

impl MaxwellTable {
    /// The key path of the table.
    pub const PATH: &'static str = "law.maxwell";

    /// Checks the keys and builds the law.
    ///
    /// # Errors
    /// A [`SpecError`] naming `[law.maxwell]` and the key; the viscosity is required.
    pub fn build(&self) -> Result<Maxwell, SpecError> {
        let why = format!("with kind = {:?}", LawKind::Maxwell.name());
        let viscosity = self
            .viscosity
            .ok_or_else(|| SpecError::missing(Self::PATH, Some("viscosity"), why))?;
        let elastic_damping =
            elastic_damping(Self::PATH, self.elastic_damping_ratio, self.elastic_damping_rate)?;
        Maxwell::new(MaxwellParams {
            stiffness: Stiffness::Constant(self.stiffness),
            viscosity,
            scheme: self.scheme,
            elastic_damping,
        })
        .map_err(|e| SpecError::parameter(Self::PATH, e))
    }
}

/// `$target { $field: $value, .. }` (or `$field` alone) with the material constants of a
/// sintering law, named as in [`SinteringParams`], copied from `$source`: the one list of them
/// for `[law.sintering]`, a pair study's `[contact]` and [`SinteringParams`], which cannot
/// share a flattened struct (serde's `flatten` does not work with `deny_unknown_fields`).
macro_rules! with_material {
    ($source:expr => $target:ident { $($field:ident $(: $value:expr)?),* $(,)? }) => {{
        let source = $source;
        $target {
            $($field $(: $value)?,)*
            surface_energy: source.surface_energy,
            dihedral_angle: source.dihedral_angle,
            atomic_volume: source.atomic_volume,
            boundary_diffusion: source.boundary_diffusion,
            activation_energy: source.activation_energy,
            time_scale: source.time_scale,
            neck_law: source.neck_law,
            sintering_radius: source.sintering_radius,
        }
    }};
}
pub(super) use with_material;

/// `[law.sintering]`: the sintering law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SinteringTable {
    /// `stiffness`: `k_n` of the Maxwell spring, N/m.
    pub stiffness: f64,
    /// `elastic_damping_ratio`: damping ratio of the dashpot on the elastic rate; 0 (no
    /// dashpot) when neither it nor `elastic_damping_rate` is given.
    pub elastic_damping_ratio: Option<f64>,
    /// `elastic_damping_rate`: that dashpot per unit effective mass, 1/s (`c_e = m* rate`).
    pub elastic_damping_rate: Option<f64>,
    /// `scheme`: the update of the Maxwell state.
    pub scheme: MaxwellScheme,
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
    /// `time_scale`: factor on `D_eff`.
    pub time_scale: f64,
    /// `neck_law`: the neck radius from the overlap.
    pub neck_law: NeckLaw,
    /// `sintering_radius`: `R_s` of the driving force.
    pub sintering_radius: SinteringRadius,
}

impl Default for SinteringTable {
    /// [`SinteringParams::default`]'s values, the elastic dashpot off.
    fn default() -> Self {
        let p = SinteringParams::default();
        with_material!(p => Self {
            stiffness: DEFAULT_STIFFNESS,
            elastic_damping_ratio: None,
            elastic_damping_rate: None,
            scheme: p.scheme,
        })
    }
}

impl SinteringTable {
    /// The key path of the table.
    pub const PATH: &'static str = "law.sintering";

    /// The library parameters these keys set.
    ///
    /// # Errors
    /// A [`SpecError`] when both `elastic_damping_ratio` and `elastic_damping_rate` are given.
    pub fn params(&self) -> Result<SinteringParams, SpecError> {
        Ok(with_material!(self => SinteringParams {
            stiffness: Stiffness::Constant(self.stiffness),
            scheme: self.scheme,
            elastic_damping: dashpot(
                Self::PATH,
                "elastic_",
                (self.elastic_damping_ratio, self.elastic_damping_rate),
                0.0,
            )?,
        }))
    }

    /// Checks the keys and builds the law.
    ///
    /// # Errors
    /// A [`SpecError`] naming `[law.sintering]` and the key.
    pub fn build(&self) -> Result<Sintering, SpecError> {
        let params = self.params()?;
        // The spring first, as the library checks it, then the dashpot under its own key.
        params
            .stiffness
            .validate()
            .map_err(|e| SpecError::parameter(Self::PATH, e))?;
        check_dashpot(Self::PATH, "elastic_", params.elastic_damping)?;
        Sintering::new(params).map_err(|e| SpecError::parameter(Self::PATH, e))
    }
}

/// The elastic-rate dashpot of a Maxwell branch from its keys `elastic_damping_ratio` and
/// `elastic_damping_rate`, checked under them.
fn elastic_damping(table: &str, ratio: Option<f64>, rate: Option<f64>) -> Result<Damping, SpecError> {
    let damping = dashpot(table, "elastic_", (ratio, rate), 0.0)?;
    check_dashpot(table, "elastic_", damping)?;
    Ok(damping)
}

/// The dashpot of the keys `{prefix}damping_ratio` and `{prefix}damping_rate` (`ratio`,
/// `rate`): at most one of them may be given; neither is the ratio `default_ratio`.
fn dashpot(
    table: &str,
    prefix: &str,
    (ratio, rate): (Option<f64>, Option<f64>),
    default_ratio: f64,
) -> Result<Damping, SpecError> {
    match (ratio, rate) {
        (Some(ratio), Some(rate)) => Err(SpecError::inconsistent(
            table,
            format!(
                "{prefix}damping_ratio = {ratio} and {prefix}damping_rate = {rate} are both \
                 given: give one of them"
            ),
        )),
        (_, Some(rate)) => Ok(Damping::PerUnitMass(rate)),
        (ratio, None) => Ok(Damping::Ratio(ratio.unwrap_or(default_ratio))),
    }
}

/// Checks `damping` under the key it came from, `{prefix}damping_ratio` or
/// `{prefix}damping_rate` (the library calls them `damping_ratio` and
/// `damping_per_unit_mass`).
fn check_dashpot(table: &str, prefix: &str, damping: Damping) -> Result<(), SpecError> {
    let key = match damping {
        Damping::PerUnitMass(_) => "damping_rate",
        _ => "damping_ratio",
    };
    damping
        .validate()
        .map_err(|e| SpecError::parameter_as(table, &format!("{prefix}{key}"), e))
}

/// What the blend's ramp runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RampKind {
    /// `"time"`: `start` and `width` in s.
    #[default]
    Time,
    /// `"temperature"`: `start` and `width` in K.
    Temperature,
}

/// `[law.blend]`: when the sintering law takes over from the compaction law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendTable {
    /// `ramp`: what the ramp runs in.
    #[serde(default)]
    pub ramp: RampKind,
    /// `start`: where the ramp starts, s or K; required.
    pub start: f64,
    /// `width`: the ramp's length, s or K; 0 is the sharp switch.
    #[serde(default)]
    pub width: f64,
}

impl BlendTable {
    /// The key path of the table.
    pub const PATH: &'static str = "law.blend";

    /// The library's ramp of these keys.
    ///
    /// # Errors
    /// A [`SpecError`] naming `[law.blend]` and `start` or `width`.
    pub fn ramp(&self) -> Result<Ramp, SpecError> {
        // One key, `width`, for the library's `duration` or `span`.
        let width = check(
            Self::PATH,
            "width",
            self.width,
            |v| v >= 0.0,
            "a finite value >= 0",
        )?;
        let ramp = match self.ramp {
            RampKind::Time => Ramp::Time {
                start: self.start,
                duration: width,
            },
            RampKind::Temperature => Ramp::Temperature {
                start: self.start,
                span: width,
            },
        };
        ramp.validate().map_err(|e| SpecError::parameter(Self::PATH, e))?;
        Ok(ramp)
    }

    /// The blend of `first` into `second` along [`ramp`](Self::ramp).
    ///
    /// # Errors
    /// As [`ramp`](Self::ramp).
    pub fn build(
        &self,
        first: KelvinVoigt,
        second: Sintering,
    ) -> Result<Blend<KelvinVoigt, Sintering>, SpecError> {
        Blend::new(first, second, self.ramp()?).map_err(|e| SpecError::parameter(Self::PATH, e))
    }
}
