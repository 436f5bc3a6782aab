//! The bundled minimal DEM solver: particles in a periodic box and/or between plane walls,
//! one contact law, a Verlet neighbour list and a crate integrator.
//!
//! Data flows one way: the solver owns the particles ([`Particles`], structure of arrays), the
//! contact list and the per-contact states; the law only evaluates contacts. It is generic over
//! the law, so a compaction-only scene ([`KelvinVoigt`](crate::KelvinVoigt), state `()`) carries
//! no sintering state at all.
//!
//! One [`Solver::step`]:
//! 1. with a [`BoxServo`], the periodic box and the positions are rescaled affinely by the
//!    strain rate the servo sets from the last mean stress; the integrator moves the particles
//!    with the last forces, the walls move;
//! 2. the Verlet list is rebuilt if a particle has moved more than half the skin (positions on
//!    periodic axes are wrapped into the box first), and the contact states are carried over
//!    to the new list by pair;
//! 3. the law is prepared for the step ([`ContactModel::prepare`]); every listed pair and every
//!    particle-wall contact is evaluated; a state is reset to its
//!    default when its pair separates;
//! 4. the integrator finishes the velocities; the energy ledger is updated.
//!
//! ## Determinism
//!
//! With the `parallel` feature the pair loop runs on rayon, in blocks of a fixed number of
//! particles ([`CHUNK`], four times that from 64 blocks on: a number fixed by the packing's
//! size, never by the thread count). Each pair's force is computed by one thread from the same inputs
//! whatever the thread count, and each particle's force is summed in one fixed order (the
//! pairs ending on it, then its own, each in list order: the order of a serial scatter over
//! the sorted list); the per-block statistics are reduced in block order. The result is
//! therefore identical, bit for bit, on any number of threads (tested).

#[cfg(feature = "serde")]
mod checkpoint;
mod lammps_data;
pub mod output;
pub mod packing;
mod parallel;
mod particles;
mod step_bound;
mod walls;

#[cfg(feature = "serde")]
pub use checkpoint::{CHECKPOINT_LAYOUT, SolverCheckpoint};
#[cfg(feature = "serde")]
pub(crate) use checkpoint::{check_particle_arrays, restored_list};
pub use lammps_data::{DataError, LammpsData, read_lammps_data, read_lammps_data_file};
pub use particles::Particles;
pub use step_bound::{POWER_ITERATIONS, PackingBound, STEP_BOUND_INTERVAL};
pub(crate) use walls::extents;
pub use walls::{Wall, WallMotion};

use crate::error::{ParameterError, positive};
use crate::geometry::{Kinematics, sphere_wall};
use crate::integrate::Integrator;
use crate::law::{ContactForce, ContactModel, Step};
use crate::ledger;
use crate::neighbour::{Domain, Image, NeighbourError, VerletList, carry_over};
use crate::schedule::{Schedule, ScheduleSpec};
use crate::stability::{DriftMonitor, EnergyDrift, Instability, Symptom, contact_critical_step};
use glam::DVec3;
use thiserror::Error;

/// Estimated memory of one particle in a run, bytes: its arrays, its share of the pair list
/// (and of the previous list kept for the state carry-over), the forces kept for the pairs
/// crossing between blocks of the force loop, and the states (a peak of about 470 bytes
/// measured for the packing benchmark, `docs/performance.md`; doubled for the larger states
/// of the sintering laws).
pub const BYTES_PER_PARTICLE: usize = 1024;

/// Most particles a scene's packing or a data-file header may ask for: about 20 GB at
/// [`BYTES_PER_PARTICLE`]. Larger counts are refused up front with the estimate rather than
/// left to fail in an allocation.
pub const MAX_PARTICLES: usize = 20_000_000;

/// Particles per work unit (block) of the force loop, four times this from 64 blocks on;
/// fixed by the number of particles, so sums do not depend on the thread count. A pair whose second particle lies in a later block is evaluated in a first
/// pass and its force kept until the second; the others are added to both particles as they
/// are evaluated.
pub const CHUNK: usize = 1024;

/// How the solver picks its time step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TimeStep {
    /// A fixed step in s.
    Fixed(f64),
    /// `safety` (in `(0, 1]`) times the packing's critical step, at most `max` s: the smaller
    /// of the packing bound ([`PackingBound`], [`Solver::packing_bound`]) and the smallest
    /// critical step of the contacts evaluated in the previous step (the integrator's limit
    /// on each contact's stiffness, dashpot and `m*`, and the law's own state-update limit).
    ///
    /// The packing bound takes the contacts together: power-iteration estimates of the
    /// largest eigenvalues of the mass-normalised contact stiffness and dashpot operators
    /// under the integrator's stability condition ([`linear_system_critical_step`], with the
    /// rate-form spring's condition where a Maxwell branch is active), refreshed every
    /// [`STEP_BOUND_INTERVAL`] steps. A particle with
    /// `Z` contacts raises the highest frequency by up to about `sqrt(Z/2)` over a pair's,
    /// which the two-body estimate alone missed (scenes needed `safety = 0.25` on it); on the
    /// packing bound a safety of 0.8 holds (`docs/accuracy.md`, *Packing stability map*).
    ///
    /// [`linear_system_critical_step`]: crate::stability::linear_system_critical_step
    Auto {
        /// Safety factor in `(0, 1]`.
        safety: f64,
        /// Largest step in s.
        max: f64,
    },
}

/// Settings of a [`Solver`] beyond the law, the particles and the domain.
///
/// Start from the defaults and set what differs, so that a new setting does not break the
/// code that builds these:
///
/// ```
/// use sinterdem::solver::{SolverParams, TimeStep};
/// let mut params = SolverParams::default();
/// params.time_step = TimeStep::Fixed(1e-7);
/// params.skin = 1e-4;
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct SolverParams {
    /// The particle integrator.
    pub integrator: Integrator,
    /// The time step.
    pub time_step: TimeStep,
    /// Neighbour-list skin in m.
    pub skin: f64,
    /// Gravitational acceleration in m/s^2.
    pub gravity: DVec3,
    /// Temperature history in K.
    pub temperature: Schedule,
    /// A stress-controlled periodic box (`None`: the domain stays as given).
    pub box_control: Option<BoxServo>,
    /// The energy drift that stops a run ([`DriftMonitor`]): a fraction of the run's energy
    /// scale, `None` to switch the check off. [`DriftMonitor::DEFAULT_LIMIT`] by default.
    pub energy_drift_limit: Option<f64>,
    /// Whether the solver keeps the energy books (`true`, the default): the contacts' stored
    /// energy, dissipation and virials ([`ContactStats`]), the per-particle dashpot and
    /// driving forces the books read, and [`Energy`] beyond the kinetic and potential
    /// energy. `false` makes the force loop compute the forces, the contact count and (with
    /// an automatic step) the critical step only, for a run that reads nothing else (the
    /// `packing` benchmark); the trajectory is the same bit for bit. Then the sums not kept
    /// read NaN ([`Solver::stats`]: `neck_sum`, `dissipation`, `dissipated_work`, `elastic`,
    /// the virials; [`Solver::energy`]: `elastic`, `dissipated`, `wall_work`,
    /// `driving_work`), and so do [`Solver::mean_stress`] and [`Solver::mean_neck_radius`].
    /// It needs `energy_drift_limit = None` and no `box_control` (which read the books): a
    /// [`ParameterError`] naming `energy_books` otherwise.
    #[cfg_attr(feature = "serde", serde(default = "books_default"))]
    pub energy_books: bool,
}

/// [`SolverParams::energy_books`] of a file that does not give it.
#[cfg(feature = "serde")]
fn books_default() -> bool {
    true
}

impl Default for SolverParams {
    /// The default integrator ([`Integrator::default`]); the automatic step at half the
    /// critical step, at most 1 s; a skin of 2 um (a fifth of the 10 um radius of the
    /// illustrative parameter set of `docs/model.md`: set it to a fraction of your largest
    /// radius); no gravity; 293.15 K; no box servo.
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            time_step: TimeStep::Auto {
                safety: 0.5,
                max: 1.0,
            },
            skin: 2e-6,
            gravity: DVec3::ZERO,
            temperature: Schedule::try_from(ScheduleSpec::Constant(293.15))
                .expect("a finite constant is a valid schedule"),
            box_control: None,
            energy_drift_limit: Some(DriftMonitor::DEFAULT_LIMIT),
            energy_books: true,
        }
    }
}

