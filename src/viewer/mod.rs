//! The replay viewer's interactive half (issue 3): what is shown ([`session`]), playback and
//! input logic in plain Rust ([`state`]), the overlays drawn over a frame ([`overlay`]), and
//! the macroquad window (`window`, built with the feature `viewer`), which only translates
//! input and draws the same [`Scene`](crate::render::Scene) the CPU renderer draws.

#[cfg(feature = "viewer")]
pub mod display;
pub mod input;
pub mod overlay;
mod picture;
pub mod session;
pub mod state;
#[cfg(test)]
mod tests;
#[cfg(feature = "viewer")]
pub mod window;

pub use session::{CommandError, Session};
pub use state::{Effect, Input, SPEEDS, ViewerState};
