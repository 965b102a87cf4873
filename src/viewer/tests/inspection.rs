//! Inspection without a window: selecting drones (failed ones too), the event list, the
//! hover tooltip, compare mode.

use super::*;

#[test]
fn a_failed_drone_is_selected_by_a_click_tab_and_its_row_and_says_when_it_failed() {
    let mut s = with_a_failure();
    s.seek(20);
    let known = s.layout.maps(s.frame().env.grid())[1];
    // Drone 1 flies NE from 10 to 24; drone 2 failed at 5 on the start cell.
    let c = known.cell_square((0, 0)).center();
    s.update(&[Input::MouseDown(c), Input::MouseUp(c)], 0.0);
    assert_eq!(s.selected(), Some(Drone(2)));
    let texts = s.scene().texts();
    assert!(
        texts
            .iter()
            .any(|t| t.contains("drone 2 failed at t = 5 at (0, 0) Low")),
        "{texts:?}"
    );
    // Tab goes through the failed drone too.
    s.update(
        &[Input::CycleDrone, Input::CycleDrone, Input::CycleDrone],
        0.0,
    );
    assert_eq!(s.selected(), Some(Drone(2)));
    // Its row in the drone table selects it as well.
    s.update(&[Input::CycleDrone], 0.0);
    assert_eq!(s.selected(), None);
    let screen = s.screen();
    let (row, _) = screen
        .hits
        .iter()
        .find(|(_, h)| *h == Hit::Drone(0, Drone(2)))
        .expect("a row for drone 2");
    let p = row.center();
    s.update(&[Input::MouseDown(p), Input::MouseUp(p)], 0.0);
    assert_eq!(s.selected(), Some(Drone(2)));
}

#[test]
fn clicking_an_event_goes_to_its_time_failures_first() {
    let mut s = with_a_failure();
    let screen = s.screen();
    let seeks: Vec<(crate::render::Rect, Time)> = screen
        .hits
        .iter()
        .filter_map(|(r, h)| match h {
            Hit::Seek(t) => Some((*r, *t)),
            _ => None,
        })
        .collect();
    assert_eq!(seeks[0].1, 5, "the failure is listed first");
    assert_eq!(seeks[1].1, 34, "then the completion");
    let p = seeks[0].0.center();
    s.update(&[Input::MouseDown(p), Input::MouseUp(p)], 0.0);
    assert_eq!(s.time(), 5);
    assert!(!s.playing());
}

#[test]
fn hovering_a_cell_tells_its_class_what_is_known_and_who_saw_it_when() {
    let mut s = hsfp();
    s.seek(10);
    let regions = s.regions();
    let centre = regions.maps[1].cell_square((1, 1)).center();
    s.update(&[Input::MouseMove(centre)], 0.0);
    let lines = overlay::tooltip_lines(&s, &regions, centre);
    assert_eq!(
        lines,
        vec![
            "(1, 1) · Close (must be seen from Low)",
            "known: Close, not covered yet (Classified)",
            "first seen at t = 10 by drone 1",
            "classified from High at t = 10 by drone 1",
            "covered later, at t = 34 by drone 1",
        ]
    );
    let texts = s.scene().texts();
    assert!(texts.contains(&"covered later, at t = 34 by drone 1".to_string()));
    // The same cell on the environment map says the same (the cell under the cursor is
    // the same cell in every map).
    let env_centre = regions.maps[0].cell_square((1, 1)).center();
    assert_eq!(overlay::tooltip_lines(&s, &regions, env_centre), lines);
    // The drone's own cell names it.
    let start = regions.maps[1].cell_square((0, 0)).center();
    let lines = overlay::tooltip_lines(&s, &regions, start);
    assert_eq!(
        lines.last().map(String::as_str),
        Some("drones here: 1 (High)")
    );
}

#[test]
fn two_replays_play_on_one_timeline_each_at_its_own_end_when_shorter() {
    let long = replay(
        "1:E 1:E 1:N 1:W 1:W 1:N 1:E 1:E",
        &ScenarioConfig::default(),
    );
    let short = replay(HSFP, &ScenarioConfig::default());
    let mut s = ViewerState::compare(
        Session::from_replay(&long).unwrap(),
        Session::from_replay(&short).unwrap(),
        1280,
        720,
    );
    assert_eq!(s.end(), 80);
    s.seek(60);
    assert_eq!((s.frames()[0].time, s.frames()[1].time), (60, 34));
    // Three panels (the environment and a knowledge map each), titled A and B.
    let screen = s.screen();
    assert_eq!(screen.regions.panels.len(), 3);
    let texts = screen.scene.texts();
    assert!(
        texts.iter().any(|t| t.starts_with("A · script")),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t.starts_with("B · script")),
        "{texts:?}"
    );
    // m hides the environment: two panels, larger cells.
    let cell = screen.regions.maps[1].cell;
    s.update(&[Input::ToggleEnvironment], 0.0);
    let regions = s.regions();
    assert_eq!(regions.panels.len(), 2);
    assert!(regions.maps[0].cell >= cell);
}
