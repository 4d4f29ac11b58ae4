//! The `.daa` reader.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use evade_core::math::{cos, sin};
use evade_core::DVec3;

use crate::error::{DaaError, ReadError};
use crate::geo::{EnuProjection, LatLonAlt};
use crate::limits;
use crate::model::{
    time_key, AirData, Encounter, ExtraColumn, ExtraValue, Geodetic, PositionForm, State, Track,
    VelocityForm,
};
use crate::units::{self, parse_unit, Dimension, Unit};

/// Splits one line into fields the way `.daa` files are separated: a comma
/// with optional white space around it, or a run of white space, separates
/// two fields. Leading and trailing white space is ignored, and so is one
/// trailing comma; `a,,b` has an empty middle field.
///
/// ```
/// use evade_daa::split_fields;
/// assert_eq!(split_fields(" Ownship,  0.0 ,1\t2 "), ["Ownship", "0.0", "1", "2"]);
/// assert_eq!(split_fields("a,,b,"), ["a", "", "b"]);
/// assert!(split_fields("   ").is_empty());
/// ```
pub fn split_fields(line: &str) -> Vec<&str> {
    let s = line.trim_matches(|c: char| c.is_ascii_whitespace());
    if s.is_empty() {
        return Vec::new();
    }
    let b = s.as_bytes();
    let mut fields = Vec::new();
    let mut start = 0;
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_whitespace() || b[i] == b',' {
            let end = i;
            while i < b.len() && b[i].is_ascii_whitespace() {
                i += 1;
            }
            if i < b.len() && b[i] == b',' {
                i += 1;
                while i < b.len() && b[i].is_ascii_whitespace() {
                    i += 1;
                }
            }
            fields.push(&s[start..end]);
            start = i;
        } else {
            i += 1;
        }
    }
    // `s` does not end in white space, so the last field is empty only after
    // a trailing comma, which is dropped.
    if start < s.len() {
        fields.push(&s[start..]);
    }
    fields
}

/// What a column means to the reader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Role {
    Name,
    Lat,
    Lon,
    Alt,
    Sx,
    Sy,
    Sz,
    Vx,
    Vy,
    Vz,
    Trk,
    Gs,
    Vs,
    Time,
}

impl Role {
    fn from_header(name: &str) -> Option<Role> {
        let n = name.to_ascii_lowercase();
        Some(match n.as_str() {
            "name" => Role::Name,
            "lat" | "latitude" => Role::Lat,
            "lon" | "long" | "longitude" => Role::Lon,
            "alt" | "altitude" => Role::Alt,
            "sx" | "east" => Role::Sx,
            "sy" | "north" => Role::Sy,
            "sz" => Role::Sz,
            "vx" => Role::Vx,
            "vy" => Role::Vy,
            "vz" => Role::Vz,
            "trk" | "track" => Role::Trk,
            "gs" | "groundspeed" => Role::Gs,
            "vs" => Role::Vs,
            "time" => Role::Time,
            _ => return None,
        })
    }

    /// The canonical header spelling.
    fn header_name(self) -> &'static str {
        match self {
            Role::Name => "name",
            Role::Lat => "lat",
            Role::Lon => "lon",
            Role::Alt => "alt",
            Role::Sx => "sx",
            Role::Sy => "sy",
            Role::Sz => "sz",
            Role::Vx => "vx",
            Role::Vy => "vy",
            Role::Vz => "vz",
            Role::Trk => "trk",
            Role::Gs => "gs",
            Role::Vs => "vs",
            Role::Time => "time",
        }
    }

    /// The unit DAIDALUS assumes without a units line.
    fn default_unit(self) -> Unit {
        match self {
            Role::Name => units::UNITLESS,
            Role::Lat | Role::Lon | Role::Trk => units::DEGREE,
            Role::Alt | Role::Sz => units::FOOT,
            Role::Sx | Role::Sy => units::NAUTICAL_MILE,
            Role::Vx | Role::Vy | Role::Gs => units::KNOT,
            Role::Vz | Role::Vs => units::FOOT_PER_MINUTE,
            Role::Time => units::SECOND,
        }
    }
}

