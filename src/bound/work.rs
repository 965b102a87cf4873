//! The work bound: the least total busy time of any way to cover the map, over the drones.
//!
//! The argument is in the documentation of [`super`]; this file computes it. Every time is
//! kept in sixtieths of a step, so that every price (10 or 14 steps over 1 to 5 cells) is a
//! whole number and the result does not depend on floating point.

use super::separation::close_separation;
use crate::world::{DetailReq, Environment, NEIGHBOR_OFFSETS, Patch, Position, Time};

/// A step between cells, or a cell relative to another.
type Offset = (i32, i32);

/// Sixtieths of a step in one step.
const UNIT: u64 = 60;
/// A Low move, a Descend or an Ascend: 10 steps.
const ACTION: u64 = 10 * UNIT;

/// What the work bound needs to know about a map, in the terms of the argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct WorkInput {
    /// C: Close cells other than the start.
    pub close: u64,
    /// κ: 8-connected components of those Close cells.
    pub components: u64,
    /// Landings between components (walking distance − 1) on a minimum spanning tree of
    /// the components, ascending.
    pub tree_weights: Vec<u64>,
    /// π(c) in sixtieths for every Far cell other than the start, ascending; `None` for a
    /// cell that no High move reveals, after the priced ones.
    pub prices: Vec<Option<u64>>,
    /// ρ(c) = min(α(c), π(c)) in sixtieths (rounded down) for every Far cell other than the
    /// start, ascending: the least any Ascend or High move can be charged for revealing it.
    pub reveal_prices: Vec<u64>,
}

impl WorkInput {
    pub fn new(env: &Environment, start: Position) -> WorkInput {
        let separation = close_separation(env, start);
        let close = env
            .patches()
            .filter(|&(p, Patch(d))| p != start && d == DetailReq::Close)
            .count() as u64;
        let mut prices = high_move_prices(env, start);
        let mut reveal_prices: Vec<u64> = prices
            .iter()
            .zip(ascend_prices(env, start))
            .map(|(&high, ascend)| high.map_or(ascend, |h| h.min(ascend)))
            .collect();
        prices.sort_unstable_by_key(|price| price.unwrap_or(u64::MAX));
        reveal_prices.sort_unstable();
        WorkInput {
            close,
            components: separation.components as u64,
            tree_weights: separation.tree_weights,
            prices,
            reveal_prices,
        }
    }
}

/// π(c) for every Far cell c other than the start (in footprint order): the least
/// duration / |new(A)| over the High moves A that reveal c, where new(A) is the Far cells
/// other than the start in the destination's 3×3 block and not in the origin's.
fn high_move_prices(env: &Environment, start: Position) -> Vec<Option<u64>> {
    let footprint = env.footprint();
    let grid = footprint.grid();
    let far_at = |p: Position| p != start && env.patch(p) == Some(Patch(DetailReq::Far));
    let far: Vec<bool> = (0..grid.len()).map(|i| far_at(grid.position(i))).collect();
    let is_far = |p: Position| grid.index(p).is_some_and(|i| far[i]);
    // For each move offset, the offsets from its origin of the cells its destination's block
    // adds: 3 for a cardinal move, 5 for a diagonal one.
    let added: Vec<(Offset, Vec<Offset>)> = NEIGHBOR_OFFSETS
        .iter()
        .map(|&(dx, dy)| {
            let cells = (-2..=2)
                .flat_map(|ox| (-2..=2).map(move |oy| (ox, oy)))
                .filter(|&(ox, oy)| {
                    (ox - dx).abs() <= 1 && (oy - dy).abs() <= 1 && ox.abs().max(oy.abs()) > 1
                })
                .collect();
            ((dx, dy), cells)
        })
        .collect();
    let mut price: Vec<Option<u64>> = vec![None; grid.len()];
    for &(x, y) in footprint.positions() {
        for ((dx, dy), cells) in &added {
            if !footprint.contains((x + dx, y + dy)) {
                continue;
            }
            let new = || {
                cells
                    .iter()
                    .filter_map(move |&(ox, oy)| grid.index((x + ox, y + oy)))
                    .filter(|&i| far[i])
            };
            let count = new().count() as u64;
            if count == 0 {
                continue;
            }
            let duration = if *dx == 0 || *dy == 0 { 10 } else { 14 };
            let per_cell = duration * UNIT / count;
            for i in new() {
                price[i] = Some(price[i].map_or(per_cell, |p| p.min(per_cell)));
            }
        }
    }
    footprint
        .positions()
        .iter()
        .filter(|&&p| is_far(p))
        .map(|&p| price[grid.index(p).expect("in bounds")])
        .collect()
}

