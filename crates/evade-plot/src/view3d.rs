//! The 3D view on plotters' `build_cartesian_3d().with_projection`.
//!
//! Added here: one scale on all three axes (plotters maps every axis onto
//! the same cube, so the ranges are made equally long), z up (plotters'
//! vertical axis is its y), axis titles (plotters' 3D axes have none),
//! sphere outlines and the legend under the view, where it covers nothing.

use crate::chart::{marker, titled, PlotArea};
use crate::draw::{
    dashed, draw_legend, drawn_radius, legend_size, line_sample, stroke, text_size, tick_format,
    Ctx, Extent, Metrics, Res,
};
use crate::error::draw_err;
use crate::panel::{LegendPos, View3d};
use crate::style::{Rgb, Style};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A point in plotters' frame: (x, z, −y). plotters' vertical axis is its
/// second, and its frame is left-handed on screen, so our y is negated.
type P3 = (f64, f64, f64);

fn to_plotters(p: (f64, f64, f64)) -> P3 {
    (p.0, p.2, -p.1)
}

fn finite(p: &(f64, f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.2.is_finite()
}

/// The cube around everything drawn (our axes): centre and half side.
fn cube(v: &View3d) -> ([f64; 3], f64) {
    let mut e = [Extent::new(), Extent::new(), Extent::new()];
    let mut add = |p: (f64, f64, f64), r: f64| {
        if finite(&p) && r.is_finite() {
            for (k, c) in [p.0, p.1, p.2].into_iter().enumerate() {
                e[k].add(c - r);
                e[k].add(c + r);
            }
        }
    };
    for &p in v.paths.iter().flat_map(|s| &s.points) {
        add(p, 0.0);
    }
    for s in v.spheres.iter().filter(|s| s.radius > 0.0) {
        add(s.center, s.radius);
    }
    v.markers.iter().for_each(|m| add(m.at, 0.0));
    let r = e.map(|x| x.padded(0.0));
    let half = r.iter().map(|r| 0.5 * (r.1 - r.0)).fold(1e-9, f64::max) * 1.06;
    (r.map(|r| 0.5 * (r.0 + r.1)), half)
}

type F64 = plotters::coord::types::RangedCoordf64;
type Chart3<'a, DB> = ChartContext<'a, DB, plotters::coord::cartesian::Cartesian3d<F64, F64, F64>>;

/// The canvas pixel of a point of our frame.
fn screen<DB: DrawingBackend>(chart: &Chart3<'_, DB>, p: [f64; 3]) -> (i32, i32) {
    chart
        .plotting_area()
        .map_coordinate(&to_plotters((p[0], p[1], p[2])))
}

/// Draws a 3D polyline (our frame), dashed or not; non-finite points break
/// it; labelled, its first piece is a legend entry.
fn path3<'a, DB: DrawingBackend + 'a>(
    ctx: &Ctx,
    chart: &mut Chart3<'a, DB>,
    pts: impl IntoIterator<Item = (f64, f64, f64)>,
    style: &Style,
    color: Rgb,
    label: &str,
) -> Res {
    let pts: Vec<P3> = pts.into_iter().map(to_plotters).collect();
    let pieces = pts.split(|p| !finite(p)).filter(|s| !s.is_empty());
    let pieces = pieces.map(<[P3]>::to_vec).collect();
    stroke(ctx, chart, pieces, style, color, label).map(|_| ())
}

pub(crate) fn draw_view3d<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    v: &View3d,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let (m, area) = titled(&ctx, area, &v.title)?;
    let named: Vec<&str> = v
        .paths
        .iter()
        .map(|p| p.label.as_str())
        .chain(v.spheres.iter().map(|s| s.label.as_str()))
        .filter(|l| !l.is_empty())
        .collect();
    let (lw, lh) = legend_size(&ctx, &area, &m, &named);
    let strip = if named.is_empty() || v.legend == LegendPos::Hidden {
        0.0
    } else {
        lh + 0.6 * m.tick
    };
    let (c, half) = cube(v);
    let r = |k: usize| (c[k] - half)..(c[k] + half);
    let or = |v: f64, default| if v.is_finite() { v } else { default };
    let az = or(v.camera.azimuth_deg.to_radians(), -1.0);
    let el = or(v.camera.elevation_deg.clamp(-89.0, 89.0).to_radians(), 0.4);
    let mut chart = ChartBuilder::on(&area)
        .margin(1.6 * m.tick)
        .build_cartesian_3d(r(0), r(2), -(c[1] + half)..-(c[1] - half))
        .map_err(draw_err)?;
    // Fit the projected cube, with room for its tick labels and axis
    // titles, into the area above the legend strip (plotters clamps every
    // point into the plotting area, so the legend must lie inside it).
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (w, h) = (px.end - px.start, py.end - py.start);
    let size = w.min(h) * 4 / 5;
    let before = (size / 2, size / 2, size / 2);
    let project = |chart: &mut Chart3<'_, DB>, scale: f64, after: (i32, i32)| {
        chart.with_projection(|mut pb| {
            // Our azimuth is the camera's direction from +x towards +y.
            pb.yaw = az + std::f64::consts::FRAC_PI_2;
            pb.pitch = el;
            pb.scale = scale;
            pb.set_pivot(before, after);
            pb.into_matrix()
        });
    };
    let centre = ((px.start + px.end) / 2, (py.start + py.end) / 2);
    project(&mut chart, 1.0, centre);
    let mut e = (Extent::new(), Extent::new());
    for k in 0..8 {
        let sign = |b: usize| if k >> b & 1 == 1 { half } else { -half };
        let q = screen(&chart, [c[0] + sign(0), c[1] + sign(1), c[2] + sign(2)]);
        e.0.add((q.0 - centre.0) as f64);
        e.1.add((q.1 - centre.1) as f64);
    }
    let (side, below, above) = (3.4 * m.tick, 3.9 * m.tick, 0.6 * m.tick);
    let free = h as f64 - strip;
    let scale = ((w as f64 - 2.0 * side) / (e.0.hi - e.0.lo).max(1.0))
        .min((free - below - above) / (e.1.hi - e.1.lo).max(1.0))
        .max(0.05);
    let after = (
        centre.0 - (scale * 0.5 * (e.0.lo + e.0.hi)) as i32,
        py.start + (above + 0.5 * (free - below - above) - scale * 0.5 * (e.1.lo + e.1.hi)) as i32,
    );
    project(&mut chart, scale, after);
    let font = ctx.text(m.tick);
    let fx = tick_format(c[0] - half, c[0] + half, 6);
    let fy = {
        let f = tick_format(c[1] - half, c[1] + half, 6);
        move |v: &f64| f(&-v)
    };
    let fz = tick_format(c[2] - half, c[2] + half, 6);
    chart
        .configure_axes()
        .light_grid_style(Rgb(232, 232, 232).rgba(1.0))
        .bold_grid_style(Rgb(215, 215, 215).rgba(1.0))
        .axis_panel_style(Rgb(246, 246, 246).rgba(1.0).filled())
        .max_light_lines(0)
        .x_labels(6)
        .y_labels(6)
        .z_labels(6)
        .tick_size(ctx.px(5.0) as i32)
        .label_style(font.clone())
        .x_formatter(&fx)
        .y_formatter(&fz)
        .z_formatter(&fy)
        .draw()
        .map_err(draw_err)?;
    axis_titles(&ctx, &m, &mut chart, v, c, half)?;
    let floor = c[2] - half;
    if v.floor_shadows {
        let shadow = Style::solid().width(1.2);
        for s in &v.paths {
            let pts = s.points.iter().map(|p| (p.0, p.1, floor));
            path3(&ctx, &mut chart, pts, &shadow, Rgb(190, 190, 190), "")?;
        }
    }
    // Spheres: three faint great circles and the outline (a parallel
    // projection shows a sphere as a circle of its radius, on screen).
    let a = screen(&chart, c);
    let len = |k: usize| {
        let mut p = c;
        p[k] += half;
        let q = screen(&chart, p);
        ((q.0 - a.0) as f64).hypot((q.1 - a.1) as f64)
    };
    let unit = len(2).max(len(0)).max(len(1)) / half;
    for (i, s) in v.spheres.iter().enumerate() {
        if !(drawn_radius(s.radius) && finite(&s.center)) {
            continue;
        }
        let color = s.style.resolved_color(i);
        if s.rings {
            let ring = Style::solid()
                .width(1.0)
                .alpha(0.35 * s.style.resolved_alpha());
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                let pts = (0..=96).map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / 96.0;
                    let mut q = [s.center.0, s.center.1, s.center.2];
                    q[a] += s.radius * t.cos();
                    q[b] += s.radius * t.sin();
                    (q[0], q[1], q[2])
                });
                path3(&ctx, &mut chart, pts, &ring, color, "")?;
            }
        }
        let rad = |v: f64| (s.radius * unit * v).round() as i32;
        let outline: Vec<(i32, i32)> = (0..=160)
            .map(|k| std::f64::consts::TAU * k as f64 / 160.0)
            .map(|t| (rad(t.cos()), rad(t.sin())))
            .collect();
        let shape = ctx.stroke(&s.style, color);
        let at = to_plotters(s.center);
        let e = EmptyElement::at(at) + dashed(&ctx, outline, shape, s.style.dash);
        let anno = chart.draw_series(std::iter::once(e)).map_err(draw_err)?;
        if !s.label.is_empty() {
            anno.label(s.label.as_str())
                .legend(line_sample(&ctx, shape, s.style.dash));
        }
    }
    for (i, s) in v.paths.iter().enumerate() {
        let color = s.style.resolved_color(i);
        let pts = s.points.iter().copied();
        path3(&ctx, &mut chart, pts, &s.style, color, &s.label)?;
    }
    for mk in v.markers.iter().filter(|m| finite(&m.at)) {
        let color = mk.color.unwrap_or(Rgb::BLACK);
        let at = to_plotters(mk.at);
        marker(&mut chart, mk.shape, ctx.px(mk.size), color, &at)?;
        if !mk.label.is_empty() {
            let f = ctx.font(0.9 * m.tick, false).color(&color.rgba(1.0));
            let off = ctx.px(mk.size * 1.3) as i32;
            let e = EmptyElement::at(at) + Text::new(mk.label.clone(), (off, -off), f);
            chart.draw_series(std::iter::once(e)).map_err(draw_err)?;
        }
    }
    if strip > 0.0 {
        let x = (w as f64 - lw).max(0.0) / 2.0;
        let y = (h as f64 - lh - 0.3 * m.tick).max(0.0);
        let at = SeriesLabelPosition::Coordinate(x as i32, y as i32);
        draw_legend(&ctx, &mut chart, &m, at)?;
    }
    Ok(None)
}

