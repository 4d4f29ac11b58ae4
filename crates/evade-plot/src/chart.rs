//! The 2D panels on plotters' `ChartBuilder`: time series, equal-axes
//! geometry, grouped bars, and the text panel.

use crate::draw::{
    draw_legend, drawn_radius, fit_font, format_sig, inside, legend_corner, legend_size, log_tick,
    patch_sample, range, runs, stroke, text_size, tick_format, widest, Ctx, Extent, Metrics, Res,
    AXIS, GRID, TEXT,
};
use crate::error::draw_err;
use crate::panel::{
    Axis, BarChart, GeometryChart, Labels, LegendPos, Note, Series, TimeSeriesChart,
};
use crate::style::{palette, MarkerShape, Rgb, Style};
use plotters::coord::ranged1d::{AsRangedCoord, KeyPointHint, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The data-to-pixel mapping of a drawn 2D plot, in canvas pixels (the
/// figure scales it to output pixels).
pub(crate) type PlotArea = crate::Frame;

/// A tick-label formatter.
type Fmt<'a> = Box<dyn Fn(&f64) -> String + 'a>;

/// A chart on plain f64 axes.
pub(crate) type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// Everything a cartesian panel shares: its area under the title, fonts
/// and the tick-label formatters of its axes.
pub(crate) struct Axes<'a, DB: DrawingBackend> {
    pub ctx: Ctx,
    pub m: Metrics,
    pub area: DrawingArea<DB, Shift>,
    pub labels: &'a Labels,
    /// Category names along x instead of numbers (bar charts).
    pub names: Option<&'a [String]>,
    pub log_x: bool,
    pub log_y: bool,
}

/// Draws the panel title (shrunk to fit); returns the panel's font sizes
/// and the area under the title.
pub(crate) fn titled<DB: DrawingBackend>(
    ctx: &Ctx,
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<(Metrics, DrawingArea<DB, Shift>), crate::PlotError> {
    let m = Metrics::for_panel(ctx, area.dim_in_pixel());
    if title.is_empty() {
        return Ok((m, area.clone()));
    }
    let (w, _) = area.dim_in_pixel();
    let font = fit_font(ctx, area, title, m.title, true, 0.96 * w as f64);
    let area = area.margin((0.45 * m.title) as u32, 0, 0, 0);
    let under = area.titled(title, font.color(&TEXT.rgba(1.0)));
    Ok((m, under.map_err(draw_err)?))
}

impl<'a, DB: DrawingBackend> Axes<'a, DB> {
    /// Axes under the panel title.
    pub fn new(
        ctx: Ctx,
        area: &DrawingArea<DB, Shift>,
        labels: &'a Labels,
    ) -> Result<Self, crate::PlotError> {
        let (m, area) = titled(&ctx, area, &labels.title)?;
        Ok(Axes::on(ctx, m, area, labels))
    }

    /// Axes filling `area` (the title, if any, drawn already).
    pub fn on(ctx: Ctx, m: Metrics, area: DrawingArea<DB, Shift>, labels: &'a Labels) -> Self {
        Axes {
            ctx,
            m,
            area,
            labels,
            names: None,
            log_x: false,
            log_y: false,
        }
    }

    fn tick_font(&self) -> FontDesc<'static> {
        self.ctx.font(self.m.tick, false)
    }

    /// How many key points the axis of `len` pixels gets.
    fn y_count(&self, len: f64) -> usize {
        ((len / (3.0 * self.m.tick)).floor() as usize).clamp(2, 8)
    }

    /// Builds the chart with label areas that fit its tick labels (passes:
    /// the widths depend on the ticks, the ticks on the plot size). `make`
    /// turns ranges into plotters' axis specifications. With `equal`, the
    /// ranges are widened along one axis so that one data unit spans as
    /// many pixels in x as in y (the last pass keeps the label areas, so the
    /// scales are exactly equal).
    pub fn build<X, Y>(
        &self,
        make: impl Fn((f64, f64), (f64, f64)) -> (X, Y),
        (xr, yr): ((f64, f64), (f64, f64)),
        equal: bool,
    ) -> Result<Chart<'_, DB, X::CoordDescType, Y::CoordDescType>, crate::PlotError>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let font = self.tick_font();
        let tick_h = text_size(&self.area, "0", &font).1;
        let desc = if self.labels.x.is_empty() {
            0.0
        } else {
            1.3 * self.m.label
        };
        let bottom = self.m.tick * 0.6 + tick_h + desc + self.ctx.px(6.0);
        let (mut left, mut right) = (4.0 * self.m.tick, self.m.tick);
        let (mut x, mut y) = (xr, yr);
        let build = |x, y, left: f64, right: f64| {
            let (xs, ys) = make(x, y);
            ChartBuilder::on(&self.area)
                .margin_top(0.8 * self.m.tick)
                .margin_right(right)
                .margin_left(self.ctx.px(4.0))
                .x_label_area_size(bottom)
                .y_label_area_size(left)
                .build_cartesian_2d(xs, ys)
                .map_err(draw_err)
        };
        for pass in 0..4 {
            let chart = build(x, y, left, right)?;
            let (px, py) = chart.plotting_area().get_pixel_range();
            let (w, h) = (
                (px.end - px.start - 1).max(1) as f64,
                (py.end - py.start - 1).max(1) as f64,
            );
            if equal {
                let s = ((xr.1 - xr.0) / w).max((yr.1 - yr.0) / h);
                let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
                (x, y) = (
                    (cx - 0.5 * s * w, cx + 0.5 * s * w),
                    (cy - 0.5 * s * h, cy + 0.5 * s * h),
                );
            }
            if pass == 3 {
                return build(x, y, left, right);
            }
            let (need_left, need_right) = self.label_room(&chart, w, h);
            let settled = (need_left - left).abs() < 1.0 && (need_right - right).abs() < 1.0;
            (left, right) = (need_left, need_right);
            if settled {
                return if equal {
                    build(x, y, left, right)
                } else {
                    Ok(chart)
                };
            }
        }
        unreachable!("the last pass returns")
    }

    /// The left label area and right margin the tick labels need.
    fn label_room<X, Y>(&self, chart: &Chart<'_, DB, X, Y>, w: f64, h: f64) -> (f64, f64)
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let font = self.tick_font();
        let (xf, yf) = self.formatters(chart, w, h);
        let spec = chart.as_coord_spec();
        let ys = spec.y_spec().key_points(self.y_count(h));
        let xs = spec.x_spec().key_points(self.x_count(w));
        let yw = widest(&self.area, &font, ys.iter().map(&yf));
        let xw = widest(&self.area, &font, xs.iter().map(&xf));
        let desc = if self.labels.y.is_empty() {
            0.0
        } else {
            1.4 * self.m.label
        };
        (
            yw + 0.9 * self.m.tick + desc + self.ctx.px(2.0),
            (0.55 * xw).max(self.m.tick),
        )
    }

    fn x_count(&self, len: f64) -> usize {
        if let Some(n) = self.names {
            return n.len().max(1);
        }
        ((len / (5.0 * self.m.tick)).floor() as usize).clamp(2, 10)
    }

    /// Tick-label formatters for the axes of `chart`.
    fn formatters<X, Y>(&self, chart: &Chart<'_, DB, X, Y>, w: f64, h: f64) -> (Fmt<'a>, Fmt<'a>)
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let (xr, yr) = ranges(chart);
        let xf: Fmt<'a> = match self.names {
            Some(names) => Box::new(move |v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            }),
            None if self.log_x => Box::new(log_tick),
            None => Box::new(tick_format(xr.0, xr.1, self.x_count(w))),
        };
        let yf: Fmt<'a> = if self.log_y {
            Box::new(log_tick)
        } else {
            Box::new(tick_format(yr.0, yr.1, self.y_count(h)))
        };
        (xf, yf)
    }

    /// Draws the grid, the axes with their ticks and titles.
    pub fn mesh<X, Y>(&self, chart: &mut Chart<'_, DB, X, Y>) -> Res
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (w, h) = ((px.end - px.start) as f64, (py.end - py.start) as f64);
        let (xf, yf) = self.formatters(chart, w, h);
        let (nx, ny) = (self.x_count(w), self.y_count(h));
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(self.labels.x.as_str())
            .y_desc(self.labels.y.as_str())
            .label_style(self.ctx.text(self.m.tick))
            .axis_desc_style(self.ctx.text(self.m.label))
            .bold_line_style(GRID.rgba(1.0).stroke_width(self.ctx.px(1.0) as u32))
            .max_light_lines(0)
            .axis_style(AXIS.rgba(1.0).stroke_width(self.ctx.px(1.0) as u32))
            .set_all_tick_mark_size(self.ctx.px(5.0) as u32)
            .x_labels(nx)
            .y_labels(ny)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf);
        if self.names.is_some() {
            mesh.disable_x_mesh();
        }
        mesh.draw().map_err(draw_err)
    }
}

