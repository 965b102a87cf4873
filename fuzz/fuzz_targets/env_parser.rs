//! Fuzz target for the `.env` parser (docs/env-format.md).
//!
//! Arbitrary bytes go to `env_file::parse` (as `&str` when they are UTF-8). It must never
//! panic. When it parses, `write` must give text that parses again, writing that again must give
//! the same text (write is canonical), and the written environment must be the parsed one
//! shifted so that its minimum x and y are 0.

#![no_main]

use libfuzzer_sys::fuzz_target;
use oprc::formats::env_file::{parse, write};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let parsed = parse(text);

    // Independent oracle: text made only of 'H', 'L', ' ' and '\n', with at least one cell,
    // is a valid `.env` file.
    let plain = text.chars().all(|c| matches!(c, 'H' | 'L' | ' ' | '\n'));
    let has_cell = text.contains(['H', 'L']);
    if plain && has_cell {
        assert!(parsed.is_ok(), "plain .env text refused: {parsed:?}");
    }

    let Ok(env) = parsed else {
        return;
    };

    // Each 'H' or 'L' is a cell of its own; nothing else is.
    let cells = text.chars().filter(|&c| c == 'H' || c == 'L').count();
    let close = text.chars().filter(|&c| c == 'H').count();
    assert_eq!(env.footprint().len(), cells, "cell count differs from the H/L count");
    assert_eq!(env.close_count(), close, "Close count differs from the H count");

    // Round trip: write, parse again, write again.
    let written = write(&env);
    let reparsed = match parse(&written) {
        Ok(e) => e,
        Err(e) => panic!("write output does not parse: {e}\nwritten: {written:?}"),
    };
    let rewritten = write(&reparsed);
    assert_eq!(written, rewritten, "write is not canonical");

    // The reparsed environment is the original shifted to minimum coordinates 0.
    let (x0, y0) = env.grid().origin();
    assert_eq!(reparsed.grid().origin(), (0, 0));
    assert_eq!(reparsed.footprint().len(), env.footprint().len());
    for (pos, patch) in env.patches() {
        let shifted = (pos.0 - x0, pos.1 - y0);
        assert_eq!(reparsed.patch(shifted), Some(patch), "cell {pos:?} lost by the round trip");
    }
    if (x0, y0) == (0, 0) {
        // docs/env-format.md: parse(write(e)) == e for every environment with minimum
        // coordinates 0.
        assert_eq!(reparsed, env);
    }
});
