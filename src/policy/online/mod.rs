//! The `online` policy: covers by territories and re-plans from what the drones learn.
//!
//! - A map that turns out dense (at least `dense_percent` % Close among the first cells
//!   known) is handed to one Low spanning-tree sweep, `mstc`'s ([`dense`]): where nearly
//!   every cell needs its Low visit anyway, no lane layout beats it. Until that is judged a
//!   Close start sweeps the tree, and a Far one the lanes until the cells known (a High
//!   view's worth at least) are `dense_percent` % Close; the tree is then planned from where
//!   the drones are, without the cells already covered. The judgement can turn either way,
//!   and is taken up again each time the cells known have doubled ([`dense::Review`]): the
//!   cells round the start need not be like the rest of the map. A review compares what the
//!   plans would still take, from the Close share of the cells learned since the last one:
//!   the tree's tours left against the lanes' estimate ([`lanes::Lanes::time_left`]), a
//!   fresh tree being planned to be weighed when a Low move per cell left is below the
//!   lanes; a turn must save a twentieth.
//! - Otherwise the footprint is cut into lanes walked boustrophedon-wise and chained across
//!   gaps by ground travel ([`ground`]: a notch in a ragged border is flown around): diagonal
//!   ones (a diagonal High step sees five new cells) unless cardinal 3-wide ones are clearly
//!   sooner, the layout chosen by simulating the team's High walk ([`territory`]); each drone
//!   gets a contiguous piece of that walk, balanced by estimated work including the ground
//!   travel from the shared start and between the rows of the piece, and walks it from
//!   whichever end is nearer the start.
//! - Row by row, a drone scans High or sweeps Low, from the Close density in its recent
//!   window ([`strategy`]); before anything is known, from whether its start cell is Close.
//!   A Low drone covers a row's cells in the shortest order, ending beside the next row. A
//!   High one steps onto the centre of a whole diagonal row in front of it; elsewhere (a row
//!   clipped by the border or partly seen, a lane's turn) it plans the shortest walk that
//!   sees its next few rows at once ([`cover_walk`]) and flies half of it before planning again.
//!   Before a jump to a row that is not beside the last one, a drone orders the rows it has
//!   left afresh from where it is ([`order`]): the greedy walk leaves runs behind.
//!   Close cells it classifies from High join its own list. When it turns to Low it first
//!   covers those near it (it would come back for them at the end); it covers the rest at the end
//!   with a short tour ([`close_tour`]: nearest neighbour, 2-opt and Or-opt over exact
//!   ground distances, then kicks that swap two runs of it). Once every drone has scanned
//!   its rows, the Close cells left are shared out afresh among the drones from where each
//!   will be free, so that their tours end together ([`team_tours`]): the drones end their
//!   scans at different times, and the first to finish its tour would otherwise fly across
//!   the map to take the tail of another's.
//! - On a sparse map (under `isolated_percent` % of the cells the team has seen Close), a drone about to scan
//!   its next row High first covers, on the spot, a small group of Close cells it is passing
//!   that no other Classified cell lies near ([`isolated`]): the tour's detour to a lone
//!   cluster costs more than the Descend and Ascend. On any map it also covers a Close cell
//!   beside it whose share of a tour (inserted between its two nearest Classified cells, less
//!   a charge for each Unseen cell around it) is more than Descend, Ascend and the step aside
//!   ([`detour`]).
//! - A drone that fails leaves its unfinished rows and Close cells to the live drone whose
//!   work ends nearest. A drone that runs out of work takes, from the drone with the most
//!   work left (the jumps between its rows counted), the tail of its rows or of its Close
//!   tour, whichever lets the two finish together soonest, its travel to the tail counted
//!   ([`work`], through the crew framework `policy::crew`); with nothing worth splitting it
//!   covers the nearest cell left. A drone whose rows left all lie far from it gives them to
//!   the drone whose walk passes them, when that saves enough and does not make that drone's work end much later than
//!   the team's ([`hand_over`]: a greedy chain can end a piece in rows beside another's).
//!
//! All state is kept between calls and updated only for drones that wait, so a call costs
//! little; nothing iterates a hash map, and the tour kicks draw from a fixed seed, so the
//! same map and options always give the same flight.
//!
//! The pieces: [`lanes`] (the team plan on the lanes), [`goal`] (a drone's next goal, an
//! ordered list of small goal sources), [`scan`] (the High scan of a row), [`work`] (a
//! drone's work and how the crew moves it), [`rows`] (lane geometry), [`territory`] (the
//! layout chosen and the pieces cut), and the helpers named above. Past measurements of these choices are in
//! `docs/experiments.md`.