/// A linear f64 axis with plotters' own key points, or given ones (bin
/// edges, categories). plotters' `with_key_points` drops the default
/// formatting its mesh needs, hence this small `Ranged`.
#[derive(Clone, Debug)]
pub(crate) struct Linear {
    pub lo: f64,
    pub hi: f64,
    pub keys: Option<Vec<f64>>,
}

impl Linear {
    pub fn new((lo, hi): (f64, f64)) -> Linear {
        Linear { lo, hi, keys: None }
    }

    /// An axis whose key points are `keys`.
    pub fn keyed(range: (f64, f64), keys: &[f64]) -> Linear {
        Linear {
            keys: Some(keys.to_vec()),
            ..Linear::new(range)
        }
    }
}

impl Ranged for Linear {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        RangedCoordf64::from(self.lo..self.hi).map(v, limit)
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match &self.keys {
            Some(k) if hint.max_num_points() > 0 => k.clone(),
            Some(_) => Vec::new(),
            None => RangedCoordf64::from(self.lo..self.hi).key_points(hint),
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// The data ranges of `chart`'s axes.
pub(crate) fn ranges<DB: DrawingBackend, X, Y>(
    chart: &Chart<'_, DB, X, Y>,
) -> ((f64, f64), (f64, f64))
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let spec = chart.as_coord_spec();
    let (x, y) = (spec.x_spec().range(), spec.y_spec().range());
    ((x.start, x.end), (y.start, y.end))
}

/// The plot area and ranges of `chart`, for [`crate::Figure::frames`].
pub(crate) fn plot_area<DB: DrawingBackend, X, Y>(chart: &Chart<'_, DB, X, Y>) -> PlotArea
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (x_range, y_range) = ranges(chart);
    PlotArea {
        left: px.start as f64,
        right: (px.end - 1) as f64,
        top: py.start as f64,
        bottom: (py.end - 1) as f64,
        x_range,
        y_range,
    }
}

/// What the lines of a panel leave for its legend: the labels drawn and
/// the canvas pixels covered (for choosing the legend's corner).
pub(crate) struct Ink {
    pub ctx: Ctx,
    pub labels: Vec<String>,
    pub occupied: Vec<(i32, i32)>,
}

impl Ink {
    pub fn new(ctx: Ctx) -> Ink {
        Ink {
            ctx,
            labels: Vec::new(),
            occupied: Vec::new(),
        }
    }

