//! The C ABI called as C calls it: the same forces, bit for bit, as the library called directly
//! for every law kind; the schema's errors with the schema's messages; NULL pointers, short
//! states and bad inputs refused with a status and a message.

use sinterdem::integrate::Integrator;
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::spec::{Law, LawSpec, LawVisitor};
use sinterdem::stability::contact_critical_step;
use sinterdem::{ContactForce, ContactModel, Kinematics, Step};
use sinterdem_capi::*;
use std::ffi::{CStr, CString};
use std::ptr;

/// Radius (m) and mass (kg) of the spheres.
const R: f64 = 1e-5;
const M: f64 = 2.47e-11;
const DT: f64 = 1e-3;
const STEPS: usize = 500;

/// Every kind, with a dashpot each (the blend switches at 0.2 s, within the history).
const KINDS: [&str; 4] = [
    "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 2e4\ndamping_rate = 3e4\n",
    "[law]\nkind = \"maxwell\"\n[law.maxwell]\nstiffness = 3e4\nviscosity = 40.0\n\
     scheme = \"backward-euler\"\nelastic_damping_rate = 1e4\n",
    "[law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = 3e4\nelastic_damping_ratio = 0.2\n\
     time_scale = 1e10\n[process]\ntemperature = [[0.0, 1273.0], [0.4, 1673.0]]\n",
    "[law]\nkind = \"blend\"\n[law.kelvin_voigt]\ndamping_ratio = 0.3\n\
     [law.sintering]\ntime_scale = 1e10\nscheme = \"trapezoidal\"\n\
     [law.blend]\nstart = 0.2\nwidth = 0.1\n[process]\ntemperature = 1673.0\n",
];

/// The law of a law file as the library's schema reads it.
fn spec_law(text: &str) -> Result<Law, String> {
    // A scene's `[law]`, as tests/spec.rs reads it; `[process]` is not under test here.
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        law: LawSpec,
        #[serde(rename = "process")]
        _process: Option<toml::Value>,
    }
    let file: File = toml::from_str(text).map_err(|e| e.to_string())?;
    file.law.build().map_err(|e| e.to_string())
}

/// The loading history: `(time, overlap, velocity, radius_j, mass_j)` at step `n`, up to
/// 50 nm by 0.25 s and back to 10 nm; contact `c` of a batch has its own radius.
fn kinematics(n: usize, c: usize) -> (f64, f64, f64, f64, f64) {
    let t = n as f64 * DT;
    let scale = 1.0 + 0.25 * c as f64;
    let (u, v) = if t <= 0.25 {
        (2e-7 * t, 2e-7)
    } else {
        (5e-8 - 1.6e-7 * (t - 0.25), -1.6e-7)
    };
    let (rj, mj) = if c == 3 {
        (f64::INFINITY, f64::INFINITY) // a wall
    } else {
        (R * scale, M * scale.powi(3))
    };
    (t, u * scale, v * scale, rj, mj)
}

/// The temperature of the law files at `t`, from the library's schedule.
fn temperature(text: &str, t: f64) -> f64 {
    let spec: ScheduleSpec = if text.contains("[[0.0, 1273.0]") {
        vec![(0.0, 1273.0), (0.4, 1673.0)].into()
    } else if text.contains("temperature = 1673.0") {
        1673.0.into()
    } else {
        return DEFAULT_TEMPERATURE;
    };
    Schedule::temperature(spec).unwrap().value(t)
}

/// What the library itself gives for contact `c` along the history.
struct Direct<'a> {
    text: &'a str,
    contact: usize,
}

impl LawVisitor for Direct<'_> {
    type Output = Vec<Force>;
    fn visit<L: ContactModel>(self, mut law: L) -> Vec<Force> {
        let mut state = L::State::default();
        (1..=STEPS)
            .map(|n| {
                let (t, u, v, rj, mj) = kinematics(n, self.contact);
                let step = Step::new(DT, t, temperature(self.text, t)).unwrap();
                law.prepare(&step);
                let kin = Kinematics::new(u, v, R, rj, M, mj);
                let f: ContactForce = law.evaluate(&kin, &mut state, &step);
                Force {
                    total: f.total,
                    elastic: f.elastic,
                    viscous: f.viscous,
                    damping: f.damping,
                    driving: f.driving,
                    stiffness: f.stiffness,
                    damping_coefficient: f.damping_coefficient,
                    relaxation_time: f.relaxation_time,
                    critical_step: contact_critical_step(&law, Integrator::VelocityVerlet, &kin, &f),
                    neck_radius: law.neck_radius(&kin, &state),
                    viscous_displacement: law.viscous_displacement(&state),
                    stored_energy: law.stored_energy(&kin, &state, &f),
                    dissipation: f.dissipation,
                    dissipated_work: f.dissipated_work,
                }
            })
            .collect()
    }
}