impl Role {
    /// The physical-sanity bounds of the column in SI, and the bound in
    /// words (see [`crate::limits`]).
    fn bounds(self) -> (f64, f64, &'static str) {
        use limits::*;
        match self {
            Role::Name => (f64::NEG_INFINITY, f64::INFINITY, ""),
            Role::Lat => (
                -MAX_ABS_LATITUDE_RAD,
                MAX_ABS_LATITUDE_RAD,
                "a latitude is within ±90°",
            ),
            Role::Lon => (
                -MAX_ABS_LONGITUDE_RAD,
                MAX_ABS_LONGITUDE_RAD,
                "a longitude is within ±360°",
            ),
            Role::Alt | Role::Sz => (
                MIN_ALTITUDE_M,
                MAX_ALTITUDE_M,
                "an altitude is between -11,000 m and 1,000,000 m (the centre of the Earth is 6,367 km down)",
            ),
            Role::Sx | Role::Sy => (
                -MAX_ABS_HORIZONTAL_M,
                MAX_ABS_HORIZONTAL_M,
                "a horizontal coordinate is within ±20,015 km (half the Earth's circumference)",
            ),
            Role::Vx | Role::Vy | Role::Vz | Role::Gs | Role::Vs => (
                -MAX_ABS_SPEED_MPS,
                MAX_ABS_SPEED_MPS,
                "a speed is within ±10,000 m/s",
            ),
            Role::Trk => (
                -MAX_ABS_ANGLE_RAD,
                MAX_ABS_ANGLE_RAD,
                "an angle is within ±720°",
            ),
            Role::Time => (
                -MAX_ABS_TIME_S,
                MAX_ABS_TIME_S,
                "a time is within ±1e10 s",
            ),
        }
    }
}

/// A column the reader interprets: where it is and its unit.
#[derive(Clone, Copy, Debug)]
struct Col {
    index: usize,
    unit: Unit,
}

fn is_unitless_word(s: &str) -> bool {
    [
        "unitless",
        "none",
        "unspecified",
        "[none]",
        "[unitless]",
        "[unspecified]",
    ]
    .iter()
    .any(|w| w.eq_ignore_ascii_case(s))
}

fn is_bracketed(s: &str) -> bool {
    s.len() >= 2 && s.starts_with('[') && s.ends_with(']')
}

fn is_units_line(fields: &[&str]) -> bool {
    !fields.is_empty()
        && (fields.iter().any(|f| is_bracketed(f)) || fields.iter().all(|f| is_unitless_word(f)))
}

/// The interpreted layout of a file: which column plays which role.
struct Layout {
    columns: Vec<String>,
    header_line: usize,
    name: usize,
    position_form: PositionForm,
    velocity_form: VelocityForm,
    /// Position columns: (lat, lon, alt) or (sx, sy, sz).
    pos: [Col; 3],
    /// The roles of the position columns.
    pos_roles: [Role; 3],
    /// Velocity columns: (vx, vy, vz) or (trk, gs, vs).
    vel: [Col; 3],
    /// The roles of the velocity columns.
    vel_roles: [Role; 3],
    time: Option<Col>,
    /// Indices of the columns kept as extras.
    extras: Vec<usize>,
    /// The ownship's air velocity columns DAIDALUS reads (`heading`,
    /// `airspeed`; kept among the extras too), with their units once the
    /// units line is read.
    air: Option<[Col; 2]>,
}

