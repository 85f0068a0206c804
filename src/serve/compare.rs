//! The verdict of the page's compare mode: which of two configurations has
//! the lower L1 error on one target, at one budget, over repeats on the same
//! seeds.
//!
//! The claim "A's L1 error is lower than B's" is judged as every claim of
//! the workbench ([`crate::verdict`]): the ratio of the mean L1 errors,
//! mean(L1_A) / mean(L1_B), with its jackknife interval on the log scale
//! ([`interval::ratio_of_means`]), holds when the whole 95% interval is
//! below 1, fails (B is lower) when it is wholly above 1, and is otherwise
//! unresolved, with the repeats that would settle it. A side whose chains
//! were flagged as not mixed is named beside the verdict: a stuck chain's
//! L1 can look fine for a seed and be far off for the next.

use serde::Serialize;

use crate::format::num;
use crate::sample::SampleResult;
use crate::stats::interval::{self, Estimate};
use crate::verdict::Status;

/// The comparison of two sides' L1 errors over their repeats.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// "a", "b", or none while the interval decides nothing.
    pub lower: Option<&'static str>,
    /// Of the claim "A's L1 error is lower than B's".
    pub status: Status,
    /// mean(L1_A) / mean(L1_B) with its 95% interval.
    pub ratio: Estimate,
    /// mean(L1_A) − mean(L1_B), Welch's 95% interval.
    pub difference: Estimate,
    /// Each side's mean L1 error with its interval.
    pub l1_a: Estimate,
    pub l1_b: Estimate,
    /// Repeats each side was flagged in (its chains had not mixed).
    pub flagged_a: usize,
    pub flagged_b: usize,
    /// Repeats that would settle an unresolved verdict, if the estimate
    /// and spread stayed as they are.
    pub repeats_to_settle: Option<usize>,
    /// The verdict in one sentence.
    pub text: String,
}

/// Each repeat's L1 error of a result, and the repeats flagged.
fn l1s(r: &SampleResult) -> (Vec<f64>, usize) {
    let l1 = r.repeats.iter().map(|o| o.l1_error).collect();
    let flagged = r.repeated.as_ref().map_or(0, |q| q.flagged);
    (l1, flagged)
}

/// Judge A against B from their results (two repeats or more each).
pub fn verdict(a: &SampleResult, b: &SampleResult) -> Verdict {
    let ((la, flagged_a), (lb, flagged_b)) = (l1s(a), l1s(b));
    let ratio = interval::ratio_of_means(&la, &lb);
    let test = ratio.below(1.0);
    let lower = match test.status {
        Status::Holds => Some("a"),
        Status::Fails => Some("b"),
        Status::Unresolved => None,
    };
    let settle = test.replicates_to_settle();
    let shown = format!(
        "mean L1 of A / mean L1 of B = {} [{}, {}] over {} repeats",
        num(ratio.value),
        num(ratio.lo),
        num(ratio.hi),
        la.len().min(lb.len())
    );
    let mut text = match lower {
        Some(side) => format!(
            "{} has the lower L1 error: {shown}, the whole 95% interval {} 1.",
            side.to_uppercase(),
            if side == "a" { "below" } else { "above" }
        ),
        None => format!(
            "Undecided: {shown}; the 95% interval includes 1{}.",
            settle.map_or(String::new(), |n| format!(
                ", and about {n} repeats would settle it"
            ))
        ),
    };
    for (side, n) in [("A", flagged_a), ("B", flagged_b)] {
        if n > 0 {
            text += &format!(
                " {side} was flagged in {n} of {} repeats: its chains had not mixed, so its L1 error is not to be trusted.",
                la.len()
            );
        }
    }
    Verdict {
        lower,
        status: test.status,
        ratio,
        difference: interval::difference(&la, &lb),
        l1_a: interval::mean(&la),
        l1_b: interval::mean(&lb),
        flagged_a,
        flagged_b,
        repeats_to_settle: settle,
        text,
    }
}
