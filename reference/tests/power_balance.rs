//! Instantaneous power balance: dE/dt, taken by dual numbers from (q̇, U̇),
//! equals the power of inputs and prescribed-dof loads minus what dampers
//! dissipate, at random states (loop states satisfy A_c U = 0, so constraint
//! forces do no work).

mod common;

use common::{MODAL, Rng, random_state, satisfy_velocity_constraints};
use flexloop_model::{Kinematics, Model, load, load_str};
use flexloop_reference::Reference;
use nalgebra::{DVector, Vector3};
use std::path::Path;

/// dE/dt and the power terms are sums of O(10²) products of the state;
/// agreement to 1e-9 of their magnitude leaves room for ill-conditioned
/// mass matrices (a 1e4 spread of inertias costs 1e4 in U̇'s accuracy).
const TOL: f64 = 1e-9;
const STATES: usize = 100;

fn bundled(name: &str) -> Model {
    load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../mechanisms")
            .join(name),
    )
    .unwrap()
}

fn test_data(name: &str) -> Model {
    load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(name),
    )
    .unwrap()
}

/// Power of gravity and of the point springs' elastic force computed on
/// the velocity field of Eq. 5, which is what the equations of motion use
/// on the paper's kinematics.
fn model_power(r: &Reference, s: &flexloop_reference::State) -> f64 {
    let (model, plan) = (r.model(), r.plan());
    let kin = r.kinematics(&s.q).unwrap();
    let mut p = 0.0;
    for ((b, k), slots) in model.bodies.iter().zip(&kin.bodies).zip(&plan.layout.bodies) {
        // ∫ v^P dm = m v + ω × S + Φσ (body axes), on exact kinematics
        // m v + ω × S(q) + Φ_eff q̇ (w holds q̇ there).
        let w = k.jacobian(slots.modal_speeds.clone()) * &s.u;
        let (om, v) = (Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]));
        let n = b.modal.modes();
        let q = s.q.rows(slots.modal_coordinates.start, n);
        let (mut first, mut phi) = (b.mass.first_moment(), b.modal.phi.clone());
        if k.exact {
            // S(q) = S + Φq − ½Σ qᵀUq e, Φ_eff = Φ − Σ e (Uq)ᵀ.
            first += &b.modal.phi * q;
            for sh in b.modal.shortening.iter().filter(|_| k.shortening) {
                let uq = &sh.uniform * q;
                first -= sh.axis * (0.5 * uq.dot(&q));
                phi -= sh.axis * uq.transpose();
            }
        }
        let flux = v * b.mass.mass + om.cross(&first) + phi * w.rows(6, n);
        p += (k.rotation.transpose() * model.gravity).dot(&flux);
    }
    for sp in &model.springs {
        let (a, b) = (
            r.node_kinematics(&s.q, sp.a).unwrap(),
            r.node_kinematics(&s.q, sp.b).unwrap(),
        );
        let d = b.position - a.position;
        let rate = ((&b.velocity - &a.velocity) * &s.u).dot(&d.normalize());
        p -= sp.stiffness * (d.norm() - sp.rest_length) * rate;
    }
    p
}

enum Balance {
    /// dE/dt = P_in − D with every energy term.
    Exact,
    /// Gravity or point springs act on flexible bodies whose velocity field
    /// is not the rate of the positions their potentials use: on the
    /// paper's kinematics, Eq. 5 replaces ω × φq + φq̇ by φσ, which differs
    /// by the part of ω × φq outside the span of the modes (Eq. 4 holds only
    /// as the projection Eq. 6), O(|ω||q|); on the exact ones, a body below
    /// a flexible node turns with the modelled node rate ψq̇ (Eq. 22), the
    /// rate of exp((ψq)~) to first order. What holds exactly is the balance
    /// of kinetic, elastic and joint-spring energy with the power of every
    /// force taken on that velocity field.
    ModelVelocityField,
}

