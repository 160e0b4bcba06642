//! The one error type of `raildyn-track`.

/// Results of this crate.
pub type Result<T, E = TrackError> = std::result::Result<T, E>;

/// What can be wrong with a track description or a query. Every variant names the parameter (and
/// the layout element, counted from 0, where there is one) and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A parameter is out of its range.
    #[error("{name} must be {expected}, got {value}")]
    Invalid {
        /// Name, symbol and unit of the parameter.
        name: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A key of a layout element is out of its range.
    #[error("element {index}: {key} must be {expected}, got {value}")]
    InvalidElement {
        /// The element, counted from 0.
        index: usize,
        /// The key (as in the layout file).
        key: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The value given (in the file's unit).
        value: f64,
    },
    /// A transition lacks a tangent or curve to join on one side.
    #[error(
        "element {index}: a transition joins the curvature and cant of its neighbours, but it has no tangent or curve {side} it"
    )]
    TransitionWithoutNeighbour {
        /// The transition, counted from 0.
        index: usize,
        /// `before` or `after`.
        side: &'static str,
    },
    /// An irregularity spectrum name that is not one of the known ones.
    #[error("unknown spectrum '{0}' (erri-low, erri-high, fra-1 … fra-6)")]
    UnknownSpectrum(String),
    /// A layout has no element.
    #[error("a layout needs at least one element")]
    NoElements,
    /// A layout file is not the documented TOML layout.
    #[error("{file}: {message}")]
    File {
        /// The file (or the name given with a text).
        file: String,
        /// What is wrong, naming the element and the key.
        message: String,
    },
    /// A CSV table could not be read (the error names the file, line, column and value).
    #[error(transparent)]
    Table(#[from] raildyn_io::IoError),
    /// A measured layout's distances are not strictly increasing, or a value is not finite.
    #[error("{file}: line {line}: {what}")]
    Measured {
        /// The file.
        file: String,
        /// The line, 1-based.
        line: u64,
        /// What is wrong.
        what: String,
    },
    /// A query outside the layout.
    #[error("distance s = {s} m is outside the layout [{start} m, {end} m]")]
    OutOfRange {
        /// The distance asked for [m].
        s: f64,
        /// The layout's first distance [m].
        start: f64,
        /// The layout's last distance [m].
        end: f64,
    },
}
