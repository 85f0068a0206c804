//! Checks for a mutation you wrote: does the chain it drives sample the
//! target, and is its transition density what it says?
//!
//! [`gof_1d`] runs many independent chains and bins their final states: far
//! beyond the mixing time they are independent draws from f/I(f), so
//! Pearson's chi-square applies exactly (one long correlated chain would need
//! a variance correction). A right sampler passes with p far above 1e-3; a
//! chain that forgot its T ratio, or has not mixed, fails with p far below.
//! [`density_1d`] integrates exp(ln T(x → ·)) by quadrature (it must be 1) and
//! compares T(x → y) with T(y → x) where the mutation claims symmetry.
//! `tests/engine_gof.rs` and the coursework grader use both.

use serde::{Deserialize, Serialize};

use crate::engine::{Chain, InvalidTarget, Mutation, Recorder, run_parallel};
use crate::oned::Interval;
use crate::render::splatting::{Splat, Splattable};
use crate::rng::uniform;
use crate::stats::{ChiSquare, Histogram, chi_square, l1_error, reference_masses};

/// What [`gof_1d`] measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gof {
    pub chi_square: ChiSquare,
    /// L1 distance of the binned final states from the target's bin masses.
    pub l1: f64,
    /// Bin masses of the final states, and of the target (quadrature).
    pub masses: Vec<f64>,
    pub reference: Vec<f64>,
    /// The edges of the bins.
    pub edges: Vec<f64>,
    /// Acceptance rate over all chains and steps.
    pub acceptance: f64,
}

impl Gof {
    /// Whether the chains' states fit the target (p > 1e-3).
    pub fn passes(&self) -> bool {
        self.chi_square.p_value > 1e-3
    }

    /// L1 distance of the final states from another density (what a broken
    /// sampler would sample: f·p for an independence sampler without its T).
    pub fn l1_to(&self, other: impl Fn(f64) -> f64) -> f64 {
        l1_error(&self.masses, &reference_masses(other, &self.edges))
    }
}

/// `chains` independent chains of `steps` steps of `mutation` on `f`
/// restricted to [lo, hi], each started uniformly at random, their final
/// states binned into `bins` bins against f's bin masses.
///
/// # Example
/// A walk samples f1, and so does an asymmetric independence sampler whose
/// proposal density the engine divides out (both pass the χ² test); what
/// the ramp would sample without that correction, f·p, is far off.
/// ```
/// use metro::mutations::{Ramp, Walk};
/// use metro::testing::gof_1d;
/// let f1 = |x: f64| (x - 0.5).powi(2);
/// let good = gof_1d(f1, (0.0, 1.0), &Walk::new(0.3).unwrap(), 200, 4000, 10, 7).unwrap();
/// assert!(good.passes());
/// let ramp = Ramp::new(0.0, 1.0).unwrap();
/// let biased = gof_1d(f1, (0.0, 1.0), &ramp, 200, 4000, 10, 7).unwrap();
/// assert!(biased.passes());
/// assert!(biased.l1_to(|x| 2.0 * x * (x - 0.5).powi(2)) > 0.2);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn gof_1d<M, F>(
    f: F,
    (lo, hi): (f64, f64),
    mutation: &M,
    steps: u64,
    chains: usize,
    bins: usize,
    seed: u64,
) -> Result<Gof, InvalidTarget>
where
    M: Mutation<f64> + Clone + Sync,
    F: Fn(f64) -> f64 + Sync + Copy,
{
    let target = Interval { lo, hi, f };
    let finals = run_parallel(chains, seed, |_, mut rng| {
        let x0 = lo + (hi - lo) * uniform(&mut rng);
        let mut chain = Chain::new(&target, mutation.clone(), x0, rng)?;
        chain.run(steps, &mut ())?;
        Ok((chain.x, chain.stats))
    });
    let mut h = Histogram::new(lo, hi, bins);
    let mut acc = crate::engine::Acceptance::default();
    for r in finals {
        let (x, s) = r?;
        h.add(x, 1.0);
        acc.merge(&s);
    }
    let edges = h.edges();
    let reference = reference_masses(f, &edges);
    let masses = h.masses();
    Ok(Gof {
        chi_square: chi_square(&h.weights(), &reference),
        l1: l1_error(&masses, &reference),
        masses,
        reference,
        edges,
        acceptance: acc.rate(),
    })
}

/// What [`density_1d`] found at one state x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DensityAt {
    pub x: f64,
    /// ∫ T(x → y) dy: 1 for a transition density.
    pub integral: f64,
    /// The largest |ln T(x → y) − ln T(y → x)| over the probes (0 for a
    /// symmetric mutation; ∞ where only one of the two moves is possible).
    pub asymmetry: f64,
}

