//! Work stealing: a drone that runs out of work takes the tail of the largest remaining piece
//! (rows or Close tour) that lets the two finish together, and the unfinished piece of a
//! failed drone is taken over first
//! (<https://en.wikipedia.org/wiki/Work_stealing>).

use crate::planning::octile;
use crate::world::{PatchInfo, Position, WorldView};

use super::strategy::Mode;
use super::territory::{Row, jump};
use super::{Agent, CLOSE_COST, OnlineParams, Plan, short_tour};

/// Steps per cell of a row swept Low.
const LOW_CELL_COST: u64 = 10;

/// [`jump`] between rows `a` and `b` of the plan.
fn jump_between(plan: &Plan, a: usize, b: usize) -> u64 {
    jump(&plan.rows[a], &plan.rows[b])
}

/// Estimated steps of work an agent still has.
fn remaining(plan: &Plan, agent: &Agent, params: &OnlineParams) -> u64 {
    let cells: usize = agent.rows.iter().map(|&r| plan.rows[r].cells.len()).sum();
    params.cell_cost * cells as u64 + CLOSE_COST * agent.close.len() as u64
}

/// An agent's estimated work left (steps): `cell_cost` per cell of its rows, [`CLOSE_COST`]
/// per Close cell and the [`jump`]s between its rows (a drone holding scattered runs
/// finishes later than its cells say).
pub(super) fn work_left(rows: &[Row], agent: &Agent, cell_cost: u64) -> u64 {
    let cells: usize = agent.rows.iter().map(|&r| rows[r].cells.len()).sum();
    let jumps: u64 = agent
        .rows
        .iter()
        .zip(agent.rows.iter().skip(1))
        .map(|(&a, &b)| jump(&rows[a], &rows[b]))
        .sum();
    cell_cost * cells as u64 + CLOSE_COST * agent.close.len() as u64 + jumps
}

/// Gives idle agent `thief` (at `at`) work from the agent with the most work left (its
/// cells, Close cells and the jumps between its rows); false when no piece is worth
/// splitting. A failed drone's work is taken before a live drone's: nobody else will do it.
pub(super) fn take_over(
    plan: &mut Plan,
    thief: usize,
    at: Position,
    view: &WorldView<'_>,
    params: &OnlineParams,
) -> bool {
    let victim = (0..plan.agents.len())
        .filter(|&v| v != thief)
        .map(|v| {
            let agent = &plan.agents[v];
            // The jumps between its rows count (3 drones 3943.7 -> 3941.6, 8 drones
            // 1751.1 -> 1749.8).
            let work = work_left(&plan.rows, agent, params.cell_cost);
            (v, !agent.alive, work)
        })
        .filter(|&(_, orphan, work)| work > 0 && (orphan || work >= params.steal_min))
        // Orphans first, then the most work; ties to the lower index.
        .max_by_key(|&(v, orphan, work)| (orphan, work, std::cmp::Reverse(v)));
    let Some((v, orphan, _)) = victim else {
        return false;
    };
    let n = plan.agents[v].rows.len();
    // A live victim keeps the front of its rows (it is working there) and the thief takes
    // the tail of its rows or of its Close tour, whichever lets the two finish sooner, the
    // thief's travel included; an orphan's whole piece goes when it is small, half of it
    // otherwise so the others can share the rest, and its Close cells once its rows are gone.
    let (keep, keep_close) = if orphan {
        (if n <= 4 { 0 } else { n / 2 }, 0)
    } else {
        let (rows_span, keep) = fair_keep(plan, v, at, params);
        let (close_span, keep_close) = fair_close_keep(plan, v, at, view, params);
        let close_len = plan.agents[v].close.len();
        if keep < n && (keep_close == close_len || rows_span <= close_span) {
            (keep, close_len)
        } else {
            (n, keep_close)
        }
    };
    let (thief_agent, victim_agent) = pick_two(&mut plan.agents, thief, v);
    if keep < n {
        let mut taken: Vec<usize> = victim_agent.rows.drain(keep..).collect();
        // Walk the stolen rows from whichever end is nearer.
        let first = plan.rows[taken[0]].anchor();
        let last = plan.rows[taken[taken.len() - 1]].anchor();
        if octile(at, last) < octile(at, first) {
            taken.reverse();
        }
        thief_agent.rows.extend(taken);
        return true;
    }
    if keep_close >= victim_agent.close.len() {
        return false;
    }
    thief_agent
        .close
        .extend(victim_agent.close.drain(keep_close..));
    thief_agent.toured = false;
    true
}

