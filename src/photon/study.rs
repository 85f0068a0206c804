//! One run of one method on one scene, measured at checkpoints: the errors
//! of [`super::metric`] against the reference vs run time, the chain's θ and acceptance, the V_c
//! counts, what fraction of the traced paths contributed, and the per-point
//! batch-means ESS.

use serde::{Deserialize, Serialize};

use crate::curve::{ErrorPoint, Seconds};
use crate::error::Result;
use crate::render::geometry::Vec3;
use crate::rng::Generator;

use super::batches::PointEss;
use super::grid::MeasurementGrid;
use super::mcmc::{
    ChainConfig, Estimator, KIND_MUTATION, Theta, Uniform, VisibilityChain, error_curve,
};
use super::metric::{Errors, PointMetrics};
use crate::render::QuadScene;

/// What is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Uniform photon tracing, the baseline.
    Uniform,
    /// The visibility chain with this mutation-size rule; `replica_exchange`
    /// false is the mutation-only ablation.
    Chain {
        theta: Theta,
        replica_exchange: bool,
    },
}

/// A chain's state at a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainPoint {
    pub iterations: u64,
    pub theta: f64,
    /// Cumulative acceptance rate of the mutations (what the rule adapts
    /// on); None before any mutation was proposed (every iteration so far
    /// an exchange).
    pub acceptance: Option<f64>,
    /// Acceptance of the mutations since the previous checkpoint (None when
    /// none was proposed).
    pub recent_acceptance: Option<f64>,
}

/// Everything one run measured.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// One error curve per metric of [`super::metric::NAMES`].
    pub curves: Vec<Vec<ErrorPoint>>,
    /// Chain with [`Study::known_vc`]: the same metrics of its average
    /// scaled by the exact V_c, at the same checkpoints and times (else empty).
    pub known_vc_curves: Vec<Vec<ErrorPoint>>,
    /// Each point's squared relative error at the last checkpoint.
    pub point_errors: Vec<f64>,
    /// The estimate at every checkpoint (only when asked for).
    pub estimates: Vec<Vec<Vec3>>,
    pub chain: Vec<ChainPoint>,
    pub counts: RunCounts,
    /// Per-point batch-means ESS over the run ([`super::batches`]); a
    /// chain's is computed at [`Study::known_vc`] when given, so that it does
    /// not track the luck of its own V̂_c.
    pub ess: Option<PointEss>,
    pub final_estimate: Vec<Vec3>,
}

/// What a run traced: the counts behind its V_c, its waste and its lights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunCounts {
    /// The uniform samples behind the V_c estimate (uniform tracing: its
    /// paths; a chain: its replica's, the start search excluded) and how
    /// many were visible.
    pub uniform_samples: u64,
    pub uniform_visible: u64,
    /// Paths traced (a chain's start search included) and how many were visible.
    pub paths_traced: u64,
    pub visible_traced: u64,
    /// Photons that reached a measurement point and were recorded.
    pub recorded: u64,
    /// Fraction of iterations (chain) or visible paths (uniform) on light 0.
    pub share_light0: f64,
    /// Times the chain's current path changed light.
    pub light_switches: u64,
}

impl RunCounts {
    /// The share of traced paths that reached a measurement point.
    pub fn fraction_contributing(&self) -> f64 {
        self.visible_traced as f64 / self.paths_traced.max(1) as f64
    }
}

/// A scene with its measurement points and reference metrics, and the
/// checkpoints (paths for uniform tracing, iterations for a chain) the runs
/// stop at.
pub struct Study<'a> {
    pub scene: &'a QuadScene,
    pub grid: &'a MeasurementGrid,
    pub metrics: &'a PointMetrics,
    pub uniform_checkpoints: &'a [u64],
    pub chain_checkpoints: &'a [u64],
    /// Uniform samples a chain tries for a visible start.
    pub start_tries: u64,
    /// Uniform samples per chain iteration ([`ChainConfig::uniform_per_iteration`]).
    pub uniform_per_iteration: u32,
    /// Batches of the per-point ESS over each run (0: none; the bookkeeping
    /// runs inside the timed loop, so a timed run should have none).
    pub ess_batches: usize,
    /// The exact V_c (the reference's), when a chain should also be
    /// measured as if it knew it: its average scaled by V_c instead of V̂_c.
    pub known_vc: Option<f64>,
}

/// Curves per metric from the checkpoints' metrics.
fn by_metric(points: &[(u64, Seconds, Errors)]) -> Vec<Vec<ErrorPoint>> {
    (0..super::metric::NAMES.len())
        .map(|k| {
            points
                .iter()
                .map(|&(steps, seconds, e)| ErrorPoint {
                    steps,
                    seconds,
                    error: e[k],
                })
                .collect()
        })
        .collect()
}