/// A stress-controlled periodic box: an isotropic strain rate that drives the mean normal
/// stress of the contacts ([`Solver::mean_stress`]) to a target.
///
/// Each step, before the particles move, the servo sets the strain rate
/// `e = gain (sigma - target(t))` (1/s; negative shrinks the box) from the mean stress
/// `sigma` of the last force evaluation, clamped to `|e dt| <= max_strain_per_step`, and
/// rescales the box lengths by `1 + e dt` about the box's `lo` corner, the positions
/// affinely with it. Particle velocities are peculiar velocities, relative to that affine
/// flow: the contacts see the approach the box imposes, a normal relative velocity of
/// `-((v_j - v_i) + e d) . n` (`d` the pair's minimum-image vector), so rate-form laws
/// (the Maxwell branch of [`Sintering`](crate::Sintering)) creep under it. The work the box
/// does on the contacts, `-e sum_k F_k |d_k| dt`, is booked in [`Energy::wall_work`].
///
/// Valid only with every axis periodic and no walls (a [`ParameterError`] otherwise).
///
/// Like [`WallMotion::Servo`], a massless proportional controller: it responds in about
/// `1/(gain K)` s, with `K` the packing's bulk stiffness (of order `Z phi k_n / (2 pi r)`
/// for coordination `Z`, packing fraction `phi`, contact stiffness `k_n` and radius `r`).
/// That time must be long beside a contact's period (`sqrt(m/k_n)`, after mass scaling) or
/// the box chatters, and `gain K dt` well below 1. It lags a creeping packing by `e/gain` in
/// stress. The stress is the contact part of the virial (no kinetic part): meaningful for a
/// quasi-static packing.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoxServo {
    /// Target mean normal stress in Pa (compression positive; 0 for free sintering).
    pub stress: Schedule,
    /// Strain rate per stress error, 1/(Pa s), > 0.
    pub gain: f64,
    /// Largest strain `|e dt|` of one step, in (0, 0.01] (e.g. 1e-5).
    pub max_strain_per_step: f64,
}

/// Why the solver stopped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// An input was out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The neighbour search refused the configuration.
    #[error(transparent)]
    Neighbour(#[from] NeighbourError),
    /// The run blew up.
    #[error(transparent)]
    Unstable(#[from] Instability),
    /// Two input spheres sit inside one another (coincident centres, or an overlap beyond the
    /// smaller radius): a placement mistake, not something a smaller step can fix.
    #[error(
        "particles {i} and {j} overlap by {overlap:.6e} m, more than the smaller radius {min_radius:.6e} m \
         (centres {distance:.6e} m apart): place them at most one radius into each other"
    )]
    Overlapping {
        /// The first particle, by its index in the order given to [`Solver::new`].
        i: u32,
        /// The second particle, likewise.
        j: u32,
        /// Their overlap, m.
        overlap: f64,
        /// The smaller of their radii, m.
        min_radius: f64,
        /// Their centre distance, m (0 for coincident centres).
        distance: f64,
    },
    /// A particle outside the periodic box on a periodic axis (it would be moved silently).
    #[error(
        "particle {particle}: coordinate {axis} = {value:e} m is outside the periodic box [{lo:e}, {hi:e}] m"
    )]
    OutsideBox {
        /// The particle, by its index in the order given.
        particle: u32,
        /// The axis, 0 (x), 1 (y) or 2 (z).
        axis: usize,
        /// Its coordinate, m.
        value: f64,
        /// The box's lower bound on that axis, m.
        lo: f64,
        /// The box's upper bound, m.
        hi: f64,
    },
    /// A sphere wider than the periodic box: it would touch its own image.
    #[error(
        "particle {particle}: diameter {diameter:e} m is not smaller than the periodic box length {length:e} m \
         on axis {axis}: it would touch its own image"
    )]
    LargerThanBox {
        /// The particle, by its index in the order given.
        particle: u32,
        /// The axis.
        axis: usize,
        /// Its diameter, m.
        diameter: f64,
        /// The box length on that axis, m.
        length: f64,
    },
    /// A checkpoint given to [`Solver::restore`] does not fit the law or this version.
    #[error("the checkpoint does not fit: {what} is {found}, expected {expected}")]
    Checkpoint {
        /// What does not fit (for example "law" or "checkpoint layout").
        what: &'static str,
        /// What the checkpoint holds.
        found: String,
        /// What would fit.
        expected: String,
    },
    /// The energy ledger drifted beyond [`SolverParams::energy_drift_limit`]: a slow blow-up.
    #[error(transparent)]
    Drift(#[from] EnergyDrift),
    /// The time step fell to zero or below the round-off of the time: with the automatic step,
    /// a contact's critical step (a dashpot or a spring far too strong for the masses) is that
    /// small.
    #[error(
        "the time step dt = {dt:.6e} s is lost in the round-off of the time t = {time:.6e} s \
         (the contacts' critical step is {critical_step:.6e} s): check the stiffness, damping \
         and mass scaling"
    )]
    StepUnderflow {
        /// The step in s.
        dt: f64,
        /// The time in s.
        time: f64,
        /// The smallest critical step of the contacts and the packing in s.
        critical_step: f64,
    },
}

/// The energy ledger of a run, in J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Energy {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Energy stored in the contacts ([`ContactModel::stored_energy`]).
    pub elastic: f64,
    /// Potential energy in gravity, `-sum m g.x`.
    pub potential: f64,
    /// Energy dissipated in the contacts so far: the dissipated power
    /// ([`ContactForce::dissipation`](crate::law::ContactForce::dissipation)) integrated over
    /// the part of each step its force kicks, its dashpot part at the velocity the kick moves
    /// the particles with (`docs/model.md` section 5.1), plus every step's
    /// [`ContactForce::dissipated_work`](crate::law::ContactForce::dissipated_work).
    pub dissipated: f64,
    /// Work done on the particles by the walls so far, and by a [`BoxServo`] on the contacts.
    pub wall_work: f64,
    /// Work done so far by the contacts' driving forces
    /// ([`ContactForce::driving`](crate::law::ContactForce::driving), the sintering force): the
    /// surface energy they released.
    pub driving_work: f64,
}

impl Energy {
    /// The books not kept ([`SolverParams::energy_books`]): NaN but the kinetic and potential
    /// energy (which [`Solver::energy`] sums over the particles).
    const UNKEPT: Self = Self {
        kinetic: 0.0,
        elastic: f64::NAN,
        potential: 0.0,
        dissipated: f64::NAN,
        wall_work: f64::NAN,
        driving_work: f64::NAN,
    };

    /// `kinetic + elastic + potential + dissipated - wall_work - driving_work`: constant in an
    /// exact integration, and to second order in the step in the solver's books
    /// (`docs/model.md` section 5.1).
    #[must_use]
    pub fn balance(&self) -> f64 {
        self.kinetic + self.elastic + self.potential + self.dissipated - self.wall_work - self.driving_work
    }
}

/// Contact statistics of the last evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactStats {
    /// Particle-particle contacts with `u > 0`.
    pub contacts: usize,
    /// Particle-wall contacts with `u > 0`.
    pub wall_contacts: usize,
    /// Sum of the neck radii of the particle-particle contacts, m.
    pub neck_sum: f64,
    /// Total dissipated power, W ([`ContactForce::dissipation`](crate::law::ContactForce::dissipation) summed).
    pub dissipation: f64,
    /// Energy dissipated as increments over the last step, J
    /// ([`ContactForce::dissipated_work`](crate::law::ContactForce::dissipated_work) summed).
    pub dissipated_work: f64,
    /// Energy stored in the contacts, J ([`ContactModel::stored_energy`] summed).
    pub elastic: f64,
    /// Smallest critical step of the evaluated contacts, s (infinite without contacts).
    pub critical_step: f64,
    /// Contact part of the virial, `sum_k F_k |d_k|` over the touching particle-particle
    /// pairs (normal force compression positive times centre distance), J; wall contacts
    /// not included. [`Solver::mean_stress`] divides it by three times the volume.
    pub virial: f64,
    /// `sum_k F_s,k |d_k|`, the driving forces' part of the virial (sign apart), J: the box
    /// servo's strain rate times it is their power through the box.
    pub driving_virial: f64,
    /// The dashpot forces' part of the virial
    /// ([`ContactForce::damping`](crate::law::ContactForce::damping) times the distance), J.
    pub damping_virial: f64,
    /// Whether any contact had a dashpot or a driving force: the books' per-particle passes
    /// for them are skipped otherwise.
    has_damping: bool,
    has_driving: bool,
}

