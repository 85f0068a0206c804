//! Photon tracing in primary sample space and the adaptive visibility chain
//! (slides 66–71). Fixed seeds throughout; each statistical test is shown to
//! reject a deliberately broken variant.

mod common;

use rayon::prelude::*;

use metro::engine::{Chain, Mutation};
use metro::error::Error;
use metro::experiment::Ctx;
use metro::photon::mcmc::THETA_FLOOR;
use metro::photon::{
    Aimed, ChainConfig, Estimator, MeasurementGrid, PathMutation, PointEss, PrimaryMutation,
    Region, Theta, Uniform, VisibilityChain, mean_luminance, region_means, wrap01,
};
use metro::render::QuadScene;
use metro::render::geometry::{Vec3, luminance as lum};
use metro::rng::{Generator, stream, uniform, uniform_and_sign};
use metro::stats::interval::{self, bonferroni, difference_at};
use metro::stats::mean_ci95;

#[test]
fn wrap_around_never_yields_one() {
    // y − floor(y) alone rounds −1e-17 to exactly 1.0: the guard must catch it.
    let naive = |y: f64| y - y.floor();
    assert_eq!(naive(-1e-17), 1.0, "the hazard this test guards against");
    assert_eq!(wrap01(-1e-17), 0.0);
    assert_eq!(wrap01(1.0), 0.0);
    assert_eq!(wrap01(-0.0), 0.0);
    let tiny = [
        0.0,
        5e-324,
        1e-300,
        1e-17,
        1.1e-16,
        0.5,
        1.0 - f64::EPSILON / 2.0,
    ];
    for &x in &tiny {
        for &d in &tiny {
            for y in [x + d, x - d, (1.0 - x) + d, (1.0 - x) - d, -x - d] {
                let w = wrap01(y);
                assert!((0.0..1.0).contains(&w), "wrap01({y:e}) = {w:e}");
            }
        }
    }
    // The mutation itself, at every size, from states next to the seam.
    let mut rng = stream(11, 0);
    for theta in [THETA_FLOOR, 0.01, 1.0, 1e3] {
        let m = PrimaryMutation::new(Theta::Fixed(theta));
        for i in 0..200_000 {
            let x = match i % 4 {
                0 => 0.0,
                1 => 1.0 - f64::EPSILON / 2.0,
                2 => 1e-17,
                _ => uniform(&mut rng),
            };
            let y = m.move_coordinate(x, &mut rng);
            assert!((0.0..1.0).contains(&y), "θ {theta}: {x:e} → {y:e}");
        }
    }
}

/// Like a photon path that must pass a hole: V(u) = 1 iff two of six
/// coordinates lie in [0, 0.05); the other four are free.
#[allow(clippy::ptr_arg)] // the engine's Target<S> is Fn(&S) with S = Vec<f64>
fn box_target(u: &Vec<f64>) -> f64 {
    (u[0] < 0.05 && u[1] < 0.05) as u8 as f64
}

fn acceptance_after(m: PrimaryMutation, steps: u64) -> (f64, f64, f64) {
    let x0 = vec![0.025, 0.025, 0.5, 0.5, 0.5, 0.5];
    let mut chain = Chain::new(&box_target, m, x0, stream(5, 0)).unwrap();
    chain.run(steps / 2, &mut ()).unwrap();
    let half = chain.stats;
    chain.run(steps - steps / 2, &mut ()).unwrap();
    let recent = (chain.stats.accepted[0] - half.accepted[0]) as f64
        / (chain.stats.proposed[0] - half.proposed[0]) as f64;
    (chain.mutation.acceptance(), recent, chain.mutation.theta)
}

