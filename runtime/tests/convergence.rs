//! Observed orders of accuracy and tolerance-meeting of the integrators.

mod common;

use common::{Kepler, Oscillator, no_inputs};
use flexloop_runtime::{
    Adaptive, AdaptiveOptions, DORMAND_PRINCE, Embedded, KUTTA_MERSON, RK4, Solver, State, Stats, Tableau,
    fixed_step,
};
use nalgebra::Vector1;

fn distance<const N: usize>(a: &State<N, N>, b: &State<N, N>) -> f64 {
    ((a.q - b.q).norm_squared() + (a.u - b.u).norm_squared()).sqrt()
}

fn fixed_error<S: Solver<N, N, 0, 0, 0>, const N: usize>(
    s: &S,
    tab: &Tableau,
    y0: State<N, N>,
    exact: State<N, N>,
    t_end: f64,
    n: usize,
) -> f64 {
    let (mut y, h) = (y0, t_end / n as f64);
    let mut stats = Stats::default();
    for i in 0..n {
        fixed_step(s, tab, i as f64 * h, &mut y, h, &mut no_inputs(), &mut stats).unwrap();
    }
    distance(&y, &exact)
}

/// Order from the errors at n and 2n steps, for the finest pair whose finer
/// error stays above 1e-11 (well clear of round-off).
fn observed_order<S: Solver<N, N, 0, 0, 0>, const N: usize>(
    s: &S,
    tab: &Tableau,
    y0: State<N, N>,
    exact: State<N, N>,
    t_end: f64,
) -> f64 {
    let mut n = 16;
    let mut order = f64::NAN;
    while n <= 1024 {
        let (e1, e2) = (
            fixed_error(s, tab, y0, exact, t_end, n),
            fixed_error(s, tab, y0, exact, t_end, 2 * n),
        );
        if e2 < 1e-11 {
            break;
        }
        order = (e1 / e2).log2();
        n *= 2;
    }
    order
}

#[test]
fn fixed_step_orders_match_theory() {
    let osc = Oscillator { omega: 2.0 };
    let t = 3.0_f64;
    let y0 = State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    };
    let exact = State {
        q: Vector1::new((2.0 * t).cos()),
        u: Vector1::new(-2.0 * (2.0 * t).sin()),
    };
    for (tab, order) in [(RK4, 4.0), (KUTTA_MERSON, 4.0), (DORMAND_PRINCE, 5.0)] {
        let linear = observed_order(&osc, &tab, y0, exact, t);
        // Three orbits: the phase error grows to where the asymptotic
        // regime is reached well above round-off.
        let kepler = observed_order(&Kepler, &tab, Kepler::exact(0.0), Kepler::exact(20.0), 20.0);
        // The bar: within 0.3 of the theoretical order.
        assert!(
            (linear - order).abs() < 0.3,
            "{}: oscillator order {linear}",
            tab.name
        );
        assert!(
            (kepler - order).abs() < 0.3,
            "{}: Kepler order {kepler}",
            tab.name
        );
    }
}

/// Integrates with adaptive steps, measuring each step's true local error
/// (one step of the same size from the exact solution, against the exact
/// solution) in the controller's own weighted norm.
fn run_adaptive<S: Solver<N, N, 0, 0, 0>, const N: usize>(
    solver: &S,
    exact: impl Fn(f64) -> State<N, N>,
    method: Embedded,
    tol: f64,
    t_end: f64,
) -> (State<N, N>, Stats, f64) {
    let tab = method.tableau();
    let opts = AdaptiveOptions {
        rtol: tol,
        atol: tol,
        h_initial: 1e-2,
        ..AdaptiveOptions::default()
    };
    let mut a = Adaptive::new(method, opts);
    let (mut t, mut y) = (0.0, exact(0.0));
    let mut worst: f64 = 0.0;
    while t < t_end {
        let t0 = t;
        t = a.step(solver, t, &mut y, t_end, &mut no_inputs()).unwrap();
        let mut one = exact(t0);
        fixed_step(
            solver,
            &tab,
            t0,
            &mut one,
            t - t0,
            &mut no_inputs(),
            &mut Stats::default(),
        )
        .unwrap();
        let e = exact(t);
        let err = State {
            q: one.q - e.q,
            u: one.u - e.u,
        };
        worst = worst.max(e.error_norm(&one, &err, tol, tol));
    }
    (y, a.stats, worst)
}

