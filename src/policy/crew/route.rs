//! Following a route to a goal one move per decision: the one route follower every team
//! policy uses, with the altitude rule and the path finder as parameters.

use crate::planning::{chebyshev, ground_path, route, step_between};
use crate::world::{
    Action, Altitude, CardinalDir, DronePosition, Footprint, IntercardinalDir, Position,
    VerticalDir,
};

/// When a drone changes altitude on its way to a goal at the other altitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Climb {
    /// First, where it is.
    AtOnce,
    /// Over the goal, after the ground moves.
    OnArrival,
}

/// How ground moves toward a goal are found, and when a route is planned again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Paths {
    /// A straight octile route where the footprint allows, else A*
    /// ([`crate::planning::route`]); planned again when the goal's cell changes.
    Straight,
    /// A shortest ground path ([`ground_path`]); planned again when the goal changes, its
    /// altitude included.
    Shortest,
    /// The octile-greedy hop while it stays in bounds (it lies on a shortest path of the open
    /// grid), else a shortest ground path followed to its end; planned again when the goal's
    /// cell changes.
    Greedy,
}

/// How a policy's drones fly to their goals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Flight {
    pub ascend: Climb,
    pub descend: Climb,
    pub paths: Paths,
}

/// The route a drone is following, kept between decisions so a search runs once per goal,
/// not once per move.
#[derive(Clone, Debug, Default)]
pub(crate) struct Route {
    /// The goal the moves lead to.
    goal: Option<DronePosition>,
    /// Where the drone is when it takes the next move.
    at: Position,
    /// The moves still to make, last first.
    moves: Vec<Action>,
}

impl Route {
    /// Forgets the route (the drone failed, or its goal is gone).
    pub(crate) fn clear(&mut self) {
        *self = Route::default();
    }

    /// The next action of a drone at `at` toward `goal`, flown as `flight` says; `None` when
    /// it is there or cannot get there.
    pub(crate) fn step(
        &mut self,
        footprint: &Footprint,
        at: DronePosition,
        goal: DronePosition,
        flight: Flight,
    ) -> Option<Action> {
        if at.altitude != goal.altitude {
            let climb = match goal.altitude {
                Altitude::High => flight.ascend,
                Altitude::Low => flight.descend,
            };
            if climb == Climb::AtOnce || at.ground == goal.ground {
                return Some(Action::MoveVertical(match goal.altitude {
                    Altitude::High => VerticalDir::Ascend,
                    Altitude::Low => VerticalDir::Descend,
                }));
            }
        }
        let same_goal = self.goal.is_some_and(|g| match flight.paths {
            Paths::Shortest => g == goal,
            Paths::Straight | Paths::Greedy => g.ground == goal.ground,
        });
        // A greedy route is kept while its goal stays, even if the drone was moved by other
        // means meanwhile (online's lanes after a spanning-tree sweep handed back): that is
        // how `online` flies today, a flaw to mend with a change of its behaviour.
        let on_route = self.at == at.ground || flight.paths == Paths::Greedy;
        if same_goal
            && on_route
            && let Some(m) = self.moves.pop()
        {
            self.at = m.destination(at).ground;
            return Some(m);
        }
        self.clear();
        if at.ground == goal.ground {
            return None;
        }
        let mut moves = match flight.paths {
            // Any two in-bounds neighbours are one move apart.
            Paths::Straight | Paths::Shortest if chebyshev(at.ground, goal.ground) == 1 => {
                return step_between(at.ground, goal.ground);
            }
            Paths::Straight => route(footprint, at.ground, goal.ground)?,
            Paths::Shortest => ground_path(footprint, at.ground, goal.ground)?,
            Paths::Greedy => {
                let (dx, dy) = (goal.ground.0 - at.ground.0, goal.ground.1 - at.ground.1);
                if let Some(a) = hop(dx.signum(), dy.signum())
                    && footprint.contains(a.destination(at).ground)
                {
                    return Some(a);
                }
                ground_path(footprint, at.ground, goal.ground)?
            }
        };
        moves.reverse();
        let first = moves.pop()?;
        *self = Route {
            goal: Some(goal),
            at: first.destination(at).ground,
            moves,
        };
        Some(first)
    }
}

/// The ground move by `(dx, dy)`, each −1, 0 or 1.
fn hop(dx: i32, dy: i32) -> Option<Action> {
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
