//! `lsp`, the Low Sweep Policy (thesis section 3.1.2): drones stay Low and snake across the
//! footprint one column at a time — up the first column, down the next, and so on.
//!
//! The thesis mentions "a few exceptions" for footprints more complex than a rectangle. Here
//! they are: the sweep order is fixed once from the footprint ([`boustrophedon`] with bands one
//! column wide); a drone always flies to the next cell of its share of that order that is not
//! yet FullyObserved, in one move when it is a neighbour and otherwise by a shortest ground
//! route (a column broken by a gap, a cell another drone already saw). One drone on the
//! thesis's 3×3 map thus flies N, N, E, S, S, E, N, N (80 steps), and E six times on its
//! 1×7 strip (60 steps).
//!
//! With k drones the order is cut into at most k contiguous pieces of balanced work, counting
//! each drone's flight from the start to its piece ([`balanced_split`]). A drone that fails
//! leaves its unswept cells to the drone that will be free soonest; a drone with nothing left
//! to do takes the far end of the longest remaining piece when that finishes the sweep sooner.

use std::collections::VecDeque;
use std::ops::Range;

use crate::planning::{DistanceField, GroundDistance, balanced_split, boustrophedon, octile};
use crate::world::{
    Action, Altitude, DronePosition, Footprint, NextActions, Position, Time, WorldView, find_drone,
};

use super::crew::{
    Climb, Crew, Flight, Member, Paths, Share, cheapest_place, command_waiting, deployment_cell,
};
use super::{Annotation, NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError};

/// A steal must promise to finish at least this much sooner, so drones do not trade cells
/// back and forth over estimates.
const STEAL_GAIN: Time = 30;
/// After a steal finds nothing worth taking, the idle drone looks again this much later
/// (one move's worth of steps: the others' work has changed by then).
const STEAL_RETRY: Time = 10;

/// The Low Sweep Policy; see the module documentation.
#[derive(Clone, Debug)]
pub struct LowSweepPolicy {
    /// Whether drones that finish their piece take over part of another's.
    steal: bool,
    /// Built from the footprint at the first decision of a scenario.
    plan: Option<Plan>,
}

impl LowSweepPolicy {
    /// A Low Sweep; `steal` lets idle drones take over the end of the longest remaining piece.
    pub fn new(steal: bool) -> LowSweepPolicy {
        LowSweepPolicy { steal, plan: None }
    }
}

/// How lsp's drones fly: Low all the way, straight where they can.
const FLIGHT: Flight = Flight {
    ascend: Climb::AtOnce,
    descend: Climb::AtOnce,
    paths: Paths::Straight,
};

#[derive(Clone, Debug)]
struct Plan {
    sweep: Sweep,
    crew: Crew<Pieces>,
}

/// The sweep order and the time to fly along it.
#[derive(Clone, Debug)]
struct Sweep {
    order: Vec<Position>,
    /// `prefix[i]`: time to fly along the order from `order[0]` to `order[i]`.
    prefix: Vec<Time>,
}

/// A drone's share of the sweep: ranges of the order, swept in turn; the front range's start
/// is the next cell not yet known to be FullyObserved.
#[derive(Clone, Debug, Default)]
struct Pieces(VecDeque<Range<usize>>);

/// What lsp's estimates read.
struct Ctx<'a, 'v> {
    sweep: &'a Sweep,
    view: &'a WorldView<'v>,
}

impl Plan {
    fn new(view: &WorldView<'_>) -> Plan {
        let footprint = view.info.footprint();
        let start = deployment_cell(view);
        let order = boustrophedon(footprint, start, 1);
        let mut distance = GroundDistance::new();
        let mut prefix = Vec::with_capacity(order.len());
        let mut total = 0;
        for (i, &cell) in order.iter().enumerate() {
            if i > 0 {
                total += distance.between(footprint, order[i - 1], cell);
            }
            prefix.push(total);
        }
        let drones = view.ensemble.len();
        let pieces = if drones <= 1 {
            std::iter::once(0..order.len()).collect()
        } else {
            let from_start = DistanceField::new(
                footprint,
                DronePosition {
                    ground: start,
                    altitude: Altitude::Low,
                },
                false,
            );
            let enter = |a: usize| {
                from_start
                    .time_to(DronePosition {
                        ground: order[a],
                        altitude: Altitude::Low,
                    })
                    .unwrap_or(Time::MAX / 4)
            };
            balanced_split(order.len(), drones, enter, |a, b| prefix[b - 1] - prefix[a])
        };
        let mut pieces = pieces.into_iter();
        let crew = Crew::new(
            view.ensemble
                .iter()
                .map(|&(drone, _)| (drone, Pieces(pieces.next().into_iter().collect()))),
        );
        Plan {
            sweep: Sweep { order, prefix },
            crew,
        }
    }

