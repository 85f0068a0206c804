//! Images (slides 37–44): an all-black scene, b = 0, must give an exactly
//! black Metropolis image (not 0/0); a single pixel of radiance 1e4 against
//! black must match its stratified reference with the dark pixels left at 0.

use serde::{Deserialize, Serialize};

use metro::engine::{Chain, Recorder};
use metro::error::{Error, Result};
use metro::experiment::Ctx;
use metro::image_mlt::{
    ExpScale, Local, Luminance, MltSettings, Shaded, StartUp, Strategy, Traced, filter_from_radius,
    render_metropolis,
};
use metro::render::{Film, Scene, Vec3, luminance, render_stratified};
use metro::report::num;
use metro::rng::{derive_seed, stream};

use super::{Check, Params, Row, sci};

/// Pixels of `film` with a NaN or infinite channel, and pixels not exactly 0.
fn pixel_counts(film: &Film) -> (usize, usize) {
    let px = film.pixels();
    (
        px.iter().filter(|p| !p.is_finite()).count(),
        px.iter().filter(|&&p| p != Vec3::ZERO).count(),
    )
}

/// `image_mlt::Splat` without its `Y > 0` guard: `w · L / Y` as written,
/// which on a black scene is `0 · (1/0)` = NaN.
struct UnguardedSplat {
    film: Film,
}

impl Recorder<Shaded> for UnguardedSplat {
    fn record(&mut self, s: &Shaded, w: f64) {
        if w > 0.0 {
            self.film.splat(s.x.u, s.x.v, s.l, w / luminance(s.l));
        }
    }
}

/// Chain 0 of `render_metropolis(scene, ..., seed)` (same start-up, start
/// and stream) for `steps` steps, recorded by [`UnguardedSplat`] and scaled
/// by `b̂ / steps`.
fn unguarded_image(
    scene: &Scene,
    strategy: &Strategy,
    settings: &MltSettings,
    steps: u64,
    seed: u64,
) -> Result<Film> {
    let start = StartUp::stratified(scene, settings.startup_spp, derive_seed(seed, 0));
    let mut rng = stream(derive_seed(seed, 1), 0);
    let x0 = start.draw(scene, &mut rng);
    let traced = Traced {
        scene,
        m: *strategy,
    };
    let mut chain = Chain::new(&Luminance, traced, x0, rng)?;
    let mut rec = UnguardedSplat {
        film: Film::new(scene.width(), scene.height(), settings.filter),
    };
    chain.run(steps, &mut rec)?;
    rec.film.scale(start.b / steps as f64);
    Ok(rec.film)
}

/// The all-black scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Black {
    pub b_hat: f64,
    pub steps: u64,
    pub steps_asked: u64,
    pub acceptance: f64,
    pub pixels: usize,
    pub nonzero: usize,
    pub nonfinite: usize,
    pub unguarded_nonfinite: usize,
}

