//! The contacts of a step and their linearisation: each contact's end-of-step force from the
//! law (its state advanced from the step's start by the approach over the step), its
//! consistent tangent, and the force-balance residual and operator they assemble into.
//!
//! Unknowns (one [`Vector`]): the displacement `dx_i = V_i dt` (m) of every particle over the
//! step, then the border unknowns: the displacement `ds_w = speed dt` (m) of every servo wall,
//! and the box's strain over the step `eps = e dt` times the length `ell` (m), so that every
//! unknown is a length and every residual a force.
//!
//! A contact's end-of-step overlap is `u = u0 - g . z` to first order in the unknowns `z`,
//! with `g` its gradient (particle pair: `-n` on `i`... see [`Contact::gradient_dot`]); the
//! operator is `A = sum_c k_c g_c g_c^T + (c_d/dt) I` (`k_c` the tangent, `c_d` the drag of
//! [`super::regularise`]): symmetric, positive definite.

use super::par;
use crate::geometry::Kinematics;
use crate::law::{ContactForce, ContactModel, Step};
use glam::{DMat3, DVec3};

/// Which end a contact's second partner is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Partner {
    /// Particle `j` of the pair list entry `pair`.
    Particle { j: u32, pair: u32 },
    /// Wall `wall`; `border` is the servo wall's border unknown, `u32::MAX` for a wall whose
    /// motion is prescribed.
    Wall { wall: u32, border: u32 },
}

/// One contact of a step, as it stood at the step's start.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    /// The first particle (the pair's `i`, or the sphere on the wall).
    pub i: u32,
    pub partner: Partner,
    /// Particle pair: `x_j + shift - x_i` at the start (m). Wall: the wall's inward normal.
    pub d0: DVec3,
    /// Overlap at the start of the step, m.
    pub u0: f64,
    /// Radii, m (`INFINITY` for a wall).
    pub r_i: f64,
    pub r_j: f64,
    /// Masses, kg (`INFINITY` for a wall): a damping ratio's dashpot needs `m*`.
    pub m_i: f64,
    pub m_j: f64,
    /// Wall: its prescribed displacement over the step (m), 0 for a servo wall.
    pub prescribed: f64,
    /// A contact that closes inside the step (apart at its start): it starts from the state
    /// that carries no force at first touch ([`Contact::touching_state`]), and its rate is
    /// taken from `max(u0, 0)`.
    pub closing: bool,
}

/// What the evaluation of one contact at the current iterate gives.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Linear {
    /// Force at the end of the step, N.
    pub force: ContactForce,
    /// `dF/du`, N/m (rate term included).
    pub tangent: f64,
    /// Unit normal at the end of the step (pair: from i to j; wall: the inward normal).
    pub normal: DVec3,
    /// Pair: centre distance at the end of the step, m (0 for a wall).
    pub distance: f64,
    /// Pair: the box gradient `-(n . d0)/ell` (dimensionless); 0 for a wall.
    pub box_gradient: f64,
    /// End-of-step overlap, m.
    pub overlap: f64,
}

/// The unknowns (or a residual): particle parts and border parts.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Vector {
    pub p: Vec<DVec3>,
    pub b: Vec<f64>,
}

impl Vector {
    pub fn zeros(n: usize, borders: usize) -> Self {
        Self {
            p: vec![DVec3::ZERO; n],
            b: vec![0.0; borders],
        }
    }

    /// `self . other`, reduced in chunk order.
    pub fn dot(&self, other: &Self) -> f64 {
        let [s] = par::sum(self.p.len(), |k| [self.p[k].dot(other.p[k])]);
        s + self.b.iter().zip(&other.b).map(|(a, b)| a * b).sum::<f64>()
    }

    /// `self += a x`.
    pub fn axpy(&mut self, a: f64, x: &Self) {
        par::for_each_chunk(&mut self.p, |start, s| {
            for (k, v) in s.iter_mut().enumerate() {
                *v += a * x.p[start + k];
            }
        });
        for (v, xv) in self.b.iter_mut().zip(&x.b) {
            *v += a * xv;
        }
    }

