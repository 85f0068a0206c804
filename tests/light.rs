//! Light transport in primary sample space (slides 46–61): PSSMLT converges
//! to the path-traced reference and its broken variants do not, the small
//! step's size density, the large step alone as independent path tracing,
//! next-event estimation against plain path tracing, and determinism across
//! thread counts. Every statistical test also shows it rejects a broken
//! variant. The equal-time measurement of step 5 is `#[ignore]`d: run it
//! with `cargo test --release --test light -- --ignored --nocapture`.

mod tiny_light;

use std::time::Instant;

use metro::engine::{Chain, Mutation, Target};
use metro::light::pssmlt::{S1, S2};
use metro::light::*;
use metro::render::quad_scene::DEFAULT_GAP;
use metro::render::{Film, QuadScene};
use metro::rng::{stream, uniform};
use metro::stats::chi_square;
use metro::testing::ProposalsOnly;
use tiny_light::{BOUND, BROKEN, FILTER, reference};

/// A target that accepts every proposal: large steps treated as if they
/// were path-tracing samples that need no acceptance test (broken).
struct AcceptAll;

impl Target<PathSample> for AcceptAll {
    fn f(&self, _: &PathSample) -> f64 {
        1.0
    }
}

/// PSSMLT on `scene` from the public pieces: `chains` chains of `steps`
/// mutations with target `target`, each film recorded both correctly and
/// without the `1 − a` records; returns (b̂, correct film, proposals-only
/// film), both scaled by `b̂ / N`.
fn pssmlt_films<T: Target<PathSample> + Sync>(
    scene: &QuadScene,
    target: &T,
    mutation: Kelemen,
    chains: usize,
    steps: u64,
) -> (f64, Film, Film) {
    let space = CameraPaths {
        scene,
        lighting: Lighting::NextEvent,
    };
    let start = Bootstrap::new(&space, 20_000, 11);
    let blank = || Film::new(scene.width(), scene.height(), FILTER);
    let (mut good, mut no_1ma) = (blank(), blank());
    for c in 0..chains {
        let mut rng = stream(12, c as u64);
        let x0 = start.draw(&space, &mut rng);
        let traced = Traced {
            space: &space,
            m: mutation,
        };
        let mut chain = Chain::new(target, traced, x0, rng).unwrap();
        let mut rec = (
            Splat { film: blank() },
            ProposalsOnly::new(Splat { film: blank() }),
        );
        chain.run(steps, &mut rec).unwrap();
        good.add_film(&rec.0.film);
        no_1ma.add_film(&rec.1.inner.film);
    }
    let k = start.b / (chains as u64 * steps) as f64;
    good.scale(k);
    no_1ma.scale(k);
    (start.b, good, no_1ma)
}

fn scaled(film: &Film, k: f64) -> Film {
    let mut f = film.clone();
    f.scale(k);
    f
}

#[test]
fn pssmlt_converges_to_path_traced_reference_and_broken_ones_do_not() {
    let scene = QuadScene::tiny();
    let reference = reference();
    let (_, film, no_1ma) = pssmlt_films(&scene, &PathLuminance, Kelemen::default(), 16, 40_000);
    let good = film.relative_mse(reference);
    let b2 = scaled(&film, 2.0).relative_mse(reference);
    let half = scaled(&film, 0.5).relative_mse(reference);
    let no_1ma = no_1ma.relative_mse(reference);
    println!("relative MSE: good {good}, b̂×2 {b2}, b̂×½ {half}, without 1−a {no_1ma}");
    assert!(good < BOUND, "correct PSSMLT: relative MSE {good}");
    for (name, e) in [("b̂×2", b2), ("b̂×½", half), ("without 1−a", no_1ma)] {
        assert!(e > BROKEN, "{name} should fail the bound: {e}");
    }
}

