//! Distance windows: resampling onto a fine distance grid and the sliding mean over it.
//!
//! EN 14363 and the freight derailment paper (§3.3) take Y/Q and ΔQ/Q0 "filtered using a sliding
//! window of 2 m". The window is defined in distance, so a run is first resampled by linear
//! interpolation onto a grid anchored at whole multiples of the grid spacing h (default 0.05 m);
//! the windows start at whole multiples of the step (default 0.5 m). Because grid and windows are
//! anchored in absolute distance by integer indices, neither moves with the speed or the sample
//! rate of the run.
//!
//! # Formula
//! Grid values f_i = f(i·h) by linear interpolation between the samples around i·h. The window
//! starting at grid index a = k·m_step covers the m_w = w/h grid intervals to a + m_w; its value is
//! the mean of the grid's piecewise-linear interpolant over the window (trapezoidal rule),
//! reported at the window's centre:
//! ```text
//! mean_k = (Σ_{i=a}^{a+m_w} f_i − (f_a + f_{a+m_w})/2) / m_w        centre s_k = (a + m_w/2)·h
//! ```
//! The sum slides by m_step grid values per window, kept as a Neumaier-compensated running sum
//! (O(n), no drift over long runs). A window holding an undefined value (NaN, e.g. Y/Q while a
//! wheel is lifted) is itself NaN and left out of the statistics.
//!
//! ## References
//! - EN 14363, sliding mean over 2 m, evaluated every 0.5 m (its processing of on-track tests).
//! - A. Neumaier (1974), "Rundungsfehleranalyse einiger Verfahren zur Summation endlicher Summen",
//!   *ZAMM* 54: the compensated running sum.
//! - D. E. Knuth, *The Art of Computer Programming* vol. 2, §4.2.2: TwoSum, the branch-free exact
//!   rounding error of an addition.

use crate::error::{CriteriaError, Result};
use crate::filter::positive;

/// Relative slack when checking that a length is a whole multiple of the grid [-]: lengths typed
/// in decimal (0.5, 0.05) are not exact in binary, and 1e-9 is far above their rounding.
const MULTIPLE_SLACK: f64 = 1e-9;

/// Checked window settings: grid spacing h, window length w and step, all in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSettings {
    grid: f64,
    length: f64,
    step: f64,
    length_points: usize,
    step_points: usize,
}

impl Default for WindowSettings {
    /// EN 14363 and the freight derailment paper: 2 m windows every 0.5 m, on a 0.05 m grid.
    fn default() -> Self {
        Self {
            grid: DEFAULT_GRID,
            length: DEFAULT_WINDOW,
            step: DEFAULT_STEP,
            length_points: 40,
            step_points: 10,
        }
    }
}

/// Default resampling grid h [m] (the issue's "≤ 0.05 m").
pub const DEFAULT_GRID: f64 = 0.05;
/// Default window length w [m] (EN 14363; freight paper §3.3).
pub const DEFAULT_WINDOW: f64 = 2.0;
/// Default window step [m] (EN 14363).
pub const DEFAULT_STEP: f64 = 0.5;

fn multiple(name: &'static str, value: f64, grid: f64) -> Result<usize> {
    let ratio = value / grid;
    let rounded = ratio.round();
    if rounded < 1.0 || (ratio - rounded).abs() > MULTIPLE_SLACK * ratio {
        return Err(CriteriaError::NotGridMultiple { name, value, grid });
    }
    Ok(rounded as usize)
}

impl WindowSettings {
    /// Window settings from grid spacing h [m], window length w [m] and step [m].
    ///
    /// # Errors
    /// [`CriteriaError::NonPositive`] for a value that is not finite and > 0;
    /// [`CriteriaError::NotGridMultiple`] if w or the step is not a whole multiple of h.
    ///
    /// # Examples
    /// ```
    /// use raildyn_criteria::{CriteriaError, WindowSettings};
    ///
    /// let w = WindowSettings::new(0.05, 2.0, 0.5)?;
    /// assert_eq!(w.length_points(), 40);
    /// assert!(matches!(
    ///     WindowSettings::new(0.05, 2.01, 0.5),
    ///     Err(CriteriaError::NotGridMultiple { .. })
    /// ));
    /// # Ok::<(), CriteriaError>(())
    /// ```
    pub fn new(grid: f64, length: f64, step: f64) -> Result<Self> {
        positive("resampling grid h [m]", grid)?;
        positive("window length w [m]", length)?;
        positive("window step [m]", step)?;
        Ok(Self {
            grid,
            length,
            step,
            length_points: multiple("window length", length, grid)?,
            step_points: multiple("window step", step, grid)?,
        })
    }

