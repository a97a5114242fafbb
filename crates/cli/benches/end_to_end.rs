//! The command line end to end, from process start to exit, as a user runs the release
//! binary: a bare process (`/bin/true`, the floor), `slosh --version` (start-up), the trivial
//! branch in ε written as JSON, and `slosh run` of every job file of `examples/` but
//! `paper.toml`, which is `slosh reproduce` (the `reproduce` benchmark).
//!
//! `cargo bench -p slosh-cli --features slosh-cli/bench --bench end_to_end`

use criterion::{Criterion, criterion_group, criterion_main};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `program` with `args` and fails loudly if it does not succeed.
fn run(program: &Path, args: &[&str]) {
    let output = Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{} runs: {e}", program.display()));
    assert!(
        output.status.success(),
        "{} {}: {}",
        program.display(),
        args.join(" "),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn bench(c: &mut Criterion) {
    // SLOSH_BINARY times another build (one from before a change, say) with the same runs.
    let slosh = std::env::var_os("SLOSH_BINARY").map_or_else(
        || Path::new(env!("CARGO_BIN_EXE_slosh")).to_path_buf(),
        std::path::PathBuf::from,
    );
    let slosh = slosh.as_path();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let dir = std::env::temp_dir().join(format!("slosh-bench-end-to-end-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let text = |p: &Path| p.to_str().expect("a UTF-8 path").to_owned();
    let branch = text(&dir.join("branch.json"));
    let out = text(&dir);

    let mut group = c.benchmark_group("end_to_end");
    group.sample_size(20);
    let floor = Path::new("/bin/true");
    if floor.exists() {
        group.bench_function("/bin/true (a bare process)", |b| b.iter(|| run(floor, &[])));
    }
    group.bench_function("slosh --version", |b| b.iter(|| run(slosh, &["--version"])));
    let trivial = [
        "continue",
        "slosh_vehicle",
        "--vary",
        "eps",
        "--from",
        "0.05",
        "--to",
        "0.6",
        "--format",
        "json",
        "--out",
        &branch,
    ];
    group.bench_function(
        "slosh continue slosh_vehicle --vary eps --from 0.05 --to 0.6 --format json --out F",
        |b| b.iter(|| run(slosh, &trivial)),
    );
    let mut jobs: Vec<PathBuf> = std::fs::read_dir(&examples)
        .expect("the examples folder")
        .map(|entry| entry.expect("an example").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| p.file_name().is_some_and(|n| n != "paper.toml"))
        .collect();
    jobs.sort();
    for job in &jobs {
        let args = ["run", "--quiet", &text(job), "--out", &out];
        let name = job.file_name().expect("a file name").to_string_lossy();
        group.bench_function(format!("slosh run examples/{name}"), |b| {
            b.iter(|| run(slosh, &args))
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
