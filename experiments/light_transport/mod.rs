//! Slides 46–61: light transport in primary sample space. Kelemen et al.'s
//! PSSMLT (small exponential steps of every coordinate of u, large steps
//! that draw u afresh, slide 57) against stratified path tracing with
//! next-event estimation, at equal time, on a room lit through a door
//! barely open (`door`, slides 60–61) and on the same room lit from inside
//! (`open`).
//!
//! Veach's slides show images at equal time: path tracing at 210 samples
//! per pixel beside MLT at 100 mutations per pixel, the MLT image visibly
//! smoother across the room. What the images show is the noise in every
//! part of the picture, pixel by pixel, so the verdict of slides 60–61 is
//! judged per pixel in the camera room (each pixel's relative squared
//! error, all pixels weighted alike); the camera room's and the whole
//! image's relative MSE, which a few bright pixels dominate, are judged too.
//! The run's parts:
//!
//! - the slide comparison at slide size, both scenes: error against time
//!   over replicates, efficiency 1/(MSE·t) ratios, images at equal time and
//!   error maps;
//! - ergodicity (slide 57): PSSMLT without large steps, by the regions of
//!   the image it leaves dark;
//! - the scales the door verdict depends on: film resolution and door gap;
//! - the sweeps of s2 and p_large (PSSMLT's error at equal work, and its
//!   efficiency against path tracing).
//!
//! PSSMLT here mutates path-traced camera paths (not Veach's bidirectional
//! MLT of the slides) and weights large steps without Kelemen's MIS.

mod draw;
mod judge;
mod metrics;
mod setting;
mod study;

use serde::{Deserialize, Serialize};

use metro::artefact::Image;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::light::pssmlt::{BOOTSTRAP, CHAINS, P_LARGE, S1, S2};
use metro::light::scene::DOOR_WIDTH;
use metro::light::{DEFAULT_GAP, PssmltParams};
use metro::params::{in_range, left_open, list, open, positive, probability};
use metro::report::Report;
use metro::verdict::Claim;

use metrics::Regions;
pub use setting::{Method, Scene, Setting};
use study::{Budget, Plan, ReferenceFacts, Study};

