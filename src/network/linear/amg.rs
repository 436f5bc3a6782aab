//! The PCG's preconditioner on the particle unknowns: smoothed-aggregation algebraic multigrid
//! on 3x3 blocks (one block row per particle), one symmetric V-cycle per application.
//!
//! The finest matrix is the particle block of the operator, assembled explicitly:
//! `A_ii = (c_d/dt) I + sum_c k_c n_c n_c^T` over the contacts of `i` (walls included) and
//! `A_ij = -sum k_c n_c n_c^T` over the contacts between `i` and `j` (N/m). Each level:
//!
//! - *Strength*: `j` is a strong neighbour of `i` if `|A_ij|_F >= theta sqrt(|A_ii|_F |A_jj|_F)`:
//!   a fresh neck (a tiny `k_c`) next to old ones does not bind its particle to the aggregate,
//!   so the coarse unknowns follow the stiff clusters of the network.
//! - *Aggregation* (three greedy passes in index order): a particle whose strong neighbours are
//!   all free roots an aggregate of itself and them; the rest join the aggregate they are most
//!   strongly coupled to; what is left forms aggregates of itself and its free strong
//!   neighbours.
//! - *Prolongation*: the aggregates' rigid translations, `P` a 3x3 identity per particle in its
//!   aggregate's column (plain aggregation: smoothing `P` by a damped Jacobi step, as smoothed
//!   aggregation does, cut the iterations by under 10 % on the pressed packing at 1.5 times
//!   the cost of a cycle, and the aggregates' rotations as further coarse unknowns by 20 % at
//!   twice the cost).
//! - *Coarse operator*: `A_c = P^T A P` (Galerkin): the blocks summed per pair of aggregates.
//!
//! Down to at most [`COARSEST`] blocks (or until aggregation stalls), solved by a dense
//! Cholesky factorisation. The cycle: one forward block Gauss-Seidel sweep, the coarse
//! correction, one backward sweep, so that the preconditioner is symmetric positive definite
//! (what conjugate gradients need).
//!
//! Setup and cycle are serial, in index order: the same bits whatever the thread count.

use crate::network::assembly::{ContactSet, Linear, Partner};
use glam::{DMat3, DVec3};

/// At most this many blocks on the coarsest level (a dense `3n x 3n` Cholesky factor).
const COARSEST: usize = 120;
/// Strength threshold on the finest level (halved on each coarser one).
const THETA: f64 = 0.08;

/// A square block-sparse matrix of 3x3 blocks, rows sorted by column, the diagonal present.
#[derive(Debug, Clone, Default)]
struct BlockCsr {
    offsets: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<DMat3>,
}

impl BlockCsr {
    fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// `y = A x`.
    #[cfg(test)]
    fn mul(&self, x: &[DVec3], y: &mut [DVec3]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let mut s = DVec3::ZERO;
            for q in self.row(i) {
                s += self.vals[q] * x[self.cols[q] as usize];
            }
            *yi = s;
        }
    }

    /// The diagonal block of row `i`.
    fn diagonal(&self, i: usize) -> DMat3 {
        let r = self.row(i);
        let q = self.cols[r.clone()]
            .binary_search(&(i as u32))
            .map_or(r.start, |k| r.start + k);
        self.vals[q]
    }
}

