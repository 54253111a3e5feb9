//! The generator's own cost on rigid spherical chains of 200 and 2 000
//! links: `flexloop check` (parse, validate, plan, trace and count the
//! specialized and the dense-ablation solver) and `flexloop generate`
//! (trace, analyse, lower, format). Both are linear in the number of
//! bodies; the 2 000-link chain must check in under 10 s.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_codegen::Options;
use std::hint::black_box;

fn chain(n: usize) -> String {
    let path = format!("{}/chain_{n}.toml", env!("OUT_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// What `flexloop check` computes before printing.
fn check(text: &str) -> (u64, u64) {
    let model = flexloop_model::load_str(text, "chain.toml").expect("the chain is valid");
    let flops = |specialize| {
        let options = Options {
            specialize,
            ..Default::default()
        };
        flexloop_codegen::report_only(&model, &options)
            .expect("generates")
            .derivative_flops
    };
    (flops(true), flops(false))
}

fn generator(c: &mut Criterion) {
    let mut group = c.benchmark_group("generator");
    group.sample_size(10);
    for n in [200, 2000] {
        let text = chain(n);
        group.bench_with_input(BenchmarkId::new("check", n), &text, |b, t| {
            b.iter(|| check(black_box(t)))
        });
        let model = flexloop_model::load_str(&text, "chain.toml").expect("the chain is valid");
        group.bench_with_input(BenchmarkId::new("generate", n), &model, |b, m| {
            b.iter(|| flexloop_codegen::generate(black_box(m), &Options::default()).expect("generates"))
        });
    }
    group.finish();
}

criterion_group!(benches, generator);
criterion_main!(benches);
