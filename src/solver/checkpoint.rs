//! The solver's whole state as plain serde data: save it, restore it, continue bit for bit.

use super::{
    ContactStats, Energy, PackingBound, Particles, Solver, SolverError, SolverParams, Wall,
    free_flight_distance, index_by_id, parallel,
};
use crate::law::ContactModel;
use crate::neighbour::{Domain, Pair, PairList, VerletList};
use crate::stability::DriftMonitor;
use glam::DVec3;

/// Layout version of [`SolverCheckpoint`]: raised whenever a field is added, removed or
/// changes meaning, so that a file format built on it can refuse an old checkpoint.
pub const CHECKPOINT_LAYOUT: u32 = 5;

/// Everything a [`Solver`] needs to go on as if it had not stopped, except the laws
/// ([`Solver::checkpoint`], [`Solver::restore`], [`Solver::restore_with_wall_law`]). `S` is
/// the state of the pair law, `WS` that of the wall law (the same by default).
///
/// It holds the particles in the solver's order (with their ids), the domain, the walls with
/// their speeds and last forces (a servo's state), the settings (integrator, time step,
/// skin, gravity, the temperature schedule, the box servo), the Verlet list (pairs, the
/// reference positions and domain of its last build), every contact state, the time, the next
/// step, the step count, the last contact statistics (which the next step's trapezoidal
/// books, servo and step control read), the packing bound of the automatic step and the
/// energy ledger. Schedules are pure functions of
/// time, with no position to save. What the solver derives from these (the transposed pair
/// list, the id index, work buffers) is rebuilt on [`Solver::restore`] by the same code.
///
/// The laws are not in it: their parameters are the caller's configuration, and what a law
/// caches ([`ContactModel::prepare`]) is recomputed from the step before every evaluation,
/// by the same expressions, so it comes back exactly. Only their
/// [`name`](ContactModel::name)s are recorded, and checked on restore. The crate's laws are
/// serde values themselves (as their parameters, validated on reading), for a code that saves
/// the law beside the checkpoint. (A law of your own whose `prepare` keeps more than a cache
/// of the step must be saved so too.)
///
/// It is plain serde data: write it with any format that keeps every `f64` bit (a binary
/// format such as bincode or postcard; JSON and TOML do not keep NaN payloads and cannot
/// write the infinite critical step of a state without contacts). The `sinterdem scene`
/// command writes it into a versioned, checksummed file.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::neighbour::Domain;
/// use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
/// use sinterdem::{KelvinVoigt, KelvinVoigtParams};
///
/// let x: Vec<DVec3> = (0..8).map(|i| DVec3::new(7.5 - 0.99 * i as f64, 0.5, 0.5) * 1e-3).collect();
/// let v = vec![DVec3::new(0.0, 1e-3, 0.0); 8];
/// let particles = Particles::new(x, v, vec![0.5e-3; 8], 2500.0, 1.0)?;
/// let mut params = SolverParams::default();
/// params.time_step = TimeStep::Fixed(1e-6);
/// params.skin = 1e-4;
/// let domain = Domain::new(DVec3::ZERO, DVec3::splat(8e-3), [true; 3])?;
/// let law = KelvinVoigt::new(KelvinVoigtParams::default())?;
/// let mut solver = Solver::new(law, particles, domain, vec![], params)?;
/// for _ in 0..100 {
///     solver.step()?;
/// }
/// let saved = solver.checkpoint(); // serialise it, stop, start again, deserialise it
/// for _ in 0..100 {
///     solver.step()?;
/// }
/// let mut resumed = Solver::restore(law, saved)?;
/// for _ in 0..100 {
///     resumed.step()?;
/// }
/// assert_eq!(resumed.time().to_bits(), solver.time().to_bits());
/// assert_eq!(resumed.particles(), solver.particles()); // every position, velocity, force
/// assert_eq!(resumed.energy(), solver.energy());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverCheckpoint<S, WS = S> {
    /// [`CHECKPOINT_LAYOUT`] of the code that wrote it.
    pub layout: u32,
    /// [`ContactModel::name`] of the law of the run.
    pub law: String,
    /// [`ContactModel::name`] of the wall law of the run (since layout 5).
    pub wall_law: String,
    particles: Particles,
    domain: Domain,
    walls: Vec<Wall>,
    params: SolverParams,
    pairs: Vec<Pair>,
    reference: Vec<DVec3>,
    reference_domain: Option<Domain>,
    max_radius: f64,
    builds: u64,
    states: Vec<S>,
    /// The particle-wall contact states, in the wall law's state (since layout 5).
    wall_states: Vec<Vec<WS>>,
    time: f64,
    dt: f64,
    /// The automatic step from the contacts alone (layout 2).
    contact_dt: f64,
    steps: u64,
    strain_rate: f64,
    stats: ContactStats,
    energy: Energy,
    /// The energy books' per-particle dashpot and driving forces of the last evaluation and
    /// the walls' (layout 3): the next step books its work with them.
    damping_force: Vec<DVec3>,
    driving_force: Vec<DVec3>,
    wall_driving: Vec<DVec3>,
    wall_damping: Vec<DVec3>,
    /// The drift monitor: its start, scale and count (layout 3).
    drift: Option<DriftMonitor>,
    /// The automatic step's packing bound of its last refresh (since layout 5).
    bound: PackingBound,
}

