//! What the viewer shows: a recorded replay, or a scenario running live (a policy, or the
//! user's own commands), as frames at any time up to the newest one.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use crate::bound::lower_bound;
use crate::formats::replay::{AnnotationRecorder, Replay, ReplayError};
use crate::policy::{Policy, PolicySpec};
use crate::render::{Event, EventKind, Frame, Recorder, RunInfo, RunRecord, Timeline};
use crate::world::{
    Action, Altitude, Drone, DronePosition, DroneStatus, Environment, MoveHistory, NextActions,
    Outcome, Scenario, ScenarioConfig, ScenarioError, Time, VerticalDir, WorldView, is_valid,
};

/// The name a manual session's replay gives as its policy: no policy can re-run it, but its
/// history re-simulates as any other (`oprc verify`).
pub const MANUAL_POLICY: &str = "manual";

/// The user's commands, queued until the step they are for.
#[derive(Default)]
struct ManualPolicy {
    pending: Rc<RefCell<NextActions>>,
}

impl Policy for ManualPolicy {
    fn next_move(&mut self, _view: &WorldView<'_>) -> NextActions {
        std::mem::take(&mut *self.pending.borrow_mut())
    }
}

/// A scenario advanced as the viewer plays it.
struct Live {
    env: Arc<Environment>,
    config: ScenarioConfig,
    spec: PolicySpec,
    scenario: Scenario<Box<dyn Policy>>,
    /// `Some` for a manual session: the commands for the next step.
    manual: Option<Rc<RefCell<NextActions>>>,
    /// The frames before now, rebuilt from the history when it is out of date.
    past: Option<Timeline>,
    /// The policy's annotations after each step, for drawing past frames and saving.
    annotations: AnnotationRecorder,
    /// Who saw each cell when, and what each drone did, so far.
    recorder: Recorder,
}

enum Source {
    Replay(Box<Timeline>, Box<RunInfo>),
    Live(Box<Live>),
}

/// Frames of a replay or of a live scenario.
pub struct Session {
    source: Source,
    /// The map's name for the header.
    map: String,
    lower_bound: Option<Time>,
    /// Events of a live session, cached by the time they were listed at.
    live_events: (Time, Vec<Event>),
}

/// Why a manual command was refused: shown on screen.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CommandError {
    #[error("this session plays a recording or a policy; commands need `oprc play --manual`")]
    NotManual,
    #[error("the scenario is over")]
    Over,
    #[error("no drone is selected (click one or press Tab)")]
    NoDrone,
    #[error("{0} has failed")]
    Failed(Drone),
    #[error("{0} is busy with {1}")]
    Busy(Drone, Action),
    #[error("{0} is already High")]
    AlreadyHigh(Drone),
    #[error("{0} is already Low")]
    AlreadyLow(Drone),
    #[error("{0} cannot move {1}: it would leave the map")]
    OffMap(Drone, Action),
    #[error("go back to the newest step (End) to command the drones")]
    NotNow,
}

impl Session {
    /// A recorded replay (named by the replay's map, else "replay").
    pub fn from_replay(replay: &Replay) -> Result<Session, ReplayError> {
        Session::from_replay_named(replay, "replay")
    }

    /// A recorded replay; `fallback` names its map when the replay does not (say, the
    /// replay file's stem).
    pub fn from_replay_named(replay: &Replay, fallback: &str) -> Result<Session, ReplayError> {
        let timeline = Timeline::new(replay)?;
        let info = RunInfo::of_replay(replay, &timeline, fallback);
        Ok(Session {
            map: info.map.clone(),
            lower_bound: info.lower_bound,
            source: Source::Replay(Box::new(timeline), Box::new(info)),
            live_events: (0, Vec::new()),
        })
    }

    /// A scenario run live by `policy` (named by `spec` in a saved replay).
    pub fn live(
        env: Arc<Environment>,
        config: ScenarioConfig,
        spec: PolicySpec,
        policy: Box<dyn Policy>,
    ) -> Result<Session, ScenarioError> {
        Session::start(env, config, spec, policy, None)
    }

