//! The per-particle passes of a step and the force loop, split into fixed-size chunks that
//! run on rayon with the `parallel` feature. Every pass is elementwise, or sums per particle
//! in one fixed order, so the result is the same whatever the number of threads.

use crate::integrate::Integrator;
use crate::ledger::{self, Part};
use crate::neighbour::{Image, PairList};
use glam::DVec3;

/// Particles per work unit of the per-particle passes: the force loop's blocks, small enough
/// that two threads share a 10k packing evenly.
const PARTICLE_CHUNK: usize = super::CHUNK;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// The chunks of `s`, on rayon with the `parallel` feature (the same iterator chain then runs
/// either way: `zip`, `enumerate` and `for_each` have the same names on both).
#[cfg(feature = "parallel")]
#[inline]
fn chunks<T: Sync>(s: &[T]) -> rayon::slice::Chunks<'_, T> {
    s.par_chunks(PARTICLE_CHUNK)
}
/// The chunks of `s`, on rayon with the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
fn chunks<T>(s: &[T]) -> core::slice::Chunks<'_, T> {
    s.chunks(PARTICLE_CHUNK)
}

/// The mutable chunks of `s`, on rayon with the `parallel` feature.
#[cfg(feature = "parallel")]
#[inline]
fn chunks_mut<T: Send>(s: &mut [T]) -> rayon::slice::ChunksMut<'_, T> {
    s.par_chunks_mut(PARTICLE_CHUNK)
}
/// The mutable chunks of `s`, on rayon with the `parallel` feature.
#[cfg(not(feature = "parallel"))]
#[inline]
fn chunks_mut<T>(s: &mut [T]) -> core::slice::ChunksMut<'_, T> {
    s.chunks_mut(PARTICLE_CHUNK)
}

/// The books' per-particle inputs of one evaluation ([`crate::ledger`]): its part of the step,
/// and the dashpot and driving forces on the particles, `None` where no contact has them.
pub(crate) struct KickInputs<'a> {
    /// The part of the step the evaluation's force kicks.
    pub part: Part,
    /// The dashpot forces on the particles.
    pub damping: Option<&'a [DVec3]>,
    /// The driving forces on the particles.
    pub driving: Option<&'a [DVec3]>,
}

impl KickInputs<'_> {
    /// The books' particle terms over the particles `r`: the dashpots' excess and the driving
    /// forces' power ([`ledger::dashpot_excess`], [`ledger::force_power`]).
    fn terms(
        &self,
        dt: f64,
        r: core::ops::Range<usize>,
        (v_force, v, f, inv_mass): (&[DVec3], &[DVec3], &[DVec3], &[f64]),
    ) -> (f64, f64) {
        let excess = self.damping.map_or(0.0, |d| {
            ledger::dashpot_excess(self.part, dt, &d[r.clone()], v_force, v, f, inv_mass)
        });
        let driving = self
            .driving
            .map_or(0.0, |g| ledger::force_power(self.part, dt, &g[r], v, f, inv_mass));
        (excess, driving)
    }
}

/// Per-chunk results summed in chunk order, whatever the number of threads.
fn sum_in_order(terms: impl IntoIterator<Item = (f64, f64)>) -> (f64, f64) {
    terms
        .into_iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y))
}

/// [`Integrator::begin_step`] over the arrays, chunk by chunk, each chunk first taking the
/// books' terms of the evaluation that starts the step (from the velocities before the kick);
/// returns those terms (dashpot excess, driving power; W).
#[allow(clippy::too_many_arguments)]
pub(crate) fn begin_step(
    integrator: Integrator,
    dt: f64,
    x: &mut [DVec3],
    v: &mut [DVec3],
    f: &[DVec3],
    inv_mass: &[f64],
    v_force: &mut [DVec3],
    books: &KickInputs<'_>,
) -> (f64, f64) {
    let terms: Vec<(f64, f64)> = chunks_mut(x)
        .zip(chunks_mut(v))
        .zip(chunks(f))
        .zip(chunks(inv_mass))
        .zip(chunks_mut(v_force))
        .enumerate()
        .map(|(c, ((((x, v), f), m), vf))| {
            let r = c * PARTICLE_CHUNK..c * PARTICLE_CHUNK + x.len();
            let terms = books.terms(dt, r, (vf, v, f, m));
            integrator.begin_step(dt, x, v, f, m, vf);
            terms
        })
        .collect();
    sum_in_order(terms)
}

