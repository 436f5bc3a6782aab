//! The box the particles live in: bounds and per-axis periodicity.

use super::NeighbourError;
use glam::DVec3;

/// A box `[lo, hi)` with per-axis periodicity.
///
/// On a periodic axis the bounds are finite, `hi > lo`, and `L = hi - lo` is the period. On a
/// non-periodic axis the bounds may be infinite (unbounded) and the search ignores them:
/// particles are found wherever they are, and confining them is the business of the caller's
/// walls.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::neighbour::Domain;
/// // A die: periodic in x and y, bounded by the punches in z.
/// let d = Domain::new(DVec3::ZERO, DVec3::new(0.01, 0.01, 0.02), [true, true, false])?;
/// let w = d.wrap(DVec3::new(-0.002, 0.013, 0.05));
/// assert!((w - DVec3::new(0.008, 0.003, 0.05)).abs().max_element() < 1e-15);
/// assert!(d.is_minimum_image_exact(0.005));
/// assert!(!d.is_minimum_image_exact(0.0051));
/// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "DomainBounds", into = "DomainBounds")
)]
pub struct Domain {
    lo: DVec3,
    hi: DVec3,
    periodic: [bool; 3],
    /// `L` on periodic axes, 0 on the others.
    period: DVec3,
    /// `1/L` on periodic axes, 0 on the others.
    inv_period: DVec3,
}

/// A periodic image: how many box lengths to add to `x_j`, per axis (always 0 on a
/// non-periodic axis). [`Domain::shift`] turns it into a displacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Image(pub [i8; 3]);

impl Image {
    /// The image inside the box: no shift.
    pub const ZERO: Self = Self([0; 3]);

    /// True for [`Image::ZERO`].
    #[must_use]
    #[inline]
    pub fn is_zero(self) -> bool {
        self == Self::ZERO
    }
}

impl Domain {
    /// The box `[lo, hi)` with the given periodic axes.
    ///
    /// # Errors
    /// [`NeighbourError::InvalidDomain`] for a periodic axis whose bounds are not finite with
    /// `hi > lo`, or a non-periodic axis with `hi < lo` or a NaN bound.
    pub fn new(lo: DVec3, hi: DVec3, periodic: [bool; 3]) -> Result<Self, NeighbourError> {
        let mut period = DVec3::ZERO;
        let mut inv_period = DVec3::ZERO;
        for axis in 0..3 {
            let (l, h) = (lo[axis], hi[axis]);
            if periodic[axis] {
                let len = h - l;
                if !(l.is_finite() && h.is_finite() && len > 0.0 && len.is_finite()) {
                    return Err(NeighbourError::InvalidDomain {
                        axis,
                        lo: l,
                        hi: h,
                        expected: "finite bounds with hi > lo on a periodic axis",
                    });
                }
                period[axis] = len;
                inv_period[axis] = 1.0 / len;
            } else if l.partial_cmp(&h).is_none_or(|o| o.is_gt()) {
                return Err(NeighbourError::InvalidDomain {
                    axis,
                    lo: l,
                    hi: h,
                    expected: "hi >= lo (either may be infinite) on a non-periodic axis",
                });
            }
        }
        Ok(Self {
            lo,
            hi,
            periodic,
            period,
            inv_period,
        })
    }

    /// The box `[lo, hi)`, periodic on all three axes.
    ///
    /// # Errors
    /// As [`Domain::new`].
    pub fn periodic_box(lo: DVec3, hi: DVec3) -> Result<Self, NeighbourError> {
        Self::new(lo, hi, [true; 3])
    }

    /// All of space: no periodic axis, no bounds.
    #[must_use]
    pub fn unbounded() -> Self {
        Self {
            lo: DVec3::NEG_INFINITY,
            hi: DVec3::INFINITY,
            periodic: [false; 3],
            period: DVec3::ZERO,
            inv_period: DVec3::ZERO,
        }
    }

    /// Lower corner in m.
    #[must_use]
    #[inline]
    pub fn lo(&self) -> DVec3 {
        self.lo
    }

    /// Upper corner in m.
    #[must_use]
    #[inline]
    pub fn hi(&self) -> DVec3 {
        self.hi
    }

    /// Which axes are periodic.
    #[must_use]
    #[inline]
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// The period `L = hi - lo` on periodic axes, 0 on the others, in m.
    #[must_use]
    #[inline]
    pub fn period(&self) -> DVec3 {
        self.period
    }

    /// The displacement in m to add to `x_j` for `image`.
    #[must_use]
    #[inline]
    pub fn shift(&self, image: Image) -> DVec3 {
        let [a, b, c] = image.0;
        DVec3::new(f64::from(a), f64::from(b), f64::from(c)) * self.period
    }

