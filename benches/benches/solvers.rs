//! One derivative evaluation: the dense reference formulation, the
//! generated solver, and the generated solver without structure
//! exploitation (ablation), side by side in one run, on the same state.
//! `flexloop bench-report` turns criterion's output into the ratio table.

use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use flexloop_runtime::{Inputs, Solver, State};
use flexloop_testkit::Rng;
use flexloop_testkit::check::{random_state, reference};
use std::hint::black_box;
use std::path::Path;

macro_rules! include_solvers {
    ($($m:ident),*) => {
        $(include!(concat!(env!("OUT_DIR"), "/", stringify!($m), ".rs"));)*
    };
}

include_solvers!(
    pendulum_dense,
    four_bar_dense,
    flexible_arm_dense,
    satellite_boom_dense,
    antenna_spacecraft_dense,
    whirling_chain_4_dense,
    whirling_chain_12_dense,
    multiloop_0_dense,
    multiloop_4_dense,
    multiloop_8_dense,
    multiloop_12_dense,
    solar_sail_dense,
    zoo_rigid,
    zoo_rigid_dense,
    zoo_flexible,
    zoo_flexible_dense,
    loop_hooke_flexible,
    loop_hooke_flexible_dense
);

fn trio<F, D, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    file: &str,
    (fast, dense, coordinates): (&F, &D, &[&str]),
) where
    F: Solver<NQ, NU, NC, NI, NP>,
    D: Solver<NQ, NU, NC, NI, NP>,
{
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(file);
    let slow = reference::<NQ, NU, NC, NI, NP>(&file);
    // A random state (quaternions normalized, small modal coordinates),
    // the same for all three.
    let (state, inputs): (State<NQ, NU>, Inputs<NI, NP>) =
        random_state(&mut Rng::new(1), coordinates, fast.quaternions());
    g.bench_function(BenchmarkId::new("reference", name), |b| {
        b.iter(|| slow.derivatives(black_box(&state), black_box(&inputs)).unwrap())
    });
    g.bench_function(BenchmarkId::new("generated", name), |b| {
        b.iter(|| fast.derivatives(black_box(&state), black_box(&inputs)).unwrap())
    });
    g.bench_function(BenchmarkId::new("generated_dense", name), |b| {
        b.iter(|| dense.derivatives(black_box(&state), black_box(&inputs)).unwrap())
    });
}

macro_rules! bench {
    ($g:ident, $name:ident, $fast:path, $dense:path, $file:expr) => {{
        use $dense as d;
        use $fast as m;
        trio::<_, _, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            &mut $g,
            stringify!($name),
            $file,
            (&m::Solver, &d::Solver, &m::COORDINATES),
        );
    }};
}

fn derivatives(c: &mut Criterion) {
    let mut g = c.benchmark_group("derivatives");
    use flexloop_generated as bundled;
    bench!(
        g,
        pendulum,
        bundled::pendulum,
        pendulum_dense,
        "mechanisms/pendulum.toml"
    );
    bench!(
        g,
        four_bar,
        bundled::four_bar,
        four_bar_dense,
        "mechanisms/four_bar.toml"
    );
    bench!(
        g,
        flexible_arm,
        bundled::flexible_arm,
        flexible_arm_dense,
        "mechanisms/flexible_arm.toml"
    );
    bench!(
        g,
        satellite_boom,
        bundled::satellite_boom,
        satellite_boom_dense,
        "mechanisms/satellite_boom.toml"
    );
    bench!(
        g,
        antenna_spacecraft,
        bundled::antenna_spacecraft,
        antenna_spacecraft_dense,
        "mechanisms/antenna_spacecraft.toml"
    );
    bench!(
        g,
        whirling_chain_4,
        bundled::whirling_chain_4,
        whirling_chain_4_dense,
        "mechanisms/whirling_chain_4.toml"
    );
    bench!(
        g,
        whirling_chain_12,
        bundled::whirling_chain_12,
        whirling_chain_12_dense,
        "mechanisms/whirling_chain_12.toml"
    );
    bench!(
        g,
        multiloop_0,
        bundled::multiloop_0,
        multiloop_0_dense,
        "mechanisms/multiloop_0.toml"
    );
    bench!(
        g,
        multiloop_4,
        bundled::multiloop_4,
        multiloop_4_dense,
        "mechanisms/multiloop_4.toml"
    );
    bench!(
        g,
        multiloop_8,
        bundled::multiloop_8,
        multiloop_8_dense,
        "mechanisms/multiloop_8.toml"
    );
    bench!(
        g,
        multiloop_12,
        bundled::multiloop_12,
        multiloop_12_dense,
        "mechanisms/multiloop_12.toml"
    );
    bench!(
        g,
        solar_sail,
        bundled::solar_sail,
        solar_sail_dense,
        "mechanisms/solar_sail.toml"
    );
    bench!(
        g,
        zoo_rigid,
        zoo_rigid,
        zoo_rigid_dense,
        "reference/tests/data/zoo_rigid.toml"
    );
    bench!(
        g,
        zoo_flexible,
        zoo_flexible,
        zoo_flexible_dense,
        "reference/tests/data/zoo_flexible.toml"
    );
    bench!(
        g,
        loop_hooke_flexible,
        loop_hooke_flexible,
        loop_hooke_flexible_dense,
        "reference/tests/data/loop_hooke_flexible.toml"
    );
    g.finish();
}

criterion_group!(benches, derivatives);
criterion_main!(benches);
