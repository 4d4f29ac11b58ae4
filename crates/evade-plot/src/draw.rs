//! What every panel kind shares: the rendering context (supersampling and
//! font sizes), tick-label formatting, line splitting and clipping, and the
//! choice of the legend corner. Everything else is plotters' chart layer.

use crate::error::{draw_err, PlotError};
use crate::font::{ensure_fonts, FONT_FAMILY};
use crate::panel::LegendPos;
use crate::style::{Dash, Rgb, Style};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontDesc, FontFamily, FontStyle, IntoTextStyle, TextStyle};
use plotters_backend::BackendCoord;

pub(crate) type Res = Result<(), PlotError>;

pub(crate) const TEXT: Rgb = Rgb(20, 20, 20);
pub(crate) const AXIS: Rgb = Rgb(40, 40, 40);
pub(crate) const GRID: Rgb = Rgb(225, 225, 225);

/// How output pixels map to canvas pixels, and the user's text scale.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx {
    /// Canvas pixels per output pixel (supersampling).
    pub ss: f64,
    /// Scale of all text and line widths.
    pub font_scale: f64,
}

impl Ctx {
    /// A length in output pixels (scaled by the font scale), in canvas pixels.
    pub fn px(&self, w: f64) -> f64 {
        if w.is_finite() {
            w * self.ss * self.font_scale
        } else {
            0.0
        }
    }

    /// The embedded font at `size` canvas pixels.
    pub fn font(&self, size: f64, bold: bool) -> FontDesc<'static> {
        ensure_fonts();
        let style = if bold {
            FontStyle::Bold
        } else {
            FontStyle::Normal
        };
        FontDesc::new(FontFamily::Name(FONT_FAMILY), size.max(1.0), style)
    }

    /// The regular font at `size` canvas pixels in the text colour.
    pub fn text(&self, size: f64) -> TextStyle<'static> {
        self.font(size, false).color(&TEXT.rgba(1.0))
    }

    /// A stroke of `style` (width in output pixels) in colour `color`.
    pub fn stroke(&self, style: &Style, color: Rgb) -> ShapeStyle {
        ShapeStyle {
            color: color.rgba(style.resolved_alpha()),
            filled: false,
            stroke_width: self.px(style.width).round().max(1.0) as u32,
        }
    }
}

/// Font sizes (canvas pixels) of one panel, from its size.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Metrics {
    pub tick: f64,
    pub label: f64,
    pub title: f64,
    pub legend: f64,
}

impl Metrics {
    pub fn for_panel(ctx: &Ctx, (w, h): (u32, u32)) -> Metrics {
        let out = (w.min(h) as f64 / ctx.ss).max(1.0);
        let base = (out / 28.0).clamp(11.0, 19.0) * ctx.font_scale * ctx.ss;
        Metrics {
            tick: base,
            label: base * 1.08,
            title: base * 1.2,
            legend: base * 0.95,
        }
    }
}

/// Width and height of `text` in canvas pixels.
pub(crate) fn text_size<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    text: &str,
    font: &FontDesc,
) -> (f64, f64) {
    if text.is_empty() {
        return (0.0, 0.0);
    }
    area.estimate_text_size(text, &font.clone().into_text_style(area))
        .map(|(w, h)| (w as f64, h as f64))
        .unwrap_or((
            font.get_size() * 0.6 * text.chars().count() as f64,
            font.get_size(),
        ))
}

/// The width of the widest of `texts` in canvas pixels (0 for none).
pub(crate) fn widest<DB: DrawingBackend, CT: CoordTranslate, S: AsRef<str>>(
    area: &DrawingArea<DB, CT>,
    font: &FontDesc,
    texts: impl IntoIterator<Item = S>,
) -> f64 {
    let widths = texts
        .into_iter()
        .map(|t| text_size(area, t.as_ref(), font).0);
    widths.fold(0.0, f64::max)
}

