//! Statistics that tell two datasets apart: size, Close fraction and how clustered the Close
//! cells are.

use crate::world::Environment;

/// Figures of one environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapStats {
    pub cells: usize,
    pub close_fraction: f64,
    /// Fraction of 8-neighbour pairs of cells with the same detail requirement (1 for a map of
    /// one kind; about p² + (1 − p)² for independent draws).
    pub agreement: f64,
}

impl MapStats {
    pub fn of(env: &Environment) -> MapStats {
        let cells = env.footprint().len();
        let close = env.close_count();
        // Each unordered pair once: the four forward neighbour offsets.
        let (mut pairs, mut agree) = (0usize, 0usize);
        for (pos, patch) in env.patches() {
            for (dx, dy) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
                if let Some(other) = env.patch((pos.0 + dx, pos.1 + dy)) {
                    pairs += 1;
                    agree += usize::from(other == patch);
                }
            }
        }
        MapStats {
            cells,
            close_fraction: close as f64 / cells as f64,
            agreement: if pairs == 0 {
                1.0
            } else {
                agree as f64 / pairs as f64
            },
        }
    }
}

/// Min, median and max of a list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
    pub mean: f64,
}

impl Spread {
    /// `None` for an empty list.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let mut v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            min: v[0],
            median,
            max: v[n - 1],
            mean: v.iter().sum::<f64>() / n as f64,
        })
    }
}

/// Figures of a dataset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DatasetStats {
    pub maps: usize,
    pub cells: Spread,
    pub close_fraction: Spread,
    pub agreement: Spread,
}

impl DatasetStats {
    /// `None` for an empty dataset.
    pub fn of(maps: &[MapStats]) -> Option<DatasetStats> {
        Some(DatasetStats {
            maps: maps.len(),
            cells: Spread::of(maps.iter().map(|m| m.cells as f64))?,
            close_fraction: Spread::of(maps.iter().map(|m| m.close_fraction))?,
            agreement: Spread::of(maps.iter().map(|m| m.agreement))?,
        })
    }
}
