//! The map-family generator kinds (warehouse, building, rows, linear, coast; the spec is in
//! docs/generator-spec.md): every map valid and reproducible from its seed, each kind shaped
//! like what it claims to be, start regions and noise doing what they say, and every count
//! in a spec held under its maximum.

use std::collections::HashSet;
use std::time::Duration;

use oprc::generate::Generator;
use oprc::world::rng::{Stream, seeded_item};
use oprc::world::{DetailReq, Environment, Position};

use crate::common::run_oprc_within;

fn spec(json: &str) -> Generator {
    Generator::from_json(json).unwrap_or_else(|e| panic!("{json}: {e}"))
}

fn draw(generator: &Generator, seed: u64, index: u64) -> Environment {
    generator
        .generate(&mut seeded_item(seed, Stream::Generator, index))
        .expect("generates")
        .env
}

fn close(env: &Environment, p: Position) -> bool {
    env.patch(p)
        .is_some_and(|patch| patch.0 == DetailReq::Close)
}

fn close_fraction(env: &Environment) -> f64 {
    env.close_count() as f64 / env.footprint().len() as f64
}

/// Every kind at every size, its fields at their extremes too, gives connected maps inside
/// their box (the generator's own check is not trusted: each map is validated here), and the
/// same map for the same seed.
#[test]
fn every_kind_gives_valid_reproducible_maps_at_every_size() {
    let kinds = [
        r#""warehouse": {}"#,
        r#""warehouse": {"rack_depth": 1, "aisle_width": 1, "cross_aisle_width": 1, "face_depth": 3, "length_jitter": 9}"#,
        r#""building": {}"#,
        r#""building": {"min_room": 1, "max_room": 1, "door_width": 1, "corridor_probability": 1}"#,
        r#""building": {"wall_thickness": 3, "min_room": 2, "max_room": 5, "loop_probability": 1}"#,
        r#""rows": {"angle_jitter": 180, "spacing": 0.5, "offset_jitter": 5}"#,
        r#""rows": {"segment_length": 3, "segment_gap": 1, "missing_probability": 0.5, "headland": 2}"#,
        r#""linear": {"bands": 100, "band_width": 0.1, "meander": 30, "wavelength": 1}"#,
        r#""linear": {}"#,
        r#""coast": {"islands": 50, "island_radius": 100, "roughness": 1}"#,
        r#""coast": {"close_fraction": 1, "angle": -360}"#,
    ];
    let outlines = [
        r#""outline": "rectangle""#,
        r#""outline": "quadrilateral", "border_variation": 2, "holes": {"count": 3, "max_radius": 2}"#,
        r#""start_region": {"detail": "far", "radius": 2}"#,
    ];
    for kind in kinds {
        for outline in outlines {
            for (w, h) in [(1, 1), (2, 5), (7, 3), (13, 17), (45, 30)] {
                let (name, fields) = kind.split_once(": {").unwrap();
                let fields = fields.trim_end_matches('}');
                let comma = if fields.is_empty() { "" } else { ", " };
                let json = format!(
                    r#"{{{name}: {{{fields}{comma}{outline}, "width": {w}, "height": {h}}}}}"#
                );
                let generator = spec(&json);
                for i in 0..4 {
                    let env = draw(&generator, 1, i);
                    let start = env.footprint().default_start();
                    assert!(env.validate(start).is_ok(), "{json} map {i} is connected");
                    assert!(
                        env.footprint()
                            .positions()
                            .iter()
                            .all(|&(x, y)| (0..w).contains(&x) && (0..h).contains(&y)),
                        "{json} map {i} stays in its box"
                    );
                    assert!(env == draw(&generator, 1, i), "{json} map {i} reproduces");
                }
            }
        }
    }
}

