//! POV-Ray itself as the renderer under test (docs/engine.md): a scene
//! exported as a .pov file (`export`), rendered by a POV-Ray binary with
//! the oracle's command line (`render`), and checked against the model's
//! replay of the same render (`verify`); engine cells of a run, their
//! pixels as trials (`cells`).

pub mod cells;
pub mod export;
pub mod render;
pub mod verify;

pub use export::{export, ExportOptions, Refusal, CAMERA_SIZE};
pub use render::{checksum, find_binary, render, version, Render, RenderError};
