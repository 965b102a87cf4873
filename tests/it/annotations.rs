//! Policy annotations: what the spanning-tree policies show, how replays record them, and how
//! the scene draws them.

use std::sync::Arc;

use oprc::formats::env_file::parse;
use oprc::formats::replay::{AnnotationRecorder, Replay};
use oprc::policy::{Annotation, Policy, PolicyContext, PolicySpec, build};
use oprc::render::{Command, Layout, Point, RunInfo, ScreenOptions, Timeline, palette};
use oprc::world::{Drone, Environment, Scenario, ScenarioConfig};

/// A 4×4 map of Far cells: four whole 2×2 blocks.
const SQUARE: &str = "LLLL\nLLLL\nLLLL\nLLLL";

fn env(text: &str) -> Arc<Environment> {
    Arc::new(parse(text).unwrap())
}

fn config(drones: u32) -> ScenarioConfig {
    ScenarioConfig {
        drones,
        ..ScenarioConfig::default()
    }
}

fn policy(name: &str, drones: u32) -> Box<dyn Policy> {
    build(&PolicySpec::named(name), &PolicyContext { drones, seed: 0 }).unwrap()
}

/// Runs `name` as `oprc run --annotations` does and records the replay.
fn annotated_replay(text: &str, name: &str, drones: u32) -> Replay {
    let env = env(text);
    let config = config(drones);
    let mut scenario = Scenario::new(Arc::clone(&env), policy(name, drones), &config).unwrap();
    let mut recorder = AnnotationRecorder::default();
    while !scenario.is_over() {
        let t = scenario.time();
        scenario.advance();
        recorder.observe(t, scenario.policy().annotations());
    }
    let (outcome, _) = scenario.finish();
    let mut replay = Replay::record(&env, &config, PolicySpec::named(name), &outcome);
    replay.annotations = recorder.into_entries();
    replay
}

/// The spanning tree of SQUARE from (0, 0): the blocks' centres are the corners (1, 1), (3, 1),
/// (1, 3) and (3, 3); North–South edges are preferred, so the tree is a U open at the top.
fn square_tree() -> Annotation {
    Annotation::Edges {
        pairs: vec![((1, 1), (3, 1)), ((1, 1), (1, 3)), ((3, 1), (3, 3))],
    }
}

#[test]
fn mstc_shows_the_tree_and_each_drones_half_of_the_loop() {
    let r = annotated_replay(SQUARE, "mstc", 2);
    // Counter-clockwise around the U from (0, 0): East along the bottom, up the right arm,
    // down its inside, up the left arm's inside and down the left edge. The 15 cells after
    // the start split 8 + 7, the second half flown from its end nearer the start.
    let first = &r.annotations[0];
    assert_eq!(first.t, 0);
    assert_eq!(
        first.items,
        vec![
            square_tree(),
            Annotation::Path {
                drone: Drone(1),
                cells: vec![
                    (0, 0),
                    (1, 0),
                    (2, 0),
                    (3, 0),
                    (3, 1),
                    (3, 2),
                    (3, 3),
                    (2, 3),
                    (2, 2)
                ],
            },
            Annotation::Path {
                drone: Drone(2),
                cells: vec![
                    (0, 0),
                    (0, 1),
                    (0, 2),
                    (0, 3),
                    (1, 3),
                    (1, 2),
                    (1, 1),
                    (2, 1)
                ],
            },
        ]
    );
    // One move later each path has lost its first cell; at the end only drone 1 has cells
    // left, and the tree stays throughout.
    assert_eq!(r.annotations[1].t, 10);
    let Annotation::Path { cells, .. } = &r.annotations[1].items[1] else {
        panic!("a path");
    };
    assert_eq!(cells[..2], [(1, 0), (2, 0)]);
    let last = r.annotations.last().unwrap();
    assert_eq!(
        (last.t, last.items.clone()),
        (
            70,
            vec![
                square_tree(),
                Annotation::Path {
                    drone: Drone(1),
                    cells: vec![(2, 3), (2, 2)],
                },
            ]
        )
    );
    assert_eq!(
        r.annotations.len(),
        8,
        "one entry per decision (each changes the paths)"
    );
    assert_eq!(r.result.time, 80);
}