fn check(name: &str, model: Model, seed: u64, balance: Balance) {
    let r = Reference::new(model);
    let mut rng = Rng(seed);
    let l = &r.plan().layout;
    let mut worst: f64 = 0.0;
    for i in 0..STATES {
        let mut s = random_state(&r, &mut rng, MODAL, 1.0);
        satisfy_velocity_constraints(&r, &mut s);
        let inputs: Vec<f64> = (0..l.inputs.len()).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let accel: Vec<f64> = (0..l.prescribed.len()).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let out = r
            .evaluate(&s, &inputs, &accel)
            .unwrap_or_else(|e| panic!("{name} state {i}: {e}"));
        let rates = r.energy_rate(&s, &out.qdot, &out.udot).unwrap();
        let (lhs, rhs, extra) = match balance {
            Balance::Exact => (rates.total(), out.input_power - out.dissipation, 0.0),
            Balance::ModelVelocityField => {
                let p = model_power(&r, &s);
                (
                    rates.kinetic + rates.elastic + rates.joint_springs,
                    out.input_power - out.dissipation + p,
                    p,
                )
            }
        };
        let scale = rates.kinetic.abs()
            + rates.elastic.abs()
            + rates.joint_springs.abs()
            + rates.gravity.abs()
            + rates.point_springs.abs()
            + out.input_power.abs()
            + out.dissipation
            + extra.abs();
        let err = (lhs - rhs).abs() / scale;
        worst = worst.max(err);
        assert!(
            err <= TOL,
            "{name} state {i} (seed {seed}): dE/dt = {lhs}, power = {rhs}, relative error {err:e}"
        );
    }
    eprintln!("{name}: worst relative power error {worst:e} over {STATES} states");
}

#[test]
fn rigid_bundled_mechanisms_with_gravity() {
    for (i, name) in [
        "pendulum.toml",
        "double_pendulum.toml",
        "four_bar.toml",
        "slider_crank.toml",
    ]
    .iter()
    .enumerate()
    {
        check(name, bundled(name), 100 + i as u64, Balance::Exact);
    }
}

#[test]
fn flexible_bundled_mechanisms_without_gravity() {
    check("flexible_arm", bundled("flexible_arm.toml"), 200, Balance::Exact);
    check(
        "satellite_boom",
        bundled("satellite_boom.toml"),
        201,
        Balance::Exact,
    );
}

#[test]
fn every_joint_kind_rigid_with_gravity() {
    check("zoo_rigid", test_data("zoo_rigid.toml"), 300, Balance::Exact);
}

#[test]
fn every_joint_kind_flexible_without_gravity() {
    check(
        "zoo_flexible",
        test_data("zoo_flexible.toml"),
        301,
        Balance::Exact,
    );
}

#[test]
fn every_loop_kind_rigid_and_flexible() {
    // Three links on spherical joints closed to ground by each loop kind
    // (tests/data/loop_*.toml): rigid links under gravity, flexible without.
    for (i, kind) in ["spherical", "revolute", "hooke", "weld", "components"]
        .iter()
        .enumerate()
    {
        let rigid = format!("loop_{kind}.toml");
        let flexible = format!("loop_{kind}_flexible.toml");
        check(&rigid, test_data(&rigid), 400 + i as u64, Balance::Exact);
        check(&flexible, test_data(&flexible), 500 + i as u64, Balance::Exact);
    }
}