    /// Draws one polyline (clipped to the plot, dashed or not, markers if
    /// its style has them) and, when labelled, its legend entry.
    pub fn line<'a, DB: DrawingBackend + 'a, X, Y>(
        &mut self,
        chart: &mut Chart<'a, DB, X, Y>,
        points: &[(f64, f64)],
        style: &Style,
        color: Rgb,
        label: &str,
    ) -> Res
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        if !style.visible() {
            return Ok(());
        }
        let (ctx, (xr, yr)) = (self.ctx, ranges(chart));
        let kept = stroke(&ctx, chart, runs(points, xr, yr), style, color, label)?;
        self.occupied.extend(kept);
        if !label.is_empty() {
            self.labels.push(label.to_string());
        }
        if let Some(m) = style.marker {
            let size = ctx
                .px(3.0)
                .max(1.2 * ctx.stroke(style, color).stroke_width as f64);
            for p in points.iter().filter(|p| inside((xr, yr), p)) {
                marker(chart, m, size, color, p)?;
            }
        }
        Ok(())
    }

    /// Draws the frame around the plot and the legend.
    fn finish<'a, DB: DrawingBackend + 'a, X, Y>(
        &self,
        ax: &Axes<'_, DB>,
        chart: &mut Chart<'a, DB, X, Y>,
        legend: LegendPos,
    ) -> Result<PlotArea, crate::PlotError>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let (xr, yr) = ranges(chart);
        let style = AXIS.rgba(1.0).stroke_width(ax.ctx.px(1.0) as u32);
        let frame = Rectangle::new([(xr.0, yr.0), (xr.1, yr.1)], style);
        chart
            .draw_series(std::iter::once(frame))
            .map_err(draw_err)?;
        if !self.labels.is_empty() && legend != LegendPos::Hidden {
            let size = legend_size(&ax.ctx, &ax.area, &ax.m, &self.labels);
            let pixels = chart.plotting_area().get_pixel_range();
            let corner = legend_corner(legend, pixels, size, &self.occupied);
            draw_legend(&ax.ctx, chart, &ax.m, corner)?;
        }
        Ok(plot_area(chart))
    }

    /// Draws series, palette colour by index.
    fn series<'a, DB: DrawingBackend + 'a, X, Y>(
        &mut self,
        chart: &mut Chart<'a, DB, X, Y>,
        series: &[Series],
    ) -> Res
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        for (i, s) in series.iter().enumerate() {
            let color = s.style.resolved_color(i);
            self.line(chart, &s.points, &s.style, color, &s.label)?;
        }
        Ok(())
    }
}

