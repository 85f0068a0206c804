//! Metropolis sampling of the image contribution function (slides 37–45).
//!
//! The state is a film sample `x = (u, v, t)` in `Ω = [0, W] × [0, H] × [0, 1]`
//! (pixels, pixels, shutter time). The chain samples `x ∝ Y(L(x))`, the
//! luminance of the radiance along the camera ray, and every pixel is
//! estimated from the same chain (slide 40):
//!
//! `I_j ≈ (b / N) Σ_i h_j(x_i) · L(x_i) / Y(L(x_i))`, with `b = ∫_Ω Y(L) dΩ`,
//!
//! where the sum runs over the expected-values pairs of slide 15 (x with
//! weight `1 − a`, x' with weight `a`) of all `N` steps. `b` is estimated by
//! standard Monte Carlo with the stratified samples of the baseline renderer,
//! and the same samples serve as slide 37's start-up candidates: chain `k`
//! starts at a candidate drawn ∝ `w_i = Y(x_i) / p(x_i)` and its contributions
//! are weighted by `w̄ = (1/n) Σ w_i = b̂`. That estimator is unbiased for any
//! chain length (slide 37), so there are no dummy iterations.
//!
//! Pieces:
//! - [`Uvt`] (what mutations move) and [`Shaded`] (the chain state: a `Uvt`
//!   with its radiance, traced once when proposed, so the target and the
//!   film splat of a state never trace it again);
//! - mutations on `Uvt`: [`Strategy`] = a completely new `(u, v, t)` with
//!   probability `p_new`, else a [`Local`] perturbation — the fixed box of
//!   slide 41 or the exponential step of slide 44 ([`ExpScale`]); all
//!   symmetric. Proposals outside Ω are not wrapped: `L = 0` there
//!   (slide 38), so the engine rejects them (`a = 0`). [`Traced`] lifts any
//!   `Mutation<Uvt>` to `Mutation<Shaded>`;
//! - the recorder [`Splat`] (expected values splatted with the pixel filter);
//! - [`StartUp`] (b̂ and the start states), [`render_metropolis`] (chains in
//!   parallel, error at checkpoints of total camera samples) and
//!   [`stratified_curve`] (the baseline at several sample counts);
//! - [`Regions`] and [`Metrics`]: RMSE / relative MSE of the whole image and
//!   of its bright and dim parts against a reference.

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

use crate::engine::{Acceptance, Chain, Mutation, Proposal, Recorder, Target};
use crate::error::{Error, Result};
use crate::render::scene::Rgb;
use crate::render::{Film, Filter, Scene, for_each_row_sample, luminance, render_stratified};
use crate::rng::{Rng, derive_seed, stream, uniform};
use crate::stats::ErrorPoint;

/// A film sample: `u ∈ [0, W]`, `v ∈ [0, H]` in pixels, shutter time `t ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uvt {
    pub u: f64,
    pub v: f64,
    pub t: f64,
}

/// The chain's state: a film sample and its radiance `L(x)` (a deterministic
/// function of `x`, cached so it is traced once per proposal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaded {
    pub x: Uvt,
    pub l: Rgb,
}

impl Shaded {
    #[inline(always)]
    pub fn trace(scene: &Scene, x: Uvt) -> Shaded {
        Shaded {
            x,
            l: scene.radiance(x.u, x.v, x.t),
        }
    }
}

/// The target `f(x) = Y(L(x))`, the luminance of the cached radiance.
#[derive(Clone, Copy, Debug, Default)]
pub struct Luminance;

impl Target<Shaded> for Luminance {
    #[inline(always)]
    fn f(&self, s: &Shaded) -> f64 {
        luminance(s.l)
    }
}

/// Slide 44's step sizes: `r = rmax·e^(−ln(rmax/rmin)ξ)` (density ∝ 1/r on
/// `[rmin, rmax]`) and `|dt| = tmax·e^(−ln(tmax/tmin)ξ')`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpScale {
    rmax: f64,
    ln_r: f64,
    tmax: f64,
    ln_t: f64,
}

