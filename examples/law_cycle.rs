//! Each law of the crate through one loading-holding-unloading cycle of prescribed overlap.
//!
//! The overlap follows `u(t)`: a ramp from 0 to `U_MAX` over `T_LOAD`, a hold for `T_HOLD`, a ramp
//! back to 0 over `T_UNLOAD`. No particle moves: the kinematics are prescribed, the laws are
//! evaluated once per step with the step-mean velocity `v = (u_{n+1} - u_n)/dt`, so each step's
//! displacement increment is exact. The table lists the force and its parts (all in uN,
//! compression-positive): `total = elastic + viscous + damping - driving`.
//!
//! Scales: two 10 um particles of docs/model.md §7 at 1673 K; `U_MAX = 100 nm` over 1 s. The sintering
//! law's `D_eff` is scaled by 100 so that its relaxation time (`tau = eta/k_n`, `eta ~ a^4`) is a
//! fraction of a second at the largest overlap; the Maxwell element has a constant
//! `tau = 0.3 s`, the Kelvin-Voigt dashpot a retardation time `c_n/k_n = 0.2 s`. The blend hands
//! Kelvin-Voigt over to sintering during the hold.
//!
//! `cargo run --release --example law_cycle`

use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::{
    Blend, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme, ParameterError,
    Ramp, Sintering, SinteringParams, Step,
};

const R: f64 = 10e-6; // m
const RHO: f64 = 5900.0; // kg/m^3
const T: f64 = 1673.0; // K
const K_N: f64 = 1e4; // N/m
const U_MAX: f64 = 100e-9; // m
const T_LOAD: f64 = 1.0; // s
const T_HOLD: f64 = 1.0; // s
const T_UNLOAD: f64 = 1.0; // s
const DT: f64 = 1e-3; // s
const ROWS: usize = 24;

/// The prescribed overlap at time `t` (s), in m.
fn overlap(t: f64) -> f64 {
    if t < T_LOAD {
        U_MAX * t / T_LOAD
    } else if t < T_LOAD + T_HOLD {
        U_MAX
    } else {
        (U_MAX * (1.0 - (t - T_LOAD - T_HOLD) / T_UNLOAD)).max(0.0)
    }
}

/// Drives `law` through the cycle and prints the table.
fn cycle<L: ContactModel>(title: &str, law: &L) -> Result<(), ParameterError> {
    let m = RHO * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let mut state = L::State::default();
    let total = T_LOAD + T_HOLD + T_UNLOAD;
    let steps = (total / DT).round() as usize;
    let every = steps / ROWS;

    println!("{title} ({}):", law.name());
    println!(
        "  {:>6} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "t (s)", "u (nm)", "total", "elastic", "viscous", "damping", "driving"
    );
    let mut u_prev = overlap(0.0);
    for n in 1..=steps {
        let t = n as f64 * DT;
        let u = overlap(t);
        let v = (u - u_prev) / DT;
        u_prev = u;
        let kin = Kinematics::new(u, v, R, R, m, m);
        let f = law.evaluate(&kin, &mut state, &Step::new(DT, t, T)?);
        if n % every == 0 {
            let uf = |x: f64| x * 1e6;
            println!(
                "  {:>6.3} {:>8.2} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>10.3}",
                t,
                u * 1e9,
                uf(f.total),
                uf(f.elastic),
                uf(f.viscous),
                uf(f.damping),
                uf(f.driving)
            );
        }
    }
    println!();
    Ok(())
}

fn main() -> Result<(), ParameterError> {
    let kv = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(K_N),
        // A dashpot with retardation time c_n/k_n = 0.2 s, so that it shows on this slow cycle
        // (a damping ratio of order 1 would give c_n v ~ 1e-11 N here); the no-tension clip
        // then acts at the end of unloading, once k_n u < c_n |v|.
        damping: Damping::Coefficient(0.2 * K_N),
        no_tension: true,
    })?;
    let maxwell = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(K_N),
        viscosity: 0.3 * K_N,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })?;
    let sintering = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(K_N),
        time_scale: 100.0,
        ..SinteringParams::default()
    })?;
    let blend = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: T_LOAD,
            duration: 0.5 * T_HOLD,
        },
    )?;

    println!(
        "Loading 0 -> {} nm over {T_LOAD} s, hold {T_HOLD} s, unloading over {T_UNLOAD} s; forces in uN.\n",
        U_MAX * 1e9
    );
    cycle("Kelvin-Voigt, k_n = 1e4 N/m, c_n = 2e3 N s/m, no tension", &kv)?;
    cycle(
        "Maxwell, k_n = 1e4 N/m, tau = 0.3 s, exponential scheme",
        &maxwell,
    )?;
    cycle("Sintering, illustrative set, D_eff x 100", &sintering)?;
    cycle("Blend, Kelvin-Voigt -> sintering over t = 1..1.5 s", &blend)?;
    Ok(())
}