#[test]
fn adaptation_converges_near_target_acceptance() {
    let steps = 400_000;
    let (a, recent, theta) = acceptance_after(PrimaryMutation::adaptive(), steps);
    assert!((a - 0.234).abs() < 0.02, "cumulative acceptance {a}");
    assert!(
        (recent - 0.234).abs() < 0.03,
        "second-half acceptance {recent}"
    );
    assert!(theta > THETA_FLOOR && theta < 1.0, "θ = {theta}");
    // The rule follows its target, not a constant: 0.5 is reached too.
    let half = PrimaryMutation::new(Theta::Adaptive {
        target: 0.5,
        floor: THETA_FLOOR,
    });
    let (a5, _, theta5) = acceptance_after(half, steps);
    assert!((a5 - 0.5).abs() < 0.02, "target 0.5: acceptance {a5}");
    assert!(theta5 < theta, "a higher target needs smaller moves");
    // Without adaptation (θ stuck at its start 1) the same test fails.
    let (a1, _, _) = acceptance_after(PrimaryMutation::new(Theta::Fixed(1.0)), steps);
    assert!((a1 - 0.234).abs() > 0.1, "fixed θ = 1: acceptance {a1}");
    assert!(Mutation::<Vec<f64>>::is_symmetric(&PrimaryMutation::new(
        Theta::Fixed(1.0)
    )));
}

fn open_scene() -> (QuadScene, MeasurementGrid) {
    let scene = QuadScene::open(16, 16);
    let grid = MeasurementGrid::new(&scene, 0.08);
    (scene, grid)
}

fn config() -> ChainConfig {
    ChainConfig {
        theta: Theta::Adaptive {
            target: 0.234,
            floor: THETA_FLOOR,
        },
        replica_exchange: true,
        start_tries: 100_000,
        uniform_per_iteration: 1,
    }
}

#[test]
fn open_scene_mcmc_agrees_with_uniform_photon_tracing() {
    let (scene, grid) = open_scene();
    let runs = 8;
    let uni: Vec<f64> = (0..runs)
        .map(|r| {
            let mut u = Uniform::new(&scene, &grid, stream(21, r));
            u.run(100_000);
            mean_luminance(&u.estimate())
        })
        .collect();
    let mut mcmc = Vec::new();
    let mut unscaled = Vec::new();
    for r in 0..runs {
        let mut c =
            VisibilityChain::new(&scene, &grid, config(), stream(22, r), stream(22 + 1000, r))
                .unwrap();
        c.run(50_000);
        mcmc.push(mean_luminance(&c.estimate()));
        // The broken variant: the chain's sum over N without the V_c factor.
        let k = 1.0 / c.iterations as f64;
        unscaled.push(mean_luminance(
            &c.sum().iter().map(|&s| s * k).collect::<Vec<Vec3>>(),
        ));
    }
    let (mu, ciu) = mean_ci95(&uni);
    let (mm, cim) = mean_ci95(&mcmc);
    let (mb, cib) = mean_ci95(&unscaled);
    let ci = (ciu * ciu + cim * cim).sqrt();
    assert!(
        (mm - mu).abs() <= ci,
        "MCMC {mm} ± {cim} vs uniform {mu} ± {ciu}"
    );
    // Relative CI ~0.1%; dropping V_c ≈ 0.83 is a 20% error: far outside.
    assert!(ci < 0.01 * mu, "CI too wide to mean anything: {ci}");
    let cib = (ciu * ciu + cib * cib).sqrt();
    assert!(
        (mb - mu).abs() > 10.0 * cib,
        "the unscaled estimate {mb} must be rejected against {mu}"
    );
}

#[test]
fn zero_visibility_is_a_clear_error_in_bounded_time() {
    let scene = QuadScene::closed(16, 16);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let mut cfg = config();
    cfg.start_tries = 20_000;
    match VisibilityChain::new(&scene, &grid, cfg, stream(1, 0), stream(2, 0)) {
        Err(Error::BadInput(msg)) => {
            assert!(msg.contains("V_c = 0") && msg.contains("20000"), "{msg}");
            assert!(!msg.contains('\n'), "one-line message");
        }
        Err(e) => panic!("wrong error kind: {e}"),
        Ok(_) => panic!("a visible path in a closed scene"),
    }
    // Uniform tracing there: nothing visible, an all-black estimate.
    let mut u = Uniform::new(&scene, &grid, stream(2, 0));
    u.run(10_000);
    assert_eq!(u.visible, 0);
    assert!(u.estimate().iter().all(|v| *v == Vec3::ZERO));
}

