//! The sintering law (docs/model.md §3) at hand-computed values for the parameter set of docs/model.md
//! §7, its Arrhenius temperature dependence, the equilibrium neck, the choices of sintering
//! radius and neck law, the time scaling, and the parameter errors.
//!
//! Reference numbers are computed here from the formulas of docs/model.md with literal constants
//! ([`section7`]), not through the crate, and some are also given as literal numbers
//! (evaluated beforehand with Python's `math`). The crate's own copy of the set,
//! [`sinterdem::reference::illustrative_pair`], is checked against them.

use approx::assert_relative_eq;
use core::f64::consts::PI;
use section7::{RADIUS, TEMPERATURE};
use sinterdem::material::{Damping, NeckLaw, SinteringRadius, Stiffness};
use sinterdem::reference::{illustrative_pair, least_squares_slope};
use sinterdem::{ContactModel, Kinematics, MaxwellScheme, MaxwellState, Sintering, SinteringParams, Step};

/// The illustrative parameter set of docs/model.md §7, as literal constants: what the crate's
/// defaults and [`illustrative_pair`] must equal.
mod section7 {
    /// Particle radius R, m.
    pub const RADIUS: f64 = 10e-6;
    /// Density rho, kg/m^3.
    pub const DENSITY: f64 = 5900.0;
    /// Temperature T, K.
    pub const TEMPERATURE: f64 = 1673.0;
    /// Surface energy gamma_s, J/m^2.
    pub const SURFACE_ENERGY: f64 = 2.0;
    /// Dihedral angle psi, degrees.
    pub const DIHEDRAL_ANGLE: f64 = 150.0;
    /// delta_b D_0b, m^3/s.
    pub const BOUNDARY_DIFFUSION: f64 = 1e-14;
    /// Activation energy Q, J/mol.
    pub const ACTIVATION_ENERGY: f64 = 200e3;
    /// Atomic volume Omega, m^3.
    pub const ATOMIC_VOLUME: f64 = 1.2e-29;
    /// Boltzmann constant k_B, J/K (exact SI value).
    pub const BOLTZMANN: f64 = 1.380649e-23;
    /// Molar gas constant R_g, J/(mol K).
    pub const GAS_CONSTANT: f64 = 8.314462618;

    /// Particle mass `rho 4/3 pi R^3`, kg.
    #[must_use]
    pub fn mass() -> f64 {
        DENSITY * 4.0 / 3.0 * core::f64::consts::PI * RADIUS.powi(3)
    }

    /// `D_eff = delta_b D_0b Omega exp(-Q/(R_g T))/(k_B T)` in m^5/(N s), from the constants.
    #[must_use]
    pub fn diffusivity(t: f64) -> f64 {
        BOUNDARY_DIFFUSION * ATOMIC_VOLUME * (-ACTIVATION_ENERGY / (GAS_CONSTANT * t)).exp() / (BOLTZMANN * t)
    }
}

/// Spring k_n of the law, N/m (the default of [`SinteringParams`]).
const K: f64 = 1e4;
/// cos(psi/2) = cos(75 deg) = (sqrt 6 - sqrt 2)/4, written without the crate's degree
/// conversion.
fn cos_half() -> f64 {
    (6f64.sqrt() - 2f64.sqrt()) / 4.0
}
/// sin(psi/2) = sin(75 deg) = (sqrt 6 + sqrt 2)/4.
fn sin_half() -> f64 {
    (6f64.sqrt() + 2f64.sqrt()) / 4.0
}

/// docs/model.md §7 spelled out field by field (not through `Default`), so a change of the default
/// does not silently change the reference.
fn section7_params() -> SinteringParams {
    SinteringParams {
        stiffness: Stiffness::Constant(K),
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
        surface_energy: section7::SURFACE_ENERGY,
        dihedral_angle: section7::DIHEDRAL_ANGLE,
        sintering_radius: SinteringRadius::TwiceEffective,
        neck_law: NeckLaw::Coble,
        atomic_volume: section7::ATOMIC_VOLUME,
        boundary_diffusion: section7::BOUNDARY_DIFFUSION,
        activation_energy: section7::ACTIVATION_ENERGY,
        time_scale: 1.0,
    }
}

