//! Kalker's linear creep coefficients C₁₁, C₂₂, C₂₃, C₃₃ and the creep coefficients f₁₁ … f₃₃.
//!
//! Kalker's linear theory gives the tangential forces of a small-creepage rolling contact as
//! linear functions of the creepages; the coefficients depend only on the patch's axis ratio
//! g = a/b (a along the rolling direction) and the combined Poisson ratio ν. They are tabulated
//! (Kalker 1990, Table E.3) for a/b = 0.1 … 1 and b/a = 0.1 … 1 ("both halves" of the table,
//! a/b = 1 appearing in each) at ν = 0, 0.25, 0.5. Between the grid points this module
//! interpolates as CONTACT does (eve70a/CONTACT `src/m_hertz.f90`, subroutine `linrol`):
//!
//! ```text
//! within a half:   C linear in x, x = a/b (a ≤ b) or x = b/a (a > b), grid step 0.1
//! across ν:        1/C(ν) = Σᵢ Lᵢ(ν)/C(νᵢ), Lᵢ the quadratic Lagrange polynomials through
//!                  ν₀ = 0, ν₁ = 0.25, ν₂ = 0.5
//! f₁₁ = G·a·b·C₁₁        f₂₂ = G·a·b·C₂₂        (longitudinal, lateral) [N]
//! f₂₃ = G·(ab)^1.5·C₂₃   (lateral/spin) [N·m]   f₃₃ = G·(ab)²·C₃₃ (spin) [N·m²]
//! ```
//! Outside the table (a/b < 0.1 or a/b > 10) the result is the typed error
//! [`ContactError::AxisRatioOutsideTable`]: Kalker's asymptotes for very slender patches are not
//! extrapolated silently.
//!
//! ## References
//! - J.J. Kalker (1990), *Three-dimensional elastic bodies in rolling contact*, Kluwer, Table E.3.
//! - J.J. Kalker (1967), *On the rolling contact of two elastic bodies in the presence of dry
//!   friction*, thesis, Delft (the linear theory).
//! - E.A.H. Vollebregt, CONTACT, `src/m_hertz.f90`, subroutine `linrol` (interpolation rules).
//! - Iwnicki & Wickens, *Validation of a MATLAB railway vehicle simulation using a scale roller
//!   rig*, §3.1: the creep coefficients of the rig's model from Kalker's linear table.

use crate::error::{ContactError, Result};
use crate::hertz::HertzContact;
use crate::material::CombinedMaterial;

/// Kalker's table: `[x index 0..10 for x = 0.1 … 1.0][ν index: 0, 0.25, 0.5][C11, C22, C23, C33]`
/// for the half a/b ≤ 1 (x = a/b). Transcribed from `fixtures/contact/kalker_linear_coefficients.csv`
/// (a unit test checks every value against that file).
#[allow(clippy::approx_constant)] // Kalker's C₂₂ = 3.14 is a table value, not π.
const TABLE_A_OVER_B: [[[f64; 4]; 3]; 10] = [
    [
        [2.51, 2.51, 0.334, 6.42],
        [3.31, 2.52, 0.473, 8.28],
        [4.85, 2.53, 0.731, 11.7],
    ],
    [
        [2.59, 2.59, 0.483, 3.46],
        [3.37, 2.63, 0.603, 4.27],
        [4.81, 2.66, 0.809, 5.66],
    ],
    [
        [2.68, 2.68, 0.607, 2.49],
        [3.44, 2.75, 0.715, 2.96],
        [4.8, 2.81, 0.889, 3.72],
    ],
    [
        [2.78, 2.78, 0.72, 2.02],
        [3.53, 2.88, 0.823, 2.32],
        [4.82, 2.98, 0.977, 2.77],
    ],
    [
        [2.88, 2.88, 0.827, 1.74],
        [3.62, 3.01, 0.929, 1.93],
        [4.83, 3.14, 1.07, 2.22],
    ],
    [
        [2.98, 2.98, 0.93, 1.56],
        [3.72, 3.14, 1.03, 1.68],
        [4.91, 3.31, 1.18, 1.86],
    ],
    [
        [3.09, 3.09, 1.03, 1.43],
        [3.81, 3.28, 1.14, 1.5],
        [4.97, 3.48, 1.29, 1.6],
    ],
    [
        [3.19, 3.19, 1.13, 1.34],
        [3.91, 3.41, 1.25, 1.37],
        [5.05, 3.65, 1.4, 1.42],
    ],
    [
        [3.29, 3.29, 1.23, 1.27],
        [4.01, 3.54, 1.36, 1.27],
        [5.12, 3.82, 1.51, 1.27],
    ],
    [
        [3.4, 3.4, 1.33, 1.21],
        [4.12, 3.67, 1.47, 1.19],
        [5.2, 3.98, 1.63, 1.16],
    ],
];

