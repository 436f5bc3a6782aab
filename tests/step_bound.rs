//! The packing bound of the automatic step: the Gershgorin bound on the highest frequency of a
//! packing against the exact spectrum (a dense eigen solver on small packings: a periodic
//! chain and an FCC cell, whose closed forms are `4 k/m` and `8 k/m`, and random packings),
//! the integrators' conditions on one mode against the spectral radius of their
//! amplification matrices (including a Maxwell branch with an elastic-rate dashpot under
//! predicted Verlet), and the solver at 0.8 of the bound (stable) and well above it (the
//! instability naming contact, law and the bound as the stable step).

#[path = "common/lattice.rs"]
mod lattice;

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::solver::{Particles, Solver, SolverError, SolverParams, TimeStep};
use sinterdem::stability::{
    PackingContact, gershgorin_rates, linear_system_critical_step, oscillator_critical_step, power_rates,
};
use sinterdem::{
    ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Step,
};

// ------------------------------------------------------------------------------------------
// A dense symmetric eigen solver (cyclic Jacobi), for exact spectra of small packings
// ------------------------------------------------------------------------------------------

/// Eigenvalues of the symmetric `n x n` matrix `a` (row-major) by cyclic Jacobi rotations,
/// to round-off (off-diagonal norm below 1e-14 of the Frobenius norm).
fn symmetric_eigenvalues(mut a: Vec<f64>, n: usize) -> Vec<f64> {
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum::<f64>()
            .sqrt();
        if off <= 1e-14 * norm {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..n).map(|i| a[i * n + i]).collect()
}

/// The largest eigenvalues of `M^-1/2 K M^-1/2` and `M^-1/2 C M^-1/2` of the packing (3
/// degrees of freedom per particle), from the dense matrices.
fn exact_rates(contacts: &[PackingContact], inv_mass: &[f64]) -> (f64, f64) {
    let n = 3 * inv_mass.len();
    let assemble = |coef: &dyn Fn(&PackingContact) -> f64| {
        let mut a = vec![0.0; n * n];
        for c in contacts {
            let nn = c.normal;
            let mut add = |p: usize, q: usize, sign: f64| {
                let w = (inv_mass[p] * inv_mass[q]).sqrt() * sign * coef(c);
                for (r, nr) in nn.to_array().into_iter().enumerate() {
                    for (s, ns) in nn.to_array().into_iter().enumerate() {
                        a[(3 * p + r) * n + 3 * q + s] += w * nr * ns;
                    }
                }
            };
            let (i, j) = (c.i as usize, c.j as usize);
            add(i, i, 1.0);
            if c.j != PackingContact::WALL {
                add(j, j, 1.0);
                add(i, j, -1.0);
                add(j, i, -1.0);
            }
        }
        a
    };
    let top = |a| {
        symmetric_eigenvalues(a, n)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    };
    (top(assemble(&|c| c.stiffness)), top(assemble(&|c| c.damping)))
}

/// The contacts of touching spheres of radius `r` at `x` in the periodic cube of edge `l`
/// (every pair closer than `reach`), stiffness `k`, dashpot `c`.
fn touching(x: &[DVec3], l: f64, reach: f64, k: f64, c: f64) -> Vec<PackingContact> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let mut d = x[j] - x[i];
            d -= (d / l).round() * l;
            if d.length() < reach {
                out.push(PackingContact {
                    i: i as u32,
                    j: j as u32,
                    normal: d.normalize(),
                    stiffness: k,
                    damping: c,
                });
            }
        }
    }
    out
}

/// A pseudo-random start vector for the power iterations.
fn start(n: usize) -> Vec<DVec3> {
    let mut rng = SplitMix64::new(99);
    (0..n).map(|_| rng.vector()).collect()
}

