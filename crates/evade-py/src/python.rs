//! The extension module `evade._evade`: thin wrappers over [`crate::batch`]
//! and [`crate::api`] that convert to and from numpy and release the GIL
//! while Rust computes. The Python package (`python/evade`) adds argument
//! conversion, the `campaign` namespace and Ray.

use crate::api::{self, Column, Columns, ReplaySettings, Source};
use crate::batch::{self, Radii};
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::path::PathBuf;

create_exception!(
    _evade,
    EvadeError,
    PyValueError,
    "A scenario, campaign, recording or option that evade refuses; the message names the field (and the line of a file), as the `evade` command's does."
);

fn err(message: impl Into<String>) -> PyErr {
    EvadeError::new_err(message.into())
}

/// serde_json value to Python objects (null → None, objects → dict).
fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => {
            if let Some(i) = n.as_u64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(to_py(py, x)?)?;
            }
            list.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn column<'py>(py: Python<'py>, c: Column) -> PyResult<Bound<'py, PyAny>> {
    Ok(match c {
        Column::F64(x) => x.into_pyarray(py).into_any(),
        Column::Vec3(x) => {
            let n = x.len() / 3;
            x.into_pyarray(py).reshape([n, 3])?.into_any()
        }
        Column::Bool(x) => x.into_pyarray(py).into_any(),
        Column::U8(x) => x.into_pyarray(py).into_any(),
        Column::U64(x) => x.into_pyarray(py).into_any(),
        Column::Text(x) => PyList::new(py, x)?.into_any(),
    })
}

fn columns<'py>(py: Python<'py>, cols: Columns) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, c) in cols {
        d.set_item(name, column(py, c)?)?;
    }
    Ok(d)
}

fn slice<'a>(name: &str, a: &'a PyReadonlyArray2<'_, f64>) -> PyResult<&'a [f64]> {
    if a.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N, 3), found {:?}",
            a.shape()
        )));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be C-contiguous")))
}

fn radii<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<Radii<'a>> {
    let s = a
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be contiguous")))?;
    Ok(if s.len() == 1 {
        Radii::One(s[0])
    } else {
        Radii::Each(s)
    })
}

/// Batch assessment (see `evade.assess`).
#[pyfunction]
#[pyo3(signature = (r, v, protected_radius, hit_radius=None, threads=None))]
fn assess<'py>(
    py: Python<'py>,
    r: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray2<'py, f64>,
    protected_radius: PyReadonlyArray1<'py, f64>,
    hit_radius: Option<PyReadonlyArray1<'py, f64>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (rs, vs) = (slice("r", &r)?, slice("v", &v)?);
    let pr = radii(&protected_radius, "protected_radius")?;
    let hr = match &hit_radius {
        Some(h) => Some(radii(h, "hit_radius")?),
        None => None,
    };
    let c = py
        .detach(|| batch::assess_batch(rs, vs, pr, hr, threads))
        .map_err(|e| PyValueError::new_err(e.0))?;
    columns(
        py,
        vec![
            ("status".into(), Column::U8(c.status)),
            ("threat".into(), Column::Bool(c.threat)),
            ("distance".into(), Column::F64(c.distance)),
            ("speed".into(), Column::F64(c.speed)),
            ("radial_speed".into(), Column::F64(c.radial_speed)),
            ("tangential_speed".into(), Column::F64(c.tangential_speed)),
            ("time_to_collide".into(), Column::F64(c.time_to_collide)),
            ("encounter_angle".into(), Column::F64(c.encounter_angle)),
            ("miss_angle".into(), Column::F64(c.miss_angle)),
            ("to_evade_angle".into(), Column::F64(c.to_evade_angle)),
            ("miss_distance".into(), Column::F64(c.miss_distance)),
            ("threat_state".into(), Column::F64(c.threat_state)),
        ],
    )
}

/// The law's options as `evade.command` passes them: gain, zone factor,
/// zone radius, actuation, min efficiency, degenerate turn, max turn rate,
/// pole margin.
type LawArgs = (f64, f64, Option<f64>, String, f64, String, f64, f64);

fn law_of(a: &LawArgs) -> PyResult<evade_core::Law> {
    batch::law_from(a.0, a.1, a.2, &a.3, a.4, &a.5, a.6, a.7).map_err(err)
}

