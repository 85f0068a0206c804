//! How many independent samples a correlated chain is worth: autocorrelation,
//! effective sample size, batch means across chains, and Gelman–Rubin R̂.
//! The rank-normalised diagnostics of Stan and ArviZ are in
//! [`super::rank`].

use crate::engine::Recorder;

use super::{mean, variance};

/// A chain's trace of a scalar g(x), thinned to at most `capacity` values:
/// when full, every other value is dropped and the stride doubles. Memory
/// stays at `capacity` values however long the chain runs; `values[d]` is
/// the state after step 1 + d·`stride` (steps counted from 1), so every
/// value is `stride` steps from the next.
///
/// A diagnostic computed on the trace is one of the kept values: an ESS is
/// in kept draws (the whole chain's is about as large when its
/// autocorrelation time is much longer than `stride`, and up to `stride`
/// times larger when it is shorter), and R̂ compares the kept values, which
/// is enough to see chains that disagree.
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

    /// Effective sample size of the kept values (one chain, Geyer), in kept
    /// draws: see the type's note on thinning.
    pub fn ess(&self) -> f64 {
        ess(&self.values)
    }
}

impl Recorder<f64> for Trace {
    #[inline(always)]
    fn record(&mut self, _x: &f64, _w: f64) {}
    #[inline(always)]
    fn record_pair(&mut self, _x: &f64, _kx: usize, _wx: f64, _y: &f64, _ky: usize, _wy: f64) {}
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        self.push(*x);
    }
}

/// Σ_{i<n−k} (x_i − x̄)(x_{i+k} − x̄) for lags 0..n, by FFT.
fn lagged_products(values: &[f64]) -> Vec<f64> {
    let n = values.len();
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
    re.truncate(n);
    re
}

/// Autocovariance γ_k = (1/n) Σ_{i<n−k} (x_i − x̄)(x_{i+k} − x̄) for lags
/// 0..n, by FFT: the estimate divided by n at every lag, as Stan and ArviZ
/// use it. Empty for an empty trace.
pub fn autocovariance(values: &[f64]) -> Vec<f64> {
    if values.is_empty() {
        return Vec::new();
    }
    let n = values.len() as f64;
    lagged_products(values).into_iter().map(|c| c / n).collect()
}

/// Normalised autocorrelation ρ_k = γ_k/γ_0 for lags 0..n, by FFT.
pub fn autocorrelation(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let c = lagged_products(values);
    let c0 = c[0];
    if c0 <= 0.0 {
        // A constant trace: the chain never moved, so one sample's worth.
        return vec![1.0; n];
    }
    c.iter().map(|c| c / c0).collect()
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

/// Most batches per chain [`batch_count`] gives (√steps up to 10⁸ steps).
pub const MAX_BATCHES: usize = 10_000;

/// Most batch masses [`batch_count`] lets all chains keep together (f64s:
/// 128 MiB), unless that leaves fewer than 20 batches per chain.
pub const BATCH_CELLS: usize = 1 << 24;

/// Batches per chain for the histogram's ESS and R̂: about √steps, so that
/// both the batch length and the number of batches grow with the chain (the
/// consistent choice for batch means), at least 4 (two per half of a split
/// chain) and at most [`MAX_BATCHES`], and fewer when `chains` × batches ×
/// `bins` would pass [`BATCH_CELLS`] (but never fewer than 20).
pub fn batch_count(steps: u64, chains: usize, bins: usize) -> usize {
    let root = (steps as f64).sqrt().round() as usize;
    let budget = BATCH_CELLS / chains.max(1).saturating_mul(bins.max(1)).max(1);
    root.min(MAX_BATCHES).min(budget.max(20)).max(4)
}

/// A histogram recorded in equal batches of steps: batch `b` holds the
/// expected-values records of steps `b·len .. (b+1)·len`, the last batch
/// also those of any steps beyond. Several chains' batches give the variance
/// of the bin masses across batches and chains, which is what the
/// histogram's error is made of ([`HistogramMixing`]). Only the running
/// batch is a histogram; a finished one is kept as its bin masses.
#[derive(Debug, Clone)]
pub struct BatchedHistogram {
    current: super::Histogram,
    done: Vec<Vec<f64>>,
    batches: usize,
    len: u64,
    in_batch: u64,
    lo: f64,
    hi: f64,
}

impl BatchedHistogram {
    /// `batches` histograms of `bins` bins on [lo, hi], each for `len` steps.
    pub fn new(lo: f64, hi: f64, bins: usize, batches: usize, len: u64) -> BatchedHistogram {
        let batches = batches.max(1);
        BatchedHistogram {
            current: super::Histogram::new(lo, hi, bins),
            done: Vec::with_capacity(batches - 1),
            batches,
            len: len.max(1),
            in_batch: 0,
            lo,
            hi,
        }
    }

    /// Bin masses of every batch (all zero for a batch no step reached).
    pub fn masses(&self) -> Vec<Vec<f64>> {
        let mut m = self.done.clone();
        m.push(self.current.masses());
        m.resize(self.batches, vec![0.0; self.current.bins()]);
        m
    }
}

impl Recorder<f64> for BatchedHistogram {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.current.add(*x, w);
    }
    #[inline(always)]
    fn record_pair(&mut self, x: &f64, _kx: usize, wx: f64, y: &f64, _ky: usize, wy: f64) {
        self.current.add_pair(*x, wx, *y, wy);
    }
    #[inline(always)]
    fn end_step(&mut self, _x: &f64) {
        self.in_batch += 1;
        if self.in_batch == self.len && self.done.len() + 1 < self.batches {
            self.next_batch();
        }
    }
}

