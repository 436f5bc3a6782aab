//! The laws' analytic consistent tangents (`ContactModel::tangent`) against the trait's
//! finite-difference default, over random contacts, steps and states.

use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::reference::SplitMix64;
use sinterdem::{
    Blend, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme, Ramp, Sintering,
    SinteringParams, Step,
};

/// Largest relative difference between the analytic and finite-difference tangents of `law`
/// over 300 random contacts whose state comes from `state(u, rng)`.
fn worst<L: ContactModel>(law: &L, mut state: impl FnMut(f64, &mut SplitMix64) -> L::State) -> f64 {
    let mut rng = SplitMix64::new(11);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let r = 10e-6 * (0.5 + rng.uniform());
        let u = r * 10f64.powf(-4.0 + 3.0 * rng.uniform());
        let dt = 10f64.powf(-6.0 + 9.0 * rng.uniform());
        let v = (rng.uniform() - 0.3) * u / dt;
        let kin = Kinematics::new(u, v, r, 1.3 * r, 1e-11, 1e-11);
        let mut law = law.clone();
        let step = Step::new(dt, 10.0, 1673.0).unwrap();
        law.prepare(&step);
        let s = state(u, &mut rng);
        let a = law.tangent(&kin, &s, &step);
        let f = law.finite_difference_tangent(&kin, &s, &step);
        let e = (a - f).abs() / f.abs().max(1e-300);
        if a != 0.0 || f != 0.0 {
            worst = worst.max(e);
        }
    }
    worst
}

#[test]
fn analytic_tangents_match_the_finite_difference() {
    for scheme in MaxwellScheme::ALL {
        let sintering = Sintering::new(SinteringParams {
            scheme,
            stiffness: Stiffness::Constant(1e6),
            ..SinteringParams::default()
        })
        .unwrap();
        let e = worst(&sintering, |u, rng| sinterdem::MaxwellState {
            force: 1e-4 * (rng.uniform() - 0.5),
            viscous_displacement: u,
        });
        println!("sintering, {}: {e:.2e}", scheme.name());
        assert!(e < 1e-5, "sintering {}: {e:e}", scheme.name());
        let maxwell = Maxwell::new(MaxwellParams {
            stiffness: Stiffness::Constant(1e4),
            viscosity: 1e3,
            scheme,
            elastic_damping: Damping::Coefficient(1e-2),
        })
        .unwrap();
        let e = worst(&maxwell, |_, rng| sinterdem::MaxwellState {
            force: 1e-4 * (rng.uniform() - 0.5),
            viscous_displacement: 0.0,
        });
        println!("maxwell, {}: {e:.2e}", scheme.name());
        assert!(e < 1e-5, "maxwell {}: {e:e}", scheme.name());
    }
    let kv = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let e = worst(&kv, |_, _| ());
    println!("kelvin-voigt: {e:.2e}");
    assert!(e < 1e-5, "kelvin-voigt: {e:e}");
    let sintering = Sintering::new(SinteringParams::default()).unwrap();
    let blend = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: 5.0,
            duration: 10.0,
        },
    )
    .unwrap();
    let e = worst(&blend, |u, _| sinterdem::BlendState {
        first: (),
        second: sinterdem::MaxwellState {
            force: 1e-4,
            viscous_displacement: u,
        },
        active: true,
    });
    println!("blend (mid-ramp): {e:.2e}");
    assert!(e < 1e-5, "blend: {e:e}");
}
