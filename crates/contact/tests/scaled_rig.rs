//! Geometric similarity of a scaled roller rig (DLR paper: every length scales by φ_l): a
//! wheelset and track made of the full-size S1002 / 60E1 1:40 profiles scaled by φ_l = 1/5, with
//! gauge, flange back, wheel radius and the reference dimensions (taping line, gauge-point depth)
//! scaled alike, has Δr_model(φ_l·y) = φ_l·Δr(y), the same roll angle, and therefore the same
//! equivalent conicity at the scaled amplitude φ_l·ŷ, by every method and either roll model.

use raildyn_contact::conicity::{ConicityMethod, DeltaRTable, conicity_curve};
use raildyn_contact::geometry::{RollModel, WheelsetTrack, WheelsetTrackSpec};
use raildyn_contact::profile::{Inclination, RailHead, rail_head, s1002_wheel};

/// The Iwnicki–Wickens rig's length scale.
const PHI: f64 = 0.2;
/// Relative agreement of full size and model [-]: ×0.2 is not exact in binary, so coordinates
/// differ by an ulp and so may the polyline minima; 1e-9 is far below any physical effect.
const SIMILARITY: f64 = 1e-9;

/// Agreement of the roll angles [rad]: the roll search stops at a gap residual of 1e-12 m, at
/// both scales, which leaves the angle uncertain by ~1e-12 rad.
const ROLL_AGREEMENT: f64 = 1e-10;

fn track(scale: f64, roll: RollModel) -> WheelsetTrack {
    // Scaling by 1 is exact: the full-size track goes through the same path.
    let wheel = s1002_wheel().and_then(|w| w.scaled(scale)).expect("wheel");
    let rail = rail_head(RailHead::R60E1, Inclination::OneIn(40.0))
        .and_then(|r| r.scaled(scale))
        .expect("rail");
    WheelsetTrack::new(&WheelsetTrackSpec {
        left_wheel: &wheel,
        right_wheel: &wheel,
        left_rail: &rail,
        right_rail: &rail,
        gauge: 1.435 * scale,
        flange_back: 1.360 * scale,
        left_radius: 0.46 * scale,
        right_radius: 0.46 * scale,
    })
    .expect("track")
    .with_roll_model(roll)
}

#[test]
fn a_one_fifth_rig_is_geometrically_similar() {
    for roll in [RollModel::Neglected, RollModel::Solved] {
        let (full, model) = (track(1.0, roll), track(PHI, roll));
        let a = full.sweep(-0.010, 0.010, 401).expect("full sweep");
        let b = model
            .sweep(-0.010 * PHI, 0.010 * PHI, 401)
            .expect("model sweep");
        for (p, q) in a.iter().zip(&b) {
            assert!(
                (q.delta_r - PHI * p.delta_r).abs() <= SIMILARITY * p.delta_r.abs().max(1e-4),
                "{roll:?} y = {}: {} vs {}",
                p.displacement,
                q.delta_r / PHI,
                p.delta_r
            );
            assert!(
                (q.roll - p.roll).abs() <= ROLL_AGREEMENT,
                "{roll:?}: {} vs {}",
                q.roll,
                p.roll
            );
            assert_eq!(q.flange_contact, p.flange_contact);
        }
        let (ta, tb) = (
            DeltaRTable::from_geometry(&a).expect("table"),
            DeltaRTable::from_geometry(&b).expect("table"),
        );
        for method in [
            ConicityMethod::En15302,
            ConicityMethod::Regression,
            ConicityMethod::Harmonic,
        ] {
            let amplitudes = [1e-3, 3e-3, 5e-3];
            let scaled: Vec<f64> = amplitudes.iter().map(|a| a * PHI).collect();
            let ca = conicity_curve(&ta, &amplitudes, method).expect("full");
            let cb = conicity_curve(&tb, &scaled, method).expect("model");
            for (p, q) in ca.points.iter().zip(&cb.points) {
                assert!(
                    (p.tan_gamma_e - q.tan_gamma_e).abs() <= 1e-6 * p.tan_gamma_e,
                    "{roll:?} {method:?} at {}: {} vs {}",
                    p.amplitude,
                    p.tan_gamma_e,
                    q.tan_gamma_e
                );
            }
        }
    }
}

#[test]
fn length_scale_must_be_positive() {
    let w = s1002_wheel().expect("s1002");
    for bad in [0.0, -0.2, f64::NAN, f64::INFINITY] {
        assert!(w.scaled(bad).is_err(), "{bad}");
    }
}
