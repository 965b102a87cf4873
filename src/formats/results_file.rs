//! A batch's results file (JSON Lines, docs/result-line.md) while a batch writes it: one writer at
//! a time, every line in it whole.
//!
//! - The writer holds an exclusive advisory lock (`flock`) on the file from opening to exit;
//!   a second batch on the same file is refused, so two batches never interleave, and a
//!   `--resume` never cuts off a line another batch is writing.
//! - A last line cut off by an interrupted write is removed on opening (a complete last line
//!   that only lacks its newline gets one), so the next line starts on a line of its own.
//! - Lines are read back one at a time (for `--resume`), never the whole file at once.
//! - A line is appended whole or not at all: when a write fails (a full disk), the file is
//!   put back to its last whole line.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::result_line::{ResultLine, ResultsError};

/// The longest line read back; a result line is a few hundred bytes.
pub const MAX_LINE: usize = 1 << 20;

#[derive(Debug, Error)]
pub enum ResultsFileError {
    #[error(
        "results file {path} is being written by another process (an oprc batch holds its \
         lock); wait for it to finish, or give each batch its own results file"
    )]
    Locked { path: String },
    #[error("cannot open results file {path}: {message}")]
    Io { path: String, message: String },
}

/// A results file open for appending, locked (see the module documentation).
#[derive(Debug)]
pub struct ResultsFile {
    file: File,
    path: PathBuf,
}

impl ResultsFile {
    /// Opens `path` (creating it), takes the lock, and removes a cut-off last line.
    pub fn open(path: &Path) -> Result<ResultsFile, ResultsFileError> {
        let io = |e: std::io::Error| ResultsFileError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let file = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(ResultsFileError::Locked {
                    path: path.display().to_string(),
                });
            }
            // A file system without locks: the file is still ours to write.
            Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {}
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        let mut results = ResultsFile {
            file,
            path: path.to_path_buf(),
        };
        results.mend_tail().map_err(io)?;
        Ok(results)
    }

    /// Removes a last line without its newline that is not a result line; gives one that is
    /// its newline.
    fn mend_tail(&mut self) -> std::io::Result<()> {
        let len = self.file.metadata()?.len();
        let Some(start) = self.last_line_start(len)? else {
            return Ok(());
        };
        let tail_len = len - start;
        let whole = tail_len <= MAX_LINE as u64 && {
            let mut tail = Vec::with_capacity(tail_len as usize);
            self.file.seek(SeekFrom::Start(start))?;
            (&self.file).take(tail_len).read_to_end(&mut tail)?;
            serde_json::from_slice::<ResultLine>(&tail).is_ok()
        };
        if whole {
            self.file.write_all(b"\n")
        } else {
            self.file.set_len(start)
        }
    }

    /// Where the last line starts, when the file does not end with a newline.
    fn last_line_start(&mut self, len: u64) -> std::io::Result<Option<u64>> {
        const CHUNK: u64 = 64 << 10;
        let mut end = len;
        let mut buf = vec![0u8; CHUNK as usize];
        while end > 0 {
            let from = end.saturating_sub(CHUNK);
            let chunk = &mut buf[..(end - from) as usize];
            self.file.seek(SeekFrom::Start(from))?;
            self.file.read_exact(chunk)?;
            if end == len && chunk.last() == Some(&b'\n') {
                return Ok(None);
            }
            if let Some(i) = chunk.iter().rposition(|&b| b == b'\n') {
                return Ok(Some(from + i as u64 + 1));
            }
            end = from;
        }
        Ok((len > 0).then_some(0))
    }

    /// Calls `each` with every line of the file, in order, one at a time; an error at the
    /// first line that is not a result line.
    pub fn for_each_line(&mut self, mut each: impl FnMut(ResultLine)) -> Result<(), ResultsError> {
        let path = self.path.display().to_string();
        let io = |e: std::io::Error| ResultsError::Io {
            path: path.clone(),
            message: e.to_string(),
        };
        self.file.seek(SeekFrom::Start(0)).map_err(io)?;
        let mut reader = BufReader::new(&self.file);
        let mut buf = Vec::new();
        for number in 1.. {
            buf.clear();
            let n = (&mut reader)
                .take(MAX_LINE as u64 + 1)
                .read_until(b'\n', &mut buf)
                .map_err(io)?;
            if n == 0 {
                return Ok(());
            }
            let bad = |message: String| ResultsError::BadLine {
                path: path.clone(),
                line: number,
                message,
            };
            if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE {
                return Err(bad(format!("longer than {} MiB", MAX_LINE >> 20)));
            }
            if buf.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            each(serde_json::from_slice(&buf).map_err(|e| bad(e.to_string()))?);
        }
        Ok(())
    }

    /// Appends `line` whole, or not at all: after a failed write the file is cut back to
    /// where it ended.
    pub fn append(&mut self, line: &ResultLine) -> std::io::Result<()> {
        let mut text = serde_json::to_string(line).map_err(std::io::Error::other)?;
        text.push('\n');
        let len = self.file.metadata()?.len();
        if let Err(e) = self.file.write_all(text.as_bytes()) {
            // Shrinking needs no space, so this works on a full disk too.
            let _ = self.file.set_len(len);
            return Err(e);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(seed: u64) -> ResultLine {
        ResultLine {
            env: "a.env".into(),
            policy: "lsp".into(),
            seed,
            ..ResultLine::default()
        }
    }

    fn text(seeds: &[u64]) -> String {
        seeds
            .iter()
            .map(|&s| serde_json::to_string(&line(s)).unwrap() + "\n")
            .collect()
    }

    fn seeds_in(path: &Path) -> Vec<u64> {
        let mut seeds = Vec::new();
        ResultsFile::open(path)
            .unwrap()
            .for_each_line(|l| seeds.push(l.seed))
            .unwrap();
        seeds
    }

    #[test]
    fn a_cut_off_last_line_is_removed_and_a_whole_one_gets_its_newline() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        let whole = text(&[1, 2]);
        std::fs::write(&path, format!("{whole}{{\"env\": \"a.e")).unwrap();
        assert_eq!(seeds_in(&path), [1, 2]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
        std::fs::write(&path, whole.trim_end()).unwrap();
        assert_eq!(seeds_in(&path), [1, 2]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), whole);
        // A cut-off line longer than one chunk read back from the end, and the only line.
        std::fs::write(&path, "x".repeat(200_000)).unwrap();
        assert_eq!(seeds_in(&path), Vec::<u64>::new());
        assert_eq!(std::fs::metadata(&path).unwrap().len(), 0);
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        let mut first = ResultsFile::open(&path).unwrap();
        let second = ResultsFile::open(&path).unwrap_err();
        assert!(
            matches!(second, ResultsFileError::Locked { .. }),
            "{second}"
        );
        first.append(&line(7)).unwrap();
        drop(first);
        assert_eq!(seeds_in(&path), [7]);
    }

    #[test]
    fn a_bad_line_inside_the_file_is_an_error_with_its_number() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        std::fs::write(&path, format!("{}\nnot json\n{}", text(&[1]), text(&[2]))).unwrap();
        let mut file = ResultsFile::open(&path).unwrap();
        let e = file.for_each_line(|_| {}).unwrap_err();
        assert!(matches!(e, ResultsError::BadLine { line: 3, .. }), "{e}");
    }
}
