//! The truths a run measures against: one reference per (scene, physics
//! switches), computed once and shared by every cell that needs it.

use crate::sampling::Switches;

/// A reference value.
#[derive(Clone, Debug, PartialEq)]
pub struct Truth {
    /// Radiance per channel.
    pub rgb: [f64; 3],
    /// Bound on the absolute error per channel.
    pub error: [f64; 3],
    /// Transmittance of the whole segment per channel.
    pub transmittance: [f64; 3],
    /// How it was obtained.
    pub how: String,
}

/// The physics switches as one key, `name=value;…`.
pub fn physics_key(sw: &Switches) -> String {
    sw.physics()
        .into_iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(";")
}
