//! The `.daa` writer: Euclidean positions and Cartesian velocities in SI.

use std::io::{self, Write};

use crate::model::Track;

/// The header and units lines the writer emits.
const HEADER: &str = "NAME, sx, sy, sz, vx, vy, vz, time\n\
                      [none], [m], [m], [m], [m/s], [m/s], [m/s], [s]\n";

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// True when `name` reads back as the same single field.
fn name_is_writable(name: &str) -> bool {
    !name.is_empty()
        && name != "\""
        && !name.starts_with('#')
        && !name.starts_with('[')
        && !name.chars().any(|c| c == ',' || c.is_whitespace())
}

/// The first quantity of `s` outside the reader's bounds
/// ([`crate::limits`]), if any.
fn out_of_range(s: &crate::model::State) -> Option<&'static str> {
    use crate::limits::*;
    let (p, v) = (s.position_m, s.velocity_mps);
    if p.x.abs() > MAX_ABS_HORIZONTAL_M || p.y.abs() > MAX_ABS_HORIZONTAL_M {
        Some("a horizontal position")
    } else if !(MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&p.z) {
        Some("an altitude")
    } else if v.abs().max_element() > MAX_ABS_SPEED_MPS {
        Some("a velocity")
    } else if s.time_s.abs() > MAX_ABS_TIME_S {
        Some("a time")
    } else {
        None
    }
}

/// Writes `tracks` as a `.daa` file: columns `NAME sx sy sz vx vy vz time`
/// with the units line `[none] [m] [m] [m] [m/s] [m/s] [m/s] [s]`, from each
/// state's world-frame [`position_m`](crate::State::position_m),
/// [`velocity_mps`](crate::State::velocity_mps) and
/// [`time_s`](crate::State::time_s). Numbers are written in the shortest form
/// that reads back to the same `f64`.
///
/// Rows are interleaved by time (ascending; within one time, in track order)
/// so DAIDALUS can read the file, unless that would name the tracks in a
/// different order (say the ownship has no state at the earliest time), in
/// which case rows are grouped by track: reading the file back always gives
/// the tracks in the same order, the first being the ownship. Tracks without
/// states are not written; extra columns are not written.
///
/// Fails with [`io::ErrorKind::InvalidInput`] (before writing anything) when
/// a name would not read back as one field (empty, `"`, starting with `#` or
/// `[`, or containing a comma or white space), when a number is not finite,
/// or when it is outside the reader's physical-sanity bounds
/// ([`crate::limits`]).
pub fn write_daa<W: Write>(tracks: &[Track], mut out: W) -> io::Result<()> {
    let mut rows: Vec<(usize, usize)> = Vec::new();
    for (k, t) in tracks.iter().enumerate() {
        if t.states.is_empty() {
            continue;
        }
        if !name_is_writable(&t.name) {
            return Err(invalid(format!(
                "aircraft name {:?} cannot be written as one .daa field",
                t.name
            )));
        }
        for (j, s) in t.states.iter().enumerate() {
            let finite =
                s.time_s.is_finite() && s.position_m.is_finite() && s.velocity_mps.is_finite();
            if !finite {
                return Err(invalid(format!(
                    "aircraft {:?} state {j} has a non-finite number",
                    t.name
                )));
            }
            if let Some(what) = out_of_range(s) {
                return Err(invalid(format!(
                    "aircraft {:?} state {j}: {what} is out of range (the reader would refuse it)",
                    t.name
                )));
            }
            rows.push((k, j));
        }
    }
    let time = |&(k, j): &(usize, usize)| tracks[k].states[j].time_s;
    let mut interleaved = rows.clone();
    interleaved.sort_by(|a, b| time(a).total_cmp(&time(b)).then(a.0.cmp(&b.0)));
    // Interleaving must not change the order in which the tracks are first
    // named (the reader numbers aircraft, and picks the ownship, by it).
    let mut named: Vec<usize> = Vec::new();
    for &(k, _) in &interleaved {
        if named.last() != Some(&k) && !named.contains(&k) {
            named.push(k);
        }
    }
    let mut in_order: Vec<usize> = rows.iter().map(|r| r.0).collect();
    in_order.dedup();
    if named == in_order {
        rows = interleaved;
    }

    let mut buf = String::with_capacity(HEADER.len() + rows.len() * 96);
    buf.push_str(HEADER);
    for (k, j) in rows {
        let t = &tracks[k];
        let s = &t.states[j];
        let (p, v) = (s.position_m, s.velocity_mps);
        use std::fmt::Write as _;
        let _ = writeln!(
            buf,
            "{}, {:?}, {:?}, {:?}, {:?}, {:?}, {:?}, {:?}",
            t.name, p.x, p.y, p.z, v.x, v.y, v.z, s.time_s
        );
    }
    out.write_all(buf.as_bytes())
}

/// [`write_daa`] into a `String`.
///
/// Fails as [`write_daa`] does.
pub fn to_daa_string(tracks: &[Track]) -> io::Result<String> {
    let mut v = Vec::new();
    write_daa(tracks, &mut v)?;
    String::from_utf8(v).map_err(|e| invalid(e.to_string()))
}
