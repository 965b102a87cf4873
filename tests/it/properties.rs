//! Property tests of the world rules, the event-driven engine and the replay format, on random
//! small environments and random command streams (docs/rules.md, docs/replay.md).
//!
//! Every generated case prints in a readable form when it fails: the environment as `.env`
//! text (with its origin), the scenario configuration and the commands.

use std::collections::{HashMap, HashSet, VecDeque};
use std::fmt;
use std::sync::Arc;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::policy::{HistoryPlayback, Policy, PolicyContext, PolicySpec, build};
use oprc::world::{
    Action, Altitude, DetailReq, Drone, DroneStatus, Environment, Failure, NextActions, Outcome,
    Patch, PatchInfo, Position, Scenario, ScenarioConfig, Stepping, Time, WorldView,
};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::{Index, select};

// ---------------------------------------------------------------------------------------------
// Generated cases
// ---------------------------------------------------------------------------------------------

/// A valid environment: one 8-connected component of a random grid of at most 7×7 cells.
#[derive(Clone)]
struct EnvCase {
    cells: Vec<(Position, Patch)>,
    env: Arc<Environment>,
}

impl fmt::Debug for EnvCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let origin = self.env.grid().origin();
        write!(
            f,
            "EnvCase {{ origin: {origin:?}, text: {:?} }}",
            env_file::write(&self.env)
        )
    }
}

impl EnvCase {
    /// Keeps the 8-connected component of `seed` among the in-bounds cells (`seed` is forced
    /// in bounds), so every case is valid from any of its cells.
    fn component(width: i32, height: i32, in_bounds: &[bool], close: &[bool], seed: usize) -> Self {
        let index = |(x, y): Position| (y * width + x) as usize;
        let inside = |(x, y): Position| {
            (0..width).contains(&x)
                && (0..height).contains(&y)
                && (in_bounds[index((x, y))] || index((x, y)) == seed)
        };
        let start = (seed as i32 % width, seed as i32 / width);
        let mut seen = HashSet::from([start]);
        let mut queue = VecDeque::from([start]);
        while let Some((x, y)) = queue.pop_front() {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    let p = (x + dx, y + dy);
                    if inside(p) && seen.insert(p) {
                        queue.push_back(p);
                    }
                }
            }
        }
        let mut cells: Vec<(Position, Patch)> = seen
            .into_iter()
            .map(|p| {
                let detail = if close[index(p)] {
                    DetailReq::Close
                } else {
                    DetailReq::Far
                };
                (p, Patch(detail))
            })
            .collect();
        cells.sort_by_key(|&(p, _)| p);
        let env = Environment::from_patches(cells.iter().copied()).expect("at least one cell");
        assert!(env.validate(env.footprint().default_start()).is_ok());
        EnvCase {
            cells,
            env: Arc::new(env),
        }
    }

    /// The start a case asks for: the default one, or a chosen in-bounds cell.
    fn start(&self, choice: &Option<Index>) -> Option<Position> {
        choice
            .as_ref()
            .map(|i| self.cells[i.index(self.cells.len())].0)
    }
}

/// Width and height 1..=7, each cell in bounds with probability 0.75, Close with a random
/// probability.
fn arb_env() -> impl Strategy<Value = EnvCase> {
    (1..=7i32, 1..=7i32, 0.0..=1.0f64)
        .prop_flat_map(|(width, height, close_probability)| {
            let n = (width * height) as usize;
            (
                Just(width),
                Just(height),
                vec(prop::bool::weighted(0.75), n),
                vec(prop::bool::weighted(close_probability), n),
                0..n,
            )
        })
        .prop_map(|(width, height, in_bounds, close, seed)| {
            EnvCase::component(width, height, &in_bounds, &close, seed)
        })
}

/// Everything of a [`ScenarioConfig`] except the stepping, with the start still to be chosen
/// among the environment's cells.
#[derive(Clone, Debug)]
struct ConfigCase {
    drones: u32,
    start: Option<Index>,
    seed: u64,
    dropout: f64,
    scheduled_failures: Vec<Failure>,
    time_limit: Time,
}

impl ConfigCase {
    fn config(&self, env: &EnvCase, stepping: Stepping) -> ScenarioConfig {
        ScenarioConfig {
            drones: self.drones,
            start: env.start(&self.start),
            seed: self.seed,
            dropout: self.dropout,
            scheduled_failures: self.scheduled_failures.clone(),
            time_limit: self.time_limit,
            stepping,
        }
    }
}

