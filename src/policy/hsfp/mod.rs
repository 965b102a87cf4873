//! `hsfp`, the High Sweep First Policy (thesis section 3.1.1): ascend, sweep at High until
//! nothing is Unseen, then descend and cover the Classified Close cells with a short tour.
//!
//! The High sweep follows lanes three cells apart, so each High view covers new cells: the
//! footprint's [`boustrophedon`] order with bands three columns wide. A drone always looks at
//! the first Unseen cell *u* of its share of that order and flies to the High position, among
//! those that see *u*, that reveals the most Unseen cells per step of flight (on a tie: the
//! one nearest the lane's centre just beyond *u*, then the nearest). On the thesis's 3×3 map
//! that is (1, 1), reached by NE, after which the drone descends over the Close centre
//! (34 steps); on its 1×7 strip it flies East five times, descends, and tours the Close cells
//! E, W, W, … (130 steps). The Low tour is the nearest-neighbour tour over exact ground
//! distances, shortened by 2-opt and Or-opt ([`open_tour`]).
//!
//! With k drones the order is cut into at most k contiguous territories of balanced
//! estimated work ([`balanced_split`]: flight from the start, High sweeping, and the Low tour
//! an assumed share of Close cells would need). Each drone sweeps its territory at High, then
//! tours its Classified cells. A drone that fails leaves its unfinished work to the drone that
//! will be free soonest; a drone with nothing left takes the far end of the remaining work
//! (territory still to sweep, or the end of a tour) that finishes everything soonest.

use crate::planning::{
    DistanceField, GroundDistance, balanced_split, boustrophedon, chebyshev, octile, open_tour,
};
use crate::world::{
    Action, Altitude, DronePosition, EnvironmentInfo, NextActions, PatchInfo, Position, Time,
    WorldView, block_around,
};

mod jobs;

use jobs::{Ctx, Job, Jobs, Rates};

use super::crew::{Climb, Crew, Flight, Paths, command_waiting, deployment_cell};
use super::{Annotation, NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError};

/// Width of a High lane: a High drone sees a 3×3 block.
const LANE: u32 = 3;
/// After a steal finds nothing worth taking, the idle drone looks again this much later.
const STEAL_RETRY: Time = 10;
/// The High Sweep First Policy; see the module documentation.
#[derive(Clone, Debug)]
pub struct HighSweepFirstPolicy {
    /// Assumed share of Close cells, for dividing work before anything is seen.
    close_share: f64,
    /// Whether drones that finish their work take over part of another's.
    steal: bool,
    plan: Option<Plan>,
}

impl HighSweepFirstPolicy {
    /// A High Sweep First; `close_share` (0 to 1) is the share of Close cells assumed before
    /// any is seen; `steal` lets idle drones take over the end of another's work.
    pub fn new(close_share: f64, steal: bool) -> HighSweepFirstPolicy {
        HighSweepFirstPolicy {
            close_share: close_share.clamp(0.0, 1.0),
            steal,
            plan: None,
        }
    }
}

/// How hsfp's drones fly: up or down at once, straight where they can.
const FLIGHT: Flight = Flight {
    ascend: Climb::AtOnce,
    descend: Climb::AtOnce,
    paths: Paths::Straight,
};

#[derive(Clone, Debug)]
struct Plan {
    survey: Survey,
    crew: Crew<Jobs>,
}

/// The sweep order and what the work estimates need.
#[derive(Clone, Debug)]
struct Survey {
    order: Vec<Position>,
    /// West edge of the first lane band.
    x0: i32,
    /// Per band of three columns: whether it is swept northward.
    up: Vec<bool>,
    distance: GroundDistance,
    close_prior: f64,
    /// The work estimate of the last time step that needed one (a scan of the map).
    rates: Option<(Time, Rates)>,
}

