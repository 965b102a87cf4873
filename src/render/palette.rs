//! Every colour the viewer draws, in one place (docs/viewer.md, "Marks").
//!
//! The cell colours are told apart by lightness first (Close dark, Unseen mid-grey, Far
//! light), so they read for every kind of colour blindness and in greyscale; hue only adds
//! to that. The drone colours are Okabe and Ito's colour-blind-safe set, then Paul Tol's
//! muted and light sets; marks drawn over cells carry a dark outline and a white halo, so
//! they read on every cell colour.

use super::scene::Color;

/// The space around the panels.
pub const BACKGROUND: Color = Color::rgb(242, 242, 242);
/// A panel's ground: out of bounds on a map (thesis: white), the side panel's sections.
pub const PANEL: Color = Color::rgb(255, 255, 255);
/// A panel's frame and the lines of tables and axes.
pub const FRAME: Color = Color::rgb(190, 190, 190);
/// A Close cell ("high scrutiny", `H`): dark.
pub const CLOSE: Color = Color::rgb(165, 55, 45);
/// A Far cell ("low scrutiny", `L`): light.
pub const FAR: Color = Color::rgb(200, 228, 180);
/// An Unseen cell, and the half of a Classified cell not yet covered: mid-grey.
pub const UNSEEN: Color = Color::rgb(150, 150, 150);
/// The `?` on an Unseen cell.
pub const UNSEEN_MARK: Color = Color::rgb(75, 75, 75);
/// Text, outlines of marks, the count badge, tree edges.
pub const INK: Color = Color::rgb(25, 25, 25);
/// Secondary text (units, hints).
pub const MUTED: Color = Color::rgb(105, 105, 105);
/// The light edge around marks, so dark marks read on Close cells.
pub const HALO: Color = Color::rgb(255, 255, 255);
/// A territory's tint over the knowledge map: light, so the knowledge colours still read;
/// the territory's outline, opaque, shows whose it is.
pub const TERRITORY_ALPHA: u8 = 70;
/// A trail's opacity: the past, drawn under the present.
pub const TRAIL_ALPHA: u8 = 210;
/// Tooltip and help boxes, over the maps.
pub const OVERLAY: Color = Color::rgba(255, 255, 255, 240);
/// A message for the user (a refused command).
pub const ALERT: Color = Color::rgb(170, 30, 0);
/// The first two runs in compare mode and on the coverage plot (Okabe–Ito blue and orange).
pub const RUN_COLORS: [Color; 2] = [Color::rgb(0, 114, 178), Color::rgb(230, 159, 0)];
/// The timeline's done part and its head.
pub const TIMELINE_DONE: Color = Color::rgb(150, 170, 205);
pub const TIMELINE_TRACK: Color = Color::rgb(222, 222, 222);
/// Decision ticks on the timeline.
pub const TICK: Color = Color::rgb(90, 90, 90);
/// The completion flag on the timeline (Okabe–Ito bluish green).
pub const COMPLETION: Color = Color::rgb(0, 158, 115);

/// One colour per drone: Okabe–Ito's seven (black left out: it is the outline colour), Paul
/// Tol's muted nine and his light eight; drone `k` takes entry `(k - 1) % 24`.
pub const DRONE_COLORS: [Color; 24] = [
    Color::rgb(230, 159, 0),
    Color::rgb(86, 180, 233),
    Color::rgb(0, 158, 115),
    Color::rgb(240, 228, 66),
    Color::rgb(0, 114, 178),
    Color::rgb(213, 94, 0),
    Color::rgb(204, 121, 167),
    Color::rgb(51, 34, 136),
    Color::rgb(136, 204, 238),
    Color::rgb(68, 170, 153),
    Color::rgb(17, 119, 51),
    Color::rgb(153, 153, 51),
    Color::rgb(221, 204, 119),
    Color::rgb(204, 102, 119),
    Color::rgb(136, 34, 85),
    Color::rgb(170, 68, 153),
    Color::rgb(119, 170, 221),
    Color::rgb(238, 136, 102),
    Color::rgb(238, 221, 136),
    Color::rgb(255, 170, 187),
    Color::rgb(153, 221, 255),
    Color::rgb(68, 187, 153),
    Color::rgb(187, 204, 51),
    Color::rgb(170, 170, 0),
];

/// The colour of drone `id` (ids from 1).
pub fn drone_color(id: crate::world::Drone) -> Color {
    DRONE_COLORS[(id.0.max(1) as usize - 1) % DRONE_COLORS.len()]
}

/// Ink that reads on `background`: dark on light colours, white on dark ones.
pub fn ink_on(background: Color) -> Color {
    if relative_luminance(background) > 0.33 {
        INK
    } else {
        HALO
    }
}

/// `c` with opacity `a`.
pub const fn with_alpha(c: Color, a: u8) -> Color {
    Color::rgba(c.r, c.g, c.b, a)
}

/// WCAG relative luminance in [0, 1].
pub fn relative_luminance(c: Color) -> f32 {
    let lin = |v: u8| {
        let v = v as f32 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c.r) + 0.7152 * lin(c.g) + 0.0722 * lin(c.b)
}
