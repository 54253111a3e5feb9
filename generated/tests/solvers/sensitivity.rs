//! Rounding noise of the recursion down a chain of flexible bodies: how far
//! U̇ moves under a 1-ulp change of one coordinate, generated against the
//! dense reference, on multiloop_8 (eight 4-mode links in series, each
//! link's articulated inertia with its modes free ~1e-4 of its rigid one).
//! The exact change is ~1e-16 relative; what shows is each solver's noise.

use flexloop_generated::multiloop_8 as m;
use flexloop_runtime::{Inputs, Solver};
use nalgebra::DVector;

#[test]
fn the_recursion_is_no_noisier_than_the_dense_reference_on_multiloop_8() {
    let fixed = crate::common::reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>(
        "mechanisms/multiloop_8.toml",
    );
    let r = fixed.reference();
    let (state, inputs) = (m::INITIAL, Inputs::zeros());
    let generated = |q: &[f64]| {
        let mut s = state;
        s.q.as_mut_slice().copy_from_slice(q);
        DVector::from_column_slice(m::Solver.derivatives(&s, &inputs).unwrap().rate.u.as_slice())
    };
    let reference = |q: &[f64]| {
        let s = flexloop_reference::State {
            q: DVector::from_column_slice(q),
            u: DVector::from_column_slice(state.u.as_slice()),
        };
        r.evaluate(&s, &[], &[]).unwrap().udot
    };
    let q0 = state.q.as_slice().to_vec();
    let (g0, r0) = (generated(&q0), reference(&q0));
    let (mut noise_g, mut noise_r) = (0.0f64, 0.0f64);
    for i in 0..q0.len() {
        let mut q = q0.clone();
        q[i] = f64::from_bits(q[i].to_bits() + 1);
        noise_g = noise_g.max((generated(&q) - &g0).norm() / g0.norm());
        noise_r = noise_r.max((reference(&q) - &r0).norm() / r0.norm());
    }
    eprintln!("multiloop_8, 1 ulp of q: U̇ moves {noise_g:.1e} (generated), {noise_r:.1e} (reference)");
    // Measured: 3.7e-13 and 4.4e-12. The issue asked for the generated
    // within 10× of the reference; the first round's generator, which
    // emitted text directly, was ~1000× noisier (1e-8 against 1e-11).
    assert!(noise_g <= 10.0 * noise_r, "{noise_g:e} against {noise_r:e}");
    assert!(noise_g < 1e-11);
}
