//! Statistics over trials: per-cell accumulators, summaries and their
//! confidence intervals.

pub mod accum;
pub mod sum;
pub mod summary;

pub use accum::CellAccumulator;
pub use summary::CellSummary;
