//! Plane walls: fixed, moving at a prescribed speed, or servo-controlled to a pressure.

use crate::error::{ParameterError, positive};
use crate::schedule::Schedule;
use glam::DVec3;

/// How a wall moves, always along its own normal.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum WallMotion {
    /// At rest.
    Fixed,
    /// A prescribed speed in m/s along the inward normal (positive: into the domain, a punch
    /// pressing).
    Velocity(f64),
    /// A punch that moves to keep the pressure the particles exert on it at `pressure(t)`
    /// (Pa): speed `gain (pressure - measured)` along the inward normal, clamped to
    /// `max_speed`.
    ///
    /// A massless proportional controller: the pressure it reads includes the contacts'
    /// dashpot forces, which depend on its own speed, so a gain near `area/(N c_n)` (N punch
    /// contacts of dashpot `c_n`) makes the punch pressure alternate between 0 and twice the
    /// target every step; keep the gain well below that (half of it settles). It also lags a
    /// creeping packing by `speed/gain` in pressure.
    Servo {
        /// Target pressure in Pa.
        pressure: Schedule,
        /// Gain in m/(s Pa).
        gain: f64,
        /// Largest speed in m/s.
        max_speed: f64,
    },
}

/// A plane wall with an inward unit normal (pointing into the domain where the particles are).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Wall {
    /// A point on the plane, m; it moves with the wall.
    pub point: DVec3,
    /// Unit normal pointing from the wall into the domain.
    pub normal: DVec3,
    /// How it moves.
    pub motion: WallMotion,
    /// Area in m^2 the pressure is measured over.
    pub area: f64,
    /// Current speed along the normal in m/s.
    pub(crate) speed: f64,
    /// Force the particles exert on the wall in N, from the last evaluation.
    pub(crate) force: DVec3,
}

impl Wall {
    /// A wall through `point` with inward `normal` (normalised here), measuring pressure over
    /// `area` (m^2).
    ///
    /// # Errors
    /// A [`ParameterError`] for a zero or non-finite normal, a non-finite point, a non-positive
    /// area or servo gain, or a negative maximum speed.
    pub fn new(point: DVec3, normal: DVec3, motion: WallMotion, area: f64) -> Result<Self, ParameterError> {
        let len = normal.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(ParameterError::new(
                "wall normal length",
                len,
                "a finite value > 0",
            ));
        }
        if !point.is_finite() {
            return Err(ParameterError::new(
                "wall point",
                point.x + point.y + point.z,
                "finite components",
            ));
        }
        positive("wall area", area, "a finite value > 0 m^2")?;
        let speed = match &motion {
            WallMotion::Fixed => 0.0,
            WallMotion::Velocity(v) => {
                if !v.is_finite() {
                    return Err(ParameterError::new("wall velocity", *v, "a finite value in m/s"));
                }
                *v
            }
            WallMotion::Servo { gain, max_speed, .. } => {
                positive("servo gain", *gain, "a finite value > 0 m/(s Pa)")?;
                positive("servo max_speed", *max_speed, "a finite value > 0 m/s")?;
                0.0
            }
        };
        Ok(Self {
            point,
            normal: normal / len,
            motion,
            area,
            speed,
            force: DVec3::ZERO,
        })
    }

    /// Velocity of the wall in m/s.
    #[must_use]
    #[inline]
    pub fn velocity(&self) -> DVec3 {
        self.speed * self.normal
    }

    /// Force the particles exert on the wall in N (from the last evaluation).
    #[must_use]
    pub fn force(&self) -> DVec3 {
        self.force
    }

    /// Pressure on the wall in Pa: the push of the particles against its normal over its area.
    #[must_use]
    pub fn pressure(&self) -> f64 {
        -self.force.dot(self.normal) / self.area
    }

    /// Sets the speed for the coming step at time `t` (s) and moves the wall over `dt` (s).
    pub(crate) fn advance(&mut self, t: f64, dt: f64) {
        if let WallMotion::Servo {
            pressure,
            gain,
            max_speed,
        } = &self.motion
        {
            self.speed = (gain * (pressure.value(t) - self.pressure())).clamp(-max_speed, *max_speed);
        }
        self.point += self.velocity() * dt;
    }
}

/// Extents per axis in m of the space between `walls` in `domain`: the gap between two
/// opposing axis-aligned walls where there are such walls, else the domain's length (what the
/// solvers' `extents` report, and their volume and wall pressures are taken over).
pub(crate) fn extents(domain: &crate::neighbour::Domain, walls: &[Wall]) -> DVec3 {
    let mut e = domain.hi() - domain.lo();
    for axis in 0..3 {
        let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
        for w in walls {
            let c = w.normal[axis];
            if c > 1.0 - 1e-12 {
                low = low.max(w.point[axis]);
            } else if c < -1.0 + 1e-12 {
                high = high.min(w.point[axis]);
            }
        }
        if low.is_finite() && high.is_finite() {
            e[axis] = high - low;
        }
    }
    e
}
