//! The data model of a panel: what to draw, independent of how.

use crate::style::{Colormap, Dash, MarkerShape, Rgb, Style};

/// A labelled line series, 2D by default (`Series<(f64, f64, f64)>` is a
/// 3D path, [`Series3`]).
///
/// Non-finite points (NaN, ±inf) are skipped and break the line, so a value
/// that is "+inf while not closing" leaves a gap rather than a spike.
/// An empty `label` keeps the series out of the legend; a labelled series
/// without points is a legend entry only.
#[derive(Clone, Debug, PartialEq)]
pub struct Series<P = (f64, f64)> {
    /// Legend text; empty for none.
    pub label: String,
    /// The points, in order.
    pub points: Vec<P>,
    /// How the series is stroked.
    pub style: Style,
}

/// A labelled 3D polyline.
pub type Series3 = Series<(f64, f64, f64)>;

impl<P> Series<P> {
    /// A solid series with the palette colour of its index in the panel.
    pub fn new(label: impl Into<String>, points: impl IntoIterator<Item = P>) -> Series<P> {
        Series {
            label: label.into(),
            points: points.into_iter().collect(),
            style: Style::default(),
        }
    }
}

setters!(impl[P] Series<P> {
    /// Replaces the whole style.
    style(style: Style);
    /// Sets the colour.
    color(style.color: Some Rgb);
    /// Draws the line dashed.
    dashed() style.dash = Dash::Dashed;
    /// Draws the line dotted.
    dotted() style.dash = Dash::Dotted;
    /// Sets the line width in output pixels.
    width(style.width: f64);
    /// Draws a marker at every point.
    markers(style.marker: Some MarkerShape);
});

impl Series {
    /// A series from parallel slices (extra elements of the longer one are ignored).
    pub fn from_xy(label: impl Into<String>, xs: &[f64], ys: &[f64]) -> Series {
        Series::new(label, xs.iter().copied().zip(ys.iter().copied()))
    }
}

/// Which axis a [`RefLine`] is a constant of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// A vertical line `x = value`.
    X,
    /// A horizontal line `y = value`.
    Y,
}

/// A reference line across the whole plot: a threshold (`y = value`) or an
/// event time (`x = value`). It is included in the automatic axis range, and
/// its label is its legend entry (so labels of close lines never collide).
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    /// `Axis::Y` for a horizontal line, `Axis::X` for a vertical one.
    pub axis: Axis,
    /// The constant coordinate.
    pub value: f64,
    /// Legend text; empty for none.
    pub label: String,
    /// The stroke; the default is a dashed grey line.
    pub style: Style,
}

impl RefLine {
    /// A horizontal line `y = value`.
    pub fn horizontal(value: f64, label: impl Into<String>) -> RefLine {
        RefLine {
            axis: Axis::Y,
            value,
            label: label.into(),
            style: Style::dashed().color(Rgb::GREY).width(1.5),
        }
    }

    /// A vertical line `x = value`.
    pub fn vertical(value: f64, label: impl Into<String>) -> RefLine {
        RefLine {
            axis: Axis::X,
            ..RefLine::horizontal(value, label)
        }
    }
}

setters!(RefLine {
    /// Replaces the style.
    style(style: Style);
});

/// A circle of a given radius in data units, for equal-axes charts.
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    /// Centre in data units.
    pub center: (f64, f64),
    /// Radius in data units; non-positive or non-finite radii draw nothing.
    pub radius: f64,
    /// Legend text; empty for none.
    pub label: String,
    /// The stroke. Without an explicit colour, circle `i` takes palette
    /// colour `i`, matching series `i` (e.g. a vehicle and its sphere).
    pub style: Style,
}

impl Circle {
    /// A solid, unlabelled circle.
    pub fn new(center: (f64, f64), radius: f64) -> Circle {
        Circle {
            center,
            radius,
            label: String::new(),
            style: Style::solid().width(1.5),
        }
    }
}

setters!(Circle {
    /// Draws the circle dashed.
    dashed() style.dash = Dash::Dashed;
    /// Sets the legend text.
    label(label: into);
    /// Sets the colour.
    color(style.color: Some Rgb);
    /// Replaces the style.
    style(style: Style);
});

