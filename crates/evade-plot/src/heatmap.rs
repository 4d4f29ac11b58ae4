//! The heat map panel on plotters' chart layer: coloured bins, per-cell
//! texts, a colour bar (a second chart) and hatched "no data" cells, which
//! plotters has no pattern fill for.

use crate::chart::{titled, Axes, Linear, PlotArea};
use crate::draw::{minus, range, text_size, tick_format, widest, Ctx, Extent, Metrics, AXIS, TEXT};
use crate::error::draw_err;
use crate::panel::HeatmapChart;
use crate::style::Rgb;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

/// Fill and hatching of "no data" cells.
const NO_DATA_FILL: Rgb = Rgb(232, 232, 232);
const NO_DATA_HATCH: Rgb = Rgb(170, 170, 170);
const NO_DATA_TEXT: &str = "no data";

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

/// The distinct edges of drawn bins, sorted.
fn used_edges(edges: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = (0..edges.len().saturating_sub(1))
        .filter(|&i| bin_ok(edges, i))
        .flat_map(|i| [edges[i], edges[i + 1]])
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The span of sorted `edges`; `(0, 1)` for none.
fn edge_span(edges: &[f64]) -> (f64, f64) {
    edges
        .first()
        .zip(edges.last())
        .map_or((0.0, 1.0), |(&a, &b)| range(a, b))
}

/// Ticks on the bin edges: every `k`-th edge for the smallest `k` dividing
/// the number of bins whose labels `fit`; plotters' own key points when the
/// bins are too many (> 24) or too fine.
fn edge_ticks(edges: &[f64], fits: impl Fn(&[f64]) -> bool, n_auto: usize) -> Vec<f64> {
    let bins = edges.len().saturating_sub(1);
    if (1..=24).contains(&bins) {
        for k in (1..=bins).filter(|k| bins % k == 0) {
            let t: Vec<f64> = edges.iter().copied().step_by(k).collect();
            if t.len() < 3 && bins > 1 {
                break;
            }
            if fits(&t) {
                return t;
            }
        }
    }
    let (lo, hi) = edge_span(edges);
    RangedCoordf64::from(lo..hi).key_points(n_auto)
}

/// Relative luminance in `[0, 255]`, for choosing the text colour.
fn luma(c: Rgb) -> f64 {
    0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
}

/// Diagonal hatch lines (slope +1 on screen) of a `w` × `h` pixel box, `s`
/// apart, phase-locked to the canvas so neighbouring cells continue them.
fn hatch(origin: (i32, i32), w: i32, h: i32, s: i32) -> Vec<[(i32, i32); 2]> {
    let s = s.max(2);
    let phase = (origin.0 + origin.1).rem_euclid(s);
    // Lines x + y = c (box pixels, y down), c from 0 to w + h.
    (0..)
        .map(|k| s - phase + k * s)
        .take_while(|&c| c < w + h)
        .map(|c| [(c.min(w), c - c.min(w)), (c - c.min(h), c.min(h))])
        .collect()
}

/// Draws a "no data" box (light grey, hatched, framed in `frame` if
/// given), `w` × `h` pixels from pixel `origin` of `area`, the hatching
/// phase-locked to the canvas.
fn no_data<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    origin: (i32, i32),
    (w, h): (i32, i32),
    frame: Option<ShapeStyle>,
) -> crate::draw::Res {
    let corner = (origin.0 + w, origin.1 + h);
    let fill = Rectangle::new([origin, corner], NO_DATA_FILL.rgba(1.0).filled());
    area.draw(&fill).map_err(draw_err)?;
    let style = NO_DATA_HATCH
        .rgba(1.0)
        .stroke_width(ctx.px(1.0).max(1.0) as u32);
    let base = area.get_base_pixel();
    let canvas = (origin.0 + base.0, origin.1 + base.1);
    for seg in hatch(canvas, w, h, ctx.px(6.0) as i32) {
        let seg = seg.map(|p| (p.0 + origin.0, p.1 + origin.1));
        area.draw(&PathElement::new(seg.to_vec(), style))
            .map_err(draw_err)?;
    }
    if let Some(frame) = frame {
        area.draw(&Rectangle::new([origin, corner], frame))
            .map_err(draw_err)?;
    }
    Ok(())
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
    let Some(d) = c.cell_decimals else {
        return Vec::new();
    };
    cells(c)
        .filter(|(_, _, v)| !v.is_nan())
        .map(|(ix, iy, v)| (ix, iy, v, minus(format!("{v:.d$}"))))
        .collect()
}

