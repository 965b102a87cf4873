//! `coast`: a large Close region beside a large Far one, split by a rough coastline, with
//! islands of either kind dropped on the other side.

use rand_chacha::rand_core::Rng;

use crate::world::rng::{uniform_below, unit_float};
use crate::world::{DetailReq, Position};

use super::SpecError;
use super::check::{Fields, MAX_ISLAND_RADIUS, MAX_ISLANDS};
use super::footprint::Mask;
use super::geometry::{Frame, Profile, half_diagonal, jittered};
use super::leaf::{Leaf, Outline, cells_from_flags, hundredths, int, leaf_spec};

leaf_spec! {
    /// Close land beside a Far sea (or the other way round).
    pub struct Coast (default outline Outline::Rectangle) {
        /// Share of the cells on the Close side of the coastline, before islands and noise
        /// (default 0.5).
        #[serde(default = "hundredths::<50>")]
        pub close_fraction: f64,
        /// Direction from the Far side toward the Close side, degrees anticlockwise from East
        /// (default 0).
        #[serde(default)]
        pub angle: f64,
        /// Each map's direction is drawn within ± this many degrees of `angle` (default 180:
        /// any direction).
        #[serde(default = "hundredths::<18000>")]
        pub angle_jitter: f64,
        /// How far the coastline strays from a straight line, as a share of the map's
        /// shorter side: its largest bends are this big, the finer ones smaller (default 0.15).
        #[serde(default = "hundredths::<15>")]
        pub roughness: f64,
        /// Islands: blobs of the other side's kind, each centred on a random cell (default 0,
        /// at most 1000).
        #[serde(default)]
        pub islands: u32,
        /// Largest island radius in cells (default 4, at most 100).
        #[serde(default = "int::<4>")]
        pub island_radius: u32,
        /// Chance that each cell's detail requirement is flipped (default 0).
        #[serde(default)]
        pub noise: f64,
    }
}

impl Leaf for Coast {
    const KIND: &'static str = "coast";
    type Plan = ();

    fn check(&self, fields: &Fields) -> Result<(), SpecError> {
        fields.probability("close_fraction", self.close_fraction)?;
        fields.angle(self.angle, self.angle_jitter)?;
        fields.number("roughness", self.roughness, 0.0..=1.0)?;
        fields.count("islands", self.islands, 0..=MAX_ISLANDS)?;
        fields.count("island_radius", self.island_radius, 1..=MAX_ISLAND_RADIUS)?;
        fields.probability("noise", self.noise)
    }

    fn carve<R: Rng>(&self, _: &mut R, _: &mut Mask) {}

    fn fill<R: Rng>(&self, rng: &mut R, mask: &Mask, _: ()) -> Vec<(Position, DetailReq)> {
        let (width, height) = (mask.width(), mask.height());
        let frame = Frame::centred(width, height, jittered(rng, self.angle, self.angle_jitter));
        let amplitude = self.roughness * f64::from(width.min(height));
        let coastline = Profile::draw(rng, half_diagonal(width, height), amplitude);
        // How far inland each cell is; the most inland share `close_fraction` of the cells
        // are Close, ties broken by position, so the share is exact.
        let cells: Vec<Position> = mask.positions().collect();
        let inland: Vec<f64> = cells
            .iter()
            .map(|&p| {
                let (toward_land, along_coast) = frame.coordinates(p);
                toward_land - coastline.at(along_coast)
            })
            .collect();
        let mut order: Vec<usize> = (0..cells.len()).collect();
        let sea = cells.len() - (self.close_fraction * cells.len() as f64).round() as usize;
        if sea < order.len() {
            // A total order (no two cells equal), so the split is the same whatever the
            // selection does inside.
            order.select_nth_unstable_by(sea, |&a, &b| {
                inland[a].total_cmp(&inland[b]).then(a.cmp(&b))
            });
        }
        let mut close = vec![false; mask.area()];
        for &i in &order[sea..] {
            close[mask.slot(cells[i]).expect("in the box")] = true;
        }
        self.drop_islands(rng, mask, &mut close);
        cells_from_flags(mask, &close)
    }

    fn noise(&self) -> f64 {
        self.noise
    }
}

impl Coast {
    /// Each island: a disc of random radius and two lobes beside it, all of the kind
    /// opposite to the cell it is centred on.
    fn drop_islands(&self, rng: &mut impl Rng, mask: &Mask, close: &mut [bool]) {
        let max = u64::from(self.island_radius);
        for _ in 0..self.islands {
            let k = uniform_below(rng, mask.len() as u64) as usize;
            let centre = mask.nth(k).expect("k is below the number of cells");
            let kind = !close[mask.slot(centre).expect("in the box")];
            let r = 1 + uniform_below(rng, max) as i32;
            let mut discs = vec![(centre, r)];
            for _ in 0..2 {
                let dx = ((2.0 * unit_float(rng) - 1.0) * f64::from(r)).round() as i32;
                let dy = ((2.0 * unit_float(rng) - 1.0) * f64::from(r)).round() as i32;
                discs.push(((centre.0 + dx, centre.1 + dy), (r / 2).max(1)));
            }
            for ((cx, cy), r) in discs {
                for y in cy - r..=cy + r {
                    for x in cx - r..=cx + r {
                        let inside = (x - cx).pow(2) + (y - cy).pow(2) <= r * r;
                        if let Some(i) = mask.slot((x, y)).filter(|_| inside) {
                            close[i] = kind;
                        }
                    }
                }
            }
        }
    }
}
