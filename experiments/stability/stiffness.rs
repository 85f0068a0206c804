//! Stiffness: a Gaussian peak of width σ = 1e-6 and 1e-9 on [0, 1]. A walk of
//! fixed width 0.1 is accepted ~σ√(2π)/0.1 of the time and gets stuck; an
//! exponential step (slide 44) proposes every scale and does not. The
//! collapse is detected from the chains (acceptance, effective sample size),
//! not from knowing the answer.

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::experiment::Ctx;
use metro::mutations::Step1D;
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num};
use metro::stats::{Histogram, interval, mean, reference_masses};

use super::chains::{Case, Interval01, Outcome};
use super::{Check, Params, Row, sci};

/// One peak width with one mutation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    pub sigma: f64,
    /// "walk" or "exp".
    pub mutation: String,
    pub outcome: Outcome,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Every width of the sweep and of the table, widest first.
    pub peaks: Vec<Peak>,
}

/// What the sweep over peak widths draws of one peak and mutation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakSummary {
    pub sigma: f64,
    pub mutation: String,
    pub pooled_acceptance: f64,
    /// Mean over runs.
    pub ess_per_step: f64,
}

/// Every peak of the sweep, in measured order.
pub fn summaries(m: &Measured) -> Vec<PeakSummary> {
    m.peaks
        .iter()
        .map(|pk| PeakSummary {
            sigma: pk.sigma,
            mutation: pk.mutation.clone(),
            pooled_acceptance: pk.outcome.pooled_acceptance(),
            ess_per_step: mean(&pk.outcome.ess_per_step),
        })
        .collect()
}

fn widths(p: &Params) -> Vec<f64> {
    let mut w: Vec<f64> = p.sweep_widths.clone();
    w.extend(&p.stiff_widths);
    w.sort_by(|a, b| b.total_cmp(a));
    w.dedup();
    w
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let c0 = p.peak_centre;
    let (walk, exp) = (
        Step1D::walk(p.walk_width)?,
        Step1D::exp(p.exp_rmin, p.exp_rmax)?,
    );
    let mut peaks = Vec::new();
    for sigma in widths(p) {
        let peak = move |x: f64| (-0.5 * ((x - c0) / sigma).powi(2)).exp();
        let window = (c0 - 5.0 * sigma, c0 + 5.0 * sigma);
        let edges = Histogram::new(window.0, window.1, p.peak_bins).edges();
        let reference = reference_masses(peak, &edges);
        let case = Case {
            window,
            reference: &reference,
            domain: (0.0, 1.0),
            split: 0.5,
            steps: p.mutations,
            runs: p.stiff_runs,
        };
        for (name, m) in [("walk", walk), ("exp", exp)] {
            let seed = ctx.seed_for(&format!("stiff {sigma} {name}"));
            let (outcome, _) = case.run(&Interval01(peak), &m, |_, _| c0, seed)?;
            peaks.push(Peak {
                sigma,
                mutation: name.into(),
                outcome,
            });
        }
    }
    Ok(Measured { peaks })
}

pub fn rows(p: &Params, m: &Measured) -> Vec<Row> {
    let mut rows = Vec::new();
    for &sigma in &p.stiff_widths {
        for pk in m.peaks.iter().filter(|pk| pk.sigma == sigma) {
            let o = &pk.outcome;
            let acc = interval::mean(&o.acceptance_rates());
            let ess = interval::mean(&o.ess_per_step);
            let l1 = interval::mean(&o.l1);
            let measured = format!(
                "acceptance {}, ESS/mutation {}, L1 {}",
                sci(acc.value),
                sci(ess.value),
                num(l1.value)
            );
            rows.push(if pk.mutation == "walk" {
                Row {
                    group: "stiffness",
                    case: format!("peak σ = {}, walk of width {}", sci(sigma), p.walk_width),
                    expected: format!(
                        "acceptance collapses: the mean acceptance over runs is below {}, and the chain is flagged stuck",
                        sci(p.stuck_acceptance)
                    ),
                    measured,
                    checks: vec![Check::below(acc, p.stuck_acceptance)],
                }
            } else {
                Row {
                    group: "stiffness",
                    case: format!(
                        "peak σ = {}, exponential step r ∈ [{}, {}]",
                        sci(sigma),
                        sci(p.exp_rmin),
                        sci(p.exp_rmax)
                    ),
                    expected: format!(
                        "not stuck: acceptance above {} and ESS/mutation above {}; L1 over ±5σ below {}",
                        sci(p.stuck_acceptance),
                        sci(p.stuck_ess_per_step),
                        p.l1_limit
                    ),
                    measured,
                    checks: vec![
                        Check::above(acc, p.stuck_acceptance),
                        Check::above(ess, p.stuck_ess_per_step),
                        Check::below(l1, p.l1_limit),
                    ],
                }
            });
        }
    }
    rows
}

