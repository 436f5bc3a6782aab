//! `NetworkSolver::checkpoint` / `NetworkSolver::restore`: a quasi-static run saved mid-way,
//! written to bytes (bincode, as the `sinterdem scene` command writes it) and restored takes
//! the same steps, bit for bit, as the run that did not stop: a sintering packing in a box
//! held at a stress, and one between a fixed wall and a servo punch. A checkpoint that does
//! not fit (another law, inconsistent arrays, another layout, a truncated encoding) is a typed
//! error naming what is wrong, never a panic.

#![cfg(feature = "serde")]

#[path = "common/lattice.rs"]
#[allow(dead_code)] // only the face-centred lattice is used here
mod lattice;

use glam::DVec3;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::network::{
    NETWORK_CHECKPOINT_LAYOUT, NetworkCheckpoint, NetworkError, NetworkParams, NetworkSolver,
};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::{Particles, Wall, WallMotion};
use sinterdem::{
    ContactModel, KelvinVoigt, KelvinVoigtParams, Maxwell, MaxwellScheme, Sintering, SinteringParams,
};

const R: f64 = 10e-6;

fn sintering() -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(1e9),
        ..SinteringParams::default()
    })
    .unwrap()
}

/// A stiff elastic spring for the walls (a Maxwell element of no creep).
fn wall_spring() -> Maxwell {
    Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e6),
        viscosity: 1e30,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })
    .unwrap()
}

/// The FCC edge of spheres of radius `R` overlapping their neighbours by the overlap of a
/// neck of `0.15 R`, and that overlap.
fn fcc_edge() -> (f64, f64) {
    let a0 = 0.15 * R;
    let u0 = a0 * a0 / (2.0 * R);
    ((2.0 * R - u0) * 2f64.sqrt(), u0)
}

fn params() -> NetworkParams {
    let mut params = NetworkParams::default();
    params.tolerance = 1e-4;
    params.skin = 0.2 * R;
    params.temperature = Schedule::temperature(1673.0).unwrap();
    params
}

/// 32 spheres of a jittered FCC lattice in a periodic box whose mean stress is held at 5 MPa.
fn box_at_a_stress() -> NetworkSolver<Sintering, KelvinVoigt> {
    let (a, u0) = fcc_edge();
    let x = lattice::face_centred([2; 3], a, 0.25 * a, 0.02 * u0, 7);
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap();
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(2.0 * a)).unwrap();
    let mut params = params();
    params.box_stress = Some(Schedule::new("box_stress", 5e6, Sign::Any).unwrap());
    let walls = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    NetworkSolver::new(sintering(), walls, p, domain, vec![], params).unwrap()
}

/// 32 spheres of a jittered FCC lattice, periodic in x and y, on a fixed wall and under a
/// servo punch pressing at 5 MPa; the wall contacts an elastic spring.
fn between_walls() -> NetworkSolver<Sintering, Maxwell> {
    let (a, u0) = fcc_edge();
    let z0 = R - 0.5 * u0;
    let x = lattice::face_centred([2; 3], a, z0, 0.02 * u0, 11);
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap();
    let top = z0 + 1.5 * a + R - 0.5 * u0;
    let side = 2.0 * a;
    let domain = Domain::new(DVec3::ZERO, DVec3::new(side, side, top), [true, true, false]).unwrap();
    let area = side * side;
    let servo = WallMotion::Servo {
        pressure: Schedule::new("pressure", 5e6, Sign::NonNegative).unwrap(),
        gain: 1.0,
        max_speed: 1.0,
    };
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, area).unwrap(),
        Wall::new(DVec3::new(0.0, 0.0, top), -DVec3::Z, servo, area).unwrap(),
    ];
    NetworkSolver::new(sintering(), wall_spring(), p, domain, walls, params()).unwrap()
}

/// Everything a step leaves: the whole checkpoint (positions, velocities, forces, pair and
/// wall contact states, pair forces, walls, box, neighbour list, time, next step, step
/// controller, the report but for its wall times) and the series row, as Debug text (every
/// f64 in its shortest round-trip form: equal text, equal bits).
fn fingerprint<L: ContactModel, W: ContactModel>(net: &NetworkSolver<L, W>) -> String {
    format!("{:?} {:?}", net.checkpoint(), net.series_record())
}

