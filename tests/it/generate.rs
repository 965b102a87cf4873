//! Environment generation (docs/generator-spec.md): footprints, holes, Bernoulli and clustered
//! fills, mixtures, determinism, and the oprc_env mixture against oprc_env's own maps.

use std::path::Path;
use std::process::Command;

use oprc::formats::env_file;
use oprc::generate::stats::{DatasetStats, MapStats};
use oprc::generate::{Generator, Mask, hole, random_footprint};
use oprc::world::rng::{Stream, seeded_item, uniform_below};

const OPRC: &str = env!("CARGO_BIN_EXE_oprc");

fn spec(json: &str) -> Generator {
    Generator::from_json(json).expect("test spec is valid")
}

fn draw_stats(generator: &Generator, seed: u64, count: u64) -> Vec<MapStats> {
    (0..count)
        .map(|i| {
            let made = generator
                .generate(&mut seeded_item(seed, Stream::Generator, i))
                .expect("generates");
            MapStats::of(&made.env)
        })
        .collect()
}

/// Row extents (min x, max x) of a mask, per y.
fn rows(mask: &Mask, height: i32) -> Vec<Option<(i32, i32)>> {
    (0..height)
        .map(|y| {
            let xs: Vec<i32> = mask.positions().filter(|p| p.1 == y).map(|p| p.0).collect();
            Some((*xs.first()?, *xs.last()?))
        })
        .collect()
}

/// Footprints stay in their box, every row is an interval, and each border point is within
/// `border_variation` of the unperturbed quadrilateral (drawn from the same seed, whose
/// corner draws come first).
#[test]
fn footprints_stay_in_the_box_and_their_border_within_the_variation() {
    for i in 0..200 {
        let (w, h, v) = (5 + (i % 40) as u32, 3 + (i % 23) as u32, (i % 7) as u32);
        let quad = random_footprint(&mut seeded_item(9, Stream::Generator, i), w, h, 0);
        let mask = random_footprint(&mut seeded_item(9, Stream::Generator, i), w, h, v);
        assert!(
            mask.positions()
                .all(|(x, y)| x >= 0 && y >= 0 && x < w as i32 && y < h as i32)
        );
        for (y, (a, b)) in rows(&quad, h as i32)
            .into_iter()
            .zip(rows(&mask, h as i32))
            .enumerate()
        {
            let ((qa, qb), (ma, mb)) = (a.expect("row"), b.expect("row"));
            let row_len = mask.positions().filter(|p| p.1 == y as i32).count() as i32;
            assert_eq!(row_len, mb - ma + 1, "row {y} is an interval");
            assert!(
                (ma - qa).abs() <= v as i32 && (mb - qb).abs() <= v as i32,
                "map {i} row {y}"
            );
        }
    }
}

/// Holes only remove cells that were off the border, and never disconnect the map.
#[test]
fn holes_never_touch_the_border_and_never_disconnect_the_map() {
    let mut cut = 0;
    for i in 0..300 {
        let mut rng = seeded_item(4, Stream::Generator, i);
        let before = random_footprint(&mut rng, 30, 30, 2);
        if !before.is_connected() {
            continue;
        }
        let mut after = before.clone();
        for _ in 0..4 {
            let cells: Vec<_> = after.positions().collect();
            let centre = cells[uniform_below(&mut rng, cells.len() as u64) as usize];
            hole(&mut after, centre, 4);
        }
        for p in before.positions().filter(|&p| !after.contains(p)) {
            assert!(
                !before.is_border(p),
                "map {i}: the hole took border cell {p:?}"
            );
            cut += 1;
        }
        assert!(after.is_connected(), "map {i} stays connected");
    }
    assert!(cut > 1000, "the test cut real holes ({cut} cells)");
}

/// Over 100 maps the Close fraction is within 3 standard errors of p.
#[test]
fn bernoulli_close_fraction_matches_p_within_three_standard_errors() {
    for p in [0.1, 0.5, 0.8] {
        let generator = spec(&format!(
            r#"{{"bernoulli": {{"close_probability": {p}, "width": 50, "height": 50, "border_variation": 6}}}}"#
        ));
        let maps = draw_stats(&generator, 7, 100);
        let cells: f64 = maps.iter().map(|m| m.cells as f64).sum();
        let close: f64 = maps.iter().map(|m| m.close_fraction * m.cells as f64).sum();
        let se = (p * (1.0 - p) / cells).sqrt();
        let observed = close / cells;
        assert!(
            (observed - p).abs() < 3.0 * se,
            "p = {p}: observed {observed}, se {se}"
        );
    }
}

