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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WallRecord {
    /// Push of the particles on the wall against its inward normal, N (compression
    /// positive): `-force . normal`.
    pub force: f64,
    /// Pressure on the wall, Pa: the push over the wall's current face area. For a wall
    /// normal to an axis that is the product of the [`Solver::extents`] on the two other axes
    /// (the gap between opposing walls where there are such walls, else the domain's length),
    /// so a die wall's pressure follows the punch; for another
    /// wall it is [`Wall::pressure`](super::Wall::pressure), over the area it was built with.
    pub pressure: f64,
    /// Position of the wall along its axis, m: `point . |normal|` (the coordinate of the
    /// plane for an axis-aligned wall).
    pub position: f64,
}

impl WallRecord {
    /// The record of wall `w` in a space of `extent` (m per axis, the solvers' `extents`):
    /// an axis-aligned wall's pressure is its push over the product of the two other extents.
    pub(crate) fn of(w: &super::Wall, extent: DVec3) -> Self {
        let force = -w.force().dot(w.normal);
        let axis = (0..3).find(|&a| w.normal[a].abs() > 1.0 - 1e-12);
        let pressure = match axis {
            Some(a) => force * extent[a] / extent.element_product(),
            None => w.pressure(),
        };
        Self {
            force,
            pressure,
            position: w.point.dot(w.normal.abs()),
        }
    }
}

/// One row of the time series: what a [`SeriesWriter`] writes, taken from a solver.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    pub fn of<L: ContactModel, M: ContactModel>(solver: &Solver<L, M>) -> Self {
        let e = solver.energy();
        let extent = solver.extents();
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
            walls: solver.walls().iter().map(|w| WallRecord::of(w, extent)).collect(),
        }
    }

    /// The value of the CSV column `name` (see [`columns`]); wall columns are
    /// `<wall name>_<suffix>` ([`WALL_SERIES`]) with the names the writer was given. `None`
    /// for the quasi-static columns, which a [`NetworkRecord`] holds.
    #[must_use]
    pub fn value(&self, name: &str, wall_names: &[String]) -> Option<f64> {
        match find(name, wall_names)? {
            Found::Series(c) => Some((c.get)(self)),
            Found::Wall(k, c) => self.walls.get(k).map(c.get),
            // Not a column of this record: see [`NetworkRecord::value`].
            Found::Network(_) => None,
        }
    }
}

/// The quasi-static solver's figures of its last accepted step: the entry of a series row
/// in the [`NETWORK_SERIES`] columns, which only a series of the quasi-static solver has
/// ([`SeriesWriter::with_network_columns`]). Taken from the solver's
/// [`StepReport`](crate::network::StepReport); all 0 before its first step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NetworkRecord {
    /// Largest out-of-balance force on a particle or servo wall at the end of the step, over
    /// the largest contact force (dimensionless).
    pub residual: f64,
    /// Newton iterations of the step (its three solves: the full step and two half steps).
    pub newton_iterations: u32,
    /// Conjugate-gradient iterations of the step, summed over its Newton iterations.
    pub linear_iterations: u64,
}

impl NetworkRecord {
    /// The figures of the step `report` describes (`NetworkSolver::report`).
    #[must_use]
    pub fn of(report: &crate::network::StepReport) -> Self {
        Self {
            residual: report.residual,
            newton_iterations: report.newton_iterations,
            linear_iterations: report.linear_iterations,
        }
    }

    /// The value of the quasi-static column `name` ([`NETWORK_SERIES`]).
    #[must_use]
    pub fn value(&self, name: &str) -> Option<f64> {
        NETWORK_SERIES
            .iter()
            .find(|c| c.name == name)
            .map(|c| (c.get)(self))
    }
}

/// How a column's values are printed in the CSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    /// `{:.N e}`: N digits after the point, exponent without padding (`1.500000000e-5`).
    Scientific(usize),
    /// `{:.N}`: N digits after the point (`1673.000000`).
    Fixed(usize),
    /// A whole number (`42`).
    Integer,
}

