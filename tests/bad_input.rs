//! Bad input to every command but `sample` (tests/sample_cli.rs has those):
//! each case must exit with code 2 and one line on stderr that names the
//! parameter, without a panic and without running anything.

use std::path::PathBuf;
use std::process::Command;

fn metro(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(args)
        .output()
        .expect("metro runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-bad-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `args`, expects exit code 2 and a single stderr line containing
/// every one of `names`, and no output folder written.
fn rejects(args: &[&str], names: &[&str]) {
    let out = metro(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?} should exit 2; stderr: {err}"
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line:\n{err}");
    assert!(lines[0].starts_with("metro: "), "{args:?}: {err}");
    let lower = err.to_lowercase();
    assert!(
        !lower.contains("panick") && !lower.contains("internal error"),
        "{args:?}: {err}"
    );
    for n in names {
        assert!(
            err.contains(n),
            "{args:?}: message does not name {n:?}: {err}"
        );
    }
}

fn run_with(out: &str, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = ["run", "mutate-mix", "--quick", "--out", out]
        .iter()
        .map(|s| s.to_string())
        .collect();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

#[test]
fn bad_set_values_are_rejected_naming_the_key() {
    let d = tmp("set");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let cases: &[(&str, &[&str])] = &[
        // wrong types
        ("runs=abc", &["runs", "whole number"]),
        ("runs=1.5", &["runs", "whole number"]),
        ("runs=true", &["runs"]),
        ("runs=[1, 2]", &["runs"]),
        ("walk_width=\"wide\"", &["walk_width", "number"]),
        ("sweep=0.5", &["sweep", "list"]),
        ("sweep=[0.1, \"x\"]", &["sweep"]),
        ("runs.x=1", &["runs"]),
        // negative counts and out-of-range values
        ("runs=-1", &["runs", ">= 0"]),
        ("mutations=-5", &["mutations"]),
        ("runs=1", &["runs", "3..=100000"]),
        ("runs=1e30", &["runs"]),
        ("runs=99999999999999999999", &["runs"]),
        ("walk_width=0", &["walk_width", "> 0"]),
        ("walk_width=-0.1", &["walk_width", "> 0"]),
        ("walk_width=nan", &["walk_width"]),
        ("walk_width=inf", &["walk_width"]),
        ("panel_bins=0", &["panel_bins", "1..=10000"]),
        ("error_bins=0", &["error_bins", "2..=10000"]),
        ("mix_uniform=1.5", &["mix_uniform", "[0, 1]"]),
        ("mix_uniform=-0.1", &["mix_uniform", "[0, 1]"]),
        ("sweep=[2.0]", &["sweep", "[0, 1]"]),
        ("sweep=[]", &["sweep"]),
        ("ess_mutations=10", &["ess_mutations", "1000..="]),
        // unknown keys, also in an experiment's own section
        ("bogus=1", &["bogus", "unknown parameter"]),
        ("mutate-mix.bogus=1", &["bogus", "unknown parameter"]),
        ("mutate-mix.runs=x", &["runs"]),
        ("stability.bogus=1", &["stability", "bogus"]),
        ("mutate-mix=3", &["mutate-mix", "experiment"]),
        // unparsable --set
        ("noequals", &["--set", "key=value"]),
        ("=1", &["--set", "empty key"]),
        ("a..b=1", &["--set", "empty key"]),
        ("runs=3\nwalk_width=0", &["--set", "one line"]),
    ];
    for (set, names) in cases {
        rejects(&strs(&run_with(o, &["--set", set])), names);
    }
    assert!(!out.exists(), "a rejected run wrote {}", out.display());
}

#[test]
fn stability_parameters_are_checked() {
    let d = tmp("stab");
    let o = d.join("out");
    let o = o.to_str().unwrap();
    let cases: &[(&str, &[&str])] = &[
        ("runs=0", &["runs"]),
        ("bins=0", &["bins"]),
        ("peak_bins=0", &["peak_bins"]),
        ("mutations=-1", &["mutations"]),
        ("mix_uniform=2", &["mix_uniform"]),
        ("walk_width=0", &["walk_width"]),
        ("scales=[0.0]", &["scales"]),
        ("scales=[-1.0]", &["scales"]),
        ("scales=[inf]", &["scales"]),
        ("stiff_widths=[0.5]", &["stiff_widths"]),
        ("exp_rmin=0", &["exp_rmin"]),
        ("exp_rmin=1", &["exp_rmin", "exp_rmax"]),
        ("stuck_acceptance=1.5", &["stuck_acceptance"]),
        ("gap=[0.6, 0.4]", &["gap"]),
        ("gap=[0.4]", &["gap"]),
        ("rhat_limit=0.5", &["rhat_limit"]),
        ("extreme_ratio=2", &["extreme_ratio"]),
        ("l1_limit=-1", &["l1_limit"]),
    ];
    for (set, names) in cases {
        rejects(
            &[
                "run",
                "stability",
                "--quick",
                "--dry-run",
                "--out",
                o,
                "--set",
                set,
            ],
            names,
        );
    }
}

#[test]
fn bad_config_files_are_rejected() {
    let d = tmp("config");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let write = |name: &str, text: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            d.join("missing.toml").to_str().unwrap().into(),
            vec!["--config", "missing.toml"],
        ),
        (d.to_str().unwrap().into(), vec!["--config"]),
        (
            write("syntax.toml", b"runs = = 3\n"),
            vec!["--config", "line 1"],
        ),
        (
            write("syntax2.toml", b"runs = 3\n[mutate-mix\n"),
            vec!["--config", "line 2"],
        ),
        (
            write("binary.toml", &[0xff, 0xfe, 0x00, 0x80]),
            vec!["--config"],
        ),
        (write("type.toml", b"runs = \"many\"\n"), vec!["runs"]),
        (
            write("unknown.toml", b"[mutate-mix]\nrunz = 3\n"),
            vec!["runz", "unknown parameter"],
        ),
        (
            write("range.toml", b"[mutate-mix]\nwalk_width = -1.0\n"),
            vec!["walk_width"],
        ),
        (
            write("other.toml", b"[stability]\npeak_bins = 0\n"),
            vec!["stability", "peak_bins"],
        ),
        (
            write("scalar.toml", b"mutate-mix = 1\n"),
            vec!["mutate-mix"],
        ),
        (write("dup.toml", b"runs = 3\nruns = 4\n"), vec!["--config"]),
    ];
    for (path, names) in &cases {
        rejects(&strs(&run_with(o, &["--config", path])), names);
    }
    assert!(!out.exists());
}

#[test]
fn bad_command_lines_are_one_line_errors() {
    let d = tmp("cli");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let blocker = d.join("file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let under_file = blocker.join("out");
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["run", "nope", "--quick", "--out", o],
            vec!["nope", "mutate-mix"],
        ),
        (
            vec!["run", "all", "mutate-mix", "--quick", "--out", o],
            vec!["all"],
        ),
        (vec!["run", "--quick", "--out", o], vec!["NAMES"]),
        (
            run_with_ref(o, &["--threads", "0"]),
            vec!["--threads", "1..=1024"],
        ),
        (
            run_with_ref(o, &["--threads", "5000"]),
            vec!["--threads", "1..=1024"],
        ),
        (run_with_ref(o, &["--threads", "-2"]), vec!["--threads"]),
        (run_with_ref(o, &["--threads", "two"]), vec!["--threads"]),
        (run_with_ref(o, &["--seed", "-1"]), vec!["--seed"]),
        (run_with_ref(o, &["--seed", "1.5"]), vec!["--seed"]),
        (run_with_ref(o, &["--seed"]), vec!["--seed"]),
        (run_with_ref(o, &["--bogus"]), vec!["--bogus"]),
        (
            vec![
                "run",
                "mutate-mix",
                "--quick",
                "--out",
                under_file.to_str().unwrap(),
            ],
            vec!["--out"],
        ),
        (vec!["params", "nope"], vec!["nope", "mutate-mix"]),
        (vec!["params"], vec!["NAME"]),
        (vec!["params", "mutate-mix", "--bogus"], vec!["--bogus"]),
        (vec!["list", "extra"], vec!["extra"]),
        (
            vec!["bench", "--mutations", "5"],
            vec!["--mutations", ">= 1000"],
        ),
        (vec!["bench", "--mutations", "-5"], vec!["--mutations"]),
        (vec!["bench", "--mutations", "lots"], vec!["--mutations"]),
        (vec!["bench", "--seed", "x"], vec!["--seed"]),
        (vec!["bench", "--repeat", "0"], vec!["--repeat", ">= 1"]),
        (vec!["frobnicate"], vec!["frobnicate"]),
    ];
    for (args, names) in &cases {
        rejects(args, names);
    }
    assert!(!out.exists());
}

