//! The workspace's conventions, checked so that `cargo test` alone guards them.
//!
//! - The dependency direction: the physics crates `contact`, `scaling`, `doe-rsm`, `criteria`,
//!   `track` are leaves; `vehicle` may use `contact`; every crate may use `io`, the one CSV reading path,
//!   and `simd`, the instruction set of our vector kernels (no physics, no raildyn dependency of
//!   their own); the facade `raildyn` re-exports the
//!   physics crates and `io`; `validation` (the paper cases) and `cli` (the command line) use
//!   the physics crates or the facade; `xtask` and `tests` use the facade and `validation`;
//!   nothing depends on `cli`.
//! - The facade holds no logic: its only source file is docs, `pub use` lines and a prelude of
//!   `pub use` lines.
//! - Every member inherits the workspace lints (`[lints] workspace = true`) and takes every
//!   dependency from `[workspace.dependencies]` (one version of each, in the root manifest).
//! - Every Rust source file opens with a `//!` header.
//! - Every file under `fixtures/` is named in a README there, which gives its source.

use raildyn_tests::workspace_root;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The physics crates.
const PHYSICS: &[&str] = &[
    "raildyn-track",
    "raildyn-simulation",
    "raildyn-contact",
    "raildyn-vehicle",
    "raildyn-scaling",
    "raildyn-doe-rsm",
    "raildyn-criteria",
    "raildyn-study",
];

/// The foundation crates every package may depend on: CSV tables and number formatting
/// (`raildyn-io`); the instruction set of our vector kernels (`raildyn-simd`). Neither has a
/// raildyn dependency of its own.
const FOUNDATIONS: &[&str] = &["raildyn-io", "raildyn-simd"];

/// The packages that compose the physics crates: they may depend on any of them, or on the
/// facade.
const COMPOSERS: &[&str] = &["raildyn-validation", "raildyn-cli"];

/// Our packages and the raildyn packages each may depend on, besides [`FOUNDATIONS`] (and, for
/// [`COMPOSERS`], the physics crates and the facade).
const ALLOWED: &[(&str, &[&str])] = &[
    ("raildyn-io", &[]),
    ("raildyn-simd", &[]),
    ("raildyn-contact", &[]),
    ("raildyn-scaling", &[]),
    ("raildyn-doe-rsm", &[]),
    ("raildyn-criteria", &[]),
    ("raildyn-track", &[]),
    ("raildyn-vehicle", &["raildyn-contact"]),
    ("raildyn-simulation", &["raildyn-contact", "raildyn-track"]),
    (
        "raildyn-study",
        &[
            "raildyn-simulation",
            "raildyn-criteria",
            "raildyn-doe-rsm",
            "raildyn-track",
        ],
    ),
    ("raildyn", PHYSICS),
    ("raildyn-validation", &[]),
    ("raildyn-cli", &[]),
    ("xtask", &["raildyn", "raildyn-validation"]),
    ("raildyn-tests", &["raildyn", "raildyn-validation"]),
];

/// Folder → package name, for the fixed shape of the workspace.
const MEMBERS: &[(&str, &str)] = &[
    ("crates/cli", "raildyn-cli"),
    ("crates/contact", "raildyn-contact"),
    ("crates/criteria", "raildyn-criteria"),
    ("crates/doe-rsm", "raildyn-doe-rsm"),
    ("crates/io", "raildyn-io"),
    ("crates/raildyn", "raildyn"),
    ("crates/scaling", "raildyn-scaling"),
    ("crates/simd", "raildyn-simd"),
    ("crates/simulation", "raildyn-simulation"),
    ("crates/study", "raildyn-study"),
    ("crates/track", "raildyn-track"),
    ("crates/validation", "raildyn-validation"),
    ("crates/vehicle", "raildyn-vehicle"),
    ("xtask", "xtask"),
    ("tests", "raildyn-tests"),
];

