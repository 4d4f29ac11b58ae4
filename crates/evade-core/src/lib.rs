#![doc = include_str!("../README.md")]
#![no_std]
#![warn(missing_docs)]
// Without std the core has no unsafe code at all; with it, the one
// exception is the batch's call of a loop compiled for the vector
// instructions the CPU was found to have (`wide::widths!`).
#![cfg_attr(not(feature = "std"), forbid(unsafe_code))]
#![cfg_attr(feature = "std", deny(unsafe_code))]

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
mod wide;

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
