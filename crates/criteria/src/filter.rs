//! Butterworth low-pass filters as second-order sections, and their causal and zero-phase
//! application, equal to `scipy.signal.butter(N, fc, fs=fs, output="sos")`, `sosfilt` and
//! `sosfiltfilt`.
//!
//! EN 14363 asks for the wheel–rail forces to be low-pass filtered at 20 Hz before Y/Q and ΔQ/Q0
//! are formed (freight derailment paper §3.3). The filter is written here rather than taken from
//! `sci-rs` (which has `butter` and `sosfiltfilt` but pulls a second `nalgebra` into the build):
//! the design is a few dozen lines, and owning it lets the filter run several channels in
//! interleaved lanes so that the latency-bound recursions overlap.
//!
//! # Design (scipy's algorithm, step by step)
//! ```text
//! analogue prototype   p_m = −exp(iπ·m/(2N)),  m = −N+1, −N+3, …, N−1        (buttap)
//! pre-warping          W = 2·fc/fs,  ω_a = 4·tan(π·W/2)                        (iirfilter, fs = 2)
//! low-pass scaling     p ← ω_a·p,  k = ω_a^N                                   (lp2lp_zpk)
//! bilinear transform   z_d = −1 (N times),  p_d = (4 + p)/(4 − p),
//!                      k_d = k·Re(1/Π(4 − p))                                   (bilinear_zpk)
//! sections             poles paired with their conjugates, nearest zeros, the pole closest to
//!                      the unit circle last; the gain k_d multiplies b of the first section (zpk2sos)
//! ```
//! Each section is `[b0, b1, b2, 1, a1, a2]`, H(z) = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²).
//!
//! # Filtering
//! Direct form II transposed per section (scipy `sosfilt`). Zero-phase filtering runs forward,
//! then backward over an odd extension of `3·(2·n_sections + 1 − n_first_order)` samples at each end
//! (2·x₀ − x reflected), each pass starting from the steady state of a step of the first value
//! (scipy `sosfilt_zi`); the result has the squared magnitude response |H|² and no phase shift.
//!
//! ## How it runs
//! The recursion is latency-bound, so the kernels overlap independent recursions: the channels
//! of a wheelset run in interleaved lanes (`[f64; 4]` per sample: two 128-bit registers, the
//! SSE2 baseline of x86-64), and the sections run in fused pairs, sample by sample, so that the
//! second section's recursion overlaps the first's. Every section of an even-order Butterworth
//! low-pass has the binomial numerator b0·(1 + z⁻¹)² (scipy's zeros are exactly −1), for which
//! b0·x is formed once: b1·x = 2·(b0·x) and b2·x = b0·x hold exactly, so the kernels give
//! bit for bit what the plain recursion gives (`fused_kernels_equal_the_plain_recursion`). The
//! samples are walked block by block, in cache; the chain reads its input channels directly in
//! the forward pass and writes the backward pass into a block-sized scratch.
//!
//! ## References
//! - S. Butterworth (1930), "On the theory of filter amplifiers", *Wireless Engineer* 7.
//! - A. V. Oppenheim, R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed., §7.1 (bilinear
//!   transform with pre-warping), §6.5 (transposed direct form II).
//! - F. Gustafsson (1996), "Determining the initial states in forward-backward filtering",
//!   *IEEE Trans. Signal Processing* 44(4): the steady-state initial conditions of `filtfilt`.
//! - SciPy `scipy.signal.butter`, `zpk2sos`, `sosfilt`, `sosfilt_zi`, `sosfiltfilt` (v1.x).

use crate::error::{CriteriaError, Result};
use std::f64::consts::PI;

/// One second-order section `[b0, b1, b2, a0, a1, a2]` with a0 = 1, scipy's `sos` row layout.
pub type Section = [f64; 6];

/// Largest Butterworth order accepted [-]: beyond it the sections lose accuracy at low fc/fs and
/// no running-safety filter needs more.
pub const MAX_ORDER: usize = 16;

/// Whether the filter runs once forward (causal) or forward and backward (zero phase).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FilterMode {
    /// Forward and backward with odd-extension padding (scipy `sosfiltfilt`): no phase lag,
    /// magnitude |H|². The default.
    #[default]
    ZeroPhase,
    /// Forward only, from the steady state of the first sample (scipy `sosfilt(sos, x,
    /// zi=sosfilt_zi(sos)·x[0])`): the phase lag of a real-time filter, magnitude |H|.
    Causal,
}

/// A digital Butterworth low-pass filter as second-order sections.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    cutoff: f64,
    sample_rate: f64,
    sections: Vec<Section>,
    /// Steady-state initial conditions of each section for a unit step (scipy `sosfilt_zi`).
    steady_state: Vec<[f64; 2]>,
    /// Samples of odd extension at each end for zero-phase filtering (scipy's default padlen).
    padding: usize,
}

