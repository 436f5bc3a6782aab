//! The Verlet list: a pair list with a skin, kept until a particle has moved half the skin.

use super::{CellList, Domain, NeighbourError, NeighbourSearch, PairList};
use glam::DVec3;

/// A pair list with a skin, rebuilt only when needed.
///
/// A build lists every pair within `r_i + r_j + skin` (through the search `S`, a [`CellList`]
/// by default) and records the positions. As long as no particle has moved more than half the
/// skin since then, no two particles have closed their gap by more than the skin, so the list
/// still holds every pair in contact (`|x_j - x_i| < r_i + r_j`). [`needs_rebuild`] checks
/// exactly that, as LAMMPS does with `neigh_modify check yes`: a rebuild is due when any
/// particle has moved more than `skin/2` (a strict inequality; a displacement that is not
/// finite counts as moved), when the number of particles or the domain changed, or before the
/// first build. Changed radii are not detected: build again after changing them. A code that
/// keeps its positions in its own structs asks through
/// [`needs_rebuild_iter`](VerletList::needs_rebuild_iter), without copying them.
///
/// A domain whose periodic lengths were rescaled (same `lo`, same periodicity, same bounds on
/// the non-periodic axes, other lengths on periodic axes: a stress-controlled box) does not
/// force a rebuild by itself; the displacement check then measures each particle from its
/// reference position carried along by the affine rescale, against a threshold reduced by
/// the box's shrinkage (see [`needs_rebuild`] for the criterion and its proof).
///
/// The list of the build before the last one stays available ([`previous`]), so per-pair
/// states can be moved to the new list with [`carry_over`](super::carry_over); a caller with
/// no state to carry frees it with [`release_previous`](VerletList::release_previous). The
/// lists keep their capacity between builds; the [`CellList`] search frees its own work
/// buffers after each search (it runs once in many steps), so a rebuild allocates those anew.
///
/// [`needs_rebuild`]: VerletList::needs_rebuild
/// [`previous`]: VerletList::previous
///
/// ```
/// use glam::DVec3;
/// use sinterdem::neighbour::{carry_over, Domain, VerletList};
///
/// let domain = Domain::unbounded();
/// let r = [1.0, 1.0];
/// let mut x = [DVec3::ZERO, DVec3::new(2.15, 0.0, 0.0)]; // 0.15 apart, skin 0.2
/// let mut list = VerletList::new(0.2)?;
/// assert!(list.update(&domain, &x, &r)?); // the first call builds
/// let mut states = vec![0u32; list.pairs().len()];
/// states[0] = 7; // the solver's state of pair (0, 1)
///
/// x[1].x -= 0.09; // less than half the skin: the list stays
/// assert!(!list.update(&domain, &x, &r)?);
/// x[1].x -= 0.02; // 0.11 from the build: rebuild, carry the states over
/// assert!(list.update(&domain, &x, &r)?);
/// let mut new_states = Vec::new();
/// carry_over(list.previous(), &states, list.pairs(), &mut new_states, 0)?;
/// assert_eq!(new_states, [7]);
/// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
/// ```
#[derive(Debug, Clone)]
pub struct VerletList<S = CellList> {
    search: S,
    pairs: PairList,
    previous: PairList,
    reference: Vec<DVec3>,
    domain: Option<Domain>,
    /// Largest radius of the last build, m.
    max_radius: f64,
    builds: u64,
}

impl VerletList<CellList> {
    /// A Verlet list built by a [`CellList`] with the given skin (m, finite and `>= 0`).
    ///
    /// # Errors
    /// [`NeighbourError::Parameter`] naming `skin`.
    pub fn new(skin: f64) -> Result<Self, NeighbourError> {
        Ok(Self::with_search(CellList::new(skin)?))
    }

    /// A list as a checkpoint recorded it: `pairs` of the last build, with its reference
    /// positions, domain, largest radius and build count. The previous list is left empty:
    /// only a rebuild reads it, and a rebuild fills it first.
    #[cfg(feature = "serde")]
    pub(crate) fn restored(
        skin: f64,
        pairs: PairList,
        reference: Vec<DVec3>,
        domain: Option<Domain>,
        max_radius: f64,
        builds: u64,
    ) -> Result<Self, NeighbourError> {
        Ok(Self {
            pairs,
            reference,
            domain,
            max_radius,
            builds,
            ..Self::new(skin)?
        })
    }

