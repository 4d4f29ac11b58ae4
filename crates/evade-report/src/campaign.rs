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
/// The per-encounter results (optional: intervals and the closest
/// encounters come from it).
pub const ENCOUNTERS_CSV: &str = "encounters.csv";
/// The campaign's settings as run (optional).
pub const CAMPAIGN_TOML: &str = "campaign.toml";
/// The page written next to the figures.
pub const CAMPAIGN_HTML: &str = "campaign.html";

/// Pixel sizes of the two figures.
/// Size of one heat map of the outcome figure, and the height of its title.
const OUTCOME_PANEL: (u32, u32) = (1100, 960);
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
fn outcome_figure(dir: &Path, enc: Option<&Encounters>) -> Result<Figure, ReportError> {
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
    let mut counts = vec![vec![0.0; nx * ny]; methods.len()];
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
        counts[c.method][iy * nx + ix] = c.encounters;
    }
    let intervals = enc.map(|e| cell_intervals(e, &methods, &xe, &ye));
    let cols = methods.len().clamp(1, 2);
    let rows = methods.len().div_ceil(cols).max(1);
    let mut fig = Figure::with_grid(
        "Outcome over approach bearing × miss distance: weighted P(clearance violation)",
        rows,
        cols,
    );
    fig.subtitle(if intervals.is_some() {
        "In every cell: P(violation), its 95 % Wilson interval (at the cell's effective sample size) and the number of encounters n."
    } else {
        "In every cell: P(violation) and the number of encounters n (no encounters.csv: no intervals)."
    });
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
            .cell_labels((0..nx * ny).map(|c| {
                let p = grids[k][c];
                if p.is_nan() {
                    return String::new();
                }
                let n = counts[k][c];
                match intervals.as_ref().and_then(|iv| iv[k][c]) {
                    Some((lo, hi)) => format!(
                        "{}\n{}–{}\nn={n}",
                        probability_label(p),
                        short_p(lo),
                        short_p(hi)
                    ),
                    None => format!("{}\nn={n}", probability_label(p)),
                }
            })),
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

/// A probability in few characters: ".83", ".004", "0", "1".
fn short_p(p: f64) -> String {
    if p <= 0.0 {
        "0".into()
    } else if p >= 1.0 {
        "1".into()
    } else if p < 0.01 {
        format!("{p:.3}").trim_start_matches('0').to_string()
    } else {
        format!("{p:.2}").trim_start_matches('0').to_string()
    }
}

/// The columns of `encounters.csv` the page and the heat maps use: per
/// encounter its index, weight, approach bearing and designed miss
/// distance, and per method the violation flag and the minimum separation.
pub(crate) struct Encounters {
    methods: Vec<String>,
    index: Vec<u64>,
    weight: Vec<f64>,
    bearing: Vec<f64>,
    miss: Vec<f64>,
    violation: Vec<Vec<bool>>,
    min_separation: Vec<Vec<f64>>,
}

