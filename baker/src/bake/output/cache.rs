//! The input-hash cache: a second `bake` of an unchanged manifest does no work, and changing
//! one material rebakes only that material.
//!
//! The cache is one JSON file in the output folder, `.fiberlut-cache.json`, mapping each
//! material name to the hash of its resolved inputs and the blake3 hash of every file it
//! produced. A material is up to date when its input hash is unchanged and every recorded
//! output still exists with the recorded content hash (so a deleted or edited output is
//! rebaked). The cache itself is written atomically.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::io::atomic::write_atomic;

/// File name of the cache inside the output folder.
pub const CACHE_FILE: &str = ".fiberlut-cache.json";

/// One output file of a material.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputRecord {
    /// File name inside the output folder.
    pub file: String,
    /// blake3 of the file's bytes, hex.
    pub blake3: String,
}

/// What a material's last bake consumed and produced.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    pub input_hash: String,
    pub outputs: Vec<OutputRecord>,
}

/// The whole cache.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cache {
    pub version: u32,
    pub materials: BTreeMap<String, Entry>,
}

/// Cache layout version; a cache of another version is ignored (everything rebakes).
pub const CACHE_VERSION: u32 = 1;

/// blake3 of bytes, hex.
pub fn hash_hex(bytes: &[u8]) -> String {
    blake3::hash(bytes).to_hex().to_string()
}

impl Cache {
    /// Load the cache of `dir`, or an empty one if it is missing, unreadable or of another
    /// version (a damaged cache only costs a rebake).
    pub fn load(dir: &Path) -> Cache {
        std::fs::read(dir.join(CACHE_FILE))
            .ok()
            .and_then(|b| serde_json::from_slice::<Cache>(&b).ok())
            .filter(|c| c.version == CACHE_VERSION)
            .unwrap_or(Cache {
                version: CACHE_VERSION,
                materials: BTreeMap::new(),
            })
    }

    /// Whether `name` was baked from `input_hash` and all its outputs are intact.
    pub fn is_fresh(&self, dir: &Path, name: &str, input_hash: &str) -> bool {
        let Some(e) = self.materials.get(name) else {
            return false;
        };
        e.input_hash == input_hash
            && !e.outputs.is_empty()
            && e.outputs.iter().all(|o| {
                std::fs::read(dir.join(&o.file))
                    .map(|b| hash_hex(&b) == o.blake3)
                    .unwrap_or(false)
            })
    }

    /// Record a bake.
    pub fn record(&mut self, name: &str, entry: Entry) {
        self.materials.insert(name.to_string(), entry);
    }

    /// Forget materials no longer in the manifest.
    pub fn retain(&mut self, names: &[&str]) {
        self.materials.retain(|k, _| names.contains(&k.as_str()));
    }

    /// Write the cache atomically.
    pub fn save(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        write_atomic(&dir.join(CACHE_FILE), &text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn freshness_follows_inputs_and_outputs() {
        let dir = std::env::temp_dir().join(format!("fiberlut-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.flut"), b"table").unwrap();
        let mut c = Cache::load(&dir);
        assert!(!c.is_fresh(&dir, "a", "h1"));
        c.record(
            "a",
            Entry {
                input_hash: "h1".into(),
                outputs: vec![OutputRecord {
                    file: "a.flut".into(),
                    blake3: hash_hex(b"table"),
                }],
            },
        );
        c.save(&dir).unwrap();
        let c = Cache::load(&dir);
        assert!(c.is_fresh(&dir, "a", "h1"));
        assert!(!c.is_fresh(&dir, "a", "h2"));
        std::fs::write(dir.join("a.flut"), b"edited").unwrap();
        assert!(!c.is_fresh(&dir, "a", "h1"));
        std::fs::write(dir.join(CACHE_FILE), b"{not json").unwrap();
        assert!(Cache::load(&dir).materials.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
