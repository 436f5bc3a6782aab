//! Observers of a [`Solver`] run: a CSV time series and VTK `.vtu` snapshots (with a `.pvd`
//! collection for ParaView's time axis).
//!
//! Every writer takes any [`std::io::Write`] (a `BufWriter<File>`, or a `Vec<u8>` in a test)
//! and reads the solver only through its public accessors, so observing never changes a run.
//!
//! ```
//! use glam::DVec3;
//! use sinterdem::neighbour::Domain;
//! use sinterdem::schedule::Schedule;
//! use sinterdem::solver::output::{SeriesWriter, write_vtu};
//! use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
//! use sinterdem::{KelvinVoigt, KelvinVoigtParams};
//!
//! let r = 1e-3;
//! let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-6, 0.0, 0.0)];
//! let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 2500.0, 1.0)?;
//! let mut params = SolverParams::default();
//! params.time_step = TimeStep::Fixed(1e-6);
//! params.skin = 1e-4;
//! params.temperature = Schedule::temperature(293.0)?;
//! let law = KelvinVoigt::new(KelvinVoigtParams::default())?;
//! let mut solver = Solver::new(law, particles, Domain::unbounded(), Vec::new(), params)?;
//! let mut series = SeriesWriter::new(Vec::new(), &solver)?;
//! for _ in 0..10 {
//!     solver.step()?;
//!     series.record(&solver)?;
//! }
//! let csv = String::from_utf8(series.into_inner()).unwrap();
//! assert_eq!(csv.lines().count(), 11); // the header and ten rows
//! assert!(csv.starts_with("time,step,dt,kinetic_energy,"));
//!
//! let mut vtu = Vec::new();
//! write_vtu(&mut vtu, &solver)?;
//! assert!(String::from_utf8(vtu).unwrap().contains(r#"NumberOfPoints="2""#));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::Solver;
use crate::law::ContactModel;
use glam::DVec3;
use std::fmt::Write as _;
use std::io::{self, Write};

/// One wall's entry of a [`SeriesRecord`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallRecord {
    /// Push of the particles on the wall against its inward normal, N (compression
    /// positive): `-force . normal`.
    pub force: f64,
    /// Pressure on the wall, Pa: the push over the wall's current face area. For a wall
    /// normal to an axis that is the product of the box extents on the two other axes (the
    /// gap between opposing walls where there are such walls, else the domain's length, as in
    /// [`Solver::domain_volume`]), so a die wall's pressure follows the punch; for another
    /// wall it is [`Wall::pressure`](super::Wall::pressure), over the area it was built with.
    pub pressure: f64,
    /// Position of the wall along its axis, m: `point . |normal|` (the coordinate of the
    /// plane for an axis-aligned wall).
    pub position: f64,
}

/// One row of the time series: what a [`SeriesWriter`] writes, taken from a solver.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesRecord {
    /// Time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The step the next step will take, s.
    pub dt: f64,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Elastic energy in the contacts, J.
    pub elastic_energy: f64,
    /// Potential energy in gravity, J.
    pub potential_energy: f64,
    /// Energy dissipated in the contacts so far, J.
    pub dissipated_energy: f64,
    /// Work done on the particles by the walls so far, J.
    pub wall_work: f64,
    /// Mean particle-particle contacts per particle.
    pub coordination: f64,
    /// Particle volume over the volume between the walls ([`Solver::relative_density`]).
    pub relative_density: f64,
    /// Mean neck radius of the particle-particle contacts, m.
    pub mean_neck_radius: f64,
    /// Mean overlap of the particle-particle contacts, m (0 without contacts).
    pub mean_overlap: f64,
    /// Temperature, K.
    pub temperature: f64,
    /// Mean normal stress of the particle-particle contacts, Pa, compression positive
    /// ([`Solver::mean_stress`]).
    pub mean_stress: f64,
    /// One entry per wall, in the solver's order.
    pub walls: Vec<WallRecord>,
}

impl SeriesRecord {
    /// The state of `solver` now.
    #[must_use]
    pub fn of<L: ContactModel>(solver: &Solver<L>) -> Self {
        let e = solver.energy();
        let extent = extents(solver);
        Self {
            time: solver.time(),
            step: solver.steps(),
            dt: solver.dt(),
            kinetic_energy: e.kinetic,
            elastic_energy: e.elastic,
            potential_energy: e.potential,
            dissipated_energy: e.dissipated,
            wall_work: e.wall_work,
            coordination: solver.coordination(),
            relative_density: solver.relative_density(),
            mean_neck_radius: solver.mean_neck_radius(),
            mean_overlap: mean_overlap(solver),
            temperature: solver.temperature(),
            mean_stress: solver.mean_stress(),
            walls: solver
                .walls()
                .iter()
                .map(|w| {
                    let force = -w.force().dot(w.normal);
                    let axis = (0..3).find(|&a| w.normal[a].abs() > 1.0 - 1e-12);
                    let pressure = match axis {
                        Some(a) => force * extent[a] / extent.element_product(),
                        None => w.pressure(),
                    };
                    WallRecord {
                        force,
                        pressure,
                        position: w.point.dot(w.normal.abs()),
                    }
                })
                .collect(),
        }
    }

