//! The quasi-static solver's whole state as plain serde data: save it, restore it, continue
//! bit for bit (`docs/network.md`, *Checkpoint and restore*).

use super::{NetworkError, NetworkParams, NetworkSolver, StepReport, newton, observe};
use crate::law::ContactModel;
use crate::neighbour::{Domain, Pair};
use crate::solver::{Particles, SolverError, Wall};
use crate::step_control::StepController;
use glam::DVec3;

/// Layout version of [`NetworkCheckpoint`]: raised whenever a field is added, removed or
/// changes meaning, so that a file format built on it can refuse an old checkpoint.
pub const NETWORK_CHECKPOINT_LAYOUT: u32 = 1;

/// Everything a [`NetworkSolver`] needs to go on as if it had not stopped, except the laws
/// ([`NetworkSolver::checkpoint`], [`NetworkSolver::restore`]). `S` is the state of the pair
/// law, `WS` that of the wall law (the same by default).
///
/// It holds the particles in the solver's order (with their ids and their velocities over
/// the last step, the Newton predictor of the next), the domain (a stress-controlled box's
/// size) and its strain rate, the walls with their positions, speeds and forces (a servo
/// wall's state), the settings, the neighbour list (pairs, the reference positions and domain
/// of its last build), every contact state of the pairs and of the walls, each pair's force
/// at the end of the last step, the contacts let go as they open (with their overlap at the
/// release), the velocities of the border unknowns (servo walls, the box), the time, the
/// step the next step tries first, the step count, the step controller, the contact
/// statistics and the last step's [`StepReport`] (the quasi-static columns of a series row;
/// its wall times are not kept: they are 0 in a restored solver's report, and a checkpoint of
/// a state is the same data in every run that reaches that state).
/// A refusal is remembered only within one step ([`NetworkSolver::step`] ends on an accepted
/// step), so there is no refusal to save between steps. What the solver derives from these
/// (its work buffers) starts empty on [`NetworkSolver::restore`] and is filled by the next
/// step as it would have been.
///
/// The laws are not in it (their parameters are the caller's configuration, and what a law
/// caches in [`ContactModel::prepare`] is recomputed before every use); only their
/// [`name`](ContactModel::name)s are recorded, and checked on restore.
///
/// It is plain serde data: write it with a format that keeps every `f64` bit (a binary one
/// such as bincode or postcard). The `sinterdem scene` command writes it into its versioned,
/// checksummed checkpoint file.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::network::{NetworkParams, NetworkSolver};
/// use sinterdem::neighbour::Domain;
/// use sinterdem::solver::Particles;
/// use sinterdem::{KelvinVoigt, KelvinVoigtParams, Sintering, SinteringParams};
/// // Three 10 um spheres in a row, each pair overlapping by 10 nm: free sintering.
/// let r = 10e-6;
/// let x = (0..3).map(|i| DVec3::new(i as f64 * (2.0 * r - 1e-8), 0.0, 0.0)).collect();
/// let particles = Particles::new(x, vec![DVec3::ZERO; 3], vec![r; 3], 5900.0, 1.0)?;
/// let mut params = NetworkParams::default();
/// params.skin = 0.2 * r;
/// let law = Sintering::new(SinteringParams::default())?;
/// let walls = KelvinVoigt::new(KelvinVoigtParams::default())?;
/// let mut net = NetworkSolver::new(law, walls, particles, Domain::unbounded(), vec![], params)?;
/// for _ in 0..5 {
///     net.step()?;
/// }
/// let saved = net.checkpoint(); // serialise it, stop, start again, deserialise it
/// for _ in 0..5 {
///     net.step()?;
/// }
/// let mut resumed = NetworkSolver::restore(law, walls, saved)?;
/// for _ in 0..5 {
///     resumed.step()?;
/// }
/// assert_eq!(resumed.time().to_bits(), net.time().to_bits());
/// assert_eq!(resumed.dt().to_bits(), net.dt().to_bits());
/// assert_eq!(resumed.particles(), net.particles()); // every position, velocity, force
/// assert_eq!(resumed.states(), net.states());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NetworkCheckpoint<S, WS = S> {
    /// [`NETWORK_CHECKPOINT_LAYOUT`] of the code that wrote it.
    pub layout: u32,
    /// [`ContactModel::name`] of the law of the run.
    pub law: String,
    /// [`ContactModel::name`] of the wall law of the run.
    pub wall_law: String,
    particles: Particles,
    domain: Domain,
    walls: Vec<Wall>,
    params: NetworkParams,
    pairs: Vec<Pair>,
    reference: Vec<DVec3>,
    reference_domain: Option<Domain>,
    max_radius: f64,
    builds: u64,
    states: Vec<S>,
    pair_forces: Vec<f64>,
    released: Vec<f64>,
    wall_states: Vec<Vec<WS>>,
    time: f64,
    dt: f64,
    steps: u64,
    strain_rate: f64,
    controller: StepController,
    report: StepReport,
    stats: observe::Stats,
    velocity_border: Vec<f64>,
}

