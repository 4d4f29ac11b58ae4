//! Recorded velocities against recorded positions.
//!
//! A recording's velocity columns need not agree with its positions: MIT
//! Lincoln Laboratory's encounter tables quantise the track to 0.01 rad and
//! update it once a second while the positions turn smoothly (up to 3.8° off);
//! DAIDALUS's MultiAircraft.daa gives ground speeds a few per cent below the
//! speed its positions move at. A replay that takes such velocities as the
//! reference chases the quantisation. This module measures the disagreement
//! ([`Track::velocity_disagreement`]) and derives velocities from the
//! positions ([`Track::position_velocities`],
//! [`Track::with_position_consistent_velocities`]) by a local least-squares
//! fit. All functions are pure: the track is not changed.

use evade_core::math::angle_between;
use evade_core::DVec3;

use crate::model::{Encounter, Track};

/// Horizontal speed below which headings are not compared, m/s (a heading
/// means nothing for an aircraft at rest).
pub const MIN_COMPARED_SPEED_MPS: f64 = 1.0;

/// How velocities are derived from positions: at a time t, a quadratic
/// p(τ) = a + b·τ + c·τ², τ = t' − t, is fitted by weighted least squares to
/// the positions within `half_window_s` of t (see
/// [`Track::fitted_kinematics`]), and the velocity is b = dp/dt at t. With
/// no window (0), or fewer than three states in it, the nearest three states
/// are used: a quadratic through three points is the three-point derivative
/// (the central difference on a uniform grid). A window of about the
/// recording's update period smooths quantisation: MIT LL's positions are
/// straight for a second and then turn by the whole second's heading change.
/// With two states the velocity is their difference quotient; with one, the
/// recorded velocity is kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityFit {
    /// Half-width of the fitting window, s. 0 uses the neighbours only.
    pub half_window_s: f64,
}

impl Default for VelocityFit {
    /// A window of ±2 s: 41 states of an MIT LL table (0.1 s), 3 weighted
    /// ones of a DAIDALUS file (1 s). On the repository's MIT LL tables the
    /// fitted path stays within 0.6 m of the recorded positions, and its
    /// acceleration is continuous and at most 0.7 g where the recorded
    /// velocities' interpolant jumps by up to 28 g at one-second boundaries.
    fn default() -> Self {
        Self { half_window_s: 2.0 }
    }
}

/// How far a track's recorded velocities are from the velocities its
/// positions imply (its three-point derivatives), over every state where
/// both horizontal speeds are at least [`MIN_COMPARED_SPEED_MPS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityDisagreement {
    /// States compared.
    pub samples: usize,
    /// Largest angle between the recorded and the position-derived
    /// horizontal velocity, degrees.
    pub max_heading_deg: f64,
    /// Time of that largest heading disagreement, s.
    pub max_heading_time_s: f64,
    /// Largest relative disagreement of the horizontal speeds,
    /// (|v_rec| − |v_pos|)/|v_pos|, signed (positive: the recording is
    /// faster than its positions).
    pub max_speed_fraction: f64,
    /// Time of that largest speed disagreement, s.
    pub max_speed_time_s: f64,
    /// Mean of |v_rec|/|v_pos| over the samples (1 when they agree; a
    /// systematic bias shows here).
    pub mean_speed_ratio: f64,
    /// Largest |vertical speed disagreement|, m/s.
    pub max_vertical_mps: f64,
}

impl Track {
    /// Velocities consistent with the positions, one per state (in state
    /// order), by `fit` (see [`VelocityFit`]), in the world frame of
    /// [`crate::State::position_m`], m/s. States must be sorted by time (the
    /// reader sorts them).
    pub fn position_velocities(&self, fit: &VelocityFit) -> Vec<DVec3> {
        self.states
            .iter()
            .map(|s| {
                self.fitted_kinematics(s.time_s, fit)
                    .map_or(s.velocity_mps, |(_, v, _)| v)
            })
            .collect()
    }