/// With its defaults, each kind draws varied maps: 8 seeds give at least 6 different ones.
#[test]
fn each_kind_varies_from_seed_to_seed_with_its_defaults() {
    for kind in ["warehouse", "building", "rows", "linear", "coast"] {
        let generator = spec(&format!(r#"{{"{kind}": {{"width": 60, "height": 60}}}}"#));
        let mut maps: Vec<Environment> = Vec::new();
        for seed in 0..8 {
            let env = draw(&generator, seed, 0);
            if !maps.contains(&env) {
                maps.push(env);
            }
        }
        assert!(
            maps.len() >= 6,
            "{kind}: {} different maps of 8",
            maps.len()
        );
    }
}

/// Runs of `value` along a line of cells (lengths only).
fn runs(line: impl Iterator<Item = bool>, value: bool) -> Vec<usize> {
    let mut out = Vec::new();
    let mut run = 0;
    for v in line.chain(std::iter::once(!value)) {
        if v == value {
            run += 1;
        } else if run > 0 {
            out.push(run);
            run = 0;
        }
    }
    out
}

/// A horizontal warehouse: the cells out of bounds are racks (runs of `rack_length` along x,
/// `rack_depth` along y), and the Close cells are exactly the aisle cells in front of a
/// rack's long faces; turned vertical, the same with the axes swapped.
#[test]
fn warehouse_racks_are_out_of_bounds_and_exactly_their_faces_are_close() {
    for vertical in [false, true] {
        let orientation = if vertical { "vertical" } else { "horizontal" };
        let generator = spec(&format!(
            r#"{{"warehouse": {{"orientation": "{orientation}", "rack_depth": 2, "rack_length": 7,
                "aisle_width": 3, "face_depth": 1, "face_probability": 1, "width": 61, "height": 47}}}}"#
        ));
        let env = draw(&generator, 0, 0);
        // In the rack frame x runs along the racks.
        let (along, across) = if vertical { (47, 61) } else { (61, 47) };
        let at = |x: i32, y: i32| if vertical { (y, x) } else { (x, y) };
        let inside = |x: i32, y: i32| env.patch(at(x, y)).is_some();
        let mut racks = 0;
        for y in 0..across {
            let lengths = runs((0..along).map(|x| inside(x, y)), false);
            assert!(
                lengths.iter().all(|&l| l == 7),
                "{orientation} row {y}: {lengths:?}"
            );
            racks += lengths.len();
        }
        for x in 0..along {
            let depths = runs((0..across).map(|y| inside(x, y)), false);
            assert!(
                depths.iter().all(|&d| d == 2),
                "{orientation} column {x}: {depths:?}"
            );
        }
        assert!(racks > 20, "{orientation}: {racks} rack rows");
        for y in 0..across {
            for x in 0..along {
                if !inside(x, y) {
                    continue;
                }
                let face = (y > 0 && !inside(x, y - 1)) || (y + 1 < across && !inside(x, y + 1));
                assert_eq!(
                    close(&env, at(x, y)),
                    face,
                    "{orientation} cell {:?}",
                    at(x, y)
                );
            }
        }
    }
}

/// A building is rooms between walls: with every room Close throughout, the few Far cells
/// left are doors and corridors, each beside a wall; with Close bands along the walls only,
/// every Close cell is beside a wall or the map's edge and room middles stay Far.
#[test]
fn building_walls_are_out_of_bounds_and_close_cells_follow_the_rooms() {
    let beside_wall = |env: &Environment, (x, y): Position| {
        (-1..=1).any(|dx| (-1..=1).any(|dy| env.patch((x + dx, y + dy)).is_none()))
    };
    let all_close = spec(
        r#"{"building": {"close_room_probability": 1, "corridor_probability": 0, "width": 60, "height": 50}}"#,
    );
    let banded = spec(
        r#"{"building": {"close_room_probability": 0, "wall_band_probability": 1, "wall_band": 1,
            "corridor_probability": 0, "min_room": 5, "width": 60, "height": 50}}"#,
    );
    for i in 0..5 {
        let env = draw(&all_close, 3, i);
        let walls = 60 * 50 - env.footprint().len();
        assert!(walls > 200, "map {i}: {walls} wall cells");
        let far: Vec<Position> = env
            .patches()
            .filter(|(_, p)| p.0 == DetailReq::Far)
            .map(|(p, _)| p)
            .collect();
        assert!(
            !far.is_empty() && far.len() < env.footprint().len() / 10,
            "map {i}: {} doors",
            far.len()
        );
        assert!(
            far.iter().all(|&p| beside_wall(&env, p)),
            "map {i}: Far cells are doors"
        );

        let env = draw(&banded, 3, i);
        let (mut middles, mut bands) = (0, 0);
        for (p, patch) in env.patches() {
            if patch.0 == DetailReq::Close {
                assert!(
                    beside_wall(&env, p),
                    "map {i}: Close cell {p:?} is along a wall"
                );
                bands += 1;
            } else if !beside_wall(&env, p) {
                middles += 1;
            }
        }
        assert!(
            bands > 300 && middles > 300,
            "map {i}: {bands} band cells, {middles} middles"
        );
    }
}

