//! The verdicts of `startup-bias`: the analysis' estimates against the
//! slides' thresholds.

use metro::plot::format_number;
use metro::report::num;
use metro::verdict::Claim;

use super::analyse::{Analysis, CellAnalysis};
use super::{Params, Strategy};

pub(super) fn judge(p: &Params, a: &Analysis) -> Vec<Claim> {
    let delta = p.bias_tolerance;
    let fixed = a.cells(Strategy::Fixed);
    let mut claims = Vec::new();

    claims.push(Claim::every_of(
        format!(
            "Strategies 3 and 4 are unbiased at every chain length (slides 36–37): every interval of the relative bias lies within ±{delta}"
        ),
        &a.weighted_bias,
        |_, e| e.equals(0.0, delta),
        format!(
            "{} intervals; largest |bias|/se = {:.2}",
            a.weighted_bias.len(),
            a.weighted_worst_z
        ),
    ).id("slide36-weighted-starts-unbiased"));
    let short: Vec<&CellAnalysis> = fixed.iter().filter(|c| c.length <= 100).collect();
    claims.push(Claim::every_of(
        format!("Strategy 1 (fixed start) is biased for short chains (slide 34): at every N ≤ 100 the interval of the relative bias lies outside ±{delta}"),
        &a.fixed_bias_short,
        |_, e| e.differs(0.0, delta),
        format!(
            "relative bias {} at N = 1, {} at N = {} ({} intervals)",
            fixed[0].relative_bias.show(),
            short.last().map_or(String::new(), |c| c.relative_bias.show()),
            short.last().map_or(0, |c| c.length),
            short.len()
        ),
    ).id("slide34-fixed-start-biased"));
    let (first, last) = (&fixed[0], fixed.last().expect("lengths"));
    claims.push(Claim::new(
        "…and the bias shrinks as the chain grows (x_i converges to f_pdf): at the longest chain less than half of it is left",
        a.fixed_bias_shrink.below(0.5),
        format!(
            "|bias| at N = {} over |bias| at N = 1 (delta method); relative bias {} → {}",
            last.length,
            first.relative_bias.show(),
            last.relative_bias.show()
        ),
    ).id("slide34-bias-shrinks"));

    let burn: Vec<(u64, &[CellAnalysis])> = p
        .burn_in
        .iter()
        .map(|&b| (b, a.cells(Strategy::BurnIn(b))))
        .collect();
    if let Some(bb) = &a.burn_in_bias {
        claims.push(Claim::every_of(
            format!(
                "Dummy iterations are \"not a good solution\" (slide 35): {} of them leave a bias beyond ±{delta} at every N ≤ 100",
                bb.burn_in
            ),
            &bb.short,
            |_, e| e.differs(0.0, delta),
            burn.iter()
                .map(|(b, c)| format!("B = {b}: relative bias {} at N = 1", c[0].relative_bias.show()))
                .collect::<Vec<_>>()
                .join("; "),
        ).id("slide35-dummy-iterations-leave-bias"));
    }
    if let Some(drops) = &a.burn_in_drops {
        claims.push(Claim::every_of(
            "More dummy iterations leave less bias: |bias| at N = 1 falls with each larger B",
            drops,
            |_, e| e.above(0.0),
            format!(
                "relative bias at N = 1: {} with no burn-in, {}; estimates are successive drops of |bias|/truth",
                num(first.relative_bias.value),
                burn.iter()
                    .map(|(b, c)| format!("{} after {b}", num(c[0].relative_bias.value)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ).id("slide35-more-dummy-iterations-less-bias"));
    }

    let expected = 2.0 * p.gap_half_width;
    claims.push(Claim::new(
        format!(
            "A single weighted run can come out black (slide 36): the fraction of black runs of strategy 3 is P_p(f(x0) = 0) = 2h = {}",
            num(expected)
        ),
        a.weighted_black_fraction.equals(expected, p.equal_tolerance * expected),
        format!(
            "{} of {} runs black (Clopper–Pearson interval)",
            a.weighted_black, a.weighted_runs
        ),
    ).id("slide36-black-runs"));
    let w = a.cells(Strategy::Weighted);
    let w_last = w.last().expect("lengths");
    let f4 = a.cells(Strategy::Resampled(p.candidates));
    claims.push(Claim::new(
        "…and each weighted run may be completely off (slide 36): even at the longest chain, over a quarter of strategy 3's runs miss the truth by more than 50%",
        w_last.far_off_fraction.above(0.25),
        format!(
            "{} of {} runs off by > 50% at N = {} (strategy 4, n = {}: {} of {})",
            w_last.far_off,
            w_last.runs,
            w_last.length,
            p.candidates,
            f4.last().map_or(0, |c| c.far_off),
            f4.last().map_or(0, |c| c.runs)
        ),
    ).id("slide36-weighted-runs-far-off"));

    if let Some(vr) = &a.variance_ratios {
        claims.push(
            Claim::every_of(
                "Strategy 4's variance is below strategy 3's (n = 1) for every n ≥ 2",
                &vr.parts,
                |_, e| e.below(1.0),
                format!(
                    "variance ratios Var(n)/Var(1) at N = {}: {}",
                    p.sweep_length,
                    vr.ratios
                        .iter()
                        .map(|(k, r)| format!("n = {k}: {}", num(*r)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .id("slide37-resampling-lowers-variance"),
        );
    }

    let fl = a.floor;
    let m3 = w_last.relative_mse;
    claims.push(Claim::every_of(
        format!(
            "Unbiased is not accurate (slide 36: \"not a good solution\"): strategy 3's relative MSE does not go to 0 with the chain's length: at N = {} it is still at least its floor Var_p(w)/I(f)² = {} (less {}%), and above the biased strategy 1's",
            p.max_length,
            num(fl),
            format_number(100.0 * p.equal_tolerance)
        ),
        &a.weighted_mse_over_floor,
        |i, e| match i {
            0 => e.above(fl * (1.0 - p.equal_tolerance)),
            _ => e.above(0.0),
        },
        format!(
            "relative MSE at N = {}: strategy 3 {}, strategy 1 {}",
            p.max_length,
            m3.show(),
            last.relative_mse.show()
        ),
    ).id("slide36-unbiased-not-accurate"));
    claims.push(Claim::every_of(
        format!(
            "Resampling divides that floor by n (slide 37): with n = {} strategy 4's MSE is below strategy 3's at every chain length",
            p.candidates
        ),
        &a.resampled_minus_weighted_mse,
        |_, e| e.below(0.0),
        format!(
            "relative MSE at N = {}: {} (floor {}) vs {}",
            p.max_length,
            f4.last().expect("lengths").relative_mse.show(),
            num(fl / p.candidates as f64),
            m3.show()
        ),
    ).id("slide37-resampling-beats-weighted-mse"));
    claims
}
