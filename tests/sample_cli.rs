//! `metro sample`, the coursework playground, through the binary.

use std::process::Command;

fn metro(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro"))
        .args(args)
        .output()
        .expect("metro runs")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-sample-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn sample_writes_the_documented_json_and_plot() {
    let d = tmp("json");
    let (j, png) = (d.join("out.json"), d.join("out.png"));
    let out = metro(&[
        "sample",
        "--target",
        "(x-0.5)^2",
        "--domain",
        "0,1",
        "--steps",
        "200000",
        "--chains",
        "3",
        "--bins",
        "50",
        "--json",
        j.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&j);
    for key in [
        "steps",
        "chains",
        "acceptance_rate",
        "acceptance_by_mutation",
        "edges",
        "density",
        "reference_density",
        "l1_error",
        "ess",
        "rhat",
        "rank_rhat",
        "rank_rhat_bulk",
        "rank_rhat_folded",
        "bulk_ess",
        "tail_ess",
        "trace_stride",
        "trace_draws",
        "batches_per_chain",
        "worst_bin",
        "flagged_by",
        "elapsed_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // √(200,000) batches per chain; the slide mix mixes: nothing flagged.
    assert_eq!(v["batches_per_chain"], 447);
    assert_eq!(v["flagged_by"].as_array().unwrap().len(), 0, "{v}");
    let rank = v["rank_rhat"].as_f64().unwrap();
    assert!((0.99..1.01).contains(&rank), "rank R̂ {rank}");
    assert_eq!(
        rank,
        v["rank_rhat_bulk"]
            .as_f64()
            .unwrap()
            .max(v["rank_rhat_folded"].as_f64().unwrap())
    );
    assert!(v["bulk_ess"].as_f64().unwrap() > 1000.0 && v["tail_ess"].as_f64().unwrap() > 1000.0);
    let w = &v["worst_bin"];
    assert!(w["ess"].as_f64().unwrap() <= v["ess"].as_f64().unwrap());
    assert!((w["hi"].as_f64().unwrap() - w["lo"].as_f64().unwrap() - 0.02).abs() < 1e-12);
    assert_eq!(v["edges"].as_array().unwrap().len(), 51);
    assert_eq!(v["density"].as_array().unwrap().len(), 50);
    let kinds = v["acceptance_by_mutation"].as_object().unwrap();
    assert!(
        kinds.contains_key("uniform") && kinds.contains_key("walk:0.1"),
        "{kinds:?}"
    );
    // The quadrature reference of f1 is 12(x − 0.5)² per bin.
    let r = v["reference_density"].as_array().unwrap();
    let exact0 = 4.0 * ((0.02f64 - 0.5).powi(3) - (0.0f64 - 0.5).powi(3)) / 0.02;
    assert!((r[0].as_f64().unwrap() - exact0).abs() < 1e-9);
    // 600,000 mutations of the slide mix: the L1 error over 50 bins is small.
    let l1 = v["l1_error"].as_f64().unwrap();
    assert!(l1 < 0.05, "L1 {l1}");
    assert!(v["ess"].as_f64().unwrap() > 1000.0);
    assert!(v["rhat"].as_f64().unwrap() < 1.05);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

/// Two narrow bumps: a walk too short to cross is stuck in whichever bump
/// each chain starts; chains started apart show it (R̂, no crossings, a far
/// smaller ESS), while the right mix crosses and agrees. `--json -` is only
/// JSON, and `--repeat` gives intervals.
#[test]
fn a_stuck_chain_does_not_look_best() {
    let bumps = "exp(-(x-0.25)^2/0.0008)+exp(-(x-0.75)^2/0.0008)";
    let run = |mutations: &[&str]| {
        let mut args = vec![
            "sample", "--target", bumps, "--domain", "0,1", "--steps", "200000", "--repeat", "3",
            "--json", "-",
        ];
        for m in mutations {
            args.extend(["--mutation", m]);
        }
        let out = metro(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // stdout is the JSON alone; the summary went to stderr.
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
        assert!(String::from_utf8_lossy(&out.stderr).contains("repeats of"));
        v
    };
    let stuck = run(&["walk:0.05"]);
    let mixed = run(&["walk:0.05@0.9", "uniform@0.1"]);
    let q = |v: &serde_json::Value, k: &str| v["repeated"][k]["value"].as_f64().unwrap();
    assert!(q(&stuck, "rhat") > 2.0, "{}", stuck["repeated"]);
    assert!(q(&mixed, "rhat") < 1.05, "{}", mixed["repeated"]);
    assert!(q(&mixed, "ess") > 10.0 * q(&stuck, "ess"));
    // The rank-normalised diagnostics flag every stuck repeat, and no mixed one.
    assert!(q(&stuck, "rank_rhat") > 1.3, "{}", stuck["repeated"]);
    assert!(q(&mixed, "rank_rhat") < 1.01, "{}", mixed["repeated"]);
    assert!(q(&mixed, "bulk_ess") > 100.0 * q(&stuck, "bulk_ess"));
    assert!(q(&mixed, "tail_ess") > 10.0 * q(&stuck, "tail_ess"));
    assert!(q(&stuck, "worst_bin_ess") < q(&stuck, "ess"));
    assert_eq!(stuck["repeated"]["flagged"], 3);
    assert_eq!(stuck["repeated"]["flagged_by"]["rank_rhat"], 3);
    assert_eq!(mixed["repeated"]["flagged"], 0, "{}", mixed["repeated"]);
    assert!(stuck["repeats"][1]["flagged_by"].as_array().unwrap().len() >= 2);
    assert_eq!(stuck["modes"].as_array().unwrap().len(), 2);
    assert_eq!(stuck["modes"][0]["crossings_per_chain"], 0.0);
    assert!(mixed["modes"][0]["crossings_per_chain"].as_f64().unwrap() > 100.0);
    assert_eq!(stuck["repeats"].as_array().unwrap().len(), 3);
    let hw = |v: &serde_json::Value| {
        let e = &v["repeated"]["l1_error"];
        e["hi"].as_f64().unwrap() - e["lo"].as_f64().unwrap()
    };
    assert!(hw(&mixed) > 0.0);
}

/// `--traces` writes every chain's kept states, `chain,draw,x` after one `#`
/// line naming the stride: they read back as chains × draws inside the
/// domain, and give back the JSON's rank-normalised diagnostics.
#[test]
fn traces_read_back_as_chains_by_draws() {
    let d = tmp("traces");
    let (csv, j) = (d.join("t.csv"), d.join("t.json"));
    let out = metro(&[
        "sample",
        "--target",
        "exp(-x^2)",
        "--domain",
        "-1,2",
        "--steps",
        "200000",
        "--chains",
        "3",
        "--mutation",
        "walk:0.5",
        "--traces",
        csv.to_str().unwrap(),
        "--json",
        j.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&j);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let comment = lines.next().unwrap();
    // 200,000 steps in at most 65,536 values a chain: every 4th state.
    assert_eq!(v["trace_stride"], 4);
    assert!(
        comment.starts_with('#') && comment.contains("stride 4") && comment.contains("1 + 4*d"),
        "{comment}"
    );
    assert_eq!(lines.next(), Some("chain,draw,x"));
    let mut chains: Vec<Vec<f64>> = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 3, "{line}");
        let (c, draw, x): (usize, usize, f64) = (
            f[0].parse().unwrap(),
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
        );
        if c == chains.len() {
            chains.push(Vec::new());
        }
        assert_eq!((c, draw), (chains.len() - 1, chains[c].len()), "{line}");
        assert!((-1.0..=2.0).contains(&x), "{line}");
        chains[c].push(x);
    }
    assert_eq!(chains.len(), 3);
    let draws = v["trace_draws"].as_u64().unwrap() as usize;
    assert_eq!(draws, 50_000);
    assert!(chains.iter().all(|c| c.len() == draws));
    // Not one state repeated over and over: the chains moved.
    assert!(chains.iter().all(|c| c.iter().any(|&x| x != c[0])));
    let r = metro::stats::rank_diagnostics(&chains);
    for (key, mine) in [
        ("rank_rhat", r.rhat),
        ("bulk_ess", r.bulk_ess),
        ("tail_ess", r.tail_ess),
    ] {
        let theirs = v[key].as_f64().unwrap();
        assert!(
            (mine - theirs).abs() <= 1e-9 * theirs,
            "{key}: {mine} vs {theirs}"
        );
    }
}

#[test]
fn same_seed_gives_identical_density_whatever_the_threads() {
    let d = tmp("threads");
    let mut densities = Vec::new();
    for t in ["1", "2", "1"] {
        let j = d.join(format!("t{t}-{}.json", densities.len()));
        let out = metro(&[
            "sample",
            "--target",
            "exp(-((x-0.3)/0.05)^2) + 0.2",
            "--domain",
            "0,1",
            "--mutation",
            "walk:0.05@0.8",
            "--mutation",
            "exp:0.001:0.5@0.2",
            "--steps",
            "50000",
            "--chains",
            "5",
            "--threads",
            t,
            "--seed",
            "11",
            "--json",
            j.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        densities.push(json(&j)["density"].clone());
    }
    assert_eq!(densities[0], densities[1]);
    assert_eq!(densities[0], densities[2]);
}

#[test]
fn every_bad_input_exits_2_with_one_line() {
    let cases: &[(&[&str], &str)] = &[
        (&["--target", "x", "--domain", "1,1"], "empty"),
        (&["--target", "x", "--domain", "1,0"], "reversed"),
        (&["--target", "x", "--domain", "0"], "A,B"),
        (&["--target", "x", "--domain", "a,1"], "not a number"),
        (&["--target", "x +* 2", "--domain", "0,1"], "--target"),
        (&["--target", "foo(x)", "--domain", "0,1"], "foo"),
        (&["--target", "", "--domain", "0,1"], "--target"),
        (&["--target", "x - 0.5", "--domain", "0,1"], "-0."),
        (&["--target", "log(x - 0.5)", "--domain", "0,1"], "NaN"),
        (
            &["--target", "1/(x-0.5)^2 * 0 + 1/0", "--domain", "0,1"],
            "inf",
        ),
        (&["--target", "0", "--domain", "0,1"], "integral"),
        (&["--target", "1/x", "--domain", "0,1"], "integral"),
        (
            &["--target", "if(abs(x-0.5) < 0.1, 0, 0)", "--domain", "0,1"],
            "integral",
        ),
        // Negative only between probe points: found while sampling.
        (
            &[
                "--target",
                "if(abs(x-0.3)<1e-3, -1, 1)",
                "--domain",
                "0,1",
                "--mutation",
                "uniform",
            ],
            "state",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "walk:0"],
            "WIDTH",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "walk:-1"],
            "WIDTH",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "walk:x"],
            "WIDTH",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "exp:0:1"],
            "RMIN",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "exp:-1:1"],
            "RMIN",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--mutation",
                "exp:0.5:0.1",
            ],
            "RMIN",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--mutation",
                "uniform@0",
            ],
            "zero",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--mutation",
                "uniform@0",
                "--mutation",
                "walk:0.1@0",
            ],
            "zero",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--mutation",
                "uniform@-1",
            ],
            "weight",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--mutation", "teleport"],
            "expected",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--bins", "0"],
            "--bins",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--chains", "0"],
            "--chains",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--threads", "0"],
            "--threads",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--steps", "0"],
            "--steps",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--steps", "-5"],
            "--steps",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--repeat", "0"],
            "--repeat",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--plot",
                "/nonexistent/dir/f.png",
            ],
            "--plot",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--start", "2"],
            "--start",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--json",
                "/nonexistent/dir/out.json",
                "--steps",
                "10",
            ],
            "--json",
        ),
        (
            &[
                "--target",
                "x",
                "--domain",
                "0,1",
                "--traces",
                "/nonexistent/dir/t.csv",
            ],
            "--traces",
        ),
        (
            &["--target", "x", "--domain", "0,1", "--traces", "-"],
            "--traces",
        ),
        (&["--domain", "0,1"], "--target"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["sample"];
        all.extend_from_slice(args);
        let out = metro(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: {err:?} does not mention {needle:?}"
        );
        if !err.starts_with("error:") {
            // Our own messages are one line; clap's usage errors carry a usage block.
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        }
    }
}

