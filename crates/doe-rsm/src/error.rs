//! The error type of `raildyn-doe-rsm`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-doe-rsm`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, at construction; nothing is clamped.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DoeRsmError {
    /// A factor's natural range was not finite or had low ≥ high.
    #[error("factor range must be finite with low < high, got [{low}, {high}]")]
    InvalidRange {
        /// Lower end t_min of the range, in the factor's SI unit.
        low: f64,
        /// Upper end t_max of the range, in the factor's SI unit.
        high: f64,
    },

    /// The coded level x_max that the range ends map to was zero, negative or not finite.
    #[error("coded extreme level x_max must be finite and > 0, got {0}")]
    InvalidCodedExtreme(f64),

    /// The slope s = (t_max − t0)/x_max of a coding over- or underflowed `f64` (a range or x_max
    /// hundreds of orders of magnitude from any real factor).
    #[error("factor slope s = (t_max - t0)/x_max must be finite and > 0, got {0}")]
    DegenerateSlope(f64),

    /// A value to convert, or its conversion, was not finite.
    #[error("{name} must be finite, got {value}")]
    NonFinite {
        /// Name and symbol of the value.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// The number of continuous factors k was outside the range a design supports.
    #[error("number of factors k must be in {min}..={max} for {design}, got {k}")]
    InvalidFactorCount {
        /// The design asked for.
        design: &'static str,
        /// The number of factors given.
        k: usize,
        /// Smallest supported k.
        min: usize,
        /// Largest supported k.
        max: usize,
    },

    /// A central composite design's axial distance α was not finite and positive.
    #[error("axial distance alpha must be finite and > 0, got {0}")]
    InvalidAlpha(f64),

    /// A Latin hypercube (or another design) was asked for zero runs.
    #[error("number of runs must be >= {min}, got {runs}")]
    InvalidRunCount {
        /// The number of runs given.
        runs: usize,
        /// Smallest allowed number.
        min: usize,
    },

    /// Two factors (or two levels of a categorical factor) share a name.
    #[error("duplicate {what} name '{name}'")]
    DuplicateName {
        /// `"factor"` or `"level"`.
        what: &'static str,
        /// The repeated name.
        name: String,
    },

    /// A categorical factor was given no levels, or a name was empty.
    #[error("{what} must not be empty")]
    Empty {
        /// What was empty.
        what: &'static str,
    },

    /// A term names a factor the model does not have, or is not of the form `1`, `x1`, `x1^2`,
    /// `x1:x2`.
    #[error("unknown term '{term}': {reason}")]
    UnknownTerm {
        /// The term as written.
        term: String,
        /// Why it cannot be read.
        reason: String,
    },

    /// A column of a data set that the model needs is missing.
    #[error("missing column '{0}'")]
    MissingColumn(String),

    /// A CSV data file could not be read: the error names the file, the line, the column and
    /// the value.
    #[error(transparent)]
    Table(#[from] raildyn_io::IoError),

    /// A data row or vector had the wrong length.
    #[error("{what} must have {expected} entries, got {got}")]
    DimensionMismatch {
        /// What had the wrong length.
        what: &'static str,
        /// The length needed.
        expected: usize,
        /// The length given.
        got: usize,
    },

    /// A data value (factor level or response) was NaN or infinite.
    #[error("{what} in run {run} must be finite, got {value}")]
    NonFiniteData {
        /// `"response"` or the factor's name.
        what: String,
        /// Run index, 1-based.
        run: usize,
        /// The rejected value.
        value: f64,
    },

    /// A regression needs more runs than terms, to estimate the residual variance.
    #[error("a model with {terms} terms needs more than {terms} runs, got {runs}")]
    TooFewRuns {
        /// Number of runs n.
        runs: usize,
        /// Number of model terms p.
        terms: usize,
    },

    /// The model matrix X is rank deficient: the named terms are linear combinations of the terms
    /// before them in the model (aliased) on this design.
    #[error("model matrix is rank deficient: terms {} are aliased with earlier terms", .aliased.join(", "))]
    RankDeficient {
        /// The aliased terms, by name.
        aliased: Vec<String>,
    },

    /// The response is the same in every run: R² and every test are undefined.
    #[error("response is constant ({0} in every run): nothing to fit")]
    ConstantResponse(f64),

    /// A probability (p-to-enter, p-to-remove, confidence level) was outside (0, 1).
    #[error("{name} must be in (0, 1), got {value}")]
    InvalidProbability {
        /// Name of the probability.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// Stepwise thresholds with p-to-enter ≥ p-to-remove could cycle forever.
    #[error("p-to-enter ({enter}) must be < p-to-remove ({remove})")]
    InconsistentThresholds {
        /// p-to-enter.
        enter: f64,
        /// p-to-remove.
        remove: f64,
    },

    /// An optimisation region's half-width or radius was not finite and positive.
    #[error("region size (box half-width or sphere radius) must be finite and > 0, got {0}")]
    InvalidRegion(f64),

    /// A surface to optimise contains a term of degree > 2.
    #[error("term '{0}' has degree > 2: only linear and quadratic surfaces can be optimised")]
    NotQuadratic(String),
}

/// `Result` with [`DoeRsmError`] as the default error type.
pub type Result<T, E = DoeRsmError> = std::result::Result<T, E>;
