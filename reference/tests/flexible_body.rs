//! The single flexible body's inertia terms (mass matrix of Eqs. 12–13 and
//! the velocity-product terms of Eq. 9) against a direct integration over
//! particles of the body's discrete mass model.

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
    let r = Reference::new(load_str(BEAM, "boom.toml").unwrap());
    // At q = 0 (no elastic force, G_q = 0) with no damping and no gravity,
    // the free joint's speeds are the body's own (ω, v^O, σ): M_b U̇ = −g(w).
    let mut state = r.initial_state();
    state.u = DVector::from_vec(vec![0.7, -1.1, 0.4, 0.3, 0.2, -0.5, 0.02, -0.01, 0.03, 0.015]);
    let out = r.evaluate(&state, &[], &[]).unwrap();
    let w = &state.u;
    let om = Vector3::new(w[0], w[1], w[2]);
    // B_P = [−r̃, I, φ]: v^P = B_P w; M_b = Σ m B_Pᵀ B_P; g = Σ m B_Pᵀ (ω × v^P).
    let mut mb = DMatrix::zeros(10, 10);
    let mut g = DVector::zeros(10);
    for (m, p, shapes) in &particles {
        let mut b = DMatrix::zeros(3, 10);
        b.view_mut((0, 0), (3, 3)).copy_from(&(-p.cross_matrix()));
        b.view_mut((0, 3), (3, 3))
            .copy_from(&nalgebra::Matrix3::identity());
        for (k, phi) in shapes.iter().enumerate() {
            b.view_mut((0, 6 + k), (3, 1)).copy_from(phi);
        }
        let vp = &b * w;
        mb += b.transpose() * &b * *m;
        g += b.transpose() * om.cross(&Vector3::new(vp[0], vp[1], vp[2])) * *m;
    }
    let expect = -mb.lu().solve(&g).unwrap();
    // Particle sums and modal integrals add O(10³) terms in different orders.
    let err = (&out.udot - &expect).norm() / expect.norm();
    assert!(err < 1e-10, "U̇ {} vs {expect} ({err:e})", out.udot);
}
