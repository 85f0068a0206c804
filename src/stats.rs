//! Statistics of chains: weighted histograms, error metrics, goodness of fit,
//! autocorrelation and effective sample size, error-versus-time curves.

use serde::Serialize;

use crate::engine::Recorder;

/// Records summed in a bin's short block before it is folded into the total.
/// Blocks keep every f64 sum short, so a 1e9-step chain's totals stay exact
/// to rounding (a plain running sum would lose ~1e-7 relative by then).
const BLOCK: u32 = 1 << 12;

/// A weighted histogram of numbers on [lo, hi) with equal-width bins.
#[derive(Debug, Clone)]
pub struct Histogram {
    lo: f64,
    hi: f64,
    scale: f64,
    bins: usize,
    /// bins − 1, as the upper clamp of a bin index.
    last_bin: f64,
    /// Short sums per bin, plus one last slot that collects weight outside [lo, hi].
    block: Vec<f64>,
    block_records: u32,
    /// Neumaier-compensated totals per slot: (sum, compensation).
    total: Vec<(f64, f64)>,
    folded_records: u64,
}

impl Histogram {
    pub fn new(lo: f64, hi: f64, bins: usize) -> Histogram {
        assert!(
            bins > 0 && bins < i32::MAX as usize && hi > lo,
            "histogram needs 0 < bins < 2^31 and hi > lo"
        );
        Histogram {
            lo,
            hi,
            scale: bins as f64 / (hi - lo),
            bins,
            last_bin: (bins - 1) as f64,
            block: vec![0.0; bins + 1],
            block_records: 0,
            total: vec![(0.0, 0.0); bins + 1],
            folded_records: 0,
        }
    }

    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Bin edges, `bins + 1` of them.
    pub fn edges(&self) -> Vec<f64> {
        let n = self.bins;
        (0..=n)
            .map(|k| self.lo + (self.hi - self.lo) * k as f64 / n as f64)
            .collect()
    }

    /// Number of `add` calls so far.
    pub fn records(&self) -> u64 {
        self.folded_records + self.block_records as u64
    }

    /// Weight that fell outside [lo, hi] (or was recorded at a NaN).
    pub fn outside(&self) -> f64 {
        let (s, c) = self.total[self.bins];
        s + c + self.block[self.bins]
    }

    /// The slot of x: its bin, or the outside slot (x outside [lo, hi] or NaN).
    #[inline(always)]
    fn slot(&self, x: f64) -> usize {
        let t = (x - self.lo) * self.scale;
        let inside = t >= 0.0 && x <= self.hi;
        // t is zeroed outside, so the conversion is defined for every x, and
        // clamped in floating point: ⌊min(t, bins − 1)⌋ = min(⌊t⌋, bins − 1) as
        // ⌊·⌋ is monotone (x == hi belongs to the last bin). Measured faster
        // in `metro bench` than branching to the outside slot first.
        let t = if inside { t } else { 0.0 };
        let t = if t < self.last_bin { t } else { self.last_bin };
        // SAFETY: 0 <= t <= bins − 1 < 2^31 (bins < 2^31 checked in `new`), so
        // it fits an i32.
        let i = unsafe { t.to_int_unchecked::<i32>() } as usize;
        if inside { i } else { self.bins }
    }

    #[inline(always)]
    pub fn add(&mut self, x: f64, w: f64) {
        let k = self.slot(x);
        self.block[k] += w;
        self.block_records += 1;
        if self.block_records >= BLOCK {
            self.fold();
        }
    }

    /// Two records at once (an expected-values pair), counted together.
    #[inline(always)]
    pub fn add_pair(&mut self, x: f64, wx: f64, y: f64, wy: f64) {
        self.add_pair_at(self.slot(x), wx, self.slot(y), wy);
    }

    /// [`Histogram::add_pair`] at slots already computed.
    #[inline(always)]
    fn add_pair_at(&mut self, kx: usize, wx: f64, ky: usize, wy: f64) {
        self.block[kx] += wx;
        self.block[ky] += wy;
        self.block_records += 2;
        if self.block_records >= BLOCK {
            self.fold();
        }
    }

