//! Drawing primitives shared by all panel kinds: text placement, clipped
//! and decimated polylines, markers and legends. Everything here works in
//! pixel coordinates of a panel's drawing area.

use crate::error::{draw_err, PlotError};
use crate::font::{ensure_fonts, FONT_FAMILY};
use crate::panel::LegendPos;
use crate::scale::PixelRect;
use crate::style::{Dash, MarkerShape, Rgb};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontDesc, FontFamily, FontStyle, FontTransform, ShapeStyle};

pub(crate) type Res = Result<(), PlotError>;

/// Horizontal alignment of text relative to its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum HAlign {
    Left,
    Center,
    Right,
}

/// Vertical alignment of text relative to its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VAlign {
    /// Anchor at the top of capital letters.
    Top,
    /// Anchor at the middle of capital letters.
    Center,
    /// Anchor at the bottom of descenders.
    Bottom,
}

// DejaVu Sans metrics, in em.
const CAP_HEIGHT: f64 = 0.729;
const DESCENT: f64 = 0.236;
/// ab_glyph scales a font so that ascent - descent = size; for DejaVu Sans
/// that is 1.164 em.
const BITMAP_SIZE_PER_EM: f64 = 1.164;
/// The SVG backend writes `font-size = size / 1.24`.
const SVG_SIZE_PER_EM: f64 = 1.24;

/// Rendering context: which backend, and how many canvas pixels make one
/// output pixel (supersampling).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx {
    pub svg: bool,
    /// Canvas pixels per output pixel.
    pub ss: f64,
    /// User font/line scale.
    pub font_scale: f64,
}

impl Ctx {
    fn size_per_em(&self) -> f64 {
        if self.svg {
            SVG_SIZE_PER_EM
        } else {
            BITMAP_SIZE_PER_EM
        }
    }

    /// Where a `VPos::Top` anchor puts the baseline, below the anchor, in em.
    fn baseline_below_top_anchor(&self) -> f64 {
        if self.svg {
            0.76
        } else {
            0.5 * BITMAP_SIZE_PER_EM
        }
    }

    pub fn font(&self, em: f64, bold: bool) -> FontDesc<'static> {
        ensure_fonts();
        FontDesc::new(
            FontFamily::Name(FONT_FAMILY),
            (em * self.size_per_em()).max(1.0),
            if bold {
                FontStyle::Bold
            } else {
                FontStyle::Normal
            },
        )
    }

    /// A line width given in output pixels, in canvas pixels.
    pub fn lw(&self, w: f64) -> f64 {
        if w.is_finite() {
            w * self.ss * self.font_scale
        } else {
            0.0
        }
    }

    /// The advance width of `text` in canvas pixels.
    pub fn text_width(&self, text: &str, em: f64, bold: bool) -> f64 {
        if text.is_empty() || (em.is_nan() || em <= 0.0) {
            return 0.0;
        }
        layout_glyphs(text, em, bold, |_, _, _| {})
    }

    /// Draws `text` with its alignment point at `(x, y)`; `rotated` turns it
    /// 90° counter-clockwise (reading upwards), the alignment then applying
    /// in the text's own frame.
    #[allow(clippy::too_many_arguments)]
    pub fn text<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: &str,
        em: f64,
        bold: bool,
        color: Rgb,
        (x, y): (f64, f64),
        h: HAlign,
        v: VAlign,
        rotated: bool,
    ) -> Res {
        if text.is_empty() || !x.is_finite() || !y.is_finite() || (em.is_nan() || em <= 0.0) {
            return Ok(());
        }
        // Baseline offset from the alignment point, along the text's "down".
        let baseline = match v {
            VAlign::Top => CAP_HEIGHT * em,
            VAlign::Center => 0.5 * CAP_HEIGHT * em,
            VAlign::Bottom => -DESCENT * em,
        };
        if self.svg {
            return self.svg_text(area, text, em, bold, color, (x, y), h, baseline, rotated);
        }
        // Bitmap: rasterise the glyphs here, at sub-pixel positions with
        // kerning and side bearings, and blend them in.
        let width = self.text_width(text, em, bold);
        let x_off = match h {
            HAlign::Left => 0.0,
            HAlign::Center => -0.5 * width,
            HAlign::Right => -width,
        };
        let mut err = None;
        layout_glyphs(text, em, bold, |lx, ly, c| {
            if err.is_some() {
                return;
            }
            let (lx, ly) = (lx + x_off, ly + baseline);
            let (px, py) = if rotated {
                (x + ly, y - lx)
            } else {
                (x + lx, y + ly)
            };
            let c = c.clamp(0.0, 1.0) as f64;
            if c > 0.0 {
                if let Err(e) =
                    area.draw_pixel((px.floor() as i32, py.floor() as i32), &color.rgba(c))
                {
                    err = Some(draw_err(e));
                }
            }
        });
        match err {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn svg_text<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        text: &str,
        em: f64,
        bold: bool,
        color: Rgb,
        (x, y): (f64, f64),
        h: HAlign,
        baseline: f64,
        rotated: bool,
    ) -> Res {
        let hpos = match h {
            HAlign::Left => HPos::Left,
            HAlign::Center => HPos::Center,
            HAlign::Right => HPos::Right,
        };
        let shift = baseline - self.baseline_below_top_anchor() * em;
        let font = self.font(em, bold);
        let (px, py, font) = if rotated {
            (x + shift, y, font.transform(FontTransform::Rotate270))
        } else {
            (x, y + shift, font)
        };
        let style = font.color(&color.rgba(1.0)).pos(Pos::new(hpos, VPos::Top));
        area.draw_text(text, &style, (px.round() as i32, py.round() as i32))
            .map_err(draw_err)
    }
}

