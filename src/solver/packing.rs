//! Seeded initial packings: random loose packings at a given packing fraction and size
//! distribution, in a box that is periodic or bounded by walls on each axis.
//!
//! ## Algorithm
//!
//! 1. **Radii.** `count` radii are drawn from the [`SizeDistribution`] (monodisperse, uniform
//!    in `[min, max]`, or log-normal truncated to `[min, max]` by redrawing).
//! 2. **Box.** The box `[0, L)` has the shape of `aspect` and the volume
//!    `V = sum(4/3 pi r^3) / fraction`, so the packing fraction is exactly the one asked for
//!    (measured as particle volume over box volume, walls at the box faces).
//! 3. **Random centres**, uniform in the box; on a walled axis in `[r, L - r]`, so that no
//!    sphere starts behind a wall.
//! 4. **Overlap removal.** Sweeps over the pairs within reach (found by a [`VerletList`] with
//!    a skin of `0.3 r_max`, rebuilt when a centre has moved more than half the skin) push
//!    each overlapping pair apart along its normal, in list order with the positions updated
//!    at once (Gauss-Seidel), over-relaxed: by 1.5 times what closes the overlap to a gap of
//!    `tolerance/2` times the smaller radius. Each sphere moves in proportion to the other's
//!    volume, so small spheres make way for large ones. On a walled axis a centre is then put
//!    back into `[r, L - r]`; on a periodic axis positions are wrapped at each list rebuild.
//! 5. **Check.** After a sweep whose overlaps were all below the tolerance, a pass that moves
//!    nothing measures the largest overlap (pairs and walls, relative to the smaller radius);
//!    the packing is returned once it is at most `tolerance`. After `max_sweeps` sweeps
//!    without that, [`PackingError::NotReached`] reports the overlap left.
//!
//! The result depends on the [`PackingSpec`] alone: the same spec (seed included) gives the
//! same packing, bit for bit (the pseudo-random generator is a xoshiro256** seeded through
//! SplitMix64, written out here; the sweeps are serial, in the neighbour list's deterministic
//! order).
//!
//! ## Reachable fractions
//!
//! Pushing apart random centres is a geometric relaxation that slows down as the fraction
//! approaches random close packing (about 0.64 for equal spheres), and walls lower what can be
//! reached, since the layer next to a wall packs looser than the bulk (the smaller the box in
//! diameters, the stronger the effect). The largest fraction in steps of 0.01 (0.50, 0.55, then 0.57 on)
//! reached for each of the seeds 1, 2 and 3 with the default tolerance (`1e-3`) and sweep limit
//! (20 000), in a cube; "uniform" is `[r, 2r]`, "log-normal" `sigma = 0.25` clipped to
//! `[r/2, 2r]` around the mean `r`; in brackets the most sweeps any of these runs needed:
//!
//! | box | spheres | monodisperse | uniform | log-normal |
//! |---|---|---|---|---|
//! | periodic | 500 | 0.63 (12 180) | 0.63 (7 079) | 0.64 (2 452) |
//! | periodic | 2000 | 0.63 (10 492) | 0.64 (13 613) | 0.64 (2 777) |
//! | periodic x, y, walls in z | 500 | 0.60 (2 539) | 0.61 (11 120) | 0.62 (3 421) |
//! | periodic x, y, walls in z | 2000 | 0.61 (3 968) | 0.62 (5 213) | 0.63 (6 881) |
//! | walls on every axis | 500 | 0.55 (1 158) | 0.55 (5 832) | 0.58 (18 365) |
//! | walls on every axis | 2000 | 0.59 (13 461) | 0.59 (3 249) | 0.60 (7 085) |
//!
//! Below these fractions a packing takes tens to hundreds of sweeps (milliseconds in a release
//! build for a thousand spheres); near them thousands. Past them the generator may still
//! succeed for some seeds; when it does not, [`PackingError::NotReached`] says how large an
//! overlap is left.
//!
//! ```
//! use glam::DVec3;
//! use sinterdem::solver::packing::{PackingSpec, SizeDistribution};
//! let spec = PackingSpec {
//!     count: 200,
//!     sizes: SizeDistribution::Uniform { min: 8e-6, max: 12e-6 },
//!     fraction: 0.5,
//!     aspect: DVec3::new(1.0, 1.0, 2.0),
//!     periodic: [true, true, false], // a die: walls at z = 0 and z = L_z
//!     ..PackingSpec::default()
//! };
//! let packing = spec.generate()?;
//! assert_eq!(packing.radii.len(), 200);
//! assert!((packing.fraction() - 0.5).abs() < 1e-12);
//! assert!(packing.max_overlap <= spec.tolerance);
//! # Ok::<(), sinterdem::solver::packing::PackingError>(())
//! ```