    /// `self *= a`.
    pub fn scale(&mut self, a: f64) {
        par::for_each_chunk(&mut self.p, |_, s| {
            for v in s {
                *v *= a;
            }
        });
        for v in &mut self.b {
            *v *= a;
        }
    }

    /// `self = x + a self`.
    pub fn xpay(&mut self, x: &Self, a: f64) {
        par::for_each_chunk(&mut self.p, |start, s| {
            for (k, v) in s.iter_mut().enumerate() {
                *v = x.p[start + k] + a * *v;
            }
        });
        for (v, xv) in self.b.iter_mut().zip(&x.b) {
            *v = xv + a * *v;
        }
    }
}

/// The contacts of one step and their incidence on the particles.
#[derive(Debug, Clone, Default)]
pub(crate) struct ContactSet {
    pub contacts: Vec<Contact>,
    /// Per particle, `offsets[i]..offsets[i + 1]` into `incident`: the contacts touching it,
    /// as `(contact, end)` with end 0 for the contact's `i`, 1 for its `j`.
    pub offsets: Vec<u32>,
    pub incident: Vec<(u32, u8)>,
    /// Per border unknown, the contacts that touch it (servo walls; the box is every pair).
    pub border_contacts: Vec<Vec<u32>>,
    /// The box's border index, if there is a box.
    pub box_border: Option<usize>,
    /// The length `ell` that scales the box unknown, m.
    pub ell: f64,
}

impl ContactSet {
    /// Builds the incidence of `contacts` on `n` particles with `borders` border unknowns.
    pub fn new(contacts: Vec<Contact>, n: usize, servo_walls: usize, with_box: bool, ell: f64) -> Self {
        let mut count = vec![0u32; n + 1];
        for c in &contacts {
            count[c.i as usize + 1] += 1;
            if let Partner::Particle { j, .. } = c.partner {
                count[j as usize + 1] += 1;
            }
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        let offsets = count.clone();
        let mut fill = count;
        let mut incident = vec![(0u32, 0u8); offsets[n] as usize];
        let mut border_contacts = vec![Vec::new(); servo_walls];
        for (k, c) in contacts.iter().enumerate() {
            let slot = &mut fill[c.i as usize];
            incident[*slot as usize] = (k as u32, 0);
            *slot += 1;
            match c.partner {
                Partner::Particle { j, .. } => {
                    let slot = &mut fill[j as usize];
                    incident[*slot as usize] = (k as u32, 1);
                    *slot += 1;
                }
                Partner::Wall { border, .. } => {
                    if border != u32::MAX {
                        border_contacts[border as usize].push(k as u32);
                    }
                }
            }
        }
        let box_border = with_box.then_some(servo_walls);
        if with_box {
            border_contacts.push(Vec::new());
        }
        Self {
            contacts,
            offsets,
            incident,
            border_contacts,
            box_border,
            ell,
        }
    }

    /// Number of border unknowns.
    pub fn borders(&self) -> usize {
        self.border_contacts.len()
    }
}

impl Contact {
    /// The end-of-step kinematics at the unknowns `z` and the normal, distance and box
    /// gradient there.
    #[inline]
    fn kinematics(&self, z: &Vector, set: &ContactSet, dt: f64) -> (Kinematics, DVec3, f64, f64) {
        let dxi = z.p[self.i as usize];
        match self.partner {
            Partner::Particle { j, .. } => {
                let strain = set.box_border.map_or(0.0, |b| z.b[b] / set.ell);
                let d = (1.0 + strain) * self.d0 + z.p[j as usize] - dxi;
                let dist = d.length();
                let n = if dist > 0.0 { d / dist } else { DVec3::X };
                let u = self.r_i + self.r_j - dist;
                let kin = Kinematics::new(
                    u,
                    (u - self.u0.max(0.0)) / dt,
                    self.r_i,
                    self.r_j,
                    self.m_i,
                    self.m_j,
                );
                (kin, n, dist, -n.dot(self.d0) / set.ell)
            }
            Partner::Wall { border, .. } => {
                let ds = if border == u32::MAX {
                    self.prescribed
                } else {
                    z.b[border as usize]
                };
                let n = self.d0;
                let u = self.u0 - n.dot(dxi) + ds;
                let kin = Kinematics {
                    overlap: u,
                    normal_velocity: (u - self.u0.max(0.0)) / dt,
                    effective_radius: self.r_i,
                    effective_mass: self.m_i,
                    min_radius: self.r_i,
                };
                (kin, n, 0.0, 0.0)
            }
        }
    }

