//! Splitting a sequence of work into contiguous pieces of balanced cost
//! (the [linear partition problem](https://en.wikipedia.org/wiki/Multiway_number_partitioning),
//! with a cost to reach each piece): a binary search on the longest piece's cost, each guess
//! checked greedily.

use std::ops::Range;

/// Splits items `0..n` into at most `pieces` contiguous ranges, covering all of them, so that
/// the costliest range is cheap. A range `a..b` costs `enter(a) + span(a, b)`: what it takes
/// to reach item `a` plus to work through items `a` to `b - 1`. `span(a, b)` must not shrink
/// as `b` grows.
///
/// Returns fewer ranges than `pieces` when that is as cheap (say, more pieces than items).
/// With an `enter` that does not depend on `a` the result is optimal; with travel costs it is
/// a good split, not always the best.
///
/// ```
/// use oprc::planning::balanced_split;
/// let work = [3u64, 1, 1, 1, 3, 1];
/// let prefix: Vec<u64> = std::iter::once(0).chain(work.iter().scan(0, |s, w| { *s += w; Some(*s) })).collect();
/// let ranges = balanced_split(work.len(), 2, |_| 0, |a, b| prefix[b] - prefix[a]);
/// assert_eq!(ranges, vec![0..3, 3..6]);
/// ```
pub fn balanced_split(
    n: usize,
    pieces: usize,
    enter: impl Fn(usize) -> u64,
    span: impl Fn(usize, usize) -> u64,
) -> Vec<Range<usize>> {
    if n == 0 {
        return Vec::new();
    }
    let pieces = pieces.max(1);
    let (mut low, mut high) = (0, enter(0).saturating_add(span(0, n)));
    // Invariant: a split with longest piece `high` exists; none with `low - 1`.
    while low < high {
        let mid = low + (high - low) / 2;
        match greedy(n, mid, &enter, &span) {
            Some(ranges) if ranges.len() <= pieces => high = mid,
            _ => low = mid + 1,
        }
    }
    greedy(n, high, &enter, &span).unwrap_or_else(|| std::iter::once(0..n).collect())
}

/// Pieces as long as possible, each costing at most `limit`; `None` when some item cannot even
/// be reached within it.
fn greedy(
    n: usize,
    limit: u64,
    enter: &impl Fn(usize) -> u64,
    span: &impl Fn(usize, usize) -> u64,
) -> Option<Vec<Range<usize>>> {
    let mut ranges = Vec::new();
    let mut a = 0;
    while a < n {
        let reach = enter(a);
        if reach.saturating_add(span(a, a + 1)) > limit {
            return None;
        }
        // `span` grows with the end, so the last end within the limit is found by bisection.
        let (mut lo, mut hi) = (a + 1, n);
        while lo < hi {
            let mid = lo + (hi - lo).div_ceil(2);
            if reach.saturating_add(span(a, mid)) <= limit {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        ranges.push(a..lo);
        a = lo;
    }
    Some(ranges)
}
