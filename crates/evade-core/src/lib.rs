#![doc = include_str!("../README.md")]
#![no_std]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

pub mod batch;
mod candidates;
pub mod cpa;
pub mod energy;
pub mod kinematics;
pub mod lanes;
pub mod law;
pub mod math;
pub mod plane;
pub mod priority;
pub mod robust;
pub mod threat;

pub use batch::{BatchError, LeanCommand, LeanStatus, RelativeBatch};
pub use cpa::{closest_approach, horizontal_closest_approach, ClosestApproach};
pub use kinematics::{Body, Relative};
pub use law::{
    command, Actuation, Command, CommandStatus, EvasionZone, IdleReason, Law, LawOptions,
    OptionError, PriorityError,
};
pub use math::DVec3;
pub use plane::{evasion_plane, DegenerateTurn, EvasionPlane, PlaneKind};
pub use priority::{select_priority, Priority};
pub use robust::{
    Activation, Capability, Covariance, MarginOptions, Memory, PlaneChoice, RobustCommand,
    RobustLaw, RobustOptions,
};
pub use threat::{
    assess, screen, screen_pair, screen_relative, Assessment, InvalidInput, Screen, ThreatStatus,
};
