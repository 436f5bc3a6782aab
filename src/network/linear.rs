//! The linear solve of a Newton iteration: preconditioned conjugate gradients on the
//! symmetric positive definite operator of [`super::assembly`], matrix-free, with the 3x3
//! block-Jacobi preconditioner (one block per particle, the border unknowns' diagonal).
//!
//! Every reduction runs in fixed chunks summed in chunk order ([`super::par`]), so the
//! iterates, and the iteration count, are the same whatever the thread count. An iteration
//! is three passes over the particles: the product (with `p . A p` summed in it), the update
//! of `x` and `r` with `r . r`, the preconditioner and `r . z` all in one, and `p = z + beta p`.
//!
//! An aggregation multigrid preconditioner (3x3 blocks, a symmetric Gauss-Seidel V-cycle)
//! was measured against block Jacobi and not kept: it cut the iterations 4.5 to 9 times on
//! the pressed random packing, but an iteration with it cost 5 to 7 block-Jacobi ones
//! (`docs/performance.md`, *A multigrid preconditioner, measured and not kept*).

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

/// When a solve stops: at `|r| <= relative |b|`, or, once it has taken `after` iterations, at
/// `|r| <= loose |b|` (`loose >= relative`); and where it starts: with `warm`, from the
/// multiple of the `x` it is given that is nearest the solution in the `A`-norm
/// (`x (x . b) / (x . A x)`, one product more), else (or if that multiple is not positive)
/// from 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stop {
    pub relative: f64,
    pub loose: f64,
    pub after: u32,
    pub warm: bool,
}

