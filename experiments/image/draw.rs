//! Images and table cells of the image reports: tone-mapped PNGs and error
//! maps at the film's native size, magnified crops (nearest neighbour,
//! labelled as zooms), and "mean ± 95%" cells.

use std::path::Path;

use super::ImageSetup;
use metro::artefact::Image;
use metro::error::{Error, Result};
use metro::image_mlt::{MotionField, Mover, filter_from_radius};
use metro::plot::{Corner, LineChart, Strip, Tone};
use metro::render::{Film, Filter, Scene};
use metro::report::{Report, pm};
use metro::stats::Estimate;

/// A rectangle of pixels: left, top, width, height.
pub type Crop = (usize, usize, usize, usize);

/// What every image section of a page shares: the pixel filter, the
/// reference film, the scene at the set-up's size, and the streak crop with
/// its magnification.
pub struct Frame {
    pub filter: Filter,
    pub reference: Film,
    pub scene: Scene,
    pub crop: Crop,
    pub zoom: u32,
}

impl Frame {
    pub fn new(setup: &ImageSetup, reference: &Image) -> Frame {
        let filter = filter_from_radius(setup.filter_radius);
        let scene = Scene::default_motion_blur(setup.width, setup.height);
        let crop = streak_crop(&scene);
        Frame {
            filter,
            reference: reference.to_film(filter),
            scene,
            crop,
            zoom: zoom_of(crop),
        }
    }

    /// A measured image as a film.
    pub fn film(&self, image: &Image) -> Film {
        image.to_film(self.filter)
    }

    /// The width of a zoom on the page.
    pub fn zoom_width(&self) -> usize {
        self.crop.2 * self.zoom as usize
    }
}

fn written<E: std::fmt::Display>(stem: &str, r: std::result::Result<(), E>) -> Result<String> {
    let file = format!("{stem}.png");
    r.map_err(|e| Error::failed(format!("writing {file}: {e}")))?;
    Ok(file)
}

/// Tone-mapped PNG at native size.
pub fn png(dir: &Path, stem: &str, film: &Film, exposure: f64) -> Result<String> {
    written(
        stem,
        film.save_png(dir.join(format!("{stem}.png")), exposure),
    )
}

/// `|Y − Y_ref|` in false colour, black 0 → pale yellow ≥ `max`, at native
/// size with its colour bar.
pub fn error_png(
    dir: &Path,
    stem: &str,
    film: &Film,
    reference: &Film,
    max: f64,
) -> Result<String> {
    metro::plot::ErrorMap {
        title: format!(
            "{}: |Y − Y_ref| against the reference",
            stem.trim_start_matches("error_")
        ),
        width: film.width(),
        height: film.height(),
        values: film.error_map(reference).luminance_image(),
        max,
        scale: 1,
        bar_label: "|Y − Y_ref| (luminance)".into(),
    }
    .save(dir, stem)
}

/// An image file and its caption.
type Captioned = (String, String);

/// Films compared at one exposure, as one labelled strip (after `truth`'s
/// own panel when `with_truth` names it), and their |Y − Y_ref| maps as one
/// strip with a colour key saturating at `emax`; `singles` are the images
/// and error maps one per file, linked under each strip.
#[allow(clippy::too_many_arguments)]
pub fn compared(
    report: &mut Report,
    stem: &str,
    title: &str,
    films: &[(String, Film)],
    truth: &Film,
    with_truth: Option<String>,
    (exposure, emax): (f64, f64),
    singles: (&[Captioned], &[Captioned]),
) -> Result<()> {
    let mut shown: Vec<(String, Film)> =
        with_truth.map(|l| (l, truth.clone())).into_iter().collect();
    shown.extend(films.iter().cloned());
    report.strip(
        &format!("{stem}_images"),
        &Strip::new(
            title,
            &shown,
            Tone::Exposure(exposure),
            "radiance (white at 1 / exposure)",
        ),
        singles.0,
    )?;
    let errors: Vec<(String, Film)> = films
        .iter()
        .map(|(l, f)| (l.clone(), f.error_map(truth)))
        .collect();
    report.strip(
        &format!("{stem}_errors"),
        &Strip::new(
            format!("{title}: |Y − Y_ref|"),
            &errors,
            Tone::FalseColour(emax),
            "|Y − Y_ref| (luminance)",
        ),
        singles.1,
    )
}

