//! The EN 14363 processing chain and the assessment against limits.
//!
//! ```text
//! Y, Q per wheel ─ low-pass (Butterworth N, fc; zero phase) ─► Y_f, Q_f
//!   Y/Q     = s·Y_f/Q_f         per sample, s = +1 left, −1 right (field side)   freight paper §3.1
//!   ΔQ/Q0   = (Q0 − Q_f)/Q0     per sample                                       eq. (3)
//!   ΣY      = Y_f,L + Y_f,R     per wheelset, track axis                         EN 14363
//!   Q       = Q_f
//! ─ resample on the distance grid, 2 m means every 0.5 m ─ statistics over the section ─ limits
//! ```
//! Y/Q is formed sample by sample and then averaged (the mean of the ratio, not the ratio of the
//! means). Where Q_f ≤ 0 the wheel has lifted: Y/Q is undefined there (the windows holding such a
//! sample are left out of the statistics and counted), ΔQ/Q0 is taken as 1 (the whole static
//! load is lost), and each run of lifted samples is one lift event.
//!
//! Checks: Y/Q's 99.85 % percentile against (Y/Q)lim; |ΣY| (the larger of |p99.85| and |p0.15|,
//! the track can be pushed either way) against (ΣY)lim with P0 = Q0,L + Q0,R; ΔQ/Q0's 99.85 %
//! percentile against a user limit if one is given (EN 14363 sets none for running).
//!
//! ## References
//! - EN 14363 (running safety: filtering, 2 m sliding mean, 99.85 % percentile, limits).
//! - Freight derailment study, §3.1–3.3, eq. (2)–(3).

use crate::error::{CriteriaError, Result};
use crate::filter::{Butterworth, FilterMode, block_samples};
use crate::input::{Run, Side, WheelChannels, WheelId};
use crate::limits::{Limit, VehicleKind, sum_y_limit, y_over_q_limit};
use crate::stats::{QuantileMethod, SectionStatistics};
use crate::window::{BlockLayout, Resampler, WindowSettings, Windowed};

/// Default filter order N [-] (EN 14363's 4th-order Butterworth).
pub const DEFAULT_ORDER: usize = 4;
/// Default cut-off fc [Hz] (EN 14363; freight paper §3.3: "a cut-off frequency of 20 Hz").
pub const DEFAULT_CUTOFF: f64 = 20.0;

/// Source of a limit the user supplies (e.g. Nadal's, from `raildyn-contact`).
pub const USER_SOURCE: &str = "user-supplied";

/// Processing and assessment settings. [`Default`] is the freight derailment paper's processing:
/// 4th-order 20 Hz zero-phase low-pass, 2 m windows every 0.5 m on a 0.05 m grid, type-7
/// percentiles over the whole run, (Y/Q)lim = 0.8, a wagon's (ΣY)lim.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Butterworth order N [-].
    pub order: usize,
    /// Cut-off fc [Hz].
    pub cutoff: f64,
    /// Zero-phase (default) or causal filtering.
    pub mode: FilterMode,
    /// Resampling grid, window length and step.
    pub window: WindowSettings,
    /// Section `(from, to)` [m] the statistics are taken over (window centres inside it);
    /// `None`: every window of the run.
    pub section: Option<(f64, f64)>,
    /// Quantile estimator.
    pub quantile: QuantileMethod,
    /// Vehicle kind, for α of (ΣY)lim.
    pub vehicle_kind: VehicleKind,
    /// (Y/Q)lim; by default EN 14363's 0.8 (R ≥ 250 m).
    pub y_over_q_limit: Limit,
    /// Optional limit on ΔQ/Q0 [-] (EN 14363 sets none for running).
    pub delta_q_limit: Option<Limit>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            order: DEFAULT_ORDER,
            cutoff: DEFAULT_CUTOFF,
            mode: FilterMode::ZeroPhase,
            window: WindowSettings::default(),
            section: None,
            quantile: QuantileMethod::Linear,
            vehicle_kind: VehicleKind::Wagon,
            y_over_q_limit: Limit::en14363_y_over_q(),
            delta_q_limit: None,
        }
    }
}

impl Limit {
    /// EN 14363's (Y/Q)lim = 0.8 (R ≥ 250 m; see [`y_over_q_limit`]).
    pub fn en14363_y_over_q() -> Self {
        // R = ∞ is inside the limit's domain, so this cannot fail.
        y_over_q_limit(f64::INFINITY).unwrap_or_else(|_| Self::with_source(0.8, USER_SOURCE))
    }

    /// A limit the user supplies (a Nadal value, a project's ΔQ/Q0 limit), named
    /// [`USER_SOURCE`].
    ///
    /// # Errors
    /// [`CriteriaError::NonFinite`] for NaN or infinite values.
    pub fn user(value: f64) -> Result<Self> {
        Self::user_with_source(value, USER_SOURCE)
    }

