//! Bookkeeping the sweep policies share: following a planned route one move per decision, and
//! noticing which drones have failed since the last decision.

use crate::planning::{chebyshev, route, step_between};
use crate::world::{
    Action, Drone, DronePosition, EnsembleStatus, Footprint, NextActions, Position, WorldView,
    find_drone,
};

/// A route to a target cell, followed one move each time the drone waits. Kept between
/// decisions so a search runs once per leg, not once per move.
#[derive(Clone, Debug, Default)]
pub(crate) struct Leg {
    target: Position,
    /// Where the drone is when it takes the next move.
    at: Position,
    /// The moves still to make, last first.
    moves: Vec<Action>,
}

impl Leg {
    /// The next ground move from `at` toward `target` (at the drone's altitude); `None` when
    /// the drone is there already or cannot get there.
    pub(crate) fn toward(
        leg: &mut Option<Leg>,
        footprint: &Footprint,
        at: Position,
        target: Position,
    ) -> Option<Action> {
        if let Some(l) = leg
            && l.target == target
            && l.at == at
            && let Some(m) = l.moves.pop()
        {
            let (dx, dy) = m.hop();
            l.at = (at.0 + dx, at.1 + dy);
            return Some(m);
        }
        *leg = None;
        if at == target {
            return None;
        }
        // A neighbour needs no planning: any two in-bounds neighbours are one move apart.
        if chebyshev(at, target) == 1 {
            return step_between(at, target);
        }
        let mut moves = route(footprint, at, target)?;
        moves.reverse();
        let first = moves.pop()?;
        let (dx, dy) = first.hop();
        *leg = Some(Leg {
            target,
            at: (at.0 + dx, at.1 + dy),
            moves,
        });
        Some(first)
    }
}

/// Drones of `known` that are no longer in the ensemble: they failed since the last look.
pub(crate) fn newly_failed<'a>(
    known: impl Iterator<Item = (usize, Drone, bool)> + 'a,
    ensemble: &'a EnsembleStatus,
) -> impl Iterator<Item = usize> + 'a {
    known.filter_map(move |(slot, drone, operational)| {
        (operational && find_drone(ensemble, drone).is_none()).then_some(slot)
    })
}

/// Where the drones were deployed, as a plan made at the first decision sees it: the cell of
/// the first operational drone (all start together), or the footprint's default start.
pub(crate) fn deployment_cell(view: &WorldView<'_>) -> Position {
    view.ensemble
        .first()
        .map_or(view.info.footprint().default_start(), |(_, s)| {
            s.position().ground
        })
}

/// Commands every waiting drone that has a slot in the crew: `slot_of` finds a drone's slot,
/// `decide` gives its next action (none when it has nothing to do now).
pub(crate) fn command_waiting(
    view: &WorldView<'_>,
    slot_of: impl Fn(Drone) -> Option<usize>,
    mut decide: impl FnMut(usize, DronePosition) -> Option<Action>,
) -> NextActions {
    view.waiting_drones()
        .filter_map(|(drone, at)| Some((drone, decide(slot_of(drone)?, at)?)))
        .collect()
}
