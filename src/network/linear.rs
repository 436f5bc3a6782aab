//! The linear solve of a Newton iteration: preconditioned conjugate gradients on the
//! symmetric positive definite operator of [`super::assembly`], matrix-free, with the 3x3
//! block-Jacobi preconditioner (one block per particle, the border unknowns' diagonal).
//!
//! Every reduction runs in fixed chunks summed in chunk order ([`super::par`]), so the
//! iterates, and the iteration count, are the same whatever the thread count.

use super::assembly::{Operator, Vector};

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Solved {
    pub iterations: u32,
    /// `|r| / |b|` at the end.
    pub relative_residual: f64,
}

/// Solves `A x = b` from `x = 0` to `|r| <= tolerance |b|` or `max_iterations`.
pub(crate) fn pcg(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    tolerance: f64,
    max_iterations: u32,
) -> Solved {
    let n = b.p.len();
    let m = b.b.len();
    *x = Vector::zeros(n, m);
    let bb = b.dot(b);
    if bb == 0.0 {
        return Solved {
            iterations: 0,
            relative_residual: 0.0,
        };
    }
    let mut r = b.clone();
    let mut z = Vector::zeros(n, m);
    op.precondition(&r, &mut z);
    let mut p = z.clone();
    let mut ap = Vector::zeros(n, m);
    let mut rz = r.dot(&z);
    let target = tolerance * tolerance * bb;
    let mut rr = bb;
    let mut it = 0;
    while it < max_iterations && rr > target {
        op.apply(&p, &mut ap);
        let pap = p.dot(&ap);
        if pap.is_nan() || pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        x.axpy(alpha, &p);
        r.axpy(-alpha, &ap);
        rr = r.dot(&r);
        op.precondition(&r, &mut z);
        let rz_new = r.dot(&z);
        p.xpay(&z, rz_new / rz);
        rz = rz_new;
        it += 1;
    }
    Solved {
        iterations: it,
        relative_residual: (rr / bb).sqrt(),
    }
}
