//! Creep-force laws: the tangential forces T_x, T_y and the spin moment M_z of one wheel–rail
//! contact patch from its creepages ξx, ξy and spin φ.
//!
//! A time-domain simulator calls these laws millions of times per run (per wheel, per contact
//! patch, per right-hand side): [`CreepLaw::forces`] allocates nothing, never panics, and costs
//! a few tens of nanoseconds. Everything that can be invalid is checked once, when a [`Patch`] or
//! a [`PolachParameters`] is built.
//!
//! # Conventions
//! Kalker's: the creepages are the rigid slip velocities of the wheel over the rail divided by
//! the rolling speed V, ξx along the rolling direction, ξy lateral [-], and the spin φ [1/m] is
//! the relative angular velocity about the contact normal divided by V. The forces act on the
//! wheel, in the contact plane, and oppose the creepage that causes them (T = −f·ξ); a positive
//! lateral creepage with a positive spin both give a negative T_y. A wheel without load (N ≤ 0,
//! lifted) gets zero forces, never NaN.
//!
//! | Law | Name | Model |
//! | --- | --- | --- |
//! | [`CreepLaw::KalkerLinear`] | `kalker-linear` | Kalker's linear theory, unbounded |
//! | [`CreepLaw::ShenHedrickElkins`] (default) | `shen-hedrick-elkins` | the linear forces saturated by the Johnson–Vermeulen cubic |
//! | [`CreepLaw::Polach`] | `polach` | Polach's closed form with reduction factors, falling friction and spin correction |
//!
//! # Kalker linear
//! Kalker (1967, 1990), with f₁₁ … f₃₃ of [`kalker::creep_coefficients`](crate::kalker::creep_coefficients):
//! ```text
//! T_x = −f₁₁·ξx
//! T_y = −f₂₂·ξy − f₂₃·φ
//! M_z =  f₂₃·ξy − f₃₃·φ           (note the opposite sign of the f₂₃ term)
//! ```
//!
//! # Shen–Hedrick–Elkins
//! Shen, Hedrick & Elkins (1983) saturate the linear resultant with the cubic of Johnson &
//! Vermeulen (1964) and scale all three linear components by the same factor:
//! ```text
//! τ = √(T_x,lin² + T_y,lin²),   u = τ/(μN)
//! T_sat = μN·(u − u²/3 + u³/27) = μN·[1 − (1 − u/3)³]     for u < 3
//! T_sat = μN                                               for u ≥ 3
//! (T_x, T_y, M_z) = (T_sat/τ)·(T_x,lin, T_y,lin, M_z,lin),  T_sat/τ = 1 − u/3 + u²/27 (u < 3), 1/u (u ≥ 3)
//! ```
//! The factor is written as a polynomial in u, so τ = 0 needs no special case (the factor is 1
//! there, the forces are 0 and M_z keeps its linear value). T_sat is C² at u = 3; spin enters
//! only through the linear f₂₃ and f₃₃ terms.
//!
//! # Polach
//! Polach (1999) for the closed form and the spin correction, Polach (2005) for the reduction
//! factors k_A, k_S and the falling friction. With a, b the semi-axes (a along the rolling
//! direction) and μ₀ the patch's friction coefficient:
//! ```text
//! ξ_yC = ξy + φ·a  if |ξy + φ·a| > |ξy|,  else ξy        spin-corrected lateral creepage
//! s = √(ξx² + ξy²),   s_C = √(ξx² + ξ_yC²)
//! w = |V|·s                                              slip velocity [m/s]
//! μ = μ₀·[(1 − A)·e^(−B·w) + A]                          falling friction (2005)
//! C = (3/8)·(G/a)·c_jk,  c_jk = √((c₁₁·ξx/s)² + (c₂₂·ξy/s)²)   contact shear stiffness [N/m³]
//! ε = (2/3)·C·π·a²·b·s_C/(μN) = (π/4)·f_jk·s_C/(μN),  f_jk = G·a·b·c_jk = √((f₁₁ξx)² + (f₂₂ξy)²)/s
//! F = (2μN/π)·[k_A·ε/(1 + (k_A·ε)²) + arctan(k_S·ε)]
//! T_x = −F·ξx/s_C,   T_y = −F·ξy/s_C + T_yS
//! ```
//! The spin correction of the lateral force (1999, used unchanged in 2005):
//! ```text
//! K_e = 1 + 6.3·(1 − e^(−a/b))
//! ε_M = (8/3)·G·b·√(ab)·c₂₃·|ξ_yC|/(μN·K_e) = (8/3)·f₂₃·|ξ_yC|/(a·μN·K_e)
//! δ   = (ε_M² − 1)/(ε_M² + 1)
//! K_M = ε_M·(δ³/3 − δ²/2 + 1/6) − (1/3)·√((1 − δ²)³) = −(2/3)·ε_M/(1 + ε_M²)²
//! T_yS = (9/16)·a·μN·K_e·K_M·φ/s_C = −f₂₃·φ·(|ξ_yC|/s_C)/(1 + ε_M²)²
//! ```
//! The closed form of K_M follows with q = 1/(1 + ε_M²): δ = 1 − 2q, 1 − δ² = 4ε_M²q²,
//! δ³/3 − δ²/2 + 1/6 = (1 − δ)²(1 + 2δ)/6 = (2/3)q²(3 − 4q) and ε_M²q = 1 − q. It is evaluated in
//! that form (no cancellation at large ε_M); a unit test checks it against the printed form.
//! Polach gives no spin moment; this module returns the linear one scaled as the resultant
//! (raildyn's choice): M_z = χ·(f₂₃·ξy − f₃₃·φ), with χ = F/(f_jk·s_C) =
//! ½·[k_A/(1 + (k_A·ε)²) + arctan(k_S·ε)/ε].
//!
//! Limits, used by the tests:
//! - small creepage: F → ((k_A + k_S)/2)·f_jk·s_C, so T_x → −((k_A + k_S)/2)·f₁₁·ξx and
//!   T_y → −((k_A + k_S)/2)·f₂₂·ξy − f₂₃·φ·|ξ_yC|/s_C; with k_A = k_S = 1 (Polach 1999) and
//!   ξx = 0 this is Kalker's linear law. With both ξx and ξy the resultant has Kalker's linear
//!   magnitude but the direction of the creepage (Polach's one coefficient c_jk);
//! - large creepage: F → μ(w)·N (the rational term → 0, arctan → π/2), i.e. μ₀·N at V = 0 and
//!   A·μ₀·N as w → ∞; 1 − F/(μN) < 2/(π·k_S·ε);
//! - F ≤ μ(w)·N for every creepage because k_S ≤ k_A: k_A·ε/(1 + (k_A·ε)²) + arctan(k_S·ε) ≤
//!   x/(1 + x²) + arctan x ≤ π/2 with x = k_A·ε. The spin force T_yS is added to T_y outside
//!   that bound (as in Polach's formulas), so with spin the resultant can exceed μN: a scan of
//!   ξy ∈ ±[1e-5, 0.1], φ ∈ [0.01, 100] 1/m on the CONTACT `fastsim.inp` patch found at most
//!   0.98·μN with the dry set and 1.08·μN with the wet set. It is not clamped.
//!
//! ## Parameters
//! | Name | Symbol | Dry (Polach 2005) | Wet (Polach 2005) | Range |
//! | --- | --- | --- | --- | --- |
//! | [`PolachParameters::adhesion_reduction`] | k_A [-] | 1.00 | 0.30 | (0, 1] |
//! | [`PolachParameters::slip_reduction`] | k_S [-] | 0.40 | 0.10 | (0, k_A] |
//! | [`PolachParameters::limit_friction_ratio`] | A = μ∞/μ₀ [-] | 0.40 | 0.40 | [0, 1] |
//! | [`PolachParameters::friction_decay`] | B [s/m] | 0.60 | 0.20 | [0, ∞) |
//! | [`Patch::friction`] | μ₀ [-] | 0.55 | 0.30 | [0, ∞) |
//!
//! ## What was verified, and how
//! The primary papers were not available to read. The formulas above were cross-checked against
//! secondary public material, read, not copied:
//! - Polach (1999) closed form, ε with C = (3/8)(G/a)c_jk, ξ_yC, ε_M, δ, K_M and F_yS: two
//!   independent public transcriptions of Polach's formulas (a Cython translation of the
//!   paper's FORTRAN listing, and a Python implementation with k_A, k_S). They agree on every
//!   term except the sign of the second term of K_M; the form used here is the one whose small-
//!   creepage limit is exactly Kalker's f₂₃ (the other changes sign with ε_M), and one of the
//!   two transcriptions uses it. Whether |ξy + φa| > |ξy| selects ξy + φa (used here) or ξy
//!   differs between the two as well; the form used here lets spin add to the lateral creepage
//!   only when the two act in the same direction (the other transcription uses it; the paper's
//!   wording was not checked).
//! - Polach (2005) k_A, k_S (k_S ≤ k_A ≤ 1), μ = μ₀[(1 − A)e^(−Bw) + A] and the dry and wet
//!   parameter sets (the paper's Table 2): a public C# implementation quoting "Polach (2005)
//!   Table 2" with exactly these values, and Open Rails (`Axle.cs`, which cites Wear 2005), whose
//!   linear fits of k_A, k_S, B in μ₀ reproduce both sets exactly. The table's number and the
//!   values were **not** checked against the paper itself.
//! - Not verified: whether Polach (2005) applies k_A, k_S or the falling friction to the spin
//!   term (here: the falling μ yes, the reduction factors no, as in the 1999 formulas); whether
//!   the slip velocity is w = V·s or V·s_C (here V·s, the slip velocity of the patch centre,
//!   which spin does not move).
//! - Shen–Hedrick–Elkins: the cubic as in the research note `shared/research/simulator.md`
//!   §2.4; its algebra (C² at u = 3, equal to linear at u → 0) is checked by the tests, the 1983
//!   paper was not re-read. The bibliographic details of Johnson & Vermeulen below are from
//!   memory, not re-checked.
//!
//! ## References
//! - J.J. Kalker (1967), *On the rolling contact of two elastic bodies in the presence of dry
//!   friction*, thesis, Delft; Kalker (1990), *Three-dimensional elastic bodies in rolling
//!   contact*, Kluwer (the linear theory and its sign convention).
//! - K.L. Johnson & P.J. Vermeulen (1964), *Contact of nonspherical elastic bodies transmitting
//!   tangential forces*, J. Appl. Mech. 31, 338–340 (the cubic).
//! - Z.Y. Shen, J.K. Hedrick & J.A. Elkins (1983), *A comparison of alternative creep force
//!   models for rail vehicle dynamic analysis*, Proc. 8th IAVSD Symposium, MIT, Swets &
//!   Zeitlinger.
//! - O. Polach (1999), *A fast wheel–rail forces calculation computer code*, Vehicle System
//!   Dynamics 33 (suppl.), 728–739.
//! - O. Polach (2005), *Creep forces in simulations of traction vehicles running on adhesion
//!   limit*, Wear 258, 992–1000 (k_A, k_S, falling friction, Table 2).
//!
//! # Example
//! ```
//! use raildyn_contact::creep::{CreepLaw, Creepage, Patch, PolachParameters};
//! use raildyn_contact::{ElasticMaterial, combined, hertz::hertz, kalker::creep_coefficients};
//!
//! // CONTACT's `fastsim.inp` patch: N = 82 kN, a = 8 mm, b = 4 mm; μ = 0.3.
//! let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
//! let pair = combined(&steel, &steel)?;
//! let contact = hertz(82.0e3, 0.8464, 2.406, &pair)?;
//! let patch = Patch::from_hertz(&contact, creep_coefficients(&contact, &pair)?, 0.3)?;
//!
//! // The default law saturates: a small creepage is nearly linear, a large one slides at μN.
//! let law = CreepLaw::default();
//! assert_eq!(law.name(), "shen-hedrick-elkins");
//! let small = law.forces(&patch, Creepage::new(1e-5, 0.0, 0.0), 30.0);
//! let linear = CreepLaw::KalkerLinear.forces(&patch, Creepage::new(1e-5, 0.0, 0.0), 30.0);
//! assert!((small.longitudinal / linear.longitudinal - 1.0).abs() < 2e-3);
//! let large = law.forces(&patch, Creepage::new(0.05, 0.0, 0.0), 30.0);
//! assert!((large.longitudinal + 0.3 * 82.0e3).abs() < 1e-9);
//!
//! // Polach by name, with the dry parameter set; a lifted wheel (N ≤ 0) carries nothing.
//! assert_eq!(CreepLaw::from_name("polach"), Some(CreepLaw::Polach(PolachParameters::dry())));
//! let lifted = patch.with_normal_force(-10.0)?;
//! let polach = CreepLaw::Polach(PolachParameters::dry());
//! let none = polach.forces(&lifted, Creepage::new(0.01, 0.0, 0.0), 30.0);
//! assert_eq!(none, raildyn_contact::creep::CreepForce::ZERO);
//! # Ok::<(), raildyn_contact::ContactError>(())
//! ```

