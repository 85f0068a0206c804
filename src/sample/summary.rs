//! The text `metro sample` prints: the numbers of a run, what flagged it,
//! and with repeats their means and intervals.

use crate::stats::interval;
use crate::stats::{MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT};

use super::result::{Diagnostics, SampleResult};

/// How each flag reads on screen.
fn flag_text(flag: &str, d: &Diagnostics, rhat: f64, min_ess: f64) -> String {
    match flag {
        "rank_rhat" => format!("rank R̂ {:.3} > {RANK_RHAT_LIMIT}", d.rank_rhat),
        "bulk_ess" => format!("bulk ESS {:.0} < {min_ess:.0}", d.bulk_ess),
        "tail_ess" => format!("tail ESS {:.0} < {min_ess:.0}", d.tail_ess),
        "rhat" => format!("histogram R̂ {rhat:.3} > {RHAT_LIMIT}"),
        other => other.to_string(),
    }
}

/// The verdict lines of one run: what flagged it, or that nothing did.
fn flags(r: &SampleResult) -> String {
    let d = &r.diagnostics;
    let min_ess = MIN_ESS_PER_CHAIN * r.chains as f64;
    let mut s = String::new();
    if r.chains < 2 {
        s += "  ⚠ one chain: R̂ compares its two halves only, and cannot see a mode the chain never visits (use --chains 2 or more)\n";
    }
    if !d.flagged_by.is_empty() {
        let what: Vec<String> = d
            .flagged_by
            .iter()
            .map(|f| flag_text(f, d, r.rhat, min_ess))
            .collect();
        s += &format!(
            "  ⚠ flagged by {}: the chains have not mixed well enough to trust the histogram\n",
            what.join(", ")
        );
    } else if d.rank_rhat.is_nan() {
        s += "  ⚠ too few states per chain (4 or more) for the rank-normalised diagnostics\n";
    } else {
        s += &format!(
            "  not flagged: rank R̂ ≤ {RANK_RHAT_LIMIT}, bulk and tail ESS ≥ {min_ess:.0} ({MIN_ESS_PER_CHAIN} per chain), histogram R̂ ≤ {RHAT_LIMIT}\n"
        );
    }
    s
}

/// "every state", "every 2nd state", "every 16th state".
pub fn stride_text(stride: u64) -> String {
    format!("every {}", crate::format::nth_state(stride))
}

/// The summary `metro sample` prints: one block for a run, another for repeats.
pub fn summary(r: &SampleResult, bins: usize, labels: &[String], elapsed: f64) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let d = &r.diagnostics;
    match &r.repeated {
        None => {
            let _ = writeln!(
                s,
                "{} steps × {} chain(s) in {:.3} s: acceptance {:.4}, L1 error {:.5} ({} bins)",
                r.steps, r.chains, elapsed, r.acceptance_rate, r.l1_error, bins,
            );
            let worst = d.worst_bin.map_or(String::new(), |w| {
                format!(" (worst bin [{:.4}, {:.4}]: {:.0})", w.lo, w.hi, w.ess)
            });
            let _ = writeln!(
                s,
                "  histogram, {} batches per chain: ESS {:.0}{worst}, split R̂ {:.3}",
                d.batches_per_chain, r.ess, r.rhat
            );
            let _ = writeln!(
                s,
                "  x, {} ({} per chain): rank-normalised split R̂ {:.3}, bulk ESS {:.0}, tail ESS {:.0}",
                stride_text(d.trace_stride),
                d.trace_draws,
                d.rank_rhat,
                d.bulk_ess,
                d.tail_ess
            );
            s += &flags(r);
            for (k, v) in &r.acceptance_by_mutation {
                let _ = writeln!(s, "  acceptance of {k}: {v:.4}");
            }
            if r.modes.len() > 1 {
                for m in &r.modes {
                    let _ = writeln!(
                        s,
                        "  mode [{:.4}, {:.4}]: mass {:.4} (exact {:.4})",
                        m.lo, m.hi, m.mass, m.exact_mass
                    );
                }
                let _ = writeln!(
                    s,
                    "  crossings between modes: {:.1} per chain",
                    r.modes[0].crossings_per_chain
                );
            }
        }
        Some(q) => {
            let _ = writeln!(
                s,
                "{} repeats of {} steps × {} chain(s) in {:.3} s, mean [95% interval]:",
                q.repeats, r.steps, r.chains, elapsed
            );
            let _ = writeln!(s, "  L1 error ({} bins): {}", bins, q.l1_error.show());
            let _ = writeln!(
                s,
                "  histogram ESS ({} batches per chain): {}",
                d.batches_per_chain,
                q.ess.show()
            );
            let _ = writeln!(s, "  ESS of the worst bin: {}", q.worst_bin_ess.show());
            let _ = writeln!(s, "  histogram split R̂: {}", q.rhat.show());
            let _ = writeln!(
                s,
                "  rank-normalised split R̂ of x ({}): {}",
                stride_text(d.trace_stride),
                q.rank_rhat.show()
            );
            let _ = writeln!(s, "  bulk ESS of x: {}", q.bulk_ess.show());
            let _ = writeln!(s, "  tail ESS of x: {}", q.tail_ess.show());
            let min_ess = MIN_ESS_PER_CHAIN * r.chains as f64;
            let by: Vec<String> = [
                ("rank_rhat", format!("rank R̂ > {RANK_RHAT_LIMIT}")),
                ("bulk_ess", format!("bulk ESS < {min_ess:.0}")),
                ("tail_ess", format!("tail ESS < {min_ess:.0}")),
                ("rhat", format!("histogram R̂ > {RHAT_LIMIT}")),
            ]
            .into_iter()
            .map(|(k, text)| format!("{text} in {}", q.flagged_by[k]))
            .collect();
            let _ = writeln!(
                s,
                "  {}flagged in {} of {} repeats ({})",
                if q.flagged > 0 { "⚠ " } else { "" },
                q.flagged,
                q.repeats,
                by.join(", ")
            );
            if r.chains < 2 {
                s += "  ⚠ one chain: R̂ compares its two halves only, and cannot see a mode the chain never visits (use --chains 2 or more)\n";
            }
            let _ = writeln!(s, "  acceptance: {}", q.acceptance_rate.show());
            for l in labels {
                let e = interval::mean(
                    &r.repeats
                        .iter()
                        .map(|o| o.acceptance_by_mutation.get(l).copied().unwrap_or(f64::NAN))
                        .collect::<Vec<_>>(),
                );
                let _ = writeln!(s, "  acceptance of {l}: {}", e.show());
            }
            if r.modes.len() > 1 {
                for (m, e) in r.modes.iter().zip(&q.mode_mass) {
                    let _ = writeln!(
                        s,
                        "  mode [{:.4}, {:.4}]: mass {} (exact {:.4})",
                        m.lo,
                        m.hi,
                        e.show(),
                        m.exact_mass
                    );
                }
                let _ = writeln!(
                    s,
                    "  crossings between modes per chain: {}",
                    q.mode_crossings[0].show()
                );
            }
        }
    }
    s
}

/// `text`, cut at `n` characters with an ellipsis at the end.
pub fn shorten(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_string()
    } else {
        format!("{}…", text.chars().take(n - 1).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_and_titles_read_as_words() {
        assert_eq!(shorten("abcdef", 4), "abc…");
        let every: Vec<String> = [1, 2, 16, 32, 1 << 21].map(stride_text).to_vec();
        assert_eq!(
            every,
            [
                "every state",
                "every 2nd state",
                "every 16th state",
                "every 32nd state",
                "every 2097152nd state"
            ]
        );
    }
}
