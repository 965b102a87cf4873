//! The composed picture without a window (issue 18): each map stays in its panel at any
//! zoom and pan, zoom is linked across maps, every drone has its own colour, every colour a
//! map uses has a legend entry, the header holds the replay's fields, and the layout follows
//! the map's shape.

use std::collections::BTreeSet;
use std::sync::Arc;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::render::legend::sample;
use oprc::render::{
    Color, Command, Layout, Point, RunInfo, Scene, Screen, ScreenOptions, Timeline, Trails,
    palette, screen,
};
use oprc::viewer::{Input, Session, ViewerState};
use oprc::world::{Drone, Failure, Scenario, ScenarioConfig};

fn record(env_text: &str, policy: &str, config: &ScenarioConfig) -> Replay {
    let env = env_file::parse(env_text).unwrap();
    let spec = PolicySpec::named(policy);
    let ctx = PolicyContext::new(config.drones, config.seed);
    let policy = build(&spec, &ctx).unwrap();
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, config)
        .unwrap()
        .run();
    Replay::record(&env, config, spec, &outcome)
}

fn mixed1() -> String {
    std::fs::read_to_string("environments/oprc_env/nominal/testMixed1.env").unwrap()
}

/// testMixed1 with three random drones, drone 2 failing at 300.
fn mixed1_with_a_failure() -> Replay {
    let config = ScenarioConfig {
        drones: 3,
        scheduled_failures: vec![Failure {
            t: 300,
            drone: Drone(2),
        }],
        time_limit: 1500,
        ..ScenarioConfig::default()
    };
    record(&mixed1(), "random", &config)
}

/// A `w × h` map of Far cells with a Close one in seven.
fn rectangle(w: usize, h: usize) -> String {
    let mut text = String::new();
    for y in 0..h {
        for x in 0..w {
            text.push(if (x * 3 + y * 5) % 7 == 0 { 'H' } else { 'L' });
        }
        text.push('\n');
    }
    text
}

fn picture(replay: &Replay, layout: &Layout, options: &ScreenOptions) -> Screen {
    let timeline = Timeline::new(replay).unwrap();
    let info = RunInfo::of_replay(replay, &timeline, "map");
    screen::of_timelines(layout, &[(&timeline, &info)], options)
}