    /// A limit computed elsewhere, with the rule it comes from, e.g. Nadal's (Y/Q)lim from
    /// `raildyn-contact` (composed by the command line, so that this crate stays a leaf).
    ///
    /// # Errors
    /// [`CriteriaError::NonFinite`] for NaN or infinite values.
    ///
    /// # Examples
    /// ```
    /// use raildyn_criteria::Limit;
    ///
    /// let nadal = Limit::user_with_source(1.2, "Nadal, freight paper eq. (2)")?;
    /// assert!(nadal.source().starts_with("Nadal"));
    /// # Ok::<(), raildyn_criteria::CriteriaError>(())
    /// ```
    pub fn user_with_source(value: f64, source: &'static str) -> Result<Self> {
        if !value.is_finite() {
            return Err(CriteriaError::NonFinite {
                name: "user-supplied limit",
                value,
            });
        }
        Ok(Self::with_source(value, source))
    }
}

/// The windowed series of one wheel, against distance.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelSeries {
    /// The wheel.
    pub wheel: WheelId,
    /// Static wheel load Q0 [N].
    pub static_load: f64,
    /// 2 m means of Y/Q [-] (NaN where the wheel lifted).
    pub y_over_q: Windowed,
    /// 2 m means of ΔQ/Q0 [-].
    pub delta_q_over_q0: Windowed,
    /// 2 m means of Q [N].
    pub q: Windowed,
    /// Lift events: runs of consecutive samples with Q_f ≤ 0.
    pub lift_events: usize,
    /// Samples with Q_f ≤ 0.
    pub lifted_samples: usize,
}

/// The windowed ΣY of one wheelset.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsetSeries {
    /// Wheelset number.
    pub wheelset: u8,
    /// Static wheelset load P0 = Q0,L + Q0,R [N].
    pub static_load: f64,
    /// 2 m means of ΣY [N].
    pub sum_y: Windowed,
}

/// Every windowed quantity of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Processed {
    /// The filter used.
    pub filter: Butterworth,
    /// Per wheel, sorted.
    pub wheels: Vec<WheelSeries>,
    /// Per wheelset, sorted.
    pub wheelsets: Vec<WheelsetSeries>,
}

/// Reusable storage of the chain: the forward-filtered signal of one wheelset, the block
/// scratch of the backward pass, the resampling table, the window blocks and means, and the
/// statistics' samples. Processing many runs with one
/// workspace avoids reallocating (and the operating system re-zeroing) hundreds of megabytes per
/// run.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    buffer: Vec<[f64; 4]>,
    resampler: Option<Resampler>,
    sums: Vec<[f64; LANES]>,
    firsts: Vec<[f64; LANES]>,
    /// The quantities at the samples of one block.
    at_samples: Vec<[f64; LANES]>,
    /// One block of the backward pass's output.
    scratch: Vec<[f64; 4]>,
    /// The window means of one wheelset, quantity by quantity.
    means: Vec<f64>,
    /// The window centres [m].
    centres: Vec<f64>,
    /// The defined means of one quantity in the section.
    values: Vec<f64>,
    /// Selection scratch of the statistics.
    candidates: Vec<f64>,
}

impl Workspace {
    /// An empty workspace; it grows to the largest run it processes.
    pub fn new() -> Self {
        Self::default()
    }
}

/// Quantities per wheelset: Y/Q (L, R), ΔQ/Q0 (L, R), Q (L, R), ΣY.
const QUANTITIES: usize = 7;

/// Lanes of a quantity vector: the seven quantities and one unused lane, so that the vector is
/// four 128-bit registers.
const LANES: usize = 8;

/// A wheelset's four force channels in lane order: Y_L, Q_L, Y_R, Q_R [N].
fn wheelset_channels<'a>(left: &'a WheelChannels, right: &'a WheelChannels) -> [&'a [f64]; 4] {
    [
        &left.lateral,
        &left.vertical,
        &right.lateral,
        &right.vertical,
    ]
}

/// The seven quantities at one sample `[Y_L, Q_L, Y_R, Q_R]` (filtered), in lanes 0–6.
#[inline(always)]
fn quantities(v: [f64; 4], q0: [f64; 2]) -> [f64; LANES] {
    let [yl, ql, yr, qr] = v;
    let lateral = [yl, -yr];
    let vertical = [ql, qr];
    // Both wheels' divisions side by side (one packed division each); the values for Q ≤ 0 are
    // computed and then replaced.
    let ratio: [f64; 2] = std::array::from_fn(|i| {
        let r = lateral[i] / vertical[i];
        if vertical[i] > 0.0 { r } else { f64::NAN }
    });
    let unloading: [f64; 2] = std::array::from_fn(|i| {
        let u = (q0[i] - vertical[i]) / q0[i];
        if vertical[i] > 0.0 { u } else { 1.0 }
    });
    [
        ratio[0],
        ratio[1],
        unloading[0],
        unloading[1],
        ql,
        qr,
        yl + yr,
        0.0,
    ]
}

