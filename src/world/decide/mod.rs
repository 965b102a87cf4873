//! The contract between the rules and whatever decides (thesis section 2.1.3): the
//! [`Policy`] and [`PersistentPolicy`] traits, what a policy may show ([`Annotation`]), the
//! playback of a recorded history ([`HistoryPlayback`]) and a policy named with its parameters
//! ([`PolicySpec`]). It sits in `world` so that the engine, the file formats and the renderer
//! need nothing from the policies that implement it (`crate::policy`).

mod annotation;
mod playback;
mod spec;

pub use annotation::Annotation;
pub use playback::HistoryPlayback;
pub use spec::{PolicyParams, PolicySpec};

use super::{NextActions, Time, WorldView};

/// Decides NextActions from a WorldView and keeps whatever state it needs between calls.
///
/// The engine asks at every step in which a drone waits for a command or a drone failed, and
/// at the times [`Policy::wake_time`] names. A policy must return no commands when asked at
/// any other step (it may be, by step-by-step stepping): that is what lets the engine skip
/// those steps with identical results.
pub trait Policy {
    /// The commands for the step starting at `view.time`.
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions;

    /// The earliest time at or after `now` at which the policy must be asked even if no drone
    /// waits; `None` (the default) when only waiting drones and failures matter.
    fn wake_time(&self, _now: Time) -> Option<Time> {
        None
    }

    /// Whether a waiting drone may get a command from this policy now. A policy that only acts
    /// at its wake times (a recorded history) or has nothing left to say (a finished script)
    /// returns false, and the engine then skips the steps in which drones merely wait.
    fn acts_when_drones_wait(&self) -> bool {
        true
    }

    /// Why the policy cannot go on (an external program crashed, hung or wrote garbage), or
    /// `None` (the default). The engine asks after every decision and, when there is a
    /// reason, ends the scenario with it in [`crate::world::Outcome::error`].
    fn error(&self) -> Option<String> {
        None
    }

    /// What the policy plans now, for drawing (none by default). Asked only by viewers and
    /// recorders, between steps; never by the rules.
    fn annotations(&self) -> Vec<Annotation> {
        Vec::new()
    }
}

/// A policy that carries what it learned from one scenario into the next (thesis section 2.3).
pub trait PersistentPolicy: Policy {
    /// Turns the policy that finished a scenario into the policy for the next one, whose first
    /// WorldView is `next`.
    fn cleanup(&mut self, next: &WorldView<'_>);

    /// What the policy learned, as versioned JSON for a state file (`--save-policy-state`),
    /// the scenario that just ended included; `None` (the default) for a policy that learns
    /// nothing.
    fn state(&self) -> Option<serde_json::Value> {
        None
    }

    /// Starts again from a state file's contents (`--policy-state`); the error says why the
    /// file does not fit.
    fn restore(&mut self, _state: &serde_json::Value) -> Result<(), String> {
        Err("this policy learns nothing across scenarios, so it takes no state file".to_string())
    }
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        (**self).next_move(view)
    }
    fn wake_time(&self, now: Time) -> Option<Time> {
        (**self).wake_time(now)
    }
    fn acts_when_drones_wait(&self) -> bool {
        (**self).acts_when_drones_wait()
    }
    fn error(&self) -> Option<String> {
        (**self).error()
    }
    fn annotations(&self) -> Vec<Annotation> {
        (**self).annotations()
    }
}

impl<P: Policy + ?Sized> Policy for &mut P {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        (**self).next_move(view)
    }
    fn wake_time(&self, now: Time) -> Option<Time> {
        (**self).wake_time(now)
    }
    fn acts_when_drones_wait(&self) -> bool {
        (**self).acts_when_drones_wait()
    }
    fn error(&self) -> Option<String> {
        (**self).error()
    }
    fn annotations(&self) -> Vec<Annotation> {
        (**self).annotations()
    }
}
