//! The quasi-static packing solver: no inertia, every particle in force balance at the end of
//! every step (`docs/network.md`).
//!
//! A [`NetworkSolver`] advances a packing of spheres through steps set by how fast the
//! contacts creep, not by the elastic period of a dynamic run. The unknowns of a step are the
//! particles' velocities over the step, the velocity of every pressure-servo wall and the
//! strain rate of a stress-controlled periodic box; each contact's force at the end of the
//! step is what its law gives ([`ContactModel::evaluate`]) advancing the contact's state from
//! the step's start by the approach over the step. At the end of the step every particle and
//! servo wall is in balance and the box's mean stress equals its target. The balance is
//! nonlinear through the laws; it is solved by Newton's method with the laws' consistent
//! tangent ([`ContactModel::tangent`]), each Newton update by preconditioned conjugate
//! gradients on the sparse symmetric system. The step is adaptive: step doubling estimates
//! the local error ([`crate::step_control::StepController`]).
//!
//! Module layout: `assembly` (contacts, residual, operator), `linear` (the PCG solve),
//! `newton` (one step's balance), `regularise` (what a frictionless network cannot carry),
//! `observe` (the observers and the series record), `checkpoint` (the whole state saved and
//! restored, `NetworkCheckpoint`, feature `serde`).
//!
//! ```
//! use glam::DVec3;
//! use sinterdem::network::{NetworkParams, NetworkSolver};
//! use sinterdem::neighbour::Domain;
//! use sinterdem::schedule::Schedule;
//! use sinterdem::solver::Particles;
//! use sinterdem::{Sintering, SinteringParams, KelvinVoigt, KelvinVoigtParams};
//! // Two 10 um spheres, overlapping by 10 nm: a free sintering pair.
//! let r = 10e-6;
//! let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-8, 0.0, 0.0)];
//! let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 5900.0, 1.0)?;
//! let mut params = NetworkParams::default();
//! params.temperature = Schedule::temperature(1673.0)?;
//! params.skin = 0.2 * r;
//! let law = Sintering::new(SinteringParams::default())?;
//! let walls = KelvinVoigt::new(KelvinVoigtParams::default())?;
//! let mut net = NetworkSolver::new(law, walls, particles, Domain::unbounded(), vec![], params)?;
//! net.step_until(3600.0)?;
//! assert_eq!(net.time(), 3600.0);
//! assert!(net.mean_neck_radius() > 1e-6); // the neck grew
//! assert!(net.report().residual < 1e-9); // in balance
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod assembly;
#[cfg(feature = "serde")]
mod checkpoint;
mod linear;
mod newton;
mod observe;
mod par;
mod regularise;

#[cfg(feature = "serde")]
pub use checkpoint::{NETWORK_CHECKPOINT_LAYOUT, NetworkCheckpoint};
#[doc(hidden)]
pub use linear::LinearSystem;
pub use regularise::{DEFAULT_DRAG_RATIO, DEFAULT_SMALLEST_NECK};

use crate::error::{ParameterError, positive};
use crate::law::ContactModel;
use crate::neighbour::{Domain, NeighbourError, VerletList, carry_over};
use crate::schedule::{Schedule, ScheduleSpec};
use crate::solver::{Particles, Solver, SolverError, Wall, WallMotion};
use crate::step_control::StepController;
use thiserror::Error;