impl BatchedHistogram {
    #[cold]
    #[inline(never)]
    fn next_batch(&mut self) {
        let bins = self.current.bins();
        let full = std::mem::replace(
            &mut self.current,
            super::Histogram::new(self.lo, self.hi, bins),
        );
        self.done.push(full.masses());
        self.in_batch = 0;
    }
}

/// How well several chains' histograms agree: the effective sample size of
/// the pooled histogram, that of its worst bin, and the split-chain
/// Gelman–Rubin R̂ of its bin masses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistogramMixing {
    /// Σ_k p̂_k(1 − p̂_k) / Σ_k Var(p̂_k): the number of independent draws
    /// whose histogram would have the pooled histogram's variance. Var(p̂_k)
    /// is the variance of bin k's batch masses around the pooled mass over
    /// their multi-chain ESS ([`super::rank::multi_chain_ess`] of the split
    /// chains' batch series, as Stan combines chains), so both batches that
    /// are still correlated and chains stuck in different places count
    /// against it.
    pub ess: f64,
    /// Split-chain Gelman–Rubin R̂ of the batch masses (each chain's batches
    /// halved), within-chain and pooled variances summed over bins: about 1
    /// when the chains agree. NaN with fewer than 4 batches.
    pub rhat: f64,
    /// The bin of lowest ESS, p̂_k(1 − p̂_k)/Var(p̂_k), among the bins with
    /// weight (None when none has any, or with fewer than 4 batches).
    #[serde(default)]
    pub worst_bin: Option<BinEss>,
}

/// One bin's effective sample size.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BinEss {
    pub bin: usize,
    pub ess: f64,
}

/// R̂ of the histogram's batch masses above which chains are flagged as
/// not having mixed (the rank-normalised R̂ has its own,
/// [`super::rank::RANK_RHAT_LIMIT`]).
pub const RHAT_LIMIT: f64 = 1.05;

