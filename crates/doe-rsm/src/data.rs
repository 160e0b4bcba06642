//! A table of runs read from CSV: a header of column names, then one numeric row per run.
//!
//! The format is plain comma-separated values without quoting (the files `raildyn doe --csv`
//! writes and simulation post-processors produce); blank lines and lines starting with `#` are
//! skipped. Columns are looked up by name, so a file may carry more columns than a model uses.

use crate::error::{DoeRsmError, Result};

/// Numeric columns by name.
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl DataTable {
    /// Reads CSV text.
    ///
    /// # Errors
    /// [`DoeRsmError::Empty`] without a header; [`DoeRsmError::DuplicateName`] for a repeated
    /// column; [`DoeRsmError::DimensionMismatch`] for a row of the wrong length;
    /// [`DoeRsmError::InvalidNumber`] for a cell that is not a number (NaN is read and rejected
    /// later, by the fit, naming the run).
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::DataTable;
    /// let t = DataTable::from_csv_str("x1,y\n-1,2.5\n1,3.5\n")?;
    /// assert_eq!(t.column("y")?, &[2.5, 3.5]);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn from_csv_str(text: &str) -> Result<Self> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header = lines.next().ok_or(DoeRsmError::Empty {
            what: "CSV data (no header line)",
        })?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(DoeRsmError::Empty {
                    what: "CSV column name",
                });
            }
            if names[..i].contains(n) {
                return Err(DoeRsmError::DuplicateName {
                    what: "column",
                    name: n.clone(),
                });
            }
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (r, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(DoeRsmError::DimensionMismatch {
                    what: "CSV row (one cell per header column)",
                    expected: names.len(),
                    got: cells.len(),
                });
            }
            for (c, cell) in cells.into_iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| DoeRsmError::InvalidNumber {
                    column: names[c].clone(),
                    row: r + 1,
                    text: cell.to_owned(),
                })?;
                columns[c].push(v);
            }
        }
        Ok(Self { names, columns })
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

    #[test]
    fn bad_csv_is_a_typed_error() {
        assert!(matches!(
            DataTable::from_csv_str("a,a\n1,2\n"),
            Err(DoeRsmError::DuplicateName { .. })
        ));
        assert!(matches!(
            DataTable::from_csv_str("a,b\n1\n"),
            Err(DoeRsmError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            DataTable::from_csv_str("a,b\n1,x\n"),
            Err(DoeRsmError::InvalidNumber { row: 1, .. })
        ));
        let t = DataTable::from_csv_str("# comment\na,b\n\n1,NaN\n").unwrap();
        assert!(matches!(t.column("c"), Err(DoeRsmError::MissingColumn(_))));
        assert!(t.column("b").unwrap()[0].is_nan());
    }
}
