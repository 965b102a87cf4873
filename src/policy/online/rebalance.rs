//! Work stealing: a drone that runs out of work takes half of the largest remaining piece,
//! and the whole unfinished piece of a failed drone is taken over first
//! (<https://en.wikipedia.org/wiki/Work_stealing>).

use crate::world::Position;

use super::{Agent, CLOSE_COST, OnlineParams, Plan};
use crate::planning::octile;

/// Estimated steps of work an agent still has.
fn remaining(plan: &Plan, agent: &Agent, params: &OnlineParams) -> u64 {
    let cells: usize = agent.rows.iter().map(|&r| plan.rows[r].cells.len()).sum();
    params.cell_cost * cells as u64 + CLOSE_COST * agent.close.len() as u64
}

/// Gives idle agent `thief` (at `at`) work from another agent; false when no piece is worth
/// splitting. A failed drone's work is taken before a live drone's: nobody else will do it.
pub(super) fn take_over(
    plan: &mut Plan,
    thief: usize,
    at: Position,
    params: &OnlineParams,
) -> bool {
    let victim = (0..plan.agents.len())
        .filter(|&v| v != thief)
        .map(|v| {
            let agent = &plan.agents[v];
            let work = remaining(plan, agent, params);
            (v, !agent.alive, work)
        })
        .filter(|&(_, orphan, work)| work > 0 && (orphan || work >= params.steal_min))
        // Orphans first, then the most work; ties to the lower index.
        .max_by_key(|&(v, orphan, work)| (orphan, work, std::cmp::Reverse(v)));
    let Some((v, orphan, _)) = victim else {
        return false;
    };
    let (thief_agent, victim_agent) = pick_two(&mut plan.agents, thief, v);
    let n = victim_agent.rows.len();
    // A live victim keeps the front half (it is working there); an orphan's whole piece
    // goes when it is small, half of it otherwise so the others can share the rest.
    let keep = match (orphan, n) {
        (true, 0..=4) => 0,
        (true, _) => n / 2,
        (false, _) => n.div_ceil(2),
    };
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
    let n = victim_agent.close.len();
    let keep = if orphan { 0 } else { n / 2 };
    if keep == n {
        return false;
    }
    thief_agent.close.extend(victim_agent.close.drain(keep..));
    thief_agent.toured = false;
    true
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