/// Draws a marker of half-width `size` canvas pixels at `at` (any chart).
pub(crate) fn marker<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    shape: MarkerShape,
    size: f64,
    color: Rgb,
    at: &CT::From,
) -> Res
where
    CT::From: Clone,
{
    let s = size.round().max(1.0) as i32;
    let fill = color.rgba(1.0).filled();
    let base = || EmptyElement::at(at.clone());
    let poly = |pts: Vec<(i32, i32)>| std::iter::once(base() + Polygon::new(pts, fill));
    match shape {
        MarkerShape::Circle => {
            chart.draw_series(std::iter::once(base() + Circle::new((0, 0), s, fill)))
        }
        MarkerShape::Square => chart.draw_series(poly(vec![(-s, -s), (s, -s), (s, s), (-s, s)])),
        MarkerShape::Triangle => {
            chart.draw_series(poly(vec![(0, -s), (s, s * 4 / 5), (-s, s * 4 / 5)]))
        }
        MarkerShape::Diamond => chart.draw_series(poly(vec![(0, -s), (s, 0), (0, s), (-s, 0)])),
        MarkerShape::Cross => {
            let st = color.rgba(1.0).stroke_width((s as u32 / 2).max(1));
            chart.draw_series(std::iter::once(base() + Cross::new((0, 0), s, st)))
        }
    }
    .map(|_| ())
    .map_err(draw_err)
}

/// A range for a logarithmic axis from the positive values of `e`.
fn log_range(e: &Extent) -> (f64, f64) {
    if e.is_empty() {
        return (1.0, 10.0);
    }
    let (lo, hi) = (e.lo.log10(), e.hi.log10());
    let pad = 0.05 * (hi - lo).max(0.5);
    (10f64.powf(lo - pad), 10f64.powf(hi + pad))
}

fn time_series_ranges(c: &TimeSeriesChart) -> ((f64, f64), (f64, f64)) {
    let (mut ex, mut ey) = (Extent::new(), Extent::new());
    let ok = |v: f64, log: bool| !log || v > 0.0;
    for &(x, y) in c.series.iter().flat_map(|s| &s.points) {
        // The time axis spans every sample, even where y is undefined.
        if ok(x, c.log_x) {
            ex.add(x);
            if x.is_finite() && ok(y, c.log_y) {
                ey.add(y);
            }
        }
    }
    for r in &c.ref_lines {
        match r.axis {
            Axis::X if ok(r.value, c.log_x) => ex.add(r.value),
            Axis::Y if ok(r.value, c.log_y) => ey.add(r.value),
            _ => {}
        }
    }
    if c.include_zero && !c.log_y {
        ey.add(0.0);
    }
    let pick = |fixed: Option<(f64, f64)>, log: bool, e: &Extent, pad: f64| match fixed {
        Some((a, b)) if !log || (a > 0.0 && b > 0.0) => range(a, b),
        _ if log => log_range(e),
        _ => e.padded(pad),
    };
    (
        pick(c.x_range, c.log_x, &ex, 0.0),
        pick(c.y_range, c.log_y, &ey, 0.06),
    )
}

