//! Metropolis image sampling (slides 37–45): convergence to the stratified
//! reference, rejection of broken normalisations, determinism across thread
//! counts, the exponential mutation's radius density, the motion-following
//! perturbation's density and stationarity, the travel measurement, and
//! complete --quick reports.

mod common;

use metro::engine::{Chain, Kinds, Mutation, Proposal, Recorder};
use metro::image_mlt::{
    ExpScale, Follow, Local, Luminance, Mechanism, MltSettings, MotionField, Shaded, Splat,
    StartUp, Strategy, Traced, Uvt, render_metropolis,
};
use metro::render::{Film, Filter, Scene, render_stratified};
use metro::rng::stream;
use metro::rng::{Generator, uniform};
use metro::stats::chi_square;
use metro::testing::ProposalsOnly;

const FILTER: Filter = Filter::Tent { radius: 1.0 };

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
            let mut r = ProposalsOnly::new(splat);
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
            .flat_map(|p| p.to_array().map(f64::to_bits))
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
        let t = metro::params::parse_set(&format!("{k}={v}")).unwrap();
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
        let t = metro::params::parse_set("setup.spp=12").unwrap();
        let p = (e.resolve)(true, &t).unwrap();
        assert_eq!(p["setup"]["spp"].as_integer(), Some(12), "{name}");
        assert_eq!(p["setup"]["width"].as_integer(), Some(144), "{name}");
        for (set, key) in [
            ("setup.spp=1", "setup.spp"),
            ("setup.startup_spp=16", "startup_spp"),
            ("setup.reference_spp=32", "reference_spp"),
            ("setup.reference_spp=257", "reference_spp"),
            ("setup.width=4", "setup.width"),
            ("setup.seeds=1", "setup.seeds"),
            ("setup.p_new=1.5", "setup.p_new"),
            ("setup.bright_threshold=inf", "setup.bright_threshold"),
            ("setup.exposure=0", "setup.exposure"),
            ("setup.per_decade=0", "setup.per_decade"),
            ("setup.spp=\"x\"", "setup.spp"),
            ("setup.bogus=1", "bogus"),
            ("spp=32", "setup.spp"),
        ] {
            let t = metro::params::parse_set(set).unwrap();
            let err = (e.resolve)(true, &t).unwrap_err();
            assert_eq!(err.exit_code(), 2, "{name} {set}: {err}");
            assert!(err.to_string().contains(key), "{name} {set}: {err}");
        }
    }
}

/// The film keeps the scene's 3:2 framing when one side is set (the other
/// follows), at both sizes, in both experiments; both sides set are kept as
/// given.
#[test]
fn one_film_side_set_keeps_the_framing() {
    let all = metro_experiments::all();
    for name in ["motion-blur", "exponential-mutation"] {
        let e = all.iter().find(|e| e.name == name).unwrap();
        for quick in [false, true] {
            let film = |sets: &[&str]| {
                let mut t = toml::Table::new();
                for set in sets {
                    metro::params::merge(&mut t, &metro::params::parse_set(set).unwrap());
                }
                let p = (e.resolve)(quick, &t).unwrap();
                let side = |k: &str| p["setup"][k].as_integer().unwrap();
                (side("width"), side("height"))
            };
            assert_eq!(film(&["setup.width=384"]), (384, 256), "{name} {quick}");
            assert_eq!(film(&["setup.width=100"]), (100, 66), "{name} {quick}");
            assert_eq!(film(&["setup.height=200"]), (300, 200), "{name} {quick}");
            assert_eq!(
                film(&["setup.width=384", "setup.height=384"]),
                (384, 384),
                "{name} {quick}"
            );
        }
        // A side that breaks its own range is named, not its follower.
        for (set, named) in [
            ("setup.width=4", "setup.width"),
            ("setup.height=5000", "setup.height"),
            ("setup.height=3000", "setup.height"),
        ] {
            let t = metro::params::parse_set(set).unwrap();
            let err = (e.resolve)(true, &t).unwrap_err().to_string();
            assert!(err.contains(named), "{name} {set}: {err}");
        }
    }
}