    /// The overlap at the end of the step at the unknowns `z`, m.
    pub fn end_overlap(&self, z: &Vector, set: &ContactSet) -> f64 {
        self.kinematics(z, set, 1.0).0.overlap
    }

    /// Pair: the centre vector `x_j - x_i` at the end of the step at `z`, m (a wall: its
    /// normal times the overlap).
    pub fn end_vector(&self, z: &Vector, set: &ContactSet) -> DVec3 {
        let (kin, n, dist, _) = self.kinematics(z, set, 1.0);
        match self.partner {
            Partner::Particle { .. } => n * dist,
            Partner::Wall { .. } => n * kin.overlap,
        }
    }

    /// The state a closing contact starts its step from: the law's state that carries no
    /// force at first touch (overlap 0, at rest; [`ContactModel::activate`] with force 0).
    #[inline]
    pub fn touching_state<M: ContactModel>(&self, law: &M, step: &Step) -> M::State {
        let kin = Kinematics::new(0.0, 0.0, self.r_i, self.r_j, self.m_i, self.m_j);
        law.activate(&kin, step, 0.0).0
    }

    /// `g . z`: minus the first-order change of the overlap for the increment `z`.
    #[inline]
    pub fn gradient_dot(&self, lin: &Linear, z: &Vector, set: &ContactSet) -> f64 {
        let zi = z.p[self.i as usize];
        match self.partner {
            Partner::Particle { j, .. } => {
                let b = set.box_border.map_or(0.0, |b| lin.box_gradient * z.b[b]);
                lin.normal.dot(zi - z.p[j as usize]) + b
            }
            Partner::Wall { border, .. } => {
                let w = if border == u32::MAX {
                    0.0
                } else {
                    z.b[border as usize]
                };
                -lin.normal.dot(zi) + w
            }
        }
    }

