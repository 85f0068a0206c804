//! Figures: line charts (log or linear axes) and histogram panels, each
//! written as PNG and SVG with an embedded font, so no system fonts are needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::curve::CurvePoint;
use crate::error::{Error, Result};

mod canvas;
mod look;
mod strip;
use canvas::Canvas;
pub use canvas::text_width;
pub use look::{Look, look, set_look};
pub use strip::{MIN_PANEL, Strip, Tone};

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans is a valid font: failure here is a build defect.
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("embedded font is invalid"));
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("embedded font is invalid"));
    });
}

/// Categorical colours (Tableau 10), distinguishable in print and for most
/// colour-vision deficiencies.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One named curve, optionally with a shaded band (x, lo, hi) around it.
#[derive(Debug, Clone, Default)]
pub struct Line {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub band: Vec<(f64, f64, f64)>,
    pub dashed: bool,
    /// Draw a marker at every point (for sparse curves).
    pub markers: bool,
}

impl Line {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Line {
        Line {
            name: name.into(),
            points,
            ..Default::default()
        }
    }
    pub fn with_band(mut self, band: Vec<(f64, f64, f64)>) -> Line {
        self.band = band;
        self
    }
    pub fn dashed(mut self) -> Line {
        self.dashed = true;
        self
    }
    pub fn markers(mut self) -> Line {
        self.markers = true;
        self
    }

    /// A mean curve against run time, its 95% interval as a band.
    pub fn mean_vs_time(name: impl Into<String>, curve: &[CurvePoint]) -> Line {
        Line::banded(name, curve, |p| p.seconds.0)
    }

    /// A mean curve against work (steps, samples), its 95% interval as a band.
    pub fn mean_vs_steps(name: impl Into<String>, curve: &[CurvePoint]) -> Line {
        Line::banded(name, curve, |p| p.steps as f64)
    }

    /// The band's lower edge is kept above a twentieth of the mean, so a band
    /// that reaches 0 stays drawable on a log axis.
    fn banded(
        name: impl Into<String>,
        curve: &[CurvePoint],
        x: impl Fn(&CurvePoint) -> f64,
    ) -> Line {
        Line::new(name, curve.iter().map(|p| (x(p), p.error.value)).collect()).with_band(
            curve
                .iter()
                .filter(|p| p.error.hi.is_finite())
                .map(|p| (x(p), p.error.lo.max(p.error.value / 20.0), p.error.hi))
                .collect(),
        )
    }
}

/// A chart of lines against a common x axis.
#[derive(Debug, Clone, Default)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub lines: Vec<Line>,
    /// Horizontal reference lines (y, label).
    pub hlines: Vec<(f64, String)>,
    /// Where the legend goes.
    pub legend: Corner,
}

/// A corner of the plotting area.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Corner {
    #[default]
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    /// Halfway up the right edge (for curves that hug the top and bottom).
    MiddleRight,
}

impl LineChart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }
    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }
    pub fn log_x(mut self) -> Self {
        self.log_x = true;
        self
    }
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }
    pub fn line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }
    pub fn hline(mut self, y: f64, label: impl Into<String>) -> Self {
        self.hlines.push((y, label.into()));
        self
    }
    /// Put the legend in another corner, away from the curves.
    pub fn legend_at(mut self, corner: Corner) -> Self {
        self.legend = corner;
        self
    }

    /// Write `dir/stem.png` and `dir/stem.svg`; returns the PNG's file name.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<String> {
        save_both(dir, stem, (900, 560), self)
    }
}

/// A histogram with the reference density it should match.
#[derive(Debug, Clone, Default)]
pub struct HistPanel {
    pub title: String,
    pub edges: Vec<f64>,
    pub density: Vec<f64>,
    /// The exact (or quadrature) density as a fine curve.
    pub reference: Vec<(f64, f64)>,
    pub reference_name: String,
}

/// Histogram panels side by side (in `cols` columns) under one title.
pub fn save_histograms(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &[HistPanel],
    cols: usize,
) -> Result<String> {
    let (fig, size) = hist_figure(title, panels, cols);
    save_both(dir, stem, size, &fig)
}

