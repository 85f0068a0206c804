//! Draw: the speed-up against V_c on every metric, the family's table and
//! images, the θ member's images at equal time with per-point error maps,
//! the θ study's panels, `two-slits` and `open`.

use metro::curve::{efficiency_ratio, vs_time};
use metro::error::{Error, Result};
use metro::experiment::RunOf;
use metro::photon::metric::{BRIGHT_EXCLUDED, GLOBAL, PER_POINT, SCALE_FITTED};
use metro::plot::{Corner, ERROR_MAP_BAR, ErrorMap, Line, LineChart, Strip, Tone};
use metro::render::{Film, Filter};
use metro::report::{Report, num};
use metro::stats::interval::{self, Estimate};

use super::judge::{Point, crossing, point_speedups, speedup_slope, sweep_points};
use super::*;

fn save_png(
    film: &Film,
    dir: &std::path::Path,
    stem: &str,
    exposure: f64,
    scale: usize,
) -> Result<String> {
    let name = format!("{stem}.png");
    film.save_png_scaled(dir.join(&name), exposure, scale as u32)
        .map_err(|e| Error::failed(format!("writing {name}: {e}")))?;
    Ok(name)
}

/// Exposure that puts the reference's 98th percentile at 0.8.
fn exposure_of(reference: &Film) -> f64 {
    let y: Vec<f64> = reference
        .pixels()
        .iter()
        .map(|&p| metro::render::luminance(p))
        .collect();
    let q = metro::stats::rank_quantile(&y, 0.98);
    if q > 0.0 { 0.8 / q } else { 1.0 }
}

/// A method's RMS error over runs against time, its 95% band.
fn curve_line(name: String, runs: &Runs) -> Line {
    Line::mean_vs_time(name, &runs.rms())
}

/// An error-vs-time panel (per-point metric) of some methods of a scene,
/// the reference's own error drawn as its own line.
fn panel(
    s: &SceneRuns,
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
        s.reference.noise(PER_POINT).value,
        "reference's own per-point rRMSE",
    );
    for l in lines {
        chart = chart.line(l);
    }
    chart.save(dir, stem)
}

