//! Elastic constants of wheel, rail and roller, and the combined constants of a contacting pair.
//!
//! Kalker's theory and CONTACT describe two bodies by one combined shear modulus G and Poisson ratio
//! ν (plus the difference parameter K, zero for quasi-identical bodies); Hertz's normal problem
//! uses the contact modulus E*. Both are built here from two validated [`ElasticMaterial`]s.

use crate::error::{ContactError, Result};

/// A homogeneous, isotropic, linearly elastic material, validated at construction.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `youngs_modulus` | E | Pa | (0, ∞), finite |
/// | `poisson_ratio` | ν | - | [0, 0.5) |
///
/// ν = 0.5 is the incompressible limit and is excluded; negative (auxetic) ratios do not occur in
/// wheel, rail or roller materials and are rejected rather than clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticMaterial {
    youngs_modulus: f64,
    poisson_ratio: f64,
}

impl ElasticMaterial {
    /// Checks and stores Young's modulus and Poisson's ratio.
    ///
    /// `youngs_modulus`: Young's modulus E [Pa], finite and > 0.
    /// `poisson_ratio`: Poisson's ratio ν [-], in [0, 0.5).
    ///
    /// # Errors
    /// [`ContactError::InvalidYoungsModulus`] if E is not finite and positive;
    /// [`ContactError::InvalidPoissonRatio`] if ν is outside [0, 0.5) or NaN.
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::{ContactError, ElasticMaterial};
    ///
    /// let steel = ElasticMaterial::new(210.0e9, 0.3)?;
    /// assert!((steel.shear_modulus() - 80.769_230_769e9).abs() < 1.0);
    /// assert!(matches!(
    ///     ElasticMaterial::new(210.0e9, 0.5),
    ///     Err(ContactError::InvalidPoissonRatio(_))
    /// ));
    /// # Ok::<(), ContactError>(())
    /// ```
    pub fn new(youngs_modulus: f64, poisson_ratio: f64) -> Result<Self> {
        if !(youngs_modulus.is_finite() && youngs_modulus > 0.0) {
            return Err(ContactError::InvalidYoungsModulus(youngs_modulus));
        }
        // Written so that NaN fails the test.
        if !(0.0..0.5).contains(&poisson_ratio) {
            return Err(ContactError::InvalidPoissonRatio(poisson_ratio));
        }
        Ok(Self {
            youngs_modulus,
            poisson_ratio,
        })
    }

    /// Young's modulus E [Pa].
    pub fn youngs_modulus(&self) -> f64 {
        self.youngs_modulus
    }

    /// Poisson's ratio ν [-].
    pub fn poisson_ratio(&self) -> f64 {
        self.poisson_ratio
    }

    /// Shear modulus (modulus of rigidity) G [Pa] of an isotropic material.
    ///
    /// # Formula
    /// Isotropic linear elasticity (Timoshenko & Goodier (1970), *Theory of Elasticity*, 3rd ed.,
    /// §4, Hooke's law):
    /// ```text
    /// G = E / (2·(1 + ν))
    /// ```
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::ElasticMaterial;
    ///
    /// // CONTACT's default wheel/rail steel: G = 82 GPa, ν = 0.28, i.e. E = 2·G·(1 + ν).
    /// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
    /// assert!((steel.shear_modulus() / 82.0e9 - 1.0).abs() < 1e-15);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Combined elastic constants of two bodies in contact (wheel and rail, or wheel and roller).
///
/// Built only by [`combined`] from two validated materials, so every value is finite and the moduli
/// are positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CombinedMaterial {
    shear_modulus: f64,
    poisson_ratio: f64,
    difference_parameter: f64,
    contact_modulus: f64,
}

impl CombinedMaterial {
    /// Combined shear modulus G [Pa], the harmonic mean of G₁ and G₂: 1/G = ½(1/G₁ + 1/G₂).
    pub fn shear_modulus(&self) -> f64 {
        self.shear_modulus
    }

    /// Combined Poisson's ratio ν [-]: ν = ½·G·(ν₁/G₁ + ν₂/G₂), a weighted mean of ν₁ and ν₂.
    pub fn poisson_ratio(&self) -> f64 {
        self.poisson_ratio
    }

    /// Kalker's difference parameter K [-]: K = ¼·G·((1 − 2ν₁)/G₁ − (1 − 2ν₂)/G₂); zero for
    /// quasi-identical bodies, the assumption under Kalker's linear creep coefficients.
    pub fn difference_parameter(&self) -> f64 {
        self.difference_parameter
    }

    /// Hertz contact modulus E* [Pa]: 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂.
    pub fn contact_modulus(&self) -> f64 {
        self.contact_modulus
    }
}