use super::{Particles, Wall, WallMotion};
use crate::error::ParameterError;
use crate::neighbour::{Domain, NeighbourError, VerletList, max_cutoff};
use crate::reference::SplitMix64;
use core::f64::consts::PI;
use glam::DVec3;
use thiserror::Error;

/// How the radii of a packing are distributed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum SizeDistribution {
    /// Every sphere has `radius` (m).
    Monodisperse {
        /// The radius in m.
        radius: f64,
    },
    /// Radii uniform in `[min, max]` (m): uniform in the radius, not in the volume.
    Uniform {
        /// Smallest radius in m.
        min: f64,
        /// Largest radius in m.
        max: f64,
    },
    /// `ln r` normal with standard deviation `sigma`, scaled so that the untruncated
    /// distribution has the arithmetic mean radius `mean` (m), i.e. median
    /// `mean exp(-sigma^2/2)`; truncated to `[min, max]` (m) by redrawing.
    LogNormal {
        /// Arithmetic mean radius of the untruncated distribution, m.
        mean: f64,
        /// Standard deviation of `ln r`, dimensionless.
        sigma: f64,
        /// Smallest radius kept, m.
        min: f64,
        /// Largest radius kept, m.
        max: f64,
    },
}

impl SizeDistribution {
    /// The largest radius the distribution can produce, m.
    #[must_use]
    pub fn max_radius(&self) -> f64 {
        match *self {
            Self::Monodisperse { radius } => radius,
            Self::Uniform { max, .. } | Self::LogNormal { max, .. } => max,
        }
    }

    /// Checks the fields.
    ///
    /// # Errors
    /// A [`ParameterError`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let positive = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ParameterError::new(name, v, "a finite value > 0 m"))
            }
        };
        let bounds = |min, max| {
            positive("min_radius", min)?;
            positive("max_radius", max)?;
            if max < min {
                return Err(ParameterError::new("max_radius", max, "a value >= min_radius"));
            }
            Ok(())
        };
        match *self {
            Self::Monodisperse { radius } => positive("radius", radius),
            Self::Uniform { min, max } => bounds(min, max),
            Self::LogNormal {
                mean,
                sigma,
                min,
                max,
            } => {
                positive("mean_radius", mean)?;
                if !(sigma.is_finite() && (0.0..=2.0).contains(&sigma)) {
                    return Err(ParameterError::new("sigma", sigma, "a value in [0, 2]"));
                }
                bounds(min, max)?;
                let median = log_normal_median(mean, sigma);
                if sigma == 0.0 && !(min..=max).contains(&median) {
                    return Err(ParameterError::new(
                        "mean_radius",
                        mean,
                        "a value in [min_radius, max_radius] when sigma = 0",
                    ));
                }
                Ok(())
            }
        }
    }

    /// Draws one radius; `None` if 10 000 log-normal draws in a row fell outside `[min, max]`.
    fn draw(&self, rng: &mut Rng) -> Option<f64> {
        match *self {
            Self::Monodisperse { radius } => Some(radius),
            Self::Uniform { min, max } => Some(min + (max - min) * rng.uniform()),
            Self::LogNormal {
                mean,
                sigma,
                min,
                max,
            } => {
                let median = log_normal_median(mean, sigma);
                (0..10_000)
                    .map(|_| median * (sigma * rng.normal()).exp())
                    .find(|r| (min..=max).contains(r))
            }
        }
    }
}