/// The particle block of the operator (see the module doc), rows merged by neighbour.
fn fine_matrix(set: &ContactSet, lin: &[Linear], drag: f64) -> BlockCsr {
    let n = set.offsets.len() - 1;
    let mut out = BlockCsr {
        offsets: Vec::with_capacity(n + 1),
        cols: Vec::with_capacity(set.incident.len() + n),
        vals: Vec::with_capacity(set.incident.len() + n),
    };
    out.offsets.push(0);
    let mut row: Vec<(u32, DMat3)> = Vec::new();
    for i in 0..n {
        row.clear();
        let mut diag = DMat3::from_diagonal(DVec3::splat(drag));
        for &(c, end) in &set.incident[set.offsets[i] as usize..set.offsets[i + 1] as usize] {
            let contact = &set.contacts[c as usize];
            let l = &lin[c as usize];
            let nk = l.normal * l.tangent;
            let block = DMat3::from_cols(nk * l.normal.x, nk * l.normal.y, nk * l.normal.z);
            diag += block;
            if let Partner::Particle { j, .. } = contact.partner {
                let other = if end == 0 { j } else { contact.i };
                if other as usize != i && l.tangent > 0.0 {
                    row.push((other, -block));
                }
            }
        }
        row.push((i as u32, diag));
        row.sort_by_key(|e| e.0);
        let mut k = 0;
        while k < row.len() {
            let (c, mut v) = row[k];
            k += 1;
            while k < row.len() && row[k].0 == c {
                v += row[k].1;
                k += 1;
            }
            out.cols.push(c);
            out.vals.push(v);
        }
        out.offsets.push(out.cols.len() as u32);
    }
    out
}

/// The eigenvalues and eigenvectors (columns) of the symmetric `m`, by cyclic Jacobi rotations.
fn eigen(m: DMat3) -> ([f64; 3], DMat3) {
    let mut a = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            a[r][c] = 0.5 * (m.col(c)[r] + m.col(r)[c]);
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..12 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= 1e-32 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let vec = DMat3::from_cols(
        DVec3::new(v[0][0], v[1][0], v[2][0]),
        DVec3::new(v[0][1], v[1][1], v[2][1]),
        DVec3::new(v[0][2], v[1][2], v[2][2]),
    );
    ([a[0][0], a[1][1], a[2][2]], vec)
}

/// Eigenvalues of a diagonal block below this fraction of its largest are its *soft*
/// directions: a particle's directions that its contacts (almost) do not span.
const SOFT: f64 = 1e-7;

/// The split of a particle's unknowns: the projector on its stiff directions and the inverse of
/// its diagonal block on the soft ones.
#[derive(Debug, Clone, Copy)]
struct Split {
    stiff: DMat3,
    soft_inverse: DMat3,
    /// The largest eigenvalue, N/m.
    largest: f64,
}

fn split(d: DMat3) -> Option<Split> {
    let (lambda, v) = eigen(d);
    let largest = lambda.iter().fold(0.0f64, |a, &b| a.max(b));
    if lambda.iter().all(|&l| l >= SOFT * largest) {
        return None;
    }
    let mut stiff = DMat3::ZERO;
    let mut soft_inverse = DMat3::ZERO;
    for k in 0..3 {
        let q = v.col(k);
        let qq = DMat3::from_cols(q * q.x, q * q.y, q * q.z);
        if lambda[k] >= SOFT * largest {
            stiff += qq;
        } else if lambda[k] > 0.0 {
            soft_inverse += qq * (1.0 / lambda[k]);
        }
    }
    Some(Split {
        stiff,
        soft_inverse,
        largest,
    })
}

/// The fine matrix with every particle's soft directions taken out (`Pi_i A_ij Pi_j`, and
/// the largest eigenvalue on the soft directions of the diagonal, so that they decouple), and
/// the splits (`None`: no soft direction).
fn stiff_part(mut a: BlockCsr) -> (BlockCsr, Vec<Option<Split>>) {
    let n = a.rows();
    let splits: Vec<Option<Split>> = (0..n).map(|i| split(a.diagonal(i))).collect();
    for i in 0..n {
        for q in a.row(i) {
            let j = a.cols[q] as usize;
            let (si, sj) = (splits[i], splits[j]);
            if si.is_none() && sj.is_none() {
                continue;
            }
            let pi = si.map_or(DMat3::IDENTITY, |s| s.stiff);
            let pj = sj.map_or(DMat3::IDENTITY, |s| s.stiff);
            let mut v = pi * a.vals[q] * pj;
            if i == j {
                if let Some(s) = si {
                    v += (DMat3::IDENTITY - s.stiff) * s.largest;
                }
            }
            a.vals[q] = v;
        }
    }
    (a, splits)
}

