//! `oprc batch` and `oprc summarize` (docs/result-line.md, docs/cli.md), through the binary.
//!
//! The maps are copies of oprc_env's small examples in a temporary folder: `a/4.env` and
//! `b/4.env` (the thesis's 3×3 map, twice, so that names collide), `13.env`, `14.env`,
//! `1.env`, and `broken/split.env`, which is disconnected.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const HSFP: &str = "script=1:Ascend 1:NE 1:Descend";

struct Output {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn oprc(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("oprc runs");
    Output {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs oprc and insists that it succeeds.
fn ok(dir: &Path, args: &[&str]) -> Output {
    let out = oprc(dir, args);
    assert_eq!(
        out.code,
        Some(0),
        "oprc {args:?} failed\nstdout: {}\nstderr: {}",
        out.stdout,
        out.stderr
    );
    out
}

/// A temporary folder holding the maps in `m/`.
fn maps() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env/examples");
    let m = tmp.path().join("m");
    for (from, to) in [
        ("4.env", "a/4.env"),
        ("4.env", "b/4.env"),
        ("13.env", "13.env"),
        ("14.env", "14.env"),
        ("1.env", "1.env"),
    ] {
        let to = m.join(to);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(examples.join(from), &to)
            .unwrap_or_else(|e| panic!("a bundled example map: {e}"));
    }
    std::fs::create_dir_all(m.join("broken")).unwrap();
    std::fs::write(m.join("broken/split.env"), "L L\n").unwrap();
    tmp
}

/// Result lines without `wall_ms`, in sorted order: what must not depend on timing.
fn normalized(text: &str) -> Vec<String> {
    let mut lines: Vec<String> = text
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"));
            v.as_object_mut().unwrap().remove("wall_ms");
            v.to_string()
        })
        .collect();
    lines.sort();
    lines
}

fn by_env(text: &str) -> std::collections::BTreeMap<String, Value> {
    text.lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            (v["env"].as_str().unwrap().to_string(), v)
        })
        .collect()
}

fn read(path: PathBuf) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn a_scripted_batch_gives_one_exact_line_per_map_and_survives_a_broken_one() {
    let tmp = maps();
    let args = [
        "batch",
        "m",
        "--policy",
        "script",
        "--param",
        HSFP,
        "--time-limit",
        "1000",
        "--stall-limit",
        "100",
        "--jobs",
        "2",
    ];
    let out = ok(tmp.path(), &args);
    let lines = by_env(&out.stdout);
    let names: Vec<&str> = lines.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "m/1.env",
            "m/13.env",
            "m/14.env",
            "m/a/4.env",
            "m/b/4.env",
            "m/broken/split.env"
        ]
    );
    let fields = |env: &str| {
        let v = &lines[env];
        (
            v["completed"].as_bool().unwrap(),
            v["time"].as_u64().unwrap(),
            v["lower_bound"].as_u64(),
            v["decisions"].as_u64().unwrap(),
            v["rejected"].as_u64().unwrap(),
            v["cells"].as_u64().unwrap(),
        )
    };
    // The thesis's High Sweep First: 34 steps on 4.env, wherever the file is.
    assert_eq!(fields("m/a/4.env"), (true, 34, Some(24), 3, 0, 9));
    assert_eq!(fields("m/b/4.env"), (true, 34, Some(24), 3, 0, 9));
    // 13.env is covered by the Ascend alone.
    assert_eq!(fields("m/13.env"), (true, 10, Some(10), 1, 0, 3));
    // On 14.env the NE leaves the map and the script runs dry: nothing can happen any more,
    // so the engine jumps to the time limit, and the line says it stalled.
    assert_eq!(fields("m/14.env"), (false, 1000, Some(20), 2, 1, 3));
    assert_eq!(
        lines["m/14.env"]["error"],
        "no progress: no new cell covered from t = 0 to t = 1000 (stall limit 100)"
    );
    let broken = &lines["m/broken/split.env"];
    assert_eq!(broken["completed"], false);
    assert_eq!(broken["lower_bound"], Value::Null);
    assert!(
        broken["error"]
            .as_str()
            .unwrap()
            .contains("not connected: 1 of its 2 cells"),
        "{broken}"
    );
    // A line that ran normally has no error field at all.
    assert!(lines["m/a/4.env"].get("error").is_none());
    assert_eq!(
        lines["m/a/4.env"]["params"]["script"],
        "1:Ascend 1:NE 1:Descend"
    );
    assert!(
        out.stderr.contains("6 scenarios run (3 failed)"),
        "{}",
        out.stderr
    );
}

