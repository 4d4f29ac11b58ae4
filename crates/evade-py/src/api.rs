//! What the Python functions compute, without Python: runs, replays and
//! campaigns as the JSON values the `evade` command prints (through the
//! same library functions) and their recordings or rows as named columns.

use evade_campaign::report::{summarize, to_json};
use evade_campaign::runner::{header, Row};
use evade_campaign::{Campaign, RunOptions, Shard};
use evade_core::DVec3;
use evade_daa::{ReplayOptions, ReplayRow};
use evade_sim::record::status_name;
use evade_sim::{paper, simulate, Run, Scenario};
use std::path::{Path, PathBuf};

/// One named column of numbers, flags or names.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// N numbers.
    F64(Vec<f64>),
    /// N three-vectors, row-major (3N numbers): an (N, 3) array.
    Vec3(Vec<f64>),
    /// N flags.
    Bool(Vec<bool>),
    /// N small codes.
    U8(Vec<u8>),
    /// N integers.
    U64(Vec<u64>),
    /// N names.
    Text(Vec<String>),
}

/// Named columns in order.
pub type Columns = Vec<(String, Column)>;

fn vec3(samples: impl Iterator<Item = DVec3>) -> Column {
    Column::Vec3(samples.flat_map(|v| [v.x, v.y, v.z]).collect())
}

/// Where a scenario comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// Built-in paper case N (1–8).
    Case(usize),
    /// A scenario file.
    File(&'a Path),
    /// Scenario TOML text.
    Toml(&'a str),
}

fn check_positive(option: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!("{option} must be a finite number > 0, found {x}"))
    }
}

/// The scenario of `source` with `dt` and `t_end` overridden as `evade run
/// --dt --t-end` overrides them, validated. Errors name the file, the field
/// and the line as the command's do.
pub fn scenario(
    source: Source<'_>,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> Result<(Option<usize>, Scenario), String> {
    let (case, mut s) = match source {
        Source::Case(n) => match paper::case(n) {
            Some(s) => (Some(n), s),
            None => {
                return Err(format!(
                    "there is no case {n}: the paper's cases are 1 to {}",
                    paper::CASE_COUNT
                ))
            }
        },
        Source::File(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("reading {}: {e}", path.display()))?;
            let s = Scenario::from_toml(&text)
                .map_err(|e| format!("in scenario file {}: {e}", path.display()))?;
            (None, s)
        }
        Source::Toml(text) => (
            None,
            Scenario::from_toml(text).map_err(|e| format!("in the scenario: {e}"))?,
        ),
    };
    if let Some(dt) = dt {
        check_positive("dt", dt)?;
        s.sim.dt = dt;
        if s.sim.sample_period < dt {
            s.sim.sample_period = dt;
        }
    }
    if let Some(t) = t_end {
        check_positive("t_end", t)?;
        s.sim.t_end = t;
    }
    s.validate().map_err(|e| format!("invalid options: {e}"))?;
    Ok((case, s))
}

/// Flies a scenario: the run, or the engine's error.
pub fn fly(s: &Scenario) -> Result<Run, String> {
    simulate(s).map_err(|e| e.to_string())
}

/// A vehicle's recording as columns: t, position, velocity, acceleration,
/// rate u, target (the index of the intruder responded to, NaN for none),
/// control and acceleration costs, the commanded acceleration, saturation
/// and the limit flags.
pub fn vehicle_columns(run: &Run, i: usize) -> Columns {
    let s = &run.vehicle_series[i];
    vec![
        ("t".into(), Column::F64(s.iter().map(|x| x.t).collect())),
        ("position".into(), vec3(s.iter().map(|x| x.position))),
        ("velocity".into(), vec3(s.iter().map(|x| x.velocity))),
        (
            "acceleration".into(),
            vec3(s.iter().map(|x| x.acceleration)),
        ),
        (
            "rate".into(),
            Column::F64(s.iter().map(|x| x.rate).collect()),
        ),
        (
            "target".into(),
            Column::F64(
                s.iter()
                    .map(|x| x.target.map_or(f64::NAN, |t| t as f64))
                    .collect(),
            ),
        ),
        (
            "control_cost".into(),
            Column::F64(s.iter().map(|x| x.control_cost).collect()),
        ),
        (
            "accel_cost".into(),
            Column::F64(s.iter().map(|x| x.accel_cost).collect()),
        ),
        (
            "commanded_acceleration".into(),
            vec3(s.iter().map(|x| x.commanded_acceleration)),
        ),
        (
            "saturation".into(),
            Column::F64(s.iter().map(|x| x.saturation).collect()),
        ),
        (
            "limits".into(),
            Column::U8(s.iter().map(|x| x.limits.0).collect()),
        ),
    ]
}