pub(crate) fn draw_heatmap<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &HeatmapChart,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let (m, area) = titled(&ctx, area, &c.labels.title)?;
    let vrange = match c.value_range {
        Some((a, b)) => range(a, b),
        None => Extent::of(cells(c).map(|(_, _, v)| v)).padded(0.0),
    };
    let has_no_data = cells(c).any(|(_, _, v)| v.is_nan());
    // The colour bar column: the bar, its tick labels and its title.
    let font = ctx.font(m.tick, false);
    let fmt = tick_format(vrange.0, vrange.1, 6);
    let keys = RangedCoordf64::from(vrange.0..vrange.1).key_points(8usize);
    let tick_w = widest(&area, &font, keys.iter().map(&fmt));
    let key_w = if has_no_data {
        1.4 * m.tick + text_size(&area, NO_DATA_TEXT, &ctx.font(m.legend, false)).0
    } else {
        0.0
    };
    let bar_w = 1.1 * m.tick;
    let title_w = if c.colorbar_label.is_empty() {
        0.0
    } else {
        1.5 * m.label
    };
    let column = (bar_w + 0.9 * m.tick + tick_w + title_w).max(key_w) + 1.4 * m.tick;
    let (w, _) = area.dim_in_pixel();
    let (main, side) = area.split_horizontally((w as f64 - column).max(0.5 * w as f64) as u32);
    let ax = Axes::on(ctx, m, main, &c.labels);
    let (xe, ye) = (used_edges(&c.x_edges), used_edges(&c.y_edges));
    let (xr, yr) = (edge_span(&xe), edge_span(&ye));
    let (aw, ah) = ax.area.dim_in_pixel();
    let (pw, ph) = (0.8 * aw as f64, 0.8 * ah as f64);
    let x_ticks = edge_ticks(
        &xe,
        |t| {
            let f = tick_format(xr.0, xr.1, t.len());
            let wide = widest(&ax.area, &font, t.iter().map(f));
            (wide + 1.2 * m.tick) * t.len() as f64 <= pw
        },
        ((pw / (5.0 * m.tick)) as usize).clamp(2, 10),
    );
    let y_ticks = edge_ticks(
        &ye,
        |t| t.len() as f64 * 1.9 * m.tick <= ph,
        ((ph / (3.0 * m.tick)) as usize).clamp(2, 8),
    );
    let make = |x, y| (Linear::keyed(x, &x_ticks), Linear::keyed(y, &y_ticks));
    let mut chart = ax.build(make, (xr, yr), false)?;
    ax.mesh(&mut chart)?;
    let norm = |v: f64| (v - vrange.0) / (vrange.1 - vrange.0);
    let px = |chart: &crate::chart::Chart<'_, DB, Linear, Linear>, ix: usize, iy: usize| {
        let a = chart.backend_coord(&(c.x_edges[ix], c.y_edges[iy + 1]));
        let b = chart.backend_coord(&(c.x_edges[ix + 1], c.y_edges[iy]));
        (a, b)
    };
    let mut filled = Vec::new();
    for (ix, iy, v) in cells(c) {
        let (a, b) = px(&chart, ix, iy);
        let top_left = (c.x_edges[ix], c.y_edges[iy + 1]);
        if v.is_nan() {
            let area = chart.plotting_area().strip_coord_spec();
            let base = area.get_base_pixel();
            let origin = (a.0 - base.0, a.1 - base.1);
            no_data(&ctx, &area, origin, (b.0 - a.0, b.1 - a.1), None)?;
        } else {
            let fill = c.colormap.color(norm(v)).rgba(1.0).filled();
            // Cells reach one pixel into their neighbours, which are drawn
            // later and cover it: no anti-aliased seams in SVG viewers.
            let rect = Rectangle::new([(0, 0), (b.0 - a.0 + 1, b.1 - a.1 + 1)], fill);
            filled.push(EmptyElement::at(top_left) + rect);
        }
    }
    chart.draw_series(filled).map_err(draw_err)?;
    let texts = cell_texts(c);

    if !texts.is_empty() {
        // One size for every cell: the largest that fits them all (each
        // text may have several lines).
        let (mut min_w, mut min_h, mut lines) = (f64::INFINITY, f64::INFINITY, 1);
        for (ix, iy, _, t) in &texts {
            let (a, b) = px(&chart, *ix, *iy);
            min_w = min_w.min((b.0 - a.0) as f64);
            min_h = min_h.min((b.1 - a.1) as f64);
            lines = lines.max(t.lines().count());
        }
        let wide = widest(&ax.area, &font, texts.iter().flat_map(|t| t.3.lines())) / m.tick;
        let mut size = 0.9 * m.tick;
        while size >= 0.55 * m.tick
            && (wide * size + 0.3 * size > min_w || (lines as f64 * 1.15 + 0.3) * size > min_h)
        {
            size -= 0.05 * m.tick;
        }
        if size >= 0.55 * m.tick {
            let (font, mid) = (ctx.font(size, false), Pos::new(HPos::Center, VPos::Center));
            let mut elements = Vec::new();
            for (ix, iy, v, t) in &texts {
                let fill = if v.is_nan() {
                    NO_DATA_FILL
                } else {
                    c.colormap.color(norm(*v))
                };
                let color = if luma(fill) < 128.0 { Rgb::WHITE } else { TEXT };
                let centre = (
                    0.5 * (c.x_edges[*ix] + c.x_edges[ix + 1]),
                    0.5 * (c.y_edges[*iy] + c.y_edges[iy + 1]),
                );
                let n = t.lines().count() as f64;
                for (k, l) in t.lines().enumerate() {
                    let dy = ((k as f64 - 0.5 * (n - 1.0)) * 1.15 * size) as i32;
                    let f = font.color(&color.rgba(1.0)).pos(mid);
                    elements.push(EmptyElement::at(centre) + Text::new(l.to_string(), (0, dy), f));
                }
            }
            chart.draw_series(elements).map_err(draw_err)?;
        }
    }
    let axis = AXIS.rgba(1.0).stroke_width(ctx.px(1.0) as u32);
    let frame = Rectangle::new([(xr.0, yr.0), (xr.1, yr.1)], axis);
    chart
        .draw_series(std::iter::once(frame))
        .map_err(draw_err)?;
    let plot = crate::chart::plot_area(&chart);
    colour_bar(&ctx, &m, &side, c, vrange, has_no_data, &plot)?;
    Ok(Some(plot))
}

