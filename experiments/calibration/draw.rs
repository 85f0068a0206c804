//! The calibration page: how the simulations were made, the coverage table
//! and its figures, the claim rules' false rates, and the experiments'
//! replicate counts, one function per section.

use metro::error::Result;
use metro::experiment::RunOf;
use metro::plot::{Corner, Line, LineChart};
use metro::report::Report;
use metro::stats::calibration::{self, BAND_HI, BAND_LO, ClaimKind, Kind, Verdicts};
use metro::verdict::Status;

use super::analyse::Analysis;
use super::{Calibration, ClaimCell, Measurements, Params, pct, pct_ci, stand_in};

/// ✅ in the band, ❌ outside it, ⚠️ undecided, from the Clopper–Pearson
/// interval of the coverage.
fn mark(s: Status) -> &'static str {
    match s {
        Status::Holds => "✅",
        Status::Fails => "❌",
        Status::Unresolved => "⚠️",
    }
}

/// A claim kind's name in a figure's legend.
fn short(kind: ClaimKind) -> String {
    match kind {
        ClaimKind::Above => "ratio > 1".into(),
        ClaimKind::Equals => "ratio = 1 ± tolerance".into(),
        ClaimKind::Differs => "ratio ≠ 1 ± tolerance".into(),
        ClaimKind::Every(k) => format!("every one of {k}"),
        ClaimKind::Any(k) => format!("some one of {k}"),
        ClaimKind::AnyUncorrected(k) => format!("some one of {k}, uncorrected"),
        ClaimKind::EfficiencyAbove => "efficiency ratio > 1".into(),
    }
}

/// A chart's x range from `x0` to `x1` widened by `share` of itself on the
/// right (on the log scale when `log`), so the legend can sit beside the
/// curves.
fn room(x0: f64, x1: f64, log: bool, share: f64) -> f64 {
    if log {
        10f64.powf(x1.log10() + share * (x1.log10() - x0.log10()))
    } else {
        x1 + share * (x1 - x0)
    }
}

/// The corner of `chart` whose legend box would hide the fewest points of
/// its lines (sampled along each segment), for charts whose curves may lie
/// anywhere.
fn legend_corner(chart: &LineChart) -> Corner {
    let axis = |v: f64, log: bool| if log { v.log10() } else { v };
    let pts: Vec<Vec<(f64, f64)>> = chart
        .lines
        .iter()
        .map(|l| {
            l.points
                .iter()
                .map(|&(x, y)| (axis(x, chart.log_x), axis(y, chart.log_y)))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect()
        })
        .collect();
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let pad = 0.04 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let (x0, x1) = span(&mut pts.iter().flatten().map(|p| p.0));
    let (y0, y1) = span(
        &mut pts
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain(
                chart
                    .lines
                    .iter()
                    .flat_map(|l| l.band.iter().flat_map(|b| [b.1, b.2])),
            )
            .chain(chart.hlines.iter().map(|h| h.0)),
    );
    let labels = chart
        .lines
        .iter()
        .map(|l| l.name.chars().count())
        .chain(chart.hlines.iter().map(|h| h.1.chars().count()));
    let entries = chart.lines.len() + chart.hlines.len();
    // The legend's size as a share of the plotting area (about 800 × 440
    // pixels, 14-pixel labels).
    let w = ((labels.max().unwrap_or(0) as f64 * 7.5 + 50.0) / 800.0).min(0.9);
    let h = ((entries as f64 * 20.0 + 16.0) / 440.0).min(0.9);
    let hidden = |right: bool, upper: bool| {
        let inside = |x: f64, y: f64| {
            let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
            (if right { u >= 1.0 - w } else { u <= w })
                && (if upper { v >= 1.0 - h } else { v <= h })
        };
        pts.iter()
            .map(|line| {
                line.windows(2)
                    .map(|s| {
                        (0..=20)
                            .filter(|&k| {
                                let t = k as f64 / 20.0;
                                inside(
                                    s[0].0 + t * (s[1].0 - s[0].0),
                                    s[0].1 + t * (s[1].1 - s[0].1),
                                )
                            })
                            .count()
                    })
                    .sum::<usize>()
                    + line.iter().filter(|p| inside(p.0, p.1)).count()
            })
            .sum::<usize>()
    };
    [
        (Corner::LowerRight, true, false),
        (Corner::UpperRight, true, true),
        (Corner::LowerLeft, false, false),
        (Corner::UpperLeft, false, true),
    ]
    .into_iter()
    .min_by_key(|&(_, r, u)| hidden(r, u))
    .map_or(Corner::UpperRight, |c| c.0)
}

