//! Similarity factors φ_q = q_full / q_model and the strategies that fix them.
//!
//! A strategy fixes three base factors — length φ_l, time φ_t, mass φ_m — plus the factor φ_E of
//! Young's (and so the shear) modulus. Every mechanical quantity then scales through its
//! [`Dimension`]; the contact quantities follow Hertz (eq. 16).

use crate::dimension::Dimension;
use crate::error::{Result, ScalingError};
use crate::quantity::{Quantity, ScalingRule};
use serde::{Deserialize, Serialize};

/// Standard gravity g [m/s²], the same at both scales (it is why φ_a = 1 is required, eq. 13).
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// A base factor that a user chooses; named in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Factor {
    /// Length factor φ_l = l_full / l_model (eq. 1).
    Length,
    /// Density factor φ_ρ = ρ_full / ρ_model (eq. 7).
    Density,
    /// Time factor φ_t = t_full / t_model (eq. 2).
    Time,
    /// Mass factor φ_m = m_full / m_model (eq. 8).
    Mass,
    /// Young's-modulus factor φ_E = E_full / E_model (1 for the same material).
    Modulus,
}

impl std::fmt::Display for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Factor::Length => "length factor φ_l",
            Factor::Density => "density factor φ_ρ",
            Factor::Time => "time factor φ_t",
            Factor::Mass => "mass factor φ_m",
            Factor::Modulus => "modulus factor φ_E",
        })
    }
}

/// A finite, strictly positive factor, or the error naming it.
fn check(factor: Factor, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ScalingError::InvalidFactor { factor, value })
    }
}

/// The strategy by which the base factors were chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// DLR/Jaschinski (paper §0.2.2): φ_l and φ_ρ chosen; φ_v = √φ_l from the lateral wheelset
    /// equation (eq. 13); φ_m = φ_ρ·φ_l³ (eq. 8); same steel at both scales, φ_E = φ_ν = 1.
    DlrJaschinski,
    /// User-defined: φ_l, φ_t and φ_m (and optionally φ_E) chosen freely, for rigs scaled another
    /// way (e.g. Matsudaira's or British Rail's).
    UserDefined,
}

impl Strategy {
    /// The stable identifier used in JSON and tables: `"dlr-jaschinski"` or `"user-defined"`.
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Strategy::DlrJaschinski => "dlr-jaschinski",
            Strategy::UserDefined => "user-defined",
        }
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id())
    }
}

/// Direction of a scaling operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Full size → model: `q_model = q_full / φ_q`.
    ToModel,
    /// Model → full size: `q_full = q_model · φ_q`.
    ToFull,
}

/// A checked set of similarity factors. Every factor is finite and > 0 by construction.
///
/// # Formula
/// ```text
/// φ_v = φ_l/φ_t                       (eq. 5)     φ_a = φ_l/φ_t²                (eq. 6)
/// φ_ρ = φ_m/φ_l³                      (eq. 7, 8)  φ_I = φ_m·φ_l²                (eq. 9)
/// φ_F = φ_m·φ_a                       (eq. 10)    φ_c = φ_F/φ_l,  φ_d = φ_F/φ_v
/// φ_f = 1/φ_t                                     φ_μ = φ_T/φ_N = 1             (after eq. 14)
/// φ_e = (φ_N·φ_l/φ_E)^⅓               (eq. 16, Hertz: a, b ∝ (N·R/E*)^⅓, φ_N = φ_F)
/// DLR/Jaschinski: φ_t = √φ_l (eq. 13), φ_m = φ_ρ·φ_l³, φ_E = 1
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimilarityFactors {
    strategy: Strategy,
    length: f64,
    time: f64,
    mass: f64,
    modulus: f64,
}

