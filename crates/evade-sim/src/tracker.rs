//! Tracking one intruder in the relative frame: a constant-velocity extended
//! Kalman filter on the spherical measurement (range, bearing, elevation).
//!
//! State (6D): the line of sight s = p_B − p_A (the intruder's position
//! relative to the own vehicle, world-aligned axes, m) and its rate
//! ṡ = v_B − v_A (m/s). The intruder is modelled as moving at constant
//! velocity disturbed by white acceleration noise of spectral density q
//! (m²/s³); the own vehicle's motion is known exactly from its navigation, so
//! the prediction from t₀ to t₁ takes it into account:
//!
//! s(t₁) = s(t₀) + ṡ(t₀)·Δt − (p_A(t₁) − p_A(t₀) − v_A(t₀)·Δt),
//! ṡ(t₁) = ṡ(t₀) − (v_A(t₁) − v_A(t₀)),
//!
//! which is exactly "the intruder keeps its velocity", written in the
//! relative frame. The covariance is propagated with F = [[I, Δt·I], [0, I]]
//! and Q = q·[[Δt³/3·I, Δt²/2·I], [Δt²/2·I, Δt·I]].
//!
//! The measurement is z = (ρ, β, ε): range |s|, bearing β = atan2(s_x, s_y)
//! (clockwise from north, x east, y north), elevation ε = atan2(s_z, |s_xy|),
//! with independent Gaussian noise. The update is the EKF's, in Joseph form,
//! with the bearing innovation wrapped to (−π, π]. A track starts from its
//! first measurement converted to Cartesian coordinates, with the linearised
//! covariance J·R·Jᵀ, and a zero relative velocity of standard deviation
//! `initial_velocity_std` per axis.
//!
//! The 6×6 algebra is a few dozen lines of fixed-size arrays below, rather
//! than a linear-algebra crate: the filter needs products, a transpose and one
//! 3×3 inverse, and fixed arrays keep the code allocation-free and its results
//! bit-reproducible.

// Matrix code indexes rows and columns by number throughout.
#![allow(clippy::needless_range_loop)]

use evade_core::DVec3;

/// A fixed-size matrix, row-major.
pub type Mat<const R: usize, const C: usize> = [[f64; C]; R];

/// x·y. Each element is summed in the order of k from 0.0, as the
/// textbook triple loop does; the loops run i, k, j so that the innermost
/// one runs along rows (and vectorises) without changing a bit.
fn mul<const A: usize, const B: usize, const C: usize>(x: &Mat<A, B>, y: &Mat<B, C>) -> Mat<A, C> {
    let mut out = [[0.0; C]; A];
    for i in 0..A {
        for k in 0..B {
            let xik = x[i][k];
            for j in 0..C {
                out[i][j] += xik * y[k][j];
            }
        }
    }
    out
}

/// True when every entry is finite (every one looked at: no branch per
/// entry).
fn all_finite<const A: usize, const B: usize>(m: &Mat<A, B>) -> bool {
    m.iter()
        .flatten()
        .fold(true, |finite, v| finite & v.is_finite())
}

/// H = [Hp 0] (3×6): the measurement's Jacobian, which reads the position.
fn measurement_matrix(hp: &Mat<3, 3>) -> Mat<3, 6> {
    let mut hm: Mat<3, 6> = [[0.0; 6]; 3];
    for i in 0..3 {
        for k in 0..3 {
            hm[i][k] = hp[i][k];
        }
    }
    hm
}

/// P·Hᵀ for H = [Hp 0] and a finite P: the product's sums without the
/// terms of H's zero block, each of which is ±0 and adds nothing to a sum
/// started from +0 (which never becomes −0), so the bits of `mul`.
fn position_columns(p: &Mat<6, 6>, hp: &Mat<3, 3>) -> Mat<6, 3> {
    let columns = p.map(|row| [row[0], row[1], row[2]]);
    mul(&columns, &transpose(hp))
}

