//! The contact subcommands as scripts use them (issue 3): `hertz`, `kalker`, `conicity`, `nadal`,
//! their option names and JSON keys, and errors that name the offending option.

use crate::common::{fixture, json, legend_entries, raildyn};

use serde_json::Value;

/// CONTACT prints four significant digits.
const CONTACT_4_DIGITS: f64 = 5e-4;
/// Kalker's table values are reproduced at grid points up to roundings.
const AT_NODES: f64 = 1e-12;

fn fails_naming(args: &[&str], needle: &str) {
    let out = raildyn(args);
    assert!(!out.status.success(), "raildyn {args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "stderr of {args:?} lacks '{needle}': {err}"
    );
}

fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("key {key} missing in {v}"))
}

/// eve70a/CONTACT `fastsim.inp`: a = 8.000 mm, b = 4.000 mm.
#[test]
fn hertz_json_keys_and_contact_case() {
    let v = json(&[
        "hertz",
        "--load",
        "82000",
        "--curvature-rolling",
        "0.8464",
        "--curvature-lateral",
        "2.406",
        "--youngs",
        "209.92e9",
        "--poisson",
        "0.28",
        "--json",
    ]);
    for key in [
        "a",
        "b",
        "max_pressure",
        "approach",
        "f11",
        "f22",
        "f23",
        "f33",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    assert!((number(&v, "a") / 8.000e-3 - 1.0).abs() < CONTACT_4_DIGITS);
    assert!((number(&v, "b") / 4.000e-3 - 1.0).abs() < CONTACT_4_DIGITS);
    fails_naming(
        &[
            "hertz",
            "--load",
            "-1",
            "--curvature-rolling",
            "1",
            "--curvature-lateral",
            "1",
            "--youngs",
            "2e11",
            "--poisson",
            "0.3",
        ],
        "--load",
    );
    fails_naming(
        &[
            "hertz",
            "--load",
            "1",
            "--curvature-rolling",
            "1",
            "--curvature-lateral",
            "1",
            "--youngs",
            "2e11",
            "--poisson",
            "0.5",
        ],
        "--poisson",
    );
}

#[test]
fn hertz_from_radii() {
    let v = json(&[
        "hertz",
        "--load",
        "50000",
        "--wheel-radius",
        "0.46",
        "--rail-crown-radius",
        "0.3",
        "--youngs",
        "2.1e11",
        "--poisson",
        "0.3",
        "--json",
    ]);
    assert!(number(&v, "a") > number(&v, "b"));
}

/// Kalker (1990) Table E.3, a/b = 1, ν = 0.25: C11 = 4.12, C22 = 3.67, C23 = 1.47, C33 = 1.19.
#[test]
fn kalker_json_keys() {
    let v = json(&["kalker", "--axis-ratio", "1", "--poisson", "0.25", "--json"]);
    for (key, expected) in [("c11", 4.12), ("c22", 3.67), ("c23", 1.47), ("c33", 1.19)] {
        assert!((number(&v, key) - expected).abs() < AT_NODES, "{key}");
    }
    fails_naming(
        &["kalker", "--axis-ratio", "20", "--poisson", "0.25"],
        "--axis-ratio",
    );
    fails_naming(
        &["kalker", "--axis-ratio", "1", "--poisson", "0.5"],
        "--poisson",
    );
}

#[test]
fn nadal_json_key() {
    let v = json(&[
        "nadal",
        "--flange-angle-deg",
        "70",
        "--friction",
        "0.36",
        "--json",
    ]);
    assert!((number(&v, "limit") - 1.200).abs() < 5e-4);
    fails_naming(
        &["nadal", "--flange-angle-deg", "95", "--friction", "0.36"],
        "--flange-angle-deg",
    );
    fails_naming(
        &["nadal", "--flange-angle-deg", "70", "--friction", "-1"],
        "--friction",
    );
}

/// EN 15302 case E1 at 3 mm: reference 0.188, Annex F band [0.138, 0.238].
#[test]
fn conicity_on_en15302_profiles() {
    let wheel = fixture("en15302/RUIC519A.dat");
    let rail = fixture("en15302/SUIC519A.dat");
    let v = json(&[
        "conicity",
        "--wheel",
        wheel.to_str().expect("utf-8"),
        "--rail",
        rail.to_str().expect("utf-8"),
        "--inclination",
        "none",
        "--gauge-mm",
        "1435",
        "--flange-back-mm",
        "1360",
        "--wheel-diameters-mm",
        "920,920",
        "--amplitudes-mm",
        "1:7:0.5",
        "--json",
    ]);
    assert_eq!(v["method"], "en15302");
    let points = v["points"].as_array().expect("points");
    assert_eq!(points.len(), 13);
    let at3 = points
        .iter()
        .find(|p| (number(p, "amplitude_mm") - 3.0).abs() < 1e-9)
        .expect("3 mm");
    let t = number(at3, "tan_gamma_e");
    assert!((0.138..=0.238).contains(&t), "{t}");
    assert!(
        v["flange_contact_mm"]
            .as_f64()
            .is_some_and(|f| f > 5.0 && f < 7.5)
    );
    assert_eq!(v["roll"], "neglected");
}

/// EN 15302 case E2 (wheel B): the roll conventions, the printed millimetres, the plot and a bad
/// `--roll`. With the roll neglected (the default, the standard's convention) flange contact
/// begins at ŷ ≈ 6.7 mm — not at the tread-to-root jump near 2.9 mm, a two-point contact that is
/// not flange contact — and with the rigid wheelset's roll solved ≈ 0.3 mm earlier (r₀·φ).
#[test]
fn conicity_roll_models_plot_and_units() {
    let wheel = fixture("en15302/RUIC519B.dat");
    let rail = fixture("en15302/SUIC519A.dat");
    let dir = std::env::temp_dir().join(format!("raildyn-cli-roll-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let svg = dir.join("e2.svg");
    let base = [
        "conicity",
        "--wheel",
        wheel.to_str().expect("utf-8"),
        "--rail",
        rail.to_str().expect("utf-8"),
        "--inclination",
        "none",
        "--amplitudes-mm",
        "2.35,3,6.5",
        "--json",
    ];
    let mut with_plot = base.to_vec();
    with_plot.extend(["--plot", svg.to_str().expect("utf-8")]);
    let neglected = json(&with_plot);
    let mut solved_args = base.to_vec();
    solved_args.extend(["--roll", "solved"]);
    let solved = json(&solved_args);
    // The user's millimetres come back as given.
    assert_eq!(neglected["points"][0]["amplitude_mm"].as_f64(), Some(2.35));
    let (fn_, fs) = (
        number(&neglected, "flange_contact_mm"),
        number(&solved, "flange_contact_mm"),
    );
    assert!((6.5..7.0).contains(&fn_), "{fn_}");
    assert!(fs < fn_ - 0.2 && fs > fn_ - 0.6, "{fs} vs {fn_}");
    assert_eq!(solved["roll"], "solved");
    // E2 at 6.5 mm: the standard's 0.336 [0.286, 0.386] with the roll neglected.
    let t = number(&neglected["points"][2], "tan_gamma_e");
    assert!((0.286..=0.386).contains(&t), "{t}");
    let drawing = std::fs::read_to_string(&svg).expect("plot written");
    assert!(drawing.contains("Δr [mm]") && drawing.contains("tan γe"));
    let entries = legend_entries(&drawing);
    assert_eq!(entries[..2], ["Δr(y)", "tan γe(ŷ)"], "{entries:?}");
    assert!(entries[2].starts_with("flange contact "), "{entries:?}");
    let mut bad = base.to_vec();
    bad.extend(["--roll", "free"]);
    fails_naming(&bad, "--roll");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn conicity_from_a_delta_r_table_and_errors() {
    let dir = std::env::temp_dir().join(format!("raildyn-cli-contact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let csv = dir.join("cone.csv");
    let mut text = String::from("y_mm,delta_r_mm\n");
    for i in -100..=100 {
        let y = f64::from(i) * 0.1;
        text += &format!("{y},{}\n", 2.0 * 0.1 * y);
    }
    std::fs::write(&csv, text).expect("write csv");
    for method in ["en15302", "regression", "harmonic"] {
        let v = json(&[
            "conicity",
            "--rdf",
            csv.to_str().expect("utf-8"),
            "--amplitudes-mm",
            "3",
            "--method",
            method,
            "--json",
        ]);
        let t = number(&v["points"][0], "tan_gamma_e");
        assert!((t - 0.1).abs() < 1e-12, "{method}: {t}");
        assert!(v["flange_contact_mm"].is_null());
    }
    fails_naming(
        &[
            "conicity",
            "--rdf",
            csv.to_str().expect("utf-8"),
            "--amplitudes-mm",
            "12",
        ],
        "--amplitudes-mm",
    );
    let bad = dir.join("bad.dat");
    std::fs::write(&bad, "0 0\n1 x\n2 0\n").expect("write");
    fails_naming(
        &[
            "conicity",
            "--wheel",
            bad.to_str().expect("utf-8"),
            "--rail",
            "60E1",
            "--inclination",
            "1:40",
        ],
        "line 2",
    );
    fails_naming(
        &[
            "conicity",
            "--wheel",
            "s1002",
            "--rail",
            "60E1",
            "--inclination",
            "1:0",
        ],
        "--inclination",
    );
    fails_naming(
        &[
            "conicity",
            "--wheel",
            "s1002",
            "--rail",
            "60E1",
            "--inclination",
            "1:40",
            "--gauge-mm",
            "1800",
        ],
        "does not reach its rail",
    );
    std::fs::remove_dir_all(&dir).ok();
}
