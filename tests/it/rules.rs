//! One test per rule of docs/rules.md's *One time step* (and its knowledge and dropout
//! rules), on tiny maps with hand-placed commands.

use std::sync::Arc;

use oprc::formats::env_file::parse;
use oprc::policy::{HistoryPlayback, Policy};
use oprc::world::{
    Action, CardinalDir, DetailReq, Drone, DronePosition, DroneStatus, Failure, HistoryEntry,
    IntercardinalDir, NextActions, Patch, PatchInfo, Scenario, ScenarioConfig, Stepping, Time,
    VerticalDir, WorldView,
};

const NORTH: Action = Action::MoveCardinal(CardinalDir::North);
const EAST: Action = Action::MoveCardinal(CardinalDir::East);
const WEST: Action = Action::MoveCardinal(CardinalDir::West);
const NE: Action = Action::MoveIntercardinal(IntercardinalDir::NE);
const ASCEND: Action = Action::MoveVertical(VerticalDir::Ascend);
const DESCEND: Action = Action::MoveVertical(VerticalDir::Descend);

/// The thesis's 3×3 map with a Close centre (`4.env`).
const THREE_BY_THREE: &str = "LLL\nLHL\nLLL\n";

/// Commands at fixed times, whatever the drones are doing.
fn at(entries: &[(Time, &[(u32, Action)])]) -> HistoryPlayback {
    HistoryPlayback::new(
        entries
            .iter()
            .map(|(t, cmds)| HistoryEntry {
                t: *t,
                commands: cmds.iter().map(|&(d, a)| (Drone(d), a)).collect(),
            })
            .collect(),
    )
}

fn scenario<P: Policy>(map: &str, policy: P, config: ScenarioConfig) -> Scenario<P> {
    let env = Arc::new(parse(map).expect("test map parses"));
    Scenario::new(env, policy, &config).expect("test scenario is valid")
}

fn one_drone() -> ScenarioConfig {
    ScenarioConfig {
        stepping: Stepping::EveryStep,
        ..ScenarioConfig::default()
    }
}

fn drones(n: u32) -> ScenarioConfig {
    ScenarioConfig {
        drones: n,
        ..one_drone()
    }
}

fn status<P: Policy>(s: &Scenario<P>, drone: u32) -> Option<DroneStatus> {
    s.world()
        .ensemble()
        .iter()
        .find(|(d, _)| d.0 == drone)
        .map(|&(_, st)| st)
}

fn advance_to<P: Policy>(s: &mut Scenario<P>, t: Time) {
    while s.time() < t && !s.is_over() {
        s.advance();
    }
    assert_eq!(s.time(), t, "scenario ended before t = {t}");
}

/// The step at which each action kind completes when commanded at t = 0: its duration.
#[test]
fn each_action_kind_completes_after_its_duration() {
    let cases = [
        (EAST, 10, DronePosition::low((1, 0))),
        (NORTH, 10, DronePosition::low((0, 1))),
        (NE, 14, DronePosition::low((1, 1))),
        (ASCEND, 10, DronePosition::high((0, 0))),
        (Action::Hover, 1, DronePosition::low((0, 0))),
    ];
    for (action, duration, arrival) in cases {
        let mut s = scenario(THREE_BY_THREE, at(&[(0, &[(1, action)])]), one_drone());
        if duration > 1 {
            advance_to(&mut s, duration - 1);
            assert_eq!(
                status(&s, 1),
                Some(DroneStatus::Acting(action, 1, DronePosition::low((0, 0)))),
                "{action} one step before completing"
            );
        }
        advance_to(&mut s, duration);
        assert_eq!(
            status(&s, 1),
            Some(DroneStatus::Unassigned(arrival)),
            "{action} completes at t = {duration}"
        );
    }
    assert_eq!(DESCEND.duration(), 10);
}