/// Both sides set off 3:2: one line on stderr before the run says how the
/// view changes, also on a dry run (which prints both sides as kept);
/// `metro report` reads the saved sides and says nothing.
#[test]
fn a_film_off_its_framing_is_said_once() {
    let metro = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(args)
            .output()
            .expect("metro runs")
    };
    let stderr = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).into_owned();
    let warned = |err: &str| err.lines().filter(|l| l.contains("3:2")).count();
    let sets = ["--set", "setup.width=48", "--set", "setup.height=48"];
    let mut dry = vec!["run", "motion-blur", "--quick", "--dry-run"];
    dry.extend(sets);
    let out = metro(&dry);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert_eq!(warned(&err), 1, "{err}");
    assert!(
        err.contains(
            "metro: motion-blur: setup.width × setup.height = 48×48 is not the scene's 3:2 framing"
        ) && err.contains("cropped at the left and right"),
        "{err}"
    );
    let v: toml::Table = toml::from_str(&String::from_utf8_lossy(&out.stdout)).unwrap();
    assert_eq!(v["motion-blur"]["setup"]["height"].as_integer(), Some(48));
    // 3:2 given in full is no news.
    let out = metro(&[
        "run",
        "exponential-mutation",
        "--quick",
        "--dry-run",
        "--set",
        "setup.width=300",
        "--set",
        "setup.height=200",
    ]);
    assert!(out.status.success());
    assert_eq!(warned(&stderr(&out)), 0, "{}", stderr(&out));

    let dir = std::env::temp_dir().join(format!("metro-image-framing-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let mut run = vec!["run", "motion-blur", "--quick", "--out", d];
    run.extend(sets);
    let out = metro(&run);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(warned(&stderr(&out)), 1, "{}", stderr(&out));
    let out = metro(&["report", "motion-blur", "--from", d]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(warned(&stderr(&out)), 0, "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A target that is 1 on Ω and 0 outside: every correct chain keeps the
/// uniform distribution on Ω.
fn flat(scene: &Scene) -> impl Fn(&Uvt) -> f64 + Copy {
    let (w, h) = (scene.width() as f64, scene.height() as f64);
    move |x: &Uvt| {
        let inside =
            (0.0..=w).contains(&x.u) && (0.0..=h).contains(&x.v) && (0.0..=1.0).contains(&x.t);
        inside as u8 as f64
    }
}

/// The motion-following perturbation with its transition density ignored
/// (claimed symmetric): the broken variant.
#[derive(Clone)]
struct AssumedSymmetric(Follow);

impl Mutation<Uvt> for AssumedSymmetric {
    fn is_symmetric(&self) -> bool {
        true
    }
    fn propose(&self, x: &Uvt, rng: &mut Generator) -> Proposal<Uvt> {
        self.0.propose(x, rng)
    }
    /// Right, but never asked: the false `is_symmetric` is the defect.
    fn ln_density(&self, x: &Uvt, y: &Uvt) -> f64 {
        self.0.ln_density(x, y)
    }
    fn kinds(&self) -> Kinds {
        self.0.kinds()
    }
}

/// Fraction of `chains` independent chains, each started uniformly on Ω and
/// run `steps` steps on the flat target, that end on a moving object's image.
fn fraction_on_movers<M: Mutation<Uvt> + Clone>(
    scene: &Scene,
    m: &M,
    chains: usize,
    steps: u64,
) -> f64 {
    let field = MotionField::of(scene);
    let f = flat(scene);
    let (w, h) = (scene.width() as f64, scene.height() as f64);
    let mut on = 0;
    for c in 0..chains {
        let mut rng = stream(31, c as u64);
        let x0 = Uvt {
            u: w * uniform(&mut rng),
            v: h * uniform(&mut rng),
            t: uniform(&mut rng),
        };
        let mut chain = Chain::new(&f, m.clone(), x0, rng).unwrap();
        chain.run(steps, &mut ()).unwrap();
        on += field.mover_at(&chain.x).is_some() as usize;
    }
    on as f64 / chains as f64
}

/// The velocity v(x) changes where a move enters or leaves a ball's image,
/// so the mutation is not symmetric; with its density in the acceptance the
/// chain keeps the uniform distribution (the share of Ω on the balls'
/// images), and claimed symmetric it does not.
#[test]
fn motion_following_keeps_the_target_only_with_its_density() {
    let scene = Scene::default_motion_blur(96, 64);
    let field = MotionField::of(&scene);
    let mut rng = stream(30, 0);
    let n = 2_000_000;
    let volume = (0..n)
        .filter(|_| {
            let x = Uvt {
                u: 96.0 * uniform(&mut rng),
                v: 64.0 * uniform(&mut rng),
                t: uniform(&mut rng),
            };
            field.mover_at(&x).is_some()
        })
        .count() as f64
        / n as f64;
    let follow = Follow::new(&scene, 0.0, 1.0, 0.05);
    assert!(!follow.is_symmetric());
    let chains = 40_000;
    let se = (volume * (1.0 - volume) / chains as f64).sqrt();
    let good = fraction_on_movers(&scene, &follow, chains, 200);
    let broken = fraction_on_movers(&scene, &AssumedSymmetric(follow.clone()), chains, 200);
    let z = |p: f64| (p - volume) / se;
    println!(
        "share of Ω on the balls {volume:.5}; correct {good:.5} (z {:.1}), assumed symmetric {broken:.5} (z {:.1})",
        z(good),
        z(broken)
    );
    assert!(
        z(good).abs() < 4.0,
        "correct chain off the uniform share: z = {}",
        z(good)
    );
    assert!(
        z(broken).abs() > 8.0,
        "the broken chain should be caught: z = {}",
        z(broken)
    );
}

/// Proposals lie where the density says they may, ε = Δ(u, v) − v(x)Δt is
/// uniform in its box, and the density integrates to 1; a box that ignores
/// the velocity breaks the first check.
#[test]
fn motion_following_proposals_match_their_density() {
    let scene = Scene::default_motion_blur(192, 128);
    let field = MotionField::of(&scene);
    let (du, dt) = (3.0, 0.2);
    let follow = Follow::new(&scene, 0.0, du, dt);
    let mover = &field.movers[0];
    let (cu, cv, _, _) = mover.at(0.5);
    let x = Uvt {
        u: cu,
        v: cv,
        t: 0.5,
    };
    let (vu, vv) = field.velocity(&x);
    assert!(vu.hypot(vv) > 50.0, "the fast ball moves: v = ({vu}, {vv})");
    let mut rng = stream(40, 0);
    let bins = 20;
    let mut counts = vec![0.0; bins];
    let n = 100_000;
    for _ in 0..n {
        let y = follow.propose(&x, &mut rng).state;
        assert!(
            follow.local_density(&x, &y) > 0.0,
            "{y:?} outside its own support"
        );
        let e = (y.u - x.u - vu * (y.t - x.t)) / du;
        counts[(((e + 1.0) / 2.0 * bins as f64) as usize).min(bins - 1)] += 1.0;
    }
    let p = chi_square(&counts, &vec![1.0 / bins as f64; bins]).p_value;
    assert!(p > 1e-3, "ε not uniform: p = {p}");
    // ∫ T(x → y) dy = 1, by uniform points of a box around the support.
    let (hu, hv) = (vu.abs() * dt + du, vv.abs() * dt + du);
    let vol = (2.0 * hu) * (2.0 * hv) * (2.0 * dt);
    let m = 400_000;
    let integral = (0..m)
        .map(|_| {
            let y = Uvt {
                u: x.u + hu * (2.0 * uniform(&mut rng) - 1.0),
                v: x.v + hv * (2.0 * uniform(&mut rng) - 1.0),
                t: x.t + dt * (2.0 * uniform(&mut rng) - 1.0),
            };
            follow.local_density(&x, &y)
        })
        .sum::<f64>()
        * vol
        / m as f64;
    assert!((integral - 1.0).abs() < 0.05, "∫T = {integral}");
    // Slide 41's box with the same sizes ignores v: its proposals are mostly
    // outside the motion-following density's support.
    let plain = Strategy::new(&scene, 0.0, Local::Fixed { du, dt });
    let outside = (0..10_000)
        .filter(|_| follow.local_density(&x, &plain.propose(&x, &mut rng).state) == 0.0)
        .count();
    assert!(
        outside > 5_000,
        "only {outside} of 10000 box proposals outside"
    );
}

/// Travel along a streak: a window that starts and ends on the same ball
/// counts the change of the position along its streak; one that ends
/// elsewhere does not.
#[test]
fn travel_is_measured_along_the_streak() {
    let scene = Scene::default_motion_blur(192, 128);
    let field = MotionField::of(&scene);
    let m = &field.movers[0];
    let (su, sv) = m.streak();
    let length = su.hypot(sv);
    let on = |t: f64| {
        let (u, v, _, _) = m.at(t);
        let l = scene.radiance(u, v, t);
        Shaded {
            x: Uvt { u, v, t },
            l,
        }
    };
    let lag = 10;
    let mut rec = Mechanism::new(&scene, &field, (1.0, 0.001), lag, stream(1, 0));
    // Window 1: t = 0.2 → 0.7 on ball 0 (half a streak). Window 2: ends off
    // every ball (not counted).
    let off = Shaded {
        x: Uvt {
            u: 1.0,
            v: 127.0,
            t: 0.5,
        },
        l: scene.radiance(1.0, 127.0, 0.5),
    };
    for step in 0..=(2 * lag) {
        let s = match step {
            s if s < lag => on(0.2),
            s if s < 2 * lag => on(0.7),
            _ => off,
        };
        rec.end_step(&s);
    }
    let summary = rec.summary();
    assert_eq!(summary.windows, 1);
    assert_eq!(summary.windows_started, 2);
    assert!(
        (summary.travel_frac2 - 0.25).abs() < 1e-9,
        "{}",
        summary.travel_frac2
    );
    assert!((summary.travel_px2.sqrt() - 0.5 * length).abs() < 1e-6 * length);
    assert!(summary.on_mover as u64 == 2 * lag);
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
        let rendered = metro::runner::run_one(e, &toml::Table::new(), &ctx, &dir).unwrap();
        let folder = dir.join(name);
        let (readme, json, shown) = common::read_report(&folder);
        assert_eq!(json["experiment"], name);
        assert!(rendered.claims.len() >= 5);
        assert!(json["claims"].as_array().unwrap().len() >= 5);
        for c in json["claims"].as_array().unwrap() {
            assert!(c["replicates"].as_u64().unwrap() >= 3, "{c}");
            assert!(
                c.get("ci").is_some(),
                "every claim carries its interval: {c}"
            );
        }
        assert!(
            json["series"]["rmse_vs_time:stratified"]
                .as_array()
                .unwrap()
                .len()
                >= 3
        );
        assert!(readme.contains("### Verdicts"));
        assert!(shown >= 6, "{name}: {shown} images shown");
        // Images at native size: every <img> of a film is as wide as the film
        // (or a zoom, which says so).
        assert!(readme.contains("width=\"144\""), "{name}");
        assert!(readme.contains("zoom ×"), "{name}");
        // `metro report` re-draws the same verdicts from measurements.json.
        let again = dir.join("again");
        metro::runner::report_one(e, &dir, &again).unwrap();
        let (_, json2, _) = common::read_report(&again.join(name));
        assert_eq!(json["claims"], json2["claims"], "{name}");
        if name == "motion-blur" {
            let keys: Vec<&String> = json["series"].as_object().unwrap().keys().collect();
            assert!(keys.iter().any(|k| k.contains("regime")), "{keys:?}");
            assert!(json["results"]["regime"].as_array().unwrap().len() >= 4);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