#[test]
fn hash_grid_finds_exactly_the_points_within_the_radius() {
    let scene = QuadScene::slit(24, 24, 0.04);
    let grid = MeasurementGrid::new(&scene, 0.06);
    let mut rng = stream(3, 0);
    let mut found = 0;
    for i in 0..20_000 {
        let mp = grid.points[i % grid.points.len()];
        let jitter = Vec3::new(
            uniform(&mut rng) - 0.5,
            uniform(&mut rng) - 0.5,
            uniform(&mut rng) - 0.5,
        ) * 0.1;
        let p = mp.position + jitter;
        let dir = if i % 2 == 0 { -mp.normal } else { mp.normal };
        let mut got = Vec::new();
        grid.for_each_near(p, dir, mp.group, |j, _| got.push(j));
        got.sort_unstable();
        assert_eq!(got, grid.near_brute_force(p, dir, mp.group));
        found += got.len();
    }
    assert!(found > 5_000, "the test must exercise hits: {found}");
}

#[test]
fn same_seed_same_estimate() {
    let (scene, grid) = open_scene();
    let run = || {
        let mut c =
            VisibilityChain::new(&scene, &grid, config(), stream(9, 0), stream(10, 0)).unwrap();
        c.advance_to(5_000).unwrap();
        (c.estimate(), c.mutation.theta, c.vc())
    };
    assert_eq!(run(), run());
}

#[test]
fn quick_run_writes_a_complete_report() {
    let out = std::env::temp_dir().join(format!("metro-photon-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let entries = metro_experiments::all();
    let entry = entries
        .iter()
        .find(|e| e.name == "adaptive-photon")
        .expect("registered");
    let ctx = Ctx {
        seed: 2003,
        quick: true,
        threads: 2,
    };
    metro::runner::run_one(entry, &toml::Table::new(), &ctx, &out).unwrap();
    let dir = out.join("adaptive-photon");
    let (_readme, results, shown) = common::read_report(&dir);
    let claims = results["claims"].as_array().unwrap();
    assert!(claims.len() >= 10, "{} claims", claims.len());
    let series = results["series"].as_object().unwrap();
    for method in ["uniform", "adaptive", "fixed-0.1", "adaptive-one-uniform"] {
        let key = format!("error_vs_time:theta:{method}");
        assert!(series.contains_key(&key), "no {key}");
    }
    for metric in ["per-point", "bright-excluded", "scale-fitted", "global"] {
        let speedup = series[&format!("speedup_vs_vc:{metric}")]
            .as_array()
            .unwrap();
        assert!(speedup.len() >= 5, "{} family members", speedup.len());
        let vcs: Vec<f64> = speedup.iter().map(|p| p[0].as_f64().unwrap()).collect();
        assert!(
            vcs[0] > 5e-3 && *vcs.last().unwrap() < 2e-5,
            "V_c range {vcs:?}"
        );
    }
    // `slopes` is indexed as `metric::NAMES`.
    let per_point = metro::photon::metric::PER_POINT;
    assert!(results["results"]["slopes"][per_point]["value"].is_number());
    assert!(shown >= 20, "{shown} images");
    // `metro report` re-draws the same page from measurements.json.
    let readme = std::fs::read(dir.join("README.md")).unwrap();
    metro::runner::report_one(entry, &out, &out).unwrap();
    assert_eq!(std::fs::read(dir.join("README.md")).unwrap(), readme);
    let _ = std::fs::remove_dir_all(&out);
}

// ------------------------------------------------ chain against uniform tracing

/// Each region's share of the image's mean luminance, then the mean itself:
/// the shares test the distribution the chain samples (V̂_c cancels), the
/// mean its normalisation.
fn summary(values: &[Vec3], regions: &[Region]) -> Vec<f64> {
    let mean = mean_luminance(values);
    let mut out: Vec<f64> = region_means(values, regions)
        .iter()
        .map(|r| r / mean)
        .collect();
    out.push(mean);
    out
}

struct ChainRun {
    summary: Vec<f64>,
    acceptance: f64,
}

/// Uniform tracing's summaries, and its visible paths in all runs.
fn uniform_runs(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    runs: u64,
    paths: u64,
    seed: u64,
) -> (Vec<Vec<f64>>, u64) {
    let regions = grid.surface_regions();
    let out: Vec<(Vec<f64>, u64)> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut u = Uniform::new(scene, grid, stream(seed, r));
            u.run(paths);
            (summary(&u.estimate(), &regions), u.visible)
        })
        .collect();
    let visible = out.iter().map(|o| o.1).sum();
    (out.into_iter().map(|o| o.0).collect(), visible)
}