/// Combined elastic constants of two bodies, as Kalker/CONTACT and Hertz theory use them.
///
/// The result is symmetric in `first` and `second`, except that K changes sign.
///
/// # Formula
/// Kalker (1990), *Three-dimensional elastic bodies in rolling contact*, combined constants of two
/// bodies, as implemented in CONTACT (Vollebregt & Kalker; subroutine `combin_mater`,
/// `src/m_hierarch_data.f90` of eve70a/CONTACT); Johnson (1985), *Contact Mechanics*, §4.2 for E*:
/// ```text
/// 1/G  = ½·(1/G₁ + 1/G₂)
/// ν    = ½·G·(ν₁/G₁ + ν₂/G₂)
/// K    = ¼·G·((1 − 2ν₁)/G₁ − (1 − 2ν₂)/G₂)
/// 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂
/// ```
/// with Gᵢ = Eᵢ/(2(1 + νᵢ)). For identical bodies G = G₁, ν = ν₁, K = 0 and E* = E₁/(2(1 − ν₁²)).
///
/// # Errors
/// [`ContactError::NotRepresentable`] if a combined modulus over- or underflows `f64` (moduli below
/// about 1e-300 Pa or hundreds of orders of magnitude apart); never for real materials.
///
/// # Examples
/// ```
/// use raildyn_contact::{ElasticMaterial, combined};
///
/// let steel = ElasticMaterial::new(210.0e9, 0.3)?;
/// let pair = combined(&steel, &steel)?;
/// assert!((pair.shear_modulus() / steel.shear_modulus() - 1.0).abs() < 1e-15);
/// assert!((pair.poisson_ratio() - 0.3).abs() < 1e-15);
/// assert!(pair.difference_parameter().abs() < 1e-15);
/// // Identical bodies: E* = E/(2(1 − ν²)).
/// assert!((pair.contact_modulus() / (210.0e9 / (2.0 * (1.0 - 0.09))) - 1.0).abs() < 1e-15);
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn combined(first: &ElasticMaterial, second: &ElasticMaterial) -> Result<CombinedMaterial> {
    let (g1, g2) = (first.shear_modulus(), second.shear_modulus());
    let (nu1, nu2) = (first.poisson_ratio, second.poisson_ratio);
    let (e1, e2) = (first.youngs_modulus, second.youngs_modulus);

    let shear_modulus = positive_finite("shear modulus G", 2.0 / (1.0 / g1 + 1.0 / g2))?;
    let poisson_ratio = 0.5 * shear_modulus * (nu1 / g1 + nu2 / g2);
    let difference_parameter =
        0.25 * shear_modulus * ((1.0 - 2.0 * nu1) / g1 - (1.0 - 2.0 * nu2) / g2);
    let contact_modulus = positive_finite(
        "contact modulus E*",
        1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2),
    )?;
    Ok(CombinedMaterial {
        shear_modulus,
        poisson_ratio,
        difference_parameter,
        contact_modulus,
    })
}

