//! Slides 44–45: the exponentially distributed perturbation. Instead of one
//! fixed size, each proposal draws its size: `r = rmax·e^(−ln(rmax/rmin)ξ)`
//! (density ∝ 1/r on [rmin, rmax]), direction `θ = 2πξ`, `(du, dv) =
//! (r sin θ, r cos θ)`, and `dt = ±tmax·e^(−ln(tmax/tmin)ξ)` — the one
//! exponential step of the code base, `metro::mutations::ExpStep`, for the
//! radius and for the time step. Large proposals are rejected when they are
//! too big, but small ones keep being tried, so the mutation should be
//! robust to the choice of its range (slide 44).
//!
//! Same scene, film, reference, regions, budget and replicates as
//! `motion-blur` (the shared `[setup]`). Measured at the same total number
//! of samples, each over the set-up's seeds: slide 41's fixed box and the
//! exponential mutation over slide 43's range (images, error curves,
//! acceptance); the fixed box over sizes `s` from slide 43's 0.5 px to 80 px
//! with the time step on the path through the slides' settings
//! (`image::slide_time_step`: 0.5 px ↔ 0.001, 8 px ↔ 0.01, 80 px ↔ 0.5); the
//! exponential mutation over windows of fixed ratio centred (geometrically)
//! on the same sizes; and the exponential mutation centred on slide 41's
//! 8 px with the ratio rmax/rmin varied from 1 (a fixed radius) up.

use serde::{Deserialize, Serialize};

use crate::image::draw::{self, mean_cell};
use crate::image::study::ReferenceInfo;
use crate::image::{ImageSetup, ImageStudy, MethodRuns, Region, slide_time_step};
use metro::artefact::Image;
use metro::curve::{efficiency_ratio, off_regime, vs_time};
use metro::engine::Mutation;
use metro::error::{Error, Result};
use metro::experiment::{Ctx, Experiment, RunOf};
use metro::image_mlt::{ExpScale, Local, Strategy, filter_from_radius};
use metro::params::{left_open, list, positive, table};
use metro::plot::{Corner, Line, LineChart, format_number as short};
use metro::render::Scene;
use metro::report::{Report, num};
use metro::stats::interval::{self, Scale, difference_at, ratio_of_means};
use metro::verdict::{Claim, Test};

metro::params! {
    /// Parameters of `exponential-mutation`.
    pub struct Params (quick) {
        /// The set-up shared with `motion-blur`.
        setup: ImageSetup = ImageSetup::defaults(quick), table();
        /// The exponential mutation's radius range in pixels (slide 43's two
        /// pixel steps)…
        rmin: f64 = 0.5, positive();
        rmax: f64 = 80.0, positive();
        /// …and its time-step range (slide 43's two time steps).
        tmin: f64 = 0.001, left_open(0.0, 1.0);
        tmax: f64 = 0.5, left_open(0.0, 1.0);
        /// The fixed-size perturbation it is compared with (slide 41): ± fixed_du px…
        fixed_du: f64 = 8.0, positive();
        /// …± fixed_dt.
        fixed_dt: f64 = 0.01, left_open(0.0, 1.0);
        /// Sizes s (px) of the fixed-size sweep (time step on the slides'
        /// path) and centres of the centred exponential sweep.
        sizes: Vec<f64> = if quick { vec![0.5, 8.0, 80.0] } else { vec![0.5, 2.0, 8.0, 32.0, 80.0] },
            list(2, 12, positive());
        /// rmax/rmin of the centred exponential sweep (slide 43's 80/0.5).
        centred_ratio: f64 = 160.0, positive();
        /// Ratios rmax/rmin of the ratio sweep, centred on fixed_du (1 = a
        /// fixed radius); centred_ratio is added from the centred sweep.
        ratios: Vec<f64> = vec![1.0, 1e4],
            list(1, 12, positive());
    }
    check(p) {
        ExpScale::new(p.rmin, p.rmax, p.tmin, p.tmax)?;
        if p.centred_ratio < 1.0 || p.ratios.iter().any(|&r| !(1.0..=1e12).contains(&r)) {
            return Err(format!(
                "centred_ratio and ratios must be in [1, 1e12], got {} and {:?}",
                p.centred_ratio, p.ratios
            ));
        }
        Ok(())
    }
}