fn law(params: SinteringParams) -> Sintering {
    Sintering::new(params).expect("valid sintering parameters")
}

/// A contact of two equal §7 particles at overlap `u`, approaching at `v`.
fn pair(u: f64, v: f64) -> Kinematics {
    let m = section7::mass();
    Kinematics::new(u, v, RADIUS, RADIUS, m, m)
}

fn step(dt: f64) -> Step {
    Step::new(dt, 0.0, TEMPERATURE).expect("valid step")
}

/// The default parameters are the §7 set.
#[test]
fn default_parameters_are_section7() {
    assert_eq!(SinteringParams::default(), section7_params());
}

/// The crate's illustrative pair is the §7 pair: radius, density, temperature and parameters
/// exact, mass to 1 ulp, its kinematics those of two equal §7 particles (exact).
#[test]
fn illustrative_pair_is_section7() {
    let p = illustrative_pair();
    assert_eq!(
        (p.radius, p.density, p.temperature),
        (RADIUS, section7::DENSITY, TEMPERATURE)
    );
    assert_eq!(p.params, section7_params());
    assert_relative_eq!(p.mass(), section7::mass(), max_relative = 2.3e-16);
    let k = p.kinematics(1e-8, 1e-9);
    assert_eq!(
        (k.overlap, k.normal_velocity, k.effective_radius),
        (1e-8, 1e-9, 0.5 * RADIUS)
    );
    assert_eq!(p.step(1e-3, 2.0).expect("valid step").temperature(), TEMPERATURE);
    assert_eq!(p.law().expect("valid law").params(), &section7_params());
}

/// D_eff at 1673 K: the formula with literal constants (1e-14 relative), the Python value
/// 2.9600290331891e-30 (1e-12 relative), and docs/model.md's "~ 2.96e-30 m^5/(N s)" to its three
/// digits (|D - 2.96e-30| <= 0.005e-30, half a unit of the last digit).
#[test]
fn diffusivity_at_section7() {
    let d = law(section7_params()).diffusivity(TEMPERATURE);
    let by_hand = 1e-14 * 1.2e-29 * (-200e3f64 / (8.314462618 * 1673.0)).exp() / (1.380649e-23 * 1673.0);
    assert_relative_eq!(d, by_hand, max_relative = 1e-14);
    assert_relative_eq!(d, section7::diffusivity(TEMPERATURE), max_relative = 1e-14);
    assert_relative_eq!(d, 2.960_029_033_189_1e-30, max_relative = 1e-12);
    assert!((d - 2.96e-30).abs() <= 0.005e-30, "D_eff = {d:e}");
}

/// F_s = pi gamma_s [4 R_s (1 - cos(psi/2)) + a sin(psi/2)] with R_s = R = 10 um, at necks from
/// 0 to a_eq (1e-14 relative), and at a = 0.4472 um the Python value 1.8899327142037e-4 N
/// (1e-12 relative).
#[test]
fn driving_force_at_section7() {
    let law = law(section7_params());
    let r_s = RADIUS;
    for a in [0.0, 1e-8, 1e-7, 1e-6, 5e-6, 9e-6] {
        let by_hand = PI * 2.0 * (4.0 * r_s * (1.0 - cos_half()) + a * sin_half());
        assert_relative_eq!(law.driving_force(a, r_s), by_hand, max_relative = 1e-14);
    }
    let a = (2.0 * RADIUS * 1e-8f64).sqrt();
    assert_relative_eq!(
        law.driving_force(a, r_s),
        1.889_932_714_203_703_5e-4,
        max_relative = 1e-12
    );
}

