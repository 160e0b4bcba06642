//! Track irregularity spectra: ERRI B176 low and high, and FRA classes 1–6, one-sided in angular
//! wavenumber, and the standard deviation they give in a wavelength band.
//!
//! # Formula
//! One-sided power spectral densities S(Ω) [m²/(rad/m)] of the irregularity components, Ω [rad/m]
//! the angular wavenumber (research note `simulator.md` §3.1–3.2; constants in
//! `track_psd_constants.csv`, credited there to Guo et al. 2012 and, for FRA, Garg & Dukkipati
//! 1984):
//! ```text
//! ERRI B176 ("German"), Ωc = 0.8246, Ωr = 0.0206, Ωs = 0.4380 rad/m, b = 0.75 m
//!   level        S = A_v Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
//!   alignment    S = A_a Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
//!   cross level  S = (2b)² (A_v/b²) Ωc² Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²))   (as a height)
//!   gauge        S = A_g Ωc² Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²))
//!   low:  A_v = 4.032e-7, A_a = 2.119e-7, A_g = 0.532e-7 m²·rad/m
//!   high: A_v = 1.080e-6, A_a = 6.125e-7, A_g = 1.032e-7 m²·rad/m
//! FRA classes 1–6, k = 0.25, Ωc = 0.8245 rad/m, A in cm²·rad/m (× 1e-4 for m²)
//!   level        S = k A_v Ωc² / (Ω² (Ω² + Ωc²))
//!   alignment    S = k A_a Ωc² / (Ω² (Ω² + Ωc²))
//!   cross level, gauge   S = 4 k A_v Ωc² / ((Ω² + Ωc²)(Ω² + Ωs²))
//! band σ      σ² = ∫ S(Ω) dΩ over 2π/λ_max ≤ Ω ≤ 2π/λ_min
//! ```
//! Every spectrum takes a `scale` factor on its density (σ scales by √scale). The σ integral is
//! evaluated by 16-point Gauss–Legendre on 64 panels in ln Ω (the densities are smooth there), to
//! about 1e-12 relative.

use crate::error::{Result, TrackError};
use std::f64::consts::PI;

/// An irregularity component (research note §3.4: z_R,L = level ± cross_level/2,
/// y_R,L = alignment ∓ gauge/2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Component {
    /// Mean vertical deviation of the two rails, + up.
    Level,
    /// Mean lateral deviation of the two rails, + left.
    Alignment,
    /// z_right − z_left, as a height.
    CrossLevel,
    /// Gauge deviation, + wider.
    Gauge,
}

impl Component {
    /// All four, in the order of the track CSV's columns.
    pub const ALL: [Self; 4] = [Self::Level, Self::Alignment, Self::CrossLevel, Self::Gauge];

    /// The column name: `level`, `alignment`, `cross_level`, `gauge`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Level => "level",
            Self::Alignment => "alignment",
            Self::CrossLevel => "cross_level",
            Self::Gauge => "gauge",
        }
    }
}

/// The ERRI B176 spectra's two levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErriLevel {
    /// Low disturbance (good track).
    Low,
    /// High disturbance.
    High,
}

/// A family and level of irregularity spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumKind {
    /// ERRI B176 ("German") low or high.
    Erri(ErriLevel),
    /// FRA class 1 (worst) to 6 (best).
    Fra(u8),
}

/// ERRI B176 corner wavenumbers Ωc, Ωr, Ωs [rad/m] and half base b [m].
pub(crate) const ERRI_OMEGA_C: f64 = 0.8246;
pub(crate) const ERRI_OMEGA_R: f64 = 0.0206;
pub(crate) const ERRI_OMEGA_S: f64 = 0.4380;
const ERRI_HALF_BASE: f64 = 0.75;

/// FRA's k [-] and Ωc [rad/m].
const FRA_K: f64 = 0.25;
pub(crate) const FRA_OMEGA_C: f64 = 0.8245;
/// FRA classes 1–6: A_v, A_a [cm²·rad/m], Ωs [rad/m].
pub(crate) const FRA: [(f64, f64, f64); 6] = [
    (1.2107, 3.3634, 0.6046),
    (1.0181, 1.2107, 0.9308),
    (0.6816, 0.4128, 0.8520),
    (0.5376, 0.3027, 1.1312),
    (0.2095, 0.0762, 0.8209),
    (0.0339, 0.0339, 0.4380),
];

/// A spectrum with its density scale, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    kind: SpectrumKind,
    scale: f64,
}