/// Everything `exponential-mutation` measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub reference: ReferenceInfo,
    pub reference_image: Image,
    /// stratified, fixed (slide 41), exponential, and every sweep point.
    pub methods: Vec<MethodRuns>,
    /// (size s, method key) of the fixed-size sweep…
    pub fixed_sweep: Vec<(f64, String)>,
    /// …of the centred exponential sweep…
    pub centred_sweep: Vec<(f64, String)>,
    /// …and (rmax/rmin, method key) of the ratio sweep.
    pub ratio_sweep: Vec<(f64, String)>,
}

impl Measurements {
    fn method(&self, key: &str) -> &MethodRuns {
        self.methods
            .iter()
            .find(|m| m.key == key)
            .expect("method measured")
    }
    fn sweep<'a>(&'a self, v: &'a [(f64, String)]) -> Vec<(f64, &'a MethodRuns)> {
        v.iter().map(|(x, k)| (*x, self.method(k))).collect()
    }
}

pub struct ExponentialMutation;

/// The exponential window `[c/√R, c·√R]` pixels, its time steps on the
/// slides' path.
fn centred(c: f64, ratio: f64) -> std::result::Result<ExpScale, String> {
    let (rmin, rmax) = (c / ratio.sqrt(), c * ratio.sqrt());
    ExpScale::new(rmin, rmax, slide_time_step(rmin), slide_time_step(rmax))
}

fn fixed_label(du: f64, dt: f64) -> String {
    format!("fixed ±{} px ±{} t", short(du), short(dt))
}

fn exp_label(e: &ExpScale) -> String {
    format!(
        "exponential r ∈ [{}, {}] px, |dt| ∈ [{}, {}]",
        short(e.rmin()),
        short(e.rmax()),
        short(e.tmin()),
        short(e.tmax())
    )
}

/// Largest over smallest of the group means of `groups` under the resample `ix`.
fn spread(groups: &[Vec<f64>], ix: &[&[usize]]) -> f64 {
    let means: Vec<f64> = groups
        .iter()
        .zip(ix)
        .map(|(g, ix)| ix.iter().map(|&i| g[i]).sum::<f64>() / ix.len() as f64)
        .collect();
    let (lo, hi) = means
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    hi / lo
}

/// [`spread`] of the groups as measured.
fn spread_of(groups: &[Vec<f64>]) -> f64 {
    let all: Vec<Vec<usize>> = groups.iter().map(|g| (0..g.len()).collect()).collect();
    let ix: Vec<&[usize]> = all.iter().map(Vec::as_slice).collect();
    spread(groups, &ix)
}

impl Experiment for ExponentialMutation {
    const NAME: &'static str = "exponential-mutation";
    const SLIDES: &'static str = "44–45";
    const SUMMARY: &'static str = "Exponentially distributed perturbation sizes (density ∝ 1/r on [rmin, rmax]) vs slide 41's fixed box on the motion-blur scene, replicated: slide 45's images, error vs time, acceptance, and robustness to the choice of sizes (fixed 0.5…80 px vs exponential windows)";
    type Params = Params;
    type Measurements = Measurements;

    fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
        let s = &p.setup;
        let study = ImageStudy::new(s, s.width, s.height, ctx.seed)?;
        let scene = &study.scene;
        let fixed = |du: f64, dt: f64| Strategy::new(scene, s.p_new, Local::Fixed { du, dt });
        let expo = |e: ExpScale| Strategy::new(scene, s.p_new, Local::Exp(e));
        let main = ExpScale::new(p.rmin, p.rmax, p.tmin, p.tmax).map_err(Error::bad)?;

