//! The figures of MODEL §8, from recorded runs.

use crate::ReportError;
use evade_plot::{
    palette, Arrow, BarChart, BarGroup, Camera, Cell, Circle, Figure, GeometryChart, Marker,
    Marker3, MarkerShape, Note, Panel, RefLine, Rgb, Series, Series3, Sphere, Style,
    TimeSeriesChart, View3d,
};
use evade_sim::{PairSample, Run, VehicleSample};
use std::path::{Path, PathBuf};

/// Runs drawn together, each with its legend label (e.g. "case 1").
pub struct Group<'a> {
    /// Title of the group ("side encounter, gains 1, 10, 50").
    pub title: String,
    /// File-name stem ("cases_1-3").
    pub stem: String,
    /// The runs and their labels.
    pub runs: Vec<(String, &'a Run)>,
    /// The length unit of the axes: "units" for the paper's unit-free
    /// cases, "m" for scenario files (MODEL §2).
    pub units: String,
}

/// A figure written to disk (PNG and SVG side by side).
#[derive(Clone, Debug, PartialEq)]
pub struct FigureFile {
    /// What the figure shows.
    pub caption: String,
    /// The paper's figure it corresponds to (empty when it has none).
    pub paper: String,
    /// The PNG, relative to the output directory.
    pub png: PathBuf,
    /// The SVG, relative to the output directory.
    pub svg: PathBuf,
    /// Pixel size of the PNG.
    pub size: (u32, u32),
}

pub(crate) fn write(
    dir: &Path,
    name: &str,
    caption: String,
    fig: &Figure,
    size: (u32, u32),
) -> Result<FigureFile, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let png = PathBuf::from(format!("{name}.png"));
    let svg = PathBuf::from(format!("{name}.svg"));
    let err = |e| ReportError::Plot {
        name: name.to_string(),
        source: e,
    };
    fig.write_png(dir.join(&png), size.0, size.1).map_err(err)?;
    fig.write_svg(dir.join(&svg), size.0, size.1).map_err(err)?;
    Ok(FigureFile {
        caption,
        paper: String::new(),
        png,
        svg,
        size,
    })
}

/// Colour of the reference geometry (spheres around B, the origin).
const GREY: Rgb = Rgb(70, 70, 70);
/// The hit sphere r_A + r_B and its line: solid dark red.
const HIT: Rgb = Rgb(185, 30, 30);

/// The hit line or circle: solid dark red.
fn hit_style() -> Style {
    Style::solid().color(HIT).width(1.8)
}

/// The protected radius R: dashed dark grey.
fn protected_style() -> Style {
    Style::dashed().color(GREY).width(1.8)
}

/// The line of run `k` of a group: colour by run, and solid, dashed, dotted
/// in turn, so that runs drawn on top of each other stay visible.
fn run_style(k: usize) -> Style {
    let s = Style::solid().color(palette(k)).width(2.4);
    match k % 3 {
        0 => s,
        1 => s.dash(evade_plot::Dash::Dashed),
        _ => s.dash(evade_plot::Dash::Dotted).width(2.8),
    }
}

fn xy(v: evade_core::DVec3) -> (f64, f64) {
    (v.x, v.y)
}

fn xyz(v: evade_core::DVec3) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

fn upto<T>(s: &[T], t: f64, time: impl Fn(&T) -> f64) -> &[T] {
    let n = s.partition_point(|x| time(x) <= t + 1e-9);
    &s[..n.max(1).min(s.len())]
}

fn at<T>(s: &[T], t: f64, time: impl Fn(&T) -> f64) -> Option<&T> {
    upto(s, t, time).last()
}

/// Radii r_A, r_B and R = r_A + r_B + clearance of a run (MODEL §2).
fn radii(run: &Run) -> (f64, f64, f64) {
    let (ra, rb) = (
        run.scenario.vehicles[0].radius,
        run.scenario.vehicles[1].radius,
    );
    (ra, rb, ra + rb + run.scenario.law.clearance)
}

/// A labelled line that is only a legend entry (the items it explains are
/// drawn in each run's colour).
fn key(label: impl Into<String>, style: Style) -> Series {
    Series::new(label, []).style(style)
}

