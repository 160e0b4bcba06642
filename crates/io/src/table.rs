//! [`NumericTable`]: a CSV file read into columns by name, and [`IoError`], what can go wrong.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Results of this crate.
pub type Result<T, E = IoError> = std::result::Result<T, E>;

/// What can go wrong reading a table. Every variant names the file (`file`, the path as given,
/// or the name the caller gave a text), and where it applies the line (1-based, counting the
/// header, comments and blank lines, as an editor shows it), the column and the value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// The file could not be opened or read.
    #[error("cannot read {file}: {message}")]
    Read {
        /// The file.
        file: String,
        /// The operating system's kind of error.
        kind: std::io::ErrorKind,
        /// The operating system's message.
        message: String,
    },
    /// No header row: the file is empty or holds only comments and blank lines.
    #[error("{file}: no header row (the file is empty or holds only comments)")]
    NoHeader {
        /// The file.
        file: String,
    },
    /// A header cell is empty.
    #[error("{file}: header column {index} has no name")]
    EmptyName {
        /// The file.
        file: String,
        /// The column's position, 1-based.
        index: usize,
    },
    /// Two header cells carry the same name.
    #[error("{file}: header column {index} repeats the name '{name}'")]
    DuplicateName {
        /// The file.
        file: String,
        /// The position of the repeat, 1-based.
        index: usize,
        /// The repeated name.
        name: String,
    },
    /// A data row has another number of cells than the header.
    #[error("{file}: line {line} has {got} cells, the header has {expected}")]
    RowLength {
        /// The file.
        file: String,
        /// The line, 1-based.
        line: u64,
        /// Cells in the header.
        expected: usize,
        /// Cells in this row.
        got: usize,
    },
    /// A cell of a numeric column is not a number.
    #[error("{file}: line {line}, column {column}: '{value}' is not a number")]
    NotANumber {
        /// The file.
        file: String,
        /// The line, 1-based.
        line: u64,
        /// The column's name.
        column: String,
        /// The cell as written (trimmed).
        value: String,
    },
    /// A cell of a text column is not UTF-8.
    #[error("{file}: line {line}, column {column}: the cell is not UTF-8 text")]
    NotText {
        /// The file.
        file: String,
        /// The line, 1-based.
        line: u64,
        /// The column's name.
        column: String,
    },
    /// The CSV structure itself is broken (reported by the `csv` crate).
    #[error("{file}: line {line}: {message}")]
    Malformed {
        /// The file.
        file: String,
        /// The line, 1-based (0 when unknown).
        line: u64,
        /// The `csv` crate's message.
        message: String,
    },
    /// A column asked for is not in the header, or is not of the kind asked for.
    #[error("{file}: no {kind} column '{column}' (the header has: {available})")]
    MissingColumn {
        /// The file.
        file: String,
        /// The column asked for.
        column: String,
        /// `numeric` or `text`.
        kind: &'static str,
        /// The header's names, comma-separated.
        available: String,
    },
}

/// Where a header column's values go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// Index into the numeric columns.
    Number(usize),
    /// Index into the text columns.
    Text(usize),
}

/// A table read from CSV: named numeric columns (and text columns where the reader was told),
/// one value per data row.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericTable {
    file: String,
    names: Vec<String>,
    slots: Vec<Slot>,
    numbers: Vec<Vec<f64>>,
    texts: Vec<Vec<String>>,
    lines: Vec<u64>,
}

/// How to read a table: which columns hold text rather than numbers.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TableReader {
    text_columns: Vec<String>,
}

impl TableReader {
    /// A reader for which every column is numeric.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Keep the column `name` as text (a column the header lacks is ignored here; asking for
    /// it later is [`IoError::MissingColumn`]).
    #[must_use]
    pub fn text_column(mut self, name: &str) -> Self {
        self.text_columns.push(name.to_owned());
        self
    }

    /// Read the file at `path`.
    ///
    /// # Errors
    /// [`IoError::Read`] if it cannot be opened; then as [`TableReader::read`].
    pub fn read_path(&self, path: &Path) -> Result<NumericTable> {
        let file = path.display().to_string();
        let handle = std::fs::File::open(path).map_err(|e| read_error(&file, &e))?;
        self.read(handle, &file)
    }

    /// Read CSV `text`; `file` names it in errors.
    ///
    /// # Errors
    /// As [`TableReader::read`].
    pub fn read_text(&self, text: &str, file: &str) -> Result<NumericTable> {
        self.read(text.as_bytes(), file)
    }

