//! The figures and the page of a Monte Carlo campaign, from the CSV files
//! `evade campaign` writes into its output directory:
//!
//! - `outcome_grid.csv` (`method, bearing_lo_deg, bearing_hi_deg, miss_lo,
//!   miss_hi, encounters, weight, p_violation, p_hit, p_alert`) gives
//!   `campaign_outcome.png` / `.svg`: per method, a heat map of the weighted
//!   P(clearance violation) over approach bearing × designed miss distance;
//! - `deflections.csv` (`method, index, weight, alert, deflection_deg,
//!   max_deflection_deg, ke_change`) gives `campaign_deflections.png` /
//!   `.svg`: per method, the weighted empirical CDF of the largest
//!   deflection and of |ke_change| over the encounters where it manoeuvred;
//! - `summary.csv` (any header, one row per method) is the table of
//!   `campaign.html`, which shows it and the two figures.
//!
//! Columns are found by name, so extra or reordered columns are fine.
//! A missing file or a malformed row is an error naming the file and line.

use crate::figures::{write, FigureFile};
use crate::html::{esc, num};
use crate::ReportError;
use evade_plot::{palette, Figure, HeatmapChart, LegendPos, Series, TimeSeriesChart};
use std::fmt::Write as _;
use std::path::Path;

/// File names inside the campaign directory.
pub const OUTCOME_GRID_CSV: &str = "outcome_grid.csv";
/// See [`OUTCOME_GRID_CSV`].
pub const DEFLECTIONS_CSV: &str = "deflections.csv";
/// See [`OUTCOME_GRID_CSV`].
pub const SUMMARY_CSV: &str = "summary.csv";
/// The page written next to the figures.
pub const CAMPAIGN_HTML: &str = "campaign.html";

/// Pixel sizes of the two figures.
/// Size of one heat map of the outcome figure, and the height of its title.
const OUTCOME_PANEL: (u32, u32) = (700, 660);
const OUTCOME_TITLE_H: u32 = 80;
/// Size of one panel of the deflection figure.
const DEFLECTION_PANEL: (u32, u32) = (900, 720);
/// The CDFs' x axes end at this weighted quantile (the largest over the methods).
const CLIP_QUANTILE: f64 = 0.99;

