//! The campaign figures and page, from trimmed CSV files of a real campaign
//! (`tests/fixtures/campaign/`, see its README).

use evade_report::campaign::{CAMPAIGN_HTML, DEFLECTIONS_CSV, OUTCOME_GRID_CSV, SUMMARY_CSV};
use evade_report::{draw_campaign, ReportError};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/campaign")
}

/// A scratch directory holding a copy of the fixtures.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for f in [OUTCOME_GRID_CSV, DEFLECTIONS_CSV, SUMMARY_CSV] {
        std::fs::copy(fixtures().join(f), dir.path().join(f)).unwrap();
    }
    dir
}

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

fn svg_size(path: &Path) -> (u32, u32) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
    let tag = &text[text.find("<svg").unwrap()..];
    let tag = &tag[..tag.find('>').unwrap()];
    let attr = |name: &str| -> u32 {
        let key = format!(" {name}=\"");
        let i = tag.find(&key).unwrap() + key.len();
        tag[i..i + tag[i..].find('"').unwrap()].parse().unwrap()
    };
    (attr("width"), attr("height"))
}

/// Every `src="…"` and `href="…"` value of a page.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(key) {
            rest = &rest[i + key.len()..];
            let end = rest.find('"').unwrap();
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn draws_both_figures_and_the_page() {
    let dir = scratch();
    let files = draw_campaign(dir.path()).unwrap();
    let names: Vec<_> = files
        .iter()
        .map(|f| f.png.to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["campaign_outcome.png", "campaign_deflections.png"]);
    for f in &files {
        assert_eq!(
            png_size(&dir.path().join(&f.png)),
            f.size,
            "{}",
            f.png.display()
        );
        assert_eq!(
            svg_size(&dir.path().join(&f.svg)),
            f.size,
            "{}",
            f.svg.display()
        );
        assert!(!f.caption.is_empty());
    }
    let html = std::fs::read_to_string(dir.path().join(CAMPAIGN_HTML)).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    // The summary table: one column per method of summary.csv.
    for m in [
        "<th>none</th>",
        "<th>cts</th>",
        "<th>orca</th>",
        "<td>p_violation</td>",
    ] {
        assert!(html.contains(m), "{m}");
    }
    // The results are sorted from the safest: orca, cts, then none; plain
    // percentages, no scientific notation, the intervals labelled.
    let results = &html[html.find("id=\"results\"").unwrap()..html.find("id=\"meaning\"").unwrap()];
    let at = |m: &str| {
        results
            .find(&format!("<tr><td>{m}</td>"))
            .unwrap_or_else(|| panic!("{m} row"))
    };
    assert!(
        at("orca") < at("cts") && at("cts") < at("none"),
        "{results}"
    );
    assert!(!results.contains("e-"), "{results}");
    assert!(
        results.contains("95 % bootstrap interval") && results.contains("0.0786 %"),
        "{results}"
    );
    assert!(html.contains("Monte Carlo campaign: 100,000 encounters, 3 methods"));
    // It references only files next to it, and all of them exist.
    let refs: Vec<String> = references(&html)
        .into_iter()
        .filter(|r| !r.starts_with('#'))
        .collect();
    assert_eq!(refs.len(), 4 * files.len(), "{refs:?}");
    for r in refs {
        assert!(
            !r.contains('/') && !r.contains(':'),
            "not a sibling file: {r}"
        );
        assert!(dir.path().join(&r).is_file(), "{r} is missing");
    }
}

/// Replaces line `n` (1-based) of `file` in `dir`.
fn corrupt(dir: &Path, file: &str, n: usize, f: impl Fn(&str) -> String) {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { f(l) } else { l.to_string() })
        .collect();
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

fn expect_data_error(dir: &Path, file: &str, line: usize) -> String {
    let err = draw_campaign(dir).expect_err("malformed input");
    let text = err.to_string();
    match &err {
        ReportError::Data { path, line: l, .. } => {
            assert!(path.ends_with(file), "{text}");
            assert_eq!(*l, line, "{text}");
        }
        other => panic!("expected a data error, got {other}"),
    }
    assert!(
        text.contains(file) && text.contains(&format!("line {line}")),
        "{text}"
    );
    // Nothing was written.
    assert!(!dir.join("campaign_outcome.png").exists());
    assert!(!dir.join(CAMPAIGN_HTML).exists());
    text
}

