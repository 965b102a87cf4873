//! The replay viewer's headless half (issue 3): frames, timelines, scenes and the CPU
//! renderer, on the thesis's 3×3 map with High Sweep First ("1:Ascend 1:NE 1:Descend":
//! Ascend done at t = 10, NE at t = 24, Descend at t = 34) and on random replays.

use std::sync::Arc;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::policy::{HistoryPlayback, PolicyContext, PolicySpec, build};
use oprc::render::{
    Color, CpuRenderer, EventKind, Frame, Layout, MapArea, Point, RunInfo, ScreenOptions, Timeline,
    palette,
};
use oprc::world::{
    Altitude, DetailReq, Drone, Failure, PatchInfo, Position, Scenario, ScenarioConfig, Stepping,
    Time,
};

const THESIS_3X3: &str = include_str!("../../environments/thesis-fig3-1-3x3.env");
const HSFP: &str = "1:Ascend 1:NE 1:Descend";

fn record(env_text: &str, spec: PolicySpec, config: &ScenarioConfig) -> Replay {
    let env = env_file::parse(env_text).expect("test environment parses");
    let ctx = PolicyContext {
        drones: config.drones,
        seed: config.seed,
    };
    let policy = build(&spec, &ctx).expect("test policy builds");
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, config)
        .expect("test scenario is valid")
        .run();
    Replay::record(&env, config, spec, &outcome)
}

fn hsfp_replay() -> Replay {
    let mut spec = PolicySpec::named("script");
    spec.params.insert("script".into(), HSFP.into());
    record(THESIS_3X3, spec, &ScenarioConfig::default())
}

fn frame(t: Time) -> Frame {
    Timeline::new(&hsfp_replay()).unwrap().frame_at(t)
}

// ---------------------------------------------------------------- frames and timeline

#[test]
fn high_sweep_first_knows_the_2x2_around_the_start_at_10_and_everything_at_34() {
    let f = frame(10);
    assert_eq!(f.time, 10);
    let far = PatchInfo::FullyObserved(oprc::world::Patch(DetailReq::Far));
    for p in [(0, 0), (1, 0), (0, 1)] {
        assert_eq!(f.known(p), Some(far), "{p:?}");
    }
    assert_eq!(
        f.known((1, 1)),
        Some(PatchInfo::Classified(DetailReq::Close))
    );
    for p in [(2, 0), (2, 1), (2, 2), (0, 2), (1, 2)] {
        assert_eq!(f.known(p), Some(PatchInfo::Unseen), "{p:?}");
    }
    assert_eq!(f.coverage.far_observed, 3);
    assert_eq!(f.coverage.far_cells, 8);
    assert_eq!(f.coverage.close_observed, 0);
    assert_eq!(f.coverage.close_cells, 1);
    assert_eq!(f.coverage.classified, 1);
    assert_eq!(f.drones[0].position().altitude, Altitude::High);

    let end = frame(34);
    assert!(end.is_complete());
    assert_eq!(end.coverage.observed(), 9);
    assert_eq!(end.coverage.close_percent(), 100.0);
    assert_eq!(end.drones[0].position().ground, (1, 1));
    assert_eq!(end.drones[0].position().altitude, Altitude::Low);
}

#[test]
fn a_drone_in_the_middle_of_its_move_is_drawn_between_the_cells() {
    // NE commanded at t = 10 takes 14 steps: at t = 17 half of it is done.
    let f = frame(17);
    let d = f.drones[0];
    assert_eq!(d.position().ground, (0, 0));
    assert_eq!(d.progress(), 0.5);
    assert_eq!(d.drawn_at(0.0), (0.5, 0.5, 1.0));
    // Ascend commanded at t = 0: at t = 5 the drone is half way up.
    let up = frame(5).drones[0];
    assert_eq!(up.drawn_at(0.0), (0.0, 0.0, 0.5));
    assert_eq!(frame(10).drones[0].progress(), 0.0);
}

#[test]
fn the_timeline_ends_at_the_coverage_time_and_lists_decisions_and_completion() {
    let timeline = Timeline::new(&hsfp_replay()).unwrap();
    assert_eq!(timeline.end(), 34);
    assert!(timeline.completed());
    let events: Vec<(Time, EventKind)> = timeline.events().iter().map(|e| (e.t, e.kind)).collect();
    assert_eq!(
        events,
        vec![
            (0, EventKind::Decision),
            (10, EventKind::Decision),
            (24, EventKind::Decision),
            (34, EventKind::Completion)
        ]
    );
    assert_eq!(timeline.next_event(0), Some(10));
    assert_eq!(timeline.next_event(12), Some(24));
    assert_eq!(timeline.next_event(34), None);
    assert_eq!(timeline.previous_event(24), Some(10));
    assert_eq!(timeline.previous_event(0), None);
    // Past the end: the last frame.
    assert_eq!(timeline.frame_at(1000).time, 34);
}

