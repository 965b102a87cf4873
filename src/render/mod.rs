//! Rendering: a drawing of one frame, independent of any window (issue 3).
//!
//! Data flows one way: a [`Replay`](crate::formats::replay::Replay) gives a [`Timeline`],
//! which gives the [`Frame`] at any time; frames and a [`Layout`] give a [`Screen`] (a [`Scene`]: a plain
//! list of drawing commands in pixels); a renderer draws the scene: [`cpu::CpuRenderer`] into
//! an image for `oprc export`, the window (feature `viewer`) on screen. Nothing here reads the
//! simulator's internals beyond the world state a frame is made from.

pub mod clip;
pub mod cpu;
pub mod flatten;
pub mod font;
pub mod frame;
pub mod header;
pub mod icons;
pub mod indexed;
pub mod layout;
pub mod legend;
pub mod map;
pub mod palette;
pub mod record;
pub mod scene;
pub mod screen;
pub mod side;
pub mod timebar;
pub mod timeline;

pub use cpu::{CpuRenderer, Image, decode_png, encode_png};
pub use frame::{Coverage, DroneFrame, FailedDrone, Frame};
pub use header::RunInfo;
pub use indexed::IndexedPalette;
pub use layout::{Chrome, Layout, MapArea, Regions};
pub use legend::{Mark, Marks};
pub use map::Trails;
pub use record::{CellEvents, DroneTrack, Recorder, RunRecord};
pub use scene::{Anchor, CellImage, Color, Command, Point, Rect, Scene};
pub use screen::{RunView, Screen, ScreenOptions, compose};
pub use side::{Hit, Scrollable};
pub use timeline::{DEFAULT_KEYFRAME_INTERVAL, Event, EventKind, Timeline};