/// The Joseph form (I − K·H)·P·(I − K·H)ᵀ + K·R·Kᵀ with the full
/// matrices, R = diag(`r`).
fn joseph_full(p: &Mat<6, 6>, k: &Mat<6, 3>, hm: &Mat<3, 6>, r: &[f64; 3]) -> Mat<6, 6> {
    let mut ikh = [[0.0; 6]; 6];
    let kh = mul(k, hm);
    for i in 0..6 {
        for j in 0..6 {
            ikh[i][j] = if i == j { 1.0 } else { 0.0 } - kh[i][j];
        }
    }
    let mut rm = [[0.0; 3]; 3];
    for i in 0..3 {
        rm[i][i] = r[i];
    }
    add(
        &mul(&mul(&ikh, p), &transpose(&ikh)),
        &mul(&mul(k, &rm), &transpose(k)),
    )
}

/// [`joseph_full`] for H = [Hp 0] and a finite P and K, bit for bit, with
/// the structure written out: K·H is zero in its velocity columns, so
/// I − K·H is the identity there, and a product with it keeps the sums
/// over the position columns plus the one entry the identity picks (the
/// other terms are ±0, which add nothing to a sum started from +0); R is
/// diagonal, so K·R is K's columns scaled (0 + k·r, as the product's sum).
fn joseph(p: &Mat<6, 6>, k: &Mat<6, 3>, hp: &Mat<3, 3>, r: &[f64; 3]) -> Mat<6, 6> {
    // I − K·H in its position columns.
    let mut ikh = [[0.0; 3]; 6];
    for i in 0..6 {
        for j in 0..3 {
            let mut kh = 0.0;
            for m in 0..3 {
                kh += k[i][m] * hp[m][j];
            }
            ikh[i][j] = if i == j { 1.0 } else { 0.0 } - kh;
        }
    }
    // A = (I − K·H)·P.
    let mut a = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            let mut acc = 0.0;
            for m in 0..3 {
                acc += ikh[i][m] * p[m][j];
            }
            a[i][j] = if i < 3 { acc } else { acc + p[i][j] };
        }
    }
    // A·(I − K·H)ᵀ + (K·R)·Kᵀ.
    let mut kr = [[0.0; 3]; 6];
    for i in 0..6 {
        for j in 0..3 {
            kr[i][j] = 0.0 + k[i][j] * r[j];
        }
    }
    let mut out = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            let mut acc = 0.0;
            for m in 0..3 {
                acc += a[i][m] * ikh[j][m];
            }
            let b = if j < 3 { acc } else { acc + a[i][j] };
            let mut c = 0.0;
            for m in 0..3 {
                c += kr[i][m] * k[j][m];
            }
            out[i][j] = b + c;
        }
    }
    out
}

fn transpose<const A: usize, const B: usize>(x: &Mat<A, B>) -> Mat<B, A> {
    let mut out = [[0.0; A]; B];
    for i in 0..A {
        for j in 0..B {
            out[j][i] = x[i][j];
        }
    }
    out
}

fn add<const A: usize, const B: usize>(x: &Mat<A, B>, y: &Mat<A, B>) -> Mat<A, B> {
    let mut out = *x;
    for i in 0..A {
        for j in 0..B {
            out[i][j] += y[i][j];
        }
    }
    out
}

fn symmetrise(p: &mut Mat<6, 6>) {
    for i in 0..6 {
        for j in (i + 1)..6 {
            let m = 0.5 * (p[i][j] + p[j][i]);
            p[i][j] = m;
            p[j][i] = m;
        }
    }
}

/// Inverse of a 3×3 matrix by cofactors; `None` when singular or not finite.
pub fn inverse3(m: &Mat<3, 3>) -> Option<Mat<3, 3>> {
    let c =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let cof = [
        [c(1, 2, 1, 2), -c(1, 2, 0, 2), c(1, 2, 0, 1)],
        [-c(0, 2, 1, 2), c(0, 2, 0, 2), -c(0, 2, 0, 1)],
        [c(0, 1, 1, 2), -c(0, 1, 0, 2), c(0, 1, 0, 1)],
    ];
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    if !(det.is_finite() && det.abs() > 1e-300 && det.abs() > 1e-15 * scale * scale * scale) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            inv[i][j] = cof[j][i] / det;
        }
    }
    Some(inv)
}