impl SimilarityFactors {
    /// The DLR/Jaschinski strategy from the length factor φ_l [-] and the density factor φ_ρ [-].
    ///
    /// # Errors
    /// [`ScalingError::InvalidFactor`] naming the factor when either is ≤ 0, NaN or infinite,
    /// or naming the mass factor φ_m = φ_ρ·φ_l³ when it overflows.
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::SimilarityFactors;
    /// let dlr = SimilarityFactors::dlr(5.0, 0.5)?; // the DLR 1/5 rig, paper §0.2.2
    /// assert!((dlr.mass() - 62.5).abs() < 1e-12);
    /// assert!((dlr.velocity() - 5f64.sqrt()).abs() < 1e-12);
    /// # Ok::<(), raildyn_scaling::ScalingError>(())
    /// ```
    pub fn dlr(length_factor: f64, density_factor: f64) -> Result<Self> {
        let length = check(Factor::Length, length_factor)?;
        let density = check(Factor::Density, density_factor)?;
        Ok(Self {
            strategy: Strategy::DlrJaschinski,
            length,
            // eq. 13: φ_t²/φ_l = 1.
            time: length.sqrt(),
            // eq. 8; a product that overflows (φ_ρ·φ_l³ > f64::MAX) is refused by name here,
            // or every derived factor would be NaN.
            mass: check(Factor::Mass, density * length.powi(3))?,
            modulus: 1.0,
        })
    }

    /// A user-defined strategy from φ_l, φ_t and φ_m [-], with the same material (φ_E = 1).
    ///
    /// # Errors
    /// [`ScalingError::InvalidFactor`] naming the factor when any is ≤ 0, NaN or infinite.
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::{SimilarityFactors, Strategy};
    /// // Time not scaled: velocity scales with length, gravity does not scale consistently.
    /// let f = SimilarityFactors::user_defined(4.0, 1.0, 64.0)?;
    /// assert_eq!(f.strategy(), Strategy::UserDefined);
    /// assert!((f.velocity() - 4.0).abs() < 1e-12);
    /// assert!((f.similarity().froude_factor - 4.0).abs() < 1e-12);
    /// # Ok::<(), raildyn_scaling::ScalingError>(())
    /// ```
    pub fn user_defined(length_factor: f64, time_factor: f64, mass_factor: f64) -> Result<Self> {
        Ok(Self {
            strategy: Strategy::UserDefined,
            length: check(Factor::Length, length_factor)?,
            time: check(Factor::Time, time_factor)?,
            mass: check(Factor::Mass, mass_factor)?,
            modulus: 1.0,
        })
    }

    /// The same factors with Young's-modulus factor φ_E [-] (e.g. aluminium or plastic wheels on
    /// a model rig). The strategy becomes user-defined unless φ_E = 1, since the DLR strategy
    /// requires the same material.
    ///
    /// # Errors
    /// [`ScalingError::InvalidFactor`] naming φ_E when it is ≤ 0, NaN or infinite.
    pub fn with_modulus_factor(self, modulus_factor: f64) -> Result<Self> {
        let modulus = check(Factor::Modulus, modulus_factor)?;
        let strategy = if (modulus - 1.0).abs() > 0.0 {
            Strategy::UserDefined
        } else {
            self.strategy
        };
        Ok(Self {
            strategy,
            modulus,
            ..self
        })
    }

    /// The strategy that chose these factors.
    #[must_use]
    pub const fn strategy(&self) -> Strategy {
        self.strategy
    }

    /// Length factor φ_l [-] (eq. 1).
    #[must_use]
    pub const fn length(&self) -> f64 {
        self.length
    }

    /// Time factor φ_t [-] (eq. 2).
    #[must_use]
    pub const fn time(&self) -> f64 {
        self.time
    }

    /// Mass factor φ_m [-] (eq. 8).
    #[must_use]
    pub const fn mass(&self) -> f64 {
        self.mass
    }

    /// Young's- and shear-modulus factor φ_E = φ_G [-] (φ_ν = 1).
    #[must_use]
    pub const fn modulus(&self) -> f64 {
        self.modulus
    }

    /// Density factor φ_ρ = φ_m/φ_l³ [-] (eq. 7–8).
    #[must_use]
    pub fn density(&self) -> f64 {
        self.dimensional(Dimension::new(1, -3, 0))
    }