impl Layout {
    fn from_header(fields: &[&str], line: usize) -> Result<Self, DaaError> {
        let mut first: HashMap<Role, usize> = HashMap::new();
        let mut names: HashMap<String, usize> = HashMap::new();
        for (i, f) in fields.iter().enumerate() {
            let twice = |j: usize| DaaError::DuplicateColumn {
                line,
                column: fields[j].to_string(),
                first: j + 1,
                second: i + 1,
            };
            if !f.is_empty() {
                if let Some(&j) = names.get(&f.to_ascii_lowercase()) {
                    return Err(twice(j));
                }
                names.insert(f.to_ascii_lowercase(), i);
            }
            if let Some(role) = Role::from_header(f) {
                if let Some(&j) = first.get(&role) {
                    return Err(twice(j));
                }
                first.insert(role, i);
            }
        }
        let has = |roles: &[Role]| roles.iter().any(|r| first.contains_key(r));
        let conflict = |what: &str| DaaError::ConflictingColumns {
            line,
            what: what.to_string(),
        };
        if has(&[Role::Lat, Role::Lon]) && has(&[Role::Sx, Role::Sy, Role::Sz]) {
            return Err(conflict(
                "geodetic positions (`lat lon alt`) and Euclidean ones (`sx sy sz`, `east north`) \
                 are both given; keep one form",
            ));
        }
        if has(&[Role::Sz]) && has(&[Role::Alt]) {
            return Err(conflict(
                "both `sz` and `alt` give the vertical position; keep one",
            ));
        }
        if has(&[Role::Vx, Role::Vy, Role::Vz]) && has(&[Role::Trk, Role::Gs, Role::Vs]) {
            return Err(conflict(
                "Cartesian velocities (`vx vy vz`) and polar ones (`trk gs vs`) are both given; \
                 keep one form",
            ));
        }
        let missing = |what: &str| DaaError::MissingColumn {
            line,
            what: what.to_string(),
        };
        let col = |role: Role| {
            first.get(&role).map(|&index| Col {
                index,
                unit: role.default_unit(),
            })
        };
        let name = *first.get(&Role::Name).ok_or_else(|| missing("`name`"))?;

        let mut used: Vec<Role> = vec![Role::Name];
        let (position_form, pos, pos_roles) = if first.contains_key(&Role::Lat)
            || first.contains_key(&Role::Lon)
        {
            let lat = col(Role::Lat)
                .ok_or_else(|| missing("`lat` (geodetic positions need `lat lon alt`)"))?;
            let lon = col(Role::Lon)
                .ok_or_else(|| missing("`lon` (geodetic positions need `lat lon alt`)"))?;
            let alt = col(Role::Alt)
                .ok_or_else(|| missing("`alt` (geodetic positions need `lat lon alt`)"))?;
            let roles = [Role::Lat, Role::Lon, Role::Alt];
            used.extend(roles);
            (PositionForm::Geodetic, [lat, lon, alt], roles)
        } else if first.contains_key(&Role::Sx) || first.contains_key(&Role::Sy) {
            let sx = col(Role::Sx).ok_or_else(|| {
                missing("`sx` or `east` (Euclidean positions need `sx sy sz` or `east north alt`)")
            })?;
            let sy = col(Role::Sy).ok_or_else(|| {
                missing("`sy` or `north` (Euclidean positions need `sx sy sz` or `east north alt`)")
            })?;
            let (sz, role) =
                match (col(Role::Sz), col(Role::Alt)) {
                    (Some(c), _) => (c, Role::Sz),
                    (None, Some(c)) => (c, Role::Alt),
                    (None, None) => return Err(missing(
                        "`sz` or `alt` (Euclidean positions need `sx sy sz` or `east north alt`)",
                    )),
                };
            let roles = [Role::Sx, Role::Sy, role];
            used.extend(roles);
            (PositionForm::Euclidean, [sx, sy, sz], roles)
        } else {
            return Err(missing(
                "position columns: `lat lon alt`, `sx sy sz` or `east north alt`",
            ));
        };

        let cartesian = [Role::Vx, Role::Vy, Role::Vz];
        let polar = [Role::Trk, Role::Gs, Role::Vs];
        let (velocity_form, roles) = if cartesian.iter().any(|r| first.contains_key(r)) {
            (VelocityForm::Cartesian, cartesian)
        } else if polar.iter().any(|r| first.contains_key(r)) {
            (VelocityForm::TrackGroundSpeed, polar)
        } else {
            return Err(missing("velocity columns: `vx vy vz` or `trk gs vs`"));
        };
        let mut vel = [Col {
            index: 0,
            unit: units::UNITLESS,
        }; 3];
        for (k, role) in roles.iter().enumerate() {
            vel[k] = col(*role).ok_or_else(|| {
                missing(&format!(
                    "`{}` (velocities need `{} {} {}`)",
                    role.header_name(),
                    roles[0].header_name(),
                    roles[1].header_name(),
                    roles[2].header_name(),
                ))
            })?;
        }
        used.extend(roles);
        let time = col(Role::Time);
        if time.is_some() {
            used.push(Role::Time);
        }

        let used_idx: HashSet<usize> = used.iter().filter_map(|r| first.get(r).copied()).collect();
        let extras = (0..fields.len())
            .filter(|i| !used_idx.contains(i))
            .collect();
        // DaidalusFileWalker.readExtraColumns: `heading` and `airspeed` (both)
        // give the ownship's air velocity. Without a unit DAIDALUS's
        // ParameterData takes a value in internal units (rad, m/s).
        let find = |name: &str| fields.iter().position(|f| f.eq_ignore_ascii_case(name));
        let air = match (find("heading"), find("airspeed")) {
            (Some(h), Some(a)) => Some([
                Col {
                    index: h,
                    unit: units::RADIAN,
                },
                Col {
                    index: a,
                    unit: units::METRE_PER_SECOND,
                },
            ]),
            _ => None,
        };
        Ok(Layout {
            columns: fields.iter().map(|s| s.to_string()).collect(),
            header_line: line,
            name,
            position_form,
            velocity_form,
            pos,
            pos_roles,
            vel,
            vel_roles: roles,
            time,
            extras,
            air,
        })
    }

