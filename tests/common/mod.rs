//! Checks shared by the integration tests that run an experiment's report.

use std::path::Path;

use serde_json::Value;

/// Fields every `results.json` holds (DESIGN.md).
pub const RESULT_KEYS: [&str; 9] = [
    "experiment",
    "slides",
    "seed",
    "quick",
    "threads",
    "params",
    "elapsed_s",
    "claims",
    "series",
];

/// A report folder's README.md and results.json, after checking that the
/// results hold every required field and that every image the README shows
/// (as `<img src="…">` or `![…](…)`) exists. Returns (readme, results, images shown).
pub fn read_report(dir: &Path) -> (String, Value, usize) {
    let readme = std::fs::read_to_string(dir.join("README.md")).expect("README.md");
    let results: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("results.json")).expect("results.json"),
    )
    .expect("results.json is JSON");
    for key in RESULT_KEYS {
        assert!(
            results.get(key).is_some(),
            "{}: results.json lacks {key}",
            dir.display()
        );
    }
    let mut shown = 0;
    for part in readme
        .split("src=\"")
        .skip(1)
        .chain(readme.split("](").skip(1))
    {
        let file = part.split(['"', ')']).next().unwrap_or("");
        if file.ends_with(".png") {
            assert!(dir.join(file).exists(), "{}: missing {file}", dir.display());
            shown += 1;
        }
    }
    (readme, results, shown)
}
