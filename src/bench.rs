//! `metro bench`: throughput of the engine on the slide's f1 chain.

use serde::Serialize;
use std::time::Instant;

use crate::engine::{Chain, run_parallel};
use crate::mutations::{Mixture, Step1D};
use crate::stats::Histogram;
use crate::targets::f1;

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub mutations: u64,
    pub threads: usize,
    pub seconds: f64,
    pub mutations_per_s: f64,
}

/// The slide's 10%/90% mix of mutate1 and mutate2 on f1.
pub fn slide_mix() -> Mixture<Step1D> {
    Mixture::new(vec![
        (0.1, Step1D::uniform(0.0, 1.0)),
        (0.9, Step1D::walk(0.1)),
    ])
    .expect("valid mixture")
}

/// One f1 chain of `steps` mutations recording expected values into 100 bins;
/// returns the histogram so the work cannot be optimised away.
pub fn f1_chain(steps: u64, rng: crate::rng::Rng) -> Histogram {
    let target = |x: &f64| f1(*x);
    let mut hist = Histogram::new(0.0, 1.0, 100);
    let mut chain = Chain::new(&target, slide_mix(), 0.25, rng).expect("f1(0.25) is valid");
    chain.run(steps, &mut hist).expect("f1 is finite");
    hist
}

/// Time `mutations` f1 mutations split over `threads` chains in parallel.
pub fn bench_f1(mutations: u64, threads: usize, seed: u64) -> BenchResult {
    let threads = threads.max(1);
    let per_chain = mutations / threads as u64;
    let start = Instant::now();
    let hists = run_parallel(threads, seed, |_, rng| f1_chain(per_chain, rng));
    let seconds = start.elapsed().as_secs_f64();
    let total: f64 = hists.iter().map(|h| h.total_weight()).sum();
    assert!(total > 0.0);
    let done = per_chain * threads as u64;
    BenchResult {
        mutations: done,
        threads,
        seconds,
        mutations_per_s: done as f64 / seconds,
    }
}