/// A single marked point (2D by default; [`Marker3`] in a 3D view) with
/// optional text beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker<P = (f64, f64)> {
    /// Position in data units.
    pub at: P,
    /// Text written beside the marker (not in the legend); empty for none.
    pub label: String,
    /// Shape.
    pub shape: MarkerShape,
    /// Colour; `None` is black.
    pub color: Option<Rgb>,
    /// Size in output pixels (the marker's half-width).
    pub size: f64,
}

/// A single marked 3D point.
pub type Marker3 = Marker<(f64, f64, f64)>;

impl<P> Marker<P> {
    /// A black disc marker.
    pub fn new(at: P) -> Marker<P> {
        Marker {
            at,
            label: String::new(),
            shape: MarkerShape::Circle,
            color: None,
            size: 4.0,
        }
    }
}

setters!(impl[P] Marker<P> {
    /// Sets the text beside the marker.
    label(label: into);
    /// Sets the shape.
    shape(shape: MarkerShape);
    /// Sets the colour.
    color(color: Some Rgb);
    /// Sets the half-width in output pixels.
    size(size: f64);
});

/// An arrow from one point to another, in data units.
#[derive(Clone, Debug, PartialEq)]
pub struct Arrow {
    /// Tail.
    pub from: (f64, f64),
    /// Head.
    pub to: (f64, f64),
    /// Legend text; empty for none.
    pub label: String,
    /// Stroke (the head is filled in the same colour).
    pub style: Style,
}

impl Arrow {
    /// A solid arrow in the default palette colour of its index.
    pub fn new(from: (f64, f64), to: (f64, f64)) -> Arrow {
        Arrow {
            from,
            to,
            label: String::new(),
            style: Style::solid(),
        }
    }
}

setters!(Arrow {
    /// Sets the legend text.
    label(label: into);
    /// Sets the colour.
    color(style.color: Some Rgb);
});

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LegendPos {
    /// The inside corner that covers the fewest drawn data points
    /// (ties prefer upper right, upper left, lower right, lower left).
    #[default]
    Auto,
    /// Inside, upper right.
    UpperRight,
    /// Inside, upper left.
    UpperLeft,
    /// Inside, lower right.
    LowerRight,
    /// Inside, lower left.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// Axis titles and the panel title shared by all chart kinds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Labels {
    /// The panel title, drawn above the plot.
    pub title: String,
    /// The horizontal axis title, with units, e.g. `"t [s]"`.
    pub x: String,
    /// The vertical axis title, with units, e.g. `"d [m]"`.
    pub y: String,
}

impl Labels {
    fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Labels {
        Labels {
            title: title.into(),
            x: x.into(),
            y: y.into(),
        }
    }
}

/// A line chart over time (or any monotone x): several series, reference
/// lines, automatic ranges padded when flat, optionally logarithmic axes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeSeriesChart {
    /// Title and axis titles.
    pub labels: Labels,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Threshold and event lines.
    pub ref_lines: Vec<RefLine>,
    /// Fixed x range; `None` fits the data exactly.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data with a 6 % margin. Data outside
    /// a fixed range is clipped.
    pub y_range: Option<(f64, f64)>,
    /// Whether the automatic y range must contain 0.
    pub include_zero: bool,
    /// A logarithmic y axis (non-positive values are left out, as gaps).
    pub log_y: bool,
    /// A logarithmic x axis (likewise).
    pub log_x: bool,
    /// Legend placement.
    pub legend: LegendPos,
}

impl TimeSeriesChart {
    /// An empty chart with the given panel title and axis titles.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        TimeSeriesChart {
            labels: Labels::new(title, x, y),
            ..Default::default()
        }
    }
}

setters!(TimeSeriesChart {
    /// Adds a series.
    series(series: push Series);
    /// Adds a reference line.
    ref_line(ref_lines: push RefLine);
    /// Fixes the x range.
    x_range(x_range: range);
    /// Fixes the y range.
    y_range(y_range: range);
    /// Makes the automatic y range contain 0.
    include_zero() include_zero = true;
    /// Makes the y axis logarithmic (for values spanning decades).
    log_y() log_y = true;
    /// Makes the x axis logarithmic (e.g. a gain from 0.5 to 100).
    log_x() log_x = true;
    /// Sets the legend placement.
    legend(legend: LegendPos);
});

