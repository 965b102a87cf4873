//! Drones, their positions and actions (thesis section 2.1.2).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::environment::Position;

/// Number of time steps, counted from 0 at deployment.
pub type Time = u64;

/// A drone's identity; drones are numbered 1..=N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Drone(pub u32);

impl fmt::Display for Drone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "drone {}", self.0)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Altitude {
    /// Sees its own cell in detail.
    Low,
    /// Sees the 3×3 block around its cell, without detail.
    High,
}

/// Where a drone is: a ground cell and an altitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DronePosition {
    pub ground: Position,
    pub altitude: Altitude,
}

impl DronePosition {
    /// At Low over `ground`.
    pub fn low(ground: Position) -> DronePosition {
        DronePosition {
            ground,
            altitude: Altitude::Low,
        }
    }

    /// At High over `ground`.
    pub fn high(ground: Position) -> DronePosition {
        DronePosition {
            ground,
            altitude: Altitude::High,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CardinalDir {
    North,
    South,
    East,
    West,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum IntercardinalDir {
    NE,
    SE,
    NW,
    SW,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum VerticalDir {
    Ascend,
    Descend,
}

/// One of the eleven moves a drone can make. Serialises in serde's default enum form:
/// `{"MoveCardinal":"North"}`, `"Hover"` (docs/rules.md, *Drones and actions*).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    MoveCardinal(CardinalDir),
    MoveIntercardinal(IntercardinalDir),
    MoveVertical(VerticalDir),
    Hover,
}

impl Action {
    /// All eleven actions: cardinal, intercardinal, vertical, Hover.
    pub const ALL: [Action; 11] = [
        Action::MoveCardinal(CardinalDir::North),
        Action::MoveCardinal(CardinalDir::South),
        Action::MoveCardinal(CardinalDir::East),
        Action::MoveCardinal(CardinalDir::West),
        Action::MoveIntercardinal(IntercardinalDir::NE),
        Action::MoveIntercardinal(IntercardinalDir::SE),
        Action::MoveIntercardinal(IntercardinalDir::NW),
        Action::MoveIntercardinal(IntercardinalDir::SW),
        Action::MoveVertical(VerticalDir::Ascend),
        Action::MoveVertical(VerticalDir::Descend),
        Action::Hover,
    ];

    /// Time steps the action takes: 10 cardinal, 14 intercardinal (≈ 10·√2), 10 vertical, 1 Hover.
    pub const fn duration(self) -> u32 {
        match self {
            Action::MoveCardinal(_) | Action::MoveVertical(_) => 10,
            Action::MoveIntercardinal(_) => 14,
            Action::Hover => 1,
        }
    }

    /// Ground displacement of the action.
    pub const fn hop(self) -> (i32, i32) {
        match self {
            Action::MoveCardinal(CardinalDir::North) => (0, 1),
            Action::MoveCardinal(CardinalDir::South) => (0, -1),
            Action::MoveCardinal(CardinalDir::East) => (1, 0),
            Action::MoveCardinal(CardinalDir::West) => (-1, 0),
            Action::MoveIntercardinal(IntercardinalDir::NE) => (1, 1),
            Action::MoveIntercardinal(IntercardinalDir::SE) => (1, -1),
            Action::MoveIntercardinal(IntercardinalDir::NW) => (-1, 1),
            Action::MoveIntercardinal(IntercardinalDir::SW) => (-1, -1),
            Action::MoveVertical(_) | Action::Hover => (0, 0),
        }
    }

    /// Where a drone at `from` ends up after this action, ignoring whether that is allowed.
    pub const fn destination(self, from: DronePosition) -> DronePosition {
        let (dx, dy) = self.hop();
        let altitude = match self {
            Action::MoveVertical(VerticalDir::Ascend) => Altitude::High,
            Action::MoveVertical(VerticalDir::Descend) => Altitude::Low,
            _ => from.altitude,
        };
        DronePosition {
            ground: (from.ground.0 + dx, from.ground.1 + dy),
            altitude,
        }
    }

    /// The short name used by scripts and the command line (`N`, `NE`, `Ascend`, `Hover`, …).
    pub const fn short_name(self) -> &'static str {
        match self {
            Action::MoveCardinal(CardinalDir::North) => "N",
            Action::MoveCardinal(CardinalDir::South) => "S",
            Action::MoveCardinal(CardinalDir::East) => "E",
            Action::MoveCardinal(CardinalDir::West) => "W",
            Action::MoveIntercardinal(IntercardinalDir::NE) => "NE",
            Action::MoveIntercardinal(IntercardinalDir::SE) => "SE",
            Action::MoveIntercardinal(IntercardinalDir::NW) => "NW",
            Action::MoveIntercardinal(IntercardinalDir::SW) => "SW",
            Action::MoveVertical(VerticalDir::Ascend) => "Ascend",
            Action::MoveVertical(VerticalDir::Descend) => "Descend",
            Action::Hover => "Hover",
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.short_name())
    }
}

/// Error of [`Action::from_str`]: the text names no action.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown action '{0}' (expected N, S, E, W, NE, SE, NW, SW, Ascend, Descend or Hover; \
     North, South, East, West, Up and Down also work)"
)]
pub struct UnknownAction(pub String);

impl FromStr for Action {
    type Err = UnknownAction;

    /// Reads a short or long action name, ignoring case.
    fn from_str(s: &str) -> Result<Action, UnknownAction> {
        use Action::*;
        let action = match s.to_ascii_lowercase().as_str() {
            "n" | "north" => MoveCardinal(CardinalDir::North),
            "s" | "south" => MoveCardinal(CardinalDir::South),
            "e" | "east" => MoveCardinal(CardinalDir::East),
            "w" | "west" => MoveCardinal(CardinalDir::West),
            "ne" | "northeast" => MoveIntercardinal(IntercardinalDir::NE),
            "se" | "southeast" => MoveIntercardinal(IntercardinalDir::SE),
            "nw" | "northwest" => MoveIntercardinal(IntercardinalDir::NW),
            "sw" | "southwest" => MoveIntercardinal(IntercardinalDir::SW),
            "ascend" | "up" => MoveVertical(VerticalDir::Ascend),
            "descend" | "down" => MoveVertical(VerticalDir::Descend),
            "hover" => Hover,
            _ => return Err(UnknownAction(s.to_string())),
        };
        Ok(action)
    }
}

/// What a drone is doing. `Assigned` exists only inside a time step, between taking a command
/// and starting it; a policy never sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DroneStatus {
    /// Waiting for a command.
    Unassigned(DronePosition),
    /// Took a command this step.
    Assigned(Action, DronePosition),
    /// Carrying out an action with this many steps left; still at its origin position.
    Acting(Action, u32, DronePosition),
}

impl DroneStatus {
    /// Where the drone is now (its origin while acting).
    pub fn position(&self) -> DronePosition {
        match *self {
            DroneStatus::Unassigned(p)
            | DroneStatus::Assigned(_, p)
            | DroneStatus::Acting(_, _, p) => p,
        }
    }
    pub fn is_unassigned(&self) -> bool {
        matches!(self, DroneStatus::Unassigned(_))
    }
    /// Steps left of the current action, 0 when waiting for a command.
    pub fn steps_remaining(&self) -> u32 {
        match *self {
            DroneStatus::Acting(_, r, _) => r,
            DroneStatus::Assigned(a, _) => a.duration(),
            DroneStatus::Unassigned(_) => 0,
        }
    }
}
