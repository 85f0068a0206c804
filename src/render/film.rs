//! The film: `W × H` pixels of linear RGB (`f64`), the pixel reconstruction
//! filter `h_j` of the image contribution function (slide 39), output (PNG,
//! false-colour PNG, OpenEXR) and error metrics against a reference.
//!
//! # Filters
//! Pixel `(i, k)` has centre `(i + ½, k + ½)`. Every `h_j` integrates to 1
//! over the film plane:
//! - [`Filter::Box`]: `h_j = 1` on pixel `j`'s square; a sample adds to the one
//!   pixel it falls in (`u = W` or `v = H` goes to the last column / row).
//! - [`Filter::Tent`]: separable triangle `h_j(u, v) = τ(u − u_j) τ(v − v_j)`
//!   with `τ(x) = max(0, 1 − |x|/r) / r` (radius `r` pixels). For integer `r`
//!   the filters form a partition of unity, `Σ_j h_j(u, v) = 1` for a sample
//!   whose support lies inside the film; for non-integer `r` the sum is only
//!   close to 1 (the estimator of `I_j = ∫ h_j L` is still exact in
//!   expectation — only the "energy" of a single splat differs). Near the
//!   border a splat adds only to pixels inside the film.
//!
//! # Tone map (PNG)
//! `out = sRGB_OETF(clamp(exposure · c, 0, 1))` per channel, 8 bits, rounded;
//! NaN maps to 0. `exposure = 1` shows radiance 1 as white.

use super::geometry::{Vec3, luminance};
use image::{ImageBuffer, ImageResult, Rgb as PixRgb, Rgb32FImage, RgbImage};
use std::path::Path;

/// Pixel reconstruction filter `h_j`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Filter {
    Box,
    /// Separable triangle of radius `radius` pixels (> 0).
    Tent {
        radius: f64,
    },
}

impl Filter {
    /// Half-width of the support in whole pixels beyond the sample's pixel
    /// (0 for the box): a sample in pixel row `k` touches rows `k ± reach`.
    pub fn reach(&self) -> usize {
        match *self {
            Filter::Box => 0,
            Filter::Tent { radius } => radius.ceil() as usize,
        }
    }
    /// The 1D tent `τ(x)`.
    #[inline(always)]
    fn tent(x: f64, radius: f64) -> f64 {
        (1.0 - x.abs() / radius).max(0.0) / radius
    }
    /// `h_j(u, v)` for pixel `(i, k)`, as a function on the plane (a splat
    /// additionally puts a box sample at `u = W` / `v = H` into the last
    /// column / row).
    #[inline]
    pub fn weight(&self, i: usize, k: usize, u: f64, v: f64) -> f64 {
        match *self {
            Filter::Box => (u.floor() == i as f64 && v.floor() == k as f64) as u8 as f64,
            Filter::Tent { radius } => {
                Filter::tent(u - (i as f64 + 0.5), radius)
                    * Filter::tent(v - (k as f64 + 0.5), radius)
            }
        }
    }
}

/// Splat into the rows `[row0, row0 + data.len()/width)` of a `width ×
/// height` film (rows outside that band are skipped; callers size the band to
/// hold the support). Shared by [`Film::splat`] and the parallel renderer.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn splat_band(
    filter: Filter,
    data: &mut [Vec3],
    width: usize,
    height: usize,
    row0: usize,
    u: f64,
    v: f64,
    rgb: Vec3,
    weight: f64,
) {
    let rows = data.len() / width;
    let row_end = (row0 + rows).min(height);
    match filter {
        Filter::Box => {
            if !(u >= 0.0 && u <= width as f64 && v >= 0.0 && v <= height as f64) {
                return;
            }
            let i = (u as usize).min(width - 1);
            let k = (v as usize).min(height - 1);
            if k < row0 || k >= row_end {
                return;
            }
            data[(k - row0) * width + i] += weight * rgb;
        }
        Filter::Tent { radius } => {
            if !(u.is_finite() && v.is_finite()) {
                return;
            }
            // Pixels with |u − (i + ½)| < r.
            let i0 = (u - 0.5 - radius).ceil().max(0.0);
            let i1 = (u - 0.5 + radius).floor().min(width as f64 - 1.0);
            let k0 = (v - 0.5 - radius).ceil().max(row0 as f64);
            let k1 = (v - 0.5 + radius).floor().min(row_end as f64 - 1.0);
            if !(i0 <= i1 && k0 <= k1) {
                return;
            }
            let (i0, i1, k0, k1) = (i0 as usize, i1 as usize, k0 as usize, k1 as usize);
            for k in k0..=k1 {
                let wy = weight * Filter::tent(v - (k as f64 + 0.5), radius);
                if wy == 0.0 {
                    continue;
                }
                let row = &mut data[(k - row0) * width..(k - row0 + 1) * width];
                for (i, p) in row.iter_mut().enumerate().take(i1 + 1).skip(i0) {
                    let w = wy * Filter::tent(u - (i as f64 + 0.5), radius);
                    *p += w * rgb;
                }
            }
        }
    }
}

