//! Draw, per scene: the reference and run 0's images, the per-point error
//! maps and the table of every method, as the θ member, `two-slits` and
//! `open` show them.

use metro::error::{Error, Result};
use metro::plot::{ERROR_MAP_BAR, ErrorMap, Strip, Tone};
use metro::render::{Film, Filter};
use metro::report::{Report, num};

use super::analyse::SceneStats;
use super::*;

pub(super) fn save_png(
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
pub(super) fn exposure_of(reference: &Film) -> f64 {
    let y: Vec<f64> = reference
        .pixels()
        .iter()
        .map(|&p| metro::render::luminance(p))
        .collect();
    let q = metro::stats::rank_quantile(&y, 0.98);
    if q > 0.0 { 0.8 / q } else { 1.0 }
}

/// Reference and run 0's images of `keys` at their end (the runs are sized
/// for about equal time), and the per-point relative RMSE over runs of each
/// as a false-colour map with a colour bar (one scale for all).
pub(super) fn scene_images(
    report: &mut Report,
    s: &SceneRuns,
    stats: &SceneStats,
    p: &Params,
    keys: &[&str],
) -> Result<()> {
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
        stats.vc_reference.show(),
        stats.reference_noise.show(),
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
        let t = stats.row(&mr.key).median_seconds;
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
pub(super) fn method_table(report: &mut Report, s: &SceneRuns, stats: &SceneStats) {
    let dash = || "–".to_string();
    let show = |e: &Option<Estimate>| e.map_or_else(dash, |e| e.show());
    let rows: Vec<Vec<String>> = s
        .methods
        .iter()
        .map(|mr| {
            let r = stats.row(&mr.key);
            let speed = |e: &Option<Estimate>| e.map_or_else(|| "1".to_string(), |e| e.show());
            vec![
                mr.label.clone(),
                if mr.is_chain() {
                    mr.uniform_per_iteration.to_string()
                } else {
                    dash()
                },
                r.final_rmse.show(),
                num(r.median_seconds),
                r.efficiency.show(),
                speed(&r.speedup_per_point),
                speed(&r.speedup_global),
                show(&r.speedup_known_vc),
                r.time_slope.show(),
                show(&r.acceptance),
                show(&r.final_theta),
                num(r.contributing),
                show(&r.ess_per_second),
            ]
        })
        .collect();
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
