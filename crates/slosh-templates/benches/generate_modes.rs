//! Generator scaling: the spec of a vehicle with N pendulum slosh modes, parsed, derived and
//! emitted as Rust (both variants), for N = 1 … 10. The size of the emitted Rust is printed
//! once per N.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

const MODES: [usize; 7] = [1, 2, 3, 4, 6, 8, 10];

fn generate(n: usize) -> usize {
    let spec = slosh_templates::slosh_modes(n);
    let generated = lagrange_derive::generate_str("slosh_modes.toml", "slosh_modes", &spec)
        .unwrap_or_else(|e| panic!("{n} modes: {e}"));
    generated.variants.iter().map(|v| v.functions.len()).sum()
}

fn bench(c: &mut Criterion) {
    for n in MODES {
        eprintln!("{n} modes: {} kB of Rust", generate(n) / 1000);
    }
    let mut group = c.benchmark_group("generate slosh modes");
    group.sample_size(10);
    for n in MODES {
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter(|| generate(n))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
