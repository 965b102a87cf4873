//! External policies (docs/external-policy.md) through `oprc run` and `oprc batch`: the example
//! Python policy's exact coverage times, and programs that break in every way we could think
//! of, each ending its scenario with the right error and nothing left running.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const DATASETS: &str = "environments/oprc_env";
const SWEEP: &str = "cmd:python3 examples/python/sweep.py";

fn oprc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(args)
        .output()
        .expect("oprc runs")
}

fn map(name: &str) -> String {
    format!("{DATASETS}/{name}")
}

/// `oprc run --json` with `args`; the result line as JSON.
fn run_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["run", "--json"];
    all.extend_from_slice(args);
    let out = oprc(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON line")
}

#[test]
fn the_python_sweep_covers_a_thesis_map_in_an_exact_time() {
    let env = map("examples/lspIdeal.env");
    let line = run_json(&[&env, "--policy", SWEEP]);
    assert_eq!(line["completed"], true);
    assert_eq!(line["time"], 1190);
    assert_eq!(line["decisions"], 113);
    let line = run_json(&[&env, "--policy", SWEEP, "--drones", "3"]);
    assert_eq!(line["time"], 452);
    assert_eq!(line["rejected"], 0);
}

#[test]
fn the_python_sweep_covers_a_nominal_map_with_failures_alike_in_both_steppings() {
    let env = map("nominal/testMixed1.env");
    let args = [
        env.as_str(),
        "--policy",
        SWEEP,
        "--drones",
        "3",
        "--dropout",
        "0.002",
        "--seed",
        "4",
    ];
    let line = run_json(&args);
    assert_eq!(line["completed"], true);
    assert_eq!(line["time"], 13260);
    assert_eq!(line["failures"], 2);
    let mut stepped = args.to_vec();
    stepped.push("--step-by-step");
    let again = run_json(&stepped);
    assert_eq!(again["time"], 13260);
    assert_eq!(again["decisions"], line["decisions"]);
}

/// A directory for the broken programs, and each program's file in it.
struct Programs {
    dir: tempfile::TempDir,
}

impl Programs {
    fn new() -> Programs {
        Programs {
            dir: tempfile::tempdir().expect("a temporary folder"),
        }
    }

    /// Writes a Python program and returns its `cmd:` policy name.
    fn python(&self, name: &str, source: &str) -> String {
        let path = self.dir.path().join(name);
        std::fs::write(&path, source).expect("write the program");
        format!("cmd:python3 '{}'", path.display())
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

/// `oprc run` on a small thesis map with a per-decision timeout of `TIMEOUT` s: it must fail
/// with one stderr line containing `expected`, within `within`. The timeout leaves room for
/// python3 to start on a loaded machine; only the program that sleeps waits it out.
fn assert_run_fails(policy: &str, expected: &str, within: Duration) {
    let clock = Instant::now();
    let env = map("examples/lspIdeal.env");
    let out = oprc(&[
        "run",
        &env,
        "--policy",
        policy,
        "--drones",
        "2",
        "--policy-timeout",
        TIMEOUT,
    ]);
    let elapsed = clock.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{policy} should fail");
    assert!(out.stdout.is_empty());
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(expected), "{policy}: {stderr}");
    assert!(
        elapsed < within,
        "{policy} took {elapsed:?} (at most {within:?})"
    );
}

const TIMEOUT: &str = "3";
const QUICK: Duration = Duration::from_secs(6);

#[test]
fn a_program_that_exits_at_once_ends_the_scenario() {
    let p = Programs::new();
    let exits = p.python("exits.py", "import sys\nsys.exit(3)\n");
    assert_run_fails(&exits, "exited (exit status: 3) before answering", QUICK);
}

/// Runs a Python program that, after `setup`, writes the pid `pid_of` evaluates to into a
/// file and sleeps past the timeout; returns that pid once the scenario has failed.
fn pid_after_timeout(setup: &str, pid_of: &str) -> String {
    let p = Programs::new();
    let pid_file = p.path("pid");
    let program = p.python(
        "sleeps.py",
        &format!(
            "import os, subprocess, time\n{setup}\nopen({:?}, 'w').write(str({pid_of}))\ntime.sleep(1000)\n",
            pid_file.display().to_string()
        ),
    );
    assert_run_fails(&program, "did not answer within 3 s", QUICK);
    let pid = std::fs::read_to_string(&pid_file).expect("the program wrote the pid");
    pid.trim().to_string()
}

#[test]
fn a_program_that_sleeps_forever_times_out_and_is_killed() {
    let pid = pid_after_timeout("", "os.getpid()");
    // Killed and reaped: no process (not even a zombie) by that id.
    assert!(
        !Path::new(&format!("/proc/{pid}")).exists(),
        "the program {pid} outlived its scenario"
    );
}

/// Whether process `pid` still runs: it exists and is not a zombie waiting to be reaped
/// (an orphan's reaper is the container's first process, which may never reap it).
fn runs(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        stat.rsplit(')')
            .next()
            .is_some_and(|s| !s.trim_start().starts_with('Z'))
    })
}

/// The worker lets go of the pipes, so that without the group kill this fails by its
/// assertion rather than by `oprc`'s output never closing.
#[test]
fn a_timed_out_program_takes_the_processes_it_started_with_it() {
    let worker = "worker = subprocess.Popen(['sleep', '1000'], stdin=subprocess.DEVNULL, \
                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)";
    let pid = pid_after_timeout(worker, "worker.pid");
    // SIGKILL to the group is delivered asynchronously: on a loaded machine the worker may
    // still be on its way out for a moment after `oprc` has reaped the program itself.
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    while runs(&pid) && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!runs(&pid), "the worker {pid} outlived its scenario");
}

