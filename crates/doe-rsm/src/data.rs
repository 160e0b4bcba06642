//! A table of runs read from CSV: a header of column names, then one numeric row per run.
//!
//! Read through `raildyn-io`, raildyn's one CSV path: quoted fields, a UTF-8 BOM, CRLF, `#`
//! comment lines and blank lines are read; a cell that is not a number is an error naming the
//! file, the line, the column and the value. Columns are looked up by name, so a file may carry
//! more columns than a model uses.

use crate::error::{DoeRsmError, Result};
use raildyn_io::NumericTable;

/// Numeric columns by name.
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl DataTable {
    /// The numeric columns of a table read by `raildyn-io`.
    #[must_use]
    pub fn from_table(table: NumericTable) -> Self {
        let (names, columns) = table.into_numeric_columns();
        Self { names, columns }
    }

    /// Reads CSV text; `file` names it in errors.
    ///
    /// # Errors
    /// [`DoeRsmError::Table`] for an empty, repeated or missing header name, a row of the wrong
    /// length or a cell that is not a number (NaN is read and rejected later, by the fit, naming
    /// the run).
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::DataTable;
    /// let t = DataTable::from_csv_str("x1,y\n-1,2.5\n1,3.5\n", "runs.csv")?;
    /// assert_eq!(t.column("y")?, &[2.5, 3.5]);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self> {
        Ok(Self::from_table(NumericTable::from_text(text, file)?))
    }

    /// Reads the CSV file at `path`.
    ///
    /// # Errors
    /// As [`DataTable::from_csv_str`], and [`DoeRsmError::Table`] if the file cannot be read.
    pub fn read_csv(path: &std::path::Path) -> Result<Self> {
        Ok(Self::from_table(NumericTable::from_path(path)?))
    }

    /// The column names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// A column by name.
    ///
    /// # Errors
    /// [`DoeRsmError::MissingColumn`].
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| DoeRsmError::MissingColumn(name.to_owned()))
    }

    /// The runs' points over the named factor columns (one point per row).
    ///
    /// # Errors
    /// [`DoeRsmError::MissingColumn`].
    pub fn points<S: AsRef<str>>(&self, factors: &[S]) -> Result<Vec<Vec<f64>>> {
        let cols = factors
            .iter()
            .map(|f| self.column(f.as_ref()))
            .collect::<Result<Vec<_>>>()?;
        Ok((0..self.rows())
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raildyn_io::IoError;

    #[test]
    fn bad_csv_is_a_typed_error() {
        let read = |text| DataTable::from_csv_str(text, "t.csv");
        assert!(matches!(
            read("a,a\n1,2\n"),
            Err(DoeRsmError::Table(IoError::DuplicateName { .. }))
        ));
        assert!(matches!(
            read("a,b\n1\n"),
            Err(DoeRsmError::Table(IoError::RowLength { .. }))
        ));
        let e = read("a,b\n1,x\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: line 2, column b: 'x' is not a number"
        );
        let t = read("# comment\na,b\n\n1,NaN\n").unwrap();
        assert!(matches!(t.column("c"), Err(DoeRsmError::MissingColumn(_))));
        assert!(t.column("b").unwrap()[0].is_nan());
    }
}
