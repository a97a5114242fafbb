//! Numbers for people (issue: numbers as an engineer would print them): tables round to six
//! significant digits, noise shows as 0, CSV and JSON keep every digit in one style.

use super::common::{fails, json, slosh, stderr, stdout, succeeds};

/// The cells of the table's row that starts with `name`.
fn row<'a>(table: &'a str, name: &str) -> Vec<&'a str> {
    table
        .lines()
        .find(|l| l.split_whitespace().next() == Some(name))
        .unwrap_or_else(|| panic!("no row `{name}` in\n{table}"))
        .split_whitespace()
        .collect()
}

#[test]
fn tables_round_to_six_digits_and_show_noise_as_zero() {
    let table = succeeds(&["linearize", "slosh_vehicle", "--second-order"]);
    // M:theta = 1 − 2εβ·… = 0.922, C:z = 0.07 and K:phi = λε/… = 19.6, printed with noise
    // in every digit (0.9220000000000002, 0.06999999999999999, 19.599999999999998); K:phi of
    // the z row is −1.78e-15 of cancellation, and −0 appears in C and K.
    assert_eq!(row(&table, "theta")[3], "0.922", "{table}");
    assert_eq!(row(&table, "z")[5], "0.07", "{table}");
    assert_eq!(row(&table, "phi")[11], "19.6", "{table}");
    assert_eq!(row(&table, "z")[12], "0", "{table}");
    for cell in table.split_whitespace() {
        assert_ne!(cell, "-0", "{table}");
        if let Ok(x) = cell.trim_end_matches(',').parse::<f64>() {
            let digits = cell
                .split('e')
                .next()
                .unwrap()
                .trim_start_matches(['-', '0', '.'])
                .replace(['.', ','], "");
            assert!(digits.len() <= 6, "{cell} ({x}) in\n{table}");
        }
    }
    assert!(
        table.contains("eigenvalues: 1.1536, -0.0699671, -0.07, -0.109335+6.54692i"),
        "{table}"
    );
}

#[test]
fn csv_json_and_full_digits_keep_every_digit() {
    let csv = succeeds(&[
        "linearize",
        "slosh_vehicle",
        "--second-order",
        "--format",
        "csv",
    ]);
    assert!(csv.contains("0.9220000000000002"), "{csv}");
    assert!(csv.contains("-1.7763568394002505e-15"), "{csv}");
    let full = succeeds(&[
        "linearize",
        "slosh_vehicle",
        "--second-order",
        "--digits",
        "full",
    ]);
    assert_eq!(row(&full, "theta")[3], "0.9220000000000002", "{full}");
    assert_eq!(row(&full, "z")[12], "-1.7763568394002505e-15", "{full}");
    let v = json(&[
        "linearize",
        "slosh_vehicle",
        "--second-order",
        "--format",
        "json",
    ]);
    assert_eq!(v["mass"][2][2], 0.9220000000000002);
    let three = succeeds(&[
        "trim",
        "slosh_vehicle",
        "--set",
        "eps=0.3,Mbar=0.5",
        "--digits",
        "3",
    ]);
    assert_eq!(row(&three, "theta")[1], "-0.199", "{three}");
    // A table of quantities of different kinds judges none noise next to another.
    assert_eq!(row(&three, "z_dot")[1], "-6.85e-17", "{three}");
}

#[test]
fn digits_outside_one_to_seventeen_are_refused_with_the_allowed_values() {
    for bad in ["0", "18", "six", "-1"] {
        fails(
            &["trim", "slosh_vehicle", "--digits", bad],
            2,
            "give 1 to 17, or `full`",
        );
    }
}

#[test]
fn help_shows_small_defaults_in_scientific_form() {
    let help = succeeds(&["simulate", "--help"]);
    assert!(help.contains("[default: 1e-12]"), "{help}");
    assert!(help.contains("[default: 1e-9]"), "{help}");
    assert!(!help.contains("0.000000"), "{help}");
}

#[test]
fn every_csv_writes_numbers_and_booleans_in_one_style() {
    let sweep = succeeds(&[
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:3",
        "--grid",
        "beta=0:4:2",
        "--format",
        "csv",
    ]);
    // The shortest text that reads back, as every other command writes: `0`, not `0e0`;
    // `0.45`, not `4.5e-1`.
    assert!(sweep.contains("# grid: eps=0:0.9:3\n"), "{sweep}");
    assert!(sweep.contains("\n2,0.45,0,true,"), "{sweep}");
    assert!(!sweep.contains("e-1"), "{sweep}");
    let table = succeeds(&["sweep", "slosh_vehicle", "--grid", "eps=0:0.9:3"]);
    assert!(table.contains("-0.0413223"), "{table}");
    let continued = succeeds(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.3",
        "--format",
        "csv",
    ]);
    assert!(
        continued.contains("\n1,,0.051000000000000004,0,"),
        "{continued}"
    );
}

#[test]
fn a_sweep_in_the_common_style_merges() {
    let dir = super::common::scratch("numbers-merge");
    let part = |i: &str| dir.join(format!("part{i}.csv"));
    for i in ["0", "1"] {
        let o = slosh(&[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:7",
            "--grid",
            "beta=-1:4:3",
            "--shard",
            &format!("{i}/2"),
            "--out",
            part(i).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merged = slosh(&[
        "sweep-merge",
        part("0").to_str().unwrap(),
        part("1").to_str().unwrap(),
    ]);
    assert!(merged.status.success(), "{}", stderr(&merged));
    assert!(
        stdout(&merged).contains("\n20,0.9,4,"),
        "{}",
        stdout(&merged)
    );
}