    fn decide(
        &mut self,
        slot: usize,
        at: DronePosition,
        view: &WorldView<'_>,
        steal: bool,
    ) -> Option<Action> {
        let footprint: &Footprint = view.info.footprint();
        let mut ctx = Ctx {
            sweep: &self.sweep,
            view,
        };
        loop {
            let member = &mut self.crew.members[slot];
            if let Some(target) = self.sweep.next_target(&mut member.share, view) {
                return member
                    .route
                    .step(footprint, at, DronePosition::low(target), FLIGHT);
            }
            if !steal
                || !self
                    .crew
                    .take_over_every(slot, at, view.time, STEAL_RETRY, &mut ctx)
            {
                return None;
            }
        }
    }
}

impl Sweep {
    /// Time to sweep `order[a..b]` once at `order[a]`.
    fn span(&self, r: &Range<usize>) -> Time {
        self.prefix[r.end - 1] - self.prefix[r.start]
    }

    /// Drops the cells at the front of `pieces` that are FullyObserved; returns the next cell
    /// to sweep.
    fn next_target(&self, pieces: &mut Pieces, view: &WorldView<'_>) -> Option<Position> {
        let pieces = &mut pieces.0;
        while let Some(r) = pieces.front_mut() {
            while r.start < r.end
                && view
                    .info
                    .get(self.order[r.start])
                    .is_none_or(|k| k.is_fully_observed())
            {
                r.start += 1;
            }
            if r.start < r.end {
                return Some(self.order[r.start]);
            }
            pieces.pop_front();
        }
        None
    }

    /// When `member`'s drone would have swept `pieces`, and where it would be then.
    fn finish_of<'r>(
        &self,
        member: &Member<Pieces>,
        view: &WorldView<'_>,
        pieces: impl Iterator<Item = &'r Range<usize>>,
    ) -> (Time, Position) {
        let status = find_drone(view.ensemble, member.drone).map(|i| view.ensemble[i].1);
        let (mut t, mut at) = status.map_or((Time::MAX / 4, self.order[0]), |s| {
            (
                view.time + Time::from(s.steps_remaining()),
                s.position().ground,
            )
        });
        for r in pieces.filter(|r| !r.is_empty()) {
            t += octile(at, self.order[r.start]) + self.span(r);
            at = self.order[r.end - 1];
        }
        (t, at)
    }
}

impl Share<Ctx<'_, '_>> for Pieces {
    type Piece = Range<usize>;
    /// The index in the heir's queue.
    type Place = usize;
    /// The first cell of the victim's last piece that the thief takes.
    type Cut = usize;
    /// When the work ends.
    type PlaceCost = Time;
    /// When the work of both ends.
    type ClaimCost = Time;

    fn orphan(&mut self, _: &mut Ctx<'_, '_>) -> Vec<Range<usize>> {
        std::mem::take(&mut self.0)
            .into_iter()
            .filter(|r| !r.is_empty())
            .collect()
    }

