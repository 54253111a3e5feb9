//! Benchmarks live in `benches/`; run them with `cargo bench -p flexloop-benches`.
//! This library holds what several of them share: the whole-run setup of
//! the paper's CPU-time comparisons (`simulation`, `formulations`), and
//! with feature `stiff` the solvers built with Jacobians (the `stiff`
//! bench and the `stack` tool).

use flexloop_reference::FixedSize;
use flexloop_runtime::driver::{self, Columns, Integrator, Options, Projection};
use flexloop_runtime::nalgebra::{DVector, SVector};
use flexloop_runtime::{AdaptiveOptions, Inputs, NewtonOptions, Solver, State, Weighting, assemble};

/// The paper mechanisms and the peer benchmark's chains with
/// `.jacobian(true)` (`build.rs`).
#[cfg(feature = "stiff")]
pub mod with_jacobian {
    flexloop_runtime::include_solver!("whirling_chain_4_jacobian");
    flexloop_runtime::include_solver!("whirling_chain_12_jacobian");
    flexloop_runtime::include_solver!("multiloop_4_jacobian");
    flexloop_runtime::include_solver!("multiloop_12_jacobian");
    flexloop_runtime::include_solver!("chain_8_jacobian");
    flexloop_runtime::include_solver!("chain_16_jacobian");
    flexloop_runtime::include_solver!("chain_32_jacobian");
}

/// `flexloop simulate`'s defaults over `span` s: Dormand–Prince, rtol 1e-8,
/// atol 1e-10, projection onto the loops after every step.
pub fn whole_run(span: f64) -> Options {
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

/// The file's initial state assembled onto the loops by `solver`, with every
/// input at 0.2 (so that every mechanism is driven), as in the simulate tests.
pub fn start<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    reference: &FixedSize<NQ, NU, NC, NI, NP>,
) -> (State<NQ, NU>, Inputs<NI, NP>)
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let initial = reference.reference().initial_state();
    let mut state = State::<NQ, NU> {
        q: SVector::from_column_slice(initial.q.as_slice()),
        u: SVector::from_column_slice(initial.u.as_slice()),
    };
    let newton = NewtonOptions {
        tolerance: 1e-12,
        max_iterations: 50,
    };
    assemble(
        solver,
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
    (state, inputs)
}

/// `state`, in the reference's (efficient) speeds, in customary speeds
/// U_c = C(q) U (`Reference::customary_map`): the same start for a
/// customary-speeds solver.
pub fn in_customary_speeds<
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    reference: &FixedSize<NQ, NU, NC, NI, NP>,
    state: State<NQ, NU>,
) -> State<NQ, NU> {
    let q = DVector::from_column_slice(state.q.as_slice());
    let c = reference
        .reference()
        .customary_map(&q)
        .expect("an assembled state");
    let u = c * DVector::from_column_slice(state.u.as_slice());
    State {
        q: state.q,
        u: SVector::from_column_slice(u.as_slice()),
    }
}

/// One run from `state` with constant inputs, its CSV discarded.
pub fn simulate<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    state: State<NQ, NU>,
    inputs: Inputs<NI, NP>,
    options: &Options,
) -> Result<driver::Finished<NQ, NU>, driver::SimError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let columns = Columns::numbered(NQ, NU, NC, NP);
    driver::simulate(
        solver,
        state,
        |_, _| inputs,
        options,
        &columns,
        &mut std::io::sink(),
        |_| {},
    )
}
