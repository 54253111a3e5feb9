//! The cost of the generated Jacobian against one evaluation, and whole
//! runs of the stiff paper mechanisms (modes to 0.1–1.3 kHz):
//! Dormand–Prince against the Rosenbrock–W integrator on the solver's exact
//! Jacobian and on differences of `derivatives`, side by side in one run,
//! from the same assembled start with the same projection after every step.
//! Before timing, each method's rigid-body error is measured: the largest
//! difference of the joint coordinates (modal ones excluded) from a
//! Dormand–Prince run at rtol 1e-10 at the end of the span, printed with
//! the steps and evaluations.
//! `cargo bench -p flexloop-benches --features stiff --bench stiff`; the
//! span is 0.05 s (`FLEXLOOP_STIFF_SPAN` changes it: at 1 s the Rosenbrock
//! runs of multiloop_12 take minutes each).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_runtime::driver::{self, Columns, Integrator, Options};
use flexloop_runtime::nalgebra::SVector;
use flexloop_runtime::{
    AdaptiveOptions, ErrorScope, Inputs, NewtonOptions, Solver, State, Weighting, assemble,
};
use std::hint::black_box;
use std::time::Duration;

// Generated modules: their name tables and constants go unused here.
#[allow(dead_code)]
mod with_jacobian {
    flexloop_runtime::include_solver!("whirling_chain_4_jacobian");
    flexloop_runtime::include_solver!("whirling_chain_12_jacobian");
    flexloop_runtime::include_solver!("multiloop_4_jacobian");
    flexloop_runtime::include_solver!("multiloop_12_jacobian");
    flexloop_runtime::include_solver!("chain_8_jacobian");
    flexloop_runtime::include_solver!("chain_16_jacobian");
    flexloop_runtime::include_solver!("chain_32_jacobian");
}

/// The tolerances of every timed run: rtol 1e-6 and atol 1e-8, or
/// `FLEXLOOP_STIFF_RTOL` and atol 1e-2 of it.
fn tolerances() -> (f64, f64) {
    let rtol = std::env::var("FLEXLOOP_STIFF_RTOL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-6);
    (rtol, rtol * 1e-2)
}

/// The simulation bench's whole-run options with another integrator.
fn options(span: f64, integrator: Integrator) -> Options {
    Options {
        integrator,
        ..flexloop_benches::whole_run(span)
    }
}

fn adaptive(rtol: f64, atol: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol,
        atol,
        ..AdaptiveOptions::default()
    }
}

fn run<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: State<NQ, NU>,
    options: &Options,
) -> driver::Finished<NQ, NU>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let columns = Columns::numbered(NQ, NU, NC, NP);
    let inputs = Inputs::<NI, NP>::zeros();
    driver::simulate(
        solver,
        state,
        |_, _| inputs,
        options,
        &columns,
        &mut std::io::sink(),
        |_| {},
    )
    .expect("the run completes")
}

