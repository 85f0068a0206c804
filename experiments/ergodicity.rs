//! Slides 28–30: ergodicity. mutate2 alone (x' = x ± 0.05) on f1 can reach
//! every x with f(x) > 0, so it is ergodic, but it crosses x = 0.5, where f1
//! vanishes, only rarely: a chain started on one side stays there for a long
//! time (slides 28–29). On a target whose zero gap is wider than the step,
//! mutate2 alone can never cross: not ergodic at all. Slide 30's fix is to
//! pick an entirely new x now and then (mutate1); here its probability p is
//! swept and the L1 error of the histogram measured against run time.
//!
//! Measured per chain: the expected-values mass on the start side (truth
//! 0.5 for both targets) and the number of times the chain's state crosses
//! x = 0.5, at checkpoints from 100 mutations to the full length.

use serde::{Deserialize, Serialize};

use metro::engine::{Chain, Recorder};
use metro::error::{Result, ensure, ensure_in, ensure_probabilities};
use metro::experiment::{Ctx, Experiment, Validate};
use metro::mutations::{Mixture, Step1D};
use metro::oned::{Interval, L1Outcome, L1Study, Start};
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num};
use metro::stats::{Histogram, checkpoints, l1_error, mean, mean_ci95};
use metro::targets::{F1Gap, f1, f1_gap, f1_gap_integral, f1_mass};

pub struct Ergodicity;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Width of mutate2: x' = x + width·(ξ − 0.5) (slide 25: 0.1).
    pub walk_width: f64,
    /// Start of every chain, on the left of x = 0.5.
    pub x0: f64,
    /// Half-width h of the gap target's zero band |x − 0.5| < h; the walk
    /// cannot cross it when 2h > width/2.
    pub gap_half_width: f64,
    /// Mutations of each histogram panel (slides 28–29: 10,000).
    pub panel_mutations: u64,
    /// Bins of the histogram panels.
    pub panel_bins: usize,
    /// Probability of mutate1 in the panel of slide 30's fix.
    pub panel_fix: f64,
    /// Probabilities of mutate1 (uniform x') swept on the gap target.
    pub sweep: Vec<f64>,
    /// Independent runs of each case.
    pub runs: usize,
    /// Mutations of each run.
    pub mutations: u64,
    /// Bins of the histogram whose L1 error is measured.
    pub error_bins: usize,
    /// Chain length at which the L1 goal is checked.
    pub goal_mutations: u64,
    /// The L1 error every p >= 0.01 should reach by `goal_mutations`.
    pub l1_goal: f64,
}

impl Validate for Params {
    fn validate(&self) -> Result<()> {
        ensure(self.walk_width > 0.0 && self.walk_width < 1.0, || {
            format!("walk_width must be in (0, 1), got {}", self.walk_width)
        })?;
        ensure(
            self.gap_half_width > 0.0 && self.gap_half_width < 0.5,
            || {
                format!(
                    "gap_half_width must be in (0, 0.5), got {}",
                    self.gap_half_width
                )
            },
        )?;
        ensure(
            self.x0 >= 0.0 && self.x0 < 0.5 - self.gap_half_width,
            || {
                format!(
                    "x0 must be in [0, 0.5 − gap_half_width) (left of the gap), got {}",
                    self.x0
                )
            },
        )?;
        ensure(self.panel_mutations >= 1, || {
            "panel_mutations must be >= 1".into()
        })?;
        ensure_in("panel_bins", self.panel_bins, 1, 10_000)?;
        ensure((0.0..=1.0).contains(&self.panel_fix), || {
            format!("panel_fix must be in [0, 1], got {}", self.panel_fix)
        })?;
        ensure(!self.sweep.is_empty() && self.sweep.len() <= 9, || {
            "sweep must list 1 to 9 probabilities".into()
        })?;
        ensure_probabilities("sweep", &self.sweep)?;
        ensure(self.runs >= 2, || {
            format!("runs must be >= 2, got {}", self.runs)
        })?;
        ensure(self.mutations >= 1000, || {
            format!("mutations must be >= 1000, got {}", self.mutations)
        })?;
        ensure((2..=10_000).contains(&self.error_bins), || {
            format!("error_bins must be in 2..=10000, got {}", self.error_bins)
        })?;
        ensure(
            (100..=self.mutations).contains(&self.goal_mutations),
            || {
                format!(
                    "goal_mutations must be in 100..=mutations, got {}",
                    self.goal_mutations
                )
            },
        )?;
        ensure(self.l1_goal > 0.0 && self.l1_goal <= 2.0, || {
            format!("l1_goal must be in (0, 2], got {}", self.l1_goal)
        })
    }
}

