//! Error against work and against run time: checkpoints, each run's curve,
//! the mean over runs with its interval, log-log interpolation and slopes,
//! and the efficiency 1/(MSE·t) that decides "better at equal time".
//!
//! Run time is the one measured quantity that may differ between two runs of
//! the same seed, so it has its own type, [`Seconds`]: results compared for
//! reproducibility are serialised inside [`without_clock`], where every
//! `Seconds` becomes `null`.

use std::cell::Cell;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::stats::interval::{self, Estimate, Scale};

/// Wall-clock seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, PartialOrd)]
pub struct Seconds(pub f64);

thread_local! {
    static CLOCK_HIDDEN: Cell<bool> = const { Cell::new(false) };
}

/// Run `f` with every [`Seconds`] serialised as `null`: what is left must be
/// the same bits for the same seed, whatever the machine, the thread count or
/// the cache.
pub fn without_clock<T>(f: impl FnOnce() -> T) -> T {
    let before = CLOCK_HIDDEN.with(|c| c.replace(true));
    let out = f();
    CLOCK_HIDDEN.with(|c| c.set(before));
    out
}

impl Serialize for Seconds {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if CLOCK_HIDDEN.with(Cell::get) || !self.0.is_finite() {
            s.serialize_none()
        } else {
            s.serialize_f64(self.0)
        }
    }
}

impl<'de> Deserialize<'de> for Seconds {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Seconds(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN)))
    }
}

impl std::ops::Add for Seconds {
    type Output = Seconds;
    fn add(self, o: Seconds) -> Seconds {
        Seconds(self.0 + o.0)
    }
}

impl std::ops::AddAssign for Seconds {
    fn add_assign(&mut self, o: Seconds) {
        self.0 += o.0;
    }
}

/// Seconds since `start`.
pub fn since(start: std::time::Instant) -> Seconds {
    Seconds(start.elapsed().as_secs_f64())
}

/// Geometrically spaced step counts from `first` to `last` (both included),
/// `per_decade` of them per factor of ten, without repeats.
pub fn checkpoints(first: u64, last: u64, per_decade: usize) -> Vec<u64> {
    let first = first.max(1).min(last.max(1));
    let decades = (last as f64 / first as f64).log10();
    let n = ((decades * per_decade as f64).ceil() as usize).max(1);
    let mut out: Vec<u64> = (0..=n)
        .map(|i| (first as f64 * 10f64.powf(decades * i as f64 / n as f64)).round() as u64)
        .collect();
    *out.last_mut().unwrap() = last;
    out.dedup();
    out
}

/// One run at one checkpoint: after `steps` units of work (mutations, camera
/// samples, paths) and `seconds` of its own run time, its error was `error`
/// (an L1 distance, an RMSE, or |estimate − truth|: the square is the run's
/// squared error).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorPoint {
    pub steps: u64,
    pub seconds: Seconds,
    pub error: f64,
}

/// The mean over runs at one checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub steps: u64,
    /// Median run time of the runs to this checkpoint.
    pub seconds: Seconds,
    pub error: Estimate,
}

/// Independent runs of one method, all measured at the same checkpoints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Runs {
    pub runs: Vec<Vec<ErrorPoint>>,
}

impl Runs {
    /// Runs measured at the same checkpoints (panics otherwise: a defect).
    pub fn new(runs: Vec<Vec<ErrorPoint>>) -> Runs {
        let n = runs.first().map_or(0, Vec::len);
        assert!(
            runs.iter()
                .all(|r| r.len() == n && r.iter().zip(&runs[0]).all(|(a, b)| a.steps == b.steps)),
            "runs differ in checkpoints"
        );
        Runs { runs }
    }

