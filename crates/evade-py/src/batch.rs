//! The model on many pairs at once: N relative states in, one column per
//! quantity out, each element exactly what the core's per-pair functions give
//! (MODEL §3–6, \[13\]–\[35\]). No allocation per pair; the columns are
//! allocated once.

use evade_core::lanes::AssessmentLanes;
use evade_core::math::is_finite;
use evade_core::{
    screen_pair, Actuation, Assessment, Capability, Command, CommandStatus, Covariance, DVec3,
    DegenerateTurn, EvasionZone, IdleReason, InvalidInput, Law, LawOptions, Memory, OptionError,
    Relative, RobustCommand, RobustLaw, RobustOptions, Screen, ThreatStatus,
};

/// Names of the threat status codes of [`AssessColumns::status`], by code.
pub const THREAT_STATUS_NAMES: [&str; 6] = [
    "invalid-input",
    "inside-protected-sphere",
    "no-relative-motion",
    "diverging",
    "clear",
    "threat",
];

/// Names of the command status codes of [`CommandColumns::status`], by code.
pub const COMMAND_STATUS_NAMES: [&str; 9] = [
    "invalid-input",
    "idle-outside-zone",
    "idle-no-threat",
    "idle-zero-gain",
    "evading",
    "evading-degenerate-plane",
    "inside-protected-sphere",
    "geometry-limited",
    "idle-not-yet",
];

/// Code of a threat status in [`THREAT_STATUS_NAMES`].
pub fn threat_status_code(s: ThreatStatus) -> u8 {
    match s {
        ThreatStatus::InvalidInput(_) => 0,
        ThreatStatus::InsideProtectedSphere => 1,
        ThreatStatus::NoRelativeMotion => 2,
        ThreatStatus::Diverging => 3,
        ThreatStatus::Clear => 4,
        ThreatStatus::Threat => 5,
    }
}

/// Code of a command status in [`COMMAND_STATUS_NAMES`].
pub fn command_status_code(s: CommandStatus) -> u8 {
    match s {
        CommandStatus::InvalidInput(_) => 0,
        CommandStatus::Idle(IdleReason::OutsideZone) => 1,
        CommandStatus::Idle(IdleReason::NoThreat) => 2,
        CommandStatus::Idle(IdleReason::ZeroGain) => 3,
        CommandStatus::Evading => 4,
        CommandStatus::EvadingDegeneratePlane => 5,
        CommandStatus::InsideProtectedSphere => 6,
        CommandStatus::GeometryLimited => 7,
        CommandStatus::Idle(IdleReason::NotYet) => 8,
    }
}

/// The screen of one relative state: r = p_A − p_B \[3\], v = v_A − v_B
/// \[7\], the hit radius r_A + r_B and the protected radius R \[13\] given
/// directly (R ≥ hit radius > 0). Checks its input in the core's order
/// (state, radius, clearance) and refuses it with the core's
/// [`ThreatStatus::InvalidInput`]; otherwise it is
/// [`evade_core::threat::screen_relative`] of [`Relative::from_vectors`],
/// which is what [`evade_core::screen`] computes for two bodies.
#[inline(always)]
pub fn screen_one(r: DVec3, v: DVec3, hit_radius: f64, protected_radius: f64) -> Screen {
    if !input_ok(r, v, hit_radius, protected_radius) {
        let protected_ok = protected_radius.is_finite() & (protected_radius >= hit_radius);
        // The core builds the refusal (with its reason); a clearance it
        // refuses stands for R < r_A + r_B.
        let clearance = if protected_ok {
            protected_radius - hit_radius
        } else {
            -1.0
        };
        return screen_pair(r, v, hit_radius, clearance);
    }
    evade_core::threat::screen_relative(Relative::from_vectors(r, v), hit_radius, protected_radius)
}

/// The input [`screen_one`] takes to `screen_relative`: finite states, a
/// finite positive hit radius and a finite protected radius at least as large.
#[inline(always)]
fn input_ok(r: DVec3, v: DVec3, hit_radius: f64, protected_radius: f64) -> bool {
    let state_ok = is_finite(r) & is_finite(v);
    let hit_ok = (hit_radius > 0.0) & (hit_radius < f64::INFINITY);
    let protected_ok = protected_radius.is_finite() & (protected_radius >= hit_radius);
    state_ok & hit_ok & protected_ok
}

/// The assessment of one relative state (see [`screen_one`]), with its
/// angles \[22\]\[23\].
#[inline(always)]
pub fn assess_one(r: DVec3, v: DVec3, hit_radius: f64, protected_radius: f64) -> Assessment {
    // `Screen::assessment` of the screen is `assess_relative` of its parts.
    screen_one(r, v, hit_radius, protected_radius).assessment()
}

/// The command of one relative state under `law` (see [`screen_one`]);
/// `own_velocity` is the own vehicle's velocity in the world frame, used
/// by gyroscopic and speed-preserving actuation. A non-finite own velocity
/// is refused as [`Law::command_relative`] refuses it.
#[inline(always)]
pub fn command_one(
    law: &Law,
    r: DVec3,
    v: DVec3,
    own_velocity: DVec3,
    hit_radius: f64,
    protected_radius: f64,
) -> Command {
    let s = screen_one(r, v, hit_radius, protected_radius);
    if !is_finite(own_velocity) {
        return Command {
            status: CommandStatus::InvalidInput(InvalidInput::NonFiniteState),
            rate: 0.0,
            saturated: false,
            axis: DVec3::ZERO,
            acceleration: DVec3::ZERO,
            delivered_rate: 0.0,
            threat_state: s.threat_state,
        };
    }
    law.command_screen(own_velocity, &s)
}

/// A radius given once for every pair, or one per pair.
#[derive(Clone, Copy, Debug)]
pub enum Radii<'a> {
    /// The same radius for every pair.
    One(f64),
    /// One radius per pair (as many as pairs).
    Each(&'a [f64]),
}

impl Radii<'_> {
    #[inline(always)]
    fn at(&self, i: usize) -> f64 {
        match self {
            Radii::One(x) => *x,
            Radii::Each(xs) => xs[i],
        }
    }

    /// The radii of pairs i..i + LANES (i + m − 1 repeated past the end).
    #[inline(always)]
    fn block(&self, i: usize, m: usize) -> [f64; LANES] {
        match self {
            Radii::One(x) => [*x; LANES],
            Radii::Each(xs) if m == LANES => {
                let mut out = [0.0; LANES];
                out.copy_from_slice(&xs[i..i + LANES]);
                out
            }
            Radii::Each(xs) => std::array::from_fn(|j| xs[i + j.min(m - 1)]),
        }
    }

    fn len_ok(&self, n: usize) -> bool {
        match self {
            Radii::One(_) => true,
            Radii::Each(xs) => xs.len() == n,
        }
    }
}

/// Input of a batch that does not fit: which argument and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShapeError(pub String);

impl std::fmt::Display for ShapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ShapeError {}