/// Settings of a [`NetworkSolver`]. Start from the defaults and set what differs:
///
/// ```
/// use sinterdem::network::NetworkParams;
/// let mut params = NetworkParams::default();
/// params.tolerance = 1e-5;
/// params.skin = 1e-6;
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct NetworkParams {
    /// Local error per step relative to each contact's overlap, estimated by step doubling, in
    /// `(0, 0.1]`.
    pub tolerance: f64,
    /// First step in s; `None` takes `1e-6` s and lets the control grow it.
    pub initial_step: Option<f64>,
    /// Largest step in s (`None`: no limit).
    pub max_step: Option<f64>,
    /// Force-balance tolerance of Newton's method: the largest out-of-balance force on a
    /// particle or servo wall over the largest contact force, in `(0, 1e-3]`. Below the
    /// round-off of the positions (the largest tangent times `4 eps` of the coordinates, over
    /// the largest force) a balance is noise: that floor is accepted instead.
    pub newton_tolerance: f64,
    /// Newton iterations before a step is refused (and retried shorter), `>= 1`.
    pub max_newton_iterations: u32,
    /// Relative residual of each linear solve (inexact Newton), in `(0, 0.1]`; a Newton
    /// update's solve past 50 CG iterations close to the balance stops once the balance is
    /// in reach (`docs/network.md`, *The linear solve*).
    pub linear_tolerance: f64,
    /// Conjugate-gradient iterations per linear solve before it stops, `>= 1`.
    pub max_linear_iterations: u32,
    /// The drag that fixes rattlers and floppy modes, as a fraction of the mean contact
    /// coefficient (`docs/network.md`, *Regularisation*), in `(0, 1e-3]`.
    pub drag_ratio: f64,
    /// Contacts are admitted to a step only when their overlap at its start is above this
    /// fraction of their effective radius (a neck of `sqrt(kappa u)`), in `[0, 1e-2]`.
    pub smallest_overlap: f64,
    /// Local extrapolation of the step doubling (`2 x_two - x_big`, forces likewise, projected
    /// back onto the balance): second order instead of first. The extrapolated state is in
    /// balance to the projection's linear solve and the laws' ability to carry the
    /// extrapolated force (a Kelvin-Voigt contact's force is fixed by its overlap); the
    /// report's `residual` says how well. On by default.
    pub extrapolate: bool,
    /// Temperature history in K.
    pub temperature: Schedule,
    /// Target mean stress of a stress-controlled periodic box in Pa (compression positive),
    /// `None` for a box of fixed size. Needs every axis periodic and no walls.
    pub box_stress: Option<Schedule>,
    /// Neighbour-list skin in m.
    pub skin: f64,
}

impl Default for NetworkParams {
    /// Tolerance `1e-4`; first step `1e-6` s; no largest step; Newton to `1e-10` in at most
    /// 30 iterations; linear solves to `1e-4` in at most 5000 iterations; drag
    /// [`DEFAULT_DRAG_RATIO`]; smallest overlap [`DEFAULT_SMALLEST_NECK`]; local extrapolation;
    /// 1673 K; no box control; skin 2 um.
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            initial_step: None,
            max_step: None,
            newton_tolerance: 1e-10,
            max_newton_iterations: 30,
            linear_tolerance: 1e-4,
            max_linear_iterations: 5000,
            drag_ratio: DEFAULT_DRAG_RATIO,
            smallest_overlap: DEFAULT_SMALLEST_NECK,
            extrapolate: true,
            temperature: Schedule::try_from(ScheduleSpec::Constant(1673.0))
                .expect("a finite constant is a valid schedule"),
            box_stress: None,
            skin: 2e-6,
        }
    }
}

impl NetworkParams {
    /// Checks every setting.
    ///
    /// # Errors
    /// A [`ParameterError`] naming the first setting out of range, its value and the range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let within = |name: &'static str, v: f64, lo: f64, hi: f64, open_lo: bool, expected: &'static str| {
            let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
            if ok {
                Ok(())
            } else {
                Err(ParameterError::new(name, v, expected))
            }
        };
        within("tolerance", self.tolerance, 0.0, 0.1, true, "a value in (0, 0.1]")?;
        if let Some(dt) = self.initial_step {
            positive("initial_step", dt, "a finite value > 0 s")?;
        }
        if let Some(dt) = self.max_step {
            positive("max_step", dt, "a finite value > 0 s")?;
        }
        within(
            "newton_tolerance",
            self.newton_tolerance,
            0.0,
            1e-3,
            true,
            "a value in (0, 1e-3]",
        )?;
        if self.max_newton_iterations == 0 {
            return Err(ParameterError::new(
                "max_newton_iterations",
                0.0,
                "an integer >= 1",
            ));
        }
        within(
            "linear_tolerance",
            self.linear_tolerance,
            0.0,
            0.1,
            true,
            "a value in (0, 0.1]",
        )?;
        if self.max_linear_iterations == 0 {
            return Err(ParameterError::new(
                "max_linear_iterations",
                0.0,
                "an integer >= 1",
            ));
        }
        within(
            "drag_ratio",
            self.drag_ratio,
            0.0,
            1e-3,
            true,
            "a value in (0, 1e-3]",
        )?;
        within(
            "smallest_overlap",
            self.smallest_overlap,
            0.0,
            1e-2,
            false,
            "a value in [0, 1e-2]",
        )?;
        positive("skin", self.skin, "a finite value > 0 m").map(drop)
    }
}