    /// Read CSV from `reader`; `file` names it in errors.
    ///
    /// # Errors
    /// [`IoError::NoHeader`], [`IoError::EmptyName`], [`IoError::DuplicateName`] for a bad
    /// header; [`IoError::RowLength`], [`IoError::NotANumber`], [`IoError::NotText`] and
    /// [`IoError::Malformed`] for a bad row; [`IoError::Read`] if reading fails.
    pub fn read<R: Read>(&self, reader: R, file: &str) -> Result<NumericTable> {
        let mut buffered = BufReader::with_capacity(1 << 16, reader);
        let head = buffered.fill_buf().map_err(|e| read_error(file, &e))?;
        if head.starts_with(b"\xEF\xBB\xBF") {
            buffered.consume(3);
        }
        let mut csv = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .flexible(true)
            .buffer_capacity(1 << 16)
            .from_reader(LineIndex::new(buffered));
        // The first line of the record just read: the line of its terminator (the `csv` crate
        // gives the offset after it) less the line ends inside its quoted fields. (The crate's
        // own line count skips blank and comment lines, and its record offsets point before
        // them.)
        let line_of = |csv: &csv::Reader<LineIndex<_>>, record: &csv::ByteRecord| {
            let end = csv.position().byte();
            let inside = memchr::memchr_iter(b'\n', record.as_slice()).count() as u64;
            csv.get_ref().line_at(end.saturating_sub(1)) - inside
        };
        let mut record = csv::ByteRecord::new();
        let malformed = |e: csv::Error| {
            // Where the csv crate gives no byte offset, its own line count.
            let line = e.position().map_or(0, csv::Position::line);
            let message = e.to_string();
            match e.into_kind() {
                csv::ErrorKind::Io(io) => read_error(file, &io),
                _ => IoError::Malformed {
                    file: file.to_owned(),
                    line,
                    message,
                },
            }
        };
        // The header: the first record that is not blank.
        let names = loop {
            if !csv.read_byte_record(&mut record).map_err(malformed)? {
                return Err(IoError::NoHeader {
                    file: file.to_owned(),
                });
            }
            if !is_blank(&record) {
                // Lines are asked for in increasing order: the header's too.
                let _ = line_of(&csv, &record);
                break header_names(&record, file)?;
            }
        };
        let mut slots = Vec::with_capacity(names.len());
        let (mut numeric, mut text) = (0, 0);
        for name in &names {
            if self.text_columns.iter().any(|t| t == name) {
                slots.push(Slot::Text(text));
                text += 1;
            } else {
                slots.push(Slot::Number(numeric));
                numeric += 1;
            }
        }
        let mut numbers: Vec<Vec<f64>> = vec![Vec::new(); numeric];
        let mut texts: Vec<Vec<String>> = vec![Vec::new(); text];
        let mut lines = Vec::new();
        while csv.read_byte_record(&mut record).map_err(malformed)? {
            let line = line_of(&csv, &record);
            if record.len() != names.len() {
                if is_blank(&record) {
                    continue;
                }
                return Err(IoError::RowLength {
                    file: file.to_owned(),
                    line,
                    expected: names.len(),
                    got: record.len(),
                });
            }
            for ((cell, slot), name) in record.iter().zip(&slots).zip(&names) {
                match *slot {
                    Slot::Number(k) => match parse_number(cell) {
                        Some(v) => numbers[k].push(v),
                        None => {
                            return Err(IoError::NotANumber {
                                file: file.to_owned(),
                                line,
                                column: name.clone(),
                                value: String::from_utf8_lossy(cell.trim_ascii()).into_owned(),
                            });
                        }
                    },
                    Slot::Text(k) => match std::str::from_utf8(cell.trim_ascii()) {
                        Ok(s) => texts[k].push(s.to_owned()),
                        Err(_) => {
                            return Err(IoError::NotText {
                                file: file.to_owned(),
                                line,
                                column: name.clone(),
                            });
                        }
                    },
                }
            }
            lines.push(line);
        }
        Ok(NumericTable {
            file: file.to_owned(),
            names,
            slots,
            numbers,
            texts,
            lines,
        })
    }
}

fn read_error(file: &str, e: &std::io::Error) -> IoError {
    IoError::Read {
        file: file.to_owned(),
        kind: e.kind(),
        message: e.to_string(),
    }
}

