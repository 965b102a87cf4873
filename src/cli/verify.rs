//! `oprc verify`: re-simulate replays and compare with what they recorded.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use crate::formats::replay;
use crate::policy::rerun;

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Replay files (.json).
    #[arg(required = true)]
    replays: Vec<PathBuf>,
    /// Print only problems and the summary.
    #[arg(long, short)]
    quiet: bool,
    /// Also run the recorded policy again with the recorded seed and options, and check that
    /// it records the same replay, byte for byte.
    #[arg(long)]
    rerun: bool,
}

pub fn run(args: VerifyArgs) -> anyhow::Result<i32> {
    let clock = Instant::now();
    let (mut ok, mut mismatched, mut unreadable) = (0usize, 0usize, 0usize);
    let mut out = String::new();
    for path in &args.replays {
        let checked = replay::read(path)
            .map_err(anyhow::Error::from)
            .and_then(|r| {
                let check = || -> anyhow::Result<Vec<String>> {
                    let mut problems = r.verify()?;
                    if args.rerun && rerun(&r)?.to_json() != r.to_json() {
                        problems.push(format!(
                            "running policy '{}' again with seed {} records a different replay",
                            r.policy.name, r.seed
                        ));
                    }
                    Ok(problems)
                };
                let problems = check().with_context(|| format!("replay {}", path.display()))?;
                Ok((problems, r.result))
            });
        match checked {
            Ok((problems, result)) if problems.is_empty() => {
                ok += 1;
                if !args.quiet {
                    let how = if result.completed {
                        "completed"
                    } else {
                        "incomplete"
                    };
                    out.push_str(&format!(
                        "ok        {}: {how} at t = {}\n",
                        path.display(),
                        result.time
                    ));
                }
            }
            Ok((problems, _)) => {
                mismatched += 1;
                out.push_str(&format!(
                    "MISMATCH  {}: {}\n",
                    path.display(),
                    problems.join("; ")
                ));
            }
            Err(e) => {
                unreadable += 1;
                super::report(&e);
            }
        }
    }
    // One replay's line says it all; several get a summary.
    if args.replays.len() > 1 {
        out.push_str(&format!(
        "verified {} replays: {ok} ok, {mismatched} mismatched, {unreadable} unreadable ({:.3} s)\n",
        args.replays.len(),
        clock.elapsed().as_secs_f64()
    ));
    }
    super::emit(&out)?;
    Ok(if mismatched + unreadable == 0 { 0 } else { 1 })
}