    /// The particles of the last build sorted by cell (see [`CellList::cell_order`]).
    #[must_use]
    pub fn cell_order(&self) -> &[u32] {
        self.search.cell_order()
    }
}

impl<S: NeighbourSearch> VerletList<S> {
    /// A Verlet list built by `search`, with its skin. Nothing is built yet.
    #[must_use]
    pub fn with_search(search: S) -> Self {
        Self {
            search,
            pairs: PairList::new(),
            previous: PairList::new(),
            reference: Vec::new(),
            domain: None,
            max_radius: 0.0,
            builds: 0,
        }
    }

    /// The skin in m.
    #[must_use]
    pub fn skin(&self) -> f64 {
        self.search.skin()
    }

    /// The search that builds the list.
    #[must_use]
    pub fn search(&self) -> &S {
        &self.search
    }

    /// The list of the last build (empty before the first).
    #[must_use]
    #[inline]
    pub fn pairs(&self) -> &PairList {
        &self.pairs
    }

    /// The list of the build before the last one (empty before the second build): the old
    /// side of a [`carry_over`](super::carry_over) right after a rebuild.
    #[must_use]
    #[inline]
    pub fn previous(&self) -> &PairList {
        &self.previous
    }

    /// Frees the list of the build before the last one ([`previous`](Self::previous) is
    /// empty afterwards), for a caller with no per-pair state to carry over: it then holds
    /// one pair list between builds instead of two. The next [`build`](Self::build)
    /// allocates its list anew; [`build_in_place`](Self::build_in_place) does not.
    pub fn release_previous(&mut self) {
        self.previous = PairList::new();
    }

    /// The positions of the last build (empty before the first), for a solver that fuses the
    /// displacement check into its own pass over the particles: in the domain of the build, a
    /// rebuild is due once `(x - x_ref).length_squared() > (skin/2)^2` for some particle.
    #[must_use]
    #[inline]
    pub fn reference_positions(&self) -> &[DVec3] {
        &self.reference
    }

    /// Largest radius of the last build, m (0 before the first).
    #[must_use]
    pub fn max_radius(&self) -> f64 {
        self.max_radius
    }

    /// Number of successful builds so far.
    #[must_use]
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The domain of the last build (`None` before the first).
    #[must_use]
    pub fn reference_domain(&self) -> Option<&Domain> {
        self.domain.as_ref()
    }

    /// True if the list must be rebuilt before it is used with `positions` in `domain`: some
    /// particle has moved more than half the skin since the last build, the particle count or
    /// the domain changed, or the list was never built. One pass over the positions; stops at
    /// the first particle that moved too far.
    ///
    /// ## A rescaled periodic box
    ///
    /// If `domain` differs from the domain of the build `D0` only in its periodic lengths
    /// (same `lo`, same periodic axes, same bounds on the other axes), the box is taken to
    /// have been rescaled affinely about `lo`, with the positions (as a stress-controlled box
    /// does), and the list is kept while every particle satisfies
    ///
    /// ```text
    /// |x_i - x~_i| <= h,   x~_i = lo + lambda (x0_i - lo),   lambda_a = L_a / L0_a (1 off-periodic),
    /// 2 h = min(lambda_min, 1) skin - max(0, 1 - lambda_min) 2 r_max,
    /// ```
    ///
    /// with `x0` the positions of the build, `r_max` its largest radius and `lambda_min` the
    /// smallest ratio of the lengths; a rebuild is due when some `|x_i - x~_i| > h` (or is
    /// not finite), or `h < 0`. For `lambda = 1` that is the fixed-box check.
    ///
    /// Proof that the list still holds every touching pair. Take a pair touching now through
    /// some image `m` (integer box counts per axis): `|d_m| < r_i + r_j` with
    /// `d_m = x_j - x_i + m L`. Its vector at the build, `d0_m = x0_j - x0_i + m L0`, carried
    /// by the rescale is `lambda d0_m = x~_j - x~_i + m L` (the map is linear about `lo` and
    /// scales `m L0` to `m L`, whatever `m`), so
    /// `d_m = lambda d0_m + (x_j - x~_j) - (x_i - x~_i)` and
    /// `lambda_min |d0_m| <= |lambda d0_m| <= |d_m| + 2h < r_i + r_j + 2h`.
    /// With `lambda_min >= 1`: `|d0_m| < r_i + r_j + skin`. With `lambda_min < 1`:
    /// `|d0_m| < (r_i + r_j + lambda_min skin - (1 - lambda_min) 2 r_max) / lambda_min
    /// <= r_i + r_j + skin` since `r_i + r_j <= 2 r_max`. Either way image `m` of the pair was
    /// within the cutoff at the build, so the build listed the pair, at image `m` when the
    /// build box was at least twice the cutoff (then the nearest image is the only one within
    /// it; in a smaller box the minimum-image caveat of the module applies as for a fixed
    /// box). No bound on `|m|` is needed, because the displacement is measured from the
    /// carried reference rather than the reference itself: measured from `x0`, a pair vector
    /// would change by up to `|dx_i| + |dx_j| + |m| |L - L0|`, a box length's change per image
    /// instead of the `(1 - lambda) 2 r_max` here. Round-off: the carried reference is
    /// computed, not exact, to a few ulps of `|x - lo|`, far below any skin in use.
    #[must_use]
    pub fn needs_rebuild(&self, domain: &Domain, positions: &[DVec3]) -> bool {
        self.needs_rebuild_iter(domain, positions.iter().copied())
    }