#[test]
fn periodic_chain_bound_is_exact() {
    // 16 masses of 2 kg on a ring of springs of 50 N/m: omega_max^2 = 4 k/m (16 even).
    let (n, k, m) = (16usize, 50.0, 2.0);
    let contacts: Vec<PackingContact> = (0..n)
        .map(|i| PackingContact {
            i: i as u32,
            j: ((i + 1) % n) as u32,
            normal: DVec3::X,
            stiffness: k,
            damping: 0.1 * k,
        })
        .collect();
    let w = vec![1.0 / m; n];
    let bound = gershgorin_rates(&contacts, &w);
    let (exact_k, exact_c) = exact_rates(&contacts, &w);
    assert!((exact_k - 4.0 * k / m).abs() < 1e-12 * k / m, "dense {exact_k}");
    assert!(
        (bound.stiffness - 4.0 * k / m).abs() < 1e-12 * k / m,
        "bound {}",
        bound.stiffness
    );
    assert!((bound.damping - exact_c).abs() < 1e-12 * exact_c);
}

#[test]
fn fcc_cell_bound_holds_and_is_one_and_a_half_times_the_closed_form() {
    // 2x2x2 conventional cells (32 spheres), periodic: the zone-boundary point X = 2 pi/a
    // (1, 0, 0) is a mode of the cell, omega^2 = 8 k/m there, the top of the spectrum.
    let a = 1.0;
    let x = lattice::face_centred([2, 2, 2], a, 0.0, 0.0, 1);
    let (k, m) = (3.0, 0.5);
    let contacts = touching(&x, 2.0 * a, 0.75 * a, k, 0.0);
    assert_eq!(contacts.len(), 32 * 12 / 2);
    let w = vec![1.0 / m; x.len()];
    let (exact, _) = exact_rates(&contacts, &w);
    assert!(
        (exact - 8.0 * k / m).abs() < 1e-10 * k / m,
        "dense {exact}, closed form {}",
        8.0 * k / m
    );
    let bound = gershgorin_rates(&contacts, &w);
    // 2 k/m for the pair, and through each end the 11 other contacts: |cos| = 1/2 (8), 0 (2), 1 (1).
    assert!(
        (bound.stiffness - 12.0 * k / m).abs() < 1e-12 * k / m,
        "bound {}",
        bound.stiffness
    );
    let (estimate, _) = power_rates(&contacts, &w, &start(x.len()), 24);
    assert!(
        estimate <= exact * (1.0 + 1e-12) && estimate > 0.95 * exact,
        "estimate {estimate} vs {exact}"
    );
}

#[test]
fn bound_holds_on_random_polydisperse_packings_with_walls() {
    let mut rng = SplitMix64::new(7);
    for trial in 0..6 {
        // 40 spheres of radii in [0.8, 1.2] jittered on a simple-cubic lattice of spacing 1.9:
        // about 4 contacts each, stiffness and dashpot per contact random, two walls.
        let l = 4.0 * 1.9;
        let x = lattice::simple_cubic([4, 4, 4], 1.9, 0.25, 11 + trial);
        let x = &x[..40];
        let radius: Vec<f64> = (0..x.len()).map(|_| 0.8 + 0.4 * rng.uniform()).collect();
        let w: Vec<f64> = radius
            .iter()
            .map(|r| 1.0 / (r * r * r) * (0.5 + rng.uniform()))
            .collect();
        let mut contacts = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let mut d = x[j] - x[i];
                d -= (d / l).round() * l;
                if d.length() < radius[i] + radius[j] {
                    contacts.push(PackingContact {
                        i: i as u32,
                        j: j as u32,
                        normal: d.normalize(),
                        stiffness: 1.0 + 9.0 * rng.uniform(),
                        damping: rng.uniform(),
                    });
                }
            }
        }
        for q in [0u32, 5, 9] {
            contacts.push(PackingContact {
                i: q,
                j: PackingContact::WALL,
                normal: DVec3::Z,
                stiffness: 5.0,
                damping: 0.3,
            });
        }
        assert!(contacts.len() > 30, "{} contacts", contacts.len());
        let bound = gershgorin_rates(&contacts, &w);
        let (exact_k, exact_c) = exact_rates(&contacts, &w);
        assert!(
            bound.stiffness >= exact_k * (1.0 - 1e-12),
            "trial {trial}: {} < {exact_k}",
            bound.stiffness
        );
        assert!(
            bound.damping >= exact_c * (1.0 - 1e-12),
            "trial {trial}: {} < {exact_c}",
            bound.damping
        );
        // Not uselessly loose: within a factor 2.5 of the top of the spectrum.
        assert!(
            bound.stiffness < 2.5 * exact_k,
            "trial {trial}: {} vs {exact_k}",
            bound.stiffness
        );
        // The power estimates: from below, and close.
        let (k, c) = power_rates(&contacts, &w, &start(x.len()), 24);
        assert!(
            k <= exact_k * (1.0 + 1e-12) && k > 0.85 * exact_k,
            "trial {trial}: {k} vs {exact_k}"
        );
        assert!(
            c <= exact_c * (1.0 + 1e-12) && c > 0.85 * exact_c,
            "trial {trial}: {c} vs {exact_c}"
        );
    }
}

