//! The pair list (contiguous arrays sorted by `(i, j)`) and the merge of per-pair states.

use super::{Image, MAX_PARTICLES, NeighbourError};
use core::ops::Range;

/// One listed pair: particles `i < j` and the image of `j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pair {
    /// First particle, the smaller index.
    pub i: u32,
    /// Second particle, the larger index.
    pub j: u32,
    /// The image of `j` to take: add [`Domain::shift`](super::Domain::shift) of it to `x_j`.
    pub image: Image,
}

/// Candidate pairs sorted by `(i, j)`, as flat arrays and in CSR form.
///
/// Pair `k` is `(first(k), j()[k])` with image `images()[k]`. The pairs of particle `i` (its
/// neighbours `j > i`, ascending) are the entries `offsets()[i]..offsets()[i + 1]`, so a pair
/// loop may run over `k` (one state per pair, in a solver's contact arrays) or over `i` (to
/// accumulate the force on `i` without write conflicts). The first particle of a pair is not
/// stored per pair (the offsets give it): [`iter`](Self::iter) yields whole pairs in order,
/// [`first`](Self::first) finds it for one `k`. Per-pair data indexed by `k` can be moved to a
/// rebuilt list with [`carry_over`].
///
/// Clearing or rebuilding keeps the capacity of all arrays.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PairList {
    j: Vec<u32>,
    images: Vec<Image>,
    /// `n + 1` entries, or none while the list was never built.
    offsets: Vec<u32>,
}

impl PairList {
    /// An empty list for no particles.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A list of the given pairs among `count` particles, sorted by `(i, j)`.
    ///
    /// # Errors
    /// [`NeighbourError::InvalidPair`] for a pair not `i < j < count` or one given twice,
    /// [`NeighbourError::TooManyParticles`] or [`NeighbourError::TooManyPairs`] past the `u32`
    /// index range.
    ///
    /// ```
    /// use sinterdem::neighbour::{Image, Pair, PairList};
    /// let p = |i, j| Pair { i, j, image: Image::ZERO };
    /// let list = PairList::from_pairs(4, &[p(1, 3), p(0, 2), p(0, 1)])?;
    /// assert_eq!(list.j(), &[1, 2, 3]);
    /// assert_eq!(list.first(2), 1);
    /// assert_eq!(list.iter().map(|p| p.i).collect::<Vec<_>>(), [0, 0, 1]);
    /// assert_eq!(list.offsets(), &[0, 2, 3, 3, 3]);
    /// assert_eq!(list.neighbours(0), &[1, 2]);
    /// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
    /// ```
    pub fn from_pairs(count: usize, pairs: &[Pair]) -> Result<Self, NeighbourError> {
        if count > MAX_PARTICLES {
            return Err(NeighbourError::TooManyParticles {
                count,
                max: MAX_PARTICLES,
            });
        }
        let mut sorted = pairs.to_vec();
        sorted.sort_unstable_by_key(|p| (p.i, p.j));
        for (k, p) in sorted.iter().enumerate() {
            let repeated = k > 0 && (sorted[k - 1].i, sorted[k - 1].j) == (p.i, p.j);
            if p.i >= p.j || p.j as usize >= count || repeated {
                return Err(NeighbourError::InvalidPair {
                    i: p.i,
                    j: p.j,
                    count,
                });
            }
        }
        let mut list = Self::new();
        list.begin(count);
        let mut next = 0;
        for i in 0..count {
            while next < sorted.len() && sorted[next].i as usize == i {
                list.push(sorted[next].i, sorted[next].j, sorted[next].image);
                next += 1;
            }
            list.end_particle()?;
        }
        Ok(list)
    }

    /// Number of pairs.
    #[must_use]
    #[inline]
    pub fn len(&self) -> usize {
        self.j.len()
    }