/// A complex number, the few operations the design needs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    /// Smith's algorithm, as numpy divides complex numbers.
    fn div(self, o: Self) -> Self {
        if o.re.abs() >= o.im.abs() {
            let ratio = o.im / o.re;
            let denom = o.re + o.im * ratio;
            Self::new(
                (self.re + self.im * ratio) / denom,
                (self.im - self.re * ratio) / denom,
            )
        } else {
            let ratio = o.re / o.im;
            let denom = o.re * ratio + o.im;
            Self::new(
                (self.re * ratio + self.im) / denom,
                (self.im * ratio - self.re) / denom,
            )
        }
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn is_real(self) -> bool {
        self.im == 0.0
    }
}

impl Butterworth {
    /// Design the order-N low-pass with cut-off fc [Hz] at sample rate fs [Hz].
    ///
    /// `order`: N, 1 ≤ N ≤ [`MAX_ORDER`]. `cutoff`: fc [Hz], 0 < fc < fs/2. `sample_rate`: fs [Hz],
    /// finite and > 0.
    ///
    /// # Formula
    /// See the [module documentation](self): scipy's `butter(N, fc, fs=fs, output="sos")`.
    ///
    /// # Errors
    /// [`CriteriaError::InvalidFilterOrder`], [`CriteriaError::NonPositive`] for fs or fc,
    /// [`CriteriaError::CutoffAboveNyquist`] if fc ≥ fs/2.
    ///
    /// # Examples
    /// ```
    /// use raildyn_criteria::Butterworth;
    ///
    /// // EN 14363's 20 Hz filter on 1 kHz data: two sections of order 4.
    /// let filter = Butterworth::new(4, 20.0, 1000.0)?;
    /// assert_eq!(filter.sections().len(), 2);
    /// // Unit gain at 0 Hz, −3 dB at fc.
    /// assert!((filter.gain(0.0) - 1.0).abs() < 1e-12);
    /// assert!((filter.gain(20.0) - 0.5_f64.sqrt()).abs() < 1e-12);
    /// # Ok::<(), raildyn_criteria::CriteriaError>(())
    /// ```
    pub fn new(order: usize, cutoff: f64, sample_rate: f64) -> Result<Self> {
        if order == 0 || order > MAX_ORDER {
            return Err(CriteriaError::InvalidFilterOrder(order));
        }
        positive("sample rate fs [Hz]", sample_rate)?;
        positive("cut-off frequency fc [Hz]", cutoff)?;
        if cutoff >= sample_rate / 2.0 {
            return Err(CriteriaError::CutoffAboveNyquist {
                cutoff,
                sample_rate,
            });
        }
        let sections = design(order, cutoff, sample_rate);
        let steady_state = steady_state(&sections);
        // scipy sosfiltfilt: ntaps = 2·n_sections + 1 − min(#(b2 = 0), #(a2 = 0)), padlen = 3·ntaps.
        let b2_zero = sections.iter().filter(|s| s[2] == 0.0).count();
        let a2_zero = sections.iter().filter(|s| s[5] == 0.0).count();
        let taps = 2 * sections.len() + 1 - b2_zero.min(a2_zero);
        Ok(Self {
            order,
            cutoff,
            sample_rate,
            sections,
            steady_state,
            padding: 3 * taps,
        })
    }

    /// Order N [-].
    pub fn order(&self) -> usize {
        self.order
    }

    /// Cut-off frequency fc [Hz] (−3 dB of one pass).
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Sample rate fs [Hz].
    pub fn sample_rate(&self) -> f64 {
        self.sample_rate
    }

    /// The second-order sections, scipy's `sos` rows `[b0, b1, b2, 1, a1, a2]`.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// Samples of odd extension added at each end by zero-phase filtering; a signal must be
    /// longer than this.
    pub fn padding(&self) -> usize {
        self.padding
    }

    /// Magnitude |H(e^{iω})| [-] of one pass at frequency f [Hz], ω = 2π·f/fs, from the sections.
    ///
    /// For a Butterworth filter designed with pre-warping this equals
    /// 1/√(1 + (tan(π·f/fs)/tan(π·fc/fs))^(2N)).
    pub fn gain(&self, frequency: f64) -> f64 {
        let omega = 2.0 * PI * frequency / self.sample_rate;
        let z1 = Complex::new(omega.cos(), -omega.sin());
        let z2 = z1.mul(z1);
        self.sections
            .iter()
            .map(|s| {
                let num = Complex::new(s[0], 0.0)
                    .add(z1.scale(s[1]))
                    .add(z2.scale(s[2]));
                let den = Complex::new(s[3], 0.0)
                    .add(z1.scale(s[4]))
                    .add(z2.scale(s[5]));
                num.abs() / den.abs()
            })
            .product()
    }

