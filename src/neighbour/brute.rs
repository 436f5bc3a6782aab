//! The `O(N^2)` search over all pairs: the oracle the fast searches are tested against.

use super::domain::to_image;
use super::{Domain, NeighbourError, NeighbourSearch, PairList, begin_search, check_skin};
use glam::DVec3;

/// Tests every pair `i < j`. Exact by construction, `O(N^2)`: the reference for tests and a
/// fine choice for a few hundred particles.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::neighbour::{BruteForce, Domain, NeighbourSearch, PairList};
/// let x = [DVec3::ZERO, DVec3::new(2.1, 0.0, 0.0), DVec3::new(4.5, 0.0, 0.0)];
/// let mut out = PairList::new();
/// BruteForce::new(0.2)?.search(&Domain::unbounded(), &x, &[1.0; 3], &mut out)?;
/// assert_eq!(out.j(), &[1]); // 0-1 at 2.1 < 2.2; 1-2 at 2.4 is beyond the cutoff
/// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BruteForce {
    skin: f64,
}

impl BruteForce {
    /// A brute-force search with the given skin (m, finite and `>= 0`).
    ///
    /// # Errors
    /// [`NeighbourError::Parameter`] naming `skin`.
    pub fn new(skin: f64) -> Result<Self, NeighbourError> {
        Ok(Self {
            skin: check_skin(skin)?,
        })
    }
}

impl NeighbourSearch for BruteForce {
    fn skin(&self) -> f64 {
        self.skin
    }

    fn search(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
        out: &mut PairList,
    ) -> Result<(), NeighbourError> {
        let n = begin_search(out, positions, radii)?;
        out.begin(n);
        for i in 0..n {
            let (xi, ri) = (positions[i], radii[i]);
            for j in i + 1..n {
                let cutoff = ri + radii[j] + self.skin;
                if let Some(image) = domain.within(xi, positions[j], cutoff) {
                    let image = to_image(image).map_err(|axis| {
                        out.clear();
                        NeighbourError::ImageOutOfRange { i, j, axis }
                    })?;
                    out.push(i as u32, j as u32, image);
                }
            }
            out.end_particle()?;
        }
        Ok(())
    }
}