/// eta = pi a^4/(8 D_eff) at a = 0.1, 1 and 5 um (1e-14 relative to the formula), and at
/// u = 10 nm (Coble neck a = sqrt(2 R u) = 0.4472 um) the Python value 5306.692296536 N s/m
/// (1e-12 relative).
#[test]
fn viscosity_at_section7() {
    let law = law(section7_params());
    let d = section7::diffusivity(TEMPERATURE);
    for a in [1e-7, 1e-6, 5e-6] {
        let by_hand = PI * a * a * a * a / (8.0 * d);
        assert_relative_eq!(law.viscosity(a, TEMPERATURE), by_hand, max_relative = 1e-14);
    }
    let a = (2.0 * RADIUS * 1e-8f64).sqrt();
    assert_relative_eq!(
        law.viscosity(a, TEMPERATURE),
        5_306.692_296_536_462,
        max_relative = 1e-12
    );
}

/// One evaluation of the full law on a §7 contact (u = 10 nm, loading at v = 1 nm/s, one step
/// of dt = 0.1 s from rest): driving force and viscosity as computed by hand; the Maxwell force
/// by the exponential update with that viscosity; total = F_M - F_s; relaxation time eta/k.
/// All 1e-12 relative.
#[test]
fn evaluation_at_section7() {
    let (u, v, dt) = (1e-8, 1e-9, 0.1);
    let law = law(section7_params());
    let a = (2.0 * RADIUS * u).sqrt();
    let f_s = PI * 2.0 * (4.0 * RADIUS * (1.0 - cos_half()) + a * sin_half());
    let eta = PI * a.powi(4) / (8.0 * section7::diffusivity(TEMPERATURE));
    let tau = eta / K;
    let f_m = eta * v * (1.0 - (-dt / tau).exp());

    let mut state = MaxwellState::default();
    let f = law.evaluate(&pair(u, v), &mut state, &step(dt));
    assert_relative_eq!(law.neck_radius(&pair(u, v)), a, max_relative = 1e-14);
    assert_relative_eq!(f.driving, f_s, max_relative = 1e-12);
    assert_relative_eq!(f.viscous, f_m, max_relative = 1e-12);
    assert_relative_eq!(f.total, f_m - f_s, max_relative = 1e-12);
    assert_relative_eq!(f.relaxation_time, tau, max_relative = 1e-12);
    assert_relative_eq!(state.force, f_m, max_relative = 1e-12);
    assert_relative_eq!(state.viscous_displacement, v * dt - f_m / K, max_relative = 1e-12);
}

/// The quasi-static shrinkage rate of docs/model.md §6 is the law's force balance: from the state
/// that carries an external compressive load P (total = P, so F_M = F_s + P), one short step
/// (r = dt/tau = 1e-6) at du/dt = 8 D_eff [gamma_s (A + B a) + P/pi]/a^4 keeps the Maxwell force
/// at F_s + P, up to what the change of eta over the step makes of it: the exponential update
/// with the end-of-step viscosity gives (F_s + P)(1 + delta (1 - e^-r')),
/// delta = eta(u_end)/eta(u) - 1 = (u_end/u)^2 - 1 (4e-6 to 2e-4 here), r' = r/(1 + delta),
/// matched to 1e-14 of F_s + P. A step at rest instead lets F_M relax by
/// r (F_s + P) = 1e-6 relative (matched to 1e-3 relative), so the check tells the two apart.
#[test]
fn quasi_static_rate_of_section6() {
    let law = law(section7_params());
    let u = 1e-8;
    let a = (2.0 * RADIUS * u).sqrt();
    let (big_a, big_b) = (4.0 * RADIUS * (1.0 - cos_half()), sin_half());
    let d = section7::diffusivity(TEMPERATURE);
    for p in [0.0, 1e-4, 1e-2] {
        let rate = 8.0 * d * (2.0 * (big_a + big_b * a) + p / PI) / a.powi(4);
        let f_s = law.driving_force(a, RADIUS);
        let r = 1e-6;
        let dt = r * law.viscosity(a, TEMPERATURE) / K;
        let (state, f0) = law.activate(&pair(u, 0.0), &step(dt), p);
        assert!((f0.total - p).abs() <= 1e-12 * (f_s + p));
        let moving = law.evaluate(&pair(u + rate * dt, rate), &mut { state }, &step(dt));
        let delta = ((u + rate * dt) / u).powi(2) - 1.0;
        let expected = (f_s + p) * (1.0 - delta * (-r / (1.0 + delta)).exp_m1());
        assert!(
            (moving.viscous - expected).abs() <= 1e-14 * (f_s + p),
            "P = {p}: {}",
            moving.viscous
        );
        let resting = law.evaluate(&pair(u, 0.0), &mut { state }, &step(dt));
        assert_relative_eq!(f_s + p - resting.viscous, r * (f_s + p), max_relative = 1e-3);
    }
}