/// Reads `encounters.csv` line by line (it can be large); `None` when the
/// file is absent. Methods are those with a `METHOD.clearance_violation` column.
fn read_encounters(dir: &Path) -> Result<Option<Encounters>, ReportError> {
    use std::io::BufRead;
    let full = dir.join(ENCOUNTERS_CSV);
    let path = full.display().to_string();
    let file = match std::fs::File::open(&full) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(ReportError::Read { path, source: e }),
    };
    let mut lines = std::io::BufReader::new(file).lines();
    let read = |l: Option<std::io::Result<String>>| -> Result<Option<String>, ReportError> {
        l.transpose().map_err(|e| ReportError::Read {
            path: path.clone(),
            source: e,
        })
    };
    let Some(head) = read(lines.next())? else {
        return Err(data_err(&path, 1, "empty file (no header)"));
    };
    let header: Vec<String> = split_line(&head).map_err(|m| data_err(&path, 1, m))?;
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| data_err(&path, 1, format!("no column `{name}`")))
    };
    let (ci, cw, cb, cm) = (
        col("index")?,
        col("weight")?,
        col("approach_bearing_deg")?,
        col("miss_distance")?,
    );
    let methods: Vec<String> = header
        .iter()
        .filter_map(|h| h.strip_suffix(".clearance_violation").map(str::to_string))
        .collect();
    let per: Vec<(usize, usize)> = methods
        .iter()
        .map(|m| {
            Ok((
                col(&format!("{m}.clearance_violation"))?,
                col(&format!("{m}.min_separation"))?,
            ))
        })
        .collect::<Result<_, ReportError>>()?;
    let mut e = Encounters {
        violation: vec![Vec::new(); methods.len()],
        min_separation: vec![Vec::new(); methods.len()],
        methods,
        index: Vec::new(),
        weight: Vec::new(),
        bearing: Vec::new(),
        miss: Vec::new(),
    };
    let mut n = 1;
    while let Some(line) = read(lines.next())? {
        n += 1;
        if line.trim().is_empty() {
            continue;
        }
        let f = split_line(&line).map_err(|m| data_err(&path, n, m))?;
        if f.len() != header.len() {
            return Err(data_err(
                &path,
                n,
                format!("{} fields, the header has {}", f.len(), header.len()),
            ));
        }
        let num = |c: usize| {
            f[c].trim().parse::<f64>().map_err(|_| {
                data_err(
                    &path,
                    n,
                    format!("column `{}`: `{}` is not a number", header[c], f[c].trim()),
                )
            })
        };
        e.index.push(num(ci)? as u64);
        e.weight.push(num(cw)?);
        e.bearing.push(num(cb)?);
        e.miss.push(num(cm)?);
        for (k, &(v, d)) in per.iter().enumerate() {
            e.violation[k].push(num(v)? != 0.0);
            e.min_separation[k].push(num(d)?);
        }
    }
    Ok(Some(e))
}

