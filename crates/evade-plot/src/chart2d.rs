//! The 2D chart kinds: time series, equal-axes geometry and grouped bars.

use crate::panel::{Axis, BarChart, GeometryChart, Labels, LegendPos, TimeSeriesChart};
use crate::render::{
    arrow_head, fill_rect, legend, marker, polylines, sample_lines, stroke, ClipRect, Ctx, HAlign,
    LegendEntry, Res, VAlign,
};
use crate::scale::{
    format_sig, nice_ticks, sanitize_range, tick_formatter, Extent, Mapping, PixelRect,
};
use crate::style::{Dash, Rgb};
use plotters::coord::Shift;
use plotters::prelude::*;

const AXIS_COLOR: Rgb = Rgb(40, 40, 40);
const GRID_COLOR: Rgb = Rgb(225, 225, 225);
const TEXT_COLOR: Rgb = Rgb(20, 20, 20);

/// Font sizes (em, canvas pixels) of one panel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Metrics {
    pub tick: f64,
    pub label: f64,
    pub title: f64,
    pub legend: f64,
    pub pad: f64,
}

impl Metrics {
    pub fn for_panel(ctx: &Ctx, w: u32, h: u32) -> Metrics {
        let out = (w.min(h) as f64 / ctx.ss).max(1.0);
        let base = (out / 30.0).clamp(10.0, 17.0) * ctx.font_scale * ctx.ss;
        Metrics {
            tick: base,
            label: base * 1.08,
            title: base * 1.2,
            legend: base * 0.95,
            pad: base * 0.5,
        }
    }
}

/// How the x axis is labelled.
pub(crate) enum XTicks {
    Numeric,
    Categories,
}

/// The computed layout of a cartesian panel (panel-local pixels).
pub(crate) struct Layout {
    pub frame: Mapping,
    pub xticks: Vec<f64>,
    pub xstep: f64,
    pub yticks: Vec<f64>,
    pub ystep: f64,
    /// Extra space reserved between the title and the plot (bar legends).
    pub top_band: f64,
}

