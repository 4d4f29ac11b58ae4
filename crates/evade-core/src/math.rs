//! The one module that owns the vector type, the scalar functions and the
//! tolerances of the model.
//!
//! Every transcendental function goes through [`libm`], never through the
//! platform's math library, so a given input gives bit-identical output on every
//! target (and with or without `std`). No fast-math anywhere.

pub use glam::DVec3;

/// The scalar type of the model (SI units or the paper's "units").
pub type Real = f64;

/// Relative tolerance of the degenerate evasion plane (MODEL §6): the plane
/// spanned by r and v is taken as degenerate when `|v × r| ≤ ε·|v|·d`, i.e. when
/// the sine of the encounter angle is at most ε.
pub const DEGENERATE_PLANE_EPSILON: Real = 1e-9;

/// Smallest relative speed (units/s) treated as motion; below it the pair is
/// reported as having no relative motion.
pub const MIN_RELATIVE_SPEED: Real = 1e-12;

/// Smallest distance (units) treated as separation; below it the two positions
/// are reported as coincident.
pub const MIN_DISTANCE: Real = 1e-12;

/// |cos ψ| below which \[29\] in its original form is not evaluated (it divides by
/// cos ψ); the singularity-free form of MODEL §5 is used everywhere instead.
pub const SMALL_COS: Real = 1e-6;

/// Square root (IEEE correctly rounded).
#[inline]
pub fn sqrt(x: Real) -> Real {
    libm::sqrt(x)
}

/// Arc sine in radians.
#[inline]
pub fn asin(x: Real) -> Real {
    libm::asin(x)
}

/// Arc cosine in radians.
#[inline]
pub fn acos(x: Real) -> Real {
    libm::acos(x)
}

/// Four-quadrant arc tangent of `y / x` in radians.
#[inline]
pub fn atan2(y: Real, x: Real) -> Real {
    libm::atan2(y, x)
}

/// Sine.
#[inline]
pub fn sin(x: Real) -> Real {
    libm::sin(x)
}

/// Cosine.
#[inline]
pub fn cos(x: Real) -> Real {
    libm::cos(x)
}

/// Length of a vector, through [`sqrt`].
#[inline]
pub fn norm(v: DVec3) -> Real {
    sqrt(v.length_squared())
}

/// True when every component of `v` is finite.
#[inline]
#[allow(clippy::eq_op)] // x − x is the point: 0 when finite, NaN otherwise
pub fn is_finite(v: DVec3) -> bool {
    // Branch-free: `x - x` is 0 for finite x and NaN for ±∞ and NaN.
    let z = (v.x - v.x) + (v.y - v.y) + (v.z - v.z);
    z == 0.0
}

/// Angle between two non-zero vectors in [0, π], computed with `atan2` of the
/// cross and dot products (accurate near 0 and π, unlike `acos`).
#[inline]
pub fn angle_between(a: DVec3, b: DVec3) -> Real {
    atan2(norm(a.cross(b)), a.dot(b))
}

/// Rotate `v` about the unit axis `axis` by `angle` radians (Rodrigues).
#[inline]
pub fn rotate_about(v: DVec3, axis: DVec3, angle: Real) -> DVec3 {
    rotate_about_by(v, axis, sin(angle), cos(angle))
}

/// [`rotate_about`] by the angle whose sine and cosine are `s` and `c`
/// (the same bits when they are `sin(angle)` and `cos(angle)`).
#[inline]
pub fn rotate_about_by(v: DVec3, axis: DVec3, s: Real, c: Real) -> DVec3 {
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// World up (+z), MODEL §2.
pub const UP: DVec3 = DVec3::Z;
