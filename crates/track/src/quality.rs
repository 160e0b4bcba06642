//! Track quality figures in the EN 13848 sense: the standard deviation of each irregularity
//! component in the wavelength bands D1 (3–25 m) and D2 (25–70 m), and the largest twist over a
//! base (default 3 m).
//!
//! # How the band is isolated
//! A zero-phase band-pass: eighth-order Butterworth high-pass at the band's longest wavelength
//! λ_l and eighth-order low-pass at its shortest λ_s (each four second-order sections, bilinear
//! transform with pre-warped cut-offs), run forward and backward, so that the phase cancels and
//! a sinusoid of wavelength λ keeps the amplitude
//! `1/(1 + (λ_s/λ)¹⁶) · 1/(1 + (λ/λ_l)¹⁶)`: −6 dB at the band's edges, 0.9995 in the middle of
//! the narrow D2 (λ = 41.8 m) and 0.99998 an octave inside either edge of D1. The signal is
//! extended at both ends by its odd reflection over three longest wavelengths against edge
//! transients (scipy's `filtfilt` padding). EN 13848-1 fixes the bands, not a public filter
//! design; this is the choice made here, and the tests pin it. σ is the root mean square of the
//! band-passed signal over the set less one longest wavelength at each end (where what is left
//! of the transients lives), or over the whole set if it is shorter than four of them.
//!
//! ```text
//! twist t(s; a) = c(s) − c(s − a)   (c the cross level, linear between samples)
//! ```

use crate::error::{Result, TrackError};
use crate::spectrum::{Component, check_band};
use crate::synthesis::Irregularities;
use std::f64::consts::PI;

/// EN 13848's band D1, 3–25 m [m].
pub const D1: (f64, f64) = (3.0, 25.0);
/// EN 13848's band D2, 25–70 m [m].
pub const D2: (f64, f64) = (25.0, 70.0);
/// The default twist base, 3 m [m].
pub const TWIST_BASE: f64 = 3.0;

/// σ [m] of one component in D1 and D2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandSigmas {
    /// σ in D1 (3–25 m) [m].
    pub d1: f64,
    /// σ in D2 (25–70 m) [m].
    pub d2: f64,
}

/// The quality figures of an irregularity set.
#[derive(Debug, Clone, PartialEq)]
pub struct Quality {
    /// Per component (level, alignment, cross level, gauge), its band σ.
    pub components: [(Component, BandSigmas); 4],
    /// Twist base a [m].
    pub twist_base: f64,
    /// The largest |c(s) − c(s − a)| [m].
    pub twist_max: f64,
}

/// A second-order section, direct form II transposed.
#[derive(Debug, Clone, Copy)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    /// A Butterworth section of quality factor q at the angular wavenumber `cutoff` [rad/m]
    /// for the spacing `step` [m]: low-pass, or high-pass if `high` (bilinear, pre-warped).
    fn new(cutoff: f64, step: f64, q: f64, high: bool) -> Self {
        let k = (0.5 * cutoff * step).tan();
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b = if high {
            [norm, -2.0 * norm, norm]
        } else {
            [k * k * norm, 2.0 * k * k * norm, k * k * norm]
        };
        Self {
            b,
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        }
    }

    fn run(&self, x: &mut [f64]) {
        let mut z = [0.0; 2];
        for v in x.iter_mut() {
            let y = self.b[0] * *v + z[0];
            z[0] = self.b[1] * *v - self.a[0] * y + z[1];
            z[1] = self.b[2] * *v - self.a[1] * y;
            *v = y;
        }
    }
}

/// Order of each of the band-pass's high- and low-pass filters.
const ORDER: u32 = 8;

/// Quality factors of the sections of a Butterworth filter of even order N:
/// 1/(2cos((2k − 1)π/(2N))), k = 1 … N/2.
fn butterworth_q(order: u32) -> Vec<f64> {
    (1..=order / 2)
        .map(|k| 1.0 / (2.0 * (f64::from(2 * k - 1) * PI / f64::from(2 * order)).cos()))
        .collect()
}