/// Filter, form the quantities and take their window means (the chain up to the statistics).
///
/// # Errors
/// Filter design errors ([`CriteriaError::InvalidFilterOrder`],
/// [`CriteriaError::CutoffAboveNyquist`], …) and [`CriteriaError::SignalTooShort`].
pub fn process(run: &Run, settings: &Settings) -> Result<Processed> {
    process_with(&mut Workspace::new(), run, settings)
}

/// [`process`] with reusable storage.
///
/// # How it streams
/// Per wheelset the four channels are filtered together in interleaved lanes. The forward pass
/// reads the channels (and their odd extensions) block by block into the filtered buffer; the
/// backward pass runs block by block from the end into a block-sized scratch, and while a block
/// is still in cache its seven quantities are formed at the samples, interpolated at the grid
/// points and added into blocks of g grid points (g = gcd of the window and step lengths in grid
/// points). The windows are then summed from those blocks, all seven quantities at once.
/// Numerically this is the chain of the module documentation; only the order of additions
/// differs.
///
/// # Errors
/// As [`process`].
pub fn process_with(
    workspace: &mut Workspace,
    run: &Run,
    settings: &Settings,
) -> Result<Processed> {
    let chain = Chain::prepare(workspace, run, settings)?;
    let mut wheels = Vec::new();
    let mut wheelsets = Vec::new();
    chain.run(workspace, run, settings, |pair, centres, _| {
        let mut series: [Windowed; QUANTITIES] = std::array::from_fn(|k| Windowed {
            centres: centres.to_vec(),
            means: pair.lane(k).to_vec(),
        });
        let sum_y = std::mem::take(&mut series[SUM_Y]);
        for (side, wheel) in [pair.left, pair.right].into_iter().enumerate() {
            wheels.push(WheelSeries {
                wheel: wheel.wheel,
                static_load: wheel.static_load,
                y_over_q: std::mem::take(&mut series[Y_OVER_Q + side]),
                delta_q_over_q0: std::mem::take(&mut series[DELTA_Q + side]),
                q: std::mem::take(&mut series[VERTICAL + side]),
                lift_events: pair.lifts[side].events,
                lifted_samples: pair.lifts[side].samples,
            });
        }
        wheelsets.push(WheelsetSeries {
            wheelset: pair.left.wheel.wheelset,
            static_load: pair.left.static_load + pair.right.static_load,
            sum_y,
        });
        Ok(())
    })?;
    Ok(Processed {
        filter: chain.filter,
        wheels,
        wheelsets,
    })
}

/// The filtered quantities of one wheel at every sample, before the distance windows: what the
/// 2 m means average, for drawing against [`Sampling::distance`](crate::Sampling::distance).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelSamples {
    /// The wheel.
    pub wheel: WheelId,
    /// Y/Q [-] from the filtered Y and Q, sample by sample (field-side sign; NaN where Q_f ≤ 0).
    pub y_over_q: Vec<f64>,
    /// ΔQ/Q0 = (Q0 − Q_f)/Q0 [-], sample by sample (1 where Q_f ≤ 0).
    pub delta_q_over_q0: Vec<f64>,
}

/// The filtered Y/Q and ΔQ/Q0 of every wheel at every sample, with the filter and formulas of
/// the chain ([`process`] averages exactly these values over the windows), in the order of
/// [`Run::wheels`].
///
/// # Errors
/// As [`process`].
///
/// # Examples
/// ```
/// use raildyn_criteria::{Run, Sampling, Settings, WheelChannels, WheelId, filtered_samples};
///
/// let n = 2_000;
/// let sampling = Sampling::time_at_speed(n, 1000.0, 20.0, 0.0)?;
/// let wheel = |name: &str| -> Result<WheelChannels, raildyn_criteria::CriteriaError> {
///     Ok(WheelChannels {
///         wheel: WheelId::parse(name)?,
///         lateral: vec![15e3; n],
///         vertical: vec![60e3; n],
///         static_load: 60e3,
///     })
/// };
/// let run = Run::new(sampling, vec![wheel("1L")?, wheel("1R")?])?;
/// let samples = filtered_samples(&run, &Settings::default())?;
/// assert_eq!(samples[0].y_over_q.len(), n);
/// assert!((samples[0].y_over_q[500] - 0.25).abs() < 1e-12);
/// assert!((samples[1].y_over_q[500] + 0.25).abs() < 1e-12);
/// # Ok::<(), raildyn_criteria::CriteriaError>(())
/// ```
pub fn filtered_samples(run: &Run, settings: &Settings) -> Result<Vec<WheelSamples>> {
    let filter = Butterworth::new(
        settings.order,
        settings.cutoff,
        run.sampling().sample_rate(),
    )?;
    let n = run.sampling().len();
    let mut out = Vec::with_capacity(run.wheels().len());
    for pair in run.wheels().chunks_exact(2) {
        let (left, right) = (&pair[0], &pair[1]);
        let channels = wheelset_channels(left, right);
        let mut filtered: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
        filter.apply_lanes(channels, &mut filtered, settings.mode)?;
        let q0 = [left.static_load, right.static_load];
        let at: Vec<[f64; LANES]> = (0..n)
            .map(|i| quantities(std::array::from_fn(|l| filtered[l][i]), q0))
            .collect();
        for (side, wheel) in [left, right].into_iter().enumerate() {
            out.push(WheelSamples {
                wheel: wheel.wheel,
                y_over_q: at.iter().map(|v| v[Y_OVER_Q + side]).collect(),
                delta_q_over_q0: at.iter().map(|v| v[DELTA_Q + side]).collect(),
            });
        }
    }
    Ok(out)
}

