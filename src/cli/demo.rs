//! `oprc` with no command: a built-in demo, the thesis's two simple policies on its 3×3 map
//! (figures 3.1 to 3.4), drawn in the terminal until the viewer window lands.

use std::sync::Arc;

use crate::formats::env_file;
use crate::policy::ScriptPolicy;
use crate::world::{Scenario, ScenarioConfig};

use super::text::side_by_side;

const THESIS_3X3: &str = include_str!("../../environments/thesis-fig3-1-3x3.env");

/// The thesis's command sequences for High Sweep First and Low Sweep on the 3×3 map.
const SCRIPTS: [(&str, &str); 2] = [
    ("High Sweep First (thesis 3.1.1)", "Ascend NE Descend"),
    ("Low Sweep (thesis 3.1.2)", "N N E S S E N N"),
];

pub fn run() -> anyhow::Result<i32> {
    let env = Arc::new(env_file::parse(THESIS_3X3)?);
    let mut out = String::from(
        "oprc demo: one drone covers the thesis's 3x3 map (Close centre), two ways.\n\
         Left: the environment (H = Close, L = Far). Right: what the drone knows\n\
         (? unseen, h Close seen only from High, H/L covered), with the drone as its id.\n",
    );
    for (name, script) in SCRIPTS {
        let policy = ScriptPolicy::parse(script, 1)?;
        let mut scenario = Scenario::new(Arc::clone(&env), policy, &ScenarioConfig::default())?;
        out.push_str(&format!("\n== {name}: script \"{script}\"\n"));
        loop {
            // Draw the moments a decision is due, and the end.
            if scenario.world().any_waiting() || scenario.is_over() {
                let map = side_by_side(scenario.world());
                out.push_str(&format!("t = {}\n{map}", scenario.time()));
            }
            if scenario.is_over() {
                break;
            }
            scenario.advance();
        }
        out.push_str(&format!("covered in {} steps\n", scenario.time()));
    }
    out.push_str(
        "\nTry: oprc run environments/thesis-fig3-1-3x3.env --script \"1:Ascend 1:NE 1:Descend\"\n",
    );
    super::emit(&out)?;
    Ok(0)
}
