//! What the graders share: the figure of a histogram against the density it
//! should match, the finiteness guard every measured quantity passes before
//! it is compared, and the two statistical bounds with their error rates.
//!
//! **The false-failure budget.** A correct solution must pass at every seed,
//! so each statistical check is set for a false-failure rate of about 1e-6
//! (χ²: p > [`P_MIN`]; a mean: |mean − truth| ≤ [`Z`] standard errors,
//! two-sided 5.7e-7). `metro grade all` runs about 20 statistical checks, so
//! a correct solution fails somewhere with probability about 2e-5 per seed,
//! 1e-3 over the 50 seeds CI's sweep uses. The wrong answers these checks
//! catch miss by tens to thousands of standard errors (χ² p below 1e-30), so
//! the wide bound costs no power that matters; each check's own comment says
//! what its statistic's spread is.

use std::sync::Arc;

use metro::engine::{Kinds, Mutation, Proposal};
use metro::error::Result;
use metro::grade::{Check, Grading};
use metro::plot::{HistPanel, save_histograms};
use metro::report::num;
use metro::rng::Generator;

/// χ² checks pass at p > 1e-6. Pearson's approximation is good to that tail
/// here: every bin expects hundreds of counts.
pub const P_MIN: f64 = 1e-6;

/// Mean checks pass within 5 standard errors (normal two-sided 5.7e-7; the
/// means are of 200 to 200,000 independent runs, normal to that tail).
pub const Z: f64 = 5.0;

/// `what` as the student reads it: "NaN", "inf" or "-inf".
pub fn show_non_finite(v: f64) -> &'static str {
    if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// A failed check for a non-finite value: "your `what` returned NaN at `at`".
pub fn non_finite(name: impl Into<String>, what: &str, v: f64, at: &str) -> Check {
    Check::new(
        name,
        false,
        format!("your {what} returned {} at {at}", show_non_finite(v)),
    )
    .diagnose(format!(
        "your {what} returned {} at {at}: a non-finite number poisons every sum it enters, so nothing after it can be judged",
        show_non_finite(v)
    ))
}

/// The mean of independent runs and its standard error, with the first
/// non-finite run, if any.
#[derive(Debug, Clone, Copy)]
pub struct MeanSe {
    pub mean: f64,
    pub se: f64,
    pub n: usize,
}

impl MeanSe {
    /// `Err(index)` of the first non-finite value.
    pub fn of(values: &[f64]) -> std::result::Result<MeanSe, usize> {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(k);
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        Ok(MeanSe {
            mean,
            se: (var / n as f64).sqrt(),
            n,
        })
    }

    /// Whether the mean covers `truth` within [`Z`] standard errors.
    pub fn covers(&self, truth: f64) -> bool {
        (self.mean - truth).abs() <= Z * self.se
    }

    /// How many standard errors from `truth`.
    pub fn z(&self, truth: f64) -> f64 {
        (self.mean - truth) / self.se
    }

    /// "0.1251 ± 0.0004 (1 se) vs exact 0.125, z = 0.3".
    pub fn show(&self, truth: f64) -> String {
        format!(
            "{} ± {} (1 s.e., {} runs) vs exact {}, z = {:.1}",
            num(self.mean),
            num(self.se),
            self.n,
            num(truth),
            self.z(truth)
        )
    }
}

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

/// What the checks ask of a student's mutation, as an object: the checks and
/// the engine code they run are compiled once, here, for [`Erased`], instead
/// of again for each solution's type in the crate that names it (which an
/// edit of a `solution.rs` recompiles).
pub trait ObjectMutation: Send + Sync {
    fn is_symmetric(&self) -> bool;
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64>;
    fn ln_density(&self, x: &f64, y: &f64) -> f64;
    fn kinds(&self) -> Kinds;
}

impl<M: Mutation<f64> + Send + Sync> ObjectMutation for M {
    fn is_symmetric(&self) -> bool {
        Mutation::is_symmetric(self)
    }
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        Mutation::propose(self, x, rng)
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        Mutation::ln_density(self, x, y)
    }
    fn kinds(&self) -> Kinds {
        Mutation::kinds(self)
    }
}

/// A student's mutation behind one type; its `is_symmetric` is the student's own answer.
#[derive(Clone)]
pub struct Erased(Arc<dyn ObjectMutation>);

impl Erased {
    pub fn new<M: Mutation<f64> + Send + Sync + 'static>(m: M) -> Erased {
        Erased(Arc::new(m))
    }
}

impl Mutation<f64> for Erased {
    fn propose(&self, x: &f64, rng: &mut Generator) -> Proposal<f64> {
        self.0.propose(x, rng)
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        self.0.ln_density(x, y)
    }
    fn is_symmetric(&self) -> bool {
        self.0.is_symmetric()
    }
    fn kinds(&self) -> Kinds {
        self.0.kinds()
    }
}
