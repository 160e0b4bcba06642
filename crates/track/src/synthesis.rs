//! Synthetic track irregularities from a [`Spectrum`]: sum of cosines with jittered
//! wavenumbers, or rational filtering of white noise (streaming, O(1) memory), band-limited,
//! seeded and reproducible to the bit.
//!
//! # Formula
//! Sum of cosines (research note §3.4): N bins evenly spaced in ln Ω over the band
//! [2π/λ_max, 2π/λ_min], one wavenumber Ω_k uniform inside each bin (so the track does not
//! repeat), a phase φ_k uniform in [0, 2π):
//! ```text
//! z(s) = Σ_k √(2·S(Ω_k)·ΔΩ_k) · cos(Ω_k·s + φ_k)
//! ```
//! Filtered white noise (the spectra are rational): white noise of two-sided density A/2 per
//! rad/m — discrete samples of variance π·A/Δs at the spacing Δs — through the stages of each
//! component's transfer function, each pole discretised exactly for a sample held over a step
//! (x ← e^(−aΔs)·x + (1 − e^(−aΔs))·u for Ω-pole a), the high-pass s/(s + Ωs) by the bilinear
//! transform:
//! ```text
//! ERRI level, alignment   H = Ωc/((s + Ωr)(s + Ωc))            A = A_v, A_a
//! ERRI cross level, gauge H = Ωc·s/((s + Ωr)(s + Ωc)(s + Ωs))   A = 4A_v, A_g
//! FRA level, alignment    H = Ωc/(s·(s + Ωc))                   A = k·A_v, k·A_a
//! FRA cross level, gauge  H = Ωc/((s + Ωc)(s + Ωs))             A = 4k·A_v
//! ```
//! so that the one-sided spectrum of the output is 2·(A/2)·|H(iΩ)|² = S(Ω). FRA's integrator
//! is made leaky at Ω_min/100, which changes S inside the band by less than 1e-4. The band is
//! then imposed by second-order Butterworth high- and low-pass sections (bilinear transform,
//! −3 dB at 2π/λ_max and 2π/λ_min), causal and streaming.
//!
//! Each component draws from its own streams, seeded with the seed and the component: the sum
//! of cosines from SplitMix64 (Steele, Lea & Flood 2014); the filtered noise's normal deviates
//! by the ziggurat method (Marsaglia & Tsang 2000, 256 layers), first tries from xoshiro256+
//! (Blackman & Vigna 2021, seeded by SplitMix64), the rare rejected ones completed from a
//! second SplitMix64 stream. The same seed gives the same track bit for bit, whatever the thread
//! count (components never share a stream).
//!
//! # Speed and reproducibility
//! The filtered noise runs the four components as the four lanes of one vector: per sample one
//! xoshiro256+ step of the four streams (shifts and exclusive ors only), the ziggurat's rectangle test, then the chain of
//! sections — in 256-bit AVX2 vectors where the machine has them (chosen at run time by
//! `raildyn-simd`; `RAILDYN_SIMD=scalar` forces the scalars), in four scalars otherwise. Both do the same integer operations and the same
//! IEEE-754 multiplications and additions in the same order, never a fused multiply–add
//! (tested: both give the bits of one component at a time, one deviate after another). What
//! can differ between machines is the platform's `libm`: `exp` and `tan` in the coefficients
//! (e^(−aΔs), the bilinear pre-warp), `exp` and `ln` in the ziggurat's rare wedge and tail
//! draws, `cos` and `sin` in the sum of cosines. These are not required to be correctly
//! rounded: another libm, or glibc's FMA build of `exp` against its plain one (chosen by CPU),
//! may differ in a last bit for rare arguments, and then so may a track's last bits — never its
//! statistics. The same machine and library always give the same bits.
//!
//! [`synthesize_into`] refills a caller's buffers, so that a sweep over seeds maps its memory
//! once; `cargo xtask bench --only track/` times both.

use crate::error::{Result, TrackError};
use crate::spectrum::{
    Component, ERRI_OMEGA_C, ERRI_OMEGA_R, ERRI_OMEGA_S, FRA, FRA_OMEGA_C, Spectrum, SpectrumKind,
    check_band,
};
use std::f64::consts::PI;

/// How irregularities are synthesised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// A sum of `terms` cosines with jittered wavenumbers (exactly band-limited).
    SumOfCosines {
        /// Number of cosines (bins in ln Ω).
        terms: usize,
    },
    /// Rational filtering of white noise (streaming; the band edges roll off at second order).
    FilteredNoise,
}

/// Options of [`synthesize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisOptions {
    /// Seed of the random streams.
    pub seed: u64,
    /// Band of wavelengths (shortest, longest) [m] (default 1–150 m).
    pub band: (f64, f64),
    /// The method (default: filtered noise).
    pub method: Method,
}

impl Default for SynthesisOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            band: (1.0, 150.0),
            method: Method::FilteredNoise,
        }
    }
}

/// Irregularities sampled at s = start + i·step [m]: per point `level`, `alignment`,
/// `cross_level` and `gauge` [m] (signs in the crate docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Irregularities {
    /// First distance s₀ [m].
    pub start: f64,
    /// Spacing Δs [m].
    pub step: f64,
    /// Mean vertical deviation of the two rails, + up [m].
    pub level: Vec<f64>,
    /// Mean lateral deviation of the two rails, + left [m].
    pub alignment: Vec<f64>,
    /// z_right − z_left [m].
    pub cross_level: Vec<f64>,
    /// Gauge deviation, + wider [m].
    pub gauge: Vec<f64>,
}

/// A discrete defect added on top of the irregularities (the paper's §2.1: a dip, an alignment
/// inversion and a gauge reduction near the point of derailment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defect {
    /// A cosine dip of the level, z = −(d/2)·(1 + cos(2π(s − s_c)/L)) for |s − s_c| ≤ L/2:
    /// −d at the centre, zero with zero slope at both ends.
    Dip {
        /// Centre s_c [m].
        centre: f64,
        /// Length L [m] (> 0).
        length: f64,
        /// Depth d [m] (> 0 lowers the track).
        depth: f64,
    },
    /// A lateral S-bend of the alignment, one sine period y = a·sin(2πξ), ξ = (s − s_c)/L + ½
    /// for |s − s_c| ≤ L/2: to the left (a > 0) then to the right.
    SBend {
        /// Centre s_c [m].
        centre: f64,
        /// Length L [m] (> 0).
        length: f64,
        /// Amplitude a [m] (+ left first).
        amplitude: f64,
    },
    /// A gauge ramp: the gauge changes linearly by Δ over `ramp`, holds over `hold`, and
    /// returns over `ramp`, from `start`.
    GaugeRamp {
        /// Start of the first ramp [m].
        start: f64,
        /// Length of each ramp [m] (> 0).
        ramp: f64,
        /// Length of the plateau [m] (≥ 0).
        hold: f64,
        /// Gauge change Δ [m] (< 0 narrows).
        change: f64,
    },
}