/// As [`TABLE_A_OVER_B`] for the half a/b ≥ 1 (x = b/a).
const TABLE_B_OVER_A: [[[f64; 4]; 3]; 10] = [
    [
        [10.7, 10.7, 12.2, 0.795],
        [11.7, 12.8, 14.6, 0.526],
        [12.9, 16.0, 18.0, 0.228],
    ],
    [
        [6.96, 6.96, 5.72, 0.828],
        [7.78, 8.14, 6.63, 0.601],
        [8.82, 9.79, 7.89, 0.341],
    ],
    [
        [5.57, 5.57, 3.79, 0.868],
        [6.34, 6.4, 4.32, 0.674],
        [7.34, 7.51, 5.01, 0.446],
    ],
    [
        [4.84, 4.84, 2.88, 0.912],
        [5.57, 5.48, 3.24, 0.747],
        [6.57, 6.31, 3.7, 0.549],
    ],
    [
        [4.37, 4.37, 2.35, 0.958],
        [5.1, 4.9, 2.62, 0.819],
        [6.11, 5.56, 2.96, 0.65],
    ],
    [
        [4.06, 4.06, 2.01, 1.01],
        [4.78, 4.5, 2.23, 0.892],
        [5.8, 5.04, 2.5, 0.751],
    ],
    [
        [3.82, 3.82, 1.76, 1.05],
        [4.54, 4.21, 1.95, 0.965],
        [5.58, 4.67, 2.18, 0.852],
    ],
    [
        [3.65, 3.65, 1.58, 1.1],
        [4.36, 3.99, 1.75, 1.04],
        [5.42, 4.39, 1.94, 0.954],
    ],
    [
        [3.51, 3.51, 1.44, 1.16],
        [4.22, 3.81, 1.59, 1.11],
        [5.3, 4.16, 1.77, 1.06],
    ],
    [
        [3.4, 3.4, 1.33, 1.21],
        [4.12, 3.67, 1.47, 1.19],
        [5.2, 3.98, 1.63, 1.16],
    ],
];

/// The Poisson ratios of the table's three columns.
const TABLE_POISSON: [f64; 3] = [0.0, 0.25, 0.5];

/// Kalker's dimensionless linear creep coefficients at one axis ratio and Poisson ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerCoefficients {
    /// C₁₁ [-]: longitudinal creepage → longitudinal force.
    pub c11: f64,
    /// C₂₂ [-]: lateral creepage → lateral force.
    pub c22: f64,
    /// C₂₃ [-]: spin → lateral force (and lateral creepage → spin moment).
    pub c23: f64,
    /// C₃₃ [-]: spin → spin moment.
    pub c33: f64,
}

impl KalkerCoefficients {
    fn from_array(c: [f64; 4]) -> Self {
        Self {
            c11: c[0],
            c22: c[1],
            c23: c[2],
            c33: c[3],
        }
    }
}

