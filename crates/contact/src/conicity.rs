//! Equivalent conicity tan γe(ŷ) from a rolling-radius-difference function Δr(y), by the EN 15302
//! reference method (the nonlinear kinematic motion), linear regression, or harmonic
//! linearisation (the describing function of the Iwnicki–Wickens paper).
//!
//! # Equations
//! Klingel's kinematic motion of a free wheelset over distance s, r₀ the radius and l half the
//! contact spacing, with the nonlinear Δr(y):
//! ```text
//! d²y/ds² + Δr(y)/(2·r₀·l) = 0        (EN 15302, reference method)
//! ```
//! is a conservative oscillator. With V(y) = ½∫Δr dy it oscillates between turning points
//! y₁ < y₂, V(y₁) = V(y₂) = E, ŷ = (y₂ − y₁)/2, with wavelength L = 2·√(2r₀l)·∫dy/√(2(E − V)).
//! The equivalent conicity is the cone giving the same wavelength (L = 2π√(r₀l/λ)):
//! ```text
//! tan γe = (2π)² / T²,  T = 2·∫_{y₁}^{y₂} dy / √(2·(E − V(y)))   (r₀, l cancel)
//! ```
//! T is evaluated with y = m + ŷ·sin θ (which removes the turning-point singularities) and
//! Gauss–Legendre quadrature in θ; V is exact for the piecewise-linear Δr table.
//!
//! Linear regression (UIC 519 / EN 15302 Annex C): the least-squares line Δr ≈ c + 2·tan γe·y
//! through the table sampled on [y_c − ŷ, y_c + ŷ].
//!
//! Harmonic linearisation (describing function):
//! ```text
//! tan γe(ŷ) = 1/(2πŷ) · ∫₀^2π Δr(y_c + ŷ·sin φ)·sin φ dφ
//! ```
//! y_c is the centred position, where Δr = 0 (the middle of a Δr = 0 plateau). For a cone,
//! Δr = 2λy, all three give λ exactly.
//!
//! ## References
//! - EN 15302:2008+A1, *Railway applications — Method for determining the equivalent conicity*,
//!   §6 and Annex C (regression), Annex F (tolerances).
//! - UIC 519 (2004), *Method for determining the equivalent conicity*.
//! - Iwnicki & Wickens, *Validation of a MATLAB railway vehicle simulation using a scale roller
//!   rig*, §3.1 and Fig. 5 (describing function of the measured geometry).
//! - A.H. Wickens (2003), *Fundamentals of Rail Vehicle Dynamics*, §2.3 (Klingel, describing
//!   function).

use crate::error::{ContactError, Result};
use crate::geometry::GeometryPoint;
use raildyn_io::NumericTable;
use std::f64::consts::PI;

/// Gauss–Legendre nodes of the EN 15302 period integral. The integrand in θ is smooth except at
/// the table's kinks; 96 nodes resolve a 0.01 mm table to far below the EN 15302 band.
const PERIOD_NODES: usize = 96;
/// Samples of the describing-function integral over one period (the trapezoidal rule is exact for
/// the trigonometric part and spectrally accurate for smooth Δr).
const HARMONIC_SAMPLES: usize = 256;
/// Samples of the regression over [y_c − ŷ, y_c + ŷ].
const REGRESSION_SAMPLES: usize = 201;
/// Iteration cap of the turning-point search (Illinois; bisection would need ≤ 80).
const TURNING_POINT_STEPS: usize = 80;
/// The turning points are found to 1e-14 m: 1e-11 of a 1 mm amplitude, so the period's error
/// from them is far below the quadrature's.
const TURNING_POINT_RESOLUTION: f64 = 1e-14;

/// Steps equal to within this fraction count as a uniform grid (O(1) look-up; the look-up is
/// corrected by a point either way, so this only decides speed, never a value).
const UNIFORM_STEP_TOLERANCE: f64 = 1e-6;

