//! Lower bounds on coverage time: no policy, however clever, can cover faster.
//!
//! The bound for N drones is the larger of two arguments.
//!
//! - **Distance.** A cell is covered no earlier than the first moment any drone could be where
//!   it sees it closely enough: Low over it for a Close cell; Low over it or High over it or
//!   one of its neighbours for a Far cell. All drones start together at Low over the start, so
//!   that moment is the shortest time from the start to such a position (Dijkstra over ground
//!   cell × altitude). The coverage time is at least the latest such moment over all cells.
//! - **Work** (below): the drones' busy times add up to at most N times the coverage time,
//!   and covering the map needs at least a certain total of them.
//!
//! # The work bound
//!
//! Take any run that covers the map at time T. A drone observes something new only when an
//! action completes (while acting it is at its origin, which it saw on arriving there), and
//! Hover changes nothing. Give every cell other than the start (seen at deployment) to the
//! first completed action that makes it FullyObserved, one action if several complete at
//! once. Each drone is busy (in an action other than Hover) at most T steps, so the busy
//! times of all actions that complete by T add up to at most N · T. Let C and F count the
//! Close and Far cells other than the start; 3×3(p) is the block a drone High over p sees.
//!
//! 1. **Low actions.** A Low move or a Descend (*Low action*, 10 steps or more) ends Low over
//!    one cell, the only cell it can cover. A Descend lands where the drone was just High,
//!    seen then, so it covers at most a Close cell. Seeing a Close cell from High only
//!    Classifies it, so every Close cell needs a Low action of its own: there are C + X Low
//!    actions, X ≥ 0 of them covering no Close cell, and at most X Far cells are covered Low.
//! 2. **High moves.** A drone moving High from p to q saw 3×3(p) when it arrived over p, so
//!    the move covers at most new(p → q): the Far cells other than the start in 3×3(q) and not
//!    in 3×3(p) (at most 3 for a cardinal move, 5 for a diagonal one; fewer by the borders).
//!    Price each Far cell c at π(c), the least `duration / |new(p → q)|` over the moves whose
//!    new set holds c (none: the cell must be covered otherwise). The cells a move covers cost
//!    at most its duration together, so the High moves take at least the sum of π over the
//!    cells they cover. In open ground π is 14/5 (a diagonal move, 5 cells in 14 steps); by
//!    ragged borders, in corridors and stubs it is larger.
//! 3. **Ascends.** An Ascend over q covers at most the Far cells of 3×3(q) but q, seen Low.
//!    A drone's vertical moves alternate, Ascend first, so with A Ascends and D Descends,
//!    `D ≤ A ≤ D + N`; hence `A ≤ C + X + N`.
//!    - *Capacity.* The drones' first Ascends straight from the start (no Low move before)
//!      all see the same 8 cells. Every other Ascend comes either right after a Descend over
//!      q (nothing new: 3×3(q) was seen from High) or after a Low move from a cell m next to
//!      q, seen Low: at most 7 cells. So A Ascends cover at most `7 A + 1` cells.
//!    - *Budget.* Call a drone's Low actions between two Ascends a *phase*: the first from
//!      deployment, each other one beginning with a Descend. An Ascend ending a phase that
//!      began with a Descend over p (3×3(p) seen from High) after k Low moves covers nothing
//!      if k = 0 (q = p); at most |3×3(q) \ 3×3(p)| ≤ 5 if k = 1 (q next to p); at most 7 if
//!      k ≥ 2: never more than 5/2 per Low action of its phase (k + 1 of them). A first
//!      Ascend after k ≥ 1 Low moves covers at most 7, using one Low action or more. If some
//!      drone's first Ascend is straight from the start (8 cells), at most N − 1 are of that
//!      kind. With L = C + X Low actions in all, Ascends cover at most
//!      `8 + 9/2 · min(L, N − 1) + 5/2 · L` cells (at most: N − 1 drones ascend first after
//!      one Low move each, 7 cells instead of 5/2, one from the start, and the rest 5/2 per
//!      Low action).
//!    - *Budget with diagonals.* A diagonal Low move takes 14 steps, 4 more than step 1
//!      charges, and the 5 cells above need one (a cardinal move leaves |3×3(q) \ 3×3(p)|
//!      = 3). Every cell the drone visited Low in the phase is seen, so with δ diagonal moves
//!      among the k: k = 1 gives at most 3 (δ = 0) or 5 (δ = 1); k = 2 reaches at most
//!      Chebyshev distance 2: offsets (2, 0) or less leave at most 5, (2, 1) (δ ≥ 1) at most
//!      6, (2, 2) (δ = 2) at most 7; k ≥ 3 at most 7. Each case is at most
//!      `7/4 · (k + 1) + 3/2 · δ`. Summed as above, with δ diagonal Low moves in all (δ ≤ L),
//!      Ascends cover at most `8 + 21/4 · min(L, N − 1) + 7/4 · L + 3/2 · δ` cells, and the
//!      diagonals cost `4 δ` steps more.
//! 4. **Separate Close cells.** Group the Close cells other than the start into κ
//!    8-connected components. In a phase, a *run* is a maximal sequence of consecutive Low
//!    actions each covering a Close cell; consecutive cells of a run are neighbours, so a run
//!    stays in one component, and every component holds a run. Between two consecutive runs
//!    of a phase in different components at walking distance d, the drone lands on at least
//!    d − 1 cells, with Low actions covering no Close cell (counted in X). Join the
//!    components of consecutive runs of each phase: there are at most `N + D ≤ N + A`
//!    phases, so these joins form a graph with at most N + A connected parts, which holds a
//!    forest of at least κ − N − A joins. Hence `X ≥ G(κ − N − A)`, G(k) the least total
//!    weight of k edges of a forest over the components weighed d − 1 — the k cheapest
//!    edges of a minimum spanning tree (`separation.rs` computes them).
//! 5. **The total.** Busy time ≥ `10 (C + X) + 10 A + Σ π` over the Far cells High moves
//!    cover, with every Far cell covered Low (at most X), by an Ascend (at most
//!    `min(7 A + 1, budget(C + X))`) or by a High move. For given X and A the least sum leaves
//!    the cheapest cells to the High moves. The work bound takes the least total over every
//!    X in 0..=F (more Low actions than Far cells never help) and A in
//!    `max(0, κ − N − k(X))..=C + X + N`, k(X) the most joins X landings pay for. For fixed X
//!    the total is convex in A (each further Ascend frees the dearest cells left, at most 7,
//!    each priced at least 14/5 steps, 7 of which outweigh its 10 steps), so only the least
//!    allowed A and the two around the one that reaches the Ascend limit need trying.
//!
//!    A second total adds the diagonals: `10 (C + X) + 10 A + 4 δ + Σ π`, the cells by
//!    Ascends limited by both budgets and the capacity. It is minimised over X and over y,
//!    the number of cells Ascends cover, letting A and δ be the least fractions that allow
//!    y (`y / 8`, then `(y − 1) / 7` Ascends, never fewer than the components need; δ from
//!    the second budget): a fraction can only lower the minimum, so it stays a bound, and
//!    each term is convex in y, so a binary search finds the least. The busy time is at
//!    least the larger of the two totals, and than the third (step 7).
//! 6. **Per drone.** The busiest drone is busy at least the total / N, and its busy time is
//!    a sum of 10s and 14s: the next such sum at least total / N is a bound. So is the old
//!    count: every action covers at most one Close cell or 8 Far ones, so one drone completes
//!    at least `⌈(C + ⌈F / 8⌉) / N⌉` actions of 10 steps or more.
//!
//! 7. **Ascends priced by their block.** Steps 2 and 3 let every Ascend reveal 7 cells, but
//!    an Ascend over q reveals only Far cells of 3×3(q), and on a map that is mostly Close
//!    there are few. Let f(q) count the Far cells other than the start in 3×3(q) but q, and
//!    cap(q) = min(7, f(q)) for q ≠ start, cap(start) = f(start). An Ascend over q ≠ start
//!    reveals at most cap(q) cells: Far ones (seeing a Close cell from High only Classifies
//!    it), of 3×3(q) but q (seen Low), and at most 7 of them (step 3: nothing after a
//!    Descend over q, the cell m it came from Low seen after a Low move; a drone's first
//!    Ascend without a Low move before is over the start). All Ascends over the start
//!    together reveal at most f(start) = cap(start) cells. Price a Far cell c for Ascends at
//!    α(c), the least `10 / cap(q)` over the q with c in 3×3(q), c ≠ q (c has a neighbour
//!    q, whose f(q) ≥ 1 counts c). An Ascend over q ≠ start revealing a set S takes 10 steps
//!    ≥ |S| · 10 / cap(q) ≥ Σ α over S. The Ascends over the start that reveal anything take
//!    at least 10 steps together and reveal at most cap(start) cells, each priced at most
//!    10 / cap(start): at least Σ α over them again. So the Ascends take at least Σ α over
//!    the cells they reveal, and (step 4) at least `10 · A_min(X)`, A_min(X) =
//!    `max(0, κ − N − k(X))`. The High moves take at least Σ π over theirs (step 2). With
//!    ρ(c) = min(α(c), π(c)) (α alone where no High move reveals c), the Ascends and High
//!    moves together take at least `max(10 · A_min(X), Σ ρ)` over the Far cells neither
//!    covers Low — at most X are (step 1), so at least the F − X cheapest ρ are in the sum.
//!    Hence a third total, `10 (C + X) + max(10 · A_min(X), Σ of the F − X cheapest ρ)`,
//!    minimised over X in 0..=F with `A_min(X) ≤ C + X + N` (step 3's `A ≤ C + X + N`;
//!    κ ≤ C makes X = F always allowed, and beyond F each further landing costs 10 steps
//!    and pays for at most one join, every tree weight being at least 1, so it lowers
//!    `10 · A_min` by at most 10: the total does not fall).
//!    It drops the budgets and the diagonals, so it is the largest only where Far cells
//!    are few and scattered: on the dense maps, where it prices a lone Far cell at a whole
//!    action instead of a seventh of one.
//!
//! All prices are kept in sixtieths of a step (10 or 14 over 1 to 5 cells is whole then), the
//! second total in 56ths of those (an eighth or a seventh of an Ascend, a sixth of a
//! diagonal's 4 steps), so the bound is exact integer arithmetic, rounded up only at the end;
//! α is 10 steps over 1 to 8 cells, rounded down to a sixtieth (600 sixtieths / 7 is not whole),
//! which only lowers the third total.
//!
//! The argument leaves out what a tour costs: flying High between Close cells over cells
//! already seen, a Descend onto a Close cell far from the others followed by an Ascend that
//! sees nothing new when the drone's neighbours were covered, Low moves over seen cells. So on
//! sparse maps the good policies still take about twice the bound. (A budget that gives a
//! Close cell with no Close neighbour no Ascend share was tried: it is sound, but X landings
//! can carry such cells, two per landing, and on the nominal maps it moved no bound.)
mod exact;
mod separation;
mod work;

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
/// // The Close centre takes a Low action (10 steps), one Ascend sees the 7 other Far cells.
/// assert_eq!(bound.work, 20);
/// ```
pub fn lower_bound(env: &Environment, start: Position, drones: u32) -> LowerBound {
    let footprint = env.footprint();
    let at = |ground, altitude| DronePosition { ground, altitude };
    let field = DistanceField::new(footprint, at(start, Altitude::Low), true);
    let reach = |p: DronePosition| field.time_to(p).unwrap_or(Time::MAX);
    let mut distance = 0;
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
    }
    LowerBound {
        distance,
        work: work::work_bound(env, start, drones),
    }
}
