//! `raildyn stability` as scripts use it: the JSON keys of issue 4 are a contract, and bad input
//! names the key and value.

use crate::common::{json, raildyn};

use std::path::{Path, PathBuf};

/// The critical speed is refined to 1e-6 m/s; its recorded second-method value (Newton).
const RIG_PINNED_CRITICAL_SPEED: f64 = 38.096_348_583_358_264;
const SEARCH: f64 = 2e-6;

fn rig() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/iwnicki-roller-rig.toml")
}

#[test]
fn stability_json_has_the_contracted_keys() {
    let rig = rig();
    let v = json(&[
        "stability",
        "--vehicle",
        rig.to_str().expect("utf-8"),
        "--speeds",
        "1:60:0.5",
        "--json",
    ]);
    let vc = v["critical_speed"].as_f64().expect("a number");
    assert!((vc - RIG_PINNED_CRITICAL_SPEED).abs() < SEARCH, "{vc}");
    let omega = v["omega"].as_f64().expect("omega");
    let f = v["frequency_hz"].as_f64().expect("frequency_hz");
    assert!((f * 2.0 * std::f64::consts::PI - omega).abs() < 1e-9);
    let mode = &v["mode"];
    assert!(mode["damping_ratio"].as_f64().expect("damping ratio").abs() < 1e-6);
    let shape = mode["shape"].as_object().expect("shape object");
    for c in [
        "y1", "psi1", "yb", "phib", "psib", "y2", "psi2", "phic", "psic",
    ] {
        let entry = shape[c].as_array().expect("[re, im]");
        assert_eq!(entry.len(), 2);
    }
    let locus = v["root_locus"].as_array().expect("root_locus");
    assert_eq!(locus.len(), 119);
    assert!((locus[0]["speed"].as_f64().expect("speed") - 1.0).abs() < 1e-12);
    assert_eq!(
        locus[0]["eigenvalues"]
            .as_array()
            .expect("eigenvalues")
            .len(),
        18
    );
}