    #[cold]
    #[inline(never)]
    fn fold(&mut self) {
        for (b, t) in self.block.iter_mut().zip(self.total.iter_mut()) {
            let (s, c) = *t;
            let y = s + *b;
            let c = if s.abs() >= b.abs() {
                c + ((s - y) + *b)
            } else {
                c + ((*b - y) + s)
            };
            *t = (y, c);
            *b = 0.0;
        }
        self.folded_records += self.block_records as u64;
        self.block_records = 0;
    }

    /// Total weight per bin.
    pub fn weights(&self) -> Vec<f64> {
        self.total[..self.bins]
            .iter()
            .zip(&self.block)
            .map(|(&(s, c), &b)| s + c + b)
            .collect()
    }

    /// Sum of the weights inside [lo, hi].
    pub fn total_weight(&self) -> f64 {
        crate::stats::sum(&self.weights())
    }

    /// Fraction of the recorded weight in each bin (sums to 1).
    pub fn masses(&self) -> Vec<f64> {
        let w = self.weights();
        let total = sum(&w);
        if total > 0.0 {
            w.iter().map(|x| x / total).collect()
        } else {
            vec![0.0; w.len()]
        }
    }

    /// Density estimate per bin (integrates to 1 over [lo, hi]).
    pub fn density(&self) -> Vec<f64> {
        self.masses().into_iter().map(|m| m * self.scale).collect()
    }

    /// Add another histogram with the same bins.
    pub fn merge(&mut self, other: &Histogram) {
        assert_eq!(self.bins(), other.bins());
        self.fold();
        let mut w = other.weights();
        w.push(other.outside());
        for (t, w) in self.total.iter_mut().zip(w) {
            let y = t.0 + w;
            t.1 += if t.0.abs() >= w.abs() {
                (t.0 - y) + w
            } else {
                (w - y) + t.0
            };
            t.0 = y;
        }
        self.folded_records += other.records();
    }
}

impl Recorder<f64> for Histogram {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.add(*x, w);
    }
    #[inline(always)]
    fn record_pair(&mut self, x: &f64, wx: f64, y: &f64, wy: f64) {
        self.add_pair(*x, wx, *y, wy);
    }
    #[inline(always)]
    fn key(&self, x: &f64) -> usize {
        self.slot(*x)
    }
    #[inline(always)]
    fn record_pair_keyed(&mut self, _x: &f64, kx: usize, wx: f64, _y: &f64, ky: usize, wy: f64) {
        self.add_pair_at(kx, wx, ky, wy);
    }
}

/// Compensated (Neumaier) sum.
pub fn sum(values: &[f64]) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for &v in values {
        let t = s + v;
        c += if s.abs() >= v.abs() {
            (s - t) + v
        } else {
            (v - t) + s
        };
        s = t;
    }
    s + c
}

/// Median (the mean of the middle two for an even count); NaN when empty.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[k],
        _ => 0.5 * (v[k - 1] + v[k]),
    }
}

/// The value at rank ⌊q·n⌋ (clamped to the largest) of `values` in
/// ascending order, for q in [0, 1]; NaN when empty.
pub fn rank_quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n => v[((n as f64 * q) as usize).min(n - 1)],
    }
}

pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        sum(values) / values.len() as f64
    }
}

/// Sample variance (n − 1 in the denominator).
pub fn variance(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64
}

/// Mean and the half-width of its 95% confidence interval (normal approximation).
pub fn mean_ci95(values: &[f64]) -> (f64, f64) {
    let m = mean(values);
    let se = (variance(values) / values.len() as f64).sqrt();
    (m, 1.959_963_985 * se)
}

/// L1 distance Σ_k |p̂_k − p_k| between two probability vectors; in [0, 2].
pub fn l1_error(estimate: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(estimate.len(), reference.len());
    estimate
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .sum()
}

/// Probability of each bin under the density f (any normalisation) by
/// adaptive quadrature over each bin.
pub fn reference_masses<F: Fn(f64) -> f64>(f: F, edges: &[f64]) -> Vec<f64> {
    let m = crate::quadrature::bin_masses(f, edges, Default::default());
    let total = sum(&m);
    m.iter().map(|v| v / total).collect()
}

/// Pearson's chi-square test of observed counts against bin probabilities.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ChiSquare {
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
}

