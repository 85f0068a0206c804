//! Slides 58–59: bidirectional path tracing at 40 samples per pixel beside
//! Metropolis light transport at 250 mutations per pixel in the same time,
//! on Veach's door scene (the light in the next room, the door barely open,
//! the camera seeing only the camera room), and the four samplers side by
//! side: path tracing with next-event estimation, bidirectional path
//! tracing with the power heuristic ([`metro::light::bdpt`]), and Kelemen's
//! PSSMLT over each ([`metro::light::pssmlt::PathSpace`]).
//!
//! - **the slide pair**: BDPT to 40 samples per pixel against PSSMLT over
//!   BDPT to 250 mutations per pixel (the slides' 250 per 40), over
//!   replicates; the images of one replicate and their error maps;
//! - **the four samplers** on the same runs' setting and budget (path
//!   tracing at BDPT's samples per pixel, PSSMLT over path tracing at the
//!   same mutations per pixel), compared by efficiency 1/(MSE·t);
//! - **the film size**: BDPT against PSSMLT over BDPT on the slide pair's
//!   film and on one twice as wide, at a smaller equal budget (PSSMLT's
//!   small step is fixed in primary-sample units, so the film changes what
//!   it does);
//! - **the door's gap** (the regime dimension): the four samplers' efficiency
//!   at a narrower and a wider gap on a smaller film.
//!
//! The runs, errors and metrics are the light-transport experiment's own
//! ([`crate::light_transport`]): both methods of every pair are unbiased,
//! so each one's MSE is its spread across runs, and the efficiency ratios
//! come from measured times.

mod analyse;
mod draw;
mod judge;

use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::light::PssmltParams;
use metro::light::mutation::{P_LARGE, S1, S2};
use metro::params::{in_range, left_open, list, open, positive, probability};
use metro::render::quad_scene::{DEFAULT_GAP, DOOR_WIDTH};
use metro::report::Report;
use metro::verdict::Claim;

use crate::light_transport::metrics::Regions;
use crate::light_transport::study::{self, Plan, Scaling};
use crate::light_transport::{Budget, Measurements, Method, Scene, Setting};

/// The slides' mix: 250 MLT mutations per pixel in the time of 40
/// bidirectional samples per pixel (slides 58–59).
pub const SLIDES_MIX: f64 = 250.0 / 40.0;

/// The four samplers, in the order the report lists them.
pub const SAMPLERS: [Method; 4] = [Method::Pt, Method::Bdpt, Method::Pssmlt, Method::PssmltBdpt];
/// The slides' pair.
pub const PAIR: [Method; 2] = [Method::Bdpt, Method::PssmltBdpt];

/// A bidirectional sample's cost in path-traced samples, for run-time
/// estimates only: the committed run's 40 spp took 1.67 s by BDPT and
/// 0.60 s by path tracing on the 128×96 film.
const BDPT_COST: f64 = 2.8;

/// The prefix of the slide pair's images.
pub const IMAGES: &str = "door";

