//! Environment generation from a spec (docs/generator-spec.md, thesis section 2.1.4): the
//! thesis's random footprints with holes, filled by independent or clustered draws; map
//! families laid out as structures (warehouse, building, rows, linear, coast); weighted
//! mixtures of them that nest. Pure: a generator and a seeded generator in, an environment
//! out.

mod building;
mod check;
mod coast;
mod fill;
mod footprint;
mod geometry;
mod leaf;
mod linear;
mod rows;
mod shuffle;
pub mod stats;
mod warehouse;

use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::world::rng::unit_float;
use crate::world::{DetailReq, Position};

pub use building::Building;
pub use check::{MAX_BANDS, MAX_BRANCHES, MAX_HOLES, MAX_ISLAND_RADIUS, MAX_ISLANDS, MAX_SIDE};
pub use coast::Coast;
pub use footprint::{Mask, chebyshev_ring, hole, random_footprint, rectangle_footprint};
pub use geometry::direction;
pub use leaf::{Holes, MAX_TRIES, Outline, StartRegion, TRY_CELLS, tries};
pub use linear::Linear;
pub use rows::Rows;
pub use shuffle::shuffle;
pub use warehouse::{Orientation, Warehouse};

use check::Fields;
use leaf::{Leaf, leaf_spec};

/// A distribution of environments (the JSON of docs/generator-spec.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Generator {
    /// Each cell Close with `close_probability`, independently.
    Bernoulli(Bernoulli),
    /// Close cells in clumps: each cell leans toward its already-filled neighbours.
    Clustered(Clustered),
    /// Rows of shelf racks (out of bounds) with Close faces, Far aisles and cross-aisles.
    Warehouse(Warehouse),
    /// Rooms, corridors and doors; walls out of bounds; Close rooms and Close bands along walls.
    Building(Building),
    /// Long thin Close stripes: crop rows, solar-panel rows.
    Rows(Rows),
    /// Close bands crossing a Far field: roads, rivers, pipelines.
    Linear(Linear),
    /// A large Close region beside a large Far one.
    Coast(Coast),
    /// One of several generators, picked in proportion to its weight.
    Mixture(Vec<Branch>),
}

leaf_spec! {
    /// Each cell Close with `close_probability`, independently.
    pub struct Bernoulli (default outline Outline::Quadrilateral) {
        pub close_probability: f64,
    }
}

leaf_spec! {
    /// Close cells in clumps.
    pub struct Clustered (default outline Outline::Quadrilateral) {
        pub close_probability: f64,
        pub neighbor_effect: f64,
    }
}

impl Leaf for Bernoulli {
    const KIND: &'static str = "bernoulli";
    type Plan = ();

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        fields.probability("close_probability", self.close_probability)
    }
    fn carve<R: Rng>(&self, _: &mut R, _: &mut Mask) {}
    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, _: ()) -> Vec<(Position, DetailReq)> {
        fill::bernoulli(rng, mask, self.close_probability)
    }
}