/// mutate1 with probability `p`, mutate2 otherwise (components of zero
/// probability left out).
fn strategy(p: f64, walk_width: f64) -> Mixture<Step1D> {
    let parts: Vec<(f64, Step1D)> = [
        (p, Step1D::uniform(0.0, 1.0)),
        (1.0 - p, Step1D::walk(walk_width)),
    ]
    .into_iter()
    .filter(|(w, _)| *w > 0.0)
    .collect();
    Mixture::new(parts).expect("probabilities validated")
}

/// Expected-values mass on each side of x = 0.5, and crossings of the
/// chain's state from one side to the other.
#[derive(Debug, Clone)]
pub struct Sides {
    /// Recorded weight left of 0.5 and at or right of it.
    pub mass: [f64; 2],
    right: bool,
    pub crossings: u64,
}

impl Sides {
    pub fn new(x0: f64) -> Sides {
        Sides {
            mass: [0.0; 2],
            right: x0 >= 0.5,
            crossings: 0,
        }
    }
    /// Fraction of the recorded weight on the side of `x0`.
    pub fn fraction_on_side_of(&self, x0: f64) -> f64 {
        let total = self.mass[0] + self.mass[1];
        self.mass[(x0 >= 0.5) as usize] / total
    }
}

impl Recorder<f64> for Sides {
    #[inline(always)]
    fn record(&mut self, x: &f64, w: f64) {
        self.mass[(*x >= 0.5) as usize] += w;
    }
    #[inline(always)]
    fn end_step(&mut self, x: &f64) {
        let right = *x >= 0.5;
        self.crossings += (right != self.right) as u64;
        self.right = right;
    }
}

/// One case: its error curve and, per run and checkpoint, (start-side mass,
/// crossings).
struct Case {
    name: String,
    outcome: L1Outcome,
    sides: Vec<Vec<(f64, u64)>>,
}

impl Case {
    /// Mean start-side mass ± 95% CI at checkpoint `i`.
    fn mass(&self, i: usize) -> (f64, f64) {
        mean_ci95(&self.sides.iter().map(|r| r[i].0).collect::<Vec<_>>())
    }
    fn crossings(&self, i: usize) -> f64 {
        mean(&self.sides.iter().map(|r| r[i].1 as f64).collect::<Vec<_>>())
    }
    /// Fraction of runs that have crossed at least once by checkpoint `i`.
    fn crossed(&self, i: usize) -> f64 {
        self.sides.iter().filter(|r| r[i].1 > 0).count() as f64 / self.sides.len() as f64
    }
}

impl Experiment for Ergodicity {
    const NAME: &'static str = "ergodicity";
    const SLIDES: &'static str = "28–30";
    const SUMMARY: &'static str = "mutate2 alone: ergodic but slow on f1, not ergodic on a target with a zero gap; periodic uniform x' (slide 30) fixes it — side masses, crossings, L1 error vs time for the mutate1 probability";
    type Params = Params;

    fn params(quick: bool) -> Params {
        Params {
            walk_width: 0.1,
            x0: 0.1,
            gap_half_width: 0.1,
            panel_mutations: 10_000,
            panel_bins: 50,
            panel_fix: 0.01,
            sweep: vec![0.0, 0.001, 0.01, 0.1, 0.5, 1.0],
            runs: if quick { 16 } else { 64 },
            mutations: if quick { 1_000_000 } else { 10_000_000 },
            error_bins: 100,
            goal_mutations: 1_000_000,
            l1_goal: 0.05,
        }
    }

