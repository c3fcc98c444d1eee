//! `timeseries.csv`: one row per sample, written as the run goes.

use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};

use super::{ReportError, Table};

/// The table's file name inside the run's directory.
pub const TIMESERIES_FILE: &str = "timeseries.csv";

/// The run's time series: `DIR/timeseries.csv` on disk and the same rows in memory.
///
/// Every row is flushed to the operating system as it is pushed, so a run that
/// fails or is killed leaves a file holding the header and every complete row
/// pushed before that; there is nothing to finish. (The rows are not synced to
/// the disk itself, which a power cut could still lose.)
///
/// Values are written with the fewest digits that parse back to the same
/// `f64`, so the file round-trips exactly (`NaN`, `inf` and `-inf` included)
/// without a fixed precision that is too coarse for one column and noise for
/// another: in plain decimals (`0.0001`, `12.857142857142858`), and in
/// exponent form below 1e-4 or from 1e15 in magnitude (`3.2e-12`).
#[derive(Debug)]
pub struct Timeseries {
    path: PathBuf,
    writer: csv::Writer<File>,
    table: Table,
    // Reused for each value's text, so a push allocates nothing once warm.
    field: String,
    // Set by a failed write, after which the writer may hold part of a row that
    // the next push would extend into a malformed one.
    failed: bool,
}

impl Timeseries {
    /// Creates `dir` if needed and `dir/timeseries.csv` (replacing an earlier
    /// one), and writes the header of `columns`, which must be non-empty with
    /// distinct names.
    pub fn create<I>(dir: &Path, columns: I) -> Result<Self, ReportError>
    where
        I: IntoIterator,
        I::Item: Into<String>,
    {
        Self::create_named(dir, TIMESERIES_FILE, columns)
    }

    /// As [`create`](Self::create), for a table named `file` in `dir`.
    pub fn create_named<I>(dir: &Path, file: &str, columns: I) -> Result<Self, ReportError>
    where
        I: IntoIterator,
        I::Item: Into<String>,
    {
        let path = dir.join(file);
        let columns: Vec<String> = columns.into_iter().map(Into::into).collect();
        check_columns(&path, &columns)?;
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            path: dir.to_path_buf(),
            action: "create the directory",
            source,
        })?;
        let file = File::create(&path).map_err(|source| ReportError::Io {
            path: path.clone(),
            action: "create the file",
            source,
        })?;
        let mut writer = csv::Writer::from_writer(file);
        // Flushed at once so that a run failing before its first sample still
        // leaves a file saying what the columns were.
        writer
            .write_record(&columns)
            .and_then(|()| writer.flush().map_err(csv::Error::from))
            .map_err(|source| ReportError::Csv {
                path: path.clone(),
                what: "the header".into(),
                source,
            })?;
        Ok(Self {
            path,
            writer,
            table: Table::new(columns),
            field: String::new(),
            failed: false,
        })
    }

    /// Writes one row, one value per column in the header's order, and flushes
    /// it. A row of the wrong length is refused and nothing is written. After a
    /// failed write every later push is refused: the file then ends at the last
    /// complete row, possibly followed by part of the failed one.
    pub fn push(&mut self, row: &[f64]) -> Result<(), ReportError> {
        if self.failed {
            return Err(ReportError::Failed {
                path: self.path.clone(),
            });
        }
        let number = self.table.len() + 1;
        let expected = self.table.columns().len();
        if row.len() != expected {
            return Err(ReportError::RowLength {
                path: self.path.clone(),
                row: number,
                expected,
                found: row.len(),
            });
        }
        self.write(row).map_err(|source| {
            self.failed = true;
            ReportError::Csv {
                path: self.path.clone(),
                what: format!("row {number}"),
                source,
            }
        })?;
        self.table.push(row);
        Ok(())
    }

    fn write(&mut self, row: &[f64]) -> Result<(), csv::Error> {
        for value in row {
            self.field.clear();
            // Both forms are Rust's shortest round-trip digits; the exponent
            // keeps a residual of 1e-300 from taking 300 characters.
            // Writing to a `String` cannot fail.
            let _ = if value.is_finite() && *value != 0.0 && !(1e-4..1e15).contains(&value.abs()) {
                write!(self.field, "{value:e}")
            } else {
                write!(self.field, "{value}")
            };
            self.writer.write_field(&self.field)?;
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(self.writer.flush()?)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The rows pushed so far.
    pub fn table(&self) -> &Table {
        &self.table
    }
}

fn check_columns(path: &Path, columns: &[String]) -> Result<(), ReportError> {
    if columns.is_empty() {
        return Err(ReportError::NoColumns { path: path.into() });
    }
    for (i, column) in columns.iter().enumerate() {
        if columns[..i].contains(column) {
            return Err(ReportError::DuplicateColumn {
                path: path.into(),
                column: column.clone(),
            });
        }
    }
    Ok(())
}