impl ContactStats {
    fn add(&mut self, o: &Self) {
        self.contacts += o.contacts;
        self.wall_contacts += o.wall_contacts;
        self.neck_sum += o.neck_sum;
        self.dissipation += o.dissipation;
        self.dissipated_work += o.dissipated_work;
        self.elastic += o.elastic;
        self.critical_step = self.critical_step.min(o.critical_step);
        self.virial += o.virial;
        self.driving_virial += o.driving_virial;
        self.damping_virial += o.damping_virial;
        self.has_damping |= o.has_damping;
        self.has_driving |= o.has_driving;
    }

    /// The sums the books read, marked not kept ([`SolverParams::energy_books`]).
    fn unkept(&mut self) {
        for x in [
            &mut self.neck_sum,
            &mut self.dissipation,
            &mut self.dissipated_work,
            &mut self.elastic,
            &mut self.virial,
            &mut self.driving_virial,
            &mut self.damping_virial,
        ] {
            *x = f64::NAN;
        }
        // No books' per-particle passes.
        self.has_damping = false;
        self.has_driving = false;
    }

    const EMPTY: Self = Self {
        contacts: 0,
        wall_contacts: 0,
        neck_sum: 0.0,
        dissipation: 0.0,
        dissipated_work: 0.0,
        elastic: 0.0,
        critical_step: f64::INFINITY,
        virial: 0.0,
        driving_virial: 0.0,
        damping_virial: 0.0,
        has_damping: false,
        has_driving: false,
    };
}

/// The minimal DEM solver, generic over the contact law `L` of the particle pairs and the
/// law `W` of the particle-wall contacts (the same law by default: [`Solver::new`]; another
/// one with [`Solver::with_wall_law`], say a non-cohesive [`KelvinVoigt`](crate::KelvinVoigt)
/// die around a sintering powder).
#[derive(Debug, Clone)]
pub struct Solver<L: ContactModel, W: ContactModel = L> {
    law: L,
    /// The law of the particle-wall contacts.
    wall_law: W,
    particles: Particles,
    domain: Domain,
    walls: Vec<Wall>,
    params: SolverParams,
    list: VerletList,
    states: Vec<L::State>,
    spare_states: Vec<L::State>,
    /// The pair list in blocks for the force pass ([`parallel::force_pass`]).
    blocks: parallel::Blocks,
    /// The dashpot forces on each particle from the last evaluation, for the books
    /// ([`crate::ledger`]).
    damping_force: Vec<DVec3>,
    /// The driving forces ([`ContactForce::driving`](crate::law::ContactForce::driving)) of
    /// the contacts per particle (empty when no law has one), and per wall on its spheres, for the books.
    driving_force: Vec<DVec3>,
    wall_driving: Vec<DVec3>,
    /// The dashpot forces of each wall on its spheres, for the books.
    wall_damping: Vec<DVec3>,
    wall_states: Vec<Vec<W::State>>,
    time: f64,
    dt: f64,
    /// The automatic step from the contacts alone (`safety` times the smaller of their
    /// critical step and the packing bound, at most `max`); `dt` is it or the free-flight
    /// bound, whichever is smaller.
    contact_dt: f64,
    /// Largest distance a particle may travel in one automatic step, m
    /// ([`FREE_FLIGHT_FRACTION`] of the skin or of the smallest radius).
    free_flight: f64,
    steps: u64,
    /// Strain rate of the box servo in the current step, 1/s (0 without one).
    strain_rate: f64,
    stats: ContactStats,
    energy: Energy,
    drift: Option<DriftMonitor>,
    block_results: Vec<parallel::BlockResult>,
    /// `index_by_id[id]`: where the particle the caller passed as number `id` is now.
    index_by_id: Vec<u32>,
    /// The packing's critical step of the last refresh (`step_bound.rs`), with an
    /// automatic step.
    bound: PackingBound,
    /// With a fixed step, the bound of the contacts of the first time it was asked for.
    fixed_bound: std::sync::OnceLock<PackingBound>,
}

/// What one chunk of the pair loop needs to read. `R`: whether the law reads the effective
/// radius ([`ContactModel::reads_effective_radius`]); without, the loop leaves it NaN and
/// saves its three divisions per contact. `G`: whether the run has an automatic step or a
/// straining box (without, the loop tests neither per contact: `auto_step` is then false and
/// `strain_rate` 0). `F`: what a contact puts into the sums, and whether the books' sums are
/// kept ([`parallel::PairSum::BOOKS`]).
struct PairInputs<'a, L, const R: bool, const G: bool, F> {
    law: &'a L,
    step: &'a Step,
    integrator: Integrator,
    domain: &'a Domain,
    x: &'a [DVec3],
    v: &'a [DVec3],
    radius: &'a [f64],
    inv_mass: &'a [f64],
    auto_step: bool,
    /// Strain rate of the box, 1/s: the affine part `e d` of each pair's relative velocity.
    strain_rate: f64,
    sum: core::marker::PhantomData<F>,
}

impl<L, const R: bool, const G: bool, F> PairInputs<'_, L, R, G, F> {
    /// The velocity of `b` relative to the first particle's `va` at separation `d`, the box's
    /// affine part included.
    #[inline(always)]
    fn relative(&self, b: usize, va: DVec3, d: DVec3) -> DVec3 {
        if G && self.strain_rate != 0.0 {
            (self.v[b] - va) + self.strain_rate * d
        } else {
            self.v[b] - va
        }
    }
}

/// The report of a pair at a NaN distance (`overlap` NaN), as the pair loop's check after
/// the law would make it: the normal `+x` (no positive distance), the kinematics not finite.
#[cold]
#[inline(never)]
fn nan_distance(overlap: f64, relative: DVec3, ra: f64, rb: f64, m_eff: f64) -> (Kinematics, Symptom) {
    let kin = Kinematics {
        overlap,
        normal_velocity: -relative.dot(DVec3::X),
        effective_radius: crate::geometry::effective(ra, rb),
        effective_mass: m_eff,
        min_radius: if rb < ra { rb } else { ra },
    };
    (kin, Symptom::NonFinite)
}

