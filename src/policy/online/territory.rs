//! Territories: the footprint cut into lanes walked boustrophedon-wise, and that walk cut
//! into contiguous pieces of balanced estimated work, one per drone
//! (<https://en.wikipedia.org/wiki/Boustrophedon_cell_decomposition>).
//!
//! Lanes run diagonally on most maps: a High drone stepping diagonally (14 steps) sees five
//! new cells, 2.8 steps a cell, against three per 10-step cardinal move, 3.33 a cell
//! ([`super::rows`]). The lanes' segments are chained greedily by nearest end, then
//! shortened by 2-opt (a stretch walked backwards) and Or-opt (a segment moved inside
//! another, where a ragged border's nubs cost a short detour instead of a jump), all by
//! ground travel estimates ([`Ground`]: octile distances raised where the border is in the
//! way), so rows across a notch of the border are not put next to each other. The lane
//! orientation and offset are chosen by simulating the team's High walk
//! ([`team_high_walk`]), which counts what the jumps between row anchors do not: short rows,
//! rows already seen on the way, travel. A dense map's lanes are worse diagonal (a Low sweep
//! of an L takes more moves per cell), but dense maps go to the spanning-tree sweep.
//!
//! The greedy chain picks short segments up late, so a piece can end in a few rows beside
//! another drone's piece; [`hand_ends`] moves such a segment into the piece it lies nearer
//! to, in every layout before the team walk compares them, and the walk is cut afresh.
//!
//! What was tried on the way (other chainings, a border band of laps, other margins) is in
//! `docs/experiments.md`.

use crate::world::{Footprint, Position, block_around};

use crate::planning::{
    balanced_split_either_end, chain_nearest_end, cheapest_insertion, octile, or_opt_into_runs,
    two_opt_runs,
};

use super::ground::Ground;
use super::rows::{Row, beside, diagonal_lanes, lanes};

/// Every row of the footprint in walking order, and where each of `drones` pieces of it ends
/// ([`balanced_cuts`]): lanes walked boustrophedon-wise (one way, then back) and chained
/// across gaps by [`chain_segments`], so consecutive rows are mostly neighbours. Lanes run
/// North–South or East–West, three cells wide at one of three offsets (three new cells per
/// 10-step move), or diagonally, five diagonals wide at one of five offsets
/// ([`diagonal_lanes`]: five new cells per 14-step move), whichever lets the team see every
/// row soonest by [`team_high_walk`], cardinal lanes only when that is [`CARDINAL_MARGIN`]
/// sooner. The walk counts what a ragged border costs (short rows, rows seen from a
/// neighbour, jumps between segments) and the travel from `start` to each piece, which
/// lanes running away from the start shorten.
pub(super) fn territories(
    footprint: &Footprint,
    start: Position,
    drones: usize,
    cell_cost: u64,
    ground: &Ground,
) -> (Vec<Row>, Vec<usize>) {
    let finish = |rows: &[Row], ends: &[usize]| -> u64 {
        let mut begin = 0;
        let pieces: Vec<Vec<&Row>> = ends
            .iter()
            .map(|&end| {
                let mut piece: Vec<&Row> = rows[begin..end].iter().collect();
                begin = end;
                if let (Some(first), Some(last)) = (piece.first(), piece.last())
                    && octile(start, last.anchor()) < octile(start, first.anchor())
                {
                    piece.reverse();
                }
                piece
            })
            .collect();
        team_high_walk(footprint, &pieces, start)
    };
    let mut best: Option<(u64, Vec<Row>, Vec<usize>)> = None;
    let cardinal = (0..6).map(|i| (lanes(footprint, i >= 3, i % 3), CARDINAL_MARGIN));
    let diagonal = (0..10).map(|i| (diagonal_lanes(footprint, i >= 5, i % 5), 0));
    for (layout, margin) in cardinal.chain(diagonal) {
        let rows = chain_segments(layout, start, ground);
        let ends = balanced_cuts(&rows, start, drones, cell_cost, ground);
        // Short segments the chain left at a piece's end go to the piece they lie beside.
        let (rows, ends) = match hand_ends(&rows, &ends, ground) {
            Some(moved) => {
                let ends = balanced_cuts(&moved, start, drones, cell_cost, ground);
                (moved, ends)
            }
            None => (rows, ends),
        };
        let c = finish(&rows, &ends) * (100 + margin) / 100;
        if best.as_ref().is_none_or(|(b, _, _)| c < *b) {
            best = Some((c, rows, ends));
        }
    }
    best.map(|(_, rows, ends)| (rows, ends))
        .unwrap_or_else(|| (Vec::new(), vec![0; drones]))
}