/// Arrhenius: ln(D_eff T) is linear in 1/T with slope -Q/R_g. Least-squares slope over
/// T = 1000..2000 K (11 points) to 1e-9 relative, for Q = 200 kJ/mol and 450 kJ/mol; Q = 0
/// makes D_eff T constant (1e-14 relative).
#[test]
fn arrhenius_slope() {
    for q in [200e3, 450e3] {
        let law = law(SinteringParams {
            activation_energy: q,
            ..section7_params()
        });
        let temps: Vec<f64> = (0..=10).map(|i| 1000.0 + 100.0 * f64::from(i)).collect();
        let points: Vec<(f64, f64)> = temps
            .iter()
            .map(|&t| (1.0 / t, (law.diffusivity(t) * t).ln()))
            .collect();
        assert_relative_eq!(
            least_squares_slope(&points),
            -q / 8.314462618,
            max_relative = 1e-9
        );
    }
    let flat = law(SinteringParams {
        activation_energy: 0.0,
        ..section7_params()
    });
    let reference = flat.diffusivity(1000.0) * 1000.0;
    for t in [300.0, 1673.0, 2500.0] {
        assert_relative_eq!(flat.diffusivity(t) * t, reference, max_relative = 1e-14);
    }
}

/// The equilibrium neck a_eq = R_s sin(psi/2) = 9.659258 um (1e-14 relative); the Coble neck
/// reaches it at u_eq = a_eq^2/(2R) = 4.665 um. Just below (0.999 u_eq) the driving force is on
/// and the dashpot flows; just beyond (1.001 u_eq) the driving force is exactly 0, the
/// relaxation time infinite, and over 10 steps at v = 0 and v = 1 um/s the viscous displacement
/// is frozen (exact) while F_M follows the spring, F_M0 + k (u - u_0) (1e-12 relative).
#[test]
fn equilibrium_neck_ends_sintering() {
    let law = law(section7_params());
    let a_eq = RADIUS * sin_half();
    assert_relative_eq!(law.equilibrium_neck(&pair(1e-8, 0.0)), a_eq, max_relative = 1e-14);
    let u_eq = a_eq * a_eq / (2.0 * RADIUS);
    assert_relative_eq!(u_eq, 4.665_063_509_461_096e-6, max_relative = 1e-12);

    let below = law.evaluate(&pair(0.999 * u_eq, 0.0), &mut MaxwellState::default(), &step(1.0));
    assert!(below.driving > 0.0 && below.relaxation_time.is_finite());

    let u0 = 1.001 * u_eq;
    let dt = 1e-3;
    for v in [0.0, 1e-6] {
        let start = MaxwellState {
            force: 1e-3,
            viscous_displacement: 2e-6,
        };
        let mut state = start;
        for n in 1..=10 {
            let u = u0 + v * dt * f64::from(n);
            let f = law.evaluate(&pair(u, v), &mut state, &step(dt));
            assert_eq!(f.driving, 0.0);
            assert_eq!(f.relaxation_time, f64::INFINITY);
            assert_eq!(state.viscous_displacement, start.viscous_displacement);
            assert_relative_eq!(f.total, start.force + K * (u - u0), max_relative = 1e-12);
        }
    }
}

