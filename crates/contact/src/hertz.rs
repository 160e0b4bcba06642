//! Hertz normal contact of two elastic bodies: the elliptic patch, its pressure and the approach.
//!
//! The undeformed gap near the first point of contact is the quadratic h = A·x² + B·y², x along
//! the rolling direction and y lateral; A and B are the curvature sums (half the sums of the
//! principal curvatures of both bodies in each direction). The contact patch is an ellipse with
//! semi-axes a (along x) and b (along y) and the pressure is semi-ellipsoidal,
//! p = p₀·√(1 − x²/a² − y²/b²). The exact solution is found through the complete elliptic integrals
//! K(e), E(e) of the eccentricity e, not through the classic m/n table (which is only a check).
//!
//! # Equations
//! Johnson (1985), *Contact Mechanics*, §3.5 and §4.2, eq. (3.60)–(3.62) and (4.25)–(4.28), with
//! a₁ ≥ b₁ the major and minor semi-axes, k = b₁/a₁, e² = 1 − k², A₁ ≤ B₁ the matching curvature
//! sums (the major axis lies along the smaller curvature sum):
//! ```text
//! B₁/A₁ = (E(e)/k² − K(e)) / (K(e) − E(e))          eccentricity equation, solved for k
//! a₁³   = 3·N·(K − E) / (2π·E*·A₁·e²)               major semi-axis
//! b₁    = k·a₁                                      minor semi-axis
//! p₀    = 3·N / (2π·a·b)                            maximum pressure
//! δ     = p₀·b₁·K(e) / E*                           approach of distant points
//! 1/E*  = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂
//! ```
//! K and E come from the arithmetic–geometric mean (Abramowitz & Stegun (1964), §17.6), with
//! K − E summed from positive terms so that nearly circular patches keep full precision.

use crate::error::{ContactError, Result};
use crate::material::CombinedMaterial;
use std::f64::consts::PI;

/// The solved Hertz contact patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzContact {
    semi_axis_rolling: f64,
    semi_axis_lateral: f64,
    max_pressure: f64,
    approach: f64,
    load: f64,
}

impl HertzContact {
    /// Semi-axis a [m] of the contact ellipse along the rolling direction.
    pub fn semi_axis_rolling(&self) -> f64 {
        self.semi_axis_rolling
    }

    /// Semi-axis b [m] of the contact ellipse along the lateral direction.
    pub fn semi_axis_lateral(&self) -> f64 {
        self.semi_axis_lateral
    }

    /// Axis ratio g = a/b [-] (a along the rolling direction), the argument of Kalker's table.
    pub fn axis_ratio(&self) -> f64 {
        self.semi_axis_rolling / self.semi_axis_lateral
    }

    /// Maximum contact pressure p₀ [Pa] at the patch centre.
    pub fn max_pressure(&self) -> f64 {
        self.max_pressure
    }

    /// Approach δ [m]: mutual approach of distant points of the two bodies.
    pub fn approach(&self) -> f64 {
        self.approach
    }

    /// Normal load N [N] the patch carries.
    pub fn load(&self) -> f64 {
        self.load
    }
}

/// Principal radii of a wheel–rail (or wheel–roller) contact, from which the curvature sums follow.
///
/// | Name | Symbol | Unit | Range |
/// | --- | --- | --- | --- |
/// | `wheel_rolling_radius` | r_w | m | (0, ∞) |
/// | `wheel_transverse_radius` | R_w | m | non-zero; negative when concave (flange root, worn tread), ±∞ for a cone |
/// | `rail_crown_radius` | R_r | m | (0, ∞]; ∞ for a flat head |
/// | `roller_radius` | R_roller | m | (0, ∞]; ∞ for a straight rail (the default) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRadii {
    /// Wheel rolling radius r_w [m].
    pub wheel_rolling_radius: f64,
    /// Wheel transverse profile radius R_w [m]; negative for a concave profile, infinite allowed.
    pub wheel_transverse_radius: f64,
    /// Rail (or roller) crown radius R_r [m]; infinite allowed.
    pub rail_crown_radius: f64,
    /// Roller radius R_roller [m] of a roller rig (adds to the rolling-direction curvature);
    /// `f64::INFINITY` on track.
    pub roller_radius: f64,
}

