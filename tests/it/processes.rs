//! Processes an external policy starts (issue 17, items 1, 5 and 6): none outlives its
//! scenario or `oprc`, whichever signal ends `oprc` (TERM, INT, HUP, KILL), for `run`,
//! `batch` and `verify --rerun`, even one that called `setsid()` and ignores SIGTERM; a
//! replay never starts a program unless `--allow-cmd` says so; a program's stderr comes
//! through prefixed and capped.
//!
//! The programs are Python scripts (python3 is on every machine the suite runs on); each
//! test uses real processes and real signals.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::{assert_one_line_error, record_hsfp_replay};

const MAP: &str = "environments/thesis-fig3-1-3x3.env";
const OPRC: &str = env!("CARGO_BIN_EXE_oprc");

/// A policy that, at its first decision, starts a child that calls `setsid()`, ignores
/// SIGTERM and starts a grandchild ignoring SIGTERM too; writes the three process ids to the
/// file named by its argument (written whole, then renamed) and never answers.
const ESCAPER: &str = r#"import os, signal, sys, time
sys.stdin.readline()
r, w = os.pipe()
if os.fork() == 0:
    os.setsid()
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    grandchild = os.fork()
    if grandchild == 0:
        while True:
            time.sleep(1)
    os.write(w, ("%d %d" % (os.getpid(), grandchild)).encode())
    while True:
        time.sleep(1)
os.close(w)
pids = os.read(r, 100).decode()
with open(sys.argv[1] + ".tmp", "w") as f:
    f.write("%d %s" % (os.getpid(), pids))
os.rename(sys.argv[1] + ".tmp", sys.argv[1])
time.sleep(1000)
"#;

/// A folder with the escaping policy in it.
struct Setup {
    dir: tempfile::TempDir,
}