/// An x–y chart with equal axis scales: one data unit is the same number of
/// pixels horizontally and vertically, so circles are round. The ranges
/// given (or fitted) are widened along one axis to fill the plot area.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GeometryChart {
    /// Title and axis titles.
    pub labels: Labels,
    /// Trajectories and other polylines.
    pub series: Vec<Series>,
    /// Circles in data units.
    pub circles: Vec<Circle>,
    /// Arrows (e.g. velocity vectors).
    pub arrows: Vec<Arrow>,
    /// Individual marked points.
    pub markers: Vec<Marker>,
    /// Minimum x range to show; `None` fits the content.
    pub x_range: Option<(f64, f64)>,
    /// Minimum y range to show; `None` fits the content.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPos,
}

impl GeometryChart {
    /// An empty chart with the given panel title and axis titles.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        GeometryChart {
            labels: Labels::new(title, x, y),
            ..Default::default()
        }
    }
}

setters!(GeometryChart {
    /// Adds a polyline.
    series(series: push Series);
    /// Adds a circle.
    circle(circles: push Circle);
    /// Adds an arrow.
    arrow(arrows: push Arrow);
    /// Adds a marker.
    marker(markers: push Marker);
    /// Requires the view to contain `[lo, hi]` in x.
    x_range(x_range: range);
    /// Requires the view to contain `[lo, hi]` in y.
    y_range(y_range: range);
    /// Sets the legend placement.
    legend(legend: LegendPos);
});

/// One series of a [`BarChart`]: a value per category.
#[derive(Clone, Debug, PartialEq)]
pub struct BarGroup {
    /// Legend text; empty for none.
    pub label: String,
    /// One value per category; missing or non-finite values draw no bar.
    pub values: Vec<f64>,
    /// Fill colour; `None` takes the palette colour of the group's index.
    pub color: Option<Rgb>,
}

impl BarGroup {
    /// A group with palette colouring.
    pub fn new(label: impl Into<String>, values: impl IntoIterator<Item = f64>) -> BarGroup {
        BarGroup {
            label: label.into(),
            values: values.into_iter().collect(),
            color: None,
        }
    }
}

setters!(BarGroup {
    /// Sets the fill colour.
    color(color: Some Rgb);
});

/// Grouped bars: for each category, one bar per group, each labelled with
/// its value. Negative values hang below the zero line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BarChart {
    /// Title and axis titles (`labels.x` goes under the category names).
    pub labels: Labels,
    /// Category names along x.
    pub categories: Vec<String>,
    /// The groups (series).
    pub groups: Vec<BarGroup>,
    /// Significant digits of the value labels (0 hides them). Values
    /// smaller than a millionth of the largest are written "0".
    pub value_digits: usize,
    /// Legend placement (`Auto` is upper right).
    pub legend: LegendPos,
}

impl BarChart {
    /// An empty chart.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        BarChart {
            labels: Labels::new(title, x, y),
            value_digits: 3,
            ..Default::default()
        }
    }

    /// Sets the category names.
    pub fn categories<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.categories = names.into_iter().map(Into::into).collect();
        self
    }
}

setters!(BarChart {
    /// Adds a group.
    group(groups: push BarGroup);
    /// Sets the significant digits of value labels (0 hides them).
    value_digits(value_digits: usize);
    /// Sets the legend placement.
    legend(legend: LegendPos);
});

/// A sphere, drawn as its outline (a circle of its radius on screen, the
/// projection being parallel) plus three faint great circles.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: (f64, f64, f64),
    /// Radius; non-positive or non-finite radii draw nothing.
    pub radius: f64,
    /// Legend text; empty for none.
    pub label: String,
    /// Stroke of the outline; without a colour, sphere `i` takes palette
    /// colour `i`, matching path `i`.
    pub style: Style,
    /// Whether to draw the great circles.
    pub rings: bool,
}

impl Sphere {
    /// A solid sphere outline with rings.
    pub fn new(center: (f64, f64, f64), radius: f64) -> Sphere {
        Sphere {
            center,
            radius,
            label: String::new(),
            style: Style::solid().width(1.5),
            rings: true,
        }
    }
}

