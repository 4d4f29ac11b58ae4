//! The heat map panel: coloured bins, a colour bar and a "no data" key.

use crate::chart2d::{draw_axes, draw_background, layout, Layout, Metrics, XTicks};
use crate::panel::HeatmapChart;
use crate::render::{fill_rect, polylines, stroke, ClipRect, Ctx, HAlign, Res, VAlign};
use crate::scale::{nice_ticks, sanitize_range, tick_formatter, Extent};
use crate::style::{Dash, Rgb};
use plotters::coord::Shift;
use plotters::prelude::*;

const AXIS_COLOR: Rgb = Rgb(40, 40, 40);
const TEXT_COLOR: Rgb = Rgb(20, 20, 20);
/// Fill and hatching of "no data" cells.
const NO_DATA_FILL: Rgb = Rgb(232, 232, 232);
const NO_DATA_HATCH: Rgb = Rgb(175, 175, 175);
const NO_DATA_TEXT: &str = "no data";

/// The computed layout of a heat map (panel-local canvas pixels).
pub(crate) struct HeatLayout {
    /// The plot frame and axis ticks.
    pub layout: Layout,
    /// The colour range.
    pub vrange: (f64, f64),
    /// Whether some drawn cell has no value.
    pub has_no_data: bool,
    /// The colour bar: x0, y0, x1, y1.
    pub bar: (f64, f64, f64, f64),
    /// Colour bar ticks and their step.
    pub bar_ticks: (Vec<f64>, f64),
}

/// Whether bin `i` of `edges` has finite, increasing edges.
fn bin_ok(edges: &[f64], i: usize) -> bool {
    let (a, b) = (edges[i], edges[i + 1]);
    a.is_finite() && b.is_finite() && b > a
}

/// The cells that are drawn: `(ix, iy, value)`.
fn cells(c: &HeatmapChart) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    let (nx, ny) = c.shape();
    (0..ny)
        .filter(|&iy| bin_ok(&c.y_edges, iy))
        .flat_map(move |iy| {
            (0..nx)
                .filter(|&ix| bin_ok(&c.x_edges, ix))
                .map(move |ix| (ix, iy, c.value(ix, iy)))
        })
}

fn edge_range(edges: &[f64]) -> (f64, f64) {
    let mut e = Extent::empty();
    for i in 0..edges.len().saturating_sub(1) {
        if bin_ok(edges, i) {
            e.add(edges[i]);
            e.add(edges[i + 1]);
        }
    }
    e.padded(0.0)
}

fn value_range(c: &HeatmapChart) -> (f64, f64) {
    match c.value_range {
        Some((a, b)) => sanitize_range(a, b),
        None => {
            let mut e = Extent::empty();
            for (_, _, v) in cells(c) {
                e.add(v);
            }
            e.padded(0.0)
        }
    }
}

