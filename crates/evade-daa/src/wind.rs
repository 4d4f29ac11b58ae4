//! Wind as DAIDALUS models it: one velocity of the air mass over the ground,
//! applied uniformly to every aircraft.
//!
//! DAIDALUS (nasa/daidalus, Java, as of the version the repository's files
//! come from):
//!
//! * `Daidalus.setWindVelocityTo(wind)` / `setWindVelocityFrom(wind)` store
//!   one vector W, in the *to* direction (where the air goes);
//!   `setWindVelocityFrom` negates its argument. `DaidalusCore.set_wind_velocity`
//!   applies it to the ownship and every traffic state, and `set_ownship_state`
//!   / `set_traffic_state` to every state added later.
//! * `TrafficState.applyWindVector(W)`: the air velocity is the ground velocity
//!   minus W, component by component in the aircraft's own east/north/up axes
//!   (for a geodetic state, at the aircraft's own position: the wind "at each
//!   intruder's position" is the same east/north vector there), and the
//!   aircraft's Euclidean velocity (`velocityXYZ`, used by every detector and
//!   by `ConflictData`) is that *air* velocity, projected
//!   (`EuclideanProjection.projectVelocity`) from the aircraft's position into
//!   the ownship-centred plane. Positions are unchanged. So with wind, every
//!   output — closure rates, TCPA, DCPA — is relative to the air.
//! * `DaidalusFileWalker.readState`/`readExtraColumns`: a file gives wind
//!   through the ownship's `heading` and `airspeed` columns only (traffic
//!   aircraft's are ignored); `Daidalus.setOwnshipAirVelocity(heading,
//!   airspeed)` then sets W = ground velocity − air velocity of the ownship
//!   ("resets the wind setting and the air velocity of all traffic
//!   aircraft"; its arguments are a heading and an airspeed only, so the air
//!   velocity keeps the ownship's vertical speed and W is horizontal), and
//!   the wind stays in force until a later ownship row gives another. An
//!   override (`DaidalusFileWalker.setWindVelocityTo`) replaces the file's
//!   wind at every step; a zero override reads no wind at all.
//!
//! evade implements exactly these rules (see [`WindSetting`]); the code is its
//! own.

use evade_core::math::{cos, sin};
use evade_core::DVec3;

/// A wind: the velocity of the air mass over the ground, in the *to*
/// direction (where the air is going), east/north/up components, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    /// East, north and up components of the air's ground velocity, m/s.
    pub to_enu_mps: DVec3,
}

impl Wind {
    /// No wind.
    pub const CALM: Wind = Wind {
        to_enu_mps: DVec3::ZERO,
    };

    /// A horizontal wind blowing *from* `from_rad` (clockwise from true
    /// north, the meteorological convention of weather reports and of
    /// `Daidalus.setWindVelocityFrom`) at `speed_mps`.
    ///
    /// ```
    /// use evade_daa::Wind;
    /// // A wind from the west (270°) blows to the east.
    /// let w = Wind::from_direction(270f64.to_radians(), 10.0);
    /// assert!((w.to_enu_mps.x - 10.0).abs() < 1e-12 && w.to_enu_mps.y.abs() < 1e-12);
    /// ```
    pub fn from_direction(from_rad: f64, speed_mps: f64) -> Wind {
        Wind {
            to_enu_mps: DVec3::new(-speed_mps * sin(from_rad), -speed_mps * cos(from_rad), 0.0),
        }
    }

    /// A horizontal wind blowing *to* `to_rad` (clockwise from true north,
    /// `Daidalus.setWindVelocityTo`) at `speed_mps`.
    pub fn to_direction(to_rad: f64, speed_mps: f64) -> Wind {
        Wind {
            to_enu_mps: DVec3::new(speed_mps * sin(to_rad), speed_mps * cos(to_rad), 0.0),
        }
    }

    /// The wind that makes `ground_enu_mps` the ground velocity of an
    /// aircraft flying `air`: W = ground − air, the air velocity keeping the
    /// ground velocity's vertical speed (so W is horizontal), as
    /// `Daidalus.setOwnshipAirVelocity(heading, airspeed)` derives it.
    pub fn from_ground_and_air(ground_enu_mps: DVec3, air: AirData) -> Wind {
        let a = air.horizontal_enu_mps();
        Wind {
            to_enu_mps: DVec3::new(ground_enu_mps.x - a.x, ground_enu_mps.y - a.y, 0.0),
        }
    }

    /// Whether this is no wind at all.
    pub fn is_calm(&self) -> bool {
        self.to_enu_mps == DVec3::ZERO
    }

    /// Speed of the wind, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.to_enu_mps.length()
    }

    /// Direction the wind blows *from*, rad clockwise from true north, in
    /// [0, 2π) (0 for a calm).
    pub fn from_rad(&self) -> f64 {
        let w = self.to_enu_mps;
        if w.x == 0.0 && w.y == 0.0 {
            return 0.0;
        }
        let a = evade_core::math::atan2(-w.x, -w.y);
        if a < 0.0 {
            a + core::f64::consts::TAU
        } else {
            a
        }
    }
}

/// The air velocity a row of the file gave: DAIDALUS's `heading` and
/// `airspeed` columns (read for the ownship only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirData {
    /// Heading: direction of the air velocity, rad clockwise from true north.
    pub heading_rad: f64,
    /// Airspeed: magnitude of the horizontal air velocity, m/s.
    pub airspeed_mps: f64,
}

impl AirData {
    /// The horizontal air velocity, east/north/up, m/s (up is 0).
    pub fn horizontal_enu_mps(&self) -> DVec3 {
        DVec3::new(
            self.airspeed_mps * sin(self.heading_rad),
            self.airspeed_mps * cos(self.heading_rad),
            0.0,
        )
    }
}

/// Where the wind of a replay comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum WindSetting {
    /// As `DaidalusFileWalker` reads a file: at each ownship row that gives
    /// both `heading` and `airspeed`, W = ownship ground velocity − ownship
    /// air velocity ([`Wind::from_ground_and_air`]); the wind stays in force
    /// until another ownship row gives one; calm before the first. A file
    /// without those columns is calm.
    #[default]
    FromFile,
    /// No wind: the file's `heading`/`airspeed` columns are ignored (what
    /// DAIDALUS does with a zero wind override).
    Calm,
    /// This wind at every step, overriding the file
    /// (`DaidalusFileWalker.setWindVelocityTo`).
    Fixed(Wind),
}
