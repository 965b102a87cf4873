//! Which scenarios a batch runs: shards of the sorted list, and the keys `--resume` skips by.

use std::collections::HashSet;
use std::fmt;
use std::str::FromStr;

use crate::formats::result_line::ResultLine;
use crate::policy::PolicySpec;

/// A deterministic slice of a batch: of the units (scenarios, or seeds' sequences in
/// persistent mode) numbered 0, 1, 2, … in sorted order, shard `index` of `count` holds those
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
    /// assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err());
    /// ```
    pub fn holds(&self, k: usize) -> bool {
        k % self.count as usize == (self.index - 1) as usize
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

/// What makes two result lines results of the same scenario: environment, policy and its
/// parameters, drones, seed and dropout.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ScenarioKey {
    env: String,
    policy: String,
    params: String,
    drones: u32,
    seed: u64,
    dropout: u64,
}

impl ScenarioKey {
    /// The key of a scenario about to run.
    pub fn new(
        env: &str,
        policy: &PolicySpec,
        drones: u32,
        seed: u64,
        dropout: f64,
    ) -> ScenarioKey {
        ScenarioKey {
            env: env.to_string(),
            policy: policy.name.clone(),
            params: serde_json::to_string(&policy.params).unwrap_or_default(),
            drones,
            seed,
            dropout: dropout.to_bits(),
        }
    }

    /// The key of a scenario that ran.
    pub fn of(line: &ResultLine) -> ScenarioKey {
        ScenarioKey {
            env: line.env.clone(),
            policy: line.policy.clone(),
            params: serde_json::to_string(&line.params).unwrap_or_default(),
            drones: line.drones,
            seed: line.seed,
            dropout: line.dropout.to_bits(),
        }
    }
}

/// The scenarios a results file already holds.
pub fn done(lines: &[ResultLine]) -> HashSet<ScenarioKey> {
    lines.iter().map(ScenarioKey::of).collect()
}