/// The distinct finite edges of drawn bins, sorted.
fn used_edges(edges: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = (0..edges.len().saturating_sub(1))
        .filter(|&i| bin_ok(edges, i))
        .flat_map(|i| [edges[i], edges[i + 1]])
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Ticks on the bin edges: all of them, or every `k`-th for the smallest
/// `k` that `fits` and divides the number of bins (so both ends are ticked).
/// `None` when there are too many bins for edge ticks to read well (the
/// caller then keeps the automatic "nice" ticks).
fn edge_ticks(edges: &[f64], fits: impl Fn(&[f64], f64) -> bool) -> Option<(Vec<f64>, f64)> {
    let bins = edges.len().saturating_sub(1);
    if bins == 0 || bins > 24 {
        return None;
    }
    for k in (1..=bins).filter(|k| bins % k == 0) {
        let t: Vec<f64> = edges.iter().copied().step_by(k).collect();
        if t.len() < 3 && bins > 1 {
            return None;
        }
        let step = t
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        if step.is_finite() && step > 0.0 && fits(&t, step) {
            return Some((t, step));
        }
    }
    None
}

fn widest(ctx: &Ctx, ticks: &[f64], step: f64, em: f64) -> f64 {
    let f = tick_formatter(ticks, step);
    ticks
        .iter()
        .map(|&v| ctx.text_width(&f(v), em, false))
        .fold(0.0f64, f64::max)
}

fn bar_target(h: f64, m: &Metrics) -> usize {
    ((h / (m.tick * 3.0)).floor() as usize).clamp(2, 8)
}

/// The layout a heat map gets in a `w` × `h` panel.
pub(crate) fn heatmap_layout(ctx: &Ctx, c: &HeatmapChart, w: u32, h: u32) -> HeatLayout {
    let m = Metrics::for_panel(ctx, w, h);
    let vrange = value_range(c);
    let has_no_data = cells(c).any(|(_, _, v)| v.is_nan());
    let em = m.tick;
    let tick_len = 0.35 * em;
    let gap = 0.3 * em;
    // The colour bar column, wide enough for the tick labels at any tick
    // density the bar might get.
    let bar_w = 1.1 * em;
    let labels_w = (2..=8)
        .map(|t| {
            let (ticks, step) = nice_ticks(vrange.0, vrange.1, t);
            widest(ctx, &ticks, step, em)
        })
        .fold(0.0f64, f64::max);
    let title_w = if c.colorbar_label.is_empty() {
        0.0
    } else {
        0.8 * em + 1.2 * m.label
    };
    let key_w = if has_no_data {
        bar_w + 0.4 * em + ctx.text_width(NO_DATA_TEXT, m.legend, false)
    } else {
        0.0
    };
    let lead = 0.7 * em;
    let column = lead + (bar_w + tick_len + gap + labels_w + title_w).max(key_w) + m.pad;
    let plot_w = (w as f64 - column).max(w as f64 * 0.4);
    let xr = edge_range(&c.x_edges);
    let yr = edge_range(&c.y_edges);
    let mut l = layout(
        ctx,
        &m,
        (plot_w.round() as u32, h),
        &c.labels,
        xr,
        yr,
        false,
        &XTicks::Numeric,
        0.0,
    );
    let p = l.frame.plot;
    let (pw, ph) = (p.width() as f64, p.height() as f64);
    // Ticks on the bin edges where they fit.
    if let Some((t, s)) = edge_ticks(&used_edges(&c.x_edges), |t, s| {
        (widest(ctx, t, s, em) + 1.2 * em) * t.len() as f64 <= pw
    }) {
        l.xticks = t;
        l.xstep = s;
    }
    if let Some((t, s)) = edge_ticks(&used_edges(&c.y_edges), |t, _| {
        t.len() as f64 * 1.9 * em <= ph
    }) {
        // Make room if the edge labels are wider than the automatic ones.
        let extra = widest(ctx, &t, s, em) - widest(ctx, &l.yticks, l.ystep, em);
        if extra > 0.0 {
            l.frame.plot.x0 = (l.frame.plot.x0 as f64 + extra).round() as i32;
        }
        l.yticks = t;
        l.ystep = s;
    }
    let p = l.frame.plot;
    let x0 = (w as f64 - column).max(p.x1 as f64) + lead;
    let y1 = if has_no_data {
        p.y1 as f64 - 2.2 * m.legend
    } else {
        p.y1 as f64
    };
    let bar = (x0, p.y0 as f64, x0 + bar_w, y1.max(p.y0 as f64 + 1.0));
    let bar_ticks = nice_ticks(vrange.0, vrange.1, bar_target(bar.3 - bar.1, &m));
    HeatLayout {
        layout: l,
        vrange,
        has_no_data,
        bar,
        bar_ticks,
    }
}

/// The text of every drawn cell that has one: `(ix, iy, value, text)`.
fn cell_texts(c: &HeatmapChart) -> Vec<(usize, usize, f64, String)> {
    let (nx, _) = c.shape();
    if !c.cell_labels.is_empty() {
        return cells(c)
            .filter_map(|(ix, iy, v)| {
                let t = c.cell_labels.get(iy * nx + ix)?;
                (!t.is_empty()).then(|| (ix, iy, v, t.clone()))
            })
            .collect();
    }
    let Some(decimals) = c.cell_decimals else {
        return Vec::new();
    };
    let text = |v: f64| {
        let s = format!("{v:.decimals$}");
        if s.starts_with('-') && s[1..].chars().all(|ch| ch == '0' || ch == '.') {
            s[1..].to_string()
        } else {
            s.replace('-', "\u{2212}")
        }
    };
    cells(c)
        .filter(|(_, _, v)| !v.is_nan())
        .map(|(ix, iy, v)| (ix, iy, v, text(v)))
        .collect()
}

/// Relative luminance in `[0, 255]`, for choosing the text colour.
fn luma(c: Rgb) -> f64 {
    0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
}

/// Fills `(x0, y0)–(x1, y1)` as "no data": light grey with diagonal hatching.
fn no_data_cell<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    (x0, y0): (f64, f64),
    (x1, y1): (f64, f64),
    spacing: f64,
) -> Res {
    fill_rect(area, (x0, y0), (x1, y1), NO_DATA_FILL, 1.0, None)?;
    let clip = ClipRect { x0, y0, x1, y1 };
    let (w, h) = (x1 - x0, y1 - y0);
    // Lines of slope +1 (rising to the right, on screen), phase-locked to
    // the canvas so neighbouring cells continue each other's lines.
    let mut lines = Vec::new();
    let start = ((x0 + y0) / spacing).floor() * spacing;
    let mut s = start;
    while s <= x1 + y1 + spacing && lines.len() < 10_000 {
        // x + y = s
        let a = (s - y1, y1);
        let b = (s - y0, y0);
        lines.extend(polylines([a, b], &clip, 0.0));
        s += spacing;
    }
    if w > 0.0 && h > 0.0 {
        stroke(
            ctx,
            area,
            &lines,
            NO_DATA_HATCH,
            1.0,
            ctx.lw(1.0),
            Dash::Solid,
        )?;
    }
    Ok(())
}

