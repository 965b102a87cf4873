//! The integration tests, one binary (one link instead of one per file). Run one group with
//! `cargo test --test it rules::`.

mod adaptive_policy;
mod annotations;
mod bad_input;
mod batch;
mod bound;
mod cases;
mod common;
mod datasets;
mod display;
mod docs;
mod exit_codes;
mod export;
mod external_policy;
mod families;
mod generate;
mod generate_kinds;
mod golden;
mod online_policy;
mod policies;
mod processes;
mod properties;
mod render;
mod render_speed;
mod replays;
mod result_files;
mod rules;
#[cfg(unix)]
mod scaling;
mod screen;
mod spanning_tree_policies;
mod streaming;
mod suite;
mod sweep_policies;
mod thesis_figures;
mod window;
