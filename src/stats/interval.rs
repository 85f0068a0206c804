//! 95% intervals of measured quantities, each the one that is right for its
//! sample: Student's t for the mean of a few runs, Welch's t for the
//! difference of two means, Clopper–Pearson for a proportion, and the
//! jackknife-t over runs for everything else (ratios on the log scale,
//! efficiencies, slopes across a sweep).
//!
//! Every interval is an [`Estimate`]: the value, its bounds and the number of
//! independent replicates it rests on. A claim compares it with a threshold
//! ([`crate::verdict`]).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// Confidence level of every interval a verdict rests on.
pub const LEVEL: f64 = 0.95;

/// How an [`Estimate`]'s interval was made: which sampling distribution its
/// bounds are quantiles of. Recorded so that `results.json` says what each
/// verdict's interval is, and a coverage check knows what it tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interval {
    /// No width: a count, a fact, a value without sampling error.
    Exact,
    /// Student's t for the mean of independent runs.
    StudentT,
    /// Welch's t for the difference of two independent means.
    Welch,
    /// The normal's quantiles, for samples of thousands.
    Normal,
    /// Clopper–Pearson's exact interval of a proportion.
    ClopperPearson,
    /// Jackknife-t over runs, symmetric on the linear scale.
    Jackknife,
    /// Jackknife-t over runs, symmetric on the log scale.
    JackknifeLog,
    /// The percentile bootstrap (kept as the broken variant calibration tests).
    PercentileBootstrap,
    /// χ² with B − 1 degrees of freedom for an RMS over B batches.
    ChiSquare,
    /// Bounds combined from other intervals (the ratio of two, from their
    /// opposite ends): it covers whenever every part covers, so its level is
    /// at least Bonferroni's 1 − Σ(1 − level of each part).
    Combined,
}

/// A measured value with its interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// Independent replicates behind it (the smallest group's, for a
    /// comparison of groups).
    pub n: usize,
    /// Two-sided confidence level of `[lo, hi]` (1 for an exact value).
    pub level: f64,
    /// How `[lo, hi]` was made.
    pub interval: Interval,
}

impl Estimate {
    /// `value` in `[lo, hi]`, an interval of kind `interval` at `level` over `n` replicates.
    pub fn new(
        value: f64,
        [lo, hi]: [f64; 2],
        n: usize,
        level: f64,
        interval: Interval,
    ) -> Estimate {
        Estimate {
            value,
            lo,
            hi,
            n,
            level,
            interval,
        }
    }

    /// A value known exactly (a count, a logical fact), with no width.
    pub fn exact(value: f64, n: usize) -> Estimate {
        Estimate::new(value, [value, value], n, 1.0, Interval::Exact)
    }

    /// `value` with no bounds at all (fewer than 2 replicates, or a
    /// non-finite replicate): it decides nothing.
    pub fn unbounded(value: f64, n: usize, level: f64, interval: Interval) -> Estimate {
        Estimate::new(
            value,
            [f64::NEG_INFINITY, f64::INFINITY],
            n,
            level,
            interval,
        )
    }

    /// The ratio `self / other` of two positive estimates, bounded by their
    /// opposite ends (a [`Interval::Combined`]): it covers the true ratio
    /// whenever both intervals cover theirs, which Bonferroni's inequality
    /// guarantees with probability at least `level₁ + level₂ − 1` (0.90 for
    /// two 95% intervals); that guarantee is the level it records.
    pub fn over(self, other: Estimate) -> Estimate {
        Estimate::new(
            self.value / other.value,
            [self.lo / other.hi, self.hi / other.lo],
            self.n.min(other.n),
            // Levels are short decimals: 0.95 + 0.95 − 1 reads 0.9, not 0.8999….
            ((self.level + other.level - 1.0).max(0.0) * 1e12).round() / 1e12,
            Interval::Combined,
        )
    }

    pub fn half_width(&self) -> f64 {
        0.5 * (self.hi - self.lo)
    }

    /// The estimate of `f(x)` for an increasing `f`.
    pub fn map(self, f: impl Fn(f64) -> f64) -> Estimate {
        Estimate {
            value: f(self.value),
            lo: f(self.lo),
            hi: f(self.hi),
            ..self
        }
    }

