//! The writers produce valid files of the requested size, whole.

mod common;
use common::*;

use evade_plot::{
    BarChart, BarGroup, Circle, Figure, GeometryChart, Panel, PlotError, Series, Series3, Sphere,
    TimeSeriesChart, View3d,
};
use std::path::Path;

/// A fresh directory, removed when the test ends (passed or failed).
fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("evade-plot-{name}-"))
        .tempdir()
        .unwrap()
}

fn sample_figure() -> Figure {
    let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let mut fig = Figure::with_grid("Sample", 2, 2);
    fig.push(
        TimeSeriesChart::new("sine", "t [s]", "y [m]")
            .series(Series::new("sin", t.iter().map(|&t| (t, t.sin()))))
            .series(Series::new("cos", t.iter().map(|&t| (t, t.cos()))).dashed()),
    )
    .push(
        GeometryChart::new("circle", "x [m]", "y [m]")
            .circle(Circle::new((0.0, 0.0), 1.0).label("r = 1")),
    )
    .push(
        BarChart::new("bars", "", "v [-]")
            .categories(["a", "b"])
            .group(BarGroup::new("g", [1.0, -2.0])),
    )
    .push(
        View3d::new("3d", "x", "y", "z")
            .path(Series3::new("p", t.iter().map(|&t| (t, t.sin(), t.cos()))))
            .sphere(Sphere::new((0.0, 0.0, 0.0), 1.0)),
    );
    fig
}

#[test]
fn png_writer_produces_a_valid_png_of_the_requested_size() {
    let scratch = scratch("png");
    let dir = scratch.path();
    let path = dir.join("fig.png");
    sample_figure().write_png(&path, 640, 480).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (640, 480));
    // The png crate decodes it, and the pixels are not all white.
    let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (640, 480));
    assert!(buf[..info.buffer_size()].iter().any(|&b| b < 128));
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn svg_writer_produces_a_valid_svg_of_the_requested_size() {
    let scratch = scratch("svg");
    let dir = scratch.path();
    let path = dir.join("fig.svg");
    sample_figure().write_svg(&path, 800, 600).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(svg_size(&text), (800, 600));
    assert!(text.contains("<text"), "text is kept as text");
    assert!(text.contains("DejaVu Sans"));
    let names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn odd_sizes_and_supersampling_factors_keep_the_size() {
    let mut fig = sample_figure();
    for ss in [1, 2, 3] {
        fig.supersample(ss);
        let bytes = fig.render_png(333, 211).unwrap();
        assert_eq!(png_size(&bytes), (333, 211));
        assert_eq!(fig.render_rgb(333, 211).unwrap().len(), 333 * 211 * 3);
    }
    assert_eq!(svg_size(&fig.render_svg(333, 211).unwrap()), (333, 211));
}

#[test]
fn panels_can_be_written_alone() {
    let scratch = scratch("single");
    let dir = scratch.path();
    let panel: Panel = TimeSeriesChart::new("t", "t [s]", "y")
        .series(Series::new("y", [(0.0, 1.0), (1.0, 2.0)]))
        .into();
    let fig = Figure::single(panel);
    fig.write_png(dir.join("p.png"), 300, 200).unwrap();
    fig.write_svg(dir.join("p.svg"), 300, 200).unwrap();
    assert_eq!(
        png_size(&std::fs::read(dir.join("p.png")).unwrap()),
        (300, 200)
    );
    assert_eq!(
        svg_size(&std::fs::read_to_string(dir.join("p.svg")).unwrap()),
        (300, 200)
    );
}

#[test]
fn invalid_sizes_are_errors() {
    let fig = sample_figure();
    assert!(matches!(
        fig.render_png(0, 10),
        Err(PlotError::InvalidSize { .. })
    ));
    assert!(matches!(
        fig.render_svg(10, 0),
        Err(PlotError::InvalidSize { .. })
    ));
    assert!(matches!(
        fig.render_rgb(100_000, 10),
        Err(PlotError::InvalidSize { .. })
    ));
}

#[test]
fn failed_writes_leave_nothing_behind() {
    let scratch = scratch("fail");
    let dir = scratch.path();
    // The target's directory does not exist: an I/O error, no file.
    let missing = dir.join("no-such-dir").join("fig.png");
    assert!(matches!(
        sample_figure().write_png(&missing, 100, 100),
        Err(PlotError::Io(_))
    ));
    assert!(!missing.exists());
    // An invalid size fails before anything is written.
    let path = dir.join("fig.svg");
    assert!(sample_figure().write_svg(&path, 0, 0).is_err());
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), 0);
    // A path without a file name is rejected.
    assert!(matches!(
        sample_figure().write_svg(Path::new("/"), 10, 10),
        Err(PlotError::InvalidPath(_)) | Err(PlotError::Io(_))
    ));
}

#[test]
fn an_existing_file_is_replaced_whole() {
    let scratch = scratch("replace");
    let dir = scratch.path();
    let path = dir.join("fig.png");
    std::fs::write(&path, b"old contents").unwrap();
    sample_figure().write_png(&path, 200, 150).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (200, 150));
}