/// The median `mean exp(-sigma^2/2)` (m) of the log-normal radius of arithmetic mean `mean`
/// (m) and `ln r` deviation `sigma`.
fn log_normal_median(mean: f64, sigma: f64) -> f64 {
    mean * (-0.5 * sigma * sigma).exp()
}

/// What to generate: how many spheres, their sizes, the packing fraction, the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackingSpec {
    /// Number of spheres, at least 1.
    pub count: usize,
    /// The size distribution.
    pub sizes: SizeDistribution,
    /// Packing fraction: sphere volume over box volume, in `(0, 0.7]`.
    pub fraction: f64,
    /// Relative edge lengths of the box (only their ratios matter), each finite and `> 0`.
    pub aspect: DVec3,
    /// Periodic axes; the others are bounded by walls at the box faces.
    pub periodic: [bool; 3],
    /// Seed of the pseudo-random generator.
    pub seed: u64,
    /// Largest overlap left, relative to the smaller radius of a pair (or the radius, at a
    /// wall), in `(0, 0.1]`.
    pub tolerance: f64,
    /// Largest number of overlap-removal sweeps, at least 1.
    pub max_sweeps: usize,
}

impl Default for PackingSpec {
    /// 500 spheres of radius 10 um at fraction 0.5 in a periodic cube, seed 1, tolerance
    /// `1e-3`, at most 20 000 sweeps.
    fn default() -> Self {
        Self {
            count: 500,
            sizes: SizeDistribution::Monodisperse { radius: 10e-6 },
            fraction: 0.5,
            aspect: DVec3::ONE,
            periodic: [true; 3],
            seed: 1,
            tolerance: 1e-3,
            max_sweeps: 20_000,
        }
    }
}

/// Why a packing could not be generated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PackingError {
    /// An input out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The neighbour search refused the configuration.
    #[error(transparent)]
    Neighbour(#[from] NeighbourError),
    /// The box is too short on an axis for the spheres: a walled axis needs `L > 2 r_max`, a
    /// periodic one `L >= 2 (2 r_max + skin)` so that the nearest image is the only one in
    /// contact range.
    #[error(
        "box length {length:e} m on axis {axis} is out of range: expected at least {needed:e} m \
         (more spheres, a lower fraction or another aspect ratio)"
    )]
    BoxTooSmall {
        /// The axis, 0 (x), 1 (y) or 2 (z).
        axis: usize,
        /// The length the fraction and aspect gave, m.
        length: f64,
        /// The smallest length that works, m.
        needed: f64,
    },
    /// The log-normal distribution kept drawing radii outside `[min, max]`.
    #[error("log-normal radii fall outside [min_radius, max_radius] too often: widen the bounds")]
    Truncation,
    /// The overlap-removal sweeps did not bring the largest overlap below the tolerance.
    #[error(
        "packing fraction {fraction} not reached in {sweeps} sweeps: the largest overlap is \
         {max_overlap:e} of the smaller radius, expected at most {tolerance:e} (lower the \
         fraction, or raise max_sweeps or the tolerance)"
    )]
    NotReached {
        /// The fraction asked for.
        fraction: f64,
        /// Sweeps done.
        sweeps: usize,
        /// The largest relative overlap left.
        max_overlap: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
}

/// One face of the box, for the wall placed there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Face {
    /// The face `x = lo.x`, inward normal `+x`.
    XMin,
    /// The face `x = hi.x`, inward normal `-x`.
    XMax,
    /// The face `y = lo.y`, inward normal `+y`.
    YMin,
    /// The face `y = hi.y`, inward normal `-y`.
    YMax,
    /// The face `z = lo.z`, inward normal `+z`.
    ZMin,
    /// The face `z = hi.z`, inward normal `-z`.
    ZMax,
}

