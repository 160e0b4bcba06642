//! A VAMPIRE-class time-domain wagon–track simulator: rigid bodies with small motions on their
//! own track-following frames, nonlinear force elements, tabulated elastic wheel–rail contact
//! with saturated creep, fixed-step RK4; every wheel's lateral and vertical force on the rail.

pub mod creep;
pub mod error;
pub mod hunting;
pub mod model;
pub mod run;
pub mod steady;
pub mod wheel_rail;

pub use error::{Result, SimulationError};
pub mod file;
pub mod geometry;