    /// `value [lo, hi]` in the report's number format.
    pub fn show(&self) -> String {
        use crate::format::num;
        if self.lo == self.hi {
            num(self.value)
        } else {
            format!("{} [{}, {}]", num(self.value), num(self.lo), num(self.hi))
        }
    }
}

/// The p-quantile of Student's t with `dof` degrees of freedom (the normal's
/// for infinite `dof`).
pub fn t_quantile(p: f64, dof: f64) -> f64 {
    if !dof.is_finite() || dof > 1e7 {
        return z_quantile(p);
    }
    StudentsT::new(0.0, 1.0, dof.max(1e-3))
        .map(|t| t.inverse_cdf(p))
        .unwrap_or(f64::NAN)
}

/// The p-quantile of the standard normal.
pub fn z_quantile(p: f64) -> f64 {
    Normal::standard().inverse_cdf(p)
}

/// Two-sided level for `m` simultaneous intervals that are all right at
/// least `LEVEL` of the time (Bonferroni).
pub fn bonferroni(m: usize) -> f64 {
    1.0 - (1.0 - LEVEL) / m.max(1) as f64
}

/// Mean of independent values with its Student-t interval.
pub fn mean(values: &[f64]) -> Estimate {
    mean_at(values, LEVEL)
}

/// [`mean`] at another two-sided confidence level.
pub fn mean_at(values: &[f64], level: f64) -> Estimate {
    let n = values.len();
    let m = super::mean(values);
    if n < 2 {
        return Estimate::unbounded(m, n, level, Interval::StudentT);
    }
    let se = (super::variance(values) / n as f64).sqrt();
    let h = t_quantile(0.5 + 0.5 * level, (n - 1) as f64) * se;
    Estimate::new(m, [m - h, m + h], n, level, Interval::StudentT)
}

/// mean(a) − mean(b) for independent samples, with Welch's interval.
pub fn difference(a: &[f64], b: &[f64]) -> Estimate {
    difference_at(a, b, LEVEL)
}

/// [`difference`] at another two-sided confidence level.
pub fn difference_at(a: &[f64], b: &[f64], level: f64) -> Estimate {
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let d = super::mean(a) - super::mean(b);
    let n = a.len().min(b.len());
    if n < 2 {
        return Estimate::unbounded(d, n, level, Interval::Welch);
    }
    let (va, vb) = (super::variance(a) / na, super::variance(b) / nb);
    let se2 = va + vb;
    // Welch–Satterthwaite degrees of freedom.
    let dof = if se2 > 0.0 {
        se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0))
    } else {
        f64::INFINITY
    };
    let h = t_quantile(0.5 + 0.5 * level, dof) * se2.sqrt();
    Estimate::new(d, [d - h, d + h], n, level, Interval::Welch)
}

/// A normal interval from a mean and its standard error, for samples so
/// large (thousands of runs) that t and the normal agree.
pub fn normal(value: f64, se: f64, n: usize) -> Estimate {
    normal_at(value, se, n, LEVEL)
}

/// [`normal`] at another two-sided confidence level.
pub fn normal_at(value: f64, se: f64, n: usize, level: f64) -> Estimate {
    let h = z_quantile(0.5 + 0.5 * level) * se;
    Estimate::new(value, [value - h, value + h], n, level, Interval::Normal)
}

/// The proportion k/n with its exact (Clopper–Pearson) interval.
pub fn proportion(k: u64, n: u64) -> Estimate {
    proportion_at(k, n, LEVEL)
}

/// [`proportion`] at another two-sided confidence level (several
/// proportions judged together).
pub fn proportion_at(k: u64, n: u64, level: f64) -> Estimate {
    let alpha = 1.0 - level;
    let (kf, nf) = (k as f64, n as f64);
    if n == 0 {
        return Estimate::new(f64::NAN, [0.0, 1.0], 0, level, Interval::ClopperPearson);
    }
    let lo = if k == 0 {
        0.0
    } else {
        beta_quantile(kf, nf - kf + 1.0, alpha / 2.0)
    };
    let hi = if k == n {
        1.0
    } else {
        beta_quantile(kf + 1.0, nf - kf, 1.0 - alpha / 2.0)
    };
    Estimate::new(
        kf / nf,
        [lo, hi],
        n as usize,
        level,
        Interval::ClopperPearson,
    )
}