    /// Grid spacing h [m].
    pub fn grid(&self) -> f64 {
        self.grid
    }

    /// Window length w [m].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Window step [m].
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Grid intervals per window, w/h [-].
    pub fn length_points(&self) -> usize {
        self.length_points
    }

    /// Grid intervals per step [-].
    pub fn step_points(&self) -> usize {
        self.step_points
    }
}

/// Where the grid points fall among the samples: for each grid index, the sample interval and
/// the interpolation weight. Shared by every quantity of a run (they have one distance axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Resampler {
    first_index: i64,
    pub(crate) interval: Vec<u32>,
    pub(crate) weight: Vec<f64>,
}

impl Resampler {
    /// The grid of spacing `grid` [m] over the samples at `distance` [m] (strictly increasing,
    /// at least two samples).
    ///
    /// # Errors
    /// [`CriteriaError::NotIncreasing`] if `distance` does not increase strictly;
    /// [`CriteriaError::SignalTooShort`] for fewer than two samples or no grid point.
    pub fn new(distance: &[f64], grid: f64) -> Result<Self> {
        let mut r = Self {
            first_index: 0,
            interval: Vec::new(),
            weight: Vec::new(),
        };
        r.rebuild(distance, grid)?;
        Ok(r)
    }

    /// [`new`](Self::new) into this resampler's storage (no allocation once it is large enough).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn rebuild(&mut self, distance: &[f64], grid: f64) -> Result<()> {
        positive("resampling grid h [m]", grid)?;
        check_increasing("distance [m]", distance)?;
        let n = distance.len();
        if n < 2 || n > u32::MAX as usize {
            return Err(CriteriaError::SignalTooShort {
                samples: n,
                needed: 2,
            });
        }
        let first = (distance[0] / grid).ceil() as i64;
        let last = (distance[n - 1] / grid).floor() as i64;
        if last < first {
            return Err(CriteriaError::SignalTooShort {
                samples: n,
                needed: 2,
            });
        }
        let interval = &mut self.interval;
        let weight = &mut self.weight;
        interval.clear();
        weight.clear();
        let mut j = 0usize;
        for i in first..=last {
            let s = i as f64 * grid;
            while j + 2 < n && distance[j + 1] <= s {
                j += 1;
            }
            let (s0, s1) = (distance[j], distance[j + 1]);
            interval.push(j as u32);
            weight.push(((s - s0) / (s1 - s0)).clamp(0.0, 1.0));
        }
        self.first_index = first;
        Ok(())
    }

    /// Absolute index of the first grid point: its distance is `first_index · h`.
    pub fn first_index(&self) -> i64 {
        self.first_index
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.interval.len()
    }

    /// Whether the grid is empty (never, for a constructed resampler).
    pub fn is_empty(&self) -> bool {
        self.interval.is_empty()
    }

    /// `values` (one per sample) interpolated onto the grid, into `out` (resized).
    pub fn resample_into(&self, values: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.interval.iter().zip(&self.weight).map(|(&j, &w)| {
            let j = j as usize;
            let (a, b) = (values[j], values[j + 1]);
            a + w * (b - a)
        }));
    }
}

/// Sliding means of one quantity and the centres of their windows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Windowed {
    /// Window centres s_k [m].
    pub centres: Vec<f64>,
    /// Window means, in the quantity's unit; NaN where the window holds an undefined value.
    pub means: Vec<f64>,
}