fn positive_finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ContactError::NotRepresentable { name, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// A handful of roundings in a closed form of four or five operations.
    const CLOSED_FORM: f64 = 1e-14;
    /// Literal reference values below are printed to 16–17 significant digits.
    const PRINTED_DIGITS: f64 = 1e-15;

    fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= tolerance,
            "{what}: got {actual}, expected {expected}, relative error {error:e} > {tolerance:e}"
        );
    }

    #[test]
    fn rejects_invalid_youngs_modulus() {
        for e in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let r = ElasticMaterial::new(e, 0.3);
            assert!(
                matches!(r, Err(ContactError::InvalidYoungsModulus(_))),
                "E = {e}"
            );
        }
    }

    #[test]
    fn rejects_invalid_poisson_ratio() {
        for nu in [-0.01, 0.5, 0.51, f64::NAN, f64::INFINITY] {
            let r = ElasticMaterial::new(210e9, nu);
            assert!(
                matches!(r, Err(ContactError::InvalidPoissonRatio(_))),
                "ν = {nu}"
            );
        }
        assert!(ElasticMaterial::new(210e9, 0.0).is_ok());
        assert!(ElasticMaterial::new(210e9, 0.499_999).is_ok());
    }

    /// CONTACT's default material (`mater_init` in eve70a/CONTACT `src/m_hierarch_data.f90`):
    /// G = 82 000 N/mm² = 82 GPa and ν = 0.28 for both bodies, i.e. E = 2·G·(1 + ν) = 209.92 GPa.
    #[test]
    fn shear_modulus_of_contact_default_steel() {
        let steel = ElasticMaterial::new(209.92e9, 0.28).unwrap();
        assert_rel(steel.shear_modulus(), 82.0e9, CLOSED_FORM, "G");
    }

    /// Steel (E = 210 GPa, ν = 0.3) on aluminium (E = 70 GPa, ν = 0.33); reference values computed
    /// by hand from the formulas of [`combined`] (double precision).
    #[test]
    fn combined_steel_on_aluminium() {
        let steel = ElasticMaterial::new(210e9, 0.3).unwrap();
        let aluminium = ElasticMaterial::new(70e9, 0.33).unwrap();
        let pair = combined(&steel, &aluminium).unwrap();
        assert_rel(
            pair.shear_modulus(),
            39_697_542_533.081_28,
            PRINTED_DIGITS,
            "G",
        );
        assert_rel(
            pair.poisson_ratio(),
            0.322_627_599_243_856_3,
            PRINTED_DIGITS,
            "ν",
        );
        assert_rel(
            pair.difference_parameter(),
            -0.079_073_724_007_561_44,
            1e-14,
            "K",
        );
        assert_rel(
            pair.contact_modulus(),
            58_605_196_327.407_7,
            PRINTED_DIGITS,
            "E*",
        );
    }

    #[test]
    fn combination_outside_f64_is_an_error() {
        // A subnormal modulus is finite and positive, but its reciprocal overflows.
        let soft = ElasticMaterial::new(1e-310, 0.3).unwrap();
        let steel = ElasticMaterial::new(210e9, 0.3).unwrap();
        let r = combined(&soft, &steel);
        assert!(matches!(r, Err(ContactError::NotRepresentable { .. })));
    }

    fn material() -> impl Strategy<Value = ElasticMaterial> {
        (1e6..1e12_f64, 0.0..0.5_f64).prop_map(|(e, nu)| ElasticMaterial::new(e, nu).unwrap())
    }

    /// Property tests run on a fixed seed so that every run checks the same cases.
    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: RngSeed::Fixed(0x5241_494c),
            ..ProptestConfig::default()
        }
    }

    proptest! {
        #![proptest_config(seeded())]

        /// G is the harmonic mean of G₁ and G₂, so it lies between them; ν is a convex combination
        /// of ν₁ and ν₂ (the weights G/(2Gᵢ) sum to one).
        #[test]
        fn combined_constants_lie_between_the_bodies(a in material(), b in material()) {
            let pair = combined(&a, &b).unwrap();
            let (g1, g2) = (a.shear_modulus(), b.shear_modulus());
            let slack = 1.0 + CLOSED_FORM;
            prop_assert!(pair.shear_modulus() <= g1.max(g2) * slack);
            prop_assert!(pair.shear_modulus() >= g1.min(g2) / slack);
            let (nu1, nu2) = (a.poisson_ratio(), b.poisson_ratio());
            prop_assert!(pair.poisson_ratio() <= nu1.max(nu2) + CLOSED_FORM);
            prop_assert!(pair.poisson_ratio() >= nu1.min(nu2) - CLOSED_FORM);
        }

        /// Swapping the bodies leaves G, ν and E* unchanged and flips the sign of K.
        #[test]
        fn combination_is_symmetric(a in material(), b in material()) {
            let ab = combined(&a, &b).unwrap();
            let ba = combined(&b, &a).unwrap();
            prop_assert!((ab.shear_modulus() / ba.shear_modulus() - 1.0).abs() <= CLOSED_FORM);
            prop_assert!((ab.poisson_ratio() - ba.poisson_ratio()).abs() <= CLOSED_FORM);
            prop_assert!((ab.contact_modulus() / ba.contact_modulus() - 1.0).abs() <= CLOSED_FORM);
            prop_assert!((ab.difference_parameter() + ba.difference_parameter()).abs() <= CLOSED_FORM);
        }

        /// Identical bodies: G = G₁, ν = ν₁, K = 0, E* = E/(2(1 − ν²)).
        #[test]
        fn identical_bodies(a in material()) {
            let pair = combined(&a, &a).unwrap();
            let nu = a.poisson_ratio();
            prop_assert!((pair.shear_modulus() / a.shear_modulus() - 1.0).abs() <= CLOSED_FORM);
            prop_assert!((pair.poisson_ratio() - nu).abs() <= CLOSED_FORM);
            prop_assert!(pair.difference_parameter().abs() <= CLOSED_FORM);
            let expected = a.youngs_modulus() / (2.0 * (1.0 - nu * nu));
            prop_assert!((pair.contact_modulus() / expected - 1.0).abs() <= CLOSED_FORM);
        }
    }
}
