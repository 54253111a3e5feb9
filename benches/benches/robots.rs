//! The peer benchmark's robots (`benches/peers/README.md`): one
//! `derivatives` call of the generated solvers of the UR5 and the Franka
//! Panda, read from their URDF files (`mechanisms/urdf/`), at the first of
//! the states `pinocchio_aba.json` holds, the state
//! `benches/peers/pinocchio_urdf.cpp` times Pinocchio's `aba` at.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_runtime::Solver;
use flexloop_testkit::pinocchio::samples;
use std::hint::black_box;

macro_rules! include_solvers {
    ($($m:ident),*) => {
        $(include!(concat!(env!("OUT_DIR"), "/", stringify!($m), ".rs"));)*
    };
}

include_solvers!(ur5, panda);

macro_rules! bench_robots {
    ($group:expr; $($m:ident),*) => {$({
        let first = samples::<{ $m::NQ }, { $m::NU }, { $m::NI }>(stringify!($m), &$m::SPEEDS, &$m::INPUTS)
            .swap_remove(0);
        $group.bench_function(BenchmarkId::new("generated", stringify!($m)), |b| {
            b.iter(|| $m::Solver.derivatives(black_box(&first.state), black_box(&first.inputs)))
        });
    })*};
}

fn robots(c: &mut Criterion) {
    let mut group = c.benchmark_group("robots");
    bench_robots!(group; ur5, panda);
    group.finish();
}

criterion_group!(benches, robots);
criterion_main!(benches);
