//! A drone's work in `online` ([`Work`]: its rows, its Close cells, what it learned) and how
//! the crew moves it: a failed drone's work goes to the live drone whose own work ends
//! nearest to it; a drone that runs out of work takes the tail of the largest remaining piece
//! (rows or Close tour) that lets the two finish together, a failed drone's work first
//! (<https://en.wikipedia.org/wiki/Work_stealing>).

use std::cmp::Reverse;
use std::collections::VecDeque;

use crate::planning::{GroundDistance, octile};
use crate::policy::crew::{Member, Share};
use crate::world::{DronePosition, PatchInfo, Position, WorldView, find_drone};

use super::OnlineParams;
use super::close_tour::TourMemo;
use super::rows::{Row, jump};
use super::scan::ScanWalk;
use super::strategy::{DensityWindow, Mode};

/// Estimated steps to cover a Close cell of a tour, travel included.
pub(super) const CLOSE_COST: u64 = 15;

/// Steps per cell of a row swept Low.
pub(super) const LOW_CELL_COST: u64 = 10;

/// One drone's work, and what it learned. Kept after the drone fails, so its unfinished work
/// can be taken over.
#[derive(Clone, Debug)]
pub(super) struct Work {
    /// Rows still to cover, in walking order.
    pub rows: VecDeque<usize>,
    /// The row being covered and how.
    pub current: Option<(usize, Mode)>,
    /// Classified Close cells this drone must still visit.
    pub close: VecDeque<Position>,
    /// Whether `close` is in tour order from where the tour began.
    pub toured: bool,
    pub window: DensityWindow,
    /// The High walk the drone is following over its next rows ([`super::scan`]).
    pub scan: ScanWalk,
    /// Whether it has taken work from another drone; it then hands no rows over
    /// ([`super::hand_over`]): it would give back the far rows it took.
    pub took_over: bool,
    /// The tour last worked out for `close` while it was not kept ([`fair_close_keep`]).
    tour_memo: TourMemo,
}

impl Work {
    /// The rows `rows`, nothing else yet.
    pub(super) fn new(rows: VecDeque<usize>, window: usize) -> Work {
        Work {
            rows,
            current: None,
            close: VecDeque::new(),
            toured: false,
            window: DensityWindow::new(window),
            scan: ScanWalk::default(),
            took_over: false,
            tour_memo: TourMemo::default(),
        }
    }
}

/// What moving work between drones reads.
pub(super) struct Ctx<'a, 'v> {
    pub rows: &'a [Row],
    pub distance: &'a mut GroundDistance,
    pub view: &'a WorldView<'v>,
    pub params: &'a OnlineParams,
}

/// Where member `h` will be when its rows are done: its last row, or where it is now.
pub(super) fn work_end(
    rows: &[Row],
    members: &[Member<Work>],
    h: usize,
    view: &WorldView<'_>,
) -> Position {
    let member = &members[h];
    if let Some(&r) = member.share.rows.back() {
        return rows[r].anchor();
    }
    find_drone(view.ensemble, member.drone)
        .map(|i| view.ensemble[i].1.position().ground)
        .unwrap_or_else(|| rows.first().map_or((0, 0), Row::anchor))
}

/// An agent's estimated work left (steps): `cell_cost` per cell of its rows, [`CLOSE_COST`]
/// per Close cell and the [`jump`]s between its rows (a drone holding scattered runs
/// finishes later than its cells say).
pub(super) fn work_left(rows: &[Row], work: &Work, cell_cost: u64) -> u64 {
    let cells: usize = work.rows.iter().map(|&r| rows[r].cells.len()).sum();
    let jumps: u64 = work
        .rows
        .iter()
        .zip(work.rows.iter().skip(1))
        .map(|(&a, &b)| jump(&rows[a], &rows[b]))
        .sum();
    cell_cost * cells as u64 + CLOSE_COST * work.close.len() as u64 + jumps
}

/// A failed drone's unfinished rows (its current row first) and Close cells.
pub(super) struct Orphaned {
    rows: Vec<usize>,
    close: Vec<Position>,
    /// Its first row's anchor, or else its first Close cell.
    near: Position,
}

