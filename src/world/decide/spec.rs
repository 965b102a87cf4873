//! A policy named with its parameters: plain data, as a replay and a result line record it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Parameter values by name.
pub type PolicyParams = BTreeMap<String, Value>;

/// A policy named with its parameters, as recorded in a replay (`{"name": …, "params": {…}}`).
/// The policy layer's `build` turns it into a policy.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolicySpec {
    pub name: String,
    #[serde(default)]
    pub params: PolicyParams,
}

impl PolicySpec {
    /// The policy `name` with its default parameters.
    pub fn named(name: &str) -> PolicySpec {
        PolicySpec {
            name: name.to_string(),
            params: PolicyParams::new(),
        }
    }

    /// The same policy with parameter `name` set to `value`.
    pub fn with(mut self, name: &str, value: impl Into<Value>) -> PolicySpec {
        self.params.insert(name.to_string(), value.into());
        self
    }
}
