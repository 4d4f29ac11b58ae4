//! Frames: the autopilot's NED axes and geodetic positions, evade's local ENU
//! frame.
//!
//! MAVLink speaks two frames. Positions come as WGS-84 geodetic coordinates
//! (GLOBAL_POSITION_INT, ADSB_VEHICLE: latitude and longitude in 1e-7
//! degrees, altitude above mean sea level in millimetres) and velocities,
//! accelerations and local positions in north-east-down axes (NED: x north,
//! y east, z down). evade's model works in east-north-up axes (ENU: x east,
//! y north, z up, MODEL §2) in SI units.
//!
//! - **NED ↔ ENU** is a swap of the first two axes and a change of sign of the
//!   third: (e, n, u) = (y_ned, x_ned, −z_ned). It is its own inverse, so
//!   [`ned_to_enu`] and [`enu_to_ned`] are the same permutation.
//! - **Geodetic ↔ local.** The local frame is the ENU tangent frame of the
//!   WGS-84 ellipsoid at an origin (the first own fix). A point is converted
//!   exactly, through earth-centred earth-fixed (ECEF) coordinates:
//!   N(φ) = a/√(1 − e² sin²φ); X = (N + h) cos φ cos λ, Y = (N + h) cos φ sin λ,
//!   Z = (N(1 − e²) + h) sin φ; then the ECEF offset from the origin is
//!   rotated into the origin's east, north and up unit vectors. No flat-earth
//!   approximation is made, so the frame holds at any distance (the up axis
//!   is the origin's; far away, "up" in this frame is no longer the local
//!   vertical, which is what a Cartesian frame must do). The altitude is the
//!   height above the ellipsoid; the autopilot reports height above mean sea
//!   level, and the two differ by the geoid undulation, which is the same for
//!   every vehicle within a few kilometres and so cancels in relative
//!   positions.

use evade_core::DVec3;

/// WGS-84 semi-major axis a, m.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 flattening f.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared, e² = f(2 − f).
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// NED components (x north, y east, z down) to ENU (x east, y north, z up).
#[inline]
pub fn ned_to_enu(ned: DVec3) -> DVec3 {
    DVec3::new(ned.y, ned.x, -ned.z)
}

/// ENU components (x east, y north, z up) to NED (x north, y east, z down).
#[inline]
pub fn enu_to_ned(enu: DVec3) -> DVec3 {
    DVec3::new(enu.y, enu.x, -enu.z)
}

/// A WGS-84 geodetic position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Latitude, degrees, positive north, in [−90, 90].
    pub lat_deg: f64,
    /// Longitude, degrees, positive east.
    pub lon_deg: f64,
    /// Height, m (the autopilot's altitude above mean sea level; see the
    /// module documentation).
    pub alt_m: f64,
}

impl Geodetic {
    /// A position from MAVLink's integer fields: latitude and longitude in
    /// 1e-7 degrees, altitude in millimetres. `None` when the latitude is
    /// outside ±90° or the longitude outside ±180°.
    pub fn from_mavlink(lat_e7: i32, lon_e7: i32, alt_mm: i32) -> Option<Self> {
        let g = Self {
            lat_deg: f64::from(lat_e7) * 1e-7,
            lon_deg: f64::from(lon_e7) * 1e-7,
            alt_m: f64::from(alt_mm) * 1e-3,
        };
        g.is_valid().then_some(g)
    }

    /// True for a finite latitude in [−90, 90], longitude in [−180, 180] and
    /// finite altitude.
    pub fn is_valid(&self) -> bool {
        (-90.0..=90.0).contains(&self.lat_deg)
            && (-180.0..=180.0).contains(&self.lon_deg)
            && self.alt_m.is_finite()
    }

    /// Earth-centred earth-fixed coordinates, m.
    pub fn to_ecef(&self) -> DVec3 {
        let (sp, cp) = libm::sincos(self.lat_deg.to_radians());
        let (sl, cl) = libm::sincos(self.lon_deg.to_radians());
        let n = WGS84_A_M / (1.0 - WGS84_E2 * sp * sp).sqrt();
        DVec3::new(
            (n + self.alt_m) * cp * cl,
            (n + self.alt_m) * cp * sl,
            (n * (1.0 - WGS84_E2) + self.alt_m) * sp,
        )
    }

    /// The geodetic position of ECEF coordinates (fixed-point iteration on
    /// the latitude, converged to well below a millimetre near the earth's
    /// surface after a few iterations; not for points near the earth's
    /// centre).
    pub fn from_ecef(p: DVec3) -> Self {
        let lon = libm::atan2(p.y, p.x);
        let horizontal = (p.x * p.x + p.y * p.y).sqrt();
        let mut lat = libm::atan2(p.z, horizontal * (1.0 - WGS84_E2));
        let mut alt = 0.0;
        for _ in 0..6 {
            let s = libm::sin(lat);
            let n = WGS84_A_M / (1.0 - WGS84_E2 * s * s).sqrt();
            alt = if libm::cos(lat).abs() > 1e-12 {
                horizontal / libm::cos(lat) - n
            } else {
                p.z.abs() - n * (1.0 - WGS84_E2)
            };
            lat = libm::atan2(p.z, horizontal * (1.0 - WGS84_E2 * n / (n + alt)));
        }
        Self {
            lat_deg: lat.to_degrees(),
            lon_deg: lon.to_degrees(),
            alt_m: alt,
        }
    }
}