/// The largest size up to `size` at which `text` fits `width` (down to half).
pub(crate) fn fit_font<DB: DrawingBackend, CT: CoordTranslate>(
    ctx: &Ctx,
    area: &DrawingArea<DB, CT>,
    text: &str,
    size: f64,
    bold: bool,
    width: f64,
) -> FontDesc<'static> {
    let mut s = size;
    while s > 0.5 * size && text_size(area, text, &ctx.font(s, bold)).0 > width {
        s *= 0.93;
    }
    ctx.font(s, bold)
}

/// Writes a real minus sign and never "−0".
pub(crate) fn minus(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// A value in scientific notation with `sig` significant digits ("1.5e12").
fn sci(v: f64, sig: usize) -> String {
    let s = format!("{:.*e}", sig.saturating_sub(1), v);
    minus(s.replace(".0e", "e"))
}

/// The tick-label formatter for the `n` key points plotters puts on
/// `lo..hi`: the decimals of their spacing, scientific when large or tiny.
pub(crate) fn tick_format(lo: f64, hi: f64, n: usize) -> impl Fn(&f64) -> String {
    let keys = RangedCoordf64::from(lo..hi).key_points(n.max(2));
    let step = keys
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let max = keys.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scientific = max >= 1e5 || (max > 0.0 && max < 1e-3);
    let decimals = if step.is_finite() && step > 0.0 {
        let d = -step.log10().floor();
        let extra = ((step / 10f64.powf(-d)) - 2.5).abs() < 1e-6;
        (d + extra as u8 as f64).clamp(0.0, 12.0) as usize
    } else {
        0
    };
    move |v: &f64| {
        if *v == 0.0 || (step.is_finite() && v.abs() < 1e-9 * step) {
            "0".into()
        } else if scientific {
            sci(*v, 2)
        } else {
            minus(format!("{:.*}", decimals, v))
        }
    }
}

/// A tick label of a logarithmic axis ("10", "1e6").
pub(crate) fn log_tick(v: &f64) -> String {
    if *v >= 1e4 || *v < 1e-2 {
        sci(*v, 1)
    } else {
        minus(format!("{}", (v * 1e6).round() / 1e6))
    }
}

/// A value with `sig` significant digits, compactly; values within
/// `zero` of 0 are written "0".
pub(crate) fn format_sig(v: f64, sig: usize, zero: f64) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v.is_infinite() {
        return if v > 0.0 {
            "\u{221e}"
        } else {
            "\u{2212}\u{221e}"
        }
        .into();
    }
    if v.abs() <= zero || v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return sci(v, sig);
    }
    let decimals = (sig.max(1) as i32 - 1 - mag).max(0) as usize;
    let s = format!("{:.*}", decimals, v);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    minus(s)
}

/// A running min/max over finite values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Extent {
    pub lo: f64,
    pub hi: f64,
}

impl Extent {
    pub fn new() -> Extent {
        Extent {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }

    /// The extent of `values`.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Extent {
        let mut e = Extent::new();
        values.into_iter().for_each(|v| e.add(v));
        e
    }

    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.lo > self.hi
    }

    /// The range padded by `frac` of its span; an empty or flat extent
    /// becomes a visible window around its value.
    pub fn padded(&self, frac: f64) -> (f64, f64) {
        if self.is_empty() {
            return (0.0, 1.0);
        }
        let span = self.hi - self.lo;
        range(self.lo - span * frac, self.hi + span * frac)
    }
}

/// Orders a range and makes it finite and non-empty.
pub(crate) fn range(a: f64, b: f64) -> (f64, f64) {
    let (mut lo, mut hi) = if a <= b { (a, b) } else { (b, a) };
    if !(lo.is_finite() && hi.is_finite()) {
        let e = Extent::of([lo, hi]);
        if e.is_empty() {
            return (0.0, 1.0);
        }
        (lo, hi) = (e.lo.max(f64::MIN / 4.0), e.hi.min(f64::MAX / 4.0));
    }
    if hi - lo <= hi.abs().max(lo.abs()) * 1e-12 {
        let mid = 0.5 * (lo + hi);
        let half = if mid == 0.0 { 1.0 } else { mid.abs() * 0.1 };
        return (mid - half, mid + half);
    }
    (lo.max(f64::MIN / 4.0), hi.min(f64::MAX / 4.0))
}