/// Writes each axis title beyond the middle of one of its edges: the lowest
/// on screen for x and y, the leftmost for z, pushed away from the cube.
fn axis_titles<'a, DB: DrawingBackend + 'a>(
    ctx: &Ctx,
    m: &Metrics,
    chart: &mut Chart3<'a, DB>,
    v: &View3d,
    c: [f64; 3],
    half: f64,
) -> Res {
    let area = chart.plotting_area();
    let (root, base) = (area.strip_coord_spec(), area.get_base_pixel());
    let centre = screen(chart, c);
    let font = ctx.font(m.label, false);
    let style = ctx.text(m.label).pos(Pos::new(HPos::Center, VPos::Center));
    for (k, title) in v
        .axis_labels
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
    {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let mids = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)].map(|(sa, sb)| {
            let mut p = c;
            p[a] += sa * half;
            p[b] += sb * half;
            screen(chart, p)
        });
        let lowest = |p: &(i32, i32)| if k == 2 { -p.0 } else { p.1 };
        let Some(p) = mids.into_iter().max_by_key(lowest) else {
            continue;
        };
        let (dx, dy) = ((p.0 - centre.0) as f64, (p.1 - centre.1) as f64);
        let d = dx.hypot(dy).max(1.0);
        let (tw, th) = text_size(area, title, &font);
        let push = 2.4 * m.tick + 0.5 * (tw * (dx / d).abs() + th * (dy / d).abs());
        let (x, y) = (p.0 as f64 + dx / d * push, p.1 as f64 + dy / d * push);
        let at = (x as i32 - base.0, y as i32 - base.1);
        root.draw(&Text::new(title.clone(), at, style.clone()))
            .map_err(draw_err)?;
    }
    Ok(())
}
