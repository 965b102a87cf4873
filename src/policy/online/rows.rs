//! Lane geometry: the rows lanes are made of, and the lanes a footprint is cut into. Lanes
//! run North–South or East–West, three cells wide (three new cells per 10-step High move),
//! or diagonally, five diagonals wide (five new cells per 14-step diagonal move: a diagonal
//! row is the L of cells such a step newly sees). Which layout a map gets is
//! [`super::territory`]'s choice.

use crate::planning::octile;
use crate::world::{Footprint, Position, block_around};

/// One row of one lane, the unit of territory: up to three cells side by side across a
/// cardinal lane, or the L of up to five cells a High drone newly sees stepping along a
/// diagonal one.
#[derive(Clone, Debug)]
pub(super) struct Row {
    /// In-bounds cells of the row.
    pub cells: Vec<Position>,
    /// The middle of the row (in bounds or not): a drone High over it sees the whole row.
    pub centre: Position,
    /// One step along the lane: `(0, 1)` for lanes running North–South, `(1, 0)` for
    /// East–West, `(1, 1)` or `(1, -1)` for diagonal ones.
    pub along: (i32, i32),
}

/// The flight from row `a` to row `b` beyond the one move between neighbouring rows (10
/// steps in a cardinal lane, 14 in a diagonal one), which a row's cell cost already counts:
/// 0 for neighbours.
pub(super) fn jump(a: &Row, b: &Row) -> u64 {
    octile(a.anchor(), b.anchor()).saturating_sub(octile((0, 0), a.along))
}

impl Row {
    /// A row of one cell in a lane running North–South (for tests of what is done with rows).
    #[cfg(test)]
    pub fn lone(centre: Position) -> Row {
        Row {
            cells: vec![centre],
            centre,
            along: (0, 1),
        }
    }

    /// Where the row is, for estimating travel to it.
    pub fn anchor(&self) -> Position {
        self.centre
    }

    /// A High position that sees every cell of the row for which `unseen` holds: the row's
    /// middle or the middle of a row beside it, else (a row clipped by the border, whose
    /// middles may lie outside) one of the positions around its first unseen cell; that cell
    /// itself when none sees them all. `None` when the row has nothing left to see. Of
    /// these, the one nearest to `at`, counting the way on through the anchors of the rows
    /// `ahead` that still have an unseen cell it does not see (a position that also shows the
    /// next rows saves their moves); ties go to the one that sees the most unseen cells
    /// besides. The positions around the first cell matter because the border clips
    /// diagonal rows at both ends of every track.
    pub fn sight(
        &self,
        footprint: &Footprint,
        at: Position,
        ahead: &[&Row],
        unseen: impl Fn(Position) -> bool,
    ) -> Option<Position> {
        let first = *self.cells.iter().find(|&&c| unseen(c))?;
        let (c, s) = (self.centre, self.along);
        let way = |p: Position| {
            let mut here = p;
            let mut length = octile(at, p);
            for row in ahead {
                if row.cells.iter().any(|&q| unseen(q) && !sees(p, q)) {
                    length += octile(here, row.anchor());
                    here = row.anchor();
                }
            }
            length
        };
        // Unseen cells in bounds a drone over `p` sees (negated: more sorts first).
        let reveal = |p: Position| {
            -(block_around(p)
                .filter(|&q| footprint.contains(q) && unseen(q))
                .count() as i64)
        };
        let sights = [c, (c.0 - s.0, c.1 - s.1), (c.0 + s.0, c.1 + s.1)]
            .into_iter()
            // Column by column (x, then y): ties between equal ways go to the first found.
            .chain((-1..=1).flat_map(|dx| (-1..=1).map(move |dy| (first.0 + dx, first.1 + dy))))
            .filter(|&p| {
                footprint.contains(p)
                    && self
                        .cells
                        .iter()
                        .filter(|&&q| unseen(q))
                        .all(|&q| sees(p, q))
            });
        // The shortest way first, then (only among those, which keeps the team walk cheap)
        // the most revealing.
        let mut best: Option<(u64, Position)> = None;
        let mut tied = Vec::new();
        for p in sights {
            let w = way(p);
            match best {
                Some((b, _)) if w > b => {}
                Some((b, _)) if w == b => tied.push(p),
                _ => {
                    best = Some((w, p));
                    tied.clear();
                    tied.push(p);
                }
            }
        }
        if tied.len() > 1 {
            return tied.into_iter().min_by_key(|&p| reveal(p));
        }
        best.map(|(_, p)| p).or(Some(first))
    }
}

/// Whether a drone High over `p` sees `q`.
fn sees(p: Position, q: Position) -> bool {
    (p.0 - q.0).abs() <= 1 && (p.1 - q.1).abs() <= 1
}

