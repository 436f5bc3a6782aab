//! The TOML schemas of the pair study and of solver scenes.

pub mod pair;
pub mod scene;
