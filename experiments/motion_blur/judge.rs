//! The verdicts: slide 42 at equal samples and equal time, slide 43's two
//! studies, where the regime map says slide 42 holds, the mechanism, and
//! the motion-following perturbation.

use crate::image::draw::cell;
use crate::image::{Efficiency, Region};
use metro::experiment::RunOf;
use metro::plot::format_number as short;
use metro::report::num;
use metro::verdict::Claim;

use super::analysis::Analysis;
use super::{MotionBlur, box_label};

pub(super) fn claims(run: &RunOf<MotionBlur>, a: &Analysis) -> Vec<Claim> {
    let mut claims = slide42(run, a);
    claims.extend(slide43(run, a));
    claims.extend(regime(run, a));
    claims.extend(mechanism_and_follow(run, a));
    claims
}

/// Slide 42 at equal samples and at equal time, by region.
fn slide42(run: &RunOf<MotionBlur>, a: &Analysis) -> Vec<Claim> {
    let s = &run.params.setup;
    let (strat, mlt) = (a.method("stratified"), a.method("metropolis"));
    let mut claims = Vec::new();
    let n = s.spp;

    // Slide 42 at the same total number of samples.
    claims.push(Claim::new(
        format!("Slide 42, same total number of samples ({n} per pixel): Metropolis has lower MSE than stratified on the bright moving objects"),
        mlt.bright_mse_ratio_vs_stratified.below(1.0),
        format!(
            "bright-region RMSE {} vs {} (mean ± 95% over {} seeds each); estimate is the MSE ratio Metropolis / stratified",
            cell(&mlt.rmse_bright),
            cell(&strat.rmse_bright),
            s.seeds
        ),
    ).id("slide42-bright-equal-samples"));
    claims.push(Claim::new(
        "Same total number of samples: Metropolis has higher MSE than stratified on the dim background",
        mlt.dim_mse_ratio_vs_stratified.above(1.0),
        format!(
            "dim-region RMSE {} vs {}; estimate is the MSE ratio Metropolis / stratified",
            cell(&mlt.rmse_dim),
            cell(&strat.rmse_dim)
        ),
    ).id("slide42-dim-equal-samples"));
    // Equal run time: efficiency 1/(MSE·t).
    let equal_time: [(Region, &str, bool, &Efficiency, &str); 3] = [
        (
            Region::Bright,
            "Equal run time: Metropolis is more efficient (1/(MSE·t)) than stratified on the bright moving objects",
            true,
            &a.efficiency_bright,
            "slide42-bright-equal-time",
        ),
        (
            Region::Dim,
            "Equal run time: Metropolis is less efficient than stratified on the dim background",
            false,
            &a.efficiency_dim,
            "slide42-dim-equal-time",
        ),
        (
            Region::Whole,
            "Equal run time: Metropolis is more efficient than stratified over the whole image",
            true,
            &a.efficiency_whole,
            "slide42-whole-equal-time",
        ),
    ];
    for (region, text, above, e, id) in equal_time {
        let test = if above {
            e.ratio.above(1.0)
        } else {
            e.ratio.below(1.0)
        };
        claims.push(
            Claim::new(
                text,
                test.unless(e.off_regime.clone()),
                format!(
                    "efficiency ratio Metropolis / stratified in the {} {}, each fitted over the last decade of its curve up to {n} samples per pixel",
                    region.name(),
                    e.ratio.show()
                ),
            )
            .timed()
            .id(id),
        );
    }
    claims
}

/// Slide 43's parameter studies: one claim per side, acceptance against
/// slide 41's (below half for the big box, above for the small), image
/// worse.
fn slide43(run: &RunOf<MotionBlur>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let mlt = a.method("metropolis");
    let mut claims = Vec::new();
    for (side, key, label, what, more) in [
        (
            "left",
            "big",
            box_label(p.big_du, p.big_dt),
            "many rejections — the perturbation is accepted less than half as often as slide 41's, and the image is worse",
            false,
        ),
        (
            "right",
            "small",
            box_label(p.small_du, p.small_dt),
            "accepted more often, but does not explore Ω well — the image is worse than slide 41's",
            true,
        ),
    ] {
        let (x, parts) = (
            a.method(key),
            if more {
                &a.slide43_small
            } else {
                &a.slide43_big
            },
        );
        let (r_acc, r_whole) = (parts.at_95[0], parts.at_95[1]);
        claims.push(
            Claim::every_of(
                format!("Slide 43 {side} ({label}): {what}"),
                parts,
                |i, e| match (i, more) {
                    (0, true) => e.above(1.0),
                    (0, false) => e.below(0.5),
                    _ => e.above(1.0),
                },
                format!(
                    "perturbation acceptance {} vs {} (ratio {}); whole-image RMSE {} vs {} (MSE ratio {})",
                    cell(x.acceptance_local_mean.as_ref()),
                    cell(mlt.acceptance_local_mean.as_ref()),
                    r_acc.show(),
                    cell(&x.rmse),
                    cell(&mlt.rmse),
                    r_whole.show()
                ),
            )
            .id(&format!("slide43-{key}-step")),
        );
    }
    claims
}