impl ContactRadii {
    /// The curvature sums (A, B) [1/m] of the gap h = A·x² + B·y².
    ///
    /// # Formula
    /// Johnson (1985), §4.2, eq. (4.7)–(4.8) for orthogonal principal planes:
    /// ```text
    /// A = ½·(1/r_w + 1/R_roller)
    /// B = ½·(1/R_w + 1/R_r)
    /// ```
    ///
    /// # Errors
    /// [`ContactError::InvalidHertzInput`] if a radius is NaN, zero, or negative where it must be
    /// positive (rolling, crown and roller radii); if a curvature sum is not positive (a concave
    /// wheel tighter than the rail crown: conformal contact, outside Hertz theory).
    ///
    /// # Examples
    /// ```
    /// use raildyn_contact::hertz::ContactRadii;
    ///
    /// let radii = ContactRadii {
    ///     wheel_rolling_radius: 0.46,
    ///     wheel_transverse_radius: f64::INFINITY, // conical tread
    ///     rail_crown_radius: 0.3,
    ///     roller_radius: f64::INFINITY,            // track, not a rig
    /// };
    /// let (a, b) = radii.curvature_sums()?;
    /// assert!((a - 0.5 / 0.46).abs() < 1e-12 && (b - 0.5 / 0.3).abs() < 1e-12);
    /// # Ok::<(), raildyn_contact::ContactError>(())
    /// ```
    pub fn curvature_sums(&self) -> Result<(f64, f64)> {
        let positive = |name, value: f64| {
            if value > 0.0 {
                Ok(1.0 / value)
            } else {
                Err(ContactError::InvalidHertzInput {
                    name,
                    expected: "> 0 (infinity allowed where stated)",
                    value,
                })
            }
        };
        let rolling = positive("wheel rolling radius r_w [m]", self.wheel_rolling_radius)?;
        if rolling == 0.0 {
            return Err(ContactError::InvalidHertzInput {
                name: "wheel rolling radius r_w [m]",
                expected: "finite and > 0",
                value: self.wheel_rolling_radius,
            });
        }
        let roller = positive("roller radius R_roller [m]", self.roller_radius)?;
        let crown = positive("rail crown radius R_r [m]", self.rail_crown_radius)?;
        let transverse = self.wheel_transverse_radius;
        if transverse.is_nan() || transverse == 0.0 {
            return Err(ContactError::InvalidHertzInput {
                name: "wheel transverse radius R_w [m]",
                expected: "non-zero (negative when concave, infinity allowed)",
                value: transverse,
            });
        }
        let a = 0.5 * (rolling + roller);
        let b = 0.5 * (1.0 / transverse + crown);
        if b.is_nan() || b <= 0.0 {
            return Err(ContactError::InvalidHertzInput {
                name: "lateral curvature sum B = ½(1/R_w + 1/R_r) [1/m]",
                expected: "> 0 (a concave wheel must be flatter than the rail crown)",
                value: b,
            });
        }
        Ok((a, b))
    }
}

/// Solve the Hertz problem for load `load` N [N] and curvature sums `curvature_rolling` A and
/// `curvature_lateral` B [1/m] between the bodies of `pair`.
///
/// # Errors
/// [`ContactError::InvalidHertzInput`] if N is not finite and > 0 (a negative load is a lift-off,
/// not a contact), or A or B is not finite and > 0.
///
/// # Examples
/// CONTACT's example `fastsim.inp` (eve70a/CONTACT): G = 82 GPa, ν = 0.28, N = 82 kN,
/// A = 0.8464 1/m, B = 2.406 1/m gives a = 8.000 mm, b = 4.000 mm.
/// ```
/// use raildyn_contact::{ElasticMaterial, combined, hertz::hertz};
///
/// let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28)?;
/// let patch = hertz(82.0e3, 0.8464, 2.406, &combined(&steel, &steel)?)?;
/// assert!((patch.semi_axis_rolling() - 8.000e-3).abs() < 5e-7);
/// assert!((patch.semi_axis_lateral() - 4.000e-3).abs() < 5e-7);
/// # Ok::<(), raildyn_contact::ContactError>(())
/// ```
pub fn hertz(
    load: f64,
    curvature_rolling: f64,
    curvature_lateral: f64,
    pair: &CombinedMaterial,
) -> Result<HertzContact> {
    let check = |name, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(ContactError::InvalidHertzInput {
                name,
                expected: "finite and > 0",
                value,
            })
        }
    };
    check("normal load N [N]", load)?;
    check("curvature sum A (rolling) [1/m]", curvature_rolling)?;
    check("curvature sum B (lateral) [1/m]", curvature_lateral)?;
    let e_star = pair.contact_modulus();
    let (small, large) = if curvature_rolling <= curvature_lateral {
        (curvature_rolling, curvature_lateral)
    } else {
        (curvature_lateral, curvature_rolling)
    };
    let k = axis_ratio_for(large / small);
    let integrals = EllipticIntegrals::new(k);
    // a₁³ = 3·N·(K − E)/(2π·E*·A₁·e²), with (K − E)/e² computed directly.
    let major = (3.0 * load * integrals.k_minus_e_over_m / (2.0 * PI * e_star * small)).cbrt();
    let minor = k * major;
    let max_pressure = 3.0 * load / (2.0 * PI * major * minor);
    let approach = max_pressure * minor * integrals.k / e_star;
    let (semi_axis_rolling, semi_axis_lateral) = if curvature_rolling <= curvature_lateral {
        (major, minor)
    } else {
        (minor, major)
    };
    Ok(HertzContact {
        semi_axis_rolling,
        semi_axis_lateral,
        max_pressure,
        approach,
        load,
    })
}