/// At the same p, clustered maps have far more neighbour pairs that agree.
/// Measured with these seeds: mean agreement Bernoulli 0.579, clustered 0.864 (margin 0.285).
#[test]
fn clustered_maps_agree_with_their_neighbours_more_than_bernoulli_maps() {
    let bernoulli = spec(
        r#"{"bernoulli": {"close_probability": 0.3, "width": 40, "height": 40, "border_variation": 2}}"#,
    );
    let clustered = spec(
        r#"{"clustered": {"close_probability": 0.3, "neighbor_effect": 0.5, "width": 40, "height": 40, "border_variation": 2}}"#,
    );
    let b = DatasetStats::of(&draw_stats(&bernoulli, 1, 100)).unwrap();
    let c = DatasetStats::of(&draw_stats(&clustered, 1, 100)).unwrap();
    assert!(
        c.agreement.mean > b.agreement.mean + 0.15,
        "clustered {} vs Bernoulli {}",
        c.agreement.mean,
        b.agreement.mean
    );
}

/// A mixture picks its branches in proportion to their weights (chi-square, 2 degrees of
/// freedom, 0.1 % critical value 13.8), and nested mixtures record their path.
#[test]
fn a_mixture_picks_branches_in_proportion_to_their_weights() {
    let leaf = r#"{"bernoulli": {"close_probability": 0.5, "width": 3, "height": 3}}"#;
    let generator = spec(&format!(
        r#"{{"mixture": [{{"weight": 30, "generator": {leaf}}}, {{"weight": 30, "generator": {leaf}}},
            {{"weight": 40, "generator": {{"mixture": [{{"weight": 1, "generator": {leaf}}}, {{"weight": 0, "generator": {leaf}}}]}}}}]}}"#
    ));
    let n = 6000;
    let mut counts = [0u32; 3];
    for i in 0..n {
        let made = generator
            .generate(&mut seeded_item(3, Stream::Generator, i))
            .unwrap();
        counts[made.branch[0]] += 1;
        if made.branch[0] == 2 {
            assert_eq!(made.branch, vec![2, 0], "a zero weight is never picked");
        } else {
            assert_eq!(made.branch.len(), 1);
        }
    }
    let expected = [0.3, 0.3, 0.4].map(|w| w * n as f64);
    let chi2: f64 = counts
        .iter()
        .zip(expected)
        .map(|(&c, e)| (c as f64 - e).powi(2) / e)
        .sum();
    assert!(chi2 < 13.8, "chi-square {chi2} for {counts:?}");
}

fn generate(out: &Path, spec: &str, count: &str, seed: &str, jobs: &str) {
    let status = Command::new(OPRC)
        .args([
            "generate", "--spec", spec, "--count", count, "--seed", seed, "--jobs", jobs,
        ])
        .arg("--out")
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success());
}

fn folder_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// The same spec and seed give byte-identical folders, with one job or two.
#[test]
fn generation_is_byte_identical_for_a_seed_whatever_the_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let spec = format!(
        "{}/environments/specs/small-mixed.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    generate(&a, &spec, "300", "5", "1");
    generate(&b, &spec, "300", "5", "2");
    generate(&c, &spec, "300", "6", "2");
    let bytes = folder_bytes(&a);
    assert_eq!(bytes.len(), 301, "300 maps and the manifest");
    assert_eq!(bytes[0].0, "manifest.json");
    assert_eq!(bytes[1].0, "map-0000.env");
    assert_eq!(bytes, folder_bytes(&b));
    assert_ne!(bytes, folder_bytes(&c));
    let manifest: serde_json::Value = serde_json::from_slice(&bytes[0].1).unwrap();
    assert_eq!(manifest["seed"], 5);
    assert_eq!(manifest["maps"].as_array().unwrap().len(), 300);
    assert_eq!(manifest["maps"][0]["file"], "map-0000.env");
    for (name, text) in &bytes[1..] {
        let env = env_file::parse(std::str::from_utf8(text).unwrap()).unwrap();
        assert!(
            env.validate(env.footprint().default_start()).is_ok(),
            "{name} is valid"
        );
    }
}

/// oprc_env's mixture spec gives statistics close to oprc_env's own 100 nominal maps:
/// medians of cells and Close fraction within 15 %.
#[test]
fn the_oprc_env_mixture_matches_the_nominal_dataset() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/environments/specs/oprc-env-nominal.json"))
        .unwrap();
    let ours = DatasetStats::of(&draw_stats(&spec(&text), 0, 400)).unwrap();
    let nominal_dir = format!("{root}/environments/oprc_env/nominal");
    let theirs: Vec<MapStats> = std::fs::read_dir(&nominal_dir)
        .expect("the shared datasets are needed next to the crate")
        .map(|e| MapStats::of(&env_file::read(&e.unwrap().path()).unwrap()))
        .collect();
    let theirs = DatasetStats::of(&theirs).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 0.15 * b;
    assert!(
        close(ours.cells.median, theirs.cells.median),
        "cells {} vs {}",
        ours.cells.median,
        theirs.cells.median
    );
    assert!(
        close(ours.close_fraction.median, theirs.close_fraction.median),
        "Close fraction {} vs {}",
        ours.close_fraction.median,
        theirs.close_fraction.median
    );
}