pub fn draw(run: &RunOf<AdaptivePhoton>, _claims: &[Claim], report: &mut Report) -> Result<()> {
    let (p, m) = (&run.params, &run.measurements);
    let dir = report.dir().to_path_buf();
    let theta = m.theta_scene(p);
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

    // --- Speed-up against visibility.
    report.heading("Speed-up against visibility (the `spot` family)");
    let points = sweep_points(run);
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
    let quartiles: Vec<(f64, f64, f64)> = m
        .sweep
        .iter()
        .map(|s| point_speedups(s, ADAPTIVE))
        .collect();
    let median_line: Vec<(f64, f64)> = points
        .iter()
        .zip(&quartiles)
        .map(|(pt, q)| (pt.vc.value, q.1))
        .collect();
    let quartile_band: Vec<(f64, f64, f64)> = points
        .iter()
        .zip(&quartiles)
        .map(|(pt, q)| (pt.vc.value, q.0.max(1e-3), q.2))
        .collect();
    let slopes: Vec<Estimate> = (0..metric::NAMES.len())
        .map(|k| speedup_slope(run, k, false))
        .collect();
    let slope_known = speedup_slope(run, PER_POINT, true);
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

    // Efficiencies themselves (per-point metric).
    let eff = |key: &str, known: bool| -> Vec<(f64, f64)> {
        m.sweep
            .iter()
            .zip(&points)
            .map(|(s, pt)| {
                (
                    pt.vc.value,
                    s.runs(key, PER_POINT, known).efficiency().value,
                )
            })
            .collect()
    };
    let (eu, ea, ek) = (
        eff(UNIFORM, false),
        eff(ADAPTIVE, false),
        eff(ADAPTIVE, true),
    );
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
    report.figures_side_by_side(&[
        (
            fig_speedup,
            "speed-up against V_c on every metric, log–log, fitted slopes in the legend".into(),
        ),
        (fig_eff, "the per-point efficiencies behind it".into()),
    ]);

    let mut rows = Vec::new();
    let mut results = Vec::new();
    let mut caps = Vec::new();
    for ((s, pt), q) in m.sweep.iter().zip(&points).zip(&quartiles) {
        let (u, a) = (s.get(UNIFORM), s.get(ADAPTIVE));
        let secs = |x: &MethodRuns| metro::stats::median(&x.final_seconds());
        let (tu, ta) = (secs(u), secs(a));
        let up = u.stats[0].counts.uniform_samples;
        let it = a.stats[0].chain.last().map_or(0, |c| c.iterations);
        let vis = |x: &MethodRuns| {
            metro::stats::mean(
                &x.stats
                    .iter()
                    .map(|r| r.counts.uniform_visible as f64)
                    .collect::<Vec<_>>(),
            )
        };
        // The global metric's cap: uniform tracing's squared global error
        // times its visible paths (k_u), the chain's V̂_c error ε² ≈ 1/(n·V_c)
        // adding ε²·G: the speed-up tends to k_u·c_u/(G·c_c·n/N), with n/N the
        // replica samples per iteration.
        let finals = s.runs(UNIFORM, GLOBAL, false).final_errors();
        let k_u = metro::stats::mean(
            &finals
                .iter()
                .zip(&u.stats)
                .map(|(e, st)| e * e * st.counts.uniform_visible as f64)
                .collect::<Vec<_>>(),
        );
        let c_u = tu / up as f64;
        let c_c = ta / it.max(1) as f64;
        let cap = k_u * c_u * a.uniform_per_iteration as f64 / (s.reference.g * c_c);
        caps.push(cap);
        rows.push(vec![
            num(s.vc_target.unwrap_or(f64::NAN)),
            format!("{:.2}°", s.cone_degrees.unwrap_or(f64::NAN)),
            pt.vc.show(),
            s.reference.vc_interval().show(),
            num(s.reference.g),
            format!("{} / {}", s.lit, s.bright),
            a.uniform_per_iteration.to_string(),
            format!("{} / {}", num(up as f64), num(it as f64)),
            format!("{} / {}", num(vis(u)), num(vis(a))),
            num(ta / tu),
            num(c_c / c_u),
            pt.speedup[PER_POINT].show(),
            format!("{} [{}, {}]", num(q.1), num(q.0), num(q.2)),
            pt.speedup[BRIGHT_EXCLUDED].show(),
            pt.speedup[SCALE_FITTED].show(),
            pt.speedup[GLOBAL].show(),
            num(cap),
            pt.known[PER_POINT].show(),
        ]);
        results.push(serde_json::json!({
            "vc_target": s.vc_target,
            "cone_degrees": s.cone_degrees,
            "vc": pt.vc,
            "vc_reference": s.reference.vc_interval(),
            "g": s.reference.g,
            "lit_points": s.lit,
            "bright_points": s.bright,
            "uniform_per_iteration": a.uniform_per_iteration,
            "uniform_paths": up,
            "chain_iterations": it,
            "time_ratio_chain_over_uniform": ta / tu,
            "speedup": (0..metric::NAMES.len()).map(|k| (metric_name(k), pt.speedup[k])).collect::<std::collections::BTreeMap<_, _>>(),
            "speedup_known_vc": (0..metric::NAMES.len()).map(|k| (metric_name(k), pt.known[k])).collect::<std::collections::BTreeMap<_, _>>(),
            "point_speedup_quartiles": [q.0, q.1, q.2],
            "global_cap": cap,
            "cost_iteration_over_path": c_c / c_u,
        }));
    }
    report.result(
        "speedup_vs_vc",
        serde_json::json!({
            "slopes": (0..metric::NAMES.len()).map(|k| (metric_name(k), slopes[k])).collect::<std::collections::BTreeMap<_, _>>(),
            "slope_per_point_known_vc": slope_known,
            "crossing_target_per_point": crossing(&points, p.speedup_target, |pt| pt.speedup[PER_POINT]),
            "points": results,
        }),
    );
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

    // The family's references, at one exposure: the same image, by construction.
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

    // --- The θ member (slides 70–71).
    scene_images(report, theta, p, &[UNIFORM, ADAPTIVE])?;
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
        "fixed θ vs adaptive (common uniform replica)",
        fixed_lines,
        &dir,
        "theta_fixed",
    )?;
    let f3 = panel(
        theta,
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
    method_table(report, theta);

    // θ and acceptance traces.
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

    // --- two-slits: the share of light 0 across runs.
    let two = &m.two_slits;
    scene_images(report, two, p, &[UNIFORM, ADAPTIVE, NO_RE])?;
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
        "replica exchange",
        lines,
        &dir,
        "two_slits_error_vs_time",
    )?;
    report.figures_side_by_side(&[
        (f_share, "the light-0 share of every run: without replica exchange each chain keeps the light it started with".into()),
        (f_two, "error against time".into()),
    ]);
    method_table(report, two);

    // --- open.
    let open = &m.open;
    scene_images(report, open, p, &[UNIFORM, ADAPTIVE])?;
    let f_open = panel(
        open,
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
    method_table(report, open);
    Ok(())
}

