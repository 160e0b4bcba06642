//! Every published number in `fixtures/cases/` is asserted here, the same cases and the same
//! verdicts that `cargo xtask validate` prints.
//!
//! A case passes when it is `ok` (within its stated tolerance of the paper) or `differs from
//! paper` (a recorded misprint or inconsistency whose value still meets an independent check).

use raildyn_tests::cases_dir;
use raildyn_validation::{self as validation, Status};

fn failures(rows: &[validation::Row]) -> Vec<String> {
    rows.iter()
        .filter(|r| r.status == Status::Fail)
        .map(|r| {
            format!(
                "{}/{} ({}): paper {} computed {:?}: {}",
                r.group,
                r.case,
                r.source,
                r.paper,
                r.computed,
                r.note.as_deref().unwrap_or("")
            )
        })
        .collect()
}

#[test]
fn every_paper_case_holds() {
    let rows = validation::run(&cases_dir(), None).unwrap();
    let failed = failures(&rows);
    assert!(
        failed.is_empty(),
        "failing paper cases:\n{}",
        failed.join("\n")
    );
}

/// DLR paper §0.2.2: the ten factors of the list and every row of Table 1 are cases, all `ok`.
#[test]
fn dlr_scaling_reproduces_factor_list_and_table_1() {
    let rows = validation::run(&cases_dir(), Some("dlr-scaling")).unwrap();
    let count = |prefix: &str| rows.iter().filter(|r| r.case.starts_with(prefix)).count();
    // velocity, time, acceleration, mass, force, inertia, stiffness, damping, frequency,
    // normal force, friction, contact ellipse (φ_ρ = 1/2, 1/5, 1), perfect density of eq. 17.
    assert!(count("factor-") >= 15, "factor cases: {}", count("factor-"));
    // Table 1 has 20 rows: 19 numbers and the symbolic speed row (checked with v = 1 m/s); the
    // vertical stiffness is also checked back from 1/5 scale to full size.
    assert!(
        count("table1-") >= 21,
        "Table 1 cases: {}",
        count("table1-")
    );
    assert!(
        rows.iter().all(|r| r.status == Status::Ok),
        "{}",
        failures(&rows).join("\n")
    );
}

#[test]
fn selection_by_crate_equals_selection_by_group() {
    let by_group = validation::run(&cases_dir(), Some("dlr-scaling")).unwrap();
    let by_crate = validation::run(&cases_dir(), Some("scaling")).unwrap();
    assert_eq!(by_group, by_crate);
}