/// A move commanded at time t can be followed by the next command at t + duration.
#[test]
fn a_move_commanded_at_t_allows_the_next_command_at_t_plus_duration() {
    let policy = at(&[(3, &[(1, EAST)]), (13, &[(1, NORTH)])]);
    let mut s = scenario(THREE_BY_THREE, policy, one_drone());
    advance_to(&mut s, 13);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 0))))
    );
    advance_to(&mut s, 23);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 1))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (2, 0));
}

/// While acting, a drone stays at its origin position and altitude.
#[test]
fn an_acting_drone_is_at_its_origin_until_the_action_completes() {
    let mut s = scenario(THREE_BY_THREE, at(&[(0, &[(1, NE)])]), one_drone());
    for t in 1..14 {
        advance_to(&mut s, t);
        assert_eq!(
            status(&s, 1).map(|st| st.position()),
            Some(DronePosition::low((0, 0)))
        );
        assert_eq!(
            s.world().info().get((1, 1)),
            Some(PatchInfo::Unseen),
            "nothing is seen of the destination before arrival (t = {t})"
        );
    }
}

/// A horizontal move whose destination is out of bounds is rejected; the drone stays waiting.
#[test]
fn a_move_out_of_bounds_is_rejected_and_the_drone_keeps_waiting() {
    let policy = at(&[(0, &[(1, WEST)]), (1, &[(1, EAST)])]);
    let mut s = scenario(THREE_BY_THREE, policy, one_drone());
    advance_to(&mut s, 1);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((0, 0))))
    );
    advance_to(&mut s, 11);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 0))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (1, 1));
}

/// Moves between cells that share only a corner are allowed even when both cells beside them
/// are out of bounds (docs/rules.md).
#[test]
fn a_diagonal_move_past_two_out_of_bounds_cells_is_allowed() {
    let mut s = scenario("H\n H\n", at(&[(0, &[(1, NE)])]), one_drone());
    advance_to(&mut s, 14);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 1))))
    );
    assert!(s.is_over() && s.world().is_complete());
}

/// Ascend when High and Descend when Low are invalid and rejected.
#[test]
fn pointless_vertical_moves_are_rejected() {
    let policy = at(&[
        (0, &[(1, DESCEND)]),
        (1, &[(1, ASCEND)]),
        (11, &[(1, ASCEND)]),
    ]);
    let mut s = scenario(THREE_BY_THREE, policy, one_drone());
    advance_to(&mut s, 1);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((0, 0))))
    );
    advance_to(&mut s, 12);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::high((0, 0))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (1, 2));
}

/// A command to a drone in the middle of an action is rejected and does not disturb it.
#[test]
fn a_command_to_a_busy_drone_is_rejected() {
    let policy = at(&[(0, &[(1, EAST)]), (5, &[(1, NORTH)])]);
    let mut s = scenario(THREE_BY_THREE, policy, one_drone());
    advance_to(&mut s, 6);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Acting(EAST, 4, DronePosition::low((0, 0))))
    );
    advance_to(&mut s, 10);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 0))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (1, 1));
}

/// A failed drone's commands are rejected and it is absent from the WorldView.
#[test]
fn a_command_to_a_failed_drone_is_rejected() {
    struct Probe(Vec<usize>);
    impl Policy for Probe {
        fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
            self.0.push(view.ensemble.len());
            if view.time == 0 {
                vec![(Drone(2), EAST)]
            } else {
                vec![]
            }
        }
    }
    let config = ScenarioConfig {
        scheduled_failures: vec![Failure {
            t: 0,
            drone: Drone(2),
        }],
        time_limit: 3,
        ..drones(2)
    };
    let mut s = scenario(THREE_BY_THREE, Probe(vec![]), config);
    s.run_to_end();
    assert_eq!(status(&s, 2), None);
    assert_eq!(
        s.world().failed(),
        &[(Drone(2), DronePosition::low((0, 0)))]
    );
    let (outcome, probe) = s.finish();
    assert_eq!((outcome.decisions, outcome.rejected), (0, 1));
    assert_eq!(
        probe.0,
        vec![1, 1, 1],
        "the view never shows the failed drone"
    );
}

