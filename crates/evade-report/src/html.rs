//! `report.html`: one self-contained page that opens from disk.

use crate::figures::FigureFile;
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

pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e6) {
        format!("{x:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.3e}")
    }
}

fn vec3(v: evade_core::DVec3) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

fn summary_table(html: &mut String, runs: &[(String, &Run)]) {
    html.push_str("<table><thead><tr><th>run</th><th>vehicle</th><th>deflection_deg</th><th>ke_change</th><th>control_cost</th><th>accel_cost</th><th>final_speed</th><th>min_separation</th><th>t_min_separation</th><th>activation_time</th><th>hit</th><th>clearance_violation</th></tr></thead><tbody>");
    for (label, run) in runs {
        let pair = run.pairs.first();
        for (k, v) in run.vehicles.iter().enumerate() {
            let _ = write!(html, "<tr>");
            if k == 0 {
                let _ = write!(
                    html,
                    "<td rowspan=\"{}\">{}</td>",
                    run.vehicles.len(),
                    esc(label)
                );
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
                let rows = run.vehicles.len();
                match pair {
                    Some(p) => {
                        let _ = write!(
                            html,
                            "<td rowspan=\"{rows}\">{:.6}</td><td rowspan=\"{rows}\">{}</td><td rowspan=\"{rows}\">{}</td><td rowspan=\"{rows}\" class=\"{}\">{}</td><td rowspan=\"{rows}\" class=\"{}\">{}</td>",
                            p.min_separation,
                            num(p.t_min_separation),
                            p.activation_time.map(num).unwrap_or_else(|| "—".into()),
                            if p.hit { "bad" } else { "good" },
                            if p.hit { "yes" } else { "no" },
                            if p.clearance_violation { "bad" } else { "good" },
                            if p.clearance_violation { "yes" } else { "no" },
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
    let _ = write!(html, "<details open><summary>{}</summary>", esc(title));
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
        "<table class=\"params\"><tr><th>dt</th><td>{} s</td><th>t_end</th><td>{} s</td><th>controller</th><td>{}</td></tr><tr><th>clearance</th><td>{}</td><th>evasion zone</th><td>{}</td><th>degenerate plane</th><td>{}</td></tr><tr><th>max turn rate</th><td>{} rad/s</td><th>pole margin</th><td>{}</td><th>steps</th><td>{}</td></tr></table>",
        num(s.sim.dt), num(s.sim.t_end), controller, num(s.law.clearance), zone, turn_name(s.law.degenerate_turn), num(s.law.max_turn_rate), num(s.law.pole_margin), run.steps
    );
    html.push_str("<table class=\"params\"><tr><th>vehicle</th><th>radius</th><th>position</th><th>velocity</th><th>gain</th><th>actuation</th></tr>");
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

/// Writes `dir/report.html`: the summary table of `runs`, every scenario's
/// parameters and the figures of `sections` (paths relative to `dir`). The
/// page references only files that exist; it is written whole or not at all.
pub fn write_report(
    dir: &Path,
    title: &str,
    runs: &[(String, &Run)],
    sections: &[(String, Vec<FigureFile>)],
) -> Result<(), ReportError> {
    for f in sections.iter().flat_map(|(_, f)| f) {
        for p in [&f.png, &f.svg] {
            if !dir.join(p).is_file() {
                return Err(ReportError::Io {
                    path: dir.join(p).display().to_string(),
                    source: std::io::Error::new(std::io::ErrorKind::NotFound, "figure missing"),
                });
            }
        }
    }
    let mut html = String::new();
    let _ = write!(
        html,
        r#"{head}<p>Metrics from the separation at every integration step: <code>min_separation</code>, its time,
<code>activation_time</code> (first u ≠ 0), <code>hit</code> (d &lt; r_A + r_B),
<code>clearance_violation</code> (d &lt; R). Per vehicle: <code>deflection_deg</code> (final vs initial velocity),
<code>ke_change</code> = ½(|v_end|² − |v_start|²), <code>control_cost</code> = ∫u² dt,
<code>accel_cost</code> = ∫|dv/dt|² dt.</p>
<h2>Summary</h2>
"#,
        head = page_head(title, sections.iter().map(|(_, f)| f.len()).sum::<usize>())
    );
    summary_table(&mut html, runs);
    html.push_str("<h2>Scenarios</h2>");
    for (label, run) in runs {
        parameters(&mut html, label, run);
    }
    for (name, files) in sections {
        let _ = write!(html, "<h2>{}</h2>", esc(name));
        for f in files {
            let png = f.png.to_string_lossy();
            let svg = f.svg.to_string_lossy();
            let _ = write!(
                html,
                "<figure><a href=\"{svg}\"><img src=\"{png}\" width=\"{}\" height=\"{}\" alt=\"{c}\" class=\"figure\"></a><figcaption>{c} (<a href=\"{png}\">PNG</a>, <a href=\"{svg}\">SVG</a>)</figcaption></figure>",
                f.size.0,
                f.size.1,
                c = esc(&f.caption)
            );
        }
    }
    html.push_str(
        r#"<script>
window.addEventListener("load", function () {
  var imgs = document.querySelectorAll("img.figure"), ok = 0;
  imgs.forEach(function (i) { if (i.complete && i.naturalWidth > 0) ok++; });
  document.body.setAttribute("data-loaded", ok + "/" + imgs.length);
});
</script>
</body></html>
"#,
    );
    write_page(dir, "report.html", &html)
}

/// The start of a page: doctype, the shared style, `<body>` with the count of
/// figures it shows (the browser check compares it with those that loaded)
/// and the title as `<h1>`.
pub(crate) fn page_head(title: &str, figures: usize) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{t}</title>
<style>
body {{ font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1500px; color: #222; padding: 0 1em; }}
h1 {{ font-size: 1.7em; }} h2 {{ margin-top: 2em; border-bottom: 1px solid #ccc; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }}
th {{ background: #f3f3f3; }} td:first-child, th:first-child {{ text-align: left; }}
td.good {{ color: #1a7f37; }} td.bad {{ color: #c62828; font-weight: bold; }}
figure {{ margin: 1.5em 0; }} figure img {{ width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ color: #555; margin-top: 0.3em; }}
details {{ margin: 0.5em 0; }} summary {{ cursor: pointer; font-weight: bold; }}
</style></head>
<body data-figures="{figures}">
<h1>{t}</h1>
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