    /// The role-bearing columns with the role each plays.
    fn roles(&self) -> Vec<(Role, usize)> {
        let mut out: Vec<(Role, usize)> = self
            .pos_roles
            .iter()
            .zip(self.pos.iter())
            .chain(self.vel_roles.iter().zip(self.vel.iter()))
            .map(|(r, c)| (*r, c.index))
            .collect();
        if let Some(t) = self.time {
            out.push((Role::Time, t.index));
        }
        out
    }

    fn unit_slot(&mut self, index: usize) -> Option<&mut Col> {
        self.pos
            .iter_mut()
            .chain(self.vel.iter_mut())
            .chain(self.time.iter_mut())
            .find(|c| c.index == index)
    }

    /// Sets the unit of an air velocity column (`heading`: an angle,
    /// `airspeed`: a speed) from the units line.
    fn air_unit(
        &mut self,
        index: usize,
        raw: &str,
        inner: &str,
        line: usize,
    ) -> Result<(), DaaError> {
        let Some(air) = self.air.as_mut() else {
            return Ok(());
        };
        for (slot, expected) in air.iter_mut().zip([Dimension::Angle, Dimension::Speed]) {
            if slot.index != index {
                continue;
            }
            let unit = parse_unit(inner).ok_or_else(|| DaaError::UnknownUnit {
                line,
                column: self.columns[index].clone(),
                unit: raw.to_string(),
            })?;
            if unit.dimension != expected {
                return Err(DaaError::WrongUnitKind {
                    line,
                    column: self.columns[index].clone(),
                    unit: raw.to_string(),
                    found: unit.dimension,
                    expected,
                });
            }
            slot.unit = unit;
        }
        Ok(())
    }

    /// Applies a units line.
    fn apply_units(
        &mut self,
        fields: &[&str],
        line: usize,
    ) -> Result<Vec<Option<String>>, DaaError> {
        if fields.len() > self.columns.len() {
            return Err(DaaError::TooManyUnits {
                line,
                units: fields.len(),
                columns: self.columns.len(),
            });
        }
        let roles = self.roles();
        let mut extra_units = vec![None; self.columns.len()];
        for (i, raw) in fields.iter().enumerate() {
            let inner = raw
                .strip_prefix('[')
                .and_then(|t| t.strip_suffix(']'))
                .unwrap_or(raw)
                .trim();
            if i == self.name {
                continue;
            }
            let Some(&(role, _)) = roles.iter().find(|(_, idx)| *idx == i) else {
                if !is_unitless_word(inner) && !inner.is_empty() {
                    extra_units[i] = Some(inner.to_string());
                    self.air_unit(i, raw, inner, line)?;
                }
                continue;
            };
            if is_unitless_word(inner) {
                // Unspecified: the column keeps its default unit.
                continue;
            }
            let unit = parse_unit(inner).ok_or_else(|| DaaError::UnknownUnit {
                line,
                column: self.columns[i].clone(),
                unit: raw.to_string(),
            })?;
            let expected = role.default_unit().dimension;
            if unit.dimension != expected {
                return Err(DaaError::WrongUnitKind {
                    line,
                    column: self.columns[i].clone(),
                    unit: raw.to_string(),
                    found: unit.dimension,
                    expected,
                });
            }
            if let Some(slot) = self.unit_slot(i) {
                slot.unit = unit;
            }
        }
        Ok(extra_units)
    }
}

/// One data row, before the world frame is known.
struct Row {
    line: usize,
    aircraft: usize,
    time_s: f64,
    pos: [f64; 3],
    vel_enu: DVec3,
    air: Option<AirData>,
    extras: Vec<ExtraValue>,
}

