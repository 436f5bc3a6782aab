//! A reader for LAMMPS data files in `atom_style sphere`, with an optional `Velocities`
//! section, as LAMMPS `write_data` writes them (the packings of `docs/performance.md`).

use core::f64::consts::PI;
use glam::DVec3;
use std::io::BufRead;
use std::path::Path;
use thiserror::Error;

/// A packing read from a LAMMPS data file, atoms in the order of their ids.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsData {
    /// Lower corner of the box, m.
    pub lo: DVec3,
    /// Upper corner of the box, m.
    pub hi: DVec3,
    /// Centre positions, m.
    pub position: Vec<DVec3>,
    /// Velocities, m/s (zero without a `Velocities` section).
    pub velocity: Vec<DVec3>,
    /// Radii, m (half the file's diameters).
    pub radius: Vec<f64>,
    /// Masses, kg, computed as LAMMPS does: `4 pi/3 r^3 density`.
    pub mass: Vec<f64>,
}

/// What is wrong with a data file, and on which line.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{}LAMMPS data line {line}: {message}", self.file.as_deref().map(|f| format!("{f}: ")).unwrap_or_default())]
pub struct DataError {
    /// The file, when read by [`read_lammps_data_file`].
    pub file: Option<String>,
    /// 1-based line number: the line at fault, or for something missing the line where it
    /// was needed (the last line when the whole file lacks it; 0 only for an empty file or
    /// one that cannot be opened).
    pub line: usize,
    /// What was expected.
    pub message: String,
}

fn err(line: usize, message: impl Into<String>) -> DataError {
    DataError {
        file: None,
        line,
        message: message.into(),
    }
}

/// [`read_lammps_data`] on the file at `path`; every error names the file and the line.
///
/// # Errors
/// As [`read_lammps_data`], or the file cannot be opened (line 0).
pub fn read_lammps_data_file(path: &Path) -> Result<LammpsData, DataError> {
    let named = |mut e: DataError| {
        e.file = Some(path.display().to_string());
        e
    };
    let file = std::fs::File::open(path).map_err(|e| named(err(0, format!("cannot open: {e}"))))?;
    read_lammps_data(std::io::BufReader::new(file)).map_err(named)
}

fn numbers(line: usize, text: &str, n: usize) -> Result<Vec<f64>, DataError> {
    let words: Vec<&str> = text.split_whitespace().collect();
    if words.len() < n {
        return Err(err(
            line,
            format!("expected at least {n} numbers, found {}", words.len()),
        ));
    }
    words[..n]
        .iter()
        .map(|w| match w.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(err(line, format!("{w:?} is not a finite number"))),
        })
        .collect()
}