/// The root mean square [m] of `values` (spacing `step` [m]) band-passed to the wavelengths
/// [`shortest`, `longest`] [m], as the module docs describe.
///
/// # Errors
/// [`TrackError::Invalid`] for a bad band, a band whose shortest wavelength is below two steps,
/// fewer than two values or a value that is not finite.
pub fn band_rms(values: &[f64], step: f64, shortest: f64, longest: f64) -> Result<f64> {
    let (lo, hi) = check_band(shortest, longest)?;
    if !(step.is_finite() && step > 0.0 && lo >= 2.0 * step) {
        return Err(TrackError::Invalid {
            name: "sample spacing Δs [m] (at most half the shortest wavelength)",
            expected: "finite, > 0 and ≤ shortest/2",
            value: step,
        });
    }
    if values.len() < 2 {
        #[allow(clippy::cast_precision_loss)]
        return Err(TrackError::Invalid {
            name: "number of samples",
            expected: "at least 2",
            value: values.len() as f64,
        });
    }
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(TrackError::Invalid {
            name: "irregularity sample [m]",
            expected: "finite",
            value: *bad,
        });
    }
    let n = values.len();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let pad = ((3.0 * hi / step).ceil() as usize).min(n - 1);
    // Odd reflection about the end points.
    let mut x = Vec::with_capacity(n + 2 * pad);
    x.extend((1..=pad).rev().map(|i| 2.0 * values[0] - values[i]));
    x.extend_from_slice(values);
    x.extend((1..=pad).map(|i| 2.0 * values[n - 1] - values[n - 1 - i]));
    let sections: Vec<Section> = butterworth_q(ORDER)
        .iter()
        .flat_map(|&q| {
            [
                Section::new(2.0 * PI / hi, step, q, true),
                Section::new(2.0 * PI / lo, step, q, false),
            ]
        })
        .collect();
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let margin = (hi / step).round() as usize;
    let (from, to) = if n > 4 * margin {
        (pad + margin, pad + n - margin)
    } else {
        (pad, pad + n)
    };
    let inner = &x[from..to];
    #[allow(clippy::cast_precision_loss)]
    let mean_square = inner.iter().map(|v| v * v).sum::<f64>() / inner.len() as f64;
    Ok(mean_square.sqrt())
}

/// The largest twist |c(s) − c(s − base)| [m] of the cross level c sampled at `step` [m].
///
/// # Errors
/// [`TrackError::Invalid`] for a base that is not finite and > 0 or longer than the set.
pub fn twist_max(cross_level: &[f64], step: f64, base: f64) -> Result<f64> {
    #[allow(clippy::cast_precision_loss)]
    let length = step * (cross_level.len().saturating_sub(1)) as f64;
    if !(base.is_finite() && base > 0.0 && base <= length) {
        return Err(TrackError::Invalid {
            name: "twist base a [m] (within the set's length)",
            expected: "finite, > 0 and ≤ the length",
            value: base,
        });
    }
    let shift = base / step;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let whole = shift.floor() as usize;
    #[allow(clippy::cast_precision_loss)]
    let fraction = shift - whole as f64;
    let mut largest: f64 = 0.0;
    for i in whole..cross_level.len() {
        // c(s − a) between samples i − whole − 1 and i − whole.
        let j = i - whole;
        let before = if fraction > 0.0 && j > 0 {
            cross_level[j] + fraction * (cross_level[j - 1] - cross_level[j])
        } else if fraction > 0.0 {
            continue;
        } else {
            cross_level[j]
        };
        largest = largest.max((cross_level[i] - before).abs());
    }
    Ok(largest)
}