    /// The place in the heir's queue (after the piece it is sweeping) that finishes it
    /// soonest.
    fn place(
        members: &[Member<Pieces>],
        h: usize,
        piece: &Range<usize>,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(Time, usize)> {
        cheapest_place(&members[h].share.0, piece, |queue| {
            ctx.sweep.finish_of(&members[h], ctx.view, queue).0
        })
    }

    /// A piece that continues one the heir already has joins it, so its sweep carries
    /// straight on.
    fn receive(&mut self, piece: Range<usize>, index: usize, _: &mut Ctx<'_, '_>) {
        self.0.insert(index, piece);
        join_contiguous(&mut self.0);
    }

    /// The far end of the victim's last piece, cut where both finish soonest, when that is
    /// at least [`STEAL_GAIN`] sooner than the victim alone.
    fn claim(
        members: &[Member<Pieces>],
        v: usize,
        _thief: usize,
        at: DronePosition,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(Time, usize)> {
        let (sweep, view) = (ctx.sweep, ctx.view);
        let victim = &members[v];
        if !victim.operational {
            return None;
        }
        let pieces = &victim.share.0;
        let last = pieces.back().filter(|r| !r.is_empty())?;
        let (finish, _) = sweep.finish_of(victim, view, pieces.iter());
        // The victim keeps at least the cell it is flying to.
        let lowest = if pieces.len() > 1 {
            last.start
        } else {
            last.start + 1
        };
        let mut best: Option<(Time, usize)> = None;
        for cut in lowest..last.end {
            let tail = cut..last.end;
            let given_up = sweep.span(&tail)
                + if cut > last.start {
                    sweep.prefix[cut] - sweep.prefix[cut - 1]
                } else {
                    0
                };
            let both = (finish - given_up.min(finish))
                .max(view.time + octile(at.ground, sweep.order[cut]) + sweep.span(&tail));
            if both + STEAL_GAIN <= finish && best.is_none_or(|(b, _)| both < b) {
                best = Some((both, cut));
            }
        }
        best
    }

    fn take(
        members: &mut [Member<Pieces>],
        v: usize,
        thief: usize,
        cut: usize,
        _: DronePosition,
        _: &mut Ctx<'_, '_>,
    ) -> bool {
        let pieces = &mut members[v].share.0;
        let Some(last) = pieces.back_mut() else {
            return false;
        };
        let tail = cut..last.end;
        last.end = cut;
        if last.start >= last.end {
            pieces.pop_back();
        }
        members[thief].share.0.push_back(tail);
        true
    }
}

/// Joins each piece with the one after it when that one continues it in the sweep order.
fn join_contiguous(pieces: &mut VecDeque<Range<usize>>) {
    let mut i = 0;
    while i + 1 < pieces.len() {
        if pieces[i].end == pieces[i + 1].start {
            pieces[i].end = pieces[i + 1].end;
            pieces.remove(i + 1);
        } else {
            i += 1;
        }
    }
}

crate::policy_params! {
    /// The parameter of [`LowSweepPolicy`].
    pub struct LspParams {
        steal: bool = true;
            "whether a drone that finishes its piece takes over the far end of the longest remaining one",
    }
}

impl NamedPolicy for LowSweepPolicy {
    const NAME: &'static str = "lsp";
    const SUMMARY: &'static str = "Low Sweep (thesis 3.1.2): snake column by column at Low; k drones split the sweep into balanced pieces";
    type Params = LspParams;
    fn build(p: LspParams, _: &PolicyContext) -> Result<LowSweepPolicy, PolicyError> {
        Ok(LowSweepPolicy::new(p.steal))
    }
}

impl Policy for LowSweepPolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let plan = self.plan.get_or_insert_with(|| Plan::new(view));
        let mut ctx = Ctx {
            sweep: &plan.sweep,
            view,
        };
        plan.crew.hand_over_failed(view, &mut ctx);
        let drones = plan.crew.drones();
        command_waiting(view, &drones, |slot, at| {
            plan.decide(slot, at, view, self.steal)
        })
    }

    /// Each operational drone's territory: the cells of the sweep order it has still to
    /// sweep (some may have been seen by others since).
    fn annotations(&self) -> Vec<Annotation> {
        let Some(plan) = &self.plan else {
            return Vec::new();
        };
        plan.crew
            .members
            .iter()
            .filter(|m| m.operational && !m.share.0.is_empty())
            .map(|m| Annotation::Territory {
                drone: m.drone,
                cells: m
                    .share
                    .0
                    .iter()
                    .flat_map(|r| plan.sweep.order[r.clone()].iter().copied())
                    .collect(),
            })
            .collect()
    }
}

impl PersistentPolicy for LowSweepPolicy {
    /// The sweep is planned from each scenario's own footprint; nothing carries over.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.plan = None;
    }
}
