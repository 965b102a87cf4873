//! The viewer's logic without a window: playback, input, selection, compare mode.

mod inspection;

use std::sync::Arc;

use super::overlay;
use super::session::Session;
use super::state::*;
use crate::formats::env_file;
use crate::formats::replay::Replay;
use crate::policy::{Annotation, PolicySpec, ScriptPolicy};
use crate::render::{Command, Hit, Point};
use crate::world::{
    Action, Altitude, CardinalDir, Drone, Failure, IntercardinalDir, Scenario, ScenarioConfig,
    Time, VerticalDir,
};

const THESIS_3X3: &str = include_str!("../../../environments/thesis-fig3-1-3x3.env");
const HSFP: &str = "1:Ascend 1:NE 1:Descend";

fn replay(script: &str, config: &ScenarioConfig) -> Replay {
    let env = env_file::parse(THESIS_3X3).unwrap();
    let policy = ScriptPolicy::parse(script, config.drones).unwrap();
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, config)
        .unwrap()
        .run();
    let mut spec = PolicySpec::named("script");
    spec.params.insert("script".into(), script.into());
    Replay::record(&env, config, spec, &outcome)
}

fn hsfp() -> ViewerState {
    let r = replay(HSFP, &ScenarioConfig::default());
    ViewerState::new(Session::from_replay(&r).unwrap(), 640, 360)
}

fn manual(drones: u32) -> ViewerState {
    let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
    let config = ScenarioConfig {
        drones,
        ..ScenarioConfig::default()
    };
    ViewerState::new(Session::manual(env, config).unwrap(), 640, 360)
}

#[test]
fn seeking_shows_the_frame_at_that_time_and_clamps_to_the_end() {
    let mut s = hsfp();
    assert_eq!(s.session().end(), 34);
    s.seek(10);
    assert_eq!(s.frame().time, 10);
    assert_eq!(s.frame().drones[0].position().altitude, Altitude::High);
    s.seek(1000);
    assert_eq!(s.time(), 34);
    assert!(s.frame().is_complete());
}

#[test]
fn stepping_back_and_forth_returns_the_same_frames() {
    let mut s = hsfp();
    let mut forward = vec![s.frame().clone()];
    for _ in 0..34 {
        s.update(&[Input::StepForward], 0.0);
        forward.push(s.frame().clone());
    }
    assert_eq!(s.time(), 34);
    s.update(&[Input::StepForward], 0.0);
    assert_eq!(s.time(), 34, "no step past the end");
    for t in (0..34).rev() {
        s.update(&[Input::StepBack], 0.0);
        assert_eq!(s.time(), t);
        assert_eq!(s.frame(), &forward[t as usize], "t = {t}");
    }
    s.update(&[Input::StepBack], 0.0);
    assert_eq!(s.time(), 0);
}

#[test]
fn speed_goes_from_a_quarter_to_100_000_steps_per_second_and_no_further() {
    let mut s = hsfp();
    s.update(&[Input::Slower; 30], 0.0);
    assert_eq!(s.speed(), 0.25);
    s.update(&[Input::Faster; 30], 0.0);
    assert_eq!(s.speed(), 100_000.0);
    s.update(&[Input::Faster], 0.0);
    assert_eq!(s.speed(), 100_000.0);
}

#[test]
fn a_replay_opens_playing_at_a_speed_that_shows_it_in_about_a_minute() {
    let s = hsfp();
    assert!(s.playing());
    // 34 steps: the slowest speed of at least one step a second.
    assert_eq!(s.speed(), 1.0);
    assert_eq!(SPEEDS[nearest_speed(3348.0 / WHOLE_RUN_SECONDS)], 50.0);
    assert_eq!(SPEEDS[nearest_speed(100_000.0 / WHOLE_RUN_SECONDS)], 2000.0);
    // A manual session waits for the user.
    assert!(!manual(1).playing());
}

