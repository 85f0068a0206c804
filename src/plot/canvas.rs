//! The PNG canvas: plotters' bitmap backend seen at a scale, with its text
//! set by ab_glyph directly.
//!
//! Two things plotters 0.3.7 does not do. Its ab_glyph text path places each
//! glyph's bitmap at the pen position, dropping the glyph's left side
//! bearing, so narrow glyphs ('l', '1', 'i') sit too far left and leave a gap
//! after them ("onl y", "1 2(x−0.5)²"); here every glyph is positioned by
//! its own outline bounds, sub-pixel, with kerning. And a figure drawn for a
//! slide needs more pixels than one for a page: [`Canvas`] keeps the
//! figure's layout in logical pixels and maps every shape, stroke and glyph
//! to `scale`× as many device pixels, so `--scale 2` is the same figure,
//! sharper, not a different layout.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, Glyph, PxScale, ScaleFont, point};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontStyle,
};

fn font(bold: bool) -> &'static FontRef<'static> {
    static REGULAR: OnceLock<FontRef<'static>> = OnceLock::new();
    static BOLD: OnceLock<FontRef<'static>> = OnceLock::new();
    let (cell, bytes) = if bold {
        (&BOLD, dejavu::sans::bold())
    } else {
        (&REGULAR, dejavu::sans::regular())
    };
    // The embedded DejaVu Sans is a valid font: failure here is a build defect.
    cell.get_or_init(|| FontRef::try_from_slice(bytes).expect("embedded font is invalid"))
}

/// A line of text set at `size` px (ab_glyph's scale: the font's
/// ascent − descent): its glyphs, positioned with the baseline at the
/// ascent, and its box.
struct Line {
    glyphs: Vec<Glyph>,
    width: f32,
    height: f32,
}

fn set(text: &str, size: f32, bold: bool) -> Line {
    let f = font(bold).as_scaled(PxScale::from(size));
    let mut x = 0.0;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            x += f.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(size, point(x, f.ascent())));
        x += f.h_advance(id);
        prev = Some(id);
    }
    Line {
        glyphs,
        width: x,
        height: f.ascent() - f.descent(),
    }
}

/// The width in pixels of `text` at `size` px.
pub fn text_width(text: &str, size: f64, bold: bool) -> f64 {
    set(text, size as f32, bold).width as f64
}

/// A bitmap backend whose logical pixels are `scale` device pixels each.
pub struct Canvas<B> {
    inner: B,
    scale: i32,
}

impl<B: DrawingBackend> Canvas<B> {
    pub fn new(inner: B, scale: u32) -> Canvas<B> {
        Canvas {
            inner,
            scale: scale.max(1) as i32,
        }
    }

    /// A logical point to the centre of its device block.
    fn at(&self, (x, y): BackendCoord) -> BackendCoord {
        let s = self.scale;
        (x * s + s / 2, y * s + s / 2)
    }

    fn stroke<S: BackendStyle>(&self, style: &S) -> Stroke {
        Stroke {
            colour: style.color(),
            width: style.stroke_width() * self.scale as u32,
        }
    }
}

struct Stroke {
    colour: BackendColor,
    width: u32,
}

impl BackendStyle for Stroke {
    fn color(&self) -> BackendColor {
        self.colour
    }
    fn stroke_width(&self) -> u32 {
        self.width
    }
}

