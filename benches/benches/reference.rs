//! One derivative evaluation of the dense reference formulation on the
//! bundled mechanisms (the baseline the generated solvers are compared to).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_reference::Reference;
use std::hint::black_box;

fn evaluate(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms");
    let mut g = c.benchmark_group("reference_evaluate");
    for name in ["pendulum", "four_bar", "flexible_arm", "satellite_boom"] {
        let model = flexloop_model::load(dir.join(format!("{name}.toml"))).unwrap();
        let r = Reference::new(model);
        let state = r.initial_state();
        let inputs = vec![0.1; r.plan().layout.inputs.len()];
        let prescribed = vec![0.0; r.plan().layout.prescribed.len()];
        g.bench_with_input(BenchmarkId::from_parameter(name), &state, |b, s| {
            b.iter(|| black_box(r.evaluate(s, &inputs, &prescribed).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, evaluate);
criterion_main!(benches);
