//! `oprc view FILE`, `oprc play ENV` and `oprc` with no command: the viewer window.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use clap::Args;

use super::flags;
use crate::formats::{env_file, replay};
use crate::policy::{
    PersistentPolicy, PolicyContext, PolicySpec, build, external, registry::registry,
};
use crate::viewer::{Session, ViewerState};
use crate::world::{
    DEFAULT_TIME_LIMIT, Environment, Failure, MAX_TIME_LIMIT, Scenario, ScenarioConfig, Time,
};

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
    #[arg(long, default_value_t = DEFAULT_TIME_LIMIT, value_name = "T",
          value_parser = clap::value_parser!(u64).range(1..=MAX_TIME_LIMIT))]
    time_limit: Time,
}

fn open(state: ViewerState, title: &str) -> anyhow::Result<i32> {
    #[cfg(feature = "viewer")]
    {
        // The display was probed; should miniquad still panic, the panic is one error line.
        crate::batch::install_quiet_hook();
        crate::batch::catch(|| crate::viewer::window::run(state, title))
            .map_err(|why| anyhow::anyhow!("the viewer window failed: {why}"))??;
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
pub(super) fn check_window() -> anyhow::Result<()> {
    #[cfg(feature = "viewer")]
    crate::viewer::window::check_display()?;
    Ok(())
}

/// [`check_window`] for the window commands, whose error adds that `oprc export` needs no
/// display.
fn check_window_or_export() -> anyhow::Result<()> {
    check_window().map_err(|e| {
        anyhow::anyhow!(
            "{e}; `oprc export REPLAY --out DIR` draws frames as PNG files without a display"
        )
    })
}

/// A file's name without its folder and extension: what headers call its map.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// The policy the flags name, built before the window is asked for so that a bad name or
/// parameter is reported as such; an external program is only checked then, and started
/// once the window can open.
enum Pending {
    Built(Box<dyn PersistentPolicy>),
    Program(PolicySpec),
    Manual,
}

impl Pending {
    fn new(spec: &PolicySpec, manual: bool, config: &ScenarioConfig) -> anyhow::Result<Pending> {
        if manual {
            return Ok(Pending::Manual);
        }
        if spec.name.starts_with(external::PREFIX) {
            flags::check_policy(spec)?;
            return Ok(Pending::Program(spec.clone()));
        }
        Ok(Pending::Built(flags::build_policy(spec, &context(config))?))
    }

    /// The live session on `env`.
    fn session(
        self,
        env: Arc<Environment>,
        env_path: &Path,
        spec: PolicySpec,
        config: ScenarioConfig,
    ) -> anyhow::Result<Session> {
        let in_env = || format!("environment file {}", env_path.display());
        let session = match self {
            Pending::Manual => Session::manual(env, config),
            Pending::Built(policy) => Session::live(env, config, spec, Box::new(policy)),
            Pending::Program(program) => {
                let policy = flags::build_policy(&program, &context(&config))?;
                Session::live(env, config, spec, Box::new(policy))
            }
        };
        Ok(session.with_context(in_env)?.named(&stem(env_path)))
    }
}

fn context(config: &ScenarioConfig) -> PolicyContext {
    PolicyContext {
        drones: config.drones,
        seed: config.seed,
    }
}

/// `oprc view`: the file is read (and refused) before the display is asked for.
pub fn view(args: ViewArgs) -> anyhow::Result<i32> {
    let is_env = args.file.extension().is_some_and(|e| e == "env");
    let title = format!("oprc view {}", args.file.display());
    if let Some(other) = &args.compare {
        if is_env {
            bail!("compare mode takes two replays (.json), not an environment file");
        }
        let [a, b] = replay_pair(&args.file, other)?;
        check_window_or_export()?;
        let title = format!("{title} vs {}", other.display());
        return open(ViewerState::compare(a, b, WIDTH, HEIGHT), &title);
    }
    let session = if is_env {
        let env = Arc::new(env_file::read(&args.file)?);
        let spec = PolicySpec::named(&args.policy);
        let config = ScenarioConfig {
            drones: args.drones,
            seed: args.seed,
            ..ScenarioConfig::default()
        };
        let pending = Pending::new(&spec, false, &config)?;
        check_window_or_export()?;
        pending.session(env, &args.file, spec, config)?
    } else {
        let session = replay_session(&args.file)?;
        check_window_or_export()?;
        session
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
    let env = Arc::new(env_file::read(&args.env)?);
    let mut spec = PolicySpec::named(&args.policy);
    spec.params.extend(args.params.iter().cloned());
    flags::check_failures(&args.fail, args.drones)?;
    let config = ScenarioConfig {
        drones: args.drones,
        seed: args.seed,
        dropout: args.dropout,
        scheduled_failures: args.fail.clone(),
        time_limit: args.time_limit,
        ..ScenarioConfig::default()
    };
    let pending = Pending::new(&spec, args.manual, &config)?;
    check_window_or_export()?;
    let session = pending.session(env, &args.env, spec, config)?;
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

/// `oprc` alone: a replay computed now of 3 drones on a nominal-like map, in the window; with
/// no window to open, the terminal demo and one line saying what the window needs.
pub fn demo() -> anyhow::Result<i32> {
    if let Err(why) = check_window() {
        super::say(&format!(
            "oprc: no viewer window: {why}; showing the terminal demo instead"
        ));
        return super::demo::run();
    }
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