mod close_tour;
mod cover_walk;
mod dense;
mod detour;
mod goal;
mod ground;
mod hand_over;
mod isolated;
mod lanes;
mod order;
mod rows;
mod scan;
mod strategy;
mod team_tours;
mod territory;
mod work;

use crate::world::{
    DetailReq, Drone, DronePosition, NextActions, PatchInfo, Position, Time, WorldView,
};

use super::mstc::low_sweep_from;
use super::tour_follower::TourFollower;
use super::{Annotation, NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError};
use lanes::Lanes;
use strategy::Strategy;

/// Steps a spanning-tree sweep takes per cell: a Low move.
const TREE_CELL_COST: u64 = 10;

crate::policy_params! {
    /// The tunable parameters of [`OnlinePolicy`] (the `--param` names).
    #[derive(Copy)]
    pub struct OnlineParams {
        close_percent: u32 = 50;
            "sweep Low where at least this percentage of the recently seen cells is Close, else scan High",
        window: usize = 16; "rows (of up to 5 cells) in each drone's density window",
        min_seen: u32 = 6; "cells the window needs before it is trusted over the team's density",
        cell_cost: u64 = 6; "estimated steps per cell when balancing territories against travel",
        steal_min: u64 = 150;
            "estimated steps of work a busy drone must have left before an idle one takes a share of it",
        dense_percent: u32 = 65;
            "hand the whole map to one Low spanning-tree sweep (as mstc) when at least this percentage of the first cells known is Close; above 100 never",
        dense_sample: u32 = 30; "cells the team must know before judging whether the map is dense",
        isolated_percent: u32 = 14;
            "while under this percentage of the cells seen is Close, a High drone covers a small lone group of Close cells it passes on the spot; 0 never",
    }
}

impl NamedPolicy for OnlinePolicy {
    const NAME: &'static str = "online";
    const SUMMARY: &'static str = "re-plans as it learns: a dense map goes to one Low spanning-tree sweep, any other to balanced (diagonal) lane territories, scanned High or swept Low per region by the Close density seen, lone Close cells covered on the spot, the rest by short Close tours shared out afresh when the scan ends; work of failed and idle drones rebalanced";
    type Params = OnlineParams;
    fn build(params: OnlineParams, ctx: &PolicyContext) -> Result<OnlinePolicy, PolicyError> {
        Ok(OnlinePolicy {
            horizon: ctx.time_limit,
            ..OnlinePolicy::new(params)
        })
    }
}

/// The `online` policy (see the module documentation).
#[derive(Clone, Debug)]
pub struct OnlinePolicy {
    params: OnlineParams,
    /// The scenario's time limit: the lanes cover what the drones can reach by then.
    horizon: Time,
    plan: Option<Lanes>,
    /// The spanning-tree sweep at Low that covers a dense map instead of the lanes ([`dense`]).
    tree: Option<TourFollower>,
    /// Whether the map has been judged dense or not; until then a Close start sweeps the
    /// tree and a Far one the lanes, until the cells known look dense
    /// ([`dense::looks_dense_so_far`]).
    judged: bool,
    /// When a settled judgement is next taken up again ([`dense::Review`]).
    review: Option<dense::Review>,
}

impl OnlinePolicy {
    /// The policy with `params`, planning for any time limit; a window or a cell cost of 0
    /// counts as 1.
    pub fn new(params: OnlineParams) -> OnlinePolicy {
        OnlinePolicy {
            params: OnlineParams {
                window: params.window.max(1),
                cell_cost: params.cell_cost.max(1),
                ..params
            },
            horizon: Time::MAX,
            plan: None,
            tree: None,
            judged: false,
            review: None,
        }
    }

    fn strategy(&self) -> Strategy {
        Strategy {
            close_density: f64::from(self.params.close_percent) / 100.0,
            min_seen: self.params.min_seen,
            isolated_percent: self.params.isolated_percent,
        }
    }
}