/// Lane of the left wheel's Y/Q in a quantity vector (the right wheel's is the next).
const Y_OVER_Q: usize = 0;
/// Lane of the left wheel's ΔQ/Q0 (the right wheel's is the next).
const DELTA_Q: usize = 2;
/// Lane of the left wheel's Q (the right wheel's is the next).
const VERTICAL: usize = 4;
/// Lane of the wheelset's ΣY.
const SUM_Y: usize = 6;

/// The window means of one wheelset as the chain produces them.
struct PairWindows<'a> {
    left: &'a WheelChannels,
    right: &'a WheelChannels,
    lifts: [Lifts; 2],
    /// Window i's quantity k ([`Y_OVER_Q`], [`DELTA_Q`], [`VERTICAL`], [`SUM_Y`]) is
    /// `means[k·windows + i]`.
    means: &'a [f64],
    /// Number of windows.
    windows: usize,
}

impl PairWindows<'_> {
    /// The window means of quantity k.
    fn lane(&self, k: usize) -> &[f64] {
        &self.means[k * self.windows..(k + 1) * self.windows]
    }
}

/// The checked set-up of the chain for one run: the filter, the grid's blocks and the window
/// centres (in the workspace).
struct Chain {
    filter: Butterworth,
    layout: BlockLayout,
}

impl Chain {
    /// Design the filter, check the length, build the resampling table and the window centres.
    fn prepare(workspace: &mut Workspace, run: &Run, settings: &Settings) -> Result<Self> {
        let filter = Butterworth::new(
            settings.order,
            settings.cutoff,
            run.sampling().sample_rate(),
        )?;
        let n = run.sampling().len();
        let needed = match settings.mode {
            FilterMode::ZeroPhase => filter.padding() + 1,
            FilterMode::Causal => 1,
        };
        if n < needed.max(2) {
            return Err(CriteriaError::SignalTooShort {
                samples: n,
                needed: needed.max(2),
            });
        }
        let distance = run.sampling().distance();
        let resampler = match workspace.resampler.take() {
            Some(mut r) => {
                r.rebuild(distance, settings.window.grid())?;
                r
            }
            None => Resampler::new(distance, settings.window.grid())?,
        };
        let layout = BlockLayout::new(resampler.first_index(), resampler.len(), &settings.window);
        layout.centres(&settings.window, &mut workspace.centres);
        workspace.resampler = Some(resampler);
        Ok(Self { filter, layout })
    }