pub(crate) fn draw_time_series<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &TimeSeriesChart,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let mut ax = Axes::new(ctx, area, &c.labels)?;
    (ax.log_x, ax.log_y) = (c.log_x, c.log_y);
    let r = time_series_ranges(c);
    let log = |(a, b): (f64, f64)| (a..b).log_scale();
    macro_rules! body {
        ($make:expr) => {{
            let mut chart = ax.build($make, r, false)?;
            ax.mesh(&mut chart)?;
            let mut ink = Ink::new(ctx);
            let (xr, yr) = ranges(&chart);
            for l in c.ref_lines.iter().filter(|r| r.value.is_finite()) {
                let pts = match l.axis {
                    Axis::Y => [(xr.0, l.value), (xr.1, l.value)],
                    Axis::X => [(l.value, yr.0), (l.value, yr.1)],
                };
                let color = l.style.color.unwrap_or(Rgb::GREY);
                ink.line(&mut chart, &pts, &l.style, color, &l.label)?;
            }
            ink.series(&mut chart, &c.series)?;
            ink.finish(&ax, &mut chart, c.legend).map(Some)
        }};
    }
    match (c.log_x, c.log_y) {
        (false, false) => body!(|x, y| (Linear::new(x), Linear::new(y))),
        (false, true) => body!(|x, y| (Linear::new(x), log(y))),
        (true, false) => body!(|x, y| (log(x), Linear::new(y))),
        (true, true) => body!(|x, y| (log(x), log(y))),
    }
}

fn geometry_ranges(c: &GeometryChart) -> ((f64, f64), (f64, f64)) {
    let (mut ex, mut ey) = (Extent::new(), Extent::new());
    let mut add = |(x, y): (f64, f64)| {
        if x.is_finite() && y.is_finite() {
            ex.add(x);
            ey.add(y);
        }
    };
    for &p in c.series.iter().flat_map(|s| &s.points) {
        add(p);
    }
    for ci in c.circles.iter().filter(|c| drawn_radius(c.radius)) {
        add((ci.center.0 - ci.radius, ci.center.1 - ci.radius));
        add((ci.center.0 + ci.radius, ci.center.1 + ci.radius));
    }
    c.arrows
        .iter()
        .for_each(|a| [a.from, a.to].into_iter().for_each(&mut add));
    c.markers.iter().for_each(|m| add(m.at));
    for (r, e) in [(c.x_range, &mut ex), (c.y_range, &mut ey)] {
        if let Some((a, b)) = r {
            e.add(a);
            e.add(b);
        }
    }
    // Pad both axes by the same amount, 5 % of the larger span.
    let (xr, yr) = (ex.padded(0.0), ey.padded(0.0));
    let pad = 0.05 * (xr.1 - xr.0).max(yr.1 - yr.0);
    ((xr.0 - pad, xr.1 + pad), (yr.0 - pad, yr.1 + pad))
}

