//! The error type of `raildyn-contact`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-contact`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, at construction; nothing is clamped.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum ContactError {
    /// Young's modulus E was zero, negative or not finite.
    #[error("young's modulus must be finite and > 0 Pa, got {0}")]
    InvalidYoungsModulus(f64),

    /// Poisson's ratio ν was outside `[0, 0.5)` or not finite.
    #[error("poisson ratio must be in [0, 0.5), got {0}")]
    InvalidPoissonRatio(f64),

    /// A combined elastic constant of two bodies left the range of `f64`.
    ///
    /// Only happens when the two moduli are many hundreds of orders of magnitude apart or close to
    /// the limits of `f64`; never for real materials.
    #[error(
        "combined {name} is not a finite positive number, got {value}: the elastic moduli are outside the range f64 can combine"
    )]
    NotRepresentable {
        /// Name and symbol of the combined quantity.
        name: &'static str,
        /// The value it overflowed or underflowed to.
        value: f64,
    },

    /// The flange angle δ was outside the open interval `(0, π/2)` rad or not finite.
    #[error("flange angle must be in (0, π/2) rad, got {0}")]
    InvalidFlangeAngle(f64),

    /// The wheel–rail friction coefficient μ was negative or not finite.
    #[error("friction coefficient must be finite and >= 0, got {0}")]
    InvalidFriction(f64),
}

/// `Result` with [`ContactError`] as the default error type.
pub type Result<T, E = ContactError> = std::result::Result<T, E>;
