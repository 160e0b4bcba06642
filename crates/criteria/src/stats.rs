//! Section statistics: sample quantiles by Hyndman and Fan's definitions, found by selection.
//!
//! EN 14363 assesses the 99.85 % percentile of the 2 m means in a section ("statistical maximum")
//! and, for the quasi-static values, the median; the freight derailment paper does the same over
//! the full curve (§3.3). The standard does not fix the quantile estimator, so it is selectable
//! and named in every output; the default is type 7, NumPy's and R's default.
//!
//! # Definitions (Hyndman & Fan 1996)
//! With the sample sorted, x₍₁₎ ≤ … ≤ x₍ₙ₎, and probability p:
//! ```text
//! type 1 (inverted CDF)      Q(p) = x₍ⱼ₎,  j = ⌈n·p⌉ (j ≥ 1)
//! continuous types           h = 1-based real index, Q(p) = x₍⌊h⌋₎ + (h − ⌊h⌋)·(x₍⌊h⌋+1₎ − x₍⌊h⌋₎)
//!   type 5 (Hazen)           h = n·p + 1/2
//!   type 6 (Weibull)         h = (n + 1)·p
//!   type 7 (linear)          h = (n − 1)·p + 1
//!   type 8 (median-unbiased) h = (n + 1/3)·p + 1/3
//! h < 1 gives x₍₁₎, h ≥ n gives x₍ₙ₎.
//! ```
//! The floating-point expressions are NumPy's (`numpy.quantile`, `method=`), including its
//! two-sided linear interpolation, so the values agree with NumPy to the last bit or two.
//!
//! ## References
//! - R. J. Hyndman, Y. Fan (1996), "Sample quantiles in statistical packages", *The American
//!   Statistician* 50(4), 361–365.
//! - NumPy `numpy.quantile` (methods `inverted_cdf`, `hazen`, `weibull`, `linear`,
//!   `median_unbiased`).

use crate::error::{CriteriaError, Result};

/// Probability of EN 14363's statistical maximum, the 99.85 % percentile [-].
pub const UPPER_PROBABILITY: f64 = 0.9985;
/// Probability of the statistical minimum, the 0.15 % percentile [-].
pub const LOWER_PROBABILITY: f64 = 0.0015;

/// A sample-quantile estimator: one of Hyndman and Fan's types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum QuantileMethod {
    /// Type 1, the inverse of the empirical distribution function.
    InvertedCdf,
    /// Type 5, Hazen's piecewise-linear estimator, h = n·p + 1/2.
    Hazen,
    /// Type 6, Weibull's, h = (n + 1)·p.
    Weibull,
    /// Type 7, h = (n − 1)·p + 1: NumPy's and R's default, and raildyn's.
    #[default]
    Linear,
    /// Type 8, approximately median-unbiased, h = (n + 1/3)·p + 1/3.
    MedianUnbiased,
}

impl QuantileMethod {
    /// Every method, in Hyndman–Fan type order.
    pub const ALL: [Self; 5] = [
        Self::InvertedCdf,
        Self::Hazen,
        Self::Weibull,
        Self::Linear,
        Self::MedianUnbiased,
    ];

    /// Hyndman and Fan's type number (1, 5, 6, 7 or 8).
    pub fn hyndman_fan_type(self) -> u8 {
        match self {
            Self::InvertedCdf => 1,
            Self::Hazen => 5,
            Self::Weibull => 6,
            Self::Linear => 7,
            Self::MedianUnbiased => 8,
        }
    }

    /// The name used in output and on the command line (NumPy's, in kebab case):
    /// `inverted-cdf`, `hazen`, `weibull`, `linear`, `median-unbiased`.
    pub fn name(self) -> &'static str {
        match self {
            Self::InvertedCdf => "inverted-cdf",
            Self::Hazen => "hazen",
            Self::Weibull => "weibull",
            Self::Linear => "linear",
            Self::MedianUnbiased => "median-unbiased",
        }
    }

    /// The method named `name`: a [`name`](Self::name), NumPy's spelling with `_`, or the type
    /// number (`"7"`, `"type7"`).
    ///
    /// # Errors
    /// [`CriteriaError::UnknownQuantileMethod`] for anything else.
    pub fn from_name(name: &str) -> Result<Self> {
        let key = name.trim().to_ascii_lowercase().replace('_', "-");
        let key = key
            .strip_prefix("type")
            .unwrap_or(&key)
            .trim_start_matches('-');
        Self::ALL
            .into_iter()
            .find(|m| m.name() == key || m.hyndman_fan_type().to_string() == key)
            .ok_or_else(|| CriteriaError::UnknownQuantileMethod(name.to_owned()))
    }
}

