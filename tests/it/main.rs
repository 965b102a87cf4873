//! The integration tests, one binary (one link instead of one per file). Run one group with
//! `cargo test --test it rules::`.

mod adaptive_policy;
mod annotations;
mod bad_input;
mod batch;
mod bound;
mod common;
mod datasets;
mod docs;
mod export;
mod external_policy;
mod families;
mod generate;
mod generate_kinds;
mod online_policy;
mod policies;
mod properties;
mod render;
mod render_speed;
mod replays;
mod rules;
#[cfg(unix)]
mod scaling;
mod spanning_tree_policies;
mod suite;
mod sweep_policies;
mod thesis_figures;
mod window;
