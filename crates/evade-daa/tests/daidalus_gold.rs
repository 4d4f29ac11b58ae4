//! H1.daa against DAIDALUS's own output for it
//! (gold/DaidalusqAlerting-no_sum.csv), at every time step.

mod common;

use evade_daa::units::{parse_unit, Unit};
use evade_daa::{parse_daa, DaidalusRow};

/// One gold row: time and the columns the comparison uses, in SI.
#[derive(Debug)]
struct Gold {
    time_s: f64,
    ownship: String,
    traffic: String,
    horizontal_separation_m: f64,
    vertical_separation_m: f64,
    horizontal_closure_rate_mps: f64,
    vertical_closure_rate_mps: f64,
    tcpa_s: f64,
    dcpa_m: f64,
}

/// Parses the gold CSV: line 1 column names, line 2 units (`[nmi]`, empty for
/// none), then rows; fields may be empty or `infty`.
fn parse_gold(text: &str) -> Vec<Gold> {
    let mut lines = text.lines();
    let split = |l: &str| -> Vec<String> { l.split(',').map(|f| f.trim().to_string()).collect() };
    let header = split(lines.next().expect("gold header"));
    let units = split(lines.next().expect("gold units line"));
    let col = |name: &str| -> usize {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("gold column {name:?} missing"))
    };
    let unit = |i: usize| -> Unit {
        parse_unit(&units[i]).unwrap_or_else(|| panic!("gold unit {:?} unknown", units[i]))
    };
    let (ct, co, cr) = (col("Time"), col("Ownship"), col("Traffic"));
    let chs = col("Horizontal Separation");
    let cvs = col("Vertical Separation");
    let chc = col("Horizontal Closure Rate");
    let cvc = col("Vertical Closure Rate");
    let ctc = col("Projected TCPA");
    let cdc = col("Projected DCPA");
    let value = |f: &[String], i: usize| -> f64 {
        let s = f[i].as_str();
        let v = match s {
            "infty" => f64::INFINITY,
            "-infty" => f64::NEG_INFINITY,
            _ => s
                .parse()
                .unwrap_or_else(|_| panic!("gold field {s:?} is not a number")),
        };
        unit(i).to_si(v)
    };
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f = split(l);
            Gold {
                time_s: value(&f, ct),
                ownship: f[co].clone(),
                traffic: f[cr].clone(),
                horizontal_separation_m: value(&f, chs),
                vertical_separation_m: value(&f, cvs),
                horizontal_closure_rate_mps: value(&f, chc),
                vertical_closure_rate_mps: value(&f, cvc),
                tcpa_s: value(&f, ctc),
                dcpa_m: value(&f, cdc),
            }
        })
        .collect()
}

fn ours() -> Vec<DaidalusRow> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/daidalus/H1.daa"
    ))
    .expect("data file daidalus/H1.daa is missing (the tests do not skip)");
    parse_daa(&text).expect("H1.daa parses").daidalus_rows()
}

#[test]
fn h1_matches_daidalus_at_every_step() {
    let gold = parse_gold(&common::data_text(
        "daidalus/gold/DaidalusqAlerting-no_sum.csv",
    ));
    let rows = ours();
    assert_eq!(gold.len(), 230);
    assert_eq!(rows.len(), gold.len());

    let nmi = parse_unit("nmi").unwrap();
    let kn = parse_unit("knot").unwrap();
    let (mut e_t, mut e_d, mut e_h, mut e_c, mut e_v) = (0f64, 0f64, 0f64, 0f64, 0f64);
    for (g, r) in gold.iter().zip(&rows) {
        assert_eq!(g.time_s, r.time_s);
        assert_eq!(g.ownship, r.ownship);
        assert_eq!(g.traffic, r.intruder);
        let m = &r.metrics;
        e_t = e_t.max((m.tcpa_s - g.tcpa_s).abs());
        e_d = e_d.max(nmi.from_si((m.dcpa_m - g.dcpa_m).abs()));
        e_h = e_h.max(nmi.from_si((m.horizontal_separation_m - g.horizontal_separation_m).abs()));
        e_c = e_c
            .max(kn.from_si((m.horizontal_closure_rate_mps - g.horizontal_closure_rate_mps).abs()));
        e_v = e_v
            .max((m.vertical_separation_m - g.vertical_separation_m).abs())
            .max((m.vertical_closure_rate_mps - g.vertical_closure_rate_mps).abs());
    }
    println!(
        "H1 vs DAIDALUS, max |error| over {} steps: TCPA {e_t:.3e} s, DCPA {e_d:.3e} nmi, \
         horizontal separation {e_h:.3e} nmi, horizontal closure rate {e_c:.3e} kn, \
         vertical (separation and rate) {e_v:.3e}",
        rows.len()
    );
    // The tolerances asked of the comparison.
    assert!(e_t <= 1e-3, "TCPA error {e_t} s");
    assert!(e_d <= 1e-5, "DCPA error {e_d} nmi");
    assert!(e_h <= 1e-5, "horizontal separation error {e_h} nmi");
    // The gold file prints six decimals, so agreement to rounding means an
    // error of at most 5e-7 in the printed unit; the observed maxima are
    // 4.99e-7 for all four quantities. 1e-6 kn on the closure rate (and the
    // same bound on the others) asserts agreement to the printed precision
    // with a margin for the conversion of the printed value back to SI.
    assert!(e_c <= 1e-6, "horizontal closure rate error {e_c} kn");
    for (what, e) in [("TCPA", e_t), ("DCPA", e_d), ("separation", e_h)] {
        assert!(
            e <= 1e-6,
            "{what} differs from DAIDALUS by more than its printed precision: {e}"
        );
    }
    assert_eq!(
        e_v, 0.0,
        "level flight: vertical separation and rate are exactly 0"
    );
}

#[test]
fn h1_first_step_by_the_numbers() {
    let r = &ours()[0];
    let nmi = parse_unit("nmi").unwrap();
    let kn = parse_unit("knot").unwrap();
    assert_eq!(r.time_s, 0.0);
    assert!((r.metrics.tcpa_s - 200.507739).abs() < 1e-6);
    assert!((nmi.from_si(r.metrics.dcpa_m) - 0.141336).abs() < 1e-6);
    // The data README: the spherical model gives 44.5547963 nmi (WGS-84
    // would give 44.5132).
    assert!((nmi.from_si(r.metrics.horizontal_separation_m) - 44.5547963).abs() < 1e-7);
    assert!((kn.from_si(r.metrics.horizontal_closure_rate_mps) - 799.951467).abs() < 1e-6);
}

/// Issue 13: the wind and intruder-timing options leave a file without wind
/// columns, whose aircraft share every time, exactly as it was (so the
/// agreement above holds for every option).
#[test]
fn h1_is_unchanged_by_the_wind_and_timing_options() {
    use evade_daa::{IntruderTiming, StepOptions, WindSetting};
    let text = common::data_text("daidalus/H1.daa");
    let e = parse_daa(&text).unwrap();
    let base = ours();
    for wind in [WindSetting::FromFile, WindSetting::Calm] {
        for intruder_timing in [IntruderTiming::Exact, IntruderTiming::default()] {
            let o = StepOptions {
                wind,
                intruder_timing,
            };
            assert_eq!(e.daidalus_rows_with(&o), base, "{o:?}");
        }
    }
}
