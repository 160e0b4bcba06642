//! Steady curving of the linear model: eq. (2) with the right-hand side Q of a curve of radius R
//! and a cant deficiency, solved for the steady state (q̈ = 0).
//!
//! # Formula
//! Every body's coordinates are relative to the track at its own position x along the vehicle
//! (x ahead of the reference point: the body centre, or the bogie or wheelset centre in those
//! configurations), curvature κ = 1/R (positive: a curve to the left, +y). A straight rigid
//! vehicle tangent at x = 0 stands at y = −κx²/2, ψ = −κx relative to the local track, so the
//! suspension's strains are a·(q − q_κ) and the steady equations are
//! ```text
//! (C + E)·q + (B/V + D)·q̇ = E·q_κ + Q_creep + Q_cant
//! Q_creep = −κ·f₁₁·l·Σ_w (2l·r_ψ + r₀·(r_βL − r_βR))   the wheel at s·l travels (1 − s·l·κ)·V
//! Q_cant  = m_i·a_y on each lateral coordinate,         a_y = −sign(κ)·g·I/(2l)
//! ```
//! with I the cant deficiency [m] over the contact-point base 2l (1.5 m at standard gauge) and g
//! = 9.80665 m/s². q̇ is zero except along the free motions N (K·N = 0: the spins of
//! independent wheels, the common spin of coupled ones, the controller's integrals), which may
//! turn at constant rates a: q̇ = N·a, Nᵀ·q = 0 (the free positions are arbitrary; we take zero).
//! The bordered system `[[C + E, (B/V + D)·N], [Nᵀ, 0]]·[q; a] = [Q; 0]` is solved by LU with
//! full pivoting; a singular one (reciprocal condition number below 1e-12) is a typed error.
//!
//! Per wheel s (+1 left, −1 right) the steady creepages, creep forces and wear number are
//! ```text
//! ξx_s = g_s·q̇/V − s·l·κ − s·(λ/r₀)·y_w,   ξy = r_y·q̇/V − ψ_w
//! F_x = −f₁₁·ξx,   F_y = −f₂₂·ξy,   Tγ = |F_x·ξx| + |F_y·ξy|   [N]
//! ```
//! Spin creep and the gravitational stiffness are neglected, as in the model: the lateral
//! forces are creep forces only. Inputs that contain rates see the track-relative rates
//! (zero in a steady curve).
//!
//! Wickens (2003), *Fundamentals of Rail Vehicle Dynamics*, ch. 7 (steady curving of the
//! linearised wheelset and bogie); the DLR paper §0.3.4 for the controller's aim: "the yaw angle
//! causes lateral friction forces just compensating the cant deficiency forces".

use crate::error::{Result, VehicleError};
use crate::model::LinearModel;
use crate::vehicle::Role;
use faer::Mat;
use faer::prelude::Solve;

/// Standard gravity g [m/s²] (CGPM 1901).
pub const GRAVITY: f64 = 9.806_65;

/// Singular values below this fraction of the largest make a free motion of C + E.
const NULL_SPACE: f64 = 1e-10;

/// The bordered steady system counts as singular below this reciprocal condition number.
const SINGULAR: f64 = 1e-12;

/// A steady curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    /// Radius R [m]; positive for a curve to the left, negative to the right; |R| > 0.
    pub radius: f64,
    /// Cant deficiency I [m] over the contact-point base 2l (negative: cant excess).
    pub cant_deficiency: f64,
    /// Speed V [m/s]; > 0.
    pub speed: f64,
}

/// One wheel's steady creep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelCurving {
    /// Longitudinal creepage ξx [-].
    pub creepage_longitudinal: f64,
    /// Lateral creepage ξy [-].
    pub creepage_lateral: f64,
    /// Longitudinal creep force on the wheel F_x [N] (+ forward).
    pub creep_force_longitudinal: f64,
    /// Lateral creep force on the wheel F_y [N] (+ left).
    pub creep_force_lateral: f64,
    /// Wear number Tγ = |F_x·ξx| + |F_y·ξy| [N].
    pub wear_number: f64,
}

/// One wheelset's steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsetCurving {
    /// The wheelset's name, e.g. `"wheelset 1"`.
    pub name: String,
    /// Lateral offset from the track centre y [m] (+ left).
    pub lateral_offset: f64,
    /// Yaw angle relative to the radial ψ [rad] (the angle of attack; + nose left).
    pub yaw_angle: f64,
    /// Left and right wheel.
    pub wheels: [WheelCurving; 2],
}

