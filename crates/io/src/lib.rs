//! raildyn-io: the one CSV reading path of raildyn, and the number format of its printed tables.
//!
//! Every CSV file raildyn reads — Kalker's and Hertz's tables, Δr(y) tables, designs and
//! responses of a study, wheel–rail force channels of an hour's run — goes through
//! [`NumericTable`], built on the [`csv`](https://docs.rs/csv) crate:
//!
//! - a header row of column names (quoted or not), then one row per record;
//! - quoted fields (`"1,5"` is one field), a UTF-8 byte-order mark, LF or CRLF line ends,
//!   lines starting with `#` and blank lines (anywhere, also trailing) are all read;
//! - fields are trimmed of ASCII white space; every cell of a numeric column must parse as an
//!   `f64` (`NaN` and `inf` parse: whether they make sense is the caller's question);
//! - columns declared as text ([`TableReader::text_column`]) are kept as strings;
//! - an error names the file, the line (1-based, as an editor shows it), the column and the
//!   value ([`IoError`]).
//!
//! It holds no physics and depends on no other raildyn crate, so every crate may use it (the one
//! exception to "physics crates are leaves", checked by `tests/tidy.rs`).
//!
//! # Example
//! ```
//! use raildyn_io::{IoError, NumericTable, TableReader};
//!
//! let text = "\u{feff}# a comment\r\ny_mm,\"delta_r_mm\"\r\n-1, -0.1\r\n0,0\r\n1,0.1\r\n\r\n";
//! let table = NumericTable::from_text(text, "rdf.csv")?;
//! assert_eq!(table.names(), ["y_mm", "delta_r_mm"]);
//! assert_eq!(table.column("delta_r_mm")?, &[-0.1, 0.0, 0.1]);
//!
//! let bad = NumericTable::from_text("a,b\n1,2\n3,x\n", "runs.csv").unwrap_err();
//! assert_eq!(bad.to_string(), "runs.csv: line 3, column b: 'x' is not a number");
//!
//! let kalker = TableReader::new().text_column("half").read_text("half,g\na/b,0.1\n", "k.csv")?;
//! assert_eq!(kalker.text("half")?, ["a/b"]);
//! # Ok::<(), IoError>(())
//! ```

pub mod format;
mod table;

pub use table::{IoError, NumericTable, Result, TableReader};
