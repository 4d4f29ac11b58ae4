//! The model's two angle functions on `L` arguments at once, **bit-identical**
//! to [`crate::math::atan2`] and [`crate::math::asin`] (the [`libm`] ports of
//! FreeBSD's `e_atan2.c`, `s_atan.c` and `e_asin.c`) on every input.
//!
//! The scalar functions choose a reduction interval with branches, which a
//! stream of unrelated relative states mispredicts about once per call. Here
//! every lane evaluates the same operations in the same order as the scalar
//! path would for its interval, and the interval's constants are *selected*
//! rather than branched to; the loop body has no branch, so the compiler can
//! use vector registers (wider still when the caller enables AVX2 or
//! AVX-512). IEEE arithmetic is deterministic, no operation is fused or
//! reassociated (Rust never contracts `a * b + c`), and square roots are
//! correctly rounded on both paths, so each lane equals the scalar result to
//! the bit. Lanes the scalar function treats as special — NaN, infinities,
//! zeros, |y/x| beyond 2^±64, tiny or out-of-domain arguments — are computed
//! by the scalar function itself afterwards.
//!
//! ```
//! use evade_core::lanes::{asin_lanes, atan2_lanes};
//! let y = [1.0, 0.0, -3.0, 2.5];
//! let x = [2.0, -1.0, 0.5, f64::INFINITY];
//! let a = atan2_lanes(&y, &x);
//! for i in 0..4 {
//!     assert_eq!(a[i].to_bits(), libm::atan2(y[i], x[i]).to_bits());
//! }
//! let s = asin_lanes(&[0.1, 0.7, -0.99, 1.0]);
//! assert_eq!(s[1].to_bits(), libm::asin(0.7).to_bits());
//! ```

use crate::kinematics::Relative;
use crate::math::{DVec3, Real, MIN_DISTANCE, MIN_RELATIVE_SPEED};
use crate::threat::{screen_relative, threat_state, InvalidInput, ThreatStatus};

// The constants are FreeBSD's decimal digits, which round to the bits its
// sources give in hexadecimal (and the scalar functions use).
const PI: Real = core::f64::consts::PI;
#[allow(clippy::excessive_precision)]
const PI_LO: Real = 1.2246467991473531772E-16;

/// atan(0.5), atan(1), atan(1.5), atan(∞): high and low parts (`s_atan.c`).
#[allow(clippy::excessive_precision)]
const ATAN_HI: [Real; 4] = [
    4.63647609000806093515e-01,
    core::f64::consts::FRAC_PI_4,
    9.82793723247329054082e-01,
    core::f64::consts::FRAC_PI_2,
];
#[allow(clippy::excessive_precision)]
const ATAN_LO: [Real; 4] = [
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
];
/// The odd polynomial of atan on [0, 7/16] (`s_atan.c`).
#[allow(clippy::excessive_precision)]
const AT: [Real; 11] = [
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
];

const PIO2_HI: Real = core::f64::consts::FRAC_PI_2;
#[allow(clippy::excessive_precision)]
const PIO2_LO: Real = 6.12323399573676603587e-17;
/// The rational approximation R(z) of asin (`e_asin.c`).
#[allow(clippy::excessive_precision)]
const P_S: [Real; 6] = [
    1.66666666666666657415e-01,
    -3.25565818622400915405e-01,
    2.01212532134862925881e-01,
    -4.00555345006794114027e-02,
    7.91534994289814532176e-04,
    3.47933107596021167570e-05,
];
#[allow(clippy::excessive_precision)]
const Q_S: [Real; 4] = [
    -2.40339491173441421878e+00,
    2.02094576023350569471e+00,
    -6.88283971605453293030e-01,
    7.70381505559019352791e-02,
];

/// The high 32 bits of |x| (the scalar code compares these).
#[inline(always)]
fn high_abs(x: Real) -> u32 {
    ((x.to_bits() >> 32) as u32) & 0x7fff_ffff
}

