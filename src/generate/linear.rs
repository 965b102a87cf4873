//! `linear`: roads, rivers, pipelines: Close bands crossing a Far field from border to
//! border, straight or meandering, each through a random point at its own angle.

use rand_chacha::rand_core::Rng;

use crate::world::rng::unit_float;
use crate::world::{DetailReq, Position};

use super::SpecError;
use super::check::{Fields, MAX_BANDS, MAX_SIDE};
use super::footprint::Mask;
use super::geometry::{Frame, jittered, sin_turns};
use super::leaf::{Leaf, Outline, cells_of, hundredths, int, leaf_spec};

leaf_spec! {
    /// Close bands across a Far field.
    pub struct Linear (default outline Outline::Rectangle) {
        /// How many bands (default 2, at most 100).
        #[serde(default = "int::<2>")]
        pub bands: u32,
        /// Cells across a band (default 3).
        #[serde(default = "hundredths::<300>")]
        pub band_width: f64,
        /// Each band's width is drawn within ± this fraction of `band_width` (default 0).
        #[serde(default)]
        pub width_jitter: f64,
        /// Direction of the bands, degrees anticlockwise from East (default 0).
        #[serde(default)]
        pub angle: f64,
        /// Each band's direction is drawn within ± this many degrees of `angle` (default 90:
        /// any direction).
        #[serde(default = "hundredths::<9000>")]
        pub angle_jitter: f64,
        /// How far a band's centre line swings to each side, in cells (default 0: straight).
        #[serde(default)]
        pub meander: f64,
        /// Cells along a band per full swing (default 40).
        #[serde(default = "hundredths::<4000>")]
        pub wavelength: f64,
        /// Chance that each cell's detail requirement is flipped (default 0).
        #[serde(default)]
        pub noise: f64,
    }
}

/// One band: its frame (along its direction, through a point of the box), half its width
/// and where its swing starts.
struct Band {
    frame: Frame,
    half_width: f64,
    phase: f64,
}

impl Leaf for Linear {
    const KIND: &'static str = "linear";
    type Plan = ();

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        let side = f64::from(MAX_SIDE);
        fields.count("bands", self.bands, 0..=MAX_BANDS)?;
        fields.number("band_width", self.band_width, 0.1..=side)?;
        fields.number("width_jitter", self.width_jitter, 0.0..=1.0)?;
        fields.angle(self.angle, self.angle_jitter)?;
        fields.number("meander", self.meander, 0.0..=side)?;
        fields.number("wavelength", self.wavelength, 1.0..=side)?;
        fields.probability("noise", self.noise)
    }

    fn carve<R: Rng>(&self, _: &mut R, _: &mut Mask) {}

    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, _: ()) -> Vec<(Position, DetailReq)> {
        let bands: Vec<Band> = (0..self.bands)
            .map(|_| {
                let degrees = jittered(rng, self.angle, self.angle_jitter);
                let point = (
                    unit_float(rng) * f64::from(mask.width()),
                    unit_float(rng) * f64::from(mask.height()),
                );
                let width =
                    self.band_width * (1.0 + self.width_jitter * (2.0 * unit_float(rng) - 1.0));
                Band {
                    frame: Frame::through(point, degrees),
                    half_width: width / 2.0,
                    phase: unit_float(rng),
                }
            })
            .collect();
        cells_of(mask, |p| {
            let on_band = bands.iter().any(|b| {
                let (along, across) = b.frame.coordinates(p);
                let swing = self.meander * sin_turns(along / self.wavelength + b.phase);
                (across - swing).abs() < b.half_width
            });
            if on_band {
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