fn equalize(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (w.max(1.0), h.max(1.0));
    let s = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    let (hx, hy) = (0.5 * s * w, 0.5 * s * h);
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

fn y_tick_target(plot_h: f64, m: &Metrics) -> usize {
    ((plot_h / (m.tick * 3.0)).floor() as usize).clamp(2, 8)
}

/// Computes the layout: reserves room for the title, the axis titles and the
/// tick labels, then (if `equal`) widens one range so both scales match.
#[allow(clippy::too_many_arguments)]
pub(crate) fn layout(
    ctx: &Ctx,
    m: &Metrics,
    (w, h): (u32, u32),
    labels: &Labels,
    x: (f64, f64),
    y: (f64, f64),
    equal: bool,
    xt: &XTicks,
    top_band: f64,
) -> Layout {
    let (w, h) = (w as f64, h as f64);
    let tick_len = 0.35 * m.tick;
    let gap = 0.3 * m.tick;
    let title_h = if labels.title.is_empty() {
        0.0
    } else {
        1.7 * m.title
    };
    let top = m.pad + title_h + top_band + 0.7 * m.tick;
    let xlabel_h = if labels.x.is_empty() {
        0.0
    } else {
        1.5 * m.label
    };
    let ylabel_w = if labels.y.is_empty() {
        0.0
    } else {
        1.5 * m.label
    };
    let bottom = m.pad + xlabel_h + 1.25 * m.tick + tick_len + gap;
    let mut left = m.pad + ylabel_w + 2.0 * m.tick + tick_len + gap;
    let mut right = m.pad + 1.0 * m.tick;
    let (mut xr, mut yr) = (x, y);
    let mut result = None;
    for _ in 0..3 {
        let pw = (w - left - right).max(4.0);
        let ph = (h - top - bottom).max(4.0);
        if equal {
            (xr, yr) = equalize(x, y, pw, ph);
        }
        let (yticks, ystep) = nice_ticks(yr.0, yr.1, y_tick_target(ph, m));
        let yfmt = tick_formatter(&yticks, ystep);
        let ylw = yticks
            .iter()
            .map(|&v| ctx.text_width(&yfmt(v), m.tick, false))
            .fold(0.0f64, f64::max);
        let (xticks, xstep) = match xt {
            XTicks::Numeric => {
                let mut target = ((pw / (m.tick * 4.5)).floor() as usize).clamp(2, 10);
                loop {
                    let (t, s) = nice_ticks(xr.0, xr.1, target);
                    let f = tick_formatter(&t, s);
                    let widest = t
                        .iter()
                        .map(|&v| ctx.text_width(&f(v), m.tick, false))
                        .fold(0.0f64, f64::max);
                    if target <= 2 || (widest + 1.2 * m.tick) * (t.len() as f64) <= pw {
                        break (t, s);
                    }
                    target -= 1;
                }
            }
            XTicks::Categories => (Vec::new(), 1.0),
        };
        // Room for the last x tick label sticking out on the right.
        let xr_last = match (xt, xticks.last()) {
            (XTicks::Numeric, Some(&v)) => {
                let f = tick_formatter(&xticks, xstep);
                let lw = ctx.text_width(&f(v), m.tick, false);
                let px = (v - xr.0) / (xr.1 - xr.0) * pw;
                (lw * 0.5 - (pw - px)).max(0.0)
            }
            _ => 0.0,
        };
        let new_left = m.pad + ylabel_w + ylw + tick_len + gap;
        let new_right = m.pad + (0.4 * m.tick).max(xr_last + 0.2 * m.tick);
        let frame = Mapping {
            plot: PixelRect {
                x0: left.round() as i32,
                y0: top.round() as i32,
                x1: (left + pw).round() as i32,
                y1: (top + ph).round() as i32,
            },
            x_range: xr,
            y_range: yr,
        };
        result = Some(Layout {
            frame,
            xticks,
            xstep,
            yticks,
            ystep,
            top_band,
        });
        if (new_left - left).abs() < 0.5 && (new_right - right).abs() < 0.5 {
            break;
        }
        left = new_left;
        right = new_right;
    }
    let mut l = result.expect("at least one iteration");
    if equal {
        // Make the scales exactly equal for the final integer plot rectangle.
        let (pw, ph) = (l.frame.plot.width() as f64, l.frame.plot.height() as f64);
        let (xr, yr) = equalize(x, y, pw, ph);
        l.frame.x_range = xr;
        l.frame.y_range = yr;
        let (t, s) = nice_ticks(xr.0, xr.1, l.xticks.len().max(2));
        if !t.is_empty() {
            l.xticks = t;
            l.xstep = s;
        }
        let (t, s) = nice_ticks(yr.0, yr.1, y_tick_target(ph, m));
        l.yticks = t;
        l.ystep = s;
    }
    l
}

/// Draws the panel title, grid lines and axis titles (before the data).
pub(crate) fn draw_background<DB: DrawingBackend>(
    ctx: &Ctx,
    m: &Metrics,
    area: &DrawingArea<DB, Shift>,
    labels: &Labels,
    l: &Layout,
) -> Res {
    let (_, h) = area.dim_in_pixel();
    let p = l.frame.plot;
    if !labels.title.is_empty() {
        ctx.text(
            area,
            &labels.title,
            m.title,
            true,
            TEXT_COLOR,
            (0.5 * (p.x0 + p.x1) as f64, m.pad + 0.35 * m.title),
            HAlign::Center,
            VAlign::Top,
            false,
        )?;
    }
    let grid = ctx.lw(1.0);
    for &v in &l.xticks {
        let (x, _) = l.frame.to_pixel(v, 0.0);
        stroke(
            ctx,
            area,
            &[vec![(x, p.y0 as f64), (x, p.y1 as f64)]],
            GRID_COLOR,
            1.0,
            grid,
            Dash::Solid,
        )?;
    }
    for &v in &l.yticks {
        let (_, y) = l.frame.to_pixel(0.0, v);
        stroke(
            ctx,
            area,
            &[vec![(p.x0 as f64, y), (p.x1 as f64, y)]],
            GRID_COLOR,
            1.0,
            grid,
            Dash::Solid,
        )?;
    }
    if !labels.x.is_empty() {
        ctx.text(
            area,
            &labels.x,
            m.label,
            false,
            TEXT_COLOR,
            (0.5 * (p.x0 + p.x1) as f64, h as f64 - m.pad),
            HAlign::Center,
            VAlign::Bottom,
            false,
        )?;
    }
    if !labels.y.is_empty() {
        ctx.text(
            area,
            &labels.y,
            m.label,
            false,
            TEXT_COLOR,
            (m.pad + 0.5 * m.label, 0.5 * (p.y0 + p.y1) as f64),
            HAlign::Center,
            VAlign::Center,
            true,
        )?;
    }
    Ok(())
}

/// Draws the frame, tick marks and tick labels (after the data).
pub(crate) fn draw_axes<DB: DrawingBackend>(
    ctx: &Ctx,
    m: &Metrics,
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    x_numeric: bool,
) -> Res {
    let p = l.frame.plot;
    let lw = ctx.lw(1.0);
    let (x0, y0, x1, y1) = (p.x0 as f64, p.y0 as f64, p.x1 as f64, p.y1 as f64);
    stroke(
        ctx,
        area,
        &[vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]],
        AXIS_COLOR,
        1.0,
        lw,
        Dash::Solid,
    )?;
    let tick_len = 0.35 * m.tick;
    let gap = 0.3 * m.tick;
    if x_numeric {
        let f = tick_formatter(&l.xticks, l.xstep);
        for &v in &l.xticks {
            let (x, _) = l.frame.to_pixel(v, 0.0);
            stroke(
                ctx,
                area,
                &[vec![(x, y1), (x, y1 + tick_len)]],
                AXIS_COLOR,
                1.0,
                lw,
                Dash::Solid,
            )?;
            ctx.text(
                area,
                &f(v),
                m.tick,
                false,
                TEXT_COLOR,
                (x, y1 + tick_len + gap),
                HAlign::Center,
                VAlign::Top,
                false,
            )?;
        }
    }
    let f = tick_formatter(&l.yticks, l.ystep);
    for &v in &l.yticks {
        let (_, y) = l.frame.to_pixel(0.0, v);
        stroke(
            ctx,
            area,
            &[vec![(x0 - tick_len, y), (x0, y)]],
            AXIS_COLOR,
            1.0,
            lw,
            Dash::Solid,
        )?;
        ctx.text(
            area,
            &f(v),
            m.tick,
            false,
            TEXT_COLOR,
            (x0 - tick_len - gap, y),
            HAlign::Right,
            VAlign::Center,
            false,
        )?;
    }
    Ok(())
}

