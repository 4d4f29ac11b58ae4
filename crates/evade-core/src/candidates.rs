//! The candidate planes of the robust law's limit-aware comparison
//! (MODEL §9, [`crate::PlaneChoice::LimitAware`]), evaluated [`LANES`] at
//! a time, **bit-identical** to evaluating them one by one.
//!
//! Every plane contains v and is the reference plane turned about v; for
//! each, the acceleration its command asks for is actuated \[30\]\[34\]\[35\],
//! cut to what the vehicle delivers at its envelope, and judged by the miss
//! it reaches by closest approach and the time the vehicle needs at full
//! authority in that plane to open the miss to the aim. Those steps are a
//! chain of roots and divisions with a few branches on the geometry; here
//! every lane runs the same operations in the same order as the one-plane
//! evaluation would, the branches become selections (both sides are
//! computed, the one the plane's own test picks is kept), and the loops
//! have no branch on a lane, so the compiler can put the lanes in vector
//! registers. IEEE arithmetic is deterministic and Rust never fuses or
//! reassociates, so each lane is the one-plane evaluation to the bit (a
//! proptest in [`crate::robust`] checks it against [`evaluate_plane`] on
//! random geometries, limits and actuations).

// The lane loops index several per-lane arrays at once.
#![allow(clippy::needless_range_loop)]

use crate::lanes::sqrt;
use crate::law::{actuate_given, Actuation, Velocities};
use crate::math::{norm, rotate_about_by, DVec3, Real};
use crate::plane::{EvasionPlane, PlaneKind};
use crate::robust::Capability;

/// Planes evaluated at once.
pub(crate) const LANES: usize = 6;

/// What the comparison needs of every plane, the same for all of them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shared {
    /// The reference plane's axis (the one the others rotate from).
    pub reference: DVec3,
    /// The unit relative velocity v̂, the axis of the rotations.
    pub w: DVec3,
    /// The own and relative velocities with their norms.
    pub velocities: Velocities,
    /// The commanded turn rate, rad/s.
    pub rate: Real,
    /// How the rate becomes an acceleration.
    pub actuation: Actuation,
    /// What the vehicle can deliver.
    pub capability: Capability,
    /// The miss vector at closest approach on the straight line.
    pub y: DVec3,
    /// Time left to act, s.
    pub t_go: Real,
    /// The radius the miss is to be opened to, m.
    pub aim: Real,
    /// Right of the own heading (level), and its norm.
    pub right: DVec3,
    /// |right|, never 0.
    pub right_len: Real,
}

/// One plane containing v as the robust law compares it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidate {
    /// Its axis n (unit, world frame).
    pub axis: DVec3,
    /// The own acceleration the command asks for in it, as delivered.
    pub acceleration: DVec3,
    /// Miss reached at closest approach with that command, m.
    pub reached: Real,
    /// Time needed to open the miss to the aim at full authority, s.
    pub time_needed: Real,
    /// `reached` with the right-of-heading tie-break.
    pub score: Real,
}

/// Three components per lane.
type V<const L: usize> = [[Real; L]; 3];

#[inline(always)]
fn dot<const L: usize>(a: &V<L>, b: &V<L>, l: usize) -> Real {
    (a[0][l] * b[0][l]) + (a[1][l] * b[1][l]) + (a[2][l] * b[2][l])
}

