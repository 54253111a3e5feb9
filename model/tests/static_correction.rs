//! `static_correction`: the residual static shapes of the root's
//! rigid-body accelerations appended to a beam's clamped modes, against
//! closed forms: the static tip deflection under uniform and rotational
//! inertia loads, and the frequencies of a pinned-free beam, which clamped
//! modes reach slowly (their root moment is never zero).

use flexloop_model::modal::{BeamModes, BeamSpec, Direction, MassModelKind, Section, pinned_frequencies};
use nalgebra::Vector3;

const L: f64 = 1.0;
const RHO: f64 = 2700.0;
const E: f64 = 70e9;
const G: f64 = 26e9;
/// Slender: a 4 mm rod on 1 m, radius of gyration 1 mm, so the sections'
/// rotary inertia shifts bending frequencies by ~(β r_g/L)² ≈ 1.5e-5.
const D: f64 = 0.004;

fn section() -> Section {
    Section::circle(D)
}

fn beam(modes: usize, static_correction: bool) -> BeamModes {
    BeamSpec {
        length: L,
        direction: Direction::PlusX,
        elements: 40,
        modes,
        mass_model: MassModelKind::Consistent,
        density: RHO,
        youngs_modulus: E,
        shear_modulus: G,
        section: section(),
        damping_ratio: 0.0,
        static_correction,
    }
    .solve()
    .unwrap()
}

/// The modal static tip deflection along y under the inertia loads of a
/// root acceleration: q_k = f_k / ω_k² (mass-normalized modes), with f the
/// modal load of a unit acceleration along y (∫φ_y dm) or about z
/// (∫(r × φ)_z dm, which includes the sections' rotary inertia).
fn static_tip(b: &BeamModes, rotation: bool) -> f64 {
    let data = b.modal_data();
    let (tip, _) = b.node_shapes(&Vector3::new(L, 0.0, 0.0)).unwrap();
    (0..b.count())
        .map(|k| {
            let f = if rotation {
                data.r_cross_phi[(2, k)]
            } else {
                data.phi[(1, k)]
            };
            tip[(1, k)] * f / (b.frequencies[k] * b.frequencies[k])
        })
        .sum()
}

#[test]
fn corrected_modes_give_the_exact_static_deflection_under_root_accelerations() {
    let s = section();
    let (rho_a, ei) = (RHO * s.area, E * s.izz);
    // Cantilever under a uniform load ρA·a: w = qL⁴/8EI. Under the loads of
    // a unit angular acceleration, ρA x (a linear load, 11qL⁴/120EI at
    // q = ρA L) and the sections' rotary inertia ρI_zz (a uniform moment
    // per length, mL³/3EI): Hermite elements with consistent loads are
    // exact at the nodes for both, so the bound is rounding of the solve.
    let uniform = rho_a * L.powi(4) / (8.0 * ei);
    let rotational = (11.0 * rho_a * L.powi(4) / 120.0 + RHO * s.izz * L.powi(3) / 3.0) / ei;
    for (rotation, exact) in [(false, uniform), (true, rotational)] {
        let clamped = static_tip(&beam(2, false), rotation);
        let corrected = static_tip(&beam(2, true), rotation);
        eprintln!(
            "rotation {rotation}: exact {exact:.9e}, 2 modes {:.3e} off, corrected {:.3e} off",
            clamped / exact - 1.0,
            corrected / exact - 1.0
        );
        // One bending mode per plane misses 1.3 % (uniform) and 0.39 %
        // (rotational) of it. Corrected: measured 1.3e-11, the rounding of
        // K⁻¹ at this stiffness ratio (axial to bending ~1e7).
        assert!((clamped / exact - 1.0).abs() > 1e-3);
        assert!((corrected / exact - 1.0).abs() < 1e-9);
    }
}

/// The beam pinned at its root about z, no hub (`pinned_frequencies`).
fn pinned(b: &BeamModes) -> Vec<f64> {
    pinned_frequencies(&b.mass_properties(), &b.modal_data(), &Vector3::z()).unwrap()
}

#[test]
fn corrected_modes_reach_the_pinned_free_frequencies() {
    let s = section();
    // Pinned-free Euler–Bernoulli beam: tan βL = tanh βL.
    let beta = [3.926_602_312_047_919, 7.068_582_745_628_732];
    let scale = (E * s.izz / (RHO * s.area * L.powi(4))).sqrt() / (2.0 * std::f64::consts::PI);
    let exact: Vec<f64> = beta.iter().map(|b| b * b * scale).collect();
    // 4 modes of a round rod: 2 bending modes per plane, of which the pin
    // frees the in-plane (y) ones, the ones it couples.
    let clamped = pinned(&beam(4, false));
    let corrected = pinned(&beam(4, true));
    let error = |w: &[f64], i: usize| {
        w.iter()
            .map(|w| w / exact[i] - 1.0)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap()
    };
    for (i, f) in exact.iter().enumerate() {
        eprintln!(
            "pinned mode {}: {f:.6} Hz; clamped modes {:+.2e}, corrected {:+.2e}",
            i + 1,
            error(&clamped, i),
            error(&corrected, i)
        );
    }
    // Clamped modes: 1.1e-3 and 0.48 high (two in-plane clamped modes
    // cannot make the second). Corrected, measured: −1.35e-5, of the size
    // of the rotary inertia's shift (see D), and 1.1e-3 for the second,
    // which rests on the two in-plane corrections alone.
    assert!(error(&clamped, 0) > 5e-4 && error(&clamped, 1) > 0.1);
    assert!(error(&corrected, 0).abs() < 5e-5, "{corrected:?}");
    assert!(error(&corrected, 1).abs() < 2e-3, "{corrected:?}");
    // The kept modes themselves are unchanged: exact clamped eigenpairs.
    let (plain, augmented) = (beam(4, false), beam(4, true));
    for (k, w) in plain.frequencies.iter().enumerate() {
        let j = augmented
            .labels
            .iter()
            .position(|l| *l == plain.labels[k])
            .unwrap();
        assert!((augmented.frequencies[j] / w - 1.0).abs() < 1e-12);
        let d = plain.shapes.column(k) - augmented.shapes.column(j);
        assert!(d.norm() < 1e-9 * plain.shapes.column(k).norm());
    }
    // Six corrections: axial, torsion, two bending planes × (translation,
    // rotation).
    assert_eq!(augmented.count(), 4 + 6, "{:?}", augmented.labels);
}
