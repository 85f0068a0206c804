//! The verdicts: slide 44's robustness to the choice of sizes, the best
//! fixed size without tuning, slide 43's two failures beaten, acceptance
//! between the ends, and equal samples and equal time against slide 41's box
//! and stratified.

use crate::image::draw::mean_cell;
use crate::image::{MethodRuns, Region};
use metro::curve::{efficiency_ratio, off_regime};
use metro::experiment::RunOf;
use metro::plot::format_number as short;
use metro::report::num;
use metro::stats::interval::{self, Scale, difference_at, ratio_of_means};
use metro::verdict::{Claim, Test};

use super::{ExponentialMutation, fixed_label};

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

pub(super) fn claims(run: &RunOf<ExponentialMutation>) -> Vec<Claim> {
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