/// An ordered pair's recording as columns (A in B's frame, MODEL §3–6):
/// t, r, v, dv/dt, d, |v|, v_r, v_t, ETC, ψ, ψ_miss, y, ξ, u, the threat
/// flag and the status code (`evade.THREAT_STATUS_NAMES`).
pub fn pair_columns(samples: &[evade_sim::PairSample]) -> Columns {
    let s = samples;
    let f = |g: fn(&evade_sim::PairSample) -> f64| Column::F64(s.iter().map(g).collect());
    vec![
        ("t".into(), f(|x| x.t)),
        (
            "relative_position".into(),
            vec3(s.iter().map(|x| x.relative_position)),
        ),
        (
            "relative_velocity".into(),
            vec3(s.iter().map(|x| x.relative_velocity)),
        ),
        (
            "relative_acceleration".into(),
            vec3(s.iter().map(|x| x.relative_acceleration)),
        ),
        ("distance".into(), f(|x| x.distance)),
        ("speed".into(), f(|x| x.speed)),
        ("radial_speed".into(), f(|x| x.radial_speed)),
        ("tangential_speed".into(), f(|x| x.tangential_speed)),
        ("time_to_collide".into(), f(|x| x.time_to_collide_s)),
        ("encounter_angle".into(), f(|x| x.encounter_angle)),
        ("miss_angle".into(), f(|x| x.miss_angle)),
        ("miss_distance".into(), f(|x| x.miss_distance)),
        ("threat_state".into(), f(|x| x.threat_state)),
        ("rate".into(), f(|x| x.rate)),
        (
            "threat".into(),
            Column::Bool(s.iter().map(|x| x.threat).collect()),
        ),
        (
            "status".into(),
            Column::U8(
                s.iter()
                    .map(|x| crate::batch::threat_status_code(x.status))
                    .collect(),
            ),
        ),
    ]
}

/// Options of a replay (those of `evade replay`).
#[derive(Clone, Debug)]
pub struct ReplaySettings {
    /// Protected radius R, m.
    pub protected_radius: f64,
    /// The ownship's gain.
    pub gain: f64,
    /// Evasion-zone radius, m (None: 2R).
    pub zone_radius: Option<f64>,
    /// Also fly the closed loop.
    pub closed_loop: bool,
    /// Closed-loop RK4 step, s.
    pub dt: f64,
    /// Closed-loop method by name.
    pub method: String,
    /// Recovery time, s (0: none).
    pub recovery_time: f64,
    /// The wind: None for the file's, Some(None) calm, Some((from_deg,
    /// speed_mps)).
    pub wind: Option<Option<(f64, f64)>>,
}

