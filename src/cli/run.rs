//! `oprc run`: one scenario.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use super::flags::{bad_flag, check_failures, check_policy, policy_error};
use crate::bound::lower_bound;
use crate::formats::atomic::write_atomically;
use crate::formats::env_file;
use crate::formats::replay::{self, AnnotationRecorder, Replay};
use crate::formats::result_line::ResultLine;
use crate::policy::{
    PersistentPolicy, PolicyContext, PolicyError, PolicySpec, build, external, parse_param,
};
use crate::world::{
    DEFAULT_TIME_LIMIT, Drone, EnvError, Failure, MAX_DRONES, MAX_TIME_LIMIT, Position, Scenario,
    ScenarioConfig, ScenarioError, Stepping, Time,
};

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Environment file (.env).
    env: PathBuf,
    /// Policy name (see `oprc policies`); default `random`, or `script` with --script.
    #[arg(long, short)]
    policy: Option<String>,
    /// Seconds an external policy (`cmd:PROGRAM ARGS…`) has to answer one decision
    /// (default 5).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true,
          value_parser = super::flags::parse_seconds)]
    policy_timeout: Option<f64>,
    /// A policy parameter; the value is JSON when it parses as JSON, else a string.
    #[arg(long = "param", value_name = "KEY=VALUE", value_parser = parse_param_arg)]
    params: Vec<(String, serde_json::Value)>,
    /// Commands for the `script` policy, e.g. "1:Ascend 1:NE 1:Descend".
    #[arg(long, conflicts_with = "script_file")]
    script: Option<String>,
    /// A file holding commands for the `script` policy.
    #[arg(long, value_name = "FILE")]
    script_file: Option<PathBuf>,
    /// Number of drones.
    #[arg(long, short, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_DRONES)))]
    drones: u32,
    /// Seed of every random draw (dropout, random policies).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Probability per time step that one drone fails (never the last one).
    #[arg(long, default_value_t = 0.0, value_name = "P", value_parser = parse_probability)]
    dropout: f64,
    /// Fail drone ID at time T (repeatable; never the last operational drone).
    #[arg(long = "fail", value_name = "ID@T", value_parser = parse_failure)]
    fail: Vec<Failure>,
    /// Start position instead of the default (the lowest x, then lowest y, in bounds).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_position)]
    start: Option<Position>,
    /// Stop an incomplete scenario at this time.
    #[arg(long, default_value_t = DEFAULT_TIME_LIMIT, value_name = "T",
          value_parser = clap::value_parser!(u64).range(1..=MAX_TIME_LIMIT))]
    time_limit: Time,
    /// Write the replay to this file.
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    /// Start the policy from this learned state (written by --save-policy-state).
    #[arg(long, value_name = "IN.json")]
    policy_state: Option<PathBuf>,
    /// Write what the policy learned, this scenario included, to this file.
    #[arg(long, value_name = "OUT.json")]
    save_policy_state: Option<PathBuf>,
    /// Record the policy's annotations (planned paths, territories, tree edges) in the replay,
    /// for `oprc view` and `oprc export --annotations`; makes the file larger.
    #[arg(long, requires = "replay")]
    annotations: bool,
    /// Print one JSON result object (a batch result line).
    #[arg(long)]
    json: bool,
    /// Visit every time step instead of skipping the ones where nothing can change (same
    /// results, slower; for checking the engine).
    #[arg(long)]
    step_by_step: bool,
}

pub(super) fn parse_param_arg(text: &str) -> Result<(String, serde_json::Value), String> {
    parse_param(text).ok_or_else(|| "expected KEY=VALUE, e.g. seed=3".to_string())
}

pub(super) fn parse_probability(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err("expected a probability from 0 to 1, e.g. 0.0005".to_string()),
    }
}

pub(super) fn parse_failure(text: &str) -> Result<Failure, String> {
    let parsed = text
        .split_once('@')
        .and_then(|(id, t)| Some((id.parse::<u32>().ok()?, t.parse::<Time>().ok()?)));
    match parsed {
        Some((id, t)) if id > 0 => Ok(Failure {
            t,
            drone: Drone(id),
        }),
        _ => Err("expected ID@T with a drone id from 1 and a time, e.g. 2@150".to_string()),
    }
}

pub(super) fn parse_position(text: &str) -> Result<Position, String> {
    text.split_once(',')
        .and_then(|(x, y)| Some((x.trim().parse().ok()?, y.trim().parse().ok()?)))
        .ok_or_else(|| "expected X,Y, e.g. 0,0".to_string())
}

/// Reads a state file (`--policy-state`) into `policy`; `name` is the policy's, for errors.
pub(super) fn restore_policy_state(
    path: &std::path::Path,
    policy: &mut dyn PersistentPolicy,
    name: &str,
) -> anyhow::Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read policy state {}", path.display()))?;
    let state: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("policy state {}: not JSON: {e}", path.display()))?;
    policy.restore(&state).map_err(|why| {
        anyhow::anyhow!("policy state {} for policy '{name}': {why}", path.display())
    })?;
    Ok(state)
}

/// Writes a policy's learned state (`--save-policy-state`).
pub(super) fn save_policy_state(
    path: &std::path::Path,
    state: Option<serde_json::Value>,
    name: &str,
) -> anyhow::Result<()> {
    let Some(state) = state else {
        return Err(bad_flag(format!(
            "--save-policy-state {}: policy '{name}' learns nothing across scenarios, so there is no state to write",
            path.display()
        )));
    };
    let mut text = serde_json::to_string_pretty(&state)?;
    text.push('\n');
    write_atomically(path, text.as_bytes())
        .with_context(|| format!("cannot write policy state {}", path.display()))
}