/// Histogram panels as one PNG file at `path`.
pub fn save_histograms_png(
    path: &Path,
    title: &str,
    panels: &[HistPanel],
    cols: usize,
) -> Result<()> {
    let (fig, size) = hist_figure(title, panels, cols);
    save_png(path, size, &fig)
}

/// A histogram panel and a line chart side by side under one title (the
/// playground's histogram beside its chains' traces), as one PNG at `path`.
pub fn save_histogram_and_chart_png(
    path: &Path,
    title: &str,
    panel: &HistPanel,
    chart: &LineChart,
) -> Result<()> {
    let fig = PairFigure {
        title,
        panel,
        chart,
    };
    save_png(path, (1380, 500), &fig)
}

struct PairFigure<'a> {
    title: &'a str,
    panel: &'a HistPanel,
    chart: &'a LineChart,
}

impl Figure for PairFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let root = root
            .titled(self.title, title_font(self.title, 22, true, root)?)
            .map_err(err)?;
        let (left, right) = root.split_horizontally(700);
        let ymax = self
            .panel
            .density
            .iter()
            .chain(self.panel.reference.iter().map(|(_, y)| y))
            .fold(0.0f64, |m, &v| if v.is_finite() { m.max(v) } else { m })
            * 1.08;
        draw_histogram(&left, self.panel, ymax.max(1e-300))?;
        draw_line_chart(&right, self.chart)
    }
}

fn hist_figure<'a>(
    title: &'a str,
    panels: &'a [HistPanel],
    cols: usize,
) -> (HistFigure<'a>, (u32, u32)) {
    let cols = cols.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let panel_width = if cols == 1 { 760 } else { 420 };
    let size = (panel_width * cols as u32, 340 * rows as u32 + 50);
    let fig = HistFigure {
        title,
        panels,
        rows,
        cols,
    };
    (fig, size)
}

/// Something drawable on any plotters backend.
trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

impl Figure for LineChart {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        draw_line_chart(root, self)
    }
}

struct HistFigure<'a> {
    title: &'a str,
    panels: &'a [HistPanel],
    rows: usize,
    cols: usize,
}

impl Figure for HistFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let root = root
            .titled(self.title, title_font(self.title, 24, true, root)?)
            .map_err(err)?;
        let areas = root.split_evenly((self.rows, self.cols));
        let ymax = self
            .panels
            .iter()
            .flat_map(|p| p.density.iter().chain(p.reference.iter().map(|(_, y)| y)))
            .fold(0.0f64, |m, &v| if v.is_finite() { m.max(v) } else { m })
            * 1.08;
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_histogram(area, panel, ymax.max(1e-300))?;
        }
        Ok(())
    }
}

/// The smallest title size a figure may shrink its title to.
pub const MIN_TITLE: u32 = 11;

/// The font of a title: `size` px, or the largest size down to
/// [`MIN_TITLE`] at which `text` fits inside `area` with a margin each
/// side. A title that does not fit even then is a defect of the figure,
/// reported, never cut at the canvas's edges.
fn title_font<DB: DrawingBackend>(
    text: &str,
    size: u32,
    bold: bool,
    area: &DrawingArea<DB, Shift>,
) -> std::result::Result<FontDesc<'static>, String> {
    let room = area.dim_in_pixel().0 as f64 - 16.0;
    let fits = |s: u32| canvas::text_width(text, s as f64, bold) <= room;
    let fitted = (MIN_TITLE..=size).rev().find(|&s| fits(s)).ok_or_else(|| {
        format!(
            "the title {text:?} does not fit its {} px wide figure even at {MIN_TITLE} px",
            area.dim_in_pixel().0
        )
    })?;
    let font = (FONT, fitted).into_font();
    Ok(if bold {
        font.style(FontStyle::Bold)
    } else {
        font
    })
}

/// Text set in lines that fit a width: at the largest size from `largest`
/// down to 12 px in at most two lines, else down to 10 px in at most four
/// (words are never split).
struct Block {
    size: u32,
    bold: bool,
    lines: Vec<String>,
}

