//! Bidirectional path tracing (slides 58–59): it agrees with path tracing,
//! every strategy alone is unbiased for its path length's light, and the
//! broken variants (a missing cosine, a density left per solid angle) are
//! rejected. The weights' sum over one path's strategies is a unit test of
//! `metro::light::bdpt::connect`.

mod tiny_light;

use metro::light::bdpt::{self, Bdpt, Flaw, Weighting};
use metro::light::*;
use metro::render::sampling::Fresh;
use metro::render::{Film, QuadScene};
use metro::rng::stream;
use tiny_light::{BOUND, BROKEN, FILTER, reference};

fn flawed(flaw: Flaw) -> Bdpt {
    Bdpt {
        flaw,
        ..Bdpt::default()
    }
}

#[test]
fn bdpt_agrees_with_path_tracing_and_its_broken_variants_do_not() {
    let scene = QuadScene::tiny();
    let r = reference();
    let good = render_bdpt(&scene, Bdpt::default(), 1024, FILTER, 8).relative_mse(r);
    let cosine = render_bdpt(&scene, flawed(Flaw::MissingCosine), 256, FILTER, 9).relative_mse(r);
    println!("relative MSE against path tracing: BDPT {good}, missing cosine {cosine}");
    assert!(good < BOUND, "BDPT: {good}");
    assert!(cosine > BROKEN, "missing cosine: {cosine}");
}

/// Mean and standard error of the luminance `bdpt` carries per sample.
fn strategy_mean(scene: &QuadScene, bdpt: Bdpt, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = stream(seed, 0);
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let y = bdpt::sample(scene, bdpt, &mut Fresh(&mut rng), |_, _, _| ()).y;
        s1 += y;
        s2 += y * y;
    }
    let m = s1 / n as f64;
    (m, ((s2 / n as f64 - m * m) / (n as f64 - 1.0)).sqrt())
}

/// The z-score of two independent means.
fn z((a, sa): (f64, f64), (b, sb): (f64, f64)) -> f64 {
    (a - b) / (sa * sa + sb * sb).sqrt()
}

/// Every strategy `(s, t)` of a path length, unweighted, against that
/// length's next-event estimator `(1, depth + 1)` (the path tracer's own):
/// |z| < 5 for the estimator (measured within 1.7), while the missing
/// cosine moves a connection `(2, t ≥ 2)` past the camera walk's own hit of
/// the light by more than 10 standard errors (measured 34).
#[test]
fn every_strategy_alone_is_unbiased_for_its_path_length() {
    let scene = QuadScene::tiny();
    let n = 200_000;
    let only = |s, t, flaw| Bdpt {
        weighting: Weighting::Only { s, t },
        flaw,
    };
    for depth in 0..=3usize {
        let nee = strategy_mean(
            &scene,
            only(1, depth + 1, Flaw::None),
            n,
            100 + depth as u64,
        );
        for t in 1..=depth + 2 {
            let s = depth + 2 - t;
            let m = strategy_mean(
                &scene,
                only(s, t, Flaw::None),
                n,
                200 + (depth * 10 + t) as u64,
            );
            let zs = z(m, nee);
            println!(
                "depth {depth}, (s, t) = ({s}, {t}): {m:?}, z = {zs:.2} against (1, {})",
                depth + 1
            );
            assert!(
                zs.abs() < 5.0,
                "strategy ({s}, {t}) at depth {depth}: z = {zs}"
            );
        }
        if depth >= 2 {
            let light_end = strategy_mean(
                &scene,
                only(0, depth + 2, Flaw::None),
                n,
                300 + depth as u64,
            );
            let broken = strategy_mean(
                &scene,
                only(2, depth, Flaw::MissingCosine),
                n,
                400 + depth as u64,
            );
            let zb = z(broken, light_end);
            println!(
                "depth {depth}: missing cosine (2, {depth}) z = {zb:.1} against (0, {})",
                depth + 2
            );
            assert!(
                zb.abs() > 10.0,
                "the missing cosine at depth {depth}: z = {zb}"
            );
        }
    }
}

