//! `adaptive`: a policy that learns, from one scenario to the next, which strategy suits the
//! maps it is deployed on (thesis chapter 4, the PersistentPolicy).
//!
//! **What it believes.** After each scenario it reads the map as the drones left it (every
//! cell seen by then is Close or Far) and keeps the Close density and how clustered the Close
//! cells are (the share of 4-neighbour pairs of known cells that agree, 0.5 for a checkerboard
//! of p = 0.5, 1 for solid blocks), and the scenario's cost: its coverage time (the last
//! decision's time) over the lower bound of that map ([`crate::bound::lower_bound`]).
//!
//! **What it chooses.** Every scenario is flown by one of a few fixed strategies, the arms:
//! `online` as it is (close_percent 50), `lsp` (sweep Low, best when most cells are Close),
//! `online` with close_percent 30 and 70 (when to scan High first versus sweep Low), and
//! `hsfp` (scan everything High first). The choice is a contextual bandit: the context is the
//! Close density of the last scenario's map (the belief about the next one). Each arm keeps
//! its trials (density, cost); near a density `d` a trial counts with the Gaussian weight
//! `exp(−((density − d) / bandwidth)² / 2)` (bandwidth 0.1), giving each arm weighted tries
//! and a weighted mean cost. An arm with less than half a try near `d` is tried first, in the
//! order above; then the arm with the lowest optimistic cost is flown: `mean − exploration ·
//! best mean · sqrt(ln n / tries)` (UCB1 with a small exploration weight, 0.05: where the
//! choice matters the arms' costs differ by more than 5 %, so a weak arm is rarely tried
//! again). Both are parameters ([`Tuning`]); the defaults were the best of a small grid
//! on the datasets of the README (`docs/experiments.md`).
//! A new distribution has other densities, so its trials are its own: after a switch the arms are tried afresh at
//! once, and a return to an earlier distribution finds what was learned there. (The density
//! of a map is known only once it is flown; the scenario right after a switch is flown with
//! the old distribution's choice.)
//! The first scenario, with nothing learned, is plain `online`, so `adaptive` starts exactly
//! as `online` does.
//!
//! **State.** [`AdaptivePolicy::state`] is versioned JSON (`--save-policy-state`, read back
//! with `--policy-state`); the scenario that just ended is folded in when it is written.

use serde::{Deserialize, Serialize};

use crate::bound::lower_bound;
use crate::world::{
    DetailReq, Environment, NextActions, Patch, PatchInfo, Position, Time, WorldView,
};

use super::{NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError, PolicySpec, build};

/// Version of the state file; a file of another version is refused.
pub const STATE_VERSION: u32 = 1;

crate::policy_params! {
    /// How the bandit weighs what it learned (`--param bandwidth=…`, `--param exploration=…`).
    #[derive(Copy)]
    pub struct Tuning {
        bandwidth: f64 = 0.1, check positive;
            "how far apart (in Close density) two maps may be for what one taught to count for the other",
        exploration: f64 = 0.05, check non_negative;
            "UCB1 exploration weight, as a share of the best mean cost",
    }
}

fn positive(v: &f64) -> Result<(), &'static str> {
    if v.is_finite() && *v > 0.0 {
        Ok(())
    } else {
        Err("a positive number")
    }
}

fn non_negative(v: &f64) -> Result<(), &'static str> {
    if v.is_finite() && *v >= 0.0 {
        Ok(())
    } else {
        Err("a number of at least 0")
    }
}

impl NamedPolicy for AdaptivePolicy {
    const NAME: &'static str = "adaptive";
    const SUMMARY: &'static str = "learns across scenarios (batch --persistent): per Close density of the maps met, a bandit over online, lsp, online with close_percent 30 and 70, and hsfp; starts as online";
    type Params = Tuning;
    fn build(tuning: Tuning, ctx: &PolicyContext) -> Result<AdaptivePolicy, PolicyError> {
        AdaptivePolicy::new(Learned::default(), tuning, *ctx)
    }
}

/// Kernel-weighted tries below which an arm counts as untried near a density.
const UNTRIED: f64 = 0.5;

/// The fixed strategies `adaptive` chooses among, in the order a new bin tries them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    Online,
    Lsp,
    Online30,
    Online70,
    Hsfp,
}