/// The ten instants of a group's composites, as the paper's Figures 13–22
/// show ten: the start, every run's activation and closest approach, the
/// end, and between them instants spread over the encounter (from the
/// first activation to as long again after the last closest approach),
/// each as far as possible from the others. Events carry their name.
pub fn instants(group: &Group) -> Vec<(f64, String)> {
    let end = group
        .runs
        .iter()
        .map(|(_, r)| r.scenario.sim.t_end)
        .fold(0.0, f64::max);
    let mut events: Vec<(f64, String)> = vec![(0.0, "start".into())];
    for (label, r) in &group.runs {
        if let Some(p) = r.pairs.first() {
            if let Some(a) = p.activation_time {
                events.push((a, format!("activation, {label}")));
            }
            events.push((p.t_min_separation, format!("closest approach, {label}")));
        }
    }
    events.push((end, "end".into()));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Events within 0.05 s are one instant with both names.
    let mut out: Vec<(f64, String)> = Vec::new();
    for (t, name) in events {
        match out.last_mut() {
            Some(last) if (t - last.0).abs() < 0.05 => {
                if !last.1.contains(&name) {
                    last.1 = format!("{}; {name}", last.1);
                }
            }
            _ => out.push((t, name)),
        }
    }
    let first = out
        .iter()
        .map(|e| e.0)
        .filter(|&t| t > 0.0)
        .fold(end, f64::min);
    let last = out
        .iter()
        .map(|e| e.0)
        .filter(|&t| t < end)
        .fold(0.0, f64::max);
    let (lo, hi) = (first, (last + (last - first).max(1.0)).min(end));
    while out.len() < 10 && hi > lo {
        let candidates = (0..=200).map(|i| lo + (hi - lo) * i as f64 / 200.0);
        let gap = |t: f64| {
            out.iter()
                .map(|e| (e.0 - t).abs())
                .fold(f64::INFINITY, f64::min)
        };
        let best = candidates.max_by(|a, b| gap(*a).total_cmp(&gap(*b)));
        match best {
            Some(t) if gap(t) > 0.05 => out.push(((t * 10.0).round() / 10.0, String::new())),
            _ => break,
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out.truncate(10);
    out
}

/// The 13-panel composite of MODEL §8 for a group of runs overlaid, at time
/// `t` (the time series are drawn up to `t` on the whole time axis);
/// `event` names what happens at `t` (may be empty).
pub fn composite(group: &Group, t: f64, event: &str) -> Figure {
    let u = &group.units;
    let t_end = group
        .runs
        .iter()
        .map(|(_, r)| r.scenario.sim.t_end)
        .fold(0.0, f64::max);
    let len = |s: &str| format!("{s} [{u}]");
    let mut world = GeometryChart::new("(1) World frame (top view)", len("x"), len("y"));
    let mut b_frame = GeometryChart::new("(2) A in B's frame", len("x − x_B"), len("y − y_B"));
    let mut rel_v = GeometryChart::new(
        "(3) Relative velocity in B's frame",
        format!("v_x [{u}/s]"),
        format!("v_y [{u}/s]"),
    );
    let mut charts: Vec<TimeSeriesChart> = [
        ("(4) Distance", len("d")),
        ("(5) Relative speed", format!("|v| [{u}/s]")),
        ("(6) Radial speed", format!("v_r [{u}/s]")),
        ("(7) Tangential speed", format!("v_t [{u}/s]")),
        ("(8) Relative acceleration", format!("|dv/dt| [{u}/s²]")),
        ("(9) Estimated time to collide", "ETC [s]".into()),
        ("(10) Encounter angle", "ψ [deg]".into()),
        ("(11) Miss angle", "ψ_miss [deg]".into()),
        ("(12) Threat state", "ξ [rad/s]".into()),
        ("(13) Controller output", "u [rad/s]".into()),
    ]
    .into_iter()
    .map(|(title, y)| TimeSeriesChart::new(title, "t [s]", y).x_range(0.0, t_end))
    .collect();
    let mut etc_cap: f64 = 0.0;
    let clearance = group.runs[0].1.scenario.law.clearance;
    world = world
        .series(key(
            "forbidden sphere r_i",
            Style::solid().color(GREY).width(1.5),
        ))
        .series(key(
            "r_i + r_clear/2 (touch when d = R)",
            Style::dashed().color(GREY).width(1.5),
        ));
    for (k, (label, run)) in group.runs.iter().enumerate() {
        let c = palette(k);
        let (va, vb) = (&run.vehicle_series[0], &run.vehicle_series[1]);
        let pair = run.pair(0, 1).unwrap_or(&[]);
        let (ra, rb, big_r) = radii(run);
        let (a_now, b_now, p_now) = (
            upto(va, t, |s| s.t),
            upto(vb, t, |s| s.t),
            upto(pair, t, |s| s.t),
        );
        // A solid, B dashed (the reading key says so): one entry per case.
        world = world
            .series(Series::new(label.clone(), a_now.iter().map(|s| xy(s.position))).color(c))
            .series(
                Series::new("", b_now.iter().map(|s| xy(s.position)))
                    .color(c)
                    .dashed(),
            )
            .marker(Marker::new(xy(va[0].position)).color(c))
            .marker(
                Marker::new(xy(vb[0].position))
                    .color(c)
                    .shape(MarkerShape::Square),
            );
        if let (Some(a), Some(b)) = (a_now.last(), b_now.last()) {
            // Around each vehicle its forbidden sphere and the sphere of half
            // the clearance more: the dashed circles touch exactly at d = R.
            for (p, r) in [(a.position, ra), (b.position, rb)] {
                world = world
                    .circle(Circle::new(xy(p), r).color(c))
                    .circle(Circle::new(xy(p), r + 0.5 * clearance).color(c).dashed());
            }
        }
        b_frame = b_frame.series(
            Series::new(label.clone(), p_now.iter().map(|s| xy(s.relative_position)))
                .style(run_style(k)),
        );
        rel_v = rel_v.series(
            Series::new(label.clone(), p_now.iter().map(|s| xy(s.relative_velocity)))
                .style(run_style(k)),
        );
        if let Some(p) = p_now.last() {
            b_frame = b_frame.marker(
                Marker::new(xy(p.relative_position))
                    .color(c)
                    .shape(MarkerShape::Diamond),
            );
            rel_v = rel_v.arrow(Arrow::new((0.0, 0.0), xy(p.relative_velocity)).color(c));
        }
        if k == 0 {
            b_frame = b_frame
                .circle(
                    Circle::new((0.0, 0.0), ra + rb)
                        .style(hit_style())
                        .label(format!("hit: r_A + r_B = {}", ra + rb)),
                )
                .circle(
                    Circle::new((0.0, 0.0), big_r)
                        .style(protected_style())
                        .label(format!("R = {big_r}")),
                )
                .marker(
                    Marker::new((0.0, 0.0))
                        .color(GREY)
                        .shape(MarkerShape::Cross)
                        .label("B"),
                );
            rel_v = rel_v
                .series(key(
                    "v at this instant (arrows)",
                    Style::solid().color(GREY).width(2.0),
                ))
                .marker(
                    Marker::new((0.0, 0.0))
                        .color(GREY)
                        .shape(MarkerShape::Cross),
                );
            charts[0] = std::mem::replace(&mut charts[0], TimeSeriesChart::new("", "", ""))
                .ref_line(
                    RefLine::horizontal(ra + rb, format!("hit: r_A + r_B = {}", ra + rb))
                        .style(hit_style()),
                )
                .ref_line(
                    RefLine::horizontal(big_r, format!("R = {big_r}")).style(protected_style()),
                )
                .include_zero();
        }
        etc_cap = etc_cap.max(
            pair.first()
                .map(|s| s.time_to_collide_s)
                .filter(|x| x.is_finite())
                .unwrap_or(0.0),
        );
        let f: [&dyn Fn(&PairSample) -> f64; 9] = [
            &|s| s.distance,
            &|s| s.speed,
            &|s| s.radial_speed,
            &|s| s.tangential_speed,
            &|s| s.relative_acceleration.length(),
            &|s| s.time_to_collide_s,
            &|s| s.encounter_angle.to_degrees(),
            &|s| s.miss_angle.to_degrees(),
            &|s| s.threat_state,
        ];
        for (i, g) in f.iter().enumerate() {
            let ch = std::mem::replace(&mut charts[i], TimeSeriesChart::new("", "", ""));
            charts[i] = ch.series(
                Series::new(label.clone(), p_now.iter().map(|s| (s.t, g(s)))).style(run_style(k)),
            );
        }
        // Every vehicle that evades: A in the run's style, B dotted.
        for (i, v) in [va, vb].into_iter().enumerate() {
            if i == 1 && run.scenario.vehicles[1].gain == 0.0 {
                continue;
            }
            let name = &run.scenario.vehicles[i].name;
            let style = if i == 0 {
                run_style(k)
            } else {
                Style::dotted().color(c).width(3.4)
            };
            let now = upto(v, t, |s| s.t);
            let ch = std::mem::replace(&mut charts[9], TimeSeriesChart::new("", "", ""));
            charts[9] = ch.series(
                Series::new(
                    format!("{label}: {name}"),
                    now.iter().map(|s: &VehicleSample| (s.t, s.rate)),
                )
                .style(style),
            );
        }
    }
    charts[5] = std::mem::replace(&mut charts[5], TimeSeriesChart::new("", "", ""))
        .y_range(0.0, (etc_cap * 1.5).max(1.0));
    // |v| is constant to 1e-6 in relative actuation: show it against zero.
    charts[1] = std::mem::replace(&mut charts[1], TimeSeriesChart::new("", "", "")).include_zero();
    let title = if event.is_empty() {
        format!("{} — t = {t:.1} s", group.title)
    } else {
        format!("{} — t = {t:.1} s ({event})", group.title)
    };
    let mut fig = Figure::with_grid(title, 4, 5);
    fig.font_scale(1.45)
        .place(world, Cell::span(0, 0, 2, 2))
        .place(b_frame, Cell::span(0, 2, 2, 2))
        .place(rel_v, Cell::at(0, 4));
    let mut charts = charts.into_iter();
    if let Some(d) = charts.next() {
        fig.place(d.ref_line(instant_line(t)), Cell::at(1, 4));
    }
    for c in charts {
        fig.push(c.ref_line(instant_line(t)));
    }
    let colours: Vec<String> = group
        .runs
        .iter()
        .enumerate()
        .map(|(k, (l, _))| {
            format!(
                "{l}: {} {}",
                colour_name(k),
                ["solid", "dashed", "dotted"][k % 3]
            )
        })
        .collect();
    fig.place(
        Note::new(
            "How to read it",
            [
                format!("Colours and line styles: {}.", colours.join("; ")),
                "World frame: A solid, B dashed; circles start, squares B's start.".to_string(),
                "Dotted vertical line: this instant. Panel 13: B dotted when it evades too."
                    .to_string(),
                format!("Lengths in {u} (the paper's cases are unit-free)."),
            ],
        ),
        Cell::at(3, 4),
    );
    fig
}

fn instant_line(t: f64) -> RefLine {
    RefLine::vertical(t, "").style(Style::dotted().color(Rgb(60, 60, 60)).width(1.5))
}

/// The name of palette colour `k`, for the reading notes.
fn colour_name(k: usize) -> &'static str {
    [
        "blue", "orange", "green", "red", "purple", "brown", "pink", "grey", "olive", "cyan",
    ][k % 10]
}

/// Time series of the ordered pair (`from`, `to`) for every run of a group:
/// distance, relative speed, radial and tangential speed, relative
/// acceleration, ETC, encounter and miss angles, threat state, command and
/// controller cost of `from`.
pub fn pair_series(group: &Group, from: usize, to: usize) -> Figure {
    let u = &group.units;
    let first = group.runs[0].1;
    let name = |i: usize| first.scenario.vehicles[i].name.clone();
    let (a, b) = (name(from), name(to));
    let mut charts: Vec<TimeSeriesChart> = [
        ("Distance".to_string(), format!("d [{u}]")),
        ("Relative speed".into(), format!("|v| [{u}/s]")),
        ("Radial speed".into(), format!("v_r [{u}/s]")),
        ("Tangential speed".into(), format!("v_t [{u}/s]")),
        ("Relative acceleration".into(), format!("|dv/dt| [{u}/s²]")),
        ("Estimated time to collide".into(), "ETC [s]".into()),
        ("Encounter angle".into(), "ψ [deg]".into()),
        ("Miss angle".into(), "ψ_miss [deg]".into()),
        ("Threat state".into(), "ξ [rad/s]".into()),
        (format!("Controller output of {a}"), "u [rad/s]".into()),
        (format!("Controller cost of {a}"), "∫u² dt [rad²/s]".into()),
    ]
    .into_iter()
    .map(|(t, y)| TimeSeriesChart::new(t, "t [s]", y))
    .collect();
    let mut etc_cap: f64 = 1.0;
    for (k, (label, run)) in group.runs.iter().enumerate() {
        let s = run.pair(from, to).unwrap_or(&[]);
        let v = &run.vehicle_series[from];
        let f: [&dyn Fn(&PairSample) -> f64; 9] = [
            &|x| x.distance,
            &|x| x.speed,
            &|x| x.radial_speed,
            &|x| x.tangential_speed,
            &|x| x.relative_acceleration.length(),
            &|x| x.time_to_collide_s,
            &|x| x.encounter_angle.to_degrees(),
            &|x| x.miss_angle.to_degrees(),
            &|x| x.threat_state,
        ];
        let mut put = |i: usize, points: Vec<(f64, f64)>| {
            let ch = std::mem::replace(&mut charts[i], TimeSeriesChart::new("", "", ""));
            charts[i] = ch.series(Series::new(label.clone(), points).style(run_style(k)));
        };
        for (i, g) in f.iter().enumerate() {
            put(i, s.iter().map(|x| (x.t, g(x))).collect());
        }
        put(9, v.iter().map(|x| (x.t, x.rate)).collect());
        put(10, v.iter().map(|x| (x.t, x.control_cost)).collect());
        etc_cap = etc_cap.max(
            s.first()
                .map(|x| x.time_to_collide_s)
                .filter(|x| x.is_finite())
                .unwrap_or(0.0),
        );
    }
    let (ra, rb, big_r) = radii(first);
    charts[0] = std::mem::replace(&mut charts[0], TimeSeriesChart::new("", "", ""))
        .ref_line(
            RefLine::horizontal(ra + rb, format!("hit: r_A + r_B = {}", ra + rb))
                .style(hit_style()),
        )
        .ref_line(RefLine::horizontal(big_r, format!("R = {big_r}")).style(protected_style()))
        .include_zero();
    charts[5] = std::mem::replace(&mut charts[5], TimeSeriesChart::new("", "", ""))
        .y_range(0.0, etc_cap * 1.5);
    charts[1] = std::mem::replace(&mut charts[1], TimeSeriesChart::new("", "", "")).include_zero();
    let mut fig = Figure::with_grid(format!("{} — {a} relative to {b}", group.title), 3, 4);
    fig.font_scale(1.2);
    for c in charts {
        fig.push(c);
    }
    let styles: Vec<String> = group
        .runs
        .iter()
        .enumerate()
        .map(|(k, (l, _))| {
            format!(
                "{l} {} {}",
                colour_name(k),
                ["solid", "dashed", "dotted"][k % 3]
            )
        })
        .collect();
    fig.push(Note::new(
        "How to read it",
        [
            format!("{}.", styles.join(", ")),
            format!("r = p_{a} − p_{b}: {a} seen from {b}. ETC is shown up to 1.5 times its first value; it is undefined (a gap) while not closing."),
        ],
    ));
    fig
}

/// Whether every position of every run lies in the plane z = 0 (to 1e-9 of
/// the extent): the side view and the 3D views are then flat.
fn planar(group: &Group) -> bool {
    group.runs.iter().all(|(_, r)| {
        r.vehicle_series
            .iter()
            .flatten()
            .all(|s| s.position.z.abs() <= 1e-9 * (1.0 + s.position.length()))
    })
}

/// Trajectories of a group: world frame and B's frame, 2D top views and 3D
/// views, and the velocity evolution of A in B's frame. When every run stays
/// in the plane z = 0, the side and 3D views (which would be flat) give way
/// to the heading and speed of each vehicle and the distance over time.
pub fn trajectories(group: &Group) -> Figure {
    let u = &group.units;
    let len = |s: &str| format!("{s} [{u}]");
    let mut world = GeometryChart::new("World frame, top view", len("x"), len("y"));
    let mut side = GeometryChart::new("World frame, side view", len("y"), len("z"));
    let mut b2 = GeometryChart::new("A in B's frame, top view", len("x − x_B"), len("y − y_B"));
    let mut hodo = GeometryChart::new(
        "Velocity of A in B's frame",
        format!("v_x [{u}/s]"),
        format!("v_y [{u}/s]"),
    );
    let mut w3 = View3d::new("World frame, 3D", len("x"), len("y"), len("z"));
    let mut b3 = View3d::new(
        "A in B's frame, 3D",
        len("x − x_B"),
        len("y − y_B"),
        len("z − z_B"),
    );
    let mut heading = TimeSeriesChart::new(
        "Heading of each vehicle",
        "t [s]",
        "heading, clockwise from north [deg]",
    );
    let mut speed =
        TimeSeriesChart::new("Speed of each vehicle", "t [s]", format!("|v_i| [{u}/s]"))
            .include_zero();
    let mut dist = TimeSeriesChart::new("Distance", "t [s]", len("d")).include_zero();
    w3 = w3.path(key3(
        "sphere r_A + r_B around B at closest approach, in each case's colour",
    ));
    for (k, (label, run)) in group.runs.iter().enumerate() {
        let c = palette(k);
        let (va, vb) = (&run.vehicle_series[0], &run.vehicle_series[1]);
        let pair = run.pair(0, 1).unwrap_or(&[]);
        let (ra, rb, big_r) = radii(run);
        let t_min = run.pairs.first().map(|p| p.t_min_separation).unwrap_or(0.0);
        world = world
            .series(Series::new(format!("{label}: A"), va.iter().map(|s| xy(s.position))).color(c))
            .series(
                Series::new(format!("{label}: B"), vb.iter().map(|s| xy(s.position)))
                    .color(c)
                    .dashed(),
            )
            .marker(Marker::new(xy(va[0].position)).color(c));
        side = side
            .series(
                Series::new(
                    format!("{label}: A"),
                    va.iter().map(|s| (s.position.y, s.position.z)),
                )
                .color(c),
            )
            .series(
                Series::new(
                    String::new(),
                    vb.iter().map(|s| (s.position.y, s.position.z)),
                )
                .color(c)
                .dashed(),
            );
        for (i, v) in [va, vb].into_iter().enumerate() {
            let name = &run.scenario.vehicles[i].name;
            let style = if i == 0 {
                run_style(k)
            } else {
                Style::dotted().color(c).width(3.0)
            };
            // Heading clockwise from north (y), unwrapped to stay continuous.
            let mut prev: Option<f64> = None;
            let h: Vec<(f64, f64)> = v
                .iter()
                .map(|s| {
                    let mut a = libm::atan2(s.velocity.x, s.velocity.y).to_degrees();
                    if let Some(p) = prev {
                        a += 360.0 * ((p - a) / 360.0).round();
                    }
                    prev = Some(a);
                    (s.t, a)
                })
                .collect();
            heading = heading.series(Series::new(format!("{label}: {name}"), h).style(style));
            speed = speed.series(
                Series::new(
                    format!("{label}: {name}"),
                    v.iter().map(|s| (s.t, s.velocity.length())),
                )
                .style(style),
            );
        }
        dist = dist.series(
            Series::new(label.clone(), pair.iter().map(|s| (s.t, s.distance))).style(run_style(k)),
        );
        if let (Some(a), Some(b)) = (at(va, t_min, |s| s.t), at(vb, t_min, |s| s.t)) {
            world = world
                .circle(Circle::new(xy(a.position), ra).color(c))
                .circle(Circle::new(xy(b.position), rb).color(c));
            w3 = w3
                .sphere(Sphere::new(xyz(b.position), ra + rb).color(c).rings(k == 0))
                .marker(
                    Marker3::new(xyz(a.position))
                        .color(c)
                        .shape(MarkerShape::Diamond),
                );
        }
        b2 = b2.series(
            Series::new(label.clone(), pair.iter().map(|s| xy(s.relative_position)))
                .style(run_style(k)),
        );
        hodo = hodo.series(
            Series::new(label.clone(), pair.iter().map(|s| xy(s.relative_velocity)))
                .style(run_style(k)),
        );
        w3 = w3
            .path(Series3::new(format!("{label}: A"), va.iter().map(|s| xyz(s.position))).color(c))
            .path(
                Series3::new(String::new(), vb.iter().map(|s| xyz(s.position)))
                    .color(c)
                    .dashed(),
            );
        b3 = b3.path(
            Series3::new(label.clone(), pair.iter().map(|s| xyz(s.relative_position))).color(c),
        );
        if k == 0 {
            b2 = b2
                .circle(
                    Circle::new((0.0, 0.0), ra + rb)
                        .style(hit_style())
                        .label("hit: r_A + r_B"),
                )
                .circle(
                    Circle::new((0.0, 0.0), big_r)
                        .style(protected_style())
                        .label("R"),
                )
                .marker(
                    Marker::new((0.0, 0.0))
                        .color(GREY)
                        .shape(MarkerShape::Cross)
                        .label("B"),
                );
            b3 = b3
                .sphere(
                    Sphere::new((0.0, 0.0, 0.0), ra + rb)
                        .color(HIT)
                        .label("hit: r_A + r_B"),
                )
                .sphere(
                    Sphere::new((0.0, 0.0, 0.0), big_r)
                        .style(protected_style())
                        .rings(false)
                        .label("R"),
                );
            hodo = hodo.marker(
                Marker::new((0.0, 0.0))
                    .color(GREY)
                    .shape(MarkerShape::Cross),
            );
            dist = dist
                .ref_line(RefLine::horizontal(ra + rb, "hit: r_A + r_B").style(hit_style()))
                .ref_line(RefLine::horizontal(big_r, "R").style(protected_style()));
        }
    }
    let camera = Camera {
        azimuth_deg: -60.0,
        elevation_deg: 25.0,
    };
    let mut fig = Figure::with_grid(format!("{} — trajectories", group.title), 2, 3);
    fig.font_scale(1.2);
    fig.push(world).push(b2).push(hodo);
    if planar(group) {
        fig.subtitle("All motion is in the plane z = 0: the side view and the 3D views would be flat; heading, speed and distance take their place.");
        fig.push(heading).push(speed).push(dist);
    } else {
        fig.push(w3.camera(camera))
            .push(b3.camera(camera))
            .push(side);
    }
    fig
}

/// A 3D path that is only a legend entry, grey.
fn key3(label: &str) -> Series3 {
    Series3::new(label, []).color(GREY)
}

/// The threat energy of MODEL §7 along the pair (A, B) of each run, from
/// the recorded samples: d̈ = (v_t² + r·a)/d from the relative acceleration,
/// ψ̇ recorded, ψ̈ by central differences of ψ̇. Terms singular at ψ = 0 are
/// left out (gaps), never drawn as numbers.
pub fn energy(group: &Group) -> Figure {
    use evade_core::energy::{gain_lower_bound, EncounterRates, EnergyGains, ThreatEnergy};
    let u = &group.units;
    let gains = EnergyGains::default();
    let mut charts: Vec<TimeSeriesChart> = [
        (
            "Radial potential EP_rad (eq. 53)",
            format!("k_EPr/d [1/{u}]"),
        ),
        (
            "Angular potential EP_ang (eq. 54)",
            "k_EPa(1/ψ − 1/ψ_miss) [1/rad]".into(),
        ),
        (
            "Radial kinetic EK_rad (eq. 61)",
            format!("½k_EKr ḋ²/d⁴ [1/({u}² s²)]"),
        ),
        (
            "Angular kinetic EK_ang (eq. 62)",
            "½k_EKa ψ̇²/ψ⁴ [1/(rad² s²)]".into(),
        ),
        (
            "Rate of the total energy (eq. 69)",
            "dE/dt (≤ 0: stable)".into(),
        ),
        (
            "Lower bound on k_CA (eq. 60)",
            "k_CA bound while A acts [-]".into(),
        ),
    ]
    .into_iter()
    .map(|(t, y)| TimeSeriesChart::new(t, "t [s]", y))
    .collect();
    let mut ranges: Vec<Vec<f64>> = vec![Vec::new(); charts.len()];
    for (k, (label, run)) in group.runs.iter().enumerate() {
        let s = run.pair(0, 1).unwrap_or(&[]);
        let mut rows: Vec<(f64, ThreatEnergy, Option<f64>)> = Vec::with_capacity(s.len());
        for (i, x) in s.iter().enumerate() {
            let psi_dd = match (i.checked_sub(1).and_then(|j| s.get(j)), s.get(i + 1)) {
                (Some(a), Some(b)) => match (a.encounter_angle_rate, b.encounter_angle_rate) {
                    (Some(wa), Some(wb)) if b.t > a.t => Some((wb - wa) / (b.t - a.t)),
                    _ => None,
                },
                _ => None,
            };
            let d_dd = (x.tangential_speed * x.tangential_speed
                + x.relative_position.dot(x.relative_acceleration))
                / x.distance;
            let state = EncounterRates {
                distance: x.distance,
                distance_rate: x.radial_speed,
                distance_accel: d_dd,
                encounter_angle: x.encounter_angle,
                encounter_angle_rate: x.encounter_angle_rate,
                encounter_angle_accel: psi_dd,
                miss_angle: x.miss_angle,
            };
            let bound = (x.rate > 0.0)
                .then(|| gain_lower_bound(&state, x.time_to_collide_s, &gains))
                .flatten();
            rows.push((x.t, ThreatEnergy::evaluate(&state, &gains), bound));
        }
        let cols: [&EnergyColumn; 6] = [
            &|e, _| e.potential_radial,
            &|e, _| e.potential_angular.unwrap_or(f64::NAN),
            &|e, _| e.kinetic_radial,
            &|e, _| e.kinetic_angular.unwrap_or(f64::NAN),
            &|e, _| e.total_rate().unwrap_or(f64::NAN),
            &|_, b| b.unwrap_or(f64::NAN),
        ];
        for (i, f) in cols.iter().enumerate() {
            let values: Vec<(f64, f64)> = rows.iter().map(|(t, e, b)| (*t, f(e, *b))).collect();
            ranges[i].extend(values.iter().map(|p| p.1).filter(|v| v.is_finite()));
            let ch = std::mem::replace(&mut charts[i], TimeSeriesChart::new("", "", ""));
            charts[i] = ch.series(Series::new(label.clone(), values).style(run_style(k)));
        }
    }
    // The switch-on of the law is a jump in ψ̇: ψ̈ (and so dE/dt) has a spike
    // there that would flatten everything else. Show the 1–99 % range; the
    // gain bound spans decades: a logarithmic axis.
    for (i, values) in ranges.iter_mut().enumerate().take(5) {
        if let Some((lo, hi)) = robust_range(values) {
            charts[i] =
                std::mem::replace(&mut charts[i], TimeSeriesChart::new("", "", "")).y_range(lo, hi);
        }
    }
    charts[5] = std::mem::replace(&mut charts[5], TimeSeriesChart::new("", "", "")).log_y();
    charts[1] = std::mem::replace(&mut charts[1], TimeSeriesChart::new("", "", "")).ref_line(
        RefLine::horizontal(0.0, "0: ψ = ψ_miss").style(Style::dotted().color(GREY).width(1.5)),
    );
    charts[4] = std::mem::replace(&mut charts[4], TimeSeriesChart::new("", "", ""))
        .ref_line(RefLine::horizontal(0.0, "0").style(Style::dotted().color(GREY).width(1.5)));
    let mut fig = Figure::with_grid(
        format!(
            "{} — threat energy of A relative to B (all k = 1)",
            group.title
        ),
        2,
        3,
    );
    fig.subtitle("Equation numbers are the paper's (MODEL §7). EP_ang < 0 once ψ > ψ_miss: the velocity points outside the cone tangent to the protected sphere, so the threat is over.");
    fig.subtitle("y ranges: 1st–99th percentile (the switch-on of the law is a jump in dψ/dt whose spike would flatten the rest); the gain bound on a log axis.");
    for c in charts {
        fig.push(c);
    }
    fig
}

/// One plotted quantity of the energy figure, from the energy terms and the
/// gain bound of a sample.
type EnergyColumn = dyn Fn(&evade_core::energy::ThreatEnergy, Option<f64>) -> f64;

/// The 1st–99th percentile range of `values`, padded by 10 %; `None` when
/// there are too few values for percentiles to mean anything.
fn robust_range(values: &mut [f64]) -> Option<(f64, f64)> {
    if values.len() < 20 {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let q = |p: f64| values[((values.len() - 1) as f64 * p).round() as usize];
    let (lo, hi) = (q(0.01), q(0.99));
    let pad = 0.1 * (hi - lo).max(1e-12);
    Some((lo - pad, hi + pad))
}

/// Bar charts of the evasion cost per case: deflection, controller cost and
/// kinetic-energy change of each vehicle, one metric per row.
pub fn cost_bars(runs: &[(String, &Run)], units: &str) -> Figure {
    let cats: Vec<String> = runs.iter().map(|(l, _)| l.clone()).collect();
    let names: Vec<String> = runs
        .first()
        .map(|(_, r)| r.vehicles.iter().map(|v| v.name.clone()).collect())
        .unwrap_or_default();
    let metric = |f: &dyn Fn(&evade_sim::VehicleMetrics) -> f64, title: &str, y: String| {
        let mut chart = BarChart::new(title.to_string(), "", y).categories(cats.clone());
        for (i, name) in names.iter().enumerate() {
            let values: Vec<f64> = runs
                .iter()
                .map(|(_, r)| r.vehicles.get(i).map(f).unwrap_or(0.0))
                .collect();
            chart = chart.group(BarGroup::new(format!("UAV {name}"), values).color(palette(i)));
        }
        Panel::from(chart)
    };
    let mut fig = Figure::with_grid("Cost of evasion per case", 3, 1);
    fig.font_scale(1.25);
    fig.push(metric(
        &|v| v.deflection_deg,
        "Trajectory deflection: angle between final and initial velocity",
        "deflection [deg]".into(),
    ))
    .push(metric(
        &|v| v.control_cost,
        "Controller cost ∫u² dt",
        "∫u² dt [rad²/s]".into(),
    ))
    .push(metric(
        &|v| v.ke_change,
        "Kinetic-energy change ½(|v_end|² − |v_start|²)",
        format!("ΔKE [{units}²/s²]"),
    ));
    fig
}

/// Every figure of a group into `dir`, file names starting with the stem.
pub fn draw_group(dir: &Path, group: &Group) -> Result<Vec<FigureFile>, ReportError> {
    let mut out = Vec::new();
    for (i, (t, event)) in instants(group).into_iter().enumerate() {
        let name = format!("{}_composite_{:02}_t{t:.1}s", group.stem, i + 1).replace('.', "_");
        let what = if event.is_empty() {
            String::new()
        } else {
            format!(" ({event})")
        };
        let mut f = write(
            dir,
            &name,
            format!("{}: the 13 panels at t = {t:.1} s{what}", group.title),
            &composite(group, t, &event),
            (2000, 1600),
        )?;
        f.paper = "the 13-panel composite (its Figures 13–22 show it at ten instants)".into();
        out.push(f);
    }
    let first = group.runs[0].1;
    if first.scenario.vehicles.len() >= 2 {
        let names = |i: usize| first.scenario.vehicles[i].name.clone();
        for (i, j) in [(0, 1), (1, 0)] {
            let name = format!("{}_series_{}_{}", group.stem, names(i), names(j));
            let mut f = write(
                dir,
                &name,
                format!("{}: {} relative to {}", group.title, names(i), names(j)),
                &pair_series(group, i, j),
                (1900, 1300),
            )?;
            f.paper = format!(
                "the relative distance, velocity and acceleration of {} to {} and the controller cost",
                names(i),
                names(j)
            );
            out.push(f);
        }
        out.push(write(
            dir,
            &format!("{}_energy", group.stem),
            format!("{}: threat energy and stability (MODEL §7)", group.title),
            &energy(group),
            (1900, 1150),
        )?);
        let mut f = write(
            dir,
            &format!("{}_trajectories", group.stem),
            format!(
                "{}: trajectories in the world frame and in B's frame",
                group.title
            ),
            &trajectories(group),
            (2100, 1450),
        )?;
        f.paper = "the trajectories in the world frame and in B's frame (2D and 3D) and the velocity evolution in B's frame".into();
        out.push(f);
    }
    Ok(out)
}

/// The figures of one run (its own group of one); `units` as in [`Group`].
pub fn draw_run(
    dir: &Path,
    label: &str,
    run: &Run,
    units: &str,
) -> Result<Vec<FigureFile>, ReportError> {
    let group = Group {
        title: run.scenario.name.clone(),
        stem: "run".into(),
        runs: vec![(label.to_string(), run)],
        units: units.to_string(),
    };
    draw_group(dir, &group)
}

/// The paper's groups of cases (1–3, 4–6, 7–8) among `runs`.
pub fn paper_groups(runs: &[(usize, Run)]) -> Vec<Group<'_>> {
    let mut out = Vec::new();
    for (title, cases) in evade_sim::paper::GROUPS {
        let members: Vec<(String, &Run)> = cases
            .iter()
            .filter_map(|n| {
                runs.iter()
                    .find(|(m, _)| m == n)
                    .map(|(m, r)| (format!("case {m}"), r))
            })
            .collect();
        if members.is_empty() {
            continue;
        }
        let list: Vec<String> = cases.iter().map(|n| n.to_string()).collect();
        out.push(Group {
            title: format!("Cases {}: {title}", list.join(", ")),
            stem: format!("cases_{}", list.join("-")),
            runs: members,
            units: "units".into(),
        });
    }
    out
}

/// The paper's figures: each group of cases (1–3, 4–6, 7–8) overlaid, and
/// the cost bars of all eight. `runs` are the eight runs, case 1 first.
pub fn draw_paper(
    dir: &Path,
    runs: &[(usize, Run)],
) -> Result<Vec<(String, Vec<FigureFile>)>, ReportError> {
    // The groups are independent: drawn in parallel.
    let groups = paper_groups(runs);
    let drawn: Vec<Result<Vec<FigureFile>, ReportError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = groups
            .iter()
            .map(|g| scope.spawn(move || draw_group(dir, g)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(ReportError::Sweep("a figure thread panicked".into())))
            })
            .collect()
    });
    let mut sections = Vec::new();
    for (group, files) in groups.iter().zip(drawn) {
        sections.push((group.title.clone(), files?));
    }
    let all: Vec<(String, &Run)> = runs.iter().map(|(n, r)| (format!("case {n}"), r)).collect();
    let mut bars = write(
        dir,
        "costs",
        "Trajectory deflection, controller cost and kinetic-energy change per case".into(),
        &cost_bars(&all, "units"),
        (1900, 1500),
    )?;
    bars.paper =
        "the controller cost, kinetic-energy change and trajectory deflection per case".into();
    sections.push(("Cost of evasion".into(), vec![bars]));
    Ok(sections)
}

