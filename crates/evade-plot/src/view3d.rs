//! The 3D perspective view.

use crate::chart2d::Metrics;
use crate::panel::View3d;
use crate::render::{
    legend, marker, polylines, sample_lines, stroke, ClipRect, Ctx, HAlign, LegendEntry, Res,
    VAlign,
};
use crate::scale::{nice_ticks, tick_formatter, Extent, PixelRect};
use crate::style::{Dash, Rgb};
use plotters::coord::Shift;
use plotters::prelude::*;

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn mul(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    if n > 0.0 && n.is_finite() {
        mul(a, 1.0 / n)
    } else {
        [1.0, 0.0, 0.0]
    }
}
fn finite3(p: (f64, f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.2.is_finite()
}

const TEXT_COLOR: Rgb = Rgb(20, 20, 20);
const PANE_COLOR: Rgb = Rgb(246, 246, 246);
const PANE_EDGE: Rgb = Rgb(150, 150, 150);
const GRID_COLOR: Rgb = Rgb(218, 218, 218);

/// A perspective camera mapping world points to unscaled screen coordinates.
struct Projector {
    cam: V3,
    f: V3,
    r: V3,
    u: V3,
    focal: f64,
    /// Screen fit: pixel = offset + scale * (X, -Y).
    scale: f64,
    off: (f64, f64),
}

impl Projector {
    fn raw(&self, p: V3) -> Option<(f64, f64)> {
        let q = sub(p, self.cam);
        let depth = dot(q, self.f);
        if depth.is_nan() || depth <= 1e-9 * self.focal {
            return None;
        }
        let k = self.focal / depth;
        Some((dot(q, self.r) * k, -dot(q, self.u) * k))
    }

    fn px(&self, p: V3) -> (f64, f64) {
        match self.raw(p) {
            Some((x, y)) => (self.off.0 + self.scale * x, self.off.1 + self.scale * y),
            None => (f64::NAN, f64::NAN),
        }
    }
}

struct BoxGeom {
    lo: V3,
    hi: V3,
}

fn bounds(v: &View3d) -> BoxGeom {
    let mut e = [Extent::empty(), Extent::empty(), Extent::empty()];
    let mut add_p = |p: (f64, f64, f64), r: f64| {
        if finite3(p) {
            e[0].add(p.0 - r);
            e[0].add(p.0 + r);
            e[1].add(p.1 - r);
            e[1].add(p.1 + r);
            e[2].add(p.2 - r);
            e[2].add(p.2 + r);
        }
    };
    for s in &v.paths {
        for &p in &s.points {
            add_p(p, 0.0);
        }
    }
    for s in &v.spheres {
        if s.radius.is_finite() && s.radius > 0.0 {
            add_p(s.center, s.radius);
        }
    }
    for m in &v.markers {
        add_p(m.at, 0.0);
    }
    let ranges: Vec<(f64, f64)> = e.iter().map(|x| x.padded(0.0)).collect();
    let span = ranges
        .iter()
        .map(|r| r.1 - r.0)
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for k in 0..3 {
        let (a, b) = ranges[k];
        let pad = 0.04 * span;
        let mut a = a - pad;
        let mut b = b + pad;
        // Keep the box from collapsing into a slab.
        let min = 0.3 * span;
        if b - a < min {
            let c = 0.5 * (a + b);
            a = c - 0.5 * min;
            b = c + 0.5 * min;
        }
        lo[k] = a;
        hi[k] = b;
    }
    BoxGeom { lo, hi }
}

fn corner(b: &BoxGeom, ix: usize, iy: usize, iz: usize) -> V3 {
    [
        if ix == 0 { b.lo[0] } else { b.hi[0] },
        if iy == 0 { b.lo[1] } else { b.hi[1] },
        if iz == 0 { b.lo[2] } else { b.hi[2] },
    ]
}

fn sphere_outline(c: V3, r: f64, cam: V3, n: usize) -> Vec<V3> {
    let w = norm(sub(c, cam));
    let mut a = cross(w, [0.0, 0.0, 1.0]);
    if dot(a, a) < 1e-12 {
        a = [1.0, 0.0, 0.0];
    }
    let a = norm(a);
    let b = cross(a, w);
    (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            add(c, add(mul(a, r * t.cos()), mul(b, r * t.sin())))
        })
        .collect()
}

