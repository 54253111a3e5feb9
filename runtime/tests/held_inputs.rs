//! Inputs a controller changes between integrator steps, and the step cap
//! of a whole run.

mod common;

use common::{Oscillator, PushedMass, no_inputs};
use flexloop_runtime::driver::{Columns, Integrator, Options, Projection, SimError, SimErrorKind, simulate};
use flexloop_runtime::{Adaptive, AdaptiveOptions, Embedded, Inputs, State, StepError};
use nalgebra::{SVector, Vector1};

#[test]
fn a_held_input_changed_between_steps_is_used_at_once() {
    // F = +1 on [0, 1), then −1 on [1, 2), set by the caller between calls
    // as a controller does. From rest: x(1) = 0.5, v(1) = 1, x(2) = 1,
    // v(2) = 0. The motion is quadratic in t on each interval, which
    // Dormand–Prince (order 5) integrates exactly: what remains is
    // round-off, ~1e-16 per step. A first stage reused from before the
    // change (first same as last) made it 1e-8 with 18 rejections.
    let options = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..AdaptiveOptions::default()
    };
    let mut a = Adaptive::new(Embedded::DormandPrince, options);
    let mut y = State::<1, 1>::zeros();
    let (mut t, mut force) = (0.0, 1.0);
    for t_stop in [1.0, 2.0] {
        while t < t_stop {
            let mut inputs = |_: f64, _: &State<1, 1>| Inputs {
                loads: Vector1::new(force),
                prescribed: SVector::zeros(),
            };
            t = a.step(&PushedMass, t, &mut y, t_stop, &mut inputs).unwrap();
        }
        force = -1.0;
    }
    assert!((y.q[0] - 1.0).abs() < 1e-13, "x(2) = {}", y.q[0]);
    assert!(y.u[0].abs() < 1e-13, "v(2) = {}", y.u[0]);
    assert_eq!(a.stats.rejected, 0);
}

/// The oscillator at ω = 2 for 10 s at rtol 1e-10, sampled every second,
/// with `max_steps` accepted steps allowed between two samples.
fn capped_oscillator_run(max_steps: u64) -> Result<u64, SimError> {
    let options = Options {
        t_start: 0.0,
        t_end: 10.0,
        output_interval: 1.0,
        integrator: Integrator::DormandPrince(AdaptiveOptions {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps,
            ..AdaptiveOptions::default()
        }),
        projection: Projection {
            every: 0,
            ..Projection::default()
        },
    };
    let y0 = State {
        q: Vector1::new(1.0),
        u: Vector1::new(0.0),
    };
    let mut out = Vec::new();
    let run = simulate(
        &Oscillator { omega: 2.0 },
        y0,
        no_inputs(),
        &options,
        &Columns::numbered(1, 1, 0, 0),
        &mut out,
        |_| {},
    )?;
    Ok(run.summary.stats.accepted)
}

#[test]
fn the_step_cap_bounds_each_sample_interval_not_the_run() {
    // Uncapped, the run takes hundreds of steps, ~a tenth of them per
    // one-second sample interval.
    let total = capped_oscillator_run(u64::MAX).unwrap();
    assert!(total > 200, "{total} steps");
    // A cap of a fifth of the total between samples lets it finish…
    assert_eq!(capped_oscillator_run(total / 5).unwrap(), total);
    // …and one of 20 stops it, with a typed error before the end.
    let err = capped_oscillator_run(20).unwrap_err();
    assert!(
        matches!(
            err.kind,
            SimErrorKind::Step(StepError::TooManySteps { steps: 20 })
        ),
        "{err}"
    );
    assert!(err.time < 10.0);
}
