//! The schema of the crate's input files: a contact law (`[law]`), a whole scene for the
//! bundled solver, and a two-particle study. Feature `serde`.
//!
//! Every type here is plain serde data in SI units: it reads from any serde format, and
//! the crate itself has no TOML dependency. A caller deserialises, then builds, which
//! checks every value and gives the validated object:
//!
//! ```
//! use sinterdem::ContactModel;
//! use sinterdem::spec::{LawVisitor, SceneSpec};
//!
//! let text = r#"
//! [packing]
//! count = 30
//! radius = 1e-5
//! fraction = 0.4
//!
//! [law]
//! kind = "kelvin-voigt"
//!
//! [process]
//! end_time = 1e-3
//! "#;
//! // The caller's format (here TOML), then the library's checks.
//! let spec: SceneSpec = toml::from_str(text)?;
//! let scene = spec.build("example")?;
//! assert_eq!(scene.output_dir(), std::path::Path::new("results/example"));
//!
//! // Generic code, monomorphised for the law the file chose.
//! struct Name;
//! impl LawVisitor for Name {
//!     type Output = &'static str;
//!     fn visit<L: ContactModel>(self, law: L) -> &'static str {
//!         law.name()
//!     }
//! }
//! assert_eq!(scene.law.visit(Name), "kelvin-voigt");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! | document | as written | validated | keys documented in |
//! |---|---|---|---|
//! | a contact law | [`LawSpec`] | [`Law`] ([`LawSpec::build`]) | `docs/scenes.md`, "`[law]`" |
//! | a scene | [`SceneSpec`] | [`Scene`] ([`SceneSpec::build`], [`SceneSpec::build_in`]) | `docs/scenes.md`, "Keys" |
//! | a pair study | [`PairSpec`] | [`PairStudy`] ([`PairSpec::build`]) | `docs/pair.md` |
//!
//! The tables, one struct each:
//!
//! - a scene: top-level `name`, [`[packing]`](PackingTable), [`[material]`](MaterialTable),
//!   [`[box]`](BoxTable), [`[walls.<face>]`](WallTable), [`[law]`](LawSpec),
//!   [`[process]`](ProcessTable), [`[numerics]`](NumericsTable), [`[output]`](OutputTable);
//! - a law: `kind = "kelvin-voigt" | "maxwell" | "sintering" | "blend"` and the sub-tables
//!   [`[law.kelvin_voigt]`](KelvinVoigtTable), [`[law.maxwell]`](MaxwellTable),
//!   [`[law.sintering]`](SinteringTable), [`[law.blend]`](BlendTable);
//! - a pair study: [`[particles]`](PairParticles), [`[contact]`](PairContact),
//!   [`[process]`](PairProcess), [`[numerics]`](PairNumerics).
//!
//! **Errors.** A key that is not in the schema is refused by serde while deserialising, which
//! names it and the keys valid there (every table is `deny_unknown_fields`). Everything else
//! is a [`SpecError`] from `build`, naming the key path, the value and the valid range:
//! `[law.sintering] stiffness = -1 is out of range: expected a finite value > 0 N/m`. Neither
//! names the file; the caller prefixes it (`"{file}: {err}"`).
//!
//! **Defaults.** A key's default is declared once, in the library: the laws' tables take
//! theirs from [`KelvinVoigtParams::default`](crate::KelvinVoigtParams) and
//! [`SinteringParams::default`](crate::SinteringParams) (the material constants of the
//! illustrative parameter set of `docs/model.md`, and
//! [`DEFAULT_STIFFNESS`](crate::material::DEFAULT_STIFFNESS)); a scene's dynamic numerics
//! from [`SolverParams::default`](crate::solver::SolverParams), its quasi-static ones from
//! [`NetworkParams::default`](crate::network::NetworkParams) (whose checks they also get); a
//! Kelvin-Voigt wall's from the scene's law; the pair study's numerics
//! from [`QuasiStaticOptions`](crate::pair::QuasiStaticOptions) and
//! [`DynamicOptions`](crate::pair::DynamicOptions); the packing's from
//! [`PackingSpec`](crate::solver::packing::PackingSpec). The pair study's spring,
//! [`PAIR_STIFFNESS`], is its own documented choice.
//!
//! [`Law`] holds the law as one of the crate's types; [`Law::visit`] hands it to a
//! [`LawVisitor`], whose generic method runs monomorphised for that type.

mod error;
mod law;
mod packing;
mod pair;
mod scene;
mod walls;

pub use crate::law::{Law, LawVisitor};
pub use error::SpecError;
pub use law::{BlendTable, KelvinVoigtTable, LawKind, LawSpec, MaxwellTable, RampKind, SinteringTable};
pub use packing::{DataPacking, MAX_SWEEP_WORK, MAX_SWEEPS, PackingSource, PackingTable, SizesKind};
pub use pair::{PAIR_STIFFNESS, PairContact, PairNumerics, PairParticles, PairProcess, PairSpec, PairStudy};
pub use scene::{
    ChartSpec, MAX_SERIES_ROWS, MAX_SNAPSHOTS, MAX_STEPS, MaterialTable, Model, ModelKind, NumericsTable,
    OutputTable, ProcessTable, QuasiStatic, Scene, SceneSpec,
};
pub use walls::{BoxTable, MotionKind, WallKelvinVoigtTable, WallLaw, WallLawKind, WallTable, WallsTable};

/// Solid density of the illustrative parameter set of `docs/model.md`, kg/m^3: the default
/// `[material] density` of a scene and `[particles] density` of a pair study.
const ILLUSTRATIVE_DENSITY: f64 = 5900.0;
