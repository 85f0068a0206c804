//! Slides 46–61: light transport in primary sample space. Kelemen et al.'s
//! PSSMLT (small exponential steps of every coordinate of u, large steps
//! that draw u afresh, slide 57) against stratified path tracing with
//! next-event estimation, in the set-up of Veach's door scene (slides
//! 60–61): the light in the next room, the door barely open, the camera
//! seeing only the camera room, a table and blocks in it.
//!
//! Veach's slides show images at equal time: path tracing at 210 samples
//! per pixel beside MLT at 100 mutations per pixel, the MLT image visibly
//! smoother across the room. The run's parts, each a lab-notebook step:
//!
//! - **the slide pair**: path tracing to 210 samples per pixel against
//!   PSSMLT to 100 mutations per pixel on a film 256 pixels wide, over
//!   replicates; the images of one replicate and their error maps;
//! - **the regime map**: budget (the checkpoints of one progressive run,
//!   1 to 128 samples per pixel, PSSMLT at the slides' mix of 100 mutations
//!   per 210 samples) × door gap × gap hidden / visible (`door_seen`, the
//!   counterexample whose camera sees the lit next room through the gap);
//! - **the film size**: the slide pair's film against the map's at the
//!   same work per pixel and per chain;
//! - **path tracing's home ground** (`open`: the light in the room);
//! - **ergodicity** (slide 57): PSSMLT without large steps, by the regions
//!   of the image it leaves dark.
//!
//! Errors are measured without a reference (see [`metrics`]): both methods
//! are unbiased, so each one's MSE is its variance across runs.
//!
//! This PSSMLT mutates path-traced camera paths in primary sample space:
//! it is not Veach's MLT of the slides (bidirectional mutations, lens and
//! caustic perturbations, slides 49–54), and its large steps carry no MIS
//! weights.

pub(crate) mod analyse;
pub(crate) mod draw;
pub(crate) mod judge;
pub(crate) mod metrics;
pub(crate) mod setting;
pub(crate) mod study;

use serde::{Deserialize, Serialize};

use metro::artefact::Image;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::light::PssmltParams;
use metro::light::mutation::{P_LARGE, S1, S2};
use metro::params::{in_range, left_open, list, open, positive, probability};
use metro::render::quad_scene::{DEFAULT_GAP, DOOR_WIDTH};
use metro::report::Report;
use metro::verdict::Claim;

use metrics::Regions;
pub use setting::{Budget, Method, Scene, Setting};
use study::{Facts, Plan, Scaling, Shown, Study};

/// The slides' mix: 100 MLT mutations per pixel in the time of 210
/// path-traced samples per pixel (slides 60–61).
pub const SLIDES_MIX: f64 = 100.0 / 210.0;

