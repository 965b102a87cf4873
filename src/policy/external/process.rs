//! An external program's process and the threads that talk to it: one writes the messages,
//! one reads the replies, one passes the program's stderr on, prefixed and capped.
//!
//! On Linux the program runs under a supervisor (`supervisor.rs`) that takes everything the
//! program starts down with it; elsewhere on Unix it runs in a process group of its own,
//! killed whole.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStderr, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread;
use std::time::{Duration, Instant};

use super::MAX_LINE;

/// Lines of a program's stderr passed on (each prefixed `policy: `); later ones are dropped
/// after one line saying so, so a chatty program cannot bury oprc's own messages.
pub const MAX_STDERR_LINES: usize = 20;

/// The longest stderr line passed on, in characters; the rest of the line is cut.
pub const MAX_STDERR_LINE: usize = 300;

/// How long the supervisor may take to end the program and all it started.
#[cfg(target_os = "linux")]
const CLEANUP_WAIT: Duration = Duration::from_secs(5);

/// What the reading thread hands over: a line, or why there is none.
enum Received {
    Line(String),
    TooLong,
    Closed,
    Failed(String),
}

/// The last line the program wrote on stderr, and whether its stderr has closed.
#[derive(Default)]
struct StderrTail {
    last: Option<String>,
    closed: bool,
}

/// A running program and the threads that talk to it.
pub(super) struct Process {
    child: Child,
    to_child: Option<Sender<String>>,
    from_child: Receiver<Received>,
    stderr: Arc<Mutex<StderrTail>>,
}

impl Process {
    pub(super) fn start(argv: &[String]) -> Result<Process, String> {
        let (program, args) = argv.split_first().ok_or("the command is empty")?;
        let mut command = Command::new(program);
        command
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // Its own process group: a Ctrl-C at the terminal reaches only oprc, which then ends
        // the program itself (the program sees its input close, as when a scenario ends).
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        #[cfg(target_os = "linux")]
        super::supervisor::supervise(&mut command);
        let mut child = spawn(command).map_err(|e| format!("cannot start '{program}': {e}"))?;
        let (Some(stdin), Some(stdout), Some(stderr)) =
            (child.stdin.take(), child.stdout.take(), child.stderr.take())
        else {
            end(&mut child);
            return Err(format!("cannot connect to '{program}'"));
        };
        let (to_child, lines_out) = mpsc::channel::<String>();
        let (lines_in, from_child) = mpsc::channel::<Received>();
        let tail = Arc::new(Mutex::new(StderrTail::default()));
        let stderr_tail = Arc::clone(&tail);
        thread::spawn(move || write_lines(stdin, lines_out));
        thread::spawn(move || read_lines(stdout, lines_in));
        thread::spawn(move || pass_on_stderr(stderr, &stderr_tail));
        Ok(Process {
            child,
            to_child: Some(to_child),
            from_child,
            stderr: tail,
        })
    }

