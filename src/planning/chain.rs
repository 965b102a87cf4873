//! Chaining reversible runs into one walk: a run is a sequence of stops walked in order or
//! reversed (a lane's segment of rows, a run of neighbouring rows), and the walk's cost is the
//! jumps between one run's last stop and the next one's first, from a start. The runs are
//! chained nearest end first, then shortened by 2-opt (reversing a stretch of runs) and
//! Or-opt (moving one run elsewhere, either way round), in the style of the `pathfinding`
//! crate: generic over the stops, with closures for where a stop is and for distances.

/// The runs chained greedily from `from`: each next run is the one whose nearer end is
/// nearest the last stop (ties to the earlier run, then to its head), walked from that end.
///
/// ```
/// use oprc::planning::chain_nearest_end;
/// let runs = vec![vec![10, 11], vec![3, 2], vec![5]];
/// let d = |a: i32, b: i32| a.abs_diff(b) as u64;
/// let chain = chain_nearest_end(runs, 0, |&s| s, d);
/// assert_eq!(chain, vec![vec![2, 3], vec![5], vec![10, 11]]);
/// ```
pub fn chain_nearest_end<T, P: Copy>(
    runs: Vec<Vec<T>>,
    from: P,
    at: impl Fn(&T) -> P,
    d: impl Fn(P, P) -> u64,
) -> Vec<Vec<T>> {
    let mut chained = Vec::with_capacity(runs.len());
    let mut here = from;
    let mut left: Vec<Option<Vec<T>>> = runs
        .into_iter()
        .map(|run| (!run.is_empty()).then_some(run))
        .collect();
    while let Some((k, reverse)) = left
        .iter()
        .enumerate()
        .filter_map(|(k, run)| run.as_ref().map(|run| (k, run)))
        .flat_map(|(k, run)| {
            let (head, tail) = (at(&run[0]), at(&run[run.len() - 1]));
            [(d(here, head), k, false), (d(here, tail), k, true)]
        })
        .min()
        .map(|(_, k, reverse)| (k, reverse))
    {
        let Some(mut run) = left[k].take() else {
            break;
        };
        if reverse {
            run.reverse();
        }
        here = at(&run[run.len() - 1]);
        chained.push(run);
    }
    chained
}

/// The jumps of walking `runs` in order from `from`.
///
/// ```
/// use oprc::planning::chain_jumps;
/// let d = |a: i32, b: i32| a.abs_diff(b) as u64;
/// assert_eq!(chain_jumps(&[vec![2, 3], vec![5]], 0, |&s| s, d), 2 + 2);
/// ```
pub fn chain_jumps<T, P: Copy>(
    runs: &[Vec<T>],
    from: P,
    at: impl Fn(&T) -> P,
    d: impl Fn(P, P) -> u64,
) -> u64 {
    let mut here = from;
    let mut sum = 0;
    for run in runs.iter().filter(|r| !r.is_empty()) {
        sum += d(here, at(&run[0]));
        here = at(&run[run.len() - 1]);
    }
    sum
}

