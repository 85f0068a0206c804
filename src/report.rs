//! What `draw` fills: markdown, figures and named series, written as
//! README.md and results.json beside the figures (whose derived numbers are
//! the experiment's analysis, not the report's).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

pub use crate::format::{num, pm};
use crate::verdict::Claim;

/// An experiment's report under construction, in its (temporary) folder.
#[derive(Debug)]
pub struct Report {
    dir: PathBuf,
    pub body: String,
    pub series: Map<String, Value>,
}

impl Report {
    pub fn new(dir: &Path) -> Report {
        Report {
            dir: dir.to_path_buf(),
            body: String::new(),
            series: Map::new(),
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
        let _ = write!(self.body, "![{}]({file})\n\n", escape_alt(alt));
    }

    /// A labelled strip of images with its colour key, written as
    /// `stem.png` and shown at its native size; `singles` (file, caption)
    /// are the same images one per file, linked under it.
    pub fn strip(
        &mut self,
        stem: &str,
        strip: &crate::plot::Strip,
        singles: &[(String, String)],
    ) -> crate::error::Result<()> {
        let file = strip.save(&self.dir, stem)?;
        self.figure(&file, &strip.title);
        if !singles.is_empty() {
            let links: Vec<String> = singles.iter().map(|(f, c)| format!("[{c}]({f})")).collect();
            let _ = write!(self.body, "Each image alone: {}.\n\n", links.join(" · "));
        }
        Ok(())
    }

    /// Images in one row, each with its caption below. `width` is the width of
    /// every image in pixels: images are shown at their native size (a wide
    /// row scrolls rather than shrink them).
    pub fn images_side_by_side(&mut self, images: &[(String, String)], width: usize) {
        self.body.push_str("<table><tr>\n");
        for (file, caption) in images {
            let _ = writeln!(
                self.body,
                "<td align=\"center\" valign=\"top\"><img src=\"{file}\" width=\"{width}\" alt=\"{}\"><br>{caption}</td>",
                escape_alt(caption)
            );
        }
        self.body.push_str("</tr></table>\n\n");
    }

    /// Figures (charts) in one row, sharing the width of the page.
    pub fn figures_side_by_side(&mut self, figures: &[(String, String)]) {
        let width = 100 / figures.len().max(1);
        self.body.push_str("<table><tr>\n");
        for (file, caption) in figures {
            let _ = writeln!(
                self.body,
                "<td align=\"center\" width=\"{width}%\"><img src=\"{file}\" width=\"100%\" alt=\"{}\"><br>{caption}</td>",
                escape_alt(caption)
            );
        }
        self.body.push_str("</tr></table>\n\n");
    }

    /// A markdown table; a `|` inside a cell is escaped so it cannot shift
    /// the columns.
    pub fn table(&mut self, headers: &[&str], rows: &[Vec<String>]) {
        let cells = |r: &[String]| r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ");
        let headers: Vec<String> = headers.iter().map(|h| h.to_string()).collect();
        let _ = writeln!(self.body, "| {} |", cells(&headers));
        let _ = writeln!(self.body, "|{}", "---|".repeat(headers.len()));
        for r in rows {
            let _ = writeln!(self.body, "| {} |", cells(r));
        }
        self.body.push('\n');
    }

    /// A named curve, stored as `[[x, y], ...]`.
    pub fn series(&mut self, name: &str, points: &[(f64, f64)]) {
        let v: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y]).collect();
        self.series.insert(name.to_string(), json!(v));
    }

    /// The section's markdown: title, summary, how it was run, the verdicts,
    /// then the body.
    pub fn markdown(
        &self,
        name: &str,
        slides: &str,
        summary: &str,
        meta: &str,
        claims: &[Claim],
    ) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "## `{name}` — slides {slides}\n");
        let _ = writeln!(s, "{summary}\n");
        let _ = writeln!(s, "{meta}\n");
        if !claims.is_empty() {
            let _ = writeln!(s, "### Verdicts\n");
            let _ = writeln!(
                s,
                "Each claim is judged from a 95% interval over independent replicates: it \
                 holds or fails only when the whole interval clears its threshold; otherwise it \
                 is unresolved, with the number of replicates that would settle it.\n"
            );
            for c in claims {
                let _ = writeln!(s, "{}", c.markdown());
            }
            s.push('\n');
        }
        s.push_str(&self.body);
        s
    }
}

/// A table cell: `|` escaped, line breaks as spaces.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// Text safe inside an HTML attribute or a markdown image's alt text.
fn escape_alt(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace(['[', ']'], "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_cells_escape_pipes() {
        let mut r = Report::new(Path::new("."));
        r.table(&["|dt|", "b"], &[vec!["|x|".into(), "1".into()]]);
        assert_eq!(r.body, "| \\|dt\\| | b |\n|---|---|\n| \\|x\\| | 1 |\n\n");
    }
}
