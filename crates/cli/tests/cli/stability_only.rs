//! `slosh sweep --stability-only`: the stability without the eigenvalues where the
//! Routh–Hurwitz criterion decides it, the same map otherwise.

use super::common::{arg, fails, scratch, succeeds};

/// The data rows of a sweep's CSV, each split into its cells.
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn the_stability_alone_is_the_map_the_eigenvalues_give() {
    // The paper's model with the pitch and slosh dampings at zero in one map, so that some
    // points are neutral and go to the eigenvalues.
    for set in ["cz=0.1", "ctheta=0,cphi=0"] {
        let grid = [
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:31",
            "--grid",
            "beta=-2:4:29",
            "--set",
            set,
        ];
        let full = succeeds(&grid);
        let mut only = grid.to_vec();
        only.push("--stability-only");
        let alone = succeeds(&only);
        assert!(alone.contains("\n# largest_real_part: not computed (--stability-only)\n"));
        assert!(!full.contains("largest_real_part: not computed"));
        let (full, alone) = (rows(&full), rows(&alone));
        assert_eq!(full.len(), 31 * 29);
        let mut stabilities = std::collections::BTreeSet::new();
        for (a, b) in full.iter().zip(&alone) {
            // index, eps, beta, found, stability, unstable: the same; the largest real part
            // not computed.
            assert_eq!(a[..6], b[..6], "{set}");
            assert_eq!(b[6], "NaN");
            stabilities.insert(a[4].clone());
        }
        assert!(stabilities.len() >= 2, "{set}: {stabilities:?}");
    }
}

#[test]
fn a_stability_only_sweep_says_so_and_keeps_its_slices_apart() {
    let dir = scratch("stability-only");
    let grid = [
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:7",
        "--grid",
        "beta=0:4:5",
    ];
    let slice = |shard: &str, only: bool| {
        let path = dir.join(format!("{}-{only}.csv", &shard[..1]));
        let mut a = grid.to_vec();
        let out = arg(&path);
        a.extend(["--shard", shard, "--out", &out]);
        if only {
            a.push("--stability-only");
        }
        succeeds(&a);
        out
    };
    let (first, second) = (slice("0/2", true), slice("1/2", true));
    let mut whole = grid.to_vec();
    whole.push("--stability-only");
    assert_eq!(
        succeeds(&["sweep-merge", &first, &second]),
        succeeds(&whole)
    );
    let full_second = slice("1/2", false);
    fails(
        &["sweep-merge", &first, &full_second],
        2,
        "a slice of another sweep (its --stability-only: not the same as in",
    );
    // A slice whose header line about the largest real part is not the one written is
    // refused, naming it.
    let edited = dir.join("edited.csv");
    std::fs::write(
        &edited,
        std::fs::read_to_string(&first)
            .unwrap()
            .replace("not computed (--stability-only)", "computed"),
    )
    .unwrap();
    fails(
        &["sweep-merge", &arg(&edited), &second],
        2,
        "the header's `largest_real_part` line is not the one `slosh sweep --stability-only` \
         writes",
    );
    // Merged slices of a one-parameter stability-only sweep cannot draw its line either.
    let line_grid = [
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:7",
        "--stability-only",
    ];
    let mut line_slices = Vec::new();
    for shard in ["0/2", "1/2"] {
        let out = arg(&dir.join(format!("line-{}.csv", &shard[..1])));
        let mut a = line_grid.to_vec();
        a.extend(["--shard", shard, "--out", &out]);
        succeeds(&a);
        line_slices.push(out);
    }
    let merged_svg = arg(&dir.join("merged-line.svg"));
    fails(
        &[
            "sweep-merge",
            &line_slices[0],
            &line_slices[1],
            "--plot",
            &merged_svg,
        ],
        2,
        "draws the largest real part, which these slices do not have (made with \
         --stability-only)",
    );
    assert!(!dir.join("merged-line.svg").exists());
    // A one-parameter map draws the largest real part: refused before any work.
    let svg = arg(&dir.join("line.svg"));
    fails(
        &[
            "sweep",
            "slosh_vehicle",
            "--grid",
            "eps=0:0.9:7",
            "--stability-only",
            "--plot",
            &svg,
        ],
        2,
        "--plot of a one-parameter grid draws the largest real part, which --stability-only \
         does not compute",
    );
    assert!(!dir.join("line.svg").exists());
    // JSON says it, and has no largest real part.
    let mut json = whole.clone();
    json.extend(["--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&succeeds(&json)).unwrap();
    assert_eq!(v["stability_only"], true);
    assert!(v["points"][3]["largest_real_part"].is_null());
    assert!(v["points"][3]["stability"].is_string());
    // A job study takes it as a key.
    let job = dir.join("job.toml");
    std::fs::write(
        &job,
        "model = \"slosh_vehicle\"\n[[study]]\nname = \"map\"\ncommand = \"sweep\"\n\
         grid = [\"eps=0:0.9:7\", \"beta=0:4:5\"]\nstability_only = true\nout = \"map.csv\"\n",
    )
    .unwrap();
    succeeds(&["run", &arg(&job), "--out", &arg(&dir)]);
    assert_eq!(
        std::fs::read_to_string(dir.join("map.csv")).unwrap(),
        succeeds(&whole)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_stability_only_table_has_no_largest_real_part_and_json_says_none_as_csv_does() {
    // The table, for people, drops the column it cannot fill.
    let table = succeeds(&[
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0:0.9:3",
        "--grid",
        "beta=0:4:2",
        "--format",
        "table",
        "--stability-only",
    ]);
    let header = table.lines().next().unwrap();
    assert!(header.ends_with("unstable"), "{header}");
    assert!(!table.contains("NaN"), "{table}");
    assert_eq!(table.lines().nth(1).unwrap().split_whitespace().count(), 6);
    // Where no steady state is found, JSON says `none` as the CSV does (it said null).
    let grid = [
        "sweep",
        "slosh_vehicle",
        "--grid",
        "Mbar=-100:-90:2",
        "--set",
        "eps=0.45",
    ];
    let csv = succeeds(&grid);
    assert!(csv.contains(",false,none,0,NaN"), "{csv}");
    let mut json = grid.to_vec();
    json.extend(["--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&succeeds(&json)).unwrap();
    assert_eq!(v["points"][0]["found"], false);
    assert_eq!(v["points"][0]["stability"], "none");
}
