//! Bad input to the `oprc` binary (docs/cli.md): every case must exit non-zero with one
//! clear line on stderr, nothing on stdout, and no panic or backtrace.
//!
//! Exit codes, as `src/cli/mod.rs` gives them: 2 for a bad flag value (what clap refuses,
//! and what is found wrong with a flag's value after parsing: an unknown policy or
//! parameter, a script, a drone past `--drones`), 1 for bad files and failed checks.
//!
//! Each table runs every case and reports every failing one at the end, so one broken case
//! does not hide the others (the harness is `cases.rs`).

use serde_json::{Value, json};

use crate::cases::{Case, ERROR, FOUR, HSFP, USAGE, args, check_all, run_oprc, shell_words};

#[test]
fn bad_env_files() {
    let run = |file: &str| args(&["run", file]);
    let cases = vec![
        Case::new(
            "bad character",
            run("bad.env"),
            ERROR,
            &["bad.env", "line 1, column 3", "'X'"],
        )
        .file("bad.env", "LLX\n"),
        Case::new(
            "bad character on a later line",
            run("bad.env"),
            ERROR,
            &["bad.env", "line 3, column 2", "'*'"],
        )
        .file("bad.env", "LLL\r\nLHL\r\nL*L\r\n"),
        Case::new(
            "tab",
            run("tab.env"),
            ERROR,
            &["tab.env", "line 2, column 2", "'\\t'"],
        )
        .file("tab.env", "LLL\nL\tL\n"),
        Case::new(
            "empty file",
            run("empty.env"),
            ERROR,
            &["empty.env", "empty"],
        )
        .file("empty.env", ""),
        Case::new(
            "only spaces and newlines",
            run("blank.env"),
            ERROR,
            &["blank.env", "no cell"],
        )
        .file("blank.env", "   \n \n\n  "),
        Case::new(
            "disconnected map",
            run("split.env"),
            ERROR,
            &["split.env", "not connected", "2 of its 5 cells"],
        )
        .file("split.env", "LLL\n\nLL\n"),
        Case::new(
            "two cells 100 000 lines and columns apart (a 10^10-slot box)",
            run("wide.env"),
            ERROR,
            &["wide.env", "100001 × 100000", "at most 100000000"],
        )
        .file(
            "wide.env",
            format!("H{}{}H\n", "\n".repeat(99_999), " ".repeat(100_000)),
        ),
        Case::new(
            "not UTF-8",
            run("latin1.env"),
            ERROR,
            &["latin1.env", "UTF-8"],
        )
        .file("latin1.env", b"LL\xe9L\n".to_vec()),
        Case::new(
            "missing file",
            run("missing.env"),
            ERROR,
            &["missing.env", "No such file"],
        ),
        Case::new(
            "directory instead of a file",
            run("folder.env"),
            ERROR,
            &["folder.env", "directory"],
        )
        .dir("folder.env"),
    ];
    check_all("bad .env file", &cases);
}

/// A valid replay of High Sweep First on `4.env` (coverage time 34), written by `oprc run`.
fn base_replay() -> (String, Value) {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(tmp.path().join("4.env"), FOUR).expect("4.env written");
    let out = run_oprc(
        tmp.path(),
        &args(&["run", "4.env", "--script", HSFP, "--replay", "base.json"]),
    )
    .expect("oprc run finishes");
    assert_eq!(
        out.code,
        Some(0),
        "the base replay cannot be made\n    {}",
        out.describe()
    );
    let text = std::fs::read_to_string(tmp.path().join("base.json")).expect("base.json written");
    let value: Value = serde_json::from_str(&text).expect("the base replay is JSON");
    assert_eq!(value["result"], json!({"completed": true, "time": 34}));
    (text, value)
}

fn mutated(base: &Value, edit: impl FnOnce(&mut serde_json::Map<String, Value>)) -> Vec<u8> {
    let mut value = base.clone();
    edit(value.as_object_mut().expect("a replay is an object"));
    serde_json::to_vec_pretty(&value).expect("JSON serialises")
}

