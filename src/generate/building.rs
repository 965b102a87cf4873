//! `building`: a floor plan by recursive division. The box is split by walls (out of bounds)
//! into rooms and corridors; every room along a corridor has a door onto it, a random
//! spanning tree of further doors joins the rest, and a few extra doors make loops. Some rooms
//! are Close throughout (a lab, a store), some have a Close band along their walls (shelves,
//! cracks to inspect); corridors are Far.

use pathfinding::undirected::kruskal::kruskal_indices;
use rand_chacha::rand_core::Rng;

use crate::world::rng::{Bernoulli, uniform_below};
use crate::world::{DetailReq, Position};

use super::SpecError;
use super::check::{Fields, MAX_SIDE};
use super::footprint::Mask;
use super::leaf::{Leaf, Outline, cells_from_flags, hundredths, int, leaf_spec};

leaf_spec! {
    /// Rooms, corridors and doors.
    pub struct Building (default outline Outline::Rectangle) {
        /// Cells across a wall (default 1).
        #[serde(default = "int::<1>")]
        pub wall_thickness: u32,
        /// The shortest side a room may have (default 4).
        #[serde(default = "int::<4>")]
        pub min_room: u32,
        /// Rooms with a longer side are divided further, where a division fits (default 12).
        #[serde(default = "int::<12>")]
        pub max_room: u32,
        /// Chance that a division is a corridor between two walls, where one fits (default 0.3).
        #[serde(default = "hundredths::<30>")]
        pub corridor_probability: f64,
        /// Cells across a corridor (default 2).
        #[serde(default = "int::<2>")]
        pub corridor_width: u32,
        /// Cells along a door, or the whole shared wall where that is shorter (default 2).
        #[serde(default = "int::<2>")]
        pub door_width: u32,
        /// Chance of a door between two neighbouring rooms beyond those that connect the
        /// floor (default 0.1).
        #[serde(default = "hundredths::<10>")]
        pub loop_probability: f64,
        /// Chance that a room is Close throughout (default 0.15).
        #[serde(default = "hundredths::<15>")]
        pub close_room_probability: f64,
        /// Chance that a room that is not Close throughout has a Close band along its walls
        /// (default 0.5).
        #[serde(default = "hundredths::<50>")]
        pub wall_band_probability: f64,
        /// Cells across that band (default 1).
        #[serde(default = "int::<1>")]
        pub wall_band: u32,
        /// Chance that each cell's detail requirement is flipped (default 0).
        #[serde(default)]
        pub noise: f64,
    }
}

/// A room or corridor: the cells `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Room {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
    corridor: bool,
}

/// Two rooms facing each other across a wall, and where: the wall's cells
/// `[across, across + thickness)` on one axis, `[lo, hi)` on the other.
#[derive(Clone, Copy, Debug)]
struct Facing {
    rooms: (usize, usize),
    vertical_wall: bool,
    across: i32,
    lo: i32,
    hi: i32,
}

impl Building {
    /// Divides the box into rooms and corridors, largest regions first.
    fn divide(&self, rng: &mut impl Rng, width: i32, height: i32) -> Vec<Room> {
        let (t, min, max) = (
            self.wall_thickness as i32,
            self.min_room as i32,
            self.max_room as i32,
        );
        let corridor = Bernoulli::new(self.corridor_probability);
        let cw = self.corridor_width as i32;
        let mut rooms = Vec::new();
        // An explicit stack: a thin box divided many times would overflow a recursion.
        let mut pending = vec![(0, 0, width, height)];
        while let Some((x0, y0, x1, y1)) = pending.pop() {
            let (w, h) = (x1 - x0, y1 - y0);
            let room = Room {
                x0,
                y0,
                x1,
                y1,
                corridor: false,
            };
            if w <= max && h <= max {
                rooms.push(room);
                continue;
            }
            // Cut across the longer side, else the other when only that one fits.
            let fits = |side: i32| side >= 2 * min + t;
            let vertical = if w >= h { fits(w) } else { !fits(h) && fits(w) };
            let side = if vertical { w } else { h };
            if !fits(side) {
                rooms.push(room);
                continue;
            }
            let hall = side >= 2 * min + 2 * t + cw && corridor.sample(rng);
            let taken = if hall { 2 * t + cw } else { t };
            let first = min + uniform_below(rng, (side - taken - 2 * min + 1) as u64) as i32;
            let (a, b) = if vertical {
                let c = x0 + first;
                ((x0, y0, c, y1), (c + taken, y0, x1, y1))
            } else {
                let c = y0 + first;
                ((x0, y0, x1, c), (x0, c + taken, x1, y1))
            };
            if hall {
                let (hx0, hy0) = if vertical {
                    (a.2 + t, y0)
                } else {
                    (x0, a.3 + t)
                };
                rooms.push(Room {
                    x0: hx0,
                    y0: hy0,
                    x1: if vertical { hx0 + cw } else { x1 },
                    y1: if vertical { y1 } else { hy0 + cw },
                    corridor: true,
                });
            }
            pending.push(b);
            pending.push(a);
        }
        rooms
    }