impl Plan {
    fn new(view: &WorldView<'_>, close_prior: f64) -> Plan {
        let footprint = view.info.footprint();
        let start = deployment_cell(view);
        let order = boustrophedon(footprint, start, LANE);
        let x0 = footprint.grid().origin().0;
        let bands = (footprint.grid().width() as usize).div_ceil(LANE as usize);
        let mut up = vec![true; bands];
        let band = |p: Position| ((p.0 - x0) / LANE as i32) as usize;
        for w in order.windows(2) {
            if band(w[0]) == band(w[1]) && w[0].1 != w[1].1 {
                up[band(w[0])] = w[1].1 > w[0].1;
            }
        }
        let drones = view.ensemble.len();
        let jobs = if drones <= 1 {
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
            // In thirds of a step, so the High sweep's 10/3 steps per cell stay whole.
            let rates = Rates::at_share(close_prior);
            let per_cell = (3.0 * rates.cell(Some(PatchInfo::Unseen))).round() as u64;
            let enter = |a: usize| {
                let fly = from_start
                    .time_to(DronePosition {
                        ground: order[a],
                        altitude: Altitude::Low,
                    })
                    .unwrap_or(Time::MAX / 8);
                3 * (10 + fly)
            };
            balanced_split(order.len(), drones, enter, |a, b| per_cell * (b - a) as u64)
        };
        let mut jobs = jobs.into_iter();
        let crew = Crew::new(view.ensemble.iter().map(|&(drone, _)| {
            let job = jobs.next().map(|r| Job::Sweep {
                start: r.start,
                cursor: r.start,
                end: r.end,
            });
            (drone, Jobs(job.into_iter().collect()))
        }));
        Plan {
            survey: Survey {
                order,
                x0,
                up,
                distance: GroundDistance::new(),
                close_prior,
                rates: None,
            },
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
        let info = view.info;
        loop {
            let survey = &mut self.survey;
            let member = &mut self.crew.members[slot];
            let Some(job) = member.share.0.front_mut() else {
                let mut ctx = Ctx { survey, view };
                if !steal
                    || !self
                        .crew
                        .take_over_every(slot, at, view.time, STEAL_RETRY, &mut ctx)
                {
                    return None;
                }
                continue;
            };
            match job {
                Job::Sweep { start, cursor, end } => {
                    while *cursor < *end
                        && info.get(survey.order[*cursor]) != Some(PatchInfo::Unseen)
                    {
                        *cursor += 1;
                    }
                    if *cursor < *end {
                        let u = survey.order[*cursor];
                        let target = DronePosition::high(survey.vantage(u, at.ground, view));
                        return member.route.step(info.footprint(), at, target, FLIGHT);
                    }
                    let classified: Vec<Position> = survey.order[*start..*end]
                        .iter()
                        .copied()
                        .filter(|&p| matches!(info.get(p), Some(PatchInfo::Classified(_))))
                        .collect();
                    let cells = survey.tour(view, at.ground, &classified);
                    member.share.0[0] = Job::Tour { cells, next: 0 };
                }
                Job::Tour { cells, next } => {
                    while *next < cells.len()
                        && info.get(cells[*next]).is_none_or(|k| k.is_fully_observed())
                    {
                        *next += 1;
                    }
                    if *next == cells.len() {
                        member.share.0.pop_front();
                        continue;
                    }
                    let target = DronePosition::low(cells[*next]);
                    return member.route.step(info.footprint(), at, target, FLIGHT);
                }
            }
        }
    }
}

impl Survey {
    /// The work estimate for this time step, computed once per step however many drones ask.
    fn rates(&mut self, view: &WorldView<'_>) -> Rates {
        match self.rates {
            Some((t, rates)) if t == view.time => rates,
            _ => {
                let rates = Rates::from_knowledge(view.info, self.close_prior);
                self.rates = Some((view.time, rates));
                rates
            }
        }
    }

    /// A short Low tour through `cells` from `from` (nearest neighbour, then 2-opt and
    /// Or-opt over exact ground distances).
    fn tour(&mut self, view: &WorldView<'_>, from: Position, cells: &[Position]) -> Vec<Position> {
        let footprint = view.info.footprint();
        let distance = &mut self.distance;
        let mut dist = |a, b| distance.between(footprint, a, b);
        open_tour(footprint, from, cells, &mut dist, 0, 0)
    }