#[allow(clippy::too_many_arguments)]
fn compare<F, E, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    c: &mut Criterion,
    name: &str,
    span: f64,
    plain: &F,
    exact: &E,
    initial: State<NQ, NU>,
    coordinates: &[&str],
) where
    F: Solver<NQ, NU, NC, NI, NP>,
    E: Solver<NQ, NU, NC, NI, NP>,
{
    let mut state = initial;
    let newton = NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 50,
    };
    assemble(
        plain,
        &mut state,
        &SVector::repeat(true),
        Weighting::Euclidean,
        &newton,
    )
    .expect("assembles");
    let truth = run(
        plain,
        state,
        &options(span, Integrator::DormandPrince(adaptive(1e-10, 1e-12))),
    );
    let joints: Vec<usize> = (0..NQ).filter(|&i| !coordinates[i].contains(".mode")).collect();
    let (rtol, atol) = tolerances();
    let methods: [(&str, Integrator); 2] = [
        ("dormand-prince", Integrator::DormandPrince(adaptive(rtol, atol))),
        (
            "rosenbrock",
            Integrator::Rosenbrock(adaptive(rtol, atol), ErrorScope::All),
        ),
    ];
    // One evaluation, one directional derivative, one exact Jacobian.
    let inputs = Inputs::<NI, NP>::zeros();
    let mut j = Box::new(flexloop_runtime::Jacobian::<NQ, NU, NC, NI>::zeros());
    let mut d = flexloop_runtime::Direction::<NQ, NU, NI>::zeros();
    d.u[0] = 1.0;
    let mut g = c.benchmark_group(format!("jacobian/{name}"));
    g.bench_function("derivatives", |b| {
        b.iter(|| exact.derivatives(black_box(&state), &inputs))
    });
    g.bench_function("directional_derivative", |b| {
        b.iter(|| exact.directional_derivative(black_box(&state), &inputs, &d))
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| exact.jacobian(black_box(&state), &inputs, &mut j))
    });
    g.finish();
    let mut g = c.benchmark_group(format!("stiff/{name}"));
    g.sample_size(10).warm_up_time(Duration::from_millis(200));
    for (label, integrator) in methods {
        let o = options(span, integrator);
        let report = |what: &str, f: driver::Finished<NQ, NU>| {
            let err = joints
                .iter()
                .map(|&i| (f.state.q[i] - truth.state.q[i]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{name} {span} s {what}: joint error {err:.1e}, {} steps, {} evaluations, {} Jacobians, energy drift {:.1e} J",
                f.summary.stats.accepted,
                f.summary.stats.evaluations,
                f.summary.dynamics_jacobians,
                f.summary.max_energy_drift
            );
        };
        report(label, run(plain, state, &o));
        g.bench_function(BenchmarkId::new(label, span), |b| {
            b.iter(|| run(plain, black_box(state), &o))
        });
        if matches!(integrator, Integrator::Rosenbrock(..)) {
            let what = "rosenbrock-exact";
            report(what, run(exact, state, &o));
            g.bench_function(BenchmarkId::new(what, span), |b| {
                b.iter(|| run(exact, black_box(state), &o))
            });
        }
    }
    g.finish();
}

macro_rules! stiff {
    ($c:ident, $name:ident, $exact:ident, $span:expr) => {{
        use flexloop_generated::$name as m;
        compare::<_, _, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            $c,
            stringify!($name),
            $span,
            &m::Solver,
            &with_jacobian::$exact::Solver,
            m::INITIAL,
            &m::COORDINATES,
        );
    }};
}

/// The Jacobian of a peer chain at a random state (unit quaternions,
/// speeds in [−1, 1]): what `benches/peers/derivatives.sh` sets beside
/// Pinocchio's `computeABADerivatives` on the same chain.
fn chain_jacobian<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    c: &mut Criterion,
    n: usize,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let mut rng = flexloop_testkit::Rng::new(7);
    let (state, inputs) =
        flexloop_testkit::check::random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
    let mut j = Box::new(flexloop_runtime::Jacobian::<NQ, NU, NC, NI>::zeros());
    let mut g = c.benchmark_group("chain_jacobian");
    g.bench_function(BenchmarkId::new("derivatives", n), |b| {
        b.iter(|| solver.derivatives(black_box(&state), &inputs))
    });
    g.bench_function(BenchmarkId::new("jacobian", n), |b| {
        b.iter(|| solver.jacobian(black_box(&state), &inputs, &mut j))
    });
    g.finish();
}

macro_rules! chain {
    ($c:ident, $n:literal, $m:ident) => {{
        use with_jacobian::$m as m;
        chain_jacobian::<_, { m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
            $c,
            $n,
            &m::Solver,
            &m::COORDINATES,
        );
    }};
}

fn stiff(c: &mut Criterion) {
    chain!(c, 8, chain_8_jacobian);
    chain!(c, 16, chain_16_jacobian);
    chain!(c, 32, chain_32_jacobian);
    let span: f64 = std::env::var("FLEXLOOP_STIFF_SPAN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.05);
    stiff!(c, whirling_chain_4, whirling_chain_4_jacobian, span);
    stiff!(c, multiloop_4, multiloop_4_jacobian, span);
    stiff!(c, whirling_chain_12, whirling_chain_12_jacobian, span);
    stiff!(c, multiloop_12, multiloop_12_jacobian, span);
}

criterion_group!(benches, stiff);
criterion_main!(benches);