impl Leaf for Clustered {
    const KIND: &'static str = "clustered";
    type Plan = ();

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        fields.probability("close_probability", self.close_probability)?;
        if !self.neighbor_effect.is_finite() {
            return fields.refuse("neighbor_effect", "must be a finite number".into());
        }
        Ok(())
    }
    fn carve<R: Rng>(&self, _: &mut R, _: &mut Mask) {}
    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, _: ()) -> Vec<(Position, DetailReq)> {
        fill::clustered(rng, mask, self.close_probability, self.neighbor_effect)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Branch {
    pub weight: f64,
    pub generator: Generator,
}

/// A spec field that makes no sense, with its JSON path.
#[derive(Debug, Error, PartialEq)]
#[error("{path}: {message}")]
pub struct SpecError {
    pub path: String,
    pub message: String,
}

/// A spec that could not produce a valid environment.
#[derive(Debug, Error, PartialEq)]
#[error("{path}: no connected map in {tries} tries; lower border_variation or enlarge the map")]
pub struct GenerateError {
    pub path: String,
    pub tries: u32,
}

/// One generated environment and where in the spec it came from.
#[derive(Clone, Debug)]
pub struct Generated {
    pub env: crate::world::Environment,
    /// The branch index taken at each mixture level, outermost first.
    pub branch: Vec<usize>,
    /// The leaf's kind: `bernoulli`, `clustered`, `warehouse`, …
    pub kind: &'static str,
}

impl Generator {
    /// Reads a spec, naming the JSON path of the first bad field.
    ///
    /// ```
    /// use oprc::generate::Generator;
    /// let spec = r#"{"bernoulli": {"close_probability": 0.2, "width": 5, "height": 4}}"#;
    /// assert!(Generator::from_json(spec).is_ok());
    /// let bad = r#"{"bernoulli": {"close_probability": 1.5, "width": 5, "height": 4}}"#;
    /// assert_eq!(
    ///     Generator::from_json(bad).unwrap_err().to_string(),
    ///     "bernoulli.close_probability: 1.5 is not a probability (from 0 to 1)"
    /// );
    /// ```
    pub fn from_json(text: &str) -> Result<Generator, SpecError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let generator: Generator = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            SpecError {
                path: if path == "." { "spec".into() } else { path },
                message: e.inner().to_string(),
            }
        })?;
        de.end().map_err(|e| SpecError {
            path: "spec".into(),
            message: e.to_string(),
        })?;
        generator.validate("")?;
        Ok(generator)
    }

    fn validate(&self, at: &str) -> Result<(), SpecError> {
        match self {
            Generator::Bernoulli(g) => leaf::validate(g, at),
            Generator::Clustered(g) => leaf::validate(g, at),
            Generator::Warehouse(g) => leaf::validate(g, at),
            Generator::Building(g) => leaf::validate(g, at),
            Generator::Rows(g) => leaf::validate(g, at),
            Generator::Linear(g) => leaf::validate(g, at),
            Generator::Coast(g) => leaf::validate(g, at),
            Generator::Mixture(branches) => {
                let here = if at.is_empty() {
                    "mixture".to_string()
                } else {
                    format!("{at}.mixture")
                };
                let bad = |path: String, message: String| Err(SpecError { path, message });
                if branches.is_empty() {
                    return bad(here, "a mixture needs at least one branch".into());
                }
                if branches.len() > MAX_BRANCHES {
                    return bad(
                        here,
                        format!(
                            "{} branches are more than the {MAX_BRANCHES} a mixture may have",
                            branches.len()
                        ),
                    );
                }
                for (i, b) in branches.iter().enumerate() {
                    if !(b.weight.is_finite() && b.weight >= 0.0) {
                        return bad(
                            format!("{here}[{i}].weight"),
                            format!("{} is not a weight (a number from 0 up)", b.weight),
                        );
                    }
                    b.generator.validate(&format!("{here}[{i}].generator"))?;
                }
                if branches.iter().all(|b| b.weight == 0.0) {
                    return bad(here, "every weight is 0, so no branch can be picked".into());
                }
                Ok(())
            }
        }
    }

    /// Draws one valid environment.
    pub fn generate(&self, rng: &mut impl Rng) -> Result<Generated, GenerateError> {
        let mut branch = Vec::new();
        let mut path = String::new();
        let mut generator = self;
        let (env, kind) = loop {
            match generator {
                Generator::Mixture(branches) => {
                    let i = pick_weighted(rng, branches);
                    path = format!("{path}mixture[{i}].generator.");
                    branch.push(i);
                    generator = &branches[i].generator;
                }
                Generator::Bernoulli(g) => break draw(g, rng, &path)?,
                Generator::Clustered(g) => break draw(g, rng, &path)?,
                Generator::Warehouse(g) => break draw(g, rng, &path)?,
                Generator::Building(g) => break draw(g, rng, &path)?,
                Generator::Rows(g) => break draw(g, rng, &path)?,
                Generator::Linear(g) => break draw(g, rng, &path)?,
                Generator::Coast(g) => break draw(g, rng, &path)?,
            }
        };
        Ok(Generated { env, branch, kind })
    }
}

/// One leaf's environment and its kind.
fn draw<L: Leaf>(
    leaf: &L,
    rng: &mut impl Rng,
    path: &str,
) -> Result<(crate::world::Environment, &'static str), GenerateError> {
    Ok((leaf::draw(leaf, rng, path)?, L::KIND))
}

/// A branch index drawn in proportion to the weights (not all zero).
fn pick_weighted(rng: &mut impl Rng, branches: &[Branch]) -> usize {
    let total: f64 = branches.iter().map(|b| b.weight).sum();
    let mut r = unit_float(rng) * total;
    for (i, b) in branches.iter().enumerate() {
        if r < b.weight {
            return i;
        }
        r -= b.weight;
    }
    // Rounding can leave r just above the last weight: take the last branch that can be drawn.
    branches.iter().rposition(|b| b.weight > 0.0).unwrap_or(0)
}
