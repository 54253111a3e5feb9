//! Central differences of the reference formulation (feature `check`): the
//! independent source the generated Jacobians are tested against.
//!
//! A Jacobian's columns are the tangent coordinates θ of q, the speeds and
//! the inputs (`flexloop_runtime::tangent`): a quaternion's three columns
//! are differenced along e ⊗ exp(δθ/2), the directions a solver's states
//! move in.

use flexloop_model::Plan;
use flexloop_reference::{Reference, State};
use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion, Vector3};

/// Step of the differences. The fourth-order stencil's truncation h⁴f⁽⁵⁾/30
/// is the larger error: measured on zoo_rigid (fast random spins) it is
/// 9e-8 / 5.6e-9 / 3.5e-10 relative at h = 2e-3 / 1e-3 / 5e-4, the h⁴ law.
/// The rounding ~1.5 ε·cond/h stays below ~1e-8 for the reference's
/// measured 1-ulp sensitivity (≤ 4.4e-12 on multiloop_8,
/// `generated/tests/solvers/sensitivity.rs`).
pub const STEP: f64 = 5e-4;

/// Modal coordinates are differenced with a smaller step: U̇ is strongly
/// nonlinear in them (the geometric-stiffness and exact-kinematics terms of
/// stiff modes), so that at 1e-3 the truncation reaches 1e-6 relative on
/// loop_components_flexible, where 1e-4 leaves 1.4e-10; the entries are
/// large (~1e6), so the rounding stays far below the bar.
pub const MODAL_STEP: f64 = 1e-4;

/// Relative agreement required of each block (q̇, U̇ and λ rows): the
/// 1e-8 bar of issue 20, which the differences above meet with a margin.
pub const TOLERANCE: f64 = 1e-8;

/// Where to difference: a state, its inputs and prescribed accelerations.
#[derive(Debug, Clone)]
pub struct At {
    pub q: DVector<f64>,
    pub u: DVector<f64>,
    pub inputs: DVector<f64>,
    pub prescribed: DVector<f64>,
}

/// One direction of the state: a coordinate, a quaternion's rotation about
/// a body axis, a speed or an input.
#[derive(Debug, Clone, Copy)]
pub enum Direction {
    Coordinate(usize),
    Rotation { offset: usize, axis: usize },
    Speed(usize),
    Input(usize),
}

/// Every direction of the state, with its difference step, in the order
/// of a Jacobian's columns.
pub fn directions(plan: &Plan) -> Vec<(Direction, f64)> {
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
fn moved(p: &At, d: Direction, h: f64) -> At {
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

/// (q̇, U̇, λ) of the reference, stacked.
fn outputs(reference: &Reference, p: &At) -> DVector<f64> {
    let e = reference
        .evaluate(
            &State {
                q: p.q.clone(),
                u: p.u.clone(),
            },
            p.inputs.as_slice(),
            p.prescribed.as_slice(),
        )
        .expect("the reference evaluates near the state");
    let mut v = e.qdot.as_slice().to_vec();
    v.extend_from_slice(e.udot.as_slice());
    v.extend_from_slice(e.lambda.as_slice());
    DVector::from_vec(v)
}

/// The relative error of `jacobian` (rows q̇, U̇, λ; columns θ, U, inputs)
/// per row block against the reference's fourth-order central differences
/// at `p`, over every direction.
pub fn errors(reference: &Reference, jacobian: &DMatrix<f64>, p: &At) -> [f64; 3] {
    let plan = reference.plan();
    let l = &plan.layout;
    let (nq, nu, nc) = (l.coordinates, l.speeds, l.constraint_rows);
    let dirs = directions(plan);
    let rows = nq + nu + nc;
    assert_eq!(jacobian.shape(), (rows, dirs.len()), "a column per direction");
    let mut want = DMatrix::zeros(rows, dirs.len());
    for (k, &(d, h)) in dirs.iter().enumerate() {
        let f = |x: f64| outputs(reference, &moved(p, d, x));
        want.set_column(
            k,
            &((f(-2.0 * h) - f(2.0 * h) + (f(h) - f(-h)) * 8.0) / (12.0 * h)),
        );
    }
    let mut errs = [0.0; 3];
    for (b, (r0, n)) in [(0, nq), (nq, nu), (nq + nu, nc)].into_iter().enumerate() {
        if n > 0 {
            let (g, w) = (jacobian.rows(r0, n), want.rows(r0, n));
            errs[b] = (g - w).norm() / w.norm().max(1e-12);
        }
    }
    errs
}