/// The pairs of a command batch: r, v, own velocity, radii.
type Pairs<'a> = (
    &'a [f64],
    &'a [f64],
    Option<&'a [f64]>,
    Radii<'a>,
    Option<Radii<'a>>,
);

fn pairs<'a>(
    r: &'a PyReadonlyArray2<'_, f64>,
    v: &'a PyReadonlyArray2<'_, f64>,
    protected_radius: &'a PyReadonlyArray1<'_, f64>,
    hit_radius: &'a Option<PyReadonlyArray1<'_, f64>>,
    own_velocity: &'a Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Pairs<'a>> {
    let own = match own_velocity {
        Some(o) => Some(slice("own_velocity", o)?),
        None => None,
    };
    let hr = match hit_radius {
        Some(h) => Some(radii(h, "hit_radius")?),
        None => None,
    };
    Ok((
        slice("r", r)?,
        slice("v", v)?,
        own,
        radii(protected_radius, "protected_radius")?,
        hr,
    ))
}

fn command_columns(c: batch::CommandColumns) -> Columns {
    vec![
        ("status".into(), Column::U8(c.status)),
        ("rate".into(), Column::F64(c.rate)),
        ("saturated".into(), Column::Bool(c.saturated)),
        ("axis".into(), Column::Vec3(c.axis)),
        ("acceleration".into(), Column::Vec3(c.acceleration)),
        ("delivered_rate".into(), Column::F64(c.delivered_rate)),
        ("threat_state".into(), Column::F64(c.threat_state)),
    ]
}

/// Batch commands (see `evade.command`).
#[pyfunction]
#[pyo3(signature = (r, v, protected_radius, hit_radius, own_velocity, law, threads=None))]
#[allow(clippy::too_many_arguments)]
fn command<'py>(
    py: Python<'py>,
    r: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray2<'py, f64>,
    protected_radius: PyReadonlyArray1<'py, f64>,
    hit_radius: Option<PyReadonlyArray1<'py, f64>>,
    own_velocity: Option<PyReadonlyArray2<'py, f64>>,
    law: LawArgs,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let law = law_of(&law)?;
    let (rs, vs, own, pr, hr) = pairs(&r, &v, &protected_radius, &hit_radius, &own_velocity)?;
    let c = py
        .detach(|| batch::command_batch(&law, rs, vs, own, pr, hr, threads))
        .map_err(|e| PyValueError::new_err(e.0))?;
    columns(py, command_columns(c))
}

fn matrices<'a>(
    name: &str,
    a: &'a Option<PyReadonlyArray3<'_, f64>>,
) -> PyResult<Option<&'a [f64]>> {
    let Some(a) = a else { return Ok(None) };
    if a.shape()[1] != 3 || a.shape()[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N, 3, 3), found {:?}",
            a.shape()
        )));
    }
    a.as_slice()
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{name} must be C-contiguous")))
}

