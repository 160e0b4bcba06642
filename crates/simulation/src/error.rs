//! The one error type of `raildyn-simulation`.

/// Results of this crate.
pub type Result<T, E = SimulationError> = std::result::Result<T, E>;

/// What can be wrong with a vehicle, a run or its input. Every variant names what it is about
/// (the body, element, key or wheel) and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimulationError {
    /// A parameter of the run is out of its range.
    #[error("{name} must be {expected}, got {value}")]
    Invalid {
        /// Name, symbol and unit of the parameter.
        name: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A key of a body or element of a vehicle is out of its range or missing.
    #[error("{item}: {key} must be {expected}, got {value}")]
    InvalidItem {
        /// The body or element (`body "frame-1"`, `element 12 "tare spring 1R"`).
        item: String,
        /// The key, as in the vehicle file.
        key: String,
        /// The allowed range, in words.
        expected: String,
        /// The value given, as written.
        value: String,
    },
    /// A vehicle file could not be read or parsed.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: String,
        /// What went wrong (the parser's words, with line and column).
        message: String,
    },
    /// The wheel–rail contact tables could not be built.
    #[error("wheel–rail contact: {0}")]
    Contact(#[from] raildyn_contact::ContactError),
    /// The track could not be queried or built.
    #[error("track: {0}")]
    Track(#[from] raildyn_track::TrackError),
    /// A force or moment of the static equilibrium's residual was NaN or infinite (its message
    /// carries no number, so that a report listing failed runs stays finite).
    #[error(
        "static equilibrium: a force or moment of the residual is not finite after {iterations} Newton iterations (a NaN or infinite parameter or state?)"
    )]
    StaticsNotFinite {
        /// Iterations done.
        iterations: usize,
    },
    /// The static equilibrium was not found.
    #[error(
        "static equilibrium: {what} after {iterations} Newton iterations (residual {residual} N)"
    )]
    Statics {
        /// Why it stopped.
        what: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Largest residual force or moment [N or N·m].
        residual: f64,
    },
    /// A run diverged: a non-finite state or a wheel beyond its contact table.
    #[error("the run diverged at t = {time} s, s = {distance} m: {what} ({body})")]
    Diverged {
        /// Time [s].
        time: f64,
        /// Distance of the vehicle's reference point along the track [m].
        distance: f64,
        /// The body or wheel.
        body: String,
        /// What happened.
        what: String,
    },
    /// The curve at the steady-curving distance S is not constant under the vehicle
    /// (`crate::steady`).
    #[error("steady curving at S = {distance} m: the curve is not constant under {body}: {what}")]
    SteadyNotConstant {
        /// The vehicle's reference distance S [m].
        distance: f64,
        /// The body, or the stretch of track, where it varies.
        body: String,
        /// What varies, with its values.
        what: String,
    },
    /// The steady curving solution was not found (`crate::steady`).
    #[error("steady curving: {what} after {iterations} Newton iterations (residual {residual} N)")]
    Steady {
        /// Why it stopped.
        what: &'static str,
        /// Iterations done (summed over the continuation's speeds).
        iterations: usize,
        /// Largest residual force or moment [N or N·m].
        residual: f64,
    },
    /// A force or moment of the steady curving residual was NaN or infinite (no number in the
    /// message, as [`SimulationError::StaticsNotFinite`]).
    #[error(
        "steady curving: a force or moment of the residual is not finite after {iterations} Newton iterations"
    )]
    SteadyNotFinite {
        /// Iterations done.
        iterations: usize,
    },
}