/// What the last accepted step took: the figures of the quasi-static columns of the series.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepReport {
    /// Largest out-of-balance force on a particle or servo wall at the end of the step, over
    /// the largest contact force (dimensionless).
    pub residual: f64,
    /// `|mean stress - target|` of a stress-controlled box at the end of the step, Pa (0
    /// without one).
    pub stress_error: f64,
    /// Newton iterations of the step (its three solves: the full step and two half steps).
    pub newton_iterations: u32,
    /// Conjugate-gradient iterations of the step, summed over its Newton iterations and the
    /// extrapolation's projection.
    pub linear_iterations: u64,
    /// Steps refused before this one was accepted (error too large, or no balance found).
    pub rejected: u32,
    /// The error estimate over the tolerance of the accepted step: `<= 1`, except for a step
    /// taken across a jump (`docs/network.md`, *Jumps*), which is kept with its larger error.
    pub error: f64,
    /// Wall time of the contact evaluations (law and tangent) of the step, s.
    pub contact_seconds: f64,
    /// Wall time of the assembly (residual, preconditioner) of the step, s.
    pub assembly_seconds: f64,
    /// Wall time of the linear solves of the step (the extrapolation's projection included,
    /// with the assembly of its operator), s.
    pub solve_seconds: f64,
}

/// Why a [`NetworkSolver`] stopped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NetworkError {
    /// A setting was out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The neighbour search refused the configuration.
    #[error(transparent)]
    Neighbour(#[from] NeighbourError),
    /// The particles, domain or walls were refused (the same checks as the dynamic solver's).
    #[error(transparent)]
    Setup(#[from] SolverError),
    /// No step, down to the round-off of the time, found a balance within the tolerance.
    #[error("no force balance at t = {time:e} s (step {dt:e} s): {reason}")]
    NoBalance {
        /// Time at the start of the refused step, s.
        time: f64,
        /// The last step tried, s.
        dt: f64,
        /// What failed last.
        reason: &'static str,
    },
    /// A checkpoint given to [`NetworkSolver::restore`] does not fit the laws, itself or this
    /// version.
    #[error("the checkpoint does not fit: {what} is {found}, expected {expected}")]
    Checkpoint {
        /// What does not fit (for example "law" or "checkpoint layout").
        what: &'static str,
        /// What the checkpoint holds.
        found: String,
        /// What would fit.
        expected: String,
    },
}

/// The quasi-static packing solver, generic over the contact law `L` of the particle pairs
/// and the law `W` of the particle-wall contacts (by default the same law).
///
/// See the [module documentation](self) for the step and an example.
#[derive(Debug, Clone)]
pub struct NetworkSolver<L: ContactModel, W: ContactModel = L> {
    law: L,
    wall_law: W,
    particles: Particles,
    domain: Domain,
    walls: Vec<Wall>,
    params: NetworkParams,
    list: VerletList,
    states: Vec<L::State>,
    /// Normal force of each listed pair at the end of the last step, N (0 apart).
    pair_forces: Vec<f64>,
    /// Per wall, one state per particle.
    wall_states: Vec<Vec<W::State>>,
    time: f64,
    dt: f64,
    steps: u64,
    strain_rate: f64,
    controller: StepController,
    report: StepReport,
    stats: observe::Stats,
    /// Velocities over the last step, the Newton predictor of the next (m/s), per particle,
    /// and of the border unknowns (servo walls m/s, the box 1/s).
    velocity_border: Vec<f64>,
    /// The state at the start of the step being taken (buffers reused from step to step).
    start: newton::Start<L::State, W::State>,
    /// The balanced end of the two half steps, kept while the step's extrapolation is tried.
    balanced: newton::Start<L::State, W::State>,
    /// Per listed pair, the overlap (m) at which an opening contact was released
    /// ([`release_opening`](Self::release_opening)), 0 for one not released.
    released: Vec<f64>,
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// A solver for `particles` in `domain` between `walls`, pairs evaluated with `law`,
    /// particle-wall contacts with `wall_law`, each as the quasi-static model runs it
    /// ([`ContactModel::quasi_static`]: a Maxwell, sintering or blend law without its
    /// elastic-rate dashpot, which only stabilises inertia). Every touching contact starts carrying no
    /// force (`activate_contacts`: the state of [`ContactModel::activate`] at force 0); the
    /// particles keep the order given.
    ///
    /// Walls: [`WallMotion::Fixed`] and [`WallMotion::Velocity`] move as prescribed; a
    /// [`WallMotion::Servo`] is an unknown of the step, held so that the particles push on it
    /// with exactly `pressure(t)` times its area (its `gain` and `max_speed` are not used).
    ///
    /// # Errors
    /// [`NetworkError::Parameter`] for invalid settings, [`NetworkError::Setup`] for particles
    /// outside a periodic box or wider than it, [`NetworkError::Neighbour`] when the neighbour
    /// search refuses them.
    pub fn new(
        law: L,
        wall_law: W,
        particles: Particles,
        domain: Domain,
        walls: Vec<Wall>,
        params: NetworkParams,
    ) -> Result<Self, NetworkError> {
        params.validate()?;
        check_box(&params, &domain, &walls)?;
        crate::solver::check_placement(&particles, &domain)?;
        let n = particles.len();
        let list = VerletList::new(params.skin)?;
        let dt = params.initial_step.unwrap_or(1e-6);
        let dt = params.max_step.map_or(dt, |m| dt.min(m));
        let borders = border_count(&walls, &params);
        let mut solver = Self {
            law: law.quasi_static(),
            wall_law: wall_law.quasi_static(),
            wall_states: vec![vec![W::State::default(); n]; walls.len()],
            particles,
            domain,
            walls,
            params,
            list,
            states: Vec::new(),
            pair_forces: Vec::new(),
            time: 0.0,
            dt,
            steps: 0,
            strain_rate: 0.0,
            controller: StepController::new(1),
            report: StepReport::default(),
            stats: observe::Stats::default(),
            velocity_border: vec![0.0; borders],
            start: newton::Start::default(),
            balanced: newton::Start::default(),
            released: Vec::new(),
        };
        for v in &mut solver.particles.velocity {
            *v = glam::DVec3::ZERO;
        }
        solver.rebuild()?;
        solver.activate_contacts()?;
        solver.refresh_stats();
        Ok(solver)
    }

    /// Starts every touching contact from the state that carries no force
    /// ([`ContactModel::activate`] with force 0): a packing that starts at rest and stress
    /// free, the quasi-static form of a fresh start. (A Kelvin-Voigt contact cannot carry 0 at
    /// an overlap: it starts with its spring force.)
    fn activate_contacts(&mut self) -> Result<(), NetworkError> {
        let step = crate::law::Step::new(self.dt, self.time, self.params.temperature.value(self.time))?;
        let mut law = self.law.clone();
        law.prepare(&step);
        let mut wall_law = self.wall_law.clone();
        wall_law.prepare(&step);
        let p = &self.particles;
        for (k, pair) in self.list.pairs().iter().enumerate() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let u = p.radius[a] + p.radius[b] - d.length();
            if u > 0.0 {
                let kin =
                    crate::geometry::Kinematics::new(u, 0.0, p.radius[a], p.radius[b], p.mass[a], p.mass[b]);
                self.states[k] = law.activate(&kin, &step, 0.0).0;
            }
        }
        for (w, wall) in self.walls.iter().enumerate() {
            for i in 0..p.len() {
                let u = p.radius[i] - (p.position[i] - wall.point).dot(wall.normal);
                if u > 0.0 {
                    let kin = crate::geometry::Kinematics {
                        overlap: u,
                        normal_velocity: 0.0,
                        effective_radius: p.radius[i],
                        effective_mass: p.mass[i],
                        min_radius: p.radius[i],
                    };
                    self.wall_states[w][i] = wall_law.activate(&kin, &step, 0.0).0;
                }
            }
        }
        Ok(())
    }

    /// Starts every particle pair of the next step's set that has a fresh state (one that closed
    /// since the last step, carrying no force in it) from the state that carries no force at
    /// its present overlap ([`ContactModel::activate`] with force 0), as
    /// [`activate_contacts`](Self::activate_contacts) does at the start. Without it a fresh
    /// neck of a Maxwell branch would start with the elastic force of its whole overlap
    /// (reached unresisted while the pair was outside the set), which relaxes within
    /// `eta/k_n` (1e-13 s for a fresh sintering neck) and kicks the balance through the
    /// elastic-rate dashpot however short the step (`docs/network.md`, *Contacts that close*).
    pub(super) fn activate_fresh(&mut self) -> Result<(), NetworkError> {
        self.close_touching();
        let floor = self.params.smallest_overlap;
        let fresh = L::State::default();
        let p = &self.particles;
        let mut found = Vec::new();
        for (k, pair) in self.list.pairs().iter().enumerate() {
            // Fresh: the default state, and no force in the last step (a contact of a
            // stateless law before a blend's ramp has the default state too).
            if self.states[k] != fresh
                || self.pair_forces.get(k).is_some_and(|f| *f != 0.0)
                || self.is_released(k)
            {
                continue;
            }
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let u = ra + rb - d.length();
            if u > floor * (ra * rb / (ra + rb)) {
                found.push((
                    k,
                    crate::geometry::Kinematics::new(u, 0.0, ra, rb, p.mass[a], p.mass[b]),
                ));
            }
        }
        if found.is_empty() {
            return Ok(());
        }
        let (law, step) = self.activation_laws()?;
        for (k, kin) in found {
            self.states[k] = law.activate(&kin, &step, 0.0).0;
        }
        Ok(())
    }

    /// The pair law prepared for an activation now, and the step it was prepared for.
    fn activation_laws(&self) -> Result<(L, crate::law::Step), NetworkError> {
        let step = crate::law::Step::new(self.dt, self.time, self.params.temperature.value(self.time))?;
        let mut law = self.law.clone();
        law.prepare(&step);
        Ok((law, step))
    }

    /// Hands a dynamic run over: its particles (in its order, ids carried), box and walls,
    /// its pair contacts WITH their states, its time and step count. The wall contacts start
    /// from fresh states of `wall_law` (the dynamic solver's wall states belong to its own
    /// law). The temperature and box settings are `params`'s.
    ///
    /// # Errors
    /// As [`NetworkSolver::new`].
    pub fn from_dynamic<D: ContactModel>(
        solver: &Solver<L, D>,
        wall_law: W,
        params: NetworkParams,
    ) -> Result<Self, NetworkError> {
        // The dynamic solver wraps positions into a periodic box only when it rebuilds its
        // list: a shrinking box can leave a sphere just outside it.
        let mut particles = solver.particles().clone();
        for x in &mut particles.position {
            *x = solver.domain().wrap(*x);
        }
        let mut net = Self::new(
            solver.law().clone(),
            wall_law,
            particles,
            *solver.domain(),
            solver.walls().to_vec(),
            params,
        )?;
        let mut states = Vec::new();
        carry_over(
            solver.neighbour_list().pairs(),
            solver.states(),
            net.list.pairs(),
            &mut states,
            L::State::default(),
        )?;
        net.states = states;
        net.time = solver.time();
        net.steps = solver.steps();
        net.refresh_stats();
        Ok(net)
    }

    /// Takes one accepted adaptive step (retrying shorter steps as the error control or the
    /// balance asks).
    ///
    /// # Errors
    /// [`NetworkError::NoBalance`] when no step down to the round-off of the time is accepted.
    pub fn step(&mut self) -> Result<(), NetworkError> {
        self.advance(f64::INFINITY)
    }

    /// Steps until the time is exactly `t` (s); nothing happens for `t <= time()`.
    ///
    /// # Errors
    /// As [`step`](Self::step); a non-finite `t` is a [`NetworkError::Parameter`].
    pub fn step_until(&mut self, t: f64) -> Result<(), NetworkError> {
        if !t.is_finite() {
            return Err(ParameterError::new("end time", t, "a finite value in s").into());
        }
        while self.time < t {
            self.advance(t)?;
        }
        Ok(())
    }

    /// Takes one accepted adaptive step, shortened to end exactly at `t` (s) if it would pass
    /// it; nothing happens for `t <= time()`. A runner that reads [`report`](Self::report)
    /// after every step on the way to `t` calls this in a loop.
    ///
    /// # Errors
    /// As [`step_until`](Self::step_until).
    pub fn step_toward(&mut self, t: f64) -> Result<(), NetworkError> {
        if !t.is_finite() {
            return Err(ParameterError::new("end time", t, "a finite value in s").into());
        }
        if self.time < t {
            self.advance(t)?;
        }
        Ok(())
    }

    /// Rebuilds the neighbour list and carries the pair states over to it.
    fn rebuild(&mut self) -> Result<(), NetworkError> {
        for x in &mut self.particles.position {
            *x = self.domain.wrap(*x);
        }
        self.list
            .build(&self.domain, &self.particles.position, &self.particles.radius)?;
        let mut states = Vec::new();
        carry_over(
            self.list.previous(),
            &self.states,
            self.list.pairs(),
            &mut states,
            L::State::default(),
        )?;
        self.states = states;
        let mut forces = Vec::new();
        if self.pair_forces.len() == self.list.previous().len() {
            carry_over(
                self.list.previous(),
                &self.pair_forces,
                self.list.pairs(),
                &mut forces,
                0.0,
            )?;
        } else {
            forces.resize(self.list.pairs().len(), 0.0);
        }
        self.pair_forces = forces;
        let mut released = Vec::new();
        if self.released.len() == self.list.previous().len() {
            carry_over(
                self.list.previous(),
                &self.released,
                self.list.pairs(),
                &mut released,
                0.0,
            )?;
        } else {
            released.resize(self.list.pairs().len(), 0.0);
        }
        self.released = released;
        Ok(())
    }

    /// Whether listed pair `k` is released (an opening contact let go, see
    /// [`release_opening`](Self::release_opening)).
    pub(super) fn is_released(&self, k: usize) -> bool {
        self.released.get(k).is_some_and(|u| *u > 0.0)
    }

    /// Lets go of the particle pairs that are about to open: touching, in tension, with an
    /// overlap below a hundredth of the mean overlap, and whose
    /// overlap, at its rate over the last step, would reach 0 within [`RELEASE_STEPS`] steps of
    /// `dt` (taking `u ~ (t_open - t)^(1/3)`, the opening of a neck under tension whose
    /// viscosity goes as `a^4 ~ u^2`, so the time left is `u/(3 |du/dt|)`). Such a neck opens in
    /// finite time at an ever faster rate, and the step control, following it, would take
    /// steps that shrink without end and never reach the opening. A released pair carries no
    /// force and stays out of the step's contacts until it is apart (overlap 0 or less at a
    /// step's start) or pressed back in (overlap above twice that at its release); it is then
    /// a contact like any other. Its force drops to 0 at the start of a step, where the jump
    /// is in both solutions of the step doubling.
    pub(super) fn release_opening(&mut self, dt: f64) {
        let p = &self.particles;
        let floor = self.params.smallest_overlap;
        // Only overlaps below a hundredth of the mean overlap.
        let small = if self.stats.contacts > 0 {
            0.01 * self.stats.overlap_sum / self.stats.contacts as f64
        } else {
            0.0
        };
        if self.released.len() != self.list.pairs().len() {
            self.released.resize(self.list.pairs().len(), 0.0);
        }
        for (k, pair) in self.list.pairs().iter().enumerate() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let dist = d.length();
            let u = ra + rb - dist;
            if self.released[k] > 0.0 {
                if u <= 0.0 || u > 2.0 * self.released[k] {
                    // Apart: marked as opened, so that `close_touching` does not bring it
                    // straight back.
                    self.released[k] = if u <= 0.0 { OPENED } else { 0.0 };
                }
                continue;
            }
            if self.released[k] == OPENED {
                if u > floor * (ra * rb / (ra + rb)) || -u > self.touch_gap() {
                    self.released[k] = 0.0;
                }
                continue;
            }
            if u <= floor * (ra * rb / (ra + rb)) || self.pair_forces.get(k).is_none_or(|f| *f >= 0.0) {
                continue;
            }
            // The overlap's rate: the velocities relative to the box's affine flow, and the flow.
            let n = d / dist;
            let rate = -(p.velocity[b] - p.velocity[a]).dot(n) - self.strain_rate * dist;
            if rate < 0.0 && u < small && u <= 3.0 * RELEASE_STEPS * dt * -rate {
                self.released[k] = u;
                self.states[k] = L::State::default();
                self.pair_forces[k] = 0.0;
            }
        }
    }
}