fn chain_runs<M: PathMutation>(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    runs: u64,
    iterations: u64,
    seed: u64,
    mutation: impl Fn() -> M + Sync,
) -> Vec<ChainRun> {
    chain_runs_with(config(), scene, grid, runs, iterations, seed, mutation)
}

fn chain_runs_with<M: PathMutation>(
    cfg: ChainConfig,
    scene: &QuadScene,
    grid: &MeasurementGrid,
    runs: u64,
    iterations: u64,
    seed: u64,
    mutation: impl Fn() -> M + Sync,
) -> Vec<ChainRun> {
    let regions = grid.surface_regions();
    (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut c = VisibilityChain::with_mutation(
                scene,
                grid,
                cfg,
                mutation(),
                stream(seed, r),
                stream(seed + 1, r),
            )
            .unwrap();
            c.run(iterations);
            ChainRun {
                summary: summary(&c.estimate(), &regions),
                acceptance: c.acceptance(),
            }
        })
        .collect()
}

/// Every region's share and the mean agree between chain and uniform
/// tracing: Welch intervals of the difference, Bonferroni over `tests`
/// simultaneous comparisons, all contain 0. Err names the first that does not.
fn agree(
    uniform: &[Vec<f64>],
    chain: &[ChainRun],
    names: &[&str],
    tests: usize,
) -> Result<(), String> {
    let level = bonferroni(tests);
    for (k, name) in names.iter().enumerate() {
        let u: Vec<f64> = uniform.iter().map(|s| s[k]).collect();
        let c: Vec<f64> = chain.iter().map(|s| s.summary[k]).collect();
        let d = difference_at(&c, &u, level);
        if !(d.lo <= 0.0 && 0.0 <= d.hi) {
            return Err(format!(
                "{name}: chain − uniform = {} (uniform {})",
                d.show(),
                interval::mean(&u).show()
            ));
        }
    }
    Ok(())
}

/// The adaptation holds the acceptance at its target: the mean over runs
/// of the cumulative acceptance (Student t) within 0.234 ± 0.02.
fn at_target(chain: &[ChainRun]) -> Result<(), String> {
    let a = interval::mean(&chain.iter().map(|c| c.acceptance).collect::<Vec<_>>());
    if a.lo >= 0.214 && a.hi <= 0.254 {
        Ok(())
    } else {
        Err(format!("acceptance {}", a.show()))
    }
}

/// The paper's move with the clamp a wrong "wrap" would do: the proposal
/// is no longer symmetric, and the chain piles up at the faces of [0, 1)^D.
struct ClampedWrap(PrimaryMutation);

/// A move that ignores θ (it moves as if θ were 1, its starting value): the
/// adaptation runs, but nothing it learns reaches the proposals.
struct IgnoresTheta(PrimaryMutation);

fn move_with(
    theta: f64,
    x: &[f64],
    out: &mut Vec<f64>,
    rng: &mut Generator,
    wrap: impl Fn(f64) -> f64,
) {
    out.clear();
    out.extend(x.iter().map(|&c| {
        let (xi, minus) = uniform_and_sign(rng);
        let d = xi.powf(1.0 / theta + 1.0);
        wrap(if minus { c - d } else { c + d })
    }));
}

impl PathMutation for ClampedWrap {
    fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Generator) {
        move_with(self.0.theta, x, out, rng, |y| {
            y.clamp(0.0, 1.0 - f64::EPSILON / 2.0)
        });
    }
    fn update(&mut self, accepted: bool) {
        self.0.update(accepted)
    }
    fn theta(&self) -> f64 {
        self.0.theta
    }
}