impl Defect {
    /// The defect's value at s [m] (zero outside it).
    fn value_at(&self, s: f64) -> f64 {
        match *self {
            Self::Dip {
                centre,
                length,
                depth,
            } => {
                let u = (s - centre) / length;
                if u.abs() <= 0.5 {
                    -0.5 * depth * (1.0 + (2.0 * PI * u).cos())
                } else {
                    0.0
                }
            }
            Self::SBend {
                centre,
                length,
                amplitude,
            } => {
                let u = (s - centre) / length;
                if u.abs() <= 0.5 {
                    amplitude * (2.0 * PI * (u + 0.5)).sin()
                } else {
                    0.0
                }
            }
            Self::GaugeRamp {
                start,
                ramp,
                hold,
                change,
            } => {
                let t = s - start;
                if t <= 0.0 || t >= 2.0 * ramp + hold {
                    0.0
                } else if t < ramp {
                    change * t / ramp
                } else if t <= ramp + hold {
                    change
                } else {
                    change * (2.0 * ramp + hold - t) / ramp
                }
            }
        }
    }

    fn check(&self) -> Result<()> {
        /// A rule: what the value must be, in words, and the test.
        type Rule = (&'static str, fn(f64) -> bool);
        const FINITE: Rule = ("finite", f64::is_finite);
        const POSITIVE: Rule = ("finite and > 0", |v| v.is_finite() && v > 0.0);
        const NON_NEGATIVE: Rule = ("finite and ≥ 0", |v| v.is_finite() && v >= 0.0);
        let checks: Vec<(&'static str, f64, Rule)> = match *self {
            Self::Dip {
                centre,
                length,
                depth,
            } => vec![
                ("dip centre [m]", centre, FINITE),
                ("dip length [m]", length, POSITIVE),
                ("dip depth [m]", depth, POSITIVE),
            ],
            Self::SBend {
                centre,
                length,
                amplitude,
            } => vec![
                ("S-bend centre [m]", centre, FINITE),
                ("S-bend length [m]", length, POSITIVE),
                ("S-bend amplitude [m]", amplitude, FINITE),
            ],
            Self::GaugeRamp {
                start,
                ramp,
                hold,
                change,
            } => vec![
                ("gauge ramp start [m]", start, FINITE),
                ("gauge ramp length [m]", ramp, POSITIVE),
                ("gauge ramp plateau [m]", hold, NON_NEGATIVE),
                ("gauge change [m]", change, FINITE),
            ],
        };
        for (name, value, (expected, ok)) in checks {
            if !ok(value) {
                return Err(TrackError::Invalid {
                    name,
                    expected,
                    value,
                });
            }
        }
        Ok(())
    }
}

impl Irregularities {
    /// Add a discrete defect: a dip to the level, an S-bend to the alignment, a gauge ramp to
    /// the gauge.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for a length that is not finite and > 0, a depth that is not
    /// > 0, a negative plateau or a value that is not finite.
    pub fn add_defect(&mut self, defect: &Defect) -> Result<()> {
        defect.check()?;
        let component = match defect {
            Defect::Dip { .. } => Component::Level,
            Defect::SBend { .. } => Component::Alignment,
            Defect::GaugeRamp { .. } => Component::Gauge,
        };
        let (start, step) = (self.start, self.step);
        for (i, v) in self.component_mut(component).iter_mut().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let s = start + step * i as f64;
            *v += defect.value_at(s);
        }
        Ok(())
    }

    /// A perfect track: every component zero at n points from `start` [m] every `step` [m].
    #[must_use]
    pub fn zero(start: f64, step: f64, n: usize) -> Self {
        Self {
            start,
            step,
            level: vec![0.0; n],
            alignment: vec![0.0; n],
            cross_level: vec![0.0; n],
            gauge: vec![0.0; n],
        }
    }

    /// Measured irregularities from a table with the columns
    /// `distance,level,alignment,cross_level,gauge` (m), interpolated linearly onto the n points
    /// from `start` [m] every `step` [m].
    ///
    /// # Errors
    /// [`TrackError::Table`] for a missing column; [`TrackError::Measured`] naming the line of
    /// a value that is not finite or a distance that does not increase, or a grid reaching
    /// outside the measured distances.
    pub fn from_table(
        table: &raildyn_io::NumericTable,
        start: f64,
        step: f64,
        n: usize,
    ) -> Result<Self> {
        let distance = table.column("distance")?;
        let columns = Component::ALL.map(|c| table.column(c.name()));
        let mut values = Vec::with_capacity(4);
        for column in columns {
            values.push(column?);
        }
        let measured = |row: usize, what: String| TrackError::Measured {
            file: table.file().to_owned(),
            line: table.line(row).unwrap_or(0),
            what,
        };
        if table.rows() < 2 {
            return Err(measured(
                0,
                "at least two measured points are needed".to_owned(),
            ));
        }
        for row in 0..table.rows() {
            if !distance[row].is_finite() || values.iter().any(|v| !v[row].is_finite()) {
                return Err(measured(row, "a value is not finite".to_owned()));
            }
            if row > 0 && distance[row] <= distance[row - 1] {
                return Err(measured(
                    row,
                    format!(
                        "distance {} m does not increase on {} m",
                        distance[row],
                        distance[row - 1]
                    ),
                ));
            }
        }
        let mut out = Self::zero(start, step, n);
        if n == 0 {
            return Ok(out);
        }
        let last = out.distance(n - 1);
        let (first, end) = (distance.first().copied(), distance.last().copied());
        if !matches!((first, end), (Some(a), Some(b)) if a <= start && b >= last) {
            return Err(measured(
                0,
                format!(
                    "the measured distances ({} m to {} m) do not cover {start} m to {last} m",
                    first.unwrap_or(f64::NAN),
                    end.unwrap_or(f64::NAN)
                ),
            ));
        }
        let mut j = 0;
        for i in 0..n {
            let s = out.distance(i);
            while j + 2 < distance.len() && distance[j + 1] < s {
                j += 1;
            }
            let t = ((s - distance[j]) / (distance[j + 1] - distance[j])).clamp(0.0, 1.0);
            for (k, component) in Component::ALL.into_iter().enumerate() {
                let v = values[k];
                out.component_mut(component)[i] = v[j] + t * (v[j + 1] - v[j]);
            }
        }
        Ok(out)
    }

    /// The samples of one component.
    #[must_use]
    pub fn component(&self, component: Component) -> &[f64] {
        match component {
            Component::Level => &self.level,
            Component::Alignment => &self.alignment,
            Component::CrossLevel => &self.cross_level,
            Component::Gauge => &self.gauge,
        }
    }

    fn component_mut(&mut self, component: Component) -> &mut Vec<f64> {
        match component {
            Component::Level => &mut self.level,
            Component::Alignment => &mut self.alignment,
            Component::CrossLevel => &mut self.cross_level,
            Component::Gauge => &mut self.gauge,
        }
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.level.len()
    }

    /// `true` without points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.level.is_empty()
    }

    /// The distance of point i [m].
    #[must_use]
    pub fn distance(&self, i: usize) -> f64 {
        #[allow(clippy::cast_precision_loss)]
        let k = i as f64;
        self.start + k * self.step
    }

    /// Per rail at point i: (z_right, z_left, y_right, y_left) [m], with
    /// z_R,L = level ± cross_level/2 and y_R,L = alignment ∓ gauge/2 (the left rail moves left
    /// when the gauge widens).
    #[must_use]
    pub fn rails(&self, i: usize) -> (f64, f64, f64, f64) {
        let (c, g) = (0.5 * self.cross_level[i], 0.5 * self.gauge[i]);
        (
            self.level[i] + c,
            self.level[i] - c,
            self.alignment[i] - g,
            self.alignment[i] + g,
        )
    }
}