/// The border unknowns of a step: one per servo wall, and the box's strain with a
/// stress-controlled box.
fn border_count(walls: &[Wall], params: &NetworkParams) -> usize {
    walls
        .iter()
        .filter(|w| matches!(w.motion, WallMotion::Servo { .. }))
        .count()
        + usize::from(params.box_stress.is_some())
}

/// A stress-controlled box needs every axis periodic and no walls.
fn check_box(params: &NetworkParams, domain: &Domain, walls: &[Wall]) -> Result<(), ParameterError> {
    if params.box_stress.is_some() {
        if domain.periodic() != [true; 3] {
            return Err(ParameterError::new(
                "box_stress periodic axes",
                domain.periodic().iter().filter(|p| **p).count() as f64,
                "3: a stress-controlled box needs every axis periodic",
            ));
        }
        if !walls.is_empty() {
            return Err(ParameterError::new(
                "box_stress walls",
                walls.len() as f64,
                "0: a stress-controlled box and walls are not combined",
            ));
        }
    }
    Ok(())
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// The gap (m) below which [`close_touching`](Self::close_touching) brings a pair into
    /// touch: [`TOUCH_GAP`] times the tolerance times a hundredth of the mean overlap of the
    /// touching contacts (far below what the error control resolves, the tolerance times the
    /// mean overlap).
    pub(super) fn touch_gap(&self) -> f64 {
        let small = if self.stats.contacts > 0 {
            0.01 * self.stats.overlap_sum / self.stats.contacts as f64
        } else {
            0.0
        };
        TOUCH_GAP * self.params.tolerance * small
    }

    /// Brings into touch, at a step's start, every particle pair apart by less than
    /// [`touch_gap`](Self::touch_gap) (a law with a driving force only; not a pair that has
    /// just opened, see [`release_opening`](Self::release_opening)): both spheres move along
    /// their line of centres, by half the gap each, to the overlap `2 smallest_overlap R*`
    /// (at least `1e-12 R*`), and the pair joins the step as a fresh contact.
    ///
    /// Without it, a pair creeping towards its touch is never closed: a neck's overlap grows
    /// from its touch as `(t - t_touch)^(1/3)`, so a step in which it closes carries an error
    /// that falls only as `dt^(1/3)` and is refused (about 40 times the tolerance, measured on
    /// the hot-pressing hand-over), while the shorter retry ends before the touch and is
    /// accepted; the gap then shrinks with the steps without end (from `1.4e-11` m to `1.2e-17`
    /// m, with steps of `4e-6` s shrinking to `1e-12` s at 0.0619174 s). The moves are far below
    /// what the error control resolves.
    pub(super) fn close_touching(&mut self) {
        if !self.law.has_driving() {
            return;
        }
        let gap = self.touch_gap();
        if gap <= 0.0 {
            return;
        }
        let floor = self.params.smallest_overlap;
        if self.released.len() != self.list.pairs().len() {
            self.released.resize(self.list.pairs().len(), 0.0);
        }
        let fresh = L::State::default();
        for (k, pair) in self.list.pairs().iter().enumerate() {
            if self.released[k] != 0.0 || self.states[k] != fresh {
                continue;
            }
            let p = &mut self.particles;
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let r_eff = ra * rb / (ra + rb);
            let u = ra + rb - d.length();
            if u > floor * r_eff || -u >= gap {
                continue;
            }
            let target = (2.0 * floor).max(1e-12) * r_eff;
            let n = d / d.length();
            let shift = 0.5 * (target - u) * n;
            p.position[a] += shift;
            p.position[b] -= shift;
        }
    }
}

/// What [`NetworkSolver::close_touching`] closes, as a fraction of the tolerance times a
/// hundredth of the mean overlap.
const TOUCH_GAP: f64 = 1e-3;

/// `released` of a pair that was let go and has opened since.
const OPENED: f64 = -1.0;

/// How many steps ahead [`NetworkSolver::release_opening`] lets an opening contact go.
const RELEASE_STEPS: f64 = 100.0;