    /// The factor φ_m^a · φ_l^b · φ_t^c of a dimension `M^a L^b T^c`.
    ///
    /// For the DLR strategy φ_t = √φ_l is substituted before evaluating, so that factors which
    /// are exact powers of φ_l (φ_a = 1, φ_F = φ_m, φ_c = φ_m/φ_l) come out exact instead of
    /// carrying the rounding of a square root.
    #[must_use]
    pub fn dimensional(&self, dimension: Dimension) -> f64 {
        if self.strategy == Strategy::DlrJaschinski {
            // φ_l^b · φ_l^(c/2) = φ_l^((2b + c)/2): an integer power, times √φ_l when odd.
            let twice = 2 * dimension.length + dimension.time;
            let whole = self.length.powi(twice.div_euclid(2));
            let half = if twice.rem_euclid(2) == 1 {
                self.time
            } else {
                1.0
            };
            self.mass.powi(dimension.mass) * whole * half
        } else {
            dimension.factor(self.mass, self.length, self.time)
        }
    }

    /// Velocity factor φ_v = φ_l/φ_t [-] (eq. 5).
    #[must_use]
    pub fn velocity(&self) -> f64 {
        self.dimensional(Dimension::new(0, 1, -1))
    }

    /// Acceleration factor φ_a = φ_l/φ_t² [-] (eq. 6).
    #[must_use]
    pub fn acceleration(&self) -> f64 {
        self.dimensional(Dimension::new(0, 1, -2))
    }

    /// Force factor φ_F = φ_m·φ_a [-] (eq. 10); also the normal-force factor φ_N (eq. 14).
    #[must_use]
    pub fn force(&self) -> f64 {
        self.dimensional(Dimension::new(1, 1, -2))
    }

    /// Moment-of-inertia factor φ_I = φ_m·φ_l² [-] (eq. 9).
    #[must_use]
    pub fn inertia(&self) -> f64 {
        self.dimensional(Dimension::new(1, 2, 0))
    }

    /// Stiffness factor φ_c = φ_F/φ_l [-] (eq. 13: φ_ρ·φ_l² for the DLR strategy).
    #[must_use]
    pub fn stiffness(&self) -> f64 {
        self.dimensional(Dimension::new(1, 0, -2))
    }

    /// Viscous damping factor φ_d = φ_F/φ_v [-] (§0.2.2 factor table).
    #[must_use]
    pub fn damping(&self) -> f64 {
        self.dimensional(Dimension::new(1, 0, -1))
    }

    /// Rotational stiffness factor φ_F·φ_l [-] (N·m/rad).
    #[must_use]
    pub fn rotational_stiffness(&self) -> f64 {
        self.dimensional(Dimension::new(1, 2, -2))
    }

    /// Rotational damping factor φ_F·φ_l/φ_v [-] (N·m·s/rad).
    #[must_use]
    pub fn rotational_damping(&self) -> f64 {
        self.dimensional(Dimension::new(1, 2, -1))
    }

    /// Frequency factor φ_f = 1/φ_t [-] (§0.2.2 factor table: φ_v/φ_l).
    #[must_use]
    pub fn frequency(&self) -> f64 {
        self.dimensional(Dimension::new(0, 0, -1))
    }

    /// Friction-coefficient factor φ_μ = φ_T/φ_N = 1 [-] (after eq. 14): μ is a material pair
    /// property, the same at both scales.
    #[must_use]
    pub const fn friction(&self) -> f64 {
        1.0
    }

    /// Contact-ellipse factor φ_e = (φ_N·φ_l/φ_E)^⅓ [-] (eq. 16, with φ_E = 1 in the paper).
    #[must_use]
    pub fn contact_ellipse(&self) -> f64 {
        (self.force() * self.length / self.modulus).cbrt()
    }

    /// Factor φ_G·φ_e² [-] that Kalker's linear creep coefficients f₁₁, f₂₂ = G·a·b·C actually
    /// follow on the model.
    #[must_use]
    pub fn creep_coefficient(&self) -> f64 {
        self.factor(Quantity::CreepCoefficient)
    }

