//! What a `metro sample` run measured: one repeat ([`Once`]), the means
//! and intervals over repeats ([`Repeated`]), and the whole result that
//! `--json` writes and `metro serve` streams ([`SampleResult`]).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::stats::interval::{self, Estimate};

use super::chains::Sampler;

/// A region of the domain holding one mode of the target.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    pub lo: f64,
    pub hi: f64,
    /// Its exact share of the target's mass (quadrature).
    pub exact_mass: f64,
    /// The share of the recorded weight the chains put there.
    pub mass: f64,
    /// Moves of a chain's state from one mode region to another, per chain.
    pub crossings_per_chain: f64,
}

/// The bin of the histogram whose mass has the lowest ESS.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct WorstBin {
    pub lo: f64,
    pub hi: f64,
    pub ess: f64,
}

/// The diagnostics of one run beyond the histogram's ESS and R̂.
#[derive(Debug, Clone, Serialize)]
pub struct Diagnostics {
    /// Rank-normalised split R̂ of x (Vehtari et al. 2021; ArviZ
    /// `rhat(method="rank")`): the larger of `rank_rhat_bulk` and
    /// `rank_rhat_folded`. Flagged above 1.01.
    pub rank_rhat: f64,
    /// R̂ of the rank-normalised split chains (locations).
    pub rank_rhat_bulk: f64,
    /// R̂ of the rank-normalised split chains folded about the median
    /// (spreads).
    pub rank_rhat_folded: f64,
    /// Bulk ESS of x, in kept states (ArviZ `ess(method="bulk")`). Flagged
    /// below 100 per chain.
    pub bulk_ess: f64,
    /// Tail ESS of x: the smaller ESS of I(x ≤ q05) and I(x ≤ q95), in kept
    /// states. Flagged below 100 per chain.
    pub tail_ess: f64,
    /// The rank diagnostics see every `trace_stride`-th state of each chain,
    /// `trace_draws` of them per chain (what `--traces` writes).
    pub trace_stride: u64,
    pub trace_draws: usize,
    /// The histogram's ESS and R̂ come from this many batches per chain.
    pub batches_per_chain: usize,
    /// The histogram bin of lowest ESS (none without 4 batches).
    pub worst_bin: Option<WorstBin>,
    /// What flagged the run: `rank_rhat`, `bulk_ess`, `tail_ess`, `rhat`
    /// (the histogram's); empty when nothing did.
    pub flagged_by: Vec<String>,
}

/// One run of all chains.
#[derive(Debug, Clone, Serialize)]
pub struct Once {
    pub seed: u64,
    pub acceptance_rate: f64,
    pub acceptance_by_mutation: BTreeMap<String, f64>,
    pub density: Vec<f64>,
    pub l1_error: f64,
    /// Effective sample size of the pooled histogram, from the batch masses
    /// of all chains around the pooled histogram and their multi-chain ESS
    /// ([`crate::stats::HistogramMixing`]).
    pub ess: f64,
    /// Split-chain Gelman–Rubin R̂ of the chains' batch masses; above 1.05
    /// the chains disagree and the histogram is not to be trusted.
    pub rhat: f64,
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
    pub modes: Vec<Mode>,
    /// Every chain's kept states (the first repeat only).
    #[serde(skip)]
    pub(super) traces: Vec<Vec<f64>>,
}

impl Once {
    /// Every chain's kept states, when this repeat kept them (the first).
    pub fn traces_kept(&self) -> &[Vec<f64>] {
        &self.traces
    }
}

/// The mean and 95% interval of each number over the repeats.
#[derive(Debug, Clone, Serialize)]
pub struct Repeated {
    pub repeats: usize,
    pub l1_error: Estimate,
    pub ess: Estimate,
    pub rhat: Estimate,
    pub worst_bin_ess: Estimate,
    pub rank_rhat: Estimate,
    pub bulk_ess: Estimate,
    pub tail_ess: Estimate,
    /// Repeats flagged by anything, and by each diagnostic.
    pub flagged: usize,
    pub flagged_by: BTreeMap<String, usize>,
    pub acceptance_rate: Estimate,
    /// Per mode region: its share of the weight, and crossings per chain.
    pub mode_mass: Vec<Estimate>,
    pub mode_crossings: Vec<Estimate>,
}

/// What `--json` writes.
#[derive(Debug, Clone, Serialize)]
pub struct SampleResult {
    pub steps: u64,
    pub chains: usize,
    pub acceptance_rate: f64,
    pub acceptance_by_mutation: BTreeMap<String, f64>,
    pub edges: Vec<f64>,
    pub density: Vec<f64>,
    pub reference_density: Vec<f64>,
    pub l1_error: f64,
    pub ess: f64,
    pub rhat: f64,
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
    pub modes: Vec<Mode>,
    /// With `--repeat K` > 1: every repeat, and their means with intervals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repeated: Option<Repeated>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub repeats: Vec<Once>,
    pub elapsed_s: f64,
}

impl Sampler {
    /// The result of every repeat `all` (in repeat order, the first with its
    /// traces), which took `elapsed_s`.
    pub fn result(&self, all: Vec<Once>, elapsed_s: f64) -> SampleResult {
        let s = &self.settings;
        let repeated = (all.len() > 1).then(|| {
            let of =
                |g: &dyn Fn(&Once) -> f64| interval::mean(&all.iter().map(g).collect::<Vec<_>>());
            Repeated {
                repeats: all.len(),
                l1_error: of(&|o| o.l1_error),
                ess: of(&|o| o.ess),
                rhat: of(&|o| o.rhat),
                worst_bin_ess: of(&|o| o.diagnostics.worst_bin.map_or(f64::NAN, |w| w.ess)),
                rank_rhat: of(&|o| o.diagnostics.rank_rhat),
                bulk_ess: of(&|o| o.diagnostics.bulk_ess),
                tail_ess: of(&|o| o.diagnostics.tail_ess),
                flagged: all
                    .iter()
                    .filter(|o| !o.diagnostics.flagged_by.is_empty())
                    .count(),
                flagged_by: ["rank_rhat", "bulk_ess", "tail_ess", "rhat"]
                    .into_iter()
                    .map(|d| {
                        let n = all
                            .iter()
                            .filter(|o| o.diagnostics.flagged_by.iter().any(|f| f == d))
                            .count();
                        (d.to_string(), n)
                    })
                    .collect(),
                acceptance_rate: of(&|o| o.acceptance_rate),
                mode_mass: (0..self.regions.len())
                    .map(|k| of(&|o| o.modes[k].mass))
                    .collect(),
                mode_crossings: (0..self.regions.len())
                    .map(|k| of(&|o| o.modes[k].crossings_per_chain))
                    .collect(),
            }
        });
        let width = (self.hi - self.lo) / s.bins as f64;
        let first = &all[0];
        SampleResult {
            steps: s.steps,
            chains: s.chains,
            acceptance_rate: first.acceptance_rate,
            acceptance_by_mutation: first.acceptance_by_mutation.clone(),
            density: first.density.clone(),
            reference_density: self.reference.iter().map(|m| m / width).collect(),
            l1_error: first.l1_error,
            edges: self.edges.clone(),
            ess: first.ess,
            rhat: first.rhat,
            diagnostics: first.diagnostics.clone(),
            modes: first.modes.clone(),
            repeats: if all.len() > 1 {
                all.clone()
            } else {
                Vec::new()
            },
            repeated,
            elapsed_s,
        }
    }
}