/// A replay: the JSON object of `evade replay --json`, the per-step rows as
/// columns and, with a closed loop, its samples as columns.
pub fn replay(
    path: &Path,
    settings: &ReplaySettings,
) -> Result<(serde_json::Value, Columns, Option<Columns>), String> {
    use evade_core::LawOptions;
    use evade_daa::{StepOptions, Wind, WindSetting};
    check_positive("protected_radius", settings.protected_radius)?;
    check_positive("dt", settings.dt)?;
    if !(settings.gain.is_finite() && settings.gain >= 0.0) {
        return Err(format!(
            "gain must be a finite number >= 0, found {}",
            settings.gain
        ));
    }
    if let Some(z) = settings.zone_radius {
        check_positive("zone_radius", z)?;
    }
    if !(settings.recovery_time.is_finite() && settings.recovery_time >= 0.0) {
        return Err("recovery_time must be a non-negative number of seconds".into());
    }
    let wind = match settings.wind {
        None => WindSetting::FromFile,
        Some(None) => WindSetting::Calm,
        Some(Some((from_deg, speed))) => {
            if !(from_deg.is_finite() && from_deg.abs() <= 360.0) {
                return Err("wind: the direction must be within ±360°".into());
            }
            if !(speed.is_finite() && (0.0..=evade_daa::limits::MAX_ABS_SPEED_MPS).contains(&speed))
            {
                return Err("wind: the speed must be between 0 and 10,000 m/s".into());
            }
            if speed == 0.0 {
                WindSetting::Calm
            } else {
                WindSetting::Fixed(Wind::from_direction(from_deg.to_radians(), speed))
            }
        }
    };
    let steps = StepOptions {
        wind,
        ..StepOptions::default()
    };
    let encounter = evade_daa::read_daa_file(path).map_err(|e| e.to_string())?;
    encounter.check_pairs(&steps).map_err(|e| e.to_string())?;
    let mut law = LawOptions::with_gain(settings.gain, 0.0);
    if let Some(z) = settings.zone_radius {
        law.zone = evade_core::EvasionZone::Radius(z);
    }
    law.validate().map_err(|e| e.to_string())?;
    let Some(method) = evade_sim::MethodChoice::from_name(&settings.method) else {
        return Err(format!(
            "method {:?} is not a method: use cts, orca, vo, potential-field, cbf or none",
            settings.method
        ));
    };
    let options = ReplayOptions {
        protected_radius_m: settings.protected_radius,
        law,
        recovery_time_s: (settings.recovery_time > 0.0).then_some(settings.recovery_time),
        method,
        ..ReplayOptions::default()
    };
    let rows = evade_daa::replay_with(&encounter, &options, &steps);
    let flown = if settings.closed_loop {
        Some(evade_daa::closed_loop(&encounter, &options, settings.dt).map_err(|e| e.to_string())?)
    } else {
        None
    };
    let json = evade_daa::replay_json(
        &path.display().to_string(),
        settings.protected_radius,
        &rows,
        flown.as_ref().map(|f| evade_daa::ClosedLoopRun {
            flown: f,
            method: &settings.method,
            dt_s: settings.dt,
            recovery_time_s: settings.recovery_time,
        }),
    );
    let closed = flown.as_ref().map(|f| {
        let s = &f.samples;
        let c: Columns = vec![
            (
                "t".into(),
                Column::F64(s.iter().map(|x| x.time_s).collect()),
            ),
            ("position".into(), vec3(s.iter().map(|x| x.position_m))),
            ("velocity".into(), vec3(s.iter().map(|x| x.velocity_mps))),
            (
                "recorded_position".into(),
                vec3(s.iter().map(|x| x.recorded_position_m)),
            ),
            (
                "min_distance".into(),
                Column::F64(s.iter().map(|x| x.min_distance_m).collect()),
            ),
            (
                "recorded_min_distance".into(),
                Column::F64(s.iter().map(|x| x.recorded_min_distance_m).collect()),
            ),
            (
                "rate".into(),
                Column::F64(s.iter().map(|x| x.rate).collect()),
            ),
        ];
        c
    });
    Ok((json, replay_columns(&rows), closed))
}

