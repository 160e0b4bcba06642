//! Klingel's kinematic oscillation of a free wheelset with conical wheels.
//!
//! A wheelset rolling without slip on rails, displaced laterally by y, rolls on radii r0 ± λ·y and
//! steers itself back: with the contact points 2l apart, pure rolling gives the yaw rate
//! dψ/dx = −λ·y/(r0·l) and the lateral rate dy/dx = ψ, hence the undamped oscillation in distance
//! ```text
//! d²y/dx² + (λ/(r0·l))·y = 0
//! ```
//! whose wavelength and frequency are below. The motion has no inertia and no creep forces: it is the
//! limit of Wickens' linear model as the creep coefficients grow without bound, and the closed form
//! a free wheelset in the full model must reproduce (issue #4).

use crate::error::{Result, VehicleError};
use std::f64::consts::TAU;

/// A rigid wheelset with conical wheels (constant equivalent conicity), validated at construction.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `rolling_radius` | r0 | m | (0, ∞), centred wheelset |
/// | `contact_semi_spacing` | l | m | (0, ∞), half the lateral distance between the contact points |
/// | `conicity` | λ | - | (0, ∞), equivalent conicity |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConicalWheelset {
    rolling_radius: f64,
    contact_semi_spacing: f64,
    conicity: f64,
    wavelength: f64,
    wavenumber: f64,
}

impl ConicalWheelset {
    /// Checks the wheelset's geometry and precomputes its kinematic wavelength.
    ///
    /// `rolling_radius`: rolling radius r0 [m] of the centred wheelset, finite and > 0.
    /// `contact_semi_spacing`: contact semi-spacing l [m], half the lateral distance between the two
    /// wheel–rail contact points, finite and > 0.
    /// `conicity`: equivalent conicity λ [-], finite and > 0 (a cylindrical wheel, λ = 0, does not
    /// oscillate).
    ///
    /// # Errors
    /// [`VehicleError::NonPositive`] naming the first parameter that is zero, negative or not
    /// finite; also for a wavelength or wavenumber that underflows or overflows `f64` (inputs far
    /// outside any real wheelset).
    ///
    /// # Examples
    /// ```
    /// use raildyn_vehicle::{ConicalWheelset, VehicleError};
    ///
    /// // Iwnicki & Wickens, Appendix 2: the 1/5-scale roller-rig wheelset.
    /// let wheelset = ConicalWheelset::new(0.1, 0.143, 0.01)?;
    /// assert!((wheelset.wavelength() - 7.5136).abs() < 1e-4);
    /// assert!(matches!(
    ///     ConicalWheelset::new(0.1, 0.143, 0.0),
    ///     Err(VehicleError::NonPositive { .. })
    /// ));
    /// # Ok::<(), VehicleError>(())
    /// ```
    pub fn new(rolling_radius: f64, contact_semi_spacing: f64, conicity: f64) -> Result<Self> {
        positive("rolling radius r0 [m]", rolling_radius)?;
        positive("contact semi-spacing l [m]", contact_semi_spacing)?;
        positive("equivalent conicity λ [-]", conicity)?;
        // Each square root separately, so that no product or quotient overflows before it.
        let root = rolling_radius.sqrt() * contact_semi_spacing.sqrt() / conicity.sqrt();
        let wavelength = positive("kinematic wavelength L [m]", TAU * root)?;
        let wavenumber = positive("kinematic wavenumber κ [rad/m]", 1.0 / root)?;
        Ok(Self {
            rolling_radius,
            contact_semi_spacing,
            conicity,
            wavelength,
            wavenumber,
        })
    }

    /// Rolling radius r0 [m].
    pub fn rolling_radius(&self) -> f64 {
        self.rolling_radius
    }

    /// Contact semi-spacing l [m].
    pub fn contact_semi_spacing(&self) -> f64 {
        self.contact_semi_spacing
    }

    /// Equivalent conicity λ [-].
    pub fn conicity(&self) -> f64 {
        self.conicity
    }