#[test]
fn large_steps_alone_are_independent_path_tracing_and_accepting_all_is_not() {
    let scene = QuadScene::tiny();
    let reference = reference();
    let large = Kelemen::new(S1, S2, 1.0).unwrap();
    let (_, film, _) = pssmlt_films(&scene, &PathLuminance, large, 16, 40_000);
    let good = film.relative_mse(reference);
    let (_, all, _) = pssmlt_films(&scene, &AcceptAll, large, 4, 40_000);
    let all = all.relative_mse(reference);
    println!("relative MSE: large steps {good}, accept all {all}");
    assert!(good < BOUND, "large steps alone: relative MSE {good}");
    assert!(all > BROKEN, "accepting every large step: {all}");
}

#[test]
fn next_event_estimation_agrees_with_plain_path_tracing_and_double_counting_does_not() {
    let scene = QuadScene::tiny();
    let reference = reference();
    let plain = render_pt(&scene, Lighting::Emission, 4096, FILTER, 6).relative_mse(reference);
    let double = render_pt(&scene, Lighting::DoubleCounted, 256, FILTER, 7).relative_mse(reference);
    println!("relative MSE against NEE: plain {plain}, double counted {double}");
    assert!(plain < BOUND, "plain path tracing: {plain}");
    assert!(double > BROKEN, "double-counted direct light: {double}");
}

/// `|Δ|` and signs of `n` small steps of every coordinate of u = (½, …).
fn small_steps(m: &Kelemen, n: usize) -> (Vec<f64>, usize) {
    let u = vec![0.5; 20];
    let mut rng = stream(77, 0);
    let (mut sizes, mut positive) = (Vec::with_capacity(n), 0);
    while sizes.len() < n {
        let v = m.propose(&u, &mut rng).state;
        for (a, b) in u.iter().zip(&v) {
            sizes.push((b - a).abs());
            positive += (b > a) as usize;
        }
    }
    (sizes, positive)
}

/// Chi-square p-value of `ln |Δ|` being uniform on `[ln s1, ln s2]`
/// (density ∝ 1/|Δ| ⇔ ln |Δ| uniform), 40 bins.
fn log_uniform_p(sizes: &[f64], s1: f64, s2: f64) -> f64 {
    let bins = 40;
    let mut counts = vec![0.0; bins];
    for &d in sizes {
        let t = (d.ln() - s1.ln()) / (s2.ln() - s1.ln());
        counts[((t * bins as f64) as usize).min(bins - 1)] += 1.0;
    }
    chi_square(&counts, &vec![1.0 / bins as f64; bins]).p_value
}

#[test]
fn small_step_sizes_follow_the_one_over_r_law_and_uniform_sizes_do_not() {
    let m = Kelemen::new(S1, S2, 0.0).unwrap();
    let n = 200_000;
    let (sizes, positive) = small_steps(&m, n);
    assert!(
        sizes
            .iter()
            .all(|d| (S1 * (1.0 - 1e-12)..=S2 * (1.0 + 1e-12)).contains(d)),
        "sizes outside [s1, s2]"
    );
    let p = log_uniform_p(&sizes, S1, S2);
    // Either sign with probability ½: within 4 standard deviations.
    let sign = (positive as f64 - n as f64 / 2.0) / (n as f64 / 4.0).sqrt();
    // The broken variant: sizes uniform on [s1, s2].
    let mut rng = stream(78, 0);
    let uniform_sizes: Vec<f64> = (0..n).map(|_| S1 + (S2 - S1) * uniform(&mut rng)).collect();
    let p_uniform = log_uniform_p(&uniform_sizes, S1, S2);
    println!("chi-square p: exponential {p}, uniform sizes {p_uniform}; sign z {sign}");
    assert!(p > 1e-3, "exponential step sizes: p = {p}");
    assert!(sign.abs() < 4.0, "sign balance z = {sign}");
    assert!(
        p_uniform < 1e-6,
        "uniform step sizes should be rejected: p = {p_uniform}"
    );
}