/// A reader that indexes the line ends it passes on, so that the byte offset of a record start
/// (which the `csv` crate gives) turns into the record's line. Offsets must be asked for in
/// increasing order; only the line ends not yet passed are kept (at most a buffer's worth).
struct LineIndex<R> {
    inner: R,
    /// Bytes passed on so far.
    offset: u64,
    /// Offsets of the line ends read but not yet passed by a query.
    pending: RefCell<VecDeque<u64>>,
    /// Line ends before the last queried offset.
    passed: Cell<u64>,
}

impl<R: Read> LineIndex<R> {
    fn new(inner: R) -> Self {
        Self {
            inner,
            offset: 0,
            pending: RefCell::new(VecDeque::new()),
            passed: Cell::new(0),
        }
    }

    /// The 1-based line of the byte at `offset` (offsets asked in increasing order).
    fn line_at(&self, offset: u64) -> u64 {
        let mut pending = self.pending.borrow_mut();
        while pending.front().is_some_and(|&end| end < offset) {
            pending.pop_front();
            self.passed.set(self.passed.get() + 1);
        }
        self.passed.get() + 1
    }
}

impl<R: Read> Read for LineIndex<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let mut pending = self.pending.borrow_mut();
        pending.extend(memchr::memchr_iter(b'\n', &buf[..n]).map(|i| self.offset + i as u64));
        self.offset += n as u64;
        Ok(n)
    }
}

/// A record of one empty or all-blank cell: a blank line (possibly with spaces, or a lone
/// comma-free line of white space).
fn is_blank(record: &csv::ByteRecord) -> bool {
    record.iter().all(|c| c.trim_ascii().is_empty())
}

/// The header's names, trimmed, each non-empty and unique.
fn header_names(record: &csv::ByteRecord, file: &str) -> Result<Vec<String>> {
    let mut names: Vec<String> = Vec::with_capacity(record.len());
    for (i, cell) in record.iter().enumerate() {
        let name = String::from_utf8_lossy(cell.trim_ascii()).into_owned();
        if name.is_empty() {
            return Err(IoError::EmptyName {
                file: file.to_owned(),
                index: i + 1,
            });
        }
        if names.contains(&name) {
            return Err(IoError::DuplicateName {
                file: file.to_owned(),
                index: i + 1,
                name,
            });
        }
        names.push(name);
    }
    Ok(names)
}

/// A cell as a number: ASCII white space trimmed, then Rust's `f64` grammar (which reads
/// `NaN`, `inf` and exponents; correctly rounded).
///
/// # Formula
/// Plain decimals of at most 19 significant digits and 22 decimals — what loggers and
/// simulators write, `-60123.45` — take Clinger's fast path (Clinger 1990, "How to read
/// floating point numbers accurately"): the digits as an integer m and the count of decimals k;
/// when m ≤ 2⁵³ and k ≤ 22 both m and 10ᵏ are exact doubles, so the one correctly rounded
/// division m / 10ᵏ is the correctly rounded value of the decimal, the same bits as `str::parse`
/// (a property test checks it). Anything else goes to `str::parse`.
fn parse_number(cell: &[u8]) -> Option<f64> {
    let cell = cell.trim_ascii();
    fast_decimal(cell).or_else(|| std::str::from_utf8(cell).ok()?.parse().ok())
}

/// Exact powers of ten, 10⁰ … 10²² (every one is a double).
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Clinger's fast path for `[+-]digits[.digits]` (at least one digit), `None` otherwise.
fn fast_decimal(cell: &[u8]) -> Option<f64> {
    let (negative, digits) = match cell.first()? {
        b'-' => (true, &cell[1..]),
        b'+' => (false, &cell[1..]),
        _ => (false, cell),
    };
    let mut mantissa: u64 = 0;
    let (mut count, mut decimals, mut point) = (0_usize, 0_usize, false);
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                // 19 digits always fit in a u64.
                if count == 19 {
                    return None;
                }
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
                decimals += usize::from(point);
            }
            b'.' if !point => point = true,
            _ => return None,
        }
    }
    if count == 0 || mantissa > 1 << 53 || decimals >= POWERS_OF_TEN.len() {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let value = mantissa as f64 / POWERS_OF_TEN[decimals];
    Some(if negative { -value } else { value })
}

impl NumericTable {
    /// Read the file at `path`, every column numeric.
    ///
    /// # Errors
    /// As [`TableReader::read_path`].
    pub fn from_path(path: &Path) -> Result<Self> {
        TableReader::new().read_path(path)
    }