    /// True if no pair is listed.
    #[must_use]
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.j.is_empty()
    }

    /// Number of particles the list was built for.
    #[must_use]
    #[inline]
    pub fn particle_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// The first particle `i` of pair `k`: the particle whose range of the
    /// [`offsets`](Self::offsets) holds `k` (a binary search over them; a loop over all pairs
    /// takes them from [`iter`](Self::iter) or walks the offsets instead).
    ///
    /// # Panics
    /// If `k >= len()`.
    #[must_use]
    #[inline]
    pub fn first(&self, k: usize) -> u32 {
        assert!(k < self.len(), "pair {k} of a list of {}", self.len());
        // The last particle whose first pair is at or before `k`: the one whose range holds it
        // (particles without pairs before it have the same offset and come earlier).
        (self.offsets.partition_point(|&o| o as usize <= k) - 1) as u32
    }

    /// The second particle `j > i` of every pair.
    #[must_use]
    #[inline]
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// The image of `j` for every pair.
    #[must_use]
    #[inline]
    pub fn images(&self) -> &[Image] {
        &self.images
    }

    /// CSR offsets, `particle_count() + 1` entries (none before the first build): the pairs of
    /// particle `i` are `offsets()[i]..offsets()[i + 1]`.
    #[must_use]
    #[inline]
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// The index range of the pairs of particle `i` (empty past the particle count).
    #[must_use]
    #[inline]
    pub fn range(&self, i: usize) -> Range<usize> {
        match (self.offsets.get(i), self.offsets.get(i + 1)) {
            (Some(&a), Some(&b)) => a as usize..b as usize,
            _ => 0..0,
        }
    }

    /// The neighbours `j > i` of particle `i`, ascending.
    #[must_use]
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.j[self.range(i)]
    }

    /// The index `k` of pair `(i, j)`, if listed (a binary search among the neighbours of `i`).
    #[must_use]
    pub fn find(&self, i: u32, j: u32) -> Option<usize> {
        let range = self.range(i as usize);
        let start = range.start;
        self.j[range].binary_search(&j).ok().map(|k| start + k)
    }

    /// Pair `k`.
    ///
    /// # Panics
    /// If `k >= len()`.
    #[must_use]
    #[inline]
    pub fn get(&self, k: usize) -> Pair {
        Pair {
            i: self.first(k),
            j: self.j[k],
            image: self.images[k],
        }
    }

    /// All pairs in order, the first particle of each taken from the offsets on the way.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Pair> + '_ {
        Pairs {
            list: self,
            k: 0,
            i: 0,
        }
    }

    /// Removes every pair and the particle count, keeping the capacity.
    pub fn clear(&mut self) {
        self.j.clear();
        self.images.clear();
        self.offsets.clear();
    }

    /// Starts a list for `count` particles built in two passes over the same pairs: first
    /// [`count`](Self::count) for each pair, then [`end_counting`](Self::end_counting), then
    /// [`place`](Self::place) for each pair again (each `i < j < count`, each pair once, in
    /// any order, the same pairs as counted), then [`end_placing`](Self::end_placing). No
    /// buffer of the pairs is needed besides the list itself.
    pub(crate) fn begin_counting(&mut self, count: usize) {
        self.clear();
        self.offsets.resize(count + 1, 0);
    }

    /// Counts one pair of particle `i` (first pass).
    #[inline(always)]
    pub(crate) fn count(&mut self, i: u32) {
        self.offsets[i as usize + 1] += 1;
    }

    /// Ends the first pass: the offsets, the list's storage, and `cursor` (scratch) set for
    /// the second.
    pub(crate) fn end_counting(&mut self, cursor: &mut Vec<u32>) -> Result<(), NeighbourError> {
        let max = u32::MAX as usize;
        let count = self.offsets.len() - 1;
        let mut total = 0usize;
        for i in 0..count {
            total += self.offsets[i + 1] as usize;
            if total > max {
                self.clear();
                return Err(NeighbourError::TooManyPairs { max });
            }
            self.offsets[i + 1] = total as u32;
        }
        cursor.clear();
        cursor.extend_from_slice(&self.offsets[..count]);
        self.j.resize(total, 0);
        self.images.resize(total, Image::ZERO);
        Ok(())
    }

    /// Puts pair `(i, j)` in its place (second pass).
    #[inline(always)]
    pub(crate) fn place(&mut self, cursor: &mut [u32], i: u32, j: u32, image: Image) {
        let slot = &mut cursor[i as usize];
        self.j[*slot as usize] = j;
        self.images[*slot as usize] = image;
        *slot += 1;
    }

    /// Ends the second pass: each particle's neighbours sorted by `j`.
    pub(crate) fn end_placing(&mut self) {
        let count = self.offsets.len() - 1;
        let mut long = Vec::new();
        for i in 0..count {
            let range = self.range(i);
            sort_by_j(
                &mut self.j[range.clone()],
                &mut self.images[range.clone()],
                &mut long,
            );
        }
    }

    /// Starts a list for `count` particles: the builder then pushes the pairs of particle 0,
    /// calls [`end_particle`](Self::end_particle), and so on for every particle in order.
    pub(crate) fn begin(&mut self, count: usize) {
        self.clear();
        self.offsets.reserve(count + 1);
        self.offsets.push(0);
    }

    /// Appends pair `(i, j)` of the current particle `i`; `j` ascending within each `i`.
    #[inline]
    pub(crate) fn push(&mut self, i: u32, j: u32, image: Image) {
        debug_assert_eq!(i as usize + 1, self.offsets.len(), "pairs pushed out of order");
        self.j.push(j);
        self.images.push(image);
    }

    /// Closes the pairs of the current particle.
    #[inline]
    pub(crate) fn end_particle(&mut self) -> Result<(), NeighbourError> {
        let max = u32::MAX as usize;
        if self.j.len() > max {
            self.clear();
            return Err(NeighbourError::TooManyPairs { max });
        }
        self.offsets.push(self.j.len() as u32);
        Ok(())
    }
}

