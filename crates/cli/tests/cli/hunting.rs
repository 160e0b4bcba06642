//! `raildyn hunting` and `raildyn simulate --speed-ramp-kmh` (issue 17): the JSON keys scripts
//! read, and the verdicts on the Manchester coach (S1002/60E1), whose front bogie settles into a
//! limit cycle from about 198 km/h (README).

use crate::common::{fixture, json, num, raildyn};

#[test]
fn hunting_reports_each_speed_and_bisects_to_the_onset() {
    let vehicle = fixture("wagons/manchester-vehicle1.toml");
    let layout = fixture("track/tangent-2km.toml");
    let v = json(&[
        "hunting",
        "--vehicle",
        vehicle.to_str().expect("utf-8"),
        "--layout",
        layout.to_str().expect("utf-8"),
        "--speeds-kmh",
        "150:270:60",
        "--length-m",
        "400",
        "--tolerance-kmh",
        "15",
        "--json",
    ]);
    let speeds = v["speeds"].as_array().expect("speeds");
    assert_eq!(speeds.len(), 3);
    for run in speeds {
        for key in ["speed", "speed_kmh", "sustained", "stopped", "wheelsets"] {
            assert!(run.get(key).is_some(), "{key}");
        }
        let wheelsets = run["wheelsets"].as_array().expect("wheelsets");
        assert_eq!(wheelsets.len(), 4);
        for w in wheelsets {
            for key in [
                "name",
                "amplitude",
                "previous_amplitude",
                "frequency_hz",
                "sustained",
            ] {
                assert!(w.get(key).is_some(), "{key}");
            }
        }
    }
    // 150 km/h decays, 270 km/h hunts (a limit cycle of millimetres).
    assert_eq!(speeds[0]["sustained"], false);
    assert_eq!(speeds[2]["sustained"], true);
    assert!(num(&speeds[2]["wheelsets"][0]["amplitude"]) > 1e-3);
    let vc = num(&v["critical_speed_kmh"]);
    let bracket = v["bracket"].as_array().expect("bracket");
    let (lo, hi) = (num(&bracket[0]) * 3.6, num(&bracket[1]) * 3.6);
    assert!(hi - lo <= 15.0 + 1e-9 && (vc - hi).abs() < 1e-9);
    assert!((150.0..=270.0).contains(&vc), "{vc}");
    assert!(v["wall_time_s"].is_number());

    let out = raildyn(&[
        "hunting",
        "--vehicle",
        vehicle.to_str().expect("utf-8"),
        "--layout",
        layout.to_str().expect("utf-8"),
        "--speeds-kmh",
        "150:100:10",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speeds-kmh"));
}

#[test]
fn simulate_ramps_the_speed() {
    let vehicle = fixture("wagons/manchester-vehicle1.toml");
    let layout = fixture("track/tangent-2km.toml");
    let dir = std::env::temp_dir().join(format!("raildyn-ramp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let forces = dir.join("forces.csv");
    let out = raildyn(&[
        "simulate",
        "--vehicle",
        vehicle.to_str().expect("utf-8"),
        "--layout",
        layout.to_str().expect("utf-8"),
        "--speed-ramp-kmh",
        "100:200",
        "--kick-mm",
        "2",
        "--sample-hz",
        "100",
        "--output",
        forces.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Distance against time follows s = s0 + V0·t + a·t²/2 with a = (V1² − V0²)/(2L).
    let text = std::fs::read_to_string(&forces).expect("forces");
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let mut it = l.split(',').map(|x| x.parse::<f64>().expect("number"));
            (it.next().expect("time"), it.next().expect("distance"))
        })
        .collect();
    let (v0, v1) = (100.0 / 3.6, 200.0 / 3.6);
    let s0 = rows[0].1;
    let acceleration = |(t, s): (f64, f64)| 2.0 * (s - s0 - v0 * t) / (t * t);
    let (mid, end) = (rows[rows.len() / 2], *rows.last().expect("rows"));
    let a = acceleration(end);
    assert!(
        (acceleration(mid) - a).abs() < 1e-9 * a,
        "a constant acceleration"
    );
    // The last sample is within one sample period (10 ms) of the end, where V = V1.
    assert!(
        (v0 + a * end.0 - v1).abs() <= a * 0.01 + 1e-9,
        "{} m/s",
        v0 + a * end.0
    );
    std::fs::remove_dir_all(&dir).ok();
    let out = raildyn(&[
        "simulate",
        "--vehicle",
        vehicle.to_str().expect("utf-8"),
        "--layout",
        layout.to_str().expect("utf-8"),
        "--speed-ramp-kmh",
        "100",
        "--output",
        "/dev/null",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speed-ramp-kmh"));
}