fn check_shapes(
    r: &[f64],
    v: &[f64],
    radii: &[(&str, Radii<'_>)],
    extra: Option<(&str, &[f64])>,
) -> Result<usize, ShapeError> {
    if r.len() % 3 != 0 {
        return Err(ShapeError("r must have shape (N, 3)".into()));
    }
    let n = r.len() / 3;
    if v.len() != r.len() {
        return Err(ShapeError(format!(
            "v must have the shape of r, ({n}, 3); found {} numbers",
            v.len()
        )));
    }
    if let Some((name, x)) = extra {
        if x.len() != r.len() {
            return Err(ShapeError(format!(
                "{name} must have the shape of r, ({n}, 3); found {} numbers",
                x.len()
            )));
        }
    }
    for (name, x) in radii {
        if !x.len_ok(n) {
            return Err(ShapeError(format!(
                "{name} must be a number or an array of N = {n} numbers"
            )));
        }
    }
    Ok(n)
}

#[inline(always)]
fn vec_at(x: &[f64], i: usize) -> DVec3 {
    DVec3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2])
}

/// The assessments of N pairs, one column per quantity (row-major (N, 3)
/// inputs flattened).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AssessColumns {
    /// Threat status code ([`THREAT_STATUS_NAMES`]).
    pub status: Vec<u8>,
    /// A collision threat, or inside R and closing: the law must act.
    pub threat: Vec<bool>,
    /// Distance d = |r|, units.
    pub distance: Vec<f64>,
    /// Relative speed |v|, units/s.
    pub speed: Vec<f64>,
    /// Radial speed v_r = r·v/d \[16\], units/s.
    pub radial_speed: Vec<f64>,
    /// Tangential speed v_t = |r × v|/d \[19\], units/s.
    pub tangential_speed: Vec<f64>,
    /// Time to collide (d − R)/(−v_r) \[13\], s.
    pub time_to_collide: Vec<f64>,
    /// Encounter angle ψ \[22\], rad.
    pub encounter_angle: Vec<f64>,
    /// Miss angle ψ_miss \[23\], rad.
    pub miss_angle: Vec<f64>,
    /// To-evade angle ψ_miss − ψ, rad.
    pub to_evade_angle: Vec<f64>,
    /// Miss distance y = d·sin ψ \[24\], units.
    pub miss_distance: Vec<f64>,
    /// Threat state ξ \[29\], rad/s.
    pub threat_state: Vec<f64>,
}

impl AssessColumns {
    fn zeros(n: usize) -> Self {
        let f = || advised(vec![0.0; n]);
        Self {
            status: advised(vec![0; n]),
            threat: advised(vec![false; n]),
            distance: f(),
            speed: f(),
            radial_speed: f(),
            tangential_speed: f(),
            time_to_collide: f(),
            encounter_angle: f(),
            miss_angle: f(),
            to_evade_angle: f(),
            miss_distance: f(),
            threat_state: f(),
        }
    }

    /// Appends one assessment.
    pub fn push(&mut self, a: &Assessment) {
        let s = &a.screen;
        self.status.push(threat_status_code(s.status));
        self.threat.push(s.needs_action());
        self.distance.push(s.relative.distance);
        self.speed.push(s.relative.speed);
        self.radial_speed.push(s.relative.radial_speed);
        self.tangential_speed.push(s.relative.tangential_speed);
        self.time_to_collide.push(s.time_to_collide_s);
        self.encounter_angle.push(a.encounter_angle);
        self.miss_angle.push(a.miss_angle);
        self.to_evade_angle.push(a.to_evade_angle);
        self.miss_distance.push(s.miss_distance);
        self.threat_state.push(s.threat_state);
    }

    fn slices(&mut self) -> AssessSlices<'_> {
        AssessSlices {
            status: &mut self.status,
            threat: &mut self.threat,
            f: [
                &mut self.distance,
                &mut self.speed,
                &mut self.radial_speed,
                &mut self.tangential_speed,
                &mut self.time_to_collide,
                &mut self.encounter_angle,
                &mut self.miss_angle,
                &mut self.to_evade_angle,
                &mut self.miss_distance,
                &mut self.threat_state,
            ],
        }
    }
}

/// Mutable windows on the columns, split for threads.
struct AssessSlices<'a> {
    status: &'a mut [u8],
    threat: &'a mut [bool],
    f: [&'a mut [f64]; 10],
}

impl<'a> AssessSlices<'a> {
    fn len(&self) -> usize {
        self.status.len()
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (s0, s1) = self.status.split_at_mut(mid);
        let (t0, t1) = self.threat.split_at_mut(mid);
        let mut lo: [&'a mut [f64]; 10] = Default::default();
        let mut hi: [&'a mut [f64]; 10] = Default::default();
        for (k, col) in self.f.into_iter().enumerate() {
            let (a, b) = col.split_at_mut(mid);
            lo[k] = a;
            hi[k] = b;
        }
        (
            Self {
                status: s0,
                threat: t0,
                f: lo,
            },
            Self {
                status: s1,
                threat: t1,
                f: hi,
            },
        )
    }

    /// Element `i` from one assessment.
    #[inline(always)]
    fn set(&mut self, i: usize, a: &Assessment) {
        let s = &a.screen;
        self.status[i] = threat_status_code(s.status);
        self.threat[i] = s.needs_action();
        let x = [
            s.relative.distance,
            s.relative.speed,
            s.relative.radial_speed,
            s.relative.tangential_speed,
            s.time_to_collide_s,
            a.encounter_angle,
            a.miss_angle,
            a.to_evade_angle,
            s.miss_distance,
            s.threat_state,
        ];
        for (col, x) in self.f.iter_mut().zip(x) {
            col[i] = x;
        }
    }

    /// Elements k..k + LANES from every lane of `lanes`.
    #[inline(always)]
    fn set_block(&mut self, k: usize, lanes: &AssessmentLanes<LANES>) {
        for (code, status) in self.status[k..k + LANES].iter_mut().zip(lanes.status) {
            *code = threat_status_code(status);
        }
        self.threat[k..k + LANES].copy_from_slice(&lanes.needs_action);
        let x = [
            &lanes.distance,
            &lanes.speed,
            &lanes.radial_speed,
            &lanes.tangential_speed,
            &lanes.time_to_collide_s,
            &lanes.encounter_angle,
            &lanes.miss_angle,
            &lanes.to_evade_angle,
            &lanes.miss_distance,
            &lanes.threat_state,
        ];
        for (col, x) in self.f.iter_mut().zip(x) {
            col[k..k + LANES].copy_from_slice(x);
        }
    }

    /// Element `i` from lane `j` of `lanes`.
    #[inline(always)]
    fn set_lane(&mut self, i: usize, lanes: &AssessmentLanes<LANES>, j: usize) {
        self.status[i] = threat_status_code(lanes.status[j]);
        self.threat[i] = lanes.needs_action[j];
        let x = [
            lanes.distance[j],
            lanes.speed[j],
            lanes.radial_speed[j],
            lanes.tangential_speed[j],
            lanes.time_to_collide_s[j],
            lanes.encounter_angle[j],
            lanes.miss_angle[j],
            lanes.to_evade_angle[j],
            lanes.miss_distance[j],
            lanes.threat_state[j],
        ];
        for (col, x) in self.f.iter_mut().zip(x) {
            col[i] = x;
        }
    }
}

/// Pairs assessed together ([`evade_core::lanes`]).
const LANES: usize = 16;

/// The pairs of one part of a batch: (N, 3) row-major `r` and `v` from the
/// part's first pair, and the radii of the whole batch with the part's
/// first index.
#[derive(Clone, Copy)]
struct PairsIn<'a> {
    r: &'a [f64],
    v: &'a [f64],
    hit: Radii<'a>,
    protected: Radii<'a>,
    first: usize,
}

impl PairsIn<'_> {
    /// Pairs k..k + LANES (k + m − 1 repeated past a short block's end).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn block(
        &self,
        k: usize,
        m: usize,
    ) -> ([DVec3; LANES], [DVec3; LANES], [f64; LANES], [f64; LANES]) {
        let mut r = [DVec3::ZERO; LANES];
        let mut v = [DVec3::ZERO; LANES];
        if m == LANES {
            // A whole block: one bounds check per input.
            let rb = &self.r[3 * k..3 * (k + LANES)];
            let vb = &self.v[3 * k..3 * (k + LANES)];
            for j in 0..LANES {
                r[j] = DVec3::new(rb[3 * j], rb[3 * j + 1], rb[3 * j + 2]);
                v[j] = DVec3::new(vb[3 * j], vb[3 * j + 1], vb[3 * j + 2]);
            }
        } else {
            for j in 0..LANES {
                let i = k + j.min(m - 1);
                r[j] = vec_at(self.r, i);
                v[j] = vec_at(self.v, i);
            }
        }
        let first = self.first + k;
        (
            r,
            v,
            self.hit.block(first, m),
            self.protected.block(first, m),
        )
    }
}