metro::params! {
    /// Parameters of `light-transport`.
    pub struct Params (quick) {
        /// Film width of the slide pair (Veach's images on slides 58–61 are
        /// about 400 pixels wide; `--set width=384` gives that size). Every
        /// film is 4:3. PSSMLT's small step is fixed in primary-sample
        /// units, so the film itself changes the answer below about 160
        /// pixels: the slide pair is judged at 256 or more.
        width: usize = if quick { 64 } else { 256 }, in_range(16, 2048);
        /// Gap between the door's free edge and its jamb (the door is 0.4
        /// wide): 0.02 is a door barely open.
        gap: f64 = DEFAULT_GAP, left_open(0.0, DOOR_WIDTH);
        /// Checkpoints of the slide pair's path tracing, cumulative samples
        /// per pixel; the last is the slides' 210. PSSMLT's checkpoints are
        /// `mutations_per_spp` × these, so its last is 100 mutations per pixel.
        pt_spp: Vec<usize> = if quick { vec![2, 4, 8] } else { vec![16, 32, 64, 128, 210] },
            list(2, 16, in_range(1, 65_536));
        /// PSSMLT mutations per pixel per path-traced sample per pixel at
        /// each checkpoint: the slides' 100/210. A PSSMLT mutation here costs
        /// about as much as a path-traced sample (Veach's MLT mutation, about
        /// twice), so at this mix PSSMLT's runs are the shorter; the
        /// efficiency ratios use the measured times, so this sets where on
        /// the budget axis each run stops, not who wins.
        mutations_per_spp: f64 = SLIDES_MIX, positive();
        /// Independent replicates of each method in the slide pair (their
        /// spread is the error; 4 give a jackknife over 4 runs a method).
        replicates: usize = if quick { 3 } else { 4 }, in_range(3, 10_000);
        /// Kelemen's smallest small-step size s1 (unit-cube units).
        s1: f64 = S1, open(0.0, 1.0);
        /// Kelemen's largest small-step size s2.
        s2: f64 = S2, left_open(0.0, 1.0);
        /// Probability of a large step (Kelemen's and pbrt's 0.3).
        p_large: f64 = P_LARGE, probability();
        /// PSSMLT's bootstrap paths (b̂ and slide 37's resampled start) per
        /// pixel: 1% of the slide pair's work, 1.6% of the map's at 128 spp.
        bootstrap_per_pixel: f64 = 1.0, positive();
        /// Pixels per PSSMLT chain: chains grow with the film, so a larger
        /// film at equal mutations per pixel has equal mutations per chain
        /// (32 chains at 256×192).
        pixels_per_chain: f64 = 1536.0, positive();
        /// Film width of the regime map and the ergodicity study.
        map_width: usize = if quick { 48 } else { 160 }, in_range(16, 2048);
        /// Film width of `open` (runs to the map's budget): its verdict needs
        /// no large film, and the time goes to the door.
        open_width: usize = if quick { 48 } else { 96 }, in_range(16, 2048);
        /// Door gaps of the regime map (rows).
        map_gaps: Vec<f64> = if quick { vec![0.02, 0.2] } else { vec![0.005, 0.02, 0.05, 0.2] },
            list(2, 8, left_open(0.0, DOOR_WIDTH));
        /// Checkpoints of the regime map's runs (columns), path-traced samples
        /// per pixel; PSSMLT's are `mutations_per_spp` × these.
        map_spp: Vec<usize> = if quick { vec![1, 2, 4, 8] } else { vec![1, 2, 4, 8, 16, 32, 64, 128] },
            list(2, 16, in_range(1, 65_536));
        /// Replicates of each method in every map cell, `open` and the
        /// ergodicity study.
        sweep_replicates: usize = if quick { 3 } else { 4 }, in_range(3, 10_000);
        /// The budget (samples per pixel, a checkpoint of both `pt_spp` and
        /// `map_spp`) at which the slide pair's film and the map's are compared.
        film_spp: usize = if quick { 8 } else { 128 }, in_range(1, 65_536);
        /// ε of the per-pixel metric as a fraction of the camera room's mean
        /// luminance: darker pixels' errors count as absolute errors there.
        pixel_floor: f64 = 0.25, positive();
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
        for w in [p.width, p.map_width, p.open_width] {
            if w % 4 != 0 {
                return Err(format!("film widths must be multiples of 4 (films are 4:3), got {w}"));
            }
        }
        for (name, v) in [("pt_spp", &p.pt_spp), ("map_spp", &p.map_spp)] {
            if v.windows(2).any(|w| w[0] >= w[1]) {
                return Err(format!("{name} must be strictly ascending, got {v:?}"));
            }
        }
        if !p.pt_spp.contains(&p.film_spp) || !p.map_spp.contains(&p.film_spp) {
            return Err(format!(
                "film_spp = {} must be a checkpoint of both pt_spp and map_spp",
                p.film_spp
            ));
        }
        if !p.map_gaps.contains(&p.gap) {
            return Err(format!("map_gaps must contain gap = {}", p.gap));
        }
        if p.s2 < p.s1 {
            return Err(format!("s2 must be >= s1 = {}, got {}", p.s1, p.s2));
        }
        if p.ergodic_below > p.not_ergodic_above {
            return Err("ergodic_below must be <= not_ergodic_above".into());
        }
        Ok(())
    }
}