    /// Read CSV `text`, every column numeric; `file` names it in errors.
    ///
    /// # Errors
    /// As [`TableReader::read`].
    pub fn from_text(text: &str, file: &str) -> Result<Self> {
        TableReader::new().read_text(text, file)
    }

    /// The file's name as given (a path, or the name given with a text).
    #[must_use]
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The header's names, in file order.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of data rows.
    #[must_use]
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// The file line (1-based) of data row `row` (0-based), for messages; `None` past the end.
    #[must_use]
    pub fn line(&self, row: usize) -> Option<u64> {
        self.lines.get(row).copied()
    }

    /// The numeric column `name`, or `None`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        match self.slot(name)? {
            Slot::Number(k) => Some(&self.numbers[k]),
            Slot::Text(_) => None,
        }
    }

    /// The numeric column `name`.
    ///
    /// # Errors
    /// [`IoError::MissingColumn`] naming the file and the columns it has.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.get(name).ok_or_else(|| self.missing(name, "numeric"))
    }

    /// The text column `name` (declared with [`TableReader::text_column`]).
    ///
    /// # Errors
    /// [`IoError::MissingColumn`] naming the file and the columns it has.
    pub fn text(&self, name: &str) -> Result<&[String]> {
        match self.slot(name) {
            Some(Slot::Text(k)) => Ok(&self.texts[k]),
            _ => Err(self.missing(name, "text")),
        }
    }

    /// The numeric columns as (name, values), in file order.
    pub fn numeric_columns(&self) -> impl Iterator<Item = (&str, &[f64])> {
        self.names
            .iter()
            .zip(&self.slots)
            .filter_map(|(n, s)| match *s {
                Slot::Number(k) => Some((n.as_str(), self.numbers[k].as_slice())),
                Slot::Text(_) => None,
            })
    }

    /// The numeric columns' names and values, in file order, taken out of the table.
    #[must_use]
    pub fn into_numeric_columns(self) -> (Vec<String>, Vec<Vec<f64>>) {
        let names = self
            .names
            .into_iter()
            .zip(&self.slots)
            .filter(|(_, s)| matches!(s, Slot::Number(_)))
            .map(|(n, _)| n)
            .collect();
        (names, self.numbers)
    }

    fn slot(&self, name: &str) -> Option<Slot> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.slots[i])
    }

    fn missing(&self, name: &str, kind: &'static str) -> IoError {
        IoError::MissingColumn {
            file: self.file.clone(),
            column: name.to_owned(),
            kind,
            available: self.names.join(", "),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn read(text: &str) -> Result<NumericTable> {
        NumericTable::from_text(text, "t.csv")
    }

    #[test]
    fn quoted_fields_bom_crlf_comments_and_blank_lines_read() {
        let text = "\u{feff}# written by a logger\r\n\"time\",\"Y_1L\" , Q_1L\r\n\r\n0,\"1.5\",2\r\n# mid-file comment\r\n 0.5 , -3e2 ,\" 4 \"\r\n\r\n  \r\n";
        let t = read(text).unwrap();
        assert_eq!(t.names(), ["time", "Y_1L", "Q_1L"]);
        assert_eq!(t.rows(), 2);
        assert_eq!(t.column("time").unwrap(), &[0.0, 0.5]);
        assert_eq!(t.column("Y_1L").unwrap(), &[1.5, -300.0]);
        assert_eq!(t.column("Q_1L").unwrap(), &[2.0, 4.0]);
        // Line numbers count the BOM line, the blank and the comment lines.
        assert_eq!((t.line(0), t.line(1), t.line(2)), (Some(4), Some(6), None));
    }

    #[test]
    fn a_quoted_comma_is_one_field() {
        let t = TableReader::new()
            .text_column("name")
            .read_text("name,value\n\"a, b\",1\n", "q.csv")
            .unwrap();
        assert_eq!(t.text("name").unwrap(), ["a, b"]);
        assert_eq!(t.column("value").unwrap(), &[1.0]);
        // A quoted field over two lines: the next record's line counts both.
        let reader = TableReader::new().text_column("name");
        let t = reader
            .read_text("name,value\n\"two\nlines\",1\nnext,2\n", "q.csv")
            .unwrap();
        assert_eq!(t.text("name").unwrap(), ["two\nlines", "next"]);
        assert_eq!((t.line(0), t.line(1)), (Some(2), Some(4)));
        let e = reader
            .read_text("name,value\n\"two\nlines\",1\nnext,x\n", "q.csv")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "q.csv: line 4, column value: 'x' is not a number"
        );
        assert!(matches!(
            t.column("name"),
            Err(IoError::MissingColumn {
                kind: "numeric",
                ..
            })
        ));
    }

    #[test]
    fn errors_name_file_line_column_and_value() {
        let e = read("a,b\n1,2\n\n3,abc\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: line 4, column b: 'abc' is not a number"
        );
        assert!(matches!(e, IoError::NotANumber { line: 4, .. }));
        let e = read("a,b\n1,2,3\n").unwrap_err();
        assert!(
            matches!(
                e,
                IoError::RowLength {
                    line: 2,
                    expected: 2,
                    got: 3,
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(
            read("a,,b\n"),
            Err(IoError::EmptyName { index: 2, .. })
        ));
        assert!(matches!(
            read("a,b,a\n"),
            Err(IoError::DuplicateName { index: 3, .. })
        ));
        assert!(matches!(read("# only\n\n"), Err(IoError::NoHeader { .. })));
        let e = read("a\n1\n").unwrap().column("b").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: no numeric column 'b' (the header has: a)"
        );
        let e = NumericTable::from_path(Path::new("/nonexistent/x.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot read /nonexistent/x.csv"),
            "{e}"
        );
    }

    #[test]
    fn non_finite_values_parse_and_are_kept() {
        let t = read("a\nNaN\ninf\n-inf\n").unwrap();
        let a = t.column("a").unwrap();
        assert!(a[0].is_nan() && a[1] == f64::INFINITY && a[2] == f64::NEG_INFINITY);
    }

    #[test]
    fn into_numeric_columns_skips_text() {
        let t = TableReader::new()
            .text_column("k")
            .read_text("x,k,y\n1,a,2\n", "t.csv")
            .unwrap();
        let (names, cols) = t.into_numeric_columns();
        assert_eq!(names, ["x", "y"]);
        assert_eq!(cols, [vec![1.0], vec![2.0]]);
    }

    /// The fast path's edge cases give `str::parse`'s bits, and what it does not take falls
    /// back to it.
    #[test]
    fn fast_decimals_equal_the_standard_parser() {
        for text in [
            "0",
            "-0",
            "-0.0",
            "+1.5",
            "5.",
            ".5",
            "60123.45",
            "9007199254740992",
            "9007199254740993",
            "0.1",
            "0.3",
            "123456789.123456789",
            "1e5",
            "-inf",
            "NaN",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000000000000000001",
            "0.00000000000000000000001",
        ] {
            let expected: f64 = text.parse().unwrap();
            let got = parse_number(text.as_bytes()).unwrap();
            assert!(
                got.to_bits() == expected.to_bits() || (got.is_nan() && expected.is_nan()),
                "{text}: {got:e} vs {expected:e}"
            );
        }
        for bad in ["", ".", "-", "+", "1.2.3", "1,5", "--1", "0x10", "1_000"] {
            assert_eq!(parse_number(bad.as_bytes()), None, "{bad:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]
        /// Decimals of up to 24 digits with the point anywhere, signed or not: the fast path
        /// (where it applies) and the fallback give the bits of `str::parse`.
        #[test]
        fn decimals_parse_to_the_standard_bits(digits in "[0-9]{1,24}", point in 0usize..25, sign in 0usize..3) {
            let point = point.min(digits.len());
            let text = format!("{}{}.{}", ["", "-", "+"][sign], &digits[..point], &digits[point..]);
            let expected: f64 = text.parse().unwrap();
            prop_assert_eq!(parse_number(text.as_bytes()).map(f64::to_bits), Some(expected.to_bits()));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(12), ..ProptestConfig::default() })]
        /// Any finite f64 written with `{:?}` (shortest round trip) or `{:e}`, quoted or not,
        /// with LF or CRLF line ends, reads back bit for bit.
        #[test]
        fn numbers_round_trip(values in proptest::collection::vec(proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO, 1..40), crlf: bool, quote: bool) {
            let end = if crlf { "\r\n" } else { "\n" };
            let mut text = format!("v,w{end}");
            for v in &values {
                if quote {
                    text += &format!("\"{v:?}\",{v:e}{end}");
                } else {
                    text += &format!("{v:?},{v:e}{end}");
                }
            }
            let t = read(&text).unwrap();
            prop_assert_eq!(t.column("v").unwrap(), values.as_slice());
            prop_assert_eq!(t.column("w").unwrap(), values.as_slice());
        }
    }
}