pub(crate) fn draw_geometry<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &GeometryChart,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let ax = Axes::new(ctx, area, &c.labels)?;
    let linear = |x, y| (Linear::new(x), Linear::new(y));
    let mut chart = ax.build(linear, geometry_ranges(c), true)?;
    ax.mesh(&mut chart)?;
    let (mut ink, mut circles) = (Ink::new(ctx), Ink::new(ctx));
    for (i, ci) in c.circles.iter().enumerate() {
        if !drawn_radius(ci.radius) {
            continue;
        }
        let ((cx, cy), r, color) = (ci.center, ci.radius, ci.style.resolved_color(i));
        let pts: Vec<(f64, f64)> = (0..=360)
            .map(|k| (k as f64).to_radians())
            .map(|t| (cx + r * t.cos(), cy + r * t.sin()))
            .collect();
        circles.line(&mut chart, &pts, &ci.style, color, &ci.label)?;
    }
    ink.series(&mut chart, &c.series)?;
    // Circles are listed after the series in the legend.
    ink.labels.append(&mut circles.labels);
    ink.occupied.append(&mut circles.occupied);
    for (i, a) in c.arrows.iter().enumerate() {
        let color = a.style.resolved_color(i);
        let (p0, p1) = (chart.backend_coord(&a.from), chart.backend_coord(&a.to));
        let (dx, dy) = ((p1.0 - p0.0) as f64, (p1.1 - p0.1) as f64);
        let d = dx.hypot(dy);
        let head = ctx.px(4.0 * a.style.width).max(ctx.px(9.0));
        // The shaft stops under the head (0 for an arrow of no length).
        let k = ((d - 0.8 * head) / d).max(0.0);
        let end = (
            a.from.0 + (a.to.0 - a.from.0) * k,
            a.from.1 + (a.to.1 - a.from.1) * k,
        );
        ink.line(&mut chart, &[a.from, end], &a.style, color, &a.label)?;
        if d > 0.0 && inside(ranges(&chart), &a.to) {
            let (ux, uy) = (dx / d, dy / d);
            let pt = |along: f64, across: f64| {
                (
                    (-ux * along - uy * across) as i32,
                    (-uy * along + ux * across) as i32,
                )
            };
            let tri = vec![(0, 0), pt(head, 0.45 * head), pt(head, -0.45 * head)];
            let e = EmptyElement::at(a.to) + Polygon::new(tri, color.rgba(1.0).filled());
            chart.draw_series(std::iter::once(e)).map_err(draw_err)?;
        }
    }
    let r = ranges(&chart);
    for mk in c.markers.iter().filter(|m| inside(r, &m.at)) {
        let (color, size) = (mk.color.unwrap_or(Rgb::BLACK), ctx.px(mk.size));
        marker(&mut chart, mk.shape, size, color, &mk.at)?;
        ink.occupied.push(chart.backend_coord(&mk.at));
        if !mk.label.is_empty() {
            let font = ctx.font(0.9 * ax.m.tick, false).color(&color.rgba(1.0));
            let off = (size * 1.3) as i32;
            let e = EmptyElement::at(mk.at) + Text::new(mk.label.clone(), (off, -off), font);
            chart.draw_series(std::iter::once(e)).map_err(draw_err)?;
        }
    }
    ink.finish(&ax, &mut chart, c.legend).map(Some)
}

/// The y range of bars of `values`: from 0, with room for the labels.
fn bar_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let e = Extent::of([0.0].into_iter().chain(values));
    if e.hi <= e.lo {
        return (0.0, 1.0);
    }
    // Room above (below) the bars for the value labels and the legend.
    let span = e.hi - e.lo;
    let top = if e.hi > 0.0 { e.hi + 0.22 * span } else { 0.0 };
    let bottom = if e.lo < 0.0 { e.lo - 0.12 * span } else { 0.0 };
    range(bottom, top)
}

