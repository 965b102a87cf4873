//! Which scenarios a batch runs and in which order, without listing them: every environment
//! with every seed, numbered as a nested loop over the two; shards of that numbering; and the
//! ones `--resume` skips. A range of seeds may hold up to 2^64 - 1 seeds, so nothing here
//! grows with it: a scenario is computed from its number when it is due.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use crate::formats::result_line::ResultLine;

use super::Settings;

/// A deterministic slice of a batch: of the units (scenarios, or seeds' sequences in
/// persistent mode) numbered 0, 1, 2, … in order, shard `index` of `count` holds those
/// whose number is `index - 1` modulo `count`. `index` counts from 1, as Slurm job arrays
/// (`--array=1-N`) and GNU parallel's `{#}` do. Dealing round-robin spreads large and small
/// maps evenly over the shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// The whole batch.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether unit `k` (from 0) belongs to this shard.
    ///
    /// ```
    /// use oprc::batch::Shard;
    /// let second: Shard = "2/3".parse().unwrap();
    /// assert_eq!((0..7).filter(|&k| second.holds(k)).collect::<Vec<_>>(), [1, 4]);
    /// assert_eq!((second.len(7), second.nth(1)), (2, 4));
    /// assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err());
    /// ```
    pub fn holds(&self, k: u64) -> bool {
        k % u64::from(self.count) == u64::from(self.index - 1)
    }

    /// How many of the units `0..total` the shard holds.
    pub fn len(&self, total: u64) -> u64 {
        let first = u64::from(self.index - 1);
        if total > first {
            (total - 1 - first) / u64::from(self.count) + 1
        } else {
            0
        }
    }

    /// The number of the shard's `m`-th unit (from 0); `m` below [`Shard::len`].
    pub fn nth(&self, m: u64) -> u64 {
        u64::from(self.index - 1) + m * u64::from(self.count)
    }

    /// The inverse of [`Shard::nth`], for a unit the shard holds.
    fn position(&self, k: u64) -> Option<u64> {
        self.holds(k).then(|| k / u64::from(self.count))
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(text: &str) -> Result<Shard, String> {
        let parsed = text
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        match parsed {
            Some((index, count)) if count >= 1 && (1..=count).contains(&index) => {
                Ok(Shard { index, count })
            }
            _ => Err("expected I/N with 1 <= I <= N, e.g. 2/8 (shards count from 1)".to_string()),
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The seeds of a batch, in order: those given one by one (repeats dropped), then those of
/// the range that were not given one by one. Without either, the one seed 0.
///
/// ```
/// use oprc::batch::Seeds;
/// let seeds = Seeds::new(&[5, 2, 5], Some(0..6)).unwrap();
/// let all: Vec<u64> = (0..seeds.len()).map(|i| seeds.get(i).unwrap()).collect();
/// assert_eq!(all, [5, 2, 0, 1, 3, 4]);
/// assert_eq!(seeds.index_of(3), Some(4));
/// assert_eq!(Seeds::new(&[], Some(0..u64::MAX)).unwrap().get(u64::MAX - 1), Some(u64::MAX - 1));
/// ```
#[derive(Clone, Debug)]
pub struct Seeds {
    listed: Vec<u64>,
    range: Range<u64>,
    /// The listed seeds inside the range, sorted: the range skips them.
    skipped: Vec<u64>,
    len: u64,
}

impl Seeds {
    /// The seeds `listed` and `range` give; an error when they are more than `u64::MAX`.
    pub fn new(listed: &[u64], range: Option<Range<u64>>) -> Result<Seeds, String> {
        let mut seen = std::collections::HashSet::new();
        let mut listed: Vec<u64> = listed.iter().copied().filter(|s| seen.insert(*s)).collect();
        let range = range.unwrap_or(0..0);
        if listed.is_empty() && range.is_empty() {
            listed.push(0);
        }
        let mut skipped: Vec<u64> = listed
            .iter()
            .copied()
            .filter(|s| range.contains(s))
            .collect();
        skipped.sort_unstable();
        let len = (range.end - range.start.min(range.end))
            .checked_add(listed.len() as u64 - skipped.len() as u64)
            .ok_or_else(|| format!("more than {} seeds", u64::MAX))?;
        Ok(Seeds {
            listed,
            range,
            skipped,
            len,
        })
    }

    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `i`-th seed (from 0).
    pub fn get(&self, i: u64) -> Option<u64> {
        if i >= self.len {
            return None;
        }
        if let Some(&seed) = usize::try_from(i).ok().and_then(|i| self.listed.get(i)) {
            return Some(seed);
        }
        // The j-th seed of the range, stepping over the skipped ones at or below it.
        let mut seed = self.range.start + (i - self.listed.len() as u64);
        for &s in &self.skipped {
            if s <= seed {
                seed += 1;
            } else {
                break;
            }
        }
        Some(seed)
    }

    /// Where `seed` is in the order, if it is a seed of the batch.
    pub fn index_of(&self, seed: u64) -> Option<u64> {
        if let Some(i) = self.listed.iter().position(|&s| s == seed) {
            return Some(i as u64);
        }
        if !self.range.contains(&seed) {
            return None;
        }
        let below = self.skipped.partition_point(|&s| s < seed) as u64;
        Some(self.listed.len() as u64 + (seed - self.range.start) - below)
    }
}

/// The scenarios of a batch: every environment with every seed, numbered
/// `environment × seeds + seed index`, as in a nested loop over the environments and the
/// seeds; a shard of them; and positions in the order the shard runs them, by which
/// [`Done`] records what a results file holds.
///
/// A plain batch runs each scenario on its own, and its units are the scenarios; a
/// persistent one runs a sequence over every environment per seed, and its units are the
/// seeds. Position `m` is the shard's `m`-th scenario; in a persistent batch,
/// `m × environments + environment`, the environment of the shard's `m`-th sequence.
#[derive(Clone, Debug)]
pub struct Plan {
    envs: u64,
    seeds: Seeds,
    shard: Shard,
    persistent: bool,
}

impl Plan {
    /// The plan of `envs` environments and `seeds`; an error when the scenarios are more than
    /// `u64::MAX`.
    pub fn new(envs: usize, seeds: Seeds, shard: Shard, persistent: bool) -> Result<Plan, String> {
        let envs = envs as u64;
        envs.checked_mul(seeds.len()).ok_or_else(|| {
            format!(
                "{envs} environments × {} seeds is more than {} scenarios",
                seeds.len(),
                u64::MAX
            )
        })?;
        Ok(Plan {
            envs,
            seeds,
            shard,
            persistent,
        })
    }

    pub fn seeds(&self) -> &Seeds {
        &self.seeds
    }

    /// The units (scenarios, or sequences when persistent) the shard runs.
    pub fn units(&self) -> u64 {
        let total = if self.persistent {
            self.seeds.len()
        } else {
            self.envs * self.seeds.len()
        };
        self.shard.len(total)
    }

    /// The scenarios the shard runs (the units, times the environments when persistent).
    pub fn scenarios(&self) -> u64 {
        if self.persistent {
            self.units() * self.envs
        } else {
            self.units()
        }
    }

    /// A plain batch's `m`-th scenario: its environment's index and its seed.
    pub fn scenario(&self, m: u64) -> (usize, u64) {
        let k = self.shard.nth(m);
        let n = self.seeds.len();
        let seed = self.seeds.get(k % n).unwrap_or_default();
        ((k / n) as usize, seed)
    }

    /// A persistent batch's `m`-th sequence: its seed.
    pub fn sequence(&self, m: u64) -> u64 {
        self.seeds.get(self.shard.nth(m)).unwrap_or_default()
    }

    /// The positions of a persistent batch's `m`-th sequence.
    pub fn sequence_positions(&self, m: u64) -> Range<u64> {
        m * self.envs..(m + 1) * self.envs
    }

    /// The position of the scenario of environment `env` and `seed`, if the shard runs it.
    pub fn position(&self, env: usize, seed: u64) -> Option<u64> {
        let env = env as u64;
        let s = self.seeds.index_of(seed)?;
        if env >= self.envs {
            return None;
        }
        if self.persistent {
            Some(self.shard.position(s)? * self.envs + env)
        } else {
            self.shard.position(env * self.seeds.len() + s)
        }
    }
}

/// Tells which lines of a results file are scenarios of a batch: the same policy,
/// parameters, drones and dropout, one of its environments (by name) and one of its seeds.
pub struct Matcher<'a> {
    envs: HashMap<&'a str, usize>,
    settings: &'a Settings,
}

impl<'a> Matcher<'a> {
    /// `names` are the environments' names, in the batch's order.
    pub fn new(names: &'a [String], settings: &'a Settings) -> Matcher<'a> {
        Matcher {
            envs: names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.as_str(), i))
                .collect(),
            settings,
        }
    }

    /// The environment index and seed of `line`, when it is a scenario of the batch.
    pub fn scenario(&self, line: &ResultLine) -> Option<(usize, u64)> {
        let s = self.settings;
        let same = line.policy == s.policy.name
            && line.params == s.policy.params
            && line.drones == s.drones
            && line.dropout.to_bits() == s.dropout.to_bits();
        same.then(|| Some((*self.envs.get(line.env.as_str())?, line.seed)))
            .flatten()
    }
}

