//! Same seed → the same results.json, run to run and whatever the thread
//! count, for every experiment `metro list` names (so new experiments are
//! covered as they are registered). Timing is set aside by the documented
//! rule `metro::report::strip_timing`.
//!
//! This is the one test that runs every quick experiment (three times: one
//! thread, two threads, two threads again); other tests run single ones.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn metro(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(args)
        .output()
        .expect("metro runs")
}

fn experiments() -> Vec<String> {
    let out = metro(&["list"]);
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

fn run_all(dir: &Path, threads: &str) {
    let out = metro(&[
        "run",
        "all",
        "--quick",
        "--seed",
        "11",
        "--threads",
        threads,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "run all --threads {threads}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn results(dir: &Path, name: &str) -> Value {
    let text = std::fs::read_to_string(dir.join(name).join("results.json"))
        .unwrap_or_else(|e| panic!("{name}: no results.json: {e}"));
    let mut v: Value = serde_json::from_str(&text).unwrap();
    metro::report::strip_timing(&mut v);
    v
}

/// The first place two values differ, as a JSON path.
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for k in x.keys().chain(y.keys()) {
                let p = format!("{path}.{k}");
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => {
                        if let Some(d) = first_difference(u, v, &p) {
                            return Some(d);
                        }
                    }
                    _ => return Some(format!("{p}: present in only one")),
                }
            }
            None
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &format!("{path}[{i}]"))),
        _ if a == b => None,
        _ => Some(format!("{path}: {a} vs {b}")),
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-det-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn same_seed_same_results_across_runs_and_thread_counts() {
    let names = experiments();
    assert!(names.iter().any(|n| n == "mutate-mix"), "{names:?}");
    let (one, two, again) = (tmp("t1"), tmp("t2"), tmp("t2b"));
    run_all(&one, "1");
    run_all(&two, "2");
    run_all(&again, "2");
    let mut failures = Vec::new();
    for name in &names {
        let (a, b, c) = (
            results(&one, name),
            results(&two, name),
            results(&again, name),
        );
        assert!(
            a["series"].is_object() && a["claims"].is_array(),
            "{name}: {a}"
        );
        if let Some(d) = first_difference(&b, &c, "") {
            failures.push(format!("{name}, run to run with 2 threads: {d}"));
        }
        if let Some(d) = first_difference(&a, &b, "") {
            failures.push(format!("{name}, 1 vs 2 threads: {d}"));
        }
    }
    assert!(
        failures.is_empty(),
        "results differ (timing fields go by metro::report::is_timing_key):\n{}",
        failures.join("\n")
    );
}

/// The comparison can fail: a different seed changes the numbers.
#[test]
fn a_different_seed_is_detected() {
    let dir = tmp("seed");
    let mut vals = Vec::new();
    for seed in ["1", "2"] {
        let d = dir.join(seed);
        let out = metro(&[
            "run",
            "mutate-mix",
            "--quick",
            "--seed",
            seed,
            "--out",
            d.to_str().unwrap(),
            "--set",
            "runs=4",
            "--set",
            "sweep_runs=2",
            "--set",
            "mutations=20000",
        ]);
        assert!(out.status.success());
        let mut v = results(&d, "mutate-mix");
        v.as_object_mut().unwrap().remove("seed");
        vals.push(v);
    }
    assert!(first_difference(&vals[0], &vals[1], "").is_some());
}
