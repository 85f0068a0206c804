//! Judge: the speed-up against V_c on the per-point metric (the paper's
//! claim), the family's set-up, the θ study with common random numbers,
//! replica exchange on `two-slits`, agreement on every scene, `closed`:
//! the analysis' estimates compared with thresholds.

use metro::experiment::RunOf;
use metro::photon::metric::{GLOBAL, PER_POINT};
use metro::report::num;
use metro::verdict::{Claim, Status, Test};

use super::analyse::{Analysis, Point};
use super::*;

pub fn judge(run: &RunOf<AdaptivePhoton>, a: &Analysis) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let target = p.speedup_target;
    let points = &a.points;
    let listing = |f: &dyn Fn(&Point) -> Estimate| {
        points
            .iter()
            .map(|pt| format!("{} at V_c {}", f(pt).show(), num(pt.vc.value)))
            .collect::<Vec<_>>()
            .join("; ")
    };
    let family = format!(
        "over {} members from V_c {} to {}",
        points.len(),
        num(points.first().map_or(f64::NAN, |x| x.vc.value)),
        num(points.last().map_or(f64::NAN, |x| x.vc.value))
    );

    // --- Speed-up against visibility: the per-point metric (the claim),
    // V_c known (diagnostic), the global metric (secondary).
    for (k, known, lead, id) in [
        (PER_POINT, false, "", "slide70-speedup-grows-as-vc-falls"),
        (
            PER_POINT,
            true,
            "Diagnostic (V_c known: the chain's average scaled by the exact V_c instead of V̂_c): ",
            "slide70-speedup-grows-vc-known",
        ),
        (
            GLOBAL,
            false,
            "Secondary metric (global relative RMSE, which the bright spot decides): ",
            "slide70-speedup-grows-global-metric",
        ),
    ] {
        let slope_e = if known {
            a.slope_per_point_known
        } else {
            a.slopes[k]
        };
        let f = move |pt: &Point| if known { pt.known[k] } else { pt.speedup[k] };
        claims.push(
            Claim::new(
                format!(
                    "{lead}the speed-up of adaptive MCMC over uniform photon tracing on the {} metric grows as V_c falls: the slope of ln(speed-up) against ln V_c over the `spot` family is negative",
                    metric_name(k)
                ),
                slope_e.below(0.0),
                format!(
                    "fitted slope {} {family}; speed-up = efficiency ratio 1/(MSE·t), each fitted over its last decade, the reference's own error taken out: {}",
                    slope_e.show(),
                    listing(&f)
                ),
            )
            .id(id)
            .timed(),
        );
    }
    for (known, lead, id) in [
        (false, "", "slide70-speedup-reaches-target"),
        (
            true,
            "Diagnostic (V_c known): ",
            "slide70-speedup-reaches-target-vc-known",
        ),
    ] {
        let f = move |pt: &Point| {
            if known {
                pt.known[PER_POINT]
            } else {
                pt.speedup[PER_POINT]
            }
        };
        let (parts, crossing) = if known {
            (&a.speedup_per_point_known, a.crossing_per_point_known)
        } else {
            (&a.speedup_per_point, a.crossing_per_point)
        };
        let regime = |i: usize| {
            if known {
                points[i].regime_known[PER_POINT].clone()
            } else {
                points[i].regime[PER_POINT].clone()
            }
        };
        let above = |i: usize, e: Estimate| e.above(target).unless(regime(i));
        let at = parts
            .corrected
            .iter()
            .enumerate()
            .position(|(i, &e)| above(i, e).status == Status::Holds);
        let largest = points
            .iter()
            .map(f)
            .max_by(|a, b| a.value.total_cmp(&b.value));
        let where_ = match (at, crossing) {
            (Some(i), _) => format!(
                "first wholly above {target}× at the Bonferroni level at V_c = {}",
                points[i].vc.show()
            ),
            (None, Some((mid, early, late))) => format!(
                "the curve reaches {target}× at V_c ≈ {} (its interval's edges between V_c {} and {}) but no member's Bonferroni interval is wholly above",
                num(mid),
                num(early),
                if late.is_nan() {
                    "beyond the family".into()
                } else {
                    num(late)
                }
            ),
            (None, None) => format!(
                "not within the family (largest speed-up {})",
                largest.map_or(String::new(), |e| e.show())
            ),
        };
        claims.push(
            Claim::any_of(
                format!("{lead}the per-point speed-up reaches {target}× somewhere in the `spot` family (V_c from 1e-2 to 1e-5)"),
                parts,
                above,
                format!("{where_}; some member above at the Bonferroni level over the {} holds it, every member below fails it", points.len()),
            )
            .id(id)
            .timed(),
        );
    }

    // --- The family varies V_c and nothing else.
    let f = &a.family;
    let lits: Vec<usize> = m.sweep.iter().map(|s| s.lit).collect();
    claims.push(Claim::new(
        "The `spot` family varies V_c and nothing else: V_c spans at least 2.5 decades while the image's concentration G stays within ±10% of its median",
        Test::fact(f.spans && f.g_spread <= 0.10, 1),
        format!(
            "G per member {} (largest deviation from the median {:.1}%); lit points {}; reference V_c from {} to {}",
            a.members.iter().map(|x| num(x.g)).collect::<Vec<_>>().join(", "),
            100.0 * f.g_spread,
            lits.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(", "),
            a.members.first().map_or(String::new(), |x| x.vc_reference.show()),
            a.members.last().map_or(String::new(), |x| x.vc_reference.show()),
        ),
    ).id("family-varies-only-vc"));

    // --- ESS and efficiency tell the same story (both sum per-point
    // variances without weights, so the global metric).
    for (parts, what, id) in [
        (
            &a.ess_over_efficiency,
            "the method's estimate (V̂_c's variance at the reference's V_c)",
            "ess-agrees-with-efficiency",
        ),
        (
            &a.ess_over_efficiency_known,
            "the chain's average with V_c known",
            "ess-agrees-with-efficiency-vc-known",
        ),
    ] {
        let shown: Vec<String> = parts
            .at_95
            .iter()
            .zip(points)
            .map(|(e, pt)| format!("{} at V_c {}", e.show(), num(pt.vc.value)))
            .collect();
        claims.push(
            Claim::every_of(
                format!(
                    "The per-point batch-means ESS per second and the measured efficiency (global metric) tell the same story for {what}: at every V_c the ESS/s speed-up is within 2× of the efficiency speed-up"
                ),
                parts,
                |_, e| e.within(0.5, 2.0),
                format!(
                    "(ESS/s speed-up) / (efficiency speed-up), ESS from {} untimed re-runs per method: {}",
                    p.ess_runs,
                    shown.join("; ")
                ),
            )
            .id(id)
            .timed(),
        );
    }

    // --- The reference is not the floor.
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for (s, fl) in m.sweep.iter().chain([&m.two_slits, &m.open]).zip(&a.floors) {
        tests.push(fl.ratio.below(1.0 / 3.0));
        ev.push(format!(
            "{}: reference {} vs {} of {} (ratio {})",
            s.label(),
            fl.reference.show(),
            fl.smallest.show(),
            fl.smallest_of,
            fl.ratio.show()
        ));
    }
    claims.push(Claim::all(
        "Every reference is not the floor: its own per-point relative RMSE is at most a third of the smallest per-point error it is compared with (and it is taken out of every squared error)",
        tests,
        ev.join("; "),
    ).id("reference-not-the-floor"));

    // --- V_c.
    let theta_scene = m.theta_scene(p);
    let scenes = [theta_scene, &m.two_slits, &m.open];
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for (s, v) in scenes.iter().zip(&a.vc) {
        tests.push(v.ratio.within(0.95, 1.05));
        ev.push(format!(
            "{}: chains {} vs reference {} (ratio {})",
            s.label(),
            v.chains.show(),
            v.reference.show(),
            v.ratio.show()
        ));
    }
    claims.push(Claim::all(
        "The chains' V_c (their replicas' uniform samples, the start search left out) agrees with the reference's within 5% on the θ member, `two-slits` and `open`",
        tests,
        format!("{}; Clopper–Pearson for the chains' pooled counts, normal for the reference", ev.join("; ")),
    ).id("slide69-vc-agrees-with-reference"));

    theta_claims(run, a, &mut claims);

    // --- Agreement with uniform tracing, per surface region.
    for ((sc, parts), id) in scenes.iter().zip(&a.regions).zip([
        "agree-with-uniform-theta-member",
        "agree-with-uniform-two-slits",
        "agree-with-uniform-open",
    ]) {
        let text = sc
            .regions
            .iter()
            .zip(&parts.at_95)
            .map(|(name, d)| format!("{name} {}", d.show()))
            .collect::<Vec<_>>()
            .join("; ");
        claims.push(Claim::every_of(
            format!(
                "On {} adaptive MCMC and uniform photon tracing agree within 5% on every surface (mean radiance per region, V̂_c included)",
                sc.label()
            ),
            parts,
            |_, e| e.within(-0.05, 0.05),
            format!("(chain − uniform) / reference, Welch over {} regions: {text}", sc.regions.len()),
        ).id(id));
    }

    // --- two-slits: replica exchange, by the spread of the light-0 share
    // across runs (a chain that never leaves its island still mixes within
    // it, so batches inside one run cannot show this).
    let two = &m.two_slits;
    let sl = &a.slits;
    claims.push(Claim::every_of(
        "Without replica exchange the `two-slits` chains stay with the light they started from: the light-0 share varies across runs ≥ 3× more than with it, and with it the share is right within ±0.05",
        &sl.parts,
        |i, e| if i == 0 { e.above(3.0) } else { e.equals(0.0, 0.05) },
        format!(
            "SD of the share over runs: without {}, with {} (ratio {}, `interval::sd_ratio`); share with replica exchange − reference ({}) {}; light switches per run without: {}",
            num(sl.sd_without),
            num(sl.sd_with),
            sl.parts.at_95[0].show(),
            num(two.reference.share_light0),
            sl.parts.at_95[1].show(),
            two.get(NO_RE).stats.iter().map(|s| s.counts.light_switches.to_string()).collect::<Vec<_>>().join(", ")
        ),
    ).id("slide69-replica-exchange-two-slits"));

    // --- closed.
    let c = &m.closed;
    let one_line = !c.message.contains('\n');
    let counted = c
        .message
        .contains(&format!(" in {} uniform samples", c.bound));
    claims.push(
        Claim::new(
            "V_c = 0 is a clear error in bounded time, not an endless loop",
            Test::fact(c.bad_input && one_line && counted, 1),
            format!(
                "`closed` scene: {} uniform tries in {} s → \"{}\"",
                c.bound,
                num(c.seconds.0),
                c.message
            ),
        )
        .id("closed-vc-zero-is-an-error")
        .timed(),
    );
    claims
}

