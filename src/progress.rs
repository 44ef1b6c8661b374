//! Progress bars for the long phases (references, trials, the isolation
//! and canonical studies, the report, merge): an indicatif bar with its
//! rate and the time left, on stderr, only when the `mediabench` binary
//! has asked for them ([`enable`]) and stderr is a terminal. Elsewhere —
//! a CI log, a pipe, a test, a library caller — every bar is hidden and
//! nothing is written, so logs stay clean.
//!
//! Bars only count work; they never change what is computed.

use indicatif::{HumanCount, ProgressBar, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

static ENABLED: AtomicBool = AtomicBool::new(false);

/// Lets bars show (on a terminal). The binary calls it once at start.
pub fn enable(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// True when bars are drawn: enabled and stderr is a terminal.
pub fn shown() -> bool {
    ENABLED.load(Ordering::Relaxed) && std::io::stderr().is_terminal()
}

/// The bar of one phase: `len` units of work named `unit` (e.g. "trials"),
/// with the phase, position, rate and time left; hidden unless
/// [`shown`].
pub fn bar(phase: &str, len: u64, unit: &str) -> ProgressBar {
    styled(
        phase,
        len,
        &format!(
            "{{prefix:>10}} [{{bar:25}}] {{human_pos}}/{{human_len}} {unit}  {{rate}}/s  ETA {{eta}}"
        ),
    )
}

/// [`bar`] for work counted in bytes.
pub fn bytes(phase: &str, len: u64) -> ProgressBar {
    styled(
        phase,
        len,
        "{prefix:>10} [{bar:25}] {binary_bytes}/{binary_total_bytes}  {binary_bytes_per_sec}  ETA {eta}",
    )
}

fn styled(phase: &str, len: u64, template: &str) -> ProgressBar {
    if !shown() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{}", HumanCount(s.per_sec().round() as u64));
            })
            .progress_chars("=> "),
    );
    b.set_prefix(phase.to_string());
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_are_hidden_unless_enabled() {
        // Tests never enable bars: whatever stderr is, they stay hidden.
        assert!(bar("trials", 10, "trials").is_hidden());
        assert!(bytes("merge", 10).is_hidden());
    }
}