/// Batch robust commands (see `evade.command` with `profile="robust"`).
#[pyfunction]
#[pyo3(signature = (r, v, protected_radius, hit_radius, own_velocity, law, robust, limits, position_covariance=None, velocity_covariance=None, engaged=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn command_robust<'py>(
    py: Python<'py>,
    r: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray2<'py, f64>,
    protected_radius: PyReadonlyArray1<'py, f64>,
    hit_radius: Option<PyReadonlyArray1<'py, f64>>,
    own_velocity: Option<PyReadonlyArray2<'py, f64>>,
    law: LawArgs,
    robust: Bound<'py, PyDict>,
    limits: Option<(Option<String>, Option<[f64; 6]>)>,
    position_covariance: Option<PyReadonlyArray3<'py, f64>>,
    velocity_covariance: Option<PyReadonlyArray3<'py, f64>>,
    engaged: Option<PyReadonlyArray1<'py, bool>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let paper = law_of(&law)?;
    let mut settings = evade_campaign::config::CtsSettings::default();
    let (mut delay, mut process_noise) = (0.0, 0.0);
    for (key, value) in robust.iter() {
        let key: String = key.extract()?;
        let number = |v: &Bound<'py, PyAny>| -> PyResult<f64> {
            v.extract::<f64>()
                .map_err(|_| err(format!("{key}: expected a number")))
        };
        let flag = |v: &Bound<'py, PyAny>| -> PyResult<bool> {
            v.extract::<bool>()
                .map_err(|_| err(format!("{key}: expected True or False")))
        };
        match key.as_str() {
            "margin_sigmas" => settings.margin_sigmas = number(&value)?,
            "delay_margin" => settings.delay_margin = flag(&value)?,
            "margin_horizon" => settings.margin_horizon = flag(&value)?,
            "margin_process_noise" => settings.margin_process_noise = flag(&value)?,
            "margin_floor" => settings.margin_floor = number(&value)?,
            "margin_max_fraction" => settings.margin_max_fraction = number(&value)?,
            "limit_aware_plane" => settings.limit_aware_plane = flag(&value)?,
            "time_activation" => settings.time_activation = flag(&value)?,
            "activation_factor" => settings.activation_factor = number(&value)?,
            "hysteresis" => settings.hysteresis = number(&value)?,
            "delay" => delay = number(&value)?,
            "process_noise" => process_noise = number(&value)?,
            _ => return Err(err(format!("unknown robust option {key:?}"))),
        }
    }
    if !(process_noise.is_finite() && process_noise >= 0.0) {
        return Err(err(format!(
            "process_noise: must be a finite number >= 0 (m^2/s^3), found {process_noise}"
        )));
    }
    let options = batch::robust_options(paper.options(), &settings, delay).map_err(err)?;
    let capability = match limits {
        None => evade_core::Capability::UNLIMITED,
        Some((preset, numbers)) => {
            batch::capability_from(preset.as_deref(), numbers).map_err(err)?
        }
    };
    let (rs, vs, own, pr, hr) = pairs(&r, &v, &protected_radius, &hit_radius, &own_velocity)?;
    let engaged = match &engaged {
        Some(e) => Some(
            e.as_slice()
                .map_err(|_| PyValueError::new_err("engaged must be contiguous"))?,
        ),
        None => None,
    };
    let inputs = batch::RobustInputs {
        position_covariance: matrices("position_covariance", &position_covariance)?,
        velocity_covariance: matrices("velocity_covariance", &velocity_covariance)?,
        engaged,
        process_noise,
    };
    let c = py
        .detach(|| batch::robust_batch(&options, &capability, rs, vs, own, pr, hr, inputs, threads))
        .map_err(|e| PyValueError::new_err(e.0))?;
    let mut cols = command_columns(c.command);
    cols.extend([
        ("margin".into(), Column::F64(c.margin)),
        ("aim_radius".into(), Column::F64(c.aim_radius)),
        ("time_to_cpa".into(), Column::F64(c.time_to_cpa)),
        ("time_to_collide".into(), Column::F64(c.time_to_collide)),
        ("time_needed".into(), Column::F64(c.time_needed)),
        ("plane".into(), Column::U64(c.plane)),
    ]);
    columns(py, cols)
}

/// Per-pair reference: the core's `assess` and `Law::command` of two bodies
/// (A at r with velocity v and radius `own_radius`, B at rest at the origin
/// with `intruder_radius`), one call per pair, for checking the batch.
#[pyfunction]
#[pyo3(signature = (r, v, own_radius, intruder_radius, clearance, gain=1.0))]
fn reference_per_pair<'py>(
    py: Python<'py>,
    r: PyReadonlyArray2<'py, f64>,
    v: PyReadonlyArray2<'py, f64>,
    own_radius: f64,
    intruder_radius: f64,
    clearance: f64,
    gain: f64,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    use evade_core::{assess, Body, DVec3, Law, LawOptions};
    let (rs, vs) = (slice("r", &r)?, slice("v", &v)?);
    if rs.len() != vs.len() {
        return Err(PyValueError::new_err("v must have the shape of r"));
    }
    let law = Law::new(LawOptions::with_gain(gain, clearance)).map_err(|e| err(e.to_string()))?;
    let (a, c) = py.detach(|| {
        let mut a = batch::AssessColumns::default();
        let mut c = batch::CommandColumns::default();
        for i in 0..rs.len() / 3 {
            let own = Body::new(
                DVec3::new(rs[3 * i], rs[3 * i + 1], rs[3 * i + 2]),
                DVec3::new(vs[3 * i], vs[3 * i + 1], vs[3 * i + 2]),
                own_radius,
            );
            let intruder = Body::new(DVec3::ZERO, DVec3::ZERO, intruder_radius);
            a.push(&assess(&own, &intruder, clearance));
            c.push(&law.command(&own, &intruder));
        }
        (a, c)
    });
    let a = columns(
        py,
        vec![
            ("status".into(), Column::U8(a.status)),
            ("threat".into(), Column::Bool(a.threat)),
            ("distance".into(), Column::F64(a.distance)),
            ("speed".into(), Column::F64(a.speed)),
            ("radial_speed".into(), Column::F64(a.radial_speed)),
            ("tangential_speed".into(), Column::F64(a.tangential_speed)),
            ("time_to_collide".into(), Column::F64(a.time_to_collide)),
            ("encounter_angle".into(), Column::F64(a.encounter_angle)),
            ("miss_angle".into(), Column::F64(a.miss_angle)),
            ("to_evade_angle".into(), Column::F64(a.to_evade_angle)),
            ("miss_distance".into(), Column::F64(a.miss_distance)),
            ("threat_state".into(), Column::F64(a.threat_state)),
        ],
    )?;
    let c = columns(py, command_columns(c))?;
    Ok((a, c))
}

