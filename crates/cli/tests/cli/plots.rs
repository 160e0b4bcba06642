//! Every plot of the command line has a legend naming its series: the root locus of
//! `stability --plot-dir`, the bifurcation diagram, the conicity curves, the response surface
//! and the criteria signals, each drawn by the one plotting module.

use crate::common::{fixture, legend_entries, raildyn};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("raildyn-cli-plots-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn run_ok(args: &[&str]) {
    let out = raildyn(args);
    assert!(
        out.status.success(),
        "raildyn {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The root locus: one series per oscillatory branch, and the critical speed, in the legend;
/// as many `series` polylines as branch entries.
#[test]
fn root_locus_plots_name_every_branch_and_the_critical_speed() {
    let dir = temp_dir("locus");
    let vehicle = fixture("vehicles/iwnicki-roller-rig.toml");
    run_ok(&[
        "stability",
        "--vehicle",
        vehicle.to_str().expect("utf-8"),
        "--speeds",
        "1:60:1",
        "--plot-dir",
        dir.to_str().expect("utf-8"),
    ]);
    let real = std::fs::read_to_string(dir.join("root-locus-real.svg")).expect("real part plot");
    let entries = legend_entries(&real);
    let branches = entries.iter().filter(|e| e.starts_with("branch ")).count();
    assert!(branches >= 2, "{entries:?}");
    assert!(
        entries
            .iter()
            .any(|e| e.starts_with("critical speed 38.09")),
        "{entries:?}"
    );
    assert!(real.matches(r#"<polyline class="series""#).count() >= branches);
    let complex =
        std::fs::read_to_string(dir.join("root-locus-complex.svg")).expect("root locus plot");
    assert_eq!(
        legend_entries(&complex)
            .iter()
            .filter(|e| e.starts_with("branch "))
            .count(),
        branches
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bifurcation_plot_names_the_limit_cycles() {
    let dir = temp_dir("bifurcation");
    let svg = dir.join("b.svg");
    run_ok(&[
        "bifurcation",
        "--vehicle",
        fixture("vehicles/iwnicki-roller-rig.toml")
            .to_str()
            .expect("utf-8"),
        "--rdf",
        fixture("vehicles/cubic-rdf.csv").to_str().expect("utf-8"),
        "--amplitudes-mm",
        "0.5:8:0.5",
        "--plot",
        svg.to_str().expect("utf-8"),
    ]);
    let text = std::fs::read_to_string(&svg).expect("plot written");
    let entries = legend_entries(&text);
    assert_eq!(entries[0], "limit cycles V*(ŷ)", "{entries:?}");
    assert!(
        entries[1].starts_with("lowest limit cycle 27.09"),
        "{entries:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
