//! Whole simulations (paper Sec. VII's CPU-time comparisons, Tables 1–2):
//! the reference and the generated solver integrate the same span from the
//! same assembled start with `flexloop simulate`'s defaults (Dormand–Prince,
//! rtol 1e-8, atol 1e-10, projection onto the loops after every step),
//! side by side in one run. Spans are short on the stiff paper mechanisms
//! (their modes reach 1.3 kHz) so that the reference fits in a bench; the
//! ratio includes the projections, which cost both solvers alike.
//! `flexloop bench-report --group simulation` prints the table.

use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use flexloop_benches::{simulate, start, whole_run};
use flexloop_runtime::Solver;
use flexloop_testkit::check::reference;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn pair<F, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    span: f64,
    fast: &F,
) where
    F: Solver<NQ, NU, NC, NI, NP>,
{
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../mechanisms/{name}.toml"));
    let slow = reference::<NQ, NU, NC, NI, NP>(&file);
    let (state, inputs) = start(fast, &slow);
    let options = whole_run(span);
    g.bench_function(BenchmarkId::new("reference", name), |b| {
        b.iter(|| simulate(&slow, black_box(state), inputs, &options))
    });
    g.bench_function(BenchmarkId::new("generated", name), |b| {
        b.iter(|| simulate(fast, black_box(state), inputs, &options))
    });
}

macro_rules! bench {
    ($g:ident, $name:ident, $span:expr) => {{
        use flexloop_generated::$name as m;
        pair::<_, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            &mut $g,
            stringify!($name),
            $span,
            &m::Solver,
        );
    }};
}

fn simulation(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulation");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    bench!(g, pendulum, 1.0);
    bench!(g, four_bar, 1.0);
    bench!(g, satellite_boom, 1.0);
    bench!(g, solar_sail, 10.0);
    bench!(g, antenna_spacecraft, 0.1);
    bench!(g, whirling_chain_4, 0.01);
    bench!(g, whirling_chain_12, 0.01);
    bench!(g, multiloop_0, 0.1);
    bench!(g, multiloop_4, 0.005);
    bench!(g, multiloop_8, 0.005);
    bench!(g, multiloop_12, 0.005);
    g.finish();
}

criterion_group!(benches, simulation);
criterion_main!(benches);
