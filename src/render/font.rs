//! The viewer's font, ProggyClean (MIT licence, `assets/ProggyClean-LICENSE.txt`): the font
//! macroquad embeds, so the window and the CPU renderer write the same letters.

/// The TrueType file.
pub const PROGGY_CLEAN_TTF: &[u8] = include_bytes!("../../assets/ProggyClean.ttf");