/// How many of live agent `v`'s Close cells it keeps, in its tour order, so that it and a
/// thief at `at` taking the rest finish together; all of them when giving any away would not
/// end the work sooner; with the estimated time the later of the two finishes. Times are
/// octile estimates along the tour: the victim's rows first, then its tour prefix; the
/// thief's travel to the nearer end of the tail, then the tail. (Giving away half instead,
/// whatever the thief's travel, was slower on the nominal maps: 3 drones 4082.4 against
/// 4065.3 mean coverage time, 8 drones 1876.5 against 1859.5.)
fn fair_close_keep(
    plan: &mut Plan,
    v: usize,
    at: Position,
    view: &WorldView<'_>,
    params: &OnlineParams,
) -> (u64, usize) {
    let info = view.info;
    let from = plan.work_end(v, view);
    let rows_work =
        remaining(plan, &plan.agents[v], params) - CLOSE_COST * plan.agents[v].close.len() as u64;
    let agent = &mut plan.agents[v];
    agent
        .close
        .retain(|&c| !info.get(c).is_some_and(PatchInfo::is_fully_observed));
    if !agent.toured {
        let cells: Vec<Position> = agent.close.drain(..).collect();
        agent.close = short_tour(info, &mut plan.distance, from, &cells).into();
        // The tour is from where the rows end: it stays right until new cells join.
        agent.toured = agent.rows.is_empty() && agent.current.is_none();
    }
    let tour: Vec<Position> = agent.close.iter().copied().collect();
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

/// How many of live agent `v`'s rows it keeps so that it and a thief at `at` finish together
/// (the thief travels to the nearer end of the tail it takes); all of them when taking any
/// tail would not end the work sooner; with the estimated time the later of the two finishes.
fn fair_keep(plan: &Plan, v: usize, at: Position, params: &OnlineParams) -> (u64, usize) {
    let agent = &plan.agents[v];
    let rows = &agent.rows;
    let n = rows.len();
    // A drone sweeping Low spends a 10-step move per cell.
    let per_cell = match agent.current {
        Some((_, Mode::Low)) => LOW_CELL_COST,
        _ => params.cell_cost,
    };
    let cost = |r: usize| per_cell * plan.rows[r].cells.len() as u64;
    // The jump onto row `i` beyond the step between neighbouring rows, which the cells'
    // cost already counts: a piece chained across gaps can end in scattered rows, and the
    // victim saves those jumps when it gives them away (3 drones, dense maps: 5305 -> 5301).
    let jump = |i: usize| jump_between(plan, rows[i - 1], rows[i]);
    let close = CLOSE_COST * agent.close.len() as u64;
    let total: u64 =
        rows.iter().map(|&r| cost(r)).sum::<u64>() + (1..n).map(jump).sum::<u64>() + close;
    let (mut best, mut best_keep) = (total, n);
    // The tail's work with the jumps inside it, and the victim's saving (that and the
    // jump onto the tail).
    let mut tail = 0;
    for keep in (1..n).rev() {
        let saved = tail + cost(rows[keep]) + jump(keep);
        let first = plan.rows[rows[keep]].anchor();
        let last = plan.rows[rows[n - 1]].anchor();
        let travel = octile(at, first).min(octile(at, last));
        let span = (total - saved).max(travel + tail + cost(rows[keep]));
        if span < best {
            (best, best_keep) = (span, keep);
        }
        tail = saved;
    }
    (best, best_keep)
}

/// Two distinct agents borrowed mutably at once.
fn pick_two(agents: &mut [Agent], a: usize, b: usize) -> (&mut Agent, &mut Agent) {
    if a < b {
        let (left, right) = agents.split_at_mut(b);
        (&mut left[a], &mut right[0])
    } else {
        let (left, right) = agents.split_at_mut(a);
        (&mut right[0], &mut left[b])
    }
}
