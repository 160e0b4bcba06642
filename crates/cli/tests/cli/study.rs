//! `raildyn study`: plan, run, status, collect and slurm as scripts use them, with an external
//! simulator (a shell script that calls `raildyn simulate`, as a VAMPIRE or SIMPACK user would
//! plug in theirs). The JSON keys are a contract.

use crate::common::{fixture, json, num, raildyn};
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("raildyn-cli-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// A two-factor study (offset, speed; 9 runs) whose simulator is a command: a script calling
/// `raildyn simulate` with the run's values, writing the forces CSV the study reads.
fn command_study(dir: &Path) -> PathBuf {
    std::fs::write(
        dir.join("layout.toml"),
        "name = \"tangent\"\ngauge_mm = 1668\nrail_distance_m = 1.735\n[[element]]\nkind = \"tangent\"\nlength_m = 50\n",
    )
    .expect("layout");
    let script = dir.join("simulate.sh");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\n# An external simulator: offset [m], speed [km/h], output CSV.\nexec '{}' simulate --vehicle '{}' --layout layout.toml --irregularity erri-high --seed 2 --fade-in-m 5 --cargo-offset-m \"$1\" --speed-kmh \"$2\" --output \"$3\" > /dev/null\n",
            env!("CARGO_BIN_EXE_raildyn"),
            path(&fixture("wagons/shimms-y21.toml"))
        ),
    )
    .expect("script");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        r#"name = "external"
[design]
kind = "ccd"
[[factor]]
name = "offset"
unit = "m"
low = -0.08
high = 0.08
drives = "placeholder"
[[factor]]
name = "speed"
unit = "km/h"
low = 80.0
high = 100.0
drives = "placeholder"
[simulator]
kind = "command"
command = "sh simulate.sh {offset} {speed} {output}"
static_load_n = 87628
[criteria]
section_m = [15, 35]
[[response]]
quantity = "delta_q_over_q0"
wheels = ["1L"]
[[response]]
quantity = "y_over_q"
wheels = ["1R"]
"#,
    )
    .expect("study");
    study
}

#[test]
fn an_external_simulator_runs_the_study_to_its_surfaces() {
    let dir = temp("command");
    let study = command_study(&dir);
    let runs = dir.join("out");
    let out = raildyn(&["study", "plan", path(&study), "--dir", path(&runs)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let status = json(&["study", "status", path(&runs), "--json"]);
    for (key, n) in [
        ("runs", 9.0),
        ("done", 0.0),
        ("missing", 9.0),
        ("failed", 0.0),
        ("stale", 0.0),
    ] {
        assert!((num(&status[key]) - n).abs() < 0.5, "{key}: {status}");
    }
    let out = raildyn(&["study", "run", path(&runs), "--range", "0:4", "--jobs", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(num(&json(&["study", "status", path(&runs), "--json"])["done"]) > 3.5);
    // collect refuses while runs are missing, naming how many.
    let out = raildyn(&["study", "collect", path(&runs)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("5 of 9 runs are not done"));
    let out = raildyn(&["study", "run", path(&runs), "--jobs", "2"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.starts_with("5 simulated, 4 done already, 0 failed"),
        "{text}"
    );
    let c = json(&["study", "collect", path(&runs), "--json"]);
    let responses = c["responses"].as_array().expect("responses");
    assert_eq!(responses.len(), 2);
    for r in responses {
        for key in [
            "quantity",
            "wheel",
            "level",
            "terms",
            "significant",
            "optimum",
        ] {
            assert!(r.get(key).is_some(), "{key} missing in {r}");
        }
        assert!(r["terms"].get("1").is_some(), "{r}");
        let optimum = &r["optimum"];
        assert_eq!(optimum["coded"].as_array().map(Vec::len), Some(2));
        assert!(num(&optimum["natural"]["speed"]) >= 80.0 - 1e-9);
        assert!(num(&optimum["natural"]["speed"]) <= 100.0 + 1e-9);
        assert!(num(&optimum["value"]).is_finite());
    }
    assert_eq!(responses[0]["quantity"], "delta_q_over_q0");
    assert_eq!(responses[0]["wheel"], "1L");
    // verify simulates at each optimum: the prediction and the simulation side by side.
    let v = json(&["study", "verify", path(&runs), "--json", "--jobs", "2"]);
    let rows = v["verifications"].as_array().expect("verifications");
    assert_eq!(rows.len(), 2);
    for (row, response) in rows.iter().zip(responses) {
        assert_eq!(row["wheel"], response["wheel"]);
        let (predicted, simulated) = (num(&row["predicted"]), num(&row["simulated"]));
        assert!((predicted - num(&response["optimum"]["value"])).abs() < 1e-12);
        let relative = num(&row["relative_difference"]);
        assert!(
            (relative - (predicted - simulated) / simulated).abs() < 1e-12,
            "{row}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn slurm_writes_an_array_over_the_plan() {
    let dir = temp("slurm");
    let study = command_study(&dir);
    let runs = dir.join("out");
    assert!(
        raildyn(&["study", "plan", path(&study), "--dir", path(&runs)])
            .status
            .success()
    );
    let out = raildyn(&[
        "study",
        "slurm",
        path(&runs),
        "--partition",
        "debug",
        "--time",
        "00:10:00",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let script = std::fs::read_to_string(runs.join("slurm.sbatch")).expect("sbatch");
    for line in [
        "#SBATCH --array=0-8",
        "#SBATCH --partition=debug",
        "#SBATCH --time=00:10:00",
        "--index \"$SLURM_ARRAY_TASK_ID\"",
    ] {
        assert!(script.contains(line), "{line} missing:\n{script}");
    }
    let out = raildyn(&["study", "slurm", path(&runs), "--time", "10:00"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--time"));
    let _ = std::fs::remove_dir_all(&dir);
}
