//! Judge: the speed-up against V_c on the per-point metric (the paper's
//! claim), the family's set-up, the θ study with common random numbers,
//! replica exchange on `two-slits`, agreement on every scene, `closed`.

use metro::curve::{
    Runs, efficiency_ratio_at, off_regime, paired_efficiency_ratio, paired_efficiency_ratio_at,
    slope,
};
use metro::experiment::RunOf;
use metro::photon::metric::{GLOBAL, PER_POINT};
use metro::report::num;
use metro::stats::interval::{self, Estimate, Scale, bonferroni, difference_at, ratio_of_means};
use metro::verdict::{Claim, Status, Test};

use super::*;

/// One family member's speed-ups (adaptive over uniform, efficiency ratios
/// of the floor-corrected runs), per metric.
pub struct Point {
    pub vc: Estimate,
    pub speedup: Vec<Estimate>,
    pub known: Vec<Estimate>,
    /// Why a speed-up is no equal-time statement, if it is not.
    pub regime: Vec<Option<String>>,
    pub regime_known: Vec<Option<String>>,
}

pub fn sweep_points(run: &RunOf<AdaptivePhoton>) -> Vec<Point> {
    sweep_points_at(run, interval::LEVEL)
}

/// [`sweep_points`] with the speed-ups' intervals at another level.
pub fn sweep_points_at(run: &RunOf<AdaptivePhoton>, level: f64) -> Vec<Point> {
    run.measurements
        .sweep
        .iter()
        .map(|s| {
            let (mut speedup, mut known, mut regime, mut regime_known) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for k in 0..metric::NAMES.len() {
                let u = s.runs(UNIFORM, k, false);
                let a = s.runs(ADAPTIVE, k, false);
                let ak = s.runs(ADAPTIVE, k, true);
                speedup.push(efficiency_ratio_at(&a, &u, level));
                known.push(efficiency_ratio_at(&ak, &u, level));
                regime.push(off_regime(("adaptive", &a), ("uniform", &u)));
                regime_known.push(off_regime(("adaptive, V_c known", &ak), ("uniform", &u)));
            }
            Point {
                vc: s.vc_pooled(false),
                speedup,
                known,
                regime,
                regime_known,
            }
        })
        .collect()
}

/// The slope of ln(speed-up) against ln V_c over the family on metric `k`,
/// with a jackknife-t interval that leaves out each run of every method at
/// every member in turn.
pub fn speedup_slope(run: &RunOf<AdaptivePhoton>, k: usize, known: bool) -> Estimate {
    let pairs: Vec<(Runs, Runs, f64)> = run
        .measurements
        .sweep
        .iter()
        .map(|s| {
            (
                s.runs(ADAPTIVE, k, known),
                s.runs(UNIFORM, k, false),
                s.vc_pooled(false).value.ln(),
            )
        })
        .collect();
    let sizes: Vec<usize> = pairs
        .iter()
        .flat_map(|(a, u, _)| [a.len(), u.len()])
        .collect();
    interval::jackknife(&sizes, Scale::Linear, |ix| {
        let pts: Vec<(f64, f64)> = pairs
            .iter()
            .enumerate()
            .map(|(i, (a, u, x))| {
                (
                    *x,
                    a.ln_efficiency(ix[2 * i]) - u.ln_efficiency(ix[2 * i + 1]),
                )
            })
            .collect();
        slope(&pts)
    })
}

/// The distribution over lit points of the per-point speed-up, each
/// point's (MSE·t) of uniform over adaptive at the last checkpoint (mean
/// squared relative error over runs, the reference's own taken out, times
/// the mean run time): quartiles (q1, median, q3).
pub fn point_speedups(s: &SceneRuns, key: &str) -> (f64, f64, f64) {
    let (u, a) = (s.get(UNIFORM), s.get(key));
    let t = |m: &MethodRuns| metro::stats::mean(&m.final_seconds());
    let (tu, ta) = (t(u), t(a));
    let (Some(um), Some(am)) = (s.point_mse(u), s.point_mse(a)) else {
        return (f64::NAN, f64::NAN, f64::NAN);
    };
    let ratios: Vec<f64> = um
        .iter()
        .zip(&am)
        .filter(|(eu, ea)| **eu > 0.0 && **ea > 0.0)
        .map(|(eu, ea)| eu * tu / (ea * ta))
        .collect();
    let q = |x| metro::stats::rank::quantile(&ratios, x);
    (q(0.25), q(0.5), q(0.75))
}

