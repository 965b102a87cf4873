//! One scenario's result, shaped like a batch result line (docs/result-line.md), and the
//! JSON Lines files that hold them, read back (for `summarize`) and written one whole line
//! at a time. A batch's own results file, locked while it writes, is `results_file`.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::world::PolicyParams;
use crate::world::Time;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultLine {
    /// The environment file as given or found.
    pub env: String,
    pub policy: String,
    /// The policy's parameters; left out when there are none.
    #[serde(default, skip_serializing_if = "PolicyParams::is_empty")]
    pub params: PolicyParams,
    pub drones: u32,
    pub seed: u64,
    pub dropout: f64,
    pub completed: bool,
    /// Coverage time when completed, else the time the scenario stopped at.
    pub time: Time,
    /// A lower bound on the coverage time (`crate::bound`); `null` when not computed.
    pub lower_bound: Option<Time>,
    pub cells: usize,
    /// Commands that started an action.
    pub decisions: u64,
    pub rejected: u64,
    pub failures: usize,
    /// Wall-clock time of the simulation, policy included, in milliseconds.
    pub wall_ms: f64,
    /// The replay written for this scenario, if any.
    pub replay: Option<String>,
    /// Why the scenario could not run or was stopped (an invalid environment, a policy that
    /// panicked or made no progress); left out when it ran normally.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// In a persistent batch, the learning curve: this scenario's coverage time / lower bound
    /// (completed scenarios only), and the mean of it over the last
    /// [`crate::batch::CURVE_WINDOW`] completed scenarios of the sequence.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving_average: Option<f64>,
}

/// A line of a results file that is not a result line.
#[derive(Debug, Error)]
pub enum ResultsError {
    #[error("cannot read results file {path}: {message}")]
    Io { path: String, message: String },
    #[error("results file {path}, line {line}: not a result line: {message}")]
    BadLine {
        path: String,
        line: usize,
        message: String,
    },
}

/// Parses JSON Lines text into result lines; empty lines are skipped. The error gives the
/// 1-based line number and serde's reason.
///
/// ```
/// use oprc::formats::result_line::parse_lines;
/// let text = r#"{"env":"a.env","policy":"random","drones":1,"seed":0,"dropout":0.0,"completed":true,"time":20,"lower_bound":20,"cells":2,"decisions":2,"rejected":0,"failures":0,"wall_ms":0.1,"replay":null}"#;
/// assert_eq!(parse_lines(text).unwrap()[0].time, 20);
/// assert_eq!(parse_lines("{}\n").unwrap_err().0, 1);
/// ```
pub fn parse_lines(text: &str) -> Result<Vec<ResultLine>, (usize, String)> {
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        lines.push(serde_json::from_str(line).map_err(|e| (i + 1, e.to_string()))?);
    }
    Ok(lines)
}

/// Reads a results file; every line must be a result line.
pub fn read(path: &Path) -> Result<Vec<ResultLine>, ResultsError> {
    let text = std::fs::read_to_string(path).map_err(|e| ResultsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_lines(&text).map_err(|(line, message)| ResultsError::BadLine {
        path: path.display().to_string(),
        line,
        message,
    })
}

/// Appends one result as one whole line and flushes it, so a reader (or an interrupted
/// batch) only ever sees complete lines.
pub fn append(out: &mut impl Write, line: &ResultLine) -> std::io::Result<()> {
    let mut text = serde_json::to_string(line).map_err(std::io::Error::other)?;
    text.push('\n');
    out.write_all(text.as_bytes())?;
    out.flush()
}