/// The number of steps of `step` from `from` to `to`, which it must divide (to 1e-9 of a step).
///
/// # Errors
/// [`TrackError::Invalid`] for a step that is not finite and > 0, a range that is not
/// increasing, or a step that does not divide it.
pub fn steps(from: f64, to: f64, step: f64) -> Result<usize> {
    if !(step.is_finite() && step > 0.0) {
        return Err(TrackError::Invalid {
            name: "step Δs [m]",
            expected: "finite and > 0",
            value: step,
        });
    }
    if !(from.is_finite() && to.is_finite() && to > from) {
        return Err(TrackError::Invalid {
            name: "range end s₁ [m] (after its start)",
            expected: "finite and > the start",
            value: to,
        });
    }
    let n = (to - from) / step;
    if (n - n.round()).abs() > 1e-9 * n.max(1.0) {
        return Err(TrackError::Invalid {
            name: "step Δs [m] (dividing the range)",
            expected: "a whole fraction of the range",
            value: step,
        });
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    Ok(n.round() as usize)
}

/// SplitMix64's Weyl increment γ (Steele, Lea & Flood 2014).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function of the state (Steele, Lea & Flood 2014). Bit-identical
/// everywhere.
#[inline(always)]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state advanced by the Weyl increment γ
/// and [`mix`]ed. The filtered-noise synthesis runs the four components' streams as the four
/// lanes of one vector ([`Quad::next_bits`]), the same numbers as one stream at a time.
#[derive(Debug, Clone)]
struct SplitMix(u64);

impl SplitMix {
    fn for_component(seed: u64, component: Component) -> Self {
        let salt: u64 = match component {
            Component::Level => 1,
            Component::Alignment => 2,
            Component::CrossLevel => 3,
            Component::Gauge => 4,
        };
        let mut rng = Self(seed ^ salt.wrapping_mul(0xD1B5_4A32_D192_ED03));
        rng.next_u64();
        rng
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GAMMA);
        mix(self.0)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        #[allow(clippy::cast_precision_loss)]
        let x = (self.next_u64() >> 11) as f64;
        x * (1.0 / (1u64 << 53) as f64)
    }

    /// The second stream of a component, for the ziggurat's rejected draws
    /// ([`Xoshiro::normal`]).
    fn wedge_for_component(seed: u64, component: Component) -> Self {
        Self::for_component(seed ^ 0x5DEE_CE66_D1CE_4E5B, component)
    }

    /// The rest of [`Xoshiro::normal`] after the draw `bits` fell outside its layer's
    /// rectangle, drawing from this (the wedge) stream: a draw in the wedge is tested against
    /// the density, the base layer's tail beyond R is sampled exactly (Marsaglia 1964), and a
    /// rejected point starts over.
    #[cold]
    fn normal_rejected(&mut self, zig: &Ziggurat, mut bits: u64) -> f64 {
        loop {
            let layer = (bits >> LAYER_SHIFT) as usize;
            let (x, _) = zig.candidate(bits);
            if layer == 0 {
                loop {
                    let a = -(1.0 - self.uniform()).ln() / ZIGGURAT_R;
                    let b = -(1.0 - self.uniform()).ln();
                    if 2.0 * b > a * a {
                        return if x < 0.0 {
                            -(ZIGGURAT_R + a)
                        } else {
                            ZIGGURAT_R + a
                        };
                    }
                }
            }
            let y = zig.f[layer + 1] + self.uniform() * (zig.f[layer] - zig.f[layer + 1]);
            if y < (-0.5 * x * x).exp() {
                return x;
            }
            bits = self.next_u64();
            let (x, accepted) = zig.candidate(bits);
            if accepted {
                return x;
            }
        }
    }
}

/// xoshiro256+ (Blackman & Vigna, *Scrambled linear pseudorandom number generators*, ACM TOMS
/// 47 (2021)): the first tries of the filtered noise's ziggurat, one stream per component. Its
/// state update is shifts, rotations and exclusive ors (no multiplication), so four streams
/// step together in one vector (AVX2 has no 64-bit multiply). Its lowest bits are its weakest:
/// the ziggurat takes the layer from the top 8 bits and the abscissa from the low 52, where the
/// weak lowest three weigh 2⁻⁴⁹ of the value. Seeded by four draws of the component's
/// SplitMix64 stream (the authors' recommendation).
#[derive(Debug, Clone)]
struct Xoshiro([u64; 4]);

impl Xoshiro {
    fn for_component(seed: u64, component: Component) -> Self {
        let mut mixer = SplitMix::for_component(seed, component);
        Self(std::array::from_fn(|_| mixer.next_u64()))
    }

