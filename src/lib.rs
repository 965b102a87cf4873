//! oprc: a simulator for multi-drone coverage with two altitudes and unknown detail
//! requirements, after the thesis "Online Path Planning for Multi-Robot Coverage" (2020) and
//! its Haskell package oprc_env.
//!
//! Data flows one way: [`world::Environment`] → [`world::Scenario`] (a [`policy::Policy`]
//! decides, the rules step) → [`formats::replay::Replay`]. See `ARCHITECTURE.md`.

pub mod batch;
pub mod bound;
pub mod cli;
pub mod formats;
pub mod generate;
pub mod planning;
pub mod policy;
pub mod render;
pub mod viewer;
pub mod world;