/// Reference and run 0's images of `keys` at their end (the runs are sized
/// for about equal time), and the per-point relative RMSE over runs of each
/// as a false-colour map with a colour bar (one scale for all).
fn scene_images(report: &mut Report, s: &SceneRuns, p: &Params, keys: &[&str]) -> Result<()> {
    let dir = report.dir().to_path_buf();
    let scale = p.image_scale;
    report.heading(&format!("Scene {}", s.label()));
    let reference = s.reference_image.to_film(Filter::Box);
    let exposure = exposure_of(&reference);
    report.text(&format!(
        "{} measurement points ({} lit, {} in the bright set). Reference: {} paths {} in {} batches ({} s when \
         computed); V_c = {}; its own per-point relative RMSE {}; G = {}.",
        s.points,
        s.lit,
        s.bright,
        s.reference.paths,
        match s.reference.sampler {
            Sampler::Aimed => "aimed through the openings",
            Sampler::Uniform => "of uniform photon tracing",
        },
        s.reference.batches,
        num(s.reference.seconds.0),
        s.reference.vc_interval().show(),
        s.reference.noise(PER_POINT).show(),
        num(s.reference.g)
    ));
    let width = s.reference_image.width * scale;
    let mut images = vec![(
        save_png(&reference, &dir, &s.reference_image.name, exposure, scale)?,
        "reference".to_string(),
    )];
    let mut films = vec![("reference".to_string(), reference.clone())];
    for x in s.shown.iter().filter(|x| keys.contains(&x.key.as_str())) {
        let film = x.image.to_film(Filter::Box);
        let caption = format!(
            "{} — run 0, {} s, per-point rRMSE {}",
            s.get(&x.key).label,
            num(x.seconds.0),
            num(x.error)
        );
        images.push((
            save_png(&film, &dir, &x.image.name, exposure, scale)?,
            caption.clone(),
        ));
        films.push((caption, film));
    }
    report.strip(
        &format!("{}_images", s.tag),
        &Strip::new(
            format!(
                "Scene {}: the reference and run 0 of each method",
                s.label()
            ),
            &films,
            Tone::Exposure(exposure),
            "radiance (white at 1 / exposure)",
        )
        .zoomed(scale as u32),
        &images,
    )?;
    // Per-point relative RMSE over runs, the reference's own error out.
    let rmse = |mr: &MethodRuns| -> Vec<f64> {
        s.point_mse(mr)
            .expect("a mapped method")
            .iter()
            .map(|e| e.sqrt())
            .collect()
    };
    let maps: Vec<(&MethodRuns, Vec<f64>)> =
        keys.iter().map(|k| (s.get(k), rmse(s.get(k)))).collect();
    let all: Vec<f64> = maps
        .iter()
        .flat_map(|(_, v)| v.iter().copied().filter(|&x| x > 0.0))
        .collect();
    let max = metro::stats::rank_quantile(&all, 0.98).max(1e-6);
    let mut out = Vec::new();
    for (mr, v) in &maps {
        let stem = format!("{}_{}_error", s.tag, mr.key);
        let t = metro::stats::median(&mr.final_seconds());
        let name = ErrorMap {
            title: format!("{} ({} s)", mr.label, num(t)),
            width: s.reference_image.width,
            height: s.reference_image.height,
            values: v.clone(),
            max,
            scale: scale as u32,
            bar_label: "per-point relative RMSE over runs".into(),
        }
        .save(&dir, &stem)?;
        out.push((
            name,
            format!(
                "{} — per-point relative RMSE over {} runs",
                mr.label,
                mr.stats.len()
            ),
        ));
    }
    report.images_side_by_side(&out, width + ERROR_MAP_BAR as usize);
    report.text(&format!(
        "Top: the reference and run 0 of each method at its end, at the reference's exposure. Below: each \
         point's relative RMSE over the {} runs (the expected error at the end, not one run's noise; the \
         reference's own taken out), on one colour scale whose top is the 98th percentile of them all. Lights \
         are white; pixels without a lit measurement point are black. Native size: {}× pixel repetition of the \
         {}×{} points.",
        p.runs, scale, s.reference_image.width, s.reference_image.height
    ));
    Ok(())
}