pub(crate) fn draw_heatmap<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &HeatmapChart,
) -> Res {
    let (w, h) = area.dim_in_pixel();
    let m = Metrics::for_panel(ctx, w, h);
    let hl = heatmap_layout(ctx, c, w, h);
    let l = &hl.layout;
    draw_background(ctx, &m, area, &c.labels, l)?;
    let (lo, hi) = hl.vrange;
    let norm = |v: f64| (v - lo) / (hi - lo);
    let hatch = 0.55 * m.tick;
    let px = |ix: usize, iy: usize| {
        let (xa, ya) = l.frame.to_pixel(c.x_edges[ix], c.y_edges[iy]);
        let (xb, yb) = l.frame.to_pixel(c.x_edges[ix + 1], c.y_edges[iy + 1]);
        ((xa, yb), (xb, ya))
    };
    // SVG viewers anti-alias the edges of abutting rectangles into faint
    // seams; there every cell reaches one canvas pixel into its right and
    // upper neighbours, which are drawn later and cover the overlap.
    let seam = if ctx.svg { 1.0 } else { 0.0 };
    for (ix, iy, v) in cells(c) {
        let (a, b) = px(ix, iy);
        let (a, b) = ((a.0, a.1 - seam), (b.0 + seam, b.1));
        if v.is_nan() {
            no_data_cell(ctx, area, a, b, hatch)?;
        } else {
            fill_rect(area, a, b, c.colormap.color(norm(v)), 1.0, None)?;
        }
    }
    let texts = cell_texts(c);
    if !texts.is_empty() {
        // One size for every cell: the largest that fits them all.
        let (mut min_w, mut min_h, mut widest_text) = (f64::INFINITY, f64::INFINITY, 0.0f64);
        for (ix, iy, _, t) in &texts {
            let (a, b) = px(*ix, *iy);
            min_w = min_w.min(b.0 - a.0);
            min_h = min_h.min(b.1 - a.1);
            widest_text = widest_text.max(ctx.text_width(t, m.tick, false) / m.tick);
        }
        let mut em = 0.85 * m.tick;
        while em >= 0.6 * m.tick && (widest_text * em + 0.4 * em > min_w || 1.4 * em > min_h) {
            em -= 0.05 * m.tick;
        }
        if em >= 0.6 * m.tick {
            for (ix, iy, v, t) in &texts {
                let (a, b) = px(*ix, *iy);
                let fill = if v.is_nan() {
                    NO_DATA_FILL
                } else {
                    c.colormap.color(norm(*v))
                };
                let color = if luma(fill) < 128.0 {
                    Rgb::WHITE
                } else {
                    TEXT_COLOR
                };
                ctx.text(
                    area,
                    t,
                    em,
                    false,
                    color,
                    (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1)),
                    HAlign::Center,
                    VAlign::Center,
                    false,
                )?;
            }
        }
    }
    draw_axes(ctx, &m, area, l, true)?;
    draw_colorbar(ctx, &m, area, c, &hl)
}