/// Rows at 0° with spacing 4 and width 1: every column has one Close cell in each 4, evenly
/// spaced; at 90° the same along the rows; at any angle the Close share is width / spacing.
/// Segments of 10 with gaps of 2 break each row into runs of at most 10.
#[test]
fn rows_are_evenly_spaced_stripes_at_their_angle() {
    for (angle, vertical) in [(0, false), (90, true)] {
        let env = draw(
            &spec(&format!(
                r#"{{"rows": {{"angle": {angle}, "angle_jitter": 0, "width": 40, "height": 40}}}}"#
            )),
            5,
            0,
        );
        for a in 0..40 {
            let line: Vec<i32> = (0..40)
                .filter(|&b| close(&env, if vertical { (b, a) } else { (a, b) }))
                .collect();
            assert_eq!(line.len(), 10, "{angle}°: line {a} holds {line:?}");
            assert!(
                line.windows(2).all(|w| w[1] - w[0] == 4),
                "{angle}°: {line:?}"
            );
        }
    }
    let generator = spec(
        r#"{"rows": {"angle_jitter": 90, "row_width": 1.5, "spacing": 5, "width": 150, "height": 150}}"#,
    );
    let shares: Vec<f64> = (0..8)
        .map(|i| close_fraction(&draw(&generator, 5, i)))
        .collect();
    let mean = shares.iter().sum::<f64>() / shares.len() as f64;
    // Near 0° or 90° a map's rows all cut the lattice alike, so one map may be off by more.
    assert!(
        (mean - 0.3).abs() < 0.02,
        "mean Close share {mean} of {shares:?}"
    );
    assert!(shares.iter().all(|s| (s - 0.3).abs() < 0.1), "{shares:?}");
    let env = draw(
        &spec(
            r#"{"rows": {"angle_jitter": 0, "segment_length": 10, "segment_gap": 2, "width": 80, "height": 20}}"#,
        ),
        5,
        0,
    );
    let mut segments = 0;
    for y in 0..20 {
        let lengths = runs((0..80).map(|x| close(&env, (x, y))), true);
        assert!(lengths.iter().all(|&l| l <= 10), "row {y}: {lengths:?}");
        segments += lengths.iter().filter(|&&l| l == 10).count();
    }
    assert!(segments >= 5 * 5, "{segments} whole segments");
}

