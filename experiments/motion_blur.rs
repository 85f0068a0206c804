//! Slides 38–43: Metropolis sampling of the image contribution function
//! `I_j = ∫ h_j(u,v) L(u,v,t) du dv dt` of a scene with motion blur, against
//! distribution ray tracing with stratified samples.
//!
//! The scene (`Scene::default_motion_blur`) is mostly dark: five small, very
//! bright emissive balls move across the frame during the shutter at
//! different speeds and in different directions and leave streaks (where
//! samples ∝ luminance should pay off), above a dim floor lit by a point
//! light (where they should not: Metropolis puts few samples there).
//! Metropolis samples `x = (u, v, t) ∝ Y(L(x))` with slide 41's two
//! symmetric mutations — a completely new `(u, v, t)`, and a perturbation of
//! `u, v` by up to ±8 pixels and `t` by up to ±0.01 — and splats expected
//! values; `b = ∫ Y dΩ` comes from stratified standard Monte Carlo, whose
//! samples are also the start-up candidates (`metro::image_mlt`). Every
//! method is replicated over independent seeds and measured against a long
//! stratified reference at the same checkpoints of total camera samples:
//! RMSE of the luminance for the whole image and for its bright (streak) and
//! dim (floor) regions, against samples and wall-clock time.
//!
//! Then: slide 43's two parameter studies; the regime map — slide 42's
//! bright-region MSE ratio over film resolution (the balls' size in pixels
//! against the fixed ±8 px step) × time step; the mechanism (acceptance of
//! the perturbation's `(u, v)` and `t` parts on their own, travel along a
//! streak per 1,000 steps); and, beyond the lecture, the perturbation that
//! follows the motion, `Δ(u, v) = v·Δt + ε`.

use serde::{Deserialize, Serialize};

use crate::image::draw::{self, mean_cell};
use crate::image::study::{ReferenceInfo, mean_luminance};
use crate::image::{ImageSetup, ImageStudy, MethodRuns, Region, RunRecord};
use metro::artefact::Image;
use metro::curve::{efficiency_ratio, off_regime, vs_time};
use metro::engine::Mutation;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::image_mlt::{Follow, Local, MechanismSummary, MotionField, Strategy, measure_mechanism};
use metro::params::{ParamSet, in_range, left_open, list, positive, table};
use metro::plot::{Corner, Line, LineChart, RatioMap, format_number as short};
use metro::render::Scene;
use metro::report::{Report, num};
use metro::stats::Estimate;
use metro::stats::interval::{self, ratio_of_means};
use metro::verdict::{Claim, Test};

metro::params! {
    /// Parameters of `motion-blur`.
    pub struct Params (quick) {
        /// The set-up shared with `exponential-mutation`: film, filter,
        /// budgets, replicates, start-up, p_new, regions, exposure.
        setup: ImageSetup = ImageSetup::defaults(quick), table();
        /// Slide 41's perturbation: u and v by up to ± du pixels…
        du: f64 = 8.0, positive();
        /// …and t by up to ± dt (a fraction of the shutter).
        dt: f64 = 0.01, left_open(0.0, 1.0);
        /// Slide 43 left ("many rejections"): ± big_du pixels…
        big_du: f64 = 80.0, positive();
        /// …and ± big_dt.
        big_dt: f64 = 0.5, left_open(0.0, 1.0);
        /// Slide 43 right ("didn't explore Ω well"): ± small_du pixels…
        small_du: f64 = 0.5, positive();
        /// …and ± small_dt.
        small_dt: f64 = 0.001, left_open(0.0, 1.0);
        /// Beyond the lecture, the perturbation that follows the motion:
        /// Δ(u, v) = v(x)·Δt + ε with ε within ± follow_du pixels…
        follow_du: f64 = 8.0, positive();
        /// …and Δt within ± follow_dt (ten times slide 41's: sliding along
        /// the motion is what makes a long time step affordable).
        follow_dt: f64 = 0.1, left_open(0.0, 1.0);
        /// Film widths of the regime map (height = 2/3 of the width): the
        /// balls' image size grows with the width while the step stays ± du
        /// pixels.
        regime_widths: Vec<usize> = if quick { vec![96, 144] } else { vec![144, 192, 288, 384, 576] },
            list(1, 12, in_range(24, 4096));
        /// Time steps of the regime map, and of the motion-following sweep
        /// at the set-up's size.
        regime_dts: Vec<f64> = if quick { vec![0.001, 0.01, 0.1] } else { vec![0.001, 0.01, 0.03, 0.1] },
            list(1, 12, left_open(0.0, 1.0));
        /// Replicates of each regime cell (intervals from Welch's t, which
        /// suits a few).
        regime_seeds: usize = if quick { 3 } else { 4 }, in_range(2, 1000);
        /// Diagnostic chains (the perturbation alone) of each mechanism case
        /// at the set-up's size…
        mechanism_chains: usize = if quick { 8 } else { 32 }, in_range(2, 1024);
        /// …and of each regime cell…
        regime_mechanism_chains: usize = 8, in_range(2, 1024);
        /// …and their steps.
        mechanism_steps: u64 = if quick { 5_000 } else { 25_000 }, in_range(1_000, 100_000_000);
        /// Steps of a travel window.
        travel_lag: u64 = 1000, in_range(1, 1_000_000);
        /// Second, brighter exposure that shows the dim floor's noise.
        dim_exposure: f64 = 12.0, positive();
    }
    check(p) {
        if p.mechanism_steps < 2 * p.travel_lag {
            return Err(format!(
                "mechanism_steps must be >= 2·travel_lag = {}, got {}",
                2 * p.travel_lag,
                p.mechanism_steps
            ));
        }
        Ok(())
    }
}

/// A diagnostic case: chains of one perturbation at one film size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MechanismCase {
    pub key: String,
    pub label: String,
    pub width: usize,
    /// The probe box (du, dt) whose parts are scored.
    pub probe: (f64, f64),
    pub chains: Vec<MechanismSummary>,
}

/// One film size of the regime map: its reference and stratified replicates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeScale {
    pub width: usize,
    pub height: usize,
    /// Mean image radius of the moving balls, px.
    pub ball_radius: f64,
    pub reference: ReferenceInfo,
    pub stratified: MethodRuns,
}

/// One cell of the regime map (or of the motion-following sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeCell {
    /// "perturb" (slide 41's box) or "follow".
    pub strategy: String,
    pub width: usize,
    pub dt: f64,
    pub runs: MethodRuns,
    pub mechanism: Vec<MechanismSummary>,
}

/// Everything `motion-blur` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub reference: ReferenceInfo,
    pub reference_image: Image,
    /// stratified, metropolis (slide 41), big, small (slide 43), follow.
    pub methods: Vec<MethodRuns>,
    pub mechanism: Vec<MechanismCase>,
    pub scales: Vec<RegimeScale>,
    pub regime: Vec<RegimeCell>,
}

