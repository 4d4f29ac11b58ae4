#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod paper;
pub mod record;
pub mod scenario;
pub mod world;

pub use record::{PairMetrics, PairSample, Run, VehicleMetrics, VehicleSample};
pub use scenario::{
    ControllerTiming, LawConfig, MultiIntruderRule, Scenario, ScenarioError, SimConfig, VehicleSpec,
};
pub use world::{simulate, Simulator};
