//! The illustrative parameter set of the model: two equal particles at sintering temperature.

use crate::error::ParameterError;
use crate::geometry::Kinematics;
use crate::law::{Sintering, Step};
use crate::material::SinteringParams;
use core::f64::consts::PI;

/// Two equal spheres of radius `R` and density `rho` at temperature `T`, with the sintering
/// material constants of [`SinteringParams::default()`]: the illustrative example of
/// `docs/model.md`, not a calibrated material.
///
/// | quantity | value |
/// |---|---|
/// | radius `R` | 10 um |
/// | density `rho` | 5900 kg/m^3 |
/// | temperature `T` | 1673 K |
/// | surface energy `gamma_s` | 2 J/m^2 |
/// | dihedral angle `psi` | 150 deg |
/// | `delta_b D_0b` | 1e-14 m^3/s |
/// | activation energy `Q` | 200 kJ/mol |
/// | atomic volume `Omega` | 1.2e-29 m^3 |
///
/// giving `D_eff = delta_b D_0b Omega exp(-Q/(R_g T))/(k_B T) ~ 2.96e-30 m^5/(N s)` at `T`.
/// Free sintering of such a pair takes days to reach the equilibrium neck; applied pressure of
/// tens of MPa brings densification to the hour scale.
///
/// ```
/// use sinterdem::reference::illustrative_pair;
///
/// let pair = illustrative_pair();
/// let law = pair.law()?;
/// let d = law.diffusivity(pair.temperature);
/// assert!((d - 2.96e-30).abs() < 0.005e-30);
/// let kin = pair.kinematics(1e-8, 0.0);
/// assert_eq!(kin.effective_radius, 5e-6);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IllustrativePair {
    /// Radius `R` of both particles in m.
    pub radius: f64,
    /// Density `rho` in kg/m^3.
    pub density: f64,
    /// Temperature `T` in K.
    pub temperature: f64,
    /// The sintering law's parameters (`k_n = 1e4 N/m`, exponential scheme).
    pub params: SinteringParams,
}

/// The illustrative pair: `R = 10 um`, `rho = 5900 kg/m^3`, `T = 1673 K` and
/// [`SinteringParams::default()`].
#[must_use]
pub fn illustrative_pair() -> IllustrativePair {
    IllustrativePair {
        radius: 10e-6,
        density: 5900.0,
        temperature: 1673.0,
        params: SinteringParams::default(),
    }
}

impl IllustrativePair {
    /// Mass `rho 4/3 pi R^3` of one particle in kg.
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.density * 4.0 / 3.0 * PI * self.radius.powi(3)
    }

    /// Kinematics of the pair at overlap `overlap` (m) approaching at `velocity` (m/s).
    #[must_use]
    pub fn kinematics(&self, overlap: f64, velocity: f64) -> Kinematics {
        let m = self.mass();
        Kinematics::new(overlap, velocity, self.radius, self.radius, m, m)
    }

    /// A step of `dt` (s) ending at `time` (s) at the pair's temperature.
    ///
    /// # Errors
    /// A [`ParameterError`] naming `dt`, `time` or `temperature`.
    pub fn step(&self, dt: f64, time: f64) -> Result<Step, ParameterError> {
        Step::new(dt, time, self.temperature)
    }

    /// The sintering law of [`params`](Self::params).
    ///
    /// # Errors
    /// A [`ParameterError`] for the first parameter out of range (none for the defaults).
    pub fn law(&self) -> Result<Sintering, ParameterError> {
        Sintering::new(self.params)
    }
}