/// `W × H` pixels of linear RGB, row-major from the top-left, with the
/// filter its splats use.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Film {
    width: usize,
    height: usize,
    filter: Filter,
    data: Vec<Vec3>,
}

impl Film {
    /// A grey film of `values` (row-major from the top-left), for showing a
    /// per-pixel quantity (an error map) as a film: luminance = the value.
    pub fn grey(width: usize, height: usize, values: &[f64]) -> Film {
        let mut f = Film::new(width, height, Filter::Box);
        for (k, &v) in values.iter().enumerate().take(width * height) {
            f.set(k % width.max(1), k / width.max(1), Vec3::splat(v));
        }
        f
    }

    /// An all-black film.
    pub fn new(width: usize, height: usize, filter: Filter) -> Film {
        assert!(width > 0 && height > 0, "empty film {width}×{height}");
        if let Filter::Tent { radius } = filter {
            assert!(
                radius > 0.0 && radius.is_finite(),
                "tent radius must be > 0: {radius}"
            );
        }
        Film {
            width,
            height,
            filter,
            data: vec![Vec3::ZERO; width * height],
        }
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn filter(&self) -> Filter {
        self.filter
    }
    /// Pixels, row-major from the top-left.
    pub fn pixels(&self) -> &[Vec3] {
        &self.data
    }
    pub fn pixels_mut(&mut self) -> &mut [Vec3] {
        &mut self.data
    }
    #[inline]
    pub fn get(&self, i: usize, k: usize) -> Vec3 {
        self.data[k * self.width + i]
    }
    #[inline]
    pub fn set(&mut self, i: usize, k: usize, rgb: Vec3) {
        self.data[k * self.width + i] = rgb;
    }

    /// Add `weight · h_j(u, v) · rgb` to every pixel `j` of the filter's
    /// support at `(u, v)` that lies inside the film.
    #[inline]
    pub fn splat(&mut self, u: f64, v: f64, rgb: Vec3, weight: f64) {
        splat_band(
            self.filter,
            &mut self.data,
            self.width,
            self.height,
            0,
            u,
            v,
            rgb,
            weight,
        );
    }

    /// Pixel-wise `self += other` (same size).
    pub fn add_film(&mut self, other: &Film) {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "film sizes differ"
        );
        for (a, &b) in self.data.iter_mut().zip(&other.data) {
            *a += b;
        }
    }

    /// Pixel-wise `self *= k`.
    pub fn scale(&mut self, k: f64) {
        for p in &mut self.data {
            *p *= k;
        }
    }

    /// Sum of all pixels per channel.
    pub fn sum(&self) -> Vec3 {
        let mut s = Vec3::ZERO;
        for &p in &self.data {
            s += p;
        }
        s
    }

    /// Per-pixel luminance, row-major.
    pub fn luminance_image(&self) -> Vec<f64> {
        self.data.iter().map(|&p| luminance(p)).collect()
    }

    /// Mean pixel luminance.
    pub fn mean_luminance(&self) -> f64 {
        self.data.iter().map(|&p| luminance(p)).sum::<f64>() / self.data.len() as f64
    }

