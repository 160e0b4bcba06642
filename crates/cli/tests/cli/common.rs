//! Helpers shared by the command-line tests: run the `raildyn` binary, parse its JSON, find a
//! fixture. Every module of this test binary uses them.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `raildyn` binary built for these tests with `args`.
pub(crate) fn raildyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raildyn"))
        .args(args)
        .output()
        .expect("the raildyn binary runs")
}

/// Run `raildyn` with `args`, require success, and parse stdout as JSON.
pub(crate) fn json(args: &[&str]) -> Value {
    let out = raildyn(args);
    assert!(
        out.status.success(),
        "raildyn {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// A file under the workspace's `fixtures/`, located from this crate's manifest folder.
pub(crate) fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

/// A JSON number, or a panic naming what was found.
pub(crate) fn num(v: &Value) -> f64 {
    v.as_f64().expect("a JSON number")
}

/// The legend entries of an SVG written by `--plot` (the text of each `legend-entry`).
pub(crate) fn legend_entries(svg: &str) -> Vec<String> {
    svg.split(r#"<text class="legend-entry""#)
        .skip(1)
        .map(|rest| {
            let text = rest.split('>').nth(1).unwrap_or("");
            text.split('<').next().unwrap_or("").to_owned()
        })
        .collect()
}