metro::params! {
    /// Parameters of `light-transport`.
    pub struct Params (quick) {
        /// Film width of the slide comparison (Veach's images on slides
        /// 58–61 are about 400 pixels wide); every film is 4:3.
        width: usize = if quick { 96 } else { 384 }, in_range(16, 2048);
        /// Gap between the door's free edge and its jamb (the door is 0.4
        /// wide): 0.02 is a door barely open.
        gap: f64 = DEFAULT_GAP, left_open(0.0, DOOR_WIDTH);
        /// Path-traced samples per pixel of one run (its last checkpoint).
        pt_spp: usize = if quick { 8 } else { 16 }, in_range(1, 65_536);
        /// PSSMLT mutations per pixel of one run, for about the time of
        /// `pt_spp` path-traced samples: the throughputs measured on this
        /// machine (path tracing 2.0e6 samples/s, PSSMLT 1.48e6 mutations/s
        /// on 2 threads) give 16 × 1.48/2.0 ≈ 12, less the bootstrap's time.
        /// The efficiency ratios use the measured times, not this ratio.
        mutations_per_pixel: f64 = if quick { 5.5 } else { 11.0 }, positive();
        /// Checkpoints of each run, each half the work of the next. With 4,
        /// the last decade of work over which each efficiency is fitted holds
        /// every checkpoint of both methods (PSSMLT's work counts its
        /// bootstrap), so both are fitted over the same fractions of their runs.
        checkpoints: usize = 4, in_range(2, 12);
        /// Independent replicates of each method at the slide's setting.
        replicates: usize = if quick { 4 } else { 6 }, in_range(2, 10_000);
        /// Samples per pixel of every reference (path tracing with next-event
        /// estimation), made of two independent halves whose difference
        /// measures the reference's own error, which is subtracted.
        reference_spp: usize = if quick { 128 } else { 256 }, in_range(2, 1 << 20);
        /// Kelemen's smallest small-step size s1 (unit-cube units).
        s1: f64 = S1, open(0.0, 1.0);
        /// Kelemen's largest small-step size s2.
        s2: f64 = S2, left_open(0.0, 1.0);
        /// Probability of a large step (Kelemen's and pbrt's 0.3).
        p_large: f64 = P_LARGE, probability();
        /// Uniform paths of PSSMLT's bootstrap: b̂ and slide 37's resampled
        /// start (pbrt's 100,000).
        bootstrap: usize = if quick { 20_000 } else { BOOTSTRAP }, in_range(1, 100_000_000);
        /// PSSMLT chains per run, each with its own film.
        chains: usize = CHAINS, in_range(1, 4096);
        /// Film widths of the resolution sweep (`door` at `gap`), besides
        /// `width` and `sweep_width`.
        widths: Vec<usize> = if quick { vec![] } else { vec![128, 256, 512] },
            list(0, 8, in_range(16, 2048));
        /// Film width of the gap, s2 and p_large sweeps.
        sweep_width: usize = if quick { 64 } else { 192 }, in_range(16, 2048);
        /// Door gaps of the gap sweep (at `sweep_width`), besides `gap`.
        gaps: Vec<f64> = if quick { vec![0.05] } else { vec![0.005, 0.05, 0.2] },
            list(0, 8, left_open(0.0, DOOR_WIDTH));
        /// Largest small-step sizes s2 of the s2 sweep (slide 43's study in
        /// primary sample space), at `p_large`; s2 = s1 is a fixed size.
        s2_sweep: Vec<f64> = if quick {
            vec![1.0 / 1024.0, 1.0 / 64.0, 1.0]
        } else {
            vec![1.0 / 1024.0, 1.0 / 256.0, 1.0 / 64.0, 1.0 / 16.0, 1.0 / 4.0, 1.0]
        }, list(3, 12, left_open(0.0, 1.0));
        /// Large-step probabilities of the p_large sweep, at `s2`.
        p_large_sweep: Vec<f64> = if quick {
            vec![0.0, 0.3, 1.0]
        } else {
            vec![0.0, 0.03, 0.1, 0.3, 0.6, 1.0]
        }, list(3, 12, probability());
        /// Independent replicates of each method in the sweeps.
        sweep_replicates: usize = if quick { 3 } else { 6 }, in_range(2, 10_000);
        /// ε of the per-pixel metric as a fraction of the camera room's mean
        /// reference luminance: (Y − R)²/(R² + ε²) stays finite on black pixels.
        pixel_floor: f64 = 0.1, positive();
        /// Tiles across the film for the regions of the ergodicity study
        /// (rows keep them square).
        tile_columns: usize = 16, in_range(1, 256);
        /// A tile is lit when its reference luminance is at least this
        /// fraction of the image's mean.
        lit_tile: f64 = 0.1, positive();
        /// A run misses a lit tile when its estimate there is below this
        /// fraction of the reference's.
        missed_tile: f64 = 0.1, open(0.0, 1.0);
        /// "Not ergodic in practice": on average more than this fraction of
        /// the lit tiles missed.
        not_ergodic_above: f64 = 0.05, open(0.0, 1.0);
        /// "Ergodic": on average fewer than this fraction of lit tiles missed.
        ergodic_below: f64 = 0.01, open(0.0, 1.0);
        /// "Path tracing beats or matches PSSMLT" on `open`: PSSMLT's
        /// efficiency at most 1 + this times path tracing's.
        match_tolerance: f64 = 0.1, in_range(0.0, 1.0);
    }
    check(p) {
        for w in std::iter::once(&p.width).chain(&p.widths).chain(std::iter::once(&p.sweep_width)) {
            if w % 4 != 0 {
                return Err(format!("film widths must be multiples of 4 (films are 4:3), got {w}"));
            }
        }
        if p.s2 < p.s1 {
            return Err(format!("s2 must be >= s1 = {}, got {}", p.s1, p.s2));
        }
        if let Some(s) = p.s2_sweep.iter().find(|&&s| s < p.s1) {
            return Err(format!("every s2_sweep value must be >= s1 = {}, got {s}", p.s1));
        }
        if p.ergodic_below > p.not_ergodic_above {
            return Err("ergodic_below must be <= not_ergodic_above".into());
        }
        Ok(())
    }
}

impl Params {
    /// PSSMLT's parameters of this run (the rest are the machinery's defaults).
    fn pssmlt(&self) -> PssmltParams {
        PssmltParams {
            s1: self.s1,
            s2: self.s2,
            p_large: self.p_large,
            bootstrap: self.bootstrap,
            chains: self.chains,
            ..PssmltParams::default()
        }
    }

    /// PSSMLT with this run's s2 and p_large.
    pub fn default_method(&self) -> Method {
        Method::Pssmlt {
            s2: self.s2,
            p_large: self.p_large,
        }
    }

    /// PSSMLT without large steps.
    pub fn no_large_steps(&self) -> Method {
        Method::Pssmlt {
            s2: self.s2,
            p_large: 0.0,
        }
    }

    /// The slide's setting of a scene.
    pub fn main(&self, scene: Scene) -> Setting {
        Setting::new(scene, self.width, self.gap)
    }

    /// `door` at the sweeps' width and `gap`.
    pub fn sweep_setting(&self) -> Setting {
        Setting::new(Scene::Door, self.sweep_width, self.gap)
    }

