//! The Python package `evade`: the model on numpy arrays of many pairs at
//! once, runs, replays and campaigns returning what the `evade` command
//! prints, and campaigns split across Ray workers. See the README.
//!
//! The Rust side is two modules that need no Python ([`batch`], [`api`]),
//! tested with `cargo test`; the module itself is behind the `python`
//! feature, which maturin turns on (`pyproject.toml`).
#![warn(missing_docs)]

pub mod api;
pub mod batch;

#[cfg(feature = "python")]
mod python;
