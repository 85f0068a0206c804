//! The verdicts of `ergodicity`: the analysis' estimates against the
//! slides' thresholds.

use metro::report::num;
use metro::verdict::{Claim, Test};

use super::Params;
use super::analyse::{Analysis, SweepParts};

pub(super) fn judge(p: &Params, an: &Analysis) -> Vec<Claim> {
    let a = &an.cases[0];
    let n_last = *an.steps.last().expect("checkpoints");
    let mut claims = Vec::new();

    claims.push(Claim::new(
        format!(
            "mutate2 alone on f1 is inefficient (slides 28–29): after {} mutations the start side still holds more than its true 0.5",
            p.panel_mutations
        ),
        a.start_side_mass_at_panel.above(0.5),
        format!(
            "start-side mass over runs; {} crossings per run on average, {} of {} runs never crossed",
            num(a.crossings_at_panel),
            a.runs - a.crossed_at_panel,
            a.runs
        ),
    ).id("slide28-mutate2-inefficient-on-f1"));
    let left = an.excess_left_f1;
    claims.push(Claim::all(
        "…but ergodic, so \"still unbiased in the limit\" (slide 29): the start-side excess over 0.5 shrinks below half of what it was at the panel's length, and every run crosses",
        vec![left.below(0.5), Test::fact(a.crossed_final == a.runs, a.runs)],
        format!(
            "|mass − 0.5| at {n_last} over that at {}: {}; start-side mass {} at {n_last}; {} crossings per run; {} of {} runs crossed",
            p.panel_mutations,
            left.show(),
            a.start_side_mass_final.show(),
            num(a.crossings_final),
            a.crossed_final,
            a.runs
        ),
    ).id("slide29-mutate2-ergodic-on-f1"));

    let per_p = |sp: &SweepParts| {
        sp.p_uniform
            .iter()
            .zip(&sp.parts.at_95)
            .map(|(pu, e)| format!("{pu}: {}", e.show()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(fix) = &an.fix_mass_final {
        let t = p.mass_tolerance;
        claims.push(Claim::every_of(
            format!(
                "Slide 30's fix works for every swept P(mutate1) > 0: by {n_last} mutations the start-side mass is within {t} of 0.5"
            ),
            &fix.parts,
            |_, e| e.equals(0.5, t),
            format!(
                "start-side mass per P(mutate1): {} ({} intervals)",
                per_p(fix),
                fix.parts.len()
            ),
        ).id("slide30-fix-balances-sides"));
    }
    if let Some(goal) = &an.l1_at_goal {
        claims.push(
            Claim::every_of(
                format!(
                    "With P(mutate1) ≥ 0.01 the L1 error falls below {} by {} mutations",
                    p.l1_goal, p.goal_mutations
                ),
                &goal.parts,
                |_, e| e.below(p.l1_goal),
                format!(
                    "mean L1 per P(mutate1): {} ({} intervals)",
                    per_p(goal),
                    goal.parts.len()
                ),
            )
            .id("slide30-fix-reaches-l1-goal"),
        );
    }
    claims
}
