//! Analysis of the traced graph per solver method (DESIGN §4, stage 2):
//! each method of the `Solver` trait gets only the nodes its outputs need
//! (liveness from its roots), reads only the inputs it is given, and has
//! its own operation count.

use crate::algorithm::Outputs;
use crate::ir::graph::LANES;
use crate::ir::{Field, Graph, Id, Mat, Pass};
use std::collections::BTreeMap;

/// One method of the generated `Solver`.
pub struct Method {
    pub name: &'static str,
    /// Its outputs, by the name of the result field they fill.
    pub outputs: Vec<(&'static str, Mat)>,
    /// The input vectors the method is given.
    pub given: &'static [Field],
    /// The passes the method runs: a node it needs that another pass made
    /// (shared by hash-consing: M w of the energy first made by the bias
    /// terms) is computed where the method first uses it.
    pub passes: &'static [Pass],
    /// For outputs of lane values ([`crate::algorithm::Jacobian`]): the
    /// lane of each column.
    pub column_lanes: Vec<(&'static str, Vec<usize>)>,
}

/// The methods of a traced mechanism, in the order they are rendered.
pub fn methods(o: &Outputs) -> Vec<Method> {
    use Field::{DirectionInputs, DirectionQ, DirectionU, Inputs, Lambda, Lane, Prescribed, Q, U};
    let mut m = vec![
        Method {
            name: "derivatives",
            outputs: vec![
                ("qdot", o.qdot.clone()),
                ("udot", o.udot.clone()),
                ("lambda", o.lambda.clone()),
                ("rank", o.rank.clone()),
                ("prescribed_loads", o.prescribed_loads.clone()),
            ],
            given: &[Q, U, Inputs, Prescribed],
            passes: &[
                Pass::Kinematics,
                Pass::Articulated,
                Pass::LoopForces,
                Pass::Accelerations,
                Pass::Standard,
            ],
            column_lanes: Vec::new(),
        },
        Method {
            name: "coordinate_rates",
            outputs: vec![("qdot", o.qdot.clone())],
            given: &[Q, U],
            passes: &[Pass::Kinematics],
            column_lanes: Vec::new(),
        },
        Method {
            name: "rate_matrix",
            outputs: vec![("w", o.rate_matrix.clone())],
            given: &[Q],
            passes: &[Pass::Kinematics, Pass::RateMatrix],
            column_lanes: Vec::new(),
        },
        Method {
            name: "residual",
            outputs: vec![("residual", o.residual.clone())],
            given: &[Q],
            passes: &[Pass::Kinematics, Pass::Closure],
            column_lanes: Vec::new(),
        },
        Method {
            name: "velocity_residual",
            outputs: vec![("velocity", o.velocity_residual.clone())],
            given: &[Q, U],
            passes: &[Pass::Kinematics, Pass::Closure],
            column_lanes: Vec::new(),
        },
        Method {
            name: "constraints",
            outputs: vec![
                ("residual", o.residual.clone()),
                ("jacobian", o.constraint_jacobian.clone()),
            ],
            given: &[Q],
            passes: &[Pass::Kinematics, Pass::Closure, Pass::ConstraintJacobian],
            column_lanes: Vec::new(),
        },
        Method {
            name: "nodes",
            outputs: vec![("nodes", o.nodes.clone())],
            given: &[Q, U],
            passes: &[Pass::Kinematics],
            column_lanes: Vec::new(),
        },
        Method {
            name: "energy",
            outputs: vec![("energy", o.energy.clone())],
            given: &[Q, U],
            passes: &[Pass::Kinematics, Pass::Energy],
            column_lanes: Vec::new(),
        },
    ];
    if o.loop_loads.rows() > 0 {
        m.push(Method {
            name: "loop_loads",
            outputs: vec![("loads", o.loop_loads.clone())],
            given: &[Q, Lambda],
            passes: &[Pass::Kinematics],
            column_lanes: Vec::new(),
        });
    }
    if let Some(r) = &o.constraint_response {
        m.push(Method {
            name: "constraint_response",
            outputs: vec![("response", r.clone())],
            given: &[Q],
            passes: &[Pass::Kinematics, Pass::Articulated, Pass::ConstraintResponse],
            column_lanes: Vec::new(),
        });
    }
    if let Some(j) = &o.jacobian {
        let mut outputs: Vec<(&'static str, Mat)> =
            j.blocks().into_iter().map(|(n, b, _)| (n, b.clone())).collect();
        outputs.push(("qdot_u", o.rate_matrix.clone()));
        let column_lanes = j.blocks().into_iter().map(|(n, _, l)| (n, l.to_vec())).collect();
        m.push(Method {
            name: "jacobian",
            outputs,
            given: &[Q, U, Inputs, Prescribed, Lane],
            passes: &[
                Pass::Kinematics,
                Pass::Articulated,
                Pass::LoopForces,
                Pass::Accelerations,
                Pass::Standard,
                Pass::RateMatrix,
                Pass::Jacobian,
            ],
            column_lanes,
        });
    }
    if let Some(d) = &o.directional {
        let (nq, nu) = (o.qdot.rows(), o.udot.rows());
        m.push(Method {
            name: "directional_derivatives",
            outputs: vec![
                ("dqdot", d.rows_at(0, nq)),
                ("dudot", d.rows_at(nq, nu)),
                ("dlambda", d.rows_at(nq + nu, o.lambda.rows())),
            ],
            given: &[Q, U, Inputs, Prescribed, DirectionQ, DirectionU, DirectionInputs],
            passes: &[
                Pass::Kinematics,
                Pass::Articulated,
                Pass::LoopForces,
                Pass::Accelerations,
                Pass::Standard,
                Pass::Jacobian,
            ],
            column_lanes: Vec::new(),
        });
    }
    m
}

/// What one method computes.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Whether each node is needed.
    pub live: Vec<bool>,
    /// Uses of each node by live nodes and outputs.
    pub uses: Vec<u32>,
    /// Floating-point operations, in all and per pass (an operation on
    /// lane values counts once per lane).
    pub flops: u64,
    /// Operations on lane values (each [`crate::ir::graph::LANES`] wide).
    pub lane_ops: u64,
    pub by_pass: BTreeMap<Pass, u64>,
    /// The inputs it reads.
    pub reads: Vec<Field>,
}

impl Analysis {
    /// Operations as written: one per lane operation, however wide.
    pub fn operations(&self) -> u64 {
        self.flops - self.lane_ops * (LANES as u64 - 1)
    }
}

/// A method reads an input it is not given: the outputs were meant to be
/// free of it (a Jacobian of a map that should be linear), a bug.
#[derive(Debug, Clone, thiserror::Error)]
#[error("method `{method}` reads the {} vector it is not given", .field.name())]
pub struct ReadsUngiven {
    pub method: &'static str,
    pub field: Field,
}

/// Liveness, use counts and operation counts of `method`.
pub fn analyse(g: &Graph, method: &Method) -> Result<Analysis, ReadsUngiven> {
    let n = g.len();
    let mut live = vec![false; n];
    let mut uses = vec![0u32; n];
    for (_, m) in &method.outputs {
        for &id in m.ids() {
            live[id.index()] = true;
            uses[id.index()] += 1;
        }
    }
    let lane = g.lane_nodes();
    let (mut flops, mut lane_ops, mut by_pass, mut reads) = (0, 0, BTreeMap::new(), Vec::new());
    for i in (0..n).rev() {
        if !live[i] {
            continue;
        }
        let id = Id::from_index(i);
        let op = g.op(id);
        for &a in op.operands() {
            live[a.index()] = true;
            uses[a.index()] += 1;
        }
        if let crate::ir::graph::Op::Input(f, _) = op
            && !reads.contains(f)
        {
            reads.push(*f);
        }
        let mut f = op.flops();
        if lane[i] {
            lane_ops += f;
            f *= LANES as u64;
        }
        flops += f;
        *by_pass.entry(g.regions[g.region_of(id)].pass).or_insert(0) += f;
    }
    reads.sort();
    if let Some(&field) = reads.iter().find(|f| !method.given.contains(f)) {
        return Err(ReadsUngiven {
            method: method.name,
            field,
        });
    }
    Ok(Analysis {
        live,
        uses,
        flops,
        lane_ops,
        by_pass,
        reads,
    })
}
