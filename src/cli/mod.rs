//! The `oprc` command line: parse, call the library, print. Errors reach the user as one
//! sentence on stderr with a non-zero exit code.

mod batch;
mod bound;
mod demo;
mod export;
mod flags;
mod generate;
mod run;
mod summarize;
mod text;
mod verify;
mod view;

use std::io::Write;

use clap::{Parser, Subcommand};

use crate::policy::registry::registry;

#[derive(Parser, Debug)]
#[command(
    name = "oprc",
    version,
    about = "Multi-drone coverage simulator with two altitudes and unknown detail requirements",
    long_about = "Multi-drone coverage simulator with two altitudes and unknown detail \
                  requirements.\n\nWith no command, opens the viewer on a built-in demo (in the terminal without the viewer feature)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one scenario and print its result.
    Run(run::RunArgs),
    /// Write environments drawn from a generator spec, or describe datasets (--stats).
    Generate(generate::GenerateArgs),
    /// Run a policy over environments (files and folders), one JSON result line each.
    ///
    /// Lines are appended as scenarios end, so they come in completion order (`oprc
    /// summarize` and `sort` do not mind); an interrupted batch keeps every finished line and
    /// `--resume` goes on from there. A map that is invalid, a policy that panics or stalls
    /// gives a line with `"completed": false` and an `"error"`, and the batch goes on.
    Batch(batch::BatchArgs),
    /// Summarize batch results (JSON Lines) per policy, drone count and dropout.
    Summarize(summarize::SummarizeArgs),
    /// Print a lower bound on coverage time; --exact adds the optimum for one drone.
    Bound(bound::BoundArgs),
    /// Re-simulate replays and check that their recorded results hold.
    Verify(verify::VerifyArgs),
    /// Write PNG frames (and optionally an animated GIF) of a replay; needs no display.
    Export(export::ExportArgs),
    /// Open the viewer window on a replay (.json), or on an environment (.env) run live.
    View(view::ViewArgs),
    /// Run a policy live in the viewer window, or command the drones by hand (--manual).
    Play(view::PlayArgs),
    /// List the policies.
    Policies {
        /// Also list each policy's parameters.
        #[arg(long, short)]
        verbose: bool,
    },
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".to_string());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        say(&format!(
            "oprc: internal error{at}: {message} (this is a bug in oprc; please report it)"
        ));
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match cli.command {
        None if cfg!(feature = "viewer") => view::demo(),
        None => demo::run(),
        Some(Command::View(args)) => view::view(args),
        Some(Command::Play(args)) => view::play(args),
        Some(Command::Run(args)) => run::run(args),
        Some(Command::Batch(args)) => batch::run(args),
        Some(Command::Summarize(args)) => summarize::run(args),
        Some(Command::Verify(args)) => verify::run(args),
        Some(Command::Bound(args)) => bound::run(args),
        Some(Command::Generate(args)) => generate::run(args),
        Some(Command::Export(args)) => export::run(args),
        Some(Command::Policies { verbose }) => policies(verbose),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            report(&e);
            if flags::is_bad_flag(&e) { 2 } else { 1 }
        }
    }
}

/// Writes one line to stderr. A stderr that cannot be written (closed, a full disk) loses
/// the line rather than ending oprc with a panic, as `eprintln!` would.
pub(crate) fn say(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err
        .write_all(line.as_bytes())
        .and_then(|_| err.write_all(b"\n"));
}

/// Help and version go to stdout as clap writes them; every other clap error is cut to its
/// first line.
fn usage_error(e: clap::Error) -> i32 {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            // 0 only when the text was written: `oprc --help > /dev/full` fails.
            let written = e.print().and_then(|_| std::io::stdout().flush());
            match written {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                    say(&format!("oprc: cannot write the help: {e}"));
                    1
                }
                _ => 0,
            }
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            2
        }
        _ => {
            // clap's message is its first paragraph (a missing argument is named on the
            // lines after "were not provided:"); usage and tips follow a blank line.
            let rendered = e.render().to_string();
            let message: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let message = message.join(" ");
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            say(&format!("oprc: {message} (see 'oprc --help')"));
            2
        }
    }
}

/// Prints an error and its causes as one line on stderr. A cause whose text its wrapper
/// already shows is left out, so no message appears twice.
pub(crate) fn report(e: &anyhow::Error) {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    say(&format!(
        "oprc: {}",
        line.split_whitespace().collect::<Vec<_>>().join(" ")
    ));
}

/// Prints to stdout; a closed pipe (`oprc … | head`) is not an error.
pub(crate) fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn policies(verbose: bool) -> anyhow::Result<i32> {
    let entries = registry();
    const EXTERNAL: &str = "cmd:PROGRAM ARGS…";
    let width = entries
        .iter()
        .map(|e| e.name.len())
        .chain([EXTERNAL.chars().count()])
        .max()
        .unwrap_or(0);
    let mut out = String::new();
    for entry in entries {
        out.push_str(&format!("{:width$}  {}\n", entry.name, entry.summary));
        if verbose {
            for p in entry.params {
                out.push_str(&format!(
                    "{:width$}    --param {}=…  {} (default: {})\n",
                    "", p.name, p.doc, p.default
                ));
            }
        }
    }
    out.push_str(&format!(
        "{:width$}  a program in any language speaking JSON Lines on stdin/stdout (docs/external-policy.md), e.g. --policy \"cmd:python3 examples/python/sweep.py\"\n",
        EXTERNAL
    ));
    if verbose {
        let p = crate::policy::registry::EXTERNAL_TIMEOUT;
        out.push_str(&format!(
            "{:width$}    --param {}=…  {} (default: {})\n",
            "", p.name, p.doc, p.default
        ));
    }
    emit(&out)?;
    Ok(0)
}