    /// Run the chain wheelset by wheelset, handing each wheelset's window means, the window
    /// centres and the statistics' scratch (values, candidates) to `each`.
    fn run(
        &self,
        workspace: &mut Workspace,
        run: &Run,
        settings: &Settings,
        mut each: impl FnMut(PairWindows<'_>, &[f64], &mut StatisticsScratch<'_>) -> Result<()>,
    ) -> Result<()> {
        let Workspace {
            buffer,
            resampler,
            sums,
            firsts,
            at_samples,
            scratch,
            means,
            centres,
            values,
            candidates,
        } = workspace;
        let Some(resampler) = resampler.as_ref() else {
            return Ok(());
        };
        let filter = &self.filter;
        let layout = self.layout;
        let n = run.sampling().len();
        let pad = match settings.mode {
            FilterMode::ZeroPhase => filter.padding(),
            FilterMode::Causal => 0,
        };
        let m = n + 2 * pad;
        let block = block_samples::<4>();
        // Wheels are sorted with complete wheelsets: pairs (L, R).
        for pair in run.wheels().chunks_exact(2) {
            let (left, right) = (&pair[0], &pair[1]);
            let channels = wheelset_channels(left, right);
            // Extended sample e (scipy odd extension): 2·x0 − x[pad − e], x[e − pad], 2·x_{n−1} − ….
            let extended = |e: usize| -> [f64; 4] {
                std::array::from_fn(|l| {
                    let x = channels[l];
                    if e < pad {
                        2.0 * x[0] - x[pad - e]
                    } else if e < pad + n {
                        x[e - pad]
                    } else {
                        2.0 * x[n - 1] - x[n - 2 - (e - pad - n)]
                    }
                })
            };
            buffer.resize(m, [0.0; 4]);
            let mut state = filter.initial_state(extended(0));
            for c0 in (0..m).step_by(block) {
                let c1 = (c0 + block).min(m);
                let chunk = &mut buffer[c0..c1];
                if c0 >= pad && c1 <= pad + n {
                    // Inside the data: the filter reads the four channels directly.
                    let inputs = channels.map(|x| &x[c0 - pad..c1 - pad]);
                    filter.run_chunk_from(&mut state, inputs, chunk);
                } else {
                    for (e, v) in (c0..c1).zip(chunk.iter_mut()) {
                        *v = extended(e);
                    }
                    filter.run_chunk(&mut state, chunk, false);
                }
            }
            sums.clear();
            sums.resize(layout.blocks, [0.0; LANES]);
            firsts.clear();
            firsts.resize(layout.blocks, [f64::NAN; LANES]);
            let q0 = [left.static_load, right.static_load];
            let mut lifts = [Lifts::default(); 2];
            // Consume samples [lo, hi): `block_samples[i]` is the final value of sample lo + i, for
            // samples lo ..= hi (sample hi, where it exists, is the next block's first).
            let mut consume = |block_samples: &[[f64; 4]], lo: usize, hi: usize| {
                let own = &block_samples[..hi - lo];
                // The quantities at samples lo ..= hi (each once), then at the grid points.
                // The same pass notes whether any Q ≤ 0 (lift is rare, and the loop is bound by
                // its divisions, so the test costs nothing).
                let mut suspect = false;
                at_samples.clear();
                at_samples.extend(block_samples.iter().map(|&v| {
                    suspect |= (v[1] <= 0.0) | (v[3] <= 0.0);
                    quantities(v, q0)
                }));
                // Lifted samples, and lift events counted at the last sample of each run of
                // lifted samples.
                if suspect {
                    for (side, lift) in lifts.iter_mut().enumerate() {
                        for (i, here) in own.iter().enumerate() {
                            let next = block_samples.get(i + 1).copied().unwrap_or([1.0; 4]);
                            let lifted = here[2 * side + 1] <= 0.0;
                            lift.samples += usize::from(lifted);
                            lift.events += usize::from(lifted && next[2 * side + 1] > 0.0);
                        }
                    }
                }
                let g_lo = resampler.interval.partition_point(|&j| (j as usize) < lo);
                let g_hi = resampler.interval.partition_point(|&j| (j as usize) < hi);
                if g_lo == g_hi {
                    return;
                }
                let (mut b, mut offset) = layout.locate(resampler.first_index() + g_lo as i64);
                let mut sum = [0.0; LANES];
                let grid = resampler.interval[g_lo..g_hi]
                    .iter()
                    .zip(&resampler.weight[g_lo..g_hi]);
                for (&j, &w) in grid {
                    let j = j as usize - lo;
                    let (a, c) = (at_samples[j], at_samples[j + 1]);
                    let values: [f64; LANES] = std::array::from_fn(|k| a[k] + w * (c[k] - a[k]));
                    if offset == 0 {
                        firsts[b] = values;
                    }
                    for (s, v) in sum.iter_mut().zip(values) {
                        *s += v;
                    }
                    offset += 1;
                    if offset == layout.size {
                        for (s, v) in sums[b].iter_mut().zip(sum) {
                            *s += v;
                        }
                        sum = [0.0; LANES];
                        offset = 0;
                        b += 1;
                    }
                }
                if offset != 0 {
                    for (s, v) in sums[b].iter_mut().zip(sum) {
                        *s += v;
                    }
                }
            };
            match settings.mode {
                FilterMode::Causal => {
                    for lo in (0..n).step_by(block) {
                        let hi = (lo + block).min(n);
                        consume(&buffer[lo..(hi + 1).min(n)], lo, hi);
                    }
                }
                FilterMode::ZeroPhase => {
                    // Backward block by block from the end, into a block-sized scratch (the big
                    // buffer is only read, so its cache lines are never written back), one more
                    // slot holding the first output of the block after.
                    scratch.clear();
                    scratch.resize(block + 1, [0.0; 4]);
                    let mut state = filter.initial_state(buffer[m - 1]);
                    let mut c1 = m;
                    while c1 > 0 {
                        let c0 = c1.saturating_sub(block);
                        let len = c1 - c0;
                        let carry = scratch[0];
                        filter.run_chunk_into(&mut state, &buffer[c0..c1], &mut scratch[..len]);
                        scratch[len] = carry;
                        // Samples whose extended index is in [c0, c1), clipped to the data.
                        let lo = c0.saturating_sub(pad).min(n);
                        let hi = c1.saturating_sub(pad).min(n);
                        if lo < hi {
                            let end = (hi + 1).min(n);
                            consume(&scratch[lo + pad - c0..end + pad - c0], lo, hi);
                        }
                        c1 = c0;
                    }
                }
            }
            let windows = layout.window_means(sums, firsts, &settings.window, means);
            debug_assert_eq!(right.wheel.side, Side::Right);
            let windows = PairWindows {
                left,
                right,
                lifts,
                means,
                windows,
            };
            let mut statistics = StatisticsScratch {
                values: &mut *values,
                candidates: &mut *candidates,
            };
            each(windows, centres, &mut statistics)?;
        }
        Ok(())
    }
}