/// The p-quantile of `values` by `method`; `values` is reordered (selection, O(n) expected).
///
/// # Errors
/// [`CriteriaError::ProbabilityOutOfRange`] for p outside [0, 1] or NaN;
/// [`CriteriaError::EmptySample`] for an empty slice; [`CriteriaError::NonFiniteSample`] for a
/// NaN or infinite value (channel `"quantile sample"`).
///
/// # Examples
/// ```
/// use raildyn_criteria::{QuantileMethod, quantile};
///
/// // Sorted: 1 1 2 3 4 5 6 9. Type 7 at p = 0.3: h = 7·0.3 + 1 = 3.1 → 2 + 0.1·(3 − 2) = 2.1.
/// let mut x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
/// let q = quantile(&mut x, 0.3, QuantileMethod::Linear)?;
/// assert!((q - 2.1).abs() < 1e-12);
/// // Type 1: ⌈8·0.3⌉ = 3 → x₍₃₎ = 2.
/// assert_eq!(quantile(&mut x, 0.3, QuantileMethod::InvertedCdf)?.to_bits(), 2.0_f64.to_bits());
/// # Ok::<(), raildyn_criteria::CriteriaError>(())
/// ```
pub fn quantile(values: &mut [f64], probability: f64, method: QuantileMethod) -> Result<f64> {
    if !(0.0..=1.0).contains(&probability) {
        return Err(CriteriaError::ProbabilityOutOfRange(probability));
    }
    if values.is_empty() {
        return Err(CriteriaError::EmptySample("quantile"));
    }
    if let Some(row) = values.iter().position(|v| !v.is_finite()) {
        return Err(CriteriaError::NonFiniteSample {
            channel: "quantile sample".into(),
            row,
            value: values[row],
        });
    }
    Ok(quantile_unchecked(values, probability, method))
}

/// [`quantile`] for a non-empty finite sample and p ∈ [0, 1].
pub(crate) fn quantile_unchecked(values: &mut [f64], p: f64, method: QuantileMethod) -> f64 {
    let len = values.len();
    let n = len as f64;
    let last = len - 1;
    // 0-based virtual index, NumPy's expressions.
    let virtual_index = match method {
        QuantileMethod::InvertedCdf => {
            let index = n * p - 1.0;
            let previous = index.floor();
            let chosen = if index - previous == 0.0 {
                previous
            } else {
                previous + 1.0
            };
            let k = if chosen < 0.0 { 0 } else { chosen as usize };
            return select(values, k.min(last));
        }
        QuantileMethod::Linear => (n - 1.0) * p,
        QuantileMethod::Hazen => continuous_index(n, p, 0.5),
        QuantileMethod::Weibull => continuous_index(n, p, 0.0),
        QuantileMethod::MedianUnbiased => continuous_index(n, p, 1.0 / 3.0),
    };
    if virtual_index < 0.0 {
        return select(values, 0);
    }
    if virtual_index >= last as f64 {
        return select(values, last);
    }
    let previous = virtual_index.floor();
    let k = previous as usize;
    let gamma = virtual_index - previous;
    let a = select(values, k);
    // After selection every value right of k is ≥ x₍ₖ₎: the next order statistic is their minimum.
    let b = values[k + 1..]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    lerp(a, b, gamma)
}

/// NumPy `_compute_virtual_index` with α = β: n·p + (α + p·(1 − α − β)) − 1.
fn continuous_index(n: f64, p: f64, alpha: f64) -> f64 {
    n * p + (alpha + p * (1.0 - alpha - alpha)) - 1.0
}

/// NumPy `_lerp`: a + (b − a)·t, or b − (b − a)·(1 − t) for t ≥ 1/2 (exact at both ends).
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    let diff = b - a;
    if t >= 0.5 {
        b - diff * (1.0 - t)
    } else {
        a + diff * t
    }
}

/// The k-th smallest value (0-based), by selection.
fn select(values: &mut [f64], k: usize) -> f64 {
    let (_, v, _) = values.select_nth_unstable_by(k, f64::total_cmp);
    *v
}

/// Statistics of one assessment quantity over a section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionStatistics {
    /// 99.85 % percentile, the statistical maximum, in the quantity's unit.
    pub p99_85: f64,
    /// 0.15 % percentile, the statistical minimum, in the quantity's unit.
    pub p0_15: f64,
    /// Median (50 %), the quasi-static value, in the quantity's unit.
    pub median: f64,
    /// Largest value, in the quantity's unit.
    pub max: f64,
    /// Smallest value, in the quantity's unit.
    pub min: f64,
    /// Number of values the statistics are taken over [-].
    pub count: usize,
    /// The quantile estimator used.
    pub method: QuantileMethod,
}

