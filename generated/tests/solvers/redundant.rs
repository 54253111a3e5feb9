//! Loops with redundant constraint rows: Bricard's over-constrained 6R
//! linkage closed by a full revolute cut (5 rows, rank 4) and the planar
//! four-bar closed by a revolute loop (5 rows, rank 2). The generated
//! solvers drop the implied rows (`linalg::rank_revealing_solve_in_place`)
//! and run them; the reference, its own formulation through the same
//! rank-revealing routine, and the four-bar's independent `components` cut
//! are the yardsticks.

use crate::common::reference;
use crate::{bricard, four_bar_revolute};
use flexloop_generated::four_bar;
use flexloop_runtime::{
    Adaptive, AdaptiveOptions, Embedded, Inputs, NewtonOptions, Solver, State, Weighting, assemble,
    project_positions, project_velocities,
};
use nalgebra::SVector;

/// `start` with its first joint's speed held and the rest assembled onto
/// the loop.
fn assembled<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize>(
    solver: &S,
    mut start: State<NQ, NU>,
) -> State<NQ, NU>
where
    S: Solver<NQ, NU, NC, NI, 0>,
{
    let mut free = SVector::from_element(true);
    free[0] = false;
    let (report, velocity) = assemble(
        solver,
        &mut start,
        &free,
        Weighting::Euclidean,
        &NewtonOptions::default(),
    )
    .unwrap();
    assert!(report.converged && velocity < 1e-12, "{report:?}");
    start
}

/// A run to `t_end`: Dormand–Prince at rtol 1e-12, the state projected onto
/// p = 0 and A_c U = 0 after every step. Returns the final state, the
/// largest energy change relative to the initial energy, and the lowest and
/// highest rank of the loop system met at the steps. No inputs.
fn run<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize>(
    solver: &S,
    mut y: State<NQ, NU>,
    t_end: f64,
) -> (State<NQ, NU>, f64, (usize, usize))
where
    S: Solver<NQ, NU, NC, NI, 0>,
{
    let options = AdaptiveOptions {
        rtol: 1e-12,
        atol: 1e-14,
        ..AdaptiveOptions::default()
    };
    let mut integrator = Adaptive::new(Embedded::DormandPrince, options);
    let free = SVector::from_element(true);
    let newton = NewtonOptions::default();
    let e0 = solver.energy(&y).unwrap();
    let (mut t, mut drift, mut ranks) = (0.0, 0.0f64, (usize::MAX, 0));
    while t < t_end {
        t = integrator
            .step(solver, t, &mut y, t_end, &mut |_, _| Inputs::zeros())
            .unwrap();
        project_positions(solver, &mut y.q, &free, Weighting::Euclidean, &newton).unwrap();
        project_velocities(solver, &mut y, &free, Weighting::Euclidean).unwrap();
        integrator.state_changed();
        drift = drift.max((solver.energy(&y).unwrap() - e0).abs() / e0.abs());
        let rank = solver.derivatives(&y, &Inputs::zeros()).unwrap().rank;
        ranks = (ranks.0.min(rank), ranks.1.max(rank));
    }
    (y, drift, ranks)
}

fn largest_difference<const NQ: usize, const NU: usize>(a: &State<NQ, NU>, b: &State<NQ, NU>) -> f64 {
    (a.q - b.q).amax().max((a.u - b.u).amax())
}

/// Bricard's linkage released at 1 rad/s on its first joint under gravity,
/// 5 s: the generated solver runs it (rank 4 of 5 throughout), conserves
/// energy, and follows the reference's run. Both integrate the same ODE at
/// rtol 1e-12 with the same projections, so their states differ by the
/// integration error of each, observed 5e-13: 1e-9 leaves a margin. The
/// energy of an undamped run drifts by the step errors alone (observed
/// 3.6e-12 relative; bound 1e-9).
#[test]
fn bricard_runs_through_its_redundant_cut_as_the_reference_does() {
    use bricard as m;
    let r = reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
        "reference/tests/data/bricard.toml",
    );
    let start = assembled(&m::Solver, m::INITIAL);
    for s in [
        &m::Solver as &dyn Solver<{ m::NQ }, { m::NU }, { m::NC }, 0, 0>,
        &r,
    ] {
        assert_eq!(s.derivatives(&start, &Inputs::zeros()).unwrap().rank, 4);
    }
    let (end, drift, ranks) = run(&m::Solver, start, 5.0);
    let (reference_end, reference_drift, _) = run(&r, start, 5.0);
    let d = largest_difference(&end, &reference_end);
    eprintln!(
        "bricard: difference {d:e}, energy drift {drift:e} (reference {reference_drift:e}), ranks {ranks:?}"
    );
    assert_eq!(ranks, (4, 4));
    assert!(d < 1e-9, "generated and reference differ by {d:e}");
    assert!(drift < 1e-9, "energy drift {drift:e}");
    let turned = (end.q[0] - start.q[0]).abs();
    assert!(turned > 0.5, "the first joint turned by {turned} rad only");
}

