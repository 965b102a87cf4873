//! Territories: the footprint cut into 3-wide lanes walked boustrophedon-wise, and that walk
//! cut into contiguous pieces of balanced estimated work, one per drone
//! (<https://en.wikipedia.org/wiki/Boustrophedon_cell_decomposition>).

use crate::world::{Footprint, Position};

use crate::planning::octile;

/// One row of one lane: up to three cells side by side, the unit of territory.
#[derive(Clone, Debug)]
pub(super) struct Row {
    /// In-bounds cells of the row.
    pub cells: Vec<Position>,
    /// The middle of the row (in bounds or not): a drone High over it sees the whole row.
    pub centre: Position,
    /// One step along the lane: `(0, 1)` for lanes running North–South, `(1, 0)` for East–West.
    pub along: (i32, i32),
}

impl Row {
    /// Where the row is, for estimating travel to it.
    pub fn anchor(&self) -> Position {
        self.centre
    }
}

/// Every row of the footprint in walking order: lanes three cells wide, walked
/// boustrophedon-wise (one way, then back) and chained across gaps by [`chain_segments`], so
/// consecutive rows are mostly neighbours and a High drone walking them reveals three new
/// cells per move. Lanes run North–South or East–West and start at one of three offsets,
/// whichever walk from `start` is shortest (octile travel between consecutive rows: a
/// ragged border makes short rows and gaps, which cost moves for few cells; penalising rows
/// whose middle is out of bounds as well made the nominal maps slower).
pub(super) fn lane_rows(footprint: &Footprint, start: Position) -> Vec<Row> {
    let cost = |rows: &[Row]| -> u64 {
        rows.windows(2)
            .map(|w| octile(w[0].anchor(), w[1].anchor()))
            .sum()
    };
    let mut best: Option<(u64, Vec<Row>)> = None;
    for transposed in [false, true] {
        for phase in 0..3 {
            let rows = chain_segments(lanes(footprint, transposed, phase), start);
            let c = cost(&rows);
            if best.as_ref().is_none_or(|(b, _)| c < *b) {
                best = Some((c, rows));
            }
        }
    }
    best.map(|(_, rows)| rows).unwrap_or_default()
}

/// Reorders `rows` (in lane order) so a drone starting at `start` walks them with short
/// jumps: each lane is cut where its rows stop being adjacent (a ragged border or a hole),
/// and the pieces are chained greedily, each next piece the one with the nearest end,
/// walked from that end. Plain lane order would cross a gap to reach a lone row beyond it
/// and come back.
fn chain_segments(rows: Vec<Row>, start: Position) -> Vec<Row> {
    let mut segments: Vec<Vec<Row>> = Vec::new();
    for row in rows {
        let adjacent = segments.last().and_then(|s| s.last()).is_some_and(|prev| {
            let (dx, dy) = (row.centre.0 - prev.centre.0, row.centre.1 - prev.centre.1);
            (dx, dy) == row.along || (-dx, -dy) == row.along
        });
        match segments.last_mut() {
            Some(segment) if adjacent => segment.push(row),
            _ => segments.push(vec![row]),
        }
    }
    let mut ordered = Vec::new();
    let mut here = start;
    let mut left: Vec<Option<Vec<Row>>> = segments.into_iter().map(Some).collect();
    for _ in 0..left.len() {
        // Nearest end of any remaining segment; ties to the earlier segment, then its head.
        let (k, from_tail) = left
            .iter()
            .enumerate()
            .filter_map(|(k, s)| s.as_ref().map(|s| (k, s)))
            .flat_map(|(k, s)| {
                let head = s[0].anchor();
                let tail = s[s.len() - 1].anchor();
                [
                    (octile(here, head), k, false),
                    (octile(here, tail), k, true),
                ]
            })
            .min()
            .map(|(_, k, from_tail)| (k, from_tail))
            .expect("a segment is left");
        let mut segment = left[k].take().expect("not yet taken");
        if from_tail {
            segment.reverse();
        }
        here = segment[segment.len() - 1].anchor();
        ordered.extend(segment);
    }
    ordered
}

/// The rows of lanes along y (`transposed = false`: lanes are columns x..x+2) or along x,
/// the first lane starting `phase` cells before the footprint's edge.
fn lanes(footprint: &Footprint, transposed: bool, phase: i32) -> Vec<Row> {
    let grid = footprint.grid();
    let (x0, y0) = grid.origin();
    // Work in (across, along) coordinates and map back.
    let (a0, l0, across, along_len) = if transposed {
        (y0, x0, grid.height(), grid.width())
    } else {
        (x0, y0, grid.width(), grid.height())
    };
    let at = |a: i32, l: i32| if transposed { (l, a) } else { (a, l) };
    let lanes = (across + phase + 2) / 3;
    let mut rows = Vec::new();
    for lane in 0..lanes {
        let left = a0 - phase + 3 * lane;
        let ls: Box<dyn Iterator<Item = i32>> = if lane % 2 == 0 {
            Box::new(l0..l0 + along_len)
        } else {
            Box::new((l0..l0 + along_len).rev())
        };
        for l in ls {
            let cells: Vec<Position> = (left..left + 3)
                .map(|a| at(a, l))
                .filter(|&p| footprint.contains(p))
                .collect();
            if !cells.is_empty() {
                rows.push(Row {
                    cells,
                    centre: at(left + 1, l),
                    along: if transposed { (1, 0) } else { (0, 1) },
                });
            }
        }
    }
    rows
}

