//! The quasi-static start against its closed form on a joint with one mode
//! in efficient-style speeds, and what it changes for a stiff run.

mod common;

use common::Flexed;
use flexloop_runtime::{Inputs, NewtonOptions, State, relax};
use nalgebra::Vector2;

const NEWTON: NewtonOptions = NewtonOptions {
    tolerance: 1e-12,
    max_iterations: 20,
};

fn flexed() -> Flexed {
    Flexed {
        omega: 1.0,
        eps: 50.0,
        k: 1e6,
        c: 300.0,
        g: 0.4,
    }
}

#[test]
fn the_relaxed_mode_sits_at_its_closed_form_deflection_and_rests() {
    let s = flexed();
    let mut y = State {
        q: Vector2::new(0.8, 0.0),
        u: Vector2::new(0.3, 0.0),
    };
    let done = relax(&s, &mut y, &Inputs::zeros(), &NEWTON).unwrap();
    let b = s.relaxed(0.8);
    eprintln!("relaxed b = {:e} (closed form {b:e}), {done:?}", y.q[1]);
    // Linear in b: Newton on a differenced Jacobian (relative error ~1e-8)
    // converges to rounding in three steps; 1e-12 of b is that rounding.
    assert!((y.q[1] - b).abs() <= 1e-12 * b.abs(), "{} vs {b}", y.q[1]);
    // The mode at rest: ḃ = σ − g u = 0, and the joint untouched.
    assert!((y.u[1] - s.g * 0.3).abs() < 1e-15);
    assert_eq!((y.q[0], y.u[0]), (0.8, 0.3));
    assert!(done.residual < 1e-6, "σ̇ = {:e}", done.residual);
    assert!(done.iterations <= 4 && done.closures == 0, "{done:?}");
}

#[test]
fn a_mechanism_without_modes_is_left_as_it_is() {
    let s = common::Oscillator { omega: 2.0 };
    let mut y = State {
        q: nalgebra::Vector1::new(0.5),
        u: nalgebra::Vector1::new(-1.0),
    };
    let before = y;
    let done = relax(&s, &mut y, &Inputs::zeros(), &NEWTON).unwrap();
    assert_eq!(y, before);
    assert_eq!(done.evaluations, 0);
}