/// Commands to drone ids that do not exist are rejected, never an error.
#[test]
fn commands_to_unknown_drones_are_rejected() {
    let policy = at(&[(0, &[(0, EAST), (3, EAST), (u32::MAX, NORTH), (1, NORTH)])]);
    let (outcome, _) = scenario(THREE_BY_THREE, policy, drones(2)).run();
    assert_eq!((outcome.decisions, outcome.rejected), (1, 3));
    assert_eq!(
        outcome.history[0].commands.len(),
        4,
        "history keeps them all"
    );
}

/// Only the first command to a drone in a step counts, even when it is invalid.
#[test]
fn the_first_command_to_a_drone_wins_and_duplicates_are_rejected() {
    let mut s = scenario(
        THREE_BY_THREE,
        at(&[(0, &[(1, EAST), (1, NORTH)])]),
        one_drone(),
    );
    advance_to(&mut s, 10);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((1, 0))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (1, 1));

    let mut s = scenario(
        THREE_BY_THREE,
        at(&[(0, &[(1, WEST), (1, NORTH)])]),
        one_drone(),
    );
    advance_to(&mut s, 1);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((0, 0))))
    );
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (0, 2));
}

/// Hover takes one step: the drone waits again at the next step, where it was.
#[test]
fn hover_takes_one_step() {
    let policy = at(&[(0, &[(1, Action::Hover)]), (1, &[(1, Action::Hover)])]);
    let mut s = scenario(THREE_BY_THREE, policy, one_drone());
    advance_to(&mut s, 1);
    assert_eq!(
        status(&s, 1),
        Some(DroneStatus::Unassigned(DronePosition::low((0, 0))))
    );
    advance_to(&mut s, 2);
    let (outcome, _) = s.run();
    assert_eq!((outcome.decisions, outcome.rejected), (2, 0));
}

/// The drones observe where they are deployed before the first decision.
#[test]
fn drones_observe_their_start_at_time_zero() {
    struct FirstView(Option<PatchInfo>);
    impl Policy for FirstView {
        fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
            self.0
                .get_or_insert(view.info.get((0, 0)).expect("in bounds"));
            vec![]
        }
    }
    let config = ScenarioConfig {
        time_limit: 5,
        ..one_drone()
    };
    let (_, probe) = scenario("HL\n", FirstView(None), config).run();
    assert_eq!(
        probe.0,
        Some(PatchInfo::FullyObserved(Patch(DetailReq::Close)))
    );

    let (outcome, _) = scenario("H\n", at(&[]), one_drone()).run();
    assert!(outcome.completed);
    assert_eq!(outcome.time, 0, "a one-cell map is covered at deployment");
}

/// From High, Far cells become FullyObserved and Close cells only Classified; the 3×3 block
/// is clipped to the footprint.
#[test]
fn a_high_view_covers_far_cells_and_classifies_close_cells() {
    let mut s = scenario(THREE_BY_THREE, at(&[(0, &[(1, ASCEND)])]), one_drone());
    advance_to(&mut s, 10);
    let info = s.world().info();
    let far = PatchInfo::FullyObserved(Patch(DetailReq::Far));
    assert_eq!(info.get((0, 0)), Some(far));
    assert_eq!(info.get((1, 0)), Some(far));
    assert_eq!(info.get((0, 1)), Some(far));
    assert_eq!(
        info.get((1, 1)),
        Some(PatchInfo::Classified(DetailReq::Close))
    );
    assert_eq!(info.get((2, 2)), Some(PatchInfo::Unseen));
    assert_eq!(info.get((-1, -1)), None);
    assert_eq!(
        (
            info.fully_observed_count(),
            info.classified_count(),
            info.unseen_count()
        ),
        (3, 1, 5)
    );
}