#[test]
fn the_same_batch_twice_gives_the_same_lines_apart_from_wall_time() {
    let tmp = maps();
    let args = [
        "batch",
        "m",
        "--policy",
        "random",
        "--drones",
        "2",
        "--seeds",
        "0..3",
        "--dropout",
        "0.01",
        "--time-limit",
        "3000",
    ];
    let first = ok(tmp.path(), &args);
    let second = ok(
        tmp.path(),
        &[
            "batch",
            "m",
            "--policy",
            "random",
            "--drones",
            "2",
            "--seed",
            "0",
            "--seed",
            "1",
            "--seed",
            "2",
            "--dropout",
            "0.01",
            "--time-limit",
            "3000",
            "--jobs",
            "1",
        ],
    );
    assert_eq!(first.stdout.lines().count(), 18);
    assert_eq!(normalized(&first.stdout), normalized(&second.stdout));
}

#[test]
fn resume_skips_the_finished_scenarios_and_ignores_a_cut_last_line() {
    let tmp = maps();
    let base = [
        "batch",
        "m",
        "--policy",
        "random",
        "--drones",
        "2",
        "--seeds",
        "0..2",
        "--time-limit",
        "3000",
        "--out",
    ];
    let with = |out: &'static str, extra: &[&'static str]| {
        let mut args: Vec<&str> = base.to_vec();
        args.push(out);
        args.extend_from_slice(extra);
        args
    };
    ok(tmp.path(), &with("full.jsonl", &[]));
    let full = read(tmp.path().join("full.jsonl"));
    assert_eq!(full.lines().count(), 12);

    // An interrupted batch: four whole lines and half of the fifth.
    let cut: usize = full.lines().take(4).map(|l| l.len() + 1).sum::<usize>()
        + full.lines().nth(4).unwrap().len() / 2;
    std::fs::write(tmp.path().join("part.jsonl"), &full[..cut]).unwrap();
    let resumed = ok(tmp.path(), &with("part.jsonl", &["--resume"]));
    assert!(
        resumed
            .stderr
            .contains("8 scenarios run (2 failed), 4 already in the output"),
        "{}",
        resumed.stderr
    );
    let part = read(tmp.path().join("part.jsonl"));
    assert_eq!(normalized(&part), normalized(&full));

    // Resuming a finished batch runs nothing.
    let again = ok(tmp.path(), &with("part.jsonl", &["--resume"]));
    assert!(again.stderr.contains("0 scenarios run"), "{}", again.stderr);
    assert_eq!(read(tmp.path().join("part.jsonl")), part);
}

#[test]
fn two_shards_together_are_the_whole_batch() {
    let tmp = maps();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "batch",
            "m",
            "--policy",
            "random",
            "--drones",
            "3",
            "--seeds",
            "0..2",
            "--time-limit",
            "3000",
        ];
        args.extend_from_slice(extra);
        ok(tmp.path(), &args).stdout
    };
    let full = normalized(&run(&[]));
    let one = normalized(&run(&["--shard", "1/2"]));
    let two = normalized(&run(&["--shard", "2/2"]));
    assert_eq!((one.len(), two.len()), (6, 6));
    let mut both: Vec<String> = one.iter().chain(&two).cloned().collect();
    both.sort();
    assert_eq!(both, full);
    let bad = oprc(
        tmp.path(),
        &["batch", "m", "--policy", "random", "--shard", "3/2"],
    );
    assert_eq!(bad.code, Some(2));
    assert!(bad.stderr.contains("expected I/N"), "{}", bad.stderr);
}

