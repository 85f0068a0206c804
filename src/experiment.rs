//! What an experiment is to the runner: a name, its slides, parameters with
//! defaults (full and quick), and a `run` that fills a [`Report`].

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::IsTerminal;

use crate::error::{Error, Result};
use crate::report::Report;

/// Parameter sets check their own ranges and name the offending key.
pub trait Validate {
    fn validate(&self) -> Result<()>;
}

/// Everything a run needs besides its parameters.
#[derive(Debug, Clone)]
pub struct Ctx {
    pub seed: u64,
    pub quick: bool,
    pub threads: usize,
}

impl Ctx {
    /// A seed for one named part of the experiment, derived from the run's seed,
    /// so adding a part never changes the numbers of another.
    pub fn seed_for(&self, label: &str) -> u64 {
        // FNV-1a of the label, mixed with the run seed.
        let h = label.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        crate::rng::derive_seed(self.seed, h)
    }

    /// A progress bar on stderr, hidden when stderr is not a terminal.
    pub fn progress(&self, len: u64, msg: &str) -> ProgressBar {
        if !std::io::stderr().is_terminal() {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(len);
        bar.set_style(
            ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(msg.to_string());
        bar
    }
}

/// One slide result, reproduced.
pub trait Experiment {
    const NAME: &'static str;
    const SLIDES: &'static str;
    const SUMMARY: &'static str;
    type Params: Serialize + DeserializeOwned + Validate;

    /// Default parameters: figure quality, or the `--quick` size.
    fn params(quick: bool) -> Self::Params;

    fn run(p: &Self::Params, ctx: &Ctx, report: &mut Report) -> Result<()>;
}

/// An experiment with its types erased, as the runner and CLI see it.
pub struct Entry {
    pub name: &'static str,
    pub slides: &'static str,
    pub summary: &'static str,
    /// Default parameters as TOML.
    pub params_toml: fn(quick: bool) -> String,
    /// Resolve parameters (defaults, then overrides) without running.
    pub resolve: fn(quick: bool, overrides: &toml::Table) -> Result<serde_json::Value>,
    /// Resolve parameters, run, and return the parameters used.
    pub run: fn(&toml::Table, &Ctx, &mut Report) -> Result<serde_json::Value>,
}

pub fn entry<E: Experiment>() -> Entry {
    Entry {
        name: E::NAME,
        slides: E::SLIDES,
        summary: E::SUMMARY,
        params_toml: |quick| toml::to_string(&E::params(quick)).unwrap_or_default(),
        resolve: |quick, overrides| {
            let p = resolve::<E>(quick, overrides)?;
            serde_json::to_value(&p).map_err(|e| Error::failed(e.to_string()))
        },
        run: |overrides, ctx, report| {
            let p = resolve::<E>(ctx.quick, overrides)?;
            E::run(&p, ctx, report)?;
            serde_json::to_value(&p).map_err(|e| Error::failed(e.to_string()))
        },
    }
}

/// Defaults for the size, merged with the overrides, parsed and validated.
///
/// A value of the wrong type is reported with the key it was given for
/// (`runs = -1: ...`), found by applying the overrides one at a time.
pub fn resolve<E: Experiment>(quick: bool, overrides: &toml::Table) -> Result<E::Params> {
    let defaults =
        toml::Table::try_from(E::params(quick)).map_err(|e| Error::failed(e.to_string()))?;
    let parse = |t: toml::Table| -> std::result::Result<E::Params, String> {
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| friendly(&one_line(e.message())))
    };
    let mut table = defaults.clone();
    merge(&mut table, overrides);
    let p = match parse(table) {
        Ok(p) => p,
        Err(msg) => {
            let culprit = leaves(overrides, "").into_iter().find_map(|(key, v)| {
                let mut t = defaults.clone();
                merge(&mut t, &nested(&key, v.clone()));
                parse(t).err().map(|m| (key, v, m))
            });
            return Err(match culprit {
                Some((key, v, m)) => Error::bad(format!(
                    "{}: {} = {}: {m}",
                    E::NAME,
                    one_line(&key),
                    shown(&v)
                )),
                None => Error::bad(format!("{}: {msg}", E::NAME)),
            });
        }
    };
    p.validate()
        .map_err(|e| Error::bad(format!("{}: {}", E::NAME, e)))?;
    Ok(p)
}

/// Every leaf of a table as (dotted key, value); arrays are leaves.
fn leaves(t: &toml::Table, prefix: &str) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) if !sub.is_empty() => out.extend(leaves(sub, &key)),
            _ => out.push((key, v.clone())),
        }
    }
    out
}

/// The table holding only `value` at dotted `key`.
fn nested(key: &str, value: toml::Value) -> toml::Table {
    let mut v = value;
    for part in key.rsplit('.') {
        let mut t = toml::Table::new();
        t.insert(part.to_string(), v);
        v = toml::Value::Table(t);
    }
    match v {
        toml::Value::Table(t) => t,
        _ => toml::Table::new(),
    }
}

/// A value as the user typed it, cut short if long.
fn shown(v: &toml::Value) -> String {
    let s = one_line(&v.to_string());
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// serde's Rust type names in words a user of the CLI knows.
fn friendly(msg: &str) -> String {
    let mut s = msg.to_string();
    for (rust, words) in [
        ("expected usize", "expected a whole number >= 0"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected u16", "expected a whole number >= 0"),
        ("expected u8", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected i32", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected a sequence", "expected a list [a, b, ...]"),
    ] {
        if let Some(rest) = s.strip_suffix(rust) {
            s = format!("{rest}{words}");
        }
    }
    s
}

/// Overlay `top` on `base`, table by table.
pub fn merge(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => merge(b, t),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Parse `key=value` (key may be dotted) into a table; the value is TOML
/// (`3`, `0.5`, `[1, 2]`, `true`, `"text"`), or else taken as a string.
pub fn parse_set(arg: &str) -> Result<toml::Table> {
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| Error::bad(format!("--set {arg:?}: expected key=value")))?;
    let key = key.trim();
    if key.chars().any(char::is_control) {
        return Err(Error::bad(format!(
            "--set {arg:?}: the key has a control character"
        )));
    }
    if key.is_empty() || key.split('.').any(|k| k.is_empty()) {
        return Err(Error::bad(format!("--set {arg:?}: empty key")));
    }
    let value = value.trim();
    if value.contains(['\n', '\r']) {
        return Err(Error::bad(format!(
            "--set {key}: the value must be on one line"
        )));
    }
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut table = toml::Table::new();
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = &mut table;
    for p in &parts[..parts.len() - 1] {
        cur = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("just inserted a table");
    }
    cur.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(table)
}

/// Read a parameter file.
pub fn read_config(path: &std::path::Path) -> Result<toml::Table> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::bad(format!("--config {}: {e}", path.display())))?;
    toml::from_str(&text).map_err(|e: toml::de::Error| {
        let at = e.span().map_or(String::new(), |s| {
            let end = s.start.min(text.len());
            let line = text.as_bytes()[..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            format!("line {line}: ")
        });
        Error::bad(format!(
            "--config {}: {at}{}",
            path.display(),
            one_line(e.message())
        ))
    })
}