/// ∫ exp(ln_density(x, y)) dy over [lo, hi] for each x (adaptive quadrature,
/// with `hints` — offsets from x where the density jumps or peaks — as
/// breakpoints), and the symmetry of T at 64 probes y per x.
pub fn density_1d<M: Mutation<f64>>(
    mutation: &M,
    xs: &[f64],
    (lo, hi): (f64, f64),
    hints: &[f64],
) -> Vec<DensityAt> {
    xs.iter()
        .map(|&x| {
            let mut at: Vec<f64> = hints
                .iter()
                .flat_map(|&h| [x + h, x - h])
                .chain([x])
                .filter(|y| *y > lo && *y < hi)
                .collect();
            at.sort_by(f64::total_cmp);
            let t = |y: f64| mutation.ln_density(&x, &y).exp();
            let integral =
                crate::quadrature::integrate_with_hints(t, lo, hi, &at, Default::default()).value;
            let asymmetry = (0..64)
                .map(|k| lo + (hi - lo) * (k as f64 + 0.5) / 64.0)
                .map(|y| (mutation.ln_density(&x, &y), mutation.ln_density(&y, &x)))
                .filter(|(a, b)| a.is_finite() || b.is_finite())
                .map(|(a, b)| {
                    if a.is_finite() && b.is_finite() {
                        (a - b).abs()
                    } else {
                        f64::INFINITY
                    }
                })
                .fold(0.0f64, f64::max);
            DensityAt {
                x,
                integral,
                asymmetry,
            }
        })
        .collect()
}

/// Whether a mutation's proposals are distributed as its density says:
/// `n` draws of `propose` binned into `bins` equal bins of [lo, hi] against
/// the bin integrals of `density` (quadrature, with `hints` — points where
/// it jumps or peaks — as breakpoints). A draw outside [lo, hi] counts
/// against the fit: the density then misses mass. The chi-square's p is
/// far above 1e-3 where they agree.
pub fn proposals_fit_density(
    mut propose: impl FnMut(&mut crate::rng::Generator) -> f64,
    density: impl Fn(f64) -> f64,
    (lo, hi): (f64, f64),
    hints: &[f64],
    bins: usize,
    n: u64,
    seed: u64,
) -> ChiSquare {
    let mut rng = crate::rng::stream(seed, 0);
    let width = (hi - lo) / bins as f64;
    // One bin more, for the proposals outside [lo, hi].
    let mut counts = vec![0.0; bins + 1];
    for _ in 0..n {
        let y = propose(&mut rng);
        let k = ((y - lo) / width).floor();
        let slot = if (0.0..bins as f64).contains(&k) {
            k as usize
        } else {
            bins
        };
        counts[slot] += 1.0;
    }
    let edges: Vec<f64> = (0..=bins).map(|k| lo + width * k as f64).collect();
    let mut at: Vec<f64> = hints
        .iter()
        .copied()
        .filter(|h| *h > lo && *h < hi)
        .collect();
    at.sort_by(f64::total_cmp);
    let mut p = crate::quadrature::bin_masses_with_hints(&density, &edges, &at, Default::default());
    let inside: f64 = p.iter().sum();
    p.push((1.0 - inside).max(0.0));
    chi_square(&counts, &p)
}

/// A deliberately broken recorder, for tests that show an image estimator
/// rejects it: slide 15's expected values with the current state's `1 − a`
/// record dropped, so only proposals are splatted.
pub struct ProposalsOnly {
    pub inner: Splat,
    first: bool,
}

impl ProposalsOnly {
    pub fn new(inner: Splat) -> ProposalsOnly {
        ProposalsOnly { inner, first: true }
    }
}

impl<S: Splattable> Recorder<S> for ProposalsOnly {
    fn record(&mut self, s: &S, w: f64) {
        // The engine records the current state first, then the proposal.
        if self.first {
            self.first = false;
        } else {
            self.inner.record(s, w);
        }
    }
    fn end_step(&mut self, _: &S) {
        self.first = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mutations::{Ramp, Walk};

    #[test]
    fn a_walk_integrates_to_one_and_is_symmetric_away_from_the_ends() {
        let d = density_1d(&Walk::new(0.1).unwrap(), &[0.3, 0.5], (0.0, 1.0), &[0.05]);
        for at in d {
            assert!((at.integral - 1.0).abs() < 1e-9, "{at:?}");
            assert_eq!(at.asymmetry, 0.0);
        }
    }

    #[test]
    fn a_ramp_is_normalised_but_not_symmetric() {
        let r = Ramp::new(0.0, 1.0).unwrap();
        let d = density_1d(&r, &[0.3], (0.0, 1.0), &[]);
        assert!((d[0].integral - 1.0).abs() < 1e-9, "{:?}", d[0]);
        assert!(d[0].asymmetry > 0.1);
        let g = gof_1d(|x: f64| x * x, (0.0, 1.0), &r, 200, 4000, 20, 1).unwrap();
        assert!(g.passes(), "{g:?}");
        // It is nearer to x² than to what a ramp without T samples, 2x³.
        assert!(g.l1 < g.l1_to(|x| x * x * x));
    }
}