/// How the equivalent conicity is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ConicityMethod {
    /// EN 15302 reference method: wavelength of the nonlinear kinematic motion.
    En15302,
    /// Linear regression of Δr over ±ŷ (UIC 519, EN 15302 Annex C).
    Regression,
    /// Harmonic linearisation (describing function).
    Harmonic,
}

impl ConicityMethod {
    /// The CLI/JSON name: `en15302`, `regression`, `harmonic`.
    pub fn name(self) -> &'static str {
        match self {
            Self::En15302 => "en15302",
            Self::Regression => "regression",
            Self::Harmonic => "harmonic",
        }
    }

    /// Parses a name as [`ConicityMethod::name`] gives it.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "en15302" => Some(Self::En15302),
            "regression" => Some(Self::Regression),
            "harmonic" => Some(Self::Harmonic),
            _ => None,
        }
    }
}

/// A tabulated Δr(y): y strictly increasing, linear between points, with optional flange-contact
/// flags.
#[derive(Debug, Clone, PartialEq)]
pub struct DeltaRTable {
    displacement: Vec<f64>,
    delta_r: Vec<f64>,
    flange: Option<Vec<bool>>,
    /// ½∫Δr dy from the point nearest y = 0 to each point [m²].
    potential: Vec<f64>,
    /// The step [m] when the points are equally spaced (O(1) look-up), else `None`.
    uniform_step: Option<f64>,
}

impl DeltaRTable {
    /// Checks and stores y [m] and Δr(y) [m].
    ///
    /// # Errors
    /// [`ContactError::TooFewPoints`] for fewer than 3 points or unequal lengths;
    /// [`ContactError::InvalidGeometry`] for a non-finite value; [`ContactError::NotIncreasing`]
    /// for a repeated or decreasing y.
    pub fn new(displacement: Vec<f64>, delta_r: Vec<f64>) -> Result<Self> {
        if displacement.len() < 3 || delta_r.len() != displacement.len() {
            return Err(ContactError::TooFewPoints {
                what: "a Δr(y) table (equal numbers of y and Δr)",
                needed: 3,
                got: displacement.len().min(delta_r.len()),
            });
        }
        for (&y, &d) in displacement.iter().zip(&delta_r) {
            for (name, v) in [
                ("Δr table displacement y [m]", y),
                ("Δr table value Δr [m]", d),
            ] {
                if !v.is_finite() {
                    return Err(ContactError::InvalidGeometry {
                        name,
                        expected: "finite",
                        value: v,
                    });
                }
            }
        }
        for i in 1..displacement.len() {
            if displacement[i] <= displacement[i - 1] {
                return Err(ContactError::NotIncreasing {
                    index: i,
                    value: displacement[i],
                    previous: displacement[i - 1],
                });
            }
        }
        // Anchored at the point nearest y = 0 (where the motion is centred) so that E − V near
        // the turning points is not a difference of two large sums.
        let anchor = (0..displacement.len())
            .min_by(|&a, &b| displacement[a].abs().total_cmp(&displacement[b].abs()))
            .unwrap_or(0);
        let mut potential = vec![0.0; displacement.len()];
        for i in anchor + 1..displacement.len() {
            let h = displacement[i] - displacement[i - 1];
            potential[i] = potential[i - 1] + 0.25 * h * (delta_r[i] + delta_r[i - 1]);
        }
        for i in (0..anchor).rev() {
            let h = displacement[i + 1] - displacement[i];
            potential[i] = potential[i + 1] - 0.25 * h * (delta_r[i] + delta_r[i + 1]);
        }
        let n = displacement.len();
        let step = (displacement[n - 1] - displacement[0]) / (n - 1) as f64;
        let uniform = displacement
            .windows(2)
            .all(|w| ((w[1] - w[0]) - step).abs() <= UNIFORM_STEP_TOLERANCE * step);
        Ok(Self {
            displacement,
            delta_r,
            flange: None,
            potential,
            uniform_step: uniform.then_some(step),
        })
    }