/// The steady state of a vehicle in a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyCurving {
    /// Per wheelset, in the model's order.
    pub wheelsets: Vec<WheelsetCurving>,
    /// The coordinates q [m, rad] (free motions at zero).
    pub coordinates: Vec<f64>,
    /// The coordinates' steady rates q̇ [m/s, rad/s] (non-zero only along free motions).
    pub rates: Vec<f64>,
    /// Unbalanced lateral acceleration a_y [m/s²] (+ left).
    pub unbalanced_acceleration: f64,
}

fn invalid(key: String, requirement: &'static str, value: f64) -> VehicleError {
    VehicleError::InvalidParameter {
        key,
        requirement,
        value,
    }
}

/// The steady state of `model` (with the `roles` of its coordinates, from
/// [`VehicleParameters::model_with_roles`](crate::VehicleParameters::model_with_roles)) in
/// `curve`.
///
/// # Errors
/// [`VehicleError::InvalidParameter`] for a zero or non-finite radius, a non-finite cant
/// deficiency or a speed not finite and > 0 (naming `radius`, `cant_deficiency`, `speed`);
/// [`VehicleError::InvalidModel`] when `roles` does not match the model or the steady system is
/// singular (a free motion that nothing damps).
pub fn steady_curving(model: &LinearModel, roles: &[Role], curve: &Curve) -> Result<SteadyCurving> {
    if !(curve.radius.is_finite() && curve.radius != 0.0) {
        return Err(invalid(
            "radius".into(),
            "finite and non-zero",
            curve.radius,
        ));
    }
    if !curve.cant_deficiency.is_finite() {
        return Err(invalid(
            "cant_deficiency".into(),
            "finite",
            curve.cant_deficiency,
        ));
    }
    if !(curve.speed.is_finite() && curve.speed > 0.0) {
        return Err(VehicleError::InvalidSpeed(curve.speed));
    }
    let n = model.dof();
    if roles.len() != n {
        return Err(VehicleError::InvalidModel(format!(
            "{} roles for {n} coordinates",
            roles.len()
        )));
    }
    let Some(first) = model.wheelsets().first() else {
        return Err(VehicleError::InvalidModel(
            "steady curving needs a wheelset".into(),
        ));
    };
    let kappa = 1.0 / curve.radius;
    let a_y =
        -kappa.signum() * GRAVITY * curve.cant_deficiency / (2.0 * first.contact_semi_spacing);
    let dot = |row: &[(usize, f64)], v: &[f64]| row.iter().map(|&(i, c)| c * v[i]).sum::<f64>();

    // Right-hand side.
    let q_kappa: Vec<f64> = roles
        .iter()
        .map(|r| match *r {
            Role::Lateral { x, .. } => -kappa * x * x / 2.0,
            Role::Yaw { x } => -kappa * x,
            _ => 0.0,
        })
        .collect();
    let e = model.stiffness_matrix();
    let mut rhs = vec![0.0; n];
    for (i, r) in rhs.iter_mut().enumerate() {
        *r = (0..n).map(|j| e[(i, j)] * q_kappa[j]).sum();
        if let Role::Lateral { mass, .. } = roles[i] {
            *r += mass * a_y;
        }
    }
    for (index, w) in model.wheelsets().iter().enumerate() {
        let (l, r0) = (w.contact_semi_spacing, w.rolling_radius);
        let k = -kappa * w.f11 * l;
        for &(i, c) in &w.yaw {
            rhs[i] += k * 2.0 * l * c;
        }
        if let Some(spin) = model.spins().iter().find(|s| s.wheelset == index) {
            for &(i, c) in &spin.left {
                rhs[i] += k * r0 * c;
            }
            for &(i, c) in &spin.right {
                rhs[i] -= k * r0 * c;
            }
        }
    }

    // C + E + feedback stiffness, and B/V + D + feedback damping.
    let (c, fk) = (
        model.creep_stiffness_matrix(),
        model.feedback_stiffness_matrix(),
    );
    let k = Mat::from_fn(n, n, |i, j| e[(i, j)] + c[(i, j)] + fk[(i, j)]);
    let (b_creep, d, fd) = (
        model.creep_damping_matrix(),
        model.damping_matrix(),
        model.feedback_damping_matrix(),
    );
    let m = Mat::from_fn(n, n, |i, j| {
        b_creep[(i, j)] / curve.speed + d[(i, j)] + fd[(i, j)]
    });

    let (q, rates) = solve_steady(&k, &m, &rhs)?;

    let wheelsets = model
        .wheelsets()
        .iter()
        .enumerate()
        .map(|(index, w)| {
            let (l, r0) = (w.contact_semi_spacing, w.rolling_radius);
            let y = dot(&w.lateral, &q);
            let psi = dot(&w.yaw, &q);
            let spin = model.spins().iter().find(|s| s.wheelset == index);
            let xi_y = dot(&w.lateral, &rates) / curve.speed - psi;
            let wheel = |side: f64, beta: Option<&Vec<(usize, f64)>>| {
                let g_rate =
                    -side * l * dot(&w.yaw, &rates) - beta.map_or(0.0, |row| r0 * dot(row, &rates));
                let xi_x = g_rate / curve.speed - side * l * kappa - side * w.conicity / r0 * y;
                let fx = -w.f11 * xi_x;
                let fy = -w.f22 * xi_y;
                WheelCurving {
                    creepage_longitudinal: xi_x,
                    creepage_lateral: xi_y,
                    creep_force_longitudinal: fx,
                    creep_force_lateral: fy,
                    wear_number: (fx * xi_x).abs() + (fy * xi_y).abs(),
                }
            };
            WheelsetCurving {
                name: w.name.clone(),
                lateral_offset: y,
                yaw_angle: psi,
                wheels: [
                    wheel(1.0, spin.map(|s| &s.left)),
                    wheel(-1.0, spin.map(|s| &s.right)),
                ],
            }
        })
        .collect();
    Ok(SteadyCurving {
        wheelsets,
        coordinates: q,
        rates,
        unbalanced_acceleration: a_y,
    })
}