fn clip_of(l: &Layout, ctx: &Ctx) -> ClipRect {
    ClipRect::from_pixels(l.frame.plot, ctx.lw(0.5))
}

fn to_px<'a>(l: &'a Layout, pts: &'a [(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + 'a {
    let f = l.frame;
    pts.iter().map(move |&(x, y)| {
        if x.is_finite() && y.is_finite() {
            f.to_pixel(x, y)
        } else {
            (f64::NAN, f64::NAN)
        }
    })
}

/// Draws series and collects their legend entries and occupied pixels.
fn draw_series_list<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    series: &[crate::panel::Series],
    m: &Metrics,
    entries: &mut Vec<LegendEntry>,
    occupied: &mut Vec<(f64, f64)>,
) -> Res {
    let clip = clip_of(l, ctx);
    for (i, s) in series.iter().enumerate() {
        let color = s.style.resolved_color(i);
        let alpha = s.style.resolved_alpha();
        let width = ctx.lw(s.style.width);
        let lines = polylines(to_px(l, &s.points), &clip, 0.6 * ctx.ss);
        stroke(ctx, area, &lines, color, alpha, width, s.style.dash)?;
        if let Some(shape) = s.style.marker {
            for p in to_px(l, &s.points) {
                if p.0.is_finite() && p.1.is_finite() && clip.contains(p) {
                    marker(area, shape, p, ctx.lw(3.0).max(width * 1.2), color, alpha)?;
                }
            }
        }
        sample_lines(&lines, 0.4 * m.tick, occupied);
        if !s.label.is_empty() {
            entries.push(LegendEntry {
                label: s.label.clone(),
                color,
                alpha,
                width,
                dash: s.style.dash,
                marker: s.style.marker,
                patch: false,
            });
        }
    }
    Ok(())
}

