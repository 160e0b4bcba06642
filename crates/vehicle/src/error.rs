//! The error type of `raildyn-vehicle`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-vehicle`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, at construction; nothing is clamped.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// A parameter that must be strictly positive (a radius, spacing, conicity, and later masses,
    /// inertias and creep coefficients) was zero, negative or not finite.
    #[error("{name} must be finite and > 0, got {value}")]
    NonPositive {
        /// Name, symbol and unit of the parameter, e.g. `"rolling radius r0 [m]"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// The forward speed V was negative or not finite.
    #[error("speed must be finite and >= 0 m/s, got {0}")]
    InvalidSpeed(f64),

    /// A derived quantity overflowed `f64` although every input was valid (inputs hundreds of
    /// orders of magnitude from real vehicles).
    #[error("{name} must be finite, got {value}: the inputs are outside the range f64 represents")]
    NonFinite {
        /// Name, symbol and unit of the derived quantity.
        name: &'static str,
        /// The value it overflowed to.
        value: f64,
    },
}

/// `Result` with [`VehicleError`] as the default error type.
pub type Result<T, E = VehicleError> = std::result::Result<T, E>;