/// One straight band of width 3 at 0° is 3 Close cells in every column; meandering, it is
/// still one run per column; no bands leave the field Far.
#[test]
fn linear_bands_cross_the_field_at_their_width() {
    for meander in [0, 6] {
        let env = draw(
            &spec(&format!(
                r#"{{"linear": {{"bands": 1, "band_width": 3, "angle_jitter": 0, "meander": {meander},
                    "wavelength": 50, "width": 70, "height": 50}}}}"#
            )),
            8,
            0,
        );
        let columns: Vec<Vec<i32>> = (0..70)
            .map(|x| (0..50).filter(|&y| close(&env, (x, y))).collect())
            .collect();
        for (x, ys) in columns.iter().enumerate() {
            assert!(ys.len() <= 3, "meander {meander} column {x}: {ys:?}");
            assert!(ys.windows(2).all(|w| w[1] == w[0] + 1), "one run: {ys:?}");
        }
        if meander == 0 {
            // A straight band at 0° is the same rows in every column, 3 of them unless it
            // runs along the map's edge.
            assert!(columns.iter().all(|ys| *ys == columns[0]), "{columns:?}");
            let edge = columns[0].first() == Some(&0) || columns[0].last() == Some(&49);
            assert!(columns[0].len() == 3 || (edge && !columns[0].is_empty()));
        }
    }
    let none = draw(
        &spec(r#"{"linear": {"bands": 0, "width": 30, "height": 30}}"#),
        8,
        0,
    );
    assert_eq!(none.close_count(), 0);
}

