//! The policy registry, the two built-in policies and PersistentPolicy's cleanup.

use std::sync::Arc;

use oprc::formats::env_file::parse;
use oprc::policy::registry::registry;
use oprc::policy::{PersistentPolicy, PolicyContext, PolicyError, PolicySpec, build};
use oprc::world::{Environment, Outcome, Scenario, ScenarioConfig, WorldState};

const MAP: &str = "LLHL\nHLLL\nLLLH\n";

fn env() -> Arc<Environment> {
    Arc::new(parse(MAP).unwrap())
}

fn spec(name: &str, params: &[(&str, serde_json::Value)]) -> PolicySpec {
    let mut spec = PolicySpec::named(name);
    for (k, v) in params {
        spec.params.insert(k.to_string(), v.clone());
    }
    spec
}

fn run(policy: Box<dyn PersistentPolicy>, drones: u32) -> (Outcome, Box<dyn PersistentPolicy>) {
    let config = ScenarioConfig {
        drones,
        ..ScenarioConfig::default()
    };
    Scenario::new(env(), policy, &config).unwrap().run()
}

/// Cleanup with the next scenario's first view, as a persistent batch will do.
fn cleanup(policy: &mut Box<dyn PersistentPolicy>, drones: u32) {
    let start = env().footprint().default_start();
    let world = WorldState::new(env(), start, drones);
    policy.cleanup(&world.view(0));
}

#[test]
fn every_registered_policy_builds_with_its_defaults_except_script() {
    let ctx = PolicyContext::new(2, 0);
    for entry in registry() {
        let built = build(&PolicySpec::named(entry.name), &ctx);
        assert_eq!(built.is_ok(), entry.name != "script", "{}", entry.name);
        assert!(!entry.summary.is_empty());
    }
}

#[test]
fn the_random_policy_is_reproducible_from_its_seed_and_covers_the_map() {
    let ctx = PolicyContext::new(3, 5);
    let a = run(build(&PolicySpec::named("random"), &ctx).unwrap(), 3).0;
    let b = run(build(&PolicySpec::named("random"), &ctx).unwrap(), 3).0;
    assert_eq!(a, b);
    assert!(a.completed);
    assert_eq!(a.rejected, 0, "random only picks valid actions");
    let other = spec("random", &[("seed", 6.into())]);
    let c = run(build(&other, &ctx).unwrap(), 3).0;
    assert_ne!(
        a.history, c.history,
        "the seed parameter overrides the scenario seed"
    );
}

#[test]
fn hover_is_a_random_choice_only_when_asked_for() {
    let ctx = PolicyContext::new(1, 0);
    let hovers = |p: &PolicySpec| {
        let outcome = run(build(p, &ctx).unwrap(), 1).0;
        outcome
            .history
            .iter()
            .flat_map(|e| &e.commands)
            .filter(|(_, a)| *a == oprc::world::Action::Hover)
            .count()
    };
    assert_eq!(hovers(&PolicySpec::named("random")), 0);
    assert!(hovers(&spec("random", &[("hover", true.into())])) > 0);
}

#[test]
fn cleanup_restarts_a_script_and_continues_the_random_stream() {
    let ctx = PolicyContext::new(1, 0);
    let script = spec("script", &[("script", "E E E N W W W N E E E".into())]);
    let (first, mut policy) = run(build(&script, &ctx).unwrap(), 1);
    cleanup(&mut policy, 1);
    let (second, _) = run(policy, 1);
    assert_eq!(first, second, "a script learns nothing");
    assert!(first.completed);

    let (first, mut policy) = run(build(&PolicySpec::named("random"), &ctx).unwrap(), 1);
    cleanup(&mut policy, 1);
    let (second, _) = run(policy, 1);
    assert_ne!(first.history, second.history, "the generator carries on");
}

#[test]
fn bad_policy_names_and_parameters_are_refused_clearly() {
    let ctx = PolicyContext::new(1, 0);
    let err = |s: &PolicySpec| build(s, &ctx).err().expect("refused");
    assert!(matches!(
        err(&PolicySpec::named("lsp2")),
        PolicyError::UnknownPolicy { .. }
    ));
    assert_eq!(
        err(&spec("random", &[("speed", 3.into())])).to_string(),
        "policy 'random' has no parameter 'speed' (its parameters: seed, hover)"
    );
    assert_eq!(
        err(&spec("random", &[("seed", "abc".into())])).to_string(),
        "policy 'random' parameter 'seed' must be a non-negative integer, not \"abc\""
    );
    assert_eq!(
        err(&PolicySpec::named("script")),
        PolicyError::MissingScript
    );
    assert!(
        err(&spec("script", &[("script", "2:E".into())]))
            .to_string()
            .contains("no drone 2")
    );
}