    /// A scenario the user commands by hand.
    pub fn manual(env: Arc<Environment>, config: ScenarioConfig) -> Result<Session, ScenarioError> {
        let policy = ManualPolicy::default();
        let pending = Rc::clone(&policy.pending);
        Session::start(
            env,
            config,
            PolicySpec::named(MANUAL_POLICY),
            Box::new(policy),
            Some(pending),
        )
    }

    fn start(
        env: Arc<Environment>,
        config: ScenarioConfig,
        spec: PolicySpec,
        policy: Box<dyn Policy>,
        manual: Option<Rc<RefCell<NextActions>>>,
    ) -> Result<Session, ScenarioError> {
        let scenario = Scenario::new(Arc::clone(&env), policy, &config)?;
        let start = scenario.world().ensemble()[0].1.position().ground;
        let bound = lower_bound(&env, start, config.drones).value();
        let recorder = Recorder::new(Arc::clone(&env), scenario.world());
        Ok(Session {
            map: "map".to_string(),
            source: Source::Live(Box::new(Live {
                recorder,
                env,
                config,
                spec,
                scenario,
                manual,
                past: None,
                annotations: AnnotationRecorder::default(),
            })),
            lower_bound: Some(bound),
            live_events: (Time::MAX, Vec::new()),
        })
    }

    /// The newest time there is a frame for: a replay's end, a live scenario's present.
    pub fn end(&self) -> Time {
        match &self.source {
            Source::Replay(t, _) => t.end(),
            Source::Live(l) => l.scenario.time(),
        }
    }

    /// Whether frames after [`Session::end`] can still come (a live scenario not over).
    pub fn can_extend(&self) -> bool {
        matches!(&self.source, Source::Live(l) if !l.scenario.is_over())
    }

    /// Whether the user commands the drones.
    pub fn is_manual(&self) -> bool {
        matches!(&self.source, Source::Live(l) if l.manual.is_some())
    }

    /// Whether the scenario completed (by [`Session::end`]).
    pub fn completed(&self) -> bool {
        match &self.source {
            Source::Replay(t, _) => t.completed(),
            Source::Live(l) => l.scenario.world().is_complete(),
        }
    }

    /// A live session with its map named `map` (its file's stem) in the header.
    pub fn named(mut self, map: &str) -> Session {
        self.map = map.to_string();
        self
    }

    /// What the header says about this run now.
    pub fn info(&self) -> RunInfo {
        match &self.source {
            Source::Replay(_, info) => (**info).clone(),
            Source::Live(l) => {
                let s = &l.scenario;
                RunInfo {
                    map: self.map.clone(),
                    width: l.env.grid().width(),
                    height: l.env.grid().height(),
                    cells: l.env.footprint().len(),
                    close_cells: l.env.close_count(),
                    policy: l.spec.clone(),
                    drones: l.config.drones,
                    seed: l.config.seed,
                    dropout: l.config.dropout,
                    end: s.time(),
                    completed: s.world().is_complete(),
                    live: !s.is_over(),
                    lower_bound: self.lower_bound,
                }
            }
        }
    }

    /// Who saw each cell when, and what each drone did, up to [`Session::end`].
    pub fn run_record(&self) -> &RunRecord {
        match &self.source {
            Source::Replay(t, _) => t.record(),
            Source::Live(l) => l.recorder.record(),
        }
    }

    /// The commands so far.
    pub fn history(&self) -> &MoveHistory {
        match &self.source {
            Source::Replay(t, _) => t.history(),
            Source::Live(l) => l.scenario.history(),
        }
    }

    /// The lower bound on the coverage time (`bound::lower_bound`).
    pub fn lower_bound(&self) -> Option<Time> {
        self.lower_bound
    }

    pub fn env(&self) -> &Arc<Environment> {
        match &self.source {
            Source::Replay(t, _) => t.env(),
            Source::Live(l) => &l.env,
        }
    }