/// The weighted sum of all strategies carries the path tracer's light, and
/// weights that do not sum to 1 (a density left per solid angle) do not.
#[test]
fn the_weighted_sum_is_unbiased_and_a_density_per_solid_angle_is_not() {
    let scene = QuadScene::tiny();
    let n = 400_000;
    let good = strategy_mean(&scene, Bdpt::default(), n, 500);
    let bad = strategy_mean(&scene, flawed(Flaw::SolidAngleDensity), n, 501);
    let mut rng = stream(502, 0);
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let y = trace(&scene, Lighting::NextEvent, &mut Fresh(&mut rng)).luminance();
        s1 += y;
        s2 += y * y;
    }
    let m = s1 / n as f64;
    let pt = (m, ((s2 / n as f64 - m * m) / (n as f64 - 1.0)).sqrt());
    let (zg, zb) = (z(good, pt), z(bad, pt));
    println!(
        "mean luminance per sample: PT {pt:?}, BDPT {good:?} (z = {zg:.2}), solid-angle density {bad:?} (z = {zb:.1})"
    );
    assert!(zg.abs() < 5.0, "BDPT against path tracing: z = {zg}");
    assert!(zb.abs() > 10.0, "solid-angle density: z = {zb}");
}

/// Mean luminance of the film of each of `runs` renders, as (mean, standard error).
fn film_means(runs: u64, mut render: impl FnMut(u64) -> Film) -> (f64, f64) {
    let y: Vec<f64> = (0..runs)
        .map(|r| {
            let l = render(r).luminance_image();
            l.iter().sum::<f64>() / l.len() as f64
        })
        .collect();
    let n = y.len() as f64;
    let m = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// On the two-room scenes, light through the door and light in the room,
/// BDPT's image carries the path tracer's light (Welch's z over independent
/// renders within 5), and the missing cosine's does not.
#[test]
fn bdpt_agrees_with_path_tracing_on_the_door_and_open_scenes() {
    for (scene, broken) in [
        (QuadScene::door(32, 24, 0.2).unwrap(), true),
        (QuadScene::door_lit_inside(32, 24, 0.2).unwrap(), false),
    ] {
        let runs = 8;
        let pt = film_means(runs, |r| {
            render_pt(&scene, Lighting::NextEvent, 64, FILTER, 600 + r)
        });
        let bd = film_means(runs, |r| {
            render_bdpt(&scene, Bdpt::default(), 16, FILTER, 700 + r)
        });
        let zg = z(bd, pt);
        println!("{}: PT {pt:?}, BDPT {bd:?}, z = {zg:.2}", scene.name);
        assert!(
            zg.abs() < 5.0,
            "{}: BDPT against path tracing z = {zg}",
            scene.name
        );
        if broken {
            let bad = film_means(runs, |r| {
                render_bdpt(&scene, flawed(Flaw::MissingCosine), 16, FILTER, 800 + r)
            });
            let zb = z(bad, pt);
            println!("{}: missing cosine {bad:?}, z = {zb:.1}", scene.name);
            assert!(zb.abs() > 10.0, "{}: missing cosine z = {zb}", scene.name);
        }
    }
}

/// PSSMLT over bidirectional samples on the tiny scene, `mutations` per pixel.
fn pssmlt_bdpt(bdpt: Bdpt, mutations: u64, seed: u64) -> Film {
    let scene = QuadScene::tiny();
    let space = bdpt::primary::Bidirectional {
        scene: &scene,
        bdpt,
    };
    let params = PssmltParams {
        bootstrap: 20_000,
        chains: 16,
        ..PssmltParams::default()
    };
    let px = (scene.width() * scene.height()) as u64;
    render_pssmlt_in(&space, &params, &[20_000 + mutations * px], seed, |_| ())
        .unwrap()
        .film
}

/// PSSMLT over BDPT converges to the path-traced image; over a BDPT with
/// a missing cosine, or with the chains' b̂ doubled, it does not.
#[test]
fn pssmlt_over_bdpt_converges_to_path_tracing_and_broken_ones_do_not() {
    let r = reference();
    let film = pssmlt_bdpt(Bdpt::default(), 2000, 21);
    let good = film.relative_mse(r);
    let mut twice = film.clone();
    twice.scale(2.0);
    let twice = twice.relative_mse(r);
    let cosine = pssmlt_bdpt(flawed(Flaw::MissingCosine), 500, 22).relative_mse(r);
    println!("PSSMLT over BDPT against path tracing: {good}; b̂×2 {twice}; missing cosine {cosine}");
    assert!(good < BOUND, "PSSMLT over BDPT: {good}");
    assert!(twice > BROKEN, "b̂×2: {twice}");
    assert!(cosine > BROKEN, "missing cosine: {cosine}");
}
