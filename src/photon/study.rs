//! One run of one method on one scene, measured at checkpoints: the error
//! against the reference vs run time, the chain's θ and acceptance, V_c, and
//! what fraction of the traced paths contributed.

use serde::Serialize;

use crate::error::Result;
use crate::render::geometry::Vec3;
use crate::rng::Rng;
use crate::stats::ErrorPoint;

use super::grid::MeasurementGrid;
use super::mcmc::{ChainConfig, Estimator, Theta, Uniform, VisibilityChain, error_curve};
use super::scene::PhotonScene;
use super::{mean_luminance, relative_rmse};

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
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct ChainPoint {
    pub iterations: u64,
    pub theta: f64,
    /// Cumulative acceptance rate of the mutations (what the rule adapts on).
    pub acceptance: f64,
    /// Acceptance of the mutations since the previous checkpoint.
    pub recent_acceptance: f64,
}

/// Everything one run measured.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    pub curve: Vec<ErrorPoint>,
    /// The estimate at every checkpoint (only when asked for).
    pub estimates: Vec<Vec<Vec3>>,
    pub chain: Vec<ChainPoint>,
    pub vc: f64,
    pub paths_traced: u64,
    pub visible_traced: u64,
    /// Photons that reached a measurement point and were recorded.
    pub recorded: u64,
    /// Fraction of iterations (chain) or visible paths (uniform) on light 0.
    pub share_light0: f64,
    /// Mean luminance of the final estimate over the measurement points.
    pub final_mean: f64,
    /// Effectively independent visible paths: the visible paths of uniform
    /// tracing; a chain's iterations / τ of its contribution trace.
    pub effective_paths: f64,
    /// Times the chain's current path changed light.
    pub light_switches: u64,
    pub final_estimate: Vec<Vec3>,
}

impl RunOutcome {
    pub fn fraction_contributing(&self) -> f64 {
        self.visible_traced as f64 / self.paths_traced.max(1) as f64
    }
    pub fn paths_per_recorded_photon(&self) -> f64 {
        self.paths_traced as f64 / self.recorded.max(1) as f64
    }
}

/// A scene with its measurement points and reference, and the checkpoints
/// (paths for uniform tracing, iterations for a chain) the runs stop at.
pub struct Study<'a> {
    pub scene: &'a PhotonScene,
    pub grid: &'a MeasurementGrid,
    pub reference: &'a [Vec3],
    pub uniform_checkpoints: &'a [u64],
    pub chain_checkpoints: &'a [u64],
    /// Uniform samples a chain tries for a visible start.
    pub start_tries: u64,
}

impl Study<'_> {
    /// Run `method`, measuring the relative RMSE against the reference at
    /// each checkpoint; `keep_estimates` also keeps the estimates there.
    pub fn run(&self, method: Method, keep_estimates: bool, rng: Rng) -> Result<RunOutcome> {
        run_method(self, method, keep_estimates, rng)
    }
}

fn run_method(s: &Study, method: Method, keep_estimates: bool, rng: Rng) -> Result<RunOutcome> {
    let (scene, grid, reference) = (s.scene, s.grid, s.reference);
    let mut estimates = Vec::new();
    match method {
        Method::Uniform => {
            let mut u = Uniform::new(scene, grid, rng);
            let curve = error_curve(
                &mut u,
                s.uniform_checkpoints,
                0.0,
                |e| relative_rmse(e, reference),
                |u, _| {
                    if keep_estimates {
                        estimates.push(u.estimate());
                    }
                },
            )?;
            let final_estimate = u.estimate();
            Ok(RunOutcome {
                curve,
                estimates,
                chain: Vec::new(),
                vc: u.vc(),
                paths_traced: u.paths,
                visible_traced: u.visible,
                recorded: u.recorded,
                share_light0: u.visible_light0 as f64 / u.visible.max(1) as f64,
                final_mean: mean_luminance(&final_estimate),
                effective_paths: u.visible as f64,
                light_switches: 0,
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
                start_tries: s.start_tries,
            };
            let mut c = VisibilityChain::new(scene, grid, config, rng)?;
            let mut chain = Vec::with_capacity(s.chain_checkpoints.len());
            let (mut last_m, mut last_a) = (0u64, 0u64);
            let setup = c.start_seconds;
            let curve = error_curve(
                &mut c,
                s.chain_checkpoints,
                setup,
                |e| relative_rmse(e, reference),
                |c, _| {
                    let m = &c.mutation;
                    let dm = m.mutations - last_m;
                    chain.push(ChainPoint {
                        iterations: c.iterations,
                        theta: m.theta,
                        acceptance: m.acceptance(),
                        recent_acceptance: if dm == 0 {
                            f64::NAN
                        } else {
                            (m.accepted - last_a) as f64 / dm as f64
                        },
                    });
                    (last_m, last_a) = (m.mutations, m.accepted);
                    if keep_estimates {
                        estimates.push(c.estimate());
                    }
                },
            )?;
            let final_estimate = c.estimate();
            Ok(RunOutcome {
                curve,
                estimates,
                chain,
                vc: c.vc(),
                paths_traced: c.paths_traced(),
                visible_traced: c.visible_traced(),
                recorded: c.recorded,
                share_light0: c.on_light0 as f64 / c.iterations.max(1) as f64,
                final_mean: mean_luminance(&final_estimate),
                effective_paths: c.effective_paths(),
                light_switches: c.light_switches,
                final_estimate,
            })
        }
    }
}
