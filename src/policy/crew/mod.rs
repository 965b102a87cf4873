//! The team framework every team policy is built on: a crew of drones, each with its share
//! of the work and the route it is flying, which hands a failed drone's work over and lets an
//! idle drone take work from another, once for every policy.
//!
//! A policy plans the work and says, by implementing [`Share`], how a share is estimated, cut
//! and joined; the crew decides who gets what: a failed drone's pieces go, one by one, to the
//! operational drone that takes each at the least cost, and an idle drone takes from the drone
//! whose claim is the best (ties go to the lower slot, always).

mod route;

pub(crate) use route::{Climb, Flight, Paths, Route};

use std::collections::VecDeque;

use crate::world::{
    Action, Drone, DronePosition, NextActions, Position, Time, WorldView, find_drone,
};

/// One drone of the crew.
#[derive(Clone, Debug)]
pub(crate) struct Member<S> {
    pub drone: Drone,
    /// False once the drone has left the ensemble (it failed).
    pub operational: bool,
    /// The work it still has.
    pub share: S,
    /// The route it is flying to its goal.
    pub route: Route,
    /// No take-over is tried for it before this time ([`Crew::take_over_every`]).
    pub retry_after: Time,
}

/// A drone's share of the work, as the crew hands it over and splits it. `C` is what the
/// estimates read besides the members (the plan, the view).
pub(crate) trait Share<C>: Sized {
    /// A piece of work handed from a failed drone to another.
    type Piece;
    /// Where in a share a piece goes.
    type Place;
    /// Where a share is cut for an idle drone.
    type Cut;
    /// How good a place for a piece is: lower is better.
    type PlaceCost: PartialOrd + Copy;
    /// How good a claim on a victim's work is: lower is better.
    type ClaimCost: PartialOrd + Copy;

    /// Empties a failed drone's share into the pieces to hand over, in the order they go.
    fn orphan(&mut self, ctx: &mut C) -> Vec<Self::Piece>;

    /// Where `heir` (slot `h`) would best take `piece`, and the cost; `None` when it cannot.
    fn place(
        members: &[Member<Self>],
        h: usize,
        piece: &Self::Piece,
        ctx: &mut C,
    ) -> Option<(Self::PlaceCost, Self::Place)>;

    /// Takes `piece` at `place`.
    fn receive(&mut self, piece: Self::Piece, place: Self::Place, ctx: &mut C);

    /// What the idle drone in slot `thief`, at `at`, would take from slot `victim`, and how
    /// good that is; `None` when there is nothing worth taking.
    fn claim(
        members: &[Member<Self>],
        victim: usize,
        thief: usize,
        at: DronePosition,
        ctx: &mut C,
    ) -> Option<(Self::ClaimCost, Self::Cut)>;

    /// Moves the work at `cut` from `victim` to `thief`; whether anything moved.
    fn take(
        members: &mut [Member<Self>],
        victim: usize,
        thief: usize,
        cut: Self::Cut,
        at: DronePosition,
        ctx: &mut C,
    ) -> bool;
}

/// The drones of a team policy and their shares.
#[derive(Clone, Debug)]
pub(crate) struct Crew<S> {
    pub members: Vec<Member<S>>,
}

impl<S> Crew<S> {
    /// One member per `(drone, share)`, all operational.
    pub(crate) fn new(shares: impl IntoIterator<Item = (Drone, S)>) -> Crew<S> {
        Crew {
            members: shares
                .into_iter()
                .map(|(drone, share)| Member {
                    drone,
                    operational: true,
                    share,
                    route: Route::default(),
                    retry_after: 0,
                })
                .collect(),
        }
    }

    /// The slot of `drone`.
    pub(crate) fn slot(&self, drone: Drone) -> Option<usize> {
        self.members.iter().position(|m| m.drone == drone)
    }

    /// The drone of each slot.
    pub(crate) fn drones(&self) -> Vec<Drone> {
        self.members.iter().map(|m| m.drone).collect()
    }

