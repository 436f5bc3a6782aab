//! Parameter sets, as a user writes them (serde, SI units), and the per-contact coefficients
//! derived from them.
//!
//! A parameter struct is plain data. It becomes a law through that law's `new`, which validates
//! every field and returns a [`ParameterError`] naming the first field out of range. The laws
//! then trust their parameters and never check them again on the hot path.

use crate::error::{ParameterError, non_negative, positive, within};
use crate::geometry::Kinematics;
use crate::law::maxwell::MaxwellScheme;

/// `k_n` in N/m of the default parameter sets ([`KelvinVoigtParams::default`],
/// [`SinteringParams::default`]) and of the scene keys that default to them.
pub const DEFAULT_STIFFNESS: f64 = 1.0e4;

/// Damping ratio `xi` of [`KelvinVoigtParams::default`]'s dashpot: 70 % of critical damping.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.7;

/// Normal spring stiffness `k_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case", deny_unknown_fields))]
pub enum Stiffness {
    /// A given `k_n` in N/m, the same for every contact.
    Constant(f64),
    /// Hertz linearised at a reference overlap: `k_n = 2 E* sqrt(R* u_ref)` with
    /// `1/E* = 2 (1 - nu^2)/E` for two particles of the same material (MODEL.md §2).
    Hertz {
        /// Young's modulus `E` in Pa.
        youngs_modulus: f64,
        /// Poisson ratio `nu`, dimensionless, in `[0, 0.5)`.
        poisson_ratio: f64,
        /// Overlap `u_ref` in m at which the Hertz law is linearised.
        reference_overlap: f64,
    },
}

impl Stiffness {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        match *self {
            Self::Constant(k) => positive("stiffness", k, "a finite value > 0 N/m").map(drop),
            Self::Hertz {
                youngs_modulus,
                poisson_ratio,
                reference_overlap,
            } => {
                positive("youngs_modulus", youngs_modulus, "a finite value > 0 Pa")?;
                within("poisson_ratio", poisson_ratio, 0.0, 0.4999, "a value in [0, 0.5)")?;
                positive("reference_overlap", reference_overlap, "a finite value > 0 m").map(drop)
            }
        }
    }

    /// `k_n` in N/m for the contact `kin`.
    #[must_use]
    #[inline]
    pub fn at(&self, kin: &Kinematics) -> f64 {
        match *self {
            Self::Constant(k) => k,
            Self::Hertz {
                youngs_modulus,
                poisson_ratio,
                reference_overlap,
            } => {
                let e_star = youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio));
                2.0 * e_star * (kin.effective_radius * reference_overlap).sqrt()
            }
        }
    }
}

/// Normal viscous damping `c_n` of a dashpot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case", deny_unknown_fields))]
pub enum Damping {
    /// No dashpot.
    #[default]
    None,
    /// Damping ratio `xi` (fraction of critical damping): `c_n = 2 xi sqrt(m* k_n)`.
    Ratio(f64),
    /// A given `c_n` in N s/m.
    Coefficient(f64),
    /// Damping per unit effective mass `gamma_n` in 1/s: `c_n = m* gamma_n` (LAMMPS
    /// `gran/hooke`'s `gamma_n`).
    PerUnitMass(f64),
}

impl Damping {
    /// Checks the value.
    ///
    /// # Errors
    /// A [`ParameterError`] when the value is negative or not finite.
    pub fn validate(&self) -> Result<(), ParameterError> {
        match *self {
            Self::None => Ok(()),
            Self::Ratio(x) => non_negative("damping_ratio", x, "a finite value >= 0").map(drop),
            Self::Coefficient(c) => {
                non_negative("damping_coefficient", c, "a finite value >= 0 N s/m").map(drop)
            }
            Self::PerUnitMass(g) => {
                non_negative("damping_per_unit_mass", g, "a finite value >= 0 1/s").map(drop)
            }
        }
    }

    /// `c_n` in N s/m for a contact of stiffness `k_n` (N/m) and effective mass `m_eff` (kg).
    #[must_use]
    #[inline]
    pub fn coefficient(&self, k_n: f64, m_eff: f64) -> f64 {
        match *self {
            Self::None => 0.0,
            Self::Ratio(xi) => 2.0 * xi * (m_eff * k_n).sqrt(),
            Self::Coefficient(c) => c,
            Self::PerUnitMass(g) => g * m_eff,
        }
    }
}

/// Parameters of the compaction law, [`KelvinVoigt`](crate::KelvinVoigt).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct KelvinVoigtParams {
    /// Spring stiffness `k_n`.
    pub stiffness: Stiffness,
    /// Dashpot `c_n`.
    pub damping: Damping,
    /// `true` (the default of the model, non-cohesive): the force never pulls, `F = max(0, k u + c v)`.
    /// `false`: the linear law `F = k u + c v` while `u > 0`, tension included.
    pub no_tension: bool,
}

impl Default for KelvinVoigtParams {
    fn default() -> Self {
        Self {
            stiffness: Stiffness::Constant(DEFAULT_STIFFNESS),
            damping: Damping::Ratio(DEFAULT_DAMPING_RATIO),
            no_tension: true,
        }
    }
}

