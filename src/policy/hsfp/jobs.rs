//! hsfp's units of work and how the crew moves them: a territory still to sweep at High or a
//! Low tour, estimated from what is known now.

use std::collections::VecDeque;

use crate::planning::octile;
use crate::policy::crew::{Member, Share, cheapest_place};
use crate::world::{
    Altitude, DetailReq, DronePosition, EnvironmentInfo, Patch, PatchInfo, Position, Time,
    WorldView, find_drone,
};

use super::Survey;

/// Steps per cell of High sweeping: one 10-step move reveals a row of three cells.
const HIGH_PER_CELL: f64 = 10.0 / 3.0;
/// A steal must promise to finish at least this much sooner.
const STEAL_GAIN: f64 = 30.0;
/// Weight, in cells, of the assumed Close share against the share seen so far.
const PRIOR_CELLS: f64 = 20.0;

/// A unit of work of one drone.
#[derive(Clone, Debug)]
pub(super) enum Job {
    /// Sweep `order[start..end]` at High; `cursor` is the first cell that may be Unseen.
    /// When nothing in it is Unseen it becomes the tour of its Classified cells.
    Sweep {
        start: usize,
        cursor: usize,
        end: usize,
    },
    /// Cover `cells[next..]` at Low, in order.
    Tour { cells: Vec<Position>, next: usize },
}

/// A drone's share of the work: its jobs, done in turn.
#[derive(Clone, Debug, Default)]
pub(super) struct Jobs(pub(super) VecDeque<Job>);

/// What hsfp's estimates read.
pub(super) struct Ctx<'a, 'v> {
    pub(super) survey: &'a mut Survey,
    pub(super) view: &'a WorldView<'v>,
}

/// Estimated steps of the work left, from what is known now.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rates {
    /// Expected share of Close cells among the Unseen.
    close_share: f64,
    /// Steps of Low touring per Close cell: the spacing of Close cells at that share.
    per_close: f64,
}

impl Rates {
    pub(super) fn at_share(close_share: f64) -> Rates {
        let share = close_share.clamp(0.05, 1.0);
        Rates {
            close_share,
            per_close: 10.0 / share.sqrt(),
        }
    }

    /// The share of Close cells seen so far, pulled toward `prior` while little is seen.
    pub(super) fn from_knowledge(info: &EnvironmentInfo, prior: f64) -> Rates {
        let (mut seen, mut close) = (0.0, 0.0);
        for (_, k) in info.cells() {
            match k {
                PatchInfo::Unseen => continue,
                PatchInfo::Classified(_) | PatchInfo::FullyObserved(Patch(DetailReq::Close)) => {
                    close += 1.0
                }
                PatchInfo::FullyObserved(_) => {}
            }
            seen += 1.0;
        }
        Rates::at_share((close + prior * PRIOR_CELLS) / (seen + PRIOR_CELLS))
    }

    /// Work one cell of a territory still asks for.
    pub(super) fn cell(&self, k: Option<PatchInfo>) -> f64 {
        match k {
            Some(PatchInfo::Unseen) => HIGH_PER_CELL + self.close_share * self.per_close,
            Some(PatchInfo::Classified(_)) => self.per_close,
            _ => 0.0,
        }
    }
}

impl Survey {
    /// Estimated steps of `job` left for a drone at `at` (altitude included), and where and
    /// at which altitude it ends.
    pub(super) fn job_work(
        &self,
        job: &Job,
        at: DronePosition,
        info: &EnvironmentInfo,
        rates: &Rates,
    ) -> (f64, DronePosition) {
        match job {
            Job::Sweep { start, cursor, end } => {
                let climb = if at.altitude == Altitude::Low {
                    10.0
                } else {
                    0.0
                };
                let first = self.order[(*cursor).min(end - 1)];
                let work: f64 = self.order[*start..*end]
                    .iter()
                    .map(|&p| rates.cell(info.get(p)))
                    .sum();
                let end_at = DronePosition {
                    ground: self.order[end - 1],
                    altitude: Altitude::Low,
                };
                (climb + octile(at.ground, first) as f64 + work, end_at)
            }
            Job::Tour { cells, next } => {
                let Some(&first) = cells.get(*next) else {
                    return (0.0, at);
                };
                let drop = if at.altitude == Altitude::High {
                    10.0
                } else {
                    0.0
                };
                let path: Time = cells[*next..].windows(2).map(|w| octile(w[0], w[1])).sum();
                let end_at = DronePosition {
                    ground: cells[cells.len() - 1],
                    altitude: Altitude::Low,
                };
                (drop + (octile(at.ground, first) + path) as f64, end_at)
            }
        }
    }

    /// When `member`'s drone would have done `jobs`, and where it would be then.
    pub(super) fn finish_of<'j>(
        &self,
        member: &Member<Jobs>,
        view: &WorldView<'_>,
        rates: &Rates,
        jobs: impl Iterator<Item = &'j Job>,
    ) -> (f64, DronePosition) {
        let status = find_drone(view.ensemble, member.drone).map(|i| view.ensemble[i].1);
        let Some(status) = status else {
            let nowhere = DronePosition {
                ground: self.order[0],
                altitude: Altitude::Low,
            };
            return (f64::INFINITY, nowhere);
        };
        let mut t = (view.time + Time::from(status.steps_remaining())) as f64;
        let mut at = status.position();
        for job in jobs {
            let (work, end) = self.job_work(job, at, view.info, rates);
            t += work;
            at = end;
        }
        (t, at)
    }

    pub(super) fn first_cell(&self, job: &Job) -> Option<Position> {
        match job {
            // A territory seen to the end still has its tour to do, from where it begins.
            Job::Sweep { start, cursor, end } => {
                (start < end).then(|| self.order[(*cursor).min(end - 1)])
            }
            Job::Tour { cells, next } => cells.get(*next).copied(),
        }
    }
}