/// One step's length and cost, bit for bit.
fn step<L: ContactModel, W: ContactModel>(net: &mut NetworkSolver<L, W>) -> (u64, u64, u32, u32, u64) {
    let t0 = net.time();
    net.step().unwrap();
    let r = net.report();
    (
        (net.time() - t0).to_bits(),
        net.dt().to_bits(),
        r.rejected,
        r.newton_iterations,
        r.linear_iterations,
    )
}

/// Runs `before` steps, checkpoints through bincode bytes, runs `after` more; restores the
/// bytes into a new solver and runs it `after` steps: the same steps and the same state.
fn resumed_matches<L, W>(mut net: NetworkSolver<L, W>, law: L, wall_law: W, before: usize, after: usize)
where
    L: ContactModel,
    W: ContactModel,
{
    for _ in 0..before {
        step(&mut net);
    }
    let bytes = bincode::serialize(&net.checkpoint()).unwrap();
    let saved: NetworkCheckpoint<L::State, W::State> = bincode::deserialize(&bytes).unwrap();
    assert_eq!(saved, net.checkpoint(), "the encoding keeps every bit");
    assert_eq!(saved.steps(), before as u64);
    let went_on: Vec<_> = (0..after).map(|_| step(&mut net)).collect();
    let mut resumed = NetworkSolver::restore(law, wall_law, saved).unwrap();
    let resumed_steps: Vec<_> = (0..after).map(|_| step(&mut resumed)).collect();
    assert_eq!(resumed_steps, went_on, "the same steps");
    assert_eq!(fingerprint(&resumed), fingerprint(&net));
    let encoded = |n: &NetworkSolver<L, W>| bincode::serialize(&n.checkpoint()).unwrap();
    assert!(encoded(&resumed) == encoded(&net), "the same checkpoint bytes");
    assert!(went_on.iter().any(|s| s.3 > 0), "the steps solved something");
}

#[test]
fn a_box_at_a_stress_resumed_takes_the_same_steps_bit_for_bit() {
    let net = box_at_a_stress();
    let walls = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    resumed_matches(net, sintering(), walls, 6, 6);
}

#[test]
fn servo_walls_resumed_take_the_same_steps_bit_for_bit() {
    let mut net = between_walls();
    let z = net.walls()[1].point.z;
    resumed_matches(net.clone(), sintering(), wall_spring(), 6, 6);
    for _ in 0..12 {
        net.step().unwrap();
    }
    assert!(net.walls()[1].point.z < z, "the punch moved in");
    assert!(net.walls()[1].force().z.abs() > 0.0, "the punch carries its load");
}

/// A checkpoint changed through its serde form (TOML values: every field by name).
fn edited<S, WS>(
    saved: &NetworkCheckpoint<S, WS>,
    edit: impl FnOnce(&mut toml::Table),
) -> NetworkCheckpoint<S, WS>
where
    S: serde::Serialize + serde::de::DeserializeOwned,
    WS: serde::Serialize + serde::de::DeserializeOwned,
{
    let mut table = toml::Table::try_from(saved).unwrap();
    edit(&mut table);
    table.try_into().unwrap()
}

fn array<'a>(table: &'a mut toml::Table, path: &[&str]) -> &'a mut Vec<toml::Value> {
    let mut t = table;
    for key in &path[..path.len() - 1] {
        t = t.get_mut(*key).unwrap().as_table_mut().unwrap();
    }
    t.get_mut(path[path.len() - 1]).unwrap().as_array_mut().unwrap()
}

#[track_caller]
fn refused<W: ContactModel>(
    restored: Result<NetworkSolver<Sintering, W>, NetworkError>,
    what: &str,
    needle: &str,
) {
    match restored {
        Err(NetworkError::Checkpoint { what: w, .. }) if w == what => {
            let e = restored.err().unwrap().to_string();
            assert!(e.contains(needle), "{needle:?} missing from {e}");
        }
        Err(e) => panic!("refused for another reason than {what:?}: {e}"),
        Ok(_) => panic!("accepted a checkpoint whose {what} does not fit"),
    }
}