    /// The particle part of `g` at end `end` (0: `i`, 1: `j`).
    #[inline]
    pub fn particle_gradient(&self, lin: &Linear, end: u8) -> DVec3 {
        match (self.partner, end) {
            (Partner::Particle { .. }, 0) => lin.normal,
            (Partner::Particle { .. }, _) => -lin.normal,
            (Partner::Wall { .. }, _) => -lin.normal,
        }
    }
}

/// Evaluates every contact at the unknowns `z`: the law from a copy of the contact's state at
/// the step's start, and its tangent.
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<L: ContactModel, WL: ContactModel>(
    law: &L,
    wall_law: &WL,
    set: &ContactSet,
    pair_states: &[L::State],
    wall_states: &[Vec<WL::State>],
    z: &Vector,
    step: &Step,
    out: &mut Vec<Linear>,
) {
    let n = set.contacts.len();
    out.resize(n, Linear::default());
    let dt = step.dt();
    par::for_each_chunk(out, |start, chunk| {
        for (k, lin) in chunk.iter_mut().enumerate() {
            let c = &set.contacts[start + k];
            let (kin, normal, distance, box_gradient) = c.kinematics(z, set, dt);
            let (force, tangent) = match c.partner {
                Partner::Particle { pair, .. } => {
                    let s0 = &start_state(c, law, step, pair_states[pair as usize]);
                    let mut s = *s0;
                    (law.evaluate(&kin, &mut s, step), law.tangent(&kin, s0, step))
                }
                Partner::Wall { wall, .. } => {
                    let s0 = &start_state(c, wall_law, step, wall_states[wall as usize][c.i as usize]);
                    let mut s = *s0;
                    (
                        wall_law.evaluate(&kin, &mut s, step),
                        wall_law.tangent(&kin, s0, step),
                    )
                }
            };
            *lin = Linear {
                force,
                tangent: tangent.max(0.0),
                normal,
                distance,
                box_gradient,
                overlap: kin.overlap,
            };
        }
    });
}

/// The state contact `c` starts its step from: `state`, or the touching state of a closing
/// contact.
#[inline]
fn start_state<M: ContactModel>(c: &Contact, law: &M, step: &Step, state: M::State) -> M::State {
    if c.closing {
        c.touching_state(law, step)
    } else {
        state
    }
}

/// The advanced states of every contact at `z` (what the accepted step keeps).
pub(crate) fn advanced_states<L: ContactModel, WL: ContactModel>(
    law: &L,
    wall_law: &WL,
    set: &ContactSet,
    pair_states: &mut [L::State],
    wall_states: &mut [Vec<WL::State>],
    z: &Vector,
    step: &Step,
) {
    let dt = step.dt();
    for c in &set.contacts {
        let (kin, ..) = c.kinematics(z, set, dt);
        match c.partner {
            Partner::Particle { pair, .. } => {
                let s = &mut pair_states[pair as usize];
                *s = start_state(c, law, step, *s);
                if kin.in_contact() {
                    law.evaluate(&kin, s, step);
                } else {
                    *s = L::State::default();
                }
            }
            Partner::Wall { wall, .. } => {
                let s = &mut wall_states[wall as usize][c.i as usize];
                *s = start_state(c, wall_law, step, *s);
                if kin.in_contact() {
                    wall_law.evaluate(&kin, s, step);
                } else {
                    *s = WL::State::default();
                }
            }
        }
    }
}

/// What the residual needs beyond the contacts.
pub(crate) struct Loads<'a> {
    /// Drag over the step, `c_d/dt`, N/m.
    pub drag: f64,
    /// Servo walls: target force `P A` in N, per border.
    pub wall_targets: &'a [f64],
    /// The box: `3 V_end sigma_target` in J (0 without a box).
    pub box_target: f64,
}

/// The force-balance residual `G` at `z` (forces on the particles, the servo walls' and the
/// box's balance, N): `A dz = G` is the Newton update.
pub(crate) fn residual(set: &ContactSet, lin: &[Linear], z: &Vector, loads: &Loads<'_>, g: &mut Vector) {
    let n = set.offsets.len() - 1;
    g.p.resize(n, DVec3::ZERO);
    g.b.resize(set.borders(), 0.0);
    par::for_each_chunk(&mut g.p, |start, chunk| {
        for (k, gi) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let mut f = -loads.drag * z.p[i];
            for &(c, end) in &set.incident[set.offsets[i] as usize..set.offsets[i + 1] as usize] {
                let contact = &set.contacts[c as usize];
                let l = &lin[c as usize];
                f -= l.force.total * contact.particle_gradient(l, end);
            }
            *gi = f;
        }
    });
    for (w, contacts) in set.border_contacts.iter().enumerate() {
        if Some(w) == set.box_border {
            let [virial] = par::sum(lin.len(), |c| [lin[c].force.total * lin[c].distance]);
            g.b[w] = (virial - loads.box_target) / set.ell;
        } else {
            let pushed: f64 = contacts.iter().map(|&c| lin[c as usize].force.total).sum();
            g.b[w] = loads.wall_targets[w] - pushed;
        }
    }
}

/// One contact's row of the operator, packed for the products: what `k_c g_c . x` reads.
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    i: u32,
    /// The pair's `j`, or `u32::MAX` for a wall contact.
    j: u32,
    /// A wall contact's border unknown (`u32::MAX` for a prescribed wall or a pair).
    border: u32,
    normal: DVec3,
    tangent: f64,
    box_gradient: f64,
}

/// One contact's part of a product: `s n` and `s = k_c g_c . x` (32 bytes, so that the
/// particle pass's gather reads one cache line per contact).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct Flux {
    sn: DVec3,
    s: f64,
}