/// The most rows an end segment handed to another piece may have ([`hand_ends`]).
const END_ROWS: usize = 8;

/// The walk `rows`, cut at `ends`, with short segments at their ends moved into the
/// piece they lie beside: the greedy chain picks short segments up late, so a piece can end
/// in a few rows next to another drone's piece, far from the rest of its own. A first or
/// last segment (rows beside each other along the lane) of at most [`END_ROWS`] rows whose
/// nearest row of another piece is nearer (octile) than the rest of its own piece goes into
/// the piece nearest it, where it adds the least ground travel, walked either way; the
/// pieces stay in their order, and the caller cuts the walk afresh. `None` when nothing
/// moves.
fn hand_ends(rows: &[Row], ends: &[usize], ground: &Ground) -> Option<Vec<Row>> {
    let mut begin = 0;
    let mut pieces: Vec<Vec<Row>> = ends
        .iter()
        .map(|&end| {
            let piece = rows[begin..end].to_vec();
            begin = end;
            piece
        })
        .collect();
    let near = |a: &[Row], b: &[Row]| {
        a.iter()
            .flat_map(|r| b.iter().map(move |o| octile(r.anchor(), o.anchor())))
            .min()
            .unwrap_or(u64::MAX)
    };
    let d = |a: Position, b: Position| ground.between(a, b) as i64;
    let mut moved = false;
    for p in 0..pieces.len() {
        for _ in 0..2 * END_ROWS {
            let piece = &pieces[p];
            let n = piece.len();
            // The first and the last segment, by where the piece is not beside itself.
            let head = (1..n).find(|&i| !beside(&piece[i - 1], &piece[i]));
            let tail = (1..n).rev().find(|&i| !beside(&piece[i - 1], &piece[i]));
            let (Some(head), Some(tail)) = (head, tail) else {
                break;
            };
            // (end range, the nearest other piece and how much nearer it is)
            let mut best: Option<(usize, usize, usize, u64)> = None;
            for (from, to) in [(0, head), (tail, n)] {
                if to - from > END_ROWS {
                    continue;
                }
                let segment = &piece[from..to];
                let rest: Vec<Row> = piece[..from].iter().chain(&piece[to..]).cloned().collect();
                let own = near(segment, &rest);
                for (q, other) in pieces.iter().enumerate() {
                    if q == p || other.is_empty() {
                        continue;
                    }
                    let there = near(segment, other);
                    let saved = own.saturating_sub(there);
                    if saved > 0 && best.is_none_or(|(.., s)| saved > s) {
                        best = Some((from, to, q, saved));
                    }
                }
            }
            let Some((from, to, q, _)) = best else {
                break;
            };
            let segment: Vec<Row> = pieces[p].drain(from..to).collect();
            let (h, t) = (segment[0].anchor(), segment[segment.len() - 1].anchor());
            let walk: Vec<Position> = pieces[q].iter().map(Row::anchor).collect();
            let at = cheapest_insertion(&walk, h, t, true, d).expect("the other piece has rows");
            let (i, reversed) = (at.index, at.reversed);
            let mut segment = segment;
            if reversed {
                segment.reverse();
            }
            pieces[q].splice(i..i, segment);
            moved = true;
        }
    }
    moved.then(|| pieces.into_iter().flatten().collect())
}

/// How much cheaper (in percent) the team walk must find cardinal lanes than diagonal ones
/// to take them: where the walk preferred cardinal lanes by a few percent it was mostly
/// wrong. Cardinal lanes stay where they are clearly sooner, as on a strip four or
/// six cells wide (a strip three wide is walked as fast along diagonal rows, whose sight
/// then lies on its middle line).
const CARDINAL_MARGIN: u64 = 10;

