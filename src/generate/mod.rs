//! Environment generation from a spec (docs/generator-spec.md, thesis section 2.1.4): random
//! footprints with holes, filled by independent or clustered draws, in weighted mixtures that
//! nest. Pure: a generator and a seeded generator in, an environment out.

mod fill;
mod footprint;
mod shuffle;
pub mod stats;

use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::world::rng::{uniform_below, unit_float};
use crate::world::{Environment, Patch};

pub use footprint::{Mask, chebyshev_ring, hole, random_footprint};
pub use shuffle::shuffle;

/// Redraws a leaf generator makes before it gives up on producing a connected map.
pub const MAX_TRIES: u32 = 1000;
/// Largest width or height a spec may ask for; also the largest `border_variation` and
/// hole radius, which cannot reach farther than the box anyway.
pub const MAX_SIDE: u32 = 10_000;
/// Most holes a leaf may cut: each one scans the footprint for its centre, so an unbounded
/// count (10^9 once) is an unbounded run.
pub const MAX_HOLES: u32 = 1000;

/// A distribution of environments (the JSON of docs/generator-spec.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Generator {
    /// Each cell Close with `close_probability`, independently.
    Bernoulli(Bernoulli),
    /// Close cells in clumps: each cell leans toward its already-filled neighbours.
    Clustered(Clustered),
    /// One of several generators, picked in proportion to its weight.
    Mixture(Vec<Branch>),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bernoulli {
    pub close_probability: f64,
    pub width: u32,
    pub height: u32,
    /// How far each border point may move from the quadrilateral.
    #[serde(default)]
    pub border_variation: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holes: Option<Holes>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clustered {
    pub close_probability: f64,
    pub neighbor_effect: f64,
    pub width: u32,
    pub height: u32,
    #[serde(default)]
    pub border_variation: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holes: Option<Holes>,
}

/// The footprint part of a leaf generator.
#[derive(Clone, Copy, Debug)]
struct Shape<'a> {
    width: u32,
    height: u32,
    border_variation: u32,
    holes: Option<&'a Holes>,
}

impl Bernoulli {
    fn shape(&self) -> Shape<'_> {
        Shape {
            width: self.width,
            height: self.height,
            border_variation: self.border_variation,
            holes: self.holes.as_ref(),
        }
    }
}

impl Clustered {
    fn shape(&self) -> Shape<'_> {
        Shape {
            width: self.width,
            height: self.height,
            border_variation: self.border_variation,
            holes: self.holes.as_ref(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Holes {
    pub count: u32,
    pub max_radius: u32,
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
#[error("{path}: no connected map in {MAX_TRIES} tries; lower border_variation or enlarge the map")]
pub struct GenerateError {
    pub path: String,
}

/// One generated environment and where in the spec it came from.
#[derive(Clone, Debug)]
pub struct Generated {
    pub env: Environment,
    /// The branch index taken at each mixture level, outermost first.
    pub branch: Vec<usize>,
    /// `bernoulli` or `clustered`.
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
        let field = |name: &str| {
            if at.is_empty() {
                name.to_string()
            } else {
                format!("{at}.{name}")
            }
        };
        let bad = |path: String, message: String| Err(SpecError { path, message });
        let probability = |path: String, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                bad(path, format!("{p} is not a probability (from 0 to 1)"))
            }
        };
        match self {
            Generator::Bernoulli(b) => {
                let here = field("bernoulli");
                probability(format!("{here}.close_probability"), b.close_probability)?;
                b.shape().validate(&here)
            }
            Generator::Clustered(c) => {
                let here = field("clustered");
                probability(format!("{here}.close_probability"), c.close_probability)?;
                if !c.neighbor_effect.is_finite() {
                    return bad(
                        format!("{here}.neighbor_effect"),
                        "must be a finite number".into(),
                    );
                }
                c.shape().validate(&here)
            }
            Generator::Mixture(branches) => {
                let here = field("mixture");
                if branches.is_empty() {
                    return bad(here, "a mixture needs at least one branch".into());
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
        loop {
            match generator {
                Generator::Mixture(branches) => {
                    let i = pick_weighted(rng, branches);
                    path = format!("{path}mixture[{i}].generator.");
                    branch.push(i);
                    generator = &branches[i].generator;
                }
                Generator::Bernoulli(b) => {
                    let env = b.shape().draw(rng, &path, "bernoulli", |rng, mask| {
                        fill::bernoulli(rng, mask, b.close_probability)
                    })?;
                    return Ok(Generated {
                        env,
                        branch,
                        kind: "bernoulli",
                    });
                }
                Generator::Clustered(c) => {
                    let env = c.shape().draw(rng, &path, "clustered", |rng, mask| {
                        fill::clustered(rng, mask, c.close_probability, c.neighbor_effect)
                    })?;
                    return Ok(Generated {
                        env,
                        branch,
                        kind: "clustered",
                    });
                }
            }
        }
    }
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

impl Shape<'_> {
    fn validate(&self, at: &str) -> Result<(), SpecError> {
        for (name, side) in [("width", self.width), ("height", self.height)] {
            if side == 0 || side > MAX_SIDE {
                return Err(SpecError {
                    path: format!("{at}.{name}"),
                    message: format!("{side} is not a side length (from 1 to {MAX_SIDE})"),
                });
            }
        }
        let limits = [
            ("border_variation", self.border_variation, MAX_SIDE),
            ("holes.count", self.holes.map_or(0, |h| h.count), MAX_HOLES),
            (
                "holes.max_radius",
                self.holes.map_or(0, |h| h.max_radius),
                MAX_SIDE,
            ),
        ];
        for (name, value, max) in limits {
            if value > max {
                return Err(SpecError {
                    path: format!("{at}.{name}"),
                    message: format!("{value} is more than the maximum, {max}"),
                });
            }
        }
        Ok(())
    }

    /// Draws footprints (with holes) until one is connected, then fills it.
    fn draw<R: Rng>(
        &self,
        rng: &mut R,
        path: &str,
        kind: &str,
        fill: impl Fn(&mut R, &Mask) -> Vec<((i32, i32), crate::world::DetailReq)>,
    ) -> Result<Environment, GenerateError> {
        for _ in 0..MAX_TRIES {
            let mut mask = random_footprint(rng, self.width, self.height, self.border_variation);
            if let Some(holes) = self.holes {
                for _ in 0..holes.count {
                    let cells: Vec<_> = mask.positions().collect();
                    let centre = cells[uniform_below(rng, cells.len() as u64) as usize];
                    hole(&mut mask, centre, holes.max_radius);
                }
            }
            if !mask.is_connected() {
                continue;
            }
            let patches = fill(rng, &mask).into_iter().map(|(p, d)| (p, Patch(d)));
            if let Ok(env) = Environment::from_patches(patches) {
                return Ok(env);
            }
        }
        Err(GenerateError {
            path: format!("{path}{kind}"),
        })
    }
}
