//! The spherical-earth geometry DAIDALUS uses to turn geodetic states into a
//! local Euclidean frame.
//!
//! The earth is a sphere on which one nautical mile is one minute of arc
//! ([`SPHERICAL_EARTH_RADIUS_M`] ≈ 6 366 707.0195 m), not the WGS-84
//! ellipsoid. A point is projected orthographically onto the plane tangent to
//! the sphere at the reference point: x is the component along the local east,
//! y along the local north, z is the altitude above the reference altitude.
//! A velocity is projected by moving the state [`VELOCITY_STEP_S`] seconds along
//! the great circle it starts on and differencing the two projected positions.
//! This is what DAIDALUS's `ENUProjection` and `GreatCircle.linear_initial`
//! compute; the formulas here are the textbook ones and agree with DAIDALUS to
//! rounding.

use evade_core::math::{asin, atan2, cos, sin, sqrt};
use evade_core::DVec3;

use crate::units::{DEGREE, NAUTICAL_MILE_M};

/// Radius of DAIDALUS's spherical earth, m: one nautical mile (1852 m) is one
/// minute of arc, R = 1852 · 60 · 180 / π.
pub const SPHERICAL_EARTH_RADIUS_M: f64 = NAUTICAL_MILE_M * 60.0 * 180.0 / core::f64::consts::PI;

/// Time step of the velocity projection, s (DAIDALUS: 10 s).
pub const VELOCITY_STEP_S: f64 = 10.0;

/// A geodetic position: latitude and longitude in radians, altitude in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatLonAlt {
    /// Latitude, rad, positive north.
    pub lat_rad: f64,
    /// Longitude, rad, positive east.
    pub lon_rad: f64,
    /// Altitude, m.
    pub alt_m: f64,
}

impl LatLonAlt {
    /// A position from radians and metres.
    pub const fn new(lat_rad: f64, lon_rad: f64, alt_m: f64) -> Self {
        Self {
            lat_rad,
            lon_rad,
            alt_m,
        }
    }

    /// A position from degrees and metres.
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, alt_m: f64) -> Self {
        Self::new(DEGREE.to_si(lat_deg), DEGREE.to_si(lon_deg), alt_m)
    }

    /// The same horizontal position at altitude 0.
    pub const fn zero_alt(self) -> Self {
        Self::new(self.lat_rad, self.lon_rad, 0.0)
    }

    /// Unit vector from the centre of the sphere to this position (x towards
    /// 0° N 0° E, z towards the north pole).
    fn unit_vector(&self) -> DVec3 {
        let (slat, clat) = (sin(self.lat_rad), cos(self.lat_rad));
        let (slon, clon) = (sin(self.lon_rad), cos(self.lon_rad));
        DVec3::new(clat * clon, clat * slon, slat)
    }
}

/// Angle subtended at the centre of the sphere by a surface distance, rad
/// (computed as DAIDALUS does: nautical miles to minutes of arc).
#[inline]
pub fn angle_from_distance(distance_m: f64) -> f64 {
    (distance_m / NAUTICAL_MILE_M) * core::f64::consts::PI / (180.0 * 60.0)
}

/// The point reached from `start` after `distance_m` metres along the great
/// circle whose initial course is `track_rad` (clockwise from north). The
/// altitude is carried over unchanged.
pub fn great_circle_destination(start: LatLonAlt, track_rad: f64, distance_m: f64) -> LatLonAlt {
    let d = angle_from_distance(distance_m);
    let (sd, cd) = (sin(d), cos(d));
    let (slat, clat) = (sin(start.lat_rad), cos(start.lat_rad));
    let lat = asin((slat * cd + clat * sd * cos(track_rad)).clamp(-1.0, 1.0));
    let dlon = atan2(sin(track_rad) * sd * clat, cd - slat * sin(lat));
    LatLonAlt::new(lat, wrap_pi(start.lon_rad + dlon), start.alt_m)
}

/// The position reached from `start` after `time_s` seconds at the constant
/// velocity `velocity_enu_mps` (east, north, up at `start`): along the great
/// circle whose initial course is the velocity's track, the ground speed times
/// the time, and the vertical speed times the time in altitude. A negative
/// time moves backwards along the same great circle. This is DAIDALUS's
/// `Position.linear` for a geodetic position (`GreatCircle.linear_initial`),
/// with which `Daidalus.addTrafficState(id, pos, vel, time)` projects a
/// traffic state to the ownship's time.
pub fn linear_initial(start: LatLonAlt, velocity_enu_mps: DVec3, time_s: f64) -> LatLonAlt {
    let v = velocity_enu_mps;
    if time_s == 0.0 || v == DVec3::ZERO {
        return start;
    }
    let track = atan2(v.x, v.y);
    let ground_speed = sqrt(v.x * v.x + v.y * v.y);
    let mut later = great_circle_destination(start, track, ground_speed * time_s);
    later.alt_m = start.alt_m + v.z * time_s;
    later
}

/// `angle` wrapped into (−π, π].
fn wrap_pi(angle: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    if angle > -PI && angle <= PI {
        return angle;
    }
    let mut a = angle % TAU;
    if a <= -PI {
        a += TAU;
    } else if a > PI {
        a -= TAU;
    }
    a
}

/// DAIDALUS's local tangent-plane ("ENU") projection about a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnuProjection {
    reference: LatLonAlt,
    east: DVec3,
    north: DVec3,
}