#[test]
fn flexible_bodies_under_gravity_with_exact_kinematics() {
    // On the exact floating-frame kinematics (Eq. 1), with the beams'
    // shortening, gravity does exactly minus the rate of its potential, for
    // bodies whose frames do not hang from a rotating flexible node: every
    // mode's node slope ψ zeroed.
    let mut zoo = with_kinematics(test_data("zoo_flexible.toml"), Kinematics::ExactWithShortening);
    zoo.gravity = Vector3::new(1.0, -2.0, -9.81);
    let mut no_slopes = zoo.clone();
    for n in no_slopes.bodies.iter_mut().flat_map(|b| b.nodes.iter_mut()) {
        n.psi.fill(0.0);
    }
    check(
        "zoo_flexible with gravity, no node slopes",
        no_slopes,
        601,
        Balance::Exact,
    );
    // Below a node with slopes ψ, the child's frame turns with the node
    // frame exp((ψq)~), whose true rate differs from the modelled ψq̇ of
    // Eq. 22 at second order (½ ψq × ψq̇): the balance holds on the
    // model's velocity field (the documented example: a flexible boom
    // under gravity with a payload below its tip, a point spring at a
    // flexible node, a prescribed dof and a loop).
    check(
        "zoo_flexible with gravity",
        zoo.clone(),
        604,
        Balance::ModelVelocityField,
    );
    let exact_crane = with_kinematics(crane(), Kinematics::ExactWithShortening);
    check("luffing_crane", exact_crane, 600, Balance::ModelVelocityField);
    let exact = with_kinematics(zoo.clone(), Kinematics::Exact);
    check(
        "zoo_flexible with gravity, exact kinematics",
        exact,
        605,
        Balance::ModelVelocityField,
    );
    let paper = with_kinematics(zoo, Kinematics::Paper);
    check(
        "zoo_flexible with gravity, paper kinematics",
        paper,
        602,
        Balance::ModelVelocityField,
    );
    check(
        "luffing_crane, paper kinematics",
        crane(),
        603,
        Balance::ModelVelocityField,
    );
}

/// The documented example of mechanisms/README.md.
fn crane() -> Model {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/README.md"))
        .unwrap();
    let example = doc
        .split("```toml\n")
        .find(|b| b.starts_with("# example:"))
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    load_str(example, "crane.toml").unwrap()
}

/// Every flexible body on `kinematics` where its data allow it (given
/// modal data without ∫φφᵀ dm stay on the paper's; without shortening
/// integrals, on exact kinematics).
fn with_kinematics(mut model: Model, kinematics: Kinematics) -> Model {
    for b in model.bodies.iter_mut().filter(|b| b.modal.has_second_moments()) {
        b.kinematics = match kinematics {
            Kinematics::ExactWithShortening if b.modal.shortening.is_empty() => Kinematics::Exact,
            k => k,
        };
    }
    model
}

#[test]
fn with_gravity_the_plain_energy_balance_of_the_paper_kinematics_is_off_by_the_projection_error() {
    // The counterpart of the test above: the same states, plain balance.
    // The mismatch is real (not round-off) and vanishes with the motion.
    let mut zoo = test_data("zoo_flexible.toml");
    zoo.gravity = Vector3::new(0.0, 0.0, -9.81);
    let r = Reference::new(with_kinematics(zoo, Kinematics::Paper));
    let mut rng = Rng(602);
    let mut s = random_state(&r, &mut rng, MODAL, 1.0);
    satisfy_velocity_constraints(&r, &mut s);
    let zeros = |n| vec![0.0; n];
    let l = &r.plan().layout;
    let out = r
        .evaluate(&s, &zeros(l.inputs.len()), &zeros(l.prescribed.len()))
        .unwrap();
    let rates = r.energy_rate(&s, &out.qdot, &out.udot).unwrap();
    let mismatch = rates.total() - (out.input_power - out.dissipation);
    assert!(mismatch.abs() > 1e-6 * rates.kinetic.abs(), "{mismatch}");
    // At rest the efficient and true velocity fields agree (both vanish).
    s.u = DVector::zeros(l.speeds);
    let out = r
        .evaluate(&s, &zeros(l.inputs.len()), &zeros(l.prescribed.len()))
        .unwrap();
    let rates = r.energy_rate(&s, &out.qdot, &out.udot).unwrap();
    assert!((rates.total() - (out.input_power - out.dissipation)).abs() < 1e-12);
}
