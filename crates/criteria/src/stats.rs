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
//! - R. W. Floyd, R. L. Rivest (1975), "Expected time bounds for selection", *Communications of
//!   the ACM* 18(3): selection guided by a sample, as the section statistics do for long samples.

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
    let plan = Plan::new(values.len(), p, method);
    let mut wanted = Vec::with_capacity(2);
    plan.order_statistics(&mut wanted);
    select_many(values, &wanted);
    plan.evaluate(values)
}

/// Which order statistics a quantile needs and how it combines them.
#[derive(Debug, Clone, Copy)]
struct Plan {
    /// 0-based order statistic x₍ₖ₊₁₎ in 1-based notation.
    k: usize,
    /// Interpolation towards the next order statistic, or `None` for x₍ₖ₎ alone.
    gamma: Option<f64>,
}

impl Plan {
    /// NumPy's virtual index for p over n values.
    fn new(len: usize, p: f64, method: QuantileMethod) -> Self {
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
                return Self {
                    k: k.min(last),
                    gamma: None,
                };
            }
            QuantileMethod::Linear => (n - 1.0) * p,
            QuantileMethod::Hazen => continuous_index(n, p, 0.5),
            QuantileMethod::Weibull => continuous_index(n, p, 0.0),
            QuantileMethod::MedianUnbiased => continuous_index(n, p, 1.0 / 3.0),
        };
        if virtual_index < 0.0 {
            return Self { k: 0, gamma: None };
        }
        if virtual_index >= last as f64 {
            return Self {
                k: last,
                gamma: None,
            };
        }
        let previous = virtual_index.floor();
        Self {
            k: previous as usize,
            gamma: Some(virtual_index - previous),
        }
    }

    /// Push the 0-based order statistics this quantile reads.
    fn order_statistics(self, wanted: &mut Vec<usize>) {
        wanted.push(self.k);
        if self.gamma.is_some() {
            wanted.push(self.k + 1);
        }
    }

    /// The quantile from `values` holding at least this plan's order statistics in place.
    fn evaluate(self, values: &[f64]) -> f64 {
        let next = if self.gamma.is_some() {
            values[self.k + 1]
        } else {
            values[self.k]
        };
        self.combine(values[self.k], next)
    }

    /// The quantile from x₍ₖ₎ and x₍ₖ₊₁₎ (the latter unused without interpolation).
    fn combine(self, at: f64, next: f64) -> f64 {
        match self.gamma {
            None => at,
            Some(gamma) => lerp(at, next, gamma),
        }
    }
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

/// Reorder `values` so that each 0-based index in `wanted` (sorted, distinct, in range) holds its
/// order statistic, by nested selection: an end of the range is found by a linear scan, the
/// others by a selection about the wanted index nearest the middle of the list, which splits
/// the range and the list for the two sides. The quantiles of a section (0.15 %, 50 %, 99.85 %,
/// each with its neighbour, and the extremes) cost about two full selections instead of three,
/// plus scans.
fn select_many(values: &mut [f64], wanted: &[usize]) {
    let len = values.len();
    match wanted {
        [] => {}
        [0, rest @ ..] => {
            values.select_nth_unstable_by(0, f64::total_cmp);
            let shifted: Vec<usize> = rest.iter().map(|&i| i - 1).collect();
            select_many(&mut values[1..], &shifted);
        }
        [front @ .., last] if *last + 1 == len => {
            values.select_nth_unstable_by(len - 1, f64::total_cmp);
            select_many(&mut values[..len - 1], front);
        }
        _ => {
            let middle = wanted.len() / 2;
            let k = wanted[middle];
            let (left, _, right) = values.select_nth_unstable_by(k, f64::total_cmp);
            select_many(left, &wanted[..middle]);
            let shifted: Vec<usize> = wanted[middle + 1..].iter().map(|&i| i - k - 1).collect();
            select_many(right, &shifted);
        }
    }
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
        Self::from_sample(scratch, method, &mut Vec::new())
    }

    /// [`new`](Self::new) for a non-empty finite sample, which it may reorder, with reusable
    /// selection storage `candidates`.
    ///
    /// The order statistics are found by [`SampledSelection`] (one scan per quantile and a
    /// selection among the few values near it), falling back to nested selection over the
    /// whole sample for short samples or when a bracket misses; either way they are exact.
    pub(crate) fn from_sample(
        values: &mut [f64],
        method: QuantileMethod,
        candidates: &mut Vec<f64>,
    ) -> Self {
        let len = values.len();
        let plans = [UPPER_PROBABILITY, LOWER_PROBABILITY, 0.5].map(|p| Plan::new(len, p, method));
        let guided = SampledSelection::new(values)
            .and_then(|sampled| sampled.quantiles(values, plans, candidates));
        let (p99_85, p0_15, median, min, max) = match guided {
            Some(([p99_85, p0_15, median], (min, max))) => (p99_85, p0_15, median, min, max),
            None => {
                let mut wanted = vec![0, len - 1];
                for plan in plans {
                    plan.order_statistics(&mut wanted);
                }
                wanted.sort_unstable();
                wanted.dedup();
                select_many(values, &wanted);
                let [p99_85, p0_15, median] = plans.map(|plan| plan.evaluate(values));
                (p99_85, p0_15, median, values[0], values[len - 1])
            }
        };
        Self {
            p99_85,
            p0_15,
            median,
            max,
            min,
            count: len,
            method,
        }
    }
}