#[test]
fn gershgorin_edge_cases() {
    // No contacts: no rate, no stiffest contact, an infinite step.
    let none = gershgorin_rates(&[], &[1.0]);
    assert_eq!(
        (none.stiffness, none.damping, none.stiffest),
        (0.0, 0.0, usize::MAX)
    );
    assert_eq!(
        linear_system_critical_step(Integrator::PredictedVerlet, true, 0.0, 0.0),
        f64::INFINITY
    );
    // A wall contact: k/m; a fixed particle (inverse mass 0) adds nothing.
    let c = PackingContact {
        i: 0,
        j: PackingContact::WALL,
        normal: DVec3::Y,
        stiffness: 8.0,
        damping: 0.0,
    };
    assert_eq!(gershgorin_rates(&[c], &[0.5]).stiffness, 4.0);
    let pair = PackingContact {
        i: 0,
        j: 1,
        normal: DVec3::Y,
        stiffness: 8.0,
        damping: 0.0,
    };
    assert_eq!(gershgorin_rates(&[pair], &[0.5, 0.0]).stiffness, 4.0);
    // A particle index beyond the masses is ignored, not a panic.
    let stray = PackingContact {
        i: 0,
        j: 7,
        normal: DVec3::Y,
        stiffness: 8.0,
        damping: 0.0,
    };
    assert_eq!(gershgorin_rates(&[stray], &[0.5]).stiffness, 4.0);
    // NaN or negative rates count as none rather than giving a NaN step.
    for bad in [f64::NAN, -1.0] {
        let dt = linear_system_critical_step(Integrator::VelocityVerlet, false, 4.0, bad);
        assert_eq!(dt, 1.0);
        let dt = linear_system_critical_step(Integrator::VelocityVerlet, false, bad, 0.0);
        assert_eq!(dt, f64::INFINITY);
    }
}

// ------------------------------------------------------------------------------------------
// One mode under each integrator: the conditions against bounded / divergent runs
// ------------------------------------------------------------------------------------------

/// Runs one unit mass on a Maxwell contact (stiffness 1, elastic-rate dashpot ratio `xi`,
/// relaxation time `1e12` s: a rate-form spring) for 4000 steps of `dt`; the largest state
/// seen over the starting one.
fn maxwell_mode_growth(integrator: Integrator, xi: f64, dt: f64) -> f64 {
    let law = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1.0),
        viscosity: 1e12,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::Ratio(xi),
    })
    .expect("valid Maxwell parameters");
    let (mut x, mut v, mut f, mut vf) = ([0.0], [1.0], [0.0], [1.0]);
    let mut state = MaxwellState::default();
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    let mut peak: f64 = 0.0;
    for _ in 0..4000 {
        integrator.begin_step(dt, &mut x, &mut v, &f, &[1.0], &mut vf);
        let kin = Kinematics {
            overlap: 1.0,
            normal_velocity: vf[0],
            effective_radius: 1.0,
            effective_mass: 1.0,
            min_radius: 1.0,
        };
        let force = law.evaluate(&kin, &mut state, &step).total;
        f = [-force];
        integrator.end_step(dt, &mut v, &f, &[1.0]);
        let size = force.abs() + v[0].abs();
        if !size.is_finite() {
            return f64::INFINITY;
        }
        peak = peak.max(size);
    }
    peak
}

