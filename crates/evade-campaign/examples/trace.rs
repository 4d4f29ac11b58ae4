//! Traces one encounter of a campaign: `cargo run --release -p evade-campaign
//! --example trace -- FILE.toml|default INDEX [METHOD] [EVERY_S]` prints, every
//! EVERY_S seconds of flight (default 0.5 s) and at the closest approach, the
//! time, the separation, both velocities, the ownship's decision (active,
//! target, status, margin) and the acceleration it flew. The outcome line
//! is the campaign's row for that encounter and method.

use evade_campaign::{generate, Campaign, Flyer, Method};
use evade_sim::{Demand, Engine, Observer};

struct Trace {
    every: u64,
    steps: u64,
    law: Option<evade_core::RobustLaw>,
}

impl Observer<evade_sim::Method> for Trace {
    fn on_step(&mut self, e: &Engine<evade_sim::Method>) {
        let k = e.steps();
        if k < self.steps || k % self.every != 0 {
            return;
        }
        self.steps = k + 1;
        let (a, b) = (&e.bodies()[0], &e.bodies()[1]);
        let d = e.decisions()[0];
        let demand = match d.demand {
            Demand::Idle => "idle".to_string(),
            Demand::Acceleration(u) => format!("acc ({:7.2} {:7.2} {:7.2})", u.x, u.y, u.z),
            Demand::Velocity(v) => format!("vel ({:7.2} {:7.2} {:7.2})", v.x, v.y, v.z),
        };
        let f = e.flown()[0].acceleration;
        println!(
            "t {:7.2}  d {:8.2}  vA ({:6.2} {:6.2} {:6.2})  vB ({:6.2} {:6.2} {:6.2})  {} active {} margin {:5.2} status {:?}  flown ({:6.2} {:6.2} {:6.2})",
            e.time(),
            (b.position - a.position).length(),
            a.velocity.x, a.velocity.y, a.velocity.z,
            b.velocity.x, b.velocity.y, b.velocity.z,
            demand,
            d.active,
            d.margin,
            d.status,
            f.x, f.y, f.z,
        );
        // What the robust law made of the ownship's track at this instant.
        let (Some(law), Some(o)) = (&self.law, e.onboard(0)) else {
            return;
        };
        let t = e.time();
        let Some(seen) = o.perceive(1, t, a, b) else {
            return;
        };
        let cov = o
            .estimate(1, t, a)
            .map(|est| est.uncertainty().covariance());
        let engaged = match e.controller(0) {
            evade_sim::Method::Robust(r) => r.engaged.is_some(),
            _ => false,
        };
        let cap = evade_sim::methods::capability(e.limits(0));
        let c = law.command(a, &seen, cov.as_ref(), &cap, evade_core::Memory { engaged });
        let protected = a.radius + seen.radius + law.options().law.clearance;
        let horizon = law.correction_horizon(a.velocity, &cap, protected);
        println!(
            "        law: margin {:5.2} aim {:6.2} t_cpa {:6.2} t_c {:6.2} needed {:6.2} horizon {:5.2} plane {} status {:?} engaged {} | track: vB ({:6.2} {:6.2} {:6.2})",
            c.margin, c.aim_radius, c.time_to_cpa, c.time_to_collide, c.time_needed, horizon, c.plane, c.command.status, engaged,
            seen.velocity.x, seen.velocity.y, seen.velocity.z,
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let c = match args.first().map(String::as_str) {
        None | Some("default") => Campaign::default(),
        Some(path) => Campaign::from_toml(&std::fs::read_to_string(path)?)?,
    };
    let index: u64 = args.get(1).map_or(Ok(0), |s| s.parse())?;
    let method = match args.get(2) {
        Some(m) => Method::from_name(m).ok_or_else(|| format!("unknown method `{m}`"))?,
        None => Method::Cts,
    };
    let every_s: f64 = args.get(3).map_or(Ok(0.5), |s| s.parse())?;
    let enc = generate(&c, index);
    println!("{enc:?}");
    let flyer = Flyer::new(&c);
    let every = ((every_s / c.simulation.dt).round() as u64).max(1);
    let law = c.sensor.spec().and_then(|spec| {
        evade_core::RobustLaw::new(
            c.cts
                .robust(*flyer.law_options(), spec.latency_s + spec.period_s),
        )
        .ok()
    });
    let out = flyer.fly_observed(
        &enc,
        method,
        &mut Trace {
            every,
            steps: 0,
            law,
        },
    );
    println!("{out:?}");
    Ok(())
}