/// The 95 % Wilson interval of P(violation) of every method (in `methods`'
/// order) and cell of the grid with edges `xe` × `ye`, with the campaign's
/// own weighted-proportion estimator; `None` for empty cells.
#[allow(clippy::type_complexity)]
fn cell_intervals(
    e: &Encounters,
    methods: &[String],
    xe: &[f64],
    ye: &[f64],
) -> Vec<Vec<Option<(f64, f64)>>> {
    let (nx, ny) = (xe.len().saturating_sub(1), ye.len().saturating_sub(1));
    let bin = |edges: &[f64], v: f64| {
        let i = edges.partition_point(|&x| x <= v);
        (i >= 1 && i <= edges.len() && v <= edges[edges.len() - 1])
            .then(|| (i - 1).min(edges.len() - 2))
    };
    let cell: Vec<Option<usize>> = (0..e.weight.len())
        .map(|r| Some(bin(ye, e.miss[r])? * nx + bin(xe, e.bearing[r])?))
        .collect();
    methods
        .iter()
        .map(|m| {
            let Some(k) = e.methods.iter().position(|x| x == m) else {
                return vec![None; nx * ny];
            };
            let mut flags = vec![Vec::new(); nx * ny];
            let mut weights = vec![Vec::new(); nx * ny];
            for (r, c) in cell.iter().enumerate() {
                if let Some(c) = *c {
                    flags[c].push(e.violation[k][r]);
                    weights[c].push(e.weight[r]);
                }
            }
            (0..nx * ny)
                .map(|c| {
                    (!flags[c].is_empty()).then(|| {
                        let p = evade_campaign::stats::proportion(&flags[c], &weights[c]);
                        (p.low, p.high)
                    })
                })
                .collect()
        })
        .collect()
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
    let mut chart = TimeSeriesChart::new(title, x, "fraction of the encounters with an alert [-]")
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
        "largest deflection during the encounter [deg]",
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
            "largest deflection during the encounter [deg]",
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
        "|ΔKE| = |½(|v_end|² − |v_start|²)| [m²/s²]",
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
    // Round-off (e.g. a |ΔKE| of 5e-13 m²/s²) is zero.
    if x.abs() < 1e-9 || !x.is_finite() {
        return if x.is_finite() {
            "0".into()
        } else {
            format!("{x}")
        };
    }
    if x == 0.0 {
        return format!("{x}");
    }
    let mag = libm::log10(x.abs()).floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (2 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

/// A probability as a percentage, plainly: "21.8 %", "0.314 %", "0 %",
/// "< 0.001 %".
fn pct(p: f64) -> String {
    if p.is_nan() {
        "—".into()
    } else if p < 1e-9 {
        "0 %".into()
    } else if p < 1e-5 {
        "< 0.001 %".into()
    } else {
        format!("{} %", crate::html::sig(100.0 * p, 3))
    }
}

/// A value over its interval, in one table cell.
fn with_interval(v: String, lo: String, hi: String) -> String {
    format!("{v}<br><span class=\"ci\">{lo} – {hi}</span>")
}

/// A ratio or a physical value with 3 significant digits, tiny ones 0.
/// A count: a whole number with thousands separators ("20,000"; "—" when
/// not a finite number).
fn count(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if x < 0.0 {
        out.insert(0, '−');
    }
    out
}

fn plain(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else if x.abs() < 1e-4 {
        "0".into()
    } else {
        crate::html::sig(x, 3)
    }
}

/// The key settings of the campaign, from `campaign.toml` when present.
fn settings_html(html: &mut String, dir: &Path) {
    let text = std::fs::read_to_string(dir.join(CAMPAIGN_TOML)).ok();
    let Some(c) = text
        .as_deref()
        .and_then(|t| evade_campaign::Campaign::from_toml(t).ok())
    else {
        html.push_str("<p>No readable <code>campaign.toml</code> in this directory: the settings are not known.</p>");
        return;
    };
    let lim = c.vehicle.limits();
    let e = &c.encounter;
    let sensor = match c.sensor.model {
        evade_campaign::SensorModel::Ideal => format!("ideal (true state within {} m)", c.sensor.range),
        _ => format!(
            "onboard radar and tracker: range {} m, field of view ±{}°, range σ {} m, bearing σ {}°, {} % dropout, every {} s, {} s latency",
            c.sensor.range, c.sensor.fov_half_angle_deg, c.sensor.range_std, c.sensor.bearing_std_deg, 100.0 * c.sensor.dropout, c.sensor.period, c.sensor.latency
        ),
    };
    let rows: Vec<(&str, String)> = vec![
        ("encounters, seed", format!("{}, seed {}", c.encounters, c.seed)),
        ("methods", c.method_list().iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")),
        ("vehicles (both)", format!(
            "{} preset: radius {} m, acceleration ≤ {} m/s², turn rate ≤ {} rad/s, speed {}–{} m/s",
            c.vehicle.preset, c.vehicle.radius(), lim.max_acceleration, lim.max_turn_rate, lim.min_speed, lim.max_speed
        )),
        ("protected radius R", format!("{} m (clearance {} m); a hit is d < {} m", c.protected_radius(), e.clearance, c.hit_radius())),
        ("encounter model", format!(
            "own speed {}–{} m/s, intruder {}–{} m/s, designed miss 0–{} R, closest approach after {}–{} s, intruder manoeuvres with probability {}, importance sampling {}",
            e.own_speed[0], e.own_speed[1], e.intruder_speed[0], e.intruder_speed[1], e.miss_max_factor, e.time_to_cpa[0], e.time_to_cpa[1], e.manoeuvre_probability, if e.importance_sampling { "on" } else { "off" }
        )),
        ("sensing", sensor),
        ("our law (cts)", {
            let t = &c.cts;
            let on = |b: bool| if b { "on" } else { "off" };
            format!(
                "gain k = {} per evading vehicle, evasion zone {} m; robust profile (cts, cts-coop): margin {}σ{}{}{} (cap {}·R), time-based activation {} (factor {}), limit-aware plane {}, hysteresis {}; cts-paper: the paper's profile",
                t.gain,
                if t.zone_radius > 0.0 { t.zone_radius.to_string() } else { "2R".into() },
                t.margin_sigmas,
                if t.margin_horizon { " over the correction horizon" } else { " to closest approach" },
                if t.margin_process_noise { ", engaged with the track's process noise" } else { "" },
                if t.delay_margin { " + v_t·τ" } else { "" },
                t.margin_max_fraction,
                on(t.time_activation),
                t.activation_factor,
                on(t.limit_aware_plane),
                t.hysteresis,
            )
        }),
        ("integration", format!(
            "RK4, dt = {} s, violation tolerance {} m; {}; {}; {}{}",
            c.simulation.dt,
            c.simulation.violation_tolerance,
            if c.simulation.control_period > 0.0 { format!("the evaders' methods every {} s, held in between", c.simulation.control_period) } else { "the evaders' methods at every stage".to_string() },
            if c.simulation.coast { "coasted in closed form where nothing can change" } else { "every step integrated" },
            if c.simulation.adaptive { format!("steps of up to {} s where no method changes its mode ({} s along straight lines), local error estimate ≤ {}", c.simulation.adaptive_max_step, c.simulation.adaptive_max_straight_step.max(c.simulation.adaptive_max_step), c.simulation.adaptive_tolerance) } else { "every integrated step dt".to_string() },
            if c.simulation.coast_while_waiting { "; straight lines coasted while the robust law waits for its activation" } else { "" },
        )),
    ];
    html.push_str("<table class=\"settings\">");
    for (k, v) in rows {
        let _ = write!(html, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    }
    html.push_str("</table>");
    if let Some(t) = text {
        let _ = write!(
            html,
            "<details><summary>campaign.toml, exactly as run</summary><pre>{}</pre></details>",
            esc(&t)
        );
    }
}

/// `campaign.html`: the results sorted by P(violation), what they mean, the
/// settings, the figures, the closest encounters, and the raw summary.
fn write_html(
    dir: &Path,
    figures: &[FigureFile],
    enc: Option<&Encounters>,
) -> Result<(), ReportError> {
    let csv = read_csv(dir, SUMMARY_CSV)?;
    for f in figures {
        crate::html::check_exists(dir, f)?;
    }
    let col = |name: &str| csv.header.iter().position(|h| h == name);
    let get = |r: &[String], name: &str| -> f64 {
        col(name)
            .and_then(|c| r[c].trim().parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let name = |r: &[String]| {
        col("method")
            .map(|c| r[c].trim().to_string())
            .unwrap_or_default()
    };
    let mut rows: Vec<&Vec<String>> = csv.rows.iter().map(|(_, r)| r).collect();
    rows.sort_by(|a, b| {
        get(a, "p_violation")
            .total_cmp(&get(b, "p_violation"))
            .then(get(a, "p_hit").total_cmp(&get(b, "p_hit")))
    });
    let encounters = rows.first().map_or(f64::NAN, |r| get(r, "encounters"));
    let mut html = String::new();
    let _ = write!(
        html,
        "<p class=\"lead\">{} sampled two-vehicle encounters, each flown by every method from the same start with the same sensor noise. Methods are sorted from the safest (smallest probability of entering the protected sphere R) to the least safe; <code>none</code> does not avoid and is the reference of the risk ratio.</p>",
        count(encounters)
    );
    html.push_str("<section id=\"results\"><h2>Results</h2><table><thead><tr><th>method</th><th>P(inside R)<br><span class=\"ci\">95 % Wilson interval</span></th><th>risk ratio against none<br><span class=\"ci\">95 % bootstrap interval</span></th><th>P(hit)<br><span class=\"ci\">95 % Wilson interval</span></th><th>alert rate<br><span class=\"ci\">95 % Wilson interval</span></th><th>induced violations (rate)</th><th>largest deflection: mean / 95th pct. [deg]</th><th>|ΔKE| 95th pct. [m²/s²]</th><th>min. separation 5th pct. [m]</th></tr></thead><tbody>");
    for r in &rows {
        let m = name(r);
        let _ = write!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} ({})</td><td>{} / {}</td><td>{}</td><td>{}</td></tr>",
            esc(&m),
            with_interval(pct(get(r, "p_violation")), pct(get(r, "p_violation_low")), pct(get(r, "p_violation_high"))),
            with_interval(plain(get(r, "risk_ratio")), plain(get(r, "ci_low")), plain(get(r, "ci_high"))),
            with_interval(pct(get(r, "p_hit")), pct(get(r, "p_hit_low")), pct(get(r, "p_hit_high"))),
            with_interval(pct(get(r, "alert_rate")), pct(get(r, "alert_rate_low")), pct(get(r, "alert_rate_high"))),
            count(get(r, "induced_violations")), pct(get(r, "induced_rate")),
            plain(get(r, "mean_max_deflection_deg")), plain(get(r, "p95_max_deflection_deg")),
            plain(get(r, "p95_abs_ke_change")),
            plain(get(r, "p5_min_separation")),
        );
    }
    html.push_str("</tbody></table>");
    if let Some(best) = rows.iter().find(|r| name(r) != "none") {
        let p = get(best, "p_violation");
        let outcome = if p > 0.0 {
            format!(
                "an encounter ends inside R with probability {} (95 % interval {} to {}), {} times as often as without avoidance",
                pct(p),
                pct(get(best, "p_violation_low")),
                pct(get(best, "p_violation_high")),
                plain(get(best, "risk_ratio"))
            )
        } else {
            format!(
                "no encounter ended inside R (the probability is below {} with 95 % confidence)",
                pct(get(best, "p_violation_high"))
            )
        };
        let _ = write!(
            html,
            "<p class=\"finding\">Reading the first row: with <b>{}</b> {outcome}; it manoeuvres in {} of the encounters.</p>",
            esc(&name(best)),
            pct(get(best, "alert_rate")),
        );
    }
    html.push_str("</section>");
    html.push_str(r#"<section id="meaning"><h2>What the numbers mean</h2><dl>
<dt>P(inside R), P(hit)</dt><dd>The probability that the two vehicles come closer than the protected radius R (a clearance violation) or than the sum of their radii (a hit), weighted by the encounters' importance weights so that it estimates the probability under the encounter model, not under the sampling. The interval is Wilson's 95 % score interval at the effective sample size of the weighted estimate.</dd>
<dt>Risk ratio</dt><dd>P(inside R | method) / P(inside R | none) on the same encounters: 0.01 means a hundred times fewer violations than not avoiding. Its interval (the <code>ci_low</code>, <code>ci_high</code> columns of summary.csv) comes from a paired bootstrap over the encounters (1,000 replicates, 2.5 and 97.5 percentiles).</dd>
<dt>Alert rate</dt><dd>The weighted fraction of encounters in which the method manoeuvred at all.</dd>
<dt>Induced violations</dt><dd>Encounters that are safe without avoidance but end inside R with the method (count, and weighted rate).</dd>
<dt>Deflection, ΔKE, separation</dt><dd>The largest angle between the ownship's velocity and its initial velocity during the encounter; the change of its specific kinetic energy ½(|v_end|² − |v_start|²); the smallest distance of the pair. Percentiles are weighted.</dd>
</dl></section>"#);
    html.push_str("<section id=\"settings\"><h2>Settings</h2>");
    settings_html(&mut html, dir);
    html.push_str("</section><section id=\"figures\"><h2>Figures</h2>");
    for f in figures {
        html.push_str(&crate::html::figure_html(f, "wide"));
    }
    html.push_str("</section>");
    if let Some(e) = enc {
        html.push_str("<section id=\"closest\"><h2>The closest encounters</h2><p>Per method, the five encounters with the smallest separation (their index regenerates them: the generator is seeded by the campaign seed and the index). The encounters carry no trajectories, so there is no 3D viewer of them; <code>evade</code> can fly one again from its index.</p><table><thead><tr><th>method</th><th>encounter</th><th>min. separation [m]</th><th>approach bearing [deg]</th><th>designed miss [m]</th><th>weight</th></tr></thead><tbody>");
        for (k, m) in e.methods.iter().enumerate().filter(|(_, m)| *m != "none") {
            let mut order: Vec<usize> = (0..e.index.len()).collect();
            order.sort_by(|&a, &b| e.min_separation[k][a].total_cmp(&e.min_separation[k][b]));
            for &i in order.iter().take(5) {
                let _ = write!(
                    html,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(m),
                    e.index[i],
                    plain(e.min_separation[k][i]),
                    plain(e.bearing[i]),
                    plain(e.miss[i]),
                    plain(e.weight[i])
                );
            }
        }
        html.push_str("</tbody></table></section>");
    }
    html.push_str("<section id=\"raw\"><h2>summary.csv</h2><details><summary>Every column, as written</summary><table><thead><tr><th>column</th>");
    for r in &rows {
        let _ = write!(html, "<th>{}</th>", esc(&name(r)));
    }
    html.push_str("</tr></thead><tbody>");
    for (c, h) in csv
        .header
        .iter()
        .enumerate()
        .filter(|(_, h)| *h != "method")
    {
        let _ = write!(html, "<tr><td>{}</td>", esc(h));
        for r in &rows {
            let v = r[c].trim();
            let _ = write!(
                html,
                "<td>{}</td>",
                v.parse::<f64>().map(num).unwrap_or_else(|_| esc(v))
            );
        }
        html.push_str("</tr>");
    }
    html.push_str("</tbody></table></details></section>");
    let nav: Vec<(String, String)> = [
        ("results", "Results"),
        ("meaning", "What the numbers mean"),
        ("settings", "Settings"),
        ("figures", "Figures"),
        ("closest", "Closest encounters"),
        ("raw", "summary.csv"),
    ]
    .into_iter()
    .filter(|(id, _)| *id != "closest" || enc.is_some())
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    let title = format!(
        "Monte Carlo campaign: {} encounters, {} methods",
        count(encounters),
        rows.len()
    );
    let page = crate::html::page(&title, &nav, figures.len(), &html);
    crate::html::write_page(dir, CAMPAIGN_HTML, &page)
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
    let enc = read_encounters(dir)?;
    let outcome = outcome_figure(dir, enc.as_ref())?;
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
    write_html(dir, &files, enc.as_ref())?;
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

#[cfg(test)]
mod interval_tests {
    use super::*;

    #[test]
    fn cell_intervals_bin_like_the_grid_and_use_the_weights() {
        // Two cells along x; cell 0 holds 3 encounters (one violated, weight 2),
        // cell 1 one encounter, and one encounter is outside the grid.
        let e = Encounters {
            methods: vec!["cts".into()],
            index: vec![0, 1, 2, 3, 4],
            weight: vec![2.0, 1.0, 1.0, 1.0, 1.0],
            bearing: vec![10.0, 20.0, 179.9, 180.0, 400.0],
            miss: vec![1.0, 1.0, 1.0, 1.0, 1.0],
            violation: vec![vec![true, false, false, false, false]],
            min_separation: vec![vec![1.0; 5]],
        };
        let iv = cell_intervals(
            &e,
            &["cts".into(), "vo".into()],
            &[0.0, 180.0, 360.0],
            &[0.0, 10.0],
        );
        let (lo, hi) = iv[0][0].expect("cell 0 has encounters");
        let p = evade_campaign::stats::proportion(&[true, false, false], &[2.0, 1.0, 1.0]);
        assert_eq!((lo, hi), (p.low, p.high));
        assert!(lo < 0.5 && hi > 0.5);
        assert!(iv[0][1].is_some());
        assert_eq!(
            iv[1],
            vec![None, None],
            "a method without columns has no intervals"
        );
    }

    #[test]
    fn plain_numbers() {
        assert_eq!(pct(0.0031413), "0.314 %");
        assert_eq!(pct(4.974e-13), "0 %");
        assert_eq!(pct(3e-6), "< 0.001 %");
        assert_eq!(pct(0.0), "0 %");
        assert_eq!(plain(4.618e-13), "0");
        assert_eq!(plain(0.0143978), "0.0144");
        assert_eq!(short_p(0.8312), ".83");
        assert_eq!(short_p(0.00412), ".004");
    }

    #[test]
    fn counts_are_whole_numbers_with_separators() {
        // Regression: the page's title read "64.0 encounters" (three
        // significant digits of a count).
        assert_eq!(count(64.0), "64");
        assert_eq!(count(1.0), "1");
        assert_eq!(count(20_000.0), "20,000");
        assert_eq!(count(1_234_567.0), "1,234,567");
        assert_eq!(count(0.0), "0");
        assert_eq!(count(f64::NAN), "—");
    }
}