#[test]
fn playing_advances_speed_times_dt_with_the_fraction_for_drawing() {
    let mut s = hsfp();
    s.update(&[Input::Faster; 2], 0.0);
    assert_eq!(s.speed(), 5.0);
    // 5 steps per second for 0.96 s: 4.8 steps.
    s.update(&[], 0.96);
    assert_eq!(s.time(), 4);
    assert!((s.sub_step() - 0.8).abs() < 1e-9, "{}", s.sub_step());
    assert!(s.playing());
    // Playing stops at the end.
    s.update(&[], 100.0);
    assert_eq!(s.time(), 34);
    assert!(!s.playing());
    assert_eq!(s.sub_step(), 0.0);
    // Space at the end plays from the start again.
    s.update(&[Input::TogglePlay], 0.0);
    assert_eq!(s.time(), 0);
    assert!(s.playing());
}

#[test]
fn b_plays_backwards_to_the_start_and_space_pauses() {
    let mut s = hsfp();
    s.update(&[Input::End, Input::Faster, Input::Faster], 0.0);
    assert_eq!(s.speed(), 5.0);
    s.update(&[Input::ToggleReverse], 0.0);
    assert!(s.playing() && s.reverse());
    s.update(&[], 1.0);
    assert_eq!(s.time(), 29);
    s.update(&[], 0.5);
    assert_eq!(s.time(), 26);
    assert!((s.sub_step() - 0.5).abs() < 1e-9, "{}", s.sub_step());
    // Space pauses, b again plays backwards, on to the start, where it stops.
    s.update(&[Input::TogglePlay], 0.0);
    assert!(s.playing() && !s.reverse(), "Space plays forwards");
    s.update(&[Input::ToggleReverse], 0.0);
    assert!(s.reverse());
    s.update(&[], 100.0);
    assert_eq!(s.time(), 0);
    assert!(!s.playing());
    // From the start, b plays backwards from the end.
    s.update(&[Input::ToggleReverse], 0.0);
    assert_eq!(s.time(), 34);
}

#[test]
fn g_goes_to_a_typed_time() {
    let mut s = hsfp();
    s.update(&[Input::GoTo], 0.0);
    assert_eq!(s.prompt(), Some(""));
    assert!(!s.playing(), "typing pauses");
    let typed = [
        Input::Char('2'),
        Input::Char('x'),
        Input::Char('7'),
        Input::Char('9'),
        Input::Backspace,
    ];
    s.update(&typed, 0.0);
    assert_eq!(s.prompt(), Some("27"), "digits only");
    // Keys are text while the prompt is open: Space does not play.
    s.update(&[Input::TogglePlay], 0.0);
    assert!(!s.playing());
    s.update(&[Input::Enter], 0.0);
    assert_eq!((s.time(), s.prompt()), (27, None));
    // Past the end: the end, and a word why.
    s.update(
        &[
            Input::GoTo,
            Input::Char('9'),
            Input::Char('9'),
            Input::Enter,
        ],
        0.0,
    );
    assert_eq!(s.time(), 34);
    assert_eq!(s.message(), Some("the run ends at t = 34"));
    // Escape closes the prompt and changes nothing.
    s.update(&[Input::GoTo, Input::Char('1'), Input::Escape], 0.0);
    assert_eq!((s.time(), s.prompt()), (34, None));
}

#[test]
fn shift_arrows_go_to_the_decisions_and_the_completion() {
    // Decisions at 0, 10, 24; completion at 34.
    let mut s = hsfp();
    let mut seen = Vec::new();
    for _ in 0..5 {
        s.update(&[Input::NextEvent], 0.0);
        seen.push(s.time());
    }
    assert_eq!(seen, vec![10, 24, 34, 34, 34]);
    let mut back = Vec::new();
    for _ in 0..4 {
        s.update(&[Input::PreviousEvent], 0.0);
        back.push(s.time());
    }
    assert_eq!(back, vec![24, 10, 0, 0]);
    s.update(&[Input::End], 0.0);
    assert_eq!(s.time(), 34);
    s.update(&[Input::Home], 0.0);
    assert_eq!(s.time(), 0);
}