fn draw_colorbar<DB: DrawingBackend>(
    ctx: &Ctx,
    m: &Metrics,
    area: &DrawingArea<DB, Shift>,
    c: &HeatmapChart,
    hl: &HeatLayout,
) -> Res {
    let (x0, y0, x1, y1) = hl.bar;
    let (lo, hi) = hl.vrange;
    let em = m.tick;
    let bar_h = y1 - y0;
    // Strips from the bottom (lo) to the top (hi), at most one per canvas
    // pixel and 256 in all (the table's resolution).
    let n = (bar_h.floor() as usize).clamp(1, 256);
    for k in 0..n {
        let ya = y1 - bar_h * k as f64 / n as f64;
        let mut yb = y1 - bar_h * (k + 1) as f64 / n as f64;
        if ctx.svg && k + 1 < n {
            // Overlap the next strip (see the cells in `draw_heatmap`).
            yb -= 1.0;
        }
        let t = (k as f64 + 0.5) / n as f64;
        fill_rect(area, (x0, yb), (x1, ya), c.colormap.color(t), 1.0, None)?;
    }
    let lw = ctx.lw(1.0);
    stroke(
        ctx,
        area,
        &[vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]],
        AXIS_COLOR,
        1.0,
        lw,
        Dash::Solid,
    )?;
    let (ticks, step) = &hl.bar_ticks;
    let f = tick_formatter(ticks, *step);
    let tick_len = 0.35 * em;
    let gap = 0.3 * em;
    let mut labels_w = 0.0f64;
    for &v in ticks {
        let y = y1 - (v - lo) / (hi - lo) * bar_h;
        if !(y >= y0 - 0.5 && y <= y1 + 0.5) {
            continue;
        }
        stroke(
            ctx,
            area,
            &[vec![(x1, y), (x1 + tick_len, y)]],
            AXIS_COLOR,
            1.0,
            lw,
            Dash::Solid,
        )?;
        let s = f(v);
        labels_w = labels_w.max(ctx.text_width(&s, em, false));
        ctx.text(
            area,
            &s,
            em,
            false,
            TEXT_COLOR,
            (x1 + tick_len + gap, y),
            HAlign::Left,
            VAlign::Center,
            false,
        )?;
    }
    if !c.colorbar_label.is_empty() {
        ctx.text(
            area,
            &c.colorbar_label,
            m.label,
            false,
            TEXT_COLOR,
            (
                x1 + tick_len + gap + labels_w + 0.8 * em + 0.5 * m.label,
                0.5 * (y0 + y1),
            ),
            HAlign::Center,
            VAlign::Center,
            true,
        )?;
    }
    if hl.has_no_data {
        let p = hl.layout.frame.plot;
        let s = 1.1 * m.legend;
        let (ka, kb) = ((x0, p.y1 as f64 - s), (x1, p.y1 as f64));
        no_data_cell(ctx, area, ka, kb, 0.55 * em)?;
        stroke(
            ctx,
            area,
            &[vec![
                (ka.0, ka.1),
                (kb.0, ka.1),
                (kb.0, kb.1),
                (ka.0, kb.1),
                (ka.0, ka.1),
            ]],
            AXIS_COLOR,
            1.0,
            lw,
            Dash::Solid,
        )?;
        ctx.text(
            area,
            NO_DATA_TEXT,
            m.legend,
            false,
            TEXT_COLOR,
            (x1 + 0.4 * em, 0.5 * (ka.1 + kb.1)),
            HAlign::Left,
            VAlign::Center,
            false,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_ticks_thin_out() {
        let e: Vec<f64> = (0..=12).map(|i| i as f64 * 30.0).collect();
        let (t, s) = edge_ticks(&e, |_, _| true).unwrap();
        assert_eq!((t.len(), s), (13, 30.0));
        let (t, s) = edge_ticks(&e, |t, _| t.len() <= 6).unwrap();
        assert_eq!((t.len(), s), (5, 90.0));
        assert_eq!(t.last(), Some(&360.0));
        let fine: Vec<f64> = (0..=60).map(|i| i as f64).collect();
        assert!(edge_ticks(&fine, |_, _| true).is_none());
        assert!(edge_ticks(&e, |_, _| false).is_none());
        assert!(edge_ticks(&[1.0], |_, _| true).is_none());
    }

    #[test]
    fn bad_bins_are_skipped() {
        let c = HeatmapChart::new("", "", "").grid(
            [0.0, 1.0, f64::NAN, 3.0],
            [0.0, 1.0, 1.0, 2.0],
            [1.0; 9],
        );
        let v: Vec<_> = cells(&c).map(|(ix, iy, _)| (ix, iy)).collect();
        assert_eq!(v, vec![(0, 0), (0, 2)]);
        assert_eq!(edge_range(&c.x_edges), (0.0, 1.0));
    }
}