/// Bad specs and flags: one line on stderr naming the JSON path of the bad field, exit ≠ 0.
#[test]
fn bad_specs_are_refused_with_the_path_of_the_bad_field() {
    let leaf = |p: &str, w: &str| {
        format!(r#"{{"bernoulli": {{"close_probability": {p}, "width": {w}, "height": 5}}}}"#)
    };
    let cases = [
        (
            r#"{"perlin": {"scale": 3}}"#.to_string(),
            "unknown variant `perlin`",
        ),
        (
            leaf("1.5", "5"),
            "bernoulli.close_probability: 1.5 is not a probability",
        ),
        (
            leaf("-0.1", "5"),
            "bernoulli.close_probability: -0.1 is not a probability",
        ),
        (leaf("0.5", "0"), "bernoulli.width: 0 is not a side length"),
        (leaf("0.5", "-3"), "bernoulli.width"),
        (
            format!(
                r#"{{"mixture": [{{"weight": 1, "generator": {}}}]}}"#,
                leaf("0.5", "0")
            ),
            "mixture[0].generator.bernoulli.width: 0 is not a side length",
        ),
        (
            format!(
                r#"{{"mixture": [{{"weight": 0, "generator": {}}}]}}"#,
                leaf("0.5", "5")
            ),
            "mixture: every weight is 0",
        ),
        (
            format!(
                r#"{{"mixture": [{{"weight": -2, "generator": {}}}]}}"#,
                leaf("0.5", "5")
            ),
            "mixture[0].weight: -2 is not a weight",
        ),
        (
            r#"{"mixture": []}"#.to_string(),
            "mixture: a mixture needs at least one branch",
        ),
        (
            r#"{"clustered": {"close_probability": 0.2, "width": 5, "height": 5}}"#.to_string(),
            "missing field `neighbor_effect`",
        ),
        (
            r#"{"bernoulli": {"close_probability": 0.2, "width": 5, "height": 5, "colour": 1}}"#
                .to_string(),
            "bernoulli.colour: unknown field `colour`",
        ),
        (
            r#"{"bernoulli": {"close_probability": 0.2, "wid"#.to_string(),
            "EOF while parsing",
        ),
        ("[1, 2]".to_string(), "expected"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, expected)) in cases.iter().enumerate() {
        let spec = dir.path().join(format!("spec{i}.json"));
        std::fs::write(&spec, text).unwrap();
        let out = Command::new(OPRC)
            .args(["generate", "--count", "3", "--spec"])
            .arg(&spec)
            .arg("--out")
            .arg(dir.path().join(format!("out{i}")))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{text}: {stderr}");
        assert!(
            stderr.contains(expected),
            "{text}: expected {expected:?} in {stderr}"
        );
        assert!(
            !dir.path().join(format!("out{i}")).exists(),
            "nothing written for {text}"
        );
    }
}

/// Every count in a spec has a maximum (issue 17, row 10: `holes: {count: 1000000000}` ran
/// with no output for minutes): over it, the spec is refused naming the field; at it, maps
/// are drawn.
#[test]
fn every_count_in_a_spec_has_a_maximum() {
    use oprc::generate::{MAX_HOLES, MAX_SIDE};
    let leaf = |variation: u32, count: u32, radius: u32| {
        format!(
            r#"{{"clustered": {{"close_probability": 0.2, "neighbor_effect": 0.1, "width": 30,
                "height": 20, "border_variation": {variation},
                "holes": {{"count": {count}, "max_radius": {radius}}}}}}}"#
        )
    };
    let over = [
        (
            leaf(0, 1_000_000_000, 1),
            "clustered.holes.count: 1000000000 is out of range (from 0 to 1000)",
        ),
        (
            leaf(0, 1, u32::MAX),
            "clustered.holes.max_radius: 4294967295 is out of range (from 0 to 10000)",
        ),
        (
            leaf(MAX_SIDE + 1, 1, 1),
            "clustered.border_variation: 10001 is out of range (from 0 to 10000)",
        ),
    ];
    for (text, expected) in over {
        assert_eq!(
            Generator::from_json(&text).unwrap_err().to_string(),
            expected
        );
    }
    let at_most = Generator::from_json(&leaf(MAX_SIDE, MAX_HOLES, MAX_SIDE)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    std::fs::write(&spec, serde_json::to_string(&at_most).unwrap()).unwrap();
    let out = Command::new(OPRC)
        .args(["generate", "--count", "2", "--spec"])
        .arg(&spec)
        .arg("--out")
        .arg(dir.path().join("maps"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    assert!(dir.path().join("maps/map-0001.env").exists());
}

/// A folder that already holds files is refused unless --force; a missing spec is named.
#[test]
fn generate_refuses_an_occupied_folder_and_a_missing_spec() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("old.env"), "H\n").unwrap();
    let spec = format!(
        "{}/environments/specs/small-mixed.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = |extra: &[&str], spec: &str| {
        Command::new(OPRC)
            .args(["generate", "--count", "2", "--spec", spec])
            .arg("--out")
            .arg(dir.path())
            .args(extra)
            .output()
            .unwrap()
    };
    let refused = run(&[], &spec);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("is not empty"));
    assert!(run(&["--force"], &spec).status.success());
    assert!(dir.path().join("map-0001.env").exists());
    let missing = run(&["--force"], "/no/such/spec.json");
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("cannot read spec /no/such/spec.json")
    );
}