/// Fits the time-series chart's ranges.
fn time_series_ranges(c: &TimeSeriesChart) -> ((f64, f64), (f64, f64)) {
    let mut ex = Extent::empty();
    let mut ey = Extent::empty();
    for s in &c.series {
        for &(x, y) in &s.points {
            // The time axis spans every sample, even where y is undefined.
            ex.add(x);
            if x.is_finite() {
                ey.add(y);
            }
        }
    }
    for r in &c.ref_lines {
        match r.axis {
            Axis::X => ex.add(r.value),
            Axis::Y => ey.add(r.value),
        }
    }
    if c.include_zero {
        ey.add(0.0);
    }
    let xr = match c.x_range {
        Some((a, b)) => sanitize_range(a, b),
        None => ex.padded(0.0),
    };
    let yr = match c.y_range {
        Some((a, b)) => sanitize_range(a, b),
        None => ey.padded(0.06),
    };
    (xr, yr)
}

/// The layout a time-series chart gets in a `w` × `h` panel.
pub(crate) fn time_series_layout(ctx: &Ctx, c: &TimeSeriesChart, w: u32, h: u32) -> Layout {
    let m = Metrics::for_panel(ctx, w, h);
    let (xr, yr) = time_series_ranges(c);
    layout(
        ctx,
        &m,
        (w, h),
        &c.labels,
        xr,
        yr,
        false,
        &XTicks::Numeric,
        0.0,
    )
}

pub(crate) fn draw_time_series<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &TimeSeriesChart,
) -> Res {
    let (w, h) = area.dim_in_pixel();
    let m = Metrics::for_panel(ctx, w, h);
    let l = time_series_layout(ctx, c, w, h);
    draw_background(ctx, &m, area, &c.labels, &l)?;
    let mut entries = Vec::new();
    let mut occupied = Vec::new();
    let p = l.frame.plot;
    // Reference lines under the data.
    let clip = clip_of(&l, ctx);
    let mut pending_labels = Vec::new();
    for r in &c.ref_lines {
        if !r.value.is_finite() {
            continue;
        }
        let color = r.style.color.unwrap_or(Rgb::GREY);
        let alpha = r.style.resolved_alpha();
        let width = ctx.lw(r.style.width);
        let (a, b) = match r.axis {
            Axis::Y => {
                let (_, y) = l.frame.to_pixel(0.0, r.value);
                ((p.x0 as f64, y), (p.x1 as f64, y))
            }
            Axis::X => {
                let (x, _) = l.frame.to_pixel(r.value, 0.0);
                ((x, p.y0 as f64), (x, p.y1 as f64))
            }
        };
        let lines = polylines([a, b], &clip, 0.0);
        stroke(ctx, area, &lines, color, alpha, width, r.style.dash)?;
        if !r.label.is_empty() && !lines.is_empty() {
            pending_labels.push((r.axis, a, color, r.label.as_str()));
        }
    }
    draw_series_list(ctx, area, &l, &c.series, &m, &mut entries, &mut occupied)?;
    // Reference-line labels over the data, on a light backing: horizontal
    // lines are labelled above their right end, vertical ones alongside
    // their top, reading upwards.
    let em = m.tick * 0.85;
    for (axis, a, color, label) in pending_labels {
        let tw = ctx.text_width(label, em, false);
        let cap = 0.75 * em;
        let (pos, rot, bx0, by0, bx1, by1) = match axis {
            Axis::Y => {
                let pos = (p.x1 as f64 - 0.4 * em, a.1 - 0.35 * em);
                (
                    pos,
                    false,
                    pos.0 - tw,
                    pos.1 - cap - 0.2 * em,
                    pos.0,
                    pos.1 + 0.1 * em,
                )
            }
            Axis::X => {
                let pos = (a.0 + 0.35 * em, p.y0 as f64 + 0.4 * em);
                (
                    pos,
                    true,
                    pos.0 - 0.1 * em,
                    pos.1,
                    pos.0 + cap + 0.2 * em,
                    pos.1 + tw,
                )
            }
        };
        fill_rect(
            area,
            (bx0 - 0.15 * em, by0 - 0.1 * em),
            (bx1 + 0.15 * em, by1 + 0.1 * em),
            Rgb::WHITE,
            0.7,
            None,
        )?;
        let (h_al, v_al) = if rot {
            (HAlign::Right, VAlign::Top)
        } else {
            (HAlign::Right, VAlign::Bottom)
        };
        ctx.text(area, label, em, false, color, pos, h_al, v_al, rot)?;
        for k in 0..=6 {
            let t = k as f64 / 6.0;
            occupied.push((bx0 + (bx1 - bx0) * t, by0 + (by1 - by0) * t));
            occupied.push((bx0 + (bx1 - bx0) * t, by1 - (by1 - by0) * t));
        }
    }
    draw_axes(ctx, &m, area, &l, true)?;
    legend(ctx, area, p, &entries, c.legend, &occupied, m.legend)
}

