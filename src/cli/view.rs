//! `oprc view FILE`, `oprc play ENV` and `oprc` with no command: the viewer window.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use clap::Args;

use crate::formats::{env_file, replay};
use crate::policy::{PolicyContext, PolicySpec, build, registry::registry};
use crate::viewer::{Session, ViewerState};
use crate::world::{DEFAULT_TIME_LIMIT, Failure, Scenario, ScenarioConfig, Time};

/// Window size at start.
const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A replay (.json) to play back, or an environment (.env) to run live with --policy.
    file: PathBuf,
    /// A second replay of the same map: both play side by side on one timeline.
    compare: Option<PathBuf>,
    /// For an .env file: the policy to run (see `oprc policies`).
    #[arg(long, short, default_value = "random")]
    policy: String,
    /// For an .env file: number of drones.
    #[arg(long, short, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    drones: u32,
    /// For an .env file: the seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args, Debug)]
pub struct PlayArgs {
    /// Environment file (.env).
    env: PathBuf,
    /// Policy name (see `oprc policies`).
    #[arg(long, short, conflicts_with = "manual", default_value = "random")]
    policy: String,
    /// A policy parameter; the value is JSON when it parses as JSON, else a string.
    #[arg(long = "param", value_name = "KEY=VALUE", value_parser = super::run::parse_param_arg)]
    params: Vec<(String, serde_json::Value)>,
    /// Command the drones by hand instead of a policy.
    #[arg(long)]
    manual: bool,
    /// Number of drones.
    #[arg(long, short, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    drones: u32,
    /// Seed of every random draw (dropout, random policies).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Probability per time step that one drone fails (never the last one).
    #[arg(long, default_value_t = 0.0, value_name = "P", value_parser = super::run::parse_probability)]
    dropout: f64,
    /// Fail drone ID at time T (repeatable).
    #[arg(long = "fail", value_name = "ID@T", value_parser = super::run::parse_failure)]
    fail: Vec<Failure>,
    /// Stop an incomplete scenario at this time.
    #[arg(long, default_value_t = DEFAULT_TIME_LIMIT, value_name = "T")]
    time_limit: Time,
}

fn open(state: ViewerState, title: &str) -> anyhow::Result<i32> {
    #[cfg(feature = "viewer")]
    {
        crate::viewer::window::run(state, title)?;
        Ok(0)
    }
    #[cfg(not(feature = "viewer"))]
    {
        let _ = (state, title);
        bail!(
            "this oprc was built without the viewer window (cargo feature `viewer`); use \
             `oprc export REPLAY --out DIR` to draw frames as PNG files"
        )
    }
}

/// Fails early, before any work, when the window cannot open.
fn check_window() -> anyhow::Result<()> {
    #[cfg(feature = "viewer")]
    crate::viewer::window::check_display()?;
    Ok(())
}

fn live_session(
    env_path: &Path,
    spec: PolicySpec,
    manual: bool,
    config: ScenarioConfig,
) -> anyhow::Result<Session> {
    let env = Arc::new(env_file::read(env_path)?);
    let context = || format!("environment file {}", env_path.display());
    let stem = stem(env_path);
    if manual {
        return Ok(Session::manual(env, config)
            .with_context(context)?
            .named(&stem));
    }
    let policy = build(
        &spec,
        &PolicyContext {
            drones: config.drones,
            seed: config.seed,
            time_limit: config.time_limit,
        },
    )?;
    Ok(Session::live(env, config, spec, Box::new(policy))
        .with_context(context)?
        .named(&stem))
}

/// A file's name without its folder and extension: what headers call its map.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

pub fn view(args: ViewArgs) -> anyhow::Result<i32> {
    check_window()?;
    let is_env = args.file.extension().is_some_and(|e| e == "env");
    let title = format!("oprc view {}", args.file.display());
    if let Some(other) = &args.compare {
        if is_env {
            bail!("compare mode takes two replays (.json), not an environment file");
        }
        let [a, b] = replay_pair(&args.file, other)?;
        let title = format!("{title} vs {}", other.display());
        return open(ViewerState::compare(a, b, WIDTH, HEIGHT), &title);
    }
    let session = if is_env {
        let config = ScenarioConfig {
            drones: args.drones,
            seed: args.seed,
            ..ScenarioConfig::default()
        };
        live_session(&args.file, PolicySpec::named(&args.policy), false, config)?
    } else {
        replay_session(&args.file)?
    };
    open(ViewerState::new(session, WIDTH, HEIGHT), &title)
}

