//! The verdicts: slide 42 at equal samples and equal time, slide 43's two
//! studies, where the regime map says slide 42 holds, the mechanism, and
//! the motion-following perturbation.

use crate::image::draw::mean_cell;
use crate::image::{MethodRuns, Region};
use metro::curve::{efficiency_ratio, off_regime};
use metro::experiment::RunOf;
use metro::plot::format_number as short;
use metro::report::num;
use metro::stats::interval::{self, ratio_of_means};
use metro::verdict::{Claim, Test};

use super::mechanism::{per_chain, travel_frac, travel_px};
use super::{MotionBlur, box_label};

pub(super) fn claims(run: &RunOf<MotionBlur>) -> Vec<Claim> {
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
            let r_whole =
                interval::ratio_of_means_at(&x.mse(Region::Whole), &mlt.mse(Region::Whole), level);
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
