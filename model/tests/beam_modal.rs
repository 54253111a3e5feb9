//! The FE beam preprocessing against closed forms and an independent sum.

use flexloop_model::modal::{BeamModes, BeamSpec, Direction, MassModel, MassModelKind, ModalData, Section};
use nalgebra::{DMatrix, Matrix3, SymmetricEigen, Vector3};
use std::f64::consts::PI;

const L: f64 = 1.0;
const ELEMENTS: usize = 20;
/// Steel, rectangular 20 mm × 10 mm: distinct bending planes, slender
/// (radius of gyration ≤ 5.8 mm against 1 m length).
const RHO: f64 = 7850.0;
const E: f64 = 210e9;
const G: f64 = 80.8e9;

fn spec(mass_model: MassModelKind, direction: Direction, modes: usize) -> BeamSpec {
    BeamSpec {
        length: L,
        direction,
        elements: ELEMENTS,
        modes,
        mass_model,
        density: RHO,
        youngs_modulus: E,
        shear_modulus: G,
        section: Section::rectangle(0.02, 0.01),
        damping_ratio: 0.01,
        static_correction: false,
    }
}

fn solve(mass_model: MassModelKind, direction: Direction, modes: usize) -> BeamModes {
    spec(mass_model, direction, modes).solve().expect("beam solves")
}

/// Index of the mode with this label.
fn mode(beam: &BeamModes, label: &str) -> usize {
    beam.labels
        .iter()
        .position(|l| l == label)
        .unwrap_or_else(|| panic!("no mode {label}: {:?}", beam.labels))
}

/// Fraction of a mode's kinetic energy held by section rotary inertia.
fn rotary_share(mm: &MassModel, k: usize) -> f64 {
    mm.slices
        .iter()
        .map(|s| s.rotation.column(k).dot(&(s.inertia * s.rotation.column(k))))
        .sum()
}

#[test]
fn cantilever_frequencies_match_euler_bernoulli_torsion_and_axial_closed_forms() {
    let beam = solve(MassModelKind::Consistent, Direction::PlusX, 6 * ELEMENTS);
    let s = Section::rectangle(0.02, 0.01);
    let m_per_len = RHO * s.area;
    // Clamped-free Euler–Bernoulli roots βₙL.
    let beta = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
    ];
    for (label, ei) in [("bending-y", E * s.izz), ("bending-z", E * s.iyy)] {
        for (n, b) in beta.iter().enumerate() {
            let k = mode(&beam, &format!("{label} {}", n + 1));
            let exact = b * b / (L * L) * (ei / m_per_len).sqrt();
            let err = beam.frequencies[k] / exact - 1.0;
            // The FE beam carries section rotary inertia (a Rayleigh beam):
            // to first order it lowers ω by half the mode's rotary share of
            // kinetic energy ρₙ (here ≤ 2.6e-3). What remains is Hermite
            // discretization error, O((βh)⁴/720) ≈ 3e-5 at βh ≤ 0.4, and
            // O(ρₙ²) ≈ 7e-6: within 5e-5.
            let shift = -0.5 * rotary_share(&beam.mass_model, k);
            let what = format!(
                "{label} {}: ω = {} vs {exact} (err {err:e}, rotary shift {shift:e})",
                n + 1,
                beam.frequencies[k]
            );
            assert!((err - shift).abs() < 5e-5, "{what}");
            assert!(err.abs() < 5e-3, "{what}: beyond 0.5 %");
        }
    }
    // First torsion and axial modes of a clamped-free bar: ω = (π / 2L)·c.
    // Linear elements with consistent mass overestimate by (kh)²/24 = 2.6e-4
    // at k = π/2L, h = L/20; the next term is O((kh)⁴) ≈ 4e-8.
    let (kh, tol) = (PI / 2.0 / ELEMENTS as f64, 1e-6);
    for (label, c) in [
        ("torsion 1", (G * s.torsion_constant / (RHO * s.polar())).sqrt()),
        ("axial 1", (E / RHO).sqrt()),
    ] {
        let exact = PI / (2.0 * L) * c;
        let err = beam.frequencies[mode(&beam, label)] / exact - 1.0;
        assert!((err - kh * kh / 24.0).abs() < tol, "{label}: err {err:e}");
        assert!(err.abs() < 5e-3);
    }
    // Mass-normalized cantilever modes have |φ(L)| = 2/√m (Euler–Bernoulli);
    // the rotary share again bounds the difference.
    let tip = 6 * (ELEMENTS - 1);
    for (label, comp) in [("bending-y", 1), ("bending-z", 2)] {
        for n in 1..=3 {
            let k = mode(&beam, &format!("{label} {n}"));
            let expect = 2.0 / (m_per_len * L).sqrt();
            let got = beam.shapes[(tip + comp, k)].abs();
            let tol = 2.0 * rotary_share(&beam.mass_model, k) + 1e-3;
            assert!(
                (got / expect - 1.0).abs() < tol,
                "{label} {n}: tip {got} vs {expect}"
            );
        }
    }
}