/// What one part of the plan renders.
struct Part {
    setting: Setting,
    budget: Budget,
    methods: Vec<Method>,
    replicates: usize,
    /// The file-name prefix of the images kept, if any.
    images: Option<&'static str>,
}

impl Params {
    /// PSSMLT's parameters of this run (bootstrap and chains per film).
    fn pssmlt(&self) -> PssmltParams {
        PssmltParams {
            s1: self.s1,
            s2: self.s2,
            p_large: self.p_large,
            ..PssmltParams::default()
        }
    }

    /// The slide pair's setting.
    pub fn slide(&self) -> Setting {
        Setting::new(Scene::Door, self.width, self.gap)
    }

    /// A cell row of the regime map.
    pub fn map_setting(&self, scene: Scene, gap: f64) -> Setting {
        Setting::new(scene, self.map_width, gap)
    }

    pub fn open(&self) -> Setting {
        Setting::new(Scene::Open, self.open_width, self.gap)
    }

    pub fn slide_budget(&self) -> Budget {
        Budget {
            spp: self.pt_spp.clone(),
            mutations_per_spp: self.mutations_per_spp,
        }
    }

    pub fn map_budget(&self) -> Budget {
        Budget {
            spp: self.map_spp.clone(),
            mutations_per_spp: self.mutations_per_spp,
        }
    }

    /// Every setting with its budget, methods and replicates.
    fn plan(&self) -> Vec<Part> {
        let both = vec![Method::Pt, Method::Pssmlt];
        let mut parts = vec![Part {
            setting: self.slide(),
            budget: self.slide_budget(),
            methods: both.clone(),
            replicates: self.replicates,
            images: Some(SLIDE_IMAGES),
        }];
        for scene in [Scene::Door, Scene::DoorSeen] {
            for &g in &self.map_gaps {
                let mut methods = both.clone();
                if scene == Scene::Door && g == self.gap {
                    methods.push(Method::PssmltNoLarge);
                }
                parts.push(Part {
                    setting: self.map_setting(scene, g),
                    budget: self.map_budget(),
                    methods,
                    replicates: self.sweep_replicates,
                    // At the slide's gap: the counterexample's images, and
                    // the ergodicity study's.
                    images: (g == self.gap).then_some(match scene {
                        Scene::Door => ERGODICITY_IMAGES,
                        _ => SEEN_IMAGES,
                    }),
                });
            }
        }
        parts.push(Part {
            setting: self.open(),
            budget: self.map_budget(),
            methods: both,
            replicates: self.sweep_replicates,
            images: None,
        });
        parts
    }
}

/// Everything `light-transport` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// What each setting's runs say about it (room share, ε, tiles).
    pub facts: Vec<Facts>,
    /// Every method's replicates on every setting.
    pub studies: Vec<Study>,
    /// The images shown and their errors against the pooled reference.
    pub shown: Vec<Shown>,
    /// Replicate 0's last image of each method, and the reference, of the
    /// settings whose images are shown.
    pub images: Vec<Image>,
}

impl Measurements {
    /// A study's outcome added; with `prefix`, its kept images under it.
    pub(crate) fn add(&mut self, out: study::Outcome, prefix: Option<&str>) {
        if let Some(prefix) = prefix {
            if let Some(reference) = &out.reference {
                self.images
                    .push(Image::from_film(image_name(prefix, "reference"), reference));
            }
            for (method, film) in &out.first {
                self.images
                    .push(Image::from_film(image_name(prefix, method.key()), film));
            }
        }
        self.facts.push(out.facts);
        self.studies.extend(out.studies);
        self.shown.extend(out.shown);
    }