#[test]
fn replays_are_written_for_every_scenario_that_ran_and_verify() {
    let tmp = maps();
    let out = ok(
        tmp.path(),
        &[
            "batch",
            "m",
            "--policy",
            "script",
            "--param",
            HSFP,
            "--stall-limit",
            "100",
            "--replays",
            "replays",
            "--out",
            "r.jsonl",
        ],
    );
    assert!(out.stdout.is_empty());
    let lines = by_env(&read(tmp.path().join("r.jsonl")));
    let replays: Vec<String> = lines
        .values()
        .filter_map(|v| v["replay"].as_str().map(str::to_string))
        .collect();
    // Every map but the broken one; the two 4.env files get replays of their own.
    assert_eq!(replays.len(), 5);
    assert_ne!(lines["m/a/4.env"]["replay"], lines["m/b/4.env"]["replay"]);
    assert_eq!(
        lines["m/a/4.env"]["replay"],
        "replays/m__a__4.script.d1.s0.json"
    );
    assert_eq!(lines["m/broken/split.env"]["replay"], Value::Null);
    let mut verify = vec!["verify"];
    verify.extend(replays.iter().map(String::as_str));
    let verified = ok(tmp.path(), &verify);
    assert!(
        verified.stdout.contains("5 ok, 0 mismatched"),
        "{}",
        verified.stdout
    );
    // The stalled scenario's replay ends where the scenario was stopped.
    assert!(
        verified
            .stdout
            .contains("m__14.script.d1.s0.json: incomplete at t = 100"),
        "{}",
        verified.stdout
    );
}

#[test]
fn persistent_random_carries_its_generator_and_a_persistent_script_starts_over() {
    let tmp = maps();
    let run = |policy: &[&str], persistent: bool| {
        let mut args = vec![
            "batch",
            "m",
            "--drones",
            "2",
            "--time-limit",
            "3000",
            "--stall-limit",
            "200",
        ];
        args.extend_from_slice(policy);
        if persistent {
            args.push("--persistent");
        }
        normalized(&ok(tmp.path(), &args).stdout)
    };
    let random = ["--policy", "random"];
    let (fresh, carried) = (run(&random, false), run(&random, true));
    assert_eq!(fresh.len(), 6);
    assert_eq!(carried.len(), 6);
    // The sequence starts with 1.env, whose policy is new either way; later maps see a
    // generator that has already drawn.
    let first = |lines: &[String]| lines.iter().find(|l| l.contains("\"m/1.env\"")).cloned();
    assert_eq!(first(&fresh), first(&carried));
    assert_ne!(fresh, carried);

    let script = ["--policy", "script", "--param", HSFP];
    // The same lines, but for the learning curve a persistent batch adds.
    let without_curve = |lines: Vec<String>| -> Vec<String> {
        lines
            .iter()
            .map(|l| {
                let mut v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"));
                let line = v.as_object_mut().unwrap();
                line.remove("ratio");
                line.remove("moving_average");
                v.to_string()
            })
            .collect()
    };
    let persistent = run(&script, true);
    assert!(
        persistent
            .iter()
            .any(|l| l.contains("\"moving_average\":1.277778"))
    );
    assert_eq!(run(&script, false), without_curve(persistent));
}

#[test]
fn persistent_sequences_run_once_per_seed_and_resume() {
    let tmp = maps();
    let args = [
        "batch",
        "m",
        "--policy",
        "random",
        "--persistent",
        "--seeds",
        "0..3",
        "--time-limit",
        "3000",
        "--out",
        "p.jsonl",
    ];
    ok(tmp.path(), &args);
    let full = read(tmp.path().join("p.jsonl"));
    assert_eq!(full.lines().count(), 18);
    let keep: String = full.lines().take(7).map(|l| format!("{l}\n")).collect();
    std::fs::write(tmp.path().join("p.jsonl"), keep).unwrap();
    let mut resume = args.to_vec();
    resume.push("--resume");
    ok(tmp.path(), &resume);
    assert_eq!(
        normalized(&read(tmp.path().join("p.jsonl"))),
        normalized(&full)
    );
}

const HAND_WRITTEN: &str = r#"{"env":"a.env","policy":"lsp","drones":3,"seed":0,"dropout":0.0,"completed":true,"time":100,"lower_bound":50,"cells":10,"decisions":1,"rejected":0,"failures":0,"wall_ms":1.5,"replay":null}
{"env":"b.env","policy":"lsp","drones":3,"seed":0,"dropout":0.0,"completed":true,"time":300,"lower_bound":100,"cells":10,"decisions":1,"rejected":0,"failures":0,"wall_ms":2.5,"replay":null}

