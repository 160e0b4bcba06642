//! A small study end to end with the embedded simulator (the Shimms wagon on 60 m of tangent
//! with ERRI-high irregularities, a two-factor CCD over the cargo offset and the speed, two
//! Lenoir states: 18 runs): plan → run → status → surfaces; a killed run's leftovers and a lost
//! result are redone to the same bits; changing a factor's range makes only the runs off the
//! centre stale; a run that fails is recorded and the others go on.

use raildyn_study::collect::surfaces;
use raildyn_study::execute::{self, State, Status};
use raildyn_study::{Plan, Study};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("raildyn-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The second factor of the small study: the speed.
const SPEED: &str =
    "name = \"speed\"\nunit = \"km/h\"\nlow = 80.0\nhigh = 100.0\ndrives = \"speed-kmh\"";

/// Writes the study and its layout into `dir`; `offset` is the cargo offset's range [m],
/// `second` the second factor's table, `extra` is appended to the `[simulator]` table.
fn write_study(dir: &Path, offset: f64, second: &str, extra: &str) -> PathBuf {
    std::fs::write(
        dir.join("layout.toml"),
        "name = \"tangent\"\ngauge_mm = 1668\nrail_distance_m = 1.735\n[[element]]\nkind = \"tangent\"\nlength_m = 60\n",
    )
    .expect("layout");
    let vehicle = fixtures().join("wagons/shimms-y21.toml");
    let text = format!(
        r#"name = "small"
[design]
kind = "ccd"
[[factor]]
name = "offset"
unit = "m"
low = -{offset}
high = {offset}
drives = "cargo-offset-m"
[[factor]]
{second}
[categorical]
name = "lenoir"
levels = ["none", "W4R"]
drives = "lenoir-failure"
[simulator]
kind = "embedded"
vehicle = "{}"
layout = "layout.toml"
irregularity = "erri-high"
seed = 3
fade_in_m = 5
{extra}
[criteria]
section_m = [20, 40]
[[response]]
quantity = "delta_q_over_q0"
wheels = ["3L", "4R"]
"#,
        vehicle.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).expect("study");
    path
}

fn run_all(study: &Study, plan: &Plan, dir: &Path) -> Vec<execute::Outcome> {
    let all: Vec<usize> = (0..plan.runs.len()).collect();
    execute::run(study, plan, dir, &all, 2, &|_| {}).expect("run")
}

#[test]
fn a_study_resumes_to_the_same_bits_and_marks_only_changed_runs_stale() {
    let dir = scratch("resume");
    let study = Study::read(&write_study(&dir, 0.08, SPEED, "")).expect("study");
    let plan = Plan::new(&study).expect("plan");
    plan.write(&dir).expect("write plan");
    assert_eq!(plan.runs.len(), 18);
    assert_eq!(Status::of(&plan, &dir).count(State::Missing), 18);
    let outcomes = run_all(&study, &plan, &dir);
    assert!(
        outcomes.iter().all(|o| o.result == Ok(true)),
        "{outcomes:?}"
    );
    assert_eq!(Status::of(&plan, &dir).count(State::Done), 18);
    let before: Vec<Vec<u8>> = plan
        .runs
        .iter()
        .map(|r| std::fs::read(dir.join("runs").join(format!("{}.json", r.id))).expect("result"))
        .collect();

    // A second pass simulates nothing.
    let again = run_all(&study, &plan, &dir);
    assert!(again.iter().all(|o| o.result == Ok(false)));

    // What a kill leaves: a result never renamed into place (a temporary file) and a run whose
    // result is not there. The restart redoes that run only, to the same bytes.
    let lost = &plan.runs[5];
    let lost_path = dir.join("runs").join(format!("{}.json", lost.id));
    std::fs::remove_file(&lost_path).expect("remove");
    std::fs::write(
        dir.join("runs").join(format!(".{}.json.999.tmp", lost.id)),
        b"{\"id\": \"hal",
    )
    .expect("leftover");
    assert_eq!(Status::of(&plan, &dir).count(State::Missing), 1);
    let redo = run_all(&study, &plan, &dir);
    let simulated: Vec<&str> = redo
        .iter()
        .filter(|o| o.result == Ok(true))
        .map(|o| o.id.as_str())
        .collect();
    assert_eq!(simulated, [lost.id.as_str()]);
    for (r, bytes) in plan.runs.iter().zip(&before) {
        let now = std::fs::read(dir.join("runs").join(format!("{}.json", r.id))).expect("result");
        assert!(now == *bytes, "run {} differs after the restart", r.id);
    }

    // The surfaces: two responses × two levels; the failure unloads W3L (its diagonal).
    let fitted = surfaces(&study, &plan, &dir).expect("surfaces");
    assert_eq!(fitted.len(), 4);
    for s in &fitted {
        assert_eq!(s.values.len(), 9);
        assert!(s.optimum_value.is_finite());
        let at_max = s.values.iter().copied().fold(f64::MIN, f64::max);
        // The maximum on the box is at least the largest value the fit passes near.
        assert!(
            s.optimum_value >= at_max - 0.05,
            "{} {:?}",
            s.wheel,
            s.level
        );
    }
    let w3l = |level: &str| {
        fitted
            .iter()
            .find(|s| s.wheel == "3L" && s.level.as_deref() == Some(level))
            .map(|s| s.values[8])
            .expect("3L")
    };
    assert!(
        w3l("W4R") > w3l("none"),
        "{} vs {}",
        w3l("W4R"),
        w3l("none")
    );

    // A wider offset range changes the runs off x1 = 0 only: of each level's nine, the two
    // axial runs in x2 and the centre keep their inputs.
    let wider = Study::read(&write_study(&dir, 0.1, SPEED, "")).expect("study");
    let replanned = Plan::new(&wider).expect("plan");
    let status = Status::of(&replanned, &dir);
    for (run, (_, id, state, _)) in replanned.runs.iter().zip(&status.runs) {
        let expected = if run.coded[0].abs() < 1e-12 {
            State::Done
        } else {
            State::Stale
        };
        assert_eq!(*state, expected, "{id}: {:?}", run.coded);
    }
    assert_eq!(status.count(State::Done), 6);
    assert_eq!(status.count(State::Stale), 12);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_run_is_recorded_and_the_others_go_on() {
    let dir = scratch("failure");
    // A factor drives a spring's stiffness over -100 … 900 kN/m at ±α: the axial run at -α of
    // each level (design run 7) asks for a negative stiffness, which the vehicle refuses.
    let study = Study::read(&write_study(
        &dir,
        0.08,
        "name = \"tare\"\nunit = \"kN/m\"\nlow = -100.0\nhigh = 900.0\ndrives = \"set:element.tare 3L end.axial_kn_per_m\"",
        "speed_kmh = 90",
    ))
    .expect("study");
    let plan = Plan::new(&study).expect("plan");
    plan.write(&dir).expect("plan");
    let outcomes = run_all(&study, &plan, &dir);
    let failed: Vec<&execute::Outcome> = outcomes.iter().filter(|o| o.result.is_err()).collect();
    let ids: Vec<&str> = failed.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["none-07", "W4R-07"], "{outcomes:?}");
    let status = Status::of(&plan, &dir);
    assert_eq!(status.count(State::Failed), 2);
    assert_eq!(status.count(State::Done), 16);
    let (_, _, _, error) = &status.runs[6];
    let error = error.as_deref().unwrap_or("");
    assert!(error.contains("tare 3L end"), "{error}");
    // The analysis refuses to go on and names what is not done.
    let message = surfaces(&study, &plan, &dir).err().map(|e| e.to_string());
    assert!(
        message
            .as_deref()
            .is_some_and(|m| m.contains("2 of 18 runs are not done")),
        "{message:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
