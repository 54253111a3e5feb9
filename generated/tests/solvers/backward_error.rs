//! The backward-error oracle: the compiled solvers' U̇, λ and prescribed-dof
//! loads substituted into the reference's own equations (M U̇ = f + Hᵀμ,
//! G U̇ = b, Eq. 117), at random states. Independent of conditioning: a
//! backward-stable solver leaves residuals of a few ε relative to the size
//! of the terms however ill-conditioned M or the loops are.

use crate::common::reference;
use flexloop_runtime::Solver;
use flexloop_testkit::Rng;
use flexloop_testkit::check::{CONDITIONING, random_state};
use nalgebra::DVector;

const STATES: usize = 30;

/// Runs the check at `states` random states; returns the worst backward
/// error of the compiled solver and of the reference.
fn worst<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
    states: usize,
) -> (f64, f64)
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let fixed = reference::<NQ, NU, NC, NI, NP>(file);
    let r = fixed.reference();
    let mut rng = Rng::new(0xbac4);
    let (mut worst, mut worst_reference) = (0.0f64, 0.0f64);
    let mut done = 0;
    while done < states {
        let (state, inputs) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let dynamic = flexloop_reference::State {
            q: DVector::from_column_slice(state.q.as_slice()),
            u: DVector::from_column_slice(state.u.as_slice()),
        };
        // As the forward comparison does: states beside a loop singularity
        // (σ_min/σ_max of A_c below 1e-3) have ill-determined data.
        if r.constraint_conditioning(&dynamic.q).unwrap() < CONDITIONING {
            continue;
        }
        done += 1;
        let (loads, prescribed) = (inputs.loads.as_slice(), inputs.prescribed.as_slice());
        let got = solver.derivatives(&state, &inputs).unwrap();
        let be = r
            .backward_error(
                &dynamic,
                loads,
                prescribed,
                (
                    &DVector::from_column_slice(got.rate.u.as_slice()),
                    &DVector::from_column_slice(got.lambda.as_slice()),
                    &DVector::from_column_slice(got.prescribed_loads.as_slice()),
                ),
            )
            .unwrap();
        let own = r.evaluate(&dynamic, loads, prescribed).unwrap();
        let be_reference = r
            .backward_error(
                &dynamic,
                loads,
                prescribed,
                (&own.udot, &own.lambda, &own.prescribed_loads),
            )
            .unwrap();
        worst = worst.max(be);
        worst_reference = worst_reference.max(be_reference);
    }
    (worst, worst_reference)
}

/// The bar: 1e-13, ~450 ε. The residual sums O(10²) products per row,
/// and the reference's data (M, f, Ȧ_c U) are themselves rounded: its own
/// solution leaves up to ~1e-15. Measured: ≤ 2e-15 on every mechanism
/// but Bricard's linkage (5.7e-14, the reference 2.5e-14: at random,
/// unclosed states its rows are nearly dependent). Normwise: a row whose
/// terms are small beside the largest (a modal row, a thin link's spin) is
/// judged on the largest terms' scale, so this bar cannot see errors of
/// those rows alone.
fn backward<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    judge(file, worst(file, solver, coordinates, STATES));
}

/// The paper's multiloop mechanisms (not in `every_mechanism!`: their
/// reference is slow in debug builds), at fewer states.
fn backward_few<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
    solver: &S,
    coordinates: &[&str],
) where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    judge(file, worst(file, solver, coordinates, 8));
}

fn judge(file: &str, (generated, reference): (f64, f64)) {
    eprintln!("{file}: worst backward error, generated {generated:.1e}, reference {reference:.1e}");
    assert!(generated <= 1e-13, "{file}: backward error {generated:e}");
}

every_mechanism!(backward);

mod multiloops {
    use super::backward_few;
    per_mechanism! { backward_few;
        multiloop_4: flexloop_generated::multiloop_4, "mechanisms/multiloop_4.toml";
        multiloop_8: flexloop_generated::multiloop_8, "mechanisms/multiloop_8.toml";
        multiloop_12: flexloop_generated::multiloop_12, "mechanisms/multiloop_12.toml";
    }
}

/// The oracle is not blind: the double pendulum's U̇ with one entry off by
/// 1e-8 of itself gives a backward error of that order (here ≥ 1e-10),
/// a thousand times the bar.
#[test]
fn a_wrong_acceleration_has_a_large_backward_error() {
    use flexloop_generated::double_pendulum as m;
    let fixed =
        reference::<{ m::NQ }, { m::NU }, { m::NC }, { m::NI }, { m::NP }>("mechanisms/double_pendulum.toml");
    let r = fixed.reference();
    let (state, inputs) = random_state::<{ m::NQ }, { m::NU }, { m::NI }, { m::NP }>(
        &mut Rng::new(7),
        &m::COORDINATES,
        m::Solver.quaternions(),
    );
    let got = m::Solver.derivatives(&state, &inputs).unwrap();
    let mut udot = DVector::from_column_slice(got.rate.u.as_slice());
    let k = udot.iamax();
    udot[k] *= 1.0 + 1e-8;
    let dynamic = flexloop_reference::State {
        q: DVector::from_column_slice(state.q.as_slice()),
        u: DVector::from_column_slice(state.u.as_slice()),
    };
    let none = DVector::zeros(0);
    let be = r
        .backward_error(&dynamic, inputs.loads.as_slice(), &[], (&udot, &none, &none))
        .unwrap();
    assert!(be >= 1e-10, "backward error {be:e} of a perturbed U̇");
}
