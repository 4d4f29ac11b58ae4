#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod control;
pub mod engine;
pub mod envelope;
pub mod files;
pub mod grid;
pub mod guidance;
pub mod methods;
pub mod neighbours;
pub mod paper;
pub mod record;
pub mod rng;
pub mod scenario;
pub mod sensor;
pub mod tracker;
pub mod vehicle;
pub mod world;

pub use control::{Controller, Decision, Demand, Perceived, Quiet, Uncertainty, View};
pub use engine::{
    Adaptive, Crowding, Engine, EngineConfig, Integrator, Observer, Timing, VehicleSetup,
};
pub use guidance::{Guidance, Manoeuvre, RecordedTrack, Route, WhenIdle};
pub use methods::Method;
pub use record::{PairMetrics, PairSample, Run, VehicleMetrics, VehicleSample};
pub use scenario::{
    ControllerTiming, LawConfig, MethodChoice, MultiIntruderRule, Profile, Scenario, ScenarioError,
    SimConfig, VehicleSpec,
};
pub use sensor::{SensorSpec, TrackSnapshot};
pub use tracker::{TrackStatus, Tracker};
pub use vehicle::{saturate, ControlLoop, LimitFlags, Preset, Saturated, VehicleLimits};
pub use world::{simulate, vehicles_of, Applied, Simulator};
