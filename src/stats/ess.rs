//! How many independent samples a correlated chain is worth: autocorrelation,
//! effective sample size, batch means across chains, and Gelman–Rubin R̂.

use crate::engine::Recorder;

use super::{mean, variance};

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
        ess(&self.values)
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

/// A histogram recorded in equal batches of steps: batch `b` holds the
/// expected-values records of steps `b·len .. (b+1)·len`. Several chains'
/// batches give the variance of the bin masses across batches and chains,
/// which is what the histogram's error is made of ([`HistogramMixing`]).
#[derive(Debug, Clone)]
pub struct BatchedHistogram {
    pub batches: Vec<super::Histogram>,
    len: u64,
    step: u64,
}

impl BatchedHistogram {
    /// `batches` histograms of `bins` bins on [lo, hi], each for `len` steps.
    pub fn new(lo: f64, hi: f64, bins: usize, batches: usize, len: u64) -> BatchedHistogram {
        BatchedHistogram {
            batches: (0..batches.max(1))
                .map(|_| super::Histogram::new(lo, hi, bins))
                .collect(),
            len: len.max(1),
            step: 0,
        }
    }

    #[inline(always)]
    fn current(&mut self) -> &mut super::Histogram {
        let last = self.batches.len() - 1;
        let b = ((self.step / self.len) as usize).min(last);
        &mut self.batches[b]
    }

    /// Bin masses of every batch.
    pub fn masses(&self) -> Vec<Vec<f64>> {
        self.batches.iter().map(|h| h.masses()).collect()
    }
}

impl Recorder<f64> for BatchedHistogram {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.current().add(*x, w);
    }
    #[inline(always)]
    fn record_pair(&mut self, x: &f64, wx: f64, y: &f64, wy: f64) {
        self.current().add_pair(*x, wx, *y, wy);
    }
    #[inline(always)]
    fn end_step(&mut self, _x: &f64) {
        self.step += 1;
    }
}

/// How well several chains' histograms agree: the effective sample size of
/// the pooled histogram and the Gelman–Rubin R̂ of its bin masses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistogramMixing {
    /// Σ_k p̂_k(1 − p̂_k) / Σ_k Var(p̂_k): the number of independent draws
    /// whose histogram would have the pooled histogram's variance. The
    /// variance comes from the batches of all chains around the pooled mean,
    /// so chains stuck in different places count against it.
    pub ess: f64,
    /// Gelman–Rubin R̂ of the batch masses, variances summed over bins:
    /// about 1 when the chains agree.
    pub rhat: f64,
}

/// R̂ above which chains are flagged as not having mixed.
pub const RHAT_LIMIT: f64 = 1.05;

/// [`HistogramMixing`] from `masses[chain][batch][bin]`: every chain with the
/// same number of equal batches.
pub fn histogram_mixing(masses: &[Vec<Vec<f64>>]) -> HistogramMixing {
    let chains = masses.len();
    let nb = masses.first().map_or(0, Vec::len);
    let bins = masses.first().and_then(|c| c.first()).map_or(0, Vec::len);
    let total = (chains * nb) as f64;
    if chains == 0 || nb == 0 || bins == 0 {
        return HistogramMixing {
            ess: f64::NAN,
            rhat: f64::NAN,
        };
    }
    let (mut iid, mut observed) = (0.0, 0.0);
    // Gelman–Rubin on the whole histogram: within-chain and pooled variances
    // of the batch masses summed over bins, so one number is not the largest
    // of a hundred noisy ones.
    let (mut within, mut pooled) = (0.0, 0.0);
    for k in 0..bins {
        let all: Vec<f64> = masses.iter().flatten().map(|b| b[k]).collect();
        let p = mean(&all);
        if p <= 0.0 {
            continue;
        }
        // Var(p̂) = s² / (number of batches), with s² around the pooled mean.
        let s2 = all.iter().map(|m| (m - p) * (m - p)).sum::<f64>() / (total - 1.0).max(1.0);
        iid += p * (1.0 - p);
        observed += s2 / total;
        if chains >= 2 && nb >= 2 {
            let n = nb as f64;
            let chain_means: Vec<f64> = masses
                .iter()
                .map(|c| mean(&c.iter().map(|b| b[k]).collect::<Vec<_>>()))
                .collect();
            let w = mean(
                &masses
                    .iter()
                    .map(|c| variance(&c.iter().map(|b| b[k]).collect::<Vec<_>>()))
                    .collect::<Vec<_>>(),
            );
            within += w;
            pooled += (n - 1.0) / n * w + variance(&chain_means);
        }
    }
    let rhat = if within > 0.0 {
        (pooled / within).sqrt()
    } else if pooled > 0.0 {
        f64::INFINITY
    } else {
        1.0
    };
    HistogramMixing {
        ess: if observed > 0.0 {
            iid / observed
        } else {
            f64::INFINITY
        },
        rhat: if chains >= 2 && nb >= 2 {
            rhat
        } else {
            f64::NAN
        },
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Chain;
    use crate::mutations::{Mix2, Uniform, Walk};

    /// Two narrow bumps: a short walk started in each cannot cross.
    fn two_bumps(x: &f64) -> f64 {
        let b = |c: f64| (-((x - c) / 0.02).powi(2)).exp();
        if (0.0..=1.0).contains(x) {
            b(0.25) + b(0.75)
        } else {
            0.0
        }
    }

    fn mixing(p_uniform: f64) -> HistogramMixing {
        let masses: Vec<Vec<Vec<f64>>> = (0..4)
            .map(|c| {
                let x0 = 0.125 + 0.25 * c as f64;
                let m = Mix2::new(p_uniform, Uniform::new(0.0, 1.0), Walk { width: 0.05 });
                let mut rec = BatchedHistogram::new(0.0, 1.0, 20, 10, 20_000);
                let mut chain = Chain::new(&two_bumps, m, x0, crate::rng::stream(9, c)).unwrap();
                chain.run(200_000, &mut rec).unwrap();
                rec.masses()
            })
            .collect();
        histogram_mixing(&masses)
    }

    #[test]
    fn batch_ess_does_not_reward_a_stuck_chain() {
        let stuck = mixing(0.0);
        let mixed = mixing(0.1);
        assert!(stuck.rhat > 1.5, "{stuck:?}");
        assert!(mixed.rhat < RHAT_LIMIT, "{mixed:?}");
        assert!(mixed.ess > 20.0 * stuck.ess, "{stuck:?} {mixed:?}");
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
}
