//! `report.html`: one self-contained page that opens from disk, with a
//! navigation column, the paper's claims beside ours, the gain sweep, a
//! short narrative per group of cases, every figure captioned with the
//! paper's figure it corresponds to, and the scenarios at the end.

use crate::figures::FigureFile;
use crate::sweep::{GainSweep, Trend};
use crate::ReportError;
use evade_sim::scenario::{actuation_name, turn_name};
use evade_sim::{ControllerTiming, Run};
use std::fmt::Write as _;
use std::path::Path;

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number for tables: up to 4 decimals, trailing zeros dropped, values
/// below 1e-6 of 1 written 0, and scientific notation only for the huge.
pub(crate) fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "—".into()
        } else {
            format!("{x}")
        };
    }
    if x.abs() < 1e-6 {
        return "0".into();
    }
    if x.abs() >= 1e6 {
        return format!("{x:.3e}");
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "−")
    }
}

/// A number with `sig` significant digits (for prose).
pub(crate) fn sig(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    if x.abs() < 1e-12 {
        return "0".into();
    }
    let mag = libm::log10(x.abs()).floor() as i32;
    if mag < -3 {
        return format!("{:.*e}", sig.saturating_sub(1), x).replace('-', "−");
    }
    let d = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{x:.d$}").replace('-', "−")
}

fn vec3(v: evade_core::DVec3) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

/// What the report shows besides the runs and their figures.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReportOptions<'a> {
    /// The runs are the paper's eight cases (labelled "case N"): add the
    /// paper-against-ours table and the narratives of the three groups.
    pub paper: bool,
    /// The gain sweep and its figure.
    pub sweep: Option<(&'a GainSweep, &'a FigureFile)>,
    /// Link the `viewer.html` of the directory.
    pub viewer: bool,
}

fn summary_table(html: &mut String, runs: &[(String, &Run)]) {
    html.push_str("<table><thead><tr><th>run</th><th>vehicle</th><th>deflection [deg]</th><th>ΔKE ½(|v_end|² − |v_start|²)</th><th>controller cost ∫u² dt [rad²/s]</th><th>acceleration cost ∫|dv/dt|² dt</th><th>final speed</th><th>minimum separation</th><th>at t [s]</th><th>law switches on at t [s]</th><th>hit</th><th>inside R</th></tr></thead><tbody>");
    for (label, run) in runs {
        let pair = run.pairs.first();
        let rows = run.vehicles.len();
        for (k, v) in run.vehicles.iter().enumerate() {
            html.push_str("<tr>");
            if k == 0 {
                let _ = write!(html, "<td rowspan=\"{rows}\">{}</td>", esc(label));
            }
            let _ = write!(
                html,
                "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>",
                esc(&v.name),
                num(v.deflection_deg),
                num(v.ke_change),
                num(v.control_cost),
                num(v.accel_cost),
                num(v.final_speed)
            );
            if k == 0 {
                match pair {
                    Some(p) => {
                        let yes = |b: bool| if b { ("bad", "yes") } else { ("good", "no") };
                        let (hc, ht) = yes(p.hit);
                        let (vc, vt) = yes(p.clearance_violation);
                        let _ = write!(
                            html,
                            "<td rowspan=\"{rows}\">{:.6}</td><td rowspan=\"{rows}\">{}</td><td rowspan=\"{rows}\">{}</td><td rowspan=\"{rows}\" class=\"{hc}\">{ht}</td><td rowspan=\"{rows}\" class=\"{vc}\">{vt}</td>",
                            p.min_separation,
                            num(p.t_min_separation),
                            p.activation_time.map(num).unwrap_or_else(|| "never".into()),
                        );
                    }
                    None => {
                        let _ = write!(html, "<td colspan=\"5\" rowspan=\"{rows}\"></td>");
                    }
                }
            }
            html.push_str("</tr>");
        }
    }
    html.push_str("</tbody></table>");
}

