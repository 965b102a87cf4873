//! Random footprints (`randomFootprint`) and holes (`hole`), thesis section 2.1.4.

use rand_chacha::rand_core::Rng;

use crate::world::rng::uniform_below;
use crate::world::{NEIGHBOR_OFFSETS, Position};

/// Which cells of a `width × height` box are in bounds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    width: i32,
    height: i32,
    cells: Vec<bool>,
}

impl Mask {
    pub fn new(width: u32, height: u32) -> Mask {
        Mask {
            width: width as i32,
            height: height as i32,
            cells: vec![false; width as usize * height as usize],
        }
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
        if let Some(i) = self.slot(p) {
            self.cells[i] = inside;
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
    pub fn len(&self) -> usize {
        self.cells.iter().filter(|&&c| c).count()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// An in-bounds cell with an out-of-bounds neighbour.
    pub fn is_border(&self, (x, y): Position) -> bool {
        self.contains((x, y))
            && NEIGHBOR_OFFSETS
                .iter()
                .any(|&(dx, dy)| !self.contains((x + dx, y + dy)))
    }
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
}