/// α(c) for every Far cell c other than the start (in footprint order, as
/// [`high_move_prices`]): the least `10 / cap(q)` steps, in sixtieths rounded down, over the
/// cells q whose block holds c (c ≠ q), where cap(q) is the number f(q) of Far cells other
/// than the start in 3×3(q) but q, at most 7 unless q is the start (step 7 of the argument).
fn ascend_prices(env: &Environment, start: Position) -> Vec<u64> {
    let footprint = env.footprint();
    let grid = footprint.grid();
    let far_at = |p: Position| p != start && env.patch(p) == Some(Patch(DetailReq::Far));
    let far: Vec<bool> = (0..grid.len()).map(|i| far_at(grid.position(i))).collect();
    let ring = |(x, y): Position| {
        NEIGHBOR_OFFSETS
            .iter()
            .filter_map(move |&(dx, dy)| grid.index((x + dx, y + dy)))
    };
    let mut price = vec![u64::MAX; grid.len()];
    for &q in footprint.positions() {
        let f = ring(q).filter(|&i| far[i]).count() as u64;
        let cap = if q == start { f } else { f.min(7) };
        if cap == 0 {
            continue;
        }
        let per_cell = ACTION / cap;
        for i in ring(q).filter(|&i| far[i]) {
            price[i] = price[i].min(per_cell);
        }
    }
    footprint
        .positions()
        .iter()
        .filter_map(|&p| grid.index(p).filter(|&i| far[i]))
        .map(|i| {
            debug_assert!(
                price[i] < u64::MAX,
                "a Far cell is in its neighbours' blocks"
            );
            price[i]
        })
        .collect()
}

/// The most Far cells that Ascends can reveal when the drones make `low` Low-ending actions
/// (Low moves and Descends) in all: `8 + 4.5 · min(low, drones − 1) + 2.5 · low`, rounded down.
fn ascend_budget(low: u64, drones: u64) -> u64 {
    (16 + 9 * low.min(drones - 1) + 5 * low) / 2
}

/// The most Far cells that `ascends` Ascends can reveal: 8 for those from the start without a
/// Low move first (they all see the same ring), 7 for every other.
fn ascend_capacity(ascends: u64) -> u64 {
    if ascends == 0 { 0 } else { 7 * ascends + 1 }
}

/// The least total busy time, in sixtieths of a step, of `drones` drones covering the map.
///
/// It minimises over X (Low-ending actions that cover no Close cell) and A (Ascends):
/// `10 (C + X) + 10 A + Σ π` over the Far cells left to High moves — the cheapest ones, after
/// X cells covered Low and up to `min(capacity(A), budget(C + X))` revealed by Ascends —
/// subject to `X ≥ G(κ − drones − A)` (G(k): the k cheapest spanning tree weights) and
/// `A ≤ C + X + drones`. `None` only if no choice covers every Far cell.
pub(super) fn least_busy_time(input: &WorkInput, drones: u64) -> Option<u64> {
    let drones = drones.max(1);
    let far = input.prices.len() as u64;
    let high_cost = high_costs(input);
    let mut best: Option<u64> = None;
    for (extra, min_ascends) in fewest_ascends(input, drones) {
        let low = input.close + extra;
        let max_ascends = low + drones;
        if min_ascends > max_ascends {
            continue;
        }
        let wanted = ascend_budget(low, drones).min(far - extra);
        let filling = match wanted {
            0 => 0,
            w => (w - 1).div_ceil(7).max(1),
        };
        let candidates = [min_ascends, filling.saturating_sub(1), filling];
        for ascends in candidates.map(|a| a.clamp(min_ascends, max_ascends)) {
            let revealed = ascend_capacity(ascends).min(wanted);
            let left = (far - extra - revealed) as usize;
            let Some(&high) = high_cost.get(left) else {
                continue;
            };
            let total = ACTION * (low + ascends) + high;
            best = Some(best.map_or(total, |b| b.min(total)));
        }
    }
    best
}