    /// Filter one signal in the given mode into a new vector.
    ///
    /// # Errors
    /// [`CriteriaError::SignalTooShort`] in zero-phase mode when the signal has no more samples
    /// than [`padding`](Self::padding); [`CriteriaError::NonFiniteSample`] (channel `"signal"`)
    /// for NaN or infinite samples.
    ///
    /// # Examples
    /// ```
    /// use raildyn_criteria::{Butterworth, FilterMode};
    ///
    /// let filter = Butterworth::new(4, 20.0, 1000.0)?;
    /// // A constant passes unchanged (steady-state initial conditions: no start transient).
    /// let y = filter.apply(&[5.0; 200], FilterMode::ZeroPhase)?;
    /// assert!(y.iter().all(|v| (v - 5.0).abs() < 1e-9));
    /// # Ok::<(), raildyn_criteria::CriteriaError>(())
    /// ```
    pub fn apply(&self, signal: &[f64], mode: FilterMode) -> Result<Vec<f64>> {
        if let Some(row) = signal.iter().position(|v| !v.is_finite()) {
            return Err(CriteriaError::NonFiniteSample {
                channel: "signal".into(),
                row,
                value: signal[row],
            });
        }
        let mut out = [vec![0.0; signal.len()]];
        self.apply_lanes::<1>([signal], &mut out, mode)?;
        let [y] = out;
        Ok(y)
    }

    /// Filter `L` signals of equal length at once, their recursions interleaved in lanes so that
    /// they overlap in the processor's pipelines; `out[i]` receives the filtered `signals[i]`.
    ///
    /// Each lane gives exactly what [`apply`](Self::apply) gives for it alone. Samples must be
    /// finite (checked where the channels enter, in [`crate::Run::new`]).
    ///
    /// # Errors
    /// [`CriteriaError::LengthMismatch`] if the signals or outputs differ in length;
    /// [`CriteriaError::SignalTooShort`] in zero-phase mode for a signal no longer than
    /// [`padding`](Self::padding) (causal mode needs one sample).
    pub fn apply_lanes<const L: usize>(
        &self,
        signals: [&[f64]; L],
        out: &mut [Vec<f64>; L],
        mode: FilterMode,
    ) -> Result<()> {
        let n = signals.first().map_or(0, |s| s.len());
        for o in out.iter() {
            if o.len() != n {
                return Err(CriteriaError::LengthMismatch {
                    what: "filter outputs",
                    expected: n,
                    got: o.len(),
                });
            }
        }
        let (buffer, offset) = self.filter_interleaved(signals, mode)?;
        for (i, v) in buffer[offset..offset + n].iter().enumerate() {
            for l in 0..L {
                out[l][i] = v[l];
            }
        }
        Ok(())
    }

    /// Filter `L` signals into one interleaved buffer: sample i of lane l is
    /// `buffer[offset + i][l]` (the buffer also holds the zero-phase padding).
    ///
    /// # Errors
    /// As [`apply_lanes`](Self::apply_lanes).
    pub(crate) fn filter_interleaved<const L: usize>(
        &self,
        signals: [&[f64]; L],
        mode: FilterMode,
    ) -> Result<(Vec<[f64; L]>, usize)> {
        let n = signals.first().map_or(0, |s| s.len());
        for s in &signals {
            if s.len() != n {
                return Err(CriteriaError::LengthMismatch {
                    what: "filtered signals",
                    expected: n,
                    got: s.len(),
                });
            }
        }
        let needed = match mode {
            FilterMode::ZeroPhase => self.padding + 1,
            FilterMode::Causal => 1,
        };
        if n < needed {
            return Err(CriteriaError::SignalTooShort { samples: n, needed });
        }
        let pad = match mode {
            FilterMode::ZeroPhase => self.padding,
            FilterMode::Causal => 0,
        };
        // scipy odd extension: 2·x0 − x[pad], …, 2·x0 − x[1], x, 2·x_{n−1} − x[n−2], …
        let mut buffer: Vec<[f64; L]> = Vec::with_capacity(n + 2 * pad);
        for j in 0..pad {
            buffer.push(std::array::from_fn(|l| {
                2.0 * signals[l][0] - signals[l][pad - j]
            }));
        }
        buffer.extend((0..n).map(|i| -> [f64; L] { std::array::from_fn(|l| signals[l][i]) }));
        for k in 0..pad {
            buffer.push(std::array::from_fn(|l| {
                2.0 * signals[l][n - 1] - signals[l][n - 2 - k]
            }));
        }
        // Forward from the steady state of the first (extended) value.
        let first = buffer[0];
        self.pass(&mut buffer, first, false);
        if mode == FilterMode::ZeroPhase {
            let last = buffer[buffer.len() - 1];
            self.pass(&mut buffer, last, true);
        }
        Ok((buffer, pad))
    }