/// Inverse of a symmetric positive-definite 6×6 matrix (Gauss–Jordan with
/// partial pivoting), for the NEES; `None` when singular.
pub fn inverse6(m: &Mat<6, 6>) -> Option<Mat<6, 6>> {
    let mut a = *m;
    let mut inv = [[0.0; 6]; 6];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..6 {
        let pivot = (col..6).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if !(a[pivot][col].abs() > 1e-300) {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for j in 0..6 {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for r in 0..6 {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for j in 0..6 {
                        a[r][j] -= f * a[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// One measurement of an intruder: range, bearing and elevation from the own
/// vehicle, in world-aligned axes (the own attitude is known).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Time the measurement was taken, s.
    pub t: f64,
    /// Range ρ = |s|, m.
    pub range: f64,
    /// Bearing β = atan2(s_x, s_y), rad (clockwise from north).
    pub bearing: f64,
    /// Elevation ε = atan2(s_z, |s_xy|), rad.
    pub elevation: f64,
    /// Own position at `t`, m (navigation, known).
    pub own_position: DVec3,
    /// Own velocity at `t`, m/s.
    pub own_velocity: DVec3,
}

/// Standard deviations of the measurement noise and the filter's tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerConfig {
    /// Range noise σ_ρ, m (> 0).
    pub range_std: f64,
    /// Bearing noise σ_β, rad (> 0).
    pub bearing_std: f64,
    /// Elevation noise σ_ε, rad (> 0).
    pub elevation_std: f64,
    /// Spectral density q of the intruder's white acceleration noise, m²/s³
    /// (≥ 0).
    pub process_noise: f64,
    /// Standard deviation of the initial relative velocity per axis, m/s
    /// (> 0).
    pub initial_velocity_std: f64,
}

/// What the last call to the tracker did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrackStatus {
    /// No measurement yet.
    Empty,
    /// Started from its first measurement.
    Initialised,
    /// Updated with a measurement.
    Updated,
    /// The measurement had a non-finite value (or gave a non-finite state)
    /// and was rejected; the estimate is unchanged.
    RejectedNonFinite,
    /// The measurement was older than the track, or the geometry made the
    /// update singular (the intruder straight above or below, or on top of the
    /// own vehicle); the estimate is unchanged.
    RejectedSingular,
}

/// The bearing and elevation of a line of sight, and its range.
pub fn spherical(s: DVec3) -> (f64, f64, f64) {
    let h = libm::sqrt(s.x * s.x + s.y * s.y);
    (s.length(), libm::atan2(s.x, s.y), libm::atan2(s.z, h))
}

/// The line of sight of a spherical measurement.
pub fn cartesian(range: f64, bearing: f64, elevation: f64) -> DVec3 {
    let (sb, cb) = (libm::sin(bearing), libm::cos(bearing));
    let (se, ce) = (libm::sin(elevation), libm::cos(elevation));
    DVec3::new(range * ce * sb, range * ce * cb, range * se)
}

fn wrap_pi(x: f64) -> f64 {
    let tau = core::f64::consts::TAU;
    let mut y = x % tau;
    if y > core::f64::consts::PI {
        y -= tau;
    } else if y <= -core::f64::consts::PI {
        y += tau;
    }
    y
}

/// The tracker of one intruder.
#[derive(Clone, Debug, PartialEq)]
pub struct Tracker {
    config: TrackerConfig,
    state: Option<TrackState>,
    /// Status of the last call.
    pub status: TrackStatus,
    /// Measurements accepted so far.
    pub updates: u64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct TrackState {
    t: f64,
    x: [f64; 6],
    p: Mat<6, 6>,
    own_position: DVec3,
    own_velocity: DVec3,
    last_update: f64,
}

/// A track's estimate extrapolated to some time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The line of sight s = p_B − p_A: the intruder relative to the own
    /// vehicle (world axes, ENU), m. The core's relative position is its
    /// negative, `own_in_intruder` r = p_A − p_B \[3\].
    pub intruder_in_own_m: DVec3,
    /// Its rate ṡ = v_B − v_A, m/s (the negative of the core's
    /// `own_velocity_in_intruder`).
    pub intruder_velocity_in_own_mps: DVec3,
    /// Covariance of (s, ṡ).
    pub covariance: Mat<6, 6>,
    /// Time since the last accepted measurement, s.
    pub age: f64,
    /// The spectral density q of the white acceleration noise it was
    /// predicted with ([`TrackerConfig::process_noise`]), m²/s³: over a
    /// further time t the model expects the position error to grow by
    /// q·t³/3 per axis.
    pub process_noise: f64,
}

impl Estimate {
    /// The normalised estimation error squared of this estimate against the
    /// true (s, ṡ): eᵀ·P⁻¹·e, χ² with 6 degrees of freedom for a consistent
    /// filter. `None` when P is singular.
    pub fn nees(&self, true_los: DVec3, true_rate: DVec3) -> Option<f64> {
        let e = [
            true_los.x - self.intruder_in_own_m.x,
            true_los.y - self.intruder_in_own_m.y,
            true_los.z - self.intruder_in_own_m.z,
            true_rate.x - self.intruder_velocity_in_own_mps.x,
            true_rate.y - self.intruder_velocity_in_own_mps.y,
            true_rate.z - self.intruder_velocity_in_own_mps.z,
        ];
        let inv = inverse6(&self.covariance)?;
        let mut acc = 0.0;
        for i in 0..6 {
            for j in 0..6 {
                acc += e[i] * inv[i][j] * e[j];
            }
        }
        Some(acc)
    }

    /// Standard deviation of the position error (square root of the trace of
    /// the position block), m.
    pub fn position_std(&self) -> f64 {
        libm::sqrt(self.covariance[0][0] + self.covariance[1][1] + self.covariance[2][2])
    }

    /// Its covariance as the controllers see it: the relative position
    /// and velocity blocks (the cross terms left out).
    pub fn uncertainty(&self) -> crate::control::Uncertainty {
        let block = |k: usize| {
            let mut out = [[0.0; 3]; 3];
            for (r, row) in out.iter_mut().enumerate() {
                for (c, x) in row.iter_mut().enumerate() {
                    *x = self.covariance[k + r][k + c];
                }
            }
            out
        };
        crate::control::Uncertainty {
            position: block(0),
            velocity: block(3),
            process_noise: self.process_noise,
        }
    }
}

/// The constant-velocity prediction of the mean over `dt`.
fn advance_mean(x: &[f64; 6], dt: f64) -> [f64; 6] {
    let mut xn = *x;
    for i in 0..3 {
        xn[i] += dt * x[i + 3];
    }
    xn
}

fn prediction(x: &[f64; 6], p: &Mat<6, 6>, dt: f64, q: f64) -> ([f64; 6], Mat<6, 6>) {
    let xn = advance_mean(x, dt);
    // F·P·Fᵀ with F = [[I, Δt·I], [0, I]], written out: each element is the
    // sum the matrix product forms (from 0.0, in the order of k; its terms
    // with a zero of F add nothing), so the bits are those of the products.
    let mut fp = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            fp[i][j] = if i < 3 {
                (0.0 + p[i][j]) + dt * p[i + 3][j]
            } else {
                0.0 + p[i][j]
            };
        }
    }
    let mut pn = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            pn[i][j] = if j < 3 {
                (0.0 + fp[i][j]) + fp[i][j + 3] * dt
            } else {
                0.0 + fp[i][j]
            };
        }
    }
    let (q11, q12, q22) = (q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt);
    for i in 0..3 {
        pn[i][i] += q11;
        pn[i][i + 3] += q12;
        pn[i + 3][i] += q12;
        pn[i + 3][i + 3] += q22;
    }
    symmetrise(&mut pn);
    (xn, pn)
}

