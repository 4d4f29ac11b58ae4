//! Physical-sanity bounds on the numbers of a `.daa` file.
//!
//! A number can be finite and still absurd (`-1e308` ft, a latitude of 1000°,
//! an altitude below the centre of the Earth). Such a value is not an
//! encounter: every later quantity (projection, metrics, closed loop) would
//! overflow to infinity or NaN. The reader refuses a value outside these
//! bounds with [`DaaError::OutOfRange`](crate::DaaError::OutOfRange), naming
//! its line, field and column. The bounds are deliberately generous — far
//! beyond any aircraft — so that no real recording is refused; they are
//! checked after conversion to SI.

/// Largest |latitude|, rad (90°).
pub const MAX_ABS_LATITUDE_RAD: f64 = core::f64::consts::FRAC_PI_2;

/// Largest |longitude|, rad (360°: files written 0°–360° are accepted).
pub const MAX_ABS_LONGITUDE_RAD: f64 = core::f64::consts::TAU;

/// Lowest altitude (geodetic `alt`, Euclidean `sz`/`alt`), m: about the
/// depth of the deepest ocean trench, far above the centre of the Earth.
pub const MIN_ALTITUDE_M: f64 = -11_000.0;

/// Highest altitude, m (1,000 km: well above any aircraft, and above the
/// Kármán line by a factor of ten).
pub const MAX_ALTITUDE_M: f64 = 1_000_000.0;

/// Largest |horizontal coordinate| of a Euclidean file (`sx`, `sy`), m: half
/// the Earth's circumference, beyond which a local plane means nothing.
pub const MAX_ABS_HORIZONTAL_M: f64 = 20_015_087.0;

/// Largest |speed component| (`vx vy vz`, `gs`, `vs`, `airspeed`), m/s:
/// 10 km/s, above orbital speed.
pub const MAX_ABS_SPEED_MPS: f64 = 10_000.0;

/// Largest |track| or |heading|, rad (720°).
pub const MAX_ABS_ANGLE_RAD: f64 = 2.0 * core::f64::consts::TAU;

/// Largest |time|, s (10¹⁰ s, over 300 years: a Unix time in seconds or
/// milliseconds still fits).
pub const MAX_ABS_TIME_S: f64 = 1e10;