impl Policy for OnlinePolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let strategy = self.strategy();
        let (params, horizon) = (self.params, self.horizon);
        let first = self.plan.is_none();
        let plan = self
            .plan
            .get_or_insert_with(|| Lanes::new(view, &params, horizon));
        let drones = view.ensemble.len();
        let mut plant = false;
        if !self.judged {
            let dense = dense::looks_dense(view.info, params.dense_sample, params.dense_percent);
            self.judged = dense.is_some();
            if self.judged {
                self.review = Some(dense::Review::new(view.info, view.time, drones));
            }
            let close_start = first
                && params.dense_percent <= 100
                && matches!(view.info.get(plan.start),
                    Some(PatchInfo::FullyObserved(p)) if p.detail() == DetailReq::Close);
            // A Far start scans its lanes until the cells known (a High view's worth at
            // least) look dense; the test then goes on, and may still turn back to the lanes.
            let look =
                dense.is_none() && dense::looks_dense_so_far(view.info, params.dense_percent);
            if dense == Some(false) {
                self.tree = None;
            } else {
                plant = dense == Some(true) || close_start || look;
            }
        } else if let Some(review) = &mut self.review
            && let Some(sample) = review.due(view.info, view.time, drones, params.dense_percent)
        {
            // The plan estimated to take less from here on, the lanes' cost estimated from
            // the cells learned last against a tree's tours (known to the step), a fresh
            // tree planned only when a Low move per cell not covered is below the lanes.
            let lanes = plan.time_left(view, sample.recent);
            match &self.tree {
                Some(tree) if clearly_less(lanes, tree.time_left()) => self.tree = None,
                None if TREE_CELL_COST * sample.uncovered < lanes => {
                    let tree = low_sweep_from(view.info, plan.start, &positions(view));
                    if clearly_less(tree.time_left(), lanes) {
                        self.tree = Some(tree);
                    }
                }
                _ => {}
            }
        }
        if plant && self.tree.is_none() {
            self.tree = Some(low_sweep_from(view.info, plan.start, &positions(view)));
        }
        if let Some(tree) = &mut self.tree {
            return tree.next_move(view);
        }
        plan.next_move(view, &params, &strategy)
    }

    /// Once a dense map is handed over: the spanning tree and each drone's remaining tour.
    /// On a dense map the tree and each drone's tour on it; otherwise each live drone's
    /// rows still to cover (the one it is on first) as its territory, and its Close tour
    /// still to fly once it is in tour order.
    fn annotations(&self) -> Vec<Annotation> {
        if let Some(tree) = &self.tree {
            return tree.annotations();
        }
        let Some(plan) = &self.plan else {
            return Vec::new();
        };
        let mut items = Vec::new();
        for member in plan.crew.members.iter().filter(|m| m.operational) {
            let (drone, work) = (member.drone, &member.share);
            let territory: Vec<Position> = work
                .current
                .map(|(r, _)| r)
                .into_iter()
                .chain(work.rows.iter().copied())
                .flat_map(|r| plan.rows[r].cells.iter().copied())
                .collect();
            if !territory.is_empty() {
                items.push(Annotation::Territory {
                    drone,
                    cells: territory,
                });
            }
            if work.toured && !work.close.is_empty() {
                items.push(Annotation::Path {
                    drone,
                    cells: work.close.iter().copied().collect(),
                });
            }
        }
        items
    }
}

/// Whether a plan estimated at `a` steps is worth turning to from one at `b`: by a
/// twentieth at least, since the lanes' estimate is rough (on the nominal maps a turn to a
/// tree estimated 2–5 % cheaper was as often dearer) and a turn sends the drones elsewhere.
fn clearly_less(a: u64, b: u64) -> bool {
    20 * a < 19 * b
}

/// Where each drone is.
fn positions(view: &WorldView<'_>) -> Vec<(Drone, DronePosition)> {
    view.ensemble
        .iter()
        .map(|&(d, s)| (d, s.position()))
        .collect()
}

impl PersistentPolicy for OnlinePolicy {
    /// The next scenario is a new map: plan it afresh from its first view.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.plan = None;
        self.tree = None;
        self.judged = false;
        self.review = None;
    }
}
