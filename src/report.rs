//! What an experiment hands back: markdown, figures, claims with computed
//! verdicts, named series and results, written as README.md and results.json.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::{Map, Value, json};

/// A statement of the lecture, checked against measured numbers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Claim {
    pub claim: String,
    pub holds: bool,
    pub evidence: String,
    /// The verdict or its evidence rests on wall-clock times, so it may differ
    /// between runs and thread counts of the same seed (nothing else may).
    pub wall_clock: bool,
}

/// An experiment's report under construction, in its (temporary) folder.
#[derive(Debug)]
pub struct Report {
    dir: PathBuf,
    pub body: String,
    pub claims: Vec<Claim>,
    pub series: Map<String, Value>,
    pub results: Map<String, Value>,
}

impl Report {
    pub fn new(dir: &Path) -> Report {
        Report {
            dir: dir.to_path_buf(),
            body: String::new(),
            claims: Vec::new(),
            series: Map::new(),
            results: Map::new(),
        }
    }

    /// The folder figures are written to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn heading(&mut self, text: &str) {
        let _ = write!(self.body, "\n### {text}\n\n");
    }

    pub fn text(&mut self, md: &str) {
        self.body.push_str(md.trim_end());
        self.body.push_str("\n\n");
    }

    pub fn figure(&mut self, file: &str, alt: &str) {
        let _ = write!(self.body, "![{alt}]({file})\n\n");
    }

    /// Images in one row, each with its caption below.
    pub fn figures_side_by_side(&mut self, figures: &[(String, String)]) {
        let width = 100 / figures.len().max(1);
        self.body.push_str("<table><tr>\n");
        for (file, caption) in figures {
            let _ = writeln!(
                self.body,
                "<td align=\"center\" width=\"{width}%\"><img src=\"{file}\" width=\"100%\" alt=\"{caption}\"><br>{caption}</td>"
            );
        }
        self.body.push_str("</tr></table>\n\n");
    }

    pub fn table(&mut self, headers: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.body, "| {} |", headers.join(" | "));
        let _ = writeln!(self.body, "|{}", "---|".repeat(headers.len()));
        for r in rows {
            let _ = writeln!(self.body, "| {} |", r.join(" | "));
        }
        self.body.push('\n');
    }

    /// A claim whose verdict `holds` was computed by the caller from data.
    pub fn claim(&mut self, claim: impl Into<String>, holds: bool, evidence: impl Into<String>) {
        self.push_claim(claim.into(), holds, evidence.into(), false);
    }

    /// A claim whose verdict or evidence rests on measured run times.
    pub fn timed_claim(
        &mut self,
        claim: impl Into<String>,
        holds: bool,
        evidence: impl Into<String>,
    ) {
        self.push_claim(claim.into(), holds, evidence.into(), true);
    }

    fn push_claim(&mut self, claim: String, holds: bool, evidence: String, wall_clock: bool) {
        self.claims.push(Claim {
            claim,
            holds,
            evidence,
            wall_clock,
        });
    }

    /// A named curve, stored as `[[x, y], ...]`.
    pub fn series(&mut self, name: &str, points: &[(f64, f64)]) {
        let v: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y]).collect();
        self.series.insert(name.to_string(), json!(v));
    }

    pub fn result(&mut self, key: &str, value: impl Serialize) {
        let v = serde_json::to_value(value).unwrap_or(Value::Null);
        self.results.insert(key.to_string(), v);
    }

    /// The section's markdown: title, summary, claims, then the body.
    pub fn markdown(&self, name: &str, slides: &str, summary: &str, meta: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "## `{name}` — slides {slides}\n");
        let _ = writeln!(s, "{summary}\n");
        let _ = writeln!(s, "{meta}\n");
        if !self.claims.is_empty() {
            let _ = writeln!(s, "### Verdicts\n");
            for c in &self.claims {
                let mark = if c.holds {
                    "✅ holds"
                } else {
                    "❌ does not hold"
                };
                let _ = writeln!(s, "- **{mark}** — {} ({})", c.claim, c.evidence);
            }
            s.push('\n');
        }
        s.push_str(&self.body);
        s
    }
}

/// Format a number for tables: 4 significant digits, scientific when far from 1.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        format!("{x}")
    } else if (1e-3..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Whether a `results.json` key holds run time or a rate per second, the
/// numbers that legitimately change between two runs with the same seed.
///
/// The rule, which every experiment's keys and series names follow: a key is
/// timing when, lower-cased, it contains `time`, `second`, `elapsed`, `speed`,
/// `per_s` or `throughput`, or ends in `_s`, `_ms` or `_ns` (so
/// `elapsed_s`, `mutations_per_s`, `ess_per_s`, `error_vs_time:mix` and
/// `seconds` are; `runs`, `ess_per_mutation` and `l1_final` are not). The top
/// level `threads` is the one other field allowed to differ. Everything else
/// must be identical for the same seed, whatever the thread count.
pub fn is_timing_key(key: &str) -> bool {
    let k = key.to_lowercase();
    ["time", "second", "elapsed", "speed", "per_s", "throughput"]
        .iter()
        .any(|w| k.contains(w))
        || ["_s", "_ms", "_ns"].iter().any(|e| k.ends_with(e))
}

/// Whether a claim's verdict depends on run time: the experiment said so
/// with [`Report::timed_claim`]. Such a claim's `holds` and `evidence` may
/// change between runs; its text may not.
pub fn is_timing_claim(claim: &Value) -> bool {
    claim["wall_clock"] == Value::Bool(true)
}

/// `results.json` without what depends on the clock or the thread count
/// (see [`is_timing_key`] and [`is_timing_claim`]): two runs with the same
/// seed must give equal values after this.
pub fn strip_timing(results: &mut Value) {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                m.retain(|k, _| !is_timing_key(k));
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    if let Value::Object(m) = results {
        m.remove("threads");
        if let Some(Value::Array(claims)) = m.get_mut("claims") {
            for c in claims.iter_mut() {
                let timed = is_timing_claim(c);
                if let (true, Value::Object(c)) = (timed, c) {
                    c.remove("holds");
                    c.remove("evidence");
                }
            }
        }
    }
    strip(results);
}

#[cfg(test)]
mod timing_tests {
    use super::*;

    #[test]
    fn timing_rule_strips_clock_fields_only() {
        for k in [
            "elapsed_s",
            "mutations_per_s",
            "ess_per_s",
            "error_vs_time:mix",
            "seconds",
            "run_time",
        ] {
            assert!(is_timing_key(k), "{k}");
        }
        for k in [
            "runs",
            "ess_per_mutation",
            "l1_final",
            "error_vs_mutations:mix",
            "steps",
            "acceptance_by_kind",
        ] {
            assert!(!is_timing_key(k), "{k}");
        }
        let mut v = json!({
            "threads": 2, "elapsed_s": 1.0, "seed": 1,
            "series": {"error_vs_time:a": [[0.1, 1.0]], "error_vs_mutations:a": [[10.0, 1.0]]},
            "claims": [{"claim": "A beats B in run time", "holds": true, "evidence": "0.3 s", "wall_clock": true},
                       {"claim": "A is accepted more", "holds": true, "evidence": "0.5", "wall_clock": false}],
        });
        strip_timing(&mut v);
        assert_eq!(
            v,
            json!({
                "seed": 1,
                "series": {"error_vs_mutations:a": [[10.0, 1.0]]},
                "claims": [{"claim": "A beats B in run time", "wall_clock": true},
                           {"claim": "A is accepted more", "holds": true, "evidence": "0.5", "wall_clock": false}],
            })
        );
    }
}