    /// The drones waiting for a command with none queued yet (manual sessions; empty
    /// otherwise).
    pub fn waiting_for_command(&self) -> Vec<Drone> {
        let Source::Live(l) = &self.source else {
            return Vec::new();
        };
        let Some(pending) = &l.manual else {
            return Vec::new();
        };
        if l.scenario.is_over() {
            return Vec::new();
        }
        let pending = pending.borrow();
        l.scenario
            .world()
            .ensemble()
            .iter()
            .filter(|(d, s)| s.is_unassigned() && !pending.iter().any(|(p, _)| p == d))
            .map(|(d, _)| *d)
            .collect()
    }

    /// The command queued for `drone` for the next step, if any.
    pub fn queued(&self, drone: Drone) -> Option<Action> {
        let Source::Live(l) = &self.source else {
            return None;
        };
        let pending = l.manual.as_ref()?.borrow();
        pending.iter().find(|(d, _)| *d == drone).map(|(_, a)| *a)
    }

    /// Queues `action` for `drone` (manual sessions), checked as the rules check it.
    pub fn command(&mut self, drone: Drone, action: Action) -> Result<(), CommandError> {
        let Source::Live(l) = &self.source else {
            return Err(CommandError::NotManual);
        };
        let Some(pending) = &l.manual else {
            return Err(CommandError::NotManual);
        };
        if l.scenario.is_over() {
            return Err(CommandError::Over);
        }
        let world = l.scenario.world();
        let Some(&(_, status)) = world.ensemble().iter().find(|(d, _)| *d == drone) else {
            return Err(CommandError::Failed(drone));
        };
        let at: DronePosition = match status {
            DroneStatus::Unassigned(at) => at,
            DroneStatus::Acting(a, _, _) | DroneStatus::Assigned(a, _) => {
                return Err(CommandError::Busy(drone, a));
            }
        };
        if !is_valid(world.env().footprint(), at, action) {
            return Err(match action {
                Action::MoveVertical(VerticalDir::Ascend) if at.altitude == Altitude::High => {
                    CommandError::AlreadyHigh(drone)
                }
                Action::MoveVertical(VerticalDir::Descend) if at.altitude == Altitude::Low => {
                    CommandError::AlreadyLow(drone)
                }
                _ => CommandError::OffMap(drone, action),
            });
        }
        let mut pending = pending.borrow_mut();
        pending.retain(|(d, _)| *d != drone);
        pending.push((drone, action));
        Ok(())
    }

    /// Advances a live scenario towards `t`; a manual one stops where a drone waits with no
    /// command. Returns the time reached.
    pub fn extend_to(&mut self, t: Time) -> Time {
        if let Source::Live(l) = &mut self.source {
            while l.scenario.time() < t && !l.scenario.is_over() {
                if l.manual.is_some() {
                    let blocked =
                        {
                            let pending = l.manual.as_ref().map(|p| p.borrow());
                            let pending = pending.as_deref().map_or(&[][..], |p| &p[..]);
                            l.scenario.world().ensemble().iter().any(|(d, s)| {
                                s.is_unassigned() && !pending.iter().any(|(p, _)| p == d)
                            })
                        };
                    if blocked {
                        break;
                    }
                    l.step(Some(l.scenario.time() + 1));
                } else {
                    l.step(Some(t));
                }
            }
        }
        self.end()
    }

    /// Advances a live policy's scenario through the next decision to the next time a drone
    /// waits for a command (or the end). Returns the time reached.
    pub fn extend_past_next_decision(&mut self) -> Time {
        if let Source::Live(l) = &mut self.source
            && l.manual.is_none()
        {
            l.step(None);
            while !l.scenario.world().any_waiting() && !l.scenario.is_over() {
                l.step(None);
            }
        }
        self.end()
    }