/// The q-quantile of Beta(a, b), by bisection on its CDF: statrs's own
/// inverse does not finish when b is in the millions (a proportion of
/// millions of samples), while its CDF takes microseconds. Bisection on
/// [0, 1] runs to the resolution of an f64, so tiny quantiles keep their
/// relative precision.
fn beta_quantile(a: f64, b: f64, q: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..1100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if statrs::function::beta::beta_reg(a, b, mid) < q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The scale on which a [`jackknife`] interval is symmetric: `Log` for a
/// positive statistic (a ratio, an efficiency, a mean square), whose
/// sampling distribution is skewed on the linear scale; `Linear` for one of
/// either sign (a slope, a difference).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

impl Scale {
    /// The kind of a jackknife interval on this scale.
    pub fn interval(self) -> Interval {
        match self {
            Scale::Linear => Interval::Jackknife,
            Scale::Log => Interval::JackknifeLog,
        }
    }

    fn to(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => v.ln(),
            Scale::Log => f64::NAN,
        }
    }

    fn from(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.exp(),
        }
    }
}

/// Jackknife-t interval of any smooth statistic of independent groups of
/// runs (a ratio of means, an efficiency ratio, a slope across a sweep).
///
/// `sizes` are the numbers of runs of each group; `stat` gets, per group,
/// the indices of the runs to use and returns the statistic. Each group's
/// variance component is the jackknife's, (n−1)/n Σᵢ (θ₋ᵢ − θ̄)² over
/// leaving out each of its runs in turn, on `scale`; the components add, and
/// the interval is θ ± t·SE with Welch–Satterthwaite degrees of freedom, as
/// Welch's interval of a difference of means is. Runs that belong together
/// (several estimators of the same run) are one group whose indices the
/// statistic uses for all of them: a paired interval.
///
/// Why not the percentile bootstrap: with 4 to 8 runs a group, its 95%
/// interval covers 84–92% of the time (the resampled spread is (n−1)/n of
/// the sample's, and its quantiles are the normal's, not t's); the
/// jackknife-t, on the log scale for a ratio, covers 93–96% at n = 4…16 for
/// log-normal runs with σ from 0.3 to 1 of equal spread and for χ²₁ tails
/// (tested in `tests/calibration.rs`; the `calibration` experiment shows the
/// whole table, including the skewed cases where it covers less). It is
/// also deterministic: no seed, the same interval on every machine.
///
/// Fewer than 2 runs in a group, or a non-finite statistic of any left-out
/// set, gives an unbounded interval: nothing is dropped silently.
pub fn jackknife(sizes: &[usize], scale: Scale, stat: impl Fn(&[&[usize]]) -> f64) -> Estimate {
    jackknife_at(sizes, scale, LEVEL, stat)
}

/// [`jackknife`] at another two-sided confidence level.
pub fn jackknife_at(
    sizes: &[usize],
    scale: Scale,
    level: f64,
    stat: impl Fn(&[&[usize]]) -> f64,
) -> Estimate {
    let mut picks: Vec<Vec<usize>> = sizes.iter().map(|&n| (0..n).collect()).collect();
    let eval = |picks: &[Vec<usize>]| {
        let refs: Vec<&[usize]> = picks.iter().map(Vec::as_slice).collect();
        stat(&refs)
    };
    let value = eval(&picks);
    let n = sizes.iter().copied().min().unwrap_or(0);
    let unbounded = Estimate::unbounded(value, n, level, scale.interval());
    let centre = scale.to(value);
    if n < 2 || !centre.is_finite() {
        return unbounded;
    }
    // Per group: its variance component and its runs.
    let mut components = Vec::with_capacity(sizes.len());
    for (g, &m) in sizes.iter().enumerate() {
        let mut left_out = Vec::with_capacity(m);
        for i in 0..m {
            picks[g] = (0..m).filter(|&j| j != i).collect();
            left_out.push(scale.to(eval(&picks)));
        }
        picks[g] = (0..m).collect();
        if left_out.iter().any(|v| !v.is_finite()) {
            return unbounded;
        }
        let mean = super::mean(&left_out);
        let ss: f64 = left_out.iter().map(|v| (v - mean) * (v - mean)).sum();
        components.push(((m as f64 - 1.0) / m as f64 * ss, m as f64));
    }
    let se2: f64 = components.iter().map(|c| c.0).sum();
    if se2 <= 0.0 {
        return Estimate::new(value, [value, value], n, level, scale.interval());
    }
    let dof = se2 * se2
        / components
            .iter()
            .map(|&(v, m)| v * v / (m - 1.0))
            .sum::<f64>();
    let h = t_quantile(0.5 + 0.5 * level, dof) * se2.sqrt();
    Estimate::new(
        value,
        [scale.from(centre - h), scale.from(centre + h)],
        n,
        level,
        scale.interval(),
    )
}

