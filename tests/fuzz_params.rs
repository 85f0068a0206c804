//! Fuzzing the parameter path: random TOML-ish `--set` values and config
//! files through `parse_set`, `read_config` and every experiment's `resolve`,
//! and a sample of them through the binary. Nothing may panic; every error
//! must be bad input (exit 2) on one line. Deterministic: fixed seeds.
//!
//! The long run is `cargo test --release --test fuzz_params -- --ignored`.

use std::path::Path;
use std::process::Command;

use metro::error::Error;
use metro::params::{merge, parse_set, read_config};
use metro::rng::{Generator, stream, uniform};
use metro::runner::overrides_for;

fn pick<'a, T>(rng: &mut Generator, items: &'a [T]) -> &'a T {
    &items[((uniform(rng) * items.len() as f64) as usize).min(items.len() - 1)]
}

fn chance(rng: &mut Generator, p: f64) -> bool {
    uniform(rng) < p
}

/// Every key any experiment takes (a table's keys also dotted, as
/// `setup.spp`), plus the experiment names.
fn known_keys() -> Vec<String> {
    let mut keys = Vec::new();
    for e in metro_experiments::all() {
        keys.push(e.name.to_string());
        let t: toml::Table = toml::from_str(&(e.params_toml)(true).unwrap()).unwrap();
        for (k, v) in &t {
            keys.push(k.clone());
            if let toml::Value::Table(sub) = v {
                keys.extend(sub.keys().map(|s| format!("{k}.{s}")));
            }
        }
    }
    keys
}

fn number(rng: &mut Generator) -> String {
    let specials = [
        "0",
        "-0",
        "1",
        "-1",
        "2",
        "3",
        "1000",
        "0.5",
        "-0.5",
        "1e-320",
        "5e-324",
        "1e300",
        "1e308",
        "1.8e308",
        "-1e308",
        "nan",
        "+nan",
        "-nan",
        "inf",
        "-inf",
        "+inf",
        "9223372036854775807",
        "9223372036854775808",
        "-9223372036854775809",
        "18446744073709551615",
        "99999999999999999999",
        "0x10",
        "0o7",
        "0b101",
        "1_000",
        "1__0",
        "01",
        "1.",
        ".5",
        "1e",
        "1e+",
        "--1",
        "1.5.5",
        "0.1e-5",
    ];
    if chance(rng, 0.5) {
        pick(rng, &specials).to_string()
    } else if chance(rng, 0.5) {
        format!("{}", (uniform(rng) * 2e6 - 1e6) as i64)
    } else {
        let e = (uniform(rng) * 640.0 - 330.0) as i32;
        format!("{}e{e}", uniform(rng) * 10.0 - 5.0)
    }
}

fn garbage(rng: &mut Generator) -> String {
    let chars: Vec<char> = "ab=.,[]{}\"'#\\\n\t x1-+:é∑\u{0}\u{7f}😀".chars().collect();
    let n = (uniform(rng) * 12.0) as usize;
    (0..n).map(|_| *pick(rng, &chars)).collect()
}

/// A TOML-ish value: usually well-formed, of any type, sometimes nested or broken.
fn value(rng: &mut Generator, depth: u32) -> String {
    let u = uniform(rng);
    if u < 0.35 {
        number(rng)
    } else if u < 0.45 {
        pick(rng, &["true", "false", "True", "yes"]).to_string()
    } else if u < 0.55 {
        format!("{:?}", garbage(rng))
    } else if u < 0.7 && depth < 3 {
        let n = (uniform(rng) * 4.0) as usize;
        let items: Vec<String> = (0..n).map(|_| value(rng, depth + 1)).collect();
        format!("[{}]", items.join(", "))
    } else if u < 0.78 && depth < 3 {
        let n = (uniform(rng) * 3.0) as usize;
        let items: Vec<String> = (0..n)
            .map(|_| format!("{} = {}", key_part(rng), value(rng, depth + 1)))
            .collect();
        format!("{{{}}}", items.join(", "))
    } else if u < 0.85 {
        pick(rng, &["1979-05-27", "07:32:00", "1979-05-27T07:32:00Z"]).to_string()
    } else {
        garbage(rng)
    }
}

fn key_part(rng: &mut Generator) -> String {
    if chance(rng, 0.8) {
        let keys = known_keys_cached();
        pick(rng, keys).clone()
    } else {
        garbage(rng)
    }
}

fn known_keys_cached() -> &'static [String] {
    static KEYS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    KEYS.get_or_init(known_keys)
}

fn key(rng: &mut Generator) -> String {
    let n = if chance(rng, 0.75) {
        1
    } else {
        2 + (uniform(rng) * 2.0) as usize
    };
    (0..n).map(|_| key_part(rng)).collect::<Vec<_>>().join(".")
}

