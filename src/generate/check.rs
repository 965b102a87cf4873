//! Spec validation: each bad field named by its JSON path, and every number held within a
//! documented range, so that no spec can ask for unbounded work (a million holes, a billion
//! bands) and hang the generator instead of being refused at once.

use std::fmt::Display;
use std::ops::RangeInclusive;

use super::SpecError;

/// Largest width or height a spec may ask for; also the bound on every length in cells.
pub const MAX_SIDE: u32 = 10_000;
/// Most holes one leaf may ask for: each one scans the footprint for its centre, so an
/// unbounded count (10^9 once) is an unbounded run.
pub const MAX_HOLES: u32 = 1000;
/// Most branches one mixture may have.
pub const MAX_BRANCHES: usize = 1_000;
/// Most bands a `linear` map may have.
pub const MAX_BANDS: u32 = 100;
/// Most islands a `coast` map may have.
pub const MAX_ISLANDS: u32 = 1_000;
/// Largest island radius (cells).
pub const MAX_ISLAND_RADIUS: u32 = 100;

/// A spec object being checked, known by its JSON path (`mixture[0].generator.rows`).
pub(super) struct Fields {
    at: String,
}

impl Fields {
    pub fn new(at: String) -> Fields {
        Fields { at }
    }
    /// The path of one of the object's fields.
    pub fn path(&self, name: &str) -> String {
        format!("{}.{name}", self.at)
    }
    /// The object nested in field `name`.
    pub fn nested(&self, name: &str) -> Fields {
        Fields::new(self.path(name))
    }
    pub fn refuse(&self, name: &str, message: String) -> Result<(), SpecError> {
        Err(SpecError {
            path: self.path(name),
            message,
        })
    }
    /// A whole number (a count or a length in cells) within `range`.
    pub fn count(
        &self,
        name: &str,
        value: u32,
        range: RangeInclusive<u32>,
    ) -> Result<(), SpecError> {
        self.within(name, value, &range)
    }
    /// A finite number within `range`.
    pub fn number(
        &self,
        name: &str,
        value: f64,
        range: RangeInclusive<f64>,
    ) -> Result<(), SpecError> {
        if !value.is_finite() {
            return self.refuse(name, "must be a finite number".into());
        }
        self.within(name, value, &range)
    }
    /// The `angle` and `angle_jitter` fields of a kind drawn at an angle, in degrees.
    pub fn angle(&self, angle: f64, jitter: f64) -> Result<(), SpecError> {
        self.number("angle", angle, -360.0..=360.0)?;
        self.number("angle_jitter", jitter, 0.0..=180.0)
    }
    pub fn probability(&self, name: &str, p: f64) -> Result<(), SpecError> {
        if (0.0..=1.0).contains(&p) {
            Ok(())
        } else {
            self.refuse(name, format!("{p} is not a probability (from 0 to 1)"))
        }
    }
    fn within<T: PartialOrd + Display>(
        &self,
        name: &str,
        value: T,
        range: &RangeInclusive<T>,
    ) -> Result<(), SpecError> {
        if range.contains(&value) {
            Ok(())
        } else {
            self.refuse(
                name,
                format!(
                    "{value} is out of range (from {} to {})",
                    range.start(),
                    range.end()
                ),
            )
        }
    }
}