    /// The value of the CSV column `name` (see [`SeriesWriter::columns`]); wall columns are
    /// `<wall name>_force`, `_pressure` and `_position` with the names the writer was given.
    #[must_use]
    pub fn value(&self, name: &str, wall_names: &[String]) -> Option<f64> {
        let v = match name {
            "time" => self.time,
            "step" => self.step as f64,
            "dt" => self.dt,
            "kinetic_energy" => self.kinetic_energy,
            "elastic_energy" => self.elastic_energy,
            "potential_energy" => self.potential_energy,
            "dissipated_energy" => self.dissipated_energy,
            "wall_work" => self.wall_work,
            "coordination" => self.coordination,
            "relative_density" => self.relative_density,
            "mean_neck_radius" => self.mean_neck_radius,
            "mean_overlap" => self.mean_overlap,
            "temperature" => self.temperature,
            "mean_stress" => self.mean_stress,
            _ => {
                return wall_names.iter().zip(&self.walls).find_map(|(w, r)| {
                    let rest = name.strip_prefix(w.as_str())?;
                    match rest {
                        "_force" => Some(r.force),
                        "_pressure" => Some(r.pressure),
                        "_position" => Some(r.position),
                        _ => None,
                    }
                });
            }
        };
        Some(v)
    }
}

/// Extents of the box per axis, m: the gap between opposing axis-aligned walls, else the
/// domain's length (the factors of [`Solver::domain_volume`]).
fn extents<L: ContactModel>(solver: &Solver<L>) -> DVec3 {
    let d = solver.domain();
    let mut e = d.hi() - d.lo();
    for axis in 0..3 {
        let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
        for w in solver.walls() {
            let c = w.normal[axis];
            if c > 1.0 - 1e-12 {
                low = low.max(w.point[axis]);
            } else if c < -1.0 + 1e-12 {
                high = high.min(w.point[axis]);
            }
        }
        if low.is_finite() && high.is_finite() {
            e[axis] = high - low;
        }
    }
    e
}