/// The bit of an incidence in [`Operator`]'s `signed` that marks a gradient `-n_c`.
const SIGN: u32 = 1 << 31;

/// `v` with its sign flipped where `flip` is the `f64` sign bit (exact: a negation).
#[inline]
fn flip_sign(v: DVec3, flip: u64) -> DVec3 {
    DVec3::new(
        f64::from_bits(v.x.to_bits() ^ flip),
        f64::from_bits(v.y.to_bits() ^ flip),
        f64::from_bits(v.z.to_bits() ^ flip),
    )
}

/// The operator and its block-Jacobi preconditioner at the current linearisation.
///
/// A product `A x` is one pass over the contacts (`s_c = k_c g_c . x` and the vector
/// `s_c n_c`, with the box's sum `sum_c s_c b_c` taken in the same pass, chunk by chunk) and
/// one over the particles (their incident contacts' `s_c n_c`, added or, at a pair's second
/// end and on a wall, subtracted: the sign is a bit of the incidence). The sums are the ones
/// of [`par::sum`], chunk partials in order, so the products are the same bits as the plain
/// loops' (`s (-n) = -(s n)` exactly).
pub(crate) struct Operator<'a> {
    pub set: &'a ContactSet,
    pub drag: f64,
    /// The border unknowns' diagonal regularisation, N/m.
    pub border_drag: Vec<f64>,
    /// Inverse 3x3 diagonal blocks, per particle.
    pub inv_blocks: Vec<DMat3>,
    /// Inverse border diagonal.
    pub inv_border: Vec<f64>,
    rows: Vec<Row>,
    /// Per incidence (parallel to `set.incident`): the contact's index, its top bit set where
    /// the particle part of the contact's gradient is `-n_c` ([`SIGN`]).
    signed: Vec<u32>,
    /// Scratch: per contact `s_c n_c` and `s_c = k_c g_c . x`.
    scratch: Vec<Flux>,
    /// Scratch: the box's partial sums per chunk of contacts.
    partials: Vec<f64>,
    /// Scratch: the partial sums of `x . A x` per chunk of particles.
    dots: Vec<f64>,
}

impl<'a> Operator<'a> {
    /// Assembles the diagonal blocks of `A` and their inverses.
    pub fn new(set: &'a ContactSet, lin: &'a [Linear], drag: f64, extra_box: f64) -> Self {
        let n = set.offsets.len() - 1;
        let mut inv_blocks = vec![DMat3::IDENTITY; n];
        par::for_each_chunk(&mut inv_blocks, |start, chunk| {
            for (k, b) in chunk.iter_mut().enumerate() {
                let i = start + k;
                let mut m = DMat3::from_diagonal(DVec3::splat(drag));
                for &(c, _) in &set.incident[set.offsets[i] as usize..set.offsets[i + 1] as usize] {
                    let l = &lin[c as usize];
                    let nk = l.normal * l.tangent;
                    m += DMat3::from_cols(nk * l.normal.x, nk * l.normal.y, nk * l.normal.z);
                }
                *b = m.inverse();
            }
        });
        let mut border_drag = vec![drag; set.borders()];
        let mut inv_border = vec![0.0; set.borders()];
        for (w, contacts) in set.border_contacts.iter().enumerate() {
            let d = if Some(w) == set.box_border {
                let [s] = par::sum(lin.len(), |c| {
                    [lin[c].tangent * lin[c].box_gradient * lin[c].box_gradient]
                });
                border_drag[w] = drag + extra_box;
                s
            } else {
                contacts.iter().map(|&c| lin[c as usize].tangent).sum()
            };
            inv_border[w] = 1.0 / (d + border_drag[w]);
        }
        let mut rows = vec![Row::default(); lin.len()];
        par::for_each_chunk(&mut rows, |start, chunk| {
            for (k, row) in chunk.iter_mut().enumerate() {
                let (c, l) = (&set.contacts[start + k], &lin[start + k]);
                let (j, border) = match c.partner {
                    Partner::Particle { j, .. } => (j, u32::MAX),
                    Partner::Wall { border, .. } => (u32::MAX, border),
                };
                *row = Row {
                    i: c.i,
                    j,
                    border,
                    normal: l.normal,
                    tangent: l.tangent,
                    box_gradient: l.box_gradient,
                };
            }
        });
        debug_assert!(lin.len() < SIGN as usize);
        let mut signed = vec![0u32; set.incident.len()];
        par::for_each_chunk(&mut signed, |start, chunk| {
            for (k, g) in chunk.iter_mut().enumerate() {
                let (c, end) = set.incident[start + k];
                let negative = !matches!(
                    (set.contacts[c as usize].partner, end),
                    (Partner::Particle { .. }, 0)
                );
                *g = c | if negative { SIGN } else { 0 };
            }
        });
        Self {
            set,
            drag,
            border_drag,
            inv_blocks,
            inv_border,
            rows,
            signed,
            scratch: vec![Flux::default(); lin.len()],
            partials: vec![0.0; lin.len().div_ceil(par::CHUNK)],
            dots: Vec::new(),
        }
    }