impl Setup {
    fn new() -> Setup {
        let dir = tempfile::tempdir().expect("a temporary folder");
        std::fs::write(dir.path().join("escaper.py"), ESCAPER).expect("the policy written");
        Setup { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// The `cmd:` policy that writes its process ids to `pids`.
    fn policy(&self) -> String {
        format!(
            "cmd:python3 '{}' '{}'",
            self.path("escaper.py").display(),
            self.path("pids").display()
        )
    }

    /// A replay of the 3×3 map whose policy is `policy` (a JSON policy spec), to re-run.
    fn replay_naming(&self, policy: serde_json::Value) -> PathBuf {
        let path = self.path("r.json");
        record_hsfp_replay(&path);
        let mut replay: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        replay["policy"] = policy;
        std::fs::write(&path, serde_json::to_vec(&replay).unwrap()).unwrap();
        path
    }

    /// A replay whose policy is the escaping program.
    fn replay(&self) -> PathBuf {
        self.replay_naming(serde_json::json!({"name": self.policy(), "params": {"timeout": 60}}))
    }

    /// The three process ids, once the program has written them.
    fn pids(&self, oprc: &mut Child) -> Vec<i32> {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Ok(text) = std::fs::read_to_string(self.path("pids")) {
                return text
                    .split_whitespace()
                    .map(|p| p.parse().unwrap())
                    .collect();
            }
            if let Ok(Some(status)) = oprc.try_wait() {
                panic!("oprc ended ({status}) before the program started its processes");
            }
            assert!(
                Instant::now() < deadline,
                "the program did not start in 30 s"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

/// Whether process `pid` still runs: it exists and is not a zombie (an orphan's reaper, the
/// container's first process, may never reap it).
fn runs(pid: i32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        stat.rsplit(')')
            .next()
            .is_some_and(|s| !s.trim_start().starts_with('Z'))
    })
}

/// Waits up to 10 s for every one of `pids` to be gone; the ones still running.
fn survivors(pids: &[i32]) -> Vec<i32> {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let alive: Vec<i32> = pids.iter().copied().filter(|&p| runs(p)).collect();
        if alive.is_empty() || Instant::now() > deadline {
            return alive;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Kills whatever survived, so a failing test leaves nothing behind either.
fn kill_all(pids: &[i32]) {
    for &pid in pids {
        // SAFETY: kill(2) on plain integers.
        unsafe {
            libc::kill(pid, libc::SIGKILL);
        }
    }
}

/// Starts `oprc ARGS`, waits for the program's processes, sends `signal` to `oprc`, and
/// checks that `oprc` ended by it and that none of the program's processes survived.
fn signal_ends_everything(command: &str, signal: i32) {
    let setup = Setup::new();
    let policy = setup.policy();
    let replay;
    let args: Vec<&str> = match command {
        "run" => vec!["run", MAP, "--policy", &policy, "--policy-timeout", "60"],
        "batch" => vec!["batch", MAP, "--policy", &policy, "--policy-timeout", "60"],
        _ => {
            replay = setup.replay();
            vec!["verify", "--rerun", "--allow-cmd", replay.to_str().unwrap()]
        }
    };
    let mut oprc = Command::new(OPRC);
    oprc.args(&args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    // A suite started under `nohup` or with `&` from a script hands its children SIGHUP or
    // SIGINT ignored, and an ignored signal ends nothing: oprc gets the default action.
    // SAFETY: signal(2) is async-signal-safe, between fork and exec.
    unsafe {
        use std::os::unix::process::CommandExt;
        oprc.pre_exec(move || {
            libc::signal(signal, libc::SIG_DFL);
            Ok(())
        });
    }
    let mut oprc = oprc.spawn().expect("oprc starts");
    let pids = setup.pids(&mut oprc);
    assert_eq!(pids.len(), 3, "{pids:?}");
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(oprc.id() as i32, signal);
    }
    let status = oprc.wait().expect("oprc is reaped");
    let alive = survivors(&pids);
    kill_all(&alive);
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(status.signal(), Some(signal), "oprc {command}: {status}");
    assert!(
        alive.is_empty(),
        "oprc {command} ended by signal {signal}; still running: {alive:?} of {pids:?}"
    );
}

macro_rules! signal_tests {
    ($($name:ident: $command:literal, $signal:ident;)*) => {$(
        #[test]
        fn $name() {
            signal_ends_everything($command, libc::$signal);
        }
    )*};
}

signal_tests! {
    run_killed_by_term_leaves_no_process: "run", SIGTERM;
    run_killed_by_int_leaves_no_process: "run", SIGINT;
    run_killed_by_hup_leaves_no_process: "run", SIGHUP;
    run_killed_by_kill_leaves_no_process: "run", SIGKILL;
    batch_killed_by_term_leaves_no_process: "batch", SIGTERM;
    batch_killed_by_int_leaves_no_process: "batch", SIGINT;
    batch_killed_by_hup_leaves_no_process: "batch", SIGHUP;
    batch_killed_by_kill_leaves_no_process: "batch", SIGKILL;
    rerun_killed_by_term_leaves_no_process: "verify", SIGTERM;
    rerun_killed_by_int_leaves_no_process: "verify", SIGINT;
    rerun_killed_by_hup_leaves_no_process: "verify", SIGHUP;
    rerun_killed_by_kill_leaves_no_process: "verify", SIGKILL;
}

/// The timeout ends the scenario, and the processes the program started go with it, even
/// the one in a session of its own that ignores SIGTERM.
#[test]
fn a_timed_out_program_takes_even_its_setsid_descendants_with_it() {
    let setup = Setup::new();
    let policy = setup.policy();
    let mut oprc = Command::new(OPRC)
        .args(["run", MAP, "--policy", &policy, "--policy-timeout", "3"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("oprc starts");
    let pids = setup.pids(&mut oprc);
    let out = oprc.wait_with_output().expect("oprc ends");
    let alive = survivors(&pids);
    kill_all(&alive);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("did not answer within 3 s"), "{stderr}");
    assert!(alive.is_empty(), "still running: {alive:?} of {pids:?}");
}

/// `verify --rerun` of a replay naming a program: refused in one line, the program never
/// started; with `--allow-cmd` it runs.
#[test]
fn a_replay_starts_no_program_unless_allowed() {
    let setup = Setup::new();
    let marker = setup.path("pwned");
    let touch = format!("cmd:touch '{}'", marker.display());
    let replay = setup.replay_naming(serde_json::json!({"name": touch, "params": {}}));

    let verify = |extra: &[&str]| {
        Command::new(OPRC)
            .arg("verify")
            .args(extra)
            .arg(&replay)
            .output()
            .expect("oprc runs")
    };
    // Verifying the history alone starts nothing, and holds.
    assert!(verify(&[]).status.success());
    assert_one_line_error(&verify(&["--rerun"]), 1, "--allow-cmd");
    assert!(!marker.exists(), "the replay's program ran");

    // Allowed, it runs; `touch` exits at once, and verify says why the rerun differs.
    let allowed = verify(&["--rerun", "--allow-cmd"]);
    let stdout = String::from_utf8_lossy(&allowed.stdout);
    assert!(marker.exists(), "--allow-cmd did not run the program");
    assert_eq!(allowed.status.code(), Some(1));
    assert!(
        stdout.contains("records a different replay")
            && stdout.contains("exited (exit status: 0) before answering"),
        "{stdout}"
    );
}

/// A program's stderr: every line prefixed `policy: `, at most 20 of them and one line that
/// says the rest is not shown, long lines cut; the error names its last line.
#[test]
fn a_programs_stderr_is_prefixed_and_capped() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("chatty.py");
    std::fs::write(
        &program,
        "import sys\nfor i in range(500):\n    print('line %d' % i, file=sys.stderr)\nprint('x' * 5000, file=sys.stderr)\nprint('Traceback: giving up', file=sys.stderr)\nsys.exit(3)\n",
    )
    .unwrap();
    let out = Command::new(OPRC)
        .args(["run", MAP, "--policy"])
        .arg(format!("cmd:python3 '{}'", program.display()))
        .output()
        .expect("oprc runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    let (policy, own): (Vec<&str>, Vec<&str>) =
        lines.iter().partition(|l| l.starts_with("policy: "));
    assert_eq!(
        policy.len(),
        oprc::policy::external::MAX_STDERR_LINES + 1,
        "{stderr}"
    );
    assert_eq!(policy[0], "policy: line 0");
    assert!(
        policy.last().unwrap().contains("the rest is not shown"),
        "{stderr}"
    );
    assert_eq!(own.len(), 1, "{stderr}");
    assert!(
        own[0].starts_with("oprc: ")
            && own[0].contains("exited (exit status: 3) before answering")
            && own[0].contains("its last line on stderr: \"Traceback: giving up\""),
        "{stderr}"
    );
    assert!(lines.iter().all(|l| l.chars().count() < 400), "{stderr}");
}

/// Nothing is left of a batch's programs after a batch of several scenarios ends normally.
#[test]
fn a_finished_batch_leaves_no_process() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("daemon.py");
    let pids = dir.path().join("pids");
    // Starts a setsid'd worker ignoring TERM, then sweeps like the example policy.
    std::fs::write(
        &program,
        format!(
            "import os, runpy, signal, sys, time\nworker = os.fork()\nif worker == 0:\n    os.setsid()\n    signal.signal(signal.SIGTERM, signal.SIG_IGN)\n    while True:\n        time.sleep(1)\nopen({:?}, 'a').write('%d\\n' % worker)\nrunpy.run_path('examples/python/sweep.py', run_name='__main__')\n",
            pids.display().to_string()
        ),
    )
    .unwrap();
    let out = Command::new(OPRC)
        .args([
            "batch",
            MAP,
            "environments/oprc_env/examples/4.env",
            "--seeds",
            "0..3",
        ])
        .arg("--policy")
        .arg(format!("cmd:python3 '{}'", program.display()))
        .output()
        .expect("oprc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 6);
    let started: Vec<i32> = std::fs::read_to_string(&pids)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    // Six scenarios (the up-front check that the program starts may add one).
    assert!(started.len() >= 6, "{started:?}");
    let alive = survivors(&started);
    kill_all(&alive);
    assert!(alive.is_empty(), "still running: {alive:?}");
}
