//! `raildyn simulate` and `raildyn simulate static`: the forces CSV is the input of
//! `raildyn criteria`, the JSON keys are a contract.

use crate::common::{fixture, json, legend_entries, num, raildyn};
use std::path::PathBuf;

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "raildyn-cli-simulate-{}-{name}",
        std::process::id()
    ))
}

fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8")
}

/// `static --json`: the coach's total mass and eight equal wheel loads summing to M·g.
#[test]
fn static_loads_of_the_coach() {
    let vehicle = fixture("wagons/manchester-vehicle1.toml");
    let v = json(&["simulate", "static", "--vehicle", path(&vehicle), "--json"]);
    let mass = num(&v["total_mass"]);
    assert!((mass - 44_482.0).abs() < 1e-9);
    let wheels = v["wheels"].as_object().expect("wheels");
    assert_eq!(wheels.len(), 8);
    let total: f64 = wheels.values().map(|w| num(&w["q"])).sum();
    assert!((total - mass * 9.81).abs() < 0.05, "{total}");
    for name in ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"] {
        assert!((num(&v["wheels"][name]["q"]) - mass * 9.81 / 8.0).abs() < 0.05);
    }
}

/// A run through the paper's curve: the contracted header, the JSON summary keys, a plot with
/// every wheel, and the forces going through `raildyn criteria` unchanged.
#[test]
fn a_run_feeds_the_criteria() {
    let (forces, plot) = (temp("forces.csv"), temp("forces.svg"));
    let vehicle = fixture("wagons/manchester-vehicle1.toml");
    let layout = fixture("track/freight-curve-r601.toml");
    let v = json(&[
        "simulate",
        "--vehicle",
        path(&vehicle),
        "--layout",
        path(&layout),
        "--irregularity",
        "erri-high",
        "--seed",
        "3",
        "--speed-kmh",
        "100",
        "--section-m",
        "250:450",
        "--output",
        path(&forces),
        "--plot",
        path(&plot),
        "--json",
    ]);
    for key in [
        "steps",
        "step_s",
        "simulated_s",
        "cpu_s",
        "sum_y_mean",
        "sum_q_mean",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    assert!((num(&v["step_s"]) - 5e-4).abs() < 1e-15);
    assert!(
        (num(&v["section"]["from"]) - 250.0).abs() < 1e-12
            && (num(&v["section"]["to"]) - 450.0).abs() < 1e-12
    );
    // In the curve (the circle runs from 200 m to 500 m) ΣQ is the weight on the canted
    // track plus the normal share of the centripetal load, and the rails are pushed outwards.
    let mass = 44_482.0;
    let (phi, speed) = ((0.1185_f64 / 1.735).asin(), 100.0 / 3.6);
    let normal = mass * (9.81 * phi.cos() + speed * speed / 601.0 * phi.sin());
    assert!(
        (num(&v["sum_q_mean"]) / normal - 1.0).abs() < 0.01,
        "{}",
        v["sum_q_mean"]
    );
    assert!(num(&v["sum_y_mean"]) < 0.0);
    for name in ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"] {
        let w = &v["wheels"][name];
        for key in ["y_mean", "q_mean", "q_min"] {
            assert!(w[key].is_number(), "{name}.{key}");
        }
        assert_eq!(w["lift_events"].as_u64(), Some(0));
    }
    let csv = std::fs::read_to_string(&forces).expect("forces");
    assert_eq!(
        csv.lines().next(),
        Some(
            "time,distance,Y_1L,Q_1L,Y_1R,Q_1R,Y_2L,Q_2L,Y_2R,Q_2R,Y_3L,Q_3L,Y_3R,Q_3R,Y_4L,Q_4L,Y_4R,Q_4R"
        )
    );
    let svg = std::fs::read_to_string(&plot).expect("plot");
    let legend = legend_entries(&svg);
    assert!(
        legend.iter().any(|l| l == "Y_4R") && legend.iter().any(|l| l == "Q_1L"),
        "{legend:?}"
    );
    let q0 = num(
        &json(&["simulate", "static", "--vehicle", path(&vehicle), "--json"])["wheels"]["1L"]["q"],
    );
    let c = json(&[
        "criteria",
        "--input",
        path(&forces),
        "--static-load-n",
        &q0.to_string(),
        "--json",
    ]);
    assert!(c.is_object(), "{c}");
    for f in [forces, plot] {
        std::fs::remove_file(f).ok();
    }
}