/// The plane whose axis is the reference turned about v̂ by the angle of
/// sine `s` and cosine `c` (`None`: the reference itself), evaluated alone,
/// with branches (one plane follows one path): the evaluation every lane
/// of [`evaluate_lanes`] equals.
#[inline(always)]
pub(crate) fn evaluate_plane(shared: &Shared, turn: Option<(Real, Real)>) -> Candidate {
    let Shared {
        reference,
        w,
        velocities,
        rate,
        actuation,
        capability,
        y,
        t_go,
        aim,
        right,
        right_len,
    } = *shared;
    let own_velocity = velocities.own;
    let axis = match turn {
        None => reference,
        Some((s, c)) => rotate_about_by(reference, w, s, c),
    };
    // The kind does not enter the actuation.
    let plane = EvasionPlane {
        axis,
        kind: PlaneKind::Spanned,
    };
    // The acceleration the vehicle delivers of this plane's command.
    let (acc, _) = actuate_given(&velocities, &plane, rate, actuation);
    let acc =
        capability.deliverable_at(own_velocity, velocities.own_speed, velocities.own_unit, acc);
    let a_norm = norm(acc);
    let dir = acc / a_norm;
    let across = dir - w * dir.dot(w);
    let across_len = norm(across);
    if !(a_norm > 0.0) || !(across_len > 0.0) {
        // Nothing delivered, or nothing across v: opens nothing.
        return Candidate {
            axis,
            acceleration: acc,
            reached: 0.0,
            time_needed: Real::INFINITY,
            score: Real::NEG_INFINITY,
        };
    }
    let s = across / across_len;
    let preserves_speed = !matches!(actuation, Actuation::Relative);
    let room = capability.velocity_room(own_velocity, dir, preserves_speed) * across_len;
    let along = capability.acceleration_along_at(own_velocity, velocities.own_speed, dir);
    let a_max = along * across_len;
    let a_cmd = a_norm.min(along) * across_len;
    // Miss reached with the command as it is, and time needed at the
    // vehicle's full authority in this plane.
    let reached = norm(y + s * displacement(a_cmd, room, t_go));
    let need = time_for(a_max, room, needed_shift(y, s, aim));
    let tie = 1e-9 * aim * dir.dot(right) / right_len;
    Candidate {
        axis,
        acceleration: acc,
        reached,
        time_needed: need,
        score: reached + tie,
    }
}

/// An upper bound on the score of every plane containing v (each plane's
/// [`Candidate::score`], from [`evaluate_plane`] or [`evaluate_lanes`]).
/// A plane reaches |y + s·D| ≤ |y| + D; its displacement D is at most
/// ½·a·t_go² (the envelope's room only lowers it); its acceleration a is
/// at most what it delivers across v, at most the vehicle's largest
/// (`acceleration_along` never exceeds it, and delivery only removes
/// components), and at most the command's own: rate·|v| for the relative
/// actuation \[34\], rate·|v_A| for the gyroscopic one (the axis is a
/// unit vector, so |ω × v| ≤ rate·|v| in every plane). The tie-break adds
/// at most 1e-9 of the aim. The relative 1e-9 on top covers the rounding
/// of every plane's own arithmetic many times over. NaN (no bound) where
/// an input is not finite, so that no comparison with it holds. `y_len`
/// is |y|, as the caller has it.
pub(crate) fn score_bound(shared: &Shared, y_len: Real) -> Real {
    let Shared {
        velocities,
        rate,
        actuation,
        capability,
        t_go,
        aim,
        ..
    } = *shared;
    let rate = rate.abs();
    let commanded = match actuation {
        Actuation::Relative => rate * velocities.rel_speed,
        Actuation::Gyroscopic => rate * velocities.own_speed,
        Actuation::SpeedPreserving { .. } => Real::INFINITY,
    };
    // `min` would pass over a NaN limit: keep it, so the bound is no bound.
    let limit = capability.max_acceleration;
    let a = if limit.is_nan() {
        limit
    } else {
        commanded.min(limit)
    };
    let reach = y_len + 0.5 * a * t_go * t_go;
    if !reach.is_finite() {
        return Real::NAN;
    }
    reach * (1.0 + 1e-9) + 2e-9 * aim
}

/// A lower bound on the time needed of every plane containing v (each
/// plane's [`Candidate::time_needed`]): a plane must displace the closest
/// point by at least aim − |y| (|y + s·D| ≤ |y| + D), with at most the
/// vehicle's largest acceleration across v, and the time for it is at
/// least that of unbounded room, √(2·(aim − |y|)/a_max) (past the room, the
/// time need/room + room/(2a) is at least it, by the AM–GM inequality).
/// Less a relative 1e-9 for the rounding of the planes' arithmetic; NaN
/// where an input is not finite. `y_len` is |y|, as the caller has it.
pub(crate) fn time_bound(shared: &Shared, y_len: Real) -> Real {
    let need = (shared.aim - y_len).max(0.0);
    let t = sqrt(2.0 * need / shared.capability.max_acceleration);
    if !t.is_finite() || need.is_nan() {
        return Real::NAN;
    }
    t * (1.0 - 1e-9)
}

