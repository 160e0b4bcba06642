//! EN 14363 running-safety limits on the wheel–rail force quantities, each with its source.
//!
//! Two limits are fixed by the standard and implemented here: the single-wheel flange-climb limit
//! (Y/Q)lim = 0.8 in curves of radius R ≥ 250 m, and Prud'homme's track-shifting limit on the
//! wheelset's lateral force ΣY. ΔQ/Q0 has no running limit in EN 14363 (freight derailment paper,
//! §3.2), and Nadal's limit is a user-supplied alternative for Y/Q computed by `raildyn-contact`
//! (composed by the command line, so that this crate stays a leaf).

use crate::error::{CriteriaError, Result};

/// Source of [`y_over_q_limit`].
pub const Y_OVER_Q_SOURCE: &str =
    "EN 14363: flange-climb limit (Y/Q)lim = 0.8 for curve radius R ≥ 250 m";

/// Source of [`sum_y_limit`].
pub const SUM_Y_SOURCE: &str =
    "EN 14363 (Prud'homme): track-shifting limit (ΣY)lim = α·(10 kN + P0/3)";

/// Smallest curve radius R [m] for which EN 14363 sets (Y/Q)lim = 0.8.
pub const MIN_CURVE_RADIUS: f64 = 250.0;

/// A limit value together with the rule it comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    value: f64,
    source: &'static str,
}

impl Limit {
    /// Limit value x_lim in the quantity's SI unit: [-] for Y/Q, [N] for ΣY.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// Standard or paper the value comes from, for reports.
    pub fn source(&self) -> &'static str {
        self.source
    }

    /// A value with its source, unchecked: callers check finiteness ([`Limit::user`]).
    pub(crate) fn with_source(value: f64, source: &'static str) -> Self {
        Self { value, source }
    }
}

/// The kind of vehicle, which sets the factor α of the ΣY limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VehicleKind {
    /// Passenger coach or multiple unit: α = 1.
    Passenger,
    /// Locomotive or power head: α = 1.
    Locomotive,
    /// Freight wagon: α = 0.85.
    Wagon,
}

impl VehicleKind {
    /// Factor α [-] of the ΣY limit for this kind of vehicle (EN 14363): 1 for passenger vehicles
    /// and locomotives, 0.85 for freight wagons.
    pub fn track_shifting_factor(self) -> f64 {
        match self {
            Self::Passenger | Self::Locomotive => 1.0,
            Self::Wagon => 0.85,
        }
    }
}

/// Flange-climb limit (Y/Q)lim [-] on a single wheel in a curve of radius R [m].
///
/// `curve_radius`: curve radius R [m], finite and ≥ 250 m.
///
/// # Formula
/// EN 14363 running-safety limit for R ≥ 250 m, as applied in the freight derailment paper (§3.1,
/// §5: "the limit of 0.8 defined in standard EN 14363"):
/// ```text
/// (Y/Q)lim = 0.8        R ≥ 250 m
/// ```
/// The standard gives a different limit in tighter curves; it is not implemented, so such radii are
/// an error rather than silently assessed against 0.8.
///
/// # Errors
/// [`CriteriaError::CurveRadiusOutOfRange`] if R < 250 m or R is NaN. Straight track is
/// `f64::INFINITY` (R = ∞ ≥ 250 m).
///
/// # Examples
/// ```
/// use raildyn_criteria::{CriteriaError, y_over_q_limit};
///
/// // The derailment curve of the freight study: R = 601 m.
/// let limit = y_over_q_limit(601.0)?;
/// assert!((limit.value() - 0.8).abs() < 1e-15);
/// assert!(limit.source().contains("EN 14363"));
/// assert!(matches!(
///     y_over_q_limit(200.0),
///     Err(CriteriaError::CurveRadiusOutOfRange(_))
/// ));
/// # Ok::<(), CriteriaError>(())
/// ```
pub fn y_over_q_limit(curve_radius: f64) -> Result<Limit> {
    // +∞ (straight track) is accepted; NaN is not.
    if curve_radius.is_nan() || curve_radius < MIN_CURVE_RADIUS {
        return Err(CriteriaError::CurveRadiusOutOfRange(curve_radius));
    }
    Ok(Limit {
        value: 0.8,
        source: Y_OVER_Q_SOURCE,
    })
}

