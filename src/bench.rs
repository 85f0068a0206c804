//! `metro bench`: throughput of the engine on the slide's f1 chain.

use serde::Serialize;
use std::time::Instant;

use crate::engine::{Chain, run_parallel};
use crate::mutations::{Mix2, Uniform, Walk};
use crate::stats::Histogram;
use crate::targets::f1;

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub mutations: u64,
    pub threads: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
    pub mutations_per_s: f64,
    /// CPU seconds of the process (user + system) during the run, where the
    /// platform tells them: unlike wall-clock time they do not grow when other
    /// programs share the cores, so they measure the code, not the machine's load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpu_seconds: Option<f64>,
    /// Mutations per CPU second and thread.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mutations_per_cpu_s: Option<f64>,
    /// The chain's limits, measured beside it with the same thread count:
    /// steps/s of its random numbers alone (three uniforms a step: the
    /// mixture's choice, the proposal, the acceptance) and of its recorder
    /// alone (an expected-values pair into the 100-bin histogram a step). A
    /// chain cannot be faster than either.
    pub rng_alone_steps_per_s: f64,
    pub recorder_alone_steps_per_s: f64,
}

/// CPU time of this process so far (Linux: /proc/self/stat, 10 ms ticks).
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the
    // 14th and 15th fields of the whole line.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The slide's 10%/90% mix of mutate1 and mutate2 on f1.
pub fn slide_mix() -> Mix2<Uniform, Walk> {
    crate::mutations::uniform_or_walk(0.1, 0.0, 1.0, 0.1)
        .expect("slide 27's mix: p, [0, 1] and width are valid")
}

/// One f1 chain of `steps` mutations recording expected values into 100 bins;
/// returns the histogram so the work cannot be optimised away.
pub fn f1_chain(steps: u64, rng: crate::rng::Generator) -> Histogram {
    let target = |x: &f64| f1(*x);
    let mut hist = Histogram::new(0.0, 1.0, 100);
    let mut chain = Chain::new(&target, slide_mix(), 0.25, rng).expect("f1(0.25) is valid");
    chain.run(steps, &mut hist).expect("f1 is finite");
    hist
}

/// Steps/s of `steps` steps of `job` on each of `threads` parallel chains.
fn steps_per_s(
    steps: u64,
    threads: usize,
    seed: u64,
    job: impl Fn(u64, crate::rng::Generator) -> f64 + Sync + Send,
) -> f64 {
    let per = steps / threads as u64;
    let start = Instant::now();
    let sums = run_parallel(threads, seed, |_, rng| job(per, rng));
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(sums);
    (per * threads as u64) as f64 / seconds
}

/// The chain's three uniforms a step, and nothing else.
fn rng_alone(steps: u64, mut rng: crate::rng::Generator) -> f64 {
    use crate::rng::uniform;
    let mut acc = 0.0;
    for _ in 0..steps {
        acc += uniform(&mut rng) + uniform(&mut rng) + uniform(&mut rng);
    }
    acc
}

/// The chain's recording alone: an expected-values pair a step into the same
/// 100-bin histogram, at states and weights from a table drawn beforehand
/// (a table of 4096, so the bins are hit as irregularly as by the chain).
fn recorder_alone(steps: u64, mut rng: crate::rng::Generator) -> f64 {
    use crate::engine::Recorder;
    use crate::rng::uniform;
    let table: Vec<(f64, f64, f64)> = (0..4096)
        .map(|_| (uniform(&mut rng), uniform(&mut rng), uniform(&mut rng)))
        .collect();
    let mut hist = Histogram::new(0.0, 1.0, 100);
    for k in 0..steps as usize {
        let (x, y, a) = table[k & 4095];
        let (kx, ky) = (hist.key(&x), hist.key(&y));
        hist.record_pair(&x, kx, 1.0 - a, &y, ky, a);
    }
    hist.total_weight()
}

/// The best and the median of repeated measurements of one configuration.
///
/// On a shared machine the same binary's throughput swings by a quarter from
/// one run to the next (other work on the host takes the core's shared
/// resources), so a single run says little: the best of several interleaved
/// runs estimates the uncontended speed, the median the typical one.
#[derive(Debug, Clone, Serialize)]
pub struct BenchSummary {
    pub mutations: u64,
    pub threads: usize,
    /// The fastest run's wall-clock seconds and rate.
    pub seconds: f64,
    pub mutations_per_s: f64,
    pub best_of: usize,
    pub median_mutations_per_s: f64,
}

impl BenchSummary {
    /// Summary of `runs`, all of one thread count; None when there are none.
    pub fn of(runs: &[BenchResult]) -> Option<BenchSummary> {
        let best = runs
            .iter()
            .max_by(|a, b| a.mutations_per_s.total_cmp(&b.mutations_per_s))?;
        let rates: Vec<f64> = runs.iter().map(|r| r.mutations_per_s).collect();
        Some(BenchSummary {
            mutations: best.mutations,
            threads: best.threads,
            seconds: best.seconds,
            mutations_per_s: best.mutations_per_s,
            best_of: rates.len(),
            median_mutations_per_s: crate::stats::median(&rates),
        })
    }
}