/// 1 to 4 drones, dropout 0 or up to 0.05, up to three scheduled failures, time limits from 1
/// to 3000 (often short enough to cut the run).
fn arb_config() -> impl Strategy<Value = ConfigCase> {
    (1u32..=4).prop_flat_map(|drones| {
        (
            prop::option::of(any::<Index>()),
            0u64..1000,
            prop_oneof![Just(0.0), 0.0..0.05f64],
            vec(
                (1..=drones, 0u64..400).prop_map(|(d, t)| Failure { t, drone: Drone(d) }),
                0..3,
            ),
            prop_oneof![1u64..=300, 1u64..=3000],
        )
            .prop_map(
                move |(start, seed, dropout, scheduled_failures, time_limit)| ConfigCase {
                    drones,
                    start,
                    seed,
                    dropout,
                    scheduled_failures,
                    time_limit,
                },
            )
    })
}

/// Which policy a case runs.
#[derive(Clone, Debug)]
enum PolicyCase {
    /// [`CommandStream`] over these calls.
    Stream(Vec<NextActions>),
    /// The built-in `random` policy.
    Random { hover: bool },
}

impl PolicyCase {
    /// `only_when_waiting`: keep the Policy contract (no commands unless a drone waits).
    fn build(&self, drones: u32, seed: u64, only_when_waiting: bool) -> Box<dyn Policy> {
        match self {
            PolicyCase::Stream(calls) => Box::new(CommandStream {
                calls: calls.clone(),
                next: 0,
                only_when_waiting,
            }),
            PolicyCase::Random { hover } => {
                let mut spec = PolicySpec::named("random");
                spec.params
                    .insert("hover".to_string(), serde_json::Value::Bool(*hover));
                Box::new(build(&spec, &PolicyContext { drones, seed }).expect("random builds"))
            }
        }
    }

    fn spec(&self) -> PolicySpec {
        match self {
            PolicyCase::Stream(_) => PolicySpec::named("test-command-stream"),
            PolicyCase::Random { hover } => {
                let mut spec = PolicySpec::named("random");
                spec.params
                    .insert("hover".to_string(), serde_json::Value::Bool(*hover));
                spec
            }
        }
    }
}

/// Commands to random drone ids (0 to N + 1, so unknown ones too) with random actions: 0 to 3
/// per call, up to 40 calls (cycled).
fn arb_stream(drones: u32) -> impl Strategy<Value = Vec<NextActions>> {
    vec(
        vec(
            (0..=drones + 1, select(Action::ALL.to_vec())).prop_map(|(d, a)| (Drone(d), a)),
            0..4,
        ),
        0..40,
    )
}

fn arb_policy(drones: u32) -> impl Strategy<Value = PolicyCase> {
    prop_oneof![
        3 => arb_stream(drones).prop_map(PolicyCase::Stream),
        1 => any::<bool>().prop_map(|hover| PolicyCase::Random { hover }),
    ]
}

/// A whole scenario: environment, configuration and policy.
#[derive(Clone, Debug)]
struct Case {
    env: EnvCase,
    config: ConfigCase,
    policy: PolicyCase,
}

fn arb_case() -> impl Strategy<Value = Case> {
    (arb_env(), arb_config()).prop_flat_map(|(env, config)| {
        let drones = config.drones;
        (Just(env), Just(config), arb_policy(drones)).prop_map(|(env, config, policy)| Case {
            env,
            config,
            policy,
        })
    })
}

fn arb_stepping() -> impl Strategy<Value = Stepping> {
    prop_oneof![Just(Stepping::EventDriven), Just(Stepping::EveryStep)]
}

// ---------------------------------------------------------------------------------------------
// The test-only policy
// ---------------------------------------------------------------------------------------------

/// Plays a pre-generated list of command lists, one per call (cycling), whatever the drones are
/// doing: commands to busy, failed, unknown and duplicate drones and invalid moves included.
///
/// With `only_when_waiting` it keeps the Policy contract: asked when no drone waits, it returns
/// nothing and does not use up a call, so event-driven and step-by-step stepping see the same
/// commands.
struct CommandStream {
    calls: Vec<NextActions>,
    next: usize,
    only_when_waiting: bool,
}

