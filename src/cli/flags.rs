//! Flag values that only make sense together or against what they name (a policy's
//! parameters, a drone id against `--drones`): checked after clap, and like clap's own errors
//! they end the command with exit code 2 and a message that names the value.

use std::fmt;

use crate::policy::{PersistentPolicy, PolicyContext, PolicyError, PolicySpec, build, external};
use crate::world::Failure;

/// A flag value the command cannot use: exit code 2 (a bad file or a failed check is 1).
#[derive(Debug)]
pub struct BadFlag(pub String);

impl fmt::Display for BadFlag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadFlag {}

/// A [`BadFlag`] error.
pub fn bad_flag(message: impl Into<String>) -> anyhow::Error {
    BadFlag(message.into()).into()
}

/// Whether `e` is, or was caused by, a bad flag value.
pub fn is_bad_flag(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<BadFlag>())
}

/// `--policy-timeout`: seconds above 0, at most 10^6 (a NaN or an infinity is not a time).
pub fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 1e6 => Ok(s),
        _ => Err("expected a number of seconds above 0 and at most 1000000, e.g. 5".to_string()),
    }
}

/// Builds the policy the command line names. An unknown policy, an unknown or ill-typed
/// parameter, an unparsable script or `cmd:` line is a bad flag value; a program that
/// exists on the command line but cannot start is not (exit 1, like a missing file).
pub fn build_policy(
    spec: &PolicySpec,
    ctx: &PolicyContext,
) -> anyhow::Result<Box<dyn PersistentPolicy>> {
    check_policy(spec)?;
    build(spec, ctx).map_err(policy_error)
}

/// The checks of [`build_policy`] that need no policy built: the name, and a `cmd:` line's
/// words.
pub fn check_policy(spec: &PolicySpec) -> anyhow::Result<()> {
    if let Some(command) = spec.name.strip_prefix(external::PREFIX) {
        external::split_command(command)
            .map_err(|why| bad_flag(format!("--policy {:?}: {why}", spec.name)))?;
    }
    Ok(())
}

/// `--fail ID@T` for a drone past `--drones`.
pub fn check_failures(failures: &[Failure], drones: u32) -> anyhow::Result<()> {
    match failures.iter().find(|f| f.drone.0 > drones) {
        Some(f) => Err(bad_flag(format!(
            "--fail {}@{}: there is no drone {} (--drones {drones} numbers them 1 to {drones})",
            f.drone.0, f.t, f.drone.0
        ))),
        None => Ok(()),
    }
}

/// A policy error of building what the flags name (see [`build_policy`]).
pub fn policy_error(e: PolicyError) -> anyhow::Error {
    match e {
        PolicyError::External { .. } => e.into(),
        other => bad_flag(other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_must_be_finite_and_positive() {
        for bad in ["0", "-1", "NaN", "nan", "inf", "-inf", "1e7", "abc", ""] {
            assert!(parse_seconds(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_seconds("0.5"), Ok(0.5));
    }

    #[test]
    fn a_bad_flag_is_found_through_context() {
        use anyhow::Context;
        let e = Err::<(), _>(bad_flag("--x 3: no"))
            .context("while running")
            .unwrap_err();
        assert!(is_bad_flag(&e));
        assert!(!is_bad_flag(&anyhow::anyhow!("a file is missing")));
    }
}
