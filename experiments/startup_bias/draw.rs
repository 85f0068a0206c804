//! The `startup-bias` page: bias and MSE figures, then the tables.

use metro::error::Result;
use metro::plot::{Corner, Line, LineChart};
use metro::report::{Report, num};
use metro::stats::Estimate;

use super::analyse::{Analysis, CellAnalysis};
use super::{Params, Strategy};

pub(super) fn draw(p: &Params, a: &Analysis, report: &mut Report) -> Result<()> {
    let [fig_bias, fig_mse, fig_zoom] = bias_and_mse_figures(p, a, report)?;
    let fig_var = variance_figure(p, a, report)?;
    intro(p, a, report);
    report.heading("Bias against chain length");
    report.figures_side_by_side(&[
        (fig_bias, "all strategies (band: 95% interval)".into()),
        (fig_zoom, "strategies 3 and 4 only".into()),
    ]);
    bias_table(p, a, report);
    report.heading("MSE against run time");
    report.figures_side_by_side(&[
        (fig_mse, "relative MSE vs run time of one run".into()),
        (fig_var, "strategy 4's variance vs n".into()),
    ]);
    mse_table(p, a, report);
    sweep_table(p, a, report);
    Ok(())
}

/// Bias against length (all strategies, and the weighted ones alone) and
/// MSE against run time.
fn bias_and_mse_figures(p: &Params, a: &Analysis, report: &mut Report) -> Result<[String; 3]> {
    let dir = report.dir().to_path_buf();
    let fl = a.floor;
    let mut bias_fig = LineChart::new(
        format!(
            "Start-up bias vs chain length ({} runs per point, 95% band)",
            p.runs
        ),
        "chain length N (recorded mutations)",
        "relative bias (mean estimate − truth) / truth",
    )
    .log_x()
    .legend_at(Corner::LowerRight)
    .hline(0.0, "no bias");
    let mut mse_fig = LineChart::new(
        "MSE of the estimate of ∫f·g vs run time",
        "run time of one run (s)",
        "relative MSE  E[(est − truth)²] / truth²",
    )
    .log_log()
    .legend_at(Corner::LowerLeft)
    .hline(fl, "limit of 3 for N → ∞: Var_p(w)/I(f)²")
    .hline(
        fl / p.candidates as f64,
        format!("limit of 4 (n = {}): Var_p(w)/(n I(f)²)", p.candidates),
    );
    let band = |cells: &[CellAnalysis]| -> Vec<(f64, f64, f64)> {
        cells
            .iter()
            .map(|c| (c.length as f64, c.relative_bias.lo, c.relative_bias.hi))
            .collect()
    };
    let bias_pts = |cells: &[CellAnalysis]| -> Vec<(f64, f64)> {
        cells
            .iter()
            .map(|c| (c.length as f64, c.relative_bias.value))
            .collect()
    };
    for s in &a.strategies {
        let label = s.strategy.label();
        let pts = bias_pts(&s.cells);
        bias_fig = bias_fig.line(Line::new(label.clone(), pts.clone()).with_band(band(&s.cells)));
        let mse: Vec<(f64, f64)> = s
            .cells
            .iter()
            .map(|c| (c.seconds_per_run.0, c.relative_mse.value))
            .collect();
        mse_fig = mse_fig.line(Line::new(label.clone(), mse.clone()).markers());
        report.series(&format!("bias_vs_length:{label}"), &pts);
        report.series(&format!("mse_vs_time:{label}"), &mse);
    }
    let fig_bias = bias_fig.save(&dir, "bias_vs_length")?;
    let fig_mse = mse_fig.save(&dir, "mse_vs_time")?;
    let mut zoom = LineChart::new(
        "Weighted starts only (band: 95% interval of the mean)",
        "chain length N (recorded mutations)",
        "relative bias",
    )
    .log_x()
    .hline(0.0, "no bias");
    for s in a
        .strategies
        .iter()
        .filter(|s| matches!(s.strategy, Strategy::Weighted | Strategy::Resampled(_)))
    {
        zoom = zoom.line(
            Line::new(s.strategy.label(), bias_pts(&s.cells))
                .with_band(band(&s.cells))
                .markers(),
        );
    }
    let fig_zoom = zoom.save(&dir, "bias_weighted_starts")?;
    Ok([fig_bias, fig_mse, fig_zoom])
}