impl Share<Ctx<'_, '_>> for Jobs {
    type Piece = Job;
    /// The index in the heir's queue.
    type Place = usize;
    /// Where the victim's last job is cut.
    type Cut = usize;
    /// When the work ends (estimated steps).
    type PlaceCost = f64;
    /// When the work of both ends (estimated steps).
    type ClaimCost = f64;

    fn orphan(&mut self, ctx: &mut Ctx<'_, '_>) -> Vec<Job> {
        std::mem::take(&mut self.0)
            .into_iter()
            .filter(|job| ctx.survey.first_cell(job).is_some())
            .collect()
    }

    /// The place in the heir's queue (after the job it is doing) that finishes the job
    /// soonest.
    fn place(
        members: &[Member<Jobs>],
        h: usize,
        job: &Job,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(f64, usize)> {
        let rates = ctx.survey.rates(ctx.view);
        let survey = &*ctx.survey;
        cheapest_place(&members[h].share.0, job, |queue| {
            survey.finish_of(&members[h], ctx.view, &rates, queue).0
        })
    }

    /// A territory that continues one the heir already has joins it, so its sweep carries
    /// straight on.
    fn receive(&mut self, job: Job, index: usize, _: &mut Ctx<'_, '_>) {
        self.0.insert(index, job);
        join_contiguous(&mut self.0);
    }

    /// The far end of the victim's last job (territory still to sweep, or the end of a
    /// tour), cut where both finish soonest, when that is at least [`STEAL_GAIN`] sooner
    /// than the victim alone.
    fn claim(
        members: &[Member<Jobs>],
        v: usize,
        _thief: usize,
        at: DronePosition,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(f64, usize)> {
        let view = ctx.view;
        let now = view.time as f64;
        let rates = ctx.survey.rates(view);
        let survey = &*ctx.survey;
        let info = view.info;
        let victim = &members[v];
        if !victim.operational {
            return None;
        }
        let last = victim.share.0.back()?;
        let (finish, _) = survey.finish_of(victim, view, &rates, victim.share.0.iter());
        let only = victim.share.0.len() == 1;
        let mut best: Option<(f64, usize)> = None;
        let mut consider = |both: f64, cut: usize| {
            if both + STEAL_GAIN <= finish && best.is_none_or(|(b, _)| both < b) {
                best = Some((both, cut));
            }
        };
        match last {
            Job::Sweep { start, cursor, end } => {
                let climb = if at.altitude == Altitude::Low {
                    10.0
                } else {
                    0.0
                };
                // The victim keeps at least the cell it is working toward.
                let lowest = if only { cursor + 1 } else { *start };
                let mut tail = 0.0;
                for cut in (lowest..*end).rev() {
                    tail += rates.cell(info.get(survey.order[cut]));
                    let thief = now + climb + octile(at.ground, survey.order[cut]) as f64 + tail;
                    consider((finish - tail).max(thief), cut);
                }
            }
            Job::Tour { cells, next } => {
                let drop = if at.altitude == Altitude::High {
                    10.0
                } else {
                    0.0
                };
                let lowest = if only { next + 1 } else { *next };
                let mut tail = 0.0;
                for cut in (lowest..cells.len()).rev() {
                    if cut + 1 < cells.len() {
                        tail += octile(cells[cut], cells[cut + 1]) as f64;
                    }
                    let link = if cut > 0 {
                        octile(cells[cut - 1], cells[cut]) as f64
                    } else {
                        0.0
                    };
                    let thief = now + drop + octile(at.ground, cells[cut]) as f64 + tail;
                    consider((finish - tail - link).max(thief), cut);
                }
            }
        }
        best
    }

    fn take(
        members: &mut [Member<Jobs>],
        v: usize,
        thief: usize,
        cut: usize,
        at: DronePosition,
        ctx: &mut Ctx<'_, '_>,
    ) -> bool {
        let jobs = &mut members[v].share.0;
        let taken = match jobs.back_mut() {
            Some(Job::Sweep { start, end, .. }) => {
                let taken = Job::Sweep {
                    start: cut,
                    cursor: cut,
                    end: *end,
                };
                *end = cut;
                if *start == cut {
                    jobs.pop_back();
                }
                taken
            }
            Some(Job::Tour { cells, next }) => {
                let tail = cells.split_off(cut);
                if *next >= cells.len() {
                    jobs.pop_back();
                }
                let cells = ctx.survey.tour(ctx.view, at.ground, &tail);
                Job::Tour { cells, next: 0 }
            }
            None => return false,
        };
        members[thief].share.0.push_back(taken);
        true
    }
}

/// Joins each territory still to sweep with the one after it when that one continues it in
/// the sweep order.
fn join_contiguous(jobs: &mut VecDeque<Job>) {
    let mut i = 0;
    while i + 1 < jobs.len() {
        if let (
            Job::Sweep { end, .. },
            Job::Sweep {
                start,
                end: next_end,
                ..
            },
        ) = (&jobs[i], &jobs[i + 1])
            && end == start
        {
            let next_end = *next_end;
            if let Job::Sweep { end, .. } = &mut jobs[i] {
                *end = next_end;
            }
            jobs.remove(i + 1);
        } else {
            i += 1;
        }
    }
}
