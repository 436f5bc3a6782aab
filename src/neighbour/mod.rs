//! Neighbour search: which particle pairs can touch.
//!
//! Particles are given as plain slices (positions `&[DVec3]` in m, radii `&[f64]` in m) in a
//! [`Domain`] (a box, periodic per axis). A search produces a [`PairList`]: every pair `i < j`
//! whose centre distance, under the minimum-image convention, is below the pair's cutoff
//!
//! ```text
//! |x_j + s - x_i| < r_i + r_j + skin,      s = the pair's periodic shift (Domain::shift)
//! ```
//!
//! The list is sorted by `(i, j)`, stored as contiguous arrays (flat `i`, `j`, image arrays and
//! CSR offsets: the neighbours `j > i` of each `i`), and deterministic: the same input gives
//! the same list, bit for bit, on any machine and with any thread count (every search is
//! serial).
//!
//! | type | cost | use |
//! |---|---|---|
//! | [`BruteForce`] | `O(N^2)` | the oracle for tests, tiny systems |
//! | [`CellList`] | `O(N)` | a linked-cell search, cell size `2 r_max + skin` |
//! | [`VerletList`] | `O(N)` per rebuild, `O(N)` check | the list a solver keeps between rebuilds |
//!
//! [`VerletList`] keeps the list of the last build with the skin and reports through
//! [`VerletList::needs_rebuild`] whether any particle has moved more than half the skin since
//! then (LAMMPS' `neigh_modify check yes`). Until then the list still holds every pair in
//! contact, however the particles moved. On a rebuild the previous list is kept, so a solver
//! can move its per-contact states to the new list with [`carry_over`], a linear merge keyed
//! by `(i, j)`.
//!
//! ## Periodic images
//!
//! On a periodic axis of length `L` a pair is listed once, at its nearest image; the
//! [`Image`] stored with it says how many box lengths to add to `x_j`. The image is computed
//! from the positions exactly as given (wrapped or not), so it stays valid while the caller
//! moves the particles without wrapping them; wrap positions (if at all) only right before a
//! rebuild. The nearest image is the only one within the cutoff as long as every periodic
//! length is at least twice the largest cutoff ([`Domain::is_minimum_image_exact`]); in a
//! smaller box a particle may touch two images of one neighbour, or its own image, and only
//! the nearest image of each pair `i < j` is listed.
//!
//! ```
//! use glam::DVec3;
//! use sinterdem::neighbour::{Domain, VerletList};
//!
//! // Three spheres of radius 1 mm in a 10 mm periodic cube; the first two touch across the
//! // boundary at x = 0.
//! let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(0.01))?;
//! let x = [DVec3::new(0.0005, 0.005, 0.005), DVec3::new(0.0094, 0.005, 0.005), DVec3::splat(0.005)];
//! let r = [1e-3; 3];
//! let mut list = VerletList::new(2e-4)?;
//! list.build(&domain, &x, &r)?;
//! let pairs: Vec<_> = list.pairs().iter().collect();
//! assert_eq!(pairs.len(), 1);
//! assert_eq!((pairs[0].i, pairs[0].j), (0, 1));
//! let d = x[1] + domain.shift(pairs[0].image) - x[0]; // the minimum-image displacement
//! assert!((d.x + 0.0011).abs() < 1e-12);
//! assert!(!list.needs_rebuild(&domain, &x));
//! # Ok::<(), sinterdem::neighbour::NeighbourError>(())
//! ```

mod brute;
mod cells;
mod domain;
mod pairs;
mod verlet;

pub use brute::BruteForce;
pub use cells::CellList;
pub use domain::{Domain, Image};
pub use pairs::{Pair, PairList, carry_over};
pub use verlet::VerletList;
pub(crate) use verlet::moved_beyond;

use crate::error::{ParameterError, non_negative};
use glam::DVec3;
use thiserror::Error;

/// A neighbour search: fills a [`PairList`] with every pair within its cutoff.
///
/// Implementations differ in cost, never in the result: for the same input, every search of
/// the crate produces the same list (the same pairs, images and order). The searcher keeps its
/// work buffers between calls, and `out` keeps its capacity, so repeated searches of a system
/// of constant size do not allocate.
pub trait NeighbourSearch {
    /// The skin in m added to the contact distance `r_i + r_j` of every pair.
    fn skin(&self) -> f64;

    /// Replaces the contents of `out` with every pair `i < j` whose minimum-image centre
    /// distance is below `r_i + r_j + skin`, sorted by `(i, j)`.
    ///
    /// # Errors
    /// A [`NeighbourError`] if the slices differ in length, hold more than `u32::MAX - 1`
    /// particles, a position is not finite or a radius is negative or not finite, or two
    /// listed particles lie more than 127 periodic lengths apart. `out` is left empty then.
    fn search(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
        out: &mut PairList,
    ) -> Result<(), NeighbourError>;
}