impl Format {
    fn write(self, out: &mut String, v: f64) {
        let _ = match self {
            Self::Scientific(p) => write!(out, "{v:.p$e}"),
            Self::Fixed(p) => write!(out, "{v:.p$}"),
            // The integer columns are counts (steps, iterations), exact in an f64 below 2^53.
            Self::Integer => write!(out, "{}", v as u64),
        };
    }
}

/// One column of the series: its CSV name, SI unit, meaning, CSV number format and how it is
/// read off a `R` ([`SeriesRecord`] for [`SERIES`], [`WallRecord`] for [`WALL_SERIES`],
/// [`NetworkRecord`] for [`NETWORK_SERIES`]).
///
/// The tables are the one place a column is declared: the CSV header ([`columns`]), the rows
/// ([`SeriesWriter`]), [`SeriesRecord::value`] and the axis units ([`column_unit`]) all come
/// from them. Adding a column is a row in the table plus the [`SeriesRecord`] field it reads
/// (filled in [`SeriesRecord::of`]).
#[derive(Debug)]
pub struct Column<R> {
    /// CSV name; for a wall column the suffix after `<wall name>_`.
    pub name: &'static str,
    /// SI unit (empty: a count or a ratio).
    pub unit: &'static str,
    /// What the column holds.
    pub description: &'static str,
    format: Format,
    get: fn(&R) -> f64,
}

/// The series columns before the wall columns, in CSV order.
pub const SERIES: [Column<SeriesRecord>; 14] = [
    Column {
        name: "time",
        unit: "s",
        description: "time",
        format: Format::Scientific(12),
        get: |r| r.time,
    },
    Column {
        name: "step",
        unit: "",
        description: "steps taken",
        format: Format::Integer,
        get: |r| r.step as f64,
    },
    Column {
        name: "dt",
        unit: "s",
        description: "the step the next step will take",
        format: Format::Scientific(6),
        get: |r| r.dt,
    },
    Column {
        name: "kinetic_energy",
        unit: "J",
        description: "kinetic energy",
        format: Format::Scientific(9),
        get: |r| r.kinetic_energy,
    },
    Column {
        name: "elastic_energy",
        unit: "J",
        description: "elastic energy in the contacts",
        format: Format::Scientific(9),
        get: |r| r.elastic_energy,
    },
    Column {
        name: "potential_energy",
        unit: "J",
        description: "potential energy in gravity",
        format: Format::Scientific(9),
        get: |r| r.potential_energy,
    },
    Column {
        name: "dissipated_energy",
        unit: "J",
        description: "energy dissipated in the contacts so far",
        format: Format::Scientific(9),
        get: |r| r.dissipated_energy,
    },
    Column {
        name: "wall_work",
        unit: "J",
        description: "work done on the particles by the walls so far",
        format: Format::Scientific(9),
        get: |r| r.wall_work,
    },
    Column {
        name: "coordination",
        unit: "",
        description: "mean particle-particle contacts per particle",
        format: Format::Fixed(6),
        get: |r| r.coordination,
    },
    Column {
        name: "relative_density",
        unit: "",
        description: "particle volume over the volume between the walls",
        format: Format::Fixed(9),
        get: |r| r.relative_density,
    },
    Column {
        name: "mean_neck_radius",
        unit: "m",
        description: "mean neck radius of the particle-particle contacts",
        format: Format::Scientific(9),
        get: |r| r.mean_neck_radius,
    },
    Column {
        name: "mean_overlap",
        unit: "m",
        description: "mean overlap of the particle-particle contacts",
        format: Format::Scientific(9),
        get: |r| r.mean_overlap,
    },
    Column {
        name: "temperature",
        unit: "K",
        description: "temperature",
        format: Format::Fixed(6),
        get: |r| r.temperature,
    },
    Column {
        name: "mean_stress",
        unit: "Pa",
        description: "mean normal stress of the particle-particle contacts, compression positive",
        format: Format::Scientific(9),
        get: |r| r.mean_stress,
    },
];