use crate::error::{ContactError, Result};
use crate::hertz::HertzContact;
use crate::kalker::CreepCoefficients;
use std::f64::consts::FRAC_PI_4;

/// The creepages of one contact patch (Kalker's definitions, see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Creepage {
    /// Longitudinal creepage ξx [-]: slip velocity along the rolling direction over V.
    pub longitudinal: f64,
    /// Lateral creepage ξy [-]: lateral slip velocity over V.
    pub lateral: f64,
    /// Spin φ [1/m]: relative angular velocity about the contact normal over V.
    pub spin: f64,
}

impl Creepage {
    /// Creepages ξx [-], ξy [-] and spin φ [1/m].
    pub const fn new(longitudinal: f64, lateral: f64, spin: f64) -> Self {
        Self {
            longitudinal,
            lateral,
            spin,
        }
    }
}

/// The creep forces on the wheel, in the contact plane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CreepForce {
    /// Longitudinal creep force T_x [N].
    pub longitudinal: f64,
    /// Lateral creep force T_y [N].
    pub lateral: f64,
    /// Spin creep moment M_z [N·m] about the contact normal.
    pub spin_moment: f64,
}

impl CreepForce {
    /// No force and no moment: a lifted wheel, a frictionless contact, or zero creepage.
    pub const ZERO: Self = Self {
        longitudinal: 0.0,
        lateral: 0.0,
        spin_moment: 0.0,
    };

    /// Magnitude √(T_x² + T_y²) [N] of the tangential force.
    pub fn tangential(&self) -> f64 {
        self.longitudinal.hypot(self.lateral)
    }
}

/// What a creep law needs of one contact patch at its current load: the linear creep
/// coefficients, the normal load, the friction coefficient and the semi-axes.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `coefficients` | f₁₁, f₂₂ / f₂₃ / f₃₃ | N / N·m / N·m² | f₁₁, f₂₂, f₃₃ > 0, f₂₃ ≥ 0, finite |
/// | `normal_force` | N | N | finite; ≤ 0 is a lifted wheel (zero forces) |
/// | `friction` | μ (μ₀ for Polach) | - | [0, ∞), finite |
/// | `semi_axis_rolling`, `semi_axis_lateral` | a, b | m | (0, ∞), finite |
///
/// For a lifted wheel (N ≤ 0) the coefficients and semi-axes are not used: they need only be
/// finite and ≥ 0, so that a patch scaled to zero load is still a valid patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    f11: f64,
    f22: f64,
    f23: f64,
    f33: f64,
    normal_force: f64,
    friction: f64,
    semi_axis_rolling: f64,
    semi_axis_lateral: f64,
}