metro::params! {
    /// Parameters of `bidirectional`.
    pub struct Params (quick) {
        /// Film width of the slide pair and the four samplers (4:3). PSSMLT
        /// over BDPT at 250 mutations per pixel is the run's cost: a mutation
        /// traces a whole bidirectional sample.
        width: usize = if quick { 32 } else { 128 }, in_range(16, 2048);
        /// Gap between the door's free edge and its jamb (the door is 0.4 wide).
        gap: f64 = DEFAULT_GAP, left_open(0.0, DOOR_WIDTH);
        /// Checkpoints of BDPT and path tracing, cumulative samples per
        /// pixel; the last is the slides' 40. The Metropolis samplers'
        /// are `mutations_per_spp` × these.
        spp: Vec<usize> = if quick { vec![1, 2, 4] } else { vec![5, 10, 20, 40] },
            list(2, 16, in_range(1, 65_536));
        /// Mutations per pixel per sample per pixel at each checkpoint: the
        /// slides' 250/40. Veach's mutations cost a fraction of a
        /// bidirectional sample; here a mutation costs one, so the
        /// Metropolis runs are the longer and the efficiency ratios (from
        /// measured times) say who wins at equal time.
        mutations_per_spp: f64 = SLIDES_MIX, positive();
        /// Independent replicates of each sampler (their spread is the error).
        replicates: usize = if quick { 3 } else { 4 }, in_range(3, 10_000);
        /// Film widths of the film-size rows (BDPT and PSSMLT over BDPT only).
        /// (The slides' film is about 400 wide; none may be `width` or
        /// `gap_width`, whose runs are at other budgets.)
        film_widths: Vec<usize> = if quick { vec![20, 40] } else { vec![96, 192, 384] },
            list(0, 4, in_range(16, 2048));
        /// Checkpoints of the film-size rows (samples per pixel).
        film_spp: Vec<usize> = if quick { vec![1, 2] } else { vec![3, 6, 12] },
            list(2, 16, in_range(1, 65_536));
        /// Mutations per pixel per sample per pixel in the film-size rows: 1,
        /// about equal time, so the larger film stays affordable.
        film_mix: f64 = 1.0, positive();
        /// Door gaps of the regime rows, on the film of `gap_width` (the
        /// slide pair has `gap`).
        gaps: Vec<f64> = if quick { vec![0.02, 0.2] } else { vec![0.005, 0.2] },
            list(0, 8, left_open(0.0, DOOR_WIDTH));
        /// Film width of the regime rows.
        gap_width: usize = if quick { 24 } else { 64 }, in_range(16, 2048);
        /// Checkpoints of the regime rows (samples per pixel).
        gap_spp: Vec<usize> = if quick { vec![1, 2] } else { vec![5, 10, 20] },
            list(2, 16, in_range(1, 65_536));
        /// Kelemen's smallest small-step size s1 (unit-cube units).
        s1: f64 = S1, open(0.0, 1.0);
        /// Kelemen's largest small-step size s2.
        s2: f64 = S2, left_open(0.0, 1.0);
        /// Probability of a large step (Kelemen's and pbrt's 0.3).
        p_large: f64 = P_LARGE, probability();
        /// Bootstrap paths per pixel of each Metropolis sampler (b̂ and
        /// slide 37's resampled start), of its own kind of sample.
        bootstrap_per_pixel: f64 = 1.0, positive();
        /// Pixels per chain: chains grow with the film.
        pixels_per_chain: f64 = 1536.0, positive();
        /// ε of the per-pixel metric as a fraction of the camera room's mean luminance.
        pixel_floor: f64 = 0.25, positive();
    }
    check(p) {
        for &w in [p.width, p.gap_width].iter().chain(&p.film_widths) {
            if w % 4 != 0 {
                return Err(format!("film widths must be multiples of 4 (films are 4:3), got {w}"));
            }
        }
        for (name, v) in [("spp", &p.spp), ("gap_spp", &p.gap_spp), ("film_spp", &p.film_spp)] {
            if v.windows(2).any(|w| w[0] >= w[1]) {
                return Err(format!("{name} must be strictly ascending, got {v:?}"));
            }
        }
        if p.s2 < p.s1 {
            return Err(format!("s2 must be >= s1 = {}, got {}", p.s1, p.s2));
        }
        if let Some(w) = p.film_widths.iter().find(|&&w| w == p.width || w == p.gap_width) {
            return Err(format!(
                "film_widths must not contain width = {} or gap_width = {} (those films are run at other budgets), got {w}",
                p.width, p.gap_width
            ));
        }
        if p.gap_width == p.width {
            return Err(format!("gap_width must differ from width = {}", p.width));
        }
        Ok(())
    }
}

impl Params {
    pub fn slide(&self) -> Setting {
        Setting::new(Scene::Door, self.width, self.gap)
    }

    pub fn budget(&self) -> Budget {
        Budget {
            spp: self.spp.clone(),
            mutations_per_spp: self.mutations_per_spp,
        }
    }

    /// The regime rows: every gap on the smaller film, ascending.
    pub fn gap_rows(&self) -> Vec<Setting> {
        let mut gaps = self.gaps.clone();
        gaps.sort_by(f64::total_cmp);
        gaps.dedup();
        gaps.iter()
            .map(|&g| Setting::new(Scene::Door, self.gap_width, g))
            .collect()
    }

    /// The film-size rows, ascending in width.
    pub fn film_rows(&self) -> Vec<Setting> {
        let mut w = self.film_widths.clone();
        w.sort_unstable();
        w.dedup();
        w.iter()
            .map(|&w| Setting::new(Scene::Door, w, self.gap))
            .collect()
    }

    pub fn film_budget(&self) -> Budget {
        Budget {
            spp: self.film_spp.clone(),
            mutations_per_spp: self.film_mix,
        }
    }