/// Whether `row` follows `prev` along their lane.
pub(super) fn beside(prev: &Row, row: &Row) -> bool {
    let (dx, dy) = (row.centre.0 - prev.centre.0, row.centre.1 - prev.centre.1);
    (dx, dy) == row.along || (-dx, -dy) == row.along
}

/// The rows of lanes along y (`transposed = false`: lanes are columns x..x+2) or along x,
/// the first lane starting `phase` cells before the footprint's edge.
pub(super) fn lanes(footprint: &Footprint, transposed: bool, phase: i32) -> Vec<Row> {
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

/// The rows of diagonal lanes: tracks of High positions along (1, 1) (`flipped`: along
/// (1, −1)), five diagonals apart so the 3×3 views from one track cover a band of five
/// diagonals and the bands tile the plane. A row is the five cells a High drone newly sees
/// stepping onto a track position from the one before it: an L around that position, one
/// cell on each diagonal of the band. The first track's band starts `phase` diagonals
/// before the footprint's corner.
pub(super) fn diagonal_lanes(footprint: &Footprint, flipped: bool, phase: i32) -> Vec<Row> {
    let grid = footprint.grid();
    let (x0, y0) = grid.origin();
    let (x1, y1) = (x0 + grid.width() - 1, y0 + grid.height() - 1);
    // Work in coordinates where the lanes run along (1, 1): y mirrored when flipped.
    let sy = if flipped { -1 } else { 1 };
    let (v0, v1) = if flipped { (-y1, -y0) } else { (y0, y1) };
    let real = |(x, v): (i32, i32)| (x, sy * v);
    // Track k holds the positions (t + k, t); its band is the diagonals x − v in k−2..=k+2.
    let (u0, u1) = (x0 - v1, x1 - v0);
    let tracks = (u1 - u0 + 1 + phase + 4) / 5;
    let mut rows = Vec::new();
    for track in 0..tracks {
        let k = u0 - phase + 2 + 5 * track;
        // Rows whose L can reach the grid: cells x in t+k−1..=t+k+1, v in t−1..=t+1.
        let (lo, hi) = ((x0 - k - 1).max(v0 - 1), (x1 - k + 1).min(v1 + 1));
        let mut ts: Vec<i32> = (lo..=hi).collect();
        if track % 2 == 1 {
            ts.reverse();
        }
        for t in ts {
            let (cx, cv) = (t + k, t);
            let cells: Vec<Position> = [
                (cx - 1, cv + 1),
                (cx, cv + 1),
                (cx + 1, cv + 1),
                (cx + 1, cv),
                (cx + 1, cv - 1),
            ]
            .into_iter()
            .map(real)
            .filter(|&p| footprint.contains(p))
            .collect();
            if !cells.is_empty() {
                rows.push(Row {
                    cells,
                    centre: real((cx, cv)),
                    along: (1, sy),
                });
            }
        }
    }
    rows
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
    }

    #[test]
    fn a_diagonal_row_is_what_a_diagonal_step_newly_sees() {
        let env = parse(&"LLLLLLL\n".repeat(7)).unwrap();
        let footprint = env.footprint();
        let view = |p: Position| -> Vec<Position> {
            let mut v: Vec<Position> = block_around(p).filter(|&q| footprint.contains(q)).collect();
            v.sort();
            v
        };
        for flipped in [false, true] {
            for phase in 0..5 {
                let rows = diagonal_lanes(footprint, flipped, phase);
                // The rows tile the footprint: each of the 49 cells in exactly one row.
                let mut cells: Vec<Position> = rows.iter().flat_map(|r| r.cells.clone()).collect();
                cells.sort();
                cells.dedup();
                assert_eq!(cells.len(), 49);
                assert_eq!(rows.iter().map(|r| r.cells.len()).sum::<usize>(), 49);
                for r in &rows {
                    assert_eq!(r.along, (1, if flipped { -1 } else { 1 }));
                    assert!(r.cells.len() <= 5 && r.cells.iter().all(|&q| sees(r.centre, q)));
                    // A whole row: the cells seen from its centre and not from the track
                    // position before it.
                    let before = (r.centre.0 - r.along.0, r.centre.1 - r.along.1);
                    if r.cells.len() == 5 {
                        let mut fresh: Vec<Position> = view(r.centre)
                            .into_iter()
                            .filter(|&q| !sees(before, q))
                            .collect();
                        let mut got = r.cells.clone();
                        fresh.sort();
                        got.sort();
                        assert_eq!(got, fresh, "row at {:?}", r.centre);
                    }
                }
            }
        }
    }
}
