//! EN 15302 Annex E at the level of the Δr function: the standard tabulates, for its reference
//! cases E1–E9, the rolling-radius difference Δr(y) of the reference wheels A, B, H, I on rail A
//! (1435 mm gauge, 1360 mm flange back; E5–E8 with a 918 mm left wheel; E9 wheel B left, A right)
//! at y = −6.8 … 6.8 mm (`fixtures/en15302/annex-e/`). These tests pin which convention of the
//! contact search reproduces those tables — the roll neglected (translation only) — and how far the
//! rigid wheelset with its roll solved lies from them: with the roll solved about the axle centre
//! both contact zones move sideways by about r₀·φ, so its Δr(y) runs ahead of the standard's by
//! that much (≈ 0.3 mm of y at the flange of wheel A).
//!
//! The tan γe rows themselves (E1–E9 at 1–7.5 mm inside the Annex F band, from the profiles and
//! from the tabulated Δr) are validation cases (`fixtures/cases/en15302-conicity.toml`).

use raildyn_contact::geometry::{RollModel, WheelsetTrack, WheelsetTrackSpec};
use raildyn_contact::profile::{Profile, RailProfile, WheelProfile};

fn fixture(name: &str) -> String {
    let path = format!(
        "{}/../../fixtures/en15302/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).expect("fixture present")
}

fn wheel(name: &str) -> WheelProfile {
    WheelProfile::new(Profile::from_mm_text(&fixture(name)).expect("profile")).expect("wheel")
}

/// (case, left wheel, right wheel, left diameter, right diameter [mm]).
const CASES: [(&str, &str, &str, f64, f64); 9] = [
    ("E1", "RUIC519A.dat", "RUIC519A.dat", 920.0, 920.0),
    ("E2", "RUIC519B.dat", "RUIC519B.dat", 920.0, 920.0),
    ("E3", "RUIC519H.dat", "RUIC519H.dat", 920.0, 920.0),
    ("E4", "RUIC519I.dat", "RUIC519I.dat", 920.0, 920.0),
    ("E5", "RUIC519A.dat", "RUIC519A.dat", 918.0, 920.0),
    ("E6", "RUIC519B.dat", "RUIC519B.dat", 918.0, 920.0),
    ("E7", "RUIC519H.dat", "RUIC519H.dat", 918.0, 920.0),
    ("E8", "RUIC519I.dat", "RUIC519I.dat", 918.0, 920.0),
    ("E9", "RUIC519B.dat", "RUIC519A.dat", 920.0, 920.0),
];

/// The standard's table of `case`: (y [m], Δr [m]).
fn standard_table(case: &str) -> Vec<(f64, f64)> {
    fixture(&format!("annex-e/{case}-delta-r.csv"))
        .lines()
        .skip(1)
        .map(|l| {
            let (y, d) = l.split_once(',').expect("two columns");
            (
                y.parse::<f64>().expect("y") * 1e-3,
                d.parse::<f64>().expect("dr") * 1e-3,
            )
        })
        .collect()
}

/// |Δr − Δr_standard| [m] at the table's abscissae, sorted.
fn deviations(case: &(&str, &str, &str, f64, f64), roll: RollModel) -> Vec<f64> {
    let (name, left, right, dl, dr) = *case;
    let (left, right) = (wheel(left), wheel(right));
    let rail =
        RailProfile::in_track_frame(Profile::from_mm_text(&fixture("SUIC519A.dat")).expect("rail"))
            .expect("rail");
    let track = WheelsetTrack::new(&WheelsetTrackSpec {
        left_wheel: &left,
        right_wheel: &right,
        left_rail: &rail,
        right_rail: &rail,
        gauge: 1.435,
        flange_back: 1.360,
        left_radius: 0.5e-3 * dl,
        right_radius: 0.5e-3 * dr,
    })
    .expect("track")
    .with_roll_model(roll);
    let mut out: Vec<f64> = standard_table(name)
        .iter()
        .map(|&(y, d)| {
            // The tables are mirrored against this crate's frame (y and Δr = r_L − r_R positive
            // towards the left rail): Δr_table(y) = −Δr(−y), so that E5's 918 mm left wheel gives
            // Δr_table(0) = +1 mm. Tan γe does not change under the mirror.
            let q = track.contact_at(-y, 0.0).expect("contact");
            (-q.delta_r - d).abs()
        })
        .collect();
    out.sort_by(f64::total_cmp);
    out
}

fn median(sorted: &[f64]) -> f64 {
    sorted[sorted.len() / 2]
}

/// Median deviation from the standard's Δr that the neglected roll stays within [m]: 30 µm. The
/// rest is the staircase of a polyline search on near-conformal measured profiles (±0.03 mm) and
/// the tables' three decimals.
const NEGLECTED_MEDIAN: f64 = 30e-6;
/// Points of a table (of 136–143) allowed more than 0.1 mm off: those beside a jump of Δr, where
/// a 0.1 mm grid cannot place the jump.
const NEAR_JUMPS: usize = 12;

#[test]
fn neglected_roll_reproduces_the_standards_delta_r_functions() {
    for case in &CASES {
        let d = deviations(case, RollModel::Neglected);
        let far = d.iter().filter(|e| **e > 1e-4).count();
        assert!(
            median(&d) <= NEGLECTED_MEDIAN && far <= NEAR_JUMPS,
            "{}: median {:.4} mm, {far} points beyond 0.1 mm",
            case.0,
            median(&d) * 1e3
        );
    }
}

#[test]
fn solved_roll_runs_ahead_of_the_standard_by_r0_phi() {
    // Wheel A (E1): the rigid wheelset's Δr at y equals the translated wheelset's at y + r₀·φ(y)
    // on the outer tread (4–5.5 mm), within the staircase of the search; nearer the flange root
    // the tilt φ of the profiles matters as well.
    const STAIRCASE: f64 = 0.12e-3;
    let (a, rail) = (
        wheel("RUIC519A.dat"),
        RailProfile::in_track_frame(Profile::from_mm_text(&fixture("SUIC519A.dat")).expect("r"))
            .expect("rail"),
    );
    let spec = WheelsetTrackSpec {
        left_wheel: &a,
        right_wheel: &a,
        left_rail: &rail,
        right_rail: &rail,
        gauge: 1.435,
        flange_back: 1.360,
        left_radius: 0.46,
        right_radius: 0.46,
    };
    let solved = WheelsetTrack::new(&spec).expect("track");
    let neglected = WheelsetTrack::new(&spec)
        .expect("track")
        .with_roll_model(RollModel::Neglected);
    for k in 0..=15 {
        let y = 4e-3 + 1e-4 * f64::from(k);
        let p = solved.contact_at(y, 0.0).expect("solved");
        let shifted = y + 0.46 * p.roll;
        let q = neglected.contact_at(shifted, 0.0).expect("neglected");
        assert!(
            (p.delta_r - q.delta_r).abs() <= STAIRCASE,
            "y = {y}: solved {} vs neglected at y + r0·φ = {shifted}: {}",
            p.delta_r,
            q.delta_r
        );
        assert!(p.roll > 0.0 && q.roll == 0.0 && q.iterations == 0);
    }
    // And against the standard the solved roll is further off than the neglected one.
    let (s, n) = (
        deviations(&CASES[0], RollModel::Solved),
        deviations(&CASES[0], RollModel::Neglected),
    );
    assert!(
        median(&s) > 2.0 * median(&n),
        "{} vs {}",
        median(&s),
        median(&n)
    );
}