#[test]
fn bad_replays() {
    let (text, base) = base_replay();
    let verify = args(&["verify", "r.json"]);
    let case = |name, fragments: &[&str], contents: Vec<u8>| {
        Case::new(name, verify.clone(), ERROR, fragments).file("r.json", contents)
    };
    let cases = vec![
        case(
            "wrong format",
            &[
                "r.json",
                "not an oprc replay",
                "oprc-replay",
                "something-else",
            ],
            mutated(&base, |r| {
                r.insert("format".into(), json!("something-else"));
            }),
        ),
        case(
            "newer version",
            &["r.json", "version 2", "newer"],
            mutated(&base, |r| {
                r.insert("version".into(), json!(2));
            }),
        ),
        case(
            "version missing",
            &["r.json", "version"],
            mutated(&base, |r| {
                r.remove("version");
            }),
        ),
        case(
            "truncated JSON",
            &["r.json", "JSON"],
            text.as_bytes()[..text.len() / 2].to_vec(),
        ),
        case(
            "not JSON",
            &["r.json", "JSON"],
            b"this is not a replay\n".to_vec(),
        ),
        case(
            "JSON array",
            &["r.json", "not an object"],
            serde_json::to_vec(&json!([base.clone()])).expect("JSON"),
        ),
        case(
            "failure of an unknown drone",
            &["r.json", "failures[0]", "drone 7"],
            mutated(&base, |r| {
                r.insert("failures".into(), json!([{"t": 5, "drone": 7}]));
            }),
        ),
        case(
            "negative history time",
            &["r.json", "history[0].t", "-5"],
            mutated(&base, |r| {
                r["history"][0]["t"] = json!(-5);
            }),
        ),
        case(
            "negative failure time",
            &["r.json", "failures[0].t", "-1"],
            mutated(&base, |r| {
                r.insert("failures".into(), json!([{"t": -1, "drone": 1}]));
            }),
        ),
        case(
            "history times not increasing",
            &["r.json", "history[2]", "does not come after"],
            mutated(&base, |r| {
                r["history"][2]["t"] = json!(10);
            }),
        ),
        case(
            "history command not an action",
            &["r.json", "history[0].commands[0]", "Jump"],
            mutated(&base, |r| {
                r["history"][0]["commands"][0][1] = json!({"Jump": "Up"});
            }),
        ),
        case(
            "environment with a bad character",
            &["r.json", "environment", "line 2, column 2", "'X'"],
            mutated(&base, |r| {
                r.insert("environment".into(), json!("LLL\nLXL\nLLL\n"));
            }),
        )
        .once("unexpected character"),
        case(
            "no drones",
            &["r.json", "drones"],
            mutated(&base, |r| {
                r.insert("drones".into(), json!(0));
            }),
        ),
        case(
            "dropout above 1",
            &["r.json", "dropout", "2"],
            mutated(&base, |r| {
                r.insert("dropout".into(), json!(2.0));
            }),
        ),
        Case::new(
            "missing replay",
            verify.clone(),
            ERROR,
            &["r.json", "No such file"],
        ),
        Case::new(
            "replay is a directory",
            verify.clone(),
            ERROR,
            &["r.json", "directory"],
        )
        .dir("r.json"),
        Case::new(
            "no replay argument",
            args(&["verify"]),
            USAGE,
            &["required", "REPLAYS"],
        ),
    ];
    check_all("bad replay", &cases);
}

#[test]
fn verify_reports_an_edited_result() {
    let (_, base) = base_replay();
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let edited = mutated(&base, |r| {
        r["result"]["time"] = json!(35);
    });
    std::fs::write(tmp.path().join("edited.json"), edited).expect("replay written");
    let out = run_oprc(tmp.path(), &args(&["verify", "edited.json"])).expect("verify finishes");
    let described = format!("oprc verify edited.json: {}", out.describe());
    assert!(
        out.code.is_some_and(|c| c != 0),
        "an edited result must fail verify\n{described}"
    );
    assert!(
        out.stdout.contains("MISMATCH") && out.stdout.contains("edited.json"),
        "stdout should report the mismatch of edited.json\n{described}"
    );
    assert!(
        out.stdout.contains("35") && out.stdout.contains("34"),
        "stdout should give the recorded (35) and re-simulated (34) times\n{described}"
    );
    for bad in ["panicked", "RUST_BACKTRACE", "internal error"] {
        assert!(
            !out.stderr.contains(bad) && !out.stdout.contains(bad),
            "output mentions {bad:?}\n{described}"
        );
    }
}

