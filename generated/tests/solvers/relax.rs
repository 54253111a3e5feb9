//! The quasi-static start on a compiled flexible loop mechanism: the
//! reference formulation finds the relaxed modes at rest, and the relaxed
//! whirl rides along with its deflection where the undeformed release
//! rings.

use crate::common::reference;
use flexloop_generated::whirling_chain_4 as m;
use flexloop_runtime::{
    Adaptive, AdaptiveOptions, Embedded, Inputs, NewtonOptions, Solver, State, Weighting, assemble, relax,
};
use nalgebra::SVector;

const NEWTON: NewtonOptions = NewtonOptions {
    tolerance: 1e-12,
    max_iterations: 50,
};

type Start = State<{ m::NQ }, { m::NU }>;

fn modal_accelerations<S: Solver<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>>(
    s: &S,
    y: &Start,
) -> f64 {
    let d = s.derivatives(y, &Inputs::zeros()).unwrap();
    (0..m::NU)
        .filter(|&k| !m::JOINT_SPEEDS[k])
        .map(|k| d.rate.u[k].abs())
        .fold(0.0, f64::max)
}

/// The largest change of a modal coordinate over `span` s of a tight
/// Dormand–Prince run (with the loop projected after every step).
fn modal_excursion(y0: &Start, span: f64) -> f64 {
    let options = AdaptiveOptions {
        rtol: 1e-9,
        atol: 1e-11,
        ..AdaptiveOptions::default()
    };
    let mut dp = Adaptive::new(Embedded::DormandPrince, options);
    let (mut t, mut y, mut most) = (0.0, *y0, 0.0_f64);
    let mut free = SVector::<bool, { m::NU }>::repeat(true);
    free.iter_mut().zip(m::JOINT_SPEEDS).for_each(|(f, j)| *f = j);
    while t < span {
        t = dp
            .step(&m::Solver, t, &mut y, span, &mut |_, _| Inputs::zeros())
            .unwrap();
        assemble(&m::Solver, &mut y, &free, Weighting::Euclidean, &NEWTON).unwrap();
        dp.state_changed();
        let moved = (0..m::NQ)
            .filter(|&i| !m::JOINT_COORDINATES[i])
            .map(|i| (y.q[i] - y0.q[i]).abs());
        most = moved.fold(most, f64::max);
    }
    most
}

#[test]
fn a_relaxed_whirl_rides_along_with_its_deflection() {
    let mut released = m::INITIAL;
    let mut free = SVector::<bool, { m::NU }>::repeat(true);
    free.iter_mut().zip(m::JOINT_SPEEDS).for_each(|(f, j)| *f = j);
    assemble(&m::Solver, &mut released, &free, Weighting::Euclidean, &NEWTON).unwrap();
    let mut relaxed = released;
    let done = relax(&m::Solver, &mut relaxed, &Inputs::zeros(), &NEWTON).unwrap();
    let deflection = (0..m::NQ)
        .filter(|&i| !m::JOINT_COORDINATES[i])
        .map(|i| relaxed.q[i].abs())
        .fold(0.0, f64::max);
    // The oracle: the dense reference formulation's modal accelerations.
    let r = reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
        "mechanisms/whirling_chain_4.toml",
    );
    let (before, after) = (
        modal_accelerations(&r, &released),
        modal_accelerations(&r, &relaxed),
    );
    // The whirl rides along: over 20 ms (≥ 2 periods of the first mode,
    // 26 of the last) the modes stay where they are, while released
    // undeformed they swing through the deflection and back.
    let (swing, ride) = (modal_excursion(&released, 0.02), modal_excursion(&relaxed, 0.02));
    eprintln!(
        "whirling_chain_4 relaxed: {done:?}; largest modal coordinate {deflection:.3e}; reference's modal \
         accelerations {before:.2e} released, {after:.2e} relaxed; modal excursion over 20 ms {swing:.2e} \
         released, {ride:.2e} relaxed"
    );
    // The generated solver converged to 2e-10 (`done.residual`); the
    // reference agrees to its 1e-12 relative difference from the
    // generated one on an acceleration scale of ~1e2: 1e-8 of `before`.
    assert!(done.residual < 1e-8 * before, "{:e}", done.residual);
    assert!(after < 1e-8 * before, "{after:e} against {before:e}");
    // Released, a step load: the modes swing through twice the deflection
    // (measured 2.0×). Relaxed they move by 0.37 % of it (measured): the
    // bow's whirl is not exactly steady, its closure load turning with it.
    assert!(swing > deflection, "{swing:e} against {deflection:e}");
    assert!(ride < 1e-2 * deflection, "{ride:e} against {deflection:e}");
}