impl Arm {
    pub const ALL: [Arm; 5] = [
        Arm::Online,
        Arm::Lsp,
        Arm::Online30,
        Arm::Online70,
        Arm::Hsfp,
    ];

    /// The arm as the registry builds it.
    pub fn spec(self) -> PolicySpec {
        match self {
            Arm::Online => PolicySpec::named("online"),
            Arm::Online30 => PolicySpec::named("online").with("close_percent", 30),
            Arm::Online70 => PolicySpec::named("online").with("close_percent", 70),
            Arm::Lsp => PolicySpec::named("lsp"),
            Arm::Hsfp => PolicySpec::named("hsfp"),
        }
    }
}

/// One scenario an arm flew: the Close density of its map and its cost.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trial {
    pub density: f64,
    /// Coverage time / lower bound.
    pub cost: f64,
}

/// Everything `adaptive` carries between scenarios; serialised as its state file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Learned {
    pub version: u32,
    /// Scenarios learned from.
    pub scenarios: u32,
    /// Close density of the last scenario's map (what the next one is expected to be like).
    pub density: Option<f64>,
    /// Neighbour agreement of the last scenario's map.
    pub agreement: Option<f64>,
    /// Running means over every scenario learned from.
    pub mean_density: f64,
    pub mean_agreement: f64,
    /// Per arm of [`Arm::ALL`], in that order, its last `MAX_TRIALS` (500) trials.
    pub trials: Vec<Vec<Trial>>,
}

/// Trials kept per arm; older ones are forgotten.
pub const MAX_TRIALS: usize = 500;

impl Default for Learned {
    fn default() -> Learned {
        Learned {
            version: STATE_VERSION,
            scenarios: 0,
            density: None,
            agreement: None,
            mean_density: 0.0,
            mean_agreement: 0.0,
            trials: vec![Vec::new(); Arm::ALL.len()],
        }
    }
}

/// An arm's record near one density: kernel-weighted tries and mean cost.
#[derive(Clone, Copy, Debug)]
struct Near {
    tries: f64,
    mean_cost: f64,
}

impl Learned {
    /// Parses a state file's contents.
    pub fn from_json(value: &serde_json::Value) -> Result<Learned, String> {
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(STATE_VERSION)) {
            return Err(format!(
                "not an adaptive policy state of version {STATE_VERSION} (its \"version\" is {})",
                value
                    .get("version")
                    .map_or("missing".to_string(), |v| v.to_string())
            ));
        }
        let learned: Learned = serde_json::from_value(value.clone())
            .map_err(|e| format!("not an adaptive policy state: {e}"))?;
        if learned.trials.len() != Arm::ALL.len() {
            return Err(format!(
                "not an adaptive policy state: expected the trials of {} arms",
                Arm::ALL.len()
            ));
        }
        Ok(learned)
    }

    /// Folds one scenario in.
    fn learn(&mut self, seen: &Seen, arm: Arm) {
        let n = f64::from(self.scenarios);
        self.mean_density = (self.mean_density * n + seen.density) / (n + 1.0);
        self.mean_agreement = (self.mean_agreement * n + seen.agreement) / (n + 1.0);
        self.scenarios += 1;
        if let Some(cost) = seen.cost {
            let index = Arm::ALL.iter().position(|&a| a == arm).unwrap_or(0);
            let trials = &mut self.trials[index];
            if trials.len() == MAX_TRIALS {
                trials.remove(0);
            }
            trials.push(Trial {
                density: seen.density,
                cost,
            });
        }
        self.density = Some(seen.density);
        self.agreement = Some(seen.agreement);
    }

    /// How each arm did on maps of about `density`.
    fn near(&self, density: f64, bandwidth: f64) -> Vec<Near> {
        self.trials
            .iter()
            .map(|trials| {
                let (mut weight, mut cost) = (0.0, 0.0);
                for t in trials {
                    let z = (t.density - density) / bandwidth;
                    let w = (-0.5 * z * z).exp();
                    weight += w;
                    cost += w * t.cost;
                }
                Near {
                    tries: weight,
                    mean_cost: if weight > 0.0 { cost / weight } else { 0.0 },
                }
            })
            .collect()
    }

    /// The arm for the next scenario.
    pub fn choose(&self, tuning: Tuning) -> Arm {
        let Some(density) = self.density else {
            return Arm::Online;
        };
        let arms = self.near(density, tuning.bandwidth);
        if let Some(k) = arms.iter().position(|r| r.tries < UNTRIED) {
            return Arm::ALL[k];
        }
        let total: f64 = arms.iter().map(|r| r.tries).sum();
        let best = arms
            .iter()
            .map(|r| r.mean_cost)
            .fold(f64::INFINITY, f64::min);
        let optimistic = |r: &Near| {
            r.mean_cost - tuning.exploration * best * (total.ln().max(0.0) / r.tries).sqrt()
        };
        let mut choice = 0;
        for k in 1..arms.len() {
            if optimistic(&arms[k]) < optimistic(&arms[choice]) {
                choice = k;
            }
        }
        Arm::ALL[choice]
    }
}

