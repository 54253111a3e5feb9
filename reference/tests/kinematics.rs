//! The velocity maps against the positions they should differentiate, and
//! the efficient speeds against their definitions (paper Sec. III).

mod common;

use common::{Rng, random_state};
use flexloop_model::{JointKind, load};
use flexloop_reference::Reference;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::path::Path;

fn zoo() -> Reference {
    Reference::new(load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/zoo_rigid.toml")).unwrap())
}

/// Round-off of a few chained 3×3 products of O(1) entries.
const TOL: f64 = 1e-12;

#[test]
fn rigid_velocities_are_the_derivatives_of_positions_for_every_joint_kind() {
    let r = zoo();
    let mut rng = Rng(21);
    for i in 0..50 {
        let mut s = random_state(&r, &mut rng, 0.0, 2.0);
        if i % 2 == 1 {
            // Every hinge, gimbal and slider at exactly zero, as initial
            // states often are (where nalgebra's from_axis_angle once
            // dropped the derivative: Ċ came out zero).
            for (b, slots) in r.model().bodies.iter().zip(&r.plan().layout.bodies) {
                if matches!(
                    b.joint.kind,
                    JointKind::Revolute { .. } | JointKind::Hooke { .. } | JointKind::Slider { .. }
                ) {
                    s.q.rows_mut(slots.joint_coordinates.start, slots.joint_coordinates.len())
                        .fill(0.0);
                }
            }
        }
        let kin = r.kinematics(&s.q).unwrap();
        let qdot = kin.rate_matrix(r.plan()) * &s.u;
        let along = r.kinematics_along(&s.q, &qdot).unwrap();
        for (j, (k, d)) in kin.bodies.iter().zip(&along.bodies).enumerate() {
            // dC/dt = C ω̃ and dp/dt = C v^O, exactly, for rigid bodies.
            let cdot = d.rotation.map(|x| x.eps);
            let omega = &k.omega * &s.u;
            let expect = k.rotation * Vector3::new(omega[0], omega[1], omega[2]).cross_matrix();
            assert!((cdot - expect).amax() < TOL, "body {j}: Ċ {cdot} vs {expect}");
            let pdot = d.origin.map(|x| x.eps);
            let v = k.rotation * (&k.velocity * &s.u);
            assert!(
                (pdot - Vector3::new(v[0], v[1], v[2])).amax() < TOL,
                "body {j}: ṗ"
            );
        }
    }
}

#[test]
fn efficient_speeds_are_what_the_paper_defines() {
    let r = zoo();
    let (model, plan) = (r.model(), r.plan());
    let mut rng = Rng(22);
    for _ in 0..50 {
        let s = random_state(&r, &mut rng, 0.0, 2.0);
        let kin = r.kinematics(&s.q).unwrap();
        for (b, (k, slots)) in model
            .bodies
            .iter()
            .zip(kin.bodies.iter().zip(&plan.layout.bodies))
        {
            let u = s.u.rows(slots.joint_speeds.start, slots.joint_speeds.len());
            let node = r.node_kinematics(&s.q, b.joint.parent).unwrap();
            let w = k.rotation * (&k.omega * &s.u); // ω^j, ground axes
            let q = &s.q;
            let jc = slots.joint_coordinates.start;
            match &b.joint.kind {
                // u = ω^j · h, h in the parent node frame (Eq. 30).
                JointKind::Revolute { axis } => assert!((w.dot(&(node.rotation * axis)) - u[0]).abs() < TOL),
                // u₁ = ω^j · h₁, u₂ = ω^j · h₂ carried by the first rotation (Eq. 32).
                JointKind::Hooke { axes } => {
                    let h2 = Rotation3::from_axis_angle(&Unit::new_unchecked(axes[0]), q[jc]) * axes[1];
                    assert!((w.dot(&(node.rotation * axes[0])) - u[0]).abs() < TOL);
                    assert!((w.dot(&(node.rotation * h2)) - u[1]).abs() < TOL);
                }
                // ω^j in the child's axes (Eq. 33), and for a free joint v^O too (Eq. 3).
                JointKind::Spherical => assert!((k.rotation.transpose() * w - u).amax() < TOL),
                JointKind::Free => {
                    assert!((k.rotation.transpose() * w - u.rows(0, 3)).amax() < TOL);
                    assert!((&k.velocity * &s.u - u.rows(3, 3)).amax() < TOL);
                }
                // Velocity of O relative to the node frame, node axes (Eq. 34).
                JointKind::Slider { axes } => {
                    let rel = k.rotation * (&k.velocity * &s.u)
                        - &node.velocity * &s.u
                        - (&node.omega * &s.u).cross(&(k.origin - node.position));
                    let expect: Vector3<f64> = axes.iter().zip(u.iter()).map(|(t, ui)| t * *ui).sum();
                    assert!((node.rotation.transpose() * rel - expect).amax() < TOL);
                }
                JointKind::Weld => assert!((w - &node.omega * &s.u).amax() < TOL),
            }
            assert!(
                (k.rotation.transpose() * k.rotation - Matrix3::identity()).amax() < TOL,
                "C is orthonormal"
            );
        }
    }
}