impl PathMutation for IgnoresTheta {
    fn mutate_into(&self, x: &[f64], out: &mut Vec<f64>, rng: &mut Generator) {
        move_with(1.0, x, out, rng, wrap01);
    }
    fn update(&mut self, accepted: bool) {
        self.0.update(accepted)
    }
    fn theta(&self) -> f64 {
        self.0.theta
    }
}

/// Where it matters: V_c ≈ 1e-3, so nearly every iteration is a mutation
/// (a replica-exchange jump every ~1000), on `slit` (one visible island) and
/// `two-slits` (two). The correct chain agrees with uniform tracing on every
/// surface and holds its acceptance at the target; a clamping wrap is caught
/// by the surfaces, a move that ignores θ by the acceptance.
#[test]
fn chain_agrees_with_uniform_tracing_per_region_where_vc_is_small() {
    let scenes = [
        QuadScene::slit(24, 24, 0.05),
        QuadScene::two_slits(24, 24, 0.08),
    ];
    let (runs, paths, iterations) = (12, 2_000_000, 200_000);
    let adaptive = || PrimaryMutation::new(config().theta);
    for (i, scene) in scenes.iter().enumerate() {
        let grid = MeasurementGrid::new(scene, 0.08);
        let regions = grid.surface_regions();
        let mut names: Vec<&str> = regions.iter().map(|r| r.name).collect();
        names.push("mean luminance");
        // Both scenes' comparisons at once.
        let tests = 2 * names.len();
        let seed = 40 + 10 * i as u64;
        let (u, _) = uniform_runs(scene, &grid, runs, paths, seed);
        let good = chain_runs(scene, &grid, runs, iterations, seed + 1, adaptive);
        agree(&u, &good, &names, tests).unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        at_target(&good).unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        let clamped = chain_runs(scene, &grid, runs, iterations, seed + 2, || {
            ClampedWrap(adaptive())
        });
        assert!(
            agree(&u, &clamped, &names, tests).is_err(),
            "{}: a clamping wrap must be rejected",
            scene.name
        );
        let blind = chain_runs(scene, &grid, runs, iterations, seed + 3, || {
            IgnoresTheta(adaptive())
        });
        assert!(
            at_target(&blind).is_err(),
            "{}: a move that ignores θ must be rejected",
            scene.name
        );
    }
}

/// The aimed tracer of the references is the same estimator as uniform
/// tracing: every surface's share, the mean and V_c agree; a reference 5%
/// too bright (an opening 2.5% too wide) is rejected.
#[test]
fn aimed_photon_tracing_agrees_with_uniform_tracing() {
    let scene = QuadScene::two_slits(24, 24, 0.08);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let regions = grid.surface_regions();
    let (runs, paths) = (8, 2_000_000);
    let (u, visible) = uniform_runs(&scene, &grid, runs, paths, 70);
    let aimed: Vec<(Vec<f64>, f64)> = (0..8u64)
        .into_par_iter()
        .map(|r| {
            let mut a = Aimed::new(&scene, &grid, stream(71, r)).expect("openings");
            a.run(100_000);
            (summary(&a.estimate(), &regions), a.vc())
        })
        .collect();
    let k = regions.len() + 1;
    let level = bonferroni(k + 1);
    let check = |scale: f64| -> bool {
        (0..k).all(|i| {
            let a: Vec<f64> = aimed
                .iter()
                .map(|(s, _)| if i == k - 1 { s[i] * scale } else { s[i] })
                .collect();
            let b: Vec<f64> = u.iter().map(|s| s[i]).collect();
            let d = difference_at(&a, &b, level);
            d.lo <= 0.0 && 0.0 <= d.hi
        })
    };
    assert!(check(1.0), "aimed and uniform tracing disagree");
    assert!(!check(1.05), "a 5% brighter reference must be rejected");
    // V_c: the aimed weighted mean against uniform tracing's proportion.
    let v_aimed = interval::mean(&aimed.iter().map(|a| a.1).collect::<Vec<_>>());
    let v_uniform = interval::proportion(visible, runs * paths);
    assert!(
        v_aimed.lo <= v_uniform.hi && v_uniform.lo <= v_aimed.hi,
        "V_c aimed {} vs uniform {}",
        v_aimed.show(),
        v_uniform.show()
    );
}

