//! The single flexible body's inertia terms (mass matrix of Eqs. 12–13 and
//! the velocity-product terms of Eq. 9, exact floating-frame kinematics of
//! Eq. 1) against a direct integration over particles of the body's
//! discrete mass model.

use flexloop_model::load_str;
use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
use flexloop_reference::Reference;
use nalgebra::{DMatrix, DVector, SymmetricEigen, Vector3};

const BEAM: &str = "[[body]]\nname = \"boom\"\n[body.beam]\nlength = 2.0\ndirection = \"+y\"\nelements = 10\nmodes = 4\n\
    density = 2700.0\nyoungs_modulus = 70.0e9\nshear_modulus = 26.0e9\n\
    section = { shape = \"rectangle\", width = 0.05, height = 0.02 }\n\
    [[joint]]\nname = \"float\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"boom\"\n";

#[test]
fn free_flexible_body_inertia_matches_particle_integration() {
    let spec = BeamSpec {
        length: 2.0,
        direction: Direction::PlusY,
        elements: 10,
        modes: 4,
        mass_model: MassModelKind::Consistent,
        density: 2700.0,
        youngs_modulus: 70e9,
        shear_modulus: 26e9,
        section: Section::rectangle(0.05, 0.02),
        damping_ratio: 0.0,
        static_correction: false,
    };
    let mm = spec.solve().unwrap().mass_model;
    // Particles: each slice as six points reproducing its mass, center and
    // inertia, displaced per mode by u + θ × ρ.
    let mut particles = Vec::new();
    for s in &mm.slices {
        let eig = SymmetricEigen::new(s.second_moment());
        for i in 0..3 {
            let d = (3.0 * eig.eigenvalues[i].max(0.0) / s.mass).sqrt();
            for sign in [1.0, -1.0] {
                let rho = eig.eigenvectors.column(i) * (sign * d);
                let shapes: Vec<Vector3<f64>> = (0..4)
                    .map(|k| s.translation.column(k) + s.rotation.column(k).cross(&rho))
                    .collect();
                particles.push((s.mass / 6.0, s.center + rho, shapes));
            }
        }
    }
    // The beam's axial shortening (second order, model::modal::Shortening)
    // is left out here: the particles move with the linear field φq.
    let mut model = load_str(BEAM, "boom.toml").unwrap();
    model.bodies[0].kinematics = flexloop_model::Kinematics::Exact;
    let r = Reference::new(model);
    let body = &r.model().bodies[0];
    let slots = &r.plan().layout.bodies[0];
    // No damping and no gravity; the free joint's speeds are the body's own
    // (ω, v^O, σ). At q = 0 and at a deflected q (4 cm at the tip).
    for qm in [[0.0; 4], [0.03, -0.02, 0.015, -0.01]] {
        let mut state = r.initial_state();
        state
            .q
            .rows_mut(slots.modal_coordinates.start, 4)
            .copy_from_slice(&qm);
        state.u = DVector::from_vec(vec![0.7, -1.1, 0.4, 0.3, 0.2, -0.5, 0.02, -0.01, 0.03, 0.015]);
        let out = r.evaluate(&state, &[], &[]).unwrap();
        let expect = particle_accelerations(
            &particles,
            &DVector::from_row_slice(&qm),
            &state.u,
            &body.modal.stiffness,
        );
        // Particle sums and modal integrals add O(10³) terms in different orders.
        let err = (&out.udot - &expect).norm() / expect.norm();
        assert!(err < 1e-10, "q {qm:?}: U̇ {} vs {expect} ({err:e})", out.udot);
    }
}

/// Mass, undeformed position and mode shapes of one particle.
type Particle = (f64, Vector3<f64>, Vec<Vector3<f64>>);

/// U̇ of the free body from the exact velocity field of paper Eq. 1 summed
/// over particles (m, undeformed position p, mode shapes), in w = (ω, v, σ):
/// v^P = B_P w with B_P = [−s̃ − φ_P E⁻¹G_q, I, φ_P], s = p + φ_P q, q̇ =
/// σ − E⁻¹G_q ω (Eq. 7), and a^P = B_P ẇ + Ḃ_P w + ω × v^P with
/// Ḃ_P w = ω × φ_P q̇ − φ_P E⁻¹G(q̇)ω: Σ m B_Pᵀ a^P = (G_qᵀE⁻¹Kq, 0, −Kq),
/// the elastic force −Wᵀ K q of Eq. 16. E and G_q are particle sums too.
fn particle_accelerations(
    particles: &[Particle],
    q: &DVector<f64>,
    w: &DVector<f64>,
    stiffness: &DMatrix<f64>,
) -> DVector<f64> {
    let n = q.len();
    let om = Vector3::new(w[0], w[1], w[2]);
    let sigma = w.rows(6, n);
    let shape = |shapes: &[Vector3<f64>]| DMatrix::from_fn(3, n, |i, k| shapes[k][i]);
    let mut e = DMatrix::zeros(n, n);
    // G(x), Eq. 8 at coordinates x: row i is (Σ_k x_k ∫φ_k × φ_i dm)ᵀ.
    let g_of = |x: &DVector<f64>| {
        let mut g = DMatrix::zeros(n, 3);
        for (m, _, shapes) in particles {
            let dx: Vector3<f64> = (0..n).map(|k| shapes[k] * x[k]).sum();
            for i in 0..n {
                let c = dx.cross(&shapes[i]) * *m;
                for a in 0..3 {
                    g[(i, a)] += c[a];
                }
            }
        }
        g
    };
    for (m, _, shapes) in particles {
        let ph = shape(shapes);
        e += ph.transpose() * &ph * *m;
    }
    let e_inv = e.clone().try_inverse().unwrap();
    let gq = g_of(q);
    let qdot = sigma - &e_inv * &gq * om;
    let g_rate = g_of(&qdot) * om;
    let (mut mb, mut rhs) = (DMatrix::zeros(6 + n, 6 + n), DVector::zeros(6 + n));
    for (m, p, shapes) in particles {
        let ph = shape(shapes);
        let s = p + &ph * q;
        let mut b = DMatrix::zeros(3, 6 + n);
        b.view_mut((0, 0), (3, 3))
            .copy_from(&(-s.cross_matrix() - &ph * &e_inv * &gq));
        b.view_mut((0, 3), (3, 3))
            .copy_from(&nalgebra::Matrix3::identity());
        b.view_mut((0, 6), (3, n)).copy_from(&ph);
        let vp = &b * w;
        let vp = Vector3::new(vp[0], vp[1], vp[2]);
        let phq = &ph * &qdot;
        let rem = om.cross(&Vector3::new(phq[0], phq[1], phq[2])) - &ph * &e_inv * &g_rate + om.cross(&vp);
        mb += b.transpose() * &b * *m;
        rhs -= b.transpose() * rem * *m;
    }
    let kq = stiffness * q;
    let ek = &e_inv * &kq;
    for a in 0..3 {
        rhs[a] += gq.column(a).dot(&ek);
    }
    for i in 0..n {
        rhs[6 + i] -= kq[i];
    }
    mb.lu().solve(&rhs).unwrap()
}