impl<L: ContactModel, const R: bool, const G: bool, F: parallel::PairSum> parallel::PairEval
    for PairInputs<'_, L, R, G, F>
{
    type State = L::State;
    /// Position, velocity, radius and inverse mass.
    type First = (DVec3, DVec3, f64, f64);
    type Force = F;

    #[inline(always)]
    fn first(&self, a: usize) -> Self::First {
        (self.x[a], self.v[a], self.radius[a], self.inv_mass[a])
    }

    #[inline(always)]
    fn local(&self) -> Self {
        let n = self.x.len();
        Self {
            v: &self.v[..n],
            radius: &self.radius[..n],
            inv_mass: &self.inv_mass[..n],
            ..*self
        }
    }

    // `!(overlap > 0.0)` is meant: it holds for a NaN overlap too, which is then told apart.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    fn pair(
        &self,
        &(xa, va, ra, inv_ma): &Self::First,
        b: usize,
        image: Image,
        state: &mut L::State,
        s: &mut ContactStats,
    ) -> Result<Option<F>, (Kinematics, Symptom)> {
        let xb = if image.is_zero() {
            self.x[b]
        } else {
            self.x[b] + self.domain.shift(image)
        };
        let d = xb - xa;
        let rb = self.radius[b];
        let dist2 = d.length_squared();
        let reach = ra + rb;
        if dist2 >= reach * reach {
            *state = L::State::default();
            return Ok(None);
        }
        let dist = dist2.sqrt();
        let overlap = reach - dist;
        if !(overlap > 0.0) {
            if overlap <= 0.0 {
                // sqrt rounded up to the contact distance: not touching after all.
                *state = L::State::default();
                return Ok(None);
            }
            // A NaN distance, reported as the law's check below would (without the law's
            // evaluation): the contact's test `overlap > 0` is then known true below.
            let m_eff = 1.0 / (inv_ma + self.inv_mass[b]);
            return Err(nan_distance(overlap, self.relative(b, va, d), ra, rb, m_eff));
        }
        // The coincident spheres' normal out of line, so that the division is a branch
        // taken, not a select computed every time.
        let n = if dist > 0.0 { d / dist } else { coincident_normal() };
        let relative = self.relative(b, va, d);
        let kin = Kinematics {
            overlap,
            normal_velocity: -relative.dot(n),
            // The same expressions as `Kinematics::new`, so a pair run here and through
            // `pair::dynamic` agree bit for bit.
            effective_radius: if R {
                crate::geometry::effective(ra, rb)
            } else {
                f64::NAN
            },
            effective_mass: 1.0 / (inv_ma + self.inv_mass[b]),
            // `ra.min(rb)` for the radii the solver validated (finite, > 0): one `minsd`,
            // without `min`'s NaN case.
            min_radius: if rb < ra { rb } else { ra },
        };
        // A run that reads only the total (no books, no automatic step) asks the law for it
        // alone, so that a law inlined here computes nothing else.
        let reads_parts = F::BOOKS || (G && self.auto_step);
        let f = if !reads_parts {
            ContactForce {
                total: self.law.evaluate_total(&kin, state, self.step),
                ..ContactForce::ZERO
            }
        } else {
            self.law.evaluate(&kin, state, self.step)
        };
        // `overlap <= min_radius` is false for a NaN overlap; the velocity is checked
        // here because a law given a NaN velocity may well return a finite force.
        // `total` and the velocity both finite: `x * 0` is a zero for a finite `x`, NaN for
        // an infinity or a NaN, and so is the sum of two of them.
        let finite = f.total * 0.0 + kin.normal_velocity * 0.0 == 0.0;
        if !(finite && kin.overlap <= kin.min_radius) {
            // The report carries the whole kinematics.
            let kin = Kinematics {
                effective_radius: crate::geometry::effective(ra, rb),
                ..kin
            };
            let symptom = if f.total.is_finite() && kin.is_finite() {
                Symptom::Overlap
            } else {
                Symptom::NonFinite
            };
            return Err((kin, symptom));
        }
        s.contacts += 1;
        if G && self.auto_step {
            s.critical_step = s
                .critical_step
                .min(contact_critical_step(self.law, self.integrator, &kin, &f));
        }
        if !F::BOOKS {
            return Ok(Some(F::new(n, f.total, f.damping, f.driving)));
        }
        // Parts that are zero add nothing (but the sign of a zero sum): a law whose part is
        // zero by construction (Kelvin-Voigt's driving force, neck radius, dissipated work)
        // then pays nothing for it, the test folding away.
        s.dissipation += f.dissipation;
        if f.dissipated_work != 0.0 {
            s.dissipated_work += f.dissipated_work;
        }
        s.elastic += self.law.stored_energy(&kin, state, &f);
        let neck = self.law.neck_radius(&kin, state);
        if neck != 0.0 {
            s.neck_sum += neck;
        }
        s.virial += f.total * dist;
        if f.driving != 0.0 {
            s.driving_virial += f.driving * dist;
            s.has_driving = true;
        }
        if f.damping != 0.0 {
            s.damping_virial += f.damping * dist;
            s.has_damping = true;
        }
        Ok(Some(F::new(n, f.total, f.damping, f.driving)))
    }
}

/// The normal of two coincident spheres (`+x`), out of line: the pair loop's rare case.
#[cold]
#[inline(never)]
fn coincident_normal() -> DVec3 {
    DVec3::X
}

impl<L: ContactModel> Solver<L> {
    /// A solver for `particles` in `domain` between `walls`, evaluating every contact, the
    /// particle-wall contacts too, with `law`: [`Solver::with_wall_law`] with `law` for both.
    ///
    /// # Errors
    /// As [`Solver::with_wall_law`].
    pub fn new(
        law: L,
        particles: Particles,
        domain: Domain,
        walls: Vec<Wall>,
        params: SolverParams,
    ) -> Result<Self, SolverError> {
        Self::with_wall_law(law.clone(), law, particles, domain, walls, params)
    }
}

impl<L: ContactModel, W: ContactModel> Solver<L, W> {
    /// A solver for `particles` in `domain` between `walls`, evaluating the particle pairs
    /// with `law` and the particle-wall contacts with `wall_law`. Forces are evaluated once
    /// here, so the first [`step`](Self::step) starts from them.
    ///
    /// **The particles are reordered here**, sorted by neighbour-list cell so that neighbours
    /// sit close in memory: particle `k` of [`particles`](Self::particles) is in general not
    /// the `k`-th particle passed in. Each keeps its index in the order given as its id
    /// ([`Particles::id`], [`particle_ids`](Self::particle_ids)); a caller that indexes by its
    /// own order goes through [`index_of`](Self::index_of) or
    /// [`Particles::in_caller_order`]. The VTU snapshots carry the id as point data. The
    /// order does not change after this.
    ///
    /// # Errors
    /// [`SolverError::Parameter`] for invalid settings (also for particle ids that are not
    /// `0..n` each once), [`SolverError::Neighbour`] when the
    /// neighbour search refuses the particles, [`SolverError::Unstable`] if the initial forces
    /// are not finite.
    pub fn with_wall_law(
        law: L,
        wall_law: W,
        particles: Particles,
        domain: Domain,
        walls: Vec<Wall>,
        params: SolverParams,
    ) -> Result<Self, SolverError> {
        let dt = match params.time_step {
            TimeStep::Fixed(dt) => positive("time_step", dt, "a finite value > 0 s")?,
            TimeStep::Auto { safety, max } => {
                if !(safety > 0.0 && safety <= 1.0) {
                    return Err(ParameterError::new("safety", safety, "a value in (0, 1]").into());
                }
                positive("max time step", max, "a finite value > 0 s")?
            }
        };
        if let Some(b) = &params.box_control {
            if domain.periodic() != [true; 3] {
                return Err(ParameterError::new(
                    "box_control periodic axes",
                    domain.periodic().iter().filter(|p| **p).count() as f64,
                    "3: a box servo needs every axis periodic",
                )
                .into());
            }
            if !walls.is_empty() {
                return Err(ParameterError::new(
                    "box_control walls",
                    walls.len() as f64,
                    "0: a box servo and walls are not combined",
                )
                .into());
            }
            positive("box_control gain", b.gain, "a finite value > 0 1/(Pa s)")?;
            if !(b.max_strain_per_step > 0.0 && b.max_strain_per_step <= 0.01) {
                return Err(ParameterError::new(
                    "box_control max_strain_per_step",
                    b.max_strain_per_step,
                    "a value in (0, 0.01]",
                )
                .into());
            }
        }
        check_placement(&particles, &domain)?;
        if let Some(limit) = params.energy_drift_limit {
            positive(
                "energy_drift_limit",
                limit,
                "a finite fraction > 0 of the energy scale",
            )?;
        }
        if !params.energy_books {
            let expected = if params.energy_drift_limit.is_some() {
                Some("1 (true) with an energy_drift_limit, which reads the books")
            } else if params.box_control.is_some() {
                Some("1 (true) with a box_control, which reads the virial")
            } else {
                None
            };
            if let Some(expected) = expected {
                return Err(ParameterError::new("energy_books", 0.0, expected).into());
            }
        }
        let list = VerletList::new(params.skin)?;
        let drift = params.energy_drift_limit.map(DriftMonitor::new);
        let n = particles.len();
        let free_flight = free_flight_distance(params.skin, &particles.radius);
        // The per-particle driving forces only where some law has them.
        let books = params.energy_books;
        let driving = books && (law.has_driving() || (!walls.is_empty() && wall_law.has_driving()));
        let mut solver = Self {
            driving_force: if driving { vec![DVec3::ZERO; n] } else { Vec::new() },
            law,
            wall_law,
            wall_states: vec![vec![W::State::default(); n]; walls.len()],
            wall_driving: vec![DVec3::ZERO; walls.len()],
            wall_damping: vec![DVec3::ZERO; walls.len()],
            particles,
            domain,
            walls,
            params,
            list,
            states: Vec::new(),
            spare_states: Vec::new(),
            blocks: parallel::Blocks::default(),
            damping_force: if books { vec![DVec3::ZERO; n] } else { Vec::new() },
            time: 0.0,
            dt,
            contact_dt: dt,
            free_flight,
            steps: 0,
            strain_rate: 0.0,
            stats: ContactStats::EMPTY,
            energy: if books { Energy::default() } else { Energy::UNKEPT },
            drift,
            block_results: Vec::new(),
            index_by_id: Vec::new(),
            bound: PackingBound::NONE,
            fixed_bound: std::sync::OnceLock::new(),
        };
        // Sort the particles by cell once (cells in Morton order), so that neighbours sit
        // close in memory and the force loop's blocks are compact; `Particles::id` keeps the
        // caller's numbering. States are all default yet, so nothing to carry.
        let order = locality_order(
            &solver.particles.position,
            &solver.particles.radius,
            solver.params.skin,
        );
        solver.particles.permute(&order);
        drop(order);
        solver.index_by_id = index_by_id(&solver.particles.id)?;
        solver.rebuild()?;
        solver.check_overlaps()?;
        solver.evaluate_forces(dt)?;
        // The books' starting balance.
        solver.check_drift(dt)?;
        // An automatic step bounds the packing now; a fixed step only when the bound is
        // asked for (the step an instability suggests), so that a run that never asks does
        // not pay the pass's buffers (some 300 bytes per particle at its peak).
        if matches!(solver.params.time_step, TimeStep::Auto { .. }) {
            solver.refresh_packing_bound(dt, true);
        }
        solver.update_time_step()?;
        Ok(solver)
    }