pub fn draw(run: &RunOf<Calibration>, a: &Analysis, report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let band = format!("{}–{}%", pct(BAND_LO), pct(BAND_HI));
    intro(p, &band, report);
    coverage_tables(m, a, report);
    coverage_figures(m, a, &band, report)?;
    claim_rules(p, m, a, report)?;
    replicate_counts(m, report);
    Ok(())
}

/// How the simulated experiments are made.
fn intro(p: &Params, band: &str, report: &mut Report) {
    report.text(&format!(
        "Each cell of the coverage table is {e} simulated experiments with a known truth: n runs per \
         group drawn from the distribution, the interval computed exactly as the experiments compute it, \
         and the share of experiments whose 95% interval contains the truth, with its Clopper–Pearson \
         interval. A nominal 95% interval should cover {band} (✅: the whole interval of the coverage in \
         the band, ❌: wholly outside, ⚠️: undecided). Per-run values have mean 1: log-normal exp(σz − σ²/2) \
         (a per-run MSE that varies by a factor), χ²₁ (the squared error of one run of a Gaussian \
         estimator), or normal; a ratio compares two independent groups with the same mean, so its truth \
         is 1. Curves run from {c0} to {c1} steps ({pd} checkpoints per decade) with MSE = c·f_r/t: \
         \"MSE ∝ f_r/t\" curves differ between runs only by the log-normal factor f_r, \"running mean\" \
         curves are running means of normal draws (χ²₁-tailed, correlated along the run, as a Monte Carlo \
         estimator's), times f_r; run times vary by {tr} between runs and {tj} between checkpoints (log \
         standard deviations, as measured on the `integration` report). Efficiencies are fitted over \
         the last decade, time slopes too, steps slopes from {sf} steps.",
        e = p.experiments,
        c0 = calibration::CURVE_STEPS.0,
        c1 = calibration::CURVE_STEPS.1,
        pd = calibration::CURVE_STEPS.2,
        tr = calibration::TIMING_RUN,
        tj = calibration::TIMING_JITTER,
        sf = calibration::SLOPE_FROM,
    ));
}

