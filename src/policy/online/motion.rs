//! The next action toward a goal position: straight octile steps while they stay in bounds,
//! an A* ground path when the footprint is in the way.

use crate::planning::ground_path;
use crate::world::{
    Action, Altitude, CardinalDir, DronePosition, Footprint, IntercardinalDir, Position,
    VerticalDir,
};

/// A ground path planned around an obstacle, kept while its goal stays the same.
#[derive(Clone, Debug, Default)]
pub(super) struct Motion {
    goal: Option<Position>,
    /// Remaining moves, last first.
    moves: Vec<Action>,
}

fn hop_action(dx: i32, dy: i32) -> Option<Action> {
    use Action::{MoveCardinal as C, MoveIntercardinal as I};
    Some(match (dx, dy) {
        (0, 1) => C(CardinalDir::North),
        (0, -1) => C(CardinalDir::South),
        (1, 0) => C(CardinalDir::East),
        (-1, 0) => C(CardinalDir::West),
        (1, 1) => I(IntercardinalDir::NE),
        (1, -1) => I(IntercardinalDir::SE),
        (-1, 1) => I(IntercardinalDir::NW),
        (-1, -1) => I(IntercardinalDir::SW),
        _ => return None,
    })
}

impl Motion {
    /// The action that brings a drone at `at` closer to `goal`; `None` when it is there.
    ///
    /// A drone travels at its current altitude and changes altitude on arrival: a High drone
    /// keeps revealing cells while it travels; a Low one bound for High (from the start, or
    /// after a Low row or tour) covers the cells beneath it on the way, where at High it would
    /// reveal a band across rows that other drones walk anyway (3 drones on the nominal maps:
    /// 4024 ascending first against 4007; 8 drones: 1856 against 1817).
    pub fn step(
        &mut self,
        footprint: &Footprint,
        at: DronePosition,
        goal: DronePosition,
    ) -> Option<Action> {
        if at.ground == goal.ground {
            return match (at.altitude, goal.altitude) {
                (Altitude::Low, Altitude::High) => Some(Action::MoveVertical(VerticalDir::Ascend)),
                (Altitude::High, Altitude::Low) => Some(Action::MoveVertical(VerticalDir::Descend)),
                _ => None,
            };
        }
        let (dx, dy) = (goal.ground.0 - at.ground.0, goal.ground.1 - at.ground.1);
        if self.goal != Some(goal.ground) || self.moves.is_empty() {
            self.goal = None;
            self.moves.clear();
            // The octile-greedy hop shortens the octile distance by a full move; when it is
            // in bounds it lies on a shortest path of the open grid.
            if let Some(a) = hop_action(dx.signum(), dy.signum())
                && footprint.contains(a.destination(at).ground)
            {
                return Some(a);
            }
            let mut moves = ground_path(footprint, at.ground, goal.ground)?;
            moves.reverse();
            self.moves = moves;
            self.goal = Some(goal.ground);
        }
        self.moves.pop()
    }
}