    fn run(p: &Params, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let h = p.gap_half_width;
        let f1_target = Interval {
            lo: 0.0,
            hi: 1.0,
            f: f1,
        };
        let gap = F1Gap { h };
        let i_gap = f1_gap_integral(0.0, 1.0, h);
        let bar = ctx.progress(3 + 1 + p.sweep.len() as u64, Self::NAME);

        // --- The slides' histograms: one run of 10,000 mutations each.
        let edges_of =
            |bins: usize| -> Vec<f64> { (0..=bins).map(|k| k as f64 / bins as f64).collect() };
        let f1_masses = |bins: usize| -> Vec<f64> {
            edges_of(bins)
                .windows(2)
                .map(|w| f1_mass(w[0], w[1]))
                .collect()
        };
        let gap_masses = |bins: usize| -> Vec<f64> {
            edges_of(bins)
                .windows(2)
                .map(|w| f1_gap_integral(w[0], w[1], h) / i_gap)
                .collect()
        };
        let fine: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
        let panel_cases: [(&str, bool, f64); 3] = [
            ("f1, mutate2 only", false, 0.0),
            ("gap target, mutate2 only", true, 0.0),
            ("gap target, fix", true, p.panel_fix),
        ];
        let mut panels = Vec::new();
        for (name, on_gap, pu) in panel_cases {
            let rng = metro::rng::stream(ctx.seed_for(&format!("panel {name}")), 0);
            let m = strategy(pu, p.walk_width);
            let mut rec = (Histogram::new(0.0, 1.0, p.panel_bins), Sides::new(p.x0));
            if on_gap {
                Chain::new(&gap, m, p.x0, rng)?.run(p.panel_mutations, &mut rec)?;
            } else {
                Chain::new(&f1_target, m, p.x0, rng)?.run(p.panel_mutations, &mut rec)?;
            }
            let (hist, sides) = rec;
            let exact = if on_gap {
                gap_masses(p.panel_bins)
            } else {
                f1_masses(p.panel_bins)
            };
            let title = if pu > 0.0 {
                format!("gap target, {:.0}% mutate1", 100.0 * pu)
            } else {
                name.to_string()
            };
            panels.push(HistPanel {
                title: format!(
                    "{title}: {} crossings, L1 = {:.2}",
                    sides.crossings,
                    l1_error(&hist.masses(), &exact)
                ),
                edges: hist.edges(),
                density: hist.density(),
                reference: fine
                    .iter()
                    .map(|&x| {
                        let y = if on_gap {
                            f1_gap(x, h) / i_gap
                        } else {
                            12.0 * f1(x)
                        };
                        (x, y)
                    })
                    .collect(),
                reference_name: "exact pdf".into(),
            });
            bar.inc(1);
        }
        let fig_hist = save_histograms(
            report.dir(),
            "histograms",
            &format!(
                "{} mutations from x0 = {} (one run each, expected-values recording)",
                p.panel_mutations, p.x0
            ),
            &panels,
            3,
        )?;

        // --- Many runs of each case: L1 error, start-side mass, crossings.
        let mut marks = checkpoints(100, p.mutations, 4);
        marks.extend([p.panel_mutations, p.goal_mutations]);
        marks.sort_unstable();
        marks.dedup();
        let measure = |s: &Sides| (s.fraction_on_side_of(p.x0), s.crossings);
        let f1_exact = f1_masses(p.error_bins);
        let gap_exact = gap_masses(p.error_bins);
        let study = |reference| L1Study {
            lo: 0.0,
            hi: 1.0,
            reference,
            checkpoints: &marks,
            runs: p.runs,
            start: Start::At(p.x0),
        };
        let mut cases = Vec::new();
        let (o, sides) = study(&f1_exact).run_with(
            &f1_target,
            &strategy(0.0, p.walk_width),
            ctx.seed_for("f1 mutate2 only"),
            || Sides::new(p.x0),
            measure,
        )?;
        cases.push(Case {
            name: "f1, mutate2 only".into(),
            outcome: o,
            sides,
        });
        bar.inc(1);
        for &pu in &p.sweep {
            let (o, sides) = study(&gap_exact).run_with(
                &gap,
                &strategy(pu, p.walk_width),
                ctx.seed_for(&format!("gap p={pu}")),
                || Sides::new(p.x0),
                measure,
            )?;
            cases.push(Case {
                name: format!("gap, P(mutate1) = {pu}"),
                outcome: o,
                sides,
            });
            bar.inc(1);
        }
        bar.finish_and_clear();
        let idx = |n: u64| marks.iter().position(|&m| m == n).expect("checkpoint");
        let (i_panel, i_goal, i_last) = (
            idx(p.panel_mutations),
            idx(p.goal_mutations),
            marks.len() - 1,
        );

        // --- Figures.
        let mut mass_fig = LineChart::new(
            format!(
                "Distance of the start-side mass from its true 0.5 (mean of {} runs)",
                p.runs
            ),
            "mutations",
            "mean over runs of |start-side mass − 0.5|",
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        let mut cross_fig = LineChart::new(
            format!(
                "Crossings of x = 0.5 vs chain length (mean of {} runs)",
                p.runs
            ),
            "mutations",
            "crossings per run",
        )
        .log_log()
        .legend_at(Corner::UpperLeft);
        let mut l1_fig = LineChart::new(
            format!(
                "L1 error vs run time per P(mutate1) on the gap target (mean of {} runs)",
                p.runs
            ),
            "run time of one chain (s)",
            format!("L1 error, {} bins", p.error_bins),
        )
        .log_log()
        .legend_at(Corner::LowerLeft);
        for (k, c) in cases.iter().enumerate() {
            let mass: Vec<(f64, f64)> = marks
                .iter()
                .enumerate()
                .map(|(i, &n)| (n as f64, c.mass(i).0))
                .collect();
            let distance: Vec<(f64, f64)> = marks
                .iter()
                .enumerate()
                .map(|(i, &n)| {
                    let d: Vec<f64> = c.sides.iter().map(|r| (r[i].0 - 0.5).abs()).collect();
                    (n as f64, mean(&d))
                })
                .collect();
            // Mean run time per checkpoint is swayed by one preempted run on a
            // busy machine; the case's mean rate over whole runs is not.
            let last = c.outcome.curve.last();
            let rate = last.steps as f64 / last.seconds;
            let l1_time: Vec<(f64, f64)> = c
                .outcome
                .curve
                .points
                .iter()
                .map(|pt| (pt.steps as f64 / rate, pt.error))
                .collect();
            let crossings: Vec<(f64, f64)> = marks
                .iter()
                .enumerate()
                .map(|(i, &n)| (n as f64, c.crossings(i)))
                .collect();
            let never = crossings.iter().all(|&(_, v)| v == 0.0);
            let mut line = Line::new(c.name.clone(), distance.clone());
            let mut l1_line = Line::new(
                if k == 0 {
                    "f1 (no gap), mutate2 only".to_string()
                } else {
                    c.name.replace("gap, ", "")
                },
                l1_time.clone(),
            );
            let mut cline = Line::new(
                if never {
                    format!("{} (0 crossings: not drawn)", c.name)
                } else {
                    c.name.clone()
                },
                crossings.clone(),
            );
            if k == 0 {
                line = line.dashed();
                cline = cline.dashed();
                l1_line = l1_line.dashed();
            }
            mass_fig = mass_fig.line(line);
            cross_fig = cross_fig.line(cline);
            l1_fig = l1_fig.line(l1_line);
            report.series(&format!("error_vs_time:{}", c.name), &l1_time);
            report.series(&format!("start_side_mass:{}", c.name), &mass);
            report.series(&format!("start_side_distance:{}", c.name), &distance);
            report.series(&format!("crossings:{}", c.name), &crossings);
        }
        let fig_mass = mass_fig.save(report.dir(), "start_side_mass")?;
        let fig_cross = cross_fig.save(report.dir(), "crossings")?;
        let fig_l1 = l1_fig.save(report.dir(), "gap_l1_vs_time")?;

        // --- Numbers.
        report.text(&format!(
            "f1(x) = (x − 0.5)² on [0, 1]; the gap target is f1 set to 0 where |x − 0.5| < {h}. \
             mutate2: x' = x + {w}(ξ − 0.5), reach ±{r}, less than the gap's width {gw}; mutate1: x' = ξ. \
             Every chain starts at x0 = {x0} and records expected values (slide 15). On both targets the \
             true mass left of 0.5 is 0.5. A crossing is a step whose new state is on the other side of \
             0.5. The L1 error is Σ_k |p̂_k − p_k| over {b} bins against the exact bin probabilities; \
             its run time is mutations divided by the case's measured rate (mean over its runs).",
            w = p.walk_width,
            r = p.walk_width / 2.0,
            gw = 2.0 * h,
            x0 = p.x0,
            b = p.error_bins
        ));
        report.heading("Slides 28–30: one chain each");
        report.figure(&fig_hist, "histograms of the three cases");
        report.heading("Mass on the start side and crossings");
        report.figures_side_by_side(&[
            (
                fig_mass,
                "how far each run's start-side mass is from 0.5".into(),
            ),
            (fig_cross, "crossings of x = 0.5 per run".into()),
        ]);
        report.heading("Slide 30's fix: L1 error against run time");
        report.figure(&fig_l1, "L1 vs run time for each P(mutate1)");
        let n_last = marks[i_last];
        let rows: Vec<Vec<String>> = cases
            .iter()
            .map(|c| {
                let (m1, ci1) = c.mass(i_panel);
                let (m2, ci2) = c.mass(i_last);
                let last = c.outcome.curve.last();
                vec![
                    c.name.clone(),
                    format!("{} ± {}", num(m1), num(ci1)),
                    format!("{} ± {}", num(m2), num(ci2)),
                    format!(
                        "{} / {}",
                        num(c.crossings(i_panel)),
                        num(c.crossings(i_last))
                    ),
                    num(c.crossed(i_panel)),
                    num(c.outcome.curve.points[i_goal].error),
                    num(last.error),
                ]
                .into_iter()
                .enumerate()
                .filter(|(j, _)| *j != 5 || i_goal != i_last)
                .map(|(_, v)| v)
                .chain([
                    num(c.outcome.acceptance.rate()),
                    num(last.steps as f64 / last.seconds),
                ])
                .collect()
            })
            .collect();
        let goal_col = format!("L1 at {}", p.goal_mutations);
        let mut headers: Vec<String> = [
            "case",
            &format!("start-side mass at {}", p.panel_mutations),
            &format!("start-side mass at {n_last}"),
            &format!("crossings at {} / {n_last}", p.panel_mutations),
            &format!("runs crossed by {}", p.panel_mutations),
            &goal_col,
            &format!("L1 at {n_last}"),
            "acceptance",
            "mutations/s",
        ]
        .iter()
        .map(|h| h.to_string())
        .collect();
        if i_goal == i_last {
            headers.remove(5);
        }
        let hdr: Vec<&str> = headers.iter().map(|h| h.as_str()).collect();
        report.table(&hdr, &rows);
        for c in &cases {
            report.result(
                &c.name,
                serde_json::json!({
                    "start_side_mass": marks.iter().enumerate().map(|(i, &n)| (n, c.mass(i).0)).collect::<Vec<_>>(),
                    "crossings": marks.iter().enumerate().map(|(i, &n)| (n, c.crossings(i))).collect::<Vec<_>>(),
                    "l1": c.outcome.curve.vs_steps(),
                    "acceptance": c.outcome.acceptance.rate(),
                }),
            );
        }

        // --- Verdicts.
        let a = &cases[0];
        let (m_panel, ci_panel) = a.mass(i_panel);
        let (m_last, ci_last) = a.mass(i_last);
        report.claim(
            format!(
                "mutate2 alone on f1 is inefficient (slides 28–29): after {} mutations the start side still holds more than its true 0.5",
                p.panel_mutations
            ),
            m_panel - ci_panel > 0.5,
            format!(
                "start-side mass {} ± {}; {} crossings per run on average, {} of runs never crossed",
                num(m_panel),
                num(ci_panel),
                num(a.crossings(i_panel)),
                num(1.0 - a.crossed(i_panel))
            ),
        );
        report.claim(
            "…but ergodic, so \"still unbiased in the limit\" (slide 29): the start-side mass approaches 0.5 as the chain grows, and every run crosses",
            (m_last - 0.5).abs() < 0.5 * (m_panel - 0.5).abs() && a.crossed(i_last) == 1.0,
            format!(
                "start-side mass {} ± {} at {n_last} (vs {} at {}); {} crossings per run; {} of runs crossed",
                num(m_last),
                num(ci_last),
                num(m_panel),
                p.panel_mutations,
                num(a.crossings(i_last)),
                num(a.crossed(i_last))
            ),
        );
        if let Some(c0) = cases
            .iter()
            .skip(1)
            .zip(&p.sweep)
            .find(|(_, pu)| **pu == 0.0)
        {
            let c0 = c0.0;
            let all_one = c0.sides.iter().flatten().all(|&(m, n)| m == 1.0 && n == 0);
            let min_l1 = c0
                .outcome
                .curve
                .points
                .iter()
                .map(|pt| pt.error)
                .fold(f64::INFINITY, f64::min);
            report.claim(
                "On the gap target mutate2 alone is not ergodic: the mass on the start side stays 1.0 in every run at every checkpoint",
                all_one,
                format!(
                    "{} runs × {} checkpoints up to {n_last} mutations; crossings {}; L1 never below {} (half the mass is missing)",
                    p.runs,
                    marks.len(),
                    num(c0.crossings(i_last)),
                    num(min_l1)
                ),
            );
        }
        let fixed: Vec<(&f64, &Case)> = p
            .sweep
            .iter()
            .zip(cases.iter().skip(1))
            .filter(|(pu, _)| **pu > 0.0)
            .collect();
        if !fixed.is_empty() {
            let worst = fixed
                .iter()
                .map(|(_, c)| (c.mass(i_last).0 - 0.5).abs())
                .fold(0.0f64, f64::max);
            report.claim(
                format!(
                    "Slide 30's fix works for every swept P(mutate1) > 0: by {n_last} mutations the start-side mass is within 0.05 of 0.5"
                ),
                worst < 0.05,
                format!(
                    "largest |mass − 0.5| = {} over P(mutate1) in {:?}",
                    num(worst),
                    fixed.iter().map(|(pu, _)| **pu).collect::<Vec<_>>()
                ),
            );
        }
        let big: Vec<(&f64, &Case)> = fixed
            .iter()
            .copied()
            .filter(|(pu, _)| **pu >= 0.01)
            .collect();
        if !big.is_empty() {
            let errors: Vec<String> = big
                .iter()
                .map(|(pu, c)| format!("p = {pu}: {}", num(c.outcome.curve.points[i_goal].error)))
                .collect();
            report.claim(
                format!(
                    "With P(mutate1) ≥ 0.01 the L1 error falls below {} by {} mutations",
                    p.l1_goal, p.goal_mutations
                ),
                big.iter()
                    .all(|(_, c)| c.outcome.curve.points[i_goal].error < p.l1_goal),
                errors.join(", "),
            );
        }
        Ok(())
    }
}