impl Block {
    fn set(text: &str, width: f64, largest: u32, bold: bool) -> std::result::Result<Block, String> {
        let fits = |l: &str, size: u32| canvas::text_width(l, size as f64, bold) <= width;
        for (smallest, most) in [(12, 2), (10, 4)] {
            for size in (smallest..=largest.max(smallest)).rev() {
                let mut lines: Vec<String> = Vec::new();
                for word in text.split(' ') {
                    match lines.last_mut() {
                        Some(l) if fits(&format!("{l} {word}"), size) => {
                            l.push(' ');
                            l.push_str(word);
                        }
                        _ => lines.push(word.to_string()),
                    }
                }
                if lines.len() <= most && lines.iter().all(|l| fits(l, size)) {
                    return Ok(Block { size, bold, lines });
                }
            }
        }
        Err(format!(
            "the text {text:?} does not fit four lines of its {width} px wide space"
        ))
    }

    /// Height in pixels, with a margin below.
    fn height(&self) -> u32 {
        self.lines.len() as u32 * (self.size + 3) + 6
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x, y): (i32, i32),
    ) -> std::result::Result<(), String> {
        let font = (FONT, self.size).into_font();
        let font = if self.bold {
            font.style(FontStyle::Bold)
        } else {
            font
        };
        for (j, line) in self.lines.iter().enumerate() {
            root.draw_text(
                line,
                &font.color(&BLACK),
                (x, y + j as i32 * (self.size as i32 + 3)),
            )
            .map_err(err)?;
        }
        Ok(())
    }
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("plotting failed: {e:?}")
}

fn failed(e: String) -> Error {
    Error::failed(e)
}

fn save_both<F: Figure>(dir: &Path, stem: &str, size: (u32, u32), fig: &F) -> Result<String> {
    save_png(&dir.join(format!("{stem}.png")), size, fig)?;
    save_svg(&dir.join(format!("{stem}.svg")), size, fig)?;
    Ok(format!("{stem}.png"))
}

/// Drawn into an RGB buffer by plotters, encoded by the `image` crate (the
/// one PNG encoder of the workbench).
fn save_png<F: Figure>(path: &Path, size: (u32, u32), fig: &F) -> Result<()> {
    register_font();
    let s = look().scale;
    let device = (size.0 * s, size.1 * s);
    let mut buffer = vec![0u8; device.0 as usize * device.1 as usize * 3];
    {
        let root =
            Canvas::new(BitMapBackend::with_buffer(&mut buffer, device), s).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(failed)?;
        fig.draw(&root).map_err(failed)?;
        root.present().map_err(err).map_err(failed)?;
    }
    image::RgbImage::from_raw(device.0, device.1, buffer)
        .ok_or_else(|| Error::failed("plot buffer has the wrong size"))?
        .save(path)
        .map_err(|e| Error::failed(format!("cannot write {}: {e}", path.display())))
}

fn save_svg<F: Figure>(path: &Path, size: (u32, u32), fig: &F) -> Result<()> {
    register_font();
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(err).map_err(failed)?;
    fig.draw(&root).map_err(failed)?;
    root.present()
        .map_err(|e| Error::failed(format!("cannot write {}: {e:?}", path.display())))
}

/// Tick label for a value shown on a log10 axis.
fn log_label(v: f64) -> String {
    let x = 10f64.powf(v);
    if (v - v.round()).abs() < 1e-9 {
        let k = v.round() as i32;
        if (-3..=4).contains(&k) {
            format_number(10f64.powi(k))
        } else {
            format!("1e{k}")
        }
    } else {
        format_number(x)
    }
}

