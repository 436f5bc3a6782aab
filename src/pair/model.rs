//! [`Model`]: which of the two time-stepping pair models solves a study.

/// Which two-particle model solves a run: [`quasi_static`](super::quasi_static) or
/// [`dynamic`](super::dynamic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Model {
    /// No inertia: the contact force equals the load at every instant (`"quasi-static"`).
    #[default]
    QuasiStatic,
    /// The two masses moved by a crate integrator (`"dynamic"`).
    Dynamic,
}

impl Model {
    /// Both models.
    pub const ALL: [Self; 2] = [Self::QuasiStatic, Self::Dynamic];

    /// The model of `name` (`"quasi-static"` or `"dynamic"`), `None` for another name.
    ///
    /// ```
    /// use sinterdem::pair::Model;
    /// assert_eq!(Model::from_name("dynamic"), Some(Model::Dynamic));
    /// assert_eq!(Model::from_name("static"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The model's name, as a configuration spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::QuasiStatic => "quasi-static",
            Self::Dynamic => "dynamic",
        }
    }
}