/// Fills `part` with the assessments of its pairs [`LANES`] at a time
/// through [`evade_core::lanes::assess_relative_lanes`] (each equal to
/// [`assess_one`] to the bit; input [`screen_one`] refuses goes through
/// it). With AVX2 or AVX-512 at run time the same code is compiled for
/// their wider registers.
fn fill_assessments(part: &mut AssessSlices<'_>, pairs: PairsIn<'_>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked just above), all this
            // function's target features need.
            #[allow(unsafe_code)]
            return unsafe { fill_assessments_avx512(part, pairs) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            #[allow(unsafe_code)]
            return unsafe { fill_assessments_avx2(part, pairs) };
        }
    }
    fill_assessments_lanes(part, pairs)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn fill_assessments_avx512(part: &mut AssessSlices<'_>, pairs: PairsIn<'_>) {
    fill_assessments_lanes(part, pairs)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fill_assessments_avx2(part: &mut AssessSlices<'_>, pairs: PairsIn<'_>) {
    fill_assessments_lanes(part, pairs)
}

#[inline(always)]
fn fill_assessments_lanes(part: &mut AssessSlices<'_>, pairs: PairsIn<'_>) {
    let n = part.len();
    let mut k = 0;
    while k < n {
        let m = LANES.min(n - k);
        let (r, v, hit, protected) = pairs.block(k, m);
        let mut refused = false;
        for j in 0..LANES {
            refused |= !input_ok(r[j], v[j], hit[j], protected[j]);
        }
        let lanes = evade_core::lanes::assess_relative_lanes(&r, &v, &hit, &protected);
        if m == LANES && !refused {
            part.set_block(k, &lanes);
        } else {
            for j in 0..m {
                if input_ok(r[j], v[j], hit[j], protected[j]) {
                    part.set_lane(k + j, &lanes, j);
                } else {
                    part.set(k + j, &assess_one(r[j], v[j], hit[j], protected[j]));
                }
            }
        }
        k += m;
    }
}

/// `v`, its memory advised for transparent huge pages when it is at least
/// 4 MiB (as numpy does for its arrays): one page fault per 2 MiB instead
/// of per 4 KiB when the columns are first written. Advice only; nothing
/// changes what is stored.
fn advised<T>(v: Vec<T>) -> Vec<T> {
    #[cfg(target_os = "linux")]
    {
        let bytes = v.capacity() * std::mem::size_of::<T>();
        if bytes >= 4 << 20 {
            let p = v.as_ptr() as usize;
            let (start, end) = ((p + 4095) & !4095, (p + bytes) & !4095);
            // SAFETY: madvise reads no memory; the range is whole pages
            // inside the allocation `v` owns, and MADV_HUGEPAGE changes
            // neither its contents nor its mapping. A failure is harmless.
            #[allow(unsafe_code)]
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    v
}

/// Pairs below which a part of a batch is not split further between
/// threads.
const GRAIN: usize = 16 * 1024;

/// Runs `fill(first, len, part)` over parts of at most [`GRAIN`] pairs,
/// in parallel (rayon's work stealing); `first` is the part's first pair.
fn split_fill<P: Send>(
    part: P,
    first: usize,
    len: usize,
    split: &(impl Fn(P, usize) -> (P, P) + Sync),
    fill: &(impl Fn(usize, P) + Sync),
) {
    if len <= GRAIN {
        fill(first, part);
    } else {
        let mid = len / 2;
        let (a, b) = split(part, mid);
        rayon::join(
            || split_fill(a, first, mid, split, fill),
            || split_fill(b, first + mid, len - mid, split, fill),
        );
    }
}

/// Runs `job` on `threads` threads (None: rayon's global pool, one per
/// core; 1: this thread only).
fn on_threads<T: Send>(
    threads: Option<usize>,
    job: impl FnOnce() -> T + Send,
) -> Result<T, ShapeError> {
    match threads {
        None => Ok(job()),
        Some(0) => Err(ShapeError("threads must be at least 1".into())),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| ShapeError(format!("threads: {e}")))?;
            Ok(pool.install(job))
        }
    }
}

/// Assesses N pairs: `r` and `v` are (N, 3) row-major, the radii one or N
/// numbers (`hit_radius` None: the protected radius, i.e. no clearance),
/// on `threads` threads (None: one per core). Element i is [`assess_one`]
/// of pair i, whatever the threads.
pub fn assess_batch(
    r: &[f64],
    v: &[f64],
    protected_radius: Radii<'_>,
    hit_radius: Option<Radii<'_>>,
    threads: Option<usize>,
) -> Result<AssessColumns, ShapeError> {
    let hit = hit_radius.unwrap_or(protected_radius);
    let n = check_shapes(
        r,
        v,
        &[("protected_radius", protected_radius), ("hit_radius", hit)],
        None,
    )?;
    let mut out = AssessColumns::zeros(n);
    let slices = out.slices();
    let fill = |first: usize, mut part: AssessSlices<'_>| {
        let len = part.len();
        let pairs = PairsIn {
            r: &r[3 * first..3 * (first + len)],
            v: &v[3 * first..3 * (first + len)],
            hit,
            protected: protected_radius,
            first,
        };
        fill_assessments(&mut part, pairs)
    };
    on_threads(threads, || {
        split_fill(
            slices,
            0,
            n,
            &|p: AssessSlices<'_>, mid| p.split_at(mid),
            &fill,
        )
    })?;
    Ok(out)
}

/// The commands of N pairs, one column per quantity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CommandColumns {
    /// Command status code ([`COMMAND_STATUS_NAMES`]).
    pub status: Vec<u8>,
    /// Commanded rate u = k_CA·ξ \[32\], rad/s, capped at `max_turn_rate`.
    pub rate: Vec<f64>,
    /// k_CA·ξ exceeded `max_turn_rate`.
    pub saturated: Vec<bool>,
    /// Unit axis n of the evasion plane \[31\], (N, 3) row-major.
    pub axis: Vec<f64>,
    /// Acceleration to add to the own velocity \[30\]\[34\]\[35\], units/s²,
    /// (N, 3) row-major.
    pub acceleration: Vec<f64>,
    /// Rate at which the acceleration turns the relative velocity, rad/s.
    pub delivered_rate: Vec<f64>,
    /// Threat state ξ \[29\] of the screen, rad/s.
    pub threat_state: Vec<f64>,
}

