//! raildyn's Butterworth design, causal and zero-phase filtering and Hyndman–Fan quantiles
//! against SciPy and NumPy (`fixtures/criteria/scipy-reference.json`, written by
//! `fixtures/criteria/make_scipy_reference.py` with real SciPy 1.17.1 and NumPy 2.4.6).

use raildyn_criteria::{Butterworth, FilterMode};
use serde_json::Value;

/// The contract: coefficients equal scipy's to 1e-12 (absolute; they are O(1) or smaller).
const COEFFICIENTS: f64 = 1e-12;
/// Filtered samples of a ~6e4 N signal: a few thousand rounding steps of ε·6e4 N ≈ 1e-11 N each,
/// in a different order of operations than scipy's C loop; 1e-12 relative to the signal is 6e-8 N.
const FILTERED_RELATIVE: f64 = 1e-12;

fn reference() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/criteria/scipy-reference.json"
    );
    let text = std::fs::read_to_string(path).expect("the scipy fixture is readable");
    serde_json::from_str(&text).expect("the scipy fixture is JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn usize_of(v: &Value) -> usize {
    usize::try_from(v.as_u64().expect("an integer")).expect("small")
}

#[test]
fn butter_sos_equals_scipy() {
    let r = reference();
    let designs = r["designs"].as_array().expect("designs");
    assert!(designs.len() >= 10);
    for d in designs {
        let (n, fc, fs) = (
            usize_of(&d["order"]),
            d["cutoff_hz"].as_f64().expect("fc"),
            d["sample_rate_hz"].as_f64().expect("fs"),
        );
        let filter = Butterworth::new(n, fc, fs).unwrap();
        let expected: Vec<Vec<f64>> = d["sos"]
            .as_array()
            .expect("sos")
            .iter()
            .map(numbers)
            .collect();
        assert_eq!(
            filter.sections().len(),
            expected.len(),
            "N={n} fc={fc} fs={fs}"
        );
        for (s, e) in filter.sections().iter().zip(&expected) {
            for (a, b) in s.iter().zip(e) {
                assert!(
                    (a - b).abs() <= COEFFICIENTS,
                    "N={n} fc={fc} fs={fs}: {s:?} vs scipy {e:?}"
                );
            }
        }
    }
}

#[test]
fn filtering_equals_scipy_sosfilt_and_sosfiltfilt() {
    let r = reference();
    let x = numbers(&r["signal"]);
    let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for f in r["filtering"].as_array().expect("filtering") {
        let filter = Butterworth::new(
            usize_of(&f["order"]),
            f["cutoff_hz"].as_f64().expect("fc"),
            f["sample_rate_hz"].as_f64().expect("fs"),
        )
        .unwrap();
        for (key, mode) in [
            ("zero_phase", FilterMode::ZeroPhase),
            ("causal", FilterMode::Causal),
        ] {
            let expected = numbers(&f[key]);
            let y = filter.apply(&x, mode).unwrap();
            let worst = y
                .iter()
                .zip(&expected)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= FILTERED_RELATIVE * scale,
                "{key} N={}: max deviation {worst:e} N",
                filter.order()
            );
        }
    }
}

/// NumPy's quantile arithmetic is reproduced expression by expression; only the selection order
/// differs, which does not change the order statistics: agreement to a couple of ulps.
const QUANTILE_ULPS: f64 = 4.0 * f64::EPSILON;

#[test]
fn quantiles_equal_numpy() {
    use raildyn_criteria::{QuantileMethod, quantile};
    let r = reference();
    let cases = r["quantiles"].as_array().expect("quantiles");
    assert_eq!(cases.len(), 15);
    for c in cases {
        let sample = numbers(&c["sample"]);
        let method = QuantileMethod::from_name(c["method"].as_str().expect("name")).unwrap();
        assert_eq!(
            u64::from(method.hyndman_fan_type()),
            c["type"].as_u64().expect("type")
        );
        let scale = sample.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for (p, expected) in numbers(&c["probabilities"])
            .into_iter()
            .zip(numbers(&c["values"]))
        {
            let mut x = sample.clone();
            let q = quantile(&mut x, p, method).unwrap();
            assert!(
                (q - expected).abs() <= QUANTILE_ULPS * scale,
                "{} p={p} n={}: {q} vs numpy {expected}",
                method.name(),
                sample.len()
            );
        }
    }
}

/// Lanes are independent: four signals filtered together equal each filtered alone, bit for bit.
#[test]
fn interleaved_lanes_equal_single_signals() {
    let r = reference();
    let x = numbers(&r["signal"]);
    let signals: Vec<Vec<f64>> = (0..4)
        .map(|k| {
            x.iter()
                .map(|v| v * (1.0 + 0.1 * f64::from(k)) - 1e3 * f64::from(k))
                .collect()
        })
        .collect();
    let filter = Butterworth::new(4, 20.0, 1000.0).unwrap();
    for mode in [FilterMode::ZeroPhase, FilterMode::Causal] {
        let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; x.len()]);
        filter
            .apply_lanes(
                [&signals[0], &signals[1], &signals[2], &signals[3]],
                &mut out,
                mode,
            )
            .unwrap();
        for (s, o) in signals.iter().zip(&out) {
            let alone = filter.apply(s, mode).unwrap();
            assert!(alone.iter().zip(o).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}
