//! Design of experiments and response surfaces for raildyn: coded ↔ natural factor units today;
//! designs, regression with significance tests, stepwise selection and optimisation of fitted
//! surfaces as issue #6 fills it.
//!
//! # Model
//! A study varies k continuous factors t₁ … t_k (in their SI units) and possibly categorical ones.
//! Designs are written in coded, dimensionless levels x, centred on 0, so that a second-order
//! response surface (eq. (8)–(9)) is fitted on well-conditioned columns; each coded level maps to
//! the natural value a simulation needs by an affine coding per factor (eq. (5)–(6)). The freight
//! derailment study uses a rotatable central composite design with k = 3 and α = 1.682, the natural
//! range of each factor mapped to ±α (Table 3).
//!
//! Assumptions of the coding: continuous factors, linear in their natural unit, the range centred on
//! the design centre.
//!
//! # Equations
//! ```text
//! t0 = (t_min + t_max)/2                 design centre in natural units
//! s  = (t_max − t0)/x_max                slope, freight paper eq. (6)
//! t  = t0 + x·s                          coded → natural, eq. (5)
//! x  = (t − t0)/s                        natural → coded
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
//! | Module | Owns | Status |
//! | --- | --- | --- |
//! | `coding` | [`FactorCoding`]: coded ↔ natural units of one factor, eq. (5)–(6), Table 3 | now |
//! | `design` | 2^k full factorial in standard (Yates) order; central composite designs (rotatable, orthogonal, face-centred, spherical or given α; circumscribed or inscribed; centre points); Box–Behnken; seeded Latin hypercube; categorical replication (Table 4); seeded run-order randomisation | issue #6 |
//! | `model` | term specifications (linear, interactions, pure and full quadratic, eq. (8)–(9), or a list) and the model matrix X (eq. (11)) | issue #6 |
//! | `regression` | least squares by QR/SVD (never by inverting XᵀX); coefficient table, ANOVA, lack of fit, R², adjusted and predicted R², PRESS, VIF, confidence and prediction intervals | issue #6 |
//! | `stepwise` | stepwise regression (p-to-enter 0.05, p-to-remove 0.10) and backward elimination, with the path of steps | issue #6 |
//! | `optimize` | optimum of a fitted surface on the box [−α, α]^k or the sphere ‖x‖ ≤ α: interior point (log barrier, Newton), exact quadratic methods, canonical analysis | issue #6 |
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
mod error;

pub use coding::FactorCoding;
pub use error::{DoeRsmError, Result};