#[test]
fn renders_are_deterministic_across_thread_counts() {
    let scene = QuadScene::tiny();
    let params = PssmltParams {
        chains: 5,
        bootstrap: 3000,
        ..PssmltParams::default()
    };
    let px = 192;
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let pt = pt_curve(&scene, Lighting::NextEvent, &[2, 5], FILTER, 3, |f| {
                    f.mean_luminance()
                });
                let mlt =
                    render_pssmlt(&scene, &params, &[3000 + px * 8, 3000 + px * 16], 3, |f| {
                        f.mean_luminance()
                    })
                    .unwrap();
                (pt, mlt)
            })
    };
    let ((pt1, mlt1), (pt2, mlt2)) = (run(1), run(2));
    let bits = |f: &Film| {
        f.pixels()
            .iter()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&pt1.film), bits(&pt2.film));
    assert_eq!(pt1.points[0].1.to_bits(), pt2.points[0].1.to_bits());
    assert_eq!(bits(&mlt1.film), bits(&mlt2.film));
    assert_eq!(mlt1.b.to_bits(), mlt2.b.to_bits());
    assert_eq!(mlt1.acceptance, mlt2.acceptance);
    assert_eq!(mlt1.points[0].1.to_bits(), mlt2.points[0].1.to_bits());
    assert!(mlt1.film.mean_luminance() > 0.0 && pt1.film.mean_luminance() > 0.0);
    assert_eq!(mlt1.steps, 5 * ((px * 16) / 5));
    // A one-checkpoint curve is the plain render; a different seed differs.
    let single = render_pt(&scene, Lighting::NextEvent, 5, FILTER, 3);
    let curve = pt_curve(&scene, Lighting::NextEvent, &[5], FILTER, 3, |_| ());
    assert_eq!(bits(&single), bits(&curve.film));
    assert_ne!(single, render_pt(&scene, Lighting::NextEvent, 5, FILTER, 4));
}

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Mean and 95% half-width (normal approximation).
fn mean_ci(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, 1.96 * (var / n).sqrt())
}

/// Errors of an image against the reference: relative MSE `Σ ΔY² / Σ Y²` of
/// the whole image and of the camera-room pixels, and the mean per-pixel
/// relative squared error `ΔY² / (Y² + ε²)` over the camera-room pixels
/// (`ε` = a tenth of their mean), which weights the dim room as much as the
/// bright streak.
#[derive(Clone, Copy)]
struct Errors {
    whole: f64,
    room: f64,
    pixel: f64,
}

impl Errors {
    fn of(f: &Film, reference: &Film, room: &[bool]) -> Errors {
        let (y, yr) = (f.luminance_image(), reference.luminance_image());
        let n = room.iter().filter(|&&b| b).count() as f64;
        let mean = yr
            .iter()
            .zip(room)
            .filter(|p| *p.1)
            .map(|p| p.0)
            .sum::<f64>()
            / n;
        let eps2 = (0.1 * mean).powi(2);
        let pixel = y
            .iter()
            .zip(&yr)
            .zip(room)
            .filter(|p| *p.1)
            .map(|((a, b), _)| (a - b).powi(2) / (b * b + eps2))
            .sum::<f64>()
            / n;
        Errors {
            whole: f.relative_mse(reference),
            room: f.relative_mse_masked(reference, room),
            pixel,
        }
    }
    fn get(&self, m: usize) -> f64 {
        [self.whole, self.room, self.pixel][m]
    }
}

const METRICS: [&str; 3] = ["whole", "room", "pixel"];

/// Per checkpoint: samples (PT) or mutations (PSSMLT) per pixel, and over
/// the replicates the run's seconds and errors.
struct Curve {
    per_pixel: Vec<f64>,
    seconds: Vec<Vec<f64>>,
    errors: Vec<Vec<Errors>>,
    /// Camera samples (PT) or mutations (PSSMLT) per second, per replicate.
    rates: Vec<f64>,
}