/// Frames by stepping from 0, one step at a time, with every step visited.
fn stepped_frames(replay: &Replay) -> Vec<Frame> {
    let env = Arc::new(replay.environment().unwrap());
    let config = ScenarioConfig {
        dropout: 0.0,
        scheduled_failures: replay.failures.clone(),
        stepping: Stepping::EveryStep,
        ..replay.config()
    };
    let playback = HistoryPlayback::new(replay.history.clone());
    let mut s = Scenario::new(Arc::clone(&env), playback, &config).unwrap();
    let mut frames = Vec::new();
    loop {
        let mut f = Frame::from_world(
            s.world(),
            Arc::clone(&env),
            s.time(),
            s.failures(),
            s.decisions(),
        );
        f.apply_failures_due(&replay.failures);
        frames.push(f);
        if s.is_over() {
            return frames;
        }
        s.advance();
    }
}

fn random_replay(
    env_text: &str,
    drones: u32,
    seed: u64,
    dropout: f64,
    limit: Time,
    fail_at: Time,
) -> Replay {
    let config = ScenarioConfig {
        drones,
        seed,
        dropout,
        scheduled_failures: vec![Failure {
            t: fail_at,
            drone: Drone(drones),
        }],
        time_limit: limit,
        ..ScenarioConfig::default()
    };
    record(env_text, PolicySpec::named("random"), &config)
}

/// A small splitmix64, so the test picks its times without a dependency.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[test]
fn seeking_equals_stepping_from_zero_on_random_replays() {
    let envs = [
        THESIS_3X3.to_string(),
        include_str!("../../environments/thesis-fig2-2-half-close.env").to_string(),
        std::fs::read_to_string("environments/oprc_env/nominal/testMixed1.env").unwrap(),
    ];
    let mut rng = 7;
    let mut checked = 0;
    for (e, env) in envs.iter().enumerate() {
        for seed in 0..3 {
            let replay = random_replay(env, 1 + seed as u32 * 2, seed, 0.002, 1500, 37);
            let truth = stepped_frames(&replay);
            let end = truth.len() as Time - 1;
            for interval in [1, 7, 64, 256] {
                let timeline = Timeline::with_interval(&replay, interval).unwrap();
                assert_eq!(timeline.end(), end, "env {e} seed {seed}");
                for _ in 0..40 {
                    let t = next(&mut rng) % (end + 1);
                    let f = timeline.frame_at(t);
                    assert!(
                        f == truth[t as usize],
                        "env {e} seed {seed} interval {interval} t {t}"
                    );
                    // Backward one step, then forward again: the same frames.
                    if t > 0 {
                        assert!(timeline.frame_at(t - 1) == truth[t as usize - 1]);
                        assert!(timeline.frame_at(t) == f);
                    }
                    checked += 1;
                }
                let times: Vec<Time> = (0..=end).step_by(3).collect();
                let frames = timeline.frames_at(&times);
                for (t, f) in times.iter().zip(&frames) {
                    assert!(*f == truth[*t as usize], "frames_at, t {t}");
                }
            }
        }
    }
    assert_eq!(checked, 3 * 3 * 4 * 40);
}

#[test]
fn failed_drones_keep_their_last_position_and_failure_time() {
    let replay = random_replay(THESIS_3X3, 2, 0, 0.0, 200, 3);
    assert_eq!(
        replay.failures,
        vec![Failure {
            t: 3,
            drone: Drone(2)
        }]
    );
    let timeline = Timeline::new(&replay).unwrap();
    let before = timeline.frame_at(2);
    assert_eq!(before.drones.len(), 2);
    let after = timeline.frame_at(3);
    assert_eq!(after.drones.len(), 1);
    assert_eq!(after.failed.len(), 1);
    assert_eq!(after.failed[0].drone, Drone(2));
    assert_eq!(after.failed[0].t, 3);
    assert_eq!(after.failed[0].at, before.drones[1].position());
    assert!(
        timeline
            .events()
            .iter()
            .any(|e| e.t == 3 && e.kind == EventKind::Failure(Drone(2)))
    );
}