    /// Position, velocity and acceleration at time `t` of the local
    /// least-squares quadratic of `fit` (see [`VelocityFit`]) centred on `t`:
    /// a smooth reference that follows the recorded positions (and not the
    /// recorded velocities), for a closed loop's reference and recovery.
    /// Within the window the states are weighted by the tricube weight
    /// (1 − |Δt/h|³)³, so the reference changes continuously as states enter
    /// and leave it; where fewer than three states have weight, the nearest
    /// three (or two) are used unweighted. `None` outside the recorded span
    /// or for a track of fewer than two states. States must be sorted by time
    /// (the reader sorts them).
    pub fn fitted_kinematics(&self, t: f64, fit: &VelocityFit) -> Option<(DVec3, DVec3, DVec3)> {
        let s = &self.states;
        let (first, last) = (s.first()?, s.last()?);
        if s.len() < 2 || !(t >= first.time_s && t <= last.time_s) {
            return None;
        }
        let h = if fit.half_window_s.is_finite() {
            fit.half_window_s.max(0.0)
        } else {
            0.0
        };
        // States strictly inside the window (positive weight).
        let lo = s.partition_point(|x| x.time_s <= t - h);
        let hi = s.partition_point(|x| x.time_s < t + h);
        let weighted: Vec<(f64, DVec3, f64)> = if h > 0.0 && hi >= lo + 3 {
            s[lo..hi]
                .iter()
                .map(|x| {
                    let u = ((x.time_s - t) / h).abs();
                    let w = 1.0 - u * u * u;
                    (x.time_s - t, x.position_m, w * w * w)
                })
                .collect()
        } else {
            // The nearest states: the one at or before t, its neighbours, at
            // least three where the track has them.
            let k = s.partition_point(|x| x.time_s <= t).saturating_sub(1);
            let mut a = k.saturating_sub(1);
            let mut b = (k + 2).min(s.len());
            while b - a < 3 && (a > 0 || b < s.len()) {
                if b < s.len() {
                    b += 1;
                } else {
                    a -= 1;
                }
            }
            s[a..b]
                .iter()
                .map(|x| (x.time_s - t, x.position_m, 1.0))
                .collect()
        };
        let [c0, c1, c2] = local_fit(&weighted)?;
        Some((c0, c1, c2 * 2.0))
    }

    /// A copy of the track whose world-frame velocities
    /// ([`crate::State::velocity_mps`]) are [`Track::position_velocities`]:
    /// the reference a closed loop can track without chasing the recording's
    /// quantisation. Positions, times, geodetic states and extras are kept
    /// (the per-step DAIDALUS projection of a geodetic file still uses the
    /// velocities the file gave).
    pub fn with_position_consistent_velocities(&self, fit: &VelocityFit) -> Track {
        let v = self.position_velocities(fit);
        let mut t = self.clone();
        for (s, v) in t.states.iter_mut().zip(v) {
            s.velocity_mps = v;
        }
        t
    }

    /// How far the recorded velocities are from the positions' own
    /// (three-point) derivatives; `None` when fewer than two states, or no
    /// state moving at [`MIN_COMPARED_SPEED_MPS`], can be compared.
    pub fn velocity_disagreement(&self) -> Option<VelocityDisagreement> {
        let derived = self.position_velocities(&VelocityFit { half_window_s: 0.0 });
        if self.states.len() < 2 {
            return None;
        }
        let mut d = VelocityDisagreement {
            samples: 0,
            max_heading_deg: 0.0,
            max_heading_time_s: 0.0,
            max_speed_fraction: 0.0,
            max_speed_time_s: 0.0,
            mean_speed_ratio: 0.0,
            max_vertical_mps: 0.0,
        };
        let mut ratio_sum = 0.0;
        for (s, p) in self.states.iter().zip(&derived) {
            let r = s.velocity_mps;
            let (rh, ph) = (DVec3::new(r.x, r.y, 0.0), DVec3::new(p.x, p.y, 0.0));
            let (rs, ps) = (rh.length(), ph.length());
            if !(rs >= MIN_COMPARED_SPEED_MPS && ps >= MIN_COMPARED_SPEED_MPS) {
                continue;
            }
            d.samples += 1;
            let heading = angle_between(rh, ph).to_degrees();
            if heading > d.max_heading_deg {
                d.max_heading_deg = heading;
                d.max_heading_time_s = s.time_s;
            }
            let fraction = (rs - ps) / ps;
            if fraction.abs() > d.max_speed_fraction.abs() {
                d.max_speed_fraction = fraction;
                d.max_speed_time_s = s.time_s;
            }
            ratio_sum += rs / ps;
            d.max_vertical_mps = d.max_vertical_mps.max((r.z - p.z).abs());
        }
        if d.samples == 0 {
            return None;
        }
        d.mean_speed_ratio = ratio_sum / d.samples as f64;
        Some(d)
    }
}

impl Encounter {
    /// A copy of the encounter with every track's velocities replaced by
    /// velocities consistent with its positions
    /// ([`Track::with_position_consistent_velocities`]).
    pub fn with_position_consistent_velocities(&self, fit: &VelocityFit) -> Encounter {
        let mut e = self.clone();
        for t in &mut e.aircraft {
            *t = t.with_position_consistent_velocities(fit);
        }
        e
    }
}

