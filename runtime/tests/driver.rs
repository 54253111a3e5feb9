//! The simulation driver: sampling, projection, drift records, and errors
//! that name the time and keep every row written before them.

mod common;

use common::{Circle, Oscillator, TwoCircles, no_inputs};
use flexloop_runtime::driver::{Columns, Integrator, Options, Projection, SimErrorKind, simulate};
use flexloop_runtime::{
    AdaptiveOptions, Constraints, Derivatives, Inputs, NewtonOptions, Solver, SolverError, State, Weighting,
};
use nalgebra::{SMatrix, SVector, Vector1, Vector2};

fn options(t_end: f64, integrator: Integrator, every: u32) -> Options {
    Options {
        t_start: 0.0,
        t_end,
        output_interval: 0.1,
        integrator,
        projection: Projection {
            every,
            newton: NewtonOptions::default(),
            weighting: Weighting::Euclidean,
            ..Projection::default()
        },
    }
}

fn rows(csv: &[u8]) -> Vec<Vec<f64>> {
    let text = String::from_utf8(csv.to_vec()).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn samples_at_the_interval_and_tracks_energy() {
    let tol = 1e-10;
    let opts = options(
        10.0,
        Integrator::DormandPrince(AdaptiveOptions {
            rtol: tol,
            atol: tol,
            ..Default::default()
        }),
        0,
    );
    let mut out = Vec::new();
    let osc = Oscillator { omega: 3.0 };
    let y0 = State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    };
    let summary = simulate(
        &osc,
        y0,
        no_inputs(),
        &opts,
        &Columns::numbered(1, 1, 0, 0),
        &mut out,
        |_| {},
    )
    .unwrap()
    .summary;
    let rows = rows(&out);
    assert_eq!(rows.len(), 101);
    assert_eq!(summary.samples, 101);
    for r in &rows {
        // Global error of a 1e-10 run over 10 s, well inside 1e-7.
        assert!((r[1] - (3.0 * r[0]).cos()).abs() < 1e-7, "t = {}", r[0]);
        assert!(
            (r[0] * 10.0 - (r[0] * 10.0).round()).abs() < 1e-12,
            "sample times are exact multiples"
        );
    }
    assert!(summary.max_energy_drift < 1e-7 * summary.energy_start);
    assert!(summary.stats.accepted > 0 && summary.stats.evaluations >= 7 * summary.stats.accepted / 2);
}

#[test]
fn projection_holds_the_constraint_at_its_tolerance() {
    // A Cartesian pendulum integrated with a loose tolerance drifts off its
    // circle; projecting every step holds it there.
    let circle = Circle {
        radius: 1.0,
        second_circle: false,
        gravity: 9.81,
    };
    let y0 = State {
        q: Vector2::new(1.0, 0.0),
        u: Vector2::new(0.0, 0.0),
    };
    let loose = AdaptiveOptions {
        rtol: 1e-4,
        atol: 1e-4,
        ..Default::default()
    };
    let run = |every| {
        let mut out = Vec::new();
        let opts = options(5.0, Integrator::KuttaMerson(loose), every);
        simulate(
            &circle,
            y0,
            no_inputs(),
            &opts,
            &Columns::numbered(2, 2, 1, 0),
            &mut out,
            |_| {},
        )
        .unwrap()
        .summary
    };
    let free = run(0);
    let projected = run(1);
    assert!(free.max_position_drift > 1e-6, "{}", free.max_position_drift);
    assert!(
        projected.max_position_drift <= 1e-12,
        "{}",
        projected.max_position_drift
    );
    assert!(
        projected.max_velocity_drift <= 1e-12,
        "{}",
        projected.max_velocity_drift
    );
    assert!(projected.projections > 0);
    // RK4 with fixed steps, projected every 5 steps, too.
    let mut out = Vec::new();
    let opts = options(2.0, Integrator::Rk4 { step: 1e-3 }, 5);
    let s = simulate(
        &circle,
        y0,
        no_inputs(),
        &opts,
        &Columns::numbered(2, 2, 1, 0),
        &mut out,
        |_| {},
    )
    .unwrap()
    .summary;
    assert_eq!(s.stats.accepted, 2000);
    assert!(s.max_position_drift < 1e-9);
}

/// The oscillator, failing once q drops below `floor`.
struct Breaks {
    inner: Oscillator,
    floor: f64,
}

impl Solver<1, 1, 0, 0, 0> for Breaks {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, s: &State<1, 1>, i: &Inputs<0, 0>) -> Result<Derivatives<1, 1, 0, 0>, SolverError> {
        if s.q[0] < self.floor {
            Err(SolverError::ZeroQuaternion)
        } else {
            self.inner.derivatives(s, i)
        }
    }
    fn rate_matrix(&self, q: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, SolverError> {
        self.inner.rate_matrix(q)
    }
    fn constraints(&self, q: &SVector<f64, 1>) -> Result<Constraints<0, 1>, SolverError> {
        self.inner.constraints(q)
    }
    fn energy(&self, s: &State<1, 1>) -> Result<f64, SolverError> {
        self.inner.energy(s)
    }
}