#[test]
fn adaptive_methods_meet_the_requested_tolerance() {
    let osc = Oscillator { omega: 1.0 };
    let exact = |t: f64| State {
        q: Vector1::new(t.cos()),
        u: Vector1::new(-t.sin()),
    };
    let t_end = 10.0;
    for method in [Embedded::KuttaMerson, Embedded::DormandPrince] {
        let mut previous = f64::INFINITY;
        for tol in [1e-6, 1e-8, 1e-10] {
            let (y, stats, worst) = run_adaptive(&osc, exact, method, tol, t_end);
            // Error control: each step's true local error stays within the
            // tolerance (Merson's estimate is the third-order formula's error
            // and overestimates; Dormand–Prince estimates the fourth-order
            // error while propagating the fifth, so on the largest steps it
            // may miss by a small factor): at most 2 in the weighted norm.
            assert!(worst <= 2.0, "{method:?} tol {tol:e}: local error {worst} × tol");
            // The unit oscillator's flow is a rotation of (q, u): it preserves
            // error norms, so the global error is at most the sum of the local
            // ones, each ≤ worst · (atol + rtol·|y|) · √2 ≤ worst · 2√2 · tol.
            let global =
                ((y.q - exact(t_end).q).norm_squared() + (y.u - exact(t_end).u).norm_squared()).sqrt();
            let bound = stats.accepted as f64 * worst.max(1.0) * 2.0 * std::f64::consts::SQRT_2 * tol;
            assert!(
                global <= bound,
                "{method:?} tol {tol:e}: global {global:e} > {bound:e}"
            );
            assert!(global < previous / 10.0, "tolerance proportionality");
            previous = global;
        }
        // And the nonlinear Kepler orbit: local errors within the tolerance too.
        for tol in [1e-6, 1e-9] {
            let (_, _, worst) = run_adaptive(&Kepler, Kepler::exact, method, tol, std::f64::consts::TAU);
            assert!(
                worst <= 2.0,
                "{method:?} Kepler tol {tol:e}: local error {worst} × tol"
            );
        }
    }
}

#[test]
fn adaptive_steps_reject_and_shrink_when_the_first_guess_is_too_large() {
    let opts = AdaptiveOptions {
        rtol: 1e-9,
        atol: 1e-9,
        h_initial: 2.0,
        ..AdaptiveOptions::default()
    };
    let mut a = Adaptive::new(Embedded::DormandPrince, opts);
    let mut y = Kepler::exact(0.0);
    a.integrate(&Kepler, 0.0, &mut y, 1.0, &mut no_inputs()).unwrap();
    assert!(a.stats.rejected > 0);
    assert!(distance(&y, &Kepler::exact(1.0)) < 1e-7);
    // A minimum step above what the tolerance needs is an underflow error.
    let opts = AdaptiveOptions {
        rtol: 1e-13,
        atol: 1e-13,
        h_min: 0.5,
        h_initial: 0.6,
        ..AdaptiveOptions::default()
    };
    let mut a = Adaptive::new(Embedded::KuttaMerson, opts);
    let mut y = Kepler::exact(0.0);
    let err = a
        .integrate(&Kepler, 0.0, &mut y, 3.0, &mut no_inputs())
        .unwrap_err();
    assert!(
        matches!(err, flexloop_runtime::StepError::StepSizeUnderflow { .. }),
        "{err:?}"
    );
}
