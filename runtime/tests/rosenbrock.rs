//! The Rosenbrock–W integrator against closed forms: a stiff damped
//! oscillator (slow and fast modes 1e8 apart) in far fewer steps than the
//! explicit pair needs, errors proportional to the tolerance, the order-3
//! accuracy on a smooth oscillation, and the solver's own Jacobian used
//! when it has one.

mod common;

use common::{Damped, Oscillator, no_inputs};
use flexloop_runtime::{Adaptive, AdaptiveOptions, Embedded, Rosenbrock, Solver, State};
use nalgebra::Vector1;

fn start() -> State<1, 1> {
    State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    }
}

fn options(rtol: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol,
        atol: rtol * 1e-2,
        ..AdaptiveOptions::default()
    }
}

/// Steps `y` from t = 0 to `t_end` with `r`.
fn advance<S: Solver<N, N, 0, 0, 0>, const N: usize>(
    r: &mut Rosenbrock<N, N, 0, 0>,
    s: &S,
    y: &mut State<N, N>,
    t_end: f64,
) {
    let mut t = 0.0;
    while t < t_end {
        t = r.step(s, t, y, t_end, &mut no_inputs()).unwrap();
    }
}

/// Integrates to `t_end`; (final state, accepted steps, Jacobians, by differences).
fn run<S: Solver<1, 1, 0, 0, 0>>(s: &S, rtol: f64, t_end: f64) -> (State<1, 1>, u64, u64, u64) {
    let mut r = Rosenbrock::<1, 1, 0, 0>::new(options(rtol));
    let mut y = start();
    advance(&mut r, s, &mut y, t_end);
    (y, r.stats.accepted, r.jacobians, r.differenced)
}

fn error(y: &State<1, 1>, want: &State<1, 1>) -> f64 {
    (y.q[0] - want.q[0]).abs().max((y.u[0] - want.u[0]).abs())
}

#[test]
fn a_stiff_damped_oscillator_takes_few_steps_and_meets_its_tolerance() {
    // λ ≈ −1e-4 and −1e4: the explicit pair is held to h < 3.3/1e4 by
    // stability over the whole slow decay; the L-stable method is not.
    let s = Damped {
        omega: 1.0,
        c: 1e4,
        exact: false,
    };
    let t_end = 100.0;
    let want = s.exact(t_end);
    let (y, steps, jacobians, differenced) = run(&s, 1e-8, t_end);
    // The local errors are held to rtol; over 100 s of decay they add up
    // to a few times it.
    assert!(error(&y, &want) < 1e-7, "{:e}", error(&y, &want));
    assert!(steps < 400, "{steps} steps");
    assert_eq!(jacobians, differenced, "no Jacobian of its own: differences");
    let mut a = Adaptive::<1, 1, 0, 0>::new(Embedded::DormandPrince, options(1e-8));
    let (mut t, mut y) = (0.0, start());
    while t < t_end {
        t = a.step(&s, t, &mut y, t_end, &mut no_inputs()).unwrap();
    }
    eprintln!(
        "stiff decay: Rosenbrock {steps} steps ({jacobians} Jacobians), error {:.1e}; Dormand–Prince {}",
        error(&y, &want),
        a.stats.accepted
    );
    assert!(
        a.stats.accepted > 100 * steps,
        "{} against {steps}",
        a.stats.accepted
    );
    assert!(error(&y, &want) < 1e-7);
}

#[test]
fn errors_shrink_with_the_tolerance_at_order_three() {
    // A smooth oscillation: the error control keeps the global error near
    // proportional to rtol (local error ∝ h⁴ per step, h ∝ rtol^(1/3)).
    let s = Oscillator { omega: 2.0 };
    let t_end: f64 = 10.0;
    let want = State {
        q: Vector1::new((2.0 * t_end).cos()),
        u: Vector1::new(-2.0 * (2.0 * t_end).sin()),
    };
    let errors: Vec<f64> = [1e-5, 1e-7, 1e-9]
        .iter()
        .map(|&rtol| error(&run(&s, rtol, t_end).0, &want))
        .collect();
    for (e, rtol) in errors.iter().zip([1e-5, 1e-7, 1e-9]) {
        assert!(*e < 1e3 * rtol, "rtol {rtol:e}: error {e:e}");
    }
    eprintln!("oscillation: errors {errors:?} at rtol 1e-5, 1e-7, 1e-9");
    assert!(
        errors[0] > 30.0 * errors[1] && errors[1] > 30.0 * errors[2],
        "{errors:?}"
    );
    // Steps grow like rtol^(-1/3): 10⁴× tighter is ~21.5× the steps.
    let (s5, s9) = (run(&s, 1e-5, t_end).1, run(&s, 1e-9, t_end).1);
    let ratio = s9 as f64 / s5 as f64;
    eprintln!("oscillation: {s5} steps at rtol 1e-5, {s9} at 1e-9");
    assert!((10.0..40.0).contains(&ratio), "steps {s5} → {s9}");
}