impl ExpScale {
    /// Requires `0 < min ≤ max < ∞` for both pairs; `min = max` is a fixed
    /// size. The log ratio is `ln max − ln min`, which stays finite where
    /// `max / min` would overflow (e.g. a denormal `min`).
    pub fn new(rmin: f64, rmax: f64, tmin: f64, tmax: f64) -> std::result::Result<Self, String> {
        let check = |name: &str, lo: f64, hi: f64| {
            if !(lo > 0.0 && lo.is_finite()) {
                Err(format!("{name}min must be > 0 and finite, got {lo}"))
            } else if !(hi.is_finite() && hi >= lo) {
                Err(format!(
                    "{name}max must be finite and >= {name}min = {lo}, got {hi}"
                ))
            } else {
                Ok(hi.ln() - lo.ln())
            }
        };
        Ok(ExpScale {
            rmax,
            ln_r: check("r", rmin, rmax)?,
            tmax,
            ln_t: check("t", tmin, tmax)?,
        })
    }
    pub fn rmin(&self) -> f64 {
        self.rmax * (-self.ln_r).exp()
    }
    pub fn rmax(&self) -> f64 {
        self.rmax
    }
    /// `r(ξ)` for `ξ ∈ [0, 1)`: in `(rmin, rmax]`.
    #[inline(always)]
    pub fn radius(&self, xi: f64) -> f64 {
        self.rmax * (-self.ln_r * xi).exp()
    }
    /// `|dt|(ξ)` for `ξ ∈ [0, 1)`: in `(tmin, tmax]`.
    #[inline(always)]
    pub fn time(&self, xi: f64) -> f64 {
        self.tmax * (-self.ln_t * xi).exp()
    }
    /// `E[r] = (rmax − rmin) / ln(rmax/rmin)` (`rmax` when they are equal).
    pub fn mean_radius(&self) -> f64 {
        if self.ln_r == 0.0 {
            self.rmax
        } else {
            (self.rmax - self.rmin()) / self.ln_r
        }
    }
}

/// The local (small-step) mutation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Local {
    /// Slide 41: `u' = u + du(2ξ−1)`, `v' = v + du(2ξ−1)`, `t' = t + dt(2ξ−1)`.
    Fixed { du: f64, dt: f64 },
    /// Slide 44: `(u, v) += r(sin θ, cos θ)`, `θ = 2πξ`, `t ± |dt|`.
    Exp(ExpScale),
}

impl Local {
    pub fn name(&self) -> String {
        match self {
            Local::Fixed { du, dt } => format!("perturb ±{du} px ±{dt} t"),
            Local::Exp(e) => format!(
                "exponential r ∈ [{}, {}] px",
                crate::report::num(e.rmin()),
                crate::report::num(e.rmax())
            ),
        }
    }
}

/// A completely new `(u, v, t)` with probability `p_new`, else the local
/// mutation. Both are symmetric, so the mixture is (kinds: 0 = new, 1 = local).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strategy {
    pub p_new: f64,
    pub local: Local,
    width: f64,
    height: f64,
}

impl Strategy {
    pub fn new(scene: &Scene, p_new: f64, local: Local) -> Strategy {
        Strategy {
            p_new,
            local,
            width: scene.width() as f64,
            height: scene.height() as f64,
        }
    }
}

impl Mutation<Uvt> for Strategy {
    const SYMMETRIC: bool = true;

    #[inline(always)]
    fn propose(&self, x: &Uvt, rng: &mut Rng) -> Proposal<Uvt> {
        if uniform(rng) < self.p_new {
            let state = Uvt {
                u: self.width * uniform(rng),
                v: self.height * uniform(rng),
                t: uniform(rng),
            };
            return Proposal { state, kind: 0 };
        }
        let state = match self.local {
            Local::Fixed { du, dt } => Uvt {
                u: x.u + du * (2.0 * uniform(rng) - 1.0),
                v: x.v + du * (2.0 * uniform(rng) - 1.0),
                t: x.t + dt * (2.0 * uniform(rng) - 1.0),
            },
            Local::Exp(e) => {
                let r = e.radius(uniform(rng));
                let (sin, cos) = (std::f64::consts::TAU * uniform(rng)).sin_cos();
                // 53 bits for ξ, the lowest bit for the sign of dt.
                use rand::Rng as _;
                let bits = rng.next_u64();
                let dt = e.time((bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64));
                Uvt {
                    u: x.u + r * sin,
                    v: x.v + r * cos,
                    t: if bits & 1 == 0 { x.t + dt } else { x.t - dt },
                }
            }
        };
        Proposal { state, kind: 1 }
    }