/// Lays out `text` on a baseline at y = 0 starting at x = 0, calling `pixel`
/// with every covered pixel centre's offset and its coverage; returns the
/// advance width.
fn layout_glyphs(text: &str, em: f64, bold: bool, mut pixel: impl FnMut(f64, f64, f32)) -> f64 {
    use ab_glyph::{Font, ScaleFont};
    let face = crate::font::face(bold);
    let scaled = face.as_scaled((em * BITMAP_SIZE_PER_EM) as f32);
    let mut pen = 0.0f32;
    let mut prev = None;
    for ch in text.chars() {
        let id = face.glyph_id(ch);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scaled.scale(), ab_glyph::point(pen, 0.0));
        if let Some(outline) = face.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, c| {
                pixel(
                    (b.min.x + gx as f32) as f64 + 0.5,
                    (b.min.y + gy as f32) as f64 + 0.5,
                    c,
                )
            });
        }
        pen += scaled.h_advance(id);
        prev = Some(id);
    }
    pen as f64
}

fn shape(color: Rgb, alpha: f64, width: f64, filled: bool) -> ShapeStyle {
    ShapeStyle {
        color: color.rgba(alpha),
        filled,
        stroke_width: width.round().max(1.0) as u32,
    }
}

/// A float rectangle used for clipping.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClipRect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl ClipRect {
    pub fn from_pixels(r: PixelRect, slack: f64) -> ClipRect {
        ClipRect {
            x0: r.x0 as f64 - slack,
            y0: r.y0 as f64 - slack,
            x1: r.x1 as f64 + slack,
            y1: r.y1 as f64 + slack,
        }
    }

    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