/// The fields of a force as bits, for exact comparison (NaN-safe, -0 distinct).
fn bits(f: &Force) -> [u64; 14] {
    [
        f.total,
        f.elastic,
        f.viscous,
        f.damping,
        f.driving,
        f.stiffness,
        f.damping_coefficient,
        f.relaxation_time,
        f.critical_step,
        f.neck_radius,
        f.viscous_displacement,
        f.stored_energy,
        f.dissipation,
        f.dissipated_work,
    ]
    .map(f64::to_bits)
}

fn last_error() -> String {
    // SAFETY: never NULL, NUL-terminated.
    unsafe { CStr::from_ptr(sinterdem_last_error()) }
        .to_str()
        .unwrap()
        .to_owned()
}

/// A law from `text`, or the status and message.
fn new_law(text: &str) -> Result<*mut Handle, (Status, String)> {
    let text = CString::new(text).unwrap();
    let mut law = ptr::null_mut();
    // SAFETY: valid string and out pointer.
    match unsafe { sinterdem_law_new(text.as_ptr(), &mut law) } {
        Status::Ok => {
            assert!(!law.is_null());
            Ok(law)
        }
        status => {
            assert!(law.is_null());
            Err((status, last_error()))
        }
    }
}

fn state_size(law: *const Handle) -> usize {
    let mut n = usize::MAX;
    // SAFETY: a live law, a valid out pointer.
    assert_eq!(unsafe { sinterdem_law_state_size(law, &mut n) }, Status::Ok);
    n
}

#[test]
fn every_kind_gives_the_library_forces_bit_for_bit() {
    for text in KINDS {
        let law = new_law(text).unwrap();
        let n = state_size(law);
        let direct: Vec<Force> = spec_law(text).unwrap().visit(Direct { text, contact: 0 });
        let mut state = vec![0.0; n];
        // The same history through the total-only call.
        let mut state_total = vec![0.0; n];
        for (k, expected) in direct.iter().enumerate() {
            let (t, u, v, rj, mj) = kinematics(k + 1, 0);
            let mut f = Force::default();
            let mut total = f64::NAN;
            // SAFETY: a live law used by this thread only; states of n doubles; outs valid.
            unsafe {
                assert_eq!(sinterdem_law_prepare_scheduled(law, DT, t), Status::Ok);
                let status = sinterdem_law_evaluate(law, u, v, R, rj, M, mj, state.as_mut_ptr(), n, &mut f);
                assert_eq!(status, Status::Ok, "{}", last_error());
                let p = state_total.as_mut_ptr();
                let status = sinterdem_law_evaluate_force(law, u, v, R, rj, M, mj, p, n, &mut total);
                assert_eq!(status, Status::Ok, "{}", last_error());
            }
            assert_eq!(
                bits(&f),
                bits(expected),
                "{text}\nstep {}: {f:?} != {expected:?}",
                k + 1
            );
            assert_eq!(total.to_bits(), expected.total.to_bits(), "{text} step {}", k + 1);
        }
        assert_eq!(state, state_total);
        assert!(direct.iter().all(|f| f.total.is_finite()), "{text}");
        // The history means something: a force, and for the Maxwell kinds a state.
        assert!(direct.iter().any(|f| f.total.abs() > 1e-9), "{text}");
        assert_eq!(n > 0, state.iter().any(|&s| s != 0.0), "{text}");
        // SAFETY: a live law.
        unsafe { sinterdem_law_free(law) };
    }
}