/// [`Integrator::end_step`] over the arrays, chunk by chunk, each chunk then taking the
/// books' terms of the evaluation that ends the step (from the velocities after the kick);
/// returns those terms (dashpot excess, driving power; W).
pub(crate) fn end_step(
    integrator: Integrator,
    dt: f64,
    (v, v_force): (&mut [DVec3], &[DVec3]),
    f: &[DVec3],
    inv_mass: &[f64],
    books: &KickInputs<'_>,
) -> (f64, f64) {
    let terms: Vec<(f64, f64)> = chunks_mut(v)
        .zip(chunks(v_force))
        .zip(chunks(f))
        .zip(chunks(inv_mass))
        .enumerate()
        .map(|(c, (((v, vf), f), m))| {
            integrator.end_step(dt, v, f, m);
            let r = c * PARTICLE_CHUNK..c * PARTICLE_CHUNK + v.len();
            books.terms(dt, r, (vf, v, f, m))
        })
        .collect();
    sum_in_order(terms)
}

/// [`end_step`] of one step, then [`Integrator::begin_step`] of the next with the same step
/// `dt`, chunk by chunk: one pass over the arrays for the two, each chunk still in cache for
/// the second. Returns the closing step's terms, as [`end_step`] (the opening's are not
/// taken, so the caller must have none: no books), and, given the neighbour list's reference
/// positions and rebuild distance ([`VerletList::rebuild_distance`](crate::neighbour::VerletList)),
/// whether some particle moved beyond it in the drift.
pub(crate) fn end_and_begin_step(
    integrator: Integrator,
    dt: f64,
    (x, v, v_force): (&mut [DVec3], &mut [DVec3], &mut [DVec3]),
    (f, inv_mass): (&[DVec3], &[f64]),
    books: &KickInputs<'_>,
    check: Option<(&[DVec3], f64)>,
) -> ((f64, f64), Option<bool>) {
    let (reference, h) = check.unwrap_or((&[], 0.0));
    let passes: Vec<((f64, f64), bool)> = chunks_mut(x)
        .zip(chunks_mut(v))
        .zip(chunks_mut(v_force))
        .zip(chunks(f))
        .zip(chunks(inv_mass))
        .enumerate()
        .map(|(c, ((((x, v), vf), f), m))| {
            integrator.end_step(dt, v, f, m);
            let r = c * PARTICLE_CHUNK..c * PARTICLE_CHUNK + v.len();
            let terms = books.terms(dt, r.clone(), (vf, v, f, m));
            integrator.begin_step(dt, x, v, f, m, vf);
            let moved = check.is_some()
                && x.iter()
                    .zip(&reference[r])
                    .any(|(&x, &x0)| crate::neighbour::moved_beyond(x - x0, h));
            (terms, moved)
        })
        .collect();
    let moved = passes.iter().any(|p| p.1);
    (sum_in_order(passes.iter().map(|p| p.0)), check.map(|_| moved))
}

/// What a contact puts into the per-particle sums, as the force pass keeps it for a pair
/// crossing blocks: built from the pair's unit normal `n` (from `i` to `j`) and the scalar
/// total, dashpot and driving parts of its force ([`crate::law::ContactForce`]). The force on
/// `j` is `total n`, its dashpot part `damping n`, its driving part `-driving n`; each
/// representation keeps only the parts its sums take, so that a pass without them neither
/// stores nor sums them.
pub(crate) trait PairSum: Copy + Default + Send + Sync {
    /// Whether the pass keeps the books' contact sums (the pair's dissipation, stored energy,
    /// virials) and the per-particle dashpot forces: [`SolverParams::energy_books`](super::SolverParams::energy_books).
    const BOOKS: bool;

    /// The pair's contribution from its unit normal and force parts.
    fn new(normal: DVec3, total: f64, damping: f64, driving: f64) -> Self;

    /// The force on `j`: the total, its dashpot part and its driving part, `None` for a part
    /// not kept or zero (it adds nothing then: only the sign of a zero sum could tell).
    fn on_j(&self) -> (DVec3, Option<DVec3>, Option<DVec3>);