fn geometry_ranges(c: &GeometryChart) -> ((f64, f64), (f64, f64)) {
    let mut ex = Extent::empty();
    let mut ey = Extent::empty();
    for s in &c.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                ex.add(x);
                ey.add(y);
            }
        }
    }
    for ci in &c.circles {
        if ci.radius.is_finite()
            && ci.radius > 0.0
            && ci.center.0.is_finite()
            && ci.center.1.is_finite()
        {
            ex.add(ci.center.0 - ci.radius);
            ex.add(ci.center.0 + ci.radius);
            ey.add(ci.center.1 - ci.radius);
            ey.add(ci.center.1 + ci.radius);
        }
    }
    for a in &c.arrows {
        for p in [a.from, a.to] {
            if p.0.is_finite() && p.1.is_finite() {
                ex.add(p.0);
                ey.add(p.1);
            }
        }
    }
    for mk in &c.markers {
        if mk.at.0.is_finite() && mk.at.1.is_finite() {
            ex.add(mk.at.0);
            ey.add(mk.at.1);
        }
    }
    ex.add_range(c.x_range);
    ey.add_range(c.y_range);
    // Pad both axes by the same absolute amount (5 % of the larger span).
    let (mut xr, mut yr) = (ex.padded(0.0), ey.padded(0.0));
    let pad = 0.05 * (xr.1 - xr.0).max(yr.1 - yr.0);
    if !ex.is_empty() && ex.hi > ex.lo {
        xr = (xr.0 - pad, xr.1 + pad);
    }
    if !ey.is_empty() && ey.hi > ey.lo {
        yr = (yr.0 - pad, yr.1 + pad);
    }
    (xr, yr)
}

/// The layout an equal-axes chart gets in a `w` × `h` panel.
pub(crate) fn geometry_layout(ctx: &Ctx, c: &GeometryChart, w: u32, h: u32) -> Layout {
    let m = Metrics::for_panel(ctx, w, h);
    let (xr, yr) = geometry_ranges(c);
    layout(
        ctx,
        &m,
        (w, h),
        &c.labels,
        xr,
        yr,
        true,
        &XTicks::Numeric,
        0.0,
    )
}