/// Acceptance and ESS against the peak width, and the histograms of the
/// narrowest tabulated width.
pub fn draw(p: &Params, m: &Measured, sweep: &[PeakSummary], report: &mut Report) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let proposals = (p.stiff_runs as u64 * p.mutations) as f64;
    let series = |name: &str, f: &dyn Fn(&PeakSummary) -> f64| -> Vec<(f64, f64)> {
        sweep
            .iter()
            .filter(|pk| pk.mutation == name)
            .map(|pk| (pk.sigma, f(pk)))
            .collect()
    };
    // A rate of 0 is drawn at half a proposal, so the log axis shows it.
    let acc = |o: &PeakSummary| {
        let a = o.pooled_acceptance;
        if a > 0.0 { a } else { 0.5 / proposals }
    };
    let ess = |o: &PeakSummary| o.ess_per_step;
    let fig_acc = LineChart::new(
        "Stiff peak: acceptance collapses for a fixed-width walk",
        "peak width σ (Gaussian on [0, 1])",
        "acceptance rate",
    )
    .log_log()
    .line(
        Line::new(
            format!(
                "walk, width {} (0 accepted drawn at 0.5/proposals)",
                p.walk_width
            ),
            series("walk", &acc),
        )
        .markers(),
    )
    .line(
        Line::new(
            format!(
                "exponential step, r ∈ [{}, {}]",
                sci(p.exp_rmin),
                sci(p.exp_rmax)
            ),
            series("exp", &acc),
        )
        .markers(),
    )
    .hline(p.stuck_acceptance, "stuck below this acceptance")
    .legend_at(Corner::LowerRight)
    .save(&dir, "stiff_acceptance")?;
    let fig_ess = LineChart::new(
        "Stiff peak: effective samples per mutation",
        "peak width σ (Gaussian on [0, 1])",
        "ESS per mutation (a chain that never moves: 1/mutations)",
    )
    .log_log()
    .line(
        Line::new(
            format!("walk, width {}", p.walk_width),
            series("walk", &ess),
        )
        .markers(),
    )
    .line(Line::new("exponential step", series("exp", &ess)).markers())
    .hline(p.stuck_ess_per_step, "stuck below this ESS")
    .legend_at(Corner::LowerRight)
    .save(&dir, "stiff_ess")?;
    for name in ["walk", "exp"] {
        report.series(
            &format!("acceptance_vs_width:{name}"),
            &series(name, &|o: &PeakSummary| o.pooled_acceptance),
        );
        report.series(&format!("ess_vs_width:{name}"), &series(name, &ess));
    }

    let sigma = p.stiff_widths[0];
    let c0 = p.peak_centre;
    let panels: Vec<HistPanel> = m
        .peaks
        .iter()
        .filter(|pk| pk.sigma == sigma)
        .map(|pk| {
            let o = &pk.outcome;
            let edges: Vec<f64> = (0..=p.peak_bins)
                .map(|k| -5.0 + 10.0 * k as f64 / p.peak_bins as f64)
                .collect();
            let dz = edges[1] - edges[0];
            let a = o.pooled_acceptance();
            HistPanel {
                title: format!(
                    "{}: acceptance {}, {}",
                    pk.mutation,
                    sci(a),
                    if a < p.stuck_acceptance {
                        "flagged stuck"
                    } else {
                        "not stuck"
                    }
                ),
                density: o.masses.iter().map(|m| m / dz).collect(),
                edges,
                reference: (0..=200)
                    .map(|i| -5.0 + 10.0 * i as f64 / 200.0)
                    .map(|z| {
                        (
                            z,
                            (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt(),
                        )
                    })
                    .collect(),
                reference_name: "exact: standard normal".into(),
            }
        })
        .collect();
    let fig_hist = save_histograms(
        &dir,
        "stiff_histograms",
        &format!(
            "Peak σ = {}: histograms in z = (x − {c0})/σ after {} mutations × {} runs",
            sci(sigma),
            sci(p.mutations as f64),
            p.stiff_runs
        ),
        &panels,
        2,
    )?;
    report.heading("Stiff peaks");
    report.text(&format!(
        "A Gaussian peak exp(−½((x − {c0})/σ)²) on [0, 1], every chain started at its centre, \
         {} runs of {} mutations per width and mutation.",
        p.stiff_runs,
        sci(p.mutations as f64)
    ));
    report.figures_side_by_side(&[
        (fig_acc, "acceptance against peak width".into()),
        (
            fig_ess,
            "effective samples per mutation against peak width".into(),
        ),
    ]);
    report.figure(
        &fig_hist,
        "histograms of the stuck walk and the exponential step",
    );
    Ok(())
}
