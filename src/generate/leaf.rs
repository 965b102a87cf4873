//! What every leaf generator shares: its box, the outline drawn in it, holes, a start region
//! forced to one detail requirement, and the draw that repeats until the map is connected.

use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::world::{DetailReq, Environment, Patch, Position};

use super::check::{Fields, MAX_HOLES, MAX_SIDE};
use super::footprint::{Mask, hole, random_footprint, rectangle_footprint};
use super::{GenerateError, SpecError};
use crate::world::rng::{Bernoulli, uniform_below};

/// Redraws a leaf generator makes before it gives up on producing a connected map (fewer on
/// large maps, see [`tries`]).
pub const MAX_TRIES: u32 = 1000;
/// Cells a leaf may draw over all its tries together before giving up.
pub const TRY_CELLS: u64 = 100_000_000;

/// How many redraws a map of `area` cells gets: [`MAX_TRIES`], fewer for large maps so that
/// a spec that never connects is refused in bounded time, but always at least 10.
pub fn tries(area: u64) -> u32 {
    (TRY_CELLS / area.max(1)).clamp(10, u64::from(MAX_TRIES)) as u32
}

/// The shape of the in-bounds area before a kind lays out its structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outline {
    /// The thesis's random quadrilateral through one point on each side of the box.
    Quadrilateral,
    /// The whole box.
    Rectangle,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Holes {
    pub count: u32,
    pub max_radius: u32,
}

/// The cells within `radius` king moves of the default start, all given `detail`: a dense
/// map whose drones start over Far ground, or a sparse one whose start is Close.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartRegion {
    pub detail: DetailReq,
    #[serde(default = "int::<4>")]
    pub radius: u32,
}

/// A serde default of `N` (`default = "int::<3>"`).
pub(super) fn int<const N: u32>() -> u32 {
    N
}

/// A serde default of `N / 100` (`default = "hundredths::<25>"` for 0.25).
pub(super) fn hundredths<const N: i32>() -> f64 {
    f64::from(N) / 100.0
}

/// Declares a leaf kind's spec: its own fields, then those every leaf shares (the box,
/// outline, holes and start region), read by `shape()` with the kind's default outline.
macro_rules! leaf_spec {
    (
        $(#[$meta:meta])*
        pub struct $name:ident (default outline $outline:expr) {
            $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
            /// Cells across the box (1 to `MAX_SIDE`).
            pub width: u32,
            /// Cells up the box (1 to `MAX_SIDE`).
            pub height: u32,
            /// How far each row's ends may move from the outline, in cells.
            #[serde(default)]
            pub border_variation: u32,
            #[doc = concat!("The outline's shape (default `", stringify!($outline), "`).")]
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub outline: Option<$crate::generate::Outline>,
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub holes: Option<$crate::generate::Holes>,
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub start_region: Option<$crate::generate::StartRegion>,
        }

        impl $crate::generate::leaf::Shaped for $name {
            fn shape(&self) -> $crate::generate::leaf::Shape<'_> {
                $crate::generate::leaf::Shape {
                    width: self.width,
                    height: self.height,
                    border_variation: self.border_variation,
                    outline: self.outline.unwrap_or($outline),
                    holes: self.holes.as_ref(),
                    start_region: self.start_region.as_ref(),
                }
            }
        }
    };
}
pub(super) use leaf_spec;

/// The footprint part of a leaf generator.
#[derive(Clone, Copy, Debug)]
pub struct Shape<'a> {
    pub width: u32,
    pub height: u32,
    pub border_variation: u32,
    pub outline: Outline,
    pub holes: Option<&'a Holes>,
    pub start_region: Option<&'a StartRegion>,
}

/// A leaf spec's shared fields, read with its kind's default outline (`leaf_spec!`).
pub(super) trait Shaped {
    fn shape(&self) -> Shape<'_>;
}

/// A kind of leaf generator: the structure it lays into its footprint and how it fills it.
pub(super) trait Leaf: Shaped {
    /// The kind's name in specs and manifests.
    const KIND: &'static str;
    /// What `carve` decided that `fill` needs (racks, rooms).
    type Plan;
    /// Checks the kind's own fields (the shared ones are checked by [`validate`]).
    fn check(&self, fields: &Fields) -> Result<(), SpecError>;
    /// Takes the kind's structure out of the footprint: racks, walls; nothing for most kinds.
    fn carve<R: Rng>(&self, rng: &mut R, mask: &mut Mask) -> Self::Plan;
    /// The detail requirement of every in-bounds cell.
    fn fill<R: Rng>(
        &self,
        rng: &mut R,
        mask: &Mask,
        plan: Self::Plan,
    ) -> Vec<(Position, DetailReq)>;
    /// The chance that each cell's detail requirement is flipped after `fill`.
    fn noise(&self) -> f64 {
        0.0
    }
}

