//! What a [`NetworkSolver`] reports: the same observers, with the same names and meaning, as
//! the dynamic [`Solver`](crate::solver::Solver)'s, the step report and the series record.

use super::assembly::Partner;
use super::newton::Solution;
use super::{NetworkParams, NetworkSolver, StepReport};
use crate::geometry::Kinematics;
use crate::law::ContactModel;
use crate::neighbour::Domain;
use crate::solver::output::{Frame, SeriesRecord, WallRecord};
use crate::solver::{Particles, Wall};
use glam::DVec3;

/// Contact statistics of the last accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct Stats {
    pub contacts: usize,
    pub wall_contacts: usize,
    pub neck_sum: f64,
    pub overlap_sum: f64,
    /// `sum_k F_k |d_k|` over the touching particle pairs, J.
    pub virial: f64,
    /// Energy stored in the contacts, J.
    pub elastic: f64,
}

impl<L: ContactModel, W: ContactModel> NetworkSolver<L, W> {
    /// The statistics of a converged step (its contacts at the end of it, states advanced).
    pub(super) fn stats_of(&mut self, sol: &Solution) -> Stats {
        let mut s = Stats::default();
        self.pair_forces.iter_mut().for_each(|f| *f = 0.0);
        for (c, l) in sol.set.contacts.iter().zip(&sol.lin) {
            if let Partner::Particle { pair, .. } = c.partner
                && l.overlap > 0.0
            {
                self.pair_forces[pair as usize] = l.force.total;
            }
        }
        for (c, l) in sol.set.contacts.iter().zip(&sol.lin) {
            if l.overlap <= 0.0 {
                continue;
            }
            let kin = Kinematics::new(l.overlap, 0.0, c.r_i, c.r_j, c.m_i, c.m_j);
            match c.partner {
                Partner::Particle { pair, .. } => {
                    let state = &self.states[pair as usize];
                    s.contacts += 1;
                    s.neck_sum += self.law.neck_radius(&kin, state);
                    s.overlap_sum += l.overlap;
                    s.virial += l.force.total * l.distance;
                    s.elastic += self.law.stored_energy(&kin, state, &l.force);
                }
                Partner::Wall { wall, .. } => {
                    let state = &self.wall_states[wall as usize][c.i as usize];
                    s.wall_contacts += 1;
                    s.elastic += self.wall_law.stored_energy(&kin, state, &l.force);
                }
            }
        }
        s
    }