    pub fn len(&self) -> usize {
        self.runs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The checkpoints (work done).
    pub fn steps(&self) -> Vec<u64> {
        self.runs
            .first()
            .map_or(Vec::new(), |r| r.iter().map(|p| p.steps).collect())
    }

    /// Index of the checkpoint with exactly `steps`.
    pub fn index_of(&self, steps: u64) -> Option<usize> {
        self.steps().iter().position(|&s| s == steps)
    }

    /// Each run's error at checkpoint `i`.
    pub fn errors_at(&self, i: usize) -> Vec<f64> {
        self.runs.iter().map(|r| r[i].error).collect()
    }

    /// Each run's error at the last checkpoint.
    pub fn final_errors(&self) -> Vec<f64> {
        self.runs
            .iter()
            .map(|r| r.last().map_or(f64::NAN, |p| p.error))
            .collect()
    }

    /// The median run time of the runs `ix` to checkpoint `i`: one run the
    /// operating system preempted for a millisecond does not move it.
    fn median_seconds(&self, i: usize, ix: &[usize]) -> f64 {
        let t: Vec<f64> = ix.iter().map(|&r| self.runs[r][i].seconds.0).collect();
        crate::stats::median(&t)
    }

    /// Mean error with its Student-t interval, and the median run time, at
    /// every checkpoint.
    pub fn mean(&self) -> Vec<CurvePoint> {
        let all: Vec<usize> = (0..self.len()).collect();
        (0..self.steps().len())
            .map(|i| CurvePoint {
                steps: self.runs[0][i].steps,
                seconds: Seconds(self.median_seconds(i, &all)),
                error: interval::mean(&self.errors_at(i)),
            })
            .collect()
    }

    /// Root mean square of the errors (the RMSE when each run's error is its
    /// |estimate − truth|), its interval the square root of the mean square's.
    pub fn rms(&self) -> Vec<CurvePoint> {
        let all: Vec<usize> = (0..self.len()).collect();
        (0..self.steps().len())
            .map(|i| {
                let sq: Vec<f64> = self.errors_at(i).iter().map(|e| e * e).collect();
                CurvePoint {
                    steps: self.runs[0][i].steps,
                    seconds: Seconds(self.median_seconds(i, &all)),
                    error: interval::mean(&sq).map(|v| v.max(0.0).sqrt()),
                }
            })
            .collect()
    }

    /// Mean squared error and median run time at checkpoint `i` over the runs `ix`.
    fn mse_time(&self, i: usize, ix: &[usize]) -> (f64, f64) {
        let mse = ix
            .iter()
            .map(|&r| self.runs[r][i].error.powi(2))
            .sum::<f64>()
            / ix.len() as f64;
        (mse, self.median_seconds(i, ix))
    }

    /// The runs with a reference's own mean squared error `own` taken out of
    /// every squared error: `√max(e² − own, e²/100)`.
    ///
    /// An error measured against a reference R of the truth μ is
    /// e² = (Y − μ)² + (μ − R)² + 2(Y − μ)(μ − R), averaged over pixels; the
    /// middle term is the same in every replicate of every method, so no
    /// interval over replicates can see it, and it pulls every ratio of
    /// MSEs towards 1. `own` estimates it from the reference's independent
    /// halves h₁, h₂ (mean (h₁ − h₂)²/4 over the pixels, precise to
    /// √(2/pixels)); the cross term has mean 0 and its spread is in the
    /// replicates. The floor, which keeps a logarithm finite, binds only
    /// where the reference is as noisy as the run ([`Runs::floored`]).
    pub fn less_reference(&self, own: f64) -> Runs {
        Runs {
            runs: self
                .runs
                .iter()
                .map(|run| {
                    run.iter()
                        .map(|p| ErrorPoint {
                            error: less_reference(p.error, own),
                            ..*p
                        })
                        .collect()
                })
                .collect(),
        }
    }

    /// Checkpoints where the floor of [`Runs::less_reference`] binds.
    pub fn floored(&self, own: f64) -> usize {
        self.runs
            .iter()
            .flatten()
            .filter(|p| p.error * p.error - own < p.error * p.error / 100.0)
            .count()
    }

    /// Checkpoints of the last decade of work, where error curves have left
    /// their start-up and MSE ∝ 1/t is expected to hold.
    fn last_decade(&self) -> Vec<usize> {
        let steps = self.steps();
        let last = steps.last().copied().unwrap_or(0);
        (0..steps.len())
            .filter(|&i| steps[i] as f64 >= last as f64 / 10.0)
            .collect()
    }

    /// ln of 1/(MSE·t) over the last decade over the runs `ix`: minus the
    /// mean of ln(MSE_k·t_k), the fit of ln MSE = ln c − ln t with slope −1.
    /// Public for bootstraps that combine several efficiencies into one
    /// statistic (a slope across a sweep); `ix` may repeat runs.
    pub fn ln_efficiency(&self, ix: &[usize]) -> f64 {
        let ks = self.last_decade();
        let s: f64 = ks
            .iter()
            .map(|&k| {
                let (mse, t) = self.mse_time(k, ix);
                (mse * t).ln()
            })
            .sum();
        -s / ks.len() as f64
    }

    /// [`Runs::efficiency`] of the runs `ix` alone, without an interval: for
    /// a statistic of several curves bootstrapped together (a ratio of
    /// efficiency ratios across settings).
    pub fn efficiency_of(&self, ix: &[usize]) -> f64 {
        self.ln_efficiency(ix).exp()
    }

    /// Efficiency 1/(MSE·t) in 1/(error²·s), fitted over the last decade of
    /// the curve, with a jackknife-t interval over runs (log scale).
    pub fn efficiency(&self) -> Estimate {
        interval::jackknife(&[self.len()], Scale::Log, |ix| {
            self.ln_efficiency(ix[0]).exp()
        })
    }

    /// Slope of ln MSE against ln t over the runs `ix`, over the last decade.
    pub fn time_slope_of(&self, ix: &[usize]) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .last_decade()
            .into_iter()
            .map(|k| {
                let (mse, t) = self.mse_time(k, ix);
                (t.ln(), mse.ln())
            })
            .collect();
        slope(&pts)
    }