impl CommandColumns {
    fn zeros(n: usize) -> Self {
        Self {
            status: advised(vec![0; n]),
            rate: advised(vec![0.0; n]),
            saturated: advised(vec![false; n]),
            axis: advised(vec![0.0; 3 * n]),
            acceleration: advised(vec![0.0; 3 * n]),
            delivered_rate: advised(vec![0.0; n]),
            threat_state: advised(vec![0.0; n]),
        }
    }

    /// Appends one command.
    pub fn push(&mut self, c: &Command) {
        self.status.push(command_status_code(c.status));
        self.rate.push(c.rate);
        self.saturated.push(c.saturated);
        self.axis.extend([c.axis.x, c.axis.y, c.axis.z]);
        self.acceleration
            .extend([c.acceleration.x, c.acceleration.y, c.acceleration.z]);
        self.delivered_rate.push(c.delivered_rate);
        self.threat_state.push(c.threat_state);
    }

    fn slices(&mut self) -> CommandSlices<'_> {
        CommandSlices {
            status: &mut self.status,
            rate: &mut self.rate,
            saturated: &mut self.saturated,
            axis: &mut self.axis,
            acceleration: &mut self.acceleration,
            delivered_rate: &mut self.delivered_rate,
            threat_state: &mut self.threat_state,
        }
    }
}

/// Mutable windows on the command columns, split for threads.
struct CommandSlices<'a> {
    status: &'a mut [u8],
    rate: &'a mut [f64],
    saturated: &'a mut [bool],
    axis: &'a mut [f64],
    acceleration: &'a mut [f64],
    delivered_rate: &'a mut [f64],
    threat_state: &'a mut [f64],
}

impl CommandSlices<'_> {
    fn len(&self) -> usize {
        self.status.len()
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (s0, s1) = self.status.split_at_mut(mid);
        let (r0, r1) = self.rate.split_at_mut(mid);
        let (b0, b1) = self.saturated.split_at_mut(mid);
        let (a0, a1) = self.axis.split_at_mut(3 * mid);
        let (c0, c1) = self.acceleration.split_at_mut(3 * mid);
        let (d0, d1) = self.delivered_rate.split_at_mut(mid);
        let (x0, x1) = self.threat_state.split_at_mut(mid);
        (
            CommandSlices {
                status: s0,
                rate: r0,
                saturated: b0,
                axis: a0,
                acceleration: c0,
                delivered_rate: d0,
                threat_state: x0,
            },
            CommandSlices {
                status: s1,
                rate: r1,
                saturated: b1,
                axis: a1,
                acceleration: c1,
                delivered_rate: d1,
                threat_state: x1,
            },
        )
    }

    #[inline(always)]
    fn set(&mut self, i: usize, c: &Command) {
        self.status[i] = command_status_code(c.status);
        self.rate[i] = c.rate;
        self.saturated[i] = c.saturated;
        self.axis[3 * i..3 * i + 3].copy_from_slice(&[c.axis.x, c.axis.y, c.axis.z]);
        self.acceleration[3 * i..3 * i + 3].copy_from_slice(&[
            c.acceleration.x,
            c.acceleration.y,
            c.acceleration.z,
        ]);
        self.delivered_rate[i] = c.delivered_rate;
        self.threat_state[i] = c.threat_state;
    }
}

/// Commands for N pairs under `law`; `own_velocity` (N, 3) or None (then
/// v, which relative actuation does not use); on `threads` threads (None:
/// one per core). Element i is [`command_one`] of pair i.
pub fn command_batch(
    law: &Law,
    r: &[f64],
    v: &[f64],
    own_velocity: Option<&[f64]>,
    protected_radius: Radii<'_>,
    hit_radius: Option<Radii<'_>>,
    threads: Option<usize>,
) -> Result<CommandColumns, ShapeError> {
    let hit = hit_radius.unwrap_or(protected_radius);
    let n = check_shapes(
        r,
        v,
        &[("protected_radius", protected_radius), ("hit_radius", hit)],
        own_velocity.map(|o| ("own_velocity", o)),
    )?;
    let own = own_velocity.unwrap_or(v);
    let mut out = CommandColumns::zeros(n);
    let slices = out.slices();
    let fill = |first: usize, mut part: CommandSlices<'_>| {
        for k in 0..part.len() {
            let i = first + k;
            part.set(
                k,
                &command_one(
                    law,
                    vec_at(r, i),
                    vec_at(v, i),
                    vec_at(own, i),
                    hit.at(i),
                    protected_radius.at(i),
                ),
            );
        }
    };
    on_threads(threads, || {
        split_fill(
            slices,
            0,
            n,
            &|p: CommandSlices<'_>, mid| p.split_at(mid),
            &fill,
        )
    })?;
    Ok(out)
}

/// The robust commands of N pairs (MODEL §9): the command columns and what
/// each command was made from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobustColumns {
    /// The commands, as for the paper's law.
    pub command: CommandColumns,
    /// Margin m beyond R the law aimed at, units.
    pub margin: Vec<f64>,
    /// Radius aimed at, (R + m)·(1 + h) when engaged, units.
    pub aim_radius: Vec<f64>,
    /// Time to closest approach, s (+∞ when not closing).
    pub time_to_cpa: Vec<f64>,
    /// Time to collide with the aim sphere on the straight line, s.
    pub time_to_collide: Vec<f64>,
    /// Time the vehicle needs to open the miss to the aim radius, s.
    pub time_needed: Vec<f64>,
    /// The plane turned in (0 the reference plane, k its k-th rotation
    /// about v).
    pub plane: Vec<u64>,
}

impl RobustColumns {
    /// Appends one robust command.
    pub fn push(&mut self, c: &RobustCommand) {
        self.command.push(&c.command);
        self.margin.push(c.margin);
        self.aim_radius.push(c.aim_radius);
        self.time_to_cpa.push(c.time_to_cpa);
        self.time_to_collide.push(c.time_to_collide);
        self.time_needed.push(c.time_needed);
        self.plane.push(u64::from(c.plane));
    }
}

/// What the robust law is told of each pair beyond its state: the
/// tracker's covariance of r and of v ((N, 3, 3) row-major each, or None:
/// no uncertainty term) and whether the law was engaged with it at the last
/// accepted instant (None: never).
#[derive(Clone, Copy, Debug, Default)]
pub struct RobustInputs<'a> {
    /// Relative position covariances, 9 numbers per pair.
    pub position_covariance: Option<&'a [f64]>,
    /// Relative velocity covariances, 9 numbers per pair.
    pub velocity_covariance: Option<&'a [f64]>,
    /// Engaged at the last accepted instant, one per pair.
    pub engaged: Option<&'a [bool]>,
    /// The tracker's process noise q, m²/s³, for every pair
    /// ([`Covariance::process_noise`]; 0 for none).
    pub process_noise: f64,
}

fn matrix_at(x: &[f64], i: usize) -> [[f64; 3]; 3] {
    let m = &x[9 * i..9 * i + 9];
    [[m[0], m[1], m[2]], [m[3], m[4], m[5]], [m[6], m[7], m[8]]]
}

