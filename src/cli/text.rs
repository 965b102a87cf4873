//! Plain-text output: result summaries and North-up text maps for the terminal.

use crate::formats::result_line::ResultLine;
use crate::world::{DetailReq, DroneStatus, Patch, PatchInfo, WorldState};

/// A two-line human summary of one scenario.
pub fn describe_result(r: &ResultLine) -> String {
    let plural = |n: u64, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let ending = if r.completed {
        format!("covered in {} steps", r.time)
    } else {
        format!("NOT covered by the time limit ({} steps)", r.time)
    };
    let mut out = format!(
        "{}: {} by {} under policy {} (seed {}, dropout {})\n  {}, {}, {}; {} cells; {:.3} ms\n",
        r.env,
        ending,
        plural(u64::from(r.drones), "drone", "drones"),
        r.policy,
        r.seed,
        r.dropout,
        plural(r.decisions, "decision", "decisions"),
        plural(r.rejected, "rejected command", "rejected commands"),
        plural(r.failures as u64, "failure", "failures"),
        r.cells,
        r.wall_ms,
    );
    if let Some(path) = &r.replay {
        out.push_str(&format!("  replay written to {path}\n"));
    }
    out
}

/// The environment (left) and the knowledge map with the drones (right), North up.
///
/// Knowledge: `?` Unseen, `h` Classified Close, `H`/`L` covered; a drone shows as its id
/// (lower-case letters from 10 on would be ambiguous, so ids above 9 show as `*`).
pub fn side_by_side(world: &WorldState) -> String {
    let env = world.env();
    let grid = env.grid();
    let (x0, y0) = grid.origin();
    let mut out = String::new();
    for y in (y0..y0 + grid.height()).rev() {
        let truth: String = (x0..x0 + grid.width())
            .map(|x| match env.patch((x, y)) {
                Some(Patch(DetailReq::Close)) => 'H',
                Some(Patch(DetailReq::Far)) => 'L',
                None => ' ',
            })
            .collect();
        let known: String = (x0..x0 + grid.width())
            .map(|x| {
                let drone = world
                    .ensemble()
                    .iter()
                    .find(|(_, s)| s.position().ground == (x, y));
                if let Some((d, _)) = drone {
                    return char::from_digit(d.0, 10).unwrap_or('*');
                }
                match world.info().get((x, y)) {
                    None => ' ',
                    Some(PatchInfo::Unseen) => '?',
                    Some(PatchInfo::Classified(_)) => 'h',
                    Some(PatchInfo::FullyObserved(Patch(DetailReq::Close))) => 'H',
                    Some(PatchInfo::FullyObserved(Patch(DetailReq::Far))) => 'L',
                }
            })
            .collect();
        out.push_str(&format!("  {truth}   {known}\n"));
    }
    for (d, status) in world.ensemble() {
        let p = status.position();
        let doing = match status {
            DroneStatus::Acting(a, r, _) => format!("{a}, {r} steps left"),
            _ => "waiting".to_string(),
        };
        out.push_str(&format!(
            "  {d} at ({}, {}) {:?}: {doing}\n",
            p.ground.0, p.ground.1, p.altitude
        ));
    }
    out
}