    /// The particles, in the solver's (cell-sorted) order: see [`Solver::new`] and
    /// [`index_of`](Self::index_of).
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The particles, for a caller that sets velocities or positions between steps (in the
    /// solver's order; the ids and the number of particles must stay as they are).
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.particles
    }

    /// The id of each particle, in the solver's order: `particle_ids()[k]` is the index in
    /// the order given to [`Solver::new`] of the particle now at `k` (the same as
    /// `particles().id`).
    #[must_use]
    pub fn particle_ids(&self) -> &[u32] {
        &self.particles.id
    }

    /// Where the particle the caller passed as number `id` (its index in the order given to
    /// [`Solver::new`]) is now: the `k` with `particles().id[k] == id`; `None` for an `id`
    /// out of range.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::neighbour::Domain;
    /// use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
    /// use sinterdem::{KelvinVoigt, KelvinVoigtParams};
    /// let x: Vec<DVec3> = (0..8).map(|i| DVec3::new(7.5 - i as f64, 0.5, 0.5) * 1e-3).collect();
    /// let particles = Particles::new(x.clone(), vec![DVec3::ZERO; 8], vec![0.4e-3; 8], 2500.0, 1.0)?;
    /// let mut params = SolverParams::default();
    /// params.time_step = TimeStep::Fixed(1e-7);
    /// params.skin = 1e-4;
    /// let domain = Domain::new(DVec3::ZERO, DVec3::splat(8e-3), [true; 3])?;
    /// let law = KelvinVoigt::new(KelvinVoigtParams::default())?;
    /// let solver = Solver::new(law, particles, domain, vec![], params)?;
    /// for (id, x0) in x.iter().enumerate() {
    ///     let k = solver.index_of(id as u32).unwrap();
    ///     assert_eq!(solver.particles().position[k], *x0);
    /// }
    /// // In the caller's order again: the input positions.
    /// assert_eq!(solver.particles().in_caller_order(&solver.particles().position)?, x);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.index_by_id.get(id as usize).map(|&k| k as usize)
    }

    /// The law of the particle pairs.
    #[must_use]
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law of the particle-wall contacts.
    #[must_use]
    pub fn wall_law(&self) -> &W {
        &self.wall_law
    }

    /// The particle-wall contact states: `wall_states()[w][k]` is that of wall `w` with the
    /// particle at `k` (the solver's order), the default state where they do not touch.
    #[must_use]
    pub fn wall_states(&self) -> &[Vec<W::State>] {
        &self.wall_states
    }

    /// The walls.
    #[must_use]
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The domain.
    #[must_use]
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The neighbour list (pairs and their periodic images). Its particle indices are the
    /// solver's; [`particle_ids`](Self::particle_ids) maps them to the caller's.
    #[must_use]
    pub fn neighbour_list(&self) -> &VerletList {
        &self.list
    }

    /// The per-pair contact states, parallel to `neighbour_list().pairs()`.
    #[must_use]
    pub fn states(&self) -> &[L::State] {
        &self.states
    }

    /// Time in s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step the next [`step`](Self::step) will take, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Contact statistics of the last force evaluation.
    #[must_use]
    pub fn stats(&self) -> &ContactStats {
        &self.stats
    }

    /// The energy ledger now (kinetic and potential energy are summed over the particles on
    /// each call).
    #[must_use]
    pub fn energy(&self) -> Energy {
        Energy {
            kinetic: self.particles.kinetic_energy(),
            elastic: self.stats.elastic,
            potential: self.potential_energy(),
            ..self.energy
        }
    }

    /// Temperature now, K.
    #[must_use]
    pub fn temperature(&self) -> f64 {
        self.params.temperature.value(self.time)
    }

    /// Mean number of particle-particle contacts per particle (wall contacts not counted).
    #[must_use]
    pub fn coordination(&self) -> f64 {
        if self.particles.is_empty() {
            0.0
        } else {
            2.0 * self.stats.contacts as f64 / self.particles.len() as f64
        }
    }

    /// Mean neck radius of the particle-particle contacts, m (0 without contacts).
    #[must_use]
    pub fn mean_neck_radius(&self) -> f64 {
        if self.stats.contacts == 0 {
            0.0
        } else {
            self.stats.neck_sum / self.stats.contacts as f64
        }
    }

    /// Mean normal stress of the particle-particle contacts, Pa (compression positive): the
    /// contact part of the virial over three times [`domain_volume`](Self::domain_volume),
    /// `sum_k F_k |d_k| / (3 V)`, from the last force evaluation (no kinetic part; wall
    /// contacts not included, so it is the stress of a periodic packing; 0 in an unbounded
    /// domain).
    #[must_use]
    pub fn mean_stress(&self) -> f64 {
        let v = self.domain_volume();
        if v.is_finite() && v > 0.0 {
            self.stats.virial / (3.0 * v)
        } else {
            0.0
        }
    }

    /// Strain rate of the box servo in the last step, 1/s (negative: the box shrank; 0
    /// without a [`BoxServo`]).
    #[must_use]
    pub fn strain_rate(&self) -> f64 {
        self.strain_rate
    }

    /// Extents of the box per axis, m: the gap between two opposing axis-aligned walls if
    /// there are such walls, else the domain's length.
    #[must_use]
    pub fn extents(&self) -> DVec3 {
        walls::extents(&self.domain, &self.walls)
    }

    /// Volume in m^3 the particles occupy: the product of the [`extents`](Self::extents).
    #[must_use]
    pub fn domain_volume(&self) -> f64 {
        let e = self.extents();
        e.x * e.y * e.z
    }

    /// Relative density: particle volume over [`domain_volume`](Self::domain_volume)
    /// (overlaps not subtracted).
    #[must_use]
    pub fn relative_density(&self) -> f64 {
        self.particles.volume() / self.domain_volume()
    }

    /// Per-particle coordination and mean neck radius (m) of the current contacts, for output,
    /// in the solver's order ([`Particles::in_caller_order`] gives the caller's).
    #[must_use]
    pub fn per_particle_contacts(&self) -> (Vec<u32>, Vec<f64>) {
        let n = self.particles.len();
        let (mut z, mut neck) = (vec![0u32; n], vec![0.0; n]);
        let pairs = self.list.pairs();
        let x = &self.particles.position;
        for (k, p) in pairs.iter().enumerate() {
            let (a, b) = (p.i as usize, p.j as usize);
            let d = x[b] + self.domain.shift(p.image) - x[a];
            let (ra, rb) = (self.particles.radius[a], self.particles.radius[b]);
            let u = ra + rb - d.length();
            if u > 0.0 {
                let kin = Kinematics::new(u, 0.0, ra, rb, self.particles.mass[a], self.particles.mass[b]);
                let r = self.law.neck_radius(&kin, &self.states[k]);
                for q in [a, b] {
                    z[q] += 1;
                    neck[q] += r;
                }
            }
        }
        for (nk, zk) in neck.iter_mut().zip(&z) {
            if *zk > 0 {
                *nk /= f64::from(*zk);
            }
        }
        (z, neck)
    }

    fn potential_energy(&self) -> f64 {
        let g = self.params.gravity;
        if g == DVec3::ZERO {
            return 0.0;
        }
        -self
            .particles
            .mass
            .iter()
            .zip(&self.particles.position)
            .map(|(m, x)| m * g.dot(*x))
            .sum::<f64>()
    }

    /// Rebuilds the neighbour list and carries the contact states over to it.
    fn rebuild(&mut self) -> Result<(), SolverError> {
        for x in &mut self.particles.position {
            *x = self.domain.wrap(*x);
        }
        let (x, r) = (&self.particles.position, &self.particles.radius);
        if core::mem::size_of::<L::State>() == 0 {
            // A law without state (Kelvin-Voigt's `()`) has nothing to carry over: every state
            // is the default, and a `Vec` of a zero-sized type holds no memory. No previous
            // list is kept then: the new one is built in the old one's place.
            self.list.build_in_place(&self.domain, x, r)?;
            self.states.clear();
            self.states.resize(self.list.pairs().len(), L::State::default());
        } else {
            self.list.build(&self.domain, x, r)?;
            carry_over(
                self.list.previous(),
                &self.states,
                self.list.pairs(),
                &mut self.spare_states,
                L::State::default(),
            )?;
            core::mem::swap(&mut self.states, &mut self.spare_states);
        }
        self.blocks.index(self.particles.len(), self.list.pairs());
        Ok(())
    }

    /// Evaluates every contact with a step of `dt` ending now, filling the particle forces.
    fn evaluate_forces(&mut self, dt: f64) -> Result<(), SolverError> {
        let step = Step::new(dt, self.time, self.params.temperature.value(self.time))?;
        self.law.prepare(&step);
        self.wall_law.prepare(&step);
        let p = &mut self.particles;
        let g = self.params.gravity;
        let auto_step = matches!(self.params.time_step, TimeStep::Auto { .. });
        macro_rules! pass {
            ($r:literal, $g:literal, $f:ty) => {
                parallel::force_pass(
                    &PairInputs::<L, $r, $g, $f> {
                        law: &self.law,
                        step: &step,
                        integrator: self.params.integrator,
                        domain: &self.domain,
                        x: &p.position,
                        v: &p.force_velocity,
                        radius: &p.radius,
                        inv_mass: &p.inv_mass,
                        auto_step,
                        strain_rate: self.strain_rate,
                        sum: core::marker::PhantomData,
                    },
                    self.list.pairs(),
                    &mut self.states,
                    &mut self.blocks,
                    [
                        &mut p.force,
                        &mut self.damping_force,
                        &mut self.driving_force,
                    ],
                    &p.mass,
                    g,
                    &mut self.block_results,
                )
            };
        }
        // The per-contact tests of the automatic step and the box's strain only where either
        // is on.
        let general = auto_step || self.strain_rate != 0.0;
        macro_rules! tests {
            ($r:literal, $f:ty) => {
                if general {
                    pass!($r, true, $f)
                } else {
                    pass!($r, false, $f)
                }
            };
        }
        // What the sums keep: with the books, the driving part only for a law that has one.
        macro_rules! sums {
            ($r:literal) => {
                if !self.params.energy_books {
                    tests!($r, parallel::TotalForce)
                } else if self.law.has_driving() {
                    tests!($r, parallel::PairForce)
                } else {
                    tests!($r, parallel::DampedForce)
                }
            };
        }
        if self.law.reads_effective_radius() {
            sums!(true);
        } else {
            sums!(false);
        }
        let mut stats = ContactStats::EMPTY;
        for &(s, failure) in &self.block_results {
            if let Some((k, kin, symptom)) = failure {
                return Err(self.instability(k, &kin, symptom, &step).into());
            }
            stats.add(&s);
        }
        let walls = self.walls.iter_mut().zip(&mut self.wall_states);
        let ledger = self.wall_driving.iter_mut().zip(&mut self.wall_damping);
        let mut failure = None;
        'walls: for (w_index, ((w, states), (w_driving, w_damping))) in walls.zip(ledger).enumerate() {
            w.force = DVec3::ZERO;
            *w_driving = DVec3::ZERO;
            *w_damping = DVec3::ZERO;
            let wall_velocity = w.velocity();
            for (q, state) in states.iter_mut().enumerate() {
                let geo = sphere_wall(&p.force_sphere(q), w.point, w.normal, wall_velocity);
                if !geo.kinematics.in_contact() {
                    *state = W::State::default();
                    continue;
                }
                let f = self.wall_law.evaluate(&geo.kinematics, state, &step);
                if !(f.total.is_finite()
                    && geo.kinematics.overlap <= p.radius[q]
                    && geo.kinematics.normal_velocity.is_finite())
                {
                    let symptom = if f.total.is_finite() && geo.kinematics.is_finite() {
                        Symptom::Overlap
                    } else {
                        Symptom::NonFinite
                    };
                    let kin = geo.kinematics;
                    failure = Some(Instability {
                        contact: p.id[q] as usize,
                        wall: Some(w_index),
                        law: self.wall_law.name(),
                        time: self.time,
                        dt,
                        stable_dt: probe_step(&self.wall_law, self.params.integrator, &kin, &step),
                        symptom,
                    });
                    break 'walls;
                }
                // The sphere is particle i of the contact: it feels -F n, the wall +F n.
                let fv = f.total * geo.normal;
                p.force[q] -= fv;
                if let Some(d) = self.damping_force.get_mut(q) {
                    *d -= f.damping * geo.normal;
                }
                if let Some(g) = self.driving_force.get_mut(q) {
                    *g += f.driving * geo.normal;
                }
                *w_driving += f.driving * geo.normal;
                *w_damping -= f.damping * geo.normal;
                stats.has_damping |= f.damping != 0.0;
                stats.has_driving |= f.driving != 0.0;
                w.force += fv;
                stats.wall_contacts += 1;
                stats.dissipation += f.dissipation;
                stats.dissipated_work += f.dissipated_work;
                stats.elastic += self.wall_law.stored_energy(&geo.kinematics, state, &f);
                if auto_step {
                    stats.critical_step = stats.critical_step.min(contact_critical_step(
                        &self.wall_law,
                        self.params.integrator,
                        &geo.kinematics,
                        &f,
                    ));
                }
            }
        }
        if let Some(mut failure) = failure {
            failure.stable_dt = failure.stable_dt.min(self.packing_bound().dt);
            return Err(failure.into());
        }
        if !self.params.energy_books {
            stats.unkept();
        }
        self.stats = stats;
        Ok(())
    }

    fn instability(&self, k: usize, kin: &Kinematics, symptom: Symptom, step: &Step) -> Instability {
        Instability {
            contact: k,
            wall: None,
            law: self.law.name(),
            time: self.time,
            dt: step.dt(),
            stable_dt: probe_step(&self.law, self.params.integrator, kin, step).min(self.packing_bound().dt),
            symptom,
        }
    }

    /// The box servo's part of a step of `dt`: sets the strain rate from the last mean
    /// stress, rescales the box and the positions about `lo`; returns the power the box
    /// puts into the contacts at the start of the step, `-e sum F |d|` (0 without a servo).
    fn servo_box(&mut self, dt: f64) -> Result<f64, SolverError> {
        let Some(b) = &self.params.box_control else {
            return Ok(0.0);
        };
        let target = b.stress.value(self.time);
        let limit = b.max_strain_per_step;
        let strain = (b.gain * (self.mean_stress() - target) * dt).clamp(-limit, limit);
        self.strain_rate = strain / dt;
        let power = -self.strain_rate * self.stats.virial;
        if strain != 0.0 {
            let scale = 1.0 + strain;
            let lo = self.domain.lo();
            let hi = lo + (self.domain.hi() - lo) * scale;
            self.domain = Domain::new(lo, hi, self.domain.periodic())?;
            for x in &mut self.particles.position {
                *x = lo + (*x - lo) * scale;
            }
        }
        Ok(power)
    }

    /// The slow-blow-up check of the books after a step of `dt`.
    fn check_drift(&mut self, dt: f64) -> Result<(), EnergyDrift> {
        let Some(mut monitor) = self.drift else {
            return Ok(());
        };
        let e = self.energy();
        let magnitude = e.kinetic + e.elastic + e.wall_work.abs() + e.dissipated.abs();
        let checked = monitor.check(e.balance(), magnitude, e.potential);
        self.drift = Some(monitor);
        checked.map_err(|drift| monitor.error(drift, self.time, dt))
    }

    fn update_time_step(&mut self) -> Result<(), SolverError> {
        if let TimeStep::Auto { safety, max } = self.params.time_step {
            self.refresh_packing_bound(self.dt, false);
            let c = self.stats.critical_step.min(self.bound.dt);
            if c.is_finite() {
                self.contact_dt = (safety * c).min(max);
            }
            self.dt = self.contact_dt.min(self.free_flight_step());
        }
        // A step lost in the round-off of the time (a dashpot so strong that its critical step
        // underflows) would leave the run standing still: stop instead.
        if !(self.dt > 0.0 && self.time + self.dt > self.time) {
            return Err(SolverError::StepUnderflow {
                dt: self.dt,
                time: self.time,
                critical_step: self.stats.critical_step.min(self.packing_bound().dt),
            });
        }
        Ok(())
    }

    /// The longest step in which no particle (and no wall) travels more than `free_flight`
    /// m, from the largest speed `v` and acceleration `a` now: the root of
    /// `v dt + a dt^2 / 2 = L`, written `2 L / (v + sqrt(v^2 + 2 a L))` so that it stays exact
    /// for `a = 0` (infinite when nothing moves or accelerates).
    fn free_flight_step(&self) -> f64 {
        let p = &self.particles;
        let (mut v2, mut a2) = (0.0f64, 0.0f64);
        for ((v, f), w) in p.velocity.iter().zip(&p.force).zip(&p.inv_mass) {
            v2 = v2.max(v.length_squared());
            a2 = a2.max(f.length_squared() * w * w);
        }
        for w in &self.walls {
            v2 = v2.max(w.velocity().length_squared());
        }
        let (v, a, l) = (v2.sqrt(), a2.sqrt(), self.free_flight);
        let step = 2.0 * l / (v + (v2 + 2.0 * a * l).sqrt());
        // NaN (a non-finite velocity) leaves the step to the contacts, which report it.
        if step.is_nan() { f64::INFINITY } else { step }
    }

    /// Refuses input spheres inside one another: an overlap beyond the smaller radius is what
    /// the force loop reports as a blow-up, but at the start it is a placement mistake.
    fn check_overlaps(&self) -> Result<(), SolverError> {
        let p = &self.particles;
        for pair in self.list.pairs().iter() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let (ra, rb) = (p.radius[a], p.radius[b]);
            let distance = d.length();
            let overlap = ra + rb - distance;
            if overlap > ra.min(rb) {
                let (i, j) = (p.id[a].min(p.id[b]), p.id[a].max(p.id[b]));
                return Err(SolverError::Overlapping {
                    i,
                    j,
                    overlap,
                    min_radius: ra.min(rb),
                    distance,
                });
            }
        }
        Ok(())
    }

    /// Advances by one step, shortened if it would pass `t_stop` (s) so that the run ends on
    /// it; the step after that is the one the solver would have taken anyway. Returns the
    /// step taken, s (0, with nothing done, if `t_stop` is not after the current time).
    ///
    /// A runner that loops `while solver.time() < end { solver.step_until(end)?; }` stops
    /// exactly at `end` instead of up to one step past it.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_until(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        let left = t_stop - self.time;
        if left.is_nan() || left <= 0.0 {
            return Ok(0.0);
        }
        if left >= self.dt {
            let dt = self.dt;
            self.step()?;
            return Ok(dt);
        }
        let planned = self.dt;
        self.dt = left;
        let result = self.step();
        self.time = t_stop;
        if matches!(self.params.time_step, TimeStep::Fixed(_)) {
            self.dt = planned;
        }
        result.map(|()| left)
    }

    /// Advances the system by one step.
    ///
    /// # Errors
    /// [`SolverError::Unstable`] when a contact blows up (the particles then hold the state of
    /// the failed step), [`SolverError::Neighbour`] if a rebuild is refused.
    pub fn step(&mut self) -> Result<(), SolverError> {
        self.step_parts(false, false, None).map(|_| ())
    }

    /// Advances the system by `steps` steps: the same bits as `steps` calls of
    /// [`step`](Self::step).
    ///
    /// Where nothing reads the particles between two steps (no energy books, no energy-drift
    /// check, no walls, no box control, a fixed step) each step's closing kick and the next
    /// step's opening kick and drift are one pass over the particle arrays instead of two: a
    /// packing too large for the caches then streams its velocities, forces and masses once
    /// per step instead of twice. Otherwise this is the loop over [`step`](Self::step).
    ///
    /// ```
    /// use glam::DVec3;
    /// use sinterdem::neighbour::Domain;
    /// use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
    /// use sinterdem::{KelvinVoigt, KelvinVoigtParams};
    /// let law = KelvinVoigt::new(KelvinVoigtParams::default())?;
    /// let x = vec![DVec3::new(-0.99e-3, 0.0, 0.0), DVec3::new(0.99e-3, 0.0, 0.0)];
    /// let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![1e-3; 2], 3000.0, 1.0)?;
    /// let domain = Domain::unbounded();
    /// let mut params = SolverParams::default();
    /// params.time_step = TimeStep::Fixed(1e-7);
    /// params.energy_books = false;
    /// params.energy_drift_limit = None;
    /// let mut a = Solver::new(law, particles, domain, Vec::new(), params)?;
    /// let mut b = a.clone();
    /// a.run_steps(100)?;
    /// for _ in 0..100 {
    ///     b.step()?;
    /// }
    /// assert_eq!(a.particles().position, b.particles().position);
    /// assert_eq!(a.particles().velocity, b.particles().velocity);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`step`](Self::step); the particles then hold the state of the failed step, as
    /// there.
    pub fn run_steps(&mut self, steps: u64) -> Result<(), SolverError> {
        let fuse = !self.params.energy_books
            && self.drift.is_none()
            && self.walls.is_empty()
            && self.params.box_control.is_none()
            && matches!(self.params.time_step, TimeStep::Fixed(_));
        let mut moved = None;
        for k in 0..steps {
            moved = self.step_parts(fuse && k > 0, fuse && k + 1 < steps, moved)?;
        }
        Ok(())
    }

    /// One step. `opened`: the previous step's closing pass already made this step's opening
    /// kick and drift, and found whether a particle `moved` beyond the neighbour list's
    /// rebuild distance (`None`: not checked). `fuse_next`: close with the next step's opening
    /// in the same pass, which then checks the displacements for it; returns what it found.
    /// Both only where nothing reads the particles between steps
    /// ([`run_steps`](Self::run_steps)): without the books the opening's kick inputs are
    /// empty, so its terms are zero.
    fn step_parts(
        &mut self,
        opened: bool,
        fuse_next: bool,
        moved: Option<bool>,
    ) -> Result<Option<bool>, SolverError> {
        let dt = self.dt;
        let integrator = self.params.integrator;
        // The box's and walls' velocities the last evaluation's dashpots saw: the step now
        // taken may move them otherwise (a servo), and the books take the motion made.
        let strain_rate_seen = self.strain_rate;
        let box_power_before = self.servo_box(dt)?;
        let (before, after) = ledger::parts(integrator);
        let books = kick_inputs(before, &self.stats, &self.damping_force, &self.driving_force);
        let p = &mut self.particles;
        let (excess_before, driving_before) = if opened {
            debug_assert!(books.damping.is_none() && books.driving.is_none());
            (0.0, 0.0)
        } else {
            parallel::begin_step(
                integrator,
                dt,
                &mut p.position,
                &mut p.velocity,
                &p.force,
                &p.inv_mass,
                &mut p.force_velocity,
                &books,
            )
        };
        let mut driving_before = driving_before - self.strain_rate * self.stats.driving_virial;
        let mut wall_power_before = 0.0;
        let mut excess_before =
            excess_before + self.stats.damping_virial * (strain_rate_seen - self.strain_rate);
        for ((w, g), d) in self
            .walls
            .iter_mut()
            .zip(&self.wall_driving)
            .zip(&self.wall_damping)
        {
            let seen = w.velocity();
            w.advance(self.time, dt);
            wall_power_before += -w.force.dot(w.velocity());
            driving_before -= g.dot(w.velocity());
            excess_before -= d.dot(w.velocity() - seen);
        }
        self.time += dt;
        if moved.unwrap_or_else(|| self.list.needs_rebuild(&self.domain, &self.particles.position)) {
            self.rebuild()?;
        }
        let dissipation_before = self.stats.dissipation;
        self.evaluate_forces(dt)?;
        let books = kick_inputs(after, &self.stats, &self.damping_force, &self.driving_force);
        let p = &mut self.particles;
        // The next step opens with this time step only if its time moves on (else it stops
        // on the underflow below, from this step's closed state, as `step` would).
        let mut moved_next = None;
        let (excess_after, driving_after) = if fuse_next && self.time + dt > self.time {
            debug_assert!(
                kick_inputs(before, &self.stats, &self.damping_force, &self.driving_force)
                    .damping
                    .is_none()
            );
            let check = self
                .list
                .rebuild_distance(&self.domain, p.position.len())
                .map(|h| (self.list.reference_positions(), h));
            let (terms, moved) = parallel::end_and_begin_step(
                integrator,
                dt,
                (&mut p.position, &mut p.velocity, &mut p.force_velocity),
                (&p.force, &p.inv_mass),
                &books,
                check,
            );
            moved_next = moved;
            terms
        } else {
            parallel::end_step(
                integrator,
                dt,
                (&mut p.velocity, &p.force_velocity),
                &p.force,
                &p.inv_mass,
                &books,
            )
        };
        let wall_power_after: f64 = self.walls.iter().map(|w| -w.force.dot(w.velocity())).sum::<f64>()
            - self.strain_rate * self.stats.virial;
        let driving_after = driving_after
            - self
                .walls
                .iter()
                .zip(&self.wall_driving)
                .map(|(w, g)| g.dot(w.velocity()))
                .sum::<f64>()
            - self.strain_rate * self.stats.driving_virial;
        self.energy.driving_work += dt * (before.weight * driving_before + after.weight * driving_after);
        // Each force booked over the part of the step it kicks, the dashpots at the velocity
        // the kick moves the particles with (`crate::ledger`, `docs/model.md` section 5).
        self.energy.wall_work +=
            dt * (before.weight * (wall_power_before + box_power_before) + after.weight * wall_power_after);
        self.energy.dissipated += dt
            * (before.weight * (dissipation_before + excess_before)
                + after.weight * (self.stats.dissipation + excess_after))
            + self.stats.dissipated_work;
        self.steps += 1;
        self.check_drift(dt)?;
        self.update_time_step()?;
        Ok(moved_next)
    }
}