    /// The crossing pairs' buffer of this representation in `values` (emptied and retyped
    /// if it held another).
    fn buffer(values: &mut Values) -> &mut Vec<Self>;

    /// Adds this pair's force on one of its particles to `acc` (total, dashpot, driving
    /// sums): to `j`'s with `into_j`, subtracted from `i`'s without.
    #[inline(always)]
    fn add_to(&self, acc: &mut [DVec3; 3], into_j: bool) {
        let (f, d, g) = self.on_j();
        if into_j {
            acc[0] += f
        } else {
            acc[0] -= f
        }
        if let Some(d) = d {
            if into_j { acc[1] += d } else { acc[1] -= d }
        }
        if let Some(g) = g {
            if into_j { acc[2] += g } else { acc[2] -= g }
        }
    }
}

/// Every part of the force: for laws with a driving force, with the books (48 bytes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PairForce {
    /// The unit normal from `i` to `j`.
    pub normal: DVec3,
    /// The total normal force, N (compression positive).
    pub total: f64,
    /// Its dashpot part, N.
    pub damping: f64,
    /// Its driving part, N.
    pub driving: f64,
}

/// The total and the dashpot part: for laws without a driving force, with the books (40
/// bytes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct DampedForce {
    /// The unit normal from `i` to `j`.
    pub normal: DVec3,
    /// The total normal force, N (compression positive).
    pub total: f64,
    /// Its dashpot part, N.
    pub damping: f64,
}

/// The total force on `j`, `total n`, alone: without the books (24 bytes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct TotalForce(pub DVec3);

/// The crossing pairs' forces of the last evaluation, in the representation of the pass
/// that made it.
#[derive(Debug, Clone, Default)]
pub(crate) enum Values {
    /// No pass yet.
    #[default]
    Empty,
    /// [`PairForce`]s.
    Full(Vec<PairForce>),
    /// [`DampedForce`]s.
    Damped(Vec<DampedForce>),
    /// [`TotalForce`]s.
    Total(Vec<TotalForce>),
}

/// [`PairSum::buffer`]: the variant `$v` of `values`, made so if it is another.
macro_rules! buffer_of {
    ($values:expr, $v:ident) => {{
        if !matches!($values, Values::$v(_)) {
            *$values = Values::$v(Vec::new());
        }
        match $values {
            Values::$v(b) => b,
            // Made that variant just above.
            _ => unreachable!("the buffer was just given this representation"),
        }
    }};
}

impl PairSum for PairForce {
    const BOOKS: bool = true;

    #[inline(always)]
    fn new(normal: DVec3, total: f64, damping: f64, driving: f64) -> Self {
        Self {
            normal,
            total,
            damping,
            driving,
        }
    }

    #[inline(always)]
    fn on_j(&self) -> (DVec3, Option<DVec3>, Option<DVec3>) {
        (
            self.total * self.normal,
            (self.damping != 0.0).then(|| self.damping * self.normal),
            (self.driving != 0.0).then(|| -self.driving * self.normal),
        )
    }

    fn buffer(values: &mut Values) -> &mut Vec<Self> {
        buffer_of!(values, Full)
    }
}

impl PairSum for DampedForce {
    const BOOKS: bool = true;

    #[inline(always)]
    fn new(normal: DVec3, total: f64, damping: f64, driving: f64) -> Self {
        debug_assert_eq!(driving, 0.0, "a law without driving force returned one");
        Self {
            normal,
            total,
            damping,
        }
    }

    #[inline(always)]
    fn on_j(&self) -> (DVec3, Option<DVec3>, Option<DVec3>) {
        (
            self.total * self.normal,
            (self.damping != 0.0).then(|| self.damping * self.normal),
            None,
        )
    }

    fn buffer(values: &mut Values) -> &mut Vec<Self> {
        buffer_of!(values, Damped)
    }
}

impl PairSum for TotalForce {
    const BOOKS: bool = false;

    #[inline(always)]
    fn new(normal: DVec3, total: f64, _damping: f64, _driving: f64) -> Self {
        Self(total * normal)
    }

    #[inline(always)]
    fn on_j(&self) -> (DVec3, Option<DVec3>, Option<DVec3>) {
        (self.0, None, None)
    }