/// Mean overlap in m of the particle-particle contacts of the solver's neighbour list.
fn mean_overlap<L: ContactModel>(solver: &Solver<L>) -> f64 {
    let p = solver.particles();
    let domain = solver.domain();
    let (mut sum, mut count) = (0.0, 0usize);
    for pair in solver.neighbour_list().pairs().iter() {
        let (a, b) = (pair.i as usize, pair.j as usize);
        let d = p.position[b] + domain.shift(pair.image) - p.position[a];
        let u = p.radius[a] + p.radius[b] - d.length();
        if u > 0.0 {
            sum += u;
            count += 1;
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// The columns before the wall columns, in order.
const COLUMNS: [&str; 14] = [
    "time",
    "step",
    "dt",
    "kinetic_energy",
    "elastic_energy",
    "potential_energy",
    "dissipated_energy",
    "wall_work",
    "coordination",
    "relative_density",
    "mean_neck_radius",
    "mean_overlap",
    "temperature",
    "mean_stress",
];

/// A CSV time series of a run: a header, then one row per [`record`](Self::record).
///
/// Columns (SI units): `time` (s), `step`, `dt` (s), `kinetic_energy`, `elastic_energy`,
/// `potential_energy`, `dissipated_energy`, `wall_work` (J), `coordination` (mean contacts per
/// particle), `relative_density`, `mean_neck_radius` (m), `mean_overlap` (m), `temperature`
/// (K), `mean_stress` (Pa, [`Solver::mean_stress`], compression positive), then for each wall `<name>_force` (N, the particles' push, compression positive),
/// `<name>_pressure` (Pa) and `<name>_position` (m). Walls are named `wall0`, `wall1`, ...
/// unless [`with_wall_names`](Self::with_wall_names) names them. The ratio
/// `kinetic_energy / elastic_energy` is the quasi-static monitor of a mass-scaled run.
#[derive(Debug)]
pub struct SeriesWriter<W: Write> {
    out: W,
    wall_names: Vec<String>,
    rows: usize,
    line: String,
}

impl<W: Write> SeriesWriter<W> {
    /// A writer for the walls of `solver`, named `wall0`, `wall1`, ...; writes the header.
    ///
    /// # Errors
    /// The error of `out`.
    pub fn new<L: ContactModel>(out: W, solver: &Solver<L>) -> io::Result<Self> {
        let names: Vec<String> = (0..solver.walls().len()).map(|k| format!("wall{k}")).collect();
        Self::with_wall_names(out, &names)
    }

    /// A writer for walls named `wall_names` (one per wall of the solver it will record, in
    /// order); writes the header.
    ///
    /// # Errors
    /// The error of `out`; [`io::ErrorKind::InvalidInput`] for a name that is empty or holds
    /// a comma, quote or line break.
    pub fn with_wall_names<S: AsRef<str>>(mut out: W, wall_names: &[S]) -> io::Result<Self> {
        let wall_names: Vec<String> = wall_names.iter().map(|s| s.as_ref().to_owned()).collect();
        if let Some(bad) = wall_names
            .iter()
            .find(|n| n.is_empty() || n.contains([',', '"', '\n', '\r']))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("wall name {bad:?}: expected a non-empty name without commas, quotes or line breaks"),
            ));
        }
        let columns = columns(&wall_names);
        writeln!(out, "{}", columns.join(","))?;
        Ok(Self {
            out,
            wall_names,
            rows: 0,
            line: String::new(),
        })
    }

    /// The column names, in order.
    #[must_use]
    pub fn columns(&self) -> Vec<String> {
        columns(&self.wall_names)
    }

    /// The wall names.
    #[must_use]
    pub fn wall_names(&self) -> &[String] {
        &self.wall_names
    }

    /// Appends a row with the state of `solver` now.
    ///
    /// # Errors
    /// The error of the output; [`io::ErrorKind::InvalidInput`] when the solver has another
    /// number of walls than the writer has names.
    pub fn record<L: ContactModel>(&mut self, solver: &Solver<L>) -> io::Result<()> {
        self.write(&SeriesRecord::of(solver))
    }

    /// Appends `record` as a row.
    ///
    /// # Errors
    /// As [`record`](Self::record).
    pub fn write(&mut self, r: &SeriesRecord) -> io::Result<()> {
        if r.walls.len() != self.wall_names.len() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "{} walls in the record, {} in the header",
                    r.walls.len(),
                    self.wall_names.len()
                ),
            ));
        }
        let l = &mut self.line;
        l.clear();
        let _ = write!(
            l,
            "{:.12e},{},{:.6e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.6},{:.9},{:.9e},{:.9e},{:.6},{:.9e}",
            r.time,
            r.step,
            r.dt,
            r.kinetic_energy,
            r.elastic_energy,
            r.potential_energy,
            r.dissipated_energy,
            r.wall_work,
            r.coordination,
            r.relative_density,
            r.mean_neck_radius,
            r.mean_overlap,
            r.temperature,
            r.mean_stress
        );
        for w in &r.walls {
            let _ = write!(l, ",{:.9e},{:.9e},{:.12e}", w.force, w.pressure, w.position);
        }
        l.push('\n');
        self.out.write_all(l.as_bytes())?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far (the header not counted).
    #[must_use]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes the output.
    ///
    /// # Errors
    /// The error of the output.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// The output, after flushing nothing further.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// The CSV columns of a series with walls named `wall_names`: the 14 fixed columns (see
/// [`SeriesWriter`]), then `<name>_force`, `<name>_pressure` and `<name>_position` per wall.
#[must_use]
pub fn columns<S: AsRef<str>>(wall_names: &[S]) -> Vec<String> {
    let mut c: Vec<String> = COLUMNS.iter().map(|s| (*s).to_owned()).collect();
    for w in wall_names {
        for q in ["force", "pressure", "position"] {
            c.push(format!("{}_{q}", w.as_ref()));
        }
    }
    c
}

/// One snapshot's point data, for [`write_vtu_frame`]: every slice has one entry per particle.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Time in s, written as the data set's `TimeValue`.
    pub time: f64,
    /// Centres, m.
    pub positions: &'a [DVec3],
    /// Radii, m.
    pub radii: &'a [f64],
    /// Velocities, m/s.
    pub velocities: &'a [DVec3],
    /// Forces, N (empty: not written).
    pub forces: &'a [DVec3],
    /// Contacts per particle (empty: not written).
    pub coordination: &'a [u32],
    /// Mean neck radius of each particle's contacts, m (empty: not written).
    pub neck_radius: &'a [f64],
    /// The caller's particle numbering (empty: not written).
    pub id: &'a [u32],
}

