//! Issue 14's scaling figures for `online`, ignored because they take many minutes:
//!
//!     cargo test --release --test it scaling:: -- --ignored --nocapture
//!
//! Clustered maps (p = 0.3, neighbour effect 0.6, border variation 20) from 128×128 to
//! 1024×1024, covered by 100 drones up to 512 and by 1 000 at 1024; one-row strips; and
//! runs with `--time-limit 1`, which should not pay for planning the whole map. Each run is
//! an `oprc run` child process, measured by `wait4` (CPU time, user + system, and peak RSS)
//! and killed after [`CAP`] so that none can hang the test. `oprc bound` on the same map is
//! measured too: `run` computes the lower bound for its result line, so that part of its
//! CPU time is not the policy's. Nothing is asserted: the figures are for reading, and
//! timed assertions do not belong in tests.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use oprc::formats::env_file;
use oprc::generate::Generator;
use oprc::world::rng::{Stream, seeded_item};

/// Longest a single measured run may take (wall time) before it is killed.
const CAP: Duration = Duration::from_secs(900);

/// What one child process cost.
struct Cost {
    cpu_seconds: f64,
    peak_rss_mb: f64,
    /// Killed at the cap.
    killed: bool,
    stdout: String,
}

/// Runs `oprc ARGS`, waiting with `wait4` for its resource usage.
fn measure(args: &[&str]) -> Cost {
    let out = tempfile::NamedTempFile::new().unwrap();
    #[expect(
        clippy::zombie_processes,
        reason = "reaped by wait4 below, which also gives its resource usage"
    )]
    let child = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(out.reopen().unwrap())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let started = Instant::now();
    let mut killed = false;
    // SAFETY: plain POSIX calls on our own child's pid, with zeroed out-parameters.
    let usage = loop {
        let mut status = 0;
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let waited = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if waited == pid {
            break usage;
        }
        assert!(waited == 0, "wait4 failed");
        if started.elapsed() > CAP && !killed {
            unsafe { libc::kill(pid, libc::SIGKILL) };
            killed = true;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
    Cost {
        cpu_seconds: seconds(usage.ru_utime) + seconds(usage.ru_stime),
        // Linux reports kilobytes.
        peak_rss_mb: usage.ru_maxrss as f64 / 1024.0,
        killed,
        stdout: std::fs::read_to_string(out.path()).unwrap_or_default(),
    }
}

/// Writes the first map of `spec` (seed 0) to `dir/name.env`; returns its path and cells.
fn write_map(dir: &Path, name: &str, spec: &str) -> (String, usize) {
    let generator = Generator::from_json(spec).unwrap();
    let env = generator
        .generate(&mut seeded_item(0, Stream::Generator, 0))
        .unwrap()
        .env;
    let path = dir.join(format!("{name}.env"));
    std::fs::write(&path, env_file::write(&env)).unwrap();
    (path.display().to_string(), env.footprint().len())
}

fn clustered(side: u32) -> String {
    format!(
        r#"{{"clustered": {{"close_probability": 0.3, "neighbor_effect": 0.6, "width": {side},
            "height": {side}, "border_variation": 20}}}}"#
    )
}

fn strip(cells: u32) -> String {
    format!(
        r#"{{"bernoulli": {{"close_probability": 0.3, "width": {cells}, "height": 1, "outline": "rectangle"}}}}"#
    )
}

#[test]
#[ignore = "many minutes in release mode; run with --ignored --nocapture"]
fn online_planning_cpu_time_per_cell() {
    let dir = tempfile::tempdir().unwrap();
    // (map, spec, drones, --time-limit)
    let cases: Vec<(String, String, u32, Option<u64>)> = vec![
        ("clustered 128".into(), clustered(128), 100, None),
        ("clustered 256".into(), clustered(256), 100, None),
        ("clustered 384".into(), clustered(384), 100, None),
        ("clustered 512".into(), clustered(512), 100, None),
        ("clustered 1024".into(), clustered(1024), 1000, None),
        ("strip 1×10000".into(), strip(10_000), 3, None),
        ("clustered 1024".into(), clustered(1024), 3, Some(1)),
        ("strip 1×100000".into(), strip(100_000), 3, Some(1)),
    ];
    println!(
        "\n| map | cells | drones | run | CPU s | µs / cell | peak RSS MB | bound CPU s | result |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|---:|---|");
    let mut cpu_of = std::collections::BTreeMap::new();
    for (name, spec, drones, time_limit) in &cases {
        let (path, cells) = write_map(dir.path(), &name.replace(['×', ' '], "-"), spec);
        let drones_arg = drones.to_string();
        let limit = time_limit.map_or("1000000000".to_string(), |t| t.to_string());
        let run = measure(&[
            "run",
            &path,
            "--policy",
            "online",
            "--drones",
            &drones_arg,
            "--time-limit",
            &limit,
            "--json",
        ]);
        let bound = measure(&["bound", &path, "--drones", &drones_arg]);
        let result = if run.killed {
            format!("killed after {} s", CAP.as_secs())
        } else {
            match serde_json::from_str::<serde_json::Value>(run.stdout.trim()) {
                Ok(line) => format!(
                    "{} at t = {}",
                    if line["completed"] == true {
                        "covered"
                    } else {
                        "stopped"
                    },
                    line["time"]
                ),
                Err(_) => "no result line".into(),
            }
        };
        let what = time_limit.map_or("full".to_string(), |t| format!("--time-limit {t}"));
        println!(
            "| {name} | {cells} | {drones} | {what} | {}{:.2} | {:.1} | {:.0} | {:.2} | {result} |",
            if run.killed { ">" } else { "" },
            run.cpu_seconds,
            run.cpu_seconds * 1e6 / cells as f64,
            run.peak_rss_mb,
            bound.cpu_seconds,
        );
        if time_limit.is_none() {
            cpu_of.insert(name.clone(), run.cpu_seconds);
        }
    }
    if let (Some(a), Some(b)) = (cpu_of.get("clustered 256"), cpu_of.get("clustered 512")) {
        println!("\nCPU growth from 256×256 to 512×512: {:.1}×", b / a);
    }
}