/// A number in at most 3 significant digits, without trailing zeros.
pub fn format_number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let digits = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn to_axis(v: f64, log: bool) -> Option<f64> {
    let t = if log {
        if v > 0.0 { v.log10() } else { return None }
    } else {
        v
    };
    t.is_finite().then_some(t)
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_line_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &LineChart,
) -> std::result::Result<(), String> {
    let xs = c
        .lines
        .iter()
        .flat_map(|l| {
            l.points
                .iter()
                .map(|p| p.0)
                .chain(l.band.iter().map(|b| b.0))
        })
        .filter_map(|v| to_axis(v, c.log_x));
    let (x0, x1) = span(xs);
    let ys = c
        .lines
        .iter()
        .flat_map(|l| {
            l.points
                .iter()
                .map(|p| p.1)
                .chain(l.band.iter().flat_map(|b| [b.1, b.2]))
        })
        .chain(c.hlines.iter().map(|h| h.0))
        .filter_map(|v| to_axis(v, c.log_y));
    let (y0, y1) = span(ys);

    let mut chart = ChartBuilder::on(root)
        .caption(&c.title, title_font(&c.title, 22, true, root)?)
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    // A linear tick meant to be 0 arrives as ±1e-17: show it as 0.
    let snap = |v: f64, lo: f64, hi: f64| if v.abs() < 1e-9 * (hi - lo) { 0.0 } else { v };
    let fx = |v: &f64| {
        if c.log_x {
            log_label(*v)
        } else {
            format_number(snap(*v, x0, x1))
        }
    };
    let fy = |v: &f64| {
        if c.log_y {
            log_label(*v)
        } else {
            format_number(snap(*v, y0, y1))
        }
    };
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;

    for (i, l) in c.lines.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        if !l.band.is_empty() {
            let mut poly: Vec<(f64, f64)> = l
                .band
                .iter()
                .filter_map(|b| Some((to_axis(b.0, c.log_x)?, to_axis(b.2, c.log_y)?)))
                .collect();
            let lower: Vec<(f64, f64)> = l
                .band
                .iter()
                .rev()
                .filter_map(|b| Some((to_axis(b.0, c.log_x)?, to_axis(b.1, c.log_y)?)))
                .collect();
            poly.extend(lower);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    colour.mix(0.18).filled(),
                )))
                .map_err(err)?;
        }
        let pts: Vec<(f64, f64)> = l
            .points
            .iter()
            .filter_map(|p| Some((to_axis(p.0, c.log_x)?, to_axis(p.1, c.log_y)?)))
            .collect();
        let style = ShapeStyle::from(colour).stroke_width(2);
        let series = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(err)?
        };
        series.label(&l.name).legend(move |(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 22, y)],
                ShapeStyle::from(colour).stroke_width(2),
            )
        });
        if l.markers {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(err)?;
        }
    }
    for (j, (y, label)) in c.hlines.iter().enumerate() {
        if let Some(ya) = to_axis(*y, c.log_y) {
            let colour = RGBColor(60, 60, 60);
            let style = ShapeStyle::from(colour).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, ya), (x1, ya)],
                    4 + 2 * j as u32,
                    4,
                    style,
                ))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
        }
    }
    chart
        .configure_series_labels()
        .position(match c.legend {
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::MiddleRight => SeriesLabelPosition::MiddleRight,
        })
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((FONT, 14))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn draw_histogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &HistPanel,
    ymax: f64,
) -> std::result::Result<(), String> {
    let (x0, x1) = (p.edges[0], *p.edges.last().unwrap());
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, title_font(&p.title, 17, false, area)?)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(52)
        .build_cartesian_2d(x0..x1, 0.0..ymax)
        .map_err(err)?;
    let f = |v: &f64| format_number(*v);
    chart
        .configure_mesh()
        .x_desc("x")
        .y_desc("probability density")
        .x_label_formatter(&f)
        .y_label_formatter(&f)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)?;
    let bar = PALETTE[0].mix(0.55).filled();
    chart
        .draw_series(
            p.edges
                .windows(2)
                .zip(&p.density)
                .map(|(e, &d)| Rectangle::new([(e[0], 0.0), (e[1], d.min(ymax))], bar)),
        )
        .map_err(err)?
        .label("Metropolis histogram")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], bar));
    let red = ShapeStyle::from(PALETTE[3]).stroke_width(2);
    chart
        .draw_series(LineSeries::new(p.reference.iter().copied(), red))
        .map_err(err)?
        .label(&p.reference_name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperMiddle)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(190, 190, 190))
        .label_font((FONT, 12))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// A ratio measured over a grid of two scales (e.g. resolution × time step),
