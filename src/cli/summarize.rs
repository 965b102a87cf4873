//! `oprc summarize`: batch results (JSON Lines) as a table per policy, drone count and
//! dropout, and optionally a box plot.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;

use crate::batch::plot::ratio_box_plot;
use crate::batch::summary::{summarize, table};
use crate::formats::atomic::write_atomically;
use crate::formats::result_line;

#[derive(Args, Debug)]
pub struct SummarizeArgs {
    /// Result files written by `oprc batch` (or `oprc run --json`), in any line order.
    #[arg(required = true, value_name = "FILE.jsonl")]
    files: Vec<PathBuf>,
    /// Also draw a box plot of coverage time / lower bound per group into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

pub fn run(args: SummarizeArgs) -> anyhow::Result<i32> {
    if let Some(plot) = &args.plot
        && plot
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("svg"))
    {
        return Err(super::flags::bad_flag(format!(
            "--plot {}: only SVG plots are drawn; name the file .svg (convert it with e.g. rsvg-convert for a PNG)",
            plot.display()
        )));
    }
    let mut lines = Vec::new();
    for file in &args.files {
        lines.extend(result_line::read(file)?);
    }
    if lines.is_empty() {
        bail!("the results files hold no result line");
    }
    let groups = summarize(&lines);
    if let Some(plot) = &args.plot {
        let svg = ratio_box_plot(&groups).map_err(anyhow::Error::msg)?;
        write_atomically(plot, svg.as_bytes())
            .with_context(|| format!("cannot write plot {}", plot.display()))?;
    }
    super::emit(&table(&groups))?;
    Ok(0)
}
