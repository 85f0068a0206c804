//! Slides 23–28 (and 22): sampling f1(x) = (x − 0.5)² on [0, 1] with mutate1
//! (an entirely new x), mutate2 (x + 0.1(ξ − 0.5)) and their 10%/90% mix.
//!
//! The slides show three histograms after 10,000 mutations. Here each one is
//! also measured: the L1 error of the histogram against the exact
//! probabilities 12(x − 0.5)² per bin, averaged over many independent runs,
//! against mutations and against run time; the acceptance rate of each
//! mutation; the effective sample size per second; and a sweep of the mix
//! ratio, to test slide 22's "relative frequency of them not so important".

use serde::{Deserialize, Serialize};

use metro::error::{Result, ensure, ensure_in, ensure_probabilities};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::mutations::{Mix2, Uniform, Walk};
use metro::oned::{Interval, L1Outcome, L1Study, Start, ess_per_step};
use metro::plot::{HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num};
use metro::stats::{Histogram, checkpoints, l1_error, mean_ci95};
use metro::targets::{f1, f1_mass, f1_pdf};

pub struct MutateMix;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Mutations of each histogram panel (slide 27: 10,000).
    pub panel_mutations: u64,
    /// Bins of the histogram panels.
    pub panel_bins: usize,
    /// Probability of mutate1 in the mix (slide 27: 0.1).
    pub mix_uniform: f64,
    /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
    pub walk_width: f64,
    /// Independent runs averaged in each error curve.
    pub runs: usize,
    /// Mutations of each run of the error curves.
    pub mutations: u64,
    /// Bins of the histogram whose L1 error is measured.
    pub error_bins: usize,
    /// Probabilities of mutate1 in the mix-ratio sweep (slide 22).
    pub sweep: Vec<f64>,
    /// Independent runs per sweep point.
    pub sweep_runs: usize,
    /// Mutations of each chain whose autocorrelation gives the ESS.
    pub ess_mutations: u64,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        ensure(self.panel_mutations >= 1, || {
            "panel_mutations must be >= 1".into()
        })?;
        ensure_in("panel_bins", self.panel_bins, 1, 10_000)?;
        ensure((0.0..=1.0).contains(&self.mix_uniform), || {
            format!(
                "mix_uniform must be a probability in [0, 1], got {}",
                self.mix_uniform
            )
        })?;
        ensure(self.walk_width > 0.0 && self.walk_width.is_finite(), || {
            format!("walk_width must be > 0 and finite, got {}", self.walk_width)
        })?;
        ensure(self.runs >= 2, || {
            format!("runs must be >= 2, got {}", self.runs)
        })?;
        ensure(self.sweep_runs >= 2, || {
            format!("sweep_runs must be >= 2, got {}", self.sweep_runs)
        })?;
        ensure(self.mutations >= self.panel_mutations.max(100), || {
            format!(
                "mutations must be >= max(panel_mutations, 100) = {}, got {}",
                self.panel_mutations.max(100),
                self.mutations
            )
        })?;
        ensure_in("error_bins", self.error_bins, 1, 10_000)?;
        ensure(!self.sweep.is_empty(), || {
            "sweep must list at least one probability".into()
        })?;
        ensure_probabilities("sweep", &self.sweep)?;
        ensure(self.ess_mutations >= 1000, || {
            format!("ess_mutations must be >= 1000, got {}", self.ess_mutations)
        })
    }
}

/// mutate1 with probability `p`, mutate2 otherwise, composed statically so
/// the chain runs at the engine's full speed.
pub fn strategy(p_uniform: f64, walk_width: f64) -> Mix2<Uniform, Walk> {
    Mix2::new(
        p_uniform,
        Uniform::new(0.0, 1.0),
        Walk { width: walk_width },
    )
}

