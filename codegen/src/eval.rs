//! Evaluating the generated solver without compiling it: the traced graph
//! interpreted at a point, with the same operations and helpers as the
//! generated code (so the same bits).

use crate::algorithm::{Jacobian, Traced, trace};
use crate::analyse::{analyse, methods};
use crate::ir::eval::{Values, evaluate as interpret};
use crate::ir::graph::LANES;
use crate::ir::{Formulation, Id, Mat, Settings};
use flexloop_model::{Model, Plan};
use flexloop_runtime::SolverError;
use nalgebra::{DMatrix, DVector};

/// A state and inputs, laid out by the plan.
#[derive(Debug, Clone)]
pub struct Point {
    pub q: DVector<f64>,
    pub u: DVector<f64>,
    pub inputs: DVector<f64>,
    pub prescribed: DVector<f64>,
}

impl Point {
    /// The model's initial state with zero inputs.
    pub fn initial(model: &Model, plan: &Plan) -> Self {
        let l = &plan.layout;
        let (q, u) = plan.initial_state(model);
        Point {
            q,
            u,
            inputs: DVector::zeros(l.inputs.len()),
            prescribed: DVector::zeros(l.prescribed.len()),
        }
    }

    /// The model's initial state in the speeds of `formulation` (the file
    /// gives efficient ones).
    pub fn initial_in(model: &Model, plan: &Plan, formulation: Formulation) -> Self {
        let mut p = Self::initial(model, plan);
        if formulation == Formulation::RecursiveCustomary {
            p.u = crate::algorithm::customary::speeds_of(model, plan, &p);
        }
        p
    }

    /// The vectors as the interpreter reads them.
    pub fn view(&self) -> crate::ir::eval::Point<'_> {
        crate::ir::eval::Point {
            q: self.q.as_slice(),
            u: self.u.as_slice(),
            inputs: self.inputs.as_slice(),
            prescribed: self.prescribed.as_slice(),
            lambda: &[],
            direction: [&[], &[], &[]],
            lane: 0,
        }
    }

    /// [`Self::view`] with the lane inputs of lane `lane`.
    fn view_lane(&self, lane: usize) -> crate::ir::eval::Point<'_> {
        crate::ir::eval::Point { lane, ..self.view() }
    }
}

/// The outputs of one evaluation: every method's.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub qdot: DVector<f64>,
    pub udot: DVector<f64>,
    pub lambda: DVector<f64>,
    pub prescribed_loads: DVector<f64>,
    /// The numerical rank of the loop system (Eq. 115).
    pub rank: usize,
    pub energy: f64,
    /// p(q) and A_c U.
    pub residual: DVector<f64>,
    pub velocity_residual: DVector<f64>,
    /// W(q), A_c(q) and (loops without prescribed dofs) M⁻¹A_cᵀ.
    pub rate_matrix: DMatrix<f64>,
    pub constraint_jacobian: DMatrix<f64>,
    pub constraint_response: Option<DMatrix<f64>>,
    /// ∂(q̇, U̇, λ)/∂(θ, U, inputs) (rows q̇, U̇, λ; columns θ, U, inputs,
    /// θ the tangent coordinates of q, one per speed:
    /// `flexloop_runtime::tangent`), when traced with [`Settings::jacobian`].
    pub jacobian: Option<DMatrix<f64>>,
}

/// The traced algorithm of one mechanism, ready to evaluate at many points.
pub struct Evaluator {
    traced: Traced,
    /// The nodes `derivatives` needs: a failure among them fails the evaluation.
    derivatives: Vec<bool>,
}

impl Evaluator {
    /// Traces the mechanism's solver; `Err` (with the message) only on a
    /// bug in the generator.
    pub fn new(model: &Model, plan: &Plan) -> Result<Self, String> {
        Self::with_settings(model, plan, Settings::default())
    }

    /// [`Self::new`] for a build of other settings (compact, ablation).
    pub fn with_settings(model: &Model, plan: &Plan, settings: Settings) -> Result<Self, String> {
        let traced = trace(model, plan, settings).map_err(|e| e.to_string())?;
        let methods = methods(&traced.outputs);
        let d = analyse(&traced.graph, &methods[0]).map_err(|e| e.to_string())?;
        Ok(Evaluator {
            traced,
            derivatives: d.live,
        })
    }

    /// Evaluates at a point; `Err` with the first run-time failure of `derivatives`.
    pub fn evaluate(&self, point: &Point) -> Result<Evaluation, SolverError> {
        let v = interpret(&self.traced.graph, &point.view());
        if let Some((_, e)) = v.failures.iter().find(|(id, _)| self.derivatives[id.index()]) {
            return Err(*e);
        }
        let o = &self.traced.outputs;
        Ok(Evaluation {
            qdot: vector(&v, &o.qdot),
            udot: vector(&v, &o.udot),
            lambda: vector(&v, &o.lambda),
            prescribed_loads: vector(&v, &o.prescribed_loads),
            rank: v.get(o.rank.s()) as usize,
            energy: v.get(o.energy.s()),
            residual: vector(&v, &o.residual),
            velocity_residual: vector(&v, &o.velocity_residual),
            rate_matrix: matrix(&v, &o.rate_matrix),
            constraint_jacobian: matrix(&v, &o.constraint_jacobian),
            constraint_response: o.constraint_response.as_ref().map(|m| matrix(&v, m)),
            jacobian: o.jacobian.as_ref().map(|j| self.jacobian(point, &v, j)),
        })
    }
}

impl Evaluator {
    /// The traced Jacobian at a point, from the evaluation `lane0` in lane
    /// 0 and one more per further lane (each lane a column of every group).
    fn jacobian(&self, point: &Point, lane0: &Values, j: &Jacobian) -> DMatrix<f64> {
        let o = &self.traced.outputs;
        let lanes: Vec<Values> = (1..LANES)
            .map(|lane| interpret(&self.traced.graph, &Point::view_lane(point, lane)))
            .collect();
        let value = |id: Id, lane: usize| match lane {
            0 => lane0.get(id),
            k => lanes[k - 1].get(id),
        };
        let (nq, nu) = (o.qdot.rows(), o.udot.rows());
        let (nc, ni) = (o.lambda.rows(), j.udot_inputs.cols());
        let mut m = DMatrix::zeros(nq + nu + nc, nu + nu + ni);
        m.view_mut((0, nu), (nq, nu))
            .copy_from(&matrix(lane0, &o.rate_matrix));
        let origin = |name: &str| match name {
            "qdot_q" => (0, 0),
            "udot_q" => (nq, 0),
            "udot_u" => (nq, nu),
            "udot_inputs" => (nq, 2 * nu),
            "lambda_q" => (nq + nu, 0),
            "lambda_u" => (nq + nu, nu),
            _ => (nq + nu, 2 * nu),
        };
        for (name, b, block_lanes) in j.blocks() {
            let (r, c) = origin(name);
            for i in 0..b.rows() {
                for (k, &lane) in block_lanes.iter().enumerate() {
                    m[(r + i, c + k)] = value(b.id(i, k), lane);
                }
            }
        }
        m
    }
}

fn vector(v: &Values, m: &Mat) -> DVector<f64> {
    DVector::from_iterator(m.ids().len(), m.ids().iter().map(|&i| v.get(i)))
}

fn matrix(v: &Values, m: &Mat) -> DMatrix<f64> {
    DMatrix::from_fn(m.rows(), m.cols(), |i, j| v.get(m.id(i, j)))
}