/// The planes of `L` lanes: lane l's axis is the reference turned about v̂
/// by the angle of sine `s[l]` and cosine `c[l]` (by the rotation formula
/// of [`crate::math::rotate_about_by`]), or the reference itself where
/// `is_reference[l]`.
#[inline(always)]
pub(crate) fn evaluate_lanes<const L: usize>(
    shared: &Shared,
    s: &[Real; L],
    c: &[Real; L],
    is_reference: &[bool; L],
) -> [Candidate; L] {
    let Shared {
        reference,
        w,
        velocities,
        rate,
        actuation,
        capability: cap,
        y,
        t_go,
        aim,
        right,
        right_len,
    } = *shared;
    let own = velocities.own;
    let speed = velocities.own_speed;
    let u = velocities.own_unit;
    let v = velocities.relative;
    // rotate_about_by(reference, w, s, c):
    // reference·c + (w × reference)·s + w·((w · reference)·(1 − c)).
    let wxr = w.cross(reference);
    let wdr = w.dot(reference);
    let r = reference.to_array();
    let wx = wxr.to_array();
    let wa = w.to_array();
    let mut axis: V<L> = [[0.0; L]; 3];
    for l in 0..L {
        let k = wdr * (1.0 - c[l]);
        for i in 0..3 {
            let rotated = (r[i] * c[l] + wx[i] * s[l]) + wa[i] * k;
            axis[i][l] = if is_reference[l] { r[i] } else { rotated };
        }
    }
    // The acceleration of the plane's command (law::actuate_given).
    let mut acc: V<L> = [[0.0; L]; 3];
    match actuation {
        Actuation::Relative | Actuation::Gyroscopic => {
            let b = if matches!(actuation, Actuation::Relative) {
                v
            } else {
                own
            };
            for l in 0..L {
                // (n·u) × b.
                let o = [axis[0][l] * rate, axis[1][l] * rate, axis[2][l] * rate];
                acc[0][l] = o[1] * b.z - b.y * o[2];
                acc[1][l] = o[2] * b.x - b.z * o[0];
                acc[2][l] = o[0] * b.y - b.x * o[1];
            }
        }
        Actuation::SpeedPreserving { min_efficiency } => {
            let rel_speed = velocities.rel_speed;
            if speed > 0.0 && rel_speed > 0.0 {
                let rate_rel = rate * rel_speed;
                for l in 0..L {
                    // t̂ = n × v / |v|, its part across the own velocity.
                    let t = [
                        (axis[1][l] * v.z - v.y * axis[2][l]) / rel_speed,
                        (axis[2][l] * v.x - v.z * axis[0][l]) / rel_speed,
                        (axis[0][l] * v.y - v.x * axis[1][l]) / rel_speed,
                    ];
                    let along = (t[0] * u.x) + (t[1] * u.y) + (t[2] * u.z);
                    let p = [t[0] - u.x * along, t[1] - u.y * along, t[2] - u.z * along];
                    let efficiency = (p[0] * p[0]) + (p[1] * p[1]) + (p[2] * p[2]);
                    let limited = efficiency < min_efficiency;
                    let e = if limited { min_efficiency } else { efficiency };
                    let lambda = rate_rel / e;
                    let scale = if limited {
                        efficiency / min_efficiency
                    } else {
                        1.0
                    };
                    let f = lambda * scale;
                    for i in 0..3 {
                        acc[i][l] = p[i] * f;
                    }
                }
            }
            // A vehicle at rest cannot turn its velocity: zero.
        }
    }
    // What the vehicle delivers (Capability::deliverable_at).
    let ua = u.to_array();
    for l in 0..L {
        let az = acc[2][l];
        let cut = (az > 0.0 && own.z >= cap.max_climb_rate)
            || (az < 0.0 && -own.z >= cap.max_descent_rate);
        acc[2][l] = if cut { 0.0 } else { az };
        if speed > 0.0 {
            let along = (acc[0][l] * ua[0]) + (acc[1][l] * ua[1]) + (acc[2][l] * ua[2]);
            let remove = (along > 0.0 && speed >= cap.max_speed)
                || (along < 0.0 && cap.min_speed > 0.0 && speed <= cap.min_speed);
            for i in 0..3 {
                let kept = acc[i][l] - ua[i] * along;
                acc[i][l] = if remove { kept } else { acc[i][l] };
            }
        }
    }
    // Its direction, the part across v and the unit vector of that part.
    let mut a_norm = [0.0; L];
    let mut dir: V<L> = [[0.0; L]; 3];
    let mut across_len = [0.0; L];
    let mut sv: V<L> = [[0.0; L]; 3];
    for l in 0..L {
        a_norm[l] = sqrt(dot(&acc, &acc, l));
        for i in 0..3 {
            dir[i][l] = acc[i][l] / a_norm[l];
        }
        let dw = (dir[0][l] * wa[0]) + (dir[1][l] * wa[1]) + (dir[2][l] * wa[2]);
        let across = [
            dir[0][l] - wa[0] * dw,
            dir[1][l] - wa[1] * dw,
            dir[2][l] - wa[2] * dw,
        ];
        across_len[l] =
            sqrt((across[0] * across[0]) + (across[1] * across[1]) + (across[2] * across[2]));
        for i in 0..3 {
            sv[i][l] = across[i] / across_len[l];
        }
    }
    // The room the envelope leaves along the direction
    // (Capability::velocity_room) and the acceleration along it
    // (Capability::acceleration_along_at).
    let preserves_speed = !matches!(actuation, Actuation::Relative);
    let v2 = own.length_squared();
    let turn_limited = speed > 0.0 && cap.max_turn_rate < Real::INFINITY;
    let speed2 = speed * speed;
    let mut room = [0.0; L];
    let mut along = [0.0; L];
    for l in 0..L {
        let dz = dir[2][l];
        let climb = ((cap.max_climb_rate - own.z) / dz).max(0.0);
        let descent = ((-cap.max_descent_rate - own.z) / dz).max(0.0);
        let mut rm = Real::INFINITY;
        rm = if dz > 0.0 {
            rm.min(climb)
        } else if dz < 0.0 {
            rm.min(descent)
        } else {
            rm
        };
        if !preserves_speed {
            let b = (own.x * dir[0][l]) + (own.y * dir[1][l]) + (own.z * dir[2][l]);
            if cap.max_speed < Real::INFINITY {
                let disc = b * b - v2 + cap.max_speed * cap.max_speed;
                let root = -b + sqrt(disc);
                let sm = if disc > 0.0 { root } else { 0.0 };
                rm = rm.min(sm.max(0.0));
            }
            if cap.min_speed > 0.0 {
                let disc = b * b - v2 + cap.min_speed * cap.min_speed;
                let sm = -b - sqrt(disc);
                rm = if disc > 0.0 && sm >= 0.0 {
                    rm.min(sm)
                } else {
                    rm
                };
            }
        }
        room[l] = rm * across_len[l];
        let mut a = cap.max_acceleration;
        if turn_limited {
            let dv = (dir[0][l] * own.x) + (dir[1][l] * own.y) + (dir[2][l] * own.z);
            let f = dv / speed2;
            let q = [
                dir[0][l] - own.x * f,
                dir[1][l] - own.y * f,
                dir[2][l] - own.z * f,
            ];
            let across = sqrt((q[0] * q[0]) + (q[1] * q[1]) + (q[2] * q[2]));
            let limit = cap.max_turn_rate * speed / across;
            a = if across > 0.0 { a.min(limit) } else { a };
        }
        along[l] = a;
    }
    // The miss reached with the command as it is, the time needed at full
    // authority, the tie-break.
    let ya = y.to_array();
    let yy = y.length_squared() - aim * aim;
    let mut out = [Candidate {
        axis: DVec3::ZERO,
        acceleration: DVec3::ZERO,
        reached: 0.0,
        time_needed: 0.0,
        score: 0.0,
    }; L];
    for l in 0..L {
        let a_max = along[l] * across_len[l];
        let a_cmd = a_norm[l].min(along[l]) * across_len[l];
        let rm = room[l];
        // displacement(a_cmd, room, t_go)
        let shift = if !(a_cmd > 0.0) || !(t_go > 0.0) {
            0.0
        } else if a_cmd * t_go <= rm {
            0.5 * a_cmd * t_go * t_go
        } else {
            rm * (t_go - rm / (2.0 * a_cmd))
        };
        let m = [
            ya[0] + sv[0][l] * shift,
            ya[1] + sv[1][l] * shift,
            ya[2] + sv[2][l] * shift,
        ];
        let reached = sqrt((m[0] * m[0]) + (m[1] * m[1]) + (m[2] * m[2]));
        // needed_shift(y, s, aim)
        let b = (ya[0] * sv[0][l]) + (ya[1] * sv[1][l]) + (ya[2] * sv[2][l]);
        let need = if yy >= 0.0 {
            0.0
        } else {
            -b + sqrt(b * b - yy)
        };
        // time_for(a_max, room, need)
        let slow = need / rm + rm / (2.0 * a_max);
        let fast = sqrt(2.0 * need / a_max);
        let time_needed = if !(need > 0.0) {
            0.0
        } else if !(a_max > 0.0) || !(rm > 0.0) {
            Real::INFINITY
        } else if need <= rm * rm / (2.0 * a_max) {
            fast
        } else {
            slow
        };
        let dr = (dir[0][l] * right.x) + (dir[1][l] * right.y) + (dir[2][l] * right.z);
        let tie = 1e-9 * aim * dr / right_len;
        let opens = a_norm[l] > 0.0 && across_len[l] > 0.0;
        out[l] = Candidate {
            axis: DVec3::new(axis[0][l], axis[1][l], axis[2][l]),
            acceleration: DVec3::new(acc[0][l], acc[1][l], acc[2][l]),
            // Nothing delivered, or nothing across v: opens nothing.
            reached: if opens { reached } else { 0.0 },
            time_needed: if opens { time_needed } else { Real::INFINITY },
            score: if opens {
                reached + tie
            } else {
                Real::NEG_INFINITY
            },
        };
    }
    out
}