    /// One pass of all sections over `buffer`, in place, forward or backward, starting from the
    /// steady state of `level`.
    ///
    /// The buffer is walked in cache-sized blocks; within a block the sections run in fused
    /// pairs over all samples, so that two sections' state per lane and their coefficients stay
    /// in registers, and the lanes' and sections' recursions overlap.
    fn pass<const L: usize>(&self, buffer: &mut [[f64; L]], level: [f64; L], backward: bool) {
        let mut state = self.initial_state(level);
        let block = block_samples::<L>();
        if backward {
            for chunk in buffer.rchunks_mut(block) {
                self.run_chunk(&mut state, chunk, true);
            }
        } else {
            for chunk in buffer.chunks_mut(block) {
                self.run_chunk(&mut state, chunk, false);
            }
        }
    }

    /// The state of every section at the steady state of a constant input `level` per lane
    /// (scipy `sosfilt_zi(sos)·level`).
    pub(crate) fn initial_state<const L: usize>(&self, level: [f64; L]) -> Vec<[[f64; L]; 2]> {
        self.steady_state
            .iter()
            .map(|zi| {
                [
                    std::array::from_fn(|l| zi[0] * level[l]),
                    std::array::from_fn(|l| zi[1] * level[l]),
                ]
            })
            .collect()
    }

    /// All sections over one block of samples, in place, forward or backward, carrying `state`.
    pub(crate) fn run_chunk<const L: usize>(
        &self,
        state: &mut [[[f64; L]; 2]],
        chunk: &mut [[f64; L]],
        backward: bool,
    ) {
        for (sections, z) in self.sections.chunks(2).zip(state.chunks_mut(2)) {
            if backward {
                section_pair(sections, z, chunk.iter_mut().rev().map(in_place));
            } else {
                section_pair(sections, z, chunk.iter_mut().map(in_place));
            }
        }
    }

    /// All sections backward over one block, from `source` into `target` (of equal length):
    /// [`run_chunk`](Self::run_chunk) backward on a copy of `source`, without the copy, and
    /// without writing to `source`.
    pub(crate) fn run_chunk_into<const L: usize>(
        &self,
        state: &mut [[[f64; L]; 2]],
        source: &[[f64; L]],
        target: &mut [[f64; L]],
    ) {
        let mut pairs = self.sections.chunks(2).zip(state.chunks_mut(2));
        if let Some((sections, z)) = pairs.next() {
            let samples = target.iter_mut().zip(source).rev().map(|(v, x)| (v, *x));
            section_pair(sections, z, samples);
        }
        for (sections, z) in pairs {
            section_pair(sections, z, target.iter_mut().rev().map(in_place));
        }
    }

    /// All sections forward over one block whose input is `L` separate channels:
    /// `chunk[i][l]` receives the filtered `inputs[l][i]` (the channels are read in the first
    /// section pair's loop, without an interleaving copy). Same arithmetic as
    /// [`run_chunk`](Self::run_chunk) on the interleaved samples.
    pub(crate) fn run_chunk_from<const L: usize>(
        &self,
        state: &mut [[[f64; L]; 2]],
        inputs: [&[f64]; L],
        chunk: &mut [[f64; L]],
    ) {
        let len = chunk.len();
        let inputs = inputs.map(|x| &x[..len]);
        let mut pairs = self.sections.chunks(2).zip(state.chunks_mut(2));
        if let Some((sections, z)) = pairs.next() {
            let gathered = chunk
                .iter_mut()
                .enumerate()
                .map(|(i, v)| (v, std::array::from_fn(|l| inputs[l][i])));
            section_pair(sections, z, gathered);
        }
        for (sections, z) in pairs {
            section_pair(sections, z, chunk.iter_mut().map(in_place));
        }
    }
}

/// A sample filtered in place: its slot and its current value.
#[inline(always)]
fn in_place<const L: usize>(v: &mut [f64; L]) -> (&mut [f64; L], [f64; L]) {
    let x = *v;
    (v, x)
}

/// Whether a section's numerator is b0·(1 + z⁻¹)², b = [b0, 2·b0, b0] exactly: every section of a
/// Butterworth low-pass of even order (its zeros are all at z = −1, scipy's `np.poly` gives
/// [1, 2, 1] exactly and the gain scales one row).
fn binomial(s: &Section) -> bool {
    // Exact identity of the bits: the kernel's rewriting is exact only then.
    s[1].to_bits() == (2.0 * s[0]).to_bits() && s[2].to_bits() == s[0].to_bits()
}