#[test]
fn a_batch_gives_the_single_contact_forces_with_room_in_the_stride() {
    const COUNT: usize = 4;
    for text in KINDS {
        let law = new_law(text).unwrap();
        let n = state_size(law);
        let stride = n + 2;
        let direct: Vec<Vec<Force>> = (0..COUNT)
            .map(|c| spec_law(text).unwrap().visit(Direct { text, contact: c }))
            .collect();
        // The host's own doubles after each state stay untouched.
        let mut state = vec![7.0; COUNT * stride];
        for c in 0..COUNT {
            state[c * stride..c * stride + n].fill(0.0);
        }
        for step in 1..=STEPS {
            let k: Vec<_> = (0..COUNT).map(|c| kinematics(step, c)).collect();
            let column = |f: fn(&(f64, f64, f64, f64, f64)) -> f64| k.iter().map(f).collect::<Vec<_>>();
            let (u, v, rj, mj) = (column(|k| k.1), column(|k| k.2), column(|k| k.3), column(|k| k.4));
            let (ri, mi) = ([R; COUNT], [M; COUNT]);
            let mut force = [f64::NAN; COUNT];
            let mut detail = [Force::default(); COUNT];
            // SAFETY: arrays of COUNT, a state of (COUNT - 1) stride + n doubles.
            unsafe {
                assert_eq!(sinterdem_law_prepare_scheduled(law, DT, k[0].0), Status::Ok);
                let status = sinterdem_law_evaluate_batch(
                    law,
                    COUNT,
                    u.as_ptr(),
                    v.as_ptr(),
                    ri.as_ptr(),
                    rj.as_ptr(),
                    mi.as_ptr(),
                    mj.as_ptr(),
                    state.as_mut_ptr(),
                    stride,
                    force.as_mut_ptr(),
                    // Every other step without the detail.
                    if step % 2 == 0 {
                        detail.as_mut_ptr()
                    } else {
                        ptr::null_mut()
                    },
                );
                assert_eq!(status, Status::Ok, "{}", last_error());
            }
            for c in 0..COUNT {
                let expected = &direct[c][step - 1];
                assert_eq!(
                    force[c].to_bits(),
                    expected.total.to_bits(),
                    "{text} contact {c} step {step}"
                );
                if step % 2 == 0 {
                    assert_eq!(bits(&detail[c]), bits(expected), "{text} contact {c} step {step}");
                }
            }
        }
        for c in 0..COUNT {
            assert_eq!(state[c * stride + n..(c + 1) * stride], [7.0, 7.0], "{text}");
        }
        // SAFETY: a live law.
        unsafe { sinterdem_law_free(law) };
    }
}

#[test]
fn activate_carries_the_given_force() {
    let law = new_law(KINDS[2]).unwrap();
    let mut state = [0.0; 2];
    let mut f = Force::default();
    // SAFETY: a live law, a state of 2 doubles, a valid out pointer.
    unsafe {
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 1673.0), Status::Ok);
        let status = sinterdem_law_activate(law, 2e-8, 0.0, R, R, M, M, 1e-4, state.as_mut_ptr(), 2, &mut f);
        assert_eq!(status, Status::Ok, "{}", last_error());
        sinterdem_law_free(law);
    }
    assert!((f.total - 1e-4).abs() < 1e-16, "{f:?}");
    assert!(state[0] > 1e-4, "F_M carries the driving force too: {state:?}");
}

#[test]
fn schema_errors_are_the_schema_messages() {
    let cases = [
        // serde's unknown key, in the library's table
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\ncolour = 1\n",
        // a value out of range
        "[law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = -1.0\n",
        // a table the kind does not use
        "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = 1.0\n[law.sintering]\n",
        // both dashpots
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\ndamping_ratio = 0.1\ndamping_rate = 2e4\n",
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\ndamping_rate = -2e4\n",
        "[law]\nkind = \"blend\"\n",
    ];
    for text in cases {
        let expected = spec_law(text).unwrap_err();
        let (status, message) = new_law(text).unwrap_err();
        assert_eq!(message, expected, "{text}");
        let toml = expected.contains("unknown field");
        assert_eq!(
            status,
            if toml { Status::Toml } else { Status::Spec },
            "{message}"
        );
    }
    let (status, message) = new_law(KINDS[3].replace("width = 0.1", "width = -0.1").as_str()).unwrap_err();
    assert_eq!(
        (status, message.as_str()),
        (
            Status::Spec,
            "[law.blend] width = -0.1 is out of range: expected a finite value >= 0"
        )
    );
}