impl Spectrum {
    /// A spectrum of `kind` with its densities multiplied by `scale` [-].
    ///
    /// # Errors
    /// [`TrackError::Invalid`] for a scale that is not finite and ≥ 0, or an FRA class
    /// outside 1–6.
    pub fn new(kind: SpectrumKind, scale: f64) -> Result<Self> {
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(TrackError::Invalid {
                name: "spectrum scale [-]",
                expected: "finite and ≥ 0",
                value: scale,
            });
        }
        if let SpectrumKind::Fra(class) = kind
            && !(1..=6).contains(&class)
        {
            return Err(TrackError::Invalid {
                name: "FRA class",
                expected: "1 to 6",
                value: f64::from(class),
            });
        }
        Ok(Self { kind, scale })
    }

    /// A spectrum by its command-line name: `erri-low`, `erri-high`, `fra-1` … `fra-6`.
    ///
    /// # Errors
    /// [`TrackError::UnknownSpectrum`] for another name; as [`Spectrum::new`].
    pub fn from_name(name: &str, scale: f64) -> Result<Self> {
        let kind = match name {
            "erri-low" => SpectrumKind::Erri(ErriLevel::Low),
            "erri-high" => SpectrumKind::Erri(ErriLevel::High),
            other => match other
                .strip_prefix("fra-")
                .and_then(|c| c.parse::<u8>().ok())
            {
                Some(class @ 1..=6) => SpectrumKind::Fra(class),
                _ => return Err(TrackError::UnknownSpectrum(other.to_owned())),
            },
        };
        Self::new(kind, scale)
    }

    /// The family and level.
    #[must_use]
    pub fn kind(&self) -> SpectrumKind {
        self.kind
    }

    /// The density scale [-].
    #[must_use]
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// One-sided density S(Ω) [m²/(rad/m)] of `component` at the angular wavenumber Ω [rad/m]
    /// (Ω > 0; the formulas of the module docs).
    #[must_use]
    pub fn density(&self, component: Component, omega: f64) -> f64 {
        let w2 = omega * omega;
        let density = match self.kind {
            SpectrumKind::Erri(level) => {
                let (a_v, a_a, a_g) = match level {
                    ErriLevel::Low => (4.032e-7, 2.119e-7, 0.532e-7),
                    ErriLevel::High => (1.080e-6, 6.125e-7, 1.032e-7),
                };
                let (c2, r2, s2) = (
                    ERRI_OMEGA_C * ERRI_OMEGA_C,
                    ERRI_OMEGA_R * ERRI_OMEGA_R,
                    ERRI_OMEGA_S * ERRI_OMEGA_S,
                );
                let base = c2 / ((w2 + r2) * (w2 + c2));
                let b = ERRI_HALF_BASE;
                match component {
                    Component::Level => a_v * base,
                    Component::Alignment => a_a * base,
                    Component::CrossLevel => {
                        (2.0 * b) * (2.0 * b) * (a_v / (b * b)) * base * w2 / (w2 + s2)
                    }
                    Component::Gauge => a_g * base * w2 / (w2 + s2),
                }
            }
            SpectrumKind::Fra(class) => {
                let (a_v, a_a, omega_s) = FRA[usize::from(class - 1)];
                let c2 = FRA_OMEGA_C * FRA_OMEGA_C;
                let cm2 = 1e-4;
                match component {
                    Component::Level => FRA_K * a_v * cm2 * c2 / (w2 * (w2 + c2)),
                    Component::Alignment => FRA_K * a_a * cm2 * c2 / (w2 * (w2 + c2)),
                    Component::CrossLevel | Component::Gauge => {
                        4.0 * FRA_K * a_v * cm2 * c2 / ((w2 + c2) * (w2 + omega_s * omega_s))
                    }
                }
            }
        };
        self.scale * density
    }

    /// The standard deviation σ [m] of `component` in the wavelength band
    /// [`shortest`, `longest`] [m]: σ² = ∫ S dΩ over 2π/longest ≤ Ω ≤ 2π/shortest.
    ///
    /// # Errors
    /// [`TrackError::Invalid`] unless 0 < shortest < longest, both finite.
    ///
    /// # Examples
    /// ```
    /// use raildyn_track::spectrum::{Component, Spectrum};
    ///
    /// // Research note §3.3: ERRI high, vertical level, D1 (3–25 m): 1.611 mm.
    /// let erri = Spectrum::from_name("erri-high", 1.0)?;
    /// let sigma = erri.band_sigma(Component::Level, 3.0, 25.0)?;
    /// assert!((sigma - 1.611e-3).abs() < 5e-7);
    /// # Ok::<(), raildyn_track::TrackError>(())
    /// ```
    pub fn band_sigma(&self, component: Component, shortest: f64, longest: f64) -> Result<f64> {
        let (lo, hi) = check_band(shortest, longest)?;
        let (a, b) = ((2.0 * PI / hi).ln(), (2.0 * PI / lo).ln());
        Ok(integrate_log(|omega| self.density(component, omega), a, b).sqrt())
    }
}

/// A band [shortest, longest] of wavelengths [m], checked.
pub(crate) fn check_band(shortest: f64, longest: f64) -> Result<(f64, f64)> {
    if shortest.is_finite() && longest.is_finite() && shortest > 0.0 && shortest < longest {
        Ok((shortest, longest))
    } else {
        Err(TrackError::Invalid {
            name: "wavelength band [m] (shortest < longest, both > 0)",
            expected: "0 < shortest < longest",
            value: if shortest > 0.0 { longest } else { shortest },
        })
    }
}

/// Nodes and weights of 16-point Gauss–Legendre quadrature on [−1, 1], positive half.
const GAUSS_16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

