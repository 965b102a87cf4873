//! The thesis's figures reproduced by the command sequences the thesis
//! describes, run as `script` policies on the named maps in `environments/`.

use std::process::Command;
use std::sync::Arc;

use oprc::formats::env_file;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::world::{Scenario, ScenarioConfig, Stepping, Time};

fn coverage_time(map: &str, script: &str, stepping: Stepping) -> Time {
    let path = format!("{}/environments/{map}", env!("CARGO_MANIFEST_DIR"));
    let env = Arc::new(env_file::read(path.as_ref()).expect("named map parses"));
    let mut spec = PolicySpec::named("script");
    spec.params.insert("script".into(), script.into());
    let policy = build(&spec, &PolicyContext { drones: 1, seed: 0 }).expect("script parses");
    let config = ScenarioConfig {
        stepping,
        ..ScenarioConfig::default()
    };
    let (outcome, _) = Scenario::new(env, policy, &config).expect("valid").run();
    assert!(outcome.completed, "{map} with {script} completes");
    assert_eq!(outcome.rejected, 0, "every scripted command is valid");
    outcome.time
}

fn check(map: &str, script: &str, expected: Time) {
    for stepping in [Stepping::EventDriven, Stepping::EveryStep] {
        assert_eq!(
            coverage_time(map, script, stepping),
            expected,
            "{map}: {script} ({stepping:?})"
        );
    }
}

/// Figure 3.4: Ascend, NE, Descend.
#[test]
fn four_env_high_sweep_first_takes_34_steps() {
    check("thesis-fig3-1-3x3.env", "1:Ascend 1:NE 1:Descend", 34);
}

/// Section 3.1.2: [North, North, East, South, South, East, North, North].
#[test]
fn four_env_low_sweep_takes_80_steps() {
    check(
        "thesis-fig3-1-3x3.env",
        "1:N 1:N 1:E 1:S 1:S 1:E 1:N 1:N",
        80,
    );
}

/// Section 3.1.1: "moving northeast before ascending" takes 24.
#[test]
fn four_env_northeast_then_ascend_takes_24_steps() {
    check("thesis-fig3-1-3x3.env", "1:NE 1:Ascend", 24);
}

/// Section 3.1.3: "with six moves to the right, the task is complete in just 60 steps".
#[test]
fn eleven_env_low_sweep_takes_60_steps() {
    check("thesis-fig3-5-1x7-strip.env", "1:E*6", 60);
}

/// Section 3.1.3: ascend, fly most of the way across (5 East) until everything is seen,
/// descend, move right, then sweep back across: 130.
#[test]
fn eleven_env_high_sweep_first_takes_130_steps() {
    check(
        "thesis-fig3-5-1x7-strip.env",
        "1:Ascend 1:E*5 1:Descend 1:E 1:W*6",
        130,
    );
}

/// Section 3.1.4, first map: Ascend alone covers it.
#[test]
fn thirteen_env_ascend_takes_10_steps() {
    check("thesis-3-1-4-ascend-wins.env", "1:Ascend", 10);
}

/// Section 3.1.4, second map: East, then the diagonal back to (0, 1).
#[test]
fn fourteen_env_east_then_northwest_takes_24_steps() {
    check("thesis-3-1-4-all-close.env", "1:E 1:NW", 24);
}

/// The named maps are the oprc_env example files they were copied from.
#[test]
fn named_maps_match_the_oprc_env_examples() {
    let root = env!("CARGO_MANIFEST_DIR");
    let pairs = [
        ("thesis-fig3-1-3x3.env", "4.env"),
        ("thesis-fig3-5-1x7-strip.env", "11.env"),
        ("thesis-3-1-4-ascend-wins.env", "13.env"),
        ("thesis-3-1-4-all-close.env", "14.env"),
        ("thesis-fig2-2-half-close.env", "tinySpanningTreeTester.env"),
    ];
    for (named, original) in pairs {
        let ours = env_file::read(format!("{root}/environments/{named}").as_ref()).unwrap();
        let theirs = format!("{root}/environments/oprc_env/examples/{original}");
        let theirs = env_file::read(theirs.as_ref())
            .unwrap_or_else(|e| panic!("a bundled example map: {e}"));
        assert_eq!(ours, theirs, "{named} is {original}");
    }
}

/// The command line gives the same figure, and `oprc` alone runs the built-in terminal demo
/// in the headless build (with the viewer it opens the window; see tests/it/window.rs).
#[test]
fn the_command_line_reproduces_a_figure_and_runs_the_demo() {
    let oprc = env!("CARGO_BIN_EXE_oprc");
    let out = Command::new(oprc)
        .args(["run", "--json", "--script", "1:Ascend 1:NE 1:Descend"])
        .arg(format!(
            "{}/environments/thesis-fig3-1-3x3.env",
            env!("CARGO_MANIFEST_DIR")
        ))
        .output()
        .unwrap();
    assert!(out.status.success());
    let line: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(line["time"], 34);
    assert_eq!(line["completed"], true);
    assert_eq!(line["decisions"], 3);

    if cfg!(feature = "viewer") {
        return;
    }
    let demo = Command::new(oprc).output().unwrap();
    assert!(demo.status.success());
    let text = String::from_utf8(demo.stdout).unwrap();
    assert!(
        text.contains("covered in 34 steps") && text.contains("covered in 80 steps"),
        "{text}"
    );
}
