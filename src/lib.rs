//! mediabench: a statistical test-and-benchmark harness for POV-Ray's
//! participating-media sampling methods.
//!
//! Data flows one way: experiment spec → plan → trials → records →
//! summaries → outputs. [`sampling`] is the core that every figure
//! measures; it knows nothing of reports.
pub mod bench;
pub mod canonical;
pub mod color;
pub mod compare;
pub mod coverage;
pub mod driver;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod fsutil;
pub mod input;
pub mod merge;
pub mod progress;
pub mod reference;
pub mod replay;
pub mod report;
pub mod sampling;
pub mod scene;
pub mod seed;
pub mod stats;
pub mod sum;
pub mod transmittance;
pub mod uniform;