impl<S, WS> SolverCheckpoint<S, WS> {
    /// Simulated time of the checkpoint, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken up to the checkpoint.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

fn mismatch(what: &'static str, value: usize, expected: &'static str) -> SolverError {
    SolverError::Checkpoint {
        what,
        found: value.to_string(),
        expected: expected.to_owned(),
    }
}

/// Checks that every per-particle array of `p`, and the `reference` positions of the
/// neighbour list, has one entry per particle (shared with the quasi-static checkpoint).
pub(crate) fn check_particle_arrays(p: &Particles, reference: usize) -> Result<(), SolverError> {
    let n = p.len();
    let lengths = [
        p.velocity.len(),
        p.force.len(),
        p.radius.len(),
        p.mass.len(),
        p.inv_mass.len(),
        p.id.len(),
        p.force_velocity.len(),
        reference,
    ];
    match lengths.iter().find(|&&l| l != n) {
        Some(&bad) => Err(SolverError::Checkpoint {
            what: "checkpoint particle array length",
            found: bad.to_string(),
            expected: format!("{n}: one entry per particle in every array"),
        }),
        None => Ok(()),
    }
}

/// The Verlet list of a checkpoint, of skin `skin` over `n` particles: its `pairs` (sorted
/// by `(i, j)`, as a solver keeps them) and the reference positions, domain, largest radius
/// and build count of its last build (shared with the quasi-static checkpoint).
pub(crate) fn restored_list(
    skin: f64,
    n: usize,
    pairs: &[Pair],
    reference: Vec<DVec3>,
    reference_domain: Option<Domain>,
    max_radius: f64,
    builds: u64,
) -> Result<VerletList, SolverError> {
    let list = PairList::from_pairs(n, pairs)?;
    if !list.iter().eq(pairs.iter().copied()) {
        return Err(mismatch(
            "checkpoint pair order",
            pairs.len(),
            "pairs sorted by (i, j), as the solver keeps them",
        ));
    }
    Ok(VerletList::restored(
        skin,
        list,
        reference,
        reference_domain,
        max_radius,
        builds,
    )?)
}

impl<L: ContactModel> Solver<L> {
    /// The solver `checkpoint` was taken of, evaluating every contact with `law` (the law of
    /// that run: same kind, same parameters), the wall contacts too:
    /// [`Solver::restore_with_wall_law`] with `law` for both.
    ///
    /// # Errors
    /// As [`Solver::restore_with_wall_law`].
    pub fn restore(law: L, checkpoint: SolverCheckpoint<L::State>) -> Result<Self, SolverError> {
        Self::restore_with_wall_law(law.clone(), law, checkpoint)
    }
}

impl<L: ContactModel, W: ContactModel> Solver<L, W> {
    /// The whole state of the solver now, to continue later with [`Solver::restore`] or
    /// [`Solver::restore_with_wall_law`]: see [`SolverCheckpoint`].
    #[must_use]
    pub fn checkpoint(&self) -> SolverCheckpoint<L::State, W::State> {
        SolverCheckpoint {
            layout: CHECKPOINT_LAYOUT,
            law: self.law.name().to_owned(),
            wall_law: self.wall_law.name().to_owned(),
            particles: self.particles.clone(),
            domain: self.domain,
            walls: self.walls.clone(),
            params: self.params.clone(),
            pairs: self.list.pairs().iter().collect(),
            reference: self.list.reference_positions().to_vec(),
            reference_domain: self.list.reference_domain().copied(),
            max_radius: self.list.max_radius(),
            builds: self.list.builds(),
            states: self.states.clone(),
            wall_states: self.wall_states.clone(),
            time: self.time,
            dt: self.dt,
            contact_dt: self.contact_dt,
            steps: self.steps,
            strain_rate: self.strain_rate,
            stats: self.stats,
            energy: self.energy,
            damping_force: self.damping_force.clone(),
            driving_force: self.driving_force.clone(),
            wall_driving: self.wall_driving.clone(),
            wall_damping: self.wall_damping.clone(),
            drift: self.drift,
            bound: self.bound,
        }
    }

