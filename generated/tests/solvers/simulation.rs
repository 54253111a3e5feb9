//! Compiled solvers under the runtime's integrators and projections:
//! energy conservation of an undamped loop mechanism, trajectories against
//! the reference solver through the same integrator, and no heap
//! allocation per evaluation or step.

use crate::common::reference;
use flexloop_generated::{four_bar, satellite_boom};
use flexloop_runtime::driver::{self, Columns, Corrected, Options, Projection};
use flexloop_runtime::{
    Adaptive, AdaptiveOptions, Embedded, Inputs, NewtonOptions, Rosenbrock, Solver, State, Weighting,
    assemble, project_positions, project_velocities,
};
use nalgebra::SVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

type FourBarState = State<{ four_bar::NQ }, { four_bar::NU }>;

/// The four-bar released from its file state with a spin on the crank,
/// assembled onto the loop.
fn four_bar_start() -> FourBarState {
    let mut y = four_bar::INITIAL;
    y.u[0] = 2.0;
    let mut free = SVector::from_element(true);
    free[0] = false;
    let (report, velocity) = assemble(
        &four_bar::Solver,
        &mut y,
        &free,
        Weighting::Euclidean,
        &NewtonOptions::default(),
    )
    .unwrap();
    assert!(report.converged && velocity < 1e-12);
    y
}

fn no_inputs<const NQ: usize, const NU: usize, const NI: usize, const NP: usize>(
    _t: f64,
    _y: &State<NQ, NU>,
) -> Inputs<NI, NP> {
    Inputs::zeros()
}

/// Undamped, unactuated four-bar under gravity: energy is conserved. With
/// rtol 1e-10 and the state projected back onto p = 0 and A_c U = 0 after
/// every step, the drift over 3 s (about two crank turns) stays at the
/// integration tolerance times the number of steps, far below 1e-7.
#[test]
fn an_undamped_four_bar_conserves_energy() {
    let solver = four_bar::Solver;
    let mut y = four_bar_start();
    let e0 = solver.energy(&y).unwrap();
    let mut integrator = Adaptive::new(
        Embedded::DormandPrince,
        AdaptiveOptions {
            rtol: 1e-10,
            atol: 1e-12,
            ..AdaptiveOptions::default()
        },
    );
    let free = SVector::from_element(true);
    let (mut t, mut worst) = (0.0, 0.0f64);
    while t < 3.0 {
        t = integrator.step(&solver, t, &mut y, 3.0, &mut no_inputs).unwrap();
        project_positions(
            &solver,
            &mut y.q,
            &free,
            Weighting::Euclidean,
            &NewtonOptions::default(),
        )
        .unwrap();
        project_velocities(&solver, &mut y, &free, Weighting::Euclidean).unwrap();
        integrator.state_changed();
        let e = solver.energy(&y).unwrap();
        worst = worst.max((e - e0).abs() / e0.abs().max(1.0));
    }
    assert!(worst < 1e-7, "energy drift {worst:e}");
    let crank_turned = y.q[0] - four_bar::INITIAL.q[0];
    assert!(
        crank_turned.abs() > 1.0,
        "the crank moved by {crank_turned} rad only"
    );
}

/// The same ODE integrated with the same adaptive method from the same
/// state to `t_end`: the step sequences must match, and the trajectories
/// then differ by rounding alone (the solvers agree to ~1e-14 per
/// evaluation), grown over ~1000 steps of at most 1 s of motion; observed
/// ~4e-14, so 1e-9 is a wide margin.
fn same_trajectory<
    S,
    R,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    solver: &S,
    reference: &R,
    start: State<NQ, NU>,
    inputs: Inputs<NI, NP>,
    t_end: f64,
) -> f64
where
    S: Solver<NQ, NU, NC, NI, NP>,
    R: Solver<NQ, NU, NC, NI, NP>,
{
    let options = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..AdaptiveOptions::default()
    };
    let mut ends = [start; 2];
    let mut a = Adaptive::new(Embedded::KuttaMerson, options);
    a.integrate(solver, 0.0, &mut ends[0], t_end, &mut |_, _| inputs)
        .unwrap();
    let mut b = Adaptive::new(Embedded::KuttaMerson, options);
    b.integrate(reference, 0.0, &mut ends[1], t_end, &mut |_, _| inputs)
        .unwrap();
    let d = State {
        q: ends[0].q - ends[1].q,
        u: ends[0].u - ends[1].u,
    };
    eprintln!(
        "{} steps; largest difference {:e}",
        a.stats.accepted,
        d.q.amax().max(d.u.amax())
    );
    assert_eq!(a.stats.accepted, b.stats.accepted, "the step sequences diverged");
    d.q.amax().max(d.u.amax())
}

#[test]
fn four_bar_follows_the_reference_trajectory() {
    let r = reference::<
        { four_bar::NQ },
        { four_bar::NU },
        { four_bar::NC },
        { four_bar::NI },
        { four_bar::NP },
    >("mechanisms/four_bar.toml");
    let mut torque = Inputs::<{ four_bar::NI }, { four_bar::NP }>::zeros();
    torque.loads[0] = 5.0;
    let d = same_trajectory(&four_bar::Solver, &r, four_bar_start(), torque, 1.0);
    assert!(d < 1e-9, "trajectories differ by {d:e}");
}

