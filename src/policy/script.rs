//! The `script` policy: commands written out in advance, for tests and the thesis examples.
//!
//! A script is a list of tokens separated by whitespace or commas; `#` starts a comment that
//! runs to the end of the line. Each token is `[DRONE:]ACTION[*COUNT]`:
//!
//! - `DRONE` is a drone id (default 1);
//! - `ACTION` is `N`, `S`, `E`, `W`, `NE`, `SE`, `NW`, `SW`, `Ascend`, `Descend` or `Hover`
//!   (case does not matter; `North`…, `Up` and `Down` work too);
//! - `COUNT` repeats the action (default 1).
//!
//! Every drone has its own queue in script order: whenever a drone waits for a command it gets
//! the next action of its queue. A command the rules reject (say, a move out of bounds) is
//! used up like any other. `1:Ascend 1:NE 1:Descend` is the thesis's High Sweep First on
//! `4.env`.

use std::collections::VecDeque;

use thiserror::Error;

use crate::world::{Action, Drone, NextActions, UnknownAction, WorldView};

use super::{NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError};

/// A token of a script that does not parse.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("script token {index} '{token}': {reason}")]
pub struct ScriptError {
    /// 1-based position of the token in the script.
    pub index: usize,
    pub token: String,
    pub reason: String,
}

/// The most actions a script may hold, repeats counted: more could not run within a time
/// limit anyway, and would take memory without end (`E*18446744073709551615`).
pub const MAX_ACTIONS: usize = 10_000_000;

/// Issues scripted actions to drones as they become free.
#[derive(Clone, Debug)]
pub struct ScriptPolicy {
    script: Vec<VecDeque<Action>>,
    queues: Vec<VecDeque<Action>>,
}

impl ScriptPolicy {
    /// Parses a script for `drones` drones.
    ///
    /// ```
    /// use oprc::policy::ScriptPolicy;
    /// assert!(ScriptPolicy::parse("1:Ascend 1:NE, 1:Descend # HSFP on 4.env", 1).is_ok());
    /// assert!(ScriptPolicy::parse("2:E", 1).is_err());
    /// ```
    pub fn parse(text: &str, drones: u32) -> Result<ScriptPolicy, ScriptError> {
        let mut script = vec![VecDeque::new(); drones as usize];
        let mut total = 0usize;
        let tokens = text
            .lines()
            .map(|line| line.split('#').next().unwrap_or(""))
            .flat_map(|line| line.split(|c: char| c.is_whitespace() || c == ','))
            .filter(|t| !t.is_empty());
        for (i, token) in tokens.enumerate() {
            let fail = |reason: String| ScriptError {
                index: i + 1,
                token: token.to_string(),
                reason,
            };
            let (drone, rest) = match token.split_once(':') {
                Some((d, rest)) => {
                    let d: u32 = d
                        .parse()
                        .map_err(|_| fail(format!("'{d}' is not a drone id")))?;
                    (d, rest)
                }
                None => (1, token),
            };
            if drone == 0 || drone > drones {
                return Err(fail(format!(
                    "there is no drone {drone}: the drones are numbered 1 to {drones}"
                )));
            }
            let (name, count) = match rest.split_once('*') {
                Some((name, n)) => {
                    let n: usize = n
                        .parse()
                        .map_err(|_| fail(format!("'{n}' is not a repeat count")))?;
                    (name, n)
                }
                None => (rest, 1),
            };
            let action: Action = name
                .parse()
                .map_err(|e: UnknownAction| fail(e.to_string()))?;
            total = total.saturating_add(count);
            if total > MAX_ACTIONS {
                return Err(fail(format!(
                    "the script holds more than {MAX_ACTIONS} actions"
                )));
            }
            script[drone as usize - 1].extend(std::iter::repeat_n(action, count));
        }
        Ok(ScriptPolicy {
            queues: script.clone(),
            script,
        })
    }

    /// Actions not issued yet, over all drones.
    pub fn remaining(&self) -> usize {
        self.queues.iter().map(VecDeque::len).sum()
    }
}

crate::policy_params! {
    /// The parameter of [`ScriptPolicy`].
    pub struct ScriptParams {
        script: Option<String> = None, shown "(required)";
            "tokens [DRONE:]ACTION[*COUNT]; each drone takes its next one when it waits",
    }
}

impl NamedPolicy for ScriptPolicy {
    const NAME: &'static str = "script";
    const SUMMARY: &'static str = "commands written out in advance, e.g. \"1:Ascend 1:NE 1:Descend\" (for tests and the thesis examples)";
    type Params = ScriptParams;
    fn build(p: ScriptParams, ctx: &PolicyContext) -> Result<ScriptPolicy, PolicyError> {
        let text = p.script.ok_or(PolicyError::MissingScript)?;
        Ok(ScriptPolicy::parse(&text, ctx.drones)?)
    }
}

impl Policy for ScriptPolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let mut actions = NextActions::new();
        for (Drone(id), _) in view.waiting_drones() {
            if let Some(action) = self
                .queues
                .get_mut(id as usize - 1)
                .and_then(|q| q.pop_front())
            {
                actions.push((Drone(id), action));
            }
        }
        actions
    }

    fn acts_when_drones_wait(&self) -> bool {
        self.remaining() > 0
    }
}

impl PersistentPolicy for ScriptPolicy {
    /// A script learns nothing: the next scenario runs it from the start.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.queues = self.script.clone();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_take_an_optional_drone_and_repeat_count() {
        let s = ScriptPolicy::parse("E*3, 2:ne\n# a comment 3:N\n2:Up", 2).unwrap();
        assert_eq!(s.remaining(), 5);
        assert_eq!(
            s.queues[1],
            [
                Action::MoveIntercardinal(crate::world::IntercardinalDir::NE),
                Action::MoveVertical(crate::world::VerticalDir::Ascend)
            ]
        );
    }

    #[test]
    fn a_bad_token_is_named_with_its_position() {
        let e = ScriptPolicy::parse("1:E 1:Jump", 1).unwrap_err();
        assert_eq!((e.index, e.token.as_str()), (2, "1:Jump"));
        assert!(ScriptPolicy::parse("x:E", 1).is_err());
        assert!(ScriptPolicy::parse("0:E", 1).is_err());
        assert!(ScriptPolicy::parse("E*many", 1).is_err());
        let endless = ScriptPolicy::parse("N E*18446744073709551615", 1).unwrap_err();
        assert_eq!(endless.index, 2);
    }
}
