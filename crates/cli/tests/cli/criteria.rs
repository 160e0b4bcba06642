//! `raildyn criteria` and `raildyn filter` as scripts use them: the JSON keys and option names
//! are a contract (issue 5), and bad input names the option, channel and row.

use crate::common::{legend_entries, num, raildyn};

use serde_json::Value;
use std::path::PathBuf;
use std::process::Output;

/// A constant ratio Y = r·Q through the linear chain: rounding of a few thousand operations.
const LINEAR_IDENTITY: f64 = 1e-9;

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!(
        "raildyn-cli-criteria-{}-{name}",
        std::process::id()
    ));
    std::fs::write(&path, text).expect("temp file is writable");
    path
}

/// 150 m at 20 m/s sampled at 500 Hz: Q = 50 kN ± 8 kN (10 m wavelength), Y = 0.4·Q on 1L,
/// 0.1·Q on the others; `edit` may change a cell.
fn run_csv(edit: impl Fn(usize, &mut Vec<String>)) -> String {
    let mut text = String::from("time,Y_1L,Q_1L,Y_1R,Q_1R\n");
    for i in 0..3750 {
        let t = f64::from(i) / 500.0;
        let q = 5.0e4 + 8.0e3 * (2.0 * std::f64::consts::PI * 20.0 * t / 10.0).sin();
        let mut cells = vec![
            format!("{t}"),
            format!("{}", 0.4 * q),
            format!("{q}"),
            format!("{}", 0.1 * q),
            format!("{q}"),
        ];
        edit(i as usize, &mut cells);
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

#[test]
fn criteria_json_has_the_contracted_keys() {
    let csv = temp_file("ok.csv", &run_csv(|_, _| {}));
    let path = csv.to_str().expect("utf-8 path");
    let out = raildyn(&[
        "criteria",
        "--input",
        path,
        "--speed-kmh",
        "72",
        "--static-load-n",
        "1L=50000,1R=50000",
        "--section-m",
        "20:130",
        "--vehicle-kind",
        "passenger",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let s = &v["settings"];
    assert_eq!(s["order"], 4);
    assert!((num(&s["cutoff_hz"]) - 20.0).abs() < 1e-12);
    assert_eq!(s["mode"], "zero-phase");
    assert_eq!(s["quantile_method"], "linear");
    assert_eq!(s["hyndman_fan_type"], 7);
    assert!((num(&s["window_m"]) - 2.0).abs() < 1e-12);
    assert!((num(&s["step_m"]) - 0.5).abs() < 1e-12);
    let w = &v["wheels"]["1L"];
    for key in ["p99_85", "p0_15", "max", "limit", "passed"] {
        assert!(!w["y_over_q"][key].is_null(), "wheels.1L.y_over_q.{key}");
    }
    assert!((num(&w["y_over_q"]["p99_85"]) - 0.4).abs() < LINEAR_IDENTITY);
    assert!((num(&w["y_over_q"]["limit"]) - 0.8).abs() < 1e-12);
    assert_eq!(w["y_over_q"]["passed"], true);
    for key in ["p99_85", "max"] {
        assert!(
            w["delta_q_over_q0"][key].is_number(),
            "delta_q_over_q0.{key}"
        );
    }
    assert!(w["q"]["p99_85"].is_number());
    assert!((num(&v["wheels"]["1R"]["y_over_q"]["median"]) + 0.1).abs() < LINEAR_IDENTITY);
    let sy = &v["wheelsets"]["1"]["sum_y"];
    for key in ["p99_85", "p0_15", "limit", "passed"] {
        assert!(!sy[key].is_null(), "wheelsets.1.sum_y.{key}");
    }
    // Passenger: α = 1, P0 = 100 kN → 10 + 100/3 kN.
    assert!((num(&sy["limit"]) - (1.0e4 + 1.0e5 / 3.0)).abs() < 1e-6);
    // ΣY = 0.5·Q up to 29 kN < 43.3 kN.
    assert_eq!(sy["passed"], true);
}

/// Nadal's limit composed from `raildyn-contact`: δ = 70°, μ = 0.36 gives 1.20 (the classical
/// S1002 value, to its printed 3 digits).
#[test]
fn nadal_limit_replaces_08() {
    let csv = temp_file("nadal.csv", &run_csv(|_, _| {}));
    let out = raildyn(&[
        "criteria",
        "--input",
        csv.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
        "--nadal-flange-angle-deg",
        "70",
        "--nadal-friction",
        "0.36",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!((num(&v["wheels"]["1L"]["y_over_q"]["limit"]) - 1.2).abs() < 5e-4);
    assert!(
        v["settings"]["y_over_q_limit_source"]
            .as_str()
            .expect("a string")
            .starts_with("Nadal")
    );
    let out = raildyn(&[
        "criteria",
        "--input",
        csv.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
        "--nadal-flange-angle-deg",
        "95",
        "--nadal-friction",
        "0.36",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("--nadal-flange-angle-deg"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn plot_writes_an_svg_with_every_wheel() {
    let csv = temp_file("plot.csv", &run_csv(|_, _| {}));
    let svg = std::env::temp_dir().join(format!(
        "raildyn-cli-criteria-{}-plot.svg",
        std::process::id()
    ));
    let out = raildyn(&[
        "criteria",
        "--input",
        csv.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
        "--plot",
        svg.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.starts_with("<svg"));
    assert_eq!(
        text.matches(r#"<polyline class="means""#).count(),
        4,
        "two wheels × (Y/Q, ΔQ/Q0) of 2 m means"
    );
    // The filtered per-sample signals under the means, one unbroken trace each (no lift),
    // decimated to at most two points per pixel column of the 760 px wide panel.
    let traces: Vec<usize> = text
        .split(r#"<polyline class="samples""#)
        .skip(1)
        .map(|rest| {
            let points = rest.split("points=\"").nth(1).unwrap_or("");
            points
                .split('"')
                .next()
                .unwrap_or("")
                .split_whitespace()
                .count()
        })
        .collect();
    assert_eq!(traces.len(), 4, "two wheels × (Y/Q, ΔQ/Q0) of samples");
    for points in traces {
        assert!((500..=2 * 760 + 2).contains(&points), "{points} points");
    }
    assert!(text.contains("1R p99.85"));
    // Each panel's legend: per wheel its samples, means and percentile, the section's bounds
    // and the limit (Y/Q; ΔQ/Q0 has no EN 14363 running limit).
    let entries = legend_entries(&text);
    assert_eq!(entries.len(), 2 * (2 * 3 + 2) + 1, "{entries:?}");
    for wheel in ["1L", "1R"] {
        for what in ["filtered samples", "2 m means", "p99.85 = "] {
            assert_eq!(
                entries
                    .iter()
                    .filter(|e| e.starts_with(&format!("{wheel} {what}")))
                    .count(),
                2,
                "{wheel} {what}: {entries:?}"
            );
        }
    }
    assert!(entries.iter().any(|e| e == "limit 0.8"), "{entries:?}");
}

#[test]
fn text_report_and_causal_option() {
    let csv = temp_file("text.csv", &run_csv(|_, _| {}));
    let path = csv.to_str().expect("utf-8 path");
    let out = raildyn(&[
        "criteria",
        "--input",
        path,
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
        "--causal",
        "--quantile-method",
        "hazen",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("causal"));
    assert!(text.contains("Hyndman–Fan type 5"));
    assert!(text.contains("1L"));
    assert!(text.contains("overall: pass"));
}

#[test]
fn bad_input_names_channel_row_and_option() {
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        (
            run_csv(|i, c| {
                if i == 7 {
                    c[2] = "NaN".into();
                }
            }),
            vec![],
            "Q_1L",
        ),
        (
            run_csv(|_, _| {}),
            vec!["--section-m", "10:400"],
            "--section-m",
        ),
        (
            run_csv(|_, _| {}),
            vec!["--cutoff-hz", "300"],
            "--cutoff-hz",
        ),
        (run_csv(|_, _| {}), vec!["--window-m", "2.01"], "--window-m"),
        (
            run_csv(|_, _| {}),
            vec!["--quantile-method", "nearest"],
            "--quantile-method",
        ),
        (
            run_csv(|i, c| {
                if i == 9 {
                    c[0] = "0.001".into();
                }
            }),
            vec![],
            "time",
        ),
    ];
    for (k, (csv, extra, expected)) in cases.iter().enumerate() {
        let file = temp_file(&format!("bad{k}.csv"), csv);
        let mut args = vec![
            "criteria",
            "--input",
            file.to_str().expect("utf-8"),
            "--speed-kmh",
            "72",
            "--static-load-n",
            "50000",
        ];
        args.extend(extra);
        let out = raildyn(&args);
        assert!(!out.status.success(), "case {k} should fail");
        let e = stderr(&out);
        assert!(e.contains(expected), "case {k}: {e}");
    }
    // NaN names the row.
    let file = temp_file("nan.csv", &cases[0].0);
    let out = raildyn(&[
        "criteria",
        "--input",
        file.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
    ]);
    assert!(stderr(&out).contains("row 7"), "{}", stderr(&out));
    // A Y without its Q; a missing static load; Q0 ≤ 0.
    let lonely = temp_file("lonely.csv", "time,Y_1L,Q_1L,Y_1R\n0,1,2,3\n0.002,1,2,3\n");
    let out = raildyn(&[
        "criteria",
        "--input",
        lonely.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "50000",
    ]);
    assert!(
        stderr(&out).contains("Y_1R has no Q_1R"),
        "{}",
        stderr(&out)
    );
    let ok = temp_file("ok2.csv", &run_csv(|_, _| {}));
    let out = raildyn(&[
        "criteria",
        "--input",
        ok.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "1L=50000",
    ]);
    assert!(
        stderr(&out).contains("no static load for wheel 1R"),
        "{}",
        stderr(&out)
    );
    let out = raildyn(&[
        "criteria",
        "--input",
        ok.to_str().expect("utf-8"),
        "--speed-kmh",
        "72",
        "--static-load-n",
        "-5",
    ]);
    assert!(stderr(&out).contains("--static-load-n"), "{}", stderr(&out));
    let out = raildyn(&[
        "criteria",
        "--input",
        ok.to_str().expect("utf-8"),
        "--static-load-n",
        "50000",
    ]);
    assert!(stderr(&out).contains("--speed-kmh"), "{}", stderr(&out));
}

#[test]
fn filter_writes_every_column_but_time() {
    let csv = temp_file("filter-in.csv", &run_csv(|_, _| {}));
    let output = std::env::temp_dir().join(format!(
        "raildyn-cli-criteria-{}-filtered.csv",
        std::process::id()
    ));
    let out = raildyn(&[
        "filter",
        "--input",
        csv.to_str().expect("utf-8"),
        "--sample-rate",
        "500",
        "--cutoff-hz",
        "20",
        "--order",
        "4",
        "--output",
        output.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&output).expect("output written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,Y_1L,Q_1L,Y_1R,Q_1R"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 3750);
    // time untouched; a 2 Hz signal passes a 20 Hz zero-phase filter with |H|² ≈ 1 − 1e-8, and
    // Y/Q stays 0.4 exactly (linearity).
    assert!((rows[10][0] - 0.02).abs() < 1e-15);
    for r in &rows {
        assert!((r[1] / r[2] - 0.4).abs() < LINEAR_IDENTITY);
    }
    let out = raildyn(&[
        "filter",
        "--input",
        csv.to_str().expect("utf-8"),
        "--sample-rate",
        "1000",
        "--output",
        output.to_str().expect("utf-8"),
    ]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--sample-rate"), "{}", stderr(&out));
    let out = raildyn(&[
        "filter",
        "--input",
        csv.to_str().expect("utf-8"),
        "--sample-rate",
        "500",
        "--cutoff-hz",
        "250",
        "--output",
        output.to_str().expect("utf-8"),
    ]);
    assert!(stderr(&out).contains("--cutoff-hz"), "{}", stderr(&out));
}