/// Fraction of the skin (or of the smallest radius, if smaller) a particle may travel in one
/// automatic step: a quarter, so that the neighbour list (rebuilt at half the skin) never
/// misses a contact and no overlap jumps by more than a quarter radius in a step.
pub const FREE_FLIGHT_FRACTION: f64 = 0.25;

/// Largest distance a particle may travel in one automatic step, m: [`FREE_FLIGHT_FRACTION`]
/// of the skin or of the smallest radius.
fn free_flight_distance(skin: f64, radii: &[f64]) -> f64 {
    FREE_FLIGHT_FRACTION * radii.iter().fold(skin, |m, r| m.min(*r))
}

/// The particles sorted by cell, the cells (`2 r_max + skin` wide, as the neighbour
/// search's) in Morton order (Z-order: the bits of the three cell coordinates interleaved),
/// ties by index: a permutation of `0..n` under which a run of consecutive particles fills a
/// compact region of space whatever the size of the packing, so that most pairs of a block of
/// the force loop ([`CHUNK`]) stay in it.
fn locality_order(x: &[DVec3], radius: &[f64], skin: f64) -> Vec<u32> {
    /// The low 21 bits of `v` spread to every third bit.
    fn spread(v: u64) -> u64 {
        let mut v = v & 0x1f_ffff;
        v = (v | (v << 32)) & 0x001f_0000_0000_ffff;
        v = (v | (v << 16)) & 0x001f_0000_ff00_00ff;
        v = (v | (v << 8)) & 0x100f_00f0_0f00_f00f;
        v = (v | (v << 4)) & 0x10c3_0c30_c30c_30c3;
        v = (v | (v << 2)) & 0x1249_2492_4924_9249;
        v
    }
    let cell = 2.0 * radius.iter().copied().fold(0.0, f64::max) + skin;
    let lo = x.iter().fold(DVec3::INFINITY, |m, p| m.min(*p));
    // A cell coordinate, clamped to 21 bits (`as` saturates, NaN to 0).
    let coordinate = |a: f64| ((a / cell).floor() as u64).min((1 << 21) - 1);
    let mut keyed: Vec<(u64, u32)> = x
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let c = *p - lo;
            let key =
                spread(coordinate(c.x)) | (spread(coordinate(c.y)) << 1) | (spread(coordinate(c.z)) << 2);
            (key, k as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, k)| k).collect()
}