/// Time `mutations` f1 mutations split over `threads` chains in parallel.
pub fn bench_f1(mutations: u64, threads: usize, seed: u64) -> BenchResult {
    let threads = threads.max(1);
    let per_chain = mutations / threads as u64;
    let cpu0 = process_cpu_seconds();
    let start = Instant::now();
    let hists = run_parallel(threads, seed, |_, rng| f1_chain(per_chain, rng));
    let seconds = start.elapsed().as_secs_f64();
    let cpu = cpu0.zip(process_cpu_seconds()).map(|(a, b)| b - a);
    let total: f64 = hists.iter().map(|h| h.total_weight()).sum();
    assert!(total > 0.0);
    let done = per_chain * threads as u64;
    // A quarter of the chain's steps each: enough for a rate, a fraction of
    // the time.
    let limit_steps = (mutations / 4).max(1000);
    BenchResult {
        mutations: done,
        threads,
        seconds,
        mutations_per_s: done as f64 / seconds,
        cpu_seconds: cpu,
        mutations_per_cpu_s: cpu.filter(|&c| c > 0.0).map(|c| done as f64 / c),
        rng_alone_steps_per_s: steps_per_s(limit_steps, threads, seed, rng_alone),
        recorder_alone_steps_per_s: steps_per_s(limit_steps, threads, seed, recorder_alone),
    }
}

/// Throughput of camera samples (one `L(u, v, t)` each) on the default
/// motion-blur scene.
#[derive(Debug, Clone, Serialize)]
pub struct CameraBench {
    /// `camera_samples`: `L(u, v, t)` at uniform random film samples;
    /// `metropolis_image`: Metropolis steps (default mutations, box filter,
    /// expected-values splats), one camera sample each.
    pub bench: &'static str,
    pub scene: String,
    pub threads: usize,
    pub samples: u64,
    pub seconds: f64,
    pub samples_per_s: f64,
}

/// The scene `metro bench` times: the default motion-blur scene at its
/// default size.
pub fn bench_scene() -> (crate::render::Scene, String) {
    // The motion-blur experiment's default film (`experiments/image/setup.rs`).
    let (w, h) = (576, 384);
    (
        crate::render::Scene::default_motion_blur(w, h),
        format!("default_motion_blur {w}x{h}"),
    )
}

/// Camera samples/s over `threads` parallel jobs of `samples / threads` each.
pub fn bench_camera(samples: u64, threads: usize, seed: u64) -> CameraBench {
    let (scene, name) = bench_scene();
    let threads = threads.max(1);
    let per = samples / threads as u64;
    let start = Instant::now();
    let rates = run_parallel(threads, seed, |k, _| {
        crate::render::bench_samples(
            &scene,
            per as usize,
            crate::rng::derive_seed(seed, k as u64),
        )
    });
    let seconds = start.elapsed().as_secs_f64();
    assert!(rates.iter().all(|r| *r > 0.0));
    let done = per * threads as u64;
    CameraBench {
        bench: "camera_samples",
        scene: name,
        threads,
        samples: done,
        seconds,
        samples_per_s: done as f64 / seconds,
    }
}

/// Metropolis steps/s on the default scene: `threads` chains of the
/// motion-blur experiment's default mutations (10% new, ±8 px ±0.01 t).
pub fn bench_metropolis_image(samples: u64, threads: usize, seed: u64) -> CameraBench {
    use crate::image_mlt::{Local, Luminance, Shaded, Splat, Strategy, Traced, Uvt};
    use crate::render::{Film, Filter};
    let (scene, name) = bench_scene();
    let threads = threads.max(1);
    let per = samples / threads as u64;
    let strategy = Strategy::new(&scene, 0.1, Local::Fixed { du: 8.0, dt: 0.01 });
    let start = Instant::now();
    let totals = run_parallel(threads, seed, |_, rng| {
        let x0 = Shaded::trace(
            &scene,
            Uvt {
                u: scene.width() as f64 / 2.0,
                v: scene.height() as f64 / 2.0,
                t: 0.5,
            },
        );
        let traced = Traced {
            scene: &scene,
            m: strategy,
        };
        let mut splat = Splat {
            film: Film::new(scene.width(), scene.height(), Filter::Box),
        };
        let mut chain = Chain::new(&Luminance, traced, x0, rng).expect("finite radiance");
        chain.run(per, &mut splat).expect("finite radiance");
        splat.film.sum()[0]
    });
    let seconds = start.elapsed().as_secs_f64();
    assert!(totals.iter().all(|t| t.is_finite()));
    let done = per * threads as u64;
    CameraBench {
        bench: "metropolis_image",
        scene: name,
        threads,
        samples: done,
        seconds,
        samples_per_s: done as f64 / seconds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(threads: usize, rate: f64) -> BenchResult {
        BenchResult {
            mutations: 1000,
            threads,
            seconds: 1000.0 / rate,
            mutations_per_s: rate,
            cpu_seconds: None,
            mutations_per_cpu_s: None,
            rng_alone_steps_per_s: 0.0,
            recorder_alone_steps_per_s: 0.0,
        }
    }

    #[test]
    fn summary_takes_the_fastest_run_and_the_median() {
        let odd = [run(1, 3.0), run(1, 9.0), run(1, 5.0)];
        let s = BenchSummary::of(&odd).unwrap();
        assert_eq!((s.mutations_per_s, s.median_mutations_per_s), (9.0, 5.0));
        assert_eq!((s.best_of, s.threads), (3, 1));
        assert!((s.seconds - 1000.0 / 9.0).abs() < 1e-12);
        let even = [run(2, 4.0), run(2, 2.0)];
        assert_eq!(BenchSummary::of(&even).unwrap().median_mutations_per_s, 3.0);
        assert!(BenchSummary::of(&[]).is_none());
    }
}
