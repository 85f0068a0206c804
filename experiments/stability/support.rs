//! Support: mass within 1e-12 of the boundary, a discontinuous target, a
//! start where f = 0, and a zero gap that a narrow walk cannot cross (found
//! by chains started on either side disagreeing, R̂).

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::Ctx;
use metro::mutations::{Mixture, Step1D};
use metro::plot::{Line, LineChart};
use metro::report::{Report, num};
use metro::rng::{Generator, uniform};
use metro::stats::{Histogram, interval, mean};
use metro::targets::f1;

use super::chains::{Case, Interval01, Outcome};
use super::{Check, Params, Row, f1_bins, sci, slide_mix};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// f = e^(−x/λ) with the exponential step down to `boundary_rmin`.
    pub boundary: Outcome,
    /// f = 1 on [0, 0.5), `step_height` on [0.5, 1].
    pub step: Outcome,
    /// f1 started at its zero x0 = 0.5.
    pub zero_start: Outcome,
    /// The gap target with the walk alone, then with uniform restarts.
    pub gap: Vec<(String, Outcome)>,
}

/// The walk alone, or mixed with uniform restarts of probability `p`.
fn mix_or_walk(walk: Step1D, p: Option<f64>) -> Mixture<Step1D> {
    let parts = match p {
        None => vec![(1.0, walk)],
        Some(p) => vec![(p, super::unit_uniform()), (1.0 - p, walk)],
    };
    Mixture::new(parts).expect("valid probabilities")
}

fn step_masses(p: &Params) -> Vec<f64> {
    let h = p.step_height;
    let mass = |a: f64, b: f64| (b.min(0.5) - a.min(0.5)) + h * (b.max(0.5) - a.max(0.5));
    Histogram::new(0.0, 1.0, p.bins)
        .edges()
        .windows(2)
        .map(|e| mass(e[0], e[1]) / mass(0.0, 1.0))
        .collect()
}

fn gap_masses(p: &Params) -> Vec<f64> {
    let [ga, gb] = p.gap;
    let inside = |a: f64, b: f64| (b.min(ga) - a.min(ga)) + (b.max(gb) - a.max(gb));
    Histogram::new(0.0, 1.0, p.bins)
        .edges()
        .windows(2)
        .map(|e| inside(e[0], e[1]) / inside(0.0, 1.0))
        .collect()
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let exact_f1 = f1_bins(p.bins);
    let unit = super::scale::unit(p, &exact_f1);
    let anywhere = |_: usize, rng: &mut Generator| uniform(rng);
    let sym = slide_mix(p, Step1D::walk(p.walk_width)?);

    // Mass within ~1e-11 of the boundary: f = e^(−x/λ).
    let lambda = p.boundary_length;
    let window = (0.0, 10.0 * lambda);
    let edges = Histogram::new(window.0, window.1, p.peak_bins).edges();
    let decay: Vec<f64> = edges
        .windows(2)
        .map(|e| (-e[0] / lambda).exp() - (-e[1] / lambda).exp())
        .collect();
    let total: f64 = decay.iter().sum();
    let decay: Vec<f64> = decay.iter().map(|m| m / total).collect();
    let (boundary, _) = Case {
        window,
        reference: &decay,
        ..unit
    }
    .run(
        &Interval01(move |x: f64| (-x / lambda).exp()),
        &slide_mix(p, Step1D::exp(p.boundary_rmin, p.exp_rmax)?),
        |_, _| 0.0,
        ctx.seed_for("boundary"),
    )?;

    let h = p.step_height;
    let exact_step = step_masses(p);
    let (step, _) = Case {
        reference: &exact_step,
        ..unit
    }
    .run(
        &Interval01(move |x: f64| if x < 0.5 { 1.0 } else { h }),
        &sym,
        anywhere,
        ctx.seed_for("step"),
    )?;

    let (zero_start, _) = unit.run(
        &Interval01(f1),
        &sym,
        |_, _| 0.5,
        ctx.seed_for("zero start"),
    )?;

    // A zero gap wider than the walk: chains started on both sides.
    let [ga, gb] = p.gap;
    let exact_gap = gap_masses(p);
    let gap_case = Case {
        reference: &exact_gap,
        split: 0.5 * (ga + gb),
        ..unit
    };
    let apart = move |k: usize, rng: &mut Generator| {
        if k.is_multiple_of(2) {
            ga * uniform(rng)
        } else {
            gb + (1.0 - gb) * uniform(rng)
        }
    };
    let walk = Step1D::walk(p.walk_width)?;
    let mut gap = Vec::new();
    for (label, m) in [
        (
            format!("walk of width {} only", p.walk_width),
            mix_or_walk(walk, None),
        ),
        (
            format!("walk + {} uniform restarts", p.mix_uniform),
            mix_or_walk(walk, Some(p.mix_uniform)),
        ),
    ] {
        let gapped = move |x: f64| if x <= ga || x >= gb { 1.0 } else { 0.0 };
        let (o, _) = gap_case.run(&Interval01(gapped), &m, apart, ctx.seed_for("gap"))?;
        gap.push((label, o));
    }
    Ok(Measured {
        boundary,
        step,
        zero_start,
        gap,
    })
}

