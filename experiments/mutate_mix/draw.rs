//! The `mutate-mix` page, one function per section; the mixing table's
//! layout is shared with `ergodicity`.

use metro::curve::{vs_steps, vs_time};
use metro::error::Result;
use metro::experiment::RunOf;
use metro::oned::{Mixing, Recording, TRACE_PER_CHAIN};
use metro::plot::{Corner, HistPanel, Line, LineChart, save_histograms};
use metro::report::{Report, num};
use metro::stats::{MIN_ESS_PER_CHAIN, RANK_RHAT_LIMIT, RHAT_LIMIT};
use metro::targets::f1_pdf;

use super::analyse::Analysis;
use super::{MutateMix, Params, Shape, label, show, strategies};

/// Columns of a mixing table ([`mixing_row`]).
pub const MIXING_HEADERS: [&str; 8] = [
    "strategy",
    "histogram ESS (worst bin)",
    "histogram split R̂",
    "x: rank R̂",
    "x: bulk ESS",
    "x: tail ESS",
    "draws of x kept per chain",
    "flagged by",
];

/// A row of a mixing table: each number with ⚠️ where Stan's rule or the
/// histogram's flags it, the worst bin as its range on [0, 1] of `bins` bins.
pub fn mixing_row(name: String, mx: &Mixing, bins: usize) -> Vec<String> {
    let warn = |bad: bool| if bad { " ⚠️" } else { "" };
    let f = mx.flags();
    // Enough decimals to tell the bins apart: 0.99–1.00 of 100.
    let d = (bins as f64).log10().ceil().max(1.0) as usize;
    let worst = mx.worst_bin.map_or(String::new(), |k| {
        format!(
            " ({:.d$}–{:.d$}: {})",
            k as f64 / bins as f64,
            (k + 1) as f64 / bins as f64,
            num(mx.worst_bin_ess)
        )
    });
    let flagged = mx.flagged_by();
    vec![
        name,
        format!("{}{worst}", num(mx.histogram_ess)),
        format!("{}{}", num(mx.histogram_rhat), warn(f.histogram_rhat)),
        format!("{}{}", num(mx.rank_rhat), warn(f.rank_rhat)),
        format!("{}{}", num(mx.bulk_ess), warn(f.bulk_ess)),
        format!("{}{}", num(mx.tail_ess), warn(f.tail_ess)),
        format!(
            "{} (every {})",
            mx.trace_draws,
            metro::format::nth_state(mx.trace_stride)
        ),
        if flagged.is_empty() {
            "—".into()
        } else {
            flagged.join("; ")
        },
    ]
}

/// What a mixing table shows and how it is computed, for chains like `mx`.
pub fn mixing_text(mx: &Mixing) -> String {
    format!(
        "One set of {c} chains of {n} mutations per row ({b} batches of {len}), started at stratified \
         points of [0, 1]: a description of how they mixed, not a verdict. **The histogram's** ESS and \
         R̂ come from the {b} batches per chain (about √n, so that batches and their length both grow \
         with the chain): the ESS is Σ_k p̂_k(1 − p̂_k) / Σ_k Var(p̂_k), Var(p̂_k) being the variance \
         of bin k's batch masses around the pooled histogram over their multi-chain ESS (Stan's), so \
         both batches that are \
         still correlated and chains that disagree count against it; in brackets the bin of lowest \
         ESS, by its range. Its R̂ is Gelman–Rubin's on the split chains' batch masses, within-chain \
         and pooled variances summed over bins (⚠️ above {RHAT_LIMIT}). **x's** are Stan's and \
         ArviZ's (Vehtari, Gelman, Simpson, Carpenter and Bürkner 2021): the rank-normalised split R̂, \
         the larger of the R̂ of the ranks and of the ranks folded about the median (⚠️ above \
         {RANK_RHAT_LIMIT}), and the bulk ESS (of the ranks) and tail ESS (of the indicators of the 5% \
         and 95% quantiles), ⚠️ below {MIN_ESS_PER_CHAIN} per chain ({min} here). They use each \
         chain's states thinned to at most {cap} and count kept states, so with a stride above 1 an \
         ESS of nearly independent states is up to the stride smaller than the chain's.",
        c = mx.chains,
        n = mx.steps,
        b = mx.batches,
        len = mx.steps / mx.batches.max(1) as u64,
        min = mx.min_ess(),
        cap = TRACE_PER_CHAIN,
    )
}

