//! `oprc verify`: re-simulate replays and compare with what they recorded.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use crate::formats::replay;
use crate::policy::{Programs, RerunError, rerun};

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
    /// With --rerun: start the program a replay's external policy (`cmd:…`) names. Without
    /// it such a replay is not re-run: a replay, often someone else's, never starts a program
    /// by itself.
    #[arg(long, requires = "rerun")]
    allow_cmd: bool,
}

pub fn run(args: VerifyArgs) -> anyhow::Result<i32> {
    let clock = Instant::now();
    let (mut ok, mut mismatched, mut unreadable, mut refused) = (0usize, 0usize, 0usize, 0usize);
    let programs = if args.allow_cmd {
        Programs::Allow
    } else {
        Programs::Refuse
    };
    let mut out = String::new();
    for path in &args.replays {
        let checked = replay::read(path)
            .map_err(anyhow::Error::from)
            .and_then(|r| {
                let check = || -> anyhow::Result<Vec<String>> {
                    let mut problems = r.verify()?;
                    if args.rerun {
                        let again = rerun(&r, programs)?;
                        if again.replay.to_json() != r.to_json() {
                            let mut problem = format!(
                                "running policy '{}' again with seed {} records a different replay",
                                r.policy.name, r.seed
                            );
                            if let Some((error, t)) = &again.error {
                                problem.push_str(&format!(": it stopped at t = {t}: {error}"));
                            }
                            problems.push(problem);
                        }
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
                let program = e.chain().any(|c| {
                    matches!(
                        c.downcast_ref::<RerunError>(),
                        Some(RerunError::ProgramNotAllowed(_))
                    )
                });
                if program {
                    refused += 1;
                } else {
                    unreadable += 1;
                }
                super::report(&e);
            }
        }
    }
    // One replay's line says it all; several get a summary.
    if args.replays.len() > 1 {
        let not_rerun = if refused > 0 {
            format!(", {refused} not re-run (their policy is a program; see --allow-cmd)")
        } else {
            String::new()
        };
        out.push_str(&format!(
            "verified {} replays: {ok} ok, {mismatched} mismatched, {unreadable} unreadable{not_rerun} ({:.3} s)\n",
            args.replays.len(),
            clock.elapsed().as_secs_f64()
        ));
    }
    super::emit(&out)?;
    Ok(if mismatched + unreadable + refused == 0 {
        0
    } else {
        1
    })
}
