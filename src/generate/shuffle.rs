//! The Fisher–Yates shuffle (Durstenfeld's in-place form), thesis section 2.1.4.

use rand_chacha::rand_core::Rng;

use crate::world::rng::uniform_below;

/// Shuffles `items` in place so that every order is equally likely, in O(n).
///
/// ```
/// use oprc::generate::shuffle;
/// use oprc::world::rng::{seeded, Stream};
/// let mut items = [1, 2, 3, 4, 5];
/// shuffle(&mut seeded(0, Stream::Generator), &mut items);
/// let mut sorted = items;
/// sorted.sort();
/// assert_eq!(sorted, [1, 2, 3, 4, 5]);
/// ```
pub fn shuffle<T>(rng: &mut impl Rng, items: &mut [T]) {
    for i in (1..items.len()).rev() {
        let j = uniform_below(rng, i as u64 + 1) as usize;
        items.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::rng::{Stream, seeded};

    #[test]
    fn every_order_of_three_items_is_about_equally_likely() {
        let mut rng = seeded(1, Stream::Generator);
        let mut counts = std::collections::BTreeMap::new();
        let trials = 60_000;
        for _ in 0..trials {
            let mut items = [0, 1, 2];
            shuffle(&mut rng, &mut items);
            *counts.entry(items).or_insert(0u32) += 1;
        }
        assert_eq!(counts.len(), 6);
        // Chi-square with 5 degrees of freedom; 20.5 is the 0.1 % critical value.
        let expected = trials as f64 / 6.0;
        let chi2: f64 = counts
            .values()
            .map(|&c| (c as f64 - expected).powi(2) / expected)
            .sum();
        assert!(chi2 < 20.5, "chi-square {chi2} for {counts:?}");
    }

    #[test]
    fn shuffling_empty_and_single_slices_is_a_no_op() {
        let mut rng = seeded(1, Stream::Generator);
        let mut empty: [u8; 0] = [];
        shuffle(&mut rng, &mut empty);
        let mut one = [7];
        shuffle(&mut rng, &mut one);
        assert_eq!(one, [7]);
    }
}
