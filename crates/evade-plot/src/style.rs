//! Colours, line styles and markers.

/// An opaque 8-bit sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// Mid grey, for reference lines.
    pub const GREY: Rgb = Rgb(110, 110, 110);

    /// Builds a colour from `0xRRGGBB`.
    pub const fn hex(rgb: u32) -> Rgb {
        Rgb((rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8)
    }

    pub(crate) fn rgba(self, alpha: f64) -> plotters::style::RGBAColor {
        plotters::style::RGBAColor(self.0, self.1, self.2, alpha)
    }
}

/// The fixed colour cycle: series without an explicit colour take
/// `PALETTE[i % PALETTE.len()]`, `i` being their index within the panel
/// (the familiar "tab10" cycle, distinguishable in print and on screen).
pub const PALETTE: [Rgb; 10] = [
    Rgb::hex(0x1f77b4), // blue
    Rgb::hex(0xff7f0e), // orange
    Rgb::hex(0x2ca02c), // green
    Rgb::hex(0xd62728), // red
    Rgb::hex(0x9467bd), // purple
    Rgb::hex(0x8c564b), // brown
    Rgb::hex(0xe377c2), // pink
    Rgb::hex(0x7f7f7f), // grey
    Rgb::hex(0xbcbd22), // olive
    Rgb::hex(0x17becf), // cyan
];

/// The colour of palette slot `i` (wrapping).
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// How a line is stroked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Dash {
    /// A continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

/// The shape drawn for a marker.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MarkerShape {
    /// A filled disc.
    #[default]
    Circle,
    /// A filled square.
    Square,
    /// A filled upward triangle.
    Triangle,
    /// A filled diamond.
    Diamond,
    /// An "x" cross (stroked).
    Cross,
}

/// The stroke of a series, circle or sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// The colour; `None` takes the palette colour of the item's index.
    pub color: Option<Rgb>,
    /// Line width in output pixels (at the figure's reference size; see
    /// [`crate::Figure::font_scale`]). Non-positive widths draw nothing.
    pub width: f64,
    /// Solid, dashed or dotted.
    pub dash: Dash,
    /// If set, a marker is also drawn at every (finite, visible) point.
    pub marker: Option<MarkerShape>,
    /// Opacity in `[0, 1]`.
    pub alpha: f64,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            color: None,
            width: 2.0,
            dash: Dash::Solid,
            marker: None,
            alpha: 1.0,
        }
    }
}

impl Style {
    /// A solid line of the default width and palette colour.
    pub fn solid() -> Style {
        Style::default()
    }

    /// A dashed line of the default width and palette colour.
    pub fn dashed() -> Style {
        Style {
            dash: Dash::Dashed,
            ..Style::default()
        }
    }

    /// A dotted line of the default width and palette colour.
    pub fn dotted() -> Style {
        Style {
            dash: Dash::Dotted,
            ..Style::default()
        }
    }

    pub(crate) fn resolved_color(&self, index: usize) -> Rgb {
        self.color.unwrap_or_else(|| palette(index))
    }

    /// Whether it draws anything: a positive width, not transparent.
    pub(crate) fn visible(&self) -> bool {
        self.width > 0.0 && self.resolved_alpha() > 0.0
    }

    pub(crate) fn resolved_alpha(&self) -> f64 {
        if self.alpha.is_finite() {
            self.alpha.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

setters!(Style {
    /// Sets the colour.
    color(color: Some Rgb);
    /// Sets the line width in output pixels.
    width(width: f64);
    /// Sets the dash pattern.
    dash(dash: Dash);
    /// Draws a marker at every point.
    marker(marker: Some MarkerShape);
    /// Sets the opacity (clamped to `[0, 1]` when drawn).
    alpha(alpha: f64);
});

/// A colour map from `[0, 1]` to colours, for [`crate::HeatmapChart`]:
/// plotters' perceptually uniform viridis (matplotlib's default, readable in
/// grey scale and by most colour-blind readers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Colormap {
    /// Dark blue-violet through teal to yellow.
    #[default]
    Viridis,
    /// Viridis reversed: yellow for 0, dark for 1.
    ViridisReversed,
}

impl Colormap {
    /// The colour at `t`, clamped to `[0, 1]`; NaN gives the colour of 0.
    pub fn color(self, t: f64) -> Rgb {
        use plotters::style::colors::colormaps::ViridisRGB;
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let t = match self {
            Colormap::Viridis => t,
            Colormap::ViridisReversed => 1.0 - t,
        };
        let c = ViridisRGB::get_color(t);
        Rgb(c.0, c.1, c.2)
    }
}