    /// The Δr table of a contact-geometry sweep, with its flange-contact flags.
    ///
    /// # Errors
    /// As [`DeltaRTable::new`].
    pub fn from_geometry(points: &[GeometryPoint]) -> Result<Self> {
        let mut table = Self::new(
            points.iter().map(|p| p.displacement).collect(),
            points.iter().map(|p| p.delta_r).collect(),
        )?;
        table.flange = Some(points.iter().map(|p| p.flange_contact).collect());
        Ok(table)
    }

    /// Reads a table with the columns `y_mm` and `delta_r_mm` (millimetres; other columns are
    /// ignored), converting to metres.
    ///
    /// # Errors
    /// [`ContactError::Table`] for a missing column; then as [`DeltaRTable::new`].
    pub fn from_table_mm(table: &NumericTable) -> Result<Self> {
        let to_m = |name: &str| -> Result<Vec<f64>> {
            Ok(table.column(name)?.iter().map(|v| v * 1e-3).collect())
        };
        Self::new(to_m("y_mm")?, to_m("delta_r_mm")?)
    }

    /// Reads CSV text with the columns `y_mm,delta_r_mm` (millimetres) through `raildyn-io`'s
    /// one CSV path; `file` names the text in errors.
    ///
    /// # Errors
    /// [`ContactError::Table`] for unreadable CSV (naming file, line, column and value) or a
    /// missing column; then as [`DeltaRTable::new`].
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::conicity::DeltaRTable;
    ///
    /// let t = DeltaRTable::from_csv_mm("y_mm,delta_r_mm\n-1,-0.1\n0,0\n1,0.1\n", "rdf.csv")?;
    /// assert!((t.delta_r_at(0.5e-3).unwrap() - 0.05e-3).abs() < 1e-15);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    pub fn from_csv_mm(text: &str, file: &str) -> Result<Self> {
        Self::from_table_mm(&NumericTable::from_text(text, file)?)
    }

    /// Reads the CSV file at `path` as [`DeltaRTable::from_csv_mm`] does.
    ///
    /// # Errors
    /// As [`DeltaRTable::from_csv_mm`], and [`ContactError::Table`] if the file cannot be read.
    pub fn read_csv_mm(path: &std::path::Path) -> Result<Self> {
        Self::from_table_mm(&NumericTable::from_path(path)?)
    }

    /// Displacements y [m].
    pub fn displacement(&self) -> &[f64] {
        &self.displacement
    }

    /// Values Δr [m].
    pub fn delta_r(&self) -> &[f64] {
        &self.delta_r
    }

    /// Δr(y) [m] by linear interpolation, `None` outside the table.
    pub fn delta_r_at(&self, y: f64) -> Option<f64> {
        let (i, t) = self.locate(y)?;
        Some(self.delta_r[i] + t * (self.delta_r[i + 1] - self.delta_r[i]))
    }

    fn locate(&self, y: f64) -> Option<(usize, f64)> {
        let n = self.displacement.len();
        if !(y >= self.displacement[0] && y <= self.displacement[n - 1]) {
            return None;
        }
        let i = match self.uniform_step {
            Some(h) => {
                // Index from the step, corrected by at most a point for roundings.
                let mut i = (((y - self.displacement[0]) / h) as usize).min(n - 2);
                while i + 2 < n && y > self.displacement[i + 1] {
                    i += 1;
                }
                while i > 0 && y < self.displacement[i] {
                    i -= 1;
                }
                i
            }
            None => (self.displacement.partition_point(|&v| v <= y)).clamp(1, n - 1) - 1,
        };
        let (y0, y1) = (self.displacement[i], self.displacement[i + 1]);
        Some((i, (y - y0) / (y1 - y0)))
    }

    /// V(y) = ½∫Δr dy from the anchor point [m²], exact for the piecewise-linear table.
    fn potential_at(&self, y: f64) -> Option<f64> {
        let (i, t) = self.locate(y)?;
        let h = t * (self.displacement[i + 1] - self.displacement[i]);
        let d0 = self.delta_r[i];
        let d = d0 + t * (self.delta_r[i + 1] - d0);
        Some(self.potential[i] + 0.25 * h * (d0 + d))
    }

    /// The centred position y_c [m], where Δr = 0: the zero crossing nearest to y = 0, or the
    /// middle of a Δr = 0 plateau containing it.
    ///
    /// # Errors
    /// [`ContactError::NoCentre`] if Δr never changes sign (nor vanishes).
    pub fn centre(&self) -> Result<f64> {
        let (y, d) = (&self.displacement, &self.delta_r);
        let mut best: Option<f64> = None;
        let mut i = 0;
        while i + 1 < y.len() {
            let candidate = if d[i] == 0.0 {
                let mut j = i;
                while j + 1 < y.len() && d[j + 1] == 0.0 {
                    j += 1;
                }
                let c = 0.5 * (y[i] + y[j]);
                i = j + 1;
                Some(c)
            } else if d[i] * d[i + 1] < 0.0 {
                let c = y[i] - d[i] * (y[i + 1] - y[i]) / (d[i + 1] - d[i]);
                i += 1;
                Some(c)
            } else {
                i += 1;
                None
            };
            if let Some(c) = candidate
                && best.is_none_or(|b| c.abs() < b.abs())
            {
                best = Some(c);
            }
        }
        best.ok_or(ContactError::NoCentre {
            low: y[0],
            high: y[y.len() - 1],
        })
    }

    /// The smallest amplitude ŷ [m] about `centre` whose range reaches a flange-contact point,
    /// if the table carries flags and any is set.
    pub fn flange_contact_amplitude(&self, centre: f64) -> Option<f64> {
        let flags = self.flange.as_ref()?;
        self.displacement
            .iter()
            .zip(flags)
            .filter(|(_, f)| **f)
            .map(|(y, _)| (y - centre).abs())
            .min_by(f64::total_cmp)
    }
}