/// Reads a data file in `atom_style sphere` (`id type diameter density x y z [ix iy iz]`),
/// with an optional `Velocities` section (`id vx vy vz [wx wy wz]`; angular velocities are
/// ignored: the model has no rotations). Image flags are applied to the positions.
///
/// # Errors
/// A [`DataError`] naming the line: a missing header count or box, a malformed or duplicate
/// atom line, an id out of range, a non-positive diameter or density, a non-finite number, a
/// header promising more than [`MAX_PARTICLES`](super::MAX_PARTICLES) atoms (refused before
/// anything is allocated, with the memory it would take), or a read failure.
///
/// ```
/// let text = "test\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n\
///             1 1 0.2 1000 0.5 0.5 0.5\n2 1 0.2 1000 0.7 0.5 0.5\n";
/// let data = sinterdem::solver::read_lammps_data(text.as_bytes())?;
/// assert_eq!(data.radius, [0.1, 0.1]);
/// assert_eq!(data.position[1].x, 0.7);
/// # Ok::<(), sinterdem::solver::DataError>(())
/// ```
pub fn read_lammps_data(reader: impl BufRead) -> Result<LammpsData, DataError> {
    #[derive(PartialEq)]
    enum Section {
        Header,
        Atoms,
        Velocities,
        Other,
    }
    let mut count: Option<usize> = None;
    let (mut lo, mut hi) = ([f64::NAN; 3], [f64::NAN; 3]);
    let mut section = Section::Header;
    let (mut position, mut velocity, mut radius, mut mass) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut seen: Vec<bool> = Vec::new();
    let (mut count_line, mut atoms_line, mut last_line) = (0, 0, 0);
    for (index, line) in reader.lines().enumerate() {
        let n = index + 1;
        last_line = n;
        let line = line.map_err(|e| err(n, format!("cannot read: {e}")))?;
        if n == 1 {
            continue; // the title line
        }
        let text = line.split('#').next().unwrap_or("").trim();
        if text.is_empty() {
            continue;
        }
        let first = text.split_whitespace().next().unwrap_or("");
        if first.parse::<f64>().is_err() {
            section = match first {
                "Atoms" => Section::Atoms,
                "Velocities" => Section::Velocities,
                _ => Section::Other,
            };
            if section != Section::Other {
                let total = count.ok_or_else(|| err(n, "section before the 'N atoms' header line"))?;
                if lo.iter().chain(&hi).any(|v| !v.is_finite()) {
                    return Err(err(
                        n,
                        "section before the 'xlo xhi', 'ylo yhi' and 'zlo zhi' box lines",
                    ));
                }
                if section == Section::Atoms {
                    if atoms_line > 0 {
                        return Err(err(
                            n,
                            format!("a second Atoms section (the first on line {atoms_line})"),
                        ));
                    }
                    atoms_line = n;
                }
                if position.is_empty() {
                    position = vec![DVec3::ZERO; total];
                    velocity = vec![DVec3::ZERO; total];
                    radius = vec![0.0; total];
                    mass = vec![0.0; total];
                    seen = vec![false; total];
                }
            }
            continue;
        }
        match section {
            Section::Header => {
                if text.ends_with(" atoms") {
                    let c = text.split_whitespace().next().unwrap_or("");
                    let total: usize = c
                        .parse()
                        .map_err(|_| err(n, format!("{c:?} is not an atom count")))?;
                    if total == 0 || total > super::MAX_PARTICLES {
                        return Err(err(
                            n,
                            format!(
                                "{total} atoms: expected 1 to {} (this header would need about {:.1e} bytes, {} per particle)",
                                super::MAX_PARTICLES,
                                total as f64 * super::BYTES_PER_PARTICLE as f64,
                                super::BYTES_PER_PARTICLE
                            ),
                        ));
                    }
                    count = Some(total);
                    count_line = n;
                } else {
                    for (axis, tag) in ["xlo xhi", "ylo yhi", "zlo zhi"].iter().enumerate() {
                        if text.ends_with(tag) {
                            let v = numbers(n, text, 2)?;
                            if v[0] >= v[1] {
                                return Err(err(n, format!("{tag}: {} is not below {}", v[0], v[1])));
                            }
                            (lo[axis], hi[axis]) = (v[0], v[1]);
                        }
                    }
                }
            }
            Section::Atoms => {
                let v = numbers(n, text, 7)?;
                let id = v[0] as usize;
                if v[0].fract() != 0.0 || id == 0 || id > position.len() {
                    return Err(err(
                        n,
                        format!("atom id {} is not in 1..={}", v[0], position.len()),
                    ));
                }
                if seen[id - 1] {
                    return Err(err(n, format!("atom id {id} appears twice")));
                }
                let (diameter, density) = (v[2], v[3]);
                if !(diameter > 0.0 && diameter.is_finite() && density > 0.0 && density.is_finite()) {
                    return Err(err(n, "diameter and density must be finite and > 0"));
                }
                let mut x = DVec3::new(v[4], v[5], v[6]);
                let words: Vec<&str> = text.split_whitespace().collect();
                if words.len() >= 10 {
                    let image = numbers(n, &words[7..10].join(" "), 3)?;
                    if image.iter().any(|i| i.fract() != 0.0) {
                        return Err(err(n, "image flags must be whole numbers"));
                    }
                    for axis in 0..3 {
                        x[axis] += image[axis] * (hi[axis] - lo[axis]);
                    }
                }
                let r = 0.5 * diameter;
                seen[id - 1] = true;
                position[id - 1] = x;
                radius[id - 1] = r;
                // The operation order of LAMMPS' atom_vec_sphere, so masses agree bit for bit.
                let m = 4.0 * PI / 3.0 * r * r * r * density;
                if !(m.is_finite() && m > 0.0) {
                    return Err(err(
                        n,
                        format!(
                            "diameter {diameter} and density {density} give a mass of {m} kg: expected finite and > 0"
                        ),
                    ));
                }
                mass[id - 1] = m;
            }
            Section::Velocities => {
                let v = numbers(n, text, 4)?;
                let id = v[0] as usize;
                if v[0].fract() != 0.0 || id == 0 || id > velocity.len() {
                    return Err(err(
                        n,
                        format!("velocity id {} is not in 1..={}", v[0], velocity.len()),
                    ));
                }
                velocity[id - 1] = DVec3::new(v[1], v[2], v[3]);
            }
            Section::Other => {}
        }
    }
    let total = count.ok_or_else(|| err(last_line, "end of file without an 'N atoms' header line"))?;
    if lo.iter().chain(&hi).any(|v| !v.is_finite()) {
        return Err(err(
            last_line,
            "end of file without the 'xlo xhi', 'ylo yhi' and 'zlo zhi' box lines",
        ));
    }
    if atoms_line == 0 {
        return Err(err(last_line, "end of file without an Atoms section"));
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(err(
            atoms_line,
            format!(
                "the Atoms section has no line for atom id {} (of {total})",
                missing + 1
            ),
        ));
    }
    if seen.len() != total {
        return Err(err(
            count_line,
            format!(
                "header says {total} atoms, found an Atoms section for {}",
                seen.len()
            ),
        ));
    }
    Ok(LammpsData {
        lo: DVec3::from_array(lo),
        hi: DVec3::from_array(hi),
        position,
        velocity,
        radius,
        mass,
    })
}
