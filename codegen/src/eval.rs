//! Evaluating the recursive algorithm directly, without compiling the
//! generated source: the numeric shadows of one run. The generated code
//! performs the same operations in the same order.

use crate::algorithm::{Point, run};
use crate::emit::Failure;
use flexloop_model::{Model, Plan};
use nalgebra::DVector;

/// The outputs of one evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub qdot: DVector<f64>,
    pub udot: DVector<f64>,
    pub lambda: DVector<f64>,
    pub prescribed_loads: DVector<f64>,
    pub energy: f64,
    /// p(q) and A_c U.
    pub residual: DVector<f64>,
    pub velocity_residual: DVector<f64>,
}

/// Evaluates the algorithm at a point; `Err` with the first run-time failure.
pub fn evaluate(model: &Model, plan: &Plan, point: &Point) -> Result<Evaluation, Failure> {
    let r = run(model, plan, point, true);
    if let Some(f) = r.em.failure {
        return Err(f);
    }
    let out =
        |name: &str| DVector::from_column_slice(r.em.output_value(name).map_or(&[][..], |m| m.as_slice()));
    Ok(Evaluation {
        qdot: out("qdot"),
        udot: out("udot"),
        lambda: r.lambda.as_ref().map_or_else(
            || DVector::zeros(0),
            |l| DVector::from_column_slice(l.num.as_slice()),
        ),
        prescribed_loads: out("prescribed_loads"),
        energy: r.energy.num[(0, 0)],
        residual: out("residual"),
        velocity_residual: out("velocity"),
    })
}
