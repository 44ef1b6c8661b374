//! The sampling core.
pub mod chi2;