    fn check_same_size(&self, reference: &Film) {
        assert_eq!(
            (self.width, self.height),
            (reference.width, reference.height),
            "film and reference sizes differ"
        );
    }

    /// Mean squared luminance error per pixel, `mean_j (Y_j − Yref_j)²`.
    pub fn mse(&self, reference: &Film) -> f64 {
        self.check_same_size(reference);
        self.data
            .iter()
            .zip(&reference.data)
            .map(|(&a, &b)| {
                let d = luminance(a) - luminance(b);
                d * d
            })
            .sum::<f64>()
            / self.data.len() as f64
    }

    /// Root-mean-square luminance error, `sqrt(mean_j (Y_j − Yref_j)²)`, in
    /// radiance units.
    pub fn rmse(&self, reference: &Film) -> f64 {
        self.mse(reference).sqrt()
    }

    /// Relative (normalised) MSE of the luminance, `Σ_j (Y_j − Yref_j)² / Σ_j
    /// Yref_j²`: scale-free, so runs of different scenes or exposures compare;
    /// dominated by the bright pixels. NaN for an all-black reference.
    pub fn relative_mse(&self, reference: &Film) -> f64 {
        let den = reference
            .data
            .iter()
            .map(|&b| luminance(b).powi(2))
            .sum::<f64>()
            / self.data.len() as f64;
        self.mse(reference) / den
    }

    /// [`Film::mse`] over the pixels where `mask` is true (NaN when none
    /// is): the error of one region of the image, e.g. the bright streaks.
    pub fn mse_masked(&self, reference: &Film, mask: &[bool]) -> f64 {
        self.check_same_size(reference);
        assert_eq!(mask.len(), self.data.len(), "mask size differs");
        let (mut s, mut n) = (0.0, 0usize);
        for ((&a, &b), &m) in self.data.iter().zip(&reference.data).zip(mask) {
            if m {
                let d = luminance(a) - luminance(b);
                s += d * d;
                n += 1;
            }
        }
        s / n as f64
    }

    /// [`Film::rmse`] over the pixels where `mask` is true.
    pub fn rmse_masked(&self, reference: &Film, mask: &[bool]) -> f64 {
        self.mse_masked(reference, mask).sqrt()
    }

    /// [`Film::relative_mse`] over the pixels where `mask` is true:
    /// `Σ_{j∈mask} (Y_j − Yref_j)² / Σ_{j∈mask} Yref_j²`.
    pub fn relative_mse_masked(&self, reference: &Film, mask: &[bool]) -> f64 {
        let (mut den, mut n) = (0.0, 0usize);
        for (&b, &m) in reference.data.iter().zip(mask) {
            if m {
                den += luminance(b).powi(2);
                n += 1;
            }
        }
        self.mse_masked(reference, mask) / (den / n as f64)
    }

    /// Per-pixel absolute luminance error `|Y_j − Yref_j|` (in all three
    /// channels), for [`Film::save_png_false_colour`].
    pub fn error_map(&self, reference: &Film) -> Film {
        self.check_same_size(reference);
        let mut out = Film::new(self.width, self.height, self.filter);
        for (o, (&a, &b)) in out
            .data
            .iter_mut()
            .zip(self.data.iter().zip(&reference.data))
        {
            *o = Vec3::splat((luminance(a) - luminance(b)).abs());
        }
        out
    }

    /// Tone-mapped 8-bit sRGB image (see the module docs).
    pub fn to_rgb8(&self, exposure: f64) -> RgbImage {
        let mut img = RgbImage::new(self.width as u32, self.height as u32);
        for (px, p) in img.pixels_mut().zip(&self.data) {
            *px = PixRgb(p.to_array().map(|c| to_display(c * exposure)));
        }
        img
    }

    /// Write the tone-mapped image as PNG (`exposure` multiplies radiance
    /// before clamping to [0, 1] and sRGB encoding), as the figures' look
    /// draws it ([`crate::plot::Look`]: its exposure factor and scale).
    pub fn save_png(&self, path: impl AsRef<Path>, exposure: f64) -> ImageResult<()> {
        self.save_png_scaled(path, exposure, 1)
    }

