//! What a run becomes on disk: its verdicts and figures, `README.md`,
//! `results.json` and `params.toml`, judged and drawn from the measurements
//! alone.

use std::path::Path;

use serde_json::json;

use crate::curve::Seconds;
use crate::error::{Error, Result};
use crate::experiment::{Experiment, RunOf};
use crate::params::ParamSet;
use crate::report::Report;
use crate::verdict::Claim;

/// What [`Entry::render`] wrote, for the runner's summary line.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub claims: Vec<Claim>,
    pub elapsed: Seconds,
}

/// Judge and draw a run into `dir`: figures, README.md, results.json and
/// params.toml (the run's parameters, ready for `--config`).
pub fn render<E: Experiment>(run: &RunOf<E>, dir: &Path) -> Result<Rendered> {
    let analysis = E::analyse(run);
    let mut claims = E::judge(run, &analysis);
    crate::verdict::identify(E::NAME, &mut claims).map_err(Error::failed)?;
    let mut report = Report::new(dir);
    E::draw(run, &analysis, &mut report)?;
    let results = serde_json::to_value(&analysis).map_err(|e| Error::failed(e.to_string()))?;

    let params = toml::Table::try_from(&run.params).map_err(|e| Error::failed(e.to_string()))?;
    let defaults = toml::Table::try_from(E::Params::defaults(run.quick))
        .map_err(|e| Error::failed(e.to_string()))?;
    let header = format!(
        "{} (slides {}): the parameters of this report's run (seed {}{}).\n\
         Run again with `metro run {} --seed {}{} --config params.toml`.",
        E::NAME,
        E::SLIDES,
        run.seed,
        if run.quick { ", --quick" } else { "" },
        E::NAME,
        run.seed,
        if run.quick { " --quick" } else { "" },
    );
    let toml_text =
        crate::params::commented_toml(&run.params, &E::Params::defaults(true), &header)?;
    std::fs::write(dir.join("params.toml"), toml_text)?;

    let results = json!({
        "experiment": E::NAME,
        "slides": E::SLIDES,
        "summary": E::SUMMARY,
        "seed": run.seed,
        "quick": run.quick,
        "threads": run.threads,
        "params": params,
        "elapsed_s": run.elapsed,
        "claims": claims,
        "series": report.series,
        "results": results,
    });
    let text = serde_json::to_string_pretty(&results).map_err(|e| Error::failed(e.to_string()))?;
    std::fs::write(dir.join("results.json"), text + "\n")?;

    let meta = format!(
        "*Regenerate with `{}`. Size: {}; seed {}; {} thread(s); measured in {:.1} s. \
         Numbers: [`results.json`](results.json) (verdicts, curves), \
         [`measurements.json`](measurements.json) (everything measured; `metro report {}` \
         re-draws this page from it); parameters: [`params.toml`](params.toml).*",
        regenerate_command(E::NAME, run.seed, run.quick, &params, &defaults),
        if run.quick { "quick" } else { "full" },
        run.seed,
        run.threads,
        run.elapsed.0,
        E::NAME,
    );
    let mut meta = meta;
    let outside = E::outside_regime(run);
    if run.quick {
        meta.push_str(
            "\n\n> **Test size.** This run used `--quick`: fewer replicates and smaller problems, so its \
             verdicts say that the code runs and roughly what it finds, not whether the slides' claims \
             hold. The committed full reports in `reports/` are the verdicts.",
        );
    }
    if let Some(note) = crate::plot::look().note() {
        meta.push_str(&format!("\n\n> **Re-drawn.** {note}"));
    }
    for o in &outside {
        meta.push_str(&format!("\n>\n> - Outside the claim's regime: {o}"));
    }
    if !run.quick && !outside.is_empty() {
        meta = meta.replacen("\n>\n> - ", "\n\n> - ", 1);
    }
    let md = report.markdown(E::NAME, E::SLIDES, E::SUMMARY, &meta, &claims);
    std::fs::write(dir.join("README.md"), md)?;
    Ok(Rendered {
        claims,
        elapsed: run.elapsed,
    })
}

/// The command that reproduces a run: every parameter that differs from the
/// defaults as `--set`, or `--config params.toml` when that would be long.
fn regenerate_command(
    name: &str,
    seed: u64,
    quick: bool,
    params: &toml::Table,
    defaults: &toml::Table,
) -> String {
    let mut cmd = format!(
        "metro run {name}{} --seed {seed}",
        if quick { " --quick" } else { "" }
    );
    let diff = crate::params::differences(params, defaults);
    let sets: Vec<String> = diff
        .iter()
        .map(|(k, v)| format!("--set {k}={}", v.to_string().replace('"', "'")))
        .collect();
    if sets.iter().map(String::len).sum::<usize>() > 160 {
        cmd.push_str(" --config params.toml");
    } else {
        for s in sets {
            cmd.push(' ');
            cmd.push_str(&s);
        }
    }
    cmd
}