fn parameters(html: &mut String, label: &str, run: &Run) {
    let s = &run.scenario;
    let title = if s.name.is_empty() { label } else { &s.name };
    let _ = write!(html, "<details><summary>{}</summary>", esc(title));
    if !s.description.is_empty() {
        let _ = write!(html, "<p>{}</p>", esc(&s.description));
    }
    let controller = match s.sim.controller {
        ControllerTiming::EveryStage => "law at every RK4 stage".to_string(),
        ControllerTiming::Sampled { period_s } => {
            format!("sampled every {} s, held", num(period_s))
        }
    };
    let zone = match s.law.zone {
        evade_core::EvasionZone::ProtectedMultiple(k) => format!("{}·R", num(k)),
        evade_core::EvasionZone::Radius(r) => format!("{} units", num(r)),
    };
    let _ = write!(
        html,
        "<table class=\"params\"><tr><th>step dt</th><td>{} s</td><th>duration</th><td>{} s</td><th>controller</th><td>{}</td></tr><tr><th>clearance</th><td>{}</td><th>evasion zone</th><td>{}</td><th>head-on plane</th><td>{}</td></tr><tr><th>max turn rate</th><td>{} rad/s</td><th>pole margin</th><td>{}</td><th>steps</th><td>{}</td></tr></table>",
        num(s.sim.dt), num(s.sim.t_end), controller, num(s.law.clearance), zone, turn_name(s.law.degenerate_turn), num(s.law.max_turn_rate), num(s.law.pole_margin), run.steps
    );
    html.push_str("<table class=\"params\"><tr><th>vehicle</th><th>radius</th><th>position</th><th>velocity</th><th>gain k_CA</th><th>actuation</th></tr>");
    for v in &s.vehicles {
        let _ = write!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&v.name),
            num(v.radius),
            vec3(v.position),
            vec3(v.velocity),
            num(v.gain),
            actuation_name(v.actuation).0
        );
    }
    html.push_str("</table></details>");
}

/// One figure: the image (linking the SVG), its caption and the paper's
/// figure it corresponds to.
pub(crate) fn figure_html(f: &FigureFile, class: &str) -> String {
    let png = esc(&f.png.to_string_lossy());
    let svg = esc(&f.svg.to_string_lossy());
    let paper = if f.paper.is_empty() {
        String::new()
    } else {
        format!(" <span class=\"paper\">Paper: {}.</span>", esc(&f.paper))
    };
    format!(
        "<figure class=\"{class}\"><a href=\"{svg}\"><img src=\"{png}\" width=\"{}\" height=\"{}\" alt=\"{c}\" class=\"figure\"></a><figcaption>{c}.{paper} (<a href=\"{png}\">PNG</a>, <a href=\"{svg}\">SVG</a>)</figcaption></figure>",
        f.size.0,
        f.size.1,
        c = esc(&f.caption)
    )
}

/// The ten composites of a group as one viewer: buttons choose the instant
/// (all images load; without scripts they are all shown).
fn composites_html(html: &mut String, id: &str, files: &[&FigureFile]) {
    let _ = write!(
        html,
        "<div class=\"flip\" id=\"{id}\"><div class=\"instants\">"
    );
    for (i, f) in files.iter().enumerate() {
        let label = f
            .caption
            .split_once("at t = ")
            .map(|(_, t)| t.to_string())
            .unwrap_or_else(|| format!("{}", i + 1));
        let _ = write!(
            html,
            "<button type=\"button\" data-k=\"{i}\">{}</button>",
            esc(&label)
        );
    }
    html.push_str("</div>");
    for f in files {
        html.push_str(&figure_html(f, "frame"));
    }
    html.push_str("</div>");
}

