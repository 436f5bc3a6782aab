//! One step: Newton's method on the force balance at the end of the step, and the adaptive
//! step (step doubling) around it.

use super::assembly::{self, Contact, ContactSet, Linear, Loads, Operator, Partner, Vector};
use super::{NetworkError, NetworkSolver, linear, par, regularise};
use crate::geometry::Kinematics;
use crate::law::{ContactModel, Step};
use crate::neighbour::Domain;
use crate::solver::WallMotion;
use glam::DVec3;
use std::time::Instant;

/// A converged step: the unknowns and the contacts' linearisation there.
pub(super) struct Solution {
    pub set: ContactSet,
    pub lin: Vec<Linear>,
    pub z: Vector,
    pub step: Step,
    pub newton: u32,
    pub linear: u64,
    pub residual: f64,
    pub stress_error: f64,
    pub times: [f64; 3],
    /// The step's drag `c_d/dt`, N/m.
    pub drag: f64,
}

/// How many times the line search of [`NetworkSolver::solve`] halves an update before it
/// refuses the step, if by then the update moves no overlap by more than the round-off of the
/// positions (it halves on until it does): from the update limit of a tenth of the smallest
/// radius, 12 halvings stop at `2.4e-10` m for spheres of 10 um, above the overlap within which
/// a fresh neck's force rises through 0 in short steps, and the line search then refused
/// every step across such a neck (measured on the pressed 10k packing's free sintering, which
/// stalled so at 1.27e-3 s).
const LINE_SEARCH_HALVINGS: u32 = 12;

/// How far out of balance, over the Newton tolerance (or the two half steps' residual if
/// larger), an extrapolated state may be before the step keeps the two half steps instead:
/// the extrapolation hands each contact the force `2 F_two - F_big`, which a contact whose
/// force is fixed by its kinematics (Kelvin-Voigt, the walls of the shipped scenes) cannot
/// carry, and the next step would start from that imbalance (measured on the hot-pressing
/// hand-over: a residual of 4e-6 left by each step, and steps that shrank by 4 % each from
/// 1.7e-9 s to 3e-16 s with the error estimate near 0.87).
const EXTRAPOLATION_IMBALANCE: f64 = 10.0;

/// How many times [`NetworkSolver::solve`] adds the contacts that closed inside a step and
/// solves its balance again before it refuses the step.
const CLOSING_ROUNDS: u32 = 8;

/// What a step's Newton iteration holds fixed: the laws prepared for the step, its contacts
/// and loads.
struct BalanceContext<'a, L, W> {
    law: &'a L,
    wall_law: &'a W,
    set: &'a ContactSet,
    step: &'a Step,
    wall_targets: &'a [f64],
    sigma: f64,
    volume0: f64,
    position_roundoff: f64,
}

/// How far an iterate is from the balance.
#[derive(Debug, Clone, Copy)]
struct Balance {
    /// Largest out-of-balance force on a particle or servo wall over the force scale.
    residual: f64,
    /// The box's stress error, Pa.
    stress_error: f64,
    /// The round-off floor of `residual`.
    floor: f64,
    stress_tolerance: f64,
    /// The round-off floor of `stress_error`, Pa.
    stress_floor: f64,
    /// `|G|^2`, N^2: the line search's merit.
    merit: f64,
    /// The step's drag `c_d/dt`, N/m.
    drag: f64,
}

impl Balance {
    fn converged(&self, newton_tolerance: f64) -> bool {
        self.residual <= newton_tolerance.max(self.floor)
            && self.stress_error <= self.stress_tolerance.max(self.stress_floor)
    }
}

/// The force scale of a balance, N: the largest of the contacts' forces and their parts
/// (total, driving, viscous, elastic) and of the servo walls' targets `wall_targets`.
fn force_scale(lin: &[Linear], wall_targets: &[f64]) -> f64 {
    par::max(lin.len(), |k| {
        let f = &lin[k].force;
        f.total
            .abs()
            .max(f.driving.abs())
            .max(f.viscous.abs())
            .max(f.elastic.abs())
    })
    .max(wall_targets.iter().fold(0.0, |m: f64, t| m.max(t.abs())))
    .max(f64::MIN_POSITIVE)
}

/// The 2-norm (N, the box's border unknown in its own units) below which a residual is in
/// balance: each particle's out-of-balance force below `newton_tolerance` times the force
/// scale (its length is at most the 2-norm), and the box's border residual below the
/// stress tolerance times `3 V / ell` (`stress` the larger of the stress tolerance and its
/// round-off floor, Pa; `ell` the set's length scale, m; `volume` m^3; no box: `None`).
fn balance_target(newton_tolerance: f64, force_scale: f64, box_stress: Option<(f64, f64, f64)>) -> f64 {
    let particles = newton_tolerance * force_scale;
    box_stress.map_or(particles, |(stress, ell, volume)| {
        particles.min(stress * 3.0 * volume / ell)
    })
}

/// How a round of [`NetworkSolver::newton`] ended.
enum Outcome {
    /// In balance on its contacts.
    Balanced(Solution),
    /// Stopped where contacts apart close along the update.
    Closing(Closing),
}

/// Where a Newton round stopped at the first touch of contacts apart.
struct Closing {
    /// The unknowns at the touch.
    z: Vector,
    drag: f64,
    /// The indices of the contacts that touch there, in the list of those apart, ascending.
    closing: Vec<usize>,
    newton: u32,
    linear: u64,
    times: [f64; 3],
}

/// The first touch of a contact of `apart` along the update `z + a dz`, `a` in `(0, alpha]`:
/// `None` if none closes (its end-of-step overlap above `floor` of its effective radius at
/// `a = alpha`); else `a` at the first touch and the contacts that close by then.
fn first_touch(
    apart: &[Contact],
    z: &Vector,
    dz: &Vector,
    alpha: f64,
    set: &ContactSet,
    floor: f64,
) -> Option<(f64, Vec<usize>)> {
    if apart.is_empty() {
        return None;
    }
    let mut trial = z.clone();
    trial.axpy(alpha, dz);
    // Per contact apart: the fraction of `alpha` at which it touches (infinite: not in this
    // update).
    let mut touch = vec![f64::INFINITY; apart.len()];
    par::for_each_item(&mut touch, |k, t| {
        let c = &apart[k];
        *t = touch_fraction(c, z, &trial, set, floor * effective_radius(c));
    });
    let first = touch.iter().copied().fold(f64::INFINITY, f64::min);
    if !first.is_finite() {
        return None;
    }
    // The contacts that touch within a hair of the first (their overlap is linear in `a`
    // only to first order).
    let closing = (0..apart.len())
        .filter(|&k| touch[k] <= first * (1.0 + 1e-9) + 1e-12)
        .collect();
    Some((first * alpha, closing))
}

/// The fraction `a` in `[0, 1]` of the way from `z` to `trial` at which contact `c` reaches the
/// overlap `target` (m), infinite if it does not.
fn touch_fraction(c: &Contact, z: &Vector, trial: &Vector, set: &ContactSet, target: f64) -> f64 {
    match c.partner {
        Partner::Particle { .. } => {
            // |d0 + a e| = r_i + r_j - target: the smaller root in [0, 1] (the pair may pass
            // through each other within the update: its overlap is not monotone in `a`).
            let (d0, d1) = (c.end_vector(z, set), c.end_vector(trial, set));
            let e = d1 - d0;
            let reach = c.r_i + c.r_j - target;
            let (qa, qb, qc) = (e.length_squared(), d0.dot(e), d0.length_squared() - reach * reach);
            if qc <= 0.0 {
                return 0.0;
            }
            if qa > 0.0 && qb < 0.0 {
                let disc = qb * qb - qa * qc;
                if disc >= 0.0 {
                    // The smaller root, in the form that does not cancel.
                    let a = qc / (-qb + disc.sqrt());
                    if a <= 1.0 {
                        return a;
                    }
                }
            }
            f64::INFINITY
        }
        Partner::Wall { .. } => {
            let (u0, u1) = (c.end_overlap(z, set), c.end_overlap(trial, set));
            if u1 > target && u1 > u0 {
                ((target - u0) / (u1 - u0)).clamp(0.0, 1.0)
            } else {
                f64::INFINITY
            }
        }
    }
}

