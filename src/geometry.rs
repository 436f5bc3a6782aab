//! Contact kinematics: overlap, unit normal, normal relative velocity, effective radius and mass.
//!
//! Conventions (`docs/model.md`, *Conventions*): the unit normal points from particle i to
//! particle j,
//! `n = (x_j - x_i)/|x_j - x_i|`; the overlap is `u = r_i + r_j - |x_j - x_i|` (contact while
//! `u > 0`); the normal relative velocity is `v = du/dt = -(v_j - v_i)·n`, positive while the
//! particles approach. A plane wall is the limit `r_j, m_j -> infinity`.
//!
//! The laws only see the scalar [`Kinematics`]: a contact is a one-degree-of-freedom problem.
//! The normal vector stays with the caller, who applies `+F n` to j and `-F n` to i.

use glam::DVec3;

/// The scalar description of one normal contact, all a law needs to evaluate it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Kinematics {
    /// Overlap `u` in m; positive while the particles touch.
    pub overlap: f64,
    /// Normal relative velocity `v = du/dt` in m/s; positive while the particles approach.
    pub normal_velocity: f64,
    /// Effective radius `R* = r_i r_j/(r_i + r_j)` in m (`r_i` against a wall).
    pub effective_radius: f64,
    /// Effective mass `m* = m_i m_j/(m_i + m_j)` in kg (`m_i` against a wall).
    pub effective_mass: f64,
    /// The smaller of the two radii in m (`r_i` against a wall).
    pub min_radius: f64,
}

impl Kinematics {
    /// Kinematics of two spheres of radii `r_i`, `r_j` (m) and masses `m_i`, `m_j` (kg) at
    /// overlap `overlap` (m) approaching at `normal_velocity` (m/s).
    ///
    /// Infinite radius or mass on one side gives the wall limit.
    ///
    /// ```
    /// use sinterdem::Kinematics;
    /// let k = Kinematics::new(1e-9, 0.0, 5e-6, 5e-6, 2e-12, 2e-12);
    /// assert_eq!(k.effective_radius, 2.5e-6);
    /// assert_eq!(k.effective_mass, 1e-12);
    /// ```
    #[must_use]
    #[inline]
    pub fn new(overlap: f64, normal_velocity: f64, r_i: f64, r_j: f64, m_i: f64, m_j: f64) -> Self {
        Self {
            overlap,
            normal_velocity,
            effective_radius: effective(r_i, r_j),
            effective_mass: effective(m_i, m_j),
            min_radius: r_i.min(r_j),
        }
    }

    /// True when every field is finite. The laws treat a NaN overlap as no contact (zero
    /// force), so a caller that can produce non-finite kinematics (a blown-up position or
    /// velocity) checks this and reports it rather than apply that zero force; the bundled
    /// solver and two-particle models do.
    #[must_use]
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.overlap.is_finite()
            && self.normal_velocity.is_finite()
            && self.effective_radius.is_finite()
            && self.effective_mass.is_finite()
            && self.min_radius.is_finite()
    }

    /// True while the particles touch (`u > 0`).
    #[must_use]
    #[inline]
    pub fn in_contact(&self) -> bool {
        self.overlap > 0.0
    }
}

/// The series combination `a b/(a + b)` written as `1/(1/a + 1/b)`, so that an infinite
/// partner (a wall) gives `a` (to one ulp: `1/(1/a)` need not round back to `a`).
#[must_use]
#[inline]
pub fn effective(a: f64, b: f64) -> f64 {
    1.0 / (1.0 / a + 1.0 / b)
}

/// A sphere as the kinematics routines see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre position in m.
    pub position: DVec3,
    /// Velocity in m/s.
    pub velocity: DVec3,
    /// Radius in m.
    pub radius: f64,
    /// Mass in kg.
    pub mass: f64,
}

/// A contact as a 3-D code sees it: the unit normal (from i to j) and the scalar kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairGeometry {
    /// Unit normal from particle i towards particle j (towards the wall for a wall contact).
    pub normal: DVec3,
    /// The scalar kinematics handed to the law.
    pub kinematics: Kinematics,
}

/// Kinematics of two spheres.
///
/// Coincident centres have no defined normal; `+x` is used then so the result stays finite.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::geometry::{sphere_sphere, Sphere};
/// let a = Sphere { position: DVec3::ZERO, velocity: DVec3::X, radius: 1.0, mass: 1.0 };
/// let b = Sphere { position: DVec3::new(1.5, 0.0, 0.0), velocity: DVec3::ZERO, radius: 1.0, mass: 1.0 };
/// let g = sphere_sphere(&a, &b);
/// assert_eq!(g.normal, DVec3::X);
/// assert_eq!(g.kinematics.overlap, 0.5);
/// assert_eq!(g.kinematics.normal_velocity, 1.0); // a moves towards b
/// ```
#[must_use]
#[inline]
pub fn sphere_sphere(i: &Sphere, j: &Sphere) -> PairGeometry {
    let d = j.position - i.position;
    let dist = d.length();
    let normal = if dist > 0.0 { d / dist } else { DVec3::X };
    let v = -(j.velocity - i.velocity).dot(normal);
    PairGeometry {
        normal,
        kinematics: Kinematics::new(i.radius + j.radius - dist, v, i.radius, j.radius, i.mass, j.mass),
    }
}

/// Kinematics of a sphere against a plane wall.
///
/// The wall passes through `point`, has unit `outward_normal` pointing from the wall into the
/// domain where the sphere lives, and moves with `wall_velocity`. The returned normal points
/// from the sphere towards the wall (`-outward_normal`), so the force on the sphere is `-F n`
/// as for particle i of a pair.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::geometry::{sphere_wall, Sphere};
/// let s = Sphere { position: DVec3::new(0.0, 0.0, 0.9), velocity: -DVec3::Z, radius: 1.0, mass: 2.0 };
/// let g = sphere_wall(&s, DVec3::ZERO, DVec3::Z, DVec3::ZERO);
/// assert!((g.kinematics.overlap - 0.1).abs() < 1e-15);
/// assert_eq!(g.kinematics.normal_velocity, 1.0);
/// assert_eq!(g.kinematics.effective_mass, 2.0);
/// ```
#[must_use]
#[inline]
pub fn sphere_wall(i: &Sphere, point: DVec3, outward_normal: DVec3, wall_velocity: DVec3) -> PairGeometry {
    let gap = (i.position - point).dot(outward_normal);
    let normal = -outward_normal;
    let v = -(wall_velocity - i.velocity).dot(normal);
    PairGeometry {
        normal,
        kinematics: Kinematics {
            overlap: i.radius - gap,
            normal_velocity: v,
            effective_radius: i.radius,
            effective_mass: i.mass,
            min_radius: i.radius,
        },
    }
}