fn ring(c: V3, r: f64, e1: V3, e2: V3, n: usize) -> Vec<V3> {
    (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            add(c, add(mul(e1, r * t.cos()), mul(e2, r * t.sin())))
        })
        .collect()
}

pub(crate) fn draw_view3d<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    v: &View3d,
) -> Res {
    let (w, h) = area.dim_in_pixel();
    let m = Metrics::for_panel(ctx, w, h);
    let (wf, hf) = (w as f64, h as f64);
    // Title.
    let title_h = if v.title.is_empty() {
        0.0
    } else {
        ctx.text(
            area,
            &v.title,
            m.title,
            true,
            TEXT_COLOR,
            (0.5 * wf, m.pad + 0.35 * m.title),
            HAlign::Center,
            VAlign::Top,
            false,
        )?;
        1.7 * m.title
    };
    let b = bounds(v);
    let center = mul(add(b.lo, b.hi), 0.5);
    let half_diag = 0.5 * dot(sub(b.hi, b.lo), sub(b.hi, b.lo)).sqrt();
    let az = v.camera.azimuth_deg.to_radians();
    let el = v.camera.elevation_deg.clamp(-89.0, 89.0).to_radians();
    let el = if el.is_finite() { el } else { 0.4 };
    let az = if az.is_finite() { az } else { -1.0 };
    let dist = if v.camera.distance.is_finite() {
        v.camera.distance.max(1.5)
    } else {
        6.0
    } * half_diag;
    let d = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
    let cam = add(center, mul(d, dist));
    let f = mul(d, -1.0);
    let r = norm(cross(f, [0.0, 0.0, 1.0]));
    let u = cross(r, f);
    let mut pj = Projector {
        cam,
        f,
        r,
        u,
        focal: dist,
        scale: 1.0,
        off: (0.0, 0.0),
    };

    // Which panes are at the back.
    let far = |k: usize| -> usize {
        if cam[k] > center[k] {
            0
        } else {
            1
        }
    };
    let (xf, yf) = (far(0), far(1));
    let zf = if el >= 0.0 { 0 } else { 1 };
    let (xn, yn) = (1 - xf, 1 - yf);

    // Fit the projected box (and spheres) into the panel.
    let mut ex = Extent::empty();
    let mut ey = Extent::empty();
    for ix in 0..2 {
        for iy in 0..2 {
            for iz in 0..2 {
                if let Some((x, y)) = pj.raw(corner(&b, ix, iy, iz)) {
                    ex.add(x);
                    ey.add(y);
                }
            }
        }
    }
    let margin_side = 3.6 * m.tick;
    let margin_bottom = 3.6 * m.tick;
    let avail = PixelRect {
        x0: (m.pad + margin_side) as i32,
        y0: (m.pad + title_h + 0.8 * m.tick) as i32,
        x1: (wf - m.pad - margin_side) as i32,
        y1: (hf - m.pad - margin_bottom) as i32,
    };
    let (bw, bh) = ((ex.hi - ex.lo).max(1e-12), (ey.hi - ey.lo).max(1e-12));
    let scale = (avail.width().max(4) as f64 / bw).min(avail.height().max(4) as f64 / bh);
    pj.scale = if scale.is_finite() { scale } else { 1.0 };
    pj.off = (
        0.5 * (avail.x0 + avail.x1) as f64 - pj.scale * 0.5 * (ex.lo + ex.hi),
        0.5 * (avail.y0 + avail.y1) as f64 - pj.scale * 0.5 * (ey.lo + ey.hi),
    );
    let whole = ClipRect {
        x0: 0.0,
        y0: 0.0,
        x1: wf,
        y1: hf,
    };
    let proj_line = |pts: &[V3]| -> Vec<Vec<(f64, f64)>> {
        polylines(pts.iter().map(|&p| pj.px(p)), &whole, 0.6 * ctx.ss)
    };

    // Panes.
    let panes: [[V3; 4]; 3] = [
        // floor
        [
            corner(&b, 0, 0, zf),
            corner(&b, 1, 0, zf),
            corner(&b, 1, 1, zf),
            corner(&b, 0, 1, zf),
        ],
        // x = far
        [
            corner(&b, xf, 0, 0),
            corner(&b, xf, 1, 0),
            corner(&b, xf, 1, 1),
            corner(&b, xf, 0, 1),
        ],
        // y = far
        [
            corner(&b, 0, yf, 0),
            corner(&b, 1, yf, 0),
            corner(&b, 1, yf, 1),
            corner(&b, 0, yf, 1),
        ],
    ];
    for pane in &panes {
        let pts: Vec<(i32, i32)> = pane
            .iter()
            .map(|&p| pj.px(p))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|(x, y)| (x.round() as i32, y.round() as i32))
            .collect();
        if pts.len() == 4 {
            area.draw(&Polygon::new(
                pts,
                ShapeStyle {
                    color: PANE_COLOR.rgba(1.0),
                    filled: true,
                    stroke_width: 1,
                },
            ))
            .map_err(crate::error::draw_err)?;
        }
    }
    // Grid lines on the panes.
    // Axes: ticks and labels on three edges.
    let bc = center;
    let axes: [(usize, V3, V3, V3); 3] = {
        // x along the floor edge nearest the viewer in y.
        let x_edge_a = corner(&b, 0, yn, zf);
        let x_edge_b = corner(&b, 1, yn, zf);
        let x_out = [0.0, x_edge_a[1] - bc[1], 0.0];
        let y_edge_a = corner(&b, xn, 0, zf);
        let y_edge_b = corner(&b, xn, 1, zf);
        let y_out = [y_edge_a[0] - bc[0], 0.0, 0.0];
        // z on the side vertical edge that appears leftmost.
        let cand = [(xn, yf), (xf, yn)];
        let (zx, zy) = cand
            .iter()
            .copied()
            .min_by(|a, bb| {
                let pa = pj.px(corner(&b, a.0, a.1, 0)).0;
                let pb = pj.px(corner(&b, bb.0, bb.1, 0)).0;
                pa.partial_cmp(&pb).unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or((xn, yf));
        let z_edge_a = corner(&b, zx, zy, 0);
        let z_edge_b = corner(&b, zx, zy, 1);
        let z_out = [z_edge_a[0] - bc[0], z_edge_a[1] - bc[1], 0.0];
        [
            (0, x_edge_a, x_edge_b, x_out),
            (1, y_edge_a, y_edge_b, y_out),
            (2, z_edge_a, z_edge_b, z_out),
        ]
    };
    // Ticks per axis: as many (up to 5) as leave room between the labels
    // along the projected edge.
    let ticks: Vec<(Vec<f64>, f64)> = axes
        .iter()
        .map(|&(k, a, bb, _)| {
            let (pa, pb) = (pj.px(a), pj.px(bb));
            let len = (pb.0 - pa.0).hypot(pb.1 - pa.1);
            let (ex, ey) = if len > 0.0 {
                ((pb.0 - pa.0) / len, (pb.1 - pa.1) / len)
            } else {
                (1.0, 0.0)
            };
            let mut chosen = nice_ticks(b.lo[k], b.hi[k], 2);
            for target in [5, 4, 3] {
                let (ts, step) = nice_ticks(b.lo[k], b.hi[k], target);
                let fmt = tick_formatter(&ts, step);
                let need = ts
                    .iter()
                    .map(|&t| {
                        let tw = ctx.text_width(&fmt(t), m.tick, false);
                        ex.abs() * tw + ey.abs() * 0.75 * m.tick
                    })
                    .fold(0.0f64, f64::max)
                    + 0.8 * m.tick;
                let gap = if ts.len() > 1 {
                    len * step / (b.hi[k] - b.lo[k])
                } else {
                    f64::INFINITY
                };
                if gap >= need {
                    chosen = (ts, step);
                    break;
                }
            }
            chosen
        })
        .collect();
    let grid_w = ctx.lw(1.0);
    let zc = if zf == 0 { b.lo[2] } else { b.hi[2] };
    let xcf = if xf == 0 { b.lo[0] } else { b.hi[0] };
    let ycf = if yf == 0 { b.lo[1] } else { b.hi[1] };
    let mut grid: Vec<[V3; 2]> = Vec::new();
    for &t in &ticks[0].0 {
        grid.push([[t, b.lo[1], zc], [t, b.hi[1], zc]]);
        grid.push([[t, ycf, b.lo[2]], [t, ycf, b.hi[2]]]);
    }
    for &t in &ticks[1].0 {
        grid.push([[b.lo[0], t, zc], [b.hi[0], t, zc]]);
        grid.push([[xcf, t, b.lo[2]], [xcf, t, b.hi[2]]]);
    }
    for &t in &ticks[2].0 {
        grid.push([[xcf, b.lo[1], t], [xcf, b.hi[1], t]]);
        grid.push([[b.lo[0], ycf, t], [b.hi[0], ycf, t]]);
    }
    for g in &grid {
        stroke(
            ctx,
            area,
            &proj_line(g),
            GRID_COLOR,
            1.0,
            grid_w,
            Dash::Solid,
        )?;
    }
    // Pane borders.
    for pane in &panes {
        let mut pts = pane.to_vec();
        pts.push(pane[0]);
        stroke(
            ctx,
            area,
            &proj_line(&pts),
            PANE_EDGE,
            1.0,
            grid_w,
            Dash::Solid,
        )?;
    }

    let mut occupied = Vec::new();
    let mut entries = Vec::new();
    let mut sphere_entries = Vec::new();
    // Floor shadows.
    if v.floor_shadows {
        for s in &v.paths {
            let pts: Vec<V3> = s
                .points
                .iter()
                .map(|&p| {
                    if finite3(p) {
                        [p.0, p.1, zc]
                    } else {
                        [f64::NAN; 3]
                    }
                })
                .collect();
            stroke(
                ctx,
                area,
                &proj_line(&pts),
                Rgb(190, 190, 190),
                1.0,
                ctx.lw(1.2),
                Dash::Solid,
            )?;
        }
    }
    // Spheres.
    for (i, s) in v.spheres.iter().enumerate() {
        if !(s.radius.is_finite() && s.radius > 0.0 && finite3(s.center)) {
            continue;
        }
        let c = [s.center.0, s.center.1, s.center.2];
        let color = s.style.resolved_color(i);
        let alpha = s.style.resolved_alpha();
        let width = ctx.lw(s.style.width);
        if s.rings {
            let n = 96;
            for (e1, e2) in [
                ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
                ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            ] {
                let lines = proj_line(&ring(c, s.radius, e1, e2, n));
                stroke(
                    ctx,
                    area,
                    &lines,
                    color,
                    alpha * 0.35,
                    ctx.lw(1.0),
                    Dash::Solid,
                )?;
            }
        }
        let lines = proj_line(&sphere_outline(c, s.radius, cam, 160));
        stroke(ctx, area, &lines, color, alpha, width, s.style.dash)?;
        sample_lines(&lines, 0.4 * m.tick, &mut occupied);
        if !s.label.is_empty() {
            sphere_entries.push(LegendEntry {
                label: s.label.clone(),
                color,
                alpha,
                width,
                dash: s.style.dash,
                marker: None,
                patch: false,
            });
        }
    }
    // Paths.
    for (i, s) in v.paths.iter().enumerate() {
        let color = s.style.resolved_color(i);
        let alpha = s.style.resolved_alpha();
        let width = ctx.lw(s.style.width);
        let pts: Vec<V3> = s
            .points
            .iter()
            .map(|&p| {
                if finite3(p) {
                    [p.0, p.1, p.2]
                } else {
                    [f64::NAN; 3]
                }
            })
            .collect();
        let lines = proj_line(&pts);
        stroke(ctx, area, &lines, color, alpha, width, s.style.dash)?;
        sample_lines(&lines, 0.4 * m.tick, &mut occupied);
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
    entries.append(&mut sphere_entries);
    // Markers.
    for mk in &v.markers {
        if !finite3(mk.at) {
            continue;
        }
        let p = pj.px([mk.at.0, mk.at.1, mk.at.2]);
        let color = mk.color.unwrap_or(Rgb::BLACK);
        let size = ctx.lw(mk.size);
        marker(area, mk.shape, p, size, color, 1.0)?;
        occupied.push(p);
        if !mk.label.is_empty() {
            let em = 0.9 * m.tick;
            ctx.text(
                area,
                &mk.label,
                em,
                false,
                color,
                (p.0 + size + 0.3 * em, p.1 - size - 0.1 * em),
                HAlign::Left,
                VAlign::Bottom,
                false,
            )?;
        }
    }

    let tick_len = 0.4 * m.tick;
    for (k, a, bb, out) in axes {
        let out = norm(out);
        let (ts, step) = &ticks[k];
        let fmt = tick_formatter(ts, *step);
        // Screen direction of "outwards".
        let mid = mul(add(a, bb), 0.5);
        let p0 = pj.px(mid);
        let p1 = pj.px(add(mid, mul(out, half_diag * 0.1)));
        let (mut dx, mut dy) = (p1.0 - p0.0, p1.1 - p0.1);
        let n = dx.hypot(dy);
        if n > 1e-9 && n.is_finite() {
            dx /= n;
            dy /= n;
        } else {
            dx = 0.0;
            dy = 1.0;
        }
        let mut max_ext: f64 = 0.0;
        for &t in ts {
            let mut p = a;
            p[k] = t;
            let s = pj.px(p);
            if !(s.0.is_finite() && s.1.is_finite()) {
                continue;
            }
            stroke(
                ctx,
                area,
                &[vec![s, (s.0 + dx * tick_len, s.1 + dy * tick_len)]],
                Rgb(60, 60, 60),
                1.0,
                ctx.lw(1.0),
                Dash::Solid,
            )?;
            let text = fmt(t);
            let tw = ctx.text_width(&text, m.tick, false);
            let th = 0.75 * m.tick;
            let ext = dx.abs() * 0.5 * tw + dy.abs() * 0.5 * th;
            max_ext = max_ext.max(2.0 * ext);
            let dist = tick_len + 0.35 * m.tick + ext;
            ctx.text(
                area,
                &text,
                m.tick,
                false,
                TEXT_COLOR,
                (s.0 + dx * dist, s.1 + dy * dist),
                HAlign::Center,
                VAlign::Center,
                false,
            )?;
        }
        let label = &v.axis_labels[k];
        if !label.is_empty() {
            let ps = pj.px(mid);
            let em = m.label;
            let dist = tick_len + 0.35 * m.tick + max_ext + 0.5 * em;
            let rotated = k == 2;
            let tw = ctx.text_width(label, em, false);
            let (lw_, lh_) = if rotated {
                (0.75 * em, tw)
            } else {
                (tw, 0.75 * em)
            };
            let ext = dx.abs() * 0.5 * lw_ + dy.abs() * 0.5 * lh_;
            let pos = (ps.0 + dx * (dist + ext), ps.1 + dy * (dist + ext));
            ctx.text(
                area,
                label,
                em,
                false,
                TEXT_COLOR,
                pos,
                HAlign::Center,
                VAlign::Center,
                rotated,
            )?;
        }
    }
    let plot = PixelRect {
        x0: m.pad as i32,
        y0: (m.pad + title_h) as i32,
        x1: (wf - m.pad) as i32,
        y1: (hf - m.pad) as i32,
    };
    // Keep the legend away from the box itself where possible.
    for pane in &panes {
        let mut pts = pane.to_vec();
        pts.push(pane[0]);
        sample_lines(&proj_line(&pts), 0.6 * m.tick, &mut occupied);
    }
    legend(ctx, area, plot, &entries, v.legend, &occupied, m.legend)
}