impl Measurements {
    fn method(&self, key: &str) -> &MethodRuns {
        self.methods
            .iter()
            .find(|m| m.key == key)
            .expect("method measured")
    }
    fn case(&self, key: &str) -> &MechanismCase {
        self.mechanism
            .iter()
            .find(|c| c.key == key)
            .expect("mechanism case measured")
    }
    fn scale(&self, width: usize) -> Option<&RegimeScale> {
        self.scales.iter().find(|s| s.width == width)
    }
    fn cell(&self, strategy: &str, width: usize, dt: f64) -> Option<&RegimeCell> {
        self.regime
            .iter()
            .find(|c| c.strategy == strategy && c.width == width && c.dt == dt)
    }
    /// Bright-region MSE ratio Metropolis / stratified of a regime cell.
    fn cell_ratio(&self, strategy: &str, width: usize, dt: f64) -> Option<Estimate> {
        self.cell_ratio_at(strategy, width, dt, interval::LEVEL)
    }
    /// [`Measurements::cell_ratio`] at another two-sided level.
    fn cell_ratio_at(&self, strategy: &str, width: usize, dt: f64, level: f64) -> Option<Estimate> {
        let c = self.cell(strategy, width, dt)?;
        let s = self.scale(width)?;
        Some(interval::ratio_of_means_at(
            &c.runs.mse(Region::Bright),
            &s.stratified.mse(Region::Bright),
            level,
        ))
    }
}

pub struct MotionBlur;

/// One replicate of a method: (seed, name of the image to keep).
type Measure<'a> = dyn Fn(u64, Option<&str>) -> Result<RunRecord> + 'a;

fn height_for(width: usize) -> usize {
    (width * 2 / 3).max(8)
}

fn box_label(du: f64, dt: f64) -> String {
    format!("±{} px ±{} t", short(du), short(dt))
}

/// Per-chain values of a mechanism case.
fn per_chain(c: &[MechanismSummary], f: fn(&MechanismSummary) -> f64) -> Vec<f64> {
    c.iter().map(f).collect()
}

/// RMS travel along the streak per window (px), per chain (chains without a
/// counted window left out).
fn travel_px(c: &[MechanismSummary]) -> Vec<f64> {
    c.iter()
        .filter(|m| m.windows > 0)
        .map(|m| m.travel_px2.sqrt())
        .collect()
}

fn travel_frac(c: &[MechanismSummary]) -> Vec<f64> {
    c.iter()
        .filter(|m| m.windows > 0)
        .map(|m| m.travel_frac2.sqrt())
        .collect()
}

impl Experiment for MotionBlur {
    const NAME: &'static str = "motion-blur";
    const SLIDES: &'static str = "38–43";
    const SUMMARY: &'static str = "Metropolis over (u,v,t) with slide 41's new-sample + ±8 px/±0.01 t mutations vs stratified distribution ray tracing on a motion-blur scene, replicated: error vs samples and time by region, slide 43's step-size studies, the regime map over resolution × time step, the mechanism (acceptance of the u,v and t parts, travel along a streak) and a motion-following perturbation";
    type Params = Params;
    type Measurements = Measurements;

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let s = &p.setup;
        let study = ImageStudy::new(s, s.width, s.height, ctx.seed)?;
        let scene = &study.scene;
        let n_main = 5 * s.seeds as u64 + 4;
        let n_regime = (p.regime_widths.len() as u64 + 1) * (1 + p.regime_dts.len() as u64);
        let bar = ctx.progress(n_main + n_regime, Self::NAME);

        // --- Slide 42 and 43, and the motion-following perturbation, at the
        // set-up's size: every method over `seeds` replicates.
        // Replicates are measured in rounds (seed i of every method, then
        // seed i + 1), so a change in the machine's load during the run
        // falls on every method alike and not on one method's timings.
        let fixed = |du: f64, dt: f64| Strategy::new(scene, s.p_new, Local::Fixed { du, dt });
        let follow = Follow::new(scene, s.p_new, p.follow_du, p.follow_dt);
        let cases: [(&str, String, Vec<String>, &Measure); 5] = [
            (
                "stratified",
                "stratified".into(),
                Vec::new(),
                &|seed, img| Ok(study.stratified(&study.spps, seed, img)),
            ),
            (
                "metropolis",
                format!("Metropolis {} (slide 41)", box_label(p.du, p.dt)),
                fixed(p.du, p.dt).kind_names(),
                &|seed, img| study.metropolis(&fixed(p.du, p.dt), &study.marks, seed, img),
            ),
            (
                "big",
                format!(
                    "Metropolis {} (slide 43 left)",
                    box_label(p.big_du, p.big_dt)
                ),
                fixed(p.big_du, p.big_dt).kind_names(),
                &|seed, img| study.metropolis(&fixed(p.big_du, p.big_dt), &study.marks, seed, img),
            ),
            (
                "small",
                format!(
                    "Metropolis {} (slide 43 right)",
                    box_label(p.small_du, p.small_dt)
                ),
                fixed(p.small_du, p.small_dt).kind_names(),
                &|seed, img| {
                    study.metropolis(&fixed(p.small_du, p.small_dt), &study.marks, seed, img)
                },
            ),
            (
                "follow",
                format!(
                    "Metropolis following the motion, v·Δt ± {} px, Δt ±{} t",
                    short(p.follow_du),
                    short(p.follow_dt)
                ),
                follow.kind_names(),
                &|seed, img| study.metropolis(&follow, &study.marks, seed, img),
            ),
        ];
        let mut methods: Vec<MethodRuns> = cases
            .iter()
            .map(|(key, label, kinds, _)| MethodRuns {
                key: key.to_string(),
                label: label.clone(),
                kinds: kinds.clone(),
                runs: Vec::new(),
            })
            .collect();
        for i in 0..s.seeds {
            for ((key, _, _, run), method) in cases.iter().zip(&mut methods) {
                let seed = ctx.seed_for(&format!("{key} #{i}"));
                method.runs.push(run(seed, (i == 0).then_some(key))?);
                bar.inc(1);
            }
        }

        // --- The mechanism at the set-up's size: the perturbations alone.
        let mut mechanism = Vec::new();
        let probe_cases: [(&str, String, (f64, f64)); 3] = [
            ("metropolis", box_label(p.du, p.dt), (p.du, p.dt)),
            ("big", box_label(p.big_du, p.big_dt), (p.big_du, p.big_dt)),
            (
                "small",
                box_label(p.small_du, p.small_dt),
                (p.small_du, p.small_dt),
            ),
        ];
        for (key, label, probe) in probe_cases {
            let m = Strategy::new(
                scene,
                0.0,
                Local::Fixed {
                    du: probe.0,
                    dt: probe.1,
                },
            );
            let chains = measure_mechanism(
                scene,
                &m,
                probe,
                p.mechanism_chains,
                p.mechanism_steps,
                p.travel_lag,
                ctx.seed_for(&format!("mechanism {key}")),
            )?;
            mechanism.push(MechanismCase {
                key: key.into(),
                label,
                width: s.width,
                probe,
                chains,
            });
            bar.inc(1);
        }
        let chains = measure_mechanism(
            scene,
            &Follow::new(scene, 0.0, p.follow_du, p.follow_dt),
            (p.du, p.dt),
            p.mechanism_chains,
            p.mechanism_steps,
            p.travel_lag,
            ctx.seed_for("mechanism follow"),
        )?;
        mechanism.push(MechanismCase {
            key: "follow".into(),
            label: format!(
                "follow the motion, v·Δt ± {} px, Δt ±{} t",
                short(p.follow_du),
                short(p.follow_dt)
            ),
            width: s.width,
            probe: (p.du, p.dt),
            chains,
        });
        bar.inc(1);

