//! Draws a demo of every panel kind from synthetic encounter data into
//! `/tmp/evade-plot-demo/` (or the directory given as the first argument):
//!
//! - `composite.png` / `.svg`: the 13-panel composite of one time instant;
//! - `view3d.png` / `.svg`: a 3D view of an out-of-plane encounter;
//! - `bars.png` / `.svg`: per-case metrics as grouped bars;
//! - `heatmap.png` / `.svg`: probabilities over bearing × miss distance
//!   (with "no data" cells and per-cell values) and a finer automatic-range map.

use evade_plot::{
    Arrow, BarChart, BarGroup, Cell, Circle, Figure, GeometryChart, HeatmapChart, Marker, Marker3,
    MarkerShape, RefLine, Rgb, Series, Series3, Sphere, TimeSeriesChart, View3d, PALETTE,
};
use std::path::PathBuf;

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn len(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// One sample of a toy two-vehicle encounter (not the project's law: just
/// plausible curves to exercise the plots).
#[derive(Clone, Copy)]
struct Sample {
    t: f64,
    pa: V,
    pb: V,
    va: V,
    vb: V,
    acc: f64,
    u: f64,
}

fn simulate(pa: V, va: V, pb: V, vb: V, gain: f64, t_end: f64, dt: f64) -> Vec<Sample> {
    let r_big = 25.0;
    let (mut pa, mut va, mut pb) = (pa, va, pb);
    let mut out = Vec::new();
    let mut t = 0.0;
    while t <= t_end + 1e-9 {
        let p = sub(pa, pb);
        let v = sub(va, vb);
        let d = len(p);
        let vr = dot(p, v) / d;
        let psi = (dot(v, [-p[0], -p[1], -p[2]]) / (len(v) * d).max(1e-12))
            .clamp(-1.0, 1.0)
            .acos();
        let psi_miss = if d > r_big {
            (r_big / d).asin()
        } else {
            std::f64::consts::FRAC_PI_2
        };
        let active = d < 50.0 && vr < 0.0 && psi < psi_miss;
        let u = if active {
            gain * 0.4 * (psi_miss - psi)
        } else {
            0.0
        };
        // Push A's velocity towards the part of v normal to the line of
        // sight (raising the encounter angle), as a pure turn.
        let ph = [p[0] / d, p[1] / d, p[2] / d];
        let vp = dot(v, ph);
        let mut n = [v[0] - vp * ph[0], v[1] - vp * ph[1], v[2] - vp * ph[2]];
        if len(n) < 1e-9 {
            n = cross(ph, [0.0, 0.0, 1.0]);
        }
        let sa = len(va);
        let vh = [va[0] / sa, va[1] / sa, va[2] / sa];
        let nn = dot(n, vh);
        let mut turn = [n[0] - nn * vh[0], n[1] - nn * vh[1], n[2] - nn * vh[2]];
        let tl = len(turn).max(1e-12);
        turn = [turn[0] / tl, turn[1] / tl, turn[2] / tl];
        let acc = u * sa;
        out.push(Sample {
            t,
            pa,
            pb,
            va,
            vb,
            acc,
            u,
        });
        let k = acc * dt;
        va = [
            va[0] + turn[0] * k,
            va[1] + turn[1] * k,
            va[2] + turn[2] * k,
        ];
        // Keep the speed (a pure turn).
        let s = 6.0 / len(va);
        va = [va[0] * s, va[1] * s, va[2] * s];
        pa = [pa[0] + va[0] * dt, pa[1] + va[1] * dt, pa[2] + va[2] * dt];
        pb = [pb[0] + vb[0] * dt, pb[1] + vb[1] * dt, pb[2] + vb[2] * dt];
        t += dt;
    }
    out
}

fn composite(s: &[Sample], instant: f64) -> Figure {
    let a_col = PALETTE[0];
    let b_col = PALETTE[3];
    let now = s
        .iter()
        .min_by(|x, y| (x.t - instant).abs().total_cmp(&(y.t - instant).abs()))
        .copied()
        .expect("samples");
    let upto: Vec<&Sample> = s.iter().filter(|x| x.t <= instant + 1e-9).collect();
    let xy = |p: V| (p[0], p[1]);

    let world = GeometryChart::new("(1) World frame", "x [m]", "y [m]")
        .series(Series::new("UAV A", upto.iter().map(|x| xy(x.pa))).color(a_col))
        .series(Series::new("UAV B", upto.iter().map(|x| xy(x.pb))).color(b_col))
        .circle(
            Circle::new(xy(now.pa), 10.0)
                .color(a_col)
                .label("sphere r = 10"),
        )
        .circle(
            Circle::new(xy(now.pa), 15.0)
                .color(a_col)
                .dashed()
                .label("r + r_clear"),
        )
        .circle(Circle::new(xy(now.pb), 10.0).color(b_col))
        .circle(Circle::new(xy(now.pb), 15.0).color(b_col).dashed())
        .marker(Marker::new(xy(s[0].pa)).color(a_col).label("A start"))
        .marker(Marker::new(xy(s[0].pb)).color(b_col).label("B start"))
        .arrow(
            Arrow::new(xy(now.pa), {
                let p = xy(now.pa);
                (p.0 + now.va[0] * 2.0, p.1 + now.va[1] * 2.0)
            })
            .color(a_col),
        );

    let rel: Vec<(f64, f64)> = upto.iter().map(|x| xy(sub(x.pa, x.pb))).collect();
    let b_frame = GeometryChart::new("(2) A in B's frame", "x_B [m]", "y_B [m]")
        .series(Series::new("A rel. B", rel.clone()).color(a_col))
        .circle(
            Circle::new((0.0, 0.0), 20.0)
                .color(b_col)
                .label("r_A + r_B = 20"),
        )
        .circle(
            Circle::new((0.0, 0.0), 25.0)
                .color(b_col)
                .dashed()
                .label("R = 25"),
        )
        .marker(
            Marker::new((0.0, 0.0))
                .color(b_col)
                .shape(MarkerShape::Cross)
                .label("B"),
        );

    let rv: Vec<(f64, f64)> = upto.iter().map(|x| xy(sub(x.va, x.vb))).collect();
    let rel_v = GeometryChart::new("(3) Relative velocity", "v_x [m/s]", "v_y [m/s]")
        .series(Series::new("v_A − v_B", rv.clone()).color(PALETTE[2]))
        .arrow(Arrow::new((0.0, 0.0), *rv.last().unwrap_or(&(0.0, 0.0))).color(Rgb(50, 50, 50)))
        .marker(Marker::new((0.0, 0.0)).size(2.5));

    let t: Vec<f64> = s.iter().map(|x| x.t).collect();
    let series =
        |label: &str, f: &dyn Fn(&Sample) -> f64| Series::new(label, s.iter().map(|x| (x.t, f(x))));
    let d = |x: &Sample| len(sub(x.pa, x.pb));
    let vr = |x: &Sample| {
        let p = sub(x.pa, x.pb);
        dot(p, sub(x.va, x.vb)) / len(p)
    };
    let vt = |x: &Sample| {
        let p = sub(x.pa, x.pb);
        len(cross(p, sub(x.va, x.vb))) / len(p)
    };
    let psi = |x: &Sample| {
        let p = sub(x.pa, x.pb);
        let v = sub(x.va, x.vb);
        (-dot(v, p) / (len(v) * len(p)))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    let psi_miss = |x: &Sample| {
        let dd = d(x);
        if dd > 25.0 {
            (25.0 / dd).asin().to_degrees()
        } else {
            90.0
        }
    };
    let activation = s.iter().find(|x| x.u != 0.0).map(|x| x.t);
    let act_line = |c: TimeSeriesChart| match activation {
        Some(ta) => c.ref_line(RefLine::vertical(ta, "activation")),
        None => c,
    };
    let t_end = *t.last().unwrap_or(&0.0);
    let now_line = RefLine::vertical(instant, "");

    let mut fig = Figure::with_grid(
        format!("Side encounter, gain 1 — t = {instant:.1} s (synthetic demo data)"),
        4,
        5,
    );
    fig.place(world, Cell::span(0, 0, 2, 2))
        .place(b_frame, Cell::span(0, 2, 2, 2))
        .place(rel_v, Cell::at(0, 4));
    fig.push(act_line(
        TimeSeriesChart::new("(4) Distance", "t [s]", "d [m]")
            .series(series("d", &d))
            .ref_line(RefLine::horizontal(20.0, "hit: r_A + r_B"))
            .ref_line(now_line.clone()),
    ));
    fig.push(
        TimeSeriesChart::new("(5) Speed", "t [s]", "|v| [m/s]")
            .series(series("UAV A", &|x| len(x.va)))
            .series(series("UAV B", &|x| len(x.vb)).dashed())
            .x_range(0.0, t_end),
    );
    fig.push(act_line(
        TimeSeriesChart::new("(6) Radial velocity", "t [s]", "v_r [m/s]")
            .series(series("v_r", &vr))
            .ref_line(RefLine::horizontal(0.0, "")),
    ));
    fig.push(
        TimeSeriesChart::new("(7) Tangential velocity", "t [s]", "v_t [m/s]")
            .series(series("v_t", &vt)),
    );
    fig.push(act_line(
        TimeSeriesChart::new("(8) Acceleration", "t [s]", "|dv/dt| [m/s²]")
            .series(series("UAV A", &|x| x.acc))
            .series(series("UAV B", &|_| 0.0).dashed()),
    ));
    fig.push(
        TimeSeriesChart::new("(9) Estimated time to collision", "t [s]", "ETC [s]")
            .series(series("ETC", &|x| {
                let r = vr(x);
                if r < 0.0 {
                    -d(x) / r
                } else {
                    f64::INFINITY
                }
            }))
            .include_zero(),
    );
    fig.push(
        TimeSeriesChart::new("(10) Encounter angle", "t [s]", "ψ [deg]")
            .series(series("ψ", &psi))
            .series(series("ψ_miss", &psi_miss).dashed()),
    );
    fig.push(
        TimeSeriesChart::new("(11) Miss angle", "t [s]", "ψ_miss [deg]")
            .series(series("ψ_miss", &psi_miss)),
    );
    fig.push(
        TimeSeriesChart::new("(12) Threat state", "t [s]", "ξ [−]")
            .series(series("ξ", &|x| {
                let m = psi_miss(x);
                ((psi(x) - m) / m).clamp(-1.0, 5.0)
            }))
            .ref_line(RefLine::horizontal(0.0, "")),
    );
    fig.push(act_line(
        TimeSeriesChart::new("(13) Controller output", "t [s]", "u [rad/s]")
            .series(series("u", &|x| x.u)),
    ));
    let _ = t;
    fig
}

fn view3d(s: &[Sample]) -> Figure {
    let a_col = PALETTE[0];
    let b_col = PALETTE[3];
    let p3 = |p: V| (p[0], p[1], p[2]);
    let closest = s
        .iter()
        .min_by(|x, y| len(sub(x.pa, x.pb)).total_cmp(&len(sub(y.pa, y.pb))))
        .copied()
        .expect("samples");
    let view = View3d::new(
        "A right of and above B's path (synthetic)",
        "x [m]",
        "y [m]",
        "z [m]",
    )
    .path(Series3::new("UAV A", s.iter().map(|x| p3(x.pa))).color(a_col))
    .path(Series3::new("UAV B", s.iter().map(|x| p3(x.pb))).color(b_col))
    .sphere(
        Sphere::new(p3(closest.pb), 20.0)
            .color(b_col)
            .label("r_A + r_B"),
    )
    .sphere(
        Sphere::new(p3(closest.pb), 25.0)
            .color(b_col)
            .dashed()
            .rings(false)
            .label("R"),
    )
    .marker(Marker3::new(p3(s[0].pa)).color(a_col).label("A start"))
    .marker(Marker3::new(p3(s[0].pb)).color(b_col).label("B start"))
    .marker(
        Marker3::new(p3(closest.pa))
            .color(a_col)
            .shape(MarkerShape::Diamond),
    );
    let mut fig = Figure::new("");
    fig.push(view);
    fig
}

fn bars() -> Figure {
    let cases: Vec<String> = (1..=8).map(|i| format!("case {i}")).collect();
    let defl_a = [12.4, 8.1, 6.9, 11.8, 12.4, 13.0, 31.5, 14.2];
    let defl_b = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 14.0];
    let cost_a = [0.9, 4.6, 11.3, 1.1, 0.9, 1.2, 3.8, 1.0];
    let cost_b = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.95];
    let ke_a = [-0.35, -1.2, -2.4, 0.2, -0.35, 0.4, -3.1, -0.4];
    let ke_b = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.38];
    let mut fig = Figure::with_grid("Per-case metrics (synthetic)", 1, 3);
    fig.push(
        BarChart::new("Trajectory deflection", "", "deflection_deg [deg]")
            .categories(cases.clone())
            .group(BarGroup::new("UAV A", defl_a))
            .group(BarGroup::new("UAV B", defl_b)),
    )
    .push(
        BarChart::new("Controller cost", "", "control_cost [rad²/s]")
            .categories(cases.clone())
            .group(BarGroup::new("UAV A", cost_a))
            .group(BarGroup::new("UAV B", cost_b)),
    )
    .push(
        BarChart::new("Kinetic energy change", "", "ke_change [m²/s²]")
            .categories(cases)
            .group(BarGroup::new("UAV A", ke_a))
            .group(BarGroup::new("UAV B", ke_b)),
    );
    fig
}

