//! `[packing]`: the initial packing a scene generates.

use super::error::SpecError;
use crate::solver::packing::{PackingSpec, SizeDistribution};
use glam::DVec3;
use serde::{Deserialize, Serialize};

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

/// Most overlap-removal sweeps `[packing] max_sweeps` may ask for (the default is 20 000).
pub const MAX_SWEEPS: usize = 1_000_000;
/// Most sphere-sweeps (`count x max_sweeps`) a packing may ask for: minutes of generation.
pub const MAX_SWEEP_WORK: f64 = 1e10;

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

impl PackingTable {
    /// The packing these keys ask for, on the `periodic` axes of `[box]`.
    pub(super) fn build(&self, periodic: [bool; 3]) -> Result<PackingSpec, SpecError> {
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
        if self.count > crate::solver::MAX_PARTICLES {
            return Err(SpecError::out_of_range(
                t,
                "count",
                self.count,
                format!(
                    "at most {} spheres: this count would need about {:.1e} bytes of memory ({} per sphere)",
                    crate::solver::MAX_PARTICLES,
                    self.count as f64 * crate::solver::BYTES_PER_PARTICLE as f64,
                    crate::solver::BYTES_PER_PARTICLE
                ),
            ));
        }
        if let Some(sweeps) = self.max_sweeps {
            let work = sweeps as f64 * self.count as f64;
            if sweeps > MAX_SWEEPS || work > MAX_SWEEP_WORK {
                return Err(SpecError::out_of_range(
                    t,
                    "max_sweeps",
                    sweeps,
                    format!(
                        "at most {MAX_SWEEPS} sweeps and {MAX_SWEEP_WORK:.0e} sphere-sweeps in all \
                         (count x max_sweeps = {work:.2e}): a packing that has not converged by then will not"
                    ),
                ));
            }
        }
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
