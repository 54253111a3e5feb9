//! The generated Jacobian ∂(q̇, U̇, λ)/∂(q, U, inputs) (forward mode over
//! the traced graph, evaluated at generation time) against central
//! differences of the dense reference formulation, at random states.
//!
//! Quaternion coordinates are differentiated along the unit sphere: the
//! Jacobian's four columns of a quaternion e times ½E(e) (ė = ½ e ⊗ (0, δθ))
//! against differences along e ⊗ exp(δθ/2), the directions a solver's
//! states move in.

mod common;

use common::{CONDITIONING, Rng, random_point};
use flexloop_codegen::eval::{Evaluator, Point};
use flexloop_codegen::ir::Settings;
use flexloop_model::{Model, Plan, load};
use flexloop_reference::{Reference, State};
use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion, Vector3};
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One direction of the state: a coordinate, a quaternion's rotation about
/// a body axis, a speed or an input.
#[derive(Clone, Copy)]
enum Direction {
    Coordinate(usize),
    Rotation { offset: usize, axis: usize },
    Speed(usize),
    Input(usize),
}

/// Every direction of the state, with its difference step.
fn directions(plan: &Plan) -> Vec<(Direction, f64)> {
    let l = &plan.layout;
    let modal = |i: usize| l.bodies.iter().any(|b| b.modal_coordinates.contains(&i));
    let mut d = Vec::new();
    let mut i = 0;
    while i < l.coordinates {
        if l.quaternions.contains(&i) {
            d.extend((0..3).map(|axis| (Direction::Rotation { offset: i, axis }, STEP)));
            i += 4;
        } else {
            d.push((Direction::Coordinate(i), if modal(i) { MODAL_STEP } else { STEP }));
            i += 1;
        }
    }
    d.extend((0..l.speeds).map(|i| (Direction::Speed(i), STEP)));
    d.extend((0..l.inputs.len()).map(|i| (Direction::Input(i), STEP)));
    d
}

/// The point moved by `h` along `d`.
fn moved(p: &Point, d: Direction, h: f64) -> Point {
    let mut p = p.clone();
    match d {
        Direction::Coordinate(i) => p.q[i] += h,
        Direction::Rotation { offset, axis } => {
            let e = p.q.rows(offset, 4);
            let e = Quaternion::new(e[0], e[1], e[2], e[3]);
            let r = UnitQuaternion::from_scaled_axis(Vector3::ith(axis, h));
            let m = e * r.into_inner();
            p.q.rows_mut(offset, 4)
                .copy_from(&DVector::from_vec(vec![m.w, m.i, m.j, m.k]));
        }
        Direction::Speed(i) => p.u[i] += h,
        Direction::Input(i) => p.inputs[i] += h,
    }
    p
}

/// The generated Jacobian's column along `d`.
fn column(j: &DMatrix<f64>, p: &Point, d: Direction) -> DVector<f64> {
    let nq = p.q.len();
    let nu = p.u.len();
    match d {
        Direction::Coordinate(i) => j.column(i).into(),
        Direction::Rotation { offset, axis } => {
            let e = p.q.rows(offset, 4);
            let [w, x, y, z] = [e[0], e[1], e[2], e[3]];
            #[rustfmt::skip]
            let rate = nalgebra::Matrix4x3::new(
                -x, -y, -z,
                w, -z, y,
                z, w, -x,
                -y, x, w,
            ) * 0.5;
            j.columns(offset, 4) * rate.column(axis)
        }
        Direction::Speed(i) => j.column(nq + i).into(),
        Direction::Input(i) => j.column(nq + nu + i).into(),
    }
}

/// (q̇, U̇, λ) of the reference.
fn outputs(reference: &Reference, p: &Point) -> DVector<f64> {
    let e = reference
        .evaluate(
            &State {
                q: p.q.clone(),
                u: p.u.clone(),
            },
            p.inputs.as_slice(),
            p.prescribed.as_slice(),
        )
        .unwrap();
    let mut v = e.qdot.as_slice().to_vec();
    v.extend_from_slice(e.udot.as_slice());
    v.extend_from_slice(e.lambda.as_slice());
    DVector::from_vec(v)
}

/// Step of the differences. The fourth-order stencil's truncation h⁴f⁽⁵⁾/30
/// is the larger error: measured on zoo_rigid (fast random spins) it is
/// 9e-8 / 5.6e-9 / 3.5e-10 relative at h = 2e-3 / 1e-3 / 5e-4, the h⁴ law.
/// The rounding ~1.5 ε·cond/h stays below ~1e-8 for the reference's
/// measured 1-ulp sensitivity (≤ 4.4e-12 on multiloop_8,
/// `generated/tests/solvers/sensitivity.rs`).
const STEP: f64 = 5e-4;