/// The two diagonal blocks (position, velocity) of [`prediction`]'s
/// covariance, computed alone: the same operations in the same order, so
/// the same bits (what a controller needs at every stage).
fn prediction_blocks(p: &Mat<6, 6>, dt: f64, q: f64) -> (Mat<3, 3>, Mat<3, 3>) {
    let (q11, q22) = (q * dt * dt * dt / 3.0, q * dt);
    let mut pos = [[0.0; 3]; 3];
    let mut vel = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let fp = (0.0 + p[i][j]) + dt * p[i + 3][j];
            let fp_v = (0.0 + p[i][j + 3]) + dt * p[i + 3][j + 3];
            pos[i][j] = (0.0 + fp) + fp_v * dt;
            vel[i][j] = 0.0 + (0.0 + p[i + 3][j + 3]);
        }
        pos[i][i] += q11;
        vel[i][i] += q22;
    }
    for b in [&mut pos, &mut vel] {
        for i in 0..3 {
            for j in (i + 1)..3 {
                let m = 0.5 * (b[i][j] + b[j][i]);
                b[i][j] = m;
                b[j][i] = m;
            }
        }
    }
    (pos, vel)
}

/// The predicted mean `x` corrected for the own vehicle's motion since the
/// track's time (see the module documentation).
fn own_motion(
    st: &TrackState,
    mut x: [f64; 6],
    t: f64,
    own_position: DVec3,
    own_velocity: DVec3,
) -> [f64; 6] {
    let dt = t - st.t;
    let dp = own_position - st.own_position - st.own_velocity * dt;
    let dv = own_velocity - st.own_velocity;
    x[0] -= dp.x;
    x[1] -= dp.y;
    x[2] -= dp.z;
    x[3] -= dv.x;
    x[4] -= dv.y;
    x[5] -= dv.z;
    x
}