/// The per-point batch-means ESS predicts the variance the runs really
/// have: Σ_j Var(Ŷ_j) = Σ_j w_j / ESS from the batches of each run, against
/// the spread of the estimates over independent runs — for uniform tracing
/// (whose ESS is then its visible paths), for the chain's estimate and for
/// its average with V_c known. Batches shorter than the chain's
/// autocorrelation time (a broken variant) see too little variance and are
/// caught.
#[test]
fn batch_means_ess_matches_the_spread_over_runs() {
    let scene = QuadScene::slit(24, 24, 0.05);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let runs = 48u64;
    // Σ_j of the variance over runs of the luminance at point j.
    let spread = |est: Vec<Vec<f64>>| -> f64 {
        (0..est[0].len())
            .map(|j| metro::stats::variance(&est.iter().map(|e| e[j]).collect::<Vec<_>>()))
            .sum()
    };
    let lums = |e: &[Vec3]| -> Vec<f64> { e.iter().map(|&v| lum(v)).collect() };
    let mean = |v: Vec<f64>| metro::stats::mean(&v);
    let uniform_paths = 400_000u64;
    let u: Vec<(Vec<f64>, PointEss, u64)> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut u =
                Uniform::new(&scene, &grid, stream(81, r)).with_batches(20, uniform_paths / 20);
            u.run(uniform_paths);
            (lums(&u.estimate()), u.ess().unwrap(), u.visible)
        })
        .collect();
    let ess_u = mean(u.iter().map(|o| o.1.ess).collect());
    let vis_u = mean(u.iter().map(|o| o.2 as f64).collect());
    assert!(
        (ess_u / vis_u - 1.0).abs() < 0.15,
        "uniform ESS {ess_u} vs visible paths {vis_u}"
    );
    let predicted_u = mean(u.iter().map(|o| o.1.per_path / o.1.ess).collect());
    let ratio_u = spread(u.into_iter().map(|o| o.0).collect()) / predicted_u;
    assert!(
        (0.75..1.33).contains(&ratio_u),
        "uniform: spread / predicted = {ratio_u}"
    );

    // The chain: its estimate V̂_c·m̂, and its average m̂ scaled by one V_c.
    let iterations = 50_000u64;
    let chain_with = |batches: usize| -> (f64, f64) {
        let out: Vec<(Vec<f64>, Vec<f64>, PointEss, f64)> = (0..runs)
            .into_par_iter()
            .map(|r| {
                let mut c = VisibilityChain::new(
                    &scene,
                    &grid,
                    config(),
                    stream(80, r),
                    stream(80 + 1000, r),
                )
                .unwrap()
                .with_batches(batches, iterations / batches as u64);
                c.run(iterations);
                let k = 1.0 / c.iterations as f64;
                let average: Vec<Vec3> = c.sum().iter().map(|&s| s * k).collect();
                (
                    lums(&c.estimate()),
                    lums(&average),
                    c.ess().unwrap(),
                    c.vc(),
                )
            })
            .collect();
        let vc = mean(out.iter().map(|o| o.3).collect());
        let predicted = mean(out.iter().map(|o| o.2.per_path / o.2.ess).collect());
        let predicted_known = mean(
            out.iter()
                .map(|o| o.2.per_path / o.2.ess_known_vc.unwrap())
                .collect(),
        );
        let full = spread(out.iter().map(|o| o.0.clone()).collect()) / predicted;
        let known = vc * vc * spread(out.into_iter().map(|o| o.1).collect()) / predicted_known;
        (full, known)
    };
    let (full, known) = chain_with(20);
    assert!(
        (0.6..1.67).contains(&full),
        "chain: spread / predicted = {full}"
    );
    assert!(
        (0.75..1.33).contains(&known),
        "chain, V_c known: spread / predicted = {known}"
    );
    let (_, short) = chain_with(10_000);
    assert!(
        short > 2.0,
        "batches of 5 iterations must understate the variance: spread / predicted = {short}"
    );
}

// ------------------------------------------------ the spot family and its shortcuts