/// A set of positions kept as disjoint ranges: what a results file already holds takes a
/// few ranges however many scenarios it is, since a batch finishes its scenarios roughly in
/// order.
///
/// ```
/// use oprc::batch::Done;
/// let mut done = Done::default();
/// for p in [3, 1, 2, 7] {
///     done.insert(p);
/// }
/// assert_eq!((done.len(), done.ranges()), (4, 2));
/// assert!(done.contains(2) && !done.contains(4) && done.contains_all(1..4));
/// ```
#[derive(Clone, Debug, Default)]
pub struct Done {
    /// Start → end (exclusive), disjoint and not touching.
    ranges: BTreeMap<u64, u64>,
    len: u64,
}

impl Done {
    /// Adds position `p` (below `u64::MAX`); false when it was there already.
    pub fn insert(&mut self, p: u64) -> bool {
        let Some(next) = p.checked_add(1) else {
            return false;
        };
        if self.contains(p) {
            return false;
        }
        let before = self
            .ranges
            .range(..p)
            .next_back()
            .filter(|&(_, &end)| end == p)
            .map(|(&start, _)| start);
        let after = self.ranges.remove(&next);
        match before {
            Some(start) => {
                self.ranges.insert(start, after.unwrap_or(next));
            }
            None => {
                self.ranges.insert(p, after.unwrap_or(next));
            }
        }
        self.len += 1;
        true
    }

