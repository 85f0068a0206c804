//! The `[setup]` table of both image experiments: film, filter, budgets,
//! replicates, start-up, the "new sample" probability, region mask, exposure
//! and checkpoints (`--set setup.width=384`, the height following), and the
//! slides' time step for a pixel step.

use metro::params::{in_range, key, positive, probability};

/// The smallest and largest film side in pixels.
const SIDE: (usize, usize) = (8, 4096);

metro::params! {
    /// The image set-up shared by `motion-blur` and `exponential-mutation`.
    pub struct ImageSetup (quick) {
        /// Film width in pixels. The scene is framed for 3:2: set alone, the
        /// height follows (width · 2/3).
        width: usize = if quick { 144 } else { 576 }, in_range(SIDE.0, SIDE.1);
        /// Film height in pixels; set alone, the width follows (height · 3/2).
        /// Both set to another aspect: the camera keeps its vertical field of
        /// view, so the view is cropped or widened at the left and right.
        height: usize = if quick { 96 } else { 384 }, in_range(SIDE.0, SIDE.1);
        /// Pixel filter h_j: 0 = box, > 0 = tent of this radius in pixels.
        filter_radius: f64 = 1.0, in_range(0.0, 8.0);
        /// Samples per pixel of the stratified reference, rendered as two
        /// independent halves (their difference measures the reference's own
        /// noise, which every measured MSE contains).
        reference_spp: usize = if quick { 256 } else { 1024 }, in_range(4, 1_000_000);
        /// Samples per pixel of the equal-samples comparison (slide 42: "same
        /// total number of samples"); error curves end there.
        spp: usize = if quick { 8 } else { 16 }, in_range(2, 65_536);
        /// Independent replicates (seeds) of every method.
        seeds: usize = if quick { 3 } else { 8 }, in_range(2, 1000);
        /// Metropolis chains per render (results do not depend on the threads).
        chains: usize = if quick { 8 } else { 16 }, in_range(1, 4096);
        /// Stratified samples per pixel that estimate b = ∫Y and propose the
        /// start states; part of Metropolis's sample budget.
        startup_spp: usize = if quick { 1 } else { 2 }, in_range(1, 65_536);
        /// Probability of the "completely new (u, v, t)" mutation.
        p_new: f64 = 0.1, probability();
        /// Luminance above which a pixel of a render of the moving objects
        /// alone counts as reached by them (the "bright" region); the other
        /// lit pixels are the "dim" region.
        bright_threshold: f64 = 0.01, positive();
        /// PNG exposure: radiance × exposure, clamped to [0, 1], sRGB.
        exposure: f64 = 1.0, positive();
        /// Error maps: |Y − Y_ref| at which the colour map saturates.
        error_map_max: f64 = 0.5, positive();
        /// Checkpoints per factor of ten of camera samples.
        per_decade: usize = 4, in_range(1, 20);
    }
    check(p) {
        if p.startup_spp >= p.spp {
            return Err(format!("startup_spp must be < spp = {}, got {}", p.spp, p.startup_spp));
        }
        // The reference's noise is in every measured MSE: at 16× the
        // compared budget it adds at most ~6% to stratified's.
        if p.reference_spp < 16 * p.spp || !p.reference_spp.is_multiple_of(2) {
            return Err(format!(
                "reference_spp must be even and >= 16·spp = {}, got {}",
                16 * p.spp,
                p.reference_spp
            ));
        }
        Ok(())
    }
    complete(o, at) {
        // A side outside the film's range is left as given, for its range
        // check to name.
        let side = |k: &str| {
            o.get(k)
                .and_then(|v| v.as_integer())
                .and_then(|v| usize::try_from(v).ok())
                .filter(|v| (SIDE.0..=SIDE.1).contains(v))
        };
        let (w, h) = (side("width"), side("height"));
        let set = (o.contains_key("width"), o.contains_key("height"));
        let (kw, kh) = (key(at, "width"), key(at, "height"));
        match (set, w, h) {
            ((true, false), Some(w), _) => {
                o.insert("height".into(), (height_for(w) as i64).into());
            }
            ((false, true), _, Some(h)) => {
                let w = width_for(h);
                if w > SIDE.1 {
                    return Err(format!(
                        "{kh} = {h} alone needs {kw} = {w} for the scene's 3:2 framing, above {}; set {kw} too",
                        SIDE.1
                    ));
                }
                o.insert("width".into(), (w as i64).into());
            }
            ((true, true), Some(w), Some(h)) if h != height_for(w) && w != width_for(h) => {
                let view = if 2 * w < 3 * h {
                    "cropped at the left and right"
                } else {
                    "widened at the left and right"
                };
                return Ok(vec![format!(
                    "{kw} × {kh} = {w}×{h} is not the scene's 3:2 framing; the camera keeps its vertical field of view, so the view is {view}"
                )]);
            }
            _ => {}
        }
        Ok(Vec::new())
    }
}

impl ImageSetup {
    /// Pixels of the film.
    pub fn pixels(&self) -> u64 {
        (self.width * self.height) as u64
    }
}

/// The film height that keeps the scene's 3:2 framing at `width`.
pub fn height_for(width: usize) -> usize {
    (width * 2 / 3).max(8)
}

/// The film width that keeps the scene's 3:2 framing at `height`.
pub fn width_for(height: usize) -> usize {
    height * 3 / 2
}

/// The time step that goes with a pixel step on the path through the
/// slides' three settings: (0.5 px, 0.001) and (80 px, 0.5) of slide 43 and
/// (8 px, 0.01) of slide 41, geometric between them (beyond the ends, the
/// end segments extended), capped at the whole shutter.
pub fn slide_time_step(du: f64) -> f64 {
    let settings: [(f64, f64); 3] = [(0.5, 0.001), (8.0, 0.01), (80.0, 0.5)];
    // Exactly the slides' numbers at their own pixel steps (so ±8 px gets
    // slide 41's ±0.01, not a rounding of it).
    if let Some(&(_, dt)) = settings.iter().find(|k| k.0 == du) {
        return dt;
    }
    let (a, b) = if du <= settings[1].0 {
        (settings[0], settings[1])
    } else {
        (settings[1], settings[2])
    };
    let s = (du.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
    (a.1.ln() + s * (b.1.ln() - a.1.ln())).exp().min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_step_passes_through_the_slides_settings() {
        assert_eq!(slide_time_step(0.5), 0.001);
        assert_eq!(slide_time_step(8.0), 0.01);
        assert_eq!(slide_time_step(80.0), 0.5);
        assert!((slide_time_step(8.0 * (1.0 + 1e-12)) - 0.01).abs() < 1e-12);
        assert_eq!(slide_time_step(1e6), 1.0);
        assert!(slide_time_step(2.0) > 0.001 && slide_time_step(2.0) < 0.01);
    }
}