setters!(Sphere {
    /// Draws the outline dashed.
    dashed() style.dash = Dash::Dashed;
    /// Sets the legend text.
    label(label: into);
    /// Sets the colour.
    color(style.color: Some Rgb);
    /// Replaces the style.
    style(style: Style);
    /// Turns the great circles on or off.
    rings(rings: bool);
});

/// The fixed camera of a [`View3d`] (a parallel projection, plotters'),
/// looking at the centre of the data box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Azimuth in degrees, measured in the x–y plane from +x towards +y,
    /// of the camera's position around the box.
    pub azimuth_deg: f64,
    /// Elevation in degrees above the x–y plane.
    pub elevation_deg: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            azimuth_deg: -60.0,
            elevation_deg: 25.0,
        }
    }
}

/// A 3D view of a cube around the data (plotters' 3D coordinates): back
/// panes with grid lines and ticks, paths, spheres and markers, the axis
/// titles at the ends of the axes and the legend under the view, where it
/// covers nothing. All three axes share one scale, so spheres stay spherical.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct View3d {
    /// Panel title.
    pub title: String,
    /// Axis titles, with units.
    pub axis_labels: [String; 3],
    /// Paths.
    pub paths: Vec<Series3>,
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Markers.
    pub markers: Vec<Marker3>,
    /// Camera.
    pub camera: Camera,
    /// Whether to draw each path's shadow on the floor pane.
    pub floor_shadows: bool,
    /// `Hidden` hides the legend; any other value puts it under the view.
    pub legend: LegendPos,
}

impl View3d {
    /// An empty view.
    pub fn new(
        title: impl Into<String>,
        x: impl Into<String>,
        y: impl Into<String>,
        z: impl Into<String>,
    ) -> View3d {
        View3d {
            title: title.into(),
            axis_labels: [x.into(), y.into(), z.into()],
            floor_shadows: true,
            ..Default::default()
        }
    }
}

setters!(View3d {
    /// Adds a path.
    path(paths: push Series3);
    /// Adds a sphere.
    sphere(spheres: push Sphere);
    /// Adds a marker.
    marker(markers: push Marker3);
    /// Sets the camera.
    camera(camera: Camera);
    /// Turns floor shadows on or off.
    floor_shadows(floor_shadows: bool);
    /// Sets the legend placement.
    legend(legend: LegendPos);
});

/// A heat map over a grid of rectangular bins, with a colour bar.
///
/// Bins are given by their edges: `x_edges` (`nx + 1` increasing values)
/// and `y_edges` (`ny + 1`). Values are **row-major with y as the row**:
/// the cell of x bin `ix` and y bin `iy` is `values[iy * nx + ix]`, row
/// `iy = 0` being the lowest y bin (drawn at the bottom). Missing values
/// (a short `values`) and NaN are "no data", drawn light grey and hatched
/// (and keyed under the colour bar); ±inf are clamped to the ends of the
/// colour range like any value outside it. Cells whose edges are not finite
/// or not increasing are not drawn.
///
/// When the bins are few enough, the axis ticks sit on the bin edges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeatmapChart {
    /// Title and axis titles.
    pub labels: Labels,
    /// The `nx + 1` bin edges along x.
    pub x_edges: Vec<f64>,
    /// The `ny + 1` bin edges along y.
    pub y_edges: Vec<f64>,
    /// `values[iy * nx + ix]`; NaN for no data.
    pub values: Vec<f64>,
    /// Fixed colour range (e.g. `(0, 1)` for probabilities); `None` spans
    /// the finite values.
    pub value_range: Option<(f64, f64)>,
    /// The colour map.
    pub colormap: Colormap,
    /// Title of the colour bar, with units; empty for none.
    pub colorbar_label: String,
    /// Decimals of the value written in every cell (`None`: no text). The
    /// text is written only if it fits every cell.
    pub cell_decimals: Option<usize>,
    /// Explicit cell texts, indexed like `values` (empty strings and
    /// missing entries write nothing; `\n` starts a line); when not empty,
    /// they replace the values of `cell_decimals`. Written only if they fit
    /// every cell.
    pub cell_labels: Vec<String>,
}

