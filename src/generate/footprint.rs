//! Footprints: the thesis's random quadrilaterals (`randomFootprint`) and holes (`hole`),
//! section 2.1.4, and rectangles for the structured kinds.

use rand_chacha::rand_core::Rng;

use crate::world::rng::uniform_below;
use crate::world::{NEIGHBOR_OFFSETS, Position};

/// Which cells of a `width × height` box are in bounds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    width: i32,
    height: i32,
    cells: Vec<bool>,
    /// In-bounds cells per row, so that counting them and finding the k-th is cheap.
    row_counts: Vec<u32>,
}

impl Mask {
    pub fn new(width: u32, height: u32) -> Mask {
        Mask {
            width: width as i32,
            height: height as i32,
            cells: vec![false; width as usize * height as usize],
            row_counts: vec![0; height as usize],
        }
    }
    pub fn width(&self) -> u32 {
        self.width as u32
    }
    pub fn height(&self) -> u32 {
        self.height as u32
    }
    /// Dense index of a position inside the box.
    pub fn slot(&self, (x, y): Position) -> Option<usize> {
        ((0..self.width).contains(&x) && (0..self.height).contains(&y))
            .then(|| (y * self.width + x) as usize)
    }
    /// Number of cells of the box.
    pub fn area(&self) -> usize {
        self.cells.len()
    }
    pub fn contains(&self, p: Position) -> bool {
        self.slot(p).is_some_and(|i| self.cells[i])
    }
    pub fn set(&mut self, p: Position, inside: bool) {
        if let Some(i) = self.slot(p)
            && self.cells[i] != inside
        {
            self.cells[i] = inside;
            let row = &mut self.row_counts[p.1 as usize];
            if inside {
                *row += 1;
            } else {
                *row -= 1;
            }
        }
    }
    /// Whether every in-bounds cell is 8-connected to the first one in (x, y) order, the
    /// default start (a flood fill over the box).
    pub fn is_connected(&self) -> bool {
        let start = (0..self.width)
            .flat_map(|x| (0..self.height).map(move |y| (x, y)))
            .find(|&p| self.contains(p));
        let Some(start) = start else {
            return false;
        };
        let mut seen = vec![false; self.cells.len()];
        let mut stack = vec![start];
        let mut reached = 0;
        if let Some(i) = self.slot(start) {
            seen[i] = true;
        }
        while let Some((x, y)) = stack.pop() {
            reached += 1;
            for (dx, dy) in NEIGHBOR_OFFSETS {
                let q = (x + dx, y + dy);
                if let Some(i) = self.slot(q)
                    && self.cells[i]
                    && !seen[i]
                {
                    seen[i] = true;
                    stack.push(q);
                }
            }
        }
        reached == self.len()
    }
    /// In-bounds cells, row by row from y = 0.
    pub fn positions(&self) -> impl Iterator<Item = Position> + '_ {
        (0..self.height)
            .flat_map(move |y| (0..self.width).map(move |x| (x, y)))
            .filter(|&p| self.contains(p))
    }
    /// The `k`-th in-bounds cell in the order of [`Mask::positions`], found row by row.
    pub fn nth(&self, mut k: usize) -> Option<Position> {
        for (y, &count) in self.row_counts.iter().enumerate() {
            if k < count as usize {
                let row = &self.cells[y * self.width as usize..][..self.width as usize];
                let x = row.iter().enumerate().filter(|(_, c)| **c).nth(k)?.0;
                return Some((x as i32, y as i32));
            }
            k -= count as usize;
        }
        None
    }
    pub fn len(&self) -> usize {
        self.row_counts.iter().map(|&c| c as usize).sum()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Per slot of the box, how many king moves its cell is from the nearest cell out of
    /// bounds (the outside of the box included): 0 out of bounds, 1 on the border, and so
    /// on inward (a breadth-first search from every border cell).
    pub fn depths(&self) -> Vec<u32> {
        let mut depth = vec![0; self.cells.len()];
        let mut frontier: Vec<Position> = self.positions().filter(|&p| self.is_border(p)).collect();
        for &p in &frontier {
            depth[self.slot(p).expect("in the box")] = 1;
        }
        let mut level = 1;
        while !frontier.is_empty() {
            level += 1;
            let mut next = Vec::new();
            for (x, y) in frontier {
                for (dx, dy) in NEIGHBOR_OFFSETS {
                    let q = (x + dx, y + dy);
                    if let Some(i) = self.slot(q)
                        && self.cells[i]
                        && depth[i] == 0
                    {
                        depth[i] = level;
                        next.push(q);
                    }
                }
            }
            frontier = next;
        }
        depth
    }
    /// An in-bounds cell with an out-of-bounds neighbour.
    pub fn is_border(&self, (x, y): Position) -> bool {
        self.contains((x, y))
            && NEIGHBOR_OFFSETS
                .iter()
                .any(|&(dx, dy)| !self.contains((x + dx, y + dy)))
    }
}

