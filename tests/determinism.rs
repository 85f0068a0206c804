//! Same seed → the same measurements and verdicts, whatever the thread count
//! and whatever the cache holds, for every experiment `metro list` names (so
//! new experiments are covered as they are registered); and `metro report`
//! re-draws every report byte for byte from its saved measurements.
//!
//! What two runs must agree on is `metro::runner::reproducible`: the
//! measurements with every run time (`metro::curve::Seconds`) hidden, and
//! every verdict not marked as resting on the clock. This is the one test
//! that runs every quick experiment, twice: one thread with an empty cache,
//! then two threads with the cache the first run filled, so a result that
//! depends on the thread count or on whether the cache hit shows as a
//! difference (the two would have to cancel exactly to hide); other tests
//! run single ones.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn metro(args: &[&str], cache: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro"))
        .env("METRO_CACHE_DIR", cache)
        .args(args)
        .output()
        .expect("metro runs")
}

fn run_all(dir: &Path, threads: &str, cache: &Path) {
    let out = metro(
        &[
            "run",
            "all",
            "--quick",
            "--seed",
            "11",
            "--threads",
            threads,
            "--out",
            dir.to_str().unwrap(),
        ],
        cache,
    );
    assert!(
        out.status.success(),
        "run all --threads {threads}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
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

/// Every file of `a`, byte for byte equal to the same file in `b`.
fn same_files(a: &Path, b: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut names: Vec<PathBuf> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    names.sort();
    for f in names {
        let name = f.file_name().unwrap();
        match std::fs::read(b.join(name)) {
            Ok(other) if other == std::fs::read(&f).unwrap() => {}
            Ok(_) => out.push(format!("{} differs", f.display())),
            Err(_) => out.push(format!(
                "{} is missing from {}",
                name.to_string_lossy(),
                b.display()
            )),
        }
    }
    out
}

#[test]
fn same_seed_same_results_across_threads_and_caches_and_reports_redraw_byte_for_byte() {
    let entries = metro_experiments::all();
    let cache_a = tmp("cache-a");
    let (cold, warm) = (tmp("cold-1"), tmp("warm-2"));
    run_all(&cold, "1", &cache_a);
    run_all(&warm, "2", &cache_a);
    let mut failures = Vec::new();
    for e in &entries {
        let view = |dir: &Path| metro::runner::reproducible(e, &dir.join(e.name)).unwrap();
        if let Some(d) = first_difference(&view(&cold), &view(&warm), "") {
            failures.push(format!(
                "{}, cold cache 1 thread vs warm cache 2 threads: {d}",
                e.name
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "runs of one seed differ:\n{}",
        failures.join("\n")
    );

    // Re-drawing from the saved measurements gives the very same files.
    let redrawn = tmp("redrawn");
    let out = metro(
        &[
            "report",
            "all",
            "--from",
            warm.to_str().unwrap(),
            "--out",
            redrawn.to_str().unwrap(),
        ],
        &cache_a,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for e in &entries {
        failures.extend(same_files(&warm.join(e.name), &redrawn.join(e.name)));
    }
    assert!(
        failures.is_empty(),
        "metro report differs:\n{}",
        failures.join("\n")
    );
    for d in [cache_a, cold, warm, redrawn] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The comparison can fail: a different seed changes the numbers.
#[test]
fn a_different_seed_is_detected() {
    let dir = tmp("seed");
    let entries = metro_experiments::all();
    let e = entries.iter().find(|e| e.name == "mutate-mix").unwrap();
    let mut vals = Vec::new();
    for seed in ["1", "2"] {
        let d = dir.join(seed);
        let out = metro(
            &[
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
                "sweep_runs=3",
                "--set",
                "mutations=20000",
            ],
            &dir.join("cache"),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v = metro::runner::reproducible(e, &d.join("mutate-mix")).unwrap();
        v["measurements"].as_object_mut().unwrap().remove("seed");
        vals.push(v);
    }
    assert!(first_difference(&vals[0], &vals[1], "").is_some());
    let _ = std::fs::remove_dir_all(&dir);
}