/// Reads a `.daa` text (DAIDALUS encounter file, or an MIT LL encounter table
/// in the same form) into an [`Encounter`], in SI.
///
/// See the crate documentation for the accepted forms. Never panics.
///
/// ```
/// let text = "NAME sx sy sz vx vy vz time\n\
///             [none] [m] [m] [m] [m/s] [m/s] [m/s] [s]\n\
///             own 0 0 100 0 10 0 0\n\
///             \" 0 10 100 0 10 0 1\n";
/// let enc = evade_daa::parse_daa(text).unwrap();
/// assert_eq!(enc.aircraft.len(), 1);
/// assert_eq!(enc.aircraft[0].states[1].position_m.y, 10.0);
/// ```
pub fn parse_daa(text: &str) -> Result<Encounter, DaaError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().filter_map(|(i, l)| {
        let t = l.trim_matches(|c: char| c.is_ascii_whitespace());
        if t.is_empty() || t.starts_with('#') {
            None
        } else {
            Some((i + 1, l))
        }
    });

    let Some((header_line, header)) = lines.next() else {
        return Err(DaaError::Empty {
            line: text.lines().count().max(1),
        });
    };
    let header_fields = split_fields(header);
    let mut layout = Layout::from_header(&header_fields, header_line)?;
    let ncols = layout.columns.len();
    let mut extra_units: Vec<Option<String>> = vec![None; ncols];

    let mut pending = lines.next();
    if let Some((line, l)) = pending {
        let f = split_fields(l);
        if is_units_line(&f) {
            extra_units = layout.apply_units(&f, line)?;
            pending = lines.next();
        }
    }

    let mut names: Vec<String> = Vec::new();
    let mut index_of: HashMap<String, usize> = HashMap::new();
    let mut seen_times: Vec<HashSet<u64>> = Vec::new();
    let mut counts: Vec<usize> = Vec::new();
    let mut rows: Vec<Row> = Vec::new();
    let mut prev: Option<Vec<&str>> = None;

    while let Some((line, l)) = pending {
        let raw = split_fields(l);
        if raw.len() < ncols {
            return Err(DaaError::ShortRow {
                line,
                found: raw.len(),
                expected: ncols,
            });
        }
        if raw.len() > ncols {
            return Err(DaaError::LongRow {
                line,
                found: raw.len(),
                expected: ncols,
            });
        }
        let mut fields: Vec<&str> = Vec::with_capacity(ncols);
        for (c, f) in raw.iter().take(ncols).enumerate() {
            if *f == "\"" {
                match &prev {
                    Some(p) => fields.push(p[c]),
                    None if c == layout.name => return Err(DaaError::UnknownAircraft { line }),
                    None => {
                        return Err(DaaError::NothingToRepeat {
                            line,
                            column: layout.columns[c].clone(),
                        })
                    }
                }
            } else {
                fields.push(f);
            }
        }

        let name = fields[layout.name];
        if name.is_empty() {
            return Err(DaaError::EmptyName { line });
        }
        let number = |c: Col, (lo, hi, bound): (f64, f64, &str)| -> Result<f64, DaaError> {
            let text = fields[c.index];
            let bad = || DaaError::BadNumber {
                line,
                column: layout.columns[c.index].clone(),
                text: text.to_string(),
            };
            let v: f64 = text.parse().map_err(|_| bad())?;
            let si = c.unit.to_si(v);
            if !(v.is_finite() && si.is_finite()) {
                return Err(bad());
            }
            // A relative margin so that a bound written in another unit
            // (90 deg, 360 deg) is not refused for its rounding.
            let margin = 1e-12 * lo.abs().max(hi.abs());
            if si < lo - margin || si > hi + margin {
                return Err(DaaError::OutOfRange {
                    line,
                    column: layout.columns[c.index].clone(),
                    field: c.index + 1,
                    text: text.to_string(),
                    bound: bound.to_string(),
                });
            }
            Ok(si)
        };
        let pos = [
            number(layout.pos[0], layout.pos_roles[0].bounds())?,
            number(layout.pos[1], layout.pos_roles[1].bounds())?,
            number(layout.pos[2], layout.pos_roles[2].bounds())?,
        ];
        let v = [
            number(layout.vel[0], layout.vel_roles[0].bounds())?,
            number(layout.vel[1], layout.vel_roles[1].bounds())?,
            number(layout.vel[2], layout.vel_roles[2].bounds())?,
        ];
        // The air velocity of the row, when both fields hold a value (an
        // empty field leaves it unknown, as DAIDALUS's columnHasValue).
        let air = match layout.air {
            Some([h, a]) if !fields[h.index].is_empty() && !fields[a.index].is_empty() => {
                Some(AirData {
                    heading_rad: number(h, Role::Trk.bounds())?,
                    airspeed_mps: number(a, Role::Gs.bounds())?,
                })
            }
            _ => None,
        };
        let vel_enu = match layout.velocity_form {
            VelocityForm::Cartesian => DVec3::new(v[0], v[1], v[2]),
            VelocityForm::TrackGroundSpeed => DVec3::new(v[1] * sin(v[0]), v[1] * cos(v[0]), v[2]),
        };
        let aircraft = match index_of.get(name) {
            Some(&k) => k,
            None => {
                let k = names.len();
                names.push(name.to_string());
                index_of.insert(name.to_string(), k);
                seen_times.push(HashSet::new());
                counts.push(0);
                k
            }
        };
        let time_s = match layout.time {
            Some(c) => number(c, Role::Time.bounds())?,
            None => counts[aircraft] as f64,
        };
        counts[aircraft] += 1;
        if !seen_times[aircraft].insert(time_key(time_s)) {
            return Err(DaaError::DuplicateTime {
                line,
                aircraft: name.to_string(),
                time_s,
            });
        }
        let extras = layout
            .extras
            .iter()
            .map(|&c| match fields[c].parse::<f64>() {
                Ok(x) => ExtraValue::Number(x),
                Err(_) => ExtraValue::Text(fields[c].to_string()),
            })
            .collect();
        rows.push(Row {
            line,
            aircraft,
            time_s,
            pos,
            vel_enu,
            air,
            extras,
        });
        prev = Some(fields);
        pending = lines.next();
    }

    if rows.is_empty() {
        return Err(DaaError::NoData {
            line: text.lines().count().max(layout.header_line),
        });
    }

    let reference = match layout.position_form {
        PositionForm::Geodetic => {
            let p = rows[0].pos;
            Some(LatLonAlt::new(p[0], p[1], 0.0))
        }
        PositionForm::Euclidean => None,
    };
    let projection = reference.map(EnuProjection::new);

    let mut aircraft: Vec<Track> = names
        .into_iter()
        .map(|name| Track {
            name,
            states: Vec::new(),
        })
        .collect();
    for row in rows {
        let (position_m, velocity_mps, geodetic) = match &projection {
            Some(prj) => {
                let g = LatLonAlt::new(row.pos[0], row.pos[1], row.pos[2]);
                (
                    prj.project(g),
                    prj.project_velocity(g, row.vel_enu),
                    Some(Geodetic {
                        position: g,
                        velocity_enu_mps: row.vel_enu,
                    }),
                )
            }
            None => (DVec3::from_array(row.pos), row.vel_enu, None),
        };
        aircraft[row.aircraft].states.push(State {
            time_s: row.time_s,
            position_m,
            velocity_mps,
            geodetic,
            air: row.air,
            extras: row.extras,
            line: row.line,
        });
    }
    // Rows may come in any order (DAIDALUS's SequenceReader keys its states
    // by time): each aircraft's states are sorted by time, stably (no two
    // share a time). The order in which aircraft are first named is kept.
    for track in &mut aircraft {
        track.states.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    }

    let extra_columns = layout
        .extras
        .iter()
        .map(|&c| ExtraColumn {
            name: layout.columns[c].clone(),
            unit: extra_units[c].clone(),
        })
        .collect();

    Ok(Encounter {
        aircraft,
        position_form: layout.position_form,
        velocity_form: layout.velocity_form,
        reference,
        has_time: layout.time.is_some(),
        extra_columns,
    })
}