/// Refuses, before anything is wrapped, particles outside the box on a periodic axis and
/// spheres at least as wide as the box.
pub(crate) fn check_placement(p: &Particles, domain: &Domain) -> Result<(), SolverError> {
    let (lo, hi) = (domain.lo(), domain.hi());
    for axis in (0..3).filter(|&a| domain.periodic()[a]) {
        let length = hi[axis] - lo[axis];
        for (k, (x, r)) in p.position.iter().zip(&p.radius).enumerate() {
            let particle = p.id.get(k).copied().unwrap_or(k as u32);
            if !(x[axis] >= lo[axis] && x[axis] <= hi[axis]) {
                return Err(SolverError::OutsideBox {
                    particle,
                    axis,
                    value: x[axis],
                    lo: lo[axis],
                    hi: hi[axis],
                });
            }
            if 2.0 * r >= length {
                return Err(SolverError::LargerThanBox {
                    particle,
                    axis,
                    diameter: 2.0 * r,
                    length,
                });
            }
        }
    }
    Ok(())
}

/// `index_by_id[id]`: where particle `id` sits in `ids`.
pub(crate) fn index_by_id(ids: &[u32]) -> Result<Vec<u32>, ParameterError> {
    let mut index = vec![u32::MAX; ids.len()];
    for (k, &id) in ids.iter().enumerate() {
        match index.get_mut(id as usize) {
            Some(slot) if *slot == u32::MAX => *slot = k as u32,
            _ => {
                return Err(ParameterError::new(
                    "particle id",
                    f64::from(id),
                    "ids 0..n, each once (as Particles::new numbers them)",
                ));
            }
        }
    }
    Ok(index)
}

