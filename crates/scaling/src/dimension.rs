//! Physical dimensions as exponents of mass, length and time, and the similarity factor they
//! imply.
//!
//! Any mechanical quantity q has a dimension `M^a · L^b · T^c`; its similarity factor is then
//! fixed by the three base factors (DLR paper, eq. 1–10):
//!
//! ```text
//! φ_q = φ_m^a · φ_l^b · φ_t^c
//! ```

use serde::Serialize;

/// Exponents of mass, length and time in a quantity's dimension: `M^mass · L^length · T^time`.
///
/// Angles are dimensionless (rad), so a rotational stiffness N·m/rad has the dimension of a
/// moment, `M¹ L² T⁻²`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct Dimension {
    /// Exponent of mass M [-].
    pub mass: i32,
    /// Exponent of length L [-].
    pub length: i32,
    /// Exponent of time T [-].
    pub time: i32,
}

impl Dimension {
    /// A dimensionless quantity (ratio, angle, friction coefficient).
    pub const DIMENSIONLESS: Self = Self::new(0, 0, 0);

    /// The dimension `M^mass · L^length · T^time`.
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::Dimension;
    /// let stiffness = Dimension::new(1, 0, -2); // N/m = kg·s⁻²
    /// assert_eq!(stiffness, Dimension::new(1, 1, -2).divide(Dimension::new(0, 1, 0)));
    /// ```
    #[must_use]
    pub const fn new(mass: i32, length: i32, time: i32) -> Self {
        Self { mass, length, time }
    }

    /// The dimension of a product `q₁·q₂`: exponents add.
    #[must_use]
    pub const fn multiply(self, other: Self) -> Self {
        Self::new(
            self.mass + other.mass,
            self.length + other.length,
            self.time + other.time,
        )
    }

    /// The dimension of a quotient `q₁/q₂`: exponents subtract.
    #[must_use]
    pub const fn divide(self, other: Self) -> Self {
        Self::new(
            self.mass - other.mass,
            self.length - other.length,
            self.time - other.time,
        )
    }

    /// The similarity factor of this dimension from the base factors.
    ///
    /// # Formula
    /// ```text
    /// φ_q = φ_m^mass · φ_l^length · φ_t^time      (DLR paper, eq. 1–10)
    /// ```
    ///
    /// The arguments are assumed valid (finite, > 0); [`crate::SimilarityFactors`] guarantees it.
    #[must_use]
    pub fn factor(self, mass_factor: f64, length_factor: f64, time_factor: f64) -> f64 {
        mass_factor.powi(self.mass) * length_factor.powi(self.length) * time_factor.powi(self.time)
    }
}

impl std::fmt::Display for Dimension {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "M^{} L^{} T^{}", self.mass, self.length, self.time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact in binary floating point: small integer powers of 2, 5 and 0.5.
    const EXACT: f64 = 1e-15;

    #[test]
    fn product_and_quotient_add_and_subtract_exponents() {
        let force = Dimension::new(1, 1, -2);
        let length = Dimension::new(0, 1, 0);
        assert_eq!(force.divide(length), Dimension::new(1, 0, -2));
        assert_eq!(force.multiply(length), Dimension::new(1, 2, -2));
        assert_eq!(force.divide(force), Dimension::DIMENSIONLESS);
    }

    #[test]
    fn factor_is_the_product_of_powers() {
        let acceleration = Dimension::new(0, 1, -2);
        let phi = acceleration.factor(2.0, 4.0, 2.0);
        assert!((phi - 1.0).abs() < EXACT);
        assert!((Dimension::DIMENSIONLESS.factor(3.0, 7.0, 11.0) - 1.0).abs() < EXACT);
    }
}