    /// The solver `checkpoint` was taken of, evaluating its pairs with `law` and its wall
    /// contacts with `wall_law` (the laws of that run: same kinds, same parameters). Its steps
    /// from here on are those the saved solver would have taken, bit for bit.
    ///
    /// # Errors
    /// [`SolverError::Checkpoint`] naming what does not fit: another layout version, a law or
    /// wall law of another name, arrays of inconsistent lengths; [`SolverError::Parameter`] for ids that
    /// are not `0..n` each once;
    /// [`SolverError::Neighbour`] for a pair list that is not a valid sorted list of the
    /// particles.
    pub fn restore_with_wall_law(
        law: L,
        wall_law: W,
        checkpoint: SolverCheckpoint<L::State, W::State>,
    ) -> Result<Self, SolverError> {
        let c = checkpoint;
        if c.layout != CHECKPOINT_LAYOUT {
            return Err(mismatch(
                "checkpoint layout",
                c.layout as usize,
                "the layout of this version (sinterdem::solver::CHECKPOINT_LAYOUT)",
            ));
        }
        if c.law != law.name() {
            return Err(SolverError::Checkpoint {
                what: "law",
                found: format!("{:?}", c.law),
                expected: format!("{:?}, the law given to restore", law.name()),
            });
        }
        if c.wall_law != wall_law.name() {
            return Err(SolverError::Checkpoint {
                what: "wall law",
                found: format!("{:?}", c.wall_law),
                expected: format!("{:?}, the wall law given to restore", wall_law.name()),
            });
        }
        let n = c.particles.len();
        check_particle_arrays(&c.particles, c.reference.len())?;
        let p = &c.particles;
        if c.wall_states.len() != c.walls.len() || c.wall_states.iter().any(|s| s.len() != n) {
            return Err(mismatch(
                "checkpoint wall states",
                c.wall_states.len(),
                "one state per particle for each wall",
            ));
        }
        if c.states.len() != c.pairs.len() {
            return Err(mismatch(
                "checkpoint contact states",
                c.states.len(),
                "one state per listed pair",
            ));
        }
        let list = restored_list(
            c.params.skin,
            n,
            &c.pairs,
            c.reference,
            c.reference_domain,
            c.max_radius,
            c.builds,
        )?;
        let index_by_id = index_by_id(&p.id)?;
        let free_flight = free_flight_distance(c.params.skin, &c.particles.radius);
        // The blocks of the force pass are derived from the list, at rebuilds and here.
        let mut solver = Self {
            law,
            wall_law,
            particles: c.particles,
            domain: c.domain,
            walls: c.walls,
            params: c.params,
            list,
            states: c.states,
            spare_states: Vec::new(),
            wall_states: c.wall_states,
            time: c.time,
            dt: c.dt,
            contact_dt: c.contact_dt,
            free_flight,
            steps: c.steps,
            strain_rate: c.strain_rate,
            stats: c.stats,
            energy: c.energy,
            damping_force: c.damping_force,
            driving_force: c.driving_force,
            wall_driving: c.wall_driving,
            wall_damping: c.wall_damping,
            drift: c.drift,
            blocks: parallel::Blocks::default(),
            block_results: Vec::new(),
            index_by_id,
            bound: c.bound,
            fixed_bound: std::sync::OnceLock::new(),
        };
        solver.blocks.index(n, solver.list.pairs());
        Ok(solver)
    }
}