impl Curve {
    fn new(per_pixel: Vec<f64>) -> Curve {
        let n = per_pixel.len();
        Curve {
            per_pixel,
            seconds: vec![Vec::new(); n],
            errors: vec![Vec::new(); n],
            rates: Vec::new(),
        }
    }
    fn push(&mut self, points: &[(metro::curve::ErrorPoint, Errors)]) {
        for (i, (p, e)) in points.iter().enumerate() {
            self.seconds[i].push(p.seconds.0);
            self.errors[i].push(*e);
        }
    }
    fn error(&self, i: usize, m: usize) -> (f64, f64) {
        mean_ci(&self.errors[i].iter().map(|e| e.get(m)).collect::<Vec<_>>())
    }
    fn seconds(&self, i: usize) -> f64 {
        mean_ci(&self.seconds[i]).0
    }
    fn last(&self) -> usize {
        self.per_pixel.len() - 1
    }
    fn print(&self, name: &str, unit: &str, own: Errors) {
        for i in 0..self.per_pixel.len() {
            let mut line = format!(
                "  {name:6} {:7.1} {unit}, t {:6.3} s |",
                self.per_pixel[i],
                self.seconds(i)
            );
            for (m, label) in METRICS.iter().enumerate() {
                let (e, ci) = self.error(i, m);
                // MSE·t and MSE·(work per pixel), the reference's own
                // error subtracted: 1/efficiency per second and per sample.
                let c = e - own.get(m);
                line += &format!(
                    " {label} {e:.3e} ±{ci:.0e} (·t {:.2e}, ·n {:.2e}) |",
                    c * self.seconds(i),
                    c * self.per_pixel[i]
                );
            }
            println!("{line}");
        }
    }
}