#[test]
fn a_failure_names_its_time_and_keeps_the_rows_before_it() {
    // cos t reaches 0.5 at t = π/3: the run must stop there.
    let solver = Breaks {
        inner: Oscillator { omega: 1.0 },
        floor: 0.5,
    };
    let y0 = State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    };
    let mut out = Vec::new();
    let opts = options(5.0, Integrator::Rk4 { step: 0.01 }, 0);
    let err = simulate(
        &solver,
        y0,
        no_inputs(),
        &opts,
        &Columns::numbered(1, 1, 0, 0),
        &mut out,
        |_| {},
    )
    .unwrap_err();
    assert_eq!(
        err.kind,
        SimErrorKind::Step(flexloop_runtime::StepError::Solver(SolverError::ZeroQuaternion))
    );
    assert!(
        (err.time - std::f64::consts::FRAC_PI_3).abs() < 0.02,
        "{}",
        err.time
    );
    assert!(err.to_string().starts_with(&format!("at t = {} s", err.time)));
    let rows = rows(&out);
    assert_eq!(rows.len(), 11, "samples at 0, 0.1, …, 1.0 were written");
    // A Newton failure: the two circles have no common point.
    let two = TwoCircles(Circle {
        radius: 1.0,
        second_circle: true,
        gravity: 0.0,
    });
    let _ = two.constraints(&Vector2::new(1.0, 0.0));
    let mut out = Vec::new();
    let opts = options(1.0, Integrator::Rk4 { step: 0.01 }, 1);
    let err = simulate(
        &StillTwoCircles(two),
        State {
            q: Vector2::new(1.0, 0.0),
            u: Vector2::zeros(),
        },
        no_inputs(),
        &opts,
        &Columns::numbered(2, 2, 2, 0),
        &mut out,
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err.kind, SimErrorKind::NewtonFailed { .. }), "{err}");
    assert_eq!(rows_len(&out), 1);
    // Invalid options are errors too, not hangs.
    let bad = options(1.0, Integrator::Rk4 { step: 0.0 }, 0);
    let err = simulate(
        &Oscillator { omega: 1.0 },
        y0,
        no_inputs(),
        &bad,
        &Columns::default(),
        &mut Vec::new(),
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err.kind, SimErrorKind::InvalidOptions(_)));
}

fn rows_len(csv: &[u8]) -> usize {
    rows(csv).len()
}

/// Two circles with trivial dynamics (the particle stays put), so that only
/// the projection can fail.
struct StillTwoCircles(TwoCircles);

impl Solver<2, 2, 2, 0, 0> for StillTwoCircles {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, _: &State<2, 2>, _: &Inputs<0, 0>) -> Result<Derivatives<2, 2, 2, 0>, SolverError> {
        Ok(Derivatives {
            rate: State::zeros(),
            lambda: SVector::zeros(),
            prescribed_loads: SVector::zeros(),
            rank: 0,
        })
    }
    fn rate_matrix(&self, q: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, SolverError> {
        self.0.rate_matrix(q)
    }
    fn constraints(&self, q: &SVector<f64, 2>) -> Result<Constraints<2, 2>, SolverError> {
        self.0.constraints(q)
    }
    fn energy(&self, _: &State<2, 2>) -> Result<f64, SolverError> {
        Ok(0.0)
    }
}

#[test]
fn an_observer_can_end_the_run_and_the_final_state_is_returned() {
    // The oscillator q = cos 3t from (1, 0): stop at the first sample past
    // the first zero crossing, t = π/6 ≈ 0.524, i.e. the sample at 0.6.
    let osc = Oscillator { omega: 3.0 };
    let y0 = State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    };
    let tight = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-11,
        ..Default::default()
    };
    let opts = options(10.0, Integrator::DormandPrince(tight), 0);
    let mut out = Vec::new();
    let stop_below_zero = |s: &flexloop_runtime::driver::Sample<'_, 1, 1, 0, 0>| {
        if s.state.q[0] < 0.0 {
            core::ops::ControlFlow::Break(())
        } else {
            core::ops::ControlFlow::Continue(())
        }
    };
    let columns = Columns::numbered(1, 1, 0, 0);
    let run = simulate(&osc, y0, no_inputs(), &opts, &columns, &mut out, stop_below_zero).unwrap();
    assert!(run.stopped_by_observer);
    assert!((run.t - 0.6).abs() < 1e-12, "{}", run.t);
    assert_eq!(run.summary.samples, 7, "0, 0.1, …, 0.6");
    // The state returned is the state at that sample: cos(1.8), −3 sin(1.8)
    // to the integration's accuracy (rtol 1e-11 over 0.6 s; 1e-9 is slack).
    assert!((run.state.q[0] - 1.8_f64.cos()).abs() < 1e-9);
    assert!((run.state.u[0] + 3.0 * 1.8_f64.sin()).abs() < 1e-9);
    let last = rows(&out).pop().unwrap();
    assert_eq!(
        (last[0], last[1], last[2]),
        (run.t, run.state.q[0], run.state.u[0])
    );

    // Run to the end: the returned state is the last row's, and an
    // observer that always says Continue stops nothing.
    let mut out = Vec::new();
    let short = options(0.35, Integrator::DormandPrince(tight), 0);
    let go_on = |_: &flexloop_runtime::driver::Sample<'_, 1, 1, 0, 0>| core::ops::ControlFlow::Continue(());
    let run = simulate(&osc, y0, no_inputs(), &short, &columns, &mut out, go_on).unwrap();
    assert!(!run.stopped_by_observer);
    assert_eq!(run.t, 0.35);
    let last = rows(&out).pop().unwrap();
    assert_eq!(
        (last[0], last[1], last[2]),
        (run.t, run.state.q[0], run.state.u[0])
    );
}