    fn kind_names(&self) -> Vec<String> {
        vec!["new (u,v,t)".into(), self.local.name()]
    }
}

/// Lifts a mutation of `Uvt` to the traced state: the proposal's radiance is
/// computed once, here.
#[derive(Clone, Copy, Debug)]
pub struct Traced<'s, M> {
    pub scene: &'s Scene,
    pub m: M,
}

impl<M: Mutation<Uvt>> Mutation<Shaded> for Traced<'_, M> {
    const SYMMETRIC: bool = M::SYMMETRIC;

    #[inline(always)]
    fn propose(&self, s: &Shaded, rng: &mut Rng) -> Proposal<Shaded> {
        let p = self.m.propose(&s.x, rng);
        Proposal {
            state: Shaded::trace(self.scene, p.state),
            kind: p.kind,
        }
    }
    fn ln_density(&self, a: &Shaded, b: &Shaded) -> f64 {
        self.m.ln_density(&a.x, &b.x)
    }
    fn is_symmetric(&self) -> bool {
        self.m.is_symmetric()
    }
    #[inline(always)]
    fn observe(&mut self, kind: usize, accepted: bool) {
        self.m.observe(kind, accepted);
    }
    fn kind_names(&self) -> Vec<String> {
        self.m.kind_names()
    }
}

/// Expected values splatted with the pixel filter: `w · h_j(u, v) · L / Y`
/// (the film is scaled by `b / N` at the end).
#[derive(Clone, Debug)]
pub struct Splat {
    pub film: Film,
}

impl Recorder<Shaded> for Splat {
    #[inline(always)]
    fn record(&mut self, s: &Shaded, w: f64) {
        let y = luminance(s.l);
        // w = 0 for rejected proposals (outside Ω among them); Y = 0 only for
        // a start where every candidate was black (then b̂ = 0 anyway).
        if w > 0.0 && y > 0.0 {
            self.film.splat(s.x.u, s.x.v, s.l, w / y);
        }
    }
}

/// Slide 37's start-up from `n` stratified candidates, and the standard Monte
/// Carlo estimate `b̂ = (1/n) Σ w_i` of `b = ∫_Ω Y dΩ` (`w_i = Y(x_i)·|Ω|`).
#[derive(Clone, Debug)]
pub struct StartUp {
    pub b: f64,
    /// Camera samples spent.
    pub samples: u64,
    candidates: Vec<Shaded>,
    /// Cumulative weights of `candidates` (those with `Y > 0`).
    cdf: Vec<f64>,
}

impl StartUp {
    /// `spp` candidates per pixel, drawn like the stratified renderer's
    /// samples (rows in parallel, deterministic for any thread count).
    pub fn stratified(scene: &Scene, spp: usize, seed: u64) -> StartUp {
        let (w, h) = (scene.width(), scene.height());
        let rows: Vec<(f64, Vec<Shaded>)> = (0..h)
            .into_par_iter()
            .map(|k| {
                let mut sum = 0.0;
                let mut lit = Vec::new();
                for_each_row_sample(w, k, spp, seed, |u, v, t| {
                    let s = Shaded::trace(scene, Uvt { u, v, t });
                    let y = luminance(s.l);
                    sum += y;
                    if y > 0.0 {
                        lit.push(s);
                    }
                });
                (sum, lit)
            })
            .collect();
        let n = (w * h * spp) as u64;
        let omega = (w * h) as f64;
        let mut total = 0.0;
        let mut candidates = Vec::new();
        let mut cdf = Vec::new();
        let mut acc = 0.0;
        for (sum, lit) in rows {
            total += sum;
            for s in lit {
                acc += luminance(s.l);
                cdf.push(acc);
                candidates.push(s);
            }
        }
        StartUp {
            b: omega * total / n as f64,
            samples: n,
            candidates,
            cdf,
        }
    }

    /// A start state drawn ∝ `w_i`; the image centre at `t = ½` when every
    /// candidate was black (b̂ = 0: the image is black whatever the chain does).
    pub fn draw(&self, scene: &Scene, rng: &mut Rng) -> Shaded {
        match self.cdf.last() {
            Some(&total) if total > 0.0 => {
                let target = uniform(rng) * total;
                let i = self.cdf.partition_point(|&c| c <= target);
                self.candidates[i.min(self.candidates.len() - 1)]
            }
            _ => Shaded::trace(
                scene,
                Uvt {
                    u: scene.width() as f64 * 0.5,
                    v: scene.height() as f64 * 0.5,
                    t: 0.5,
                },
            ),
        }
    }
}