/// The columns of each wall, in CSV order; named `<wall name>_<name>`.
pub const WALL_SERIES: [Column<WallRecord>; 3] = [
    Column {
        name: "force",
        unit: "N",
        description: "push of the particles on the wall, compression positive",
        format: Format::Scientific(9),
        get: |w| w.force,
    },
    Column {
        name: "pressure",
        unit: "Pa",
        description: "pressure on the wall: the push over its current face area",
        format: Format::Scientific(9),
        get: |w| w.pressure,
    },
    Column {
        name: "position",
        unit: "m",
        description: "position of the wall along its axis",
        format: Format::Scientific(12),
        get: |w| w.position,
    },
];

/// The quasi-static solver's columns, after the wall columns, in CSV order: only in a series
/// written with [`SeriesWriter::with_network_columns`] (a scene under `[numerics] model =
/// "quasi-static"`), so a dynamic series keeps exactly its [`SERIES`] and [`WALL_SERIES`]
/// columns. A row of the dynamic solver in such a series (a blend scene before the hand-over)
/// leaves these cells empty.
pub const NETWORK_SERIES: [Column<NetworkRecord>; 3] = [
    Column {
        name: "residual",
        unit: "",
        description: "largest out-of-balance force of the last step over the largest contact force",
        format: Format::Scientific(3),
        get: |n| n.residual,
    },
    Column {
        name: "newton_iterations",
        unit: "",
        description: "Newton iterations of the last step (its full step and two half steps)",
        format: Format::Integer,
        get: |n| f64::from(n.newton_iterations),
    },
    Column {
        name: "linear_iterations",
        unit: "",
        description: "conjugate-gradient iterations of the last step, over its Newton iterations",
        format: Format::Integer,
        get: |n| n.linear_iterations as f64,
    },
];

