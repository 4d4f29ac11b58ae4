//! The ORCA baseline through the `dodgy_3d` crate (a port of RVO2-3D).
//!
//! `dodgy_3d` 0.5 works in `f32` with glam 0.29's `Vec3` (re-exported as
//! [`dodgy_3d::Vec3`]); the swarm keeps its state in `f64` (glam 0.30
//! `DVec3`) and converts at the call.

use dodgy_3d::{Agent, AvoidanceOptions, Vec3};
use evade_core::DVec3;
use std::borrow::Cow;

/// ORCA's parameters; the defaults are RVO2-3D's Sphere example.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrcaParams {
    /// Neighbour distance, units (RVO2 `neighborDist`): 15.
    pub neighbour_distance: f64,
    /// Largest number of neighbours considered (RVO2 `maxNeighbors`): 10.
    pub max_neighbours: usize,
    /// Time horizon, s (RVO2 `timeHorizon`): 10.
    pub time_horizon: f64,
}

impl Default for OrcaParams {
    fn default() -> Self {
        Self {
            neighbour_distance: 15.0,
            max_neighbours: 10,
            time_horizon: 10.0,
        }
    }
}

/// f64 → dodgy_3d's f32 vector.
pub fn to_f32(v: DVec3) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// dodgy_3d's f32 vector → f64.
pub fn to_f64(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// A `dodgy_3d` agent for a body (responsibility 1: equal shares, as
/// RVO2-3D's reciprocal ½).
pub fn agent(position: DVec3, velocity: DVec3, radius: f64) -> Agent {
    Agent {
        position: to_f32(position),
        velocity: to_f32(velocity),
        radius: radius as f32,
        avoidance_responsibility: 1.0,
    }
}

/// ORCA's new velocity for `own` among `neighbours` (already the nearest
/// `max_neighbours` within the neighbour distance).
pub fn orca_velocity(
    own: &Agent,
    neighbours: &[Cow<'_, Agent>],
    preferred: DVec3,
    max_speed: f64,
    dt: f64,
    params: &OrcaParams,
) -> DVec3 {
    let v = own.compute_avoiding_velocity(
        neighbours,
        to_f32(preferred),
        max_speed as f32,
        dt as f32,
        &AvoidanceOptions {
            time_horizon: params.time_horizon as f32,
        },
    );
    to_f64(v)
}