    /// The frame at `t`, clamped to `0..=end`.
    pub fn frame_at(&mut self, t: Time) -> Frame {
        match &mut self.source {
            Source::Replay(timeline, _) => timeline.frame_at(t),
            Source::Live(l) => {
                let now = l.scenario.time();
                if t >= now {
                    let s = &l.scenario;
                    let mut f = Frame::from_world(
                        s.world(),
                        Arc::clone(&l.env),
                        now,
                        s.failures(),
                        s.decisions(),
                    );
                    f.apply_failures_due(s.failures());
                    f.annotations = Arc::new(s.policy().annotations());
                    return f;
                }
                l.past(now).frame_at(t)
            }
        }
    }

    /// The frames at each of `times`.
    pub fn frames_at(&mut self, times: &[Time]) -> Vec<Frame> {
        match &mut self.source {
            Source::Replay(timeline, _) => timeline.frames_at(times),
            Source::Live(_) => times.iter().map(|&t| self.frame_at(t)).collect(),
        }
    }

    /// Every decision, failure and the completion up to [`Session::end`], in time order.
    pub fn events(&mut self) -> &[Event] {
        match &self.source {
            Source::Replay(t, _) => t.events(),
            Source::Live(l) => {
                let now = l.scenario.time();
                if self.live_events.0 != now {
                    let mut events: Vec<Event> = l
                        .scenario
                        .history()
                        .iter()
                        .map(|e| Event {
                            t: e.t,
                            kind: EventKind::Decision,
                        })
                        .collect();
                    events.extend(l.scenario.failures().iter().map(|f| Event {
                        t: f.t,
                        kind: EventKind::Failure(f.drone),
                    }));
                    if l.scenario.world().is_complete() {
                        events.push(Event {
                            t: now,
                            kind: EventKind::Completion,
                        });
                    }
                    events.sort_unstable();
                    self.live_events = (now, events);
                }
                &self.live_events.1
            }
        }
    }

    /// The events as [`Session::events`] last listed them.
    pub fn listed_events(&self) -> &[Event] {
        match &self.source {
            Source::Replay(t, _) => t.events(),
            Source::Live(_) => &self.live_events.1,
        }
    }

    /// The session so far as a replay: a live scenario not over is recorded as stopped at
    /// its present (its time limit set to now), so the file re-simulates to what was shown.
    pub fn record(&self) -> Option<Replay> {
        let Source::Live(l) = &self.source else {
            return None;
        };
        Some(l.replay())
    }
}

impl Live {
    /// Runs one visited step (skipping no further than `cap`, when given), then notes the
    /// policy's annotations after that step's decision.
    fn step(&mut self, cap: Option<Time>) {
        let now = self.scenario.time();
        match cap {
            // One visited step at a time: `advance_to` alone would run several decisions
            // without a look at the annotations between them.
            Some(cap) => self.scenario.advance_to(cap.min(now + 1)),
            None => self.scenario.advance(),
        }
        self.annotations
            .observe(now, self.scenario.policy().annotations());
        let s = &self.scenario;
        self.recorder.observe(s.time(), s.world(), s.failures());
    }

    /// The session so far as a replay, with its annotations.
    fn replay(&self) -> Replay {
        let (config, outcome) = self.outcome();
        let mut replay = Replay::record(&self.env, &config, self.spec.clone(), &outcome);
        replay.annotations = self.annotations.entries().to_vec();
        replay
    }

    fn outcome(&self) -> (ScenarioConfig, Outcome) {
        let s = &self.scenario;
        let mut config = self.config.clone();
        if !s.is_over() {
            config.time_limit = s.time();
        }
        let outcome = Outcome {
            completed: s.world().is_complete(),
            time: s.time(),
            decisions: s.decisions(),
            rejected: s.rejected(),
            history: s.history().clone() as MoveHistory,
            failures: s.failures().to_vec(),
            error: s.error().map(str::to_string),
        };
        (config, outcome)
    }

    /// The timeline of the frames up to `now`, rebuilt if the scenario moved on.
    fn past(&mut self, now: Time) -> &Timeline {
        if self.past.as_ref().is_none_or(|p| p.end() != now) {
            let replay = self.replay();
            let timeline = Timeline::new(&replay).expect("a recorded live session re-simulates");
            self.past = Some(timeline);
        }
        self.past.as_ref().expect("set just above")
    }
}