/// `crop` of the tone-mapped image, enlarged `scale`× with square pixels.
pub fn zoom_png(
    dir: &Path,
    stem: &str,
    film: &Film,
    exposure: f64,
    crop: Crop,
    scale: u32,
) -> Result<String> {
    let (x0, y0, w, h) = crop;
    let mut part = Film::new(w, h, film.filter());
    for k in 0..h {
        for i in 0..w {
            part.set(i, k, film.get(x0 + i, y0 + k));
        }
    }
    written(
        stem,
        part.save_png_scaled(dir.join(format!("{stem}.png")), exposure, scale),
    )
}

/// A crop of about a sixth of the film's width around where the two longest
/// streaks cross (else around the longest one's middle), inside the film.
pub fn streak_crop(scene: &Scene) -> Crop {
    let (fw, fh) = (scene.width(), scene.height());
    let (w, h) = ((fw / 6).clamp(8, fw), (fw / 9).clamp(6, fh));
    let mut movers = MotionField::of(scene).movers;
    let length = |m: &Mover| m.streak().0.hypot(m.streak().1);
    movers.sort_by(|a, b| length(b).total_cmp(&length(a)));
    let ends = |m: &Mover| {
        let (a, b) = (m.at(0.0), m.at(1.0));
        ((a.0, a.1), (b.0, b.1))
    };
    let centre = match movers.as_slice() {
        [a, b, ..] => {
            // Segments p + s·(q − p) and r + t·(z − r), s and t in [0, 1].
            let ((p0, p1), (r0, r1)) = (ends(a), ends(b));
            let (d, e) = ((p1.0 - p0.0, p1.1 - p0.1), (r1.0 - r0.0, r1.1 - r0.1));
            let det = d.0 * e.1 - d.1 * e.0;
            let (s, t) = if det.abs() > 1e-12 {
                let (fx, fy) = (r0.0 - p0.0, r0.1 - p0.1);
                ((fx * e.1 - fy * e.0) / det, (fx * d.1 - fy * d.0) / det)
            } else {
                (0.5, -1.0)
            };
            if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
                (p0.0 + s * d.0, p0.1 + s * d.1)
            } else {
                let (u, v, _, _) = a.at(0.5);
                (u, v)
            }
        }
        [a] => {
            let (u, v, _, _) = a.at(0.5);
            (u, v)
        }
        [] => (fw as f64 / 2.0, fh as f64 / 2.0),
    };
    let clamp = |c: f64, size: usize, full: usize| {
        (c - size as f64 / 2.0)
            .round()
            .clamp(0.0, (full - size) as f64) as usize
    };
    (clamp(centre.0, w, fw), clamp(centre.1, h, fh), w, h)
}

/// The magnification of a streak crop: about 384 pixels wide on the page,
/// at least ×2.
pub fn zoom_of(crop: Crop) -> u32 {
    (384 / crop.2.max(1)).max(2) as u32
}

/// The caption of the reference's zoom, which says where the crop is.
pub fn reference_zoom_caption(crop: Crop, zoom: u32) -> String {
    format!(
        "reference, zoom ×{zoom} of {}×{} px at ({}, {})",
        crop.2, crop.3, crop.0, crop.1
    )
}

/// The x axis of every run-time chart.
pub fn time_axis(threads: usize) -> String {
    format!("wall-clock run time of one render on {threads} threads (s)")
}

/// Whole-image RMSE against run time, for one line a method.
pub fn whole_rmse_vs_time(seeds: usize, time_axis: String) -> LineChart {
    LineChart::new(
        format!("Whole-image RMSE vs run time (mean of {seeds} seeds, 95% band)"),
        time_axis,
        "RMSE of pixel luminance",
    )
    .log_log()
    .legend_at(Corner::LowerLeft)
}

/// `mean ± half-width` of an estimate (a mean over replicates, computed in
/// the analysis), "—" for none.
pub fn cell<'a>(e: impl Into<Option<&'a Estimate>>) -> String {
    e.into().map_or("—".into(), |e| pm(e.value, e.half_width()))
}
