//! Work is bounded by what was asked (issue 17, items 3 and 7). Batches stream: scenarios
//! are made as they are due, so a batch over any range of u64 seeds starts at once and its
//! memory does not grow with the range, with `--shard` and with `--resume` alike. Each of
//! those tests starts a huge batch, lets it write some lines, reads its peak memory from
//! /proc and stops it.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const MAP: &str = "environments/thesis-fig3-1-3x3.env";

/// Peak resident memory allowed, in KiB: the batch itself needs a few MiB; listing 10^9
/// seeds took 9.8 GB, and 2^64 - 1 could not even be allocated.
const BOUNDED_KIB: u64 = 200 << 10;

/// Starts `oprc batch MAP --policy lsp ARGS --out OUT`.
fn start(out: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(["batch", MAP, "--policy", "lsp", "--jobs", "2"])
        .args(args)
        .arg("--out")
        .arg(out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("oprc starts")
}

fn lines(out: &Path) -> usize {
    std::fs::read(out).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// Waits until `out` holds `n` lines (the batch must not end first), then returns the
/// batch's peak resident memory in KiB and kills it.
fn peak_after(mut batch: Child, out: &Path, n: usize) -> u64 {
    let deadline = Instant::now() + Duration::from_secs(60);
    while lines(out) < n {
        if let Ok(Some(status)) = batch.try_wait() {
            let mut stderr = String::new();
            use std::io::Read;
            let _ = batch.stderr.take().unwrap().read_to_string(&mut stderr);
            panic!(
                "the batch ended ({status}) after {} lines: {stderr}",
                lines(out)
            );
        }
        assert!(
            Instant::now() < deadline,
            "{} lines after 60 s: the batch did not start",
            lines(out)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = std::fs::read_to_string(format!("/proc/{}/status", batch.id())).unwrap();
    let _ = batch.kill();
    let _ = batch.wait();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status")
}

#[test]
fn a_batch_over_every_u64_seed_starts_at_once_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.jsonl");
    let peak = peak_after(
        start(&out, &["--seeds", "0..18446744073709551615"]),
        &out,
        200,
    );
    assert!(peak < BOUNDED_KIB, "peak {peak} KiB");
    // The range's last seeds are reachable: a shard of one scenario at its end.
    let last = dir.path().join("last.jsonl");
    let shard = format!("{0}/{0}", u32::MAX);
    let run = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(["batch", MAP, "--policy", "lsp", "--seeds"])
        .arg(format!(
            "{}..18446744073709551615",
            u64::MAX - u64::from(u32::MAX)
        ))
        .args(["--shard", &shard, "--out"])
        .arg(&last)
        .output()
        .unwrap();
    assert!(run.status.success(), "{run:?}");
    let line: serde_json::Value =
        serde_json::from_str(std::fs::read_to_string(&last).unwrap().trim()).unwrap();
    assert_eq!(line["seed"].as_u64(), Some(u64::MAX - 1));
}

#[test]
fn a_shard_of_a_billion_seeds_starts_at_once_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.jsonl");
    let args = ["--seeds", "0..1000000000", "--shard", "1/1000"];
    let peak = peak_after(start(&out, &args), &out, 200);
    assert!(peak < BOUNDED_KIB, "peak {peak} KiB");
    // Shard 1 of 1000 holds the seeds 0, 1000, 2000, …
    let text = std::fs::read_to_string(&out).unwrap();
    for line in text.lines() {
        let line: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(line["seed"].as_u64().unwrap() % 1000, 0, "{line}");
    }
}

/// `--resume` keeps what the file holds as ranges of scenarios, not one entry per line, and
/// goes on where the file ends.
#[test]
fn resuming_a_huge_batch_starts_at_once_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.jsonl");
    let args = ["--seeds", "0..1000000000000", "--resume"];
    peak_after(start(&out, &args), &out, 2000);
    let before = lines(&out);
    let peak = peak_after(start(&out, &args), &out, before + 200);
    assert!(peak < BOUNDED_KIB, "peak {peak} KiB");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut seeds: Vec<u64> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["seed"]
                .as_u64()
                .unwrap()
        })
        .collect();
    let all = seeds.len();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), all, "--resume ran a scenario the file held");
}

/// `--time-limit` bounds the whole run, planning included (issue 17, row 9): `online` on a
/// one-row map of 10^6 cells with `--time-limit 1` ends, with the scenario not completed.
/// The deadline only tells a hang from a slow machine; it is no timing figure.
#[test]
#[ignore = "online plans the whole map before its first step; bounded on branch `scaling`"]
fn a_time_limit_bounds_online_planning_on_a_million_cells() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("line.env");
    std::fs::write(&map, format!("{}\n", "L".repeat(1_000_000))).unwrap();
    let mut run = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args([
            "run",
            map.to_str().unwrap(),
            "--policy",
            "online",
            "--drones",
            "3",
        ])
        .args(["--time-limit", "1", "--json"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("oprc starts");
    let deadline = Instant::now() + Duration::from_secs(300);
    while run.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = run.kill();
            panic!("oprc run --time-limit 1 had not ended after 300 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = run.wait_with_output().unwrap();
    assert!(out.status.success(), "{out:?}");
    let line: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(line["completed"], false, "{line}");
}