/// The coefficients (a, b, c) of the weighted least-squares p ≈ a + bτ + cτ²
/// through `(τ, p, weight)` (with two points, the line through them, c = 0);
/// `None` when the points do not determine them.
fn local_fit(points: &[(f64, DVec3, f64)]) -> Option<[DVec3; 3]> {
    let scale = points.iter().map(|(t, _, _)| t.abs()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    if points.len() == 2 {
        let ((t0, p0, _), (t1, p1, _)) = (points[0], points[1]);
        let b = (p1 - p0) / (t1 - t0);
        let a = p0 - b * t0;
        return (a.is_finite() && b.is_finite()).then_some([a, b, DVec3::ZERO]);
    }
    // Normal equations of p ≈ a + b' u + c' u², u = τ/scale, solved by
    // Cramer's rule; then b = b'/scale, c = c'/scale².
    let mut m = [[0.0f64; 3]; 3];
    let mut rhs = [DVec3::ZERO; 3];
    for &(t, p, w) in points {
        let u = t / scale;
        let basis = [1.0, u, u * u];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += w * basis[i] * basis[j];
            }
            rhs[i] += p * (w * basis[i]);
        }
    }
    let det3 = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let det = det3(m);
    if det.is_nan() || det.abs() <= 1e-12 * m[0][0].powi(3) {
        return None;
    }
    // Coefficient `col`: that column replaced by the right-hand side.
    let coefficient = |col: usize| {
        let solve = |f: fn(DVec3) -> f64| {
            let mut a = m;
            for i in 0..3 {
                a[i][col] = f(rhs[i]);
            }
            det3(a) / det
        };
        DVec3::new(solve(|v| v.x), solve(|v| v.y), solve(|v| v.z))
    };
    let out = [
        coefficient(0),
        coefficient(1) / scale,
        coefficient(2) / (scale * scale),
    ];
    out.iter().all(|c| c.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::State;

    fn track(points: &[(f64, DVec3, DVec3)]) -> Track {
        Track {
            name: "t".into(),
            states: points
                .iter()
                .map(|&(t, p, v)| State::new(t, p, v))
                .collect(),
        }
    }

    #[test]
    fn a_quadratic_path_has_its_exact_derivative() {
        // p = (3t + t², −2t, 5): v = (3 + 2t, −2, 0), at uneven times.
        let times = [0.0, 0.3, 1.0, 1.1, 2.5, 4.0];
        let t = track(
            &times
                .iter()
                .map(|&t| (t, DVec3::new(3.0 * t + t * t, -2.0 * t, 5.0), DVec3::ZERO))
                .collect::<Vec<_>>(),
        );
        for fit in [
            VelocityFit { half_window_s: 0.0 },
            VelocityFit { half_window_s: 2.0 },
        ] {
            for (s, v) in t.states.iter().zip(t.position_velocities(&fit)) {
                let want = DVec3::new(3.0 + 2.0 * s.time_s, -2.0, 0.0);
                assert!(
                    (v - want).length() < 1e-9,
                    "{fit:?} t={}: {v} vs {want}",
                    s.time_s
                );
            }
        }
    }

    #[test]
    fn two_states_give_their_difference_quotient_and_one_keeps_its_velocity() {
        let t = track(&[
            (0.0, DVec3::ZERO, DVec3::X),
            (2.0, DVec3::new(4.0, 2.0, 0.0), DVec3::X),
        ]);
        let v = t.position_velocities(&VelocityFit::default());
        assert_eq!(v, vec![DVec3::new(2.0, 1.0, 0.0); 2]);
        let one = track(&[(0.0, DVec3::ZERO, DVec3::Y)]);
        assert_eq!(
            one.position_velocities(&VelocityFit::default()),
            vec![DVec3::Y]
        );
        assert!(one.velocity_disagreement().is_none());
    }

    #[test]
    fn disagreement_of_a_rotated_and_fast_recording() {
        // Positions move 10 m/s north; the recording says 11 m/s at 3° east
        // of north.
        let a = 3f64.to_radians();
        let rec = DVec3::new(11.0 * libm::sin(a), 11.0 * libm::cos(a), 0.5);
        let t = track(
            &(0..5)
                .map(|k| (k as f64, DVec3::new(0.0, 10.0 * k as f64, 0.0), rec))
                .collect::<Vec<_>>(),
        );
        let d = t.velocity_disagreement().unwrap();
        assert_eq!(d.samples, 5);
        assert!((d.max_heading_deg - 3.0).abs() < 1e-9, "{d:?}");
        assert!((d.max_speed_fraction - 0.1).abs() < 1e-12, "{d:?}");
        assert!((d.mean_speed_ratio - 1.1).abs() < 1e-12, "{d:?}");
        assert!((d.max_vertical_mps - 0.5).abs() < 1e-12, "{d:?}");
        // The consistent copy agrees with its positions.
        let c = t.with_position_consistent_velocities(&VelocityFit::default());
        let d = c.velocity_disagreement().unwrap();
        assert!(
            d.max_heading_deg < 1e-9 && d.max_speed_fraction.abs() < 1e-12,
            "{d:?}"
        );
    }
}
