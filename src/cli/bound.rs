//! `oprc bound`: the lower bound on coverage time and, for small maps, the exact optimum.

use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use serde_json::json;

use crate::bound::{MAX_EXACT_CELLS, exact_optimum, lower_bound};
use crate::formats::env_file;
use crate::world::{EnvError, Position};

#[derive(Args, Debug)]
pub struct BoundArgs {
    /// Environment file (.env).
    env: PathBuf,
    /// Number of drones the lower bound is for.
    #[arg(long, short, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    drones: u32,
    /// Start position instead of the default (the lowest x, then lowest y, in bounds).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = super::run::parse_position)]
    start: Option<Position>,
    /// Also compute the exact optimum for one drone that knows the map, and its actions
    /// (maps of at most 24 cells).
    #[arg(long)]
    exact: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(args: BoundArgs) -> anyhow::Result<i32> {
    let env = env_file::read(&args.env)?;
    let start = args
        .start
        .unwrap_or_else(|| env.footprint().default_start());
    env.validate(start).map_err(|e| match (&e, args.start) {
        (EnvError::StartOutOfBounds(_), Some((x, y))) => super::flags::bad_flag(format!(
            "--start {x},{y}: {e} in environment file {}",
            args.env.display()
        )),
        _ => anyhow::Error::from(e).context(format!("environment file {}", args.env.display())),
    })?;
    let cells = env.footprint().len();
    let exact = if args.exact {
        if args.drones != 1 {
            return Err(super::flags::bad_flag(format!(
                "--exact is for one drone; drop --drones {} or use --drones 1",
                args.drones
            )));
        }
        if cells > MAX_EXACT_CELLS {
            bail!("--exact handles maps up to {MAX_EXACT_CELLS} cells; this one has {cells}");
        }
        Some(exact_optimum(&env, start)?)
    } else {
        None
    };
    let bound = lower_bound(&env, start, args.drones);
    let name = args.env.display().to_string();
    let out = if args.json {
        let exact =
            exact.map(|e| json!({"time": e.time, "actions": e.actions, "script": e.script()}));
        let object = json!({
            "env": name,
            "drones": args.drones,
            "start": [start.0, start.1],
            "cells": cells,
            "lower_bound": {"distance": bound.distance, "work": bound.work, "value": bound.value()},
            "exact": exact,
        });
        format!("{object}\n")
    } else {
        let drones = match args.drones {
            1 => "1 drone".to_string(),
            n => format!("{n} drones"),
        };
        let mut text = format!(
            "{name}: lower bound {} steps for {drones} from ({}, {}) (distance {}, work {}); {cells} cells\n",
            bound.value(),
            start.0,
            start.1,
            bound.distance,
            bound.work,
        );
        if let Some(e) = exact {
            let route = if e.actions.is_empty() {
                "no action".to_string()
            } else {
                e.actions
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            text.push_str(&format!("  exact optimum {} steps: {route}\n", e.time));
        }
        text
    };
    super::emit(&out)?;
    Ok(0)
}
