//! Estimators of ∫ f·g: the chain's mean of g (slide 33), plain Monte Carlo
//! (slide 31), the weighted starts of slides 36–37, and the statistics that
//! judge them (bias and MSE over independent runs, with confidence intervals).

use std::fmt::Debug;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::curve::Seconds;
use crate::engine::{InvalidTarget, Recorder, Target};
use crate::rng::{Generator, uniform};
use crate::stats::{mean, variance};

/// Σ w·g(x) over the recorded pairs. With expected-values recording the two
/// weights of a step sum to 1, so [`MeanOf::mean`] is the chain's estimate of
/// E_f[g] = ∫ f g / I(f).
#[derive(Debug, Clone)]
pub struct MeanOf<G> {
    pub g: G,
    sum: f64,
    weight: f64,
}

impl<G> MeanOf<G> {
    pub fn new(g: G) -> Self {
        MeanOf {
            g,
            sum: 0.0,
            weight: 0.0,
        }
    }
    /// Σ w g(x) / Σ w; NaN before anything was recorded.
    pub fn mean(&self) -> f64 {
        if self.weight > 0.0 {
            self.sum / self.weight
        } else {
            f64::NAN
        }
    }
}

impl<S, G: Fn(&S) -> f64> Recorder<S> for MeanOf<G> {
    #[inline(always)]
    fn record(&mut self, x: &S, w: f64) {
        // A zero weight must not turn an infinite or NaN g into NaN.
        if w != 0.0 {
            self.sum += w * (self.g)(x);
            self.weight += w;
        }
    }
}

/// A chain's start and the weight of all its contributions.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedStart<S> {
    pub x0: S,
    /// w̄ = (1/n) Σ w_i, an unbiased estimate of I(f).
    pub weight: f64,
}

/// Slide 37: n candidates y_i ~ p, w_i = f(y_i)/p(y_i); x0 = y_J with
/// P(J = j) = w_j / Σ w; every contribution weighted by w̄ = (1/n) Σ w_i.
/// With n = 1 it is slide 36's single start weighted by w = f(x0)/p(x0).
///
/// Why it is unbiased: for any h, E[w̄ h(x0)] = E[(1/n) Σ_j w_j h(y_j)] =
/// E_p[w h] = ∫ f h. A chain whose kernel K leaves f invariant gives
/// E[w̄ (K^i g)(x0)] = ∫ f K^i g = ∫ f g at every step i, ergodic or not.
///
/// `draw` returns a candidate and its density p > 0. When every w_i is 0 the
/// run is "black": weight 0 and x0 the first candidate.
pub fn resampled_start<S, T, D>(
    target: &T,
    n: usize,
    rng: &mut Generator,
    mut draw: D,
) -> Result<WeightedStart<S>, InvalidTarget>
where
    S: Debug,
    T: Target<S> + ?Sized,
    D: FnMut(&mut Generator) -> (S, f64),
{
    assert!(n >= 1, "resampled_start needs at least one candidate");
    let mut chosen: Option<S> = None;
    let mut total = 0.0;
    for _ in 0..n {
        let (y, p) = draw(rng);
        let fy = target.f(&y);
        if !(0.0..f64::INFINITY).contains(&fy) {
            return Err(InvalidTarget {
                state: format!("{y:?}"),
                value: fy,
            });
        }
        let w = fy / p;
        total += w;
        // One-item weighted reservoir: y_j replaces the choice with
        // probability w_j / Σ_{i<=j} w_i, which leaves P(J = j) = w_j / Σ w.
        if chosen.is_none() || (w > 0.0 && uniform(rng) * total < w) {
            chosen = Some(y);
        }
    }
    Ok(WeightedStart {
        x0: chosen.expect("n >= 1"),
        weight: total / n as f64,
    })
}

/// A running estimate: after `steps` samples and `seconds`, it was `estimate`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Running {
    pub steps: u64,
    pub seconds: Seconds,
    pub estimate: f64,
}

/// Slide 31's estimator (1/N) Σ f(x_i) g(x_i) / p(x_i), x_i ~ p, at each
/// checkpoint (a total sample count), with the run time spent so far.
pub fn monte_carlo<S, H, D>(
    checkpoints: &[u64],
    rng: &mut Generator,
    fg: H,
    mut draw: D,
) -> Vec<Running>
where
    H: Fn(&S) -> f64,
    D: FnMut(&mut Generator) -> (S, f64),
{
    let (mut sum, mut n, mut seconds) = (0.0, 0u64, Seconds(0.0));
    let mut out = Vec::with_capacity(checkpoints.len());
    for &c in checkpoints {
        let start = Instant::now();
        while n < c {
            let (x, p) = draw(rng);
            sum += fg(&x) / p;
            n += 1;
        }
        seconds += crate::curve::since(start);
        out.push(Running {
            steps: n,
            seconds,
            estimate: if n > 0 { sum / n as f64 } else { f64::NAN },
        });
    }
    out
}