{"env":"c.env","policy":"lsp","drones":3,"seed":0,"dropout":0.0,"completed":false,"time":900,"lower_bound":100,"cells":10,"decisions":1,"rejected":0,"failures":0,"wall_ms":9.0,"replay":null}
{"env":"d.env","policy":"lsp","drones":3,"seed":0,"dropout":0.0,"completed":true,"time":200,"lower_bound":80,"cells":10,"decisions":1,"rejected":0,"failures":0,"wall_ms":2.0,"replay":null}
{"env":"a.env","policy":"hsfp","drones":1,"seed":0,"dropout":0.0005,"completed":false,"time":900,"lower_bound":null,"cells":2,"decisions":0,"rejected":0,"failures":0,"wall_ms":0.0,"replay":null,"error":"disconnected"}
{"env":"a.env","policy":"hsfp","drones":1,"seed":0,"dropout":0.0,"completed":true,"time":35,"lower_bound":10,"cells":10,"decisions":1,"rejected":0,"failures":0,"wall_ms":0.25,"replay":null}
"#;

#[test]
fn summarize_gives_exact_figures_per_policy_drones_and_dropout() {
    let tmp = tempfile::tempdir().unwrap();
    // Split over two files in scrambled order: neither matters.
    let lines: Vec<&str> = HAND_WRITTEN.lines().collect();
    std::fs::write(
        tmp.path().join("x.jsonl"),
        format!("{}\n{}\n", lines[5], lines[1]),
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("y.jsonl"),
        format!("{}\n{}\n{}\n{}\n", lines[4], lines[3], lines[0], lines[6]),
    )
    .unwrap();
    let out = ok(
        tmp.path(),
        &["summarize", "x.jsonl", "y.jsonl", "--plot", "plot.svg"],
    );
    assert_eq!(
        out.stdout,
        "\
policy  drones  dropout  completed  mean time  median time  time/bound  wall ms
hsfp         1        0        1/1       35.0         35.0       3.500    0.250
hsfp         1   0.0005        0/1          -            -           -        -
lsp          3        0        3/4      200.0        200.0       2.500    2.000
"
    );
    let svg = read(tmp.path().join("plot.svg"));
    assert!(
        svg.starts_with("<svg") && svg.contains("lsp, 3 drones") && svg.contains("hsfp, 1 drone"),
        "{svg}"
    );
}

#[test]
fn summarize_names_the_file_and_line_of_a_bad_line() {
    let tmp = tempfile::tempdir().unwrap();
    let first = HAND_WRITTEN.lines().next().unwrap();
    std::fs::write(
        tmp.path().join("bad.jsonl"),
        format!("{first}\n{{\"env\": 3}}\n"),
    )
    .unwrap();
    let out = oprc(tmp.path(), &["summarize", "bad.jsonl"]);
    assert_eq!(out.code, Some(1));
    assert!(out.stdout.is_empty());
    assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
    assert!(
        out.stderr
            .starts_with("oprc: results file bad.jsonl, line 2: not a result line:"),
        "{}",
        out.stderr
    );
    let missing = oprc(tmp.path(), &["summarize", "nothing.jsonl"]);
    assert_eq!(missing.code, Some(1));
    assert!(
        missing
            .stderr
            .contains("cannot read results file nothing.jsonl"),
        "{}",
        missing.stderr
    );
    let png = oprc(tmp.path(), &["summarize", "bad.jsonl", "--plot", "p.png"]);
    assert_eq!(png.code, Some(2), "a bad flag value");
    assert!(png.stderr.contains("only SVG plots"), "{}", png.stderr);
}