impl Face {
    /// The six faces in the order x_min, x_max, y_min, y_max, z_min, z_max.
    pub const ALL: [Self; 6] = [
        Self::XMin,
        Self::XMax,
        Self::YMin,
        Self::YMax,
        Self::ZMin,
        Self::ZMax,
    ];

    /// The axis, 0 (x), 1 (y) or 2 (z).
    #[must_use]
    pub fn axis(self) -> usize {
        match self {
            Self::XMin | Self::XMax => 0,
            Self::YMin | Self::YMax => 1,
            Self::ZMin | Self::ZMax => 2,
        }
    }

    /// True for the face at the upper bound.
    #[must_use]
    pub fn is_max(self) -> bool {
        matches!(self, Self::XMax | Self::YMax | Self::ZMax)
    }

    /// `"x_min"`, `"x_max"`, ..., the names used in scene files and CSV headers.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::XMin => "x_min",
            Self::XMax => "x_max",
            Self::YMin => "y_min",
            Self::YMax => "y_max",
            Self::ZMin => "z_min",
            Self::ZMax => "z_max",
        }
    }

    /// The face called `name` (see [`Face::name`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The inward unit normal.
    #[must_use]
    pub fn normal(self) -> DVec3 {
        let mut n = DVec3::ZERO;
        n[self.axis()] = if self.is_max() { -1.0 } else { 1.0 };
        n
    }
}

/// A generated packing: sphere centres and radii in the box `[lo, hi)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Packing {
    /// Centres in m, inside the box (wrapped on periodic axes).
    pub positions: Vec<DVec3>,
    /// Radii in m.
    pub radii: Vec<f64>,
    /// Lower corner of the box, m (the origin).
    pub lo: DVec3,
    /// Upper corner of the box, m.
    pub hi: DVec3,
    /// Periodic axes.
    pub periodic: [bool; 3],
    /// Overlap-removal sweeps done.
    pub sweeps: usize,
    /// Largest overlap left, relative to the smaller radius (pairs and walls).
    pub max_overlap: f64,
}

impl Packing {
    /// Edge lengths of the box, m.
    #[must_use]
    pub fn size(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Sphere volume over box volume.
    #[must_use]
    pub fn fraction(&self) -> f64 {
        sphere_volume(&self.radii) / self.size().element_product()
    }

    /// The box as a [`Domain`] (bounds on every axis; periodic where the packing is).
    ///
    /// # Errors
    /// None in practice for a generated packing; the [`Domain::new`] error otherwise.
    pub fn domain(&self) -> Result<Domain, NeighbourError> {
        Domain::new(self.lo, self.hi, self.periodic)
    }

    /// A wall on `face` with the given motion, its pressure measured over the face's area.
    ///
    /// # Errors
    /// A [`ParameterError`] for a face on a periodic axis, or as [`Wall::new`].
    pub fn face_wall(&self, face: Face, motion: WallMotion) -> Result<Wall, ParameterError> {
        let axis = face.axis();
        if self.periodic[axis] {
            return Err(ParameterError::new(
                "wall face axis",
                axis as f64,
                "a non-periodic axis (0 = x, 1 = y, 2 = z)",
            ));
        }
        let size = self.size();
        let area = size.element_product() / size[axis];
        let point = if face.is_max() { self.hi } else { self.lo };
        Wall::new(point, face.normal(), motion, area)
    }

    /// The spheres at rest with the given `density` (kg/m^3) and `mass_scaling`.
    ///
    /// # Errors
    /// As [`Particles::new`].
    pub fn particles(&self, density: f64, mass_scaling: f64) -> Result<Particles, ParameterError> {
        Particles::new(
            self.positions.clone(),
            vec![DVec3::ZERO; self.positions.len()],
            self.radii.clone(),
            density,
            mass_scaling,
        )
    }
}

/// Factor on the push that resolves a pair's overlap: over-relaxed Gauss-Seidel. 1.5 takes
/// two to four times fewer sweeps than 1.0 at fractions 0.58 to 0.62 (measured on 1000
/// spheres, every size distribution and box of the module documentation).
const OVER_RELAXATION: f64 = 1.5;

fn sphere_volume(radii: &[f64]) -> f64 {
    radii.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum()
}

impl PackingSpec {
    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        if self.count == 0 || self.count > crate::neighbour::MAX_PARTICLES {
            return Err(ParameterError::new(
                "count",
                self.count as f64,
                "a number of spheres in [1, 2^32 - 2]",
            ));
        }
        self.sizes.validate()?;
        if !(self.fraction.is_finite() && self.fraction > 0.0 && self.fraction <= 0.7) {
            return Err(ParameterError::new(
                "fraction",
                self.fraction,
                "a packing fraction in (0, 0.7]",
            ));
        }
        for axis in 0..3 {
            let a = self.aspect[axis];
            if !(a.is_finite() && a > 0.0) {
                return Err(ParameterError::new(
                    "aspect",
                    a,
                    "finite relative edge lengths > 0",
                ));
            }
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance <= 0.1) {
            return Err(ParameterError::new(
                "tolerance",
                self.tolerance,
                "a relative overlap in (0, 0.1]",
            ));
        }
        if self.max_sweeps == 0 {
            return Err(ParameterError::new("max_sweeps", 0.0, "at least 1 sweep"));
        }
        Ok(())
    }

