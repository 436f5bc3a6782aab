//! Evaluates one contact law over the contacts of `benches/laws.rs` many times, for counting
//! instructions per evaluation with callgrind (independent of the machine's load).
//!
//! ```sh
//! cargo build --release --example law_instructions
//! for reps in 100 300; do
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/law_instructions sintering/prepared $reps
//! done   # instructions per evaluation: (I(300) - I(100)) / (200 * 1024)
//! ```
//!
//! A third argument `total` evaluates through `ContactModel::evaluate_total` and keeps only
//! the total, as the solver's pair loop without the energy books does.
//!
//! Laws: `kelvin-voigt`, `sintering`, `sintering/prepared`, `blend/prepared` (Kelvin-Voigt into
//! sintering half-way through its ramp), with the parameters and steps of the benchmark.

use sinterdem::material::{Damping, Stiffness};
use sinterdem::reference::illustrative_pair;
use sinterdem::{
    Blend, ContactForce, ContactModel, KelvinVoigt, KelvinVoigtParams, Ramp, Sintering, SinteringParams, Step,
};
use std::hint::black_box;

#[path = "../benches/common/law_contacts.rs"]
mod law_contacts;
use law_contacts::{N, contacts};

/// `reps` passes of `law` over the contacts; returns the sum of the totals. With `total`,
/// through [`ContactModel::evaluate_total`], as the solver's pair loop without the energy
/// books calls it: only the total is kept.
fn run<L: ContactModel>(law: &L, step: &Step, reps: usize, total: bool) -> f64 {
    if total {
        return run_total(law, step, reps);
    }
    let kin = contacts();
    // On the heap, as a solver keeps them (the lint would put them on the stack).
    #[allow(clippy::useless_vec)]
    let (mut states, mut out) = (vec![L::State::default(); N], vec![ContactForce::ZERO; N]);
    let mut sum = 0.0;
    for _ in 0..reps {
        let law = black_box(law);
        let step = black_box(step);
        for ((k, s), o) in kin.iter().zip(states.iter_mut()).zip(out.iter_mut()) {
            *o = law.evaluate(black_box(k), s, step);
        }
        sum += black_box(&out).iter().map(|f| f.total).sum::<f64>();
    }
    sum
}

/// [`run`] through [`ContactModel::evaluate_total`].
fn run_total<L: ContactModel>(law: &L, step: &Step, reps: usize) -> f64 {
    let kin = contacts();
    #[allow(clippy::useless_vec)]
    let (mut states, mut out) = (vec![L::State::default(); N], vec![0.0; N]);
    let mut sum = 0.0;
    for _ in 0..reps {
        let law = black_box(law);
        let step = black_box(step);
        for ((k, s), o) in kin.iter().zip(states.iter_mut()).zip(out.iter_mut()) {
            *o = law.evaluate_total(black_box(k), s, step);
        }
        sum += black_box(&out).iter().sum::<f64>();
    }
    sum
}

fn kelvin_voigt() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::Ratio(0.7),
        no_tension: true,
    })
    .expect("valid Kelvin-Voigt parameters")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "sintering/prepared".into());
    let reps: usize = args
        .next()
        .map_or(100, |s| s.parse().expect("a number of passes"));
    let total = args.next().is_some_and(|s| s == "total");
    let t = illustrative_pair().temperature;
    let sintering = || Sintering::new(SinteringParams::default()).expect("valid parameters");
    let sum = match name.as_str() {
        "kelvin-voigt" => run(
            &kelvin_voigt(),
            &Step::new(1e-9, 0.0, 293.0).unwrap(),
            reps,
            total,
        ),
        "sintering" => run(&sintering(), &Step::new(1e-3, 0.0, t).unwrap(), reps, total),
        "sintering/prepared" => {
            let step = Step::new(1e-3, 0.0, t).unwrap();
            let mut law = sintering();
            law.prepare(&step);
            run(&law, &step, reps, total)
        }
        "blend/prepared" => {
            let step = Step::new(1e-3, 1.0, t).unwrap();
            let ramp = Ramp::Time {
                start: 0.0,
                duration: 2.0,
            };
            let mut law = Blend::new(kelvin_voigt(), sintering(), ramp).expect("valid ramp");
            law.prepare(&step);
            run(&law, &step, reps, total)
        }
        other => {
            eprintln!("unknown law {other}: kelvin-voigt, sintering, sintering/prepared, blend/prepared");
            std::process::exit(2);
        }
    };
    println!("{name}: {reps} passes of {N} contacts (total only: {total}), sum of totals {sum:e}");
}