/// Bins with expected count below 5 are pooled into their neighbours so the
/// chi-square approximation holds.
pub fn chi_square(counts: &[f64], probabilities: &[f64]) -> ChiSquare {
    assert_eq!(counts.len(), probabilities.len());
    let n: f64 = counts.iter().sum();
    let (mut pooled_o, mut pooled_e) = (Vec::new(), Vec::new());
    let (mut o, mut e) = (0.0, 0.0);
    for (&c, &p) in counts.iter().zip(probabilities) {
        o += c;
        e += p * n;
        if e >= 5.0 {
            pooled_o.push(o);
            pooled_e.push(e);
            o = 0.0;
            e = 0.0;
        }
    }
    if let (Some(lo), Some(le)) = (pooled_o.last_mut(), pooled_e.last_mut()) {
        *lo += o;
        *le += e;
    } else {
        pooled_o.push(o);
        pooled_e.push(e);
    }
    let statistic: f64 = pooled_o
        .iter()
        .zip(&pooled_e)
        .map(|(o, e)| if *e > 0.0 { (o - e) * (o - e) / e } else { 0.0 })
        .sum();
    let dof = pooled_o.len().saturating_sub(1).max(1);
    ChiSquare {
        statistic,
        dof,
        p_value: gamma_q(dof as f64 / 2.0, statistic / 2.0),
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9).
pub fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let ln_pre = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        // Series for P(a, x).
        let (mut term, mut s, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            s += term;
            if term.abs() < s.abs() * 1e-16 {
                break;
            }
        }
        1.0 - s * ln_pre.exp()
    } else {
        // Lentz's continued fraction for Q(a, x).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        ln_pre.exp() * h
    }
}

/// A chain's trace of a scalar g(x), thinned to at most `capacity` values:
/// when full, every other value is dropped and the stride doubles.
#[derive(Debug, Clone)]
pub struct Trace {
    pub values: Vec<f64>,
    pub stride: u64,
    capacity: usize,
    phase: u64,
}

impl Trace {
    pub fn new(capacity: usize) -> Trace {
        Trace {
            values: Vec::with_capacity(capacity),
            stride: 1,
            capacity: capacity.max(16),
            phase: 0,
        }
    }

    #[inline(always)]
    pub fn push(&mut self, v: f64) {
        self.phase += 1;
        if self.phase < self.stride {
            return;
        }
        self.phase = 0;
        if self.values.len() == self.capacity {
            let kept: Vec<f64> = self.values.iter().copied().step_by(2).collect();
            self.values = kept;
            self.stride *= 2;
        }
        self.values.push(v);
    }

    /// Effective sample size of the whole chain the trace was thinned from.
    pub fn ess(&self) -> f64 {
        let (_, tau) = integrated_autocorrelation(&self.values);
        self.values.len() as f64 / tau
    }
}

impl Recorder<f64> for Trace {
    #[inline(always)]
    fn record(&mut self, _x: &f64, _w: f64) {}
    #[inline(always)]
    fn record_pair(&mut self, _x: &f64, _wx: f64, _y: &f64, _wy: f64) {}
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        self.push(*x);
    }
}

/// Normalised autocorrelation ρ_k for lags 0..n, by FFT.
pub fn autocorrelation(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let m = mean(values);
    let size = (2 * n).next_power_of_two();
    let mut re: Vec<f64> = values.iter().map(|v| v - m).collect();
    re.resize(size, 0.0);
    let mut im = vec![0.0; size];
    fft(&mut re, &mut im, false);
    for (r, i) in re.iter_mut().zip(im.iter_mut()) {
        *r = *r * *r + *i * *i;
        *i = 0.0;
    }
    fft(&mut re, &mut im, true);
    let c0 = re[0];
    if c0 <= 0.0 {
        // A constant trace: the chain never moved, so one sample's worth.
        return vec![1.0; n];
    }
    re.truncate(n);
    re.iter().map(|c| c / c0).collect()
}