    /// Every pair of rooms facing each other across a wall, with the span they share.
    fn facings(&self, rooms: &[Room], width: i32, height: i32) -> Vec<Facing> {
        // Room indices as u32: the grid is as large as the map.
        const NONE: u32 = u32::MAX;
        let mut owner = vec![NONE; (width * height) as usize];
        for (i, r) in rooms.iter().enumerate() {
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    owner[(y * width + x) as usize] = i as u32;
                }
            }
        }
        let t = self.wall_thickness as i32;
        let owner_at = |x: i32, y: i32| {
            ((0..width).contains(&x) && (0..height).contains(&y))
                .then(|| owner[(y * width + x) as usize])
                .filter(|&o| o != NONE)
                .map(|o| o as usize)
        };
        let mut facings = Vec::new();
        for (i, r) in rooms.iter().enumerate() {
            // East: the cells just beyond the wall, x = x1 + t, run by run of one owner.
            for (vertical_wall, across, span) in
                [(true, r.x1, r.y0..r.y1), (false, r.y1, r.x0..r.x1)]
            {
                let mut run: Option<(usize, i32)> = None;
                for k in span.clone().chain(std::iter::once(span.end)) {
                    let other = if k == span.end {
                        None
                    } else if vertical_wall {
                        owner_at(across + t, k).filter(|&o| rooms[o].x0 == across + t)
                    } else {
                        owner_at(k, across + t).filter(|&o| rooms[o].y0 == across + t)
                    };
                    if run.map(|(o, _)| o) != other {
                        if let Some((o, lo)) = run {
                            facings.push(Facing {
                                rooms: (i, o),
                                vertical_wall,
                                across,
                                lo,
                                hi: k,
                            });
                        }
                        run = other.map(|o| (o, k));
                    }
                }
            }
        }
        facings
    }

    /// Which facings get a door: all onto corridors, a random spanning tree, a few loops.
    fn doors(&self, rng: &mut impl Rng, rooms: &[Room], facings: &[Facing]) -> Vec<bool> {
        let onto_corridor = |f: &Facing| rooms[f.rooms.0].corridor || rooms[f.rooms.1].corridor;
        let weighted: Vec<(usize, usize, (u64, usize))> = facings
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let weight = if onto_corridor(f) {
                    0
                } else {
                    1 + rng.next_u64() / 2
                };
                (f.rooms.0, f.rooms.1, (weight, i))
            })
            .collect();
        let mut door: Vec<bool> = facings.iter().map(onto_corridor).collect();
        for (_, _, (_, i)) in kruskal_indices(rooms.len(), &weighted) {
            door[i] = true;
        }
        let extra = Bernoulli::new(self.loop_probability);
        for d in &mut door {
            *d |= extra.sample(rng);
        }
        door
    }
}

/// The rooms of one map.
pub(super) struct Floor {
    rooms: Vec<Room>,
}