    /// The High position to fly to so as to see the Unseen cell `u`, from `from`.
    fn vantage(&self, u: Position, from: Position, view: &WorldView<'_>) -> Position {
        let footprint = view.info.footprint();
        let band = ((u.0 - self.x0) / LANE as i32) as usize;
        let centre = self.x0 + LANE as i32 * band as i32 + 1;
        let ideal = (
            centre,
            u.1 + if self.up.get(band).copied().unwrap_or(true) {
                1
            } else {
                -1
            },
        );
        // (revealed, flight, distance from the ideal, position)
        let mut best: Option<(u64, Time, u32, Position)> = None;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let p = (u.0 + dx, u.1 + dy);
                if !footprint.contains(p) {
                    continue;
                }
                // The octile time is exact on open ground, and a search per candidate per
                // move would cost more than the choice is worth where the ground is broken.
                let flight = octile(from, p);
                if flight == 0 {
                    continue;
                }
                let revealed = unseen_around(view.info, p);
                let off = chebyshev(p, ideal);
                let better = best.is_none_or(|(r, f, o, q)| {
                    // More revealed per step of flight, compared without division.
                    let (mine, theirs) = (revealed * f, r * flight);
                    mine > theirs || (mine == theirs && (off, flight, p) < (o, f, q))
                });
                if better {
                    best = Some((revealed, flight, off, p));
                }
            }
        }
        best.map_or(u, |(_, _, _, p)| p)
    }
}

/// Unseen cells in the 3×3 block a High drone over `p` sees.
fn unseen_around(info: &EnvironmentInfo, p: Position) -> u64 {
    block_around(p)
        .filter(|&q| info.get(q) == Some(PatchInfo::Unseen))
        .count() as u64
}

crate::policy_params! {
    /// The parameters of [`HighSweepFirstPolicy`].
    pub struct HsfpParams {
        close_percent: u64 = 50, check percent;
            "share of Close cells (0 to 100) assumed before any is seen, for dividing work among drones",
        steal: bool = true;
            "whether a drone that finishes its work takes over the far end of another's",
    }
}

fn percent(p: &u64) -> Result<(), &'static str> {
    if *p <= 100 {
        Ok(())
    } else {
        Err("an integer from 0 to 100")
    }
}

impl NamedPolicy for HighSweepFirstPolicy {
    const NAME: &'static str = "hsfp";
    const SUMMARY: &'static str = "High Sweep First (thesis 3.1.1): sweep High lanes until nothing is Unseen, then tour the Close cells Low";
    type Params = HsfpParams;
    fn build(p: HsfpParams, _: &PolicyContext) -> Result<HighSweepFirstPolicy, PolicyError> {
        Ok(HighSweepFirstPolicy::new(
            p.close_percent as f64 / 100.0,
            p.steal,
        ))
    }
}

impl Policy for HighSweepFirstPolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let plan = self
            .plan
            .get_or_insert_with(|| Plan::new(view, self.close_share));
        let mut ctx = Ctx {
            survey: &mut plan.survey,
            view,
        };
        plan.crew.hand_over_failed(view, &mut ctx);
        let drones = plan.crew.drones();
        command_waiting(view, &drones, |slot, at| {
            plan.decide(slot, at, view, self.steal)
        })
    }

    /// Each operational drone's territory still to sweep at High, then its Low tour still to
    /// fly (as a path).
    fn annotations(&self) -> Vec<Annotation> {
        let Some(plan) = &self.plan else {
            return Vec::new();
        };
        let mut items = Vec::new();
        for m in plan.crew.members.iter().filter(|m| m.operational) {
            let mut territory = Vec::new();
            let mut tour = Vec::new();
            for job in &m.share.0 {
                match job {
                    Job::Sweep { cursor, end, .. } => {
                        territory.extend_from_slice(
                            plan.survey.order.get(*cursor..*end).unwrap_or_default(),
                        );
                    }
                    Job::Tour { cells, next } => {
                        tour.extend_from_slice(cells.get(*next..).unwrap_or_default());
                    }
                }
            }
            if !territory.is_empty() {
                items.push(Annotation::Territory {
                    drone: m.drone,
                    cells: territory,
                });
            }
            if !tour.is_empty() {
                items.push(Annotation::Path {
                    drone: m.drone,
                    cells: tour,
                });
            }
        }
        items
    }
}

impl PersistentPolicy for HighSweepFirstPolicy {
    /// The sweep is planned from each scenario's own footprint; nothing carries over.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.plan = None;
    }
}