/// How many times a round of [`NetworkSolver::newton`] steps into a contact's touch past a
/// merit that rises across it.
const TOUCH_CROSSINGS: u32 = 8;

/// A contact's effective radius `R*`, m (the sphere's radius on a wall).
#[inline]
fn effective_radius(c: &Contact) -> f64 {
    if c.r_j.is_finite() {
        c.r_i * c.r_j / (c.r_i + c.r_j)
    } else {
        c.r_i
    }
}

/// The mean tangent of the contacts of `lin` that touch (overlap above 0), N/m: what the drag
/// is a fraction of (a contact apart carries no stiffness).
fn touching_mean_tangent(lin: &[Linear]) -> f64 {
    let [s, c] = par::sum(lin.len(), |k| {
        if lin[k].overlap > 0.0 {
            [lin[k].tangent, 1.0]
        } else {
            [0.0, 0.0]
        }
    });
    if c > 0.0 { s / c } else { 0.0 }
}

/// How many CG iterations a Newton update's solve takes at `linear_tolerance` before it may
/// stop at the looser test of [`NetworkSolver::update_stop`].
const LOOSE_AFTER: u32 = 50;

/// The fraction of the balance's target that a looser solve leaves in its residual.
const LOOSE_MARGIN: f64 = 0.1;

/// The loosest relative tolerance of a Newton update's solve.
const LOOSE_CAP: f64 = 1e-2;

/// How many times the last Newton update must have lowered `|G|` for the next solve to stop
/// at the looser test.
const LOOSE_GUARD: f64 = 10.0;

/// Whether a Newton update's solve starts from the last update's solution (scaled to the
/// multiple nearest the new solution, [`linear::Stop`]) rather than from 0: where the last
/// solve took at least [`LOOSE_AFTER`] iterations (`last_iterations`). The next update's
/// right-hand side is mostly what the last solve left, in the directions block Jacobi
/// resolves slowest, and the last solution holds some of them: on the pressed random packing
/// of 10 000 spheres the start leaves 5 % to 99 % of the right-hand side and the first 5 steps
/// take 15 % fewer CG iterations (`docs/performance.md`). A solve of a few spheres converges
/// before [`LOOSE_AFTER`] and keeps its start from 0, and its bits.
fn warm_start(last_iterations: Option<u32>) -> bool {
    last_iterations.is_some_and(|it| it >= LOOSE_AFTER)
}

