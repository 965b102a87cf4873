//! Exit codes (issue 17, item 8): 2 for every bad flag value, with a message that names the
//! value, whether clap refuses it or the command finds it wrong after parsing; 1 for bad
//! files and failed checks; 0 only when the output was written.

use std::process::{Command, Stdio};

use crate::cases::{Case, ERROR, FOUR, HSFP, USAGE, args, check_all};

/// The bytes of a replay of High Sweep First on the 3×3 map (34 steps).
fn hsfp_replay() -> Vec<u8> {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("r.json");
    crate::common::record_hsfp_replay(&path);
    std::fs::read(&path).expect("the replay was written")
}

#[test]
fn every_bad_flag_value_exits_2_and_names_the_value() {
    let on_four = |name, command: &[&str], fragments: &[&str]| {
        Case::new(name, args(command), USAGE, fragments).file("4.env", FOUR)
    };
    fn run<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        [&["run", "4.env"], extra].concat()
    }
    fn batch<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        [&["batch", "4.env", "--policy", "lsp"], extra].concat()
    }
    let cmd = ["--policy", "cmd:python3 p.py"];
    let mut cases = vec![];
    for value in ["0", "-1", "NaN", "inf"] {
        let name = Box::leak(format!("run --policy-timeout {value}").into_boxed_str());
        let flags = [&cmd[..], &["--policy-timeout", value]].concat();
        cases.push(on_four(
            name,
            &run(&flags),
            &[&format!("'{value}'"), "seconds"],
        ));
    }
    cases.extend([
        on_four(
            "batch --policy-timeout NaN",
            &["batch", "4.env", cmd[0], cmd[1], "--policy-timeout", "NaN"],
            &["'NaN'"],
        ),
        on_four(
            "unknown --policy",
            &run(&["--policy", "teleport"]),
            &["'teleport'", "known policies"],
        ),
        on_four(
            "batch: unknown --policy",
            &["batch", "4.env", "--policy", "teleport"],
            &["'teleport'"],
        ),
        on_four(
            "unknown parameter",
            &run(&["--policy", "online", "--param", "nosuch=1"]),
            &["'nosuch'"],
        ),
        on_four(
            "ill-typed parameter",
            &run(&["--policy", "online", "--param", "close_percent=abc"]),
            &["close_percent", "\"abc\""],
        ),
        on_four(
            "batch: ill-typed parameter",
            &batch(&["--param", "steal=abc"]),
            &["steal", "abc"],
        ),
        on_four(
            "unknown script action",
            &run(&["--script", "1:Fly"]),
            &["'Fly'"],
        ),
        on_four(
            "failure of a drone past --drones",
            &run(&["--fail", "9@5", "--drones", "2"]),
            &["--fail 9@5", "drone 9"],
        ),
        on_four(
            "play: failure of a drone past --drones",
            &["play", "4.env", "--fail", "9@5", "--drones", "2"],
            &["--fail 9@5"],
        ),
        on_four(
            "a script without end",
            &run(&["--script", "1:E*18446744073709551615"]),
            &["E*18446744073709551615", "more than 10000000 actions"],
        ),
        on_four(
            "a negative start off the map",
            &run(&["--start", "-5,-5"]),
            &["--start -5,-5"],
        ),
        on_four(
            "bound: start off the map",
            &["bound", "4.env", "--start", "5,5"],
            &["--start 5,5"],
        ),
        on_four(
            "more worker threads than there can be",
            &batch(&["--jobs", "4294967295"]),
            &["'4294967295'"],
        ),
        on_four(
            "start off the map",
            &run(&["--start", "7,7"]),
            &["--start 7,7", "(7, 7)"],
        ),
        on_four(
            "--policy-timeout for a built-in policy",
            &run(&["--policy", "lsp", "--policy-timeout", "2"]),
            &["--policy-timeout 2", "'lsp'"],
        ),
        on_four(
            "an unbalanced cmd: line",
            &run(&["--policy", "cmd:python3 'p.py"]),
            &["cmd:python3 'p.py", "unbalanced quotes"],
        ),
        on_four(
            "batch --time-limit 0",
            &batch(&["--time-limit", "0"]),
            &["--time-limit", "'0'"],
        ),
        on_four(
            "a seed range past u64",
            &batch(&["--seeds", "0..18446744073709551616"]),
            &["'0..18446744073709551616'"],
        ),
        on_four(
            "an empty seed range",
            &batch(&["--seeds", "5..5"]),
            &["'5..5'"],
        ),
        on_four(
            "more scenarios than a u64 counts",
            &[
                "batch",
                "4.env",
                "four.env",
                "--policy",
                "lsp",
                "--seeds",
                "0..18446744073709551615",
            ],
            &["2 environments", "18446744073709551615 seeds"],
        )
        .file("four.env", FOUR),
        on_four(
            "a learned state of several seeds",
            &batch(&[
                "--persistent",
                "--save-policy-state",
                "s.json",
                "--seeds",
                "0..3",
            ]),
            &["--save-policy-state", "3"],
        ),
        on_four(
            "a learned state of a policy that learns nothing",
            &run(&["--policy", "lsp", "--save-policy-state", "s.json"]),
            &["--save-policy-state s.json", "'lsp'"],
        ),
        Case::new(
            "--allow-cmd without --rerun",
            args(&["verify", "r.json", "--allow-cmd"]),
            USAGE,
            &["--rerun"],
        ),
    ]);
    let replay = hsfp_replay();
    let export = |name, extra: &[&str], fragments: &[&str]| {
        let command = [&["export", "r.json", "--out", "frames"], extra].concat();
        Case::new(name, args(&command), USAGE, fragments).file("r.json", replay.clone())
    };
    cases.extend([
        export(
            "export --from after --to",
            &["--from", "30", "--to", "10"],
            &["--from 30", "--to 10"],
        ),
        export(
            "export --to past the end",
            &["--to", "99"],
            &["--to 99", "t = 34"],
        ),
        export(
            "export a GIF with the GL renderer",
            &["--renderer", "gl", "--gif", "a.gif"],
            &["--gif"],
        ),
    ]);
    check_all("bad flag value", &cases);
}