/// Unequal spheres (r_i = 5 um, r_j = 15 um, R* = 3.75 um): the default R_s = 2 R* = 7.5 um,
/// the alternative R_s = min(r_i, r_j) = 5 um, each entering F_s and a_eq (1e-14 relative);
/// for equal spheres both are R.
#[test]
fn sintering_radius_default_and_smaller() {
    let (ri, rj) = (5e-6, 15e-6);
    let kin = Kinematics::new(1e-9, 0.0, ri, rj, 1e-12, 3e-12);
    let a = (4.0 * 3.75e-6 * 1e-9f64).sqrt(); // Coble: a^2 = 4 R* u
    for (choice, r_s) in [
        (SinteringRadius::TwiceEffective, 7.5e-6),
        (SinteringRadius::Smaller, 5e-6),
    ] {
        let law = law(SinteringParams {
            sintering_radius: choice,
            ..section7_params()
        });
        assert_relative_eq!(law.sintering_radius(&kin), r_s, max_relative = 1e-14);
        assert_relative_eq!(law.equilibrium_neck(&kin), r_s * sin_half(), max_relative = 1e-14);
        let f = law.evaluate(&kin, &mut MaxwellState::default(), &step(1e-3));
        let by_hand = PI * 2.0 * (4.0 * r_s * (1.0 - cos_half()) + a * sin_half());
        assert_relative_eq!(f.driving, by_hand, max_relative = 1e-14);
        assert_relative_eq!(
            law.sintering_radius(&pair(1e-9, 0.0)),
            RADIUS,
            max_relative = 1e-14
        );
    }
}

/// Neck laws: Coble a^2 = 4 R* u (= 2 R u for equal spheres), geometric a^2 = 2 R* u (= R u),
/// 1e-14 relative; as eta ~ a^4, the Coble relaxation time is 4 times the geometric one
/// (1e-12 relative).
#[test]
fn coble_and_geometric_necks() {
    let u = 1e-8;
    let kin = pair(u, 0.0);
    let coble = law(section7_params());
    let geometric = law(SinteringParams {
        neck_law: NeckLaw::Geometric,
        ..section7_params()
    });
    assert_relative_eq!(
        coble.neck_radius(&kin).powi(2),
        2.0 * RADIUS * u,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        geometric.neck_radius(&kin).powi(2),
        RADIUS * u,
        max_relative = 1e-14
    );
    let tau = |l: &Sintering| {
        l.evaluate(&kin, &mut MaxwellState::default(), &step(1e-3))
            .relaxation_time
    };
    assert_relative_eq!(tau(&coble), 4.0 * tau(&geometric), max_relative = 1e-12);
}

/// time_scale multiplies D_eff (1e-14 relative) and so divides eta and the relaxation time; the
/// driving force does not change (exact).
#[test]
fn time_scale_multiplies_the_diffusivity() {
    let base = law(section7_params());
    let kin = pair(1e-8, 0.0);
    for s in [10.0, 1e6] {
        let scaled = law(SinteringParams {
            time_scale: s,
            ..section7_params()
        });
        assert_relative_eq!(
            scaled.diffusivity(TEMPERATURE),
            s * base.diffusivity(TEMPERATURE),
            max_relative = 1e-14
        );
        let (fb, fs) = (
            base.evaluate(&kin, &mut MaxwellState::default(), &step(1e-3)),
            scaled.evaluate(&kin, &mut MaxwellState::default(), &step(1e-3)),
        );
        assert_relative_eq!(fs.relaxation_time, fb.relaxation_time / s, max_relative = 1e-14);
        assert_eq!(fs.driving, fb.driving);
    }
}