/// K compensated sums side by side (Neumaier's scheme: the rounding error of every addition is
/// kept apart and added at the end), stored as two arrays so that the K additions are packed.
///
/// The error of each addition is found by Knuth's branch-free TwoSum,
/// e = (s − (t − z)) + (x − z) with t = s + x, z = t − s, which is exact for finite values and
/// so equals Neumaier's branched form ((s − t) + x if |s| ≥ |x|, else (x − t) + s) bit for bit,
/// without a data-dependent branch in the sliding loop.
#[derive(Debug, Clone, Copy)]
struct CompensatedSums<const K: usize> {
    sum: [f64; K],
    compensation: [f64; K],
    /// Undefined (NaN) terms in the sum, per lane, counted in f64 (exact below 2⁵³) so that the
    /// count is packed with the sums. A NaN term adds 0 instead (TwoSum of s + 0 is s with no
    /// error: the same as leaving it out).
    undefined: [f64; K],
}

impl<const K: usize> CompensatedSums<K> {
    fn new() -> Self {
        Self {
            sum: [0.0; K],
            compensation: [0.0; K],
            undefined: [0.0; K],
        }
    }

    /// Add `sign · x` lane by lane, `sign` ±1, for terms known to be defined (no NaN): the same
    /// arithmetic as [`add`](Self::add) without the bookkeeping, so that the K lanes pack.
    #[inline(always)]
    fn add_defined(&mut self, x: &[f64; K], sign: f64) {
        for k in 0..K {
            let x = sign * x[k];
            let s = self.sum[k];
            let t = s + x;
            let z = t - s;
            self.compensation[k] += (s - (t - z)) + (x - z);
            self.sum[k] = t;
        }
    }

    /// Add `sign · x` lane by lane; `sign` is ±1.
    #[inline(always)]
    fn add(&mut self, x: &[f64; K], sign: f64) {
        for k in 0..K {
            let nan = x[k].is_nan();
            self.undefined[k] += if nan { sign } else { 0.0 };
            let x = if nan { 0.0 } else { sign * x[k] };
            let s = self.sum[k];
            let t = s + x;
            let z = t - s;
            self.compensation[k] += (s - (t - z)) + (x - z);
            self.sum[k] = t;
        }
    }
}

/// The sliding window means of `grid_values` (on the grid of `first_index`, spacing h) with
/// `settings`, into `out`.
///
/// The grid is cut into blocks of g = gcd(m_w, m_step) points aligned at whole multiples of g;
/// each window is m_w/g whole blocks plus its end point, and the sum over the blocks slides by
/// m_step/g blocks per window as a compensated running sum.
pub fn sliding_means(
    grid_values: &[f64],
    first_index: i64,
    settings: &WindowSettings,
    out: &mut Windowed,
) {
    let layout = BlockLayout::new(first_index, grid_values.len(), settings);
    let mut sums = vec![[0.0; 1]; layout.blocks];
    let mut firsts = vec![[f64::NAN; 1]; layout.blocks];
    let (mut block, mut offset) = layout.locate(first_index);
    for &v in grid_values {
        if offset == 0 {
            firsts[block][0] = v;
        }
        sums[block][0] += v;
        offset += 1;
        if offset == layout.size {
            offset = 0;
            block += 1;
        }
    }
    layout.window_means(&sums, &firsts, settings, &mut out.means);
    layout.centres(settings, &mut out.centres);
}