/// ∫ f(Ω) dΩ from e^a to e^b, as ∫ f(eᵘ) eᵘ du by 16-point Gauss–Legendre on 64 panels.
pub(crate) fn integrate_log(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const PANELS: u32 = 64;
    let h = (b - a) / f64::from(PANELS);
    (0..PANELS)
        .map(|k| {
            let mid = a + h * (f64::from(k) + 0.5);
            GAUSS_16
                .iter()
                .map(|&(x, w)| {
                    [mid - 0.5 * h * x, mid + 0.5 * h * x]
                        .iter()
                        .map(|&u| w * f(u.exp()) * u.exp())
                        .sum::<f64>()
                })
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `fixtures/track/psd_band_sigma.csv` (the research note's σ of every spectrum, component
    /// and band, printed to 0.001 mm): every row within half a unit of its last digit.
    #[test]
    fn band_sigmas_equal_the_research_table() {
        let table = raildyn_io::TableReader::new()
            .text_column("spectrum")
            .text_column("component")
            .text_column("band")
            .read_text(
                include_str!("../../../fixtures/track/psd_band_sigma.csv"),
                "fixtures/track/psd_band_sigma.csv",
            )
            .unwrap();
        let (spectra, components, bands) = (
            table.text("spectrum").unwrap(),
            table.text("component").unwrap(),
            table.text("band").unwrap(),
        );
        let sigmas = table.column("sigma_mm").unwrap();
        assert_eq!(table.rows(), 78);
        for k in 0..table.rows() {
            let name = match spectra[k].as_str() {
                "ERRI/German low" => "erri-low".to_owned(),
                "ERRI/German high" => "erri-high".to_owned(),
                other => format!("fra-{}", other.trim_start_matches("FRA class ")),
            };
            let spectrum = Spectrum::from_name(&name, 1.0).unwrap();
            let component = match components[k].as_str() {
                "vertical level" | "vertical profile" => Component::Level,
                "alignment" => Component::Alignment,
                "gauge" | "cross level / gauge form" => Component::Gauge,
                c if c.starts_with("cross level") => Component::CrossLevel,
                c => panic!("unknown component {c}"),
            };
            let (lo, hi) = match bands[k].as_str() {
                "D1 3-25 m" => (3.0, 25.0),
                "D2 25-70 m" => (25.0, 70.0),
                "1-120 m" => (1.0, 120.0),
                // FRA's 5 ft to 1 000 ft, printed rounded to 1.5–305 m: with 305 m itself class
                // 1's level comes out 37.582 mm against the table's 37.569 mm (σ² ∝ 1/Ω_min).
                "1.5-305 m (FRA range)" => (1.524, 304.8),
                b => panic!("unknown band {b}"),
            };
            let sigma = spectrum.band_sigma(component, lo, hi).unwrap() * 1e3;
            assert!(
                (sigma - sigmas[k]).abs() <= 5e-4 + 1e-12,
                "line {:?}: {name} {component:?} {lo}-{hi} m: {sigma} mm vs {}",
                table.line(k),
                sigmas[k]
            );
        }
    }

    /// σ scales with √scale; a zero scale is a perfect track; bad input is named.
    #[test]
    fn scale_and_errors() {
        let one = Spectrum::from_name("fra-4", 1.0).unwrap();
        let four = Spectrum::from_name("fra-4", 4.0).unwrap();
        let (a, b) = (
            one.band_sigma(Component::Alignment, 3.0, 25.0).unwrap(),
            four.band_sigma(Component::Alignment, 3.0, 25.0).unwrap(),
        );
        assert!((b / a - 2.0).abs() < 1e-14);
        let zero = Spectrum::from_name("erri-low", 0.0).unwrap();
        assert!(zero.band_sigma(Component::Level, 3.0, 25.0).unwrap().abs() < 1e-30);
        assert!(matches!(
            Spectrum::from_name("fra-7", 1.0),
            Err(TrackError::UnknownSpectrum(_))
        ));
        assert!(matches!(
            Spectrum::from_name("erri-medium", 1.0),
            Err(TrackError::UnknownSpectrum(_))
        ));
        assert!(matches!(
            Spectrum::from_name("erri-low", -1.0),
            Err(TrackError::Invalid { .. })
        ));
        assert!(matches!(
            one.band_sigma(Component::Level, 25.0, 3.0),
            Err(TrackError::Invalid { .. })
        ));
    }

    /// The quadrature against a closed form: ∫ Ωc²/(Ω² + Ωc²) dΩ = Ωc·(atan(b/Ωc) − atan(a/Ωc)).
    #[test]
    fn quadrature_matches_a_closed_form() {
        let c = 0.8245_f64;
        let f = |w: f64| c * c / (w * w + c * c);
        let (a, b) = (2.0 * PI / 70.0, 2.0 * PI / 3.0);
        let exact = c * ((b / c).atan() - (a / c).atan());
        let got = integrate_log(f, a.ln(), b.ln());
        assert!((got - exact).abs() < 1e-13 * exact, "{got} vs {exact}");
    }
}