fn frobenius(m: &DMat3) -> f64 {
    (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()).sqrt()
}

/// The aggregate of every block row of `a` (see the module doc) and the number of aggregates.
fn aggregate(a: &BlockCsr, theta: f64) -> (Vec<u32>, usize) {
    let n = a.rows();
    let norm: Vec<f64> = (0..n).map(|i| frobenius(&a.diagonal(i))).collect();
    let strong = |i: usize, q: usize| {
        let j = a.cols[q] as usize;
        j != i && frobenius(&a.vals[q]) >= theta * (norm[i] * norm[j]).sqrt()
    };
    const FREE: u32 = u32::MAX;
    let mut agg = vec![FREE; n];
    let mut count = 0u32;
    // 1: roots whose strong neighbours are all free.
    for i in 0..n {
        if agg[i] != FREE {
            continue;
        }
        let mut any = false;
        let mut free = true;
        for q in a.row(i) {
            if strong(i, q) {
                any = true;
                free &= agg[a.cols[q] as usize] == FREE;
            }
        }
        if any && free {
            agg[i] = count;
            for q in a.row(i) {
                if strong(i, q) {
                    agg[a.cols[q] as usize] = count;
                }
            }
            count += 1;
        }
    }
    // 2: the rest join their most strongly coupled aggregate of pass 1.
    let first = agg.clone();
    for i in 0..n {
        if agg[i] != FREE {
            continue;
        }
        let mut best = (0.0, FREE);
        for q in a.row(i) {
            let j = a.cols[q] as usize;
            if strong(i, q) && first[j] != FREE {
                let w = frobenius(&a.vals[q]);
                if w > best.0 {
                    best = (w, first[j]);
                }
            }
        }
        agg[i] = best.1;
    }
    // 3: what is left, with its free strong neighbours (or alone).
    for i in 0..n {
        if agg[i] != FREE {
            continue;
        }
        agg[i] = count;
        for q in a.row(i) {
            if strong(i, q) && agg[a.cols[q] as usize] == FREE {
                agg[a.cols[q] as usize] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// The Galerkin coarse matrix `P^T A P` of the aggregates `agg` (`count` of them): for the
/// aggregates' rigid translations, the blocks of `A` summed per pair of aggregates.
fn coarse_matrix(a: &BlockCsr, agg: &[u32], count: usize) -> BlockCsr {
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); count];
    for (i, &g) in agg.iter().enumerate() {
        members[g as usize].push(i as u32);
    }
    let mut marker = vec![u32::MAX; count];
    let mut acc = vec![DMat3::ZERO; count];
    let mut list: Vec<u32> = Vec::new();
    let mut out = BlockCsr {
        offsets: vec![0],
        ..Default::default()
    };
    for (g, m) in members.iter().enumerate() {
        list.clear();
        for &i in m {
            for q in a.row(i as usize) {
                let c = agg[a.cols[q] as usize] as usize;
                if marker[c] != g as u32 {
                    marker[c] = g as u32;
                    acc[c] = DMat3::ZERO;
                    list.push(c as u32);
                }
                acc[c] += a.vals[q];
            }
        }
        list.sort_unstable();
        for &c in &list {
            out.cols.push(c);
            out.vals.push(acc[c as usize]);
        }
        out.offsets.push(out.cols.len() as u32);
    }
    out
}

/// One level: its matrix, the inverse diagonal blocks, and the aggregates that make the next
/// level.
#[derive(Debug, Clone)]
struct Level {
    a: BlockCsr,
    /// Per row, the position of its diagonal block in `a`.
    diag: Vec<u32>,
    inv_diag: Vec<DMat3>,
    /// Per row, its aggregate: its block row of `P_tent` is the identity in that column.
    agg: Vec<u32>,
    /// Work: the right-hand side, the iterate and the residual on this level.
    b: Vec<DVec3>,
    x: Vec<DVec3>,
    r: Vec<DVec3>,
}

/// A dense Cholesky factor (lower, row-major) of the coarsest matrix.
#[derive(Debug, Clone, Default)]
struct Dense {
    m: usize,
    l: Vec<f64>,
}

impl Dense {
    fn factor(a: &BlockCsr) -> Self {
        let m = 3 * a.rows();
        let mut l = vec![0.0; m * m];
        for i in 0..a.rows() {
            for q in a.row(i) {
                let j = a.cols[q] as usize;
                let v = a.vals[q];
                for r in 0..3 {
                    for c in 0..3 {
                        l[(3 * i + r) * m + 3 * j + c] = v.col(c)[r];
                    }
                }
            }
        }
        for j in 0..m {
            let mut d = l[j * m + j];
            for k in 0..j {
                d -= l[j * m + k] * l[j * m + k];
            }
            // The coarse matrix is positive definite (drag); a round-off pivot is clamped.
            let d = if d > 0.0 {
                d.sqrt()
            } else {
                f64::MIN_POSITIVE.sqrt()
            };
            l[j * m + j] = d;
            for i in j + 1..m {
                let mut s = l[i * m + j];
                for k in 0..j {
                    s -= l[i * m + k] * l[j * m + k];
                }
                l[i * m + j] = s / d;
            }
        }
        for i in 0..m {
            for j in i + 1..m {
                l[i * m + j] = 0.0;
            }
        }
        Self { m, l }
    }

    fn solve(&self, b: &[DVec3], x: &mut [DVec3]) {
        let m = self.m;
        let mut y: Vec<f64> = b.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        for i in 0..m {
            let mut s = y[i];
            for k in 0..i {
                s -= self.l[i * m + k] * y[k];
            }
            y[i] = s / self.l[i * m + i];
        }
        for i in (0..m).rev() {
            let mut s = y[i];
            for k in i + 1..m {
                s -= self.l[k * m + i] * y[k];
            }
            y[i] = s / self.l[i * m + i];
        }
        for (i, v) in x.iter_mut().enumerate() {
            *v = DVec3::new(y[3 * i], y[3 * i + 1], y[3 * i + 2]);
        }
    }
}

/// The multigrid hierarchy of one linearisation.
#[derive(Debug, Clone)]
pub(crate) struct Amg {
    /// Per particle, its soft directions (`None`: none).
    splits: Vec<Option<Split>>,
    /// Work: the stiff part of the right-hand side.
    stiff_b: Vec<DVec3>,
    levels: Vec<Level>,
    coarse: Dense,
    coarse_b: Vec<DVec3>,
    coarse_x: Vec<DVec3>,
}

impl Amg {
    /// Builds the hierarchy for the particle block of the operator of `set` at `lin`.
    pub fn new(set: &ContactSet, lin: &[Linear], drag: f64) -> Self {
        let (a, splits) = stiff_part(fine_matrix(set, lin, drag));
        let mut amg = Self::from_matrix(a);
        amg.stiff_b = vec![DVec3::ZERO; splits.len()];
        amg.splits = splits;
        amg
    }

    /// Builds the hierarchy of the block-sparse matrix `a`.
    fn from_matrix(mut a: BlockCsr) -> Self {
        let mut levels = Vec::new();
        let mut theta = THETA;
        while a.rows() > COARSEST {
            let n = a.rows();
            let inv_diag: Vec<DMat3> = (0..n).map(|i| a.diagonal(i).inverse()).collect();
            let (agg, nc) = aggregate(&a, theta);
            if nc * 10 > n * 9 {
                break;
            }
            let coarse = coarse_matrix(&a, &agg, nc);
            let diag = (0..n)
                .map(|i| {
                    let r = a.row(i);
                    (r.start + a.cols[r].partition_point(|&c| (c as usize) < i)) as u32
                })
                .collect();
            levels.push(Level {
                diag,
                a: std::mem::replace(&mut a, coarse),
                inv_diag,
                agg,
                b: vec![DVec3::ZERO; n],
                x: vec![DVec3::ZERO; n],
                r: vec![DVec3::ZERO; n],
            });
            theta *= 0.5;
        }
        let coarse = Dense::factor(&a);
        let nc = a.rows();
        Self {
            splits: Vec::new(),
            stiff_b: Vec::new(),
            levels,
            coarse,
            coarse_b: vec![DVec3::ZERO; nc],
            coarse_x: vec![DVec3::ZERO; nc],
        }
    }

    /// Number of levels, the coarsest (dense) one included.
    #[allow(dead_code)]
    pub fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// `x = M^-1 b`: one V-cycle from `x = 0` on the stiff directions, the diagonal blocks'
    /// inverse on the soft ones.
    pub fn apply(&mut self, b: &[DVec3], x: &mut [DVec3]) {
        if self.splits.is_empty() {
            return self.cycle_on(b, x);
        }
        let mut stiff_b = std::mem::take(&mut self.stiff_b);
        for ((sb, bi), s) in stiff_b.iter_mut().zip(b).zip(&self.splits) {
            *sb = s.map_or(*bi, |s| s.stiff * *bi);
        }
        self.cycle_on(&stiff_b, x);
        for ((xi, bi), s) in x.iter_mut().zip(b).zip(&self.splits) {
            if let Some(s) = s {
                *xi = s.stiff * *xi + s.soft_inverse * *bi;
            }
        }
        self.stiff_b = stiff_b;
    }

    fn cycle_on(&mut self, b: &[DVec3], x: &mut [DVec3]) {
        if self.levels.is_empty() {
            self.coarse.solve(b, x);
            return;
        }
        self.levels[0].b.copy_from_slice(b);
        self.cycle();
        x.copy_from_slice(&self.levels[0].x);
    }

    fn cycle(&mut self) {
        let depth = self.levels.len();
        for k in 0..depth {
            let (head, tail) = self.levels.split_at_mut(k + 1);
            let lv = &mut head[k];
            lv.forward();
            let cb = match tail.first_mut() {
                Some(next) => &mut next.b,
                None => &mut self.coarse_b,
            };
            cb.fill(DVec3::ZERO);
            for (r, &g) in lv.r.iter().zip(&lv.agg) {
                cb[g as usize] += *r;
            }
        }
        self.coarse.solve(&self.coarse_b, &mut self.coarse_x);
        for k in (0..depth).rev() {
            let (head, tail) = self.levels.split_at_mut(k + 1);
            let lv = &mut head[k];
            let cx: &[DVec3] = match tail.first() {
                Some(next) => &next.x,
                None => &self.coarse_x,
            };
            lv.correct(cx);
            lv.backward();
        }
    }
}

impl Level {
    /// One forward block Gauss-Seidel sweep from `x = 0`, then `r = b - A x`: after the sweep
    /// the lower triangle and the diagonal of every row are satisfied exactly, so
    /// `r_i = -sum_{j > i} A_ij x_j`, half a product.
    fn forward(&mut self) {
        let (a, x) = (&self.a, &mut self.x);
        for i in 0..a.rows() {
            let mut s = self.b[i];
            for q in a.offsets[i] as usize..self.diag[i] as usize {
                s -= a.vals[q] * x[a.cols[q] as usize];
            }
            x[i] = self.inv_diag[i] * s;
        }
        for i in 0..a.rows() {
            let mut s = DVec3::ZERO;
            for q in self.diag[i] as usize + 1..a.offsets[i + 1] as usize {
                s -= a.vals[q] * x[a.cols[q] as usize];
            }
            self.r[i] = s;
        }
    }

    /// `x += P x_c`.
    fn correct(&mut self, xc: &[DVec3]) {
        for (x, &g) in self.x.iter_mut().zip(&self.agg) {
            *x += xc[g as usize];
        }
    }

    /// One backward block Gauss-Seidel sweep.
    fn backward(&mut self) {
        let (a, x) = (&self.a, &mut self.x);
        for i in (0..a.rows()).rev() {
            let d = self.diag[i] as usize;
            let mut s = self.b[i];
            for q in a.offsets[i] as usize..d {
                s -= a.vals[q] * x[a.cols[q] as usize];
            }
            for q in d + 1..a.offsets[i + 1] as usize {
                s -= a.vals[q] * x[a.cols[q] as usize];
            }
            x[i] = self.inv_diag[i] * s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random network: `n` nodes, each joined to a few random others by rank-1 blocks
    /// `k n n^T` with `k` spread over six decades, plus `drag I`.
    fn network(n: usize, drag: f64) -> BlockCsr {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut rows: Vec<Vec<(u32, DMat3)>> = vec![Vec::new(); n];
        for i in 0..n {
            rows[i].push((i as u32, DMat3::from_diagonal(DVec3::splat(drag))));
        }
        for i in 0..n {
            for _ in 0..4 {
                let j = (rnd() * n as f64) as usize % n;
                if j == i {
                    continue;
                }
                let nv = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
                let k = 10f64.powf(6.0 * rnd());
                let b = DMat3::from_cols(nv * nv.x * k, nv * nv.y * k, nv * nv.z * k);
                rows[i].push((i as u32, b));
                rows[j].push((j as u32, b));
                rows[i].push((j as u32, -b));
                rows[j].push((i as u32, -b));
            }
        }
        let mut a = BlockCsr {
            offsets: vec![0],
            ..Default::default()
        };
        for mut row in rows {
            row.sort_by_key(|e| e.0);
            let mut k = 0;
            while k < row.len() {
                let (c, mut v) = row[k];
                k += 1;
                while k < row.len() && row[k].0 == c {
                    v += row[k].1;
                    k += 1;
                }
                a.cols.push(c);
                a.vals.push(v);
            }
            a.offsets.push(a.cols.len() as u32);
        }
        a
    }

    fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x.dot(*y)).sum()
    }

    #[test]
    fn the_preconditioner_is_symmetric_positive_definite() {
        let a = network(2000, 1e-3);
        let mut amg = Amg::from_matrix(a);
        assert!(amg.depth() >= 2, "depth {}", amg.depth());
        let n = 2000;
        check_symmetric(&mut amg, n);
    }

    fn check_symmetric(amg: &mut Amg, n: usize) {
        let u: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new((i as f64).sin(), 1.0, (3.0 * i as f64).cos()))
            .collect();
        let v: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new((7.0 * i as f64).cos(), (i % 5) as f64, -1.0))
            .collect();
        let mut mu = vec![DVec3::ZERO; n];
        let mut mv = vec![DVec3::ZERO; n];
        amg.apply(&u, &mut mu);
        amg.apply(&v, &mut mv);
        let (uv, vu) = (dot(&mu, &v), dot(&u, &mv));
        assert!((uv - vu).abs() <= 1e-9 * uv.abs().max(vu.abs()), "{uv} {vu}");
        assert!(dot(&mu, &u) > 0.0 && dot(&mv, &v) > 0.0);
    }

    /// Plain PCG on `a` with the preconditioner `m`: iterations to `1e-8`.
    fn cg(a: &BlockCsr, mut m: impl FnMut(&[DVec3], &mut [DVec3])) -> usize {
        let n = a.rows();
        let b: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new((i as f64).sin(), 1.0, (3.0 * i as f64).cos()))
            .collect();
        let mut x = vec![DVec3::ZERO; n];
        let mut r = b.clone();
        let mut z = vec![DVec3::ZERO; n];
        m(&r, &mut z);
        let mut p = z.clone();
        let mut ap = vec![DVec3::ZERO; n];
        let mut rz = dot(&r, &z);
        let bb = dot(&b, &b);
        for it in 0..20000 {
            if dot(&r, &r) <= 1e-16 * bb {
                return it;
            }
            a.mul(&p, &mut ap);
            let alpha = rz / dot(&p, &ap);
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            m(&r, &mut z);
            let rz1 = dot(&r, &z);
            for i in 0..n {
                p[i] = z[i] + rz1 / rz * p[i];
            }
            rz = rz1;
        }
        20000
    }

    #[test]
    fn fewer_iterations_than_block_jacobi() {
        let a = network(400, 1e-3);
        let inv: Vec<DMat3> = (0..a.rows()).map(|i| a.diagonal(i).inverse()).collect();
        let jacobi = cg(&a, |r, z| {
            for i in 0..r.len() {
                z[i] = inv[i] * r[i];
            }
        });
        let mut amg = Amg::from_matrix(a.clone());
        let multigrid = cg(&a, |r, z| amg.apply(r, z));
        eprintln!("jacobi {jacobi} amg {multigrid} depth {}", amg.depth());
        assert!(multigrid * 3 < jacobi, "jacobi {jacobi} amg {multigrid}");
    }

    /// A chain of particles along x with one sideways branch and a wall under the first, so
    /// that most particles have soft directions (contacts spanning one or two directions).
    fn chain() -> (ContactSet, Vec<Linear>) {
        use crate::network::assembly::Contact;
        let n = 300;
        let mut contacts = Vec::new();
        let mut lin = Vec::new();
        let mut push = |i: u32, partner: Partner, normal: DVec3, tangent: f64| {
            contacts.push(Contact {
                i,
                partner,
                d0: normal,
                u0: 0.0,
                r_i: 1.0,
                r_j: 1.0,
                m_i: 1.0,
                m_j: 1.0,
                prescribed: 0.0,
            });
            lin.push(Linear {
                tangent,
                normal,
                distance: 2.0,
                ..Default::default()
            });
        };
        for i in 0..n - 1 {
            let normal = if i % 7 == 3 {
                DVec3::new(0.6, 0.8, 0.0)
            } else {
                DVec3::X
            };
            let k = 10f64.powi((i % 9) as i32 - 4);
            push(i, Partner::Particle { j: i + 1, pair: i }, normal, k);
        }
        push(
            0,
            Partner::Wall {
                wall: 0,
                border: u32::MAX,
            },
            DVec3::Z,
            3.0,
        );
        (ContactSet::new(contacts, n as usize, 0, false, 1.0), lin)
    }

    #[test]
    fn the_fine_matrix_is_the_operator_on_the_particles() {
        use crate::network::assembly::{Operator, Vector};
        let (set, lin) = chain();
        let n = set.offsets.len() - 1;
        let drag = 1e-9;
        let (a, _) = (fine_matrix(&set, &lin, drag), ());
        let x = Vector {
            p: (0..n)
                .map(|i| DVec3::new((i as f64).sin(), (2.0 * i as f64).cos(), 0.3))
                .collect(),
            b: vec![],
        };
        let mut y = Vector::zeros(n, 0);
        Operator::new(&set, &lin, drag, 0.0).apply(&x, &mut y);
        let mut ay = vec![DVec3::ZERO; n];
        a.mul(&x.p, &mut ay);
        for (u, v) in ay.iter().zip(&y.p) {
            assert!((*u - *v).length() <= 1e-12 * v.length().max(1.0), "{u} {v}");
        }
    }

    #[test]
    fn soft_directions_keep_the_preconditioner_symmetric_positive_definite() {
        let (set, lin) = chain();
        let n = set.offsets.len() - 1;
        let mut amg = Amg::new(&set, &lin, 1e-9);
        assert!(amg.splits.iter().filter(|s| s.is_some()).count() > n / 2);
        check_symmetric(&mut amg, n);
    }
}
