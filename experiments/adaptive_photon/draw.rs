//! Draw: the speed-up against V_c on every metric, the family's table and
//! images, the θ member's images at equal time with per-point error maps,
//! the θ study's panels, `two-slits` and `open`. `draw` lists the
//! sections; each formats what the analysis holds.

use metro::curve::vs_time;
use metro::error::Result;
use metro::experiment::RunOf;
use metro::photon::metric::{BRIGHT_EXCLUDED, GLOBAL, PER_POINT, SCALE_FITTED};
use metro::plot::{Corner, Line, LineChart};
use metro::render::Filter;
use metro::report::{Report, num};

use super::analyse::{Analysis, Point, SceneStats};
use super::draw_scene::{exposure_of, method_table, save_png, scene_images};
use super::*;

/// A method's RMS error over runs against time, its 95% band.
fn curve_line(name: String, runs: &Runs) -> Line {
    Line::mean_vs_time(name, &runs.rms())
}

/// An error-vs-time panel (per-point metric) of some methods of a scene,
/// the reference's own error drawn as its own line.
fn panel(
    s: &SceneRuns,
    stats: &SceneStats,
    title: &str,
    lines: Vec<Line>,
    dir: &std::path::Path,
    stem: &str,
) -> Result<String> {
    let mut chart = LineChart::new(
        format!("{}: {title}", s.label().replace('`', "")),
        "run time of one run (s)",
        "per-point relative RMSE (RMS over runs, reference's own error taken out)",
    )
    .log_log()
    .legend_at(Corner::UpperRight)
    .hline(
        stats.reference_noise.value,
        "reference's own per-point rRMSE",
    );
    for l in lines {
        chart = chart.line(l);
    }
    chart.save(dir, stem)
}

