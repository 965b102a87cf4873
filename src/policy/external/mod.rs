//! External policies (docs/external-policy.md): a program in any language that reads one
//! JSON line per decision on its stdin and answers one JSON line of commands on its stdout.
//!
//! `--policy "cmd:PROGRAM ARGS…"` names one; PROGRAM and ARGS are split with shell-words rules
//! (quotes, backslashes), without a shell. One process runs per scenario: it starts when the
//! policy is built, a persistent batch's `cleanup` starts a new one for the next scenario,
//! and it is killed and reaped when the scenario ends (the policy is dropped) or fails. A
//! program that wants to learn across scenarios keeps its own files.
//!
//! The program is asked only at the steps where a drone waits for a command or a drone
//! failed since the previous call (the engine's contract, [`super::Policy`]); asked at any
//! other step (step-by-step stepping) the policy answers no commands without a message, so
//! both steppings exchange the same lines and give the same results.
//!
//! A program that exits, closes its output, answers no line within the timeout, writes a line
//! that is not the JSON reply or a line longer than [`MAX_LINE`] ends the scenario: the
//! policy answers no commands and [`super::Policy::error`] says why; the engine then stops
//! the scenario with that error. Commands the rules do not take (for a drone that does not
//! exist, has failed or is busy, a second command for one drone, a move out of bounds) are
//! passed on like any policy's: the engine rejects and counts them (docs/rules.md, one time step).
//!
//! Reading and writing happen on helper threads so that a program that neither reads nor
//! writes cannot block the simulator past the timeout. The program's stderr is passed on,
//! each line prefixed `policy: `, at most [`MAX_STDERR_LINES`] lines of it. On Linux the
//! program runs under a supervisor process that ends it and everything it started (even
//! after `setsid`) when the scenario ends or oprc dies by any signal; elsewhere on Unix its
//! process group is killed with it. The program runs in a process group of its own, so a
//! Ctrl-C at the terminal reaches only `oprc`, which then ends the program.

mod process;
#[cfg(target_os = "linux")]
mod supervisor;

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::world::{Altitude, DetailReq, Drone, NextActions, PatchInfo, WorldView};

use super::{PersistentPolicy, Policy, PolicyError};
use process::Process;
pub use process::{MAX_STDERR_LINE, MAX_STDERR_LINES};

/// Prefix of an external policy's name: `cmd:PROGRAM ARGS…`.
pub const PREFIX: &str = "cmd:";

/// The longest reply line read, in bytes (16 MiB): a longer one is an error, so a program
/// that writes without end cannot exhaust memory.
pub const MAX_LINE: usize = 16 << 20;

/// Default time a program has to answer one decision.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(5);

/// One drone in a decision message.
#[derive(Serialize)]
struct DroneLine {
    id: u32,
    x: i32,
    y: i32,
    alt: Altitude,
    busy: u32,
}

/// The message written at each decision.
#[derive(Serialize)]
struct Message<'a> {
    t: u64,
    info: &'a str,
    drones: Vec<DroneLine>,
}

/// The reply read at each decision.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Reply {
    commands: NextActions,
}

/// Reads one reply line of the protocol: `{"commands": [[1, {"MoveCardinal": "East"}], …]}`
/// (a line end after it is fine). The commands are as the program gave them; which of them
/// the rules take is the engine's business.
///
/// ```
/// use oprc::policy::external::parse_reply;
/// let line = r#"{"commands": [[2, "Hover"], [999999, {"MoveVertical": "Ascend"}]]}"#;
/// let commands = parse_reply(&format!("{line}\n")).unwrap();
/// assert_eq!(commands.len(), 2);
/// assert!(parse_reply("hello").unwrap_err().starts_with("expected a line"));
/// ```
pub fn parse_reply(line: &str) -> Result<NextActions, String> {
    let line = line.trim_end();
    match serde_json::from_str::<Reply>(line) {
        Ok(reply) => Ok(reply.commands),
        Err(e) => {
            let mut shown: String = line.chars().take(80).collect();
            if shown.len() < line.len() {
                shown.push('…');
            }
            Err(format!(
                "expected a line {{\"commands\": [[1, {{\"MoveCardinal\": \"East\"}}], …]}}, got {shown:?} ({e})"
            ))
        }
    }
}

