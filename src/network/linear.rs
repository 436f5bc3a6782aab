//! The linear solve of a Newton iteration: preconditioned conjugate gradients on the
//! symmetric positive definite operator of [`super::assembly`], matrix-free, with the 3x3
//! block-Jacobi preconditioner (one block per particle, the border unknowns' diagonal).
//!
//! Every reduction runs in fixed chunks summed in chunk order ([`super::par`]), so the
//! iterates, and the iteration count, are the same whatever the thread count. An iteration
//! is three passes over the particles: the product (with `p . A p` summed in it), the update
//! of `x` and `r` with `r . r`, the preconditioner and `r . z` all in one, and `p = z + beta p`.

use super::assembly::{Operator, Vector};
use super::par;
use glam::DVec3;

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Solved {
    pub iterations: u32,
    /// `|r| / |b|` at the end.
    pub relative_residual: f64,
}

/// The work vectors of a solve, kept between solves so that their memory is reused.
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    r: Vector,
    z: Vector,
    p: Vector,
    ap: Vector,
}

fn fit(v: &mut Vector, n: usize, m: usize) {
    v.p.clear();
    v.p.resize(n, DVec3::ZERO);
    v.b.clear();
    v.b.resize(m, 0.0);
}

/// Solves `A x = b` from `x = 0` to `|r| <= tolerance |b|` or `max_iterations`.
pub(crate) fn pcg(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    tolerance: f64,
    max_iterations: u32,
) -> Solved {
    pcg_in(op, b, x, tolerance, max_iterations, &mut Workspace::default())
}

/// [`pcg`] with the work vectors of `work`.
pub(crate) fn pcg_in(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    tolerance: f64,
    max_iterations: u32,
    work: &mut Workspace,
) -> Solved {
    let n = b.p.len();
    let m = b.b.len();
    fit(x, n, m);
    let bb = b.dot(b);
    if bb == 0.0 {
        return Solved {
            iterations: 0,
            relative_residual: 0.0,
        };
    }
    let Workspace { r, z, p, ap } = work;
    r.clone_from(b);
    fit(z, n, m);
    op.precondition(r, z);
    p.clone_from(z);
    fit(ap, n, m);
    let mut rz = r.dot(z);
    let target = tolerance * tolerance * bb;
    let mut rr = bb;
    let mut it = 0;
    let chunks = n.div_ceil(par::CHUNK);
    let mut sums = vec![[0.0f64; 2]; chunks];
    while it < max_iterations && rr > target {
        let pap = op.apply(p, ap);
        if pap.is_nan() || pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        let neg = -alpha;
        {
            // x += alpha p; r -= alpha ap; r . r; z = M^-1 r; r . z, chunk by chunk.
            let inv = &op.inv_blocks;
            let (pp, app) = (&p.p, &ap.p);
            let mut items: Vec<_> =
                x.p.chunks_mut(par::CHUNK)
                    .zip(r.p.chunks_mut(par::CHUNK))
                    .zip(z.p.chunks_mut(par::CHUNK))
                    .zip(sums.iter_mut())
                    .collect();
            par::for_each_item(&mut items, |c, (((xc, rc), zc), s)| {
                let start = c * par::CHUNK;
                let (mut sr, mut sz) = (0.0, 0.0);
                for k in 0..xc.len() {
                    let i = start + k;
                    xc[k] += alpha * pp[i];
                    rc[k] += neg * app[i];
                    sr += rc[k].dot(rc[k]);
                    zc[k] = inv[i] * rc[k];
                    sz += rc[k].dot(zc[k]);
                }
                **s = [sr, sz];
            });
        }
        for (v, pv) in x.b.iter_mut().zip(&p.b) {
            *v += alpha * pv;
        }
        for (v, av) in r.b.iter_mut().zip(&ap.b) {
            *v += neg * av;
        }
        for (w, v) in z.b.iter_mut().enumerate() {
            *v = op.inv_border[w] * r.b[w];
        }
        let [pr, pz] = sums.iter().fold([0.0, 0.0], |a, s| [a[0] + s[0], a[1] + s[1]]);
        rr = pr + r.b.iter().zip(&r.b).map(|(a, b)| a * b).sum::<f64>();
        let rz_new = pz + r.b.iter().zip(&z.b).map(|(a, b)| a * b).sum::<f64>();
        p.xpay(z, rz_new / rz);
        rz = rz_new;
        it += 1;
    }
    Solved {
        iterations: it,
        relative_residual: (rr / bb).sqrt(),
    }
}
