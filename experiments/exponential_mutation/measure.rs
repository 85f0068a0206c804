//! Every configuration once, each over the set-up's seeds: stratified,
//! slide 41's box, the exponential mutation over slide 43's range, and the
//! three sweeps (a configuration two sweeps share is run once).

use crate::image::{ImageStudy, MethodRuns, slide_time_step};
use metro::artefact::Image;
use metro::engine::Mutation;
use metro::error::{Error, Result};
use metro::experiment::{Ctx, Experiment};
use metro::image_mlt::{ExpScale, Local, Strategy};

use super::{ExponentialMutation, Measurements, Params, exp_label, fixed_label};

/// The exponential window `[c/√R, c·√R]` pixels, its time steps on the
/// slides' path.
fn centred(c: f64, ratio: f64) -> std::result::Result<ExpScale, String> {
    let (rmin, rmax) = (c / ratio.sqrt(), c * ratio.sqrt());
    ExpScale::new(rmin, rmax, slide_time_step(rmin), slide_time_step(rmax))
}

pub(super) fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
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

    let bar = ctx.progress(
        ((configs.len() + 1) * s.seeds) as u64,
        ExponentialMutation::NAME,
    );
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
        kinds: m.kinds().to_strings(),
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