/// The README's playground example states numbers of its two commands:
/// they are run here, as the README writes them, and must say the same
/// (each stated figure within its own rounding, 5%).
#[test]
fn the_readme_playground_numbers_are_what_its_commands_print() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    let commands: Vec<Vec<String>> = readme
        .lines()
        .filter(|l| l.starts_with("metro sample --target 'exp(-(x-0.25)^2/0.0008)"))
        .map(|l| {
            l.trim_start_matches("metro ")
                .split_whitespace()
                .map(|w| w.trim_matches('\'').to_string())
                .collect()
        })
        .collect();
    assert_eq!(commands.len(), 2, "the README's two-bump example");
    let run = |args: &[String]| -> serde_json::Value {
        let mut a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        a.extend(["--json", "-"]);
        let out = metro(&a);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let (stuck, mixed) = (run(&commands[0]), run(&commands[1]));
    let r = |v: &serde_json::Value, key: &str| v["repeated"][key]["value"].as_f64().unwrap();
    let crossings = |v: &serde_json::Value| {
        v["repeated"]["mode_crossings"][0]["value"]
            .as_f64()
            .unwrap()
    };
    for (text, value, stated) in [
        ("rank R̂ ≈ 1.73", r(&stuck, "rank_rhat"), 1.73),
        ("bulk ESS ≈ 6,", r(&stuck, "bulk_ess"), 6.0),
        ("tail ESS ≈ 75", r(&stuck, "tail_ess"), 75.0),
        ("histogram R̂ ≈ 6.4", r(&stuck, "rhat"), 6.4),
        ("about 6,400 times per chain", crossings(&mixed), 6400.0),
        ("R̂ ≈ 1.000", r(&mixed, "rank_rhat"), 1.0),
        ("bulk ESS of about 37,000", r(&mixed, "bulk_ess"), 37_000.0),
    ] {
        assert!(readme.contains(text), "the README no longer says {text:?}");
        assert!(
            (value / stated - 1.0).abs() < 0.05,
            "README says {text:?}, the command gives {value}"
        );
    }
    assert_eq!(crossings(&stuck), 0.0, "README: no crossings");
    assert_eq!(
        stuck["repeated"]["flagged"], 5,
        "README: flagged in every repeat"
    );
}