/// A correctly rounded square root that the compiler can vectorise (the
/// standard library's, with `std`; [`libm::sqrt`] otherwise). Both are IEEE
/// `sqrt`, so both give the scalar path's bits.
#[inline(always)]
pub(crate) fn sqrt(x: Real) -> Real {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// [`Relative::from_vectors`]'s lengths and speeds of one relative state,
/// its branches as selects (the same operations on the same operands).
#[derive(Clone, Copy)]
pub(crate) struct LaneRelative {
    pub distance: Real,
    pub speed: Real,
    pub radial_speed: Real,
    pub tangential_speed: Real,
    /// d < [`MIN_DISTANCE`]: the positions coincide.
    pub coincident: bool,
}

/// See [`LaneRelative`]: \[13\]–\[21\].
#[inline(always)]
pub(crate) fn relative_lane(r: DVec3, v: DVec3) -> LaneRelative {
    let distance = sqrt(r.length_squared());
    let speed = sqrt(v.length_squared());
    let coincident = distance < MIN_DISTANCE;
    let inv_d = 1.0 / distance;
    let radial_far = (r * inv_d).dot(v);
    let tangential_far = sqrt(r.cross(v).length_squared()) * inv_d;
    LaneRelative {
        distance,
        speed,
        radial_speed: if coincident { 0.0 } else { radial_far },
        tangential_speed: if coincident { speed } else { tangential_far },
        coincident,
    }
}

/// 2^-27 and 2^66, s_atan.c's bounds of its polynomial's use.
const TWO_POW_M27: Real = 7.450580596923828e-9;
const TWO_POW_66: Real = 7.378697629483821e19;

/// atan2(y_i, x_i) for each lane, equal to [`crate::math::atan2`] bit for bit.
#[inline(always)]
pub fn atan2_lanes<const L: usize>(y: &[Real; L], x: &[Real; L]) -> [Real; L] {
    let mut out = [0.0; L];
    let mut special = [false; L];
    for i in 0..L {
        let (yi, xi) = (y[i], x[i]);
        let (iy, ix) = (high_abs(yi), high_abs(xi));
        // e_atan2.c's special cases (NaN, zeros, infinities, x = 1, |y/x|
        // beyond 2^±64) and s_atan.c's (|y/x| < 2^-27 or ≥ 2^66), all
        // taken by the scalar function below.
        let t = (yi / xi).abs();
        special[i] = !(yi.is_finite() & xi.is_finite())
            | (yi == 0.0)
            | (xi == 0.0)
            | (xi == 1.0)
            | (ix.wrapping_add(64 << 20) < iy)
            | (iy.wrapping_add(64 << 20) < ix)
            | !(t >= TWO_POW_M27)
            | !(t < TWO_POW_66);
        // s_atan.c: the reduction interval of t = |y/x| and its argument.
        let (num, den, id) = if t < 0.4375 {
            (t, 1.0, 4)
        } else if t < 0.6875 {
            (2.0 * t - 1.0, 2.0 + t, 0)
        } else if t < 1.1875 {
            (t - 1.0, t + 1.0, 1)
        } else if t < 2.4375 {
            (t - 1.5, 1.0 + 1.5 * t, 2)
        } else {
            (-1.0, t, 3)
        };
        // t / 1.0 is t exactly: the first interval keeps its argument.
        let a = num / den;
        let z = a * a;
        let w = z * z;
        let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
        let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
        let k = if id == 4 { 0 } else { id };
        let reduced = ATAN_HI[k] - (a * (s1 + s2) - ATAN_LO[k] - a);
        let direct = a - a * (s1 + s2);
        let z = if id == 4 { direct } else { reduced };
        // e_atan2.c: the quadrant from the signs of y and x.
        let q = if yi.is_sign_negative() { -z } else { z };
        let q_left = if yi.is_sign_negative() {
            (z - PI_LO) - PI
        } else {
            PI - (z - PI_LO)
        };
        out[i] = if xi.is_sign_negative() { q_left } else { q };
    }
    for i in 0..L {
        if special[i] {
            out[i] = libm::atan2(y[i], x[i]);
        }
    }
    out
}

/// R(z) of `e_asin.c`.
#[inline(always)]
fn asin_r(z: Real) -> Real {
    let p = z * (P_S[0] + z * (P_S[1] + z * (P_S[2] + z * (P_S[3] + z * (P_S[4] + z * P_S[5])))));
    let q = 1.0 + z * (Q_S[0] + z * (Q_S[1] + z * (Q_S[2] + z * Q_S[3])));
    p / q
}

/// asin(x_i) for each lane, equal to [`crate::math::asin`] bit for bit.
#[inline(always)]
pub fn asin_lanes<const L: usize>(x: &[Real; L]) -> [Real; L] {
    let mut out = [0.0; L];
    let mut special = [false; L];
    for i in 0..L {
        let xi = x[i];
        let ix = high_abs(xi);
        // |x| ≥ 1, NaN, and |x| < 2^-26 (returned as is or as x + x·R(x²)
        // for subnormals): the scalar function.
        special[i] = !(0x3e50_0000..0x3ff0_0000).contains(&ix);
        let a = xi.abs();
        let small = ix < 0x3fe0_0000; // |x| < 0.5
        let z = if small { xi * xi } else { (1.0 - a) * 0.5 };
        let r = asin_r(z);
        let near = xi + xi * r;
        // 0.5 ≤ |x| < 1: from sqrt((1 − |x|)/2).
        let s = sqrt(z);
        let steep = PIO2_HI - (2. * (s + s * r) - PIO2_LO);
        let f = Real::from_bits(s.to_bits() & 0xffff_ffff_0000_0000);
        let c = (z - f * f) / (s + f);
        let mid = 0.5 * PIO2_HI - (2.0 * s * r - (PIO2_LO - 2.0 * c) - (0.5 * PIO2_HI - 2.0 * f));
        let far = if ix >= 0x3fef_3333 { steep } else { mid };
        let far = if xi.is_sign_negative() { -far } else { far };
        out[i] = if small { near } else { far };
    }
    for i in 0..L {
        if special[i] {
            out[i] = libm::asin(x[i]);
        }
    }
    out
}

/// The assessments of `L` relative states at once, one array per quantity:
/// lane i holds the numbers of
/// `screen_relative(Relative::from_vectors(r[i], v[i]), hit_radius[i],
/// protected_radius[i]).assessment()` ([`crate::threat::screen_relative`],
/// [`crate::threat::Screen::assessment`]) to the bit — the same operations on the same
/// operands, every branch of the scalar path a select.
#[derive(Clone, Copy, Debug)]
pub struct AssessmentLanes<const L: usize> {
    /// The threat status.
    pub status: [ThreatStatus; L],
    /// [`crate::threat::Screen::needs_action`].
    pub needs_action: [bool; L],
    /// d = |r|, units.
    pub distance: [Real; L],
    /// |v|, units/s.
    pub speed: [Real; L],
    /// v_r \[16\], units/s.
    pub radial_speed: [Real; L],
    /// v_t \[19\], units/s.
    pub tangential_speed: [Real; L],
    /// ETC \[13\], s.
    pub time_to_collide_s: [Real; L],
    /// y \[24\], units.
    pub miss_distance: [Real; L],
    /// ξ \[29\], rad/s.
    pub threat_state: [Real; L],
    /// ψ \[22\], rad.
    pub encounter_angle: [Real; L],
    /// ψ_miss \[23\], rad.
    pub miss_angle: [Real; L],
    /// ψ_miss − ψ, rad.
    pub to_evade_angle: [Real; L],
}

/// See [`AssessmentLanes`]. Lanes whose lengths overflow (the scalar path's
/// one refusal) are assessed by the scalar path itself.
///
/// ```
/// use evade_core::{lanes::assess_relative_lanes, screen_pair, DVec3};
/// let r = [DVec3::new(-5.0, -48.0, 0.0), DVec3::new(0.0, 40.0, 0.0)];
/// let v = [DVec3::new(0.0, 12.0, 0.0); 2];
/// let a = assess_relative_lanes(&r, &v, &[20.0; 2], &[25.0; 2]);
/// let s = screen_pair(r[0], v[0], 20.0, 5.0).assessment();
/// assert_eq!(a.threat_state[0], s.screen.threat_state);
/// assert_eq!(a.miss_angle[0], s.miss_angle);
/// assert!(a.needs_action[0] && !a.needs_action[1]);
/// ```
#[inline(always)]
pub fn assess_relative_lanes<const L: usize>(
    r: &[DVec3; L],
    v: &[DVec3; L],
    hit_radius: &[Real; L],
    protected_radius: &[Real; L],
) -> AssessmentLanes<L> {
    const STATUS: [ThreatStatus; 6] = [
        ThreatStatus::InvalidInput(InvalidInput::NonFiniteState),
        ThreatStatus::InsideProtectedSphere,
        ThreatStatus::NoRelativeMotion,
        ThreatStatus::Diverging,
        ThreatStatus::Clear,
        ThreatStatus::Threat,
    ];
    let mut code = [0u8; L];
    let mut out = AssessmentLanes {
        status: [STATUS[0]; L],
        needs_action: [false; L],
        distance: [0.0; L],
        speed: [0.0; L],
        radial_speed: [0.0; L],
        tangential_speed: [0.0; L],
        time_to_collide_s: [0.0; L],
        miss_distance: [0.0; L],
        threat_state: [0.0; L],
        encounter_angle: [0.0; L],
        miss_angle: [0.0; L],
        to_evade_angle: [0.0; L],
    };
    let mut atan_y = [1.0; L];
    let mut atan_x = [1.0; L];
    let mut asin_x = [0.5; L];
    let mut ordinary = [false; L];
    for i in 0..L {
        let rp = protected_radius[i];
        let LaneRelative {
            distance,
            speed,
            radial_speed: radial,
            tangential_speed: tangential,
            coincident,
        } = relative_lane(r[i], v[i]);
        // screen_relative, its tests in its order.
        ordinary[i] = distance.is_finite() & speed.is_finite();
        let closing = radial < 0.0;
        let gap = distance - rp;
        let etc_closing = if gap <= 0.0 { 0.0 } else { gap / (-radial) };
        let etc = if closing { etc_closing } else { Real::INFINITY };
        let moving = !(speed < MIN_RELATIVE_SPEED);
        let miss_moving = distance * tangential / speed;
        let miss = if moving { miss_moving } else { distance };
        let inside = distance <= rp;
        let clear = miss >= rp;
        let outside_code = if !moving {
            2
        } else if !closing {
            3
        } else if clear {
            4
        } else {
            5
        };
        let c = if inside { 1 } else { outside_code };
        let xi_threat = threat_state(speed, distance, miss, rp);
        let xi_inside = if closing { Real::INFINITY } else { 0.0 };
        let xi_outside = if c == 5 { xi_threat } else { 0.0 };
        code[i] = c;
        out.needs_action[i] = (c == 5) | (inside & closing);
        out.distance[i] = distance;
        out.speed[i] = speed;
        out.radial_speed[i] = radial;
        out.tangential_speed[i] = tangential;
        out.time_to_collide_s[i] = if c == 2 { Real::INFINITY } else { etc };
        out.miss_distance[i] = miss;
        out.threat_state[i] = if inside { xi_inside } else { xi_outside };
        // The angles' arguments (Screen::encounter_angle, miss_angle);
        // lanes with a fixed angle get ordinary arguments, replaced below.
        let fixed_psi = (speed < MIN_RELATIVE_SPEED) | coincident;
        atan_y[i] = if fixed_psi { 1.0 } else { tangential };
        atan_x[i] = if fixed_psi { 1.0 } else { -radial };
        asin_x[i] = if inside { 0.5 } else { rp / distance };
    }
    let psi = atan2_lanes(&atan_y, &atan_x);
    let psi_miss = asin_lanes(&asin_x);
    for i in 0..L {
        let fixed_psi = (out.speed[i] < MIN_RELATIVE_SPEED) | (out.distance[i] < MIN_DISTANCE);
        let e = if fixed_psi { 0.0 } else { psi[i] };
        let inside = code[i] == 1;
        let m = if inside {
            core::f64::consts::FRAC_PI_2
        } else {
            psi_miss[i]
        };
        out.encounter_angle[i] = e;
        out.miss_angle[i] = m;
        out.to_evade_angle[i] = m - e;
        out.status[i] = STATUS[code[i] as usize];
    }
    for i in 0..L {
        if !ordinary[i] {
            let a = screen_relative(
                Relative::from_vectors(r[i], v[i]),
                hit_radius[i],
                protected_radius[i],
            )
            .assessment();
            let s = &a.screen;
            out.status[i] = s.status;
            out.needs_action[i] = s.needs_action();
            out.distance[i] = s.relative.distance;
            out.speed[i] = s.relative.speed;
            out.radial_speed[i] = s.relative.radial_speed;
            out.tangential_speed[i] = s.relative.tangential_speed;
            out.time_to_collide_s[i] = s.time_to_collide_s;
            out.miss_distance[i] = s.miss_distance;
            out.threat_state[i] = s.threat_state;
            out.encounter_angle[i] = a.encounter_angle;
            out.miss_angle[i] = a.miss_angle;
            out.to_evade_angle[i] = a.to_evade_angle;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The same bits (NaN payloads included: special lanes are libm's own).
    fn same(a: Real, b: Real) -> bool {
        a.to_bits() == b.to_bits()
    }

    /// Values at and around every threshold the scalar code tests, both
    /// signs, and the special values.
    fn edges() -> std::vec::Vec<Real> {
        let mut v = std::vec![
            0.0,
            1.0,
            0.5,
            0.4375,
            0.6875,
            1.1875,
            2.4375,
            0.975,
            Real::from_bits(0x3fef_3333_0000_0000),
            7.450580596923828e-9,
            1.4901161193847656e-8,
            7.378697629483821e19,
            1.8446744073709552e19,
            5.421010862427522e-20,
            Real::MIN_POSITIVE,
            5e-324,
            Real::MAX,
            Real::INFINITY,
            Real::NAN,
            core::f64::consts::PI,
        ];
        let n = v.len();
        for k in 0..n {
            let b = v[k].to_bits();
            for d in [1u64, 2, 1 << 20, 1 << 32] {
                v.push(Real::from_bits(b.wrapping_add(d)));
                v.push(Real::from_bits(b.wrapping_sub(d)));
            }
        }
        let n = v.len();
        for k in 0..n {
            v.push(-v[k]);
        }
        v
    }

    #[test]
    fn atan2_lanes_equal_libm_at_every_threshold_and_special_value() {
        let e = edges();
        for &y in &e {
            for x4 in e.chunks(4) {
                let mut x = [1.0; 4];
                x[..x4.len()].copy_from_slice(x4);
                let got = atan2_lanes(&[y; 4], &x);
                for i in 0..4 {
                    let want = libm::atan2(y, x[i]);
                    assert!(
                        same(got[i], want),
                        "atan2({y:e}, {:e}): {} vs {want}",
                        x[i],
                        got[i]
                    );
                }
            }
        }
    }

    #[test]
    fn asin_lanes_equal_libm_at_every_threshold_and_special_value() {
        for x4 in edges().chunks(4) {
            let mut x = [0.25; 4];
            x[..x4.len()].copy_from_slice(x4);
            let got = asin_lanes(&x);
            for i in 0..4 {
                let want = libm::asin(x[i]);
                assert!(same(got[i], want), "asin({:e}): {} vs {want}", x[i], got[i]);
            }
        }
    }

    #[test]
    fn asin_lanes_equal_libm_on_a_dense_sweep_of_the_domain() {
        // 2^20 + 1 points of [-1, 1]: every interval of e_asin.c many times.
        let n = 1 << 20;
        let mut x = [0.0; 8];
        for k in (0..=n).step_by(8) {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = -1.0 + 2.0 * ((k + i) as Real) / n as Real;
            }
            let got = asin_lanes(&x);
            for i in 0..8 {
                assert!(same(got[i], libm::asin(x[i])), "asin({:e})", x[i]);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn assessment_lanes_equal_the_scalar_assessment(
            r in proptest::array::uniform4(proptest::array::uniform3(-200.0..200.0f64)),
            v in proptest::array::uniform4(proptest::array::uniform3(-30.0..30.0f64)),
            special in proptest::array::uniform4(0u8..9),
            rp in 20.0..60.0f64,
        ) {
            let mut rs = [DVec3::ZERO; 4];
            let mut vs = [DVec3::ZERO; 4];
            for i in 0..4 {
                let (mut r, mut v) = (DVec3::from_array(r[i]), DVec3::from_array(v[i]));
                match special[i] {
                    0 => r *= 0.01,                  // inside R
                    1 => v = DVec3::ZERO,            // no relative motion
                    2 => r = DVec3::ZERO,            // coincident
                    3 => r.x = 1e300,                // d overflows: refused
                    4 => v = -0.1 * r,               // exactly head-on
                    5 => v *= 1e-13,                 // below the motion floor
                    6 => r = r.normalize() * rp,     // on the sphere
                    _ => {}
                }
                rs[i] = r;
                vs[i] = v;
            }
            let got = assess_relative_lanes(&rs, &vs, &[20.0; 4], &[rp; 4]);
            for i in 0..4 {
                let a = screen_relative(Relative::from_vectors(rs[i], vs[i]), 20.0, rp).assessment();
                let s = &a.screen;
                prop_assert_eq!(got.status[i], s.status, "lane {}", i);
                prop_assert_eq!(got.needs_action[i], s.needs_action(), "lane {}", i);
                let pairs = [
                    (got.distance[i], s.relative.distance),
                    (got.speed[i], s.relative.speed),
                    (got.radial_speed[i], s.relative.radial_speed),
                    (got.tangential_speed[i], s.relative.tangential_speed),
                    (got.time_to_collide_s[i], s.time_to_collide_s),
                    (got.miss_distance[i], s.miss_distance),
                    (got.threat_state[i], s.threat_state),
                    (got.encounter_angle[i], a.encounter_angle),
                    (got.miss_angle[i], a.miss_angle),
                    (got.to_evade_angle[i], a.to_evade_angle),
                ];
                for (k, (g, w)) in pairs.into_iter().enumerate() {
                    prop_assert!(same(g, w), "lane {} field {}: {} vs {}", i, k, g, w);
                }
            }
        }

        #[test]
        fn atan2_lanes_equal_libm_on_any_bits(y in proptest::array::uniform8(any::<u64>()),
                                               x in proptest::array::uniform8(any::<u64>())) {
            let (y, x) = (y.map(Real::from_bits), x.map(Real::from_bits));
            let got = atan2_lanes(&y, &x);
            for i in 0..8 {
                prop_assert!(same(got[i], libm::atan2(y[i], x[i])), "atan2({:e}, {:e})", y[i], x[i]);
            }
        }

        #[test]
        fn atan2_lanes_equal_libm_at_the_models_scale(
            y in proptest::array::uniform8(-1e3..1e3f64),
            x in proptest::array::uniform8(-1e3..1e3f64),
        ) {
            let got = atan2_lanes(&y, &x);
            for i in 0..8 {
                prop_assert!(same(got[i], libm::atan2(y[i], x[i])), "atan2({:e}, {:e})", y[i], x[i]);
            }
        }

        #[test]
        fn asin_lanes_equal_libm_on_any_bits(x in proptest::array::uniform8(any::<u64>())) {
            let x = x.map(Real::from_bits);
            let got = asin_lanes(&x);
            for i in 0..8 {
                prop_assert!(same(got[i], libm::asin(x[i])), "asin({:e})", x[i]);
            }
        }

        #[test]
        fn asin_lanes_equal_libm_in_the_domain(x in proptest::array::uniform8(-1.0..1.0f64)) {
            let got = asin_lanes(&x);
            for i in 0..8 {
                prop_assert!(same(got[i], libm::asin(x[i])), "asin({:e})", x[i]);
            }
        }
    }
}