    /// Every setting with its methods and replicates, each setting once.
    fn plan(&self) -> Vec<(Setting, Vec<Method>, usize)> {
        let (pt, mlt) = (Method::Pt, self.default_method());
        let mut sweep_methods = vec![pt, mlt];
        sweep_methods.extend(self.s2_sweep.iter().map(|&s2| Method::Pssmlt {
            s2,
            p_large: self.p_large,
        }));
        sweep_methods.extend(self.p_large_sweep.iter().map(|&p_large| Method::Pssmlt {
            s2: self.s2,
            p_large,
        }));
        let mut wanted = vec![
            (
                self.main(Scene::Door),
                vec![pt, mlt, self.no_large_steps()],
                self.replicates,
            ),
            (self.main(Scene::Open), vec![pt, mlt], self.replicates),
            (self.sweep_setting(), sweep_methods, self.sweep_replicates),
        ];
        for &w in &self.widths {
            wanted.push((
                Setting::new(Scene::Door, w, self.gap),
                vec![pt, mlt],
                self.sweep_replicates,
            ));
        }
        for &g in &self.gaps {
            wanted.push((
                Setting::new(Scene::Door, self.sweep_width, g),
                vec![pt, mlt],
                self.sweep_replicates,
            ));
        }
        let mut plan: Vec<(Setting, Vec<Method>, usize)> = Vec::new();
        for (s, methods, reps) in wanted {
            let i = match plan.iter().position(|e| e.0 == s) {
                Some(i) => i,
                None => {
                    plan.push((s, Vec::new(), 0));
                    plan.len() - 1
                }
            };
            let entry = &mut plan[i];
            for m in methods {
                if !entry.1.contains(&m) {
                    entry.1.push(m);
                }
            }
            entry.2 = entry.2.max(reps);
        }
        plan
    }
}

/// Everything `light-transport` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Each setting's reference: its own error, regions, luminance.
    pub references: Vec<ReferenceFacts>,
    /// Every method's replicates on every setting.
    pub studies: Vec<Study>,
    /// The slide comparison's images: each scene's reference and the last
    /// image of replicate 0 of each method, at equal time.
    pub images: Vec<Image>,
}

impl Measurements {
    pub fn study(&self, setting: Setting, method: Method) -> Option<&Study> {
        self.studies
            .iter()
            .find(|s| s.setting == setting && s.method == method)
    }
    pub fn facts(&self, setting: Setting) -> Option<&ReferenceFacts> {
        self.references.iter().find(|r| r.setting == setting)
    }
    pub fn image(&self, name: &str) -> Option<&Image> {
        self.images.iter().find(|i| i.name == name)
    }
}

/// The name of a kept image: `door_reference`, `door_pt`, `door_pssmlt`,
/// `door_pssmlt_p0`.
pub fn image_name(scene: Scene, what: &str) -> String {
    format!("{}_{what}", scene.name())
}

pub struct LightTransport;

impl Experiment for LightTransport {
    const NAME: &'static str = "light-transport";
    const SLIDES: &'static str = "46–61";
    const SUMMARY: &'static str = "PSSMLT (Kelemen's small exponential steps and large steps in primary sample space) against path tracing with next-event estimation at equal time, on a room lit through a door barely open and on the same room lit from inside: images at equal time, error maps, error vs run time, efficiency ratios, ergodicity without large steps, the resolution and door-gap scales, and the s2 and p_large sweeps";
    type Params = Params;
    type Measurements = Measurements;

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let plan_list = p.plan();
        let total: usize = plan_list.iter().map(|(_, m, r)| m.len() * r).sum();
        let bar = ctx.progress(total as u64, Self::NAME);
        let seed = |label: &str| ctx.seed_for(label);
        let tick = || bar.inc(1);
        let plan = Plan {
            budget: Budget {
                pt_spp: p.pt_spp,
                mutations_per_pixel: p.mutations_per_pixel,
                checkpoints: p.checkpoints,
            },
            base: p.pssmlt(),
            reference_spp: p.reference_spp,
            pixel_floor: p.pixel_floor,
            regions: Regions {
                columns: p.tile_columns,
                lit: p.lit_tile,
                missed: p.missed_tile,
            },
            seed: &seed,
            tick: &tick,
        };
        let mut m = Measurements {
            references: Vec::new(),
            studies: Vec::new(),
            images: Vec::new(),
        };
        for (setting, methods, reps) in &plan_list {
            let out = study::run(*setting, methods, *reps, &plan)?;
            if [Scene::Door, Scene::Open]
                .iter()
                .any(|&s| *setting == p.main(s))
            {
                let sc = setting.scene;
                m.images.push(Image::from_film(
                    image_name(sc, "reference"),
                    &out.reference,
                ));
                for (method, film) in methods.iter().zip(&out.first) {
                    let what = if *method == Method::Pt {
                        "pt"
                    } else if *method == p.default_method() {
                        "pssmlt"
                    } else if *method == p.no_large_steps() {
                        "pssmlt_p0"
                    } else {
                        continue;
                    };
                    m.images.push(Image::from_film(image_name(sc, what), film));
                }
            }
            m.references.push(out.facts);
            m.studies.extend(out.studies);
        }
        bar.finish_and_clear();
        Ok(m)
    }

    fn judge(run: &RunOf<Self>) -> Vec<Claim> {
        judge::claims(run)
    }

    fn outside_regime(run: &RunOf<Self>) -> Vec<String> {
        let p = &run.params;
        vec![format!(
            "slides 60–61 compare path tracing at 210 samples per pixel with MLT at 100 mutations per pixel; \
             this run's budget is {} spp against {} mutations per pixel",
            p.pt_spp,
            metro::report::num(p.mutations_per_pixel)
        )]
    }

    fn draw(run: &RunOf<Self>, claims: &[Claim], report: &mut Report) -> Result<()> {
        draw::page(run, claims, report)
    }
}