/// Bias and mean squared error of independent estimates of a known value,
/// with the standard errors their intervals need (many runs: normal).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BiasMse {
    pub runs: usize,
    /// Mean estimate minus the truth.
    pub bias: f64,
    /// Standard error of the mean estimate.
    pub se: f64,
    pub mse: f64,
    /// Standard error of the MSE.
    pub mse_se: f64,
    /// Sample variance of the estimates.
    pub variance: f64,
    /// Standard error of the sample variance (from the fourth central moment,
    /// so it holds for skewed estimates too).
    pub variance_se: f64,
}

impl BiasMse {
    pub fn new(estimates: &[f64], truth: f64) -> BiasMse {
        let n = estimates.len();
        let sq: Vec<f64> = estimates
            .iter()
            .map(|e| (e - truth) * (e - truth))
            .collect();
        let v = variance(estimates);
        let m = mean(estimates);
        let m4 = estimates.iter().map(|e| (e - m).powi(4)).sum::<f64>() / n as f64;
        let nf = n as f64;
        let var_of_v = (m4 - v * v * (nf - 3.0) / (nf - 1.0)) / nf;
        BiasMse {
            runs: n,
            bias: m - truth,
            se: (v / nf).sqrt(),
            mse: mean(&sq),
            mse_se: (variance(&sq) / nf).sqrt(),
            variance: v,
            variance_se: var_of_v.max(0.0).sqrt(),
        }
    }
    /// Bias in standard errors: about N(0, 1) for an unbiased estimator.
    pub fn z(&self) -> f64 {
        self.bias / self.se
    }
    /// Whether the interval mean ± z·se covers the truth.
    pub fn covers(&self, z: f64) -> bool {
        self.bias.abs() <= z * self.se
    }
}

/// A draw from the uniform density on [lo, hi], with that density.
pub fn uniform_draw(lo: f64, hi: f64) -> impl Fn(&mut Generator) -> (f64, f64) + Copy {
    move |rng| (lo + (hi - lo) * uniform(rng), 1.0 / (hi - lo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn resampled_start_picks_in_proportion_to_w() {
        // f = x on [0, 1], p uniform: with n = 2, P(pick y1) = y1 / (y1 + y2).
        // The mean of x0 is E[(y1² + y2²)/(y1 + y2)] = 1 − (4/3)(1 − ln 2)
        // and E[w̄] = 1/2.
        let f = |x: &f64| *x;
        let mut rng = stream(7, 0);
        let (mut sx, mut sw, mut swx) = (0.0, 0.0, 0.0);
        let n = 200_000;
        for _ in 0..n {
            let s = resampled_start(&f, 2, &mut rng, uniform_draw(0.0, 1.0)).unwrap();
            sx += s.x0;
            sw += s.weight;
            swx += s.weight * s.x0;
        }
        let n = n as f64;
        let ex0 = 1.0 - 4.0 / 3.0 * (1.0 - std::f64::consts::LN_2);
        assert!((sx / n - ex0).abs() < 0.003, "{}", sx / n);
        assert!((sw / n - 0.5).abs() < 0.002, "{}", sw / n);
        // E[w̄ h(x0)] = ∫ f h = ∫ x² = 1/3.
        assert!((swx / n - 1.0 / 3.0).abs() < 0.002, "{}", swx / n);
    }

    #[test]
    fn black_start_and_invalid_target() {
        let zero = |_: &f64| 0.0;
        let mut rng = stream(1, 0);
        let s = resampled_start(&zero, 5, &mut rng, uniform_draw(0.0, 1.0)).unwrap();
        assert_eq!(s.weight, 0.0);
        let nan = |_: &f64| f64::NAN;
        assert!(resampled_start(&nan, 1, &mut rng, uniform_draw(0.0, 1.0)).is_err());
    }

    #[test]
    fn monte_carlo_and_rmse() {
        let runs: Vec<Vec<Running>> = (0..64)
            .map(|k| {
                let mut rng = stream(3, k);
                monte_carlo(
                    &[10, 1000],
                    &mut rng,
                    |x: &f64| x * x,
                    uniform_draw(0.0, 1.0),
                )
            })
            .collect();
        let rmse = |i: usize| {
            let sq: Vec<f64> = runs
                .iter()
                .map(|r| (r[i].estimate - 1.0 / 3.0).powi(2))
                .collect();
            mean(&sq).sqrt()
        };
        // sd of x² under uniform: sqrt(1/5 − 1/9) ≈ 0.298.
        assert!((rmse(0) - 0.298 / 10f64.sqrt()).abs() < 0.03);
        assert!((rmse(1) - 0.298 / 1000f64.sqrt()).abs() < 0.003);
        let b = BiasMse::new(&[1.0, 2.0, 3.0], 2.0);
        assert_eq!((b.bias, b.variance), (0.0, 1.0));
        assert!((b.mse - 2.0 / 3.0).abs() < 1e-15);
    }
}
