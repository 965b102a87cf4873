//! The `.env` text format of oprc_env (docs/env-format.md).
//!
//! Line k (from 0) holds the cells with y = k, column j (from 0) the cells with x = j, so the
//! file reads upside down compared with a North-up map. `H` is Close, `L` is Far, a space is
//! out of bounds. Error messages count lines and columns from 1, as editors do.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::world::{DetailReq, EnvError, Environment, Patch};

#[derive(Debug, Error, PartialEq, Eq)]
pub enum EnvFileError {
    #[error(
        "line {line}, column {column}: unexpected character {found:?} (expected 'H' for Close, 'L' for Far or a space for out of bounds)"
    )]
    BadCharacter {
        line: usize,
        column: usize,
        found: char,
    },
    #[error("the file is empty")]
    Empty,
    #[error("the file has no cell: no 'H' or 'L'")]
    NoCells,
    #[error(
        "line {line}, column {column}: a cell farther than {} from the first line or column",
        i32::MAX
    )]
    TooFar { line: usize, column: usize },
    #[error("{0}")]
    Unusable(EnvError),
}

/// Parses `.env` text. Lines end in `\n` or `\r\n`; trailing spaces and empty lines mean
/// nothing.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::world::{DetailReq, Patch};
/// let env = parse("LLL\nLHL\nLLL").unwrap();
/// assert_eq!(env.footprint().len(), 9);
/// assert_eq!(env.patch((1, 1)), Some(Patch(DetailReq::Close)));
/// assert!(parse("LxL").is_err());
/// ```
pub fn parse(text: &str) -> Result<Environment, EnvFileError> {
    if text.is_empty() {
        return Err(EnvFileError::Empty);
    }
    let mut patches = Vec::new();
    for (y, line) in text.split('\n').enumerate() {
        let line = line.strip_suffix('\r').unwrap_or(line);
        for (x, c) in line.chars().enumerate() {
            let detail = match c {
                'H' => DetailReq::Close,
                'L' => DetailReq::Far,
                ' ' => continue,
                found => {
                    return Err(EnvFileError::BadCharacter {
                        line: y + 1,
                        column: x + 1,
                        found,
                    });
                }
            };
            let (Ok(x), Ok(y)) = (i32::try_from(x), i32::try_from(y)) else {
                return Err(EnvFileError::TooFar {
                    line: y + 1,
                    column: x + 1,
                });
            };
            patches.push(((x, y), Patch(detail)));
        }
    }
    Environment::from_patches(patches).map_err(|e| match e {
        EnvError::NoCells => EnvFileError::NoCells,
        other => EnvFileError::Unusable(other),
    })
}