/// The statistics' reusable samples.
struct StatisticsScratch<'a> {
    values: &'a mut Vec<f64>,
    candidates: &'a mut Vec<f64>,
}

/// Lift counts of one wheel.
#[derive(Debug, Clone, Copy, Default)]
struct Lifts {
    events: usize,
    samples: usize,
}

/// A quantity's statistics, its limit and the verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessed {
    /// Statistics of the 2 m means over the section.
    pub statistics: SectionStatistics,
    /// The value compared with the limit, in the quantity's unit (p99.85, or max |p| for ΣY).
    pub value: f64,
    /// The limit, if the quantity has one.
    pub limit: Option<Limit>,
    /// limit − value, in the quantity's unit; `None` without a limit.
    pub margin: Option<f64>,
    /// value ≤ limit; `None` without a limit.
    pub passed: Option<bool>,
    /// Windows in the section left out because they hold an undefined value (wheel lift).
    pub excluded_windows: usize,
}

/// The assessment of one wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelAssessment {
    /// The wheel.
    pub wheel: WheelId,
    /// Static wheel load Q0 [N].
    pub static_load: f64,
    /// Y/Q [-] against (Y/Q)lim.
    pub y_over_q: Assessed,
    /// ΔQ/Q0 [-], against the user limit if any.
    pub delta_q_over_q0: Assessed,
    /// Q [N] statistics (no limit here).
    pub q: Assessed,
    /// Lift events in the whole run.
    pub lift_events: usize,
    /// Lifted samples in the whole run.
    pub lifted_samples: usize,
}

/// The assessment of one wheelset.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsetAssessment {
    /// Wheelset number.
    pub wheelset: u8,
    /// Static wheelset load P0 [N].
    pub static_load: f64,
    /// ΣY [N] against (ΣY)lim.
    pub sum_y: Assessed,
}

/// The result of [`assess`].
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// The section actually assessed `(from, to)` [m].
    pub section: (f64, f64),
    /// Windows whose centre lies in the section.
    pub windows: usize,
    /// Per wheel, sorted.
    pub wheels: Vec<WheelAssessment>,
    /// Per wheelset, sorted.
    pub wheelsets: Vec<WheelsetAssessment>,
    /// Whether every limit that applies is met.
    pub passed: bool,
}

/// One quantity's statistics over the window `means` of the section, its limit and the
/// verdict; windows with an undefined mean are left out and counted.
fn assessed(
    means: &[f64],
    method: QuantileMethod,
    what: &'static str,
    limit: Option<Limit>,
    two_sided: bool,
    scratch: &mut StatisticsScratch<'_>,
) -> Result<Assessed> {
    let values = &mut *scratch.values;
    values.clear();
    values.extend(means.iter().copied().filter(|v| !v.is_nan()));
    let excluded_windows = means.len() - values.len();
    if values.is_empty() {
        return Err(CriteriaError::EmptySample(what));
    }
    // Window means of finite samples are finite or NaN, and NaN ones are left out.
    let statistics = SectionStatistics::from_sample(values, method, scratch.candidates);
    let value = if two_sided {
        statistics.p99_85.abs().max(statistics.p0_15.abs())
    } else {
        statistics.p99_85
    };
    let margin = limit.map(|l| l.value() - value);
    Ok(Assessed {
        statistics,
        value,
        limit,
        margin,
        passed: margin.map(|m| m >= 0.0),
        excluded_windows,
    })
}