/// How [`render_metropolis`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MltSettings {
    /// Independent chains, each with its own film (summed in index order, so
    /// the image does not depend on the thread count).
    pub chains: usize,
    /// Start-up / normalisation candidates per pixel.
    pub startup_spp: usize,
    #[serde(skip)]
    pub filter: Filter,
}

/// What a Metropolis render produced.
#[derive(Clone, Debug)]
pub struct MltRun<R> {
    /// The image at the last checkpoint.
    pub film: Film,
    pub b: f64,
    pub startup_samples: u64,
    /// Chain steps of all chains (one camera sample each).
    pub steps: u64,
    pub acceptance: Acceptance,
    pub kinds: Vec<String>,
    /// At each checkpoint: `steps` = total camera samples (start-up + chain
    /// steps), `seconds` = wall-clock time of the sampling so far (start-up
    /// included, image assembly and `measure` excluded), `error` unused (0);
    /// and what `measure` returned.
    pub points: Vec<(ErrorPoint, R)>,
}

/// Render `scene` by Metropolis sampling with `mutation`, stopping at each
/// entry of `samples` (total camera samples, start-up included, ascending;
/// each rounded down to a whole number of steps per chain) to `measure` the
/// image so far.
pub fn render_metropolis<M, R, E>(
    scene: &Scene,
    mutation: &M,
    settings: &MltSettings,
    samples: &[u64],
    seed: u64,
    mut measure: E,
) -> Result<MltRun<R>>
where
    M: Mutation<Uvt> + Clone + Send + Sync,
    E: FnMut(&Film) -> R,
{
    let k = settings.chains;
    if k == 0 {
        return Err(Error::bad("chains must be >= 1"));
    }
    if samples.is_empty() || samples.windows(2).any(|w| w[0] > w[1]) {
        return Err(Error::bad("checkpoints must be a non-empty ascending list"));
    }
    let (w, h) = (scene.width(), scene.height());
    let clock = Instant::now();
    let start = StartUp::stratified(scene, settings.startup_spp.max(1), derive_seed(seed, 0));
    let mut seconds = clock.elapsed().as_secs_f64();
    let chain_seed = derive_seed(seed, 1);
    let mut chains = Vec::with_capacity(k);
    for c in 0..k {
        let mut rng = stream(chain_seed, c as u64);
        let x0 = start.draw(scene, &mut rng);
        let traced = Traced {
            scene,
            m: mutation.clone(),
        };
        let chain = Chain::new(&Luminance, traced, x0, rng)?;
        chains.push((
            chain,
            Splat {
                film: Film::new(w, h, settings.filter),
            },
        ));
    }
    let kinds = mutation.kind_names();
    let mut points = Vec::with_capacity(samples.len());
    let mut film = Film::new(w, h, settings.filter);
    for &target in samples {
        let per_chain = target.saturating_sub(start.samples) / k as u64;
        let clock = Instant::now();
        chains.par_iter_mut().try_for_each(|(chain, splat)| {
            chain.run(per_chain.saturating_sub(chain.steps), splat)
        })?;
        seconds += clock.elapsed().as_secs_f64();
        let steps = per_chain * k as u64;
        film = Film::new(w, h, settings.filter);
        for (_, splat) in &chains {
            film.add_film(&splat.film);
        }
        if steps > 0 {
            film.scale(start.b / steps as f64);
        }
        let r = measure(&film);
        points.push((
            ErrorPoint {
                steps: start.samples + steps,
                seconds,
                error: 0.0,
            },
            r,
        ));
    }
    let mut acceptance = Acceptance::default();
    let mut steps = 0;
    for (chain, _) in &chains {
        acceptance.merge(&chain.stats);
        steps += chain.steps;
    }
    Ok(MltRun {
        film,
        b: start.b,
        startup_samples: start.samples,
        steps,
        acceptance,
        kinds,
        points,
    })
}

