//! The flexible pendulum of the issue on flexible bodies under gravity: a
//! beam on a hub released from 60°, as a modal body and as chains of rigid
//! slices (src/beam.rs). The full tables (2 s, N up to 40) come from
//! `cargo run --release -p flexloop-validation --features tables`; these tests run what a
//! debug build can afford.

use flexloop_validation::cases::*;
use flexloop_validation::compare::{difference, energy_drift, extrapolate};

const NONE: fn(f64) -> f64 = |_| 0.0;

#[test]
fn exact_kinematics_conserve_energy_under_gravity() {
    // No damping, no inputs: E is constant. At rtol 1e-10 the integrator's
    // own error in E is ~1e-12 J (the slice chains show the same); the
    // paper's kinematics lose 2e-3 J (gravity does work on the modes along
    // a velocity field that is not the rate of the deformed positions).
    let stiffened = pendulum_stiffened_8(2.0, 1e-10, NONE);
    let exact = pendulum_exact_8(2.0, 1e-10, NONE);
    let paper = pendulum_paper_8(2.0, 1e-10, NONE);
    eprintln!(
        "energy drift: stiffened {:.1e} J, exact {:.1e} J, paper {:.1e} J",
        energy_drift(&stiffened),
        energy_drift(&exact),
        energy_drift(&paper)
    );
    assert!(energy_drift(&stiffened) <= 1e-8);
    assert!(energy_drift(&exact) <= 1e-8);
    assert!(energy_drift(&paper) > 1e-4);
}

#[test]
fn geometric_stiffness_brings_the_modal_beam_to_the_slice_chains() {
    // 0.5 s (2.5 periods of the first bending mode), slice chains N = 10
    // and 20 extrapolated (second order in the slice length ℓ).
    let t = 0.5;
    let (coarse, fine) = (
        pendulum_segments_10(t, 1e-9, NONE),
        pendulum_segments_20(t, 1e-9, NONE),
    );
    let truth = extrapolate(&coarse, &fine);
    let report = |label: &str, run: &flexloop_validation::run::Run| {
        let d = difference(&run.points, &truth);
        eprintln!(
            "{label}: tip {:.2} % of peak, hub {:.4} mrad",
            100.0 * d.tip,
            1e3 * d.hub
        );
        d
    };
    let segments = report("segments 20", &fine);
    let stiffened = report("stiffened 8", &pendulum_stiffened_8(t, 1e-9, NONE));
    let paper = report("paper 8", &pendulum_paper_8(t, 1e-9, NONE));
    let exact = report("exact 8", &pendulum_exact_8(t, 1e-9, NONE));
    // The extrapolated chains are the reference to within their own next
    // order: the N = 20 run is 0.8 % of the peak from it, so agreement is
    // asked to 2 % (measured: 1.1 %) and 0.1 mrad (measured: 0.03 mrad).
    // Without geometric stiffness the modal beam is several times further
    // off: the paper's kinematics lack the gravity moment of the deflected
    // mass (8 %, 0.7 mrad), the exact ones have the centrifugal softening
    // but not the stiffening of the tension (25 %, 0.5 mrad).
    assert!(segments.tip < 0.02);
    assert!(stiffened.tip < 0.02 && stiffened.hub < 1e-4, "{stiffened:?}");
    assert!(paper.tip > 0.05 && paper.hub > 3e-4, "{paper:?}");
    assert!(exact.tip > 0.05 && exact.hub > 3e-4, "{exact:?}");
}