pub(crate) fn draw_bars<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &BarChart,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let mut ax = Axes::new(ctx, area, &c.labels)?;
    ax.names = Some(&c.categories);
    let n = c.categories.len().max(1);
    let values = || {
        c.groups
            .iter()
            .flat_map(|g| g.values.iter().take(c.categories.len()))
    };
    let yr = bar_range(values().copied());
    let keys: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let make = |x, y| (Linear::keyed(x, &keys), Linear::new(y));
    let mut chart = ax.build(make, ((-0.5, n as f64 - 0.5), yr), false)?;
    ax.mesh(&mut chart)?;
    let slot = 0.84 / c.groups.len().max(1) as f64;
    let (px, _) = chart.plotting_area().get_pixel_range();
    let slot_px = slot * (px.end - px.start) as f64 / n as f64;
    let largest = values()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let text = |v: f64| format_sig(v, c.value_digits, 1e-6 * largest);
    // One size for every value label: the largest that keeps each within its
    // own slot (so neighbours never run together), down to 70 % of the ticks.
    let font = ctx.font(ax.m.tick, false);
    let wide = widest(&ax.area, &font, values().map(|&v| text(v)));
    let size = if wide > 0.0 {
        (0.9 * ax.m.tick).min(ax.m.tick * 0.96 * slot_px / wide)
    } else {
        0.9 * ax.m.tick
    };
    let show = c.value_digits > 0 && size >= 0.7 * ax.m.tick;
    let mut ink = Ink::new(ctx);
    for (gi, g) in c.groups.iter().enumerate() {
        let color = g.color.unwrap_or_else(|| palette(gi));
        let row = g.values.iter().take(c.categories.len()).enumerate();
        let xc = |ci: usize| ci as f64 - 0.42 + slot * (gi as f64 + 0.5);
        let rects = row.clone().filter(|(_, v)| v.is_finite()).map(|(ci, &v)| {
            let corners = [
                (xc(ci) - 0.46 * slot, 0.0),
                (xc(ci) + 0.46 * slot, v.clamp(yr.0, yr.1)),
            ];
            Rectangle::new(corners, color.rgba(1.0).filled())
        });
        let anno = chart.draw_series(rects).map_err(draw_err)?;
        if !g.label.is_empty() {
            anno.label(g.label.as_str())
                .legend(patch_sample(&ctx, color));
            ink.labels.push(g.label.clone());
        }
        for (ci, &v) in row.filter(|_| show) {
            let (pos, off) = if v >= 0.0 || !v.is_finite() {
                (Pos::new(HPos::Center, VPos::Bottom), -ctx.px(3.0) as i32)
            } else {
                (Pos::new(HPos::Center, VPos::Top), ctx.px(3.0) as i32)
            };
            let y = if v.is_finite() {
                v.clamp(yr.0, yr.1)
            } else {
                0.0
            };
            let font = ctx.text(size).pos(pos);
            let e = EmptyElement::at((xc(ci), y)) + Text::new(text(v), (0, off), font);
            chart.draw_series(std::iter::once(e)).map_err(draw_err)?;
        }
    }
    let zero = [(-0.5, 0.0), (n as f64 - 0.5, 0.0)];
    Ink::new(ctx).line(&mut chart, &zero, &Style::solid().width(1.0), AXIS, "")?;
    let legend = match c.legend {
        LegendPos::Auto => LegendPos::UpperRight,
        other => other,
    };
    ink.finish(&ax, &mut chart, legend).map(Some)
}

/// Splits `text` into lines of at most `width` canvas pixels at spaces.
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    font: &FontDesc,
    width: f64,
) -> Vec<String> {
    let mut out = vec![String::new()];
    for word in text.split(' ') {
        let cur = out.last_mut().expect("never empty");
        let trial = if cur.is_empty() {
            word.to_string()
        } else {
            format!("{cur} {word}")
        };
        if !cur.is_empty() && text_size(area, &trial, font).0 > width {
            out.push(word.to_string());
        } else {
            *cur = trial;
        }
    }
    out
}

pub(crate) fn draw_note<DB: DrawingBackend>(
    ctx: Ctx,
    area: &DrawingArea<DB, Shift>,
    c: &Note,
) -> Result<Option<PlotArea>, crate::PlotError> {
    let (m, area) = titled(&ctx, area, &c.title)?;
    let (w, h) = area.dim_in_pixel();
    let pad = 1.2 * m.tick;
    // Shrink the text until every wrapped line fits the panel.
    let mut size = m.tick;
    let lines = loop {
        let font = ctx.font(size, false);
        let lines: Vec<String> = c
            .lines
            .iter()
            .flat_map(|l| wrap(&area, l, &font, w as f64 - 2.0 * pad))
            .collect();
        if lines.len() as f64 * 1.4 * size + pad <= h as f64 || size < 0.6 * m.tick {
            break lines;
        }
        size *= 0.92;
    };
    let font = ctx.text(size);
    for (i, l) in lines.iter().enumerate() {
        let at = (pad as i32, (pad + i as f64 * 1.4 * size) as i32);
        area.draw(&Text::new(l.clone(), at, font.clone()))
            .map_err(draw_err)?;
    }
    Ok(None)
}