#[test]
fn bad_input_is_named() {
    let vehicle = fixture("wagons/manchester-vehicle1.toml");
    let layout = fixture("track/freight-curve-r601.toml");
    let out = temp("bad.csv");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--vehicle",
            path(&vehicle),
            "--layout",
            path(&layout),
            "--output",
            path(&out),
        ];
        args.extend(extra);
        let o = raildyn(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(run(&["--speed-kmh", "-5"]).contains("--speed-kmh: must be finite and > 0, got -5"));
    assert!(run(&["--speed-kmh", "100", "--lenoir-failure", "W9X"]).contains("a wheel W1L … W4R"));
    assert!(run(&["--speed-kmh", "100", "--lenoir-failure", "W1L"]).contains("lenoir:1L"));
    assert!(
        run(&["--speed-kmh", "100", "--set", "body.body.mass_kg=-1"])
            .contains("body \"body\": mass_kg must be finite and > 0, got -1")
    );
    assert!(run(&["--speed-kmh", "100", "--set", "contact.friction"]).contains("PATH=VALUE"));
    assert!(
        run(&["--speed-kmh", "100", "--irregularity", "erri-medium"]).contains("--irregularity")
    );
    assert!(run(&["--speed-kmh", "100", "--section-m", "400:300"]).contains("--section-m"));
    assert!(
        run(&["--speed-kmh", "100", "--step-ms", "-1"])
            .contains("--step-ms: step h [s] must be finite and > 0, got -0.001")
    );
    assert!(
        run(&["--speed-kmh", "100", "--sample-hz", "5000"])
            .contains("--sample-hz: sample rate [Hz] must be")
    );
    std::fs::remove_file(&out).ok();
}

/// `simulate steady --json`: the contract's keys, the assessed wagon's eight wheels and four
/// wheelsets, ΣY and ΣQ the sums over its wheels; an `--at-m` off the constant curve is refused
/// naming the option.
#[test]
fn steady_curving_keys_and_a_bad_distance() {
    let vehicle = fixture("wagons/shimms-y21.toml");
    let layout = fixture("track/freight-curve-r601.toml");
    let args = |at: &'static str| {
        vec![
            "simulate".to_owned(),
            "steady".to_owned(),
            "--vehicle".to_owned(),
            path(&vehicle).to_owned(),
            "--layout".to_owned(),
            path(&layout).to_owned(),
            "--speed-kmh".to_owned(),
            "90".to_owned(),
            "--at-m".to_owned(),
            at.to_owned(),
            "--json".to_owned(),
        ]
    };
    let good = args("350");
    let v = json(&good.iter().map(String::as_str).collect::<Vec<_>>());
    let mut keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "friction",
            "iterations",
            "overloaded_friction",
            "residual",
            "sum_q",
            "sum_y",
            "wheels",
            "wheelsets"
        ]
    );
    assert_eq!(v["friction"], "stick");
    for o in v["overloaded_friction"]
        .as_array()
        .expect("overloaded_friction")
    {
        assert!(o["name"].is_string());
        assert!(num(&o["force_n"]) > num(&o["limit_n"]));
    }
    let wheels = v["wheels"].as_object().expect("wheels");
    assert_eq!(wheels.len(), 8);
    let (mut sum_y, mut sum_q) = (0.0, 0.0);
    for (name, w) in wheels {
        let mut k: Vec<&str> = w
            .as_object()
            .expect("wheel")
            .keys()
            .map(String::as_str)
            .collect();
        k.sort_unstable();
        assert_eq!(k, ["q", "y", "y_over_q"], "{name}");
        sum_y += num(&w["y"]);
        sum_q += num(&w["q"]);
    }
    assert!((sum_y - num(&v["sum_y"])).abs() < 1e-6 * num(&v["sum_q"]));
    assert!((sum_q - num(&v["sum_q"])).abs() < 1e-6 * num(&v["sum_q"]));
    let wheelsets = v["wheelsets"].as_object().expect("wheelsets");
    assert_eq!(wheelsets.len(), 4);
    for w in wheelsets.values() {
        let mut k: Vec<&str> = w
            .as_object()
            .expect("wheelset")
            .keys()
            .map(String::as_str)
            .collect();
        k.sort_unstable();
        assert_eq!(k, ["angle_of_attack_mrad", "lateral_mm", "yaw_mrad"]);
    }
    // 150 m is in the entry transition: refused, naming --at-m.
    let bad = args("150");
    let out = raildyn(&bad.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--at-m"), "{stderr}");
    assert!(stderr.contains("not constant"), "{stderr}");
}