/// Where the speed-up curve (log-log, in family order) first reaches
/// `target`: the V_c of the point estimate's crossing, and the V_c range
/// between the crossings of the interval's upper and lower edges.
pub fn crossing(
    points: &[Point],
    target: f64,
    f: impl Fn(&Point) -> Estimate,
) -> Option<(f64, f64, f64)> {
    let cross = |g: &dyn Fn(&Estimate) -> f64| -> Option<f64> {
        points.windows(2).find_map(|w| {
            let (y0, y1) = (g(&f(&w[0])), g(&f(&w[1])));
            let (x0, x1) = (w[0].vc.value.ln(), w[1].vc.value.ln());
            if y0 < target && y1 >= target && y0 > 0.0 && y1 > 0.0 {
                let s = (target.ln() - y0.ln()) / (y1.ln() - y0.ln());
                Some((x0 + s * (x1 - x0)).exp())
            } else if y0 >= target {
                Some(w[0].vc.value)
            } else {
                None
            }
        })
    };
    let mid = cross(&|e| e.value)?;
    let early = cross(&|e| e.hi).unwrap_or(mid);
    let late = cross(&|e| e.lo).unwrap_or(f64::NAN);
    Some((mid, early, late))
}

/// ESS/s speed-up over the (global-metric) efficiency speed-up at one
/// member, jackknife-t (log scale) at `level`.
fn ess_vs_efficiency(s: &SceneRuns, known: bool, level: f64) -> Estimate {
    let (a, u) = (s.get(ADAPTIVE), s.get(UNIFORM));
    let (ra, ru) = (a.ess_rate(known), u.ess_rate(false));
    let runs_a = s.runs(ADAPTIVE, GLOBAL, known);
    let runs_u = s.runs(UNIFORM, GLOBAL, false);
    interval::jackknife_at(
        &[ra.len(), ru.len(), runs_a.len(), runs_u.len()],
        Scale::Log,
        level,
        |ix| {
            let ess = interval::mean_of(&ra, ix[0]) / interval::mean_of(&ru, ix[1]);
            let eff = (runs_a.ln_efficiency(ix[2]) - runs_u.ln_efficiency(ix[3])).exp();
            ess / eff
        },
    )
}

/// The run's relative difference (chain − uniform)/reference of each
/// region's mean luminance, Welch at `level`.
fn region_tests(s: &SceneRuns, chain_key: &str, tol: f64, level: f64) -> (Vec<Test>, String) {
    let (c, u) = (s.get(chain_key), s.get(UNIFORM));
    let mut tests = Vec::new();
    let mut parts = Vec::new();
    for (k, name) in s.regions.iter().enumerate() {
        let r = s.reference.regions[k];
        let rel = |m: &MethodRuns| -> Vec<f64> {
            m.stats.iter().map(|x| x.regions[k] / r - 1.0).collect()
        };
        let d = difference_at(&rel(c), &rel(u), level);
        parts.push(format!("{name} {}", d.show()));
        tests.push(d.within(-tol, tol));
    }
    (tests, parts.join("; "))
}

/// The V_c of the chains' uniform samples over the reference's, both intervals.
fn vc_ratio(s: &SceneRuns) -> Estimate {
    let c = s.vc_pooled(true);
    let r = s.reference.vc_interval();
    c.over(r)
}

/// The reference's own per-point relative RMSE over the smallest per-point
/// error compared on the scene (last checkpoint, RMS over runs), both
/// intervals.
fn floor_ratio(s: &SceneRuns) -> (Estimate, String) {
    let mut smallest: Option<(Estimate, String)> = None;
    for m in &s.methods {
        let mut cands = vec![(m.of(PER_POINT), String::new())];
        if m.is_chain() {
            cands.push((m.known(PER_POINT), ", V_c known".into()));
        }
        for (runs, what) in cands {
            let e = runs.rms().last().expect("checkpoints").error;
            if smallest.as_ref().is_none_or(|(b, _)| e.value < b.value) {
                smallest = Some((e, format!("{}{what}", m.label)));
            }
        }
    }
    let (e, who) = smallest.expect("methods");
    let r = s.reference.noise(PER_POINT);
    (
        r.over(Estimate {
            lo: e.lo.max(1e-300),
            ..e
        }),
        format!(
            "{}: reference {} vs {} of {who}",
            s.label(),
            r.show(),
            e.show()
        ),
    )
}