/// The θ study, on the per-point metric; the variants share their uniform
/// replica's samples (common random numbers), so run i of every variant
/// has the same V̂_c and the ratios are paired.
fn theta_claims(run: &RunOf<AdaptivePhoton>, a: &Analysis, claims: &mut Vec<Claim>) {
    let p = &run.params;
    let at = run.measurements.theta_scene(p).label();
    let t = &a.theta;
    for (acc, id) in t.acceptance.iter().zip([
        "slide69-acceptance-to-target",
        "slide69-acceptance-to-alt-target",
    ]) {
        let goal = acc.goal;
        claims.push(Claim::every_of(
            format!("On {at} the adaptation drives the acceptance rate to its target {goal}"),
            &acc.parts,
            |i, e| e.equals(goal, if i == 0 { 0.03 } else { 0.05 }),
            format!(
                "cumulative acceptance {}, over the last checkpoint interval {} (final θ {}); Student t over runs; claims ±0.03 and ±0.05",
                acc.parts.at_95[0].show(),
                acc.parts.at_95[1].show(),
                acc.final_theta.show()
            ),
        ).id(id));
    }
    let labels: Vec<String> = p.fixed_thetas.iter().map(|t| format!("θ = {t}")).collect();
    claims.push(
        Claim::any_of(
            format!(
                "On {at} the choice of a fixed θ matters: from θ = {} to {} the per-point efficiency varies by more than 2×",
                p.fixed_thetas.iter().cloned().fold(f64::INFINITY, f64::min),
                p.fixed_thetas.iter().cloned().fold(0.0, f64::max)
            ),
            &t.fixed_pairs,
            |i, e| e.outside(0.5, 2.0).unless(t.fixed_pairs_regime[i].clone()),
            format!(
                "largest / smallest efficiency {}; efficiencies 1/(MSE·s): {}; ratios paired over runs (common uniform replica)",
                num(t.fixed_spread),
                labels
                    .iter()
                    .zip(&t.fixed_efficiency)
                    .map(|(l, e)| format!("{l}: {}", e.show()))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        )
        .id("slide69-fixed-theta-matters")
        .timed(),
    );
    claims.push(
        Claim::every_of(
            format!("On {at} the adaptive θ needs no tuning: its per-point efficiency is within 1.25× of the best fixed θ's"),
            &t.adaptive_over_fixed,
            |i, e| e.above(0.8).unless(t.adaptive_over_fixed_regime[i].clone()),
            format!(
                "adaptive / each fixed θ, paired: {}; adaptive {}",
                labels
                    .iter()
                    .zip(&t.adaptive_over_fixed.at_95)
                    .map(|(l, e)| format!("{l}: {}", e.show()))
                    .collect::<Vec<_>>()
                    .join("; "),
                t.adaptive_efficiency.show()
            ),
        )
        .id("slide69-adaptive-theta-needs-no-tuning")
        .timed(),
    );
    let r = t.target_over_alt;
    claims.push(
        Claim::new(
            format!(
                "On {at} target acceptance {} is more efficient than {} (per-point metric)",
                p.target_acceptance, p.alt_target_acceptance
            ),
            r.above(1.0).unless(t.target_over_alt_regime.clone()),
            format!(
                "efficiency ratio target {} / target {}, paired over runs: {}",
                p.target_acceptance,
                p.alt_target_acceptance,
                r.show()
            ),
        )
        .id("slide69-target-beats-alt-target")
        .timed(),
    );
    let frac = t.contributing_ratio;
    claims.push(Claim::new(
        format!("On {at} most of uniform tracing's paths are wasted, the chain's are not: its fraction of contributing traced paths is ≥ 10× higher"),
        frac.above(10.0),
        format!(
            "ratio of mean fractions {} (chain {}, uniform {}; the chain's traced paths include its replica's uniform samples)",
            frac.show(),
            num(t.contributing.0),
            num(t.contributing.1)
        ),
    ).id("slide68-chain-paths-contribute"));
}
