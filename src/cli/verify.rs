//! `oprc verify`: re-simulate replays and compare with what they recorded.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use crate::formats::replay;

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Replay files (.json).
    #[arg(required = true)]
    replays: Vec<PathBuf>,
    /// Print only problems and the summary.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: VerifyArgs) -> anyhow::Result<i32> {
    let clock = Instant::now();
    let (mut ok, mut mismatched, mut unreadable) = (0usize, 0usize, 0usize);
    let mut out = String::new();
    for path in &args.replays {
        let checked = replay::read(path)
            .map_err(anyhow::Error::from)
            .and_then(|r| Ok((r.verify()?, r.result)));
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
                eprintln!("oprc: {e:#}");
            }
        }
    }
    out.push_str(&format!(
        "verified {} replays: {ok} ok, {mismatched} mismatched, {unreadable} unreadable ({:.3} s)\n",
        args.replays.len(),
        clock.elapsed().as_secs_f64()
    ));
    super::emit(&out)?;
    Ok(if mismatched + unreadable == 0 { 0 } else { 1 })
}