/// mean(a) / mean(b) of independent samples (arithmetic means), with its
/// jackknife-t interval on the log scale.
pub fn ratio_of_means(a: &[f64], b: &[f64]) -> Estimate {
    ratio_of_means_at(a, b, LEVEL)
}

/// [`ratio_of_means`] at another two-sided confidence level.
pub fn ratio_of_means_at(a: &[f64], b: &[f64], level: f64) -> Estimate {
    jackknife_at(&[a.len(), b.len()], Scale::Log, level, |ix| {
        mean_of(a, ix[0]) / mean_of(b, ix[1])
    })
}

/// sd(a)/sd(b), two independent groups, with a jackknife-t interval on the
/// log scale (Miller's jackknife for a ratio of spreads, which does not lean
/// on normality as the F interval does).
pub fn sd_ratio(a: &[f64], b: &[f64]) -> Estimate {
    sd_ratio_at(a, b, LEVEL)
}

/// [`sd_ratio`] at another two-sided confidence level.
pub fn sd_ratio_at(a: &[f64], b: &[f64], level: f64) -> Estimate {
    let sd = |v: &[f64], ix: &[usize]| {
        let x: Vec<f64> = ix.iter().map(|&i| v[i]).collect();
        super::variance(&x).sqrt()
    };
    jackknife_at(&[a.len(), b.len()], Scale::Log, level, |ix| {
        sd(a, ix[0]) / sd(b, ix[1])
    })
}

