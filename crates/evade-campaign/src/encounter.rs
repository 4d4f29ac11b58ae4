//! The seeded encounter generator: two vehicles whose unequipped (straight
//! line) closest point of approach is designed first, then back-propagated to
//! the start. The distributions are described in the crate README.

use crate::config::{Campaign, EncounterModel};
use evade_core::DVec3;
use evade_sim::rng::{encounter_seed, SplitMix64};
use std::f64::consts::{PI, TAU};

pub use evade_sim::guidance::Manoeuvre;

/// One encounter of two vehicles, A (the ownship) and B (the intruder).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encounter {
    /// Index in the campaign.
    pub index: u64,
    /// Importance weight prior/proposal (1 without importance sampling).
    pub weight: f64,
    /// Designed unequipped miss distance |r_cpa|, m.
    pub miss_distance: f64,
    /// Horizontal component of the designed miss vector, m (≥ 0).
    pub horizontal_miss: f64,
    /// Vertical component of the designed miss vector, m (A above B > 0).
    pub vertical_miss: f64,
    /// Intruder heading relative to the ownship's, deg in [0, 360)
    /// (180 = opposite directions, clockwise from above).
    pub relative_heading_deg: f64,
    /// Bearing of the relative velocity v_A − v_B from the ownship's heading,
    /// deg in [0, 360), clockwise: where the intruder is seen coming from
    /// (0 = dead ahead).
    pub approach_bearing_deg: f64,
    /// Elevation of the relative velocity, deg in [−90, 90].
    pub approach_elevation_deg: f64,
    /// Time from the start to the designed closest point of approach, s.
    pub time_to_cpa: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Ownship position at the start, m.
    pub own_position: DVec3,
    /// Ownship velocity at the start, m/s.
    pub own_velocity: DVec3,
    /// Intruder position at the start, m.
    pub intruder_position: DVec3,
    /// Intruder velocity at the start, m/s.
    pub intruder_velocity: DVec3,
    /// The intruder's manoeuvre, if any.
    pub manoeuvre: Option<Manoeuvre>,
}

impl Encounter {
    /// Relative speed |v_A − v_B| at the start, m/s.
    pub fn relative_speed(&self) -> f64 {
        (self.own_velocity - self.intruder_velocity).length()
    }
}

/// Encounter `index` of `campaign` (its seed, model and protected radius).
pub fn generate(campaign: &Campaign, index: u64) -> Encounter {
    generate_with(
        &campaign.encounter,
        campaign.protected_radius(),
        campaign.seed,
        index,
    )
}

/// Encounter `index` of a campaign seeded with `seed`, drawn from `model` for
/// protected radius `protected_radius`.
pub fn generate_with(
    model: &EncounterModel,
    protected_radius: f64,
    seed: u64,
    index: u64,
) -> Encounter {
    let mut rng = SplitMix64::new(encounter_seed(seed, index));
    let m = model;
    let draw = |rng: &mut SplitMix64, r: [f64; 2]| rng.range(r[0], r[1]);
    // Velocities: ownship heading north, the intruder's heading uniform.
    let mut tries = 0;
    let (v_a, v_b, chi) = loop {
        let s_a = draw(&mut rng, m.own_speed);
        let w_a = draw(&mut rng, m.own_vertical_rate);
        let s_b = draw(&mut rng, m.intruder_speed);
        let w_b = draw(&mut rng, m.intruder_vertical_rate);
        let mut chi = rng.range(0.0, TAU);
        tries += 1;
        if tries > 1000 {
            // Every draw was too slow relative to the other: fly head-on.
            chi = PI;
        }
        let v_a = DVec3::new(0.0, s_a, w_a);
        let (sin, cos) = libm::sincos(chi);
        let v_b = DVec3::new(s_b * sin, s_b * cos, w_b);
        if (v_a - v_b).length() >= m.min_relative_speed || tries > 1000 {
            break (v_a, v_b, chi);
        }
    };
    let v_rel = v_a - v_b;
    let speed = v_rel.length();
    // Miss distance: proposal uniform on [0, M]; prior uniform over the disc
    // of radius M in the plane normal to v_rel (density 2m/M²).
    let miss_max = m.miss_max_factor * protected_radius;
    let u = rng.uniform();
    let (miss, weight) = if m.importance_sampling {
        let miss = miss_max * u;
        (miss, 2.0 * miss / miss_max)
    } else {
        (miss_max * u.sqrt(), 1.0)
    };
    let phi = rng.range(0.0, TAU);
    let unit = v_rel / speed;
    let horizontal = DVec3::new(unit.y, -unit.x, 0.0);
    let e1 = if horizontal.length() > 1e-9 {
        horizontal.normalize()
    } else {
        DVec3::X
    };
    let e2 = e1.cross(unit);
    let r_cpa = (e1 * libm::cos(phi) + e2 * libm::sin(phi)) * miss;
    // Time to CPA, raised to reach the smallest start separation.
    let t_drawn = draw(&mut rng, m.time_to_cpa);
    let d0 = m.min_start_separation;
    let t_needed = (d0 * d0 - miss * miss).max(0.0).sqrt() / speed;
    let t_cpa = t_drawn.max(t_needed);
    // Manoeuvre numbers are always drawn, so the stream does not depend on
    // whether the manoeuvre happens.
    let man_start = rng.range(0.0, 1.0) * t_cpa;
    let turn = rng.range(-1.0, 1.0) * m.max_turn_rate_deg.to_radians();
    let climb = rng.range(-1.0, 1.0) * m.max_climb_rate;
    let manoeuvres = rng.bernoulli(m.manoeuvre_probability);
    let manoeuvre = manoeuvres.then_some(Manoeuvre {
        start: man_start,
        turn_rate: turn,
        climb_rate: climb,
        time_constant: m.climb_time_constant,
    });
    // Back-propagate from the CPA: B at the origin, A at r_cpa.
    let intruder_position = -v_b * t_cpa;
    let own_position = r_cpa - v_a * t_cpa;
    let bearing = libm::atan2(v_rel.x, v_rel.y).to_degrees().rem_euclid(360.0);
    let elevation = libm::atan2(v_rel.z, libm::hypot(v_rel.x, v_rel.y)).to_degrees();
    Encounter {
        index,
        weight,
        miss_distance: miss,
        horizontal_miss: libm::hypot(r_cpa.x, r_cpa.y),
        vertical_miss: r_cpa.z,
        relative_heading_deg: chi.to_degrees().rem_euclid(360.0),
        approach_bearing_deg: bearing,
        approach_elevation_deg: elevation,
        time_to_cpa: t_cpa,
        duration: t_cpa + m.time_after_cpa,
        own_position,
        own_velocity: v_a,
        intruder_position,
        intruder_velocity: v_b,
        manoeuvre,
    }
}