/// When the last of a team of drones, all starting High at `start`, has seen its piece (in
/// steps): each flies to the [`Row::sight`] of its next row as the drones do (diagonal hops
/// first), the drone whose clock is earliest moving first, and a row anyone has seen on the
/// way costs nothing. Travel to a far piece over rows another drone walks later is thus
/// counted as the waste it is. (The drones really leave the start at Low and ascend at
/// their first row; simulating that chose worse lanes.)
fn team_high_walk(footprint: &Footprint, pieces: &[Vec<&Row>], start: Position) -> u64 {
    let grid = footprint.grid();
    let mut seen = vec![false; grid.len()];
    let unseen = |seen: &[bool], q: Position| !grid.index(q).is_some_and(|i| seen[i]);
    // Per drone: where it is, its clock, its next row.
    let mut drones: Vec<(Position, u64, usize)> = vec![(start, 0, 0); pieces.len()];
    loop {
        // The earliest drone with a row left to see (ties to the lower), and where it goes
        // for it. Only that drone's goal is needed: finding it alone, rather than every
        // drone's, keeps the walk cheap with many drones and layouts.
        let mut next: Option<(usize, Position)> = None;
        while let Some(k) = (0..drones.len())
            .filter(|&k| drones[k].2 < pieces[k].len())
            .min_by_key(|&k| drones[k].1)
        {
            let (at, _, row) = &mut drones[k];
            // Without the way on to the next row: the walk chose worse layouts with it.
            let goal = pieces[k][*row].sight(footprint, *at, &[], |q| unseen(&seen, q));
            match goal {
                Some(goal) => {
                    next = Some((k, goal));
                    break;
                }
                None => *row += 1,
            }
        }
        let Some((k, goal)) = next else {
            break;
        };
        let (at, clock, _) = &mut drones[k];
        // At its goal (only where it starts) the drone just looks; the row is then seen.
        if *at != goal {
            let hop = (
                at.0 + (goal.0 - at.0).signum(),
                at.1 + (goal.1 - at.1).signum(),
            );
            *clock += octile(*at, hop);
            *at = hop;
        }
        for p in block_around(*at) {
            if let Some(i) = grid.index(p) {
                seen[i] = true;
            }
        }
    }
    drones.iter().map(|&(_, clock, _)| clock).max().unwrap_or(0)
}

/// Reorders `rows` (in lane order) so a drone starting at `start` walks them with short
/// jumps: each lane is cut where its rows stop being adjacent (a ragged border or a hole),
/// and the pieces are chained greedily, each next piece the one with the nearest end,
/// walked from that end ([`chain_nearest_end`]), then shortened by 2-opt and Or-opt. Plain
/// lane order would cross a gap to reach a lone row beyond it and come back.
fn chain_segments(rows: Vec<Row>, start: Position, ground: &Ground) -> Vec<Row> {
    let mut segments: Vec<Vec<Row>> = Vec::new();
    for row in rows {
        let adjacent = segments
            .last()
            .and_then(|s| s.last())
            .is_some_and(|prev| beside(prev, &row));
        match segments.last_mut() {
            Some(segment) if adjacent => segment.push(row),
            _ => segments.push(vec![row]),
        }
    }
    let d = |a, b| ground.between(a, b);
    let mut ordered = chain_nearest_end(segments, start, Row::anchor, d);
    improve_chain(&mut ordered, start, ground);
    move_segments(&mut ordered, start, ground);
    ordered.into_iter().flatten().collect()
}

/// Moves each segment of `chain` to where visiting it costs least, inside another segment
/// ([`or_opt_into_runs`]): a ragged border leaves one- and two-row nubs beside a lane, which
/// a detour from the lane beside them reaches more cheaply than a jump there and back. The
/// octile distances bound the ground estimates from below, so most places are not priced.
fn move_segments(chain: &mut Vec<Vec<Row>>, start: Position, ground: &Ground) {
    or_opt_into_runs(
        chain,
        start,
        Row::anchor,
        |a, b| ground.between(a, b),
        octile,
    );
}

/// Shortens the jumps of a chain of segments walked from `start` by 2-opt
/// ([`two_opt_runs`]): the greedy chain leaves long jumps back across the map at its end.
fn improve_chain(chain: &mut [Vec<Row>], start: Position, ground: &Ground) {
    two_opt_runs(
        chain,
        start,
        Row::anchor,
        |a, b| ground.between(a, b),
        octile,
    );
}