    /// [`needs_rebuild`](Self::needs_rebuild) for positions (m) read from the caller's own
    /// storage, without copying them into a slice: any iterator that knows its length, e.g.
    /// `grains.iter().map(|g| g.x)` over a `Vec` of particle structs, in the order of the
    /// build. Same criterion, same answer.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::neighbour::{Domain, VerletList};
    /// struct Grain { x: DVec3, r: f64 }
    /// let mut grains = vec![
    ///     Grain { x: DVec3::ZERO, r: 1.0 },
    ///     Grain { x: DVec3::new(2.15, 0.0, 0.0), r: 1.0 },
    /// ];
    /// let domain = Domain::unbounded();
    /// let mut list = VerletList::new(0.2)?;
    /// // Building needs slices (once per rebuild); the check every step does not.
    /// let (x, r): (Vec<DVec3>, Vec<f64>) = grains.iter().map(|g| (g.x, g.r)).unzip();
    /// list.build(&domain, &x, &r)?;
    /// grains[1].x.x -= 0.09;
    /// assert!(!list.needs_rebuild_iter(&domain, grains.iter().map(|g| g.x)));
    /// grains[1].x.x -= 0.02;
    /// assert!(list.needs_rebuild_iter(&domain, grains.iter().map(|g| g.x)));
    /// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
    /// ```
    #[must_use]
    pub fn needs_rebuild_iter<I>(&self, domain: &Domain, positions: I) -> bool
    where
        I: IntoIterator<Item = DVec3>,
        I::IntoIter: ExactSizeIterator,
    {
        let positions = positions.into_iter();
        let Some(built) = self.domain.as_ref() else {
            return true;
        };
        if positions.len() != self.reference.len() {
            return true;
        }
        let skin = self.search.skin();
        if built == domain {
            return self.moved_more_than(positions, 0.5 * skin, |x0| x0);
        }
        let Some(lambda) = rescale(built, domain) else {
            return true;
        };
        let l = lambda.min_element();
        let h = 0.5 * (l.min(1.0) * skin - (1.0 - l).max(0.0) * 2.0 * self.max_radius);
        if h.partial_cmp(&0.0).is_none_or(|o| o.is_lt()) {
            return true;
        }
        // `lo` on the periodic axes, 0 on the others (whose bounds may be infinite and whose
        // lambda is 1, so the carried reference is `x0` there exactly).
        let periodic = domain.periodic();
        let lo = DVec3::from_array(core::array::from_fn(|a| {
            if periodic[a] { domain.lo()[a] } else { 0.0 }
        }));
        self.moved_more_than(positions, h, |x0| lo + lambda * (x0 - lo))
    }

    /// True if some `|x - carried(x0)| > h` or is not finite.
    #[inline]
    fn moved_more_than(
        &self,
        positions: impl Iterator<Item = DVec3>,
        h: f64,
        carried: impl Fn(DVec3) -> DVec3,
    ) -> bool {
        positions
            .zip(&self.reference)
            .any(|(x, &x0)| moved_beyond(x - carried(x0), h))
    }

