//! Lateral railway vehicle dynamics for raildyn: Klingel's kinematic hunting of a conical wheelset
//! today; Wickens' linear lateral model, eigenvalue stability, critical speed and the
//! describing-function bifurcation as issue #4 fills it.
//!
//! # Model
//! Today: a rigid wheelset with conical wheels of equivalent conicity λ rolling without slip on
//! straight track (Klingel's kinematic oscillation). No inertia, no creep forces, no suspension: the
//! motion is purely geometric, with a wavelength fixed by r0, l and λ and a frequency proportional to
//! speed. It is the closed form against which the full model's free wheelset is checked.
//!
//! To come (issue #4, Iwnicki & Wickens §3 and Appendix 2): rigid bodies (wheelsets, bogie frames,
//! car body) joined by massless springs and dampers; linear creep (Kalker) with spin creep,
//! gravitational stiffness and gyroscopic terms neglected; the equation of motion
//! [A s² + (B/V + D) s + C + E] q = Q (eq. 2) with E = aᵀ·k·a from the compatibility matrix a
//! (eq. 6–8).
//!
//! All quantities are SI `f64`: m, m/s, Hz, rad/s; dimensionless ratios are marked `[-]`.
//!
//! # Equations
//! ```text
//! d²y/dx² + (λ/(r0·l))·y = 0       Klingel's kinematic equation (x: distance along the track)
//! L = 2π·√(r0·l/λ)                 kinematic wavelength
//! κ = √(λ/(r0·l)) = 2π/L           kinematic wavenumber
//! f = V/L,  ω = V·κ                kinematic frequency at speed V
//! ```
//! with r0 the rolling radius, l half the lateral distance between the contact points (the paper's
//! "semi-distance between wheelset contact points") and λ the equivalent conicity.
//!
//! # Example
//! ```rust
//! use raildyn_vehicle::{ConicalWheelset, VehicleError};
//!
//! fn main() -> Result<(), VehicleError> {
//!     // Full-size wheelset: r0 = 0.46 m, contact points 1.5 m apart, λ = 0.2.
//!     let wheelset = ConicalWheelset::new(0.46, 0.75, 0.2)?;
//!     let wavelength = wheelset.wavelength(); // 2π·√(0.46·0.75/0.2) ≈ 8.25 m
//!     assert!((wavelength - 8.2523).abs() < 1e-4);
//!
//!     // At 100 km/h the wheelset oscillates at V/L ≈ 3.37 Hz.
//!     let frequency = wheelset.frequency(100.0 / 3.6)?;
//!     assert!((frequency - 3.3661).abs() < 1e-4);
//!
//!     // A negative speed is a typed error, never clamped.
//!     assert!(matches!(
//!         wheelset.frequency(-1.0),
//!         Err(VehicleError::InvalidSpeed(_))
//!     ));
//!     Ok(())
//! }
//! ```
//!
//! ## Modules
//! | Module | Owns | Status |
//! | --- | --- | --- |
//! | `kinematic` | [`ConicalWheelset`]: Klingel's kinematic wavelength, wavenumber and frequency | now |
//! | `model` | bodies, coordinates, elastic elements and wheelsets as data; assembly of A, B, C, D, E (eq. 2, 6–8); the configurations full vehicle, roller rig (clamped or pinned body), bogie, wheelset | issue #4 |
//! | `file` | the TOML vehicle file (SI keys, `fixtures/vehicles/`), validated into a model | issue #4 |
//! | `modal` | eigenvalues and eigenvectors of the first-order state matrix: frequency, damping ratio, mode shape, rigid-body zero modes | issue #4 |
//! | `locus` | root locus over speed with modes tracked by continuity | issue #4 |
//! | `critical` | critical speed (scan and refine; convergence reported as data), re-stabilisation | issue #4 |
//! | `bifurcation` | nonlinear critical speed from λe(ŷ) (describing function), limit-cycle branches | issue #4 |
//!
//! The crate has no dependency on another raildyn crate today; `bifurcation` will take λe(ŷ) from
//! `raildyn-contact`, the only edge this crate is allowed.
//!
//! ## References
//! - J. Klingel (1883), "Über den Lauf der Eisenbahnwagen auf gerader Bahn", *Organ für die
//!   Fortschritte des Eisenbahnwesens*, 38: the kinematic oscillation and its wavelength.
//! - A.H. Wickens (2003), *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
//!   Zeitlinger: the kinematic oscillation of a wheelset and the linear lateral model.
//! - S.D. Iwnicki & A.H. Wickens, *Validation of a MATLAB railway vehicle simulation using a scale
//!   roller rig*: notation (r0, l, λ), eq. (1)–(9), Appendix 2 (roller-rig parameters).

mod error;
pub mod kinematic;

pub use error::{Result, VehicleError};
pub use kinematic::ConicalWheelset;
