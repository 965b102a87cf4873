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

/// Splits items `0..n` into exactly `pieces` contiguous ranges (the last ones possibly
/// empty), covering all of them, each worked from whichever of its ends is cheaper to reach:
/// a range `a..b` costs `min(enter(a), enter(b - 1)) + span(a, b)`, `span(a, b)` the work of
/// items `a` to `b - 1` (not shrinking as `b` grows). The longest range's cost is found by a
/// binary search, each guess checked by a greedy cut that gives every range at least one item;
/// a good split, not always the best.
///
/// [`balanced_split`] is the same search for ranges entered at their first item.
///
/// ```
/// use oprc::planning::balanced_split_either_end;
/// // Five items of work 10, reached from a start beside item 4: the last range is entered
/// // from its far end.
/// let enter = |i: usize| 10 * (4 - i) as u64;
/// let span = |a: usize, b: usize| 10 * (b - a) as u64;
/// let ranges = balanced_split_either_end(5, 2, enter, span);
/// assert_eq!(ranges, vec![0..1, 1..5]);
/// assert_eq!(balanced_split_either_end(1, 3, enter, span), vec![0..1, 1..1, 1..1]);
/// ```
pub fn balanced_split_either_end(
    n: usize,
    pieces: usize,
    enter: impl Fn(usize) -> u64,
    span: impl Fn(usize, usize) -> u64,
) -> Vec<Range<usize>> {
    if n == 0 {
        return vec![0..0; pieces];
    }
    // Greedy: each range takes items while its cost stays within `limit`.
    let cut = |limit: u64| -> Vec<usize> {
        let mut ends = Vec::with_capacity(pieces);
        let mut i = 0;
        while i < n && ends.len() < pieces {
            let (first, to_first) = (i, enter(i));
            i += 1;
            while i < n && to_first.min(enter(i)) + span(first, i + 1) <= limit {
                i += 1;
            }
            ends.push(i);
        }
        ends
    };
    let far = (0..n).map(&enter).max().unwrap_or(0);
    let (mut lo, mut hi) = (0, span(0, n).saturating_add(far).saturating_add(1));
    while lo < hi {
        let mid = (lo + hi) / 2;
        if cut(mid).last().copied().unwrap_or(0) == n {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let mut ends = cut(lo);
    while ends.len() < pieces {
        ends.push(n);
    }
    let mut begin = 0;
    ends.into_iter()
        .map(|end| {
            let range = begin..end;
            begin = end;
            range
        })
        .collect()
}
