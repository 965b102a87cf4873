//! Output files are never lost or half written (issue 17, item 4 and the "also seen" list):
//! one batch at a time writes a results file (a second one, `--resume` or not, is refused
//! and touches nothing); on a full disk a results file keeps only whole lines and `export`
//! stops at the frame it could not write; `generate --force` leaves no map of an earlier
//! dataset that its manifest does not list.
//!
//! The full-disk tests fill a small tmpfs, which needs root; elsewhere they are skipped.

use std::fs::File;
use std::path::Path;
use std::process::{Command, Output};

use crate::common::{Tmpfs, assert_one_line_error, record_hsfp_replay};

const MAP: &str = "environments/thesis-fig3-1-3x3.env";

fn oprc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(args)
        .output()
        .expect("oprc runs")
}

/// The seeds of a results file's lines; every line must be a whole JSON result line.
fn seeds_of(path: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        text.is_empty() || text.ends_with('\n'),
        "a half line at the end"
    );
    text.lines()
        .map(|l| {
            let value: serde_json::Value = serde_json::from_str(l).expect("a whole JSON line");
            value["seed"].as_u64().expect("a seed")
        })
        .collect()
}

fn batch(out: &Path, seeds: &str, extra: &[&str]) -> Output {
    let mut args = vec!["batch", MAP, "--policy", "lsp", "--seeds", seeds];
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    oprc(&args)
}

#[test]
fn a_results_file_another_process_holds_is_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.jsonl");
    assert!(batch(&out, "0..3", &[]).status.success());
    // Another writer, in the middle of its line.
    let mut text = std::fs::read(&out).unwrap();
    text.extend_from_slice(b"{\"env\": \"half");
    std::fs::write(&out, &text).unwrap();
    let holder = File::options().append(true).open(&out).unwrap();
    holder.lock().expect("the test takes the lock");
    for extra in [&[][..], &["--resume"]] {
        let second = batch(&out, "0..6", extra);
        assert_one_line_error(&second, 1, "being written by another process");
        assert_eq!(std::fs::read(&out).unwrap(), text, "the file was touched");
    }
    drop(holder);
    // Once the lock is free, --resume cuts the half line and runs what is missing.
    let resumed = batch(&out, "0..6", &["--resume"]);
    assert!(resumed.status.success(), "{resumed:?}");
    let mut seeds = seeds_of(&out);
    seeds.sort_unstable();
    assert_eq!(seeds, [0, 1, 2, 3, 4, 5]);
}

/// Two `--resume` runs of one batch started together: whichever runs, every scenario is in
/// the file once; the other finds nothing left to do or is refused.
#[test]
fn two_resumed_batches_at_once_run_every_scenario_once() {
    for round in 0..3 {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("r.jsonl");
        let args = [
            "batch", MAP, "--policy", "lsp", "--seeds", "0..300", "--jobs", "1", "--resume",
            "--out",
        ];
        let start = || {
            Command::new(env!("CARGO_BIN_EXE_oprc"))
                .args(args)
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("oprc starts")
        };
        let (a, b) = (start(), start());
        for run in [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()] {
            let stderr = String::from_utf8_lossy(&run.stderr);
            let refused =
                run.status.code() == Some(1) && stderr.contains("being written by another process");
            assert!(run.status.success() || refused, "round {round}: {stderr}");
        }
        let mut seeds = seeds_of(&out);
        seeds.sort_unstable();
        assert_eq!(seeds, (0..300).collect::<Vec<u64>>(), "round {round}");
    }
}

#[test]
fn a_full_disk_leaves_a_results_file_of_whole_lines() {
    let Some(disk) = Tmpfs::mount(16 << 10) else {
        return;
    };
    let out = disk.path().join("r.jsonl");
    for attempt in ["first", "resumed"] {
        let extra: &[&str] = if attempt == "first" {
            &["--jobs", "1"]
        } else {
            &["--resume"]
        };
        assert_one_line_error(&batch(&out, "0..400", extra), 1, "No space left on device");
        let seeds = seeds_of(&out);
        assert!(
            !seeds.is_empty() && seeds.len() < 400,
            "{attempt}: {}",
            seeds.len()
        );
    }
}

#[test]
fn export_stops_at_the_first_frame_it_cannot_write() {
    let Some(disk) = Tmpfs::mount(160 << 10) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let replay = dir.path().join("r.json");
    record_hsfp_replay(&replay);
    let frames = disk.path().join("frames");
    let run = oprc(&[
        "export",
        replay.to_str().unwrap(),
        "--out",
        frames.to_str().unwrap(),
        "--every",
        "1",
    ]);
    assert_one_line_error(&run, 1, "No space left on device");
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // Frames 0, 1, 2, … up to the one that failed, with no gap and no temporary file.
    let expected: Vec<String> = (0..names.len())
        .map(|t| format!("frame_{t:06}.png"))
        .collect();
    assert!(!names.is_empty() && names.len() < 35, "{names:?}");
    assert_eq!(names, expected);
}

#[test]
fn generate_force_leaves_only_the_maps_its_manifest_lists() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("maps");
    let spec = "environments/specs/small-mixed.json";
    let generate = |count: &str, extra: &[&str]| {
        let mut args = vec!["generate", "--spec", spec, "--count", count];
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend(extra);
        let run = oprc(&args);
        assert!(run.status.success(), "{run:?}");
    };
    generate("4", &[]);
    // A map of a larger dataset (five digits) and a file of the user's own.
    std::fs::write(out.join("map-00007.env"), "L\n").unwrap();
    std::fs::write(out.join("notes.txt"), "mine\n").unwrap();
    generate("2", &["--force"]);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["manifest.json", "map-0000.env", "map-0001.env", "notes.txt"]
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["maps"].as_array().map(Vec::len), Some(2));
}