    pub fn contains(&self, p: u64) -> bool {
        self.ranges
            .range(..=p)
            .next_back()
            .is_some_and(|(_, &end)| p < end)
    }

    /// Whether every position of `range` is in the set.
    pub fn contains_all(&self, range: Range<u64>) -> bool {
        range.is_empty()
            || self
                .ranges
                .range(..=range.start)
                .next_back()
                .is_some_and(|(_, &end)| range.end <= end)
    }

    /// How many positions of `range` are in the set.
    pub fn count_in(&self, range: Range<u64>) -> u64 {
        if range.is_empty() {
            return 0;
        }
        let first = self
            .ranges
            .range(..=range.start)
            .next_back()
            .map(|(&s, &e)| (s, e));
        first
            .into_iter()
            .chain(
                self.ranges
                    .range(range.start + 1..range.end)
                    .map(|(&s, &e)| (s, e)),
            )
            .map(|(s, e)| e.min(range.end).saturating_sub(s.max(range.start)))
            .sum()
    }

    /// Positions in the set.
    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Ranges the set is kept as (its memory).
    pub fn ranges(&self) -> usize {
        self.ranges.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn listed(seeds: &Seeds) -> Vec<u64> {
        (0..seeds.len()).map(|i| seeds.get(i).unwrap()).collect()
    }

    #[test]
    fn seeds_are_the_listed_ones_then_the_rest_of_the_range() {
        let seeds = Seeds::new(&[9, 3, 9, 4], Some(2..7)).unwrap();
        assert_eq!(listed(&seeds), [9, 3, 4, 2, 5, 6]);
        for (i, s) in listed(&seeds).into_iter().enumerate() {
            assert_eq!(seeds.index_of(s), Some(i as u64));
        }
        assert_eq!(seeds.index_of(7), None);
        assert_eq!(listed(&Seeds::new(&[], None).unwrap()), [0]);
        assert!(Seeds::new(&[u64::MAX], Some(0..u64::MAX)).is_err());
        assert_eq!(Seeds::new(&[], Some(0..u64::MAX)).unwrap().len(), u64::MAX);
    }

    #[test]
    fn plans_number_scenarios_as_the_nested_loop_and_shards_deal_them_out() {
        let seeds = Seeds::new(&[], Some(0..3)).unwrap();
        let whole = Plan::new(2, seeds.clone(), Shard::ALL, false).unwrap();
        let all: Vec<(usize, u64)> = (0..whole.units()).map(|m| whole.scenario(m)).collect();
        assert_eq!(all, [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]);
        let shard = Shard { index: 2, count: 4 };
        let part = Plan::new(2, seeds.clone(), shard, false).unwrap();
        let dealt: Vec<(usize, u64)> = (0..part.units()).map(|m| part.scenario(m)).collect();
        assert_eq!(dealt, [(0, 1), (1, 2)]);
        assert_eq!((part.position(1, 2), part.position(0, 0)), (Some(1), None));
        let persistent = Plan::new(2, seeds, shard, true).unwrap();
        assert_eq!((persistent.units(), persistent.sequence(0)), (1, 1));
        assert_eq!(persistent.position(1, 1), Some(1));
        assert_eq!(persistent.sequence_positions(0), 0..2);
        assert!(Plan::new(2, Seeds::new(&[], Some(0..u64::MAX)).unwrap(), shard, false).is_err());
    }

    proptest! {
        #[test]
        fn done_is_the_set_of_what_was_inserted(
            inserted in proptest::collection::vec(0u64..64, 0..80),
            a in 0u64..70, b in 0u64..70,
        ) {
            let mut done = Done::default();
            let mut set = std::collections::BTreeSet::new();
            for &p in &inserted {
                prop_assert_eq!(done.insert(p), set.insert(p));
            }
            prop_assert_eq!(done.len(), set.len() as u64);
            let (lo, hi) = (a.min(b), a.max(b));
            prop_assert_eq!(done.count_in(lo..hi), set.range(lo..hi).count() as u64);
            prop_assert_eq!(done.contains_all(lo..hi), (lo..hi).all(|p| set.contains(&p)));
            for p in 0..70 {
                prop_assert_eq!(done.contains(p), set.contains(&p));
            }
            // Disjoint, not touching ranges: one per run of consecutive positions.
            let runs = set.iter().zip(set.iter().skip(1)).filter(|(x, y)| **y != **x + 1).count()
                + usize::from(!set.is_empty());
            prop_assert_eq!(done.ranges(), runs);
        }
    }
}