/// A fixed u (every coordinate drawn up front), traced: (visible,
/// contributions).
fn trace_fixed(
    scene: &QuadScene,
    grid: &MeasurementGrid,
    u: &[f64],
) -> (bool, Vec<(u32, [f64; 3])>) {
    let mut coords = u.to_vec();
    let mut rng = stream(0, 0);
    let mut c = metro::render::sampling::Lazy {
        u: &mut coords,
        rng: &mut rng,
        k: 0,
    };
    let mut out = Vec::new();
    let info = metro::photon::trace(scene, grid, &mut c, |j, v| out.push((j, v.to_array())));
    (info.visible(), out)
}

/// The sealed-chamber shortcuts (a direction too far off the lamp's normal,
/// a ray that misses the opening) skip only paths that deposit nothing:
/// path by path, the scene with them gives exactly the contributions of the
/// scene without them. A bound that leaves out the lamp's and the hole's
/// extent (the axis angle alone) is caught killing visible paths.
#[test]
fn the_sealed_chamber_shortcuts_are_exact() {
    let cos_max = 0.2;
    let scene = QuadScene::spot(24, 24, cos_max);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let mut plain = scene.clone();
    plain.openings.clear();
    plain.leave_cos = vec![-1.0; plain.lights.len()];
    let mut tight = scene.clone();
    tight.leave_cos[0] = 1.0 - 1e-7;
    // Aim most samples at the hole (the lamp faces it: small polar
    // angles), so that visible paths are many.
    let mut rng = stream(3, 0);
    let (mut visible, mut caught) = (0, 0);
    for i in 0..200_000 {
        let mut u: Vec<f64> = (0..metro::photon::MAX_DIM)
            .map(|_| uniform(&mut rng))
            .collect();
        if i % 2 == 0 {
            u[2] *= 2e-4 / (1.0 - cos_max);
        }
        let a = trace_fixed(&scene, &grid, &u);
        assert_eq!(a, trace_fixed(&plain, &grid, &u), "sample {i}");
        visible += a.0 as usize;
        caught += (trace_fixed(&tight, &grid, &u) != a) as usize;
    }
    assert!(visible > 1000, "{visible} visible paths");
    assert!(
        caught > 100,
        "a bound without the lamp's and hole's extent must kill visible paths: {caught}"
    );
}

/// The family varies V_c and nothing else: two cones' references (aimed,
/// same seed) are the same image, and their V_c are in the ratio of the
/// cones' solid angles. A lamp whose radiance is not scaled with its cone
/// (a brighter image in the narrower cone) is caught.
#[test]
fn the_spot_family_changes_only_vc() {
    let (wide, narrow) = (0.3, 0.99);
    let sa = |c: f64| 1.0 - c;
    let run = |scene: &QuadScene| {
        let grid = MeasurementGrid::new(scene, 0.08);
        let mut a = Aimed::new(scene, &grid, stream(5, 0)).expect("an opening");
        a.run(200_000);
        (a.estimate(), a.vc())
    };
    let (ew, vw) = run(&QuadScene::spot(24, 24, wide));
    let (en, vn) = run(&QuadScene::spot(24, 24, narrow));
    let ratio = (vn / vw) / (sa(wide) / sa(narrow));
    assert!(
        (ratio - 1.0).abs() < 1e-9,
        "V_c ratio over the solid-angle ratio {ratio}"
    );
    let (mw, mn) = (mean_luminance(&ew), mean_luminance(&en));
    assert!((mw / mn - 1.0).abs() < 1e-9, "mean radiance {mw} vs {mn}");
    let mut bright = QuadScene::spot(24, 24, narrow);
    bright.lights[0].radiance *= 1.05;
    let (eb, _) = run(&bright);
    assert!(
        (mean_luminance(&eb) / mw - 1.0).abs() > 0.04,
        "an unscaled lamp must be caught"
    );
}