    /// Where [`needs_rebuild`](Self::needs_rebuild) for `n` positions in `domain` is the plain
    /// test of each particle's displacement from its [`reference_positions`](Self::reference_positions)
    /// against one distance: that distance (m, half the skin). `None` before the first build,
    /// for another number of particles and for a domain other than the build's (then the
    /// reference is carried by the rescale): ask `needs_rebuild`. For a caller that checks
    /// the displacements in a pass over the positions it makes anyway ([`moved_beyond`]).
    pub(crate) fn rebuild_distance(&self, domain: &Domain, n: usize) -> Option<f64> {
        (self.domain.as_ref() == Some(domain) && n == self.reference.len()).then(|| 0.5 * self.search.skin())
    }

    /// Rebuilds the list now and records `positions` as the reference of the displacement
    /// check. The list it replaces becomes [`previous`](Self::previous).
    ///
    /// # Errors
    /// As [`NeighbourSearch::search`]. The current list and reference stay as they were then,
    /// and [`previous`](Self::previous) is emptied.
    pub fn build(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
    ) -> Result<(), NeighbourError> {
        self.search.search(domain, positions, radii, &mut self.previous)?;
        core::mem::swap(&mut self.pairs, &mut self.previous);
        self.built(domain, positions, radii);
        Ok(())
    }

    /// [`build`](Self::build) for a caller with no per-pair state to carry over: the new list
    /// is made in the place of the one it replaces, in that list's memory, and the previous
    /// list is freed ([`release_previous`](Self::release_previous)), so that one pair list is
    /// held during the build and after it instead of two.
    ///
    /// # Errors
    /// As [`NeighbourSearch::search`]. The list is empty then (it was being rebuilt), the
    /// reference as it was.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::neighbour::{Domain, VerletList};
    /// let (domain, r) = (Domain::unbounded(), [1.0, 1.0]);
    /// let mut list = VerletList::new(0.2)?;
    /// list.build_in_place(&domain, &[DVec3::ZERO, DVec3::new(2.15, 0.0, 0.0)], &r)?;
    /// list.build_in_place(&domain, &[DVec3::ZERO, DVec3::new(2.04, 0.0, 0.0)], &r)?;
    /// assert_eq!((list.pairs().len(), list.previous().len(), list.builds()), (1, 0, 2));
    /// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
    /// ```
    pub fn build_in_place(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
    ) -> Result<(), NeighbourError> {
        self.release_previous();
        self.search.search(domain, positions, radii, &mut self.pairs)?;
        self.built(domain, positions, radii);
        Ok(())
    }

    /// Records a build from `positions` in `domain` with `radii`.
    fn built(&mut self, domain: &Domain, positions: &[DVec3], radii: &[f64]) {
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.domain = Some(*domain);
        self.max_radius = radii.iter().copied().fold(0.0, f64::max);
        self.builds += 1;
    }

    /// Rebuilds the list if [`needs_rebuild`](Self::needs_rebuild); returns whether it did.
    ///
    /// # Errors
    /// As [`VerletList::build`].
    pub fn update(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
    ) -> Result<bool, NeighbourError> {
        if self.needs_rebuild(domain, positions) {
            self.build(domain, positions, radii)?;
            Ok(true)
        } else {
            Ok(false)
        }
    }
}

/// The per-axis length ratios `L / L0` if `new` is `old` with rescaled periodic lengths: the
/// same `lo`, the same periodic axes and the same `hi` on the non-periodic ones (1 there).
fn rescale(old: &Domain, new: &Domain) -> Option<DVec3> {
    if old.lo() != new.lo() || old.periodic() != new.periodic() {
        return None;
    }
    let mut lambda = DVec3::ONE;
    for a in 0..3 {
        if old.periodic()[a] {
            let r = new.period()[a] / old.period()[a];
            if !(r.is_finite() && r > 0.0) {
                return None;
            }
            lambda[a] = r;
        } else if old.hi()[a] != new.hi()[a] {
            return None;
        }
    }
    Some(lambda)
}

/// The displacement test of [`VerletList::needs_rebuild`]: whether a particle moved by `d` (m)
/// from its reference is past `h` (m), or its displacement is not finite.
#[inline]
pub(crate) fn moved_beyond(d: DVec3, h: f64) -> bool {
    d.length_squared().partial_cmp(&(h * h)).is_none_or(|o| o.is_gt())
}