/// Checks a leaf spec at JSON path `at`.
pub(super) fn validate<L: Leaf>(leaf: &L, at: &str) -> Result<(), SpecError> {
    let here = if at.is_empty() {
        L::KIND.to_string()
    } else {
        format!("{at}.{}", L::KIND)
    };
    let fields = Fields::new(here);
    let shape = leaf.shape();
    for (name, side) in [("width", shape.width), ("height", shape.height)] {
        if side == 0 || side > MAX_SIDE {
            fields.refuse(
                name,
                format!("{side} is not a side length (from 1 to {MAX_SIDE})"),
            )?;
        }
    }
    fields.count("border_variation", shape.border_variation, 0..=MAX_SIDE)?;
    if let Some(holes) = shape.holes {
        let at = fields.nested("holes");
        at.count("count", holes.count, 0..=MAX_HOLES)?;
        at.count("max_radius", holes.max_radius, 0..=MAX_SIDE)?;
    }
    if let Some(region) = shape.start_region {
        fields
            .nested("start_region")
            .count("radius", region.radius, 0..=MAX_SIDE)?;
    }
    leaf.check(&fields)
}

/// Draws footprints (outline, holes, the kind's structure) until one is connected, then fills
/// it and applies the start region. `path` is the mixture path taken to this leaf.
pub(super) fn draw<L: Leaf, R: Rng>(
    leaf: &L,
    rng: &mut R,
    path: &str,
) -> Result<Environment, GenerateError> {
    let shape = leaf.shape();
    let tries = tries(u64::from(shape.width) * u64::from(shape.height));
    for _ in 0..tries {
        let mut mask = match shape.outline {
            Outline::Quadrilateral => {
                random_footprint(rng, shape.width, shape.height, shape.border_variation)
            }
            Outline::Rectangle => {
                rectangle_footprint(rng, shape.width, shape.height, shape.border_variation)
            }
        };
        if let Some(holes) = shape.holes {
            for _ in 0..holes.count {
                let k = uniform_below(rng, mask.len() as u64) as usize;
                let centre = mask.nth(k).expect("k is below the number of cells");
                hole(&mut mask, centre, holes.max_radius);
            }
        }
        let plan = leaf.carve(rng, &mut mask);
        if !mask.is_connected() {
            continue;
        }
        let mut cells = leaf.fill(rng, &mask, plan);
        add_noise(rng, &mut cells, leaf.noise());
        if let Some(region) = shape.start_region {
            force_start_region(&mut cells, region);
        }
        let patches = cells.into_iter().map(|(p, d)| (p, Patch(d)));
        if let Ok(env) = Environment::from_patches(patches) {
            return Ok(env);
        }
    }
    Err(GenerateError {
        path: format!("{path}{}", L::KIND),
        tries,
    })
}

/// Gives every cell within the region's radius of the default start (the least position by
/// x, then y) the region's detail requirement.
fn force_start_region(cells: &mut [(Position, DetailReq)], region: &StartRegion) {
    let Some(&(start, _)) = cells.iter().min_by_key(|(p, _)| *p) else {
        return;
    };
    let r = i64::from(region.radius);
    for (p, detail) in cells {
        let d = (i64::from(p.0) - i64::from(start.0))
            .abs()
            .max((i64::from(p.1) - i64::from(start.1)).abs());
        if d <= r {
            *detail = region.detail;
        }
    }
}

/// The in-bounds cells in order, each with `detail` of it.
pub(super) fn cells_of(
    mask: &Mask,
    mut detail: impl FnMut(Position) -> DetailReq,
) -> Vec<(Position, DetailReq)> {
    mask.positions().map(|p| (p, detail(p))).collect()
}

/// The in-bounds cells in order, Close where `close` (one flag per slot of the box) is set.
pub(super) fn cells_from_flags(mask: &Mask, close: &[bool]) -> Vec<(Position, DetailReq)> {
    cells_of(mask, |p| {
        if close[mask.slot(p).expect("in the box")] {
            DetailReq::Close
        } else {
            DetailReq::Far
        }
    })
}

/// Flips each cell's detail requirement with probability `noise` (clutter in an aisle, a
/// gap in a crop row), one draw per cell in order.
fn add_noise(rng: &mut impl Rng, cells: &mut [(Position, DetailReq)], noise: f64) {
    let flip = Bernoulli::new(noise);
    if flip.is_never() {
        return;
    }
    for (_, detail) in cells {
        if flip.sample(rng) {
            *detail = match detail {
                DetailReq::Close => DetailReq::Far,
                DetailReq::Far => DetailReq::Close,
            };
        }
    }
}
