//! Design of experiments and response surfaces for raildyn: designs in coded units and their
//! natural values, least-squares response surfaces with their significance tests, stepwise
//! selection, and the optimum of a fitted surface in the design region (freight derailment paper
//! §4–5, Tables 3–9).
//!
//! # Model
//! A study varies k continuous factors t₁ … t_k (in their SI units) and possibly categorical ones.
//! Designs are written in coded, dimensionless levels x, centred on 0, so that a second-order
//! response surface (eq. (8)–(9)) is fitted on well-conditioned columns; each coded level maps to
//! the natural value a simulation needs by an affine coding per factor (eq. (5)–(6)). The freight
//! derailment study uses a rotatable central composite design with k = 3 and α = 1.682, the natural
//! range of each factor mapped to ±α (Table 3).
//!
//! Assumptions: continuous factors, linear in their natural unit, the range centred on the design
//! centre; responses with independent errors of constant variance (the t- and F-tests); a
//! categorical factor handled by replicating the design per level and fitting each level apart,
//! as the paper does.
//!
//! # Equations
//! ```text
//! t0 = (t_min + t_max)/2                 design centre in natural units
//! s  = (t_max − t0)/x_max                slope, freight paper eq. (6)
//! t  = t0 + x·s                          coded → natural, eq. (5)
//! x  = (t − t0)/s                        natural → coded
//! n  = 2^k + 2k + n0                     CCD runs, eq. (4)
//! y(x) = β0 + Σβj·xj + Σβjj·xj² + Σβij·xi·xj            eq. (8)
//! X = QR,  β = R⁻¹Qᵀy                    eq. (10) without forming (XᵀX)⁻¹
//! ```
//!
//! # Example
//! ```rust
//! use raildyn_doe_rsm::{DoeRsmError, FactorCoding};
//!
//! fn main() -> Result<(), DoeRsmError> {
//!     // Freight derailment paper, Table 3, t3: vehicle speed 90 … 110 km/h (in m/s) on ±1.682.
//!     let speed = FactorCoding::new(90.0 / 3.6, 110.0 / 3.6, 1.682)?;
//!     // The factorial level x = +1 is 105.9 km/h (Table 3 prints 106).
//!     let v = speed.to_natural(1.0)?;
//!     assert!((v * 3.6 - 105.945).abs() < 1e-3);
//!     // And back.
//!     assert!((speed.to_coded(v)? - 1.0).abs() < 1e-12);
//!
//!     // A range with low >= high is a typed error naming both ends.
//!     assert!(matches!(
//!         FactorCoding::new(110.0, 90.0, 1.682),
//!         Err(DoeRsmError::InvalidRange { .. })
//!     ));
//!     Ok(())
//! }
//! ```
//!
//! ## Modules
//! | Module | Owns |
//! | --- | --- |
//! | `coding` | [`FactorCoding`]: coded ↔ natural units of one factor, eq. (5)–(6), Table 3 |
//! | `design` | [`Design`]: 2^k full factorial in standard (Yates) order; central composite designs ([`Alpha`]: rotatable, orthogonal, face-centred, spherical or given; [`Placement`]: circumscribed or inscribed; centre points last, eq. 7); Box–Behnken (k = 3…7); seeded Latin hypercube; categorical replication (Table 4); seeded run order |
//! | `model` | [`Term`], [`ModelSpec`], [`Model`]: linear, interaction, pure and full quadratic (eq. 8–9) or a list of terms; the model matrix X (eq. 11) |
//! | `regression` | [`Regression`]: least squares by Householder QR (faer), or, for a well-conditioned model with the constant first, by Cholesky of the centred and scaled normal equations with a condition check and QR as fallback — never by inverting XᵀX; coefficient table (estimate, se, t, p, VIF), ANOVA with lack of fit, R², adjusted and predicted R², PRESS, confidence and prediction intervals; aliased terms named |
//! | `stepwise` | [`stepwise`] (p-to-enter 0.05, p-to-remove 0.10, optional hierarchy) and [`backward`] elimination, with the path of steps |
//! | `optimize` | [`QuadraticSurface`]: exact optimum on the box (KKT face enumeration) and the sphere (trust-region subproblem), log-barrier interior point with Newton steps, canonical analysis |
//! | `data` | [`DataTable`]: runs read from CSV, columns by name |
//!
//! The crate is a leaf: it depends on no other raildyn crate.
//!
//! ## References
//! - Freight derailment study (`freight-derailment-rsm`), *Derailment study of railway cargo
//!   vehicles using a Response Surface Methodology*, §4.2, eq. (4)–(7) and Tables 2–4 (designs and
//!   coding), §4.3, eq. (8)–(11) (regression), §5 and Tables 5–9 (significance and optima).
//! - D.C. Montgomery, *Design and Analysis of Experiments*, Wiley: central composite designs,
//!   coded variables.
//! - R.H. Myers, D.C. Montgomery & C.M. Anderson-Cook, *Response Surface Methodology*, Wiley.

pub mod coding;
pub mod data;
pub mod design;
mod error;
pub mod model;
pub mod optimize;
pub mod regression;
mod rng;
pub mod stepwise;

pub use coding::FactorCoding;
pub use data::DataTable;
pub use design::{Alpha, Design, Placement, Run, RunKind};
pub use error::{DoeRsmError, Result};
pub use model::{Model, ModelSpec, Term};
pub use optimize::{Canonical, Optimum, QuadraticSurface, Region, Sense, StationaryKind};
pub use regression::{Anova, Coefficient, LackOfFit, Prediction, Regression, Source, TestedSource};
pub use stepwise::{Action, Selection, Step, StepwiseOptions, Termination, backward, stepwise};
