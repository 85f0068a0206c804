//! The one cache of expensive artefacts: reference images, photon
//! references.
//!
//! A hit returns exactly the bits a miss computes. The value is stored as JSON
//! (every f64 reads back to itself: serde_json's `float_roundtrip`), and a
//! miss returns the value *read back from its own serialisation*, so the two
//! paths cannot differ even in a NaN or a -0.0. The full key is stored inside
//! the file and compared on every read. Writes are atomic (temporary file,
//! then rename), so a killed run never leaves half a file. The folder is
//! `METRO_CACHE_DIR` when set, else the platform's cache folder.

use std::path::PathBuf;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The environment variable that moves the cache (tests point it at a fresh
/// folder so nothing an earlier run left can change their outcome).
pub const ENV: &str = "METRO_CACHE_DIR";

/// The cache folder: `$METRO_CACHE_DIR`, else `$XDG_CACHE_HOME/metro`,
/// `~/Library/Caches/metro` (macOS), `%LOCALAPPDATA%\metro` (Windows),
/// `~/.cache/metro`, else `<temp>/metro-cache`.
pub fn dir() -> PathBuf {
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(d) = env(ENV) {
        return d;
    }
    if let Some(d) = env("XDG_CACHE_HOME") {
        return d.join("metro");
    }
    if cfg!(target_os = "windows")
        && let Some(d) = env("LOCALAPPDATA")
    {
        return d.join("metro");
    }
    if let Some(home) = env("HOME") {
        return if cfg!(target_os = "macos") {
            home.join("Library/Caches/metro")
        } else {
            home.join(".cache/metro")
        };
    }
    std::env::temp_dir().join("metro-cache")
}

#[derive(Serialize, Deserialize)]
struct Stored<T> {
    key: String,
    value: T,
}

/// The value cached under (`kind`, `key`), or `compute()`'s, stored for next
/// time. `kind` names the file ("motion-blur-reference"); `key` must name
/// everything the value depends on (scene fingerprint, sizes, seed, version).
/// A cache that cannot be written only costs time next run.
pub fn get_or_compute<T: Serialize + DeserializeOwned>(
    kind: &str,
    key: &str,
    compute: impl FnOnce() -> Result<T>,
) -> Result<T> {
    get_or_compute_in(&dir(), kind, key, compute)
}

/// [`get_or_compute`] in the folder `dir`.
pub fn get_or_compute_in<T: Serialize + DeserializeOwned>(
    dir: &std::path::Path,
    kind: &str,
    key: &str,
    compute: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let path = dir.join(format!(
        "{kind}-{:016x}.json",
        crate::rng::fnv1a(key.as_bytes())
    ));
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Ok(stored) = serde_json::from_str::<Stored<T>>(&text)
        && stored.key == key
    {
        return Ok(stored.value);
    }
    let value = compute()?;
    let text = serde_json::to_string(&Stored {
        key: key.to_string(),
        value: &value,
    })
    .map_err(|e| Error::failed(format!("cache {kind}: {e}")))?;
    let Ok(Stored {
        value: read_back, ..
    }) = serde_json::from_str::<Stored<T>>(&text)
    else {
        // Not representable (a NaN where a number is expected): not cached,
        // and then a hit can never disagree with this value either.
        return Ok(value);
    };
    if let Some(parent) = path.parent()
        && std::fs::create_dir_all(parent).is_ok()
    {
        let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
        if std::fs::write(&tmp, &text).is_ok() && std::fs::rename(&tmp, &path).is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
    }
    Ok(read_back)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hit_returns_the_bits_a_miss_computed() {
        let d = std::env::temp_dir().join(format!("metro-cache-test-{}", std::process::id()));
        let values = vec![0.1 + 0.2, 1e-300, 5e-324, -0.0, 1e300, std::f64::consts::PI];
        let miss: Vec<f64> = get_or_compute_in(&d, "test", "key 1", || Ok(values.clone())).unwrap();
        let hit: Vec<f64> = get_or_compute_in(&d, "test", "key 1", || panic!("must hit")).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&miss), bits(&values));
        assert_eq!(bits(&hit), bits(&miss));
        // Another key is a miss.
        let other: Vec<f64> = get_or_compute_in(&d, "test", "key 2", || Ok(vec![2.0])).unwrap();
        assert_eq!(other, vec![2.0]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
