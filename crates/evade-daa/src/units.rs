//! Units of measure as `.daa` files name them, and their conversion to SI.
//!
//! Names are matched case-insensitively, with or without the surrounding
//! brackets of a units line (`[ft]` and `ft` are the same unit). Internally
//! everything is SI: metres, metres per second, seconds, and radians for
//! angles.

use core::f64::consts::PI;

/// What a unit measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dimension {
    /// An angle (SI: radian).
    Angle,
    /// A length (SI: metre).
    Length,
    /// A speed (SI: metre per second).
    Speed,
    /// A time (SI: second).
    Time,
    /// No dimension: `unitless`, `none`, `unspecified`.
    None,
}

impl core::fmt::Display for Dimension {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Dimension::Angle => "an angle",
            Dimension::Length => "a length",
            Dimension::Speed => "a speed",
            Dimension::Time => "a time",
            Dimension::None => "unitless",
        })
    }
}

/// A unit: its canonical name, its dimension and its ratio to the SI unit.
///
/// A value `v` in this unit is `v · numerator / denominator` in SI. Keeping
/// the ratio as a fraction makes exact conversions exact (46 000 ms is exactly
/// 46 s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Canonical name (`"ft"`, `"knot"`, …).
    pub name: &'static str,
    /// What the unit measures.
    pub dimension: Dimension,
    /// Numerator of the ratio to SI.
    pub numerator: f64,
    /// Denominator of the ratio to SI.
    pub denominator: f64,
}

impl Unit {
    const fn new(
        name: &'static str,
        dimension: Dimension,
        numerator: f64,
        denominator: f64,
    ) -> Self {
        Self {
            name,
            dimension,
            numerator,
            denominator,
        }
    }

    /// `value` in this unit, converted to SI.
    #[inline]
    pub fn to_si(&self, value: f64) -> f64 {
        value * self.numerator / self.denominator
    }

    /// `value` in SI, converted to this unit.
    #[inline]
    pub fn from_si(&self, value: f64) -> f64 {
        value * self.denominator / self.numerator
    }
}

/// Feet in metres (international foot).
pub const FOOT_M: f64 = 0.3048;
/// Nautical mile in metres.
pub const NAUTICAL_MILE_M: f64 = 1852.0;

/// Radian.
pub const RADIAN: Unit = Unit::new("rad", Dimension::Angle, 1.0, 1.0);
/// Degree of arc.
pub const DEGREE: Unit = Unit::new("deg", Dimension::Angle, PI, 180.0);
/// Metre.
pub const METRE: Unit = Unit::new("m", Dimension::Length, 1.0, 1.0);
/// Kilometre.
pub const KILOMETRE: Unit = Unit::new("km", Dimension::Length, 1000.0, 1.0);
/// International foot.
pub const FOOT: Unit = Unit::new("ft", Dimension::Length, FOOT_M, 1.0);
/// Nautical mile (1852 m).
pub const NAUTICAL_MILE: Unit = Unit::new("nmi", Dimension::Length, NAUTICAL_MILE_M, 1.0);
/// Statute mile.
pub const MILE: Unit = Unit::new("mi", Dimension::Length, 1609.344, 1.0);
/// Metre per second.
pub const METRE_PER_SECOND: Unit = Unit::new("m/s", Dimension::Speed, 1.0, 1.0);
/// Knot (nautical mile per hour).
pub const KNOT: Unit = Unit::new("knot", Dimension::Speed, NAUTICAL_MILE_M, 3600.0);
/// Foot per minute.
pub const FOOT_PER_MINUTE: Unit = Unit::new("fpm", Dimension::Speed, FOOT_M, 60.0);
/// Foot per second.
pub const FOOT_PER_SECOND: Unit = Unit::new("ft/s", Dimension::Speed, FOOT_M, 1.0);
/// Kilometre per hour.
pub const KILOMETRE_PER_HOUR: Unit = Unit::new("km/h", Dimension::Speed, 1000.0, 3600.0);
/// Statute mile per hour.
pub const MILE_PER_HOUR: Unit = Unit::new("mph", Dimension::Speed, 1609.344, 3600.0);
/// Second.
pub const SECOND: Unit = Unit::new("s", Dimension::Time, 1.0, 1.0);
/// Millisecond.
pub const MILLISECOND: Unit = Unit::new("ms", Dimension::Time, 1.0, 1000.0);
/// Minute.
pub const MINUTE: Unit = Unit::new("min", Dimension::Time, 60.0, 1.0);
/// Hour.
pub const HOUR: Unit = Unit::new("h", Dimension::Time, 3600.0, 1.0);
/// No unit (`unitless`, `none`, `unspecified`).
pub const UNITLESS: Unit = Unit::new("unitless", Dimension::None, 1.0, 1.0);