    /// Slope of ln MSE against ln t over the last decade (−1 where the
    /// efficiency is a constant), with a jackknife-t interval over runs.
    pub fn time_slope(&self) -> Estimate {
        self.time_slope_at(interval::LEVEL)
    }

    /// [`Runs::time_slope`] at another two-sided confidence level.
    pub fn time_slope_at(&self, level: f64) -> Estimate {
        interval::jackknife_at(&[self.len()], Scale::Linear, level, |ix| {
            self.time_slope_of(ix[0])
        })
    }

    /// Why 1/(MSE·t) is not a constant over the last decade, if it is not:
    /// the fitted slope of ln MSE against ln t differs from −1 by more than
    /// [`SLOPE_TOLERANCE`] (its interval lies wholly outside −1 ± 0.25).
    /// An efficiency, or a ratio of efficiencies, is only a statement about
    /// equal time where the slope is compatible with −1: elsewhere the
    /// ratio depends on the time at which it is read.
    pub fn off_regime(&self, name: &str) -> Option<String> {
        off_regime_of(name, &self.time_slope())
    }

    /// Slope of ln RMS error against ln steps over the checkpoints with at
    /// least `from` steps (−1/2 for Monte Carlo), jackknife-t interval at
    /// `level` (for several slopes judged together).
    pub fn steps_slope(&self, from: u64, level: f64) -> Estimate {
        let steps = self.steps();
        let ks: Vec<usize> = (0..steps.len()).filter(|&i| steps[i] >= from).collect();
        interval::jackknife_at(&[self.len()], Scale::Linear, level, |ix| {
            let pts: Vec<(f64, f64)> = ks
                .iter()
                .map(|&k| {
                    let (mse, _) = self.mse_time(k, ix[0]);
                    ((steps[k] as f64).ln(), 0.5 * mse.ln())
                })
                .collect();
            slope(&pts)
        })
    }
}

/// How far the fitted slope of ln MSE against ln t may be from −1 before an
/// efficiency stops being a property of the method alone ([`Runs::off_regime`]).
pub const SLOPE_TOLERANCE: f64 = 0.25;

/// Efficiency of `a` over that of `b`, 1/(MSE·t) each fitted over the last
/// decade of its own curve, with a jackknife-t interval (log scale) over
/// both sets of runs: above 1, `a` reaches any error in the regime
/// `1/efficiency_ratio` of `b`'s time.
pub fn efficiency_ratio(a: &Runs, b: &Runs) -> Estimate {
    efficiency_ratio_at(a, b, interval::LEVEL)
}

/// [`efficiency_ratio`] at another two-sided confidence level.
pub fn efficiency_ratio_at(a: &Runs, b: &Runs, level: f64) -> Estimate {
    interval::jackknife_at(&[a.len(), b.len()], Scale::Log, level, |ix| {
        (a.ln_efficiency(ix[0]) - b.ln_efficiency(ix[1])).exp()
    })
}

/// [`efficiency_ratio`] of two estimators measured on the same runs (run i
/// of `a` and run i of `b` share their samples): the jackknife leaves out
/// run i of both at once, so what the runs share cancels in the ratio
/// instead of widening it as two independent groups would.
pub fn paired_efficiency_ratio(a: &Runs, b: &Runs) -> Estimate {
    paired_efficiency_ratio_at(a, b, interval::LEVEL)
}

/// [`paired_efficiency_ratio`] at another two-sided confidence level.
pub fn paired_efficiency_ratio_at(a: &Runs, b: &Runs, level: f64) -> Estimate {
    assert_eq!(a.len(), b.len(), "paired runs differ in number");
    interval::jackknife_at(&[a.len()], Scale::Log, level, |ix| {
        (a.ln_efficiency(ix[0]) - b.ln_efficiency(ix[0])).exp()
    })
}

/// Why a curve whose ln MSE against ln t has time slope `s` (with its
/// interval) has no efficiency that holds at every time, if it has none:
/// the slope lies wholly outside −1 ± [`SLOPE_TOLERANCE`].
pub fn off_regime_of(name: &str, s: &Estimate) -> Option<String> {
    let (lo, hi) = (-1.0 - SLOPE_TOLERANCE, -1.0 + SLOPE_TOLERANCE);
    (s.hi < lo || s.lo > hi).then(|| {
        format!(
            "{name}'s ln MSE against ln t has slope {} over its last decade, not −1 ± {}: \
             MSE ∝ 1/t does not hold there, so its efficiency depends on the time it is read at",
            s.show(),
            SLOPE_TOLERANCE
        )
    })
}