    fn buffer(values: &mut Values) -> &mut Vec<Self> {
        buffer_of!(values, Total)
    }
}

/// A pair that failed: its index in the pair list, its kinematics and the symptom.
pub(crate) type PairFailure = (usize, crate::geometry::Kinematics, crate::stability::Symptom);

/// The result of one block of the force pass: its contact statistics (the block's pairs
/// crossing to a later block first, then its own, each in pair order) and its first failure.
pub(crate) type BlockResult = (super::ContactStats, Option<PairFailure>);

/// One pair's evaluation, as the force pass calls it.
pub(crate) trait PairEval: Sync {
    /// The per-pair state.
    type State: Send;
    /// What the evaluation reads of a pair's first particle, read once for all its pairs.
    type First: Copy;
    /// What a contact puts into the sums.
    type Force: PairSum;

    /// What [`pair`](Self::pair) reads of particle `a` as the first of a pair.
    fn first(&self, a: usize) -> Self::First;

    /// The same evaluation, its per-particle arrays cut to one length, taken once per block:
    /// a loop through it tests a particle index against that length once, not once per
    /// array.
    fn local(&self) -> Self
    where
        Self: Sized;

    /// Evaluates the listed pair `(a, b)` (`first` read of `a`) with `image` and its
    /// `state`, adding it to `stats`: `Ok(None)` when the spheres do not touch (the state is
    /// then reset), `Ok(Some)` for a contact, `Err` for a blow-up.
    fn pair(
        &self,
        first: &Self::First,
        b: usize,
        image: Image,
        state: &mut Self::State,
        stats: &mut super::ContactStats,
    ) -> Result<Option<Self::Force>, (crate::geometry::Kinematics, crate::stability::Symptom)>;
}

/// The pair list split into fixed blocks of [`block_size`] particles for the force
/// pass, rebuilt with the list ([`Blocks::index`]).
///
/// A pair whose `j` lies in a later block than its `i` ("crossing") is evaluated first, its
/// force ([`PairSum`]) kept in `values`; every other pair is evaluated in its block's walk,
/// which adds its force to both particles at once. The neighbours of a particle ascend, so
/// its crossing pairs are the end of its range of the list. `incoming` lists, per particle,
/// the crossing pairs that end on it.
#[derive(Debug, Clone, Default)]
pub(crate) struct Blocks {
    /// The crossing pairs' indices in the list, block after block, in pair order (their
    /// slots).
    crossing: Vec<u32>,
    /// Per block `b`, its crossing pairs are the slots `start[b]..start[b + 1]`.
    start: Vec<u32>,
    /// Per particle `p`, `incoming[in_offsets[p]..in_offsets[p + 1]]` are the slots of the
    /// crossing pairs with `j = p`, ascending.
    in_offsets: Vec<u32>,
    incoming: Vec<u32>,
    /// The crossing pairs' forces of the last evaluation, by slot.
    values: Values,
    /// Particles per block ([`block_size`]).
    size: usize,
}

/// Particles per block of the force pass for `n` particles: [`CHUNK`](super::CHUNK), and four
/// times that from 64 blocks on. Larger blocks have fewer crossing pairs (whose forces are
/// stored and read back: at 100k particles 20 % of the listed pairs cross blocks of 1024, and
/// a run streams 0.6 fewer cache lines per particle-step past a 2 MiB cache with blocks of
/// 4096); small packings keep enough blocks to share between threads. The block size depends
/// on `n` only, never on the thread count, and the forces do not depend on it at all (each
/// particle's sum takes its pairs in list order whatever the partition).
pub(crate) fn block_size(n: usize) -> usize {
    if n >= 64 * super::CHUNK {
        4 * super::CHUNK
    } else {
        super::CHUNK
    }
}

/// `(start, end)` of block `b` of blocks of `size` of `n` particles.
#[inline]
fn block(b: usize, n: usize, size: usize) -> (usize, usize) {
    let s = b * size;
    (s, (s + size).min(n))
}