    /// `x` wrapped into `[lo, hi)` on the periodic axes (unchanged on the others).
    #[must_use]
    #[inline]
    pub fn wrap(&self, x: DVec3) -> DVec3 {
        let mut w = x;
        for axis in 0..3 {
            if self.periodic[axis] {
                let (lo, len) = (self.lo[axis], self.period[axis]);
                let mut y = x[axis] - len * ((x[axis] - lo) * self.inv_period[axis]).floor();
                // Round-off can land a point just below `lo` on `hi`.
                if y >= self.hi[axis] {
                    y -= len;
                }
                if y < lo {
                    y = lo;
                }
                w[axis] = y;
            }
        }
        w
    }

    /// The minimum-image displacement from `xi` to `xj` and the image of `xj` it uses:
    /// `xj + shift(image) - xi`, each periodic component in `[-L/2, L/2]`.
    ///
    /// `None` if the image is more than 127 box lengths away on some axis.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::neighbour::{Domain, Image};
    /// let d = Domain::periodic_box(DVec3::ZERO, DVec3::ONE)?;
    /// let (dx, image) = d.minimum_image(DVec3::splat(0.1), DVec3::new(0.9, 0.2, 2.1)).unwrap();
    /// assert_eq!(image, Image([-1, 0, -2]));
    /// assert!((dx - DVec3::new(-0.2, 0.1, 0.0)).length() < 1e-12);
    /// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
    /// ```
    #[must_use]
    #[inline]
    pub fn minimum_image(&self, xi: DVec3, xj: DVec3) -> Option<(DVec3, Image)> {
        let (d, n) = self.image_displacement(xi, xj);
        to_image(n).ok().map(|image| (d, image))
    }

    /// True if, for pairs with cutoffs up to `cutoff`, the nearest image is the only image
    /// within the cutoff: every periodic length is at least `2 cutoff`. Then no particle can
    /// touch two images of one neighbour, nor its own image.
    #[must_use]
    pub fn is_minimum_image_exact(&self, cutoff: f64) -> bool {
        (0..3).all(|axis| !self.periodic[axis] || self.period[axis] >= 2.0 * cutoff)
    }

    /// The kernel every search shares, so that all of them decide each pair identically:
    /// the minimum-image displacement and the image as whole numbers in `f64`.
    #[inline(always)]
    pub(crate) fn image_displacement(&self, xi: DVec3, xj: DVec3) -> (DVec3, DVec3) {
        let d = xj - xi;
        let n = round(-(d * self.inv_period));
        (d + n * self.period, n)
    }

    /// The image of `xj` if the pair is within `cutoff` (`|d| < cutoff`), as whole numbers.
    #[inline(always)]
    pub(crate) fn within(&self, xi: DVec3, xj: DVec3, cutoff: f64) -> Option<DVec3> {
        let (d, n) = self.image_displacement(xi, xj);
        (d.length_squared() < cutoff * cutoff).then_some(n)
    }
}

/// Rounds each component to the nearest whole number, ties to even, without a libm call (the
/// SSE2 baseline has no rounding instruction): adding and subtracting `1.5 * 2^52` leaves the
/// rounded value for `|x| <= 2^51`. Larger magnitudes are clamped to `±2^51` first; they are
/// out of the image range anyway.
#[inline(always)]
fn round(x: DVec3) -> DVec3 {
    const LIMIT: f64 = (1u64 << 51) as f64;
    const MAGIC: f64 = 1.5 * (1u64 << 52) as f64;
    let x = x.clamp(DVec3::splat(-LIMIT), DVec3::splat(LIMIT));
    (x + DVec3::splat(MAGIC)) - DVec3::splat(MAGIC)
}

/// The image from whole numbers in `f64`; `Err(axis)` if one is outside `i8`.
#[inline]
pub(crate) fn to_image(n: DVec3) -> Result<Image, usize> {
    let mut image = [0i8; 3];
    for axis in 0..3 {
        let v = n[axis];
        if !(-127.0..=127.0).contains(&v) {
            return Err(axis);
        }
        image[axis] = v as i8;
    }
    Ok(Image(image))
}

/// A [`Domain`] as serde reads and writes it: its bounds, validated by [`Domain::new`] on the
/// way in (the periods are recomputed by the same expressions, so bit for bit).
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct DomainBounds {
    lo: DVec3,
    hi: DVec3,
    periodic: [bool; 3],
}

#[cfg(feature = "serde")]
impl From<Domain> for DomainBounds {
    fn from(d: Domain) -> Self {
        Self {
            lo: d.lo,
            hi: d.hi,
            periodic: d.periodic,
        }
    }
}

#[cfg(feature = "serde")]
impl TryFrom<DomainBounds> for Domain {
    type Error = NeighbourError;

    fn try_from(b: DomainBounds) -> Result<Self, NeighbourError> {
        Self::new(b.lo, b.hi, b.periodic)
    }
}