/// Complete elliptic integrals of the first and second kind for the complementary modulus k.
#[derive(Debug, Clone, Copy)]
struct EllipticIntegrals {
    /// K(m), m = 1 − k².
    k: f64,
    /// (K − E)/m, summed from positive terms.
    k_minus_e_over_m: f64,
}

impl EllipticIntegrals {
    /// Arithmetic–geometric mean: a₀ = 1, b₀ = k, K = π/(2·AGM), K − E = K·Σ 2ⁿ⁻¹·cₙ² with
    /// c₀² = m and cₙ₊₁ = cₙ²/(4·aₙ₊₁) (Abramowitz & Stegun 17.6.1–17.6.4). The sum divided by m
    /// starts with ½ + (1 − k)/(4(1 + k)), every term positive.
    fn new(k: f64) -> Self {
        // a₁, b₁ and c₁ = (a₀ − b₀)/2.
        let (mut a, mut b) = (0.5 * (1.0 + k), k.sqrt());
        let mut c = 0.5 * (1.0 - k);
        // s = cₙ²/m for n = 1; m = (1 − k)(1 + k).
        let mut s = (1.0 - k) / (4.0 * (1.0 + k));
        let mut weight = 1.0; // 2ⁿ⁻¹ for n = 1
        let mut sum = 0.5 + s;
        for _ in 0..64 {
            let a_next = 0.5 * (a + b);
            b = (a * b).sqrt();
            a = a_next;
            if c <= f64::EPSILON * a * 1e-3 {
                break;
            }
            let c_next = c * c / (4.0 * a);
            // s_{n+1} = s_n · (c_{n+1}/c_n)²
            s *= (c_next / c) * (c_next / c);
            c = c_next;
            weight *= 2.0;
            sum += weight * s;
        }
        let k_full = PI / (2.0 * a);
        Self {
            k: k_full,
            k_minus_e_over_m: k_full * sum,
        }
    }

    /// B₁/A₁ = (E − k²K)/(k²·(K − E)) = (K − (K − E)/m)/(k²·(K − E)/m).
    fn curvature_ratio(k: f64) -> f64 {
        let i = Self::new(k);
        (i.k - i.k_minus_e_over_m) / (k * k * i.k_minus_e_over_m)
    }
}

