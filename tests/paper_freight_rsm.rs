//! Freight derailment paper, Tables 3–9 (`fixtures/cases/freight-rsm.toml`): every cell is `ok`
//! except Table 4's braking moment in runs 14/29/44 and 15/30/45, which contradict the paper's own
//! matrix D (eq. 7) and are `differs from paper`, pinned to t0 = 4 kN·m.

use raildyn_tests::cases_dir;
use raildyn_validation::{self as validation, Status};

#[test]
fn tables_3_to_9_are_reproduced() {
    let dir = cases_dir();
    let rows = validation::run(&dir, Some("freight-rsm")).expect("the case files load");
    let count = |prefix: &str| rows.iter().filter(|r| r.case.starts_with(prefix)).count();
    assert_eq!(count("table3-"), 15, "Table 3 has 3 rows × 5 levels");
    assert_eq!(count("table4-"), 45, "Table 4 has 15 rows × 3 columns");
    for t in ["table6-", "table7-", "table8-"] {
        assert_eq!(
            count(t),
            19,
            "{t}: selection, 9 ANOVA cells, 3 × 3 coefficient cells"
        );
    }
    assert_eq!(count("table9-"), 12);
    let differs: Vec<&str> = rows
        .iter()
        .filter(|r| r.status == Status::DiffersFromPaper)
        .map(|r| r.case.as_str())
        .collect();
    assert_eq!(differs, ["table4-run14-t2", "table4-run15-t2"]);
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| r.status == Status::Fail)
        .map(|r| format!("{}: {}", r.case, r.note.as_deref().unwrap_or("")))
        .collect();
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
