//! The figure of a many-vehicle run: trajectories in 3D and the separation
//! over time, for one or several methods on the same scene.

use crate::figures::{write, FigureFile};
use crate::ReportError;
use evade_plot::{
    palette, Figure, RefLine, Rgb, Series, Series3, Sphere, Style, TimeSeriesChart, View3d,
};
use evade_swarm::SwarmResult;
use std::path::Path;

/// Draws `dir/swarm.png` and `.svg`: for each result a 3D view of the
/// recorded trajectories (every `stride`-th agent, to stay readable), and one
/// panel of the smallest pair distance over time against the sum of radii,
/// and of the agents in collision avoidance. `dt` is the step, s.
pub fn draw_swarm(
    dir: &Path,
    results: &[&SwarmResult],
    dt: f64,
    stride: usize,
) -> Result<FigureFile, ReportError> {
    let stride = stride.max(1);
    let mut fig = Figure::with_grid(
        format!(
            "{} — {} agents",
            results.first().map(|r| r.scene.as_str()).unwrap_or(""),
            results.first().map(|r| r.agents).unwrap_or(0)
        ),
        2,
        results.len().max(1) + 1,
    );
    for (k, r) in results.iter().enumerate() {
        let frames = &r.trajectories.frames;
        let mut view = View3d::new(
            format!("{}: every {stride}th agent's path", r.method),
            "x",
            "y",
            "z",
        )
        .floor_shadows(false);
        for i in (0..r.agents).step_by(stride) {
            let c = palette(i / stride);
            let path = frames
                .iter()
                .filter_map(|f| f.get(i))
                .map(|p| (p[0], p[1], p[2]));
            view = view.path(
                Series3::new(String::new(), path)
                    .style(Style::solid().color(c).width(1.0).alpha(0.8)),
            );
        }
        view = view.sphere(
            Sphere::new((0.0, 0.0, 0.0), 100.0)
                .color(Rgb(150, 150, 150))
                .dashed()
                .rings(false)
                .label("start/goal sphere"),
        );
        let _ = k;
        fig.push(view);
    }
    let mut sep = TimeSeriesChart::new("Smallest pair distance", "t [s]", "min distance");
    let mut avoid = TimeSeriesChart::new("Agents in collision avoidance (cts)", "t [s]", "agents");
    let mut overlap = TimeSeriesChart::new("Overlapping pairs", "t [s]", "pairs");
    for (k, r) in results.iter().enumerate() {
        let c = palette(k);
        let t = |i: usize| i as f64 * dt;
        sep = sep.series(
            Series::new(
                r.method.clone(),
                r.min_separation_series
                    .iter()
                    .enumerate()
                    .map(|(i, d)| (t(i), *d)),
            )
            .color(c),
        );
        overlap = overlap.series(
            Series::new(
                r.method.clone(),
                r.overlap_series
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (t(i), *n as f64)),
            )
            .color(c),
        );
        if r.method == "cts" {
            avoid = avoid.series(
                Series::new(
                    r.method.clone(),
                    r.avoiding_series
                        .iter()
                        .enumerate()
                        .map(|(i, n)| (t(i), *n as f64)),
                )
                .color(c),
            );
        }
    }
    if let Some(r) = results.first() {
        if let Some(&radius) = r.radii.first() {
            sep = sep.ref_line(RefLine::horizontal(2.0 * radius, "sum of radii"));
        }
    }
    fig.push(sep.include_zero())
        .push(overlap.include_zero())
        .push(avoid.include_zero());
    let size = (900 * (results.len() as u32 + 1), 1500);
    write(
        dir,
        "swarm",
        "Trajectories and separation of the many-vehicle run".into(),
        &fig,
        size,
    )
}
