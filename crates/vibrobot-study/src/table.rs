//! The result table: CSV with one row per grid point, in grid order.
//!
//! Columns: `point` (grid index), the varied keys, then the result columns of
//! [`crate::columns::COLUMNS`] (`steady_mean_speed_m_s`, ..., `steady_cost_of_transport`, ...,
//! `rhs_evals`), and `error` (empty unless the point failed; then every result field is
//! empty).
//!
//! Written and read by the `csv` crate: numbers in the shortest round-trip form ([`Num`]),
//! `\n` line ends, a field quoted only where it holds a comma, a quote or a line break (an
//! error text), quotes doubled inside.

use thiserror::Error;
use vibrobot_scenario::output::Num;

use crate::columns::{Column, Getter, COLUMNS};
use crate::grid::Grid;
use crate::sweep::{PointResult, Row};

/// Header of the table of `grid`: `point`, the varied keys, the result columns, `error`.
pub fn header(grid: &Grid) -> Vec<String> {
    let mut cols = vec!["point".to_string()];
    cols.extend(grid.axes.iter().map(|a| a.key.clone()));
    cols.extend(COLUMNS.iter().map(|c| c.name.to_string()));
    cols.push("error".to_string());
    cols
}

/// The field of `column` at `p`.
fn field(column: &Column, p: &PointResult) -> String {
    match column.get {
        Getter::Real(f) => f(p).map_or(String::new(), |v| Num(v).to_string()),
        Getter::Count(f) => f(p).map_or(String::new(), |n| n.to_string()),
        Getter::Flag(f) => f(p).to_string(),
        Getter::Text(f) => f(p),
    }
}

/// The fields of one table row.
fn record(row: &Row) -> Vec<String> {
    let mut f: Vec<String> = vec![row.index.to_string()];
    f.extend(row.values.iter().map(|v| Num(*v).to_string()));
    match &row.outcome {
        Ok(p) => {
            f.extend(COLUMNS.iter().map(|c| field(c, p)));
            f.push(String::new());
        }
        Err(e) => {
            f.extend(std::iter::repeat_n(String::new(), COLUMNS.len()));
            f.push(e.to_string());
        }
    }
    f
}

/// The table of `rows` over `grid`.
pub fn table(grid: &Grid, rows: &[Row]) -> Table {
    Table { header: header(grid), rows: rows.iter().map(record).collect() }
}

/// The whole table of `rows` as CSV text.
pub fn render(grid: &Grid, rows: &[Row]) -> String {
    table(grid, rows).to_csv()
}

/// A table: header names and the text fields of each row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The column names.
    pub header: Vec<String>,
    /// The fields of each row, as text, as many as the header's.
    pub rows: Vec<Vec<String>>,
}

/// A table that does not read: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("row {row} (line {line}): {message}")]
pub struct TableError {
    /// Data row, from 1 (the header is row 0).
    pub row: u64,
    /// Line of the file where the row starts, from 1.
    pub line: u64,
    /// What is wrong with the row.
    pub message: String,
}

impl From<csv::Error> for TableError {
    fn from(e: csv::Error) -> TableError {
        let (row, line) = e.position().map_or((0, 0), |p| (p.record(), p.line()));
        let message = match e.kind() {
            csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
                format!("{len} fields where the header has {expected_len}")
            }
            _ => e.to_string(),
        };
        TableError { row, line, message }
    }
}

impl Table {
    /// Reads CSV text: a header, then rows with as many fields as the header.
    pub fn read(text: &str) -> Result<Table, TableError> {
        let mut reader = csv::ReaderBuilder::new().from_reader(text.as_bytes());
        let header = reader.headers()?.iter().map(str::to_string).collect();
        let rows = reader
            .records()
            .map(|r| Ok(r?.iter().map(str::to_string).collect()))
            .collect::<Result<_, TableError>>()?;
        Ok(Table { header, rows })
    }

    /// Reads a table written by [`render`] or a merge.
    ///
    /// # Panics
    /// If a row does not have the header's number of fields, which those never write.
    pub fn parse(text: &str) -> Table {
        Table::read(text).unwrap_or_else(|e| panic!("not a table of this module: {e}"))
    }

    /// The table as CSV text: fields quoted where they need it, `\n` after every line.
    pub fn to_csv(&self) -> String {
        let mut writer = csv::Writer::from_writer(Vec::new());
        for r in std::iter::once(&self.header).chain(&self.rows) {
            writer.write_record(r).expect("CSV into memory cannot fail");
        }
        let bytes = writer.into_inner().expect("CSV into memory cannot fail");
        String::from_utf8(bytes).expect("CSV of strings is UTF-8")
    }

    /// Numeric column `name` (`None` for empty or missing values).
    pub fn column(&self, name: &str) -> Option<Vec<Option<f64>>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r.get(i).and_then(|v| v.parse().ok())).collect())
    }
}