/// The whole `width × height` box, each row's two ends then moved inward by up to `variation`
/// cells (rows keep at least one cell).
pub fn rectangle_footprint(rng: &mut impl Rng, width: u32, height: u32, variation: u32) -> Mask {
    let mut mask = Mask::new(width, height);
    let (w, v) = (width as i32, variation as u64);
    for y in 0..height as i32 {
        let lo = uniform_below(rng, v + 1) as i32;
        let hi = w - 1 - uniform_below(rng, v + 1) as i32;
        let (lo, hi) = (lo.min(w - 1), hi.max(0));
        for x in lo.min(hi)..=lo.max(hi) {
            mask.set((x, y), true);
        }
    }
    mask
}

/// A footprint drawn as the thesis describes: one random point on each side of the box,
/// joined into a quadrilateral whose rows are filled; each row's two border points are then
/// moved by up to `variation` cells (clamped to the box). Rows are never empty; whether
/// neighbouring rows touch is left to the caller's connectivity check.
pub fn random_footprint(rng: &mut impl Rng, width: u32, height: u32, variation: u32) -> Mask {
    let (w, h) = (width as i32, height as i32);
    let mut draw = |n: i32| uniform_below(rng, n as u64) as i32;
    let bottom = (draw(w), 0);
    let right = (w - 1, draw(h));
    let top = (draw(w), h - 1);
    let left = (0, draw(h));
    let v = variation as i32;
    let corners = [bottom, right, top, left];
    let mut mask = Mask::new(width, height);
    for y in 0..h {
        // The row's extent is where the quadrilateral's edges cross it (it is convex).
        let crossings = (0..4).flat_map(|i| edge_crossing(corners[i], corners[(i + 1) % 4], y));
        let (west, east) = crossings.fold((w, -1), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)));
        let lo = (west + draw(2 * v + 1) - v).clamp(0, w - 1);
        let hi = (east + draw(2 * v + 1) - v).clamp(0, w - 1);
        for x in lo.min(hi)..=lo.max(hi) {
            mask.set((x, y), true);
        }
    }
    mask
}

/// The x extent of the segment from `a` to `b` at height `y`, if it reaches that height: one
/// rounded point, or the whole segment when it is horizontal.
fn edge_crossing(a: Position, b: Position, y: i32) -> Option<(i32, i32)> {
    if y < a.1.min(b.1) || y > a.1.max(b.1) {
        return None;
    }
    if a.1 == b.1 {
        return Some((a.0.min(b.0), a.0.max(b.0)));
    }
    let x = segment_x(a, b, y);
    Some((x, x))
}

/// The x of the (not horizontal) segment from `a` to `b` at height `y`, rounded half away
/// from zero, in integers so that no float differs between machines.
fn segment_x(a: Position, b: Position, y: i32) -> i32 {
    let dy = b.1 - a.1;
    let num = 2 * (y - a.1) * (b.0 - a.0);
    let den = 2 * dy;
    // Round num / den half away from zero.
    let q = (num.abs() + dy.abs()) / den.abs();
    a.0 + if (num < 0) != (den < 0) { -q } else { q }
}

/// Removes a hole around `centre`: Chebyshev rings from the centre outward, up to
/// `max_radius`, stopping before a ring would touch the border, i.e. hold a cell that is out
/// of bounds or has an out-of-bounds neighbour (other than the hole itself). Ring d is off the
/// border exactly when rings d and d + 1 are in bounds, so the ring around a hole always stays
/// in bounds and a hole never disconnects the map. Returns how many cells were removed.
pub fn hole(mask: &mut Mask, centre: Position, max_radius: u32) -> usize {
    let mut removed = 0;
    for d in 0..=max_radius as i32 {
        let ring = chebyshev_ring(centre, d);
        let touches_border = ring
            .iter()
            .chain(&chebyshev_ring(centre, d + 1))
            .any(|&p| !mask.contains(p));
        if touches_border {
            break;
        }
        for &p in &ring {
            mask.set(p, false);
        }
        removed += ring.len();
    }
    removed
}