fn run_dict<'py>(
    py: Python<'py>,
    case: Option<usize>,
    run: &evade_sim::Run,
) -> PyResult<Bound<'py, PyDict>> {
    let d = to_py(py, &run.summary_json(case))?.cast_into::<PyDict>()?;
    let vehicles = PyDict::new(py);
    for (i, v) in run.scenario.vehicles.iter().enumerate() {
        vehicles.set_item(&v.name, columns(py, api::vehicle_columns(run, i))?)?;
    }
    let pairs = PyDict::new(py);
    for (i, j, s) in &run.pair_series {
        let key = PyTuple::new(
            py,
            [
                &run.scenario.vehicles[*i].name,
                &run.scenario.vehicles[*j].name,
            ],
        )?;
        pairs.set_item(key, columns(py, api::pair_columns(s))?)?;
    }
    let rec = PyDict::new(py);
    rec.set_item("vehicles", vehicles)?;
    rec.set_item("pairs", pairs)?;
    d.set_item("recording", rec)?;
    Ok(d)
}

/// One run (see `evade.run`).
#[pyfunction]
#[pyo3(signature = (case=None, scenario=None, toml=None, dt=None, t_end=None))]
fn run<'py>(
    py: Python<'py>,
    case: Option<usize>,
    scenario: Option<PathBuf>,
    toml: Option<String>,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = match (case, &scenario, &toml) {
        (Some(n), None, None) => Source::Case(n),
        (None, Some(p), None) => Source::File(p),
        (None, None, Some(t)) => Source::Toml(t),
        _ => {
            return Err(err(
                "give exactly one of case=N, scenario=\"file.toml\" or toml=\"...\"",
            ))
        }
    };
    let (case, run) = py
        .detach(|| {
            let (case, s) = api::scenario(source, dt, t_end)?;
            Ok::<_, String>((case, api::fly(&s)?))
        })
        .map_err(err)?;
    run_dict(py, case, &run)
}

/// The eight paper cases (see `evade.paper`).
#[pyfunction]
#[pyo3(signature = (dt=None, t_end=None))]
fn paper<'py>(
    py: Python<'py>,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let runs = py
        .detach(|| {
            (1..=evade_sim::paper::CASE_COUNT)
                .map(|n| {
                    let (case, s) = api::scenario(Source::Case(n), dt, t_end)?;
                    Ok((case, api::fly(&s)?))
                })
                .collect::<Result<Vec<_>, String>>()
        })
        .map_err(err)?;
    let list = PyList::empty(py);
    for (case, r) in &runs {
        list.append(run_dict(py, *case, r)?)?;
    }
    Ok(list)
}