#[test]
fn the_law_file_takes_a_process_temperature_and_nothing_else() {
    let (status, message) =
        new_law("[law]\nkind = \"sintering\"\n[process]\ntemperature = [[0.0, 1273.0], [0.0, 1300.0]]\n")
            .unwrap_err();
    assert_eq!(status, Status::Spec);
    assert_eq!(
        message,
        "[process] temperature = 0 is out of range: expected finite, strictly increasing table times in s"
    );
    let (status, message) = new_law("[law]\nkind = \"sintering\"\n[process]\nend_time = 1.0\n").unwrap_err();
    assert_eq!(status, Status::Toml);
    assert!(
        message.contains("unknown field `end_time`, expected `temperature`"),
        "{message}"
    );
    let (status, message) = new_law("[packing]\ncount = 3\n[law]\nkind = \"sintering\"\n").unwrap_err();
    assert_eq!(status, Status::Toml);
    assert!(message.contains("unknown field `packing`"), "{message}");
    let (status, message) = new_law("kind = \"sintering\"\n").unwrap_err();
    assert_eq!(status, Status::Toml);
    assert!(
        message.contains("unknown field `kind`, expected `law` or `process`"),
        "{message}"
    );
    let (status, message) = new_law("[process]\ntemperature = 300.0\n").unwrap_err();
    assert_eq!(status, Status::Toml);
    assert!(message.contains("missing field `law`"), "{message}");

    let law = new_law(KINDS[2]).unwrap();
    let (mut has, mut t) = (-1, 0.0);
    // SAFETY: a live law and valid out pointers.
    unsafe {
        assert_eq!(sinterdem_law_has_temperature(law, &mut has), Status::Ok);
        assert_eq!(sinterdem_law_temperature_at(law, 0.2, &mut t), Status::Ok);
        sinterdem_law_free(law);
    }
    assert_eq!((has, t), (1, 1473.0));
    let law = new_law(KINDS[0]).unwrap();
    // SAFETY: as above.
    unsafe {
        assert_eq!(sinterdem_law_has_temperature(law, &mut has), Status::Ok);
        assert_eq!(sinterdem_law_temperature_at(law, 0.2, &mut t), Status::Ok);
        assert_eq!(
            CStr::from_ptr(sinterdem_law_kind(law)).to_str(),
            Ok("kelvin-voigt")
        );
        sinterdem_law_free(law);
    }
    assert_eq!((has, t), (0, 293.15));
}

