//! Nadal's flange-climb limit: the ratio Y/Q at which a flanging wheel starts to climb the rail.
//!
//! Nadal's 2D model takes a single wheel in two-point contact with the flange contact leading, the
//! contact plane inclined at the flange angle δ to the horizontal, and Coulomb friction μ fully
//! saturated against the climb. Equilibrium of the lateral force Y and vertical force Q with the
//! normal and friction forces at the flange gives the limit below. It is the classical first check of
//! flange-climb safety; EN 14363 and UIC 518 use the more conservative fixed limit
//! (Y/Q)lim = 0.8 for on-track tests (see the freight derailment paper, §3.1, and `raildyn-criteria`).

use crate::error::{ContactError, Result};
use std::f64::consts::FRAC_PI_2;

/// Nadal's limit (Y/Q)lim [-] for flange angle δ [rad] and wheel–rail friction coefficient μ [-].
///
/// `flange_angle`: flange (contact-plane) angle δ [rad] measured from the horizontal, in (0, π/2).
/// `friction`: wheel–rail friction coefficient μ [-] at the flange contact, finite and ≥ 0.
///
/// The limit falls as μ rises and rises with δ. It is ≤ 0 when μ ≥ tan δ (the friction angle
/// reaches the flange angle): the formula then gives no positive Y/Q margin at all, and the value is
/// returned as it is rather than replaced.
///
/// # Formula
/// Nadal (1908); freight derailment paper, eq. (2):
/// ```text
/// (Y/Q)lim = (tan δ − μ) / (1 + μ·tan δ)
///          = (sin δ − μ·cos δ) / (cos δ + μ·sin δ)
/// ```
/// The second form (eq. (2) multiplied through by cos δ > 0) is the one evaluated: it has no tangent
/// to overflow near δ = π/2, and its denominator cos δ + μ·sin δ is positive for every δ in (0, π/2)
/// and μ ≥ 0, so the "non-positive denominator" case of eq. (2) cannot arise from valid input.
///
/// # Errors
/// [`ContactError::InvalidFlangeAngle`] if δ is not in (0, π/2); [`ContactError::InvalidFriction`]
/// if μ is negative or not finite.
///
/// # Examples
/// ```
/// use raildyn_contact::nadal_limit;
///
/// // S1002-like flange (70°) with μ = 0.36: the classical value 1.20.
/// let limit = nadal_limit(70_f64.to_radians(), 0.36)?;
/// assert!((limit - 1.200).abs() < 5e-4);
/// // Without friction the limit is tan δ.
/// let frictionless = nadal_limit(70_f64.to_radians(), 0.0)?;
/// assert!((frictionless - 70_f64.to_radians().tan()).abs() < 1e-14);
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn nadal_limit(flange_angle: f64, friction: f64) -> Result<f64> {
    // Written so that NaN fails the test. FRAC_PI_2 rounds below π/2; it is still rejected, so the
    // accepted angles are those strictly inside the f64 image of (0, π/2).
    if !(flange_angle > 0.0 && flange_angle < FRAC_PI_2) {
        return Err(ContactError::InvalidFlangeAngle(flange_angle));
    }
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(ContactError::InvalidFriction(friction));
    }
    let (sin, cos) = flange_angle.sin_cos();
    Ok((sin - friction * cos) / (cos + friction * sin))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Two algebraically equal forms of the same closed form differ by a few roundings.
    const CLOSED_FORM: f64 = 1e-14;
    /// The validation value 1.200 is printed to three decimals: half a unit of the last digit.
    const PRINTED_3_DECIMALS: f64 = 5e-4;
    /// tan x has absolute condition number (1 + tan²x)·|x| with |x| < π/2: a few ε times
    /// (1 + tan²x) bounds the difference between two evaluations of the same tangent.
    const TANGENT_CONDITIONED: f64 = 1e-14;

    /// δ = 70°, μ = 0.36: eq. (2) of the freight derailment paper evaluated literally with tan δ in
    /// the test, against the sin/cos form of the implementation; and the classical 1.200 (issue #3's
    /// validation case for an S1002 flange).
    #[test]
    fn seventy_degrees_friction_036() {
        let delta = 70_f64.to_radians();
        let mu = 0.36;
        let tan = delta.tan();
        let expected = (tan - mu) / (1.0 + mu * tan);
        let limit = nadal_limit(delta, mu).unwrap();
        assert!(
            (limit - expected).abs() <= CLOSED_FORM,
            "{limit} vs {expected}"
        );
        assert!((limit - 1.200).abs() <= PRINTED_3_DECIMALS, "{limit}");
    }

    #[test]
    fn rejects_flange_angle_outside_open_quarter_turn() {
        for delta in [0.0, -0.1, FRAC_PI_2, 2.0, f64::NAN, f64::INFINITY] {
            let r = nadal_limit(delta, 0.3);
            assert!(
                matches!(r, Err(ContactError::InvalidFlangeAngle(_))),
                "δ = {delta}"
            );
        }
    }

    #[test]
    fn rejects_negative_or_non_finite_friction() {
        for mu in [-1e-9, -0.3, f64::NAN, f64::INFINITY] {
            let r = nadal_limit(1.2, mu);
            assert!(
                matches!(r, Err(ContactError::InvalidFriction(_))),
                "μ = {mu}"
            );
        }
    }

    /// Extreme but valid input stays finite: near δ = π/2 with a huge μ the limit tends to
    /// −cot δ ≈ 0, where eq. (2) with tan δ would overflow μ·tan δ.
    #[test]
    fn extreme_valid_input_is_finite() {
        let limit = nadal_limit(FRAC_PI_2 - 1e-9, 1e300).unwrap();
        assert!(
            limit.is_finite() && limit <= 0.0 && limit > -1e-8,
            "{limit}"
        );
    }

    fn angle() -> impl Strategy<Value = f64> {
        0.01..(FRAC_PI_2 - 0.01)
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

        /// (tan δ − tan β)/(1 + tan δ·tan β) = tan(δ − β) with friction angle β = atan μ.
        #[test]
        fn equals_tangent_of_angle_difference(delta in angle(), mu in 0.0..2.0_f64) {
            let limit = nadal_limit(delta, mu).unwrap();
            let identity = (delta - mu.atan()).tan();
            let tolerance = TANGENT_CONDITIONED * (1.0 + identity * identity);
            prop_assert!((limit - identity).abs() <= tolerance, "{limit} vs {identity}");
        }

        /// More friction resists the climb less well: the limit decreases in μ.
        #[test]
        fn decreases_with_friction(delta in angle(), mu in 0.0..2.0_f64, step in 1e-3..1.0_f64) {
            let lower = nadal_limit(delta, mu).unwrap();
            let higher = nadal_limit(delta, mu + step).unwrap();
            prop_assert!(higher < lower, "μ {mu} → {}: {lower} → {higher}", mu + step);
        }

        /// A steeper flange resists climbing better: the limit increases in δ.
        #[test]
        fn increases_with_flange_angle(
            delta in 0.01..(FRAC_PI_2 - 0.51),
            mu in 0.0..2.0_f64,
            step in 1e-3..0.5_f64,
        ) {
            // δ + step stays below π/2 − 0.01 by construction: no case is rejected.
            let lower = nadal_limit(delta, mu).unwrap();
            let higher = nadal_limit(delta + step, mu).unwrap();
            prop_assert!(higher > lower, "δ {delta} → {}: {lower} → {higher}", delta + step);
        }
    }
}
