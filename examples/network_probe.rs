//! Scratch probe (removed before the end): a free pair's step history.
use glam::DVec3;
use sinterdem::material::Stiffness;
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkParams, NetworkSolver};
use sinterdem::solver::Particles;
use sinterdem::{KelvinVoigt, KelvinVoigtParams, Sintering, SinteringParams};
fn main() {
    let r = 10e-6;
    let law = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(1e9),
        ..SinteringParams::default()
    })
    .unwrap();
    let a0 = 0.01 * r;
    let u0 = a0 * a0 / (2.0 * r);
    let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - u0, 0.0, 0.0)];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 5900.0, 1.0).unwrap();
    let mut params = NetworkParams::default();
    params.tolerance = std::env::args().nth(1).map_or(1e-3, |s| s.parse().unwrap());
    params.extrapolate = std::env::args().nth(2).is_some();
    params.skin = 0.2 * r;
    let mut net = NetworkSolver::new(
        law,
        KelvinVoigt::new(KelvinVoigtParams::default()).unwrap(),
        p,
        Domain::unbounded(),
        vec![],
        params,
    )
    .unwrap();
    for k in 0..3000 {
        net.step().unwrap();
        if k % 100 == 0 {
            let rep = net.report();
            println!(
                "{k} t {:.3e} dt {:.3e} neck {:.4e} newton {} lin {} rej {} res {:.2e} err {:.2}",
                net.time(),
                net.dt(),
                net.mean_neck_radius(),
                rep.newton_iterations,
                rep.linear_iterations,
                rep.rejected,
                rep.residual,
                rep.error
            );
        }
    }
}