/// The open-loop replay rows as columns (those of `evade replay --csv`).
pub fn replay_columns(rows: &[ReplayRow]) -> Columns {
    let f = |g: fn(&ReplayRow) -> f64| Column::F64(rows.iter().map(g).collect());
    vec![
        ("time".into(), f(|r| r.time_s)),
        (
            "ownship".into(),
            Column::Text(rows.iter().map(|r| r.ownship.clone()).collect()),
        ),
        (
            "intruder".into(),
            Column::Text(rows.iter().map(|r| r.intruder.clone()).collect()),
        ),
        (
            "horizontal_separation".into(),
            f(|r| r.metrics.horizontal_separation_m),
        ),
        (
            "vertical_separation".into(),
            f(|r| r.metrics.vertical_separation_m),
        ),
        (
            "horizontal_closure_rate".into(),
            f(|r| r.metrics.horizontal_closure_rate_mps),
        ),
        (
            "vertical_closure_rate".into(),
            f(|r| r.metrics.vertical_closure_rate_mps),
        ),
        ("tcpa".into(), f(|r| r.metrics.tcpa_s)),
        ("dcpa".into(), f(|r| r.metrics.dcpa_m)),
        (
            "distance".into(),
            f(|r| r.assessment.screen.relative.distance),
        ),
        (
            "time_to_collide".into(),
            f(|r| r.assessment.screen.time_to_collide_s),
        ),
        (
            "encounter_angle".into(),
            f(|r| r.assessment.encounter_angle),
        ),
        ("miss_angle".into(), f(|r| r.assessment.miss_angle)),
        (
            "miss_distance".into(),
            f(|r| r.assessment.screen.miss_distance),
        ),
        (
            "threat_state".into(),
            f(|r| r.assessment.screen.threat_state),
        ),
        (
            "threat".into(),
            Column::Bool(rows.iter().map(|r| r.assessment.needs_action()).collect()),
        ),
        (
            "status".into(),
            Column::Text(
                rows.iter()
                    .map(|r| status_name(r.assessment.status()).to_string())
                    .collect(),
            ),
        ),
        ("command_rate".into(), f(|r| r.command.rate)),
        (
            "command_acceleration".into(),
            vec3(rows.iter().map(|r| r.command.acceleration)),
        ),
    ]
}

/// The campaign of `config` (a file), `toml` (its text) or the built-in
/// default, with `encounters` and `seed` overridden, validated.
pub fn campaign(
    config: Option<&Path>,
    toml: Option<&str>,
    encounters: Option<u64>,
    seed: Option<u64>,
) -> Result<Campaign, String> {
    let mut c = match (config, toml) {
        (Some(_), Some(_)) => return Err("give config or toml, not both".into()),
        (Some(path), None) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            Campaign::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        (None, Some(text)) => Campaign::from_toml(text).map_err(|e| e.to_string())?,
        (None, None) => Campaign::default(),
    };
    if let Some(n) = encounters {
        c.encounters = n;
    }
    if let Some(s) = seed {
        c.seed = s;
    }
    c.validate().map_err(|e| format!("campaign: {e}"))?;
    Ok(c)
}

/// Flies `campaign` (or one shard of it) in this process, optionally
/// streaming to (and resuming from) `out`.
pub fn campaign_rows(
    campaign: &Campaign,
    shard: Option<Shard>,
    out: Option<PathBuf>,
    resume: bool,
    threads: Option<usize>,
) -> Result<Vec<Row>, String> {
    evade_campaign::run(
        campaign,
        &RunOptions {
            out_dir: out,
            resume,
            force: false,
            shard,
            threads,
            progress: None,
        },
    )
    .map_err(|e| e.to_string())
}

/// Merges shard directories (verified as `evade merge` verifies them).
pub fn merge(dirs: &[PathBuf]) -> Result<(Campaign, Vec<Row>), String> {
    evade_campaign::merge_shards(dirs).map_err(|e| e.to_string())
}

/// The JSON object of `evade campaign --json` for `rows`.
pub fn campaign_json(campaign: &Campaign, rows: &[Row]) -> serde_json::Value {
    to_json(campaign, &summarize(campaign, rows))
}