    /// One output and step.
    #[inline(always)]
    fn next_u64(&mut self) -> u64 {
        let s = &mut self.0;
        let result = s[0].wrapping_add(s[3]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A standard normal deviate by the ziggurat method (Marsaglia & Tsang 2000, 256 layers):
    /// one draw of this stream picks the layer (top 8 bits) and a signed abscissa (low 52 bits,
    /// [`Ziggurat::candidate`]); the rare draws outside a layer's rectangle are completed by
    /// [`SplitMix::normal_rejected`] on the second stream `wedge`. So this stream gives exactly
    /// one draw per deviate, and the synthesis can take a block's first tries at once and
    /// complete the rejected ones afterwards, in order. (It runs these steps four lanes at a
    /// time; the tests check it against this.)
    #[cfg(test)]
    fn normal(&mut self, wedge: &mut SplitMix, zig: &Ziggurat) -> f64 {
        let bits = self.next_u64();
        let (x, accepted) = zig.candidate(bits);
        if accepted {
            x
        } else {
            wedge.normal_rejected(zig, bits)
        }
    }
}

/// Layers of the ziggurat.
const LAYERS: usize = 256;

/// A draw's top 8 bits pick the layer: the shift that leaves them.
const LAYER_SHIFT: u32 = 56;

/// A draw's low 52 bits: the abscissa's mantissa.
const MANTISSA: u64 = (1 << 52) - 1;

/// The ziggurat's right edge R for 256 layers (Marsaglia & Tsang 2000) and the area V of each
/// layer, V = R·f(R) + ∫_R^∞ f(x) dx = R·e^(−R²/2) + √(π/2)·erfc(R/√2) for f(x) = e^(−x²/2)
/// (evaluated in double precision; the layers built from it close at the top to 1.4e-13:
/// the top layer's area x₂₅₅·(1 − f(x₂₅₅)) is V). About 1.5 % of draws fall outside their
/// layer's rectangle.
const ZIGGURAT_R: f64 = 3.654_152_885_361_009;
const ZIGGURAT_V: f64 = 4.928_673_233_974_658e-3;

/// The ziggurat's layer edges x₀ > x₁ = R > … > x₂₅₆ = 0 and f(xᵢ) = exp(−xᵢ²/2), built once:
/// x₀ = V/f(R), x_{i+1} = f⁻¹(f(xᵢ) + V/xᵢ).
#[derive(Debug, Clone)]
struct Ziggurat {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
}

impl Ziggurat {
    fn new() -> Self {
        let density = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; LAYERS + 1];
        x[0] = ZIGGURAT_V / density(ZIGGURAT_R);
        x[1] = ZIGGURAT_R;
        for i in 1..LAYERS - 1 {
            x[i + 1] = (-2.0 * (ZIGGURAT_V / x[i] + density(x[i])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        let mut f = [0.0; LAYERS + 1];
        for (fi, xi) in f.iter_mut().zip(&x) {
            *fi = density(*xi);
        }
        // The base layer is a rectangle of height f(R) plus the tail: its "f(x₀)" is 0.
        f[0] = 0.0;
        Self { x, f }
    }

    /// The ziggurat's first try with the draw `bits`: the layer i from the top 8 bits, u in
    /// [−1, 1) from the low 52 (as the mantissa of a number in [2, 4), less 3), the abscissa
    /// x = u·xᵢ, and whether it lies inside the layer's rectangle, |x| < xᵢ₊₁ (the fast
    /// path, about 98.5 % of draws). Branch-free, so a block of draws vectorises.
    #[inline(always)]
    fn candidate(&self, bits: u64) -> (f64, bool) {
        let layer = (bits >> LAYER_SHIFT) as usize;
        let u = f64::from_bits(0x4000_0000_0000_0000 | (bits & MANTISSA)) - 3.0;
        let x = u * self.x[layer];
        (x, x.abs() < self.x[layer + 1])
    }
}

/// One stage of a component's filter.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// x' = −a·x + u (a pole at −a with unit input).
    Pole(f64),
    /// x' = −a·(x − u) (a pole at −a with unit DC gain).
    UnitPole(f64),
    /// y = u − (x' = −a·(x − u)): the first-order high-pass s/(s + a).
    HighPass(f64),
}

/// A component's noise density A [m²·rad/m] and stages (module docs).
fn filter_of(spectrum: &Spectrum, component: Component, omega_min: f64) -> (f64, Vec<Stage>) {
    // The one-sided densities at Ω → the constant of Ωc²/(…) follow from Spectrum::density:
    // recover A from the density at a reference Ω, which keeps the constants in one place.
    let reference = 1.0;
    let w2 = reference * reference;
    match spectrum.kind() {
        SpectrumKind::Erri(_) => {
            let (c, r, s) = (ERRI_OMEGA_C, ERRI_OMEGA_R, ERRI_OMEGA_S);
            let base = c * c / ((w2 + r * r) * (w2 + c * c));
            let hp = w2 / (w2 + s * s);
            match component {
                Component::Level | Component::Alignment => (
                    spectrum.density(component, reference) / base,
                    vec![Stage::Pole(r), Stage::UnitPole(c)],
                ),
                Component::CrossLevel | Component::Gauge => (
                    spectrum.density(component, reference) / (base * hp),
                    vec![Stage::Pole(r), Stage::UnitPole(c), Stage::HighPass(s)],
                ),
            }
        }
        SpectrumKind::Fra(class) => {
            let c = FRA_OMEGA_C;
            match component {
                Component::Level | Component::Alignment => (
                    spectrum.density(component, reference) * w2 * (w2 + c * c) / (c * c),
                    vec![Stage::Pole(omega_min / 100.0), Stage::UnitPole(c)],
                ),
                Component::CrossLevel | Component::Gauge => {
                    let s = FRA[usize::from(class - 1)].2;
                    (
                        spectrum.density(component, reference) * (w2 + c * c) * (w2 + s * s)
                            / (c * c),
                        vec![Stage::Pole(s), Stage::UnitPole(c)],
                    )
                }
            }
        }
    }
}

/// The coefficients of a second-order Butterworth section (bilinear transform), run in direct
/// form II transposed.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// Low-pass (`high` false) or high-pass at the angular wavenumber `cutoff` [rad/m] for the
    /// sample spacing `step` [m].
    fn butterworth(cutoff: f64, step: f64, high: bool) -> Self {
        let k = (0.5 * cutoff * step).tan();
        let (k2, q) = (k * k, std::f64::consts::SQRT_2);
        let norm = 1.0 / (1.0 + q * k + k2);
        let b = if high {
            [norm, -2.0 * norm, norm]
        } else {
            [k2 * norm, 2.0 * k2 * norm, k2 * norm]
        };
        Self {
            b,
            a: [2.0 * (k2 - 1.0) * norm, (1.0 - q * k + k2) * norm],
        }
    }
}

/// Synthesise the four components of `spectrum` on s = from, from + step, …, to [m].
///
/// # Errors
/// As [`steps`] for the range; [`TrackError::Invalid`] for a bad band, a band whose shortest
/// wavelength is below two steps (beyond the Nyquist wavenumber), or zero cosines.
///
/// # Examples
/// ```
/// use raildyn_track::spectrum::{Component, Spectrum};
/// use raildyn_track::synthesis::{SynthesisOptions, synthesize};
///
/// let erri = Spectrum::from_name("erri-high", 1.0)?;
/// let a = synthesize(&erri, 0.0, 1000.0, 0.25, &SynthesisOptions { seed: 7, ..SynthesisOptions::default() })?;
/// let b = synthesize(&erri, 0.0, 1000.0, 0.25, &SynthesisOptions { seed: 7, ..SynthesisOptions::default() })?;
/// assert_eq!(a.len(), 4001);
/// assert!(a.level.iter().zip(&b.level).all(|(x, y)| x.to_bits() == y.to_bits()));
/// # Ok::<(), raildyn_track::TrackError>(())
/// ```
pub fn synthesize(
    spectrum: &Spectrum,
    from: f64,
    to: f64,
    step: f64,
    options: &SynthesisOptions,
) -> Result<Irregularities> {
    let mut out = Irregularities::zero(from, step, 0);
    synthesize_into(spectrum, from, to, step, options, &mut out)?;
    Ok(out)
}

/// [`synthesize`] into `out`, whose four vectors are cleared and refilled: their memory is
/// reused, so a sweep over many tracks allocates (and the system maps) it once.
///
/// # Errors
/// As [`synthesize`]; `out` is left unchanged on an error.
///
/// # Examples
/// ```
/// use raildyn_track::spectrum::Spectrum;
/// use raildyn_track::synthesis::{Irregularities, SynthesisOptions, synthesize, synthesize_into};
///
/// let erri = Spectrum::from_name("erri-low", 1.0)?;
/// let options = SynthesisOptions::default();
/// let mut track = Irregularities::zero(0.0, 0.25, 0);
/// for seed in 0..3 {
///     let options = SynthesisOptions { seed, ..options };
///     synthesize_into(&erri, 0.0, 500.0, 0.25, &options, &mut track)?;
///     assert_eq!(track, synthesize(&erri, 0.0, 500.0, 0.25, &options)?);
/// }
/// # Ok::<(), raildyn_track::TrackError>(())
/// ```
pub fn synthesize_into(
    spectrum: &Spectrum,
    from: f64,
    to: f64,
    step: f64,
    options: &SynthesisOptions,
    out: &mut Irregularities,
) -> Result<()> {
    let n = steps(from, to, step)? + 1;
    let (shortest, longest) = check_band(options.band.0, options.band.1)?;
    if shortest < 2.0 * step {
        return Err(TrackError::Invalid {
            name: "shortest wavelength of the band [m] (at least two steps)",
            expected: "≥ 2·Δs",
            value: shortest,
        });
    }
    if let Method::SumOfCosines { terms: 0 } = options.method {
        return Err(TrackError::Invalid {
            name: "number of cosines",
            expected: "at least 1",
            value: 0.0,
        });
    }
    let (omega_min, omega_max) = (2.0 * PI / longest, 2.0 * PI / shortest);
    (out.start, out.step) = (from, step);
    let components = [
        &mut out.level,
        &mut out.alignment,
        &mut out.cross_level,
        &mut out.gauge,
    ];
    match options.method {
        Method::SumOfCosines { terms } => {
            for (component, z) in Component::ALL.into_iter().zip(components) {
                let mut rng = SplitMix::for_component(options.seed, component);
                z.clear();
                z.resize(n, 0.0);
                cosines(
                    spectrum,
                    component,
                    (omega_min, omega_max),
                    terms,
                    from,
                    step,
                    z,
                    &mut rng,
                );
            }
        }
        Method::FilteredNoise => {
            Plan::new(spectrum, (omega_min, omega_max), step, options.seed)
                .run_widest(n, components);
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn cosines(
    spectrum: &Spectrum,
    component: Component,
    (omega_min, omega_max): (f64, f64),
    terms: usize,
    from: f64,
    step: f64,
    z: &mut [f64],
    rng: &mut SplitMix,
) {
    let (a, b) = (omega_min.ln(), omega_max.ln());
    #[allow(clippy::cast_precision_loss)]
    let width = (b - a) / terms as f64;
    for k in 0..terms {
        #[allow(clippy::cast_precision_loss)]
        let (lo, hi) = (
            (a + width * k as f64).exp(),
            (a + width * (k + 1) as f64).exp(),
        );
        let omega = lo + (hi - lo) * rng.uniform();
        let phase = 2.0 * PI * rng.uniform();
        let amplitude = (2.0 * spectrum.density(component, omega) * (hi - lo)).sqrt();
        // cos(Ω(s₀ + iΔs) + φ) by rotation, re-anchored every 1024 points against drift.
        let (c, s) = ((omega * step).cos(), (omega * step).sin());
        let (mut re, mut im) = (0.0, 0.0);
        for (i, value) in z.iter_mut().enumerate() {
            if i % 1024 == 0 {
                #[allow(clippy::cast_precision_loss)]
                let angle = omega * (from + step * i as f64) + phase;
                (re, im) = (angle.cos(), angle.sin());
            }
            *value += amplitude * re;
            (re, im) = (re * c - im * s, re * s + im * c);
        }
    }
}

/// A first-order section in the generic form y = c₀·u + c₁·x, x ← d·x + e·u: a pole
/// (y = x; exact for a held input), a unit-gain pole, a high-pass s/(s + a) (bilinear:
/// y_n = g·(u_n − u_{n−1}) + p·y_{n−1}, g = 1/(1 + aΔs/2), p = (1 − aΔs/2)/(1 + aΔs/2)), or the
/// identity (to pad a component's chain to the common length).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Generic {
    c0: f64,
    c1: f64,
    d: f64,
    e: f64,
}

impl Generic {
    const IDENTITY: Self = Self {
        c0: 1.0,
        c1: 0.0,
        d: 0.0,
        e: 0.0,
    };

    /// A stage discretised exactly for a sample held over `step` [m].
    fn from_stage(stage: Stage, step: f64) -> Self {
        let pole = |a: f64| (-a * step).exp();
        match stage {
            Stage::Pole(a) => Self {
                c0: 0.0,
                c1: 1.0,
                d: pole(a),
                e: (1.0 - pole(a)) / a,
            },
            Stage::UnitPole(a) => Self {
                c0: 0.0,
                c1: 1.0,
                d: pole(a),
                e: 1.0 - pole(a),
            },
            // The high-pass by the bilinear transform: its input is the smooth output of the
            // low-pass stages, not a held sample (held, its steps would pass whole).
            Stage::HighPass(a) => {
                let (g, p) = (
                    1.0 / (1.0 + 0.5 * a * step),
                    (1.0 - 0.5 * a * step) / (1.0 + 0.5 * a * step),
                );
                Self {
                    c0: g,
                    c1: 1.0,
                    d: p,
                    e: g * (p - 1.0),
                }
            }
        }
    }
}

/// Samples per block of [`run`]: the block's noise, then its filtered values, in buffers of
/// 8 KiB each (in L1), then copied out to the four components.
const BLOCK: usize = 256;

/// Generic first-order sections per component (the longest chain, ERRI cross level and gauge).
const STAGES: usize = 3;

/// The sections every chain starts with that are poles ([`Stage::Pole`], [`Stage::UnitPole`]).
const POLES: usize = 2;

/// One value per component, in [`Component::ALL`] order: the four lanes synthesised side by
/// side.
type Lanes = [f64; 4];

/// Four lanes and the arithmetic of the synthesis: 256-bit vectors where the machine has AVX2
/// ([`pulp::x86::V3`]), four scalars otherwise ([`Portable`]). Both perform the same integer
/// operations and the same IEEE-754 multiplications, additions and subtractions lane by lane,
/// never a fused multiply–add, so they give the same bits.
trait Quad: Copy {
    /// Four f64.
    type V: Copy;
    /// Four u64.
    type U: Copy;
    fn load(self, a: Lanes) -> Self::V;
    fn store(self, v: Self::V) -> Lanes;
    fn load_u(self, a: [u64; 4]) -> Self::U;
    fn store_u(self, v: Self::U) -> [u64; 4];
    fn splat(self, x: f64) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// Each lane's xoshiro256+ output and step ([`Xoshiro::next_u64`]), the state's four words
    /// one vector each.
    fn next_bits(self, state: &mut [Self::U; 4]) -> Self::U;
    /// Each lane's u in [−1, 1) of [`Ziggurat::candidate`]: the low 52 bits as the mantissa
    /// of a number in [2, 4), less 3.
    fn abscissa(self, bits: Self::U) -> Self::V;
    /// Whether |x| < bound in every lane.
    fn all_inside(self, x: Self::V, bound: Self::V) -> bool;
}

/// Four scalars: the [`Quad`] of machines without AVX2.
#[derive(Debug, Clone, Copy)]
struct Portable;

impl Quad for Portable {
    type V = Lanes;
    type U = [u64; 4];
    #[inline(always)]
    fn load(self, a: Lanes) -> Lanes {
        a
    }
    #[inline(always)]
    fn store(self, v: Lanes) -> Lanes {
        v
    }
    #[inline(always)]
    fn load_u(self, a: [u64; 4]) -> [u64; 4] {
        a
    }
    #[inline(always)]
    fn store_u(self, v: [u64; 4]) -> [u64; 4] {
        v
    }
    #[inline(always)]
    fn splat(self, x: f64) -> Lanes {
        [x; 4]
    }
    #[inline(always)]
    fn add(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] + b[k])
    }
    #[inline(always)]
    fn sub(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] - b[k])
    }
    #[inline(always)]
    fn mul(self, a: Lanes, b: Lanes) -> Lanes {
        std::array::from_fn(|k| a[k] * b[k])
    }
    #[inline(always)]
    fn next_bits(self, state: &mut [[u64; 4]; 4]) -> [u64; 4] {
        let mut out = [0; 4];
        for (k, o) in out.iter_mut().enumerate() {
            let mut lane = Xoshiro([state[0][k], state[1][k], state[2][k], state[3][k]]);
            *o = lane.next_u64();
            for (w, word) in state.iter_mut().enumerate() {
                word[k] = lane.0[w];
            }
        }
        out
    }
    #[inline(always)]
    fn abscissa(self, bits: [u64; 4]) -> Lanes {
        bits.map(|b| f64::from_bits(0x4000_0000_0000_0000 | (b & MANTISSA)) - 3.0)
    }
    #[inline(always)]
    fn all_inside(self, x: Lanes, bound: Lanes) -> bool {
        x.iter().zip(&bound).all(|(x, b)| x.abs() < *b)
    }
}