#[test]
fn a_bad_number_names_the_file_and_line() {
    let dir = scratch();
    corrupt(dir.path(), OUTCOME_GRID_CSV, 5, |l| {
        l.replacen(",0,", ",zero,", 1)
    });
    let text = expect_data_error(dir.path(), OUTCOME_GRID_CSV, 5);
    assert!(text.contains("zero"), "{text}");
}

#[test]
fn a_short_row_names_the_file_and_line() {
    let dir = scratch();
    corrupt(dir.path(), DEFLECTIONS_CSV, 7, |l| {
        l.rsplit_once(',').unwrap().0.to_string()
    });
    let text = expect_data_error(dir.path(), DEFLECTIONS_CSV, 7);
    assert!(text.contains("6 fields, the header has 7"), "{text}");
}

#[test]
fn bad_values_and_missing_columns_are_errors() {
    let dir = scratch();
    corrupt(dir.path(), DEFLECTIONS_CSV, 3, |l| {
        let mut f: Vec<&str> = l.split(',').collect();
        f[3] = "2";
        f.join(",")
    });
    let text = expect_data_error(dir.path(), DEFLECTIONS_CSV, 3);
    assert!(text.contains("alert"), "{text}");

    let dir = scratch();
    corrupt(dir.path(), OUTCOME_GRID_CSV, 1, |l| {
        l.replace("p_violation", "p_viol")
    });
    let text = expect_data_error(dir.path(), OUTCOME_GRID_CSV, 1);
    assert!(text.contains("p_violation"), "{text}");

    let dir = scratch();
    corrupt(dir.path(), SUMMARY_CSV, 2, |l| format!("{l},extra"));
    expect_data_error(dir.path(), SUMMARY_CSV, 2);
}

#[test]
fn a_missing_file_is_named() {
    let dir = scratch();
    std::fs::remove_file(dir.path().join(DEFLECTIONS_CSV)).unwrap();
    let err = draw_campaign(dir.path()).expect_err("missing file");
    assert!(matches!(err, ReportError::Read { .. }), "{err}");
    assert!(err.to_string().contains(DEFLECTIONS_CSV), "{err}");
    let err = draw_campaign(Path::new("/nonexistent/campaign")).expect_err("no dir");
    assert!(err.to_string().contains(OUTCOME_GRID_CSV), "{err}");
}

#[test]
fn odd_but_valid_inputs_do_not_panic() {
    // One method, a cell without encounters, a summary without a method
    // column, CRLF line ends and a trailing blank line.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join(OUTCOME_GRID_CSV),
        "method,bearing_lo_deg,bearing_hi_deg,miss_lo,miss_hi,encounters,weight,p_violation,p_hit,p_alert\r\n\
         vo,0,180,0,25,3,2.5,0.4,0,1\r\n\
         vo,180,360,0,25,0,0,0,0,0\r\n\
         vo,0,180,25,50,1,1,0,0,0\r\n\r\n",
    )
    .unwrap();
    std::fs::write(
        d.join(DEFLECTIONS_CSV),
        "method,index,weight,alert,deflection_deg,max_deflection_deg,ke_change\n\
         vo,0,1,1,0,NaN,inf\nvo,1,0,1,2,3,-1\nnone,0,1,0,0,0,0\n",
    )
    .unwrap();
    std::fs::write(d.join(SUMMARY_CSV), "a,b\n1,\"x, y\"\n").unwrap();
    let files = draw_campaign(d).unwrap();
    assert_eq!(files.len(), 2);
    let html = std::fs::read_to_string(d.join(CAMPAIGN_HTML)).unwrap();
    assert!(html.contains("<td>x, y</td>"), "{html}");

    // Headers only: empty figures, still no panic.
    std::fs::write(
        d.join(OUTCOME_GRID_CSV),
        "method,bearing_lo_deg,bearing_hi_deg,miss_lo,miss_hi,encounters,weight,p_violation,p_hit,p_alert\n",
    )
    .unwrap();
    std::fs::write(
        d.join(DEFLECTIONS_CSV),
        "method,index,weight,alert,deflection_deg,max_deflection_deg,ke_change\n",
    )
    .unwrap();
    std::fs::write(d.join(SUMMARY_CSV), "").unwrap_or(());
    let err = draw_campaign(d).expect_err("an empty summary has no header");
    assert!(err.to_string().contains(SUMMARY_CSV), "{err}");
    std::fs::write(d.join(SUMMARY_CSV), "method\n").unwrap();
    draw_campaign(d).unwrap();
}