/// Geyer's initial monotone sequence estimate of the integrated
/// autocorrelation time τ = 1 + 2 Σ ρ_k; returns (ρ, τ), τ clamped to [1/n, n].
pub fn integrated_autocorrelation(values: &[f64]) -> (Vec<f64>, f64) {
    let n = values.len();
    let rho = autocorrelation(values);
    if n < 4 {
        return (rho, 1.0);
    }
    let mut tau = -1.0;
    let mut prev = f64::INFINITY;
    let mut k = 0;
    while 2 * k + 1 < n {
        let gamma = rho[2 * k] + rho[2 * k + 1];
        if gamma <= 0.0 {
            break;
        }
        let gamma = gamma.min(prev);
        tau += 2.0 * gamma;
        prev = gamma;
        k += 1;
    }
    (rho, tau.clamp(1.0 / n as f64, n as f64))
}

/// Effective sample size n/τ of a trace.
pub fn ess(values: &[f64]) -> f64 {
    let (_, tau) = integrated_autocorrelation(values);
    values.len() as f64 / tau
}

/// Gelman–Rubin potential scale reduction R̂ of several chains' traces of
/// one scalar: about 1 when chains started apart agree, well above 1 when they
/// sample different parts of the space (not mixing, or not ergodic). NaN with
/// fewer than two chains or two values per chain.
pub fn gelman_rubin(chains: &[Vec<f64>]) -> f64 {
    let n = chains.iter().map(Vec::len).min().unwrap_or(0);
    if chains.len() < 2 || n < 2 {
        return f64::NAN;
    }
    let means: Vec<f64> = chains.iter().map(|c| mean(&c[..n])).collect();
    let within = mean(&chains.iter().map(|c| variance(&c[..n])).collect::<Vec<_>>());
    let between = n as f64 * variance(&means);
    let pooled = (n - 1) as f64 / n as f64 * within + between / n as f64;
    if within > 0.0 {
        (pooled / within).sqrt()
    } else if between > 0.0 {
        // Every chain constant, at different values: as far apart as can be.
        f64::INFINITY
    } else {
        1.0
    }
}

/// In-place radix-2 FFT; `re.len()` must be a power of two.
fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let ang = sign * 2.0 * std::f64::consts::PI / len as f64;
        let (wr, wi) = (ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let ncr = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = ncr;
            }
        }
        len <<= 1;
    }
    if inverse {
        for (r, i) in re.iter_mut().zip(im.iter_mut()) {
            *r /= n as f64;
            *i /= n as f64;
        }
    }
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

/// One point of an error curve: after `steps` mutations and `seconds` of
/// the chain's own run time, the error was `error`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ErrorPoint {
    pub steps: u64,
    pub seconds: f64,
    pub error: f64,
}

/// Error at the same checkpoints averaged over independent runs.
#[derive(Debug, Clone, Serialize)]
pub struct ErrorCurve {
    pub points: Vec<ErrorPoint>,
    pub runs: usize,
    /// Standard error of the mean error at each checkpoint.
    pub std_error: Vec<f64>,
}

impl ErrorCurve {
    /// Average runs point by point; every run must have the same checkpoints.
    pub fn average(runs: &[Vec<ErrorPoint>]) -> ErrorCurve {
        let n = runs.first().map_or(0, |r| r.len());
        assert!(
            runs.iter().all(|r| r.len() == n),
            "runs differ in checkpoints"
        );
        let mut points = Vec::with_capacity(n);
        let mut std_error = Vec::with_capacity(n);
        for i in 0..n {
            let errors: Vec<f64> = runs.iter().map(|r| r[i].error).collect();
            let seconds: Vec<f64> = runs.iter().map(|r| r[i].seconds).collect();
            let (m, _) = mean_ci95(&errors);
            std_error.push((variance(&errors) / errors.len() as f64).sqrt());
            points.push(ErrorPoint {
                steps: runs[0][i].steps,
                seconds: mean(&seconds),
                error: m,
            });
        }
        ErrorCurve {
            points,
            runs: runs.len(),
            std_error,
        }
    }