/// 2-opt over a chain of runs walked from `from`: a stretch of runs is reversed (each run
/// walked the other way) wherever that shortens the two jumps at its ends, pass after pass
/// until none does (at most one pass per run). `low` is a lower bound of `d` (it may be `d`
/// itself): a reversal it already prices no shorter is not priced by `d`, so a cheap bound
/// spares costly distances without changing the result. Every run must be non-empty.
///
/// ```
/// use oprc::planning::two_opt_runs;
/// let d = |a: i32, b: i32| a.abs_diff(b) as u64;
/// let mut chain = vec![vec![1], vec![9, 8], vec![4, 5]];
/// two_opt_runs(&mut chain, 0, |&s| s, d, d);
/// assert_eq!(chain, vec![vec![1], vec![4, 5], vec![8, 9]]);
/// ```
pub fn two_opt_runs<T, P: Copy>(
    chain: &mut [Vec<T>],
    from: P,
    at: impl Fn(&T) -> P,
    d: impl Fn(P, P) -> u64,
    low: impl Fn(P, P) -> u64,
) {
    let head = |s: &Vec<T>| at(&s[0]);
    let tail = |s: &Vec<T>| at(&s[s.len() - 1]);
    let n = chain.len();
    for _ in 0..n {
        let mut improved = false;
        for i in 0..n {
            let before = if i == 0 { from } else { tail(&chain[i - 1]) };
            for j in i..n {
                let next = chain.get(j + 1).map(head);
                let old = d(before, head(&chain[i])) + next.map_or(0, |h| d(tail(&chain[j]), h));
                let bound =
                    low(before, tail(&chain[j])) + next.map_or(0, |h| low(head(&chain[i]), h));
                if bound >= old {
                    continue;
                }
                let new = d(before, tail(&chain[j])) + next.map_or(0, |h| d(head(&chain[i]), h));
                if new < old {
                    chain[i..=j].reverse();
                    for run in &mut chain[i..=j] {
                        run.reverse();
                    }
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
}

/// Or-opt between runs: each run in turn is moved, either way round, to the gap between two
/// runs (or the end) where it adds the least, when that saves more than it costs; at most
/// `passes` passes, each that moves nothing ending it. Every run must be non-empty.
///
/// ```
/// use oprc::planning::or_opt_runs;
/// let d = |a: i32, b: i32| a.abs_diff(b) as u64;
/// let mut runs = vec![vec![1, 2], vec![9], vec![3, 4]];
/// or_opt_runs(&mut runs, 0, |&s| s, d, 8);
/// assert_eq!(runs, vec![vec![1, 2], vec![3, 4], vec![9]]);
/// ```
pub fn or_opt_runs<T, P: Copy>(
    runs: &mut Vec<Vec<T>>,
    from: P,
    at: impl Fn(&T) -> P,
    d: impl Fn(P, P) -> u64,
    passes: usize,
) {
    let ends = |run: &[T]| (at(&run[0]), at(&run[run.len() - 1]));
    // The jump from `a` (a run's tail or the start) to `b` (a run's head), none past the end.
    // Signed: taking a run out can lengthen the walk (its ends may bridge a gap).
    let jump = |a: P, b: Option<P>| b.map_or(0, |b| d(a, b) as i64);
    for _ in 0..passes {
        let mut better = false;
        let mut i = 0;
        while i < runs.len() {
            let tail_before = |runs: &[Vec<T>], k: usize| {
                if k == 0 { from } else { ends(&runs[k - 1]).1 }
            };
            let head_at = |runs: &[Vec<T>], k: usize| runs.get(k).map(|r| ends(r).0);
            let (head, tail) = ends(&runs[i]);
            let (p, q) = (tail_before(runs, i), head_at(runs, i + 1));
            let saving = jump(p, Some(head)) + jump(tail, q) - jump(p, q);
            let run = runs.remove(i);
            // The cheapest place and way round, in the walk without the run.
            let mut pick: Option<(i64, usize, bool)> = None;
            for j in 0..=runs.len() {
                let (a, b) = (tail_before(runs, j), head_at(runs, j));
                for (flip, (h, t)) in [(false, (head, tail)), (true, (tail, head))] {
                    let cost = jump(a, Some(h)) + jump(t, b) - jump(a, b);
                    if pick.is_none_or(|(c, _, _)| cost < c) {
                        pick = Some((cost, j, flip));
                    }
                }
            }
            match pick {
                Some((cost, j, flip)) if cost < saving => {
                    let mut run = run;
                    if flip {
                        run.reverse();
                    }
                    runs.insert(j, run);
                    better = true;
                }
                _ => runs.insert(i, run),
            }
            i += 1;
        }
        if !better {
            break;
        }
    }
}

/// Or-opt into runs: each run in turn is moved, either way round, between two consecutive
/// stops of another run (splitting that one there) where it adds the least, when that beats
/// where it is; after a move the runs from the earlier of the two places are looked at
/// again (every move shortens the walk, so this ends). A ragged border leaves short nubs
/// beside a lane that a detour from the lane reaches more cheaply than a jump there and
/// back. `low` is a lower bound of `d` used to skip places that cannot win. Every run must
/// be non-empty.
///
/// ```
/// use oprc::planning::or_opt_into_runs;
/// let d = |a: i32, b: i32| a.abs_diff(b) as u64;
/// let mut runs = vec![vec![1, 2, 4, 5], vec![9], vec![3]];
/// or_opt_into_runs(&mut runs, 0, |&s| s, d, d);
/// assert_eq!(runs, vec![vec![1, 2], vec![3], vec![4, 5], vec![9]]);
/// ```
pub fn or_opt_into_runs<T, P: Copy>(
    chain: &mut Vec<Vec<T>>,
    from: P,
    at: impl Fn(&T) -> P,
    d: impl Fn(P, P) -> u64,
    low: impl Fn(P, P) -> u64,
) {
    let head = |s: &[T]| at(&s[0]);
    let tail = |s: &[T]| at(&s[s.len() - 1]);
    // Signed: leaving a run out can lengthen the chain (its ends need not lie on the way).
    let d = |a: P, b: P| d(a, b) as i64;
    let mut k = 0;
    while k < chain.len() {
        let before = if k == 0 { from } else { tail(&chain[k - 1]) };
        let after = chain.get(k + 1).map(|s| head(s));
        let (h, t) = (head(&chain[k]), tail(&chain[k]));
        let gain = d(before, h) + after.map_or(0, |a| d(t, a)) - after.map_or(0, |a| d(before, a));
        // The cheapest place elsewhere: (extra cost, run, cut, reversed).
        let mut best: Option<(i64, usize, usize, bool)> = None;
        for (j, run) in chain.iter().enumerate() {
            if j == k {
                continue;
            }
            for cut in 1..run.len() {
                let (a, b) = (at(&run[cut - 1]), at(&run[cut]));
                let ab = d(a, b);
                for reversed in [false, true] {
                    let (first, last) = if reversed { (t, h) } else { (h, t) };
                    let bound = low(a, first) as i64 + low(last, b) as i64 - ab;
                    if bound >= best.map_or(gain, |(e, ..)| e.min(gain)) {
                        continue;
                    }
                    let extra = d(a, first) + d(last, b) - ab;
                    if best.is_none_or(|(e, ..)| extra < e) {
                        best = Some((extra, j, cut, reversed));
                    }
                }
            }
        }
        match best {
            Some((extra, j, cut, reversed)) if extra < gain => {
                let mut nub = chain.remove(k);
                if reversed {
                    nub.reverse();
                }
                let j = if j > k { j - 1 } else { j };
                let rest = chain[j].split_off(cut);
                chain.insert(j + 1, nub);
                chain.insert(j + 2, rest);
                k = k.min(j);
            }
            _ => k += 1,
        }
    }
}
