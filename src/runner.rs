//! `metro run`: resolve parameters, run experiments, write each report
//! atomically (temporary folder, then rename) and refresh the index.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::{Value, json};

use crate::error::{Error, Result};
use crate::experiment::{Ctx, Entry, merge};
use crate::report::Report;

/// The overrides that apply to experiment `name`: flat keys, then its own
/// `[name]` section; other experiments' sections are left out.
pub fn overrides_for(name: &str, all: &toml::Table, names: &[&str]) -> toml::Table {
    let mut out = toml::Table::new();
    for (k, v) in all {
        if !names.contains(&k.as_str()) {
            out.insert(k.clone(), v.clone());
        }
    }
    if let Some(toml::Value::Table(section)) = all.get(name) {
        merge(&mut out, section);
    }
    out
}

/// Run one experiment into `out/<name>/`, replacing the previous report only
/// once the new one is complete.
pub fn run_one(entry: &Entry, overrides: &toml::Table, ctx: &Ctx, out: &Path) -> Result<Value> {
    std::fs::create_dir_all(out)?;
    clean_stale(out, entry.name)?;
    let tmp = out.join(format!(".{}.tmp-{}", entry.name, std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp)?;
    let result = write_report(entry, overrides, ctx, &tmp);
    match result {
        Ok(summary) => {
            let dest = out.join(entry.name);
            let old = out.join(format!(".{}.old-{}", entry.name, std::process::id()));
            if dest.exists() {
                std::fs::rename(&dest, &old)?;
            }
            std::fs::rename(&tmp, &dest)?;
            if old.exists() {
                std::fs::remove_dir_all(&old)?;
            }
            Ok(summary)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(e)
        }
    }
}

/// Tidy what a killed run of `name` left in `out`: its half-written
/// `.NAME.tmp-PID` folder is removed, and a previous report it had moved to
/// `.NAME.old-PID` but not yet replaced is put back (or removed once the new
/// one is in place). Folders of runs that are still alive are left alone.
pub fn clean_stale(out: &Path, name: &str) -> Result<()> {
    let dest = out.join(name);
    for e in std::fs::read_dir(out)? {
        let path = e?.path();
        let file = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let Some(rest) = file.strip_prefix(&format!(".{name}.")) else {
            continue;
        };
        let (kind, pid) = match rest.split_once('-') {
            Some((k @ ("tmp" | "old"), pid)) => match pid.parse::<u32>() {
                Ok(pid) => (k, pid),
                Err(_) => continue,
            },
            _ => continue,
        };
        if is_other_live_process(pid) {
            continue;
        }
        if kind == "old" && !dest.exists() {
            std::fs::rename(&path, &dest)?;
        } else if path.is_dir() {
            std::fs::remove_dir_all(&path)?;
        } else {
            std::fs::remove_file(&path)?;
        }
    }
    Ok(())
}

/// True when `pid` is another process that is still running (Linux `/proc`;
/// elsewhere every other pid counts as alive, so nothing is removed in error).
fn is_other_live_process(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

fn write_report(entry: &Entry, overrides: &toml::Table, ctx: &Ctx, dir: &Path) -> Result<Value> {
    let mut report = Report::new(dir);
    let start = Instant::now();
    let params = (entry.run)(overrides, ctx, &mut report)?;
    let elapsed = start.elapsed().as_secs_f64();
    let results = json!({
        "experiment": entry.name,
        "slides": entry.slides,
        "summary": entry.summary,
        "seed": ctx.seed,
        "quick": ctx.quick,
        "threads": ctx.threads,
        "params": params,
        "elapsed_s": elapsed,
        "claims": report.claims,
        "series": report.series,
        "results": report.results,
    });
    let text = serde_json::to_string_pretty(&results).map_err(|e| Error::failed(e.to_string()))?;
    std::fs::write(dir.join("results.json"), text + "\n")?;
    let size = if ctx.quick { "quick" } else { "full" };
    let command = if ctx.quick {
        format!("metro run {} --quick --seed {}", entry.name, ctx.seed)
    } else {
        format!("metro run {} --seed {}", entry.name, ctx.seed)
    };
    let meta = format!(
        "*Regenerate with `{command}`. Size: {size}; seed {}; {} thread(s); run time {:.1} s. \
         Numbers: [`results.json`](results.json); parameters: `metro params {}`.*",
        ctx.seed, ctx.threads, elapsed, entry.name
    );
    let md = report.markdown(entry.name, entry.slides, entry.summary, &meta);
    std::fs::write(dir.join("README.md"), md)?;
    Ok(results)
}

/// Rewrite `out/README.md` from every `out/*/results.json` there.
pub fn write_index(out: &Path, order: &[&str]) -> Result<()> {
    let mut found: Vec<(usize, PathBuf, Value)> = Vec::new();
    for entry in std::fs::read_dir(out)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with('.') || !path.is_dir() {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(path.join("results.json")) else {
            continue;
        };
        let Ok(v) = serde_json::from_str::<Value>(&text) else {
            continue;
        };
        let rank = order.iter().position(|n| *n == name).unwrap_or(usize::MAX);
        found.push((rank, path, v));
    }
    found.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
    let mut s = String::from(
        "# Metropolis workbench — reports\n\n\
         Each experiment reproduces one result of the lecture \"Metropolis Sampling\" \
         (M. Pharr, cs348b, 2003) and checks its claims against measured numbers. \
         Regenerate everything with `cargo run --release -- run all`.\n\n\
         | experiment | slides | claims that held | size | seed | run time |\n|---|---|---|---|---|---|\n",
    );
    for (_, path, v) in &found {
        let name = v["experiment"].as_str().unwrap_or("?");
        let claims = v["claims"].as_array().cloned().unwrap_or_default();
        let held = claims.iter().filter(|c| c["holds"] == json!(true)).count();
        let _ = writeln!(
            s,
            "| [`{name}`]({}/README.md) — {} | {} | {held} / {} | {} | {} | {:.1} s |",
            path.file_name().unwrap().to_string_lossy(),
            v["summary"].as_str().unwrap_or(""),
            v["slides"].as_str().unwrap_or(""),
            claims.len(),
            if v["quick"] == json!(true) {
                "quick"
            } else {
                "full"
            },
            v["seed"],
            v["elapsed_s"].as_f64().unwrap_or(0.0),
        );
    }
    s.push_str("\n## Verdicts\n\n");
    for (_, _, v) in &found {
        let name = v["experiment"].as_str().unwrap_or("?");
        for c in v["claims"].as_array().into_iter().flatten() {
            let mark = if c["holds"] == json!(true) {
                "✅"
            } else {
                "❌"
            };
            let _ = writeln!(
                s,
                "- {mark} `{name}`: {}",
                c["claim"].as_str().unwrap_or("")
            );
        }
    }
    clean_stale(out, "README.md")?;
    let tmp = out.join(format!(".README.md.tmp-{}", std::process::id()));
    std::fs::write(&tmp, s)?;
    std::fs::rename(&tmp, out.join("README.md"))?;
    Ok(())
}