/// What the drones learned of the map in the scenario under way.
#[derive(Clone, Debug, Default)]
struct Seen {
    density: f64,
    agreement: f64,
    /// Coverage time over the lower bound, when a bound could be computed.
    cost: Option<f64>,
}

/// The map as last read in the scenario under way.
#[derive(Clone, Debug, Default)]
struct Watch {
    start: Option<Position>,
    drones: u32,
    last_time: Time,
    /// Read the map again once no more than this many cells are Unseen.
    reread_at: usize,
    /// Every in-bounds cell and whether it is known Close (Unseen counts as Far).
    cells: Vec<(Position, bool)>,
    known: usize,
    close: usize,
    pairs: usize,
    agreeing: usize,
}

impl Watch {
    fn observe(&mut self, view: &WorldView<'_>) {
        if self.start.is_none() {
            self.start = view.ensemble.first().map(|(_, s)| s.position().ground);
            self.drones = view.ensemble.len() as u32;
            self.reread_at = usize::MAX;
        }
        self.last_time = view.time;
        let unseen = view.info.unseen_count();
        if unseen > self.reread_at {
            return;
        }
        // Reading the whole map costs a pass over it: done when the Unseen cells have halved
        // since the last reading, so about log2(cells) times per scenario.
        self.reread_at = unseen / 2;
        let info = view.info;
        let close = |p: Position| match info.get(p) {
            Some(PatchInfo::Classified(DetailReq::Close)) => Some(true),
            Some(PatchInfo::FullyObserved(patch)) => Some(patch.detail() == DetailReq::Close),
            Some(PatchInfo::Classified(DetailReq::Far)) => Some(false),
            _ => None,
        };
        self.cells.clear();
        (self.known, self.close, self.pairs, self.agreeing) = (0, 0, 0, 0);
        for &p in info.footprint().positions() {
            let here = close(p);
            self.cells.push((p, here == Some(true)));
            let Some(here) = here else { continue };
            self.known += 1;
            self.close += usize::from(here);
            for q in [(p.0 + 1, p.1), (p.0, p.1 + 1)] {
                if let Some(there) = close(q) {
                    self.pairs += 1;
                    self.agreeing += usize::from(here == there);
                }
            }
        }
    }

    /// What the scenario showed, or `None` when it never asked the policy.
    fn seen(&self) -> Option<Seen> {
        let start = self.start?;
        if self.known == 0 {
            return None;
        }
        let env = Environment::from_patches(self.cells.iter().map(|&(p, close)| {
            (
                p,
                Patch(if close {
                    DetailReq::Close
                } else {
                    DetailReq::Far
                }),
            )
        }))
        .ok()?;
        let bound = lower_bound(&env, start, self.drones.max(1)).value();
        Some(Seen {
            density: self.close as f64 / self.known as f64,
            agreement: if self.pairs == 0 {
                1.0
            } else {
                self.agreeing as f64 / self.pairs as f64
            },
            cost: (bound > 0).then(|| self.last_time as f64 / bound as f64),
        })
    }
}

/// The `adaptive` policy (see the module documentation).
pub struct AdaptivePolicy {
    learned: Learned,
    tuning: Tuning,
    arm: Arm,
    inner: Box<dyn PersistentPolicy>,
    watch: Watch,
    /// What the arms are built with.
    ctx: PolicyContext,
}