#[test]
fn the_record_of_who_saw_each_cell_when_matches_the_knowledge_map_at_every_time() {
    let text = std::fs::read_to_string("environments/oprc_env/nominal/testMixed1.env").unwrap();
    let replays = [
        random_replay(&text, 4, 1, 0.002, 1200, 300),
        random_replay(THESIS_3X3, 2, 0, 0.0, 200, 3),
        hsfp_replay(),
    ];
    for replay in &replays {
        let timeline = Timeline::new(replay).unwrap();
        let record = timeline.record();
        for t in (0..=timeline.end()).step_by(37).chain([timeline.end()]) {
            let f = timeline.frame_at(t);
            for (pos, known) in f.info.cells() {
                let e = record.cell(pos);
                let covered = e.covered.is_some_and(|(c, _)| c <= t);
                let classified = e.classified.is_some_and(|(c, _)| c <= t) && !covered;
                match known {
                    PatchInfo::FullyObserved(_) => assert!(covered, "{pos:?} at {t}"),
                    PatchInfo::Classified(_) => assert!(classified, "{pos:?} at {t}"),
                    PatchInfo::Unseen => assert!(!covered && !classified, "{pos:?} at {t}"),
                }
            }
            assert_eq!(record.covered_at(t), f.coverage.observed(), "t {t}");
            // Every operational moment of a drone is busy or idle, and a drone covered the
            // cells credited to it.
            let drones = replay.drones;
            let mut credited = 0;
            for d in 1..=drones {
                let track = record.drone(Drone(d)).unwrap();
                let alive = track.failed.map_or(t, |x| x.min(t));
                assert_eq!(track.busy(t) + track.idle(t), alive, "drone {d} at {t}");
                credited += track.covered_by(t);
            }
            assert_eq!(credited, f.coverage.observed(), "t {t}");
        }
    }
    // High Sweep First: drone 1 classifies the centre from High at 10 and covers it at 34.
    let timeline = Timeline::new(&hsfp_replay()).unwrap();
    let centre = timeline.record().cell((1, 1));
    assert_eq!(centre.classified, Some((10, Drone(1))));
    assert_eq!(centre.covered, Some((34, Drone(1))));
    assert_eq!(centre.first_seen(), Some((10, Drone(1))));
    let track = timeline.record().drone(Drone(1)).unwrap();
    assert_eq!(track.moves.len(), 3);
    assert_eq!((track.busy(34), track.idle(34)), (34, 0));
}

// ---------------------------------------------------------------- CPU rendering

const W: u32 = 640;
const H: u32 = 360;

fn rgb(c: Color) -> [u8; 3] {
    [c.r, c.g, c.b]
}

fn rendered(t: Time) -> (oprc::render::Image, [MapArea; 2]) {
    let replay = hsfp_replay();
    let timeline = Timeline::new(&replay).unwrap();
    let info = RunInfo::of_replay(&replay, &timeline, "3x3");
    let layout = Layout::new(W, H);
    let options = ScreenOptions {
        time: t,
        ..ScreenOptions::default()
    };
    let screen = oprc::render::screen::of_timelines(&layout, &[(&timeline, &info)], &options);
    let image = CpuRenderer::new().render(&screen.scene);
    // Through PNG and back, as `oprc export` writes it.
    let png = oprc::render::encode_png(&image);
    let maps = layout.maps(timeline.env().grid());
    (oprc::render::decode_png(&png).unwrap(), maps)
}

fn px(image: &oprc::render::Image, p: Point) -> [u8; 3] {
    rgb(image.at(p).unwrap())
}

/// A point inside a cell, at fractions of its width from its left and of its height from its
/// top (the `?` sits in the middle, the grey triangle in the upper-left half).
fn inside(map: &MapArea, p: Position, fx: f32, fy: f32) -> Point {
    let r = map.cell_rect(p);
    Point::new(r.x + r.w * fx, r.y + r.h * fy)
}

#[test]
fn rendered_frames_have_the_right_colours_at_t_0() {
    let (img, [truth, known]) = rendered(0);
    assert_eq!(
        px(&img, truth.cell_rect((1, 1)).center()),
        rgb(palette::CLOSE)
    );
    assert_eq!(
        px(&img, truth.cell_rect((2, 0)).center()),
        rgb(palette::FAR)
    );
    assert_eq!(
        px(&img, inside(&known, (2, 2), 0.1, 0.9)),
        rgb(palette::UNSEEN)
    );
    assert_eq!(
        px(&img, inside(&known, (1, 1), 0.1, 0.9)),
        rgb(palette::UNSEEN)
    );
    // The drone at (0, 0), Low: its cross in its colour in the middle, and the cell under
    // it keeps its own colour (no tint) where the icon is not.
    assert_eq!(
        px(&img, known.cell_square((0, 0)).center()),
        rgb(palette::drone_color(Drone(1)))
    );
    assert_eq!(
        px(&img, inside(&known, (0, 0), 0.5, 0.05)),
        rgb(palette::FAR)
    );
    // Out of bounds and the gap between cells are white.
    assert_eq!(
        px(&img, Point::new(known.left - 20.0, known.top + 10.0)),
        [255; 3]
    );
}

