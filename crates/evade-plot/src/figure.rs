//! The figure: a titled grid of panels, and the PNG / SVG writers.

use crate::chart2d::{
    bar_layout, draw_bars, draw_geometry, draw_time_series, geometry_layout, time_series_layout,
};
use crate::error::{draw_err, PlotError};
use crate::heatmap::{draw_heatmap, heatmap_layout};
use crate::panel::Panel;
use crate::render::{Ctx, HAlign, Res, VAlign};
use crate::scale::{Frame, PixelRect};

/// The SVG canvas is this many times finer than its nominal size.
const SVG_SUPERSAMPLE: u32 = 2;
use crate::style::Rgb;
use crate::view3d::draw_view3d;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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
        Cell {
            row,
            col,
            row_span: 1,
            col_span: 1,
        }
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
    pub fn cells(&self) -> (Vec<Cell>, (usize, usize)) {
        let n = self.items.len();
        let (mut rows, cols) = match self.grid {
            Some(g) => g,
            None => {
                let auto = self.items.iter().filter(|(_, c)| c.is_none()).count();
                let fixed_cols = self
                    .items
                    .iter()
                    .filter_map(|(_, c)| c.map(|c| c.col + c.col_span))
                    .max()
                    .unwrap_or(0);
                let cols = ((auto as f64).sqrt().ceil() as usize)
                    .max(fixed_cols)
                    .max(1);
                let rows = auto.div_ceil(cols).max(1);
                (rows, cols)
            }
        };
        for c in self.items.iter().filter_map(|(_, c)| *c) {
            rows = rows.max(c.row + c.row_span);
        }
        let cols = self
            .items
            .iter()
            .filter_map(|(_, c)| c.map(|c| c.col + c.col_span))
            .fold(cols, usize::max);
        let mut used = vec![false; rows * cols];
        let mark = |used: &mut Vec<bool>, rows: &mut usize, c: Cell| {
            let need = c.row + c.row_span;
            if need > *rows {
                used.resize(need * cols, false);
                *rows = need;
            }
            for r in c.row..c.row + c.row_span {
                for k in c.col..(c.col + c.col_span).min(cols) {
                    used[r * cols + k] = true;
                }
            }
        };
        for c in self.items.iter().filter_map(|(_, c)| *c) {
            mark(&mut used, &mut rows, c);
        }
        let mut out = Vec::with_capacity(n);
        let mut next = 0usize;
        for (_, c) in &self.items {
            match c {
                Some(c) => out.push(*c),
                None => {
                    while next < used.len() && used[next] {
                        next += 1;
                    }
                    let cell = Cell::at(next / cols, next % cols);
                    mark(&mut used, &mut rows, cell);
                    out.push(cell);
                    next += 1;
                }
            }
        }
        (out, (rows, cols))
    }

    fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(PlotError::InvalidSize { width, height });
        }
        Ok(())
    }

    fn title_em(&self, ctx: &Ctx, w: u32, h: u32) -> f64 {
        // A step above the panel titles, growing with the canvas.
        let (_, (rows, cols)) = self.cells();
        let cell = (w as f64 / cols as f64).min(h as f64 / rows as f64);
        let panel_title = crate::chart2d::Metrics::for_panel(ctx, cell as u32, cell as u32).title;
        let out = w.min(h) as f64 / ctx.ss;
        let by_canvas = (out / 60.0).clamp(14.0, 32.0) * ctx.font_scale * ctx.ss;
        by_canvas.max(1.3 * panel_title)
    }

    /// Pixel rectangles (canvas pixels) of every panel, insertion order.
    fn rects(&self, ctx: &Ctx, w: u32, h: u32) -> Vec<PixelRect> {
        let (cells, (rows, cols)) = self.cells();
        let top = if self.title.is_empty() {
            0.0
        } else {
            2.0 * self.title_em(ctx, w, h)
        };
        let gw = w as f64 / cols as f64;
        let gh = (h as f64 - top).max(1.0) / rows as f64;
        cells
            .iter()
            .map(|c| {
                let x0 = (c.col as f64 * gw).round() as i32;
                let x1 = ((c.col + c.col_span) as f64 * gw).round() as i32;
                let y0 = (top + c.row as f64 * gh).round() as i32;
                let y1 = (top + (c.row + c.row_span) as f64 * gh).round() as i32;
                PixelRect {
                    x0,
                    y0,
                    x1: x1.min(w as i32),
                    y1: y1.min(h as i32),
                }
            })
            .collect()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Res {
        let (w, h) = root.dim_in_pixel();
        root.fill(&WHITE).map_err(draw_err)?;
        if !self.title.is_empty() {
            let em = self.title_em(ctx, w, h);
            ctx.text(
                root,
                &self.title,
                em,
                true,
                Rgb(10, 10, 10),
                (0.5 * w as f64, 0.6 * em),
                HAlign::Center,
                VAlign::Top,
                false,
            )?;
        }
        for ((panel, _), r) in self.items.iter().zip(self.rects(ctx, w, h)) {
            if r.width() < 8 || r.height() < 8 {
                continue;
            }
            let sub = root
                .clone()
                .shrink((r.x0, r.y0), (r.width() as u32, r.height() as u32));
            draw_panel(ctx, &sub, panel)?;
        }
        Ok(())
    }

    /// The data-to-pixel mapping of every 2D panel (insertion order; `None`
    /// for 3D views), in output pixels of a figure of this size. It is exact
    /// for SVG output and for PNG output at the default supersampling.
    pub fn frames(&self, width: u32, height: u32) -> Vec<Option<Frame>> {
        let ss = SVG_SUPERSAMPLE;
        let ctx = Ctx {
            svg: true,
            ss: ss as f64,
            font_scale: self.font_scale,
        };
        let (cw, ch) = (width.max(1) * ss, height.max(1) * ss);
        self.items
            .iter()
            .zip(self.rects(&ctx, cw, ch))
            .map(|((panel, _), r)| {
                let (w, h) = (r.width().max(1) as u32, r.height().max(1) as u32);
                let l = match panel {
                    Panel::TimeSeries(c) => time_series_layout(&ctx, c, w, h),
                    Panel::Geometry(c) => geometry_layout(&ctx, c, w, h),
                    Panel::Bars(c) => bar_layout(&ctx, c, w, h),
                    Panel::Heatmap(c) => heatmap_layout(&ctx, c, w, h).layout,
                    Panel::View3d(_) => return None,
                };
                Some(Frame::from_mapping(&l.frame, (r.x0, r.y0), ss as f64))
            })
            .collect()
    }

    /// Renders to an SVG document of `width` × `height` pixels. (It is drawn
    /// on a twice finer grid and scaled by its `viewBox`, for half-pixel
    /// precision.)
    pub fn render_svg(&self, width: u32, height: u32) -> Result<String, PlotError> {
        Self::check_size(width, height)?;
        let ss = SVG_SUPERSAMPLE;
        let ctx = Ctx {
            svg: true,
            ss: ss as f64,
            font_scale: self.font_scale,
        };
        let (cw, ch) = (width * ss, height * ss);
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (cw, ch)).into_drawing_area();
            self.draw(&root, &ctx)?;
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
    /// (row-major, 3 bytes per pixel).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        Self::check_size(width, height)?;
        let ss = self.supersample.clamp(1, 4);
        let (cw, ch) = (width * ss, height * ss);
        let ctx = Ctx {
            svg: false,
            ss: ss as f64,
            font_scale: self.font_scale,
        };
        let mut canvas = vec![255u8; cw as usize * ch as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut canvas, (cw, ch)).into_drawing_area();
            self.draw(&root, &ctx)?;
            root.present().map_err(draw_err)?;
        }
        if ss == 1 {
            return Ok(canvas);
        }
        let (w, h, s) = (width as usize, height as usize, ss as usize);
        let cw = cw as usize;
        let mut out = vec![0u8; w * h * 3];
        let n = (s * s) as u32;
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0u32; 3];
                for dy in 0..s {
                    let row = (y * s + dy) * cw;
                    for dx in 0..s {
                        let i = (row + x * s + dx) * 3;
                        acc[0] += canvas[i] as u32;
                        acc[1] += canvas[i + 1] as u32;
                        acc[2] += canvas[i + 2] as u32;
                    }
                }
                let o = (y * w + x) * 3;
                for k in 0..3 {
                    out[o + k] = ((acc[k] + n / 2) / n) as u8;
                }
            }
        }
        Ok(out)
    }

    /// Renders to PNG bytes.
    pub fn render_png(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        let rgb = self.render_rgb(width, height)?;
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, width, height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut wr = enc
                .write_header()
                .map_err(|e| PlotError::Encode(e.to_string()))?;
            wr.write_image_data(&rgb)
                .map_err(|e| PlotError::Encode(e.to_string()))?;
            wr.finish().map_err(|e| PlotError::Encode(e.to_string()))?;
        }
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

