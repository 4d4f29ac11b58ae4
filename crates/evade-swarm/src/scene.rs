//! Scenes: the Sphere of RVO2-3D's example and a random dense airspace.

use evade_core::DVec3;

/// One agent of a scene: where it starts, where it goes, how big and fast it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentSpec {
    /// Start position, units.
    pub start: DVec3,
    /// Goal (waypoint), units.
    pub goal: DVec3,
    /// Radius of the forbidden sphere, units.
    pub radius: f64,
    /// Preferred (cruise) speed toward the goal, units/s.
    pub preferred_speed: f64,
    /// Largest speed, units/s.
    pub max_speed: f64,
}

/// A scene: agents, the time step and when it is done.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Name, as printed (`sphere`, `random`).
    pub name: String,
    /// The agents.
    pub agents: Vec<AgentSpec>,
    /// Time step, s.
    pub dt: f64,
    /// An agent has arrived when it is within this many radii of its goal.
    pub arrival_radii: f64,
}

/// Which built-in scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// [`sphere`]: RVO2-3D's example.
    Sphere,
    /// [`random`]: random goals in a box of constant density.
    Random,
}

/// The Sphere scene of RVO2-3D's example (`examples/Sphere.cc`): for
/// i = 0, 1, … while i < 10π, z = 100·cos(i/10), ρ = 100·sin(i/10); for
/// j = 0, 1, … while j < ρ/2.5, an agent at (ρ·cos(2πj/(ρ/2.5)),
/// ρ·sin(2πj/(ρ/2.5)), z). 812 agents, radius 1.5, preferred speed 1, maximum
/// speed 2, goal at the antipode, dt = 0.125 s, done when every agent is within
/// two radii of its goal.
pub fn sphere() -> Scene {
    sphere_scaled(100.0)
}

/// The Sphere construction with sphere radius `radius` instead of 100 (rings
/// still 1/10 rad apart, agents still 2.5·2π apart along a ring): fewer
/// agents, same geometry. `radius` 100 is [`sphere`].
pub fn sphere_scaled(radius: f64) -> Scene {
    let mut agents = Vec::new();
    let pi = core::f64::consts::PI;
    let mut i = 0.0_f64;
    while i < 10.0 * pi {
        let z = radius * libm::cos(i / 10.0);
        let rho = radius * libm::sin(i / 10.0);
        let count = rho / 2.5;
        let mut j = 0.0_f64;
        while j < count {
            let a = 2.0 * pi * j / count;
            let start = DVec3::new(rho * libm::cos(a), rho * libm::sin(a), z);
            agents.push(AgentSpec {
                start,
                goal: -start,
                radius: 1.5,
                preferred_speed: 1.0,
                max_speed: 2.0,
            });
            j += 1.0;
        }
        i += 1.0;
    }
    Scene {
        name: "sphere".into(),
        agents,
        dt: 0.125,
        arrival_radii: 2.0,
    }
}

/// The first `n` agents of a sphere of radius `radius`, spread evenly
/// (Fibonacci lattice) so that small crowds still meet in the middle: each
/// agent's goal is its antipode. Radius 1.5, speeds 1 and 2, dt 0.125.
pub fn sphere_n(n: usize, radius: f64) -> Scene {
    let golden = core::f64::consts::PI * (3.0 - 5f64.sqrt());
    let agents = (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            let start = DVec3::new(rho * libm::cos(a), rho * libm::sin(a), z) * radius;
            AgentSpec {
                start,
                goal: -start,
                radius: 1.5,
                preferred_speed: 1.0,
                max_speed: 2.0,
            }
        })
        .collect();
    Scene {
        name: "sphere".into(),
        agents,
        dt: 0.125,
        arrival_radii: 2.0,
    }
}

/// SplitMix64: a small, seedable, portable generator (same numbers on every
/// platform).
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_f64() * n as f64) as usize % n
    }
}

/// Mean spacing between agents of the random scene, units: the box holds one
/// agent per `RANDOM_SPACING`³ (constant density whatever N).
pub const RANDOM_SPACING: f64 = 10.0;

/// A random dense airspace: `n` agents (radius 1.5, speeds 1 and 2,
/// dt 0.125) in a cube of side `RANDOM_SPACING`·∛n, so the density is the same
/// for every N. Starts and goals are two independent random assignments of
/// the cells of a cubic lattice, each jittered by up to a quarter cell: no two
/// starts and no two goals are closer than half a cell (5 units), so the
/// scene is feasible. Seeded: same `seed`, same scene.
pub fn random(n: usize, seed: u64) -> Scene {
    let mut rng = SplitMix64::new(seed);
    let per_side = (libm::cbrt(n as f64).ceil() as usize).max(1);
    let cells = per_side * per_side * per_side;
    let spacing = RANDOM_SPACING * libm::cbrt(n as f64) / per_side as f64;
    let half = 0.5 * spacing * per_side as f64;
    let lattice_points = |rng: &mut SplitMix64| -> Vec<DVec3> {
        // Fisher–Yates over the cells, take the first n.
        let mut idx: Vec<usize> = (0..cells).collect();
        for k in (1..cells).rev() {
            let m = rng.below(k + 1);
            idx.swap(k, m);
        }
        idx.truncate(n);
        idx.into_iter()
            .map(|c| {
                let (x, y, z) = (
                    c % per_side,
                    (c / per_side) % per_side,
                    c / (per_side * per_side),
                );
                let mut jitter = || (rng.next_f64() - 0.5) * 0.5 * spacing;
                DVec3::new(
                    (x as f64 + 0.5) * spacing - half + jitter(),
                    (y as f64 + 0.5) * spacing - half + jitter(),
                    (z as f64 + 0.5) * spacing - half + jitter(),
                )
            })
            .collect()
    };
    let starts = lattice_points(&mut rng);
    let goals = lattice_points(&mut rng);
    let agents = starts
        .into_iter()
        .zip(goals)
        .map(|(start, goal)| AgentSpec {
            start,
            goal,
            radius: 1.5,
            preferred_speed: 1.0,
            max_speed: 2.0,
        })
        .collect();
    Scene {
        name: "random".into(),
        agents,
        dt: 0.125,
        arrival_radii: 2.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_has_812_agents() {
        let s = sphere();
        assert_eq!(s.agents.len(), 812);
        for a in &s.agents {
            assert!((a.start.length() - 100.0).abs() < 1e-9);
        }
    }

    #[test]
    fn random_is_seeded() {
        assert_eq!(random(100, 3), random(100, 3));
        assert_ne!(random(100, 3), random(100, 4));
        assert_eq!(random(100, 3).agents.len(), 100);
    }
}