#[test]
fn satellite_boom_follows_the_reference_trajectory() {
    use satellite_boom as m;
    let r =
        reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>("mechanisms/satellite_boom.toml");
    let mut inputs = Inputs::<{ m::NI }, { m::NP }>::zeros();
    for (i, x) in inputs.loads.iter_mut().enumerate() {
        *x = 10.0 * (i as f64 + 1.0);
    }
    // The boom's stiff modes need small steps, and the reference is slow
    // in debug builds: a shorter run still covers about a thousand steps.
    let d = same_trajectory(&m::Solver, &r, m::INITIAL, inputs, 0.05);
    assert!(d < 1e-9, "trajectories differ by {d:e}");
}

#[test]
fn evaluations_and_steps_do_not_allocate() {
    let solver = four_bar::Solver;
    let mut y = four_bar_start();
    let boom = satellite_boom::INITIAL;
    let mut integrator = Adaptive::new(Embedded::DormandPrince, AdaptiveOptions::default());
    let free = SVector::from_element(true);
    let mut sink = 0.0;
    let n = allocations_in(|| {
        for _ in 0..10 {
            let d = solver.derivatives(&y, &Inputs::zeros()).unwrap();
            let c = solver.constraints(&y.q).unwrap();
            let w = solver.rate_matrix(&y.q).unwrap();
            let b = satellite_boom::Solver
                .derivatives(&boom, &Inputs::zeros())
                .unwrap();
            sink += d.rate.u[0] + c.residual[0] + w[(0, 0)] + b.rate.u[0] + solver.energy(&y).unwrap();
            let t = integrator
                .step(&solver, 0.0, &mut y, 1e-2, &mut no_inputs)
                .unwrap();
            sink += t;
            project_positions(
                &solver,
                &mut y.q,
                &free,
                Weighting::Euclidean,
                &NewtonOptions::default(),
            )
            .unwrap();
        }
    });
    assert!(sink.is_finite());
    assert_eq!(n, 0, "{n} heap allocations");
}

/// `JOINT_SPEEDS` as `assemble`'s mask on a flexible loop mechanism: the
/// modal speeds given (here a vibration of every mode) stay exactly, and
/// the joint rates alone close the loops' velocity constraints. The mask
/// has one `true` per joint dof of the file.
#[test]
fn joint_speeds_assemble_a_vibrating_multiloop_keeping_its_modal_speeds() {
    use flexloop_generated::multiloop_4 as m;
    let model = flexloop_model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../mechanisms/multiloop_4.toml"
    ))
    .unwrap();
    let joint_dofs: usize = model.bodies.iter().map(|b| b.joint.kind.dofs()).sum();
    assert_eq!(m::JOINT_SPEEDS.iter().filter(|j| **j).count(), joint_dofs);
    for (i, name) in m::SPEEDS.iter().enumerate() {
        assert_eq!(m::JOINT_SPEEDS[i], !name.contains(".mode"), "{name}");
    }
    let mut y = m::INITIAL;
    for i in (0..m::NU).filter(|i| !m::JOINT_SPEEDS[*i]) {
        y.u[i] = 0.01 * (1.0 + i as f64);
    }
    let before = y;
    let newton = NewtonOptions::default();
    let (report, velocity) = assemble(
        &m::Solver,
        &mut y,
        &m::JOINT_SPEEDS.into(),
        Weighting::Euclidean,
        &newton,
    )
    .unwrap();
    // The velocity constraints after the projection: rank-revealing solves
    // to round-off on speeds of order 1 (1e-12).
    assert!(report.converged && velocity < 1e-12, "{report:?}, {velocity:e}");
    for i in 0..m::NU {
        if !m::JOINT_SPEEDS[i] {
            assert_eq!(y.u[i], before.u[i], "{}", m::SPEEDS[i]);
        }
    }
    // The vibration enters A_c U: the joint rates had to change to close it.
    assert!((y.u - before.u).amax() > 1e-6);
}

/// Max |E(t) − E(0)| of the whirling chain (conservative: no gravity, no
/// damping) over 0.1 s of the driver's default run (Dormand–Prince, a
/// projection after every step) with the projections correcting `corrected`.
fn whirling_chain_energy_drift(corrected: Corrected) -> f64 {
    use flexloop_generated::whirling_chain_4 as m;
    let options = Options {
        t_end: 0.1,
        output_interval: 0.1,
        projection: Projection {
            corrected,
            ..Projection::default()
        },
        ..Options::default()
    };
    let columns = Columns::numbered(m::NQ, m::NU, m::NC, m::NP);
    let run = driver::simulate(
        &m::Solver,
        m::INITIAL,
        no_inputs,
        &options,
        &columns,
        &mut std::io::sink(),
        |_: &driver::Sample<'_, { m::NQ }, { m::NU }, { m::NC }, { m::NP }>| (),
    )
    .unwrap();
    run.summary.max_energy_drift
}