/// Moves per-pair states from an old pair list to a new one: for each pair of `new_pairs`,
/// the state it had in `old_pairs` if it was listed there, `default` otherwise. Returns the
/// number of states carried over.
///
/// Pairs are matched by `(i, j)` alone, not by their image, so a contact keeps its state when
/// the caller wraps a particle across a periodic boundary between two lists. Both lists are
/// sorted by `(i, j)`, so this is one linear merge; `new_states` is cleared and refilled,
/// keeping its capacity. Whether a carried state is still wanted (a contact that separated)
/// is for the caller to decide.
///
/// # Errors
/// [`NeighbourError::StateCountMismatch`] if `old_states` does not hold one state per pair of
/// `old_pairs`; `new_states` is left untouched then.
///
/// ```
/// use sinterdem::neighbour::{carry_over, Image, Pair, PairList};
/// let p = |i, j| Pair { i, j, image: Image::ZERO };
/// let old = PairList::from_pairs(4, &[p(0, 1), p(1, 2), p(2, 3)])?;
/// let new = PairList::from_pairs(4, &[p(0, 3), p(1, 2), p(2, 3)])?;
/// let mut states = Vec::new();
/// let kept = carry_over(&old, &[10.0, 12.0, 23.0], &new, &mut states, 0.0)?;
/// assert_eq!(kept, 2);
/// assert_eq!(states, [0.0, 12.0, 23.0]);
/// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
/// ```
pub fn carry_over<S: Copy>(
    old_pairs: &PairList,
    old_states: &[S],
    new_pairs: &PairList,
    new_states: &mut Vec<S>,
    default: S,
) -> Result<usize, NeighbourError> {
    if old_states.len() != old_pairs.len() {
        return Err(NeighbourError::StateCountMismatch {
            states: old_states.len(),
            pairs: old_pairs.len(),
        });
    }
    new_states.clear();
    new_states.reserve(new_pairs.len());
    let mut kept = 0;
    // Particle by particle: the old pairs of `i` are a sorted range, merged with the new.
    for i in 0..new_pairs.particle_count() {
        let old = old_pairs.range(i);
        let (oj, start) = (&old_pairs.j()[old.clone()], old.start);
        let mut o = 0;
        for &j in new_pairs.neighbours(i) {
            while o < oj.len() && oj[o] < j {
                o += 1;
            }
            if o < oj.len() && oj[o] == j {
                new_states.push(old_states[start + o]);
                kept += 1;
                o += 1;
            } else {
                new_states.push(default);
            }
        }
    }
    Ok(kept)
}

/// The pairs of a [`PairList`] in order ([`PairList::iter`]): `i` advanced along the offsets.
struct Pairs<'a> {
    list: &'a PairList,
    /// The next pair.
    k: usize,
    /// A particle at or before the next pair's first particle.
    i: usize,
}

impl Iterator for Pairs<'_> {
    type Item = Pair;

    #[inline]
    fn next(&mut self) -> Option<Pair> {
        let k = self.k;
        if k >= self.list.len() {
            return None;
        }
        let offsets = &self.list.offsets;
        while offsets[self.i + 1] as usize <= k {
            self.i += 1;
        }
        self.k += 1;
        Some(Pair {
            i: self.i as u32,
            j: self.list.j[k],
            image: self.list.images[k],
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.list.len() - self.k;
        (left, Some(left))
    }
}

impl ExactSizeIterator for Pairs<'_> {}

/// Sorts one particle's neighbours `j` (distinct) ascending, their images along: an insertion
/// sort for the few neighbours of a packing, a sort through `long` (scratch) beyond 32.
fn sort_by_j(j: &mut [u32], images: &mut [Image], long: &mut Vec<(u32, Image)>) {
    if j.len() > 32 {
        long.clear();
        long.extend(j.iter().copied().zip(images.iter().copied()));
        long.sort_unstable_by_key(|&(jj, _)| jj);
        for ((jj, im), &(a, b)) in j.iter_mut().zip(images.iter_mut()).zip(long.iter()) {
            (*jj, *im) = (a, b);
        }
        return;
    }
    for a in 1..j.len() {
        let (key, image) = (j[a], images[a]);
        let mut b = a;
        while b > 0 && j[b - 1] > key {
            j[b] = j[b - 1];
            images[b] = images[b - 1];
            b -= 1;
        }
        j[b] = key;
        images[b] = image;
    }
}
