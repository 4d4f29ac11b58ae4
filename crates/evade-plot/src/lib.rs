#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

/// Builder setters, each `doc name(field: Type);` (sets the field),
/// `name(field: Some Type);` (wraps it in `Some`), `name(field: push
/// Type);` (appends to a `Vec`), `name(field: range);` (`Some((lo, hi))`
/// from two arguments), `name(field: into);` (any `Into<String>`) or
/// `name() field = value;` (no argument); generic types as `impl[P]
/// Type<P> { … }`.
macro_rules! setters {
    (impl[$($g:ident),*] $t:ty { $($body:tt)* }) => { impl<$($g),*> $t { setters!(@ $($body)*); } };
    ($t:ty { $($body:tt)* }) => { impl $t { setters!(@ $($body)*); } };
    (@) => {};
    (@ $(#[$d:meta])* $name:ident() $($f:ident).+ = $v:expr; $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self) -> Self { self.$($f).+ = $v; self }
        setters!(@ $($rest)*);
    };
    (@ $(#[$d:meta])* $name:ident($($f:ident).+ : into); $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self, v: impl Into<String>) -> Self { self.$($f).+ = v.into(); self }
        setters!(@ $($rest)*);
    };
    (@ $(#[$d:meta])* $name:ident($($f:ident).+ : push $ty:ty); $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self, v: $ty) -> Self { self.$($f).+.push(v); self }
        setters!(@ $($rest)*);
    };
    (@ $(#[$d:meta])* $name:ident($($f:ident).+ : range); $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self, lo: f64, hi: f64) -> Self { self.$($f).+ = Some((lo, hi)); self }
        setters!(@ $($rest)*);
    };
    (@ $(#[$d:meta])* $name:ident($($f:ident).+ : Some $ty:ty); $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self, v: $ty) -> Self { self.$($f).+ = Some(v); self }
        setters!(@ $($rest)*);
    };
    (@ $(#[$d:meta])* $name:ident($($f:ident).+ : $ty:ty); $($rest:tt)*) => {
        $(#[$d])* pub fn $name(mut self, v: $ty) -> Self { self.$($f).+ = v; self }
        setters!(@ $($rest)*);
    };
}

mod chart;
mod draw;
mod error;
mod figure;
mod font;
mod heatmap;
mod panel;
mod style;
mod view3d;

pub use error::PlotError;
pub use figure::{Cell, Figure, Frame, MAX_SIDE};
pub use font::FONT_FAMILY;
pub use panel::{
    Arrow, Axis, BarChart, BarGroup, Camera, Circle, GeometryChart, HeatmapChart, Labels,
    LegendPos, Marker, Marker3, Note, Panel, RefLine, Series, Series3, Sphere, TimeSeriesChart,
    View3d,
};
pub use style::{palette, Colormap, Dash, MarkerShape, Rgb, Style, PALETTE};
