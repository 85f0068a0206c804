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

/// Fields every claim holds; `estimate` and `ci` come with any claim that
/// compares numbers.
pub const CLAIM_KEYS: [&str; 6] = [
    "claim",
    "status",
    "holds",
    "replicates",
    "evidence",
    "wall_clock",
];

/// A report folder's README.md and results.json, after checking that the
/// results hold every required field, that every claim is three-state with
/// its replicates (`holds` true exactly when the status is `holds`), that
/// measurements.json and params.toml are there, and that every image the
/// README shows (as `<img src="…">` or `![…](…)`) exists. Returns (readme,
/// results, images shown).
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
    for c in results["claims"].as_array().expect("claims") {
        for key in CLAIM_KEYS {
            assert!(
                c.get(key).is_some(),
                "{}: a claim lacks {key}: {c}",
                dir.display()
            );
        }
        let status = c["status"].as_str().expect("status is a string");
        assert!(
            ["holds", "fails", "unresolved"].contains(&status),
            "{}: status {status}",
            dir.display()
        );
        assert_eq!(c["holds"].as_bool(), Some(status == "holds"), "{c}");
        assert!(c["replicates"].as_u64().is_some_and(|n| n >= 1), "{c}");
        if let Some(ci) = c.get("ci") {
            let (lo, hi) = (ci[0].as_f64(), ci[1].as_f64());
            assert!(lo <= hi, "{}: ci {ci} of {c}", dir.display());
            assert!(c.get("estimate").is_some(), "{c}");
        }
    }
    assert!(
        dir.join("measurements.json").exists(),
        "{}: no measurements.json",
        dir.display()
    );
    assert!(
        dir.join("params.toml").exists(),
        "{}: no params.toml",
        dir.display()
    );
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