/// One or two consecutive sections over a run of samples `(output, input)`, the state of both in
/// registers so that their recursions overlap. A binomial numerator (see [`binomial`]) takes the
/// kernel that forms b0·x once: b1·x = 2·(b0·x) and b2·x = b0·x hold exactly in binary floating
/// point, so every kernel gives bit for bit what [`section`] gives.
#[inline(always)]
fn section_pair<'a, const L: usize>(
    sections: &[Section],
    state: &mut [[[f64; L]; 2]],
    samples: impl Iterator<Item = (&'a mut [f64; L], [f64; L])>,
) {
    match (sections, state) {
        ([s1, s2], [z1, z2]) => {
            if binomial(s1) && binomial(s2) {
                if s2[0].to_bits() == 1.0_f64.to_bits() {
                    two_binomial::<L, true>(s1, s2, z1, z2, samples);
                } else {
                    two_binomial::<L, false>(s1, s2, z1, z2, samples);
                }
            } else {
                two_sections(s1, s2, z1, z2, samples);
            }
        }
        ([s], [z]) => section(s, z, samples),
        _ => {}
    }
}

/// Two sections with binomial numerators in sequence (see [`binomial`]); with `UNIT` the second
/// has b0 = 1 (scipy puts the gain in the first section), so its b0·y is y itself.
/// ```text
/// t = b0·x,  y = t + z0,  z0 ← (2t + z1) − a1·y,  z1 ← t − a2·y
/// ```
#[inline(always)]
fn two_binomial<'a, const L: usize, const UNIT: bool>(
    s1: &Section,
    s2: &Section,
    z1: &mut [[f64; L]; 2],
    z2: &mut [[f64; L]; 2],
    samples: impl Iterator<Item = (&'a mut [f64; L], [f64; L])>,
) {
    let [b0, _, _, _, a1, a2] = *s1;
    let [c0, _, _, _, d1, d2] = *s2;
    let [mut p0, mut p1] = *z1;
    let [mut q0, mut q1] = *z2;
    for (out, x) in samples {
        for l in 0..L {
            let t = b0 * x[l];
            let y = t + p0[l];
            p0[l] = ((t + t) + p1[l]) - a1 * y;
            p1[l] = t - a2 * y;
            let r = if UNIT { y } else { c0 * y };
            let u = r + q0[l];
            q0[l] = ((r + r) + q1[l]) - d1 * u;
            q1[l] = r - d2 * u;
            out[l] = u;
        }
    }
    *z1 = [p0, p1];
    *z2 = [q0, q1];
}

/// Two sections in sequence over a run of samples, the state of both in registers: the same
/// arithmetic as [`section`] twice, in another order of evaluation.
#[inline(always)]
fn two_sections<'a, const L: usize>(
    s1: &Section,
    s2: &Section,
    z1: &mut [[f64; L]; 2],
    z2: &mut [[f64; L]; 2],
    samples: impl Iterator<Item = (&'a mut [f64; L], [f64; L])>,
) {
    let [b0, b1, b2, _, a1, a2] = *s1;
    let [c0, c1, c2, _, d1, d2] = *s2;
    let [mut p0, mut p1] = *z1;
    let [mut q0, mut q1] = *z2;
    for (out, x) in samples {
        for l in 0..L {
            let x = x[l];
            let y = b0 * x + p0[l];
            p0[l] = (b1 * x + p1[l]) - a1 * y;
            p1[l] = b2 * x - a2 * y;
            let u = c0 * y + q0[l];
            q0[l] = (c1 * y + q1[l]) - d1 * u;
            q1[l] = c2 * y - d2 * u;
            out[l] = u;
        }
    }
    *z1 = [p0, p1];
    *z2 = [q0, q1];
}

/// Samples of `L` lanes per block: [`BLOCK_BYTES`] of them.
pub(crate) const fn block_samples<const L: usize>() -> usize {
    let b = BLOCK_BYTES / (8 * L);
    if b == 0 { 1 } else { b }
}

/// Bytes of samples filtered per block: well inside a 256 KiB L2 cache.
const BLOCK_BYTES: usize = 64 * 1024;

/// One section over a run of samples, lane by lane, in transposed direct form II (scipy
/// `sosfilt`):
/// ```text
/// y = b0·x + z0,   z0 ← (b1·x + z1) − a1·y,   z1 ← b2·x − a2·y
/// ```
/// (scipy adds z1 last; adding it first takes it off the recursion's critical path and changes
/// only the rounding.)
#[inline(always)]
fn section<'a, const L: usize>(
    s: &Section,
    z: &mut [[f64; L]; 2],
    samples: impl Iterator<Item = (&'a mut [f64; L], [f64; L])>,
) {
    let [b0, b1, b2, _, a1, a2] = *s;
    let [mut z0, mut z1] = *z;
    for (out, x) in samples {
        for l in 0..L {
            let x = x[l];
            let y = b0 * x + z0[l];
            z0[l] = (b1 * x + z1[l]) - a1 * y;
            z1[l] = b2 * x - a2 * y;
            out[l] = y;
        }
    }
    *z = [z0, z1];
}

/// A strictly positive finite parameter, or [`CriteriaError::NonPositive`].
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CriteriaError::NonPositive { name, value })
    }
}