#[test]
fn checkpoints_that_do_not_fit_are_typed_errors_naming_what() {
    let mut net = between_walls();
    net.step().unwrap();
    let saved = net.checkpoint();
    assert_eq!((saved.particle_count(), saved.wall_count()), (32, 2));
    // Another law of the same state type.
    let maxwell = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e9),
        viscosity: 1e12,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })
    .unwrap();
    match NetworkSolver::restore(maxwell, wall_spring(), saved.clone()) {
        Err(NetworkError::Checkpoint {
            what: "law", found, ..
        }) => assert!(found.contains("sintering"), "{found}"),
        other => panic!("{:?}", other.err()),
    }
    refused(
        NetworkSolver::restore(sintering(), sintering(), saved.clone()),
        "wall law",
        "wall law is \"maxwell\", expected \"sintering\"",
    );
    // Another layout.
    let mut old = saved.clone();
    old.layout = NETWORK_CHECKPOINT_LAYOUT + 1;
    refused(
        NetworkSolver::restore(sintering(), wall_spring(), old),
        "checkpoint layout",
        "is 2, expected 1",
    );
    // A particle fewer in one array; a pair state, force or release missing; a wall's states.
    let short = edited(&saved, |t| drop(array(t, &["particles", "radius"]).pop()));
    refused(
        NetworkSolver::restore(sintering(), wall_spring(), short),
        "checkpoint particle array length",
        "is 31, expected 32",
    );
    for field in ["states", "pair_forces", "released"] {
        let short = edited(&saved, |t| drop(array(t, &[field]).pop()));
        let what = match field {
            "states" => "checkpoint contact states",
            "pair_forces" => "checkpoint pair forces",
            _ => "checkpoint released pairs",
        };
        refused(
            NetworkSolver::restore(sintering(), wall_spring(), short),
            what,
            "one entry per listed pair",
        );
    }
    let short = edited(&saved, |t| {
        let walls = array(t, &["wall_states"]);
        walls[1].as_array_mut().unwrap().pop();
    });
    refused(
        NetworkSolver::restore(sintering(), wall_spring(), short),
        "checkpoint wall states of a wall",
        "is 31, expected 32",
    );
    let no_border = edited(&saved, |t| array(t, &["velocity_border"]).clear());
    refused(
        NetworkSolver::restore(sintering(), wall_spring(), no_border),
        "checkpoint border velocities",
        "is 0, expected 1",
    );
    let nan_step = edited(&saved, |t| {
        drop(t.insert("dt".into(), toml::Value::Float(f64::NAN)))
    });
    refused(
        NetworkSolver::restore(sintering(), wall_spring(), nan_step),
        "checkpoint step",
        "a finite step",
    );
    // A repeated id is a parameter error naming the ids.
    let twice = edited(&saved, |t| {
        let ids = array(t, &["particles", "id"]);
        ids[1] = ids[0].clone();
    });
    match NetworkSolver::restore(sintering(), wall_spring(), twice) {
        Err(NetworkError::Parameter(e)) => assert!(e.to_string().contains("particle id"), "{e}"),
        other => panic!("{:?}", other.err()),
    }
    // A truncated or altered encoding does not decode (an error, not a panic).
    let bytes = bincode::serialize(&saved).unwrap();
    for cut in [0, 8, bytes.len() / 3, bytes.len() - 1] {
        let decoded = bincode::deserialize::<NetworkCheckpoint<_, _>>(&bytes[..cut]);
        let _: &Result<NetworkCheckpoint<sinterdem::MaxwellState>, _> = &decoded;
        assert!(decoded.is_err(), "{cut} of {} bytes decoded", bytes.len());
    }
    // The intact one restores and goes on.
    let mut back = NetworkSolver::restore(sintering(), wall_spring(), saved).unwrap();
    back.step().unwrap();
}