    pub fn gap_budget(&self) -> Budget {
        Budget {
            spp: self.gap_spp.clone(),
            mutations_per_spp: self.mutations_per_spp,
        }
    }
}

/// Regions of the ergodicity study: unused here, the study computes them.
const REGIONS: Regions = Regions {
    columns: 16,
    lit: 0.1,
    missed: 0.1,
};

pub struct Bidirectional;

impl Experiment for Bidirectional {
    const NAME: &'static str = "bidirectional";
    const SLIDES: &'static str = "58–59";
    const SUMMARY: &'static str = "Bidirectional path tracing (every connection strategy, the power heuristic) at 40 spp against PSSMLT over BDPT at 250 mutations per pixel, compared at equal time on Veach's door scene with the gap hidden, with images and error maps; the four samplers (path tracing, BDPT, PSSMLT over each) side by side with efficiency ratios and intervals; the pair across film sizes up to the slides' width, the four across the door's gap";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = analyse::Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Samples and mutations of every sampler, in path-traced samples: a
        // bidirectional sample or mutation costs about BDPT_COST of them.
        let px = |w: usize| (w * w * 3 / 4) as f64;
        let cost = |spp: &[usize], mix: f64| {
            let n = *spp.last().unwrap_or(&0) as f64;
            (1.0 + BDPT_COST) * n * (1.0 + mix)
        };
        let films: f64 = p.film_widths.iter().map(|&w| px(w)).sum();
        Some(
            p.replicates as f64
                * (px(p.width) * cost(&p.spp, p.mutations_per_spp)
                    + px(p.gap_width)
                        * (p.gaps.len() + 1) as f64
                        * cost(&p.gap_spp, p.mutations_per_spp)
                    + films * BDPT_COST * cost(&p.film_spp, p.film_mix) / (1.0 + BDPT_COST)),
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let rows = p.gap_rows();
        let films = p.film_rows();
        let total = ((1 + rows.len()) * SAMPLERS.len() + films.len() * PAIR.len()) * p.replicates;
        let bar = ctx.progress(total as u64, Self::NAME);
        let seed = |label: &str| ctx.seed_for(label);
        let tick = || bar.inc(1);
        let plan = Plan {
            base: PssmltParams {
                s1: p.s1,
                s2: p.s2,
                p_large: p.p_large,
                ..PssmltParams::default()
            },
            scaling: Scaling {
                bootstrap_per_pixel: p.bootstrap_per_pixel,
                pixels_per_chain: p.pixels_per_chain,
            },
            pixel_floor: p.pixel_floor,
            regions: REGIONS,
            seed: &seed,
            tick: &tick,
        };
        let mut m = Measurements {
            facts: Vec::new(),
            studies: Vec::new(),
            shown: Vec::new(),
            images: Vec::new(),
        };
        let mut parts = vec![(p.slide(), p.budget(), &SAMPLERS[..], true)];
        parts.extend(
            films
                .into_iter()
                .map(|s| (s, p.film_budget(), &PAIR[..], false)),
        );
        parts.extend(
            rows.into_iter()
                .map(|s| (s, p.gap_budget(), &SAMPLERS[..], false)),
        );
        for (setting, budget, methods, images) in parts {
            let out = study::run(setting, &budget, methods, p.replicates, images, &plan)?;
            m.add(out, images.then_some(IMAGES));
        }
        bar.finish_and_clear();
        Ok(m)
    }

    fn analyse(run: &RunOf<Self>) -> analyse::Analysis {
        analyse::analyse(run)
    }

    fn judge(run: &RunOf<Self>, analysis: &analyse::Analysis) -> Vec<Claim> {
        judge::claims(run, analysis)
    }

    fn outside_regime(run: &RunOf<Self>) -> Vec<String> {
        let p = &run.params;
        let last = p.spp.last().copied().unwrap_or(0);
        let mut v = Vec::new();
        if last < 40 || p.width < 256 {
            v.push(format!(
                "slides 58–59 compare BDPT at 40 samples per pixel with MLT at 250 mutations per pixel on a film about 400 pixels wide; \
                 this run's pair is {last} spp against {} mutations per pixel at {} pixels wide",
                metro::report::num(last as f64 * p.mutations_per_spp),
                p.width
            ));
        }
        v
    }

    fn draw(run: &RunOf<Self>, analysis: &analyse::Analysis, report: &mut Report) -> Result<()> {
        draw::page(run, analysis, report)
    }
}
