//! A weighted histogram: the recorder of every 1D chain.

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
        // it fits an i32. The checked `t as i32` costs 108 → 117 instructions
        // per f1 mutation (callgrind, `metro bench --camera-samples 0`), 8%
        // of the engine's speed.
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
        super::sum(&self.weights())
    }

    /// Fraction of the recorded weight in each bin (sums to 1).
    pub fn masses(&self) -> Vec<f64> {
        let w = self.weights();
        let total = super::sum(&w);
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
    fn key(&self, x: &f64) -> usize {
        self.slot(*x)
    }
    #[inline(always)]
    fn record_pair(&mut self, _x: &f64, kx: usize, wx: f64, _y: &f64, ky: usize, wy: f64) {
        self.add_pair_at(kx, wx, ky, wy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