    /// The similarity factor φ_q of any quantity.
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::{Quantity, SimilarityFactors};
    /// let dlr = SimilarityFactors::dlr(5.0, 0.5)?;
    /// assert!((dlr.factor(Quantity::Inertia) - 1562.5).abs() < 1e-9);
    /// assert!((dlr.factor(Quantity::ContactEllipse) - 6.786).abs() < 5e-4);
    /// # Ok::<(), raildyn_scaling::ScalingError>(())
    /// ```
    #[must_use]
    pub fn factor(&self, quantity: Quantity) -> f64 {
        match quantity.rule() {
            ScalingRule::Dimensional(d) => self.dimensional(d),
            ScalingRule::Contact {
                modulus_exponent,
                ellipse_exponent,
            } => {
                self.modulus.powi(modulus_exponent) * self.contact_ellipse().powi(ellipse_exponent)
            }
        }
    }

    /// Scale one value of `quantity` in `direction`.
    ///
    /// # Formula
    /// ```text
    /// q_model = q_full / φ_q      q_full = q_model · φ_q
    /// ```
    #[must_use]
    pub fn scale(&self, quantity: Quantity, value: f64, direction: Direction) -> f64 {
        let phi = self.factor(quantity);
        match direction {
            Direction::ToModel => value / phi,
            Direction::ToFull => value * phi,
        }
    }

    /// Scaling by `self`, then by `then` (a model of a model): the base factors multiply.
    ///
    /// For two DLR strategies this equals the DLR strategy of the products φ_l1·φ_l2 and
    /// φ_ρ1·φ_ρ2, since √ and the products commute.
    #[must_use]
    pub fn then(&self, then: &Self) -> Self {
        let strategy = if self.strategy == then.strategy {
            self.strategy
        } else {
            Strategy::UserDefined
        };
        let length = self.length * then.length;
        Self {
            strategy,
            length,
            time: if strategy == Strategy::DlrJaschinski {
                length.sqrt()
            } else {
                self.time * then.time
            },
            mass: self.mass * then.mass,
            modulus: self.modulus * then.modulus,
        }
    }

    /// The factors of the reverse similarity (model taken as the full size).
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            strategy: self.strategy,
            length: 1.0 / self.length,
            time: 1.0 / self.time,
            mass: 1.0 / self.mass,
            modulus: 1.0 / self.modulus,
        }
    }

    /// The factor table printed by `raildyn scale` (the DLR paper's §0.2.2 list).
    #[must_use]
    pub fn table(&self) -> FactorTable {
        FactorTable {
            length: self.length,
            time: self.time,
            velocity: self.velocity(),
            acceleration: self.acceleration(),
            mass: self.mass,
            force: self.force(),
            inertia: self.inertia(),
            stiffness: self.stiffness(),
            damping: self.damping(),
            rotational_stiffness: self.rotational_stiffness(),
            rotational_damping: self.rotational_damping(),
            frequency: self.frequency(),
            friction: self.friction(),
            contact_ellipse: self.contact_ellipse(),
        }
    }

    /// How far these factors are from full dynamic similarity.
    ///
    /// # Formula
    /// ```text
    /// contact-ellipse ratio   φ_e/φ_l             (1 ⇔ geometric similarity of the ellipse, eq. 16–17)
    /// creep ratio             φ_G·φ_e² / φ_T      with φ_T = φ_m·φ_l/φ_t² required (eq. 13)
    /// Froude factor           φ_v²/φ_l = φ_a      (1 ⇔ gravity scales, v²/(g·l) invariant, eq. 13)
    /// perfect density         φ_ρ* = 1/φ_l        (eq. 17, for φ_a = 1 and φ_E = 1)
    /// ```
    #[must_use]
    pub fn similarity(&self) -> SimilarityDefect {
        let contact_ellipse_ratio = self.contact_ellipse() / self.length;
        let required_creep = self.force();
        let creep_coefficient_ratio = self.creep_coefficient() / required_creep;
        // φ_v²/φ_l has the dimension of an acceleration: L T⁻².
        let froude_factor = self.dimensional(Dimension::new(0, 1, -2));
        SimilarityDefect {
            contact_ellipse_ratio,
            creep_coefficient_ratio,
            froude_factor,
            perfect_density_factor: self.modulus / self.length,
            exact: [
                contact_ellipse_ratio,
                creep_coefficient_ratio,
                froude_factor,
            ]
            .iter()
            .all(|r| (r - 1.0).abs() <= SIMILARITY_EXACT),
        }
    }
}