/// The first crossing pair of particle `i` of a block ending at particle `e`: its pairs from
/// there on have `j >= e` (its neighbours ascend).
#[inline]
fn crossing_from(offsets: &[u32], j: &[u32], i: usize, e: usize) -> usize {
    let r = offsets[i] as usize..offsets[i + 1] as usize;
    r.start + j[r].partition_point(|&jj| (jj as usize) < e)
}

impl Blocks {
    /// Indexes `pairs` (among `n` particles) into blocks. Keeps the buffers' capacity.
    pub(crate) fn index(&mut self, n: usize, pairs: &PairList) {
        self.index_sized(n, pairs, block_size(n));
    }

    /// [`index`](Self::index) into blocks of `size` particles.
    fn index_sized(&mut self, n: usize, pairs: &PairList, size: usize) {
        let (offsets, j) = (pairs.offsets(), pairs.j());
        self.crossing.clear();
        self.start.clear();
        self.size = size;
        for b in 0..n.div_ceil(self.size) {
            let (s, e) = block(b, n, self.size);
            self.start.push(self.crossing.len() as u32);
            for i in s..e {
                self.crossing
                    .extend(crossing_from(offsets, j, i, e) as u32..offsets[i + 1]);
            }
        }
        self.start.push(self.crossing.len() as u32);
        // The transpose: a counting sort of the crossing pairs on `j`, `in_offsets[p]` the
        // cursor of `p` while filling (it ends at the start of `p + 1`, shifted back after).
        self.in_offsets.clear();
        self.in_offsets.resize(n + 1, 0);
        for &k in &self.crossing {
            self.in_offsets[j[k as usize] as usize + 1] += 1;
        }
        for p in 0..n {
            self.in_offsets[p + 1] += self.in_offsets[p];
        }
        self.incoming.clear();
        self.incoming.resize(self.crossing.len(), 0);
        for (slot, &k) in self.crossing.iter().enumerate() {
            let at = &mut self.in_offsets[j[k as usize] as usize];
            self.incoming[*at as usize] = slot as u32;
            *at += 1;
        }
        for p in (1..=n).rev() {
            self.in_offsets[p] = self.in_offsets[p - 1];
        }
        if let Some(first) = self.in_offsets.first_mut() {
            *first = 0;
        }
    }

    /// Bytes held.
    #[cfg(test)]
    fn bytes(&self) -> usize {
        let values = match &self.values {
            Values::Empty => 0,
            Values::Full(v) => v.capacity() * core::mem::size_of::<PairForce>(),
            Values::Damped(v) => v.capacity() * core::mem::size_of::<DampedForce>(),
            Values::Total(v) => v.capacity() * core::mem::size_of::<TotalForce>(),
        };
        4 * (self.crossing.capacity()
            + self.start.capacity()
            + self.in_offsets.capacity()
            + self.incoming.capacity())
            + values
    }
}