/// Track-shifting limit (ΣY)lim [N] on the sum of a wheelset's lateral wheel forces.
///
/// `static_wheelset_load`: static vertical wheelset load P0 [N] (2·Q0, twice the static wheel
/// load), finite and > 0.
/// `kind`: kind of vehicle, which sets α.
///
/// # Formula
/// Prud'homme (1970); EN 14363, with P0 in kN:
/// ```text
/// (ΣY)lim = α·(10 + P0/3)        [kN]
/// ```
/// In SI, P0 [N] = 1000·P0 [kN], so (ΣY)lim [N] = 1000·α·(10 + P0[N]/3000):
/// ```text
/// (ΣY)lim = α·(10 000 + P0/3)    [N]
/// ```
/// with α = 1 for passenger vehicles and locomotives, 0.85 for wagons.
///
/// # Errors
/// [`CriteriaError::NonPositive`] if P0 is not finite and positive.
///
/// # Examples
/// ```
/// use raildyn_criteria::{VehicleKind, sum_y_limit};
///
/// // A 22.5 t axle of a wagon: P0 = 225 kN → 0.85·(10 + 75) kN = 72.25 kN.
/// let limit = sum_y_limit(225.0e3, VehicleKind::Wagon)?;
/// assert!((limit.value() - 72.25e3).abs() < 1e-9);
/// # Ok::<(), raildyn_criteria::CriteriaError>(())
/// ```
pub fn sum_y_limit(static_wheelset_load: f64, kind: VehicleKind) -> Result<Limit> {
    if !(static_wheelset_load.is_finite() && static_wheelset_load > 0.0) {
        return Err(CriteriaError::NonPositive {
            name: "static wheelset load P0 [N]",
            value: static_wheelset_load,
        });
    }
    let alpha = kind.track_shifting_factor();
    Ok(Limit {
        value: alpha * (10.0e3 + static_wheelset_load / 3.0),
        source: SUM_Y_SOURCE,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Limits of a few operations on round numbers: rounding only.
    const CLOSED_FORM: f64 = 1e-14;
    /// Slope from the difference of two limits below 4e5 N: each carries ~ε·4e5 N ≈ 1e-10 N of
    /// rounding, divided by a load step of at least 1 N.
    const DIFFERENCE_QUOTIENT: f64 = 1e-9;

    fn assert_rel(actual: f64, expected: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= CLOSED_FORM,
            "{what}: got {actual}, expected {expected}, relative error {error:e}"
        );
    }

    #[test]
    fn y_over_q_limit_is_08_from_250_m() {
        for radius in [250.0, 601.0, 1.0e4, f64::MAX, f64::INFINITY] {
            let limit = y_over_q_limit(radius).unwrap();
            assert_rel(limit.value(), 0.8, "(Y/Q)lim");
            assert_eq!(limit.source(), Y_OVER_Q_SOURCE);
        }
    }

    #[test]
    fn y_over_q_limit_rejects_tight_or_nan_radii() {
        for radius in [249.999, 150.0, 0.0, -300.0, f64::NAN, f64::NEG_INFINITY] {
            let r = y_over_q_limit(radius);
            assert!(
                matches!(r, Err(CriteriaError::CurveRadiusOutOfRange(_))),
                "R = {radius}"
            );
        }
    }

    /// Hand-computed: P0 = 225 kN gives 10 + 225/3 = 85 kN; wagons 0.85·85 = 72.25 kN.
    /// P0 = 160 kN gives 10 + 160/3 = 63.333… kN; wagons 53.833… kN.
    #[test]
    fn sum_y_limit_hand_computed() {
        let cases = [
            (225.0e3, VehicleKind::Passenger, 85.0e3),
            (225.0e3, VehicleKind::Locomotive, 85.0e3),
            (225.0e3, VehicleKind::Wagon, 72.25e3),
            (160.0e3, VehicleKind::Passenger, 190.0e3 / 3.0),
            (160.0e3, VehicleKind::Wagon, 0.85 * 190.0e3 / 3.0),
        ];
        for (p0, kind, expected) in cases {
            let limit = sum_y_limit(p0, kind).unwrap();
            assert_rel(limit.value(), expected, "(ΣY)lim");
            assert_eq!(limit.source(), SUM_Y_SOURCE);
        }
    }

    #[test]
    fn sum_y_limit_rejects_non_positive_load() {
        for p0 in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let r = sum_y_limit(p0, VehicleKind::Wagon);
            assert!(
                matches!(r, Err(CriteriaError::NonPositive { .. })),
                "P0 = {p0}"
            );
        }
    }

    fn kind() -> impl Strategy<Value = VehicleKind> {
        prop_oneof![
            Just(VehicleKind::Passenger),
            Just(VehicleKind::Locomotive),
            Just(VehicleKind::Wagon),
        ]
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

        /// The SI form equals the standard's kN form: α·(10 + P0[kN]/3) kN converted to N.
        #[test]
        fn si_form_equals_kilonewton_form(p0_kn in 1.0..1000.0_f64, kind in kind()) {
            let alpha = kind.track_shifting_factor();
            let kilonewton_form = alpha * (10.0 + p0_kn / 3.0) * 1.0e3;
            let limit = sum_y_limit(p0_kn * 1.0e3, kind).unwrap();
            prop_assert!((limit.value() / kilonewton_form - 1.0).abs() <= CLOSED_FORM);
        }

        /// A heavier wheelset may be pushed harder: the limit increases with P0, by α/3 per newton.
        #[test]
        fn sum_y_limit_grows_by_alpha_over_three(p0 in 1.0e3..1.0e6_f64, dp in 1.0..1.0e5_f64, kind in kind()) {
            let lower = sum_y_limit(p0, kind).unwrap().value();
            let higher = sum_y_limit(p0 + dp, kind).unwrap().value();
            let slope = (higher - lower) / dp;
            let alpha = kind.track_shifting_factor();
            prop_assert!((slope - alpha / 3.0).abs() <= DIFFERENCE_QUOTIENT, "slope {slope}");
        }
    }
}