#[cfg(target_arch = "x86_64")]
impl Quad for pulp::x86::V3 {
    type V = pulp::f64x4;
    type U = pulp::u64x4;
    #[inline(always)]
    fn load(self, a: Lanes) -> pulp::f64x4 {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn store(self, v: pulp::f64x4) -> Lanes {
        pulp::bytemuck::cast(v)
    }
    #[inline(always)]
    fn load_u(self, a: [u64; 4]) -> pulp::u64x4 {
        pulp::bytemuck::cast(a)
    }
    #[inline(always)]
    fn store_u(self, v: pulp::u64x4) -> [u64; 4] {
        pulp::bytemuck::cast(v)
    }
    #[inline(always)]
    fn splat(self, x: f64) -> pulp::f64x4 {
        self.splat_f64x4(x)
    }
    #[inline(always)]
    fn add(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.add_f64x4(a, b)
    }
    #[inline(always)]
    fn sub(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.sub_f64x4(a, b)
    }
    #[inline(always)]
    fn mul(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.mul_f64x4(a, b)
    }
    #[inline(always)]
    fn next_bits(self, s: &mut [pulp::u64x4; 4]) -> pulp::u64x4 {
        let result = self.wrapping_add_u64x4(s[0], s[3]);
        let t = self.shl_const_u64x4::<17>(s[1]);
        s[2] = self.xor_u64x4(s[2], s[0]);
        s[3] = self.xor_u64x4(s[3], s[1]);
        s[1] = self.xor_u64x4(s[1], s[2]);
        s[0] = self.xor_u64x4(s[0], s[3]);
        s[2] = self.xor_u64x4(s[2], t);
        s[3] = self.or_u64x4(
            self.shl_const_u64x4::<45>(s[3]),
            self.shr_const_u64x4::<19>(s[3]),
        );
        result
    }
    #[inline(always)]
    fn abscissa(self, bits: pulp::u64x4) -> pulp::f64x4 {
        let m = self.or_u64x4(
            self.and_u64x4(bits, self.splat_u64x4(MANTISSA)),
            self.splat_u64x4(0x4000_0000_0000_0000),
        );
        self.sub_f64x4(pulp::bytemuck::cast(m), self.splat_f64x4(3.0))
    }
    #[inline(always)]
    fn all_inside(self, x: pulp::f64x4, bound: pulp::f64x4) -> bool {
        let magnitude = self.and_f64x4(x, pulp::bytemuck::cast(self.splat_u64x4(!(1 << 63))));
        let inside = self.cmp_lt_f64x4(magnitude, bound);
        self.avx._mm256_movemask_pd(pulp::bytemuck::cast(inside)) == 0b1111
    }
}

/// The coefficients of the four components' filters, by field and lane.
#[derive(Debug, Clone, Copy)]
struct Chain {
    /// Generic sections (`Generic`'s c₀, c₁, d, e).
    c0: [Lanes; STAGES],
    c1: [Lanes; STAGES],
    d: [Lanes; STAGES],
    e: [Lanes; STAGES],
    /// The band-edge biquads, high-pass then low-pass (the same for every lane).
    edges: [Biquad; 2],
}

/// The loop of the filtered-noise synthesis, a block of samples at a time: the first tries of
/// the ziggurat for the four lanes at once (a xoshiro256+ step of the four streams,
/// [`Ziggurat::candidate`]), then the rare rejected lanes completed in order from their wedge
/// streams ([`SplitMix::normal`]), then the chain. `run_in` samples are dropped, `n` appended
/// to each of `out` (empty, with room for `n`: written once, never zeroed first).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn run<Q: Quad>(
    q: Q,
    chain: &Chain,
    zig: &Ziggurat,
    streams: [Xoshiro; 4],
    mut wedges: [SplitMix; 4],
    sigma: Lanes,
    run_in: usize,
    n: usize,
    out: &mut [&mut Vec<f64>; 4],
) {
    let v = |a: [Lanes; STAGES]| a.map(|lanes| q.load(lanes));
    let (c0, c1, d, e) = (v(chain.c0), v(chain.c1), v(chain.d), v(chain.e));
    let edge = chain
        .edges
        .map(|b| (b.b.map(|x| q.splat(x)), b.a.map(|x| q.splat(x))));
    let (scale, sigma) = (sigma, q.load(sigma));
    let mut state: [Q::U; 4] = std::array::from_fn(|w| q.load_u(streams.clone().map(|s| s.0[w])));
    let mut x = [q.splat(0.0); STAGES];
    let mut z = [[q.splat(0.0); 2]; 2];
    let (mut noise, mut filtered) = ([[0.0_f64; 4]; BLOCK], [[0.0_f64; 4]; BLOCK]);
    let (mut bits, mut rejected) = ([[0_u64; 4]; BLOCK], [false; BLOCK]);
    let total = run_in + n;
    let mut first = 0;
    while first < total {
        let len = BLOCK.min(total - first);
        // The block's white noise first, then its filtering: two loops whose iterations are
        // each short and independent but for a few states, so that the processor overlaps
        // many of them (one loop doing both has too long a chain per sample to overlap).
        for (w, (raw, rejected)) in noise[..len]
            .iter_mut()
            .zip(bits.iter_mut().zip(&mut rejected[..len]))
        {
            // One draw per lane, the ziggurat's rectangle test in all four at once; no branch.
            let draw = q.next_bits(&mut state);
            *raw = q.store_u(draw);
            let layer = raw.map(|b| (b >> LAYER_SHIFT) as usize);
            let width = q.load(layer.map(|i| zig.x[i]));
            let inner = q.load(layer.map(|i| zig.x[i + 1]));
            let normal = q.mul(q.abscissa(draw), width);
            *rejected = !q.all_inside(normal, inner);
            *w = q.store(q.mul(sigma, normal));
        }
        // The rejected first tries (about 1 % of draws), in order, from the wedge streams.
        for ((w, raw), _) in noise[..len]
            .iter_mut()
            .zip(&bits)
            .zip(&rejected[..len])
            .filter(|(_, rejected)| **rejected)
        {
            for k in 0..4 {
                if !zig.candidate(raw[k]).1 {
                    w[k] = scale[k] * wedges[k].normal_rejected(zig, raw[k]);
                }
            }
        }
        for (y_out, w) in filtered[..len].iter_mut().zip(&noise[..len]) {
            let mut u = q.load(*w);
            // Every chain starts with two poles (`filter_of`), whose output is their state:
            // c₀·u + c₁·x = 0·u + 1·x = x exactly, so those two multiplications are skipped.
            for s in 0..POLES {
                let y = x[s];
                x[s] = q.add(q.mul(d[s], x[s]), q.mul(e[s], u));
                u = y;
            }
            for s in POLES..STAGES {
                let y = q.add(q.mul(c0[s], u), q.mul(c1[s], x[s]));
                x[s] = q.add(q.mul(d[s], x[s]), q.mul(e[s], u));
                u = y;
            }
            for ((b, a), z) in edge.iter().zip(&mut z) {
                let y = q.add(q.mul(b[0], u), z[0]);
                // The feedback last: the recurrence through y is one multiply and one add.
                z[0] = q.sub(q.add(q.mul(b[1], u), z[1]), q.mul(a[0], y));
                z[1] = q.sub(q.mul(b[2], u), q.mul(a[1], y));
                u = y;
            }
            *y_out = q.store(u);
        }
        if first + len > run_in {
            let kept = &filtered[run_in.saturating_sub(first)..len];
            for (k, component) in out.iter_mut().enumerate() {
                component.extend(kept.iter().map(|y| y[k]));
            }
        }
        first += len;
    }
}

