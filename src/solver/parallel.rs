//! The per-particle passes of a step, split into fixed-size chunks that run on rayon with the
//! `parallel` feature. Every pass is elementwise (or a per-particle gather in a fixed order),
//! so the result is the same whatever the number of threads.

use crate::integrate::Integrator;
use crate::ledger::{self, Part};
use glam::DVec3;

/// Particles per work unit of the per-particle passes.
const PARTICLE_CHUNK: usize = 8192;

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
fn sum_in_order(terms: &[(f64, f64)]) -> (f64, f64) {
    terms.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y))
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
    sum_in_order(&terms)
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
    sum_in_order(&terms)
}

/// The per-pair vectors [`gather`] sums per particle: the pairs' total forces, and, for the
/// books, their dashpot and driving parts where some contact has them.
pub(crate) struct PairVectors<'a> {
    /// The force on `j` of each pair.
    pub force: &'a [DVec3],
    /// The dashpot part of each pair's force on `j`, `None` to leave `damping` alone.
    pub damping: Option<&'a [DVec3]>,
    /// The driving part of each pair's force on `j`, `None` to leave `driving` alone.
    pub driving: Option<&'a [DVec3]>,
}

/// The pair vectors gathered per particle in one pass over the pair list: `force[p] = g m_p +
/// sum (force on p as j) - sum (force on j of p's own pairs)`, the incoming pairs first, each
/// group in pair order — the order a serial scatter over the sorted pair list would add them
/// in — and the dashpot and driving parts into `damping` and `driving` the same way (without
/// gravity) when `pairs` has them.
///
/// `out_offsets` is the pair list's CSR (pairs `k` with `i = p` in `out_offsets[p]..[p+1]`),
/// `in_offsets`/`incoming` its transpose (pair indices with `j = p`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gather(
    (force, damping, driving): (&mut [DVec3], &mut [DVec3], &mut [DVec3]),
    mass: &[f64],
    gravity: DVec3,
    pairs: &PairVectors<'_>,
    out_offsets: &[u32],
    in_offsets: &[u32],
    incoming: &[u32],
) {
    // One monomorphised loop per combination, so that the pair loop has no branch.
    match (pairs.damping, pairs.driving) {
        (None, None) => gather_n(
            [force],
            mass,
            [gravity],
            [pairs.force],
            (out_offsets, in_offsets, incoming),
        ),
        (Some(d), None) => gather_n(
            [force, damping],
            mass,
            [gravity, DVec3::ZERO],
            [pairs.force, d],
            (out_offsets, in_offsets, incoming),
        ),
        (None, Some(g)) => gather_n(
            [force, driving],
            mass,
            [gravity, DVec3::ZERO],
            [pairs.force, g],
            (out_offsets, in_offsets, incoming),
        ),
        (Some(d), Some(g)) => gather_n(
            [force, damping, driving],
            mass,
            [gravity, DVec3::ZERO, DVec3::ZERO],
            [pairs.force, d, g],
            (out_offsets, in_offsets, incoming),
        ),
    }
}

/// [`gather`] of `N` per-pair arrays `pair[a]` into `out[a]`, each starting from
/// `field[a] m_p`.
// The pair index `k` reads all `N` arrays at once, which an iterator over one of them would not.
#[allow(clippy::needless_range_loop)]
fn gather_n<const N: usize>(
    out: [&mut [DVec3]; N],
    mass: &[f64],
    field: [DVec3; N],
    pair: [&[DVec3]; N],
    (out_offsets, in_offsets, incoming): (&[u32], &[u32], &[u32]),
) {
    let one = |first: usize, out: &mut [&mut [DVec3]; N]| {
        for q in 0..out[0].len() {
            let p = first + q;
            let m = mass[p];
            let mut sum = field.map(|g| g * m);
            for &k in &incoming[in_offsets[p] as usize..in_offsets[p + 1] as usize] {
                for a in 0..N {
                    sum[a] += pair[a][k as usize];
                }
            }
            for k in out_offsets[p] as usize..out_offsets[p + 1] as usize {
                for a in 0..N {
                    sum[a] -= pair[a][k];
                }
            }
            for a in 0..N {
                out[a][q] = sum[a];
            }
        }
    };
    let n = mass.len();
    let mut parts: Vec<[&mut [DVec3]; N]> = Vec::with_capacity(n.div_ceil(PARTICLE_CHUNK));
    let mut rest = out;
    while !rest[0].is_empty() {
        let take = rest[0].len().min(PARTICLE_CHUNK);
        let mut split = rest.map(|s| s.split_at_mut(take));
        parts.push(split.each_mut().map(|(head, _)| core::mem::take(head)));
        rest = split.map(|(_, tail)| tail);
    }
    #[cfg(feature = "parallel")]
    parts
        .into_par_iter()
        .enumerate()
        .for_each(|(c, mut o)| one(c * PARTICLE_CHUNK, &mut o));
    #[cfg(not(feature = "parallel"))]
    parts
        .into_iter()
        .enumerate()
        .for_each(|(c, mut o)| one(c * PARTICLE_CHUNK, &mut o));
}

/// The transpose of a pair list: for each particle, the indices of the pairs in which it is
/// `j`, in pair order (a counting sort on `j`). Reuses the buffers.
pub(crate) fn transpose(n: usize, j: &[u32], offsets: &mut Vec<u32>, incoming: &mut Vec<u32>) {
    offsets.clear();
    offsets.resize(n + 1, 0);
    for &b in j {
        offsets[b as usize + 1] += 1;
    }
    for p in 0..n {
        offsets[p + 1] += offsets[p];
    }
    incoming.clear();
    incoming.resize(j.len(), 0);
    let mut next: Vec<u32> = offsets[..n].to_vec();
    for (k, &b) in j.iter().enumerate() {
        let slot = &mut next[b as usize];
        incoming[*slot as usize] = k as u32;
        *slot += 1;
    }
}
