//! Cost of one contact evaluation, per law.
//!
//! Every benchmark evaluates a batch of [`N`] distinct contacts (radii, masses, overlaps and
//! velocities varied, states kept in a `Vec` as a solver would) per iteration and reports the
//! time per contact through `Throughput::Elements`. The law value and the step pass through
//! `black_box` so their parameters cannot be constant-folded into the loop (a real code builds
//! them from a config at run time), the kinematics are read through `black_box`, and every
//! returned [`ContactForce`] is stored in an output array that is itself passed to `black_box`,
//! so no part of the decomposition can be optimised away.
//!
//! Groups:
//! - `law`: the full evaluation of each law (Kelvin-Voigt, the four Maxwell schemes, sintering,
//!   the blend of Kelvin-Voigt into sintering half-way through its ramp);
//! - `law_total`: the same loop through `ContactModel::evaluate_total`, keeping only `total`, as
//!   the solver's pair loop without the energy books does, so the parts it does not need are
//!   not computed;
//! - `sintering_parts`: the pieces of the sintering law on their own (neck radius, `D_eff`,
//!   viscosity, the exponential Maxwell update), to see where its time goes.
//!
//! Run with `cargo bench --bench laws`; `cargo test --all-targets` runs each one once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::reference::illustrative_pair;
use sinterdem::{
    Blend, ContactForce, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme,
    Ramp, Sintering, SinteringParams, Step,
};
use std::hint::black_box;

#[path = "common/law_contacts.rs"]
mod law_contacts;
use law_contacts::{N, contacts};

/// Sintering temperature of the model's illustrative pair, K.
fn temperature() -> f64 {
    illustrative_pair().temperature
}

/// Kelvin-Voigt with constant `k_n`, damping ratio 0.7 and the no-tension clip.
fn kelvin_voigt() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::Ratio(0.7),
        no_tension: true,
    })
    .expect("valid Kelvin-Voigt parameters")
}

/// Constant-viscosity Maxwell element with `tau = eta/k_n = 1e-4 s`.
fn maxwell(scheme: MaxwellScheme) -> Maxwell {
    Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1.0e4),
        viscosity: 1.0,
        scheme,
        elastic_damping: Damping::None,
    })
    .expect("valid Maxwell parameters")
}

/// The sintering law with the illustrative parameters of `docs/model.md` and its default (exponential) scheme.
fn sintering() -> Sintering {
    Sintering::new(SinteringParams::default()).expect("valid sintering parameters")
}

/// One timed batch: evaluate every contact and store `keep` of each result (the whole
/// [`ContactForce`], or only its total).
#[inline(always)]
fn batch<L: ContactModel, O>(
    law: &L,
    kin: &[Kinematics],
    states: &mut [L::State],
    step: &Step,
    out: &mut [O],
    keep: impl Fn(ContactForce) -> O,
) {
    let law = black_box(law);
    let step = black_box(step);
    for ((k, s), o) in kin.iter().zip(states.iter_mut()).zip(out.iter_mut()) {
        *o = keep(law.evaluate(black_box(k), s, step));
    }
    black_box(out);
}

/// [`batch`] through [`ContactModel::evaluate_total`], keeping the totals only: what the
/// solver's pair loop without the energy books calls.
#[inline(always)]
fn batch_total<L: ContactModel>(
    law: &L,
    kin: &[Kinematics],
    states: &mut [L::State],
    step: &Step,
    out: &mut [f64],
) {
    let law = black_box(law);
    let step = black_box(step);
    for ((k, s), o) in kin.iter().zip(states.iter_mut()).zip(out.iter_mut()) {
        *o = law.evaluate_total(black_box(k), s, step);
    }
    black_box(out);
}

