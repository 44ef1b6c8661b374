//! `mediabench export`: a scene as a POV-Ray scene file (docs/engine.md §1).

use crate::cli::ExportArgs;
use anyhow::{Context, Result};
use mediabench::engine::{export, ExportOptions};
use mediabench::error::BadInput;
use mediabench::scene::catalogue;
use mediabench::scene::keywords::MediaSettings;

pub fn run(a: ExportArgs) -> Result<u8> {
    let scene = catalogue::resolve(&a.scene)?;
    let mut settings = MediaSettings::default();
    for s in &a.set {
        let (k, v) = s.split_once('=').ok_or_else(|| {
            BadInput(format!(
                "--set `{s}`: expected KEY=VALUE, e.g. samples=2,16"
            ))
        })?;
        settings
            .set(k.trim(), v.trim())
            .map_err(|e| BadInput(format!("--set `{s}`: {e}")))?;
    }
    let opts = ExportOptions {
        settings,
        pov_version: a
            .pov_version
            .parse()
            .map_err(|e: String| BadInput(format!("--pov-version: {e}")))?,
        camera_size: a.camera_size,
    };
    let text = export(&scene, &opts).map_err(|r| BadInput(r.to_string()))?;
    mediabench::fsutil::write_atomic(&a.pov, text.as_bytes())
        .with_context(|| format!("cannot write {}", a.pov.display()))?;
    println!("{}: wrote {}", scene.name, a.pov.display());
    Ok(0)
}