/// The robust command of one relative state: `options` with the law's
/// clearance set to R − (r_A + r_B) of this pair, the vehicle's
/// `capability`, the tracker's `uncertainty` and the `memory` of the pair;
/// [`RobustLaw::command_relative`], which checks the input as
/// [`command_one`] does; R below the hit radius is refused the same way
/// (no margin, infinite times).
#[allow(clippy::too_many_arguments)]
pub fn robust_one(
    options: &RobustOptions,
    capability: &Capability,
    r: DVec3,
    v: DVec3,
    own_velocity: DVec3,
    hit_radius: f64,
    protected_radius: f64,
    uncertainty: Option<&Covariance>,
    memory: Memory,
) -> RobustCommand {
    let law = law_for(options, protected_radius - hit_radius);
    robust_with(
        law.as_ref(),
        capability,
        r,
        v,
        own_velocity,
        hit_radius,
        protected_radius,
        uncertainty,
        memory,
    )
}

/// `options` with the law's clearance set to `clearance`, checked; `None`
/// when the clearance is refused (R below the hit radius, or not finite).
fn law_for(options: &RobustOptions, clearance: f64) -> Option<RobustLaw> {
    let mut o = *options;
    o.law.clearance = clearance;
    RobustLaw::new(o).ok()
}

/// [`robust_one`] with the pair's law already built (`None`: its clearance
/// was refused).
#[allow(clippy::too_many_arguments)]
fn robust_with(
    law: Option<&RobustLaw>,
    capability: &Capability,
    r: DVec3,
    v: DVec3,
    own_velocity: DVec3,
    hit_radius: f64,
    protected_radius: f64,
    uncertainty: Option<&Covariance>,
    memory: Memory,
) -> RobustCommand {
    match law {
        // The core checks the state, the hit radius and the own velocity.
        Some(law) => law.command_relative(
            r,
            v,
            own_velocity,
            hit_radius,
            uncertainty,
            capability,
            memory,
        ),
        // R below the hit radius, or not finite: refused as the core
        // refuses an input (no margin, no time).
        None => {
            let s = screen_one(r, v, hit_radius, protected_radius);
            let reason = match s.status {
                ThreatStatus::InvalidInput(reason) => reason,
                _ => InvalidInput::BadClearance,
            };
            RobustCommand {
                command: Command {
                    status: CommandStatus::InvalidInput(reason),
                    rate: 0.0,
                    saturated: false,
                    axis: DVec3::ZERO,
                    acceleration: DVec3::ZERO,
                    delivered_rate: 0.0,
                    threat_state: s.threat_state,
                },
                margin: 0.0,
                aim_radius: protected_radius,
                time_to_cpa: f64::INFINITY,
                time_to_collide: f64::INFINITY,
                time_needed: 0.0,
                plane: 0,
            }
        }
    }
}

/// Robust commands for N pairs (see [`robust_one`]); the arguments as for
/// [`command_batch`], with the robust `options` (checked by the caller),
/// the vehicle's `capability` and the per-pair [`RobustInputs`].
#[allow(clippy::too_many_arguments)]
pub fn robust_batch(
    options: &RobustOptions,
    capability: &Capability,
    r: &[f64],
    v: &[f64],
    own_velocity: Option<&[f64]>,
    protected_radius: Radii<'_>,
    hit_radius: Option<Radii<'_>>,
    inputs: RobustInputs<'_>,
    threads: Option<usize>,
) -> Result<RobustColumns, ShapeError> {
    use rayon::prelude::*;
    let hit = hit_radius.unwrap_or(protected_radius);
    let n = check_shapes(
        r,
        v,
        &[("protected_radius", protected_radius), ("hit_radius", hit)],
        own_velocity.map(|o| ("own_velocity", o)),
    )?;
    for (name, m) in [
        ("position_covariance", inputs.position_covariance),
        ("velocity_covariance", inputs.velocity_covariance),
    ] {
        if m.is_some_and(|m| m.len() != 9 * n) {
            return Err(ShapeError(format!(
                "{name} must have shape (N, 3, 3) with N = {n}"
            )));
        }
    }
    if inputs.engaged.is_some_and(|e| e.len() != n) {
        return Err(ShapeError(format!("engaged must be N = {n} booleans")));
    }
    let own = own_velocity.unwrap_or(v);
    let zero = [[0.0; 3]; 3];
    let one = |cache: &mut Option<(f64, Option<RobustLaw>)>, i: usize| {
        let uncertainty = match (inputs.position_covariance, inputs.velocity_covariance) {
            (None, None) if inputs.process_noise == 0.0 => None,
            (p, q) => Some(Covariance {
                position: p.map_or(zero, |p| matrix_at(p, i)),
                velocity: q.map_or(zero, |q| matrix_at(q, i)),
                process_noise: inputs.process_noise,
            }),
        };
        let memory = Memory {
            engaged: inputs.engaged.is_some_and(|e| e[i]),
        };
        // The law of this pair's clearance, built again only when the
        // clearance changes (once per thread with one radius for all).
        let (hit_i, protected_i) = (hit.at(i), protected_radius.at(i));
        let clearance = protected_i - hit_i;
        if cache
            .as_ref()
            .is_none_or(|(c, _)| c.to_bits() != clearance.to_bits())
        {
            *cache = Some((clearance, law_for(options, clearance)));
        }
        let law = cache.as_ref().and_then(|(_, l)| l.as_ref());
        robust_with(
            law,
            capability,
            vec_at(r, i),
            vec_at(v, i),
            vec_at(own, i),
            hit_i,
            protected_i,
            uncertainty.as_ref(),
            memory,
        )
    };
    let commands: Vec<RobustCommand> = on_threads(threads, || {
        (0..n)
            .into_par_iter()
            .with_min_len(GRAIN)
            .map_init(|| None, one)
            .collect()
    })?;
    let mut out = RobustColumns::default();
    for c in &commands {
        out.push(c);
    }
    Ok(out)
}

/// The robust options around the paper's `law` options, with the pieces
/// of a campaign file's `[cts]` table (its gain and zone are the law's, so
/// not read here) and the delay τ between a measurement and the command
/// acting on it, s; checked: the error names the option.
pub fn robust_options(
    law: &LawOptions,
    settings: &evade_campaign::config::CtsSettings,
    delay_s: f64,
) -> Result<RobustOptions, String> {
    let o = settings.robust(*law, delay_s);
    o.validate().map_err(|e| e.to_string())?;
    Ok(o)
}

/// What the vehicle can deliver: a preset's limits (`multirotor`,
/// `fixed-wing`) or six numbers (max_acceleration, max_turn_rate,
/// min_speed, max_speed, max_climb_rate, max_descent_rate), checked as
/// scenario files check them: the error names the limit.
pub fn capability_from(
    preset: Option<&str>,
    numbers: Option<[f64; 6]>,
) -> Result<Capability, String> {
    use evade_sim::{Preset, VehicleLimits};
    let limits = match (preset, numbers) {
        (Some(name), None) => Preset::from_name(name)
            .ok_or_else(|| {
                format!(
                    "limits: expected multirotor, fixed-wing or a dict of limits, found {name:?}"
                )
            })?
            .limits(),
        (None, Some([a, t, lo, hi, up, down])) => VehicleLimits {
            max_acceleration: a,
            max_turn_rate: t,
            min_speed: lo,
            max_speed: hi,
            max_climb_rate: up,
            max_descent_rate: down,
        },
        (None, None) => return Ok(Capability::UNLIMITED),
        (Some(_), Some(_)) => return Err("limits: a preset name or numbers, not both".into()),
    };
    limits
        .validate()
        .map_err(|(field, message)| format!("limits.{field} {message}"))?;
    Ok(evade_sim::methods::capability(Some(&limits)))
}

