//! Checks of assignment 06, the adaptive mutation size: a walk of width θ
//! on a narrow peak, θ adapted after every mutation by the solution. The
//! acceptance must settle at its target (0.234 and 0.5), θ must settle and
//! stay above its floor, and the chain must still sample the target.

use metro::engine::{Chain, Mutation, Proposal, run_parallel};
use metro::error::{Error, Result};
use metro::grade::{Check, Grading};
use metro::oned::Interval;
use metro::plot::{Line, LineChart};
use metro::report::num;
use metro::rng::{Rng, uniform};
use metro::stats::{Histogram, chi_square, interval, mean, reference_masses};

/// The signature of the solution.
pub type AdaptFn = fn(f64, u64, u64, f64, f64) -> f64;

const SIGMA: f64 = 0.02;
const FLOOR: f64 = 1e-4;
const THETA0: f64 = 1.0;

fn peak(x: f64) -> f64 {
    (-0.5 * ((x - 0.5) / SIGMA).powi(2)).exp()
}

/// A walk x' = x + θ(ξ − ½) whose θ the solution adapts after each step.
#[derive(Clone)]
struct Adapted {
    theta: f64,
    mutations: u64,
    accepted: u64,
    target: f64,
    adapt: AdaptFn,
    lowest: f64,
}

impl Mutation<f64> for Adapted {
    const SYMMETRIC: bool = true;
    fn propose(&self, x: &f64, rng: &mut Rng) -> Proposal<f64> {
        Proposal {
            state: x + self.theta * (uniform(rng) - 0.5),
            kind: 0,
        }
    }
    fn ln_density(&self, x: &f64, y: &f64) -> f64 {
        if (y - x).abs() <= 0.5 * self.theta {
            -self.theta.ln()
        } else {
            f64::NEG_INFINITY
        }
    }
    fn observe(&mut self, _kind: usize, accepted: bool) {
        self.mutations += 1;
        self.accepted += accepted as u64;
        self.theta = (self.adapt)(
            self.theta,
            self.accepted,
            self.mutations,
            self.target,
            FLOOR,
        );
        self.lowest = self.lowest.min(self.theta);
    }
    fn kind_names(&self) -> Vec<String> {
        vec!["adapted walk".into()]
    }
}

/// One chain: θ and the acceptance since the last checkpoint at each of
/// `marks`, the cumulative acceptance at the end (what the rule adapts on),
/// the lowest θ, and the final state.
struct Trajectory {
    theta: Vec<f64>,
    recent: Vec<f64>,
    cumulative: f64,
    lowest: f64,
    x: f64,
}

fn run(
    adapt: AdaptFn,
    target: f64,
    marks: &[u64],
    chains: usize,
    seed: u64,
) -> Result<Vec<Trajectory>> {
    let f = Interval {
        lo: 0.0,
        hi: 1.0,
        f: peak,
    };
    run_parallel(chains, seed, |_, rng| {
        let m = Adapted {
            theta: THETA0,
            mutations: 0,
            accepted: 0,
            target,
            adapt,
            lowest: THETA0,
        };
        let mut chain = Chain::new(&f, m, 0.5, rng).map_err(Error::from)?;
        let (mut theta, mut recent) = (Vec::new(), Vec::new());
        let (mut last_m, mut last_a) = (0, 0);
        for &n in marks {
            chain.run(n - chain.steps, &mut ()).map_err(Error::from)?;
            let m = &chain.mutation;
            theta.push(m.theta);
            recent.push((m.accepted - last_a) as f64 / (m.mutations - last_m).max(1) as f64);
            (last_m, last_a) = (m.mutations, m.accepted);
        }
        let m = &chain.mutation;
        Ok(Trajectory {
            theta,
            recent,
            cumulative: m.accepted as f64 / m.mutations.max(1) as f64,
            lowest: m.lowest,
            x: chain.x,
        })
    })
    .into_iter()
    .collect()
}

