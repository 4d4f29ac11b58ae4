//! The figure: a titled grid of panels, and the PNG / SVG writers.

use crate::chart::{draw_bars, draw_geometry, draw_note, draw_time_series, PlotArea};
use crate::draw::{fit_font, Ctx, TEXT};
use crate::error::{draw_err, PlotError};
use crate::heatmap::draw_heatmap;
use crate::panel::Panel;
use crate::style::Rgb;
use crate::view3d::draw_view3d;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::io::Write;
use std::path::Path;

/// The SVG canvas is this many times finer than its nominal size (it is
/// scaled back by its `viewBox`), for half-pixel precision.
const SVG_SUPERSAMPLE: u32 = 2;

/// The largest accepted canvas side, in output pixels.
pub const MAX_SIDE: u32 = 16_384;

/// A rectangle of grid cells: the panel's top-left cell and its extent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cell {
    /// Top row (0-based).
    pub row: usize,
    /// Left column (0-based).
    pub col: usize,
    /// Number of rows covered (at least 1).
    pub row_span: usize,
    /// Number of columns covered (at least 1).
    pub col_span: usize,
}

impl Cell {
    /// A single cell.
    pub fn at(row: usize, col: usize) -> Cell {
        Cell::span(row, col, 1, 1)
    }

    /// A block of `row_span` × `col_span` cells with its top-left at `(row, col)`.
    pub fn span(row: usize, col: usize, row_span: usize, col_span: usize) -> Cell {
        Cell {
            row,
            col,
            row_span: row_span.max(1),
            col_span: col_span.max(1),
        }
    }
}

/// A titled grid of panels drawn on one canvas.
///
/// Panels added with [`Figure::push`] fill the free cells in row-major
/// order; [`Figure::place`] puts one at an explicit (possibly multi-cell)
/// position. Without [`Figure::with_grid`] the grid is chosen to be about
/// square for the number of panels. If pushed panels do not fit, rows are
/// added.
///
/// ```
/// use evade_plot::{Figure, Series, TimeSeriesChart};
/// let mut fig = Figure::new("Demo");
/// fig.push(
///     TimeSeriesChart::new("Distance", "t [s]", "d [m]")
///         .series(Series::new("d", (0..10).map(|i| (i as f64, (i * i) as f64)))),
/// );
/// let svg = fig.render_svg(640, 480).unwrap();
/// assert!(svg.contains("</svg>"));
/// ```
#[derive(Clone, Debug)]
pub struct Figure {
    title: String,
    grid: Option<(usize, usize)>,
    subtitle: Vec<String>,
    items: Vec<(Panel, Option<Cell>)>,
    font_scale: f64,
    supersample: u32,
}

impl Figure {
    /// An empty figure with a title (empty for none) and an automatic grid.
    pub fn new(title: impl Into<String>) -> Figure {
        Figure {
            title: title.into(),
            grid: None,
            subtitle: Vec::new(),
            items: Vec::new(),
            font_scale: 1.0,
            supersample: 2,
        }
    }

    /// An empty figure with a fixed grid of `rows` × `cols` cells.
    pub fn with_grid(title: impl Into<String>, rows: usize, cols: usize) -> Figure {
        let mut f = Figure::new(title);
        f.grid = Some((rows.max(1), cols.max(1)));
        f
    }

    /// A figure holding a single panel and no figure title.
    pub fn single(panel: impl Into<Panel>) -> Figure {
        let mut f = Figure::new("");
        f.push(panel);
        f
    }

    /// Adds a line under the title (e.g. the assumptions behind the figure).
    pub fn subtitle(&mut self, line: impl Into<String>) -> &mut Figure {
        self.subtitle.push(line.into());
        self
    }

    /// Adds a panel in the next free cell.
    pub fn push(&mut self, panel: impl Into<Panel>) -> &mut Figure {
        self.items.push((panel.into(), None));
        self
    }

    /// Adds a panel at an explicit cell block. Blocks beyond the grid make
    /// it grow; overlapping blocks are drawn in insertion order.
    pub fn place(&mut self, panel: impl Into<Panel>, cell: Cell) -> &mut Figure {
        self.items.push((panel.into(), Some(cell)));
        self
    }

