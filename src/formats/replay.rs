//! Replay files, version 1 (docs/replay.md): a scenario's inputs, every non-empty decision and
//! every failure, from which the rules re-create every frame without the policy.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use thiserror::Error;

use super::atomic::write_atomically;
use super::env_file::{self, EnvFileError};
use crate::world::{
    Annotation, Environment, Failure, HistoryPlayback, MAX_DRONES, MAX_TIME_LIMIT, MoveHistory,
    Outcome, PolicySpec, Position, Scenario, ScenarioConfig, ScenarioError, Stepping, Time,
};

pub const FORMAT: &str = "oprc-replay";
pub const VERSION: u64 = 1;

/// A replay file's contents. Unknown fields are ignored when reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    pub format: String,
    pub version: u64,
    /// The environment in `.env` text.
    pub environment: String,
    pub start: Position,
    pub drones: u32,
    pub policy: PolicySpec,
    pub seed: u64,
    pub dropout: f64,
    pub time_limit: Time,
    pub history: MoveHistory,
    pub failures: Vec<Failure>,
    pub result: ReplayResult,
    /// The failures that were asked for (`--fail`), so the run can be repeated with its
    /// policy; `failures` says which happened.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scheduled_failures: Vec<Failure>,
    /// Counts for reports; checked by `verify` when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stats: Option<ReplayStats>,
    /// The policy's annotations, for drawing only (`oprc run --annotations`): each entry is
    /// in force from its time until the next one. Empty when not recorded. In the file an
    /// entry names the items it carries over unchanged from the one before (see
    /// [`annotation_delta`]).
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        with = "annotation_delta"
    )]
    pub annotations: Vec<AnnotationEntry>,
    /// The map's name (its `.env` file's stem), for titles; absent in replays made without
    /// a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<String>,
}

/// The policy's annotations after its decision at time `t` (a replay extra, docs/replay.md).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AnnotationEntry {
    pub t: Time,
    pub items: Vec<Annotation>,
}

/// How annotations are written. Most decisions change one drone's path and nothing else, and
/// a path mostly loses cells at its front, so an item of an entry is written as one of:
/// - `i`: item `i` of the entry before, unchanged;
/// - `[i, k]`: item `i` of the entry before (a path or a territory) less its first `k` cells;
/// - the item itself.
///
/// `{"t": 14, "items": [0, [1, 1], {"kind": "Path", …}]}` is the tree of the entry before,
/// its first path one cell shorter, and a new path.
pub mod annotation_delta {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::AnnotationEntry;
    use crate::world::Annotation;
    use crate::world::{Drone, Position, Time};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Slot {
        Kept(usize),
        Tail(usize, usize),
        New(Annotation),
    }

    #[derive(Serialize, Deserialize)]
    struct Written {
        t: Time,
        items: Vec<Slot>,
    }

    /// The drone and cells of a path, and whether it is one (else a territory).
    fn cells_of(item: &Annotation) -> Option<(bool, Drone, &[Position])> {
        match item {
            Annotation::Path { drone, cells } => Some((true, *drone, cells)),
            Annotation::Territory { drone, cells } => Some((false, *drone, cells)),
            Annotation::Edges { .. } => None,
        }
    }

    /// `whole` less its first `k` cells, as the same kind of item.
    fn tail(whole: &Annotation, k: usize) -> Option<Annotation> {
        let (path, drone, cells) = cells_of(whole)?;
        let cells = cells.get(k..)?.to_vec();
        Some(if path {
            Annotation::Path { drone, cells }
        } else {
            Annotation::Territory { drone, cells }
        })
    }

    fn slot(item: &Annotation, previous: &[Annotation]) -> Slot {
        if let Some(i) = previous.iter().position(|p| p == item) {
            return Slot::Kept(i);
        }
        if let Some((kind, drone, cells)) = cells_of(item) {
            for (i, p) in previous.iter().enumerate() {
                if let Some((k, d, before)) = cells_of(p)
                    && (k, d) == (kind, drone)
                    && before.len() > cells.len()
                    && before.ends_with(cells)
                {
                    return Slot::Tail(i, before.len() - cells.len());
                }
            }
        }
        Slot::New(item.clone())
    }

