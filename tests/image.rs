//! Metropolis image sampling (slides 37–45): convergence to the stratified
//! reference, rejection of broken normalisations, determinism across thread
//! counts, the exponential mutation's radius density, and complete --quick
//! reports.

mod common;

use metro::engine::{Chain, Mutation, Recorder};
use metro::image_mlt::{
    ExpScale, Local, Luminance, MltSettings, Shaded, Splat, StartUp, Strategy, Traced, Uvt,
    render_metropolis,
};
use metro::render::{Film, Filter, Scene, render_stratified};
use metro::rng::stream;
use metro::stats::chi_square;

const FILTER: Filter = Filter::Tent { radius: 1.0 };

/// The expected-values splat with the current state's `1 − a` record
/// dropped: only proposals are splatted (a broken recorder).
struct ProposalsOnly {
    inner: Splat,
    first: bool,
}

impl Recorder<Shaded> for ProposalsOnly {
    fn record(&mut self, s: &Shaded, w: f64) {
        if self.first {
            self.first = false;
        } else {
            self.inner.record(s, w);
        }
    }
    fn end_step(&mut self, _: &Shaded) {
        self.first = true;
    }
}

/// Metropolis image of `scene` from the public pieces: `chains` chains of
/// `steps` each, start-up with `startup_spp`, film scaled by `b_factor · b̂ / N`.
fn mlt_image(
    scene: &Scene,
    chains: usize,
    steps: u64,
    b_factor: f64,
    proposals_only: bool,
) -> Film {
    let start = StartUp::stratified(scene, 4096, 11);
    let e = ExpScale::new(0.05, 16.0, 1e-3, 1.0).unwrap();
    let strategy = Strategy::new(scene, 0.1, Local::Exp(e));
    let mut total = Film::new(scene.width(), scene.height(), FILTER);
    for c in 0..chains {
        let mut rng = stream(12, c as u64);
        let x0 = start.draw(scene, &mut rng);
        let traced = Traced { scene, m: strategy };
        let mut chain = Chain::new(&Luminance, traced, x0, rng).unwrap();
        let splat = Splat {
            film: Film::new(scene.width(), scene.height(), FILTER),
        };
        let film = if proposals_only {
            let mut r = ProposalsOnly {
                inner: splat,
                first: true,
            };
            chain.run(steps, &mut r).unwrap();
            r.inner.film
        } else {
            let mut r = splat;
            chain.run(steps, &mut r).unwrap();
            r.film
        };
        total.add_film(&film);
    }
    total.scale(b_factor * start.b / (chains as u64 * steps) as f64);
    total
}

#[test]
fn metropolis_image_converges_to_stratified_reference_and_broken_ones_do_not() {
    let scene = Scene::tiny();
    let reference = render_stratified(&scene, 32768, FILTER, 5);
    let good = mlt_image(&scene, 64, 100_000, 1.0, false).relative_mse(&reference);
    let b2 = mlt_image(&scene, 64, 100_000, 2.0, false).relative_mse(&reference);
    let half = mlt_image(&scene, 64, 100_000, 0.5, false).relative_mse(&reference);
    let no_1ma = mlt_image(&scene, 64, 100_000, 1.0, true).relative_mse(&reference);
    println!("relative MSE: good {good}, b×2 {b2}, b×½ {half}, without 1−a {no_1ma}");
    let bound = 0.01;
    assert!(good < bound, "correct estimator: relative MSE {good}");
    for (name, e) in [("b×2", b2), ("b×½", half), ("without 1−a", no_1ma)] {
        assert!(e > 5.0 * bound, "{name} should fail the bound: {e}");
    }
}

#[test]
fn render_metropolis_is_deterministic_across_thread_counts() {
    let scene = Scene::default_motion_blur(32, 24);
    let strategy = Strategy::new(&scene, 0.1, Local::Fixed { du: 8.0, dt: 0.01 });
    let settings = MltSettings {
        chains: 5,
        startup_spp: 2,
        filter: FILTER,
    };
    let px = 32 * 24;
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                render_metropolis(&scene, &strategy, &settings, &[px * 4, px * 8], 3, |f| {
                    f.mean_luminance()
                })
                .unwrap()
            })
    };
    let (a, b) = (run(1), run(3));
    let bits = |f: &Film| {
        f.pixels()
            .iter()
            .flat_map(|p| p.map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a.film), bits(&b.film));
    assert_eq!(a.acceptance, b.acceptance);
    assert_eq!(a.points[0].1.to_bits(), b.points[0].1.to_bits());
    assert!(a.film.mean_luminance() > 0.0);
    assert_eq!(a.steps, 5 * ((px * 8 - 2 * px) / 5));
}