fn manifest(dir: &Path) -> toml::Table {
    let path = dir.join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.parse::<toml::Table>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn members() -> Vec<(PathBuf, toml::Table)> {
    let root = workspace_root();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/ is readable")
        .map(|e| e.expect("crates/ entry is readable").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs.push(root.join("xtask"));
    dirs.push(root.join("tests"));
    dirs.into_iter()
        .map(|d| (d.clone(), manifest(&d)))
        .collect()
}

fn package_name(m: &toml::Table) -> String {
    m["package"]["name"]
        .as_str()
        .expect("package.name is a string")
        .to_owned()
}

fn dependency_tables(m: &toml::Table) -> Vec<(&'static str, &toml::Table)> {
    ["dependencies", "dev-dependencies", "build-dependencies"]
        .into_iter()
        .filter_map(|k| m.get(k).and_then(toml::Value::as_table).map(|t| (k, t)))
        .collect()
}

#[test]
fn workspace_has_exactly_the_agreed_members() {
    let root = workspace_root();
    let found: BTreeMap<String, String> = members()
        .iter()
        .map(|(d, m)| {
            let rel = d
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, package_name(m))
        })
        .collect();
    let expected: BTreeMap<String, String> = MEMBERS
        .iter()
        .map(|(d, p)| ((*d).to_owned(), (*p).to_owned()))
        .collect();
    assert_eq!(found, expected);
}

#[test]
fn dependency_edges_are_the_allowed_ones() {
    let mut violations = Vec::new();
    for (dir, m) in members() {
        let name = package_name(&m);
        let allowed = ALLOWED
            .iter()
            .find(|(p, _)| *p == name)
            .map_or(&[][..], |(_, a)| *a);
        for (section, deps) in dependency_tables(&m) {
            for dep in deps.keys() {
                let ours = dep == "raildyn" || dep.starts_with("raildyn-");
                let composed = COMPOSERS.contains(&name.as_str())
                    && (dep == "raildyn" || PHYSICS.contains(&dep.as_str()));
                if ours
                    && !FOUNDATIONS.contains(&dep.as_str())
                    && !composed
                    && !allowed.contains(&dep.as_str())
                {
                    violations.push(format!("{} ({}): {section} {dep}", name, dir.display()));
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "forbidden edges:\n{}",
        violations.join("\n")
    );
}

/// pulp's AVX-512 level (`x86-v4`) stays off: in pulp 0.22.3 its `first_true_m64s` returns the
/// wrong lane, and faer's full-pivoting LU, which picks its pivot with it, then divides by a zero
/// on an AVX-512 processor (issue 26; the root `Cargo.toml` gives the evidence). Features are
/// unified, so one crate's `x86-v4` would turn it on for faer too.
#[test]
fn pulp_avx512_stays_off() {
    let root = manifest(&workspace_root());
    for (dir, m) in std::iter::once((workspace_root(), root)).chain(members()) {
        let tables = m
            .get("workspace")
            .and_then(|w| w.get("dependencies"))
            .and_then(toml::Value::as_table)
            .into_iter()
            .chain(dependency_tables(&m).into_iter().map(|(_, t)| t));
        for deps in tables {
            let features = deps
                .get("pulp")
                .and_then(|p| p.get("features"))
                .and_then(toml::Value::as_array)
                .map_or(&[][..], Vec::as_slice);
            assert!(
                !features.iter().any(|f| f.as_str() == Some("x86-v4")),
                "{}: pulp's x86-v4 is on",
                dir.display()
            );
        }
    }
}

#[test]
fn nothing_depends_on_the_command_line() {
    for (dir, m) in members() {
        for (section, deps) in dependency_tables(&m) {
            assert!(
                !deps.contains_key("raildyn-cli"),
                "{} depends on raildyn-cli ({section})",
                dir.display()
            );
        }
    }
}

/// The facade is ripgrep's `grep`: one `lib.rs` of docs, `pub use` lines and a prelude.
#[test]
fn the_facade_holds_no_logic() {
    let src = workspace_root().join("crates/raildyn/src");
    let files: Vec<String> = std::fs::read_dir(&src)
        .expect("crates/raildyn/src is readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["lib.rs"], "the facade has one source file");
    let text = std::fs::read_to_string(src.join("lib.rs")).expect("lib.rs is readable");
    let mut in_use = false;
    let logic: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| {
            // A `pub use` may span lines until its `;`.
            let continued = in_use;
            if l.starts_with("pub use ") || continued {
                in_use = !l.ends_with(';');
                return false;
            }
            !(l.is_empty() || l.starts_with("//") || *l == "pub mod prelude {" || *l == "}")
        })
        .collect();
    assert!(
        logic.is_empty(),
        "the facade holds more than re-exports: {logic:?}"
    );
    for krate in [
        "contact", "vehicle", "scaling", "doe_rsm", "criteria", "track", "io",
    ] {
        let line = format!("pub use raildyn_{krate} as {krate};");
        assert!(text.contains(&line), "the facade lacks `{line}`");
    }
}

#[test]
fn members_inherit_lints_and_workspace_dependencies() {
    let mut problems = Vec::new();
    for (dir, m) in members() {
        let lints_inherited = m
            .get("lints")
            .and_then(|l| l.get("workspace"))
            .and_then(toml::Value::as_bool)
            == Some(true);
        if !lints_inherited {
            problems.push(format!(
                "{}: missing [lints] workspace = true",
                dir.display()
            ));
        }
        for (section, deps) in dependency_tables(&m) {
            for (dep, spec) in deps {
                let inherited = spec
                    .get("workspace")
                    .and_then(toml::Value::as_bool)
                    .unwrap_or(false);
                if !inherited {
                    problems.push(format!(
                        "{}: {section} {dep} must be `{dep}.workspace = true`",
                        dir.display()
                    ));
                }
            }
        }
    }
    let root = manifest(&workspace_root());
    let profile_opt = root
        .get("profile")
        .and_then(|p| p.get("test"))
        .and_then(|t| t.get("opt-level"));
    if profile_opt.is_none() {
        problems.push("root: numerics must be tested optimised ([profile.test] opt-level)".into());
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("source folder is readable") {
        let path = entry.expect("source entry is readable").path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_source_file_has_a_module_header() {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in ["crates", "xtask", "tests"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 10, "found only {} source files", files.len());
    let missing: Vec<String> = files
        .iter()
        .filter(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            !text.trim_start().starts_with("//!")
        })
        .map(|f| f.strip_prefix(&root).unwrap().display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "files without a `//!` header:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_fixture_is_named_in_a_readme() {
    let root = workspace_root().join("fixtures");
    let mut unnamed = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        let readme = std::fs::read_to_string(dir.join("README.md")).unwrap_or_default();
        let parent_readme = std::fs::read_to_string(root.join("README.md")).unwrap_or_default();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if name == "README.md" {
                continue;
            }
            let rel = path.strip_prefix(&root).unwrap().display().to_string();
            if !readme.contains(&name) && !parent_readme.contains(&rel) {
                unnamed.push(rel);
            }
        }
    }
    assert!(
        unnamed.is_empty(),
        "fixtures not named in a README:\n{}",
        unnamed.join("\n")
    );
}
