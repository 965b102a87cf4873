//! The table harness of the bad-input tests: one case is files to write into a fresh
//! folder, a command line run there, the exit code and fragments its one stderr line must
//! hold; a table runs every case and reports every failing one at the end.

use std::path::Path;
use std::time::Duration;

use crate::common::{Output, run_oprc_within};

pub const DEADLINE: Duration = Duration::from_secs(60);
/// The thesis's 3×3 map with a Close centre (`examples/4.env`).
pub const FOUR: &str = "LLL\nLHL\nLLL\n";
pub const HSFP: &str = "1:Ascend 1:NE 1:Descend";
/// Exit code of a bad flag value, whether clap or the command finds it wrong.
pub const USAGE: i32 = 2;
/// Exit code of a bad file or a failed check.
pub const ERROR: i32 = 1;

impl Output {
    pub fn describe(&self) -> String {
        format!(
            "exit code {:?}\n    stdout: {:?}\n    stderr: {:?}",
            self.code, self.stdout, self.stderr
        )
    }
}

/// Runs `oprc ARGS` in `dir`; an `Err` when it does not finish within [`DEADLINE`].
pub fn run_oprc(dir: &Path, args: &[String]) -> Result<Output, String> {
    run_oprc_within(Some(dir), args, DEADLINE)
}

pub fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// One bad input: files to write into a fresh temporary folder, the command line (run in that
/// folder), the exit code and fragments stderr must contain.
pub struct Case {
    name: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    dirs: Vec<&'static str>,
    args: Vec<String>,
    code: i32,
    fragments: Vec<String>,
    /// Fragments that must appear exactly once (a message must not repeat itself).
    once: Vec<String>,
    /// Fragments stderr must not contain (a message must not blame the wrong thing).
    without: Vec<String>,
}

impl Case {
    pub fn new(name: &'static str, args: Vec<String>, code: i32, fragments: &[&str]) -> Case {
        Case {
            name,
            files: Vec::new(),
            dirs: Vec::new(),
            args,
            code,
            fragments: fragments.iter().map(|s| s.to_string()).collect(),
            once: Vec::new(),
            without: Vec::new(),
        }
    }
    pub fn file(mut self, name: &'static str, contents: impl Into<Vec<u8>>) -> Case {
        self.files.push((name, contents.into()));
        self
    }
    pub fn dir(mut self, name: &'static str) -> Case {
        self.dirs.push(name);
        self
    }
    pub fn once(mut self, fragment: &str) -> Case {
        self.once.push(fragment.to_string());
        self
    }
    pub fn without(mut self, fragment: &str) -> Case {
        self.without.push(fragment.to_string());
        self
    }
}

/// What is wrong with how `oprc` handled `case`; empty when all is well.
fn check(case: &Case) -> Vec<String> {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for (name, contents) in &case.files {
        std::fs::write(tmp.path().join(name), contents).expect("fixture written");
    }
    for name in &case.dirs {
        std::fs::create_dir_all(tmp.path().join(name)).expect("fixture folder made");
    }
    let out = match run_oprc(tmp.path(), &case.args) {
        Ok(out) => out,
        Err(e) => return vec![e],
    };
    let mut problems = Vec::new();
    match out.code {
        Some(0) => problems.push("exit code 0 for bad input".to_string()),
        Some(c) if c != case.code => {
            problems.push(format!("exit code {c}, expected {}", case.code))
        }
        Some(_) => {}
        None => problems.push("killed by a signal".to_string()),
    }
    let line = out.stderr.strip_suffix('\n').unwrap_or(&out.stderr);
    if line.trim().is_empty() {
        problems.push("stderr is empty".to_string());
    } else if line.contains('\n') {
        problems.push(format!(
            "stderr has {} lines, expected one",
            line.lines().count()
        ));
    }
    for bad in ["panicked", "RUST_BACKTRACE", "internal error"] {
        if out.stderr.contains(bad) {
            problems.push(format!("stderr mentions {bad:?}"));
        }
    }
    if !out.stdout.is_empty() {
        problems.push("stdout is not empty".to_string());
    }
    for fragment in &case.fragments {
        if !out.stderr.contains(fragment.as_str()) {
            problems.push(format!("stderr does not contain {fragment:?}"));
        }
    }
    for fragment in &case.once {
        let n = out.stderr.matches(fragment.as_str()).count();
        if n != 1 {
            problems.push(format!(
                "stderr contains {fragment:?} {n} times, expected once"
            ));
        }
    }
    for fragment in &case.without {
        if out.stderr.contains(fragment.as_str()) {
            problems.push(format!("stderr contains {fragment:?}"));
        }
    }
    if problems.is_empty() {
        return problems;
    }
    vec![format!(
        "{}: oprc {}\n    {}\n    {}",
        case.name,
        shell_words(&case.args),
        problems.join("; "),
        out.describe()
    )]
}

pub fn shell_words(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if a.is_empty() || a.contains(|c: char| c.is_whitespace() || c == '"') {
                format!("{a:?}")
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn check_all(table: &str, cases: &[Case]) {
    let mut names = std::collections::HashSet::new();
    for case in cases {
        assert!(names.insert(case.name), "case name {} twice", case.name);
    }
    let failures: Vec<String> = cases.iter().flat_map(check).collect();
    assert!(
        failures.is_empty(),
        "{} of {} {table} cases fail:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