/// Parameters of the constant-viscosity Maxwell element, [`Maxwell`](crate::Maxwell).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MaxwellParams {
    /// Spring stiffness `k_n` of the series spring.
    pub stiffness: Stiffness,
    /// Dashpot viscosity `eta` in N s/m; `f64::INFINITY` turns the element into a spring.
    pub viscosity: f64,
    /// Update scheme of the Maxwell state.
    pub scheme: MaxwellScheme,
    /// Optional dashpot on the elastic rate, `c_n (v - v_v)`.
    pub elastic_damping: Damping,
}

impl MaxwellParams {
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        self.stiffness.validate()?;
        if self.viscosity.is_nan() || self.viscosity <= 0.0 {
            return Err(ParameterError::new(
                "viscosity",
                self.viscosity,
                "a value > 0 N s/m (infinity allowed)",
            ));
        }
        self.elastic_damping.validate()
    }
}

/// Which radius enters the sintering driving force as `R_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum SinteringRadius {
    /// `R_s = 2 R*` (default; `R` for equal spheres).
    #[default]
    TwiceEffective,
    /// `R_s = min(r_i, r_j)`.
    Smaller,
}

impl SinteringRadius {
    /// `R_s` in m for the contact `kin`.
    #[must_use]
    #[inline]
    pub fn at(self, kin: &Kinematics) -> f64 {
        match self {
            Self::TwiceEffective => 2.0 * kin.effective_radius,
            Self::Smaller => kin.min_radius,
        }
    }
}

/// How the neck radius follows from the overlap, `a^2 = kappa u`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum NeckLaw {
    /// Coble, mass-conserving (default): `kappa = 4 R*` (`a^2 = 2 R u` for equal spheres).
    #[default]
    Coble,
    /// Geometric intersection of the undeformed spheres: `kappa = 2 R*`.
    Geometric,
}

impl NeckLaw {
    /// `kappa` in m, so that `a^2 = kappa u`, for a contact of effective radius `r_eff` (m).
    #[must_use]
    #[inline]
    pub fn kappa(self, r_eff: f64) -> f64 {
        match self {
            Self::Coble => 4.0 * r_eff,
            Self::Geometric => 2.0 * r_eff,
        }
    }
}

/// Parameters of the sintering law, [`Sintering`](crate::Sintering) (MODEL.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SinteringParams {
    /// Spring stiffness `k_n` of the Maxwell element.
    pub stiffness: Stiffness,
    /// Update scheme of the Maxwell state.
    pub scheme: MaxwellScheme,
    /// Optional dashpot on the elastic rate, `c_n (v - v_v)`.
    pub elastic_damping: Damping,
    /// Surface energy `gamma_s` in J/m^2.
    pub surface_energy: f64,
    /// Dihedral angle `psi` in degrees, in `(0, 180]`.
    pub dihedral_angle: f64,
    /// Which radius is `R_s` in the driving force.
    pub sintering_radius: SinteringRadius,
    /// Neck radius from the overlap.
    pub neck_law: NeckLaw,
    /// Atomic volume `Omega` in m^3.
    pub atomic_volume: f64,
    /// Grain-boundary diffusion `delta_b D_0b` in m^3/s.
    pub boundary_diffusion: f64,
    /// Activation energy `Q` in J/mol.
    pub activation_energy: f64,
    /// Dimensionless factor on `D_eff` (time scaling, MODEL.md §5); 1 for physical time.
    pub time_scale: f64,
}

impl Default for SinteringParams {
    /// The illustrative parameter set of MODEL.md §7 with `k_n = 1e4 N/m`, exponential scheme.
    fn default() -> Self {
        Self {
            stiffness: Stiffness::Constant(DEFAULT_STIFFNESS),
            scheme: MaxwellScheme::Exponential,
            elastic_damping: Damping::None,
            surface_energy: 2.0,
            dihedral_angle: 150.0,
            sintering_radius: SinteringRadius::TwiceEffective,
            neck_law: NeckLaw::Coble,
            atomic_volume: 1.2e-29,
            boundary_diffusion: 1.0e-14,
            activation_energy: 2.0e5,
            time_scale: 1.0,
        }
    }
}

impl SinteringParams {
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        self.stiffness.validate()?;
        self.elastic_damping.validate()?;
        positive("surface_energy", self.surface_energy, "a finite value > 0 J/m^2")?;
        if self.dihedral_angle.is_nan() || self.dihedral_angle <= 0.0 || self.dihedral_angle > 180.0 {
            return Err(ParameterError::new(
                "dihedral_angle",
                self.dihedral_angle,
                "a value in (0, 180] degrees",
            ));
        }
        positive("atomic_volume", self.atomic_volume, "a finite value > 0 m^3")?;
        positive(
            "boundary_diffusion",
            self.boundary_diffusion,
            "a finite value > 0 m^3/s",
        )?;
        non_negative(
            "activation_energy",
            self.activation_energy,
            "a finite value >= 0 J/mol",
        )?;
        positive("time_scale", self.time_scale, "a finite value > 0").map(drop)
    }
}
