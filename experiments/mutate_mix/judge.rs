//! The verdicts of `mutate-mix`: the analysis' estimates against the
//! slides' thresholds.

use metro::experiment::RunOf;
use metro::oned::Recording;
use metro::report::num;
use metro::verdict::{Claim, Test};

use super::analyse::Analysis;
use super::{MutateMix, Params, Shape, label, show};

pub(super) fn judge(run: &RunOf<MutateMix>, a: &Analysis) -> Vec<Claim> {
    let p = &run.params;
    let n = p.panel_mutations;
    let l1 = |key: &str| a.strategy(key).l1_at_panel_mutations;
    let (e1, emix, e2) = (l1("mutate1"), l1("mix"), l1("mutate2"));
    let mix_label = label(p, "mix");
    let mut claims = Vec::new();

    if let Some(acc) = &a.acceptance_in_mix {
        claims.push(Claim::new(
            "mutate2 is accepted more often than mutate1 (slide 26: it \"increases acceptance probability\")",
            acc.walk_minus_uniform.above(0.0),
            format!(
                "acceptance in the mix, mean over runs: mutate2 {}, mutate1 {}; estimate is their difference",
                num(acc.walk_mean),
                num(acc.uniform_mean)
            ),
        ).id("slide26-mutate2-accepted-more"));
    }

    claims.push(Claim::new(
        format!("Slide 27: at {n} mutations the {mix_label} has lower L1 error than mutate1 only"),
        a.l1_mix_minus_mutate1.below(0.0),
        format!(
            "L1 {} vs {} over {} runs each; estimate is mix − mutate1 (the regime study below shows when the mix wins)",
            show(emix),
            show(e1),
            emix.n
        ),
    ).id("slide27-mix-vs-mutate1"));
    claims.push(Claim::new(
        format!("Slides 27–28: at {n} mutations the {mix_label} has lower L1 error than mutate2 only"),
        a.l1_mix_minus_mutate2.below(0.0),
        format!("L1 {} vs {}; estimate is mix − mutate2", show(emix), show(e2)),
    ).id("slide28-mix-vs-mutate2"));
    claims.push(Claim::every_of(
        format!("Slide 28: mutate2 alone explores worst, the largest L1 error of the three at {n} mutations"),
        &a.l1_mutate2_minus_others,
        |_, e| e.above(0.0),
        format!(
            "L1 mutate2 {}, mix {}, mutate1 {}; estimates are mutate2 − each other",
            show(e2),
            show(emix),
            show(e1)
        ),
    ).id("slide28-mutate2-worst"));
    let eff = a.efficiency_mix_over_mutate2;
    claims.push(
        Claim::new(
            "In run time too, the mix beats mutate2 only: its efficiency 1/(L1²·t) is higher",
            eff.above(1.0).unless(a.efficiency_off_regime.clone()),
            format!(
                "efficiency ratio mix / mutate2 {}, each fitted over the last decade of its curve (up to {} mutations)",
                eff.show(),
                p.mutations
            ),
        )
        .timed()
        .id("efficiency-mix-vs-mutate2"),
    );
    claims.extend(judge_sweep(p, a));
    claims.extend(judge_regime(p, a));
    claims
}

/// Slide 22's sweep: the ratio matters little, having both mutations does.
fn judge_sweep(p: &Params, a: &Analysis) -> Vec<Claim> {
    const BOTH_MATTER: &str = "…but having both mutations matters: mutate2 alone (P(mutate1) = 0) is worse than every mix from 0.05 to 0.5";
    let mut claims = Vec::new();
    let Some(mid) = &a.sweep_middle else {
        // A sweep edited down to fewer points says so, rather than
        // dropping the slide's claim from the page.
        let ratios = a
            .sweep
            .iter()
            .filter(|s| (0.05..=0.5).contains(&s.p_uniform))
            .count();
        claims.push(Claim::new(
            "Slide 22: the relative frequency of the mutations is \"not so important\" (P(mutate1) from 0.05 to 0.5)",
            Test::fact(false, 0).unless(Some(format!(
                "the sweep has {ratios} point(s) with P(mutate1) in [0.05, 0.5], fewer than the 2 this claim compares"
            ))),
            "not measured at this run's `sweep`",
        ).id("slide22-ratio-not-important"));
        claims.push(both_unmeasured(BOTH_MATTER));
        return claims;
    };
    claims.push(Claim::every_of(
        format!(
            "Slide 22: the relative frequency of the mutations is \"not so important\": for P(mutate1) from 0.05 to 0.5 the mean L1 error after {} mutations varies by less than a factor of 2",
            p.sweep_mutations
        ),
        &mid.pair_ratios,
        |_, e| e.within(0.5, 2.0),
        format!(
            "largest / smallest mean L1 over {} ratios: {}; estimate is the ratio of the pair that decides, every one of the {} pairs inside [1/2, 2]",
            mid.ratios,
            num(mid.spread),
            mid.pair_ratios.len()
        ),
    ).id("slide22-ratio-not-important"));
    let pure = a.sweep.iter().find(|s| s.p_uniform == 0.0);
    match (&mid.mutate2_alone_minus_mix, pure) {
        (Some(parts), Some(pure)) => claims.push(
            Claim::every_of(
                BOTH_MATTER,
                parts,
                |_, e| e.above(0.0),
                format!(
                    "mean L1 at P = 0: {}; estimates are L1(P = 0) − L1(mix) over {} mixes",
                    show(pure.l1_final),
                    mid.ratios
                ),
            )
            .id("slide22-both-mutations-matter"),
        ),
        _ => claims.push(both_unmeasured(BOTH_MATTER)),
    }
    claims
}

fn both_unmeasured(claim: &str) -> Claim {
    Claim::new(
        claim,
        Test::fact(false, 0).unless(Some(
            "the sweep needs P(mutate1) = 0 and at least 2 points in [0.05, 0.5]".into(),
        )),
        "not measured at this run's `sweep`",
    )
    .id("slide22-both-mutations-matter")
}

/// The regime behind slide 27.
fn judge_regime(p: &Params, a: &Analysis) -> Vec<Claim> {
    use Recording::{ExpectedValues as Ev, Visited};
    let n = p.panel_mutations;
    let c = |shape: Shape, rec: Recording, s: &str| show(a.cell(shape, rec, s));
    vec![
        Claim::new(
            format!(
                "Where uniform proposals are mostly rejected (a bump of σ = {}), the mix beats mutate1 only at {n} mutations, as slide 27 shows",
                p.bump_sigma
            ),
            a.bump_l1_mix_minus_mutate1.below(0.0),
            format!(
                "L1 mix {} vs mutate1 {} over {} runs; estimate is mix − mutate1",
                c(Shape::Bump, Ev, "mix"),
                c(Shape::Bump, Ev, "mutate1"),
                p.regime_runs
            ),
        ).id("slide27-regime-bump-mix-vs-mutate1"),
        Claim::new(
            "On f1, expected values help mutate1 more than the mix: they recover what its rejected uniform proposals saw, so slide 15's recording lowers mutate1's L1 error by more than the mix's",
            a.expected_values_gain_mutate1_minus_mix.above(0.0),
            format!(
                "L1 with slide 13's plain recording → with expected values: mutate1 {} → {}, mix {} → {}; estimate is the difference of the two drops (paired runs are independent seeds, so Welch)",
                c(Shape::F1, Visited, "mutate1"),
                c(Shape::F1, Ev, "mutate1"),
                c(Shape::F1, Visited, "mix"),
                c(Shape::F1, Ev, "mix")
            ),
        ).id("slide15-expected-values-help-mutate1"),
    ]
}
