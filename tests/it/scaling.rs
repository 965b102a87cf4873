//! Issue 14's scaling figures for `online`, ignored because they take many minutes:
//!
//!     cargo test --release --test it scaling:: -- --ignored --nocapture
//!
//! Clustered maps (p = 0.3, neighbour effect 0.6, border variation 20) from 128×128 to
//! 1024×1024, covered by 100 drones up to 512 and by 1 000 at 1024; one-row strips; and
//! runs with `--time-limit 1`, which should not pay for planning the whole map. Each run is
//! an `oprc run` child process, measured by `wait4` (CPU time, user + system, and peak RSS)
//! and killed past [`CPU_CAP_SECONDS`] of CPU or [`WALL_CAP`], so that none can hang the
//! test. `oprc bound` on the same map is measured too: `run` computes the lower bound for its
//! result line, so that part of its CPU time is not the policy's. `OPRC_SCALING=512` runs
//! only the cases whose name holds that text. Nothing is asserted: the figures are for
//! reading, and timed assertions do not belong in tests.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use oprc::formats::env_file;
use oprc::generate::Generator;
use oprc::world::rng::{Stream, seeded_item};

/// CPU time a single measured run may use before it is killed (read from `/proc` where there
/// is one; elsewhere the wall-time cap alone holds).
const CPU_CAP_SECONDS: f64 = 600.0;
/// Wall time a single measured run may take before it is killed, whatever its CPU time: on a
/// shared machine a run gets a fraction of a core.
const WALL_CAP: Duration = Duration::from_secs(3600);

/// What one child process cost.
struct Cost {
    cpu_seconds: f64,
    peak_rss_mb: f64,
    /// Killed at the cap.
    killed: bool,
    stdout: String,
}

/// CPU seconds (user + system) a running process has used so far, from `/proc/PID/stat`.
fn cpu_so_far(pid: libc::pid_t) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name, which is in brackets and may hold spaces.
    let fields: Vec<&str> = stat[stat.rfind(')')? + 2..].split(' ').collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let per_second = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    Some(ticks / per_second)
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
        let over_cpu = cpu_so_far(pid).is_some_and(|cpu| cpu > CPU_CAP_SECONDS);
        if (over_cpu || started.elapsed() > WALL_CAP) && !killed {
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
    let only = std::env::var("OPRC_SCALING").unwrap_or_default();
    for (name, spec, drones, time_limit) in cases.iter().filter(|c| c.0.contains(&only)) {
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
            format!("killed at {:.0} s of CPU", run.cpu_seconds)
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
