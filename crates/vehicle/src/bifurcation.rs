//! Nonlinear critical speed by the describing function (Iwnicki & Wickens §3.1, Fig. 5): the
//! equivalent conicity λe(ŷ) of the measured wheel–rail geometry turns the linear model into one
//! per amplitude, and each amplitude's critical speed traces the limit-cycle branch.
//!
//! # Formula
//! ```text
//! λe(ŷ)     equivalent conicity at amplitude ŷ (harmonic linearisation of Δr(y))
//! V*(ŷ)     critical speed of the linear model with λ = λe(ŷ)
//! a limit cycle of amplitude ŷ exists at V = V*(ŷ)
//! stable    where dV*/dŷ > 0: a larger amplitude needs a higher speed to grow, so it decays
//! unstable  where dV*/dŷ < 0
//! V_min = min over ŷ of V*(ŷ): the lowest speed at which a limit cycle exists
//! ```
//! The conicity curve is an input (from `raildyn-contact`, or a table): this module stays a pure
//! function of the vehicle and λe(ŷ).

use crate::critical::{SearchOptions, critical_speed};
use crate::error::{Result, VehicleError};
use crate::vehicle::VehicleParameters;
use rayon::prelude::*;

/// One point of the bifurcation diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPoint {
    /// Amplitude ŷ [m].
    pub amplitude: f64,
    /// Equivalent conicity λe(ŷ) [-].
    pub conicity: f64,
    /// Critical speed V*(ŷ) [m/s], `None` when stable in the search range.
    pub critical_speed: Option<f64>,
    /// ω at V*(ŷ) [rad/s].
    pub omega: Option<f64>,
    /// Whether the limit cycle here is stable (dV*/dŷ > 0), when both neighbours are known.
    pub stable: Option<bool>,
}

/// The bifurcation diagram: limit-cycle amplitude against speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Bifurcation {
    /// The points, in order of amplitude.
    pub points: Vec<BranchPoint>,
    /// (V_min [m/s], ŷ [m]): the lowest speed at which a limit cycle exists, and its amplitude.
    pub lowest_limit_cycle: Option<(f64, f64)>,
}

/// The bifurcation diagram of `vehicle` for a conicity curve given as `(ŷ [m], λe [-])` pairs,
/// in increasing amplitude.
///
/// # Errors
/// [`VehicleError::InvalidParameter`] for a non-finite or negative conicity, or amplitudes that
/// are not positive and strictly increasing; the errors of [`critical_speed`].
pub fn bifurcation(
    vehicle: &VehicleParameters,
    curve: &[(f64, f64)],
    options: &SearchOptions,
) -> Result<Bifurcation> {
    for (i, &(a, l)) in curve.iter().enumerate() {
        let increasing = i == 0 || a > curve[i - 1].0;
        if !(a.is_finite() && a > 0.0 && increasing) {
            return Err(VehicleError::InvalidParameter {
                key: format!("amplitude #{i} [m]"),
                requirement: "finite, > 0 and strictly increasing",
                value: a,
            });
        }
        if !(l.is_finite() && l >= 0.0) {
            return Err(VehicleError::InvalidParameter {
                key: format!("conicity at amplitude {a} m"),
                requirement: "finite and >= 0",
                value: l,
            });
        }
    }
    // The amplitudes are independent linear problems: solved in parallel (rayon).
    let mut points: Vec<BranchPoint> = curve
        .par_iter()
        .map(|&(amplitude, conicity)| {
            let mut v = vehicle.clone();
            v.wheelset.conicity = conicity;
            let r = critical_speed(&v.model()?.assemble(), options)?;
            Ok(BranchPoint {
                amplitude,
                conicity,
                critical_speed: r.speed,
                omega: r.omega(),
                stable: None,
            })
        })
        .collect::<Result<_>>()?;
    // Stability from the slope dV*/dŷ by central differences (one-sided at the ends).
    let n = points.len();
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
        if lo == hi {
            continue;
        }
        if let (Some(a), Some(b)) = (points[lo].critical_speed, points[hi].critical_speed) {
            points[i].stable = Some(b > a);
        }
    }
    let lowest_limit_cycle = points
        .iter()
        .filter_map(|p| p.critical_speed.map(|v| (v, p.amplitude)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Bifurcation {
        points,
        lowest_limit_cycle,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file;

    fn rig() -> VehicleParameters {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/vehicles/iwnicki-roller-rig.toml"
        ))
        .expect("rig fixture");
        file::parse(&text, &[]).expect("rig")
    }

    #[test]
    fn constant_conicity_gives_the_linear_critical_speed_everywhere() {
        let rig = rig();
        let linear = critical_speed(&rig.model().unwrap().assemble(), &SearchOptions::default())
            .unwrap()
            .speed
            .unwrap();
        let curve: Vec<(f64, f64)> = (1..=4).map(|k| (f64::from(k) * 1e-3, 0.01)).collect();
        let b = bifurcation(&rig, &curve, &SearchOptions::default()).unwrap();
        for p in &b.points {
            assert!((p.critical_speed.unwrap() - linear).abs() < 1e-9);
        }
    }

    #[test]
    fn rising_conicity_lowers_the_speed_and_makes_an_unstable_branch() {
        // λe growing with amplitude (flange approach): V* falls with ŷ, so the branch is
        // unstable and the lowest limit-cycle speed sits at the largest amplitude.
        let curve: Vec<(f64, f64)> = (1..=5)
            .map(|k| (f64::from(k) * 1e-3, 0.01 * (1.0 + 0.3 * f64::from(k))))
            .collect();
        let b = bifurcation(&rig(), &curve, &SearchOptions::default()).unwrap();
        let speeds: Vec<f64> = b.points.iter().map(|p| p.critical_speed.unwrap()).collect();
        assert!(speeds.windows(2).all(|w| w[1] < w[0]), "{speeds:?}");
        assert!(b.points.iter().all(|p| p.stable == Some(false)));
        let (v, a) = b.lowest_limit_cycle.unwrap();
        assert!((a - 5e-3).abs() < 1e-12 && (v - speeds[4]).abs() < 1e-12);
    }

    #[test]
    fn bad_curves_are_rejected() {
        let rig = rig();
        let o = SearchOptions::default();
        assert!(bifurcation(&rig, &[(1e-3, 0.01), (1e-3, 0.02)], &o).is_err());
        assert!(bifurcation(&rig, &[(1e-3, f64::NAN)], &o).is_err());
        assert!(bifurcation(&rig, &[(-1e-3, 0.01)], &o).is_err());
    }
}
