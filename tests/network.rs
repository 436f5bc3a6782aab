//! The quasi-static packing solver against exact solutions: two spheres against
//! `pair::exact` (free, under a servo wall's load, unequal radii, a temperature ramp), the
//! periodic FCC lattice, the box's stress, determinism over thread counts, the
//! regularisation's size, and the errors of bad settings.

use glam::DVec3;
use sinterdem::material::Stiffness;
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkError, NetworkParams, NetworkSolver};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::solver::{Particles, Wall, WallMotion};
use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Sintering, SinteringParams};

const R: f64 = 10e-6;

/// The illustrative material with a stiff Maxwell spring (`k_n = 1e9` N/m), so that the
/// elastic part of the overlap, `F/k_n`, is below `1e-6` of the overlaps compared.
fn sintering() -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(1e9),
        ..SinteringParams::default()
    })
    .unwrap()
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

/// The overlap of particles 0 and 1.
fn overlap(net: &NetworkSolver<Sintering, KelvinVoigt>) -> f64 {
    let p = net.particles();
    p.radius[0] + p.radius[1] - (p.position[1] - p.position[0]).length()
}

fn pair_params(tolerance: f64, temperature: Schedule) -> NetworkParams {
    let mut params = NetworkParams::default();
    params.tolerance = tolerance;
    params.skin = 0.2 * R;
    params.temperature = temperature;
    params
}

/// A ramp from 1473 K to 1673 K over the first 2 h, then constant.
fn ramp() -> Schedule {
    Schedule::temperature(ScheduleSpec::Table(vec![(0.0, 1473.0), (7200.0, 1673.0)])).unwrap()
}

/// Runs `net` (whose particles 0 and 1 form the pair, loaded by `load` N) from the neck
/// `0.01 R_s` until the exact neck reaches `0.9 a_eq`, and returns the largest
/// `|a/a_exact - 1|` over the accepted steps whose exact neck is in `[0.1 R_s, 0.9 a_eq]`,
/// with the number of steps.
fn against_exact(mut net: NetworkSolver<Sintering, KelvinVoigt>, load: f64) -> (f64, u64) {
    let law = sintering();
    let p = net.particles();
    let (r1, r2) = (p.radius[0], p.radius[1]);
    let temperature = net.params().temperature.clone();
    let kin = |u: f64| Kinematics::new(u, 0.0, r1, r2, 1.0, 1.0);
    let exact = ExactNeck::new(&law, &kin(overlap(&net)), load).unwrap();
    let r_s = law.sintering_radius(&kin(0.0));
    let (lo, hi) = (0.1 * r_s, 0.9 * exact.equilibrium_neck());
    let end = exact.time_at_neck(hi, &temperature);
    let (mut worst, mut samples) = (0.0f64, 0);
    while net.time() < end {
        net.step().unwrap();
        let want = exact.neck_at(net.time(), &temperature);
        if want >= lo && want <= hi * (1.0 + 1e-12) {
            let a = law.neck_radius(&kin(overlap(&net)));
            worst = worst.max((a / want - 1.0).abs());
            samples += 1;
        }
        assert!(net.report().residual <= 1e-8, "balance {}", net.report().residual);
    }
    assert!(samples > 0);
    (worst, net.steps())
}

/// The pair at the start of the window: neck `0.01 R_s`.
fn start_overlap(r1: f64, r2: f64) -> f64 {
    let law = sintering();
    let kin = Kinematics::new(1.0, 0.0, r1, r2, 1.0, 1.0);
    let a0 = 0.01 * law.sintering_radius(&kin);
    a0 * a0 / law.neck_kappa(&kin)
}

fn free_pair(r1: f64, r2: f64, temperature: Schedule, tolerance: f64, extrapolate: bool) -> (f64, u64) {
    let mut params = pair_params(tolerance, temperature);
    params.extrapolate = extrapolate;
    let net = pair(r1, r2, start_overlap(r1, r2), params);
    against_exact(net, 0.0)
}

#[test]
#[ignore]
fn probe_pair() {
    for extrapolate in [false, true] {
        for tol in [1e-3, 1e-4, 1e-5] {
            let (err, steps) = free_pair(R, R, Schedule::temperature(1673.0).unwrap(), tol, extrapolate);
            eprintln!("extrapolate {extrapolate} tol {tol:e}: error {err:.3e} in {steps} steps");
        }
    }
}
