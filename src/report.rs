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
        self.claims.push(Claim {
            claim: claim.into(),
            holds,
            evidence: evidence.into(),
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