pub(crate) fn draw_geometry<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &GeometryChart,
) -> Res {
    let (w, h) = area.dim_in_pixel();
    let m = Metrics::for_panel(ctx, w, h);
    let l = geometry_layout(ctx, c, w, h);
    draw_background(ctx, &m, area, &c.labels, &l)?;
    let clip = clip_of(&l, ctx);
    let mut entries = Vec::new();
    let mut circle_entries = Vec::new();
    let mut occupied = Vec::new();
    for (i, ci) in c.circles.iter().enumerate() {
        if !(ci.radius.is_finite() && ci.radius > 0.0) {
            continue;
        }
        let color = ci.style.resolved_color(i);
        let alpha = ci.style.resolved_alpha();
        let width = ctx.lw(ci.style.width);
        // Enough vertices for a smooth outline at any size.
        let r_px = ci.radius * l.frame.x_scale();
        let n = ((r_px * 1.5).ceil() as usize).clamp(64, 4000);
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                (
                    ci.center.0 + ci.radius * t.cos(),
                    ci.center.1 + ci.radius * t.sin(),
                )
            })
            .collect();
        let lines = polylines(to_px(&l, &pts), &clip, 0.0);
        stroke(ctx, area, &lines, color, alpha, width, ci.style.dash)?;
        sample_lines(&lines, 0.4 * m.tick, &mut occupied);
        if !ci.label.is_empty() {
            circle_entries.push(LegendEntry {
                label: ci.label.clone(),
                color,
                alpha,
                width,
                dash: ci.style.dash,
                marker: None,
                patch: false,
            });
        }
    }
    draw_series_list(ctx, area, &l, &c.series, &m, &mut entries, &mut occupied)?;
    entries.append(&mut circle_entries);
    for (i, a) in c.arrows.iter().enumerate() {
        let color = a.style.resolved_color(i);
        let alpha = a.style.resolved_alpha();
        let width = ctx.lw(a.style.width);
        let (p0, p1) = (
            to_px(&l, &[a.from]).next().unwrap_or((f64::NAN, f64::NAN)),
            to_px(&l, &[a.to]).next().unwrap_or((f64::NAN, f64::NAN)),
        );
        let head = (4.0 * width).max(ctx.lw(7.0));
        let d = (p1.0 - p0.0).hypot(p1.1 - p0.1);
        if d.is_finite() && d > 0.0 {
            let k = ((d - 0.8 * head) / d).max(0.0);
            let shaft_end = (p0.0 + (p1.0 - p0.0) * k, p0.1 + (p1.1 - p0.1) * k);
            let lines = polylines([p0, shaft_end], &clip, 0.0);
            stroke(ctx, area, &lines, color, alpha, width, a.style.dash)?;
            if clip.contains(p1) {
                arrow_head(area, p1, (p1.0 - p0.0, p1.1 - p0.1), head, color, alpha)?;
            }
            sample_lines(&lines, 0.4 * m.tick, &mut occupied);
        }
        if !a.label.is_empty() {
            entries.push(LegendEntry {
                label: a.label.clone(),
                color,
                alpha,
                width,
                dash: a.style.dash,
                marker: None,
                patch: false,
            });
        }
    }
    for mk in &c.markers {
        let p = to_px(&l, &[mk.at]).next().unwrap_or((f64::NAN, f64::NAN));
        if !(p.0.is_finite() && clip.contains(p)) {
            continue;
        }
        let color = mk.color.unwrap_or(Rgb::BLACK);
        let size = ctx.lw(mk.size);
        marker(area, mk.shape, p, size, color, 1.0)?;
        occupied.push(p);
        if !mk.label.is_empty() {
            let em = m.tick * 0.9;
            let pos = (p.0 + size + 0.3 * em, p.1 - size - 0.1 * em);
            ctx.text(
                area,
                &mk.label,
                em,
                false,
                color,
                pos,
                HAlign::Left,
                VAlign::Bottom,
                false,
            )?;
            let tw = ctx.text_width(&mk.label, em, false);
            occupied.extend((0..6).map(|k| (pos.0 + tw * k as f64 / 5.0, pos.1 - 0.4 * em)));
        }
    }
    draw_axes(ctx, &m, area, &l, true)?;
    legend(
        ctx,
        area,
        l.frame.plot,
        &entries,
        c.legend,
        &occupied,
        m.legend,
    )
}

