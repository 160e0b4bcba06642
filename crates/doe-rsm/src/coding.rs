//! Coded ↔ natural units of a continuous design factor (freight derailment paper, eq. (5)–(6)).
//!
//! A design is written in coded, dimensionless levels x (−α … α for a central composite design); a
//! simulation needs the factor's natural value t in its SI unit. The paper maps a factor's natural
//! range [t_min, t_max] onto the design's extreme coded levels ±x_max with the centre t0 at x = 0
//! (Table 3: ±1.682 ↔ the range ends). Choosing x_max = 1 instead maps the range onto the factorial
//! cube ±1.

use crate::error::{DoeRsmError, Result};

/// An affine map between a factor's coded level x [-] and its natural value t (SI unit of the
/// factor), validated at construction.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `low` | t_min | factor's SI unit | finite, < `high` |
/// | `high` | t_max | factor's SI unit | finite, > `low` |
/// | `coded_extreme` | x_max | - | (0, ∞); the design's α (1.682 for the paper's CCD) or 1 |
///
/// # Formula
/// Freight derailment paper, eq. (5)–(6), with the centre t0 the midpoint of the range so that
/// t_min ↔ −x_max and t_max ↔ +x_max:
/// ```text
/// t0 = (t_min + t_max)/2
/// s  = (t_max − t0)/x_max          (6)
/// t  = t0 + x·s                    (5)
/// x  = (t − t0)/s
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorCoding {
    low: f64,
    high: f64,
    coded_extreme: f64,
    centre: f64,
    slope: f64,
}

impl FactorCoding {
    /// Builds the coding that maps the natural range [`low`, `high`] onto the coded levels
    /// [−`coded_extreme`, +`coded_extreme`].
    ///
    /// `low`: lower end of the natural range t_min, in the factor's SI unit (m, N·m, m/s, …).
    /// `high`: upper end of the natural range t_max, in the same unit, > `low`.
    /// `coded_extreme`: coded level x_max [-] that the range ends map to, finite and > 0.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidRange`] if an end is not finite or `low` ≥ `high`;
    /// [`DoeRsmError::InvalidCodedExtreme`] if x_max is not finite and positive;
    /// [`DoeRsmError::DegenerateSlope`] if s over- or underflows `f64`.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::{DoeRsmError, FactorCoding};
    ///
    /// // Table 3, t2: braking moment 0 … 8 kN·m on ±1.682.
    /// let braking = FactorCoding::new(0.0, 8.0e3, 1.682)?;
    /// assert!((braking.centre() - 4.0e3).abs() < 1e-9);
    /// assert!(matches!(
    ///     FactorCoding::new(8.0e3, 0.0, 1.682),
    ///     Err(DoeRsmError::InvalidRange { .. })
    /// ));
    /// # Ok::<(), DoeRsmError>(())
    /// ```
    pub fn new(low: f64, high: f64, coded_extreme: f64) -> Result<Self> {
        // Written so that NaN fails the test.
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(DoeRsmError::InvalidRange { low, high });
        }
        if !(coded_extreme.is_finite() && coded_extreme > 0.0) {
            return Err(DoeRsmError::InvalidCodedExtreme(coded_extreme));
        }
        // Halves first: neither the sum nor the difference of the ends can overflow.
        let centre = 0.5 * low + 0.5 * high;
        let half_range = 0.5 * high - 0.5 * low;
        let slope = half_range / coded_extreme;
        if !(slope.is_finite() && slope > 0.0) {
            return Err(DoeRsmError::DegenerateSlope(slope));
        }
        Ok(Self {
            low,
            high,
            coded_extreme,
            centre,
            slope,
        })
    }

    /// Lower end of the natural range t_min (factor's SI unit).
    pub fn low(&self) -> f64 {
        self.low
    }

    /// Upper end of the natural range t_max (factor's SI unit).
    pub fn high(&self) -> f64 {
        self.high
    }

    /// Coded level x_max [-] that the range ends map to.
    pub fn coded_extreme(&self) -> f64 {
        self.coded_extreme
    }

    /// Centre t0 (factor's SI unit), the natural value at x = 0.
    pub fn centre(&self) -> f64 {
        self.centre
    }

    /// Slope s (factor's SI unit per coded unit), eq. (6).
    pub fn slope(&self) -> f64 {
        self.slope
    }

    /// Natural value t (factor's SI unit) of the coded level x [-].
    ///
    /// `coded`: coded level x [-], finite; values beyond ±x_max extrapolate linearly.
    ///
    /// # Formula
    /// Freight derailment paper, eq. (5):
    /// ```text
    /// t = t0 + x·s
    /// ```
    ///
    /// # Errors
    /// [`DoeRsmError::NonFinite`] if x or the result is not finite.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::FactorCoding;
    ///
    /// // Table 3, t1: lateral cargo deviation ±0.08 m on ±1.682; x = 1 gives 0.048 m as printed.
    /// let deviation = FactorCoding::new(-0.08, 0.08, 1.682)?;
    /// assert!((deviation.to_natural(1.0)? - 0.048).abs() < 5e-4);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn to_natural(&self, coded: f64) -> Result<f64> {
        finite("coded level x", coded)?;
        finite("natural value t", self.centre + coded * self.slope)
    }

    /// Coded level x [-] of the natural value t (factor's SI unit).
    ///
    /// `natural`: natural value t in the factor's SI unit, finite; values outside [t_min, t_max]
    /// map beyond ±x_max.
    ///
    /// # Formula
    /// Freight derailment paper, eq. (5) solved for x:
    /// ```text
    /// x = (t − t0)/s
    /// ```
    ///
    /// # Errors
    /// [`DoeRsmError::NonFinite`] if t or the result is not finite.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::FactorCoding;
    ///
    /// // Table 3, t3: speed 90 … 110 km/h on ±1.682, in m/s; 110 km/h is the axial level +1.682.
    /// let speed = FactorCoding::new(90.0 / 3.6, 110.0 / 3.6, 1.682)?;
    /// assert!((speed.to_coded(110.0 / 3.6)? - 1.682).abs() < 1e-12);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn to_coded(&self, natural: f64) -> Result<f64> {
        finite("natural value t", natural)?;
        finite("coded level x", (natural - self.centre) / self.slope)
    }
}

fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DoeRsmError::NonFinite { name, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Rotatable α = (2³)^¼ as the paper rounds it (eq. (7), Table 3).
    const ALPHA: f64 = 1.682;
    /// km/h → m/s: the paper's speeds are in km/h, the library works in SI.
    const KMH: f64 = 1.0 / 3.6;
    /// A few roundings in t0 + x·s, relative to the range's magnitude.
    const ROUNDING: f64 = 1e-14;
    /// Round trips are the identity up to rounding, relative to the coded scale |x| + x_max (see
    /// the proptest below for why the scale, not |x| alone).
    const ROUND_TRIP: f64 = 1e-12;

    /// The five coded levels of Table 3's header row.
    const LEVELS: [f64; 5] = [-ALPHA, -1.0, 0.0, 1.0, ALPHA];

    /// Checks one row of Table 3: natural values printed with `tolerance` = half a unit of the
    /// last printed digit (converted to SI).
    fn check_row(coding: &FactorCoding, printed: [f64; 5], tolerance: f64, row: &str) {
        for (x, t) in LEVELS.into_iter().zip(printed) {
            let natural = coding.to_natural(x).unwrap();
            assert!(
                (natural - t).abs() <= tolerance,
                "Table 3 row {row}, x = {x}: computed {natural}, printed {t}"
            );
        }
    }

    /// Freight derailment paper, Table 3, row t1 (lateral deviation of the cargo, m): printed
    /// −0.080, −0.048, 0.000, 0.048, 0.080 to three decimals.
    #[test]
    fn table_3_row_t1_lateral_deviation() {
        const PRINTED_3_DECIMALS_M: f64 = 5e-4;
        let coding = FactorCoding::new(-0.08, 0.08, ALPHA).unwrap();
        let printed = [-0.080, -0.048, 0.000, 0.048, 0.080];
        check_row(&coding, printed, PRINTED_3_DECIMALS_M, "t1");
    }

    /// Table 3, row t2 (braking moment): printed 0.000, 1.622, 4.000, 6.378, 8.000 kN·m to three
    /// decimals, i.e. to 0.5 N·m.
    #[test]
    fn table_3_row_t2_braking_moment() {
        const PRINTED_3_DECIMALS_KNM: f64 = 0.5; // N·m
        let coding = FactorCoding::new(0.0, 8.0e3, ALPHA).unwrap();
        let printed = [0.0, 1622.0, 4000.0, 6378.0, 8000.0];
        check_row(&coding, printed, PRINTED_3_DECIMALS_KNM, "t2");
    }

    /// Table 3, row t3 (vehicle speed): printed 90, 94, 100, 106, 110 km/h as integers, i.e. to
    /// 0.5 km/h; coded and compared in m/s.
    #[test]
    fn table_3_row_t3_speed() {
        const PRINTED_INTEGER_KMH: f64 = 0.5 * KMH; // m/s
        let coding = FactorCoding::new(90.0 * KMH, 110.0 * KMH, ALPHA).unwrap();
        let printed = [90.0, 94.0, 100.0, 106.0, 110.0].map(|v| v * KMH);
        check_row(&coding, printed, PRINTED_INTEGER_KMH, "t3");
    }

    /// The range ends are the axial levels ±x_max up to rounding, and the centre is x = 0.
    #[test]
    fn range_ends_map_to_extreme_levels() {
        let coding = FactorCoding::new(90.0 * KMH, 110.0 * KMH, ALPHA).unwrap();
        let scale = coding.high().abs();
        assert!((coding.to_natural(-ALPHA).unwrap() - coding.low()).abs() <= ROUNDING * scale);
        assert!((coding.to_natural(ALPHA).unwrap() - coding.high()).abs() <= ROUNDING * scale);
        assert!((coding.to_natural(0.0).unwrap() - 100.0 * KMH).abs() <= ROUNDING * scale);
        assert!((coding.slope() - 10.0 * KMH / ALPHA).abs() <= ROUNDING * coding.slope());
    }

    #[test]
    fn rejects_invalid_ranges_and_levels() {
        for (low, high) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
            (f64::NEG_INFINITY, 0.0),
        ] {
            let r = FactorCoding::new(low, high, 1.0);
            assert!(
                matches!(r, Err(DoeRsmError::InvalidRange { .. })),
                "[{low}, {high}]"
            );
        }
        for x_max in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let r = FactorCoding::new(0.0, 1.0, x_max);
            assert!(
                matches!(r, Err(DoeRsmError::InvalidCodedExtreme(_))),
                "x_max = {x_max}"
            );
        }
        let r = FactorCoding::new(-1e308, 1e308, 1e-10);
        assert!(matches!(r, Err(DoeRsmError::DegenerateSlope(_))));
    }

    #[test]
    fn rejects_non_finite_values_to_convert() {
        let coding = FactorCoding::new(0.0, 8.0e3, ALPHA).unwrap();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(
                coding.to_natural(bad),
                Err(DoeRsmError::NonFinite { .. })
            ));
            assert!(matches!(
                coding.to_coded(bad),
                Err(DoeRsmError::NonFinite { .. })
            ));
        }
        // Finite input whose image overflows is an error too.
        assert!(matches!(
            coding.to_natural(1e306),
            Err(DoeRsmError::NonFinite { .. })
        ));
    }

    /// Ranges of any magnitude (half-width w from 1e-6 to 1e6) with the centre within ten
    /// half-widths of zero, and x_max from 0.5 to 3. The round trip x → t → x loses about
    /// ε·(|t0|/s + |x|) to rounding; |t0|/s ≤ 10·x_max here, so the error is bounded by a small
    /// multiple of ε·(|x| + x_max).
    fn coding() -> impl Strategy<Value = FactorCoding> {
        (-6.0..6.0_f64, -10.0..10.0_f64, 0.5..3.0_f64).prop_map(|(exponent, centre, x_max)| {
            let w = 10_f64.powf(exponent);
            FactorCoding::new((centre - 1.0) * w, (centre + 1.0) * w, x_max).unwrap()
        })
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

        /// Coded → natural → coded is the identity.
        #[test]
        fn coded_natural_coded_is_identity(c in coding(), fraction in -2.0..2.0_f64) {
            let x = fraction * c.coded_extreme();
            let back = c.to_coded(c.to_natural(x).unwrap()).unwrap();
            let scale = x.abs() + c.coded_extreme();
            prop_assert!((back - x).abs() <= ROUND_TRIP * scale, "{x} → {back}");
        }

        /// Natural → coded → natural is the identity.
        #[test]
        fn natural_coded_natural_is_identity(c in coding(), fraction in -0.5..1.5_f64) {
            let t = c.low() + fraction * (c.high() - c.low());
            let back = c.to_natural(c.to_coded(t).unwrap()).unwrap();
            let scale = t.abs() + c.centre().abs() + c.slope() * c.coded_extreme();
            prop_assert!((back - t).abs() <= ROUND_TRIP * scale, "{t} → {back}");
        }
    }
}
