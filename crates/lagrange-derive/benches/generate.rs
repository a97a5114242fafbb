//! The generator on the paper's model: the whole pipeline (parse -> derive -> emit), and
//! parsing and deriving alone.
//!
//! `cargo bench -p lagrange-derive --features lagrange-derive/bench --bench generate`

use criterion::{Criterion, criterion_group, criterion_main};
use lagrange_derive::{generate_str, mechanics, spec};
use std::hint::black_box;

const FILE: &str = "crates/slosh-model/models/slosh_vehicle.toml";
const TEXT: &str = include_str!("../../slosh-model/models/slosh_vehicle.toml");

fn generate(c: &mut Criterion) {
    let mut group = c.benchmark_group("slosh_vehicle");
    group.bench_function("generate_str", |b| {
        b.iter(|| generate_str(FILE, "slosh_vehicle", black_box(TEXT)).expect("valid spec"))
    });
    group.bench_function("parse_derive", |b| {
        b.iter(|| {
            let spec = spec::parse_spec(FILE, "slosh_vehicle", black_box(TEXT)).expect("valid");
            mechanics::derive_all(&spec).expect("derives")
        })
    });
    group.finish();
}

criterion_group!(benches, generate);
criterion_main!(benches);