impl<S, WS> NetworkCheckpoint<S, WS> {
    /// Simulated time of the checkpoint, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps accepted up to the checkpoint.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of particles.
    #[must_use]
    pub fn particle_count(&self) -> usize {
        self.particles.len()
    }

    /// Number of walls.
    #[must_use]
    pub fn wall_count(&self) -> usize {
        self.walls.len()
    }
}

/// The error of a checkpoint whose `what` is `found` where `expected` would fit.
fn mismatch(what: &'static str, found: impl ToString, expected: impl Into<String>) -> NetworkError {
    NetworkError::Checkpoint {
        what,
        found: found.to_string(),
        expected: expected.into(),
    }
}

/// The checks shared with the dynamic checkpoint answer in the quasi-static solver's terms.
fn from_solver(e: SolverError) -> NetworkError {
    match e {
        SolverError::Checkpoint {
            what,
            found,
            expected,
        } => NetworkError::Checkpoint {
            what,
            found,
            expected,
        },
        SolverError::Parameter(e) => NetworkError::Parameter(e),
        SolverError::Neighbour(e) => NetworkError::Neighbour(e),
        e => NetworkError::Setup(e),
    }
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// The whole state of the solver now, to continue later with
    /// [`NetworkSolver::restore`]: see [`NetworkCheckpoint`].
    #[must_use]
    pub fn checkpoint(&self) -> NetworkCheckpoint<L::State, W::State> {
        NetworkCheckpoint {
            layout: NETWORK_CHECKPOINT_LAYOUT,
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
            pair_forces: self.pair_forces.clone(),
            released: self.released.clone(),
            wall_states: self.wall_states.clone(),
            time: self.time,
            dt: self.dt,
            steps: self.steps,
            strain_rate: self.strain_rate,
            controller: self.controller,
            // The wall times are measurements of the process that took the step, not state:
            // left out, a checkpoint is the same bytes in every run that reaches it.
            report: StepReport {
                contact_seconds: 0.0,
                assembly_seconds: 0.0,
                solve_seconds: 0.0,
                ..self.report
            },
            stats: self.stats,
            velocity_border: self.velocity_border.clone(),
        }
    }

    /// The solver `checkpoint` was taken of, evaluating its pairs with `law` and its wall
    /// contacts with `wall_law` (the laws given to [`NetworkSolver::new`] or
    /// [`NetworkSolver::from_dynamic`] for that run: same kinds, same parameters; the solver
    /// runs their [`ContactModel::quasi_static`] form, as `new` does). Its steps from here on
    /// are those the saved solver would have taken, bit for bit.
    ///
    /// A checkpoint that does not fit is refused, naming what:
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::network::{NetworkError, NetworkParams, NetworkSolver};
    /// use sinterdem::neighbour::Domain;
    /// use sinterdem::solver::Particles;
    /// use sinterdem::material::{Damping, MaxwellParams, Stiffness};
    /// use sinterdem::{Maxwell, MaxwellScheme, Sintering, SinteringParams};
    /// let r = 10e-6;
    /// let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-8, 0.0, 0.0)];
    /// let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 5900.0, 1.0)?;
    /// let mut params = NetworkParams::default();
    /// params.skin = 0.2 * r;
    /// let law = Sintering::new(SinteringParams::default())?;
    /// let mut net = NetworkSolver::new(law, law, particles, Domain::unbounded(), vec![], params)?;
    /// net.step()?;
    /// // A Maxwell law keeps the same kind of state, but it is not the law of the run.
    /// let maxwell = Maxwell::new(MaxwellParams {
    ///     stiffness: Stiffness::Constant(1e5),
    ///     viscosity: 1e10,
    ///     scheme: MaxwellScheme::Exponential,
    ///     elastic_damping: Damping::None,
    /// })?;
    /// match NetworkSolver::restore(maxwell, law, net.checkpoint()) {
    ///     Err(NetworkError::Checkpoint { what, found, .. }) => {
    ///         assert_eq!((what, found.as_str()), ("law", "\"sintering\""));
    ///     }
    ///     _ => unreachable!("another law is refused"),
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`NetworkError::Checkpoint`] naming what does not fit: another layout version, a law or
    /// wall law of another name, arrays of inconsistent lengths (per particle, per listed
    /// pair, per wall, per border unknown), a time or step that is not finite, pairs out of
    /// order; [`NetworkError::Parameter`] for settings out of range or ids that are not `0..n`
    /// each once; [`NetworkError::Setup`] for particles outside their periodic box;
    /// [`NetworkError::Neighbour`] for a pair list that is not a valid list of the particles.
    pub fn restore(
        law: L,
        wall_law: W,
        checkpoint: NetworkCheckpoint<L::State, W::State>,
    ) -> Result<Self, NetworkError> {
        let c = checkpoint;
        if c.layout != NETWORK_CHECKPOINT_LAYOUT {
            return Err(mismatch(
                "checkpoint layout",
                c.layout,
                format!(
                    "{NETWORK_CHECKPOINT_LAYOUT}, the layout of this version (NETWORK_CHECKPOINT_LAYOUT)"
                ),
            ));
        }
        if c.law != law.name() {
            return Err(mismatch(
                "law",
                format!("{:?}", c.law),
                format!("{:?}, the law given to restore", law.name()),
            ));
        }
        if c.wall_law != wall_law.name() {
            return Err(mismatch(
                "wall law",
                format!("{:?}", c.wall_law),
                format!("{:?}, the wall law given to restore", wall_law.name()),
            ));
        }
        c.params.validate()?;
        super::check_box(&c.params, &c.domain, &c.walls)?;
        let p = &c.particles;
        let n = p.len();
        crate::solver::check_particle_arrays(p, c.reference.len()).map_err(from_solver)?;
        crate::solver::index_by_id(&p.id)?;
        crate::solver::check_placement(p, &c.domain)?;
        if c.wall_states.len() != c.walls.len() {
            return Err(mismatch(
                "checkpoint wall states",
                c.wall_states.len(),
                format!("{}: one list of states per wall", c.walls.len()),
            ));
        }
        if let Some(s) = c.wall_states.iter().find(|s| s.len() != n) {
            return Err(mismatch(
                "checkpoint wall states of a wall",
                s.len(),
                format!("{n}: one state per particle"),
            ));
        }
        let pairs = c.pairs.len();
        for (what, len) in [
            ("checkpoint contact states", c.states.len()),
            ("checkpoint pair forces", c.pair_forces.len()),
            ("checkpoint released pairs", c.released.len()),
        ] {
            if len != pairs {
                return Err(mismatch(what, len, format!("{pairs}: one entry per listed pair")));
            }
        }
        let borders = super::border_count(&c.walls, &c.params);
        if c.velocity_border.len() != borders {
            return Err(mismatch(
                "checkpoint border velocities",
                c.velocity_border.len(),
                format!("{borders}: one per servo wall and stress-controlled box"),
            ));
        }
        if !c.time.is_finite() {
            return Err(mismatch("checkpoint time", c.time, "a finite time in s"));
        }
        if !(c.dt.is_finite() && c.dt > 0.0) {
            return Err(mismatch("checkpoint step", c.dt, "a finite step > 0 s"));
        }
        let list = crate::solver::restored_list(
            c.params.skin,
            n,
            &c.pairs,
            c.reference,
            c.reference_domain,
            c.max_radius,
            c.builds,
        )
        .map_err(from_solver)?;
        Ok(Self {
            law: law.quasi_static(),
            wall_law: wall_law.quasi_static(),
            particles: c.particles,
            domain: c.domain,
            walls: c.walls,
            params: c.params,
            list,
            states: c.states,
            pair_forces: c.pair_forces,
            wall_states: c.wall_states,
            time: c.time,
            dt: c.dt,
            steps: c.steps,
            strain_rate: c.strain_rate,
            controller: c.controller,
            report: c.report,
            stats: c.stats,
            velocity_border: c.velocity_border,
            start: newton::Start::default(),
            balanced: newton::Start::default(),
            released: c.released,
        })
    }
}