/// Where slide 42 holds: the win fails at the narrowest film and holds at
/// the set-up's.
fn regime(run: &RunOf<MotionBlur>, a: &Analysis) -> Option<Claim> {
    let p = &run.params;
    let s = &p.setup;
    a.regime_claim.as_ref().map(|r| {
        let w0 = r.narrowest_width;
        let (lo, hi) = (r.bright_mse_ratio.at_95[0], r.bright_mse_ratio.at_95[1]);
        Claim::every_of(
            format!(
                "Slide 42's bright-region win depends on the objects' size against the ±{} px step: at {} it fails at {w0} px wide (balls ≈ {} px in radius) and holds at the set-up's {} px (≈ {} px)",
                short(p.du),
                box_label(p.du, p.dt),
                short(r.ball_radius_narrowest),
                s.width,
                short(r.ball_radius_setup)
            ),
            &r.bright_mse_ratio,
            |i, e| if i == 0 { e.above(1.0) } else { e.below(1.0) },
            format!(
                "bright MSE ratio Metropolis / stratified {} at {w0} px and {} at {} px, over {} and {} seeds (regime map below)",
                lo.show(),
                hi.show(),
                s.width,
                lo.n,
                hi.n
            ),
        )
        .id("regime-object-size-vs-step")
    })
}

/// The mechanism at the set-up's size, and the perturbation that follows
/// the motion.
fn mechanism_and_follow(run: &RunOf<MotionBlur>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let s = &p.setup;
    let (mlt, follow) = (a.method("metropolis"), a.method("follow"));
    let mut claims = Vec::new();
    let (c41, cf) = (a.mechanism("metropolis"), a.mechanism("follow"));
    claims.push(Claim::new(
        format!(
            "Why (measured): on the moving objects, the (u, v) part of slide 41's perturbation (±{} px) is accepted less often than its t part (±{} t)",
            short(p.du),
            short(p.dt)
        ),
        a.uv_minus_t_acceptance.below(0.0),
        format!(
            "mean acceptance probability on the moving objects: (u, v) part {}, t part {}, both {}, over {} chains of {} steps; estimate is (u, v) − t",
            cell(c41.accept_uv.as_ref()),
            cell(c41.accept_t.as_ref()),
            cell(c41.accept_both.as_ref()),
            c41.chains,
            p.mechanism_steps
        ),
    ).id("mechanism-uv-vs-t-acceptance"));
    claims.push(Claim::new(
        format!(
            "Beyond the lecture: the perturbation that follows the motion travels farther along the streaks per {} steps than slide 41's",
            p.travel_lag
        ),
        a.travel_ratio_follow_over_slide41.above(1.0),
        format!(
            "RMS travel along the streak per {} steps, as a fraction of the streak's length: following {} ({} px), slide 41 {} ({} px), over {} chains each; estimate is their ratio (a chain that has forgotten where it was on the streak gives about 0.41, the RMS distance of two uniform points on a segment)",
            p.travel_lag,
            cell(cf.travel_streak_fraction_rms.as_ref()),
            cell(cf.travel_px_rms.as_ref()),
            cell(c41.travel_streak_fraction_rms.as_ref()),
            cell(c41.travel_px_rms.as_ref()),
            cf.chains
        ),
    ).id("follow-travel-vs-slide41"));
    claims.push(Claim::new(
        "Beyond the lecture: at the same total number of samples, following the motion lowers the bright-region MSE below slide 41's perturbation's",
        a.follow_bright_mse_ratio_vs_slide41.below(1.0),
        format!(
            "bright-region RMSE {} vs {}; estimate is the MSE ratio following / slide 41",
            cell(&follow.rmse_bright),
            cell(&mlt.rmse_bright)
        ),
    ).id("follow-bright-equal-samples"));
    let e = &a.follow_efficiency_bright_vs_slide41;
    claims.push(
        Claim::new(
            "Beyond the lecture: at equal run time too, following the motion is more efficient on the bright moving objects than slide 41's perturbation",
            e.ratio.above(1.0).unless(e.off_regime.clone()),
            format!(
                "efficiency ratio following / slide 41 in the bright region {} (median render time {} s vs {} s: its velocity field and transition densities cost time)",
                e.ratio.show(),
                num(follow.seconds_median),
                num(mlt.seconds_median)
            ),
        )
        .timed()
        .id("follow-bright-equal-time"),
    );
    if let Some(f) = &a.follow_vs_box {
        let show = |e: Option<_>| e.map_or("—".into(), |e: metro::stats::Estimate| e.show());
        claims.push(Claim::new(
            format!(
                "Beyond the lecture, why: at the same long time step ±{} t, following the motion has lower bright-region MSE than slide 41's box, which leaves the tube",
                short(p.follow_dt)
            ),
            f.bright_mse_ratio.below(1.0),
            format!(
                "bright MSE ratio following / box at ±{} t {} ({} seeds each, the regime cells at {} px); against stratified: following {}, the box {}, and the box at its best time step on the map (±{} t) {}",
                short(p.follow_dt),
                f.bright_mse_ratio.show(),
                p.regime_seeds,
                s.width,
                show(f.follow_vs_stratified),
                show(f.box_vs_stratified),
                f.best_box.map_or("—".into(), |b| short(b.0)),
                show(f.best_box.map(|b| b.1))
            ),
        ).id("follow-vs-box-long-time-step"));
    }
    claims
}