/// Everything the filtered-noise loop needs, prepared once: the chain, the noise scales,
/// the streams, the ziggurat and the run-in.
struct Plan {
    chain: Chain,
    zig: Ziggurat,
    streams: [Xoshiro; 4],
    /// The second streams, for the ziggurat's rejected draws ([`Xoshiro::normal`]).
    wedges: [SplitMix; 4],
    /// Standard deviation of each lane's white noise (√(π·A/Δs)) [m].
    sigma: Lanes,
    /// Samples run through the chain and dropped before the first kept one.
    run_in: usize,
}

impl Plan {
    fn new(spectrum: &Spectrum, (omega_min, omega_max): (f64, f64), step: f64, seed: u64) -> Self {
        let mut sections = [[Generic::IDENTITY; 4]; STAGES];
        let mut sigma = [0.0; 4];
        let mut slowest = omega_min;
        for (k, component) in Component::ALL.into_iter().enumerate() {
            let (density, stages) = filter_of(spectrum, component, omega_min);
            sigma[k] = (PI * density / step).sqrt();
            for (j, stage) in stages.iter().enumerate() {
                sections[j][k] = Generic::from_stage(*stage, step);
                let a = match *stage {
                    Stage::Pole(a) | Stage::UnitPole(a) | Stage::HighPass(a) => a,
                };
                // Run-in: ten time constants of the slowest stage that the band passes (FRA's
                // leaky integrator is slower, but the high-pass edge removes what it holds).
                if a > omega_min / 50.0 {
                    slowest = slowest.min(a);
                }
            }
        }
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let run_in = (10.0 / (slowest * step)).ceil() as usize;
        debug_assert!(
            sections[..POLES]
                .iter()
                .flatten()
                .all(|g| g.c0.to_bits() == 0 && g.c1.to_bits() == 1.0_f64.to_bits())
        );
        let field = |f: fn(&Generic) -> f64| sections.map(|lanes| lanes.map(|g| f(&g)));
        Self {
            chain: Chain {
                c0: field(|g| g.c0),
                c1: field(|g| g.c1),
                d: field(|g| g.d),
                e: field(|g| g.e),
                edges: [
                    Biquad::butterworth(omega_min, step, true),
                    Biquad::butterworth(omega_max, step, false),
                ],
            },
            zig: Ziggurat::new(),
            streams: Component::ALL.map(|component| Xoshiro::for_component(seed, component)),
            wedges: Component::ALL.map(|component| SplitMix::wedge_for_component(seed, component)),
            sigma,
            run_in,
        }
    }