impl Experiment for MutateMix {
    const NAME: &'static str = "mutate-mix";
    const SLIDES: &'static str = "22–28";
    const SUMMARY: &'static str = "f1(x) = (x−0.5)² with mutate1, mutate2 and their 10%/90% mix: histograms, L1 error vs time, acceptance, ESS, mix-ratio sweep";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            panel_mutations: 10_000,
            panel_bins: 50,
            mix_uniform: 0.1,
            walk_width: 0.1,
            runs: if quick { 24 } else { 100 },
            mutations: if quick { 100_000 } else { 10_000_000 },
            error_bins: 100,
            sweep: vec![0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 0.9, 1.0],
            sweep_runs: if quick { 16 } else { 32 },
            ess_mutations: if quick { 100_000 } else { 1_000_000 },
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: f1,
        };
        let start = Start::Uniform { lo: 0.0, hi: 1.0 };
        let strategies = [
            ("mutate1 only", strategy(1.0, p.walk_width)),
            ("mix", strategy(p.mix_uniform, p.walk_width)),
            ("mutate2 only", strategy(0.0, p.walk_width)),
        ];
        let mix_label = format!(
            "{:.0}% mutate1 / {:.0}% mutate2",
            100.0 * p.mix_uniform,
            100.0 * (1.0 - p.mix_uniform)
        );
        let label = |name: &str| {
            if name == "mix" {
                mix_label.clone()
            } else {
                name.to_string()
            }
        };
        let bar = ctx.progress(3 + 3 + p.sweep.len() as u64, Self::NAME);

        // --- The slides' three panels: one run of 10,000 mutations each.
        let mut panels = Vec::new();
        for (name, m) in &strategies {
            let mut rng = metro::rng::stream(ctx.seed_for(&format!("panel {name}")), 0);
            let x0 = start.draw(&mut rng);
            let mut hist = Histogram::new(0.0, 1.0, p.panel_bins);
            let mut chain = metro::engine::Chain::new(&target, *m, x0, rng)?;
            chain.run(p.panel_mutations, &mut hist)?;
            let exact = bin_masses(p.panel_bins);
            let l1 = l1_error(&hist.masses(), &exact);
            panels.push(HistPanel {
                title: format!("{} — L1 = {:.3}", label(name), l1),
                edges: hist.edges(),
                density: hist.density(),
                reference: (0..=200)
                    .map(|i| i as f64 / 200.0)
                    .map(|x| (x, f1_pdf(x)))
                    .collect(),
                reference_name: "exact pdf 12(x−0.5)²".into(),
            });
            bar.inc(1);
        }
        let fig = save_histograms(
            report.dir(),
            "histograms",
            &format!(
                "f1 after {} mutations (one run each, expected-values recording)",
                p.panel_mutations
            ),
            &panels,
            3,
        )?;

        // --- Error against mutations and time, over many runs.
        let exact = bin_masses(p.error_bins);
        let mut marks = checkpoints(100, p.mutations, 4);
        marks.push(p.panel_mutations);
        marks.sort_unstable();
        marks.dedup();
        let study = L1Study {
            lo: 0.0,
            hi: 1.0,
            reference: &exact,
            checkpoints: &marks,
            runs: p.runs,
            start,
        };
        let mut outcomes: Vec<(String, L1Outcome, f64)> = Vec::new();
        for (name, m) in &strategies {
            let o = study.run(&target, m, ctx.seed_for(&format!("curve {name}")))?;
            bar.inc(1);
            let ess = ess_per_step(
                &target,
                m,
                start,
                p.ess_mutations,
                8,
                ctx.seed_for(&format!("ess {name}")),
            )?;
            bar.inc(1);
            outcomes.push((name.to_string(), o, ess));
        }

        // --- Mix-ratio sweep (slide 22).
        let sweep_marks = checkpoints(1000, p.mutations, 4);
        let sweep_study = L1Study {
            checkpoints: &sweep_marks,
            runs: p.sweep_runs,
            ..study
        };
        let mut sweep = Vec::new();
        for &pu in &p.sweep {
            let m = strategy(pu, p.walk_width);
            let o = sweep_study.run(&target, &m, ctx.seed_for(&format!("sweep {pu}")))?;
            sweep.push((pu, o));
            bar.inc(1);
        }
        bar.finish_and_clear();

        // --- Figures.
        let mut vs_time = LineChart::new(
            format!(
                "L1 error of f1 histograms vs run time (mean of {} runs)",
                p.runs
            ),
            "run time of one chain (s)",
            format!("L1 error, {} bins", p.error_bins),
        )
        .log_log();
        let mut vs_steps = LineChart::new(
            format!(
                "L1 error of f1 histograms vs mutations (mean of {} runs)",
                p.runs
            ),
            "mutations",
            format!("L1 error, {} bins", p.error_bins),
        )
        .log_log();
        for (name, o, _) in &outcomes {
            let band: Vec<(f64, f64, f64)> = o
                .curve
                .points
                .iter()
                .zip(&o.curve.std_error)
                .map(|(pt, se)| {
                    (
                        pt.steps as f64,
                        (pt.error - 1.96 * se).max(pt.error * 0.05),
                        pt.error + 1.96 * se,
                    )
                })
                .collect();
            vs_time = vs_time.line(Line::new(label(name), o.curve.vs_time()));
            vs_steps = vs_steps.line(Line::new(label(name), o.curve.vs_steps()).with_band(band));
            report.series(&format!("error_vs_time:{name}"), &o.curve.vs_time());
            report.series(&format!("error_vs_mutations:{name}"), &o.curve.vs_steps());
        }
        let fig_time = vs_time.save(report.dir(), "l1_vs_time")?;
        let fig_steps = vs_steps.save(report.dir(), "l1_vs_mutations")?;

        let mut sweep_time = LineChart::new(
            format!(
                "Mix-ratio sweep: L1 error vs run time (mean of {} runs)",
                p.sweep_runs
            ),
            "run time of one chain (s)",
            format!("L1 error, {} bins", p.error_bins),
        )
        .log_log();
        for (pu, o) in &sweep {
            sweep_time =
                sweep_time.line(Line::new(format!("P(mutate1) = {pu}"), o.curve.vs_time()));
        }
        let fig_sweep_time = sweep_time.save(report.dir(), "sweep_l1_vs_time")?;
        let final_sweep: Vec<(f64, f64)> = sweep
            .iter()
            .map(|(pu, o)| (*pu, o.curve.last().error))
            .collect();
        let fig_sweep = LineChart::new(
            format!("Mix-ratio sweep: L1 error after {} mutations", p.mutations),
            "probability of mutate1 in the mix",
            "mean L1 error",
        )
        .log_y()
        .line(Line::new("mean L1 error", final_sweep.clone()).markers())
        .save(report.dir(), "sweep_l1_vs_ratio")?;
        report.series("sweep_l1_vs_ratio", &final_sweep);

        // --- Numbers.
        let at = |o: &L1Outcome, n: u64| o.curve.at_steps(n).unwrap_or(f64::NAN);
        let idx = |n: u64| {
            marks
                .iter()
                .position(|&m| m == n)
                .expect("checkpoint present")
        };
        let ci_at = |o: &L1Outcome, n: u64| 1.96 * o.curve.std_error[idx(n)];
        let mut rows = Vec::new();
        for (name, o, ess) in &outcomes {
            let last = o.curve.last();
            let rate = last.steps as f64 / last.seconds;
            let rates = o.acceptance.rates_by_kind(&o.kinds);
            let acc: Vec<String> = rates
                .iter()
                .map(|(kind, r)| format!("{kind}: {r:.3}"))
                .collect();
            rows.push(vec![
                label(name),
                format!(
                    "{} ± {}",
                    num(at(o, p.panel_mutations)),
                    num(ci_at(o, p.panel_mutations))
                ),
                num(last.error),
                acc.join(", "),
                num(*ess * 1e6),
                num(rate),
                num(*ess * rate),
            ]);
            report.result(
                name,
                serde_json::json!({
                    "l1_at_panel_mutations": at(o, p.panel_mutations),
                    "l1_final": last.error,
                    "acceptance_by_kind": rates.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
                    "ess_per_mutation": ess,
                    "mutations_per_s": rate,
                    "ess_per_s": ess * rate,
                }),
            );
        }

        report.text(&format!(
            "Target f1(x) = (x − 0.5)² on [0, 1]; mutate1: x' = ξ; mutate2: x' = x + {w}(ξ − 0.5); \
             the mix picks mutate1 with probability {pu}. Every run starts at a uniform random x0 and \
             records expected values (slide 15). The L1 error is Σ_k |p̂_k − p_k| over {b} bins against \
             the exact bin probabilities of 12(x − 0.5)² (range 0 to 2).",
            w = p.walk_width,
            pu = p.mix_uniform,
            b = p.error_bins
        ));
        report.heading("The slides' histograms");
        report.figure(&fig, "three histograms against the exact pdf");
        report.heading("Error against run time and mutations");
        report.figures_side_by_side(&[
            (fig_time, "L1 error vs run time of one chain".into()),
            (
                fig_steps,
                "L1 error vs mutations (band: 95% CI of the mean)".into(),
            ),
        ]);
        report.table(
            &[
                "strategy",
                &format!("L1 at {} (mean ± 95% CI)", p.panel_mutations),
                &format!("L1 at {}", p.mutations),
                "acceptance per mutation",
                "ESS per 10⁶ mutations",
                "mutations/s (one chain)",
                "ESS/s",
            ],
            &rows,
        );
        report.heading("Mix-ratio sweep (slide 22)");
        report.figures_side_by_side(&[
            (fig_sweep, "L1 after the full run vs mix ratio".into()),
            (fig_sweep_time, "L1 vs run time for each ratio".into()),
        ]);
        let sweep_rows: Vec<Vec<String>> = sweep
            .iter()
            .map(|(pu, o)| {
                let (m, ci) = mean_ci95(&o.final_errors);
                vec![
                    num(*pu),
                    format!("{} ± {}", num(m), num(ci)),
                    num(o.acceptance.rate()),
                    num(o.curve.last().seconds),
                ]
            })
            .collect();
        report.table(
            &[
                "P(mutate1)",
                &format!("L1 at {} (mean ± 95% CI)", p.mutations),
                "acceptance",
                "run time (s)",
            ],
            &sweep_rows,
        );

        // --- Verdicts, from the numbers above.
        let find = |n: &str| &outcomes.iter().find(|o| o.0 == n).expect("strategy").1;
        let (m1, mix, m2) = (find("mutate1 only"), find("mix"), find("mutate2 only"));
        let n = p.panel_mutations;

        if let (Some(ku), Some(kw)) = (
            mix.kinds.iter().position(|k| k == "uniform"),
            mix.kinds.iter().position(|k| k == "walk"),
        ) {
            let (au, aw) = (mix.acceptance.rate_of(ku), mix.acceptance.rate_of(kw));
            report.claim(
                "mutate2 is accepted more often than mutate1 (slide 26: it \"increases acceptance probability\")",
                aw > au,
                format!("acceptance in the mix: mutate2 {aw:.3}, mutate1 {au:.3}"),
            );
        }
        let (e_mix, e_m2, e_m1) = (at(mix, n), at(m2, n), at(m1, n));
        let sep = e_mix + ci_at(mix, n) < e_m2 - ci_at(m2, n);
        report.claim(
            format!("At {n} mutations the {mix_label} mix has lower L1 error than mutate2 only (slides 27–28)"),
            sep,
            format!(
                "L1 {} ± {} vs {} ± {} over {} runs",
                num(e_mix),
                num(ci_at(mix, n)),
                num(e_m2),
                num(ci_at(m2, n)),
                p.runs
            ),
        );
        report.claim(
            format!("mutate2 alone explores worst: the largest L1 error of the three at {n} mutations (slide 28)"),
            e_m2 > e_mix && e_m2 > e_m1,
            format!("L1 mutate2 {} vs mix {} vs mutate1 {}", num(e_m2), num(e_mix), num(e_m1)),
        );
        let goal = m2.curve.last().error;
        let t_m2 = m2.curve.last().seconds;
        match mix.curve.time_to_reach(goal) {
            Some(t) => report.timed_claim(
                "In run time too, the mix beats mutate2 only: it reaches mutate2-only's final L1 error sooner",
                t < t_m2,
                format!("L1 {} reached after {} s by the mix vs {} s by mutate2 only ({}× sooner)", num(goal), num(t), num(t_m2), num(t_m2 / t)),
            ),
            None => report.timed_claim(
                "In run time too, the mix beats mutate2 only: it reaches mutate2-only's final L1 error sooner",
                false,
                format!("the mix never reached L1 {}", num(goal)),
            ),
        }
        let middle: Vec<f64> = sweep
            .iter()
            .filter(|(pu, _)| (0.05..=0.5).contains(pu))
            .map(|(_, o)| o.curve.last().error)
            .collect();
        if middle.len() >= 2 {
            let (lo, hi) = middle
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
            report.claim(
                "The relative frequency of the mutations is \"not so important\" (slide 22): for P(mutate1) from 0.05 to 0.5 the final L1 error varies by less than a factor of 2",
                hi / lo < 2.0,
                format!("final L1 from {} to {} (factor {:.2}) over {} ratios", num(lo), num(hi), hi / lo, middle.len()),
            );
        }
        let pure: Vec<(f64, f64)> = final_sweep
            .iter()
            .copied()
            .filter(|(pu, _)| *pu == 0.0)
            .collect();
        if let (Some(&(_, e0)), Some(best)) =
            (pure.first(), middle.iter().cloned().reduce(f64::min))
        {
            report.claim(
                "…but having both mutations matters: mutate2 alone (P(mutate1) = 0) is worse than every mix from 0.05 to 0.5",
                middle.iter().all(|&e| e < e0),
                format!("final L1 {} at P = 0 vs at best {} in the mixes", num(e0), num(best)),
            );
        }
        Ok(())
    }
}

/// Exact probabilities of `bins` equal bins of [0, 1] under f1's pdf.
fn bin_masses(bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|k| f1_mass(k as f64 / bins as f64, (k + 1) as f64 / bins as f64))
        .collect()
}
