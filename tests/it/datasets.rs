//! The oprc_env dataset files (`environments/oprc_env`; docs/env-format.md): every
//! one parses and round-trips through `write`, every one but `nominal/testMixed6.env` is valid
//! from its default start, and that one is refused — by the library and by `oprc run` — with
//! the number of unreachable cells, never a hang or a panic.

use std::path::{Path, PathBuf};
use std::time::Duration;

use oprc::formats::env_file::{parse, write};
use oprc::world::EnvError;

use crate::common::{Output, run_oprc_within};

/// The one dataset file that is not 8-connected (its README: 14 of 500 cells unreachable).
const DISCONNECTED: &str = "nominal/testMixed6.env";
const SUBDIRS: [&str; 3] = ["examples", "nominal", "generated"];
const DEADLINE: Duration = Duration::from_secs(60);

fn dataset_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env");
    assert!(
        root.is_dir(),
        "the bundled datasets {} are missing",
        root.display()
    );
    root
}

fn collect_env_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list dataset folder {}: {e}", dir.display()));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("cannot list dataset folder {}: {e}", dir.display()))
            .path();
        if path.is_dir() {
            collect_env_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "env") {
            out.push(path);
        }
    }
}

/// Every `.env` file under examples/, nominal/ and generated/, as (name relative to the
/// dataset root with `/` separators, full path), sorted by name.
fn dataset_files() -> Vec<(String, PathBuf)> {
    let root = dataset_root();
    let mut all = Vec::new();
    for sub in SUBDIRS {
        let dir = root.join(sub);
        assert!(
            dir.is_dir(),
            "dataset folder {} is missing (expected {SUBDIRS:?} under {})",
            dir.display(),
            root.display()
        );
        let mut files = Vec::new();
        collect_env_files(&dir, &mut files);
        assert!(!files.is_empty(), "no .env file under {}", dir.display());
        all.extend(files);
    }
    let mut named: Vec<(String, PathBuf)> = all
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).expect("under the dataset root");
            let name = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            (name, p)
        })
        .collect();
    named.sort();
    named
}

fn read_text(path: &Path) -> String {
    let bytes =
        std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    String::from_utf8(bytes).unwrap_or_else(|e| panic!("{} is not UTF-8: {e}", path.display()))
}

#[test]
fn dataset_has_the_expected_files() {
    let files = dataset_files();
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    let nominal = names.iter().filter(|n| n.starts_with("nominal/")).count();
    assert_eq!(nominal, 100, "nominal/ should hold 100 maps");
    for expected in [
        "examples/4.env",
        "examples/11.env",
        "examples/13.env",
        "examples/14.env",
        DISCONNECTED,
    ] {
        assert!(names.contains(&expected), "{expected} is missing");
    }
}

#[test]
fn every_dataset_file_parses_and_round_trips() {
    let mut failures = Vec::new();
    let files = dataset_files();
    for (name, path) in &files {
        let text = read_text(path);
        let env = match parse(&text) {
            Ok(env) => env,
            Err(e) => {
                failures.push(format!("{name}: does not parse: {e}"));
                continue;
            }
        };
        let written = write(&env);
        let again = match parse(&written) {
            Ok(again) => again,
            Err(e) => {
                failures.push(format!("{name}: write(env) does not parse: {e}"));
                continue;
            }
        };
        if write(&again) != written {
            failures.push(format!(
                "{name}: write(parse(write(env))) differs from write(env)"
            ));
        }
        if env.grid().origin() == (0, 0) && again != env {
            failures.push(format!("{name}: parse(write(env)) != env (origin (0, 0))"));
        }
        if again.footprint().len() != env.footprint().len()
            || again.close_count() != env.close_count()
        {
            failures.push(format!(
                "{name}: write/parse changed the counts: {} cells, {} Close -> {} cells, {} Close",
                env.footprint().len(),
                env.close_count(),
                again.footprint().len(),
                again.close_count()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} dataset files fail:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn every_dataset_file_but_one_is_valid_from_its_default_start() {
    let mut failures = Vec::new();
    let files = dataset_files();
    for (name, path) in &files {
        let env = parse(&read_text(path)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let start = env.footprint().default_start();
        let result = env.validate(start);
        if name == DISCONNECTED {
            match result {
                Err(EnvError::Disconnected {
                    unreachable: 14,
                    cells: 500,
                    start: s,
                }) if s == start => {}
                other => failures.push(format!(
                    "{name}: expected Disconnected {{ unreachable: 14, cells: 500, start: \
                     {start:?} }}, got {other:?}"
                )),
            }
        } else if let Err(e) = result {
            failures.push(format!("{name}: invalid from {start:?}: {e}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} dataset files fail:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

/// Runs `oprc` with `args`, failing the test if it takes longer than [`DEADLINE`] (it is
/// killed then).
fn run_oprc(args: &[&str]) -> Output {
    run_oprc_within(None, args, DEADLINE).unwrap_or_else(|e| panic!("oprc {args:?}: {e}"))
}

#[test]
fn oprc_run_refuses_the_disconnected_dataset_file() {
    let path = dataset_root().join(DISCONNECTED);
    let path = path.to_str().expect("a UTF-8 path");
    let out = run_oprc(&["run", path]);
    let described = format!(
        "oprc run {path}: exit {:?}\nstdout: {:?}\nstderr: {:?}",
        out.code, out.stdout, out.stderr
    );
    assert!(
        out.code.is_some_and(|c| c != 0),
        "expected a non-zero exit\n{described}"
    );
    let line = out.stderr.strip_suffix('\n').unwrap_or(&out.stderr);
    assert!(
        !line.trim().is_empty() && !line.contains('\n'),
        "expected one line on stderr\n{described}"
    );
    for bad in ["panicked", "RUST_BACKTRACE", "internal error"] {
        assert!(!line.contains(bad), "stderr mentions {bad:?}\n{described}");
    }
    assert!(
        line.contains("14") && line.contains("not connected"),
        "stderr should name the 14 unreachable cells and say the map is not connected\n\
         {described}"
    );
    assert!(
        out.stdout.is_empty(),
        "expected nothing on stdout\n{described}"
    );
}