/// The coverage table of the kinds over runs, then of the proportions.
fn coverage_tables(m: &Measurements, a: &Analysis, report: &mut Report) {
    report.heading("Coverage of each interval kind");
    for props in [false, true] {
        let kinds: Vec<Kind> = Kind::ALL
            .into_iter()
            .filter(|&k| (k == Kind::Proportion) == props)
            .collect();
        let mut sizes: Vec<usize> = kinds.iter().flat_map(|&k| m.sizes(k)).collect();
        sizes.sort_unstable();
        sizes.dedup();
        if sizes.is_empty() {
            continue;
        }
        let mut headers: Vec<String> = vec!["interval".into(), "data".into(), "domain".into()];
        let what = if props { "trials" } else { "n" };
        headers.extend(
            sizes
                .iter()
                .map(|n| format!("{what} = {n}: coverage % [95%]")),
        );
        headers.push("misses below / above the truth, all n".into());
        let mut rows = Vec::new();
        for &kind in &kinds {
            for dist in m.dists(kind) {
                let mut row = vec![
                    format!("{} (`{}`)", kind.label(), kind.api()),
                    dist.label(),
                    String::new(),
                ];
                let mut domain = Vec::new();
                let (mut low, mut high, mut total) = (0u64, 0u64, 0u64);
                for &n in &sizes {
                    match a.cell(kind, &dist, n) {
                        Some(c) => {
                            let e = c.estimate;
                            row.push(format!(
                                "{} {}",
                                pct_ci(&e),
                                mark(e.within(BAND_LO, BAND_HI).status)
                            ));
                            domain.push(c.in_domain);
                            low += c.low_misses;
                            high += c.high_misses;
                            total += c.total;
                        }
                        None => row.push("—".into()),
                    }
                }
                row[2] = if domain.iter().all(|&d| d) {
                    "yes".into()
                } else if domain.iter().any(|&d| d) {
                    "at larger n".into()
                } else {
                    "no".into()
                };
                row.push(format!(
                    "{}% / {}%",
                    pct(low as f64 / total as f64),
                    pct(high as f64 / total as f64)
                ));
                rows.push(row);
            }
        }
        let hdr: Vec<&str> = headers.iter().map(String::as_str).collect();
        report.table(&hdr, &rows);
    }
    report.text(&format!(
        "\"Misses below\": the whole interval lies below the truth (it underestimates); \"above\": over. \
         A nominal interval misses 2.5% each way. The domains: {}.",
        Kind::ALL
            .into_iter()
            .map(|k| format!("{}: {}", k.label(), calibration::domain(k)))
            .collect::<Vec<_>>()
            .join("; ")
    ));
}

/// Coverage against n, one figure per kind.
fn coverage_figures(m: &Measurements, a: &Analysis, band: &str, report: &mut Report) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let mut figs = Vec::new();
    for kind in Kind::ALL {
        let sizes = m.sizes(kind);
        if sizes.is_empty() {
            continue;
        }
        let (x0, x1) = (sizes[0] as f64, sizes[sizes.len() - 1] as f64);
        let (x0, x1) = if x0 == x1 {
            (x0 / 1.5, x1 * 1.5)
        } else {
            (x0, x1)
        };
        // The band runs on past the last n: room for the legend.
        let x1 = room(x0, x1, kind == Kind::Proportion, 0.7);
        let mut chart = LineChart::new(
            format!("Coverage: {}", kind.label()),
            if kind == Kind::Proportion {
                "trials n"
            } else {
                "runs per group n"
            },
            "coverage of the nominal 95% interval (%)",
        )
        .line(
            Line::new(
                format!("nominal 95%, band {band}"),
                vec![(x0, 95.0), (x1, 95.0)],
            )
            .with_band(vec![
                (x0, 100.0 * BAND_LO, 100.0 * BAND_HI),
                (x1, 100.0 * BAND_LO, 100.0 * BAND_HI),
            ]),
        );
        for dist in m.dists(kind) {
            let pts: Vec<(f64, f64, f64, f64)> = sizes
                .iter()
                .filter_map(|&n| a.cell(kind, &dist, n))
                .map(|c| {
                    let e = c.estimate;
                    (c.n as f64, 100.0 * e.value, 100.0 * e.lo, 100.0 * e.hi)
                })
                .collect();
            let outside: Vec<String> = sizes
                .iter()
                .filter(|&&n| !calibration::in_domain(kind, &dist, n))
                .map(|n| n.to_string())
                .collect();
            let name = if outside.is_empty() {
                dist.label()
            } else if outside.len() == sizes.len() {
                format!("{} (outside domain)", dist.label())
            } else {
                format!(
                    "{} (outside domain at n = {})",
                    dist.label(),
                    outside.join(", ")
                )
            };
            report.series(
                &format!("coverage:{}:{}", kind.api(), dist.label()),
                &pts.iter().map(|q| (q.0, q.1)).collect::<Vec<_>>(),
            );
            let mut line = Line::new(name, pts.iter().map(|q| (q.0, q.1)).collect()).markers();
            if !sizes
                .iter()
                .any(|&n| calibration::in_domain(kind, &dist, n))
            {
                line = line.dashed();
            }
            chart = chart.line(line);
        }
        if kind == Kind::Proportion {
            chart = chart.log_x();
        }
        let corner = legend_corner(&chart);
        chart = chart.legend_at(corner);
        let stem = format!("coverage_{}", format!("{kind:?}").to_lowercase());
        figs.push((
            chart.save(&dir, &stem)?,
            format!("coverage of {} against n", kind.label()),
        ));
    }
    report.text(
        "In the figures, solid lines are distributions inside the kind's domain and dashed lines \
         those outside it; the shaded band is where a 95% interval should be.",
    );
    for pair in figs.chunks(2) {
        report.figures_side_by_side(pair);
    }
    Ok(())
}