pub(super) fn draw(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) -> Result<()> {
    intro(&run.params, report);
    slides_27_28(run, report)?;
    error_curves(run, a, report)?;
    mixing(run, a, report);
    sweep(run, a, report)?;
    regime(run, a, report);
    Ok(())
}

fn intro(p: &Params, report: &mut Report) {
    report.text(&format!(
        "Target f1(x) = (x − 0.5)² on [0, 1]; mutate1: x' = ξ; mutate2: x' = x + {w}(ξ − 0.5); \
         the mix picks mutate1 with probability {pu}. Every run starts at a uniform random x0 and \
         records expected values (slide 15) unless marked otherwise. The L1 error is Σ_k |p̂_k − p_k| \
         over {b} bins against the exact bin probabilities of 12(x − 0.5)² (range 0 to 2). Intervals \
         are 95%: Student's t over runs for means, Welch's for differences, the jackknife-t over runs \
         (log scale) for ratios and efficiencies. The three strategies, and the sweep's ratios, are \
         timed in interleaved rounds: round k runs run k of each, in an order rotated from round to \
         round, so that load which drifts during the run falls on all of them alike.",
        w = p.walk_width,
        pu = p.mix_uniform,
        b = p.error_bins
    ));
}

/// The slides' histograms, one run each.
fn slides_27_28(run: &RunOf<MutateMix>, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let fine: Vec<(f64, f64)> = (0..=200)
        .map(|i| i as f64 / 200.0)
        .map(|x| (x, f1_pdf(x)))
        .collect();
    let edges: Vec<f64> = (0..=p.panel_bins)
        .map(|k| k as f64 / p.panel_bins as f64)
        .collect();
    let panel = |key: &str| {
        let pn = m.panels.iter().find(|x| x.strategy == key).expect("panel");
        HistPanel {
            title: format!("{} — L1 = {:.3}", label(p, key), pn.l1),
            edges: edges.clone(),
            density: pn.density.clone(),
            reference: fine.clone(),
            reference_name: "exact pdf 12(x−0.5)²".into(),
        }
    };
    let title = |what: &str| {
        format!(
            "{what}: f1 after {} mutations (one run each, expected-values recording)",
            p.panel_mutations
        )
    };
    let fig27 = save_histograms(
        &dir,
        "slide27",
        &title("Slide 27"),
        &[panel("mutate1"), panel("mix")],
        2,
    )?;
    let fig28 = save_histograms(&dir, "slide28", &title("Slide 28"), &[panel("mutate2")], 1)?;
    report.heading("Slides 27 and 28");
    report.figure(&fig27, "slide 27: mutate1 alone and the mix");
    report.figure(&fig28, "slide 28: mutate2 alone");
    Ok(())
}

