//! Long chains: 1e9 expected-values steps whose histogram still sums to the
//! number of steps, with an L1 error that keeps falling. A plain f64 sum per
//! bin beside it shows what the blocked, compensated sums prevent.

use serde::{Deserialize, Serialize};

use metro::curve::{checkpoints, slope};
use metro::engine::{Chain, Recorder};
use metro::error::Result;
use metro::experiment::Ctx;
use metro::mutations::Step1D;
use metro::plot::{Line, LineChart};
use metro::report::{Report, num};
use metro::rng::uniform;
use metro::stats::{Histogram, l1_error};
use metro::targets::f1;

use super::chains::Interval01;
use super::{Check, Params, Row, f1_bins, sci, slide_mix};

/// The same bins as the histogram, each a plain f64 running sum: the naive
/// accumulation its blocked, compensated sums are compared with. (A running
/// sum of all weights would not show it: each step's pair 1 − a, a adds up to
/// exactly 1, so a single total stays an exact integer.)
struct PlainBins {
    scale: f64,
    sums: Vec<f64>,
}

impl Recorder<f64> for PlainBins {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        let k = ((*x * self.scale) as usize).min(self.sums.len() - 1);
        if (0.0..=1.0).contains(x) {
            self.sums[k] += w;
        }
    }
}

/// The chain at one checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub steps: u64,
    pub l1: f64,
    /// Total recorded weight, blocked and compensated.
    pub total: f64,
    /// The same total from plain f64 sums per bin.
    pub naive: f64,
    pub records: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// At every decade and half-decade of `long_mutations`.
    pub points: Vec<Point>,
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let exact = f1_bins(p.bins);
    let target = Interval01(f1);
    let mut rng = metro::rng::stream(ctx.seed_for("long"), 0);
    let x0 = uniform(&mut rng);
    let mut rec = (
        Histogram::new(0.0, 1.0, p.bins),
        PlainBins {
            scale: p.bins as f64,
            sums: vec![0.0; p.bins],
        },
    );
    let mut chain = Chain::new(&target, slide_mix(p, Step1D::walk(p.walk_width)?), x0, rng)?;
    let mut points = Vec::new();
    for m in checkpoints(1000, p.long_mutations, 2) {
        chain.run(m - chain.steps, &mut rec)?;
        let h = &rec.0;
        points.push(Point {
            steps: chain.steps,
            l1: l1_error(&h.masses(), &exact),
            total: h.total_weight() + h.outside(),
            naive: metro::stats::sum(&rec.1.sums),
            records: h.records(),
        });
    }
    Ok(Measured { points })
}

fn is_power_of_ten(n: u64) -> bool {
    let mut n = n;
    while n >= 10 && n.is_multiple_of(10) {
        n /= 10;
    }
    n == 1
}

pub fn rows(p: &Params, m: &Measured) -> Vec<Row> {
    let last = *m.points.last().expect("checkpoints");
    let drift = (last.total - last.steps as f64).abs() / last.steps as f64;
    let naive = (last.naive - last.steps as f64).abs() / last.steps as f64;
    let decades: Vec<&Point> = m
        .points
        .iter()
        .filter(|q| q.steps >= 10_000 && is_power_of_ten(q.steps))
        .collect();
    let falling = decades.windows(2).all(|w| w[1].l1 < w[0].l1);
    let s = slope(
        &decades
            .iter()
            .map(|q| ((q.steps as f64).ln(), q.l1.ln()))
            .collect::<Vec<_>>(),
    );
    vec![
        Row {
            group: "long chain",
            case: format!("{} steps of the slide's mix on f1", sci(last.steps as f64)),
            expected: format!(
                "histogram total = steps to rounding (relative error < {}); 2 weights recorded per step",
                sci(p.long_drift_limit)
            ),
            measured: format!(
                "relative error {} (plain f64 sums per bin: {}); {} weights recorded = 2 × {}",
                sci(drift),
                sci(naive),
                last.records,
                last.steps
            ),
            checks: vec![Check::fact(
                drift < p.long_drift_limit && last.records == 2 * last.steps,
                1,
            )],
        },
        Row {
            group: "long chain",
            case: "L1 error along the long chain".into(),
            expected: "keeps falling: lower at every decade from 1e4 steps to the end".into(),
            measured: format!(
                "L1 {} (log-log slope {}, 1/√N is −0.5)",
                decades
                    .iter()
                    .map(|q| format!("{}: {}", sci(q.steps as f64), num(q.l1)))
                    .collect::<Vec<_>>()
                    .join(", "),
                num(s)
            ),
            checks: vec![Check::fact(falling && decades.len() >= 2, 1)],
        },
    ]
}

pub fn draw(p: &Params, m: &Measured, report: &mut Report) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let last = *m.points.last().expect("checkpoints");
    let l1: Vec<(f64, f64)> = m.points.iter().map(|q| (q.steps as f64, q.l1)).collect();
    let (n0, e0) = l1[0];
    let ideal: Vec<(f64, f64)> = m
        .points
        .iter()
        .map(|q| (q.steps as f64, e0 * (n0 / q.steps as f64).sqrt()))
        .collect();
    let fig_long = LineChart::new(
        format!(
            "One chain of {} steps: L1 error of the f1 histogram",
            sci(last.steps as f64)
        ),
        "mutations",
        format!("L1 error, {} bins", p.bins),
    )
    .log_log()
    .line(Line::new("expected-values histogram", l1.clone()).markers())
    .line(Line::new("∝ 1/√N", ideal).dashed())
    .save(&dir, "long_chain_l1")?;
    // An exact total is drawn at 1e-18, where the log axis can show it.
    let rel = |v: f64, n: u64| ((v - n as f64).abs() / n as f64).max(1e-18);
    let fig_drift = LineChart::new(
        "Total recorded weight against the number of steps",
        "mutations",
        "|Σw − steps| / steps (0 drawn at 1e-18)",
    )
    .log_log()
    .line(
        Line::new(
            "Histogram (blocked, compensated sums)",
            m.points
                .iter()
                .map(|q| (q.steps as f64, rel(q.total, q.steps)))
                .collect(),
        )
        .markers(),
    )
    .line(
        Line::new(
            "plain f64 sum per bin",
            m.points
                .iter()
                .map(|q| (q.steps as f64, rel(q.naive, q.steps)))
                .collect(),
        )
        .dashed()
        .markers(),
    )
    .hline(p.long_drift_limit, "limit")
    .save(&dir, "long_chain_total")?;
    report.series("long_chain_l1_vs_mutations", &l1);
    report.heading("Long chain");
    report.figures_side_by_side(&[
        (fig_long, "L1 error along one long chain".into()),
        (fig_drift, "accumulated weight against steps".into()),
    ]);
    Ok(())
}