/// Run the chain and assess every wheel and wheelset over the section.
///
/// # Errors
/// As [`process`]; [`CriteriaError::SectionOutsideData`] for a section not inside the run's
/// window centres (or empty); [`CriteriaError::EmptySample`] if a quantity has no defined window
/// in the section (e.g. a wheel lifted throughout); [`CriteriaError::NonPositive`] from
/// (ΣY)lim.
///
/// # Examples
/// ```
/// use raildyn_criteria::{Run, Sampling, Settings, WheelChannels, WheelId, assess};
///
/// // 200 m at 72 km/h sampled at 1 kHz; the left wheel flanges with Y = 0.3·Q.
/// let n = 10_000;
/// let sampling = Sampling::time_at_speed(n, 1000.0, 20.0, 0.0)?;
/// let q: Vec<f64> = (0..n).map(|i| 60e3 + 5e3 * (f64::from(i as u32) * 0.01).sin()).collect();
/// let wheel = |name: &str, ratio: f64| -> Result<WheelChannels, raildyn_criteria::CriteriaError> {
///     Ok(WheelChannels {
///         wheel: WheelId::parse(name)?,
///         lateral: q.iter().map(|v| ratio * v).collect(),
///         vertical: q.clone(),
///         static_load: 60e3,
///     })
/// };
/// let run = Run::new(sampling, vec![wheel("1L", 0.3)?, wheel("1R", 0.1)?])?;
/// let a = assess(&run, &Settings::default())?;
/// assert!((a.wheels[0].y_over_q.statistics.p99_85 - 0.3).abs() < 1e-9);
/// // The right wheel's Y (to the left) pulls its rail inwards: Y/Q = −0.1.
/// assert!((a.wheels[1].y_over_q.statistics.p99_85 + 0.1).abs() < 1e-9);
/// assert!(a.passed);
/// # Ok::<(), raildyn_criteria::CriteriaError>(())
/// ```
pub fn assess(run: &Run, settings: &Settings) -> Result<Assessment> {
    assess_with(&mut Workspace::new(), run, settings)
}