#[test]
fn rate_spring_with_elastic_dashpot_limits_bracket_the_blow_up() {
    for integrator in Integrator::ALL {
        for xi in [0.0, 0.2, 0.7] {
            // kappa = omega^2 = 1, gamma = 2 xi omega.
            let dt = linear_system_critical_step(integrator, true, 1.0, 2.0 * xi);
            let below = maxwell_mode_growth(integrator, xi, 0.98 * dt);
            let above = maxwell_mode_growth(integrator, xi, 1.02 * dt);
            assert!(below < 10.0, "{integrator:?} xi {xi}: {below} at 0.98 of {dt}");
            assert!(above > 1e3, "{integrator:?} xi {xi}: {above} at 1.02 of {dt}");
        }
    }
}

#[test]
fn position_spring_condition_is_the_two_body_limit() {
    for integrator in Integrator::ALL {
        for (k, c, m) in [(1.0, 0.0, 1.0), (1e4, 0.3, 5e-6), (2.0, 3.0, 0.5)] {
            let two_body = oscillator_critical_step(integrator, k, c, m);
            let system = linear_system_critical_step(integrator, false, k / m, c / m);
            assert!(
                (system / two_body - 1.0).abs() < 1e-12,
                "{integrator:?} {k} {c} {m}"
            );
        }
    }
}

// ------------------------------------------------------------------------------------------
// The solver on a compressed FCC packing
// ------------------------------------------------------------------------------------------

/// A periodic FCC packing of `cells^3` conventional cells of spheres of radius 0.5 mm pressed
/// 0.1 % into one another, small random velocities, Kelvin-Voigt contacts (1e4 N/m, damping
/// ratio `xi`, tension allowed so that the contacts stay linear).
fn fcc_solver(
    integrator: Integrator,
    xi: f64,
    time_step: TimeStep,
) -> Result<Solver<KelvinVoigt>, SolverError> {
    let r = 0.5e-3;
    let a = 2.0 * r * 0.999 * 2f64.sqrt();
    let cells = 3;
    let x = lattice::face_centred([cells; 3], a, 0.0, 0.0, 1);
    let mut rng = SplitMix64::new(5);
    let v: Vec<DVec3> = x.iter().map(|_| rng.vector() * 1e-4).collect();
    let n = x.len();
    let particles = Particles::new(x, v, vec![r; n], 2500.0, 1.0)?;
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(cells as f64 * a), [true; 3])?;
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1e4),
        damping: Damping::Ratio(xi),
        no_tension: false,
    })?;
    let mut params = SolverParams::default();
    params.integrator = integrator;
    params.time_step = time_step;
    params.skin = 0.1 * r;
    params.energy_drift_limit = None;
    Solver::new(law, particles, domain, vec![], params)
}

#[test]
fn solver_bound_is_the_fcc_gershgorin_bound() {
    let s = fcc_solver(
        Integrator::VelocityVerlet,
        0.0,
        TimeStep::Auto {
            safety: 0.8,
            max: 1.0,
        },
    )
    .expect("solver");
    let b = *s.packing_bound();
    let m = s.particles().mass[0];
    assert_eq!(b.contacts, 108 * 6);
    assert!(
        (b.rates.stiffness / (12.0 * 1e4 / m) - 1.0).abs() < 1e-9,
        "{:?}",
        b
    );
    assert!(!b.rate_spring);
    // The power estimate: below the exact 8 k/m of the lattice, within 5 %.
    let exact = 8.0 * 1e4 / m;
    assert!(
        b.estimate.0 <= exact * (1.0 + 1e-12) && b.estimate.0 > 0.95 * exact,
        "{:?}",
        b
    );
    // 2/sqrt(kappa) for an undamped packing; the step is 0.8 of it.
    let dt = 2.0 / b.estimate.0.sqrt();
    assert!((b.dt / dt - 1.0).abs() < 1e-12);
    assert!(
        (s.dt() / (0.8 * dt) - 1.0).abs() < 1e-9,
        "{} vs {}",
        s.dt(),
        0.8 * dt
    );
}