/// `high_cost[m]`: the sum of the m cheapest prices. Cells without a price cannot be left to
/// High moves, so there are only as many entries as priced cells, plus one.
fn high_costs(input: &WorkInput) -> Vec<u64> {
    let mut high_cost = vec![0u64];
    for price in input.prices.iter().map_while(|p| *p) {
        high_cost.push(high_cost.last().expect("starts with 0") + price);
    }
    high_cost
}

/// For every X in 0..=F, the fewest Ascends the Close components allow:
/// `max(0, κ − drones − k)`, k the most spanning tree edges X landings pay for (G(k) ≤ X).
/// Each drone starts one phase; every other phase begins with a Descend, after an Ascend.
fn fewest_ascends(input: &WorkInput, drones: u64) -> impl Iterator<Item = (u64, u64)> + '_ {
    let far = input.prices.len() as u64;
    let mut forest = vec![0u64]; // forest[k] = G(k), for k = 0..κ − 1
    for &w in &input.tree_weights {
        forest.push(forest.last().expect("starts with 0") + w);
    }
    let mut joined = 0;
    (0..=far).map(move |extra| {
        while joined + 1 < forest.len() && forest[joined + 1] <= extra {
            joined += 1;
        }
        let fewest = input
            .components
            .saturating_sub(joined as u64)
            .saturating_sub(drones);
        (extra, fewest)
    })
}

/// The relaxed busy time is kept in 56ths of a sixtieth: an eighth or a seventh of an
/// Ascend and a sixth of a diagonal's extra 4 steps are whole then.
const RELAXED: u64 = 56;

/// The most Far cells, in quarters, that Ascends can reveal when the drones make `low` Low
/// actions, `diagonals` of them diagonal Low moves: `8 + 21/4 · min(low, drones − 1) +
/// 7/4 · low + 3/2 · diagonals`; this is the part without the diagonals.
fn ascend_budget_quarters(low: u64, drones: u64) -> u64 {
    32 + 21 * low.min(drones - 1) + 7 * low
}

/// The least total busy time, in 56ths of a sixtieth, when diagonal Low moves are counted at
/// their 14 steps (step 3 of the argument, second budget), with A and the number of
/// diagonals allowed to be fractions (which can only lower the minimum).
///
/// For each X the cost is a function of y, the cells Ascends reveal: the Low actions,
/// `600 · max(A_min, y / 8 or (y − 1) / 7)` for the Ascends, `240 · (4 y − budget) / 6`
/// for the diagonals the budget needs, and the cheapest `F − X − y` prices. Each part is
/// convex in y (the prices freed are the dearest left), so a binary search on the step
/// from y to y + 1 finds the least.
pub(super) fn least_busy_time_with_diagonals(input: &WorkInput, drones: u64) -> Option<u64> {
    let drones = drones.max(1);
    let far = input.prices.len() as u64;
    let high_cost = high_costs(input);
    let priced = high_cost.len() as u64 - 1;
    let mut best: Option<u64> = None;
    for (extra, min_ascends) in fewest_ascends(input, drones) {
        let low = input.close + extra;
        if min_ascends > low + drones {
            continue;
        }
        let left = far - extra;
        let base = ascend_budget_quarters(low, drones);
        let most = left
            .min(ascend_budget(low, drones))
            .min((base + 6 * low) / 4)
            .min(ascend_capacity(low + drones));
        let fewest = left.saturating_sub(priced);
        if fewest > most {
            continue;
        }
        let cost = |revealed: u64| {
            let ascends = if revealed <= 8 {
                7 * revealed
            } else {
                8 * (revealed - 1)
            };
            RELAXED * ACTION * low
                + ACTION * ascends.max(RELAXED * min_ascends)
                + 40 * RELAXED * (4 * revealed).saturating_sub(base)
                + RELAXED * high_cost[(left - revealed) as usize]
        };
        // The least y in fewest..most whose next step does not lower the cost.
        let (mut lo, mut hi) = (fewest, most);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if cost(mid + 1) >= cost(mid) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        let total = cost(lo);
        best = Some(best.map_or(total, |b| b.min(total)));
    }
    best
}