/// The stratified baseline rendered independently at each `spp`: the final
/// (largest) image and, per render, `steps` = camera samples, `seconds` =
/// wall-clock render time, and what `measure` returned.
pub fn stratified_curve<R, E: FnMut(&Film) -> R>(
    scene: &Scene,
    spps: &[usize],
    filter: Filter,
    seed: u64,
    mut measure: E,
) -> (Film, Vec<(ErrorPoint, R)>) {
    let px = (scene.width() * scene.height()) as u64;
    let mut last = None;
    let mut points = Vec::with_capacity(spps.len());
    for &spp in spps {
        let clock = Instant::now();
        let film = render_stratified(scene, spp, filter, derive_seed(seed, spp as u64));
        let seconds = clock.elapsed().as_secs_f64();
        let r = measure(&film);
        points.push((
            ErrorPoint {
                steps: spp as u64 * px,
                seconds,
                error: 0.0,
            },
            r,
        ));
        last = Some(film);
    }
    (
        last.unwrap_or_else(|| Film::new(scene.width(), scene.height(), filter)),
        points,
    )
}

/// The two regions of the comparison: "bright" pixels — the motion-blur
/// streaks of the bright moving objects ([`Regions::moving`]) — and "dim"
/// ones: every other pixel with `Y_ref > 0` (the lit background). Black
/// pixels are in neither.
#[derive(Clone, Debug)]
pub struct Regions {
    pub threshold: f64,
    pub bright: Vec<bool>,
    pub dim: Vec<bool>,
}

impl Regions {
    /// Bright = pixels the moving objects reach (`Y > threshold` in a
    /// stratified render, `spp` samples per pixel, of the scene without its
    /// static objects and light — the built-in movers are emissive), grown by
    /// the filter's reach plus one pixel so the streaks' soft fringes count
    /// as bright too; dim = the rest of the lit image.
    pub fn moving(
        scene: &Scene,
        reference: &Film,
        spp: usize,
        threshold: f64,
        seed: u64,
    ) -> Regions {
        let mut movers = scene.clone();
        movers.objects.clear();
        movers.light = crate::render::Light::None;
        let film = render_stratified(&movers, spp, reference.filter(), seed);
        let (w, h) = (scene.width(), scene.height());
        let hit: Vec<bool> = film
            .luminance_image()
            .iter()
            .map(|&y| y > threshold)
            .collect();
        let grow = reference.filter().reach() as isize + 1;
        let mut bright = vec![false; w * h];
        for k in 0..h as isize {
            for i in 0..w as isize {
                if hit[(k * w as isize + i) as usize] {
                    for dk in -grow..=grow {
                        for di in -grow..=grow {
                            let (kk, ii) = (k + dk, i + di);
                            if kk >= 0 && kk < h as isize && ii >= 0 && ii < w as isize {
                                bright[(kk * w as isize + ii) as usize] = true;
                            }
                        }
                    }
                }
            }
        }
        let y = reference.luminance_image();
        let dim = y
            .iter()
            .zip(&bright)
            .map(|(&y, &b)| y > 0.0 && !b)
            .collect();
        Regions {
            threshold,
            bright,
            dim,
        }
    }
    pub fn bright_pixels(&self) -> usize {
        self.bright.iter().filter(|&&b| b).count()
    }
    pub fn dim_pixels(&self) -> usize {
        self.dim.iter().filter(|&&b| b).count()
    }
    /// Errors of `film` against `reference`.
    pub fn metrics(&self, film: &Film, reference: &Film) -> Metrics {
        Metrics {
            rmse: film.rmse(reference),
            rel_mse: film.relative_mse(reference),
            rmse_bright: film.rmse_masked(reference, &self.bright),
            rel_mse_bright: film.relative_mse_masked(reference, &self.bright),
            rmse_dim: film.rmse_masked(reference, &self.dim),
            rel_mse_dim: film.relative_mse_masked(reference, &self.dim),
        }
    }
}

/// Luminance errors of an image against the reference, whole and by region.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub rmse: f64,
    pub rel_mse: f64,
    pub rmse_bright: f64,
    pub rel_mse_bright: f64,
    pub rmse_dim: f64,
    pub rel_mse_dim: f64,
}

/// Slide 43's two settings joined geometrically: the time step that goes with
/// a pixel step `du`, through (0.5 px, 0.001) and (80 px, 0.5). Gives 0.0297
/// at 8 px (slide 41 pairs 8 px with 0.01).
pub fn time_step_for(du: f64) -> f64 {
    let s = (du / 0.5).ln() / 160f64.ln();
    0.001 * 500f64.powf(s)
}

