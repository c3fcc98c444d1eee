//! The rows of a run held in memory, for the figures and summaries drawn from it.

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

    /// Appends a row; the caller has checked its length.
    pub(super) fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.values.extend_from_slice(row);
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