impl Patch {
    /// A patch from its linear creep coefficients, normal load N [N], friction coefficient
    /// μ [-] and semi-axes a (rolling direction) and b (lateral) [m].
    ///
    /// # Errors
    /// [`ContactError::InvalidFriction`] if μ is negative or not finite;
    /// [`ContactError::InvalidCreepInput`] if N is not finite, or, for N > 0, a coefficient or
    /// semi-axis is out of the range in the [type's table](Patch) (for N ≤ 0: negative or not
    /// finite).
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ContactError, ElasticMaterial, combined, hertz::hertz};
    /// use raildyn_contact::{creep::Patch, kalker::creep_coefficients};
    ///
    /// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
    /// let pair = combined(&steel, &steel)?;
    /// let contact = hertz(82.0e3, 0.8464, 2.406, &pair)?;
    /// let f = creep_coefficients(&contact, &pair)?;
    /// let patch = Patch::new(f, 82.0e3, 0.3, 8.0e-3, 4.0e-3)?;
    /// assert_eq!(patch.normal_force(), 82.0e3);
    /// assert!(matches!(
    ///     Patch::new(f, 82.0e3, 0.3, 0.0, 4.0e-3),
    ///     Err(ContactError::InvalidCreepInput { .. })
    /// ));
    /// # Ok::<(), ContactError>(())
    /// ```
    #[inline]
    pub fn new(
        coefficients: CreepCoefficients,
        normal_force: f64,
        friction: f64,
        semi_axis_rolling: f64,
        semi_axis_lateral: f64,
    ) -> Result<Self> {
        if !normal_force.is_finite() {
            return Err(ContactError::InvalidCreepInput {
                name: "normal force N [N]",
                expected: "finite (<= 0 for a lifted wheel)",
                value: normal_force,
            });
        }
        if !(friction.is_finite() && friction >= 0.0) {
            return Err(ContactError::InvalidFriction(friction));
        }
        let loaded = normal_force > 0.0;
        // Loaded: strictly positive where a law divides by it or needs a stiffness; lifted:
        // unused, only finite and non-negative.
        let check = |name, value: f64, may_be_zero: bool| {
            let ok =
                value.is_finite() && (value > 0.0 || (value == 0.0 && (may_be_zero || !loaded)));
            if ok {
                Ok(value)
            } else {
                Err(ContactError::InvalidCreepInput {
                    name,
                    expected: if may_be_zero || !loaded {
                        "finite and >= 0"
                    } else {
                        "finite and > 0 (a loaded patch)"
                    },
                    value,
                })
            }
        };
        let f11 = check("creep coefficient f11 [N]", coefficients.f11, false)?;
        let f22 = check("creep coefficient f22 [N]", coefficients.f22, false)?;
        let f23 = check("creep coefficient f23 [N·m]", coefficients.f23, true)?;
        let f33 = check("creep coefficient f33 [N·m²]", coefficients.f33, false)?;
        let a = check("semi-axis a (rolling) [m]", semi_axis_rolling, false)?;
        let b = check("semi-axis b (lateral) [m]", semi_axis_lateral, false)?;
        Ok(Self {
            f11,
            f22,
            f23,
            f33,
            normal_force,
            friction,
            semi_axis_rolling: a,
            semi_axis_lateral: b,
        })
    }

    /// A patch from the four coefficients [f₁₁, f₂₂ [N], f₂₃ [N·m], f₃₃ [N·m²]] (a simulator's
    /// tabulated values at the current load) and, as in [`Patch::new`], N [N], μ [-], a and b [m].
    ///
    /// # Errors
    /// As [`Patch::new`].
    #[inline]
    pub fn from_coefficients(
        [f11, f22, f23, f33]: [f64; 4],
        normal_force: f64,
        friction: f64,
        semi_axis_rolling: f64,
        semi_axis_lateral: f64,
    ) -> Result<Self> {
        Self::new(
            CreepCoefficients {
                f11,
                f22,
                f23,
                f33,
                kalker: crate::kalker::KalkerCoefficients {
                    c11: 0.0,
                    c22: 0.0,
                    c23: 0.0,
                    c33: 0.0,
                },
            },
            normal_force,
            friction,
            semi_axis_rolling,
            semi_axis_lateral,
        )
    }

    /// (8/3)·f₂₃/(a·K_e) [N], K_e = 1 + 6.3·(1 − e^(−a/b)) (Polach 1999), so that Polach's
    /// ε_M = this·|ξ_yC|/(μN); 0 for a lifted wheel. Computed when asked (only Polach's law
    /// needs it).
    fn spin_stiffness(&self) -> f64 {
        let (a, b) = (self.semi_axis_rolling, self.semi_axis_lateral);
        if a > 0.0 && b > 0.0 {
            let ellipse_factor = 1.0 + 6.3 * (1.0 - (-a / b).exp());
            8.0 / 3.0 * self.f23 / (a * ellipse_factor)
        } else {
            0.0
        }
    }

    /// The patch of a solved Hertz contact: its load and semi-axes, the creep coefficients
    /// `coefficients` (usually [`creep_coefficients`](crate::kalker::creep_coefficients) of the
    /// same contact) and the friction coefficient μ [-].
    ///
    /// # Errors
    /// As [`Patch::new`].
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ElasticMaterial, combined, hertz::hertz, kalker::creep_coefficients};
    /// use raildyn_contact::creep::Patch;
    ///
    /// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
    /// let pair = combined(&steel, &steel)?;
    /// let contact = hertz(82.0e3, 0.8464, 2.406, &pair)?;
    /// let patch = Patch::from_hertz(&contact, creep_coefficients(&contact, &pair)?, 0.3)?;
    /// assert!((patch.semi_axis_rolling() - 8.0e-3).abs() < 5e-7);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    pub fn from_hertz(
        contact: &HertzContact,
        coefficients: CreepCoefficients,
        friction: f64,
    ) -> Result<Self> {
        Self::new(
            coefficients,
            contact.load(),
            friction,
            contact.semi_axis_rolling(),
            contact.semi_axis_lateral(),
        )
    }

    /// The same patch with another normal force N [N] and everything else unchanged (a wheel
    /// lifting off keeps its last coefficients, which are then unused). Cheap: no
    /// recomputation unless a lifted patch is loaded again.
    ///
    /// # Errors
    /// As [`Patch::new`]: N must be finite; loading a lifted patch (N ≤ 0 → N > 0) needs positive
    /// coefficients and semi-axes.
    pub fn with_normal_force(&self, normal_force: f64) -> Result<Self> {
        if normal_force > 0.0 && self.normal_force <= 0.0 {
            return Self::new(
                self.coefficients(),
                normal_force,
                self.friction,
                self.semi_axis_rolling,
                self.semi_axis_lateral,
            );
        }
        if !normal_force.is_finite() {
            return Err(ContactError::InvalidCreepInput {
                name: "normal force N [N]",
                expected: "finite (<= 0 for a lifted wheel)",
                value: normal_force,
            });
        }
        Ok(Self {
            normal_force,
            ..*self
        })
    }

    /// The same contact (same curvatures, materials and friction) pressed with normal force
    /// N [N] instead of this patch's N₀.
    ///
    /// # Formula
    /// Hertz's scaling laws (Johnson 1985, eq. 4.25–4.28) and Kalker's coefficients, which depend
    /// only on a/b and ν and so do not change with the load; r = (N/N₀)^(1/3):
    /// ```text
    /// a, b ∝ r,   f₁₁, f₂₂ = G·a·b·C ∝ r²,   f₂₃ = G·(ab)^1.5·C₂₃ ∝ r³,   f₃₃ = G·(ab)²·C₃₃ ∝ r⁴
    /// ```
    /// N ≤ 0 gives a lifted patch whose coefficients and semi-axes are 0.
    ///
    /// # Errors
    /// [`ContactError::InvalidCreepInput`] if this patch is lifted (N₀ ≤ 0: there is nothing to
    /// scale) or N is not finite.
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ElasticMaterial, combined, hertz::hertz, kalker::creep_coefficients};
    /// use raildyn_contact::creep::Patch;
    ///
    /// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
    /// let pair = combined(&steel, &steel)?;
    /// let contact = hertz(82.0e3, 0.8464, 2.406, &pair)?;
    /// let patch = Patch::from_hertz(&contact, creep_coefficients(&contact, &pair)?, 0.3)?;
    /// let heavier = patch.at_load(8.0 * 82.0e3)?; // r = 2
    /// assert!((heavier.semi_axis_rolling() / patch.semi_axis_rolling() - 2.0).abs() < 1e-14);
    /// assert!((heavier.f33() / patch.f33() - 16.0).abs() < 1e-13);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    pub fn at_load(&self, normal_force: f64) -> Result<Self> {
        if self.normal_force <= 0.0 {
            return Err(ContactError::InvalidCreepInput {
                name: "normal force N₀ [N] of the patch to scale",
                expected: "> 0 (a loaded patch)",
                value: self.normal_force,
            });
        }
        if !normal_force.is_finite() {
            return Err(ContactError::InvalidCreepInput {
                name: "normal force N [N]",
                expected: "finite (<= 0 for a lifted wheel)",
                value: normal_force,
            });
        }
        let r = if normal_force > 0.0 {
            (normal_force / self.normal_force).cbrt()
        } else {
            0.0
        };
        let r2 = r * r;
        Ok(Self {
            f11: self.f11 * r2,
            f22: self.f22 * r2,
            f23: self.f23 * r2 * r,
            f33: self.f33 * r2 * r2,
            normal_force,
            friction: self.friction,
            semi_axis_rolling: self.semi_axis_rolling * r,
            semi_axis_lateral: self.semi_axis_lateral * r,
        })
    }

    /// The linear creep coefficients f₁₁, f₂₂ [N], f₂₃ [N·m], f₃₃ [N·m²] (their dimensionless
    /// `kalker` part is not kept and is returned as zeros).
    fn coefficients(&self) -> CreepCoefficients {
        CreepCoefficients {
            f11: self.f11,
            f22: self.f22,
            f23: self.f23,
            f33: self.f33,
            kalker: crate::kalker::KalkerCoefficients {
                c11: 0.0,
                c22: 0.0,
                c23: 0.0,
                c33: 0.0,
            },
        }
    }

    /// Longitudinal creep coefficient f₁₁ [N].
    pub fn f11(&self) -> f64 {
        self.f11
    }

    /// Lateral creep coefficient f₂₂ [N].
    pub fn f22(&self) -> f64 {
        self.f22
    }

    /// Lateral/spin creep coefficient f₂₃ [N·m].
    pub fn f23(&self) -> f64 {
        self.f23
    }

    /// Spin creep coefficient f₃₃ [N·m²].
    pub fn f33(&self) -> f64 {
        self.f33
    }

    /// Normal force N [N]; ≤ 0 for a lifted wheel.
    pub fn normal_force(&self) -> f64 {
        self.normal_force
    }

    /// Friction coefficient μ [-] (for Polach's law, μ₀: the maximum, at zero slip velocity).
    pub fn friction(&self) -> f64 {
        self.friction
    }

    /// Semi-axis a [m] of the contact ellipse along the rolling direction.
    pub fn semi_axis_rolling(&self) -> f64 {
        self.semi_axis_rolling
    }

    /// Semi-axis b [m] of the contact ellipse along the lateral direction.
    pub fn semi_axis_lateral(&self) -> f64 {
        self.semi_axis_lateral
    }
}