/// Blocks of g grid points, aligned at absolute grid indices that are multiples of g.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BlockLayout {
    /// g [grid points].
    pub(crate) size: usize,
    /// Absolute block index of local block 0.
    first_block: i64,
    /// Number of blocks touched by the grid.
    pub(crate) blocks: usize,
    first_index: i64,
    last_index: i64,
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl BlockLayout {
    pub(crate) fn new(first_index: i64, len: usize, settings: &WindowSettings) -> Self {
        let size = gcd(settings.length_points, settings.step_points).max(1);
        let g = size as i64;
        let last_index = first_index + len as i64 - 1;
        let first_block = first_index.div_euclid(g);
        let blocks = if len == 0 {
            0
        } else {
            (last_index.div_euclid(g) - first_block + 1) as usize
        };
        Self {
            size,
            first_block,
            blocks,
            first_index,
            last_index,
        }
    }

    /// Local block and offset in it of absolute grid index `abs`.
    pub(crate) fn locate(&self, abs: i64) -> (usize, usize) {
        let g = self.size as i64;
        (
            (abs.div_euclid(g) - self.first_block) as usize,
            abs.rem_euclid(g) as usize,
        )
    }

    /// The windows over the grid: the absolute grid index of the first window's start (a whole
    /// multiple of the step, at or after the first grid point) and the number of windows;
    /// `None` if no whole window fits.
    pub(crate) fn window_range(&self, settings: &WindowSettings) -> Option<(i64, usize)> {
        let (mw, ms) = (settings.length_points as i64, settings.step_points as i64);
        let mut start = self.first_index.div_euclid(ms) * ms;
        if start < self.first_index {
            start += ms;
        }
        if self.blocks == 0 || start + mw > self.last_index {
            return None;
        }
        let count = ((self.last_index - mw - start) / ms + 1) as usize;
        Some((start, count))
    }

    /// The window centres s_k = (a_k + m_w/2)·h [m], into `out` (cleared).
    pub(crate) fn centres(&self, settings: &WindowSettings, out: &mut Vec<f64>) {
        out.clear();
        let (mw, ms) = (settings.length_points as i64, settings.step_points as i64);
        let h = settings.grid;
        if let Some((first, count)) = self.window_range(settings) {
            out.extend((0..count as i64).map(|i| ((first + i * ms) as f64 + mw as f64 / 2.0) * h));
        }
    }

    /// The window means of K quantities at once from block sums and block first values, into
    /// `means` (resized to K·count, quantity by quantity): window i's quantity k is
    /// `means[k·count + i]`, NaN where the window holds an undefined value. Returns the number
    /// of windows, count.
    pub(crate) fn window_means<const K: usize>(
        &self,
        sums: &[[f64; K]],
        firsts: &[[f64; K]],
        settings: &WindowSettings,
        means: &mut Vec<f64>,
    ) -> usize {
        let Some((start, count)) = self.window_range(settings) else {
            means.clear();
            return 0;
        };
        if means.len() != K * count {
            means.clear();
            means.resize(K * count, 0.0);
        }
        let (b, _) = self.locate(start);
        // Undefined block sums are rare (a lifted wheel's Y/Q): without any, the sums run
        // without the bookkeeping; the results are the same.
        let defined = sums.iter().all(|block| block.iter().all(|v| !v.is_nan()));
        if defined {
            self.slide::<K, true>(sums, firsts, settings, b, count, means);
        } else {
            self.slide::<K, false>(sums, firsts, settings, b, count, means);
        }
        count
    }

    /// The sliding loop of [`window_means`](Self::window_means) from block `b`; `DEFINED`: no
    /// block sum is NaN.
    #[inline(always)]
    fn slide<const K: usize, const DEFINED: bool>(
        &self,
        sums: &[[f64; K]],
        firsts: &[[f64; K]],
        settings: &WindowSettings,
        mut b: usize,
        count: usize,
        means: &mut [f64],
    ) {
        let mw = settings.length_points as f64;
        let per_window = settings.length_points / self.size;
        let per_step = settings.step_points / self.size;
        let mut running = CompensatedSums::<K>::new();
        let add = |running: &mut CompensatedSums<K>, block: &[f64; K], sign: f64| {
            if DEFINED {
                running.add_defined(block, sign);
            } else {
                running.add(block, sign);
            }
        };
        for block in &sums[b..b + per_window] {
            add(&mut running, block, 1.0);
        }
        for window in 0..count {
            if window > 0 {
                for block in &sums[b..b + per_step] {
                    add(&mut running, block, -1.0);
                }
                for block in &sums[b + per_window..b + per_window + per_step] {
                    add(&mut running, block, 1.0);
                }
                b += per_step;
            }
            let (f_start, f_end) = (&firsts[b], &firsts[b + per_window]);
            let mut values = [0.0; K];
            for k in 0..K {
                let total = running.sum[k] + running.compensation[k];
                values[k] = (total + 0.5 * (f_end[k] - f_start[k])) / mw;
            }
            if !DEFINED {
                for (v, u) in values.iter_mut().zip(running.undefined) {
                    if u > 0.5 {
                        *v = f64::NAN;
                    }
                }
            }
            for (k, v) in values.into_iter().enumerate() {
                means[k * count + window] = v;
            }
        }
    }
}