/// each cell coloured on a log scale centred on 1 (blue below, red above,
/// white at 1) and labelled with its value and 95% interval; the ratio = 1
/// contour (ln ratio interpolated linearly between cell centres); one cell
/// outlined (the slide's setting). Cells are equally spaced whatever the
/// scales' values: the axes are labelled with them.
#[derive(Debug, Clone, Default)]
pub struct RatioMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Column and row labels, left to right and bottom to top.
    pub columns: Vec<String>,
    pub rows: Vec<String>,
    /// `cells[row][column]`: the ratio with its interval, if measured.
    pub cells: Vec<Vec<Option<crate::stats::Estimate>>>,
    /// (row, column, label) of the outlined cell.
    pub mark: Option<(usize, usize, String)>,
}

impl RatioMap {
    /// Write `dir/stem.png` and `dir/stem.svg`; returns the PNG's file name.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<String> {
        let w = (150 * self.columns.len().max(1) + 200) as u32;
        let h = (86 * self.rows.len().max(1) + 190) as u32;
        save_both(dir, stem, (w.max(700), h), self)
    }

    /// The ratio = 1 contour in cell coordinates (marching squares on
    /// ln ratio at the cell centres): segments ((x0, y0), (x1, y1)).
    pub fn contour(&self) -> Vec<((f64, f64), (f64, f64))> {
        let g = |r: usize, c: usize| -> Option<f64> {
            self.cells
                .get(r)?
                .get(c)?
                .and_then(|e| (e.value > 0.0).then(|| e.value.ln()))
        };
        let mut out = Vec::new();
        for r in 0..self.rows.len().saturating_sub(1) {
            for c in 0..self.columns.len().saturating_sub(1) {
                let corners = [(c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1)];
                let Some(v) = corners
                    .iter()
                    .map(|&(x, y)| g(y, x))
                    .collect::<Option<Vec<f64>>>()
                else {
                    continue;
                };
                let mut pts = Vec::new();
                for k in 0..4 {
                    let (a, b) = (v[k], v[(k + 1) % 4]);
                    if (a < 0.0) != (b < 0.0) {
                        let s = a / (a - b);
                        let (p, q) = (corners[k], corners[(k + 1) % 4]);
                        pts.push((
                            p.0 as f64 + s * (q.0 as f64 - p.0 as f64),
                            p.1 as f64 + s * (q.1 as f64 - p.1 as f64),
                        ));
                    }
                }
                for pair in pts.chunks(2) {
                    if let [a, b] = pair {
                        out.push((*a, *b));
                    }
                }
            }
        }
        out
    }
}

/// A per-pixel quantity in false colour (linear, 0 black … `max` pale
/// yellow, the scale of [`crate::render::film::false_colour`]), shown at
/// `scale`× its native size with a labelled colour bar to its right: an
/// error map whose colours can be read as numbers. PNG only (an SVG of
/// every pixel would be megabytes).
#[derive(Debug, Clone)]
pub struct ErrorMap {
    pub title: String,
    pub width: usize,
    pub height: usize,
    /// Row-major from the top-left; NaN draws magenta.
    pub values: Vec<f64>,
    pub max: f64,
    pub scale: u32,
    /// What the colours measure (shown above the bar).
    pub bar_label: String,
}

/// Width of the colour bar's column to the right of an [`ErrorMap`] (the
/// PNG is this much wider than the map at its scale).
pub const ERROR_MAP_BAR: u32 = 150;

impl ErrorMap {
    /// Write `dir/stem.png`; returns its file name.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<String> {
        let (w, h) = (
            self.width as u32 * self.scale,
            self.height as u32 * self.scale,
        );
        let name = format!("{stem}.png");
        let title = self.title_block().map_err(failed)?;
        save_png(
            &dir.join(&name),
            (w + ERROR_MAP_BAR, h + 6 + title.height() + 24),
            self,
        )?;
        Ok(name)
    }

    fn title_block(&self) -> std::result::Result<Block, String> {
        let width = self.width as u32 * self.scale.max(1) + ERROR_MAP_BAR;
        Block::set(&self.title, width as f64 - 8.0, 15, false)
    }
}