/// Writes the particles of `solver` as a VTK XML unstructured grid (`.vtu`, ASCII), one
/// `VTK_VERTEX` cell per particle, in the solver's particle order.
///
/// Point data: `radius` (m), `velocity` (m/s), `force` (N), `coordination` (contacts),
/// `neck_radius` (m, the mean over the particle's contacts, [`Solver::per_particle_contacts`])
/// and `id` (the particle's index in the order it was given to the solver); field data
/// `TimeValue` (s). In ParaView, a Glyph filter with a sphere glyph scaled by `radius`
/// (scale factor 2, the sphere source's radius being 0.5) draws the spheres.
///
/// # Errors
/// The error of `out`.
pub fn write_vtu<L: ContactModel, W: Write>(out: W, solver: &Solver<L>) -> io::Result<()> {
    let p = solver.particles();
    let (coordination, neck) = solver.per_particle_contacts();
    write_vtu_frame(
        out,
        &Frame {
            time: solver.time(),
            positions: &p.position,
            radii: &p.radius,
            velocities: &p.velocity,
            forces: &p.force,
            coordination: &coordination,
            neck_radius: &neck,
            id: &p.id,
        },
    )
}

/// Writes `frame` as a VTK XML unstructured grid (`.vtu`, ASCII) with one `VTK_VERTEX` cell per
/// point (see [`write_vtu`]).
///
/// # Errors
/// The error of `out`; [`io::ErrorKind::InvalidInput`] when a slice has the wrong length
/// (the optional ones may be empty).
pub fn write_vtu_frame<W: Write>(mut out: W, f: &Frame<'_>) -> io::Result<()> {
    let n = f.positions.len();
    let lengths = [
        ("radii", f.radii.len(), false),
        ("velocities", f.velocities.len(), false),
        ("forces", f.forces.len(), true),
        ("coordination", f.coordination.len(), true),
        ("neck_radius", f.neck_radius.len(), true),
        ("id", f.id.len(), true),
    ];
    for (name, len, optional) in lengths {
        if len != n && !(optional && len == 0) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{len} {name} for {n} positions: expected one per particle"),
            ));
        }
    }
    let mut s = String::with_capacity(64 * n + 1024);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    let _ = writeln!(
        s,
        "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" \
         format=\"ascii\">{:e}</DataArray>\n</FieldData>",
        f.time
    );
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    scalar_array(
        &mut s,
        "Float64",
        "radius",
        f.radii.iter().map(|v| format!("{v:e}")),
    );
    vector_array(&mut s, "velocity", f.velocities);
    if !f.forces.is_empty() {
        vector_array(&mut s, "force", f.forces);
    }
    if !f.coordination.is_empty() {
        scalar_array(
            &mut s,
            "Int32",
            "coordination",
            f.coordination.iter().map(u32::to_string),
        );
    }
    if !f.neck_radius.is_empty() {
        scalar_array(
            &mut s,
            "Float64",
            "neck_radius",
            f.neck_radius.iter().map(|v| format!("{v:e}")),
        );
    }
    if !f.id.is_empty() {
        scalar_array(&mut s, "Int64", "id", f.id.iter().map(u32::to_string));
    }
    s.push_str("</PointData>\n<Points>\n");
    vector_array(&mut s, "position", f.positions);
    s.push_str("</Points>\n<Cells>\n");
    scalar_array(&mut s, "Int64", "connectivity", (0..n).map(|k| k.to_string()));
    scalar_array(&mut s, "Int64", "offsets", (1..=n).map(|k| k.to_string()));
    // VTK_VERTEX = 1.
    scalar_array(&mut s, "UInt8", "types", (0..n).map(|_| "1".to_owned()));
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    out.write_all(s.as_bytes())
}

/// Eight values per line.
fn scalar_array(s: &mut String, ty: &str, name: &str, values: impl Iterator<Item = String>) {
    let _ = write!(s, "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">");
    for (k, v) in values.enumerate() {
        s.push(if k % 8 == 0 { '\n' } else { ' ' });
        s.push_str(&v);
    }
    s.push_str("\n</DataArray>\n");
}

/// One vector per line.
fn vector_array(s: &mut String, name: &str, values: &[DVec3]) {
    let _ = write!(
        s,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in values {
        let _ = write!(s, "\n{:e} {:e} {:e}", v.x, v.y, v.z);
    }
    s.push_str("\n</DataArray>\n");
}

/// Writes a ParaView collection (`.pvd`) listing snapshot files with their times, so that
/// ParaView opens them as one time series: `entries` are `(time s, file name relative to the
/// .pvd file)`.
///
/// # Errors
/// The error of `out`; [`io::ErrorKind::InvalidInput`] for a file name holding `"`, `<`, `>`
/// or `&`.
pub fn write_pvd<W: Write, S: AsRef<str>>(mut out: W, entries: &[(f64, S)]) -> io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let file = file.as_ref();
        if file.contains(['"', '<', '>', '&']) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("snapshot file name {file:?}: expected no '\"', '<', '>' or '&'"),
            ));
        }
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    out.write_all(s.as_bytes())
}
