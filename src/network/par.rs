//! Fixed-size chunks on rayon (with the `parallel` feature) and sums reduced in chunk order, so
//! every result of the network solver is the same, bit for bit, whatever the thread count.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Items per work unit. Fixed: the chunk boundaries, and so the partial sums, do not depend
/// on the number of threads.
pub(crate) const CHUNK: usize = 2048;

/// Calls `f(start, chunk)` for each chunk of `out` (`start` the index of its first item), on
/// rayon with the `parallel` feature.
pub(crate) fn for_each_chunk<T: Send>(out: &mut [T], f: impl Fn(usize, &mut [T]) + Sync + Send) {
    #[cfg(feature = "parallel")]
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, s)| f(c * CHUNK, s));
    #[cfg(not(feature = "parallel"))]
    out.chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, s)| f(c * CHUNK, s));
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
    #[cfg(feature = "parallel")]
    let parts: Vec<[f64; N]> = (0..chunks).into_par_iter().map(partial).collect();
    #[cfg(not(feature = "parallel"))]
    let parts: Vec<[f64; N]> = (0..chunks).map(partial).collect();
    let mut s = [0.0; N];
    for p in &parts {
        for q in 0..N {
            s[q] += p[q];
        }
    }
    s
}

/// `max_k f(k)` over `0..n` (0 for `n = 0`; a NaN anywhere gives NaN).
pub(crate) fn max(n: usize, f: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    let pick = |a: f64, b: f64| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    };
    #[cfg(feature = "parallel")]
    return (0..n).into_par_iter().map(f).reduce(|| 0.0, pick);
    #[cfg(not(feature = "parallel"))]
    return (0..n).map(f).fold(0.0, pick);
}
