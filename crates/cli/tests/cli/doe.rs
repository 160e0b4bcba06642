//! `raildyn doe` as scripts use it: the JSON keys (`alpha`, `runs[].id|coded|natural|level`) and
//! the option names are a contract (issue 6); bad input names the option and value.

use crate::common::{json, num, raildyn};

/// Coded levels are printed with full precision: α = 8^¼ to a few ulps.
const ULPS: f64 = 1e-14;

/// Freight paper eq. 7 and Table 4: the rotatable CCD, k = 3, one centre run, replicated over the
/// Lenoir-link levels; run 14 is the axial run (0, 0, +α) at 110 km/h.
#[test]
fn ccd_json_has_the_contracted_keys() {
    let v = json(&[
        "doe",
        "ccd",
        "--factors",
        "3",
        "--alpha",
        "rotatable",
        "--center-points",
        "1",
        "--factor",
        "t1=-0.08:0.08",
        "--factor",
        "t2=0:8000",
        "--factor",
        "t3=25:30.555555555555557",
        "--levels",
        "lenoir=W2R,none,W4R",
        "--json",
    ]);
    let alpha = 8f64.powf(0.25);
    assert!((num(&v["alpha"]) - alpha).abs() < ULPS);
    let runs = v["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 45);
    let r14 = &runs[13];
    assert_eq!(r14["id"], 14);
    assert_eq!(r14["level"], "W2R");
    let coded: Vec<f64> = r14["coded"]
        .as_array()
        .expect("coded")
        .iter()
        .map(num)
        .collect();
    assert!(coded[0].abs() < ULPS && coded[1].abs() < ULPS && (coded[2] - alpha).abs() < ULPS);
    assert!((num(&r14["natural"]["t2"]) - 4000.0).abs() < 1e-9);
    assert!((num(&r14["natural"]["t3"]) - 110.0 / 3.6).abs() < 1e-9);
    assert_eq!(runs[29]["level"], "none");
    assert_eq!(runs[44]["id"], 45);
}

#[test]
fn factorial_csv_is_in_yates_order_and_randomize_is_seeded() {
    let out = raildyn(&["doe", "factorial", "--factors", "3", "--csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "id,standard_order,kind,x1,x2,x3");
    assert_eq!(lines[2], "2,2,factorial,1.0,-1.0,-1.0");
    let a = json(&[
        "doe",
        "box-behnken",
        "--factors",
        "3",
        "--randomize",
        "--seed",
        "7",
        "--json",
    ]);
    let b = json(&[
        "doe",
        "box-behnken",
        "--factors",
        "3",
        "--randomize",
        "--seed",
        "7",
        "--json",
    ]);
    assert_eq!(a, b);
    assert_eq!(a["runs"].as_array().expect("runs").len(), 13);
    let l = json(&[
        "doe",
        "lhs",
        "--factors",
        "4",
        "--runs",
        "10",
        "--seed",
        "3",
        "--json",
    ]);
    assert_eq!(l["runs"].as_array().expect("runs").len(), 10);
    assert!(l["alpha"].is_null());
}

#[test]
fn bad_input_names_the_option_and_value() {
    for (args, needle) in [
        (vec!["doe", "ccd", "--factors", "1"], "got 1"),
        (
            vec!["doe", "ccd", "--factors", "3", "--alpha", "wide"],
            "--alpha",
        ),
        (
            vec![
                "doe",
                "ccd",
                "--factors",
                "2",
                "--factor",
                "a=1:0",
                "--factor",
                "b=0:1",
            ],
            "--factor a",
        ),
        (
            vec![
                "doe",
                "ccd",
                "--factors",
                "2",
                "--factor",
                "a=0:1",
                "--factor",
                "a=0:1",
            ],
            "duplicate factor name 'a'",
        ),
        (
            vec!["doe", "factorial", "--factors", "2", "--levels", "c=x,x"],
            "duplicate level name 'x'",
        ),
    ] {
        let out = raildyn(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
