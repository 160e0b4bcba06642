//! No silent NaN (issue 26): a command whose result would not be finite exits 1 and names the
//! quantity, in text and in JSON; a bad `RAILDYN_SIMD` is refused before any work.

use crate::common::raildyn;
use std::process::Command;

/// Hertz at a load of 1e300 N: the semi-axes stay finite, the spin creep coefficient f₃₃ ∝
/// (a·b)² overflows to +∞.
const OVERFLOWING_HERTZ: &[&str] = &[
    "hertz",
    "--load",
    "1e300",
    "--curvature-rolling",
    "0.8464",
    "--curvature-lateral",
    "2.406",
    "--youngs",
    "209.92e9",
    "--poisson",
    "0.28",
];

#[test]
fn a_result_that_overflows_fails_naming_the_quantity() {
    let out = raildyn(OVERFLOWING_HERTZ);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing is printed");
    assert!(
        stderr.contains("not finite") && stderr.contains("f33") && stderr.contains("'inf'"),
        "{stderr}"
    );

    let mut json = OVERFLOWING_HERTZ.to_vec();
    json.push("--json");
    let out = raildyn(&json);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing is printed");
    assert!(stderr.contains("JSON key f33 is null"), "{stderr}");
}

#[test]
fn a_simd_level_that_names_nothing_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_raildyn"))
        .args(["kalker", "--axis-ratio", "0.5", "--poisson", "0.28"])
        .env("RAILDYN_SIMD", "avx512")
        .output()
        .expect("the raildyn binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("RAILDYN_SIMD must be scalar, avx2 or native, got 'avx512'"),
        "{stderr}"
    );
    for level in ["scalar", "native"] {
        let out = Command::new(env!("CARGO_BIN_EXE_raildyn"))
            .args(["kalker", "--axis-ratio", "0.5", "--poisson", "0.28"])
            .env("RAILDYN_SIMD", level)
            .output()
            .expect("the raildyn binary runs");
        assert!(out.status.success(), "RAILDYN_SIMD={level}");
    }
}

#[test]
fn a_mass_factor_that_overflows_names_both_options() {
    // φ_m = φ_ρ·φ_l³ = 1e200·1e600 overflows; before its check every derived factor was NaN.
    let out = raildyn(&[
        "scale",
        "--length-factor",
        "1e200",
        "--density-factor",
        "1e200",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--length-factor and --density-factor: mass factor")
            && stderr.contains("got inf"),
        "{stderr}"
    );
}