/// The parameters of Polach's law (Polach 2005), checked.
///
/// | Name | Symbol | Default ([`dry`](Self::dry)) | Range |
/// | --- | --- | --- | --- |
/// | `adhesion_reduction` | k_A [-] | 1.00 | (0, 1] |
/// | `slip_reduction` | k_S [-] | 0.40 | (0, k_A] |
/// | `limit_friction_ratio` | A = μ∞/μ₀ [-] | 0.40 | [0, 1] |
/// | `friction_decay` | B [s/m] | 0.60 | [0, ∞) |
///
/// The maximum friction μ₀ is the patch's [`Patch::friction`]; Polach's dry set goes with
/// μ₀ = [`PolachParameters::DRY_FRICTION`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolachParameters {
    adhesion_reduction: f64,
    slip_reduction: f64,
    limit_friction_ratio: f64,
    friction_decay: f64,
}

impl Default for PolachParameters {
    /// The dry set, [`PolachParameters::dry`].
    fn default() -> Self {
        Self::dry()
    }
}

impl PolachParameters {
    /// μ₀ [-] of Polach's dry set (Polach 2005, Table 2; see the [module docs](self) for how
    /// it was checked).
    pub const DRY_FRICTION: f64 = 0.55;

    /// μ₀ [-] of Polach's wet set (Polach 2005, Table 2).
    pub const WET_FRICTION: f64 = 0.30;

    /// Checked parameters: reduction factors k_A (area of adhesion) and k_S (area of slip) [-],
    /// the ratio A = μ∞/μ₀ [-] of the friction at infinite slip velocity to the maximum, and the
    /// exponential decay B [s/m] of the friction with the slip velocity.
    ///
    /// # Errors
    /// [`ContactError::InvalidCreepInput`] naming the parameter if k_A ∉ (0, 1], k_S ∉ (0, k_A],
    /// A ∉ [0, 1] or B ∉ [0, ∞) (Polach 2005: k_S ≤ k_A ≤ 1).
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ContactError, creep::PolachParameters};
    ///
    /// assert_eq!(PolachParameters::new(1.0, 0.4, 0.4, 0.6)?, PolachParameters::dry());
    /// assert!(matches!(
    ///     PolachParameters::new(0.3, 0.4, 0.4, 0.6), // k_S > k_A
    ///     Err(ContactError::InvalidCreepInput { .. })
    /// ));
    /// # Ok::<(), ContactError>(())
    /// ```
    pub fn new(
        adhesion_reduction: f64,
        slip_reduction: f64,
        limit_friction_ratio: f64,
        friction_decay: f64,
    ) -> Result<Self> {
        let invalid = |name, expected, value| {
            Err(ContactError::InvalidCreepInput {
                name,
                expected,
                value,
            })
        };
        if !(adhesion_reduction > 0.0 && adhesion_reduction <= 1.0) {
            return invalid(
                "polach reduction factor k_A (area of adhesion) [-]",
                "in (0, 1]",
                adhesion_reduction,
            );
        }
        if !(slip_reduction > 0.0 && slip_reduction <= adhesion_reduction) {
            return invalid(
                "polach reduction factor k_S (area of slip) [-]",
                "in (0, k_A] (k_S <= k_A <= 1)",
                slip_reduction,
            );
        }
        if !(0.0..=1.0).contains(&limit_friction_ratio) {
            return invalid(
                "polach friction ratio A = μ∞/μ₀ [-]",
                "in [0, 1]",
                limit_friction_ratio,
            );
        }
        if !(friction_decay.is_finite() && friction_decay >= 0.0) {
            return invalid(
                "polach friction decay B [s/m]",
                "finite and >= 0",
                friction_decay,
            );
        }
        Ok(Self {
            adhesion_reduction,
            slip_reduction,
            limit_friction_ratio,
            friction_decay,
        })
    }

    /// Polach's dry set: k_A = 1.00, k_S = 0.40, A = 0.40, B = 0.60 s/m, to be used with
    /// μ₀ = 0.55 ([`Self::DRY_FRICTION`]). Source: Polach (2005), Table 2, as quoted by public
    /// implementations (not checked against the paper; see the [module docs](self)).
    pub const fn dry() -> Self {
        Self {
            adhesion_reduction: 1.0,
            slip_reduction: 0.4,
            limit_friction_ratio: 0.4,
            friction_decay: 0.6,
        }
    }

    /// Polach's wet set: k_A = 0.30, k_S = 0.10, A = 0.40, B = 0.20 s/m, to be used with
    /// μ₀ = 0.30 ([`Self::WET_FRICTION`]). Source as [`Self::dry`].
    pub const fn wet() -> Self {
        Self {
            adhesion_reduction: 0.3,
            slip_reduction: 0.1,
            limit_friction_ratio: 0.4,
            friction_decay: 0.2,
        }
    }

    /// Polach's original law (1999): no reduction (k_A = k_S = 1) and constant friction
    /// (A = 1, B = 0). Its small-creepage limit is Kalker's linear law.
    pub const fn unreduced() -> Self {
        Self {
            adhesion_reduction: 1.0,
            slip_reduction: 1.0,
            limit_friction_ratio: 1.0,
            friction_decay: 0.0,
        }
    }

    /// Reduction factor k_A [-] in the area of adhesion.
    pub fn adhesion_reduction(&self) -> f64 {
        self.adhesion_reduction
    }

    /// Reduction factor k_S [-] in the area of slip.
    pub fn slip_reduction(&self) -> f64 {
        self.slip_reduction
    }

    /// Ratio A = μ∞/μ₀ [-] of the friction at infinite slip velocity to the maximum friction.
    pub fn limit_friction_ratio(&self) -> f64 {
        self.limit_friction_ratio
    }

    /// Exponential friction decay B [s/m].
    pub fn friction_decay(&self) -> f64 {
        self.friction_decay
    }

    /// The falling friction μ = μ₀·[(1 − A)·e^(−B·w) + A] [-] at slip velocity w [m/s]
    /// (Polach 2005), for maximum friction μ₀ [-].
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::creep::PolachParameters;
    ///
    /// let dry = PolachParameters::dry();
    /// assert_eq!(dry.friction(0.55, 0.0), 0.55);
    /// assert!((dry.friction(0.55, 1e3) - 0.4 * 0.55).abs() < 1e-15);
    /// ```
    pub fn friction(&self, max_friction: f64, slip_velocity: f64) -> f64 {
        let decay = if self.friction_decay == 0.0 {
            1.0 // e⁰, also for an infinite slip velocity
        } else {
            (-self.friction_decay * slip_velocity.abs()).exp()
        };
        max_friction * ((1.0 - self.limit_friction_ratio) * decay + self.limit_friction_ratio)
    }
}

/// A creep-force law; [`CreepLaw::ShenHedrickElkins`] is the default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum CreepLaw {
    /// Kalker's linear theory: unbounded, valid for small creepages only.
    KalkerLinear,
    /// Kalker's linear forces saturated by the Johnson–Vermeulen cubic (Shen, Hedrick & Elkins
    /// 1983): fast, bounded by μN.
    #[default]
    ShenHedrickElkins,
    /// Polach's law (1999, 2005) with reduction factors, falling friction and the spin
    /// correction of the lateral force.
    Polach(PolachParameters),
}

impl CreepLaw {
    /// The names [`CreepLaw::from_name`] accepts, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["kalker-linear", "shen-hedrick-elkins", "polach"];