/// The quality figures of `irregularities`: band σ of every component and the largest twist
/// over `base` [m].
///
/// # Errors
/// As [`band_rms`] and [`twist_max`].
///
/// # Examples
/// ```
/// use raildyn_track::quality::quality;
/// use raildyn_track::synthesis::Irregularities;
///
/// // A level sinusoid of 2 mm at a 10 m wavelength: σ = 2/√2 mm in D1, none in D2.
/// let n = 40_001;
/// let level: Vec<f64> = (0..n).map(|i| 2e-3 * (2.0 * std::f64::consts::PI * i as f64 * 0.05 / 10.0).sin()).collect();
/// let set = Irregularities { start: 0.0, step: 0.05, alignment: vec![0.0; n], cross_level: vec![0.0; n], gauge: vec![0.0; n], level };
/// let q = quality(&set, 3.0)?;
/// let (_, level) = q.components[0];
/// assert!((level.d1 - 2e-3 / 2f64.sqrt()).abs() < 2e-6 && level.d2 < 1e-5);
/// # Ok::<(), raildyn_track::TrackError>(())
/// ```
pub fn quality(irregularities: &Irregularities, base: f64) -> Result<Quality> {
    let step = irregularities.step;
    let sigmas = |component: Component| -> Result<(Component, BandSigmas)> {
        let values = irregularities.component(component);
        Ok((
            component,
            BandSigmas {
                d1: band_rms(values, step, D1.0, D1.1)?,
                d2: band_rms(values, step, D2.0, D2.1)?,
            },
        ))
    };
    Ok(Quality {
        components: [
            sigmas(Component::Level)?,
            sigmas(Component::Alignment)?,
            sigmas(Component::CrossLevel)?,
            sigmas(Component::Gauge)?,
        ],
        twist_base: base,
        twist_max: twist_max(&irregularities.cross_level, step, base)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::Spectrum;
    use crate::synthesis::{Method, SynthesisOptions, synthesize};

    fn sine(amplitude: f64, wavelength: f64, step: f64, length: f64) -> Vec<f64> {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = (length / step).round() as usize + 1;
        #[allow(clippy::cast_precision_loss)]
        (0..n)
            .map(|i| amplitude * (2.0 * PI * i as f64 * step / wavelength + 0.3).sin())
            .collect()
    }

    /// A sinusoid of amplitude A inside a band has σ = A/√2 there (within 0.1 % for these
    /// wavelengths, where the forward-backward gain exceeds 0.999) and ≈ 0 in the other (below
    /// 0.5 % of A). Closer to an edge, σ follows the documented gain to 0.1 %.
    #[test]
    fn a_sinusoid_has_its_sigma_in_its_band_only() {
        let a = 1e-3;
        let gain = |lambda: f64, (short, long): (f64, f64)| {
            1.0 / (1.0 + (short / lambda).powi(16)) / (1.0 + (lambda / long).powi(16))
        };
        for (wavelength, inside, outside) in [
            (10.0, D1, D2),
            (6.0, D1, D2),
            (15.0, D1, D2),
            (41.8, D2, D1),
            (35.0, D2, D1),
        ] {
            let x = sine(a, wavelength, 0.05, 3000.0);
            let s_in = band_rms(&x, 0.05, inside.0, inside.1).unwrap();
            let s_out = band_rms(&x, 0.05, outside.0, outside.1).unwrap();
            let g = gain(wavelength, inside);
            if g > 0.999 {
                assert!(
                    (s_in / (a / 2f64.sqrt()) - 1.0).abs() < 1e-3,
                    "λ {wavelength}: {s_in}"
                );
            }
            assert!(
                (s_in / (g * a / 2f64.sqrt()) - 1.0).abs() < 1e-3,
                "λ {wavelength}: {s_in} (gain {g})"
            );
            assert!(s_out < 5e-3 * a, "λ {wavelength}: {s_out}");
        }
    }

    /// The band σ of a long synthesised track against the spectrum's integral over the band
    /// (research note §3.3: ERRI high level D1 1.611 mm). Sum of cosines over the default 1–150 m
    /// band, 20 km: relative standard error of σ about ½√(2π/(L·B)) = 0.007 in D1; the
    /// band-pass edges (−6 dB) shave about 3 % off; tolerance 8 %.
    #[test]
    fn synthesised_track_has_the_spectrum_band_sigma() {
        let spectrum = Spectrum::from_name("erri-high", 1.0).unwrap();
        let options = SynthesisOptions {
            seed: 5,
            method: Method::SumOfCosines { terms: 600 },
            ..SynthesisOptions::default()
        };
        let track = synthesize(&spectrum, 0.0, 20_000.0, 0.1, &options).unwrap();
        let q = quality(&track, TWIST_BASE).unwrap();
        for (component, sigmas) in q.components {
            let d1 = spectrum.band_sigma(component, D1.0, D1.1).unwrap();
            assert!(
                (sigmas.d1 / d1 - 1.0).abs() < 0.08,
                "{component:?}: {} vs {d1}",
                sigmas.d1
            );
        }
        assert!(q.twist_max > 0.0);
    }

    #[test]
    fn twist_of_a_ramp_and_bad_input() {
        // A cross-level ramp of 1 mm/m: 3 mm over 3 m, also between samples (base 2.975 m).
        let c: Vec<f64> = (0..101).map(|i| 1e-3 * f64::from(i) * 0.1).collect();
        assert!((twist_max(&c, 0.1, 3.0).unwrap() - 3e-3).abs() < 1e-15);
        assert!((twist_max(&c, 0.1, 2.975).unwrap() - 2.975e-3).abs() < 1e-15);
        assert!(matches!(
            twist_max(&c, 0.1, 20.0),
            Err(TrackError::Invalid { .. })
        ));
        assert!(matches!(
            band_rms(&[0.0, f64::NAN, 0.0], 0.1, 3.0, 25.0),
            Err(TrackError::Invalid { .. })
        ));
        assert!(matches!(
            band_rms(&c, 2.0, 3.0, 25.0),
            Err(TrackError::Invalid { .. })
        ));
    }
}