    /// `y = A x`; returns `x . y` (summed as [`Vector::dot`] sums).
    pub fn apply(&mut self, x: &Vector, y: &mut Vector) -> f64 {
        let set = self.set;
        let rows = &self.rows;
        let box_b = set.box_border;
        par::for_each_chunk_with(&mut self.scratch, &mut self.partials, |start, chunk, partial| {
            let mut box_sum = 0.0;
            for (k, s) in chunk.iter_mut().enumerate() {
                let r = &rows[start + k];
                let zi = x.p[r.i as usize];
                let gz = if r.j != u32::MAX {
                    let b = box_b.map_or(0.0, |b| r.box_gradient * x.b[b]);
                    r.normal.dot(zi - x.p[r.j as usize]) + b
                } else {
                    let w = if r.border == u32::MAX {
                        0.0
                    } else {
                        x.b[r.border as usize]
                    };
                    -r.normal.dot(zi) + w
                };
                let sc = r.tangent * gz;
                *s = Flux {
                    sn: r.normal * sc,
                    s: sc,
                };
                box_sum += sc * r.box_gradient;
            }
            *partial = box_sum;
        });
        let scratch = &self.scratch;
        let signed = &self.signed;
        let drag = self.drag;
        self.dots.resize(x.p.len().div_ceil(par::CHUNK), 0.0);
        par::for_each_chunk_with(&mut y.p, &mut self.dots, |start, chunk, dot| {
            let mut d = 0.0;
            for (k, yi) in chunk.iter_mut().enumerate() {
                let i = start + k;
                let mut v = drag * x.p[i];
                for &e in &signed[set.offsets[i] as usize..set.offsets[i + 1] as usize] {
                    v += flip_sign(scratch[(e & !SIGN) as usize].sn, u64::from(e >> 31) << 63);
                }
                *yi = v;
                d += x.p[i].dot(v);
            }
            *dot = d;
        });
        for (w, contacts) in set.border_contacts.iter().enumerate() {
            let s = if Some(w) == box_b {
                par::total(&self.partials)
            } else {
                contacts.iter().map(|&c| scratch[c as usize].s).sum()
            };
            y.b[w] = s + self.border_drag[w] * x.b[w];
        }
        par::total(&self.dots) + x.b.iter().zip(&y.b).map(|(a, b)| a * b).sum::<f64>()
    }

    /// `y = M^-1 x`, the block-Jacobi preconditioner.
    pub fn precondition(&self, x: &Vector, y: &mut Vector) {
        let inv = &self.inv_blocks;
        par::for_each_chunk(&mut y.p, |start, chunk| {
            for (k, yi) in chunk.iter_mut().enumerate() {
                *yi = inv[start + k] * x.p[start + k];
            }
        });
        for (w, v) in y.b.iter_mut().enumerate() {
            *v = self.inv_border[w] * x.b[w];
        }
    }
}