/// Liang–Barsky: the part of segment `a`–`b` inside the box, if any.
fn clip(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Whether a circle or sphere of radius `r` is drawn: `r` finite and positive.
pub(crate) fn drawn_radius(r: f64) -> bool {
    r.is_finite() && r > 0.0
}

/// Whether `p` lies in the box `xr` × `yr` (its edges included).
pub(crate) fn inside((xr, yr): ((f64, f64), (f64, f64)), p: &(f64, f64)) -> bool {
    p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1
}

/// Turns a series into the polylines to draw: non-finite points break the
/// line and everything is clipped to the box `xr` × `yr` (plotters does not
/// clip). A lone visible point is a one-point run.
pub(crate) fn runs(points: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut flush = |cur: &mut Vec<(f64, f64)>| {
        if !cur.is_empty() {
            out.push(std::mem::take(cur));
        }
    };
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            flush(&mut cur);
            prev = None;
            continue;
        }
        match prev.map(|a| (a, clip(a, p, xr, yr))) {
            None if inside((xr, yr), &p) => cur.push(p),
            None => {}
            Some((_, None)) => flush(&mut cur),
            Some((a, Some((s, e)))) => {
                if !inside((xr, yr), &a) || cur.is_empty() {
                    flush(&mut cur);
                    cur.push(s);
                }
                cur.push(e);
                if !inside((xr, yr), &p) {
                    flush(&mut cur);
                }
            }
        }
        prev = Some(p);
    }
    flush(&mut cur);
    out
}

/// Dash and gap lengths (canvas pixels) of a dash pattern; a solid line is
/// one dash longer than any canvas (so every stroke is one element type).
pub(crate) fn dash_pattern(ctx: &Ctx, dash: Dash, width: u32) -> (u32, u32) {
    let w = width as f64;
    let (on, off) = match dash {
        Dash::Solid => return (1 << 20, 0),
        Dash::Dashed => ((3.5 * w).max(ctx.px(6.0)), (2.2 * w).max(ctx.px(4.0))),
        Dash::Dotted => (w.max(ctx.px(1.5)), (1.8 * w).max(ctx.px(3.0))),
    };
    (on.round() as u32, off.round() as u32)
}

/// A polyline (in any chart's coordinates, or pixel offsets from an
/// anchor) stroked with `shape` in the dash pattern `dash`.
pub(crate) fn dashed<P: Clone>(
    ctx: &Ctx,
    points: Vec<P>,
    shape: ShapeStyle,
    dash: Dash,
) -> DashedPathElement<std::vec::IntoIter<P>, u32> {
    let (on, off) = dash_pattern(ctx, dash, shape.stroke_width);
    DashedPathElement::new(points, on, off, shape)
}

/// The legend sample of a line: a short stroke in its style.
pub(crate) fn line_sample(
    ctx: &Ctx,
    style: ShapeStyle,
    dash: Dash,
) -> impl Fn(BackendCoord) -> DashedPathElement<std::vec::IntoIter<BackendCoord>, u32> {
    let (len, ctx) = (ctx.px(24.0) as i32, *ctx);
    move |(x, y)| dashed(&ctx, vec![(x, y), (x + len, y)], style, dash)
}