impl Policy for CommandStream {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        if self.calls.is_empty()
            || (self.only_when_waiting && view.waiting_drones().next().is_none())
        {
            return NextActions::new();
        }
        let commands = self.calls[self.next % self.calls.len()].clone();
        self.next += 1;
        commands
    }
}

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn run(case: &Case, stepping: Stepping, only_when_waiting: bool) -> Outcome {
    let config = case.config.config(&case.env, stepping);
    let policy = case
        .policy
        .build(case.config.drones, case.config.seed, only_when_waiting);
    let scenario = Scenario::new(Arc::clone(&case.env.env), policy, &config).expect("valid case");
    scenario.run().0
}

/// 0 for Unseen, 1 for Classified, 2 for FullyObserved: knowledge only moves up.
fn rank(info: PatchInfo) -> u8 {
    match info {
        PatchInfo::Unseen => 0,
        PatchInfo::Classified(_) => 1,
        PatchInfo::FullyObserved(_) => 2,
    }
}

/// Where the operational drones wait for a command, at Low and at High.
fn waiting_positions<P: Policy>(scenario: &Scenario<P>) -> Vec<(Position, Altitude)> {
    scenario
        .world()
        .ensemble()
        .iter()
        .filter_map(|(_, status)| match status {
            DroneStatus::Unassigned(p) => Some((p.ground, p.altitude)),
            _ => None,
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        // Failures are reported, not written next to the tests.
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// docs/replay.md: a recorded run survives `to_json` → `from_json` unchanged, `verify()`
    /// finds no problem, and re-simulating its history and failures (event-driven) gives the
    /// same Outcome as the original run — whichever stepping recorded it, and even for a
    /// policy that sends commands when no drone waits.
    #[test]
    fn replay_round_trips_and_resimulates_identically(
        case in arb_case(),
        stepping in arb_stepping(),
        only_when_waiting in any::<bool>(),
    ) {
        let config = case.config.config(&case.env, stepping);
        let original = run(&case, stepping, only_when_waiting);
        let replay = Replay::record(&case.env.env, &config, case.policy.spec(), &original);
        let json = replay.to_json();
        let read = Replay::from_json(&json);
        prop_assert!(read.is_ok(), "from_json failed: {:?}\n{json}", read.err());
        let read = read.unwrap();
        prop_assert_eq!(&read, &replay, "JSON round trip changed the replay:\n{}", json);
        let problems = read.verify();
        prop_assert!(problems.is_ok(), "verify failed: {:?}", problems.err());
        let problems = problems.unwrap();
        prop_assert!(problems.is_empty(), "verify found problems: {:?}", problems);
        let sim = read.resimulate(Stepping::EventDriven).unwrap();
        prop_assert_eq!(sim.unplayed, 0);
        prop_assert_eq!(sim.outcome, original);
    }

    /// docs/rules.md, *Knowledge*: knowledge never goes back. Stepping a scenario with
    /// `advance`, the FullyObserved count never decreases and no cell's PatchInfo ever moves
    /// back along Unseen → Classified → FullyObserved (nor changes within a rank).
    #[test]
    fn knowledge_never_goes_back(
        case in arb_case(),
        stepping in arb_stepping(),
        only_when_waiting in any::<bool>(),
    ) {
        let config = case.config.config(&case.env, stepping);
        let policy = case.policy.build(case.config.drones, case.config.seed, only_when_waiting);
        let mut scenario = Scenario::new(Arc::clone(&case.env.env), policy, &config).unwrap();
        let mut count = scenario.world().info().fully_observed_count();
        let mut cells: Vec<(Position, PatchInfo)> = scenario.world().info().cells().collect();
        while !scenario.is_over() {
            let before = scenario.time();
            scenario.advance();
            prop_assert!(scenario.time() > before, "advance did not move the clock");
            let info = scenario.world().info();
            let now = info.fully_observed_count();
            prop_assert!(now >= count, "t = {}: FullyObserved count {} < {}", scenario.time(), now, count);
            prop_assert_eq!(now, info.cells().filter(|(_, i)| i.is_fully_observed()).count());
            count = now;
            let next: Vec<(Position, PatchInfo)> = info.cells().collect();
            for (&(p, old), &(q, new)) in cells.iter().zip(&next) {
                prop_assert_eq!(p, q);
                prop_assert!(
                    rank(new) > rank(old) || new == old,
                    "t = {}: cell {:?} went from {:?} to {:?}", scenario.time(), p, old, new
                );
            }
            cells = next;
        }
        prop_assert!(scenario.time() <= case.config.time_limit);
    }

    /// docs/rules.md: a Close cell is FullyObserved only once an operational drone has
    /// waited over it at Low altitude (observation happens at time 0, from the start, and after
    /// each step, from where each drone now is). Checked after every step of step-by-step
    /// stepping, together with the converse: every such Low view did make the cell covered.
    #[test]
    fn close_cell_needs_a_low_view(
        case in arb_case(),
        only_when_waiting in any::<bool>(),
    ) {
        let config = case.config.config(&case.env, Stepping::EveryStep);
        let start = config.start.unwrap_or_else(|| case.env.env.footprint().default_start());
        let policy = case.policy.build(case.config.drones, case.config.seed, only_when_waiting);
        let mut scenario = Scenario::new(Arc::clone(&case.env.env), policy, &config).unwrap();
        let mut low_views: HashSet<Position> = HashSet::from([start]);
        loop {
            for (p, altitude) in waiting_positions(&scenario) {
                if altitude == Altitude::Low {
                    low_views.insert(p);
                }
            }
            let info = scenario.world().info();
            for (p, knowledge) in info.cells() {
                let detail = case.env.env.patch(p).unwrap().detail();
                if detail == DetailReq::Close && knowledge.is_fully_observed() {
                    prop_assert!(
                        low_views.contains(&p),
                        "t = {}: Close cell {:?} is FullyObserved without a Low view", scenario.time(), p
                    );
                }
                if low_views.contains(&p) {
                    prop_assert_eq!(knowledge, PatchInfo::FullyObserved(Patch(detail)));
                }
            }
            if scenario.is_over() {
                break;
            }
            scenario.advance();
        }
    }

    /// docs/rules.md: the knowledge map is exactly what the drones saw. Replaying every
    /// view (the start at Low, then after each step every operational waiting drone from where
    /// it is) onto an Unseen map by the rules of section 4 gives the engine's map at every step.
    #[test]
    fn knowledge_is_exactly_the_views(
        case in arb_case(),
        only_when_waiting in any::<bool>(),
    ) {
        let config = case.config.config(&case.env, Stepping::EveryStep);
        let env = Arc::clone(&case.env.env);
        let start = config.start.unwrap_or_else(|| env.footprint().default_start());
        let policy = case.policy.build(case.config.drones, case.config.seed, only_when_waiting);
        let mut scenario = Scenario::new(Arc::clone(&env), policy, &config).unwrap();
        let mut views: HashSet<(Position, Altitude)> = HashSet::new();
        let mut expected: HashMap<Position, PatchInfo> =
            env.patches().map(|(p, _)| (p, PatchInfo::Unseen)).collect();
        let mut see = |view: (Position, Altitude), expected: &mut HashMap<Position, PatchInfo>| {
            if !views.insert(view) {
                return;
            }
            let ((x, y), altitude) = view;
            let reach = if altitude == Altitude::Low { 0 } else { 1 };
            for dx in -reach..=reach {
                for dy in -reach..=reach {
                    let p = (x + dx, y + dy);
                    let Some(patch) = env.patch(p) else { continue };
                    let known = expected.get_mut(&p).unwrap();
                    *known = match (altitude, patch.detail(), *known) {
                        (_, _, PatchInfo::FullyObserved(_))
                        | (Altitude::Low, _, _)
                        | (Altitude::High, DetailReq::Far, _) => PatchInfo::FullyObserved(patch),
                        (Altitude::High, DetailReq::Close, _) => PatchInfo::Classified(DetailReq::Close),
                    };
                }
            }
        };
        see((start, Altitude::Low), &mut expected);
        loop {
            for view in waiting_positions(&scenario) {
                see(view, &mut expected);
            }
            for (p, knowledge) in scenario.world().info().cells() {
                prop_assert_eq!(knowledge, expected[&p], "t = {}: cell {:?}", scenario.time(), p);
            }
            if scenario.is_over() {
                break;
            }
            scenario.advance();
        }
        prop_assert_eq!(
            scenario.world().is_complete(),
            scenario.world().info().cells().all(|(_, i)| i.is_fully_observed())
        );
    }

    /// docs/rules.md: skipping quiet steps changes nothing. The same environment, policy and
    /// configuration (dropout, scheduled failures, 1–4 drones, time limits that may cut the
    /// run) give the identical Outcome event-driven and step-by-step, and the same world
    /// (knowledge, drones with their remaining steps, failed drones) at every step the
    /// event-driven engine visits.
    #[test]
    fn event_driven_equals_step_by_step(case in arb_case()) {
        let driven_config = case.config.config(&case.env, Stepping::EventDriven);
        let every_config = case.config.config(&case.env, Stepping::EveryStep);
        let build = || case.policy.build(case.config.drones, case.config.seed, true);
        let env = &case.env.env;
        let mut driven = Scenario::new(Arc::clone(env), build(), &driven_config).unwrap();
        let mut every = Scenario::new(Arc::clone(env), build(), &every_config).unwrap();
        while !driven.is_over() {
            driven.advance();
            while every.time() < driven.time() && !every.is_over() {
                every.advance();
            }
            let t = driven.time();
            prop_assert_eq!(every.time(), t);
            prop_assert_eq!(every.world().info(), driven.world().info(), "knowledge at t = {}", t);
            prop_assert_eq!(every.world().ensemble(), driven.world().ensemble(), "drones at t = {}", t);
            prop_assert_eq!(every.world().failed(), driven.world().failed(), "failed drones at t = {}", t);
        }
        prop_assert!(every.is_over(), "step-by-step goes on after t = {}", driven.time());
        let (driven, _) = driven.finish();
        let (every, _) = every.finish();
        prop_assert_eq!(&driven, &every);
        prop_assert_eq!(driven, run(&case, Stepping::EventDriven, true));
    }

    /// docs/replay.md: re-simulating a recorded history and its failures with HistoryPlayback
    /// gives the original Outcome both step-by-step and event-driven, with every entry played.
    #[test]
    fn history_playback_resimulates_the_same_either_way(
        case in arb_case(),
        stepping in arb_stepping(),
    ) {
        let original = run(&case, stepping, true);
        let env = &case.env.env;
        for resim_stepping in [Stepping::EveryStep, Stepping::EventDriven] {
            let config = ScenarioConfig {
                dropout: 0.0,
                scheduled_failures: original.failures.clone(),
                ..case.config.config(&case.env, resim_stepping)
            };
            let playback = HistoryPlayback::new(original.history.clone());
            let (outcome, playback) = Scenario::new(Arc::clone(env), playback, &config).unwrap().run();
            prop_assert_eq!(playback.unplayed(), 0, "{:?}", resim_stepping);
            prop_assert_eq!(&outcome, &original, "{:?}", resim_stepping);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Minimal cases of failures the properties found (kept so a fix can be checked directly)
// ---------------------------------------------------------------------------------------------

/// Minimal case of `replay_round_trips_and_resimulates_identically`: an environment whose
/// minimum x is 1. `Replay::record` writes the environment shifted to x = 0 (docs/env-format.md)
/// but keeps the start unshifted, so the replay starts the drone on another cell (here the Far
/// one, from which East is out of bounds) and its result no longer re-simulates.
#[test]
fn replay_of_an_environment_off_the_origin_resimulates() {
    let env = Environment::from_patches([
        ((1, 0), Patch(DetailReq::Close)),
        ((2, 0), Patch(DetailReq::Far)),
    ])
    .unwrap();
    let config = ScenarioConfig {
        time_limit: 100,
        ..ScenarioConfig::default()
    };
    let policy = oprc::policy::ScriptPolicy::parse("1:E", 1).unwrap();
    let (original, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .unwrap()
        .run();
    assert!(original.completed && original.time == 10, "{original:?}");
    let mut spec = PolicySpec::named("script");
    spec.params
        .insert("script".to_string(), serde_json::Value::from("1:E"));
    let replay = Replay::record(&env, &config, spec, &original);
    let read = Replay::from_json(&replay.to_json()).unwrap();
    assert_eq!(
        read.verify().unwrap(),
        Vec::<String>::new(),
        "{}",
        replay.to_json()
    );
    assert_eq!(
        read.resimulate(Stepping::EventDriven).unwrap().outcome,
        original
    );
}

/// Minimal case of `replay_round_trips_and_resimulates_identically`: the dropout probability
/// does not survive `to_json` → `from_json` exactly (0.027297870166853578 reads back as
/// 0.027297870166853574, one ULP off), so the read replay differs from the recorded one.
#[test]
fn replay_dropout_survives_json_exactly() {
    let env = env_file::parse("L\n").unwrap();
    let config = ScenarioConfig {
        drones: 2,
        dropout: 0.027_297_870_166_853_578,
        ..ScenarioConfig::default()
    };
    let policy = HistoryPlayback::new(Vec::new());
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .unwrap()
        .run();
    let replay = Replay::record(&env, &config, PolicySpec::named("random"), &outcome);
    let read = Replay::from_json(&replay.to_json()).unwrap();
    assert_eq!(read.dropout.to_bits(), config.dropout.to_bits());
    assert_eq!(read, replay);
}
