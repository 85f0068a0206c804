//! Images side by side in one figure, each with its label burned in above
//! it and one colour key for all: an equal-samples or equal-time pair that
//! stays a pair when it is pasted into a slide.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{ERROR_MAP_BAR, FONT, Figure, draw_key, err, look, save_png, text_width, title_font};
use crate::error::Result;
use crate::render::film::{Film, false_colour, to_display};

/// How a strip's films become colours, the same for every panel so that the
/// panels compare.
#[derive(Debug, Clone, Copy)]
pub enum Tone {
    /// Radiance × this exposure, clamped to [0, 1], sRGB: the key shows
    /// which radiance reaches white.
    Exposure(f64),
    /// Luminance / this value through the error maps' false colour.
    FalseColour(f64),
}

/// A labelled row of films at their native size (× `zoom`, nearest
/// neighbour) with one colour key. PNG only.
#[derive(Debug, Clone)]
pub struct Strip<'a> {
    pub title: String,
    pub panels: &'a [(String, Film)],
    pub tone: Tone,
    /// What the key's values are (shown under it).
    pub key_label: String,
    pub zoom: u32,
}

const TITLE: u32 = 30;
/// Room for a panel's label: two lines.
const LABEL: u32 = 34;
const GAP: u32 = 10;

impl<'a> Strip<'a> {
    /// The films `panels` (label, film) with one tone and key, at native size.
    pub fn new(
        title: impl Into<String>,
        panels: &'a [(String, Film)],
        tone: Tone,
        key_label: impl Into<String>,
    ) -> Strip<'a> {
        Strip {
            title: title.into(),
            panels,
            tone,
            key_label: key_label.into(),
            zoom: 1,
        }
    }

    /// Each pixel shown as `zoom` × `zoom` (small films).
    pub fn zoomed(mut self, zoom: u32) -> Strip<'a> {
        self.zoom = zoom;
        self
    }

    /// Write `dir/stem.png`; returns its file name.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<String> {
        let (w, h) = self.panel_size();
        let n = self.panels.len().max(1) as u32;
        let size = (
            n * w + (n - 1) * GAP + ERROR_MAP_BAR,
            TITLE + LABEL + h + 26,
        );
        let name = format!("{stem}.png");
        save_png(&dir.join(&name), size, self)?;
        Ok(name)
    }

    fn panel_size(&self) -> (u32, u32) {
        let z = self.zoom.max(1);
        self.panels.first().map_or((0, 0), |(_, f)| {
            (f.width() as u32 * z, f.height() as u32 * z)
        })
    }

    /// The tone as the figures' look draws it.
    fn tone(&self) -> Tone {
        let l = look();
        match self.tone {
            Tone::Exposure(e) => Tone::Exposure(e * l.exposure),
            Tone::FalseColour(m) => Tone::FalseColour(m * l.error_range),
        }
    }
}

impl Figure for Strip<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let (w, h) = self.panel_size();
        let tone = self.tone();
        root.draw_text(
            &self.title,
            &title_font(&self.title, 16, true, root)?.color(&BLACK),
            (4, 6),
        )
        .map_err(err)?;
        let top = (TITLE + LABEL) as i32;
        let z = self.zoom.max(1);
        for (k, (label, film)) in self.panels.iter().enumerate() {
            let x = (k as u32 * (w + GAP)) as i32;
            let (size, lines) = wrap(label, w as f64 - 4.0)?;
            for (j, line) in lines.iter().enumerate() {
                root.draw_text(
                    line,
                    &(FONT, size).into_font().color(&BLACK),
                    (x + 2, TITLE as i32 + 1 + j as i32 * (size as i32 + 3)),
                )
                .map_err(err)?;
            }
            let rgb = match tone {
                Tone::Exposure(e) => film.to_rgb8(e),
                Tone::FalseColour(m) => film.to_false_colour(m),
            };
            let big = crate::render::film::upscale(&rgb, z);
            let element = BitMapElement::with_owned_buffer((x, top), (w, h), big.into_raw())
                .ok_or("a panel's pixels do not match its size")?;
            root.draw(&element).map_err(err)?;
        }
        let x0 = (self.panels.len().max(1) as u32 * (w + GAP) - GAP) as i32 + 14;
        match tone {
            Tone::Exposure(e) => {
                let grey = |v: f64| {
                    let c = to_display(v * e);
                    RGBColor(c, c, c)
                };
                draw_key(
                    root,
                    (x0, top),
                    h as i32,
                    &grey,
                    1.0 / e,
                    &format!("colour key (right): {}", self.key_label),
                )
            }
            Tone::FalseColour(m) => {
                let colour = |v: f64| {
                    let [r, g, b] = false_colour(v / m);
                    RGBColor(r, g, b)
                };
                draw_key(
                    root,
                    (x0, top),
                    h as i32,
                    &colour,
                    m,
                    &format!("colour key (right): {}", self.key_label),
                )
            }
        }?;
        Ok(())
    }
}

/// `text` in at most two lines of at most `width` px, at the largest size
/// from 14 px down to 10 px that allows it (words are not split).
fn wrap(text: &str, width: f64) -> std::result::Result<(u32, Vec<String>), String> {
    for size in (10..=14).rev() {
        let mut lines: Vec<String> = Vec::new();
        for word in text.split(' ') {
            match lines.last_mut() {
                Some(l) if text_width(&format!("{l} {word}"), size as f64, false) <= width => {
                    l.push(' ');
                    l.push_str(word);
                }
                _ => lines.push(word.to_string()),
            }
        }
        if lines.len() <= 2
            && lines
                .iter()
                .all(|l| text_width(l, size as f64, false) <= width)
        {
            return Ok((size, lines));
        }
    }
    Err(format!(
        "the label {text:?} does not fit two lines of its {width} px wide panel"
    ))
}