/// Several replica samples per iteration (what sizes V̂_c at small V_c) keep
/// the chain exact: on `spot` at V_c ≈ 1e-3 with k = 8 it agrees with uniform
/// tracing on every surface and in its mean; a mean 30% off is rejected.
#[test]
fn several_replica_samples_per_iteration_keep_the_chain_exact() {
    let scene = QuadScene::spot(24, 24, 1.0 - 8.2e-6 / 1e-3 * 0.65);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let regions = grid.surface_regions();
    let mut names: Vec<&str> = regions.iter().map(|r| r.name).collect();
    names.push("mean luminance");
    let tests = names.len();
    let (runs, paths, iterations) = (12, 2_000_000, 100_000);
    let (u, _) = uniform_runs(&scene, &grid, runs, paths, 90);
    let chains = |k: u32, seed: u64| -> Vec<ChainRun> {
        let cfg = ChainConfig {
            uniform_per_iteration: k,
            ..config()
        };
        chain_runs_with(cfg, &scene, &grid, runs, iterations, seed, || {
            PrimaryMutation::new(cfg.theta)
        })
    };
    let good = chains(8, 91);
    agree(&u, &good, &names, tests).unwrap_or_else(|e| panic!("k = 8: {e}"));
    // A normalisation 30% off (what counting the start search, which stops
    // at a visible sample, does to V̂_c early on) is caught.
    let biased: Vec<ChainRun> = chains(8, 93)
        .into_iter()
        .map(|mut c| {
            let n = c.summary.len();
            c.summary[n - 1] *= 1.3;
            c
        })
        .collect();
    assert!(
        agree(&u, &biased, &names, tests).is_err(),
        "a 30% too bright mean must be rejected"
    );
}

/// A checkpoint before any mutation was proposed (every iteration an
/// exchange, likely on `open`) has no acceptance rate: absent, not NaN, so
/// the measurements always read back.
#[test]
fn acceptance_before_any_mutation_is_absent() {
    let (scene, grid) = open_scene();
    let reference = metro::photon::reference(&scene, &grid, 20_000, 2, 1, false).unwrap();
    let metrics = metro::photon::PointMetrics::new(&reference);
    let marks = [1, 2, 3, 1000];
    let study = metro::photon::Study {
        scene: &scene,
        grid: &grid,
        metrics: &metrics,
        uniform_checkpoints: &marks,
        chain_checkpoints: &marks,
        start_tries: 1000,
        uniform_per_iteration: 4,
        ess_batches: 0,
        known_vc: Some(reference.vc()),
    };
    let method = metro::photon::Method::Chain {
        theta: config().theta,
        replica_exchange: true,
    };
    let o = study
        .run(method, false, stream(1, 0), stream(2, 0))
        .unwrap();
    assert_eq!(
        o.chain[0].acceptance, None,
        "k = 4 at V_c ≈ 0.7: the first iteration exchanges"
    );
    assert!(o.chain[3].acceptance.is_some_and(f64::is_finite));
    let json = serde_json::to_string(&o.chain).unwrap();
    let back: Vec<metro::photon::ChainPoint> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, o.chain);
    for curve in o.curves.iter().chain(&o.known_vc_curves) {
        assert!(curve.iter().all(|p| p.error.is_finite()), "{curve:?}");
    }
}

/// The seeds that once lost the whole run (a NaN acceptance written as
/// null) complete, at a reduced size.
#[test]
fn adaptive_photon_completes_on_the_seeds_that_died() {
    let entries = metro_experiments::all();
    let entry = entries
        .iter()
        .find(|e| e.name == "adaptive-photon")
        .expect("registered");
    let params: toml::Table = toml::from_str(
        "resolution = 24\nsweep_vc = [1e-2, 1e-3, 1e-4]\ntheta_vc = 1e-3\nruns = 3\nchain_iterations = 5000\nvisible_per_run = 50\nreference_paths = 50000\npilot_paths = 20000\nopen_uniform_paths = 5000\nopen_chain_iterations = 3000\nopen_reference_paths = 100000\ness_runs = 2\ncache_reference = false\n",
    )
    .unwrap();
    for seed in [7, 10] {
        let out =
            std::env::temp_dir().join(format!("metro-photon-seed-{seed}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let ctx = Ctx {
            seed,
            quick: true,
            threads: 2,
        };
        metro::runner::run_one(entry, &params, &ctx, &out)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let _ = std::fs::remove_dir_all(&out);
    }
}
