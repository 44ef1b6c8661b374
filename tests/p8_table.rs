//! P8 (docs/proposals.md §5): what POV-Ray's fixed 32768-entry media
//! table does to a frame, through the replay of its stream. Deterministic:
//! the table is fixed and the independent streams use fixed seeds. The
//! figures are printed to stderr; the assertions hold them to what the
//! table's structure implies, far from any sampling noise (each relation
//! holds with a margin of at least 5 standard errors at these sizes).
mod common;

use common::{config, plan, scene};
use mediabench::sampling::uniform::{pov_table, POV_TABLE_LEN};
use mediabench::sampling::{Plan, ProfileId, Seeded, Uniform, Workspace};
use std::io::Write as _;

/// POV-Ray's table read from entry `start + 1` on, wrapping.
struct Table(usize);

impl Uniform for Table {
    fn next(&mut self) -> f64 {
        self.0 = (self.0 + 1) % POV_TABLE_LEN;
        pov_table()[self.0]
    }
}

/// A frame of `n` pixels, one stream through all of them (red channel).
fn frame<U: Uniform>(p: &Plan, n: usize, mut rng: U) -> Vec<f64> {
    let mut ws = Workspace::new();
    (0..n)
        .map(|_| p.estimate(&mut rng, &mut ws).radiance[0])
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma) * (x - ma)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb) * (y - mb)).sum();
    cov / (va * vb).sqrt()
}

fn absemit(samples: &str) -> Plan {
    plan(
        &scene("absemit"),
        &config(ProfileId::Pov370, &[("method", "1"), ("samples", samples)]),
    )
}

fn note(s: String) {
    let _ = writeln!(std::io::stderr(), "P8: {s}");
}

/// Pixels that share table entries are correlated in proportion to the
/// entries they share. At 10 draws per pixel, pixel i and pixel i + 3277
/// read draws 32770 apart, i.e. 2 entries apart in the table: they share
/// 8 of their 10 entries. Neighbours share none.
#[test]
fn pixels_sharing_table_entries_are_correlated() {
    let p = absemit("10");
    let n = 200 * 200;
    let px = frame(&p, n, Table(0));
    let m = n - 3277;
    let shared = corr(&px[..m], &px[3277..3277 + m]);
    let neighbours = corr(&px[..n - 1], &px[1..]);
    // At 1 draw per pixel, pixel k + 32768 is pixel k.
    let p1 = absemit("1");
    let one = frame(&p1, n, Table(0));
    let wrap = corr(&one[..n - 32768], &one[32768..]);
    note(format!(
        "10 draws/pixel: corr(pixel i, pixel i+3277) = {shared:.4} (8 of 10 entries shared), \
         corr(i, i+1) = {neighbours:.4}; 1 draw/pixel: corr(i, i+32768) = {wrap:.4}"
    ));
    // 36,723 pairs: the standard error of a correlation is about 0.005.
    assert!((shared - 0.8).abs() < 0.05, "{shared}");
    assert!(neighbours.abs() < 0.05, "{neighbours}");
    assert!((wrap - 1.0).abs() < 1e-12, "{wrap}");
}

/// The spread of a frame's mean over start offsets into the table, against
/// independent streams. A 64×64 frame at one draw per pixel reads 4096
/// consecutive entries, a window of the table: its mean varies with the
/// offset about as an independent frame's does. A 200×200 frame reads the
/// whole table and 7232 entries more: whatever the offset, most of its
/// mean is the table's own, so its spread falls to √(7232/40000) of an
/// independent frame's; the rest of its error is the table's fixed error,
/// the same in every frame.
#[test]
fn a_frame_mean_over_start_offsets_against_independent_streams() {
    let p = absemit("1");
    for (n, label) in [(64 * 64, "64x64"), (200 * 200, "200x200")] {
        let offsets: Vec<f64> = (0..64)
            .map(|k| mean(&frame(&p, n, Table(k * 509))))
            .collect();
        let independent: Vec<f64> = (0..64)
            .map(|k| mean(&frame(&p, n, Seeded::new(1000 + k as u64))))
            .collect();
        let (so, si) = (std(&offsets), std(&independent));
        note(format!(
            "{label}: std of the frame mean over 64 start offsets {so:.3e}, over 64 independent streams {si:.3e} (ratio {:.3})",
            so / si
        ));
        if n < POV_TABLE_LEN {
            // Windows of the table behave like independent draws: the
            // ratio of two 64-sample standard deviations is within about
            // ±0.35 of 1 at 4 standard errors.
            assert!((so / si - 1.0).abs() < 0.4, "{label}: {so} against {si}");
        } else {
            // The whole-table part of the mean is the same at every offset;
            // only the 7232 extra entries vary, so the ratio is
            // √((n − 32768)/n) = 0.425 (±0.15 at 4 standard errors).
            let want = ((n - POV_TABLE_LEN) as f64 / n as f64).sqrt();
            assert!((so / si - want).abs() < 0.15, "{label}: {so} against {si}");
        }
    }
}

/// An animation restarts the table on every frame: a static scene's
/// frames are identical, so averaging frames (or motion blur over them)
/// removes no noise at all, while independent streams' average of 8 frames
/// has 1/√8 of one frame's pixel error.
#[test]
fn animation_frames_restart_the_table() {
    let p = absemit("1");
    let truth = 0.8 / 0.5 * (1.0 - (-0.5f64).exp());
    let n = 64 * 64;
    let rms =
        |v: &[f64]| (v.iter().map(|x| (x - truth).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
    let frames_pov: Vec<Vec<f64>> = (0..8).map(|_| frame(&p, n, Table(0))).collect();
    let frames_ind: Vec<Vec<f64>> = (0..8).map(|k| frame(&p, n, Seeded::new(77 + k))).collect();
    let avg = |fs: &[Vec<f64>]| -> Vec<f64> {
        (0..n)
            .map(|i| fs.iter().map(|f| f[i]).sum::<f64>() / fs.len() as f64)
            .collect()
    };
    let (one_pov, avg_pov) = (rms(&frames_pov[0]), rms(&avg(&frames_pov)));
    let (one_ind, avg_ind) = (rms(&frames_ind[0]), rms(&avg(&frames_ind)));
    note(format!(
        "animation, 64x64, 1 draw/pixel: pixel RMS error of one frame {one_pov:.4e}, of the average of 8 frames {avg_pov:.4e} (table restarted each frame); \
         independent streams {one_ind:.4e} -> {avg_ind:.4e} (ratio {:.3}, 1/sqrt 8 = 0.354)",
        avg_ind / one_ind
    ));
    assert!(frames_pov.iter().all(|f| f == &frames_pov[0]));
    assert_eq!(one_pov, avg_pov);
    // 4096 pixels: the ratio is 0.354 within a few percent.
    assert!((avg_ind / one_ind - 8f64.sqrt().recip()).abs() < 0.03);
}
