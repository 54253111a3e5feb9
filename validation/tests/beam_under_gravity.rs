//! The flexible pendulum of the issue on flexible bodies under gravity: a
//! beam on a hub released from 60°, as a modal body and as chains of rigid
//! slices (src/beam.rs). The full tables (2 s, N up to 160) come from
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
fn geometric_stiffness_and_static_correction_bring_the_modal_beam_to_the_slice_chains() {
    // 0.5 s (11 periods of the first system mode, 21.7 Hz), slice chains
    // N = 40 and 80 extrapolated (second order in the slice length ℓ).
    let t = 0.5;
    let (coarse, fine) = (
        pendulum_segments_40(t, 1e-9, NONE),
        pendulum_segments_80(t, 1e-9, NONE),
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
    let segments = report("segments 80", &fine);
    let corrected = report(
        "stiffened 8 + static correction",
        &pendulum_corrected_8(t, 1e-9, NONE),
    );
    let stiffened = report("stiffened 8", &pendulum_stiffened_8(t, 1e-9, NONE));
    let paper = report("paper 8", &pendulum_paper_8(t, 1e-9, NONE));
    let exact = report("exact 8", &pendulum_exact_8(t, 1e-9, NONE));
    // The extrapolated chains' own error: the N = 80 run is 0.19 % of the
    // peak from them, and they converge slowly in this measure (each of
    // their modes k ≤ N is ~(k/N)² off in frequency, and all of them ring
    // after the release). Geometric stiffness with the static correction:
    // within 1 % (measured 0.26 %) and 0.1 mrad (0.008). Without the
    // correction the 8 clamped modes (5 of them in-plane) miss the beam's
    // pinned-like modes on the light hub (0.85 %, growing to 1.2 % by
    // 2 s); without geometric stiffness the modal beam is far off: the
    // paper's kinematics lack the gravity moment of the deflected mass (8 %,
    // 0.7 mrad), the exact ones have the centrifugal softening but not the
    // stiffening of the tension (25 %, 0.5 mrad).
    assert!(segments.tip < 0.01);
    assert!(corrected.tip < 0.01 && corrected.hub < 1e-4, "{corrected:?}");
    assert!(stiffened.tip > corrected.tip);
    assert!(paper.tip > 0.05 && paper.hub > 3e-4, "{paper:?}");
    assert!(exact.tip > 0.05 && exact.hub > 3e-4, "{exact:?}");
}