/// Cuts `rows` (in walking order) into `drones` contiguous pieces (some possibly empty) so
/// that the largest of "travel from `start` to the piece's nearer end + its estimated work"
/// is small ([`balanced_split_either_end`]). Work is `cell_cost` steps per cell plus half of
/// each jump between rows that are not beside each other (the drones re-chain their rows,
/// and a jump often crosses rows seen on the way); travel and jumps are `ground` travel
/// estimates in steps. Returns the end index (exclusive) of each piece.
fn balanced_cuts(
    rows: &[Row],
    start: Position,
    drones: usize,
    cell_cost: u64,
    ground: &Ground,
) -> Vec<usize> {
    let travels: Vec<u64> = rows
        .iter()
        .map(|r| ground.between(start, r.anchor()))
        .collect();
    let jumps = (0..rows.len()).map(|i| {
        i.checked_sub(1).map_or(0, |p| {
            let (a, b) = (&rows[p], &rows[i]);
            ground
                .between(a.anchor(), b.anchor())
                .saturating_sub(octile((0, 0), a.along))
                / 2
        })
    });
    // prefix[i]: the work of rows[..i], each row's cells and the jump onto it.
    let mut prefix = vec![0u64; rows.len() + 1];
    for (i, (row, jump)) in rows.iter().zip(jumps).enumerate() {
        prefix[i + 1] = prefix[i] + cell_cost * row.cells.len() as u64 + jump;
    }
    // The jump onto a piece's first row is not the piece's work.
    let first_jump = |a: usize| prefix[a + 1] - prefix[a] - cell_cost * rows[a].cells.len() as u64;
    let span = |a: usize, b: usize| prefix[b] - prefix[a] - first_jump(a);
    balanced_split_either_end(rows.len(), drones, |i| travels[i], span)
        .into_iter()
        .map(|r| r.end)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_square_is_cut_into_diagonal_lanes() {
        let square = parse(&format!("{}\n", "L".repeat(12)).repeat(12)).unwrap();
        let (rows, _) = territories(
            square.footprint(),
            (0, 0),
            3,
            6,
            &Ground::new(square.footprint()),
        );
        assert!(rows.iter().all(|r| r.along.0 != 0 && r.along.1 != 0));
        assert_eq!(rows.iter().map(|r| r.cells.len()).sum::<usize>(), 144);
    }

    #[test]
    fn pieces_cover_every_row_and_far_pieces_are_shorter() {
        // A 30 × 3 strip. Whatever lanes the team walk picks, the pieces hold every row.
        let env = parse(&format!("{0}\n{0}\n{0}\n", "L".repeat(30))).unwrap();
        let (rows, ends) =
            territories(env.footprint(), (0, 0), 3, 6, &Ground::new(env.footprint()));
        assert_eq!(ends.len(), 3);
        assert_eq!(ends[2], rows.len());
        assert_eq!(rows.iter().map(|r| r.cells.len()).sum::<usize>(), 90);
        // Cut as one East–West lane of 30 rows of 3 cells (no jumps inside it), the pieces
        // farther from the start are shorter.
        let lane = lanes(env.footprint(), true, 0);
        assert_eq!(lane.len(), 30);
        let ends = balanced_cuts(&lane, (0, 0), 3, 6, &Ground::new(env.footprint()));
        assert_eq!(ends[2], 30);
        let sizes = [ends[0], ends[1] - ends[0], ends[2] - ends[1]];
        assert!(sizes[0] > sizes[1] && sizes[1] > sizes[2], "{sizes:?}");
    }

    #[test]
    fn a_lone_row_beyond_a_gap_is_visited_from_the_nearest_end() {
        // Lane x = 0..2 has rows y = 0..2 and a lone row at y = 6; lane x = 3..5 all of them.
        let env = parse("LLLLLL\nLLLLLL\nLLLLLL\n   LLL\n   LLL\n   LLL\nLLLLLL\n").unwrap();
        let rows = lanes(env.footprint(), false, 0);
        let chained = chain_segments(rows, (0, 0), &Ground::new(env.footprint()));
        let centres: Vec<(i32, i32)> = chained.iter().map(|r| r.centre).collect();
        assert_eq!(centres.len(), 11);
        assert_eq!(&centres[..3], &[(1, 0), (1, 1), (1, 2)]);
        // Then up the second lane, and the lone row last, from beside it.
        assert_eq!(centres[3], (4, 0));
        assert_eq!(centres[10], (1, 6));
    }

    #[test]
    fn the_team_walk_counts_travel_over_rows_another_drone_walks() {
        // A 6 × 3 strip: one East–West lane of six rows of three cells, from its West end.
        let env = parse("LLLLLL\nLLLLLL\nLLLLLL\n").unwrap();
        let rows = lanes(env.footprint(), true, 0);
        assert_eq!(rows.len(), 6);
        // Pieces given by where each ends.
        let walk = |ends: &[usize]| {
            let mut begin = 0;
            let pieces: Vec<Vec<&Row>> = ends
                .iter()
                .map(|&end| {
                    let piece = rows[begin..end].iter().collect();
                    begin = end;
                    piece
                })
                .collect();
            team_high_walk(env.footprint(), &pieces, (0, 1))
        };
        // Over (0, 1) it sees x = 0..1; four moves East see the rest.
        assert_eq!(walk(&[6]), 40);
        // A second drone for the East half flies over the West half first: no sooner.
        assert_eq!(walk(&[3, 6]), 40);
    }

    #[test]
    fn a_nub_beside_a_lane_is_visited_on_the_way_past_it() {
        let row = |centre: Position| Row {
            cells: vec![centre],
            centre,
            along: (0, 1),
        };
        let lane = |x: i32, ys: &[i32]| ys.iter().map(|&y| row((x, y))).collect::<Vec<_>>();
        // Up x = 0, the one-row nub at (1, 2), then down x = 3: the nub costs a jump back.
        let mut chain = vec![
            lane(0, &[0, 1, 2, 3, 4]),
            vec![row((1, 2))],
            lane(3, &[4, 3, 2, 1, 0]),
        ];
        let env = parse(&"LLLL\n".repeat(5)).unwrap();
        move_segments(&mut chain, (0, 0), &Ground::new(env.footprint()));
        let centres: Vec<Position> = chain.iter().flatten().map(|r| r.centre).collect();
        assert_eq!(
            &centres[..6],
            &[(0, 0), (0, 1), (1, 2), (0, 2), (0, 3), (0, 4)],
            "the nub is a detour from x = 0"
        );
        assert_eq!(centres.len(), 11);
    }

    #[test]
    fn a_short_end_segment_goes_to_the_piece_beside_it() {
        let lane = |x: i32, ys: &[i32]| ys.iter().map(|&y| Row::lone((x, y))).collect::<Vec<_>>();
        let env = parse(&"LLLLLLLLLLLL\n".repeat(10)).unwrap();
        let ground = Ground::new(env.footprint());
        // Piece 0: up x = 0, then two rows at x = 10 beside piece 1 (down x = 11).
        let mut rows = lane(0, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
        rows.extend(lane(10, &[3, 4]));
        rows.extend(lane(11, &[9, 8, 7, 6, 5, 4, 3, 2, 1, 0]));
        let centres = |rows: &[Row]| rows.iter().map(|r| r.centre).collect::<Vec<_>>();
        let moved = hand_ends(&rows, &[12, 22], &ground).expect("the end segment moves");
        let mut want = centres(&lane(0, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]));
        want.extend(centres(&lane(11, &[9, 8, 7, 6, 5, 4])));
        // Into piece 1 between (11, 4) and (11, 3), walked from (10, 4): 10 steps added
        // (between (11, 5) and (11, 4) it would add 18).
        want.extend([(10, 4), (10, 3)]);
        want.extend(centres(&lane(11, &[3, 2, 1, 0])));
        assert_eq!(centres(&moved), want);
        // Nine rows are more than an end segment may have: nothing moves.
        let mut rows = lane(0, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
        rows.extend(lane(10, &[0, 1, 2, 3, 4, 5, 6, 7, 8]));
        rows.extend(lane(11, &[9, 8, 7, 6, 5, 4, 3, 2, 1, 0]));
        assert!(hand_ends(&rows, &[19, 29], &ground).is_none());
        // A segment as near its own piece as the other stays.
        let mut rows = lane(0, &[0, 1, 2, 3, 4]);
        rows.extend(lane(5, &[0, 1]));
        rows.extend(lane(10, &[1, 0]));
        assert!(hand_ends(&rows, &[7, 9], &ground).is_none());
    }
}