/// Kalker's C₁₁, C₂₂, C₂₃, C₃₃ for axis ratio g = a/b [-] and Poisson ratio ν [-].
///
/// `axis_ratio`: g = a/b [-], a along the rolling direction, in [0.1, 10].
/// `poisson_ratio`: combined ν [-], in [0, 0.5).
///
/// # Formula
/// Linear interpolation in x = a/b (g ≤ 1) or x = b/a (g > 1) on the 0.1 grid, then the quadratic
/// Lagrange polynomial through ν = 0, 0.25, 0.5 applied to 1/C (CONTACT, `linrol`):
/// ```text
/// 1/C(ν) = L₀(ν)/C(0) + L₁(ν)/C(0.25) + L₂(ν)/C(0.5)
/// L₀ = (ν − ¼)(ν − ½)/(⅛),  L₁ = ν(ν − ½)/(−1/16),  L₂ = ν(ν − ¼)/(⅛)
/// ```
///
/// # Errors
/// [`ContactError::AxisRatioOutsideTable`] if g is outside [0.1, 10] or not finite;
/// [`ContactError::InvalidPoissonRatio`] if ν is outside [0, 0.5).
///
/// # Examples
/// ```
/// use raildyn_contact::kalker::kalker_coefficients;
///
/// // Circular patch, ν = 0.25: Kalker's Table E.3 gives C11 = 4.12, C22 = 3.67.
/// let c = kalker_coefficients(1.0, 0.25)?;
/// assert!((c.c11 - 4.12).abs() < 1e-12 && (c.c22 - 3.67).abs() < 1e-12);
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn kalker_coefficients(axis_ratio: f64, poisson_ratio: f64) -> Result<KalkerCoefficients> {
    if !(0.1..=10.0).contains(&axis_ratio) {
        return Err(ContactError::AxisRatioOutsideTable(axis_ratio));
    }
    if !(0.0..0.5).contains(&poisson_ratio) {
        return Err(ContactError::InvalidPoissonRatio(poisson_ratio));
    }
    let (table, x) = if axis_ratio <= 1.0 {
        (&TABLE_A_OVER_B, axis_ratio)
    } else {
        (&TABLE_B_OVER_A, 1.0 / axis_ratio)
    };
    // Grid x_i = 0.1·(i + 1), i = 0..9; x ∈ [0.1, 1].
    let position = (x * 10.0 - 1.0).clamp(0.0, 9.0);
    let lower = (position.floor() as usize).min(8);
    let t = position - lower as f64;
    let nu = poisson_ratio;
    let [n0, n1, n2] = TABLE_POISSON;
    let lagrange = [
        (nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2)),
        (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2)),
        (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1)),
    ];
    let mut out = [0.0; 4];
    for (k, value) in out.iter_mut().enumerate() {
        let mut inverse = 0.0;
        for (j, weight) in lagrange.iter().enumerate() {
            let c = (1.0 - t) * table[lower][j][k] + t * table[lower + 1][j][k];
            inverse += weight / c;
        }
        *value = 1.0 / inverse;
    }
    Ok(KalkerCoefficients::from_array(out))
}

/// Kalker's linear creep coefficients of a contact patch, in force units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepCoefficients {
    /// Longitudinal creep coefficient f₁₁ = G·a·b·C₁₁ [N].
    pub f11: f64,
    /// Lateral creep coefficient f₂₂ = G·a·b·C₂₂ [N].
    pub f22: f64,
    /// Lateral/spin creep coefficient f₂₃ = G·(ab)^1.5·C₂₃ [N·m].
    pub f23: f64,
    /// Spin creep coefficient f₃₃ = G·(ab)²·C₃₃ [N·m²].
    pub f33: f64,
    /// The dimensionless coefficients they were built from.
    pub kalker: KalkerCoefficients,
}

