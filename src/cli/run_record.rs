//! What a run writes as it goes: `states.csv`, a row per sample (time,
//! every coordinate and speed, the multipliers by constraint name and the
//! outputs by name), streamed so that a run that fails keeps its rows, and
//! kept for the figures drawn when it ends.

use super::figures::Figure;
use std::fs::File;
use std::path::Path;

/// The column names of each group, in the order of a row.
#[derive(Clone, Debug, Default)]
pub struct Columns {
    /// The coordinates.
    pub coordinates: Vec<String>,
    /// The speeds.
    pub speeds: Vec<String>,
    /// The multipliers, by constraint name.
    pub multipliers: Vec<String>,
    /// The output values (a vector output's as `name.x`, `name.y`, `name.z`).
    pub outputs: Vec<String>,
}

impl Columns {
    /// The groups with their figures' titles and files, in row order.
    fn groups(&self) -> [(&'static str, &'static str, &[String]); 4] {
        [
            ("coordinates", "Coordinates", &self.coordinates),
            ("speeds", "Speeds", &self.speeds),
            ("multipliers", "Multipliers (constraint forces)", &self.multipliers),
            ("outputs", "Outputs", &self.outputs),
        ]
    }

    /// The number of values in a row after the time.
    pub fn width(&self) -> usize {
        self.groups().iter().map(|g| g.2.len()).sum()
    }
}

/// The rows written so far.
pub struct Record {
    csv: csv::Writer<File>,
    columns: Columns,
    t: Vec<f64>,
    rows: Vec<Vec<f64>>,
    /// The first write error: the run goes on, and it is reported at the end.
    failed: Option<String>,
}

impl Record {
    /// Starts `path` with its header.
    pub fn create(path: &Path, columns: Columns) -> Result<Record, String> {
        let mut csv = csv::Writer::from_path(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let header = std::iter::once("t").chain(
            columns
                .groups()
                .into_iter()
                .flat_map(|g| g.2.iter().map(String::as_str)),
        );
        csv.write_record(header)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Record {
            csv,
            columns,
            t: Vec::new(),
            rows: Vec::new(),
            failed: None,
        })
    }

    /// Appends the row `values` (in the order of [`Columns`]) at `t`.
    pub fn row(&mut self, t: f64, values: Vec<f64>) {
        debug_assert_eq!(values.len(), self.columns.width());
        if self.failed.is_none() {
            let fields = std::iter::once(t).chain(values.iter().copied()).map(|v| v.to_string());
            if let Err(e) = self.csv.write_record(fields) {
                self.failed = Some(e.to_string());
            }
        }
        self.t.push(t);
        self.rows.push(values);
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.t.len()
    }

    /// Flushes the file; an error of any write is reported here.
    pub fn finish(&mut self) -> Result<(), String> {
        if let Err(e) = self.csv.flush() {
            self.failed.get_or_insert(e.to_string());
        }
        match self.failed.take() {
            Some(e) => Err(format!("cannot write states.csv: {e}")),
            None => Ok(()),
        }
    }

    /// Draws a figure per non-empty group into `folder`, returning the files' names.
    pub fn figures(&self, folder: &Path) -> Result<Vec<String>, String> {
        let mut files = Vec::new();
        let mut at = 0;
        for (stem, title, names) in self.columns.groups() {
            let columns: Vec<Vec<f64>> = (at..at + names.len())
                .map(|j| self.rows.iter().map(|r| r[j]).collect())
                .collect();
            at += names.len();
            if names.is_empty() {
                continue;
            }
            let drawn = Figure {
                title,
                names,
                t: &self.t,
                columns,
            }
            .write(folder, stem)?;
            files.extend(drawn);
        }
        Ok(files)
    }
}
