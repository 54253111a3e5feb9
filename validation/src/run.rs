//! Runs one cross-check mechanism and samples what the comparison needs.

use flexloop_runtime::driver::{Columns, Integrator, Options, simulate};
use flexloop_runtime::{AdaptiveOptions, Inputs, Solver, State};

/// One sample: time, hub angle, tip position in the hub frame (x, y), energy.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub t: f64,
    pub hub: f64,
    pub tip: [f64; 2],
    pub energy: f64,
}

/// What a run gives.
pub struct Run {
    pub points: Vec<Point>,
    pub steps: u64,
}

/// Integrates `solver` from `initial` to `t_end` with DOPRI5 at `rtol`
/// (atol = 1e-3 rtol), sampling every `interval`; `tip` maps the state to
/// the tip position in the hub frame, `torque` gives the hub torque input
/// (ignored without inputs).
#[allow(clippy::too_many_arguments)]
pub fn run<S, const NQ: usize, const NU: usize, const NI: usize>(
    solver: &S,
    initial: State<NQ, NU>,
    t_end: f64,
    interval: f64,
    rtol: f64,
    tip: impl Fn(&State<NQ, NU>) -> [f64; 2],
    torque: impl Fn(f64) -> f64,
) -> Run
where
    S: Solver<NQ, NU, 0, NI, 0>,
{
    let options = Options {
        t_end,
        output_interval: interval,
        integrator: Integrator::DormandPrince(AdaptiveOptions {
            rtol,
            atol: 1e-3 * rtol,
            max_steps: 50_000_000,
            ..AdaptiveOptions::default()
        }),
        ..Options::default()
    };
    let mut points = Vec::new();
    let inputs = |t: f64, _: &State<NQ, NU>| {
        let mut i = Inputs::<NI, 0>::zeros();
        if NI > 0 {
            i.loads[0] = torque(t);
        }
        i
    };
    let finished = simulate(
        solver,
        initial,
        inputs,
        &options,
        &Columns::default(),
        &mut std::io::sink(),
        |s| {
            points.push(Point {
                t: s.t,
                hub: s.state.q[0],
                tip: tip(s.state),
                energy: s.energy,
            })
        },
    )
    .unwrap_or_else(|e| panic!("simulation failed: {e}"));
    Run {
        points,
        steps: finished.summary.stats.accepted,
    }
}