#[test]
fn the_solvers_own_jacobian_is_used_when_it_has_one() {
    let s = Damped {
        omega: 1.0,
        c: 1e4,
        exact: true,
    };
    let (y, _, jacobians, differenced) = run(&s, 1e-8, 100.0);
    assert!(jacobians > 0 && differenced == 0);
    assert!(error(&y, &s.exact(100.0)) < 1e-7);
}

/// Error control on the joint coordinates alone: a joint (a = cos t) with
/// an undamped mode ringing at 318 Hz that does not act on it. Watching
/// every component, the steps resolve the ringing; watching the joint,
/// they follow the joint's motion, which keeps its tolerance, while the
/// L-stable method damps the unwatched ringing.
#[test]
fn watching_the_joints_steps_over_a_mode_that_rings_apart() {
    use common::Flexed;
    use flexloop_runtime::ErrorScope;
    let s = Flexed {
        omega: 1.0,
        eps: 0.0,
        k: 4e6,
        c: 0.0,
        g: 0.4,
    };
    let t_end = 3.0;
    let run = |scope: ErrorScope| {
        let mut r = Rosenbrock::<2, 2, 0, 0>::new(options(1e-6));
        r.scope = scope;
        let mut y = State {
            q: nalgebra::Vector2::new(1.0, 1e-3),
            u: nalgebra::Vector2::new(0.0, 0.0),
        };
        advance(&mut r, &s, &mut y, t_end);
        let error = (y.q[0] - t_end.cos()).abs().max((y.u[0] + t_end.sin()).abs());
        (error, r.stats.accepted, y.q[1].abs())
    };
    let (all_error, all_steps, all_mode) = run(ErrorScope::All);
    let (error, steps, mode) = run(ErrorScope::Joints);
    eprintln!(
        "ringing apart, 3 s: all watched {all_steps} steps, joint error {all_error:.1e}, |b| {all_mode:.1e}; \
         joints watched {steps} steps, joint error {error:.1e}, |b| {mode:.1e}"
    );
    // Resolving 318 Hz for 3 s at rtol 1e-6 takes ~1e5 steps; the joint's
    // own motion a few hundred.
    assert!(all_steps > 20 * steps, "{all_steps} against {steps}");
    // Local errors held to rtol 1e-6 over the joint's steps, adding up to a
    // few times it (measured 2.1e-6 watching the joint); 2e-5 allows for
    // another platform's step sequence.
    assert!(error < 2e-5 && all_error < 2e-5, "{error:e}, {all_error:e}");
    // Unwatched, the ringing is damped (|R(hλ)| ≪ 1 at these steps).
    assert!(mode < 1e-6, "{mode:e}");
}

/// The secant test refreshes the Jacobian only when it has gone stale: a
/// linear system (stiff decay) keeps one per 100 steps, while a circular
/// Kepler orbit, whose Jacobian turns with the position, gets fresh ones
/// along the way and follows its closed form.
#[test]
fn the_secant_test_refreshes_a_jacobian_that_has_turned() {
    let linear = Damped {
        omega: 1.0,
        c: 1e4,
        exact: false,
    };
    let (_, steps, jacobians, _) = run(&linear, 1e-8, 100.0);
    eprintln!("stiff decay: {steps} steps, {jacobians} Jacobians");
    // f is linear: a differenced Jacobian predicts every change to ~1e-8,
    // far inside 30 %; the cap (100 steps) and rejections rebuild it.
    assert!(jacobians <= steps / 100 + 4, "{jacobians} for {steps} steps");

    let kepler = common::Kepler;
    let t_end = 2.0 * core::f64::consts::PI;
    let mut r = Rosenbrock::<2, 2, 0, 0>::new(options(1e-8));
    let mut y = common::Kepler::exact(0.0);
    advance(&mut r, &kepler, &mut y, t_end);
    let want = common::Kepler::exact(t_end);
    let e = (y.q - want.q).amax().max((y.u - want.u).amax());
    eprintln!(
        "Kepler orbit: {} steps, {} Jacobians, error {e:.1e}",
        r.stats.accepted, r.jacobians
    );
    // One orbit turns the Jacobian through 360°: the test rebuilds it
    // every ~27 steps (measured: 60 for 1 592), where the cap alone would
    // give 16.
    assert!(
        r.jacobians > r.stats.accepted / 100 + 4,
        "{} Jacobians for {} steps",
        r.jacobians,
        r.stats.accepted
    );
    // rtol 1e-8 per step over one orbit: measured 5.5e-8; 1e-6 allows for
    // another platform's step sequence.
    assert!(e < 1e-6, "{e:e}");
}
