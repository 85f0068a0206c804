//! An experiment with its types erased, as the runner and the command line
//! see it: resolve, measure, render and estimate as plain functions over
//! TOML and the text of `measurements.json`, with the checks that make what
//! is read back something `run` could have written.

use std::path::Path;

use crate::error::{Error, Result};
use crate::experiment::{Ctx, Experiment, Run, RunOf};
use crate::page::Rendered;
use crate::params::ParamSet;

/// The file that holds a run's measurements.
pub const MEASUREMENTS: &str = "measurements.json";

/// A run's estimated time, and the measured run it was scaled from.
#[derive(Debug, Clone)]
pub struct Cost {
    pub seconds: f64,
    pub basis: String,
}

/// An experiment with its types erased, as the runner and CLI see it.
pub struct Entry {
    pub name: &'static str,
    pub slides: &'static str,
    pub summary: &'static str,
    /// Default parameters as commented TOML.
    pub params_toml: fn(quick: bool) -> Result<String>,
    /// Resolve parameters (defaults, then overrides) without running; the
    /// resolved parameters as TOML. What the user should know about the
    /// overrides goes to stderr, one line each.
    pub resolve: fn(quick: bool, overrides: &toml::Table) -> Result<toml::Table>,
    /// Resolve, measure, and return the text of `measurements.json`; measured
    /// images go into `dir` beside it ([`crate::artefact`]).
    pub measure: fn(overrides: &toml::Table, ctx: &Ctx, dir: &Path) -> Result<String>,
    /// From the text of `measurements.json` (and the images beside it in
    /// `dir`): judge and draw into `dir` (figures, README.md, results.json,
    /// params.toml).
    pub render: fn(measurements: &str, dir: &Path) -> Result<Rendered>,
    /// The text of `measurements.json` (images read from `dir`) with every
    /// run time hidden: equal for two runs of the same seed, whatever the
    /// threads or the cache.
    pub without_clock: fn(measurements: &str, dir: &Path) -> Result<String>,
    /// The estimated time of a run with these resolved parameters: a
    /// measured run's time (the one in the first of `dirs` that holds one)
    /// × the ratio of the two runs' [`Experiment::work`].
    pub estimate: fn(params: &toml::Table, dirs: &[&Path]) -> Option<Cost>,
}

pub fn entry<E: Experiment>() -> Entry {
    Entry {
        name: E::NAME,
        slides: E::SLIDES,
        summary: E::SUMMARY,
        params_toml: |quick| {
            let p = E::Params::defaults(quick);
            let size = if quick { "--quick" } else { "full" };
            let header = format!(
                "{} (slides {}): the parameters of a {size} run.\n\
                 Edit, then run with `metro run {} --config FILE` (a [{}] section or flat keys).",
                E::NAME,
                E::SLIDES,
                E::NAME,
                E::NAME
            );
            crate::params::commented_toml(&p, &E::Params::defaults(true), &header)
        },
        resolve: |quick, overrides| {
            let (p, notes) = crate::params::resolve_noting::<E::Params>(E::NAME, quick, overrides)?;
            // Here and not in `measure`: the command resolves every
            // experiment once before it runs any (or instead, on a dry run),
            // so a note is said once; `measure` and `metro report` resolve
            // again without a word.
            for note in notes {
                eprintln!("metro: {}: {note}", E::NAME);
            }
            toml::Table::try_from(&p).map_err(|e| Error::failed(e.to_string()))
        },
        measure: |overrides, ctx, dir| {
            let p = crate::params::resolve::<E::Params>(E::NAME, ctx.quick, overrides)?;
            let start = std::time::Instant::now();
            let measurements = E::measure(&p, ctx)?;
            let run: RunOf<E> = Run {
                experiment: E::NAME.into(),
                slides: E::SLIDES.into(),
                seed: ctx.seed,
                quick: ctx.quick,
                threads: ctx.threads,
                elapsed: crate::curve::since(start),
                params: p,
                measurements,
            };
            crate::artefact::writing_to(dir, || serde_json::to_string(&run))
                .map(|s| s + "\n")
                .map_err(|e| Error::failed(format!("{}: saving the measurements: {e}", E::NAME)))
        },
        render: |text, dir| {
            let run = parse::<E>(text, dir)?;
            crate::page::render::<E>(&run, dir)
        },
        estimate: |table, dirs| {
            let p: E::Params = toml::Value::Table(table.clone()).try_into().ok()?;
            let work = E::work(&p)?;
            dirs.iter().find_map(|dir| {
                let path = dir.join(E::NAME).join(MEASUREMENTS);
                let text = std::fs::read_to_string(&path).ok()?;
                let then: Run<E::Params, serde::de::IgnoredAny> =
                    serde_json::from_str(&text).ok()?;
                let then_work = E::work(&then.params).filter(|w| *w > 0.0)?;
                Some(Cost {
                    seconds: then.elapsed.0 * work / then_work,
                    basis: format!(
                        "{:.1} s measured in {}, × {} the work",
                        then.elapsed.0,
                        path.display(),
                        crate::format::num(work / then_work)
                    ),
                })
            })
        },
        without_clock: |text, dir| {
            let run = parse::<E>(text, dir)?;
            crate::curve::without_clock(|| serde_json::to_string_pretty(&run))
                .map_err(|e| Error::failed(e.to_string()))
        },
    }
}

fn parse<E: Experiment>(text: &str, dir: &Path) -> Result<RunOf<E>> {
    let run = read::<E>(text, dir)?;
    // What was read must be what `run` could have written: this
    // experiment's, and parameters its own checks accept.
    if run.experiment != E::NAME {
        return Err(Error::bad(format!(
            "{}: measurements.json holds a run of `{}`, not of this experiment",
            E::NAME,
            run.experiment
        )));
    }
    let table = toml::Table::try_from(&run.params).map_err(|e| Error::failed(e.to_string()))?;
    crate::params::resolve::<E::Params>(E::NAME, run.quick, &table).map_err(|e| {
        Error::bad(format!(
            "measurements.json: its parameters do not pass the checks: {e}"
        ))
    })?;
    Ok(run)
}

fn read<E: Experiment>(text: &str, dir: &Path) -> Result<RunOf<E>> {
    crate::artefact::reading_from(dir, || serde_json::from_str(text)).map_err(|e: serde_json::Error| {
        // serde_json writes a non-finite f64 as null: say which field held it.
        let hint = if e.to_string().contains("invalid type: null") {
            let at = text
                .lines()
                .take(e.line().saturating_sub(1))
                .map(|l| l.len() + 1)
                .sum::<usize>()
                + e.column();
            let before = &text[..at.min(text.len())];
            before
                .rfind("\":")
                .and_then(|end| before[..end].rfind('"').map(|start| &before[start + 1..end]))
                .map_or(String::new(), |key| {
                    format!(" (field `{key}`: a NaN or infinite number was measured where a finite one is needed)")
                })
        } else {
            String::new()
        };
        Error::bad(format!(
            "{}: measurements.json does not read as this experiment's measurements: {e}{hint}",
            E::NAME
        ))
    })
}