    /// The statistics from the geometry alone (no forces yet: the virial is 0).
    pub(super) fn refresh_stats(&mut self) {
        let p = &self.particles;
        let mut s = Stats::default();
        for (k, pair) in self.list.pairs().iter().enumerate() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let u = p.radius[a] + p.radius[b] - d.length();
            if u > 0.0 {
                let kin = Kinematics::new(u, 0.0, p.radius[a], p.radius[b], p.mass[a], p.mass[b]);
                s.contacts += 1;
                s.overlap_sum += u;
                s.neck_sum += self.law.neck_radius(&kin, &self.states[k]);
            }
        }
        self.stats = s;
    }

    /// The contact law of the particle pairs, as the solver runs it
    /// ([`ContactModel::quasi_static`] of the law it was given).
    #[must_use]
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law of the particle-wall contacts, as the solver runs it
    /// ([`ContactModel::quasi_static`] of the law it was given).
    #[must_use]
    pub fn wall_law(&self) -> &W {
        &self.wall_law
    }

    /// The settings.
    #[must_use]
    pub fn params(&self) -> &NetworkParams {
        &self.params
    }

    /// Time in s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step the next [`step`](Self::step) will try first, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps accepted (with those of a dynamic run handed over by
    /// [`from_dynamic`](Self::from_dynamic)).
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The particles: positions, velocities over the last step (relative to the box's affine
    /// flow), the contact forces on each (the out-of-balance remainder, N), radii, masses, ids.
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The domain (its box rescaled by a stress-controlled box's strain).
    #[must_use]
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The walls, with their speed over the last step and the force the particles exert on
    /// each.
    #[must_use]
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The per-pair contact states, parallel to the neighbour list's pairs
    /// ([`neighbour_list`](Self::neighbour_list)).
    #[must_use]
    pub fn states(&self) -> &[L::State] {
        &self.states
    }

    /// The normal force (N, compression positive) of each listed pair at the end of the last
    /// step, parallel to the neighbour list's pairs; 0 for pairs not in contact.
    #[must_use]
    pub fn pair_forces(&self) -> &[f64] {
        &self.pair_forces
    }

    /// The neighbour list.
    #[must_use]
    pub fn neighbour_list(&self) -> &crate::neighbour::VerletList {
        &self.list
    }

    /// Temperature now, K.
    #[must_use]
    pub fn temperature(&self) -> f64 {
        self.params.temperature.value(self.time)
    }

    /// Mean number of particle-particle contacts per particle.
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

    /// Mean overlap of the particle-particle contacts, m (0 without contacts).
    #[must_use]
    pub fn mean_overlap(&self) -> f64 {
        if self.stats.contacts == 0 {
            0.0
        } else {
            self.stats.overlap_sum / self.stats.contacts as f64
        }
    }

    /// Mean normal stress of the particle-particle contacts, Pa (compression positive):
    /// `sum_k F_k |d_k| / (3 V)` at the end of the last step, `V` the
    /// [`domain_volume`](Self::domain_volume) (0 in an unbounded domain). With a
    /// stress-controlled box it equals the target to `1e-9` relative (or `1e-9` Pa below
    /// 1 Pa).
    #[must_use]
    pub fn mean_stress(&self) -> f64 {
        let v = self.domain_volume();
        if v.is_finite() && v > 0.0 {
            self.stats.virial / (3.0 * v)
        } else {
            0.0
        }
    }

    /// Strain rate of a stress-controlled box over the last step, 1/s (negative: it shrank).
    #[must_use]
    pub fn strain_rate(&self) -> f64 {
        self.strain_rate
    }

    /// Extents of the box per axis, m: the gap between two opposing axis-aligned walls if
    /// there are such walls, else the domain's length.
    #[must_use]
    pub fn extents(&self) -> DVec3 {
        crate::solver::extents(&self.domain, &self.walls)
    }

    /// Volume the particles occupy, m^3: the product of the [`extents`](Self::extents).
    #[must_use]
    pub fn domain_volume(&self) -> f64 {
        self.extents().element_product()
    }

    /// Particle volume over [`domain_volume`](Self::domain_volume) (overlaps not subtracted).
    #[must_use]
    pub fn relative_density(&self) -> f64 {
        self.particles.volume() / self.domain_volume()
    }

    /// Per-particle coordination and mean neck radius (m) of the current contacts.
    #[must_use]
    pub fn per_particle_contacts(&self) -> (Vec<u32>, Vec<f64>) {
        let p = &self.particles;
        let n = p.len();
        let (mut z, mut neck) = (vec![0u32; n], vec![0.0; n]);
        for (k, pair) in self.list.pairs().iter().enumerate() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + self.domain.shift(pair.image) - p.position[a];
            let u = p.radius[a] + p.radius[b] - d.length();
            if u > 0.0 {
                let kin = Kinematics::new(u, 0.0, p.radius[a], p.radius[b], p.mass[a], p.mass[b]);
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

    /// What the last accepted step took.
    #[must_use]
    pub fn report(&self) -> &StepReport {
        &self.report
    }

    /// The series row of now: the dynamic solver's columns (no kinetic or potential energy;
    /// the books of dissipated energy and wall work are not kept, 0). The quasi-static
    /// columns of the last step come from the report:
    /// [`NetworkRecord::of`](crate::solver::output::NetworkRecord::of)`(`[`report`](Self::report)`())`.
    #[must_use]
    pub fn series_record(&self) -> SeriesRecord {
        let extent = self.extents();
        SeriesRecord {
            time: self.time,
            step: self.steps,
            dt: self.dt,
            kinetic_energy: 0.0,
            elastic_energy: self.stats.elastic,
            potential_energy: 0.0,
            dissipated_energy: 0.0,
            wall_work: 0.0,
            coordination: self.coordination(),
            relative_density: self.relative_density(),
            mean_neck_radius: self.mean_neck_radius(),
            mean_overlap: self.mean_overlap(),
            temperature: self.temperature(),
            mean_stress: self.mean_stress(),
            walls: self.walls.iter().map(|w| WallRecord::of(w, extent)).collect(),
        }
    }

    /// A VTU snapshot's point data ([`crate::solver::output::write_vtu_frame`]): positions,
    /// radii, velocities, forces and ids of the particles, with the per-particle contacts
    /// `coordination` and `neck_radius` the caller computed
    /// ([`per_particle_contacts`](Self::per_particle_contacts)).
    #[must_use]
    pub fn frame<'a>(&'a self, coordination: &'a [u32], neck_radius: &'a [f64]) -> Frame<'a> {
        let p = &self.particles;
        Frame {
            time: self.time,
            positions: &p.position,
            radii: &p.radius,
            velocities: &p.velocity,
            forces: &p.force,
            coordination,
            neck_radius,
            id: &p.id,
        }
    }
}