#[test]
fn batch_refuses_bad_paths_and_policies_in_one_line() {
    let tmp = maps();
    // A missing path is a bad file (1); a policy or parameter that does not exist a bad flag
    // value (2).
    for (args, code, expected) in [
        (
            &["batch", "nowhere", "--policy", "random"][..],
            1,
            "cannot read nowhere",
        ),
        (
            &["batch", "m", "--policy", "teleport"][..],
            2,
            "unknown policy 'teleport'",
        ),
        (
            &[
                "batch", "m/broken", "m/a", "--policy", "random", "--param", "speed=3",
            ][..],
            2,
            "has no parameter 'speed'",
        ),
    ] {
        let out = oprc(tmp.path(), args);
        assert_eq!(out.code, Some(code), "{args:?}: {}", out.stderr);
        assert_eq!(out.stderr.lines().count(), 1, "{args:?}: {}", out.stderr);
        assert!(out.stderr.contains(expected), "{args:?}: {}", out.stderr);
        assert!(out.stdout.is_empty());
    }
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    let out = oprc(tmp.path(), &["batch", "empty", "--policy", "random"]);
    assert!(out.stderr.contains("holds no .env file"), "{}", out.stderr);
}

#[test]
fn a_map_that_does_not_parse_is_a_failed_line_and_the_batch_goes_on() {
    let tmp = maps();
    std::fs::write(tmp.path().join("m/broken/typo.env"), "LLx\n").unwrap();
    let out = ok(
        tmp.path(),
        &[
            "batch", "m/broken", "m/13.env", "--policy", "random", "--out", "r.jsonl",
        ],
    );
    let lines = by_env(&read(tmp.path().join("r.jsonl")));
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert_eq!(
        lines["m/broken/typo.env"]["error"],
        "environment file m/broken/typo.env: line 1, column 3: unexpected character 'x' \
         (expected 'H' for Close, 'L' for Far or a space for out of bounds)"
    );
    assert_eq!(lines["m/13.env"]["completed"], true);
    assert!(
        out.stderr.contains("3 scenarios run (2 failed)"),
        "{}",
        out.stderr
    );
}

/// Runs `examples/python/SCRIPT ARGS…` in `dir` and returns its stdout; fails the test when
/// the script fails.
fn python_example(dir: &Path, script: &str, args: &[&str]) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/python")
        .join(script);
    let out = Command::new("python3")
        .arg(script)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Fails the test unless `stdout` holds every one of `lines`.
fn assert_prints(stdout: &str, lines: &[&str]) {
    for line in lines {
        assert!(stdout.contains(line), "no {line:?} in\n{stdout}");
    }
}

/// `examples/python/dropout_reference.py`: with 3 drones and 300 steps without failures the
/// work is 900 drone-steps. A failure at t = 100 (300 done) leaves 600 for 2 drones: a perfect
/// handover ends at 400. With a second failure at 250 (another 300 done) the last 300 take
/// the one drone left until 550.
#[test]
fn the_dropout_reference_script_gives_the_perfect_handover_time() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let line = |env: &str, time: u64, replay: Option<&str>| {
        serde_json::json!({"env": env, "drones": 3, "completed": true, "time": time,
            "replay": replay})
        .to_string()
    };
    std::fs::write(
        dir.join("base.jsonl"),
        format!(
            "{}\n{}\n",
            line("a.env", 300, None),
            line("b.env", 300, None)
        ),
    )
    .unwrap();
    let replay = |name: &str, failures: &[u64]| {
        let failures: Vec<Value> = failures
            .iter()
            .map(|&t| serde_json::json!({"t": t, "drone": 1}))
            .collect();
        let path = dir.join(name);
        std::fs::write(&path, serde_json::json!({"failures": failures}).to_string()).unwrap();
        path.to_str().unwrap().to_string()
    };
    let (a, b) = (replay("a.json", &[100]), replay("b.json", &[100, 250]));
    std::fs::write(
        dir.join("drop.jsonl"),
        format!(
            "{}\n{}\n",
            line("a.env", 420, Some(&a)),
            line("b.env", 600, Some(&b))
        ),
    )
    .unwrap();
    let stdout = python_example(dir, "dropout_reference.py", &["base.jsonl", "drop.jsonl"]);
    // Means: without dropout 300, with dropout (420 + 600) / 2, reference (400 + 550) / 2.
    assert_prints(
        &stdout,
        &[
            "mean without dropout            300.0",
            "mean with dropout               510.0  (+70.0 %)",
            "perfect-handover reference      475.0  (+58.3 %)",
        ],
    );
}

