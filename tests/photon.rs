//! Photon tracing in primary sample space and the adaptive visibility chain
//! (slides 66–71). Fixed seeds throughout; each statistical test is shown to
//! reject a deliberately broken variant.

mod common;

use metro::engine::{Chain, Mutation};
use metro::error::Error;
use metro::experiment::Ctx;
use metro::photon::mcmc::THETA_FLOOR;
use metro::photon::{
    ChainConfig, Estimator, MeasurementGrid, PhotonScene, PrimaryMutation, Theta, Uniform,
    VisibilityChain, mean_luminance, wrap01,
};
use metro::render::geometry::Vec3;
use metro::rng::{stream, uniform};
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
    const { assert!(<PrimaryMutation as Mutation<Vec<f64>>>::SYMMETRIC) };
}

fn open_scene() -> (PhotonScene, MeasurementGrid) {
    let scene = PhotonScene::open(16, 16);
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
        let mut c = VisibilityChain::new(&scene, &grid, config(), stream(22, r)).unwrap();
        c.run(50_000);
        mcmc.push(mean_luminance(&c.estimate()));
        // The broken variant: the chain's sum over N without the V_c factor.
        let k = 1.0 / c.iterations as f64;
        unscaled.push(mean_luminance(
            &c.sum.iter().map(|&s| s * k).collect::<Vec<Vec3>>(),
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
    let scene = PhotonScene::closed(16, 16);
    let grid = MeasurementGrid::new(&scene, 0.08);
    let mut cfg = config();
    cfg.start_tries = 20_000;
    match VisibilityChain::new(&scene, &grid, cfg, stream(1, 0)) {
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
    let scene = PhotonScene::slit(24, 24, 0.04);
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
        let mut c = VisibilityChain::new(&scene, &grid, config(), stream(9, 0)).unwrap();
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
    for c in claims {
        assert!(c["holds"].is_boolean() && c["evidence"].as_str().is_some_and(|e| !e.is_empty()));
    }
    let series = results["series"].as_object().unwrap();
    for scene in ["slit", "two-slits", "open"] {
        assert!(
            series.contains_key(&format!("error_vs_time:{scene}:uniform")),
            "no uniform curve for {scene}"
        );
        assert!(series.contains_key(&format!("error_vs_time:{scene}:adaptive")));
    }
    assert!(shown >= 20, "{shown} images");
    let _ = std::fs::remove_dir_all(&out);
}