/// The mean of `values` at the indices `ix`.
pub fn mean_of(values: &[f64], ix: &[usize]) -> f64 {
    ix.iter().map(|&i| values[i]).sum::<f64>() / ix.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_and_normal_quantiles_match_tables() {
        assert!((t_quantile(0.975, 3.0) - 3.182_446).abs() < 1e-5);
        assert!((t_quantile(0.975, 1e9) - 1.959_964).abs() < 1e-5);
        assert!((z_quantile(0.995) - 2.575_829).abs() < 1e-5);
        assert!((z_quantile(1.0 - 0.05 / 40.0) - 3.023_341).abs() < 1e-5);
    }

    #[test]
    fn small_samples_get_wide_intervals() {
        // Four runs: t with 3 dof is 3.18, not the normal's 1.96.
        let e = mean(&[1.0, 2.0, 3.0, 4.0]);
        let se = (super::super::variance(&[1.0, 2.0, 3.0, 4.0]) / 4.0f64).sqrt();
        assert!((e.half_width() - 3.182_446 * se).abs() < 1e-5);
        assert!(mean(&[1.0]).lo.is_infinite());
    }

    #[test]
    fn clopper_pearson_covers_and_is_exact_at_the_ends() {
        let e = proportion(0, 10);
        assert_eq!(e.lo, 0.0);
        assert!((e.hi - 0.308_5).abs() < 1e-3, "{}", e.hi);
        let e = proportion(5, 10);
        assert!((e.lo - 0.187_1).abs() < 1e-3 && (e.hi - 0.812_9).abs() < 1e-3);
        assert_eq!(proportion(10, 10).hi, 1.0);
        // A Bonferroni level widens it on both sides.
        let (wide, narrow) = (
            proportion_at(1900, 2000, bonferroni(5)),
            proportion(1900, 2000),
        );
        assert!(wide.lo < narrow.lo && wide.hi > narrow.hi);
        // Millions of samples (a V_c of 1e-5 from 24 million paths; statrs's
        // inverse beta did not return from this in minutes): next to the
        // normal interval there.
        let e = proportion(240, 24_000_000);
        let se = (1e-5 * (1.0 - 1e-5) / 24e6f64).sqrt();
        assert!((e.lo - (1e-5 - 1.96 * se)).abs() < 0.1 * se, "{e:?}");
        assert!((e.hi - (1e-5 + 1.96 * se)).abs() < 0.3 * se, "{e:?}");
        let e = proportion(16_500_000, 20_000_000);
        let se = (0.825f64 * 0.175 / 20e6).sqrt();
        assert!((e.hi - e.lo - 2.0 * 1.96 * se).abs() < 0.01 * se, "{e:?}");
    }

    #[test]
    fn t_covers_at_its_level_and_the_normal_does_not() {
        // 1000 experiments of 8 normal-ish runs each: the t interval of the
        // mean covers the truth about 95% of the time, the normal one (1.96)
        // less often. (Every interval kind's coverage, on skewed data too,
        // is tested in tests/calibration.rs.)
        let (mut t_cover, mut z_cover) = (0, 0);
        let mut rng = crate::rng::stream(5, 0);
        for _ in 0..1000 {
            let v: Vec<f64> = (0..8)
                .map(|_| (0..12).map(|_| crate::rng::uniform(&mut rng)).sum::<f64>() - 6.0)
                .collect();
            let e = mean(&v);
            t_cover += (e.lo <= 0.0 && 0.0 <= e.hi) as u32;
            let se = e.half_width() / t_quantile(0.975, 7.0);
            z_cover += (super::super::mean(&v).abs() <= 1.96 * se) as u32;
        }
        assert!((930..=970).contains(&t_cover), "t covers {t_cover}/1000");
        assert!(z_cover < t_cover - 10, "normal covers {z_cover}/1000");
    }

    #[test]
    fn the_jackknife_of_a_mean_is_students_t_and_of_two_welchs() {
        let a = [1.0, 2.5, 2.0, 4.0, 3.5];
        let b = [2.0, 7.0, 1.0, 3.0];
        let j = jackknife(&[a.len()], Scale::Linear, |ix| mean_of(&a, ix[0]));
        let t = mean(&a);
        assert!(
            (j.lo - t.lo).abs() < 1e-12 && (j.hi - t.hi).abs() < 1e-12,
            "{j:?} {t:?}"
        );
        let j = jackknife(&[a.len(), b.len()], Scale::Linear, |ix| {
            mean_of(&a, ix[0]) - mean_of(&b, ix[1])
        });
        let w = difference(&a, &b);
        assert!(
            (j.lo - w.lo).abs() < 1e-12 && (j.hi - w.hi).abs() < 1e-12,
            "{j:?} {w:?}"
        );
        // A statistic that ignores the second group's runs is narrower: the
        // components really are per group.
        let one = jackknife(&[a.len(), b.len()], Scale::Linear, |ix| mean_of(&a, ix[0]));
        assert!(one.half_width() < w.half_width());
    }

    #[test]
    fn ratios_are_deterministic_positive_and_refuse_non_finite_runs() {
        let a: Vec<f64> = (0..50).map(|i| 1.0 + (i % 7) as f64).collect();
        let b: Vec<f64> = (0..50).map(|i| 2.0 + (i % 5) as f64).collect();
        let r = ratio_of_means(&a, &b);
        assert_eq!(r, ratio_of_means(&a, &b));
        assert!(0.0 < r.lo && r.lo < r.value && r.value < r.hi);
        let m = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert_eq!(r.value, m(&a) / m(&b));
        // On the log scale the interval is symmetric about ln r.
        assert!(((r.hi / r.value).ln() - (r.value / r.lo).ln()).abs() < 1e-12);
        let mut bad = a.clone();
        bad[3] = f64::NAN;
        assert!(ratio_of_means(&bad, &b).hi.is_infinite());
        assert!(ratio_of_means(&a[..1], &b).lo.is_infinite());
        let d = difference(&a, &b);
        // 3.94 against 4.0 is within noise: the interval straddles 0.
        assert!(d.lo < d.value && d.value < d.hi && d.lo < 0.0 && d.hi > 0.0);
    }

    #[test]
    fn a_ratio_of_two_intervals_takes_opposite_ends_and_the_bonferroni_level() {
        let a = mean_at(&[2.0, 2.2, 1.8, 2.1], LEVEL);
        let b = mean_at(&[1.0, 1.1, 0.9, 1.05], LEVEL);
        let r = a.over(b);
        assert_eq!((r.lo, r.hi), (a.lo / b.hi, a.hi / b.lo));
        assert_eq!(r.value, a.value / b.value);
        assert_eq!(r.interval, Interval::Combined);
        // Two 95% intervals guarantee 90% jointly, not 95%.
        assert_eq!(r.level, 0.9);
    }
}
