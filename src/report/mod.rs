//! Outputs: CSV tables, the manifest, charts and the report page. Nothing
//! below this module knows that reports exist.

pub mod columns;
pub mod layout;
pub mod manifest;
pub mod number;
pub mod stability;
pub mod tables;