#[test]
fn failures_are_events_too() {
    let config = ScenarioConfig {
        drones: 2,
        scheduled_failures: vec![Failure {
            t: 5,
            drone: Drone(2),
        }],
        ..ScenarioConfig::default()
    };
    let r = replay("1:Ascend 1:NE 1:Descend", &config);
    let mut s = ViewerState::new(Session::from_replay(&r).unwrap(), 640, 360);
    s.update(&[Input::NextEvent], 0.0);
    assert_eq!(s.time(), 5);
    assert_eq!(s.frame().failed.len(), 1);
}

#[test]
fn clicking_and_dragging_the_timeline_bar_scrubs() {
    let mut s = hsfp();
    let bar = s.screen().timeline.expect("a time line");
    let at = |f: f32| Point::new(bar.x + bar.w * f, bar.y + bar.h / 2.0);
    s.update(&[Input::MouseDown(at(0.5))], 0.0);
    assert_eq!(s.time(), 17);
    s.update(&[Input::MouseMove(at(1.0))], 0.0);
    assert_eq!(s.time(), 34);
    s.update(&[Input::MouseMove(at(-3.0)), Input::MouseUp(at(-3.0))], 0.0);
    assert_eq!(s.time(), 0);
    // After release, moving does nothing.
    s.update(&[Input::MouseMove(at(0.5))], 0.0);
    assert_eq!(s.time(), 0);
}

#[test]
fn clicking_a_drone_selects_it_and_tab_cycles() {
    let mut s = manual(2);
    let known = s.layout.maps(s.frame().env.grid())[1];
    let c = known.cell_square((0, 0)).center();
    s.update(&[Input::MouseDown(c), Input::MouseUp(c)], 0.0);
    // Both drones start on (0, 0): either one is under the cursor.
    assert!(s.selected().is_some());
    let empty = Point::new(2.0, 2.0);
    s.update(&[Input::MouseDown(empty), Input::MouseUp(empty)], 0.0);
    assert_eq!(s.selected(), None);
    let mut cycle = Vec::new();
    for _ in 0..3 {
        s.update(&[Input::CycleDrone], 0.0);
        cycle.push(s.selected());
    }
    assert_eq!(cycle, vec![Some(Drone(1)), Some(Drone(2)), None]);
}

fn with_a_failure() -> ViewerState {
    let config = ScenarioConfig {
        drones: 2,
        scheduled_failures: vec![Failure {
            t: 5,
            drone: Drone(2),
        }],
        ..ScenarioConfig::default()
    };
    let r = replay("1:Ascend 1:NE 1:Descend", &config);
    ViewerState::new(Session::from_replay(&r).unwrap(), 1280, 720)
}

#[test]
fn dragging_off_the_bar_pans_and_fit_resets() {
    let mut s = hsfp();
    let p = Point::new(300.0, 150.0);
    s.update(
        &[
            Input::MouseDown(p),
            Input::MouseMove(Point::new(310.0, 145.0)),
            Input::MouseUp(Point::new(310.0, 145.0)),
        ],
        0.0,
    );
    assert_eq!(s.layout.pan, Point::new(10.0, -5.0));
    s.update(&[Input::Zoom { factor: 2.0, at: p }], 0.0);
    assert_eq!(s.layout.zoom, 2.0);
    s.update(&[Input::Fit], 0.0);
    assert_eq!((s.layout.zoom, s.layout.pan), (1.0, Point::new(0.0, 0.0)));
    s.update(&[Input::Zoom { factor: 1e9, at: p }], 0.0);
    assert!(s.layout.zoom > 100.0, "{}", s.layout.zoom);
}