/// Liang–Barsky: the part of segment `a-b` inside `r`, if any.
fn clip_segment(a: (f64, f64), b: (f64, f64), r: &ClipRect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t1 {
                    return None;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return None;
                }
                t1 = t1.min(t);
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Turns a sequence of pixel points (non-finite ones break the line) into
/// visible polylines: clipped to `clip` and thinned so that consecutive
/// points are at least `min_step` pixels apart (the last point of each run
/// is kept). A run that is a single visible point becomes a one-point
/// polyline.
pub(crate) fn polylines(
    pts: impl IntoIterator<Item = (f64, f64)>,
    clip: &ClipRect,
    min_step: f64,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let mut pending_last: Option<(f64, f64)> = None;
    let flush = |cur: &mut Vec<(f64, f64)>,
                 pending: &mut Option<(f64, f64)>,
                 out: &mut Vec<Vec<(f64, f64)>>| {
        if let Some(p) = pending.take() {
            cur.push(p);
        }
        if !cur.is_empty() {
            out.push(std::mem::take(cur));
        }
    };
    let push =
        |cur: &mut Vec<(f64, f64)>, pending: &mut Option<(f64, f64)>, p: (f64, f64)| match cur
            .last()
        {
            Some(&l) if (p.0 - l.0).hypot(p.1 - l.1) < min_step => *pending = Some(p),
            _ => {
                cur.push(p);
                *pending = None;
            }
        };
    for p in pts {
        let finite = p.0.is_finite() && p.1.is_finite();
        if !finite {
            flush(&mut cur, &mut pending_last, &mut out);
            prev = None;
            continue;
        }
        match prev {
            None => {
                if clip.contains(p) {
                    push(&mut cur, &mut pending_last, p);
                }
            }
            Some(a) => match clip_segment(a, p, clip) {
                None => flush(&mut cur, &mut pending_last, &mut out),
                Some((s, e)) => {
                    let entered = !clip.contains(a);
                    if entered {
                        flush(&mut cur, &mut pending_last, &mut out);
                        cur.push(s);
                    } else if cur.is_empty() {
                        cur.push(s);
                    }
                    push(&mut cur, &mut pending_last, e);
                    if !clip.contains(p) {
                        flush(&mut cur, &mut pending_last, &mut out);
                    }
                }
            },
        }
        prev = Some(p);
    }
    flush(&mut cur, &mut pending_last, &mut out);
    out
}

fn to_i(p: &[(f64, f64)]) -> Vec<(i32, i32)> {
    let mut v: Vec<(i32, i32)> = Vec::with_capacity(p.len());
    for &(x, y) in p {
        let q = (x.round() as i32, y.round() as i32);
        if v.last() != Some(&q) {
            v.push(q);
        }
    }
    v
}

/// Splits a polyline into dashes of length `on` separated by gaps `off`.
fn dash_split(line: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if line.len() < 2 || on <= 0.0 {
        return out;
    }
    let mut cur: Vec<(f64, f64)> = vec![line[0]];
    let mut drawing = true;
    let mut left = on;
    for w in line.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut seg = (b.0 - a.0).hypot(b.1 - a.1);
        while seg > 0.0 {
            if seg < left {
                left -= seg;
                if drawing {
                    cur.push(b);
                }
                break;
            }
            let t = left / seg;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if drawing {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
                left = off;
            } else {
                cur = vec![p];
                left = on;
            }
            drawing = !drawing;
            seg -= (p.0 - a.0).hypot(p.1 - a.1);
            a = p;
        }
    }
    if drawing && cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Strokes one solid polyline. Thick bitmap lines are split at sharp turns
/// (plotters fills a thick path as one polygon, which folds over itself at
/// hairpins) and the pieces joined with round dots.
fn solid<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    pts: Vec<(i32, i32)>,
    color: Rgb,
    alpha: f64,
    width: f64,
) -> Res {
    let style = shape(color, alpha, width, false);
    if ctx.svg || style.stroke_width <= 1 || pts.len() <= 2 {
        return area.draw(&PathElement::new(pts, style)).map_err(draw_err);
    }
    let dir = |a: (i32, i32), b: (i32, i32)| ((b.1 - a.1) as f64).atan2((b.0 - a.0) as f64);
    let wrap = |mut d: f64| {
        while d > std::f64::consts::PI {
            d -= std::f64::consts::TAU;
        }
        while d < -std::f64::consts::PI {
            d += std::f64::consts::TAU;
        }
        d
    };
    let join_r = (0.5 * style.stroke_width as f64).round() as i32;
    let mut start = 0usize;
    let mut total = 0.0f64;
    for i in 1..pts.len() - 1 {
        let turn = wrap(dir(pts[i], pts[i + 1]) - dir(pts[i - 1], pts[i]));
        total += turn;
        if turn.abs() > 1.0 || total.abs() > 2.5 {
            area.draw(&PathElement::new(pts[start..=i].to_vec(), style))
                .map_err(draw_err)?;
            if join_r >= 1 {
                area.draw(&plotters::element::Circle::new(
                    pts[i],
                    join_r,
                    shape(color, alpha, 1.0, true),
                ))
                .map_err(draw_err)?;
            }
            start = i;
            total = 0.0;
        }
    }
    area.draw(&PathElement::new(pts[start..].to_vec(), style))
        .map_err(draw_err)
}

