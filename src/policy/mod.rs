//! Policies: what decides the drones' next actions (thesis section 2.1.3).
//!
//! Each policy is its own module implementing the [`Policy`] trait (defined in
//! [`crate::world::decide`], re-exported here); [`registry`] builds one from a name and
//! parameters for every command, and [`rerun()`] repeats a replay under its policy.

mod adaptive;
mod crew;
mod declare;
pub mod external;
mod high_cover;
mod hsfp;
mod lsp;
mod mfc;
mod mstc;
mod online;
mod random;
pub mod registry;
mod rerun;
mod script;
mod stc;
mod tour_follower;

pub use adaptive::{AdaptivePolicy, Arm, Learned, Tuning};
pub use declare::{
    NamedPolicy, NoParams, ParamDoc, ParamSet, ParamValue, PolicyContext, PolicyError, parse_param,
    read_param, refuse_unknown,
};
pub use external::ExternalPolicy;
pub use high_cover::CoverAltitude;
pub use hsfp::HighSweepFirstPolicy;
pub use lsp::LowSweepPolicy;
pub use mfc::MultiRobotForestCoverage;
pub use mstc::MultiRobotSpanningTreeCoverage;
pub use online::{OnlineParams, OnlinePolicy};
pub use random::RandomPolicy;
pub use registry::{PolicyEntry, build};
pub use rerun::{Programs, Rerun, RerunError, rerun};
pub use script::{ScriptError, ScriptPolicy};
pub use stc::SpanningTreeCoverage;

// The contract the policies implement lives below them, in `world`; it is re-exported here so
// that a policy's author finds it beside the policies.
pub use crate::world::decide::{
    Annotation, HistoryPlayback, PersistentPolicy, Policy, PolicyParams, PolicySpec,
};