#[test]
fn bad_files_and_failed_checks_exit_1() {
    let replay = hsfp_replay();
    let mut edited: serde_json::Value = serde_json::from_slice(&replay).unwrap();
    edited["result"]["time"] = 33.into();
    let cases = vec![
        Case::new(
            "a missing environment",
            args(&["run", "nosuch.env"]),
            ERROR,
            &["nosuch.env"],
        ),
        Case::new(
            "script commands in a file",
            args(&["run", "4.env", "--script-file", "s.txt"]),
            ERROR,
            &["script file s.txt", "'Fly'"],
        )
        .file("4.env", FOUR)
        .file("s.txt", "1:Fly\n"),
        Case::new(
            "a program that cannot start",
            args(&["run", "4.env", "--policy", "cmd:/nonexistent/policy"]),
            ERROR,
            &["cannot start '/nonexistent/policy'"],
        )
        .file("4.env", FOUR),
    ];
    check_all("bad file", &cases);
    // A replay whose result does not hold: `verify` says MISMATCH on stdout, which the table
    // does not allow, so it is checked on its own.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("r.json"),
        serde_json::to_vec(&edited).unwrap(),
    )
    .unwrap();
    let out = crate::cases::run_oprc(dir.path(), &args(&["verify", "r.json"])).unwrap();
    assert_eq!(out.code, Some(ERROR), "{}", out.describe());
    assert!(out.stdout.starts_with("MISMATCH"), "{}", out.describe());
}

/// `oprc --help > /dev/full` (and `--version`, and a command's output) cannot be written:
/// the exit code says so.
#[test]
fn output_that_cannot_be_written_is_not_success() {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    if full().is_err() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    for command in [
        &["--help"][..],
        &["--version"],
        &["run", "--help"],
        &["policies"],
        &[
            "run",
            "environments/thesis-fig3-1-3x3.env",
            "--script",
            HSFP,
        ],
        &[
            "batch",
            "environments/thesis-fig3-1-3x3.env",
            "--policy",
            "lsp",
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_oprc"))
            .args(command)
            .stdout(Stdio::from(full().unwrap()))
            .stderr(Stdio::piped())
            .output()
            .expect("oprc runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(ERROR), "oprc {command:?}: {stderr}");
        assert!(
            stderr.contains("No space left on device"),
            "oprc {command:?}: {stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "oprc {command:?}: {stderr}");
    }
    // And with stderr full too, still no panic: the exit code alone tells.
    let out = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(["run", "nosuch.env"])
        .stderr(Stdio::from(full().unwrap()))
        .output()
        .expect("oprc runs");
    assert_eq!(out.status.code(), Some(ERROR));
}