/// A replay file as a session, its map named by the file's stem when the replay names none.
fn replay_session(path: &Path) -> anyhow::Result<Session> {
    let recorded = replay::read(path)?;
    Session::from_replay_named(&recorded, &stem(path))
        .with_context(|| format!("replay {}", path.display()))
}

/// Two replays of one map, refused when their maps differ.
pub(crate) fn replay_pair(a: &Path, b: &Path) -> anyhow::Result<[Session; 2]> {
    let (ra, rb) = (replay::read(a)?, replay::read(b)?);
    if ra.environment != rb.environment {
        bail!(
            "{} and {} are replays of different maps; compare mode shows two runs of one map",
            a.display(),
            b.display()
        );
    }
    Ok([
        Session::from_replay_named(&ra, &stem(a))
            .with_context(|| format!("replay {}", a.display()))?,
        Session::from_replay_named(&rb, &stem(b))
            .with_context(|| format!("replay {}", b.display()))?,
    ])
}

pub fn play(args: PlayArgs) -> anyhow::Result<i32> {
    check_window()?;
    let mut spec = PolicySpec::named(&args.policy);
    spec.params.extend(args.params.iter().cloned());
    let config = ScenarioConfig {
        drones: args.drones,
        seed: args.seed,
        dropout: args.dropout,
        scheduled_failures: args.fail.clone(),
        time_limit: args.time_limit,
        ..ScenarioConfig::default()
    };
    let session = live_session(&args.env, spec, args.manual, config)?;
    let mut state = ViewerState::new(session, WIDTH, HEIGHT);
    if args.manual {
        state.say("manual: select a drone (Tab) and press q w e a s d z x c, r, v; h for help");
    }
    let title = format!("oprc play {}", args.env.display());
    open(state, &title)
}

/// Policies for the demo, best first; the first one registered is used.
pub const DEMO_POLICIES: [&str; 2] = ["online", "random"];
/// The demo's map: drawn from the oprc_env nominal mixture with this seed.
const DEMO_SPEC: &str = include_str!("../../environments/specs/oprc-env-nominal.json");
const DEMO_SEED: u64 = 1;
const DEMO_DRONES: u32 = 3;

/// The first of `preferred` that the registry knows.
pub fn demo_policy(preferred: &[&str]) -> Option<String> {
    preferred
        .iter()
        .find(|name| registry().iter().any(|e| e.name == **name))
        .map(|s| s.to_string())
}

/// `oprc` alone: a replay computed now of 3 drones on a nominal-like map, in the window.
pub fn demo() -> anyhow::Result<i32> {
    check_window()?;
    let generator = crate::generate::Generator::from_json(DEMO_SPEC)?;
    let mut rng = crate::world::rng::seeded(DEMO_SEED, crate::world::rng::Stream::Generator);
    let env = Arc::new(generator.generate(&mut rng)?.env);
    let Some(name) = demo_policy(&DEMO_POLICIES) else {
        bail!("no demo policy is registered (looked for {DEMO_POLICIES:?})");
    };
    let spec = PolicySpec::named(&name);
    let config = ScenarioConfig {
        drones: DEMO_DRONES,
        seed: DEMO_SEED,
        ..ScenarioConfig::default()
    };
    let policy = build(
        &spec,
        &PolicyContext {
            drones: DEMO_DRONES,
            seed: DEMO_SEED,
            time_limit: config.time_limit,
        },
    )?;
    let (outcome, _) = Scenario::new(Arc::clone(&env), policy, &config)?.run();
    let recorded = replay::Replay::record(&env, &config, spec, &outcome);
    let session = Session::from_replay_named(&recorded, "demo map")?;
    let mut state = ViewerState::new(session, WIDTH, HEIGHT);
    state.say(format!(
        "demo: {DEMO_DRONES} drones, policy '{name}', {} steps; Space plays, h for help",
        outcome.time
    ));
    open(state, &format!("oprc demo ({name})"))
}