impl Stop {
    /// At `relative` alone, from 0.
    pub fn at(relative: f64) -> Self {
        Self {
            relative,
            loose: relative,
            after: 0,
            warm: false,
        }
    }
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

/// Solves `A x = b` from `x = 0` to `|r| <= tolerance |b|` or `max_iterations` (`|r|` the
/// residual of the recurrence).
pub(crate) fn pcg(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    tolerance: f64,
    max_iterations: u32,
) -> Solved {
    pcg_in(
        op,
        b,
        x,
        Stop::at(tolerance),
        max_iterations,
        &mut Workspace::default(),
    )
}

/// [`pcg`] to the test `stop`.
pub(crate) fn pcg_stop(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    stop: Stop,
    max_iterations: u32,
) -> Solved {
    pcg_in(op, b, x, stop, max_iterations, &mut Workspace::default())
}

/// [`pcg_stop`] with the work vectors of `work`.
pub(crate) fn pcg_in(
    op: &mut Operator<'_>,
    b: &Vector,
    x: &mut Vector,
    stop: Stop,
    max_iterations: u32,
    work: &mut Workspace,
) -> Solved {
    let n = b.p.len();
    let m = b.b.len();
    let warm = stop.warm && x.p.len() == n && x.b.len() == m;
    if !warm {
        fit(x, n, m);
    }
    let bb = b.dot(b);
    if bb == 0.0 {
        fit(x, n, m);
        return Solved {
            iterations: 0,
            relative_residual: 0.0,
        };
    }
    let Workspace { r, z, p, ap } = work;
    r.clone_from(b);
    if warm {
        // x := a x with a = (x . b) / (x . A x); r = b - a A x.
        fit(ap, n, m);
        let xax = op.apply(x, ap);
        let xb = x.dot(b);
        if xax > 0.0 && xb > 0.0 {
            let a = xb / xax;
            x.scale(a);
            r.axpy(-a, ap);
        } else {
            fit(x, n, m);
        }
    }
    fit(z, n, m);
    op.precondition(r, z);
    p.clone_from(z);
    fit(ap, n, m);
    let mut rz = r.dot(z);
    let target = stop.relative * stop.relative * bb;
    let loose = stop.loose * stop.loose * bb;
    let mut rr = if warm { r.dot(r) } else { bb };
    let mut it = 0;
    let chunks = n.div_ceil(par::CHUNK);
    let mut sums = vec![[0.0f64; 2]; chunks];
    while it < max_iterations && rr > target && !(it >= stop.after && rr <= loose) {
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

/// The linear system of one Newton update, assembled, for comparing linear solvers
/// (`examples`/tools that time a sparse direct solve against the PCG on the same system).
/// Not a stable interface.
#[doc(hidden)]
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    /// Unknowns: three per particle (`3 i + axis`), then the border unknowns.
    pub dimension: usize,
    /// The lower triangle of `A` (row >= column), one entry per position, N/m.
    pub lower: Vec<(usize, usize, f64)>,
    /// The right-hand side `G`, N.
    pub rhs: Vec<f64>,
    /// The PCG's solution at the solver's `linear_tolerance`, m.
    pub pcg_solution: Vec<f64>,
    /// Its CG iterations.
    pub pcg_iterations: u32,
    /// Its wall time, s: the operator's assembly (rows, preconditioner) and the solve.
    pub pcg_seconds: f64,
}

impl<L: crate::law::ContactModel, W: crate::law::ContactModel> super::NetworkSolver<L, W> {
    /// The first Newton update of a step of `dt` (s) from now, at the predictor (the last
    /// step's velocities), assembled ([`LinearSystem`]), with the PCG's solve of it.
    /// Not a stable interface: for benchmarks of the linear solve.
    ///
    /// # Errors
    /// [`super::NetworkError::Parameter`] for a `dt` that is not a finite value > 0.
    #[doc(hidden)]
    pub fn linear_system(&self, dt: f64) -> Result<LinearSystem, super::NetworkError> {
        use super::assembly::{self, Loads, Partner};
        let t1 = self.time + dt;
        let step = crate::law::Step::new(dt, t1, self.params.temperature.value(t1))?;
        let mut law = self.law.clone();
        law.prepare(&step);
        let mut wall_law = self.wall_law.clone();
        wall_law.prepare(&step);
        let set = self.contact_set(dt);
        let n = self.particles.len();
        let borders = set.borders();
        let z = Vector {
            p: self.particles.velocity.iter().map(|v| *v * dt).collect(),
            b: self.velocity_border.iter().map(|v| v * dt).collect(),
        };
        let mut lin = Vec::new();
        assembly::evaluate(
            &law,
            &wall_law,
            &set,
            &self.states,
            &self.wall_states,
            &z,
            &step,
            &mut lin,
        );
        let [s, c] = par::sum(lin.len(), |k| [lin[k].tangent, 1.0]);
        let drag = super::regularise::drag(self.params.drag_ratio, if c > 0.0 { s / c } else { 0.0 });
        let wall_targets: Vec<f64> = self
            .walls
            .iter()
            .filter_map(|w| match &w.motion {
                crate::solver::WallMotion::Servo { pressure, .. } => Some(pressure.value(t1) * w.area),
                _ => None,
            })
            .collect();
        let sigma = self.params.box_stress.as_ref().map_or(0.0, |s| s.value(t1));
        let strain = set.box_border.map_or(0.0, |b| z.b[b] / set.ell);
        let volume = self.volume_of(&self.domain) * (1.0 + strain).powi(3);
        let loads = Loads {
            drag,
            wall_targets: &wall_targets,
            box_target: 3.0 * volume * sigma,
        };
        let mut g = Vector::default();
        assembly::residual(&set, &lin, &z, &loads, &mut g);
        let clock = std::time::Instant::now();
        let mut x = Vector::default();
        let solved = {
            let mut op = Operator::new(&set, &lin, drag, 0.0);
            pcg(
                &mut op,
                &g,
                &mut x,
                self.params.linear_tolerance,
                self.params.max_linear_iterations,
            )
        };
        let pcg_seconds = clock.elapsed().as_secs_f64();
        // A = sum_c k_c g_c g_c^T + drag I, entries summed per position.
        let dimension = 3 * n + borders;
        let mut entries = std::collections::BTreeMap::<(usize, usize), f64>::new();
        for k in 0..dimension {
            *entries.entry((k, k)).or_insert(0.0) += drag;
        }
        for (contact, l) in set.contacts.iter().zip(&lin) {
            let mut gv: Vec<(usize, f64)> = Vec::with_capacity(7);
            let i = contact.i as usize;
            match contact.partner {
                Partner::Particle { j, .. } => {
                    for a in 0..3 {
                        gv.push((3 * i + a, l.normal[a]));
                        gv.push((3 * j as usize + a, -l.normal[a]));
                    }
                    if let Some(b) = set.box_border {
                        gv.push((3 * n + b, l.box_gradient));
                    }
                }
                Partner::Wall { border, .. } => {
                    for a in 0..3 {
                        gv.push((3 * i + a, -l.normal[a]));
                    }
                    if border != u32::MAX {
                        gv.push((3 * n + border as usize, 1.0));
                    }
                }
            }
            for &(r, gr) in &gv {
                for &(q, gq) in &gv {
                    if r >= q {
                        *entries.entry((r, q)).or_insert(0.0) += l.tangent * gr * gq;
                    }
                }
            }
        }
        let flat = |v: &Vector| {
            let mut out = Vec::with_capacity(dimension);
            for p in &v.p {
                out.extend([p.x, p.y, p.z]);
            }
            out.extend(&v.b);
            out
        };
        Ok(LinearSystem {
            dimension,
            lower: entries.into_iter().map(|((r, q), v)| (r, q, v)).collect(),
            rhs: flat(&g),
            pcg_solution: flat(&x),
            pcg_iterations: solved.iterations,
            pcg_seconds,
        })
    }
}
