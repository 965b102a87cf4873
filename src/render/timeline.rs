//! Random access to the frames of a replay: keyframes every K steps plus re-simulation from
//! the nearest one, so any frame is exact (the rules re-create it) and quick to reach.

use std::sync::Arc;

use crate::formats::replay::{AnnotationEntry, Replay, ReplayError};
use crate::world::{Annotation, HistoryPlayback};
use crate::world::{
    Environment, Failure, MoveHistory, Scenario, ScenarioConfig, Snapshot, Stepping, Time,
};

use super::frame::Frame;
use super::record::{Recorder, RunRecord};

/// Default steps between keyframes. Re-simulating up to this many steps takes well under a
/// millisecond on the thesis-sized maps, and a keyframe costs one knowledge-map copy.
pub const DEFAULT_KEYFRAME_INTERVAL: Time = 256;

/// What happens at an [`Event`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventKind {
    /// The policy issued commands (a history entry).
    Decision,
    /// A drone failed.
    Failure(crate::world::Drone),
    /// Every cell became FullyObserved.
    Completion,
}

/// A moment worth jumping to, for the timeline bar and Shift+arrow navigation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Event {
    pub t: Time,
    pub kind: EventKind,
}

/// The frames of one replay, from time 0 to [`Timeline::end`].
#[derive(Clone, Debug)]
pub struct Timeline {
    env: Arc<Environment>,
    history: Arc<MoveHistory>,
    /// The scenario at the first visited time at or after each multiple of `interval`, in
    /// time order.
    keyframes: Vec<Snapshot>,
    interval: Time,
    end: Time,
    completed: bool,
    /// Every failure that happened, in time order.
    failures: Vec<Failure>,
    events: Vec<Event>,
    /// The recorded annotations, each in force from its time on.
    annotations: Vec<(Time, Arc<Vec<Annotation>>)>,
    /// Who saw each cell when, and what each drone did.
    record: Arc<RunRecord>,
}

impl Timeline {
    /// Re-simulates `replay` once, keeping a keyframe every [`DEFAULT_KEYFRAME_INTERVAL`]
    /// steps.
    pub fn new(replay: &Replay) -> Result<Timeline, ReplayError> {
        Timeline::with_interval(replay, DEFAULT_KEYFRAME_INTERVAL)
    }

    /// As [`Timeline::new`] with a keyframe every `interval` (≥ 1) steps.
    pub fn with_interval(replay: &Replay, interval: Time) -> Result<Timeline, ReplayError> {
        let interval = interval.max(1);
        let env = Arc::new(replay.environment()?);
        let history = Arc::new(replay.history.clone());
        // The recorded failures replace the random draws and the schedule, as in
        // `Replay::resimulate`.
        let config = ScenarioConfig {
            dropout: 0.0,
            scheduled_failures: replay.failures.clone(),
            stepping: Stepping::EventDriven,
            ..replay.config()
        };
        let playback = HistoryPlayback::starting_at(Arc::clone(&history), 0);
        let mut scenario = Scenario::new(Arc::clone(&env), playback, &config)?;
        let mut keyframes = vec![scenario.snapshot()];
        let mut recorder = Recorder::new(Arc::clone(&env), scenario.world());
        // One visited step at a time, so the recorder sees every arrival; a keyframe at the
        // first visited time at or past each multiple of the interval.
        while !scenario.is_over() {
            scenario.advance();
            recorder.observe(scenario.time(), scenario.world(), scenario.failures());
            let next = keyframes.last().map_or(0, |k| k.time()) / interval * interval + interval;
            if scenario.time() >= next && !scenario.is_over() {
                keyframes.push(scenario.snapshot());
            }
        }
        let end = scenario.time();
        let completed = scenario.world().is_complete();
        let mut events: Vec<Event> = history
            .iter()
            .filter(|e| e.t <= end)
            .map(|e| Event {
                t: e.t,
                kind: EventKind::Decision,
            })
            .collect();
        events.extend(scenario.failures().iter().map(|f| Event {
            t: f.t,
            kind: EventKind::Failure(f.drone),
        }));
        if completed {
            events.push(Event {
                t: end,
                kind: EventKind::Completion,
            });
        }
        events.sort_unstable();
        let failures = scenario.failures().to_vec();
        let annotations = replay
            .annotations
            .iter()
            .map(|AnnotationEntry { t, items }| (*t, Arc::new(items.clone())))
            .collect();
        Ok(Timeline {
            record: Arc::new(recorder.finish()),
            annotations,
            failures,
            env,
            history,
            keyframes,
            interval,
            end,
            completed,
            events,
        })
    }