/// A column found by name: a series column, or wall `k`'s column.
enum Found {
    Series(&'static Column<SeriesRecord>),
    Wall(usize, &'static Column<WallRecord>),
    Network(&'static Column<NetworkRecord>),
}

/// The column `name` of a series with walls named `wall_names`.
fn find<S: AsRef<str>>(name: &str, wall_names: &[S]) -> Option<Found> {
    if let Some(c) = SERIES.iter().find(|c| c.name == name) {
        return Some(Found::Series(c));
    }
    if let Some(c) = NETWORK_SERIES.iter().find(|c| c.name == name) {
        return Some(Found::Network(c));
    }
    wall_names.iter().enumerate().find_map(|(k, w)| {
        let suffix = name.strip_prefix(w.as_ref())?.strip_prefix('_')?;
        let c = WALL_SERIES.iter().find(|c| c.name == suffix)?;
        Some(Found::Wall(k, c))
    })
}

/// The SI unit of the column `name` of a series with walls named `wall_names` (`""` for a
/// count or a ratio), for labelling a chart's axes; `None` for no such column.
///
/// ```
/// use sinterdem::solver::output::column_unit;
/// assert_eq!(column_unit("mean_stress", &["punch"]), Some("Pa"));
/// assert_eq!(column_unit("punch_position", &["punch"]), Some("m"));
/// assert_eq!(column_unit("coordination", &["punch"]), Some(""));
/// assert_eq!(column_unit("die_force", &["punch"]), None);
/// ```
#[must_use]
pub fn column_unit<S: AsRef<str>>(name: &str, wall_names: &[S]) -> Option<&'static str> {
    match find(name, wall_names)? {
        Found::Series(c) => Some(c.unit),
        Found::Wall(_, c) => Some(c.unit),
        Found::Network(c) => Some(c.unit),
    }
}

/// Mean overlap in m of the particle-particle contacts of the solver's neighbour list.
fn mean_overlap<L: ContactModel, M: ContactModel>(solver: &Solver<L, M>) -> f64 {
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

/// A CSV time series of a run: a header, then one row per [`record`](Self::record).
///
/// Columns: [`SERIES`], then [`WALL_SERIES`] for each wall, named `<wall name>_force` etc.,
/// then, in a series of the quasi-static solver
/// ([`with_network_columns`](Self::with_network_columns)), [`NETWORK_SERIES`].
/// Walls are named `wall0`, `wall1`, ... unless [`with_wall_names`](Self::with_wall_names)
/// names them. The ratio `kinetic_energy / elastic_energy` is the quasi-static monitor of a
/// mass-scaled run.
#[derive(Debug)]
pub struct SeriesWriter<W: Write> {
    out: W,
    wall_names: Vec<String>,
    /// Whether the rows end with the [`NETWORK_SERIES`] columns.
    network: bool,
    rows: usize,
    line: String,
}

impl<W: Write> SeriesWriter<W> {
    /// A writer for the walls of `solver`, named `wall0`, `wall1`, ...; writes the header.
    ///
    /// # Errors
    /// The error of `out`.
    pub fn new<L: ContactModel, M: ContactModel>(out: W, solver: &Solver<L, M>) -> io::Result<Self> {
        let names: Vec<String> = (0..solver.walls().len()).map(|k| format!("wall{k}")).collect();
        Self::with_wall_names(out, &names)
    }

    /// A writer for walls named `wall_names` (one per wall of the solver it will record, in
    /// order); writes the header.
    ///
    /// # Errors
    /// The error of `out`; [`io::ErrorKind::InvalidInput`] for a name that is empty or holds
    /// a comma, quote or line break.
    pub fn with_wall_names<S: AsRef<str>>(out: W, wall_names: &[S]) -> io::Result<Self> {
        let mut writer = Self::resume(out, wall_names, 0)?;
        writeln!(writer.out, "{}", writer.columns().join(","))?;
        Ok(writer)
    }

    /// A writer for walls named `wall_names` whose rows end with the quasi-static solver's
    /// [`NETWORK_SERIES`] columns; writes the header. Rows come from
    /// [`write_network`](Self::write_network); a row of [`write`](Self::write) (the dynamic
    /// solver's, before a hand-over) leaves those cells empty.
    ///
    /// ```
    /// use sinterdem::solver::output::{NetworkRecord, SeriesWriter};
    /// # use sinterdem::solver::output::SeriesRecord;
    /// # let row = SeriesRecord { time: 1.0, step: 3, dt: 0.5, kinetic_energy: 0.0,
    /// #     elastic_energy: 1e-12, potential_energy: 0.0, dissipated_energy: 0.0, wall_work: 0.0,
    /// #     coordination: 2.0, relative_density: 0.6, mean_neck_radius: 1e-6, mean_overlap: 1e-8,
    /// #     temperature: 1673.0, mean_stress: 1e5, walls: Vec::new() };
    /// let mut series = SeriesWriter::with_network_columns(Vec::new(), &[] as &[&str])?;
    /// let step = NetworkRecord { residual: 2.5e-11, newton_iterations: 12, linear_iterations: 40 };
    /// series.write_network(&row, &step)?;
    /// series.write(&row)?; // a dynamic row: the quasi-static cells empty
    /// let csv = String::from_utf8(series.into_inner()).unwrap();
    /// let lines: Vec<&str> = csv.lines().collect();
    /// assert!(lines[0].ends_with(",mean_stress,residual,newton_iterations,linear_iterations"));
    /// assert!(lines[1].ends_with(",2.500e-11,12,40"));
    /// assert!(lines[2].ends_with(",,,"));
    /// # Ok::<(), std::io::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`with_wall_names`](Self::with_wall_names).
    pub fn with_network_columns<S: AsRef<str>>(out: W, wall_names: &[S]) -> io::Result<Self> {
        let mut writer = Self::resume(out, wall_names, 0)?;
        writer.network = true;
        writeln!(writer.out, "{}", writer.columns().join(","))?;
        Ok(writer)
    }

    /// [`resume`](Self::resume) for a series with the quasi-static [`NETWORK_SERIES`] columns
    /// ([`with_network_columns`](Self::with_network_columns)): writes no header.
    ///
    /// ```
    /// use sinterdem::solver::output::SeriesWriter;
    /// let series = SeriesWriter::resume_with_network_columns(Vec::new(), &["z_max"], 7)?;
    /// assert!(series.has_network_columns());
    /// assert_eq!(series.columns().last().map(String::as_str), Some("linear_iterations"));
    /// assert!(series.into_inner().is_empty());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`with_wall_names`](Self::with_wall_names).
    pub fn resume_with_network_columns<S: AsRef<str>>(
        out: W,
        wall_names: &[S],
        rows: usize,
    ) -> io::Result<Self> {
        let mut writer = Self::resume(out, wall_names, rows)?;
        writer.network = true;
        Ok(writer)
    }

    /// A writer that goes on with a series whose header and first `rows` rows `out` already
    /// holds (a run restarted from a checkpoint, its file cut back to that row): writes no
    /// header.
    ///
    /// # Errors
    /// As [`with_wall_names`](Self::with_wall_names).
    pub fn resume<S: AsRef<str>>(out: W, wall_names: &[S], rows: usize) -> io::Result<Self> {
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
        Ok(Self {
            out,
            wall_names,
            network: false,
            rows,
            line: String::new(),
        })
    }

    /// The column names, in order.
    #[must_use]
    pub fn columns(&self) -> Vec<String> {
        if self.network {
            network_columns(&self.wall_names)
        } else {
            columns(&self.wall_names)
        }
    }

    /// Whether the rows end with the [`NETWORK_SERIES`] columns.
    #[must_use]
    pub fn has_network_columns(&self) -> bool {
        self.network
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
    pub fn record<L: ContactModel, M: ContactModel>(&mut self, solver: &Solver<L, M>) -> io::Result<()> {
        self.write(&SeriesRecord::of(solver))
    }

    /// Appends `record` as a row (with the [`NETWORK_SERIES`] cells empty in a series that
    /// has them).
    ///
    /// # Errors
    /// As [`record`](Self::record).
    pub fn write(&mut self, r: &SeriesRecord) -> io::Result<()> {
        self.write_row(r, None)
    }

    /// Appends `record` with the quasi-static solver's figures `step` as a row.
    ///
    /// # Errors
    /// As [`record`](Self::record); [`io::ErrorKind::InvalidInput`] when the series has no
    /// [`NETWORK_SERIES`] columns ([`with_network_columns`](Self::with_network_columns)).
    pub fn write_network(&mut self, r: &SeriesRecord, step: &NetworkRecord) -> io::Result<()> {
        if !self.network {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "a quasi-static row for a series without the quasi-static columns: expected a writer from with_network_columns",
            ));
        }
        self.write_row(r, Some(step))
    }

    fn write_row(&mut self, r: &SeriesRecord, step: Option<&NetworkRecord>) -> io::Result<()> {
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
        for (k, c) in SERIES.iter().enumerate() {
            if k > 0 {
                l.push(',');
            }
            c.format.write(l, (c.get)(r));
        }
        for w in &r.walls {
            for c in &WALL_SERIES {
                l.push(',');
                c.format.write(l, (c.get)(w));
            }
        }
        if self.network {
            for c in &NETWORK_SERIES {
                l.push(',');
                if let Some(n) = step {
                    c.format.write(l, (c.get)(n));
                }
            }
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

    /// The output, to flush, sync or locate it between rows.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.out
    }

    /// The output, after flushing nothing further.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// The CSV columns of a series with walls named `wall_names`: the [`SERIES`] names, then
/// `<name>_force`, `<name>_pressure` and `<name>_position` ([`WALL_SERIES`]) per wall.
#[must_use]
pub fn columns<S: AsRef<str>>(wall_names: &[S]) -> Vec<String> {
    let mut c: Vec<String> = SERIES.iter().map(|c| c.name.to_owned()).collect();
    for w in wall_names {
        for q in &WALL_SERIES {
            c.push(format!("{}_{}", w.as_ref(), q.name));
        }
    }
    c
}

/// The CSV columns of a series of the quasi-static solver with walls named `wall_names`:
/// [`columns`], then the [`NETWORK_SERIES`] names.
#[must_use]
pub fn network_columns<S: AsRef<str>>(wall_names: &[S]) -> Vec<String> {
    let mut c = columns(wall_names);
    c.extend(NETWORK_SERIES.iter().map(|c| c.name.to_owned()));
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
/// Point data: every [`POINT_DATA`] array (`neck_radius` is the mean over the particle's
/// contacts, [`Solver::per_particle_contacts`]; `id` the particle's index in the order it was
/// given to the solver); field data `TimeValue` (s). In ParaView, a Glyph filter with a sphere
/// glyph scaled by `radius` (scale factor 2, the sphere source's radius being 0.5) draws the
/// spheres.
///
/// # Errors
/// The error of `out`.
pub fn write_vtu<L: ContactModel, M: ContactModel, W: Write>(
    out: W,
    solver: &Solver<L, M>,
) -> io::Result<()> {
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

/// One particle's values of a [`PointColumn`], as [`Frame`] holds them.
#[derive(Debug, Clone, Copy)]
enum Values<'a> {
    /// Written as VTK `Float64`.
    Float(&'a [f64]),
    /// Written as a three-component VTK `Float64`.
    Vector(&'a [DVec3]),
    /// Written as VTK `Int32`.
    Count(&'a [u32]),
    /// Written as VTK `Int64`.
    Index(&'a [u32]),
}

impl Values<'_> {
    fn len(self) -> usize {
        match self {
            Self::Float(v) => v.len(),
            Self::Vector(v) => v.len(),
            Self::Count(v) | Self::Index(v) => v.len(),
        }
    }
}

/// One per-particle array of a snapshot's point data: its VTK name, SI unit, meaning, and
/// where a [`Frame`] holds it. [`POINT_DATA`] is the one place the arrays are declared;
/// [`write_vtu_frame`] writes them in its order.
#[derive(Debug)]
pub struct PointColumn {
    /// VTK array name.
    pub name: &'static str,
    /// SI unit (empty: a count or an index).
    pub unit: &'static str,
    /// What the array holds.
    pub description: &'static str,
    /// Whether every frame carries it (else an empty slice leaves it out).
    pub required: bool,
    get: for<'a> fn(&Frame<'a>) -> Values<'a>,
}

/// The point data of a snapshot, in file order.
///
/// The particle's identity, `id`, is the caller's numbering of the particles (the order they
/// were given to the solver in), so ParaView can follow a particle across snapshots although
/// the solver keeps them in cell order.
pub const POINT_DATA: [PointColumn; 6] = [
    PointColumn {
        name: "radius",
        unit: "m",
        description: "radius",
        required: true,
        get: |f| Values::Float(f.radii),
    },
    PointColumn {
        name: "velocity",
        unit: "m/s",
        description: "velocity",
        required: true,
        get: |f| Values::Vector(f.velocities),
    },
    PointColumn {
        name: "force",
        unit: "N",
        description: "total force on the particle",
        required: false,
        get: |f| Values::Vector(f.forces),
    },
    PointColumn {
        name: "coordination",
        unit: "",
        description: "particle-particle contacts of the particle",
        required: false,
        get: |f| Values::Count(f.coordination),
    },
    PointColumn {
        name: "neck_radius",
        unit: "m",
        description: "mean neck radius of the particle's contacts",
        required: false,
        get: |f| Values::Float(f.neck_radius),
    },
    PointColumn {
        name: "id",
        unit: "",
        description: "the particle's index in the caller's order",
        required: false,
        get: |f| Values::Index(f.id),
    },
];

/// Writes `frame` as a VTK XML unstructured grid (`.vtu`, ASCII) with one `VTK_VERTEX` cell per
/// point (see [`write_vtu`]); the point data are the [`POINT_DATA`] arrays the frame holds.
///
/// # Errors
/// The error of `out`; [`io::ErrorKind::InvalidInput`] when an array has the wrong length
/// (the optional ones may be empty).
pub fn write_vtu_frame<W: Write>(mut out: W, f: &Frame<'_>) -> io::Result<()> {
    let n = f.positions.len();
    for c in &POINT_DATA {
        let len = (c.get)(f).len();
        if len != n && (c.required || len != 0) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "{len} values of {} for {n} positions: expected one per particle",
                    c.name
                ),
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
    for c in &POINT_DATA {
        match (c.get)(f) {
            v if v.len() == 0 => {}
            Values::Float(v) => scalar_array(&mut s, "Float64", c.name, v.iter().map(|v| format!("{v:e}"))),
            Values::Vector(v) => vector_array(&mut s, c.name, v),
            Values::Count(v) => scalar_array(&mut s, "Int32", c.name, v.iter().map(u32::to_string)),
            Values::Index(v) => scalar_array(&mut s, "Int64", c.name, v.iter().map(u32::to_string)),
        }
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