#[test]
fn nothing_a_map_draws_falls_outside_its_panel_at_any_zoom_and_pan() {
    let replay = mixed1_with_a_failure();
    let options = ScreenOptions {
        time: 700,
        selected: Some((0, Drone(2))),
        trails: Trails::All,
        hover: Some(Point::new(500.0, 300.0)),
        ..ScreenOptions::default()
    };
    let mut checked = 0;
    for zoom in [0.25, 1.0, 2.5, 9.0, 40.0] {
        for pan in [
            (0.0, 0.0),
            (180.0, -90.0),
            (-900.0, 400.0),
            (3000.0, 3000.0),
        ] {
            let mut layout = Layout::new(1280, 720);
            layout.zoom = zoom;
            layout.pan = Point::new(pan.0, pan.1);
            let screen = picture(&replay, &layout, &options);
            for (panel, range) in screen.regions.panels.iter().zip(&screen.map_commands) {
                for c in &screen.scene.commands[range.clone()] {
                    assert!(
                        panel.encloses(&c.bounds()),
                        "zoom {zoom} pan {pan:?}: {c:?} leaves {panel:?}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 2000, "{checked}");
}

#[test]
fn zoom_is_linked_the_cell_under_the_cursor_stays_and_is_the_same_in_every_map() {
    let a = mixed1_with_a_failure();
    let b = record(
        &mixed1(),
        "random",
        &ScenarioConfig {
            drones: 2,
            time_limit: 900,
            ..ScenarioConfig::default()
        },
    );
    let mut s = ViewerState::compare(
        Session::from_replay(&a).unwrap(),
        Session::from_replay(&b).unwrap(),
        1280,
        720,
    );
    let mut cursor = s.regions().panels[1].center();
    cursor.x += 37.0;
    cursor.y -= 21.0;
    for clicks in [1.0, 1.0, 2.0, -1.0, 3.0] {
        let before = s.regions();
        let cell = before.maps[1].cell_at(cursor);
        assert!(cell.is_some());
        s.update(&[Input::Wheel { clicks, at: cursor }], 0.0);
        let after = s.regions();
        assert_eq!(
            after.maps[1].cell_at(cursor),
            cell,
            "zoom {}",
            s.layout.zoom
        );
        // The same place in the other panels shows the same cell.
        for (k, map) in after.maps.iter().enumerate() {
            let p = Point::new(
                cursor.x - after.panels[1].x + after.panels[k].x,
                cursor.y - after.panels[1].y + after.panels[k].y,
            );
            assert_eq!(map.cell_at(p), cell, "panel {k}");
        }
    }
    assert!(s.layout.zoom > 3.0);
    s.update(&[Input::Fit], 0.0);
    assert_eq!(s.layout.zoom, 1.0);
}

/// The colours painted by the icons of `screen`'s knowledge map that are drone colours.
fn icon_colours(screen: &Screen) -> BTreeSet<Color> {
    let drones: BTreeSet<Color> = palette::DRONE_COLORS.iter().copied().collect();
    screen.scene.commands[screen.map_commands[1].clone()]
        .iter()
        .filter_map(|c| match c {
            Command::Circle { color, .. } => Some(*color),
            _ => None,
        })
        .filter(|c| drones.contains(c))
        .collect()
}

#[test]
fn twenty_drones_get_twenty_distinct_colours_on_the_map_and_in_the_table() {
    let config = ScenarioConfig {
        drones: 20,
        time_limit: 400,
        ..ScenarioConfig::default()
    };
    let replay = record(&rectangle(40, 40), "random", &config);
    let layout = Layout::new(1280, 720);
    let colours: BTreeSet<Color> = (1..=20).map(|d| palette::drone_color(Drone(d))).collect();
    assert_eq!(colours.len(), 20);
    // At 400 steps the random drones are apart: every one draws its own icon.
    let timeline = Timeline::new(&replay).unwrap();
    let frame = timeline.frame_at(400);
    let mut spots: Vec<_> = frame.drones.iter().map(|d| d.drawn_at(0.0)).collect();
    spots.sort_by(|a, b| a.partial_cmp(b).unwrap());
    spots.dedup();
    let options = ScreenOptions {
        time: 400,
        ..ScreenOptions::default()
    };
    let screen = picture(&replay, &layout, &options);
    assert_eq!(icon_colours(&screen).len(), spots.len());
    assert!(spots.len() >= 15, "{} spots", spots.len());
    // At deployment they share the start: one icon, a count of 20.
    let start = picture(&replay, &layout, &ScreenOptions::default());
    assert_eq!(icon_colours(&start).len(), 1);
    assert!(start.scene.texts().contains(&"×20".to_string()));
    // The drone table gives each its colour (in a window tall enough for 20 rows).
    let tall = picture(&replay, &Layout::new(1280, 1600), &ScreenOptions::default());
    let table: BTreeSet<Color> = tall
        .scene
        .commands
        .iter()
        .filter_map(|c| match c {
            Command::Rect { color, .. } if colours.contains(color) => Some(*color),
            _ => None,
        })
        .collect();
    assert_eq!(table, colours);
}

/// Every colour the legend's samples paint (drone marks drawn in `drone`'s colour).
fn legend_colours(screen: &Screen, drones: &[Color]) -> BTreeSet<[u8; 3]> {
    let mut scratch = Scene::new(16, 16, palette::PANEL);
    for &mark in &screen.marks {
        for &d in drones {
            sample(
                &mut scratch,
                mark,
                oprc::render::Rect::new(0.0, 0.0, 16.0, 16.0),
                d,
            );
        }
    }
    scratch
        .commands
        .iter()
        .filter_map(|c| c.color())
        .map(|c| [c.r, c.g, c.b])
        .collect()
}

/// Every colour a map paints, image pixels included.
fn map_colours(screen: &Screen) -> BTreeSet<[u8; 3]> {
    let mut out = BTreeSet::new();
    for range in &screen.map_commands {
        for c in &screen.scene.commands[range.clone()] {
            match c {
                Command::Image { image, .. } => out.extend(
                    image
                        .rgba
                        .chunks_exact(4)
                        .filter(|p| p[3] > 0)
                        .map(|p| [p[0], p[1], p[2]]),
                ),
                other => {
                    let c = other.color().unwrap();
                    out.insert([c.r, c.g, c.b]);
                }
            }
        }
    }
    out
}

#[test]
fn every_colour_a_map_uses_has_a_legend_entry_and_every_entry_is_shown() {
    let failure = mixed1_with_a_failure();
    let annotated = {
        let text = "LLLL\nLHHL\nLLLL\nLLLL\n";
        let env = env_file::parse(text).unwrap();
        let config = ScenarioConfig {
            drones: 2,
            ..ScenarioConfig::default()
        };
        let spec = PolicySpec::named("mstc");
        let policy = build(&spec, &PolicyContext::new(2, 0)).unwrap();
        let mut scenario = Scenario::new(Arc::new(env.clone()), policy, &config).unwrap();
        let mut recorder = oprc::formats::replay::AnnotationRecorder::default();
        while !scenario.is_over() {
            let t = scenario.time();
            scenario.advance();
            recorder.observe(t, oprc::policy::Policy::annotations(scenario.policy()));
        }
        let (outcome, _) = scenario.run();
        let mut r = Replay::record(&env, &config, spec, &outcome);
        r.annotations = recorder.into_entries();
        r
    };
    let cases: Vec<(&Replay, ScreenOptions)> = vec![
        (
            &failure,
            ScreenOptions {
                time: 900,
                selected: Some((0, Drone(1))),
                trails: Trails::All,
                ..ScreenOptions::default()
            },
        ),
        (
            &annotated,
            ScreenOptions {
                time: 0,
                annotations: true,
                ..ScreenOptions::default()
            },
        ),
        (&failure, ScreenOptions::default()),
    ];
    let layout = Layout::new(1280, 720);
    for (replay, options) in cases {
        let screen = picture(replay, &layout, &options);
        // Drone colours are explained by the drone table, one row each.
        let drones: Vec<Color> = (1..=replay.drones)
            .map(|d| palette::drone_color(Drone(d)))
            .collect();
        let mut known = legend_colours(&screen, &drones);
        known.insert([palette::PANEL.r, palette::PANEL.g, palette::PANEL.b]);
        // Tints and trails are their drone's colour, see-through.
        known.extend(drones.iter().map(|c| [c.r, c.g, c.b]));
        let used = map_colours(&screen);
        let unexplained: Vec<_> = used.difference(&known).collect();
        assert!(
            unexplained.is_empty(),
            "no legend entry for {unexplained:?}"
        );
        let shown = screen.scene.texts();
        for mark in &screen.marks {
            assert!(
                shown.iter().any(|t| t == mark.label()),
                "{mark:?} has no entry"
            );
        }
    }
}

#[test]
fn the_header_holds_the_replays_fields() {
    let mut replay = mixed1_with_a_failure();
    replay.map = Some("testMixed1".to_string());
    replay.policy.params.insert("k".into(), 3.into());
    let screen = picture(&replay, &Layout::new(1280, 720), &ScreenOptions::default());
    let shown = screen.scene.texts();
    let header = &shown[..]
        .iter()
        .find(|t| t.starts_with("random(k=3)"))
        .expect("the run's line");
    for field in [
        "3 drones",
        "seed 0",
        "dropout 0",
        "not completed by t = 1500",
        "lower bound ",
    ] {
        assert!(header.contains(field), "{field} missing from {header}");
    }
    assert!(
        shown
            .iter()
            .any(|t| t.starts_with("testMixed1 · 51×51, 1276 cells")),
        "{shown:?}"
    );
    // A completed run gives its ratio to the bound.
    let hsfp = {
        let mut spec = PolicySpec::named("script");
        spec.params
            .insert("script".into(), "1:Ascend 1:NE 1:Descend".into());
        let env =
            env_file::parse(include_str!("../../environments/thesis-fig3-1-3x3.env")).unwrap();
        let policy = build(&spec, &PolicyContext::new(1, 0)).unwrap();
        let config = ScenarioConfig::default();
        let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
            .unwrap()
            .run();
        Replay::record(&env, &config, spec, &outcome)
    };
    let shown = picture(&hsfp, &Layout::new(1280, 720), &ScreenOptions::default())
        .scene
        .texts();
    assert!(
        shown
            .iter()
            .any(|t| t.ends_with("completed at t = 34 · lower bound 24 · ratio 1.417")),
        "{shown:?}"
    );
}

#[test]
fn the_layout_stacks_a_wide_strip_and_puts_a_tall_one_side_by_side() {
    let layout = Layout::new(1280, 720);
    let wide = env_file::parse(&rectangle(120, 8)).unwrap();
    let r = layout.regions(wide.grid(), 2, 1);
    assert_eq!(r.panels[0].x, r.panels[1].x, "stacked");
    assert!(r.panels[1].y > r.panels[0].bottom());
    // Stacked gives the strip larger cells than side by side would.
    let side_by_side = (r.panels[0].w / 2.0) / 121.0;
    assert!(r.maps[0].cell > side_by_side * 1.5, "{}", r.maps[0].cell);
    let tall = env_file::parse(&rectangle(8, 120)).unwrap();
    let r = layout.regions(tall.grid(), 2, 1);
    assert_eq!(r.panels[0].y, r.panels[1].y, "side by side");
    // Text grows with the picture: 4K draws it three times as large as 720p.
    assert_eq!(Layout::new(3840, 2160).ui(), 3.0);
    assert_eq!(layout.ui(), 1.0);
}

#[test]
fn a_500x500_map_keeps_drones_visible_and_draws_its_cells_as_one_image() {
    let config = ScenarioConfig {
        drones: 100,
        time_limit: 60,
        ..ScenarioConfig::default()
    };
    let replay = record(&rectangle(500, 500), "random", &config);
    let options = ScreenOptions {
        time: 60,
        ..ScreenOptions::default()
    };
    let screen = picture(&replay, &Layout::new(1280, 720), &options);
    let knowledge = &screen.scene.commands[screen.map_commands[1].clone()];
    let images = knowledge
        .iter()
        .filter(|c| matches!(c, Command::Image { .. }))
        .count();
    assert_eq!(images, 1, "one image for 250 000 cells");
    assert!(knowledge.len() < 20_000, "{} commands", knowledge.len());
    // A cell is about a pixel, yet every icon is at least the minimum size.
    assert!(screen.regions.maps[1].cell < 1.5);
    let bars: Vec<f32> = knowledge
        .iter()
        .filter_map(|c| match c {
            // The icon's bars are its diagonals.
            Command::Line {
                from, to, color, ..
            } if palette::DRONE_COLORS.contains(color) && from.x != to.x && from.y != to.y => {
                Some((to.x - from.x).abs())
            }
            _ => None,
        })
        .collect();
    // (Bars of icons on the panel's edge are cut short.)
    let full = bars.iter().filter(|&&w| w >= 8.0).count();
    assert!(
        full * 10 >= bars.len() * 9,
        "{full} of {} bars span 8 px",
        bars.len()
    );
}

/// CIE L* of an sRGB colour.
fn lightness(c: [f32; 3]) -> f32 {
    let lin = |v: f32| {
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let y = 0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2]);
    if y > 0.008856 {
        116.0 * y.cbrt() - 16.0
    } else {
        903.3 * y
    }
}

/// `c` as seen with a full dichromacy (Machado, Oliveira and Fernandes 2009, severity 1,
/// applied to linear RGB), as sRGB in [0, 1].
fn simulate(c: Color, m: &[[f32; 3]; 3]) -> [f32; 3] {
    let to_lin = |v: u8| {
        let v = v as f32 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let to_srgb = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        if v <= 0.0031308 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        }
    };
    let l = [to_lin(c.r), to_lin(c.g), to_lin(c.b)];
    let mut out = [0.0; 3];
    for (i, row) in m.iter().enumerate() {
        out[i] = to_srgb(row[0] * l[0] + row[1] * l[1] + row[2] * l[2]);
    }
    out
}

#[test]
fn close_far_and_unseen_differ_in_lightness_for_every_kind_of_colour_blindness() {
    let normal = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let protan = [
        [0.152286, 1.052583, -0.204868],
        [0.114503, 0.786281, 0.099216],
        [-0.003882, -0.048116, 1.051998],
    ];
    let deutan = [
        [0.367322, 0.860646, -0.227968],
        [0.280085, 0.672501, 0.047413],
        [-0.011820, 0.042940, 0.968881],
    ];
    let tritan = [
        [1.255528, -0.076749, -0.178779],
        [-0.078411, 0.930809, 0.147602],
        [0.004733, 0.691367, 0.303900],
    ];
    for (name, m) in [
        ("normal", normal),
        ("protan", protan),
        ("deutan", deutan),
        ("tritan", tritan),
    ] {
        let l = |c| lightness(simulate(c, &m));
        let (close, unseen, far) = (l(palette::CLOSE), l(palette::UNSEEN), l(palette::FAR));
        assert!(
            unseen - close > 15.0,
            "{name}: Close {close:.0} vs Unseen {unseen:.0}"
        );
        assert!(
            far - unseen > 15.0,
            "{name}: Unseen {unseen:.0} vs Far {far:.0}"
        );
        assert!(100.0 - far > 5.0, "{name}: Far {far:.0} vs out of bounds");
    }
}

#[test]
fn exported_frames_time_line_marks_the_failure_in_the_drones_colour() {
    let replay = mixed1_with_a_failure();
    let screen = picture(&replay, &Layout::new(1280, 720), &ScreenOptions::default());
    let bar = screen.timeline.expect("a time line");
    let failure_x = bar.x + bar.w * 300.0 / 1500.0;
    let marker = screen.scene.commands.iter().any(|c| match c {
        Command::Triangle { points, color } => {
            *color == palette::drone_color(Drone(2)) && (points[2].x - failure_x).abs() < 1.0
        }
        _ => false,
    });
    assert!(marker);
    // The axis is labelled in round steps up to the end.
    let shown = screen.scene.texts();
    for t in ["0", "500", "1000", "1500"] {
        assert!(shown.contains(&t.to_string()), "{t} missing");
    }
}