/// The first entry of `values` that is NaN or infinite, with its index.
fn first_non_finite(values: impl IntoIterator<Item = f64>) -> Option<(usize, f64)> {
    values.into_iter().enumerate().find(|(_, v)| !v.is_finite())
}

/// The largest accepted backward error of the bordered solve: rounding of a backward-stable LU
/// (≈ n·ε ≈ 4e-15 for n ≈ 20) with a wide margin; a wrong pivot gives O(1).
const BACKWARD_ERROR: f64 = 1e-10;

/// The steady state of `K·q + M·q̇ = rhs` (module docs): the free motions N of K (its right null
/// space, by SVD), the bordered system by LU with full pivoting; returns (q, q̇ = N·a).
///
/// Every check sees NaN: a non-finite entry of K, M or `rhs`, a non-finite singular value or
/// solution is [`VehicleError::NotFinite`] (naming it), a backward error above
/// [`BACKWARD_ERROR`] is [`VehicleError::InaccurateSolve`] (a factorisation that went wrong, as
/// faer's full-pivoting LU did on AVX-512 through pulp's `x86-v4`: issue 26).
///
/// # Errors
/// As above; [`VehicleError::InvalidModel`] when the system is singular or an SVD fails.
pub(crate) fn solve_steady(
    k: &Mat<f64>,
    m: &Mat<f64>,
    rhs: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = k.nrows();
    for (name, matrix) in [("C + E", k), ("B/V + D", m)] {
        let entries = (0..n).flat_map(|i| (0..n).map(move |j| matrix[(i, j)]));
        if let Some((index, value)) = first_non_finite(entries) {
            return Err(VehicleError::NotFinite {
                what: format!("steady curving: {name} at ({}, {})", index / n, index % n),
                value,
            });
        }
    }
    if let Some((i, value)) = first_non_finite(rhs.iter().copied()) {
        return Err(VehicleError::NotFinite {
            what: format!("steady curving: right-hand side Q[{i}]"),
            value,
        });
    }
    // Free motions: the right null space of K.
    let svd = k
        .svd()
        .map_err(|_| VehicleError::InvalidModel("steady curving: SVD of C + E failed".into()))?;
    let sigma: Vec<f64> = (0..n).map(|i| svd.S().column_vector()[i]).collect();
    if let Some((i, value)) = first_non_finite(sigma.iter().copied()) {
        return Err(VehicleError::NotFinite {
            what: format!("steady curving: singular value {i} of C + E"),
            value,
        });
    }
    let largest = sigma.iter().copied().fold(0.0, f64::max);
    let v = svd.V();
    let free: Vec<usize> = (0..n)
        .filter(|&i| sigma[i] <= NULL_SPACE * largest)
        .collect();
    let nf = free.len();
    let null = Mat::from_fn(n, nf, |i, j| v[(i, free[j])]);
    let mn = m * &null;
    let size = n + nf;
    let bordered = Mat::from_fn(size, size, |i, j| match (i < n, j < n) {
        (true, true) => k[(i, j)],
        (true, false) => mn[(i, j - n)],
        (false, true) => null[(j, i - n)],
        (false, false) => 0.0,
    });
    // Reject a singular system by its singular values: a steady state that the data do not
    // determine (e.g. independent wheels without a lateral restraint, whose spins absorb every
    // longitudinal creepage, so that nothing fixes the lateral offset).
    let bordered_svd = bordered.singular_values().map_err(|_| {
        VehicleError::InvalidModel("steady curving: SVD of the steady system failed".into())
    })?;
    if let Some((i, value)) = first_non_finite(bordered_svd.iter().copied()) {
        return Err(VehicleError::NotFinite {
            what: format!("steady curving: singular value {i} of the bordered system"),
            value,
        });
    }
    let (hi, lo) = bordered_svd
        .iter()
        .fold((0.0_f64, f64::INFINITY), |(h, l), &v| (h.max(v), l.min(v)));
    if lo <= SINGULAR * hi {
        return Err(VehicleError::InvalidModel(format!(
            "steady curving: the steady state is not determined (condition number {:.1e}): a \
             motion that nothing resists or damps in a steady curve, e.g. independently rotating \
             wheels without a lateral restraint or a controller (the linear model has no \
             gravitational stiffness), or a body without lateral stiffness and zero conicity",
            hi / lo
        )));
    }
    let b = Mat::from_fn(size, 1, |i, _| if i < n { rhs[i] } else { 0.0 });
    let x = bordered.full_piv_lu().solve(&b);
    if let Some((i, value)) = first_non_finite((0..size).map(|i| x[(i, 0)])) {
        return Err(VehicleError::NotFinite {
            what: format!("steady curving: solution [q; a][{i}]"),
            value,
        });
    }
    // Backward error ‖A·x − b‖∞ / (‖A‖∞·‖x‖∞ + ‖b‖∞), all finite here.
    // ∞-norm of a matrix: the largest row sum of |entries| (a column's largest |entry|).
    let norm_inf = |m: &Mat<f64>| {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let residual = &bordered * &x - &b;
    let scale = norm_inf(&bordered) * norm_inf(&x) + norm_inf(&b);
    let misfit = norm_inf(&residual);
    // (x = b = 0 solves exactly.)
    let backward_error = if scale == 0.0 { misfit } else { misfit / scale };
    if backward_error.is_nan() || backward_error > BACKWARD_ERROR {
        return Err(VehicleError::InaccurateSolve {
            what: "steady curving: LU of the bordered system",
            backward_error,
            tolerance: BACKWARD_ERROR,
        });
    }
    let q: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    let rates: Vec<f64> = (0..n)
        .map(|i| (0..nf).map(|j| null[(i, j)] * x[(n + j, 0)]).sum())
        .collect();
    Ok((q, rates))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_in_a_matrix_or_the_load_is_reported_by_name() {
        let ones = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 });
        let nan = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { f64::NAN } else { 1.0 });
        let e = solve_steady(&nan, &ones, &[1.0, 2.0]).unwrap_err();
        assert!(
            matches!(&e, VehicleError::NotFinite { what, value }
                if what == "steady curving: C + E at (0, 1)" && value.is_nan()),
            "{e}"
        );
        let e = solve_steady(&ones, &nan, &[1.0, 2.0]).unwrap_err();
        assert!(
            matches!(&e, VehicleError::NotFinite { what, .. } if what.contains("B/V + D at (0, 1)")),
            "{e}"
        );
        let e = solve_steady(&ones, &ones, &[1.0, f64::INFINITY]).unwrap_err();
        assert!(
            matches!(&e, VehicleError::NotFinite { what, .. } if what.ends_with("Q[1]")),
            "{e}"
        );
        let (q, rates) = solve_steady(&ones, &ones, &[1.0, 2.0]).unwrap();
        assert_eq!((q, rates), (vec![1.0, 2.0], vec![0.0, 0.0]));
    }

    /// The bordered system on which faer's full-pivoting LU pivoted on a zero on an AVX-512
    /// processor while pulp's `x86-v4` was on (issue 26; `fixtures/vehicles/README.md`).
    #[test]
    fn the_bordered_system_that_found_issue_26_solves_to_rounding() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/vehicles/full-pivot-lu-dlr-curving.csv"
        );
        let text = std::fs::read_to_string(path).expect("fixture is readable");
        let rows: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
            .collect();
        let n = rows.len();
        assert_eq!(n, 19);
        let a = Mat::from_fn(n, n, |i, j| rows[i][j]);
        let b = Mat::from_fn(n, 1, |i, _| rows[i][n]);
        let x = a.full_piv_lu().solve(&b);
        let reference = a.partial_piv_lu().solve(&b);
        let r = &a * &x - &b;
        let misfit = (0..n).map(|i| r[(i, 0)].abs()).fold(0.0, f64::max);
        assert!(misfit.is_finite() && misfit < 1e-9, "residual {misfit}");
        for i in 0..n {
            // The two factorisations agree to rounding (|x| ≤ 1 here).
            assert!((x[(i, 0)] - reference[(i, 0)]).abs() < 1e-12, "x[{i}]");
        }
    }
}
