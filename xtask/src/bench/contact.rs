//! Benchmark kernels of `raildyn-contact` (issue 3): the Δr(y) sweep of two tabulated profiles and
//! a conicity curve from a Δr table.

use super::Kernel;
use anyhow::{Context, Result};
use raildyn::contact::conicity::{ConicityMethod, DeltaRTable, conicity_curve};
use raildyn::contact::geometry::{RollModel, WheelsetTrack, WheelsetTrackSpec};
use raildyn::contact::profile::{Profile, RailProfile, WheelProfile};
use std::hint::black_box;

fn profile(name: &str) -> Result<Profile> {
    let path = super::super::workspace_root()
        .join("fixtures/en15302")
        .join(name);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    Ok(Profile::from_mm_text(&text)?)
}

/// `contact/delta-r-1000pt`: Δr(y) over ±10 mm at 0.01 mm steps (2001 positions) for EN 15302
/// wheel A on rail A, 1000 points each, roll neglected (the EN 15302 convention, the default of
/// `raildyn conicity`); the wheelset is symmetric, so the sweep solves y ≥ 0 and mirrors the rest
/// ([`WheelsetTrack::sweep`]). `contact/delta-r-1000pt-asymmetric`: the same with wheel B on the
/// right, where no mirror image exists and every point is solved.
/// `contact/delta-r-1000pt-roll-solved`: the symmetric case with the roll solved (the rigid
/// wheelset); `contact/conicity-curve`: tan γe at 1–10 mm in 0.1 mm steps (91 amplitudes,
/// reference method) from the roll-solved Δr table.
pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let wheel = WheelProfile::new(profile("RUIC519A.dat")?)?;
    let rail = RailProfile::in_track_frame(profile("SUIC519A.dat")?)?;
    let spec = WheelsetTrackSpec {
        left_wheel: &wheel,
        right_wheel: &wheel,
        left_rail: &rail,
        right_rail: &rail,
        gauge: 1.435,
        flange_back: 1.360,
        left_radius: 0.46,
        right_radius: 0.46,
    };
    let track = WheelsetTrack::new(&spec)?;
    let translated = track.clone().with_roll_model(RollModel::Neglected);
    let wheel_b = WheelProfile::new(profile("RUIC519B.dat")?)?;
    let asymmetric = WheelsetTrack::new(&WheelsetTrackSpec {
        right_wheel: &wheel_b,
        ..spec
    })?
    .with_roll_model(RollModel::Neglected);
    // A wider table so that 10 mm amplitudes stay inside it (reference method: turning points
    // within ±2ŷ of the centre).
    let wide = DeltaRTable::from_geometry(&track.sweep(-0.012, 0.012, 2401)?)?;
    let amplitudes: Vec<f64> = (10..=100).map(|i| f64::from(i) * 1e-4).collect();
    conicity_curve(&wide, &amplitudes, ConicityMethod::En15302)?;
    Ok(vec![
        Kernel {
            name: "contact/delta-r-1000pt",
            bytes: None,
            run: Box::new(move || {
                black_box(translated.sweep(black_box(-0.010), 0.010, 2001).ok());
            }),
        },
        Kernel {
            name: "contact/delta-r-1000pt-asymmetric",
            bytes: None,
            run: Box::new(move || {
                black_box(asymmetric.sweep(black_box(-0.010), 0.010, 2001).ok());
            }),
        },
        Kernel {
            name: "contact/delta-r-1000pt-roll-solved",
            bytes: None,
            run: Box::new(move || {
                black_box(track.sweep(black_box(-0.010), 0.010, 2001).ok());
            }),
        },
        Kernel {
            name: "contact/conicity-curve",
            bytes: None,
            run: Box::new(move || {
                black_box(
                    conicity_curve(black_box(&wide), &amplitudes, ConicityMethod::En15302).ok(),
                );
            }),
        },
    ])
}