/// A parsed CSV file: the header and the rows with their 1-based line numbers.
struct Csv {
    path: String,
    header: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

fn data_err(path: &str, line: usize, message: impl Into<String>) -> ReportError {
    ReportError::Data {
        path: path.to_string(),
        line,
        message: message.into(),
    }
}

/// Splits one CSV line; fields may be double-quoted (`""` is a quote).
fn split_line(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut at_start = true;
    while let Some(c) = chars.next() {
        if quoted {
            if c == '"' {
                if chars.peek() == Some(&'"') {
                    chars.next();
                    cur.push('"');
                } else {
                    quoted = false;
                }
            } else {
                cur.push(c);
            }
        } else if c == ',' {
            out.push(std::mem::take(&mut cur));
            at_start = true;
            continue;
        } else if c == '"' && at_start {
            quoted = true;
        } else {
            cur.push(c);
        }
        at_start = false;
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    out.push(cur);
    Ok(out)
}

fn read_csv(dir: &Path, name: &str) -> Result<Csv, ReportError> {
    let full = dir.join(name);
    let path = full.display().to_string();
    let text = std::fs::read_to_string(&full).map_err(|e| ReportError::Read {
        path: path.clone(),
        source: e,
    })?;
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let (_, first) = lines
        .next()
        .ok_or_else(|| data_err(&path, 1, "empty file (no header)"))?;
    let header: Vec<String> = split_line(first)
        .map_err(|m| data_err(&path, 1, m))?
        .into_iter()
        .map(|h| h.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields = split_line(line).map_err(|m| data_err(&path, n, m))?;
        if fields.len() != header.len() {
            return Err(data_err(
                &path,
                n,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        rows.push((n, fields));
    }
    Ok(Csv { path, header, rows })
}

impl Csv {
    /// The indices of the named columns.
    fn columns<const N: usize>(&self, names: [&str; N]) -> Result<[usize; N], ReportError> {
        let mut out = [0; N];
        for (o, name) in out.iter_mut().zip(names) {
            *o = self
                .header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| data_err(&self.path, 1, format!("no column `{name}`")))?;
        }
        Ok(out)
    }

    fn number(&self, line: usize, fields: &[String], col: usize) -> Result<f64, ReportError> {
        let s = fields[col].trim();
        s.parse::<f64>().map_err(|_| {
            data_err(
                &self.path,
                line,
                format!("column `{}`: `{s}` is not a number", self.header[col]),
            )
        })
    }
}

/// Methods in their order of first appearance.
fn push_method(order: &mut Vec<String>, m: &str) -> usize {
    match order.iter().position(|x| x == m) {
        Some(i) => i,
        None => {
            order.push(m.to_string());
            order.len() - 1
        }
    }
}

/// One heat map per method of P(violation) over bearing × miss distance.
fn outcome_figure(dir: &Path) -> Result<Figure, ReportError> {
    let csv = read_csv(dir, OUTCOME_GRID_CSV)?;
    let [m, b_lo, b_hi, d_lo, d_hi, n_enc, p_viol] = csv.columns([
        "method",
        "bearing_lo_deg",
        "bearing_hi_deg",
        "miss_lo",
        "miss_hi",
        "encounters",
        "p_violation",
    ])?;
    // Bin edges in bit patterns, so that equal numbers match exactly.
    struct Cell {
        line: usize,
        method: usize,
        bin: [f64; 4],
        encounters: f64,
        p: f64,
    }
    let mut methods = Vec::new();
    let mut cells = Vec::new();
    for (line, f) in &csv.rows {
        let line = *line;
        let bin = [
            csv.number(line, f, b_lo)?,
            csv.number(line, f, b_hi)?,
            csv.number(line, f, d_lo)?,
            csv.number(line, f, d_hi)?,
        ];
        if bin.iter().any(|v| !v.is_finite()) || bin[1] <= bin[0] || bin[3] <= bin[2] {
            return Err(data_err(
                &csv.path,
                line,
                "bin edges must be finite and increasing",
            ));
        }
        let encounters = csv.number(line, f, n_enc)?;
        let p = csv.number(line, f, p_viol)?;
        if encounters.is_nan() || encounters < 0.0 {
            return Err(data_err(
                &csv.path,
                line,
                "the encounter count must be non-negative",
            ));
        }
        if !(0.0..=1.0).contains(&p) && !p.is_nan() {
            return Err(data_err(
                &csv.path,
                line,
                format!("p_violation = {p} is not a probability"),
            ));
        }
        let method = push_method(&mut methods, f[m].trim());
        cells.push(Cell {
            line,
            method,
            bin,
            encounters,
            p,
        });
    }
    let edges = |lo: usize, hi: usize| {
        let mut e: Vec<f64> = cells.iter().flat_map(|c| [c.bin[lo], c.bin[hi]]).collect();
        e.sort_by(f64::total_cmp);
        e.dedup();
        e
    };
    let xe = edges(0, 1);
    let ye = edges(2, 3);
    let (nx, ny) = (xe.len().saturating_sub(1), ye.len().saturating_sub(1));
    let mut grids = vec![vec![f64::NAN; nx * ny]; methods.len()];
    for c in &cells {
        let find = |e: &[f64], lo: f64, hi: f64| {
            let i = e.iter().position(|&x| x == lo)?;
            (e.get(i + 1) == Some(&hi)).then_some(i)
        };
        let (Some(ix), Some(iy)) = (find(&xe, c.bin[0], c.bin[1]), find(&ye, c.bin[2], c.bin[3]))
        else {
            return Err(data_err(
                &csv.path,
                c.line,
                "the bin overlaps other bins (the bins must form one grid)",
            ));
        };
        // An empty cell has no estimate, whatever the file says.
        grids[c.method][iy * nx + ix] = if c.encounters > 0.0 { c.p } else { f64::NAN };
    }
    let cols = methods.len().clamp(1, 3);
    let rows = methods.len().div_ceil(cols).max(1);
    let mut fig = Figure::with_grid(
        "Outcome over approach bearing × miss distance: weighted P(clearance violation)",
        rows,
        cols,
    );
    for (k, name) in methods.iter().enumerate() {
        fig.push(
            HeatmapChart::new(
                name.clone(),
                "approach bearing [deg]",
                "designed miss distance [m]",
            )
            .grid(xe.clone(), ye.clone(), grids[k].clone())
            .value_range(0.0, 1.0)
            .colorbar_label("P(violation) [-]")
            .cell_labels(grids[k].iter().map(|&p| probability_label(p))),
        );
    }
    if methods.is_empty() {
        fig.push(HeatmapChart::new(
            format!("{OUTCOME_GRID_CSV} has no rows"),
            "approach bearing [deg]",
            "designed miss distance [m]",
        ));
    }
    Ok(fig)
}

/// A probability for a heat-map cell: two decimals, but exact zeros as "0"
/// and small non-zero values as "<.01" (so that they are not read as 0).
fn probability_label(p: f64) -> String {
    if p.is_nan() {
        String::new()
    } else if p == 0.0 {
        "0".into()
    } else if p < 0.005 {
        "<.01".into()
    } else if p > 0.995 && p < 1.0 {
        ">.99".into()
    } else {
        format!("{p:.2}")
    }
}

/// A weighted empirical CDF as a step line, from `(value, weight)` pairs.
/// Non-finite values and non-positive weights are left out.
fn weighted_cdf(mut v: Vec<(f64, f64)>, x_end: f64) -> Vec<(f64, f64)> {
    v.retain(|&(x, w)| x.is_finite() && w.is_finite() && w > 0.0);
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = v.iter().map(|p| p.1).sum();
    let mut out = Vec::with_capacity(2 * v.len() + 2);
    if v.is_empty() || total <= 0.0 {
        return out;
    }
    let mut acc = 0.0;
    let mut i = 0;
    out.push((v[0].0, 0.0));
    while i < v.len() {
        let x = v[i].0;
        while i < v.len() && v[i].0 == x {
            acc += v[i].1;
            i += 1;
        }
        let f = (acc / total).min(1.0);
        out.push((x, out.last().map_or(0.0, |p: &(f64, f64)| p.1)));
        out.push((x, f));
    }
    if let Some(&(x, _)) = out.last() {
        out.push((x.max(x_end), 1.0));
    }
    out
}

/// The weighted `q`-quantile: the smallest value whose CDF reaches `q`.
fn weighted_quantile(cdf: &[(f64, f64)], q: f64) -> Option<f64> {
    cdf.iter().find(|p| p.1 >= q - 1e-12).map(|p| p.0)
}

/// Per method: (value, weight) of max_deflection_deg and |ke_change| over
/// the manoeuvring encounters, and the number of those.
type Deflections = (Vec<(f64, f64)>, Vec<(f64, f64)>, usize);

fn read_deflections(dir: &Path) -> Result<(Vec<String>, Vec<Deflections>), ReportError> {
    let csv = read_csv(dir, DEFLECTIONS_CSV)?;
    let [m, w, a, d, ke] = csv.columns([
        "method",
        "weight",
        "alert",
        "max_deflection_deg",
        "ke_change",
    ])?;
    let mut methods = Vec::new();
    let mut data: Vec<Deflections> = Vec::new();
    for (line, f) in &csv.rows {
        let line = *line;
        let weight = csv.number(line, f, w)?;
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(data_err(
                &csv.path,
                line,
                format!("weight = {weight} (must be finite and non-negative)"),
            ));
        }
        let alert = csv.number(line, f, a)?;
        if alert != 0.0 && alert != 1.0 {
            return Err(data_err(
                &csv.path,
                line,
                format!("alert = {alert} (must be 0 or 1)"),
            ));
        }
        let defl = csv.number(line, f, d)?;
        let dke = csv.number(line, f, ke)?;
        let k = push_method(&mut methods, f[m].trim());
        if k == data.len() {
            data.push((Vec::new(), Vec::new(), 0));
        }
        if alert == 1.0 {
            let e = &mut data[k];
            e.0.push((defl, weight));
            e.1.push((dke.abs(), weight));
            e.2 += 1;
        }
    }
    Ok((methods, data))
}

/// One CDF panel: every method's line, the x axis ending at `x_hi`.
fn cdf_panel(
    title: String,
    x: &str,
    methods: &[String],
    counts: &[usize],
    cdfs: &[Vec<(f64, f64)>],
    x_hi: f64,
) -> TimeSeriesChart {
    let mut chart = TimeSeriesChart::new(title, x, "weighted CDF [-]")
        .x_range(0.0, x_hi)
        .y_range(0.0, 1.0)
        .legend(LegendPos::LowerRight);
    for (k, name) in methods.iter().enumerate() {
        let label = match weighted_quantile(&cdfs[k], CLIP_QUANTILE) {
            Some(q) if counts[k] > 0 => {
                format!("{name} (n = {}, p99 = {})", counts[k], num_short(q))
            }
            _ => format!("{name} (never manoeuvres)"),
        };
        // Continue every line to the right edge.
        let mut pts = cdfs[k].clone();
        if let Some(last) = pts.last_mut() {
            last.0 = last.0.max(x_hi * 2.0);
        }
        chart = chart.series(Series::new(label, pts).color(palette(k)));
    }
    chart
}

fn deflections_figure(dir: &Path) -> Result<Figure, ReportError> {
    let (methods, data) = read_deflections(dir)?;
    let counts: Vec<usize> = data.iter().map(|d| d.2).collect();
    // The 99th percentiles of every method, largest first.
    let p99s = |cdfs: &[Vec<(f64, f64)>]| {
        let mut q: Vec<f64> = cdfs
            .iter()
            .filter_map(|c| weighted_quantile(c, CLIP_QUANTILE))
            .filter(|q| q.is_finite() && *q > 0.0)
            .collect();
        q.sort_by(|a, b| b.total_cmp(a));
        q
    };
    let defl: Vec<_> = data
        .iter()
        .map(|d| weighted_cdf(d.0.clone(), 0.0))
        .collect();
    let ke: Vec<_> = data
        .iter()
        .map(|d| weighted_cdf(d.1.clone(), 0.0))
        .collect();
    let (qd, qk) = (p99s(&defl), p99s(&ke));
    let end = |q: &[f64]| q.first().copied().unwrap_or(1.0);
    let mut panels = vec![cdf_panel(
        format!(
            "Largest deflection (x to the largest 99th percentile, {} deg)",
            num_short(end(&qd))
        ),
        "max_deflection_deg [deg]",
        &methods,
        &counts,
        &defl,
        end(&qd),
    )];
    // One method far beyond the rest squeezes the others against the axis:
    // then a second panel zooms in on them.
    if qd.len() >= 2 && qd[0] > 2.5 * qd[1] {
        panels.push(cdf_panel(
            format!(
                "Largest deflection, zoom (x to the 2nd-largest 99th percentile, {} deg)",
                num_short(qd[1])
            ),
            "max_deflection_deg [deg]",
            &methods,
            &counts,
            &defl,
            qd[1],
        ));
    }
    panels.push(cdf_panel(
        format!(
            "Kinetic-energy change (x to the largest 99th percentile, {} m²/s²)",
            num_short(end(&qk))
        ),
        "|ke_change| [m²/s²]",
        &methods,
        &counts,
        &ke,
        end(&qk),
    ));
    let mut fig = Figure::with_grid(
        "Distribution of deflections per method (weighted, over the encounters with an alert)",
        1,
        panels.len(),
    );
    for p in panels {
        fig.push(p);
    }
    Ok(fig)
}

/// A short number for titles (3 significant digits).
fn num_short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (2 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

/// `campaign.html`: the summary table (transposed, one column per method,
/// when there is a `method` column) and the figures.
fn write_html(dir: &Path, figures: &[FigureFile]) -> Result<(), ReportError> {
    let csv = read_csv(dir, SUMMARY_CSV)?;
    for f in figures {
        for p in [&f.png, &f.svg] {
            if !dir.join(p).is_file() {
                return Err(ReportError::Io {
                    path: dir.join(p).display().to_string(),
                    source: std::io::Error::new(std::io::ErrorKind::NotFound, "figure missing"),
                });
            }
        }
    }
    let cell = |s: &str| -> String {
        match s.trim().parse::<f64>() {
            Ok(x) if !s.trim().is_empty() => num(x),
            _ => esc(s.trim()),
        }
    };
    let name = dir
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    let title = format!("Monte Carlo campaign: {name}");
    let mut html = String::new();
    let _ = write!(
        html,
        r#"{head}<p>From <code>{summary}</code>, <code>{grid}</code> and <code>{defl}</code> in this directory.
Probabilities are weighted by the encounters' importance weights.</p>
<h2>Summary</h2>
"#,
        head = crate::html::page_head(&title, figures.len()),
        summary = SUMMARY_CSV,
        grid = OUTCOME_GRID_CSV,
        defl = DEFLECTIONS_CSV,
    );
    html.push_str("<table>");
    match csv.header.iter().position(|h| h == "method") {
        Some(mc) => {
            html.push_str("<thead><tr><th>field</th>");
            for (_, r) in &csv.rows {
                let _ = write!(html, "<th>{}</th>", esc(r[mc].trim()));
            }
            html.push_str("</tr></thead><tbody>");
            for (c, h) in csv.header.iter().enumerate().filter(|&(c, _)| c != mc) {
                let _ = write!(html, "<tr><td>{}</td>", esc(h));
                for (_, r) in &csv.rows {
                    let _ = write!(html, "<td>{}</td>", cell(&r[c]));
                }
                html.push_str("</tr>");
            }
        }
        None => {
            html.push_str("<thead><tr>");
            for h in &csv.header {
                let _ = write!(html, "<th>{}</th>", esc(h));
            }
            html.push_str("</tr></thead><tbody>");
            for (_, r) in &csv.rows {
                html.push_str("<tr>");
                for v in r {
                    let _ = write!(html, "<td>{}</td>", cell(v));
                }
                html.push_str("</tr>");
            }
        }
    }
    html.push_str("</tbody></table>\n<h2>Figures</h2>\n");
    for f in figures {
        let png = esc(&f.png.to_string_lossy());
        let svg = esc(&f.svg.to_string_lossy());
        let _ = writeln!(
            html,
            "<figure><a href=\"{svg}\"><img src=\"{png}\" width=\"{}\" height=\"{}\" alt=\"{c}\" class=\"figure\"></a><figcaption>{c} (<a href=\"{png}\">PNG</a>, <a href=\"{svg}\">SVG</a>)</figcaption></figure>",
            f.size.0,
            f.size.1,
            c = esc(&f.caption)
        );
    }
    html.push_str("</body></html>\n");
    crate::html::write_page(dir, CAMPAIGN_HTML, &html)
}

/// The outcome figure's size: every heat map gets the same panel size.
fn outcome_size(fig: &Figure) -> (u32, u32) {
    let (_, (rows, cols)) = fig.cells();
    (
        OUTCOME_PANEL.0 * cols as u32,
        OUTCOME_PANEL.1 * rows as u32 + OUTCOME_TITLE_H,
    )
}

/// Reads the CSV files of a campaign in `dir` and writes into `dir`
/// `campaign_outcome.png` / `.svg` (P(clearance violation) over approach
/// bearing × miss distance, one heat map per method),
/// `campaign_deflections.png` / `.svg` (weighted CDFs of the largest
/// deflection and of |ke_change| over the manoeuvring encounters) and
/// `campaign.html` (the summary table and both figures). Returns the two
/// figures. Every input is checked first: a missing file or a malformed row
/// is an error naming the file (and line), and nothing is written then.
pub fn draw_campaign(dir: &Path) -> Result<Vec<FigureFile>, ReportError> {
    let outcome = outcome_figure(dir)?;
    let deflections = deflections_figure(dir)?;
    // Check the summary before writing anything.
    read_csv(dir, SUMMARY_CSV)?;
    let files = vec![
        write(
            dir,
            "campaign_outcome",
            "Outcome over approach bearing × miss distance: weighted P(clearance violation) per method and bin (hatched grey: no encounters)".to_string(),
            &outcome,
            outcome_size(&outcome),
        )?,
        write(
            dir,
            "campaign_deflections",
            "Distribution of deflections per method: weighted CDFs over the encounters with an alert".to_string(),
            &deflections,
            (
                DEFLECTION_PANEL.0 * deflections.panels().count().max(1) as u32,
                DEFLECTION_PANEL.1,
            ),
        )?,
    ];
    write_html(dir, &files)?;
    Ok(files)
}

/// The methods and their rows, for tests of the readers.
#[cfg(test)]
fn grid_methods(dir: &Path) -> Result<std::collections::BTreeMap<String, usize>, ReportError> {
    let csv = read_csv(dir, OUTCOME_GRID_CSV)?;
    let [m] = csv.columns(["method"])?;
    let mut out = std::collections::BTreeMap::new();
    for (_, f) in &csv.rows {
        *out.entry(f[m].clone()).or_insert(0) += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_lines_split_with_quotes() {
        assert_eq!(split_line("a,b,,c").unwrap(), ["a", "b", "", "c"]);
        assert_eq!(
            split_line("\"x,y\",\"say \"\"hi\"\"\",z").unwrap(),
            ["x,y", "say \"hi\"", "z"]
        );
        assert!(split_line("\"open").is_err());
    }

    #[test]
    fn cdf_is_weighted_and_steps() {
        let c = weighted_cdf(
            vec![(2.0, 1.0), (1.0, 3.0), (f64::NAN, 5.0), (3.0, 0.0)],
            10.0,
        );
        assert_eq!(
            c,
            vec![
                (1.0, 0.0),
                (1.0, 0.0),
                (1.0, 0.75),
                (2.0, 0.75),
                (2.0, 1.0),
                (10.0, 1.0)
            ]
        );
        assert_eq!(weighted_quantile(&c, 0.5), Some(1.0));
        assert_eq!(weighted_quantile(&c, 0.99), Some(2.0));
        assert!(weighted_cdf(vec![], 1.0).is_empty());
    }

    #[test]
    fn short_numbers() {
        assert_eq!(num_short(12.3456), "12.3");
        assert_eq!(num_short(0.012345), "0.0123");
        assert_eq!(num_short(4.0), "4.00");
        assert_eq!(probability_label(0.0), "0");
        assert_eq!(probability_label(0.004), "<.01");
        assert_eq!(probability_label(0.849), "0.85");
        assert_eq!(probability_label(1.0), "1.00");
        assert_eq!(probability_label(f64::NAN), "");
    }

    #[test]
    fn fixture_methods() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/campaign");
        let m = grid_methods(&dir).unwrap();
        assert!(m.values().all(|&n| n == 120), "{m:?}");
    }
}