    /// Write the luminance as a false-colour PNG: `Y / max` clamped to [0, 1]
    /// through an inferno-like colour map (black → purple → red → orange →
    /// pale yellow). Meant for [`Film::error_map`].
    pub fn save_png_false_colour(&self, path: impl AsRef<Path>, max: f64) -> ImageResult<()> {
        self.save_png_false_colour_scaled(path, max, 1)
    }

    /// [`Film::save_png`] enlarged `scale`× with nearest-neighbour pixels,
    /// so small films stay sharp when a report shows them side by side.
    pub fn save_png_scaled(
        &self,
        path: impl AsRef<Path>,
        exposure: f64,
        scale: u32,
    ) -> ImageResult<()> {
        let look = crate::plot::look();
        upscale(
            &self.to_rgb8(look.exposure_of(exposure)),
            scale * look.scale,
        )
        .save_with_format(path, image::ImageFormat::Png)
    }

    /// [`Film::save_png_false_colour`] enlarged `scale`× (nearest neighbour).
    pub fn save_png_false_colour_scaled(
        &self,
        path: impl AsRef<Path>,
        max: f64,
        scale: u32,
    ) -> ImageResult<()> {
        let look = crate::plot::look();
        upscale(
            &self.to_false_colour(look.range_of(max)),
            scale * look.scale,
        )
        .save_with_format(path, image::ImageFormat::Png)
    }

    /// The false-colour image of [`Film::save_png_false_colour`].
    pub fn to_false_colour(&self, max: f64) -> RgbImage {
        let mut img = RgbImage::new(self.width as u32, self.height as u32);
        for (px, &p) in img.pixels_mut().zip(&self.data) {
            *px = PixRgb(false_colour(luminance(p) / max));
        }
        img
    }

    /// Write linear RGB as OpenEXR (32-bit float channels).
    pub fn save_exr(&self, path: impl AsRef<Path>) -> ImageResult<()> {
        let buf: Vec<f32> = self
            .data
            .iter()
            .flat_map(|p| p.to_array().map(|c| c as f32))
            .collect();
        let img: Rgb32FImage = ImageBuffer::from_raw(self.width as u32, self.height as u32, buf)
            .expect("buffer size matches");
        img.save_with_format(path, image::ImageFormat::OpenExr)
    }

    /// Read an image (OpenEXR, or anything the `image` crate decodes) as
    /// linear RGB; `filter` is the filter the film will splat with.
    pub fn load_exr(path: impl AsRef<Path>, filter: Filter) -> ImageResult<Film> {
        let img = image::open(path)?.into_rgb32f();
        let mut film = Film::new(img.width() as usize, img.height() as usize, filter);
        for (p, px) in film.data.iter_mut().zip(img.pixels()) {
            *p = Vec3::from_array(px.0.map(|c| c as f64));
        }
        Ok(film)
    }
}

/// `img` with every pixel repeated `scale × scale` times (`scale` ≥ 1).
pub fn upscale(img: &RgbImage, scale: u32) -> RgbImage {
    let s = scale.max(1);
    RgbImage::from_fn(img.width() * s, img.height() * s, |x, y| {
        *img.get_pixel(x / s, y / s)
    })
}

/// A linear value as its 8-bit sRGB code: clamped to [0, 1], encoded,
/// rounded (NaN → 0).
pub fn to_display(c: f64) -> u8 {
    (srgb_oetf(c.clamp(0.0, 1.0)) * 255.0).round() as u8
}

