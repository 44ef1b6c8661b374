//! Merging the shards of a run (`mediabench run --shard I/N`) back into the
//! single-machine result: every file of the registry
//! ([`crate::report::outputs`]) is combined as its `merge` entry says.
//!
//! Shard I of N owns the cells whose unsharded index is ≡ I−1 (mod N), in
//! index order, so the k-th cell of shard I is cell (I−1) + k·N. Merging
//! interleaves the per-cell rows back into index order; the result is byte
//! for byte what one unsharded run with the same binary writes. The
//! references table is sorted by (scene, physics), so its merge is a sorted
//! union.

use crate::report::layout;
use crate::report::manifest::Manifest;
use crate::report::outputs::{self, Merge};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// The directories do not form one complete set of shards.
    #[error("{0}")]
    Input(String),
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> MergeError + '_ {
    move |source| MergeError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// One shard's directory and manifest.
struct ShardDir {
    dir: PathBuf,
    manifest: Manifest,
    index: usize,
    count: usize,
}

fn read_shard(dir: &Path) -> Result<ShardDir, MergeError> {
    let p = dir.join(layout::MANIFEST);
    let text = std::fs::read_to_string(&p).map_err(io(&p))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| {
        MergeError::Input(format!("{}: not a mediabench manifest: {e}", p.display()))
    })?;
    let shard = manifest.shard.clone().ok_or_else(|| {
        MergeError::Input(format!(
            "{}: not a shard (run with --shard I/N)",
            dir.display()
        ))
    })?;
    let (i, n) = shard
        .split_once('/')
        .and_then(|(i, n)| Some((i.parse().ok()?, n.parse().ok()?)))
        .ok_or_else(|| MergeError::Input(format!("{}: bad shard `{shard}`", p.display())))?;
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        manifest,
        index: i,
        count: n,
    })
}

/// A CSV file read line by line: its header, then one line at a time,
/// with the line's first field (its cell) at hand. Memory is one line.
struct Lines {
    path: PathBuf,
    r: std::io::BufReader<std::fs::File>,
    header: String,
    /// The current line, without its line break; `None` at the end.
    line: Option<String>,
}

impl Lines {
    /// Opens `path`; `None` when it does not exist.
    fn open(path: &Path) -> Result<Option<Lines>, MergeError> {
        let f = match std::fs::File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io(path)(e)),
        };
        let mut l = Lines {
            path: path.to_path_buf(),
            r: std::io::BufReader::with_capacity(1 << 16, f),
            header: String::new(),
            line: None,
        };
        l.advance()?;
        l.header = l.line.take().unwrap_or_default();
        l.advance()?;
        Ok(Some(l))
    }

    /// Moves to the next line.
    fn advance(&mut self) -> Result<(), MergeError> {
        use std::io::BufRead;
        let mut buf = self.line.take().unwrap_or_default();
        buf.clear();
        if self.r.read_line(&mut buf).map_err(io(&self.path))? == 0 {
            return Ok(());
        }
        while buf.ends_with('\n') || buf.ends_with('\r') {
            buf.pop();
        }
        self.line = Some(buf);
        Ok(())
    }

    /// The current line's cell.
    fn cell(&self) -> Option<&str> {
        self.line.as_deref().map(first_field)
    }
}

/// The first CSV field of a line, unquoted when it is quoted (cell ids may
/// hold commas). A doubled quote inside is left doubled: ids are compared
/// with ids read the same way.
fn first_field(line: &str) -> &str {
    if let Some(rest) = line.strip_prefix('"') {
        let b = rest.as_bytes();
        let mut i = 0;
        while i < b.len() {
            if b[i] == b'"' {
                if b.get(i + 1) == Some(&b'"') {
                    i += 2;
                    continue;
                }
                return &rest[..i];
            }
            i += 1;
        }
        rest
    } else {
        line.split(',').next().unwrap_or("")
    }
}

