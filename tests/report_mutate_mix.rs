//! `metro run mutate-mix --quick` writes a complete report, atomically.

mod common;

use std::process::Command;

#[test]
fn quick_run_writes_figures_results_and_index() {
    let out = std::env::temp_dir().join(format!("metro-test-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_metro"))
        .args([
            "run",
            "mutate-mix",
            "--quick",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let dir = out.join("mutate-mix");
    for f in [
        "README.md",
        "results.json",
        "slide27.png",
        "slide27.svg",
        "slide28.png",
        "l1_vs_time.png",
        "l1_vs_time.svg",
        "l1_vs_mutations.png",
        "sweep_l1_vs_ratio.png",
        "sweep_l1_vs_time.png",
    ] {
        let len = std::fs::metadata(dir.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{f} missing or tiny ({len} bytes)");
    }
    let (md, v, _) = common::read_report(&dir);
    assert_eq!(v["experiment"], "mutate-mix");
    assert_eq!(v["quick"], true);
    let claims = v["claims"].as_array().unwrap();
    assert!(claims.len() >= 4);
    for c in claims {
        assert!(c["holds"].is_boolean() && c["claim"].is_string() && c["evidence"].is_string());
    }
    let curve = v["series"]["error_vs_time:mix"].as_array().unwrap();
    assert!(curve.len() > 5);
    assert!(
        curve
            .windows(2)
            .all(|w| w[1][0].as_f64() >= w[0][0].as_f64()),
        "time increases"
    );
    assert!(md.contains("### Verdicts") && md.contains("slide27.png"));
    // Slide 27's own comparison is a verdict.
    assert!(
        claims
            .iter()
            .any(|c| c["claim"].as_str().unwrap().starts_with("Slide 27")),
        "no slide-27 verdict"
    );
    let index = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(index.contains("mutate-mix/README.md"));
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_failed_run_leaves_the_previous_report_untouched() {
    let out = std::env::temp_dir().join(format!("metro-test-report-fail-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "mutate-mix",
            "--quick",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(&args)
            .output()
            .unwrap()
    };
    assert!(run(&[]).status.success());
    let before = std::fs::read(out.join("mutate-mix/results.json")).unwrap();
    let bad = run(&["--set", "runs=-3"]);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(
        std::fs::read(out.join("mutate-mix/results.json")).unwrap(),
        before
    );
    let _ = std::fs::remove_dir_all(&out);
}