#[test]
fn annotations_survive_a_replay_file_and_are_in_force_until_the_next() {
    let r = annotated_replay(SQUARE, "mstc", 2);
    let json = r.to_json();
    // The tree and the paths are written once; later entries name the tree by its index in
    // the entry before and each path as that entry's path less its first cell.
    assert_eq!(json.matches("\"Edges\"").count(), 1);
    assert_eq!(json.matches("\"Path\"").count(), 2);
    assert!(
        json.contains("{\"t\":10,\"items\":[0,[1,1],[2,1]]}"),
        "{json}"
    );
    let back = Replay::from_json(&json).unwrap();
    assert_eq!(back, r);
    assert!(back.verify().unwrap().is_empty());

    let timeline = Timeline::new(&back).unwrap();
    assert_eq!(*timeline.frame_at(0).annotations, r.annotations[0].items);
    assert_eq!(*timeline.frame_at(15).annotations, r.annotations[1].items);
    assert_eq!(*timeline.frame_at(80).annotations, r.annotations[7].items);

    // Without them there is no field at all, and nothing is drawn.
    let mut plain = r.clone();
    plain.annotations.clear();
    assert!(!plain.to_json().contains("annotations"));
    assert!(
        Timeline::new(&plain)
            .unwrap()
            .frame_at(5)
            .annotations
            .is_empty()
    );
}

#[test]
fn a_file_keeping_an_item_that_was_not_there_is_refused() {
    let r = annotated_replay(SQUARE, "mstc", 2);
    let json = r
        .to_json()
        .replacen("{\"t\":10,\"items\":[0,", "{\"t\":10,\"items\":[7,", 1);
    let err = Replay::from_json(&json).unwrap_err().to_string();
    assert!(
        err.contains("the entry at t = 10 keeps item 7, but the entry before has 3"),
        "{err}"
    );
    let json = r.to_json().replacen(
        "{\"t\":10,\"items\":[0,[1,1]",
        "{\"t\":10,\"items\":[0,[1,20]",
        1,
    );
    let err = Replay::from_json(&json).unwrap_err().to_string();
    assert!(
        err.contains("takes item 1 less 20 cells, but that item has fewer cells or none"),
        "{err}"
    );
}

/// The knowledge map's commands of the picture of `frame`'s replay at time 0, with or
/// without the annotations.
fn knowledge_commands(r: &Replay, layout: &Layout, annotations: bool) -> Vec<Command> {
    let timeline = Timeline::new(r).unwrap();
    let info = RunInfo::of_replay(r, &timeline, "square");
    let options = ScreenOptions {
        annotations,
        ..ScreenOptions::default()
    };
    let screen = oprc::render::screen::of_timelines(layout, &[(&timeline, &info)], &options);
    screen.scene.commands[screen.map_commands[1].clone()].to_vec()
}

/// The lines drawn in `color`, as (from, to) pairs.
fn lines_in(commands: &[Command], color: oprc::render::Color) -> Vec<(Point, Point)> {
    commands
        .iter()
        .filter_map(|c| match c {
            Command::Line {
                from, to, color: k, ..
            } if *k == color => Some((*from, *to)),
            _ => None,
        })
        .collect()
}

