//! `rows`: crop rows or solar-panel rows, long thin Close stripes at an angle across a Far
//! field, unbroken or in segments (panel tables), with a Far headland along the border.

use rand_chacha::rand_core::Rng;

use crate::world::rng::unit_float;
use crate::world::{DetailReq, Position};

use super::SpecError;
use super::check::{Fields, MAX_SIDE};
use super::footprint::Mask;
use super::geometry::{Frame, jittered, unit_at};
use super::leaf::{Leaf, Outline, cells_of, hundredths, leaf_spec};

leaf_spec! {
    /// Parallel Close stripes.
    pub struct Rows (default outline Outline::Rectangle) {
        /// Direction the rows run, degrees anticlockwise from East (default 0).
        #[serde(default)]
        pub angle: f64,
        /// Each map's direction is drawn within ± this many degrees of `angle` (default 90:
        /// any direction).
        #[serde(default = "hundredths::<9000>")]
        pub angle_jitter: f64,
        /// Cells across a row (default 1).
        #[serde(default = "hundredths::<100>")]
        pub row_width: f64,
        /// Cells from one row's centre line to the next (default 4).
        #[serde(default = "hundredths::<400>")]
        pub spacing: f64,
        /// Each row's centre line is moved across by up to this many cells, at most 10 ×
        /// `spacing` (default 0).
        #[serde(default)]
        pub offset_jitter: f64,
        /// Cells along a segment of a row (a panel table); 0 for unbroken rows (default 0).
        #[serde(default)]
        pub segment_length: f64,
        /// Far cells between two segments of a row (default 2).
        #[serde(default = "hundredths::<200>")]
        pub segment_gap: f64,
        /// Chance that a segment (or a whole unbroken row) is missing (default 0).
        #[serde(default)]
        pub missing_probability: f64,
        /// Cells along the border that no row reaches (a headland, default 0).
        #[serde(default)]
        pub headland: u32,
        /// Chance that each cell's detail requirement is flipped (default 0).
        #[serde(default)]
        pub noise: f64,
    }
}

impl Leaf for Rows {
    const KIND: &'static str = "rows";
    type Plan = ();

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        let side = f64::from(MAX_SIDE);
        fields.angle(self.angle, self.angle_jitter)?;
        fields.number("row_width", self.row_width, 0.1..=side)?;
        fields.number("spacing", self.spacing, 0.5..=side)?;
        // Beyond this a row would jump over so many others that no cell knows its rows.
        fields.number(
            "offset_jitter",
            self.offset_jitter,
            0.0..=10.0 * self.spacing,
        )?;
        fields.number("segment_length", self.segment_length, 0.0..=side)?;
        fields.number("segment_gap", self.segment_gap, 0.0..=side)?;
        fields.probability("missing_probability", self.missing_probability)?;
        fields.count("headland", self.headland, 0..=MAX_SIDE)?;
        fields.probability("noise", self.noise)
    }

    fn carve<R: Rng>(&self, _: &mut R, _: &mut Mask) {}

    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, _: ()) -> Vec<(Position, DetailReq)> {
        let frame = Frame::centred(
            mask.width(),
            mask.height(),
            jittered(rng, self.angle, self.angle_jitter),
        );
        let across_phase = unit_float(rng) * self.spacing;
        let period = self.segment_length + self.segment_gap;
        let along_phase = unit_float(rng) * period;
        let (offset_salt, missing_salt) = (rng.next_u64(), rng.next_u64());
        let depths = mask.depths();
        let half = self.row_width / 2.0;
        // Row k's centre line, across: its place on the grid of rows, moved by its own draw.
        let centre = |k: i64| {
            across_phase
                + k as f64 * self.spacing
                + self.offset_jitter * (2.0 * unit_at(offset_salt, k, 0) - 1.0)
        };
        let present = |k: i64, along: f64| {
            let segment = if self.segment_length > 0.0 {
                let s = along - along_phase;
                let j = (s / period).floor();
                if s - j * period >= self.segment_length {
                    return false;
                }
                j as i64
            } else {
                0
            };
            unit_at(missing_salt, k, segment) >= self.missing_probability
        };
        cells_of(mask, |p| {
            let (along, across) = frame.coordinates(p);
            let k = ((across - across_phase) / self.spacing).round() as i64;
            // Jitter can move a neighbouring row's line over this cell.
            let reach = 1 + (self.offset_jitter / self.spacing).ceil() as i64;
            let on_row = (k - reach..=k + reach)
                .any(|k| (across - centre(k)).abs() < half && present(k, along));
            let inland = depths[mask.slot(p).expect("in the box")] > self.headland;
            if on_row && inland {
                DetailReq::Close
            } else {
                DetailReq::Far
            }
        })
    }

    fn noise(&self) -> f64 {
        self.noise
    }
}
