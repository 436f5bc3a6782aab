//! A progress bar on stderr, drawn only when stderr is a terminal: a log file gets no `\r`
//! lines.

use std::io::{IsTerminal as _, Write as _};
use std::time::Instant;

/// Redraws one line on stderr, at most every `interval` seconds and not before `delay`.
pub struct Progress {
    start: Instant,
    delay: f64,
    interval: f64,
    shown: f64,
    terminal: bool,
}

impl Progress {
    /// A bar that stays silent for the first `delay` s and redraws every `interval` s.
    pub fn new(delay: f64, interval: f64) -> Self {
        Self {
            start: Instant::now(),
            delay,
            interval,
            shown: 0.0,
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// Draws the bar at `frac` in [0, 1] followed by `message(elapsed wall seconds)`.
    pub fn show(&mut self, frac: f64, message: impl FnOnce(f64) -> String) {
        if !self.terminal {
            return;
        }
        let elapsed = self.start.elapsed().as_secs_f64();
        if elapsed < self.delay || elapsed - self.shown < self.interval {
            return;
        }
        self.shown = elapsed;
        let n = (frac.clamp(0.0, 1.0) * 40.0) as usize;
        eprint!("\r[{}{}] {}", "#".repeat(n), " ".repeat(40 - n), message(elapsed));
        let _ = std::io::stderr().flush();
    }

    /// Ends the bar's line, if it was drawn.
    pub fn done(&self) {
        if self.shown > 0.0 {
            eprintln!();
        }
    }
}