/// Steps `n` times; the largest kinetic energy seen over that after the first step. A
/// stable run stays of order 1 (the perturbation's energy, exchanged with the springs); an
/// unstable mode grows by orders of magnitude until the contacts it shakes open (which
/// bounds it without an error: the packing is then rattling, not compressed).
fn growth(s: &mut Solver<KelvinVoigt>, n: usize) -> Result<f64, SolverError> {
    s.step()?;
    let first = s.energy().kinetic;
    let mut peak: f64 = 0.0;
    for _ in 1..n {
        s.step()?;
        peak = peak.max(s.energy().kinetic);
    }
    Ok(peak / first)
}

#[test]
fn fcc_packing_is_stable_at_0_8_of_the_bound_and_not_at_1_1() {
    for integrator in Integrator::ALL {
        for xi in [0.0, 0.2, 0.5] {
            let mut s = fcc_solver(
                integrator,
                xi,
                TimeStep::Auto {
                    safety: 0.8,
                    max: 1.0,
                },
            )
            .expect("solver");
            let g = growth(&mut s, 3000).expect("stable at 0.8 of the bound");
            assert!(
                g < 10.0,
                "{integrator:?} xi {xi}: kinetic energy grew {g}x at 0.8"
            );
            // The estimate is within a few per cent below the exact top of the spectrum
            // (8 k/m): at 1.1 of its step the top mode grows (by some 1e8 here, until the
            // contacts it shakes open).
            let bound = s.packing_bound().dt;
            let mut s = fcc_solver(integrator, xi, TimeStep::Fixed(1.1 * bound)).expect("solver");
            match growth(&mut s, 3000) {
                Ok(g) => assert!(g > 1e3, "{integrator:?} xi {xi}: only {g}x at 1.1"),
                Err(SolverError::Unstable(_)) => {}
                Err(e) => panic!("{integrator:?} xi {xi}: {e}"),
            }
        }
    }
}

#[test]
fn blow_up_names_contact_law_and_the_packing_step() {
    for integrator in Integrator::ALL {
        for xi in [0.0, 0.5] {
            let s = fcc_solver(
                integrator,
                xi,
                TimeStep::Auto {
                    safety: 0.8,
                    max: 1.0,
                },
            )
            .expect("solver");
            let auto = s.packing_bound().dt;
            let mut s = fcc_solver(integrator, xi, TimeStep::Fixed(3.0 * auto)).expect("solver");
            // A fixed step asked right after the start gives the bound of the start.
            let bound = s.packing_bound().dt;
            assert!((bound / auto - 1.0).abs() < 1e-12);
            let err = match growth(&mut s, 3000) {
                Ok(g) => panic!("{integrator:?} xi {xi}: no error at 3 times the bound ({g}x)"),
                Err(e) => e,
            };
            let SolverError::Unstable(i) = &err else {
                panic!("{integrator:?} xi {xi}: {err}");
            };
            assert_eq!(i.law, "kelvin-voigt");
            assert_eq!(i.wall, None);
            assert_eq!(i.suggested_step(), Some(i.stable_dt));
            // The stable step it names is the packing's (the two-body limit is larger).
            assert!(
                (i.stable_dt / bound - 1.0).abs() < 1e-12,
                "{integrator:?} xi {xi}: {} vs {bound}",
                i.stable_dt
            );
            let text = err.to_string();
            assert!(
                text.contains(&format!("contact {} (kelvin-voigt)", i.contact)),
                "{text}"
            );
            assert!(
                text.contains(&format!("a stable time step for it is {bound:.6e} s")),
                "{text}"
            );
        }
    }
}

#[test]
fn automatic_step_out_of_range_is_refused() {
    for safety in [0.0, 1.5, f64::NAN] {
        let err = fcc_solver(
            Integrator::PredictedVerlet,
            0.0,
            TimeStep::Auto { safety, max: 1.0 },
        )
        .expect_err("refused");
        assert!(err.to_string().contains("safety"), "{err}");
    }
}

#[test]
fn law_name_in_use() {
    // The law name the instability test expects.
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).expect("law");
    assert_eq!(law.name(), "kelvin-voigt");
}