/// Creep coefficients f₁₁, f₂₂, f₂₃, f₃₃ of a Hertz patch between the bodies of `pair`.
///
/// # Formula
/// Kalker (1990), linear theory:
/// ```text
/// f₁₁ = G·a·b·C₁₁,  f₂₂ = G·a·b·C₂₂,  f₂₃ = G·(ab)^1.5·C₂₃,  f₃₃ = G·(ab)²·C₃₃
/// ```
/// with C from [`kalker_coefficients`] at g = a/b and the pair's combined ν.
///
/// # Errors
/// As [`kalker_coefficients`]: the patch's a/b must lie in [0.1, 10].
///
/// # Examples
/// ```
/// use raildyn_contact::{ElasticMaterial, combined, hertz::hertz, kalker::creep_coefficients};
///
/// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
/// let pair = combined(&steel, &steel)?;
/// let patch = hertz(82.0e3, 0.8464, 2.406, &pair)?;
/// let f = creep_coefficients(&patch, &pair)?;
/// assert!(f.f11 > f.f22 && f.f33 > 0.0);
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn creep_coefficients(
    patch: &HertzContact,
    pair: &CombinedMaterial,
) -> Result<CreepCoefficients> {
    let kalker = kalker_coefficients(patch.axis_ratio(), pair.poisson_ratio())?;
    let g = pair.shear_modulus();
    let ab = patch.semi_axis_rolling() * patch.semi_axis_lateral();
    Ok(CreepCoefficients {
        f11: g * ab * kalker.c11,
        f22: g * ab * kalker.c22,
        f23: g * ab.powf(1.5) * kalker.c23,
        f33: g * ab * ab * kalker.c33,
        kalker,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Grid values are reproduced up to the roundings of 1/(1/C) and of Lagrange weights that are
    /// exactly 0 and 1 at the nodes.
    const AT_NODES: f64 = 1e-13;

    fn fixture() -> Vec<(String, f64, f64, [f64; 4])> {
        let table = raildyn_io::TableReader::new()
            .text_column("g_ratio_kind")
            .read_text(
                include_str!("../../../fixtures/contact/kalker_linear_coefficients.csv"),
                "fixtures/contact/kalker_linear_coefficients.csv",
            )
            .expect("the fixture reads");
        let col = |name: &str| table.column(name).expect("fixture column");
        let kind = table.text("g_ratio_kind").expect("fixture column");
        let (g, nu) = (col("g"), col("nu"));
        let c = [col("C11"), col("C22"), col("C23"), col("C33")];
        (0..table.rows())
            .map(|k| (kind[k].clone(), g[k], nu[k], c.map(|column| column[k])))
            .collect()
    }

    /// Every row of `fixtures/contact/kalker_linear_coefficients.csv` (Kalker 1990, Table E.3):
    /// the embedded table equals the file and the interpolation returns the node values.
    #[test]
    fn reproduces_every_table_value() {
        let rows = fixture();
        assert_eq!(rows.len(), 60);
        for (half, x, nu, c) in rows {
            let g = if half == "a/b" { x } else { 1.0 / x };
            // ν = 0.5 is excluded from the accepted range: check it through the table directly.
            let computed = if nu < 0.5 {
                let k = kalker_coefficients(g, nu).unwrap();
                [k.c11, k.c22, k.c23, k.c33]
            } else {
                let table = if half == "a/b" {
                    &TABLE_A_OVER_B
                } else {
                    &TABLE_B_OVER_A
                };
                table[(x * 10.0).round() as usize - 1][2]
            };
            for k in 0..4 {
                assert!(
                    ((computed[k] - c[k]) / c[k]).abs() <= AT_NODES,
                    "{half} {x} ν {nu} C[{k}]: {} vs {}",
                    computed[k],
                    c[k]
                );
            }
        }
    }

    /// Midway between grid points in g the value is the mean of its neighbours (linear in g).
    #[test]
    fn linear_in_g_within_a_half() {
        let mid = kalker_coefficients(0.35, 0.25).unwrap();
        assert!((mid.c11 - 0.5 * (3.44 + 3.53)).abs() <= AT_NODES * 4.0);
        let mid = kalker_coefficients(1.0 / 0.45, 0.0).unwrap();
        assert!((mid.c23 - 0.5 * (2.88 + 2.35)).abs() <= AT_NODES * 4.0);
    }

    /// Between ν nodes 1/C follows the parabola through the three nodes: at ν = 0.125,
    /// L = (3/8, 3/4, −1/8).
    #[test]
    fn quadratic_in_inverse_across_poisson() {
        let c = kalker_coefficients(1.0, 0.125).unwrap();
        let expected = 1.0 / (0.375 / 3.4 + 0.75 / 4.12 - 0.125 / 5.2);
        assert!((c.c11 - expected).abs() <= AT_NODES * 4.0, "{}", c.c11);
    }

    #[test]
    fn outside_the_table_is_an_error() {
        for g in [0.0999, 10.001, f64::NAN, -1.0, f64::INFINITY] {
            assert!(
                matches!(
                    kalker_coefficients(g, 0.25),
                    Err(ContactError::AxisRatioOutsideTable(_))
                ),
                "g = {g}"
            );
        }
        for nu in [-0.1, 0.5, f64::NAN] {
            assert!(matches!(
                kalker_coefficients(1.0, nu),
                Err(ContactError::InvalidPoissonRatio(_))
            ));
        }
        assert!(kalker_coefficients(0.1, 0.0).is_ok() && kalker_coefficients(10.0, 0.0).is_ok());
    }

    /// The two halves meet at a/b = 1 and the function is continuous across it.
    #[test]
    fn continuous_across_the_halves() {
        let below = kalker_coefficients(1.0 - 1e-9, 0.3).unwrap();
        let above = kalker_coefficients(1.0 + 1e-9, 0.3).unwrap();
        assert!((below.c33 - above.c33).abs() < 1e-7);
    }
}
