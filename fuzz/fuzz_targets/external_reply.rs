//! Fuzz target for the external policy protocol's reader (docs/external-policy.md).
//!
//! Arbitrary bytes, split into lines (as `&str` when they are UTF-8), go one line at a time
//! to `external::parse_reply`, which must never panic. The commands of a line that parses go
//! to the rules (`WorldState::update_state`) on a 3×3 map with three drones, one of them
//! failed: whatever drones they name and however often, the rules take or reject each one
//! (docs/rules.md, one time step), never panic, and count every command once.

#![no_main]

use std::sync::Arc;

use libfuzzer_sys::fuzz_target;
use oprc::formats::env_file::parse;
use oprc::policy::external::parse_reply;
use oprc::world::{Drone, WorldState};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let env = Arc::new(parse("LLL\nLHL\nLLL\n").expect("the 3x3 map parses"));
    let start = env.footprint().default_start();
    let mut world = WorldState::new(env, start, 3);
    world.fail(Drone(2));
    for line in text.split_inclusive('\n') {
        let Ok(commands) = parse_reply(line) else {
            continue;
        };
        let count = world.update_state(&commands);
        assert_eq!(
            (count.accepted + count.rejected) as usize,
            commands.len(),
            "{line:?}"
        );
    }
});
