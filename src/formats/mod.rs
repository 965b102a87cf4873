//! File formats: `.env` environments and replay files, and atomic writes.
//!
//! Parsing and writing are on strings; only [`atomic`] and the `read_*` helpers touch files.

pub mod atomic;
pub mod env_file;
pub mod replay;
pub mod result_line;
pub mod results_file;