/// Merges complete shard directories into `out` (written atomically).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Manifest, MergeError> {
    if dirs.is_empty() {
        return Err(MergeError::Input("no shard directories given".into()));
    }
    let mut shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    shards.sort_by_key(|s| s.index);
    let n = shards[0].count;
    let first = &shards[0].manifest;
    for s in &shards {
        let m = &s.manifest;
        if s.count != n
            || m.experiment_hash != first.experiment_hash
            || m.overrides != first.overrides
            || m.mediabench_version != first.mediabench_version
            || m.master_seed != first.master_seed
            || m.trials_per_cell != first.trials_per_cell
            || m.plan_hash != first.plan_hash
        {
            return Err(MergeError::Input(format!(
                "{} does not belong with {}: shards must come from one experiment, with the same overrides (seed, trials, profile, scenes) and mediabench version",
                s.dir.display(),
                shards[0].dir.display()
            )));
        }
        if m.build_id != first.build_id {
            return Err(MergeError::Input(format!(
                "{} ran build {} but {} ran build {}: every shard must run the same binary (build once, copy it to every machine)",
                s.dir.display(),
                m.build_id.as_deref().unwrap_or("unknown"),
                shards[0].dir.display(),
                first.build_id.as_deref().unwrap_or("unknown")
            )));
        }
    }
    let indices: Vec<usize> = shards.iter().map(|s| s.index).collect();
    if indices != (1..=n).collect::<Vec<_>>() {
        return Err(MergeError::Input(format!(
            "shards of {n} needed, got {indices:?}"
        )));
    }
    let total = first.cells_total;
    let staging = layout::RunLayout::new(out);
    staging.prepare().map_err(io(&staging.staging))?;
    // Every file the registry declares, combined as it says; a file no
    // shard has is not written, one that some shards lack is an error.
    // The bar counts the bytes of the shards' files to combine.
    let size: u64 = outputs::FILES
        .iter()
        .filter(|f| matches!(f.merge, Merge::Interleave | Merge::SortedUnion))
        .flat_map(|f| shards.iter().map(move |s| s.dir.join(f.name)))
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum();
    let bar = crate::progress::bytes("merge", size);
    let result = (|| -> Result<(), MergeError> {
        let ids = cell_ids(&shards, total)?;
        for f in outputs::FILES {
            match f.merge {
                Merge::Interleave => {
                    interleave(&shards, &ids, f.name, &staging.staged(f.name), &bar)?
                }
                Merge::SortedUnion => {
                    union_sorted(&shards, f.name, &staging.staged(f.name))?;
                    bar.inc(
                        shards
                            .iter()
                            .filter_map(|s| std::fs::metadata(s.dir.join(f.name)).ok())
                            .map(|m| m.len())
                            .sum(),
                    );
                }
                // The manifest and the report are written below; a
                // comparison made in a shard directory does not carry over.
                Merge::Rebuilt | Merge::NotSharded => {}
            }
        }
        Ok(())
    })();
    bar.finish_and_clear();
    if let Err(e) = result {
        staging.abandon();
        return Err(e);
    }
    let mut m = first.clone();
    m.shard = None;
    m.run_options.remove("--shard");
    m.run_options.remove("--out");
    m.cells = shards.iter().map(|s| s.manifest.cells).sum();
    m.start_unix = shards
        .iter()
        .map(|s| s.manifest.start_unix)
        .fold(f64::INFINITY, f64::min);
    m.end_unix = shards
        .iter()
        .map(|s| s.manifest.end_unix)
        .fold(0.0, f64::max);
    m.wall_seconds = shards
        .iter()
        .map(|s| s.manifest.wall_seconds)
        .fold(0.0, f64::max);
    m.peak_rss_bytes = shards
        .iter()
        .filter_map(|s| s.manifest.peak_rss_bytes)
        .max();
    m.host = shards
        .iter()
        .map(|s| s.manifest.host.clone())
        .collect::<Vec<_>>()
        .join(",");
    let p = staging.staged(layout::MANIFEST);
    crate::fsutil::write_atomic(&p, &serde_json::to_vec_pretty(&m).expect("serialises"))
        .map_err(io(&p))?;
    // The merged directory's report, as `mediabench run` writes one.
    if let Err(e) = crate::report::page::write(&staging.staging) {
        staging.abandon();
        return Err(MergeError::Io {
            path: staging.staging.clone(),
            source: std::io::Error::other(format!("writing the report: {e}")),
        });
    }
    staging.commit().map_err(io(out))?;
    Ok(m)
}

