//! `raildyn rsm fit` as scripts use it: the JSON keys (`terms`, `anova`, `r_squared`,
//! `adj_r_squared`, `press`, `pred_r_squared`, `optimum`) are a contract (issue 6).

use crate::common::{fixture, legend_entries, num, raildyn};

use serde_json::Value;

/// Table 6 prints its figures to 6 decimals.
const TABLE_6_DECIMALS: f64 = 5e-7;

/// The W3L data consistent with Table 6: stepwise keeps 1, x1, x3; the maximum on [−α, α]³ is
/// Table 9's 0.723 at x1 = x3 = α.
#[test]
fn fit_json_has_the_contracted_keys() {
    let data = fixture("doe-rsm/w3l-dq-none.csv");
    let out = raildyn(&[
        "rsm",
        "fit",
        "--data",
        data.to_str().expect("utf-8 path"),
        "--factors",
        "x1,x2,x3",
        "--response",
        "dq_q0",
        "--model",
        "quadratic",
        "--stepwise",
        "--p-enter",
        "0.05",
        "--p-remove",
        "0.10",
        "--optimize",
        "max",
        "--region",
        "box",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let terms: Vec<&str> = v["terms"]
        .as_array()
        .expect("terms")
        .iter()
        .map(|t| t["term"].as_str().expect("term name"))
        .collect();
    assert_eq!(terms, ["1", "x1", "x3"]);
    for key in ["estimate", "std_error", "t", "p"] {
        assert!(v["terms"][1][key].is_number(), "{key}");
    }
    assert!((num(&v["terms"][1]["estimate"]) - 0.041371).abs() < TABLE_6_DECIMALS);
    assert!((num(&v["anova"]["regression"]["ss"]) - 0.093118).abs() < 4.0 * TABLE_6_DECIMALS);
    assert_eq!(v["anova"]["residual"]["dof"], 12);
    assert_eq!(v["anova"]["total"]["dof"], 14);
    for key in ["dof", "ss", "ms", "f", "p"] {
        assert!(v["anova"]["regression"][key].is_number(), "{key}");
    }
    for key in ["r_squared", "adj_r_squared", "press", "pred_r_squared"] {
        assert!(v[key].is_number(), "{key}");
    }
    assert!((num(&v["optimum"]["value"]) - 0.723).abs() < 5e-4);
    let alpha = 8f64.powf(0.25);
    let x: Vec<f64> = v["optimum"]["coded"]
        .as_array()
        .expect("coded")
        .iter()
        .map(num)
        .collect();
    assert!((x[0] - alpha).abs() < 1e-9 && x[1].abs() < 1e-9 && (x[2] - alpha).abs() < 1e-9);
}

#[test]
fn bad_input_names_the_column() {
    let data = fixture("doe-rsm/w3l-dq-none.csv");
    let path = data.to_str().expect("utf-8 path");
    for (args, needle) in [
        (
            vec![
                "rsm",
                "fit",
                "--data",
                path,
                "--factors",
                "x1,x9",
                "--response",
                "dq_q0",
            ],
            "missing column 'x9'",
        ),
        (
            vec![
                "rsm",
                "fit",
                "--data",
                path,
                "--factors",
                "x1,x2",
                "--response",
                "y",
            ],
            "missing column 'y'",
        ),
        (
            vec![
                "rsm",
                "fit",
                "--data",
                path,
                "--factors",
                "x1,x1",
                "--response",
                "dq_q0",
            ],
            "duplicate factor name 'x1'",
        ),
    ] {
        let out = raildyn(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // A copied column is aliased; a constant response has nothing to fit.
    let tmp = std::env::temp_dir().join(format!("raildyn-cli-rsm-{}.csv", std::process::id()));
    std::fs::write(&tmp, "a,b,y,c\n-1,-1,1,5\n1,1,2,5\n0,0,4,5\n1,1,3,5\n").expect("writable");
    let t = tmp.to_str().expect("utf-8 path");
    for (args, needle) in [
        (
            vec![
                "rsm",
                "fit",
                "--data",
                t,
                "--factors",
                "a,b",
                "--response",
                "y",
                "--model",
                "linear",
            ],
            "terms b are aliased",
        ),
        (
            vec![
                "rsm",
                "fit",
                "--data",
                t,
                "--factors",
                "a",
                "--response",
                "c",
                "--model",
                "linear",
            ],
            "response is constant",
        ),
    ] {
        let out = raildyn(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    std::fs::remove_file(&tmp).ok();
}

/// `--plot` writes an SVG of contours with the optimum marked (the paper's Fig. 12).
#[test]
fn plot_writes_an_svg_with_the_optimum() {
    let data = fixture("doe-rsm/w3l-dq-w2r.csv");
    let svg = std::env::temp_dir().join(format!("raildyn-cli-rsm-{}.svg", std::process::id()));
    let out = raildyn(&[
        "rsm",
        "fit",
        "--data",
        data.to_str().expect("utf-8 path"),
        "--factors",
        "x1,x2,x3",
        "--response",
        "dq_q0",
        "--stepwise",
        "--optimize",
        "max",
        "--plot",
        svg.to_str().expect("utf-8 path"),
        "--plot-factors",
        "x1,x3",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).expect("the SVG was written");
    assert!(text.starts_with("<svg") && text.contains("<title>optimum</title>"));
    let entries = legend_entries(&text);
    assert_eq!(entries.len(), 2, "{entries:?}");
    assert!(entries[0].starts_with("fitted y ("), "{entries:?}");
    assert_eq!(entries[1], "optimum");
    assert_eq!(text.matches(r#"class="contour""#).count(), 9);
    assert!(text.matches("<path").count() >= 5, "contour lines");
    std::fs::remove_file(&svg).ok();
}
