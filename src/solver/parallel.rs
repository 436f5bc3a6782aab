//! The per-particle passes of a step, split into fixed-size chunks that run on rayon with the
//! `parallel` feature. Every pass is elementwise (or a per-particle gather in a fixed order),
//! so the result is the same whatever the number of threads.

use crate::integrate::Integrator;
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

/// [`Integrator::begin_step`] over the arrays, chunk by chunk.
pub(crate) fn begin_step(
    integrator: Integrator,
    dt: f64,
    x: &mut [DVec3],
    v: &mut [DVec3],
    f: &[DVec3],
    inv_mass: &[f64],
    v_force: &mut [DVec3],
) {
    chunks_mut(x)
        .zip(chunks_mut(v))
        .zip(chunks(f))
        .zip(chunks(inv_mass))
        .zip(chunks_mut(v_force))
        .for_each(|((((x, v), f), m), vf)| integrator.begin_step(dt, x, v, f, m, vf));
}

/// [`Integrator::end_step`] over the arrays, chunk by chunk.
pub(crate) fn end_step(integrator: Integrator, dt: f64, v: &mut [DVec3], f: &[DVec3], inv_mass: &[f64]) {
    chunks_mut(v)
        .zip(chunks(f))
        .zip(chunks(inv_mass))
        .for_each(|((v, f), m)| integrator.end_step(dt, v, f, m));
}

/// The pair forces gathered per particle: `force[p] = g m_p + sum (force on p as j) - sum
/// (force on j of p's own pairs)`, the incoming pairs first, each group in pair order — the
/// order a serial scatter over the sorted pair list would add them in.
///
/// `out_offsets` is the pair list's CSR (pairs `k` with `i = p` in `out_offsets[p]..[p+1]`),
/// `in_offsets`/`incoming` its transpose (pair indices with `j = p`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gather(
    force: &mut [DVec3],
    mass: &[f64],
    gravity: DVec3,
    pair_force: &[DVec3],
    out_offsets: &[u32],
    in_offsets: &[u32],
    incoming: &[u32],
) {
    let one = |(c, (f, m)): (usize, (&mut [DVec3], &[f64]))| {
        let first = c * PARTICLE_CHUNK;
        for (q, (f, m)) in f.iter_mut().zip(m).enumerate() {
            let p = first + q;
            let mut sum = gravity * *m;
            for &k in &incoming[in_offsets[p] as usize..in_offsets[p + 1] as usize] {
                sum += pair_force[k as usize];
            }
            for pf in &pair_force[out_offsets[p] as usize..out_offsets[p + 1] as usize] {
                sum -= *pf;
            }
            *f = sum;
        }
    };
    chunks_mut(force).zip(chunks(mass)).enumerate().for_each(one);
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
