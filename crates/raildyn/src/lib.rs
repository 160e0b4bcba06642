//! raildyn: railway vehicle dynamics — hunting stability, roller-rig similarity, derailment risk.
//!
//! This facade re-exports the focused crates so that a user depends on one crate. It holds no
//! logic: the physics lives in the crates, the paper cases in `raildyn-validation` and the
//! command line in `raildyn-cli`.
//!
//! | module | crate | owns |
//! | --- | --- | --- |
//! | [`contact`] | `raildyn-contact` | wheel–rail contact: materials, Hertz, Kalker, profiles, contact geometry, conicity, Nadal's limit |
//! | [`vehicle`] | `raildyn-vehicle` | Wickens' linear lateral model, eigenvalue stability, critical speed, bifurcation |
//! | [`scaling`] | `raildyn-scaling` | dynamic similarity of scaled roller rigs (DLR/Jaschinski) |
//! | [`doe_rsm`] | `raildyn-doe-rsm` | designs of experiments, response surfaces, significance, optimisation |
//! | [`criteria`] | `raildyn-criteria` | EN 14363 post-processing of wheel–rail forces and limits |
//! | [`track`] | `raildyn-track` | the track as data: curve layout, cant and their geometry queries, irregularities |
//! | [`simulation`] | `raildyn-simulation` | the time-domain wagon–track simulator: every wheel's Y and Q |
//! | [`study`] | `raildyn-study` | the derailment study end to end: study file, plan, resumable runs (local or a Slurm array), surfaces and optima |
//! | [`io`] | `raildyn-io` | the one CSV reading path (numeric tables) and the number format of printed tables |
//! | [`simd`] | `raildyn-simd` | the instruction set of raildyn's own vector kernels, and the `RAILDYN_SIMD` switch |
//!
//! # Example
//! ```
//! use raildyn::prelude::*;
//!
//! // DLR paper, Table 1: the 1:5 rig at half the density has a gauge of 287 mm.
//! let dlr = SimilarityFactors::dlr(5.0, 0.5)?;
//! let model_gauge = dlr.scale(Quantity::Length, 1.435, Direction::ToModel);
//! assert!((model_gauge - 0.287).abs() < 1e-12);
//!
//! // Nadal's limit (freight paper eq. 2) for a 70° flange and μ = 0.36.
//! let limit = nadal_limit(70_f64.to_radians(), 0.36)?;
//! assert!((limit - 1.2).abs() < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use raildyn_contact as contact;
pub use raildyn_criteria as criteria;
pub use raildyn_doe_rsm as doe_rsm;
pub use raildyn_io as io;
pub use raildyn_scaling as scaling;
pub use raildyn_simd as simd;
pub use raildyn_simulation as simulation;
pub use raildyn_study as study;
pub use raildyn_track as track;
pub use raildyn_vehicle as vehicle;

/// The types most programs need, in one `use`.
pub mod prelude {
    pub use raildyn_contact::{ElasticMaterial, nadal_limit};
    pub use raildyn_criteria::WheelId;
    pub use raildyn_doe_rsm::DataTable;
    pub use raildyn_io::NumericTable;
    pub use raildyn_scaling::{
        Direction, ParameterSet, Quantity, SimilarityDefect, SimilarityFactors, Strategy,
    };
    pub use raildyn_track::Layout;
    pub use raildyn_vehicle::{SearchOptions, critical_speed};
}