impl HeatmapChart {
    /// An empty heat map with the given panel title and axis titles.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        HeatmapChart {
            labels: Labels::new(title, x, y),
            ..Default::default()
        }
    }

    /// Sets the bins and values (`values[iy * nx + ix]`, see the type).
    pub fn grid(
        mut self,
        x_edges: impl IntoIterator<Item = f64>,
        y_edges: impl IntoIterator<Item = f64>,
        values: impl IntoIterator<Item = f64>,
    ) -> Self {
        self.x_edges = x_edges.into_iter().collect();
        self.y_edges = y_edges.into_iter().collect();
        self.values = values.into_iter().collect();
        self
    }

    /// Sets the bins and fills every cell with `f(ix, iy)`.
    pub fn grid_fn(
        self,
        x_edges: impl IntoIterator<Item = f64>,
        y_edges: impl IntoIterator<Item = f64>,
        f: impl Fn(usize, usize) -> f64,
    ) -> Self {
        let mut c = self.grid(x_edges, y_edges, []);
        let (nx, ny) = c.shape();
        c.values = (0..nx * ny).map(|k| f(k % nx, k / nx)).collect();
        c
    }

    /// The number of bins `(nx, ny)`.
    pub fn shape(&self) -> (usize, usize) {
        (
            self.x_edges.len().saturating_sub(1),
            self.y_edges.len().saturating_sub(1),
        )
    }

    /// The value of cell `(ix, iy)`; NaN when missing.
    pub fn value(&self, ix: usize, iy: usize) -> f64 {
        let (nx, ny) = self.shape();
        if ix >= nx || iy >= ny {
            return f64::NAN;
        }
        self.values.get(iy * nx + ix).copied().unwrap_or(f64::NAN)
    }

    /// Writes the given texts in the cells (indexed like `values`), where
    /// they fit, e.g. `"<0.01"` for small probabilities.
    pub fn cell_labels<S: Into<String>>(mut self, labels: impl IntoIterator<Item = S>) -> Self {
        self.cell_labels = labels.into_iter().map(Into::into).collect();
        self
    }
}

setters!(HeatmapChart {
    /// Fixes the colour range.
    value_range(value_range: range);
    /// Sets the colour map.
    colormap(colormap: Colormap);
    /// Sets the colour bar title.
    colorbar_label(colorbar_label: into);
    /// Writes every cell's value with this many decimals, where it fits.
    cell_text(cell_decimals: Some usize);
});

/// A panel of text: a title and lines (assumptions, a key, a reading guide).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Note {
    /// Title, drawn like a chart's.
    pub title: String,
    /// The lines, top to bottom; long lines are wrapped at word boundaries.
    pub lines: Vec<String>,
}

impl Note {
    /// A note with a title and lines.
    pub fn new<S: Into<String>>(
        title: impl Into<String>,
        lines: impl IntoIterator<Item = S>,
    ) -> Note {
        Note {
            title: title.into(),
            lines: lines.into_iter().map(Into::into).collect(),
        }
    }
}

/// One panel of a [`crate::Figure`].
#[derive(Clone, Debug, PartialEq)]
pub enum Panel {
    /// A line chart over time.
    TimeSeries(TimeSeriesChart),
    /// An equal-axes x–y chart.
    Geometry(GeometryChart),
    /// Grouped bars.
    Bars(BarChart),
    /// A 3D view.
    View3d(View3d),
    /// A heat map with a colour bar.
    Heatmap(HeatmapChart),
    /// Text.
    Note(Note),
}

impl Panel {
    /// The panel title.
    pub fn title(&self) -> &str {
        match self {
            Panel::TimeSeries(c) => &c.labels.title,
            Panel::Geometry(c) => &c.labels.title,
            Panel::Bars(c) => &c.labels.title,
            Panel::View3d(c) => &c.title,
            Panel::Heatmap(c) => &c.labels.title,
            Panel::Note(c) => &c.title,
        }
    }
}

macro_rules! into_panel {
    ($($t:ident => $v:ident),*) => {
        $(impl From<$t> for Panel {
            fn from(c: $t) -> Panel {
                Panel::$v(c)
            }
        })*
    };
}

into_panel!(TimeSeriesChart => TimeSeries, GeometryChart => Geometry, BarChart => Bars, View3d => View3d, HeatmapChart => Heatmap, Note => Note);
