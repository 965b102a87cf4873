//! Fuzz target for the generator spec reader (docs/generator-spec.md).
//!
//! Arbitrary bytes (as `&str` when they are UTF-8) go to `Generator::from_json`, which must
//! never panic. When a spec parses:
//! - its JSON (`serde_json::to_string`) reads back to an equal spec;
//! - a small one (see `small`) generates an environment from a seed taken from the input,
//!   without panicking; a generated environment is valid (connected from its default start).
//!   Large specs are only read: drawing a 10 000 × 10 000 map takes longer than one fuzz
//!   iteration should.

#![no_main]

use libfuzzer_sys::fuzz_target;
use oprc::generate::{Generator, Holes};
use oprc::world::rng::{Stream, seeded};

const SMALL: u32 = 48;

/// Whether every leaf is at most `SMALL` wide and high, with few holes, and mixtures are
/// shallow.
fn small(generator: &Generator, depth: u32) -> bool {
    let holes_ok = |h: &Option<Holes>| h.as_ref().is_none_or(|h| h.count <= 8 && h.max_radius <= 8);
    match generator {
        Generator::Bernoulli(b) => {
            b.width <= SMALL && b.height <= SMALL && b.border_variation <= 8 && holes_ok(&b.holes)
        }
        Generator::Clustered(c) => {
            c.width <= SMALL && c.height <= SMALL && c.border_variation <= 8 && holes_ok(&c.holes)
        }
        Generator::Mixture(branches) => {
            depth < 4 && branches.len() <= 8 && branches.iter().all(|b| small(&b.generator, depth + 1))
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(generator) = Generator::from_json(text) else {
        return;
    };
    let json = serde_json::to_string(&generator).expect("a spec serializes");
    let again = Generator::from_json(&json).expect("a spec's own JSON reads back");
    assert_eq!(again, generator, "{json}");
    if !small(&generator, 0) {
        return;
    }
    let seed = data.iter().fold(0u64, |h, &b| h.rotate_left(5) ^ u64::from(b));
    let mut rng = seeded(seed, Stream::Generator);
    if let Ok(made) = generator.generate(&mut rng) {
        let start = made.env.footprint().default_start();
        assert!(made.env.validate(start).is_ok(), "{json}: an invalid map");
    }
});