/// L1 error against run time and mutations, with their 95% bands, and the
/// strategies' table.
fn error_curves(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut time_chart = LineChart::new(
        format!(
            "L1 error of f1 histograms vs run time (mean of {} runs, 95% band)",
            p.runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut steps_chart = LineChart::new(
        format!(
            "L1 error of f1 histograms vs mutations (mean of {} runs, 95% band)",
            p.runs
        ),
        "mutations",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    for s in &a.strategies {
        let mean = &s.curve;
        time_chart = time_chart.line(Line::mean_vs_time(label(p, &s.strategy), mean));
        steps_chart = steps_chart.line(Line::mean_vs_steps(label(p, &s.strategy), mean));
        report.series(&format!("error_vs_time:{}", s.strategy), &vs_time(mean));
        report.series(
            &format!("error_vs_mutations:{}", s.strategy),
            &vs_steps(mean),
        );
    }
    let fig_time = time_chart.save(&dir, "l1_vs_time")?;
    let fig_steps = steps_chart.save(&dir, "l1_vs_mutations")?;
    report.heading("Error against run time and mutations");
    report.figures_side_by_side(&[
        (fig_time, "L1 error vs run time of one chain".into()),
        (fig_steps, "L1 error vs mutations".into()),
    ]);
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| {
            let acc: Vec<String> = s
                .acceptance_by_kind
                .iter()
                .map(|(kind, r)| format!("{kind}: {r:.3}"))
                .collect();
            let (ess, rate) = (s.histogram_ess_per_mutation, s.mutations_per_second);
            vec![
                label(p, &s.strategy),
                show(s.l1_at_panel_mutations),
                show(s.l1_final),
                acc.join(", "),
                num(rate),
                num(ess * 1e6),
                num(ess * rate),
            ]
        })
        .collect();
    report.table(
        &[
            "strategy",
            &format!("L1 at {} (mean ± 95%)", p.panel_mutations),
            &format!("L1 at {} (mean ± 95%)", p.mutations),
            "acceptance per mutation",
            "mutations/s (one chain)",
            "histogram ESS per 10⁶ mutations",
            "histogram ESS/s",
        ],
        &rows,
    );
    Ok(())
}

/// How chains started apart mixed.
fn mixing(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    let rows: Vec<Vec<String>> = a
        .strategies
        .iter()
        .map(|s| mixing_row(label(p, &s.strategy), &s.mixing, p.error_bins))
        .collect();
    report.heading("Mixing: chains started apart");
    report.table(&MIXING_HEADERS, &rows);
    report.text(&mixing_text(&a.strategies[0].mixing));
}

/// Slide 22's mix-ratio sweep.
fn sweep(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let mut sweep_time = LineChart::new(
        format!(
            "Mix-ratio sweep: L1 error vs run time (mean of {} runs)",
            p.sweep_runs
        ),
        "run time of one chain (s)",
        format!("L1 error, {} bins", p.error_bins),
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut final_sweep = Vec::new();
    let mut band = Vec::new();
    for s in &a.sweep {
        let pu = s.p_uniform;
        sweep_time = sweep_time.line(Line::new(format!("P(mutate1) = {pu}"), vs_time(&s.curve)));
        let last = s.l1_final;
        final_sweep.push((pu, last.value));
        band.push((pu, last.lo.max(last.value / 20.0), last.hi));
    }
    let fig_sweep_time = sweep_time.save(&dir, "sweep_l1_vs_time")?;
    let fig_sweep = LineChart::new(
        format!(
            "Mix-ratio sweep: L1 error after {} mutations",
            p.sweep_mutations
        ),
        "probability of mutate1 in the mix",
        "mean L1 error (95% band)",
    )
    .log_y()
    .line(
        Line::new("mean L1 error", final_sweep.clone())
            .with_band(band)
            .markers(),
    )
    .save(&dir, "sweep_l1_vs_ratio")?;
    report.series("sweep_l1_vs_ratio", &final_sweep);

    report.heading("Mix-ratio sweep (slide 22)");
    report.figures_side_by_side(&[
        (fig_sweep, "L1 after the sweep's runs vs mix ratio".into()),
        (fig_sweep_time, "L1 vs run time for each ratio".into()),
    ]);
    let rows: Vec<Vec<String>> = a
        .sweep
        .iter()
        .map(|s| vec![num(s.p_uniform), show(s.l1_final), num(s.acceptance)])
        .collect();
    report.table(
        &[
            "P(mutate1)",
            &format!("L1 at {} (mean ± 95%)", p.sweep_mutations),
            "acceptance",
        ],
        &rows,
    );
    Ok(())
}

/// When the mix beats mutate1: both targets, both recordings.
fn regime(run: &RunOf<MutateMix>, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    report.heading("When does the mix beat mutate1? (slide 27's regime)");
    report.text(&format!(
        "L1 error at {n} mutations ({b} bins, mean ± 95% over {r} runs) of the three strategies on f1 and \
         on a narrow bump exp(−(x − 0.5)²/(2σ²)), σ = {s}, with slide 13's plain recording (the state \
         after each step) and slide 15's expected values. On the bump nearly every uniform proposal \
         lands where f ≈ 0 and is rejected, so mutate1 alone barely moves; on f1 most of the mass is \
         near the ends, where uniform proposals are often accepted, and expected values record every \
         rejected proposal too.",
        n = p.panel_mutations,
        b = p.error_bins,
        r = p.regime_runs,
        s = p.bump_sigma
    ));
    let mut rows = Vec::new();
    for shape in [Shape::F1, Shape::Bump] {
        for recording in [Recording::Visited, Recording::ExpectedValues] {
            let mut row = vec![
                match shape {
                    Shape::F1 => "f1 = (x − 0.5)²".to_string(),
                    Shape::Bump => format!("bump, σ = {}", p.bump_sigma),
                },
                match recording {
                    Recording::Visited => "plain (slide 13)".to_string(),
                    Recording::ExpectedValues => "expected values (slide 15)".to_string(),
                },
            ];
            for (key, _) in strategies(p) {
                row.push(show(a.cell(shape, recording, key)));
            }
            rows.push(row);
        }
    }
    let h: Vec<String> = strategies(p).iter().map(|(k, _)| label(p, k)).collect();
    report.table(&["target", "recording", &h[0], &h[1], &h[2]], &rows);
}