    pub fn vs_time(&self) -> Vec<(f64, f64)> {
        self.points.iter().map(|p| (p.seconds, p.error)).collect()
    }
    pub fn vs_steps(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|p| (p.steps as f64, p.error))
            .collect()
    }
    pub fn last(&self) -> ErrorPoint {
        *self.points.last().expect("empty error curve")
    }
    /// Error at the checkpoint with exactly `steps` steps, if there is one.
    pub fn at_steps(&self, steps: u64) -> Option<f64> {
        self.points
            .iter()
            .find(|p| p.steps == steps)
            .map(|p| p.error)
    }
    /// Run time at which the curve first reaches `error` (linear
    /// interpolation in log-log between checkpoints); None if it never does.
    pub fn time_to_reach(&self, error: f64) -> Option<f64> {
        let p = &self.points;
        if p.first()?.error <= error {
            return Some(p[0].seconds);
        }
        for w in p.windows(2) {
            if w[1].error <= error {
                let (t0, t1) = (w[0].seconds.max(1e-12).ln(), w[1].seconds.max(1e-12).ln());
                let (e0, e1) = (w[0].error.ln(), w[1].error.ln());
                let s = if e1 != e0 {
                    (error.ln() - e0) / (e1 - e0)
                } else {
                    1.0
                };
                return Some((t0 + s * (t1 - t0)).exp());
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_rank_quantile() {
        assert_eq!(median(&[3.0, 9.0, 5.0]), 5.0);
        assert_eq!(median(&[4.0, 2.0]), 3.0);
        assert!(median(&[]).is_nan());
        let v: Vec<f64> = (0..100).rev().map(f64::from).collect();
        assert_eq!(rank_quantile(&v, 0.98), 98.0);
        assert_eq!(rank_quantile(&v, 1.0), 99.0);
        assert_eq!(rank_quantile(&v, 0.0), 0.0);
        assert!(rank_quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn histogram_edges_and_out_of_range() {
        let mut h = Histogram::new(0.0, 1.0, 4);
        for x in [0.0, 0.25, 0.999, 1.0, -0.1, 1.1, f64::NAN] {
            h.add(x, 1.0);
        }
        assert_eq!(h.weights(), vec![1.0, 1.0, 0.0, 2.0]);
        assert_eq!(h.outside(), 3.0);
        assert_eq!(h.records(), 7);
    }

    #[test]
    fn histogram_long_sums_stay_exact() {
        let mut h = Histogram::new(0.0, 1.0, 1);
        let n = 3_000_000u64;
        for _ in 0..n {
            h.add(0.5, 0.1);
        }
        let rel = (h.total_weight() - 0.1 * n as f64).abs() / (0.1 * n as f64);
        assert!(rel < 1e-12, "relative drift {rel}");
    }

    #[test]
    fn gamma_q_matches_known_values() {
        // Q(1, x) = e^-x; chi-square with 2 dof at 5.991 has p = 0.05.
        assert!((gamma_q(1.0, 2.0) - (-2.0f64).exp()).abs() < 1e-12);
        assert!((gamma_q(1.0, 5.991_464_5 / 2.0) - 0.05).abs() < 1e-6);
        // chi-square 99 dof, 123.225 -> p = 0.05
        assert!((gamma_q(49.5, 123.225 / 2.0) - 0.05).abs() < 1e-3);
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-10);
    }

    #[test]
    fn ess_of_independent_and_correlated_series() {
        let mut rng = crate::rng::stream(7, 0);
        let iid: Vec<f64> = (0..20_000).map(|_| crate::rng::uniform(&mut rng)).collect();
        let e = ess(&iid);
        assert!(e > 15_000.0 && e < 25_000.0, "iid ess {e}");
        // AR(1) with phi = 0.9: tau = (1 + phi)/(1 - phi) = 19.
        let mut v = 0.0;
        let ar: Vec<f64> = (0..200_000)
            .map(|_| {
                v = 0.9 * v + crate::rng::uniform(&mut rng) - 0.5;
                v
            })
            .collect();
        let (_, tau) = integrated_autocorrelation(&ar);
        assert!((tau - 19.0).abs() < 3.0, "tau {tau}");
    }

    #[test]
    fn checkpoints_are_geometric_and_end_at_last() {
        let c = checkpoints(100, 100_000, 3);
        assert_eq!(c.first(), Some(&100));
        assert_eq!(c.last(), Some(&100_000));
        assert_eq!(c.len(), 10);
    }

    #[test]
    fn chi_square_pools_small_bins() {
        let c = chi_square(&[50.0, 50.0, 0.0], &[0.5, 0.5, 0.0]);
        assert!(c.p_value > 0.9);
    }
}