/// The local ENU tangent frame at an origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: DVec3,
    east: DVec3,
    north: DVec3,
    up: DVec3,
}

impl LocalFrame {
    /// The frame at `origin`.
    pub fn new(origin: Geodetic) -> Self {
        let (sp, cp) = libm::sincos(origin.lat_deg.to_radians());
        let (sl, cl) = libm::sincos(origin.lon_deg.to_radians());
        Self {
            origin,
            origin_ecef: origin.to_ecef(),
            east: DVec3::new(-sl, cl, 0.0),
            north: DVec3::new(-sp * cl, -sp * sl, cp),
            up: DVec3::new(cp * cl, cp * sl, sp),
        }
    }

    /// The frame's origin.
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// The position of `g` in this frame, m (x east, y north, z up).
    pub fn to_local(&self, g: &Geodetic) -> DVec3 {
        let d = g.to_ecef() - self.origin_ecef;
        DVec3::new(d.dot(self.east), d.dot(self.north), d.dot(self.up))
    }

    /// The geodetic position of local point `p`, m.
    pub fn to_geodetic(&self, p: DVec3) -> Geodetic {
        Geodetic::from_ecef(self.origin_ecef + self.east * p.x + self.north * p.y + self.up * p.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ned_enu_swaps_and_flips() {
        // 3 m north, 4 m east, 5 m down is 4 m east, 3 m north, 5 m below.
        let enu = ned_to_enu(DVec3::new(3.0, 4.0, 5.0));
        assert_eq!(enu, DVec3::new(4.0, 3.0, -5.0));
        assert_eq!(enu_to_ned(enu), DVec3::new(3.0, 4.0, 5.0));
    }

    #[test]
    fn east_at_the_equator_by_hand() {
        // At 0° N 0° E, 0.001° of longitude east: X = a cos λ, Y = a sin λ,
        // so east = a sin λ = 6 378 137 · sin(1.745 329 252e-5 rad)
        // = 111.319 490 8 m; north = 0; up = a(cos λ − 1) = −9.714e-4 m.
        let f = LocalFrame::new(Geodetic {
            lat_deg: 0.0,
            lon_deg: 0.0,
            alt_m: 0.0,
        });
        let p = f.to_local(&Geodetic {
            lat_deg: 0.0,
            lon_deg: 0.001,
            alt_m: 0.0,
        });
        assert!((p.x - 111.319_490_8).abs() < 1e-6, "{p:?}");
        assert!(p.y.abs() < 1e-9);
        assert!((p.z + 9.714e-4).abs() < 1e-6, "{p:?}");
    }

    #[test]
    fn north_at_45_degrees_by_hand() {
        // At 45° N the meridian radius is M = a(1 − e²)/(1 − e² sin²φ)^{3/2}
        // = 6 367 381.8 m, so 1e-4° of latitude (1.745 329 252e-6 rad) is
        // 11.113 m north (to first order; the second-order term is < 1 mm).
        let origin = Geodetic {
            lat_deg: 45.0,
            lon_deg: 7.0,
            alt_m: 300.0,
        };
        let f = LocalFrame::new(origin);
        let p = f.to_local(&Geodetic {
            lat_deg: 45.0001,
            ..origin
        });
        let s2 = 0.5f64;
        let m = WGS84_A_M * (1.0 - WGS84_E2) / libm::pow(1.0 - WGS84_E2 * s2, 1.5);
        assert!((m - 6_367_381.8).abs() < 0.1, "{m}");
        let expected = (m + 300.0) * 1e-4f64.to_radians();
        assert!((p.y - expected).abs() < 1e-3, "{p:?} vs {expected}");
        assert!(p.x.abs() < 1e-9);
        // 10 m above the origin is 10 m up.
        let up = f.to_local(&Geodetic {
            alt_m: 310.0,
            ..origin
        });
        assert!((up - DVec3::new(0.0, 0.0, 10.0)).length() < 1e-9);
    }

    #[test]
    fn local_round_trip() {
        let f = LocalFrame::new(Geodetic {
            lat_deg: -33.9,
            lon_deg: 151.2,
            alt_m: 50.0,
        });
        for p in [
            DVec3::new(120.0, -340.0, 25.0),
            DVec3::new(-2500.0, 4000.0, -30.0),
        ] {
            let back = f.to_local(&f.to_geodetic(p));
            assert!((back - p).length() < 1e-6, "{p:?} → {back:?}");
        }
    }

    #[test]
    fn mavlink_integers() {
        let g = Geodetic::from_mavlink(473_977_420, 85_455_940, 488_000).unwrap();
        assert!((g.lat_deg - 47.397742).abs() < 1e-12);
        assert!((g.lon_deg - 8.545594).abs() < 1e-12);
        assert_eq!(g.alt_m, 488.0);
        assert!(Geodetic::from_mavlink(950_000_000, 0, 0).is_none());
    }
}