/// scipy `butter(N, fc, fs=fs, output="sos")`, step by step (see the module docs).
fn design(order: usize, cutoff: f64, sample_rate: f64) -> Vec<Section> {
    let n = order as f64;
    // buttap: p = −exp(iπ·m/(2N)), m = −N+1, …, N−1 step 2.
    let analogue: Vec<Complex> = (0..order)
        .map(|i| {
            let m = -(n - 1.0) + 2.0 * i as f64;
            let theta = PI * m / (2.0 * n);
            Complex::new(-theta.cos(), -theta.sin())
        })
        .collect();
    // iirfilter: W = 2·fc/fs, then with fs = 2, warped = 2·fs·tan(π·W/fs).
    let wn = 2.0 * cutoff / sample_rate;
    let warped = 2.0 * 2.0 * (PI * wn / 2.0).tan();
    // lp2lp_zpk.
    let poles: Vec<Complex> = analogue.iter().map(|p| p.scale(warped)).collect();
    let gain = warped.powi(order as i32);
    // bilinear_zpk with fs = 2: fs2 = 4.
    let fs2 = Complex::new(4.0, 0.0);
    let digital: Vec<Complex> = poles.iter().map(|&p| fs2.add(p).div(fs2.sub(p))).collect();
    let denominator = poles
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, &p| acc.mul(fs2.sub(p)));
    let gain = gain * Complex::new(1.0, 0.0).div(denominator).re;
    let zeros = vec![Complex::new(-1.0, 0.0); order];
    zpk_to_sections(zeros, digital, gain)
}

/// scipy `_cplxreal`: the complex values with positive imaginary part (conjugates averaged) and
/// the real values, each sorted as scipy sorts them.
fn split_conjugates(values: &[Complex]) -> (Vec<Complex>, Vec<Complex>) {
    let tol = 100.0 * f64::EPSILON;
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then_with(|| a.im.abs().total_cmp(&b.im.abs()))
    });
    let (real, complex): (Vec<Complex>, Vec<Complex>) = sorted
        .into_iter()
        .partition(|z| z.im.abs() <= tol * z.abs());
    let real = real.into_iter().map(|z| Complex::new(z.re, 0.0)).collect();
    let positive: Vec<Complex> = complex.iter().copied().filter(|z| z.im > 0.0).collect();
    let negative: Vec<Complex> = complex.iter().copied().filter(|z| z.im < 0.0).collect();
    // Butterworth poles come in exact conjugate pairs in the same sorted order, so the runs of
    // equal real part scipy re-sorts by |imag| are already in order; average as scipy does.
    let averaged = positive
        .iter()
        .zip(&negative)
        .map(|(p, q)| Complex::new((p.re + q.re) / 2.0, (p.im - q.im) / 2.0))
        .collect();
    (averaged, real)
}

/// Index of the element of `from` nearest to `to`, among the real ones, the complex ones or any.
fn nearest(from: &[Complex], to: Complex, which: Which) -> Option<usize> {
    let mut order: Vec<usize> = (0..from.len()).collect();
    order.sort_by(|&i, &j| from[i].sub(to).abs().total_cmp(&from[j].sub(to).abs()));
    order.into_iter().find(|&i| match which {
        Which::Any => true,
        Which::Real => from[i].is_real(),
        Which::Complex => !from[i].is_real(),
    })
}

#[derive(Clone, Copy)]
enum Which {
    Any,
    Real,
    Complex,
}

/// Index of the "worst" pole, the one closest to the unit circle (first of equals, as argmin).
fn worst(poles: &[Complex]) -> usize {
    let mut best = 0;
    for (i, p) in poles.iter().enumerate() {
        if (1.0 - p.abs()).abs() < (1.0 - poles[best].abs()).abs() {
            best = i;
        }
    }
    best
}

/// `np.poly` of up to two roots, as a 3-coefficient polynomial padded at the front with zeros
/// (scipy `_single_zpksos` right-aligns b and a).
fn quadratic(roots: &[Complex]) -> [f64; 3] {
    match roots {
        [] => [0.0, 0.0, 1.0],
        [r] => [0.0, 1.0, -r.re],
        [r1, r2] => {
            // convolve([1, −r1], [1, −r2]) = [1, −(r1 + r2), r1·r2], real part.
            let sum = r1.add(*r2);
            let product = r1.mul(*r2);
            [1.0, -sum.re, product.re]
        }
        _ => [f64::NAN; 3],
    }
}

fn single_section(zeros: &[Complex], poles: &[Complex]) -> Section {
    let b = quadratic(zeros);
    let a = quadratic(poles);
    [b[0], b[1], b[2], a[0], a[1], a[2]]
}