#[test]
fn set_overrides_a_parameter_and_stable_vehicles_say_so() {
    let rig = rig();
    let rig = rig.to_str().expect("utf-8");
    // The printed rig is stable below its 38.1 m/s critical speed.
    let v = json(&[
        "stability",
        "--vehicle",
        rig,
        "--speeds",
        "1:20:1",
        "--json",
    ]);
    assert!(v["critical_speed"].is_null());
    assert!((v["stable_up_to"].as_f64().expect("stable_up_to") - 20.0).abs() < 1e-12);
    let text = raildyn(&["stability", "--vehicle", rig, "--speeds", "1:20:1"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("stable up to 20 m/s"));
    // Weak primary yaw restraint: hunting at the free wheelset's wavenumber, lower speed.
    let weak = json(&[
        "stability",
        "--vehicle",
        rig,
        "--set",
        "primary.yaw_stiffness=100",
        "--set",
        "primary.yaw_damping=0",
        "--speeds",
        "1:60:1",
        "--json",
    ]);
    let vc = weak["critical_speed"].as_f64().expect("unstable");
    let ratio = weak["omega"].as_f64().expect("omega") / vc;
    assert!(
        vc < 20.0 && (ratio - 0.836).abs() < 0.01,
        "V = {vc}, ω/V = {ratio}"
    );
}

#[test]
fn bad_input_names_the_key_and_value() {
    let rig = rig();
    let rig = rig.to_str().expect("utf-8");
    let out = raildyn(&["stability", "--vehicle", rig, "--set", "wheelset.mass=-3"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("wheelset.mass") && err.contains("-3"), "{err}");
    let out = raildyn(&[
        "stability",
        "--vehicle",
        rig,
        "--set",
        "primary.yaw_stifness=3",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("primary.yaw_stifness"));
    let out = raildyn(&["stability", "--vehicle", rig, "--speeds", "0:10:1"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speeds"));
}

/// `raildyn bifurcation` on the synthetic cubic Δr table: its describing function is known in
/// closed form, λe(ŷ) = λ·(1 + ¾·ŷ²/y₀²) with λ = 0.01, y₀ = 5 mm.
#[test]
fn bifurcation_follows_the_closed_form_describing_function() {
    let rig = rig();
    let rdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/cubic-rdf.csv");
    let v = json(&[
        "bifurcation",
        "--vehicle",
        rig.to_str().expect("utf-8"),
        "--rdf",
        rdf.to_str().expect("utf-8"),
        "--amplitudes-mm",
        "1,3,5",
        "--json",
    ]);
    let branches = v["branches"].as_array().expect("branches");
    assert_eq!(branches.len(), 3);
    let mut last = f64::INFINITY;
    for b in branches {
        let a = b["amplitude_mm"].as_f64().expect("amplitude_mm");
        let lambda = b["conicity"].as_f64().expect("conicity");
        let closed = 0.01 * (1.0 + 0.75 * (a / 5.0).powi(2));
        // The table is linear between 0.05 mm points: its harmonic integral differs from the
        // cubic's by < 1e-4 relative.
        assert!(
            (lambda / closed - 1.0).abs() < 1e-4,
            "ŷ = {a}: {lambda} vs {closed}"
        );
        let speed = b["critical_speed"].as_f64().expect("critical_speed");
        assert!(b["omega"].as_f64().is_some());
        // Conicity grows with amplitude, so the critical speed falls: an unstable branch.
        assert!(speed < last);
        last = speed;
    }
    let lowest = &v["lowest_limit_cycle"];
    assert!((lowest["amplitude_mm"].as_f64().expect("amplitude") - 5.0).abs() < 1e-12);
}

/// `raildyn bifurcation` from wheel and rail profiles (S1002 on 60E1 at 1:40, the defaults of
/// `raildyn conicity` for gauge, flange back and wheel diameter): λe(ŷ) is the harmonic conicity
/// `raildyn conicity` gives for the same options, and each branch's critical speed is the linear
/// critical speed of the vehicle at that conicity.
#[test]
fn bifurcation_from_profiles_composes_conicity_and_stability() {
    let rig = rig();
    let rig = rig.to_str().expect("utf-8");
    let profiles = [
        "--wheel",
        "s1002",
        "--rail",
        "60E1",
        "--inclination",
        "1:40",
        "--amplitudes-mm",
        "1,2,3",
    ];
    let mut args = vec!["bifurcation", "--vehicle", rig, "--json"];
    args.extend(profiles);
    let v = json(&args);
    assert_eq!(v["roll"].as_str(), Some("neglected"));
    let mut args = vec!["conicity", "--method", "harmonic", "--json"];
    args.extend(profiles);
    let conicity = json(&args);
    let points = conicity["points"].as_array().expect("points");
    let branches = v["branches"].as_array().expect("branches");
    assert_eq!(branches.len(), 3);
    for (b, p) in branches.iter().zip(points) {
        // One Δr sweep, one harmonic linearisation: the same numbers, not just close ones.
        assert_eq!(b["amplitude_mm"].as_f64(), p["amplitude_mm"].as_f64());
        assert_eq!(b["conicity"].as_f64(), p["tan_gamma_e"].as_f64());
    }
    let first = &branches[0];
    let lambda = first["conicity"].as_f64().expect("conicity");
    let set = format!("wheelset.conicity={lambda:e}");
    let linear = json(&[
        "stability",
        "--vehicle",
        rig,
        "--set",
        &set,
        "--speeds",
        "1:100:1",
        "--json",
    ]);
    let speed = first["critical_speed"].as_f64().expect("critical_speed");
    let expected = linear["critical_speed"].as_f64().expect("unstable");
    assert!((speed - expected).abs() < SEARCH, "{speed} vs {expected}");
}

#[test]
fn bifurcation_bad_profile_input_names_the_option() {
    let rig = rig();
    let rig = rig.to_str().expect("utf-8");
    let base = ["bifurcation", "--vehicle", rig, "--wheel", "s1002"];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(extra);
        let out = raildyn(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    // A rail is required with a wheel.
    let err = run(&["--inclination", "1:40"]);
    assert!(err.contains("--rail"), "{err}");
    let err = run(&["--rail", "60E1", "--inclination", "1:0"]);
    assert!(err.contains("--inclination") && err.contains('0'), "{err}");
    let err = run(&[
        "--rail",
        "60E1",
        "--inclination",
        "1:40",
        "--gauge-mm",
        "-1435",
    ]);
    assert!(
        err.contains("--gauge-mm") && err.contains("-1.435"),
        "{err}"
    );
    let err = run(&[
        "--rail",
        "60E1",
        "--inclination",
        "1:40",
        "--roll",
        "sideways",
    ]);
    assert!(err.contains("--roll") && err.contains("sideways"), "{err}");
    let err = run(&["--rail", "no-such-rail.txt", "--inclination", "1:40"]);
    assert!(
        err.contains("--rail") && err.contains("no-such-rail.txt"),
        "{err}"
    );
    // Profiles and a table exclude each other.
    let rdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vehicles/cubic-rdf.csv");
    let err = run(&["--rdf", rdf.to_str().expect("utf-8")]);
    assert!(err.contains("--rdf") && err.contains("--wheel"), "{err}");
}