/// The detection-range envelope as a chart: minimum detection range against
/// closing speed, one line per geometry; written to `dir/envelope.png/.svg`.
/// `assumptions` (vehicle limits, gain, control loop, criterion) are written
/// under the title.
pub fn draw_envelope(
    dir: &Path,
    title: &str,
    rows: &[evade_sim::envelope::EnvelopeRow],
    assumptions: &[String],
) -> Result<FigureFile, ReportError> {
    let mut geometries: Vec<&str> = rows.iter().map(|r| r.geometry).collect();
    geometries.sort();
    geometries.dedup();
    let mut chart = TimeSeriesChart::new("", "closing speed [m/s]", "minimum detection range [m]")
        .include_zero();
    for (k, g) in geometries.iter().enumerate() {
        let points = rows.iter().filter(|r| r.geometry == *g).map(|r| {
            (
                r.closing_speed_mps,
                r.min_detection_range_m.unwrap_or(f64::NAN),
            )
        });
        chart = chart.series(
            Series::new(g.to_string(), points).style(run_style(k).marker(MarkerShape::Circle)),
        );
    }
    let mut fig = Figure::new(title.to_string());
    for a in assumptions {
        fig.subtitle(a.clone());
    }
    fig.push(chart);
    write(
        dir,
        "envelope",
        format!("{title}: minimum detection range that avoids"),
        &fig,
        (1300, 900),
    )
}