/// Cuts `rows` (in walking order) into at most `drones` contiguous pieces so that the largest
/// of "travel from `start` to the piece + its estimated work" is as small as a greedy cut can
/// make it. Work is `cell_cost` steps per cell; travel is the octile distance in steps.
/// Returns the end index (exclusive) of each piece; pieces may be empty.
pub(super) fn balanced_cuts(
    rows: &[Row],
    start: Position,
    drones: usize,
    cell_cost: u64,
) -> Vec<usize> {
    let cost = |r: &Row| cell_cost * r.cells.len() as u64;
    let travel = |r: &Row| octile(start, r.anchor());
    // Greedy: each piece takes rows while its span stays within `limit`.
    let cut = |limit: u64| -> Vec<usize> {
        let mut ends = Vec::with_capacity(drones);
        let mut i = 0;
        while i < rows.len() && ends.len() < drones {
            // A drone walks its piece from whichever end is nearer the start.
            let to_first = travel(&rows[i]);
            let mut work = cost(&rows[i]);
            i += 1;
            while i < rows.len() && to_first.min(travel(&rows[i])) + work + cost(&rows[i]) <= limit
            {
                work += cost(&rows[i]);
                i += 1;
            }
            ends.push(i);
        }
        ends
    };
    let total: u64 = rows.iter().map(cost).sum();
    let far = rows.iter().map(travel).max().unwrap_or(0);
    let (mut lo, mut hi) = (0, total + far + 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if cut(mid).last().copied().unwrap_or(0) == rows.len() {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let mut ends = cut(lo);
    while ends.len() < drones {
        ends.push(rows.len());
    }
    ends
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn lanes_are_walked_north_then_south() {
        let env = parse("LLLL\nLLLL\n").unwrap();
        let rows = lanes(env.footprint(), false, 0);
        let centres: Vec<(i32, i32)> = rows.iter().map(|r| r.centre).collect();
        assert_eq!(centres, vec![(1, 0), (1, 1), (4, 1), (4, 0)]);
        assert_eq!(rows[2].cells, vec![(3, 1)]);
        // Starting two cells West of the map, the lanes are x = -2..0 and 1..3.
        assert_eq!(
            lanes(env.footprint(), false, 2).len(),
            4,
            "lanes x = -2..0 and 1..3"
        );
        let tall = parse("LL\nLL\nLL\nLL\n").unwrap();
        let best = lane_rows(tall.footprint(), (0, 0));
        assert_eq!(best.len(), 4);
        assert!(best.iter().all(|r| r.cells.len() == 2));
    }

    #[test]
    fn pieces_cover_every_row_and_far_pieces_are_shorter() {
        // A 30 × 3 strip: one East–West lane of 30 rows of 3 cells.
        let env = parse(&format!("{0}\n{0}\n{0}\n", "L".repeat(30))).unwrap();
        let rows = lane_rows(env.footprint(), (0, 0));
        assert_eq!(rows.len(), 30);
        let ends = balanced_cuts(&rows, (0, 0), 3, 6);
        assert_eq!(ends.len(), 3);
        assert_eq!(ends[2], 30);
        let sizes = [ends[0], ends[1] - ends[0], ends[2] - ends[1]];
        assert!(sizes[0] > sizes[1] && sizes[1] > sizes[2], "{sizes:?}");
    }

    #[test]
    fn a_lone_row_beyond_a_gap_is_visited_from_the_nearest_end() {
        // Lane x = 0..2 has rows y = 0..2 and a lone row at y = 6; lane x = 3..5 all of them.
        let env = parse("LLLLLL\nLLLLLL\nLLLLLL\n   LLL\n   LLL\n   LLL\nLLLLLL\n").unwrap();
        let rows = lanes(env.footprint(), false, 0);
        let chained = chain_segments(rows, (0, 0));
        let centres: Vec<(i32, i32)> = chained.iter().map(|r| r.centre).collect();
        assert_eq!(centres.len(), 11);
        assert_eq!(&centres[..3], &[(1, 0), (1, 1), (1, 2)]);
        // Then up the second lane, and the lone row last, from beside it.
        assert_eq!(centres[3], (4, 0));
        assert_eq!(centres[10], (1, 6));
    }
}