/// Relative tolerance under which a similarity ratio counts as exactly 1: a few ulps of the
/// cube root and products that make it.
const SIMILARITY_EXACT: f64 = 1e-12;

/// The factor table: φ_q = q_full / q_model for each quantity [-]. Field names are the JSON keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FactorTable {
    /// Length factor φ_l [-].
    pub length: f64,
    /// Time factor φ_t [-].
    pub time: f64,
    /// Velocity factor φ_v [-].
    pub velocity: f64,
    /// Acceleration factor φ_a [-].
    pub acceleration: f64,
    /// Mass factor φ_m [-].
    pub mass: f64,
    /// Force factor φ_F = φ_N [-].
    pub force: f64,
    /// Moment-of-inertia factor φ_I [-].
    pub inertia: f64,
    /// Stiffness factor φ_c [-] (N/m).
    pub stiffness: f64,
    /// Viscous damping factor φ_d [-] (N·s/m).
    pub damping: f64,
    /// Rotational stiffness factor [-] (N·m/rad).
    pub rotational_stiffness: f64,
    /// Rotational damping factor [-] (N·m·s/rad).
    pub rotational_damping: f64,
    /// Frequency factor φ_f [-].
    pub frequency: f64,
    /// Friction-coefficient factor φ_μ [-].
    pub friction: f64,
    /// Contact-ellipse factor φ_e [-].
    pub contact_ellipse: f64,
}

