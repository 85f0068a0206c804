//! Images side by side in one figure, each with its label burned in above
//! it and one colour key for all: an equal-samples or equal-time pair that
//! stays a pair when it is pasted into a slide.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Block, ERROR_MAP_BAR, Figure, draw_key, err, look, save_png};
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

const GAP: u32 = 10;
/// The narrowest panel shown, in pixels (a label needs the room).
pub const MIN_PANEL: u32 = 150;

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
        let (title, labels) = self.blocks().map_err(crate::error::Error::failed)?;
        let size = (
            n * w + (n - 1) * GAP + ERROR_MAP_BAR,
            6 + title.height() + label_height(&labels) + h + 26,
        );
        let name = format!("{stem}.png");
        save_png(&dir.join(&name), size, self)?;
        Ok(name)
    }

    fn panel_size(&self) -> (u32, u32) {
        let z = self.zoom();
        self.panels.first().map_or((0, 0), |(_, f)| {
            (f.width() as u32 * z, f.height() as u32 * z)
        })
    }

    /// The enlargement shown: the one asked for, or more for a film so
    /// small that its label would not fit over it.
    fn zoom(&self) -> u32 {
        let w = self
            .panels
            .first()
            .map_or(1, |(_, f)| f.width() as u32)
            .max(1);
        self.zoom.max(MIN_PANEL.div_ceil(w)).max(1)
    }

    /// The title over the whole strip and each panel's label over its panel.
    fn blocks(&self) -> std::result::Result<(Block, Vec<Block>), String> {
        let (w, _) = self.panel_size();
        let n = self.panels.len().max(1) as u32;
        let width = n * w + (n - 1) * GAP + ERROR_MAP_BAR;
        let z = self.zoom();
        let title = if z > 1 {
            format!("{} (each pixel shown {z}×{z})", self.title)
        } else {
            self.title.clone()
        };
        let title = Block::set(&title, width as f64 - 8.0, 16, true)?;
        let labels = self
            .panels
            .iter()
            .map(|(l, _)| Block::set(l, w as f64 - 4.0, 14, false))
            .collect::<std::result::Result<_, _>>()?;
        Ok((title, labels))
    }

    /// The tone as the figures' look draws it.
    fn tone(&self) -> Tone {
        let l = look();
        match self.tone {
            Tone::Exposure(e) => Tone::Exposure(l.exposure_of(e)),
            Tone::FalseColour(m) => Tone::FalseColour(l.range_of(m)),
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
        let (title, labels) = self.blocks()?;
        title.draw(root, (4, 6))?;
        let label_top = 6 + title.height() as i32;
        let top = label_top + label_height(&labels) as i32;
        let z = self.zoom();
        for (k, ((_, film), label)) in self.panels.iter().zip(&labels).enumerate() {
            let x = (k as u32 * (w + GAP)) as i32;
            label.draw(root, (x + 2, label_top))?;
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

/// The height of the tallest label: the panels start below it.
fn label_height(labels: &[Block]) -> u32 {
    labels.iter().map(Block::height).max().unwrap_or(0)
}