    /// The last time step: the coverage time when completed, else the time limit.
    pub fn end(&self) -> Time {
        self.end
    }
    /// Whether the scenario completed at [`Timeline::end`].
    pub fn completed(&self) -> bool {
        self.completed
    }
    pub fn env(&self) -> &Arc<Environment> {
        &self.env
    }
    /// Steps between keyframes.
    pub fn interval(&self) -> Time {
        self.interval
    }
    /// Every decision, failure and the completion, in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    /// The first event time after `t`.
    pub fn next_event(&self, t: Time) -> Option<Time> {
        let i = self.events.partition_point(|e| e.t <= t);
        self.events.get(i).map(|e| e.t)
    }
    /// The last event time before `t`.
    pub fn previous_event(&self, t: Time) -> Option<Time> {
        let i = self.events.partition_point(|e| e.t < t);
        i.checked_sub(1).map(|i| self.events[i].t)
    }

    /// The frame at `t` (clamped to `0..=end`), re-simulated from the keyframe at or
    /// before it.
    pub fn frame_at(&self, t: Time) -> Frame {
        self.frame_of(&self.scenario_at(t))
    }

    /// Every failure that happened, in time order.
    pub fn failures(&self) -> &[Failure] {
        &self.failures
    }
    /// The commands of the run (every non-empty NextActions, in time order).
    pub fn history(&self) -> &MoveHistory {
        &self.history
    }
    /// Who saw each cell when, and what each drone did, over the whole run.
    pub fn record(&self) -> &Arc<RunRecord> {
        &self.record
    }

    fn frame_of(&self, s: &Scenario<HistoryPlayback>) -> Frame {
        let mut frame = Frame::from_world(
            s.world(),
            Arc::clone(&self.env),
            s.time(),
            s.failures(),
            s.decisions(),
        );
        frame.apply_failures_due(&self.failures);
        frame.annotations = self.annotations_at(frame.time);
        frame
    }

    /// The annotations in force at `t`: the last recorded at or before it.
    pub fn annotations_at(&self, t: Time) -> Arc<Vec<Annotation>> {
        let i = self.annotations.partition_point(|(at, _)| *at <= t);
        i.checked_sub(1)
            .map_or_else(Arc::default, |i| Arc::clone(&self.annotations[i].1))
    }

    /// The frames at each of `times` (any order), each re-simulated from its keyframe.
    /// Increasing times within one keyframe interval share the re-simulation.
    pub fn frames_at(&self, times: &[Time]) -> Vec<Frame> {
        let mut frames = Vec::with_capacity(times.len());
        let mut current: Option<Scenario<HistoryPlayback>> = None;
        for &t in times {
            let t = t.min(self.end);
            let reusable = current
                .as_ref()
                .is_some_and(|s| s.time() <= t && (t - s.time()) < self.interval);
            if !reusable {
                current = Some(self.scenario_at(t));
            }
            let s = current.as_mut().expect("set just above");
            s.advance_to(t);
            frames.push(self.frame_of(s));
        }
        frames
    }

    /// The scenario resumed from the keyframe at or before `t` and advanced to `t`.
    fn scenario_at(&self, t: Time) -> Scenario<HistoryPlayback> {
        let t = t.min(self.end);
        let k = self.keyframes.partition_point(|s| s.time() <= t) - 1;
        let snapshot = self.keyframes[k].clone();
        let playback = HistoryPlayback::starting_at(Arc::clone(&self.history), snapshot.time());
        let mut scenario = Scenario::resume(snapshot, playback);
        scenario.advance_to(t);
        scenario
    }
}