/// [`assess`] with reusable storage (for many runs in a row).
///
/// # Errors
/// As [`assess`].
pub fn assess_with(
    workspace: &mut Workspace,
    run: &Run,
    settings: &Settings,
) -> Result<Assessment> {
    let chain = Chain::prepare(workspace, run, settings)?;
    let centres = &workspace.centres;
    let (first, last) = match (centres.first(), centres.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => {
            return Err(CriteriaError::SignalTooShort {
                samples: run.sampling().len(),
                needed: run.sampling().len() + 1,
            });
        }
    };
    let section = settings.section.unwrap_or((first, last));
    let (from, to) = section;
    if !(from < to && from >= first - 1e-9 && to <= last + 1e-9) {
        return Err(CriteriaError::SectionOutsideData {
            from,
            to,
            first,
            last,
        });
    }
    // The centres increase: the section's windows are one run of indices.
    let begin = centres.partition_point(|c| *c < from);
    let end = centres.partition_point(|c| *c <= to);
    let windows = end.saturating_sub(begin);
    if windows == 0 {
        return Err(CriteriaError::SectionOutsideData {
            from,
            to,
            first,
            last,
        });
    }
    let method = settings.quantile;
    let mut passed = true;
    let mut wheels = Vec::new();
    let mut wheelsets = Vec::new();
    chain.run(workspace, run, settings, |pair, _, scratch| {
        let section_means = |k: usize| &pair.lane(k)[begin..end];
        for (side, w) in [pair.left, pair.right].into_iter().enumerate() {
            let y_over_q = assessed(
                section_means(Y_OVER_Q + side),
                method,
                "Y/Q",
                Some(settings.y_over_q_limit),
                false,
                scratch,
            )?;
            let delta_q_over_q0 = assessed(
                section_means(DELTA_Q + side),
                method,
                "ΔQ/Q0",
                settings.delta_q_limit,
                false,
                scratch,
            )?;
            let q = assessed(
                section_means(VERTICAL + side),
                method,
                "Q",
                None,
                false,
                scratch,
            )?;
            passed &= y_over_q.passed != Some(false) && delta_q_over_q0.passed != Some(false);
            wheels.push(WheelAssessment {
                wheel: w.wheel,
                static_load: w.static_load,
                y_over_q,
                delta_q_over_q0,
                q,
                lift_events: pair.lifts[side].events,
                lifted_samples: pair.lifts[side].samples,
            });
        }
        let static_load = pair.left.static_load + pair.right.static_load;
        let limit = sum_y_limit(static_load, settings.vehicle_kind)?;
        let sum_y = assessed(
            section_means(SUM_Y),
            method,
            "ΣY",
            Some(limit),
            true,
            scratch,
        )?;
        passed &= sum_y.passed != Some(false);
        wheelsets.push(WheelsetAssessment {
            wheelset: pair.left.wheel.wheelset,
            static_load,
            sum_y,
        });
        Ok(())
    })?;
    Ok(Assessment {
        section,
        windows,
        wheels,
        wheelsets,
        passed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{Sampling, WheelChannels};

    /// Y = r·Q filtered by a linear filter stays r·Q to rounding: a ratio of O(1) from forces of
    /// O(1e5) N, after some thousand operations.
    const LINEAR_IDENTITY: f64 = 1e-10;

    /// A 4-wheel run (2 wheelsets) of `length` m at `speed` m/s sampled at `rate` Hz; Q varies in
    /// distance (a 10 m wavelength: the same signal in distance at every speed).
    fn run(speed: f64, rate: f64, length: f64, ratio: f64, lift_at: Option<f64>) -> Run {
        let n = (length / speed * rate) as usize;
        let sampling = Sampling::time_at_speed(n, rate, speed, 0.0).unwrap();
        let s = sampling.distance().to_vec();
        let q: Vec<f64> = s
            .iter()
            .map(|x| 5.0e4 + 1.0e4 * (2.0 * std::f64::consts::PI * x / 10.0).sin())
            .collect();
        let wheels = ["1L", "1R", "2L", "2R"]
            .iter()
            .map(|name| {
                let mut vertical = q.clone();
                if let (Some(at), "1R") = (lift_at, *name) {
                    for (v, x) in vertical.iter_mut().zip(&s) {
                        if (x - at).abs() < 0.5 {
                            *v = -2.0e4;
                        }
                    }
                }
                WheelChannels {
                    wheel: WheelId::parse(name).unwrap(),
                    lateral: vertical.iter().map(|v| ratio * v).collect(),
                    vertical,
                    static_load: 5.0e4,
                }
            })
            .collect();
        Run::new(sampling, wheels).unwrap()
    }

    #[test]
    fn a_constant_ratio_survives_the_chain() {
        let a = assess(&run(20.0, 1000.0, 300.0, 0.45, None), &Settings::default()).unwrap();
        for w in &a.wheels {
            let expected = 0.45 * w.wheel.field_side_sign();
            let s = w.y_over_q.statistics;
            for v in [s.p99_85, s.p0_15, s.median, s.max, s.min] {
                assert!((v - expected).abs() <= LINEAR_IDENTITY, "{}: {v}", w.wheel);
            }
            assert_eq!(w.y_over_q.passed, Some(expected <= 0.8));
        }
        // Both wheels push to the left with Y = 0.45·Q: ΣY = 0.9·Q, up to 0.9·6e4 N > (ΣY)lim.
        let limit = 0.85 * (10.0e3 + 1.0e5 / 3.0);
        assert!((a.wheelsets[0].sum_y.limit.unwrap().value() - limit).abs() < 1e-6);
        assert_eq!(a.wheelsets[0].sum_y.passed, Some(false));
        assert!(!a.passed);
    }

    /// The windows sit at fixed distances, so the statistics of a signal given in distance do not
    /// move with the speed.
    #[test]
    fn statistics_do_not_change_with_speed() {
        let settings = Settings {
            section: Some((50.0, 250.0)),
            ..Settings::default()
        };
        let slow = assess(&run(10.0, 1000.0, 300.0, 0.3, None), &settings).unwrap();
        let fast = assess(&run(33.3, 1000.0, 300.0, 0.3, None), &settings).unwrap();
        assert_eq!(slow.windows, fast.windows);
        let (a, b) = (&slow.wheels[0].q.statistics, &fast.wheels[0].q.statistics);
        // Low-pass at 20 Hz: a 10 m wavelength is 1 Hz at 10 m/s and 3.3 Hz at 33.3 m/s, |H|² ≈ 1.
        assert!((a.p99_85 - b.p99_85).abs() < 1e-3 * a.p99_85, "{a:?} {b:?}");
        assert!((a.median - b.median).abs() < 1e-3 * a.median);
    }

    #[test]
    fn lift_is_counted_not_infinite() {
        let a = assess(
            &run(20.0, 1000.0, 300.0, 0.3, Some(150.0)),
            &Settings::default(),
        )
        .unwrap();
        let w = &a.wheels[1];
        assert_eq!(w.lift_events, 1);
        assert!(w.lifted_samples > 0);
        assert!(w.y_over_q.excluded_windows > 0);
        assert!(w.y_over_q.statistics.max.is_finite());
        assert!(w.delta_q_over_q0.statistics.max <= 1.0 + 1e-12);
        assert_eq!(a.wheels[0].lift_events, 0);
    }

    #[test]
    fn section_outside_the_data_is_an_error() {
        let r = run(20.0, 1000.0, 100.0, 0.3, None);
        for section in [(50.0, 40.0), (-10.0, 50.0), (10.0, 500.0)] {
            let settings = Settings {
                section: Some(section),
                ..Settings::default()
            };
            assert!(
                matches!(
                    assess(&r, &settings),
                    Err(CriteriaError::SectionOutsideData { .. })
                ),
                "{section:?}"
            );
        }
        let settings = Settings {
            cutoff: 600.0,
            ..Settings::default()
        };
        assert!(matches!(
            assess(&r, &settings),
            Err(CriteriaError::CutoffAboveNyquist { .. })
        ));
    }
}