        // Every configuration once: (key, label, strategy, full curve?).
        let mut configs: Vec<(String, String, Strategy, bool)> = vec![
            (
                "fixed".into(),
                fixed_label(p.fixed_du, p.fixed_dt),
                fixed(p.fixed_du, p.fixed_dt),
                true,
            ),
            ("exponential".into(), exp_label(&main), expo(main), true),
        ];
        let mut add = |key: String, label: String, m: Strategy| {
            if let Some(c) = configs.iter().find(|c| c.2 == m) {
                return c.0.clone();
            }
            configs.push((key.clone(), label, m, false));
            key
        };
        let mut fixed_sweep = Vec::new();
        let mut centred_sweep = Vec::new();
        for &sz in &p.sizes {
            let dt = slide_time_step(sz);
            fixed_sweep.push((
                sz,
                add(format!("fixed {sz}"), fixed_label(sz, dt), fixed(sz, dt)),
            ));
            let e = centred(sz, p.centred_ratio).map_err(Error::bad)?;
            centred_sweep.push((sz, add(format!("centred {sz}"), exp_label(&e), expo(e))));
        }
        let mut ratios = p.ratios.clone();
        if !ratios.contains(&p.centred_ratio) {
            ratios.push(p.centred_ratio);
        }
        ratios.sort_by(f64::total_cmp);
        let mut ratio_sweep = Vec::new();
        for &r in &ratios {
            let e = centred(p.fixed_du, r).map_err(Error::bad)?;
            ratio_sweep.push((r, add(format!("ratio {r}"), exp_label(&e), expo(e))));
        }