    /// The law called `name` (one of [`CreepLaw::NAMES`]); `"polach"` takes the dry parameters
    /// [`PolachParameters::dry`]. `None` for any other name.
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::creep::CreepLaw;
    ///
    /// for name in CreepLaw::NAMES {
    ///     assert_eq!(CreepLaw::from_name(name).map(|law| law.name()), Some(name));
    /// }
    /// assert_eq!(CreepLaw::from_name("fastsim"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "kalker-linear" => Some(Self::KalkerLinear),
            "shen-hedrick-elkins" => Some(Self::ShenHedrickElkins),
            "polach" => Some(Self::Polach(PolachParameters::dry())),
            _ => None,
        }
    }

    /// The law's name, as [`CreepLaw::from_name`] reads it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::KalkerLinear => "kalker-linear",
            Self::ShenHedrickElkins => "shen-hedrick-elkins",
            Self::Polach(_) => "polach",
        }
    }

    /// The creep forces on the wheel of `patch` at creepages `creepage` and rolling speed
    /// V = `speed` [m/s] (used only by Polach's falling friction, through w = |V|·s).
    ///
    /// Never panics and never allocates. A lifted wheel (N ≤ 0) or a frictionless saturating law
    /// (μ = 0) gives [`CreepForce::ZERO`], and so does zero creepage. A NaN creepage or speed is
    /// not masked: it gives NaN forces.
    ///
    /// # Formula
    /// See the [module docs](self): Kalker's linear law, its Shen–Hedrick–Elkins saturation,
    /// Polach's closed form.
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ElasticMaterial, combined, hertz::hertz, kalker::creep_coefficients};
    /// use raildyn_contact::creep::{CreepLaw, Creepage, Patch};
    ///
    /// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
    /// let pair = combined(&steel, &steel)?;
    /// let contact = hertz(82.0e3, 0.8464, 2.406, &pair)?;
    /// let f = creep_coefficients(&contact, &pair)?;
    /// let patch = Patch::from_hertz(&contact, f, 0.3)?;
    /// let t = CreepLaw::KalkerLinear.forces(&patch, Creepage::new(0.0, 1e-4, 0.1), 30.0);
    /// assert!((t.lateral + f.f22 * 1e-4 + f.f23 * 0.1).abs() < 1e-9);
    /// assert!((t.spin_moment - (f.f23 * 1e-4 - f.f33 * 0.1)).abs() < 1e-12);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    #[inline]
    pub fn forces(&self, patch: &Patch, creepage: Creepage, speed: f64) -> CreepForce {
        if patch.normal_force <= 0.0 {
            return CreepForce::ZERO;
        }
        match self {
            Self::KalkerLinear => kalker_linear(patch, creepage),
            Self::ShenHedrickElkins => shen_hedrick_elkins(patch, creepage),
            Self::Polach(parameters) => polach(patch, creepage, speed, parameters),
        }
    }
}

/// Kalker's linear law (module docs, "Kalker linear").
#[inline]
fn kalker_linear(patch: &Patch, c: Creepage) -> CreepForce {
    CreepForce {
        longitudinal: -patch.f11 * c.longitudinal,
        lateral: -patch.f22 * c.lateral - patch.f23 * c.spin,
        spin_moment: patch.f23 * c.lateral - patch.f33 * c.spin,
    }
}

/// Shen–Hedrick–Elkins saturation of the linear forces (module docs); N > 0.
#[inline]
fn shen_hedrick_elkins(patch: &Patch, c: Creepage) -> CreepForce {
    let limit = patch.friction * patch.normal_force;
    if limit == 0.0 {
        return CreepForce::ZERO;
    }
    let linear = kalker_linear(patch, c);
    let resultant =
        (linear.longitudinal * linear.longitudinal + linear.lateral * linear.lateral).sqrt();
    let u = resultant / limit;
    // T_sat/τ = 1 − u/3 + u²/27 (u < 3), 1/u (u ≥ 3).
    let ratio = if u < 3.0 {
        1.0 - u * (1.0 / 3.0 - u / 27.0)
    } else {
        1.0 / u
    };
    CreepForce {
        longitudinal: ratio * linear.longitudinal,
        lateral: ratio * linear.lateral,
        spin_moment: ratio * linear.spin_moment,
    }
}