fn run_with_ref<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["run", "mutate-mix", "--quick", "--out", out];
    v.extend_from_slice(extra);
    v
}

/// The image set-up's film sides: a bad value, or a height whose 3:2 width
/// is out of range, is one line naming the key, before anything runs.
#[test]
fn bad_film_sides_are_rejected_naming_the_key() {
    let d = tmp("film");
    let o = d.join("out");
    let o = o.to_str().unwrap();
    for (set, names) in [
        ("setup.width=abc", &["setup.width"][..]),
        ("setup.width=0", &["setup.width", "8..=4096"][..]),
        ("setup.height=-3", &["setup.height"][..]),
        (
            "setup.height=3000",
            &["setup.height", "setup.width", "3:2"][..],
        ),
    ] {
        rejects(
            &["run", "motion-blur", "--quick", "--out", o, "--set", set],
            names,
        );
        assert!(!d.join("out").exists());
    }
}

#[test]
fn good_input_still_works_and_dry_run_runs_nothing() {
    let d = tmp("good");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let cfg = d.join("ok.toml");
    std::fs::write(&cfg, "[mutate-mix]\nruns = 4\n[stability]\nruns = 3\n").unwrap();
    let r = metro(&[
        "run",
        "mutate-mix",
        "--quick",
        "--out",
        o,
        "--config",
        cfg.to_str().unwrap(),
        "--set",
        "walk_width=0.2",
        "--dry-run",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    let v: toml::Table = toml::from_str(&text).expect("dry run prints TOML");
    assert_eq!(v["mutate-mix"]["runs"].as_integer(), Some(4));
    assert_eq!(v["mutate-mix"]["walk_width"].as_float(), Some(0.2));
    assert!(!out.exists(), "--dry-run wrote {}", out.display());
    // `metro params` output is a valid --config file for the same experiment.
    for name in ["mutate-mix", "stability"] {
        let p = metro(&["params", name, "--quick"]);
        assert!(p.status.success());
        let f = d.join(format!("{name}.toml"));
        std::fs::write(&f, &p.stdout).unwrap();
        let r = metro(&[
            "run",
            name,
            "--quick",
            "--dry-run",
            "--config",
            f.to_str().unwrap(),
        ]);
        assert!(
            r.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    assert!(metro(&["list"]).status.success());
    assert!(metro(&["--help"]).status.success());
    assert!(metro(&["run", "--help"]).status.success());
}

#[test]
fn bench_repeat_prints_every_run_and_the_best_and_median_so_far() {
    let r = metro(&[
        "bench",
        "--mutations",
        "1000",
        "--camera-samples",
        "0",
        "--repeat",
        "3",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&r.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let counts = if std::thread::available_parallelism().map_or(1, |n| n.get()) > 1 {
        2
    } else {
        1
    };
    // Rounds 2 and 3 each end with the summary so far.
    assert_eq!(lines.len(), 3 * counts + 2 * counts);
    for (k, s) in lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.get("best_of").is_some())
    {
        let threads = &s["threads"];
        let rates: Vec<f64> = lines[..k]
            .iter()
            .filter(|r| r.get("best_of").is_none() && &r["threads"] == threads)
            .map(|r| r["mutations_per_s"].as_f64().unwrap())
            .collect();
        assert_eq!(s["best_of"], rates.len(), "{s}");
        if rates.len() < 3 {
            continue;
        }
        let best = rates.iter().cloned().fold(f64::MIN, f64::max);
        assert_eq!(s["mutations_per_s"].as_f64(), Some(best));
        let median = s["median_mutations_per_s"].as_f64().unwrap();
        assert!(rates.iter().filter(|&&x| x <= median).count() >= 2);
        assert!(rates.iter().filter(|&&x| x >= median).count() >= 2);
    }
}

/// An experiment's folder blocked by a file is refused before anything
/// runs, naming the path; nothing is left behind.
#[test]
fn a_blocked_report_folder_is_refused_before_any_chain() {
    let dir = tmp("blocked");
    std::fs::write(dir.join("mutate-mix"), b"not a folder").unwrap();
    let d = dir.to_str().unwrap();
    let out = metro(&["run", "mutate-mix", "ergodicity", "--quick", "--out", d]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&dir.join("mutate-mix").display().to_string()),
        "{err}"
    );
    assert!(!err.contains("running"), "nothing may run: {err}");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("mutate-mix")],
        "{left:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// One failing experiment costs only its own report: the others are run
/// and written, the index lists what is on disk, the summary names the
/// failure and the exit code is non-zero. (A `sweep_vc` below the spot
/// lamp's hemisphere passes the parameter checks and fails in measure.)
#[test]
fn a_failing_experiment_does_not_stop_the_others() {
    let dir = tmp("keeps-going");
    let d = dir.to_str().unwrap();
    let out = metro(&[
        "run",
        "mutate-mix",
        "adaptive-photon",
        "ergodicity",
        "--quick",
        "--out",
        d,
        "--set",
        "adaptive-photon.sweep_vc=[1e-2, 1e-3, 1e-8]",
        "--set",
        "adaptive-photon.theta_vc=1e-2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("1 of 3 experiments failed") && err.contains("1e-8"),
        "{err}"
    );
    for name in ["mutate-mix", "ergodicity"] {
        assert!(
            dir.join(name).join("results.json").exists(),
            "{name} not written: {err}"
        );
    }
    assert!(!dir.join("adaptive-photon").exists());
    let index = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(
        index.contains("`mutate-mix`")
            && index.contains("`ergodicity`")
            && !index.contains("`adaptive-photon`"),
        "{index}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `metro report` checks what it reads as `run` checks what it is given:
/// a run of another experiment, or parameters outside their ranges, in a
/// well-formed `measurements.json` are one-line errors, exit 2.
#[test]
fn report_refuses_edited_measurements() {
    let dir = tmp("edited");
    let d = dir.to_str().unwrap();
    let out = metro(&["run", "mutate-mix", "--quick", "--out", d]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = dir.join("mutate-mix").join("measurements.json");
    let good = std::fs::read_to_string(&path).unwrap();
    for (edit, names) in [
        (
            good.replacen(
                "\"experiment\":\"mutate-mix\"",
                "\"experiment\":\"ergodicity\"",
                1,
            ),
            vec!["ergodicity"],
        ),
        (
            good.replacen("\"runs\":", "\"runs\":2,\"was\":", 1),
            vec!["runs"],
        ),
        // Shapes no run writes: the drawing's panic becomes one line.
        (
            {
                let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
                v["measurements"]["panels"] = serde_json::json!([]);
                v.to_string()
            },
            vec!["measurements.json", "cannot be drawn"],
        ),
    ] {
        assert_ne!(edit, good, "the edit must change the file");
        std::fs::write(&path, &edit).unwrap();
        rejects(&["report", "mutate-mix", "--from", d], &names);
    }
    // Drawing parameters are checked like any other, and only they may be set.
    std::fs::write(&path, &good).unwrap();
    for (set, names) in [
        ("exposure=-1", vec!["exposure"]),
        (
            "runs=3",
            vec!["runs", "not a drawing parameter", "metro run"],
        ),
    ] {
        rejects(&["report", "mutate-mix", "--from", d, "--set", set], &names);
    }
    rejects(
        &["report", "mutate-mix", "--from", d, "--scale", "9"],
        &["scale"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run estimated above an hour is refused before it starts unless `--yes`
/// says it is meant; the estimate scales the previous run in `--out`.
#[test]
fn a_run_estimated_above_an_hour_needs_yes() {
    let dir = tmp("cost");
    let d = dir.to_str().unwrap();
    let previous = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../reports/mutate-mix/measurements.json"
    );
    std::fs::create_dir_all(dir.join("mutate-mix")).unwrap();
    std::fs::copy(previous, dir.join("mutate-mix/measurements.json")).unwrap();
    let args = run_with(
        d,
        &["--set", "runs=100000", "--set", "mutations=10000000000"],
    );
    let started = std::time::Instant::now();
    rejects(&strs(&args), &["mutate-mix", "h", "--yes"]);
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "refused before any chain"
    );
    // The dry run shows the estimate as a TOML comment and still parses.
    let mut dry = args.clone();
    dry.push("--dry-run".into());
    let out = metro(&strs(&dry));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("# mutate-mix: estimated "), "{text}");
    assert!(text.parse::<toml::Table>().is_ok(), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