        let bar = ctx.progress(((configs.len() + 1) * s.seeds) as u64, Self::NAME);
        // Replicates in rounds (seed i of every configuration, then seed
        // i + 1): a change in the machine's load falls on all alike.
        let mut methods = vec![MethodRuns {
            key: "stratified".into(),
            label: "stratified".into(),
            kinds: Vec::new(),
            runs: Vec::new(),
        }];
        methods.extend(configs.iter().map(|(key, label, m, _)| MethodRuns {
            key: key.clone(),
            label: label.clone(),
            kinds: m.kind_names(),
            runs: Vec::new(),
        }));
        let equal = [study.equal];
        for i in 0..s.seeds {
            let first = (i == 0).then_some("stratified");
            let seed = ctx.seed_for(&format!("stratified #{i}"));
            methods[0]
                .runs
                .push(study.stratified(&study.spps, seed, first));
            bar.inc(1);
            for ((key, _, m, curve), method) in configs.iter().zip(&mut methods[1..]) {
                let marks: &[u64] = if *curve { &study.marks } else { &equal };
                let image = (*curve && i == 0).then_some(key.as_str());
                let seed = ctx.seed_for(&format!("{key} #{i}"));
                method.runs.push(study.metropolis(m, marks, seed, image)?);
                bar.inc(1);
            }
        }
        bar.finish_and_clear();
        Ok(Measurements {
            reference: study.info,
            reference_image: Image::from_film("reference", &study.reference),
            methods,
            fixed_sweep,
            centred_sweep,
            ratio_sweep,
        })
    }

    fn judge(run: &RunOf<Self>) -> Vec<Claim> {
        let (p, m) = (&run.params, &run.measurements);
        let (strat, fix, exp) = (
            m.method("stratified"),
            m.method("fixed"),
            m.method("exponential"),
        );
        let fixed = m.sweep(&m.fixed_sweep);
        let centred = m.sweep(&m.centred_sweep);
        let whole = |x: &MethodRuns| x.rmse(Region::Whole);
        let mut claims = Vec::new();
        let (s0, s1) = (fixed[0].0, fixed[fixed.len() - 1].0);

        // Slide 44: robust to the choice of sizes.
        let groups: Vec<Vec<f64>> = centred
            .iter()
            .chain(&fixed)
            .map(|(_, x)| whole(x))
            .collect();
        let sizes: Vec<usize> = groups.iter().map(Vec::len).collect();
        let k = centred.len();
        // A smooth function of the groups' means while each side's largest
        // and smallest are distinct sizes, which the sweep's decades make so.
        let r_spread = interval::jackknife(&sizes, Scale::Log, |ix| {
            spread(&groups[..k], &ix[..k]) / spread(&groups[k..], &ix[k..])
        });
        claims.push(Claim::new(
            format!(
                "Slide 44, robust to the choice: over the same sizes s = {}…{} px, the exponential mutation's whole-image RMSE varies less than the fixed box's",
                short(s0),
                short(s1)
            ),
            r_spread.below(1.0),
            format!(
                "largest / smallest mean RMSE over the sizes: exponential (rmax/rmin = {}) {}, fixed {}; estimate is their ratio (jackknife over seeds)",
                short(p.centred_ratio),
                num(spread_of(&groups[..k])),
                num(spread_of(&groups[k..]))
            ),
        ));
        // Without tuning, close to the best fixed size.
        let mut best_groups = vec![whole(exp)];
        best_groups.extend(fixed.iter().map(|(_, x)| whole(x)));
        // "Within 1.5× of the best fixed size" is "within 1.5× of every fixed
        // size" (the best is the lowest): a claim on every size.
        let near = |level: f64| -> Vec<Test> {
            best_groups[1..]
                .iter()
                .map(|f| interval::ratio_of_means_at(&best_groups[0], f, level).below(1.5))
                .collect()
        };
        claims.push(Claim::every(
            format!(
                "Without tuning, the exponential mutation over slide 43's range ({}–{} px) is within 1.5× of the best fixed size's whole-image RMSE",
                short(p.rmin),
                short(p.rmax)
            ),
            near,
            format!(
                "RMSE {} vs the fixed sizes' {}; estimate is exponential / the fixed size that decides (ratio of mean RMSEs, below 1.5 against every size)",
                mean_cell(&whole(exp)),
                fixed
                    .iter()
                    .map(|(sz, x)| format!("±{} px {}", short(*sz), mean_cell(&whole(x))))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
        let (f0, f1) = (fixed[0].1, fixed[fixed.len() - 1].1);
        let ratios = |level: f64| {
            (
                interval::ratio_of_means_at(&exp.mse(Region::Whole), &f0.mse(Region::Whole), level),
                interval::ratio_of_means_at(&exp.mse(Region::Whole), &f1.mse(Region::Whole), level),
            )
        };
        let (r0, r1) = ratios(interval::LEVEL);
        claims.push(Claim::every(
            format!(
                "The exponential mutation over [{}, {}] px beats both fixed sizes at the ends of that range (slide 43's failures)",
                short(p.rmin),
                short(p.rmax)
            ),
            |level| {
                let (r0, r1) = ratios(level);
                vec![r0.below(1.0), r1.below(1.0)]
            },
            format!(
                "whole-image MSE ratio exponential / fixed ±{} px {}, / fixed ±{} px {}",
                short(s0),
                r0.show(),
                short(s1),
                r1.show()
            ),
        ));
        let acc = |x: &MethodRuns| x.acceptance(1);
        claims.push(Claim::every(
            "\"Will reject when too big, still try wide variety\": its acceptance lies between the fixed sizes' at the two ends of its range",
            |level| {
                vec![
                    difference_at(&acc(exp), &acc(f0), level).below(0.0),
                    difference_at(&acc(exp), &acc(f1), level).above(0.0),
                ]
            },
            format!(
                "acceptance {} vs fixed ±{} px {} and ±{} px {}; estimates are the differences",
                mean_cell(&acc(exp)),
                short(s0),
                mean_cell(&acc(f0)),
                short(s1),
                mean_cell(&acc(f1))
            ),
        ));
        let r_fix = ratio_of_means(&exp.mse(Region::Whole), &fix.mse(Region::Whole));
        claims.push(Claim::new(
            format!(
                "At the same total number of samples the exponential mutation has lower whole-image MSE than slide 41's {}",
                fixed_label(p.fixed_du, p.fixed_dt)
            ),
            r_fix.below(1.0),
            format!(
                "whole-image RMSE {} vs {}; estimate is the MSE ratio",
                mean_cell(&whole(exp)),
                mean_cell(&whole(fix))
            ),
        ));
        let (ce, cs) = (exp.curve(Region::Bright), strat.curve(Region::Bright));
        let e_strat = efficiency_ratio(&ce, &cs);
        claims.push(
            Claim::new(
                "Equal run time: the exponential mutation is more efficient (1/(MSE·t)) than stratified on the bright moving objects",
                e_strat
                    .above(1.0)
                    .unless(off_regime(("exponential", &ce), ("stratified", &cs))),
                format!(
                    "efficiency ratio exponential / stratified in the bright region {}, each fitted over the last decade of its curve",
                    e_strat.show()
                ),
            )
            .timed(),
        );
        let (ce, cf) = (exp.curve(Region::Whole), fix.curve(Region::Whole));
        let e_fix = efficiency_ratio(&ce, &cf);
        claims.push(
            Claim::new(
                "Equal run time: the exponential mutation is more efficient than slide 41's fixed box over the whole image",
                e_fix
                    .above(1.0)
                    .unless(off_regime(("exponential", &ce), ("fixed", &cf))),
                format!("efficiency ratio exponential / fixed over the whole image {}", e_fix.show()),
            )
            .timed(),
        );
        claims
    }

    fn draw(run: &RunOf<Self>, _claims: &[Claim], report: &mut Report) -> Result<()> {
        let (p, m) = (&run.params, &run.measurements);
        let s = &p.setup;
        let dir = report.dir().to_path_buf();
        let filter = filter_from_radius(s.filter_radius);
        let reference = m.reference_image.to_film(filter);
        let scene = Scene::default_motion_blur(s.width, s.height);
        let crop = draw::streak_crop(&scene);
        let zoom = (384 / crop.2.max(1)).max(2) as u32;
        let zw = crop.2 * zoom as usize;
        let emax = s.error_map_max;
        let (strat, fix, exp) = (
            m.method("stratified"),
            m.method("fixed"),
            m.method("exponential"),
        );

        // --- Slide 45's pair at native size, zooms and error maps.
        let mut main = Vec::new();
        let mut zooms = vec![(
            draw::zoom_png(&dir, "reference_zoom", &reference, s.exposure, crop, zoom)?,
            format!(
                "reference, zoom ×{zoom} of {}×{} px at ({}, {})",
                crop.2, crop.3, crop.0, crop.1
            ),
        )];
        let mut errors = Vec::new();
        for x in [fix, exp] {
            let Some(img) = x.image() else { continue };
            let f = img.to_film(filter);
            main.push((draw::png(&dir, &x.key, &f, s.exposure)?, x.label.clone()));
            zooms.push((
                draw::zoom_png(&dir, &format!("{}_zoom", x.key), &f, s.exposure, crop, zoom)?,
                format!("{}, zoom ×{zoom}", x.key),
            ));
            errors.push((
                draw::error_png(&dir, &format!("error_{}", x.key), &f, &reference, emax)?,
                format!("|error| {} (0 … {emax})", x.key),
            ));
        }
        let mut others = vec![(
            draw::png(&dir, "reference", &reference, s.exposure)?,
            format!("reference, {} spp", s.reference_spp),
        )];
        if let Some(img) = strat.image() {
            others.push((
                draw::png(&dir, "stratified", &img.to_film(filter), s.exposure)?,
                format!("stratified, {} spp", s.spp),
            ));
        }

        // --- Curves: means over replicates with 95% bands.
        let threads = format!(
            "wall-clock run time of one render on {} threads (s)",
            run.threads
        );
        let mut bright = LineChart::new(
            format!(
                "Bright-region RMSE vs run time (mean of {} seeds, 95% band)",
                s.seeds
            ),
            threads.clone(),
            "RMSE of pixel luminance, bright streaks",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        let mut whole = LineChart::new(
            format!(
                "Whole-image RMSE vs run time (mean of {} seeds, 95% band)",
                s.seeds
            ),
            threads,
            "RMSE of pixel luminance",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        for x in [strat, fix, exp] {
            let b = x.curve(Region::Bright).mean();
            let w = x.curve(Region::Whole).mean();
            bright = bright.line(Line::mean_vs_time(&x.label, &b));
            whole = whole.line(Line::mean_vs_time(&x.label, &w));
            report.series(&format!("rmse_bright_vs_time:{}", x.key), &vs_time(&b));
            report.series(&format!("rmse_vs_time:{}", x.key), &vs_time(&w));
        }
        let fig_bright = bright.save(&dir, "rmse_bright_vs_time")?;
        let fig_whole = whole.save(&dir, "rmse_vs_time")?;

        // --- Robustness: RMSE and acceptance against the size.
        let banded = |v: &[(f64, &MethodRuns)], f: &dyn Fn(&MethodRuns) -> Vec<f64>| {
            let pts: Vec<(f64, f64, f64, f64)> = v
                .iter()
                .map(|(x, r)| {
                    let e = interval::mean(&f(r));
                    (*x, e.value, e.lo, e.hi)
                })
                .collect();
            pts
        };
        let line = |name: String, pts: &[(f64, f64, f64, f64)], log: bool| {
            Line::new(name, pts.iter().map(|x| (x.0, x.1)).collect())
                .with_band(
                    pts.iter()
                        .filter(|x| x.3.is_finite())
                        .map(|x| (x.0, if log { x.2.max(x.1 / 20.0) } else { x.2 }, x.3))
                        .collect(),
                )
                .markers()
        };
        let rmse = |x: &MethodRuns| x.rmse(Region::Whole);
        let acc = |x: &MethodRuns| x.acceptance(1);
        let fixed = m.sweep(&m.fixed_sweep);
        let centred = m.sweep(&m.centred_sweep);
        let ratios = m.sweep(&m.ratio_sweep);
        let (fr, cr, rr) = (
            banded(&fixed, &rmse),
            banded(&centred, &rmse),
            banded(&ratios, &rmse),
        );
        let (fa, ca) = (banded(&fixed, &acc), banded(&centred, &acc));
        let strat_rmse = metro::stats::mean(&rmse(strat));
        let fig_size = LineChart::new(
            format!("Whole-image RMSE at {} spp-equivalent vs mutation size (mean of {} seeds, 95% band)", s.spp, s.seeds),
            "size s (px): fixed ±s (time step on the slides' path), or exponential window centred on s",
            "whole-image RMSE",
        )
        .log_log()
        .line(line("fixed box ±s".into(), &fr, true))
        .line(line(format!("exponential, rmax/rmin = {}", short(p.centred_ratio)), &cr, true))
        .hline(strat_rmse, "stratified")
        .save(&dir, "sweep_rmse_vs_size")?;
        let fig_acc = LineChart::new(
            format!(
                "Acceptance of the perturbation vs mutation size (mean of {} seeds, 95% band)",
                s.seeds
            ),
            "size s (px): fixed ±s, or exponential window centred on s",
            "fraction of perturbations accepted",
        )
        .log_x()
        .line(line("fixed box ±s".into(), &fa, false))
        .line(line(
            format!("exponential, rmax/rmin = {}", short(p.centred_ratio)),
            &ca,
            false,
        ))
        .save(&dir, "sweep_acceptance_vs_size")?;
        let fig_ratio = LineChart::new(
            format!("Exponential mutation centred on {} px: RMSE vs rmax/rmin (mean of {} seeds, 95% band)", short(p.fixed_du), s.seeds),
            "rmax / rmin (1 = a fixed radius)",
            "whole-image RMSE",
        )
        .log_log()
        .line(line("exponential".into(), &rr, true))
        .hline(metro::stats::mean(&rmse(fix)), fix.label.clone())
        .hline(strat_rmse, "stratified")
        .save(&dir, "sweep_rmse_vs_ratio")?;
        let xy = |v: &[(f64, f64, f64, f64)]| v.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
        report.series("fixed_rmse_vs_size", &xy(&fr));
        report.series("exponential_rmse_vs_size", &xy(&cr));
        report.series("exponential_rmse_vs_ratio", &xy(&rr));
        report.series("fixed_acceptance_vs_size", &xy(&fa));
        report.series("exponential_acceptance_vs_size", &xy(&ca));

        // --- The page.
        report.text(&format!(
            "Scene, film ({w}×{h}), reference ({rs} spp), regions and budget ({spp} spp-equivalent = {n} camera \
             samples per method, {su} of them per pixel for b̂ and the start-up, {chains} chains, p_new = {pn}) as in \
             `motion-blur`; every configuration is run with {seeds} independent seeds and every number below is \
             mean ± 95% over them (Student's t; MSE ratios: ratios of arithmetic means, jackknife-t on the log scale; \
             spreads: jackknife over seeds; the best size: some fixed size within 1.5×, Bonferroni over the sizes; \
             equal time: efficiency 1/(MSE·t) over the last decade of each curve, jackknife, only where its slope is −1). \
             Exponential mutation: (du, dv) = r(sin θ, cos θ), r = rmax·e^(−ln(rmax/rmin)ξ), θ = 2πξ', \
             dt = ±tmax·e^(−ln(tmax/tmin)ξ''), all symmetric; proposals leaving Ω are rejected (L = 0 there). \
             Images at the film's native size, exposure {ex}; error maps |Y − Y_ref| from 0 (black) to ≥ {emax} \
             (pale yellow). Run times on a shared machine vary from run to run.",
            w = s.width,
            h = s.height,
            rs = s.reference_spp,
            spp = s.spp,
            n = s.spp as u64 * s.pixels(),
            su = s.startup_spp,
            chains = s.chains,
            pn = s.p_new,
            seeds = s.seeds,
            ex = s.exposure,
        ));
        report.heading("Slide 45: slide 41's fixed box (left) vs the exponential mutation (right), same total number of samples");
        report.images_side_by_side(&main, s.width);
        report.images_side_by_side(&zooms, zw);
        report.images_side_by_side(&errors, s.width);
        report.images_side_by_side(&others, s.width);

        report.heading("Error against run time");
        report.figures_side_by_side(&[
            (fig_bright, "bright-region RMSE vs run time".into()),
            (fig_whole, "whole-image RMSE vs run time".into()),
        ]);
        let row = |x: &MethodRuns| -> Vec<String> {
            vec![
                x.label.clone(),
                mean_cell(&x.rmse(Region::Whole)),
                mean_cell(&x.rmse(Region::Bright)),
                mean_cell(&x.rmse(Region::Dim)),
                if x.key == "stratified" {
                    "1".into()
                } else {
                    ratio_of_means(&x.mse(Region::Bright), &strat.mse(Region::Bright)).show()
                },
                mean_cell(&x.acceptance(1)),
                num(x.seconds()),
            ]
        };
        let headers = [
            "method",
            "RMSE whole",
            "RMSE bright",
            "RMSE dim",
            "bright MSE / stratified's",
            "acceptance of the perturbation",
            "run time (s, median)",
        ];
        report.table(&headers, &[row(strat), row(fix), row(exp)]);
        for x in [strat, fix, exp] {
            report.result(
                &x.key,
                serde_json::json!({
                    "label": x.label,
                    "rmse": interval::mean(&x.rmse(Region::Whole)),
                    "rmse_bright": interval::mean(&x.rmse(Region::Bright)),
                    "rmse_dim": interval::mean(&x.rmse(Region::Dim)),
                    "acceptance_local": x.acceptance(1),
                    "seconds_median": x.seconds(),
                }),
            );
        }

        report.heading("Robustness to the choice of sizes");
        report.figures_side_by_side(&[
            (fig_size, "RMSE vs size: fixed box vs exponential".into()),
            (fig_acc, "acceptance vs size".into()),
            (fig_ratio, "exponential: RMSE vs rmax/rmin".into()),
        ]);
        let mut rows = Vec::new();
        for (what, v) in [
            ("fixed, s", &fixed),
            ("centred, s", &centred),
            ("ratio", &ratios),
        ] {
            for (x, r) in v {
                let mut cells = row(r);
                cells.insert(0, format!("{what} = {}", short(*x)));
                rows.push(cells);
            }
        }
        let mut h = vec!["sweep"];
        h.extend(headers);
        report.table(&h, &rows);
        report.result(
            "sweeps",
            serde_json::json!({
                "fixed": fixed.iter().map(|(x, r)| serde_json::json!({"size": x, "label": r.label, "rmse": interval::mean(&rmse(r)), "acceptance": interval::mean(&acc(r))})).collect::<Vec<_>>(),
                "centred": centred.iter().map(|(x, r)| serde_json::json!({"size": x, "label": r.label, "rmse": interval::mean(&rmse(r)), "acceptance": interval::mean(&acc(r))})).collect::<Vec<_>>(),
                "ratio": ratios.iter().map(|(x, r)| serde_json::json!({"ratio": x, "label": r.label, "rmse": interval::mean(&rmse(r))})).collect::<Vec<_>>(),
            }),
        );
        Ok(())
    }
}