impl Study<'_> {
    /// Run `method`, measuring every metric against the reference at each
    /// checkpoint; `keep_estimates` also keeps the estimates there. `rng`
    /// drives uniform tracing, or a chain's start search and mutations;
    /// `uniform_rng` a chain's uniform replica.
    pub fn run(
        &self,
        method: Method,
        keep_estimates: bool,
        rng: Generator,
        uniform_rng: Generator,
    ) -> Result<RunOutcome> {
        let (scene, grid, metrics) = (self.scene, self.grid, self.metrics);
        let mut estimates = Vec::new();
        let batch_len =
            |marks: &[u64]| marks.last().copied().unwrap_or(0) / self.ess_batches.max(1) as u64;
        match method {
            Method::Uniform => {
                let mut u = Uniform::new(scene, grid, rng);
                if self.ess_batches >= 2 {
                    u = u.with_batches(self.ess_batches, batch_len(self.uniform_checkpoints));
                }
                let points =
                    error_curve(&mut u, self.uniform_checkpoints, Seconds(0.0), |_, e| {
                        if keep_estimates {
                            estimates.push(e.to_vec());
                        }
                        metrics.errors(e)
                    })?;
                let final_estimate = u.estimate();
                Ok(RunOutcome {
                    curves: by_metric(&points),
                    known_vc_curves: Vec::new(),
                    point_errors: metrics.point_errors(&final_estimate),
                    estimates,
                    chain: Vec::new(),
                    counts: RunCounts {
                        uniform_samples: u.paths,
                        uniform_visible: u.visible,
                        paths_traced: u.paths,
                        visible_traced: u.visible,
                        recorded: u.recorded,
                        share_light0: u.visible_light0 as f64 / u.visible.max(1) as f64,
                        light_switches: 0,
                    },
                    ess: u.ess(),
                    final_estimate,
                })
            }
            Method::Chain {
                theta,
                replica_exchange,
            } => {
                let config = ChainConfig {
                    theta,
                    replica_exchange,
                    start_tries: self.start_tries,
                    uniform_per_iteration: self.uniform_per_iteration,
                };
                let mut c = VisibilityChain::new(scene, grid, config, rng, uniform_rng)?;
                if self.ess_batches >= 2 {
                    c = c.with_batches(self.ess_batches, batch_len(self.chain_checkpoints));
                }
                let mut chain = Vec::with_capacity(self.chain_checkpoints.len());
                let mut known = Vec::new();
                let (mut last_m, mut last_a) = (0u64, 0u64);
                let known_estimate = |c: &VisibilityChain, vc: f64| -> Vec<Vec3> {
                    let k = vc / c.iterations.max(1) as f64;
                    c.sum().iter().map(|&s| s * k).collect()
                };
                let setup = c.start_seconds;
                let points = error_curve(&mut c, self.chain_checkpoints, setup, |c, e| {
                    let (m, a) = (
                        c.stats.proposed[KIND_MUTATION],
                        c.stats.accepted[KIND_MUTATION],
                    );
                    chain.push(ChainPoint {
                        iterations: c.iterations,
                        theta: c.mutation.theta,
                        acceptance: (m > 0).then(|| c.acceptance()),
                        recent_acceptance: (m > last_m)
                            .then(|| (a - last_a) as f64 / (m - last_m) as f64),
                    });
                    (last_m, last_a) = (m, a);
                    if let Some(vc) = self.known_vc {
                        known.push(metrics.errors(&known_estimate(c, vc)));
                    }
                    if keep_estimates {
                        estimates.push(e.to_vec());
                    }
                    metrics.errors(e)
                })?;
                let known_points: Vec<(u64, Seconds, Errors)> = points
                    .iter()
                    .zip(&known)
                    .map(|(&(s, t, _), &k)| (s, t, k))
                    .collect();
                let final_estimate = c.estimate();
                let ess = c.recording_ess(self.known_vc);
                Ok(RunOutcome {
                    curves: by_metric(&points),
                    known_vc_curves: if known.is_empty() {
                        Vec::new()
                    } else {
                        by_metric(&known_points)
                    },
                    point_errors: metrics.point_errors(&final_estimate),
                    estimates,
                    chain,
                    counts: RunCounts {
                        uniform_samples: c.uniform_samples,
                        uniform_visible: c.uniform_visible,
                        paths_traced: c.paths_traced(),
                        visible_traced: c.visible_traced(),
                        recorded: c.recorded,
                        share_light0: c.on_light0 as f64 / c.iterations.max(1) as f64,
                        light_switches: c.light_switches,
                    },
                    ess,
                    final_estimate,
                })
            }
        }
    }
}