fn bar_ranges(c: &BarChart) -> (f64, f64) {
    let mut e = Extent::empty();
    e.add(0.0);
    for g in &c.groups {
        for (i, &v) in g.values.iter().enumerate() {
            if i < c.categories.len() {
                e.add(v);
            }
        }
    }
    let (lo, hi) = (e.lo, e.hi);
    if hi <= lo {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let top = if hi > 0.0 { hi + 0.14 * span } else { 0.0 };
    let bottom = if lo < 0.0 { lo - 0.14 * span } else { 0.0 };
    sanitize_range(bottom, top)
}

/// Drops trailing zeros of a decimal number ("0.900" -> "0.9", "2.00" -> "2").
fn trim_zeros(s: String) -> String {
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn bar_legend_entries(c: &BarChart) -> Vec<LegendEntry> {
    c.groups
        .iter()
        .enumerate()
        .filter(|(_, g)| !g.label.is_empty())
        .map(|(i, g)| LegendEntry {
            label: g.label.clone(),
            color: g.color.unwrap_or_else(|| crate::style::palette(i)),
            alpha: 1.0,
            width: 1.0,
            dash: Dash::Solid,
            marker: None,
            patch: true,
        })
        .collect()
}

/// Legend rows laid out horizontally under the title: (rows of entry
/// indices, row height, widths of entries).
fn legend_rows(ctx: &Ctx, m: &Metrics, entries: &[LegendEntry], avail: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    let mut x = 0.0;
    for (i, e) in entries.iter().enumerate() {
        let w = 1.6 * m.legend + ctx.text_width(&e.label, m.legend, false) + 1.2 * m.legend;
        if !cur.is_empty() && x + w > avail {
            rows.push(std::mem::take(&mut cur));
            x = 0.0;
        }
        cur.push(i);
        x += w;
    }
    if !cur.is_empty() {
        rows.push(cur);
    }
    rows
}

pub(crate) fn bar_layout(ctx: &Ctx, c: &BarChart, w: u32, h: u32) -> Layout {
    let m = Metrics::for_panel(ctx, w, h);
    let entries = bar_legend_entries(c);
    let band = if entries.is_empty() || c.legend == LegendPos::Hidden {
        0.0
    } else {
        let rows = legend_rows(ctx, &m, &entries, w as f64 - 2.0 * m.pad);
        rows.len() as f64 * 1.35 * m.legend + 0.2 * m.legend
    };
    let n = c.categories.len().max(1) as f64;
    layout(
        ctx,
        &m,
        (w, h),
        &c.labels,
        (-0.5, n - 0.5),
        bar_ranges(c),
        false,
        &XTicks::Categories,
        band,
    )
}

pub(crate) fn draw_bars<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &BarChart,
) -> Res {
    let (w, h) = area.dim_in_pixel();
    let m = Metrics::for_panel(ctx, w, h);
    let l = bar_layout(ctx, c, w, h);
    // No vertical grid lines for categories.
    let lb = Layout {
        frame: l.frame,
        xticks: Vec::new(),
        xstep: l.xstep,
        yticks: l.yticks.clone(),
        ystep: l.ystep,
        top_band: l.top_band,
    };
    draw_background(ctx, &m, area, &c.labels, &lb)?;
    let p = l.frame.plot;
    let ng = c.groups.len().max(1) as f64;
    let slot = 0.8 / ng;
    let (_, y_zero) = l.frame.to_pixel(0.0, 0.0);
    let bar_px = slot * l.frame.x_scale();
    // One font size for all value labels: the largest that fits the bars,
    // down to 60 % of the tick size; beyond that they are written upright.
    let value_text = |v: f64| trim_zeros(format_sig(v, c.value_digits));
    let widest = c
        .groups
        .iter()
        .flat_map(|g| g.values.iter().take(c.categories.len()))
        .filter(|v| v.is_finite())
        .map(|&v| ctx.text_width(&value_text(v), m.tick, false))
        .fold(0.0f64, f64::max);
    let mut value_em = m.tick * 0.82;
    if widest * 0.82 > bar_px * 1.1 {
        value_em = (m.tick * bar_px * 1.1 / widest).max(m.tick * 0.6);
    }
    let upright = widest * value_em / m.tick > bar_px * 1.3;
    for (gi, g) in c.groups.iter().enumerate() {
        let color = g.color.unwrap_or_else(|| crate::style::palette(gi));
        for (ci, &v) in g.values.iter().enumerate().take(c.categories.len()) {
            let xc = ci as f64 - 0.4 + slot * (gi as f64 + 0.5);
            let (xl, _) = l.frame.to_pixel(xc - 0.5 * slot * 0.92, 0.0);
            let (xr, _) = l.frame.to_pixel(xc + 0.5 * slot * 0.92, 0.0);
            let (xm, _) = l.frame.to_pixel(xc, 0.0);
            if !v.is_finite() {
                if c.value_digits > 0 {
                    ctx.text(
                        area,
                        &format_sig(v, c.value_digits),
                        value_em,
                        false,
                        TEXT_COLOR,
                        (xm, y_zero - 0.3 * m.tick),
                        HAlign::Center,
                        VAlign::Bottom,
                        false,
                    )?;
                }
                continue;
            }
            let (_, yv) = l.frame.to_pixel(0.0, v);
            let yv = yv.clamp(p.y0 as f64, p.y1 as f64);
            fill_rect(area, (xl, y_zero), (xr, yv), color, 1.0, None)?;
            if c.value_digits > 0 {
                let text = value_text(v);
                let em = value_em;
                if !upright {
                    let (pos, va) = if v >= 0.0 {
                        ((xm, yv - 0.3 * em), VAlign::Bottom)
                    } else {
                        ((xm, yv + 0.3 * em), VAlign::Top)
                    };
                    ctx.text(
                        area,
                        &text,
                        em,
                        false,
                        TEXT_COLOR,
                        pos,
                        HAlign::Center,
                        va,
                        false,
                    )?;
                } else {
                    // Too narrow: write the value upright beyond the bar end.
                    let (pos, ha) = if v >= 0.0 {
                        ((xm, yv - 0.3 * em), HAlign::Left)
                    } else {
                        ((xm, yv + 0.3 * em), HAlign::Right)
                    };
                    ctx.text(
                        area,
                        &text,
                        em,
                        false,
                        TEXT_COLOR,
                        pos,
                        ha,
                        VAlign::Center,
                        true,
                    )?;
                }
            }
        }
    }
    // Zero line.
    stroke(
        ctx,
        area,
        &[vec![(p.x0 as f64, y_zero), (p.x1 as f64, y_zero)]],
        AXIS_COLOR,
        1.0,
        ctx.lw(1.0),
        Dash::Solid,
    )?;
    draw_axes(ctx, &m, area, &l, false)?;
    // Category names.
    let n = c.categories.len();
    if n > 0 {
        let slot_px = l.frame.x_scale();
        for (i, name) in c.categories.iter().enumerate() {
            let (x, _) = l.frame.to_pixel(i as f64, 0.0);
            let mut em = m.tick;
            let tw = ctx.text_width(name, em, false);
            if tw > slot_px * 0.95 {
                em = (em * slot_px * 0.95 / tw).max(m.tick * 0.65);
            }
            ctx.text(
                area,
                name,
                em,
                false,
                TEXT_COLOR,
                (x, p.y1 as f64 + 0.35 * m.tick + 0.3 * m.tick),
                HAlign::Center,
                VAlign::Top,
                false,
            )?;
        }
    }
    // Horizontal legend under the title.
    let entries = bar_legend_entries(c);
    if !entries.is_empty() && c.legend != LegendPos::Hidden {
        let rows = legend_rows(ctx, &m, &entries, w as f64 - 2.0 * m.pad);
        let row_h = 1.35 * m.legend;
        let y_top = p.y0 as f64 - 0.7 * m.tick - l.top_band;
        for (ri, row) in rows.iter().enumerate() {
            let widths: Vec<f64> = row
                .iter()
                .map(|&i| 1.6 * m.legend + ctx.text_width(&entries[i].label, m.legend, false))
                .collect();
            let total: f64 = widths.iter().sum::<f64>() + 1.2 * m.legend * (row.len() as f64 - 1.0);
            let mut x = 0.5 * (p.x0 + p.x1) as f64 - 0.5 * total;
            let cy = y_top + row_h * (ri as f64 + 0.5);
            for (k, &i) in row.iter().enumerate() {
                let e = &entries[i];
                let s = 0.42 * m.legend;
                fill_rect(
                    area,
                    (x, cy - s),
                    (x + 2.0 * s * 1.3, cy + s),
                    e.color,
                    1.0,
                    None,
                )?;
                ctx.text(
                    area,
                    &e.label,
                    m.legend,
                    false,
                    TEXT_COLOR,
                    (x + 1.6 * m.legend, cy),
                    HAlign::Left,
                    VAlign::Center,
                    false,
                )?;
                x += widths[k] + 1.2 * m.legend;
            }
        }
    }
    Ok(())
}