    /// Scales all text and line widths (default 1).
    pub fn font_scale(&mut self, scale: f64) -> &mut Figure {
        self.font_scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        self
    }

    /// Sets the PNG supersampling factor (1 to 4, default 2): the canvas is
    /// drawn that many times larger and averaged down, which anti-aliases
    /// lines. SVG output is unaffected.
    pub fn supersample(&mut self, factor: u32) -> &mut Figure {
        self.supersample = factor.clamp(1, 4);
        self
    }

    /// The panels, in insertion order.
    pub fn panels(&self) -> impl Iterator<Item = &Panel> {
        self.items.iter().map(|(p, _)| p)
    }

    /// The cell block of every panel (insertion order) and the grid size.
    /// Explicit blocks are taken first; pushed panels fill the free cells in
    /// row-major order, adding rows when the grid is full.
    pub fn cells(&self) -> (Vec<Cell>, (usize, usize)) {
        let fixed = self.items.iter().filter_map(|(_, c)| *c);
        let auto = self.items.iter().filter(|(_, c)| c.is_none()).count();
        let (rows, cols) = self.grid.unwrap_or_else(|| {
            let cols = ((auto as f64).sqrt().ceil() as usize).max(1);
            (auto.div_ceil(cols).max(1), cols)
        });
        let cols = fixed
            .clone()
            .map(|c| c.col + c.col_span)
            .fold(cols, usize::max);
        let mut used: Vec<bool> = Vec::new();
        let mark = |used: &mut Vec<bool>, c: Cell| {
            used.resize(used.len().max((c.row + c.row_span) * cols), false);
            for r in c.row..c.row + c.row_span {
                for k in c.col..c.col + c.col_span {
                    used[r * cols + k] = true;
                }
            }
        };
        fixed.for_each(|c| mark(&mut used, c));
        let mut next = 0;
        let out: Vec<Cell> = self
            .items
            .iter()
            .map(|(_, c)| {
                c.unwrap_or_else(|| {
                    while used.get(next) == Some(&true) {
                        next += 1;
                    }
                    let cell = Cell::at(next / cols, next % cols);
                    mark(&mut used, cell);
                    cell
                })
            })
            .collect();
        (out, (rows.max(used.len().div_ceil(cols)), cols))
    }

    fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(PlotError::InvalidSize { width, height });
        }
        Ok(())
    }

    /// Size (canvas pixels) of the figure title: a step above the panel
    /// titles, growing with the canvas.
    fn title_size(&self, ctx: &Ctx, w: u32, h: u32) -> f64 {
        let (_, (rows, cols)) = self.cells();
        let cell = (w / cols as u32).min(h / rows as u32);
        let panel = crate::draw::Metrics::for_panel(ctx, (cell, cell)).title;
        let by_canvas =
            (w.min(h) as f64 / ctx.ss / 55.0).clamp(15.0, 34.0) * ctx.font_scale * ctx.ss;
        by_canvas.max(1.3 * panel)
    }

    /// The canvas pixel rectangles `(x0, y0, x1, y1)` of every panel.
    fn rects(&self, ctx: &Ctx, w: u32, h: u32) -> Vec<(i32, i32, i32, i32)> {
        let (cells, (rows, cols)) = self.cells();
        let lines =
            !self.title.is_empty() as usize as f64 * 1.9 + self.subtitle.len() as f64 * 1.05;
        let top =
            lines * self.title_size(ctx, w, h) * if self.subtitle.is_empty() { 1.0 } else { 0.92 };
        let (gw, gh) = (
            w as f64 / cols as f64,
            (h as f64 - top).max(1.0) / rows as f64,
        );
        cells
            .iter()
            .map(|c| {
                let x = |k: usize| ((k as f64 * gw).round() as i32).min(w as i32);
                let y = |k: usize| ((top + k as f64 * gh).round() as i32).min(h as i32);
                (
                    x(c.col),
                    y(c.row),
                    x(c.col + c.col_span),
                    y(c.row + c.row_span),
                )
            })
            .collect()
    }

    /// Draws the figure; returns the plot area of every 2D panel.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        ctx: Ctx,
    ) -> Result<Vec<Option<PlotArea>>, PlotError> {
        let (w, h) = root.dim_in_pixel();
        root.fill(&WHITE).map_err(draw_err)?;
        let size = self.title_size(&ctx, w, h);
        let mut y = 0.45 * size;
        let top = Pos::new(HPos::Center, VPos::Top);
        // One centred line of the title block, then `advance` title sizes down.
        let mut line = |text: &String, s: f64, bold: bool, color: Rgb, advance: f64| {
            let font = fit_font(&ctx, root, text, s, bold, 0.97 * w as f64);
            let (at, style) = ((w as i32 / 2, y as i32), font.color(&color.rgba(1.0)));
            y += advance * size;
            root.draw(&Text::new(text.clone(), at, style.pos(top)))
                .map_err(draw_err)
        };
        if !self.title.is_empty() {
            line(&self.title, size, true, TEXT, 1.45)?;
        }
        for l in &self.subtitle {
            line(l, 0.62 * size, false, Rgb(70, 70, 70), 0.96)?;
        }
        let mut out = Vec::new();
        for ((panel, _), (x0, y0, x1, y1)) in self.items.iter().zip(self.rects(&ctx, w, h)) {
            if x1 - x0 < 8 || y1 - y0 < 8 {
                out.push(None);
                continue;
            }
            let sub = root
                .clone()
                .shrink((x0, y0), ((x1 - x0) as u32, (y1 - y0) as u32));
            out.push(draw_panel(ctx, &sub, panel)?);
        }
        Ok(out)
    }

    /// The data-to-pixel mapping of every 2D panel (insertion order; `None`
    /// for 3D views and notes), in output pixels of a figure of this size.
    /// It is exact for SVG output and for PNG output at the default
    /// supersampling.
    pub fn frames(&self, width: u32, height: u32) -> Vec<Option<Frame>> {
        let ss = SVG_SUPERSAMPLE as f64;
        let [cw, ch] = [width, height].map(|v| v.max(1) * SVG_SUPERSAMPLE);
        let mut sink = String::new();
        let root = SVGBackend::with_string(&mut sink, (cw, ch)).into_drawing_area();
        let areas = self.draw(&root, self.ctx(ss)).unwrap_or_default();
        let to_output = |a: PlotArea| Frame {
            left: a.left / ss,
            right: a.right / ss,
            top: a.top / ss,
            bottom: a.bottom / ss,
            ..a
        };
        areas.into_iter().map(|a| a.map(to_output)).collect()
    }

    fn ctx(&self, ss: f64) -> Ctx {
        Ctx {
            ss,
            font_scale: self.font_scale,
        }
    }

    /// Renders to an SVG document of `width` × `height` pixels.
    pub fn render_svg(&self, width: u32, height: u32) -> Result<String, PlotError> {
        Self::check_size(width, height)?;
        let (cw, ch) = (width * SVG_SUPERSAMPLE, height * SVG_SUPERSAMPLE);
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (cw, ch)).into_drawing_area();
            self.draw(&root, self.ctx(SVG_SUPERSAMPLE as f64))?;
            root.present().map_err(draw_err)?;
        }
        let header = format!("<svg width=\"{cw}\" height=\"{ch}\"");
        if out.starts_with(&header) {
            out.replace_range(
                ..header.len(),
                &format!("<svg width=\"{width}\" height=\"{height}\""),
            );
        }
        Ok(out)
    }

    /// Renders to a packed 8-bit RGB buffer of `width` × `height` pixels
    /// (row-major, 3 bytes per pixel). The canvas is drawn `supersample`
    /// times larger and averaged down: plotters' bitmap backend does not
    /// anti-alias lines.
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        Self::check_size(width, height)?;
        let s = self.supersample.clamp(1, 4) as usize;
        let (cw, ch) = (width as usize * s, height as usize * s);
        let mut canvas = vec![255u8; cw * ch * 3];
        {
            let root =
                BitMapBackend::with_buffer(&mut canvas, (cw as u32, ch as u32)).into_drawing_area();
            self.draw(&root, self.ctx(s as f64))?;
            root.present().map_err(draw_err)?;
        }
        if s == 1 {
            return Ok(canvas);
        }
        let (w, h, n) = (width as usize, height as usize, (s * s) as u32);
        let mut out = vec![0u8; w * h * 3];
        for (o, px) in out.chunks_exact_mut(3).enumerate() {
            let (x, y) = (o % w, o / w);
            let mut acc = [0u32; 3];
            for dy in 0..s {
                let row = &canvas[((y * s + dy) * cw + x * s) * 3..][..s * 3];
                for (k, v) in row.iter().enumerate() {
                    acc[k % 3] += *v as u32;
                }
            }
            for k in 0..3 {
                px[k] = ((acc[k] + n / 2) / n) as u8;
            }
        }
        Ok(out)
    }

    /// Renders to PNG bytes.
    pub fn render_png(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        let rgb = self.render_rgb(width, height)?;
        let encode_err = |e: png::EncodingError| PlotError::Encode(e.to_string());
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(encode_err)?;
        wr.write_image_data(&rgb).map_err(encode_err)?;
        wr.finish().map_err(encode_err)?;
        Ok(bytes)
    }

    /// Writes a PNG of `width` × `height` pixels. The file appears whole or
    /// not at all: it is written to a temporary file in the same directory
    /// and renamed into place. The directory must exist.
    pub fn write_png(
        &self,
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
    ) -> Result<(), PlotError> {
        let bytes = self.render_png(width, height)?;
        write_atomic(path.as_ref(), &bytes)
    }

    /// Writes an SVG of `width` × `height` pixels, whole or not at all (see
    /// [`Figure::write_png`]).
    pub fn write_svg(
        &self,
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
    ) -> Result<(), PlotError> {
        let svg = self.render_svg(width, height)?;
        write_atomic(path.as_ref(), svg.as_bytes())
    }
}

