//! `timeseries.csv`: one row per sample, written as the run goes.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::{ReportError, Table};

/// The table's file name inside the run's directory.
pub const TIMESERIES_FILE: &str = "timeseries.csv";

/// The run's time series: `DIR/timeseries.csv` on disk and the same rows in memory.
///
/// Rows go to the operating system whole, never part of one, and at most
/// [`WRITE_INTERVAL`] after they are pushed (at once when 64 KiB are waiting,
/// and when the table is dropped). So a run that fails leaves a file holding
/// the header and every row pushed, and one that is killed every row but
/// those of its last [`WRITE_INTERVAL`]; there is nothing to finish. (The
/// rows are not synced to the disk itself, which a power cut could still
/// lose.) Writing each row as it came cost a system call per row, an eighth
/// of the extension run's motion.
///
/// Values are written with the fewest digits that parse back to the same
/// `f64`, so the file round-trips exactly (`NaN`, `inf` and `-inf` included)
/// without a fixed precision that is too coarse for one column and noise for
/// another: in plain decimals (`0.0001`, `12.857142857142858`), and in
/// exponent form below 1e-4 or from 1e15 in magnitude (`3.2e-12`).
#[derive(Debug)]
pub struct Timeseries {
    path: PathBuf,
    // The hidden file written in its place until `persist`, if any.
    staged: Option<PathBuf>,
    file: File,
    // Whole rows of text not yet written to the file, and when it last was.
    pending: String,
    written: Instant,
    table: Table,
    // Set by a failed write, after which the file may end in part of a row
    // that the next push would extend into a malformed one.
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
        Self::open(dir, file, columns, false)
    }

    /// As [`create_named`](Self::create_named), but the rows go to a hidden
    /// file beside `dir/file` that [`persist`](Self::persist) renames over
    /// it: until then an earlier `dir/file` stays whole, and a table
    /// dropped unpersisted is deleted.
    pub fn replacing<I>(dir: &Path, file: &str, columns: I) -> Result<Self, ReportError>
    where
        I: IntoIterator,
        I::Item: Into<String>,
    {
        Self::open(dir, file, columns, true)
    }

    fn open<I>(dir: &Path, file: &str, columns: I, staged: bool) -> Result<Self, ReportError>
    where
        I: IntoIterator,
        I::Item: Into<String>,
    {
        let path = dir.join(file);
        let staged = staged.then(|| dir.join(format!(".{file}.{}.partial", std::process::id())));
        let columns: Vec<String> = columns.into_iter().map(Into::into).collect();
        check_columns(&path, &columns)?;
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            path: dir.to_path_buf(),
            action: "create the directory",
            source,
        })?;
        let written = staged.as_ref().unwrap_or(&path);
        let file = File::create(written).map_err(|source| ReportError::Io {
            path: written.clone(),
            action: "create the file",
            source,
        })?;
        // The csv crate quotes the names that need it; the values never do.
        let mut header = csv::Writer::from_writer(Vec::new());
        let header = header
            .write_record(&columns)
            .and_then(|()| header.into_inner().map_err(|e| e.into_error().into()))
            .map_err(|source| ReportError::Csv {
                path: path.clone(),
                what: "the header".into(),
                source,
            })?;
        let mut series = Self {
            path,
            staged,
            file,
            pending: String::from_utf8(header).expect("the header is the columns' UTF-8"),
            written: Instant::now(),
            table: Table::new(columns),
            failed: false,
        };
        // Written at once so that a run failing before its first sample still
        // leaves a file saying what the columns were.
        series.write_out().map_err(|source| ReportError::Csv {
            path: series.path.clone(),
            what: "the header".into(),
            source: source.into(),
        })?;
        Ok(series)
    }

    /// Writes one row, one value per column in the header's order. A row of
    /// the wrong length is refused and nothing is written. After a failed
    /// write every later push is refused: the file then ends at the last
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
        self.write(row)
            .map_err(|source| self.failure(format!("row {number}"), source))?;
        self.table.push(row);
        Ok(())
    }

    fn write(&mut self, row: &[f64]) -> std::io::Result<()> {
        let mut digits = zmij::Buffer::new();
        for (k, value) in row.iter().enumerate() {
            if k > 0 {
                self.pending.push(',');
            }
            // The shortest digits that read back to the same value, with an
            // exponent for the very small and the very large (a residual of
            // 1e-300 would otherwise take 300 characters).
            self.pending.push_str(digits.format(*value));
        }
        self.pending.push('\n');
        if self.written.elapsed() >= WRITE_INTERVAL || self.pending.len() >= WRITE_SIZE {
            self.write_out()?;
        }
        Ok(())
    }

    /// Hands every pushed row to the operating system now, rather than
    /// within [`WRITE_INTERVAL`].
    pub fn flush(&mut self) -> Result<(), ReportError> {
        if self.failed {
            return Err(ReportError::Failed {
                path: self.path.clone(),
            });
        }
        self.write_out()
            .map_err(|source| self.failure("the rows".into(), source))
    }

    /// Writes out every row and, for a table made by
    /// [`replacing`](Self::replacing), puts it in place of the earlier file.
    pub fn persist(mut self) -> Result<(), ReportError> {
        self.flush()?;
        let Some(staged) = self.staged.take() else {
            return Ok(());
        };
        let io = |action, source| ReportError::Io {
            path: self.path.clone(),
            action,
            source,
        };
        self.file.sync_all().map_err(|e| io("write the file", e))?;
        std::fs::rename(&staged, &self.path).map_err(|e| {
            let _ = std::fs::remove_file(&staged);
            io("replace the file", e)
        })
    }

    /// A failed write of `what`, after which every push is refused.
    fn failure(&mut self, what: String, source: std::io::Error) -> ReportError {
        self.failed = true;
        ReportError::Csv {
            path: self.path.clone(),
            what,
            source: source.into(),
        }
    }

    /// Hands the whole rows waiting in memory to the operating system.
    fn write_out(&mut self) -> std::io::Result<()> {
        self.file.write_all(self.pending.as_bytes())?;
        self.pending.clear();
        self.written = Instant::now();
        Ok(())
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

impl Drop for Timeseries {
    fn drop(&mut self) {
        // A failed write may have left part of a row waiting; the file then
        // ends at the last whole row instead.
        if !self.failed {
            let _ = self.write_out();
        }
        if let Some(staged) = &self.staged {
            let _ = std::fs::remove_file(staged);
        }
    }
}

/// The longest a pushed row waits in memory before it is written to the file.
pub const WRITE_INTERVAL: Duration = Duration::from_millis(50);

/// The most text that waits in memory, bytes.
const WRITE_SIZE: usize = 64 * 1024;

pub(super) fn check_columns(path: &Path, columns: &[String]) -> Result<(), ReportError> {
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
