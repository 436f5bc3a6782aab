//! Free sintering of a packing with the quasi-static network solver at the real time scale:
//! the illustrative material (`docs/model.md` section 7) at 1673 K, no time scaling, a
//! periodic box held at 0 Pa mean stress, for `T` seconds (10 h by default), at each of the
//! tolerances given; prints the wall time, the steps, the relative density at the end and its
//! difference from the run at the smallest tolerance (the reference).
//!
//! The green body: a LAMMPS packing (`data:PATH`, e.g. the 10k packing decompressed) scaled to
//! 10 um spheres and pressed by shrinking every coordinate by `0.25 %` (contacts of the
//! packing overlap by about `0.005 R`, a neck of `0.1 R`), or a disordered FCC lattice
//! (`fcc:N`).
//!
//! `cargo run --release --example network_free_sintering -- data:/tmp/packing_10k.data 36000 1e-4 1e-5`
//!
//! Progress lines (every 10 steps, with the refused steps, Newton updates and CG iterations so
//! far) go to stderr. One thread: `RAYON_NUM_THREADS=1`.
//!
//! Checkpoints, to come back to a point of a long run without running up to it again:
//! `NETWORK_CHECKPOINT_EVERY=N NETWORK_CHECKPOINT_DIR=DIR` writes the solver's
//! [`NetworkSolver::checkpoint`] (bincode) to `DIR/tol<TOLERANCE>_step<STEPS>.bin` every `N`
//! steps; `NETWORK_RESUME=FILE` starts the (first) tolerance's run from such a file instead of
//! the green body (the density at the start and the counts printed are then those from the
//! checkpoint on).
#[path = "network_support/packing.rs"]
mod packing;

use packing::{R, cpu_seconds, fcc, packing, peak_rss};
use sinterdem::network::{NetworkCheckpoint, NetworkParams, NetworkSolver};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::{Sintering, SinteringParams};