/// scipy `zpk2sos` with `pairing="nearest"` (the default for digital filters).
fn zpk_to_sections(mut zeros: Vec<Complex>, mut poles: Vec<Complex>, gain: f64) -> Vec<Section> {
    let sections_count = poles.len().max(zeros.len()).div_ceil(2);
    if poles.len() % 2 == 1 {
        poles.push(Complex::new(0.0, 0.0));
        zeros.push(Complex::new(0.0, 0.0));
    }
    let (zc, zr) = split_conjugates(&zeros);
    let (pc, pr) = split_conjugates(&poles);
    let mut z: Vec<Complex> = zc.into_iter().chain(zr).collect();
    let mut p: Vec<Complex> = pc.into_iter().chain(pr).collect();
    let mut sos = vec![[0.0; 6]; sections_count];
    for si in (0..sections_count).rev() {
        let p1 = p.remove(worst(&p));
        let reals_left = p.iter().filter(|q| q.is_real()).count();
        if p1.is_real() && reals_left == 0 {
            // Special case 1: the last remaining real pole.
            let zi = nearest(&z, p1, Which::Real).unwrap_or(0);
            let z1 = z.remove(zi);
            sos[si] = single_section(&[z1, Complex::new(0.0, 0.0)], &[p1, Complex::new(0.0, 0.0)]);
        } else if p.len() + 1 == z.len()
            && !p1.is_real()
            && reals_left == 1
            && z.iter().filter(|q| q.is_real()).count() == 1
        {
            // Special case 2: one real pole and one real zero left; pair with a complex zero.
            let zi = nearest(&z, p1, Which::Complex).unwrap_or(0);
            let z1 = z.remove(zi);
            let conj = Complex::new(z1.re, -z1.im);
            sos[si] = single_section(&[z1, conj], &[p1, Complex::new(p1.re, -p1.im)]);
        } else {
            let p2 = if p1.is_real() {
                let real_idx: Vec<usize> = (0..p.len()).filter(|&i| p[i].is_real()).collect();
                let reals: Vec<Complex> = real_idx.iter().map(|&i| p[i]).collect();
                p.remove(real_idx[worst(&reals)])
            } else {
                Complex::new(p1.re, -p1.im)
            };
            if let Some(zi) = nearest(&z, p1, Which::Any) {
                let z1 = z.remove(zi);
                if !z1.is_real() {
                    let conj = Complex::new(z1.re, -z1.im);
                    sos[si] = single_section(&[z1, conj], &[p1, p2]);
                } else if let Some(zj) = nearest(&z, p1, Which::Real) {
                    let z2 = z.remove(zj);
                    sos[si] = single_section(&[z1, z2], &[p1, p2]);
                } else {
                    sos[si] = single_section(&[z1], &[p1, p2]);
                }
            } else {
                sos[si] = single_section(&[], &[p1, p2]);
            }
        }
    }
    for c in &mut sos[0][..3] {
        *c *= gain;
    }
    sos
}

