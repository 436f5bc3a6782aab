//! Packings and memory figures shared by the network examples (`network_cost`,
//! `network_free_sintering`).
#![allow(dead_code)]
use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::solver::Particles;
use sinterdem::solver::read_lammps_data_file;

/// Radius of the spheres, m (the illustrative set).
pub const R: f64 = 10e-6;

/// A disordered FCC lattice of about `want` spheres of radius `R` with necks of `0.1 R`.
pub fn fcc(want: usize) -> (Particles, Domain) {
    let cells = ((want as f64 / 4.0).cbrt().round() as usize).max(2);
    let a0 = 0.1 * R;
    let u0 = a0 * a0 / (2.0 * R);
    let lattice = (2.0 * R - u0) * 2f64.sqrt();
    let basis = [
        DVec3::new(0.25, 0.25, 0.25),
        DVec3::new(0.75, 0.75, 0.25),
        DVec3::new(0.75, 0.25, 0.75),
        DVec3::new(0.25, 0.75, 0.75),
    ];
    let mut rng = SplitMix64::new(1);
    let mut x = Vec::new();
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for b in basis {
                    x.push(
                        (DVec3::new(i as f64, j as f64, k as f64) + b) * lattice + rng.vector() * 0.02 * u0,
                    );
                }
            }
        }
    }
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap();
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(cells as f64 * lattice)).unwrap();
    (p, domain)
}

/// A LAMMPS packing scaled so that its mean radius is `R`, every coordinate (and the box)
/// shrunk by `press` about the box's lower corner: contacts of the packing overlap by about
/// `2 press R`.
pub fn packing(path: &str, press: f64) -> (Particles, Domain) {
    let data = read_lammps_data_file(std::path::Path::new(path)).unwrap();
    let mean = data.radius.iter().sum::<f64>() / data.radius.len() as f64;
    let s = R / mean;
    let x: Vec<DVec3> = data
        .position
        .iter()
        .map(|x| (*x - data.lo) * s * (1.0 - press))
        .collect();
    let radius: Vec<f64> = data.radius.iter().map(|r| r * s).collect();
    let n = x.len();
    let hi = (data.hi - data.lo) * s * (1.0 - press);
    let domain = Domain::periodic_box(DVec3::ZERO, hi).unwrap();
    let x = x.into_iter().map(|x| domain.wrap(x)).collect();
    let p = Particles::new(x, vec![DVec3::ZERO; n], radius, 5900.0, 1.0).unwrap();
    (p, domain)
}

/// Peak resident memory of the process, bytes (`VmHWM`), 0 where unknown.
pub fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<u64>().ok()))
        })
        .map_or(0, |kb| kb * 1024)
}

/// CPU time of the process so far (user and system, all threads), s, from `/proc/self/stat`
/// (clock ticks of 1/100 s); 0 where unknown. On a machine shared with other work this, not
/// the wall time, is the cost of a one-thread run.
pub fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // The fields after the command name (which is in parentheses).
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            let utime: f64 = f.get(11)?.parse().ok()?;
            let stime: f64 = f.get(12)?.parse().ok()?;
            Some((utime + stime) / 100.0)
        })
        .unwrap_or(0.0)
}