/// A Close cell covered from Low stays covered when later seen from High.
#[test]
fn knowledge_never_regresses() {
    let config = ScenarioConfig {
        start: Some((1, 1)),
        ..one_drone()
    };
    let mut s = scenario(THREE_BY_THREE, at(&[(0, &[(1, ASCEND)])]), config);
    let close = PatchInfo::FullyObserved(Patch(DetailReq::Close));
    assert_eq!(s.world().info().get((1, 1)), Some(close));
    advance_to(&mut s, 10);
    assert_eq!(s.world().info().get((1, 1)), Some(close));
    assert!(
        s.world().is_complete(),
        "the High view from the centre covers the rest"
    );
    assert_eq!(s.time(), 10);
}

/// An incomplete scenario stops at the time limit and says so.
#[test]
fn the_time_limit_ends_an_incomplete_scenario() {
    let config = ScenarioConfig {
        time_limit: 15,
        ..one_drone()
    };
    let (outcome, _) = scenario(THREE_BY_THREE, at(&[(0, &[(1, EAST)])]), config).run();
    assert!(!outcome.completed);
    assert_eq!(outcome.time, 15);
}

/// Rejected commands are part of the history, exactly as the policy returned them.
#[test]
fn the_history_keeps_rejected_commands() {
    let commands = [(1, WEST), (1, EAST), (2, NORTH)];
    let (outcome, _) = scenario(THREE_BY_THREE, at(&[(0, &commands)]), one_drone()).run();
    let recorded: Vec<(Drone, Action)> = commands.iter().map(|&(d, a)| (Drone(d), a)).collect();
    assert_eq!(
        outcome.history[0],
        HistoryEntry {
            t: 0,
            commands: recorded
        }
    );
}

/// With dropout 1, a drone fails at every step until one is left; the last never fails.
#[test]
fn dropout_never_fails_the_last_drone() {
    let config = ScenarioConfig {
        dropout: 1.0,
        time_limit: 50,
        ..drones(3)
    };
    let mut s = scenario(THREE_BY_THREE, at(&[]), config);
    s.run_to_end();
    assert_eq!(s.world().ensemble().len(), 1);
    let (outcome, _) = s.finish();
    let times: Vec<Time> = outcome.failures.iter().map(|f| f.t).collect();
    assert_eq!(times, vec![0, 1]);
}

/// A scheduled failure of the last operational drone, or of a failed one, does not happen.
#[test]
fn scheduled_failures_spare_the_last_drone() {
    let fail = |t, d| Failure { t, drone: Drone(d) };
    let config = ScenarioConfig {
        scheduled_failures: vec![fail(3, 1), fail(4, 1), fail(5, 2)],
        time_limit: 10,
        ..drones(2)
    };
    let (outcome, _) = scenario(THREE_BY_THREE, at(&[]), config).run();
    assert_eq!(outcome.failures, vec![fail(3, 1)]);
}

/// A drone that fails mid-action abandons it, keeps its last position for drawing and
/// observes nothing more.
#[test]
fn a_failed_drone_abandons_its_action_and_observes_nothing() {
    let config = ScenarioConfig {
        scheduled_failures: vec![Failure {
            t: 5,
            drone: Drone(2),
        }],
        time_limit: 30,
        ..drones(2)
    };
    let mut s = scenario("LLL\n", at(&[(0, &[(2, EAST)])]), config);
    s.run_to_end();
    assert_eq!(
        s.world().failed(),
        &[(Drone(2), DronePosition::low((0, 0)))]
    );
    assert_eq!(s.world().info().get((1, 0)), Some(PatchInfo::Unseen));
}

/// The same seed gives the same failures; another seed gives others.
#[test]
fn dropout_is_reproducible_from_the_seed() {
    let failures = |seed| {
        let config = ScenarioConfig {
            seed,
            dropout: 0.02,
            time_limit: 2000,
            ..drones(8)
        };
        // No commands: the map is never covered, so every failure happens.
        scenario(THREE_BY_THREE, at(&[]), config).run().0.failures
    };
    assert_eq!(failures(1), failures(1));
    assert_ne!(failures(1), failures(2));
    assert_eq!(failures(1).len(), 7);
}
