#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod config;
pub mod encounter;
pub mod fly;
pub mod methods;
pub mod rng;

pub use config::{Campaign, ConfigError, Method, VehicleConfig};
pub use encounter::{generate, Encounter, Manoeuvre};
pub use fly::{Flyer, Outcome};
pub mod report;
pub mod runner;
pub mod stats;

pub use report::{summarize, MethodSummary};
pub use runner::{run, Row, RunError, RunOptions};
