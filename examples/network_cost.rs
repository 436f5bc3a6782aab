//! Cost per step of the quasi-static network solver on a disordered FCC packing of `N`
//! spheres (illustrative material, 1673 K, a stress-free box at 0 Pa): median wall time per
//! accepted step and per sphere, split into contact evaluation, assembly and linear solve.
//!
//! `cargo run --release --example network_cost -- 1000 10000`
use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkParams, NetworkSolver};
use sinterdem::reference::SplitMix64;
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::Particles;
use sinterdem::{Sintering, SinteringParams};

fn main() {
    let r = 10e-6;
    let law = Sintering::new(SinteringParams::default()).unwrap();
    for arg in std::env::args().skip(1) {
        let want: usize = arg.parse().unwrap();
        let cells = ((want as f64 / 4.0).cbrt().round() as usize).max(2);
        let a0 = 0.1 * r;
        let u0 = a0 * a0 / (2.0 * r);
        let lattice = (2.0 * r - u0) * 2f64.sqrt();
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
                        x.push(
                            (DVec3::new(i as f64, j as f64, k as f64) + b) * lattice
                                + rng.vector() * 0.02 * u0,
                        );
                    }
                }
            }
        }
        let n = x.len();
        let p = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], 5900.0, 1.0).unwrap();
        let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(cells as f64 * lattice)).unwrap();
        let mut params = NetworkParams::default();
        params.skin = 0.2 * r;
        params.box_stress = Some(Schedule::new("box_stress", 0.0, Sign::Any).unwrap());
        let mut net = NetworkSolver::new(law, law, p, domain, vec![], params).unwrap();
        let mut rows = Vec::new();
        let start = std::time::Instant::now();
        for _ in 0..20 {
            let t = std::time::Instant::now();
            net.step().unwrap();
            let rep = *net.report();
            rows.push((t.elapsed().as_secs_f64(), rep));
        }
        let total = start.elapsed().as_secs_f64();
        let med = |f: &dyn Fn(&(f64, sinterdem::network::StepReport)) -> f64| {
            let mut v: Vec<f64> = rows.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let per = |s: f64| s / n as f64 * 1e9;
        println!(
            "{n} spheres: {:.3} s per step (median), {:.0} ns per sphere-step; contacts {:.0}, assembly {:.0}, \
             solve {:.0} ns per sphere-step; Newton {} CG {} per step; 20 steps in {total:.2} s to t = {:.3e} s",
            med(&|r| r.0),
            per(med(&|r| r.0)),
            per(med(&|r| r.1.contact_seconds)),
            per(med(&|r| r.1.assembly_seconds)),
            per(med(&|r| r.1.solve_seconds)),
            med(&|r| f64::from(r.1.newton_iterations)),
            med(&|r| r.1.linear_iterations as f64),
            net.time()
        );
    }
}