pub fn grade(adapt: AdaptFn, g: &Grading) -> Result<(Vec<Check>, Vec<String>)> {
    let marks = metro::curve::checkpoints(10, 200_000, 6);
    let mut checks = Vec::new();
    let mut traces = Vec::new();
    for (k, target) in [0.234, 0.5].into_iter().enumerate() {
        let t = run(adapt, target, &marks, 16, g.seed ^ k as u64)?;
        let e = interval::mean(&t.iter().map(|c| c.cumulative).collect::<Vec<_>>());
        let theta_end = mean(
            &t.iter()
                .map(|c| *c.theta.last().expect("marks"))
                .collect::<Vec<_>>(),
        );
        let theta_start = mean(&t.iter().map(|c| c.theta[1]).collect::<Vec<_>>());
        // The rule drives the cumulative rate to its target only at the pace of
        // its 1/i gains: the reference lands within ±0.03 here; a rule that
        // goes the wrong way ends near 0 or 1.
        let (lo, hi) = (target - 0.05, target + 0.05);
        let diagnosis = if e.value < target - 0.1 && theta_end > theta_start {
            "θ moves the wrong way: when the acceptance is below the target θ must shrink — θ ← θ + (A − target)/i"
        } else if e.value > target + 0.1 && theta_end < theta_start {
            "θ moves the wrong way: when the acceptance is above the target θ must grow — θ ← θ + (A − target)/i"
        } else {
            "the acceptance does not settle at the target: θ ← θ + (A − target)/i with A the cumulative rate accepted/i"
        };
        checks.push(
            Check::new(
                format!("the acceptance rate A settles at its target {target}"),
                e.lo >= lo && e.hi <= hi,
                format!(
                    "A after 200,000 mutations, 16 chains: {} (wanted within [{}, {}]); θ {} → {}",
                    e.show(),
                    num(lo),
                    num(hi),
                    num(theta_start),
                    num(theta_end)
                ),
            )
            .diagnose(diagnosis),
        );
        if k == 0 {
            // θ over the last decade of the run: settles when its corrections die out.
            let n = t[0].theta.len();
            let late_change = mean(
                &t.iter()
                    .map(|c| ((c.theta[n - 1] - c.theta[n - 7]) / c.theta[n - 1]).abs())
                    .collect::<Vec<_>>(),
            );
            checks.push(
                Check::new(
                    "θ settles: over the last decade of mutations it moves by less than 10%",
                    late_change < 0.1,
                    format!("mean |Δθ/θ| over the last decade {}", num(late_change)),
                )
                .diagnose("divide the correction by i: without the 1/i, θ keeps jumping and never settles (and the chain does not stay a valid sampler)"),
            );
            let lowest = t.iter().map(|c| c.lowest).fold(f64::INFINITY, f64::min);
            checks.push(
                Check::new(
                    format!("θ stays at or above its floor {FLOOR}"),
                    lowest >= FLOOR && lowest.is_finite(),
                    format!("lowest θ over every step of 16 chains {}", num(lowest)),
                )
                .diagnose("keep θ at least `floor` (max(floor, …)): a θ of 0 or below never moves"),
            );
            traces = t;
        }
    }
    // The adapted chain still samples the peak.
    let finals = run(adapt, 0.234, &[20_000], 2_000, g.seed ^ 9)?;
    let (lo, hi) = (0.5 - 4.0 * SIGMA, 0.5 + 4.0 * SIGMA);
    let mut h = Histogram::new(lo, hi, 20);
    for t in &finals {
        h.add(t.x, 1.0);
    }
    let c = chi_square(&h.weights(), &reference_masses(peak, &h.edges()));
    checks.push(
        Check::new(
            "the adapted chain samples the peak (χ² of 2,000 chains' final states)",
            c.p_value > 1e-3,
            format!("χ² = {:.1} on {} dof, p = {:.3e}", c.statistic, c.dof, c.p_value),
        )
        .diagnose("adaptation that does not die out (or goes the wrong way) leaves the chain off its target"),
    );
    let x: Vec<f64> = marks.iter().map(|&m| m as f64).collect();
    let mean_at = |f: &dyn Fn(&Trajectory, usize) -> f64| -> Vec<(f64, f64)> {
        (0..marks.len())
            .map(|i| {
                (
                    x[i],
                    mean(&traces.iter().map(|c| f(c, i)).collect::<Vec<_>>()),
                )
            })
            .collect()
    };
    let fig_theta = LineChart::new(
        "θ over the chain (target acceptance 0.234, mean of 16 chains)",
        "mutations",
        "θ (width of the walk)",
    )
    .log_log()
    .line(Line::new("θ", mean_at(&|c, i| c.theta[i])))
    .save(g.dir, "theta")?;
    let fig_acc = LineChart::new(
        "Acceptance since the last checkpoint (mean of 16 chains)",
        "mutations",
        "acceptance",
    )
    .log_x()
    .line(Line::new("acceptance", mean_at(&|c, i| c.recent[i])))
    .hline(0.234, "target 0.234")
    .save(g.dir, "acceptance")?;
    Ok((checks, vec![fig_theta, fig_acc]))
}

/// The common wrong answers.
pub mod wrong {
    /// Adapts the wrong way.
    pub fn wrong_sign(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta - (accepted as f64 / i as f64 - target) / i as f64).max(floor)
    }

    /// No 1/i: the corrections never die out.
    pub fn no_decay(theta: f64, accepted: u64, i: u64, target: f64, floor: f64) -> f64 {
        (theta + 0.05 * (accepted as f64 / i as f64 - target)).max(floor)
    }
}
