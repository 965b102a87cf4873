//! Plane geometry for the kinds drawn at an angle (rows, linear, coast): directions from
//! degrees, cell centres in a rotated frame, position-keyed random numbers and a rough
//! profile.
//!
//! Everything here is built from +, −, ×, ÷, √ and floor, which IEEE 754 rounds the same on every
//! machine. `f64::sin` calls the platform's libm, whose last bit may differ between systems,
//! and a cell on a stripe's edge would then change kind: the same seed must give the same
//! bytes everywhere.

use rand_chacha::rand_core::Rng;

use crate::world::Position;
use crate::world::rng::unit_float;

/// How much smaller each finer level of a [`Profile`]'s displacements is.
const DECAY: f64 = 0.6;

/// Taylor terms of sin and cos up to x¹⁷ and x¹⁶: on [0, π/4] the next term is below 10⁻¹⁷.
const TERMS: usize = 9;

/// sin and cos of `x` radians, `x` within [0, π/4].
fn sin_cos_small(x: f64) -> (f64, f64) {
    let x2 = x * x;
    // Horner from the highest term: sin = x(1 − x²/(2·3)(1 − x²/(4·5)(…))), cos likewise.
    let (mut s, mut c) = (1.0, 1.0);
    for k in (1..TERMS).rev() {
        let k = k as f64;
        s = 1.0 - x2 / ((2.0 * k) * (2.0 * k + 1.0)) * s;
        c = 1.0 - x2 / ((2.0 * k - 1.0) * (2.0 * k)) * c;
    }
    (x * s, c)
}

/// The unit vector `degrees` anticlockwise from East (x grows East, y North): (cos, sin).
///
/// ```
/// use oprc::generate::direction;
/// let (c, s) = direction(30.0);
/// assert!((c - 3f64.sqrt() / 2.0).abs() < 1e-15 && (s - 0.5).abs() < 1e-15);
/// assert_eq!(direction(90.0), (0.0, 1.0));
/// assert_eq!(direction(-90.0), (0.0, -1.0));
/// ```
pub fn direction(degrees: f64) -> (f64, f64) {
    let turn = degrees.rem_euclid(360.0);
    let quadrant = ((turn / 90.0).floor() as i32).clamp(0, 3);
    let t = (turn - 90.0 * f64::from(quadrant)).max(0.0);
    let (c, s) = if t <= 45.0 {
        let (s, c) = sin_cos_small(t * (std::f64::consts::PI / 180.0));
        (c, s)
    } else {
        sin_cos_small((90.0 - t) * (std::f64::consts::PI / 180.0))
    };
    match quadrant {
        0 => (c, s),
        1 => (-s, c),
        2 => (-c, -s),
        _ => (s, -c),
    }
}

/// A direction drawn uniformly within ± `jitter` degrees of `degrees`.
pub fn jittered(rng: &mut impl Rng, degrees: f64, jitter: f64) -> f64 {
    degrees + jitter * (2.0 * unit_float(rng) - 1.0)
}

/// sin of `turns` full turns (1 turn = 2π).
pub fn sin_turns(turns: f64) -> f64 {
    direction(360.0 * (turns - turns.floor())).1
}

/// A uniform number in [0, 1) fixed by `salt` and two integers (SplitMix64 of their mix): a
/// stripe's k-th segment gets the same draw whatever order the cells are visited in.
pub fn unit_at(salt: u64, i: i64, j: i64) -> f64 {
    let mut z = salt
        ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// Coordinates of cell centres along and across a direction, about an origin.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    origin: (f64, f64),
    along: (f64, f64),
}

impl Frame {
    /// The frame about `origin` whose along axis points `degrees` from East.
    pub fn through(origin: (f64, f64), degrees: f64) -> Frame {
        Frame {
            origin,
            along: direction(degrees),
        }
    }
    /// The frame about the centre of a `width × height` box.
    pub fn centred(width: u32, height: u32, degrees: f64) -> Frame {
        Frame::through((f64::from(width) / 2.0, f64::from(height) / 2.0), degrees)
    }
    /// Offsets of the centre of `p` from the origin: (along, across), the across axis 90°
    /// anticlockwise from the along one.
    pub fn coordinates(&self, (x, y): Position) -> (f64, f64) {
        let dx = f64::from(x) + 0.5 - self.origin.0;
        let dy = f64::from(y) + 0.5 - self.origin.1;
        let (c, s) = self.along;
        (c * dx + s * dy, c * dy - s * dx)
    }
}