/// Step 5 of issue 15: throughput of path tracing (camera samples/s) and
/// PSSMLT (mutations/s) on the rayon pool, and relative MSE of each at
/// equal wall-clock time against a long path-traced reference, on `door`
/// and `door_lit_inside`. Errors are over the whole image (dominated by the few
/// pixels that see the lit next room through the gap) and over the
/// camera-room pixels; efficiency is 1/(MSE·t) with the reference's own
/// MSE (from its two independent halves) subtracted. Sizes from the
/// environment: `W` (film width, height 3/4 of it), `T` (seconds per run),
/// `REPS`, `TREF` (reference seconds), `GAP`, `SCENES` (comma-separated),
/// `S2`, `PLARGE`, `CHAINS`, `SAVE` (write PNGs to /tmp); or fixed work:
/// `SPP` (PT), `MUT` (PSSMLT mutations per pixel), `REFSPP`.
#[test]
#[ignore]
fn measure_equal_time() {
    let w: usize = env("W", 256);
    let h = w * 3 / 4;
    let t_run: f64 = env("T", 1.0);
    let reps: usize = env("REPS", 8);
    let t_ref: f64 = env("TREF", 15.0);
    let gap: f64 = env("GAP", DEFAULT_GAP);
    let scenes: String = env("SCENES", "door,door_lit_inside".to_string());
    let params = PssmltParams {
        s2: env("S2", S2),
        p_large: env("PLARGE", metro::light::pssmlt::P_LARGE),
        chains: env("CHAINS", metro::light::pssmlt::CHAINS),
        ..PssmltParams::default()
    };
    let px = (w * h) as u64;
    println!(
        "film {w}×{h}, {t_run} s per run, {reps} replicates, reference {t_ref} s, gap {gap}, s2 {}, p_large {}, chains {}, {} threads",
        params.s2,
        params.p_large,
        params.chains,
        rayon::current_num_threads()
    );
    for name in scenes.split(',') {
        let scene = QuadScene::by_name(name, w, h, gap).unwrap();
        let clock = Instant::now();
        // Calibration: the path-tracing rate from 2 spp, PSSMLT's from a
        // short run.
        let c = Instant::now();
        render_pt(&scene, Lighting::NextEvent, 2, FILTER, 999);
        let pt_rate = (2 * px) as f64 / c.elapsed().as_secs_f64();
        let boot = params.bootstrap as u64;
        let cal = render_pssmlt(
            &scene,
            &params,
            &[boot + 2 * px, boot + 6 * px],
            998,
            |_| (),
        )
        .unwrap();
        let (p0, p1) = (cal.points[0].0, cal.points[1].0);
        let mlt_rate = (p1.steps - p0.steps) as f64 / (p1.seconds.0 - p0.seconds.0);
        // Pixels whose centre sees the camera room (x ≤ 1), not the lit
        // next room through the gap.
        let room: Vec<bool> = (0..h)
            .flat_map(|k| (0..w).map(move |i| (i, k)))
            .map(|(i, k)| {
                let ray = scene.camera.ray(i as f64 + 0.5, k as f64 + 0.5);
                metro::render::geometry::closest_hit(&scene.quads, &ray, 1e-9, f64::INFINITY)
                    .is_none_or(|(_, t)| ray.at(t).x <= 1.0 + 1e-9)
            })
            .collect();
        // The reference: two independent halves, whose difference measures
        // the reference's own error, E|h1 − h2|² = 4·E|ref − I|².
        let half_spp: usize = env(
            "REFSPP",
            ((t_ref * pt_rate / px as f64).round() as usize).max(2),
        ) / 2;
        let c = Instant::now();
        let h1 = render_pt(&scene, Lighting::NextEvent, half_spp, FILTER, 1);
        let h2 = render_pt(&scene, Lighting::NextEvent, half_spp, FILTER, 2);
        let ref_seconds = c.elapsed().as_secs_f64();
        let mut reference = h1.clone();
        reference.add_film(&h2);
        reference.scale(0.5);
        // E|h1 − h2|² = 4·E|ref − I|² for each metric (the per-pixel one
        // approximately: its denominator is the reference's).
        let half_diff = Errors::of(&h1, &h2, &room);
        let own = Errors {
            whole: half_diff.whole / 4.0,
            room: half_diff.room / 4.0,
            pixel: half_diff.pixel / 4.0,
        };
        let share = |mask: &dyn Fn(usize) -> bool| {
            let mut ys: Vec<f64> = reference
                .luminance_image()
                .into_iter()
                .enumerate()
                .filter(|&(j, _)| mask(j))
                .map(|(_, y)| y * y)
                .collect();
            ys.sort_by(f64::total_cmp);
            let top: f64 = ys[ys.len() * 99 / 100..].iter().sum();
            100.0 * top / ys.iter().sum::<f64>()
        };
        println!(
            "\n{name}: mean Y {:.4e}; room pixels {} of {px}; the brightest 1% of pixels hold {:.1}% of ΣY² (of the room's: {:.1}%)",
            reference.mean_luminance(),
            room.iter().filter(|&&b| b).count(),
            share(&|_| true),
            share(&|j| room[j])
        );
        println!(
            "  calibration: PT {pt_rate:.3e} samples/s, PSSMLT {mlt_rate:.3e} mutations/s; reference {} spp in {ref_seconds:.1} s, own relMSE whole {:.2e}, room {:.2e}, pixel {:.2e}",
            2 * half_spp,
            own.whole,
            own.room,
            own.pixel
        );
        let errors = |f: &Film| Errors::of(f, &reference, &room);
        let spp: usize = env(
            "SPP",
            ((t_run * pt_rate / px as f64).round() as usize).max(1),
        );
        let spps: Vec<usize> = [spp / 8, spp / 4, spp / 2, spp]
            .into_iter()
            .filter(|&s| s > 0)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let mutations: u64 = env::<u64>("MUT", 0) * px;
        let mutations = if mutations > 0 {
            mutations
        } else {
            (t_run * mlt_rate) as u64
        };
        let marks: Vec<u64> = [8, 4, 2, 1].iter().map(|d| boot + mutations / d).collect();
        let mut pt = Curve::new(spps.iter().map(|&s| s as f64).collect());
        let mut mlt = Curve::new(
            marks
                .iter()
                .map(|&m| (m - boot) as f64 / px as f64)
                .collect(),
        );
        let (mut acc, mut bs) = ((Vec::new(), Vec::new()), Vec::new());
        for r in 0..reps as u64 {
            let run = pt_curve(&scene, Lighting::NextEvent, &spps, FILTER, 100 + r, errors);
            pt.push(&run.points);
            let last = run.points.last().unwrap().0;
            pt.rates.push(last.steps as f64 / last.seconds.0);
            if r == 0 && std::env::var("SAVE").is_ok() {
                let e = 0.18 / reference.mean_luminance();
                reference
                    .save_png(format!("/tmp/light/{name}-ref.png"), e)
                    .unwrap();
                run.film
                    .save_png(format!("/tmp/light/{name}-pt.png"), e)
                    .unwrap();
            }
            let run = render_pssmlt(&scene, &params, &marks, 200 + r, errors).unwrap();
            mlt.push(&run.points);
            let (first, last) = (run.points[0].0, run.points.last().unwrap().0);
            mlt.rates
                .push((last.steps - first.steps) as f64 / (last.seconds.0 - first.seconds.0));
            acc.0.push(run.acceptance.rate_of(0));
            acc.1.push(run.acceptance.rate_of(1));
            bs.push(run.b / px as f64);
            if r == 0 && std::env::var("SAVE").is_ok() {
                let e = 0.18 / reference.mean_luminance();
                run.film
                    .save_png(format!("/tmp/light/{name}-mlt.png"), e)
                    .unwrap();
            }
        }
        let ((pr, pr_ci), (mr, mr_ci)) = (mean_ci(&pt.rates), mean_ci(&mlt.rates));
        println!(
            "  throughput: PT {pr:.3e} ± {pr_ci:.0e} samples/s, PSSMLT {mr:.3e} ± {mr_ci:.0e} mutations/s (ratio {:.2})",
            mr / pr
        );
        let (bm, bci) = mean_ci(&bs);
        println!(
            "  b̂/px {bm:.4e} ± {bci:.0e} (reference mean Y {:.4e}); acceptance large {:.4}, small {:.3}",
            reference.mean_luminance(),
            mean_ci(&acc.0).0,
            mean_ci(&acc.1).0
        );
        pt.print("PT", "spp", own);
        mlt.print("PSSMLT", "mut/px", own);
        let (lp, lm) = (pt.last(), mlt.last());
        let mut line = "  PSSMLT / PT efficiency at the last checkpoints:".to_string();
        for (m, label) in METRICS.iter().enumerate() {
            let (ep, em) = (
                pt.error(lp, m).0 - own.get(m),
                mlt.error(lm, m).0 - own.get(m),
            );
            let time = (ep * pt.seconds(lp)) / (em * mlt.seconds(lm));
            let work = (ep * pt.per_pixel[lp]) / (em * mlt.per_pixel[lm]);
            line += &format!(" {label}: per second {time:.3}, per sample {work:.3};");
        }
        println!("{line} scene total {:.1} s", clock.elapsed().as_secs_f64());
    }
}