/// [`CriteriaError::NotIncreasing`] unless `values` increases strictly.
pub(crate) fn check_increasing(axis: &'static str, values: &[f64]) -> Result<()> {
    for (row, pair) in values.windows(2).enumerate() {
        // NaN compares false, so it is rejected too.
        if pair[1].partial_cmp(&pair[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(CriteriaError::NotIncreasing {
                axis,
                row: row + 1,
                value: pair[1],
                previous: pair[0],
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Means of linear functions over windows of 40 grid values: a few dozen roundings of values
    /// of order 10–100.
    const LINEAR: f64 = 1e-11;

    fn windows(distance: &[f64], values: &[f64], settings: &WindowSettings) -> Windowed {
        let r = Resampler::new(distance, settings.grid()).unwrap();
        let mut g = Vec::new();
        r.resample_into(values, &mut g);
        let mut w = Windowed::default();
        sliding_means(&g, r.first_index(), settings, &mut w);
        w
    }

    /// The mean of a ramp over a window is the ramp at the window's centre, at any sampling.
    #[test]
    fn ramp_mean_is_the_value_at_the_centre() {
        let settings = WindowSettings::default();
        for spacing in [0.0123, 0.05, 0.137] {
            let distance: Vec<f64> = (0..2000).map(|i| 3.3 + spacing * f64::from(i)).collect();
            let values: Vec<f64> = distance.iter().map(|s| 0.25 * s + 1.0).collect();
            let w = windows(&distance, &values, &settings);
            assert!(!w.centres.is_empty());
            for (c, m) in w.centres.iter().zip(&w.means) {
                assert!((m - (0.25 * c + 1.0)).abs() <= LINEAR, "spacing {spacing}");
                // Centres on whole multiples of the step plus half a window.
                let k = (c - 1.0) / 0.5;
                assert!((k - k.round()).abs() < 1e-9);
            }
        }
    }

    /// A unit step at 10.3 m, resolved by the samples (one at 10.3 m, one just before): the
    /// window [9.5, 11.5] has 1.2 m of its 2 m above the step, and the 0.05 m grid's interpolant
    /// rises over the one interval [10.25, 10.3], adding h/2 = 0.025 m: (1.2 + 0.025)/2 = 0.6125.
    #[test]
    fn step_through_the_window() {
        let mut distance: Vec<f64> = (0..=400).map(|i| 0.05 * f64::from(i)).collect();
        distance.insert(206, 10.3 - 1e-9);
        distance.sort_by(f64::total_cmp);
        distance.dedup();
        let values: Vec<f64> = distance
            .iter()
            .map(|&s| if s >= 10.3 - 1e-12 { 1.0 } else { 0.0 })
            .collect();
        let w = windows(&distance, &values, &WindowSettings::default());
        let k = w
            .centres
            .iter()
            .position(|c| (c - 10.5).abs() < 1e-9)
            .unwrap();
        assert!((w.means[k] - 0.6125).abs() < LINEAR, "{}", w.means[k]);
    }

    #[test]
    fn nan_marks_only_the_windows_it_is_in() {
        let distance: Vec<f64> = (0..=400).map(|i| 0.05 * f64::from(i)).collect();
        let mut values = vec![1.0; distance.len()];
        values[200] = f64::NAN; // 10 m
        let w = windows(&distance, &values, &WindowSettings::default());
        for (c, m) in w.centres.iter().zip(&w.means) {
            if (c - 10.0).abs() <= 1.0 + 0.05 {
                assert!(m.is_nan(), "centre {c}");
            } else {
                assert!((m - 1.0).abs() < 1e-12, "centre {c}: {m}");
            }
        }
    }

    #[test]
    fn bad_settings_and_axes_are_errors() {
        assert!(matches!(
            WindowSettings::new(0.05, 2.0, 0.33),
            Err(CriteriaError::NotGridMultiple { .. })
        ));
        assert!(matches!(
            WindowSettings::new(0.0, 2.0, 0.5),
            Err(CriteriaError::NonPositive { .. })
        ));
        assert!(matches!(
            Resampler::new(&[0.0, 1.0, 1.0, 2.0], 0.05),
            Err(CriteriaError::NotIncreasing { row: 2, .. })
        ));
    }
}