/// Every accepted spelling (lower case) and its unit.
const TABLE: &[(&str, Unit)] = &[
    ("rad", RADIAN),
    ("radian", RADIAN),
    ("radians", RADIAN),
    ("deg", DEGREE),
    ("degree", DEGREE),
    ("degrees", DEGREE),
    ("m", METRE),
    ("meter", METRE),
    ("meters", METRE),
    ("metre", METRE),
    ("metres", METRE),
    ("km", KILOMETRE),
    ("kilometer", KILOMETRE),
    ("kilometers", KILOMETRE),
    ("kilometre", KILOMETRE),
    ("kilometres", KILOMETRE),
    ("ft", FOOT),
    ("foot", FOOT),
    ("feet", FOOT),
    ("nmi", NAUTICAL_MILE),
    ("nm", NAUTICAL_MILE),
    ("nautical_mile", NAUTICAL_MILE),
    ("nautical_miles", NAUTICAL_MILE),
    ("mi", MILE),
    ("mile", MILE),
    ("miles", MILE),
    ("m/s", METRE_PER_SECOND),
    ("mps", METRE_PER_SECOND),
    ("meter_per_second", METRE_PER_SECOND),
    ("metre_per_second", METRE_PER_SECOND),
    ("knot", KNOT),
    ("knots", KNOT),
    ("kn", KNOT),
    ("kt", KNOT),
    ("kts", KNOT),
    ("nmi/h", KNOT),
    ("fpm", FOOT_PER_MINUTE),
    ("ft/min", FOOT_PER_MINUTE),
    ("ftpm", FOOT_PER_MINUTE),
    ("ft/s", FOOT_PER_SECOND),
    ("ftps", FOOT_PER_SECOND),
    ("fps", FOOT_PER_SECOND),
    ("km/h", KILOMETRE_PER_HOUR),
    ("kph", KILOMETRE_PER_HOUR),
    ("kmh", KILOMETRE_PER_HOUR),
    ("mph", MILE_PER_HOUR),
    ("s", SECOND),
    ("sec", SECOND),
    ("second", SECOND),
    ("seconds", SECOND),
    ("ms", MILLISECOND),
    ("millisecond", MILLISECOND),
    ("milliseconds", MILLISECOND),
    ("min", MINUTE),
    ("minute", MINUTE),
    ("minutes", MINUTE),
    ("h", HOUR),
    ("hr", HOUR),
    ("hour", HOUR),
    ("hours", HOUR),
    ("unitless", UNITLESS),
    ("none", UNITLESS),
    ("unspecified", UNITLESS),
];

/// The unit named `name` (case-insensitive; surrounding brackets and
/// white space are ignored), or `None` when the name is not known.
///
/// ```
/// use evade_daa::units::{parse_unit, Dimension};
/// let kn = parse_unit("[kn]").unwrap();
/// assert_eq!(kn.dimension, Dimension::Speed);
/// assert!((kn.to_si(1.0) - 1852.0 / 3600.0).abs() < 1e-15);
/// assert!(parse_unit("furlong").is_none());
/// ```
pub fn parse_unit(name: &str) -> Option<Unit> {
    let mut s = name.trim();
    if let Some(inner) = s.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
        s = inner.trim();
    }
    TABLE
        .iter()
        .find(|(spelling, _)| spelling.eq_ignore_ascii_case(s))
        .map(|(_, unit)| *unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert_eq!(MILLISECOND.to_si(46000.0), 46.0);
        assert_eq!(FOOT.to_si(1.0), 0.3048);
        assert!((DEGREE.to_si(180.0) - PI).abs() < 1e-15);
        assert!((KNOT.from_si(KNOT.to_si(799.951467)) - 799.951467).abs() < 1e-12);
        assert_eq!(parse_unit("FT/MIN"), Some(FOOT_PER_MINUTE));
        assert_eq!(parse_unit(" [ s ] "), Some(SECOND));
        assert_eq!(parse_unit("[]"), None);
    }
}