/// Why a neighbour search or a pair-list operation was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NeighbourError {
    /// A parameter (the skin) outside its valid range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// One axis of a [`Domain`] is not valid.
    #[error("domain axis {axis}: lo = {lo}, hi = {hi} is out of range: expected {expected}")]
    InvalidDomain {
        /// The axis, 0 (x), 1 (y) or 2 (z).
        axis: usize,
        /// The lower bound given.
        lo: f64,
        /// The upper bound given.
        hi: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// Positions and radii differ in length.
    #[error("{positions} positions but {radii} radii: expected one radius per particle")]
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of radii.
        radii: usize,
    },
    /// More particles than `u32` indices can number.
    #[error("{count} particles: expected at most {max} (pair indices are u32)")]
    TooManyParticles {
        /// Number of particles given.
        count: usize,
        /// The largest supported number.
        max: usize,
    },
    /// More pairs than `u32` offsets can number.
    #[error("more than {max} pairs: expected at most {max} (pair offsets are u32)")]
    TooManyPairs {
        /// The largest supported number.
        max: usize,
    },
    /// A position with a NaN or infinite coordinate.
    #[error("position of particle {index} = {position} is not finite")]
    NonFinitePosition {
        /// Index of the particle.
        index: usize,
        /// Its position.
        position: DVec3,
    },
    /// A negative or non-finite radius.
    #[error("radius of particle {index} = {radius} is out of range: expected a finite value >= 0 m")]
    InvalidRadius {
        /// Index of the particle.
        index: usize,
        /// Its radius.
        radius: f64,
    },
    /// A listed pair whose particles lie more than 127 periodic lengths apart along an axis.
    #[error(
        "particles {i} and {j} lie more than 127 periodic lengths apart on axis {axis}: \
         expected positions within 127 box lengths of each other (wrap them into the box)"
    )]
    ImageOutOfRange {
        /// First particle of the pair.
        i: usize,
        /// Second particle of the pair.
        j: usize,
        /// The axis.
        axis: usize,
    },
    /// A state slice whose length differs from its pair list's.
    #[error("{states} states for {pairs} pairs: expected one state per pair")]
    StateCountMismatch {
        /// Number of states.
        states: usize,
        /// Number of pairs.
        pairs: usize,
    },
    /// A pair given to [`PairList::from_pairs`] that is not `i < j < count`, or repeats.
    #[error("pair ({i}, {j}) for {count} particles: expected i < j < {count}, each pair once")]
    InvalidPair {
        /// First index.
        i: u32,
        /// Second index.
        j: u32,
        /// Number of particles.
        count: usize,
    },
}

/// The largest number of particles a search accepts (indices and the CSR length are `u32`).
pub const MAX_PARTICLES: usize = u32::MAX as usize - 1;

/// The largest cutoff `2 r_max + skin` of any pair of particles with these radii, in m
/// (`skin` alone for no particles).
///
/// ```
/// assert_eq!(sinterdem::neighbour::max_cutoff(&[1.0, 3.0, 2.0], 0.5), 6.5);
/// ```
#[must_use]
pub fn max_cutoff(radii: &[f64], skin: f64) -> f64 {
    2.0 * radii.iter().copied().fold(0.0, f64::max) + skin
}

/// Accepts a finite skin `>= 0`.
pub(crate) fn check_skin(skin: f64) -> Result<f64, NeighbourError> {
    Ok(non_negative("skin", skin, "a finite value >= 0 m")?)
}

/// The start of every [`NeighbourSearch::search`]: empties `out` (so that it is left empty on
/// an error, as the trait promises), checks the particle slices and gives their length.
pub(crate) fn begin_search(
    out: &mut PairList,
    positions: &[DVec3],
    radii: &[f64],
) -> Result<usize, NeighbourError> {
    out.clear();
    if positions.len() != radii.len() {
        return Err(NeighbourError::LengthMismatch {
            positions: positions.len(),
            radii: radii.len(),
        });
    }
    if positions.len() > MAX_PARTICLES {
        return Err(NeighbourError::TooManyParticles {
            count: positions.len(),
            max: MAX_PARTICLES,
        });
    }
    if let Some(index) = positions.iter().position(|x| !x.is_finite()) {
        return Err(NeighbourError::NonFinitePosition {
            index,
            position: positions[index],
        });
    }
    if let Some(index) = radii.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return Err(NeighbourError::InvalidRadius {
            index,
            radius: radii[index],
        });
    }
    Ok(positions.len())
}