/// One point of a conicity curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConicityPoint {
    /// Amplitude ŷ [m].
    pub amplitude: f64,
    /// Equivalent conicity tan γe [-].
    pub tan_gamma_e: f64,
}

/// An equivalent-conicity curve.
#[derive(Debug, Clone, PartialEq)]
pub struct ConicityCurve {
    /// The method used.
    pub method: ConicityMethod,
    /// The centred position y_c [m] the motion is centred on.
    pub centre: f64,
    /// tan γe at each amplitude.
    pub points: Vec<ConicityPoint>,
    /// Amplitude [m] at which flange contact begins, when the table knows it.
    pub flange_contact_amplitude: Option<f64>,
}

/// Equivalent conicity tan γe [-] at amplitude `amplitude` ŷ [m] by `method`.
///
/// # Errors
/// [`ContactError::InvalidGeometry`] for ŷ not finite and > 0; [`ContactError::NoCentre`];
/// [`ContactError::AmplitudeBeyondData`] when the motion leaves the table.
///
/// # Examples
/// The cone identity: Δr = 2λy gives λ by every method.
/// ```
/// use raildyn_contact::conicity::{ConicityMethod, DeltaRTable, equivalent_conicity};
///
/// let y: Vec<f64> = (-100..=100).map(|i| f64::from(i) * 1e-4).collect();
/// let table = DeltaRTable::new(y.clone(), y.iter().map(|y| 2.0 * 0.15 * y).collect())?;
/// for m in [ConicityMethod::En15302, ConicityMethod::Regression, ConicityMethod::Harmonic] {
///     assert!((equivalent_conicity(&table, 3e-3, m)? - 0.15).abs() < 1e-12);
/// }
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn equivalent_conicity(
    table: &DeltaRTable,
    amplitude: f64,
    method: ConicityMethod,
) -> Result<f64> {
    let centre = table.centre()?;
    at_amplitude(table, centre, amplitude, method, period_nodes())
}