#[test]
fn a_law_file_is_read_and_named_in_its_errors() {
    let dir = std::env::temp_dir().join(format!("sinterdem-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.toml");
    let bad = dir.join("bad.toml");
    std::fs::write(&good, KINDS[1]).unwrap();
    std::fs::write(&bad, "[law]\nkind = \"maxwell\"\n").unwrap();
    let open = |path: &std::path::Path| {
        let path = CString::new(path.to_str().unwrap()).unwrap();
        let mut law = ptr::null_mut();
        // SAFETY: a valid string and out pointer.
        let status = unsafe { sinterdem_law_from_file(path.as_ptr(), &mut law) };
        (status, law)
    };
    let (status, law) = open(&good);
    assert_eq!(status, Status::Ok);
    assert_eq!(state_size(law), 2);
    // SAFETY: a live law.
    unsafe { sinterdem_law_free(law) };
    let (status, law) = open(&bad);
    assert_eq!((status, law), (Status::Spec, ptr::null_mut()));
    assert_eq!(
        last_error(),
        format!(
            "{}: [law.maxwell] viscosity is missing: it is required with kind = \"maxwell\"",
            bad.display()
        )
    );
    let (status, _) = open(&dir.join("absent.toml"));
    assert_eq!(status, Status::Io);
    assert!(last_error().starts_with(&format!(
        "{}: cannot read it: ",
        dir.join("absent.toml").display()
    )));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn null_pointers_are_refused() {
    let law = new_law(KINDS[2]).unwrap();
    let mut f = Force::default();
    let mut state = [0.0; 2];
    let mut out = ptr::null_mut();
    let mut n = 0usize;
    // SAFETY: NULL where NULL is under test, valid pointers elsewhere.
    unsafe {
        assert_eq!(sinterdem_law_new(ptr::null(), &mut out), Status::Null);
        assert_eq!(last_error(), "sinterdem_law_new: toml_text is NULL");
        let text = CString::new(KINDS[0]).unwrap();
        assert_eq!(sinterdem_law_new(text.as_ptr(), ptr::null_mut()), Status::Null);
        assert_eq!(sinterdem_law_state_size(ptr::null(), &mut n), Status::Null);
        assert_eq!(sinterdem_law_state_size(law, ptr::null_mut()), Status::Null);
        assert_eq!(
            sinterdem_law_prepare(ptr::null_mut(), DT, 0.0, 300.0),
            Status::Null
        );
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 1673.0), Status::Ok);
        let eval =
            |law, state: *mut f64, out| sinterdem_law_evaluate(law, 1e-8, 0.0, R, R, M, M, state, 2, out);
        assert_eq!(eval(ptr::null(), state.as_mut_ptr(), &mut f), Status::Null);
        assert_eq!(eval(law, state.as_mut_ptr(), ptr::null_mut()), Status::Null);
        assert_eq!(eval(law, ptr::null_mut(), &mut f), Status::Null);
        assert_eq!(last_error(), "sinterdem_law_evaluate: state is NULL");
        let p = state.as_mut_ptr();
        let status = sinterdem_law_evaluate_force(law, 1e-8, 0.0, R, R, M, M, p, 2, ptr::null_mut());
        assert_eq!(status, Status::Null);
        assert_eq!(last_error(), "sinterdem_law_evaluate_force: force is NULL");
        let (u, ones) = ([1e-8; 2], [1.0; 2]);
        let mut force = [0.0; 2];
        let mut batch = |overlap: *const f64, force: *mut f64| {
            let p = ones.as_ptr();
            sinterdem_law_evaluate_batch(
                law,
                2,
                overlap,
                p,
                p,
                p,
                p,
                p,
                state.as_mut_ptr(),
                2,
                force,
                ptr::null_mut(),
            )
        };
        assert_eq!(batch(ptr::null(), force.as_mut_ptr()), Status::Null);
        assert_eq!(last_error(), "sinterdem_law_evaluate_batch: overlap is NULL");
        assert_eq!(batch(u.as_ptr(), ptr::null_mut()), Status::Null);
        assert_eq!(sinterdem_law_kind(ptr::null()), ptr::null());
        sinterdem_law_free(ptr::null_mut());
        sinterdem_law_free(law);
    }
    // A stateless law needs no state pointer.
    let law = new_law(KINDS[0]).unwrap();
    // SAFETY: a live law, a valid out pointer, no state for a law without one.
    unsafe {
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 300.0), Status::Ok);
        let status = sinterdem_law_evaluate(law, 1e-8, 0.0, R, R, M, M, ptr::null_mut(), 0, &mut f);
        assert_eq!(status, Status::Ok);
        sinterdem_law_free(law);
    }
    assert_eq!(f.elastic, 2e4 * 1e-8);
}

