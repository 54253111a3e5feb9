//! Options that cannot work are refused with a typed error, never run
//! forever.

mod common;

use common::PushedMass;
use flexloop_runtime::driver::{Columns, Integrator, Options, SimErrorKind, simulate};
use flexloop_runtime::{Adaptive, AdaptiveOptions, Embedded, Inputs, NewtonOptions, State, StepError};
use nalgebra::{SVector, Vector1};

fn with(change: impl Fn(&mut AdaptiveOptions)) -> AdaptiveOptions {
    let mut o = AdaptiveOptions::default();
    change(&mut o);
    o
}

#[test]
fn adaptive_options_that_cannot_control_the_step_are_refused() {
    assert_eq!(AdaptiveOptions::default().check(), Ok(()));
    // rtol = 0 alone is a pure absolute control: valid.
    assert_eq!(with(|o| o.rtol = 0.0).check(), Ok(()));
    let bad = [
        // 0/0 error norms once neither accepted nor shrank the step: a hang.
        with(|o| (o.rtol, o.atol) = (0.0, 0.0)),
        with(|o| o.rtol = f64::NAN),
        with(|o| o.atol = -1.0),
        with(|o| o.h_min = 0.0),
        with(|o| o.h_max = 1e-15),
        with(|o| o.safety = 0.0),
        with(|o| o.factor_max = 1.0),
        with(|o| o.factor_min = 0.0),
    ];
    for options in bad {
        assert!(options.check().is_err(), "{options:?}");
        let mut a = Adaptive::new(Embedded::DormandPrince, options);
        let mut y = State::<1, 1>::zeros();
        let mut inputs = |_: f64, _: &State<1, 1>| Inputs {
            loads: Vector1::new(1.0),
            prescribed: SVector::zeros(),
        };
        let r = a.step(&PushedMass, 0.0, &mut y, 1.0, &mut inputs);
        assert!(
            matches!(r, Err(StepError::InvalidOptions(_))),
            "{options:?}: {r:?}"
        );
        assert_eq!(a.stats.evaluations, 0, "refused before any evaluation");
    }
}

#[test]
fn a_run_with_options_that_cannot_work_stops_before_its_first_row() {
    let bad = [
        Options {
            integrator: Integrator::DormandPrince(with(|o| (o.rtol, o.atol) = (0.0, 0.0))),
            ..Options::default()
        },
        Options {
            projection: flexloop_runtime::driver::Projection {
                newton: NewtonOptions {
                    tolerance: 0.0,
                    max_iterations: 10,
                },
                ..Default::default()
            },
            ..Options::default()
        },
    ];
    for options in bad {
        let mut out = Vec::new();
        let r = simulate(
            &PushedMass,
            State::<1, 1>::zeros(),
            |_, _| Inputs {
                loads: Vector1::new(1.0),
                prescribed: SVector::zeros(),
            },
            &options,
            &Columns::numbered(1, 1, 0, 0),
            &mut out,
            |_| (),
        );
        let e = r.expect_err("refused");
        assert!(matches!(e.kind, SimErrorKind::InvalidOptions(_)), "{e}");
        assert!(out.is_empty(), "nothing written");
    }
}