#[test]
fn modes_are_mass_normalized_and_damped_as_asked() {
    for mm in [MassModelKind::Consistent, MassModelKind::Lumped] {
        let beam = solve(mm, Direction::PlusX, 12);
        let data = beam.modal_data();
        // E from the slice sums against the identity the eigen-solve
        // normalized to with the (closed-form) FE mass matrix.
        let e_err = (&data.modal_mass - DMatrix::identity(12, 12)).amax();
        assert!(e_err < 1e-12, "{mm:?}: |E − I| = {e_err:e}");
        for k in 0..12 {
            let w = beam.frequencies[k];
            assert!((data.stiffness[(k, k)] / (w * w) - 1.0).abs() < 1e-14);
            assert!((data.damping[(k, k)] / (2.0 * 0.01 * w) - 1.0).abs() < 1e-14);
        }
        // K and E give back the solved frequencies (E = I to 1e-12 above).
        for (a, b) in data.natural_frequencies().iter().zip(&beam.frequencies) {
            assert!((a / b - 1.0).abs() < 1e-10, "{a} vs {b}");
        }
    }
}

#[test]
fn consistent_mass_properties_equal_the_uniform_prism() {
    let beam = solve(MassModelKind::Consistent, Direction::PlusX, 4);
    let s = Section::rectangle(0.02, 0.01);
    let m = RHO * s.area * L;
    let p = beam.mass_properties();
    assert!((p.mass / m - 1.0).abs() < 1e-12);
    assert!((p.center_of_mass - Vector3::new(L / 2.0, 0.0, 0.0)).norm() < 1e-12 * L);
    // About O: ∫(y² + z²) dm, ∫(x² + z²) dm, ∫(x² + y²) dm of the prism.
    let exact = Matrix3::from_diagonal(&Vector3::new(
        RHO * L * s.polar(),
        m * L * L / 3.0 + RHO * L * s.iyy,
        m * L * L / 3.0 + RHO * L * s.izz,
    ));
    assert!(
        (p.inertia_origin - exact).amax() < 1e-12 * exact.amax(),
        "{} vs {exact}",
        p.inertia_origin
    );
}