pub fn rows(p: &Params, m: &Measured, uniform_start: &Outcome) -> Vec<Row> {
    let mut rows = Vec::new();
    let tol = p.equal_tolerance;
    let o = &m.boundary;
    let l1 = interval::mean(&o.l1);
    rows.push(Row {
        group: "support",
        case: format!("f = e^(−x/λ), λ = {} (mass at the boundary 0)", sci(p.boundary_length)),
        expected: format!(
            "L1 over [0, 10λ] below {}; no state and no weight below 0; no NaN",
            p.l1_limit
        ),
        measured: format!(
            "L1 {}; states outside [0, 1]: {}; weight recorded outside: {}; NaN/inf {}; acceptance {}",
            l1.show(),
            o.states_outside,
            num(o.weight_outside),
            o.nonfinite,
            num(o.pooled_acceptance())
        ),
        checks: vec![
            Check::below(l1, p.l1_limit),
            Check::fact(
                o.states_outside == 0 && o.weight_outside == 0.0 && o.nonfinite == 0,
                p.runs,
            ),
        ],
    });

    let h = p.step_height;
    let o = &m.step;
    let left = interval::mean(&o.left);
    let left_exact = 1.0 / (1.0 + h);
    let l1 = interval::mean(&o.l1);
    rows.push(Row {
        group: "support",
        case: format!("discontinuous: f = 1 on [0, 0.5), {h} on [0.5, 1]"),
        expected: format!(
            "mass left of 0.5 = 1/(1 + {h}) = {}, to within ±{}%; L1 below {}; no NaN",
            num(left_exact),
            num(100.0 * tol),
            p.l1_limit
        ),
        measured: format!(
            "mass left {}; L1 {}; NaN/inf {}",
            left.show(),
            l1.show(),
            o.nonfinite
        ),
        checks: vec![
            Check::equals(left, left_exact, tol * left_exact),
            Check::below(l1, p.l1_limit),
            Check::fact(o.nonfinite == 0, p.runs),
        ],
    });

    let o = &m.zero_start;
    let first_weight = o
        .first_weights
        .iter()
        .map(|w| w.unwrap_or(f64::NAN))
        .fold(0.0f64, f64::max);
    let l0 = mean(&uniform_start.l1);
    let d = interval::difference(&o.l1, &uniform_start.l1);
    rows.push(Row {
        group: "support",
        case: "f(x0) = 0: f1 started at x0 = 0.5".into(),
        expected: format!(
            "the first move is accepted (a = 1) and x0 gets weight 0; L1 as from a uniform start: the difference within ±{}% of {}",
            num(100.0 * tol),
            num(l0)
        ),
        measured: format!(
            "first move accepted in {}/{} runs; largest weight at x0 {}; L1 {} (uniform start {}); difference {}",
            o.first_accepted,
            p.runs,
            num(first_weight),
            num(mean(&o.l1)),
            num(l0),
            d.show()
        ),
        checks: vec![
            Check::fact(o.first_accepted == p.runs as u64 && first_weight == 0.0, p.runs),
            Check::equals(d, 0.0, tol * l0),
        ],
    });

    let [ga, gb] = p.gap;
    let left_gap = ga / (ga + 1.0 - gb);
    for (label, o) in &m.gap {
        let restarts = label.contains("restarts");
        let left = interval::mean(&o.left);
        let crossings: u64 = o.crossings.iter().sum();
        let flagged = o.rhat.is_nan() || o.rhat > p.rhat_limit;
        let (expected, checks) = if restarts {
            (
                format!(
                    "ergodic: R̂ <= {}, mass left of the gap {} to within ±{}%",
                    p.rhat_limit,
                    num(left_gap),
                    num(100.0 * tol)
                ),
                vec![
                    Check::fact(!flagged, p.runs),
                    Check::equals(left, left_gap, tol * left_gap),
                ],
            )
        } else {
            (
                format!(
                    "not ergodic, and detected: R̂ > {} for chains started on either side",
                    p.rhat_limit
                ),
                vec![Check::fact(flagged, p.runs)],
            )
        };
        rows.push(Row {
            group: "support",
            case: format!("zero gap ({ga}, {gb}), {label}"),
            expected,
            measured: format!(
                "R̂ {}; crossings of the gap {crossings} in {} runs; mass left {} → {}",
                num(o.rhat),
                p.runs,
                left.show(),
                if flagged {
                    "detected: the chains do not mix"
                } else {
                    "mixing"
                }
            ),
            checks,
        });
    }
    rows
}

/// Traces of two chains started on either side of the gap.
pub fn draw(p: &Params, m: &Measured, report: &mut Report) -> Result<()> {
    let [ga, gb] = p.gap;
    let mut figs = Vec::new();
    for (i, (label, o)) in m.gap.iter().enumerate() {
        let mut chart = LineChart::new(
            format!("Zero gap ({ga}, {gb}): {label}"),
            "mutation",
            "x of the chain",
        );
        for (k, (trace, stride)) in o.traces.iter().enumerate() {
            let pts: Vec<(f64, f64)> = trace
                .iter()
                .enumerate()
                .map(|(j, &x)| ((j as u64 * stride) as f64, x))
                .collect();
            let side = if k % 2 == 0 { "left" } else { "right" };
            chart = chart.line(Line::new(format!("chain started {side} of the gap"), pts));
        }
        figs.push((
            chart.save(report.dir(), &format!("gap_traces_{i}"))?,
            label.clone(),
        ));
    }
    report.heading("Zero gap");
    report.figures_side_by_side(&figs);
    Ok(())
}
