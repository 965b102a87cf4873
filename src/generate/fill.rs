//! Detail requirements for a footprint: independent draws (BernoulliGen) or clustered ones
//! (thesis section 2.1.4).

use rand_chacha::rand_core::Rng;

use crate::world::rng::Bernoulli;
use crate::world::{DetailReq, NEIGHBOR_OFFSETS, Position};

use super::footprint::Mask;
use super::shuffle::shuffle;

/// Each cell is Close with probability `p`, independently.
pub fn bernoulli(rng: &mut impl Rng, mask: &Mask, p: f64) -> Vec<(Position, DetailReq)> {
    let trial = Bernoulli::new(p);
    mask.positions()
        .map(|pos| (pos, detail(trial.sample(rng))))
        .collect()
}

/// Cells are filled in a Fisher–Yates-shuffled order; a cell's probability of Close starts at
/// `p` and moves by `neighbor_effect` toward the kind of every already-filled neighbour (up for
/// a Close one, down for a Far one), clamped to [0, 1].
pub fn clustered(
    rng: &mut impl Rng,
    mask: &Mask,
    p: f64,
    neighbor_effect: f64,
) -> Vec<(Position, DetailReq)> {
    let mut order: Vec<Position> = mask.positions().collect();
    shuffle(rng, &mut order);
    let mut filled: Vec<Option<DetailReq>> = vec![None; mask.area()];
    let mut out = Vec::with_capacity(order.len());
    for &(x, y) in &order {
        let mut q = p;
        for (dx, dy) in NEIGHBOR_OFFSETS {
            match mask.slot((x + dx, y + dy)).and_then(|i| filled[i]) {
                Some(DetailReq::Close) => q += neighbor_effect,
                Some(DetailReq::Far) => q -= neighbor_effect,
                None => {}
            }
        }
        let kind = detail(Bernoulli::new(q.clamp(0.0, 1.0)).sample(rng));
        if let Some(i) = mask.slot((x, y)) {
            filled[i] = Some(kind);
        }
        out.push(((x, y), kind));
    }
    out
}

fn detail(close: bool) -> DetailReq {
    if close {
        DetailReq::Close
    } else {
        DetailReq::Far
    }
}