fn heatmaps() -> Figure {
    // A toy P(violation) over approach bearing × designed miss distance:
    // high for small misses, lower from the side; the last column is empty.
    let bearing: Vec<f64> = (0..=12).map(|i| i as f64 * 30.0).collect();
    let miss: Vec<f64> = (0..=10).map(|i| i as f64 * 5.0).collect();
    let p = |ix: usize, iy: usize| {
        if ix == 11 && iy >= 7 {
            return f64::NAN;
        }
        let b = (ix as f64 + 0.5) * 30.0_f64.to_radians();
        let m = (iy as f64 + 0.5) * 5.0;
        let edge = 25.0 + 8.0 * b.cos();
        1.0 / (1.0 + ((m - edge) / 3.0).exp())
    };
    let coarse = HeatmapChart::new(
        "P(clearance violation)",
        "approach bearing [deg]",
        "miss distance [m]",
    )
    .grid_fn(bearing, miss, p)
    .value_range(0.0, 1.0)
    .colorbar_label("P(violation) [-]")
    .cell_text(2);
    let x: Vec<f64> = (0..=60).map(|i| -30.0 + i as f64).collect();
    let y: Vec<f64> = (0..=40).map(|i| -20.0 + i as f64).collect();
    let fine = HeatmapChart::new("Separation field (auto range)", "x [m]", "y [m]")
        .grid_fn(x, y, |ix, iy| {
            let (px, py) = (ix as f64 - 29.5, iy as f64 - 19.5);
            (px * px + 4.0 * py * py).sqrt() + 4.0 * (px * 0.2).sin()
        })
        .colorbar_label("d [m]");
    let mut fig = Figure::with_grid("Heat maps (synthetic)", 1, 2);
    fig.push(coarse).push(fine);
    fig
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/evade-plot-demo"));
    std::fs::create_dir_all(&dir)?;

    let side = simulate(
        [0.0, -46.0, 0.0],
        [0.0, 6.0, 0.0],
        [-46.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        1.0,
        30.0,
        0.001,
    );
    let fig = composite(&side, 12.0);
    fig.write_png(dir.join("composite.png"), 2500, 2000)?;
    fig.write_svg(dir.join("composite.svg"), 2500, 2000)?;

    let out_of_plane = simulate(
        [5.0, -46.0, 5.0],
        [0.0, 6.0, 0.0],
        [-46.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        0.3,
        16.0,
        0.001,
    );
    let fig = view3d(&out_of_plane);
    fig.write_png(dir.join("view3d.png"), 1200, 1000)?;
    fig.write_svg(dir.join("view3d.svg"), 1200, 1000)?;

    let fig = bars();
    fig.write_png(dir.join("bars.png"), 1800, 600)?;
    fig.write_svg(dir.join("bars.svg"), 1800, 600)?;

    let fig = heatmaps();
    fig.write_png(dir.join("heatmap.png"), 1800, 700)?;
    fig.write_svg(dir.join("heatmap.svg"), 1800, 700)?;

    println!("wrote the demo figures to {}", dir.display());
    Ok(())
}