/// Radii |(du, dv)| of `n` exponential proposals from the film centre.
fn radii(e: ExpScale, n: usize) -> (Vec<f64>, Vec<f64>) {
    let scene = Scene::default_motion_blur(64, 48);
    let m = Strategy::new(&scene, 0.0, Local::Exp(e));
    let x = Uvt {
        u: 32.0,
        v: 24.0,
        t: 0.5,
    };
    let mut rng = stream(77, 0);
    (0..n)
        .map(|_| {
            let y = m.propose(&x, &mut rng).state;
            ((y.u - x.u).hypot(y.v - x.v), (y.t - x.t).abs())
        })
        .unzip()
}

/// Chi-square p-value of `ln r` being uniform on [ln rmin, ln rmax]
/// (density ∝ 1/r ⇔ ln r uniform), 50 bins.
fn log_uniform_p(r: &[f64], rmin: f64, rmax: f64) -> f64 {
    let bins = 50;
    let (a, b) = (rmin.ln(), rmax.ln());
    let mut counts = vec![0.0; bins];
    for &x in r {
        let k = (((x.ln() - a) / (b - a)) * bins as f64).floor() as usize;
        counts[k.min(bins - 1)] += 1.0;
    }
    chi_square(&counts, &vec![1.0 / bins as f64; bins]).p_value
}

#[test]
fn exponential_radius_has_density_one_over_r() {
    let (rmin, rmax) = (0.5, 80.0);
    let e = ExpScale::new(rmin, rmax, 0.001, 0.5).unwrap();
    let n = 200_000;
    let (r, dt) = radii(e, n);
    assert!(
        r.iter()
            .all(|&x| x >= rmin * (1.0 - 1e-12) && x <= rmax * (1.0 + 1e-12))
    );
    assert!(
        dt.iter()
            .all(|&x| (0.001 * (1.0 - 1e-12)..=0.5).contains(&x))
    );
    let p = log_uniform_p(&r, rmin, rmax);
    assert!(p > 1e-3, "1/r density rejected: p = {p}");
    let pt = log_uniform_p(&dt, 0.001, 0.5);
    assert!(pt > 1e-3, "1/|dt| density rejected: p = {pt}");
    // Mean (rmax − rmin)/ln(rmax/rmin) = 15.66; sd of r ≈ 19, so the mean of
    // 2e5 is within ±0.2 (5 sd).
    let mean = r.iter().sum::<f64>() / n as f64;
    let expect = (rmax - rmin) / (rmax / rmin).ln();
    assert!((e.mean_radius() - expect).abs() < 1e-12);
    assert!((mean - expect).abs() < 0.2, "mean {mean} vs {expect}");
    // A broken sampler (r uniform on [rmin, rmax]) fails the same test.
    let mut rng = stream(78, 0);
    let uniform_r: Vec<f64> = (0..n)
        .map(|_| rmin + (rmax - rmin) * metro::rng::uniform(&mut rng))
        .collect();
    let pu = log_uniform_p(&uniform_r, rmin, rmax);
    assert!(pu < 1e-10, "uniform radii should be rejected: p = {pu}");
}