    pub fn study(&self, setting: Setting, method: Method) -> Option<&Study> {
        self.studies
            .iter()
            .find(|s| s.setting == setting && s.method == method)
    }
    pub fn facts(&self, setting: Setting) -> Option<&Facts> {
        self.facts.iter().find(|r| r.setting == setting)
    }
    pub fn shown(&self, setting: Setting, method: Method) -> Option<&Shown> {
        self.shown
            .iter()
            .find(|s| s.setting == setting && s.method == method)
    }
    pub fn image(&self, name: &str) -> Option<&Image> {
        self.images.iter().find(|i| i.name == name)
    }
}

/// Prefixes of the kept images: the slide pair's, the counterexample's
/// (`door_seen` on the map's film) and the ergodicity study's (`door` on the
/// map's film, with PSSMLT without large steps).
pub const SLIDE_IMAGES: &str = "door";
pub const SEEN_IMAGES: &str = "door_seen";
pub const ERGODICITY_IMAGES: &str = "ergodicity";

/// The name of a kept image: `door_reference`, `door_pt`, `door_pssmlt`,
/// `ergodicity_pssmlt_p0`, …
pub fn image_name(prefix: &str, what: &str) -> String {
    format!("{prefix}_{what}")
}

pub struct LightTransport;

impl Experiment for LightTransport {
    const NAME: &'static str = "light-transport";
    const SLIDES: &'static str = "46–61";
    const SUMMARY: &'static str = "PSSMLT (Kelemen's small exponential steps and large steps in primary sample space, over unidirectional path tracing) against path tracing with next-event estimation at equal time, in Veach's door scene (the light in the next room, the door barely open, the camera seeing only the camera room): the slides' 210 spp against 100 mutations per pixel at 256 px over replicates with images and error maps, the regime map of budget × door gap × gap hidden/visible, film size, path tracing's home ground, ergodicity without large steps";
    type Params = Params;
    type Measurements = Measurements;
    type Analysis = analyse::Analysis;

    fn work(p: &Params) -> Option<f64> {
        // Camera paths: each method's replicates at every budget, the map's
        // cells and the open scene's film; films are 4:3.
        let px = |w: usize| (w * w * 3 / 4) as f64;
        let spp: f64 = p.pt_spp.iter().map(|&n| n as f64).sum();
        let map_spp: f64 = p.map_spp.iter().map(|&n| n as f64).sum();
        Some(
            px(p.width) * p.replicates as f64 * spp * (1.0 + p.mutations_per_spp)
                + px(p.map_width)
                    * p.map_gaps.len() as f64
                    * 2.0
                    * p.sweep_replicates as f64
                    * map_spp
                    * (1.0 + p.mutations_per_spp)
                + (px(p.open_width) + px(p.map_width)) * p.film_spp as f64,
        )
    }

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let parts = p.plan();
        let total: usize = parts.iter().map(|x| x.methods.len() * x.replicates).sum();
        let bar = ctx.progress(total as u64, Self::NAME);
        let seed = |label: &str| ctx.seed_for(label);
        let tick = || bar.inc(1);
        let plan = Plan {
            base: p.pssmlt(),
            scaling: Scaling {
                bootstrap_per_pixel: p.bootstrap_per_pixel,
                pixels_per_chain: p.pixels_per_chain,
            },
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
            facts: Vec::new(),
            studies: Vec::new(),
            shown: Vec::new(),
            images: Vec::new(),
        };
        for part in &parts {
            let out = study::run(
                part.setting,
                &part.budget,
                &part.methods,
                part.replicates,
                part.images.is_some(),
                &plan,
            )?;
            m.add(out, part.images);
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
        let mut v = Vec::new();
        let last = p.pt_spp.last().copied().unwrap_or(0);
        if last < 200 || p.width < 256 {
            v.push(format!(
                "slides 60–61 compare path tracing at 210 samples per pixel with MLT at 100 mutations per pixel on a film about 400 pixels wide; \
                 this run's slide pair is {} spp against {} mutations per pixel at {} pixels wide",
                last,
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