/// The per-encounter rows as columns named as `encounters.csv` names them
/// (`index`, …, `METHOD.metric`).
pub fn row_columns(campaign: &Campaign, rows: &[Row]) -> Columns {
    let names: Vec<String> = header(&campaign.method_list())
        .split(',')
        .map(str::to_string)
        .collect();
    let geometry: [fn(&Row) -> f64; 9] = [
        |r| r.weight,
        |r| r.miss_distance,
        |r| r.horizontal_miss,
        |r| r.vertical_miss,
        |r| r.relative_heading_deg,
        |r| r.approach_bearing_deg,
        |r| r.approach_elevation_deg,
        |r| r.time_to_cpa,
        |r| r.relative_speed,
    ];
    let mut cols: Columns = Vec::with_capacity(names.len());
    cols.push((
        names[0].clone(),
        Column::U64(rows.iter().map(|r| r.index).collect()),
    ));
    for (k, g) in geometry.iter().enumerate() {
        cols.push((
            names[1 + k].clone(),
            Column::F64(rows.iter().map(g).collect()),
        ));
    }
    cols.push((
        names[10].clone(),
        Column::Bool(rows.iter().map(|r| r.manoeuvre).collect()),
    ));
    for m in 0..campaign.method_list().len() {
        let base = 11 + 8 * m;
        let o = |r: &Row| r.outcomes[m];
        let nums: [fn(&evade_campaign::Outcome) -> f64; 5] = [
            |o| o.min_separation,
            |o| o.t_min_separation,
            |o| o.deflection_deg,
            |o| o.max_deflection_deg,
            |o| o.ke_change,
        ];
        let flags: [fn(&evade_campaign::Outcome) -> bool; 3] =
            [|o| o.hit, |o| o.violation, |o| o.alert];
        cols.push((
            names[base].clone(),
            Column::F64(rows.iter().map(|r| nums[0](&o(r))).collect()),
        ));
        cols.push((
            names[base + 1].clone(),
            Column::F64(rows.iter().map(|r| nums[1](&o(r))).collect()),
        ));
        for (k, g) in flags.iter().enumerate() {
            cols.push((
                names[base + 2 + k].clone(),
                Column::Bool(rows.iter().map(|r| g(&o(r))).collect()),
            ));
        }
        for (k, g) in nums[2..].iter().enumerate() {
            cols.push((
                names[base + 5 + k].clone(),
                Column::F64(rows.iter().map(|r| g(&o(r))).collect()),
            ));
        }
    }
    cols
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_7_summary_is_the_commands() {
        let (case, s) = scenario(Source::Case(7), None, Some(2.0)).unwrap();
        let run = fly(&s).unwrap();
        let j = run.summary_json(case);
        assert_eq!(j["case"], 7);
        assert_eq!(j["vehicles"].as_array().unwrap().len(), 2);
        let cols = vehicle_columns(&run, 0);
        let Column::Vec3(p) = &cols[1].1 else {
            panic!("position is a vector column")
        };
        assert_eq!(p.len(), 3 * run.vehicle_series[0].len());
        assert_eq!(p[0], -2.5);
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let e = scenario(Source::Case(9), None, None).unwrap_err();
        assert!(e.contains("no case 9"), "{e}");
        let e = scenario(Source::Case(1), Some(-1.0), None).unwrap_err();
        assert!(e.starts_with("dt "), "{e}");
        let e = scenario(
            Source::Toml("name = \"x\"\n[simulation]\ndt = \"a\"\n"),
            None,
            None,
        )
        .unwrap_err();
        assert!(e.contains("line 3"), "{e}");
        let e = campaign(None, Some("encounter = 3\n"), None, None).unwrap_err();
        assert!(e.contains("encounter"), "{e}");
    }

    #[test]
    fn row_columns_follow_the_header() {
        let c = campaign(None, None, Some(3), Some(5)).unwrap();
        let rows = campaign_rows(&c, None, None, false, Some(1)).unwrap();
        let cols = row_columns(&c, &rows);
        let header = header(&c.method_list());
        let names: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names.join(","), header);
        // Every column's element 1 is the CSV row's field.
        let fields = rows[1].fields();
        for (k, (_, col)) in cols.iter().enumerate() {
            let text = match col {
                Column::F64(x) => x[1].to_string(),
                Column::U64(x) => x[1].to_string(),
                Column::Bool(x) => (x[1] as u8).to_string(),
                _ => unreachable!(),
            };
            assert_eq!(text, fields[k], "column {}", names[k]);
        }
    }
}
