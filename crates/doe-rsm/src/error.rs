//! The error type of `raildyn-doe-rsm`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-doe-rsm`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, at construction; nothing is clamped.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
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
}

/// `Result` with [`DoeRsmError`] as the default error type.
pub type Result<T, E = DoeRsmError> = std::result::Result<T, E>;