        // --- The regime map: slide 41's ± du px box over film widths × time
        // steps, each at the set-up's spp, against stratified at that width.
        // At the set-up's size, a cell that is a configuration measured
        // above reuses those replicates (and their mechanism chains).
        let without_images = |x: &MethodRuns| MethodRuns {
            runs: x
                .runs
                .iter()
                .map(|r| RunRecord {
                    image: None,
                    ..r.clone()
                })
                .collect(),
            ..x.clone()
        };
        let reused = |key: &str| {
            let x = methods
                .iter()
                .find(|m| m.key == key)
                .expect("measured above");
            let c = mechanism
                .iter()
                .find(|c| c.key == key)
                .expect("measured above");
            (without_images(x), c.chains.clone())
        };
        let mut scales = Vec::new();
        let mut regime = Vec::new();
        let mut widths = p.regime_widths.clone();
        if !widths.contains(&s.width) {
            widths.push(s.width);
        }
        for &w in &widths {
            let main_size = w == s.width;
            let owned;
            let st = if main_size {
                &study
            } else {
                owned = ImageStudy::new(s, w, height_for(w), ctx.seed)?;
                &owned
            };
            let stratified = if main_size {
                without_images(&methods[0])
            } else {
                let runs = (0..p.regime_seeds)
                    .map(|i| {
                        st.stratified(
                            &[s.spp],
                            ctx.seed_for(&format!("regime {w} stratified #{i}")),
                            None,
                        )
                    })
                    .collect();
                MethodRuns {
                    key: format!("regime {w} stratified"),
                    label: "stratified".into(),
                    kinds: Vec::new(),
                    runs,
                }
            };
            let field = MotionField::of(&st.scene);
            scales.push(RegimeScale {
                width: w,
                height: st.scene.height(),
                ball_radius: field.movers.iter().map(|m| m.mean_radius()).sum::<f64>()
                    / field.movers.len().max(1) as f64,
                reference: st.info,
                stratified,
            });
            bar.inc(1);
            let on_map = p.regime_widths.contains(&w);
            for &dt in &p.regime_dts {
                let strategies: &[&str] = match (on_map, main_size) {
                    (true, true) => &["perturb", "follow"],
                    (true, false) => &["perturb"],
                    _ => &["follow"],
                };
                for &strategy in strategies {
                    let follow = strategy == "follow";
                    let same_as_main = main_size
                        && if follow {
                            dt == p.follow_dt
                        } else {
                            dt == p.dt
                        };
                    let (runs, mech) = if same_as_main {
                        reused(if follow { "follow" } else { "metropolis" })
                    } else {
                        let label = if follow {
                            format!(
                                "follow, v·Δt ± {} px, Δt ±{} t",
                                short(p.follow_du),
                                short(dt)
                            )
                        } else {
                            box_label(p.du, dt)
                        };
                        let key = format!("regime {strategy} {w} {dt}");
                        let one = [st.equal];
                        let seed = |i: usize| ctx.seed_for(&format!("{key} #{i}"));
                        let mech_seed = ctx.seed_for(&format!("{key} mechanism"));
                        let chains = p.regime_mechanism_chains;
                        if follow {
                            let f = Follow::new(&st.scene, s.p_new, p.follow_du, dt);
                            let runs = (0..p.regime_seeds)
                                .map(|i| st.metropolis(&f, &one, seed(i), None))
                                .collect::<Result<Vec<_>>>()?;
                            let alone = Follow::new(&st.scene, 0.0, p.follow_du, dt);
                            let mech = measure_mechanism(
                                &st.scene,
                                &alone,
                                (p.du, p.dt),
                                chains,
                                p.mechanism_steps,
                                p.travel_lag,
                                mech_seed,
                            )?;
                            let kinds = f.kind_names();
                            (
                                MethodRuns {
                                    key,
                                    label,
                                    kinds,
                                    runs,
                                },
                                mech,
                            )
                        } else {
                            let local = Local::Fixed { du: p.du, dt };
                            let b = Strategy::new(&st.scene, s.p_new, local);
                            let runs = (0..p.regime_seeds)
                                .map(|i| st.metropolis(&b, &one, seed(i), None))
                                .collect::<Result<Vec<_>>>()?;
                            let alone = Strategy::new(&st.scene, 0.0, local);
                            let mech = measure_mechanism(
                                &st.scene,
                                &alone,
                                (p.du, dt),
                                chains,
                                p.mechanism_steps,
                                p.travel_lag,
                                mech_seed,
                            )?;
                            let kinds = b.kind_names();
                            (
                                MethodRuns {
                                    key,
                                    label,
                                    kinds,
                                    runs,
                                },
                                mech,
                            )
                        }
                    };
                    regime.push(RegimeCell {
                        strategy: strategy.into(),
                        width: w,
                        dt,
                        runs,
                        mechanism: mech,
                    });
                    bar.inc(1);
                }
            }
        }
        bar.finish_and_clear();
        Ok(Measurements {
            reference: study.info,
            reference_image: Image::from_film("reference", &study.reference),
            methods,
            mechanism,
            scales,
            regime,
        })
    }

    fn judge(run: &RunOf<Self>) -> Vec<Claim> {
        let (p, m) = (&run.params, &run.measurements);
        let s = &p.setup;
        let (strat, mlt) = (m.method("stratified"), m.method("metropolis"));
        let (big, small, follow) = (m.method("big"), m.method("small"), m.method("follow"));
        let mut claims = Vec::new();
        let n = s.spp;

        // Slide 42 at the same total number of samples.
        let r_bright = ratio_of_means(&mlt.mse(Region::Bright), &strat.mse(Region::Bright));
        claims.push(Claim::new(
            format!("Slide 42, same total number of samples ({n} per pixel): Metropolis has lower MSE than stratified on the bright moving objects"),
            r_bright.below(1.0),
            format!(
                "bright-region RMSE {} vs {} (mean ± 95% over {} seeds each); estimate is the MSE ratio Metropolis / stratified",
                mean_cell(&mlt.rmse(Region::Bright)),
                mean_cell(&strat.rmse(Region::Bright)),
                s.seeds
            ),
        ));
        let r_dim = ratio_of_means(&mlt.mse(Region::Dim), &strat.mse(Region::Dim));
        claims.push(Claim::new(
            "Same total number of samples: Metropolis has higher MSE than stratified on the dim background",
            r_dim.above(1.0),
            format!(
                "dim-region RMSE {} vs {}; estimate is the MSE ratio Metropolis / stratified",
                mean_cell(&mlt.rmse(Region::Dim)),
                mean_cell(&strat.rmse(Region::Dim))
            ),
        ));
        // Equal run time: efficiency 1/(MSE·t).
        for (region, text, above) in [
            (
                Region::Bright,
                "Equal run time: Metropolis is more efficient (1/(MSE·t)) than stratified on the bright moving objects",
                true,
            ),
            (
                Region::Dim,
                "Equal run time: Metropolis is less efficient than stratified on the dim background",
                false,
            ),
            (
                Region::Whole,
                "Equal run time: Metropolis is more efficient than stratified over the whole image",
                true,
            ),
        ] {
            let (a, b) = (mlt.curve(region), strat.curve(region));
            let e = efficiency_ratio(&a, &b);
            let test = if above { e.above(1.0) } else { e.below(1.0) };
            claims.push(
                Claim::new(
                    text,
                    test.unless(off_regime(("Metropolis", &a), ("stratified", &b))),
                    format!(
                        "efficiency ratio Metropolis / stratified in the {} {}, each fitted over the last decade of its curve up to {n} samples per pixel",
                        region.name(),
                        e.show()
                    ),
                )
                .timed(),
            );
        }
        // Slide 43's parameter studies.
        let acc = |x: &MethodRuns| x.acceptance(1);
        // One claim per side of slide 43: acceptance against slide 41's
        // (below half for the big box, above for the small), image worse.
        let slide43 = |side: &str, label: String, what: &str, x: &MethodRuns, more: bool| {
            let r_acc = ratio_of_means(&acc(x), &acc(mlt));
            let r_whole = ratio_of_means(&x.mse(Region::Whole), &mlt.mse(Region::Whole));
            let parts = |level: f64| {
                let r_acc = interval::ratio_of_means_at(&acc(x), &acc(mlt), level);
                let r_whole = interval::ratio_of_means_at(
                    &x.mse(Region::Whole),
                    &mlt.mse(Region::Whole),
                    level,
                );
                let acceptance = if more {
                    r_acc.above(1.0)
                } else {
                    r_acc.below(0.5)
                };
                vec![acceptance, r_whole.above(1.0)]
            };
            Claim::every(
                format!("Slide 43 {side} ({label}): {what}"),
                parts,
                format!(
                    "perturbation acceptance {} vs {} (ratio {}); whole-image RMSE {} vs {} (MSE ratio {})",
                    mean_cell(&acc(x)),
                    mean_cell(&acc(mlt)),
                    r_acc.show(),
                    mean_cell(&x.rmse(Region::Whole)),
                    mean_cell(&mlt.rmse(Region::Whole)),
                    r_whole.show()
                ),
            )
        };
        claims.push(slide43(
            "left",
            box_label(p.big_du, p.big_dt),
            "many rejections — the perturbation is accepted less than half as often as slide 41's, and the image is worse",
            big,
            false,
        ));
        claims.push(slide43(
            "right",
            box_label(p.small_du, p.small_dt),
            "accepted more often, but does not explore Ω well — the image is worse than slide 41's",
            small,
            true,
        ));

        // The regime: where slide 42 holds.
        if let (Some(&w0), Some(lo), Some(hi)) = (
            p.regime_widths.iter().min(),
            m.cell_ratio("perturb", *p.regime_widths.iter().min().unwrap_or(&0), p.dt),
            m.cell_ratio("perturb", s.width, p.dt),
        ) {
            let r0 = m.scale(w0).map_or(f64::NAN, |x| x.ball_radius);
            let r1 = m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius);
            let parts = |level: f64| -> Vec<Test> {
                let at = |w: usize| m.cell_ratio_at("perturb", w, p.dt, level);
                match (at(w0), at(s.width)) {
                    (Some(lo), Some(hi)) => vec![lo.above(1.0), hi.below(1.0)],
                    _ => Vec::new(),
                }
            };
            claims.push(Claim::every(
                format!(
                    "Slide 42's bright-region win depends on the objects' size against the ±{} px step: at {} it fails at {w0} px wide (balls ≈ {} px in radius) and holds at the set-up's {} px (≈ {} px)",
                    short(p.du),
                    box_label(p.du, p.dt),
                    short(r0),
                    s.width,
                    short(r1)
                ),
                parts,
                format!(
                    "bright MSE ratio Metropolis / stratified {} at {w0} px and {} at {} px, over {} and {} seeds (regime map below)",
                    lo.show(),
                    hi.show(),
                    s.width,
                    lo.n,
                    hi.n
                ),
            ));
        }

        // The mechanism at the set-up's size.
        let c41 = &m.case("metropolis").chains;
        let d_parts: Vec<f64> = c41.iter().map(|c| c.accept_uv - c.accept_t).collect();
        claims.push(Claim::new(
            format!(
                "Why (measured): on the moving objects, the (u, v) part of slide 41's perturbation (±{} px) is accepted less often than its t part (±{} t)",
                short(p.du),
                short(p.dt)
            ),
            interval::mean(&d_parts).below(0.0),
            format!(
                "mean acceptance probability on the moving objects: (u, v) part {}, t part {}, both {}, over {} chains of {} steps; estimate is (u, v) − t",
                mean_cell(&per_chain(c41, |c| c.accept_uv)),
                mean_cell(&per_chain(c41, |c| c.accept_t)),
                mean_cell(&per_chain(c41, |c| c.accept_both)),
                c41.len(),
                p.mechanism_steps
            ),
        ));
        let cf = &m.case("follow").chains;
        let r_travel = ratio_of_means(&travel_frac(cf), &travel_frac(c41));
        claims.push(Claim::new(
            format!(
                "Beyond the lecture: the perturbation that follows the motion travels farther along the streaks per {} steps than slide 41's",
                p.travel_lag
            ),
            r_travel.above(1.0),
            format!(
                "RMS travel along the streak per {} steps, as a fraction of the streak's length: following {} ({} px), slide 41 {} ({} px), over {} chains each; estimate is their ratio (a chain that has forgotten where it was on the streak gives about 0.41, the RMS distance of two uniform points on a segment)",
                p.travel_lag,
                mean_cell(&travel_frac(cf)),
                mean_cell(&travel_px(cf)),
                mean_cell(&travel_frac(c41)),
                mean_cell(&travel_px(c41)),
                cf.len()
            ),
        ));
        let r_follow = ratio_of_means(&follow.mse(Region::Bright), &mlt.mse(Region::Bright));
        claims.push(Claim::new(
            "Beyond the lecture: at the same total number of samples, following the motion lowers the bright-region MSE below slide 41's perturbation's",
            r_follow.below(1.0),
            format!(
                "bright-region RMSE {} vs {}; estimate is the MSE ratio following / slide 41",
                mean_cell(&follow.rmse(Region::Bright)),
                mean_cell(&mlt.rmse(Region::Bright))
            ),
        ));
        let (cf_curve, c41_curve) = (follow.curve(Region::Bright), mlt.curve(Region::Bright));
        let e_follow = efficiency_ratio(&cf_curve, &c41_curve);
        claims.push(
            Claim::new(
                "Beyond the lecture: at equal run time too, following the motion is more efficient on the bright moving objects than slide 41's perturbation",
                e_follow
                    .above(1.0)
                    .unless(off_regime(("following", &cf_curve), ("slide 41", &c41_curve))),
                format!(
                    "efficiency ratio following / slide 41 in the bright region {} (median render time {} s vs {} s: its velocity field and transition densities cost time)",
                    e_follow.show(),
                    num(follow.seconds()),
                    num(mlt.seconds())
                ),
            )
            .timed(),
        );
        if let (Some(f), Some(b)) = (
            m.cell("follow", s.width, p.follow_dt),
            m.cell("perturb", s.width, p.follow_dt),
        ) {
            let r = ratio_of_means(&f.runs.mse(Region::Bright), &b.runs.mse(Region::Bright));
            let best = p
                .regime_dts
                .iter()
                .filter_map(|&dt| Some((dt, m.cell_ratio("perturb", s.width, dt)?)))
                .min_by(|a, b| a.1.value.total_cmp(&b.1.value));
            let vs = |strategy: &str, dt: f64| {
                m.cell_ratio(strategy, s.width, dt)
                    .map_or("—".into(), |e| e.show())
            };
            claims.push(Claim::new(
                format!(
                    "Beyond the lecture, why: at the same long time step ±{} t, following the motion has lower bright-region MSE than slide 41's box, which leaves the tube",
                    short(p.follow_dt)
                ),
                r.below(1.0),
                format!(
                    "bright MSE ratio following / box at ±{} t {} ({} seeds each, the regime cells at {} px); against stratified: following {}, the box {}, and the box at its best time step on the map (±{} t) {}",
                    short(p.follow_dt),
                    r.show(),
                    p.regime_seeds,
                    s.width,
                    vs("follow", p.follow_dt),
                    vs("perturb", p.follow_dt),
                    best.map_or("—".into(), |b| short(b.0)),
                    best.map_or("—".into(), |b| b.1.show())
                ),
            ));
        }
        claims
    }

    fn outside_regime(run: &RunOf<Self>) -> Vec<String> {
        let (w, full) = (run.params.setup.width, Params::defaults(false).setup.width);
        if w >= full {
            return Vec::new();
        }
        let r = run
            .measurements
            .scale(w)
            .map_or(f64::NAN, |x| x.ball_radius);
        vec![format!(
            "slide 42's bright-region claims at {w} px wide: the balls are ≈ {} px in radius against the ±{} px step, \
             the size at which the regime map below shows the win failing (slide grade is {full} px wide)",
            short(r),
            short(run.params.du)
        )]
    }

    fn draw(run: &RunOf<Self>, _claims: &[Claim], report: &mut Report) -> Result<()> {
        let (p, m) = (&run.params, &run.measurements);
        let s = &p.setup;
        let dir = report.dir().to_path_buf();
        let filter = metro::image_mlt::filter_from_radius(s.filter_radius);
        let reference = m.reference_image.to_film(filter);
        let scene = Scene::default_motion_blur(s.width, s.height);
        let crop = draw::streak_crop(&scene);
        let zoom = (384 / crop.2.max(1)).max(2) as u32;
        let emax = s.error_map_max;
        let (strat, mlt) = (m.method("stratified"), m.method("metropolis"));
        let img = |x: &MethodRuns| -> Option<metro::render::Film> {
            x.image().map(|i| i.to_film(filter))
        };

        // --- Images at native size.
        let mut shown = Vec::new();
        for x in &m.methods {
            let Some(f) = img(x) else { continue };
            let main = draw::png(&dir, &x.key, &f, s.exposure)?;
            let err = draw::error_png(&dir, &format!("error_{}", x.key), &f, &reference, emax)?;
            let dim = draw::png(&dir, &format!("{}_dim", x.key), &f, p.dim_exposure)?;
            let z = draw::zoom_png(&dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?;
            shown.push((x.key.clone(), main, err, dim, z));
        }
        let get = |key: &str| shown.iter().find(|x| x.0 == key).cloned();
        let img_ref = draw::png(&dir, "reference", &reference, s.exposure)?;
        let dim_ref = draw::png(&dir, "reference_dim", &reference, p.dim_exposure)?;
        let zoom_ref = draw::zoom_png(&dir, "reference_zoom", &reference, s.exposure, crop, zoom)?;

        // --- Curves: means over replicates with 95% bands.
        let threads = format!(
            "wall-clock run time of one render on {} threads (s)",
            run.threads
        );
        let mut region_time = LineChart::new(
            format!(
                "RMSE by region vs run time (mean of {} seeds, 95% band)",
                s.seeds
            ),
            threads.clone(),
            "RMSE of pixel luminance in the region",
        )
        .log_log()
        .legend_at(Corner::UpperRight);
        for (x, name) in [(strat, "stratified"), (mlt, "Metropolis (slide 41)")] {
            for region in [Region::Bright, Region::Dim] {
                let curve = x.curve(region).mean();
                let line = Line::mean_vs_time(format!("{name} — {}", region.name()), &curve);
                region_time = region_time.line(if region == Region::Dim {
                    line.dashed()
                } else {
                    line
                });
                report.series(
                    &format!(
                        "rmse_{}_vs_time:{}",
                        if region == Region::Dim {
                            "dim"
                        } else {
                            "bright"
                        },
                        x.key
                    ),
                    &vs_time(&curve),
                );
            }
        }
        let fig_region = region_time.save(&dir, "rmse_by_region_vs_time")?;
        let mut whole_time = LineChart::new(
            format!(
                "Whole-image RMSE vs run time (mean of {} seeds, 95% band)",
                s.seeds
            ),
            threads.clone(),
            "RMSE of pixel luminance",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        let mut bright_samples = LineChart::new(
            format!(
                "Bright-region RMSE vs camera samples (mean of {} seeds, 95% band)",
                s.seeds
            ),
            "camera samples (Metropolis: start-up included)",
            "RMSE of pixel luminance, bright streaks",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        for x in &m.methods {
            let whole = x.curve(Region::Whole).mean();
            whole_time = whole_time.line(Line::mean_vs_time(&x.label, &whole));
            let bright = x.curve(Region::Bright).mean();
            bright_samples = bright_samples.line(Line::mean_vs_steps(&x.label, &bright));
            report.series(&format!("rmse_vs_time:{}", x.key), &vs_time(&whole));
            report.series(
                &format!("rmse_bright_vs_samples:{}", x.key),
                &metro::curve::vs_steps(&bright),
            );
        }
        let fig_whole = whole_time.save(&dir, "rmse_vs_time")?;
        let fig_samples = bright_samples.save(&dir, "rmse_bright_vs_samples")?;

        // --- The regime map.
        let widths = &p.regime_widths;
        let dts = &p.regime_dts;
        let cells: Vec<Vec<Option<Estimate>>> = dts
            .iter()
            .map(|&dt| {
                widths
                    .iter()
                    .map(|&w| m.cell_ratio("perturb", w, dt))
                    .collect()
            })
            .collect();
        let mark = widths
            .iter()
            .position(|&w| w == s.width)
            .zip(dts.iter().position(|&d| d == p.dt))
            .map(|(c, r)| {
                (
                    r,
                    c,
                    format!("slide 41's setting at {}×{}", s.width, s.height),
                )
            });
        let map = RatioMap {
            title: format!(
                "Bright-region MSE ratio Metropolis / stratified at {} spp, ±{} px step",
                s.spp,
                short(p.du)
            ),
            x_label: "film width in pixels (ball radius in pixels)".into(),
            y_label: "time step ± dt (fraction of the shutter)".into(),
            columns: widths
                .iter()
                .map(|&w| {
                    let r = m.scale(w).map_or(f64::NAN, |x| x.ball_radius);
                    format!("{w} ({} px)", short(r))
                })
                .collect(),
            rows: dts.iter().map(|&d| format!("±{}", short(d))).collect(),
            cells: cells.clone(),
            mark,
        };
        let fig_map = map.save(&dir, "regime_map")?;
        for (r, &dt) in dts.iter().enumerate() {
            let pts: Vec<(f64, f64)> = widths
                .iter()
                .zip(&cells[r])
                .filter_map(|(&w, e)| e.map(|e| (w as f64, e.value)))
                .collect();
            report.series(&format!("regime_bright_mse_ratio_vs_width:dt={dt}"), &pts);
        }
        let follow_pts: Vec<(f64, f64, f64, f64)> = dts
            .iter()
            .filter_map(|&dt| {
                m.cell_ratio("follow", s.width, dt)
                    .map(|e| (dt, e.value, e.lo, e.hi))
            })
            .collect();
        let perturb_pts: Vec<(f64, f64, f64, f64)> = dts
            .iter()
            .filter_map(|&dt| {
                m.cell_ratio("perturb", s.width, dt)
                    .map(|e| (dt, e.value, e.lo, e.hi))
            })
            .collect();
        report.series(
            "regime_follow_bright_mse_ratio_vs_dt",
            &follow_pts.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>(),
        );
        report.series(
            "regime_perturb_bright_mse_ratio_vs_dt",
            &perturb_pts.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>(),
        );
        let band = |v: &[(f64, f64, f64, f64)]| -> Vec<(f64, f64, f64)> {
            v.iter()
                .filter(|x| x.3.is_finite())
                .map(|x| (x.0, x.2.max(x.1 / 20.0), x.3))
                .collect()
        };
        let fig_follow = LineChart::new(
            format!(
                "Bright MSE ratio to stratified vs time step at {}×{} (95% band)",
                s.width, s.height
            ),
            "time step ± dt (fraction of the shutter)",
            "bright-region MSE, Metropolis / stratified",
        )
        .log_log()
        .line(
            Line::new(
                format!("slide 41's box, ±{} px", short(p.du)),
                perturb_pts.iter().map(|x| (x.0, x.1)).collect(),
            )
            .with_band(band(&perturb_pts))
            .markers(),
        )
        .line(
            Line::new(
                format!("following the motion, v·Δt ± {} px", short(p.follow_du)),
                follow_pts.iter().map(|x| (x.0, x.1)).collect(),
            )
            .with_band(band(&follow_pts))
            .markers(),
        )
        .hline(1.0, "ratio = 1 (stratified)")
        .save(&dir, "regime_follow_vs_dt")?;

        // Mechanism over the map: acceptance of the parts and travel.
        let mut parts_chart = LineChart::new(
            format!(
                "Slide 41's perturbation on the moving objects, ±{} px ±{} t (mean over chains, 95% band)",
                short(p.du),
                short(p.dt)
            ),
            "film width in pixels",
            "mean acceptance probability",
        )
        .legend_at(Corner::LowerRight);
        type Pick = fn(&MechanismSummary) -> f64;
        let picks: [(&str, Pick); 3] = [
            ("(u, v) part alone", |c| c.accept_uv),
            ("t part alone", |c| c.accept_t),
            ("both (slide 41's move)", |c| c.accept_both),
        ];
        for (name, f) in picks {
            let mut pts = Vec::new();
            let mut band = Vec::new();
            for &w in widths {
                if let Some(c) = m.cell("perturb", w, p.dt) {
                    let e = interval::mean(&per_chain(&c.mechanism, f));
                    pts.push((w as f64, e.value));
                    band.push((w as f64, e.lo, e.hi));
                }
            }
            report.series(&format!("regime_acceptance_vs_width:{name}"), &pts);
            parts_chart = parts_chart.line(Line::new(name, pts).with_band(band).markers());
        }
        let fig_parts = parts_chart.save(&dir, "regime_acceptance_parts")?;

        // --- The page.
        let px = s.pixels();
        let info = &m.reference;
        report.text(&format!(
            "Scene `default_motion_blur` at {w}×{h}: five emissive balls (image radius ≈ {rad} px) moving at \
             different speeds and directions above a dim floor lit by a point light. Pixel filter {filter}. \
             Reference: stratified, {rs} spp, rendered as two independent halves; its own MSE (from the halves' \
             difference) is {rb} in the bright region and {rd} in the dim one, {rbf:.1}% of stratified's bright \
             MSE; it is taken out of every squared error below, since it is the same in every replicate of \
             every method and no interval over replicates could see it. **Same total number of samples** = {spp} spp-equivalent = \
             {n} camera samples for every method; Metropolis spends {su} of them per pixel on b̂ = ∫Y and \
             the start-up and the rest on {chains} chains (p_new = {pn}). Bright region (the moving balls' \
             streaks): {nb} pixels that a render of the balls alone lights above {th} or that a ball's image \
             sweeps over during the shutter, grown by the filter reach + 1 px; dim region: the other {nd} pixels with Y_ref > 0. Every method is run with {seeds} \
             independent seeds; tables show mean ± 95% (Student's t over seeds), MSE ratios are ratios of \
             arithmetic means with a jackknife-t interval on the log scale, equal-time verdicts use the efficiency \
             1/(MSE·t) fitted over the last decade of each curve (jackknife over seeds), and only where that \
             curve's slope is compatible with −1. Run time is \
             wall-clock on {threads} threads per render (the reference excluded); timings on a shared \
             machine vary from run to run. Images: exposure {ex} (radiance × {ex}, clamped, sRGB), \
             {ex2} for the dim views; error maps show |Y − Y_ref| from 0 (black) to ≥ {emax} (pale yellow); \
             all at the film's native size, zooms marked as such. The measured images are beside this page \
             as lossless EXR.",
            w = s.width,
            h = s.height,
            rad = num(m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius)),
            filter = if s.filter_radius > 0.0 { format!("tent, radius {} px", s.filter_radius) } else { "box".into() },
            rs = s.reference_spp,
            rb = num(info.mse_bright),
            rd = num(info.mse_dim),
            rbf = 100.0 * info.mse_bright / metro::stats::mean(&strat.mse(Region::Bright)),
            spp = s.spp,
            n = s.spp as u64 * px,
            su = s.startup_spp,
            chains = s.chains,
            pn = s.p_new,
            nb = info.bright_pixels,
            nd = info.dim_pixels,
            th = s.bright_threshold,
            seeds = s.seeds,
            threads = run.threads,
            ex = s.exposure,
            ex2 = p.dim_exposure,
        ));
        report.heading(
            "Slide 42: stratified (left) vs Metropolis (right), same total number of samples",
        );
        let pair = |a: &str,
                    b: &str,
                    which: fn(&(String, String, String, String, String)) -> String,
                    ca: String,
                    cb: String|
         -> Vec<(String, String)> {
            let mut v = Vec::new();
            if let Some(x) = get(a) {
                v.push((which(&x), ca));
            }
            if let Some(x) = get(b) {
                v.push((which(&x), cb));
            }
            v
        };
        report.images_side_by_side(
            &pair(
                "stratified",
                "metropolis",
                |x| x.1.clone(),
                format!("stratified, {} spp", s.spp),
                format!(
                    "Metropolis {}, {} spp-equivalent",
                    box_label(p.du, p.dt),
                    s.spp
                ),
            ),
            s.width,
        );
        let zw = crop.2 * zoom as usize;
        let mut zooms = vec![(
            zoom_ref,
            format!(
                "reference, zoom ×{zoom} of {}×{} px at ({}, {})",
                crop.2, crop.3, crop.0, crop.1
            ),
        )];
        zooms.extend(pair(
            "stratified",
            "metropolis",
            |x| x.4.clone(),
            format!("stratified, zoom ×{zoom}"),
            format!("Metropolis, zoom ×{zoom}"),
        ));
        report.images_side_by_side(&zooms, zw);
        report.images_side_by_side(
            &pair(
                "stratified",
                "metropolis",
                |x| x.2.clone(),
                format!("|error| stratified (0 … {emax})"),
                format!("|error| Metropolis (0 … {emax})"),
            ),
            s.width,
        );
        let mut dims = vec![(dim_ref, format!("reference, exposure {}", p.dim_exposure))];
        dims.extend(pair(
            "stratified",
            "metropolis",
            |x| x.3.clone(),
            format!("stratified, exposure {}", p.dim_exposure),
            format!("Metropolis, exposure {}", p.dim_exposure),
        ));
        report.text("The dim floor at a brighter exposure (Metropolis puts few samples there):");
        report.images_side_by_side(&dims, s.width);
        report.images_side_by_side(
            &[(img_ref, format!("reference, {} spp", s.reference_spp))],
            s.width,
        );

        report.heading("Error against run time and samples");
        report.figures_side_by_side(&[
            (
                fig_region,
                "RMSE in the bright and dim regions vs run time".into(),
            ),
            (fig_whole, "whole-image RMSE vs run time".into()),
        ]);
        report.figure(&fig_samples, "bright-region RMSE vs camera samples");
        let mut rows = Vec::new();
        for x in &m.methods {
            let b = ratio_of_means(&x.mse(Region::Bright), &strat.mse(Region::Bright));
            let d = ratio_of_means(&x.mse(Region::Dim), &strat.mse(Region::Dim));
            rows.push(vec![
                x.label.clone(),
                mean_cell(&x.rmse(Region::Whole)),
                mean_cell(&x.rmse(Region::Bright)),
                mean_cell(&x.rmse(Region::Dim)),
                if x.key == "stratified" {
                    "1".into()
                } else {
                    b.show()
                },
                if x.key == "stratified" {
                    "1".into()
                } else {
                    d.show()
                },
                mean_cell(&x.acceptance(0)),
                mean_cell(&x.acceptance(1)),
                num(x.seconds()),
            ]);
            report.result(
                &x.key,
                serde_json::json!({
                    "label": x.label,
                    "rmse": interval::mean(&x.rmse(Region::Whole)),
                    "rmse_bright": interval::mean(&x.rmse(Region::Bright)),
                    "rmse_dim": interval::mean(&x.rmse(Region::Dim)),
                    "bright_mse_ratio_vs_stratified": b,
                    "dim_mse_ratio_vs_stratified": d,
                    "acceptance_new": x.acceptance(0),
                    "acceptance_local": x.acceptance(1),
                    "seconds_median": x.seconds(),
                    "b_hat": x.runs.iter().filter_map(|r| r.b_hat).collect::<Vec<f64>>(),
                }),
            );
        }
        report.table(
            &[
                "method",
                "RMSE whole",
                "RMSE bright",
                "RMSE dim",
                "bright MSE / stratified's",
                "dim MSE / stratified's",
                "acceptance: new",
                "acceptance: local",
                "run time (s, median)",
            ],
            &rows,
        );
        let totals: Vec<f64> = mlt
            .image()
            .iter()
            .map(|i| mean_luminance(i) / reference.mean_luminance() - 1.0)
            .collect();
        report.text(&format!(
            "At {} samples per pixel, mean ± 95% over {} seeds. The first replicate's Metropolis image total \
             differs from the reference's by {}.",
            s.spp,
            s.seeds,
            totals.first().map_or("—".into(), |t| format!("{:+.2}%", 100.0 * t))
        ));

        report.heading("Slide 43: parameter studies");
        let studies = |which: fn(&(String, String, String, String, String)) -> String,
                       err: bool|
         -> Vec<(String, String)> {
            ["big", "small"]
                .iter()
                .filter_map(|k| {
                    let x = get(k)?;
                    let label = m.method(k).label.clone();
                    Some((
                        which(&x),
                        if err {
                            format!("|error| {label} (0 … {emax})")
                        } else {
                            label
                        },
                    ))
                })
                .collect()
        };
        report.images_side_by_side(&studies(|x| x.1.clone(), false), s.width);
        report.images_side_by_side(&studies(|x| x.2.clone(), true), s.width);

        report.heading("Where slide 42 holds: the regime map");
        report.text(&format!(
            "Slide 41's step is ± {du} px whatever the film's size, while the balls' image radius grows with \
             the width: the step is large against a ball at a small film and small at a large one. Each cell \
             is the bright-region MSE ratio Metropolis (new sample + ± {du} px ± dt) / stratified at {spp} \
             samples per pixel, {n} seeds each (at the set-up's size, slide 41's own cell and stratified reuse the \
             main comparison's {seeds} seeds; Welch's t interval on ln MSE); blue < 1 (Metropolis better), \
             red > 1; the black line is ratio = 1, the outlined cell slide 41's setting at the set-up's size. \
             The motion-following sweep below uses the same cells' seeds.",
            du = short(p.du),
            spp = s.spp,
            n = p.regime_seeds,
            seeds = s.seeds
        ));
        report.figure(
            &fig_map,
            "regime map: bright MSE ratio over film width × time step",
        );
        let mut verdict = Vec::new();
        for (r, &dt) in dts.iter().enumerate() {
            let state = |e: &Option<Estimate>| match e {
                Some(e) if e.hi < 1.0 => "holds",
                Some(e) if e.lo > 1.0 => "fails",
                Some(_) => "unresolved",
                None => "—",
            };
            let line: Vec<String> = widths
                .iter()
                .zip(&cells[r])
                .map(|(w, e)| format!("{w}: {}", state(e)))
                .collect();
            verdict.push(format!("±{} t — {}", short(dt), line.join(", ")));
        }
        report.text(&format!(
            "**Where slide 42's bright-region claim holds** (ratio's 95% interval below 1), fails (above 1) or \
             is unresolved, by film width: {}.",
            verdict.join("; ")
        ));
        report.result(
            "regime",
            m.regime
                .iter()
                .filter(|c| c.strategy == "perturb")
                .map(|c| {
                    serde_json::json!({
                        "width": c.width,
                        "dt": c.dt,
                        "du": p.du,
                        "ball_radius_px": m.scale(c.width).map(|x| x.ball_radius),
                        "bright_mse_ratio": m.cell_ratio("perturb", c.width, c.dt),
                    })
                })
                .collect::<Vec<_>>(),
        );
        let mut rows = Vec::new();
        for &w in widths {
            let sc = m.scale(w);
            for &dt in dts {
                let Some(c) = m.cell("perturb", w, dt) else {
                    continue;
                };
                rows.push(vec![
                    format!("{w}×{}", height_for(w)),
                    sc.map_or("—".into(), |x| num(x.ball_radius)),
                    format!("±{} t", short(dt)),
                    m.cell_ratio("perturb", w, dt)
                        .map_or("—".into(), |e| e.show()),
                    mean_cell(&c.runs.acceptance(1)),
                    mean_cell(&per_chain(&c.mechanism, |c| c.accept_uv)),
                    mean_cell(&per_chain(&c.mechanism, |c| c.accept_t)),
                    mean_cell(&travel_px(&c.mechanism)),
                    sc.map_or("—".into(), |x| {
                        format!(
                            "{:.1}%",
                            100.0 * x.reference.mse_bright
                                / metro::stats::mean(&x.stratified.mse(Region::Bright))
                        )
                    }),
                ]);
            }
        }
        report.table(
            &[
                "film",
                "ball radius (px)",
                "time step",
                "bright MSE ratio Metropolis / stratified",
                "acceptance of the perturbation",
                "(u, v) part alone, on balls",
                "t part alone, on balls",
                &format!("travel per {} steps (px, RMS)", p.travel_lag),
                "reference's share of stratified's bright MSE",
            ],
            &rows,
        );
        report.figures_side_by_side(&[
            (
                fig_parts,
                format!(
                    "acceptance of slide 41's parts on the moving objects vs film width, ±{} t",
                    short(p.dt)
                ),
            ),
            (
                fig_follow,
                "bright MSE ratio vs time step: slide 41's box vs following the motion".into(),
            ),
        ]);

        report.heading("Why: the mechanism at the set-up's size");
        let streaks: Vec<f64> = MotionField::of(&scene)
            .movers
            .iter()
            .map(|m| m.streak().0.hypot(m.streak().1))
            .collect();
        let fast = streaks.iter().copied().fold(0.0, f64::max);
        report.text(&format!(
            "A ball's bright set in (u, v, t) is a slanted tube: at a fixed t it is the ball's disc (mean radius \
             ≈ {rad} px here), and it moves along its streak, {slow}–{fast} px per shutter for these balls. Slide \
             41's box moves (u, v) by up to ± {du} px and t by up to ± {dt}, i.e. the fastest ball by only ≈ {slide} \
             px along its streak. Measured on chains of each perturbation alone (p_new = 0, {c} chains of {st} \
             steps started ∝ Y), on the moving balls: the mean acceptance probability of the probe box's (u, v) \
             part alone, its t part alone and both (slide 41's move), the chain's own acceptance, and the RMS \
             travel along the streak per {lag} steps (windows that start and end on the same ball).",
            rad = short(m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius)),
            slow = short(streaks.iter().copied().fold(f64::INFINITY, f64::min)),
            fast = short(fast),
            du = short(p.du),
            dt = short(p.dt),
            slide = short(fast * p.dt),
            c = p.mechanism_chains,
            st = p.mechanism_steps,
            lag = p.travel_lag,
        ));
        let mut rows = Vec::new();
        for c in &m.mechanism {
            rows.push(vec![
                c.label.clone(),
                box_label(c.probe.0, c.probe.1),
                mean_cell(&per_chain(&c.chains, |x| x.accept_own)),
                mean_cell(&per_chain(&c.chains, |x| x.accept_uv)),
                mean_cell(&per_chain(&c.chains, |x| x.accept_t)),
                mean_cell(&per_chain(&c.chains, |x| x.accept_both)),
                mean_cell(&travel_px(&c.chains)),
                format!(
                    "{}%",
                    mean_cell(
                        &travel_frac(&c.chains)
                            .iter()
                            .map(|x| 100.0 * x)
                            .collect::<Vec<_>>()
                    )
                ),
                format!(
                    "{}/{}",
                    c.chains.iter().map(|x| x.windows).sum::<u64>(),
                    c.chains.iter().map(|x| x.windows_started).sum::<u64>()
                ),
            ]);
            report.result(
                &format!("mechanism_{}", c.key),
                serde_json::json!({
                    "label": c.label,
                    "probe": c.probe,
                    "accept_own": interval::mean(&per_chain(&c.chains, |x| x.accept_own)),
                    "accept_uv": interval::mean(&per_chain(&c.chains, |x| x.accept_uv)),
                    "accept_t": interval::mean(&per_chain(&c.chains, |x| x.accept_t)),
                    "accept_both": interval::mean(&per_chain(&c.chains, |x| x.accept_both)),
                    "travel_px_rms": interval::mean(&travel_px(&c.chains)),
                    "travel_streak_fraction_rms": interval::mean(&travel_frac(&c.chains)),
                }),
            );
        }
        report.table(
            &[
                "perturbation (alone)",
                "probe box",
                "its own acceptance on balls",
                "probe (u, v) part",
                "probe t part",
                "probe both",
                &format!("travel per {} steps (px)", p.travel_lag),
                "… of the streak's length",
                "windows counted / started on a ball",
            ],
            &rows,
        );

        report.heading("Beyond the lecture: following the motion");
        report.text(&format!(
            "The motion-following perturbation draws Δt within ± {fdt} and moves (u, v) by v(x)·Δt + ε, ε within \
             ± {fdu} px, where v(x) is the image velocity of the ball whose image covers (u, v) at time t (0 off the \
             balls, where it is slide 41's box with ± {fdt}). It slides along the tube instead of leaving it. It is \
             not symmetric — v(x) ≠ v(x') where a move enters or leaves a ball's image — so the chain uses its \
             transition density both ways (`metro::image_mlt::Follow`). Its images, at the same {spp} samples per \
             pixel as slide 41's:",
            fdt = short(p.follow_dt),
            fdu = short(p.follow_du),
            spp = s.spp
        ));
        report.images_side_by_side(
            &pair(
                "metropolis",
                "follow",
                |x| x.1.clone(),
                format!("slide 41, {}", box_label(p.du, p.dt)),
                m.method("follow").label.clone(),
            ),
            s.width,
        );
        report.images_side_by_side(
            &pair(
                "metropolis",
                "follow",
                |x| x.4.clone(),
                format!("slide 41, zoom ×{zoom}"),
                format!("following the motion, zoom ×{zoom}"),
            ),
            zw,
        );
        report.images_side_by_side(
            &pair(
                "metropolis",
                "follow",
                |x| x.2.clone(),
                format!("|error| slide 41 (0 … {emax})"),
                format!("|error| following the motion (0 … {emax})"),
            ),
            s.width,
        );
        Ok(())
    }
}