#[test]
fn zooming_keeps_the_point_under_the_cursor_in_every_map() {
    let mut s = hsfp();
    let map = s.layout.maps(s.frame().env.grid())[1];
    let cursor = map.cell_rect((2, 2)).center();
    let cell = map.cell_at(cursor);
    s.update(
        &[Input::Zoom {
            factor: 1.25,
            at: cursor,
        }],
        0.0,
    );
    let [truth, after] = s.layout.maps(s.frame().env.grid());
    assert_eq!(after.cell_at(cursor), cell);
    let before = map.to_pixel(2.0, 2.0);
    let now = after.to_pixel(2.0, 2.0);
    // Only the rounding of the map's corner to whole pixels moves it.
    assert!((before.x - now.x).abs() <= 1.0 && (before.y - now.y).abs() <= 1.0);
    // Linked: the same place in the environment's panel shows the same cell.
    let offset = after.clip.x - truth.clip.x;
    assert_eq!(truth.cell_at(Point::new(cursor.x - offset, cursor.y)), cell);
}

#[test]
fn the_wheel_zooms_over_a_map_and_scrolls_a_list() {
    let mut s = with_a_failure();
    let screen = s.screen();
    let map = screen.regions.panels[1].center();
    s.update(
        &[Input::Wheel {
            clicks: 1.0,
            at: map,
        }],
        0.0,
    );
    assert_eq!(s.layout.zoom, 1.25);
    let (list, _) = *screen
        .hits
        .iter()
        .find(|(_, h)| matches!(h, Hit::Scroll(_)))
        .expect("a list");
    s.update(
        &[Input::Wheel {
            clicks: -1.0,
            at: list.center(),
        }],
        0.0,
    );
    assert_eq!(s.layout.zoom, 1.25, "scrolling a list does not zoom");
}

#[test]
fn manual_commands_are_checked_and_the_step_runs_once_every_drone_has_one() {
    let mut s = manual(2);
    assert_eq!(s.session().waiting_for_command(), vec![Drone(1), Drone(2)]);
    // Stepping waits for the commands.
    s.update(&[Input::StepForward], 0.0);
    assert_eq!(s.time(), 0);
    let said: usize = s
        .scene()
        .texts()
        .iter()
        .map(|t| t.matches("waiting for a command: drone 1, 2").count())
        .sum();
    assert_eq!(said, 1, "the user is told who waits, once");
    assert_eq!(s.selected(), Some(Drone(1)));
    // At the start (0, 0) West leaves the map, Descend needs High.
    s.update(
        &[Input::Command(Action::MoveCardinal(CardinalDir::West))],
        0.0,
    );
    assert_eq!(
        s.message(),
        Some("refused: drone 1 cannot move W: it would leave the map")
    );
    s.update(
        &[Input::Command(Action::MoveVertical(VerticalDir::Descend))],
        0.0,
    );
    assert_eq!(s.message(), Some("refused: drone 1 is already Low"));
    assert_eq!(s.time(), 0);
    // A valid command for drone 1 selects drone 2 next.
    s.update(
        &[Input::Command(Action::MoveVertical(VerticalDir::Ascend))],
        0.0,
    );
    assert_eq!(s.selected(), Some(Drone(2)));
    assert_eq!(s.time(), 0);
    assert_eq!(s.session().waiting_for_command(), vec![Drone(2)]);
    // The last one runs the step.
    s.update(
        &[Input::Command(Action::MoveIntercardinal(
            IntercardinalDir::NE,
        ))],
        0.0,
    );
    assert_eq!(s.time(), 1);
    assert_eq!(s.frame().decisions, 2);
    // Now both are busy: commands are refused.
    s.update(&[Input::Command(Action::Hover)], 0.0);
    assert!(
        s.message()
            .is_some_and(|m| m.starts_with("refused: drone 2 is busy")),
        "{:?}",
        s.message()
    );
    // Playing runs until a drone waits again: the Ascend (10 steps) finishes first.
    s.update(&[Input::Faster; 10], 0.0);
    s.update(&[Input::TogglePlay], 0.0);
    s.update(&[], 1.0);
    assert_eq!(s.time(), 10);
    assert!(!s.playing());
    assert_eq!(s.session().waiting_for_command(), vec![Drone(1)]);
    let d1 = s.frame().drones[0];
    assert_eq!(d1.position().altitude, Altitude::High);
    // Back in time: commands only at the newest step; the past is exact.
    s.update(&[Input::StepBack], 0.0);
    assert_eq!(s.time(), 9);
    s.update(&[Input::Command(Action::Hover)], 0.0);
    assert_eq!(
        s.message(),
        Some("go back to the newest step (End) to command the drones")
    );
    assert_eq!(s.frame().drones[0].position().altitude, Altitude::Low);
}

