//! mediabench: a statistical test-and-benchmark harness for POV-Ray's
//! participating-media sampling methods.
pub mod sampling;
