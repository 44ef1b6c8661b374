//! Outputs: CSV tables, the manifest, charts and the report page. Nothing
//! below this module knows that reports exist.
//!
//! The report side reads a finished results directory only: [`data`]
//! loads its files into structs, [`charts`] draws them, [`headline`]
//! picks the headline figures, [`html`] and [`markdown`] lay out
//! report.html and report.md, and [`page`] writes them all.

pub mod canonical;
pub mod charts;
pub mod columns;
pub mod data;
pub mod defaults;
pub mod efficiency;
pub mod headline;
pub mod html;
pub mod layout;
pub mod manifest;
pub mod markdown;
pub mod number;
pub mod outputs;
pub mod page;
pub mod recap;
pub mod stability;
pub mod switching;
pub mod tables;