impl AdaptivePolicy {
    /// Starts from what was learned before (a state file), or from nothing
    /// (`Learned::default()`).
    pub fn new(
        learned: Learned,
        tuning: Tuning,
        ctx: PolicyContext,
    ) -> Result<AdaptivePolicy, PolicyError> {
        let arm = learned.choose(tuning);
        Ok(AdaptivePolicy {
            learned,
            tuning,
            arm,
            inner: build(&arm.spec(), &ctx)?,
            watch: Watch::default(),
            ctx,
        })
    }

    /// The strategy flying the scenario under way.
    pub fn arm(&self) -> Arm {
        self.arm
    }

    /// What was learned, the scenario under way (or just ended) included.
    pub fn learned(&self) -> Learned {
        let mut learned = self.learned.clone();
        if let Some(seen) = self.watch.seen() {
            learned.learn(&seen, self.arm);
        }
        learned
    }
}

impl Policy for AdaptivePolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let commands = self.inner.next_move(view);
        // Only the steps that command something: they are the same whichever the stepping,
        // so what is learned is too.
        if !commands.is_empty() {
            self.watch.observe(view);
        }
        commands
    }
    fn wake_time(&self, now: Time) -> Option<Time> {
        self.inner.wake_time(now)
    }
    fn acts_when_drones_wait(&self) -> bool {
        self.inner.acts_when_drones_wait()
    }
}

impl PersistentPolicy for AdaptivePolicy {
    /// Learns from the scenario that ended, then picks the strategy for the next one.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.learned = self.learned();
        self.watch = Watch::default();
        self.arm = self.learned.choose(self.tuning);
        self.inner = build(&self.arm.spec(), &self.ctx)
            .expect("every arm is a policy of the registry with valid parameters");
    }

    fn state(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self.learned()).ok()
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<(), String> {
        *self = AdaptivePolicy::new(Learned::from_json(state)?, self.tuning, self.ctx)
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_trials(density: f64, costs: [&[f64]; 5]) -> Learned {
        let mut learned = Learned {
            density: Some(density),
            ..Learned::default()
        };
        for (k, costs) in costs.iter().enumerate() {
            learned.trials[k] = costs.iter().map(|&cost| Trial { density, cost }).collect();
        }
        learned
    }

    #[test]
    fn nothing_learned_flies_online_then_every_arm_is_tried_in_order() {
        assert_eq!(Learned::default().choose(Tuning::default()), Arm::Online);
        let learned = with_trials(0.8, [&[1.5], &[1.3], &[], &[], &[]]);
        assert_eq!(learned.choose(Tuning::default()), Arm::Online30);
    }

    #[test]
    fn the_cheapest_arm_wins_once_all_were_tried_and_far_trials_do_not_count() {
        let learned = with_trials(0.8, [&[1.5, 1.5], &[1.3, 1.3], &[1.5], &[1.6], &[1.7]]);
        assert_eq!(learned.choose(Tuning::default()), Arm::Lsp);
        // Moved to density 0.1, nothing tried there counts (weight exp(-0.5·14²)).
        let moved = Learned {
            density: Some(0.1),
            ..learned
        };
        assert_eq!(moved.choose(Tuning::default()), Arm::Online);
        assert!(moved.near(0.1, 0.05).iter().all(|n| n.tries < 1e-20));
    }

    #[test]
    fn a_state_round_trips_and_a_bad_one_is_refused() {
        let learned = with_trials(0.3, [&[2.0], &[3.0], &[], &[], &[]]);
        let json = serde_json::to_value(&learned).expect("serialises");
        assert_eq!(Learned::from_json(&json), Ok(learned));
        let wrong = serde_json::json!({"version": 2});
        assert_eq!(
            Learned::from_json(&wrong),
            Err("not an adaptive policy state of version 1 (its \"version\" is 2)".to_string())
        );
        let mut short = json.clone();
        short["trials"] = serde_json::json!([[]]);
        assert_eq!(
            Learned::from_json(&short),
            Err("not an adaptive policy state: expected the trials of 5 arms".to_string())
        );
    }
}
