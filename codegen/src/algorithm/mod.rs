//! The recursive algorithm in efficient variables (paper Secs. II–V and the
//! Appendix), written once against the [`Emitter`]: running it emits the
//! unrolled Rust source of one mechanism and, on the side, evaluates it at
//! a given state.
//!
//! Passes, in order: [`kinematics`] (positions, velocities, coordinate rates
//! and the velocity-product accelerations ζ), [`articulated`] (the backward
//! pass: articulated inertias, biases and the λ coefficients of the loops),
//! [`loops`] (the forward pass of the λ coefficients and the acceleration
//! constraints, Eq. 115, solved for λ), [`accelerations`] (the final forward
//! pass: U̇ and the loads of prescribed dofs), and [`energy`].

pub mod accelerations;
pub mod articulated;
pub mod blocks;
pub mod energy;
pub mod joint;
pub mod kinematics;
pub mod loads;
pub mod loops;

use crate::emit::{Emitter, Val};
use flexloop_model::{Model, Plan};
use nalgebra::{DMatrix, DVector};

/// A state and inputs to evaluate at (the numeric shadows), laid out by the plan.
#[derive(Debug, Clone)]
pub struct Point {
    pub q: DVector<f64>,
    pub u: DVector<f64>,
    pub inputs: DVector<f64>,
    pub prescribed: DVector<f64>,
}

impl Point {
    /// The model's initial state with zero inputs: a point where every
    /// helper is well defined, for emitting code alone.
    pub fn initial(model: &Model, plan: &Plan) -> Self {
        let l = &plan.layout;
        let (mut q, mut u) = (DVector::zeros(l.coordinates), DVector::zeros(l.speeds));
        for (b, s) in model.bodies.iter().zip(&l.bodies) {
            q.rows_mut(s.joint_coordinates.start, s.joint_coordinates.len())
                .copy_from(&b.joint.initial_coordinates);
            q.rows_mut(s.modal_coordinates.start, s.modal_coordinates.len())
                .copy_from(&b.initial_modal);
            u.rows_mut(s.joint_speeds.start, s.joint_speeds.len())
                .copy_from(&b.joint.initial_speeds);
            u.rows_mut(s.modal_speeds.start, s.modal_speeds.len())
                .copy_from(&b.initial_modal_speeds);
        }
        Point {
            q,
            u,
            inputs: DVector::zeros(l.inputs.len()),
            prescribed: DVector::zeros(l.prescribed.len()),
        }
    }
}

/// Everything the algorithm reads, shared by the passes.
pub struct Ctx<'a> {
    pub model: &'a Model,
    pub plan: &'a Plan,
    pub point: &'a Point,
}

impl Ctx<'_> {
    /// `x.<field>` rows `start..start + len` of a state or input vector.
    pub fn slice(&self, em: &mut Emitter, hint: &str, field: &'static str, start: usize, len: usize) -> Val {
        let v = match field {
            "q" => &self.point.q,
            "u" => &self.point.u,
            "inputs" => &self.point.inputs,
            _ => &self.point.prescribed,
        };
        let num = DMatrix::from_column_slice(len, 1, &v.as_slice()[start..start + len]);
        em.input(hint, field, start, num)
    }

    /// The name prefix of a body in generated identifiers.
    pub fn prefix(&self, body: usize) -> &str {
        &self.model.bodies[body].name
    }
}

/// A constant from any nalgebra matrix.
pub fn konst<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    em: &mut Emitter,
    hint: &str,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Val {
    let d = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)]);
    em.constant(hint, d)
}

/// One run of the algorithm: the emitter (with all passes) and the values
/// the module assembly needs.
pub struct Run {
    pub em: Emitter,
    pub lambda: Option<Val>,
    pub energy: Val,
}

/// Runs every pass once at `point`.
pub fn run(model: &Model, plan: &Plan, point: &Point, specialize: bool) -> Run {
    let ctx = Ctx { model, plan, point };
    let mut em = Emitter::new(specialize);
    let kin = kinematics::kinematics(&mut em, &ctx);
    loops::closure(&mut em, &ctx, &kin);
    let art = articulated::articulated(&mut em, &ctx, &kin);
    let lambda = (!model.loops.is_empty()).then(|| loops::loop_forces(&mut em, &ctx, &kin, &art));
    accelerations::accelerations(&mut em, &ctx, &art, lambda.as_ref());
    let energy = energy::energy(&mut em, &ctx, &kin);
    let lambda = lambda.map(|l| em.root(&l));
    let energy = em.root(&energy);
    em.finish();
    Run { em, lambda, energy }
}