/// The numbers of every method of a scene.
fn method_table(report: &mut Report, s: &SceneRuns) {
    let u_pp = s.runs(UNIFORM, PER_POINT, false);
    let u_g = s.runs(UNIFORM, GLOBAL, false);
    let mut rows = Vec::new();
    for mr in &s.methods {
        let pp = s.runs(&mr.key, PER_POINT, false);
        let last = pp.rms().last().expect("checkpoints").error;
        let speed = |a: &Runs, b: &Runs| {
            if mr.key == UNIFORM {
                "1".into()
            } else {
                efficiency_ratio(a, b).show()
            }
        };
        let known = if mr.is_chain() {
            efficiency_ratio(&s.runs(&mr.key, PER_POINT, true), &u_pp).show()
        } else {
            "–".into()
        };
        let chain = |f: &dyn Fn(&ChainPoint) -> Option<f64>| {
            let v = mr.last_chain(f);
            if v.is_empty() {
                "–".into()
            } else {
                interval::mean(&v).show()
            }
        };
        rows.push(vec![
            mr.label.clone(),
            if mr.is_chain() {
                mr.uniform_per_iteration.to_string()
            } else {
                "–".into()
            },
            last.show(),
            num(metro::stats::median(&mr.final_seconds())),
            pp.efficiency().show(),
            speed(&pp, &u_pp),
            speed(&s.runs(&mr.key, GLOBAL, false), &u_g),
            known,
            pp.time_slope().show(),
            chain(&|c| c.acceptance),
            chain(&|c| Some(c.theta)),
            num(metro::stats::mean(
                &mr.stats
                    .iter()
                    .map(|s| s.counts.fraction_contributing())
                    .collect::<Vec<_>>(),
            )),
            if mr.ess.is_empty() {
                "–".into()
            } else {
                interval::mean(&mr.ess_rate(false)).show()
            },
        ]);
    }
    report.table(
        &[
            "method",
            "k",
            "final per-point rRMSE (RMS over runs)",
            "median run time (s)",
            "per-point efficiency 1/(MSE·s)",
            "speed-up, per-point",
            "speed-up, global",
            "speed-up, per-point, V_c known",
            "time slope of ln MSE",
            "acceptance",
            "final θ",
            "traced paths that contribute",
            "ESS per s",
        ],
        &rows,
    );
}