    /// Generates the packing (see the [module documentation](self)).
    ///
    /// # Errors
    /// [`PackingError::Parameter`] for a field out of range, [`PackingError::BoxTooSmall`]
    /// when the box is too short for the largest sphere, [`PackingError::Truncation`] for a
    /// log-normal distribution whose bounds keep rejecting, [`PackingError::NotReached`] when
    /// the overlaps do not fall below the tolerance within `max_sweeps` sweeps.
    pub fn generate(&self) -> Result<Packing, PackingError> {
        self.validate()?;
        let mut rng = Rng::new(self.seed);
        let radii = (0..self.count)
            .map(|_| self.sizes.draw(&mut rng))
            .collect::<Option<Vec<f64>>>()
            .ok_or(PackingError::Truncation)?;
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let skin = 0.3 * r_max;
        let volume = sphere_volume(&radii) / self.fraction;
        let scale = (volume / self.aspect.element_product()).cbrt();
        let size = self.aspect * scale;
        for axis in 0..3 {
            let needed = if self.periodic[axis] {
                2.0 * max_cutoff(&[r_max], skin)
            } else {
                2.0 * r_max * (1.0 + 1e-9)
            };
            if size[axis].is_nan() || size[axis] < needed {
                return Err(PackingError::BoxTooSmall {
                    axis,
                    length: size[axis],
                    needed,
                });
            }
        }
        let (lo, hi) = (DVec3::ZERO, size);
        let domain = Domain::new(lo, hi, self.periodic)?;
        let mut x: Vec<DVec3> = radii
            .iter()
            .map(|&r| {
                let mut p = DVec3::ZERO;
                for axis in 0..3 {
                    let u = rng.uniform();
                    p[axis] = if self.periodic[axis] {
                        size[axis] * u
                    } else {
                        r + (size[axis] - 2.0 * r) * u
                    };
                }
                p
            })
            .collect();
        let cube: Vec<f64> = radii.iter().map(|r| r * r * r).collect();
        let mut list = VerletList::new(skin)?;
        let tol = self.tolerance;
        let gap = 0.5 * tol;
        let mut sweeps = 0;
        let mut last = f64::INFINITY;
        while sweeps < self.max_sweeps {
            if list.needs_rebuild(&domain, &x) {
                for p in &mut x {
                    *p = domain.wrap(*p);
                }
                list.build(&domain, &x, &radii)?;
            }
            sweeps += 1;
            let pairs = list.pairs();
            let mut worst = 0.0f64;
            for crate::neighbour::Pair { i, j, image } in pairs.iter() {
                let (i, j) = (i as usize, j as usize);
                let (ri, rj) = (radii[i], radii[j]);
                let d = x[j] + domain.shift(image) - x[i];
                let reach = ri + rj;
                let dist2 = d.length_squared();
                if dist2 >= reach * reach {
                    continue;
                }
                let dist = dist2.sqrt();
                let small = ri.min(rj);
                worst = worst.max((reach - dist) / small);
                let n = if dist > 0.0 { d / dist } else { rng.direction() };
                let push = OVER_RELAXATION * (reach + gap * small - dist);
                let share = cube[j] / (cube[i] + cube[j]);
                x[i] -= n * (push * share);
                x[j] += n * (push * (1.0 - share));
            }
            for (p, &r) in x.iter_mut().zip(&radii) {
                for axis in 0..3 {
                    if !self.periodic[axis] {
                        let (a, b) = (lo[axis] + r, hi[axis] - r);
                        worst = worst.max((a - p[axis]).max(p[axis] - b) / r);
                        p[axis] = p[axis].clamp(a, b);
                    }
                }
            }
            if worst <= tol {
                if list.needs_rebuild(&domain, &x) {
                    for p in &mut x {
                        *p = domain.wrap(*p);
                    }
                    list.build(&domain, &x, &radii)?;
                }
                last = max_overlap(&domain, &list, &x, &radii, self.periodic);
                if last <= tol {
                    for p in &mut x {
                        *p = domain.wrap(*p);
                    }
                    return Ok(Packing {
                        positions: x,
                        radii,
                        lo,
                        hi,
                        periodic: self.periodic,
                        sweeps,
                        max_overlap: last,
                    });
                }
            } else {
                last = worst;
            }
        }
        Err(PackingError::NotReached {
            fraction: self.fraction,
            sweeps,
            max_overlap: last,
            tolerance: tol,
        })
    }
}

