//! What the graders share: the figure of a histogram against the density it
//! should match.

use metro::error::Result;
use metro::grade::Grading;
use metro::plot::{HistPanel, save_histograms};

/// `masses` of the bins between `edges` drawn as a density against `pdf`
/// (normalised on the edges' range), as `<stem>.png` in the report folder.
pub fn histogram_figure(
    g: &Grading,
    stem: &str,
    title: &str,
    edges: &[f64],
    masses: &[f64],
    pdf: impl Fn(f64) -> f64,
    pdf_name: &str,
) -> Result<String> {
    let (lo, hi) = (edges[0], *edges.last().expect("edges"));
    let density: Vec<f64> = masses
        .iter()
        .zip(edges.windows(2))
        .map(|(m, e)| m / (e[1] - e[0]))
        .collect();
    let panel = HistPanel {
        title: title.to_string(),
        edges: edges.to_vec(),
        density,
        reference: (0..=400)
            .map(|i| lo + (hi - lo) * i as f64 / 400.0)
            .map(|x| (x, pdf(x)))
            .collect(),
        reference_name: pdf_name.to_string(),
    };
    save_histograms(g.dir, stem, title, &[panel], 1)
}