/// False holds, false fails and decisions with a margin, by claim rule.
fn claim_rules(p: &Params, m: &Measurements, a: &Analysis, report: &mut Report) -> Result<()> {
    report.heading("False holds and false fails of each claim rule");
    let s = &m.setup;
    report.text(&format!(
        "Each simulated claim compares ratios of means of two independent groups of n runs ({}) with \
         1, or efficiency ratios of two methods' curves ({}). **False holds**: the claim false, as near \
         to true as it gets (one part's true ratio exactly 1; for \"every\" the other parts true by the \
         margin, for \"some\" every part at 1; for equals/differs the truth on the band's edge 1 + {}): \
         the share that says \"holds\". **False fails**: the claim true, as near to false as it gets \
         (for \"every\" each part at 1, for \"some\" one part at 1 and the others false by the margin): \
         the share that says \"fails\". Both should be at most 2.5%, one side of a 95% interval. \
         **True by the margin**: every true part {}× past its threshold (equals: the truth at the band's \
         centre): how often the claim is decided at all. {} simulated claims per cell; the replicate \
         counts are those of the experiments' full runs up to {}.",
        s.data.label(),
        s.curve.label(),
        s.tolerance,
        s.margin,
        p.claim_experiments,
        p.claim_max_n
    ));
    let share = |v: &Verdicts, k: u64| pct(k as f64 / v.total() as f64);
    let rows: Vec<Vec<String>> = a
        .rule_cells
        .iter()
        .map(|r| {
            let v = &m.claim(r.kind, r.n).expect("a simulated cell").margin;
            vec![
                r.kind.label(),
                r.n.to_string(),
                pct_ci(&r.false_holds),
                pct_ci(&r.false_fails),
                format!(
                    "{} / {} / {}",
                    share(v, v.holds),
                    share(v, v.unresolved),
                    share(v, v.fails)
                ),
            ]
        })
        .collect();
    report.table(
        &[
            "claim rule",
            "n per group",
            "false holds % [95%]",
            "false fails % [95%]",
            &format!("true by {}×: holds / unresolved / fails %", s.margin),
        ],
        &rows,
    );
    rule_figures(p, m, report)
}

