//! raildyn: railway vehicle dynamics — hunting stability, roller-rig similarity, derailment risk.
//!
//! This facade re-exports the focused crates so that a user depends on one crate, and holds the
//! paper-case machinery ([`validation`]) that composes them. Physics lives in the crates:
//!
//! | module | crate | owns |
//! | --- | --- | --- |
//! | [`contact`] | `raildyn-contact` | wheel–rail contact: materials, Nadal's limit, later Hertz, Kalker, profiles, conicity |
//! | [`vehicle`] | `raildyn-vehicle` | Wickens' linear lateral model, eigenvalue stability, critical speed |
//! | [`scaling`] | `raildyn-scaling` | dynamic similarity of scaled roller rigs (DLR/Jaschinski) |
//! | [`doe_rsm`] | `raildyn-doe-rsm` | designs of experiments, response surfaces, significance, optimisation |
//! | [`criteria`] | `raildyn-criteria` | EN 14363 post-processing of wheel–rail forces and limits |
//!
//! # Example
//! ```
//! use raildyn::prelude::*;
//!
//! let dlr = SimilarityFactors::dlr(5.0, 0.5)?;
//! let model_gauge = dlr.scale(Quantity::Length, 1.435, Direction::ToModel);
//! assert!((model_gauge - 0.287).abs() < 1e-12); // DLR paper, Table 1
//! # Ok::<(), raildyn::scaling::ScalingError>(())
//! ```

pub use raildyn_contact as contact;
pub use raildyn_criteria as criteria;
pub use raildyn_doe_rsm as doe_rsm;
pub use raildyn_scaling as scaling;
pub use raildyn_vehicle as vehicle;

pub mod format;
pub mod validation;

/// The types most programs need, in one `use`.
pub mod prelude {
    pub use raildyn_scaling::{
        Direction, ParameterSet, Quantity, SimilarityDefect, SimilarityFactors, Strategy,
    };
}