#[test]
fn bad_run_flags() {
    let run = |extra: &[&str]| {
        let mut a = args(&["run", "4.env"]);
        a.extend(args(extra));
        a
    };
    let case = |name, extra: &[&str], code, fragments: &[&str]| {
        Case::new(name, run(extra), code, fragments).file("4.env", FOUR)
    };
    let cases = vec![
        case("unknown flag", &["--bogus"], USAGE, &["--bogus"]),
        case("no drones", &["--drones", "0"], USAGE, &["--drones", "0"]),
        case(
            "drones not a number",
            &["--drones", "abc"],
            USAGE,
            &["--drones", "abc"],
        ),
        case(
            "dropout above 1",
            &["--dropout", "1.5"],
            USAGE,
            &["--dropout", "1.5"],
        ),
        case(
            "dropout not a number",
            &["--dropout", "x"],
            USAGE,
            &["--dropout", "'x'"],
        ),
        case(
            "failure without @",
            &["--fail", "2"],
            USAGE,
            &["--fail", "'2'"],
        ),
        case(
            "failure of drone 0",
            &["--fail", "0@5"],
            USAGE,
            &["--fail", "0@5"],
        ),
        case(
            "failure of an unknown drone",
            &["--fail", "5@10", "--drones", "2"],
            USAGE,
            &["drone 5", "1 to 2"],
        )
        .without("environment file"),
        case(
            "start out of bounds",
            &["--start", "9,9"],
            USAGE,
            &["(9, 9)", "out of bounds"],
        ),
        case(
            "start not X,Y",
            &["--start", "abc"],
            USAGE,
            &["--start", "abc"],
        ),
        case(
            "unknown policy",
            &["--policy", "nosuch"],
            USAGE,
            &["nosuch", "random"],
        ),
        case(
            "unknown parameter",
            &["--param", "foo=1"],
            USAGE,
            &["random", "foo"],
        ),
        case(
            "seed parameter not a number",
            &["--param", "seed=abc"],
            USAGE,
            &["seed", "abc"],
        ),
        case(
            "script with an unknown action",
            &["--script", "1:Jump"],
            USAGE,
            &["Jump"],
        )
        .once("unknown action 'Jump'"),
        case(
            "script for a drone that does not exist",
            &["--script", "3:E"],
            USAGE,
            &["drone 3"],
        )
        .once("there is no drone 3"),
        case(
            "missing script file",
            &["--script-file", "nosuch.txt"],
            ERROR,
            &["nosuch.txt"],
        ),
        case(
            "script with another policy",
            &["--policy", "random", "--script", "E"],
            USAGE,
            &["--script", "random"],
        ),
        case(
            "replay into a missing folder",
            &["--script", HSFP, "--replay", "nosuch/r.json"],
            ERROR,
            &["nosuch/r.json"],
        ),
        Case::new("missing ENV argument", args(&["run"]), USAGE, &["ENV"]),
        Case::new(
            "unknown subcommand",
            args(&["frobnicate"]),
            USAGE,
            &["frobnicate"],
        ),
    ];
    check_all("bad run flag", &cases);
}

const RESULT_KEYS: [&str; 14] = [
    "env",
    "policy",
    "drones",
    "seed",
    "dropout",
    "completed",
    "time",
    "lower_bound",
    "cells",
    "decisions",
    "rejected",
    "failures",
    "wall_ms",
    "replay",
];

#[test]
fn run_json_prints_one_result_line() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(tmp.path().join("4.env"), FOUR).expect("4.env written");
    let command = args(&["run", "4.env", "--script", HSFP, "--json"]);
    let out = run_oprc(tmp.path(), &command).expect("oprc run finishes");
    let described = format!("oprc {}: {}", shell_words(&command), out.describe());
    assert_eq!(out.code, Some(0), "{described}");
    assert!(out.stderr.is_empty(), "stderr is not empty\n{described}");
    let line = out
        .stdout
        .strip_suffix('\n')
        .unwrap_or_else(|| panic!("stdout does not end in a newline\n{described}"));
    assert!(!line.contains('\n'), "more than one line\n{described}");
    let value: Value = serde_json::from_str(line)
        .unwrap_or_else(|e| panic!("stdout is not JSON: {e}\n{described}"));
    let object = value
        .as_object()
        .unwrap_or_else(|| panic!("stdout is not a JSON object\n{described}"));
    for key in RESULT_KEYS {
        assert!(object.contains_key(key), "key {key:?} missing\n{described}");
    }
    assert_eq!(object["env"], json!("4.env"), "{described}");
    assert_eq!(object["policy"], json!("script"), "{described}");
    assert_eq!(object["drones"], json!(1), "{described}");
    assert_eq!(object["seed"], json!(0), "{described}");
    assert_eq!(object["completed"], json!(true), "{described}");
    assert_eq!(object["time"], json!(34), "{described}");
    assert_eq!(object["cells"], json!(9), "{described}");
    assert_eq!(object["decisions"], json!(3), "{described}");
    assert_eq!(object["rejected"], json!(0), "{described}");
    assert_eq!(object["failures"], json!(0), "{described}");
    assert_eq!(object["replay"], Value::Null, "{described}");
    assert!(object["dropout"].is_number(), "{described}");
    assert!(object["wall_ms"].is_number(), "{described}");
    assert!(
        object["lower_bound"].is_null() || object["lower_bound"].is_u64(),
        "{described}"
    );
}