pub fn judge(run: &RunOf<AdaptivePhoton>) -> Vec<Claim> {
    let (p, m) = (&run.params, &run.measurements);
    let mut claims = Vec::new();
    let target = p.speedup_target;
    let points = sweep_points(run);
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
    for (k, known, lead) in [
        (PER_POINT, false, ""),
        (
            PER_POINT,
            true,
            "Diagnostic (V_c known: the chain's average scaled by the exact V_c instead of V̂_c): ",
        ),
        (
            GLOBAL,
            false,
            "Secondary metric (global relative RMSE, which the bright spot decides): ",
        ),
    ] {
        let slope_e = speedup_slope(run, k, known);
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
            .timed(),
        );
    }
    for (known, lead) in [(false, ""), (true, "Diagnostic (V_c known): ")] {
        let f = move |pt: &Point| {
            if known {
                pt.known[PER_POINT]
            } else {
                pt.speedup[PER_POINT]
            }
        };
        let above = |level: f64| -> Vec<Test> {
            sweep_points_at(run, level)
                .iter()
                .map(|pt| {
                    let regime = if known {
                        &pt.regime_known[PER_POINT]
                    } else {
                        &pt.regime[PER_POINT]
                    };
                    f(pt).above(target).unless(regime.clone())
                })
                .collect()
        };
        let strict = above(bonferroni(points.len()));
        let at = strict.iter().position(|t| t.status == Status::Holds);
        let largest = points
            .iter()
            .map(f)
            .max_by(|a, b| a.value.total_cmp(&b.value));
        let where_ = match (at, crossing(&points, target, f)) {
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
            Claim::any(
                format!("{lead}the per-point speed-up reaches {target}× somewhere in the `spot` family (V_c from 1e-2 to 1e-5)"),
                above,
                format!("{where_}; some member above at the Bonferroni level over the {} holds it, every member below fails it", points.len()),
            )
            .timed(),
        );
    }

    // --- The family varies V_c and nothing else.
    let gs: Vec<f64> = m.sweep.iter().map(|s| s.reference.g).collect();
    let g_mid = metro::stats::median(&gs);
    let g_spread = gs
        .iter()
        .map(|g| (g / g_mid - 1.0).abs())
        .fold(0.0, f64::max);
    let lits: Vec<usize> = m.sweep.iter().map(|s| s.lit).collect();
    let (first, last) = (
        m.sweep.first().map(|s| s.reference.vc_interval()),
        m.sweep.last().map(|s| s.reference.vc_interval()),
    );
    let span = first
        .zip(last)
        .is_some_and(|(a, b)| b.hi / a.lo <= 1.0 / 300.0);
    claims.push(Claim::new(
        "The `spot` family varies V_c and nothing else: V_c spans at least 2.5 decades while the image's concentration G stays within ±10% of its median",
        Test::fact(span && g_spread <= 0.10, 1),
        format!(
            "G per member {} (largest deviation from the median {:.1}%); lit points {}; reference V_c from {} to {}",
            gs.iter().map(|&g| num(g)).collect::<Vec<_>>().join(", "),
            100.0 * g_spread,
            lits.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(", "),
            first.map_or(String::new(), |e| e.show()),
            last.map_or(String::new(), |e| e.show()),
        ),
    ));

    // --- ESS and efficiency tell the same story (both sum per-point
    // variances without weights, so the global metric).
    for (known, what) in [
        (
            false,
            "the method's estimate (V̂_c's variance at the reference's V_c)",
        ),
        (true, "the chain's average with V_c known"),
    ] {
        let tests_at = |level: f64| -> Vec<Test> {
            m.sweep
                .iter()
                .map(|s| ess_vs_efficiency(s, known, level).within(0.5, 2.0))
                .collect()
        };
        let shown: Vec<String> = m
            .sweep
            .iter()
            .zip(&points)
            .map(|(s, pt)| {
                format!(
                    "{} at V_c {}",
                    ess_vs_efficiency(s, known, interval::LEVEL).show(),
                    num(pt.vc.value)
                )
            })
            .collect();
        claims.push(
            Claim::every(
                format!(
                    "The per-point batch-means ESS per second and the measured efficiency (global metric) tell the same story for {what}: at every V_c the ESS/s speed-up is within 2× of the efficiency speed-up"
                ),
                tests_at,
                format!(
                    "(ESS/s speed-up) / (efficiency speed-up), ESS from {} untimed re-runs per method: {}",
                    p.ess_runs,
                    shown.join("; ")
                ),
            )
            .timed(),
        );
    }

    // --- The reference is not the floor.
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for s in m.sweep.iter().chain([&m.two_slits, &m.open]) {
        let (e, text) = floor_ratio(s);
        tests.push(e.below(1.0 / 3.0));
        ev.push(format!("{text} (ratio {})", e.show()));
    }
    claims.push(Claim::all(
        "Every reference is not the floor: its own per-point relative RMSE is at most a third of the smallest per-point error it is compared with (and it is taken out of every squared error)",
        tests,
        ev.join("; "),
    ));

    // --- V_c.
    let theta_scene = m.theta_scene(p);
    let mut tests = Vec::new();
    let mut ev = Vec::new();
    for s in [theta_scene, &m.two_slits, &m.open] {
        let r = vc_ratio(s);
        tests.push(r.within(0.95, 1.05));
        ev.push(format!(
            "{}: chains {} vs reference {} (ratio {})",
            s.label(),
            s.vc_pooled(true).show(),
            s.reference.vc_interval().show(),
            r.show()
        ));
    }
    claims.push(Claim::all(
        "The chains' V_c (their replicas' uniform samples, the start search left out) agrees with the reference's within 5% on the θ member, `two-slits` and `open`",
        tests,
        format!("{}; Clopper–Pearson for the chains' pooled counts, normal for the reference", ev.join("; ")),
    ));

    // --- The θ study, on the per-point metric; the variants share their
    // uniform replica's samples (common random numbers), so run i of every
    // variant has the same V̂_c and the ratios are paired.
    let s = theta_scene;
    let at = s.label();
    for (key, goal) in [
        (ADAPTIVE, p.target_acceptance),
        (ALT_TARGET, p.alt_target_acceptance),
    ] {
        let o = s.get(key);
        let cumulative = o.last_chain(|c| c.acceptance);
        let last = o.last_chain(|c| c.recent_acceptance);
        let theta = interval::mean(&o.last_chain(|c| Some(c.theta)));
        claims.push(Claim::every(
            format!("On {at} the adaptation drives the acceptance rate to its target {goal}"),
            |level| {
                vec![
                    interval::mean_at(&cumulative, level).equals(goal, 0.03),
                    interval::mean_at(&last, level).equals(goal, 0.05),
                ]
            },
            format!(
                "cumulative acceptance {}, over the last checkpoint interval {} (final θ {}); Student t over runs; claims ±0.03 and ±0.05",
                interval::mean(&cumulative).show(),
                interval::mean(&last).show(),
                theta.show()
            ),
        ));
    }
    let fixed: Vec<(String, Runs)> = p
        .fixed_thetas
        .iter()
        .map(|&t| (format!("θ = {t}"), s.runs(&fixed_key(t), PER_POINT, false)))
        .collect();
    let ada = s.runs(ADAPTIVE, PER_POINT, false);
    let alt = s.runs(ALT_TARGET, PER_POINT, false);
    let pairs: Vec<(usize, usize)> = (0..fixed.len())
        .flat_map(|i| (i + 1..fixed.len()).map(move |j| (i, j)))
        .collect();
    let effs: Vec<f64> = fixed.iter().map(|(_, r)| r.efficiency().value).collect();
    let spread = effs.iter().copied().fold(0.0, f64::max)
        / effs.iter().copied().fold(f64::INFINITY, f64::min);
    claims.push(
        Claim::any(
            format!(
                "On {at} the choice of a fixed θ matters: from θ = {} to {} the per-point efficiency varies by more than 2×",
                p.fixed_thetas.iter().cloned().fold(f64::INFINITY, f64::min),
                p.fixed_thetas.iter().cloned().fold(0.0, f64::max)
            ),
            |level| {
                pairs
                    .iter()
                    .map(|&(i, j)| {
                        paired_efficiency_ratio_at(&fixed[i].1, &fixed[j].1, level)
                            .outside(0.5, 2.0)
                            .unless(off_regime(("one θ", &fixed[i].1), ("another", &fixed[j].1)))
                    })
                    .collect()
            },
            format!(
                "largest / smallest efficiency {}; efficiencies 1/(MSE·s): {}; ratios paired over runs (common uniform replica)",
                num(spread),
                fixed
                    .iter()
                    .map(|(l, r)| format!("{l}: {}", r.efficiency().show()))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        )
        .timed(),
    );
    claims.push(
        Claim::every(
            format!("On {at} the adaptive θ needs no tuning: its per-point efficiency is within 1.25× of the best fixed θ's"),
            |level| {
                fixed
                    .iter()
                    .map(|(_, r)| {
                        paired_efficiency_ratio_at(&ada, r, level)
                            .above(0.8)
                            .unless(off_regime(("adaptive", &ada), ("fixed θ", r)))
                    })
                    .collect()
            },
            format!(
                "adaptive / each fixed θ, paired: {}; adaptive {}",
                fixed
                    .iter()
                    .map(|(l, r)| format!("{l}: {}", paired_efficiency_ratio(&ada, r).show()))
                    .collect::<Vec<_>>()
                    .join("; "),
                ada.efficiency().show()
            ),
        )
        .timed(),
    );
    let r = paired_efficiency_ratio(&ada, &alt);
    claims.push(
        Claim::new(
            format!(
                "On {at} target acceptance {} is more efficient than {} (per-point metric)",
                p.target_acceptance, p.alt_target_acceptance
            ),
            r.above(1.0)
                .unless(off_regime(("target", &ada), ("alternative target", &alt))),
            format!(
                "efficiency ratio target {} / target {}, paired over runs: {}",
                p.target_acceptance,
                p.alt_target_acceptance,
                r.show()
            ),
        )
        .timed(),
    );
    let fc = |o: &MethodRuns| {
        o.stats
            .iter()
            .map(|s| s.counts.fraction_contributing())
            .collect::<Vec<_>>()
    };
    let frac = ratio_of_means(&fc(s.get(ADAPTIVE)), &fc(s.get(UNIFORM)));
    claims.push(Claim::new(
        format!("On {at} most of uniform tracing's paths are wasted, the chain's are not: its fraction of contributing traced paths is ≥ 10× higher"),
        frac.above(10.0),
        format!(
            "ratio of mean fractions {} (chain {}, uniform {}; the chain's traced paths include its replica's uniform samples)",
            frac.show(),
            num(metro::stats::mean(&fc(s.get(ADAPTIVE)))),
            num(metro::stats::mean(&fc(s.get(UNIFORM))))
        ),
    ));

    // --- Agreement with uniform tracing, per surface region.
    for sc in [theta_scene, &m.two_slits, &m.open] {
        let (_, text) = region_tests(sc, ADAPTIVE, 0.05, interval::LEVEL);
        claims.push(Claim::every(
            format!(
                "On {} adaptive MCMC and uniform photon tracing agree within 5% on every surface (mean radiance per region, V̂_c included)",
                sc.label()
            ),
            |level| region_tests(sc, ADAPTIVE, 0.05, level).0,
            format!("(chain − uniform) / reference, Welch over {} regions: {text}", sc.regions.len()),
        ));
    }

    // --- two-slits: replica exchange, by the spread of the light-0 share
    // across runs (a chain that never leaves its island still mixes within
    // it, so batches inside one run cannot show this).
    let two = &m.two_slits;
    let share = two.reference.share_light0;
    let shares = |o: &MethodRuns| {
        o.stats
            .iter()
            .map(|s| s.counts.share_light0)
            .collect::<Vec<_>>()
    };
    let (re, nore) = (shares(two.get(ADAPTIVE)), shares(two.get(NO_RE)));
    let sd_ratio = |level: f64| interval::sd_ratio_at(&nore, &re, level);
    let dev_re: Vec<f64> = re.iter().map(|x| x - share).collect();
    claims.push(Claim::every(
        "Without replica exchange the `two-slits` chains stay with the light they started from: the light-0 share varies across runs ≥ 3× more than with it, and with it the share is right within ±0.05",
        |level| {
            vec![
                sd_ratio(level).above(3.0),
                interval::mean_at(&dev_re, level).equals(0.0, 0.05),
            ]
        },
        format!(
            "SD of the share over runs: without {}, with {} (ratio {}, `interval::sd_ratio`); share with replica exchange − reference ({}) {}; light switches per run without: {}",
            num(metro::stats::variance(&nore).sqrt()),
            num(metro::stats::variance(&re).sqrt()),
            sd_ratio(interval::LEVEL).show(),
            num(share),
            interval::mean(&dev_re).show(),
            two.get(NO_RE).stats.iter().map(|s| s.counts.light_switches.to_string()).collect::<Vec<_>>().join(", ")
        ),
    ));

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
        .timed(),
    );
    claims
}