/// `examples/python/dropout_reference.py`'s expectation over the failure process, worked by
/// hand: 2 drones, T0 = 2 (work 4), p = 0.2. At the first step one drone fails with
/// probability 0.2, and the other then needs 3 more steps (4 in all); otherwise 2 are done and
/// the same choice comes again with work 2: 1 more step, or 2 if one fails (1.2 on average).
/// So 0.2 · 4 + 0.8 · (1 + 1.2) = 2.56. At the bound (1, work 2) it is 1.2.
#[test]
fn the_dropout_reference_script_gives_the_expected_perfect_time_over_the_failure_process() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let line = |time: u64, dropout: f64, replay: Option<&str>| {
        serde_json::json!({"env": "a.env", "drones": 2, "dropout": dropout, "completed": true,
            "time": time, "lower_bound": 1, "replay": replay})
        .to_string()
    };
    std::fs::write(dir.join("base.jsonl"), line(2, 0.0, None) + "\n").unwrap();
    std::fs::write(
        dir.join("a.json"),
        serde_json::json!({"failures": [{"t": 1, "drone": 2}]}).to_string(),
    )
    .unwrap();
    let replay = dir.join("a.json");
    std::fs::write(dir.join("drop.jsonl"), line(3, 0.2, replay.to_str()) + "\n").unwrap();
    let stdout = python_example(dir, "dropout_reference.py", &["base.jsonl", "drop.jsonl"]);
    // The sampled failure at t = 1 leaves 2 drone-steps for one drone: done at 3.
    assert_prints(
        &stdout,
        &[
            "perfect-handover reference        3.0  (+50.0 %)",
            "expected, perfect policy          2.6  (+28.0 % over 2.0)",
            "expected, perfect at bound        1.2  (+20.0 % over 1.0)",
        ],
    );
}

/// `examples/python/high_scan_headroom.py` replays the commands by the rules: of this
/// history only the Ascend at 0 and the East moves at 10, 20 and 31 count (a Descend to a busy
/// drone, a second command in one step and an Ascend when High are rejected, as `oprc verify`
/// confirms). The three High moves take 30 steps and reveal (2, 0), (3, 0) and (4, 0); at 2.8
/// steps a cell they would take 8.4, so the one drone would finish at 41 − 21.6 = 19.4.
#[test]
fn the_high_scan_headroom_script_counts_only_the_moves_the_rules_accept() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let command = |t: u64, actions: &[Value]| {
        let commands: Vec<Value> = actions.iter().map(|a| serde_json::json!([1, a])).collect();
        serde_json::json!({"t": t, "commands": commands})
    };
    let ascend = serde_json::json!({"MoveVertical": "Ascend"});
    let east = serde_json::json!({"MoveCardinal": "East"});
    let replay = serde_json::json!({
        "format": "oprc-replay", "version": 1, "environment": "LLLLL\n", "start": [0, 0],
        "drones": 1, "policy": {"name": "hsfp", "params": {}}, "seed": 0, "dropout": 0.0,
        "time_limit": 100000,
        "history": [
            command(0, std::slice::from_ref(&ascend)),
            command(5, &[serde_json::json!({"MoveVertical": "Descend"})]),
            command(10, &[east.clone(), serde_json::json!({"MoveCardinal": "West"})]),
            command(20, std::slice::from_ref(&east)),
            command(30, &[ascend.clone(), east.clone()]),
            command(31, std::slice::from_ref(&east)),
        ],
        "failures": [], "result": {"completed": true, "time": 41},
        "stats": {"decisions": 4, "rejected": 4}
    });
    std::fs::create_dir(dir.join("replays")).unwrap();
    std::fs::write(dir.join("replays/r.json"), replay.to_string()).unwrap();
    ok(dir, &["verify", "replays/r.json"]);
    let stdout = python_example(dir, "high_scan_headroom.py", &["replays", "2.8"]);
    assert_eq!(
        stdout,
        "1 completed scenarios: mean coverage time 41.0\n\
         High moves: 30 drone-steps for 3 cells, 10.00 steps a cell\n\
         High moves at 2.80 steps a cell revealed: mean 19.4\n"
    );
}
