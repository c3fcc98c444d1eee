//! Why writing a run's results failed; every case names the file it concerns.

use std::path::PathBuf;

/// Why a table or a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The file system refused an operation on `path`.
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What was being done, e.g. "create the directory".
        action: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV writer failed (in practice an I/O error while writing or flushing).
    #[error("{}: cannot write {what}: {source}", path.display())]
    Csv {
        /// The table file.
        path: PathBuf,
        /// "the header" or "row N".
        what: String,
        /// The underlying error.
        source: csv::Error,
    },
    /// A push after a failed write, refused because the file may end in part of a row.
    #[error("{}: an earlier row could not be written, so no more are", path.display())]
    Failed {
        /// The table file.
        path: PathBuf,
    },
    /// The table was given no columns.
    #[error("{}: a table needs at least one column", path.display())]
    NoColumns {
        /// The table file.
        path: PathBuf,
    },
    /// Two columns share a name, so lookups by name would be ambiguous.
    #[error("{}: the column `{column}` is named twice", path.display())]
    DuplicateColumn {
        /// The table file.
        path: PathBuf,
        /// The repeated name.
        column: String,
    },
    /// A row whose length is not the number of columns.
    #[error("{}: row {row} has {found} values, expected {expected} (one per column)", path.display())]
    RowLength {
        /// The table file.
        path: PathBuf,
        /// The row's number, counting from 1 (the header is not a row).
        row: usize,
        /// The number of columns.
        expected: usize,
        /// The number of values given.
        found: usize,
    },
    /// A figure asked for a column the table does not have.
    #[error("{}: no column `{column}` in the table (its columns: {known})", path.display())]
    UnknownColumn {
        /// The figure's files, without the extension.
        path: PathBuf,
        /// The name asked for.
        column: String,
        /// The table's columns, comma-separated.
        known: String,
    },
    /// A table read back holds something that is not a number.
    #[error("{}: line {line}, column `{column}`: `{text}` is not a number", path.display())]
    NotANumber {
        /// The table file.
        path: PathBuf,
        /// The line, counting the header as 1.
        line: usize,
        /// The column's name.
        column: String,
        /// What the cell holds.
        text: String,
    },
    /// The drawing backend failed.
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Draw {
        /// The image file.
        path: PathBuf,
        /// What the backend said.
        message: String,
    },
}