/// Throughput of path tracing (camera samples/s) and PSSMLT (mutations/s,
/// bootstrap excluded) on pools of 1 and 2 threads, alternating the two
/// methods `REPS` times (this machine is shared: a single timing can be a
/// quarter off). Sizes: `W` (height 3/4 of it), `SPP` per timing, `GAP`.
#[test]
#[ignore]
fn measure_throughput() {
    let w: usize = env("W", 256);
    let h = w * 3 / 4;
    let spp: usize = env("SPP", 8);
    let reps: usize = env("REPS", 3);
    let gap: f64 = env("GAP", DEFAULT_GAP);
    let px = (w * h) as u64;
    for name in ["door", "door_lit_inside"] {
        let scene = QuadScene::by_name(name, w, h, gap).unwrap();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (mut pt, mut mlt) = (Vec::new(), Vec::new());
            pool.install(|| {
                let params = PssmltParams::default();
                let boot = params.bootstrap as u64;
                for r in 0..reps as u64 {
                    let c = Instant::now();
                    render_pt(&scene, Lighting::NextEvent, spp, FILTER, r);
                    pt.push((spp as u64 * px) as f64 / c.elapsed().as_secs_f64());
                    let run =
                        render_pssmlt(&scene, &params, &[boot, boot + spp as u64 * px], r, |_| ())
                            .unwrap();
                    let (a, b) = (run.points[0].0, run.points[1].0);
                    mlt.push((b.steps - a.steps) as f64 / (b.seconds.0 - a.seconds.0));
                }
            });
            let median = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let (p, m) = (median(&mut pt), median(&mut mlt));
            println!(
                "{name} {w}×{h}, {threads} thread(s): PT {p:.3e} samples/s, PSSMLT {m:.3e} mutations/s (ratio {:.2}); all PT {pt:.2?}, all PSSMLT {mlt:.2?}",
                m / p
            );
        }
    }
}

