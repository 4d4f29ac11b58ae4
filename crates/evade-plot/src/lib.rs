#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod chart2d;
mod colormap;
mod error;
mod figure;
mod font;
mod heatmap;
mod panel;
mod render;
mod scale;
mod style;
mod view3d;

pub use colormap::Colormap;
pub use error::PlotError;
pub use figure::{Cell, Figure, MAX_SIDE};
pub use font::FONT_FAMILY;
pub use panel::{
    Arrow, Axis, BarChart, BarGroup, Camera, Circle, GeometryChart, HeatmapChart, Labels,
    LegendPos, Marker, Marker3, Panel, RefLine, Series, Series3, Sphere, TimeSeriesChart, View3d,
};
pub use scale::Frame;
pub use style::{palette, Dash, MarkerShape, Rgb, Style, PALETTE};