/// The law's options from their names as scenario files spell them
/// (`actuation`: relative, gyroscopic, speed-preserving;
/// `degenerate_turn`: right, left, climb, descend), checked: the error names
/// the option.
#[allow(clippy::too_many_arguments)]
pub fn law_from(
    gain: f64,
    zone_factor: f64,
    zone_radius: Option<f64>,
    actuation: &str,
    min_efficiency: f64,
    degenerate_turn: &str,
    max_turn_rate: f64,
    pole_margin: f64,
) -> Result<Law, String> {
    let actuation = match actuation {
        "relative" => Actuation::Relative,
        "gyroscopic" => Actuation::Gyroscopic,
        "speed-preserving" => Actuation::SpeedPreserving { min_efficiency },
        other => {
            return Err(format!(
                "actuation: expected relative, gyroscopic or speed-preserving, found {other:?}"
            ))
        }
    };
    let degenerate_turn = match degenerate_turn {
        "right" => DegenerateTurn::Right,
        "left" => DegenerateTurn::Left,
        "climb" => DegenerateTurn::Climb,
        "descend" => DegenerateTurn::Descend,
        other => {
            return Err(format!(
                "degenerate_turn: expected right, left, climb or descend, found {other:?}"
            ))
        }
    };
    let options = LawOptions {
        gain,
        zone: match zone_radius {
            Some(r) => EvasionZone::Radius(r),
            None => EvasionZone::ProtectedMultiple(zone_factor),
        },
        actuation,
        degenerate_turn,
        max_turn_rate,
        pole_margin,
        ..LawOptions::default()
    };
    Law::new(options).map_err(|e: OptionError| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use evade_campaign::config::CtsSettings;
    use evade_core::{assess, Body};
    use proptest::prelude::*;

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits()
    }

    fn same_assessment(a: &Assessment, b: &Assessment) -> bool {
        let (s, t) = (&a.screen, &b.screen);
        s.status == t.status
            && same(s.relative.distance, t.relative.distance)
            && same(s.relative.speed, t.relative.speed)
            && same(s.relative.radial_speed, t.relative.radial_speed)
            && same(s.relative.tangential_speed, t.relative.tangential_speed)
            && same(s.time_to_collide_s, t.time_to_collide_s)
            && same(s.miss_distance, t.miss_distance)
            && same(s.threat_state, t.threat_state)
            && same(a.encounter_angle, b.encounter_angle)
            && same(a.miss_angle, b.miss_angle)
            && same(a.to_evade_angle, b.to_evade_angle)
    }

    /// The robust margin without a covariance is the delay term alone:
    /// case 7 at t = 0 (r = (−5, −100, 0), v = (0, 12, 0), R = 25),
    /// τ = 0.1 s: v_t = |r × v|/d = 60/√10025 = 0.599251…, m = v_t·τ =
    /// 0.05992514… (MODEL §9); engaged, the aim is (R + m)·1.1.
    #[test]
    fn robust_margin_of_case7_by_hand() {
        let r = [-5.0, -100.0, 0.0, -5.0, -100.0, 0.0];
        let v = [0.0, 12.0, 0.0, 0.0, 12.0, 0.0];
        let law = law_from(1.0, 2.0, Some(150.0), "relative", 0.1, "right", 100.0, 1e-6).unwrap();
        let options = robust_options(law.options(), &CtsSettings::default(), 0.1).unwrap();
        let engaged = [false, true];
        let inputs = RobustInputs {
            engaged: Some(&engaged),
            ..RobustInputs::default()
        };
        let c = robust_batch(
            &options,
            &Capability::UNLIMITED,
            &r,
            &v,
            None,
            Radii::One(25.0),
            Some(Radii::One(20.0)),
            inputs,
            None,
        )
        .unwrap();
        let m = 0.059_925_140_332_670_7;
        assert!((c.margin[0] - m).abs() < 1e-15, "{}", c.margin[0]);
        assert!((c.aim_radius[0] - (25.0 + m)).abs() < 1e-12);
        assert!((c.aim_radius[1] - (25.0 + m) * 1.1).abs() < 1e-12);
        // t_cpa = −r·v/|v|² = 1200/144.
        assert!((c.time_to_cpa[0] - 1200.0 / 144.0).abs() < 1e-12);
    }

    #[test]
    fn robust_options_and_limits_name_what_they_refuse() {
        let law = law_from(1.0, 2.0, None, "relative", 0.1, "right", 100.0, 1e-6).unwrap();
        let bad = CtsSettings {
            activation_factor: 0.5,
            ..CtsSettings::default()
        };
        let e = robust_options(law.options(), &bad, 0.0).unwrap_err();
        assert!(e.contains("activation_factor"), "{e}");
        let e = capability_from(Some("helicopter"), None).unwrap_err();
        assert!(e.contains("limits") && e.contains("helicopter"), "{e}");
        let e = capability_from(None, Some([5.0, -1.0, 0.0, 15.0, 5.0, 3.0])).unwrap_err();
        assert!(e.contains("limits.max_turn_rate"), "{e}");
    }

    /// Paper case 7 at t = 0 by hand (as in evade-core's threat tests):
    /// r = (−5, −100, 0), v = (0, 12, 0), R = 25, hit radius 20:
    /// d = √10025, ETC = 6.268230792…, ψ = 0.049958395…, ψ_miss =
    /// 0.252358123…, y = 5, ξ = 12·20/(d·(d − 25)) = 0.031906929….
    #[test]
    fn case7_initial_state_by_hand() {
        let r = [-5.0, -100.0, 0.0];
        let v = [0.0, 12.0, 0.0];
        let c = assess_batch(&r, &v, Radii::One(25.0), Some(Radii::One(20.0)), None).unwrap();
        assert_eq!(THREAT_STATUS_NAMES[c.status[0] as usize], "threat");
        assert!(c.threat[0]);
        assert!((c.distance[0] - 10025f64.sqrt()).abs() < 1e-12);
        assert!((c.time_to_collide[0] - 6.268_230_792_239_5).abs() < 1e-11);
        assert!((c.encounter_angle[0] - 0.049_958_395_721_94).abs() < 1e-13);
        assert!((c.miss_angle[0] - 0.252_358_123_816_45).abs() < 1e-13);
        assert!((c.miss_distance[0] - 5.0).abs() < 1e-12);
        assert!((c.threat_state[0] - 0.031_906_929_822_62).abs() < 1e-14);
    }

    #[test]
    fn refusals_follow_the_core() {
        let nan = f64::NAN;
        let c = assess_batch(
            &[nan, 0.0, 0.0, 100.0, 0.0, 0.0, 100.0, 0.0, 0.0],
            &[0.0, 0.0, 0.0, -1.0, 0.0, 0.0, -1.0, 0.0, 0.0],
            Radii::Each(&[25.0, -1.0, 10.0]),
            Some(Radii::Each(&[20.0, 20.0, 20.0])),
            None,
        )
        .unwrap();
        assert_eq!(c.status, vec![0, 0, 0]);
        assert!(c.distance.iter().all(|d| d.is_nan()));
        assert_eq!(c.threat_state, vec![0.0; 3]);
        let s = screen_one(DVec3::X * 100.0, -DVec3::X, 20.0, 10.0);
        assert_eq!(
            s.status,
            ThreatStatus::InvalidInput(InvalidInput::BadClearance)
        );
        let s = screen_one(DVec3::X * 100.0, -DVec3::X, 0.0, 10.0);
        assert_eq!(
            s.status,
            ThreatStatus::InvalidInput(InvalidInput::BadRadius)
        );
    }

    #[test]
    fn shapes_are_checked() {
        let e = assess_batch(&[1.0, 2.0], &[1.0, 2.0], Radii::One(1.0), None, None).unwrap_err();
        assert!(e.0.contains("(N, 3)"), "{e}");
        let e = assess_batch(&[1.0, 2.0, 3.0], &[1.0], Radii::One(1.0), None, None).unwrap_err();
        assert!(e.0.starts_with("v "), "{e}");
        let e = assess_batch(
            &[1.0, 2.0, 3.0],
            &[1.0; 3],
            Radii::Each(&[1.0, 2.0]),
            None,
            None,
        )
        .unwrap_err();
        assert!(e.0.starts_with("protected_radius"), "{e}");
    }

    #[test]
    fn options_are_named() {
        let e = law_from(1.0, 2.0, None, "relative", 0.1, "right", -1.0, 1e-6).unwrap_err();
        assert!(e.contains("max_turn_rate"), "{e}");
        let e = law_from(1.0, 2.0, None, "sideways", 0.1, "right", 1.0, 1e-6).unwrap_err();
        assert!(e.starts_with("actuation"), "{e}");
        let e = law_from(1.0, 2.0, None, "relative", 0.1, "up", 1.0, 1e-6).unwrap_err();
        assert!(e.starts_with("degenerate_turn"), "{e}");
    }

    /// Split between threads or not, a batch is the same to the bit.
    #[test]
    fn threads_do_not_change_results() {
        let n = 5 * GRAIN + 17;
        let r: Vec<f64> = (0..3 * n)
            .map(|k| ((k * 7919) % 401) as f64 - 200.0)
            .collect();
        let v: Vec<f64> = (0..3 * n)
            .map(|k| ((k * 104_729) % 41) as f64 - 20.0)
            .collect();
        let one = assess_batch(&r, &v, Radii::One(25.0), None, Some(1)).unwrap();
        for t in [None, Some(2), Some(3)] {
            assert_eq!(
                assess_batch(&r, &v, Radii::One(25.0), None, t).unwrap(),
                one.clone()
            );
        }
        let mut serial = AssessColumns::default();
        for i in 0..n {
            serial.push(&assess_one(vec_at(&r, i), vec_at(&v, i), 25.0, 25.0));
        }
        let bits = |x: &[f64]| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&serial.threat_state), bits(&one.threat_state));
        assert_eq!(bits(&serial.encounter_angle), bits(&one.encounter_angle));
        assert_eq!(serial.status, one.status);
        let law = law_from(1.0, 2.0, None, "relative", 0.1, "right", 100.0, 1e-6).unwrap();
        let c1 = command_batch(&law, &r, &v, None, Radii::One(25.0), None, Some(1)).unwrap();
        let c2 = command_batch(&law, &r, &v, None, Radii::One(25.0), None, Some(2)).unwrap();
        assert_eq!(bits(&c1.acceleration), bits(&c2.acceleration));
        assert_eq!(c1.status, c2.status);
        assert!(assess_batch(&r, &v, Radii::One(25.0), None, Some(0)).is_err());
    }

    /// The three compilations of the block loop (the default target, AVX2
    /// and AVX-512F, each where this CPU has it) give the same bits as the
    /// scalar `assess_one`, on pairs of every kind and a short last block.
    #[test]
    fn every_compilation_of_the_lanes_gives_the_scalar_bits() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = move || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let n = 16 * 40 + 7;
        let mut r: Vec<f64> = (0..3 * n).map(|_| 150.0 * next()).collect();
        let mut v: Vec<f64> = (0..3 * n).map(|_| 20.0 * next()).collect();
        let hit: Vec<f64> = (0..n).map(|_| 15.0 + 5.0 * next()).collect();
        let mut protected: Vec<f64> = hit.iter().map(|h| h + 5.0).collect();
        for k in 0..n / 10 {
            let i = 10 * k;
            match k % 7 {
                0 => r[3 * i..3 * i + 3].copy_from_slice(&[0.0; 3]),
                1 => v[3 * i..3 * i + 3].copy_from_slice(&[0.0; 3]),
                2 => {
                    for c in 0..3 {
                        v[3 * i + c] = -0.1 * r[3 * i + c];
                    }
                }
                3 => r[3 * i] = f64::NAN,
                4 => v[3 * i + 2] = f64::INFINITY,
                5 => protected[i] = -1.0,
                _ => r[3 * i + 1] = 1e300,
            }
        }
        let mut want = AssessColumns::default();
        for i in 0..n {
            want.push(&assess_one(
                vec_at(&r, i),
                vec_at(&v, i),
                hit[i],
                protected[i],
            ));
        }
        let pairs = PairsIn {
            r: &r,
            v: &v,
            hit: Radii::Each(&hit),
            protected: Radii::Each(&protected),
            first: 0,
        };
        let mut builds: Vec<(&str, AssessColumns)> = Vec::new();
        let mut base = AssessColumns::zeros(n);
        fill_assessments_lanes(&mut base.slices(), pairs);
        builds.push(("default target", base));
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                let mut c = AssessColumns::zeros(n);
                // SAFETY: the CPU has AVX2 (checked just above).
                #[allow(unsafe_code)]
                unsafe {
                    fill_assessments_avx2(&mut c.slices(), pairs)
                };
                builds.push(("AVX2", c));
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                let mut c = AssessColumns::zeros(n);
                // SAFETY: the CPU has AVX-512F (checked just above).
                #[allow(unsafe_code)]
                unsafe {
                    fill_assessments_avx512(&mut c.slices(), pairs)
                };
                builds.push(("AVX-512F", c));
            }
        }
        for (name, mut got) in builds {
            assert_eq!(got.status, want.status, "{name}");
            assert_eq!(got.threat, want.threat, "{name}");
            let mut w = want.clone();
            for (col, (a, b)) in got.slices().f.iter().zip(w.slices().f.iter()).enumerate() {
                for (i, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                    assert_eq!(x.to_bits(), y.to_bits(), "{name}: column {col}, pair {i}");
                }
            }
        }
    }

    fn component() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -200.0..200.0f64,
            1 => Just(0.0),
            1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e-13)],
        ]
    }

    proptest! {
        /// Each element of a batch is, to the bit, the core's `assess` of two
        /// bodies (A at r with velocity v, B at rest at the origin, radii
        /// 10 + 10, clearance 5: R = 25 exactly) and the core's
        /// `Law::command` of them.
        #[test]
        fn batch_equals_the_core_per_pair(
            pairs in proptest::collection::vec(
                (component(), component(), component(), component(), component(), component()),
                1..40,
            ),
            gain in 0.0..20.0f64,
        ) {
            let r: Vec<f64> = pairs.iter().flat_map(|p| [p.0, p.1, p.2]).collect();
            let v: Vec<f64> = pairs.iter().flat_map(|p| [p.3, p.4, p.5]).collect();
            let got = assess_batch(&r, &v, Radii::One(25.0), Some(Radii::One(20.0)), Some(1)).unwrap();
            let law = law_from(gain, 2.0, None, "relative", 0.1, "right", 100.0, 1e-6).unwrap();
            let law_core = Law::new(LawOptions { clearance: 5.0, ..*law.options() }).unwrap();
            let cmd = command_batch(&law, &r, &v, None, Radii::One(25.0), Some(Radii::One(20.0)), Some(1)).unwrap();
            for i in 0..pairs.len() {
                let own = Body::new(vec_at(&r, i), vec_at(&v, i), 10.0);
                let intruder = Body::new(DVec3::ZERO, DVec3::ZERO, 10.0);
                let want = assess(&own, &intruder, 5.0);
                let mut one = AssessColumns::default();
                one.push(&want);
                prop_assert!(same_assessment(&assess_one(vec_at(&r, i), vec_at(&v, i), 20.0, 25.0), &want));
                prop_assert_eq!(got.status[i], one.status[0]);
                prop_assert!(same(got.threat_state[i], one.threat_state[0]));
                prop_assert!(same(got.encounter_angle[i], one.encounter_angle[0]));
                let c = law_core.command(&own, &intruder);
                let mut one = CommandColumns::default();
                one.push(&c);
                prop_assert_eq!(cmd.status[i], one.status[0]);
                prop_assert!(same(cmd.rate[i], one.rate[0]));
                for k in 0..3 {
                    prop_assert!(same(cmd.acceleration[3 * i + k], one.acceleration[k]));
                    prop_assert!(same(cmd.axis[3 * i + k], one.axis[k]));
                }
                prop_assert!(same(cmd.threat_state[i], one.threat_state[0]));
            }
        }

        /// Every column of an assessment batch with one radius per pair
        /// (some refused), of any length (whole blocks of lanes, a short
        /// last one, parts split between threads) is, to the bit, the
        /// scalar `assess_one` of that pair.
        #[test]
        fn lanes_batch_equals_assess_one_in_every_column(
            pairs in proptest::collection::vec(
                (component(), component(), component(), component(), component(), component(),
                 prop_oneof![8 => 5.0..30.0f64, 1 => Just(-1.0), 1 => Just(f64::INFINITY)],
                 0.0..20.0f64),
                1..70,
            ),
            threads in 1usize..3,
        ) {
            let r: Vec<f64> = pairs.iter().flat_map(|p| [p.0, p.1, p.2]).collect();
            let v: Vec<f64> = pairs.iter().flat_map(|p| [p.3, p.4, p.5]).collect();
            let hit: Vec<f64> = pairs.iter().map(|p| p.6).collect();
            let protected: Vec<f64> = pairs.iter().map(|p| p.6 + p.7).collect();
            let got = assess_batch(&r, &v, Radii::Each(&protected), Some(Radii::Each(&hit)), Some(threads)).unwrap();
            let mut want = AssessColumns::default();
            for i in 0..pairs.len() {
                want.push(&assess_one(vec_at(&r, i), vec_at(&v, i), hit[i], protected[i]));
            }
            prop_assert_eq!(&got.status, &want.status);
            prop_assert_eq!(&got.threat, &want.threat);
            let (mut g, mut w) = (got.clone(), want.clone());
            for (a, b) in g.slices().f.iter().zip(w.slices().f.iter()) {
                for (x, y) in a.iter().zip(b.iter()) {
                    prop_assert!(same(*x, *y), "{} vs {}", x, y);
                }
            }
        }

        /// Each element of a robust batch is, to the bit, the core's
        /// `RobustLaw::command` of two bodies (A at r with velocity v, B at
        /// rest at the origin, radii 10 + 10, clearance 5: R = 25), with the
        /// multirotor's limits, a covariance per pair and the engaged flag,
        /// on two threads.
        #[test]
        fn robust_batch_equals_the_core_per_pair(
            pairs in proptest::collection::vec(
                (component(), component(), component(), component(), component(), component(),
                 0.0..30.0f64, any::<bool>()),
                1..40,
            ),
            floor in 0.0..5.0f64,
        ) {
            let r: Vec<f64> = pairs.iter().flat_map(|p| [p.0, p.1, p.2]).collect();
            let v: Vec<f64> = pairs.iter().flat_map(|p| [p.3, p.4, p.5]).collect();
            // A diagonal position covariance σ² per pair, velocity σ²/100.
            let pc: Vec<f64> = pairs.iter().flat_map(|p| [p.6, 0.0, 0.0, 0.0, p.6, 0.0, 0.0, 0.0, p.6]).collect();
            let vc: Vec<f64> = pc.iter().map(|x| x / 100.0).collect();
            let engaged: Vec<bool> = pairs.iter().map(|p| p.7).collect();
            let law = law_from(2.0, 2.0, Some(150.0), "relative", 0.1, "right", 100.0, 1e-6).unwrap();
            let settings = CtsSettings { margin_floor: floor, ..CtsSettings::default() };
            let options = robust_options(law.options(), &settings, 0.1).unwrap();
            let cap = capability_from(Some("multirotor"), None).unwrap();
            let inputs = RobustInputs {
                position_covariance: Some(&pc),
                velocity_covariance: Some(&vc),
                engaged: Some(&engaged),
                process_noise: 0.0,
            };
            let got = robust_batch(&options, &cap, &r, &v, None, Radii::One(25.0), Some(Radii::One(20.0)), inputs, Some(2)).unwrap();
            let core = RobustLaw::new(RobustOptions { law: LawOptions { clearance: 5.0, ..options.law }, ..options }).unwrap();
            for (i, p) in pairs.iter().enumerate() {
                let own = Body::new(vec_at(&r, i), vec_at(&v, i), 10.0);
                let intruder = Body::new(DVec3::ZERO, DVec3::ZERO, 10.0);
                let cov = Covariance { position: matrix_at(&pc, i), velocity: matrix_at(&vc, i), process_noise: 0.0 };
                let want = core.command(&own, &intruder, Some(&cov), &cap, Memory { engaged: p.7 });
                let mut one = RobustColumns::default();
                one.push(&want);
                prop_assert_eq!(got.command.status[i], one.command.status[0]);
                prop_assert!(same(got.command.rate[i], one.command.rate[0]));
                for k in 0..3 {
                    prop_assert!(same(got.command.acceleration[3 * i + k], one.command.acceleration[k]));
                    prop_assert!(same(got.command.axis[3 * i + k], one.command.axis[k]));
                }
                prop_assert!(same(got.margin[i], one.margin[0]));
                prop_assert!(same(got.aim_radius[i], one.aim_radius[0]));
                prop_assert!(same(got.time_needed[i], one.time_needed[0]));
                prop_assert!(same(got.time_to_collide[i], one.time_to_collide[0]));
                prop_assert_eq!(got.plane[i], one.plane[0]);
            }
        }
    }
}