/// The page `report.html` in `dir`: see the module docs. `sections` are
/// the figures by group (paths relative to `dir`). The page references only
/// files that exist; it is written whole or not at all.
pub fn write_report(
    dir: &Path,
    title: &str,
    runs: &[(String, &Run)],
    sections: &[(String, Vec<FigureFile>)],
    options: &ReportOptions,
) -> Result<(), ReportError> {
    let sweep_fig = options.sweep.map(|(_, f)| f);
    for f in sections.iter().flat_map(|(_, f)| f).chain(sweep_fig) {
        check_exists(dir, f)?;
    }
    let figures =
        sections.iter().map(|(_, f)| f.len()).sum::<usize>() + sweep_fig.is_some() as usize;
    let mut nav: Vec<(String, String)> = Vec::new();
    let mut body = String::new();
    let _ = write!(
        body,
        "<p class=\"lead\">{}</p>",
        if options.paper {
            "The eight encounters of the paper, reproduced with the kinematic collision-threat model and its avoidance law (MODEL §8): what the paper reports beside what we get, a gain sweep that settles its one claim our cases do not show, and then each group of cases with its figures."
        } else {
            "One run of the kinematic collision-threat law: its metrics, its figures and the scenario it ran."
        }
    );
    if options.viewer {
        body.push_str("<p class=\"viewer\">Scrub through the encounter in 3D: <a href=\"viewer.html\">viewer.html</a> (opens from disk, no network).</p>");
    }
    if options.paper {
        nav.push(("claims".into(), "Paper against ours".into()));
        let _ = write!(
            body,
            "<section id=\"claims\"><h2>What the paper reports, and what we get</h2>"
        );
        claims_table(&mut body, runs, options.sweep.map(|(s, _)| s));
        body.push_str("</section>");
    }
    if let Some((sweep, fig)) = options.sweep {
        nav.push(("sweep".into(), "Gain sweep".into()));
        body.push_str("<section id=\"sweep\"><h2>Gain sweep: is the kinetic-energy change monotonic in the gain?</h2>");
        sweep_html(&mut body, sweep);
        body.push_str(&figure_html(fig, "wide"));
        body.push_str("</section>");
    }
    nav.push(("summary".into(), "Metrics".into()));
    body.push_str("<section id=\"summary\"><h2>Metrics of every run</h2><p>From the separation at every integration step; per vehicle: deflection = angle between final and initial velocity, ΔKE = ½(|v_end|² − |v_start|²) (specific kinetic energy), ∫u² dt and ∫|dv/dt|² dt. “Inside R” is d &lt; R less a tolerance of 1e-6 (the controlled encounter grazes R).</p>");
    summary_table(&mut body, runs);
    body.push_str("</section>");
    for (i, (name, files)) in sections.iter().enumerate() {
        let id = format!("group{}", i + 1);
        nav.push((
            id.clone(),
            name.split(':').next().unwrap_or(name).to_string(),
        ));
        let _ = write!(body, "<section id=\"{id}\"><h2>{}</h2>", esc(name));
        if options.paper {
            if let Some(n) = narrative(name, runs) {
                let _ = write!(body, "<p class=\"story\">{n}</p>");
            }
        }
        let composites: Vec<&FigureFile> = files
            .iter()
            .filter(|f| f.caption.contains("the 13 panels"))
            .collect();
        if !composites.is_empty() {
            let _ = write!(
                body,
                "<h3>The 13 panels at ten instants</h3><p>Choose an instant; its event (activation, a case's closest approach) is named on the button and in the figure's title. Paper: {}.</p>",
                esc(&composites[0].paper)
            );
            composites_html(&mut body, &format!("{id}-flip"), &composites);
        }
        for f in files
            .iter()
            .filter(|f| !f.caption.contains("the 13 panels"))
        {
            body.push_str(&figure_html(f, "wide"));
        }
        body.push_str("</section>");
    }
    nav.push(("scenarios".into(), "Scenarios".into()));
    body.push_str("<section id=\"scenarios\"><h2>Scenarios</h2><p>Exactly what ran (also in each run's <code>scenario.toml</code>).</p>");
    for (label, run) in runs {
        parameters(&mut body, label, run);
    }
    body.push_str("</section>");
    let html = page(title, &nav, figures, &body);
    write_page(dir, "report.html", &html)
}

pub(crate) fn check_exists(dir: &Path, f: &FigureFile) -> Result<(), ReportError> {
    for p in [&f.png, &f.svg] {
        if !dir.join(p).is_file() {
            return Err(ReportError::Io {
                path: dir.join(p).display().to_string(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "figure missing"),
            });
        }
    }
    Ok(())
}

