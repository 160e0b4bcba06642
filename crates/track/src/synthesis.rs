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
//! Filtered white noise (the spectra are rational; the four components are filtered
//! interleaved, four recurrences in flight): white noise of two-sided density A/2 per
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
//! Each component draws from its own stream: SplitMix64 (Steele, Lea & Flood 2014) seeded with
//! the seed and the component, normal deviates by the ziggurat method (Marsaglia & Tsang 2000). The same seed gives
//! the same track bit for bit, whatever the thread count (components never share a stream); the
//! sums and filters use only IEEE-754 arithmetic and the platform's `exp`, `ln`, `sqrt`, `cos`.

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

/// SplitMix64: a 64-bit state advanced by a Weyl increment and mixed (Steele, Lea & Flood
/// 2014). Bit-identical everywhere.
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
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        #[allow(clippy::cast_precision_loss)]
        let x = (self.next_u64() >> 11) as f64;
        x * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate by the ziggurat method (Marsaglia & Tsang 2000, 128 layers):
    /// one 64-bit draw picks the layer (low 7 bits) and a signed abscissa (high 53 bits); the
    /// rare draws outside a layer's rectangle are tested against the density, and the base
    /// layer's tail beyond R is sampled exactly (Marsaglia 1964).
    fn normal(&mut self, zig: &Ziggurat) -> f64 {
        loop {
            let bits = self.next_u64();
            let layer = (bits & 0x7f) as usize;
            #[allow(clippy::cast_precision_loss)]
            let u = (bits >> 11) as f64 * (1.0 / (1u64 << 52) as f64) - 1.0;
            let x = u * zig.x[layer];
            if x.abs() < zig.x[layer + 1] {
                return x;
            }
            if layer == 0 {
                loop {
                    let a = -(1.0 - self.uniform()).ln() / ZIGGURAT_R;
                    let b = -(1.0 - self.uniform()).ln();
                    if 2.0 * b > a * a {
                        return if u < 0.0 {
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
        }
    }
}

/// The ziggurat's right edge R and layer area V for 128 layers (Marsaglia & Tsang 2000).
const ZIGGURAT_R: f64 = 3.442_619_855_899;
const ZIGGURAT_V: f64 = 9.912_563_035_262_17e-3;

/// The ziggurat's layer edges x₀ > x₁ = R > … > x₁₂₈ = 0 and f(xᵢ) = exp(−xᵢ²/2), built once:
/// x₀ = V/f(R), x_{i+1} = f⁻¹(f(xᵢ) + V/xᵢ).
#[derive(Debug, Clone)]
struct Ziggurat {
    x: [f64; 129],
    f: [f64; 129],
}

impl Ziggurat {
    fn new() -> Self {
        let density = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; 129];
        x[0] = ZIGGURAT_V / density(ZIGGURAT_R);
        x[1] = ZIGGURAT_R;
        for i in 1..127 {
            x[i + 1] = (-2.0 * (ZIGGURAT_V / x[i] + density(x[i])).ln()).sqrt();
        }
        x[128] = 0.0;
        let mut f = [0.0; 129];
        for (fi, xi) in f.iter_mut().zip(&x) {
            *fi = density(*xi);
        }
        // The base layer is a rectangle of height f(R) plus the tail: its "f(x₀)" is 0.
        f[0] = 0.0;
        Self { x, f }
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
    let n = steps(from, to, step)? + 1;
    let (shortest, longest) = check_band(options.band.0, options.band.1)?;
    if shortest < 2.0 * step {
        return Err(TrackError::Invalid {
            name: "shortest wavelength of the band [m] (at least two steps)",
            expected: "≥ 2·Δs",
            value: shortest,
        });
    }
    let (omega_min, omega_max) = (2.0 * PI / longest, 2.0 * PI / shortest);
    let mut out = Irregularities {
        start: from,
        step,
        level: Vec::new(),
        alignment: Vec::new(),
        cross_level: Vec::new(),
        gauge: Vec::new(),
    };
    match options.method {
        Method::SumOfCosines { terms } => {
            if terms == 0 {
                return Err(TrackError::Invalid {
                    name: "number of cosines",
                    expected: "at least 1",
                    value: 0.0,
                });
            }
            for component in Component::ALL {
                let mut rng = SplitMix::for_component(options.seed, component);
                *out.component_mut(component) = cosines(
                    spectrum,
                    component,
                    (omega_min, omega_max),
                    terms,
                    from,
                    step,
                    n,
                    &mut rng,
                );
            }
        }
        Method::FilteredNoise => {
            let [level, alignment, cross_level, gauge] =
                filtered_all(spectrum, (omega_min, omega_max), step, n, options.seed);
            (out.level, out.alignment, out.cross_level, out.gauge) =
                (level, alignment, cross_level, gauge);
        }
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn cosines(
    spectrum: &Spectrum,
    component: Component,
    (omega_min, omega_max): (f64, f64),
    terms: usize,
    from: f64,
    step: f64,
    n: usize,
    rng: &mut SplitMix,
) -> Vec<f64> {
    let mut z = vec![0.0; n];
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
    z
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

/// The four components by filtered noise, interleaved: each component's white noise from its
/// own stream, then every sample of the four runs through the same number of generic sections
/// and the two band-edge biquads, so that four independent recurrences are in flight at once.
fn filtered_all(
    spectrum: &Spectrum,
    (omega_min, omega_max): (f64, f64),
    step: f64,
    n: usize,
    seed: u64,
) -> [Vec<f64>; 4] {
    const STAGES: usize = 3;
    let zig = Ziggurat::new();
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
    let mut rngs = Component::ALL.map(|component| SplitMix::for_component(seed, component));
    // Coefficients by field and lane, states in locals: four lanes side by side.
    let field = |f: fn(&Generic) -> f64| sections.map(|lanes| lanes.map(|g| f(&g)));
    let (c0, c1, d, e) = (
        field(|g| g.c0),
        field(|g| g.c1),
        field(|g| g.d),
        field(|g| g.e),
    );
    let mut x = [[0.0_f64; 4]; STAGES];
    let edges = [
        Biquad::butterworth(omega_min, step, true),
        Biquad::butterworth(omega_max, step, false),
    ];
    let mut z = [[[0.0_f64; 4]; 2]; 2];
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
    for i in 0..run_in + n {
        let mut u = [0.0; 4];
        for k in 0..4 {
            u[k] = sigma[k] * rngs[k].normal(&zig);
        }
        for s in 0..STAGES {
            for k in 0..4 {
                let y = c0[s][k] * u[k] + c1[s][k] * x[s][k];
                x[s][k] = d[s][k] * x[s][k] + e[s][k] * u[k];
                u[k] = y;
            }
        }
        for (edge, z) in edges.iter().zip(&mut z) {
            for k in 0..4 {
                let y = edge.b[0] * u[k] + z[0][k];
                z[0][k] = edge.b[1] * u[k] - edge.a[0] * y + z[1][k];
                z[1][k] = edge.b[2] * u[k] - edge.a[1] * y;
                u[k] = y;
            }
        }
        if i >= run_in {
            for k in 0..4 {
                out[k][i - run_in] = u[k];
            }
        }
    }
    out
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
        assert!((zig.x[1] - ZIGGURAT_R).abs() < 1e-15 && zig.x[127] > 0.0 && zig.x[127] < 0.3);
        let mut rng = SplitMix::for_component(99, Component::Level);
        let n = 1_000_000;
        let draws: Vec<f64> = (0..n).map(|_| rng.normal(&zig)).collect();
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
