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
//! `cargo run --release --example network_cost -- [--steps K] fcc:1000 fcc:10000 data:/tmp/packing_10k.data`
//!
//! Each line also prints a fingerprint (a hash of the final positions and pair forces) so
//! that a refactor can be checked to leave the results unchanged bit for bit. The peak
//! memory is that of the whole process: run one packing per process for a per-sphere figure.
use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkParams, NetworkSolver, StepReport};
use sinterdem::reference::SplitMix64;
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::Particles;
use sinterdem::solver::read_lammps_data_file;
use sinterdem::{Sintering, SinteringParams};

const R: f64 = 10e-6;

/// A disordered FCC lattice of about `want` spheres of radius `R` with necks of `0.1 R`.
pub fn fcc(want: usize) -> (Particles, Domain) {
    let cells = ((want as f64 / 4.0).cbrt().round() as usize).max(2);
    let a0 = 0.1 * R;
    let u0 = a0 * a0 / (2.0 * R);
    let lattice = (2.0 * R - u0) * 2f64.sqrt();
    let basis = [
        DVec3::new(0.25, 0.25, 0.25),
        DVec3::new(0.75, 0.75, 0.25),
        DVec3::new(0.75, 0.25, 0.75),
        DVec3::new(0.25, 0.75, 0.75),
    ];
    let mut rng = SplitMix64::new(1);
    let mut x = Vec::new();
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for b in basis {
                    x.push((DVec3::new(i as f64, j as f64, k as f64) + b) * lattice + rng.vector() * 0.02 * u0);
                }
            }
        }
    }
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap();
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(cells as f64 * lattice)).unwrap();
    (p, domain)
}

/// A LAMMPS packing scaled so that its mean radius is `R`, every coordinate (and the box)
/// shrunk by `press` about the box's lower corner: contacts of the packing overlap by about
/// `2 press R`.
pub fn packing(path: &str, press: f64) -> (Particles, Domain) {
    let data = read_lammps_data_file(std::path::Path::new(path)).unwrap();
    let mean = data.radius.iter().sum::<f64>() / data.radius.len() as f64;
    let s = R / mean;
    let x: Vec<DVec3> = data
        .position
        .iter()
        .map(|x| (*x - data.lo) * s * (1.0 - press))
        .collect();
    let radius: Vec<f64> = data.radius.iter().map(|r| r * s).collect();
    let n = x.len();
    let hi = (data.hi - data.lo) * s * (1.0 - press);
    let domain = Domain::periodic_box(DVec3::ZERO, hi).unwrap();
    let x = x.into_iter().map(|x| domain.wrap(x)).collect();
    let p = Particles::new(x, vec![DVec3::ZERO; n], radius, 5900.0, 1.0).unwrap();
    (p, domain)
}

/// Peak resident memory of the process, bytes (`VmHWM`), 0 where unknown.
pub fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<u64>().ok()))
        })
        .map_or(0, |kb| kb * 1024)
}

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
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--steps" {
            steps = args.next().and_then(|s| s.parse().ok()).expect("--steps K");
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
        for _ in 0..steps {
            let t = std::time::Instant::now();
            net.step().unwrap();
            rows.push((t.elapsed().as_secs_f64(), *net.report()));
            if std::env::var("NETWORK_COST_TRACE").is_ok() { eprintln!("{:.4} s {:?} dt {:e}", rows.last().unwrap().0, net.report(), net.dt()); }
        }
        let total = start.elapsed().as_secs_f64();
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
             rejected {}; setup {setup:.2} s; {steps} steps in {total:.2} s to t = {:.4e} s; peak RSS {:.0} bytes per sphere \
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
            net.time(),
            peak_rss() as f64 / n as f64,
            fingerprint(&net),
        );
    }
}
