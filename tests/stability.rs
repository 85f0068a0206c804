//! The numerical-stability cases are facts a correct sampler must satisfy at
//! any size: at `--quick` none of them may fail (statistical ones may stay
//! unresolved). Each case shows its own broken variant failing (the naive
//! wrap, the unguarded splat, the fixed-width walk on a stiff peak), so this
//! test guards the sampler, not the cases.

use std::process::Command;

use serde_json::Value;

#[test]
fn no_stability_case_fails_at_quick_size() {
    let dir = std::env::temp_dir().join(format!("metro-test-stability-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_metro"))
        .env("METRO_CACHE_DIR", dir.join("cache"))
        .args(["run", "stability", "--quick", "--out"])
        .arg(&dir)
        .output()
        .expect("metro runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("stability/results.json")).unwrap();
    let results: Value = serde_json::from_str(&text).unwrap();
    let claims = results["claims"].as_array().unwrap();
    assert!(claims.len() >= 7, "{} claims", claims.len());
    let failing: Vec<&str> = claims
        .iter()
        .filter(|c| c["status"] == "fails")
        .map(|c| c["claim"].as_str().unwrap())
        .collect();
    assert!(failing.is_empty(), "failing stability cases: {failing:#?}");
    let _ = std::fs::remove_dir_all(&dir);
}
