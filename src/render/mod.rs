//! Rendering: a drawing of one frame, independent of any window (issue 3).
//!
//! Data flows one way: a [`Replay`](crate::formats::replay::Replay) gives a [`Timeline`],
//! which gives the [`Frame`] at any time; a frame and a [`Layout`] give a [`Scene`] (a plain
//! list of drawing commands in pixels); a renderer draws the scene: [`cpu::CpuRenderer`] into
//! an image for `oprc export`, the window (feature `viewer`) on screen. Nothing here reads the
//! simulator's internals beyond the world state a frame is made from.

pub mod cpu;
pub mod font;
pub mod frame;
pub mod indexed;
pub mod scene;
pub mod timeline;

pub use cpu::{CpuRenderer, Image, decode_png, encode_png};
pub use frame::{Coverage, DroneFrame, FailedDrone, Frame};
pub use indexed::IndexedPalette;
pub use scene::{
    Anchor, Color, Command, Layout, MapArea, Point, Rect, Scene, SceneOptions, palette,
};
pub use timeline::{DEFAULT_KEYFRAME_INTERVAL, Event, EventKind, Timeline};