impl Leaf for Building {
    const KIND: &'static str = "building";
    type Plan = Floor;

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        fields.count("wall_thickness", self.wall_thickness, 1..=MAX_SIDE)?;
        fields.count("min_room", self.min_room, 1..=MAX_SIDE)?;
        fields.count("max_room", self.max_room, self.min_room..=MAX_SIDE)?;
        fields.probability("corridor_probability", self.corridor_probability)?;
        fields.count("corridor_width", self.corridor_width, 1..=MAX_SIDE)?;
        fields.count("door_width", self.door_width, 1..=MAX_SIDE)?;
        fields.probability("loop_probability", self.loop_probability)?;
        fields.probability("close_room_probability", self.close_room_probability)?;
        fields.probability("wall_band_probability", self.wall_band_probability)?;
        fields.count("wall_band", self.wall_band, 0..=MAX_SIDE)?;
        fields.probability("noise", self.noise)
    }

    fn carve<R: Rng>(&self, rng: &mut R, mask: &mut Mask) -> Floor {
        let (width, height) = (mask.width() as i32, mask.height() as i32);
        let rooms = self.divide(rng, width, height);
        let facings = self.facings(&rooms, width, height);
        let doors = self.doors(rng, &rooms, &facings);
        let mut open = vec![false; mask.area()];
        let mut open_at = |p: Position| {
            if let Some(i) = mask.slot(p) {
                open[i] = true;
            }
        };
        for r in &rooms {
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    open_at((x, y));
                }
            }
        }
        let t = self.wall_thickness as i32;
        for (f, _) in facings.iter().zip(&doors).filter(|(_, d)| **d) {
            let w = (self.door_width as i32).min(f.hi - f.lo);
            let at = f.lo + uniform_below(rng, (f.hi - f.lo - w + 1) as u64) as i32;
            for k in at..at + w {
                for a in f.across..f.across + t {
                    open_at(if f.vertical_wall { (a, k) } else { (k, a) });
                }
            }
        }
        for y in 0..height {
            for x in 0..width {
                if !open[(y * width + x) as usize] {
                    mask.set((x, y), false);
                }
            }
        }
        Floor { rooms }
    }

    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, floor: Floor) -> Vec<(Position, DetailReq)> {
        let mut close = vec![false; mask.area()];
        let whole = Bernoulli::new(self.close_room_probability);
        let band = Bernoulli::new(self.wall_band_probability);
        let b = self.wall_band as i32;
        for r in floor.rooms.iter().filter(|r| !r.corridor) {
            let depth = if whole.sample(rng) {
                i32::MAX
            } else if band.sample(rng) {
                b
            } else {
                continue;
            };
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    let inward = (x - r.x0).min(r.x1 - 1 - x).min(y - r.y0).min(r.y1 - 1 - y);
                    if inward < depth
                        && let Some(i) = mask.slot((x, y))
                    {
                        close[i] = true;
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
    use crate::world::rng::{Stream, seeded_item};

    fn building(json: &str) -> Building {
        serde_json::from_str(json).unwrap()
    }

    /// Rooms and corridors tile the box less the walls: disjoint, no side under `min_room`,
    /// none over `max_room` unless too short to divide, and the doors without loops are a
    /// spanning tree of the rooms joined through corridors.
    #[test]
    fn divisions_tile_the_box_and_doors_without_loops_form_a_tree() {
        let b = building(
            r#"{"min_room": 3, "max_room": 9, "loop_probability": 0, "corridor_probability": 0.3,
                "width": 70, "height": 50}"#,
        );
        for i in 0..20 {
            let mut rng = seeded_item(1, Stream::Generator, i);
            let rooms = b.divide(&mut rng, 70, 50);
            let mut covered = vec![0u8; 70 * 50];
            for r in &rooms {
                let (w, h) = (r.x1 - r.x0, r.y1 - r.y0);
                if !r.corridor {
                    assert!(w >= 3 && h >= 3, "{r:?}");
                    assert!(w <= 9 || w < 2 * 3 + 1, "{r:?} could be divided");
                    assert!(h <= 9 || h < 2 * 3 + 1, "{r:?} could be divided");
                }
                for y in r.y0..r.y1 {
                    for x in r.x0..r.x1 {
                        covered[(y * 70 + x) as usize] += 1;
                    }
                }
            }
            assert!(covered.iter().all(|&c| c <= 1), "map {i}: rooms overlap");
            let walls = covered.iter().filter(|&&c| c == 0).count();
            assert!(
                walls > 0 && walls < 70 * 50 / 3,
                "map {i}: {walls} wall cells"
            );

            let facings = b.facings(&rooms, 70, 50);
            let doors = b.doors(&mut rng, &rooms, &facings);
            let onto_corridor = |f: &Facing| rooms[f.rooms.0].corridor || rooms[f.rooms.1].corridor;
            let mut group: Vec<usize> = (0..rooms.len()).collect();
            fn find(group: &mut [usize], a: usize) -> usize {
                if group[a] != a {
                    group[a] = find(group, group[a]);
                }
                group[a]
            }
            let mut tree_doors = 0;
            for (f, _) in facings.iter().zip(&doors).filter(|(_, d)| **d) {
                let (a, b) = (find(&mut group, f.rooms.0), find(&mut group, f.rooms.1));
                if onto_corridor(f) {
                    group[a] = b;
                } else {
                    assert_ne!(a, b, "map {i}: a door between rooms already joined");
                    group[a] = b;
                    tree_doors += 1;
                }
            }
            let roots = (0..rooms.len())
                .filter(|&r| find(&mut group, r) == r)
                .count();
            assert_eq!(roots, 1, "map {i}: the doors join every room");
            assert!(tree_doors > 0, "map {i}");
            assert!(
                facings.iter().filter(|f| onto_corridor(f)).count()
                    <= doors.iter().filter(|d| **d).count()
            );
        }
    }
}
