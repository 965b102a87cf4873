//! `warehouse`: rows of shelf racks, out of bounds, whose long faces are Close; Far aisles
//! between the rows and cross-aisles through them, including one at each end, so every aisle
//! connects.

use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::world::rng::{Bernoulli, uniform_below};
use crate::world::{DetailReq, Position};

use super::SpecError;
use super::check::{Fields, MAX_SIDE};
use super::footprint::Mask;
use super::leaf::{Leaf, Outline, cells_from_flags, hundredths, int, leaf_spec};

/// Which way the racks run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// Along x (East–West).
    Horizontal,
    /// Along y (North–South).
    Vertical,
    /// Each map draws one of the two.
    #[default]
    Random,
}

leaf_spec! {
    /// Shelf racks in a grid of rows and columns.
    pub struct Warehouse (default outline Outline::Rectangle) {
        /// Which way the racks run (default `random`).
        #[serde(default)]
        pub orientation: Orientation,
        /// Cells across a rack (back-to-back shelves), out of bounds (default 2).
        #[serde(default = "int::<2>")]
        pub rack_depth: u32,
        /// Cells along a rack between cross-aisles (default 12).
        #[serde(default = "int::<12>")]
        pub rack_length: u32,
        /// Cells across an aisle between two rows of racks (default 3).
        #[serde(default = "int::<3>")]
        pub aisle_width: u32,
        /// Cells across a cross-aisle (default 3).
        #[serde(default = "int::<3>")]
        pub cross_aisle_width: u32,
        /// Close cells in front of each long face of a rack (default 1).
        #[serde(default = "int::<1>")]
        pub face_depth: u32,
        /// Cells of a face that are Close or Far together (default 4).
        #[serde(default = "int::<4>")]
        pub bay_length: u32,
        /// Chance that a bay of a face is Close (default 0.9).
        #[serde(default = "hundredths::<90>")]
        pub face_probability: f64,
        /// Up to this many cells are cut off each end of each rack (default 0).
        #[serde(default)]
        pub length_jitter: u32,
        /// Chance that each cell's detail requirement is flipped (default 0).
        #[serde(default)]
        pub noise: f64,
    }
}

/// One rack in the frame where racks run along the first axis: `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rack {
    x0: i32,
    x1: i32,
    y0: i32,
    y1: i32,
}

/// The racks of one map and whether the rack frame is the map's transposed.
pub(super) struct Racks {
    racks: Vec<Rack>,
    vertical: bool,
}

/// Places `n` items of `length` with `gap` before, between and after them in `span` cells,
/// the leftover split between both ends: the start of each item. One item fills what the
/// two end gaps leave when no item of `length` fits; none when not even that does.
fn lay_out(span: i32, length: i32, gap: i32) -> (Vec<i32>, i32) {
    let n = (span - gap) / (length + gap);
    if n <= 0 {
        return if span > 2 * gap {
            (vec![gap], span - 2 * gap)
        } else {
            (Vec::new(), 0)
        };
    }
    let leftover = span - n * length - (n + 1) * gap;
    let first = leftover / 2 + gap;
    ((0..n).map(|i| first + i * (length + gap)).collect(), length)
}

impl Leaf for Warehouse {
    const KIND: &'static str = "warehouse";
    type Plan = Racks;

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        fields.count("rack_depth", self.rack_depth, 1..=MAX_SIDE)?;
        fields.count("rack_length", self.rack_length, 1..=MAX_SIDE)?;
        fields.count("aisle_width", self.aisle_width, 1..=MAX_SIDE)?;
        fields.count("cross_aisle_width", self.cross_aisle_width, 1..=MAX_SIDE)?;
        fields.count("face_depth", self.face_depth, 0..=MAX_SIDE)?;
        fields.count("bay_length", self.bay_length, 1..=MAX_SIDE)?;
        fields.probability("face_probability", self.face_probability)?;
        fields.count("length_jitter", self.length_jitter, 0..=MAX_SIDE)?;
        fields.probability("noise", self.noise)
    }

    fn carve<R: Rng>(&self, rng: &mut R, mask: &mut Mask) -> Racks {
        let vertical = match self.orientation {
            Orientation::Horizontal => false,
            Orientation::Vertical => true,
            Orientation::Random => uniform_below(rng, 2) == 1,
        };
        let (along, across) = if vertical {
            (mask.height(), mask.width())
        } else {
            (mask.width(), mask.height())
        };
        let (columns, length) = lay_out(
            along as i32,
            self.rack_length as i32,
            self.cross_aisle_width as i32,
        );
        let (rows, depth) = lay_out(
            across as i32,
            self.rack_depth as i32,
            self.aisle_width as i32,
        );
        let jitter = u64::from(self.length_jitter);
        let mut racks = Vec::with_capacity(rows.len() * columns.len());
        for &y0 in &rows {
            for &x0 in &columns {
                let cut_lo = (uniform_below(rng, jitter + 1) as i32).min(length - 1);
                let cut_hi = (uniform_below(rng, jitter + 1) as i32).min(length - 1 - cut_lo);
                racks.push(Rack {
                    x0: x0 + cut_lo,
                    x1: x0 + length - cut_hi,
                    y0,
                    y1: y0 + depth,
                });
            }
        }
        let to_map = |(x, y): Position| if vertical { (y, x) } else { (x, y) };
        for rack in &racks {
            for y in rack.y0..rack.y1 {
                for x in rack.x0..rack.x1 {
                    mask.set(to_map((x, y)), false);
                }
            }
        }
        Racks { racks, vertical }
    }

    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, plan: Racks) -> Vec<(Position, DetailReq)> {
        let to_map = |(x, y): Position| if plan.vertical { (y, x) } else { (x, y) };
        let mut close = vec![false; mask.area()];
        let bay = Bernoulli::new(self.face_probability);
        let (face, bay_length) = (self.face_depth as i32, self.bay_length as i32);
        for rack in &plan.racks {
            for rows in [rack.y0 - face..rack.y0, rack.y1..rack.y1 + face] {
                for start in (rack.x0..rack.x1).step_by(bay_length as usize) {
                    if !bay.sample(rng) {
                        continue;
                    }
                    for y in rows.clone() {
                        for x in start..(start + bay_length).min(rack.x1) {
                            if let Some(i) = mask.slot(to_map((x, y))) {
                                close[i] = true;
                            }
                        }
                    }
                }
            }
        }
        cells_from_flags(mask, &close)
    }

    fn noise(&self) -> f64 {
        self.noise
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn racks_are_laid_out_with_a_gap_at_each_end_and_the_leftover_split() {
        // 3 racks of 5 with gaps of 2 take 3·5 + 4·2 = 23 of 25 cells: one spare at each end.
        assert_eq!(lay_out(25, 5, 2), (vec![3, 10, 17], 5));
        assert_eq!(lay_out(7, 10, 2), (vec![2], 3), "one shortened rack");
        assert_eq!(lay_out(4, 10, 2), (vec![], 0), "no room for a rack");
    }
}