#[test]
fn a_manual_session_saves_as_a_replay_that_re_simulates_to_what_was_shown() {
    let mut s = manual(1);
    for a in [
        Action::MoveVertical(VerticalDir::Ascend),
        Action::MoveIntercardinal(IntercardinalDir::NE),
        Action::MoveVertical(VerticalDir::Descend),
    ] {
        s.update(&[Input::Command(a)], 0.0);
        s.update(&[Input::Faster; 12], 0.0);
        s.update(&[Input::TogglePlay], 0.0);
        s.update(&[], 10.0);
    }
    assert_eq!(s.time(), 34);
    assert!(s.frame().is_complete());
    assert_eq!(
        s.update(&[Input::SaveReplay], 0.0),
        vec![Effect::SaveReplay]
    );
    let saved = s.session().record().unwrap();
    assert_eq!(saved.policy.name, "manual");
    assert!(saved.result.completed);
    assert_eq!(saved.result.time, 34);
    assert!(saved.verify().unwrap().is_empty());
    let again = Replay::from_json(&saved.to_json()).unwrap();
    assert_eq!(Session::from_replay(&again).unwrap().end(), 34);
}

#[test]
fn a_live_policy_runs_as_far_as_the_viewer_goes_and_its_replay_stops_there() {
    let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
    let policy = ScriptPolicy::parse(HSFP, 1).unwrap();
    let mut spec = PolicySpec::named("script");
    spec.params.insert("script".into(), HSFP.into());
    let session = Session::live(env, ScenarioConfig::default(), spec, Box::new(policy)).unwrap();
    let mut s = ViewerState::new(session, 640, 360);
    assert_eq!(s.session().end(), 0);
    assert!(s.session().can_extend());
    // One decision at a time: Ascend commanded at 0, NE at 10, Descend at 24.
    s.update(&[Input::NextDecision], 0.0);
    assert_eq!(s.time(), 10);
    s.update(&[Input::NextDecision], 0.0);
    assert_eq!(s.time(), 24);
    let stopped = s.session().record().unwrap();
    assert_eq!((stopped.result.time, stopped.time_limit), (24, 24));
    assert!(!stopped.result.completed);
    assert!(stopped.verify().unwrap().is_empty());
    s.update(&[Input::End], 0.0);
    assert_eq!(s.time(), 24);
    // Continuous play runs the policy to the end; the frames match the replay's.
    s.update(&[Input::Faster; 12], 0.0);
    s.update(&[Input::TogglePlay], 0.0);
    s.update(&[], 10.0);
    assert_eq!(s.time(), 34);
    assert!(!s.session().can_extend());
    let mut recorded = hsfp();
    for t in [0, 5, 10, 17, 33] {
        s.seek(t);
        recorded.seek(t);
        assert_eq!(s.frame(), recorded.frame(), "t = {t}");
    }
}