/// A coast has exactly its Close share before islands; with a straight coastline at 0° the
/// Close side is East in every row; islands put each kind on the other side.
#[test]
fn coast_splits_the_map_at_its_close_share() {
    for fraction in [0.0, 0.3, 0.85, 1.0] {
        let env = draw(
            &spec(&format!(
                r#"{{"coast": {{"close_fraction": {fraction}, "width": 60, "height": 40}}}}"#
            )),
            2,
            0,
        );
        assert_eq!(
            env.close_count(),
            (fraction * 2400.0_f64).round() as usize,
            "{fraction}"
        );
    }
    let straight = draw(
        &spec(r#"{"coast": {"angle_jitter": 0, "roughness": 0, "width": 60, "height": 40}}"#),
        2,
        0,
    );
    for y in 0..40 {
        let line: Vec<bool> = (0..60).map(|x| close(&straight, (x, y))).collect();
        assert!(
            line.windows(2).all(|w| w[0] <= w[1]),
            "row {y}: Far, then Close"
        );
        assert!(!line[0] && line[59], "row {y}");
    }
    let islands = draw(
        &spec(
            r#"{"coast": {"angle_jitter": 0, "roughness": 0, "islands": 20, "width": 60, "height": 40}}"#,
        ),
        2,
        0,
    );
    let crossings: usize = (0..40)
        .map(|y| runs((0..60).map(|x| close(&islands, (x, y))), true).len())
        .sum();
    assert!(
        crossings > 45,
        "islands break the rows: {crossings} Close runs in 40 rows"
    );
}

/// A start region forces every cell within its radius of the default start, on any kind;
/// noise flips about its share of the cells.
#[test]
fn start_regions_and_noise_do_what_they_say() {
    for (kind, detail) in [
        (
            r#""clustered": {"close_probability": 0.9, "neighbor_effect": 0.3"#,
            "far",
        ),
        (r#""bernoulli": {"close_probability": 0.05"#, "close"),
        (r#""coast": {"close_fraction": 0.9"#, "far"),
        (r#""warehouse": {"orientation": "vertical""#, "close"),
    ] {
        let generator = spec(&format!(
            r#"{{{kind}, "width": 50, "height": 50, "start_region": {{"detail": "{detail}", "radius": 5}}}}}}"#
        ));
        for i in 0..5 {
            let env = draw(&generator, 4, i);
            let (sx, sy) = env.footprint().default_start();
            let region: Vec<Position> = env
                .footprint()
                .positions()
                .iter()
                .copied()
                .filter(|&(x, y)| (x - sx).abs().max((y - sy).abs()) <= 5)
                .collect();
            assert!(region.len() >= 6, "{kind} map {i}");
            assert!(
                region
                    .iter()
                    .all(|&p| close(&env, p) == (detail == "close")),
                "{kind} map {i}: the start region is {detail}"
            );
        }
    }
    let quiet =
        spec(r#"{"warehouse": {"orientation": "horizontal", "width": 100, "height": 100}}"#);
    let noisy = spec(
        r#"{"warehouse": {"orientation": "horizontal", "noise": 0.1, "width": 100, "height": 100}}"#,
    );
    let (a, b) = (draw(&quiet, 0, 0), draw(&noisy, 0, 0));
    assert_eq!(a.footprint(), b.footprint());
    let flipped = a
        .patches()
        .filter(|&(p, patch)| b.patch(p) != Some(patch))
        .count();
    let share = flipped as f64 / a.footprint().len() as f64;
    assert!(
        (share - 0.1).abs() < 0.015,
        "noise flipped {share} of the cells"
    );
}

/// Every count and length in a spec has a maximum and every field its range: a spec asking
/// for a billion holes (or more of anything than documented) is refused at once, with one
/// line naming the field, before any map is drawn.
#[test]
fn every_count_in_a_spec_has_a_maximum_and_is_refused_at_once_beyond_it() {
    let cases = [
        (
            r#"{"bernoulli": {"close_probability": 0.2, "width": 50, "height": 50, "holes": {"count": 1000000000, "max_radius": 3}}}"#.to_string(),
            "bernoulli.holes.count: 1000000000 is out of range (from 0 to 1000)",
        ),
        (
            r#"{"clustered": {"close_probability": 0.2, "neighbor_effect": 0.2, "width": 50, "height": 50, "holes": {"count": 3, "max_radius": 4000000000}}}"#.to_string(),
            "clustered.holes.max_radius: 4000000000 is out of range (from 0 to 10000)",
        ),
        (
            r#"{"bernoulli": {"close_probability": 0.2, "width": 10001, "height": 50}}"#.to_string(),
            "bernoulli.width: 10001 is not a side length (from 1 to 10000)",
        ),
        (
            r#"{"bernoulli": {"close_probability": 0.2, "width": 50, "height": 50, "start_region": {"detail": "far", "radius": 20000}}}"#.to_string(),
            "bernoulli.start_region.radius: 20000 is out of range (from 0 to 10000)",
        ),
        (
            r#"{"linear": {"bands": 101, "width": 50, "height": 50}}"#.to_string(),
            "linear.bands: 101 is out of range (from 0 to 100)",
        ),
        (
            r#"{"coast": {"islands": 1001, "width": 50, "height": 50}}"#.to_string(),
            "coast.islands: 1001 is out of range (from 0 to 1000)",
        ),
        (
            r#"{"coast": {"island_radius": 101, "width": 50, "height": 50}}"#.to_string(),
            "coast.island_radius: 101 is out of range (from 1 to 100)",
        ),
        (
            r#"{"warehouse": {"rack_length": 10001, "width": 50, "height": 50}}"#.to_string(),
            "warehouse.rack_length: 10001 is out of range (from 1 to 10000)",
        ),
        (
            r#"{"warehouse": {"aisle_width": 0, "width": 50, "height": 50}}"#.to_string(),
            "warehouse.aisle_width: 0 is out of range (from 1 to 10000)",
        ),
        (
            r#"{"building": {"min_room": 6, "max_room": 5, "width": 50, "height": 50}}"#.to_string(),
            "building.max_room: 5 is out of range (from 6 to 10000)",
        ),
        (
            r#"{"building": {"door_width": 99999, "width": 50, "height": 50}}"#.to_string(),
            "building.door_width: 99999 is out of range (from 1 to 10000)",
        ),
        (
            r#"{"rows": {"angle_jitter": 200, "width": 50, "height": 50}}"#.to_string(),
            "rows.angle_jitter: 200 is out of range (from 0 to 180)",
        ),
        (
            r#"{"rows": {"spacing": 2, "offset_jitter": 21, "width": 50, "height": 50}}"#.to_string(),
            "rows.offset_jitter: 21 is out of range (from 0 to 20)",
        ),
        (
            r#"{"rows": {"headland": 10001, "width": 50, "height": 50}}"#.to_string(),
            "rows.headland: 10001 is out of range (from 0 to 10000)",
        ),
        (
            r#"{"coast": {"close_fraction": 1.5, "width": 50, "height": 50}}"#.to_string(),
            "coast.close_fraction: 1.5 is not a probability (from 0 to 1)",
        ),
        (
            format!(
                r#"{{"mixture": [{}]}}"#,
                vec![r#"{"weight": 1, "generator": {"rows": {"width": 5, "height": 5}}}"#; 1001].join(",")
            ),
            "mixture: 1001 branches are more than the 1000 a mixture may have",
        ),
        (
            r#"{"mixture": [{"weight": 1, "generator": {"linear": {"bands": 500, "width": 5, "height": 5}}}]}"#.to_string(),
            "mixture[0].generator.linear.bands: 500 is out of range (from 0 to 100)",
        ),
        (
            r#"{"rows": {"spacin": 2, "width": 50, "height": 50}}"#.to_string(),
            "rows.spacin: unknown field `spacin`",
        ),
        (
            r#"{"coast": {"outline": "circle", "width": 50, "height": 50}}"#.to_string(),
            "coast.outline: unknown variant `circle`",
        ),
        (
            r#"{"bernoulli": {"close_probability": 0.2, "width": 9, "height": 9, "start_region": {"detail": "medium"}}}"#.to_string(),
            "bernoulli.start_region.detail: unknown variant `medium`",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, expected)) in cases.iter().enumerate() {
        let spec = dir.path().join(format!("spec{i}.json"));
        std::fs::write(&spec, text).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let args = [
            "generate".as_ref(),
            "--count".as_ref(),
            "2".as_ref(),
            "--spec".as_ref(),
            spec.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ];
        // The deadline only stops a hang from stalling the suite; a refusal is immediate.
        let result = run_oprc_within(None, &args, Duration::from_secs(60)).unwrap();
        assert_eq!(result.code, Some(1), "{expected}: {}", result.stderr);
        assert_eq!(
            result.stderr.trim_end().lines().count(),
            1,
            "{}",
            result.stderr
        );
        assert!(
            result.stderr.contains(expected),
            "expected {expected:?} in {}",
            result.stderr
        );
        assert!(!out.exists(), "nothing written for {expected}");
    }
}

/// A mixture of the new kinds picks among them as before and names each map's kind.
#[test]
fn mixtures_of_the_new_kinds_name_the_kind_of_each_map() {
    let generator = spec(
        r#"{"mixture": [
            {"weight": 1, "generator": {"warehouse": {"width": 30, "height": 30}}},
            {"weight": 1, "generator": {"mixture": [
                {"weight": 1, "generator": {"coast": {"width": 30, "height": 30}}},
                {"weight": 1, "generator": {"building": {"width": 30, "height": 30}}}]}}]}"#,
    );
    let mut kinds = HashSet::new();
    for i in 0..40 {
        let made = generator
            .generate(&mut seeded_item(0, Stream::Generator, i))
            .unwrap();
        let expected = match made.branch.as_slice() {
            [0] => "warehouse",
            [1, 0] => "coast",
            [1, 1] => "building",
            other => panic!("branch {other:?}"),
        };
        assert_eq!(made.kind, expected);
        kinds.insert(made.kind);
    }
    assert_eq!(kinds.len(), 3);
}

/// The example spec of docs/generator-spec.md parses and draws every structured kind.
#[test]
fn the_kinds_example_of_the_spec_doc_draws_every_structured_kind() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/generator-spec.md"
    ))
    .unwrap();
    let start = doc
        .find("```json kinds-example\n")
        .expect("the example block")
        + 22;
    let text = &doc[start..start + doc[start..].find("```").unwrap()];
    let generator = spec(text);
    let kinds: HashSet<&str> = (0..60)
        .map(|i| {
            generator
                .generate(&mut seeded_item(0, Stream::Generator, i))
                .unwrap()
                .kind
        })
        .collect();
    let expected: HashSet<&str> = ["warehouse", "building", "rows", "linear", "coast"].into();
    assert_eq!(kinds, expected);
}