/// [`HistogramMixing`] from `masses[chain][batch][bin]`: every chain with the
/// same number of equal batches. With fewer than 4 batches per chain the
/// batches are taken as independent and R̂ is NaN.
pub fn histogram_mixing(masses: &[Vec<Vec<f64>>]) -> HistogramMixing {
    let chains = masses.len();
    let nb = masses.first().map_or(0, Vec::len);
    let bins = masses.first().and_then(|c| c.first()).map_or(0, Vec::len);
    let total = (chains * nb) as f64;
    if chains == 0 || nb == 0 || bins == 0 {
        return HistogramMixing {
            ess: f64::NAN,
            rhat: f64::NAN,
            worst_bin: None,
        };
    }
    let split = nb >= 4;
    let (mut iid, mut observed) = (0.0, 0.0);
    // Gelman–Rubin on the whole histogram: within-chain and pooled variances
    // of the batch masses summed over bins, so one number is not the largest
    // of a hundred noisy ones.
    let (mut within, mut pooled) = (0.0, 0.0);
    let mut worst: Option<BinEss> = None;
    for k in 0..bins {
        let series: Vec<Vec<f64>> = masses
            .iter()
            .map(|c| c.iter().map(|b| b[k]).collect())
            .collect();
        let all = series.concat();
        let p = mean(&all);
        if p <= 0.0 {
            continue;
        }
        let s2 = all.iter().map(|m| (m - p) * (m - p)).sum::<f64>() / (total - 1.0).max(1.0);
        let halves = super::rank::split_chains(&series);
        // Var(p̂) = s² / (the batches' ESS), s² around the pooled mean.
        let batches_ess = if split {
            super::rank::multi_chain_ess(&halves)
        } else {
            total
        };
        let var = if s2 > 0.0 { s2 / batches_ess } else { 0.0 };
        iid += p * (1.0 - p);
        observed += var;
        if split {
            let bin_ess = if var > 0.0 {
                p * (1.0 - p) / var
            } else {
                f64::INFINITY
            };
            if worst.is_none_or(|w| bin_ess < w.ess) {
                worst = Some(BinEss {
                    bin: k,
                    ess: bin_ess,
                });
            }
            let n = (nb / 2) as f64;
            let chain_means: Vec<f64> = halves.iter().map(|c| mean(c)).collect();
            let w = mean(&halves.iter().map(|c| variance(c)).collect::<Vec<_>>());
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
        rhat: if split { rhat } else { f64::NAN },
        worst_bin: worst,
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
                let m = Mix2::new(
                    p_uniform,
                    Uniform::new(0.0, 1.0).unwrap(),
                    Walk::new(0.05).unwrap(),
                )
                .unwrap();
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
        for m in [stuck, mixed] {
            let w = m.worst_bin.expect("bins with weight");
            assert!(w.ess <= m.ess && w.ess > 0.0 && w.bin < 20, "{m:?}");
        }
    }

    /// Four chains of `steps` steps of `f` with a walk, started at stratified
    /// points: their batched histograms (`batches` per chain) on `bins` bins
    /// and their full traces.
    fn chains_of(
        f: fn(&f64) -> f64,
        width: f64,
        steps: u64,
        bins: usize,
        batches: usize,
    ) -> (Vec<Vec<Vec<f64>>>, Vec<Vec<f64>>) {
        (0..4)
            .map(|c| {
                let x0 = 0.125 + 0.25 * c as f64;
                let len = steps.div_ceil(batches as u64);
                let mut rec = (
                    BatchedHistogram::new(0.0, 1.0, bins, batches, len),
                    Trace::new(steps as usize),
                );
                let mut chain =
                    Chain::new(&f, Walk::new(width).unwrap(), x0, crate::rng::stream(3, c))
                        .unwrap();
                chain.run(steps, &mut rec).unwrap();
                (rec.0.masses(), rec.1.values)
            })
            .unzip()
    }

    /// The histogram's ESS from √n batches against the same quantity from
    /// every state of every chain as Stan and ArviZ compute it (the
    /// multi-chain ESS of each bin's indicator on split chains, combined as
    /// Σ p(1 − p) / Σ p(1 − p)/ESS_k): they agree for a stuck chain and a
    /// slow one, while taking the batches as independent (what a fixed
    /// count of batches did) overstates both many times over.
    #[test]
    fn histogram_ess_agrees_with_stan_on_every_state() {
        fn f1(x: &f64) -> f64 {
            if (0.0..=1.0).contains(x) {
                (x - 0.5) * (x - 0.5)
            } else {
                0.0
            }
        }
        let (steps, bins) = (200_000u64, 10);
        let nb = batch_count(steps, 4, bins);
        assert_eq!(nb, 447);
        for (name, f, width) in [
            ("two bumps, walk 0.05", two_bumps as fn(&f64) -> f64, 0.05),
            ("f1, walk 0.1", f1, 0.1),
        ] {
            let (masses, traces) = chains_of(f, width, steps, bins, nb);
            let (mut iid, mut var) = (0.0, 0.0);
            let mut worst = f64::INFINITY;
            for k in 0..bins {
                let inside: Vec<Vec<f64>> = traces
                    .iter()
                    .map(|t| {
                        t.iter()
                            .map(|&x| {
                                f64::from(u8::from(((x * bins as f64) as usize).min(bins - 1) == k))
                            })
                            .collect()
                    })
                    .collect();
                let p = mean(&inside.concat());
                if p > 0.0 {
                    let e = super::super::rank::multi_chain_ess(&super::super::rank::split_chains(
                        &inside,
                    ));
                    iid += p * (1.0 - p);
                    var += p * (1.0 - p) / e;
                    worst = worst.min(e);
                }
            }
            let stan = iid / var;
            let m = histogram_mixing(&masses);
            let ratio = m.ess / stan;
            assert!(ratio > 0.67 && ratio < 1.5, "{name}: {m:?} against {stan}");
            let w = m.worst_bin.unwrap().ess / worst;
            assert!(w > 0.5 && w < 2.0, "{name}: {m:?} against worst {worst}");
            // Broken: the batches taken as independent draws.
            let total = (4 * nb) as f64;
            let (mut iid, mut var) = (0.0, 0.0);
            for k in 0..bins {
                let all: Vec<f64> = masses.iter().flatten().map(|b| b[k]).collect();
                let p = mean(&all);
                if p > 0.0 {
                    iid += p * (1.0 - p);
                    var += all.iter().map(|v| (v - p).powi(2)).sum::<f64>() / (total - 1.0) / total;
                }
            }
            assert!(
                iid / var > 5.0 * stan,
                "{name}: independent batches {} against {stan}",
                iid / var
            );
        }
    }

    #[test]
    fn trace_keeps_every_stride_th_state_and_batches_their_steps() {
        let mut t = Trace::new(100);
        for step in 1..=1000u64 {
            t.push(step as f64);
        }
        assert_eq!(t.stride, 16);
        assert!(
            t.values.len() <= 100 && t.values.len() > 50,
            "{}",
            t.values.len()
        );
        for (d, &v) in t.values.iter().enumerate() {
            assert_eq!(v, (1 + d as u64 * t.stride) as f64);
        }
        // Batches of 3 steps, 4 of them: the last also takes steps 10 and 11;
        // a batch no step reached is all zeros.
        let mut b = BatchedHistogram::new(0.0, 4.0, 4, 4, 3);
        for step in 0..11u64 {
            let x = (step / 3) as f64 + 0.5;
            b.record(&x, 1.0);
            b.end_step(&x);
        }
        let m = b.masses();
        assert_eq!(m.len(), 4);
        assert_eq!(m[0], vec![1.0, 0.0, 0.0, 0.0]);
        assert_eq!(m[2], vec![0.0, 0.0, 1.0, 0.0]);
        assert_eq!(m[3], vec![0.0, 0.0, 0.0, 1.0]);
        let m = BatchedHistogram::new(0.0, 1.0, 2, 3, 5).masses();
        assert_eq!(m, vec![vec![0.0, 0.0]; 3]);
        assert_eq!(batch_count(1_000_000, 4, 100), 1000);
        assert_eq!(batch_count(10, 4, 100), 4);
        assert_eq!(batch_count(1 << 40, 4, 100), MAX_BATCHES);
        // 1000 chains of 1000 bins: the memory bound, not √n, sets it.
        assert_eq!(batch_count(1_000_000, 1000, 1000), 20);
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