/// Puts `--policy-timeout` into an external policy's parameters (where a replay records it).
pub(super) fn external_timeout(spec: &mut PolicySpec, timeout: Option<f64>) -> anyhow::Result<()> {
    if let Some(seconds) = timeout {
        if !spec.name.starts_with(external::PREFIX) {
            return Err(bad_flag(format!(
                "--policy-timeout {seconds} is for external policies (--policy \"cmd:PROGRAM ARGS\"), not '{}'",
                spec.name
            )));
        }
        spec.params.insert("timeout".into(), seconds.into());
    }
    Ok(())
}

impl RunArgs {
    fn policy_spec(&self) -> anyhow::Result<PolicySpec> {
        let scripted = self.script.is_some() || self.script_file.is_some();
        let name = match (&self.policy, scripted) {
            (Some(p), true) if p != "script" => {
                return Err(bad_flag(format!(
                    "--script and --script-file are for --policy script, not '{p}'"
                )));
            }
            (Some(p), _) => p.clone(),
            (None, true) => "script".to_string(),
            (None, false) => "random".to_string(),
        };
        let mut spec = PolicySpec::named(&name);
        spec.params.extend(self.params.iter().cloned());
        external_timeout(&mut spec, self.policy_timeout)?;
        if let Some(script) = &self.script {
            spec.params.insert("script".into(), script.clone().into());
        }
        if let Some(path) = &self.script_file {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read script file {}", path.display()))?;
            spec.params.insert("script".into(), text.into());
        }
        Ok(spec)
    }
}

pub fn run(args: RunArgs) -> anyhow::Result<i32> {
    let env = Arc::new(env_file::read(&args.env)?);
    let spec = args.policy_spec()?;
    let config = ScenarioConfig {
        drones: args.drones,
        start: args.start,
        seed: args.seed,
        dropout: args.dropout,
        scheduled_failures: args.fail.clone(),
        time_limit: args.time_limit,
        stepping: if args.step_by_step {
            Stepping::EveryStep
        } else {
            Stepping::EventDriven
        },
    };
    check_failures(&args.fail, args.drones)?;
    check_policy(&spec)?;
    let context = PolicyContext {
        drones: args.drones,
        seed: args.seed,
    };
    // Commands read from --script-file make a bad file, not a bad flag.
    let mut policy = build(&spec, &context).map_err(|e| match (&e, &args.script_file) {
        (PolicyError::Script(_), Some(path)) => {
            anyhow::Error::from(e).context(format!("script file {}", path.display()))
        }
        _ => policy_error(e),
    })?;
    if let Some(path) = &args.policy_state {
        restore_policy_state(path, policy.as_mut(), &spec.name)?;
    }
    let mut scenario = Scenario::new(Arc::clone(&env), policy, &config).map_err(|e| match e {
        ScenarioError::Environment(EnvError::StartOutOfBounds(_)) if args.start.is_some() => {
            bad_flag(format!(
                "--start {}: {e} in environment file {}",
                args.start
                    .map_or(String::new(), |(x, y)| format!("{x},{y}")),
                args.env.display()
            ))
        }
        ScenarioError::Environment(_) => {
            anyhow::Error::from(e).context(format!("environment file {}", args.env.display()))
        }
        _ => e.into(),
    })?;
    let start = scenario.world().ensemble()[0].1.position().ground;
    let clock = Instant::now();
    // Annotations are asked for between steps, after each decision; the rules never see them.
    let mut annotations = AnnotationRecorder::default();
    if args.annotations {
        while !scenario.is_over() {
            let t = scenario.time();
            scenario.advance();
            annotations.observe(t, scenario.policy().annotations());
        }
    }
    let (outcome, policy) = scenario.run();
    let wall_ms = clock.elapsed().as_secs_f64() * 1e3;
    if let Some(error) = &outcome.error {
        bail!("{error} (the scenario stopped at t = {})", outcome.time);
    }

    if let Some(path) = &args.save_policy_state {
        save_policy_state(path, policy.state(), &spec.name)?;
    }
    if let Some(path) = &args.replay {
        let mut recorded = Replay::record(&env, &config, spec.clone(), &outcome);
        recorded.annotations = annotations.into_entries();
        recorded.map = map_name(&args.env);
        replay::write(path, &recorded)
            .with_context(|| format!("cannot write replay {}", path.display()))?;
    }
    let line = ResultLine {
        env: args.env.display().to_string(),
        policy: spec.name.clone(),
        params: spec.params.clone(),
        drones: args.drones,
        seed: args.seed,
        dropout: args.dropout,
        completed: outcome.completed,
        time: outcome.time,
        lower_bound: Some(lower_bound(&env, start, args.drones).value()),
        cells: env.footprint().len(),
        decisions: outcome.decisions,
        rejected: outcome.rejected,
        failures: outcome.failures.len(),
        wall_ms: (wall_ms * 1000.0).round() / 1000.0,
        replay: args.replay.as_ref().map(|p| p.display().to_string()),
        error: None,
        ratio: None,
        moving_average: None,
    };
    if args.json {
        super::emit(&format!("{}\n", serde_json::to_string(&line)?))?;
    } else {
        super::emit(&super::text::describe_result(&line))?;
    }
    Ok(0)
}

/// The name a replay gives its map: the `.env` file's stem.
pub(crate) fn map_name(env: &std::path::Path) -> Option<String> {
    env.file_stem().map(|s| s.to_string_lossy().into_owned())
}