    /// `n` samples of the four components with the [`Quad`] `q` into `out` (cleared first).
    #[inline(always)]
    fn run<Q: Quad>(&self, q: Q, n: usize, mut out: [&mut Vec<f64>; 4]) {
        for z in &mut out {
            z.clear();
            z.reserve(n);
        }
        run(
            q,
            &self.chain,
            &self.zig,
            self.streams.clone(),
            self.wedges.clone(),
            self.sigma,
            self.run_in,
            n,
            &mut out,
        );
    }

    /// [`Plan::run`] with the widest [`Quad`] the machine has, chosen at run time: compiled
    /// for AVX2 inside [`pulp::x86::V3::vectorize`] where it is available.
    fn run_widest(&self, n: usize, out: [&mut Vec<f64>; 4]) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = raildyn_simd::v3() {
            v3.vectorize(|| self.run(v3, n, out));
            return;
        }
        self.run(Portable, n, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sample variance of a band-limited synthesis against the variance it must have: the
    /// spectrum's integral over the band for the sum of cosines, and that integral weighted by
    /// the band edges' second-order Butterworth responses, (Ω/Ω_l)⁴/(1 + (Ω/Ω_l)⁴) and
    /// 1/(1 + (Ω/Ω_h)⁴), for the filtered noise. Over 40 km at 0.2 m, six seeds gave ratios
    /// within ±2.9 % for the filtered noise (its power sits near the 25 m edge, an effective
    /// bandwidth of about 0.3 rad/m: a standard error of √(2π/(L·B)) ≈ 2.3 %) and ±1.0 % for
    /// the cosines (whose amplitudes are not random); tolerances 8 % and 3 %.
    #[test]
    fn band_variance_of_long_tracks_matches_the_spectrum() {
        use crate::spectrum::integrate_log;
        let spectrum = Spectrum::from_name("erri-high", 1.0).unwrap();
        let (lo, hi) = (2.0 * PI / 25.0, 2.0 * PI / 3.0);
        for method in [Method::FilteredNoise, Method::SumOfCosines { terms: 500 }] {
            let options = SynthesisOptions {
                seed: 42,
                band: (3.0, 25.0),
                method,
            };
            let track = synthesize(&spectrum, 0.0, 40_000.0, 0.2, &options).unwrap();
            for component in Component::ALL {
                let z = track.component(component);
                #[allow(clippy::cast_precision_loss)]
                let variance = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
                let expected = match method {
                    Method::SumOfCosines { .. } => {
                        spectrum.band_sigma(component, 3.0, 25.0).unwrap().powi(2)
                    }
                    Method::FilteredNoise => integrate_log(
                        |w| {
                            let (h, l) = ((w / lo).powi(4), (w / hi).powi(4));
                            spectrum.density(component, w) * h / (1.0 + h) / (1.0 + l)
                        },
                        1e-4_f64.ln(),
                        100.0_f64.ln(),
                    ),
                };
                let tolerance = match method {
                    Method::FilteredNoise => 0.08,
                    Method::SumOfCosines { .. } => 0.03,
                };
                assert!(
                    (variance / expected - 1.0).abs() < tolerance,
                    "{method:?} {component:?}: {variance} vs {expected}"
                );
            }
        }
    }

    /// Without band edges close to it, the filtered noise gives the closed-form total variance
    /// of the ERRI level spectrum, σ² = π·A·Ωc/(2Ωr(Ωr + Ωc)), with the band opened to 0.2–20 000 m.
    #[test]
    fn filtered_noise_has_the_closed_form_variance() {
        let spectrum = Spectrum::from_name("erri-low", 1.0).unwrap();
        let options = SynthesisOptions {
            seed: 3,
            band: (0.2, 20_000.0),
            method: Method::FilteredNoise,
        };
        let track = synthesize(&spectrum, 0.0, 200_000.0, 0.05, &options).unwrap();
        let z = &track.level;
        #[allow(clippy::cast_precision_loss)]
        let variance = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        let (c, r) = (0.8246_f64, 0.0206_f64);
        let analytic = PI * 4.032e-7 * c / (2.0 * r * (r + c));
        // Correlation length 1/Ωr ≈ 49 m over 200 km: a relative standard error of about
        // √(2·49/200 000) = 0.022; tolerance 0.1.
        assert!(
            (variance / analytic - 1.0).abs() < 0.1,
            "{variance} vs {analytic}"
        );
    }

    /// The ziggurat's deviates: mean 0, variance 1, kurtosis 3 and the two-sided tail beyond
    /// 3 (0.2700 %) within five standard errors of 10⁶ draws; the tail beyond R is reached.
    #[test]
    fn ziggurat_deviates_are_standard_normal() {
        let zig = Ziggurat::new();
        assert!((zig.x[1] - ZIGGURAT_R).abs() < 1e-15 && zig.x[255] > 0.0 && zig.x[255] < 0.3);
        // The layers close: the top one has the common area V.
        let top = zig.x[255] * (1.0 - zig.f[255]);
        assert!((top / ZIGGURAT_V - 1.0).abs() < 1e-11, "{top}");
        let mut rng = Xoshiro::for_component(99, Component::Level);
        let mut wedge = SplitMix::wedge_for_component(99, Component::Level);
        let n = 1_000_000;
        let draws: Vec<f64> = (0..n).map(|_| rng.normal(&mut wedge, &zig)).collect();
        let nf = f64::from(n);
        let mean = draws.iter().sum::<f64>() / nf;
        let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / nf;
        let kurtosis = draws.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf / (var * var);
        #[allow(clippy::cast_precision_loss)]
        let beyond_3 = draws.iter().filter(|x| x.abs() > 3.0).count() as f64 / nf;
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
        assert!(
            (kurtosis - 3.0).abs() < 5.0 * (24.0 / nf).sqrt(),
            "kurtosis {kurtosis}"
        );
        let p = 0.002_699_796;
        assert!(
            (beyond_3 - p).abs() < 5.0 * (p / nf).sqrt(),
            "tail {beyond_3}"
        );
        assert!(draws.iter().any(|x| x.abs() > ZIGGURAT_R));
    }

    /// The four lanes, as vectors (AVX2 where the machine has it) or as scalars, give the bits
    /// of the plain algorithm: one component at a time, one [`SplitMix::normal`] after another,
    /// every section in its generic form. For all four ERRI and FRA component kinds, over
    /// 100 000 samples (about 5 000 rejected first tries, some in the tail).
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn lanes_give_the_bits_of_one_component_at_a_time() {
        for name in ["erri-high", "fra-4"] {
            let spectrum = Spectrum::from_name(name, 1.0).unwrap();
            let plan = Plan::new(&spectrum, (2.0 * PI / 150.0, 2.0 * PI), 0.05, 5);
            let n = 100_000;
            let (mut widest, mut portable): ([Vec<f64>; 4], [Vec<f64>; 4]) = Default::default();
            plan.run_widest(n, widest.each_mut());
            plan.run(Portable, n, portable.each_mut());
            let c = &plan.chain;
            for k in 0..4 {
                let (mut rng, mut wedge) = (plan.streams[k].clone(), plan.wedges[k].clone());
                let (mut x, mut z) = ([0.0; STAGES], [[0.0; 2]; 2]);
                let mut reference = Vec::with_capacity(n);
                for i in 0..plan.run_in + n {
                    let mut u = plan.sigma[k] * rng.normal(&mut wedge, &plan.zig);
                    for s in 0..STAGES {
                        let y = c.c0[s][k] * u + c.c1[s][k] * x[s];
                        x[s] = c.d[s][k] * x[s] + c.e[s][k] * u;
                        u = y;
                    }
                    for (edge, z) in c.edges.iter().zip(&mut z) {
                        let y = edge.b[0] * u + z[0];
                        z[0] = (edge.b[1] * u + z[1]) - edge.a[0] * y;
                        z[1] = edge.b[2] * u - edge.a[1] * y;
                        u = y;
                    }
                    if i >= plan.run_in {
                        reference.push(u);
                    }
                }
                for (path, lanes) in [("widest", &widest), ("portable", &portable)] {
                    assert_eq!(lanes[k].len(), n);
                    let first = lanes[k]
                        .iter()
                        .zip(&reference)
                        .position(|(a, b)| a.to_bits() != b.to_bits());
                    assert_eq!(first, None, "{name} lane {k} {path}");
                }
            }
        }
    }

    #[test]
    fn reseeding_is_bit_identical_and_seeds_differ() {
        let spectrum = Spectrum::from_name("fra-5", 1.0).unwrap();
        for method in [Method::FilteredNoise, Method::SumOfCosines { terms: 50 }] {
            let options = SynthesisOptions {
                seed: 11,
                method,
                ..SynthesisOptions::default()
            };
            let a = synthesize(&spectrum, 0.0, 500.0, 0.05, &options).unwrap();
            let b = synthesize(&spectrum, 0.0, 500.0, 0.05, &options).unwrap();
            for c in Component::ALL {
                assert!(
                    a.component(c)
                        .iter()
                        .zip(b.component(c))
                        .all(|(x, y)| x.to_bits() == y.to_bits())
                );
            }
            let other = SynthesisOptions {
                seed: 12,
                ..options
            };
            let d = synthesize(&spectrum, 0.0, 500.0, 0.05, &other).unwrap();
            assert!(
                a.level
                    .iter()
                    .zip(&d.level)
                    .any(|(x, y)| x.to_bits() != y.to_bits())
            );
            // The components draw from their own streams.
            assert!(
                a.level
                    .iter()
                    .zip(&a.alignment)
                    .any(|(x, y)| x.to_bits() != y.to_bits())
            );
        }
    }

    #[test]
    fn bad_ranges_and_bands_are_named() {
        let spectrum = Spectrum::from_name("erri-low", 1.0).unwrap();
        let options = SynthesisOptions::default();
        assert!(matches!(
            synthesize(&spectrum, 0.0, 10.0, 0.3, &options),
            Err(TrackError::Invalid {
                name: "step Δs [m] (dividing the range)",
                ..
            })
        ));
        assert!(matches!(
            synthesize(&spectrum, 0.0, 10.0, 0.6, &options),
            Err(TrackError::Invalid { .. })
        ));
        let coarse = SynthesisOptions {
            band: (0.5, 150.0),
            ..options
        };
        assert!(matches!(
            synthesize(&spectrum, 0.0, 10.0, 0.5, &coarse),
            Err(TrackError::Invalid { .. })
        ));
        assert_eq!(steps(0.0, 10_000.0, 0.05).unwrap(), 200_000);
    }

    #[test]
    fn defects_have_their_shapes() {
        let mut t = Irregularities::zero(0.0, 0.5, 401);
        t.add_defect(&Defect::Dip {
            centre: 50.0,
            length: 10.0,
            depth: 0.01,
        })
        .unwrap();
        t.add_defect(&Defect::SBend {
            centre: 100.0,
            length: 20.0,
            amplitude: 0.004,
        })
        .unwrap();
        t.add_defect(&Defect::GaugeRamp {
            start: 150.0,
            ramp: 5.0,
            hold: 10.0,
            change: -0.003,
        })
        .unwrap();
        let at = |values: &[f64], s: f64| values[(s / 0.5).round() as usize];
        assert!((at(&t.level, 50.0) + 0.01).abs() < 1e-15);
        assert!(at(&t.level, 45.0).abs() < 1e-15 && at(&t.level, 40.0) == 0.0);
        assert!((at(&t.alignment, 95.0) - 0.004).abs() < 1e-15);
        assert!((at(&t.alignment, 105.0) + 0.004).abs() < 1e-15);
        assert!((at(&t.gauge, 152.5) + 0.0015).abs() < 1e-15);
        assert!((at(&t.gauge, 160.0) + 0.003).abs() < 1e-15);
        assert!(at(&t.gauge, 171.0) == 0.0);
        assert!(matches!(
            t.add_defect(&Defect::Dip {
                centre: 1.0,
                length: 0.0,
                depth: 0.01
            }),
            Err(TrackError::Invalid {
                name: "dip length [m]",
                ..
            })
        ));
    }

    #[test]
    fn rails_follow_the_sign_contract() {
        let t = Irregularities {
            start: 0.0,
            step: 1.0,
            level: vec![1.0],
            alignment: vec![2.0],
            cross_level: vec![0.5],
            gauge: vec![0.2],
        };
        assert_eq!(t.rails(0), (1.25, 0.75, 1.9, 2.1));
    }
}