/// The largest overlap of the listed pairs and of the walls, relative to the smaller radius.
fn max_overlap(domain: &Domain, list: &VerletList, x: &[DVec3], radii: &[f64], periodic: [bool; 3]) -> f64 {
    let pairs = list.pairs();
    let mut worst = 0.0f64;
    for crate::neighbour::Pair { i, j, image } in pairs.iter() {
        let (i, j) = (i as usize, j as usize);
        let d = x[j] + domain.shift(image) - x[i];
        let u = radii[i] + radii[j] - d.length();
        worst = worst.max(u / radii[i].min(radii[j]));
    }
    let (lo, hi) = (domain.lo(), domain.hi());
    for (p, &r) in x.iter().zip(radii) {
        for axis in 0..3 {
            if !periodic[axis] {
                let u = (lo[axis] + r - p[axis]).max(p[axis] - (hi[axis] - r));
                worst = worst.max(u / r);
            }
        }
    }
    worst
}

/// xoshiro256** (Blackman and Vigna), seeded through [`SplitMix64`]: small, fast and the same on
/// every platform.
#[derive(Debug, Clone)]
struct Rng {
    s: [u64; 4],
}

impl Rng {
    fn new(seed: u64) -> Self {
        let mut seeder = SplitMix64::new(seed);
        Self {
            s: [(); 4].map(|()| seeder.next_u64()),
        }
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)`, 53 random bits.
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box-Muller, one of the pair).
    fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // in (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }

    /// A uniformly random unit vector.
    fn direction(&mut self) -> DVec3 {
        let z = 2.0 * self.uniform() - 1.0;
        let phi = 2.0 * PI * self.uniform();
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_reference_values() {
        // Seeded through SplitMix64, whose first output from seed 0 is 0xe220a8397b1dcdaf.
        let rng = Rng::new(0);
        assert_eq!(rng.s[0], 0xe220_a839_7b1d_cdaf);
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let u: f64 = (0..10_000).map(|_| a.uniform()).sum::<f64>() / 10_000.0;
        assert!((u - 0.5).abs() < 0.01);
    }
}
