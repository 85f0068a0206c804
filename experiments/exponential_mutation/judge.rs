//! The verdicts: slide 44's robustness to the choice of sizes, the best
//! fixed size without tuning, slide 43's two failures beaten, acceptance
//! between the ends, and equal samples and equal time against slide 41's box
//! and stratified.

use crate::image::draw::cell;
use metro::experiment::RunOf;
use metro::plot::format_number as short;
use metro::report::num;
use metro::verdict::Claim;

use super::analysis::Analysis;
use super::{ExponentialMutation, fixed_label};

pub(super) fn claims(run: &RunOf<ExponentialMutation>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let (fix, exp) = (a.method("fixed"), a.method("exponential"));
    let fixed = &a.sweeps.fixed;
    let (s0, s1) = (fixed[0].at, fixed[fixed.len() - 1].at);
    let (f0, f1) = (
        a.method(&fixed[0].key),
        a.method(&fixed[fixed.len() - 1].key),
    );
    let mut claims = Vec::new();

    // Slide 44: robust to the choice of sizes.
    claims.push(
        Claim::new(
            format!(
                "Slide 44, robust to the choice: over the same sizes s = {}…{} px, the exponential mutation's whole-image RMSE varies less than the fixed box's",
                short(s0),
                short(s1)
            ),
            a.spread_ratio_exponential_over_fixed.below(1.0),
            format!(
                "largest / smallest mean RMSE over the sizes: exponential (rmax/rmin = {}) {}, fixed {}; estimate is their ratio (jackknife over seeds)",
                short(p.centred_ratio),
                num(a.spread_exponential),
                num(a.spread_fixed)
            ),
        )
        .id("slide44-spread-vs-fixed"),
    );
    // "Within 1.5× of the best fixed size" is "within 1.5× of every fixed
    // size" (the best is the lowest): a claim on every size.
    claims.push(
        Claim::every_of(
            format!(
                "Without tuning, the exponential mutation over slide 43's range ({}–{} px) is within 1.5× of the best fixed size's whole-image RMSE",
                short(p.rmin),
                short(p.rmax)
            ),
            &a.rmse_ratio_vs_each_fixed_size,
            |_, e| e.below(1.5),
            format!(
                "RMSE {} vs the fixed sizes' {}; estimate is exponential / the fixed size that decides (ratio of mean RMSEs, below 1.5 against every size)",
                cell(&exp.rmse),
                fixed
                    .iter()
                    .map(|x| format!("±{} px {}", short(x.at), cell(&x.rmse)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
        .id("slide44-near-best-fixed"),
    );
    let ends = &a.mse_ratio_vs_fixed_ends.at_95;
    claims.push(
        Claim::every_of(
            format!(
                "The exponential mutation over [{}, {}] px beats both fixed sizes at the ends of that range (slide 43's failures)",
                short(p.rmin),
                short(p.rmax)
            ),
            &a.mse_ratio_vs_fixed_ends,
            |_, e| e.below(1.0),
            format!(
                "whole-image MSE ratio exponential / fixed ±{} px {}, / fixed ±{} px {}",
                short(s0),
                ends[0].show(),
                short(s1),
                ends[1].show()
            ),
        )
        .id("slide43-ends-beaten"),
    );
    claims.push(
        Claim::every_of(
            "\"Will reject when too big, still try wide variety\": its acceptance lies between the fixed sizes' at the two ends of its range",
            &a.acceptance_minus_fixed_ends,
            |i, e| if i == 0 { e.below(0.0) } else { e.above(0.0) },
            format!(
                "acceptance {} vs fixed ±{} px {} and ±{} px {}; estimates are the differences",
                cell(exp.acceptance_local_mean.as_ref()),
                short(s0),
                cell(f0.acceptance_local_mean.as_ref()),
                short(s1),
                cell(f1.acceptance_local_mean.as_ref())
            ),
        )
        .id("slide44-acceptance-between-ends"),
    );
    claims.push(
        Claim::new(
            format!(
                "At the same total number of samples the exponential mutation has lower whole-image MSE than slide 41's {}",
                fixed_label(p.fixed_du, p.fixed_dt)
            ),
            a.mse_ratio_vs_fixed.below(1.0),
            format!(
                "whole-image RMSE {} vs {}; estimate is the MSE ratio",
                cell(&exp.rmse),
                cell(&fix.rmse)
            ),
        )
        .id("slide45-equal-samples-vs-fixed"),
    );
    let e = &a.efficiency_vs_stratified_bright;
    claims.push(
        Claim::new(
            "Equal run time: the exponential mutation is more efficient (1/(MSE·t)) than stratified on the bright moving objects",
            e.ratio.above(1.0).unless(e.off_regime.clone()),
            format!(
                "efficiency ratio exponential / stratified in the bright region {}, each fitted over the last decade of its curve",
                e.ratio.show()
            ),
        )
        .timed()
        .id("equal-time-vs-stratified-bright"),
    );
    let e = &a.efficiency_vs_fixed_whole;
    claims.push(
        Claim::new(
            "Equal run time: the exponential mutation is more efficient than slide 41's fixed box over the whole image",
            e.ratio.above(1.0).unless(e.off_regime.clone()),
            format!(
                "efficiency ratio exponential / fixed over the whole image {}",
                e.ratio.show()
            ),
        )
        .timed()
        .id("equal-time-vs-fixed-whole"),
    );
    claims
}