/// Writes `.env` text: lines from the lowest y up, no trailing spaces, `\n` after each line.
/// An environment whose minimum x or y is not 0 is shifted so that it is.
///
/// ```
/// use oprc::formats::env_file::{parse, write};
/// let text = "  HLLH\nHHHLL\n";
/// assert_eq!(write(&parse(text).unwrap()), text);
/// ```
pub fn write(env: &Environment) -> String {
    let grid = env.grid();
    let (x0, y0) = grid.origin();
    let mut out = String::with_capacity(grid.len() + grid.height() as usize);
    for y in y0..y0 + grid.height() {
        let mut line: String = (x0..x0 + grid.width())
            .map(|x| match env.patch((x, y)) {
                Some(Patch(DetailReq::Close)) => 'H',
                Some(Patch(DetailReq::Far)) => 'L',
                None => ' ',
            })
            .collect();
        line.truncate(line.trim_end_matches(' ').len());
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// Reads and parses an `.env` file; the error names the file.
pub fn read(path: &Path) -> Result<Environment, ReadError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse(&text).map_err(|error| ReadError::Parse {
        path: path.display().to_string(),
        error,
    })
}

/// The `.env` files that `paths` name: a file is taken as given, a folder is read
/// recursively for files ending in `.env`, each folder's entries in byte order of their
/// names, so the list is the same on every machine. A file named twice is listed once.
pub fn find(paths: &[PathBuf]) -> Result<Vec<PathBuf>, FindError> {
    let mut found = Vec::new();
    for path in paths {
        let meta = std::fs::metadata(path).map_err(|e| FindError {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        if meta.is_dir() {
            let before = found.len();
            find_in(path, &mut found)?;
            if found.len() == before {
                return Err(FindError {
                    path: path.display().to_string(),
                    message: "the folder holds no .env file".to_string(),
                });
            }
        } else {
            found.push(path.clone());
        }
    }
    let mut seen = std::collections::HashSet::new();
    found.retain(|p| seen.insert(p.clone()));
    Ok(found)
}

fn find_in(dir: &Path, found: &mut Vec<PathBuf>) -> Result<(), FindError> {
    let fail = |e: std::io::Error| FindError {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    let mut entries = std::fs::read_dir(dir)
        .map_err(fail)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(fail)?;
    entries.sort();
    for entry in entries {
        if entry.is_dir() {
            find_in(&entry, found)?;
        } else if entry.extension().is_some_and(|e| e == "env") {
            found.push(entry);
        }
    }
    Ok(())
}

/// A path given to [`find`] that cannot be listed.
#[derive(Debug, Error)]
#[error("cannot read {path}: {message}")]
pub struct FindError {
    pub path: String,
    pub message: String,
}

#[derive(Debug, Error)]
pub enum ReadError {
    #[error("cannot read environment file {path}: {message}")]
    Io { path: String, message: String },
    #[error("environment file {path}: {error}")]
    Parse { path: String, error: EnvFileError },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crlf_trailing_spaces_and_trailing_empty_lines_mean_nothing() {
        let plain = parse("HL\nL").unwrap();
        assert_eq!(parse("HL  \r\nL\r\n\r\n\n").unwrap(), plain);
        assert_eq!(parse("HL\nL   \n   \n").unwrap(), plain);
    }

    #[test]
    fn line_k_holds_y_equals_k() {
        let env = parse("H\nLL\n").unwrap();
        assert_eq!(env.patch((0, 0)), Some(Patch(DetailReq::Close)));
        assert_eq!(env.patch((1, 1)), Some(Patch(DetailReq::Far)));
        assert_eq!(env.patch((1, 0)), None);
    }

    #[test]
    fn a_bad_character_is_named_with_its_line_and_column() {
        assert_eq!(
            parse("LL\nL\tH\n"),
            Err(EnvFileError::BadCharacter {
                line: 2,
                column: 2,
                found: '\t'
            })
        );
        assert_eq!(parse(""), Err(EnvFileError::Empty));
        assert_eq!(parse("  \n \n"), Err(EnvFileError::NoCells));
    }

    #[test]
    fn writing_shifts_an_environment_to_minimum_zero() {
        let env = parse("\n  H\n   L\n").unwrap();
        assert_eq!(env.grid().origin(), (2, 1));
        assert_eq!(write(&env), "H\n L\n");
    }

    #[test]
    fn empty_rows_inside_the_map_survive_the_round_trip() {
        let text = "HL\n\n L\n";
        let env = parse(text).unwrap();
        assert_eq!(write(&env), text);
        assert_eq!(parse(&write(&env)).unwrap(), env);
    }

    /// Two cells far apart on a few hundred kilobytes of text: the dense bounding box would
    /// need width × height slots (a 200 KB file once aborted allocating 20 GB).
    #[test]
    fn a_bounding_box_over_the_maximum_is_refused_at_once() {
        use crate::world::MAX_GRID_CELLS;
        let corners =
            |side: usize| format!("H{}{}H\n", "\n".repeat(side - 1), " ".repeat(side - 1));
        let too_large = parse(&corners(10_001)).unwrap_err();
        assert_eq!(
            too_large,
            EnvFileError::Unusable(EnvError::TooLarge {
                width: 10_001,
                height: 10_001
            })
        );
        assert!(
            too_large.to_string().contains("10001 × 10001"),
            "{too_large}"
        );
        let wide = parse(&corners(100_000)).unwrap_err();
        assert!(matches!(
            wide,
            EnvFileError::Unusable(EnvError::TooLarge { .. })
        ));
        // At the maximum it is a map.
        let at_most = parse(&corners(10_000)).unwrap();
        assert_eq!(at_most.grid().len(), MAX_GRID_CELLS);
    }
}