/// Strokes visible polylines (canvas pixels) with a dash pattern. A
/// one-point polyline is drawn as a dot so that single samples show.
pub(crate) fn stroke<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    lines: &[Vec<(f64, f64)>],
    color: Rgb,
    alpha: f64,
    width: f64,
    dash: Dash,
) -> Res {
    if width <= 0.0 || alpha <= 0.0 {
        return Ok(());
    }
    let (on, off) = match dash {
        Dash::Solid => (0.0, 0.0),
        Dash::Dashed => (
            (width * 3.5).max(5.0 * ctx.ss),
            (width * 2.2).max(3.5 * ctx.ss),
        ),
        Dash::Dotted => (width.max(1.0), (width * 1.8).max(2.5 * ctx.ss)),
    };
    for line in lines {
        if line.len() == 1 {
            let r = (width * 0.9).max(1.0);
            let p = (line[0].0.round() as i32, line[0].1.round() as i32);
            area.draw(&plotters::element::Circle::new(
                p,
                r.round() as i32,
                shape(color, alpha, 1.0, true),
            ))
            .map_err(draw_err)?;
            continue;
        }
        match dash {
            Dash::Solid => solid(ctx, area, to_i(line), color, alpha, width)?,
            _ => {
                for d in dash_split(line, on, off) {
                    let pts = to_i(&d);
                    if pts.len() >= 2 {
                        solid(ctx, area, pts, color, alpha, width)?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Draws one marker of half-width `size` (canvas pixels) at `(x, y)`.
pub(crate) fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    kind: MarkerShape,
    (x, y): (f64, f64),
    size: f64,
    color: Rgb,
    alpha: f64,
) -> Res {
    if !x.is_finite() || !y.is_finite() || size <= 0.0 {
        return Ok(());
    }
    let fill = shape(color, alpha, 1.0, true);
    let edge = shape(Rgb::WHITE, alpha, (size * 0.3).max(1.0), false);
    let p = |dx: f64, dy: f64| ((x + dx).round() as i32, (y + dy).round() as i32);
    let s = size;
    match kind {
        MarkerShape::Circle => {
            let c = p(0.0, 0.0);
            area.draw(&plotters::element::Circle::new(c, s.round() as i32, fill))
                .map_err(draw_err)?;
            area.draw(&plotters::element::Circle::new(
                c,
                s.round() as i32,
                shape(Rgb::WHITE, alpha, (s * 0.25).max(1.0), false),
            ))
            .map_err(draw_err)?;
        }
        MarkerShape::Square => {
            let k = s * 0.9;
            area.draw(&Rectangle::new([p(-k, -k), p(k, k)], fill))
                .map_err(draw_err)?;
        }
        MarkerShape::Triangle => {
            let pts = vec![p(0.0, -s * 1.15), p(s, s * 0.75), p(-s, s * 0.75)];
            area.draw(&Polygon::new(pts.clone(), fill))
                .map_err(draw_err)?;
            let mut closed = pts;
            closed.push(closed[0]);
            area.draw(&PathElement::new(closed, edge))
                .map_err(draw_err)?;
        }
        MarkerShape::Diamond => {
            let k = s * 1.2;
            let pts = vec![p(0.0, -k), p(k, 0.0), p(0.0, k), p(-k, 0.0)];
            area.draw(&Polygon::new(pts, fill)).map_err(draw_err)?;
        }
        MarkerShape::Cross => {
            let st = shape(color, alpha, (s * 0.45).max(1.0), false);
            area.draw(&PathElement::new(vec![p(-s, -s), p(s, s)], st))
                .map_err(draw_err)?;
            area.draw(&PathElement::new(vec![p(-s, s), p(s, -s)], st))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// A filled rectangle, with an optional edge colour.
pub(crate) fn fill_rect<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x0, y0): (f64, f64),
    (x1, y1): (f64, f64),
    color: Rgb,
    alpha: f64,
    edge: Option<(Rgb, f64)>,
) -> Res {
    let a = (x0.min(x1).round() as i32, y0.min(y1).round() as i32);
    let b = (x0.max(x1).round() as i32, y0.max(y1).round() as i32);
    area.draw(&Rectangle::new([a, b], shape(color, alpha, 1.0, true)))
        .map_err(draw_err)?;
    if let Some((c, w)) = edge {
        area.draw(&Rectangle::new([a, b], shape(c, 1.0, w, false)))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// A filled arrow head at `tip`, pointing along `dir` (canvas pixels).
pub(crate) fn arrow_head<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    tip: (f64, f64),
    dir: (f64, f64),
    len: f64,
    color: Rgb,
    alpha: f64,
) -> Res {
    let n = dir.0.hypot(dir.1);
    if n.is_nan() || n <= 0.0 || !tip.0.is_finite() || !tip.1.is_finite() {
        return Ok(());
    }
    let (ux, uy) = (dir.0 / n, dir.1 / n);
    let (px, py) = (-uy, ux);
    let base = (tip.0 - ux * len, tip.1 - uy * len);
    let half = len * 0.4;
    let pts = [
        tip,
        (base.0 + px * half, base.1 + py * half),
        (base.0 - px * half, base.1 - py * half),
    ];
    area.draw(&Polygon::new(
        pts.iter()
            .map(|&(x, y)| (x.round() as i32, y.round() as i32))
            .collect::<Vec<_>>(),
        shape(color, alpha, 1.0, true),
    ))
    .map_err(draw_err)
}

/// One row of a legend.
#[derive(Clone, Debug)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: Rgb,
    pub alpha: f64,
    /// Line width in canvas pixels.
    pub width: f64,
    pub dash: Dash,
    pub marker: Option<MarkerShape>,
    /// Draw a filled square instead of a line sample.
    pub patch: bool,
}

/// Size of a legend box in canvas pixels: (width, height, row height, sample length).
fn legend_size(ctx: &Ctx, entries: &[LegendEntry], em: f64) -> (f64, f64, f64, f64) {
    let sample = 2.2 * em;
    let row = 1.35 * em;
    let pad = 0.5 * em;
    let w = entries
        .iter()
        .map(|e| ctx.text_width(&e.label, em, false))
        .fold(0.0f64, f64::max);
    (
        pad + sample + 0.5 * em + w + pad,
        pad * 0.6 + row * entries.len() as f64 + pad * 0.6,
        row,
        sample,
    )
}

/// Chooses the legend position for `plot` and draws it. `occupied` are
/// pixels covered by data; `Auto` takes the corner covering fewest.
pub(crate) fn legend<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    plot: PixelRect,
    entries: &[LegendEntry],
    pos: LegendPos,
    occupied: &[(f64, f64)],
    em: f64,
) -> Res {
    if entries.is_empty() || pos == LegendPos::Hidden {
        return Ok(());
    }
    // Shrink the font if the box would not fit the plot.
    let mut em = em;
    let (mut w, mut h, mut row, mut sample) = legend_size(ctx, entries, em);
    for _ in 0..4 {
        if w <= plot.width() as f64 * 0.9 && h <= plot.height() as f64 * 0.9 {
            break;
        }
        em *= 0.85;
        (w, h, row, sample) = legend_size(ctx, entries, em);
    }
    let inset = 0.45 * em;
    let corner = |p: LegendPos| -> (f64, f64) {
        let (l, r) = (plot.x0 as f64 + inset, plot.x1 as f64 - inset - w);
        let (t, b) = (plot.y0 as f64 + inset, plot.y1 as f64 - inset - h);
        match p {
            LegendPos::UpperLeft => (l, t),
            LegendPos::LowerRight => (r, b),
            LegendPos::LowerLeft => (l, b),
            _ => (r, t),
        }
    };
    let order = [
        LegendPos::UpperRight,
        LegendPos::UpperLeft,
        LegendPos::LowerRight,
        LegendPos::LowerLeft,
    ];
    let chosen = if pos == LegendPos::Auto {
        let mut best = (usize::MAX, LegendPos::UpperRight);
        for p in order {
            let (x, y) = corner(p);
            let m = 0.3 * em;
            let n = occupied
                .iter()
                .filter(|q| q.0 >= x - m && q.0 <= x + w + m && q.1 >= y - m && q.1 <= y + h + m)
                .count();
            if n < best.0 {
                best = (n, p);
            }
        }
        best.1
    } else {
        pos
    };
    let (x, y) = corner(chosen);
    fill_rect(
        area,
        (x, y),
        (x + w, y + h),
        Rgb::WHITE,
        0.85,
        Some((Rgb(160, 160, 160), ctx.lw(1.0))),
    )?;
    let pad = 0.5 * em;
    for (i, e) in entries.iter().enumerate() {
        let cy = y + pad * 0.6 + row * (i as f64 + 0.5);
        let sx0 = x + pad;
        let sx1 = sx0 + sample;
        if e.patch {
            let k = 0.4 * em;
            let mx = 0.5 * (sx0 + sx1);
            fill_rect(
                area,
                (mx - 1.6 * k, cy - k),
                (mx + 1.6 * k, cy + k),
                e.color,
                e.alpha,
                None,
            )?;
        } else {
            stroke(
                ctx,
                area,
                &[vec![(sx0, cy), (sx1, cy)]],
                e.color,
                e.alpha,
                e.width,
                e.dash,
            )?;
            if let Some(m) = e.marker {
                marker(area, m, (0.5 * (sx0 + sx1), cy), 0.3 * em, e.color, e.alpha)?;
            }
        }
        ctx.text(
            area,
            &e.label,
            em,
            false,
            Rgb(30, 30, 30),
            (sx1 + 0.5 * em, cy),
            HAlign::Left,
            VAlign::Center,
            false,
        )?;
    }
    Ok(())
}

/// Samples points along polylines every `step` pixels (for legend placement).
pub(crate) fn sample_lines(lines: &[Vec<(f64, f64)>], step: f64, out: &mut Vec<(f64, f64)>) {
    for l in lines {
        if let Some(&p) = l.first() {
            out.push(p);
        }
        for w in l.windows(2) {
            let (a, b) = (w[0], w[1]);
            let d = (b.0 - a.0).hypot(b.1 - a.1);
            let n = (d / step).ceil().min(10_000.0) as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                out.push((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> ClipRect {
        ClipRect {
            x0: 0.0,
            y0: 0.0,
            x1: 10.0,
            y1: 10.0,
        }
    }

    #[test]
    fn nonfinite_points_break_lines() {
        let pts = vec![
            (1.0, 1.0),
            (2.0, 2.0),
            (f64::INFINITY, 3.0),
            (4.0, 4.0),
            (5.0, 5.0),
        ];
        let l = polylines(pts, &rect(), 0.0);
        assert_eq!(l.len(), 2);
        assert_eq!(l[0], vec![(1.0, 1.0), (2.0, 2.0)]);
    }

    #[test]
    fn clipping_keeps_inside_part() {
        let l = polylines(vec![(-10.0, 5.0), (20.0, 5.0)], &rect(), 0.0);
        assert_eq!(l, vec![vec![(0.0, 5.0), (10.0, 5.0)]]);
        let l = polylines(vec![(-10.0, -5.0), (-20.0, 5.0)], &rect(), 0.0);
        assert!(l.is_empty());
        // leaves and comes back: two pieces
        let l = polylines(vec![(5.0, 5.0), (15.0, 5.0), (5.0, 6.0)], &rect(), 0.0);
        assert_eq!(l.len(), 2);
    }

    #[test]
    fn decimation_keeps_ends() {
        let pts: Vec<_> = (0..=1000).map(|i| (i as f64 * 0.01, 1.0)).collect();
        let l = polylines(pts, &rect(), 1.0);
        assert_eq!(l.len(), 1);
        assert!(l[0].len() <= 12);
        assert_eq!(*l[0].last().unwrap(), (10.0, 1.0));
        assert_eq!(l[0][0], (0.0, 1.0));
    }

    #[test]
    fn dashes_alternate_along_the_path() {
        let d = dash_split(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)], 3.0, 2.0);
        // 20 px of path: dashes at [0,3], [5,8], [10,13], [15,18].
        assert_eq!(d.len(), 4);
        assert_eq!(d[0], vec![(0.0, 0.0), (3.0, 0.0)]);
        // The third dash turns the corner.
        assert_eq!(d[2], vec![(10.0, 0.0), (10.0, 3.0)]);
        assert!(dash_split(&[(0.0, 0.0)], 3.0, 2.0).is_empty());
        assert!(dash_split(&[(0.0, 0.0), (1.0, 0.0)], 0.0, 2.0).is_empty());
    }

    #[test]
    fn single_point_survives() {
        let l = polylines(vec![(3.0, 3.0)], &rect(), 1.0);
        assert_eq!(l, vec![vec![(3.0, 3.0)]]);
    }
}
