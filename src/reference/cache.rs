//! A file cache of references, so a nightly run does not recompute them.
//!
//! The key is the text `mediabench <version>`, the scene's `Debug` form,
//! the physics switches and the reference settings; its FNV-1a-64 hash
//! names the file, `<hash>.json`, in the caller's directory (suggested:
//! [`DEFAULT_DIR`]). The entry stores the full key text and is used only
//! when that text matches exactly, so a changed scene (or a hash collision)
//! can never return a stale value. Floats are stored as their bit
//! patterns beside the readable values, so a value read back is
//! bit-identical. Writes are atomic (`fsutil::write_atomic`).

use super::{Physics, Reference, Settings};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where the CLI keeps the cache unless told otherwise.
pub const DEFAULT_DIR: &str = "results/.cache/references";

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A cache key: its text and hash.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Key {
    pub text: String,
    pub hash: u64,
}

impl Key {
    /// The key of (scene, physics, settings) for this build: the version
    /// and a hash of the executable, so that a rebuilt reference code can
    /// never read a value an older build cached.
    pub fn new(scene: &Scene, physics: &Physics, settings: &Settings) -> Key {
        let text = format!(
            "mediabench {} build {}\nscene {:?}\nphysics {:?}\nsettings {:?}\n",
            env!("CARGO_PKG_VERSION"),
            crate::fsutil::build_id().unwrap_or_default(),
            scene,
            physics,
            settings
        );
        let hash = fnv1a64(text.as_bytes());
        Key { text, hash }
    }

    /// The entry's file name.
    pub fn file_name(&self) -> String {
        format!("{:016x}.json", self.hash)
    }
}

#[derive(Serialize, Deserialize)]
struct Bits {
    value: [u64; 3],
    error: [u64; 3],
    transmittance: [u64; 3],
    transmittance_error: [u64; 3],
}

#[derive(Serialize, Deserialize)]
struct Entry {
    key: String,
    reference: Reference,
    bits: Bits,
}

fn to_bits(v: [f64; 3]) -> [u64; 3] {
    v.map(f64::to_bits)
}

fn from_bits(v: [u64; 3]) -> [f64; 3] {
    v.map(f64::from_bits)
}

/// A directory of cached references.
#[derive(Clone, Debug)]
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    /// A cache in `dir` (created on the first write).
    pub fn new(dir: impl AsRef<Path>) -> Cache {
        Cache {
            dir: dir.as_ref().to_path_buf(),
        }
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The path of `key`'s entry.
    pub fn path(&self, key: &Key) -> PathBuf {
        self.dir.join(key.file_name())
    }

    /// The cached reference for `key`, if an entry with exactly this key
    /// exists and reads back.
    pub fn get(&self, key: &Key) -> Option<Reference> {
        let text = std::fs::read_to_string(self.path(key)).ok()?;
        let e: Entry = serde_json::from_str(&text).ok()?;
        if e.key != key.text {
            return None;
        }
        let mut r = e.reference;
        r.value = from_bits(e.bits.value);
        r.error = from_bits(e.bits.error);
        r.transmittance = from_bits(e.bits.transmittance);
        r.transmittance_error = from_bits(e.bits.transmittance_error);
        Some(r)
    }

    /// Stores `r` under `key`, atomically.
    pub fn put(&self, key: &Key, r: &Reference) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let e = Entry {
            key: key.text.clone(),
            reference: r.clone(),
            bits: Bits {
                value: to_bits(r.value),
                error: to_bits(r.error),
                transmittance: to_bits(r.transmittance),
                transmittance_error: to_bits(r.transmittance_error),
            },
        };
        let json = serde_json::to_string_pretty(&e).map_err(std::io::Error::other)?;
        crate::fsutil::write_atomic(&self.path(key), json.as_bytes())
    }
}