/// Value of a `(seconds, error)` curve at time `t` by log-log interpolation
/// between its points (None outside the measured range).
pub fn at_time(curve: &[(f64, f64)], t: f64) -> Option<f64> {
    let first = curve.first()?;
    if t < first.0 {
        return None;
    }
    if t == first.0 {
        return Some(first.1);
    }
    for w in curve.windows(2) {
        let ((t0, e0), (t1, e1)) = (w[0], w[1]);
        if t >= t0 && t <= t1 {
            if t1 <= t0 || e0 <= 0.0 || e1 <= 0.0 {
                return Some(e1);
            }
            let s = (t.ln() - t0.ln()) / (t1.ln() - t0.ln());
            return Some((e0.ln() + s * (e1.ln() - e0.ln())).exp());
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_scale_validates_and_bounds() {
        assert!(ExpScale::new(0.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(-1.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(2.0, 1.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(1.0, 2.0, 0.1, 0.01).is_err());
        assert!(ExpScale::new(f64::NAN, 2.0, 0.1, 0.1).is_err());
        assert!(ExpScale::new(1.0, f64::INFINITY, 0.1, 0.1).is_err());
        let e = ExpScale::new(5e-324, 1e300, 0.1, 0.1).unwrap();
        assert!(e.radius(0.0) == 1e300 && e.radius(0.999_999).is_finite());
        let f = ExpScale::new(3.0, 3.0, 0.1, 0.1).unwrap();
        assert_eq!(
            (f.radius(0.0), f.radius(0.7), f.mean_radius()),
            (3.0, 3.0, 3.0)
        );
    }

    #[test]
    fn time_step_passes_through_slide_43() {
        assert!((time_step_for(0.5) - 0.001).abs() < 1e-12);
        assert!((time_step_for(80.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn at_time_interpolates_log_log() {
        let c = [(1.0, 1.0), (100.0, 0.01)];
        assert!((at_time(&c, 10.0).unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(at_time(&c, 0.5), None);
        assert_eq!(at_time(&c, 200.0), None);
    }
}

/// One scene, its reference and the common settings of an image experiment:
/// every method is measured at the same checkpoints of total camera samples.
pub struct ImageStudy {
    pub scene: Scene,
    pub reference: Film,
    pub regions: Regions,
    pub settings: MltSettings,
    /// Checkpoints in total camera samples (ascending).
    pub marks: Vec<u64>,
    /// The "same total number of samples" checkpoint (one of `marks`).
    pub equal: u64,
}

/// A rendering method measured at the study's checkpoints.
#[derive(Clone, Debug)]
pub struct Method {
    pub name: String,
    /// `steps` = total camera samples, `seconds` = wall-clock sampling time.
    pub points: Vec<(ErrorPoint, Metrics)>,
    /// The image at the study's `equal` samples (or the last one).
    pub film: Film,
    /// Metropolis only: acceptance per kind, kind names and `b̂`.
    pub acceptance: Option<Acceptance>,
    pub kinds: Vec<String>,
    pub b: f64,
}

impl Method {
    /// `(seconds, metric)` at every checkpoint.
    pub fn vs_time(&self, metric: fn(&Metrics) -> f64) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|(p, m)| (p.seconds, metric(m)))
            .collect()
    }
    /// `(camera samples, metric)` at every checkpoint.
    pub fn vs_samples(&self, metric: fn(&Metrics) -> f64) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|(p, m)| (p.steps as f64, metric(m)))
            .collect()
    }
    /// The checkpoint with the most samples not above `n`.
    pub fn at_samples(&self, n: u64) -> &(ErrorPoint, Metrics) {
        self.points
            .iter()
            .rev()
            .find(|(p, _)| p.steps <= n)
            .unwrap_or(&self.points[0])
    }
    /// `metric` at run time `t` (log-log interpolation), if measured.
    pub fn at_time(&self, t: f64, metric: fn(&Metrics) -> f64) -> Option<f64> {
        at_time(&self.vs_time(metric), t)
    }
    /// Acceptance of kind `k` (NaN for the stratified baseline).
    pub fn rate_of(&self, k: usize) -> f64 {
        self.acceptance.map_or(f64::NAN, |a| a.rate_of(k))
    }
}

impl ImageStudy {
    /// Measure Metropolis sampling with `strategy` at the study's checkpoints.
    pub fn metropolis(&self, name: &str, strategy: &Strategy, seed: u64) -> Result<Method> {
        let mut film_equal = None;
        let mut i = 0;
        let marks = &self.marks;
        let run = render_metropolis(&self.scene, strategy, &self.settings, marks, seed, |film| {
            if marks[i] == self.equal {
                film_equal = Some(film.clone());
            }
            i += 1;
            self.regions.metrics(film, &self.reference)
        })?;
        Ok(Method {
            name: name.to_string(),
            points: run.points,
            film: film_equal.unwrap_or(run.film),
            acceptance: Some(run.acceptance),
            kinds: run.kinds,
            b: run.b,
        })
    }

    /// Measure the stratified baseline at every `spp` (independent renders).
    pub fn stratified(&self, spps: &[usize], seed: u64) -> Method {
        let px = (self.scene.width() * self.scene.height()) as u64;
        let mut film_equal = None;
        let mut i = 0;
        let (last, points) =
            stratified_curve(&self.scene, spps, self.settings.filter, seed, |film| {
                if spps[i] as u64 * px == self.equal {
                    film_equal = Some(film.clone());
                }
                i += 1;
                self.regions.metrics(film, &self.reference)
            });
        Method {
            name: "stratified".into(),
            points,
            film: film_equal.unwrap_or(last),
            acceptance: None,
            kinds: Vec::new(),
            b: f64::NAN,
        }
    }

    /// Enlargement that makes the film at least 480 pixels wide in a report.
    pub fn png_scale(&self) -> u32 {
        (480 + self.scene.width() - 1)
            .div_euclid(self.scene.width())
            .max(1) as u32
    }

    /// Tone-mapped PNG of `film` (see [`Film::save_png`]), enlarged.
    pub fn save_image(
        &self,
        dir: &std::path::Path,
        stem: &str,
        film: &Film,
        exposure: f64,
    ) -> Result<String> {
        let file = format!("{stem}.png");
        film.save_png_scaled(dir.join(&file), exposure, self.png_scale())
            .map_err(|e| Error::failed(format!("writing {file}: {e}")))?;
        Ok(file)
    }

    /// False-colour map of `|Y − Y_ref|` (black 0 → pale yellow ≥ `max`).
    pub fn save_error_map(
        &self,
        dir: &std::path::Path,
        stem: &str,
        film: &Film,
        max: f64,
    ) -> Result<String> {
        let file = format!("{stem}.png");
        film.error_map(&self.reference)
            .save_png_false_colour_scaled(dir.join(&file), max, self.png_scale())
            .map_err(|e| Error::failed(format!("writing {file}: {e}")))?;
        Ok(file)
    }

    /// HDR copy of `film` (OpenEXR, linear radiance).
    pub fn save_exr(&self, dir: &std::path::Path, stem: &str, film: &Film) -> Result<String> {
        let file = format!("{stem}.exr");
        film.save_exr(dir.join(&file))
            .map_err(|e| Error::failed(format!("writing {file}: {e}")))?;
        Ok(file)
    }
}

/// The reference image of an experiment: a long stratified render, cached in
/// the OS temporary folder keyed by scene, size, spp, filter and seed (see
/// [`crate::render::reference_or_render`]). Returns the film and the seconds
/// it took (≈ 0 when it came from the cache).
pub fn reference_image(
    experiment: &str,
    scene: &Scene,
    spp: usize,
    filter: Filter,
    seed: u64,
) -> Result<(Film, f64)> {
    let path = std::env::temp_dir().join("metro-cache").join(format!(
        "{experiment}-{}x{}-spp{spp}-seed{seed}.exr",
        scene.width(),
        scene.height()
    ));
    let clock = Instant::now();
    let film = crate::render::reference_or_render(&path, scene, spp, filter, seed)
        .map_err(|e| Error::failed(format!("reference image {}: {e}", path.display())))?;
    Ok((film, clock.elapsed().as_secs_f64()))
}

/// The pixel filter of a parameter: 0 = box, > 0 = tent of that radius.
pub fn filter_from_radius(radius: f64) -> Filter {
    if radius > 0.0 {
        Filter::Tent { radius }
    } else {
        Filter::Box
    }
}