impl FactorTable {
    /// The rows as `(key, factor)` in the order of the DLR paper's list.
    #[must_use]
    pub fn rows(&self) -> [(&'static str, f64); 14] {
        [
            ("length", self.length),
            ("time", self.time),
            ("velocity", self.velocity),
            ("acceleration", self.acceleration),
            ("mass", self.mass),
            ("force", self.force),
            ("inertia", self.inertia),
            ("stiffness", self.stiffness),
            ("damping", self.damping),
            ("rotational_stiffness", self.rotational_stiffness),
            ("rotational_damping", self.rotational_damping),
            ("frequency", self.frequency),
            ("friction", self.friction),
            ("contact_ellipse", self.contact_ellipse),
        ]
    }
}

/// The similarity defect of a compromise: each ratio is 1 under full dynamic similarity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimilarityDefect {
    /// φ_e/φ_l [-]: contact ellipse against geometric scale (DLR 1/5 compromise: 1.357).
    pub contact_ellipse_ratio: f64,
    /// φ_G·φ_e²/φ_T [-]: the creep coefficients the model really has, over those similarity asks
    /// for (DLR 1/5 compromise: 0.737, the model's creep forces are 26 % too stiff).
    pub creep_coefficient_ratio: f64,
    /// φ_v²/φ_l [-]: how the Froude number v²/(g·l) changes; 1 for the DLR strategy.
    pub froude_factor: f64,
    /// φ_ρ = φ_E/φ_l [-]: the density factor that would make the ellipse similar (eq. 17).
    pub perfect_density_factor: f64,
    /// True when all three ratios are 1 within a relative 1e-12.
    pub exact: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Products, quotients and one cube root of exact inputs: a few ulps.
    const ROUNDING: f64 = 1e-13;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= ROUNDING * b.abs().max(1.0)
    }

    #[test]
    fn dlr_compromise_matches_closed_forms() {
        let f = SimilarityFactors::dlr(5.0, 0.5).unwrap();
        let s5 = 5f64.sqrt();
        assert!(close(f.time(), s5));
        assert!(close(f.velocity(), s5));
        assert!(close(f.acceleration(), 1.0));
        assert!(close(f.mass(), 62.5));
        assert!(close(f.force(), 62.5));
        assert!(close(f.inertia(), 1562.5));
        assert!(close(f.stiffness(), 12.5));
        assert!(close(f.damping(), 0.5 * 5f64.powf(2.5)));
        assert!(close(f.frequency(), 1.0 / s5));
        assert!(close(f.contact_ellipse(), 312.5f64.cbrt()));
        assert!(close(f.density(), 0.5));
    }

    #[test]
    fn a_mass_factor_that_overflows_is_refused_by_name() {
        // φ_ρ·φ_l³ = 1e200·1e600 overflows; φ_ρ = φ_m/φ_l³ would then be ∞/∞ = NaN.
        assert!(matches!(
            SimilarityFactors::dlr(1e200, 1e200),
            Err(ScalingError::InvalidFactor { factor: Factor::Mass, value }) if value.is_infinite()
        ));
    }

    #[test]
    fn dlr_powers_of_the_length_factor_are_exact() {
        // φ_t = √φ_l is substituted symbolically: no square-root rounding in these factors.
        let f = SimilarityFactors::dlr(5.0, 0.5).unwrap();
        let exact = |x: f64, y: f64| x.to_bits() == y.to_bits();
        assert!(exact(f.acceleration(), 1.0));
        assert!(exact(f.force(), 62.5));
        assert!(exact(f.stiffness(), 12.5));
        assert!(exact(f.rotational_stiffness(), 312.5));
        assert!(exact(f.inertia(), 1562.5));
        assert!(exact(f.similarity().froude_factor, 1.0));
    }

    #[test]
    fn perfect_density_makes_the_ellipse_similar() {
        let f = SimilarityFactors::dlr(5.0, 0.2).unwrap();
        assert!(close(f.contact_ellipse(), 5.0));
        let d = f.similarity();
        assert!(d.exact);
        assert!(close(d.creep_coefficient_ratio, 1.0));
    }

    #[test]
    fn compromise_defect_is_reported() {
        let d = SimilarityFactors::dlr(5.0, 0.5).unwrap().similarity();
        assert!(!d.exact);
        assert!(close(d.contact_ellipse_ratio, 312.5f64.cbrt() / 5.0));
        assert!(close(
            d.creep_coefficient_ratio,
            312.5f64.cbrt().powi(2) / 62.5
        ));
        assert!(close(d.froude_factor, 1.0));
        assert!(close(d.perfect_density_factor, 0.2));
    }

    #[test]
    fn bad_factors_are_named() {
        for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                SimilarityFactors::dlr(bad, 0.5),
                Err(ScalingError::InvalidFactor {
                    factor: Factor::Length,
                    ..
                })
            ));
            assert!(matches!(
                SimilarityFactors::dlr(5.0, bad),
                Err(ScalingError::InvalidFactor {
                    factor: Factor::Density,
                    ..
                })
            ));
            assert!(matches!(
                SimilarityFactors::user_defined(5.0, bad, 1.0),
                Err(ScalingError::InvalidFactor {
                    factor: Factor::Time,
                    ..
                })
            ));
            assert!(matches!(
                SimilarityFactors::user_defined(5.0, 1.0, bad),
                Err(ScalingError::InvalidFactor {
                    factor: Factor::Mass,
                    ..
                })
            ));
        }
        let err = SimilarityFactors::dlr(-5.0, 0.5).unwrap_err();
        assert_eq!(
            err.to_string(),
            "length factor φ_l must be a finite number > 0, got -5"
        );
    }

    #[test]
    fn modulus_factor_shrinks_the_ellipse_and_changes_strategy() {
        let same = SimilarityFactors::dlr(5.0, 0.5).unwrap();
        let soft = same.with_modulus_factor(3.0).unwrap();
        assert_eq!(soft.strategy(), Strategy::UserDefined);
        assert!(close(
            soft.contact_ellipse(),
            same.contact_ellipse() / 3f64.cbrt()
        ));
        assert_eq!(
            same.with_modulus_factor(1.0).unwrap().strategy(),
            Strategy::DlrJaschinski
        );
        assert!(matches!(
            same.with_modulus_factor(-1.0),
            Err(ScalingError::InvalidFactor {
                factor: Factor::Modulus,
                ..
            })
        ));
    }

    #[test]
    fn table_rows_agree_with_factor_lookup() {
        let f = SimilarityFactors::user_defined(3.0, 1.7, 20.0).unwrap();
        let t = f.table();
        let by_key = |k: &str| Quantity::from_key(k, "t").map(|q| f.factor(q)).unwrap();
        for (key, value) in t.rows() {
            assert!(
                close(value, by_key(key)),
                "{key}: {value} vs {}",
                by_key(key)
            );
        }
    }
}