#[test]
fn the_scene_draws_paths_through_cell_centres_and_tree_edges_through_block_centres() {
    assert_eq!(
        oprc::render::map::straight_runs(&[(0, 0), (1, 0), (2, 0), (1, 0), (1, 2), (1, 4), (2, 5)]),
        [
            ((0, 0), (2, 0)),
            ((2, 0), (1, 0)),
            ((1, 0), (1, 4)),
            ((1, 4), (2, 5))
        ]
    );
    let r = annotated_replay(SQUARE, "mstc", 2);
    let layout = Layout::new(640, 360);
    let known = layout.maps(parse(SQUARE).unwrap().grid())[1];
    let on = knowledge_commands(&r, &layout, true);
    let off = knowledge_commands(&r, &layout, false);
    // What the annotations add: the lines in `color` drawn with them and not without.
    let added = |color| {
        let without = lines_in(&off, color);
        lines_in(&on, color)
            .into_iter()
            .filter(|l| !without.contains(l))
            .collect::<Vec<_>>()
    };
    let centre = |(x, y): (i32, i32)| known.to_pixel(x as f32, y as f32);
    // Drone 1's route (0, 0) … (3, 0) … (3, 3), (2, 3), (2, 2): one line per straight run.
    let runs = [
        ((0, 0), (3, 0)),
        ((3, 0), (3, 3)),
        ((3, 3), (2, 3)),
        ((2, 3), (2, 2)),
    ];
    let expected: Vec<(Point, Point)> = runs.iter().map(|&(a, b)| (centre(a), centre(b))).collect();
    assert_eq!(added(palette::drone_color(Drone(1))), expected);
    // Drone 2's: (0, 0) … (0, 3), (1, 3) … (1, 1), (2, 1).
    assert_eq!(added(palette::drone_color(Drone(2))).len(), 4);
    // The tree edges and the paths' dark casings. Corner (1, 1) is where cells (0, 0),
    // (1, 0), (0, 1) and (1, 1) meet.
    let dark = added(palette::INK);
    assert_eq!(dark.len(), 3 + 4 + 4);
    let corner = known.to_pixel(0.5, 0.5);
    assert!(
        dark.contains(&(corner, known.to_pixel(2.5, 0.5))),
        "{dark:?}"
    );
    assert_eq!(on.len(), off.len() + 2 * (4 + 4) + 3);
}

#[test]
fn territories_are_tinted_cells_under_the_lines() {
    // lsp with two drones on SQUARE: two territories of the sweep order, one per drone.
    let r = annotated_replay(SQUARE, "lsp", 2);
    let first = &r.annotations[0].items;
    let cells: Vec<usize> = first
        .iter()
        .map(|a| match a {
            Annotation::Territory { cells, .. } => cells.len(),
            other => panic!("lsp shows territories, not {other:?}"),
        })
        .collect();
    // The sweep goes up column 0, down 1, up 2, down 3. The start is seen at deployment, so
    // after the first decision 15 cells are left, shared out by balanced work: drone 1 has
    // the first two columns and the foot of the third, drone 2 the rest.
    assert_eq!(cells, vec![8, 7]);
    assert_eq!(
        first[1],
        Annotation::Territory {
            drone: Drone(2),
            cells: vec![(2, 1), (2, 2), (2, 3), (3, 3), (3, 2), (3, 1), (3, 0)],
        }
    );
    let layout = Layout::new(640, 360);
    let on = knowledge_commands(&r, &layout, true);
    // One see-through image tints every territory cell in its drone's colour.
    let c = palette::drone_color(Drone(1));
    let tint = [c.r, c.g, c.b, palette::TERRITORY_ALPHA];
    let images: Vec<&oprc::render::CellImage> = on
        .iter()
        .filter_map(|c| match c {
            Command::Image { image, .. } if !image.opaque => Some(&**image),
            _ => None,
        })
        .collect();
    assert_eq!(images.len(), 1);
    let image = images[0];
    let tinted = image.rgba.chunks_exact(4).filter(|p| *p == tint).count();
    assert_eq!(tinted, cells[0]);
    let Annotation::Territory { cells: own, .. } = &first[0] else {
        unreachable!()
    };
    // Row 0 of the image is the north row: (x, y) is at row height - 1 - y.
    let (x, y) = own[0];
    let i = 4 * ((image.height as usize - 1 - y as usize) * image.width as usize + x as usize);
    assert_eq!(image.rgba[i..i + 4], tint);
    // Cells this large show the territory's border too, in its colour.
    let border = on
        .iter()
        .filter(|cmd| matches!(cmd, Command::Line { color, .. } if *color == c))
        .count();
    assert!(border > 0);
}

fn oprc(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(args)
        .output()
        .expect("oprc starts")
}