impl Figure for ErrorMap {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        use crate::render::film::false_colour;
        let s = self.scale.max(1) as i32;
        let (w, h) = (self.width as i32 * s, self.height as i32 * s);
        let title = self.title_block()?;
        let top = 6 + title.height() as i32;
        let max = look().range_of(self.max);
        title.draw(root, (4, 6))?;
        let colour = |x: f64| {
            let [r, g, b] = false_colour(x / max);
            RGBColor(r, g, b)
        };
        for (k, &v) in self.values.iter().enumerate() {
            let (i, j) = ((k % self.width) as i32, (k / self.width) as i32);
            root.draw(&Rectangle::new(
                [(i * s, top + j * s), ((i + 1) * s, top + (j + 1) * s)],
                colour(v).filled(),
            ))
            .map_err(err)?;
        }
        draw_key(root, (w + 14, top), h, &colour, max, &self.bar_label)
    }
}

/// A colour key: a vertical bar from 0 (bottom) to `max` (top) at `at`,
/// `h` px tall, five labelled ticks (the top one "≥ max", since colours
/// saturate there), and `label` under it.
fn draw_key<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (x0, top): (i32, i32),
    h: i32,
    colour: &dyn Fn(f64) -> RGBColor,
    max: f64,
    label: &str,
) -> std::result::Result<(), String> {
    for y in 0..h {
        let v = max * (1.0 - y as f64 / (h - 1).max(1) as f64);
        root.draw(&Rectangle::new(
            [(x0, top + y), (x0 + 18, top + y + 1)],
            colour(v).filled(),
        ))
        .map_err(err)?;
    }
    root.draw(&Rectangle::new(
        [(x0, top), (x0 + 18, top + h)],
        BLACK.stroke_width(1),
    ))
    .map_err(err)?;
    for t in 0..=4 {
        let f = t as f64 / 4.0;
        let y = top + ((1.0 - f) * (h - 1) as f64).round() as i32;
        let text = if t == 4 {
            format!("≥ {}", format_number(max))
        } else {
            format_number(max * f)
        };
        root.draw(&PathElement::new(vec![(x0 + 18, y), (x0 + 23, y)], BLACK))
            .map_err(err)?;
        root.draw_text(
            &text,
            &(FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center)),
            (x0 + 26, y),
        )
        .map_err(err)?;
    }
    root.draw_text(
        label,
        &(FONT, 12).into_font().color(&BLACK),
        (4, top + h + 6),
    )
    .map_err(err)?;
    Ok(())
}

/// Text of `size` in `colour`, centred horizontally at its point.
fn centred_text(size: u32, colour: RGBColor, v: VPos) -> TextStyle<'static> {
    (FONT, size)
        .into_font()
        .color(&colour)
        .pos(Pos::new(HPos::Center, v))
}