    pub fn serialize<S: Serializer>(entries: &[AnnotationEntry], s: S) -> Result<S::Ok, S::Error> {
        let mut previous: &[Annotation] = &[];
        let written: Vec<Written> = entries
            .iter()
            .map(|e| {
                let items = e.items.iter().map(|item| slot(item, previous)).collect();
                previous = &e.items;
                Written { t: e.t, items }
            })
            .collect();
        written.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<AnnotationEntry>, D::Error> {
        let written = Vec::<Written>::deserialize(d)?;
        let mut entries: Vec<AnnotationEntry> = Vec::with_capacity(written.len());
        for w in written {
            let previous = entries.last().map_or(&[][..], |e| &e.items[..]);
            let missing = |i: usize| {
                serde::de::Error::custom(format!(
                    "the entry at t = {} keeps item {i}, but the entry before has {}",
                    w.t,
                    previous.len()
                ))
            };
            let items = w
                .items
                .into_iter()
                .map(|slot| match slot {
                    Slot::New(item) => Ok(item),
                    Slot::Kept(i) => previous.get(i).cloned().ok_or_else(|| missing(i)),
                    Slot::Tail(i, k) => {
                        let whole = previous.get(i).ok_or_else(|| missing(i))?;
                        tail(whole, k).ok_or_else(|| {
                            serde::de::Error::custom(format!(
                                "the entry at t = {} takes item {i} less {k} cells, but that item has fewer cells or none",
                                w.t
                            ))
                        })
                    }
                })
                .collect::<Result<_, D::Error>>()?;
            entries.push(AnnotationEntry { t: w.t, items });
        }
        Ok(entries)
    }
}

/// Collects a run's annotations as [`AnnotationEntry`] values, keeping a new entry only when
/// the annotations changed.
#[derive(Clone, Debug, Default)]
pub struct AnnotationRecorder {
    entries: Vec<AnnotationEntry>,
}

impl AnnotationRecorder {
    /// Notes the policy's annotations after its decision at `t` (times never decreasing); a
    /// second look at the same time replaces the first.
    pub fn observe(&mut self, t: Time, items: Vec<Annotation>) {
        if self.entries.last().is_some_and(|e| e.t == t) {
            self.entries.pop();
        }
        let last = self.entries.last().map_or(&[][..], |e| &e.items[..]);
        if items != last {
            self.entries.push(AnnotationEntry { t, items });
        }
    }
    /// The entries so far.
    pub fn entries(&self) -> &[AnnotationEntry] {
        &self.entries
    }
    pub fn into_entries(self) -> Vec<AnnotationEntry> {
        self.entries
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplayResult {
    pub completed: bool,
    pub time: Time,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplayStats {
    pub decisions: u64,
    pub rejected: u64,
}

#[derive(Debug, Error)]
pub enum ReplayError {
    #[error("not valid JSON: {0}")]
    Json(String),
    #[error("not an oprc replay: {0}")]
    NotAReplay(String),
    #[error("replay version {0} is newer than this oprc reads (up to {VERSION}); use a newer oprc")]
    NewerVersion(u64),
    #[error("field {path}: {message}")]
    Field { path: String, message: String },
    #[error("field environment: {0}")]
    Environment(EnvFileError),
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// A replay file that could not be read, with its path.
#[derive(Debug, Error)]
pub enum ReadError {
    #[error("cannot read replay {path}: {message}")]
    Io { path: String, message: String },
    #[error("replay {path}: {error}")]
    Replay { path: String, error: ReplayError },
}

impl Replay {
    /// Records a finished scenario.
    pub fn record(
        env: &Environment,
        config: &ScenarioConfig,
        policy: PolicySpec,
        outcome: &Outcome,
    ) -> Replay {
        Replay {
            format: FORMAT.to_string(),
            version: VERSION,
            environment: env_file::write(env),
            // The environment text is shifted to minimum 0 (docs/env-format.md), so the start
            // is too.
            start: {
                let (x, y) = config
                    .start
                    .unwrap_or_else(|| env.footprint().default_start());
                let (x0, y0) = env.grid().origin();
                (x - x0, y - y0)
            },
            drones: config.drones,
            policy,
            seed: config.seed,
            dropout: config.dropout,
            time_limit: config.time_limit,
            history: outcome.history.clone(),
            failures: outcome.failures.clone(),
            result: ReplayResult {
                completed: outcome.completed,
                time: outcome.time,
            },
            scheduled_failures: config.scheduled_failures.clone(),
            stats: Some(ReplayStats {
                decisions: outcome.decisions,
                rejected: outcome.rejected,
            }),
            annotations: Vec::new(),
            map: None,
        }
    }

    /// The configuration the recorded run used.
    pub fn config(&self) -> ScenarioConfig {
        ScenarioConfig {
            drones: self.drones,
            start: Some(self.start),
            seed: self.seed,
            dropout: self.dropout,
            scheduled_failures: self.scheduled_failures.clone(),
            time_limit: self.time_limit,
            stepping: Stepping::EventDriven,
        }
    }

    /// Reads replay JSON, refusing another format, a newer version and inconsistent fields.
    pub fn from_json(text: &str) -> Result<Replay, ReplayError> {
        // First only the header, so that another format or a newer version is named as such
        // rather than as whichever field it happens to lack.
        #[derive(Deserialize)]
        struct Header {
            format: Option<Value>,
            version: Option<Value>,
        }
        let header: Header = match serde_json::from_str(text) {
            Ok(header) => header,
            Err(e) if e.is_data() => {
                return Err(ReplayError::NotAReplay("the JSON is not an object".into()));
            }
            Err(e) => return Err(ReplayError::Json(e.to_string())),
        };
        match header.format {
            Some(Value::String(f)) if f == FORMAT => {}
            Some(other) => {
                return Err(ReplayError::NotAReplay(format!(
                    "\"format\" is {other}, not \"{FORMAT}\""
                )));
            }
            None => return Err(ReplayError::NotAReplay("it has no \"format\" field".into())),
        }
        match header.version.as_ref().and_then(Value::as_u64) {
            Some(v) if v > VERSION => return Err(ReplayError::NewerVersion(v)),
            Some(v) if v >= 1 => {}
            Some(_) => {
                return Err(ReplayError::Field {
                    path: "version".into(),
                    message: format!("must be an integer from 1 to {VERSION}"),
                });
            }
            None => {
                return Err(ReplayError::Field {
                    path: "version".into(),
                    message: format!(
                        "missing or not an integer (this oprc writes \"version\": {VERSION})"
                    ),
                });
            }
        }
        // Straight from the text: building a JSON tree first cost most of `verify`'s time.
        let mut de = serde_json::Deserializer::from_str(text);
        let replay: Replay =
            serde_path_to_error::deserialize(&mut de).map_err(|e| ReplayError::Field {
                path: e.path().to_string(),
                message: e.inner().to_string(),
            })?;
        replay.check()?;
        Ok(replay)
    }

    /// Consistency a reader can check without simulating.
    fn check(&self) -> Result<(), ReplayError> {
        let invalid = |m: String| Err(ReplayError::Invalid(m));
        let env = self.environment()?;
        if let Err(e) = env.validate(self.start) {
            return invalid(format!("fields environment and start: {e}"));
        }
        if self.drones == 0 || self.drones > MAX_DRONES {
            return invalid(format!(
                "field drones: {} is not a number of drones (from 1 to {MAX_DRONES})",
                self.drones
            ));
        }
        if self.time_limit > MAX_TIME_LIMIT {
            return invalid(format!(
                "field time_limit: {} is more than the {MAX_TIME_LIMIT} a scenario may have",
                self.time_limit
            ));
        }
        if !(0.0..=1.0).contains(&self.dropout) {
            return invalid(format!(
                "field dropout: {} is not within [0, 1]",
                self.dropout
            ));
        }
        for (i, pair) in self.history.windows(2).enumerate() {
            if pair[1].t <= pair[0].t {
                return invalid(format!(
                    "field history[{}]: time {} does not come after {}",
                    i + 1,
                    pair[1].t,
                    pair[0].t
                ));
            }
        }
        if let Some(e) = self.history.iter().position(|e| e.t >= self.time_limit) {
            return invalid(format!(
                "field history[{e}]: time {} is not before the time limit {}",
                self.history[e].t, self.time_limit
            ));
        }
        for (i, f) in self.failures.iter().enumerate() {
            if f.drone.0 == 0 || f.drone.0 > self.drones {
                return invalid(format!(
                    "field failures[{i}]: there is no drone {} (the drones are numbered 1 to {})",
                    f.drone.0, self.drones
                ));
            }
            if i > 0 && f.t < self.failures[i - 1].t {
                return invalid(format!(
                    "field failures[{i}]: time {} comes before {}",
                    f.t,
                    self.failures[i - 1].t
                ));
            }
        }
        for (i, pair) in self.annotations.windows(2).enumerate() {
            if pair[1].t <= pair[0].t {
                return invalid(format!(
                    "field annotations[{}]: time {} does not come after {}",
                    i + 1,
                    pair[1].t,
                    pair[0].t
                ));
            }
        }
        if self.result.time > self.time_limit {
            return invalid(format!(
                "field result.time: {} is after the time limit {}",
                self.result.time, self.time_limit
            ));
        }
        Ok(())
    }

    /// JSON with one history entry per line, so a replay reads well and diffs well.
    pub fn to_json(&self) -> String {
        let value = serde_json::to_value(self).expect("a replay serialises");
        let Value::Object(fields) = value else {
            unreachable!("a replay serialises to an object")
        };
        let mut out = String::from("{\n");
        let last = fields.len().saturating_sub(1);
        for (i, (key, value)) in fields.iter().enumerate() {
            let key = Value::String(key.clone());
            match value {
                Value::Array(items) if !items.is_empty() => {
                    let _ = writeln!(out, "  {key}: [");
                    for (j, item) in items.iter().enumerate() {
                        let comma = if j + 1 < items.len() { "," } else { "" };
                        let _ = writeln!(out, "    {item}{comma}");
                    }
                    out.push_str("  ]");
                }
                _ => {
                    let _ = write!(out, "  {key}: {value}");
                }
            }
            out.push_str(if i < last { ",\n" } else { "\n" });
        }
        out.push_str("}\n");
        out
    }

    /// The environment the replay ran on.
    pub fn environment(&self) -> Result<Environment, ReplayError> {
        env_file::parse(&self.environment).map_err(ReplayError::Environment)
    }

    /// Re-runs the recorded decisions and failures through the rules.
    pub fn resimulate(&self, stepping: Stepping) -> Result<Resimulation, ReplayError> {
        let env = Arc::new(self.environment()?);
        // The recorded failures replace the random draws and the schedule.
        let config = ScenarioConfig {
            dropout: 0.0,
            scheduled_failures: self.failures.clone(),
            stepping,
            ..self.config()
        };
        let playback = HistoryPlayback::new(self.history.clone());
        let (outcome, playback) = Scenario::new(env, playback, &config)?.run();
        Ok(Resimulation {
            unplayed: playback.unplayed(),
            outcome,
        })
    }

    /// Re-simulates and lists every way the recording disagrees with the rules.
    pub fn verify(&self) -> Result<Vec<String>, ReplayError> {
        let sim = self.resimulate(Stepping::EventDriven)?;
        let mut problems = Vec::new();
        let got = ReplayResult {
            completed: sim.outcome.completed,
            time: sim.outcome.time,
        };
        if got != self.result {
            problems.push(format!(
                "recorded result is {} but re-simulation gives {}",
                describe(self.result),
                describe(got)
            ));
        }
        if sim.outcome.failures != self.failures {
            problems.push(format!(
                "recorded {} failures but {} of them happen when re-simulated",
                self.failures.len(),
                sim.outcome.failures.len()
            ));
        }
        if sim.unplayed > 0 {
            problems.push(format!(
                "{} history entries fall after the scenario ended",
                sim.unplayed
            ));
        }
        if let Some(stats) = self.stats {
            let got = ReplayStats {
                decisions: sim.outcome.decisions,
                rejected: sim.outcome.rejected,
            };
            if got != stats {
                problems.push(format!(
                    "recorded {} decisions and {} rejected commands, re-simulation gives {} and {}",
                    stats.decisions, stats.rejected, got.decisions, got.rejected
                ));
            }
        }
        Ok(problems)
    }
}

fn describe(r: ReplayResult) -> String {
    if r.completed {
        format!("completed at t = {}", r.time)
    } else {
        format!("incomplete at t = {}", r.time)
    }
}

/// What re-simulating a replay gave.
#[derive(Clone, Debug)]
pub struct Resimulation {
    pub outcome: Outcome,
    /// History entries the scenario never reached.
    pub unplayed: usize,
}

/// Reads a replay file; the error names the file.
pub fn read(path: &Path) -> Result<Replay, ReadError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Replay::from_json(&text).map_err(|error| ReadError::Replay {
        path: path.display().to_string(),
        error,
    })
}

/// Writes a replay file atomically.
pub fn write(path: &Path, replay: &Replay) -> std::io::Result<()> {
    write_atomically(path, replay.to_json().as_bytes())
}
