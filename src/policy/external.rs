//! External policies (SPEC section 12): a program in any language that reads one JSON line
//! per decision on its stdin and answers one JSON line of commands on its stdout.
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
//! that is not the JSON reply, a line longer than [`MAX_LINE`], or commands a drone that does
//! not exist or has failed ends the scenario: the policy answers no commands and
//! [`super::Policy::error`] says why; the engine then stops the scenario with that error.
//!
//! Reading and writing happen on two helper threads so that a program that neither reads
//! nor writes cannot block the simulator past the timeout. On Unix the program runs in a
//! process group of its own, and the whole group is killed with it: a wrapper script's
//! interpreter or a worker it forked would otherwise run on after a timeout, holding the
//! pipes open and the reader thread with them. (A Ctrl-C at the terminal then reaches only
//! `oprc`; the program sees its input close, as when a scenario ends.)

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::world::{Altitude, DetailReq, Drone, NextActions, PatchInfo, WorldView};

use super::{PersistentPolicy, Policy, PolicyError};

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

/// What the reading thread hands over: a line, or why there is none.
enum Received {
    Line(String),
    TooLong,
    Closed,
    Failed(String),
}

/// A running program and the threads that talk to it.
struct Process {
    child: Child,
    to_child: Option<Sender<String>>,
    from_child: Receiver<Received>,
}

impl Process {
    fn start(argv: &[String]) -> Result<Process, String> {
        let (program, args) = argv.split_first().ok_or("the command is empty")?;
        let mut command = Command::new(program);
        command
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        let mut child = command
            .spawn()
            .map_err(|e| format!("cannot start '{program}': {e}"))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("cannot connect to '{program}'"));
        };
        let (to_child, lines_out) = mpsc::channel::<String>();
        let (lines_in, from_child) = mpsc::channel::<Received>();
        thread::spawn(move || write_lines(stdin, lines_out));
        thread::spawn(move || read_lines(stdout, lines_in));
        Ok(Process {
            child,
            to_child: Some(to_child),
            from_child,
        })
    }

    /// Sends one message and waits up to `timeout` for the reply line.
    fn exchange(&mut self, message: String, timeout: Duration) -> Result<String, String> {
        if let Some(to_child) = &self.to_child {
            // A send fails only once the writer stopped (the program closed its input);
            // the reader then reports how the program ended.
            let _ = to_child.send(message);
        }
        match self.from_child.recv_timeout(timeout) {
            Ok(Received::Line(line)) => Ok(line),
            Ok(Received::TooLong) => Err(format!(
                "the program wrote a line longer than {} MiB",
                MAX_LINE >> 20
            )),
            Ok(Received::Failed(e)) => Err(format!("cannot read the program's output: {e}")),
            Ok(Received::Closed) | Err(RecvTimeoutError::Disconnected) => Err(self.ended()),
            Err(RecvTimeoutError::Timeout) => Err(format!(
                "the program did not answer within {} s",
                timeout.as_secs_f64()
            )),
        }
    }

    /// Why the output closed: the exit status when the program has ended.
    fn ended(&mut self) -> String {
        // The output closes just before the process exits; give it a moment to be reaped.
        for _ in 0..50 {
            if let Ok(Some(status)) = self.child.try_wait() {
                return format!("the program exited ({status}) before answering");
            }
            thread::sleep(Duration::from_millis(2));
        }
        "the program closed its output before answering".to_string()
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        // Closing the input first lets the writer thread end; killing an exited program is
        // harmless; waiting reaps it so that no zombie outlives the scenario.
        self.to_child = None;
        kill_group(&self.child);
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Kills every process left in the program's process group (its id is the program's).
#[cfg(unix)]
fn kill_group(child: &Child) {
    if let Ok(group) = libc::pid_t::try_from(child.id()) {
        // SAFETY: kill(2) takes plain integers and touches no memory of ours. The group was
        // made for this program and is not reused while the unreaped program holds its id.
        unsafe {
            libc::kill(-group, libc::SIGKILL);
        }
    }
}

#[cfg(not(unix))]
fn kill_group(_child: &Child) {}

fn write_lines(mut stdin: ChildStdin, lines: Receiver<String>) {
    for line in lines {
        if stdin.write_all(line.as_bytes()).is_err() || stdin.flush().is_err() {
            return;
        }
    }
}

fn read_lines(stdout: ChildStdout, lines: Sender<Received>) {
    // One byte more than the cap tells a line of exactly MAX_LINE bytes from a longer one.
    let mut reader = BufReader::new(stdout);
    loop {
        let mut buf = Vec::new();
        let read = (&mut reader)
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut buf);
        let received = match read {
            Err(e) => Received::Failed(e.to_string()),
            Ok(0) => Received::Closed,
            Ok(_) if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE => Received::TooLong,
            Ok(_) => match String::from_utf8(buf) {
                Ok(line) => Received::Line(line),
                Err(_) => Received::Failed("the line is not UTF-8".to_string()),
            },
        };
        let last = !matches!(received, Received::Line(_));
        if lines.send(received).is_err() || last {
            return;
        }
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
        let argv = shlex::split(command)
            .ok_or_else(|| bad("unbalanced quotes or a trailing backslash".to_string()))?;
        if argv.is_empty() {
            return Err(bad(
                "no program named: give e.g. \"cmd:python3 policy.py\"".to_string()
            ));
        }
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
        let reply: Reply = match serde_json::from_str(line.trim_end()) {
            Ok(reply) => reply,
            Err(e) => {
                let mut shown: String = line.trim_end().chars().take(80).collect();
                if shown.len() < line.trim_end().len() {
                    shown.push('…');
                }
                return self.fail(format!(
                    "expected a line {{\"commands\": [[1, {{\"MoveCardinal\": \"East\"}}], …]}}, got {shown:?} ({e})"
                ));
            }
        };
        if let Some((drone, _)) = reply
            .commands
            .iter()
            .find(|(d, _)| !view.ensemble.iter().any(|(e, _)| e == d))
        {
            return self.fail(format!(
                "it commanded drone {}, which is not among the operational drones",
                drone.0
            ));
        }
        reply.commands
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
