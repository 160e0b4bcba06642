//! The error type of `raildyn-criteria`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-criteria`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, where they enter; nothing is clamped.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum CriteriaError {
    /// The curve radius R was below 250 m or NaN, outside the domain of (Y/Q)lim = 0.8.
    #[error(
        "curve radius must be >= 250 m (inf for straight track) for (Y/Q)lim = 0.8 (EN 14363 sets a different limit below 250 m), got {0} m"
    )]
    CurveRadiusOutOfRange(f64),

    /// A quantity that must be strictly positive (a static load) was zero, negative or not finite.
    #[error("{name} must be finite and > 0, got {value}")]
    NonPositive {
        /// Name, symbol and unit of the quantity, e.g. `"static wheelset load P0 [N]"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// `Result` with [`CriteriaError`] as the default error type.
pub type Result<T, E = CriteriaError> = std::result::Result<T, E>;
