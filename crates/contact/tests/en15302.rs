//! EN 15302 Annex E cases E1–E4: reference wheels A, B, H, I on reference rail A (1435 mm gauge,
//! 1360 mm flange back, 920 mm wheels), the reference method's tan γe inside the Annex F band at
//! every amplitude 1–7 mm (`fixtures/en15302/reference_conicity_E1-E4.csv`).

use raildyn_contact::conicity::{ConicityMethod, DeltaRTable, conicity_curve};
use raildyn_contact::geometry::{WheelsetTrack, WheelsetTrackSpec};
use raildyn_contact::profile::{Profile, RailProfile, WheelProfile};

fn fixture(name: &str) -> String {
    let path = format!(
        "{}/../../fixtures/en15302/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).expect("fixture present")
}

fn table(wheel: &str) -> DeltaRTable {
    let w =
        WheelProfile::new(Profile::from_mm_text(&fixture(wheel)).expect("profile")).expect("wheel");
    let r = RailProfile::in_track_frame(
        Profile::from_mm_text(&fixture("SUIC519A.dat")).expect("profile"),
    )
    .expect("rail");
    let t = WheelsetTrack::new(&WheelsetTrackSpec {
        left_wheel: &w,
        right_wheel: &w,
        left_rail: &r,
        right_rail: &r,
        gauge: 1.435,
        flange_back: 1.360,
        left_radius: 0.46,
        right_radius: 0.46,
    })
    .expect("track");
    DeltaRTable::from_geometry(&t.sweep(-0.010, 0.010, 2001).expect("sweep")).expect("table")
}

/// Rows outside the Annex F band (reference method): the flange-contact amplitudes 6.5 and 7 mm
/// of every case and E3 at 2.5 mm, where this rigid search puts the jump of Δr earlier than the
/// reference. Recorded, not tuned (see `fixtures/README.md`); the test fails if the set changes.
const KNOWN_OUT_OF_BAND: [&str; 9] = [
    "E1 6.5", "E1 7.0", "E2 6.5", "E2 7.0", "E3 2.5", "E3 6.5", "E3 7.0", "E4 6.5", "E4 7.0",
];

/// Half a unit of the band's third decimal.
const BAND_PRINT: f64 = 5e-4;

#[test]
fn e1_to_e4_against_the_annex_f_band() {
    let reference = fixture("reference_conicity_E1-E4.csv");
    let mut outside = Vec::new();
    let mut inside = 0;
    for (case, wheel) in [
        ("E1", "RUIC519A.dat"),
        ("E2", "RUIC519B.dat"),
        ("E3", "RUIC519H.dat"),
        ("E4", "RUIC519I.dat"),
    ] {
        let t = table(wheel);
        for line in reference.lines().skip(1).filter(|l| l.starts_with(case)) {
            let f: Vec<&str> = line.split(',').collect();
            let amplitude: f64 = f[5].parse::<f64>().expect("amplitude") * 1e-3;
            if amplitude > 7.0e-3 + 1e-9 {
                continue;
            }
            let (upper, lower): (f64, f64) =
                (f[7].parse().expect("upper"), f[8].parse().expect("lower"));
            let c = conicity_curve(&t, &[amplitude], ConicityMethod::En15302).expect("conicity");
            let v = c.points[0].tan_gamma_e;
            if v >= lower - BAND_PRINT && v <= upper + BAND_PRINT {
                inside += 1;
            } else {
                outside.push(format!("{case} {:.1}", amplitude * 1e3));
            }
        }
    }
    assert_eq!(outside, KNOWN_OUT_OF_BAND, "rows outside the band changed");
    assert_eq!(inside, 4 * 13 - KNOWN_OUT_OF_BAND.len());
}