/// Benchmarks `law` in both groups. The states are first advanced once, so a [`Blend`] is past
/// its activation and every Maxwell state carries a force; they then keep evolving from
/// iteration to iteration (bounded: constant velocity drives `F_M` towards `eta v`, never to a
/// subnormal).
fn bench_law<L: ContactModel>(c: &mut Criterion, name: &str, law: &L, step: &Step) {
    let kin = contacts();
    let mut states = vec![L::State::default(); N];
    let mut out = vec![ContactForce::ZERO; N];
    batch(law, &kin, &mut states, step, &mut out, |f| f);
    assert!(
        out.iter().all(|f| f.total.is_finite()),
        "{name}: non-finite force"
    );

    let mut g = c.benchmark_group("law");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(name, |b| {
        b.iter(|| batch(law, &kin, &mut states, step, &mut out, |f| f))
    });
    g.finish();

    let mut totals = vec![0.0; N];
    let mut g = c.benchmark_group("law_total");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(name, |b| {
        b.iter(|| batch_total(law, &kin, &mut states, step, &mut totals))
    });
    g.finish();
}

fn laws(c: &mut Criterion) {
    // Compaction: the elastic step of these particles is ~1e-8 s.
    let compaction_step = Step::new(1e-9, 0.0, 293.0).expect("valid step");
    bench_law(c, "kelvin-voigt", &kelvin_voigt(), &compaction_step);

    // dt/tau = 0.1: every scheme is stable, so the states stay bounded.
    let maxwell_step = Step::new(1e-5, 0.0, 293.0).expect("valid step");
    for scheme in MaxwellScheme::ALL {
        bench_law(
            c,
            &format!("maxwell/{}", scheme.name()),
            &maxwell(scheme),
            &maxwell_step,
        );
    }

    let sintering_step = Step::new(1e-3, 0.0, temperature()).expect("valid step");
    bench_law(c, "sintering", &sintering(), &sintering_step);
    // As a solver calls it: `prepare` once per step caches the Arrhenius D_eff(T).
    let mut prepared = sintering();
    prepared.prepare(&sintering_step);
    bench_law(c, "sintering/prepared", &prepared, &sintering_step);

    // Kelvin-Voigt into sintering, ramp over t in [0, 2] s, evaluated at t = 1 s (w = 1/2):
    // both laws are evaluated and mixed on every contact.
    let blend = Blend::new(
        kelvin_voigt(),
        sintering(),
        Ramp::Time {
            start: 0.0,
            duration: 2.0,
        },
    )
    .expect("valid ramp");
    let blend_step = Step::new(1e-3, 1.0, temperature()).expect("valid step");
    bench_law(c, "blend/kv-sintering", &blend, &blend_step);
    let mut prepared = blend;
    prepared.prepare(&blend_step);
    bench_law(c, "blend/kv-sintering/prepared", &prepared, &blend_step);
}

/// The pieces of the sintering law, each over the same batch of contacts.
fn sintering_parts(c: &mut Criterion) {
    let law = sintering();
    let kin = contacts();
    let mut out = vec![0.0; N];
    let mut g = c.benchmark_group("sintering_parts");
    g.throughput(Throughput::Elements(N as u64));

    let mut part = |name: &str, f: &dyn Fn(&Sintering, &Kinematics) -> f64| {
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                let law = black_box(&law);
                for (k, o) in kin.iter().zip(out.iter_mut()) {
                    *o = f(law, black_box(k));
                }
                black_box(&mut out);
            })
        });
    };
    // sqrt: a = sqrt(kappa u).
    part("neck-radius", &|l, k| l.neck_radius(k));
    // exp and two divisions: D_eff = prefactor exp(-Q/(R_g T))/T (T varied slightly per contact
    // so it cannot be hoisted).
    part("diffusivity", &|l, k| {
        l.diffusivity(temperature() + k.overlap * 1e6)
    });
    // The driving force: a multiply-add once the neck is known.
    part("driving-force", &|l, k| {
        let a = l.neck_radius(k);
        l.driving_force(a, l.sintering_radius(k))
    });
    // sqrt, exp and three divisions: eta = pi a^4 / (8 D_eff).
    part("viscosity", &|l, k| {
        l.viscosity(l.neck_radius(k), temperature() + k.overlap * 1e6)
    });
    // The exponential Maxwell update on its own: one division for r, exp and expm1, one
    // division for phi.
    part("exponential-advance", &|_, k| {
        MaxwellScheme::Exponential.advance(1e-4, k.normal_velocity, 1e4, k.overlap * 1e9, 1e-3)
    });
    g.finish();
}

criterion_group!(benches, laws, sintering_parts);
criterion_main!(benches);