/// Interleaves the per-cell blocks of `file` from every shard into cell
/// index order, streaming: memory is one line per shard. Files that no
/// shard has are skipped; a file some shards lack is an error.
fn interleave(
    shards: &[ShardDir],
    ids: &[String],
    file: &str,
    out: &Path,
    bar: &indicatif::ProgressBar,
) -> Result<(), MergeError> {
    use std::io::Write;
    let parts: Vec<Option<Lines>> = shards
        .iter()
        .map(|s| Lines::open(&s.dir.join(file)))
        .collect::<Result<_, _>>()?;
    if parts.iter().all(Option::is_none) {
        return Ok(());
    }
    if parts.iter().any(Option::is_none) {
        return Err(MergeError::Input(format!(
            "{file} is missing from some shards"
        )));
    }
    let mut parts: Vec<Lines> = parts.into_iter().map(Option::unwrap).collect();
    let header = parts[0].header.clone();
    if parts.iter().any(|p| p.header != header) {
        return Err(MergeError::Input(format!(
            "{file} has different columns in different shards"
        )));
    }
    let n = shards.len();
    // Cells absent from a file (timing.csv skips rejected cells) are found
    // by their id in summary.csv's order; every shard's blocks are in its
    // own cell order, so walk the cell indices and copy the owning shard's
    // lines while their cell is the one due.
    let mut w = crate::fsutil::AtomicWriter::create(out).map_err(io(out))?;
    writeln!(w, "{header}").map_err(io(out))?;
    bar.inc(header.len() as u64 + 1);
    for (index, id) in ids.iter().enumerate() {
        let part = &mut parts[index % n];
        let mut bytes = 0;
        while part.cell() == Some(id.as_str()) {
            let line = part.line.as_deref().expect("a current line");
            w.write_all(line.as_bytes()).map_err(io(out))?;
            w.write_all(b"\n").map_err(io(out))?;
            bytes += line.len() as u64 + 1;
            part.advance()?;
        }
        bar.inc(bytes);
    }
    for (s, part) in parts.iter().enumerate() {
        if part.line.is_some() {
            return Err(MergeError::Input(format!(
                "{file} of {} has rows for cells the shard does not own",
                shards[s].dir.display()
            )));
        }
    }
    w.finish().map_err(io(out))
}

/// The cell id of every unsharded cell index, from the shards' summaries.
fn cell_ids(shards: &[ShardDir], total: usize) -> Result<Vec<String>, MergeError> {
    let n = shards.len();
    let mut per: Vec<Vec<String>> = Vec::new();
    for s in shards {
        let p = s.dir.join(layout::SUMMARY);
        let mut lines = Lines::open(&p)?
            .ok_or_else(|| MergeError::Input(format!("{}: no summary.csv", s.dir.display())))?;
        let mut ids: Vec<String> = Vec::new();
        while let Some(cell) = lines.cell() {
            if ids.last().map(String::as_str) != Some(cell) {
                ids.push(cell.to_string());
            }
            lines.advance()?;
        }
        per.push(ids);
    }
    let all: usize = per.iter().map(Vec::len).sum();
    let mut ids = Vec::with_capacity(all);
    for index in 0..all.min(total) {
        let (s, k) = (index % n, index / n);
        let id = per[s].get(k).cloned().ok_or_else(|| {
            MergeError::Input(format!(
                "{}: summary.csv has too few cells",
                shards[s].dir.display()
            ))
        })?;
        ids.push(id);
    }
    Ok(ids)
}

/// Merges a table sorted by its full line: the sorted union of all shards'
/// rows.
fn union_sorted(shards: &[ShardDir], file: &str, out: &Path) -> Result<(), MergeError> {
    let mut header = None;
    let mut rows: BTreeMap<String, ()> = BTreeMap::new();
    for s in shards {
        let p = s.dir.join(file);
        let text = std::fs::read_to_string(&p).map_err(io(&p))?;
        let mut lines = text.lines();
        let h = lines.next().unwrap_or_default().to_string();
        if header.get_or_insert(h.clone()) != &h {
            return Err(MergeError::Input(format!(
                "{file} has different columns in different shards"
            )));
        }
        for l in lines {
            rows.insert(l.to_string(), ());
        }
    }
    let mut text = header.unwrap_or_default();
    text.push('\n');
    for r in rows.keys() {
        text.push_str(r);
        text.push('\n');
    }
    crate::fsutil::write_atomic(out, text.as_bytes()).map_err(io(out))
}