/// scipy `sosfilt_zi`: per section, the state after a unit step has settled, scaled by the DC
/// gain of the sections before it.
///
/// For one section (scipy `lfilter_zi`), zi solves (I − Aᵀ)·zi = b[1..] − a[1..]·b0 with A the
/// companion matrix of a; for a = [1, a1, a2] that is
/// zi0 = (B0 + B1)/(1 + a1 + a2), zi1 = B1 − a2·zi0, B = [b1 − a1·b0, b2 − a2·b0].
fn steady_state(sections: &[Section]) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sections
        .iter()
        .map(|s| {
            let b_0 = s[1] - s[4] * s[0];
            let b_1 = s[2] - s[5] * s[0];
            let zi0 = (b_0 + b_1) / (1.0 + s[4] + s[5]);
            let zi1 = b_1 - s[5] * zi0;
            let zi = [scale * zi0, scale * zi1];
            scale *= (s[0] + s[1] + s[2]) / (s[3] + s[4] + s[5]);
            zi
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |H| from the sections against the closed form: a product of a few complex roundings.
    const GAIN: f64 = 1e-12;

    #[test]
    fn gain_is_the_prewarped_butterworth_magnitude() {
        for (n, fc, fs) in [(4, 20.0, 1000.0), (3, 20.0, 200.0), (6, 40.0, 250.0)] {
            let filter = Butterworth::new(n, fc, fs).unwrap();
            for f in [0.0, 1.0, 10.0, fc, 2.0 * fc, 0.45 * fs] {
                let ratio = (PI * f / fs).tan() / (PI * fc / fs).tan();
                let expected = 1.0 / (1.0 + ratio.powi(2 * n as i32)).sqrt();
                assert!((filter.gain(f) - expected).abs() <= GAIN, "N={n} f={f}");
            }
        }
    }

    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: RngSeed::Fixed(0x2030_1436),
            cases: 64,
            ..ProptestConfig::default()
        }
    }

    /// Linearity of signals of O(1e4): rounding of a few hundred operations per sample, relative
    /// to the signal's scale.
    const LINEARITY: f64 = 1e-11;

    proptest! {
        #![proptest_config(seeded())]

        /// Both modes are linear and keep constants (steady-state initial conditions, odd padding):
        /// filter(a·x + c) = a·filter(x) + c.
        #[test]
        fn filtering_is_linear_and_keeps_constants(
            x in proptest::collection::vec(-1.0e4..1.0e4_f64, 40..200),
            a in -3.0..3.0_f64,
            c in -5.0e4..5.0e4_f64,
            order in 1usize..=8,
        ) {
            let filter = Butterworth::new(order, 20.0, 400.0).unwrap();
            prop_assume!(x.len() > filter.padding());
            let shifted: Vec<f64> = x.iter().map(|v| a * v + c).collect();
            for mode in [FilterMode::ZeroPhase, FilterMode::Causal] {
                let y = filter.apply(&x, mode).unwrap();
                let z = filter.apply(&shifted, mode).unwrap();
                for (yi, zi) in y.iter().zip(&z) {
                    prop_assert!((zi - (a * yi + c)).abs() <= LINEARITY * 1.0e5, "{mode:?}: {zi} vs {}", a * yi + c);
                }
            }
        }
    }

    /// scipy `sosfilt`'s recursion written plainly, section after section over the whole
    /// signal, from the steady state of the first sample.
    fn plain_causal(filter: &Butterworth, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        let state = filter.initial_state([x[0]]);
        for (s, z) in filter.sections().iter().zip(state) {
            let [b0, b1, b2, _, a1, a2] = *s;
            let (mut z0, mut z1) = (z[0][0], z[1][0]);
            for v in &mut y {
                let input = *v;
                let out = b0 * input + z0;
                z0 = (b1 * input + z1) - a1 * out;
                z1 = b2 * input - a2 * out;
                *v = out;
            }
        }
        y
    }

    /// The fused kernels (sections in pairs, binomial numerators, interleaved lanes, separate
    /// input and output) give the plain recursion bit for bit, for odd and even orders.
    #[test]
    fn fused_kernels_equal_the_plain_recursion() {
        let x: Vec<f64> = (0..3000)
            .map(|i| 6e4 + 5e3 * (f64::from(i) * 0.013).sin() + 1e3 * ((i * 7919) % 97) as f64)
            .collect();
        for order in 1..=8 {
            let filter = Butterworth::new(order, 20.0, 1000.0).unwrap();
            let expected = plain_causal(&filter, &x);
            let got = filter.apply(&x, FilterMode::Causal).unwrap();
            for (g, e) in got.iter().zip(&expected) {
                assert_eq!(g.to_bits(), e.to_bits(), "order {order}");
            }
            // The chain's forward kernel reading separate channels, block by block.
            let mut state = filter.initial_state([x[0]; 4]);
            let mut out = vec![[0.0; 4]; x.len()];
            for (k, chunk) in out.chunks_mut(700).enumerate() {
                let start = k * 700;
                let input = &x[start..start + chunk.len()];
                filter.run_chunk_from(&mut state, [input; 4], chunk);
            }
            for (v, e) in out.iter().zip(&expected) {
                assert!(
                    v.iter().all(|g| g.to_bits() == e.to_bits()),
                    "order {order}"
                );
            }
            // Backward from a separate source equals backward in place.
            let mut in_place = out.clone();
            let mut into = vec![[0.0; 4]; x.len()];
            let mut s1 = filter.initial_state([1.0; 4]);
            let mut s2 = filter.initial_state([1.0; 4]);
            filter.run_chunk(&mut s1, &mut in_place, true);
            filter.run_chunk_into(&mut s2, &out, &mut into);
            assert_eq!(in_place, into, "order {order}");
        }
    }

    #[test]
    fn bad_designs_and_short_signals_are_errors() {
        assert!(matches!(
            Butterworth::new(0, 20.0, 1000.0),
            Err(CriteriaError::InvalidFilterOrder(0))
        ));
        assert!(matches!(
            Butterworth::new(4, 500.0, 1000.0),
            Err(CriteriaError::CutoffAboveNyquist { .. })
        ));
        assert!(matches!(
            Butterworth::new(4, 20.0, f64::NAN),
            Err(CriteriaError::NonPositive { .. })
        ));
        let filter = Butterworth::new(4, 20.0, 1000.0).unwrap();
        assert_eq!(filter.padding(), 15);
        assert!(matches!(
            filter.apply(&[1.0; 15], FilterMode::ZeroPhase),
            Err(CriteriaError::SignalTooShort {
                samples: 15,
                needed: 16
            })
        ));
        assert!(filter.apply(&[1.0; 16], FilterMode::ZeroPhase).is_ok());
        assert!(matches!(
            filter.apply(&[1.0, f64::INFINITY], FilterMode::Causal),
            Err(CriteriaError::NonFiniteSample { row: 1, .. })
        ));
    }
}