/// The least total busy time, in sixtieths of a step, by step 7 of the argument: for every X,
/// `10 (C + X) + max(10 · A_min(X), Σ ρ)` over the `F − X` cheapest ρ, X the Far cells
/// covered Low (the dearest ones), A_min(X) the fewest Ascends the Close components allow,
/// and no more than `C + X + drones` of them. `None` only if no X allows that.
pub(super) fn least_busy_time_by_reveal_prices(input: &WorkInput, drones: u64) -> Option<u64> {
    let drones = drones.max(1);
    let mut reveal_cost = vec![0u64];
    for &price in &input.reveal_prices {
        reveal_cost.push(reveal_cost.last().expect("starts with 0") + price);
    }
    let far = input.reveal_prices.len() as u64;
    fewest_ascends(input, drones)
        .filter(|&(extra, min_ascends)| min_ascends <= input.close + extra + drones)
        .map(|(extra, min_ascends)| {
            ACTION * (input.close + extra)
                + (ACTION * min_ascends).max(reveal_cost[(far - extra) as usize])
        })
        .min()
}

/// The work bound in whole steps: the busiest drone's share of the least busy time, made a
/// sum of action durations, and never less than the action count gives.
pub(super) fn work_bound(env: &Environment, start: Position, drones: u32) -> Time {
    let drones = u64::from(drones.max(1));
    let input = WorkInput::new(env, start);
    let busy = least_busy_time(&input, drones).expect("Low moves can cover every Far cell");
    let with_diagonals =
        least_busy_time_with_diagonals(&input, drones).expect("Low moves can cover every Far cell");
    let by_reveal_prices = least_busy_time_by_reveal_prices(&input, drones)
        .expect("Low moves can cover every Far cell");
    let share = (RELAXED * busy.max(by_reveal_prices))
        .max(with_diagonals)
        .div_ceil(RELAXED * UNIT * drones);
    let far = input.prices.len() as u64;
    let by_actions = 10 * (input.close + far.div_ceil(8)).div_ceil(drones);
    at_least_a_busy_time(share).max(by_actions)
}