/// A config file: lines of key = value, sections, and noise.
fn config_text(rng: &mut Generator) -> String {
    let n = (uniform(rng) * 8.0) as usize;
    let mut s = String::new();
    for _ in 0..n {
        let u = uniform(rng);
        if u < 0.6 {
            s += &format!("{} = {}\n", key(rng), value(rng, 0));
        } else if u < 0.8 {
            s += &format!("[{}]\n", key_part(rng));
        } else if u < 0.9 {
            s += "# a comment\n";
        } else {
            s += &garbage(rng);
            s.push('\n');
        }
    }
    s
}

/// Resolve `overrides` for every experiment, as `metro run all` would.
fn resolve_all(overrides: &toml::Table, quick: bool) -> Vec<Result<toml::Table, Error>> {
    let all = metro_experiments::all();
    let names: Vec<&str> = all.iter().map(|e| e.name).collect();
    all.iter()
        .map(|e| (e.resolve)(quick, &overrides_for(e.name, overrides, &names)))
        .collect()
}

fn check_error(e: &Error, input: &str) {
    match e {
        Error::BadInput(m) => {
            assert!(!m.is_empty(), "empty message for {input:?}");
            assert!(!m.contains('\n'), "multi-line message {m:?} for {input:?}");
        }
        Error::Failed(m) => panic!("input {input:?} gave a non-input failure: {m}"),
    }
}

/// Run `n` --set inputs and `n / 4` config files through the library;
/// returns how many inputs were tried and how many were accepted.
fn fuzz_library(n: usize, seed: u64, dir: &Path) -> (usize, usize) {
    let mut rng = stream(seed, 0);
    let (mut tried, mut accepted) = (0, 0);
    for i in 0..n {
        let arg = if chance(&mut rng, 0.1) {
            garbage(&mut rng)
        } else {
            format!("{}={}", key(&mut rng), value(&mut rng, 0))
        };
        tried += 1;
        match parse_set(&arg) {
            Err(e) => check_error(&e, &arg),
            Ok(t) => {
                let mut overrides = toml::Table::new();
                merge(&mut overrides, &t);
                for r in resolve_all(&overrides, i % 2 == 0) {
                    match r {
                        Ok(_) => accepted += 1,
                        Err(e) => check_error(&e, &arg),
                    }
                }
            }
        }
    }
    let path = dir.join("fuzz.toml");
    for i in 0..n / 4 {
        let text = config_text(&mut rng);
        std::fs::write(&path, &text).unwrap();
        tried += 1;
        match read_config(&path) {
            Err(e) => check_error(&e, &text),
            Ok(t) => {
                for r in resolve_all(&t, i % 2 == 0) {
                    match r {
                        Ok(_) => accepted += 1,
                        Err(e) => check_error(&e, &text),
                    }
                }
            }
        }
    }
    (tried, accepted)
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metro-test-fuzz-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn parameter_parser_survives_random_input() {
    let d = tmp("lib");
    let (tried, accepted) = fuzz_library(4000, 6, &d);
    eprintln!("fuzz_params: {tried} inputs, {accepted} accepted resolutions");
    assert_eq!(tried, 5000);
    // The generator must reach valid parameter sets too, or it tests only the
    // parser's first line of defence.
    assert!(accepted > 200, "only {accepted} inputs were valid");
}

/// A sample through the binary with --dry-run: exit 0 or 2, never a panic,
/// errors on one line.
#[test]
fn binary_survives_random_parameters() {
    let d = tmp("bin");
    let mut rng = stream(7, 0);
    let names: Vec<&str> = metro_experiments::all().iter().map(|e| e.name).collect();
    let cfg = d.join("c.toml");
    let mut tried = 0;
    for i in 0..150 {
        let name = *pick(&mut rng, &names);
        let mut args = vec![
            "run".to_string(),
            name.to_string(),
            "--quick".into(),
            "--dry-run".into(),
        ];
        for _ in 0..(1 + (uniform(&mut rng) * 3.0) as usize) {
            args.push("--set".into());
            args.push(format!("{}={}", key(&mut rng), value(&mut rng, 0)));
        }
        if i % 3 == 0 {
            std::fs::write(&cfg, config_text(&mut rng)).unwrap();
            args.push("--config".into());
            args.push(cfg.to_str().unwrap().into());
        }
        // A command line cannot carry a NUL byte; a shell could not pass one.
        for a in args.iter_mut() {
            *a = a.replace('\0', "\\0");
        }
        let out = Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(&args)
            .output()
            .unwrap();
        tried += 1;
        let err = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        assert!(
            code == Some(0) || code == Some(2),
            "{args:?}: exit {code:?}: {err}"
        );
        assert!(
            !err.contains("panicked") && !err.contains("internal error"),
            "{args:?}: {err}"
        );
        if code == Some(2) {
            assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        }
    }
    eprintln!("fuzz_params (binary): {tried} command lines");
}

/// The long run: `cargo test --release --test fuzz_params -- --ignored --nocapture`.
#[test]
#[ignore]
fn parameter_parser_long_fuzz() {
    let d = tmp("long");
    let n: usize = std::env::var("METRO_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400_000);
    let (tried, accepted) = fuzz_library(n, 2003, &d);
    eprintln!("fuzz_params (long): {tried} inputs, {accepted} accepted resolutions, no panic");
}
