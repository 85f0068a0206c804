//! The `ergodicity` page: the panels, the curves per case, the cases'
//! table and how chains started apart mix.

use metro::curve::vs_time;
use metro::error::Result;
use metro::experiment::RunOf;
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num, pm};
use metro::stats::interval::Estimate;
use metro::targets::{f1, f1_gap, f1_gap_integral};

use super::analyse::{Analysis, CaseAnalysis};
use super::{Ergodicity, Params, Target, edges};
use crate::mutate_mix::{MIXING_HEADERS, mixing_row, mixing_text};

pub(super) fn draw(run: &RunOf<Ergodicity>, a: &Analysis, report: &mut Report) -> Result<()> {
    let fig_hist = histograms(run, report)?;
    let figs = curves(run, a, report)?;
    intro(&run.params, a, report);
    report.heading("Slides 28–30: one chain each");
    report.figure(&fig_hist, "histograms of the three cases");
    report.heading("Mass on the start side and crossings");
    let [fig_mass, fig_cross, fig_l1] = figs;
    report.figures_side_by_side(&[
        (
            fig_mass,
            "how far each run's start-side mass is from 0.5".into(),
        ),
        (fig_cross, "crossings of x = 0.5 per run".into()),
    ]);
    report.heading("Slide 30's fix: L1 error against run time");
    report.figure(&fig_l1, "L1 vs run time for each P(mutate1)");
    cases_table(&run.params, a, report);
    mixing(&run.params, a, report);
    Ok(())
}

/// The three panels of slides 28–30, one run each.
fn histograms(run: &RunOf<Ergodicity>, report: &mut Report) -> Result<String> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let h = p.gap_half_width;
    let i_gap = f1_gap_integral(0.0, 1.0, h);
    let fine: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
    let panels: Vec<HistPanel> = m
        .panels
        .iter()
        .map(|pn| {
            let title = match (pn.target, pn.p_uniform > 0.0) {
                (Target::F1, _) => "f1, mutate2 only".to_string(),
                (Target::Gap, false) => "gap target, mutate2 only".to_string(),
                (Target::Gap, true) => {
                    format!("gap target, {}% mutate1", num(100.0 * pn.p_uniform))
                }
            };
            HistPanel {
                title: format!("{title}: {} crossings, L1 = {:.2}", pn.crossings, pn.l1),
                edges: edges(p.panel_bins),
                density: pn.density.clone(),
                reference: fine
                    .iter()
                    .map(|&x| {
                        let y = match pn.target {
                            Target::F1 => 12.0 * f1(x),
                            Target::Gap => f1_gap(x, h) / i_gap,
                        };
                        (x, y)
                    })
                    .collect(),
                reference_name: "exact pdf".into(),
            }
        })
        .collect();
    save_histograms(
        &dir,
        "histograms",
        &format!(
            "{} mutations from x0 = {} (one run each, expected-values recording)",
            p.panel_mutations, p.x0
        ),
        &panels,
        3,
    )
}