    /// Sends one message and waits up to `timeout` for the reply line.
    pub(super) fn exchange(
        &mut self,
        message: String,
        timeout: Duration,
    ) -> Result<String, String> {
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

    /// Why the output closed: the exit status when the program has ended, with the last
    /// line it wrote on stderr (often the reason).
    fn ended(&mut self) -> String {
        // The output closes just before the process exits; give it a moment to be reaped,
        // and its stderr a moment to be read to the end.
        let deadline = Instant::now() + Duration::from_millis(200);
        let mut status = None;
        while Instant::now() < deadline {
            if status.is_none() {
                status = self.child.try_wait().ok().flatten();
            }
            let closed = self.stderr.lock().is_ok_and(|t| t.closed);
            if status.is_some() && closed {
                break;
            }
            thread::sleep(Duration::from_millis(2));
        }
        let mut why = match status {
            Some(status) => format!("the program exited ({status}) before answering"),
            None => "the program closed its output before answering".to_string(),
        };
        if let Some(last) = self.stderr.lock().ok().and_then(|t| t.last.clone()) {
            why.push_str(&format!("; its last line on stderr: {last:?}"));
        }
        why
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        // Closing the input first lets the writer thread end; ending the program reaps it
        // and everything it started, so that nothing outlives the scenario.
        self.to_child = None;
        end(&mut self.child);
    }
}

/// Ends the program and whatever it started, and reaps it.
#[cfg(target_os = "linux")]
fn end(child: &mut Child) {
    // The supervisor ends the program and every process it started, then exits itself.
    signal(child, libc::SIGTERM);
    let deadline = Instant::now() + CLEANUP_WAIT;
    while Instant::now() < deadline {
        match child.try_wait() {
            Ok(None) => thread::sleep(Duration::from_millis(1)),
            _ => return,
        }
    }
    // A supervisor that does not finish (a process stuck in the kernel): the group goes.
    kill_group(child);
    let _ = child.wait();
}

#[cfg(not(target_os = "linux"))]
fn end(child: &mut Child) {
    kill_group(child);
    let _ = child.kill();
    let _ = child.wait();
}

#[cfg(target_os = "linux")]
fn signal(child: &Child, signal: libc::c_int) {
    if let Ok(pid) = libc::pid_t::try_from(child.id()) {
        // SAFETY: kill(2) takes plain integers and touches no memory of ours. The process is
        // our unreaped child, so its id is not reused.
        unsafe {
            libc::kill(pid, signal);
        }
    }
}

/// Kills every process left in the program's process group (its id is the child's).
#[cfg(unix)]
fn kill_group(child: &Child) {
    if let Ok(group) = libc::pid_t::try_from(child.id()) {
        // SAFETY: kill(2) takes plain integers and touches no memory of ours. The group was
        // made for this child and is not reused while the unreaped child holds its id.
        unsafe {
            libc::kill(-group, libc::SIGKILL);
        }
    }
}

#[cfg(not(unix))]
fn kill_group(_child: &Child) {}

/// Starts `command` from one thread that lives as long as oprc. Linux's parent-death signal
/// (the supervisor's cue that oprc is gone) follows the thread that started a process, not
/// the process, so a program started from a short-lived thread would be ended while still
/// in use.
fn spawn(command: Command) -> std::io::Result<Child> {
    type Request = (Command, Sender<std::io::Result<Child>>);
    static SPAWNER: OnceLock<Option<Sender<Request>>> = OnceLock::new();
    let spawner = SPAWNER.get_or_init(|| {
        let (requests, incoming) = mpsc::channel::<Request>();
        let started = thread::Builder::new()
            .name("oprc-spawner".into())
            .spawn(move || {
                for (mut command, reply) in incoming {
                    let _ = reply.send(command.spawn());
                }
            });
        started.ok().map(|_| requests)
    });
    let mut command = command;
    let Some(requests) = spawner else {
        return command.spawn();
    };
    let (reply, result) = mpsc::channel();
    match requests.send((command, reply)) {
        Ok(()) => result
            .recv()
            .unwrap_or_else(|_| Err(std::io::Error::other("the spawner thread ended"))),
        Err(mpsc::SendError((mut command, _))) => command.spawn(),
    }
}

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

/// Passes the program's stderr on to oprc's, each line prefixed `policy: `, the first
/// [`MAX_STDERR_LINES`] lines only; reads on to the end either way, so that a program
/// writing a lot never blocks on a full pipe.
fn pass_on_stderr(stderr: ChildStderr, tail: &Mutex<StderrTail>) {
    let mut reader = BufReader::new(stderr);
    let mut seen = 0usize;
    while let Some(line) = read_capped_line(&mut reader, MAX_STDERR_LINE) {
        let shown = if seen < MAX_STDERR_LINES {
            Some(format!("policy: {line}\n"))
        } else if seen == MAX_STDERR_LINES {
            Some(format!(
                "policy: … (more than {MAX_STDERR_LINES} lines on stderr; the rest is not shown)\n"
            ))
        } else {
            None
        };
        if let Some(shown) = shown {
            // Nowhere to report a failing stderr: the line is lost, the program goes on.
            let _ = std::io::stderr().lock().write_all(shown.as_bytes());
        }
        seen += 1;
        if let Ok(mut tail) = tail.lock() {
            tail.last = Some(line);
        }
    }
    if let Ok(mut tail) = tail.lock() {
        tail.closed = true;
    }
}

/// The next line of `reader` without its line end, cut to `cap` characters (marked `…`) and
/// with the rest of it skipped; `None` at the end of the input.
fn read_capped_line(reader: &mut impl BufRead, cap: usize) -> Option<String> {
    // A character is at most 4 bytes.
    let limit = 4 * cap as u64;
    let mut buf = Vec::new();
    let n = reader
        .by_ref()
        .take(limit)
        .read_until(b'\n', &mut buf)
        .ok()?;
    if n == 0 {
        return None;
    }
    let mut complete = buf.last() == Some(&b'\n');
    while !complete {
        let mut rest = Vec::new();
        match reader.by_ref().take(limit).read_until(b'\n', &mut rest) {
            Ok(0) | Err(_) => break,
            Ok(_) => complete = rest.last() == Some(&b'\n'),
        }
    }
    let text = String::from_utf8_lossy(&buf);
    let text = text.trim_end_matches(['\n', '\r']);
    let mut line: String = text.chars().take(cap).collect();
    if line.len() < text.len() || buf.len() as u64 == limit && buf.last() != Some(&b'\n') {
        line.push('…');
    }
    Some(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stderr_lines_are_cut_at_the_cap_and_their_rest_skipped() {
        let long = "x".repeat(5000);
        let text = format!("first\r\n{long}\nthird");
        let mut reader = BufReader::new(text.as_bytes());
        assert_eq!(read_capped_line(&mut reader, 10).as_deref(), Some("first"));
        let cut = format!("{}…", "x".repeat(10));
        assert_eq!(read_capped_line(&mut reader, 10), Some(cut));
        assert_eq!(read_capped_line(&mut reader, 10).as_deref(), Some("third"));
        assert_eq!(read_capped_line(&mut reader, 10), None);
    }
}