impl Panel {
    /// Writes this panel alone as a PNG (see [`Figure::write_png`]).
    pub fn write_png(
        &self,
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
    ) -> Result<(), PlotError> {
        Figure::single(self.clone()).write_png(path, width, height)
    }

    /// Writes this panel alone as an SVG (see [`Figure::write_svg`]).
    pub fn write_svg(
        &self,
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
    ) -> Result<(), PlotError> {
        Figure::single(self.clone()).write_svg(path, width, height)
    }
}

fn draw_panel<DB: DrawingBackend>(ctx: &Ctx, area: &DrawingArea<DB, Shift>, p: &Panel) -> Res {
    match p {
        Panel::TimeSeries(c) => draw_time_series(ctx, area, c),
        Panel::Geometry(c) => draw_geometry(ctx, area, c),
        Panel::Bars(c) => draw_bars(ctx, area, c),
        Panel::View3d(c) => draw_view3d(ctx, area, c),
        Panel::Heatmap(c) => draw_heatmap(ctx, area, c),
    }
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let name = path
        .file_name()
        .ok_or_else(|| PlotError::InvalidPath(path.to_path_buf()))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(
        ".{}.{}-{}.partial",
        name.to_string_lossy(),
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(PlotError::Io(e));
    }
    Ok(())
}
