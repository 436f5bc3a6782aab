//! Fixed-size chunks on rayon (with the `parallel` feature) and sums reduced in chunk order, so
//! every result of the network solver is the same, bit for bit, whatever the thread count.
//!
//! Work of a single chunk, or on a pool of one thread, runs inline on the calling thread: the
//! chunks and the order of the partial sums are the same, so are the results, and a small
//! packing (or a one-core run) does not pay rayon's hand-over to the pool and back, which on a
//! busy machine costs tens of microseconds per call, several calls per CG iteration.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Items per work unit. Fixed: the chunk boundaries, and so the partial sums, do not depend
/// on the number of threads.
pub(crate) const CHUNK: usize = 2048;

/// Whether `n` items are worth handing to the pool: more than one chunk and more than one
/// thread.
#[cfg(feature = "parallel")]
#[inline]
fn parallel(n: usize) -> bool {
    n > CHUNK && rayon::current_num_threads() > 1
}

/// Calls `f(start, chunk)` for each chunk of `out` (`start` the index of its first item), on
/// rayon with the `parallel` feature.
pub(crate) fn for_each_chunk<T: Send>(out: &mut [T], f: impl Fn(usize, &mut [T]) + Sync + Send) {
    #[cfg(feature = "parallel")]
    if parallel(out.len()) {
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, s)| f(c * CHUNK, s));
        return;
    }
    out.chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, s)| f(c * CHUNK, s));
}

/// Calls `f(c, chunk, partial)` for each chunk `c` of `out` with its own slot of `partials`
/// (one per chunk: `partials.len() == out.len().div_ceil(CHUNK)`), on rayon with the
/// `parallel` feature: a pass that writes `out` and sums per chunk at once. Adding the partials
/// in chunk order gives the bits of [`sum`].
pub(crate) fn for_each_chunk_with<T: Send, P: Send>(
    out: &mut [T],
    partials: &mut [P],
    f: impl Fn(usize, &mut [T], &mut P) + Sync + Send,
) {
    debug_assert_eq!(partials.len(), out.len().div_ceil(CHUNK));
    #[cfg(feature = "parallel")]
    if parallel(out.len()) {
        out.par_chunks_mut(CHUNK)
            .zip(partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, (s, p))| f(c * CHUNK, s, p));
        return;
    }
    out.chunks_mut(CHUNK)
        .zip(partials.iter_mut())
        .enumerate()
        .for_each(|(c, (s, p))| f(c * CHUNK, s, p));
}

/// Calls `f(c, item)` for each of `items` (the chunks of a pass over several arrays at
/// once), on rayon with the `parallel` feature when there is more than one.
pub(crate) fn for_each_item<T: Send>(items: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    #[cfg(feature = "parallel")]
    if items.len() > 1 && rayon::current_num_threads() > 1 {
        items.par_iter_mut().enumerate().for_each(|(c, t)| f(c, t));
        return;
    }
    items.iter_mut().enumerate().for_each(|(c, t)| f(c, t));
}

/// The partials of [`for_each_chunk_with`] added in chunk order, from `0.0` as [`sum`] adds.
pub(crate) fn total(partials: &[f64]) -> f64 {
    partials.iter().fold(0.0, |s, p| s + p)
}

/// `sum_k f(k)` over `0..n`: each chunk's partial sum in index order, the partials added in
/// chunk order. `N` sums at once.
pub(crate) fn sum<const N: usize>(n: usize, f: impl Fn(usize) -> [f64; N] + Sync + Send) -> [f64; N] {
    let chunks = n.div_ceil(CHUNK);
    let partial = |c: usize| {
        let mut s = [0.0; N];
        for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
            let v = f(k);
            for q in 0..N {
                s[q] += v[q];
            }
        }
        s
    };
    let mut s = [0.0; N];
    let mut add = |p: &[f64; N]| {
        for q in 0..N {
            s[q] += p[q];
        }
    };
    #[cfg(feature = "parallel")]
    if parallel(n) {
        let parts: Vec<[f64; N]> = (0..chunks).into_par_iter().map(partial).collect();
        parts.iter().for_each(&mut add);
        return s;
    }
    (0..chunks).for_each(|c| add(&partial(c)));
    s
}

/// `max_k f(k)` over `0..n` (0 for `n = 0`; a NaN anywhere gives NaN). The maximum does not
/// depend on the order it is taken in.
pub(crate) fn max(n: usize, f: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    let pick = |a: f64, b: f64| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    };
    let chunk = |c: usize| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).fold(0.0, pick);
    #[cfg(feature = "parallel")]
    if parallel(n) {
        return (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(chunk)
            .reduce(|| 0.0, pick);
    }
    (0..n.div_ceil(CHUNK)).map(chunk).fold(0.0, pick)
}
