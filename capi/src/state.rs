//! A contact's state as the host keeps it: a fixed number of doubles.
//!
//! The library's states are plain `Copy` structs of `f64`s and flags; each is written field by
//! field into the host's doubles and read back the same way, so no layout is assumed and the
//! round trip is exact (a flag is `0.0` or `1.0`). All zeros reads as `Default::default()`,
//! the state of a fresh contact.

use sinterdem::{BlendState, MaxwellState};

/// A law's state as `LEN` doubles.
pub trait StateDoubles: Sized {
    /// How many doubles the state takes.
    const LEN: usize;

    /// The state from the first [`LEN`](Self::LEN) doubles of `s` (`s.len() >= LEN`).
    fn read(s: &[f64]) -> Self;

    /// Writes the state into the first [`LEN`](Self::LEN) doubles of `s` (`s.len() >= LEN`).
    fn write(&self, s: &mut [f64]);
}

/// Kelvin-Voigt: no state.
impl StateDoubles for () {
    const LEN: usize = 0;

    fn read(_: &[f64]) -> Self {}

    fn write(&self, _: &mut [f64]) {}
}

/// Maxwell and sintering: `[force, viscous_displacement]`.
impl StateDoubles for MaxwellState {
    const LEN: usize = 2;

    #[inline]
    fn read(s: &[f64]) -> Self {
        Self {
            force: s[0],
            viscous_displacement: s[1],
        }
    }

    #[inline]
    fn write(&self, s: &mut [f64]) {
        s[0] = self.force;
        s[1] = self.viscous_displacement;
    }
}

/// A blend: the first law's doubles, the second's, then `active` as `0.0` or `1.0`.
impl<A: StateDoubles, B: StateDoubles> StateDoubles for BlendState<A, B> {
    const LEN: usize = A::LEN + B::LEN + 1;

    #[inline]
    fn read(s: &[f64]) -> Self {
        Self {
            first: A::read(&s[..A::LEN]),
            second: B::read(&s[A::LEN..A::LEN + B::LEN]),
            active: s[A::LEN + B::LEN] != 0.0,
        }
    }

    #[inline]
    fn write(&self, s: &mut [f64]) {
        self.first.write(&mut s[..A::LEN]);
        self.second.write(&mut s[A::LEN..A::LEN + B::LEN]);
        s[A::LEN + B::LEN] = if self.active { 1.0 } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zeros_are_the_default_state() {
        assert_eq!(MaxwellState::read(&[0.0; 2]), MaxwellState::default());
        type Both = BlendState<(), MaxwellState>;
        assert_eq!(Both::LEN, 3);
        assert_eq!(Both::read(&[0.0; 3]), Both::default());
    }

    #[test]
    fn round_trip_is_exact() {
        let state = BlendState {
            first: (),
            second: MaxwellState {
                force: -1.234_567_890_123e-7,
                viscous_displacement: 3.0e-300,
            },
            active: true,
        };
        let mut s = [f64::NAN; 3];
        state.write(&mut s);
        assert_eq!(s, [-1.234_567_890_123e-7, 3.0e-300, 1.0]);
        assert_eq!(BlendState::<(), MaxwellState>::read(&s), state);
    }
}