pub fn draw(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<()> {
    intro(run, report);
    speedup_vs_vc(run, a, report)?;
    family_table(run, a, report);
    family_references(run, report)?;
    theta_member(run, a, report)?;
    adaptation(run, report)?;
    two_slits(run, a, report)?;
    open(run, a, report)
}

/// The scenes, the chain, the metrics and the run sizes.
fn intro(run: &RunOf<AdaptivePhoton>, report: &mut Report) {
    let (p, m) = (&run.params, &run.measurements);
    report.text(&format!(
        "**Scenes.** Every scene shares the camera room (a Cornell-like box, red and green side walls); the \
         {res}×{res} pixels' first camera hits are the measurement points. The `spot` family lights it through \
         a fixed square hole of side {hole} in the green wall from a lamp {d} behind it in a black corridor, \
         emitting uniformly into a cone aimed at the hole; the cone's half-angle sets V_c (the share of emitted \
         photons that pass the hole) and the lamp's radiance is the same in every cone (its power grows with the \
         cone), so every \
         member has the same image and the same concentration G = mean(Y²)/mean(Y)², and only V_c changes \
         (the old `slit` family shrank the hole instead, and G rose from 22 to 155 with it). A photon within \
         R = {r} of a point on the same surface contributes flux·ρ/π/(πR²); R is {rpx} pixel footprint \
         (median footprint side {fp}; the room is 1 wide). A photon path is a deterministic function of \
         u ∈ [0,1)^D (light choice, emission, then per diffuse bounce a Russian-roulette number and two \
         direction numbers; at most {b} bounces). V(u) = 1 if any photon of the path reaches any point.\n\n\
         **The chain.** Each iteration the uniform replica draws k fresh u_I; each counts towards \
         V̂_c = visible/all replica samples, and the first visible one is taken as the new state (replica \
         exchange); with none, every coordinate of the current u moves by ±ξ^(1/θ+1) (wrapped into [0,1)) and \
         the move is accepted iff the new path is visible. The current path's photons are recorded each \
         iteration, the sum scaled by V̂_c/N. Adaptive θ: θ ← θ + (A − target)/i from θ = 1. The paper has \
         k = 1; here k is sized so that every run's V̂_c rests on ≥ {vis} visible samples in expectation \
         (k = 1 at V_c = 1e-2, up to several hundred at 1e-5: an invisible sample costs one ray against the \
         hole, since a photon of a sealed black chamber that misses its opening is dead), and uniform tracing \
         traces ≥ {vis}/V_c paths. The start-up search for a visible first state is not counted in V̂_c \
         (stopping at the first visible sample biases it up). At the θ member the chains share their \
         replica's stream (common random numbers: run i of every variant has the same V̂_c), and one chain \
         runs with the paper's k = 1.\n\n\
         **Error** (`src/photon/metric.rs`), four metrics of the luminance at the points against the \
         reference: **per-point**, the root mean square over lit points of (Y − R)/R, each point weighted \
         alike (the primary metric: the paper's images are judged point by point); **bright-excluded**, the \
         relative RMSE over the lit points outside the bright set (the brightest points that hold half of \
         ΣR², the beam's spot on the floor); **scale-fitted**, the per-point metric after the best global \
         scale s·Y (what remains once V̂_c's error, a scale of the whole image, is out; it shrinks an estimate whose \
         per-point error is ≳ 1 towards zero, so it saturates near 1 for uniform tracing at small V_c and \
         its speed-ups there mean little); **global**, \
         RMSE/mean over every point (the old metric, decided by the spot). Lit points: reference luminance \
         ≥ 5% of the median point's. The reference's own error, estimated per point from {batches} \
         independent batches, is taken out of every squared error. **Efficiency** is 1/(MSE·t) fitted over \
         the last decade of each curve; the **speed-up** is the efficiency ratio adaptive/uniform with a \
         jackknife-t interval over runs. The **per-point speed-up** of a point is its (MSE·t) under uniform \
         tracing over that under the chain at the last checkpoint (MSE: mean over runs); its quartiles over \
         the lit points show how the gain is spread. **Run time** is the wall-clock time of one run on one \
         thread (the start search included; the methods' runs interleaved). **ESS**: the per-point \
         batch-means ESS ({eb} batches) in independent visible uniform paths, from {er} untimed re-runs of \
         uniform tracing and the adaptive chains the claims compare (same seeds, so the same paths, with the \
         bookkeeping on), V̂_c's binomial variance at the reference's V_c.\n\n\
         **Run sizes.** A uniform run traces max(visible_per_run/V_c, the paths that take a chain run's time by \
         a fixed cost model) paths; the time ratio each member got is in the table.",
        res = p.resolution,
        hole = metro::render::quad_scene::SPOT_HOLE,
        d = metro::render::quad_scene::SPOT_DISTANCE,
        r = num(m.radius),
        rpx = num(p.radius_px),
        fp = num(m.footprint),
        b = photon::MAX_BOUNCES,
        vis = p.visible_per_run,
        batches = p.reference_batches,
        eb = p.ess_batches,
        er = p.ess_runs,
    ));
}

/// The speed-up against V_c on every metric, beside the per-point
/// efficiencies behind it.
fn speedup_vs_vc(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<()> {
    report.heading("Speed-up against visibility (the `spot` family)");
    let fig_speedup = speedup_chart(run, a, report)?;
    let fig_eff = efficiency_chart(a, report)?;
    report.figures_side_by_side(&[
        (
            fig_speedup,
            "speed-up against V_c on every metric, log–log, fitted slopes in the legend".into(),
        ),
        (fig_eff, "the per-point efficiencies behind it".into()),
    ]);
    Ok(())
}

/// The speed-up on every metric against V_c, its curves saved as series.
fn speedup_chart(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<String> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let points = &a.points;
    let line_of = |f: &dyn Fn(&Point) -> Estimate| -> Vec<(f64, f64)> {
        points.iter().map(|pt| (pt.vc.value, f(pt).value)).collect()
    };
    let band = |f: &dyn Fn(&Point) -> Estimate| -> Vec<(f64, f64, f64)> {
        points
            .iter()
            .filter(|pt| f(pt).lo.is_finite() && f(pt).hi.is_finite())
            .map(|pt| (pt.vc.value, f(pt).lo.max(1e-3), f(pt).hi))
            .collect()
    };
    let median_line: Vec<(f64, f64)> = points
        .iter()
        .zip(&a.members)
        .map(|(pt, x)| (pt.vc.value, x.point_speedup_quartiles.1))
        .collect();
    let quartile_band: Vec<(f64, f64, f64)> = points
        .iter()
        .zip(&a.members)
        .map(|(pt, x)| {
            let q = x.point_speedup_quartiles;
            (pt.vc.value, q.0.max(1e-3), q.2)
        })
        .collect();
    let (slopes, slope_known) = (&a.slopes, a.slope_per_point_known);
    let own = |k: usize| move |pt: &Point| pt.speedup[k];
    let fig_speedup = LineChart::new(
        "Speed-up of adaptive MCMC over uniform photon tracing against V_c",
        "V_c (fraction of uniform photon paths that are visible)",
        "efficiency ratio adaptive / uniform",
    )
    .log_log()
    .legend_at(Corner::UpperRight)
    .hline(p.speedup_target, format!("{}×", p.speedup_target))
    .hline(1.0, "1× (equal efficiency)")
    .line(
        Line::new(
            format!(
                "per-point metric (slope {}), 95% band",
                num(slopes[PER_POINT].value)
            ),
            line_of(&own(PER_POINT)),
        )
        .with_band(band(&own(PER_POINT)))
        .markers(),
    )
    .line(
        Line::new(
            "median per-point speed-up, quartile band",
            median_line.clone(),
        )
        .with_band(quartile_band)
        .dashed(),
    )
    .line(
        Line::new(
            format!(
                "bright-excluded (slope {})",
                num(slopes[BRIGHT_EXCLUDED].value)
            ),
            line_of(&own(BRIGHT_EXCLUDED)),
        )
        .markers(),
    )
    .line(
        Line::new(
            format!("scale-fitted (slope {})", num(slopes[SCALE_FITTED].value)),
            line_of(&own(SCALE_FITTED)),
        )
        .dashed(),
    )
    .line(
        Line::new(
            format!("global rRMSE (slope {})", num(slopes[GLOBAL].value)),
            line_of(&own(GLOBAL)),
        )
        .dashed()
        .markers(),
    )
    .line(
        Line::new(
            format!("per-point, V_c known (slope {})", num(slope_known.value)),
            line_of(&|pt| pt.known[PER_POINT]),
        )
        .dashed(),
    )
    .save(&dir, "speedup_vs_vc")?;
    for k in 0..metric::NAMES.len() {
        let name = metric_name(k);
        report.series(&format!("speedup_vs_vc:{name}"), &line_of(&own(k)));
        report.series(
            &format!("speedup_vs_vc:{name}:lo"),
            &points
                .iter()
                .map(|pt| (pt.vc.value, pt.speedup[k].lo))
                .collect::<Vec<_>>(),
        );
        report.series(
            &format!("speedup_vs_vc:{name}:hi"),
            &points
                .iter()
                .map(|pt| (pt.vc.value, pt.speedup[k].hi))
                .collect::<Vec<_>>(),
        );
    }
    report.series(
        "speedup_vs_vc:per-point:known_vc",
        &line_of(&|pt| pt.known[PER_POINT]),
    );
    report.series("speedup_vs_vc:median_point", &median_line);
    Ok(fig_speedup)
}

/// The efficiencies themselves (per-point metric) against V_c.
fn efficiency_chart(a: &Analysis, report: &mut Report) -> Result<String> {
    let dir = report.dir().to_path_buf();
    let points = &a.points;
    let eff = |f: &dyn Fn(&(f64, f64, f64)) -> f64| -> Vec<(f64, f64)> {
        points
            .iter()
            .zip(&a.members)
            .map(|(pt, x)| (pt.vc.value, f(&x.efficiency)))
            .collect()
    };
    let (eu, ea, ek) = (eff(&|e| e.0), eff(&|e| e.1), eff(&|e| e.2));
    let fig_eff = LineChart::new(
        "Per-point efficiency 1/(MSE·t) against V_c",
        "V_c",
        "efficiency (1 / (per-point rel. MSE · s))",
    )
    .log_log()
    .legend_at(Corner::LowerRight)
    .line(Line::new("uniform photon tracing", eu.clone()).markers())
    .line(Line::new("adaptive MCMC (estimated V_c)", ea.clone()).markers())
    .line(
        Line::new("adaptive MCMC, V_c known (diagnostic)", ek.clone())
            .dashed()
            .markers(),
    )
    .save(&dir, "efficiency_vs_vc")?;
    report.series("efficiency_vs_vc:uniform", &eu);
    report.series("efficiency_vs_vc:adaptive", &ea);
    report.series("efficiency_vs_vc:adaptive_known_vc", &ek);
    Ok(fig_eff)
}

/// The family's table: set-up, run sizes and every speed-up per member.
fn family_table(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) {
    let p = &run.params;
    let rows: Vec<Vec<String>> = a
        .members
        .iter()
        .zip(&a.points)
        .map(|(x, pt)| {
            let q = x.point_speedup_quartiles;
            vec![
                num(x.vc_target.unwrap_or(f64::NAN)),
                format!("{:.2}°", x.cone_degrees.unwrap_or(f64::NAN)),
                pt.vc.show(),
                x.vc_reference.show(),
                num(x.g),
                format!("{} / {}", x.lit_points, x.bright_points),
                x.uniform_per_iteration.to_string(),
                format!(
                    "{} / {}",
                    num(x.uniform_paths as f64),
                    num(x.chain_iterations as f64)
                ),
                format!(
                    "{} / {}",
                    num(x.visible_per_run.0),
                    num(x.visible_per_run.1)
                ),
                num(x.time_ratio_chain_over_uniform),
                num(x.cost_iteration_over_path),
                pt.speedup[PER_POINT].show(),
                format!("{} [{}, {}]", num(q.1), num(q.0), num(q.2)),
                pt.speedup[BRIGHT_EXCLUDED].show(),
                pt.speedup[SCALE_FITTED].show(),
                pt.speedup[GLOBAL].show(),
                num(x.global_cap),
                pt.known[PER_POINT].show(),
            ]
        })
        .collect();
    report.table(
        &[
            "target V_c",
            "cone half-angle",
            "V_c (runs, Clopper–Pearson)",
            "V_c (reference, aimed)",
            "G",
            "lit / bright points",
            "k (replica samples per iteration)",
            "uniform paths / chain iterations per run",
            "visible V_c samples per run: uniform / chain",
            "time chain / uniform (run)",
            "cost of an iteration / a uniform path",
            "speed-up, per-point",
            "per-point speed-up: median [quartiles]",
            "speed-up, bright-excluded",
            "speed-up, scale-fitted",
            "speed-up, global",
            "global cap k_u·c_u·k/(G·c_c)",
            "speed-up, per-point, V_c known",
        ],
        &rows,
    );
    report.text(&format!(
        "{runs} runs of each method per member. The global metric's cap: a relative error ε of V̂_c scales the \
         whole image and adds ε²·G to the squared global error, ε² ≈ 1/(k·N·V_c) after N iterations with k replica \
         samples each, while uniform tracing's squared global error is k_u/(visible paths) (k_u measured); so \
         once V̂_c's error dominates the chain's global error, its speed-up tends to k_u·c_u·k/(G·c_c), c the cost \
         of a path and of an iteration: V_c cancels, which is why the global metric cannot show the paper's \
         trend whatever the mutations do. The per-point metric weighs the spot's few points as any other, and \
         the scale-fitted one removes V̂_c's error altogether. Time slopes and the rest per method: the tables \
         of the θ member below and `results.json`.",
        runs = p.runs
    ));
}

/// The family's references, at one exposure: the same image, by construction.
fn family_references(run: &RunOf<AdaptivePhoton>, report: &mut Report) -> Result<()> {
    let m = &run.measurements;
    let dir = report.dir().to_path_buf();
    let exposure = exposure_of(&m.sweep[0].reference_image.to_film(Filter::Box));
    let mut refs = Vec::new();
    for s in &m.sweep {
        let film = s.reference_image.to_film(Filter::Box);
        refs.push((
            save_png(&film, &dir, &format!("{}_reference", s.tag), exposure, 2)?,
            format!(
                "V_c {}, cone {:.2}°, G {}",
                num(s.reference.vc),
                s.cone_degrees.unwrap_or(f64::NAN),
                num(s.reference.g)
            ),
        ));
    }
    report.text(
        "The family's references, all at the first one's exposure (the same image whatever V_c):",
    );
    report.images_side_by_side(&refs, 2 * m.sweep[0].reference_image.width);
    Ok(())
}

/// The θ member (slides 70–71): images, error maps, the θ study's panels.
fn theta_member(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let theta = run.measurements.theta_scene(p);
    let stats = &a.theta_scene;
    scene_images(report, theta, stats, p, &[UNIFORM, ADAPTIVE])?;
    report.heading(&format!("{}: error against time", theta.label()));
    let line = |key: &str, known: bool| {
        let mr = theta.get(key);
        curve_line(
            if known {
                format!("{}, V_c known", mr.label)
            } else {
                mr.label.clone()
            },
            &theta.runs(key, PER_POINT, known),
        )
    };
    let f1 = panel(
        theta,
        stats,
        "uniform vs adaptive",
        vec![
            line(UNIFORM, false).markers(),
            line(ADAPTIVE, false),
            line(ADAPTIVE, true).dashed(),
            line(PAPER_RATIO, false).dashed().markers(),
        ],
        &dir,
        "theta_uniform_vs_adaptive",
    )?;
    let mut fixed_lines = vec![line(ADAPTIVE, false)];
    for (i, &t) in p.fixed_thetas.iter().enumerate() {
        let l = line(&fixed_key(t), false).dashed();
        fixed_lines.push(if i % 2 == 1 { l.markers() } else { l });
    }
    let f2 = panel(
        theta,
        stats,
        "fixed θ vs adaptive (common uniform replica)",
        fixed_lines,
        &dir,
        "theta_fixed",
    )?;
    let f3 = panel(
        theta,
        stats,
        "target acceptance",
        vec![line(ADAPTIVE, false), line(ALT_TARGET, false).markers()],
        &dir,
        "theta_targets",
    )?;
    report.figures_side_by_side(&[
        (
            f1,
            "uniform vs adaptive (and the paper's one replica sample per iteration)".into(),
        ),
        (f2, "fixed θ".into()),
        (f3, "target acceptance".into()),
    ]);
    for mr in &theta.methods {
        report.series(
            &format!("error_vs_time:theta:{}", mr.key),
            &vs_time(&theta.runs(&mr.key, PER_POINT, false).rms()),
        );
    }
    method_table(report, theta, stats);
    Ok(())
}

/// θ and acceptance traces of the θ member's chains.
fn adaptation(run: &RunOf<AdaptivePhoton>, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let theta = run.measurements.theta_scene(p);
    report.heading("Adaptation: θ and acceptance over iterations");
    let mut theta_chart = LineChart::new(
        format!(
            "{}: mutation size θ (mean of runs)",
            theta.label().replace('`', "")
        ),
        "chain iterations",
        "θ (mean |Δ| = θ/(1+2θ))",
    )
    .log_log()
    .legend_at(Corner::LowerLeft);
    let mut acc_chart = LineChart::new(
        format!(
            "{}: acceptance of the adaptive chains' mutations (mean of runs)",
            theta.label().replace('`', "")
        ),
        "chain iterations",
        "acceptance rate since the previous checkpoint",
    )
    .log_x()
    .legend_at(Corner::MiddleRight)
    .hline(
        p.target_acceptance,
        format!("target {}", p.target_acceptance),
    )
    .hline(
        p.alt_target_acceptance,
        format!("target {}", p.alt_target_acceptance),
    );
    for (i, mr) in theta.chains().enumerate() {
        let n = mr.stats[0].chain.len();
        let mean_of = |f: &dyn Fn(&ChainPoint) -> Option<f64>| -> Vec<(f64, f64)> {
            (0..n)
                .filter_map(|k| {
                    let v: Vec<f64> = mr.stats.iter().filter_map(|s| f(&s.chain[k])).collect();
                    (!v.is_empty()).then(|| {
                        (
                            mr.stats[0].chain[k].iterations as f64,
                            metro::stats::mean(&v),
                        )
                    })
                })
                .collect()
        };
        let th = mean_of(&|c| Some(c.theta));
        let acc = mean_of(&|c| c.recent_acceptance);
        let style = |l: Line| if i % 2 == 1 { l.dashed() } else { l };
        theta_chart = theta_chart.line(style(Line::new(mr.label.clone(), th.clone())));
        if mr.key == ADAPTIVE || mr.key == ALT_TARGET {
            acc_chart = acc_chart.line(style(Line::new(mr.label.clone(), acc.clone()).markers()));
        }
        report.series(&format!("theta:{}", mr.key), &th);
        report.series(&format!("acceptance:{}", mr.key), &acc);
    }
    let f_theta = theta_chart.save(&dir, "theta_trace")?;
    let f_acc = acc_chart.save(&dir, "acceptance_trace")?;
    report.figures_side_by_side(&[
        (f_theta, "θ over iterations".into()),
        (
            f_acc,
            "acceptance since the previous checkpoint (fixed θ: see the table)".into(),
        ),
    ]);
    Ok(())
}

/// `two-slits`: the share of light 0 across runs.
fn two_slits(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let two = &run.measurements.two_slits;
    let stats = &a.two_slits;
    scene_images(report, two, stats, p, &[UNIFORM, ADAPTIVE, NO_RE])?;
    let share = |key: &str| -> Vec<(f64, f64)> {
        two.get(key)
            .stats
            .iter()
            .enumerate()
            .map(|(i, s)| (i as f64, s.counts.share_light0))
            .collect()
    };
    let f_share = LineChart::new(
        "two-slits: share of the chain's iterations on light 0, per run",
        "run",
        "share of iterations on light 0",
    )
    .legend_at(Corner::UpperRight)
    .hline(two.reference.share_light0, "reference")
    .line(Line::new("with replica exchange", share(ADAPTIVE)).markers())
    .line(
        Line::new("without replica exchange", share(NO_RE))
            .dashed()
            .markers(),
    )
    .save(&dir, "two_slits_share")?;
    report.series("share_light0:adaptive", &share(ADAPTIVE));
    report.series("share_light0:no_re", &share(NO_RE));
    let mut lines = Vec::new();
    for (i, mr) in two.methods.iter().enumerate() {
        let l = curve_line(mr.label.clone(), &two.runs(&mr.key, PER_POINT, false));
        lines.push(if i == 0 {
            l.markers()
        } else if i == 2 {
            l.dashed()
        } else {
            l
        });
    }
    let f_two = panel(
        two,
        stats,
        "replica exchange",
        lines,
        &dir,
        "two_slits_error_vs_time",
    )?;
    report.figures_side_by_side(&[
        (f_share, "the light-0 share of every run: without replica exchange each chain keeps the light it started with".into()),
        (f_two, "error against time".into()),
    ]);
    method_table(report, two, stats);
    Ok(())
}

/// `open`: V_c near 1.
fn open(run: &RunOf<AdaptivePhoton>, a: &Analysis, report: &mut Report) -> Result<()> {
    let p = &run.params;
    let dir = report.dir().to_path_buf();
    let open = &run.measurements.open;
    let stats = &a.open;
    scene_images(report, open, stats, p, &[UNIFORM, ADAPTIVE])?;
    let f_open = panel(
        open,
        stats,
        "V_c near 1",
        vec![
            curve_line(
                open.get(UNIFORM).label.clone(),
                &open.runs(UNIFORM, PER_POINT, false),
            )
            .markers(),
            curve_line(
                open.get(ADAPTIVE).label.clone(),
                &open.runs(ADAPTIVE, PER_POINT, false),
            ),
        ],
        &dir,
        "open_error_vs_time",
    )?;
    report.figure(&f_open, "open: error against time");
    method_table(report, open, stats);
    Ok(())
}