impl<B: DrawingBackend> DrawingBackend for Canvas<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        let (w, h) = self.inner.get_size();
        (w / self.scale as u32, h / self.scale as u32)
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        (x, y): BackendCoord,
        colour: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let s = self.scale;
        if s == 1 {
            return self.inner.draw_pixel((x, y), colour);
        }
        self.inner.draw_rect(
            (x * s, y * s),
            (x * s + s - 1, y * s + s - 1),
            &colour,
            true,
        )
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let stroke = self.stroke(style);
        self.inner.draw_line(self.at(from), self.at(to), &stroke)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        (x0, y0): BackendCoord,
        (x1, y1): BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let s = self.scale;
        if fill {
            // Whole device blocks, so abutting cells stay abutting.
            let stroke = self.stroke(style);
            self.inner.draw_rect(
                (x0 * s, y0 * s),
                (x1 * s + s - 1, y1 * s + s - 1),
                &stroke,
                true,
            )
        } else {
            let stroke = self.stroke(style);
            self.inner
                .draw_rect(self.at((x0, y0)), self.at((x1, y1)), &stroke, false)
        }
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let stroke = self.stroke(style);
        let path: Vec<BackendCoord> = path.into_iter().map(|p| self.at(p)).collect();
        self.inner.draw_path(path, &stroke)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        centre: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let stroke = self.stroke(style);
        self.inner
            .draw_circle(self.at(centre), radius * self.scale as u32, &stroke, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vertices: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let stroke = self.stroke(style);
        let vertices: Vec<BackendCoord> = vertices.into_iter().map(|p| self.at(p)).collect();
        self.inner.fill_polygon(vertices, &stroke)
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        (x, y): BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let bold = matches!(style.style(), FontStyle::Bold);
        let line = set(text, (style.size() * self.scale as f64) as f32, bold);
        let (w, h) = (line.width.round() as i32, line.height.round() as i32);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let turn = style.transform();
        let origin = (x * self.scale, y * self.scale);
        let (cw, ch) = self.inner.get_size();
        let f = font(bold);
        let mut result = Ok(());
        for g in line.glyphs {
            let Some(outline) = f.outline_glyph(g) else {
                continue;
            };
            let min = outline.px_bounds().min;
            let (gx, gy) = (min.x as i32, min.y as i32);
            outline.draw(|px, py, coverage| {
                if result.is_err() || coverage <= 0.0 {
                    return;
                }
                let (tx, ty) = turn.transform(gx + px as i32 + dx, gy + py as i32 + dy);
                let (tx, ty) = (origin.0 + tx, origin.1 + ty);
                if tx >= 0 && ty >= 0 && (tx as u32) < cw && (ty as u32) < ch {
                    result = self
                        .inner
                        .draw_pixel((tx, ty), colour.mix(coverage.min(1.0) as f64));
                }
            });
            if result.is_err() {
                break;
            }
        }
        result
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        let line = set(
            text,
            style.size() as f32,
            matches!(style.style(), FontStyle::Bold),
        );
        Ok((line.width.ceil() as u32, line.height.ceil() as u32))
    }

    fn blit_bitmap(
        &mut self,
        (x, y): BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let s = self.scale as u32;
        if s == 1 {
            return self.inner.blit_bitmap((x, y), (iw, ih), src);
        }
        let mut big = Vec::with_capacity(src.len() * (s * s) as usize);
        for row in src.chunks_exact(3 * iw as usize) {
            let wide: Vec<u8> = row
                .chunks_exact(3)
                .flat_map(|p| std::iter::repeat_n(p, s as usize).flatten().copied())
                .collect();
            for _ in 0..s {
                big.extend_from_slice(&wide);
            }
        }
        self.inner
            .blit_bitmap((x * s as i32, y * s as i32), (iw * s, ih * s), &big)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_advance_by_their_own_widths() {
        // "ll" is two l-advances wide, with no gap from a dropped bearing:
        // the ink of the second 'l' starts one advance after the first's.
        let line = set("ll", 20.0, false);
        let f = font(false);
        let starts: Vec<f32> = line
            .glyphs
            .iter()
            .map(|g| f.outline_glyph(g.clone()).unwrap().px_bounds().min.x)
            .collect();
        let advance = f.as_scaled(PxScale::from(20.0)).h_advance(f.glyph_id('l'));
        assert!(
            (starts[1] - starts[0] - advance).abs() < 1.01,
            "{starts:?} {advance}"
        );
        assert!(starts[0] > 0.5, "the left bearing is kept: {}", starts[0]);
        assert!((line.width - 2.0 * advance).abs() < 1e-3);
    }

    #[test]
    fn wider_text_measures_wider() {
        assert!(text_width("mmmm", 14.0, false) > text_width("iiii", 14.0, false) * 2.0);
        assert!(text_width("abc", 14.0, true) > text_width("abc", 14.0, false));
    }
}