impl Tracker {
    /// An empty track.
    pub fn new(config: TrackerConfig) -> Self {
        Self {
            config,
            state: None,
            status: TrackStatus::Empty,
            updates: 0,
        }
    }

    /// True once the track has a state.
    pub fn is_initialised(&self) -> bool {
        self.state.is_some()
    }

    /// Time of the last accepted measurement, s.
    pub fn last_update(&self) -> Option<f64> {
        self.state.as_ref().map(|s| s.last_update)
    }

    /// Standard deviation of the relative-velocity estimate at the last
    /// update, largest axis, m/s; `None` without a track.
    pub fn velocity_std(&self) -> Option<f64> {
        let st = self.state.as_ref()?;
        let v = st.p[3][3].max(st.p[4][4]).max(st.p[5][5]);
        Some(libm::sqrt(v.max(0.0)))
    }

    /// Drops the track (it starts again from the next measurement).
    pub fn reset(&mut self) {
        self.state = None;
        self.status = TrackStatus::Empty;
    }

    /// The state predicted from the track's time to `t` with the own
    /// vehicle at (`own_position`, `own_velocity`) then (see the module
    /// documentation).
    fn predicted(
        &self,
        t: f64,
        own_position: DVec3,
        own_velocity: DVec3,
    ) -> Option<([f64; 6], Mat<6, 6>)> {
        let st = self.state.as_ref()?;
        let dt = t - st.t;
        let (x, p) = prediction(&st.x, &st.p, dt.max(0.0), self.config.process_noise);
        Some((own_motion(st, x, t, own_position, own_velocity), p))
    }

    /// The estimated line of sight and its rate at time `t` (the mean of
    /// [`Tracker::estimate`], bit for bit, without the covariance: the cheap
    /// query of a controller evaluated at every integration stage); `None`
    /// without a track.
    pub fn estimate_mean(
        &self,
        t: f64,
        own_position: DVec3,
        own_velocity: DVec3,
    ) -> Option<(DVec3, DVec3)> {
        let st = self.state.as_ref()?;
        let x = advance_mean(&st.x, (t - st.t).max(0.0));
        let x = own_motion(st, x, t, own_position, own_velocity);
        Some((DVec3::new(x[0], x[1], x[2]), DVec3::new(x[3], x[4], x[5])))
    }

    /// The estimate at time `t` (≥ the last measurement's), the own vehicle
    /// being at `own_position` with `own_velocity`; `None` without a track.
    /// Never changes the track.
    pub fn estimate(&self, t: f64, own_position: DVec3, own_velocity: DVec3) -> Option<Estimate> {
        let st = self.state.as_ref()?;
        let (x, p) = self.predicted(t, own_position, own_velocity)?;
        Some(Estimate {
            intruder_in_own_m: DVec3::new(x[0], x[1], x[2]),
            intruder_velocity_in_own_mps: DVec3::new(x[3], x[4], x[5]),
            covariance: p,
            age: t - st.last_update,
            process_noise: self.config.process_noise,
        })
    }

    /// [`Estimate::uncertainty`] of [`Tracker::estimate`] at `t`, bit for
    /// bit, without the rest of the covariance; `None` without a track.
    pub fn uncertainty(&self, t: f64) -> Option<crate::control::Uncertainty> {
        let mut u = None;
        self.uncertainty_into(t, &mut u);
        u
    }