fn main() {
    let mut args = std::env::args().skip(1);
    let source = args.next().unwrap_or_else(|| "fcc:1000".into());
    let end: f64 = args
        .next()
        .map_or(36_000.0, |s| s.parse().expect("end time in s"));
    let mut tolerances: Vec<f64> = args.map(|s| s.parse().expect("a tolerance")).collect();
    if tolerances.is_empty() {
        tolerances = vec![1e-4, 1e-5];
    }
    let law = Sintering::new(SinteringParams::default()).unwrap();
    let every: Option<u64> = std::env::var("NETWORK_CHECKPOINT_EVERY")
        .ok()
        .map(|s| s.parse().expect("NETWORK_CHECKPOINT_EVERY: a number of steps"));
    let dir = std::env::var("NETWORK_CHECKPOINT_DIR").unwrap_or_else(|_| ".".into());
    let mut resume = std::env::var("NETWORK_RESUME").ok();
    let mut results = Vec::new();
    for &tolerance in &tolerances {
        let (p, domain) = if let Some(path) = source.strip_prefix("data:") {
            packing(path, 0.0025)
        } else {
            fcc(source
                .strip_prefix("fcc:")
                .unwrap_or(&source)
                .parse()
                .expect("fcc:N"))
        };
        let n = p.len();
        let mut params = NetworkParams::default();
        params.tolerance = tolerance;
        params.skin = 0.2 * R;
        params.box_stress = Some(Schedule::new("box_stress", 0.0, Sign::Any).unwrap());
        let clock = std::time::Instant::now();
        let cpu0 = cpu_seconds();
        let mut net = if let Some(file) = resume.take() {
            let bytes = std::fs::read(&file).expect("NETWORK_RESUME: a readable file");
            let saved: NetworkCheckpoint<_, _> =
                bincode::deserialize(&bytes).expect("NETWORK_RESUME: a network checkpoint");
            eprintln!(
                "resumed from {file}: t {:.10e} s, step {}",
                saved.time(),
                saved.steps()
            );
            NetworkSolver::restore(law, law, saved).unwrap()
        } else {
            NetworkSolver::new(law, law, p, domain, vec![], params).unwrap()
        };
        let density0 = net.relative_density();
        let (mut newton, mut cg, mut rejected) = (0u64, 0u64, 0u64);
        let [mut c, mut a, mut s] = [0.0; 3];
        // Checkpoints at every decade of time from 1 ms, and the end: the density at each is
        // printed as it is reached, so that runs that do not finish compare where they got.
        let mut checkpoints: Vec<f64> = (-3..=5).map(|e| 10f64.powi(e)).filter(|t| *t < end).collect();
        checkpoints.push(end);
        let mut next = checkpoints.iter().take_while(|t| **t <= net.time()).count();
        while net.time() < end {
            if net.time() >= checkpoints[next] {
                println!(
                    "tolerance {tolerance:e}: checkpoint t = {:.4e} s: density {:.8}, step {}, wall {:.1} s, CPU {:.1} s",
                    net.time(),
                    net.relative_density(),
                    net.steps(),
                    clock.elapsed().as_secs_f64(),
                    cpu_seconds() - cpu0
                );
                next += 1;
            }
            if every.is_some_and(|e| net.steps() % e == 0) {
                let file = format!("{dir}/tol{tolerance:e}_step{}.bin", net.steps());
                std::fs::write(&file, bincode::serialize(&net.checkpoint()).unwrap())
                    .expect("NETWORK_CHECKPOINT_DIR: a writable folder");
            }
            if let Err(e) = net.step_toward(checkpoints[next]) {
                eprintln!("tolerance {tolerance:e}: stopped: {e}");
                break;
            }
            let r = *net.report();
            newton += u64::from(r.newton_iterations);
            cg += r.linear_iterations;
            rejected += u64::from(r.rejected);
            c += r.contact_seconds;
            a += r.assembly_seconds;
            s += r.solve_seconds;
            // Steps far below the time scale: each one, with its estimate (above 1: a jump).
            if net.dt() < 1e-4 * net.time() {
                eprintln!(
                    "tolerance {tolerance:e}: step {} t {:.10e} s dt {:.3e} s: estimate {:.3e}, {} refused, \
                     Newton {}, CG {}, residual {:.2e}",
                    net.steps(),
                    net.time(),
                    net.dt(),
                    r.error,
                    r.rejected,
                    r.newton_iterations,
                    r.linear_iterations,
                    r.residual
                );
            }
            if net.steps() % 10 == 0 {
                eprintln!(
                    "tolerance {tolerance:e}: step {} t {:.4e} s dt {:.3e} s density {:.6} wall {:.1} s cpu {:.1} s, \
                     {rejected} refused, Newton {newton}, CG {cg}",
                    net.steps(),
                    net.time(),
                    net.dt(),
                    net.relative_density(),
                    clock.elapsed().as_secs_f64(),
                    cpu_seconds() - cpu0
                );
            }
        }
        let wall = clock.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let density = net.relative_density();
        println!(
            "{source}: {n} spheres, tolerance {tolerance:e}: t = {:.4e} s in {wall:.1} s wall, {cpu:.1} s CPU, {} steps ({rejected} refused), \
             Newton {newton}, CG {cg}; contacts {c:.1} s, assembly {a:.1} s, solve {s:.1} s, other {:.1} s; \
             density {density0:.6} -> {density:.8}, coordination {:.3}, mean neck {:.4e} m; peak RSS {:.0} bytes per sphere",
            net.time(),
            net.steps(),
            wall - c - a - s,
            net.coordination(),
            net.mean_neck_radius(),
            peak_rss() as f64 / n as f64
        );
        results.push((tolerance, net.time(), density));
    }
    if let Some(&(t_ref, time_ref, d_ref)) = results.iter().min_by(|x, y| x.0.total_cmp(&y.0)) {
        for (tol, time, d) in &results {
            println!(
                "tolerance {tol:e}: density {d:.8}, difference from tolerance {t_ref:e}: {:.3e}{}",
                d - d_ref,
                if *time == time_ref {
                    ""
                } else {
                    " (the runs ended at different times)"
                }
            );
        }
    }
}
