//! The viewer's font, DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`):
//! the window and the CPU renderer draw it from the same bytes, and scenes are laid out with
//! its metrics, so text is placed the same way by both.

use std::sync::OnceLock;

/// The TrueType file.
pub const DEJAVU_SANS_TTF: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The parsed font, shared by every thread (parsing it takes a few milliseconds).
pub fn font() -> &'static fontdue::Font {
    static FONT: OnceLock<fontdue::Font> = OnceLock::new();
    FONT.get_or_init(|| {
        fontdue::Font::from_bytes(DEJAVU_SANS_TTF, fontdue::FontSettings::default())
            .expect("the embedded DejaVu Sans parses")
    })
}

/// The advance width in pixels of `text` set at `size` pixels.
pub fn text_width(text: &str, size: f32) -> f32 {
    let font = font();
    text.chars()
        .map(|ch| font.metrics(ch, size).advance_width)
        .sum()
}

/// Where the baseline of a line of text at `size` sits below the top of its line box: the
/// glyphs' box (ascent to descent) centred in a box `size` pixels tall.
pub fn baseline(size: f32) -> f32 {
    let (ascent, descent) = font()
        .horizontal_line_metrics(size)
        .map_or((size * 0.8, -size * 0.2), |m| (m.ascent, m.descent));
    (size - (ascent - descent)) / 2.0 + ascent
}

/// `text` cut to at most `width` pixels at `size`, with an ellipsis where it was cut.
pub fn fit(text: &str, size: f32, width: f32) -> String {
    if text_width(text, size) <= width {
        return text.to_string();
    }
    let ellipsis = text_width("…", size);
    let font = font();
    let mut used = 0.0;
    let mut out = String::new();
    for ch in text.chars() {
        let w = font.metrics(ch, size).advance_width;
        if used + w + ellipsis > width {
            break;
        }
        used += w;
        out.push(ch);
    }
    out.push('…');
    out
}