    /// Kinematic wavelength L [m]: the distance travelled per cycle of the kinematic oscillation.
    ///
    /// # Formula
    /// Klingel (1883); Wickens (2003), *Fundamentals of Rail Vehicle Dynamics*, the kinematic
    /// oscillation of a wheelset; in the notation of Iwnicki & Wickens (r0, l, λ):
    /// ```text
    /// L = 2π·√(r0·l / λ)
    /// ```
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }

    /// Kinematic wavenumber κ [rad/m], the angular frequency per unit speed ω/V.
    ///
    /// # Formula
    /// Klingel (1883), from d²y/dx² + κ²·y = 0:
    /// ```text
    /// κ = √(λ / (r0·l)) = 2π / L
    /// ```
    pub fn wavenumber(&self) -> f64 {
        self.wavenumber
    }

    /// Kinematic frequency f [Hz] at forward speed V [m/s].
    ///
    /// `speed`: forward speed V [m/s], finite and ≥ 0.
    ///
    /// # Formula
    /// Klingel (1883):
    /// ```text
    /// f = V / L = (V / 2π)·√(λ / (r0·l))
    /// ```
    ///
    /// # Errors
    /// [`VehicleError::InvalidSpeed`] if V is negative or not finite; [`VehicleError::NonFinite`] if
    /// the frequency overflows `f64`.
    ///
    /// # Examples
    /// ```
    /// use raildyn_vehicle::ConicalWheelset;
    ///
    /// let wheelset = ConicalWheelset::new(0.1, 0.143, 0.01)?;
    /// let f = wheelset.frequency(8.3)?;
    /// assert!((f - 1.1047).abs() < 1e-4);
    /// # Ok::<(), raildyn_vehicle::VehicleError>(())
    /// ```
    pub fn frequency(&self, speed: f64) -> Result<f64> {
        check_speed(speed)?;
        finite("kinematic frequency f [Hz]", speed / self.wavelength)
    }

    /// Kinematic angular frequency ω [rad/s] at forward speed V [m/s].
    ///
    /// `speed`: forward speed V [m/s], finite and ≥ 0.
    ///
    /// # Formula
    /// Klingel (1883); the free-wheelset closed form of issue #4:
    /// ```text
    /// ω = V·√(λ / (r0·l)) = 2π·f
    /// ```
    ///
    /// # Errors
    /// [`VehicleError::InvalidSpeed`] if V is negative or not finite; [`VehicleError::NonFinite`] if
    /// the angular frequency overflows `f64`.
    ///
    /// # Examples
    /// ```
    /// use raildyn_vehicle::ConicalWheelset;
    ///
    /// let wheelset = ConicalWheelset::new(0.1, 0.143, 0.01)?;
    /// let omega = wheelset.angular_frequency(8.3)?;
    /// assert!((omega - 6.9408).abs() < 1e-4);
    /// # Ok::<(), raildyn_vehicle::VehicleError>(())
    /// ```
    pub fn angular_frequency(&self, speed: f64) -> Result<f64> {
        check_speed(speed)?;
        finite(
            "kinematic angular frequency ω [rad/s]",
            speed * self.wavenumber,
        )
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::NonPositive { name, value })
    }
}

fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(VehicleError::NonFinite { name, value })
    }
}