fn draw_panel<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> Result<Option<PlotArea>, PlotError> {
    match p {
        Panel::TimeSeries(c) => draw_time_series(ctx, area, c),
        Panel::Geometry(c) => draw_geometry(ctx, area, c),
        Panel::Bars(c) => draw_bars(ctx, area, c),
        Panel::View3d(c) => draw_view3d(ctx, area, c),
        Panel::Heatmap(c) => draw_heatmap(ctx, area, c),
        Panel::Note(c) => draw_note(ctx, area, c),
    }
}

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    path.file_name()
        .ok_or_else(|| PlotError::InvalidPath(path.to_path_buf()))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.persist(path).map_err(|e| PlotError::Io(e.error))?;
    Ok(())
}

/// The mapping of a 2D panel from data units to output pixels of the whole
/// figure (fractional pixels; y grows downwards): data `x_range.0` maps to
/// `left` and `x_range.1` to `right`, `y_range.0` to `bottom` and
/// `y_range.1` to `top`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Left edge of the plot area.
    pub left: f64,
    /// Top edge of the plot area.
    pub top: f64,
    /// Right edge of the plot area.
    pub right: f64,
    /// Bottom edge of the plot area.
    pub bottom: f64,
    /// The data range along x.
    pub x_range: (f64, f64),
    /// The data range along y.
    pub y_range: (f64, f64),
}

impl Frame {
    /// Output pixels per data unit along x.
    pub fn x_scale(&self) -> f64 {
        (self.right - self.left) / (self.x_range.1 - self.x_range.0)
    }

    /// Output pixels per data unit along y.
    pub fn y_scale(&self) -> f64 {
        (self.bottom - self.top) / (self.y_range.1 - self.y_range.0)
    }

    /// The output pixel of a data point.
    pub fn to_pixel(self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + (x - self.x_range.0) * self.x_scale(),
            self.bottom - (y - self.y_range.0) * self.y_scale(),
        )
    }
}
