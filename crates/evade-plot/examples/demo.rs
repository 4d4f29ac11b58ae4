//! Draws every panel kind from synthetic curves into `/tmp/evade-plot-demo/`
//! (or the directory given as the first argument), as PNG and SVG:
//! `charts` (time series with reference lines, dashed, dotted and clipped
//! series, a log axis, an equal-axes chart with circles, an arrow and
//! markers, a note), `view3d`, `bars` (with negative and tiny values) and
//! `heatmap` (with "no data" cells and two-line cell texts).

use evade_plot::{
    Arrow, BarChart, BarGroup, Cell, Circle, Figure, GeometryChart, HeatmapChart, Marker, Marker3,
    MarkerShape, Note, RefLine, Rgb, Series, Series3, Sphere, Style, TimeSeriesChart, View3d,
};

/// A toy pass: B flies past A's line, A bends away after t = 2 s.
fn pass(t: f64) -> ((f64, f64, f64), (f64, f64, f64)) {
    let bend = 0.6 * (t - 2.0).max(0.0).powi(2);
    (
        (-bend, -46.0 + 6.0 * t, 0.2 * bend),
        (-46.0 + 6.0 * t, 0.0, 0.0),
    )
}

fn charts(ts: &[f64]) -> Figure {
    let xy = |p: (f64, f64, f64)| (p.0, p.1);
    let d = |t: f64| {
        let (a, b) = pass(t);
        (
            t,
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) + (a.2 - b.2).powi(2)).sqrt(),
        )
    };
    let mut fig = Figure::with_grid("evade-plot demo", 2, 3);
    fig.subtitle("synthetic curves; every panel kind of the crate");
    fig.place(
        GeometryChart::new("World frame (equal axes)", "x [m]", "y [m]")
            .series(Series::new("A", ts.iter().map(|&t| xy(pass(t).0))))
            .series(Series::new("B", ts.iter().map(|&t| xy(pass(t).1))).dashed())
            .circle(
                Circle::new((0.0, 0.0), 10.0)
                    .color(Rgb::GREY)
                    .label("r = 10"),
            )
            .circle(
                Circle::new((0.0, 0.0), 25.0)
                    .color(Rgb::GREY)
                    .dashed()
                    .label("R = 25"),
            )
            .arrow(
                Arrow::new((0.0, 0.0), (12.0, 12.0))
                    .color(Rgb(200, 0, 0))
                    .label("v"),
            )
            .marker(Marker::new((0.0, 0.0)).shape(MarkerShape::Cross).label("B")),
        Cell::span(0, 0, 2, 1),
    );
    let hit = Style::solid().color(Rgb(180, 30, 30)).width(1.5);
    fig.push(
        TimeSeriesChart::new("Distance", "t [s]", "d [m]")
            .series(Series::new("d", ts.iter().map(|&t| d(t))))
            .ref_line(RefLine::horizontal(20.0, "hit: r_A + r_B").style(hit))
            .ref_line(RefLine::horizontal(25.0, "R"))
            .include_zero(),
    )
    .push(
        TimeSeriesChart::new("Three styles, a clipped range", "t [s]", "y [-]")
            .series(Series::new("sin", ts.iter().map(|&t| (t, t.sin()))))
            .series(Series::new("cos", ts.iter().map(|&t| (t, t.cos()))).dashed())
            .series(Series::new("tan", ts.iter().map(|&t| (t, t.tan()))).dotted())
            .y_range(-1.5, 1.5),
    )
    .push(
        TimeSeriesChart::new("A logarithmic axis, a gap", "t [s]", "bound [-]")
            .series(Series::new(
                "e^(2t)",
                ts.iter().map(|&t| (t, (2.0 * t).exp())),
            ))
            .series(Series::new(
                "1000 t",
                ts.iter().map(|&t| (t, 1e3 * t)).filter(|p| p.0 < 4.0),
            ))
            .log_y(),
    )
    .push(Note::new(
        "A note panel",
        [
            "Assumptions go here, wrapped at word boundaries to the width of the panel.",
            "Each line is a paragraph.",
        ],
    ));
    fig
}

fn view3d(ts: &[f64]) -> Figure {
    let (a, b) = pass(7.0);
    Figure::single(
        View3d::new("Out-of-plane pass", "x [m]", "y [m]", "z [m]")
            .path(Series3::new("A", ts.iter().map(|&t| pass(t).0)))
            .path(Series3::new("B", ts.iter().map(|&t| pass(t).1)).dashed())
            .sphere(
                Sphere::new(b, 10.0)
                    .color(Rgb::GREY)
                    .label("r_A + r_B around B"),
            )
            .sphere(
                Sphere::new(b, 25.0)
                    .color(Rgb::GREY)
                    .dashed()
                    .rings(false)
                    .label("R"),
            )
            .marker(
                Marker3::new(a)
                    .shape(MarkerShape::Diamond)
                    .label("A at t = 7 s"),
            ),
    )
}

fn bars() -> Figure {
    let cats = (1..=8).map(|i| format!("case {i}"));
    let a = [46.8, 24.5, 23.1, -4.1, 46.8, 25.4, 23.4, 7.38e-8];
    let b = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 7.38e-8];
    Figure::single(
        BarChart::new("Kinetic-energy change", "", "ΔKE [m²/s²]")
            .categories(cats)
            .group(BarGroup::new("UAV A", a))
            .group(BarGroup::new("UAV B", b)),
    )
}

fn heatmap() -> Figure {
    let p = |ix: usize, iy: usize| match (ix, iy) {
        (4, 3) | (6, 3) => f64::NAN,
        _ => (1.0 - iy as f64 / 5.0).clamp(0.0, 1.0) * (0.6 + 0.4 * (ix as f64 * 0.5).cos().abs()),
    };
    let texts = (0..120).map(|k| match p(k % 12, k / 12) {
        v if v.is_nan() => String::new(),
        v => format!("{v:.2}\nn={}", 200 + k),
    });
    Figure::single(
        HeatmapChart::new(
            "P(violation), 12 × 10 bins",
            "approach bearing [deg]",
            "miss distance [m]",
        )
        .grid_fn(
            (0..=12).map(|i| i as f64 * 30.0),
            (0..=10).map(|i| i as f64 * 5.0),
            p,
        )
        .value_range(0.0, 1.0)
        .colorbar_label("P(violation) [-]")
        .cell_labels(texts),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("evade-plot-demo"));
    std::fs::create_dir_all(&dir)?;
    let ts: Vec<f64> = (0..=300).map(|i| i as f64 * 0.04).collect();
    for (name, fig, (w, h)) in [
        ("charts", charts(&ts), (1800, 1000)),
        ("view3d", view3d(&ts), (900, 800)),
        ("bars", bars(), (1200, 600)),
        ("heatmap", heatmap(), (1100, 900)),
    ] {
        fig.write_png(dir.join(format!("{name}.png")), w, h)?;
        fig.write_svg(dir.join(format!("{name}.svg")), w, h)?;
    }
    println!("wrote {}", dir.display());
    Ok(())
}