/// Strategy 4's variance against the number of candidates.
fn variance_figure(p: &Params, a: &Analysis, report: &mut Report) -> Result<String> {
    let dir = report.dir().to_path_buf();
    let t2 = a.truth * a.truth;
    let var_pts: Vec<(f64, f64)> = a
        .sweep
        .iter()
        .map(|s| (s.candidates as f64, s.cell.relative_variance))
        .collect();
    let var_band: Vec<(f64, f64, f64)> = a
        .sweep
        .iter()
        .map(|s| {
            let (v, e) = (s.variance.value, s.variance);
            (s.candidates as f64, (e.lo.max(v / 20.0)) / t2, e.hi / t2)
        })
        .collect();
    let fig_var = LineChart::new(
        format!(
            "Strategy 4: variance of one run vs candidates n (N = {})",
            p.sweep_length
        ),
        "candidates n (n = 1 is strategy 3)",
        "relative variance Var(est) / truth² (95% band)",
    )
    .log_log()
    .line(
        Line::new("strategy 4, resampled start", var_pts.clone())
            .with_band(var_band)
            .markers(),
    )
    .save(&dir, "variance_vs_candidates")?;
    report.series("variance_vs_candidates", &var_pts);
    Ok(fig_var)
}

fn intro(p: &Params, a: &Analysis, report: &mut Report) {
    report.text(&format!(
        "Target f(x) = (x − 0.5)² on [0, 1], zero for |x − 0.5| < h = {h} (I(f) = {i_f}); each step is \
         mutate1 (x' = ξ) with probability {pu}, else mutate2 (x' = x + {w}(ξ − 0.5)); expected-values \
         recording. Each run estimates ∫ f·g with g(x) = x² (truth {truth}, by quadrature): \
         weight × (1/N) Σ g over the N recorded steps. Strategies 1–2 start at x0 = {x0} in the left lobe, \
         where x² is small, and weight by the known I(f); 3–4 draw from p = uniform on [0, 1], where \
         f(x0) = 0 with probability 2h = {black}. Bias bands are 95% intervals of the mean over {runs} \
         independent runs; claims over several lengths use Bonferroni intervals; a relative bias within \
         ±{tol} counts as none. Run time includes start-up work (burn-in, candidates).",
        h = p.gap_half_width,
        i_f = num(a.i_f),
        pu = p.p_uniform,
        w = p.walk_width,
        truth = num(a.truth),
        x0 = p.x0,
        black = num(2.0 * p.gap_half_width),
        runs = p.runs,
        tol = p.bias_tolerance,
    ));
}

/// `value ± half-width`, as the bias tables show it.
fn pm_of(e: Estimate) -> String {
    format!("{} ± {}", num(e.value), num(e.half_width()))
}

/// Each strategy's relative bias at the round chain lengths.
fn bias_table(p: &Params, a: &Analysis, report: &mut Report) {
    let lengths: Vec<u64> = a.strategies[0].cells.iter().map(|c| c.length).collect();
    let show: Vec<u64> = lengths
        .iter()
        .copied()
        .filter(|n| [1, 10, 100, 1000, 10_000, 100_000].contains(n) || *n == p.max_length)
        .collect();
    let mut headers = vec!["strategy".to_string()];
    headers.extend(show.iter().map(|n| format!("bias/truth at N = {n}")));
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let mut r = vec![s.strategy.label()];
            for c in s.cells.iter().filter(|c| show.contains(&c.length)) {
                r.push(pm_of(c.relative_bias));
            }
            r
        })
        .collect();
    let hdr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
    report.table(&hdr, &rows);
}

/// Each strategy's MSE at N = 1 and at the longest chain.
fn mse_table(p: &Params, a: &Analysis, report: &mut Report) {
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let c = s.cells.last().expect("lengths");
            vec![
                s.strategy.label(),
                s.cells[0].relative_mse.show(),
                c.relative_mse.show(),
                num(c.relative_variance),
                num(c.seconds_per_run.0),
                c.black_fraction.show(),
                c.far_off_fraction.show(),
            ]
        })
        .collect();
    report.table(
        &[
            "strategy",
            "rel. MSE at N = 1 [95%]",
            &format!("rel. MSE at N = {} [95%]", p.max_length),
            &format!("rel. variance at N = {}", p.max_length),
            "s per run",
            "fraction of black runs [95%]",
            "fraction off by > 50% [95%]",
        ],
        &rows,
    );
}

/// Strategy 4 for each n of the candidate sweep.
fn sweep_table(p: &Params, a: &Analysis, report: &mut Report) {
    let rows: Vec<Vec<String>> = a
        .sweep
        .iter()
        .map(|s| {
            let c = &s.cell;
            vec![
                s.candidates.to_string(),
                pm_of(c.relative_bias),
                num(c.relative_variance),
                c.black_fraction.show(),
                c.far_off_fraction.show(),
                num(c.seconds_per_run.0),
            ]
        })
        .collect();
    report.table(
        &[
            &format!("candidates n (N = {})", p.sweep_length),
            "bias/truth ± 95%",
            "rel. variance",
            "black runs [95%]",
            "runs off by > 50% [95%]",
            "s per run",
        ],
        &rows,
    );
}