fn check_speed(speed: f64) -> Result<()> {
    if speed.is_finite() && speed >= 0.0 {
        Ok(())
    } else {
        Err(VehicleError::InvalidSpeed(speed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// A few roundings (three square roots, a product, a quotient) in the closed form.
    const CLOSED_FORM: f64 = 1e-14;
    /// Reference values written out with 16 significant digits.
    const PRINTED_DIGITS: f64 = 1e-15;

    fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= tolerance,
            "{what}: got {actual}, expected {expected}, relative error {error:e} > {tolerance:e}"
        );
    }

    /// Iwnicki & Wickens, Appendix 2: r0 = 0.1 m, l = 0.143 m, λ = 0.01. By hand:
    /// r0·l/λ = 1.43 m², L = 2π·√1.43 = 7.513 596 820 047 715 m; at V = 8.3 m/s
    /// f = 8.3/L = 1.104 664 010 963 965 Hz and ω = 8.3/√1.43 = 6.940 808 683 058 854 rad/s.
    #[test]
    fn roller_rig_wheelset_of_appendix_2() {
        let wheelset = ConicalWheelset::new(0.1, 0.143, 0.01).unwrap();
        assert_rel(
            wheelset.wavelength(),
            7.513_596_820_047_715,
            PRINTED_DIGITS,
            "L",
        );
        assert_rel(
            wheelset.frequency(8.3).unwrap(),
            1.104_664_010_963_965,
            PRINTED_DIGITS,
            "f",
        );
        assert_rel(
            wheelset.angular_frequency(8.3).unwrap(),
            6.940_808_683_058_854,
            PRINTED_DIGITS,
            "ω",
        );
    }

    /// Iwnicki & Wickens §4.1 print the hunting mode at the critical speed 8.3 m/s as "7" rad/s and
    /// "1.1" Hz. The free wheelset's kinematic values at that speed agree to the printed precision
    /// (half a unit of the last printed digit): evidence for the comparison issue #4 asks for, not a
    /// claim about how the paper's figure arose.
    #[test]
    fn paper_hunting_frequency_is_near_the_free_wheelset_kinematic_frequency() {
        const PRINTED_UNITS: f64 = 0.5; // "7" rad/s
        const PRINTED_TENTHS: f64 = 0.05; // "1.1" Hz
        let wheelset = ConicalWheelset::new(0.1, 0.143, 0.01).unwrap();
        assert!((wheelset.angular_frequency(8.3).unwrap() - 7.0).abs() <= PRINTED_UNITS);
        assert!((wheelset.frequency(8.3).unwrap() - 1.1).abs() <= PRINTED_TENTHS);
    }

    #[test]
    fn rejects_non_positive_geometry() {
        let bad = [0.0, -0.1, f64::NAN, f64::INFINITY];
        for value in bad {
            for r in [
                ConicalWheelset::new(value, 0.75, 0.2),
                ConicalWheelset::new(0.46, value, 0.2),
                ConicalWheelset::new(0.46, 0.75, value),
            ] {
                assert!(
                    matches!(r, Err(VehicleError::NonPositive { .. })),
                    "{value}"
                );
            }
        }
    }

    #[test]
    fn rejects_negative_or_non_finite_speed() {
        let wheelset = ConicalWheelset::new(0.46, 0.75, 0.2).unwrap();
        for v in [-1e-12, -10.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                wheelset.frequency(v),
                Err(VehicleError::InvalidSpeed(_))
            ));
            assert!(matches!(
                wheelset.angular_frequency(v),
                Err(VehicleError::InvalidSpeed(_))
            ));
        }
        assert!(wheelset.frequency(0.0).is_ok_and(|f| f == 0.0));
    }

    /// Valid but absurd inputs whose √(r0·l/λ) leaves `f64` are errors, not an infinite or zero
    /// wavelength: √(r0·l/λ) = 1e450 overflows, 1e-450 underflows.
    #[test]
    fn wavelength_outside_f64_is_an_error() {
        for (r0, l, lambda) in [(1e300, 1e300, 1e-300), (1e-300, 1e-300, 1e300)] {
            let r = ConicalWheelset::new(r0, l, lambda);
            assert!(
                matches!(r, Err(VehicleError::NonPositive { name, .. }) if name.contains("wavelength")),
                "{r:?}"
            );
        }
    }

    fn wheelset() -> impl Strategy<Value = ConicalWheelset> {
        (0.01..1.0_f64, 0.1..1.0_f64, 1e-3..1.0_f64)
            .prop_map(|(r0, l, lambda)| ConicalWheelset::new(r0, l, lambda).unwrap())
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

        /// The displacement y = sin(κx) satisfies Klingel's equation y'' + (λ/(r0·l))·y = 0 exactly
        /// when κ² = λ/(r0·l); and κ·L = 2π.
        #[test]
        fn wavenumber_solves_klingels_equation(w in wheelset()) {
            let kappa = w.wavenumber();
            let stiffness = w.conicity() / (w.rolling_radius() * w.contact_semi_spacing());
            prop_assert!((kappa * kappa / stiffness - 1.0).abs() <= CLOSED_FORM);
            prop_assert!((kappa * w.wavelength() / TAU - 1.0).abs() <= CLOSED_FORM);
        }

        /// L ∝ √r0: scaling the rolling radius by k scales the wavelength by √k.
        #[test]
        fn wavelength_scales_with_root_of_radius(w in wheelset(), k in 0.1..10.0_f64) {
            let scaled = ConicalWheelset::new(
                k * w.rolling_radius(), w.contact_semi_spacing(), w.conicity()
            ).unwrap();
            prop_assert!((scaled.wavelength() / (k.sqrt() * w.wavelength()) - 1.0).abs() <= CLOSED_FORM);
        }

        /// L ∝ 1/√λ: a steeper cone gives a shorter wave.
        #[test]
        fn wavelength_scales_with_inverse_root_of_conicity(w in wheelset(), k in 0.1..10.0_f64) {
            let scaled = ConicalWheelset::new(
                w.rolling_radius(), w.contact_semi_spacing(), k * w.conicity()
            ).unwrap();
            prop_assert!((scaled.wavelength() * k.sqrt() / w.wavelength() - 1.0).abs() <= CLOSED_FORM);
        }

        /// f ∝ V at a fixed wavelength, and ω = 2π·f.
        #[test]
        fn frequency_is_proportional_to_speed(w in wheelset(), v in 0.1..100.0_f64, k in 0.1..10.0_f64) {
            let f = w.frequency(v).unwrap();
            let f_scaled = w.frequency(k * v).unwrap();
            prop_assert!((f_scaled / (k * f) - 1.0).abs() <= CLOSED_FORM);
            let omega = w.angular_frequency(v).unwrap();
            prop_assert!((omega / (TAU * f) - 1.0).abs() <= CLOSED_FORM);
        }
    }
}