/// Selection guided by a sample (Floyd and Rivest's idea): the order statistic of rank k among n
/// values lies, with overwhelming probability, between two order statistics of a random sample
/// of m values taken a few standard deviations √(m·p·(1 − p)) either side of position m·p
/// (p = k/n). One scan counts the values below the lower bracket and gathers those inside it
/// (branch-free); if the rank falls among the gathered values, a selection among them (a few
/// per cent of n) gives the exact order statistic, else the caller selects over all values.
///
/// ## References
/// - R. W. Floyd, R. L. Rivest (1975), "Expected time bounds for selection", *Communications of
///   the ACM* 18(3), 165–172.
struct SampledSelection {
    /// The sorted sample.
    sample: Vec<f64>,
}

/// Values in the guiding sample [-].
const SAMPLE_SIZE: usize = 1024;
/// Shortest sample worth guiding [-]: below it nested selection over all values is as fast.
const GUIDED_FROM: usize = 16 * SAMPLE_SIZE;
/// Half-width of a bracket in standard deviations of the sample rank [-] (a miss, which only
/// costs the fallback, has a probability of order 1e-4).
const BRACKET_SIGMAS: f64 = 4.0;

impl SampledSelection {
    /// The guiding sample of `values`, or `None` for a sample too short to be worth it.
    fn new(values: &[f64]) -> Option<Self> {
        let n = values.len();
        if n < GUIDED_FROM {
            return None;
        }
        // Positions from a fixed xorshift sequence: deterministic, and not aliased with any
        // period of the data (window means of periodic signals are periodic).
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut sample: Vec<f64> = (0..SAMPLE_SIZE)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                values[(state % n as u64) as usize]
            })
            .collect();
        sample.sort_unstable_by(f64::total_cmp);
        Some(Self { sample })
    }

    /// The bracket [low, high] of the order statistic of 0-based rank k among n values.
    fn bracket(&self, n: usize, k: usize) -> (f64, f64) {
        let m = self.sample.len();
        let p = (k as f64 + 0.5) / n as f64;
        let centre = p * m as f64;
        let half = BRACKET_SIGMAS * (m as f64 * p * (1.0 - p)).sqrt() + 2.0;
        let low_index = (centre - half).floor();
        let high_index = (centre + half).ceil();
        let low = if low_index < 0.0 {
            f64::NEG_INFINITY
        } else {
            self.sample[low_index as usize]
        };
        let high = if high_index >= m as f64 {
            f64::INFINITY
        } else {
            self.sample[high_index as usize]
        };
        (low, high)
    }

    /// The Q quantiles of `plans` and the extremes (min, max) of `values`, from one scan that
    /// gathers each bracket's values into its own region of `candidates`; `None` if a bracket
    /// misses its order statistics.
    fn quantiles<const Q: usize>(
        &self,
        values: &[f64],
        plans: [Plan; Q],
        candidates: &mut Vec<f64>,
    ) -> Option<([f64; Q], (f64, f64))> {
        let n = values.len();
        let brackets = plans.map(|plan| self.bracket(n, plan.k));
        if candidates.len() < Q * n {
            candidates.resize(Q * n, 0.0);
        }
        let mut regions = candidates.chunks_exact_mut(n);
        let slots: [&mut [f64]; Q] = std::array::from_fn(|_| regions.next().unwrap_or_default());
        let mut below = [0usize; Q];
        let mut inside = [0usize; Q];
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, &x) in values.iter().enumerate() {
            for j in 0..Q {
                let (low, high) = brackets[j];
                // Written at `inside` ≤ i always; kept only if inside the bracket.
                slots[j][inside[j].min(i)] = x;
                inside[j] += usize::from(x >= low && x <= high);
                below[j] += usize::from(x < low);
            }
            min = if x < min { x } else { min };
            max = if x > max { x } else { max };
        }
        let mut out = [0.0; Q];
        for (j, plan) in plans.into_iter().enumerate() {
            let next = plan.gamma.is_some();
            let (k, last) = (plan.k, plan.k + usize::from(next));
            if k < below[j] || last >= below[j] + inside[j] {
                return None;
            }
            let gathered = &mut slots[j][..inside[j]];
            let (_, at, above) = gathered.select_nth_unstable_by(k - below[j], f64::total_cmp);
            let at = *at;
            let following = if next {
                above.iter().copied().fold(f64::INFINITY, f64::min)
            } else {
                at
            };
            out[j] = plan.combine(at, following);
        }
        Some((out, (min, max)))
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

    /// The sample-guided selection of long samples gives exactly the nested selection's order
    /// statistics: uniform noise, a smooth periodic series (window means of a sinusoid), heavy
    /// ties and a constant, at lengths above the guided threshold.
    #[test]
    fn guided_selection_equals_full_selection() {
        let mut state = 0x1234_5678_9ABC_DEF1_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [GUIDED_FROM, 40_001, 200_000] {
            let samples: [Vec<f64>; 4] = [
                (0..n).map(|_| uniform()).collect(),
                (0..n)
                    .map(|i| (i as f64 * 0.0234).sin() + 1e-3 * uniform())
                    .collect(),
                (0..n).map(|_| (uniform() * 7.0).floor()).collect(),
                vec![0.25; n],
            ];
            for values in samples {
                for method in QuantileMethod::ALL {
                    let mut scratch = values.clone();
                    let guided =
                        SectionStatistics::from_sample(&mut scratch, method, &mut Vec::new());
                    let full = |p: f64| quantile(&mut values.clone(), p, method).unwrap();
                    assert_eq!(guided.p99_85.to_bits(), full(UPPER_PROBABILITY).to_bits());
                    assert_eq!(guided.p0_15.to_bits(), full(LOWER_PROBABILITY).to_bits());
                    assert_eq!(guided.median.to_bits(), full(0.5).to_bits());
                    assert_eq!(guided.min.to_bits(), full(0.0).to_bits());
                    assert_eq!(guided.max.to_bits(), full(1.0).to_bits());
                }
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
