//! What an experiment is: four steps with typed data between them, as in a
//! lab notebook (and as criterion.rs keeps measurement, analysis and
//! reporting apart).
//!
//! - `measure(params, ctx) -> Measurements`: runs the chains; everything the
//!   run produced, serialisable, saved as `measurements.json`;
//! - `analyse(run) -> Analysis`: every interval, slope, ratio and efficiency
//!   the page states, computed once (each bootstrap's seed label written
//!   once); saved as `results.json`'s `results`;
//! - `judge(run, analysis) -> Vec<Claim>`: the verdicts, comparisons of the
//!   analysis with thresholds and nothing more;
//! - `draw(run, analysis, report)`: figures, tables and markdown, formatting
//!   what the analysis holds (the page lists the verdicts itself, from the
//!   claims judge made, so no draw can judge again).
//!
//! The runner always analyses, judges and draws from the measurements *read
//! back* from `measurements.json`, so `metro report NAME` re-draws a report
//! byte for byte without running a chain.

use indicatif::ProgressBar;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::curve::Seconds;
use crate::error::Result;
use crate::params::ParamSet;
use crate::report::Report;
use crate::verdict::Claim;

/// Default seed of every run: the year of the lecture.
pub const DEFAULT_SEED: u64 = 2003;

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
        crate::rng::derive_seed(self.seed, crate::rng::hash_label(label))
    }

    /// A progress bar on stderr ([`crate::progress::bar`]).
    pub fn progress(&self, len: u64, msg: &str) -> ProgressBar {
        crate::progress::bar(len, msg)
    }
}

/// One slide result, reproduced.
pub trait Experiment {
    const NAME: &'static str;
    const SLIDES: &'static str;
    const SUMMARY: &'static str;
    type Params: ParamSet;
    type Measurements: Serialize + DeserializeOwned;
    /// What the statistics make of the measurements: the estimates the claims
    /// compare and the page shows.
    type Analysis: Serialize;

    /// Run the chains and return everything they measured.
    fn measure(p: &Self::Params, ctx: &Ctx) -> Result<Self::Measurements>;

    /// Every statistic of the run, computed once: judge and draw only read it.
    fn analyse(run: &RunOf<Self>) -> Self::Analysis;

    /// The verdicts: the analysis compared with the claims' thresholds.
    fn judge(run: &RunOf<Self>, analysis: &Self::Analysis) -> Vec<Claim>;

    /// Figures and markdown into `report`, from the analysis.
    fn draw(run: &RunOf<Self>, analysis: &Self::Analysis, report: &mut Report) -> Result<()>;

    /// The claims whose regime this run's parameters leave (a film too
    /// small for the step a slide's claim depends on, a budget far below the
    /// slides'), one sentence each: the report names them above its verdicts.
    fn outside_regime(_run: &RunOf<Self>) -> Vec<String> {
        Vec::new()
    }

    /// The run's work in this experiment's own count (chain steps, camera
    /// samples, paths), summed over its parts: what its run time is taken
    /// to be proportional to. The cost estimate scales a measured run's time
    /// by it ([`Entry::estimate`]); `None` makes no estimate.
    fn work(_p: &Self::Params) -> Option<f64> {
        None
    }
}

/// A finished run as saved in `measurements.json`: how it was run, and what
/// it measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run<P, M> {
    pub experiment: String,
    pub slides: String,
    pub seed: u64,
    pub quick: bool,
    pub threads: usize,
    /// Wall-clock time of `measure`.
    pub elapsed: Seconds,
    pub params: P,
    pub measurements: M,
}

/// The run record of experiment `E`.
pub type RunOf<E> = Run<<E as Experiment>::Params, <E as Experiment>::Measurements>;

impl<P, M> Run<P, M> {
    /// A seed for one named part of the judging (a bootstrap), derived from
    /// the run's seed like [`Ctx::seed_for`].
    pub fn seed_for(&self, label: &str) -> u64 {
        crate::rng::derive_seed(self.seed, crate::rng::hash_label(label))
    }
}
