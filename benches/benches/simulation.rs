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
use flexloop_runtime::driver::{self, Columns, Integrator, Options, Projection};
use flexloop_runtime::nalgebra::SVector;
use flexloop_runtime::{AdaptiveOptions, Inputs, NewtonOptions, Solver, State, Weighting, assemble};
use flexloop_testkit::check::reference;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn options(span: f64) -> Options {
    Options {
        t_start: 0.0,
        t_end: span,
        output_interval: span,
        integrator: Integrator::DormandPrince(AdaptiveOptions {
            rtol: 1e-8,
            atol: 1e-10,
            ..AdaptiveOptions::default()
        }),
        projection: Projection {
            every: 1,
            newton: NewtonOptions {
                tolerance: 1e-12,
                max_iterations: 10,
            },
            weighting: Weighting::Euclidean,
            ..Projection::default()
        },
    }
}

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
    // The file's initial state assembled onto the loops, every input at 0.2
    // (so that every mechanism is driven), as in the simulate tests.
    let start = slow.reference().initial_state();
    let mut state = State::<NQ, NU> {
        q: SVector::from_column_slice(start.q.as_slice()),
        u: SVector::from_column_slice(start.u.as_slice()),
    };
    let newton = NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 50,
    };
    assemble(
        fast,
        &mut state,
        &SVector::repeat(true),
        Weighting::Euclidean,
        &newton,
    )
    .expect("assembles");
    let inputs = Inputs::<NI, NP> {
        loads: SVector::repeat(0.2),
        prescribed: SVector::zeros(),
    };
    let (options, columns) = (options(span), Columns::numbered(NQ, NU, NC, NP));
    g.bench_function(BenchmarkId::new("reference", name), |b| {
        b.iter(|| simulate(&slow, black_box(state), inputs, &options, &columns))
    });
    g.bench_function(BenchmarkId::new("generated", name), |b| {
        b.iter(|| simulate(fast, black_box(state), inputs, &options, &columns))
    });
}

/// One run from `state` with constant inputs, its CSV discarded.
fn simulate<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: State<NQ, NU>,
    inputs: Inputs<NI, NP>,
    options: &Options,
    columns: &Columns,
) -> Result<driver::Finished<NQ, NU>, driver::SimError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    driver::simulate(
        solver,
        state,
        |_, _| inputs,
        options,
        columns,
        &mut std::io::sink(),
        |_| {},
    )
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
