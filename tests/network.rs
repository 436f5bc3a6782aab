//! The quasi-static packing solver against exact solutions: two spheres against
//! `pair::exact` (free, under a servo wall's load, unequal radii, a temperature ramp), the
//! periodic FCC lattice, the box's stress, determinism over thread counts, the
//! regularisation's size, and the errors of bad settings.

use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkError, NetworkParams, NetworkSolver};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, Wall, WallMotion};
use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Sintering, SinteringParams};

const R: f64 = 10e-6;

fn sintering() -> Sintering {
    Sintering::new(SinteringParams::default()).unwrap()
}

fn wall_law() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams::default()).unwrap()
}

/// Two spheres of radii `r1`, `r2` overlapping by `u0` along x, free in an unbounded domain.
fn pair(r1: f64, r2: f64, u0: f64, params: NetworkParams) -> NetworkSolver<Sintering, KelvinVoigt> {
    let x = vec![DVec3::ZERO, DVec3::new(r1 + r2 - u0, 0.0, 0.0)];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![r1, r2], 5900.0, 1.0).unwrap();
    NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap()
}

fn overlap(net: &NetworkSolver<Sintering, KelvinVoigt>) -> f64 {
    let p = net.particles();
    p.radius[0] + p.radius[1] - (p.position[1] - p.position[0]).length()
}

fn pair_params(tolerance: f64) -> NetworkParams {
    let mut params = NetworkParams::default();
    params.tolerance = tolerance;
    params.skin = 0.2 * R;
    params.initial_step = Some(1e-3);
    params
}

/// The largest relative error of the neck against `pair::exact` over the given times.
fn neck_error(r1: f64, r2: f64, u0: f64, params: NetworkParams, times: &[f64]) -> (f64, u64) {
    let temperature = params.temperature.clone();
    let mut net = pair(r1, r2, u0, params);
    let law = sintering();
    let kin = Kinematics::new(u0, 0.0, r1, r2, 1.0, 1.0);
    let exact = ExactNeck::new(&law, &kin, 0.0).unwrap();
    let mut worst: f64 = 0.0;
    for &t in times {
        net.step_until(t).unwrap();
        let a = law.neck_radius(&Kinematics::new(overlap(&net), 0.0, r1, r2, 1.0, 1.0));
        let want = exact.neck_at(t, &temperature);
        worst = worst.max((a / want - 1.0).abs());
        assert!(
            net.report().residual <= 1e-10,
            "balance {}",
            net.report().residual
        );
    }
    (worst, net.steps())
}

#[test]
fn two_equal_spheres_follow_the_exact_neck() {
    let times = [60.0, 600.0, 3600.0, 36000.0];
    let (err, steps) = neck_error(R, R, 1e-9, pair_params(1e-6), &times);
    eprintln!("equal spheres: error {err:.3e} in {steps} steps");
    assert!(err < 1e-5, "error {err:e}");
}