#[test]
fn lumped_mass_properties_are_off_by_the_trapezoid_error() {
    let beam = solve(MassModelKind::Lumped, Direction::PlusX, 4);
    let s = Section::rectangle(0.02, 0.01);
    let (m, h) = (RHO * s.area * L, L / ELEMENTS as f64);
    let p = beam.mass_properties();
    // Nodal masses integrate constants and linear functions exactly
    // (trapezoid rule), so m and the center of mass are exact.
    assert!((p.mass / m - 1.0).abs() < 1e-12);
    assert!((p.center_of_mass - Vector3::new(L / 2.0, 0.0, 0.0)).norm() < 1e-12 * L);
    // For ∫x² dm the composite trapezoid rule's error is exactly
    // (h²/12)·[f′]₀ᴸ·ρA = ρA·L·h²/6 (Euler–Maclaurin; f‴ = 0), no more.
    let trapezoid = RHO * s.area * L * h * h / 6.0;
    let exact = Matrix3::from_diagonal(&Vector3::new(
        RHO * L * s.polar(),
        m * L * L / 3.0 + RHO * L * s.iyy + trapezoid,
        m * L * L / 3.0 + RHO * L * s.izz + trapezoid,
    ));
    assert!(
        (p.inertia_origin - exact).amax() < 1e-12 * exact.amax(),
        "{} vs {exact}",
        p.inertia_origin
    );
}