/// Half the diagonal of a `width × height` box, plus a cell: no cell centre is farther than
/// this from the box centre along any axis.
pub fn half_diagonal(width: u32, height: u32) -> f64 {
    let (w, h) = (f64::from(width) / 2.0, f64::from(height) / 2.0);
    (w * w + h * h).sqrt() + 1.0
}

/// A rough line: offsets at evenly spaced points over [−reach, reach] by midpoint
/// displacement, the first level's displacements uniform within ± `amplitude` and each
/// finer level's 0.6 times the one before (a fractal profile with Hurst exponent about 0.74,
/// as rugged as a natural coastline), read between points by linear interpolation. Its ends
/// are 0 and no offset exceeds 2.5 × `amplitude`.
#[derive(Clone, Debug)]
pub struct Profile {
    reach: f64,
    offsets: Vec<f64>,
}

impl Profile {
    /// Enough levels that neighbouring points are at most one cell apart.
    pub fn draw(rng: &mut impl Rng, reach: f64, amplitude: f64) -> Profile {
        let mut segments = 1usize;
        while (segments as f64) < 2.0 * reach {
            segments *= 2;
        }
        let mut offsets = vec![0.0; segments + 1];
        let mut spread = amplitude;
        let mut step = segments;
        while step > 1 {
            let half = step / 2;
            for mid in (half..segments).step_by(step) {
                let mean = (offsets[mid - half] + offsets[mid + half]) / 2.0;
                offsets[mid] = mean + spread * (2.0 * unit_float(rng) - 1.0);
            }
            spread *= DECAY;
            step = half;
        }
        Profile { reach, offsets }
    }
    /// The offset at `t` within [−reach, reach] (clamped outside).
    pub fn at(&self, t: f64) -> f64 {
        let last = self.offsets.len() - 1;
        let place = ((t + self.reach) / (2.0 * self.reach) * last as f64).clamp(0.0, last as f64);
        let i = (place.floor() as usize).min(last - 1);
        let frac = place - i as f64;
        self.offsets[i] * (1.0 - frac) + self.offsets[i + 1] * frac
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::rng::{Stream, seeded};

    #[test]
    fn directions_match_the_platform_trigonometry_to_the_last_bits() {
        for tenth in -3600..=7200 {
            let degrees = f64::from(tenth) / 10.0;
            let (c, s) = direction(degrees);
            let (rs, rc) = degrees.to_radians().sin_cos();
            assert!(
                (c - rc).abs() < 1e-14 && (s - rs).abs() < 1e-14,
                "{degrees}°: ({c}, {s}) vs ({rc}, {rs})"
            );
        }
        assert_eq!(direction(0.0), (1.0, 0.0));
        assert_eq!(direction(180.0), (-1.0, 0.0));
        assert!((sin_turns(0.25) - 1.0).abs() < 1e-15 && sin_turns(-0.5).abs() < 1e-15);
    }

    #[test]
    fn position_keyed_draws_are_uniform_and_depend_on_every_key() {
        let draws: Vec<f64> = (0..10_000).map(|i| unit_at(7, i, -3)).collect();
        assert!(draws.iter().all(|&u| (0.0..1.0).contains(&u)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        assert_ne!(unit_at(7, 1, 2), unit_at(8, 1, 2));
        assert_ne!(unit_at(7, 1, 2), unit_at(7, 2, 1));
    }

    #[test]
    fn a_centred_frame_turns_cell_centres_about_the_box_centre() {
        let frame = Frame::centred(10, 6, 90.0);
        // The centre of cell (7, 3) is (7.5, 3.5), offset (2.5, 0.5) from (5, 3): along the
        // North axis 0.5, across (toward West) −2.5.
        let (along, across) = frame.coordinates((7, 3));
        assert!((along - 0.5).abs() < 1e-12 && (across + 2.5).abs() < 1e-12);
        assert!(half_diagonal(10, 6) > 34f64.sqrt());
    }

    #[test]
    fn a_profile_stays_within_its_bound_and_is_pinned_at_its_ends() {
        let profile = Profile::draw(&mut seeded(3, Stream::Generator), 40.0, 5.0);
        let samples: Vec<f64> = (-400..=400)
            .map(|i| profile.at(f64::from(i) / 10.0))
            .collect();
        assert!(
            samples.iter().all(|y| y.abs() < 12.5),
            "the spreads sum to under 2.5 × 5"
        );
        assert!(samples.iter().any(|y| y.abs() > 0.5), "it is rough");
        assert_eq!(profile.at(-40.0), 0.0);
        assert_eq!(
            profile.at(1e9),
            0.0,
            "clamped past the end, where it is pinned at 0"
        );
    }
}