impl EnuProjection {
    /// The projection whose origin is `reference` (its altitude is the zero of
    /// the projected z; DAIDALUS centres on the ownship at altitude 0).
    pub fn new(reference: LatLonAlt) -> Self {
        let (slat, clat) = (sin(reference.lat_rad), cos(reference.lat_rad));
        let (slon, clon) = (sin(reference.lon_rad), cos(reference.lon_rad));
        // Local east and north unit vectors; both stay defined at the poles
        // (east then follows the given longitude).
        let east = DVec3::new(-slon, clon, 0.0);
        let north = DVec3::new(-slat * clon, -slat * slon, clat);
        Self {
            reference,
            east,
            north,
        }
    }

    /// The reference point.
    pub fn reference(&self) -> LatLonAlt {
        self.reference
    }

    /// `position` in the projection's Euclidean frame, m: x east, y north,
    /// z altitude above the reference altitude.
    pub fn project(&self, position: LatLonAlt) -> DVec3 {
        let p = position.unit_vector() * SPHERICAL_EARTH_RADIUS_M;
        DVec3::new(
            p.dot(self.east),
            p.dot(self.north),
            position.alt_m - self.reference.alt_m,
        )
    }

    /// The velocity `velocity_enu_mps` (east, north, up at `position`, m/s)
    /// in the projection's frame: the state is moved [`VELOCITY_STEP_S`]
    /// seconds along its great circle (and vertically) and the projected
    /// positions are differenced.
    pub fn project_velocity(&self, position: LatLonAlt, velocity_enu_mps: DVec3) -> DVec3 {
        let v = velocity_enu_mps;
        let track = atan2(v.x, v.y);
        let ground_speed = sqrt(v.x * v.x + v.y * v.y);
        let mut later = great_circle_destination(position, track, ground_speed * VELOCITY_STEP_S);
        later.alt_m = position.alt_m + v.z * VELOCITY_STEP_S;
        (self.project(later) - self.project(position)) / VELOCITY_STEP_S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radius_is_one_minute_per_nautical_mile() {
        assert!((SPHERICAL_EARTH_RADIUS_M - 6_366_707.019_493_707).abs() < 1e-6);
        assert!((angle_from_distance(SPHERICAL_EARTH_RADIUS_M) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn one_minute_north_is_one_nautical_mile() {
        let o = LatLonAlt::from_degrees(33.0, -117.0, 0.0);
        let p = LatLonAlt::from_degrees(33.0 + 1.0 / 60.0, -117.0, 100.0);
        let prj = EnuProjection::new(o);
        let s = prj.project(p);
        // Orthographic: R·sin(1′) north, nothing east.
        let expected = SPHERICAL_EARTH_RADIUS_M * libm::sin(angle_from_distance(1852.0));
        assert!((s.y - expected).abs() < 1e-6, "{s:?}");
        assert!(s.x.abs() < 1e-6);
        assert_eq!(s.z, 100.0);
        assert!(prj.project(o).length() < 1e-6);
    }

    /// DAIDALUS states its projection differently: a sphere point
    /// (θ = π/2 − lat, φ = π − lon) is rotated so the reference lands on
    /// (R, 0, 0) with the rows ref/|ref|, ŷ = unit(ref.y, −ref.x, 0),
    /// ẑ = unit(ref × (ref.y, −ref.x, 0)), and the plane point is
    /// (ŷ·p, −ẑ·p). That is the same east/north tangent-plane projection.
    #[test]
    fn same_as_the_rotated_sphere_statement() {
        let sphere = |p: LatLonAlt| {
            let (theta, phi) = (
                core::f64::consts::FRAC_PI_2 - p.lat_rad,
                core::f64::consts::PI - p.lon_rad,
            );
            DVec3::new(
                libm::sin(theta) * libm::cos(phi),
                libm::sin(theta) * libm::sin(phi),
                libm::cos(theta),
            ) * SPHERICAL_EARTH_RADIUS_M
        };
        let rotated = |r: LatLonAlt, p: LatLonAlt| {
            let (r, p) = (sphere(r), sphere(p));
            let t = DVec3::new(r.y, -r.x, 0.0);
            let (y, z) = (t.normalize(), r.cross(t).normalize());
            (y.dot(p), -z.dot(p))
        };
        for (r, p) in [
            ((33.8149396, -117.0), (34.55753661, -117.00284125)),
            ((40.698821, -74.007436), (40.762658, -73.897413)),
            ((-45.0, 170.0), (-44.5, -179.5)),
            ((0.0, 0.0), (0.3, -0.2)),
        ] {
            let r = LatLonAlt::from_degrees(r.0, r.1, 0.0);
            let p = LatLonAlt::from_degrees(p.0, p.1, 0.0);
            let ours = EnuProjection::new(r).project(p);
            let (x, y) = rotated(r, p);
            assert!(
                (ours.x - x).abs() < 1e-6 && (ours.y - y).abs() < 1e-6,
                "{ours:?} vs {x} {y}"
            );
        }
    }

    #[test]
    fn velocity_at_origin_is_kept() {
        let o = LatLonAlt::from_degrees(40.7, -74.0, 3000.0);
        let prj = EnuProjection::new(o.zero_alt());
        let v = DVec3::new(60.0, -80.0, 2.5);
        let pv = prj.project_velocity(o, v);
        assert!((pv - v).length() < 1e-6, "{pv:?}");
    }

    #[test]
    fn great_circle_east_along_equator() {
        let o = LatLonAlt::new(0.0, 0.0, 0.0);
        let p = great_circle_destination(o, core::f64::consts::FRAC_PI_2, 1852.0 * 60.0);
        assert!(p.lat_rad.abs() < 1e-15);
        assert!((p.lon_rad - 1f64.to_radians()).abs() < 1e-15);
        assert!((wrap_pi(3.0 * core::f64::consts::PI) - core::f64::consts::PI).abs() < 1e-12);
    }
}