/// Strokes the polylines `pieces` (in `chart`'s coordinates, 2D or 3D) in
/// `style` and `color`, thinned to about a canvas pixel (plotters draws
/// every point given, and thick sub-pixel segments look beaded); a piece of
/// one point is a dot. The first piece carries the legend entry `label`
/// (a labelled series without points is an entry only). Returns the canvas
/// pixels kept, for the legend's corner; nothing for a non-positive width
/// or a transparent style.
pub(crate) fn stroke<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    ctx: &Ctx,
    chart: &mut ChartContext<'a, DB, CT>,
    mut pieces: Vec<Vec<CT::From>>,
    style: &Style,
    color: Rgb,
    label: &str,
) -> Result<Vec<(i32, i32)>, PlotError>
where
    CT::From: Clone + 'a,
{
    let mut kept = Vec::new();
    if !style.visible() {
        return Ok(kept);
    }
    let shape = ctx.stroke(style, color);
    for p in &mut pieces {
        let (n, mut k, mut last) = (p.len(), 0, None::<(i32, i32)>);
        p.retain(|q| {
            k += 1;
            let b = chart.plotting_area().map_coordinate(q);
            let keep = k == n || last.is_none_or(|l| (l.0 - b.0).abs() + (l.1 - b.1).abs() >= 2);
            if keep {
                last = Some(b);
                kept.push(b);
            }
            keep
        });
    }
    if !label.is_empty() && pieces.is_empty() {
        pieces.push(Vec::new());
    }
    for (i, p) in pieces.into_iter().enumerate() {
        let anno = if let [one] = p.as_slice() {
            let dot = Circle::new((0, 0), (shape.stroke_width as i32).max(2), shape.filled());
            chart.draw_series(std::iter::once(EmptyElement::at(one.clone()) + dot))
        } else {
            chart.draw_series(std::iter::once(dashed(ctx, p, shape, style.dash)))
        }
        .map_err(draw_err)?;
        if i == 0 && !label.is_empty() {
            anno.label(label)
                .legend(line_sample(ctx, shape, style.dash));
        }
    }
    Ok(kept)
}

/// The legend sample of a filled patch.
pub(crate) fn patch_sample(
    ctx: &Ctx,
    color: Rgb,
) -> impl Fn(BackendCoord) -> Rectangle<BackendCoord> {
    let (w, h) = (ctx.px(22.0) as i32, ctx.px(6.0) as i32);
    move |(x, y)| Rectangle::new([(x, y - h), (x + w, y + h)], color.rgba(1.0).filled())
}

/// The plotters position of a legend: `pos` itself, or for `Auto` the
/// inside corner whose box (`size`, canvas pixels) covers the fewest of
/// the `occupied` pixels, ties going upper right, upper left, lower right,
/// lower left.
pub(crate) fn legend_corner(
    pos: LegendPos,
    plot: (std::ops::Range<i32>, std::ops::Range<i32>),
    size: (f64, f64),
    occupied: &[(i32, i32)],
) -> SeriesLabelPosition {
    let corners = [
        (LegendPos::UpperRight, SeriesLabelPosition::UpperRight),
        (LegendPos::UpperLeft, SeriesLabelPosition::UpperLeft),
        (LegendPos::LowerRight, SeriesLabelPosition::LowerRight),
        (LegendPos::LowerLeft, SeriesLabelPosition::LowerLeft),
    ];
    if let Some((_, p)) = corners.iter().find(|(l, _)| *l == pos) {
        return p.clone();
    }
    let (xs, ys) = plot;
    let (w, h) = (size.0 as i32 + 10, size.1 as i32 + 10);
    // Corner `i` of `corners` is on the right for even `i`, at the bottom
    // from 2 on; the first of equally covered ones wins.
    let count = |i: usize| {
        let x0 = if i % 2 == 0 { xs.end - w } else { xs.start };
        let y0 = if i >= 2 { ys.end - h } else { ys.start };
        occupied
            .iter()
            .filter(|p| p.0 >= x0 && p.0 <= x0 + w && p.1 >= y0 && p.1 <= y0 + h)
            .count()
    };
    let best = (0..4).min_by_key(|&i| count(i)).unwrap_or(0);
    corners[best].1.clone()
}