impl Share<Ctx<'_, '_>> for Work {
    type Piece = Orphaned;
    /// Where the heir's work ends.
    type Place = Position;
    /// The moves of an idle drone are worked out when it takes.
    type Cut = ();
    /// The distance from the heir's work end to the orphaned work.
    type PlaceCost = u64;
    /// A failed drone's work first, then the most work left.
    type ClaimCost = Reverse<(bool, u64)>;

    fn orphan(&mut self, ctx: &mut Ctx<'_, '_>) -> Vec<Orphaned> {
        if let Some((row, _)) = self.current.take() {
            self.rows.push_front(row);
        }
        let rows: Vec<usize> = self.rows.drain(..).collect();
        let close: Vec<Position> = self.close.drain(..).collect();
        let near = rows
            .first()
            .map(|&r| ctx.rows[r].anchor())
            .or(close.first().copied());
        near.map(|near| Orphaned { rows, close, near })
            .into_iter()
            .collect()
    }

    fn place(
        members: &[Member<Work>],
        h: usize,
        piece: &Orphaned,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(u64, Position)> {
        let end = work_end(ctx.rows, members, h, ctx.view);
        Some((octile(end, piece.near), end))
    }

    /// The heir carries on in walking order, from whichever end of the rows it reaches first.
    fn receive(&mut self, piece: Orphaned, end: Position, ctx: &mut Ctx<'_, '_>) {
        let Orphaned {
            mut rows,
            close,
            near,
        } = piece;
        if let Some(&last) = rows.last()
            && octile(end, ctx.rows[last].anchor()) < octile(end, near)
        {
            rows.reverse();
        }
        self.rows.extend(rows);
        if !close.is_empty() {
            self.close.extend(close);
            self.toured = false;
        }
    }

    /// Work worth splitting: any a failed drone left, or at least `steal_min` steps of a live
    /// drone's.
    fn claim(
        members: &[Member<Work>],
        v: usize,
        _thief: usize,
        _at: DronePosition,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(Reverse<(bool, u64)>, ())> {
        let victim = &members[v];
        let orphan = !victim.operational;
        let work = work_left(ctx.rows, &victim.share, ctx.params.cell_cost);
        (work > 0 && (orphan || work >= ctx.params.steal_min))
            .then_some((Reverse((orphan, work)), ()))
    }

    /// A live victim keeps the front of its rows (it is working there) and the thief takes
    /// the tail of its rows or of its Close tour, whichever lets the two finish sooner, the
    /// thief's travel included; an orphan's whole piece goes when it is small, half of it
    /// otherwise so the others can share the rest, and its Close cells once its rows are gone.
    fn take(
        members: &mut [Member<Work>],
        v: usize,
        thief: usize,
        _: (),
        at: DronePosition,
        ctx: &mut Ctx<'_, '_>,
    ) -> bool {
        let at = at.ground;
        let n = members[v].share.rows.len();
        let (keep, keep_close) = if !members[v].operational {
            (if n <= 4 { 0 } else { n / 2 }, 0)
        } else {
            let (rows_span, keep) = fair_keep(ctx.rows, &members[v].share, at, ctx.params);
            let (close_span, keep_close) = fair_close_keep(members, v, at, ctx);
            let close_len = members[v].share.close.len();
            if keep < n && (keep_close == close_len || rows_span <= close_span) {
                (keep, close_len)
            } else {
                (n, keep_close)
            }
        };
        let (thief, victim) = pick_two(members, thief, v);
        let (thief, victim) = (&mut thief.share, &mut victim.share);
        if keep < n {
            let mut taken: Vec<usize> = victim.rows.drain(keep..).collect();
            // Walk the stolen rows from whichever end is nearer.
            let first = ctx.rows[taken[0]].anchor();
            let last = ctx.rows[taken[taken.len() - 1]].anchor();
            if octile(at, last) < octile(at, first) {
                taken.reverse();
            }
            thief.rows.extend(taken);
            return true;
        }
        if keep_close >= victim.close.len() {
            return false;
        }
        thief.close.extend(victim.close.drain(keep_close..));
        thief.toured = false;
        true
    }
}

/// How many of live member `v`'s Close cells it keeps, in its tour order, so that it and a
/// thief at `at` taking the rest finish together; all of them when giving any away would not
/// end the work sooner; with the estimated time the later of the two finishes. Times are
/// octile estimates along the tour: the victim's rows first, then its tour prefix; the
/// thief's travel to the nearer end of the tail, then the tail.
fn fair_close_keep(
    members: &mut [Member<Work>],
    v: usize,
    at: Position,
    ctx: &mut Ctx<'_, '_>,
) -> (u64, usize) {
    let info = ctx.view.info;
    let from = work_end(ctx.rows, members, v, ctx.view);
    let work = &mut members[v].share;
    let cells: usize = work.rows.iter().map(|&r| ctx.rows[r].cells.len()).sum();
    let rows_work = ctx.params.cell_cost * cells as u64;
    work.close
        .retain(|&c| !info.get(c).is_some_and(PatchInfo::is_fully_observed));
    if !work.toured {
        let cells: Vec<Position> = work.close.drain(..).collect();
        work.close = work
            .tour_memo
            .short_tour(info, ctx.distance, from, &cells)
            .into();
        // The tour is from where the rows end: it stays right until new cells join.
        work.toured = work.rows.is_empty() && work.current.is_none();
    }
    let tour: Vec<Position> = work.close.iter().copied().collect();
    let n = tour.len();
    // prefix[i]: the victim's time to cover tour[..i].
    let mut prefix = vec![0; n + 1];
    let mut here = from;
    for (i, &c) in tour.iter().enumerate() {
        prefix[i + 1] = prefix[i] + octile(here, c);
        here = c;
    }
    let (mut best, mut best_keep) = (rows_work + prefix[n], n);
    for keep in 0..n {
        let inner = prefix[n] - prefix[keep + 1];
        let travel = octile(at, tour[keep]).min(octile(at, tour[n - 1]));
        let span = (rows_work + prefix[keep]).max(travel + inner);
        if span < best {
            (best, best_keep) = (span, keep);
        }
    }
    (best, best_keep)
}

/// How many of live `work`'s rows it keeps so that it and a thief at `at` finish together
/// (the thief travels to the nearer end of the tail it takes); all of them when taking any
/// tail would not end the work sooner; with the estimated time the later of the two finishes.
fn fair_keep(rows_of: &[Row], work: &Work, at: Position, params: &OnlineParams) -> (u64, usize) {
    let rows = &work.rows;
    let n = rows.len();
    // A drone sweeping Low spends a 10-step move per cell.
    let per_cell = match work.current {
        Some((_, Mode::Low)) => LOW_CELL_COST,
        _ => params.cell_cost,
    };
    let cost = |r: usize| per_cell * rows_of[r].cells.len() as u64;
    // The jump onto row `i` beyond the step between neighbouring rows, which the cells'
    // cost already counts: a piece chained across gaps can end in scattered rows, and the
    // victim saves those jumps when it gives them away.
    let jump_onto = |i: usize| jump(&rows_of[rows[i - 1]], &rows_of[rows[i]]);
    let close = CLOSE_COST * work.close.len() as u64;
    let total: u64 =
        rows.iter().map(|&r| cost(r)).sum::<u64>() + (1..n).map(jump_onto).sum::<u64>() + close;
    let (mut best, mut best_keep) = (total, n);
    // The tail's work with the jumps inside it, and the victim's saving (that and the
    // jump onto the tail).
    let mut tail = 0;
    for keep in (1..n).rev() {
        let saved = tail + cost(rows[keep]) + jump_onto(keep);
        let first = rows_of[rows[keep]].anchor();
        let last = rows_of[rows[n - 1]].anchor();
        let travel = octile(at, first).min(octile(at, last));
        let span = (total - saved).max(travel + tail + cost(rows[keep]));
        if span < best {
            (best, best_keep) = (span, keep);
        }
        tail = saved;
    }
    (best, best_keep)
}

/// Two distinct members borrowed mutably at once.
fn pick_two<S>(members: &mut [Member<S>], a: usize, b: usize) -> (&mut Member<S>, &mut Member<S>) {
    if a < b {
        let (left, right) = members.split_at_mut(b);
        (&mut left[a], &mut right[0])
    } else {
        let (left, right) = members.split_at_mut(a);
        (&mut right[0], &mut left[b])
    }
}