/// Displacement of the closest-approach point after accelerating at `a`
/// along a direction for `t` seconds, when the velocity can change by at
/// most `room` along it: ½·a·t², or room·(t − room/(2a)) once it saturates.
pub(crate) fn displacement(a: Real, room: Real, t: Real) -> Real {
    if !(a > 0.0) || !(t > 0.0) {
        return 0.0;
    }
    if a * t <= room {
        0.5 * a * t * t
    } else {
        room * (t - room / (2.0 * a))
    }
}

/// Time needed to displace the closest-approach point by `need` (the
/// inverse of [`displacement`]); +∞ when the room cannot give it.
pub(crate) fn time_for(a: Real, room: Real, need: Real) -> Real {
    if !(need > 0.0) {
        return 0.0;
    }
    if !(a > 0.0) || !(room > 0.0) {
        return Real::INFINITY;
    }
    if need <= room * room / (2.0 * a) {
        sqrt(2.0 * need / a)
    } else {
        need / room + room / (2.0 * a)
    }
}

/// Displacement along unit `s` (across v) that takes the miss vector `y`
/// to length `aim`: the positive root of |y + s·D| = aim; 0 if already there.
pub(crate) fn needed_shift(y: DVec3, s: DVec3, aim: Real) -> Real {
    let b = y.dot(s);
    let c = y.length_squared() - aim * aim;
    if c >= 0.0 {
        return 0.0;
    }
    -b + sqrt(b * b - c)
}