/// The colour bar: a chart of `vrange` with the colour map drawn in strips,
/// its ticks and title on the right, and the "no data" key under it.
fn colour_bar<DB: DrawingBackend>(
    ctx: &Ctx,
    m: &Metrics,
    side: &DrawingArea<DB, Shift>,
    c: &HeatmapChart,
    vrange: (f64, f64),
    has_no_data: bool,
    plot: &PlotArea,
) -> crate::draw::Res {
    let sy = side.get_base_pixel().1;
    let (sw, sh) = side.dim_in_pixel();
    let top = (plot.top as i32 - sy).max(0) as f64;
    let bottom = (sy + sh as i32 - plot.bottom as i32 - 1).max(0) as f64;
    let key = if has_no_data { 2.2 * m.legend } else { 0.0 };
    let font = ctx.font(m.tick, false);
    let fmt = tick_format(vrange.0, vrange.1, 6);
    let lead = 0.7 * m.tick;
    let bar_w = 1.1 * m.tick;
    let mut bar = ChartBuilder::on(side)
        .margin_top(top)
        .margin_bottom(bottom + key)
        .margin_left(lead)
        .right_y_label_area_size((sw as f64 - lead - bar_w).max(1.0))
        .build_cartesian_2d(0.0..1.0, vrange.0..vrange.1)
        .map_err(draw_err)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&fmt)
        .label_style(ctx.text(m.tick))
        .axis_style(AXIS.rgba(1.0).stroke_width(ctx.px(1.0) as u32))
        .set_all_tick_mark_size(ctx.px(5.0) as u32)
        .draw()
        .map_err(draw_err)?;
    let n = 256;
    let step = (vrange.1 - vrange.0) / n as f64;
    bar.draw_series((0..n).map(|k| {
        let lo = vrange.0 + step * k as f64;
        let color = c.colormap.color((k as f64 + 0.5) / n as f64);
        Rectangle::new(
            [(0.0, lo), (1.0, lo + step * 1.02)],
            color.rgba(1.0).filled(),
        )
    }))
    .map_err(draw_err)?;
    let axis = AXIS.rgba(1.0).stroke_width(ctx.px(1.0) as u32);
    let frame = Rectangle::new([(0.0, vrange.0), (1.0, vrange.1)], axis);
    bar.draw_series(std::iter::once(frame)).map_err(draw_err)?;
    if !c.colorbar_label.is_empty() {
        // The title beside the tick labels, reading upwards (plotters would
        // put it at the far edge of the label area).
        let keys = RangedCoordf64::from(vrange.0..vrange.1).key_points(6usize);
        let wide = widest(side, &font, keys.iter().map(&fmt));
        let x = lead + bar_w + ctx.px(5.0) + 0.5 * m.tick + wide + 0.9 * m.label;
        let y = 0.5 * (plot.top + plot.bottom) - sy as f64;
        let upwards = ctx.text(m.label).transform(FontTransform::Rotate270);
        let f = upwards.pos(Pos::new(HPos::Center, VPos::Center));
        let at = (x as i32, y as i32);
        side.draw(&Text::new(c.colorbar_label.clone(), at, f))
            .map_err(draw_err)?;
    }
    if has_no_data {
        let s = (1.1 * m.legend) as i32;
        let root = side.strip_coord_spec();
        let origin = (lead as i32, plot.bottom as i32 - s - sy);
        no_data(ctx, &root, origin, (bar_w as i32, s), Some(axis))?;
        let f = ctx.text(m.legend).pos(Pos::new(HPos::Left, VPos::Center));
        let at = (
            origin.0 + bar_w as i32 + (0.4 * m.tick) as i32,
            origin.1 + s / 2,
        );
        root.draw(&Text::new(NO_DATA_TEXT, at, f))
            .map_err(draw_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_ticks_thin_out() {
        let e: Vec<f64> = (0..=12).map(|i| i as f64 * 30.0).collect();
        assert_eq!(edge_ticks(&e, |_| true, 5).len(), 13);
        let t = edge_ticks(&e, |t| t.len() <= 6, 5);
        assert_eq!((t.len(), t[1], t.last()), (5, 90.0, Some(&360.0)));
        let fine: Vec<f64> = (0..=60).map(|i| i as f64).collect();
        let auto = edge_ticks(&fine, |_| true, 5);
        assert!(auto.len() < 20, "plotters' own key points: {auto:?}");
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
        assert_eq!(used_edges(&c.x_edges), vec![0.0, 1.0]);
    }

    #[test]
    fn hatching_stays_in_its_box_and_continues_across_cells() {
        for seg in hatch((3, 5), 20, 11, 6) {
            for (x, y) in seg {
                assert!((0..=20).contains(&x) && (0..=11).contains(&y), "{seg:?}");
            }
            // Every line is a diagonal x + y = const, on the canvas grid.
            assert_eq!((seg[0].0 + seg[0].1 + 8) % 6, 0);
        }
    }
}