/// Blue (ratio ≤ 1/10) through white (1) to red (≥ 10), on ln ratio.
fn ratio_colour(r: f64) -> RGBColor {
    if !(r > 0.0 && r.is_finite()) {
        return RGBColor(200, 200, 200);
    }
    let s = (r.ln() / 10f64.ln()).clamp(-1.0, 1.0);
    let (end, s) = if s < 0.0 {
        ((44.0, 110.0, 190.0), -s)
    } else {
        ((200.0, 50.0, 40.0), s)
    };
    let mix = |e: f64| (255.0 + (e - 255.0) * s).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

impl Figure for RatioMap {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let (nx, ny) = (self.columns.len().max(1), self.rows.len().max(1));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, title_font(&self.title, 20, true, root)?)
            .margin(14)
            .margin_bottom(34)
            .x_label_area_size(52)
            .y_label_area_size(90)
            .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
            .map_err(err)?;
        let pick = |labels: &[String], v: f64| -> String {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let fx = |v: &f64| pick(&self.columns, *v);
        let fy = |v: &f64| pick(&self.rows, *v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_labels(4 * nx + 1)
            .y_labels(4 * ny + 1)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .draw()
            .map_err(err)?;
        for (r, row) in self.cells.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let (x, y) = (c as f64, r as f64);
                let colour = cell.map_or(RGBColor(225, 225, 225), |e| ratio_colour(e.value));
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        colour.filled(),
                    )))
                    .map_err(err)?;
                let Some(e) = cell else { continue };
                let verdict = if e.hi < 1.0 {
                    "< 1"
                } else if e.lo > 1.0 {
                    "> 1"
                } else {
                    "≈ 1?"
                };
                let lines = [
                    (format!("{}  ({verdict})", format_number(e.value)), 0.12, 15),
                    (
                        format!("[{}, {}]", format_number(e.lo), format_number(e.hi)),
                        -0.18,
                        12,
                    ),
                ];
                for (text, dy, size) in lines {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            text,
                            (x, y + dy),
                            centred_text(size, BLACK, VPos::Center),
                        )))
                        .map_err(err)?;
                }
            }
        }
        let contour = ShapeStyle::from(BLACK).stroke_width(3);
        for (a, b) in self.contour() {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![a, b], contour)))
                .map_err(err)?;
        }
        if let Some((r, c, _)) = &self.mark {
            let (x, y) = (*c as f64, *r as f64);
            let style = ShapeStyle::from(RGBColor(20, 20, 20)).stroke_width(4);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.46, y - 0.46), (x + 0.46, y + 0.46)],
                    style,
                )))
                .map_err(err)?;
        }
        // The key under the plot, where it hides no cell.
        let (w, h) = root.dim_in_pixel();
        let key = format!(
            "black line: ratio = 1{}; (< 1) / (> 1): the 95% interval is below / above 1, (≈ 1?): unresolved",
            self.mark
                .as_ref()
                .map_or(String::new(), |(_, _, l)| format!("; outlined cell: {l}"))
        );
        root.draw(&Text::new(
            key,
            (w as i32 / 2, h as i32 - 12),
            centred_text(13, RGBColor(60, 60, 60), VPos::Bottom),
        ))
        .map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod ratio_map_tests {
    use super::*;
    use crate::stats::Estimate;

    #[test]
    fn the_contour_crosses_where_the_ratio_passes_one() {
        // ln ratio = x − 0.5 in cell units: the contour is the line x = 0.5.
        let e = |v: f64| Some(Estimate::exact(v, 4));
        let m = RatioMap {
            columns: vec!["a".into(), "b".into()],
            rows: vec!["p".into(), "q".into()],
            cells: vec![
                vec![e((-0.5f64).exp()), e(0.5f64.exp())],
                vec![e((-0.5f64).exp()), e(0.5f64.exp())],
            ],
            ..Default::default()
        };
        let c = m.contour();
        assert_eq!(c.len(), 1);
        let ((x0, _), (x1, _)) = c[0];
        assert!((x0 - 0.5).abs() < 1e-12 && (x1 - 0.5).abs() < 1e-12);
    }
}

#[cfg(test)]
mod title_tests {
    use super::*;

    fn chart(title: &str) -> LineChart {
        LineChart::new(title, "x", "y").line(Line::new("a", vec![(1.0, 1.0), (2.0, 3.0)]))
    }

    #[test]
    fn a_long_title_shrinks_to_fit_and_one_that_cannot_is_an_error() {
        let dir = std::env::temp_dir().join(format!("metro-title-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // Wider than the canvas at 22 px, narrower at 11 px: drawn, smaller.
        let long = "a title that is much too long for its canvas at the default size of twenty-two pixels, really";
        assert!(text_width(long, 22.0, true) > 900.0);
        chart(long).save(&dir, "long").expect("shrunk to fit");
        // Too long at any allowed size: reported, never clipped.
        let absurd = long.repeat(3);
        let e = chart(&absurd).save(&dir, "absurd").unwrap_err();
        assert!(e.to_string().contains("does not fit"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
