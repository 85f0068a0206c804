//! Every method over the set-up's seeds at the set-up's size, then the
//! mechanism's chains and the regime map.

use crate::image::{ImageStudy, MethodRuns, RunRecord};
use metro::artefact::Image;
use metro::engine::Mutation;
use metro::error::Result;
use metro::experiment::{Ctx, Experiment};
use metro::image_mlt::{Follow, Local, Strategy};
use metro::plot::format_number as short;

use super::{Measurements, MotionBlur, Params, box_label, mechanism, regime};

/// One replicate of a method: (seed, name of the image to keep).
type Measure<'a> = dyn Fn(u64, Option<&str>) -> Result<RunRecord> + 'a;

pub(super) fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
    let s = &p.setup;
    let study = ImageStudy::new(s, s.width, s.height, ctx.seed)?;
    let scene = &study.scene;
    let n_main = 5 * s.seeds as u64 + 4;
    let n_regime = (p.regime_widths.len() as u64 + 1) * (1 + p.regime_dts.len() as u64);
    let bar = ctx.progress(n_main + n_regime, MotionBlur::NAME);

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
            fixed(p.du, p.dt).kinds().to_strings(),
            &|seed, img| study.metropolis(&fixed(p.du, p.dt), &study.marks, seed, img),
        ),
        (
            "big",
            format!(
                "Metropolis {} (slide 43 left)",
                box_label(p.big_du, p.big_dt)
            ),
            fixed(p.big_du, p.big_dt).kinds().to_strings(),
            &|seed, img| study.metropolis(&fixed(p.big_du, p.big_dt), &study.marks, seed, img),
        ),
        (
            "small",
            format!(
                "Metropolis {} (slide 43 right)",
                box_label(p.small_du, p.small_dt)
            ),
            fixed(p.small_du, p.small_dt).kinds().to_strings(),
            &|seed, img| study.metropolis(&fixed(p.small_du, p.small_dt), &study.marks, seed, img),
        ),
        (
            "follow",
            format!(
                "Metropolis following the motion, v·Δt ± {} px, Δt ±{} t",
                short(p.follow_du),
                short(p.follow_dt)
            ),
            follow.kinds().to_strings(),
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
    let mechanism = mechanism::measure(p, ctx, scene, s.width, &|| bar.inc(1))?;
    // --- The regime map.
    let (scales, regime) = regime::measure(p, ctx, &study, &methods, &mechanism, &|| bar.inc(1))?;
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