#[test]
fn a_high_drone_leaves_the_cells_it_sees_in_their_own_colours() {
    let (img, [_, known]) = rendered(10);
    for p in [(1, 0), (0, 1)] {
        assert_eq!(
            px(&img, inside(&known, p, 0.5, 0.5)),
            rgb(palette::FAR),
            "{p:?}"
        );
    }
    // Classified centre: grey half upper-left, Close half lower-right, untinted.
    assert_eq!(
        px(&img, inside(&known, (1, 1), 0.15, 0.4)),
        rgb(palette::UNSEEN)
    );
    assert_eq!(
        px(&img, inside(&known, (1, 1), 0.85, 0.6)),
        rgb(palette::CLOSE)
    );
    // Outside the High drone's 3×3 view: still Unseen.
    assert_eq!(
        px(&img, inside(&known, (2, 2), 0.1, 0.9)),
        rgb(palette::UNSEEN)
    );
    assert_eq!(
        px(&img, known.cell_square((0, 0)).center()),
        rgb(palette::drone_color(Drone(1)))
    );
}

#[test]
fn rendered_frames_show_everything_fully_observed_at_t_34() {
    let (img, [truth, known]) = rendered(34);
    for p in [(0, 0), (2, 0), (0, 2), (2, 2), (1, 2)] {
        assert_eq!(
            px(&img, known.cell_rect(p).center()),
            rgb(palette::FAR),
            "{p:?}"
        );
        assert_eq!(
            px(&img, truth.cell_rect(p).center()),
            rgb(palette::FAR),
            "{p:?}"
        );
    }
    // The Close centre, no grey half left, no tint under the Low drone.
    assert_eq!(
        px(&img, inside(&known, (1, 1), 0.5, 0.05)),
        rgb(palette::CLOSE)
    );
    assert_eq!(
        px(&img, known.cell_square((1, 1)).center()),
        rgb(palette::drone_color(Drone(1)))
    );
}

// ---------------------------------------------------------------- world::Snapshot

#[test]
fn a_scenario_resumed_from_a_snapshot_ends_as_the_uninterrupted_one_dropout_included() {
    let text = std::fs::read_to_string("environments/oprc_env/nominal/testMixed1.env").unwrap();
    let env = Arc::new(env_file::parse(&text).unwrap());
    let config = ScenarioConfig {
        drones: 6,
        seed: 3,
        dropout: 0.003,
        time_limit: 4000,
        ..ScenarioConfig::default()
    };
    let spec = PolicySpec::named("random");
    let ctx = PolicyContext { drones: 6, seed: 3 };
    let straight = Scenario::new(Arc::clone(&env), build(&spec, &ctx).unwrap(), &config)
        .unwrap()
        .run()
        .0;
    assert!(straight.failures.len() >= 3, "{:?}", straight.failures);
    let straight_replay = Replay::record(&env, &config, spec.clone(), &straight);
    // Run to t = 1234 exactly, snapshot, and go on from the snapshot with the playback of the
    // rest of the history (the random policy's own state is not in a snapshot).
    let playback = HistoryPlayback::new(straight.history.clone());
    let mut first = Scenario::new(Arc::clone(&env), playback, &config).unwrap();
    first.advance_to(1234);
    assert_eq!(first.time(), 1234);
    let rest = HistoryPlayback::starting_at(Arc::new(straight.history.clone()), 1234);
    let (resumed, _) = Scenario::resume(first.snapshot(), rest).run();
    assert_eq!(resumed.time, straight.time);
    assert_eq!(resumed.completed, straight.completed);
    assert_eq!(resumed.failures, straight.failures);
    assert_eq!(resumed.decisions, straight.decisions);
    let later: Vec<_> = straight
        .history
        .iter()
        .filter(|e| e.t >= 1234)
        .cloned()
        .collect();
    assert_eq!(resumed.history, later);
    assert_eq!(straight_replay.failures, straight.failures);
}
