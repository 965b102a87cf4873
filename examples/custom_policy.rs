//! A policy written outside the crate, against oprc's public API only: it declares its
//! parameters once, is built from a `PolicySpec` like the built-in ones, flies a bundled map
//! with dropout, and its replay is verified by re-simulating it under the rules.
//!
//! Run it with `cargo run --release --example custom_policy`; `cargo test` runs its tests.
//! `docs/writing-a-policy.md` explains each step.

use std::sync::Arc;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::planning::{ground_path, octile};
use oprc::policy::{
    NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyEntry, PolicyError, PolicySpec,
};
use oprc::world::{
    Action, Altitude, Environment, NextActions, Position, Scenario, ScenarioConfig, VerticalDir,
    WorldView,
};

/// The map the example flies: a nominal oprc_env map, bundled with the crate.
const MAP: &str = include_str!("../environments/oprc_env/nominal/testMixed2.env");

oprc::policy_params! {
    /// What `nearest` can be told (`--param strips=false` on a command line).
    pub struct NearestParams {
        strips: bool = true;
            "each drone first covers its own strip of columns (k drones: k strips of equal width)",
    }
}

/// Every waiting drone descends if it is High, then flies a shortest ground path toward the
/// nearest cell not yet FullyObserved (octile distance; ties to the lowest position): with
/// `strips`, the nearest in its own strip of columns while that has any. At Low a drone
/// covers every cell it reaches, so the map is covered once every cell has been a target.
#[derive(Clone, Debug)]
pub struct NearestFirst {
    strips: bool,
    /// How many drones share the map (drone `k` has strip `k − 1`).
    drones: u32,
}

impl NearestFirst {
    /// The strip of column `x` on a grid from `x0`, `width` wide.
    fn strip(&self, x: i32, x0: i32, width: i32) -> u32 {
        ((x - x0) as i64 * i64::from(self.drones) / i64::from(width.max(1))) as u32
    }
}

impl NamedPolicy for NearestFirst {
    const NAME: &'static str = "nearest";
    const SUMMARY: &'static str = "each waiting drone flies Low to the nearest uncovered cell";
    type Params = NearestParams;
    fn build(p: NearestParams, ctx: &PolicyContext) -> Result<NearestFirst, PolicyError> {
        Ok(NearestFirst {
            strips: p.strips,
            drones: ctx.drones.max(1),
        })
    }
}

impl Policy for NearestFirst {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let footprint = view.info.footprint();
        let (x0, _) = footprint.grid().origin();
        let width = footprint.grid().width();
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            if at.altitude == Altitude::High {
                actions.push((drone, Action::MoveVertical(VerticalDir::Descend)));
                continue;
            }
            let nearest = |own_strip: bool| {
                view.info
                    .cells()
                    .filter(|(p, k)| {
                        !k.is_fully_observed()
                            && (!own_strip || self.strip(p.0, x0, width) + 1 == drone.0)
                    })
                    .map(|(p, _)| (octile(at.ground, p), p))
                    .min()
                    .map(|(_, p): (u64, Position)| p)
            };
            let target = self.strips.then(|| nearest(true)).flatten();
            let Some(target) = target.or_else(|| nearest(false)) else {
                continue;
            };
            if let Some(&first) = ground_path(footprint, at.ground, target)
                .as_deref()
                .and_then(<[Action]>::first)
            {
                actions.push((drone, first));
            }
        }
        actions
    }
}

/// Nothing is learned from one map for the next.
impl PersistentPolicy for NearestFirst {
    fn cleanup(&mut self, _next: &WorldView<'_>) {}
}

/// Flies `spec` (a `nearest` policy and its parameters) on the bundled map and records the
/// run.
fn fly(spec: &PolicySpec, config: &ScenarioConfig) -> Result<Replay, Box<dyn std::error::Error>> {
    let env: Arc<Environment> = Arc::new(env_file::parse(MAP)?);
    let entry = PolicyEntry::of::<NearestFirst>();
    let ctx = PolicyContext {
        drones: config.drones,
        seed: config.seed,
    };
    let policy = entry.build(spec, &ctx)?;
    let (outcome, _policy) = Scenario::new(env.clone(), policy, config)?.run();
    Ok(Replay::record(&env, config, spec.clone(), &outcome))
}

fn config() -> ScenarioConfig {
    ScenarioConfig {
        drones: 3,
        seed: 7,
        dropout: 0.0005,
        ..ScenarioConfig::default()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = PolicySpec::named(NearestFirst::NAME);
    let replay = fly(&spec, &config())?;
    println!(
        "{}: {} drones, completed {} at t = {} with {} failure(s)",
        spec.name,
        replay.drones,
        replay.result.completed,
        replay.result.time,
        replay.failures.len()
    );
    // Re-simulate the recorded decisions and failures under the rules: every recorded figure
    // must come out again, without the policy.
    let problems = replay.verify()?;
    if !problems.is_empty() {
        return Err(format!("the replay does not verify: {}", problems.join("; ")).into());
    }
    println!("replay verified: {} decisions", replay.history.len());
    let path = std::env::temp_dir().join("oprc-custom-policy.json");
    oprc::formats::replay::write(&path, &replay)?;
    println!("written to {} (`oprc view` shows it)", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_policy_covers_the_map_and_its_replay_verifies() {
        let replay = fly(&PolicySpec::named("nearest"), &config()).unwrap();
        assert!(replay.result.completed);
        assert_eq!(replay.verify().unwrap(), Vec::<String>::new());
        let read = Replay::from_json(&replay.to_json()).unwrap();
        assert_eq!(read.verify().unwrap(), Vec::<String>::new());
    }

    #[test]
    fn strips_cover_sooner_than_every_drone_chasing_the_nearest_cell() {
        let no_dropout = ScenarioConfig {
            dropout: 0.0,
            ..config()
        };
        let spread = fly(&PolicySpec::named("nearest"), &no_dropout).unwrap();
        let bunched = fly(
            &PolicySpec::named("nearest").with("strips", false),
            &no_dropout,
        )
        .unwrap();
        assert!(spread.result.completed && bunched.result.completed);
        assert!(
            spread.result.time < bunched.result.time,
            "{} against {}",
            spread.result.time,
            bunched.result.time
        );
    }

    #[test]
    fn its_parameters_are_checked_like_a_built_in_policys() {
        let bad = PolicySpec::named("nearest").with("strips", "sometimes");
        assert!(matches!(
            fly(&bad, &config()).map(|_| ()).unwrap_err().downcast::<PolicyError>(),
            Ok(e) if matches!(*e, PolicyError::BadParam { .. })
        ));
        let unknown = PolicySpec::named("nearest").with("speed", 2);
        assert!(fly(&unknown, &config()).is_err());
    }
}
