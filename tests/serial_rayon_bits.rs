//! The serial pair loop (built without the `parallel` feature) and the rayon pair loop end a
//! run in the same bits.
//!
//! The two drivers never exist in one build, so the test writes a fingerprint of the end
//! state (an FNV-1a hash over the exact decimal form of every position, velocity, force,
//! contact state, energy, the time and the time step) and compares it across builds:
//!
//! - `SINTERDEM_BITS_OUT=FILE`: write the fingerprint to FILE;
//! - `SINTERDEM_BITS_EXPECT=FILE`: fail unless the fingerprint equals the one in FILE.
//!
//! `.ci/run` writes it from the default build (rayon, run here on a pool of two threads so
//! the chunks do run concurrently) and checks it in the `--no-default-features` build
//! (serial). Without either variable the test only runs the packing and prints the
//! fingerprint. Thread counts within the rayon build are compared in `tests/solver.rs`.

#[path = "common/lattice.rs"]
#[allow(dead_code)] // only the simple-cubic lattice is used here
mod lattice;
use glam::DVec3;
use lattice::simple_cubic;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{CHUNK, Particles, Solver, SolverParams, TimeStep};
use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Ramp, Sintering, SinteringParams};
use std::fmt::Write as _;

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// 4913 spheres on a jittered simple-cubic lattice 0.5 % closer than touching in a periodic
/// box (more than three blocks of `CHUNK` particles), random velocities of up to 0.5 m/s so that
/// the neighbour list is rebuilt; the Kelvin-Voigt-to-sintering blend (per-contact states
/// switching law mid-run) with the automatic time step (a minimum reduced across chunks).
/// Returns the fingerprint line.
fn run() -> String {
    let (r, rho) = (1e-3, 2500.0);
    let n = [17, 17, 17];
    let spacing = 0.995 * 2.0 * r;
    let x = simple_cubic(n, spacing, 0.01 * r, 23);
    let mut rng = SplitMix64::new(7);
    let v: Vec<DVec3> = x.iter().map(|_| rng.vector() * 0.5).collect();
    let side = DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64) * spacing;
    let domain = Domain::periodic_box(DVec3::ZERO, side).unwrap();
    let particles = Particles::new(x.clone(), v, vec![r; x.len()], rho, 1.0).unwrap();
    let mut params = SolverParams::default();
    params.integrator = Integrator::PredictedVerlet;
    params.time_step = TimeStep::Auto {
        safety: 0.2,
        max: 5e-6,
    };
    params.skin = 0.1 * r;
    params.gravity = DVec3::new(0.0, 0.0, -9.81);
    params.temperature = Schedule::temperature(1673.0).unwrap();
    let kv = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1e4),
        damping: Damping::Ratio(0.3),
        no_tension: true,
    })
    .unwrap();
    let sintering = Sintering::new(SinteringParams {
        time_scale: 1e12,
        ..SinteringParams::default()
    })
    .unwrap();
    let law = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: 5e-5,
            duration: 1e-4,
        },
    )
    .unwrap();
    let mut s = Solver::new(law, particles, domain, Vec::new(), params).unwrap();
    let steps = 60;
    for _ in 0..steps {
        s.step().unwrap();
    }
    let pairs = s.neighbour_list().pairs().len();
    let p_count = s.particles().len();
    let builds = s.neighbour_list().builds();
    let active = s.states().iter().filter(|st| st.active).count();
    assert!(
        p_count > 3 * CHUNK,
        "{p_count} particles ({pairs} pairs): want more than three blocks"
    );
    assert!(builds >= 2, "the run must rebuild the list ({builds} builds)");
    assert!(
        active > CHUNK,
        "{active} sintering contacts: the blend must switch law"
    );

    // `{:?}` of an f64 is its shortest round-trip form: equal strings, equal bits (-0 too).
    let p = s.particles();
    let mut text = String::new();
    let e = s.energy();
    let _ = write!(
        text,
        "{:?} {:?} {:?} {:?}",
        s.time(),
        s.dt(),
        s.stats().contacts,
        e
    );
    for k in 0..p.len() {
        let _ = write!(text, "{:?}{:?}{:?}", p.position[k], p.velocity[k], p.force[k]);
    }
    for st in s.states() {
        let _ = write!(text, "{st:?}");
    }
    format!(
        "{:016x} particles={} pairs={pairs} steps={steps} builds={builds} active={active}",
        fnv1a(text.as_bytes()),
        p.len()
    )
}

#[test]
fn the_serial_and_the_rayon_pair_loop_end_in_the_same_bits() {
    #[cfg(feature = "parallel")]
    let (driver, line) = {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        ("rayon, 2 threads", pool.install(run))
    };
    #[cfg(not(feature = "parallel"))]
    let (driver, line) = ("serial", run());
    println!("{driver}: {line}");
    if let Some(path) = std::env::var_os("SINTERDEM_BITS_OUT") {
        std::fs::write(&path, format!("{line}\n")).unwrap();
    }
    if let Some(path) = std::env::var_os("SINTERDEM_BITS_EXPECT") {
        let expected = std::fs::read_to_string(&path).unwrap();
        assert_eq!(line, expected.trim_end(), "{driver} differs from {path:?}");
    }
}