#[test]
fn a_program_that_prints_garbage_ends_the_scenario() {
    let p = Programs::new();
    let garbage = p.python(
        "garbage.py",
        "import sys\nfor line in sys.stdin:\n    print('hello, simulator', flush=True)\n",
    );
    assert_run_fails(
        &garbage,
        "expected a line {\"commands\": [[1, {\"MoveCardinal\": \"East\"}], …]}, got \"hello, simulator\"",
        QUICK,
    );
}

#[test]
fn a_program_that_prints_a_huge_line_ends_the_scenario() {
    let p = Programs::new();
    let huge = p.python(
        "huge.py",
        "import sys\nsys.stdin.readline()\nsys.stdout.write('[' * (17 << 20))\nsys.stdout.flush()\nimport time\ntime.sleep(1000)\n",
    );
    assert_run_fails(
        &huge,
        "wrote a line longer than 16 MiB",
        Duration::from_secs(8),
    );
}

/// The rules (docs/rules.md) hold for programs too: a command for a drone that does not exist, has
/// failed or is busy is rejected and counted, never an error; `oprc verify` counts the
/// replay's commands the same way.
#[test]
fn commands_for_missing_failed_or_busy_drones_are_rejected_and_counted() {
    let p = Programs::new();
    // Drone 1 ascends and descends (busy most steps) while drone 2 hovers, so the program is
    // asked every step; every reply also commands drone 1 (busy, or a second command) and a
    // drone 999999; drone 2 fails at t = 5 and is commanded to the end.
    let stranger = p.python(
        "stranger.py",
        "import json, sys\nfor line in sys.stdin:\n    d = {x['id']: x for x in json.loads(line)['drones']}\n    one = [[1, {'MoveVertical': 'Ascend' if d[1]['alt'] == 'Low' else 'Descend'}]] if d[1]['busy'] == 0 else []\n    print(json.dumps({'commands': one + [[1, 'Hover'], [999999, 'Hover'], [2, 'Hover']]}), flush=True)\n",
    );
    let replay = p.path("r.json");
    let line = run_json(&[
        &map("examples/lspIdeal.env"),
        "--policy",
        &stranger,
        "--drones",
        "2",
        "--fail",
        "2@5",
        "--time-limit",
        "60",
        "--replay",
        replay.to_str().unwrap(),
    ]);
    assert_eq!(line["completed"], false, "{line}");
    assert_eq!(line["time"], 60, "{line}");
    assert_eq!(line["failures"], 1, "{line}");
    let recorded = oprc::formats::replay::read(&replay).unwrap();
    // Every reply holds at least two rejected commands (drone 1's second one, drone
    // 999999's) and, after t = 5, a third (the failed drone 2's).
    let asked = recorded.history.len() as u64;
    let after_failure = recorded.history.iter().filter(|e| e.t >= 5).count() as u64;
    assert!(after_failure > 0, "{line}");
    assert_eq!(
        line["rejected"].as_u64(),
        Some(2 * asked + after_failure),
        "{line}"
    );
    assert!(line["decisions"].as_u64() > Some(0), "{line}");
    let verified = oprc(&["verify", replay.to_str().unwrap()]);
    assert!(
        verified.status.success(),
        "{}",
        String::from_utf8_lossy(&verified.stdout)
    );
    assert_eq!(
        recorded.stats.map(|s| s.rejected),
        line["rejected"].as_u64()
    );
}

#[test]
fn a_program_that_cannot_start_is_refused_up_front() {
    let out = oprc(&[
        "run",
        &map("examples/lspIdeal.env"),
        "--policy",
        "cmd:/nonexistent/policy --fast",
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot start '/nonexistent/policy'"),
        "{stderr}"
    );
    let out = oprc(&["run", &map("examples/lspIdeal.env"), "--policy", "cmd:"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no program named"));
    let out = oprc(&[
        "run",
        &map("examples/lspIdeal.env"),
        "--policy",
        "lsp",
        "--policy-timeout",
        "1",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--policy-timeout 1 is for external"));
}

#[test]
fn a_batch_records_a_broken_program_as_failed_lines_and_goes_on() {
    let p = Programs::new();
    // Crashes at its first decision on the larger map (lspIdeal, 108 cells), sweeps the others.
    let flaky = p.python(
        "flaky.py",
        "import itertools, json, runpy, sys\nfirst = sys.stdin.readline()\nif len(json.loads(first)['info']) > 100:\n    sys.exit(1)\nsys.stdin = itertools.chain([first], sys.stdin)\nrunpy.run_path('examples/python/sweep.py', run_name='__main__')\n",
    );
    let out = oprc(&[
        "batch",
        &map("examples/lspIdeal.env"),
        &map("examples/tinySpanningTreeTester.env"),
        "--policy",
        &flaky,
        "--persistent",
        "--policy-timeout",
        "2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert_eq!(lines.len(), 2);
    let failed: Vec<&serde_json::Value> = lines.iter().filter(|l| l["error"].is_string()).collect();
    let ok: Vec<&serde_json::Value> = lines.iter().filter(|l| l["completed"] == true).collect();
    assert_eq!(failed.len(), 1, "{lines:?}");
    assert_eq!(ok.len(), 1, "{lines:?}");
    assert!(
        failed[0]["error"]
            .as_str()
            .is_some_and(|e| e.contains("exited (exit status: 1) before answering")),
        "{lines:?}"
    );
}