/// Synthetic renders of a 200-pixel image: run `r` is `μ_j + s_r σ_j z_rj`
/// with a log-normal scale `s_r` per run (σ 0.5), so, as with real renders,
/// some runs are much noisier than others. The true MSE (over pixels, unit
/// weights) is `E s² Σ σ_j² = e^(2·0.25) Σ σ_j²`.
fn synthetic_runs(n: usize, sigma: f64, rng: &mut metro::rng::Generator) -> Vec<Vec<Vec<f64>>> {
    let normal = |rng: &mut metro::rng::Generator| {
        // Box–Muller.
        let (a, b) = (uniform(rng).max(1e-300), uniform(rng));
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    };
    (0..n)
        .map(|_| {
            let s = (0.5 * normal(rng)).exp();
            vec![
                (0..200)
                    .map(|j| 1.0 + (j % 7) as f64 * 0.1 + s * sigma * normal(rng))
                    .collect(),
            ]
        })
        .collect()
}

/// The efficiency interval of [`metro::light::spread`] (the delete-one
/// jackknife of the U-statistic) covers the true ratio about 95% of the
/// time at the light experiment's 4 runs per method; the broken twin, a
/// jackknife over each run's share of the pairs as if the shares were
/// independent, covers far less (its interval is about 3× too narrow).
#[test]
fn the_spread_interval_covers_and_the_per_run_shortcut_does_not() {
    use metro::light::spread::efficiency_ratio_at_checkpoint;
    let (n, trials) = (4, 400);
    let (sa, sb) = (0.3, 0.5);
    // Equal times, so the efficiency ratio of a over b is MSE_b / MSE_a.
    let truth = (sb * sb) / (sa * sa);
    let w = vec![1.0; 200];
    let mut rng = stream(77, 0);
    let (mut good, mut naive) = (0, 0);
    for _ in 0..trials {
        let a = synthetic_runs(n, sa, &mut rng);
        let b = synthetic_runs(n, sb, &mut rng);
        let spread = |runs: &[Vec<Vec<f64>>]| {
            metro::light::Spread::new(runs, &w, vec![1], vec![vec![metro::curve::Seconds(1.0)]; n])
        };
        let (ua, ub) = (spread(&a), spread(&b));
        let e = efficiency_ratio_at_checkpoint(&ua, 0, &ub, 0, 0.95);
        good += (e.lo <= truth && truth <= e.hi) as usize;
        // Each run's share of the pairs it is in: their mean is Û.
        let shares = |u: &metro::light::Spread| -> Vec<f64> {
            (0..n)
                .map(|r| {
                    (0..n)
                        .filter(|&s| s != r)
                        .map(|s| u.d[0][r * n + s])
                        .sum::<f64>()
                        / (2.0 * (n - 1) as f64)
                })
                .collect()
        };
        let x = metro::stats::interval::ratio_of_means(&shares(&ub), &shares(&ua));
        naive += (x.lo <= truth && truth <= x.hi) as usize;
    }
    let (good, naive) = (good as f64 / trials as f64, naive as f64 / trials as f64);
    eprintln!("coverage at n = {n}: U-statistic jackknife {good}, per-run shortcut {naive}");
    assert!(
        (0.9..=0.995).contains(&good),
        "U-statistic jackknife covers {good}"
    );
    assert!(naive < 0.85, "the per-run shortcut covers {naive}");
}

/// The step constants live with the mutation: `mutation.rs` does not use
/// `pssmlt.rs`, which uses it (no module cycle).
#[test]
fn the_mutation_does_not_depend_on_the_sampler() {
    let mutation = include_str!("../src/light/mutation.rs");
    assert!(!mutation.contains("pssmlt::"), "mutation.rs uses pssmlt.rs");
    assert!(include_str!("../src/light/pssmlt.rs").contains("use super::mutation::"));
}