/// Why the efficiency ratio of `a` over `b` says nothing of equal time, if
/// it does not: either curve off the MSE ∝ 1/t regime ([`Runs::off_regime`]).
pub fn off_regime(a: (&str, &Runs), b: (&str, &Runs)) -> Option<String> {
    match (a.1.off_regime(a.0), b.1.off_regime(b.0)) {
        (Some(x), Some(y)) => Some(format!("{x}; {y}")),
        (x, y) => x.or(y),
    }
}

/// An error `e` with a reference's own mean squared error taken out of its
/// square ([`Runs::less_reference`]).
pub fn less_reference(e: f64, own: f64) -> f64 {
    (e * e - own).max(e * e / 100.0).sqrt()
}

/// Least-squares slope of y against x.
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<&(f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return f64::NAN;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// `(seconds, mean error)` of a mean curve, for plots and series.
pub fn vs_time(curve: &[CurvePoint]) -> Vec<(f64, f64)> {
    curve.iter().map(|p| (p.seconds.0, p.error.value)).collect()
}

/// `(steps, mean error)` of a mean curve.
pub fn vs_steps(curve: &[CurvePoint]) -> Vec<(f64, f64)> {
    curve
        .iter()
        .map(|p| (p.steps as f64, p.error.value))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_are_geometric_and_end_at_last() {
        let c = checkpoints(100, 100_000, 3);
        assert_eq!(c.first(), Some(&100));
        assert_eq!(c.last(), Some(&100_000));
        assert_eq!(c.len(), 10);
    }

    /// Runs whose squared error is c/t exactly (t = steps · cost), times a
    /// per-run factor, so the efficiency is known.
    fn synthetic(runs: usize, cost: f64, c: f64) -> Runs {
        Runs::new(
            (0..runs)
                .map(|r| {
                    let f = 0.5 + (r % 4) as f64 * 0.25;
                    checkpoints(10, 10_000, 4)
                        .into_iter()
                        .map(|s| {
                            let t = s as f64 * cost;
                            ErrorPoint {
                                steps: s,
                                seconds: Seconds(t),
                                error: (f * c / t).sqrt(),
                            }
                        })
                        .collect()
                })
                .collect(),
        )
    }

    #[test]
    fn efficiency_is_one_over_mse_times_time() {
        // mean f over r % 4 = 0..3 is (0.5 + 0.75 + 1 + 1.25)/4 = 0.875.
        let a = synthetic(8, 1e-6, 2.0);
        let e = a.efficiency();
        assert!((e.value - 1.0 / (0.875 * 2.0)).abs() < 1e-9, "{e:?}");
        let s = a.time_slope();
        assert!((s.value + 1.0).abs() < 1e-9);
        assert_eq!(a.off_regime("a"), None);
        // Twice as costly per step, same error per step: half as efficient.
        let b = synthetic(8, 2e-6, 4.0);
        let r = efficiency_ratio(&a, &b);
        assert!((r.value - 2.0).abs() < 1e-9 && r.lo <= 2.0 && r.hi >= 2.0);
        let slope = a.steps_slope(100, interval::LEVEL);
        assert!((slope.value + 0.5).abs() < 1e-9);
        // A curve whose error stops falling (MSE ∝ t^−0.3) is off the regime.
        let mut flat = synthetic(8, 1e-6, 2.0);
        for (r, run) in flat.runs.iter_mut().enumerate() {
            for p in run.iter_mut() {
                p.error = (1.0 + 0.01 * r as f64) * p.seconds.0.powf(-0.15);
            }
        }
        assert!(
            flat.off_regime("flat")
                .is_some_and(|w| w.contains("not −1"))
        );
    }

    #[test]
    fn seconds_hide_inside_without_clock() {
        let p = ErrorPoint {
            steps: 3,
            seconds: Seconds(1.5),
            error: 0.25,
        };
        let shown = serde_json::to_string(&p).unwrap();
        let hidden = without_clock(|| serde_json::to_string(&p).unwrap());
        assert_eq!(shown, r#"{"steps":3,"seconds":1.5,"error":0.25}"#);
        assert_eq!(hidden, r#"{"steps":3,"seconds":null,"error":0.25}"#);
        let back: ErrorPoint = serde_json::from_str(&hidden).unwrap();
        assert!(back.seconds.0.is_nan() && back.error == 0.25);
    }
}
