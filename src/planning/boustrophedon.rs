//! The [boustrophedon](https://en.wikipedia.org/wiki/Boustrophedon_cell_decomposition) sweep
//! order of a footprint: bands of columns taken West to East, each band swept along y in the
//! direction that begins nearest where the previous band ended ("snaking").
//!
//! With bands one column wide this is the thesis's Low Sweep order (section 3.1.2: up the first
//! column, down the next, …); with bands three columns wide it is the order of lanes a High
//! drone, which sees a 3×3 block, flies so that each view covers new cells.

use crate::world::{Footprint, Position};

/// Every footprint cell once, in sweep order: bands of `band_width` columns from the
/// footprint's westmost column; within a band, rows along the band's direction, each row
/// West to East. The first band runs from the end nearer `start` (upward on a tie); every
/// later band from the end nearer the last row of the band before (on a tie, against that
/// band's direction).
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::boustrophedon;
/// let env = parse("LLL\nLHL\nLLL").unwrap();
/// let order = boustrophedon(env.footprint(), (0, 0), 1);
/// assert_eq!(order[..4], [(0, 0), (0, 1), (0, 2), (1, 2)]);
/// assert_eq!(order.len(), 9);
/// ```
pub fn boustrophedon(footprint: &Footprint, start: Position, band_width: u32) -> Vec<Position> {
    let width = band_width.max(1) as i32;
    let grid = footprint.grid();
    let (x0, _) = grid.origin();
    let mut order = Vec::with_capacity(footprint.len());
    // Footprint positions are ordered by x then y, so each band is a contiguous run of them.
    let positions = footprint.positions();
    let mut begin = 0;
    let mut last: Option<(i32, bool)> = None; // (y where the previous band ended, went up)
    while begin < positions.len() {
        let band = (positions[begin].0 - x0) / width;
        let end = begin
            + positions[begin..]
                .iter()
                .take_while(|p| (p.0 - x0) / width == band)
                .count();
        let mut cells: Vec<Position> = positions[begin..end].to_vec();
        cells.sort_by_key(|&(x, y)| (y, x));
        let (low, high) = (cells[0].1, cells[cells.len() - 1].1);
        let up = match last {
            None => start.1.abs_diff(low) <= start.1.abs_diff(high),
            Some((y, went_up)) => {
                let (from_low, from_high) = (y.abs_diff(low), y.abs_diff(high));
                if from_low == from_high {
                    !went_up
                } else {
                    from_low < from_high
                }
            }
        };
        if !up {
            // Rows from the top down, each still West to East.
            cells.sort_by_key(|&(x, y)| (-y, x));
        }
        last = Some((cells[cells.len() - 1].1, up));
        order.extend(cells);
        begin = end;
    }
    order
}