/// tan γe at each amplitude of `amplitudes` [m], and where flange contact begins.
///
/// # Errors
/// As [`equivalent_conicity`], for the first amplitude that fails.
pub fn conicity_curve(
    table: &DeltaRTable,
    amplitudes: &[f64],
    method: ConicityMethod,
) -> Result<ConicityCurve> {
    let centre = table.centre()?;
    let nodes = period_nodes();
    let points = amplitudes
        .iter()
        .map(|&a| {
            Ok(ConicityPoint {
                amplitude: a,
                tan_gamma_e: at_amplitude(table, centre, a, method, nodes)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(ConicityCurve {
        method,
        centre,
        points,
        flange_contact_amplitude: table.flange_contact_amplitude(centre),
    })
}

fn at_amplitude(
    table: &DeltaRTable,
    centre: f64,
    amplitude: f64,
    method: ConicityMethod,
    nodes: &[(f64, f64)],
) -> Result<f64> {
    if !(amplitude.is_finite() && amplitude > 0.0) {
        return Err(ContactError::InvalidGeometry {
            name: "amplitude ŷ [m]",
            expected: "finite and > 0",
            value: amplitude,
        });
    }
    let y = &table.displacement;
    let (data_low, data_high) = (y[0], y[y.len() - 1]);
    let beyond = |low: f64, high: f64| ContactError::AmplitudeBeyondData {
        amplitude,
        low,
        high,
        data_low,
        data_high,
    };
    match method {
        ConicityMethod::Harmonic | ConicityMethod::Regression => {
            let (low, high) = (centre - amplitude, centre + amplitude);
            if low < data_low || high > data_high {
                return Err(beyond(low, high));
            }
            let d = |y: f64| table.delta_r_at(y).unwrap_or(f64::NAN);
            if method == ConicityMethod::Harmonic {
                let n = HARMONIC_SAMPLES;
                let sum: f64 = (0..n)
                    .map(|k| {
                        let phi = 2.0 * PI * k as f64 / n as f64;
                        d(centre + amplitude * phi.sin()) * phi.sin()
                    })
                    .sum();
                Ok(sum * (2.0 * PI / n as f64) / (2.0 * PI * amplitude))
            } else {
                let n = REGRESSION_SAMPLES;
                let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
                for k in 0..n {
                    let x = -amplitude + 2.0 * amplitude * k as f64 / (n - 1) as f64;
                    let v = d(centre + x);
                    sx += x;
                    sy += v;
                    sxx += x * x;
                    sxy += x * v;
                }
                let nf = n as f64;
                let slope = (nf * sxy - sx * sy) / (nf * sxx - sx * sx);
                Ok(0.5 * slope)
            }
        }
        ConicityMethod::En15302 => {
            let width = 2.0 * amplitude;
            // y₁ ∈ [max(y_c − 2ŷ, data_low), min(y_c, data_high − 2ŷ)] with V(y₁ + 2ŷ) = V(y₁).
            let mut low = (centre - width).max(data_low);
            let mut high = centre.min(data_high - width);
            if low > high {
                return Err(beyond(centre - amplitude, centre + amplitude));
            }
            let v = |y: f64| table.potential_at(y).unwrap_or(f64::NAN);
            let g = |y1: f64| v(y1 + width) - v(y1);
            let (mut g_low, mut g_high) = (g(low), g(high));
            if g_low > 0.0 {
                return Err(beyond(low, low + width));
            }
            if g_high < 0.0 {
                return Err(beyond(high, high + width));
            }
            // Illinois (modified regula falsi) on the bracket; g is monotone, so it keeps the
            // root bracketed and converges superlinearly (Dowell & Jarratt 1971).
            let mut side = 0_i8;
            // The evaluated point with the smallest |g| (true values, not the halved ones).
            let mut best = if -g_low < g_high {
                (low, -g_low)
            } else {
                (high, g_high)
            };
            for _ in 0..TURNING_POINT_STEPS {
                if high - low <= TURNING_POINT_RESOLUTION || g_high - g_low <= 0.0 {
                    break;
                }
                let mut point = (low * g_high - high * g_low) / (g_high - g_low);
                if !(point > low && point < high) {
                    point = 0.5 * (low + high);
                }
                let value = g(point);
                if value.abs() < best.1 {
                    best = (point, value.abs());
                }
                if value > 0.0 {
                    high = point;
                    g_high = value;
                    if side == 1 {
                        g_low *= 0.5;
                    }
                    side = 1;
                } else if value < 0.0 {
                    low = point;
                    g_low = value;
                    if side == -1 {
                        g_high *= 0.5;
                    }
                    side = -1;
                } else {
                    (low, high) = (point, point);
                }
            }
            let y1 = best.0;
            let middle = y1 + amplitude;
            let energy = 0.5 * (v(y1) + v(y1 + width));
            // T/2 = ∫ ŷ·cos θ dθ / √(2(E − V(m + ŷ sin θ))) over (−π/2, π/2).
            let mut half_period = 0.0;
            for &(sin, weight) in nodes {
                let excess = 2.0 * (energy - v(middle + amplitude * sin));
                if excess.is_nan() || excess <= 0.0 {
                    // The wheelset rests in a Δr = 0 plateau (or the orbit is not a libration):
                    // no restoring force, infinite wavelength.
                    return Ok(0.0);
                }
                half_period += weight * amplitude / excess.sqrt();
            }
            let period = 2.0 * half_period;
            Ok((2.0 * PI / period).powi(2))
        }
    }
}

/// Newton on Pₙ stops when the step is below this: nodes in [−1, 1] to a few ulps (a bound of
/// 1e-16 is never met by roundoff and would run the iteration cap).
const NODE_RESOLUTION: f64 = 1e-15;

/// The [`PERIOD_NODES`] Gauss–Legendre nodes mapped to θ = (π/2)·x, as (sin θ, (π/2)·w·cos θ),
/// computed once.
fn period_nodes() -> &'static [(f64, f64)] {
    static NODES: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    NODES.get_or_init(|| {
        gauss_legendre(PERIOD_NODES)
            .into_iter()
            .map(|(x, w)| {
                let (sin, cos) = (0.5 * PI * x).sin_cos();
                (sin, 0.5 * PI * w * cos)
            })
            .collect()
    })
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on Pₙ from the Chebyshev guesses;
/// Abramowitz & Stegun 25.4.29).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() <= NODE_RESOLUTION {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * derivative * derivative)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use raildyn_io::IoError;

    /// The cone identity holds to the roundings of a few hundred terms.
    const CONE_IDENTITY: f64 = 1e-12;
    /// Gauss–Legendre weights sum to 2 up to roundings.
    const WEIGHT_SUM: f64 = 1e-13;

    fn cone(lambda: f64, offset: f64) -> DeltaRTable {
        let y: Vec<f64> = (-1000..=1000).map(|i| f64::from(i) * 1e-5).collect();
        let d = y.iter().map(|y| 2.0 * lambda * (y - offset)).collect();
        DeltaRTable::new(y, d).expect("valid")
    }

    #[test]
    fn cone_identity_all_methods() {
        for offset in [0.0, 0.4e-3] {
            let t = cone(0.2, offset);
            for m in [
                ConicityMethod::En15302,
                ConicityMethod::Regression,
                ConicityMethod::Harmonic,
            ] {
                for a in [0.5e-3, 3e-3, 9e-3] {
                    let v = equivalent_conicity(&t, a, m).unwrap();
                    assert!((v - 0.2).abs() < CONE_IDENTITY, "{m:?} ŷ {a}: {v}");
                }
            }
        }
    }

    #[test]
    fn gauss_weights() {
        let nodes = gauss_legendre(PERIOD_NODES);
        let sum: f64 = nodes.iter().map(|n| n.1).sum();
        assert!((sum - 2.0).abs() < WEIGHT_SUM);
        // Exact for x⁴: ∫ = 2/5.
        let m4: f64 = nodes.iter().map(|(x, w)| w * x.powi(4)).sum();
        assert!((m4 - 0.4).abs() < WEIGHT_SUM);
    }

    /// A piecewise-linear "dual cone": λ₁ = 0.1 for |y| < 2 mm, λ₂ = 0.3 beyond. The harmonic
    /// value has a closed form: with s = 2mm/ŷ,
    /// λe = λ₂ − (λ₂ − λ₁)·(2/π)·(asin s + s·√(1 − s²)).
    #[test]
    fn dual_cone_describing_function() {
        let (l1, l2, knee) = (0.1, 0.3, 2e-3);
        let y: Vec<f64> = (-1000..=1000).map(|i| f64::from(i) * 1e-5).collect();
        let d = y
            .iter()
            .map(|&y: &f64| {
                let a = y.abs();
                let v = if a < knee {
                    2.0 * l1 * a
                } else {
                    2.0 * (l1 * knee + l2 * (a - knee))
                };
                v.copysign(y)
            })
            .collect();
        let t = DeltaRTable::new(y, d).unwrap();
        let a = 5e-3;
        let s: f64 = knee / a;
        let expected = l2 - (l2 - l1) * (2.0 / PI) * (s.asin() + s * (1.0 - s * s).sqrt());
        let v = equivalent_conicity(&t, a, ConicityMethod::Harmonic).unwrap();
        // 256 samples of a kinked integrand: error O(1/n²).
        assert!((v - expected).abs() < 1e-4, "{v} vs {expected}");
        // The kinematic and regression values lie between the two cones.
        for m in [ConicityMethod::En15302, ConicityMethod::Regression] {
            let v = equivalent_conicity(&t, a, m).unwrap();
            assert!(v > l1 && v < l2, "{m:?}: {v}");
        }
    }

    #[test]
    fn errors() {
        let t = cone(0.2, 0.0);
        assert!(matches!(
            equivalent_conicity(&t, 0.011, ConicityMethod::Harmonic),
            Err(ContactError::AmplitudeBeyondData { .. })
        ));
        assert!(equivalent_conicity(&t, 0.006, ConicityMethod::En15302).is_ok());
        assert!(matches!(
            equivalent_conicity(&t, -1.0, ConicityMethod::En15302),
            Err(ContactError::InvalidGeometry { .. })
        ));
        let positive = DeltaRTable::new(vec![0.0, 1.0, 2.0], vec![1.0, 2.0, 3.0]).unwrap();
        assert!(matches!(
            positive.centre(),
            Err(ContactError::NoCentre { .. })
        ));
        assert!(matches!(
            DeltaRTable::from_csv_mm("y,d\n0,0\n", "t.csv"),
            Err(ContactError::Table(IoError::MissingColumn { .. }))
        ));
        let e = DeltaRTable::from_csv_mm("y_mm,delta_r_mm\n0,0\n1,x\n2,0\n", "t.csv").unwrap_err();
        assert!(
            matches!(e, ContactError::Table(IoError::NotANumber { line: 3, .. })),
            "{e}"
        );
        assert_eq!(
            e.to_string(),
            "t.csv: line 3, column delta_r_mm: 'x' is not a number"
        );
        assert!(matches!(
            DeltaRTable::from_csv_mm("y_mm,delta_r_mm\n0,0\n1,nan\n2,0\n", "t.csv"),
            Err(ContactError::InvalidGeometry { .. })
        ));
    }
}