/// Out-of-range inputs give a ParameterError naming the parameter (exact name) and carrying
/// the rejected value (exact, or NaN), and its message contains the name; the boundary values
/// psi = 180 deg and Q = 0 are accepted.
#[test]
fn parameter_errors_name_the_parameter() {
    let p = section7_params();
    let cases: Vec<(SinteringParams, &str, f64)> = vec![
        (
            SinteringParams {
                surface_energy: 0.0,
                ..p
            },
            "surface_energy",
            0.0,
        ),
        (
            SinteringParams {
                surface_energy: -1.0,
                ..p
            },
            "surface_energy",
            -1.0,
        ),
        (
            SinteringParams {
                surface_energy: f64::NAN,
                ..p
            },
            "surface_energy",
            f64::NAN,
        ),
        (
            SinteringParams {
                surface_energy: f64::INFINITY,
                ..p
            },
            "surface_energy",
            f64::INFINITY,
        ),
        (
            SinteringParams {
                dihedral_angle: 0.0,
                ..p
            },
            "dihedral_angle",
            0.0,
        ),
        (
            SinteringParams {
                dihedral_angle: 180.5,
                ..p
            },
            "dihedral_angle",
            180.5,
        ),
        (
            SinteringParams {
                dihedral_angle: f64::NAN,
                ..p
            },
            "dihedral_angle",
            f64::NAN,
        ),
        (
            SinteringParams {
                atomic_volume: 0.0,
                ..p
            },
            "atomic_volume",
            0.0,
        ),
        (
            SinteringParams {
                boundary_diffusion: -1e-14,
                ..p
            },
            "boundary_diffusion",
            -1e-14,
        ),
        (
            SinteringParams {
                activation_energy: -1.0,
                ..p
            },
            "activation_energy",
            -1.0,
        ),
        (SinteringParams { time_scale: 0.0, ..p }, "time_scale", 0.0),
        (
            SinteringParams {
                time_scale: f64::INFINITY,
                ..p
            },
            "time_scale",
            f64::INFINITY,
        ),
        (
            SinteringParams {
                stiffness: Stiffness::Constant(-1.0),
                ..p
            },
            "stiffness",
            -1.0,
        ),
        (
            SinteringParams {
                stiffness: Stiffness::Hertz {
                    youngs_modulus: 200e9,
                    poisson_ratio: 0.5,
                    reference_overlap: 1e-8,
                },
                ..p
            },
            "poisson_ratio",
            0.5,
        ),
        (
            SinteringParams {
                elastic_damping: Damping::Ratio(-0.1),
                ..p
            },
            "damping_ratio",
            -0.1,
        ),
    ];
    for (params, name, value) in cases {
        let err = Sintering::new(params).expect_err(name);
        assert_eq!(err.parameter, name);
        assert!(
            err.value == value || (value.is_nan() && err.value.is_nan()),
            "{name}: value {}",
            err.value
        );
        assert!(err.to_string().contains(name), "message: {err}");
    }
    assert!(
        Sintering::new(SinteringParams {
            dihedral_angle: 180.0,
            ..p
        })
        .is_ok()
    );
    assert!(
        Sintering::new(SinteringParams {
            activation_energy: 0.0,
            ..p
        })
        .is_ok()
    );
}

/// `prepare` only caches the step's constants (D_eff(T), and for a constant stiffness
/// `pi/(8 D_eff k_n)`, `1/dt`, `1/(k_n dt)`): a prepared law gives bit-identical forces and
/// states on the prepared step, and falls back to computing them on any other step, at another
/// temperature or with another `dt` (exact equality), and for a Hertz stiffness.
#[test]
fn prepare_caches_the_diffusivity_without_changing_results() {
    let hertz = SinteringParams {
        stiffness: Stiffness::Hertz {
            youngs_modulus: 1e9,
            poisson_ratio: 0.3,
            reference_overlap: 1e-8,
        },
        ..SinteringParams::default()
    };
    for params in [SinteringParams::default(), hertz] {
        prepared_law_gives_the_same_results(params);
    }
}

fn prepared_law_gives_the_same_results(params: SinteringParams) {
    let plain = Sintering::new(params).unwrap();
    let mut prepared = plain;
    let hot = Step::new(1e-3, 1.0, 1673.0).unwrap();
    prepared.prepare(&hot);
    assert_eq!(plain, prepared, "the cache is not part of the law's value");
    let steps = [
        hot,
        Step::new(1e-3, 1.0, 1573.0).unwrap(),
        Step::new(2e-3, 1.0, 1673.0).unwrap(),
    ];
    for (u, v) in [(1e-9, 1e-9), (1e-8, -1e-10), (4e-7, 0.0), (9e-6, 1e-9)] {
        let kin = Kinematics::new(u, v, 10e-6, 12e-6, 1e-11, 2e-11);
        for step in steps {
            let (mut a, mut b) = (MaxwellState::default(), MaxwellState::default());
            let fa = plain.evaluate(&kin, &mut a, &step);
            let fb = prepared.evaluate(&kin, &mut b, &step);
            assert_eq!(fa, fb);
            assert_eq!(a, b);
        }
    }
}
