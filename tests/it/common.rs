//! Helpers shared by the integration tests that run the `oprc` binary.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What one run of `oprc` printed and how it exited.
pub struct Output {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `oprc ARGS` (in `dir` when given) and collects its output; an `Err` when it cannot be
/// started or does not finish within `deadline` (it is killed then, so a hang fails the test
/// instead of stalling the suite). Backtraces are switched off: stderr is asserted on.
pub fn run_oprc_within(
    dir: Option<&Path>,
    args: &[impl AsRef<std::ffi::OsStr>],
    deadline: Duration,
) -> Result<Output, String> {
    let mut command = Command::new(env!("CARGO_BIN_EXE_oprc"));
    command
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(dir) = dir {
        command.current_dir(dir);
    }
    let mut child = command
        .spawn()
        .map_err(|e| format!("cannot start oprc: {e}"))?;
    // Read both pipes while waiting: a child filling one pipe would otherwise block forever.
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            String::from_utf8_lossy(&bytes).into_owned()
        })
    };
    let stdout = drain(Box::new(child.stdout.take().expect("piped stdout")));
    let stderr = drain(Box::new(child.stderr.take().expect("piped stderr")));
    let started = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if started.elapsed() > deadline => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("did not finish within {deadline:?}: killed"));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(e) => return Err(format!("cannot wait for oprc: {e}")),
        }
    };
    Ok(Output {
        code: status.code(),
        stdout: stdout.join().expect("stdout reader"),
        stderr: stderr.join().expect("stderr reader"),
    })
}

/// A small tmpfs mounted on a temporary folder, to fill a disk on purpose; unmounted when
/// dropped. Mounting needs root (CAP_SYS_ADMIN): elsewhere [`Tmpfs::mount`] gives `None` and
/// the test says it was skipped.
pub struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    pub fn mount(bytes: u64) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().ok()?;
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !mounted {
            eprintln!("skipped: cannot mount a tmpfs (not root?)");
            return None;
        }
        Some(Tmpfs { dir })
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Writes to `path` the replay of High Sweep First on the thesis's 3×3 map (34 steps, the
/// `script` policy), which several tests edit or draw.
pub fn record_hsfp_replay(path: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(["run", "environments/thesis-fig3-1-3x3.env"])
        .args(["--script", "1:Ascend 1:NE 1:Descend", "--replay"])
        .arg(path)
        .output()
        .expect("oprc runs");
    assert!(out.status.success(), "{out:?}");
}

/// That `out` is a failure with exit code `code` and one line on stderr holding `fragment`,
/// and no panic.
pub fn assert_one_line_error(out: &std::process::Output, code: i32, fragment: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(fragment), "{fragment:?} not in: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("internal error"),
        "{stderr}"
    );
}