/// The least sum of action durations (10 or 14 steps each; Hovers are not counted as busy)
/// that is at least `steps`: a drone busy for at least `steps` is busy for one of these.
/// Five 14s make seven 10s, so at most four 14s are needed.
fn at_least_a_busy_time(steps: u64) -> u64 {
    (0..=4u64)
        .map(|fourteens| {
            let rest = steps.saturating_sub(14 * fourteens);
            14 * fourteens + 10 * rest.div_ceil(10)
        })
        .min()
        .expect("five choices")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    /// The same minimum by trying every A for every X: the three candidates of
    /// `least_busy_time` rest on its cost being convex in A.
    fn least_busy_time_by_trying_all(input: &WorkInput, drones: u64) -> Option<u64> {
        let far = input.prices.len() as u64;
        let mut best: Option<u64> = None;
        for extra in 0..=far + 2 {
            let low = input.close + extra;
            for ascends in 0..=low + drones {
                let k = input.components.saturating_sub(drones + ascends) as usize;
                let needed: u64 = input.tree_weights.iter().take(k).sum();
                if needed > extra {
                    continue;
                }
                let revealed = ascend_capacity(ascends)
                    .min(ascend_budget(low, drones))
                    .min(far.saturating_sub(extra));
                let left = far.saturating_sub(extra + revealed) as usize;
                if input.prices[..left].iter().any(Option::is_none) {
                    continue;
                }
                let high: u64 = input.prices[..left].iter().map(|p| p.unwrap()).sum();
                let total = ACTION * (low + ascends) + high;
                best = Some(best.map_or(total, |b| b.min(total)));
            }
        }
        best
    }

    /// The relaxed minimum with diagonals by trying every y for every X, each constraint
    /// checked on its own, the fractional A and diagonal counts as exact fractions.
    fn with_diagonals_by_trying_all(input: &WorkInput, drones: u64) -> Option<u64> {
        let far = input.prices.len() as u64;
        let mut best: Option<u64> = None;
        for extra in 0..=far {
            let low = input.close + extra;
            let k = (0..input.components as usize)
                .take_while(|&k| input.tree_weights.iter().take(k).sum::<u64>() <= extra)
                .last()
                .unwrap_or(0) as u64;
            let min_ascends = input.components.saturating_sub(k + drones);
            for revealed in 0..=far - extra {
                // 56 · A: y / 8 Ascends up to 8 cells, then (y − 1) / 7.
                let ascends56 = (if revealed <= 8 {
                    7 * revealed
                } else {
                    8 * (revealed - 1)
                })
                .max(56 * min_ascends);
                // 6 · diagonals, from 4 y ≤ 32 + 21 min(L, N − 1) + 7 L + 6 δ.
                let diagonals6 =
                    (4 * revealed).saturating_sub(32 + 21 * low.min(drones - 1) + 7 * low);
                let left = (far - extra - revealed) as usize;
                if ascends56 > 56 * (low + drones)
                    || diagonals6 > 6 * low
                    || revealed > ascend_budget(low, drones)
                    || input.prices[..left].iter().any(Option::is_none)
                {
                    continue;
                }
                let high: u64 = input.prices[..left].iter().map(|p| p.unwrap()).sum();
                let total =
                    56 * 600 * low + 600 * ascends56 + 56 * 240 * diagonals6 / 6 + 56 * high;
                best = Some(best.map_or(total, |b| b.min(total)));
            }
        }
        best
    }

    /// The minimum by reveal prices by trying every X and every way to share the Far cells
    /// among Low actions, Ascends and High moves (each cell its own α and π), with the Ascend
    /// time `max(10 · A_min, Σ α)`: no sorting, no "the dearest go Low".
    fn by_reveal_prices_by_trying_all(env: &Environment, drones: u64) -> Option<u64> {
        let start = env.footprint().default_start();
        let input = WorkInput::new(env, start);
        let high = high_move_prices(env, start);
        let ascend = ascend_prices(env, start);
        let far = high.len();
        let mut best: Option<u64> = None;
        for extra in 0..=far as u64 + 1 {
            let low = input.close + extra;
            let k = (0..input.components as usize)
                .take_while(|&k| input.tree_weights.iter().take(k).sum::<u64>() <= extra)
                .last()
                .unwrap_or(0) as u64;
            let min_ascends = input.components.saturating_sub(k + drones);
            if min_ascends > low + drones {
                continue;
            }
            'shares: for share in 0..3usize.pow(far as u32) {
                let (mut code, mut lows, mut by_ascends, mut by_high) = (share, 0, 0, 0);
                for cell in 0..far {
                    match code % 3 {
                        0 => lows += 1,
                        1 => by_ascends += ascend[cell],
                        _ => match high[cell] {
                            Some(price) => by_high += price,
                            None => continue 'shares,
                        },
                    }
                    code /= 3;
                }
                if lows > extra {
                    continue;
                }
                let total = ACTION * low + (ACTION * min_ascends).max(by_ascends) + by_high;
                best = Some(best.map_or(total, |b| b.min(total)));
            }
        }
        best
    }

    #[test]
    fn ascend_prices_follow_the_far_cells_of_each_block() {
        // Row y = 0 "LLL", y = 1 "LHL", y = 2 "LLL", start (0,0): the centre (1,1) sees the 7
        // Far cells other than the start, 10/7 steps each (85 sixtieths, rounded down).
        let env = parse("LLL\nLHL\nLLL").unwrap();
        assert_eq!(ascend_prices(&env, (0, 0)), vec![85; 7]);
        // A 1×3 strip started at its West end: (1,0) sees (2,0) alone (the start is not
        // counted), and (2,0) sees (1,0) alone: 10 steps each.
        let strip = parse("LLL").unwrap();
        assert_eq!(ascend_prices(&strip, (0, 0)), vec![600, 600]);
        // From the start of a 1×3 strip started in the middle both ends are in its block:
        // 5 steps each, the Ascends over the start sharing their 10 steps.
        assert_eq!(ascend_prices(&strip, (1, 0)), vec![300, 300]);
    }

    /// `count` random maps of `width`×`height` from a fixed LCG seeded with `seed`: a cell
    /// is out of bounds with probability `holes` %, else Close with a probability that
    /// rises by 1.5 % from one map to the next.
    fn random_maps(
        seed: u64,
        count: u64,
        (width, height): (usize, usize),
        holes: u64,
    ) -> Vec<String> {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) % 100
        };
        (0..count)
            .map(|i| {
                let density = i * 3 / 2;
                (0..height)
                    .map(|_| {
                        (0..width)
                            .map(|_| match next() {
                                r if r < holes => ' ',
                                _ if next() < density => 'H',
                                _ => 'L',
                            })
                            .collect::<String>()
                    })
                    .collect::<Vec<_>>()
                    .join("\n")
            })
            .collect()
    }

    /// The maps of `fixed` and then `random` that parse and are connected from their
    /// default start, with their text.
    fn connected(fixed: &[&str], random: Vec<String>) -> Vec<(String, Environment)> {
        fixed
            .iter()
            .map(|t| t.to_string())
            .chain(random)
            .filter_map(|text| {
                let env = parse(&text).ok()?;
                env.validate(env.footprint().default_start()).ok()?;
                Some((text, env))
            })
            .collect()
    }

    #[test]
    fn the_reveal_price_minimum_equals_trying_every_share() {
        let maps = [
            "LLL\nLHL\nLLL",
            "LLL\nLLL",
            "HLH\nLLL\nHLH",
            "H H\nLLL\nH H",
            "HHHH\nHLLH\nHHHH",
            "LLLLH\nHHHHL",
            "H L H\nLLLLL",
        ];
        // And 60 random 3×4 maps with holes, Close with density 0 to 0.9, kept to at most
        // 8 Far cells so that the 3^F shares stay few.
        let mut checked = 0;
        for (text, env) in connected(&maps, random_maps(777, 60, (4, 3), 10)) {
            let start = env.footprint().default_start();
            let input = WorkInput::new(&env, start);
            if input.reveal_prices.len() > 8 {
                continue;
            }
            checked += 1;
            for drones in 1..=3 {
                assert_eq!(
                    least_busy_time_by_reveal_prices(&input, drones),
                    by_reveal_prices_by_trying_all(&env, drones),
                    "{text:?} with {drones} drones"
                );
            }
        }
        assert!(checked >= 40, "only {checked} maps checked");
    }

    #[test]
    fn busy_times_are_sums_of_10_and_14() {
        let sums: Vec<u64> = (0..=50).map(at_least_a_busy_time).collect();
        let mut expected = vec![0];
        for steps in 1..=50u64 {
            let representable = |s: u64| (0..=s / 14).any(|b| (s - 14 * b).is_multiple_of(10));
            expected.push((steps..).find(|&s| representable(s)).unwrap());
        }
        assert_eq!(sums, expected);
        assert_eq!(at_least_a_busy_time(45), 48);
    }

    #[test]
    fn prices_are_least_over_the_high_moves_that_reveal_a_cell() {
        // A 1×5 strip: a High move along it reveals one cell, in 10 steps (600 sixtieths):
        // x + 2 moving East from x, x − 2 moving West (so (1,0) from (3,0) to (2,0)).
        let strip = parse("LLLLL").unwrap();
        let input = WorkInput::new(&strip, (0, 0));
        assert_eq!(input.prices, vec![Some(600); 4]);
        let open = parse(&"LLLLLLL\n".repeat(7)).unwrap();
        let input = WorkInput::new(&open, (0, 0));
        // Inside open ground a diagonal move reveals 5 cells in 14 steps: 14/5 steps each.
        assert_eq!(input.prices[0], Some(168));
    }

    #[test]
    fn the_fast_minimum_equals_trying_every_choice() {
        let maps = [
            "LLL\nLHL\nLLL",
            "LLLL\nLLLL\nLLLL\nLLLL\nLLLL\nLLLL",
            "HLLLH\nLLLLL\nLLHLL\nLLLLL\nHLLLH",
            "H L H L H\nLLLLLLLLL\nH L H L H",
            "LLLLLLLLLLLLLLLL\nHLLLLLLHLLLLLLLH",
            "HHLLHHLLLL\nLLLLLLLLLL\nLHLLLLLHLL\nLLLLHLLLLL\nLLLLLLLLLH",
        ];
        // And 40 random 7×7 maps with holes, Close with density 0 to 0.6.
        let mut checked = 0;
        for (text, env) in connected(&maps, random_maps(12345, 40, (7, 7), 8)) {
            checked += 1;
            let input = WorkInput::new(&env, env.footprint().default_start());
            for drones in 1..=5 {
                assert_eq!(
                    least_busy_time(&input, drones),
                    least_busy_time_by_trying_all(&input, drones),
                    "{text:?} with {drones} drones"
                );
                assert_eq!(
                    least_busy_time_with_diagonals(&input, drones),
                    with_diagonals_by_trying_all(&input, drones),
                    "{text:?} with {drones} drones, diagonals counted"
                );
            }
        }
        assert!(checked >= 30, "only {checked} maps checked");
    }
}