/// Polach's law (module docs, "Polach"); N > 0.
#[inline]
fn polach(patch: &Patch, c: Creepage, speed: f64, parameters: &PolachParameters) -> CreepForce {
    let (sx, sy, spin) = (c.longitudinal, c.lateral, c.spin);
    // Spin adds to the lateral creepage when it acts the same way (Polach 1999).
    let shifted = sy + spin * patch.semi_axis_rolling;
    let syc = if shifted.abs() > sy.abs() {
        shifted
    } else {
        sy
    };
    let resultant_squared = sx * sx + syc * syc;
    if resultant_squared == 0.0 {
        return CreepForce::ZERO;
    }
    let resultant = resultant_squared.sqrt();
    let translational = (sx * sx + sy * sy).sqrt();
    // f_jk = G·a·b·c_jk; its direction is undefined for pure spin, where it multiplies ξx = ξy = 0
    // in the forces and only sets χ of the moment: the lateral one is taken.
    let f_jk = if translational > 0.0 {
        let (fx, fy) = (patch.f11 * sx, patch.f22 * sy);
        (fx * fx + fy * fy).sqrt() / translational
    } else {
        patch.f22
    };
    let mu = parameters.friction(patch.friction, speed * translational);
    let limit = mu * patch.normal_force;
    if limit == 0.0 {
        return CreepForce::ZERO;
    }
    let inverse_limit = 1.0 / limit;
    let epsilon = FRAC_PI_4 * f_jk * resultant * inverse_limit;
    let k_a = parameters.adhesion_reduction;
    let k_s = parameters.slip_reduction;
    let adhesion = k_a * epsilon;
    // arctan(k_S·ε)/ε → k_S as ε → 0 (and → 0 as ε → ∞).
    let slip = if epsilon > 0.0 {
        (k_s * epsilon).atan() / epsilon
    } else {
        k_s
    };
    // χ = F/(f_jk·s_C), so that F·ξ/s_C = χ·f_jk·ξ.
    let chi = 0.5 * (k_a / (1.0 + adhesion * adhesion) + slip);
    // T_yS = −f₂₃·φ·(|ξ_yC|/s_C)/(1 + ε_M²)².
    let epsilon_m = patch.spin_stiffness() * syc.abs() * inverse_limit;
    let spin_denominator = 1.0 + epsilon_m * epsilon_m;
    let spin_force =
        -patch.f23 * spin * syc.abs() / (resultant * spin_denominator * spin_denominator);
    CreepForce {
        longitudinal: -chi * f_jk * sx,
        lateral: -chi * f_jk * sy + spin_force,
        spin_moment: chi * (patch.f23 * sy - patch.f33 * spin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hertz::hertz;
    use crate::kalker::creep_coefficients;
    use crate::material::{ElasticMaterial, combined};
    use std::f64::consts::PI;

    /// Kalker linear and the scalings of it are a handful of floating-point operations.
    const ROUNDING: f64 = 1e-14;
    /// At |ξ| = 1e-6 the Shen–Hedrick–Elkins factor is 1 − u/3 + u²/27 with u = τ/(μN) ≈ 5e-4
    /// here: it departs from linear by ≈ 2e-4. Polach departs by O(ε²) ≈ 1e-7 (ε ≈ 3e-4).
    const SHE_SMALL_CREEP: f64 = 1e-3;
    /// Polach's small-creepage limit, see [`SHE_SMALL_CREEP`]: O(ε²) and O(ε_M²) ≈ 1e-7.
    const POLACH_SMALL_CREEP: f64 = 1e-6;
    /// Polach's printed K_M loses digits to cancellation as ε_M grows (δ → 1): at ε_M ≤ 10 about
    /// 1e-13 relative, checked to 1e-10.
    const PRINTED_FORM: f64 = 1e-10;

    /// CONTACT's `fastsim.inp` patch (eve70a/CONTACT): G = 82 GPa, ν = 0.28, N = 82 kN,
    /// A = 0.8464 1/m, B = 2.406 1/m → a = 8 mm, b = 4 mm; with friction `mu`.
    fn patch(mu: f64) -> Patch {
        let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28).expect("valid steel");
        let pair = combined(&steel, &steel).expect("identical bodies combine");
        let contact = hertz(82.0e3, 0.8464, 2.406, &pair).expect("a Hertz patch");
        let f = creep_coefficients(&contact, &pair).expect("a/b = 2 is in the table");
        Patch::from_hertz(&contact, f, mu).expect("a valid patch")
    }

    fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= tolerance,
            "{what}: got {actual}, expected {expected}, relative error {error:e} > {tolerance:e}"
        );
    }

    /// As [`assert_rel`], except that an expected 0 must be met exactly (a component the
    /// creepage does not drive).
    fn assert_component(actual: f64, expected: f64, tolerance: f64, what: &str) {
        if expected == 0.0 {
            assert!(actual == 0.0, "{what}: got {actual}, expected exactly 0");
        } else {
            assert_rel(actual, expected, tolerance, what);
        }
    }

    fn polach_law(parameters: PolachParameters) -> CreepLaw {
        CreepLaw::Polach(parameters)
    }

    /// Polach's K_M as printed (1999), for the identity check.
    fn printed_k_m(epsilon_m: f64) -> f64 {
        let e2 = epsilon_m * epsilon_m;
        let delta = (e2 - 1.0) / (e2 + 1.0);
        epsilon_m * (delta.powi(3) / 3.0 - delta * delta / 2.0 + 1.0 / 6.0)
            - (1.0 - delta * delta).powi(3).sqrt() / 3.0
    }

    /// Kalker's linear law, component by component, including the opposite signs of the f₂₃
    /// terms in T_y and M_z.
    #[test]
    fn kalker_linear_components_and_signs() {
        let p = patch(0.3);
        let c = Creepage::new(1e-3, 2e-3, 0.5);
        let t = CreepLaw::KalkerLinear.forces(&p, c, 30.0);
        assert_rel(t.longitudinal, -p.f11() * 1e-3, ROUNDING, "T_x");
        assert_rel(t.lateral, -p.f22() * 2e-3 - p.f23() * 0.5, ROUNDING, "T_y");
        assert_rel(
            t.spin_moment,
            p.f23() * 2e-3 - p.f33() * 0.5,
            ROUNDING,
            "M_z",
        );
        // Pure lateral creepage: T_y < 0 and M_z > 0; pure spin: both < 0.
        let y = CreepLaw::KalkerLinear.forces(&p, Creepage::new(0.0, 1e-3, 0.0), 0.0);
        assert!(y.lateral < 0.0 && y.spin_moment > 0.0);
        let s = CreepLaw::KalkerLinear.forces(&p, Creepage::new(0.0, 0.0, 0.1), 0.0);
        assert!(s.lateral < 0.0 && s.spin_moment < 0.0);
    }

    /// Small creepages (|ξ| = 1e-6, φ·√(ab) = 1e-6): Shen–Hedrick–Elkins and Polach without
    /// reduction equal Kalker's linear law; Polach's dry set equals ((k_A + k_S)/2)·Kalker in
    /// T_x and in the f₂₂ part of T_y, with the spin force unreduced.
    #[test]
    fn small_creepage_is_kalker_linear() {
        let p = patch(0.3);
        let xi = 1e-6;
        let phi = xi / (p.semi_axis_rolling() * p.semi_axis_lateral()).sqrt();
        let linear = |c| CreepLaw::KalkerLinear.forces(&p, c, 30.0);
        // SHE: every direction, including combined creepage and spin.
        for c in [
            Creepage::new(xi, 0.0, 0.0),
            Creepage::new(0.0, -xi, 0.0),
            Creepage::new(0.0, 0.0, phi),
            Creepage::new(xi, xi, phi),
            Creepage::new(-xi, 0.5 * xi, -phi),
        ] {
            let t = CreepLaw::ShenHedrickElkins.forces(&p, c, 30.0);
            let l = linear(c);
            for (got, want, what) in [
                (t.longitudinal, l.longitudinal, "T_x"),
                (t.lateral, l.lateral, "T_y"),
                (t.spin_moment, l.spin_moment, "M_z"),
            ] {
                assert_component(got, want, SHE_SMALL_CREEP, what);
            }
        }
        // Polach 1999: pure longitudinal, pure lateral, pure spin, lateral with spin (ξx = 0).
        let unreduced = polach_law(PolachParameters::unreduced());
        for c in [
            Creepage::new(xi, 0.0, 0.0),
            Creepage::new(0.0, -xi, 0.0),
            Creepage::new(0.0, 0.0, phi),
            Creepage::new(0.0, xi, phi),
            Creepage::new(0.0, xi, -phi),
        ] {
            let t = unreduced.forces(&p, c, 30.0);
            let l = linear(c);
            assert_component(t.longitudinal, l.longitudinal, POLACH_SMALL_CREEP, "T_x");
            assert_component(t.lateral, l.lateral, POLACH_SMALL_CREEP, "T_y");
            assert_component(t.spin_moment, l.spin_moment, POLACH_SMALL_CREEP, "M_z");
        }
        // Polach 2005 dry: the initial slope is reduced by (k_A + k_S)/2 = 0.7.
        let dry = polach_law(PolachParameters::dry());
        let t = dry.forces(&p, Creepage::new(xi, 0.0, 0.0), 30.0);
        assert_rel(
            t.longitudinal,
            -0.7 * p.f11() * xi,
            POLACH_SMALL_CREEP,
            "dry T_x",
        );
        let t = dry.forces(&p, Creepage::new(0.0, xi, 0.0), 30.0);
        assert_rel(
            t.lateral,
            -0.7 * p.f22() * xi,
            POLACH_SMALL_CREEP,
            "dry T_y",
        );
        let t = dry.forces(&p, Creepage::new(0.0, 0.0, phi), 30.0);
        assert_rel(
            t.lateral,
            -p.f23() * phi,
            POLACH_SMALL_CREEP,
            "dry spin T_y",
        );
        assert_rel(
            t.spin_moment,
            -0.7 * p.f33() * phi,
            POLACH_SMALL_CREEP,
            "dry M_z",
        );
    }

    /// With both ξx and ξy Polach's resultant has Kalker's linear magnitude
    /// √((f₁₁ξx)² + (f₂₂ξy)²) and the direction of the creepage.
    #[test]
    fn polach_combined_creepage_has_kalker_magnitude_along_the_creepage() {
        let p = patch(0.3);
        let c = Creepage::new(1e-6, -2e-6, 0.0);
        let t = polach_law(PolachParameters::unreduced()).forces(&p, c, 30.0);
        let l = CreepLaw::KalkerLinear.forces(&p, c, 30.0);
        assert_rel(t.tangential(), l.tangential(), POLACH_SMALL_CREEP, "|T|");
        assert_rel(t.lateral / t.longitudinal, -2.0, ROUNDING, "direction");
    }

    /// The Shen–Hedrick–Elkins factor equals its closed form 1 − u/3 + u²/27 below u = 3 and
    /// gives exactly μN at and above it.
    #[test]
    fn she_closed_form_and_exact_saturation() {
        let p = patch(0.3);
        let limit = 0.3 * p.normal_force();
        for xi in [1e-5, 1e-4, 5e-4, 1e-3] {
            let c = Creepage::new(xi, 0.3 * xi, 0.0);
            let l = CreepLaw::KalkerLinear.forces(&p, c, 0.0);
            let u = l.tangential() / limit;
            assert!(u < 3.0, "ξ = {xi}: u = {u}");
            let t = CreepLaw::ShenHedrickElkins.forces(&p, c, 0.0);
            assert_rel(
                t.tangential(),
                limit * (u - u * u / 3.0 + u.powi(3) / 27.0),
                ROUNDING,
                "T_sat",
            );
        }
        for xi in [0.01, 0.03, 0.1, 1.0] {
            let c = Creepage::new(xi, -0.5 * xi, 2.0 * xi);
            assert!(CreepLaw::KalkerLinear.forces(&p, c, 0.0).tangential() >= 3.0 * limit);
            let t = CreepLaw::ShenHedrickElkins.forces(&p, c, 0.0);
            assert_rel(t.tangential(), limit, ROUNDING, "saturated");
        }
        // Both sides of u = 3 meet at μN with zero slope: 1 − (1 − u/3)³ is flat there.
        let at_three = 3.0 * limit / p.f11();
        for side in [1.0 - 1e-6, 1.0 + 1e-6] {
            let c = Creepage::new(side * at_three, 0.0, 0.0);
            let t = CreepLaw::ShenHedrickElkins.forces(&p, c, 0.0);
            assert_rel(t.tangential(), limit, ROUNDING, "u = 3 ± 1e-6");
        }
    }

    /// The saturated force has the direction of the linear force, and M_z is scaled by the same
    /// factor.
    #[test]
    fn she_keeps_the_direction_of_the_linear_force() {
        let p = patch(0.36);
        for c in [
            Creepage::new(2e-3, 1e-3, 0.3),
            Creepage::new(-1e-4, 3e-3, -1.0),
            Creepage::new(0.02, -0.01, 0.0),
        ] {
            let t = CreepLaw::ShenHedrickElkins.forces(&p, c, 0.0);
            let l = CreepLaw::KalkerLinear.forces(&p, c, 0.0);
            let cross = t.longitudinal * l.lateral - t.lateral * l.longitudinal;
            let dot = t.longitudinal * l.longitudinal + t.lateral * l.lateral;
            assert!(dot > 0.0);
            assert!(cross.abs() <= ROUNDING * t.tangential() * l.tangential());
            assert_rel(
                t.spin_moment / l.spin_moment,
                t.tangential() / l.tangential(),
                ROUNDING,
                "M_z factor",
            );
        }
    }

    /// Large creepage: Polach's force tends to μ(w)·N from below, within the asymptote
    /// 1 − F/(μN) < 2/(π·k_S·ε): μ₀N at V = 0, μ₀·[(1 − A)e^(−Bw) + A]·N at V = 30 m/s.
    #[test]
    fn polach_large_creepage_tends_to_mu_n() {
        let mu0 = PolachParameters::DRY_FRICTION;
        let p = patch(mu0);
        let dry = PolachParameters::dry();
        for (xi, speed) in [(0.2, 0.0), (0.5, 0.0), (0.2, 30.0), (0.5, 30.0)] {
            let t = polach_law(dry).forces(&p, Creepage::new(xi, 0.0, 0.0), speed);
            let mu = mu0 * (0.6 * (-0.6 * speed * xi).exp() + 0.4);
            let limit = mu * p.normal_force();
            let epsilon = FRAC_PI_4 * p.f11() * xi / limit;
            let shortfall = 1.0 - t.tangential() / limit;
            assert!(
                shortfall > 0.0 && shortfall < 2.0 / (PI * 0.4 * epsilon),
                "ξ {xi} V {speed}: shortfall {shortfall:e}, ε {epsilon}"
            );
        }
        // With falling friction the large-slip force approaches A·μ₀·N = 0.4·μ₀·N (w = 15 m/s
        // here, e^(−9) ≈ 1.2e-4 above it), short of it by less than the asymptote.
        let t = polach_law(dry).forces(&p, Creepage::new(0.5, 0.0, 0.0), 30.0);
        let expected = 0.4 + 0.6 * (-9.0_f64).exp();
        let epsilon = FRAC_PI_4 * p.f11() * 0.5 / (expected * mu0 * p.normal_force());
        let ratio = t.tangential() / (mu0 * p.normal_force());
        assert!(ratio < expected && ratio > expected * (1.0 - 2.0 / (PI * 0.4 * epsilon)));
    }

    /// Polach 1999 closed form at ε = 1 (pure longitudinal, constant friction):
    /// F = (2μN/π)·(1/2 + π/4) = μN·(1/π + 1/2).
    #[test]
    fn polach_closed_form_at_unit_gradient() {
        let p = patch(0.3);
        let limit = 0.3 * p.normal_force();
        let xi = limit / (FRAC_PI_4 * p.f11());
        let t =
            polach_law(PolachParameters::unreduced()).forces(&p, Creepage::new(xi, 0.0, 0.0), 0.0);
        assert_rel(
            -t.longitudinal,
            limit * (1.0 / PI + 0.5),
            ROUNDING,
            "F(ε = 1)",
        );
        // Dry set at ε = 1: (2μN/π)·(1/2 + arctan 0.4).
        let t = polach_law(PolachParameters::dry()).forces(&p, Creepage::new(xi, 0.0, 0.0), 0.0);
        assert_rel(
            -t.longitudinal,
            2.0 * limit / PI * (0.5 + 0.4_f64.atan()),
            ROUNDING,
            "dry F(ε = 1)",
        );
    }

    /// The closed form K_M = −(2/3)·ε_M/(1 + ε_M²)² equals Polach's printed form.
    #[test]
    fn spin_factor_closed_form_equals_the_printed_form() {
        for k in 0..=60 {
            let epsilon_m = 10_f64.powf(-2.0 + 3.0 * f64::from(k) / 60.0);
            let closed = -2.0 / 3.0 * epsilon_m / (1.0 + epsilon_m * epsilon_m).powi(2);
            assert_rel(printed_k_m(epsilon_m), closed, PRINTED_FORM, "K_M");
        }
    }

    /// Pure spin: Polach's lateral force peaks where ε_M = 1/√3, at
    /// (9/16)·K_e·μN·(2/3)(1/√3)(9/16) = (27√3/384)·K_e·μN.
    #[test]
    fn polach_pure_spin_peak() {
        let mu = 0.3;
        let p = patch(mu);
        let limit = mu * p.normal_force();
        let (a, b) = (p.semi_axis_rolling(), p.semi_axis_lateral());
        let ellipse_factor = 1.0 + 6.3 * (1.0 - (-a / b).exp());
        // ε_M = (8/3)·f₂₃·|φ|·a/(a·μN·K_e) = 1/√3.
        let peak_spin = limit * ellipse_factor / (8.0 / 3.0 * p.f23() * 3_f64.sqrt());
        let law = polach_law(PolachParameters::dry());
        let at = |phi: f64| law.forces(&p, Creepage::new(0.0, 0.0, phi), 30.0).lateral;
        let peak = 27.0 * 3_f64.sqrt() / 384.0 * ellipse_factor * limit;
        assert_rel(-at(peak_spin), peak, ROUNDING, "peak");
        assert_rel(at(-peak_spin), peak, ROUNDING, "odd");
        assert!(-at(0.99 * peak_spin) < peak && -at(1.01 * peak_spin) < peak);
    }

    /// Falling friction: at fixed creepage the force decreases with the slip velocity w = V·s
    /// and stays below μ(w)·N.
    #[test]
    fn falling_friction_lowers_the_polach_force() {
        let mu0 = PolachParameters::DRY_FRICTION;
        let p = patch(mu0);
        let dry = PolachParameters::dry();
        let c = Creepage::new(0.05, 0.0, 0.0);
        let mut previous = f64::INFINITY;
        for speed in [0.0, 5.0, 10.0, 20.0, 40.0, 80.0] {
            let t = polach_law(dry).forces(&p, c, speed).tangential();
            assert!(t < previous, "V {speed}: {t} !< {previous}");
            assert!(t <= dry.friction(mu0, speed * 0.05) * p.normal_force());
            previous = t;
        }
        // Constant friction (B = 0): the speed does not matter.
        let flat = PolachParameters::new(1.0, 0.4, 0.4, 0.0).unwrap();
        let slow = polach_law(flat).forces(&p, c, 0.0);
        let fast = polach_law(flat).forces(&p, c, 80.0);
        assert_rel(fast.longitudinal, slow.longitudinal, ROUNDING, "B = 0");
    }

    /// A lifted wheel (N ≤ 0) and a frictionless patch get zero forces from every law that
    /// saturates; Kalker linear also gives zero for a lifted wheel.
    #[test]
    fn lifted_wheel_and_zero_friction_give_zero() {
        let p = patch(0.3);
        let laws = [
            CreepLaw::KalkerLinear,
            CreepLaw::ShenHedrickElkins,
            polach_law(PolachParameters::dry()),
            polach_law(PolachParameters::wet()),
        ];
        let c = Creepage::new(0.01, -0.02, 0.5);
        for n in [0.0, -1.0, -1e5] {
            let lifted = p.with_normal_force(n).unwrap();
            for law in laws {
                assert_eq!(
                    law.forces(&lifted, c, 30.0),
                    CreepForce::ZERO,
                    "{}",
                    law.name()
                );
            }
        }
        // Scaled to zero load: coefficients and semi-axes 0 are valid for a lifted wheel.
        let zero = CreepCoefficients {
            f11: 0.0,
            f22: 0.0,
            f23: 0.0,
            f33: 0.0,
            kalker: crate::kalker::kalker_coefficients(1.0, 0.25).unwrap(),
        };
        let scaled = Patch::new(zero, 0.0, 0.3, 0.0, 0.0).unwrap();
        for law in laws {
            assert_eq!(law.forces(&scaled, c, 30.0), CreepForce::ZERO);
        }
        let frictionless = Patch::new(p.coefficients(), p.normal_force(), 0.0, 8e-3, 4e-3).unwrap();
        for law in &laws[1..] {
            assert_eq!(law.forces(&frictionless, c, 30.0), CreepForce::ZERO);
        }
        // Zero creepage: zero forces, no 0/0.
        for law in laws {
            assert_eq!(law.forces(&p, Creepage::default(), 30.0), CreepForce::ZERO);
        }
        // A = 0 at a huge slip velocity: μ underflows to 0, still no NaN.
        let vanishing = PolachParameters::new(1.0, 0.4, 0.0, 0.6).unwrap();
        let t = polach_law(vanishing).forces(&p, Creepage::new(0.5, 0.1, 1.0), 1e5);
        assert_eq!(t, CreepForce::ZERO);
    }

    /// Hertz scaling of a patch equals the patch solved anew at the other load: the semi-axes
    /// from the elliptic integrals, the coefficients from Kalker's table at the same a/b.
    #[test]
    fn at_load_equals_a_patch_solved_at_that_load() {
        let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28).expect("valid steel");
        let pair = combined(&steel, &steel).expect("identical bodies combine");
        let reference = patch(0.3);
        for load in [20.0e3, 41.0e3, 164.0e3] {
            let contact = hertz(load, 0.8464, 2.406, &pair).unwrap();
            let fresh =
                Patch::from_hertz(&contact, creep_coefficients(&contact, &pair).unwrap(), 0.3)
                    .unwrap();
            let scaled = reference.at_load(load).unwrap();
            // The axis ratio is the same to the bisection's resolution, so Kalker's interpolated
            // C_ij agree to about that; the rest is rounding.
            let tolerance = 1e-12;
            for (got, want, what) in [
                (scaled.semi_axis_rolling(), fresh.semi_axis_rolling(), "a"),
                (scaled.semi_axis_lateral(), fresh.semi_axis_lateral(), "b"),
                (scaled.f11(), fresh.f11(), "f11"),
                (scaled.f22(), fresh.f22(), "f22"),
                (scaled.f23(), fresh.f23(), "f23"),
                (scaled.f33(), fresh.f33(), "f33"),
                (
                    scaled.spin_stiffness(),
                    fresh.spin_stiffness(),
                    "spin stiffness",
                ),
            ] {
                assert_rel(got, want, tolerance, what);
            }
        }
        let lifted = reference.at_load(-5.0).unwrap();
        assert!(lifted.f11() == 0.0 && lifted.semi_axis_rolling() == 0.0);
        assert!(matches!(
            lifted.at_load(1e4),
            Err(ContactError::InvalidCreepInput { .. })
        ));
        assert!(reference.at_load(f64::NAN).is_err());
        // A lifted patch that kept its coefficients can be loaded again.
        let kept = reference.with_normal_force(-1.0).unwrap();
        assert_eq!(kept.with_normal_force(82.0e3).unwrap(), reference);
    }

    #[test]
    fn names_round_trip() {
        for (name, law) in CreepLaw::NAMES.iter().zip([
            CreepLaw::KalkerLinear,
            CreepLaw::ShenHedrickElkins,
            polach_law(PolachParameters::dry()),
        ]) {
            assert_eq!(CreepLaw::from_name(name), Some(law));
            assert_eq!(law.name(), *name);
        }
        assert_eq!(CreepLaw::default(), CreepLaw::ShenHedrickElkins);
        assert_eq!(CreepLaw::from_name("Polach"), None);
        assert_eq!(CreepLaw::from_name(""), None);
    }

    #[test]
    fn invalid_parameters_are_typed_errors() {
        for (k_a, k_s, a, b) in [
            (0.0, 0.0, 0.4, 0.6),
            (1.1, 0.4, 0.4, 0.6),
            (f64::NAN, 0.4, 0.4, 0.6),
            (1.0, 0.0, 0.4, 0.6),
            (0.5, 0.6, 0.4, 0.6),
            (1.0, 0.4, -0.1, 0.6),
            (1.0, 0.4, 1.5, 0.6),
            (1.0, 0.4, f64::NAN, 0.6),
            (1.0, 0.4, 0.4, -1.0),
            (1.0, 0.4, 0.4, f64::INFINITY),
        ] {
            assert!(
                matches!(
                    PolachParameters::new(k_a, k_s, a, b),
                    Err(ContactError::InvalidCreepInput { .. })
                ),
                "{k_a} {k_s} {a} {b}"
            );
        }
        assert_eq!(
            PolachParameters::new(0.3, 0.1, 0.4, 0.2).unwrap(),
            PolachParameters::wet()
        );
        let p = patch(0.3);
        let f = p.coefficients();
        assert!(matches!(
            Patch::new(f, 1e4, -0.1, 8e-3, 4e-3),
            Err(ContactError::InvalidFriction(_))
        ));
        assert!(matches!(
            Patch::new(f, 1e4, f64::NAN, 8e-3, 4e-3),
            Err(ContactError::InvalidFriction(_))
        ));
        for (n, a, b) in [
            (f64::NAN, 8e-3, 4e-3),
            (f64::INFINITY, 8e-3, 4e-3),
            (1e4, 0.0, 4e-3),
            (1e4, 8e-3, -4e-3),
            (1e4, 8e-3, f64::NAN),
            (-1.0, -1e-3, 4e-3),
        ] {
            assert!(
                matches!(
                    Patch::new(f, n, 0.3, a, b),
                    Err(ContactError::InvalidCreepInput { .. })
                ),
                "{n} {a} {b}"
            );
        }
        let mut bad = f;
        bad.f11 = 0.0;
        assert!(matches!(
            Patch::new(bad, 1e4, 0.3, 8e-3, 4e-3),
            Err(ContactError::InvalidCreepInput { .. })
        ));
        bad = f;
        bad.f23 = -1.0;
        assert!(matches!(
            Patch::new(bad, 1e4, 0.3, 8e-3, 4e-3),
            Err(ContactError::InvalidCreepInput { .. })
        ));
        // Raising a zero-load patch's force needs positive coefficients.
        let zero = Patch::new(CreepCoefficients { f11: 0.0, ..f }, 0.0, 0.3, 8e-3, 4e-3).unwrap();
        assert!(zero.with_normal_force(1e4).is_err());
    }

    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Property tests run on a fixed seed so that every run checks the same cases.
    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: RngSeed::Fixed(0x0c4e_e951),
            ..ProptestConfig::default()
        }
    }

    /// A creepage of direction (x, y, z) scaled by `scale`, the spin component per √(ab).
    fn creepage(p: &Patch, x: f64, y: f64, z: f64, scale: f64) -> Creepage {
        let root_ab = (p.semi_axis_rolling() * p.semi_axis_lateral()).sqrt();
        Creepage::new(scale * x, scale * y, scale * z / root_ab)
    }

    proptest! {
        #![proptest_config(seeded())]

        /// Shen–Hedrick–Elkins: along any creepage direction |T| is non-decreasing in the
        /// creepage's size and never exceeds μN (T_sat = μN·[1 − (1 − u/3)³] is monotone in u
        /// and u is proportional to the size).
        #[test]
        fn she_is_monotone_and_bounded(
            x in -1.0..1.0_f64, y in -1.0..1.0_f64, z in -1.0..1.0_f64,
            log_scale in -7.0..0.0_f64, step in 1.0..10.0_f64, mu in 0.05..0.6_f64,
        ) {
            let p = patch(mu);
            let limit = mu * p.normal_force();
            let scale = 10_f64.powf(log_scale);
            let small = CreepLaw::ShenHedrickElkins.forces(&p, creepage(&p, x, y, z, scale), 0.0);
            let large = CreepLaw::ShenHedrickElkins.forces(&p, creepage(&p, x, y, z, scale * step), 0.0);
            prop_assert!(small.tangential() <= large.tangential() * (1.0 + ROUNDING));
            prop_assert!(large.tangential() <= limit * (1.0 + ROUNDING));
            prop_assert!(small.longitudinal.is_finite() && small.spin_moment.is_finite());
        }

        /// Polach without spin: |T| ≤ μ(w)·N (k_S ≤ k_A, see the module docs), for any
        /// admissible parameter set and speed.
        #[test]
        fn polach_is_bounded_by_the_current_friction(
            x in -1.0..1.0_f64, y in -1.0..1.0_f64, log_scale in -7.0..0.0_f64,
            k_a in 0.05..=1.0_f64, ratio in 0.01..=1.0_f64, a in 0.0..=1.0_f64,
            b in 0.0..2.0_f64, speed in 0.0..100.0_f64,
        ) {
            let mu0 = 0.4;
            let p = patch(mu0);
            let q = PolachParameters::new(k_a, ratio * k_a, a, b).unwrap();
            let c = creepage(&p, x, y, 0.0, 10_f64.powf(log_scale));
            let t = CreepLaw::Polach(q).forces(&p, c, speed);
            let w = speed * c.longitudinal.hypot(c.lateral);
            prop_assert!(t.tangential() <= q.friction(mu0, w) * p.normal_force() * (1.0 + ROUNDING));
        }

        /// Every law is odd in the creepage: T(−ξx, −ξy, −φ) = −T(ξx, ξy, φ).
        #[test]
        fn every_law_is_odd(
            x in -1.0..1.0_f64, y in -1.0..1.0_f64, z in -1.0..1.0_f64,
            log_scale in -7.0..0.0_f64, speed in 0.0..60.0_f64,
        ) {
            let p = patch(0.36);
            let c = creepage(&p, x, y, z, 10_f64.powf(log_scale));
            let minus = Creepage::new(-c.longitudinal, -c.lateral, -c.spin);
            for law in [
                CreepLaw::KalkerLinear,
                CreepLaw::ShenHedrickElkins,
                CreepLaw::Polach(PolachParameters::dry()),
                CreepLaw::Polach(PolachParameters::wet()),
            ] {
                let plus = law.forces(&p, c, speed);
                let neg = law.forces(&p, minus, speed);
                for (u, v) in [
                    (plus.longitudinal, neg.longitudinal),
                    (plus.lateral, neg.lateral),
                    (plus.spin_moment, neg.spin_moment),
                ] {
                    prop_assert!((u + v).abs() <= ROUNDING * u.abs(), "{}: {u} vs {v}", law.name());
                }
            }
        }
    }
}
