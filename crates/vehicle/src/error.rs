//! The error type of `raildyn-vehicle`: one variant per kind of invalid input, carrying the value.

use thiserror::Error;

/// Everything that can go wrong in `raildyn-vehicle`.
///
/// Each variant names the parameter, carries the offending value and states the allowed range.
/// Inputs are checked once, at construction; nothing is clamped.
#[derive(Debug, Clone, PartialEq, Error)]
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

    /// A parameter of a vehicle description was out of its physical range.
    #[error("{key} must be {requirement}, got {value}")]
    InvalidParameter {
        /// The parameter's key as written in the vehicle file, e.g. `"primary.yaw_stiffness"`.
        key: String,
        /// What the value must be, e.g. `"finite and > 0"`.
        requirement: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// A vehicle file named a key this crate does not know.
    #[error("unknown key '{key}' in the vehicle file (known in [{section}]: {known})")]
    UnknownKey {
        /// The key as written, `section.key`.
        key: String,
        /// The section it was found in (empty for the top level).
        section: String,
        /// The accepted keys of that section, comma-separated.
        known: String,
    },

    /// A required key was missing from a vehicle file.
    #[error("missing key '{0}' in the vehicle file")]
    MissingKey(String),

    /// A key had a value of the wrong type (text where a number is needed, …).
    #[error("key '{key}' must be {expected}, got {found}")]
    WrongType {
        /// The key, `section.key`.
        key: String,
        /// What was expected.
        expected: &'static str,
        /// What was found, as written.
        found: String,
    },

    /// `configuration` or `body_constraint` had a value this crate does not know.
    #[error("{key} = '{value}' is not one of: {known}")]
    UnknownChoice {
        /// `configuration` or `body_constraint`.
        key: &'static str,
        /// The value as written.
        value: String,
        /// The accepted values.
        known: &'static str,
    },

    /// A controller input names a coordinate the configuration does not have.
    #[error(
        "{key} names coordinate '{name}', which this configuration does not have (it has: {known})"
    )]
    UnknownCoordinate {
        /// The file key, e.g. `controller.input.y3`.
        key: String,
        /// The coordinate name as written.
        name: String,
        /// The configuration's coordinates.
        known: String,
    },

    /// The vehicle file is not valid TOML.
    #[error("vehicle file: {0}")]
    Toml(String),

    /// An override `section.key=value` was malformed.
    #[error("override '{0}' must be section.key=value with a number value")]
    InvalidOverride(String),

    /// A speed range was empty, reversed, or had V ≤ 0.
    #[error(
        "speed range {from}:{to}:{step} m/s must have 0 < from <= to and step > 0 (all finite)"
    )]
    InvalidSpeedRange {
        /// First speed [m/s].
        from: f64,
        /// Last speed [m/s].
        to: f64,
        /// Step [m/s].
        step: f64,
    },

    /// A model description was inconsistent (an element or wheelset names a coordinate that does
    /// not exist, two coordinates share a name, …).
    #[error("model: {0}")]
    InvalidModel(String),

    /// A calibration's free parameter was not `section.key` (or keys joined by `+`), was
    /// repeated, or none was given.
    #[error(
        "free parameter '{0}' must be section.key or section.key+section.key…, each key free once"
    )]
    InvalidFreeParameter(String),

    /// A calibration's bounds were malformed or out of range.
    #[error("bounds of {key} must be {requirement}, got {lower}:{upper}")]
    InvalidBounds {
        /// The free parameter (or the bound text as written when it could not be read).
        key: String,
        /// What the bounds must be.
        requirement: &'static str,
        /// The lower bound as read (NaN when unreadable).
        lower: f64,
        /// The upper bound as read (NaN when unreadable).
        upper: f64,
    },

    /// Bounds named a key that is not a free parameter of the calibration.
    #[error("bounds name {key}, which is not a free parameter (free: {free})")]
    BoundsWithoutFreeParameter {
        /// The key as written.
        key: String,
        /// The free parameters, comma-separated.
        free: String,
    },

    /// A free parameter's start value (the file's, or an override's) was outside its bounds.
    #[error(
        "start value of {key} must satisfy {requirement}, got {value} with bounds {lower}:{upper}"
    )]
    StartOutsideBounds {
        /// The free parameter.
        key: String,
        /// The start value.
        value: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
        /// What the start must satisfy.
        requirement: &'static str,
    },

    /// A calibration's start point has no critical speed in the searched range.
    #[error(
        "no critical speed in {from}–{to} m/s at the calibration's start ({reason}): choose another start (--set) or speed range"
    )]
    NoCriticalSpeed {
        /// Lowest speed searched [m/s].
        from: f64,
        /// Highest speed searched [m/s].
        to: f64,
        /// Why there is none.
        reason: &'static str,
    },

    /// A solver's input or result was NaN or infinite: a matrix entry, a singular value, a
    /// solution (found by the check after the solver, never passed on).
    #[error("{what} is not finite, got {value}")]
    NotFinite {
        /// The quantity and where, e.g. `"steady curving: solution q[3]"`.
        what: String,
        /// The value (NaN or ±∞).
        value: f64,
    },

    /// A linear solve whose backward error is far above rounding: the factorisation is wrong.
    #[error("{what}: backward error {backward_error:.1e} of the solve exceeds {tolerance:.0e}")]
    InaccurateSolve {
        /// The system solved.
        what: &'static str,
        /// ‖A·x − b‖∞ / (‖A‖∞·‖x‖∞ + ‖b‖∞) [-].
        backward_error: f64,
        /// The largest accepted [-].
        tolerance: f64,
    },

    /// A matrix decomposition did not converge.
    #[error("{what} did not converge")]
    Decomposition {
        /// Which decomposition of what.
        what: &'static str,
    },

    /// The eigensolver did not converge at a speed.
    #[error("eigensolver did not converge at V = {speed} m/s")]
    EigenFailure {
        /// The speed [m/s].
        speed: f64,
    },
}

/// `Result` with [`VehicleError`] as the default error type.
pub type Result<T, E = VehicleError> = std::result::Result<T, E>;
