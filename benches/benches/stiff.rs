//! The cost of the generated Jacobian against one evaluation, and whole
//! 1 s runs of the stiff paper mechanisms (modes to 0.1–1.3 kHz):
//! Dormand–Prince against the Rosenbrock–W integrator, side by side in one
//! run, from the same start (assembled, modes relaxed) with the same
//! projection after every step. Before timing, each method's rigid-body
//! error is measured and printed with its steps and evaluations: the
//! largest difference of a joint coordinate at any 10 ms row from a
//! Dormand–Prince run at rtol 1e-10.
//! `cargo bench -p flexloop-benches --features stiff --bench stiff`;
//! `FLEXLOOP_STIFF_SPAN` changes the span, `FLEXLOOP_STIFF_START=released`
//! starts from the assembled, undeformed state instead.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use flexloop_runtime::driver::{self, Columns, Integrator, Options};
use flexloop_runtime::{
    AdaptiveOptions, ErrorScope, Inputs, NewtonOptions, Solver, State, Weighting, assemble,
};
use std::hint::black_box;
use std::time::Duration;

use flexloop_benches::with_jacobian;

/// The simulation bench's whole-run options with another integrator and
/// rows every 10 ms (the CLI's default), the error measured at each.
fn options(span: f64, integrator: Integrator) -> Options {
    Options {
        integrator,
        output_interval: 0.01_f64.min(span),
        ..flexloop_benches::whole_run(span)
    }
}

fn adaptive(rtol: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol,
        atol: rtol * 1e-2,
        ..AdaptiveOptions::default()
    }
}

/// A run, with the joint coordinates at every row.
fn run<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: State<NQ, NU>,
    options: &Options,
    joints: &[usize],
) -> (driver::Finished<NQ, NU>, Vec<Vec<f64>>)
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let columns = Columns::numbered(NQ, NU, NC, NP);
    let inputs = Inputs::<NI, NP>::zeros();
    let mut rows = Vec::new();
    let finished = driver::simulate(
        solver,
        state,
        |_, _| inputs,
        options,
        &columns,
        &mut std::io::sink(),
        |s| rows.push(joints.iter().map(|&i| s.state.q[i]).collect()),
    )
    .expect("the run completes");
    (finished, rows)
}

/// The methods timed: Dormand–Prince at three tolerances (held by the
/// modes' stability limit, it takes about the same steps at each), and the
/// Rosenbrock–W method on differences of `derivatives` (the exact Jacobian
/// costs more evaluations' worth than differences on these mechanisms),
/// watching the joint coordinates at four tolerances or everything.
fn methods() -> [(&'static str, Integrator); 8] {
    let rosenbrock = |rtol, scope| Integrator::Rosenbrock(adaptive(rtol), scope);
    [
        ("dormand-prince-3e-4", Integrator::DormandPrince(adaptive(3e-4))),
        ("dormand-prince-1e-4", Integrator::DormandPrince(adaptive(1e-4))),
        ("dormand-prince-1e-6", Integrator::DormandPrince(adaptive(1e-6))),
        ("rosenbrock-joints-1e-5", rosenbrock(1e-5, ErrorScope::Joints)),
        ("rosenbrock-joints-3e-6", rosenbrock(3e-6, ErrorScope::Joints)),
        ("rosenbrock-joints-1e-6", rosenbrock(1e-6, ErrorScope::Joints)),
        ("rosenbrock-joints-3e-7", rosenbrock(3e-7, ErrorScope::Joints)),
        ("rosenbrock-all-1e-5", rosenbrock(1e-5, ErrorScope::All)),
    ]
}

/// The evaluation, directional derivative and exact Jacobian of `exact`,
/// then whole runs of `plain` from the file's state assembled onto the
/// loops and its modes relaxed (`FLEXLOOP_STIFF_START=released`: as
/// assembled, undeformed), each method's rigid-body error printed first:
/// the largest difference of a joint coordinate at any row from a
/// Dormand–Prince run at rtol 1e-10.
fn compare<F, E, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    c: &mut Criterion,
    name: &str,
    span: f64,
    plain: &F,
    exact: &E,
    initial: State<NQ, NU>,
) where
    F: Solver<NQ, NU, NC, NI, NP>,
    E: Solver<NQ, NU, NC, NI, NP>,
{
    let mut state = initial;
    let newton = NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 50,
    };
    let free = flexloop_runtime::joint_mask(plain.joint_speeds());
    assemble(plain, &mut state, &free, Weighting::Euclidean, &newton).expect("assembles");
    let released = std::env::var("FLEXLOOP_STIFF_START").is_ok_and(|s| s == "released");
    if !released {
        flexloop_runtime::relax(plain, &mut state, &Inputs::zeros(), &newton).expect("relaxes");
    }
    let start = if released { "released" } else { "relaxed" };
    let marks = plain.joint_coordinates();
    let joints: Vec<usize> = (0..NQ)
        .filter(|&i| marks.get(i).copied().unwrap_or(true))
        .collect();
    let (truth, truth_rows) = run(
        plain,
        state,
        &options(span, Integrator::DormandPrince(adaptive(1e-10))),
        &joints,
    );
    eprintln!(
        "{name} {span} s {start}: truth {} steps, energy drift {:.1e} J of {:.3} J",
        truth.summary.stats.accepted, truth.summary.max_energy_drift, truth.summary.energy_start
    );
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
    let mut g = c.benchmark_group(format!("stiff/{name}/{start}"));
    g.sample_size(10).warm_up_time(Duration::from_millis(200));
    for (label, integrator) in methods() {
        let o = options(span, integrator);
        let (f, rows) = run(plain, state, &o, &joints);
        let err = rows
            .iter()
            .zip(&truth_rows)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max);
        eprintln!(
            "{name} {span} s {start} {label}: joint error {err:.1e} rad, {} steps, {} evaluations, {} Jacobians, \
             energy drift {:.1e} J",
            f.summary.stats.accepted,
            f.summary.stats.evaluations,
            f.summary.dynamics_jacobians,
            f.summary.max_energy_drift
        );
        g.bench_function(BenchmarkId::new(label, span), |b| {
            b.iter(|| run(plain, black_box(state), &o, &[]))
        });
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
        .unwrap_or(1.0);
    stiff!(c, whirling_chain_4, whirling_chain_4_jacobian, span);
    stiff!(c, multiloop_4, multiloop_4_jacobian, span);
    stiff!(c, whirling_chain_12, whirling_chain_12_jacobian, span);
    stiff!(c, multiloop_12, multiloop_12_jacobian, span);
}

criterion_group!(benches, stiff);
criterion_main!(benches);
