//! Fuzz target for the replay reader (docs/replay.md).
//!
//! Arbitrary bytes (as `&str` when they are UTF-8) go to `Replay::from_json`, which must never
//! panic. When it parses:
//! - `verify()` re-simulates it and must not panic (an error is fine). It is skipped for
//!   replays that would take the fuzzer too long or too much memory (see `too_big`).
//! - `to_json()` must give JSON that `from_json` reads back to the same replay.

#![no_main]

use libfuzzer_sys::fuzz_target;
use oprc::formats::replay::Replay;

/// Replays too big to re-simulate inside one fuzz iteration. (Long time limits are fine: the
/// engine skips the steps in which a playback has nothing to do.)
fn too_big(replay: &Replay) -> bool {
    replay.drones > 1_000 || replay.environment.len() > 10_000
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(replay) = Replay::from_json(text) else {
        return;
    };

    if !too_big(&replay) {
        let _ = replay.verify();
    }

    let json = replay.to_json();
    match Replay::from_json(&json) {
        Ok(again) => assert_eq!(again, replay, "to_json/from_json changed the replay\n{json}"),
        Err(e) => panic!("to_json output does not read back: {e}\n{json}"),
    }
});