/// The claim rules' shares of false holds, false fails and decisions with
/// a margin, against n.
fn rule_figures(p: &Params, m: &Measurements, report: &mut Report) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let ns = m.claim_sizes();
    let mut cfigs = Vec::new();
    for (stem, title, y, pick) in [
        (
            "false_holds",
            "False holds: the claim false, its truth on the threshold",
            "claims that hold (%)",
            (|c: &ClaimCell| (c.false_holds.holds, c.false_holds.total()))
                as fn(&ClaimCell) -> (u64, u64),
        ),
        (
            "false_fails",
            "False fails: the claim true, its truth on the threshold",
            "claims that fail (%)",
            |c: &ClaimCell| (c.false_fails.fails, c.false_fails.total()),
        ),
        (
            "decided_with_margin",
            "Claims true by the margin that hold",
            "claims that hold (%)",
            |c: &ClaimCell| (c.margin.holds, c.margin.total()),
        ),
    ] {
        let mut chart = LineChart::new(title, "runs per group n", y);
        for kind in m.claim_kinds() {
            if stem == "decided_with_margin" && matches!(kind, ClaimKind::AnyUncorrected(_)) {
                // True by the margin, the old rule holds as often as one
                // part alone does.
                continue;
            }
            let pts: Vec<(f64, f64)> = ns
                .iter()
                .filter_map(|&n| m.claim(kind, n))
                .map(|c| {
                    let (k, t) = pick(c);
                    (c.n as f64, 100.0 * k as f64 / t as f64)
                })
                .collect();
            report.series(&format!("{stem}:{}", kind.label()), &pts);
            let mut line = Line::new(short(kind), pts).markers();
            if matches!(kind, ClaimKind::AnyUncorrected(_)) {
                line = line.dashed();
            }
            chart = chart.line(line);
        }
        // Reference lines that run on past the last n: room for the legend.
        if let (Some(&a), Some(&b)) = (ns.first(), ns.last()) {
            let (x0, x1) = (
                a as f64,
                room(a as f64, (b as f64).max(a as f64 + 1.0), false, 0.5),
            );
            let (y, label) = if stem == "decided_with_margin" {
                (50.0, "half of the claims")
            } else {
                (2.5, "nominal 2.5%")
            };
            chart = chart.line(Line::new(label, vec![(x0, y), (x1, y)]).dashed());
        }
        if stem != "decided_with_margin" {
            chart = chart.hline(
                100.0 * p.false_rate_limit,
                format!("limit {}%", pct(p.false_rate_limit)),
            );
        }
        let corner = legend_corner(&chart);
        chart = chart.legend_at(corner);
        cfigs.push((chart.save(&dir, stem)?, title.to_string()));
    }
    report.figures_side_by_side(&cfigs[..2]);
    report.figure(&cfigs[2].0, &cfigs[2].1);
    Ok(())
}

/// The replicate counts of every experiment, with the coverage and worst
/// false holds measured at them.
fn replicate_counts(m: &Measurements, report: &mut Report) {
    let ns = m.claim_sizes();
    report.heading("The replicate counts the experiments use");
    let sizes_all: Vec<usize> = {
        let mut v: Vec<usize> = Kind::ALL.iter().flat_map(|&k| m.sizes(k)).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let rows: Vec<Vec<String>> = m
        .replicates
        .iter()
        .map(|r| {
            let worst = stand_in(&ns, r.full).map_or("not simulated".to_string(), |at| {
                let w = m
                    .claim_kinds()
                    .into_iter()
                    .filter(|k| !matches!(k, ClaimKind::AnyUncorrected(_)))
                    .filter_map(|k| m.claim(k, at))
                    .map(|c| c.false_holds.holds as f64 / c.false_holds.total() as f64)
                    .fold(0.0f64, f64::max);
                format!(
                    "{}%{}",
                    pct(w),
                    if at == r.full {
                        String::new()
                    } else {
                        format!(" (at n = {at})")
                    }
                )
            });
            let cov_at = stand_in(&sizes_all, r.full).map_or("—".into(), |at| {
                if at == r.full {
                    at.to_string()
                } else {
                    format!("{at} (largest below)")
                }
            });
            vec![
                format!("`{}`", r.experiment),
                format!("`{}`", r.parameter),
                r.full.to_string(),
                r.quick.to_string(),
                r.kinds
                    .iter()
                    .map(|k| k.label())
                    .collect::<Vec<_>>()
                    .join(", "),
                cov_at,
                worst,
            ]
        })
        .collect();
    report.table(
        &[
            "experiment",
            "parameter",
            "full run",
            "--quick",
            "interval kinds its claims use",
            "coverage measured at n",
            "worst false holds of a claim rule",
        ],
        &rows,
    );
    report.text(
        "Counts are read from each experiment's parameters; the interval kinds from its `judge`. \
         Proportions are judged with Clopper–Pearson over thousands of runs (`startup-bias`) or 10⁵–10⁶ \
         photon paths (`adaptive-photon`), where the table shows it in its band; the normal interval \
         (`interval::normal`) of `startup-bias`'s means over thousands of runs is not simulated here. \
         Replicate counts \
         above the largest simulated n are shown at that n: for the kinds in their domain coverage \
         only approaches 95% as n grows, but for skewed data outside it the table's largest n is \
         not a bound.",
    );
}