#[test]
fn run_records_them_and_export_draws_them_only_when_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let map = tmp.path().join("square.env");
    std::fs::write(&map, SQUARE).unwrap();
    let replay = tmp.path().join("r.json");
    let (map_s, replay_s) = (map.to_str().unwrap(), replay.to_str().unwrap());
    let run = [
        "run", map_s, "--policy", "mstc", "--drones", "2", "--replay", replay_s,
    ];
    let out = oprc(&[&run[..], &["--annotations"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recorded = oprc::formats::replay::read(&replay).unwrap();
    let mut expected = annotated_replay(SQUARE, "mstc", 2);
    expected.map = Some("square".to_string());
    assert_eq!(recorded, expected);

    let layout = Layout::new(640, 360);
    let known = layout.maps(parse(SQUARE).unwrap().grid())[1];
    let pixel_at = |dir: &str, x: f32, y: f32| {
        let png = std::fs::read(tmp.path().join(dir).join("frame_000000.png")).unwrap();
        let image = oprc::render::decode_png(&png).unwrap();
        let p = known.to_pixel(x, y);
        image.pixel(p.x as u32, p.y as u32).unwrap()
    };
    for (dir, flag) in [("on", Some("--annotations")), ("off", None)] {
        let out_dir = tmp.path().join(dir);
        let mut args = vec!["export", replay_s, "--out", out_dir.to_str().unwrap()];
        args.extend(["--to", "0", "--width", "640", "--height", "360"]);
        args.extend(flag);
        let out = oprc(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // Halfway from (1, 0) to (2, 0): drone 1's path. At (1.5, 0.5), between the centres of
    // the two southern blocks: a tree edge.
    assert_eq!(pixel_at("on", 1.5, 0.0), palette::drone_color(Drone(1)));
    assert_eq!(pixel_at("on", 1.5, 0.5), palette::INK);
    assert_ne!(pixel_at("off", 1.5, 0.0), palette::drone_color(Drone(1)));
    assert_ne!(pixel_at("off", 1.5, 0.5), palette::INK);

    // Recording them needs a replay to record them in.
    let out = oprc(&["run", map_s, "--policy", "mstc", "--annotations"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--replay"), "{err}");
}

/// The cells of all `items`, which must be territories (`territory`) or else paths.
fn cells_of(items: &[Annotation], territory: bool) -> Vec<oprc::world::Position> {
    items
        .iter()
        .flat_map(|a| match (a, territory) {
            (Annotation::Territory { cells, .. }, true)
            | (Annotation::Path { cells, .. }, false) => cells.clone(),
            _ => panic!(
                "only {} here: {a:?}",
                if territory { "territories" } else { "paths" }
            ),
        })
        .collect()
}

/// `online` on a sparse map (testMixed55: 1133 cells, 234 Close) shows, while the drones
/// scan, each live drone's rows still to cover as its territory: at the first decision the
/// three territories are a partition of the footprint. Once every row is scanned it shows
/// each drone's share of the Close cells left as its tour: three shares, Close cells only,
/// each cell in one tour, and the cells left only ever fewer.
#[test]
fn online_shows_its_territories_then_the_shared_close_tours() {
    let text = std::fs::read_to_string("environments/oprc_env/nominal/testMixed55.env")
        .expect("a bundled nominal map");
    let env = env(&text);
    let close: std::collections::BTreeSet<_> = env
        .patches()
        .filter(|(_, p)| p.0 == oprc::world::DetailReq::Close)
        .map(|(q, _)| q)
        .collect();
    let mut scenario = Scenario::new(Arc::clone(&env), policy("online", 3), &config(3)).unwrap();
    scenario.advance();
    let first = scenario.policy().annotations();
    let mut cells = cells_of(&first, true);
    assert_eq!(first.len(), 3);
    cells.sort_unstable();
    assert_eq!(cells, env.footprint().positions().to_vec());
    let mut left = Vec::new();
    while !scenario.is_over() {
        scenario.advance();
        let items = scenario.policy().annotations();
        if items
            .iter()
            .any(|a| matches!(a, Annotation::Territory { .. }))
        {
            continue;
        }
        let mut toured = cells_of(&items, false);
        if left.is_empty() {
            assert_eq!(items.len(), 3, "each drone has a share");
        }
        assert!(toured.iter().all(|q| close.contains(q)));
        let n = toured.len();
        toured.sort_unstable();
        toured.dedup();
        assert_eq!(toured.len(), n, "a cell in two tours");
        assert!(left.last().is_none_or(|&before| n <= before));
        left.push(n);
    }
    // The shares begin with most of the Close cells still to cover and end with a few at
    // most: the last decision's tours may still hold cells a drone covers on its way to its
    // last target, with no decision after.
    assert!(left.first().is_some_and(|&n| n > 100), "{left:?}");
    assert!(left.last().is_some_and(|&n| n <= 3), "{left:?}");
}