/// A recorded encounter through the model (see `evade.replay`).
#[pyfunction]
#[pyo3(signature = (path, protected_radius, gain, zone_radius, closed_loop, dt, method, recovery_time, wind_calm, wind))]
#[allow(clippy::too_many_arguments)]
fn replay<'py>(
    py: Python<'py>,
    path: PathBuf,
    protected_radius: f64,
    gain: f64,
    zone_radius: Option<f64>,
    closed_loop: bool,
    dt: f64,
    method: String,
    recovery_time: f64,
    wind_calm: bool,
    wind: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = ReplaySettings {
        protected_radius,
        gain,
        zone_radius,
        closed_loop,
        dt,
        method,
        recovery_time,
        wind: if wind_calm {
            Some(None)
        } else {
            wind.map(Some)
        },
    };
    let (json, rows, closed) = py.detach(|| api::replay(&path, &settings)).map_err(err)?;
    let d = to_py(py, &json)?.cast_into::<PyDict>()?;
    d.set_item("steps", columns(py, rows)?)?;
    match closed {
        Some(c) => d.set_item("closed_loop_samples", columns(py, c)?)?,
        None => d.set_item("closed_loop_samples", py.None())?,
    }
    Ok(d)
}

fn campaign_dict<'py>(
    py: Python<'py>,
    c: &evade_campaign::Campaign,
    rows: &[evade_campaign::Row],
) -> PyResult<Bound<'py, PyDict>> {
    let (json, cols) = py.detach(|| (api::campaign_json(c, rows), api::row_columns(c, rows)));
    let d = to_py(py, &json)?.cast_into::<PyDict>()?;
    d.set_item("rows", columns(py, cols)?)?;
    Ok(d)
}

/// The resolved campaign as TOML (what workers are given).
#[pyfunction]
#[pyo3(signature = (encounters=None, seed=None, config=None, toml=None))]
fn campaign_toml(
    encounters: Option<u64>,
    seed: Option<u64>,
    config: Option<PathBuf>,
    toml: Option<String>,
) -> PyResult<String> {
    let c = api::campaign(config.as_deref(), toml.as_deref(), encounters, seed).map_err(err)?;
    Ok(c.to_toml())
}

/// A whole campaign in this process (see `evade.campaign.run`).
#[pyfunction]
#[pyo3(signature = (encounters=None, seed=None, config=None, toml=None, out=None, resume=false, threads=None))]
#[allow(clippy::too_many_arguments)]
fn campaign_run<'py>(
    py: Python<'py>,
    encounters: Option<u64>,
    seed: Option<u64>,
    config: Option<PathBuf>,
    toml: Option<String>,
    out: Option<PathBuf>,
    resume: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (c, rows) = py
        .detach(|| {
            let c = api::campaign(config.as_deref(), toml.as_deref(), encounters, seed)?;
            let rows = api::campaign_rows(&c, None, out, resume, threads)?;
            Ok::<_, String>((c, rows))
        })
        .map_err(err)?;
    campaign_dict(py, &c, &rows)
}

/// Shard `index` of `count` of the campaign `toml` into `out` (resuming
/// what is there); returns the number of encounters the shard holds.
#[pyfunction]
#[pyo3(signature = (toml, index, count, out, threads=None))]
fn campaign_shard(
    py: Python<'_>,
    toml: String,
    index: u64,
    count: u64,
    out: PathBuf,
    threads: Option<usize>,
) -> PyResult<usize> {
    if count == 0 || index >= count {
        return Err(err(format!(
            "shard {index}/{count}: expected i/K with 0 <= i < K"
        )));
    }
    py.detach(|| {
        let c = api::campaign(None, Some(&toml), None, None)?;
        let shard = evade_campaign::Shard { index, count };
        Ok::<_, String>(api::campaign_rows(&c, Some(shard), Some(out), true, threads)?.len())
    })
    .map_err(err)
}

/// Merges shard directories into the campaign's result (see
/// `evade.campaign.merge`).
#[pyfunction]
fn campaign_merge<'py>(py: Python<'py>, dirs: Vec<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    let (c, rows) = py.detach(|| api::merge(&dirs)).map_err(err)?;
    campaign_dict(py, &c, &rows)
}

/// The extension module.
#[pymodule]
fn _evade(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("EvadeError", m.py().get_type::<EvadeError>())?;
    m.add("THREAT_STATUS_NAMES", batch::THREAT_STATUS_NAMES.to_vec())?;
    m.add("COMMAND_STATUS_NAMES", batch::COMMAND_STATUS_NAMES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(assess, m)?)?;
    m.add_function(wrap_pyfunction!(command, m)?)?;
    m.add_function(wrap_pyfunction!(command_robust, m)?)?;
    m.add_function(wrap_pyfunction!(reference_per_pair, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(paper, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_toml, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_shard, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_merge, m)?)?;
    Ok(())
}