#[test]
fn exponential_radius_edge_cases() {
    // rmin = rmax: a fixed radius.
    let (r, dt) = radii(ExpScale::new(3.0, 3.0, 0.02, 0.02).unwrap(), 1000);
    assert!(r.iter().all(|&x| (x - 3.0).abs() < 1e-12));
    assert!(dt.iter().all(|&x| (x - 0.02).abs() < 1e-15));
    // Ratio 1e12: finite, in range, log-uniform, right mean.
    let (rmin, rmax) = (1e-11, 10.0);
    let e = ExpScale::new(rmin, rmax, 1e-12, 1.0).unwrap();
    let (r, dt) = radii(e, 100_000);
    assert!(r.iter().all(|&x| x.is_finite() && x > 0.0));
    assert!(r.iter().all(|&x| x <= rmax * (1.0 + 1e-12)));
    assert!(dt.iter().all(|&x| x.is_finite() && x > 0.0 && x <= 1.0));
    assert!(log_uniform_p(&r, rmin, rmax) > 1e-3);
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    let expect = (rmax - rmin) / (rmax / rmin).ln();
    assert!((mean - expect).abs() < 0.05 * expect, "{mean} vs {expect}");
    // Clear errors.
    for (a, b) in [(0.0, 1.0), (-1.0, 1.0), (2.0, 1.0), (f64::NAN, 1.0)] {
        let err = ExpScale::new(a, b, 0.1, 0.1).unwrap_err();
        assert!(err.starts_with("rm"), "{err}");
    }
    assert!(
        ExpScale::new(1.0, 2.0, 0.5, 0.1)
            .unwrap_err()
            .contains("tmax")
    );
}

#[test]
fn bad_exponential_parameters_are_bad_input() {
    let all = metro_experiments::all();
    let e = all
        .iter()
        .find(|e| e.name == "exponential-mutation")
        .unwrap();
    for (k, v) in [("rmin", "0.0"), ("rmin", "100.0"), ("rmin", "-1.0")] {
        let t = metro::experiment::parse_set(&format!("{k}={v}")).unwrap();
        let err = (e.resolve)(true, &t).unwrap_err();
        assert_eq!(err.exit_code(), 2, "{err}");
        assert!(err.to_string().contains("rm"), "{err}");
    }
}

/// The shared `[setup]` table: set through dotted keys, checked with the
/// key named as the user typed it, unknown keys refused, in both experiments.
#[test]
fn image_setup_keys_are_set_and_checked() {
    let all = metro_experiments::all();
    for name in ["motion-blur", "exponential-mutation"] {
        let e = all.iter().find(|e| e.name == name).unwrap();
        let t = metro::experiment::parse_set("setup.spp=32").unwrap();
        let p = (e.resolve)(true, &t).unwrap();
        assert_eq!(p["setup"]["spp"], 32, "{name}");
        assert_eq!(p["setup"]["width"], 96, "{name}");
        for (set, key) in [
            ("setup.spp=1", "setup.spp"),
            ("setup.startup_spp=16", "setup.startup_spp"),
            ("setup.reference_spp=32", "setup.reference_spp"),
            ("setup.width=4", "setup.width"),
            ("setup.p_new=1.5", "setup.p_new"),
            ("setup.bright_threshold=inf", "setup.bright_threshold"),
            ("setup.exposure=0", "setup.exposure"),
            ("setup.per_decade=0", "setup.per_decade"),
            ("setup.spp=\"x\"", "setup.spp"),
            ("setup.bogus=1", "bogus"),
            ("spp=32", "spp"),
        ] {
            let t = metro::experiment::parse_set(set).unwrap();
            let err = (e.resolve)(true, &t).unwrap_err();
            assert_eq!(err.exit_code(), 2, "{name} {set}: {err}");
            assert!(err.to_string().contains(key), "{name} {set}: {err}");
        }
    }
}

#[test]
fn quick_runs_produce_complete_reports() {
    let dir = std::env::temp_dir().join(format!("metro-image-quick-{}", std::process::id()));
    let ctx = metro::experiment::Ctx {
        seed: 2003,
        quick: true,
        threads: 2,
    };
    for name in ["motion-blur", "exponential-mutation"] {
        let all = metro_experiments::all();
        let e = all.iter().find(|e| e.name == name).unwrap();
        let v = metro::runner::run_one(e, &toml::Table::new(), &ctx, &dir).unwrap();
        let folder = dir.join(name);
        let (readme, json, _) = common::read_report(&folder);
        assert_eq!(v["experiment"], name);
        assert!(json["claims"].as_array().unwrap().len() >= 5);
        assert!(
            json["series"]["rmse_vs_time:stratified"]
                .as_array()
                .unwrap()
                .len()
                >= 3
        );
        assert!(readme.contains("### Verdicts"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
