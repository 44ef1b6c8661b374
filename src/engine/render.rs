//! One render by a POV-Ray binary with the oracle's command line
//! (docs/oracle.md §2, docs/engine.md §2): one thread, one render block,
//! no anti-aliasing, a 16-bit PNG at gamma 1, statistics on.

use crate::replay::read_png16;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A finished render: its codes and the statistics POV-Ray printed.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    pub width: usize,
    pub height: usize,
    /// 16-bit codes per pixel, raster order.
    pub codes: Vec<[u16; 3]>,
    /// "Media Samples": every media draw of the image, shadow rays included.
    pub media_samples: u64,
    /// "Media Intervals".
    pub media_intervals: u64,
    /// POV-Ray's own "Trace Time", 1 ms resolution.
    pub trace: Duration,
    /// Wall time of the whole process.
    pub wall: Duration,
    /// Set when POV-Ray exited abnormally after writing the whole image
    /// and its statistics (3.7.0.10 crashes on shutdown after rendering
    /// atmospheric media): how it exited.
    pub exit_note: Option<String>,
}

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("cannot start {binary}: {source}")]
    Spawn {
        binary: String,
        source: std::io::Error,
    },
    #[error("{binary} failed on {scene}:\n{log}")]
    Failed {
        binary: String,
        scene: String,
        log: String,
    },
    #[error("{0}")]
    Output(String),
}

/// The command line of a render of `scene` into `out`, `w`×`h` pixels.
pub fn command(binary: &Path, scene: &Path, out: &Path, w: usize, h: usize) -> Command {
    let mut cmd = Command::new(binary);
    if let Some(dir) = scene.parent() {
        cmd.current_dir(dir).arg(format!("+L{}", dir.display()));
    }
    cmd.arg(format!("+I{}", scene.display()))
        .arg(format!("+O{}", out.display()))
        .args(["+FN16", &format!("+W{w}"), &format!("+H{h}")])
        .arg(format!("+BS{}", w.max(h)))
        .args([
            "-A",
            "-D",
            "+WT1",
            "+V",
            "File_Gamma=1.0",
            "Display_Gamma=1.0",
        ]);
    cmd
}

/// Renders `scene` (a .pov file) at `w`×`h` with `binary`, writing the
/// PNG to `out`, plus any extra options (e.g. `Declare=`).
pub fn render(
    binary: &Path,
    scene: &Path,
    out: &Path,
    w: usize,
    h: usize,
    extra: &[String],
) -> Result<Render, RenderError> {
    let start = Instant::now();
    let output = command(binary, scene, out, w, h)
        .args(extra)
        .output()
        .map_err(|source| RenderError::Spawn {
            binary: binary.display().to_string(),
            source,
        })?;
    let wall = start.elapsed();
    let log = String::from_utf8_lossy(&output.stderr).into_owned()
        + &String::from_utf8_lossy(&output.stdout);
    let finished = out.is_file() && log.contains("Render Time:");
    if !finished || (!output.status.success() && output.status.code().is_some()) {
        let tail: Vec<&str> = log.lines().rev().take(12).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(RenderError::Failed {
            binary: binary.display().to_string(),
            scene: scene.display().to_string(),
            log: format!("{}\n{}", output.status, tail.join("\n")),
        });
    }
    let exit_note = (!output.status.success()).then(|| {
        format!(
            "POV-Ray {} after writing the image and its statistics",
            output.status
        )
    });
    let stat = |name: &str| -> Result<u64, RenderError> {
        log.lines()
            .find_map(|l| {
                let i = l.find(name)?;
                l[i + name.len()..].split_whitespace().next()?.parse().ok()
            })
            .ok_or_else(|| {
                RenderError::Output(format!("no `{name}` in POV-Ray's statistics:\n{log}"))
            })
    };
    let (rw, rh, codes) = read_png16(out).map_err(|e| RenderError::Output(e.to_string()))?;
    if (rw, rh) != (w, h) {
        return Err(RenderError::Output(format!(
            "{}: {rw}x{rh} pixels, expected {w}x{h}",
            out.display()
        )));
    }
    Ok(Render {
        width: w,
        height: h,
        codes,
        media_samples: stat("Media Samples:").unwrap_or(0),
        media_intervals: stat("Media Intervals:").unwrap_or(0),
        trace: trace_time(&log).unwrap_or_default(),
        wall,
        exit_note,
    })
}

/// POV-Ray's "Trace Time: 0 hours 0 minutes 0 seconds (0.004 seconds)".
fn trace_time(log: &str) -> Option<Duration> {
    let l = log.lines().find(|l| l.contains("Trace Time:"))?;
    let inner = l.rsplit_once('(')?.1.split_whitespace().next()?;
    Some(Duration::from_secs_f64(inner.parse().ok()?))
}

/// The binary's version line (`povray --version`'s first line naming
/// POV-Ray), or why it has none.
pub fn version(binary: &Path) -> Result<String, RenderError> {
    let output = Command::new(binary)
        .arg("--version")
        .output()
        .map_err(|source| RenderError::Spawn {
            binary: binary.display().to_string(),
            source,
        })?;
    let log = String::from_utf8_lossy(&output.stdout).into_owned()
        + &String::from_utf8_lossy(&output.stderr);
    log.lines()
        .find(|l| l.contains("POV-Ray"))
        .map(|l| l.trim().to_string())
        .ok_or_else(|| {
            RenderError::Output(format!("{}: no version line:\n{log}", binary.display()))
        })
}

/// The binary's checksum: FNV-1a (64-bit) of its bytes, as hex. (A
/// wrapper script's checksum is the script's.)
pub fn checksum(binary: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(binary)?;
    Ok(format!(
        "fnv1a64:{:016x}",
        crate::reference::cache::fnv1a64(&bytes)
    ))
}

/// `name` as a path: itself when it names a file, else searched on PATH.
pub fn find_binary(name: &str) -> Option<PathBuf> {
    let p = Path::new(name);
    if name.contains('/') {
        return p.is_file().then(|| p.to_path_buf());
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(name))
            .find(|c| c.is_file())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_time_is_read_from_the_statistics() {
        let log = "Render Time:\n  Photon Time:      No photons\n  Radiosity Time:   No radiosity\n  Trace Time:       0 hours  0 minutes  0 seconds (0.004 seconds)\n";
        assert_eq!(trace_time(log), Some(Duration::from_millis(4)));
        assert_eq!(trace_time("nothing"), None);
    }
}
