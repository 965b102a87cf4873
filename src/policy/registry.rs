//! Every policy `--policy` can name, built from a [`PolicySpec`]; every command goes through
//! here. Each entry is a policy's own declaration ([`NamedPolicy`]): adding a policy is its
//! file, its `mod` line and its line in [`ENTRIES`] (`docs/writing-a-policy.md`).

use std::time::Duration;

use super::declare::{NamedPolicy, ParamDoc, ParamSet, PolicyContext, PolicyError};
use super::external::{self, ExternalPolicy};
use super::{
    AdaptivePolicy, HighSweepFirstPolicy, LowSweepPolicy, MultiRobotForestCoverage,
    MultiRobotSpanningTreeCoverage, OnlinePolicy, PersistentPolicy, PolicySpec, RandomPolicy,
    ScriptPolicy, SpanningTreeCoverage,
};

type Builder = fn(&PolicySpec, &PolicyContext) -> Result<Box<dyn PersistentPolicy>, PolicyError>;

/// One policy the registry can build: its declaration, as [`PolicyEntry::of`] reads it.
pub struct PolicyEntry {
    pub name: &'static str,
    /// One line for `oprc policies`.
    pub summary: &'static str,
    pub params: &'static [ParamDoc],
    build: Builder,
}

impl PolicyEntry {
    /// The entry of policy `P`, from its [`NamedPolicy`] declaration.
    pub const fn of<P: NamedPolicy>() -> PolicyEntry {
        PolicyEntry {
            name: P::NAME,
            summary: P::SUMMARY,
            params: P::Params::DOCS,
            build: build_named::<P>,
        }
    }

    /// The policy `spec` names, built with its parameters (read and checked).
    pub fn build(
        &self,
        spec: &PolicySpec,
        ctx: &PolicyContext,
    ) -> Result<Box<dyn PersistentPolicy>, PolicyError> {
        (self.build)(spec, ctx)
    }
}

fn build_named<P: NamedPolicy>(
    spec: &PolicySpec,
    ctx: &PolicyContext,
) -> Result<Box<dyn PersistentPolicy>, PolicyError> {
    let params = P::Params::read(P::NAME, &spec.params)?;
    Ok(Box::new(P::build(params, ctx)?))
}

/// Every policy, in the order `oprc policies` lists them.
pub const ENTRIES: &[PolicyEntry] = &[
    PolicyEntry::of::<RandomPolicy>(),
    PolicyEntry::of::<OnlinePolicy>(),
    PolicyEntry::of::<AdaptivePolicy>(),
    PolicyEntry::of::<ScriptPolicy>(),
    PolicyEntry::of::<LowSweepPolicy>(),
    PolicyEntry::of::<HighSweepFirstPolicy>(),
    PolicyEntry::of::<SpanningTreeCoverage>(),
    PolicyEntry::of::<MultiRobotSpanningTreeCoverage>(),
    PolicyEntry::of::<MultiRobotForestCoverage>(),
];

/// Every policy, in the order `oprc policies` lists them.
pub fn registry() -> &'static [PolicyEntry] {
    ENTRIES
}

/// Builds the policy `spec` names for a scenario.
///
/// ```
/// use oprc::policy::{PolicyContext, PolicySpec, build};
/// let ctx = PolicyContext { drones: 3, seed: 0 };
/// assert!(build(&PolicySpec::named("random"), &ctx).is_ok());
/// assert!(build(&PolicySpec::named("online").with("close_percent", 30), &ctx).is_ok());
/// assert!(build(&PolicySpec::named("teleport"), &ctx).is_err());
/// ```
pub fn build(
    spec: &PolicySpec,
    ctx: &PolicyContext,
) -> Result<Box<dyn PersistentPolicy>, PolicyError> {
    if let Some(command) = spec.name.strip_prefix(external::PREFIX) {
        return build_external(command, spec);
    }
    let entry = ENTRIES
        .iter()
        .find(|e| e.name == spec.name)
        .ok_or_else(|| PolicyError::UnknownPolicy {
            name: spec.name.clone(),
            known: ENTRIES
                .iter()
                .map(|e| e.name)
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    entry.build(spec, ctx)
}

crate::policy_params! {
    /// The parameters of an external policy (`cmd:PROGRAM ARGS…`).
    pub struct ExternalParams {
        timeout: f64 = 5.0, shown "5", check seconds;
            "seconds the program has to answer one decision (--policy-timeout)",
    }
}

fn seconds(s: &f64) -> Result<(), &'static str> {
    if *s > 0.0 && *s <= 1e6 {
        Ok(())
    } else {
        Err("a number of seconds above 0 and at most 1000000")
    }
}

/// The parameter of external policies.
pub const EXTERNAL_TIMEOUT: ParamDoc = ExternalParams::DOCS[0];

/// Starts the program an external policy names (docs/external-policy.md).
fn build_external(
    command: &str,
    spec: &PolicySpec,
) -> Result<Box<dyn PersistentPolicy>, PolicyError> {
    let params = ExternalParams::read("cmd", &spec.params)?;
    let timeout = Duration::from_secs_f64(params.timeout);
    Ok(Box::new(ExternalPolicy::start(command, timeout)?))
}
