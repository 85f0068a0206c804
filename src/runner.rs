//! `metro run` and `metro report`: measure (or read saved measurements),
//! judge, draw, and write each report atomically (temporary folder, then
//! rename), then refresh the index.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::entry::Entry;
use crate::error::{Error, Result};
use crate::experiment::Ctx;
use crate::page::Rendered;
use crate::params::merge;
use crate::verdict::Status;

pub use crate::entry::MEASUREMENTS;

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
pub fn run_one(entry: &Entry, overrides: &toml::Table, ctx: &Ctx, out: &Path) -> Result<Rendered> {
    replace_atomically(out, entry.name, |tmp| {
        let text = (entry.measure)(overrides, ctx, tmp)?;
        std::fs::write(tmp.join(MEASUREMENTS), &text)?;
        (entry.render)(&text, tmp)
    })
}

/// Re-draw `from/<name>/` from its saved measurements into `out/<name>/`
/// (the same folder by default), without running anything.
pub fn report_one(entry: &Entry, from: &Path, out: &Path) -> Result<Rendered> {
    let path = from.join(entry.name).join(MEASUREMENTS);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::bad(format!(
            "{}: cannot read {} ({e}); run `metro run {}` first",
            entry.name,
            path.display(),
            entry.name
        ))
    })?;
    std::fs::create_dir_all(out)
        .map_err(|e| Error::bad(format!("--out {}: {e}", out.display())))?;
    let source = from.join(entry.name);
    replace_atomically(out, entry.name, |tmp| {
        std::fs::write(tmp.join(MEASUREMENTS), &text)?;
        // The measured images travel with their measurements.
        for f in std::fs::read_dir(&source)? {
            let path = f?.path();
            if path.extension().is_some_and(|e| e == "exr")
                && let Some(name) = path.file_name()
            {
                std::fs::copy(&path, tmp.join(name))?;
            }
        }
        // Well-formed JSON can still hold shapes no run writes (an edited
        // list, a bin count of 0): whatever the checks of `parse` let
        // through is the file's fault, said in one line, never a trace.
        crate::panics::quietly(|| (entry.render)(&text, tmp)).unwrap_or_else(|panic| {
            Err(Error::bad(format!(
                "{}: {} cannot be drawn ({panic}): it does not hold what `metro run {}` writes",
                entry.name,
                path.display(),
                entry.name
            )))
        })
    })
}

/// Fill a hidden temporary folder with `fill`, then swap it in for
/// `out/<name>`; on failure the previous report stays as it was.
fn replace_atomically<T>(
    out: &Path,
    name: &str,
    fill: impl FnOnce(&Path) -> Result<T>,
) -> Result<T> {
    std::fs::create_dir_all(out)?;
    clean_stale(out, name)?;
    let tmp = out.join(format!(".{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp)?;
    match fill(&tmp) {
        Ok(v) => {
            let dest = out.join(name);
            let old = out.join(format!(".{name}.old-{}", std::process::id()));
            if dest.exists() {
                std::fs::rename(&dest, &old)?;
            }
            std::fs::rename(&tmp, &dest)?;
            if old.exists() {
                std::fs::remove_dir_all(&old)?;
            }
            Ok(v)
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

/// What two runs of one seed must agree on, read from a report folder: the
/// measurements without their run times, and every verdict not judged on
/// the clock.
pub fn reproducible(entry: &Entry, dir: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(dir.join(MEASUREMENTS))?;
    let measurements: Value = serde_json::from_str(&(entry.without_clock)(&text, dir)?)
        .map_err(|e| Error::failed(e.to_string()))?;
    let results: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json"))?)
        .map_err(|e| Error::failed(e.to_string()))?;
    let claims: Vec<Value> = results["claims"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|c| c["wall_clock"] != json!(true))
        .cloned()
        .collect();
    let mut m = measurements;
    if let Value::Object(o) = &mut m {
        o.remove("threads");
    }
    Ok(json!({ "measurements": m, "claims": claims }))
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
         (M. Pharr, cs348b, 2003) and checks its claims against measured numbers. A claim \
         **holds** or **fails** only when the 95% interval of its measured quantity, over \
         independent replicates, clears its threshold; otherwise it is **unresolved**. \
         Regenerate everything with `cargo run --release -- run all`.\n\n\
         | experiment | slides | ✅ holds | ❌ fails | ⚠️ unresolved | size | seed | run time |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let status_of = |c: &Value| -> Status {
        serde_json::from_value(c["status"].clone()).unwrap_or(Status::Unresolved)
    };
    for (_, path, v) in &found {
        let name = v["experiment"].as_str().unwrap_or("?");
        let claims = v["claims"].as_array().cloned().unwrap_or_default();
        let count = |st: Status| claims.iter().filter(|c| status_of(c) == st).count();
        let _ = writeln!(
            s,
            "| [`{name}`]({}/README.md) — {} | {} | {} | {} | {} | {} | {} | {:.1} s |",
            path.file_name().unwrap().to_string_lossy(),
            v["summary"].as_str().unwrap_or(""),
            v["slides"].as_str().unwrap_or(""),
            count(Status::Holds),
            count(Status::Fails),
            count(Status::Unresolved),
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
            let _ = writeln!(
                s,
                "- {} `{name}`: {}",
                status_of(c).mark(),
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
