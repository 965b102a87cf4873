//! The altitude a spanning-tree policy covers at (`--param altitude=low|high`).
//!
//! At Low the tree is over 2×2 blocks of cells and every cell is visited. At High a drone sees
//! a 3×3 square, so the same coverage runs over a coarser map whose cells are 3×3 squares
//! ("super-cells", one per square holding an in-bounds cell): each drone flies its share of that
//! coverage at High over the centre of each super-cell (or, where the centre is out of bounds,
//! the in-bounds cell nearest it), then descends and flies back through its super-cells in
//! reverse, visiting at Low what is still not covered there: the Close cells its High pass
//! classified, and any cell an off-centre view missed. Far cells it saw are skipped.

use crate::world::{
    Altitude, DetailReq, DronePosition, Environment, Footprint, Patch, Position, block_around,
};

/// Which altitude the coverage runs at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CoverAltitude {
    #[default]
    Low,
    High,
}

impl crate::policy::ParamValue for CoverAltitude {
    fn from_value(value: &serde_json::Value) -> Result<CoverAltitude, &'static str> {
        CoverAltitude::parse(value.as_str().ok_or("a string")?).ok_or("low or high")
    }
}

/// The `altitude` parameter's documentation, shared by the spanning-tree family.
macro_rules! altitude_doc {
    () => {
        "low: cover every cell at Low; high: cover 3x3 squares at High, then visit at Low the cells still not covered (Classified Close ones)"
    };
}
pub(crate) use altitude_doc;

crate::policy_params! {
    /// The parameters of the policies that split one spanning-tree coverage among the drones
    /// (`mstc`, `mfc`).
    pub struct SplitTreeParams {
        rebalance: bool = true;
            "a drone that runs out of cells takes the far end of the longest queue (false: the plain algorithm)",
        altitude: CoverAltitude = CoverAltitude::Low, shown "low"; altitude_doc!(),
    }
}

impl CoverAltitude {
    /// Reads the parameter value `low` or `high`.
    pub fn parse(text: &str) -> Option<CoverAltitude> {
        match text {
            "low" | "Low" => Some(CoverAltitude::Low),
            "high" | "High" => Some(CoverAltitude::High),
            _ => None,
        }
    }
}

/// Splits the coverage of a footprint among `k` drones starting at one cell: one list of cells
/// per drone, the start cell left out (it is covered at deployment).
pub(crate) type Split<'a> = dyn Fn(&Footprint, Position, usize) -> Vec<Vec<Position>> + 'a;

/// The positions each of `k` drones flies to, in order, to cover `footprint` from `start`
/// at `altitude`, with `split` sharing out the cells of the (fine or coarse) map. `whole`:
/// every drone carries the whole map (no hand-over on failure), so at High each must see the
/// start's super-cell too, not only the first.
pub(crate) fn plan_targets(
    footprint: &Footprint,
    start: Position,
    k: usize,
    altitude: CoverAltitude,
    split: &Split<'_>,
    whole: bool,
) -> Vec<Vec<DronePosition>> {
    if altitude == CoverAltitude::Low {
        return split(footprint, start, k)
            .into_iter()
            .map(|cells| cells.into_iter().map(DronePosition::low).collect())
            .collect();
    }
    let coarse = SuperCells::new(footprint);
    let coarse_start = coarse.of(start);
    let mut shares = split(coarse.footprint(), coarse_start, k);
    let with_start = if whole { shares.len() } else { 1 };
    for share in shares.iter_mut().take(with_start) {
        share.insert(0, coarse_start);
    }
    shares
        .into_iter()
        .map(|share| {
            let high = share.iter().map(|&s| DronePosition {
                ground: coarse.lookout(footprint, s),
                altitude: Altitude::High,
            });
            let back = share
                .iter()
                .rev()
                .flat_map(|&s| coarse.cells(footprint, s))
                .map(DronePosition::low);
            high.chain(back).collect()
        })
        .collect()
}

/// The 3×3 squares laid over a footprint, with the shift that needs fewest of them.
struct SuperCells {
    shift: (i32, i32),
    map: Environment,
}

impl SuperCells {
    fn new(footprint: &Footprint) -> SuperCells {
        let mut best: Option<(usize, (i32, i32), Environment)> = None;
        for sx in 0..3 {
            for sy in 0..3 {
                let of = |(x, y): Position| ((x + sx).div_euclid(3), (y + sy).div_euclid(3));
                let patches = footprint
                    .positions()
                    .iter()
                    .map(|&p| (of(p), Patch(DetailReq::Far)));
                let Ok(map) = Environment::from_patches(patches) else {
                    continue;
                };
                let count = map.footprint().len();
                if best.as_ref().is_none_or(|b| count < b.0) {
                    best = Some((count, (sx, sy), map));
                }
            }
        }
        let (_, shift, map) = best.expect("a footprint has at least one cell");
        SuperCells { shift, map }
    }

    fn footprint(&self) -> &Footprint {
        self.map.footprint()
    }

    /// The super-cell holding `p`.
    fn of(&self, (x, y): Position) -> Position {
        (
            (x + self.shift.0).div_euclid(3),
            (y + self.shift.1).div_euclid(3),
        )
    }

    /// The centre of super-cell `s`.
    fn centre(&self, (sx, sy): Position) -> Position {
        (3 * sx - self.shift.0 + 1, 3 * sy - self.shift.1 + 1)
    }

    /// The in-bounds cells of super-cell `s`, row by row.
    fn cells(&self, footprint: &Footprint, s: Position) -> Vec<Position> {
        let (cx, cy) = self.centre(s);
        block_around((cx, cy))
            .filter(|&p| footprint.contains(p))
            .collect()
    }

    /// Where to hover High to see super-cell `s`: its centre, or the in-bounds cell of it
    /// nearest the centre.
    fn lookout(&self, footprint: &Footprint, s: Position) -> Position {
        let c = self.centre(s);
        self.cells(footprint, s)
            .into_iter()
            .min_by_key(|&(x, y)| (x - c.0).abs().max((y - c.1).abs()))
            .unwrap_or(c)
    }
}