/// One render of the single bright pixel, judged against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BrightRender {
    pub b_hat: f64,
    pub rel_mse: f64,
    pub pixel: f64,
    pub pixel_error: f64,
    pub dark_max: f64,
    pub nonfinite: usize,
    #[serde(with = "metro::nonfinite")]
    pub acceptance_new: f64,
    #[serde(with = "metro::nonfinite")]
    pub acceptance_local: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    pub black: Black,
    /// With `bright_startup_spp` candidates per pixel, and with 1 (a start-up
    /// that must be rejected: the bright pixel is hit ~7% of the time).
    pub bright: BrightRender,
    pub coarse: BrightRender,
    pub bright_reference: f64,
    pub dark_pixels: usize,
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let [w, h] = p.image_size;
    let filter = filter_from_radius(p.image_filter_radius);
    let scale = ExpScale::new(p.image_r[0], p.image_r[1], p.image_dt[0], p.image_dt[1])
        .map_err(Error::bad)?;
    let settings = |startup_spp| MltSettings {
        chains: p.image_chains,
        startup_spp,
        filter,
    };
    let chains = p.image_chains as u64;
    let steps = p.image_steps / chains * chains;
    let pixels = w * h;

    let black = Scene::black(w, h);
    let strategy = Strategy::new(&black, p.image_p_new, Local::Exp(scale));
    let s = settings(p.black_startup_spp);
    let samples = (pixels * p.black_startup_spp) as u64 + p.image_steps;
    let seed = ctx.seed_for("black scene");
    let run = render_metropolis(&black, &strategy, &s, &[samples], seed, |_| ())?;
    let (nonfinite, nonzero) = pixel_counts(&run.film);
    let naive = unguarded_image(&black, &strategy, &s, steps / chains, seed)?;
    let black = Black {
        b_hat: run.b,
        steps: run.steps,
        steps_asked: steps,
        acceptance: run.acceptance.rate(),
        pixels,
        nonzero,
        nonfinite,
        unguarded_nonfinite: pixel_counts(&naive).0,
    };

    let bright = Scene::single_bright_pixel(w, h);
    let reference = render_stratified(
        &bright,
        p.bright_reference_spp,
        filter,
        ctx.seed_for("bright reference"),
    );
    let strategy = Strategy::new(&bright, p.image_p_new, Local::Exp(scale));
    let y_ref = reference.luminance_image();
    let dark: Vec<bool> = y_ref.iter().map(|&y| y == 0.0).collect();
    let centre = (h / 2) * w + w / 2;
    let seed = ctx.seed_for("bright pixel");
    let render = |startup_spp: usize| -> Result<BrightRender> {
        let samples = (pixels * startup_spp) as u64 + p.image_steps;
        let run = render_metropolis(
            &bright,
            &strategy,
            &settings(startup_spp),
            &[samples],
            seed,
            |_| (),
        )?;
        let y = run.film.luminance_image();
        Ok(BrightRender {
            b_hat: run.b,
            rel_mse: run.film.relative_mse(&reference),
            pixel: y[centre],
            pixel_error: (y[centre] - y_ref[centre]).abs() / y_ref[centre],
            dark_max: y
                .iter()
                .zip(&dark)
                .filter(|&(_, &d)| d)
                .map(|(v, _)| v.abs())
                .fold(0.0f64, f64::max),
            nonfinite: pixel_counts(&run.film).0,
            acceptance_new: run.acceptance.rate_of(0),
            acceptance_local: run.acceptance.rate_of(1),
        })
    };
    Ok(Measured {
        black,
        bright: render(p.bright_startup_spp)?,
        coarse: render(1)?,
        bright_reference: y_ref[centre],
        dark_pixels: dark.iter().filter(|&&d| d).count(),
    })
}

pub fn rows(p: &Params, m: &Measured) -> Vec<Row> {
    let [w, h] = p.image_size;
    let b = m.black;
    let passes = |r: &BrightRender| {
        r.rel_mse < p.bright_rel_mse_limit
            && r.pixel_error < p.bright_pixel_tolerance
            && r.dark_max == 0.0
            && r.nonfinite == 0
    };
    let (r, c) = (m.bright, m.coarse);
    vec![
        Row {
            group: "images",
            case: format!("all-black scene (b = 0), {w}×{h}, Metropolis"),
            expected: "b̂ = 0 and every pixel exactly 0 — no NaN, no inf — after every step ran; the splat w·L/Y without its Y > 0 guard is shown to give NaN on the same chain".into(),
            measured: format!(
                "b̂ = {}; {} of {} steps ran (acceptance {}); pixels ≠ 0: {} of {}, NaN/inf: {}; unguarded splat: {} NaN/inf pixels",
                num(b.b_hat), b.steps, b.steps_asked, num(b.acceptance), b.nonzero, b.pixels, b.nonfinite, b.unguarded_nonfinite
            ),
            checks: vec![Check::fact(
                b.b_hat == 0.0 && b.steps == b.steps_asked && b.nonzero == 0 && b.nonfinite == 0 && b.unguarded_nonfinite > 0,
                1,
            )],
        },
        Row {
            group: "images",
            case: format!("single pixel of radiance 1e4 against black, {w}×{h}, Metropolis"),
            expected: format!(
                "matches the stratified reference: relative MSE < {}, bright pixel within {}%; the {} pixels black in the reference exactly 0; no NaN/inf; a start-up of 1 candidate per pixel is rejected by the same check",
                sci(p.bright_rel_mse_limit),
                100.0 * p.bright_pixel_tolerance,
                m.dark_pixels
            ),
            measured: format!(
                "relative MSE {}; bright pixel Y {} vs {} (error {}%); largest |Y| on the dark pixels {}; NaN/inf {}; b̂ = {}, acceptance new (u,v,t) {}, local {}; 1-candidate start-up: b̂ = {}, relative MSE {}, pixel error {}% → {}",
                sci(r.rel_mse),
                num(r.pixel),
                num(m.bright_reference),
                num(100.0 * r.pixel_error),
                num(r.dark_max),
                r.nonfinite,
                num(r.b_hat),
                sci(r.acceptance_new),
                num(r.acceptance_local),
                num(c.b_hat),
                sci(c.rel_mse),
                num(100.0 * c.pixel_error),
                if passes(&c) { "passed (the check is too weak)" } else { "rejected" }
            ),
            checks: vec![Check::fact(passes(&r) && !passes(&c), 1)],
        },
    ]
}
