//! Cost per contact of the C ABI against the library called directly, in ns.
//!
//! `cargo run --release -p sinterdem-capi --example batch_timing`
//!
//! For the Kelvin-Voigt law of `gran/hooke`'s physics and for the sintering law, 100 000
//! contacts with overlaps and velocities spread over a range: the library's `evaluate` in a
//! plain loop over the same arrays (the floor), `sinterdem_law_evaluate_batch` with the totals
//! only and with every part (`detail`), one `sinterdem_law_evaluate` per contact (every part),
//! one `sinterdem_law_evaluate_force` per contact (the total) and one batch call per contact.
//! Best of 20 sweeps each.

use sinterdem::spec::Law;
use sinterdem::{ContactModel, Kinematics, Step};
use sinterdem_capi::*;
use std::ffi::CString;
use std::hint::black_box;
use std::ptr;
use std::time::Instant;

const N: usize = 100_000;
const SWEEPS: usize = 20;

/// Best time of `SWEEPS` runs of `f`, ns per contact.
fn best(mut f: impl FnMut()) -> f64 {
    (0..SWEEPS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
        * 1e9
        / N as f64
}

/// The library directly: the same arrays, the law's own state type.
fn direct<L: ContactModel>(law: &L, step: &Step, c: &Contacts, force: &mut [f64]) -> f64 {
    let mut states: Vec<L::State> = std::iter::repeat_n(L::State::default(), N).collect();
    best(|| {
        for k in 0..N {
            let kin = Kinematics::new(c.u[k], c.v[k], c.r[k], c.r[k], c.m[k], c.m[k]);
            force[k] = law.evaluate(&kin, &mut states[k], step).total;
        }
        black_box(&force);
    })
}

struct Contacts {
    u: Vec<f64>,
    v: Vec<f64>,
    r: Vec<f64>,
    m: Vec<f64>,
}

fn main() {
    let laws = [
        (
            "kelvin-voigt",
            "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 1e4\ndamping_rate = 2e4\n",
            (1e-3, 1.0472e-5, 1e-6, 0.01, 1e-6),
        ),
        (
            "sintering",
            "[law]\nkind = \"sintering\"\n[law.sintering]\ntime_scale = 1e10\n",
            (1e-5, 2.47e-11, 1e-8, 1e-7, 1e-3),
        ),
    ];
    println!("ns per contact, best of {SWEEPS} sweeps of {N} contacts");
    println!("law           direct   batch  batch+detail  single  single_force  batch_of_one");
    for (name, text, (r, m, u, v, dt)) in laws {
        // Spread over a range, a tenth out of contact.
        let c = Contacts {
            u: (0..N).map(|k| u * ((k % 10) as f64 - 1.0) / 4.0).collect(),
            v: (0..N).map(|k| v * ((k % 7) as f64 - 3.0)).collect(),
            r: vec![r; N],
            m: vec![m; N],
        };
        let text = CString::new(text).unwrap();
        let mut law = ptr::null_mut();
        let mut n = 0;
        // SAFETY: valid pointers throughout; one thread.
        unsafe {
            assert_eq!(sinterdem_law_new(text.as_ptr(), &mut law), Status::Ok);
            assert_eq!(sinterdem_law_state_size(law, &mut n), Status::Ok);
            assert_eq!(sinterdem_law_prepare(law, dt, 0.0, 1673.0), Status::Ok);
        }
        let step = Step::new(dt, 0.0, 1673.0).unwrap();
        let mut force = vec![0.0; N];
        // SAFETY: a live law.
        let handle = unsafe { &*law };
        let t_direct = match *handle.law() {
            Law::KelvinVoigt(l) => direct(&l, &step, &c, &mut force),
            Law::Sintering(mut l) => {
                l.prepare(&step);
                direct(&l, &step, &c, &mut force)
            }
            _ => unreachable!(),
        };
        let mut state = vec![0.0; N * n];
        let mut detail = vec![Force::default(); N];
        let mut batch = |detail: *mut Force| {
            best(|| {
                // SAFETY: arrays of N, states of N * n, one thread.
                let status = unsafe {
                    sinterdem_law_evaluate_batch(
                        law,
                        N,
                        c.u.as_ptr(),
                        c.v.as_ptr(),
                        c.r.as_ptr(),
                        c.r.as_ptr(),
                        c.m.as_ptr(),
                        c.m.as_ptr(),
                        state.as_mut_ptr(),
                        n,
                        force.as_mut_ptr(),
                        detail,
                    )
                };
                assert_eq!(status, Status::Ok);
                black_box(&force);
            })
        };
        let t_batch = batch(ptr::null_mut());
        let t_detail = batch(detail.as_mut_ptr());
        let mut f = Force::default();
        let t_single = best(|| {
            for k in 0..N {
                // SAFETY: a state of n doubles, a valid out pointer.
                let status = unsafe {
                    sinterdem_law_evaluate(
                        law,
                        c.u[k],
                        c.v[k],
                        c.r[k],
                        c.r[k],
                        c.m[k],
                        c.m[k],
                        state[k * n..].as_mut_ptr(),
                        n,
                        &mut f,
                    )
                };
                assert_eq!(status, Status::Ok);
                force[k] = f.total;
            }
            black_box(&force);
        });
        let t_force = best(|| {
            for k in 0..N {
                // SAFETY: a state of n doubles, a valid force pointer.
                let status = unsafe {
                    sinterdem_law_evaluate_force(
                        law,
                        c.u[k],
                        c.v[k],
                        c.r[k],
                        c.r[k],
                        c.m[k],
                        c.m[k],
                        state[k * n..].as_mut_ptr(),
                        n,
                        &mut force[k],
                    )
                };
                assert_eq!(status, Status::Ok);
            }
            black_box(&force);
        });
        let t_one = best(|| {
            for k in 0..N {
                // SAFETY: one contact's arrays and state, a valid force pointer.
                let status = unsafe {
                    sinterdem_law_evaluate_batch(
                        law,
                        1,
                        &c.u[k],
                        &c.v[k],
                        &c.r[k],
                        &c.r[k],
                        &c.m[k],
                        &c.m[k],
                        state[k * n..].as_mut_ptr(),
                        n,
                        &mut force[k],
                        ptr::null_mut(),
                    )
                };
                assert_eq!(status, Status::Ok);
            }
            black_box(&force);
        });
        println!(
            "{name:<12} {t_direct:7.2} {t_batch:7.2} {t_detail:13.2} {t_single:7.2} {t_force:13.2} {t_one:13.2}"
        );
        // SAFETY: a live law.
        unsafe { sinterdem_law_free(law) };
    }
}