/// Reads the `.daa` file at `path` (see [`parse_daa`]).
pub fn read_daa_file(path: impl AsRef<Path>) -> Result<Encounter, ReadError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: shown.clone(),
        source,
    })?;
    parse_daa_bytes(&bytes).map_err(|source| ReadError::Parse {
        path: shown,
        source,
    })
}

/// Reads a `.daa` file's bytes (see [`parse_daa`]): bytes that are not UTF-8
/// are refused with [`DaaError::InvalidUtf8`], naming the line and byte of
/// the first bad one (never replaced silently).
///
/// ```
/// use evade_daa::{parse_daa_bytes, DaaError};
/// let bytes = b"NAME sx sy sz vx vy vz\nown 0 0 0 1 0 0\nin\xff 1 1 1 0 0 0\n";
/// assert_eq!(parse_daa_bytes(bytes).unwrap_err(), DaaError::InvalidUtf8 { line: 3, byte: 3 });
/// ```
pub fn parse_daa_bytes(bytes: &[u8]) -> Result<Encounter, DaaError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_daa(text),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            Err(DaaError::InvalidUtf8 {
                line,
                byte: good.len() - start + 1,
            })
        }
    }
}

impl core::str::FromStr for Encounter {
    type Err = DaaError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_daa(s)
    }
}