impl SectionStatistics {
    /// Statistics of `values` by `method`.
    ///
    /// # Errors
    /// [`CriteriaError::EmptySample`] (named `what`) for no values;
    /// [`CriteriaError::NonFiniteSample`] for a NaN or infinite value.
    ///
    /// # Examples
    /// ```
    /// use raildyn_criteria::{QuantileMethod, SectionStatistics};
    ///
    /// let values: Vec<f64> = (0..=1000).map(|i| f64::from(i) / 1000.0).collect();
    /// let s = SectionStatistics::new(&values, QuantileMethod::Linear, "ramp")?;
    /// assert!((s.p99_85 - 0.9985).abs() < 1e-12);
    /// assert!((s.median - 0.5).abs() < 1e-12);
    /// # Ok::<(), raildyn_criteria::CriteriaError>(())
    /// ```
    pub fn new(values: &[f64], method: QuantileMethod, what: &'static str) -> Result<Self> {
        if values.is_empty() {
            return Err(CriteriaError::EmptySample(what));
        }
        if let Some(row) = values.iter().position(|v| !v.is_finite()) {
            return Err(CriteriaError::NonFiniteSample {
                channel: what.into(),
                row,
                value: values[row],
            });
        }
        let mut scratch = values.to_vec();
        Ok(Self::from_scratch(&mut scratch, method))
    }

    /// [`new`](Self::new) for a non-empty finite sample, reordering it in place.
    pub(crate) fn from_scratch(scratch: &mut [f64], method: QuantileMethod) -> Self {
        let p99_85 = quantile_unchecked(scratch, UPPER_PROBABILITY, method);
        let p0_15 = quantile_unchecked(scratch, LOWER_PROBABILITY, method);
        let median = quantile_unchecked(scratch, 0.5, method);
        let values: &[f64] = scratch;
        let (min, max) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        Self {
            p99_85,
            p0_15,
            median,
            max,
            min,
            count: values.len(),
            method,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-computed on 1 1 2 3 4 5 6 9 (n = 8): values are short decimal fractions; rounding only.
    const HAND: f64 = 1e-12;

    #[test]
    fn hand_computed_quantiles_at_p_0_3() {
        // type 1: ⌈2.4⌉ = 3 → 2; type 5: h = 2.9 → 1.9; type 6: h = 2.7 → 1.7;
        // type 7: h = 3.1 → 2.1; type 8: h = 2.8333… → 1.8333….
        let expected = [2.0, 1.9, 1.7, 2.1, 1.0 + 5.0 / 6.0];
        for (m, e) in QuantileMethod::ALL.into_iter().zip(expected) {
            let mut x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
            let q = quantile(&mut x, 0.3, m).unwrap();
            assert!((q - e).abs() <= HAND, "{}: {q} vs {e}", m.name());
        }
    }

    #[test]
    fn ends_are_the_extremes_and_bad_input_is_an_error() {
        for m in QuantileMethod::ALL {
            let mut x = [3.0, -1.0, 4.0];
            assert_eq!(
                quantile(&mut x, 0.0, m).unwrap().to_bits(),
                (-1.0_f64).to_bits()
            );
            assert_eq!(
                quantile(&mut x, 1.0, m).unwrap().to_bits(),
                4.0_f64.to_bits()
            );
            assert!(matches!(
                quantile(&mut x, 1.5, m),
                Err(CriteriaError::ProbabilityOutOfRange(_))
            ));
            assert!(matches!(
                quantile(&mut [], 0.5, m),
                Err(CriteriaError::EmptySample(_))
            ));
            assert!(matches!(
                quantile(&mut [1.0, f64::NAN], 0.5, m),
                Err(CriteriaError::NonFiniteSample { row: 1, .. })
            ));
        }
    }

    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Property tests run on a fixed seed so that every run checks the same cases.
    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: RngSeed::Fixed(0x1436_3005),
            ..ProptestConfig::default()
        }
    }

    proptest! {
        #![proptest_config(seeded())]

        /// Every estimator is a non-decreasing function of p between the sample's extremes, and a
        /// permutation of the sample does not change it (selection sees a multiset).
        #[test]
        fn quantiles_are_monotone_bounded_and_order_free(
            sample in proptest::collection::vec(-1.0e3..1.0e3_f64, 1..60),
            p in 0.0..=1.0_f64,
            dp in 0.0..=1.0_f64,
        ) {
            let lo = sample.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = sample.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let p2 = (p + dp).min(1.0);
            for m in QuantileMethod::ALL {
                let q1 = quantile(&mut sample.clone(), p, m).unwrap();
                let q2 = quantile(&mut sample.clone(), p2, m).unwrap();
                prop_assert!(q1 <= q2 + 1e-12 * (hi - lo).abs(), "{} p {p} {p2}: {q1} > {q2}", m.name());
                prop_assert!(lo <= q1 && q1 <= hi);
                let mut reversed: Vec<f64> = sample.iter().rev().copied().collect();
                prop_assert_eq!(quantile(&mut reversed, p, m).unwrap().to_bits(), q1.to_bits());
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for m in QuantileMethod::ALL {
            assert_eq!(QuantileMethod::from_name(m.name()).unwrap(), m);
            let t = m.hyndman_fan_type().to_string();
            assert_eq!(QuantileMethod::from_name(&t).unwrap(), m);
        }
        assert_eq!(
            QuantileMethod::from_name("median_unbiased").unwrap(),
            QuantileMethod::MedianUnbiased
        );
        assert!(matches!(
            QuantileMethod::from_name("nearest"),
            Err(CriteriaError::UnknownQuantileMethod(_))
        ));
    }
}