/// What the first phase of [`force_pass`] hands one block: its index, its pairs' states and
/// its crossing pairs' forces.
type CrossingWork<'a, 'b, S, F> = (usize, (&'a mut &'b mut [S], &'a mut [F]));

/// What the second phase of [`force_pass`] hands one block: its index, its pairs' states and
/// its particles' total, dashpot and driving forces.
type BlockWork<'a, S> = (usize, (&'a mut [S], [&'a mut [DVec3]; 3]));

/// Splits `s` into consecutive pieces of the given lengths.
fn split_lengths<T>(mut s: &mut [T], lengths: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut parts = Vec::new();
    for len in lengths {
        let (head, tail) = core::mem::take(&mut s).split_at_mut(len);
        parts.push(head);
        s = tail;
    }
    parts
}

/// The parts of `out` (one per block, `nb` blocks, of `n` particles): its chunks, or an empty
/// part per block for an empty array (a sum not kept).
fn block_parts(out: &mut [DVec3], nb: usize, size: usize) -> Vec<&mut [DVec3]> {
    if out.is_empty() {
        (0..nb).map(|_| <&mut [DVec3]>::default()).collect()
    } else {
        out.chunks_mut(size).collect()
    }
}

/// The force pass: evaluates every pair of `pairs` with `eval` (the per-pair `states`
/// parallel to it) and sums the forces per particle into `out` (total force, starting from
/// `gravity m_p`; dashpot and driving forces, starting from zero; an empty dashpot or
/// driving array takes no sums), one [`BlockResult`] per block into `results`, in block
/// order.
///
/// The sum of particle `p` takes the pairs ending on it (`j = p`) in pair order, then its own
/// (`i = p`) in pair order: the order a serial scatter over the sorted pair list adds them
/// in, for every block partition and so for every thread count. First the crossing pairs of
/// every block are evaluated (in parallel); then each block starts its particles' sums from
/// gravity and the crossing pairs ending on them, and walks its particles in order, adding
/// each of its other pairs' force to `j` (a later particle of the block) and subtracting it
/// from `i`'s running sum, then subtracting its crossing pairs' kept forces.
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_pass<E: PairEval>(
    eval: &E,
    pairs: &PairList,
    states: &mut [E::State],
    blocks: &mut Blocks,
    out: [&mut [DVec3]; 3],
    mass: &[f64],
    gravity: DVec3,
    results: &mut Vec<BlockResult>,
) {
    let n = mass.len();
    let size = blocks.size;
    let nb = n.div_ceil(size);
    let (offsets, pj, images) = (pairs.offsets(), pairs.j(), pairs.images());
    let pair_range = |b: usize| {
        let (s, e) = block(b, n, size);
        offsets[s] as usize..offsets[e] as usize
    };
    let mut state_parts = split_lengths(states, (0..nb).map(|b| pair_range(b).len()));
    let count = blocks.crossing.len();
    let buffer = E::Force::buffer(&mut blocks.values);
    if buffer.len() != count {
        // Every slot is written in the first phase before it is read.
        buffer.clear();
        buffer.resize(count, E::Force::default());
    }
    let (start, crossing) = (&blocks.start, &blocks.crossing);
    let value_parts = split_lengths(buffer, (0..nb).map(|b| (start[b + 1] - start[b]) as usize));
    // Phase 1: the crossing pairs.
    let first = |(b, (st, vals)): CrossingWork<'_, '_, E::State, E::Force>| -> BlockResult {
        let eval = &eval.local();
        let mut stats = super::ContactStats::EMPTY;
        let s = block(b, n, size).0;
        let range = pair_range(b);
        let p0 = range.start;
        // As in the second phase: one index test per pair for the three.
        let pj = &pj[range.clone()];
        let (images, st) = (&images[range][..pj.len()], &mut st[..pj.len()]);
        let slots = &crossing[start[b] as usize..start[b + 1] as usize];
        // The crossing pairs ascend, so their first particles do: walked along the offsets.
        let mut i = s;
        let mut a = eval.first(i);
        for (&k, v) in slots.iter().zip(vals.iter_mut()) {
            let k = k as usize;
            if offsets[i + 1] as usize <= k {
                while offsets[i + 1] as usize <= k {
                    i += 1;
                }
                a = eval.first(i);
            }
            match eval.pair(
                &a,
                pj[k - p0] as usize,
                images[k - p0],
                &mut st[k - p0],
                &mut stats,
            ) {
                Ok(f) => *v = f.unwrap_or_default(),
                Err((kin, symptom)) => return (stats, Some((k, kin, symptom))),
            }
        }
        (stats, None)
    };
    #[cfg(feature = "parallel")]
    let crossing_results: Vec<BlockResult> = state_parts
        .par_iter_mut()
        .zip(value_parts.into_par_iter())
        .enumerate()
        .map(first)
        .collect();
    #[cfg(not(feature = "parallel"))]
    let crossing_results: Vec<BlockResult> = state_parts
        .iter_mut()
        .zip(value_parts)
        .enumerate()
        .map(first)
        .collect();
    // Phase 2: each block's sums.
    let values: &[E::Force] = E::Force::buffer(&mut blocks.values);
    let (start, in_offsets, incoming) = (&blocks.start, &blocks.in_offsets, &blocks.incoming);
    let second = |(b, (st, o)): BlockWork<'_, E::State>| -> BlockResult {
        let (s, e) = block(b, n, size);
        let [force, damping, driving] = o;
        // The block's particles' arrays, indexed from 0: no index tests in the walks.
        let force = &mut force[..e - s];
        let (mass, in_offsets) = (&mass[s..e], &in_offsets[s..=e]);
        // An empty array takes no sums: they stay in registers, unstored (without the books
        // both are empty).
        let keep_damping = E::Force::BOOKS && !damping.is_empty();
        let keep_driving = E::Force::BOOKS && !driving.is_empty();
        for q in 0..e - s {
            let mut acc = [gravity * mass[q], DVec3::ZERO, DVec3::ZERO];
            for &slot in &incoming[in_offsets[q] as usize..in_offsets[q + 1] as usize] {
                values[slot as usize].add_to(&mut acc, true);
            }
            force[q] = acc[0];
            if keep_damping {
                damping[q] = acc[1];
            }
            if keep_driving {
                driving[q] = acc[2];
            }
        }
        let eval = &eval.local();
        let mut stats = super::ContactStats::EMPTY;
        let range = pair_range(b);
        let p0 = range.start;
        // The block's pairs, their states and images cut to one length: one index test per
        // pair for the three.
        let pj = &pj[range.clone()];
        let (images, st) = (&images[range][..pj.len()], &mut st[..pj.len()]);
        let mut slot = start[b] as usize;
        let offsets = &offsets[s..=e];
        for i in s..e {
            let q = i - s;
            let mut acc = [
                force[q],
                if keep_damping { damping[q] } else { DVec3::ZERO },
                if keep_driving { driving[q] } else { DVec3::ZERO },
            ];
            let end = offsets[q + 1] as usize;
            let a = eval.first(i);
            let mut k = offsets[q] as usize;
            while k < end {
                let pair = k;
                let jj = pj[pair - p0] as usize;
                if jj >= e {
                    // The crossing pairs, which end the range.
                    break;
                }
                k += 1;
                match eval.pair(&a, jj, images[pair - p0], &mut st[pair - p0], &mut stats) {
                    Ok(Some(f)) => {
                        let (t, d, g) = f.on_j();
                        force[jj - s] += t;
                        acc[0] -= t;
                        if let Some(d) = d
                            && keep_damping
                        {
                            damping[jj - s] += d;
                            acc[1] -= d;
                        }
                        if let Some(g) = g
                            && keep_driving
                        {
                            driving[jj - s] += g;
                            acc[2] -= g;
                        }
                    }
                    Ok(None) => {}
                    Err((kin, symptom)) => return (stats, Some((pair, kin, symptom))),
                }
            }
            // Its crossing pairs: their forces as the first phase kept them.
            for v in &values[slot..slot + (end - k)] {
                v.add_to(&mut acc, false);
            }
            slot += end - k;
            force[q] = acc[0];
            if keep_damping {
                damping[q] = acc[1];
            }
            if keep_driving {
                driving[q] = acc[2];
            }
        }
        (stats, None)
    };
    let [force, damping, driving] = out;
    let damping_parts = block_parts(damping, nb, size);
    let driving_parts = block_parts(driving, nb, size);
    #[cfg(feature = "parallel")]
    state_parts
        .into_par_iter()
        .zip(force.par_chunks_mut(size))
        .zip(damping_parts)
        .zip(driving_parts)
        .map(|(((st, f), d), g)| (st, [f, d, g]))
        .enumerate()
        .map(second)
        .collect_into_vec(results);
    #[cfg(not(feature = "parallel"))]
    {
        results.clear();
        results.extend(
            state_parts
                .into_iter()
                .zip(force.chunks_mut(size))
                .zip(damping_parts)
                .zip(driving_parts)
                .map(|(((st, f), d), g)| (st, [f, d, g]))
                .enumerate()
                .map(second),
        );
    }
    // Each block: its crossing pairs' statistics first, then its own; the first failure by
    // pair index.
    for (r, (c, c_fail)) in results.iter_mut().zip(crossing_results) {
        let mut stats = c;
        stats.add(&r.0);
        let fail = match (c_fail, r.1) {
            (Some(a), Some(b)) => Some(if a.0 < b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        *r = (stats, fail);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbour::Pair;

    /// Crossing pairs are exactly those whose `j` lies in a later block, each once, and the
    /// transpose lists each under its `j` in order.
    #[test]
    fn blocks_index_the_crossing_pairs() {
        let c = super::super::CHUNK;
        let n = 2 * c + 7;
        let mut pairs = Vec::new();
        for i in 0..n as u32 {
            for d in [1u32, 3, c as u32 - 1, c as u32 + 5] {
                if ((i + d) as usize) < n {
                    pairs.push(Pair {
                        i,
                        j: i + d,
                        image: Image::ZERO,
                    });
                }
            }
        }
        let list = PairList::from_pairs(n, &pairs).unwrap();
        let mut blocks = Blocks::default();
        blocks.index(n, &list);
        let expected: Vec<u32> = list
            .iter()
            .enumerate()
            .filter(|(_, p)| p.j as usize / c > p.i as usize / c)
            .map(|(k, _)| k as u32)
            .collect();
        assert_eq!(blocks.crossing, expected);
        assert_eq!(blocks.start.len(), n.div_ceil(c) + 1);
        // Block b's slots are its crossing pairs.
        for b in 0..n.div_ceil(c) {
            let in_block = expected
                .iter()
                .filter(|&&k| list.first(k as usize) as usize / c == b)
                .count();
            assert_eq!((blocks.start[b + 1] - blocks.start[b]) as usize, in_block);
        }
        let mut seen = vec![false; expected.len()];
        for p in 0..n {
            let slots = &blocks.incoming[blocks.in_offsets[p] as usize..blocks.in_offsets[p + 1] as usize];
            assert!(slots.windows(2).all(|w| w[0] < w[1]));
            for &s in slots {
                assert_eq!(list.j()[expected[s as usize] as usize] as usize, p);
                seen[s as usize] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(blocks.in_offsets[n] as usize, expected.len());
        assert!(blocks.bytes() > 0);
    }

    /// A pair force that depends on the pair only: a magnitude and a normal from its indices.
    struct Toy;
    impl PairEval for Toy {
        type State = ();
        type First = usize;
        type Force = TotalForce;
        fn first(&self, a: usize) -> usize {
            a
        }
        fn local(&self) -> Self {
            Toy
        }
        fn pair(
            &self,
            a: &usize,
            b: usize,
            _: Image,
            _: &mut (),
            _: &mut super::super::ContactStats,
        ) -> Result<Option<TotalForce>, (crate::geometry::Kinematics, crate::stability::Symptom)> {
            if (a + b).is_multiple_of(5) {
                return Ok(None);
            }
            let (x, y) = ((*a as f64 * 0.37).sin(), (b as f64 * 0.11).cos());
            let n = DVec3::new(x, y, 0.3).normalize();
            Ok(Some(TotalForce::new(n, 1.0 + x * y * 1e3, 0.0, 0.0)))
        }
    }

    /// The forces do not depend on the block size: the same bits with blocks of `CHUNK` and
    /// of four times that, and so with [`block_size`]'s choice for any packing.
    #[test]
    fn the_forces_do_not_depend_on_the_block_size() {
        let c = super::super::CHUNK;
        let n = 9 * c + 13;
        let mut pairs = Vec::new();
        for i in 0..n as u32 {
            for d in [1u32, 2, 40, c as u32 - 3, 3 * c as u32 + 1, 5 * c as u32] {
                if ((i + d) as usize) < n {
                    pairs.push(Pair {
                        i,
                        j: i + d,
                        image: Image::ZERO,
                    });
                }
            }
        }
        let list = PairList::from_pairs(n, &pairs).unwrap();
        let mass: Vec<f64> = (0..n).map(|k| 1.0 + k as f64 * 1e-4).collect();
        let forces = |size: usize| {
            let mut blocks = Blocks::default();
            blocks.index_sized(n, &list, size);
            let mut force = vec![DVec3::ZERO; n];
            let mut results = Vec::new();
            let mut states = vec![(); list.len()];
            force_pass(
                &Toy,
                &list,
                &mut states,
                &mut blocks,
                [&mut force, &mut [], &mut []],
                &mass,
                DVec3::new(0.0, 0.0, -9.81),
                &mut results,
            );
            assert!(results.iter().all(|r| r.1.is_none()));
            force
        };
        let small = forces(c);
        let large = forces(4 * c);
        assert!(small.iter().all(|f| f.is_finite()) && small.iter().any(|f| f.length() > 10.0));
        assert_eq!(small, large);
        assert_eq!(block_size(n), c);
        assert_eq!(block_size(64 * c), 4 * c);
    }
}