    /// [`Tracker::uncertainty`] written into `slot`, over the one there
    /// (a perception writes it into the perceived intruder's own field:
    /// returned, its 168 bytes were copied there by a call of `memcpy`).
    pub fn uncertainty_into(&self, t: f64, slot: &mut Option<crate::control::Uncertainty>) {
        let Some(st) = self.state.as_ref() else {
            *slot = None;
            return;
        };
        let q = self.config.process_noise;
        let (position, velocity) = prediction_blocks(&st.p, (t - st.t).max(0.0), q);
        match slot {
            Some(u) => {
                u.position = position;
                u.velocity = velocity;
                u.process_noise = q;
            }
            None => {
                *slot = Some(crate::control::Uncertainty {
                    position,
                    velocity,
                    process_noise: q,
                })
            }
        }
    }

    /// Processes one measurement (in time order) and returns what it did.
    /// A non-finite measurement is rejected with
    /// [`TrackStatus::RejectedNonFinite`]; the estimate then stays finite.
    pub fn update(&mut self, z: &Measurement) -> TrackStatus {
        self.status = self.update_inner(z);
        if matches!(self.status, TrackStatus::Initialised | TrackStatus::Updated) {
            self.updates += 1;
        }
        self.status
    }

    fn update_inner(&mut self, z: &Measurement) -> TrackStatus {
        let finite = [z.t, z.range, z.bearing, z.elevation]
            .iter()
            .all(|x| x.is_finite())
            && z.own_position.is_finite()
            && z.own_velocity.is_finite();
        if !finite {
            return TrackStatus::RejectedNonFinite;
        }
        let c = &self.config;
        let r_diag = [
            c.range_std * c.range_std,
            c.bearing_std * c.bearing_std,
            c.elevation_std * c.elevation_std,
        ];
        let Some(st) = self.state.as_ref() else {
            // Initialise from the converted measurement.
            if !(z.range > 0.0) {
                return TrackStatus::RejectedSingular;
            }
            let s = cartesian(z.range, z.bearing, z.elevation);
            let (sb, cb) = (libm::sin(z.bearing), libm::cos(z.bearing));
            let (se, ce) = (libm::sin(z.elevation), libm::cos(z.elevation));
            let rho = z.range;
            // Columns: ∂s/∂ρ, ∂s/∂β, ∂s/∂ε.
            let j: Mat<3, 3> = [
                [ce * sb, rho * ce * cb, -rho * se * sb],
                [ce * cb, -rho * ce * sb, -rho * se * cb],
                [se, 0.0, rho * ce],
            ];
            let mut rm = [[0.0; 3]; 3];
            for i in 0..3 {
                rm[i][i] = r_diag[i];
            }
            let pp = mul(&mul(&j, &rm), &transpose(&j));
            let mut p = [[0.0; 6]; 6];
            for i in 0..3 {
                for k in 0..3 {
                    p[i][k] = pp[i][k];
                }
                p[i + 3][i + 3] = c.initial_velocity_std * c.initial_velocity_std;
            }
            self.state = Some(TrackState {
                t: z.t,
                x: [s.x, s.y, s.z, 0.0, 0.0, 0.0],
                p,
                own_position: z.own_position,
                own_velocity: z.own_velocity,
                last_update: z.t,
            });
            return TrackStatus::Initialised;
        };
        if z.t < st.t {
            return TrackStatus::RejectedSingular;
        }
        let Some((x, p)) = self.predicted(z.t, z.own_position, z.own_velocity) else {
            return TrackStatus::RejectedSingular;
        };
        let s = DVec3::new(x[0], x[1], x[2]);
        let (rho, beta, eps) = spherical(s);
        let h2 = s.x * s.x + s.y * s.y;
        let h = libm::sqrt(h2);
        if !(h > 1e-9 && rho > 1e-9) {
            return TrackStatus::RejectedSingular;
        }
        let r2 = rho * rho;
        let hp: Mat<3, 3> = [
            [s.x / rho, s.y / rho, s.z / rho],
            [s.y / h2, -s.x / h2, 0.0],
            [-s.x * s.z / (r2 * h), -s.y * s.z / (r2 * h), h / r2],
        ];
        // H = [Hp 0]: the measurement reads the position alone.
        let finite = all_finite(&p);
        let (pht, mut sm) = if finite {
            let pht = position_columns(&p, &hp); // 6×3
            (pht, mul(&hp, &[pht[0], pht[1], pht[2]]))
        } else {
            let hm = measurement_matrix(&hp);
            let pht = mul(&p, &transpose(&hm));
            (pht, mul(&hm, &pht))
        };
        for i in 0..3 {
            sm[i][i] += r_diag[i];
        }
        let Some(si) = inverse3(&sm) else {
            return TrackStatus::RejectedSingular;
        };
        let k = mul(&pht, &si); // 6×3
        let nu = [
            z.range - rho,
            wrap_pi(z.bearing - beta),
            wrap_pi(z.elevation - eps),
        ];
        let mut xn = x;
        for i in 0..6 {
            for j in 0..3 {
                xn[i] += k[i][j] * nu[j];
            }
        }
        let mut pn = if finite && all_finite(&k) {
            joseph(&p, &k, &hp, &r_diag)
        } else {
            joseph_full(&p, &k, &measurement_matrix(&hp), &r_diag)
        };
        symmetrise(&mut pn);
        if !(all_finite(&[xn]) && all_finite(&pn)) {
            return TrackStatus::RejectedNonFinite;
        }
        self.state = Some(TrackState {
            t: z.t,
            x: xn,
            p: pn,
            own_position: z.own_position,
            own_velocity: z.own_velocity,
            last_update: z.t,
        });
        TrackStatus::Updated
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The textbook triple loop, as `mul` was written before its loops were
    /// reordered.
    fn mul_ijk<const A: usize, const B: usize, const C: usize>(
        x: &Mat<A, B>,
        y: &Mat<B, C>,
    ) -> Mat<A, C> {
        let mut out = [[0.0; C]; A];
        for i in 0..A {
            for j in 0..C {
                let mut acc = 0.0;
                for k in 0..B {
                    acc += x[i][k] * y[k][j];
                }
                out[i][j] = acc;
            }
        }
        out
    }

    /// The 6×6 matrix of 36 entries, row by row.
    fn matrix6(entries: &[f64]) -> Mat<6, 6> {
        let mut p = [[0.0; 6]; 6];
        for (k, x) in entries.iter().enumerate() {
            p[k / 6][k % 6] = *x;
        }
        p
    }

    fn bits<const A: usize, const B: usize>(m: &Mat<A, B>) -> Vec<u64> {
        m.iter().flatten().map(|x| x.to_bits()).collect()
    }

    /// `uncertainty_into` writes over whatever the slot held (another
    /// track's covariance, or nothing) exactly what `uncertainty` returns,
    /// and empties the slot for a tracker without a track.
    #[test]
    fn uncertainty_into_writes_over_what_the_slot_held() {
        let config = TrackerConfig {
            range_std: 0.5,
            bearing_std: 0.01,
            elevation_std: 0.01,
            process_noise: 1.0,
            initial_velocity_std: 30.0,
        };
        let mut tracker = Tracker::new(config);
        let stale = crate::control::Uncertainty {
            position: [[7.0; 3]; 3],
            velocity: [[-3.0; 3]; 3],
            process_noise: 9.0,
        };
        let mut slot = Some(stale);
        tracker.uncertainty_into(0.3, &mut slot);
        assert_eq!(slot, None, "no track: nothing");
        for (k, (range, bearing)) in [(120.0, 0.3), (118.0, 0.31), (116.1, 0.32)]
            .into_iter()
            .enumerate()
        {
            let t = 0.05 * k as f64;
            let status = tracker.update(&Measurement {
                t,
                range,
                bearing,
                elevation: 0.02,
                own_position: DVec3::new(0.0, 2.0 * t, 0.0),
                own_velocity: DVec3::new(0.0, 2.0, 0.0),
            });
            assert!(
                matches!(status, TrackStatus::Initialised | TrackStatus::Updated),
                "{status:?}"
            );
        }
        let want = tracker.uncertainty(0.23).expect("a track");
        assert!(want.position[0][0] > 0.0 && want.process_noise == 1.0);
        for start in [Some(stale), None] {
            let mut slot = start;
            tracker.uncertainty_into(0.23, &mut slot);
            assert_eq!(slot, Some(want));
        }
    }

    proptest! {
        /// The diagonal blocks computed alone are those of the whole
        /// prediction, bit for bit.
        #[test]
        fn prediction_blocks_keep_the_bits_of_the_prediction(
            entries in proptest::collection::vec(
                prop_oneof![-1e3..1e3f64, Just(0.0), Just(-0.0), -1e-300..1e-300f64],
                36,
            ),
            dt in prop_oneof![0.0..2.0f64, Just(0.05), Just(0.0)],
            q in prop_oneof![0.0..10.0f64, Just(0.0), Just(1.0)],
        ) {
            let p = matrix6(&entries);
            let whole = prediction(&[0.0; 6], &p, dt, q).1;
            let (pos, vel) = prediction_blocks(&p, dt, q);
            for i in 0..3 {
                for j in 0..3 {
                    prop_assert_eq!(pos[i][j].to_bits(), whole[i][j].to_bits());
                    prop_assert_eq!(vel[i][j].to_bits(), whole[i + 3][j + 3].to_bits());
                }
            }
        }

        /// The written-out F·P·Fᵀ of the prediction and the reordered product
        /// give the bits of the matrix products (signed zeros included), so
        /// every track, and every campaign row, is what it was.
        #[test]
        fn prediction_and_product_keep_the_bits_of_the_matrix_products(
            entries in proptest::collection::vec(
                prop_oneof![-1e3..1e3f64, Just(0.0), Just(-0.0), -1e-300..1e-300f64],
                36,
            ),
            dt in prop_oneof![0.0..2.0f64, Just(0.05), Just(0.0)],
        ) {
            let p = matrix6(&entries);
            let mut f = [[0.0; 6]; 6];
            for i in 0..6 {
                f[i][i] = 1.0;
            }
            for i in 0..3 {
                f[i][i + 3] = dt;
            }
            let want = mul_ijk(&mul_ijk(&f, &p), &transpose(&f));
            let mut got = prediction(&[0.0; 6], &p, dt, 0.0).1;
            let mut want_sym = want;
            symmetrise(&mut want_sym);
            prop_assert_eq!(bits(&got), bits(&want_sym));
            got = mul(&mul(&f, &p), &transpose(&f));
            prop_assert_eq!(bits(&got), bits(&want));
            let h: Mat<3, 6> = [p[0], p[1], p[2]];
            prop_assert_eq!(bits(&mul(&p, &transpose(&h))), bits(&mul_ijk(&p, &transpose(&h))));
        }

        /// The update's products written out for H = [Hp 0] and a diagonal
        /// R are those of the full matrices, bit for bit (signed zeros and
        /// values near underflow included).
        #[test]
        fn the_structured_update_keeps_the_bits_of_the_full_products(
            entries in proptest::collection::vec(
                prop_oneof![-1e3..1e3f64, Just(0.0), Just(-0.0), -1e-300..1e-300f64],
                36 + 18 + 9 + 3,
            ),
        ) {
            let p = matrix6(&entries[..36]);
            let mut k = [[0.0; 3]; 6];
            for (n, x) in entries[36..54].iter().enumerate() {
                k[n / 3][n % 3] = *x;
            }
            let mut hp = [[0.0; 3]; 3];
            for (n, x) in entries[54..63].iter().enumerate() {
                hp[n / 3][n % 3] = *x;
            }
            let r = [entries[63].abs(), entries[64].abs(), entries[65].abs()];
            let hm = measurement_matrix(&hp);
            let pht = position_columns(&p, &hp);
            prop_assert_eq!(bits(&pht), bits(&mul_ijk(&p, &transpose(&hm))));
            prop_assert_eq!(
                bits(&mul(&hp, &[pht[0], pht[1], pht[2]])),
                bits(&mul_ijk(&hm, &pht))
            );
            prop_assert_eq!(bits(&joseph(&p, &k, &hp, &r)), bits(&joseph_full(&p, &k, &hm, &r)));
        }
    }

    #[test]
    fn spherical_round_trip() {
        let s = DVec3::new(30.0, -40.0, 12.0);
        let (r, b, e) = spherical(s);
        assert!((cartesian(r, b, e) - s).length() < 1e-12);
    }

    #[test]
    fn inverses() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let i = inverse3(&m).unwrap();
        let p = mul(&m, &i);
        for (a, row) in p.iter().enumerate() {
            for (b, x) in row.iter().enumerate() {
                assert!((x - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let mut m6 = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                m6[i][j] = if i == j {
                    5.0
                } else {
                    1.0 / (1.0 + (i + j) as f64)
                };
            }
        }
        let i6 = inverse6(&m6).unwrap();
        let p = mul(&m6, &i6);
        for (a, row) in p.iter().enumerate() {
            for (b, x) in row.iter().enumerate() {
                assert!((x - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert!(inverse3(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]).is_none());
    }
}