#[test]
fn short_states_unprepared_laws_and_bad_inputs_are_refused_untouched() {
    let law = new_law(KINDS[3]).unwrap();
    assert_eq!(state_size(law), 3);
    let mut state = [0.5; 3];
    let mut f = Force {
        total: 42.0,
        ..Force::default()
    };
    // SAFETY: a live law, a state of 3 doubles, a valid out pointer.
    unsafe {
        let eval = |state: &mut [f64], len, u, ri, out| {
            sinterdem_law_evaluate(law, u, 0.0, ri, R, M, M, state.as_mut_ptr(), len, out)
        };
        assert_eq!(eval(&mut state, 3, 1e-8, R, &mut f), Status::NotPrepared);
        assert!(last_error().contains("sinterdem_law_prepare"), "{}", last_error());
        assert_eq!(sinterdem_law_prepare(law, 0.0, 0.0, 1673.0), Status::Argument);
        assert_eq!(
            last_error(),
            "dt = 0 is out of range: expected a finite value > 0 s"
        );
        assert_eq!(sinterdem_law_prepare(law, DT, f64::NAN, 1673.0), Status::Argument);
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, -3.0), Status::Argument);
        assert_eq!(eval(&mut state, 3, 1e-8, R, &mut f), Status::NotPrepared);
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 1673.0), Status::Ok);
        assert_eq!(eval(&mut state, 2, 1e-8, R, &mut f), Status::StateSize);
        assert_eq!(
            last_error(),
            "state_len = 2 is too small: the blend law keeps 3 doubles per contact"
        );
        assert_eq!(eval(&mut state, 3, f64::NAN, R, &mut f), Status::Argument);
        assert_eq!(
            last_error(),
            "overlap = NaN is out of range: expected a finite value in m"
        );
        assert_eq!(eval(&mut state, 3, 1e-8, -R, &mut f), Status::Argument);
        assert_eq!(
            last_error(),
            "radius_i = -1e-5 is out of range: expected a finite value > 0 m"
        );
        assert_eq!(eval(&mut state, 3, 1e-8, f64::INFINITY, &mut f), Status::Argument);
        assert_eq!((state, f.total), ([0.5; 3], 42.0));

        // A batch stops at the bad contact: the one before it evaluated, the rest untouched.
        let mut states = [0.0; 9];
        let (u, v) = ([1e-8, 1e-8, 1e-8], [0.0; 3]);
        let (r, m, mj) = ([R; 3], [M; 3], [M, 0.0, M]);
        let mut force = [f64::NAN; 3];
        let status = sinterdem_law_evaluate_batch(
            law,
            3,
            u.as_ptr(),
            v.as_ptr(),
            r.as_ptr(),
            r.as_ptr(),
            m.as_ptr(),
            mj.as_ptr(),
            states.as_mut_ptr(),
            3,
            force.as_mut_ptr(),
            ptr::null_mut(),
        );
        assert_eq!(status, Status::Argument);
        assert_eq!(
            last_error(),
            "contact 1: mass_j = 0e0 is out of range: expected a value > 0 kg (INFINITY for a wall)"
        );
        assert!(
            force[0] > 0.0 && force[1].is_nan() && force[2].is_nan(),
            "{force:?}"
        );
        let status = sinterdem_law_evaluate_batch(
            law,
            3,
            u.as_ptr(),
            v.as_ptr(),
            r.as_ptr(),
            r.as_ptr(),
            m.as_ptr(),
            m.as_ptr(),
            states.as_mut_ptr(),
            2,
            force.as_mut_ptr(),
            ptr::null_mut(),
        );
        assert_eq!(status, Status::StateSize);
        assert_eq!(
            last_error(),
            "state_stride = 2 is too small: the blend law keeps 3 doubles per contact"
        );
        sinterdem_law_free(law);
    }
}

#[test]
fn a_clone_is_prepared_on_its_own() {
    let law = new_law(KINDS[2]).unwrap();
    let mut copy = ptr::null_mut();
    let (mut a, mut b) = (Force::default(), Force::default());
    let (mut sa, mut sb) = ([0.0; 2], [0.0; 2]);
    // SAFETY: live laws, states of 2 doubles, valid out pointers.
    unsafe {
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 1673.0), Status::Ok);
        assert_eq!(sinterdem_law_clone(law, &mut copy), Status::Ok);
        assert_eq!(sinterdem_law_prepare(law, DT, 0.0, 1273.0), Status::Ok);
        assert_eq!(
            sinterdem_law_evaluate(law, 2e-8, 1e-7, R, R, M, M, sa.as_mut_ptr(), 2, &mut a),
            Status::Ok
        );
        assert_eq!(
            sinterdem_law_evaluate(copy, 2e-8, 1e-7, R, R, M, M, sb.as_mut_ptr(), 2, &mut b),
            Status::Ok
        );
        sinterdem_law_free(law);
        sinterdem_law_free(copy);
    }
    // Hotter: a lower viscosity, a shorter relaxation time.
    assert!(b.relaxation_time < a.relaxation_time, "{a:?} {b:?}");
}

#[test]
fn status_names_and_the_abi_version() {
    // SAFETY: static NUL-terminated strings.
    let name = |s| {
        unsafe { CStr::from_ptr(sinterdem_status_name(s)) }
            .to_str()
            .unwrap()
    };
    assert_eq!(name(Status::Ok as i32), "ok");
    assert_eq!(name(Status::StateSize as i32), "state too small");
    assert_eq!(name(99), "unknown status");
    assert_eq!(sinterdem_abi_version(), ABI_VERSION);
}
