//! Indexed colour for GIF frames: one fixed palette of 256 colours that holds the colours of
//! [`palette`] exactly, filled up with a 6×6×6 colour cube and a grey ramp for anti-aliased
//! edges and text. A fixed palette is
//! several times faster than a per-frame quantizer and keeps the map colours exact.

use std::sync::OnceLock;

use super::cpu::Image;
use super::palette;
use super::scene::Color;

/// The palette and its lookup table.
pub struct IndexedPalette {
    /// 256 RGB triples.
    rgb: Vec<[u8; 3]>,
    /// Palette index per colour with 5 bits a channel.
    table: Vec<u8>,
}

/// The colours that must come out exactly: the cells, the ink, the frames and every drone.
fn exact_colors() -> Vec<Color> {
    use palette::*;
    let mut colors = vec![
        BACKGROUND,
        PANEL,
        FRAME,
        CLOSE,
        FAR,
        UNSEEN,
        UNSEEN_MARK,
        INK,
        MUTED,
        TIMELINE_DONE,
        TIMELINE_TRACK,
        TICK,
        COMPLETION,
    ];
    colors.extend(DRONE_COLORS);
    colors.dedup();
    colors
}

fn bucket(r: u8, g: u8, b: u8) -> usize {
    ((r as usize >> 3) << 10) | ((g as usize >> 3) << 5) | (b as usize >> 3)
}

impl IndexedPalette {
    /// The palette, built once.
    pub fn get() -> &'static IndexedPalette {
        static PALETTE: OnceLock<IndexedPalette> = OnceLock::new();
        PALETTE.get_or_init(IndexedPalette::build)
    }

    fn build() -> IndexedPalette {
        let exact = exact_colors();
        let mut rgb: Vec<[u8; 3]> = exact.iter().map(|c| [c.r, c.g, c.b]).collect();
        for r in 0..6u8 {
            for g in 0..6u8 {
                for b in 0..6u8 {
                    rgb.push([r * 51, g * 51, b * 51]);
                }
            }
        }
        let mut level = 0u8;
        while rgb.len() < 256 {
            level = level.wrapping_add(9);
            rgb.push([level; 3]);
        }
        rgb.truncate(256);
        let mut table = vec![0u8; 1 << 15];
        for (i, slot) in table.iter_mut().enumerate() {
            let centre = [
                ((i >> 10) as u8) << 3 | 4,
                (((i >> 5) & 31) as u8) << 3 | 4,
                ((i & 31) as u8) << 3 | 4,
            ];
            *slot = nearest(&rgb, centre);
        }
        // Every exact colour owns its bucket, so it maps to itself.
        for (i, c) in exact.iter().enumerate() {
            table[bucket(c.r, c.g, c.b)] = i as u8;
        }
        IndexedPalette { rgb, table }
    }

    /// The palette as the GIF encoder wants it: 768 bytes, RGB triples.
    pub fn bytes(&self) -> Vec<u8> {
        self.rgb.iter().flatten().copied().collect()
    }

    /// The palette index of every pixel of `image` (alpha ignored: frames are opaque).
    pub fn indices(&self, image: &Image) -> Vec<u8> {
        image
            .rgba
            .chunks_exact(4)
            .map(|p| self.table[bucket(p[0], p[1], p[2])])
            .collect()
    }

    /// The colour of a palette index.
    pub fn color(&self, index: u8) -> Color {
        let [r, g, b] = self.rgb[index as usize];
        Color::rgb(r, g, b)
    }
}

fn nearest(rgb: &[[u8; 3]], c: [u8; 3]) -> u8 {
    let d = |p: &[u8; 3]| {
        (0..3)
            .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
            .sum::<i32>()
    };
    (0..rgb.len()).min_by_key(|&i| d(&rgb[i])).unwrap_or(0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_drawing_colour_maps_to_itself() {
        let p = IndexedPalette::get();
        for c in exact_colors() {
            let image = Image {
                width: 1,
                height: 1,
                rgba: vec![c.r, c.g, c.b, 255],
            };
            assert_eq!(p.color(p.indices(&image)[0]), c);
        }
        assert_eq!(p.bytes().len(), 768);
    }
}
