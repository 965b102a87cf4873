//! Lower bounds on coverage time: no policy, however clever, can cover faster.
//!
//! The bound for N drones is the larger of two arguments.
//!
//! - **Distance.** A cell is covered no earlier than the first moment any drone could be where
//!   it sees it closely enough: Low over it for a Close cell; Low over it or High over it or
//!   one of its neighbours for a Far cell. All drones start together at Low over the start, so
//!   that moment is the shortest time from the start to such a position (Dijkstra over ground
//!   cell × altitude). The coverage time is at least the latest such moment over all cells.
//! - **Work.** Sort the actions that can happen before coverage ends into disjoint kinds: a
//!   Low move covers at most its destination, one cell, Close or Far; a Descend lands on the
//!   cell the drone was just High over, which it saw then, so it covers at most that cell and
//!   only if it is Close; an Ascend covers at most the 8 cells around one already seen, all
//!   Far; a High move at most 5 Far cells (3 if cardinal); Hover nothing. Every covering
//!   action takes at least 10 steps. Let C and F count the Close and Far cells not seen at
//!   deployment. Two counts follow:
//!   - **actions**: each Close cell needs its own action and at most 8 Far cells share one, so
//!     at least `C + ⌈F / 8⌉` actions must complete; the N drones act in parallel, so one of
//!     them completes at least `⌈(C + ⌈F / 8⌉) / N⌉` actions, taking 10 steps each;
//!   - **Ascends**: a drone's vertical moves alternate, starting with an Ascend, so the N
//!     drones make at most N more Ascends than Descends, and at most C Descends cover a Close
//!     cell: every Ascend beyond the first `k = C + N` needs a Descend that covers nothing.
//!     Per Far cell, then, the first `8k` cost at least 10/8 steps (an Ascend each 8), the rest
//!     at least 20/8 (an Ascend and its idle Descend; a High move costs at least 14/5, a Low
//!     move 10). The drones' busy times add up to at most N times the coverage time T, so
//!     `N · T ≥ 10 C + 10/8 · min(F, 8k) + 20/8 · max(0, F − 8k)`.
//!
//!   The work bound is the larger of the two. The second one matters on maps with few Close
//!   cells, where a single drone cannot cover Far cells 8 per Ascend for long.
mod exact;

pub use exact::{ExactError, ExactOptimum, MAX_EXACT_CELLS, exact_optimum};

use crate::planning::DistanceField;
use crate::world::{
    Altitude, DetailReq, DronePosition, Environment, NEIGHBOR_OFFSETS, Patch, Position, Time,
};

/// The two bounds and the larger one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LowerBound {
    pub distance: Time,
    pub work: Time,
}

impl LowerBound {
    pub fn value(&self) -> Time {
        self.distance.max(self.work)
    }
}

/// A lower bound on the coverage time of `env` by `drones` drones deployed at `start`
/// (which must be in bounds, with `env` connected from it).
///
/// ```
/// use oprc::bound::lower_bound;
/// use oprc::formats::env_file::parse;
/// let env = parse("LLL\nLHL\nLLL").unwrap();
/// let bound = lower_bound(&env, (0, 0), 1);
/// // The far corner is seen no earlier than High over the centre: NE and Ascend, 24 steps,
/// // which is the optimum (thesis section 3.1.1).
/// assert_eq!(bound.distance, 24);
/// assert_eq!(bound.work, 20); // the Close centre and ⌈7 / 8⌉ view of the Far cells
/// ```
pub fn lower_bound(env: &Environment, start: Position, drones: u32) -> LowerBound {
    let footprint = env.footprint();
    let at = |ground, altitude| DronePosition { ground, altitude };
    let field = DistanceField::new(footprint, at(start, Altitude::Low), true);
    let reach = |p: DronePosition| field.time_to(p).unwrap_or(Time::MAX);
    let mut distance = 0;
    let (mut close, mut far) = (0u64, 0u64);
    for (pos, Patch(detail)) in env.patches() {
        if pos == start {
            continue; // seen from Low at deployment
        }
        let earliest = match detail {
            DetailReq::Close => reach(at(pos, Altitude::Low)),
            DetailReq::Far => std::iter::once((0, 0))
                .chain(NEIGHBOR_OFFSETS)
                .map(|(dx, dy)| reach(at((pos.0 + dx, pos.1 + dy), Altitude::High)))
                .chain([reach(at(pos, Altitude::Low))])
                .min()
                .unwrap_or(Time::MAX),
        };
        distance = distance.max(earliest);
        match detail {
            DetailReq::Close => close += 1,
            DetailReq::Far => far += 1,
        }
    }
    let drones = u64::from(drones.max(1));
    let actions = close + far.div_ceil(8);
    let by_actions = 10 * actions.div_ceil(drones);
    // In quarter steps, so every cost per Far cell is whole: 5 for the cheap, 10 for the rest.
    let cheap = far.min(8 * (close + drones));
    let quarters = 40 * close + 5 * cheap + 10 * (far - cheap);
    let by_ascends = quarters.div_ceil(4 * drones);
    LowerBound {
        distance,
        work: by_actions.max(by_ascends),
    }
}