    /// Marks the drones that left the ensemble since the last call as failed and hands
    /// each one's pieces over, in slot order: each piece to the operational member that
    /// places it at the least cost.
    pub(crate) fn hand_over_failed<C>(&mut self, view: &WorldView<'_>, ctx: &mut C)
    where
        S: Share<C>,
    {
        for f in 0..self.members.len() {
            let member = &mut self.members[f];
            if !member.operational || find_drone(view.ensemble, member.drone).is_some() {
                continue;
            }
            member.operational = false;
            member.route.clear();
            for piece in member.share.orphan(ctx) {
                let mut best: Option<(S::PlaceCost, usize, S::Place)> = None;
                for h in (0..self.members.len()).filter(|&h| self.members[h].operational) {
                    if let Some((cost, place)) = S::place(&self.members, h, &piece, ctx)
                        && best.as_ref().is_none_or(|(b, _, _)| cost < *b)
                    {
                        best = Some((cost, h, place));
                    }
                }
                if let Some((_, h, place)) = best {
                    self.members[h].share.receive(piece, place, ctx);
                }
            }
        }
    }

    /// Lets the idle drone in slot `thief`, at `at`, take work from the member with the best
    /// claim; whether it took something.
    pub(crate) fn take_over<C>(&mut self, thief: usize, at: DronePosition, ctx: &mut C) -> bool
    where
        S: Share<C>,
    {
        let mut best: Option<(S::ClaimCost, usize, S::Cut)> = None;
        for v in (0..self.members.len()).filter(|&v| v != thief) {
            if let Some((cost, cut)) = S::claim(&self.members, v, thief, at, ctx)
                && best.as_ref().is_none_or(|(b, _, _)| cost < *b)
            {
                best = Some((cost, v, cut));
            }
        }
        match best {
            Some((_, v, cut)) => S::take(&mut self.members, v, thief, cut, at, ctx),
            None => false,
        }
    }

    /// [`Crew::take_over`], tried at most once every `retry` steps for a drone that found
    /// nothing: the others' work has changed by then.
    pub(crate) fn take_over_every<C>(
        &mut self,
        thief: usize,
        at: DronePosition,
        now: Time,
        retry: Time,
        ctx: &mut C,
    ) -> bool
    where
        S: Share<C>,
    {
        if now < self.members[thief].retry_after {
            return false;
        }
        let took = self.take_over(thief, at, ctx);
        if !took {
            self.members[thief].retry_after = now + retry;
        }
        took
    }
}

/// The place in `queue` for `piece` (after its front, which its drone is working on, when it
/// has one) where `cost` of the queue with the piece in it is least, and that cost; ties to
/// the earlier place.
pub(crate) fn cheapest_place<'a, P, C: PartialOrd + Copy>(
    queue: &'a VecDeque<P>,
    piece: &'a P,
    mut cost: impl FnMut(&mut dyn Iterator<Item = &'a P>) -> C,
) -> Option<(C, usize)> {
    let mut best: Option<(C, usize)> = None;
    for index in usize::from(!queue.is_empty())..=queue.len() {
        let mut with = queue
            .iter()
            .take(index)
            .chain(std::iter::once(piece))
            .chain(queue.iter().skip(index));
        let c = cost(&mut with);
        if best.is_none_or(|(b, _)| c < b) {
            best = Some((c, index));
        }
    }
    best
}

/// Commands every waiting drone of `drones` (the crew's, by slot): `decide` gives the action
/// of the drone in a slot (none when it has nothing to do now).
pub(crate) fn command_waiting(
    view: &WorldView<'_>,
    drones: &[Drone],
    mut decide: impl FnMut(usize, DronePosition) -> Option<Action>,
) -> NextActions {
    view.waiting_drones()
        .filter_map(|(drone, at)| {
            let slot = drones.iter().position(|&d| d == drone)?;
            Some((drone, decide(slot, at)?))
        })
        .collect()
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