/// The four-bar closed by a full revolute loop moves as the same linkage
/// closed by its two independent components (`four_bar.toml`), from the same
/// assembled start with a 2 rad/s crank for 3 s (about two crank turns).
/// The two are different equations with the same solution, integrated at
/// rtol 1e-12: observed identical (the zero rows add only exact zeros),
/// bound 1e-9. The revolute loop's
/// in-plane forces are the components' λ; its redundant rows (the
/// out-of-plane force and both tilting moments) carry none, exactly: their
/// rows of 𝒜 are zero, and the minimum-norm λ puts nothing there.
#[test]
fn a_four_bar_closed_by_a_revolute_loop_moves_as_with_components() {
    let mut start = four_bar::INITIAL;
    start.u[0] = 2.0;
    let start = assembled(&four_bar::Solver, start);
    assert_eq!(
        start.q.as_slice(),
        assembled(&four_bar_revolute::Solver, start).q.as_slice()
    );
    let (components, _, _) = run(&four_bar::Solver, start, 3.0);
    let (revolute, drift, ranks) = run(&four_bar_revolute::Solver, start, 3.0);
    let d = largest_difference(&components, &revolute);
    eprintln!("four-bar: difference {d:e}, energy drift {drift:e}, ranks {ranks:?}");
    assert_eq!(ranks, (2, 2));
    assert!(d < 1e-9, "the revolute and the components loop differ by {d:e}");
    let c = four_bar::Solver
        .derivatives(&components, &Inputs::zeros())
        .unwrap();
    let r = four_bar_revolute::Solver
        .derivatives(&components, &Inputs::zeros())
        .unwrap();
    let scale = c.lambda.amax();
    assert!(
        (r.lambda[0] - c.lambda[0]).abs() < 1e-9 * scale,
        "{} {}",
        r.lambda,
        c.lambda
    );
    assert!(
        (r.lambda[2] - c.lambda[1]).abs() < 1e-9 * scale,
        "{} {}",
        r.lambda,
        c.lambda
    );
    assert_eq!([r.lambda[1], r.lambda[3], r.lambda[4]], [0.0; 3]);
    assert!((r.rate.u - c.rate.u).amax() < 1e-9 * c.rate.u.amax());
}

/// A loop that cannot close (the four-bar with its rocker's pivot moved
/// 10 m away, out of the reach of crank and coupler): assembly ends without
/// converging, and the row it names is that loop's.
#[test]
fn a_loop_that_cannot_close_is_named() {
    let text = std::fs::read_to_string(crate::common::root().join("mechanisms/four_bar.toml"))
        .unwrap()
        .replace(
            "rocker_pivot = [3.0, 0.0, 0.0]",
            "rocker_pivot = [10.0, 0.0, 0.0]",
        );
    let file = std::env::temp_dir().join(format!("unreachable_four_bar_{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let r = flexloop_testkit::check::reference::<
        { four_bar::NQ },
        { four_bar::NU },
        { four_bar::NC },
        { four_bar::NI },
        { four_bar::NP },
    >(&file);
    std::fs::remove_file(&file).unwrap();
    let start = r.reference().initial_state();
    let mut y = State {
        q: SVector::from_column_slice(start.q.as_slice()),
        u: SVector::from_column_slice(start.u.as_slice()),
    };
    let newton = NewtonOptions {
        max_iterations: 50,
        ..NewtonOptions::default()
    };
    let (report, _) = assemble(
        &r,
        &mut y,
        &SVector::from_element(true),
        Weighting::Euclidean,
        &newton,
    )
    .unwrap();
    assert!(!report.converged && report.residual > 1.0, "{report:?}");
    let row = flexloop_runtime::driver::worst_row(&r, &y.q);
    assert!(row.starts_with("`coupler_rocker.force"), "{row}");
}