#[test]
fn the_help_lists_the_keys_of_the_mode_and_w_only_where_there_is_a_session_to_save() {
    let mut s = hsfp();
    let plain = s.scene().commands.len();
    s.update(&[Input::ToggleHelp], 0.0);
    let with = s.scene().texts();
    assert!(s.scene().commands.len() > plain);
    assert!(with.contains(&"play / pause".to_string()));
    assert!(with.contains(&"go to a time step (type it, Enter)".to_string()));
    let replay_keys: Vec<&str> = overlay::help_lines(false, false)
        .iter()
        .map(|l| l.0)
        .collect();
    assert!(!replay_keys.contains(&"W"), "a replay is already saved");
    let manual_keys: Vec<&str> = overlay::help_lines(true, true)
        .iter()
        .map(|l| l.0)
        .collect();
    assert!(manual_keys.contains(&"W"));
    assert!(manual_keys.contains(&"q w e / a d / z x c"));
    // Escape closes the help, then quits.
    assert!(s.update(&[Input::Escape], 0.0).is_empty());
    assert!(!s.help);
    assert_eq!(s.update(&[Input::Escape], 0.0), vec![Effect::Quit]);
}

/// The lines of the current scene drawn in drone 1's colour.
fn path_lines(s: &mut ViewerState) -> usize {
    let color = crate::render::palette::drone_color(Drone(1));
    let screen = s.screen();
    screen.scene.commands[screen.map_commands[1].clone()]
        .iter()
        .filter(|c| matches!(c, Command::Line { color: k, .. } if *k == color))
        .count()
}

#[test]
fn a_toggles_the_running_policys_annotations_and_past_frames_keep_theirs() {
    let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
    let spec = PolicySpec::named("mstc");
    let ctx = crate::policy::PolicyContext::new(1, 0);
    let policy = crate::policy::build(&spec, &ctx).unwrap();
    let session = Session::live(env, ScenarioConfig::default(), spec, policy).unwrap();
    let mut s = ViewerState::new(session, 640, 360);
    assert!(s.annotations, "on by default");
    s.update(&[Input::NextDecision], 0.0);
    assert_eq!(s.time(), 10);
    // Live: the policy's plan now, made at its last decision (at 0; the one at 10 comes
    // with the next step): the rest of the loop from where the drone was then, one line
    // per straight run.
    let now = s.frame().annotations.clone();
    let Some(Annotation::Path { drone, cells }) = now.last() else {
        panic!("mstc shows a path: {now:?}");
    };
    assert_eq!(*drone, Drone(1));
    assert_eq!(cells[..2], [(0, 0), (1, 0)]);
    assert_eq!(s.frame().drones[0].position().ground, (1, 0));
    let runs = crate::render::map::straight_runs(cells).len();
    assert!(runs >= 2, "{cells:?}");
    let with = path_lines(&mut s);
    s.update(&[Input::ToggleAnnotations], 0.0);
    assert!(!s.annotations);
    assert_eq!(s.message(), Some("policy annotations off"));
    let without = path_lines(&mut s);
    assert_eq!(with - without, runs, "one line per straight run");
    s.update(&[Input::ToggleAnnotations], 0.0);
    assert_eq!(s.message(), Some("policy annotations on"));
    assert_eq!(path_lines(&mut s), with);
    // Back at 0 the frame comes from what the session recorded: the same plan. Saved, the
    // session keeps it.
    s.seek(0);
    assert_eq!(s.frame().annotations, now);
    let saved = s.session().record().unwrap();
    assert_eq!(saved.annotations.len(), 1);
    assert_eq!(
        (saved.annotations[0].t, &saved.annotations[0].items),
        (0, &*now)
    );
}

#[test]
fn a_says_so_when_there_is_nothing_to_draw() {
    let mut s = hsfp();
    s.update(&[Input::ToggleAnnotations], 0.0);
    assert_eq!(
        s.message(),
        Some(
            "policy annotations off (none at this time: record them with `oprc run --annotations`)"
        )
    );
}
