//! Particles as a structure of arrays: translational degrees of freedom only.

use crate::error::{ParameterError, positive};
use core::f64::consts::PI;
use glam::DVec3;

/// Spheres stored as parallel arrays, the layout the integrators and pair loops stream over.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Particles {
    /// Centre positions in m.
    pub position: Vec<DVec3>,
    /// Velocities in m/s.
    pub velocity: Vec<DVec3>,
    /// Forces in N from the last evaluation.
    pub force: Vec<DVec3>,
    /// Radii in m.
    pub radius: Vec<f64>,
    /// Masses in kg (after mass scaling).
    pub mass: Vec<f64>,
    /// Inverse masses in 1/kg.
    pub inv_mass: Vec<f64>,
    /// Id of each particle: its index in the order it was given. [`Particles::new`] numbers
    /// them `0..n`; [`Solver::new`](super::Solver::new) then reorders the particles by cell
    /// for locality, carrying the ids along, so outputs and callers map back through this
    /// ([`Particles::in_caller_order`], [`Solver::index_of`](super::Solver::index_of)).
    pub id: Vec<u32>,
    /// The velocity the force loop uses (see [`crate::integrate`]).
    pub(crate) force_velocity: Vec<DVec3>,
}

impl Particles {
    /// Particle `q` as the force pass sees it: at the velocity forces are evaluated with.
    pub(crate) fn force_sphere(&self, q: usize) -> crate::geometry::Sphere {
        crate::geometry::Sphere {
            position: self.position[q],
            velocity: self.force_velocity[q],
            radius: self.radius[q],
            mass: self.mass[q],
        }
    }

    /// Spheres at `position` (m) moving at `velocity` (m/s) with radii `radius` (m) and the
    /// given `density` (kg/m^3) times `mass_scaling`.
    ///
    /// # Errors
    /// A [`ParameterError`] for mismatched lengths, a non-positive radius, density or scaling,
    /// or a non-finite position or velocity.
    pub fn new(
        position: Vec<DVec3>,
        velocity: Vec<DVec3>,
        radius: Vec<f64>,
        density: f64,
        mass_scaling: f64,
    ) -> Result<Self, ParameterError> {
        let n = position.len();
        if velocity.len() != n || radius.len() != n {
            return Err(ParameterError::new(
                "velocity/radius count",
                velocity.len().min(radius.len()) as f64,
                "one velocity and one radius per position",
            ));
        }
        positive("density", density, "a finite value > 0 kg/m^3")?;
        positive("mass_scaling", mass_scaling, "a finite value > 0")?;
        for &r in &radius {
            positive("radius", r, "a finite value > 0 m for every particle")?;
        }
        if let Some(p) = position.iter().chain(&velocity).find(|p| !p.is_finite()) {
            return Err(ParameterError::new(
                "position/velocity",
                p.x + p.y + p.z,
                "finite components",
            ));
        }
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| mass_scaling * density * 4.0 / 3.0 * PI * r * r * r)
            .collect();
        Ok(Self {
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            id: (0..n as u32).collect(),
            mass,
            force: vec![DVec3::ZERO; n],
            force_velocity: velocity.clone(),
            position,
            velocity,
            radius,
        })
    }

    /// Spheres with given masses `mass` (kg), e.g. from a data file.
    ///
    /// # Errors
    /// A [`ParameterError`] for mismatched lengths, a non-positive radius or mass, or a
    /// non-finite position or velocity.
    pub fn with_masses(
        position: Vec<DVec3>,
        velocity: Vec<DVec3>,
        radius: Vec<f64>,
        mass: Vec<f64>,
    ) -> Result<Self, ParameterError> {
        let mut p = Self::new(position, velocity, radius, 1.0, 1.0)?;
        if mass.len() != p.len() {
            return Err(ParameterError::new(
                "mass count",
                mass.len() as f64,
                "one mass per position",
            ));
        }
        for &m in &mass {
            positive("mass", m, "a finite value > 0 kg for every particle")?;
        }
        p.inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        p.mass = mass;
        Ok(p)
    }

    /// Reorders every array so that particle `k` becomes the old particle `order[k]`.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let permuted: Vec<T> = order.iter().map(|&k| v[k as usize]).collect();
            *v = permuted;
        }
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.force, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.id, order);
        apply(&mut self.force_velocity, order);
    }

    /// `values`, one per particle in this (the solver's) order, rearranged into the order of
    /// the ids: entry `id` of the result belongs to the particle with that id. For any
    /// per-particle array or output (positions, [`per_particle_contacts`]). The ids must be a
    /// permutation of `0..n`, as they are in a solver.
    ///
    /// [`per_particle_contacts`]: super::Solver::per_particle_contacts
    ///
    /// # Errors
    /// A [`ParameterError`] if `values` has not one entry per particle, or an id is not below
    /// the number of particles.
    pub fn in_caller_order<T: Clone>(&self, values: &[T]) -> Result<Vec<T>, ParameterError> {
        if values.len() != self.len() {
            return Err(ParameterError::new(
                "values count",
                values.len() as f64,
                "one value per particle",
            ));
        }
        let mut out = values.to_vec();
        for (value, &id) in values.iter().zip(&self.id) {
            let slot = out.get_mut(id as usize).ok_or_else(|| {
                ParameterError::new("id", f64::from(id), "ids below the number of particles")
            })?;
            *slot = value.clone();
        }
        Ok(out)
    }

    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True without particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Kinetic energy `sum m v^2/2` in J.
    #[must_use]
    pub fn kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Total volume of the spheres in m^3 (overlaps not subtracted).
    #[must_use]
    pub fn volume(&self) -> f64 {
        self.radius.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum()
    }
}