/// On the paper's kinematics the velocity field of a flexible link drops
/// the part of ω × φq outside its modes, so A_c U = 0 does not hold p(q) =
/// 0 exactly (unprojected, the pin drifts ~1e-4 m in 2 s while the energy
/// holds to 7e-11 J). Projections through the joints move the energy only
/// through M(q) (measured 2.3e-10 J at 0.1 s, 1e-8 J at 0.2 s, 1.8e-6 J in
/// 60 s); through the modal coordinates they feed the drift into strain
/// energy (2.5e-5 J at 0.1 s, and a 1000 s run gained 77 % and stopped).
/// Bounds: 13× and 1/10 of the drifts measured at 0.1 s.
#[test]
fn projections_through_the_joints_keep_a_flexible_loops_energy() {
    let joints = whirling_chain_energy_drift(Corrected::Joints);
    let all = whirling_chain_energy_drift(Corrected::All);
    assert!(joints < 3e-9, "{joints:e} J through the joints");
    assert!(all > 2.5e-6, "{all:e} J through every speed");
}

/// The four-bar of [`four_bar_start`] integrated for 3 s with projections
/// after every step by `step`; (crank angle at the end, worst relative
/// energy drift).
fn four_bar_run<S>(solver: &S, mut step: impl FnMut(&S, f64, &mut FourBarState) -> f64) -> (f64, f64)
where
    S: Solver<{ four_bar::NQ }, { four_bar::NU }, { four_bar::NC }, { four_bar::NI }, { four_bar::NP }>,
{
    let mut y = four_bar_start();
    let e0 = solver.energy(&y).unwrap();
    let free = SVector::from_element(true);
    let (mut t, mut worst) = (0.0, 0.0f64);
    while t < 3.0 {
        t = step(solver, t, &mut y);
        project_positions(
            solver,
            &mut y.q,
            &free,
            Weighting::Euclidean,
            &NewtonOptions::default(),
        )
        .unwrap();
        project_velocities(solver, &mut y, &free, Weighting::Euclidean).unwrap();
        worst = worst.max((solver.energy(&y).unwrap() - e0).abs() / e0.abs().max(1.0));
    }
    (y.q[0], worst)
}

/// The Rosenbrock–W integrator on a loop mechanism, on the solver's exact
/// Jacobian and on differences of a solver without one, against
/// Dormand–Prince at rtol 1e-11: the crank's angle after 3 s (two turns)
/// and the energy, which the L-stable method damps only at its error level.
#[test]
fn rosenbrock_follows_the_four_bar_on_either_jacobian() {
    let tight = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..AdaptiveOptions::default()
    };
    let mut dp = Adaptive::new(Embedded::DormandPrince, tight);
    let (want, _) = four_bar_run(&four_bar::Solver, |s, t, y| {
        let t = dp.step(s, t, y, 3.0, &mut no_inputs).unwrap();
        dp.state_changed();
        t
    });
    let options = AdaptiveOptions {
        rtol: 1e-8,
        atol: 1e-10,
        ..AdaptiveOptions::default()
    };
    let mut exact = Rosenbrock::new(options);
    let (angle, drift) = four_bar_run(&crate::four_bar_jacobian::Solver, |s, t, y| {
        exact.step(s, t, y, 3.0, &mut no_inputs).unwrap()
    });
    let mut differenced = Rosenbrock::new(options);
    let (angle_fd, drift_fd) = four_bar_run(&four_bar::Solver, |s, t, y| {
        differenced.step(s, t, y, 3.0, &mut no_inputs).unwrap()
    });
    eprintln!(
        "four-bar 3 s: exact Jacobian {} steps, {} Jacobians, angle error {:.1e}, energy {drift:.1e}; \
         differences {} steps, angle error {:.1e}, energy {drift_fd:.1e}",
        exact.stats.accepted,
        exact.jacobians,
        (angle - want).abs(),
        differenced.stats.accepted,
        (angle_fd - want).abs()
    );
    assert_eq!(exact.differenced, 0);
    assert_eq!(differenced.differenced, differenced.jacobians);
    // rtol 1e-8 per step over ~5e3 steps: measured 5.0e-8 rad and 5.2e-9
    // of the energy on both Jacobians; 1e-5 and 1e-6 allow for another
    // platform's rounding of the step sequence.
    for (a, e) in [(angle, drift), (angle_fd, drift_fd)] {
        assert!((a - want).abs() < 1e-5, "angle {a} vs {want}");
        assert!(e < 1e-6, "energy drift {e:e}");
    }
}

#[test]
fn rosenbrock_steps_do_not_allocate() {
    let solver = crate::four_bar_jacobian::Solver;
    let mut y = four_bar_start();
    let mut integrator = Box::new(Rosenbrock::new(AdaptiveOptions::default()));
    let n = allocations_in(|| {
        let mut t = 0.0;
        for _ in 0..10 {
            t = integrator.step(&solver, t, &mut y, 1.0, &mut no_inputs).unwrap();
        }
    });
    assert!(integrator.jacobians > 0 && integrator.stats.accepted == 10);
    assert_eq!(n, 0, "{n} heap allocations");
}