/// The critical step of a contact probed from a fresh state (the failed state is unusable).
fn probe_step<L: ContactModel>(law: &L, integrator: Integrator, kin: &Kinematics, step: &Step) -> f64 {
    let mut state = L::State::default();
    let f = law.evaluate(kin, &mut state, step);
    contact_critical_step(law, integrator, kin, &f)
}

/// The books' per-particle inputs of the evaluation taking `part` of a step: the dashpot
/// and driving forces on the particles where some contact of `stats` has them
/// (`crate::ledger`).
fn kick_inputs<'a>(
    part: ledger::Part,
    stats: &ContactStats,
    damping: &'a [DVec3],
    driving: &'a [DVec3],
) -> parallel::KickInputs<'a> {
    parallel::KickInputs {
        part,
        damping: stats.has_damping.then_some(damping),
        driving: (stats.has_driving && !driving.is_empty()).then_some(driving),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Morton order: a permutation, the eight cells of a 2x2x2 cube in Z-order (x
    /// fastest), and one cell's particles by index.
    #[test]
    fn locality_order_is_the_z_order_of_the_cells() {
        let (r, skin) = (0.5, 0.0); // cells 1 wide
        let mut x = Vec::new();
        for z in 0..2 {
            for y in 0..2 {
                for xx in 0..2 {
                    x.push(DVec3::new(f64::from(xx), f64::from(y), f64::from(z)) + 0.5);
                }
            }
        }
        // Reversed input, plus a second particle in the first cell.
        x.reverse();
        x.push(DVec3::splat(0.25));
        let order = locality_order(&x, &vec![r; x.len()], skin);
        assert_eq!(order, [7, 8, 6, 5, 4, 3, 2, 1, 0]);
        // Cell (3, 0, 0) follows the whole 2x2x2 cube; (1, 2, 0) comes after (3, 1, 0)'s cube.
        let far = [
            DVec3::new(3.5, 0.5, 0.5),
            DVec3::new(1.5, 2.5, 0.5),
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(1.5, 1.5, 1.5),
        ];
        assert_eq!(locality_order(&far, &[r; 4], skin), [2, 3, 0, 1]);
    }
}
