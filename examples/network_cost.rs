//! Cost per step of the quasi-static network solver: median wall time per accepted step and
//! per sphere, split into contact evaluation, assembly and linear solve, Newton and CG
//! iterations per step, and the peak resident memory of the process per sphere.
//!
//! Packings: a disordered FCC lattice of about `N` spheres (`fcc:N`, or a bare number), or a
//! LAMMPS data file (`data:PATH`, e.g. the 10k and 100k packings decompressed), its spheres
//! scaled to 10 um radius and pressed together by shrinking all positions by `0.25 %` (a
//! neck of about `0.1 R` at the contacts of the packing). Illustrative sintering material
//! at 1673 K, a stress-free periodic box at 0 Pa.
//!
//! `cargo run --release --example network_cost -- [--steps K] [--first-update] fcc:1000 fcc:10000 data:/tmp/packing_10k.data`
//!
//! With `--first-update`, after the `K` steps (`--steps 0`: none) the first Newton update of
//! the next step is assembled and solved by the PCG alone, and its CG iterations, wall and CPU
//! time are printed: a per-update figure for packings whose steps take too long to finish.
//!
//! Each line also prints a fingerprint (a hash of the final positions and pair forces) so
//! that a refactor can be checked to leave the results unchanged bit for bit. The peak
//! memory is that of the whole process: run one packing per process for a per-sphere figure.
#[path = "network_support/packing.rs"]
mod packing;

use packing::{R, cpu_seconds, fcc, packing, peak_rss};
use sinterdem::network::{NetworkParams, NetworkSolver, StepReport};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::{Sintering, SinteringParams};

/// FNV-1a over the bits of the positions and pair forces.
fn fingerprint(net: &NetworkSolver<Sintering>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for x in &net.particles().position {
        eat(x.x);
        eat(x.y);
        eat(x.z);
    }
    for f in net.pair_forces() {
        eat(*f);
    }
    eat(net.time());
    h
}

fn main() {
    let law = Sintering::new(SinteringParams::default()).unwrap();
    let mut steps = 20usize;
    let mut first_update = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--steps" {
            steps = args.next().and_then(|s| s.parse().ok()).expect("--steps K");
            continue;
        }
        if arg == "--first-update" {
            first_update = true;
            continue;
        }
        let (label, (p, domain)) = if let Some(path) = arg.strip_prefix("data:") {
            (format!("packing {path}"), packing(path, 0.0025))
        } else {
            let want: usize = arg.strip_prefix("fcc:").unwrap_or(&arg).parse().expect("fcc:N");
            ("FCC".to_string(), fcc(want))
        };
        let n = p.len();
        let mut params = NetworkParams::default();
        params.skin = 0.2 * R;
        params.box_stress = Some(Schedule::new("box_stress", 0.0, Sign::Any).unwrap());
        let setup = std::time::Instant::now();
        let mut net = NetworkSolver::new(law, law, p, domain, vec![], params).unwrap();
        let setup = setup.elapsed().as_secs_f64();
        let mut rows: Vec<(f64, StepReport)> = Vec::new();
        let start = std::time::Instant::now();
        let cpu0 = cpu_seconds();
        for _ in 0..steps {
            let t = std::time::Instant::now();
            net.step().unwrap();
            rows.push((t.elapsed().as_secs_f64(), *net.report()));
            if std::env::var("NETWORK_COST_TRACE").is_ok() {
                eprintln!(
                    "{:.4} s {:?} dt {:e}",
                    rows.last().unwrap().0,
                    net.report(),
                    net.dt()
                );
            }
        }
        let total = start.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        if first_update {
            let rss = peak_rss() as f64 / n as f64;
            let (cpu0, wall0) = (cpu_seconds(), std::time::Instant::now());
            let system = net.linear_system(net.dt()).unwrap();
            let wall = wall0.elapsed().as_secs_f64();
            println!(
                "{label}: {n} spheres: the first Newton update of a step of {:.3e} s after {steps} steps: \
                 {} unknowns, {} CG iterations in {:.3} s wall (assembly and solve) of {wall:.3} s wall, {:.2} s CPU, with the matrix's triplets; \
                 peak RSS before it {rss:.0} bytes per sphere",
                net.dt(),
                system.dimension,
                system.pcg_iterations,
                system.pcg_seconds,
                cpu_seconds() - cpu0,
            );
        }
        if steps == 0 {
            continue;
        }
        let med = |f: &dyn Fn(&(f64, StepReport)) -> f64| {
            let mut v: Vec<f64> = rows.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let per = |s: f64| s / n as f64 * 1e9;
        let step = med(&|r| r.0);
        let [c, a, s] = [
            med(&|r| r.1.contact_seconds),
            med(&|r| r.1.assembly_seconds),
            med(&|r| r.1.solve_seconds),
        ];
        println!(
            "{label}: {n} spheres, {} contacts per sphere: {step:.4} s per step (median), {:.0} ns per sphere-step; \
             contacts {:.0}, assembly {:.0}, solve {:.0}, other {:.0} ns per sphere-step; Newton {} CG {} per step; \
             rejected {}; Newton {} CG {} in all; setup {setup:.2} s; {steps} steps in {total:.2} s wall, {cpu:.2} s CPU ({:.0} ns CPU per sphere-step) to t = {:.4e} s; peak RSS {:.0} bytes per sphere \
             (process so far); fingerprint {:016x}",
            net.coordination(),
            per(step),
            per(c),
            per(a),
            per(s),
            per(step - c - a - s),
            med(&|r| f64::from(r.1.newton_iterations)),
            med(&|r| r.1.linear_iterations as f64),
            rows.iter().map(|r| r.1.rejected).sum::<u32>(),
            rows.iter().map(|r| r.1.newton_iterations).sum::<u32>(),
            rows.iter().map(|r| r.1.linear_iterations).sum::<u64>(),
            per(cpu / steps as f64),
            net.time(),
            peak_rss() as f64 / n as f64,
            fingerprint(&net),
        );
    }
}