/// Modal coordinates are differenced with a smaller step: U̇ is strongly
/// nonlinear in them (the geometric-stiffness and exact-kinematics terms of
/// stiff modes), so that at 1e-3 the truncation reaches 1e-6 relative on
/// loop_components_flexible, where 1e-4 leaves ~1e-10; the entries are
/// large (~1e6), so the rounding stays far below the bar.
const MODAL_STEP: f64 = 1e-4;

/// Relative agreement required of each block (q̇, U̇ and λ rows): the
/// issue's 1e-8 bar, which the differences above meet with a margin.
const TOLERANCE: f64 = 1e-8;

fn compare(model: &Model, name: &str, states: usize, seed: u64) {
    let plan = Plan::new(model);
    let reference = Reference::new(model.clone());
    let settings = Settings {
        specialize: true,
        compact: false,
        jacobian: true,
    };
    let evaluator =
        Evaluator::with_settings(model, &plan, settings).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (nq, nu, nc) = (
        plan.layout.coordinates,
        plan.layout.speeds,
        plan.layout.constraint_rows,
    );
    let dirs = directions(&plan);
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 3];
    let mut i = 0;
    while i < states {
        let p = random_point(model, &plan, &mut rng);
        if reference.constraint_conditioning(&p.q).unwrap() < CONDITIONING {
            continue;
        }
        i += 1;
        let j = evaluator.evaluate(&p).unwrap().jacobian.unwrap();
        let rows = nq + nu + nc;
        let (mut got, mut want) = (DMatrix::zeros(rows, dirs.len()), DMatrix::zeros(rows, dirs.len()));
        for (k, &(d, h)) in dirs.iter().enumerate() {
            got.set_column(k, &column(&j, &p, d));
            let f = |x: f64| outputs(&reference, &moved(&p, d, x));
            let fd = (f(-2.0 * h) - f(2.0 * h) + (f(h) - f(-h)) * 8.0) / (12.0 * h);
            want.set_column(k, &fd);
        }
        for (b, (r0, n)) in [(0, nq), (nq, nu), (nq + nu, nc)].into_iter().enumerate() {
            if n == 0 {
                continue;
            }
            let (g, w) = (got.rows(r0, n), want.rows(r0, n));
            let err = (g - w).norm() / w.norm().max(1e-12);
            worst[b] = worst[b].max(err);
            assert!(
                err < TOLERANCE,
                "{name} state {i}: block {} off by {err:e}",
                ["q̇", "U̇", "λ"][b]
            );
        }
    }
    eprintln!(
        "{name}: worst relative error q̇ {:.1e} U̇ {:.1e} λ {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn bundled_mechanisms() {
    for f in [
        "pendulum",
        "double_pendulum",
        "four_bar",
        "slider_crank",
        "flexible_arm",
        "satellite_boom",
    ] {
        let path = root().join(format!("mechanisms/{f}.toml"));
        compare(&load(&path).unwrap(), f, 5, 11);
    }
}

#[test]
fn test_mechanisms() {
    for f in [
        "zoo_rigid",
        "loop_spherical",
        "loop_revolute",
        "loop_hooke",
        "loop_weld",
        "loop_components_flexible",
        "zoo_flexible",
    ] {
        let path = root().join(format!("reference/tests/data/{f}.toml"));
        compare(&load(&path).unwrap(), f, 3, 11);
    }
}

/// The paper's mechanisms and the prescribed-motion beam, one state each
/// (their Jacobians have 10⁵–10⁶ nodes).
#[test]
fn paper_mechanisms() {
    for f in [
        "whirling_chain_4",
        "multiloop_4",
        "antenna_spacecraft",
        "spin_up_beam",
    ] {
        let path = root().join(format!("mechanisms/{f}.toml"));
        compare(&load(&path).unwrap(), f, 1, 5);
    }
}

/// Seeded random mechanisms (every joint and loop kind, 0–6 modes,
/// prescribed dofs; `flexloop-testkit`).
#[test]
fn random_mechanisms() {
    for seed in 0..30 {
        let text = flexloop_testkit::random_mechanism(seed);
        let model = flexloop_model::load_str(&text, format!("random_{seed}.toml")).unwrap();
        compare(&model, &format!("random mechanism seed {seed}"), 1, seed);
    }
}