/// Why a step's balance was not found.
pub(super) type Failure = (&'static str, u32, u64);

/// What a step changes, kept at its start in buffers reused from step to step: the second
/// half step runs on the solver itself, and a refused step goes back to this.
#[derive(Debug, Clone)]
pub(super) struct Start<S, T> {
    pub position: Vec<DVec3>,
    velocity: Vec<DVec3>,
    force: Vec<DVec3>,
    pub domain: Domain,
    pub walls: Vec<crate::solver::Wall>,
    states: Vec<S>,
    wall_states: Vec<Vec<T>>,
    pair_forces: Vec<f64>,
    velocity_border: Vec<f64>,
    strain_rate: f64,
    time: f64,
    /// The step the solver was to try (before the step limits).
    pub dt: f64,
    stats: super::observe::Stats,
    /// Per contact key (the pair index, or `pairs + wall n + particle` for a wall contact),
    /// the index of that contact in the full step's set, `u32::MAX` if it is not there.
    index: Vec<u32>,
}

/// A contact's key: its pair index, or after the `pairs` its (wall, particle) over `n`
/// particles.
#[inline]
fn key(c: &Contact, pairs: usize, n: usize) -> usize {
    match c.partner {
        Partner::Particle { pair, .. } => pair as usize,
        Partner::Wall { wall, .. } => pairs + wall as usize * n + c.i as usize,
    }
}

impl<S, T> Default for Start<S, T> {
    fn default() -> Self {
        Self {
            position: Vec::new(),
            velocity: Vec::new(),
            force: Vec::new(),
            domain: Domain::unbounded(),
            walls: Vec::new(),
            states: Vec::new(),
            wall_states: Vec::new(),
            pair_forces: Vec::new(),
            velocity_border: Vec::new(),
            strain_rate: 0.0,
            time: 0.0,
            dt: 0.0,
            stats: super::observe::Stats::default(),
            index: Vec::new(),
        }
    }
}

impl<S: Copy, T: Copy> Start<S, T> {
    /// Indexes the contacts of the full step `big` by key (`pairs` listed pairs, `n`
    /// particles, `walls` walls).
    fn index_contacts(&mut self, big: &Solution, pairs: usize, n: usize, walls: usize) {
        self.index.resize(pairs + walls * n, u32::MAX);
        for (k, c) in big.set.contacts.iter().enumerate() {
            self.index[key(c, pairs, n)] = k as u32;
        }
    }

    /// Clears the index of [`index_contacts`](Self::index_contacts).
    fn clear_index(&mut self, big: &Solution, pairs: usize, n: usize) {
        for c in &big.set.contacts {
            self.index[key(c, pairs, n)] = u32::MAX;
        }
    }

    /// The full step's contact of the same key as `c`, if it has one.
    #[inline]
    fn in_big(&self, c: &Contact, pairs: usize, n: usize) -> Option<usize> {
        let k = self.index[key(c, pairs, n)];
        (k != u32::MAX).then_some(k as usize)
    }

    /// Keeps the state of `net`.
    pub fn save<L, W>(&mut self, net: &NetworkSolver<L, W>)
    where
        L: ContactModel<State = S>,
        W: ContactModel<State = T>,
    {
        self.position.clone_from(&net.particles.position);
        self.velocity.clone_from(&net.particles.velocity);
        self.force.clone_from(&net.particles.force);
        self.domain = net.domain;
        self.walls.clone_from(&net.walls);
        self.states.clone_from(&net.states);
        self.wall_states.resize_with(net.wall_states.len(), Vec::new);
        for (a, b) in self.wall_states.iter_mut().zip(&net.wall_states) {
            a.clone_from(b);
        }
        self.pair_forces.clone_from(&net.pair_forces);
        self.velocity_border.clone_from(&net.velocity_border);
        self.strain_rate = net.strain_rate;
        self.time = net.time;
        self.dt = net.dt;
        self.stats = net.stats;
    }

    /// Puts the kept state back into `net`.
    pub fn restore<L, W>(&self, net: &mut NetworkSolver<L, W>)
    where
        L: ContactModel<State = S>,
        W: ContactModel<State = T>,
    {
        net.particles.position.clone_from(&self.position);
        net.particles.velocity.clone_from(&self.velocity);
        net.particles.force.clone_from(&self.force);
        net.domain = self.domain;
        net.walls.clone_from(&self.walls);
        net.states.clone_from(&self.states);
        for (a, b) in net.wall_states.iter_mut().zip(&self.wall_states) {
            a.clone_from(b);
        }
        net.pair_forces.clone_from(&self.pair_forces);
        net.velocity_border.clone_from(&self.velocity_border);
        net.strain_rate = self.strain_rate;
        net.time = self.time;
        net.dt = self.dt;
        net.stats = self.stats;
    }
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// The contacts admitted to a step from the current configuration: those touching at its
    /// start (overlap above `smallest_overlap` of the effective radius).
    pub(super) fn contact_set(&self, dt: f64) -> ContactSet {
        let (contacts, _) = self.step_contacts(dt, false);
        self.set_of(contacts, None)
    }

    /// The contacts touching at the start of a step of `dt` and, with `candidates`, those that
    /// may close inside it (every other listed pair, every other sphere on each wall, marked
    /// `closing`).
    fn step_contacts(&self, dt: f64, candidates: bool) -> (Vec<Contact>, Vec<Contact>) {
        let p = &self.particles;
        let pairs = self.list.pairs();
        let (mut contacts, mut apart) = (Vec::new(), Vec::new());
        let floor = self.params.smallest_overlap;
        for (k, pair) in pairs.iter().enumerate() {
            if self.is_released(k) {
                continue;
            }
            let (i, j) = (pair.i as usize, pair.j as usize);
            let d0 = p.position[j] + self.domain.shift(pair.image) - p.position[i];
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let u0 = ri + rj - d0.length();
            let touching = u0 > floor * (ri * rj / (ri + rj));
            if touching || candidates {
                let c = Contact {
                    i: pair.i,
                    partner: Partner::Particle {
                        j: pair.j,
                        pair: k as u32,
                    },
                    d0,
                    u0,
                    r_i: ri,
                    r_j: rj,
                    m_i: p.mass[i],
                    m_j: p.mass[j],
                    prescribed: 0.0,
                    closing: !touching,
                };
                if touching { contacts.push(c) } else { apart.push(c) }
            }
        }
        let mut border = 0u32;
        for (w, wall) in self.walls.iter().enumerate() {
            let (b, prescribed) = match wall.motion {
                WallMotion::Servo { .. } => {
                    border += 1;
                    (border - 1, 0.0)
                }
                WallMotion::Fixed => (u32::MAX, 0.0),
                WallMotion::Velocity(v) => (u32::MAX, v * dt),
            };
            for i in 0..p.len() {
                let u0 = p.radius[i] - (p.position[i] - wall.point).dot(wall.normal);
                let touching = u0 > floor * p.radius[i];
                if touching || candidates {
                    let c = Contact {
                        i: i as u32,
                        partner: Partner::Wall {
                            wall: w as u32,
                            border: b,
                        },
                        d0: wall.normal,
                        u0,
                        r_i: p.radius[i],
                        r_j: f64::INFINITY,
                        m_i: p.mass[i],
                        m_j: f64::INFINITY,
                        prescribed,
                        closing: !touching,
                    };
                    if touching { contacts.push(c) } else { apart.push(c) }
                }
            }
        }
        (contacts, apart)
    }

    /// The set of `contacts`, the box unknown scaled by `ell` (m; `None`: the mean centre
    /// distance of the contacts).
    fn set_of(&self, contacts: Vec<Contact>, ell: Option<f64>) -> ContactSet {
        let servo_walls = self
            .walls
            .iter()
            .filter(|w| matches!(w.motion, WallMotion::Servo { .. }))
            .count();
        let with_box = self.params.box_stress.is_some();
        let ell = ell.unwrap_or_else(|| {
            if with_box {
                let [s, c] = par::sum(contacts.len(), |k| [contacts[k].d0.length(), 1.0]);
                if c > 0.0 { s / c } else { 1.0 }
            } else {
                1.0
            }
        });
        ContactSet::new(contacts, self.particles.len(), servo_walls, with_box, ell)
    }

    /// The balance at the end of a step of `dt` from the current configuration, starting
    /// from the unknowns `z`, with the contacts that close inside the step.
    ///
    /// The set starts with the contacts touching at the step's start. After each balance
    /// ([`newton`](Self::newton)), every other listed pair and sphere on a wall whose
    /// end-of-step overlap is above `smallest_overlap` joins the set as a closing contact
    /// (from the state that carries no force at first touch, its rate from `max(u0, 0)`), and
    /// the balance is solved again from where it stood; at most [`CLOSING_ROUNDS`] times.
    pub(super) fn solve(&self, dt: f64, z: Vector) -> Result<Solution, Failure> {
        let t1 = self.time + dt;
        let step =
            Step::new(dt, t1, self.params.temperature.value(t1)).map_err(|_| ("invalid step", 0, 0))?;
        let mut law = self.law.clone();
        law.prepare(&step);
        let mut wall_law = self.wall_law.clone();
        wall_law.prepare(&step);
        let (mut contacts, mut apart) = self.step_contacts(dt, true);
        let mut set = self.set_of(contacts.clone(), None);
        let ell = set.ell;
        let floor = self.params.smallest_overlap;
        let (mut z, mut drag) = (z, None);
        let (mut newton, mut linear_its, mut times) = (0u32, 0u64, [0.0; 3]);
        for round in 0.. {
            let outcome = self
                .newton((&law, &wall_law), set, &apart, &step, z, drag)
                .map_err(|(why, nw, li)| (why, nw + newton, li + linear_its))?;
            let closing = match outcome {
                Outcome::Balanced(mut sol) => {
                    newton += sol.newton;
                    linear_its += sol.linear;
                    for (t, s) in times.iter_mut().zip(&sol.times) {
                        *t += s;
                    }
                    let closing: Vec<usize> = (0..apart.len())
                        .filter(|&k| {
                            let c = &apart[k];
                            c.end_overlap(&sol.z, &sol.set) > floor * effective_radius(c)
                        })
                        .collect();
                    if closing.is_empty() {
                        sol.newton = newton;
                        sol.linear = linear_its;
                        sol.times = times;
                        return Ok(sol);
                    }
                    drag = Some(sol.drag);
                    z = sol.z;
                    closing
                }
                Outcome::Closing(c) => {
                    newton += c.newton;
                    linear_its += c.linear;
                    for (t, s) in times.iter_mut().zip(&c.times) {
                        *t += s;
                    }
                    drag = Some(c.drag);
                    z = c.z;
                    c.closing
                }
            };
            if round >= CLOSING_ROUNDS || newton > self.params.max_newton_iterations {
                return Err(("contacts kept closing inside the step", newton, linear_its));
            }
            // `closing` is ascending: move those contacts from `apart` into the set.
            for &k in closing.iter().rev() {
                contacts.push(apart.swap_remove(k));
            }
            set = self.set_of(contacts.clone(), Some(ell));
        }
        unreachable!("the loop returns")
    }

    /// Newton's method for the balance at the end of `step` on the contacts `set`, starting
    /// from the unknowns `z`; `drag` the step's drag (`None`: from the touching contacts'
    /// tangents at the start).
    ///
    /// Each update is the Newton direction `A dz = G`, limited so that no overlap changes by
    /// more than a tenth of the smallest radius and no fresh neck goes past the overlap where
    /// its force reaches 0 ([`neck_limit`](Self::neck_limit)), then shortened by a backtracking
    /// line search on the squared residual `|G|^2` (halved until it decreases by at least
    /// `1e-4 alpha |G|^2`, [`LINE_SEARCH_HALVINGS`] times and on while the update moves an
    /// overlap by more than the round-off of the positions): a contact that opens or
    /// closes, or a law's clip, makes the balance only piecewise smooth, and a full Newton step
    /// across such a kink can cycle (measured on the hot-pressing hand-over: a period-4 cycle
    /// of contacts opening and closing). A direction along which no shortening lowers
    /// `|G|^2` refuses the step (it is retried shorter).
    fn newton(
        &self,
        (law, wall_law): (&L, &W),
        set: ContactSet,
        apart: &[Contact],
        step: &Step,
        mut z: Vector,
        drag: Option<f64>,
    ) -> Result<Outcome, Failure> {
        let floor = self.params.smallest_overlap;
        let t1 = step.time();
        let n = self.particles.len();
        let borders = set.borders();
        if z.p.len() != n || z.b.len() != borders {
            z = Vector::zeros(n, borders);
        }
        let wall_targets: Vec<f64> = self
            .walls
            .iter()
            .filter_map(|w| match &w.motion {
                WallMotion::Servo { pressure, .. } => Some(pressure.value(t1) * w.area),
                _ => None,
            })
            .collect();
        let sigma = self.params.box_stress.as_ref().map_or(0.0, |s| s.value(t1));
        let r_min = self
            .particles
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        // The round-off of the positions, m: a balance finer than `k_c` times it is noise.
        let position_scale = par::max(n, |i| self.particles.position[i].abs().max_element())
            + self.particles.radius.iter().copied().fold(0.0, f64::max);
        let ctx = BalanceContext {
            law,
            wall_law,
            set: &set,
            step,
            wall_targets: &wall_targets,
            sigma,
            volume0: self.volume_of(&self.domain),
            position_roundoff: 4.0 * f64::EPSILON * position_scale,
        };
        let (mut lin, mut g, mut dz) = (Vec::new(), Vector::default(), Vector::default());
        let (mut trial_lin, mut trial_g, mut trial_z) = (Vec::new(), Vector::default(), Vector::default());
        let (mut newton, mut linear_its, mut crossings) = (0u32, 0u64, 0u32);
        let mut times = [0.0; 3];
        // `|G|^2` where the last update was solved (see `update_stop`).
        let mut last_merit = None;
        // The CG iterations of the last update's solve (see `warm_start`).
        let mut last_iterations = None;
        // The start: the predictor `z`, or no motion if that is nearer the balance (after a
        // step across a jump the last velocities carry the jump and predict it again).
        let mut balance = self.balance_at(&ctx, &z, drag, &mut lin, &mut g, &mut times);
        let drag = balance.drag;
        if z.p.iter().any(|v| *v != DVec3::ZERO) || z.b.iter().any(|v| *v != 0.0) {
            trial_z = Vector::zeros(n, borders);
            let at_rest = self.balance_at(
                &ctx,
                &trial_z,
                Some(drag),
                &mut trial_lin,
                &mut trial_g,
                &mut times,
            );
            if at_rest.merit < balance.merit {
                std::mem::swap(&mut z, &mut trial_z);
                std::mem::swap(&mut lin, &mut trial_lin);
                std::mem::swap(&mut g, &mut trial_g);
                balance = at_rest;
            }
        }
        loop {
            if !(balance.residual.is_finite() && balance.stress_error.is_finite()) {
                return Err(("a force or the residual is not finite", newton, linear_its));
            }
            if balance.converged(self.params.newton_tolerance) {
                return Ok(Outcome::Balanced(Solution {
                    set,
                    lin,
                    z,
                    step: *step,
                    newton,
                    linear: linear_its,
                    residual: balance.residual,
                    stress_error: balance.stress_error,
                    times,
                    drag,
                }));
            }
            if newton >= self.params.max_newton_iterations {
                return Err(("Newton's method did not converge", newton, linear_its));
            }
            newton += 1;
            let clock = Instant::now();
            let mut op = Operator::new(&set, &lin, drag, 0.0);
            times[1] += clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let mut stop = self.update_stop(&ctx, &balance, &z, &lin, last_merit);
            stop.warm = warm_start(last_iterations);
            last_merit = Some(balance.merit);
            let solved = linear::pcg_stop(&mut op, &g, &mut dz, stop, self.params.max_linear_iterations);
            last_iterations = Some(solved.iterations);
            times[2] += clock.elapsed().as_secs_f64();
            linear_its += u64::from(solved.iterations);
            // Limit the update: no overlap moves by more than a tenth of the smallest radius.
            let du = par::max(lin.len(), |k| {
                set.contacts[k].gradient_dot(&lin[k], &dz, &set).abs()
            });
            if !du.is_finite() {
                return Err(("the linear solve gave a non-finite update", newton, linear_its));
            }
            let mut alpha = if du > 0.1 * r_min { 0.1 * r_min / du } else { 1.0 };
            // A fresh neck pulled shut: no further than where its force first reaches 0.
            if let Some(a) = self.neck_limit(&ctx, &lin, &dz, alpha) {
                alpha = a;
            }
            // A contact apart would close along the update: go as far as the first touch and
            // hand the contacts touching there back, to be added to the set.
            if let Some((first, closing)) = first_touch(apart, &z, &dz, alpha, &set, floor) {
                z.axpy(first, &dz);
                return Ok(Outcome::Closing(Closing {
                    z,
                    drag,
                    closing,
                    newton,
                    linear: linear_its,
                    times,
                }));
            }
            // Backtracking on |G|^2.
            let mut halvings = 0;
            loop {
                trial_z.clone_from(&z);
                trial_z.axpy(alpha, &dz);
                let mut trial = self.balance_at(
                    &ctx,
                    &trial_z,
                    Some(drag),
                    &mut trial_lin,
                    &mut trial_g,
                    &mut times,
                );
                let mut descends = trial.merit <= (1.0 - 1e-4 * alpha) * balance.merit
                    || trial.converged(self.params.newton_tolerance);
                // A contact of the set that is apart at `z` and closes along the update: its
                // force jumps as it touches (a fresh neck's sintering force), and the merit rises
                // across the jump, however short the update. Step just past its touch instead.
                if !descends
                    && halvings == 0
                    && crossings < TOUCH_CROSSINGS
                    && let Some(a) = self.touch_crossing(&set, &lin, &z, &trial_z)
                {
                    trial_z.clone_from(&z);
                    trial_z.axpy(a * alpha, &dz);
                    trial = self.balance_at(
                        &ctx,
                        &trial_z,
                        Some(drag),
                        &mut trial_lin,
                        &mut trial_g,
                        &mut times,
                    );
                    crossings += 1;
                    descends = true;
                }
                if descends && trial.residual.is_finite() {
                    std::mem::swap(&mut z, &mut trial_z);
                    std::mem::swap(&mut lin, &mut trial_lin);
                    std::mem::swap(&mut g, &mut trial_g);
                    balance = trial;
                    break;
                }
                // Past the halvings, on while the update still moves an overlap by more than
                // the round-off of the positions.
                if halvings >= LINE_SEARCH_HALVINGS && alpha * du <= ctx.position_roundoff {
                    return Err((
                        "the line search found no update that lowers the residual",
                        newton,
                        linear_its,
                    ));
                }
                halvings += 1;
                alpha *= 0.5;
            }
        }
    }

    /// When the linear solve of a Newton update at `z` (its `balance`, `lin`) stops: at the
    /// solver's `linear_tolerance`; a solve still running after [`LOOSE_AFTER`] iterations
    /// also stops once its residual is [`LOOSE_MARGIN`] of what the balance needs
    /// ([`balance_target`]; at most [`LOOSE_CAP`] relative), if the last update (`|G|^2` was
    /// `last_merit` where it was solved) lowered `|G|` at least [`LOOSE_GUARD`]-fold: then
    /// Newton is in its fast convergence and the linear model's residual is the next
    /// iterate's, so the update lands in balance with a tenth to spare and solving further
    /// only moves it within the balance. On the pressed random packing of 10 000 spheres
    /// the last update of a solve took 189 to 1123 CG iterations to reach `linear_tolerance`
    /// from a residual 2 to 1000 times above the balance (`docs/performance.md`, *Where the
    /// CG iterations go*); a solve of a few spheres converges before [`LOOSE_AFTER`] and is
    /// not changed.
    fn update_stop(
        &self,
        ctx: &BalanceContext<'_, L, W>,
        balance: &Balance,
        z: &Vector,
        lin: &[Linear],
        last_merit: Option<f64>,
    ) -> linear::Stop {
        let mut stop = linear::Stop::at(self.params.linear_tolerance);
        let norm = balance.merit.sqrt();
        if !(norm > 0.0 && last_merit.is_some_and(|m| balance.merit * LOOSE_GUARD * LOOSE_GUARD <= m)) {
            return stop;
        }
        let set = ctx.set;
        let strain = set.box_border.map_or(0.0, |b| z.b[b] / set.ell);
        let volume = ctx.volume0 * (1.0 + strain).powi(3);
        let target = balance_target(
            self.params.newton_tolerance.max(balance.floor),
            force_scale(lin, ctx.wall_targets),
            set.box_border.map(|_| {
                (
                    balance.stress_tolerance.max(balance.stress_floor),
                    set.ell,
                    volume,
                )
            }),
        );
        stop.loose = stop.relative.max((LOOSE_MARGIN * target / norm).min(LOOSE_CAP));
        stop.after = LOOSE_AFTER;
        stop
    }

    /// The longest fraction of the update `dz` (at most `alpha`) that takes no contact in
    /// tension at `z` (`lin` its evaluation there) past the overlap at which its force
    /// reaches 0, for the contacts whose linearisation does not see that point: the update
    /// grows their overlap by more than the overlap itself and their tangent predicts that
    /// they stay in tension at `alpha`, yet the law's force at the end of the update is not
    /// tension (`None`: no such contact).
    ///
    /// A sintering neck at its touch is such a contact: its force is the driving force
    /// `-F_s(0)` wherever its relaxation time `eta/k_n` (`eta ~ a^4`) is far below the step, and
    /// its tangent about 0 (the driving force's slope `dF_s/du ~ 1/a` is negative and cut at
    /// 0), while its force rises steeply through 0 at the overlap where that relaxation time
    /// reaches the step (measured on the pressed 10k packing at `dt = 9.1e-8` s: `-1.863e-4` N
    /// at `1e-17` m, `+2.0e-6` N at `2.4e-10` m). On a sphere that no other contact holds along
    /// that neck's normal the Newton update is set by the drag alone, `F_s(0)/(c_d/dt)`
    /// (there: 14.7 m), and the update limit of a tenth of the smallest radius moves the
    /// sphere into other contacts long before the neck's own balance is found
    /// (`docs/network.md`, *Fresh necks in the Newton update*).
    ///
    /// The overlap where the force reaches 0 is found along the contact's own coordinate
    /// (`u + a g . dz` to first order, the rate from the step's start as in the evaluation),
    /// by bisection on its logarithm to 1 %; the update stops just past it.
    fn neck_limit(
        &self,
        ctx: &BalanceContext<'_, L, W>,
        lin: &[Linear],
        dz: &Vector,
        alpha: f64,
    ) -> Option<f64> {
        let set = ctx.set;
        let mut limit: Option<f64> = None;
        for (c, l) in set.contacts.iter().zip(lin) {
            let s = c.gradient_dot(l, dz, set);
            let du = alpha * s;
            let f = l.force.total;
            if !(f < 0.0 && s > 0.0 && du > l.overlap.max(0.0) && f + l.tangent * du < 0.0) {
                continue;
            }
            let end = l.overlap + du;
            if self.force_at(ctx, c, end) < 0.0 {
                continue;
            }
            // F(lo) < 0 <= F(hi).
            let (mut lo, mut hi) = (l.overlap, end);
            for _ in 0..64 {
                if hi <= 1.01 * lo {
                    break;
                }
                let mid = if lo > 0.0 {
                    (lo * hi).sqrt()
                } else {
                    0.5 * (lo + hi)
                };
                if self.force_at(ctx, c, mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let a = (hi - l.overlap) / s;
            limit = Some(limit.map_or(a, |m: f64| m.min(a)));
        }
        limit
    }

    /// The force of contact `c` (N) at the end-of-step overlap `u` (m), its rate from the
    /// step's start, from its state at the step's start (as [`assembly::evaluate`]).
    fn force_at(&self, ctx: &BalanceContext<'_, L, W>, c: &Contact, u: f64) -> f64 {
        let step = ctx.step;
        let rate = (u - c.u0.max(0.0)) / step.dt();
        match c.partner {
            Partner::Particle { pair, .. } => {
                let kin = Kinematics::new(u, rate, c.r_i, c.r_j, c.m_i, c.m_j);
                let mut s = if c.closing {
                    c.touching_state(ctx.law, step)
                } else {
                    self.states[pair as usize]
                };
                ctx.law.evaluate(&kin, &mut s, step).total
            }
            Partner::Wall { wall, .. } => {
                let kin = Kinematics {
                    overlap: u,
                    normal_velocity: rate,
                    effective_radius: c.r_i,
                    effective_mass: c.m_i,
                    min_radius: c.r_i,
                };
                let mut s = if c.closing {
                    c.touching_state(ctx.wall_law, step)
                } else {
                    self.wall_states[wall as usize][c.i as usize]
                };
                ctx.wall_law.evaluate(&kin, &mut s, step).total
            }
        }
    }

    /// The fraction of the way from `z` to `trial` just past the first touch of a contact of
    /// `set` apart at `z` (`lin` its evaluation there), `None` if none touches by `trial`.
    /// "Just past": the overlap `2 smallest_overlap R*`, at least `1e-12 R*`.
    fn touch_crossing(&self, set: &ContactSet, lin: &[Linear], z: &Vector, trial: &Vector) -> Option<f64> {
        let floor = self.params.smallest_overlap;
        let mut first = f64::INFINITY;
        for (c, l) in set.contacts.iter().zip(lin) {
            if l.overlap <= 0.0 {
                let target = (2.0 * floor).max(1e-12) * effective_radius(c);
                first = first.min(touch_fraction(c, z, trial, set, target));
            }
        }
        first.is_finite().then_some(first)
    }

    /// Evaluates every contact at `z` (into `lin`), the residual (into `g`) and how far it
    /// is from the balance. `drag` is the step's drag, `None` to set it from these tangents.
    fn balance_at(
        &self,
        ctx: &BalanceContext<'_, L, W>,
        z: &Vector,
        drag: Option<f64>,
        lin: &mut Vec<Linear>,
        g: &mut Vector,
        times: &mut [f64; 3],
    ) -> Balance {
        let set = ctx.set;
        let clock = Instant::now();
        assembly::evaluate(
            ctx.law,
            ctx.wall_law,
            set,
            &self.states,
            &self.wall_states,
            z,
            ctx.step,
            lin,
        );
        times[0] += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let drag =
            drag.unwrap_or_else(|| regularise::drag(self.params.drag_ratio, touching_mean_tangent(lin)));
        let strain = set.box_border.map_or(0.0, |b| z.b[b] / set.ell);
        let volume = ctx.volume0 * (1.0 + strain).powi(3);
        let loads = Loads {
            drag,
            wall_targets: ctx.wall_targets,
            box_target: 3.0 * volume * ctx.sigma,
        };
        assembly::residual(set, lin, z, &loads, g);
        let force_scale = force_scale(lin, ctx.wall_targets);
        let n = g.p.len();
        let box_b = set.box_border;
        let worst = par::max(n, |i| g.p[i].length()).max(
            (0..set.borders())
                .filter(|&b| Some(b) != box_b)
                .fold(0.0, |m: f64, b| m.max(g.b[b].abs())),
        );
        let residual = worst / force_scale;
        let stress_error = box_b.map_or(0.0, |b| (g.b[b] * set.ell / (3.0 * volume)).abs());
        let k_max = par::max(lin.len(), |k| lin[k].tangent);
        let floor = k_max * ctx.position_roundoff / force_scale;
        // The same round-off in the mean stress: `sqrt(N)` contacts of `k_max eps |x| |d|`;
        // and the box's own resolution: one unit in the last place of `1 + eps` moves every
        // pair's overlap by `eps |d|` at once, the stress by `eps sum k_c d_c^2 / (3V)`.
        let [k_d2] = par::sum(lin.len(), |k| {
            [lin[k].tangent * lin[k].distance * lin[k].distance]
        });
        let stress_floor = (k_max * 0.25 * ctx.position_roundoff * set.ell * (lin.len() as f64).sqrt())
            .max(f64::EPSILON * k_d2)
            / (3.0 * volume);
        let merit = g.dot(g);
        times[1] += clock.elapsed().as_secs_f64();
        let stress_tolerance = 1e-9 * ctx.sigma.abs().max(1.0);
        Balance {
            residual,
            stress_error,
            floor,
            stress_tolerance,
            stress_floor,
            merit,
            drag,
        }
    }

    /// Volume of the periodic box, m^3 (`INFINITY` if some axis is not periodic).
    pub(super) fn volume_of(&self, domain: &Domain) -> f64 {
        if domain.periodic() == [true; 3] {
            domain.period().element_product()
        } else {
            f64::INFINITY
        }
    }

    /// Moves the configuration to the end of the converged step `sol`.
    pub(super) fn apply(&mut self, sol: &Solution) {
        let dt = sol.step.dt();
        let mut law = self.law.clone();
        law.prepare(&sol.step);
        let mut wall_law = self.wall_law.clone();
        wall_law.prepare(&sol.step);
        assembly::advanced_states(
            &law,
            &wall_law,
            &sol.set,
            &mut self.states,
            &mut self.wall_states,
            &sol.z,
            &sol.step,
        );
        let strain = sol.set.box_border.map_or(0.0, |b| sol.z.b[b] / sol.set.ell);
        let lo = self.domain.lo();
        let scale = 1.0 + strain;
        for (i, x) in self.particles.position.iter_mut().enumerate() {
            let dx = sol.z.p[i];
            *x = if sol.set.box_border.is_some() {
                lo + scale * (*x - lo) + dx
            } else {
                *x + dx
            };
            self.particles.velocity[i] = dx / dt;
        }
        if sol.set.box_border.is_some() {
            let hi = lo + scale * (self.domain.hi() - lo);
            if let Ok(d) = Domain::new(lo, hi, self.domain.periodic()) {
                self.domain = d;
            }
        }
        self.strain_rate = strain / dt;
        let mut border = 0;
        let mut wall_force = vec![DVec3::ZERO; self.walls.len()];
        for (c, l) in sol.set.contacts.iter().zip(&sol.lin) {
            if let Partner::Wall { wall, .. } = c.partner {
                wall_force[wall as usize] -= l.force.total * l.normal;
            }
        }
        for (w, wall) in self.walls.iter_mut().enumerate() {
            let ds = match wall.motion {
                WallMotion::Servo { .. } => {
                    border += 1;
                    sol.z.b[border - 1]
                }
                WallMotion::Fixed => 0.0,
                WallMotion::Velocity(v) => v * dt,
            };
            wall.speed = ds / dt;
            wall.point += wall.normal * ds;
            wall.force = wall_force[w];
        }
        for (v, b) in self.velocity_border.iter_mut().zip(&sol.z.b) {
            *v = b / dt;
        }
        // The contact forces on each particle (the drag apart): the balance's remainder.
        let set = &sol.set;
        let lin = &sol.lin;
        par::for_each_chunk(&mut self.particles.force, |start, chunk| {
            for (k, f) in chunk.iter_mut().enumerate() {
                let i = start + k;
                let mut s = DVec3::ZERO;
                for &(c, end) in &set.incident[set.offsets[i] as usize..set.offsets[i + 1] as usize] {
                    let contact = &set.contacts[c as usize];
                    s -= lin[c as usize].force.total * contact.particle_gradient(&lin[c as usize], end);
                }
                *f = s;
            }
        });
        self.time = sol.step.time();
        self.stats = self.stats_of(sol);
    }

    /// Takes one accepted step, ending at most at `t_limit`.
    pub(super) fn advance(&mut self, t_limit: f64) -> Result<(), NetworkError> {
        let mut rejected = 0u32;
        let (mut newton, mut linear_its) = (0u32, 0u64);
        let mut times = [0.0; 3];
        let mut reason = "";
        let mut last_refusal = None;
        loop {
            let mut dt = self.dt;
            if let Some(m) = self.params.max_step {
                dt = dt.min(m);
            }
            let last = self.time + dt >= t_limit;
            if last {
                dt = t_limit - self.time;
            }
            if dt.is_nan()
                || dt <= 4.0 * f64::EPSILON * self.time.abs().max(f64::MIN_POSITIVE)
                || rejected > 200
            {
                return Err(NetworkError::NoBalance {
                    time: self.time,
                    dt,
                    reason: if reason.is_empty() {
                        "the step fell below the round-off of the time"
                    } else {
                        reason
                    },
                });
            }
            self.release_opening(dt);
            self.activate_fresh()?;
            let predictor = |h: f64| Vector {
                p: self.particles.velocity.iter().map(|v| *v * h).collect(),
                b: self.velocity_border.iter().map(|v| v * h).collect(),
            };
            let outcome = self.solve(dt, predictor(dt)).and_then(|big| {
                let half = self.solve(0.5 * dt, predictor(0.5 * dt))?;
                Ok((big, half))
            });
            let (big, half) = match outcome {
                Ok(o) => o,
                Err((why, nw, li)) => {
                    reason = why;
                    newton += nw;
                    linear_its += li;
                    rejected += 1;
                    self.dt = 0.25 * dt;
                    continue;
                }
            };
            // The second half step starts from the first's end: keep what a step changes, to
            // go back to it if the step is refused.
            let mut start = std::mem::take(&mut self.start);
            start.save(self);
            self.apply(&half);
            let two = match self
                .activate_fresh()
                .map_err(|_| ("invalid step", 0, 0))
                .and_then(|()| self.solve(0.5 * dt, half.z.clone()))
            {
                Ok(two) => two,
                Err((why, nw, li)) => {
                    start.restore(self);
                    self.start = start;
                    reason = why;
                    newton += nw;
                    linear_its += li;
                    rejected += 1;
                    self.dt = 0.25 * dt;
                    continue;
                }
            };
            for s in [&big, &half, &two] {
                newton += s.newton;
                linear_its += s.linear;
                for (t, st) in times.iter_mut().zip(&s.times) {
                    *t += st;
                }
            }
            let (pairs, n) = (self.list.pairs().len(), self.particles.len());
            start.index_contacts(&big, pairs, n, self.walls.len());
            let err = self.error_estimate(&start, &big, &two);
            let (accepted, next) = self.controller.next(err, dt);
            // A jump in the solution (see `across_a_jump`): the two half steps, balanced, are
            // taken as they are, not extrapolated, and the step is kept.
            let jump = !accepted && across_a_jump(last_refusal, dt, err);
            if !accepted && !jump {
                start.clear_index(&big, pairs, n);
                start.restore(self);
                self.start = start;
                rejected += 1;
                reason = "the error estimate stayed above the tolerance";
                last_refusal = Some((dt, err));
                self.dt = next;
                continue;
            }
            let next = if jump { dt } else { next };
            self.apply(&two);
            let (residual, stress_error) = if self.params.extrapolate && !jump {
                // The two half steps, balanced, kept: the extrapolation is taken only where
                // its contacts can carry its forces.
                let mut balanced = std::mem::take(&mut self.balanced);
                balanced.save(self);
                let (two_residual, two_stress) = (two.residual, two.stress_error);
                let (iterations, seconds) = self.extrapolate(&start, &big, two);
                times[2] += seconds;
                linear_its += u64::from(iterations);
                let out = if self.report.residual
                    > EXTRAPOLATION_IMBALANCE * self.params.newton_tolerance.max(two_residual)
                {
                    balanced.restore(self);
                    (two_residual, two_stress)
                } else {
                    (self.report.residual, self.report.stress_error)
                };
                self.balanced = balanced;
                out
            } else {
                (two.residual, two.stress_error)
            };
            start.clear_index(&big, pairs, n);
            self.start = start;
            self.steps += 1;
            if last {
                // `time + (t_limit - time)` can fall one unit in the last place short of
                // `t_limit`: a caller stepping to `t_limit` would then be left a step below the
                // round-off of the time, which is refused.
                self.time = t_limit;
            }
            let dt_before = self.start.dt;
            self.dt = if last && next < dt_before {
                dt_before.max(next)
            } else {
                next
            };
            self.report = super::StepReport {
                residual,
                stress_error,
                newton_iterations: newton,
                linear_iterations: linear_its,
                rejected,
                error: err,
                contact_seconds: times[0],
                assembly_seconds: times[1],
                solve_seconds: times[2],
            };
            if self.list.needs_rebuild(&self.domain, &self.particles.position) {
                self.rebuild()?;
            }
            return Ok(());
        }
    }

    /// The step-doubling estimate over the tolerance: the root mean square over the contacts
    /// of the difference of a contact's end-of-step overlap between the full step and the two
    /// half steps, relative to the overlap, and at least to the mean overlap of the touching
    /// contacts (see [`ERROR_FLOOR`]); a contact apart at the end of both does not count.
    fn error_estimate(&self, start: &Start<L::State, W::State>, big: &Solution, two: &Solution) -> f64 {
        let (pairs, n) = (self.list.pairs().len(), self.particles.len());
        let [sum, count] = par::sum(two.lin.len(), |k| {
            let u = two.lin[k].overlap;
            if u > 0.0 { [u, 1.0] } else { [0.0, 0.0] }
        });
        let floor = if count > 0.0 {
            ERROR_FLOOR * sum / count
        } else {
            0.0
        };
        let (mut squares, mut counted) = (0.0f64, 0u64);
        for (c, l) in two.set.contacts.iter().zip(&two.lin) {
            if let Some(k) = start.in_big(c, pairs, n) {
                let ub = big.lin[k].overlap;
                // Apart at the end of both: free motion, no contact to be accurate about.
                if l.overlap <= 0.0 && ub <= 0.0 {
                    continue;
                }
                let scale = l.overlap.abs().max(floor).max(f64::MIN_POSITIVE);
                let e = (l.overlap - ub) / scale;
                squares += e * e;
                counted += 1;
            }
        }
        if counted == 0 {
            return 0.0;
        }
        (squares / counted as f64).sqrt() / self.params.tolerance
    }
}

/// The floor of the error estimate's scale, as a fraction of the mean overlap of the touching
/// contacts: a contact's overlap difference between the full and the two half steps counts
/// relative to its overlap, and to at least this fraction of the mean overlap, so that a
/// contact thinner than the mean is held to an absolute error of `tolerance` times the mean
/// overlap: the accuracy of the positions, and of the density, that the packing's own
/// contacts set. The contacts' errors are then summed as a root mean square, not maxed: under
/// the largest contact's error each contact that closes sets the step by its own clock (its
/// neck's error `u (dt/tau)^2` a time `tau` after its touch keeps `dt/tau` near
/// `sqrt(tolerance)`), and on a packing where contacts close all the time the steps follow the
/// youngest; under the mean one contact weighs `1/sqrt(contacts)`. On two spheres (one
/// contact) and on a lattice (all alike) the two norms agree. Measured on the free sintering
/// scene (300 spheres, 10 h at 1673 K): the largest contact's error with the floor at a
/// hundredth of the mean overlap took 200 to 300 steps per contact that closes
/// (`docs/network.md`, *The error norm*).
const ERROR_FLOOR: f64 = 1.0;

/// Whether a step of `dt` refused with the error estimate `err` (over the tolerance) crosses
/// a jump or a singularity of the solution, given the last refusal `(dt0, err0)` of the same
/// step: the step shrank at least 3-fold and the estimate fell less than in proportion to it
/// (observed order below 1, `err > err0 dt/dt0`). A smooth solution's estimate falls with the
/// square of the step (9-fold at least here); one that does not comes not from the step's
/// length but from something inside the step that no shorter step resolves. Measured on the
/// hot-pressing hand-over: a sphere pair that touches inside a step, its fresh neck carrying
/// the elastic force of its activation with a relaxation time `eta/k_n` of 1e-13 s
/// (`eta ~ a^4`), whose elastic damping gives an impulse `c_e dF/k_n` however short the step:
/// the estimate fell as `dt^(1/3)` from 1.6e-7 s down to 7e-17 s (the round-off of the time).
fn across_a_jump(last_refusal: Option<(f64, f64)>, dt: f64, err: f64) -> bool {
    last_refusal.is_some_and(|(dt0, err0)| err.is_finite() && dt <= dt0 / 3.0 && err > err0 * (dt / dt0))
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// Local extrapolation: `self` is at the end of the two half steps `two`, `start` the
    /// configuration before the step, `big` the full step from it. Positions, box and walls
    /// become `2 x_two - x_big`, every contact's force `2 F_two - F_big`, projected back onto
    /// the balance (one linear solve: the force change `k_c g_c . lambda` with `A lambda` the
    /// residual), and each contact's state is rebuilt to carry it ([`ContactModel::activate`]).
    ///
    /// Returns the projection's CG iterations and wall time (s).
    pub(super) fn extrapolate(
        &mut self,
        start: &Start<L::State, W::State>,
        big: &Solution,
        two: Solution,
    ) -> (u32, f64) {
        let lo = start.domain.lo();
        let eps_big = big.set.box_border.map_or(0.0, |b| big.z.b[b] / big.set.ell);
        for (i, x) in self.particles.position.iter_mut().enumerate() {
            let x0 = start.position[i];
            let xb = if big.set.box_border.is_some() {
                lo + (1.0 + eps_big) * (x0 - lo) + big.z.p[i]
            } else {
                x0 + big.z.p[i]
            };
            *x = 2.0 * *x - xb;
        }
        if big.set.box_border.is_some() {
            let hi_big = lo + (1.0 + eps_big) * (start.domain.hi() - lo);
            let hi = 2.0 * self.domain.hi() - hi_big;
            if let Ok(d) = Domain::new(lo, hi, self.domain.periodic()) {
                self.domain = d;
            }
        }
        let mut border = 0;
        for (w, wall) in self.walls.iter_mut().enumerate() {
            let ds = match wall.motion {
                WallMotion::Servo { .. } => {
                    border += 1;
                    big.z.b[border - 1]
                }
                WallMotion::Fixed => 0.0,
                WallMotion::Velocity(v) => v * big.step.dt(),
            };
            let p_big = start.walls[w].point + wall.normal * ds;
            wall.point = 2.0 * wall.point - p_big;
        }
        let (pairs, n) = (self.list.pairs().len(), self.particles.len());
        // Extrapolated forces at the extrapolated geometry.
        let set = &two.set;
        let mut lin = two.lin.clone();
        let p = &self.particles;
        for (c, l) in set.contacts.iter().zip(lin.iter_mut()) {
            let f_big = start
                .in_big(c, pairs, n)
                .map_or(l.force.total, |k| big.lin[k].force.total);
            l.force.total = 2.0 * l.force.total - f_big;
            match c.partner {
                Partner::Particle { j, pair } => {
                    let image = self.list.pairs().get(pair as usize).image;
                    let d = p.position[j as usize] + self.domain.shift(image) - p.position[c.i as usize];
                    l.distance = d.length();
                    l.normal = d / l.distance;
                    l.overlap = c.r_i + c.r_j - l.distance;
                }
                Partner::Wall { wall, .. } => {
                    let w = &self.walls[wall as usize];
                    l.overlap = c.r_i - (p.position[c.i as usize] - w.point).dot(w.normal);
                }
            }
        }
        // Project onto the balance: A lambda = G, F_c += k_c g_c . lambda.
        let t1 = two.step.time();
        let wall_targets: Vec<f64> = self
            .walls
            .iter()
            .filter_map(|w| match &w.motion {
                WallMotion::Servo { pressure, .. } => Some(pressure.value(t1) * w.area),
                _ => None,
            })
            .collect();
        let sigma = self.params.box_stress.as_ref().map_or(0.0, |s| s.value(t1));
        let loads = Loads {
            drag: 0.0,
            wall_targets: &wall_targets,
            box_target: 3.0 * self.volume_of(&self.domain) * sigma,
        };
        let zero = Vector::zeros(n, set.borders());
        let mut g = Vector::default();
        assembly::residual(set, &lin, &zero, &loads, &mut g);
        let drag = regularise::drag(self.params.drag_ratio, touching_mean_tangent(&lin));
        let mut lambda = Vector::default();
        let clock = Instant::now();
        // To half the balance's target (as a Newton update's last solve; no finer than the
        // two half steps' own balance): the extrapolated state is then in balance as the two
        // half steps are, and solving further only moves it within the balance (`1e-12`
        // before: a third of the CG iterations of a step on the pressed 10k packing).
        let tolerance = {
            let force_scale = force_scale(&lin, &wall_targets);
            let stress = (1e-9 * sigma.abs().max(1.0)).max(two.stress_error);
            let target = balance_target(
                self.params.newton_tolerance.max(two.residual),
                force_scale,
                set.box_border
                    .map(|_| (stress, set.ell, self.volume_of(&self.domain))),
            );
            let norm = g.dot(&g).sqrt();
            if norm > 0.0 {
                (0.5 * target / norm).clamp(1e-12, self.params.linear_tolerance)
            } else {
                1e-12
            }
        };
        let projection = {
            let mut op = Operator::new(set, &lin, drag, 0.0);
            linear::pcg(
                &mut op,
                &g,
                &mut lambda,
                tolerance,
                self.params.max_linear_iterations,
            )
        };
        let projection = (projection.iterations, clock.elapsed().as_secs_f64());
        let dt = two.step.dt();
        let mut law = self.law.clone();
        law.prepare(&two.step);
        let mut wall_law = self.wall_law.clone();
        wall_law.prepare(&two.step);
        for (c, l) in set.contacts.iter().zip(lin.iter_mut()) {
            let force = l.force.total + l.tangent * c.gradient_dot(l, &lambda, set);
            let kin = |overlap: f64| (overlap, (overlap - c.u0) / dt);
            let (u, v) = kin(l.overlap);
            match c.partner {
                Partner::Particle { pair, .. } => {
                    let kin = crate::geometry::Kinematics::new(u, v, c.r_i, c.r_j, c.m_i, c.m_j);
                    if u > 0.0 {
                        let (state, f) = law.activate(&kin, &two.step, force);
                        self.states[pair as usize] = state;
                        l.force = f;
                    }
                }
                Partner::Wall { wall, .. } => {
                    let kin = crate::geometry::Kinematics {
                        overlap: u,
                        normal_velocity: v,
                        effective_radius: c.r_i,
                        effective_mass: c.m_i,
                        min_radius: c.r_i,
                    };
                    if u > 0.0 {
                        let (state, f) = wall_law.activate(&kin, &two.step, force);
                        self.wall_states[wall as usize][c.i as usize] = state;
                        l.force = f;
                    }
                }
            }
        }
        for (k, x) in self.particles.velocity.iter_mut().enumerate() {
            *x = (self.particles.position[k] - start.position[k]) / (2.0 * dt);
        }
        let extrapolated = Solution {
            lin,
            newton: 0,
            linear: 0,
            residual: 0.0,
            stress_error: 0.0,
            times: [0.0; 3],
            ..two
        };
        let set = &extrapolated.set;
        self.stats = self.stats_of(&extrapolated);
        let mut wall_force = vec![DVec3::ZERO; self.walls.len()];
        for (c, l) in extrapolated.set.contacts.iter().zip(&extrapolated.lin) {
            if let Partner::Wall { wall, .. } = c.partner {
                wall_force[wall as usize] -= l.force.total * l.normal;
            }
        }
        for (w, wall) in self.walls.iter_mut().enumerate() {
            wall.force = wall_force[w];
        }
        // The balance of the extrapolated state, for the report.
        assembly::residual(&extrapolated.set, &extrapolated.lin, &zero, &loads, &mut g);
        let force_scale = force_scale(&extrapolated.lin, &[]);
        let box_b = set.box_border;
        let worst = par::max(n, |i| g.p[i].length()).max(
            (0..set.borders())
                .filter(|&b| Some(b) != box_b)
                .fold(0.0, |m: f64, b| m.max(g.b[b].abs())),
        );
        self.report.residual = worst / force_scale;
        self.report.stress_error = box_b.map_or(0.0, |b| {
            (g.b[b] * set.ell / (3.0 * self.volume_of(&self.domain))).abs()
        });
        projection
    }
}

#[cfg(test)]
mod tests {
    use super::across_a_jump;

    #[test]
    fn a_jump_is_an_estimate_that_falls_slower_than_the_step() {
        // Smooth: the estimate of a 10 times shorter step is 100 times smaller.
        assert!(!across_a_jump(Some((1e-6, 40.0)), 1e-7, 0.4));
        // Order 1 exactly is not yet a jump; below it is.
        assert!(!across_a_jump(Some((1e-6, 40.0)), 1e-7, 4.0));
        assert!(across_a_jump(Some((1e-6, 40.0)), 1e-7, 4.0 * (1.0 + 1e-9)));
        // Measured at the hot-pressing hand-over: dt^(1/3).
        assert!(across_a_jump(Some((1.609e-7, 5.849e3)), 1.609e-8, 2.757e3));
        // A step shrunk less than 3-fold, no refusal before, or a NaN estimate: no verdict.
        assert!(!across_a_jump(Some((1e-6, 40.0)), 0.5e-6, 40.0));
        assert!(!across_a_jump(None, 1e-7, 40.0));
        assert!(!across_a_jump(Some((1e-6, 40.0)), 1e-7, f64::NAN));
    }
}