/// Start-side distance, crossings and L1 error against run time, one line
/// per case.
fn curves(run: &RunOf<Ergodicity>, a: &Analysis, report: &mut Report) -> Result<[String; 3]> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut mass_fig = LineChart::new(
        format!(
            "Distance of the start-side mass from its true 0.5 (mean of {} runs, 95% band)",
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
            "L1 error vs run time per P(mutate1) on the gap target (mean of {} runs, 95% band)",
            p.runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    for (k, c) in a.cases.iter().enumerate() {
        let distance: Vec<(f64, f64, f64, f64)> = c
            .start_side_distance
            .iter()
            .map(|&(n, e)| (n as f64, e.value, e.lo.max(e.value / 20.0), e.hi))
            .collect();
        let crossings = &c.crossings_curve;
        let never = crossings.iter().all(|&(_, v)| v == 0.0);
        let name = c.name.clone();
        let mut line = Line::new(name.clone(), distance.iter().map(|d| (d.0, d.1)).collect())
            .with_band(distance.iter().map(|d| (d.0, d.2, d.3)).collect());
        let mut l1_line = Line::mean_vs_time(
            if k == 0 {
                "f1 (no gap), mutate2 only".to_string()
            } else {
                name.replace("gap, ", "")
            },
            &c.l1_curve,
        );
        let mut cline = Line::new(
            if never {
                format!("{name} (0 crossings: not drawn)")
            } else {
                name.clone()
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
        report.series(&format!("error_vs_time:{name}"), &vs_time(&c.l1_curve));
        report.series(
            &format!("start_side_distance:{name}"),
            &distance.iter().map(|d| (d.0, d.1)).collect::<Vec<_>>(),
        );
        report.series(&format!("crossings:{name}"), crossings);
    }
    Ok([
        mass_fig.save(&dir, "start_side_mass")?,
        cross_fig.save(&dir, "crossings")?,
        l1_fig.save(&dir, "gap_l1_vs_time")?,
    ])
}

fn intro(p: &Params, a: &Analysis, report: &mut Report) {
    let h = p.gap_half_width;
    report.text(&format!(
        "f1(x) = (x − 0.5)² on [0, 1]; the gap target is f1 set to 0 where |x − 0.5| < {h}. \
         mutate2: x' = x + {w}(ξ − 0.5), reach ±{r}, less than the gap's width {gw}; mutate1: x' = ξ. \
         Every chain starts at x0 = {x0} and records expected values (slide 15). On both targets the \
         true mass left of 0.5 is 0.5. A crossing is a step whose new state is on the other side of \
         0.5. The L1 error is Σ_k |p̂_k − p_k| over {b} bins against the exact bin probabilities; \
         run time is the median over runs, the cases timed in interleaved rounds (round k runs run k \
         of each case, in an order rotated from round to round). Intervals are 95% (Student's t over \
         runs; Bonferroni where a claim rests on several).",
        w = p.walk_width,
        r = p.walk_width / 2.0,
        gw = 2.0 * h,
        x0 = p.x0,
        b = p.error_bins
    ));
    // A fact of the mutation, not a verdict: a step of at most ±r never
    // crosses a gap wider than 2r, so no run can say otherwise.
    if let Some(c0) = &a.gap_mutate2_alone {
        report.text(&format!(
            "On the gap target mutate2 alone cannot be ergodic, by construction: its reach ±{r} is less \
             than the gap's width {gw}, so a chain never leaves the side it starts on. The runs show it \
             ({} of {} runs keep mass 1.0 on the start side at every one of {} checkpoints, {} crossings per \
             run), which is why it is stated here and not judged below.",
            c0.kept,
            c0.runs,
            c0.checkpoints,
            num(c0.crossings_final),
            r = p.walk_width / 2.0,
            gw = 2.0 * h,
        ));
    }
}

/// Each case at the panel's length, the goal's and the last checkpoint.
fn cases_table(p: &Params, a: &Analysis, report: &mut Report) {
    let n_last = *a.steps.last().expect("checkpoints");
    let show_goal = p.goal_mutations != n_last;
    let show = |e: Estimate| pm(e.value, e.half_width());
    let rows: Vec<Vec<String>> = a
        .cases
        .iter()
        .map(|c| {
            let mut row = vec![
                c.name.clone(),
                show(c.start_side_mass_at_panel),
                show(c.start_side_mass_final),
                format!("{} / {}", num(c.crossings_at_panel), num(c.crossings_final)),
                format!("{} of {}", c.crossed_at_panel, c.runs),
            ];
            if show_goal {
                row.push(show(c.l1_at_goal));
            }
            row.extend([
                show(c.l1_final),
                num(c.acceptance),
                num(c.mutations_per_second),
            ]);
            row
        })
        .collect();
    let mut headers: Vec<String> = vec![
        "case".into(),
        format!("start-side mass at {} (± 95%)", p.panel_mutations),
        format!("start-side mass at {n_last}"),
        format!("crossings at {} / {n_last}", p.panel_mutations),
        format!("runs crossed by {}", p.panel_mutations),
    ];
    if show_goal {
        headers.push(format!("L1 at {}", p.goal_mutations));
    }
    headers.extend([
        format!("L1 at {n_last}"),
        "acceptance".into(),
        "mutations/s".into(),
    ]);
    let hdr: Vec<&str> = headers.iter().map(|h| h.as_str()).collect();
    report.table(&hdr, &rows);
}

/// How chains started apart mixed, case by case.
fn mixing(p: &Params, a: &Analysis, report: &mut Report) {
    report.heading("Mixing: chains started apart");
    let mut headers = MIXING_HEADERS;
    headers[0] = "case";
    let rows: Vec<Vec<String>> = a
        .cases
        .iter()
        .map(|c| mixing_row(c.name.clone(), &c.mixing, p.error_bins))
        .collect();
    report.table(&headers, &rows);
    let (flagged, clear): (Vec<&CaseAnalysis>, Vec<&CaseAnalysis>) =
        a.cases.iter().partition(|c| !c.flagged_by.is_empty());
    let names = |cs: &[&CaseAnalysis]| {
        if cs.is_empty() {
            "none".to_string()
        } else {
            cs.iter()
                .map(|c| c.name.clone())
                .collect::<Vec<_>>()
                .join("; ")
        }
    };
    report.text(&format!(
        "Every run above starts at x0 = {x0}, so those runs agree with one another even where none \
         has crossed: a stuck chain can hide behind others stuck the same way. These chains start \
         at stratified points of [0, 1], on both sides of 0.5, so chains that cannot or do not cross \
         disagree. Flagged: {f}. Not flagged: {c}.",
        x0 = p.x0,
        f = names(&flagged),
        c = names(&clear),
    ));
    report.text(&mixing_text(&a.cases[0].mixing));
}