/// Draws the legend of `chart` (if it has entries) at `pos`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    ctx: &Ctx,
    chart: &mut ChartContext<'a, DB, CT>,
    m: &Metrics,
    pos: SeriesLabelPosition,
) -> Res {
    chart
        .configure_series_labels()
        .position(pos)
        .margin(ctx.px(6.0) as u32)
        .legend_area_size(ctx.px(30.0) as u32)
        .label_font(ctx.text(m.legend))
        .background_style(WHITE.mix(0.88))
        .border_style(Rgb(160, 160, 160).rgba(1.0))
        .draw()
        .map_err(draw_err)
}

/// The legend box size (canvas pixels) for `labels`, as plotters lays it out.
pub(crate) fn legend_size<DB: DrawingBackend, CT: CoordTranslate, S: AsRef<str>>(
    ctx: &Ctx,
    area: &DrawingArea<DB, CT>,
    m: &Metrics,
    labels: &[S],
) -> (f64, f64) {
    let w = widest(area, &ctx.font(m.legend, false), labels);
    (
        w + ctx.px(30.0) + 2.0 * ctx.px(6.0),
        labels.len() as f64 * 1.25 * m.legend + 2.0 * ctx.px(6.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonfinite_points_break_lines_and_clipping_keeps_the_inside() {
        let b = ((0.0, 10.0), (0.0, 10.0));
        let pts = [
            (1.0, 1.0),
            (2.0, 2.0),
            (f64::INFINITY, 3.0),
            (4.0, 4.0),
            (5.0, 5.0),
        ];
        let r = runs(&pts, b.0, b.1);
        assert_eq!(
            r,
            vec![vec![(1.0, 1.0), (2.0, 2.0)], vec![(4.0, 4.0), (5.0, 5.0)]]
        );
        let r = runs(&[(-10.0, 5.0), (20.0, 5.0)], b.0, b.1);
        assert_eq!(r, vec![vec![(0.0, 5.0), (10.0, 5.0)]]);
        assert!(runs(&[(-10.0, -5.0), (-20.0, 5.0)], b.0, b.1).is_empty());
        // Leaves and comes back: two pieces.
        assert_eq!(
            runs(&[(5.0, 5.0), (15.0, 5.0), (5.0, 6.0)], b.0, b.1).len(),
            2
        );
        assert_eq!(runs(&[(3.0, 3.0)], b.0, b.1), vec![vec![(3.0, 3.0)]]);
    }

    #[test]
    fn numbers_are_written_plainly() {
        let f = tick_format(0.0, 1.0, 5);
        // plotters puts 0, 0.2, …, 1 here: one decimal, a real minus sign.
        assert_eq!(
            (f(&0.4), f(&-0.0), f(&-0.6)),
            ("0.4".into(), "0".into(), "\u{2212}0.6".into())
        );
        assert_eq!(tick_format(0.0, 5e12, 5)(&2e12), "2e12");
        assert_eq!(format_sig(1234.7, 3, 0.0), "1235");
        assert_eq!(format_sig(0.012345, 3, 0.0), "0.0123");
        assert_eq!(format_sig(7.38e-8, 3, 1e-6), "0");
        assert_eq!(format_sig(33.7402, 3, 0.0), "33.7");
        assert_eq!(format_sig(f64::INFINITY, 3, 0.0), "\u{221e}");
        assert_eq!(log_tick(&1e6), "1e6");
        assert_eq!(log_tick(&20.0), "20");
    }

    #[test]
    fn bad_ranges_are_repaired() {
        assert_eq!(range(3.0, 3.0), (2.7, 3.3));
        assert_eq!(range(f64::NAN, f64::NAN), (0.0, 1.0));
        assert_eq!(range(2.0, 1.0), (1.0, 2.0));
        assert_eq!(Extent::new().padded(0.1), (0.0, 1.0));
    }
}
