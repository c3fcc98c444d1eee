//! The rows of a run held in memory, for the figures and summaries drawn from it.

use std::path::Path;

use super::ReportError;

/// Named columns of `f64`, one row per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    columns: Vec<String>,
    // Row-major and flat: one allocation growing by a row per sample, rather
    // than one per row or a reshuffle of every column per push.
    values: Vec<f64>,
}

impl Table {
    /// An empty table; the caller has checked that `columns` is non-empty with
    /// distinct names.
    pub(super) fn new(columns: Vec<String>) -> Self {
        // `rows` chunks by the column count, which must not be zero.
        debug_assert!(!columns.is_empty());
        Self {
            columns,
            values: Vec::new(),
        }
    }

    /// Reads a table a [`Timeseries`](super::Timeseries) wrote: its header,
    /// then rows of numbers (`NaN` and `inf` included). A row cut short, as
    /// a failed run's last may be, ends the table.
    pub fn read(path: &Path) -> Result<Table, ReportError> {
        let io = |source| ReportError::Io {
            path: path.to_path_buf(),
            action: "read the table",
            source,
        };
        let csv_error = |what: String, source| ReportError::Csv {
            path: path.to_path_buf(),
            what,
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut reader = csv::ReaderBuilder::new().flexible(true).from_reader(file);
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| csv_error("the header".into(), e))?
            .iter()
            .map(str::to_owned)
            .collect();
        super::timeseries::check_columns(path, &columns)?;
        let mut table = Table::new(columns);
        for (k, record) in reader.records().enumerate() {
            let record = record.map_err(|e| csv_error(format!("row {}", k + 1), e))?;
            if record.len() != table.columns.len() {
                break;
            }
            let mut row = Vec::with_capacity(record.len());
            for (text, column) in record.iter().zip(&table.columns) {
                let v = text.trim().parse::<f64>().map_err(|_| ReportError::NotANumber {
                    path: path.to_path_buf(),
                    line: k + 2,
                    column: column.clone(),
                    text: text.to_owned(),
                })?;
                row.push(v);
            }
            table.push(&row);
        }
        Ok(table)
    }

    /// Appends a row; the caller has checked its length.
    pub(super) fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.values.extend_from_slice(row);
    }

    /// Appends the column `name`, each row's value `value` of the row as it
    /// was; a column of that name already there is replaced instead. For
    /// quantities a figure draws that the run does not record (a ratio of
    /// two columns, a force in body weights).
    pub fn derive(&mut self, name: &str, value: impl Fn(&[f64]) -> f64) {
        let width = self.columns.len();
        let values: Vec<f64> = self.rows().map(&value).collect();
        if let Some(k) = self.index(name) {
            for (row, v) in self.values.chunks_exact_mut(width).zip(values) {
                row[k] = v;
            }
            return;
        }
        let mut widened = Vec::with_capacity(self.values.len() + values.len());
        for (row, v) in self.values.chunks_exact(width).zip(values) {
            widened.extend_from_slice(row);
            widened.push(v);
        }
        self.values = widened;
        self.columns.push(name.to_owned());
    }

    /// The column names, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The position of the column `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.values.len() / self.columns.len()
    }

    /// Whether no row has been pushed.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The rows, in the order they were pushed.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        self.values.chunks_exact(self.columns.len())
    }

    /// The values of the column `name`, row by row, or `None` when there is no
    /// such column.
    pub fn column(&self, name: &str) -> Option<impl ExactSizeIterator<Item = f64> + '_> {
        self.index(name).map(|i| self.rows().map(move |row| row[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::Table;

    #[test]
    fn a_derived_column_is_appended_or_replaces_its_namesake() {
        let mut t = Table::new(vec!["a".into(), "b".into()]);
        t.push(&[1.0, 2.0]);
        t.push(&[3.0, 4.0]);
        t.derive("ratio", |row| row[0] / row[1]);
        assert_eq!(t.columns(), ["a", "b", "ratio"]);
        assert_eq!(t.rows().collect::<Vec<_>>(), [[1.0, 2.0, 0.5], [3.0, 4.0, 0.75]]);
        t.derive("a", |row| -row[0]);
        assert_eq!(t.column("a").map(|c| c.collect::<Vec<_>>()), Some(vec![-1.0, -3.0]));
        assert_eq!(t.columns().len(), 3);
    }
}