/// The program and arguments of `cmd:COMMAND`, split with shell-words rules.
pub fn split_command(command: &str) -> Result<Vec<String>, String> {
    match shlex::split(command) {
        None => Err("unbalanced quotes or a trailing backslash".to_string()),
        Some(argv) if argv.is_empty() => {
            Err("no program named: give e.g. \"cmd:python3 policy.py\"".to_string())
        }
        Some(argv) => Ok(argv),
    }
}

/// A policy run by an external program (see the module documentation).
pub struct ExternalPolicy {
    argv: Vec<String>,
    timeout: Duration,
    process: Option<Process>,
    error: Option<String>,
    /// The operational drones at the previous call, to tell when one failed.
    previous_drones: usize,
    /// Scratch for the `info` text.
    info: String,
}

impl ExternalPolicy {
    /// Splits `command` with shell-words rules and starts the program.
    pub fn start(command: &str, timeout: Duration) -> Result<ExternalPolicy, PolicyError> {
        let bad = |why: String| PolicyError::External {
            command: command.to_string(),
            why,
        };
        let argv = split_command(command).map_err(bad)?;
        let process = Process::start(&argv).map_err(bad)?;
        Ok(ExternalPolicy {
            argv,
            timeout,
            process: Some(process),
            error: None,
            previous_drones: usize::MAX,
            info: String::new(),
        })
    }

    /// Records why the scenario must end, and stops the program.
    fn fail(&mut self, why: String) -> NextActions {
        self.error = Some(format!("external policy '{}': {why}", self.argv.join(" ")));
        self.process = None;
        NextActions::new()
    }

    /// The message for `view`, as one line.
    fn message(&mut self, view: &WorldView<'_>) -> String {
        let grid = view.info.footprint().grid();
        let (x0, y0) = grid.origin();
        // Rows and columns from 0, as in the .env file; only an environment built in code
        // can have negative coordinates, and its rows then start at its lowest y.
        let (xs, ys) = (x0.min(0), y0.min(0));
        self.info.clear();
        for y in ys..y0 + grid.height() {
            if y > ys {
                self.info.push('\n');
            }
            for x in xs..x0 + grid.width() {
                self.info.push(match view.info.get((x, y)) {
                    None => ' ',
                    Some(PatchInfo::Unseen) => '?',
                    Some(PatchInfo::Classified(_)) => 'h',
                    Some(PatchInfo::FullyObserved(p)) if p.detail() == DetailReq::Close => 'H',
                    Some(PatchInfo::FullyObserved(_)) => 'L',
                });
            }
        }
        let drones = view
            .ensemble
            .iter()
            .map(|&(Drone(id), status)| {
                let at = status.position();
                DroneLine {
                    id,
                    x: at.ground.0,
                    y: at.ground.1,
                    alt: at.altitude,
                    busy: status.steps_remaining(),
                }
            })
            .collect();
        let message = Message {
            t: view.time,
            info: &self.info,
            drones,
        };
        let mut line = serde_json::to_string(&message).unwrap_or_default();
        line.push('\n');
        line
    }
}

impl Policy for ExternalPolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let failed =
            view.ensemble.len() < self.previous_drones && self.previous_drones != usize::MAX;
        self.previous_drones = view.ensemble.len();
        let waiting = view.ensemble.iter().any(|(_, s)| s.is_unassigned());
        if self.error.is_some() || !(waiting || failed) {
            return NextActions::new();
        }
        let message = self.message(view);
        let Some(process) = self.process.as_mut() else {
            return self.fail("the program is not running".to_string());
        };
        let line = match process.exchange(message, self.timeout) {
            Ok(line) => line,
            Err(why) => return self.fail(why),
        };
        match parse_reply(&line) {
            Ok(commands) => commands,
            Err(why) => self.fail(why),
        }
    }

    fn error(&self) -> Option<String> {
        self.error.clone()
    }
}

impl PersistentPolicy for ExternalPolicy {
    /// One process per scenario: the next scenario gets a new one.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.process = None;
        self.error = None;
        self.previous_drones = usize::MAX;
        match Process::start(&self.argv) {
            Ok(process) => self.process = Some(process),
            Err(why) => {
                self.fail(why);
            }
        }
    }
}