/// The axis ratio k = b₁/a₁ ∈ (0, 1] whose eccentricity equation gives the curvature ratio
/// `ratio` = B₁/A₁ ≥ 1: bisection on ln k (the ratio decreases monotonically in k), to the
/// resolution of `f64`.
fn axis_ratio_for(ratio: f64) -> f64 {
    if ratio <= 1.0 {
        return 1.0;
    }
    let (mut low, mut high) = (-1.0_f64, 0.0_f64);
    while EllipticIntegrals::curvature_ratio(low.exp()) < ratio && low > -700.0 {
        high = low;
        low *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        if EllipticIntegrals::curvature_ratio(mid.exp()) > ratio {
            low = mid;
        } else {
            high = mid;
        }
    }
    (0.5 * (low + high)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{ElasticMaterial, combined};

    /// CONTACT prints a, b to four significant digits (8.000 mm): half a unit of the last digit.
    const CONTACT_4_DIGITS: f64 = 5e-4;
    /// The "exact" m, n columns of the fixture are printed with four decimals.
    const TABLE_4_DECIMALS: f64 = 5e-5;
    /// The classic m/n table is rounded and partly read off graphs (its θ = 0.5° row is 0.7 % off
    /// the exact value): it is checked to 1 %.
    const CLASSIC_TABLE: f64 = 1e-2;
    /// A circle, computed through the elliptic branch with k = 1: a few roundings.
    const CLOSED_FORM: f64 = 1e-13;

    fn contact_steel() -> CombinedMaterial {
        let steel = ElasticMaterial::new(2.0 * 82.0e9 * 1.28, 0.28).expect("valid steel");
        combined(&steel, &steel).expect("identical bodies combine")
    }

    fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= tolerance,
            "{what}: got {actual}, expected {expected}, relative error {error:e} > {tolerance:e}"
        );
    }

    /// eve70a/CONTACT example `fastsim.inp`: N = 82 kN, A = 0.8464e-3 1/mm, B = 0.2406e-2 1/mm →
    /// a = 8.000 mm, b = 4.000 mm, approach 0.09266 mm, p_max 1223 N/mm².
    #[test]
    fn contact_fastsim_case() {
        let p = hertz(82e3, 0.8464, 2.406, &contact_steel()).unwrap();
        assert_rel(p.semi_axis_rolling(), 8.000e-3, CONTACT_4_DIGITS, "a");
        assert_rel(p.semi_axis_lateral(), 4.000e-3, CONTACT_4_DIGITS, "b");
        assert_rel(p.approach(), 0.09266e-3, CONTACT_4_DIGITS, "δ");
        assert_rel(p.max_pressure(), 1223e6, CONTACT_4_DIGITS, "p₀");
    }

    /// eve70a/CONTACT example `tractcurv.inp`: N = 106.7 kN, A = 0.8e-3 1/mm, B = 0.2814e-3 1/mm
    /// → a = 6.304 mm, b = 12.61 mm (major axis lateral: A > B).
    #[test]
    fn contact_tractcurv_case() {
        let p = hertz(106.7e3, 0.8, 0.2814, &contact_steel()).unwrap();
        assert_rel(p.semi_axis_rolling(), 6.304e-3, CONTACT_4_DIGITS, "a");
        assert_rel(p.semi_axis_lateral(), 12.61e-3, CONTACT_4_DIGITS, "b");
    }

    /// Equal curvatures give Hertz's circle: a = (3NR/(4E*))^⅓, δ = a²/R, p₀ = 3N/(2πa²)
    /// (Johnson 1985, eq. 4.22–4.23), with A = B = 1/(2R).
    #[test]
    fn equal_curvatures_give_the_circle() {
        let pair = contact_steel();
        let (load, radius) = (10e3, 0.25);
        let p = hertz(load, 0.5 / radius, 0.5 / radius, &pair).unwrap();
        let a = (3.0 * load * radius / (4.0 * pair.contact_modulus())).cbrt();
        assert_rel(p.semi_axis_rolling(), a, CLOSED_FORM, "a");
        assert_rel(p.semi_axis_lateral(), a, CLOSED_FORM, "b");
        assert_rel(p.approach(), a * a / radius, CLOSED_FORM, "δ");
        assert_rel(
            p.max_pressure(),
            3.0 * load / (2.0 * PI * a * a),
            CLOSED_FORM,
            "p₀",
        );
    }

    /// `fixtures/contact/hertz_mn_table.csv`: m = a₁/c, n = b₁/c with c = (3N/(4E*(A+B)))^⅓ and
    /// cos θ = |B − A|/(A + B), against the exact columns (4 decimals) and the classic table (1 %).
    #[test]
    fn hertz_m_n_table() {
        let table = raildyn_io::NumericTable::from_text(
            include_str!("../../../fixtures/contact/hertz_mn_table.csv"),
            "fixtures/contact/hertz_mn_table.csv",
        )
        .expect("the fixture reads");
        let col = |name: &str| table.column(name).expect("fixture column");
        let (thetas, m_classic, n_classic) =
            (col("theta_deg"), col("m_tabulated"), col("n_tabulated"));
        let (m_exact, n_exact) = (col("m_exact"), col("n_exact"));
        let pair = contact_steel();
        let load = 1e4;
        let mut rows = 0;
        for k in 0..table.rows() {
            let theta = thetas[k].to_radians();
            // A + B = 2, B − A = 2 cos θ.
            let (a_sum, b_sum) = (1.0 - theta.cos(), 1.0 + theta.cos());
            let p = hertz(load, a_sum, b_sum, &pair).unwrap();
            let c = (3.0 * load / (4.0 * pair.contact_modulus() * 2.0)).cbrt();
            let (m, n) = (p.semi_axis_rolling() / c, p.semi_axis_lateral() / c);
            assert!(
                (m - m_exact[k]).abs() <= TABLE_4_DECIMALS * 1.0001,
                "θ {}: m {m} vs {}",
                thetas[k],
                m_exact[k]
            );
            assert!(
                (n - n_exact[k]).abs() <= TABLE_4_DECIMALS * 1.0001,
                "θ {}: n {n} vs {}",
                thetas[k],
                n_exact[k]
            );
            assert_rel(m, m_classic[k], CLASSIC_TABLE, "classic m");
            assert_rel(n, n_classic[k], CLASSIC_TABLE, "classic n");
            rows += 1;
        }
        assert_eq!(rows, 23);
    }

    /// Hertz's scaling laws (Johnson 1985, eq. 4.25–4.28): at fixed curvatures a, b ∝ N^⅓,
    /// δ ∝ N^⅔ and p₀ ∝ N^⅓; the axis ratio does not depend on the load.
    #[test]
    fn load_scaling_laws() {
        let pair = contact_steel();
        let p = hertz(1e4, 0.7, 3.1, &pair).unwrap();
        let q = hertz(8e4, 0.7, 3.1, &pair).unwrap();
        assert_rel(
            q.semi_axis_rolling(),
            2.0 * p.semi_axis_rolling(),
            CLOSED_FORM,
            "a",
        );
        assert_rel(
            q.semi_axis_lateral(),
            2.0 * p.semi_axis_lateral(),
            CLOSED_FORM,
            "b",
        );
        assert_rel(q.approach(), 4.0 * p.approach(), CLOSED_FORM, "δ");
        assert_rel(q.max_pressure(), 2.0 * p.max_pressure(), CLOSED_FORM, "p₀");
    }

    #[test]
    fn swapping_curvatures_swaps_axes() {
        let pair = contact_steel();
        let p = hertz(5e4, 1.0, 3.0, &pair).unwrap();
        let q = hertz(5e4, 3.0, 1.0, &pair).unwrap();
        assert_rel(
            p.semi_axis_rolling(),
            q.semi_axis_lateral(),
            CLOSED_FORM,
            "a↔b",
        );
        assert_rel(p.approach(), q.approach(), CLOSED_FORM, "δ");
    }

    #[test]
    fn rejects_bad_input() {
        let pair = contact_steel();
        for (n, a, b) in [
            (-1.0, 1.0, 1.0),
            (0.0, 1.0, 1.0),
            (f64::NAN, 1.0, 1.0),
            (1.0, 0.0, 1.0),
            (1.0, 1.0, -2.0),
            (1.0, f64::INFINITY, 1.0),
        ] {
            assert!(
                matches!(
                    hertz(n, a, b, &pair),
                    Err(ContactError::InvalidHertzInput { .. })
                ),
                "{n} {a} {b}"
            );
        }
        let conformal = ContactRadii {
            wheel_rolling_radius: 0.46,
            wheel_transverse_radius: -0.1,
            rail_crown_radius: 0.3,
            roller_radius: f64::INFINITY,
        };
        assert!(matches!(
            conformal.curvature_sums(),
            Err(ContactError::InvalidHertzInput { .. })
        ));
    }

    /// A roller adds its curvature to the rolling direction: A = ½(1/r_w + 1/R_roller).
    #[test]
    fn roller_adds_rolling_curvature() {
        let r = ContactRadii {
            wheel_rolling_radius: 0.1,
            wheel_transverse_radius: f64::INFINITY,
            rail_crown_radius: 0.06,
            roller_radius: 0.2,
        };
        let (a, b) = r.curvature_sums().unwrap();
        assert_rel(a, 0.5 * (10.0 + 5.0), CLOSED_FORM, "A");
        assert_rel(b, 0.5 / 0.06, CLOSED_FORM, "B");
    }
}
