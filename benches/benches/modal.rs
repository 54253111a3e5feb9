//! Modal preprocessing cost: the FE eigen-solve of a clamped beam by mesh
//! size, and a whole `flexloop check` of a bundled flexible mechanism.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
use std::hint::black_box;

fn beam(elements: usize) -> BeamSpec {
    BeamSpec {
        length: 1.0,
        direction: Direction::PlusX,
        elements,
        modes: 12,
        mass_model: MassModelKind::Consistent,
        density: 2700.0,
        youngs_modulus: 70e9,
        shear_modulus: 26e9,
        section: Section::tube(0.03, 0.0015),
        damping_ratio: 0.005,
        static_correction: false,
    }
}

fn beam_modes(c: &mut Criterion) {
    let mut g = c.benchmark_group("beam_modes");
    g.sample_size(10);
    for elements in [10, 20, 50, 100] {
        let spec = beam(elements);
        g.bench_with_input(BenchmarkId::from_parameter(elements), &spec, |b, s| {
            b.iter(|| black_box(s.solve().unwrap()))
        });
    }
    g.finish();
}

fn load_mechanism(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/flexible_arm.toml");
    c.bench_function("load_flexible_arm", |b| {
        b.iter(|| black_box(flexloop_model::load(&path).unwrap()))
    });
}

criterion_group!(benches, beam_modes, load_mechanism);
criterion_main!(benches);