/// The sRGB transfer function on [0, 1] (NaN stays NaN → 0 after `as u8`).
#[inline]
fn srgb_oetf(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Inferno-like colour map of `x` clamped to [0, 1] (NaN → magenta, so
/// invalid values stand out).
pub fn false_colour(x: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.0, 0.0, 4.0],
        [87.0, 16.0, 110.0],
        [188.0, 55.0, 84.0],
        [249.0, 142.0, 9.0],
        [252.0, 255.0, 164.0],
    ];
    if x.is_nan() {
        return [255, 0, 255];
    }
    let s = x.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (s as usize).min(STOPS.len() - 2);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    [0, 1, 2].map(|c| (a[c] + (b[c] - a[c]) * f).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total(f: &Film) -> f64 {
        f.sum().x
    }

    #[test]
    fn box_splat_hits_one_pixel() {
        let mut f = Film::new(4, 3, Filter::Box);
        f.splat(2.3, 1.9, Vec3::new(1.0, 2.0, 3.0), 0.5);
        assert_eq!(f.get(2, 1), Vec3::new(0.5, 1.0, 1.5));
        assert_eq!(f.sum(), Vec3::new(0.5, 1.0, 1.5));
        // Right/bottom edge belongs to the last pixel; outside is dropped.
        f.splat(4.0, 3.0, Vec3::splat(1.0), 1.0);
        assert_eq!(f.get(3, 2), Vec3::splat(1.0));
        f.splat(4.01, 1.0, Vec3::splat(1.0), 1.0);
        f.splat(1.0, -0.01, Vec3::splat(1.0), 1.0);
        f.splat(f64::NAN, 1.0, Vec3::splat(1.0), 1.0);
        assert_eq!(total(&f), 1.5);
    }

    #[test]
    fn tent_splat_conserves_energy_inside() {
        for r in [1.0, 2.0, 3.0] {
            let mut f = Film::new(20, 20, Filter::Tent { radius: r });
            let mut expected = 0.0;
            for k in 0..50 {
                let u = 8.0 + (k as f64 * 0.618_034) % 4.0;
                let v = 8.0 + (k as f64 * 0.754_877) % 4.0;
                f.splat(u, v, Vec3::splat(1.0), 0.25);
                expected += 0.25;
            }
            assert!(
                (total(&f) - expected).abs() < 1e-12,
                "r = {r}: {} vs {expected}",
                total(&f)
            );
        }
        // Non-integer radius: close to 1, support limited to |x| < r.
        let mut f = Film::new(20, 20, Filter::Tent { radius: 1.5 });
        f.splat(10.2, 10.7, Vec3::splat(1.0), 1.0);
        assert!((total(&f) - 1.0).abs() < 0.15);
        let nonzero = f.pixels().iter().filter(|p| p.x > 0.0).count();
        assert!(nonzero <= 9);
    }

    #[test]
    fn tent_weights_match_filter_and_integrate_to_one() {
        let filter = Filter::Tent { radius: 1.5 };
        let mut f = Film::new(10, 10, filter);
        f.splat(4.2, 5.9, Vec3::splat(1.0), 1.0);
        for k in 0..10 {
            for i in 0..10 {
                assert!((f.get(i, k).x - filter.weight(i, k, 4.2, 5.9)).abs() < 1e-15);
            }
        }
        // ∫ h_j du dv = 1 (midpoint rule on a fine grid).
        let n = 400;
        let mut s = 0.0;
        for a in 0..n {
            for b in 0..n {
                let u = 1.0 + 4.0 * (a as f64 + 0.5) / n as f64;
                let v = 1.0 + 4.0 * (b as f64 + 0.5) / n as f64;
                s += filter.weight(2, 2, u, v);
            }
        }
        s *= 16.0 / (n * n) as f64;
        assert!((s - 1.0).abs() < 1e-4, "{s}");
    }

    #[test]
    fn tent_splat_near_border_stays_inside() {
        let mut f = Film::new(5, 5, Filter::Tent { radius: 2.0 });
        f.splat(0.1, 4.95, Vec3::splat(1.0), 1.0);
        let t = total(&f);
        assert!(t > 0.0 && t < 1.0);
        f.splat(-3.0, 2.0, Vec3::splat(1.0), 1.0); // support entirely outside
        f.splat(f64::NAN, 2.0, Vec3::splat(1.0), 1.0);
        f.splat(2.0, f64::INFINITY, Vec3::splat(1.0), 1.0);
        assert_eq!(total(&f), t);
    }

    #[test]
    fn add_scale_and_metrics() {
        let mut a = Film::new(3, 2, Filter::Box);
        let mut b = Film::new(3, 2, Filter::Box);
        a.set(0, 0, Vec3::splat(1.0));
        b.set(1, 1, Vec3::splat(2.0));
        a.add_film(&b);
        a.scale(0.5);
        assert_eq!(a.get(0, 0), Vec3::splat(0.5));
        assert_eq!(a.get(1, 1), Vec3::splat(1.0));
        assert!((luminance(Vec3::splat(1.0)) - 1.0).abs() < 1e-12);
        let reference = a.clone();
        assert_eq!(a.rmse(&reference), 0.0);
        let mut c = a.clone();
        c.set(2, 1, Vec3::splat(0.6));
        assert!((c.rmse(&reference) - (0.36f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((c.relative_mse(&reference) - 0.36 / 1.25).abs() < 1e-12);
        let e = c.error_map(&reference);
        assert!((e.get(2, 1).x - 0.6).abs() < 1e-12 && e.get(0, 0).x == 0.0);
        assert_eq!(c.luminance_image().len(), 6);
    }

    #[test]
    fn masked_metrics_and_upscale() {
        let mut r = Film::new(2, 2, Filter::Box);
        r.set(0, 0, Vec3::splat(1.0));
        r.set(1, 1, Vec3::splat(0.1));
        let mut a = r.clone();
        a.set(0, 0, Vec3::splat(1.5));
        a.set(1, 1, Vec3::splat(0.2));
        let bright = [true, false, false, false];
        assert!((a.rmse_masked(&r, &bright) - 0.5).abs() < 1e-12);
        assert!((a.relative_mse_masked(&r, &bright) - 0.25).abs() < 1e-12);
        let dim = [false, true, true, true];
        assert!((a.mse_masked(&r, &dim) - 0.01 / 3.0).abs() < 1e-12);
        assert!(a.mse_masked(&r, &[false; 4]).is_nan());
        let img = upscale(&a.to_rgb8(1.0), 3);
        assert_eq!((img.width(), img.height()), (6, 6));
        assert_eq!(img.get_pixel(5, 5), a.to_rgb8(1.0).get_pixel(1, 1));
    }

    #[test]
    fn exr_round_trip_and_png_output() {
        let mut f = Film::new(7, 5, Filter::Box);
        for k in 0..5 {
            for i in 0..7 {
                f.set(
                    i,
                    k,
                    Vec3::new(
                        i as f64 * 0.1,
                        k as f64 * 3.5,
                        1e-3 + (i * k) as f64 * 12.25,
                    ),
                );
            }
        }
        let dir = std::env::temp_dir().join(format!("metro-film-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let exr = dir.join("rt.exr");
        f.save_exr(&exr).unwrap();
        let g = Film::load_exr(&exr, Filter::Box).unwrap();
        assert_eq!((g.width(), g.height()), (7, 5));
        for (a, b) in f.pixels().iter().zip(g.pixels()) {
            assert_eq!(a.to_array().map(|c| c as f32 as f64), b.to_array());
        }
        f.save_png(dir.join("t.png"), 1.0).unwrap();
        f.error_map(&g)
            .save_png_false_colour(dir.join("e.png"), 1.0)
            .unwrap();
        let png = image::open(dir.join("t.png")).unwrap().into_rgb8();
        assert_eq!(png.get_pixel(0, 0).0, [0, 0, 3]); // 1e-3 → 12.92e-3 · 255 ≈ 3.3
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tone_map_values() {
        let mut f = Film::new(4, 1, Filter::Box);
        f.set(0, 0, Vec3::new(0.0, 1.0, 2.0));
        f.set(1, 0, Vec3::new(0.5, f64::NAN, -1.0));
        let img = f.to_rgb8(1.0);
        assert_eq!(img.get_pixel(0, 0).0, [0, 255, 255]);
        assert_eq!(img.get_pixel(1, 0).0, [188, 0, 0]);
        assert_eq!(false_colour(0.0), [0, 0, 4]);
        assert_eq!(false_colour(1.0), [252, 255, 164]);
        assert_eq!(false_colour(f64::NAN), [255, 0, 255]);
    }
}