/// The cells at Chebyshev distance exactly `d` from `centre`.
pub fn chebyshev_ring((cx, cy): Position, d: i32) -> Vec<Position> {
    if d == 0 {
        return vec![(cx, cy)];
    }
    let mut ring = Vec::with_capacity(8 * d as usize);
    for x in cx - d..=cx + d {
        ring.push((x, cy - d));
        ring.push((x, cy + d));
    }
    for y in cy - d + 1..cy + d {
        ring.push((cx - d, y));
        ring.push((cx + d, y));
    }
    ring
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_x_rounds_like_the_continuous_line() {
        assert_eq!(segment_x((0, 0), (10, 4), 1), 3); // 2.5 rounds away from zero
        assert_eq!(segment_x((0, 0), (10, 4), 2), 5);
        assert_eq!(segment_x((10, 0), (0, 4), 1), 7); // the offset −2.5 rounds to −3
        assert_eq!(edge_crossing((2, 3), (7, 3), 3), Some((2, 7)));
        assert_eq!(edge_crossing((2, 3), (7, 5), 6), None);
    }

    #[test]
    fn chebyshev_rings_have_8d_cells_at_distance_d() {
        for d in 0..5 {
            let ring = chebyshev_ring((2, -1), d);
            assert_eq!(ring.len(), if d == 0 { 1 } else { 8 * d as usize });
            assert!(
                ring.iter()
                    .all(|&(x, y)| (x - 2).abs().max((y + 1).abs()) == d)
            );
        }
    }

    #[test]
    fn a_hole_stops_before_the_border() {
        let mut mask = Mask::new(9, 9);
        for x in 0..9 {
            for y in 0..9 {
                mask.set((x, y), true);
            }
        }
        // From the centre of a 9×9 square, rings 0 to 3 are off the border; ring 4 is the edge.
        assert_eq!(hole(&mut mask, (4, 4), 10), 1 + 8 + 16 + 24);
        assert_eq!(mask.len(), 32);
        let mut mask = Mask::new(9, 9);
        for x in 0..9 {
            for y in 0..9 {
                mask.set((x, y), true);
            }
        }
        assert_eq!(hole(&mut mask, (4, 4), 1), 9, "the radius limits the hole");
        assert_eq!(
            hole(&mut mask, (2, 4), 3),
            0,
            "a centre next to another hole removes nothing"
        );
        assert_eq!(hole(&mut mask, (1, 1), 3), 1, "ring 2 would leave the box");
        assert_eq!(
            hole(&mut mask, (0, 4), 3),
            0,
            "a border centre removes nothing"
        );
    }

    #[test]
    fn the_nth_cell_and_the_depths_follow_the_mask() {
        let mut mask = Mask::new(5, 4);
        for (x, y) in [(1, 0), (3, 0), (0, 2), (1, 2), (2, 2), (4, 3)] {
            mask.set((x, y), true);
        }
        mask.set((3, 0), false);
        mask.set((3, 0), false);
        assert_eq!(mask.len(), 5);
        let all: Vec<_> = mask.positions().collect();
        assert_eq!(
            (0..5).map(|k| mask.nth(k).unwrap()).collect::<Vec<_>>(),
            all
        );
        assert_eq!(mask.nth(5), None);

        let mut square = Mask::new(7, 7);
        for x in 0..7 {
            for y in 0..7 {
                square.set((x, y), true);
            }
        }
        let depths = square.depths();
        assert_eq!(depths[square.slot((0, 3)).unwrap()], 1);
        assert_eq!(depths[square.slot((2, 5)).unwrap()], 2);
        assert_eq!(depths[square.slot((3, 3)).unwrap()], 4);
        square.set((3, 3), false);
        let depths = square.depths();
        assert_eq!(depths[square.slot((3, 3)).unwrap()], 0);
        assert_eq!(depths[square.slot((3, 4)).unwrap()], 1, "beside the hole");
    }

    #[test]
    fn a_rectangle_footprint_is_the_box_with_row_ends_moved_inward() {
        let mut rng = crate::world::rng::seeded(2, crate::world::rng::Stream::Generator);
        assert_eq!(rectangle_footprint(&mut rng, 6, 4, 0).len(), 24);
        let mask = rectangle_footprint(&mut rng, 20, 30, 3);
        for y in 0..30 {
            let xs: Vec<i32> = mask.positions().filter(|p| p.1 == y).map(|p| p.0).collect();
            assert!(!xs.is_empty() && xs.windows(2).all(|w| w[1] == w[0] + 1));
            assert!(xs[0] <= 3 && *xs.last().unwrap() >= 16, "row {y}: {xs:?}");
        }
        assert!(mask.len() < 600, "some ends moved");
        assert_eq!(
            rectangle_footprint(&mut rng, 1, 3, 5).len(),
            3,
            "rows keep a cell"
        );
    }
}
