#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod consistency;
pub mod error;
pub mod geo;
pub mod limits;
pub mod model;
mod reader;
pub mod replay;
pub mod units;
pub mod wind;
mod writer;

pub use consistency::{VelocityDisagreement, VelocityFit};
pub use error::{DaaError, EncounterError, ReadError};
pub use geo::{EnuProjection, LatLonAlt, SPHERICAL_EARTH_RADIUS_M};
pub use model::{
    DaidalusRow, Encounter, ExtraColumn, ExtraValue, Geodetic, IntruderTiming, LocalState,
    PairMetrics, PositionForm, State, Step, StepOptions, Track, UnusedColumn, VelocityForm,
};
pub use reader::{parse_daa, parse_daa_bytes, read_daa_file, split_fields};
pub use replay::{
    closed_loop, replay, replay_json, replay_with, ClosedLoop, ClosedLoopError, ClosedLoopRun,
    ReplayOptions, ReplayRow,
};
pub use wind::{AirData, Wind, WindSetting};
pub use writer::{to_daa_string, write_daa};
