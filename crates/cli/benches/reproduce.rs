//! The README's run command end to end: `slosh reproduce` (every figure of the paper as CSV,
//! SVG and PNG, and the report), as a user runs the release binary.

use criterion::{Criterion, criterion_group, criterion_main};
use std::process::Command;

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("slosh-bench-reproduce-{}", std::process::id()));
    let run = || {
        let status = Command::new(env!("CARGO_BIN_EXE_slosh"))
            .args(["reproduce", "--quiet", "--out"])
            .arg(&dir)
            .output()
            .expect("the slosh binary runs");
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
    };
    let mut group = c.benchmark_group("reproduce");
    group.sample_size(10);
    group.bench_function(
        "slosh reproduce (Figs. 3-7, CSV + SVG + PNG, report)",
        |b| b.iter(run),
    );
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