fn find<'a>(runs: &'a [(String, &'a Run)], n: usize) -> Option<&'a Run> {
    runs.iter()
        .find(|(l, _)| *l == format!("case {n}"))
        .map(|(_, r)| *r)
}

/// The normal of the plane A's relative velocity turns in, just after the
/// law switches on: unit(v × dv/dt).
fn evasion_normal(run: &Run) -> Option<evade_core::DVec3> {
    run.pair(0, 1)?
        .iter()
        .find(|s| s.rate > 0.0 && s.relative_acceleration.length() > 1e-9)
        .map(|s| {
            s.relative_velocity
                .cross(s.relative_acceleration)
                .normalize()
        })
}

/// Peak command of A, rad/s.
fn peak_u(run: &Run) -> f64 {
    run.vehicle_series[0]
        .iter()
        .map(|s| s.rate)
        .fold(0.0, f64::max)
}

/// Seconds from the switch-on until ξ falls below 1 % of its switch-on
/// value (`None` if it does not before the closest approach).
fn settle_time(run: &Run) -> Option<f64> {
    let p = run.pairs.first()?;
    let t0 = p.activation_time?;
    let s = run.pair(0, 1)?;
    let xi0 = s.iter().find(|x| x.t >= t0)?.threat_state;
    s.iter()
        .find(|x| x.t > t0 && x.t <= p.t_min_separation && x.threat_state < 0.01 * xi0)
        .map(|x| x.t - t0)
}

fn row(html: &mut String, paper: &str, ours: &str, diff: &str, why: &str) {
    let _ = write!(
        html,
        "<tr><td>{paper}</td><td>{ours}</td><td>{diff}</td><td>{why}</td></tr>"
    );
}

/// The table of MODEL §8's claims beside our numbers.
fn claims_table(html: &mut String, runs: &[(String, &Run)], sweep: Option<&GainSweep>) {
    html.push_str("<table class=\"claims\"><thead><tr><th>The paper</th><th>Reproduced</th><th>Difference</th><th>Why</th></tr></thead><tbody>");
    let all: Vec<&Run> = (1..=8).filter_map(|n| find(runs, n)).collect();
    if let Some(r0) = all.first() {
        let big_r = r0.pairs[0].protected_radius;
        let hits = all.iter().filter(|r| r.pairs[0].hit).count();
        let gaps: Vec<f64> = all
            .iter()
            .map(|r| r.pairs[0].min_separation - big_r)
            .collect();
        let (lo, hi) = gaps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &g| {
                (a.min(g), b.max(g))
            });
        row(
            html,
            "Every case misses: no hit, the minimum separation at or just above R = 25.",
            &format!("{} of {} without a hit; minimum separation − R from {} to {}.", all.len() - hits, all.len(), sig(lo, 2), sig(hi, 2)),
            "none (to integration accuracy)",
            "The law turns ψ to ψ_miss of the sphere R exactly, so every controlled encounter grazes R: (R − y)/(d − R)^K is conserved along the controlled flight (MODEL §9).",
        );
    }
    let side: Vec<(usize, &Run)> = (1..=3)
        .filter_map(|n| find(runs, n).map(|r| (n, r)))
        .collect();
    if side.len() == 3 {
        let acts: Vec<String> = side
            .iter()
            .map(|(_, r)| {
                r.pairs[0]
                    .activation_time
                    .map_or("never".into(), |t| format!("{t:.3} s"))
            })
            .collect();
        let r = side[0].1;
        let (a, b) = (&r.scenario.vehicles[0], &r.scenario.vehicles[1]);
        let d0 = (a.position - b.position).length();
        let v = (a.velocity - b.velocity).length();
        let zone = match r.scenario.law.zone {
            evade_core::EvasionZone::ProtectedMultiple(k) => k * r.pairs[0].protected_radius,
            evade_core::EvasionZone::Radius(z) => z,
        };
        let t_zone = (d0 - zone) / v;
        let t1 = r.pairs[0].activation_time.unwrap_or(f64::NAN);
        row(
            html,
            "Cases 1–3: the controller switches on about 1.8 s after the start, when the vehicles enter each other's evasion zone.",
            &format!("{} (cases 1, 2, 3).", acts.join(", ")),
            &format!("{} s against 1.8 (the paper's value rounded)", sig(t1 - 1.8, 2)),
            &format!("The switch-on is the entry into D_zone = 2R = {}: d(0) = {} at a closing speed |v| = {} gives ({} − {})/{} = {} s.", num(zone), sig(d0, 4), sig(v, 4), sig(d0, 4), num(zone), sig(v, 4), sig(t_zone, 4)),
        );
        let peaks: Vec<String> = side.iter().map(|(_, r)| sig(peak_u(r), 3)).collect();
        let settle: Vec<String> = side
            .iter()
            .map(|(_, r)| {
                settle_time(r).map_or("not before the closest approach".into(), |t| {
                    format!("{} s", sig(t, 2))
                })
            })
            .collect();
        row(
            html,
            "Higher gain acts sooner and harder and drives ξ near zero.",
            &format!("Peak u = {} rad/s for k = 1, 10, 50; ξ below 1 % of its switch-on value after {}.", peaks.join(", "), settle.join(", ")),
            "Harder and ξ → 0: as the paper. Sooner: no — the switch-on is the same.",
            "The law acts only inside the evasion zone (MODEL §6), so the gain sets how hard it turns, not when it starts; with k = 10 or 50 the turn is done within a fraction of a second, then A flies straight.",
        );
        let defl: Vec<String> = side
            .iter()
            .map(|(_, r)| sig(r.vehicles[0].deflection_deg, 3))
            .collect();
        let cost: Vec<String> = side
            .iter()
            .map(|(_, r)| sig(r.vehicles[0].control_cost, 3))
            .collect();
        row(
            html,
            "Higher gain gives a smaller final trajectory deflection …",
            &format!("{} deg for k = 1, 10, 50.", defl.join(", ")),
            "none in direction",
            "A strong early turn opens the miss while B is still far, so a smaller turn suffices.",
        );
        row(
            html,
            "… but a higher controller cost.",
            &format!("∫u² dt = {} rad²/s.", cost.join(", ")),
            "none in direction",
            "The cost grows with the square of the command's peak, which grows with k.",
        );
        let ke: Vec<String> = side
            .iter()
            .map(|(_, r)| sig(r.vehicles[0].ke_change, 3))
            .collect();
        let (verdict, why) = match sweep {
            Some(s) => {
                let trends: Vec<String> = s
                    .turns()
                    .into_iter()
                    .map(|t| match s.ke_trend(t) {
                        Trend::Decreasing => format!("{}: decreasing", turn_name(t)),
                        Trend::Increasing => format!("{}: increasing", turn_name(t)),
                        Trend::NotMonotonic { at_gain } => format!(
                            "{}: not monotonic (turns at k = {})",
                            turn_name(t),
                            sig(at_gain, 2)
                        ),
                    })
                    .collect();
                (
                    format!("Gain sweep k = 0.5 … 100: {}.", trends.join("; ")),
                    sweep_reason(s),
                )
            }
            None => ("(no gain sweep in this report)".to_string(), String::new()),
        };
        row(
            html,
            "The kinetic-energy change is not monotonic in the gain.",
            &format!(
                "ΔKE of A = {} for k = 1, 10, 50: monotonic. {verdict}",
                ke.join(", ")
            ),
            "see the gain sweep",
            &why,
        );
    }
    let planes: Vec<(usize, evade_core::DVec3, f64)> = (4..=6)
        .filter_map(|n| {
            let r = find(runs, n)?;
            Some((
                n,
                evasion_normal(r)?,
                r.vehicle_series[0].last()?.velocity.z,
            ))
        })
        .collect();
    if planes.len() == 3 {
        let ang = |a: evade_core::DVec3, b: evade_core::DVec3| {
            libm::acos(a.dot(b).abs().clamp(0.0, 1.0)).to_degrees()
        };
        let normals: Vec<String> = planes
            .iter()
            .map(|(n, v, _)| {
                format!(
                    "case {n}: n = ({}, {}, {})",
                    sig(v.x, 2),
                    sig(v.y, 2),
                    sig(v.z, 2)
                )
            })
            .collect();
        let vz: Vec<String> = planes.iter().map(|(_, _, z)| sig(*z, 3)).collect();
        let pairs = [(0, 1), (1, 2), (0, 2)];
        let angles: Vec<f64> = pairs
            .iter()
            .map(|&(i, j)| ang(planes[i].1, planes[j].1))
            .collect();
        let distinct = 3 - angles.iter().filter(|a| **a < 1.0).count().min(2);
        let (diff, why) = if distinct == 3 {
            ("none".to_string(), "The plane is spanned by r and v (MODEL §6); A's three starting offsets give three planes.".to_string())
        } else {
            (
                format!("{distinct} distinct planes for three manoeuvres: cases 4 and 6 share one plane and turn opposite ways in it (A dives in 4, climbs in 6); case 5 turns in the horizontal plane."),
                "The plane is spanned by r and v (MODEL §6). Case 5 is the exact head-on (r ∥ −v) and takes the degenerate right-turn plane. Cases 4 and 6 start at r₅ ∓ (5, 0, 5): since v × r₅ = 0, their normals v × r = ∓ v × (5, 0, 5) are the same line, so the two planes coincide while the turns are mirror images. “Three planes” holds only if one counts the sense of the turn.".to_string(),
            )
        };
        row(
            html,
            "Cases 4–6 evade in three different planes (a genuinely 3D manoeuvre).",
            &format!(
                "Evasion-plane normals {}; angles between the planes {}° (4–5), {}° (5–6), {}° (4–6). Final vertical speed of A: {} units/s.",
                normals.join("; "),
                sig(angles[0], 2),
                sig(angles[1], 2),
                sig(angles[2], 2),
                vz.join(", ")
            ),
            &diff,
            &why,
        );
    }
    if let (Some(c7), Some(c8)) = (find(runs, 7), find(runs, 8)) {
        let (d7, d8a, d8b) = (
            c7.vehicles[0].deflection_deg,
            c8.vehicles[0].deflection_deg,
            c8.vehicles[1].deflection_deg,
        );
        row(
            html,
            "Cooperative avoidance (case 8) deflects each vehicle much less than A alone is deflected in case 7 …",
            &format!("Case 7: A {} deg. Case 8: A {} deg, B {} deg.", sig(d7, 3), sig(d8a, 3), sig(d8b, 3)),
            "none in direction",
            "Both turn the relative velocity, each by half: the cost is shared in proportion to the gains (MODEL §6).",
        );
        row(
            html,
            "… and changes the kinetic energy far less.",
            &format!("ΔKE: case 7 A {}; case 8 A {}, B {}.", num(c7.vehicles[0].ke_change), num(c8.vehicles[0].ke_change), num(c8.vehicles[1].ke_change)),
            "none in direction",
            "With both evading symmetrically v_B = −v_A, so v_AB = 2v_A and each command ω × v_AB is perpendicular to the vehicle's own velocity: its speed is kept.",
        );
        row(
            html,
            "Case 8's gains: the paper's table prints k_B = 0, its text says both gains are 1.",
            "k_A = k_B = 1.",
            "—",
            "The text's reading (MODEL §8); with k_B = 0 case 8 would be case 7.",
        );
    }
    html.push_str("</tbody></table>");
}

/// Why the sweep comes out as it does, with its numbers.
fn sweep_reason(s: &GainSweep) -> String {
    let (mut mono, mut non) = (Vec::new(), Vec::new());
    for t in s.turns() {
        let pts = s.of(t);
        match (s.ke_trend(t), pts.first(), pts.last()) {
            (Trend::NotMonotonic { .. }, Some(a), Some(b)) => {
                let ext = pts
                    .iter()
                    .min_by(|x, y| x.ke_change.total_cmp(&y.ke_change))
                    .filter(|m| m.gain != a.gain && m.gain != b.gain)
                    .or_else(|| {
                        pts.iter()
                            .max_by(|x, y| x.ke_change.total_cmp(&y.ke_change))
                    })
                    .copied()
                    .unwrap_or(*a);
                non.push(format!(
                    "under <code>{}</code> ΔKE goes from {} at k = {} to {} at k = {} and back to {} at k = {}",
                    turn_name(t), sig(a.ke_change, 3), num(a.gain), sig(ext.ke_change, 3), num(ext.gain), sig(b.ke_change, 3), num(b.gain)
                ));
            }
            (trend, Some(a), Some(b)) => mono.push(format!(
                "<code>{}</code> ({} from {} to {})",
                turn_name(t),
                if trend == Trend::Increasing {
                    "rising"
                } else {
                    "falling"
                },
                sig(a.ke_change, 3),
                sig(b.ke_change, 3)
            )),
            _ => {}
        }
    }
    let mech = "With relative actuation A alone applies the whole turn of the relative velocity, dv_A/dt = ω × v_AB (MODEL §6), so its speed changes at the rate v_A·(ω × v_AB): which way the head-on turn goes decides whether the turn speeds A up or slows it down, and a small gain (a long, large turn) sweeps ω × v_AB through both.";
    if non.is_empty() {
        format!("ΔKE is monotonic in the gain under every convention: {}. We do not reproduce the claim. {mech}", mono.join(", "))
    } else {
        format!(
            "The claim is reproduced only by a convention other than the model's default: {}; it is monotonic under {}. {mech}",
            non.join("; "),
            mono.join(", ")
        )
    }
}

/// The sweep's finding in prose and as a table.
fn sweep_html(html: &mut String, s: &GainSweep) {
    let _ = write!(
        html,
        "<p>Case {}'s geometry is an exact head-on in B's frame, so the evasion plane is the degenerate one of MODEL §6, chosen by the <code>degenerate_turn</code> convention (default <code>right</code>). We fly it for k_A from 0.5 to 100 under each convention (dt and duration as the cases) and look at A's kinetic-energy change.</p><p class=\"finding\">{}</p>",
        s.case,
        sweep_reason(s)
    );
    let right = s.of(evade_core::DegenerateTurn::Right);
    if let Some(c) = right
        .iter()
        .min_by(|a, b| a.control_cost.total_cmp(&b.control_cost))
    {
        let worst = right
            .iter()
            .map(|p| p.min_separation)
            .fold(f64::INFINITY, f64::min);
        let big_r = 25.0;
        let _ = write!(
            html,
            "<p>The sweep shows two more things. The controller cost is smallest near k = {} ({} rad²/s) and grows on both sides, so “higher gain, higher cost” holds from there on. And below k = 1 the graze dips under R (by {} at k = {}): the inequality behind the law, [28], asks for k_CA &gt; 1.</p>",
            num(c.gain),
            sig(c.control_cost, 3),
            sig(big_r - worst, 2),
            right.iter().min_by(|a, b| a.min_separation.total_cmp(&b.min_separation)).map_or("—".into(), |p| num(p.gain))
        );
    }
    let turns = s.turns();
    html.push_str("<table><thead><tr><th>k_A</th>");
    for t in &turns {
        let _ = write!(html, "<th>ΔKE, {}</th>", turn_name(*t));
    }
    html.push_str("</tr></thead><tbody>");
    let gains: Vec<f64> = s.of(turns[0]).iter().map(|p| p.gain).collect();
    for g in gains {
        let _ = write!(html, "<tr><td>{}</td>", num(g));
        for t in &turns {
            let v = s
                .of(*t)
                .iter()
                .find(|p| p.gain == g)
                .map_or(f64::NAN, |p| p.ke_change);
            let _ = write!(html, "<td>{}</td>", sig(v, 4));
        }
        html.push_str("</tr>");
    }
    html.push_str("</tbody></table>");
}

/// The story of a paper group, with its numbers.
fn narrative(name: &str, runs: &[(String, &Run)]) -> Option<String> {
    let a = |n: usize| find(runs, n).map(|r| &r.vehicles[0]);
    let p = |n: usize| find(runs, n).and_then(|r| r.pairs.first());
    if name.starts_with("Cases 1, 2, 3") {
        let (p1, p2, p3) = (p(1)?, p(2)?, p(3)?);
        Some(format!(
            "B crosses A's path from the west at the same speed. In B's frame this is an exact head-on, so the evasion plane is the degenerate one: A turns right. All three switch on at {} s, when B enters the evasion zone. With k = 1, A turns gradually and grazes R at {} s; with k = 10 and 50 the turn is over within a fraction of a second and A then flies straight, grazing R later ({} s, {} s). The deflection falls from {}° to {}° and {}° while the controller cost rises from {} to {} and {}.",
            num(p1.activation_time.unwrap_or(f64::NAN)), sig(p1.t_min_separation, 3), sig(p2.t_min_separation, 3), sig(p3.t_min_separation, 3),
            sig(a(1)?.deflection_deg, 3), sig(a(2)?.deflection_deg, 3), sig(a(3)?.deflection_deg, 3),
            sig(a(1)?.control_cost, 3), sig(a(2)?.control_cost, 3), sig(a(3)?.control_cost, 3)
        ))
    } else if name.starts_with("Cases 4, 5, 6") {
        Some(format!(
            "The same crossing with A starting 5 units to the west and below B's path (case 4), level with it (case 5 = case 1) or east and above (case 6). Off the head-on line, r and v span a unique evasion plane, and it differs in each case: A dives in case 4, stays level in case 5 and climbs in case 6 — a three-dimensional manoeuvre from the same law, with no search over planes. Deflections: {}°, {}°, {}°.",
            sig(a(4)?.deflection_deg, 3), sig(a(5)?.deflection_deg, 3), sig(a(6)?.deflection_deg, 3)
        ))
    } else if name.starts_with("Cases 7, 8") {
        let c8 = find(runs, 8)?;
        Some(format!(
            "A near head-on encounter with 5 units of lateral offset. Alone (case 7), A turns by {}° and speeds up (ΔKE = {}). When both evade with k = 1 (case 8) the relative velocity turns at twice the rate, each vehicle turns by only {}°, symmetrically, and neither changes speed. Both still graze R = 25. All motion stays in the plane z = 0, so the trajectory figure shows headings and speeds instead of flat 3D views.",
            sig(a(7)?.deflection_deg, 3), sig(a(7)?.ke_change, 3), sig(c8.vehicles[0].deflection_deg, 3)
        ))
    } else {
        None
    }
}

/// The style and navigation shared by the pages.
const STYLE: &str = r#"
:root { --nav: 13.5em; }
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 0; color: #222; font-size: 16px; line-height: 1.45; }
nav { position: fixed; top: 0; left: 0; bottom: 0; width: var(--nav); overflow-y: auto; background: #f6f7f9; border-right: 1px solid #ddd; padding: 1em 0.8em; box-sizing: border-box; }
nav a { display: block; color: #1f4e8c; text-decoration: none; padding: 0.25em 0.3em; border-radius: 3px; }
nav a:hover { background: #e3e8f0; }
nav .home { font-weight: bold; margin-bottom: 0.6em; }
main { margin-left: var(--nav); padding: 1em 2em 4em; max-width: 1700px; }
h1 { font-size: 1.8em; margin-top: 0.3em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; } h3 { margin-top: 1.5em; }
p.lead { font-size: 1.1em; max-width: 60em; } p.story, p.finding { max-width: 62em; } p.finding { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.6em 1em; }
p.viewer { background: #eef5ff; border-left: 4px solid #1f77b4; padding: 0.6em 1em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: right; vertical-align: top; }
th { background: #f0f2f5; } td:first-child, th:first-child { text-align: left; }
table.claims td, table.claims th, table.settings td { text-align: left; } table.claims td { max-width: 28em; }
span.ci { color: #666; font-size: 0.85em; white-space: nowrap; }
td.good { color: #1a7f37; } td.bad { color: #c62828; font-weight: bold; }
figure { margin: 1.5em 0; } figure img { width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; margin-top: 0.3em; } .paper { color: #6a3d9a; }
.flip .instants { position: sticky; top: 0; background: #fff; padding: 0.4em 0; z-index: 2; }
.flip button { margin: 0.15em; padding: 0.3em 0.6em; border: 1px solid #aaa; background: #fafafa; border-radius: 3px; cursor: pointer; font-size: 0.9em; }
.flip button.on { background: #1f77b4; color: #fff; border-color: #1f77b4; }
.flip.js figure.frame { display: none; } .flip.js figure.frame.on { display: block; }
details { margin: 0.5em 0; } summary { cursor: pointer; font-weight: bold; }
dt { font-weight: bold; margin-top: 0.6em; } dd { margin-left: 1.5em; max-width: 60em; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; }
@media (max-width: 900px) { nav { position: static; width: auto; } main { margin-left: 0; } }
"#;

/// A whole page: head, the navigation column, the title and `body`. The
/// body element carries the number of figures (the browser check compares
/// it with those that loaded).
pub(crate) fn page(title: &str, nav: &[(String, String)], figures: usize, body: &str) -> String {
    let mut links = String::from("<a class=\"home\" href=\"#top\">Top</a>");
    for (id, label) in nav {
        let _ = write!(links, "<a href=\"#{id}\">{}</a>", esc(label));
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1"><title>{t}</title>
<style>{STYLE}</style></head>
<body data-figures="{figures}" id="top">
<nav>{links}</nav>
<main><h1>{t}</h1>
{body}
</main>
<script>
document.body.dataset.errors = 0;
window.addEventListener("error", function () {{ document.body.dataset.errors = +document.body.dataset.errors + 1; }}, true);
document.querySelectorAll(".flip").forEach(function (flip) {{
  var buttons = flip.querySelectorAll("button"), frames = flip.querySelectorAll("figure.frame");
  function show(k) {{
    buttons.forEach(function (b, i) {{ b.classList.toggle("on", i === k); }});
    frames.forEach(function (f, i) {{ f.classList.toggle("on", i === k); }});
  }}
  buttons.forEach(function (b, i) {{ b.addEventListener("click", function () {{ show(i); }}); }});
  flip.classList.add("js"); show(0);
}});
window.addEventListener("load", function () {{
  var imgs = document.querySelectorAll("img.figure"), ok = 0;
  imgs.forEach(function (i) {{ if (i.complete && i.naturalWidth > 0) ok++; }});
  document.body.setAttribute("data-loaded", ok + "/" + imgs.length);
}});
</script>
</body></html>
"#,
        t = esc(title)
    )
}

/// Writes the page `name` into `dir` whole or not at all (a temporary file
/// renamed into place).
pub(crate) fn write_page(dir: &Path, name: &str, html: &str) -> Result<(), ReportError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let io = |e| ReportError::Io {
        path: path.display().to_string(),
        source: e,
    };
    std::fs::write(&tmp, html.as_bytes()).map_err(io)?;
    std::fs::rename(&tmp, &path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}