/// Every modal integral by its literal definition over particles: each
/// slice becomes six particles at c ± sᵢeᵢ (eᵢ, λᵢ the eigenpairs of its
/// second moment K, sᵢ² = 3λᵢ/m), which reproduce the slice's mass, center
/// and inertia exactly, each moving by u + θ × (p − c).
fn particle_sums(mm: &MassModel) -> (f64, Vector3<f64>, Matrix3<f64>, ModalData) {
    let n = mm.modes;
    let mut out = flexloop_model::modal::MassModel {
        modes: n,
        slices: vec![],
    }
    .modal_data(DMatrix::zeros(n, n), DMatrix::zeros(n, n), vec![]);
    let (mut mass, mut first, mut inertia) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for s in &mm.slices {
        let eig = SymmetricEigen::new(s.second_moment());
        for i in 0..3 {
            let r = (3.0 * eig.eigenvalues[i].max(0.0) / s.mass).sqrt();
            for sign in [1.0, -1.0] {
                let rho = eig.eigenvectors.column(i) * (sign * r);
                let p = s.center + rho;
                let mp = s.mass / 6.0;
                let phi = |k: usize| s.translation.column(k) + s.rotation.column(k).cross(&rho);
                mass += mp;
                first += p * mp;
                inertia += (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * mp;
                for k in 0..n {
                    let mut a = out.phi.column_mut(k);
                    a += phi(k) * mp;
                    let mut b = out.r_cross_phi.column_mut(k);
                    b += p.cross(&phi(k)) * mp;
                    out.phi_r[k] += phi(k) * p.transpose() * mp;
                    for j in 0..n {
                        out.modal_mass[(j, k)] += mp * phi(j).dot(&phi(k));
                        let c = phi(k).cross(&phi(j)) * mp;
                        for (axis, m) in out.phi_cross_phi.iter_mut().enumerate() {
                            m[(k, j)] += c[axis];
                        }
                    }
                }
            }
        }
    }
    (mass, first / mass, inertia, out)
}

#[test]
fn modal_integrals_equal_a_direct_particle_sum() {
    for (mm, dir) in [
        (MassModelKind::Consistent, Direction::MinusY),
        (MassModelKind::Lumped, Direction::PlusZ),
    ] {
        let beam = solve(mm, dir, 6);
        let data = beam.modal_data();
        let props = beam.mass_properties();
        let (mass, com, inertia, sums) = particle_sums(&beam.mass_model);
        // Both sides add the same O(10³) terms in a different order: round-off
        // stays near 1e-14 of each quantity's scale.
        let close =
            |a: &dyn Fn() -> f64, what: &str| assert!(a() < 1e-12, "{mm:?} {dir:?} {what}: {:e}", a());
        close(&|| (props.mass - mass).abs() / mass, "mass");
        close(&|| (props.center_of_mass - com).norm() / L, "center of mass");
        close(
            &|| (props.inertia_origin - inertia).amax() / inertia.amax(),
            "inertia",
        );
        close(&|| (&data.modal_mass - &sums.modal_mass).amax(), "E");
        close(&|| (&data.phi - &sums.phi).amax() / sums.phi.amax(), "∫φ dm");
        close(
            &|| (&data.r_cross_phi - &sums.r_cross_phi).amax() / sums.r_cross_phi.amax(),
            "∫r̃φ dm",
        );
        let cross_scale = sums.phi_cross_phi.iter().map(|m| m.amax()).fold(0.0, f64::max);
        for c in 0..3 {
            close(
                &|| (&data.phi_cross_phi[c] - &sums.phi_cross_phi[c]).amax() / cross_scale,
                "∫φ_k×φ_i dm",
            );
        }
        let pr_scale = sums.phi_r.iter().map(|m| m.amax()).fold(0.0, f64::max);
        for k in 0..6 {
            close(
                &|| (data.phi_r[k] - sums.phi_r[k]).amax() / pr_scale,
                "∫φ_k rᵀ dm",
            );
            close(
                &|| (data.r_dot_phi(k) - sums.phi_r[k].trace()).abs() / pr_scale,
                "∫r·φ_k dm",
            );
            assert!(data.phi_cross_phi(k, k).norm() == 0.0, "∫φ_k×φ_k dm must vanish");
        }
    }
}

#[test]
fn node_shapes_are_the_fe_dofs_carried_rigidly_across_the_section() {
    let beam = solve(MassModelKind::Consistent, Direction::PlusX, 6);
    let tip = 6 * (ELEMENTS - 1);
    let offset = Vector3::new(0.0, 0.004, -0.003);
    let (phi, psi) = beam.node_shapes(&(Vector3::new(L, 0.0, 0.0) + offset)).unwrap();
    for k in 0..6 {
        let u = Vector3::from_fn(|c, _| beam.shapes[(tip + c, k)]);
        let theta = Vector3::from_fn(|c, _| beam.shapes[(tip + 3 + c, k)]);
        assert!((psi.column(k) - theta).amax() < 1e-15);
        assert!((phi.column(k) - (u + theta.cross(&offset))).amax() < 1e-15);
    }
    // The clamped root and points behind it do not move; past the tip is an error.
    let (phi0, psi0) = beam.node_shapes(&Vector3::new(-0.1, 0.0, 0.0)).unwrap();
    assert_eq!(phi0.amax() + psi0.amax(), 0.0);
    assert!(beam.node_shapes(&Vector3::new(1.01, 0.0, 0.0)).is_err());
}

#[test]
fn direction_rotates_every_quantity_and_keeps_frequencies() {
    let base = solve(MassModelKind::Consistent, Direction::PlusX, 6);
    let b = base.modal_data();
    for dir in [
        Direction::MinusX,
        Direction::PlusY,
        Direction::MinusY,
        Direction::PlusZ,
        Direction::MinusZ,
    ] {
        let r = dir.rotation();
        assert!(
            (r.determinant() - 1.0).abs() < 1e-15 && (r.transpose() * r - Matrix3::identity()).amax() < 1e-15
        );
        let beam = solve(MassModelKind::Consistent, dir, 6);
        let d = beam.modal_data();
        for (a, c) in beam.frequencies.iter().zip(&base.frequencies) {
            assert!((a / c - 1.0).abs() < 1e-12);
        }
        let p = beam.mass_properties();
        assert!(
            (p.inertia_origin - r * base.mass_properties().inertia_origin * r.transpose()).amax()
                < 1e-12 * p.inertia_origin.amax()
        );
        // Mode signs may differ between directions (they follow the largest
        // entry); compare up to sign.
        for k in 0..6 {
            let expect = r * b.phi.column(k);
            let sign = if d.phi.column(k).dot(&expect) < 0.0 {
                -1.0
            } else {
                1.0
            };
            assert!(
                (d.phi.column(k) * sign - expect).amax() <= 1e-12 * b.phi.amax().max(1e-30),
                "{dir:?} mode {k}"
            );
        }
    }
}
